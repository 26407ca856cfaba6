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

use super::super::material::{Distribution, Form, Fresnel, Masking, Material, Multiscatter};
use super::{AlbedoTable, COS_NODES, ROUGHNESS_NODES, cos_theta_of_node, roughness_of_node};
use glam::{DVec3, Vec3};
use std::f64::consts::{FRAC_PI_2, PI};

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
/// integral of [`crate::model::eval`] (its first channel) over the hemisphere of `l` for `v` at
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
        |l, v| {
            let t = terms(l, v);
            if lobe {
                t.specular
            } else {
                t.specular + t.multiscatter
            }
        },
    );
    let sin_theta_o = (1.0 - cos_theta_o * cos_theta_o).max(0.0).sqrt();
    let v = Vec3::new(sin_theta_o as f32, 0.0, cos_theta_o as f32);
    let rule = gauss_legendre::<32>();
    let mut smooth = DVec3::ZERO;
    for &(s, w_s) in &rule {
        // cos θ_i = s²: dω = 2s ds dφ.
        let (cos_theta_i, sin_theta_i) = (s * s, (1.0 - s.powi(4)).sqrt());
        for &(t, w_t) in &rule {
            // φ over [0, π], twice: v is in the xz plane, the integrand even in y.
            let phi = PI * t;
            let l = DVec3::new(
                sin_theta_i * phi.cos(),
                sin_theta_i * phi.sin(),
                cos_theta_i,
            );
            let terms = terms(l.as_vec3(), v);
            let value = if lobe {
                terms.diffuse + terms.multiscatter
            } else {
                terms.diffuse
            };
            smooth += value.as_dvec3() * (2.0 * s * w_s * 2.0 * PI * w_t);
        }
    }
    specular + smooth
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
            let phi = phi_max * p;
            let wm = DVec3::new(
                sin_theta_m * phi.cos(),
                sin_theta_m * phi.sin(),
                cos_theta_m,
            );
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

/// `E_avg = 2∫₀¹ E(μ) μ dμ` of one row of a table, `E` interpolated linearly in `√μ` as the
/// lookups do: exact, by a 3-point rule on each cell (`4∫ E(x) x³ dx` with `x = √μ` is a
/// polynomial of degree 4 there).
#[must_use]
pub fn average_of_row(row: &[f32; COS_NODES]) -> f32 {
    let rule = gauss_legendre::<3>();
    let h = 1.0 / (COS_NODES - 1) as f64;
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
    let rows: Vec<&mut [f32]> = table.e.chunks_mut(COS_NODES).collect();
    let mut rows: Vec<(usize, &mut [f32])> = rows.into_iter().enumerate().collect();
    let per_thread = ROUGHNESS_NODES.div_ceil(threads.max(1));
    std::thread::scope(|scope| {
        for chunk in rows.chunks_mut(per_thread) {
            scope.spawn(move || {
                for (j, row) in chunk.iter_mut() {
                    for (i, cell) in row.iter_mut().enumerate() {
                        *cell = table_cell(distribution, masking, i, *j);
                    }
                }
            });
        }
    });
    for (j, row) in table.e.chunks_exact(COS_NODES).enumerate() {
        table.e_avg[j] = average_of_row(row.try_into().expect("a row has COS_NODES cells"));
    }
    table
}
