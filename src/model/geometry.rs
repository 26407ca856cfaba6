//! The local geometry of one evaluation: the cosines and sines the formulas need.
//!
//! Directions arrive in any frame and need not be unit length. Normalization, dot and cross
//! products are done in `f64`, then rounded once to `f32`: `n·v` of a grazing direction and
//! `sin²θ_m` of a half vector close to `n` would otherwise lose most of their digits to
//! cancellation, and the grazing and sharp-highlight values with them.

use glam::{DVec3, Vec3};

/// Cosines and squared sines of the angles of one configuration, in the notation of pbrt:
/// `θ_i` is the angle of `l` (incident, towards the light), `θ_o` that of `v` (outgoing, towards
/// the viewer) and `θ_m` that of the half vector `h`, all measured from `n`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Geometry {
    /// `n·l`.
    pub cos_theta_i: f32,
    /// `n·v` (after the two-sided flip).
    pub cos_theta_o: f32,
    /// `n·h`; 0 when `l = −v`.
    pub cos_theta_m: f32,
    /// `v·h = l·h`; 0 when `l = −v`.
    pub cos_theta_d: f32,
    /// `sin²θ_i = |n × l|²`.
    pub sin2_theta_i: f32,
    /// `sin²θ_o = |n × v|²`.
    pub sin2_theta_o: f32,
    /// `sin²θ_m = |n × h|²`.
    pub sin2_theta_m: f32,
}

/// Whether `w` can serve as a direction: every component finite, not all zero.
#[inline(always)]
#[must_use]
pub fn is_valid_direction(w: Vec3) -> bool {
    w.is_finite() && w != Vec3::ZERO
}

impl Geometry {
    /// The geometry of normal `n`, light direction `l` and view direction `v`. With
    /// `two_sided`, `n` is negated first when `n·v < 0`. `None` when a vector is zero or not
    /// finite.
    #[inline(always)]
    #[must_use]
    pub fn new(n: Vec3, l: Vec3, v: Vec3, two_sided: bool) -> Option<Self> {
        let valid = is_valid_direction(n) && is_valid_direction(l) && is_valid_direction(v);
        valid.then(|| Self::from_directions(n, l, v, two_sided))
    }

    /// [`Geometry::new`] without the validity check: zero or non-finite vectors give
    /// meaningless (NaN) values. For kernels that check validity separately.
    #[inline(always)]
    #[must_use]
    pub fn from_directions(n: Vec3, l: Vec3, v: Vec3, two_sided: bool) -> Self {
        let (n, l, v) = (n.as_dvec3(), l.as_dvec3(), v.as_dvec3());
        // Products of f32 values are exact in f64; every finite f32 vector squares without
        // overflow or underflow there.
        let n = if two_sided && n.dot(v) < 0.0 { -n } else { n };
        let r_n = recip_sqrt(n.length_squared());
        let l = l * recip_sqrt(l.length_squared());
        let v = v * recip_sqrt(v.length_squared());
        let h = l + v;
        let h_h = h.length_squared();
        // l = −v has no half vector: |h| = 0.
        let has_half = h_h > 0.0;
        let r_h = recip_sqrt(h_h);
        let (r_n2, r_nh) = (r_n * r_n, r_n * r_h);
        Self {
            cos_theta_i: (n.dot(l) * r_n).clamp(-1.0, 1.0) as f32,
            cos_theta_o: (n.dot(v) * r_n).clamp(-1.0, 1.0) as f32,
            cos_theta_m: if has_half {
                (n.dot(h) * r_nh).clamp(-1.0, 1.0) as f32
            } else {
                0.0
            },
            cos_theta_d: if has_half {
                (v.dot(h) * r_h).clamp(-1.0, 1.0) as f32
            } else {
                0.0
            },
            sin2_theta_i: sin2(n.cross(l), r_n2),
            sin2_theta_o: sin2(n.cross(v), r_n2),
            sin2_theta_m: if has_half {
                sin2(n.cross(h), r_nh * r_nh)
            } else {
                1.0
            },
        }
    }

    /// Whether the configuration reflects: `l` and `v` above the surface and a half vector
    /// that `f32` can still tell from the horizon (`v·h` of `l ≈ −v` can round to 0).
    #[inline(always)]
    #[must_use]
    pub fn is_reflection(&self) -> bool {
        self.cos_theta_i > 0.0
            && self.cos_theta_o > 0.0
            && self.cos_theta_m > 0.0
            && self.cos_theta_d > 0.0
    }
}

/// `sin²` of the angle between two vectors from their cross product `x` and `1/(|a|²|b|²)`:
/// unlike `1 − cos²` it keeps its relative precision when the vectors are nearly parallel.
#[inline(always)]
fn sin2(x: DVec3, r2: f64) -> f32 {
    (x.length_squared() * r2).min(1.0) as f32
}

/// `1/√x` for a normal `x > 0` to f64 precision without a division or square root in f64
/// (which vectorize at a quarter of the speed of f32's): `x = m·4^j` with `m` in [1, 4), an f32
/// estimate `1/√m`, one Newton step in f64 (relative error 1.5ε² ≈ 2e-14), times `2^−j`.
/// Exponents come from the bits, so any magnitude an f32 vector can square to works.
#[inline(always)]
fn recip_sqrt(x: f64) -> f64 {
    let e = ((x.to_bits() >> 52) & 0x7ff) as i64 - 1023;
    let j = e >> 1;
    let m = x * f64::from_bits(((1023 - 2 * j) as u64) << 52);
    let r = f64::from(1.0 / (m as f32).sqrt());
    let r = r * (1.5 - 0.5 * m * r * r);
    r * f64::from_bits(((1023 - j) as u64) << 52)
}
