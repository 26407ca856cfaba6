//! The batch kernel: the model's own formulas in a loop over elements, monomorphized for each
//! form × distribution × masking × Fresnel (so that no element branches on the material's
//! enumerations) and compiled three times — for baseline x86-64 (SSE2), for AVX2 + FMA and for
//! AVX-512 — so that the compiler vectorizes the loop for each. The path is chosen once per
//! process ([`active`]).
//!
//! Every formula stays in [`crate::model`], written once: the kernel only arranges the loop.
//! What makes that loop vectorizable is in the model too: branch-free `exp`, `ln` and `erfc`
//! ([`crate::model::math`]) instead of calls into libm, and guards written as selects.

use crate::model::{
    Distribution, Form, Fresnel, Geometry, Masking, Material, eval_geometry, is_valid_direction,
};
use glam::Vec3;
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

    /// The name used by `COOK_TORRANCE_ISA` and `cook_torrance_isa_name`.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Isa::Portable => "portable",
            Isa::Avx2 => "avx2",
            Isa::Avx512 => "avx512",
        }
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
/// zero, and returns how many there were. The four slices have one length.
pub type Kernel = unsafe fn(&Material, &[Vec3], &[Vec3], &[Vec3], &mut [Vec3]) -> usize;

/// The kernel for `m`'s enumerations on path `isa` (which must be supported).
#[must_use]
pub fn select(isa: Isa, m: &Material) -> Kernel {
    match m.form {
        Form::Physical => by_distribution::<{ Form::Physical as u32 }>(isa, m),
        Form::Tog1982 => by_distribution::<{ Form::Tog1982 as u32 }>(isa, m),
        Form::Lecture => by_distribution::<{ Form::Lecture as u32 }>(isa, m),
    }
}

fn by_distribution<const FORM: u32>(isa: Isa, m: &Material) -> Kernel {
    match m.distribution {
        Distribution::Beckmann => by_masking::<FORM, { Distribution::Beckmann as u32 }>(isa, m),
        Distribution::Ggx => by_masking::<FORM, { Distribution::Ggx as u32 }>(isa, m),
        Distribution::BlinnPhong => by_masking::<FORM, { Distribution::BlinnPhong as u32 }>(isa, m),
    }
}

fn by_masking<const FORM: u32, const D: u32>(isa: Isa, m: &Material) -> Kernel {
    match m.masking {
        Masking::VCavity => by_fresnel::<FORM, D, { Masking::VCavity as u32 }>(isa, m),
        Masking::Smith => by_fresnel::<FORM, D, { Masking::Smith as u32 }>(isa, m),
    }
}

fn by_fresnel<const FORM: u32, const D: u32, const G: u32>(isa: Isa, m: &Material) -> Kernel {
    match m.fresnel {
        Fresnel::Dielectric => by_isa::<FORM, D, G, { Fresnel::Dielectric as u32 }>(isa),
        Fresnel::Conductor => by_isa::<FORM, D, G, { Fresnel::Conductor as u32 }>(isa),
        Fresnel::Schlick => by_isa::<FORM, D, G, { Fresnel::Schlick as u32 }>(isa),
        Fresnel::One => by_isa::<FORM, D, G, { Fresnel::One as u32 }>(isa),
    }
}

fn by_isa<const FORM: u32, const D: u32, const G: u32, const F: u32>(isa: Isa) -> Kernel {
    match isa {
        Isa::Portable => portable::<FORM, D, G, F>,
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 => avx2::<FORM, D, G, F>,
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 => avx512::<FORM, D, G, F>,
        #[cfg(not(target_arch = "x86_64"))]
        _ => portable::<FORM, D, G, F>,
    }
}

/// Defines a kernel entry point that compiles [`run`] for a set of target features.
macro_rules! kernel_for {
    ($(#[$attr:meta])* $name:ident, $safety:literal) => {
        #[doc = concat!("# Safety\n", $safety)]
        $(#[$attr])*
        unsafe fn $name<const FORM: u32, const D: u32, const G: u32, const F: u32>(
            m: &Material,
            n: &[Vec3],
            l: &[Vec3],
            v: &[Vec3],
            out: &mut [Vec3],
        ) -> usize {
            run::<FORM, D, G, F>(m, n, l, v, out)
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
fn run<const FORM: u32, const D: u32, const G: u32, const F: u32>(
    m: &Material,
    n: &[Vec3],
    l: &[Vec3],
    v: &[Vec3],
    out: &mut [Vec3],
) -> usize {
    // The enumerations become constants: every `match` on them in the model folds away.
    let m = Material {
        form: const_enum(Form::from_u32(FORM)),
        distribution: const_enum(Distribution::from_u32(D)),
        masking: const_enum(Masking::from_u32(G)),
        fresnel: const_enum(Fresnel::from_u32(F)),
        ..*m
    };
    let count = out.len();
    let (n, l, v) = (&n[..count], &l[..count], &v[..count]);
    let two_sided = m.two_sided();
    let mut invalid = 0;
    for i in 0..count {
        let (n, l, v) = (n[i], l[i], v[i]);
        let valid = is_valid_direction(n) & is_valid_direction(l) & is_valid_direction(v);
        let value = eval_geometry(&m, &Geometry::from_directions(n, l, v, two_sided)).total();
        out[i] = if valid { value } else { Vec3::ZERO };
        invalid += usize::from(!valid);
    }
    invalid
}

/// The enumeration of a const parameter produced by `select` from a valid value.
#[inline(always)]
fn const_enum<T>(value: Option<T>) -> T {
    match value {
        Some(v) => v,
        None => unreachable!("select passes only known enumeration values"),
    }
}
