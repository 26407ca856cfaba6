//! The three forms of the Cook–Torrance model and the two-lobe mixture.
//!
//! One lobe of roughness `m` contributes `F·D_n(m)·G(m)`; two lobes mix as
//! `(1 − w₂)·F·D_n(m₁)·G(m₁) + w₂·F·D_n(m₂)·G(m₂)` (Cook & Torrance 1982, "D = Σ w_j D(m_j)").
//! The form then scales the specular sum and the Lambertian term:
//!
//! | form | specular | diffuse | `D` reported |
//! | --- | --- | --- | --- |
//! | physical | `ks·F·D_n·G / (4 (n·v))` | `kd (n·l)/π` | `D_n` |
//! | TOG 1982 | `ks·F·D_n·G / (n·v)` | `kd (n·l)/π` | `π·D_n` |
//! | lecture | `ks·F·(π/4)·D_n·G / (n·v)` | `kd (n·l)` | `(π/4)·D_n` |

use super::fresnel::is_grey;
use super::geometry::Geometry;
use super::material::{Form, Masking, Material};
use glam::Vec3;
use std::f32::consts::{FRAC_1_PI, FRAC_PI_4, PI};

/// The factors of one evaluation, for debugging and teaching.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Terms {
    /// `n·l` after normalization and the two-sided flip (may be negative).
    pub n_dot_l: f32,
    /// `n·v` after normalization and the two-sided flip (may be negative).
    pub n_dot_v: f32,
    /// `n·h`, 0 when `l = −v`.
    pub n_dot_h: f32,
    /// `v·h`, 0 when `l = −v`.
    pub v_dot_h: f32,
    /// The lobe-mixed distribution as the form uses it (`D_n`, `π·D_n` or `(π/4)·D_n`).
    pub d: f32,
    /// Shadowing–masking: `G` for V-cavity, the `D`-weighted mean of the lobes' `G` for Smith.
    pub g: f32,
    /// Fresnel reflectance per channel.
    pub f: Vec3,
    /// The specular part of the result.
    pub specular: Vec3,
    /// The diffuse part of the result.
    pub diffuse: Vec3,
}

impl Terms {
    /// `specular + diffuse`: what [`eval`] returns.
    #[inline(always)]
    #[must_use]
    pub fn total(&self) -> Vec3 {
        saturate(self.specular + self.diffuse)
    }
}

/// The reflected radiance per unit incident radiance from `l` (the factor a renderer multiplies
/// a light's intensity by), for normal `n`, light direction `l` and view direction `v` in any
/// common frame, not necessarily unit length. Zero below the horizon and for zero or
/// non-finite vectors. `material` must be valid ([`Material::validate`]).
#[inline(always)]
#[must_use]
pub fn eval(material: &Material, n: Vec3, l: Vec3, v: Vec3) -> Vec3 {
    eval_terms(material, n, l, v).total()
}

/// The factors of [`eval`]. Below the horizon only the four cosines are set; for a zero or
/// non-finite vector everything is zero.
#[inline(always)]
#[must_use]
pub fn eval_terms(material: &Material, n: Vec3, l: Vec3, v: Vec3) -> Terms {
    match Geometry::new(n, l, v, material.two_sided()) {
        Some(geometry) => eval_geometry(material, &geometry),
        None => Terms::default(),
    }
}

/// [`eval_terms`] for a geometry already computed.
#[inline(always)]
#[must_use]
pub fn eval_geometry(material: &Material, geometry: &Geometry) -> Terms {
    eval_geometry_channels(material, geometry, is_grey(material.eta, material.k))
}

/// [`eval_geometry`], told whether `material`'s index is the same in the three channels (`grey ==
/// is_grey(material.eta, material.k)`), as the batch kernels know once per batch.
#[inline(always)]
#[must_use]
pub(crate) fn eval_geometry_channels(
    material: &Material,
    geometry: &Geometry,
    grey: bool,
) -> Terms {
    let mut terms = Terms {
        n_dot_l: geometry.cos_theta_i,
        n_dot_v: geometry.cos_theta_o,
        n_dot_h: geometry.cos_theta_m,
        v_dot_h: geometry.cos_theta_d,
        ..Terms::default()
    };
    if !geometry.is_reflection() {
        return terms;
    }
    let (d_scale, specular_scale, diffuse_scale) = match material.form {
        Form::Physical => (1.0, 0.25, FRAC_1_PI),
        Form::Tog1982 => (PI, 1.0, FRAC_1_PI),
        Form::Lecture => (FRAC_PI_4, FRAC_PI_4, 1.0),
    };
    let lobes = Lobes::new(material, geometry);
    terms.d = d_scale * lobes.d;
    terms.g = lobes.g;
    terms.f = material.fresnel.eval_channels(
        geometry.cos_theta_d,
        geometry.cos_theta_d_lo,
        material.eta,
        material.k,
        grey,
    );
    terms.specular =
        saturate(material.specular * terms.f * (specular_scale * lobes.dg / geometry.cos_theta_o));
    terms.diffuse = saturate(material.diffuse * (diffuse_scale * geometry.cos_theta_i));
    terms
}

/// The lobe-weighted `D`, `G` and `D·G` of one configuration.
struct Lobes {
    /// `Σ w_j D_n(m_j)`.
    d: f32,
    /// The `G` reported in [`Terms::g`].
    g: f32,
    /// `Σ w_j D_n(m_j) G(m_j)`, what the specular term uses.
    dg: f32,
}

impl Lobes {
    #[inline(always)]
    fn new(material: &Material, geometry: &Geometry) -> Self {
        let (d1, g1) = lobe(material, material.roughness, geometry);
        if material.weight2 == 0.0 {
            // roughness2 need not be valid when the second lobe is off.
            return Self {
                d: d1,
                g: g1,
                dg: d1 * g1,
            };
        }
        let (d2, g2) = lobe(material, material.roughness2, geometry);
        let (w1, w2) = (1.0 - material.weight2, material.weight2);
        let d = w1 * d1 + w2 * d2;
        let dg = w1 * d1 * g1 + w2 * d2 * g2;
        let g = match material.masking {
            Masking::VCavity => g1,
            // Where both D vanish the D-weighted mean is 0/0: fall back to the w-weighted one.
            Masking::Smith if d > 0.0 => dg / d,
            Masking::Smith => w1 * g1 + w2 * g2,
        };
        Self { d, g, dg }
    }
}

/// `(D_n, G)` of one lobe of roughness `roughness`.
#[inline(always)]
fn lobe(material: &Material, roughness: f32, geometry: &Geometry) -> (f32, f32) {
    let m = Material::evaluated_roughness(roughness);
    let d = material
        .distribution
        .d(m, geometry.cos_theta_m, geometry.sin2_theta_m);
    (d, material.masking.g(material.distribution, m, geometry))
}

/// Results that would overflow `f32` saturate at `f32::MAX`: never infinite.
#[inline(always)]
fn saturate(x: Vec3) -> Vec3 {
    x.min(Vec3::splat(f32::MAX))
}
