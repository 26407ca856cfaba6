//! Deterministic quadratures of the model itself: the directional albedo `E(μ_o, m)` of one
//! single-scattering lobe with `F = 1`, the tables of it, and the albedo of any physical
//! material with its energy compensation ([`furnace_albedo`], for the furnace tests and the
//! plot of `examples/albedo_plot.rs`).
//!
//! `E(μ_o) = ∫ f(l, v) cos θ_i dω_l` is integrated over the half vector `wm` (Walter et al.
//! 2007, eq. 14: `dω_l = 4 (v·wm) dω_m`) in the variable `u` of the distribution's CDF of
//! `cos θ_m`-weighted slopes (`u = 1 − exp(−tan²θ_m/m²)` for Beckmann, `tan²θ_m/(m² + tan²θ_m)`
//! for GGX), where the sharpest lobe is as smooth as the roughest; and in the azimuth of `wm`
//! over the arc whose reflected `l` is above the horizon, found in closed form, so that no
//! integrand is cut by the horizon. Both are Gauss–Legendre rules.
//!
//! An anisotropic lobe of roughness `(m_x, m_y)` is the isotropic lobe of roughness 1
//! stretched (Heitz 2014, §5.3): [`anisotropic_half_vector_integral`] integrates in the CDF
//! variable and the azimuth of the unstretched slopes `s`, `p = (m_x s_x, m_y s_y)`. In slope
//! space the half vectors that reflect `v` above the horizon fill the disk `|p + v_xy/v_z|² <
//! 1 + |v_xy/v_z|²`, so along each azimuth the rule stops at the disk's edge, in closed form;
//! the azimuth takes an adaptive rule.

use super::super::eval::Terms;
use super::super::material::{Distribution, Form, Fresnel, Masking, Material, Multiscatter};
use super::{
    ANISOTROPIC_CELLS, ANISOTROPIC_COS_NODES, ANISOTROPIC_ROUGHNESS_NODES, ASPECT_NODES,
    AZIMUTH_NODES, AlbedoTable, AnisotropicTable, COS_NODES, ROUGHNESS_NODES, anisotropic_index,
    anisotropic_node, azimuth_coordinate, cos_theta_of_node, cos2_phi_of_azimuth_node,
    roughness_of_node,
};
use glam::{DVec3, Vec3};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// The `N`-point Gauss–Legendre rule on `[0, 1]`: `(node, weight)` pairs, weights summing to 1.
#[must_use]
pub fn gauss_legendre<const N: usize>() -> [(f64, f64); N] {
    let mut rule = [(0.0, 0.0); N];
    let n = N as f64;
    for (i, node) in rule.iter_mut().enumerate() {
        // Newton's iteration on P_N from the asymptotic estimate of the i-th root.
        let mut x = (PI * (i as f64 + 0.75) / (n + 0.5)).cos();
        let mut derivative = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=N {
                let k = k as f64;
                (p0, p1) = (p1, ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k);
            }
            derivative = n * (x * p1 - p0) / (x * x - 1.0);
            let step = p1 / derivative;
            x -= step;
            if step.abs() < 1e-15 {
                break;
            }
        }
        let weight = 2.0 / ((1.0 - x * x) * derivative * derivative);
        *node = ((1.0 - x) / 2.0, weight / 2.0);
    }
    rule
}

/// The material whose `eval` is the single-scattering lobe of `distribution` and `masking` at
/// roughness `m` with `F = 1`: physical form, specular 1, no diffuse term, one lobe.
#[must_use]
pub fn white_lobe(distribution: Distribution, masking: Masking, m: f32) -> Material {
    Material {
        form: Form::Physical,
        distribution,
        masking,
        fresnel: Fresnel::One,
        roughness: m,
        weight2: 0.0,
        diffuse: Vec3::ZERO,
        specular: Vec3::ONE,
        ..Material::DEFAULT
    }
}

/// `E(μ_o)` of `material` (which should have `F = 1` for the albedo the tables hold): the
/// integral of [`crate::model::eval()`] (its first channel) over the hemisphere of `l` for `v` at
/// `cos θ_o = cos_theta_o` in `(0, 1]` and `n = z`, by [`half_vector_integral`] in the variables
/// of `material`'s distribution and roughness (with a second lobe the rule is less exact, not
/// wrong).
#[must_use]
pub fn directional_albedo<const U: usize, const P: usize>(
    material: &Material,
    cos_theta_o: f64,
) -> f64 {
    half_vector_integral::<U, P>(
        material.distribution,
        material.roughness,
        cos_theta_o,
        |l, v| crate::model::eval(material, Vec3::Z, l, v),
    )
    .x
}

/// The directional albedo, per channel, of a physical `material` at `cos θ_o = cos_theta_o`
/// in `(0, 1]` with `n = z`, energy compensation included: the integral of its `eval` over the
/// hemisphere of `l`. The specular lobes (and `SCALE`'s share of them, which has their shape) by
/// [`half_vector_integral`] in the variables of the first lobe; the smooth parts, the diffuse
/// term and `LOBE`'s lobe, by a Gauss–Legendre rule in `(√cos θ_i, φ_i)`.
#[must_use]
pub fn furnace_albedo(material: &Material, cos_theta_o: f64) -> DVec3 {
    let terms = |l: Vec3, v: Vec3| crate::model::eval_terms(material, Vec3::Z, l, v);
    let lobe = material.multiscatter == Multiscatter::Lobe;
    let specular = half_vector_integral::<48, 48>(
        material.distribution,
        material.roughness,
        cos_theta_o,
        |l, v| shaped_part(&terms(l, v), lobe),
    );
    let sin_theta_o = (1.0 - cos_theta_o * cos_theta_o).max(0.0).sqrt();
    let v = DVec3::new(sin_theta_o, 0.0, cos_theta_o);
    specular + smooth_integral(v, |l, v| smooth_part(&terms(l, v), lobe))
}

/// [`furnace_albedo`] of an anisotropic `material` (`roughness` along `x`, `roughness_y` along
/// `y`) at the unit view direction `wo` above the horizon of `n = z`: the specular lobes by
/// [`anisotropic_half_vector_integral`].
#[must_use]
pub fn furnace_albedo_tangent(material: &Material, wo: DVec3) -> DVec3 {
    let terms =
        |l: Vec3, v: Vec3| crate::model::eval_terms_tangent(material, Vec3::Z, Vec3::X, l, v);
    let lobe = material.multiscatter == Multiscatter::Lobe;
    let specular = anisotropic_half_vector_integral::<48>(
        material.distribution,
        material.roughness,
        material.roughness_along_bitangent(),
        wo,
        |l, v| shaped_part(&terms(l, v), lobe),
    );
    specular + smooth_integral(wo, |l, v| smooth_part(&terms(l, v), lobe))
}

/// The parts of `terms` shaped like the specular lobes: the lobes, and `SCALE`'s share.
fn shaped_part(terms: &Terms, lobe: bool) -> Vec3 {
    if lobe {
        terms.specular
    } else {
        terms.specular + terms.multiscatter
    }
}

/// The smooth parts of `terms`: the diffuse term, and `LOBE`'s lobe.
fn smooth_part(terms: &Terms, lobe: bool) -> Vec3 {
    if lobe {
        terms.diffuse + terms.multiscatter
    } else {
        terms.diffuse
    }
}

/// The unit vector at the polar angle of sine `sin_theta` and cosine `cos_theta` from `z`, and
/// at the azimuth `phi` from `x`.
fn spherical(sin_theta: f64, cos_theta: f64, phi: f64) -> DVec3 {
    let (sin_phi, cos_phi) = phi.sin_cos();
    DVec3::new(sin_theta * cos_phi, sin_theta * sin_phi, cos_theta)
}

/// `∫ value(l, v) dω_l` over the hemisphere of `n = z` for a smooth `value` (a cosine-weighted
/// lobe), by a product Gauss–Legendre rule in `(√cos θ_i, φ_i)`.
fn smooth_integral(v: DVec3, mut value: impl FnMut(Vec3, Vec3) -> Vec3) -> DVec3 {
    let (rule_s, rule_phi) = (gauss_legendre::<32>(), gauss_legendre::<64>());
    let mut sum = DVec3::ZERO;
    for &(s, w_s) in &rule_s {
        // cos θ_i = s²: dω = 2s ds dφ.
        let (cos_theta_i, sin_theta_i) = (s * s, (1.0 - s.powi(4)).sqrt());
        for &(t, w_t) in &rule_phi {
            let l = spherical(sin_theta_i, cos_theta_i, TAU * t);
            let value = value(l.as_vec3(), v.as_vec3()).as_dvec3();
            sum += value * (2.0 * s * w_s * TAU * w_t);
        }
    }
    sum
}

/// `∫ value(l, v) dω_l` over the hemisphere of `n = z` for `v` at `cos θ_o = cos_theta_o` in
/// `(0, 1]`, per channel, by Gauss–Legendre rules of `U` points in `θ_m` (twice: module doc)
/// and `P` in the azimuth of `wm`, in the variables of `distribution` (Blinn–Phong: Beckmann's)
/// of roughness `m`: exact for smooth functions of the lobe's shape, however sharp.
#[must_use]
pub fn half_vector_integral<const U: usize, const P: usize>(
    distribution: Distribution,
    m: f32,
    cos_theta_o: f64,
    mut value: impl FnMut(Vec3, Vec3) -> Vec3,
) -> DVec3 {
    let m2 = f64::from(Material::evaluated_roughness(m)).powi(2);
    let sin_theta_o = (1.0 - cos_theta_o * cos_theta_o).max(0.0).sqrt();
    let theta_o = cos_theta_o.acos();
    let v = DVec3::new(sin_theta_o, 0.0, cos_theta_o);
    // The CDF u of θ_m and its inverse, tan²θ_m of u.
    // Functions of (tan²θ_m or u, m²).
    type Map = fn(f64, f64) -> f64;
    let (cdf, tan2_of): (Map, Map) = match distribution {
        Distribution::Ggx => (|t2, m2| t2 / (m2 + t2), |u, m2| m2 * u / (1.0 - u)),
        _ => (|t2, m2| -(-t2 / m2).exp_m1(), |u, m2| -m2 * (-u).ln_1p()),
    };
    let u_at = |theta: f64| cdf(theta.tan().powi(2), m2);
    // Every wm with θ_m < θ_full reflects v above the horizon at every azimuth; from there the
    // arc of azimuths shrinks to nothing at θ_max, where wm faces v (at φ_m = 0, l is at
    // 2θ_m − θ_o from n; at φ_m = π, at 2θ_m + θ_o).
    let (u_full, u_max) = (
        u_at((FRAC_PI_2 - theta_o) / 2.0),
        u_at((FRAC_PI_2 + theta_o) / 2.0),
    );
    let (rule_u, rule_p) = (gauss_legendre::<U>(), gauss_legendre::<P>());
    let mut sum = DVec3::ZERO;
    let mut slice = |u: f64, weight_u: f64| {
        // An empty interval (at μ_o = 1 the arc is full up to θ_max) or all of the CDF.
        if !(weight_u > 0.0 && u < 1.0) {
            return;
        }
        let tan2_theta_m = tan2_of(u, m2);
        let cos_theta_m = (1.0 + tan2_theta_m).sqrt().recip();
        let sin_theta_m = tan2_theta_m.sqrt() * cos_theta_m;
        // D cos θ_m dω_m = du dφ_m / 2π: D cos θ_m = (dCDF/dtan²θ_m) / (π cos³θ_m).
        let d_cos = match distribution {
            Distribution::Ggx => (1.0 - u) * (1.0 - u) / m2,
            _ => (1.0 - u) / m2,
        } / (PI * cos_theta_m.powi(3));
        // l = 2(v·wm) wm − v is above the horizon for cos φ_m > c: the arc [−φ_max, φ_max].
        let c = cos_theta_o * (1.0 - 2.0 * cos_theta_m * cos_theta_m)
            / (2.0 * sin_theta_o * sin_theta_m * cos_theta_m);
        let phi_max = if c.is_nan() {
            PI
        } else {
            c.clamp(-1.0, 1.0).acos()
        };
        for &(p, weight_p) in &rule_p {
            let wm = spherical(sin_theta_m, cos_theta_m, phi_max * p);
            let v_dot_m = v.dot(wm);
            let l = wm * (2.0 * v_dot_m) - v;
            let value = value(l.as_vec3(), v.as_vec3()).as_dvec3();
            // 2 φ_max/2π of the slice (the lobe is symmetric about the plane of n and v), and
            // 4 (v·wm) the Jacobian of the reflection.
            sum += value * (weight_u * weight_p * (phi_max / PI) * 4.0 * v_dot_m / d_cos);
        }
    };
    for &(s, weight) in &rule_u {
        slice(u_full * s, u_full * weight);
        // The arc's length goes like a square root at both ends of [u_full, u_max]: the
        // smoothstep s²(3 − 2s) makes it smooth in s.
        let width = u_max - u_full;
        slice(
            u_full + width * s * s * (3.0 - 2.0 * s),
            width * 6.0 * s * (1.0 - s) * weight,
        );
    }
    sum
}

/// `∫ value(l, v) dω_l` over the hemisphere of `n = z` for the unit view direction `wo` above
/// the horizon, per channel, for a lobe of `distribution` (Blinn–Phong: Beckmann's) of
/// roughness `m_x` along `x` and `m_y` along `y`: `U` Gauss–Legendre points in the CDF
/// variable of the unstretched slopes, and adaptive Simpson's rule in their azimuth to
/// [`AZIMUTH_TOLERANCE`] (module doc). At grazing views the edge of the disk passes close to
/// `n`, and the extent of the slopes along an azimuth grows from nearly 0 to far in the tail
/// over a small range of azimuths: an adaptive rule finds it, a fixed one would not.
#[must_use]
pub fn anisotropic_half_vector_integral<const U: usize>(
    distribution: Distribution,
    m_x: f32,
    m_y: f32,
    wo: DVec3,
    mut value: impl FnMut(Vec3, Vec3) -> Vec3,
) -> DVec3 {
    let m_x = f64::from(Material::evaluated_roughness(m_x));
    let m_y = f64::from(Material::evaluated_roughness(m_y));
    // The unit roughness's CDF u of s², its inverse, and its slope density in u.
    type Map = fn(f64) -> f64;
    let (cdf, s2_of, density): (Map, Map, Map) = match distribution {
        Distribution::Ggx => (
            |s2| s2 / (1.0 + s2),
            |u| u / (1.0 - u),
            |u| (1.0 - u) * (1.0 - u) / PI,
        ),
        _ => (|s2| -(-s2).exp_m1(), |u| -(-u).ln_1p(), |u| (1.0 - u) / PI),
    };
    // The disk of reflecting slopes is centred at −c.
    let c = (wo.x / wo.z, wo.y / wo.z);
    let rule = gauss_legendre::<U>();
    // ∫ value dω_l over the slopes of one azimuth φ, per unit of φ.
    let mut slice = |phi: f64| {
        let (sin_phi, cos_phi) = phi.sin_cos();
        // Along the azimuth p = r q: the disk's edge at the positive root of r² q·q + 2 r q·c = 1,
        // written without cancellation.
        let q = (m_x * cos_phi, m_y * sin_phi);
        let (a, b) = (q.0 * q.0 + q.1 * q.1, q.0 * c.0 + q.1 * c.1);
        let root = (b * b + a).sqrt();
        let r_max = if b >= 0.0 {
            (b + root).recip()
        } else {
            (root - b) / a
        };
        let u_max = cdf(r_max * r_max);
        let mut sum = DVec3::ZERO;
        for &(s, weight) in &rule {
            // u = u_max (1 − (1 − s)²): dense towards the edge, where the integrand may have a
            // square-root edge (the horizon) and GGX's tail a (1 − u)^(−1/2) singularity.
            let u = u_max * (1.0 - (1.0 - s) * (1.0 - s));
            let weight = weight * 2.0 * (1.0 - s);
            let r = s2_of(u).sqrt();
            let p = (r * q.0, r * q.1);
            let cos_theta_m = (1.0 + p.0 * p.0 + p.1 * p.1).sqrt().recip();
            let wm = DVec3::new(-p.0, -p.1, 1.0) * cos_theta_m;
            // D cos θ_m dω_m = du dφ / 2π, D cos θ_m = P22(p)/cos³θ_m, P22(p) = P22₁(s)/(m_x m_y).
            let d_cos = density(u) / (m_x * m_y * cos_theta_m.powi(3));
            let v_dot_m = wo.dot(wm);
            let l = wm * (2.0 * v_dot_m) - wo;
            let value = value(l.as_vec3(), wo.as_vec3()).as_dvec3();
            sum += value * (u_max * weight * 4.0 * v_dot_m / d_cos / TAU);
        }
        sum
    };
    let panels = 32;
    let width = TAU / f64::from(panels);
    let tolerance = AZIMUTH_TOLERANCE / f64::from(panels);
    let mut sum = DVec3::ZERO;
    let mut left = slice(0.0);
    for k in 0..panels {
        let (a, b) = (width * f64::from(k), width * f64::from(k + 1));
        let (middle, right) = (slice((a + b) / 2.0), slice(b));
        let whole = (left + middle * 4.0 + right) * (width / 6.0);
        sum += adaptive_simpson(
            &mut slice,
            [a, b],
            [left, middle, right],
            whole,
            tolerance,
            10,
        );
        left = right;
    }
    sum
}

/// The absolute error [`anisotropic_half_vector_integral`] aims at in its azimuth.
pub const AZIMUTH_TOLERANCE: f64 = 1e-7;

/// `∫ f` over `[a, b]` by adaptive Simpson's rule, given `f` at `a`, the middle and `b`, and
/// Simpson's estimate `whole`: each half again until the two halves agree with the whole to
/// `15 tolerance` (per channel) or after `depth` halvings, with Richardson's correction.
fn adaptive_simpson(
    f: &mut impl FnMut(f64) -> DVec3,
    [a, b]: [f64; 2],
    [fa, fm, fb]: [DVec3; 3],
    whole: DVec3,
    tolerance: f64,
    depth: u32,
) -> DVec3 {
    let m = (a + b) / 2.0;
    let (flm, frm) = (f((a + m) / 2.0), f((m + b) / 2.0));
    let h = (b - a) / 12.0;
    let (left, right) = ((fa + flm * 4.0 + fm) * h, (fm + frm * 4.0 + fb) * h);
    let delta = left + right - whole;
    if depth == 0 || delta.abs().max_element() <= 15.0 * tolerance {
        return left + right + delta / 15.0;
    }
    adaptive_simpson(f, [a, m], [fa, flm, fm], left, tolerance / 2.0, depth - 1)
        + adaptive_simpson(f, [m, b], [fm, frm, fb], right, tolerance / 2.0, depth - 1)
}

/// The points of the rule in `θ_m` (twice) and in the azimuth of the tables' cells: within
/// 1e-5 of rules four times finer except V-cavity's kinks at grazing rough configurations.
const TABLE_RULE: usize = 64;

/// `E(μ_i, m_j)`: cell `(i, j)` of the table of `distribution` and `masking`, by
/// [`directional_albedo`] (0 at `μ = 0`, where `v` is in the tangent plane).
#[must_use]
pub fn table_cell(distribution: Distribution, masking: Masking, i: usize, j: usize) -> f32 {
    if i == 0 {
        return 0.0;
    }
    let material = white_lobe(distribution, masking, roughness_of_node(j));
    directional_albedo::<TABLE_RULE, TABLE_RULE>(&material, cos_theta_of_node(i)) as f32
}

/// `E_avg = 2∫₀¹ E(μ) μ dμ` of one row of a table (nodes `μ_i = (i/(len − 1))²`), `E`
/// interpolated linearly in `√μ` as the lookups do: exact, by a 3-point rule on each cell (`4∫
/// E(x) x³ dx` with `x = √μ` is a polynomial of degree 4 there).
#[must_use]
pub fn average_of_row(row: &[f32]) -> f32 {
    let rule = gauss_legendre::<3>();
    let h = 1.0 / (row.len() - 1) as f64;
    let mut sum = 0.0;
    for (i, pair) in row.windows(2).enumerate() {
        let (a, b) = (f64::from(pair[0]), f64::from(pair[1]));
        for &(t, w) in &rule {
            let x = (i as f64 + t) * h;
            sum += 4.0 * (a + (b - a) * t) * x.powi(3) * w * h;
        }
    }
    sum as f32
}

/// The whole table of `distribution` and `masking`, its rows computed on `threads` threads.
#[must_use]
pub fn compute_table(distribution: Distribution, masking: Masking, threads: usize) -> AlbedoTable {
    let mut table = AlbedoTable {
        e: [0.0; COS_NODES * ROUGHNESS_NODES],
        e_avg: [0.0; ROUGHNESS_NODES],
    };
    fill_rows(&mut table.e, COS_NODES, threads, |j, i| {
        table_cell(distribution, masking, i, j)
    });
    for (j, row) in table.e.chunks_exact(COS_NODES).enumerate() {
        table.e_avg[j] = average_of_row(row);
    }
    table
}

/// `cells`, rows of `row_length` each, computed on `threads` threads (a share of the rows
/// each): `cell(r, i)` is cell `i` of row `r`.
fn fill_rows(
    cells: &mut [f32],
    row_length: usize,
    threads: usize,
    cell: impl Fn(usize, usize) -> f32 + Sync,
) {
    let mut rows: Vec<(usize, &mut [f32])> = cells.chunks_mut(row_length).enumerate().collect();
    let per_thread = rows.len().div_ceil(threads.max(1));
    let cell = &cell;
    std::thread::scope(|scope| {
        for chunk in rows.chunks_mut(per_thread) {
            scope.spawn(move || {
                for (r, row) in chunk.iter_mut() {
                    for (i, value) in row.iter_mut().enumerate() {
                        *value = cell(*r, i);
                    }
                }
            });
        }
    });
}

/// The points of the anisotropic rule in the CDF variable of the anisotropic table's cells.
const ANISOTROPIC_RULE: usize = 48;

/// `ΔE(μ_i, m_j, a_k, cos²φ_c)`: cell `(i, j, k, c)` of the anisotropic table of `distribution`
/// and `masking` ([`anisotropic_node`]), the albedo of the lobe of `m_x = m √a` along the tangent
/// and `m_y = m/√a` less that of the isotropic lobe of `m`, both by
/// [`anisotropic_half_vector_integral`] (0 at `μ = 0` and at `a = 1`).
#[must_use]
pub fn anisotropic_table_cell(
    distribution: Distribution,
    masking: Masking,
    [i, j, k, c]: [usize; 4],
) -> f32 {
    if i == 0 || k == 0 {
        return 0.0;
    }
    let (cos_theta_o, m, aspect, cos2_phi) = anisotropic_node(i, j, k, c);
    let sin_theta_o = (1.0 - cos_theta_o * cos_theta_o).sqrt();
    let wo = DVec3::new(
        sin_theta_o * cos2_phi.sqrt(),
        sin_theta_o * (1.0 - cos2_phi).sqrt(),
        cos_theta_o,
    );
    let albedo = |m_x: f32, m_y: f32| {
        let material = Material {
            roughness_y: m_y,
            ..white_lobe(distribution, masking, m_x)
        };
        anisotropic_half_vector_integral::<ANISOTROPIC_RULE>(distribution, m_x, m_y, wo, |l, v| {
            crate::model::eval_tangent(&material, Vec3::Z, Vec3::X, l, v)
        })
        .x
    };
    let root = f64::from(aspect).sqrt();
    let m64 = f64::from(m);
    (albedo((m64 * root) as f32, (m64 / root) as f32) - albedo(m, m)) as f32
}

/// The weights of the azimuth's nodes in the average over the azimuth of a function
/// interpolated linearly in [`azimuth_coordinate`] at `aspect > 1`: `(2/π)∫₀^{π/2}` of each
/// hat function, by a 16-point Gauss–Legendre rule between consecutive nodes (where the hat
/// functions are smooth in `φ`).
#[must_use]
pub fn azimuth_weights(aspect: f64) -> [f64; AZIMUTH_NODES] {
    let rule = gauss_legendre::<16>();
    let last = (AZIMUTH_NODES - 1) as f64;
    let phi_of = |c: usize| cos2_phi_of_azimuth_node(c, aspect).sqrt().acos();
    let mut weights = [0.0; AZIMUTH_NODES];
    for c in 0..AZIMUTH_NODES - 1 {
        // cos²φ grows with c: φ falls.
        let (phi_0, phi_1) = (phi_of(c + 1), phi_of(c));
        for &(s, w) in &rule {
            let phi = phi_0 + (phi_1 - phi_0) * s;
            let t = azimuth_coordinate(phi.cos().powi(2), aspect) * last - c as f64;
            let weight = w * (phi_1 - phi_0) * 2.0 / PI;
            weights[c] += weight * (1.0 - t);
            weights[c + 1] += weight * t;
        }
    }
    weights
}

/// The whole anisotropic table of `distribution` and `masking`, computed on `threads` threads.
#[must_use]
pub fn compute_anisotropic_table(
    distribution: Distribution,
    masking: Masking,
    threads: usize,
) -> AnisotropicTable {
    let mut table = AnisotropicTable {
        delta: [0.0; ANISOTROPIC_CELLS],
        delta_avg: [0.0; ANISOTROPIC_ROUGHNESS_NODES * ASPECT_NODES],
    };
    // One row along μ per (j, k, c): the rows are contiguous.
    fill_rows(
        &mut table.delta,
        ANISOTROPIC_COS_NODES,
        threads,
        |row, i| {
            let c = row % AZIMUTH_NODES;
            let k = row / AZIMUTH_NODES % ASPECT_NODES;
            let j = row / (AZIMUTH_NODES * ASPECT_NODES);
            anisotropic_table_cell(distribution, masking, [i, j, k, c])
        },
    );
    for j in 0..ANISOTROPIC_ROUGHNESS_NODES {
        for k in 0..ASPECT_NODES {
            table.delta_avg[j * ASPECT_NODES + k] = average_of_delta(&table.delta, j, k) as f32;
        }
    }
    table
}

/// The hemispherical average of `ΔE` interpolated at `(m_j, a_k)` as the lookups do (0 at
/// `a = 1`): [`average_of_row`] of each azimuth's row, weighted by [`azimuth_weights`].
#[must_use]
pub fn average_of_delta(delta: &[f32; ANISOTROPIC_CELLS], j: usize, k: usize) -> f64 {
    if k == 0 {
        return 0.0;
    }
    let weights = azimuth_weights(f64::from(anisotropic_node(0, 0, k, 0).2));
    (0..AZIMUTH_NODES)
        .map(|c| {
            let start = anisotropic_index(0, j, k, c);
            let row = &delta[start..start + ANISOTROPIC_COS_NODES];
            weights[c] * f64::from(average_of_row(row))
        })
        .sum()
}
