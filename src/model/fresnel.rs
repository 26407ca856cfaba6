//! Fresnel reflectance, unpolarized, per channel, at `c = v·h`.
//!
//! - Dielectric: `F = ½ (g−c)²/(g+c)² · (1 + [c(g+c)−1]²/[c(g−c)+1]²)` with Cook & Torrance's
//!   `g = η cos θ_t`, `g² = η² + c² − 1` (`eta2_cos2_t` in the code, where `g` is the masking `G`),
//!   `F = 1` when `g² < 0` or `c = 0` (Cook & Torrance 1982, §"The Fresnel term"; Walter et al.
//!   2007, eq. 22).
//! - Conductor: the exact reflectance of a complex index `η + i k` from the *s* and *p*
//!   amplitudes of the complex Snell law (Born & Wolf, *Principles of Optics*, §14.2).
//! - Schlick 1994: `F0 + (1 − F0)(1 − c)⁵`, `F0 = ((η−1)² + k²)/((η+1)² + k²)`.

use super::material::Fresnel;
use super::math::{pow5, sqr};
use crate::lanes::{Lanes, V3, WideLanes};
use glam::Vec3;

/// `η` and `k` are evaluated clamped to `[MIN_INDEX, MAX_INDEX]` (`k` from 0): no material comes
/// near, and inside it the squares and products below cannot overflow or underflow.
const MIN_INDEX: f32 = 1e-3;
const MAX_INDEX: f32 = 1e3;

impl Fresnel {
    /// `F` per channel at `cos_theta = v·h` in `(0, 1]`, for index `eta + i k`.
    #[inline(always)]
    #[must_use]
    pub fn eval(self, cos_theta: f32, eta: Vec3, k: Vec3) -> Vec3 {
        self.eval_channels(cos_theta, 0.0, eta, k, is_grey(eta, k))
            .to_vec3()
    }

    /// [`Fresnel::eval`] at the cosine `cos_theta + cos_theta_lo` (the f32 cosine and what it
    /// leaves of a more precise one) of each lane, told whether the three channels share one
    /// index (`grey == is_grey(eta, k)`, which the caller may know once for many evaluations):
    /// then `F` is evaluated once, with the same result.
    #[inline(always)]
    #[must_use]
    pub(crate) fn eval_channels<R: Lanes>(
        self,
        cos_theta: R,
        cos_theta_lo: R,
        eta: Vec3,
        k: Vec3,
        grey: bool,
    ) -> V3<R> {
        let eta = eta.clamp(Vec3::splat(MIN_INDEX), Vec3::splat(MAX_INDEX));
        let k = k.clamp(Vec3::ZERO, Vec3::splat(MAX_INDEX));
        let (c, c_lo) = (cos_theta, cos_theta_lo);
        // Once for all three channels when grey.
        if grey {
            return V3::splat(self.channel(c, c_lo, eta.x, k.x));
        }
        V3::new(
            self.channel(c, c_lo, eta.x, k.x),
            self.channel(c, c_lo, eta.y, k.y),
            self.channel(c, c_lo, eta.z, k.z),
        )
    }

    /// `F` of one channel of index `eta + i k` at the cosine `c + c_lo`.
    #[inline(always)]
    fn channel<R: Lanes>(self, c: R, c_lo: R, eta: f32, k: f32) -> R {
        match self {
            Fresnel::Dielectric => dielectric(c, c_lo, eta),
            Fresnel::Conductor => conductor(c, eta, k),
            Fresnel::Schlick => schlick(c, R::splat(reflectance_at_normal(eta, k))),
            Fresnel::One => R::splat(1.0),
        }
    }
}

/// Whether the index `eta + i k` is the same in the three channels.
#[inline(always)]
#[must_use]
pub fn is_grey(eta: Vec3, k: Vec3) -> bool {
    eta.x == eta.y && eta.y == eta.z && k.x == k.y && k.y == k.z
}

/// `F0 = ((η−1)² + k²)/((η+1)² + k²)`, the reflectance at normal incidence.
#[inline(always)]
#[must_use]
pub fn reflectance_at_normal(eta: f32, k: f32) -> f32 {
    (sqr(eta - 1.0) + sqr(k)) / (sqr(eta + 1.0) + sqr(k))
}

/// The dielectric Fresnel term of Cook & Torrance at the cosine `c + c_lo` (`c_lo` what the
/// f32 `c` leaves of a more precise cosine, 0 when `c` is exact).
#[inline(always)]
#[must_use]
pub fn dielectric<R: Lanes>(c: R, c_lo: R, eta: f32) -> R {
    // (η−1)(η+1) rather than η² − 1: exact-ish for η close to 1, where F is tiny.
    let eta2_minus_1 = (eta - 1.0) * (eta + 1.0);
    // g² = η² − sin²θ cancels near the critical angle of η < 1, where F is steep in g: in f64,
    // from the precise cosine (an f32 c alone would be off by up to 3e-8 in g²).
    let (c64, eta64) = (c.widen() + c_lo.widen(), f64::from(eta));
    let eta2_cos2_t = (c64 * c64 + (eta64 - 1.0) * (eta64 + 1.0)).narrow();
    // With p = g + c, g − c = (η² − 1)/p (no cancellation of a subtraction) and
    // q = p·[c(g − c) + 1] = c(η² − 1) + p: (g − c)/(g + c) = (η² − 1)/p² and
    // [c(g + c) − 1]/[c(g − c) + 1] = (cp − 1)p/q, two divisions.
    let p = eta2_cos2_t.sqrt() + c;
    let q = c * eta2_minus_1 + p;
    // p² underflows only for η = 1 and c < 1e-19, where the term is 0 (not 0/0).
    let ratio = R::splat(eta2_minus_1) / sqr(p).max(R::splat(f32::MIN_POSITIVE));
    let a = (c * p - 1.0) * p / q;
    let f = sqr(ratio) * 0.5 * (sqr(a) + 1.0);
    // Total internal reflection, and grazing incidence, reflect everything. (g² = 0 with c > 0
    // is the critical angle, where the formula gives 1, or η = 1 with c² underflowing, where it
    // gives 0.)
    let total = eta2_cos2_t.lt(R::splat(0.0)) | c.le(R::splat(0.0));
    R::select(total, R::splat(1.0), f)
}

/// The exact conductor Fresnel term for the complex index `ñ = η + i k`.
///
/// With `w = ñ cos θ_t = √(ñ² − sin²θ)`, `r_s = (c − w)/(c + w)` and
/// `r_p = (ñ²c − w)/(ñ²c + w)`. Both numerators are rewritten free of cancellation,
/// `c − w = (1 − ñ²)/(c + w)` and `ñ²c − w = (ñ² − 1)((ñ² + 1)c² − 1)/(ñ²c + w)`, so that
/// `F = ½ |ñ² − 1|² (1/|c + w|⁴ + |(ñ² + 1)c² − 1|²/|ñ²c + w|⁴)`: a sum of squares, accurate
/// even where `F` is small (`ñ` close to 1).
#[inline(always)]
#[must_use]
pub fn conductor<R: Lanes>(c: R, eta: f32, k: f32) -> R {
    // Below 1e-6, F is within ~1e-5 of its limit and |c + w|⁴ could underflow.
    let c = c.max(R::splat(1e-6));
    let c2 = sqr(c);
    let two_eta_k = 2.0 * eta * k;
    // ñ² − 1 = u + 2iηk, with η² − 1 formed without cancellation.
    let u = (eta - 1.0) * (eta + 1.0) - sqr(k);
    // z = ñ² − sin²θ = (u + c²) + 2iηk and w = √z = a + ib, each part from the stable branch.
    let re_z = c2 + u;
    // |z|: both parts stay below ~1e6 for the clamped indices, so no overflow.
    let abs_z = (sqr(re_z) + sqr(two_eta_k)).sqrt();
    let (a_pos, b_neg) = (((abs_z + re_z) * 0.5).sqrt(), ((abs_z - re_z) * 0.5).sqrt());
    let positive = re_z.ge(R::splat(0.0));
    let a = R::select(positive, a_pos, other_part(two_eta_k, b_neg));
    let b = R::select(positive, other_part(two_eta_k, a_pos), b_neg);
    let c_plus_w = sqr(c + a) + sqr(b);
    let n2c_plus_w = sqr(c * (u + 1.0) + a) + sqr(c * two_eta_k + b);
    let brewster = sqr(c2 * (u + 2.0) - 1.0) + sqr(c2 * two_eta_k);
    let f =
        (sqr(c_plus_w).recip() + brewster / sqr(n2c_plus_w)) * (0.5 * (sqr(u) + sqr(two_eta_k)));
    // Near grazing incidence F → 1, and rounding can overshoot it by an ulp.
    f.min(R::splat(1.0))
}

/// The part of `w = a + ib` (`2ab = two_eta_k`) that is not `part`: `ηk/part`, and 0 where
/// `part = 0` (and so `k = 0`), not 0/0.
#[inline(always)]
fn other_part<R: Lanes>(two_eta_k: f32, part: R) -> R {
    let q = R::splat(0.5 * two_eta_k) / part;
    R::select(R::splat(0.0).lt(part), q, R::splat(0.0))
}

/// Schlick's approximation with reflectance `f0` at normal incidence.
#[inline(always)]
#[must_use]
pub fn schlick<R: Lanes>(c: R, f0: R) -> R {
    f0 + (R::splat(1.0) - f0) * pow5(R::splat(1.0) - c)
}
