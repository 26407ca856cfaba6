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

use super::anisotropy::Slopes;
use super::fresnel::is_grey;
use super::geometry::{Azimuths, Geometry};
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
/// non-finite vectors. `material` must be valid ([`Material::validate`]); without a tangent
/// every lobe is isotropic of `m = roughness` (see [`eval_tangent`]).
#[inline(always)]
#[must_use]
pub fn eval(material: &Material, n: Vec3, l: Vec3, v: Vec3) -> Vec3 {
    eval_terms(material, n, l, v).total()
}

/// [`eval`] with the tangent `t` (any vector not parallel to `n`): the frame of an anisotropic
/// material, whose `roughness` is `m` along `t` and `roughness_y` along `n × t`. Zero for
/// zero or non-finite vectors and for `t` parallel to `n`.
#[inline(always)]
#[must_use]
pub fn eval_tangent(material: &Material, n: Vec3, t: Vec3, l: Vec3, v: Vec3) -> Vec3 {
    eval_terms_tangent(material, n, t, l, v).total()
}

/// The factors of [`eval`]. Below the horizon only the four cosines are set; for a zero or
/// non-finite vector everything is zero.
#[inline(always)]
#[must_use]
pub fn eval_terms(material: &Material, n: Vec3, l: Vec3, v: Vec3) -> Terms {
    match Geometry::new(n, l, v, material.two_sided()) {
        Some(geometry) => eval_geometry(material, &geometry, None),
        None => Terms::default(),
    }
}

/// The factors of [`eval_tangent`], as [`eval_terms`].
#[inline(always)]
#[must_use]
pub fn eval_terms_tangent(material: &Material, n: Vec3, t: Vec3, l: Vec3, v: Vec3) -> Terms {
    match Geometry::with_tangent(n, t, l, v, material.two_sided()) {
        Some((geometry, azimuths)) => eval_geometry(material, &geometry, Some(&azimuths)),
        None => Terms::default(),
    }
}

/// [`eval_terms`] for a geometry already computed, and the azimuths of the tangent frame if
/// there is one (without, every lobe is isotropic of `m = roughness`).
#[inline(always)]
#[must_use]
pub fn eval_geometry(
    material: &Material,
    geometry: &Geometry,
    azimuths: Option<&Azimuths>,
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
    let grey = is_grey(material.eta, material.k);
    let reflection = eval_reflection(material, &Params::of(material), geometry, azimuths, grey);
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
    /// The first lobe's roughness (along the tangent).
    pub roughness: R,
    /// The first lobe's roughness along the bitangent: `roughness` when isotropic.
    pub roughness_y: R,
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
            roughness_y: R::splat(material.roughness_along_bitangent()),
            roughness2: R::splat(material.roughness2),
            diffuse: V3::splat_vec3(material.diffuse),
            specular: V3::splat_vec3(material.specular),
        }
    }
    /// `[(m_x, m_y)]` of the two lobes: the second keeps the first one's aspect.
    #[inline(always)]
    pub fn lobe_roughnesses(&self) -> [(R, R); 2] {
        let roughness2_y = self.roughness2 * (self.roughness_y / self.roughness);
        [
            (self.roughness, self.roughness_y),
            (self.roughness2, roughness2_y),
        ]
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
/// enumerations, lobe weight and index of `material` and the parameters `params`, anisotropic
/// with `azimuths` (else every lobe is isotropic of `params.roughness`); `grey ==
/// is_grey(material.eta, material.k)`.
#[inline(always)]
#[must_use]
pub(crate) fn eval_reflection<R: Lanes>(
    material: &Material,
    params: &Params<R>,
    geometry: &Geometry<R>,
    azimuths: Option<&Azimuths<R>>,
    grey: bool,
) -> Reflection<R> {
    let (d_scale, specular_scale, diffuse_scale) = match material.form {
        Form::Physical => (1.0, 0.25, FRAC_1_PI),
        Form::Tog1982 => (PI, 1.0, FRAC_1_PI),
        Form::Lecture => (FRAC_PI_4, FRAC_PI_4, 1.0),
    };
    let lobes = Lobes::new(material, params, geometry, azimuths);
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

/// [`Reflection::total`] of `geometry`, zero for the lanes that do not reflect, which evaluate
/// normal incidence in between (so that they bring no subnormal numbers or NaN).
#[inline(always)]
#[must_use]
pub(crate) fn reflection_value<R: Lanes>(
    material: &Material,
    params: &Params<R>,
    geometry: &Geometry<R>,
    azimuths: Option<&Azimuths<R>>,
    grey: bool,
) -> V3<R> {
    let reflects = geometry.is_reflection();
    let geometry = geometry.or_normal_incidence(reflects);
    let value = eval_reflection(material, params, &geometry, azimuths, grey).total();
    V3::select(reflects, value, V3::splat(R::splat(0.0)))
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
    fn new(
        material: &Material,
        params: &Params<R>,
        geometry: &Geometry<R>,
        azimuths: Option<&Azimuths<R>>,
    ) -> Self {
        let [(m1_x, m1_y), (m2_x, m2_y)] = params.lobe_roughnesses();
        let (d1, g1) = lobe(material, m1_x, m1_y, geometry, azimuths);
        if material.weight2 == 0.0 {
            // roughness2 need not be valid when the second lobe is off.
            return Self {
                d: d1,
                g: g1,
                dg: d1 * g1,
            };
        }
        let (d2, g2) = lobe(material, m2_x, m2_y, geometry, azimuths);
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

/// `(D_n, G)` of one lobe of roughness `m_x` along the tangent and `m_y` along the bitangent
/// (only `m_x` without `azimuths`).
#[inline(always)]
fn lobe<R: Lanes>(
    material: &Material,
    m_x: R,
    m_y: R,
    geometry: &Geometry<R>,
    azimuths: Option<&Azimuths<R>>,
) -> (R, R) {
    let slopes = lobe_slopes(m_x, m_y, azimuths);
    let d = material
        .distribution
        .d(slopes.m2_m, geometry.cos_theta_m, geometry.sin2_theta_m)
        * slopes.d_scale;
    (
        d,
        material.masking.g(material.distribution, &slopes, geometry),
    )
}

/// The [`Slopes`] of a lobe of roughness `m_x` along the tangent and `m_y` along the
/// bitangent, each clamped as [`Material::evaluated_roughness`]; isotropic of `m_x` without
/// `azimuths`.
#[inline(always)]
pub(crate) fn lobe_slopes<R: Lanes>(m_x: R, m_y: R, azimuths: Option<&Azimuths<R>>) -> Slopes<R> {
    let m_x = Material::evaluated_roughness(m_x);
    match azimuths {
        Some(azimuths) => Slopes::new(m_x, Material::evaluated_roughness(m_y), azimuths),
        None => Slopes::isotropic(m_x),
    }
}

/// Results that would overflow `f32` saturate at `f32::MAX`: never infinite.
#[inline(always)]
fn saturate<R: Lanes>(x: V3<R>) -> V3<R> {
    x.min(R::splat(f32::MAX))
}
