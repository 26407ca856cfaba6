//! Importance sampling of the model and the density of what it samples.
//!
//! A sample first picks the diffuse or the specular lobe with `u0`, then, for the specular lobe
//! with two roughnesses, one of the two lobes by its weight; `(u1, u2)` then give the direction:
//!
//! - diffuse: cosine-weighted (Malley's method);
//! - specular with Smith masking and a Beckmann or GGX distribution: the distribution of visible
//!   normals (Heitz & d'Eon 2014), sampled for GGX as in Heitz 2018 ("Sampling the GGX
//!   Distribution of Visible Normals", JCGT 7(4)) and for Beckmann as in Jakob 2014 ("An
//!   Improved Visible Normal Sampling Routine for the Beckmann Distribution"), with its
//!   normal-incidence branch;
//! - other specular lobes (V-cavity masking, Blinn–Phong): `D(h)(n·h)` (Walter et al. 2007,
//!   §5.3).
//!
//! The probability of the diffuse lobe is `a_d / (a_d + a_s)` with the luminances
//! `a_d = Y(kd)` and `a_s = Y(ks·F(n·v))`: an estimate of the two albedos at `v`.
//!
//! [`pdf`] is the exact solid-angle density of [`sample`], lobe choices included. It integrates
//! to the probability that a sample is valid (lands above the surface), not necessarily 1.

use super::anisotropy::Slopes;
pub use super::enums::Lobe;
use super::eval::{Params, eval_geometry, lobe_slopes};
use super::geometry::{Azimuths, Geometry, cos_theta, is_valid_direction};
use super::material::{Distribution, Masking, Material};
use super::math::{FRAC_1_SQRT_PI, erfcx, sqr};
use glam::Vec3;
use std::f32::consts::{FRAC_1_PI, TAU};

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
    u.iter().all(|x| (0.0..=1.0).contains(x))
}

/// Luminance weights of linear Rec. 709 RGB.
const LUMINANCE: Vec3 = Vec3::new(0.2126, 0.7152, 0.0722);

/// The probability of choosing the diffuse lobe at `v`, whose cosine with the normal is
/// `cos_theta_o > 0`.
#[must_use]
pub fn diffuse_probability(material: &Material, cos_theta_o: f32) -> f32 {
    let a_d = material.diffuse.dot(LUMINANCE);
    let a_s = (material.specular
        * material
            .fresnel
            .eval(cos_theta_o.min(1.0), material.eta, material.k))
    .dot(LUMINANCE);
    if a_d + a_s > 0.0 {
        a_d / (a_d + a_s)
    } else {
        1.0
    }
}

/// Whether a specular lobe of `m` samples visible normals (else `D(h)(n·h)`).
fn samples_visible_normals(material: &Material) -> bool {
    material.masking == Masking::Smith && material.distribution != Distribution::BlinnPhong
}

/// The density of half vector directions of one specular lobe of `slopes`.
fn half_vector_pdf(material: &Material, slopes: &Slopes<f32>, g: &Geometry) -> f32 {
    let d = material
        .distribution
        .d(slopes.m2_m, g.cos_theta_m, g.sin2_theta_m)
        * slopes.d_scale;
    if samples_visible_normals(material) {
        // D_v(h) = G1(v) max(0, v·h) D(h) / (n·v).
        let g1 = 1.0
            / (1.0
                + material
                    .distribution
                    .lambda(slopes.m2_o, g.cos_theta_o, g.sin2_theta_o));
        g1 * g.cos_theta_d * d / g.cos_theta_o
    } else {
        d * g.cos_theta_m
    }
}

/// The solid-angle density with which [`sample`] returns `l` for view direction `v` and normal
/// `n` (any lengths, any frame). Zero below the surface and for zero or non-finite vectors.
#[must_use]
pub fn pdf(material: &Material, n: Vec3, l: Vec3, v: Vec3) -> f32 {
    match Geometry::new(n, l, v, material.two_sided()) {
        Some(g) => pdf_geometry(material, &g, None),
        None => 0.0,
    }
}

/// The density with which [`sample_tangent`] returns `l`: [`pdf`] in the frame of the tangent
/// `t`. Zero also for `t` parallel to `n`.
#[must_use]
pub fn pdf_tangent(material: &Material, n: Vec3, t: Vec3, l: Vec3, v: Vec3) -> f32 {
    match Geometry::with_tangent(n, t, l, v, material.two_sided()) {
        Some((g, azimuths)) => pdf_geometry(material, &g, Some(&azimuths)),
        None => 0.0,
    }
}

/// [`pdf`] of a geometry, anisotropic with `azimuths`.
fn pdf_geometry(material: &Material, g: &Geometry, azimuths: Option<&Azimuths>) -> f32 {
    if !(g.cos_theta_i > 0.0 && g.cos_theta_o > 0.0) {
        return 0.0;
    }
    let p_d = diffuse_probability(material, g.cos_theta_o);
    let diffuse = g.cos_theta_i * FRAC_1_PI;
    let specular = if g.is_reflection() {
        let w2 = material.weight2;
        let [(m1_x, m1_y), (m2_x, m2_y)] = Params::of(material).lobe_roughnesses();
        let mut p_h = (1.0 - w2) * half_vector_pdf(material, &lobe_slopes(m1_x, m1_y, azimuths), g);
        if w2 > 0.0 {
            p_h += w2 * half_vector_pdf(material, &lobe_slopes(m2_x, m2_y, azimuths), g);
        }
        // dω_h / dω_l = 1 / (4 v·h).
        p_h / (4.0 * g.cos_theta_d)
    } else {
        0.0
    };
    let p = p_d * diffuse + (1.0 - p_d) * specular;
    if p.is_finite() { p } else { 0.0 }
}

/// An orthonormal frame around the unit vector `n` (Duff et al. 2017).
fn frame(n: Vec3) -> (Vec3, Vec3) {
    let sign = 1.0f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        Vec3::new(b, sign + n.y * n.y * a, -n.y),
    )
}

/// Samples a direction `l` for view direction `v` and normal `n` (any lengths, any frame) with
/// the numbers `u0`, `u1`, `u2` in [0, 1]. A sample below the surface, or for `v` below it,
/// fails: `pdf` and `weight` are zero (and `l` is the unit normal). Otherwise `pdf` is
/// [`pdf`]`(material, n, l, v)` and `weight` is [`eval`](super::eval())`(material, n, l, v) /
/// pdf`, at the caller's own `n` and `v`: the two agree for any lengths.
#[must_use]
pub fn sample(material: &Material, n: Vec3, v: Vec3, u: [f32; 3]) -> Sample {
    sample_in_frame(material, n, None, v, u)
}

/// [`sample`] in the frame of the tangent `t` (any vector not parallel to `n`), which fixes the
/// sampling frame even for an isotropic material: `pdf` is [`pdf_tangent`] and `weight`
/// [`eval_tangent`](super::eval_tangent)` / pdf`. A zero, non-finite or parallel `t` fails.
#[must_use]
pub fn sample_tangent(material: &Material, n: Vec3, t: Vec3, v: Vec3, u: [f32; 3]) -> Sample {
    sample_in_frame(material, n, Some(t), v, u)
}

/// [`sample`] with the tangent `t`, or in a frame of `n`'s own without.
fn sample_in_frame(material: &Material, n: Vec3, t: Option<Vec3>, v: Vec3, u: [f32; 3]) -> Sample {
    let failed = |n: Vec3, lobe| Sample {
        l: n,
        weight: Vec3::ZERO,
        pdf: 0.0,
        lobe,
    };
    let valid_tangent = t.is_none_or(|t| is_valid_direction(t) && Azimuths::is_valid_tangent(n, t));
    if !(is_valid_direction(n) && is_valid_direction(v) && valid_tangent) {
        return failed(Vec3::Z, Lobe::Diffuse);
    }
    // The cosine at v exactly as `pdf`'s geometry computes it (the same bits), so that the
    // lobe probabilities agree; then the two-sided flip.
    let cos_theta_o = cos_theta(n, v);
    let flip = material.two_sided() && cos_theta_o < 0.0;
    let (cos_theta_o, sign) = if flip {
        (-cos_theta_o, -1.0)
    } else {
        (cos_theta_o, 1.0)
    };
    // Unit vectors from f64, where every f32 vector's length is representable: the frame does
    // not depend on the lengths of n and v (scaling them by a power of two changes no bit).
    let (n_hat, v_hat) = (sign * unit(n), unit(v));
    if cos_theta_o <= 0.0 {
        return failed(n_hat, Lobe::Diffuse);
    }
    let (x, y) = match t {
        Some(t) => tangent_frame(n_hat, t),
        None => frame(n_hat),
    };
    let wo = Vec3::new(x.dot(v_hat), y.dot(v_hat), cos_theta_o);
    let p_d = diffuse_probability(material, cos_theta_o);
    // A lobe of probability 0 is never chosen, whatever u0 (u0 = 1 with p_d = 1 included).
    let choose_diffuse = p_d >= 1.0 || (p_d > 0.0 && u[0] < p_d);
    let (wi, lobe) = if choose_diffuse {
        (cosine_hemisphere(u[1], u[2]), Lobe::Diffuse)
    } else {
        let u0 = (u[0] - p_d) / (1.0 - p_d);
        let w2 = material.weight2;
        let second = w2 >= 1.0 || (w2 > 0.0 && u0 >= 1.0 - w2);
        let lobes = Params::of(material).lobe_roughnesses();
        let (m_x, m_y) = lobes[usize::from(second)];
        let (m_x, m_y) = (
            Material::evaluated_roughness(m_x),
            // Without a tangent every lobe is isotropic.
            Material::evaluated_roughness(if t.is_some() { m_y } else { m_x }),
        );
        let wm = if samples_visible_normals(material) {
            visible_normal(material.distribution, m_x, m_y, wo, u[1], u[2])
        } else {
            normal(material.distribution, m_x, m_y, u[1], u[2])
        };
        (2.0 * wo.dot(wm) * wm - wo, Lobe::Specular)
    };
    if wi.z.is_nan() || wi.z <= 0.0 {
        return failed(n_hat, lobe);
    }
    let l = (x * wi.x + y * wi.y + n_hat * wi.z).normalize();
    let two_sided = material.two_sided();
    let geometry = match t {
        Some(t) => Geometry::with_tangent(n, t, l, v, two_sided).map(|(g, a)| (g, Some(a))),
        None => Geometry::new(n, l, v, two_sided).map(|g| (g, None)),
    };
    let Some((geometry, azimuths)) = geometry else {
        return failed(n_hat, lobe);
    };
    let azimuths = azimuths.as_ref();
    let p = pdf_geometry(material, &geometry, azimuths);
    if p.is_nan() || p <= 0.0 {
        return failed(n_hat, lobe);
    }
    let value = eval_geometry(material, &geometry, azimuths).total();
    let weight = (value / p).min(Vec3::splat(f32::MAX));
    Sample {
        l,
        weight,
        pdf: p,
        lobe,
    }
}

/// `w / |w|`, formed in f64.
fn unit(w: Vec3) -> Vec3 {
    w.as_dvec3().normalize().as_vec3()
}

/// The frame `(x, y)` of the unit `n` and the tangent `t`: `x` is `t` made orthogonal to `n`
/// (in f64) and normalized, `y = n × x`.
fn tangent_frame(n: Vec3, t: Vec3) -> (Vec3, Vec3) {
    let (n64, t64) = (n.as_dvec3(), t.as_dvec3());
    let x = (t64 - n64 * n64.dot(t64)).normalize().as_vec3();
    (x, n.cross(x))
}

/// A cosine-distributed direction about `z`.
fn cosine_hemisphere(u1: f32, u2: f32) -> Vec3 {
    let r = u1.sqrt();
    let (s, c) = (TAU * u2).sin_cos();
    Vec3::new(r * c, r * s, (1.0 - u1).max(0.0).sqrt())
}

/// A micro-normal distributed as `D(h)(n·h)` about `z`, for the roughness `m_x` along `x` and
/// `m_y` along `y` (Blinn–Phong: isotropic of `m_x`).
fn normal(d: Distribution, m_x: f32, m_y: f32, u1: f32, u2: f32) -> Vec3 {
    let phi = TAU * u2;
    // tan²θ of roughness 1: −ln(1 − u1) and u1/(1 − u1); u1 = 1 gives the horizon.
    let tan2_theta = match d {
        Distribution::Beckmann => -(-u1).ln_1p(),
        Distribution::Ggx => u1 / (1.0 - u1),
        // cos^(e+1)θ sinθ: cos θ = u1^(1/(e+2)).
        Distribution::BlinnPhong => {
            let e = super::distribution::blinn_phong_exponent(sqr(m_x));
            return spherical(u1.powf(1.0 / (e + 2.0)), phi);
        }
    };
    // The slope of roughness 1, stretched by (m_x, m_y) (Heitz 2014, §5.3).
    let tan_theta = tan2_theta.sqrt();
    let (s, c) = phi.sin_cos();
    Vec3::new(m_x * tan_theta * c, m_y * tan_theta * s, 1.0).normalize()
}

/// The unit vector with `cos θ` and azimuth `phi` about `z`.
fn spherical(cos_theta: f32, phi: f32) -> Vec3 {
    let sin_theta = (1.0 - sqr(cos_theta)).max(0.0).sqrt();
    let (s, c) = phi.sin_cos();
    Vec3::new(sin_theta * c, sin_theta * s, cos_theta)
}

/// A micro-normal distributed as the visible normals seen from `wo` (local frame, `wo.z > 0`),
/// for the roughness `m_x` along `x` and `m_y` along `y`.
fn visible_normal(d: Distribution, m_x: f32, m_y: f32, wo: Vec3, u1: f32, u2: f32) -> Vec3 {
    // Stretch to the configuration of roughness 1, sample there, unstretch.
    let stretched = Vec3::new(m_x * wo.x, m_y * wo.y, wo.z).normalize();
    let wm = match d {
        Distribution::Ggx => ggx_visible_normal_unit(stretched, u1, u2),
        _ => {
            let (sx, sy) = beckmann_visible_slope_unit(stretched, u1, u2);
            Vec3::new(-sx, -sy, 1.0).normalize()
        }
    };
    Vec3::new(m_x * wm.x, m_y * wm.y, wm.z.max(1e-6)).normalize()
}

/// Heitz 2018: a visible normal of GGX with α = 1 seen from the unit `wo`.
fn ggx_visible_normal_unit(wo: Vec3, u1: f32, u2: f32) -> Vec3 {
    let len2 = sqr(wo.x) + sqr(wo.y);
    let t1 = if len2 > 0.0 {
        Vec3::new(-wo.y, wo.x, 0.0) / len2.sqrt()
    } else {
        Vec3::X
    };
    let t2 = wo.cross(t1);
    let radius = u1.sqrt();
    let (s, c) = (TAU * u2).sin_cos();
    let p1 = radius * c;
    let blend = 0.5 * (1.0 + wo.z);
    let p2 = (1.0 - blend) * (1.0 - sqr(p1)).max(0.0).sqrt() + blend * radius * s;
    let p3 = (1.0 - sqr(p1) - sqr(p2)).max(0.0).sqrt();
    p1 * t1 + p2 * t2 + p3 * wo
}

/// Jakob 2014: a visible slope of Beckmann with α = 1 seen from the unit `wo`, rotated into the
/// frame of `wo`'s azimuth. Newton–bisection inversion of the slope CDF in the `erf` domain.
fn beckmann_visible_slope_unit(wo: Vec3, u1: f32, u2: f32) -> (f32, f32) {
    let (sx, sy) = if wo.z > 0.99999 {
        // Normal incidence: the visible slopes are the slopes, a 2-D Gaussian.
        let r = (-(-u1).ln_1p()).sqrt();
        let (s, c) = (TAU * u2).sin_cos();
        (r * c, r * s)
    } else {
        let sin_theta = (1.0 - sqr(wo.z)).max(0.0).sqrt();
        let tan_theta = sin_theta / wo.z;
        let cot_theta = wo.z / sin_theta;
        let theta = wo.z.acos();
        let (mut a, mut c) = (-1.0f32, erf(cot_theta));
        let fit = 1.0 + theta * (-0.876 + theta * (0.4265 - 0.0594 * theta));
        let mut b = c - (1.0 + c) * (1.0 - u1).powf(fit);
        let normalization = 1.0 / (1.0 + c + FRAC_1_SQRT_PI * tan_theta * (-sqr(cot_theta)).exp());
        for _ in 0..10 {
            // Keep b inside the bracket; also catches a NaN.
            if !(b >= a && b <= c) {
                b = 0.5 * (a + c);
            }
            let x = erf_inv(b);
            let value =
                normalization * (1.0 + b + FRAC_1_SQRT_PI * tan_theta * (-sqr(x)).exp()) - u1;
            let derivative = normalization * (1.0 - x * tan_theta);
            if value.abs() < 1e-6 {
                break;
            }
            if value > 0.0 {
                c = b;
            } else {
                a = b;
            }
            b -= value / derivative;
        }
        (erf_inv(b), erf_inv(2.0 * u2.clamp(1e-6, 1.0 - 1e-6) - 1.0))
    };
    // Rotate by the azimuth of wo.
    let len = (sqr(wo.x) + sqr(wo.y)).sqrt();
    let (cos_phi, sin_phi) = if len > 0.0 {
        (wo.x / len, wo.y / len)
    } else {
        (1.0, 0.0)
    };
    (cos_phi * sx - sin_phi * sy, sin_phi * sx + cos_phi * sy)
}

/// `erf(x)` from [`erfcx`]: `1 − e^{−x²} erfcx(|x|)`, odd.
fn erf(x: f32) -> f32 {
    let a = x.abs();
    (1.0 - (-a * a).exp() * erfcx(a)).copysign(x)
}

/// The inverse of `erf` on (−1, 1) (Giles 2010, "Approximating the erfinv function", the
/// single-precision branch pair); ±∞ at ±1.
fn erf_inv(x: f32) -> f32 {
    let w = -((1.0 - x) * (1.0 + x)).ln();
    let p = if w < 5.0 {
        let w = w - 2.5;
        let mut p = 2.810_226_4e-8;
        for c in [
            3.432_739_4e-7,
            -3.523_387_7e-6,
            -4.391_506_5e-6,
            2.185_808_7e-4,
            -1.253_725e-3,
            -4.177_681_6e-3,
            0.246_640_73,
            1.501_409_4,
        ] {
            p = c + p * w;
        }
        p
    } else {
        let w = w.sqrt() - 3.0;
        let mut p = -2.002_142_6e-4;
        for c in [
            1.009_505_6e-4,
            1.349_343_2e-3,
            -3.673_428_4e-3,
            5.739_507_7e-3,
            -7.622_461_3e-3,
            9.438_870_5e-3,
            1.001_674,
            2.832_976_8,
        ] {
            p = c + p * w;
        }
        p
    };
    p * x
}
