//! The batch kernel: the model's own formulas over vectors of lanes ([`crate::lanes`]),
//! monomorphized for each distribution × masking × Fresnel — so that no element branches on the
//! material (the form's factors and whether the index is grey are decided once per batch) —
//! and compiled for three instruction sets: baseline x86-64 (one
//! element at a time, `f32`), AVX2 + FMA (8 lanes) and AVX-512 (16 lanes), with explicit
//! intrinsics. The path is chosen once per process ([`active`]). The shading points' packet
//! kernels ([`Packet`]) evaluate likewise; their sampling kernels, which hold the sampler, the
//! density and the model, and the kernels of materials with energy compensation are compiled
//! per distribution × masking, with the Fresnel term matched per use (see `ANY_FRESNEL`).
//!
//! Each vector of elements is first tested for the lanes that may reflect (a conservative sign
//! test of `n·l` and `n·v`, `may_reflect`); when most may, it is evaluated at once, else it is
//! set to zero and those lanes wait, within a chunk of 256 elements, until a full vector of
//! them can be evaluated gathered (as when lights are behind the surface). Either way an
//! element's value is the same bits.
//!
//! Each step loads one vector of elements (arrays of structures are transposed in registers),
//! computes the geometry in `f64` lanes and the model in `f32` lanes, and stores the values:
//! the whole model is inlined into one loop body without calls. Lanes that do not reflect
//! (below the horizon, invalid) evaluate normal incidence instead and are set to zero at the
//! end, so that they cost what the others cost and bring no subnormal numbers; the kernels run
//! with the processor's default floating-point environment (`FpEnvironment`) whatever the
//! caller's, so that FTZ/DAZ or unmasked exceptions change neither the speed nor a bit of the
//! result. The last, partial vector is padded with normal incidence.
//!
//! Every formula stays in [`crate::model`], written once: the kernel only arranges the loop.

use super::hits::{self, Rows};
use super::{RgbSlicesMut, Vec3Slices};
use crate::lanes::{Lanes, Memory, Records, V3};
use crate::model::eval::{Params, Shared, reflection_value};
use crate::model::geometry::is_valid_lanes;
use crate::model::sample::sample_lanes;
use crate::model::{
    Distribution, Fresnel, Geometry, Lobe, Masking, Material, Multiscatter, Sample,
};
use glam::Vec3;
use std::ffi::CStr;
use std::sync::OnceLock;

/// An instruction set the kernel is compiled for.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Isa {
    /// Baseline x86-64 (SSE2), or the target's baseline elsewhere.
    Portable = 0,
    /// AVX2 with FMA.
    Avx2 = 1,
    /// AVX-512 (F, VL, DQ, BW).
    Avx512 = 2,
}

impl Isa {
    /// Every path, slowest first.
    pub const ALL: [Isa; 3] = [Isa::Portable, Isa::Avx2, Isa::Avx512];

    /// The name used by `COOK_TORRANCE_ISA` and `cook_torrance_isa_name`, NUL-terminated for
    /// C.
    #[must_use]
    pub const fn c_name(self) -> &'static CStr {
        match self {
            Isa::Portable => c"portable",
            Isa::Avx2 => c"avx2",
            Isa::Avx512 => c"avx512",
        }
    }

    /// [`Isa::c_name`] as a Rust string.
    #[must_use]
    pub fn name(self) -> &'static str {
        self.c_name().to_str().unwrap_or("")
    }

    /// Whether this CPU can run the path.
    #[must_use]
    pub fn is_supported(self) -> bool {
        match self {
            Isa::Portable => true,
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma"),
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => {
                Isa::Avx2.is_supported()
                    && is_x86_feature_detected!("avx512f")
                    && is_x86_feature_detected!("avx512vl")
                    && is_x86_feature_detected!("avx512dq")
                    && is_x86_feature_detected!("avx512bw")
            }
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }
}

/// The path in use: the fastest this CPU supports, or the one named by the environment
/// variable `COOK_TORRANCE_ISA` (`portable`, `avx2`, `avx512`) when the CPU supports it. Chosen
/// at the first batch call and kept for the life of the process.
#[must_use]
pub fn active() -> Isa {
    static ACTIVE: OnceLock<Isa> = OnceLock::new();
    *ACTIVE.get_or_init(|| {
        let requested = std::env::var("COOK_TORRANCE_ISA").ok();
        let named = Isa::ALL
            .into_iter()
            .find(|isa| requested.as_deref() == Some(isa.name()));
        match named {
            Some(isa) if isa.is_supported() => isa,
            _ => Isa::ALL
                .into_iter()
                .rev()
                .find(|isa| isa.is_supported())
                .unwrap_or(Isa::Portable),
        }
    })
}

/// A kernel: evaluates every element, sets the invalid ones (zero or non-finite vectors) to
/// zero, and returns how many there were. The directions and the values have one length.
pub type Kernel = unsafe fn(&Material, Directions<'_>, Values<'_>) -> usize;

/// A packet kernel: evaluates or samples ([`Op`]) the rows of a [`Packet`] with the material's
/// enumerations, lobe weight, second roughness and index, and each row's own roughnesses,
/// colours and (for the kernels with tangents) tangent, into the packet's results; checks each
/// row as the shading points' reader does, and gives a rejected row zeros
/// ([`Packet::rejected`]).
pub type PacketKernel = unsafe fn(&Material, &mut Packet);

/// The directions of a batch, in either layout.
#[derive(Clone, Copy, Debug)]
pub enum Directions<'a> {
    /// Arrays of structures: `n[i]`, `l[i]`, `v[i]`.
    Aos {
        /// Normals.
        n: &'a [Vec3],
        /// Directions towards the light.
        l: &'a [Vec3],
        /// Directions towards the viewer.
        v: &'a [Vec3],
    },
    /// Structures of arrays: `n.x[i]`, …
    Soa {
        /// Normals.
        n: Vec3Slices<'a>,
        /// Directions towards the light.
        l: Vec3Slices<'a>,
        /// Directions towards the viewer.
        v: Vec3Slices<'a>,
    },
    /// The elements `index[i]` of arrays of structures, in that order.
    Gather {
        /// Normals.
        n: &'a [Vec3],
        /// Directions towards the light.
        l: &'a [Vec3],
        /// Directions towards the viewer.
        v: &'a [Vec3],
        /// The elements to evaluate (each below the arrays' length).
        index: &'a [u16],
    },
}

impl Directions<'_> {
    /// The number of elements.
    ///
    /// # Panics
    /// If the arrays differ in length.
    #[must_use]
    pub fn len(&self) -> usize {
        let lengths = match self {
            Directions::Aos { n, l, v } | Directions::Gather { n, l, v, .. } => {
                [n.len(), l.len(), v.len()]
            }
            Directions::Soa { n, l, v } => [n.len(), l.len(), v.len()],
        };
        assert!(
            lengths[0] == lengths[1] && lengths[1] == lengths[2],
            "direction arrays differ in length: {lengths:?}"
        );
        match self {
            Directions::Gather { index, .. } => index.len(),
            _ => lengths[0],
        }
    }

    /// Whether there are no elements.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// `n`, `l` and `v` of elements `start..start + R::LANES`, one per lane; elements beyond
    /// the end are normal incidence (`n = l = v = z`).
    #[inline(always)]
    fn load<R: Memory>(&self, start: usize, scratch: &mut Scratch) -> [V3<R>; 3] {
        let whole = start + R::LANES <= self.len_unchecked();
        match self {
            Directions::Aos { n, l, v } if whole => [
                R::load_aos(&n[start..]),
                R::load_aos(&l[start..]),
                R::load_aos(&v[start..]),
            ],
            Directions::Soa { n, l, v } if whole => {
                [load_soa(n, start), load_soa(l, start), load_soa(v, start)]
            }
            // Gathered elements and the last, partial vector: through a padded copy.
            _ => {
                let len = R::LANES.min(self.len_unchecked() - start);
                for k in 0..len {
                    scratch.set(k, self.get(start + k));
                }
                scratch.directions::<R>(len)
            }
        }
    }

    /// `n`, `l` and `v` of the elements `base + part[k]`, one per lane (`part` at most
    /// `R::LANES` long); the lanes beyond are normal incidence.
    #[inline(always)]
    fn load_at<R: Memory>(&self, base: usize, part: &[u16], scratch: &mut Scratch) -> [V3<R>; 3] {
        for (k, &e) in part.iter().enumerate() {
            scratch.set(k, self.get(base + usize::from(e)));
        }
        scratch.directions::<R>(part.len())
    }

    /// `n`, `l` and `v` of element `i`.
    #[inline(always)]
    fn get(&self, i: usize) -> (Vec3, Vec3, Vec3) {
        match self {
            Directions::Aos { n, l, v } => (n[i], l[i], v[i]),
            Directions::Soa { n, l, v } => (n.get(i), l.get(i), v.get(i)),
            Directions::Gather { n, l, v, index } => {
                let e = usize::from(index[i]);
                (n[e], l[e], v[e])
            }
        }
    }

    /// [`Directions::len`], for kernels that checked it once.
    #[inline(always)]
    fn len_unchecked(&self) -> usize {
        match self {
            Directions::Aos { n, .. } => n.len(),
            Directions::Soa { n, .. } => n.x.len(),
            Directions::Gather { index, .. } => index.len(),
        }
    }
}

/// Elements `start..start + R::LANES` of `w`, one per lane.
#[inline(always)]
fn load_soa<R: Memory>(w: &Vec3Slices<'_>, start: usize) -> V3<R> {
    V3::new(
        R::load(&w.x[start..]),
        R::load(&w.y[start..]),
        R::load(&w.z[start..]),
    )
}

/// Where a batch's values go, in either layout.
#[derive(Debug)]
pub enum Values<'a> {
    /// One RGB triple per element.
    Aos(&'a mut [Vec3]),
    /// One array per channel.
    Soa(RgbSlicesMut<'a>),
    /// Value `i` goes to `out[index[i]]`.
    Scatter {
        /// The values of every element.
        out: &'a mut [Vec3],
        /// Where each value goes (each below `out.len()`).
        index: &'a [u16],
    },
}

impl Values<'_> {
    /// The number of elements.
    ///
    /// # Panics
    /// If the channel arrays differ in length.
    #[must_use]
    pub fn len(&self) -> usize {
        match self {
            Values::Aos(out) => out.len(),
            Values::Soa(out) => {
                let (r, g, b) = (out.r.len(), out.g.len(), out.b.len());
                assert!(r == g && g == b, "channel arrays differ in length");
                r
            }
            Values::Scatter { index, .. } => index.len(),
        }
    }

    /// Whether there are no elements.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Writes the lanes of `value` to elements `start..start + R::LANES`, or to those of them
    /// below [`Values::len`].
    #[inline(always)]
    fn store<R: Memory>(&mut self, start: usize, value: V3<R>, scratch: &mut Scratch) {
        let whole = start + R::LANES <= self.len();
        match self {
            Values::Aos(out) if whole => R::store_aos(value, &mut out[start..]),
            Values::Soa(out) if whole => {
                value.x.store(&mut out.r[start..]);
                value.y.store(&mut out.g[start..]);
                value.z.store(&mut out.b[start..]);
            }
            _ => {
                R::store_aos(value, &mut scratch.rgb);
                let len = R::LANES.min(self.len() - start);
                for (k, rgb) in scratch.rgb[..len].iter().enumerate() {
                    self.set(start + k, *rgb);
                }
            }
        }
    }

    /// Writes lane `k` of `value` to element `base + part[k]` (`part` at most `R::LANES`
    /// long).
    #[inline(always)]
    fn store_at<R: Memory>(
        &mut self,
        base: usize,
        part: &[u16],
        value: V3<R>,
        scratch: &mut Scratch,
    ) {
        R::store_aos(value, &mut scratch.rgb);
        for (&e, rgb) in part.iter().zip(scratch.rgb) {
            self.set(base + usize::from(e), rgb);
        }
    }

    /// Sets element `i`.
    #[inline(always)]
    fn set(&mut self, i: usize, rgb: Vec3) {
        match self {
            Values::Aos(out) => out[i] = rgb,
            Values::Soa(out) => (out.r[i], out.g[i], out.b[i]) = (rgb.x, rgb.y, rgb.z),
            Values::Scatter { out, index } => out[usize::from(index[i])] = rgb,
        }
    }
}

/// The kernel for `material`'s distribution, masking and Fresnel term on path `isa` (which must
/// be supported). The form (three constant factors) and whether the index is grey (one Fresnel
/// evaluation or three) are decided once per batch inside the kernel.
#[must_use]
pub fn select(isa: Isa, material: &Material) -> Kernel {
    by_distribution::<Batches>(isa, material)
}

/// What a packet kernel computes for each row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Op {
    /// The value at the row's `l` (the packet's values).
    Eval,
    /// A sample with the row's numbers `u`, which the `l` columns hold (the packet's values are
    /// the weights; its sampled directions, densities and lobes are set too).
    Sample,
}

/// The packet kernels of `material` for `op` on path `isa` (which must be supported), as
/// [`select`]: for packets without and with tangents. `None` on the portable path, where
/// packets are computed with the per-call functions.
#[must_use]
pub fn select_packet(isa: Isa, material: &Material, op: Op) -> Option<[PacketKernel; 2]> {
    match op {
        Op::Eval => by_distribution::<Packets<false>>(isa, material),
        Op::Sample => by_distribution::<Packets<true>>(isa, material),
    }
}

/// A set of kernels, one per distribution × masking × Fresnel × instruction set, and one per
/// distribution × masking for materials with energy compensation.
trait Family {
    /// The type of its entry points.
    type Entry;
    /// The entry point of `D`, `G`, `F` on `isa`.
    fn entry<const D: u32, const G: u32, const F: u32>(isa: Isa) -> Self::Entry;
    /// The entry point of `D`, `G` on `isa` for a material with `multiscatter` (Beckmann or
    /// GGX): its Fresnel term matched at each use ([`ANY_FRESNEL`]). The compensation is
    /// compiled into these kernels only (the kernels of [`Family::entry`] have `M` false: see
    /// `eval_reflection`): in every one of all four Fresnel terms and both instruction sets it
    /// doubled the crate's build time and its memory. For the same reason the compensated
    /// packet kernels (evaluating and sampling) match the Fresnel term per use, as the sampling
    /// kernels do.
    fn compensated<const D: u32, const G: u32>(isa: Isa) -> Self::Entry;
}

/// The kernels of [`Kernel`].
struct Batches;
/// The kernels of [`PacketKernel`] that evaluate (`S` false) or sample (`S` true).
struct Packets<const S: bool>;

/// Implements [`Family`] for `$family`: `$pick` gives the entry point of `D`, `G`, `F` on the
/// instruction set `$isa`.
macro_rules! family {
    ($family:ty, $entry:ty, |$isa:ident| $pick:expr, compensated: |$c:ident| $compensated:expr) => {
        impl Family for $family {
            type Entry = $entry;
            fn entry<const D: u32, const G: u32, const F: u32>($isa: Isa) -> $entry {
                $pick
            }
            fn compensated<const D: u32, const G: u32>($c: Isa) -> $entry {
                $compensated
            }
        }
    };
}
family!(Batches, Kernel, |isa| match isa {
    Isa::Portable => portable::<D, G, F, false>,
    #[cfg(target_arch = "x86_64")]
    Isa::Avx2 => avx2::<D, G, F, false>,
    #[cfg(target_arch = "x86_64")]
    Isa::Avx512 => avx512::<D, G, F, false>,
    #[cfg(not(target_arch = "x86_64"))]
    _ => portable::<D, G, F, false>,
}, compensated: |isa| match isa {
    #[cfg(target_arch = "x86_64")]
    Isa::Avx2 => avx2::<D, G, ANY_FRESNEL, true>,
    #[cfg(target_arch = "x86_64")]
    Isa::Avx512 => avx512::<D, G, ANY_FRESNEL, true>,
    _ => portable::<D, G, ANY_FRESNEL, true>,
});
// The portable path computes packets element by element with the per-call functions (which it
// equals bit for bit): no packet kernels of its own.
family!(Packets<false>, Option<[PacketKernel; 2]>, |isa| match isa {
    #[cfg(target_arch = "x86_64")]
    Isa::Avx2 => Some([
        avx2_packet::<D, G, F, false, false, false>,
        avx2_packet::<D, G, F, true, false, false>
    ]),
    #[cfg(target_arch = "x86_64")]
    Isa::Avx512 => Some([
        avx512_packet::<D, G, F, false, false, false>,
        avx512_packet::<D, G, F, true, false, false>
    ]),
    _ => None,
}, compensated: |isa| any_fresnel_packets::<D, G, false, true>(isa));
/// The `F` of the sampling kernels and of the compensated ones ([`Family::compensated`]): the
/// Fresnel term is the material's, matched at each use (a branch that every vector takes the
/// same way), not compiled into kernels of its own. Only these kernels compensate energy.
const ANY_FRESNEL: u32 = u32::MAX;
// A sampling kernel holds the sampler, the density and the model: it is compiled once per
// distribution × masking and instruction set (the two paths compute the same bits). Four
// Fresnel terms would make four times the code, which the crate's build could not afford.
family!(Packets<true>, Option<[PacketKernel; 2]>,
    |isa| any_fresnel_packets::<D, G, true, false>(isa),
    compensated: |isa| any_fresnel_packets::<D, G, true, true>(isa));

/// The packet kernels of `D`, `G` with the material's Fresnel term ([`ANY_FRESNEL`]), without
/// and with tangents, sampling when `S` and compensating energy when `M`, for AVX2 and
/// AVX-512.
fn any_fresnel_packets<const D: u32, const G: u32, const S: bool, const M: bool>(
    isa: Isa,
) -> Option<[PacketKernel; 2]> {
    match isa {
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 => Some([
            avx2_packet::<D, G, ANY_FRESNEL, false, S, M>,
            avx2_packet::<D, G, ANY_FRESNEL, true, S, M>,
        ]),
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 => Some([
            avx512_packet::<D, G, ANY_FRESNEL, false, S, M>,
            avx512_packet::<D, G, ANY_FRESNEL, true, S, M>,
        ]),
        _ => None,
    }
}

fn by_distribution<K: Family>(isa: Isa, material: &Material) -> K::Entry {
    match material.distribution {
        Distribution::Beckmann => by_masking::<K, { Distribution::Beckmann as u32 }>(isa, material),
        Distribution::Ggx => by_masking::<K, { Distribution::Ggx as u32 }>(isa, material),
        // Blinn–Phong has no compensation (validation refuses it): no compensated kernels.
        Distribution::BlinnPhong => match material.masking {
            Masking::VCavity => {
                by_fresnel::<K, { Distribution::BlinnPhong as u32 }, { Masking::VCavity as u32 }>(
                    isa, material,
                )
            }
            Masking::Smith => {
                by_fresnel::<K, { Distribution::BlinnPhong as u32 }, { Masking::Smith as u32 }>(
                    isa, material,
                )
            }
        },
    }
}

fn by_masking<K: Family, const D: u32>(isa: Isa, material: &Material) -> K::Entry {
    match material.masking {
        Masking::VCavity => by_compensation::<K, D, { Masking::VCavity as u32 }>(isa, material),
        Masking::Smith => by_compensation::<K, D, { Masking::Smith as u32 }>(isa, material),
    }
}

fn by_compensation<K: Family, const D: u32, const G: u32>(
    isa: Isa,
    material: &Material,
) -> K::Entry {
    if material.multiscatter == Multiscatter::None {
        by_fresnel::<K, D, G>(isa, material)
    } else {
        K::compensated::<D, G>(isa)
    }
}

fn by_fresnel<K: Family, const D: u32, const G: u32>(isa: Isa, material: &Material) -> K::Entry {
    match material.fresnel {
        Fresnel::Dielectric => K::entry::<D, G, { Fresnel::Dielectric as u32 }>(isa),
        Fresnel::Conductor => K::entry::<D, G, { Fresnel::Conductor as u32 }>(isa),
        Fresnel::Schlick => K::entry::<D, G, { Fresnel::Schlick as u32 }>(isa),
        Fresnel::One => K::entry::<D, G, { Fresnel::One as u32 }>(isa),
    }
}

/// Defines the kernel entry points (a batch kernel `$name` and, for vector lanes, the packet
/// kernels `$packet`) that compile [`run`] and [`run_packet`] for a set of target features and
/// lanes.
macro_rules! kernel_for {
    ($(#[$attr:meta])* $name:ident, $lanes:ty, $safety:literal) => {
        kernel_for!(@batch $(#[$attr])* $name, $lanes, $safety);
    };
    ($(#[$attr:meta])* $name:ident, $packet:ident, $lanes:ty, $safety:literal) => {
        kernel_for!(@batch $(#[$attr])* $name, $lanes, $safety);
        kernel_for!(@packet $(#[$attr])* $packet, $lanes, $safety);
    };
    (@batch $(#[$attr:meta])* $name:ident, $lanes:ty, $safety:literal) => {
        #[doc = concat!("# Safety\n", $safety)]
        $(#[$attr])*
        unsafe fn $name<const D: u32, const G: u32, const F: u32, const M: bool>(
            material: &Material,
            directions: Directions<'_>,
            values: Values<'_>,
        ) -> usize {
            let _environment = FpEnvironment::default_for_kernels();
            run::<$lanes, D, G, F, M>(material, directions, values)
        }
    };
    (@packet $(#[$attr:meta])* $packet:ident, $lanes:ty, $safety:literal) => {
        #[doc = concat!("# Safety\n", $safety)]
        $(#[$attr])*
        unsafe fn $packet<
            const D: u32,
            const G: u32,
            const F: u32,
            const T: bool,
            const S: bool,
            const M: bool,
        >(
            material: &Material,
            packet: &mut Packet,
        ) {
            let _environment = FpEnvironment::default_for_kernels();
            run_packet::<$lanes, D, G, F, T, S, M>(material, packet);
        }
    };
}

kernel_for!(
    portable,
    f32,
    "None beyond [`Kernel`]'s contract; `unsafe` only to share its type."
);
kernel_for!(
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    avx2,
    avx2_packet,
    crate::lanes::pair::Pair<crate::lanes::avx2::F32x8>,
    "The CPU supports AVX2 and FMA."
);
kernel_for!(
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512vl,avx512dq,avx512bw,avx2,fma")]
    avx512,
    avx512_packet,
    crate::lanes::pair::Pair<crate::lanes::avx512::F32x16>,
    "The CPU supports AVX-512 F, VL, DQ and BW, AVX2 and FMA."
);

/// The most lanes of any path.
const MAX_LANES: usize = 32;

/// Where gathered and partial vectors are assembled: allocated once per batch (on the stack).
struct Scratch {
    n: [Vec3; MAX_LANES],
    l: [Vec3; MAX_LANES],
    v: [Vec3; MAX_LANES],
    rgb: [Vec3; MAX_LANES],
}

impl Scratch {
    fn new() -> Self {
        Self {
            n: [Vec3::Z; MAX_LANES],
            l: [Vec3::Z; MAX_LANES],
            v: [Vec3::Z; MAX_LANES],
            rgb: [Vec3::ZERO; MAX_LANES],
        }
    }

    /// Puts an element's directions in lane `k`.
    #[inline(always)]
    fn set(&mut self, k: usize, (n, l, v): (Vec3, Vec3, Vec3)) {
        (self.n[k], self.l[k], self.v[k]) = (n, l, v);
    }

    /// The first `len` lanes as set, the others normal incidence.
    #[inline(always)]
    fn directions<R: Memory>(&mut self, len: usize) -> [V3<R>; 3] {
        for k in len..R::LANES {
            self.set(k, (Vec3::Z, Vec3::Z, Vec3::Z));
        }
        [
            R::load_aos(&self.n),
            R::load_aos(&self.l),
            R::load_aos(&self.v),
        ]
    }
}

/// Runs of one material at least this long are worth a kernel call of their own (see
/// `eval_indexed`).
pub(crate) const BLOCK: usize = 64;

/// The loop itself, inlined into each compilation.
#[inline(always)]
fn run<R: Memory, const D: u32, const G: u32, const F: u32, const M: bool>(
    material: &Material,
    directions: Directions<'_>,
    mut values: Values<'_>,
) -> usize {
    // The enumerations become constants: every `match` on them in the model folds away.
    let material = Material {
        distribution: const_enum(Distribution::from_u32(D)),
        masking: const_enum(Masking::from_u32(G)),
        fresnel: if F == ANY_FRESNEL {
            material.fresnel
        } else {
            const_enum(Fresnel::from_u32(F))
        },
        ..*material
    };
    let count = directions.len();
    assert_eq!(
        count,
        values.len(),
        "directions and values differ in length"
    );
    let two_sided = material.two_sided();
    let params = Params::<R>::of(&material);
    // The kernels without compensation keep `Shared::of` inlined, its constants (whether the
    // index is grey) visible to the loop.
    let shared = &if M {
        Shared::with_uniform_rows(&material, true)
    } else {
        Shared::of(&material)
    };
    let zero = V3::splat(R::splat(0.0));
    let mut invalid = 0;
    let mut kept = [0u16; 2 * MAX_LANES];
    let mut scratch = Scratch::new();
    for chunk in (0..count).step_by(CHUNK) {
        let end = (chunk + CHUNK).min(count);
        // A vector whose lanes mostly may reflect (a conservative test of the signs of n·l and
        // n·v in f32, a few operations per element) is evaluated at once; of the others, the
        // lanes that may reflect wait in `kept` and are evaluated gathered, a full vector at a
        // time, after their vectors were set to zero; what waits at the end of the chunk goes
        // last. One call site of the model: each kernel compiles it once.
        let mut kept_len = 0;
        let mut vectors = (chunk..end).step_by(R::LANES);
        loop {
            let (lanes, at) = match vectors.next() {
                Some(start) => {
                    let [n, l, v] = directions.load::<R>(start, &mut scratch);
                    let lanes = lane_bits(R::LANES.min(end - start));
                    let valid = is_valid_lanes(n) & is_valid_lanes(l) & is_valid_lanes(v);
                    invalid += (!R::bits(valid) & lanes).count_ones() as usize;
                    let mut maybe = R::bits(valid & may_reflect(n, l, v, two_sided)) & lanes;
                    if 4 * maybe.count_ones() >= 3 * lanes.count_ones() {
                        ([n, l, v], Place::Vector(start))
                    } else {
                        values.store(start, zero, &mut scratch);
                        while maybe != 0 {
                            kept[kept_len] =
                                (start - chunk + maybe.trailing_zeros() as usize) as u16;
                            kept_len += 1;
                            maybe &= maybe - 1;
                        }
                        if kept_len < R::LANES {
                            continue;
                        }
                        kept_len -= R::LANES;
                        let part = kept_len..kept_len + R::LANES;
                        let lanes =
                            directions.load_at::<R>(chunk, &kept[part.clone()], &mut scratch);
                        (lanes, Place::Kept(part))
                    }
                }
                None if kept_len > 0 => {
                    let part = 0..kept_len;
                    kept_len = 0;
                    let lanes = directions.load_at::<R>(chunk, &kept[part.clone()], &mut scratch);
                    (lanes, Place::Kept(part))
                }
                None => break,
            };
            let value = eval_lanes::<R, M>(&material, &params, shared, lanes);
            match at {
                Place::Vector(start) => values.store(start, value, &mut scratch),
                Place::Kept(part) => values.store_at(chunk, &kept[part], value, &mut scratch),
            }
        }
    }
    invalid
}

/// Where the values of a vector of lanes go in [`run`].
enum Place {
    /// The elements from this index on, one per lane.
    Vector(usize),
    /// The elements whose offsets in the chunk are these entries of `kept`.
    Kept(std::ops::Range<usize>),
}

/// Elements the kernels take at a time: the lanes that may reflect in vectors where few do wait
/// for each other within a chunk; also the capacity of a [`Packet`].
pub(crate) const CHUNK: usize = 256;

/// Structure-of-arrays columns of a packet, padded to a whole number of vectors.
pub(crate) type Column = [f32; CHUNK];

/// Up to 256 (`CHUNK`) valid elements of one material as columns (a structure of arrays on the
/// stack), for a [`PacketKernel`], and their values.
///
/// The shading points' reader fills it column by column: it sets `len`, `streamed` and the rows
/// `0..len` of every column the kernel reads (the tangents only for the kernels with tangents,
/// the parameters only where `streamed` says so).
pub struct Packet {
    pub(crate) len: usize,
    /// The parameters that have columns; the others are the material's in every row.
    pub(crate) streamed: Streamed,
    pub(crate) index: [u16; CHUNK],
    pub(crate) n: [Column; 3],
    pub(crate) t: [Column; 3],
    /// `l`, or the numbers `u` of the sampler.
    pub(crate) l: [Column; 3],
    pub(crate) v: [Column; 3],
    pub(crate) roughness: Column,
    /// `m` along the bitangent (0: isotropic).
    pub(crate) roughness_y: Column,
    pub(crate) diffuse: [Column; 3],
    pub(crate) specular: [Column; 3],
    /// The values, or the samples' weights.
    value: [Column; 3],
    /// The sampled directions.
    sampled: [Column; 3],
    /// The samples' densities.
    pdf: Column,
    /// The bits of the [`Lobe`] of each row's sample ([`lobe_word`]): only the kernels write
    /// it, with those words only ([`Packet::scatter_samples`] relies on it).
    lobe: Column,
    /// Bit `k % 64` of word `k / 64`: row `k` was rejected by the kernel's checks.
    rejected: [u64; CHUNK / 64],
}

impl Packet {
    /// An empty packet.
    #[must_use]
    pub fn new() -> Self {
        let column = [0.0; CHUNK];
        Self {
            len: 0,
            streamed: Streamed::default(),
            index: [0; CHUNK],
            n: [column; 3],
            t: [column; 3],
            l: [column; 3],
            v: [column; 3],
            roughness: column,
            roughness_y: column,
            diffuse: [column; 3],
            specular: [column; 3],
            value: [column; 3],
            sampled: [column; 3],
            pdf: column,
            lobe: [lobe_word(Lobe::Diffuse); CHUNK],
            rejected: [0; CHUNK / 64],
        }
    }

    /// The rows that the kernel rejected (their values are zero), by their `index`, lowest
    /// row first.
    pub fn rejected(&self) -> impl Iterator<Item = u16> + '_ {
        // Only the set bits are visited: most packets reject nothing.
        let rows = self.rejected.iter().enumerate().flat_map(|(word, &bits)| {
            let mut bits = bits;
            std::iter::from_fn(move || {
                let k = word * 64 + bits.trailing_zeros() as usize;
                bits &= bits.wrapping_sub(1);
                (k < (word + 1) * 64).then_some(k)
            })
        });
        rows.take_while(|&k| k < self.len.min(CHUNK))
            .map(|k| self.index[k])
    }

    /// Writes the value of each element to `out[index]`. `in_order` says that the indices are
    /// consecutive: the values are then stored a vector of `R` at a time.
    ///
    /// # Panics
    /// If an index is not below `out.len()`.
    #[inline(always)]
    pub(crate) fn scatter<R: Memory>(&self, out: &mut [Vec3], in_order: bool) {
        let [r, g, b] = &self.value;
        let len = self.len.min(CHUNK);
        if in_order && len > 0 {
            let first = usize::from(self.index[0]);
            let out = &mut out[first..first + len];
            let whole = len - len % R::LANES;
            for start in (0..whole).step_by(R::LANES) {
                R::store_aos(load_columns(&self.value, start), &mut out[start..]);
            }
            for (k, o) in out.iter_mut().enumerate().skip(whole) {
                *o = Vec3::new(r[k], g[k], b[k]);
            }
        } else {
            for k in 0..len {
                out[usize::from(self.index[k])] = Vec3::new(r[k], g[k], b[k]);
            }
        }
    }

    /// Writes the sample of each element to `out[index]`. `in_order` says that the indices are
    /// consecutive: the samples are then stored a vector of `R` at a time, their eight words
    /// transposed in registers.
    ///
    /// # Panics
    /// If an index is not below `out.len()`.
    #[inline(always)]
    pub(crate) fn scatter_samples<R: Records>(&self, out: &mut [Sample], in_order: bool) {
        let ([x, y, z], [r, g, b]) = (&self.sampled, &self.value);
        let len = self.len.min(CHUNK);
        let whole = if in_order { len - len % R::LANES } else { 0 };
        if whole > 0 {
            let first = usize::from(self.index[0]);
            let out = &mut out[first..first + whole];
            // SAFETY: a `Sample` is eight 4-byte words (`#[repr(C)]`, asserted below), which
            // any `f32` may fill but the last, its `Lobe`: the lobe column that fills it holds
            // the words of lobes only (its documentation).
            let records = unsafe {
                std::slice::from_raw_parts_mut(out.as_mut_ptr().cast::<[f32; 8]>(), out.len())
            };
            for start in (0..whole).step_by(R::LANES) {
                let words = [
                    R::load(&x[start..]),
                    R::load(&y[start..]),
                    R::load(&z[start..]),
                    R::load(&r[start..]),
                    R::load(&g[start..]),
                    R::load(&b[start..]),
                    R::load(&self.pdf[start..]),
                    R::load(&self.lobe[start..]),
                ];
                R::store_records(words, &mut records[start..]);
            }
        }
        for k in whole..len {
            out[usize::from(self.index[k])] = Sample {
                l: Vec3::new(x[k], y[k], z[k]),
                weight: Vec3::new(r[k], g[k], b[k]),
                pdf: self.pdf[k],
                lobe: Lobe::from_u32(self.lobe[k].to_bits()).unwrap_or(Lobe::Diffuse),
            };
        }
    }

    /// Pads the last vector of `lanes` with normal incidence and `material`'s parameters.
    fn pad(&mut self, lanes: usize, material: &Material) {
        let end = self.len.next_multiple_of(lanes).min(CHUNK);
        for k in self.len..end {
            set(&mut self.n, k, Vec3::Z);
            set(&mut self.t, k, Vec3::X);
            set(&mut self.l, k, Vec3::Z);
            set(&mut self.v, k, Vec3::Z);
            self.roughness[k] = material.roughness;
            self.roughness_y[k] = material.roughness_y;
            set(&mut self.diffuse, k, material.diffuse);
            set(&mut self.specular, k, material.specular);
        }
    }
}

impl Default for Packet {
    fn default() -> Self {
        Self::new()
    }
}

/// Which parameters of a [`Packet`] are read from its columns (the others are the material's).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Streamed {
    pub roughness: bool,
    pub roughness_y: bool,
    pub diffuse: bool,
    pub specular: bool,
}

// `Packet::scatter_samples` stores a sample as eight 4-byte words.
const _: () = assert!(size_of::<Sample>() == 32 && align_of::<Sample>() == 4);

/// A [`Lobe`] as the word of a [`Packet`]'s lobe column: its bits.
#[inline(always)]
const fn lobe_word(lobe: Lobe) -> f32 {
    f32::from_bits(lobe as u32)
}

/// Sets the bits `bits` of rows `start..start + 32` (`start` a multiple of the lanes).
#[inline(always)]
fn set_bits(words: &mut [u64; CHUNK / 64], start: usize, bits: u32) {
    words[start / 64] |= u64::from(bits) << (start % 64);
}

/// Writes rows `start..start + R::LANES` of three columns.
#[inline(always)]
pub(crate) fn store_columns<R: Memory>(columns: &mut [Column; 3], start: usize, w: V3<R>) {
    w.x.store(&mut columns[0][start..]);
    w.y.store(&mut columns[1][start..]);
    w.z.store(&mut columns[2][start..]);
}

/// Sets row `k` of three columns.
#[inline(always)]
pub(crate) fn set(columns: &mut [Column; 3], k: usize, w: Vec3) {
    (columns[0][k], columns[1][k], columns[2][k]) = (w.x, w.y, w.z);
}

/// Rows `start..start + R::LANES` of three columns, one per lane.
#[inline(always)]
fn load_columns<R: Memory>(columns: &[Column; 3], start: usize) -> V3<R> {
    V3::new(
        R::load(&columns[0][start..]),
        R::load(&columns[1][start..]),
        R::load(&columns[2][start..]),
    )
}

/// Rows `start..start + R::LANES` of a parameter's column when it is `streamed`, else `own`.
#[inline(always)]
fn parameter<R: Memory>(streamed: bool, column: &Column, start: usize, own: f32) -> R {
    if streamed {
        R::load(&column[start..])
    } else {
        R::splat(own)
    }
}

/// [`parameter`] of three columns.
#[inline(always)]
fn parameters<R: Memory>(streamed: bool, columns: &[Column; 3], start: usize, own: Vec3) -> V3<R> {
    if streamed {
        load_columns(columns, start)
    } else {
        V3::new(R::splat(own.x), R::splat(own.y), R::splat(own.z))
    }
}

/// The loop of a packet kernel, inlined into each compilation: evaluates (`S` false) or
/// samples (`S` true) every row, with tangents when `T`, with the material's energy
/// compensation when `M` (as in `eval_reflection`).
#[inline(always)]
fn run_packet<
    R: Memory,
    const D: u32,
    const G: u32,
    const F: u32,
    const T: bool,
    const S: bool,
    const M: bool,
>(
    material: &Material,
    packet: &mut Packet,
) {
    let material = Material {
        distribution: const_enum(Distribution::from_u32(D)),
        masking: const_enum(Masking::from_u32(G)),
        fresnel: if F == ANY_FRESNEL {
            material.fresnel
        } else {
            const_enum(Fresnel::from_u32(F))
        },
        ..*material
    };
    // The anisotropic lobes of the kernels with tangents are looked up per lane; the kernels
    // without compensation keep `Shared::of` inlined, as `run` does.
    let shared = &if M && !T {
        Shared::with_uniform_rows(&material, !packet.streamed.roughness)
    } else {
        Shared::of(&material)
    };
    let two_sided = material.two_sided();
    packet.pad(R::LANES, &material);
    packet.rejected = [0; CHUNK / 64];
    let (roughness2, zero) = (R::splat(material.roughness2), R::splat(0.0));
    let none = V3::splat(zero);
    let (streamed, own) = (packet.streamed, &material);
    for start in (0..packet.len).step_by(R::LANES) {
        let rows = Rows {
            n: load_columns(&packet.n, start),
            t: if T {
                Some(load_columns(&packet.t, start))
            } else {
                None
            },
            l: load_columns(&packet.l, start),
            v: load_columns(&packet.v, start),
            roughness: parameter::<R>(streamed.roughness, &packet.roughness, start, own.roughness),
            roughness_y: parameter::<R>(
                streamed.roughness_y,
                &packet.roughness_y,
                start,
                own.roughness_y,
            ),
            diffuse: parameters(streamed.diffuse, &packet.diffuse, start, own.diffuse),
            specular: parameters(streamed.specular, &packet.specular, start, own.specular),
        };
        // The rows are checked here, where it costs a few vector operations; a rejected row
        // is computed all the same (its lanes' results are discarded).
        let accepted = hits::accepted(&material, &rows, S);
        let rejected = !R::bits(accepted) & lane_bits(R::LANES.min(packet.len - start));
        set_bits(&mut packet.rejected, start, rejected);
        let params = Params {
            roughness: rows.roughness,
            // An isotropic row's second roughness is its roughness.
            roughness_y: R::select(rows.roughness_y.gt(zero), rows.roughness_y, rows.roughness),
            roughness2,
            diffuse: rows.diffuse,
            specular: rows.specular,
        };
        let value = if S {
            // A rejected row samples normal incidence: its lanes then need no more Newton
            // steps than the others.
            let z = V3::new(zero, zero, R::splat(1.0));
            let (n, v) = (
                V3::select(accepted, rows.n, z),
                V3::select(accepted, rows.v, z),
            );
            let t = rows
                .t
                .map(|t| V3::select(accepted, t, V3::new(R::splat(1.0), zero, zero)));
            let u = V3::select(accepted, rows.l, V3::splat(R::splat(0.5)));
            let s = sample_lanes::<R, M>(&material, &params, shared, n, t, v, u);
            store_columns(&mut packet.sampled, start, s.l);
            R::select(accepted, s.pdf, zero).store(&mut packet.pdf[start..]);
            let diffuse = R::splat(lobe_word(Lobe::Diffuse));
            let lobe = R::select(
                s.specular,
                R::splat(lobe_word(Lobe::Specular)),
                R::select(
                    s.multiscatter,
                    R::splat(lobe_word(Lobe::Multiscatter)),
                    diffuse,
                ),
            );
            R::select(accepted, lobe, diffuse).store(&mut packet.lobe[start..]);
            s.weight
        } else {
            match rows.t {
                Some(t) => {
                    let (geometry, azimuths) =
                        Geometry::with_tangent_lanes(rows.n, t, rows.l, rows.v, two_sided);
                    reflection_value::<R, M>(&material, &params, &geometry, Some(&azimuths), shared)
                }
                None => {
                    let geometry = Geometry::from_lanes(rows.n, rows.l, rows.v, two_sided);
                    reflection_value::<R, M>(&material, &params, &geometry, None, shared)
                }
            }
        };
        store_columns(&mut packet.value, start, V3::select(accepted, value, none));
    }
}

/// The values of the elements `[n, l, v]`, one per lane; zero for lanes that do not reflect
/// (invalid ones included), which evaluate normal incidence in between.
#[inline(always)]
fn eval_lanes<R: Memory, const M: bool>(
    material: &Material,
    params: &Params<R>,
    shared: &Shared,
    [n, l, v]: [V3<R>; 3],
) -> V3<R> {
    let valid = is_valid_lanes(n) & is_valid_lanes(l) & is_valid_lanes(v);
    let geometry = Geometry::from_lanes(n, l, v, material.two_sided());
    let value = reflection_value::<R, M>(material, params, &geometry, None, shared);
    V3::select(valid, value, V3::splat(R::splat(0.0)))
}

/// Whether each lane may reflect: false only where the signs of `n·l` and `n·v` certainly
/// exclude it (one-sided: either negative; two-sided: opposite signs). The dots are taken in
/// f32 with the bound `10⁻⁶ Σ|aᵢbᵢ| + 10⁻³⁷` on their error (rounding is below `3·2⁻²⁴ Σ|aᵢbᵢ|`;
/// the constant covers products that underflow); overflow and NaN give "may".
#[inline(always)]
fn may_reflect<R: Lanes>(n: V3<R>, l: V3<R>, v: V3<R>, two_sided: bool) -> R::Mask {
    let (l_positive, l_negative) = certain_signs(n, l);
    let (v_positive, v_negative) = certain_signs(n, v);
    if two_sided {
        !((l_positive & v_negative) | (l_negative & v_positive))
    } else {
        !(l_negative | v_negative)
    }
}

/// `(a·b > 0 certainly, a·b < 0 certainly)` from the f32 dot product (`may_reflect`).
#[inline(always)]
fn certain_signs<R: Lanes>(a: V3<R>, b: V3<R>) -> (R::Mask, R::Mask) {
    let (x, y, z) = (a.x * b.x, a.y * b.y, a.z * b.z);
    let dot = x + y + z;
    let bound = (x.abs() + y.abs() + z.abs()).mul_add(R::splat(1e-6), R::splat(1e-37));
    (bound.lt(dot), dot.lt(-bound))
}

/// The mask of the first `lanes` bits (`lanes` in `1..=32`).
#[inline(always)]
const fn lane_bits(lanes: usize) -> u32 {
    ((1u64 << lanes) - 1) as u32
}
// The masks of every width a path uses, 32 (two AVX-512 vectors) included.
const _: () = assert!(lane_bits(1) == 1 && lane_bits(16) == 0xffff && lane_bits(32) == u32::MAX);

/// The floating-point environment the kernels run in: the processor's default (round to
/// nearest, exceptions masked, subnormals neither flushed nor treated as zero). Set for the life
/// of the value when the caller's differs, and the caller's restored on drop.
pub(crate) struct FpEnvironment {
    #[cfg(target_arch = "x86_64")]
    saved: Option<u32>,
}

impl FpEnvironment {
    /// MXCSR at power-on: every exception masked, round to nearest, no FTZ or DAZ.
    #[cfg(target_arch = "x86_64")]
    const DEFAULT_MXCSR: u32 = 0x1f80;

    /// Sets the default environment if it is not in force.
    #[inline(always)]
    pub(crate) fn default_for_kernels() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            let mut current = 0u32;
            // SAFETY: stmxcsr stores the 32-bit MXCSR into `current`; SSE is baseline x86-64.
            unsafe {
                std::arch::asm!("stmxcsr [{}]", in(reg) &mut current, options(nostack, preserves_flags));
            }
            // The status flags (bits 0–5) are sticky records of past exceptions: not a setting.
            let saved = (current & !0x3f != Self::DEFAULT_MXCSR).then(|| {
                set_mxcsr(Self::DEFAULT_MXCSR);
                current
            });
            Self { saved }
        }
        #[cfg(not(target_arch = "x86_64"))]
        Self {}
    }
}

impl Drop for FpEnvironment {
    #[inline(always)]
    fn drop(&mut self) {
        #[cfg(target_arch = "x86_64")]
        if let Some(saved) = self.saved {
            set_mxcsr(saved);
        }
    }
}

/// Loads MXCSR.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn set_mxcsr(value: u32) {
    // SAFETY: ldmxcsr loads a 32-bit value with no reserved bit set (the callers pass the default
    // or a value read from MXCSR); the compiled code assumes the default environment, which the
    // kernels establish with it.
    unsafe {
        std::arch::asm!("ldmxcsr [{}]", in(reg) &value, options(nostack, readonly, preserves_flags));
    }
}

/// The enumeration of a const parameter produced by `select` from a valid value.
#[inline(always)]
fn const_enum<T>(value: Option<T>) -> T {
    match value {
        Some(v) => v,
        None => unreachable!("select passes only known enumeration values"),
    }
}
