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
use crate::lanes::{Lanes, V3};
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
        saturate(V3::from(self.specular + self.diffuse)).to_vec3()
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
    let reflection = eval_reflection(material, &Params::of(material), geometry, grey);
    terms.d = reflection.d;
    terms.g = reflection.g;
    terms.f = reflection.f.to_vec3();
    terms.specular = reflection.specular.to_vec3();
    terms.diffuse = reflection.diffuse.to_vec3();
    terms
}

/// The parameters of the model a hit can give per element (a texture's roughness or albedo),
/// one per lane; the rest of the material is shared.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Params<R> {
    /// The first lobe's roughness.
    pub roughness: R,
    /// The second lobe's roughness (used when the material's `weight2` is not 0).
    pub roughness2: R,
    /// Lambertian albedo per channel.
    pub diffuse: V3<R>,
    /// Specular scale per channel.
    pub specular: V3<R>,
}

impl<R: Lanes> Params<R> {
    /// `material`'s own parameters, the same in every lane.
    #[inline(always)]
    pub fn of(material: &Material) -> Self {
        Self {
            roughness: R::splat(material.roughness),
            roughness2: R::splat(material.roughness2),
            diffuse: V3::splat_vec3(material.diffuse),
            specular: V3::splat_vec3(material.specular),
        }
    }
}

/// The terms of a reflecting configuration, per lane.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Reflection<R> {
    /// [`Terms::d`].
    pub d: R,
    /// [`Terms::g`].
    pub g: R,
    /// [`Terms::f`].
    pub f: V3<R>,
    /// [`Terms::specular`].
    pub specular: V3<R>,
    /// [`Terms::diffuse`].
    pub diffuse: V3<R>,
}

impl<R: Lanes> Reflection<R> {
    /// `specular + diffuse`: what [`eval`] returns.
    #[inline(always)]
    #[must_use]
    pub fn total(&self) -> V3<R> {
        saturate(self.specular + self.diffuse)
    }
}

/// The model at a reflecting configuration (`geometry.is_reflection()` in every lane), with the
/// enumerations, lobe weight and index of `material` and the parameters `params`; `grey ==
/// is_grey(material.eta, material.k)`.
#[inline(always)]
#[must_use]
pub(crate) fn eval_reflection<R: Lanes>(
    material: &Material,
    params: &Params<R>,
    geometry: &Geometry<R>,
    grey: bool,
) -> Reflection<R> {
    let (d_scale, specular_scale, diffuse_scale) = match material.form {
        Form::Physical => (1.0, 0.25, FRAC_1_PI),
        Form::Tog1982 => (PI, 1.0, FRAC_1_PI),
        Form::Lecture => (FRAC_PI_4, FRAC_PI_4, 1.0),
    };
    let lobes = Lobes::new(material, params, geometry);
    let f = material.fresnel.eval_channels(
        geometry.cos_theta_d,
        geometry.cos_theta_d_lo,
        material.eta,
        material.k,
        grey,
    );
    let specular = lobes.dg * specular_scale / geometry.cos_theta_o;
    Reflection {
        d: lobes.d * d_scale,
        g: lobes.g,
        f,
        specular: saturate((params.specular * f).scale(specular)),
        diffuse: saturate(params.diffuse.scale(geometry.cos_theta_i * diffuse_scale)),
    }
}

/// The lobe-weighted `D`, `G` and `D·G` of one configuration.
struct Lobes<R> {
    /// `Σ w_j D_n(m_j)`.
    d: R,
    /// The `G` reported in [`Terms::g`].
    g: R,
    /// `Σ w_j D_n(m_j) G(m_j)`, what the specular term uses.
    dg: R,
}

impl<R: Lanes> Lobes<R> {
    #[inline(always)]
    fn new(material: &Material, params: &Params<R>, geometry: &Geometry<R>) -> Self {
        let (d1, g1) = lobe(material, params.roughness, geometry);
        if material.weight2 == 0.0 {
            // roughness2 need not be valid when the second lobe is off.
            return Self {
                d: d1,
                g: g1,
                dg: d1 * g1,
            };
        }
        let (d2, g2) = lobe(material, params.roughness2, geometry);
        let (w1, w2) = (1.0 - material.weight2, material.weight2);
        let d = d1 * w1 + d2 * w2;
        let dg = d1 * w1 * g1 + d2 * w2 * g2;
        let g = match material.masking {
            Masking::VCavity => g1,
            // Where both D vanish the D-weighted mean is 0/0: fall back to the w-weighted one.
            Masking::Smith => R::select(R::splat(0.0).lt(d), dg / d, g1 * w1 + g2 * w2),
        };
        Self { d, g, dg }
    }
}

/// `(D_n, G)` of one lobe of roughness `roughness`.
#[inline(always)]
fn lobe<R: Lanes>(material: &Material, roughness: R, geometry: &Geometry<R>) -> (R, R) {
    let m = Material::evaluated_roughness(roughness);
    let d = material
        .distribution
        .d(m, geometry.cos_theta_m, geometry.sin2_theta_m);
    (d, material.masking.g(material.distribution, m, geometry))
}

/// Results that would overflow `f32` saturate at `f32::MAX`: never infinite.
#[inline(always)]
fn saturate<R: Lanes>(x: V3<R>) -> V3<R> {
    x.min(R::splat(f32::MAX))
}
