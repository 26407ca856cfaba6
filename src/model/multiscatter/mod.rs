//! Energy compensation of the single-scattering lobes: ABI 2's `multiscatter`.
//!
//! A microfacet lobe counts only the light that leaves after one bounce; what bounces again is
//! lost, up to half of it for a rough GGX lobe. With `E(μ)` the directional albedo of the lobe
//! with `F = 1` at `μ = cos θ`, and `E_avg = 2∫₀¹ E(μ) μ dμ` its hemispherical average:
//!
//! - Kulla & Conty 2017 ("Revisiting Physically Based Shading at Imageworks", SIGGRAPH course
//!   *Physically Based Shading*, §"Multiple scattering"): the Fresnel factor of the further
//!   bounces `F_ms = F_avg² E_avg / (1 − F_avg (1 − E_avg))`, `F_avg = 2∫₀¹ F(μ) μ dμ`, and the
//!   reciprocal lobe `f_ms = F_ms (1 − E(μ_i))(1 − E(μ_o)) / (π (1 − E_avg))`, whose albedo
//!   is `F_ms (1 − E(μ_o))`: with `F = 1` the two lobes together reflect everything.
//! - Turquin 2019 ("Practical multiple scattering compensation for microfacet models", Weta
//!   Digital technical report): the lobe scaled by `1 + F_ms (1 − E(μ_o)) / E(μ_o)`, which
//!   keeps its shape (and its sampling) and is not reciprocal.
//!
//! `E` is tabulated per distribution and masking by the library's own quadrature of its own
//! `eval` ([`quadrature`]), committed in `tables.rs` and checked by `tests/multiscatter.rs`,
//! which recomputes cells and writes the file again with `BLESS=1`. The table has
//! [`COS_NODES`] × [`ROUGHNESS_NODES`] nodes, `μ_i = (i/63)²` (dense at grazing angles, where
//! `E` changes fastest) and `m_j` geometric from [`TABLE_MIN_ROUGHNESS`] to
//! [`TABLE_MAX_ROUGHNESS`], and is interpolated bilinearly in `(√μ, ln m)`; a roughness outside
//! is looked up at the nearest end. `E_avg` is the exact average of the interpolated rows. An
//! anisotropic lobe is looked up at `√(m_x m_y)`.

pub mod quadrature;
mod tables;

use super::material::{Distribution, Fresnel, Masking};
use crate::lanes::{Lanes, V3};
use glam::Vec3;
use std::cell::Cell;
use std::sync::OnceLock;

/// The nodes of the tables along `μ = cos θ`: `μ_i = (i/(COS_NODES − 1))²`.
pub const COS_NODES: usize = 64;
/// The nodes of the tables along the roughness, geometric from [`TABLE_MIN_ROUGHNESS`] to
/// [`TABLE_MAX_ROUGHNESS`].
pub const ROUGHNESS_NODES: usize = 64;
/// The smallest roughness of the tables (below it, a lobe loses almost nothing).
pub const TABLE_MIN_ROUGHNESS: f32 = 0.01;
/// The largest roughness of the tables.
pub const TABLE_MAX_ROUGHNESS: f32 = 4.0;
/// `E` and `1 − E_avg` are floored here: at `μ = 0` the lobe reflects nothing (`E = 0`) and a
/// smooth lobe loses nothing (`E_avg = 1`), and the formulas divide by both.
const MIN_ALBEDO: f32 = 1e-4;

/// `μ_i`, the cosine of node `i` of the tables.
#[must_use]
pub fn cos_theta_of_node(i: usize) -> f64 {
    (i as f64 / (COS_NODES - 1) as f64).powi(2)
}

/// `m_j`, the roughness of node `j` of the tables (an `f32`, as materials hold it).
#[must_use]
pub fn roughness_of_node(j: usize) -> f32 {
    let (lo, hi) = (
        f64::from(TABLE_MIN_ROUGHNESS),
        f64::from(TABLE_MAX_ROUGHNESS),
    );
    (lo * (hi / lo).powf(j as f64 / (ROUGHNESS_NODES - 1) as f64)) as f32
}

/// The directional albedo of one distribution and masking with `F = 1`.
#[derive(Clone, Debug, PartialEq)]
pub struct AlbedoTable {
    /// `E(μ_i, m_j)` at `j · COS_NODES + i`.
    pub e: [f32; COS_NODES * ROUGHNESS_NODES],
    /// `E_avg(m_j)`.
    pub e_avg: [f32; ROUGHNESS_NODES],
}

impl AlbedoTable {
    /// The table of `distribution` and `masking` (Blinn–Phong, which has no compensation,
    /// shares Beckmann's).
    #[must_use]
    pub fn of(distribution: Distribution, masking: Masking) -> &'static Self {
        match (distribution, masking) {
            (Distribution::Ggx, Masking::VCavity) => &tables::GGX_V_CAVITY,
            (Distribution::Ggx, Masking::Smith) => &tables::GGX_SMITH,
            (_, Masking::VCavity) => &tables::BECKMANN_V_CAVITY,
            (_, Masking::Smith) => &tables::BECKMANN_SMITH,
        }
    }

    /// The table at the roughness `m` of each lane: its cell along the roughness, found once
    /// for every lookup of one lobe, and `E_avg(m)` interpolated linearly in `ln m`.
    #[inline(always)]
    #[must_use]
    pub fn at<R: Lanes>(&self, m: R) -> AlbedoRow<'_, R> {
        let (j, fy) = cell(roughness_coordinate(m), ROUGHNESS_NODES);
        AlbedoRow {
            e: &self.e,
            base: j * (COS_NODES as f32),
            fy,
            e_avg: lerp(
                R::gather(&self.e_avg, j),
                R::gather(&self.e_avg, j + 1.0),
                fy,
            ),
        }
    }

    /// `E(μ, m)` per lane: [`AlbedoRow::e`] of [`AlbedoTable::at`]`(m)`.
    #[inline(always)]
    #[must_use]
    pub fn e<R: Lanes>(&self, cos_theta: R, m: R) -> R {
        self.at(m).e(cos_theta)
    }
}

/// An [`AlbedoTable`] at one roughness per lane ([`AlbedoTable::at`]).
#[derive(Clone, Copy, Debug)]
pub struct AlbedoRow<'a, R> {
    /// The table's `E`.
    e: &'a [f32; COS_NODES * ROUGHNESS_NODES],
    /// The index of the first node of the lane's cell along the roughness.
    base: R,
    /// The lane's position in that cell, in `[0, 1]`.
    fy: R,
    /// `E_avg(m)`.
    pub e_avg: R,
}

impl<R: Lanes> AlbedoRow<'_, R> {
    /// `E(μ)` per lane, interpolated bilinearly in `(√μ, ln m)`, floored at `MIN_ALBEDO`.
    #[inline(always)]
    #[must_use]
    pub fn e(&self, cos_theta: R) -> R {
        let x = cos_theta.clamp(0.0, 1.0).sqrt() * (COS_NODES - 1) as f32;
        let (i, fx) = cell(x, COS_NODES);
        let below = self.base + i;
        let above = below + COS_NODES as f32;
        let at = |k: R| lerp(R::gather(self.e, k), R::gather(self.e, k + 1.0), fx);
        lerp(at(below), at(above), self.fy).max(R::splat(MIN_ALBEDO))
    }
}

/// The grid coordinate of `m` along the roughness, in `[0, ROUGHNESS_NODES − 1]`.
#[inline(always)]
fn roughness_coordinate<R: Lanes>(m: R) -> R {
    let span = (TABLE_MAX_ROUGHNESS / TABLE_MIN_ROUGHNESS).ln();
    let t = super::math::ln(
        m.clamp(TABLE_MIN_ROUGHNESS, TABLE_MAX_ROUGHNESS) * (1.0 / TABLE_MIN_ROUGHNESS),
    );
    (t * ((ROUGHNESS_NODES - 1) as f32 / span)).clamp(0.0, (ROUGHNESS_NODES - 1) as f32)
}

/// `(⌊x⌋, x − ⌊x⌋)` with the cell's first node at most `nodes − 2`, for `x` in
/// `[0, nodes − 1]`.
#[inline(always)]
fn cell<R: Lanes>(x: R, nodes: usize) -> (R, R) {
    let i = x.trunc().min(R::splat((nodes - 2) as f32));
    (i, x - i)
}

/// `a + (b − a) t`.
#[inline(always)]
fn lerp<R: Lanes>(a: R, b: R, t: R) -> R {
    (b - a).mul_add(t, a)
}

/// `F_avg = 2∫₀¹ F(μ) μ dμ` per channel, by a 16-point Gauss–Legendre rule of the library's
/// Fresnel term; for a dielectric of `η < 1`, `μ_c²` of total reflection below the critical
/// cosine `μ_c = √(1 − η²)` plus the rule above it, in `s² = (μ − μ_c)/(1 − μ_c)` (the
/// reflectance has a square-root edge there).
///
/// The rule costs 16 to 48 Fresnel evaluations, and a renderer evaluates one material many
/// times in a row (the per-call functions, the elements of the hits API): each thread keeps
/// the last Fresnel term it integrated and its `F_avg` (no allocation, no lock).
#[must_use]
pub fn fresnel_average(fresnel: Fresnel, eta: Vec3, k: Vec3) -> Vec3 {
    type Key = (Fresnel, [u32; 6]);
    thread_local! {
        static LAST: Cell<Option<(Key, Vec3)>> = const { Cell::new(None) };
    }
    let key: Key = (
        fresnel,
        [eta.x, eta.y, eta.z, k.x, k.y, k.z].map(f32::to_bits),
    );
    LAST.with(|last| match last.get() {
        Some((cached, value)) if cached == key => value,
        _ => {
            let value = integrate_fresnel_average(fresnel, eta, k);
            last.set(Some((key, value)));
            value
        }
    })
}

/// [`fresnel_average`] computed.
fn integrate_fresnel_average(fresnel: Fresnel, eta: Vec3, k: Vec3) -> Vec3 {
    static RULE: OnceLock<[(f64, f64); 16]> = OnceLock::new();
    let rule = RULE.get_or_init(quadrature::gauss_legendre::<16>);
    let channel = |eta: f32, k: f32| {
        let reflectance =
            |mu: f64| f64::from(fresnel.eval(mu as f32, Vec3::splat(eta), Vec3::splat(k)).x);
        let critical = if fresnel == Fresnel::Dielectric && eta < 1.0 {
            (1.0 - f64::from(eta).powi(2)).sqrt()
        } else {
            0.0
        };
        let width = 1.0 - critical;
        let above: f64 = rule
            .iter()
            .map(|&(s, w)| {
                let mu = critical + width * s * s;
                2.0 * reflectance(mu) * mu * width * 2.0 * s * w
            })
            .sum();
        (critical * critical + above) as f32
    };
    if super::fresnel::is_grey(eta, k) {
        return Vec3::splat(channel(eta.x, k.x));
    }
    Vec3::new(
        channel(eta.x, k.x),
        channel(eta.y, k.y),
        channel(eta.z, k.z),
    )
}

/// Kulla & Conty's `F_ms = F_avg² E_avg / (1 − F_avg (1 − E_avg))` per channel.
#[inline(always)]
#[must_use]
pub fn fresnel_of_bounces<R: Lanes>(fresnel_average: Vec3, e_avg: R) -> V3<R> {
    let f = V3::splat_vec3(fresnel_average);
    let one = V3::splat(R::splat(1.0));
    let e = V3::splat(e_avg);
    let denominator = (e + V3::splat(R::splat(-1.0))) * f + one;
    V3::new(
        e_avg * f.x * f.x / denominator.x,
        e_avg * f.y * f.y / denominator.y,
        e_avg * f.z * f.z / denominator.z,
    )
}

/// Turquin's factor less one, `(1 − E(μ_o)) / E(μ_o)`, of a lobe at `row`.
#[inline(always)]
#[must_use]
pub fn scale_less_one<R: Lanes>(row: &AlbedoRow<'_, R>, cos_theta_o: R) -> R {
    let e = row.e(cos_theta_o);
    (R::splat(1.0) - e) / e
}

/// `1 − E(μ)` of a lobe at `row`: what it loses at `μ`, never negative.
#[inline(always)]
#[must_use]
fn loss<R: Lanes>(row: &AlbedoRow<'_, R>, cos_theta: R) -> R {
    (R::splat(1.0) - row.e(cos_theta)).max(R::splat(0.0))
}

/// Kulla & Conty's `(1 − E(μ_i))(1 − E(μ_o)) / (π (1 − E_avg))` of a lobe at `row` (the lobe
/// without `F_ms`).
#[inline(always)]
#[must_use]
pub fn lobe_shape<R: Lanes>(row: &AlbedoRow<'_, R>, cos_theta_i: R, cos_theta_o: R) -> R {
    let average_loss = (R::splat(1.0) - row.e_avg).max(R::splat(MIN_ALBEDO));
    loss(row, cos_theta_i) * loss(row, cos_theta_o) / (average_loss * std::f32::consts::PI)
}
