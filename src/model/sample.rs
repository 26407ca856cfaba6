//! Importance sampling of the model and the density of what it samples.
//!
//! A sample first picks the diffuse, the multiscatter (`LOBE` materials only) or the specular
//! lobe with `u0`, then, for the specular lobe with two roughnesses, one of the two lobes by its
//! weight; `(u1, u2)` then give the direction:
//!
//! - diffuse and multiscatter: cosine-weighted (Malley's method);
//! - specular with Smith masking and a Beckmann or GGX distribution: the distribution of visible
//!   normals (Heitz & d'Eon 2014), sampled for GGX as in Heitz 2018 ("Sampling the GGX
//!   Distribution of Visible Normals", JCGT 7(4)) and for Beckmann as in Jakob 2014 ("An
//!   Improved Visible Normal Sampling Routine for the Beckmann Distribution"), with its
//!   normal-incidence branch;
//! - other specular lobes (V-cavity masking, Blinn–Phong): `D(h)(n·h)` (Walter et al. 2007,
//!   §5.3).
//!
//! The lobes are chosen in proportion to estimates of their albedos at `v`, as luminances: the
//! diffuse lobe's `a_d = Y(kd)` and the specular lobe's `a_s = Y(ks·F(n·v))`. With
//! `multiscatter = LOBE` the specular estimate becomes `Y(ks·F(n·v))·Σ w_j E_j(n·v)` (what the
//! single-scattering lobes reflect with `F(n·v)` for `F`), and the multiscatter lobe adds its
//! exact albedo `a_ms = Y(ks·Σ w_j F_ms,j (1 − E_j(n·v)))` ([`super::multiscatter`]): with `F =
//! 1` the two estimates add up to the lobes' true albedo, 1, so that each is drawn as often as
//! it reflects. Cosine-weighted directions suit the multiscatter lobe: its value over the
//! density, `π f_ms / (n·l)`, is proportional to `1 − E(n·l) ≤ 1`, bounded everywhere.
//!
//! [`pdf`] is the exact solid-angle density of [`sample`], lobe choices included. It integrates
//! to the probability that a sample is valid (lands above the surface), not necessarily 1.
//!
//! Like the model, the sampler is written once over [`Lanes`]: the per-call functions run it on
//! `f32`, the shading points' kernels on vectors. Its data-dependent branches are selects
//! (both lobes are sampled, the lobe drawn picked per lane), `sin`, `cos`, `ln`, `exp` and the
//! inverse error function are polynomials, and Jakob's Newton iteration (from a tabulated
//! start, [`super::slope_starts`]) runs until every lane has converged, a converged lane
//! keeping its value, so that a lane's sample never depends on the others'.

use super::anisotropy::Slopes;
pub use super::enums::Lobe;
use super::eval::{Params, Shared, lobe_albedos, lobe_slopes, reflection_value};
use super::geometry::{
    Azimuths, Geometry, is_valid_direction, is_valid_lanes, tangent_axis, unit_normal_and_view,
};
use super::material::{Distribution, Masking, Material, Multiscatter};
use super::math::{
    FRAC_1_SQRT_PI, acos_estimate, erf, erf_inv, exp, ln_1p, pow_unit, sin_cos_turn, sqr,
};
use crate::lanes::{Lanes, Memory, V3};
use glam::Vec3;
use std::f32::consts::FRAC_1_PI;

/// One sampled direction. `#[repr(C)]`: the layout of the C `cook_torrance_sample_result`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// The direction towards the light, unit length.
    pub l: Vec3,
    /// `eval(l) / pdf`; zero when the sample failed.
    pub weight: Vec3,
    /// The solid-angle density of `l`; zero when the sample failed (below the surface).
    pub pdf: f32,
    /// The lobe it was drawn from.
    pub lobe: Lobe,
}

/// Whether the numbers `u` of [`sample`] are each in [0, 1] (NaN is not).
#[inline]
#[must_use]
pub fn is_valid_u(u: [f32; 3]) -> bool {
    is_valid_u_lanes(V3::new(u[0], u[1], u[2]))
}

/// [`is_valid_u`] of each lane.
#[inline(always)]
#[must_use]
pub(crate) fn is_valid_u_lanes<R: Lanes>(u: V3<R>) -> R::Mask {
    let in_unit = |x: R| R::splat(0.0).le(x) & x.le(R::splat(1.0));
    in_unit(u.x) & in_unit(u.y) & in_unit(u.z)
}

/// The probabilities of choosing each lobe at `v` (isotropic), whose cosine with the normal is
/// `cos_theta_o > 0`, indexed by [`Lobe`]: `[diffuse, specular, multiscatter]`, adding up to 1.
#[must_use]
pub fn lobe_probabilities(material: &Material, cos_theta_o: f32) -> [f32; 3] {
    let shared = &Shared::of(material);
    let choice =
        lobe_choice::<f32, true>(material, &Params::of(material), cos_theta_o, None, shared);
    [
        choice.diffuse,
        1.0 - choice.cosine,
        choice.cosine - choice.diffuse,
    ]
}

/// How [`sample_lanes`] chooses a lobe, per lane: `u0 < diffuse` draws the diffuse lobe,
/// `diffuse ≤ u0 < cosine` the multiscatter lobe and the rest the specular one.
#[derive(Clone, Copy, Debug)]
struct LobeChoice<R> {
    /// The probability of the diffuse lobe.
    diffuse: R,
    /// The probability of the cosine-weighted lobes, diffuse and multiscatter, in [0, 1].
    cosine: R,
}

/// The [`LobeChoice`] of each lane at `cos_theta_o` (module doc), with its parameters,
/// anisotropic with `cos2_phi_o = Some(cos²φ_o)` of `v` in the tangent frame; `M` as in
/// `eval_reflection` (false: no multiscatter lobe, and no code for it).
#[inline(always)]
fn lobe_choice<R: Lanes, const M: bool>(
    material: &Material,
    params: &Params<R>,
    cos_theta_o: R,
    cos2_phi_o: Option<R>,
    shared: &Shared,
) -> LobeChoice<R> {
    let (zero, one) = (R::splat(0.0), R::splat(1.0));
    let cos_theta_o = cos_theta_o.min(one);
    let f =
        material
            .fresnel
            .eval_channels(cos_theta_o, zero, material.eta, material.k, shared.grey);
    let a_d = luminance(params.diffuse);
    let a_s = luminance(params.specular * f);
    let (a_s, a_ms) = if M && material.multiscatter == Multiscatter::Lobe {
        let (single, multiple) = lobe_albedos(material, params, cos_theta_o, cos2_phi_o, shared);
        (a_s * single, luminance(params.specular * multiple))
    } else {
        (a_s, zero)
    };
    let sum = a_d + a_s + a_ms;
    // A black material draws the diffuse lobe (and gets weight 0).
    let some = zero.lt(sum);
    let sum = R::select(some, sum, one);
    LobeChoice {
        diffuse: R::select(some, a_d / sum, one),
        // At most 1 after rounding: the specular probability 1 − cosine is never negative.
        cosine: R::select(some, ((a_d + a_ms) / sum).min(one), one),
    }
}

/// The luminance of linear Rec. 709 RGB.
#[inline(always)]
fn luminance<R: Lanes>(c: V3<R>) -> R {
    c.x * 0.2126 + c.y * 0.7152 + c.z * 0.0722
}

/// Whether a specular lobe of `m` samples visible normals (else `D(h)(n·h)`).
#[inline(always)]
fn samples_visible_normals(material: &Material) -> bool {
    material.masking == Masking::Smith && material.distribution != Distribution::BlinnPhong
}

/// The density of half vector directions of one specular lobe of `slopes`.
#[inline(always)]
fn half_vector_pdf<R: Lanes>(material: &Material, slopes: &Slopes<R>, g: &Geometry<R>) -> R {
    let d = material
        .distribution
        .d(slopes.m2_m, g.cos_theta_m, g.sin2_theta_m)
        * slopes.d_scale;
    if samples_visible_normals(material) {
        // D_v(h) = G1(v) max(0, v·h) D(h) / (n·v).
        let lambda = material
            .distribution
            .lambda(slopes.m2_o, g.cos_theta_o, g.sin2_theta_o);
        (lambda + 1.0).recip() * g.cos_theta_d * d / g.cos_theta_o
    } else {
        d * g.cos_theta_m
    }
}

/// The solid-angle density with which [`sample`] returns `l` for view direction `v` and normal
/// `n` (any lengths, any frame). Zero below the surface and for zero or non-finite vectors.
#[inline(always)]
#[must_use]
pub fn pdf(material: &Material, n: Vec3, l: Vec3, v: Vec3) -> f32 {
    match Geometry::new(n, l, v, material.two_sided()) {
        Some(g) => pdf_of(material, &g, None),
        None => 0.0,
    }
}

/// The density with which [`sample_tangent`] returns `l`: [`pdf`] in the frame of the tangent
/// `t`. Zero also for `t` parallel to `n`.
#[inline(always)]
#[must_use]
pub fn pdf_tangent(material: &Material, n: Vec3, t: Vec3, l: Vec3, v: Vec3) -> f32 {
    match Geometry::with_tangent(n, t, l, v, material.two_sided()) {
        Some((g, azimuths)) => pdf_of(material, &g, Some(&azimuths)),
        None => 0.0,
    }
}

/// [`pdf_lanes`] of one geometry with the material's own parameters.
#[inline(always)]
fn pdf_of(material: &Material, g: &Geometry, azimuths: Option<&Azimuths>) -> f32 {
    let shared = &Shared::of(material);
    pdf_lanes(material, &Params::of(material), g, azimuths, shared)
}

/// [`pdf`] of a geometry per lane, with the parameters `params`, anisotropic with `azimuths`;
/// `shared == Shared::of(material)`.
#[inline(always)]
#[must_use]
pub(crate) fn pdf_lanes<R: Lanes>(
    material: &Material,
    params: &Params<R>,
    g: &Geometry<R>,
    azimuths: Option<&Azimuths<R>>,
    shared: &Shared,
) -> R {
    // The lanes below the surface compute with normal numbers, and get 0.
    let cos_theta_o = R::select(is_above(g), g.cos_theta_o, R::splat(1.0));
    let cos2_phi_o = azimuths.map(|a| a.cos2_phi_o);
    let choice = lobe_choice::<R, true>(material, params, cos_theta_o, cos2_phi_o, shared);
    pdf_with(material, params, g, azimuths, choice.cosine)
}

/// Whether `l` and `v` are above the surface.
#[inline(always)]
fn is_above<R: Lanes>(g: &Geometry<R>) -> R::Mask {
    R::splat(0.0).lt(g.cos_theta_i) & R::splat(0.0).lt(g.cos_theta_o)
}

/// [`pdf_lanes`] with the probability `p_cosine` of the cosine-weighted lobes at
/// `g.cos_theta_o` ([`LobeChoice::cosine`]).
#[inline(always)]
fn pdf_with<R: Lanes>(
    material: &Material,
    params: &Params<R>,
    g: &Geometry<R>,
    azimuths: Option<&Azimuths<R>>,
    p_cosine: R,
) -> R {
    let (zero, one) = (R::splat(0.0), R::splat(1.0));
    let diffuse = g.cos_theta_i * FRAC_1_PI;
    let reflects = g.is_reflection();
    let h = g.or_normal_incidence(reflects);
    let w2 = material.weight2;
    let [(m1_x, m1_y), (m2_x, m2_y)] = params.lobe_roughnesses();
    let mut p_h = half_vector_pdf(material, &lobe_slopes(m1_x, m1_y, azimuths), &h) * (1.0 - w2);
    if w2 > 0.0 {
        p_h = p_h + half_vector_pdf(material, &lobe_slopes(m2_x, m2_y, azimuths), &h) * w2;
    }
    // dω_h / dω_l = 1 / (4 v·h).
    let specular = R::select(reflects, p_h / (h.cos_theta_d * 4.0), zero);
    let p = p_cosine * diffuse + (one - p_cosine) * specular;
    R::select(is_above(g) & p.lt(R::splat(f32::INFINITY)), p, zero)
}

/// Samples a direction `l` for view direction `v` and normal `n` (any lengths, any frame) with
/// the numbers `u0`, `u1`, `u2` in [0, 1]. A sample below the surface, or for `v` below it,
/// fails: `pdf` and `weight` are zero (and `l` is the unit normal). Otherwise `pdf` is
/// [`pdf`]`(material, n, l, v)` and `weight` is [`eval`](super::eval())`(material, n, l, v) /
/// pdf`, at the caller's own `n` and `v`: the two agree for any lengths.
#[inline(always)]
#[must_use]
pub fn sample(material: &Material, n: Vec3, v: Vec3, u: [f32; 3]) -> Sample {
    sample_in_frame(material, n, None, v, u)
}

/// [`sample`] in the frame of the tangent `t` (any vector not parallel to `n`), which fixes the
/// sampling frame even for an isotropic material: `pdf` is [`pdf_tangent`] and `weight`
/// [`eval_tangent`](super::eval_tangent)` / pdf`. A zero, non-finite or parallel `t` fails.
#[inline(always)]
#[must_use]
pub fn sample_tangent(material: &Material, n: Vec3, t: Vec3, v: Vec3, u: [f32; 3]) -> Sample {
    sample_in_frame(material, n, Some(t), v, u)
}

/// [`sample`] with the tangent `t`, or in a frame of `n`'s own without.
#[inline(always)]
fn sample_in_frame(material: &Material, n: Vec3, t: Option<Vec3>, v: Vec3, u: [f32; 3]) -> Sample {
    let valid_tangent = t.is_none_or(|t| is_valid_direction(t) && Azimuths::is_valid_tangent(n, t));
    if !(is_valid_direction(n) && is_valid_direction(v) && valid_tangent) {
        return Sample {
            l: Vec3::Z,
            weight: Vec3::ZERO,
            pdf: 0.0,
            lobe: Lobe::Diffuse,
        };
    }
    let shared = &Shared::of(material);
    let s = sample_lanes::<f32, true>(
        material,
        &Params::of(material),
        shared,
        n.into(),
        t.map(V3::from),
        v.into(),
        V3::new(u[0], u[1], u[2]),
    );
    Sample {
        l: s.l.to_vec3(),
        weight: s.weight.to_vec3(),
        pdf: s.pdf,
        lobe: s.lobe(),
    }
}

/// One sample per lane, as [`sample_lanes`] draws them.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Sampled<R: Lanes> {
    /// [`Sample::l`].
    pub l: V3<R>,
    /// [`Sample::weight`].
    pub weight: V3<R>,
    /// [`Sample::pdf`].
    pub pdf: R,
    /// Drawn from the specular lobe ([`Sample::lobe`]).
    pub specular: R::Mask,
    /// Drawn from the multiscatter lobe ([`Sample::lobe`]).
    pub multiscatter: R::Mask,
}

impl Sampled<f32> {
    /// The lobe of the sample.
    #[must_use]
    pub fn lobe(&self) -> Lobe {
        if self.specular {
            Lobe::Specular
        } else if self.multiscatter {
            Lobe::Multiscatter
        } else {
            Lobe::Diffuse
        }
    }
}

/// [`sample_tangent`] (with `t`) or [`sample`] of each lane, for valid directions `n`, `v`,
/// `t` (not parallel to `n`) and numbers `u`, with the parameters `params`; `shared` is
/// `Shared::of(material)`; `M` as in `eval_reflection` (false: without compensation).
#[inline(always)]
#[must_use]
pub(crate) fn sample_lanes<R: Memory, const M: bool>(
    material: &Material,
    params: &Params<R>,
    shared: &Shared,
    n: V3<R>,
    t: Option<V3<R>>,
    v: V3<R>,
    u: V3<R>,
) -> Sampled<R> {
    let (zero, one) = (R::splat(0.0), R::splat(1.0));
    let two_sided = material.two_sided();
    // The cosine at v exactly as the geometry of `pdf` computes it (the same bits), so that
    // the lobe probabilities agree; then the two-sided flip.
    let (n_hat, v_hat, cos_theta_o) = unit_normal_and_view(n, v);
    let (n_hat, cos_theta_o) = if two_sided {
        let flip = cos_theta_o.lt(zero);
        (
            V3::select(flip, n_hat.scale(-one), n_hat),
            R::select(flip, -cos_theta_o, cos_theta_o),
        )
    } else {
        (n_hat, cos_theta_o)
    };
    let sees = zero.lt(cos_theta_o);
    let (x, y) = match t {
        Some(t) => {
            let x = tangent_axis(n_hat, t);
            (x, n_hat.cross(x))
        }
        None => frame(n_hat),
    };
    // A lane whose v is below the surface samples normal incidence in between, and fails.
    let normal_incidence = V3::new(zero, zero, one);
    let wo = V3::select(
        sees,
        V3::new(x.dot_unfused(v_hat), y.dot_unfused(v_hat), cos_theta_o),
        normal_incidence,
    );
    let cos2_phi_o = match t {
        // As the geometry's azimuths: [1, 0] along n.
        Some(_) => {
            let r2 = wo.x.mul_add(wo.x, wo.y * wo.y);
            let along_n = r2.le(R::splat(1e-30));
            Some(R::select(
                along_n,
                one,
                wo.x * wo.x / R::select(along_n, one, r2),
            ))
        }
        None => None,
    };
    let choice = lobe_choice::<R, M>(material, params, wo.z, cos2_phi_o, shared);
    let (p_d, p_cosine) = (choice.diffuse, choice.cosine);
    // A lobe of probability 0 is never chosen, whatever u0 (u0 = 1 with a probability 1
    // included).
    let choose_cosine = one.le(p_cosine) | (zero.lt(p_cosine) & u.x.lt(p_cosine));
    let choose_diffuse = choose_cosine & ((zero.lt(p_d) & u.x.lt(p_d)) | p_d.ge(p_cosine));
    let choose_multiscatter = choose_cosine & !choose_diffuse;
    // The azimuth 2πu2, shared by the two lobes.
    let turn = sin_cos_turn(u.z);
    // Each lobe is drawn when a lane chose it (every lane of a vector may have chosen one).
    let cosine_wi = if R::bits(choose_cosine) != 0 {
        cosine_hemisphere(u.y, turn)
    } else {
        normal_incidence
    };
    // u0 rescaled to the specular lobe (any number where p_cosine = 1: the lobe is not drawn).
    let u0 = (u.x - p_cosine) / R::select(p_cosine.lt(one), one - p_cosine, one);
    let w2 = material.weight2;
    let [first, second] = params.lobe_roughnesses();
    let (m_x, m_y) = if w2 >= 1.0 {
        second
    } else if w2 > 0.0 {
        let is_second = R::splat(1.0 - w2).le(u0);
        (
            R::select(is_second, second.0, first.0),
            R::select(is_second, second.1, first.1),
        )
    } else {
        first
    };
    let m_x = Material::evaluated_roughness(m_x);
    // Without a tangent every lobe is isotropic.
    let m_y = match t {
        Some(_) => Material::evaluated_roughness(m_y),
        None => m_x,
    };
    let wm = if R::bits(!choose_cosine) == 0 {
        normal_incidence
    } else if samples_visible_normals(material) {
        visible_normal(material.distribution, m_x, m_y, wo, u.y, u.z, turn)
    } else {
        normal(material.distribution, m_x, m_y, u.y, turn)
    };
    let specular_wi = wm.scale(wo.dot_unfused(wm) * 2.0) + wo.scale(-one);
    let wi = V3::select(choose_cosine, cosine_wi, specular_wi);
    let l = normalize(x.scale(wi.x) + y.scale(wi.y) + n_hat.scale(wi.z));
    // Below the surface (NaN included) or no direction: failed; such lanes go on with n̂.
    let drawn = sees & zero.lt(wi.z) & is_valid_lanes(l);
    let l = V3::select(drawn, l, n_hat);
    let (geometry, azimuths) = match t {
        Some(t) => {
            let (g, a) = Geometry::with_tangent_lanes(n, t, l, v, two_sided);
            (g, Some(a))
        }
        None => (Geometry::from_lanes(n, l, v, two_sided), None),
    };
    let azimuths = azimuths.as_ref();
    // The geometry's n·v is the cosine of the lobe choice (the same bits) wherever the sample
    // is drawn.
    let pdf = pdf_with(material, params, &geometry, azimuths, p_cosine);
    let ok = drawn & zero.lt(pdf);
    let value = reflection_value::<R, M>(material, params, &geometry, azimuths, shared);
    let p = R::select(ok, pdf, one);
    let weight = V3::new(value.x / p, value.y / p, value.z / p).min(R::splat(f32::MAX));
    let none = V3::splat(zero);
    Sampled {
        l: V3::select(ok, l, n_hat),
        weight: V3::select(ok, weight, none),
        pdf: R::select(ok, pdf, zero),
        specular: sees & !choose_cosine,
        multiscatter: sees & choose_multiscatter,
    }
}

/// An orthonormal frame around the unit vector `n` (Duff et al. 2017).
#[inline(always)]
fn frame<R: Lanes>(n: V3<R>) -> (V3<R>, V3<R>) {
    let one = R::splat(1.0);
    let sign = R::select(n.z.lt(R::splat(0.0)), -one, one);
    let a = -(sign + n.z).recip();
    let b = n.x * n.y * a;
    (
        V3::new(sign * n.x * n.x * a + 1.0, sign * b, -(sign * n.x)),
        V3::new(b, n.y * n.y * a + sign, -n.y),
    )
}

/// `w / |w|` in f32.
#[inline(always)]
fn normalize<R: Lanes>(w: V3<R>) -> V3<R> {
    w.scale(w.dot_unfused(w).sqrt().recip())
}

/// A cosine-distributed direction about `z`, of azimuth `(s, c) = sin_cos_turn(u2)`.
#[inline(always)]
fn cosine_hemisphere<R: Lanes>(u1: R, (s, c): (R, R)) -> V3<R> {
    let r = u1.sqrt();
    let z = (R::splat(1.0) - u1).max(R::splat(0.0)).sqrt();
    V3::new(r * c, r * s, z)
}

/// A micro-normal distributed as `D(h)(n·h)` about `z`, for the roughness `m_x` along `x` and
/// `m_y` along `y` (Blinn–Phong: isotropic of `m_x`), of azimuth `(s, c) = sin_cos_turn(u2)`.
#[inline(always)]
fn normal<R: Lanes>(d: Distribution, m_x: R, m_y: R, u1: R, (s, c): (R, R)) -> V3<R> {
    let (zero, one) = (R::splat(0.0), R::splat(1.0));
    // tan²θ of roughness 1: −ln(1 − u1) and u1/(1 − u1); u1 = 1 gives the horizon.
    let tan2_theta = match d {
        Distribution::Beckmann => {
            let below = u1.lt(one);
            R::select(
                below,
                -ln_1p(-R::select(below, u1, zero)),
                R::splat(f32::INFINITY),
            )
        }
        Distribution::Ggx => u1 / (one - u1),
        // cos^(e+1)θ sinθ: cos θ = u1^(1/(e+2)).
        Distribution::BlinnPhong => {
            let e = super::distribution::blinn_phong_exponent(sqr(m_x));
            let cos_theta = pow_unit(u1, (e + 2.0).recip());
            let sin_theta = (one - sqr(cos_theta)).max(zero).sqrt();
            return V3::new(sin_theta * c, sin_theta * s, cos_theta);
        }
    };
    // The slope of roughness 1, stretched by (m_x, m_y) (Heitz 2014, §5.3).
    let tan_theta = tan2_theta.sqrt();
    normalize(V3::new(m_x * tan_theta * c, m_y * tan_theta * s, one))
}

/// A micro-normal distributed as the visible normals seen from `wo` (local frame, `wo.z > 0`),
/// for the roughness `m_x` along `x` and `m_y` along `y`; `turn = sin_cos_turn(u2)`.
#[inline(always)]
fn visible_normal<R: Memory>(
    d: Distribution,
    m_x: R,
    m_y: R,
    wo: V3<R>,
    u1: R,
    u2: R,
    turn: (R, R),
) -> V3<R> {
    let one = R::splat(1.0);
    // Stretch to the configuration of roughness 1, sample there, unstretch.
    let stretched = normalize(V3::new(m_x * wo.x, m_y * wo.y, wo.z));
    let wm = match d {
        Distribution::Ggx => ggx_visible_normal_unit(stretched, u1, turn),
        _ => {
            let (sx, sy) = beckmann_visible_slope_unit(stretched, u1, u2, turn);
            normalize(V3::new(-sx, -sy, one))
        }
    };
    normalize(V3::new(m_x * wm.x, m_y * wm.y, wm.z.max(R::splat(1e-6))))
}

/// `(x, y) / |(x, y)|`, or `(1, 0)` for `(0, 0)`: the cosine and sine of an azimuth.
#[inline(always)]
fn azimuth<R: Lanes>(x: R, y: R) -> (R, R) {
    let (zero, one) = (R::splat(0.0), R::splat(1.0));
    let len2 = sqr(x) + sqr(y);
    let has_azimuth = zero.lt(len2);
    let len = R::select(has_azimuth, len2, one).sqrt();
    (
        R::select(has_azimuth, x / len, one),
        R::select(has_azimuth, y / len, zero),
    )
}

/// Heitz 2018: a visible normal of GGX with α = 1 seen from the unit `wo`; `(s, c) =
/// sin_cos_turn(u2)`.
#[inline(always)]
fn ggx_visible_normal_unit<R: Lanes>(wo: V3<R>, u1: R, (s, c): (R, R)) -> V3<R> {
    let (zero, one) = (R::splat(0.0), R::splat(1.0));
    let (cos_phi, sin_phi) = azimuth(wo.x, wo.y);
    let t1 = V3::new(-sin_phi, cos_phi, zero);
    let t2 = wo.cross(t1);
    let radius = u1.sqrt();
    let p1 = radius * c;
    let blend = (wo.z + 1.0) * 0.5;
    let p2 = (one - blend) * (one - sqr(p1)).max(zero).sqrt() + blend * radius * s;
    let p3 = (one - sqr(p1) - sqr(p2)).max(zero).sqrt();
    t1.scale(p1) + t2.scale(p2) + wo.scale(p3)
}

/// `√π / 2`: `dx/db = √π/2 · e^{x²}` for `b = erf(x)`.
const SQRT_PI_2: f32 = 0.886_226_9;

/// The largest change of slope `|h|` for which [`slope_after_step`] is used: the series is then
/// within `2e-8 · max(1, |x|)` of `erf⁻¹` (measured against a bisection in f64) for every slope
/// of an `f32` `b` (`|x| < 3.9`), a fraction of an ulp of the micro-normal it gives.
const SERIES_STEP: f32 = 1e-2;

/// `erf⁻¹(erf(x) + Δb)` with `h = Δb · dx/db` at `x`, by Taylor's series of `erf⁻¹` about
/// `erf(x)` to the fourth order: the derivatives of `x(b)` are `g`, `2x g²`, `2(1 + 4x²) g³` and
/// `4x(7 + 12x²) g⁴` with `g = dx/db`, so that `x + h + x h² + (1 + 4x²) h³/3 + x(7 + 12x²) h⁴/6`.
///
/// Why it holds (Newton's step): the residual of a step `δ` from `b` is `C''(ξ) δ²/2` for a
/// `ξ` between `b` and `b − δ`, with `|C''| = N tan θ · dx/db` (`N` the normalization), which
/// grows with `|x|`; over a step with `|h| ≤` [`SERIES_STEP`] it changes by a factor below
/// 1.1, so that `N tan θ |δ| |h|` bounds the residual (twice the estimate at `b`).
#[inline(always)]
fn slope_after_step<R: Lanes>(x: R, h: R) -> R {
    let x2 = sqr(x);
    let h3 = (x2 * 4.0 + 1.0) * (1.0 / 3.0) + x * (x2 * 12.0 + 7.0) * (1.0 / 6.0) * h;
    x + h * (R::splat(1.0) + h * (x + h * h3))
}

/// Jakob 2014: a visible slope of Beckmann with α = 1 seen from the unit `wo`, rotated into the
/// frame of `wo`'s azimuth. Newton–bisection inversion of the slope CDF in the `erf` domain,
/// from the tabulated solution ([`super::slope_starts`]) rather than Jakob's fitted guess. A
/// lane has converged where its residual in `C` is below 1e-6, measured, or bounded after a
/// small step, whose slope then comes from [`slope_after_step`] without another evaluation of
/// `C` (the common case from the tabulated start: one evaluation, not two); `(s, c) =
/// sin_cos_turn(u2)`.
#[inline(always)]
fn beckmann_visible_slope_unit<R: Memory>(wo: V3<R>, u1: R, u2: R, (s, c): (R, R)) -> (R, R) {
    let (zero, one) = (R::splat(0.0), R::splat(1.0));
    // Normal incidence: the visible slopes are the slopes, a 2-D Gaussian.
    let at_normal = R::splat(0.99999).lt(wo.z);
    let below = u1.lt(one);
    let r = if R::bits(at_normal) == 0 {
        zero
    } else {
        R::select(
            below,
            -ln_1p(-R::select(below, u1, zero)),
            R::splat(f32::INFINITY),
        )
        .sqrt()
    };
    // Elsewhere: the lanes at normal incidence compute at 60° in between.
    let cos_theta = R::select(at_normal, R::splat(0.5), wo.z);
    let sin_theta = (one - sqr(cos_theta)).max(zero).sqrt();
    let tan_theta = sin_theta / cos_theta;
    let cot_theta = cos_theta / sin_theta;
    let (mut a, mut c_max) = (-one, erf(cot_theta));
    let mut b = super::slope_starts::start(acos_estimate(cos_theta), u1);
    let tan_theta_pi = tan_theta * FRAC_1_SQRT_PI;
    let normalization = (one + c_max + tan_theta_pi * exp(-sqr(cot_theta))).recip();
    let mut done = at_normal;
    // The slope x = erf⁻¹(b) of each lane, for a converged lane that of its solution.
    let mut x = zero;
    let tolerance = R::splat(1e-6);
    // An opaque count: ten copies of the step unrolled would bloat every kernel.
    for _ in 0..std::hint::black_box(10) {
        // Keep b inside the bracket; also catches a NaN.
        let inside = a.le(b) & b.le(c_max);
        b = R::select(inside, b, (a + c_max) * 0.5);
        // A converged lane keeps its slope (which may come from the series below).
        x = R::select(done, x, erf_inv(b));
        let gaussian = exp(-sqr(x));
        let value = normalization * (one + b + tan_theta_pi * gaussian) - u1;
        let derivative = normalization * (one - x * tan_theta);
        done = done | value.abs().lt(tolerance);
        if R::bits(!done) == 0 {
            break;
        }
        // A converged lane keeps its b (and its bracket).
        let high = zero.lt(value) & !done;
        let low = !zero.lt(value) & !done;
        c_max = R::select(high, b, c_max);
        a = R::select(low, b, a);
        let step = value / derivative;
        let next = b - step;
        // The step's change of slope to first order, h = −step · dx/db with dx/db = √π/2 ·
        // e^{x²}; where it is small, the step's own residual is bounded and the slope at `next`
        // is a series in h, so that the lane needs no further evaluation of C.
        let h = -(step * SQRT_PI_2) / gaussian;
        let predicted = !done
            & h.abs().le(R::splat(SERIES_STEP))
            & a.le(next)
            & next.le(c_max)
            & (normalization * tan_theta * step.abs() * h.abs()).lt(tolerance);
        x = R::select(predicted, slope_after_step(x, h), x);
        b = R::select(done, b, next);
        done = done | predicted;
        if R::bits(!done) == 0 {
            break;
        }
    }
    // A lane still not converged after the last step moved its b since.
    if R::bits(!done) != 0 {
        x = R::select(done, x, erf_inv(b));
    }
    let y = erf_inv(u2.clamp(1e-6, 1.0 - 1e-6) * 2.0 - 1.0);
    let (sx, sy) = (
        R::select(at_normal, r * c, x),
        R::select(at_normal, r * s, y),
    );
    // Rotate by the azimuth of wo.
    let (cos_phi, sin_phi) = azimuth(wo.x, wo.y);
    (cos_phi * sx - sin_phi * sy, sin_phi * sx + cos_phi * sy)
}
