//! One element at a time, for the per-call functions, on the fastest instruction set the CPU
//! has: the model's one-lane code compiled once more with AVX2 and FMA enabled, chosen as the
//! kernels are ([`active`](super::kernel::active); `COOK_TORRANCE_ISA=portable` keeps the
//! baseline build).
//!
//! The one-lane type multiplies and adds apart (`Lanes::mul_add` is unfused on `f32` and
//! `f64`), and the compiler contracts nothing, so both builds run the same operations and give
//! the same bits (those of the portable kernel). What changes is the encoding (VEX's
//! three-operand instructions need none of the register copies of SSE2's two-operand ones)
//! and the instructions available for the same operations (blends, for one): a single
//! evaluation, a few hundred instructions with little to overlap, runs at the rate the
//! processor retires them (README, Performance).

use crate::model::{self, Geometry, Material, Sample, Terms};
use glam::Vec3;

/// Defines `pub fn $name(args) -> $ret`, which runs `$body(args)` (an `#[inline(always)]`
/// function of the model's one-lane code) compiled for AVX2 and FMA when the active path has
/// them, else as compiled for the baseline.
macro_rules! on_fastest_isa {
    ($(#[$doc:meta])* $name:ident = $body:ident($($arg:ident: $ty:ty),*) -> $ret:ty) => {
        $(#[$doc])*
        #[must_use]
        pub fn $name($($arg: $ty),*) -> $ret {
            /// The body compiled for AVX2 and FMA.
            ///
            /// # Safety
            /// The CPU supports AVX2 and FMA.
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx2,fma")]
            unsafe fn avx2($($arg: $ty),*) -> $ret {
                $body($($arg),*)
            }
            #[cfg(target_arch = "x86_64")]
            if super::kernel::active() != super::kernel::Isa::Portable {
                // SAFETY: every path but the portable one runs on CPUs with AVX2 and FMA
                // (`Isa::is_supported`).
                return unsafe { avx2($($arg),*) };
            }
            $body($($arg),*)
        }
    };
}

on_fastest_isa!(
    /// [`model::eval_terms`] of valid directions (zero or non-finite vectors give meaningless
    /// values), in the tangent frame of `t` when given (a valid tangent for `n`:
    /// [`model::eval_terms_tangent`]).
    eval_terms = eval_terms_lanes(material: &Material, n: Vec3, t: Option<Vec3>, l: Vec3, v: Vec3) -> Terms
);

on_fastest_isa!(
    /// [`model::sample()`], or [`model::sample_tangent`] with `t`.
    sample = sample_lanes(material: &Material, n: Vec3, t: Option<Vec3>, v: Vec3, u: [f32; 3]) -> Sample
);

on_fastest_isa!(
    /// [`model::pdf`], or [`model::pdf_tangent`] with `t`.
    pdf = pdf_lanes(material: &Material, n: Vec3, t: Option<Vec3>, l: Vec3, v: Vec3) -> f32
);

/// The body of [`eval_terms`]: the geometry without the validity checks (the caller made
/// them), and the model.
#[inline(always)]
fn eval_terms_lanes(material: &Material, n: Vec3, t: Option<Vec3>, l: Vec3, v: Vec3) -> Terms {
    let two_sided = material.two_sided();
    match t {
        None => {
            let geometry = Geometry::from_directions(n, l, v, two_sided);
            model::eval_geometry(material, &geometry, None)
        }
        Some(t) => {
            let (geometry, azimuths) =
                Geometry::with_tangent_lanes(n.into(), t.into(), l.into(), v.into(), two_sided);
            model::eval_geometry(material, &geometry, Some(&azimuths))
        }
    }
}

/// The body of [`sample`].
#[inline(always)]
fn sample_lanes(material: &Material, n: Vec3, t: Option<Vec3>, v: Vec3, u: [f32; 3]) -> Sample {
    match t {
        None => model::sample(material, n, v, u),
        Some(t) => model::sample_tangent(material, n, t, v, u),
    }
}

/// The body of [`pdf`].
#[inline(always)]
fn pdf_lanes(material: &Material, n: Vec3, t: Option<Vec3>, l: Vec3, v: Vec3) -> f32 {
    match t {
        None => model::pdf(material, n, l, v),
        Some(t) => model::pdf_tangent(material, n, t, l, v),
    }
}
