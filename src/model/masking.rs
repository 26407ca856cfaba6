//! Shadowing–masking `G`.
//!
//! - V-cavity: `G = min(1, 2(n·h)(n·v)/(v·h), 2(n·h)(n·l)/(v·h))` (Torrance & Sparrow 1967,
//!   Blinn 1977, Cook & Torrance 1982).
//! - Smith, height-correlated: `G = 1/(1 + Λ(v) + Λ(l))` (Heitz 2014, "Understanding the
//!   Masking-Shadowing Function in Microfacet-Based BRDFs", eq. 99), with the `Λ` of the
//!   distribution.

use super::anisotropy::Slopes;
use super::geometry::Geometry;
use super::material::{Distribution, Masking};
use crate::lanes::Lanes;

impl Masking {
    /// `G` for a reflecting configuration (`geometry.is_reflection()`), distribution
    /// `distribution` with the lobe's `slopes` (only Smith depends on them).
    #[inline(always)]
    #[must_use]
    pub(crate) fn g<R: Lanes>(
        self,
        distribution: Distribution,
        slopes: &Slopes<R>,
        geometry: &Geometry<R>,
    ) -> R {
        match self {
            Masking::VCavity => {
                let k = geometry.cos_theta_m * 2.0 / geometry.cos_theta_d;
                (k * geometry.cos_theta_o)
                    .min(k * geometry.cos_theta_i)
                    .min(R::splat(1.0))
            }
            Masking::Smith => {
                let lambda_o =
                    distribution.lambda(slopes.m2_o, geometry.cos_theta_o, geometry.sin2_theta_o);
                let lambda_i =
                    distribution.lambda(slopes.m2_i, geometry.cos_theta_i, geometry.sin2_theta_i);
                (R::splat(1.0) + lambda_o + lambda_i).recip()
            }
        }
    }
}
