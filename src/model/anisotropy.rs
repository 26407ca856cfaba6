//! Anisotropic roughness: the lobe's `m` differs along the tangent (`m_x`) and the bitangent
//! (`m_y`).
//!
//! Beckmann and GGX are stretch-invariant (Heitz 2014, "Understanding the Masking-Shadowing
//! Function in Microfacet-Based BRDFs", JCGT 3(2), §5.3): stretching the microsurface by
//! `(m_x, m_y)` turns the distribution of roughness 1 into the anisotropic one. In consequence
//! each anisotropic formula is an isotropic one at a roughness that depends on the azimuth:
//!
//! - `D(wm) = D_iso(m_m; θ_m) · m_m²/(m_x m_y)`, `1/m_m² = cos²φ_m/m_x² + sin²φ_m/m_y²`
//!   (Heitz 2014, eq. 82 for Beckmann and eq. 85 for GGX, rewritten);
//! - `Λ(w) = Λ_iso(α_w; θ)`, `α_w² = cos²φ m_x² + sin²φ m_y²` (Heitz 2014, eqs. 80 and 86;
//!   Beckmann's `a = 1/(α_w tan θ)`), the exact `erf` form of Beckmann kept.
//!
//! A lane whose two roughnesses are equal takes the isotropic values unchanged, bit for bit.

use super::geometry::Azimuths;
use super::math::sqr;
use crate::lanes::Lanes;

/// One lobe's squared roughness as each formula sees it in one configuration, per lane.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Slopes<R> {
    /// `m_m²`: the squared roughness along the half vector's azimuth, for `D`.
    pub m2_m: R,
    /// The factor of the isotropic `D` at `m_m`: `m_m²/(m_x m_y)` (1 when isotropic).
    pub d_scale: R,
    /// `α_i²`: along the azimuth of `l`, for `Λ(l)`.
    pub m2_i: R,
    /// `α_o²`: along the azimuth of `v`, for `Λ(v)`.
    pub m2_o: R,
}

impl<R: Lanes> Slopes<R> {
    /// The slopes of an isotropic lobe of roughness `m`.
    #[inline(always)]
    #[must_use]
    pub fn isotropic(m: R) -> Self {
        let m2 = sqr(m);
        Self {
            m2_m: m2,
            d_scale: R::splat(1.0),
            m2_i: m2,
            m2_o: m2,
        }
    }

    /// The slopes of a lobe of roughness `m_x` along the tangent and `m_y` along the bitangent
    /// at the azimuths `azimuths`.
    #[inline(always)]
    #[must_use]
    pub fn new(m_x: R, m_y: R, azimuths: &Azimuths<R>) -> Self {
        let isotropic = m_x.eq(m_y);
        let (m2_x, m2_y) = (sqr(m_x), sqr(m_y));
        // 1/(cos²/m_x² + sin²/m_y²) = m_x² m_y²/(cos² m_y² + sin² m_x²): one division.
        let m2_m = m2_x * m2_y
            / azimuths
                .cos2_phi_m
                .mul_add(m2_y, azimuths.sin2_phi_m * m2_x);
        let m2_i = along(m2_x, m2_y, azimuths.cos2_phi_i, azimuths.sin2_phi_i);
        let m2_o = along(m2_x, m2_y, azimuths.cos2_phi_o, azimuths.sin2_phi_o);
        Self {
            m2_m: R::select(isotropic, m2_x, m2_m),
            d_scale: R::select(isotropic, R::splat(1.0), m2_m / (m_x * m_y)),
            m2_i: R::select(isotropic, m2_x, m2_i),
            m2_o: R::select(isotropic, m2_x, m2_o),
        }
    }
}

/// `α² = cos²φ m_x² + sin²φ m_y²`: the squared roughness along an azimuth.
#[inline(always)]
fn along<R: Lanes>(m2_x: R, m2_y: R, cos2_phi: R, sin2_phi: R) -> R {
    cos2_phi.mul_add(m2_x, sin2_phi * m2_y)
}
