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
//!
//! The physical form may add energy compensation per lobe ([`super::multiscatter`]): Turquin's
//! scale of the lobe, `F_ms (1 − E(μ_o))/E(μ_o)` times its specular term, or Kulla & Conty's
//! lobe `ks·F_ms·(1 − E(μ_i))(1 − E(μ_o))/(π (1 − E_avg))·(n·l)`, each weighted like its lobe.

use super::anisotropy::Slopes;
use super::fresnel::is_grey;
use super::geometry::{Azimuths, Geometry};
use super::material::{Form, Masking, Material, Multiscatter};
use super::multiscatter::{
    AlbedoRow, Tables, UniformRow, fresnel_average, fresnel_of_bounces, lobe_shape, scale_less_one,
};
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
    /// The energy compensation's part of the result (0 without `multiscatter`).
    pub multiscatter: Vec3,
}

impl Terms {
    /// `specular + diffuse + multiscatter`: what [`eval`] returns.
    #[inline(always)]
    #[must_use]
    pub fn total(&self) -> Vec3 {
        saturate(V3::from(self.specular + self.diffuse + self.multiscatter)).to_vec3()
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
    let shared = &Shared::of(material);
    let reflection =
        eval_reflection::<f32, true>(material, &Params::of(material), geometry, azimuths, shared);
    terms.d = reflection.d;
    terms.g = reflection.g;
    terms.f = reflection.f.to_vec3();
    terms.specular = reflection.specular.to_vec3();
    terms.diffuse = reflection.diffuse.to_vec3();
    terms.multiscatter = reflection.multiscatter.to_vec3();
    terms
}

/// What evaluations of one material need beyond its fields, found once per material (once
/// per call of a batch).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Shared {
    /// `is_grey(material.eta, material.k)`: one Fresnel evaluation serves three channels.
    pub grey: bool,
    /// `F_avg` per channel when the material compensates (else 0, unused).
    pub fresnel_average: Vec3,
    /// The albedo tables of the material's distribution and masking.
    pub tables: &'static Tables,
    /// Lobe `j`'s isotropic albedo when every lane has the material's roughness for it
    /// ([`Shared::with_uniform_rows`]); `None`: looked up per lane.
    pub uniform: [Option<UniformRow>; 2],
}

impl Shared {
    /// The constants of `material`.
    #[inline(always)]
    pub fn of(material: &Material) -> Self {
        let fresnel_average = if material.multiscatter == Multiscatter::None {
            Vec3::ZERO
        } else {
            fresnel_average(material.fresnel, material.eta, material.k)
        };
        Self {
            grey: is_grey(material.eta, material.k),
            fresnel_average,
            tables: Tables::of(material.distribution, material.masking),
            uniform: [None, None],
        }
    }

    /// [`Shared::of`] for a batch in which every lane has the material's roughness
    /// (`uniform_roughness`; the second lobe's always is): the isotropic albedo of the lobes
    /// that a compensating material uses, interpolated along the roughness once. Not for the
    /// per-call functions, which would compute a row of the table to read two of its nodes.
    /// Inlined, as [`Shared::of`], so that a kernel sees `grey` computed in its own body and
    /// takes that branch once per call, not once per vector (out of line, it cost the
    /// compensated batch 1.18 × the time of `NONE` before any compensation).
    #[must_use]
    #[inline(always)]
    pub fn with_uniform_rows(material: &Material, uniform_roughness: bool) -> Self {
        let mut shared = Self::of(material);
        if material.multiscatter != Multiscatter::None {
            let tables = shared.tables;
            shared.uniform = [
                uniform_roughness.then(|| tables.uniform_row(material.roughness)),
                (material.weight2 != 0.0).then(|| tables.uniform_row(material.roughness2)),
            ];
        }
        shared
    }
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
    /// [`Terms::multiscatter`].
    pub multiscatter: V3<R>,
}

impl<R: Lanes> Reflection<R> {
    /// `specular + diffuse + multiscatter`: what [`eval`] returns.
    #[inline(always)]
    #[must_use]
    pub fn total(&self) -> V3<R> {
        saturate(self.specular + self.diffuse + self.multiscatter)
    }
}

/// The model at a reflecting configuration (`geometry.is_reflection()` in every lane), with the
/// enumerations, lobe weight and index of `material` and the parameters `params`, anisotropic
/// with `azimuths` (else every lobe is isotropic of `params.roughness`); `shared` is
/// `Shared::of(material)`. With `M` false the material's `multiscatter` is taken to be `NONE`:
/// a constant, so that the batch kernels of materials without compensation do not contain its
/// code (the compiler does not even generate it).
#[inline(always)]
#[must_use]
pub(crate) fn eval_reflection<R: Lanes, const M: bool>(
    material: &Material,
    params: &Params<R>,
    geometry: &Geometry<R>,
    azimuths: Option<&Azimuths<R>>,
    shared: &Shared,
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
        shared.grey,
    );
    let specular = lobes.dg * specular_scale / geometry.cos_theta_o;
    Reflection {
        d: lobes.d * d_scale,
        g: lobes.g,
        f,
        specular: saturate((params.specular * f).scale(specular)),
        diffuse: saturate(params.diffuse.scale(geometry.cos_theta_i * diffuse_scale)),
        multiscatter: if M {
            saturate(compensation(
                material, params, geometry, azimuths, &lobes, f, shared,
            ))
        } else {
            V3::splat(R::splat(0.0))
        },
    }
}

/// The energy compensation of [`eval_reflection`] (module doc), zero for `NONE`.
#[inline(always)]
fn compensation<R: Lanes>(
    material: &Material,
    params: &Params<R>,
    geometry: &Geometry<R>,
    azimuths: Option<&Azimuths<R>>,
    lobes: &Lobes<R>,
    f: V3<R>,
    shared: &Shared,
) -> V3<R> {
    if material.multiscatter == Multiscatter::None {
        return V3::splat(R::splat(0.0));
    }
    let mut sum = lobe_compensation(material, geometry, azimuths, lobes, shared, 0);
    if material.weight2 != 0.0 {
        sum = sum + lobe_compensation(material, geometry, azimuths, lobes, shared, 1);
    }
    match material.multiscatter {
        Multiscatter::Scale => {
            (params.specular * f * sum).scale(R::splat(0.25) / geometry.cos_theta_o)
        }
        _ => (params.specular * sum).scale(geometry.cos_theta_i),
    }
}

/// Lobe `j`'s part of [`compensation`] before the factors all lobes share: `F_ms` times
/// `w_j D_j G_j (1 − E(μ_o))/E(μ_o)` (`SCALE`) or `w_j (1 − E(μ_i))(1 − E(μ_o))/(π (1 −
/// E_avg))` (`LOBE`), anisotropic with `azimuths`.
#[inline(always)]
fn lobe_compensation<R: Lanes>(
    material: &Material,
    geometry: &Geometry<R>,
    azimuths: Option<&Azimuths<R>>,
    lobes: &Lobes<R>,
    shared: &Shared,
    j: usize,
) -> V3<R> {
    let row = albedo_row(shared, j, lobes.roughness[j], azimuths.is_some());
    // cos²φ matters to anisotropic lobes only.
    let (cos2_phi_i, cos2_phi_o) = match azimuths {
        Some(a) => (a.cos2_phi_i, a.cos2_phi_o),
        None => (R::splat(1.0), R::splat(1.0)),
    };
    // The lookup at ω_o brings the lobe's average too.
    let o = row.lookup(geometry.cos_theta_o, cos2_phi_o);
    let factor = if material.multiscatter == Multiscatter::Scale {
        lobes.weighted_dg[j] * scale_less_one(&o)
    } else {
        let loss_i = row.loss(geometry.cos_theta_i, cos2_phi_i);
        lobe_shape(loss_i, &o) * lobe_weight(material, j)
    };
    fresnel_of_bounces(shared.fresnel_average, o.loss_avg).scale(factor)
}

/// The weight `w_j` of lobe `j`: `1 − weight2` and `weight2`.
#[inline(always)]
fn lobe_weight(material: &Material, j: usize) -> f32 {
    if j == 0 {
        1.0 - material.weight2
    } else {
        material.weight2
    }
}

/// What the sampler needs of a `LOBE` material at `cos_theta_o`, per lane: the lobes' albedo
/// with `F = 1`, `Σ_j w_j E_j(μ_o)`, and the albedo of the multiscatter lobe without
/// `specular`, `Σ_j w_j F_ms,j (1 − E_j(μ_o))` per channel (exact: the lobe is separable and
/// `∫ (1 − E(ω_i)) μ_i dω_i = π (1 − E_avg)`). Anisotropic lobes are looked up as in
/// [`eval_reflection`], at `cos2_phi_o = Some(cos²φ_o)` in the tangent frame; `shared ==
/// Shared::of(material)`.
#[inline(always)]
#[must_use]
pub(crate) fn lobe_albedos<R: Lanes>(
    material: &Material,
    params: &Params<R>,
    cos_theta_o: R,
    cos2_phi_o: Option<R>,
    shared: &Shared,
) -> (R, V3<R>) {
    let lobes = if material.weight2 == 0.0 { 1 } else { 2 };
    let mut single = R::splat(0.0);
    let mut multiple = V3::splat(single);
    for (j, (m_x, m_y)) in params
        .lobe_roughnesses()
        .into_iter()
        .take(lobes)
        .enumerate()
    {
        let row = albedo_row(shared, j, (m_x, m_y), cos2_phi_o.is_some());
        let w = lobe_weight(material, j);
        // One lookup serves both.
        let o = row.lookup(cos_theta_o, cos2_phi_o.unwrap_or(R::splat(1.0)));
        single = single + (R::splat(1.0) - o.loss) * w;
        let f_ms = fresnel_of_bounces(shared.fresnel_average, o.loss_avg);
        multiple = multiple + f_ms.scale(o.loss * w);
    }
    (single, multiple)
}

/// [`Reflection::total`] of `geometry`, zero for the lanes that do not reflect, which evaluate
/// normal incidence in between (so that they bring no subnormal numbers or NaN); `M` as in
/// [`eval_reflection`].
#[inline(always)]
#[must_use]
pub(crate) fn reflection_value<R: Lanes, const M: bool>(
    material: &Material,
    params: &Params<R>,
    geometry: &Geometry<R>,
    azimuths: Option<&Azimuths<R>>,
    shared: &Shared,
) -> V3<R> {
    let reflects = geometry.is_reflection();
    let geometry = geometry.or_normal_incidence(reflects);
    let value = eval_reflection::<R, M>(material, params, &geometry, azimuths, shared).total();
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
    /// `w_j D_n(m_j) G(m_j)` of each lobe (the second 0 when it is off).
    weighted_dg: [R; 2],
    /// `(m_x, m_y)` of each lobe, for its albedo.
    roughness: [(R, R); 2],
}

impl<R: Lanes> Lobes<R> {
    #[inline(always)]
    fn new(
        material: &Material,
        params: &Params<R>,
        geometry: &Geometry<R>,
        azimuths: Option<&Azimuths<R>>,
    ) -> Self {
        let roughness = params.lobe_roughnesses();
        let [(m1_x, m1_y), (m2_x, m2_y)] = roughness;
        let (d1, g1) = lobe(material, m1_x, m1_y, geometry, azimuths);
        if material.weight2 == 0.0 {
            // roughness2 need not be valid when the second lobe is off.
            let zero = R::splat(0.0);
            return Self {
                d: d1,
                g: g1,
                dg: d1 * g1,
                weighted_dg: [d1 * g1, zero],
                roughness,
            };
        }
        let (d2, g2) = lobe(material, m2_x, m2_y, geometry, azimuths);
        let (w1, w2) = (1.0 - material.weight2, material.weight2);
        let d = d1 * w1 + d2 * w2;
        let weighted_dg = [d1 * w1 * g1, d2 * w2 * g2];
        let dg = weighted_dg[0] + weighted_dg[1];
        let g = match material.masking {
            Masking::VCavity => g1,
            // Where both D vanish the D-weighted mean is 0/0: fall back to the w-weighted one.
            Masking::Smith => R::select(R::splat(0.0).lt(d), dg / d, g1 * w1 + g2 * w2),
        };
        Self {
            d,
            g,
            dg,
            weighted_dg,
            roughness,
        }
    }
}

/// The albedo tables at lobe `j` of roughness `m_x` along the tangent and `m_y` along the
/// bitangent when `anisotropic` (with a tangent), else isotropic of `m_x`.
#[inline(always)]
fn albedo_row<R: Lanes>(
    shared: &Shared,
    j: usize,
    (m_x, m_y): (R, R),
    anisotropic: bool,
) -> AlbedoRow<'_, R> {
    match &shared.uniform[j] {
        // An isotropic lobe whose roughness every lane shares: interpolated along it once.
        Some(row) if !anisotropic => row.lanes(),
        _ => shared.tables.at(m_x, anisotropic.then_some(m_y)),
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
