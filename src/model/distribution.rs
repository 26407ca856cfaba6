//! Microfacet normal distributions `D_n` (area-normalized: `∫ D_n(h) (n·h) dω_h = 1`) and the
//! Smith `Λ` function that belongs to each.
//!
//! - Beckmann: `D_n = exp(−tan²θ_m/m²) / (π m² cos⁴θ_m)` (Beckmann & Spizzichino 1963, as used
//!   by Cook & Torrance 1982 and normalized by Walter et al. 2007, eq. 25);
//!   `Λ = (erf(a) − 1)/2 + exp(−a²)/(2a√π)`, `a = 1/(m tanθ)` (Walter et al. 2007, eq. 27).
//! - GGX / Trowbridge–Reitz: `D_n = m² / (π cos⁴θ_m (m² + tan²θ_m)²)` (Walter et al. 2007,
//!   eq. 33); `Λ = (√(1 + m² tan²θ) − 1)/2` (Heitz 2014, eq. 72).
//! - Blinn–Phong: `D_n = (e + 2)/(2π) cos^e θ_m`, `e = max(0, 2/m² − 2)` (Blinn 1977;
//!   normalization and the Beckmann match from Walter et al. 2007, §5.2); `Λ` is Beckmann's with
//!   `m = √(2/(e + 2))`.
//!
//! Every function takes `cos θ` and `sin²θ` rather than `tan²θ`: the forms below stay finite at
//! the horizon, where `tan²θ` overflows.

use super::material::Distribution;
use super::math::{FRAC_1_SQRT_PI, erfcx, exp, ln, ln_1p, sqr};
use crate::lanes::Lanes;
use std::f32::consts::{FRAC_1_PI, PI};

/// `exp(−x)` for `x` beyond this is below `f32`'s smallest normal: Beckmann's `D` is then zero to
/// `f32` precision (below 1e-10 of its peak for any clamped roughness).
const MAX_BECKMANN_EXPONENT: f32 = 87.0;

/// Blinn–Phong's exponent `e = 2/m² − 2` for the squared roughness `m2 = m²`, 0 for `m >= 1`.
#[inline(always)]
#[must_use]
pub fn blinn_phong_exponent<R: Lanes>(m2: R) -> R {
    (R::splat(2.0) / m2 - 2.0).max(R::splat(0.0))
}

impl Distribution {
    /// `D_n(θ_m)` for the squared roughness `m2 = m² > 0`, given `cos θ_m > 0` and `sin²θ_m`.
    #[inline(always)]
    #[must_use]
    pub fn d<R: Lanes>(self, m2: R, cos_theta_m: R, sin2_theta_m: R) -> R {
        let cos2_theta_m = sqr(cos_theta_m);
        match self {
            Distribution::Beckmann => {
                // One division: r = 1/(m² cos²θ), tan²θ/m² = sin²θ·r, 1/(m² cos⁴θ) = m²r².
                let r = (m2 * cos2_theta_m).recip();
                let x = sin2_theta_m * r;
                let d = exp(-x) * (m2 * sqr(r) * FRAC_1_PI);
                // Far in the tail exp underflows and r² may overflow: 0 rather than 0·∞.
                R::select(x.lt(R::splat(MAX_BECKMANN_EXPONENT)), d, R::splat(0.0))
            }
            // cos⁴θ (m² + tan²θ)² = (m² cos²θ + sin²θ)²: no tangent, finite at the horizon.
            Distribution::Ggx => m2 / (sqr(m2 * cos2_theta_m + sin2_theta_m) * PI),
            Distribution::BlinnPhong => {
                let e = blinn_phong_exponent(m2);
                // cos^e amplifies the rounding of cos θ_m e-fold; near the peak take ln cos from
                // sin², which keeps its relative precision there.
                let ln_cos = R::select(
                    cos2_theta_m.gt(R::splat(0.5)),
                    ln_1p(-sin2_theta_m) * 0.5,
                    ln(cos_theta_m),
                );
                (e + 2.0) / R::splat(2.0 * PI) * exp(e * ln_cos)
            }
        }
    }

    /// Smith's `Λ(θ)` for the squared roughness `m2 = m² > 0`, given `cos θ > 0` and `sin²θ`.
    #[inline(always)]
    #[must_use]
    pub fn lambda<R: Lanes>(self, m2: R, cos_theta: R, sin2_theta: R) -> R {
        let m2_sin2 = m2 * sin2_theta;
        match self {
            Distribution::Beckmann => beckmann_lambda(m2_sin2, cos_theta),
            // (√(1 + m² tan²θ) − 1)/2 rewritten without the cancellation near θ = 0:
            // m² sin²θ / (2 cos θ (√(cos²θ + m² sin²θ) + cos θ)).
            Distribution::Ggx => {
                m2_sin2 / (cos_theta * 2.0 * ((sqr(cos_theta) + m2_sin2).sqrt() + cos_theta))
            }
            Distribution::BlinnPhong => {
                let m2_beckmann = R::splat(2.0) / (blinn_phong_exponent(m2) + 2.0);
                beckmann_lambda(m2_beckmann * sin2_theta, cos_theta)
            }
        }
    }
}

/// Beckmann's exact `Λ = (exp(−a²)/(a√π) − erfc(a))/2 = exp(−a²)(1/(a√π) − erfcx(a))/2`,
/// `a = cos θ/(m sin θ)`, with one `exp` for both terms; given `m2_sin2 = m² sin²θ`.
#[inline(always)]
fn beckmann_lambda<R: Lanes>(m2_sin2: R, cos_theta: R) -> R {
    // One division for a and 1/a: r = 1/(m sin θ cos θ), a = cos²θ·r, 1/a = m² sin²θ·r. At
    // θ = 0 the floor keeps r finite: a is huge, 1/a = 0 and both terms vanish, as they should.
    let r = (m2_sin2.sqrt() * cos_theta)
        .max(R::splat(f32::MIN_POSITIVE))
        .recip();
    // Beyond a = 1e4 the term e^{−a²} is 0 whatever a is; the limit keeps erfcx(a) ≈ 1/(a√π)
    // normal (at θ = 0, a ≈ 1e38 would make it subnormal, and slow).
    let a = (sqr(cos_theta) * r).min(R::splat(1e4));
    let recip_a = m2_sin2 * r;
    // Λ >= 0; the difference of two nearly equal tails can round below.
    exp(-a * a) * 0.5 * (recip_a * FRAC_1_SQRT_PI - erfcx(a)).max(R::splat(0.0))
}
