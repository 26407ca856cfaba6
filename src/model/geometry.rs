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
        // Every finite f32 vector squares without overflow or underflow in f64.
        let mut n = n.as_dvec3().normalize();
        let (l, v) = (l.as_dvec3().normalize(), v.as_dvec3().normalize());
        let mut cos_theta_o = n.dot(v);
        if two_sided && cos_theta_o < 0.0 {
            n = -n;
            cos_theta_o = -cos_theta_o;
        }
        let h = l + v;
        let (cos_theta_m, cos_theta_d, sin2_theta_m) = if h.length_squared() > 0.0 {
            let h = h.normalize();
            (n.dot(h), v.dot(h), sin2_between(n, h))
        } else {
            // l = −v: no half vector.
            (0.0, 0.0, 1.0)
        };
        Self {
            cos_theta_i: n.dot(l).clamp(-1.0, 1.0) as f32,
            cos_theta_o: cos_theta_o.clamp(-1.0, 1.0) as f32,
            cos_theta_m: cos_theta_m.clamp(-1.0, 1.0) as f32,
            cos_theta_d: cos_theta_d.clamp(-1.0, 1.0) as f32,
            sin2_theta_i: sin2_between(n, l) as f32,
            sin2_theta_o: sin2_between(n, v) as f32,
            sin2_theta_m: sin2_theta_m as f32,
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

/// `sin²` of the angle between unit vectors, from the cross product: unlike `1 − cos²` it keeps
/// its relative precision when the vectors are nearly parallel.
#[inline(always)]
fn sin2_between(a: DVec3, b: DVec3) -> f64 {
    a.cross(b).length_squared().min(1.0)
}
