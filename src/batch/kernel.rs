//! The batch kernel: the model's own formulas in a loop over elements, monomorphized for each
//! form × distribution × masking × Fresnel, and for a grey index (the same in the three
//! channels, so that Fresnel is evaluated once) or not — so that no element branches on the
//! material — and compiled three times: for baseline x86-64 (SSE2), for AVX2 + FMA and for
//! AVX-512, so that the compiler vectorizes the loop for each. The path is chosen once per
//! process ([`active`]).
//!
//! Elements go through in blocks of 64, in two passes: the geometry
//! ([`Geometry::from_directions`], in f64: 8 lanes per AVX-512 vector) into a structure of
//! arrays, then the model (in f32: 16 lanes). Each loop is vectorized at its own width, and
//! the second reads its inputs contiguously whatever the caller's layout. Arrays of structures,
//! structures of arrays and gathered elements ([`Directions`]) are read, and the values written
//! ([`Values`]), block by block; the last, partial block is padded rather than left to a
//! scalar remainder loop.
//!
//! Every formula stays in [`crate::model`], written once: the kernel only arranges the loop.
//! What makes that loop vectorizable is in the model too: branch-free `exp`, `ln` and `erfc`
//! ([`crate::model::math`]) instead of calls into libm, a reciprocal square root from
//! multiplications only, and guards written as selects.

use super::{RgbSlicesMut, Vec3Slices};
use crate::model::{
    Distribution, Form, Fresnel, Geometry, Masking, Material, eval_geometry_channels, is_grey,
    is_valid_direction,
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

    /// `n`, `l` and `v` of elements `start..start + len` into the first `len` entries of
    /// `dst[0]`, `dst[1]` and `dst[2]`.
    #[inline(always)]
    fn copy_to(&self, start: usize, len: usize, dst: &mut [[Vec3; BLOCK]; 3]) {
        let range = start..start + len;
        let [dn, dl, dv] = dst;
        let (dn, dl, dv) = (&mut dn[..len], &mut dl[..len], &mut dv[..len]);
        match self {
            Directions::Aos { n, l, v } => {
                dn.copy_from_slice(&n[range.clone()]);
                dl.copy_from_slice(&l[range.clone()]);
                dv.copy_from_slice(&v[range]);
            }
            Directions::Soa { n, l, v } => {
                for k in 0..len {
                    (dn[k], dl[k], dv[k]) = (n.get(start + k), l.get(start + k), v.get(start + k));
                }
            }
            Directions::Gather { n, l, v, index } => {
                for (k, &e) in index[range].iter().enumerate() {
                    let e = usize::from(e);
                    (dn[k], dl[k], dv[k]) = (n[e], l[e], v[e]);
                }
            }
        }
    }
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

    /// Writes `values` to elements `start..start + values.len()`.
    #[inline(always)]
    fn write(&mut self, start: usize, values: &[Vec3]) {
        let range = start..start + values.len();
        match self {
            Values::Aos(out) => out[range].copy_from_slice(values),
            Values::Soa(out) => {
                let (r, g, b) = (
                    &mut out.r[range.clone()],
                    &mut out.g[range.clone()],
                    &mut out.b[range],
                );
                for (((rgb, r), g), b) in values.iter().zip(r).zip(g).zip(b) {
                    (*r, *g, *b) = (rgb.x, rgb.y, rgb.z);
                }
            }
            Values::Scatter { out, index } => {
                for (rgb, &e) in values.iter().zip(&index[range]) {
                    out[usize::from(e)] = *rgb;
                }
            }
        }
    }
}

/// The kernel for `material`'s enumerations on path `isa` (which must be supported).
#[must_use]
pub fn select(isa: Isa, material: &Material) -> Kernel {
    match material.form {
        Form::Physical => by_distribution::<{ Form::Physical as u32 }>(isa, material),
        Form::Tog1982 => by_distribution::<{ Form::Tog1982 as u32 }>(isa, material),
        Form::Lecture => by_distribution::<{ Form::Lecture as u32 }>(isa, material),
    }
}

fn by_distribution<const FORM: u32>(isa: Isa, material: &Material) -> Kernel {
    match material.distribution {
        Distribution::Beckmann => {
            by_masking::<FORM, { Distribution::Beckmann as u32 }>(isa, material)
        }
        Distribution::Ggx => by_masking::<FORM, { Distribution::Ggx as u32 }>(isa, material),
        Distribution::BlinnPhong => {
            by_masking::<FORM, { Distribution::BlinnPhong as u32 }>(isa, material)
        }
    }
}

fn by_masking<const FORM: u32, const D: u32>(isa: Isa, material: &Material) -> Kernel {
    match material.masking {
        Masking::VCavity => by_fresnel::<FORM, D, { Masking::VCavity as u32 }>(isa, material),
        Masking::Smith => by_fresnel::<FORM, D, { Masking::Smith as u32 }>(isa, material),
    }
}

fn by_fresnel<const FORM: u32, const D: u32, const G: u32>(
    isa: Isa,
    material: &Material,
) -> Kernel {
    match material.fresnel {
        Fresnel::Dielectric => {
            by_channels::<FORM, D, G, { Fresnel::Dielectric as u32 }>(isa, material)
        }
        Fresnel::Conductor => {
            by_channels::<FORM, D, G, { Fresnel::Conductor as u32 }>(isa, material)
        }
        Fresnel::Schlick => by_channels::<FORM, D, G, { Fresnel::Schlick as u32 }>(isa, material),
        // F = 1 does not look at the index.
        Fresnel::One => by_isa::<FORM, D, G, { Fresnel::One as u32 }, false>(isa),
    }
}

/// A grey index (the same in the three channels) gets a kernel that evaluates Fresnel once.
fn by_channels<const FORM: u32, const D: u32, const G: u32, const F: u32>(
    isa: Isa,
    material: &Material,
) -> Kernel {
    if is_grey(material.eta, material.k) {
        by_isa::<FORM, D, G, F, true>(isa)
    } else {
        by_isa::<FORM, D, G, F, false>(isa)
    }
}

fn by_isa<const FORM: u32, const D: u32, const G: u32, const F: u32, const GREY: bool>(
    isa: Isa,
) -> Kernel {
    match isa {
        Isa::Portable => portable::<FORM, D, G, F, GREY>,
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 => avx2::<FORM, D, G, F, GREY>,
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 => avx512::<FORM, D, G, F, GREY>,
        #[cfg(not(target_arch = "x86_64"))]
        _ => portable::<FORM, D, G, F, GREY>,
    }
}

/// Defines a kernel entry point that compiles [`run`] for a set of target features.
macro_rules! kernel_for {
    ($(#[$attr:meta])* $name:ident, $safety:literal) => {
        #[doc = concat!("# Safety\n", $safety)]
        $(#[$attr])*
        unsafe fn $name<
            const FORM: u32,
            const D: u32,
            const G: u32,
            const F: u32,
            const GREY: bool,
        >(
            material: &Material,
            directions: Directions<'_>,
            values: Values<'_>,
        ) -> usize {
            run::<FORM, D, G, F, GREY>(material, directions, values)
        }
    };
}

kernel_for!(
    portable,
    "None beyond [`Kernel`]'s contract; `unsafe` only to share its type."
);
kernel_for!(
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    avx2,
    "The CPU supports AVX2 and FMA."
);
kernel_for!(
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512vl,avx512dq,avx512bw,avx2,fma")]
    avx512,
    "The CPU supports AVX-512 F, VL, DQ and BW, AVX2 and FMA."
);

/// The loop itself, inlined into each of the three compilations.
#[inline(always)]
fn run<const FORM: u32, const D: u32, const G: u32, const F: u32, const GREY: bool>(
    material: &Material,
    directions: Directions<'_>,
    mut values: Values<'_>,
) -> usize {
    // The enumerations become constants: every `match` on them in the model folds away.
    let material = Material {
        form: const_enum(Form::from_u32(FORM)),
        distribution: const_enum(Distribution::from_u32(D)),
        masking: const_enum(Masking::from_u32(G)),
        fresnel: const_enum(Fresnel::from_u32(F)),
        ..*material
    };
    let count = directions.len();
    assert_eq!(
        count,
        values.len(),
        "directions and values differ in length"
    );
    let two_sided = material.two_sided();
    let mut invalid = 0;
    let mut block = GeometryBlock::default();
    let mut rgb = [Vec3::ZERO; BLOCK];
    for start in (0..count).step_by(BLOCK) {
        let len = BLOCK.min(count - start);
        invalid += match full_block(&directions, start) {
            Some(FullBlock::Aos(n, l, v)) => block.fill(two_sided, |k| (n[k], l[k], v[k])),
            Some(FullBlock::Soa(n, l, v)) => block.fill(two_sided, |k| {
                let at = |w: &[&[f32; BLOCK]; 3]| Vec3::new(w[0][k], w[1][k], w[2][k]);
                (at(&n), at(&l), at(&v))
            }),
            // A gathered block, or the last, partial one: copied, and padded with a valid
            // configuration (normal incidence) whose values are dropped, since a loop's scalar
            // remainder would cost as much as a whole vector pass.
            None => {
                let mut padded = [[Vec3::Z; BLOCK]; 3];
                directions.copy_to(start, len, &mut padded);
                let [n, l, v] = &padded;
                block.fill(two_sided, |k| (n[k], l[k], v[k]))
            }
        };
        for (k, rgb) in rgb.iter_mut().enumerate() {
            let value = eval_geometry_channels(&material, &block.get(k), GREY).total();
            *rgb = if block.valid[k] { value } else { Vec3::ZERO };
        }
        values.write(start, &rgb[..len]);
    }
    invalid
}

/// A whole block of directions, as fixed-size arrays (so that its loops have no bounds checks).
enum FullBlock<'a> {
    Aos(&'a [Vec3; BLOCK], &'a [Vec3; BLOCK], &'a [Vec3; BLOCK]),
    Soa(
        [&'a [f32; BLOCK]; 3],
        [&'a [f32; BLOCK]; 3],
        [&'a [f32; BLOCK]; 3],
    ),
}

/// The block of elements `start..start + BLOCK`, if they all exist.
#[inline(always)]
fn full_block<'a>(directions: &Directions<'a>, start: usize) -> Option<FullBlock<'a>> {
    let aos = |w: &'a [Vec3]| w.get(start..start + BLOCK)?.try_into().ok();
    let soa = |w: &Vec3Slices<'a>| -> Option<[&'a [f32; BLOCK]; 3]> {
        let coordinate = |c: &'a [f32]| c.get(start..start + BLOCK)?.try_into().ok();
        Some([coordinate(w.x)?, coordinate(w.y)?, coordinate(w.z)?])
    };
    match directions {
        Directions::Aos { n, l, v } => Some(FullBlock::Aos(aos(n)?, aos(l)?, aos(v)?)),
        Directions::Soa { n, l, v } => Some(FullBlock::Soa(soa(n)?, soa(l)?, soa(v)?)),
        Directions::Gather { .. } => None,
    }
}

/// Elements per block of [`GeometryBlock`]: batches evaluate this many elements at a time.
pub(crate) const BLOCK: usize = 64;

/// The geometry of up to [`BLOCK`] elements as a structure of arrays. The kernel works in two
/// passes over a block: the geometry in f64 (8 lanes per AVX-512 vector), then the model in f32
/// (16 lanes), each loop vectorized at its own width.
#[derive(Clone, Copy)]
struct GeometryBlock {
    cos_theta_i: [f32; BLOCK],
    cos_theta_o: [f32; BLOCK],
    cos_theta_m: [f32; BLOCK],
    cos_theta_d: [f32; BLOCK],
    cos_theta_d_lo: [f32; BLOCK],
    sin2_theta_i: [f32; BLOCK],
    sin2_theta_o: [f32; BLOCK],
    sin2_theta_m: [f32; BLOCK],
    valid: [bool; BLOCK],
}

impl Default for GeometryBlock {
    fn default() -> Self {
        Self {
            cos_theta_i: [0.0; BLOCK],
            cos_theta_o: [0.0; BLOCK],
            cos_theta_m: [0.0; BLOCK],
            cos_theta_d: [0.0; BLOCK],
            cos_theta_d_lo: [0.0; BLOCK],
            sin2_theta_i: [0.0; BLOCK],
            sin2_theta_o: [0.0; BLOCK],
            sin2_theta_m: [0.0; BLOCK],
            valid: [false; BLOCK],
        }
    }
}

impl GeometryBlock {
    /// Computes every entry from `directions(k) = (n, l, v)`; returns how many elements are
    /// invalid.
    #[inline(always)]
    fn fill(&mut self, two_sided: bool, directions: impl Fn(usize) -> (Vec3, Vec3, Vec3)) -> usize {
        let mut invalid = 0;
        for k in 0..BLOCK {
            let (n, l, v) = directions(k);
            let g = Geometry::from_directions(n, l, v, two_sided);
            self.cos_theta_i[k] = g.cos_theta_i;
            self.cos_theta_o[k] = g.cos_theta_o;
            self.cos_theta_m[k] = g.cos_theta_m;
            self.cos_theta_d[k] = g.cos_theta_d;
            self.cos_theta_d_lo[k] = g.cos_theta_d_lo;
            self.sin2_theta_i[k] = g.sin2_theta_i;
            self.sin2_theta_o[k] = g.sin2_theta_o;
            self.sin2_theta_m[k] = g.sin2_theta_m;
            let valid = is_valid_direction(n) & is_valid_direction(l) & is_valid_direction(v);
            self.valid[k] = valid;
            invalid += usize::from(!valid);
        }
        invalid
    }

    /// Entry `k`.
    #[inline(always)]
    fn get(&self, k: usize) -> Geometry {
        Geometry {
            cos_theta_i: self.cos_theta_i[k],
            cos_theta_o: self.cos_theta_o[k],
            cos_theta_m: self.cos_theta_m[k],
            cos_theta_d: self.cos_theta_d[k],
            cos_theta_d_lo: self.cos_theta_d_lo[k],
            sin2_theta_i: self.sin2_theta_i[k],
            sin2_theta_o: self.sin2_theta_o[k],
            sin2_theta_m: self.sin2_theta_m[k],
        }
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
