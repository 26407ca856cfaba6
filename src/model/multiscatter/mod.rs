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
//! `eval` ([`quadrature`]), committed in `tables.rs` and `anisotropic_tables.rs` and checked by
//! `tests/multiscatter.rs`, which recomputes cells and writes the files again with `BLESS=1`.
//!
//! - **Isotropic**: [`COS_NODES`] × [`ROUGHNESS_NODES`] nodes, `μ_i = (i/63)²` (dense at
//!   grazing angles, where `E` changes fastest) and `m_j` geometric from
//!   [`TABLE_MIN_ROUGHNESS`] to [`TABLE_MAX_ROUGHNESS`]. Along the roughness they are resampled
//!   once, at compile time in `f64`, by Catmull–Rom's cubic in `ln m` ([`RoughnessRows`]: linear
//!   in `ln m` between the committed rows left errors of 1.3e-3), at [`ROWS_PER_OCTAVE`] rows
//!   per octave, `m = 2^e (1 + r/32)`: a lookup finds its two rows from the exponent and the
//!   mantissa of `m`, without a logarithm, and interpolates linearly between them and in `√μ`
//!   (four nodes and the two rows' `1 − E_avg`, 32 contiguous bytes: each row is stored beside
//!   the next, with the averages). A roughness outside the range is looked up at the nearest
//!   end.
//! - **Anisotropic**: the albedo of a lobe of roughness `m_x` along the tangent and `m_y` along
//!   the bitangent depends on the view's azimuth `φ` and on the aspect `m_x/m_y` as well. The
//!   second table holds the difference `ΔE(μ, m, a, cos²φ)` from the isotropic `E(μ, m)` at
//!   `m = √(m_x m_y)`, for aspects `a = max/min` from 1 to [`MAX_ASPECT`] (a larger aspect is
//!   looked up at 4), over [`ANISOTROPIC_COS_NODES`] × [`ANISOTROPIC_ROUGHNESS_NODES`] ×
//!   [`ASPECT_NODES`] × [`AZIMUTH_NODES`] nodes, uniform in `√μ`, `ln m`, `ln a` and the
//!   azimuth's coordinate `ln(α_o/m_min)/ln a` ([`azimuth_coordinate`]; `α_o` the roughness
//!   along the view's azimuth, which `E` follows: linear in `cos²φ` left errors of 4 %, this
//!   coordinate 0.6 %), interpolated linearly in each; `m_y > m_x` is the same lobe turned by
//!   90° (`cos²φ → sin²φ`).
//!
//! `E_avg` is the exact hemispherical average of the interpolated `E`, both tables included.
//!
//! Both are interpolated as losses `1 − E`, which are exact in `f32` at each node where
//! `E ≥ ½`: a smooth lobe's small loss keeps its relative precision, and the paths (fused
//! multiply–adds or not) agree to a few units of it. A batch whose elements share a roughness
//! interpolates between the two rows once per lobe ([`UniformRow`]) and reads two nodes per
//! lookup instead of four.

pub mod quadrature;
mod anisotropic_tables;
mod tables;

use super::material::{Distribution, Fresnel, Masking, Material};
use super::math::{cell, lerp, pair, plane};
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
/// The nodes of the anisotropic table along `μ`: `μ_i = (i/(ANISOTROPIC_COS_NODES − 1))²`.
pub const ANISOTROPIC_COS_NODES: usize = 16;
/// The nodes of the anisotropic table along `m = √(m_x m_y)`, geometric over the same range.
pub const ANISOTROPIC_ROUGHNESS_NODES: usize = 22;
/// The nodes of the anisotropic table along the aspect, geometric from 1 to [`MAX_ASPECT`].
pub const ASPECT_NODES: usize = 5;
/// The nodes of the anisotropic table along the view's azimuth, uniform in
/// [`azimuth_coordinate`].
pub const AZIMUTH_NODES: usize = 9;
/// The largest aspect `max(m_x, m_y)/min(m_x, m_y)` of the anisotropic table.
pub const MAX_ASPECT: f32 = 4.0;
/// The length of [`AnisotropicTable::delta`].
pub const ANISOTROPIC_CELLS: usize =
    ANISOTROPIC_COS_NODES * AZIMUTH_NODES * ASPECT_NODES * ANISOTROPIC_ROUGHNESS_NODES;
/// The rows of [`RoughnessRows`] per octave of roughness.
pub const ROWS_PER_OCTAVE: usize = 32;
/// `log2` of the roughness of [`RoughnessRows`]' first row, `2^-7` (the octave that holds
/// [`TABLE_MIN_ROUGHNESS`]).
const FIRST_OCTAVE: i32 = -7;
/// The octaves of [`RoughnessRows`], up to [`TABLE_MAX_ROUGHNESS`] = `2^2`.
const OCTAVES: usize = 9;
/// The rows of [`RoughnessRows`]: [`ROWS_PER_OCTAVE`] per octave and the last, at
/// [`TABLE_MAX_ROUGHNESS`].
pub const DENSE_ROWS: usize = OCTAVES * ROWS_PER_OCTAVE + 1;
const _: () = assert!(
    TABLE_MAX_ROUGHNESS == 4.0
        && FIRST_OCTAVE + OCTAVES as i32 == 2
        && TABLE_MIN_ROUGHNESS >= 1.0 / 128.0
        && TABLE_MIN_ROUGHNESS < 1.0 / 64.0
);
/// `E` and `1 − E_avg` are floored here: at `μ = 0` the lobe reflects nothing (`E = 0`) and a
/// smooth lobe loses nothing (`E_avg = 1`), and the formulas divide by both.
const MIN_ALBEDO: f32 = 1e-4;

/// `μ_i`, the cosine of node `i` of the isotropic tables.
#[must_use]
pub fn cos_theta_of_node(i: usize) -> f64 {
    square_node(i, COS_NODES)
}

/// `m_j`, the roughness of node `j` of the isotropic tables (an `f32`, as materials hold it).
#[must_use]
pub fn roughness_of_node(j: usize) -> f32 {
    geometric_node(j, ROUGHNESS_NODES)
}

/// The roughness of row `j` of [`RoughnessRows`]: `2^e (1 + r/ROWS_PER_OCTAVE)` with
/// `e = −7 + ⌊j/ROWS_PER_OCTAVE⌋` and `r = j mod ROWS_PER_OCTAVE` (exact in `f32`).
#[must_use]
pub const fn dense_row_roughness(j: usize) -> f64 {
    let mut m = 1.0 + (j % ROWS_PER_OCTAVE) as f64 / ROWS_PER_OCTAVE as f64;
    let mut octave = FIRST_OCTAVE + (j / ROWS_PER_OCTAVE) as i32;
    while octave < 0 {
        m /= 2.0;
        octave += 1;
    }
    while octave > 0 {
        m *= 2.0;
        octave -= 1;
    }
    m
}

/// The nodes of the anisotropic table: `(μ_i, m_j, a_k, cos²φ_c)` of cell `(i, j, k, c)`,
/// `φ` from the axis of the larger roughness.
#[must_use]
pub fn anisotropic_node(i: usize, j: usize, k: usize, c: usize) -> (f64, f32, f32, f64) {
    let aspect = f64::from(MAX_ASPECT).powf(k as f64 / (ASPECT_NODES - 1) as f64);
    (
        square_node(i, ANISOTROPIC_COS_NODES),
        geometric_node(j, ANISOTROPIC_ROUGHNESS_NODES),
        aspect as f32,
        cos2_phi_of_azimuth_node(c, aspect),
    )
}

/// The anisotropic table's coordinate of the view's azimuth, in `[0, 1]`: `ln(α_o/m_min)/ln a`
/// with `α_o² = cos²φ m_max² + sin²φ m_min²` the lobe's roughness along the azimuth `φ` from
/// its axis of larger roughness, `a = m_max/m_min > 1`; that is `ln(1 + cos²φ (a² − 1))/ln a²`.
#[must_use]
pub fn azimuth_coordinate(cos2_phi: f64, aspect: f64) -> f64 {
    (cos2_phi * (aspect * aspect - 1.0)).ln_1p() / (aspect * aspect).ln()
}

/// `cos²φ` of the azimuth's node `c` at `aspect`: the inverse of [`azimuth_coordinate`]
/// (`cos²φ` itself at `aspect = 1`, where the table holds zeros).
#[must_use]
pub fn cos2_phi_of_azimuth_node(c: usize, aspect: f64) -> f64 {
    let t = c as f64 / (AZIMUTH_NODES - 1) as f64;
    if aspect <= 1.0 {
        t
    } else {
        (aspect.powf(2.0 * t) - 1.0) / (aspect * aspect - 1.0)
    }
}

/// The index of cell `(i, j, k, c)` in [`AnisotropicTable::delta`].
#[must_use]
pub fn anisotropic_index(i: usize, j: usize, k: usize, c: usize) -> usize {
    ((j * ASPECT_NODES + k) * AZIMUTH_NODES + c) * ANISOTROPIC_COS_NODES + i
}

/// `(i/(nodes − 1))²`.
fn square_node(i: usize, nodes: usize) -> f64 {
    (i as f64 / (nodes - 1) as f64).powi(2)
}

/// Node `j` of `nodes` geometric from [`TABLE_MIN_ROUGHNESS`] to [`TABLE_MAX_ROUGHNESS`].
fn geometric_node(j: usize, nodes: usize) -> f32 {
    let (lo, hi) = (
        f64::from(TABLE_MIN_ROUGHNESS),
        f64::from(TABLE_MAX_ROUGHNESS),
    );
    (lo * (hi / lo).powf(j as f64 / (nodes - 1) as f64)) as f32
}

/// The directional albedo of one distribution and masking with `F = 1`, isotropic.
#[derive(Clone, Debug, PartialEq)]
pub struct AlbedoTable {
    /// `E(μ_i, m_j)` at `j · COS_NODES + i`.
    pub e: [f32; COS_NODES * ROUGHNESS_NODES],
    /// `E_avg(m_j)`.
    pub e_avg: [f32; ROUGHNESS_NODES],
}

/// What anisotropy changes in the albedo of one distribution and masking (module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct AnisotropicTable {
    /// `ΔE(μ_i, m_j, a_k, cos²φ_c)` at [`anisotropic_index`]`(i, j, k, c)`.
    pub delta: [f32; ANISOTROPIC_CELLS],
    /// The hemispherical average of the interpolated `ΔE` at `(m_j, a_k)`, at
    /// `j · ASPECT_NODES + k`.
    pub delta_avg: [f32; ANISOTROPIC_ROUGHNESS_NODES * ASPECT_NODES],
}

/// The isotropic albedo of one distribution and masking resampled along the roughness at
/// [`ROWS_PER_OCTAVE`] rows per octave ([`dense_row_roughness`]), as losses `1 − E`: what a
/// lookup reads. Computed from the committed [`AlbedoTable`] at compile time, in `f64`, by
/// Catmull–Rom's cubic in `ln m` (the ends of the table repeated; a row outside the table's
/// range of roughness is its nearest end). Each row is stored beside the next one with both
/// rows' averages, so that a lookup's cell (four nodes) and the lobe's `1 − E_avg` are 32
/// contiguous bytes, one load per lane ([`Lanes::gather_eight`]).
#[derive(Clone, Debug, PartialEq)]
pub struct RoughnessRows {
    /// `1 − E(μ_i, m_j)`, `1 − E(μ_i, m_{j+1})`, `1 − E_avg(m_j)` and `1 − E_avg(m_{j+1})` from
    /// `4 (j · COS_NODES + i)`, for `j < DENSE_ROWS − 1`: every row but the ends twice
    /// ([`RoughnessRows::loss`], [`RoughnessRows::loss_avg`]).
    pub cells: [f32; 4 * (DENSE_ROWS - 1) * COS_NODES],
}

impl RoughnessRows {
    /// The rows of `table` (a `const fn`: the statics below are computed by the compiler).
    #[must_use]
    pub const fn resample(table: &AlbedoTable) -> Self {
        let mut rows = Self {
            cells: [0.0; 4 * (DENSE_ROWS - 1) * COS_NODES],
        };
        let (lo, hi) = (TABLE_MIN_ROUGHNESS as f64, TABLE_MAX_ROUGHNESS as f64);
        let last = (ROUGHNESS_NODES - 1) as f64;
        let mut j = 0;
        while j < DENSE_ROWS {
            let m = dense_row_roughness(j);
            // The committed grid's coordinate, at its nearest end outside it.
            let x = const_ln(m.clamp(lo, hi) / lo) * (last / const_ln(hi / lo));
            let x = x.clamp(0.0, last);
            let mut first = x as usize;
            if first > ROUGHNESS_NODES - 2 {
                first = ROUGHNESS_NODES - 2;
            }
            let t = x - first as f64;
            let (t2, t3) = (t * t, t * t * t);
            let weights = [
                (2.0 * t2 - t3 - t) * 0.5,
                (3.0 * t3 - 5.0 * t2 + 2.0) * 0.5,
                (4.0 * t2 - 3.0 * t3 + t) * 0.5,
                (t3 - t2) * 0.5,
            ];
            let around = [
                first.saturating_sub(1),
                first,
                first + 1,
                if first + 2 > ROUGHNESS_NODES - 1 {
                    ROUGHNESS_NODES - 1
                } else {
                    first + 2
                },
            ];
            let mut i = 0;
            while i <= COS_NODES {
                // Node COS_NODES stands for E_avg.
                let mut loss = 0.0;
                let mut k = 0;
                while k < 4 {
                    let e = if i < COS_NODES {
                        table.e[around[k] * COS_NODES + i]
                    } else {
                        table.e_avg[around[k]]
                    };
                    loss += (1.0 - e as f64) * weights[k];
                    k += 1;
                }
                // The average is beside every node.
                let (element, mut node, end) = if i < COS_NODES {
                    (Element::Loss, i, i + 1)
                } else {
                    (Element::Average, 0, COS_NODES)
                };
                while node < end {
                    let places = places(j, node, element);
                    let mut p = 0;
                    while p < places.len() {
                        if let Some(k) = places[p] {
                            rows.cells[k] = loss as f32;
                        }
                        p += 1;
                    }
                    node += 1;
                }
                i += 1;
            }
            j += 1;
        }
        rows
    }

    /// `1 − E(μ_i, m_j)`, row `j` at node `i`.
    #[must_use]
    pub const fn loss(&self, j: usize, i: usize) -> f32 {
        self.read(j, i, Element::Loss)
    }

    /// `1 − E_avg(m_j)`, row `j`'s average.
    #[must_use]
    pub const fn loss_avg(&self, j: usize) -> f32 {
        self.read(j, 0, Element::Average)
    }

    /// Row `j`'s `element` beside node `node`, from the first of its [`places`].
    const fn read(&self, j: usize, node: usize, element: Element) -> f32 {
        match places(j, node, element) {
            [Some(k), _] | [None, Some(k)] => self.cells[k],
            // Every row is in one pair at least (DENSE_ROWS ≥ 2).
            [None, None] => unreachable!(),
        }
    }

    /// The rows at the roughness `m` of each lane: the two around it, found from the exponent
    /// and mantissa of `m` limited to the table's range (no logarithm).
    #[inline(always)]
    #[must_use]
    pub fn at<R: Lanes>(&self, m: R) -> AlbedoRow<'_, R> {
        let (exponent, mantissa) = m.clamp(TABLE_MIN_ROUGHNESS, TABLE_MAX_ROUGHNESS).frexp();
        let per_octave = ROWS_PER_OCTAVE as f32;
        let y = (exponent - FIRST_OCTAVE as f32) * per_octave + (mantissa - 1.0) * per_octave;
        let (j, t) = cell(y, DENSE_ROWS);
        AlbedoRow {
            nodes: Nodes::Cells {
                cells: &self.cells,
                first: j * COS_NODES as f32,
                t,
            },
            anisotropy: None,
        }
    }
}

/// What a row keeps beside each node in [`RoughnessRows::cells`].
#[derive(Clone, Copy)]
enum Element {
    /// `1 − E` at the node.
    Loss = 0,
    /// `1 − E_avg`, the same beside every node.
    Average = 2,
}

/// Where row `j`'s `element` beside node `node` is in [`RoughnessRows::cells`]: row `j` is the
/// first of cell pair `j` and the second of pair `j − 1`, so every row but the ends is there
/// twice.
const fn places(j: usize, node: usize, element: Element) -> [Option<usize>; 2] {
    let offset = element as usize;
    [
        if j < DENSE_ROWS - 1 {
            Some(4 * (j * COS_NODES + node) + offset)
        } else {
            None
        },
        if j > 0 {
            Some(4 * ((j - 1) * COS_NODES + node) + offset + 1)
        } else {
            None
        },
    ]
}

/// `ln x` for `x > 0` in `f64`, at compile time: `x = 2^e s` with `s` in `[√½, √2)`, and
/// `ln s = 2 atanh((s − 1)/(s + 1))` by its series (`|z| < 0.18`: 20 terms are exact to the
/// last bit).
const fn const_ln(x: f64) -> f64 {
    let (mut s, mut e) = (x, 0.0);
    while s >= std::f64::consts::SQRT_2 {
        s /= 2.0;
        e += 1.0;
    }
    while s < std::f64::consts::FRAC_1_SQRT_2 {
        s *= 2.0;
        e -= 1.0;
    }
    let z = (s - 1.0) / (s + 1.0);
    let (mut power, mut sum, mut n) = (z, 0.0, 1.0);
    while n < 40.0 {
        sum += power / n;
        power *= z * z;
        n += 2.0;
    }
    2.0 * sum + e * std::f64::consts::LN_2
}

/// [`RoughnessRows`] of each table, in the order of [`Tables::of`].
static ROWS: [RoughnessRows; 4] = [
    RoughnessRows::resample(&tables::BECKMANN_V_CAVITY),
    RoughnessRows::resample(&tables::BECKMANN_SMITH),
    RoughnessRows::resample(&tables::GGX_V_CAVITY),
    RoughnessRows::resample(&tables::GGX_SMITH),
];

/// The [`Tables`] of each distribution and masking, in the order of [`Tables::of`].
static TABLES: [Tables; 4] = [
    Tables {
        isotropic: &tables::BECKMANN_V_CAVITY,
        rows: &ROWS[0],
        anisotropic: &anisotropic_tables::BECKMANN_V_CAVITY,
    },
    Tables {
        isotropic: &tables::BECKMANN_SMITH,
        rows: &ROWS[1],
        anisotropic: &anisotropic_tables::BECKMANN_SMITH,
    },
    Tables {
        isotropic: &tables::GGX_V_CAVITY,
        rows: &ROWS[2],
        anisotropic: &anisotropic_tables::GGX_V_CAVITY,
    },
    Tables {
        isotropic: &tables::GGX_SMITH,
        rows: &ROWS[3],
        anisotropic: &anisotropic_tables::GGX_SMITH,
    },
];

/// The tables of one distribution and masking.
#[derive(Clone, Copy, Debug)]
pub struct Tables {
    /// The isotropic albedo, as committed.
    pub isotropic: &'static AlbedoTable,
    /// The isotropic albedo resampled along the roughness: what lookups read.
    pub rows: &'static RoughnessRows,
    /// What anisotropy changes.
    pub anisotropic: &'static AnisotropicTable,
}

impl Tables {
    /// The tables of `distribution` and `masking` (Blinn–Phong, which has no compensation,
    /// shares Beckmann's).
    #[inline(always)]
    #[must_use]
    pub fn of(distribution: Distribution, masking: Masking) -> &'static Self {
        let kind = match (distribution, masking) {
            (Distribution::Ggx, Masking::VCavity) => 2,
            (Distribution::Ggx, Masking::Smith) => 3,
            (_, Masking::VCavity) => 0,
            (_, Masking::Smith) => 1,
        };
        &TABLES[kind]
    }

    /// The tables at the roughness of one lobe per lane, `m_x` along the tangent and `m_y`
    /// along the bitangent (`None`: isotropic of `m_x`), each clamped as
    /// [`Material::evaluated_roughness`]: two rows along the roughness (and, anisotropic, the
    /// anisotropic table's cell, with two `ln`) for every lookup of the lobe.
    #[inline(always)]
    #[must_use]
    pub fn at<R: Lanes>(&self, m_x: R, m_y: Option<R>) -> AlbedoRow<'static, R> {
        let m_x = Material::evaluated_roughness(m_x);
        let Some(m_y) = m_y else {
            return self.rows.at(m_x);
        };
        let m_y = Material::evaluated_roughness(m_y);
        let x_major = m_y.le(m_x);
        let (major, minor) = (m_x.max(m_y), m_x.min(m_y));
        let mean = (m_x * m_y).sqrt();
        let x = roughness_coordinate(mean);
        let mut row = self.rows.at(mean);
        // The anisotropic table spans the same roughnesses with fewer nodes.
        let coarse = (ANISOTROPIC_ROUGHNESS_NODES - 1) as f32 / (ROUGHNESS_NODES - 1) as f32;
        let (j, fj) = cell(x * coarse, ANISOTROPIC_ROUGHNESS_NODES);
        let ratio = (major / minor).min(R::splat(MAX_ASPECT));
        let ln_aspect = super::math::ln(ratio);
        let (k, fk) = cell(
            (ln_aspect * ((ASPECT_NODES - 1) as f32 / MAX_ASPECT.ln()))
                .clamp(0.0, (ASPECT_NODES - 1) as f32),
            ASPECT_NODES,
        );
        let table = self.anisotropic;
        let corner = j * ASPECT_NODES as f32 + k;
        let (below, above) = (
            pair(&table.delta_avg, corner, fk),
            pair(&table.delta_avg, corner + ASPECT_NODES as f32, fk),
        );
        row.anisotropy = Some(Anisotropy {
            delta: &table.delta,
            delta_avg: lerp(below, above, fj),
            base: corner * (AZIMUTH_NODES * ANISOTROPIC_COS_NODES) as f32,
            fj,
            fk,
            turn: R::select(x_major, R::splat(0.0), R::splat(1.0)),
            turn_sign: R::select(x_major, R::splat(1.0), R::splat(-1.0)),
            aspect2_less_one: ratio * ratio - 1.0,
            // Floored: an isotropic lane has a = 1 (and ΔE = 0 whatever the coordinate).
            recip_ln_aspect2: (ln_aspect * 2.0).max(R::splat(1e-6)).recip(),
        });
        row
    }

    /// The isotropic table at the roughness `m` of every lane, interpolated along the
    /// roughness once ([`UniformRow`]), clamped as [`Tables::at`].
    #[must_use]
    pub fn uniform_row(&self, m: f32) -> UniformRow {
        let row = self.at::<f32>(m, None);
        UniformRow {
            loss: row.losses(),
            loss_avg: row.lookup(1.0, 1.0).loss_avg,
        }
    }

    /// `E(μ, m)` per lane, isotropic: [`AlbedoRow::e`] of [`Tables::at`]`(m, None)`.
    #[inline(always)]
    #[must_use]
    pub fn e<R: Lanes>(&self, cos_theta: R, m: R) -> R {
        self.at(m, None).e(cos_theta, R::splat(1.0))
    }
}

/// One lobe's isotropic albedo at a roughness that every lane shares (a batch of one material
/// whose roughness is not streamed): the two rows around it already interpolated at every
/// node of `μ`, so that [`AlbedoRow::loss`] interpolates two nodes of it where it would read
/// four of the table. The same function of `μ`, rounded once more.
#[derive(Clone, Copy, Debug)]
pub struct UniformRow {
    /// `1 − E(μ_i, m)` at node `i`.
    loss: [f32; COS_NODES],
    /// `1 − E_avg(m)`.
    loss_avg: f32,
}

impl UniformRow {
    /// The row in every lane.
    #[inline(always)]
    #[must_use]
    pub fn lanes<R: Lanes>(&self) -> AlbedoRow<'_, R> {
        AlbedoRow {
            nodes: Nodes::Row {
                loss: &self.loss,
                loss_avg: R::splat(self.loss_avg),
            },
            anisotropy: None,
        }
    }
}

impl AlbedoTable {
    /// The isotropic table of `distribution` and `masking` ([`Tables::of`]).
    #[must_use]
    pub fn of(distribution: Distribution, masking: Masking) -> &'static Self {
        Tables::of(distribution, masking).isotropic
    }
}

/// The tables at one lobe's roughness per lane ([`Tables::at`]).
#[derive(Clone, Copy, Debug)]
pub struct AlbedoRow<'a, R: Lanes> {
    /// What a lookup along `μ` reads.
    nodes: Nodes<'a, R>,
    /// The anisotropic table's cell, for an anisotropic lobe.
    anisotropy: Option<Anisotropy<'a, R>>,
}

/// The isotropic albedo of an [`AlbedoRow`] along `μ`.
#[derive(Clone, Copy, Debug)]
enum Nodes<'a, R> {
    /// The two rows of [`RoughnessRows`] around the roughness of each lane
    /// ([`RoughnessRows::at`]): each lookup reads its cell and the rows' averages.
    Cells {
        /// [`RoughnessRows::cells`].
        cells: &'a [f32],
        /// `j · COS_NODES`, of the row `j` below.
        first: R,
        /// The position between it and the next row.
        t: R,
    },
    /// One row that every lane shares ([`UniformRow`]).
    Row {
        /// `1 − E(μ_i)` at node `i`.
        loss: &'a [f32],
        /// `1 − E_avg`.
        loss_avg: R,
    },
}

/// The cell of [`AnisotropicTable`] of one lobe per lane.
#[derive(Clone, Copy, Debug)]
struct Anisotropy<'a, R: Lanes> {
    /// The table's `ΔE`.
    delta: &'a [f32; ANISOTROPIC_CELLS],
    /// What anisotropy changes in `1 − E_avg` (subtracted).
    delta_avg: R,
    /// The index of the first node of the cell `(j, k)` (roughness, aspect).
    base: R,
    /// The lane's position in the cell along the roughness.
    fj: R,
    /// The lane's position in the cell along the aspect.
    fk: R,
    /// The table's `cos²φ` is `turn + turn_sign · cos²φ`: `(0, 1)` when `m_x >= m_y`, else
    /// `(1, −1)` (the table's lobe turned by 90°).
    turn: R,
    /// See `turn`.
    turn_sign: R,
    /// `a² − 1`, the aspect `a` limited to [`MAX_ASPECT`].
    aspect2_less_one: R,
    /// `1/ln a²`.
    recip_ln_aspect2: R,
}

/// A lobe's albedo in one direction, per lane ([`AlbedoRow::lookup`]). `E` and `E_avg` are
/// interpolated as losses `1 − E`: each node's is exact in `f32` where `E ≥ ½`, so that the small
/// loss of a smooth lobe keeps its relative precision (an interpolated `E` is rounded to a few
/// 1e-8, which is 1e-5 of a loss of 3e-3).
#[derive(Clone, Copy, Debug)]
pub struct Lookup<R> {
    /// `1 − E` in that direction, in `[0, 1 − MIN_ALBEDO]`.
    pub loss: R,
    /// `1 − E_avg` of the lobe.
    pub loss_avg: R,
}

impl<R: Lanes> AlbedoRow<'_, R> {
    /// [`Lookup`] per lane at `μ = cos_theta` (and `cos²φ = cos2_phi` in the tangent frame, for
    /// an anisotropic lobe).
    #[inline(always)]
    #[must_use]
    pub fn lookup(&self, cos_theta: R, cos2_phi: R) -> Lookup<R> {
        let x = cos_theta.clamp(0.0, 1.0).sqrt() * (COS_NODES - 1) as f32;
        let (i, fx) = cell(x, COS_NODES);
        let (mut loss, mut loss_avg) = match self.nodes {
            Nodes::Cells { cells, first, t } => {
                // Rows j and j + 1 at nodes i and i + 1, and their averages.
                let [
                    below,
                    above,
                    avg_below,
                    avg_above,
                    next_below,
                    next_above,
                    _,
                    _,
                ] = R::gather_eight(cells, (first + i) * 4.0);
                (
                    lerp(lerp(below, next_below, fx), lerp(above, next_above, fx), t),
                    lerp(avg_below, avg_above, t),
                )
            }
            Nodes::Row { loss, loss_avg } => (pair(loss, i, fx), loss_avg),
        };
        if let Some(a) = &self.anisotropy {
            loss = loss - a.delta(cos_theta, cos2_phi);
            loss_avg = loss_avg - a.delta_avg;
        }
        Lookup {
            loss: loss.clamp(0.0, 1.0 - MIN_ALBEDO),
            loss_avg,
        }
    }

    /// `1 − E` per lane at `μ = cos_theta` (and `cos2_phi`): [`AlbedoRow::lookup`]'s `loss`.
    #[inline(always)]
    #[must_use]
    pub fn loss(&self, cos_theta: R, cos2_phi: R) -> R {
        self.lookup(cos_theta, cos2_phi).loss
    }

    /// `E` per lane, `1 −` [`AlbedoRow::loss`]: in `[MIN_ALBEDO, 1]`.
    #[inline(always)]
    #[must_use]
    pub fn e(&self, cos_theta: R, cos2_phi: R) -> R {
        R::splat(1.0) - self.loss(cos_theta, cos2_phi)
    }
}

impl AlbedoRow<'_, f32> {
    /// The isotropic loss `1 − E` at every node of `μ`, interpolated between the two rows
    /// (for [`UniformRow`]).
    fn losses(&self) -> [f32; COS_NODES] {
        match self.nodes {
            Nodes::Cells { cells, first, t } => {
                // The rows below and above side by side from 4 · first, a whole number below
                // the table's length (RoughnessRows::at).
                let cells = &cells[4 * first as usize..][..4 * COS_NODES];
                std::array::from_fn(|i| lerp(cells[4 * i], cells[4 * i + 1], t))
            }
            Nodes::Row { loss, .. } => std::array::from_fn(|i| loss[i]),
        }
    }
}

impl<R: Lanes> Anisotropy<'_, R> {
    /// `ΔE` per lane, interpolated linearly in `√μ`, [`azimuth_coordinate`], `ln a` and `ln m`.
    #[inline(always)]
    fn delta(&self, cos_theta: R, cos2_phi: R) -> R {
        let x = cos_theta.clamp(0.0, 1.0).sqrt() * (ANISOTROPIC_COS_NODES - 1) as f32;
        let (i, fx) = cell(x, ANISOTROPIC_COS_NODES);
        let cos2_phi = cos2_phi.mul_add(self.turn_sign, self.turn).clamp(0.0, 1.0);
        // azimuth_coordinate.
        let t = super::math::ln(cos2_phi.mul_add(self.aspect2_less_one, R::splat(1.0)))
            * self.recip_ln_aspect2;
        let (c, fc) = cell(
            (t * (AZIMUTH_NODES - 1) as f32).clamp(0.0, (AZIMUTH_NODES - 1) as f32),
            AZIMUTH_NODES,
        );
        let corner = self.base + c * ANISOTROPIC_COS_NODES as f32 + i;
        // The strides of the azimuth, the aspect and the roughness.
        let (azimuth, aspect) = (
            ANISOTROPIC_COS_NODES as f32,
            (ANISOTROPIC_COS_NODES * AZIMUTH_NODES) as f32,
        );
        let roughness = aspect * ASPECT_NODES as f32;
        // (No closures: they may compile to calls, out of the kernels' instruction sets.)
        let below = lerp(
            plane(self.delta, corner, azimuth, fx, fc),
            plane(self.delta, corner + aspect, azimuth, fx, fc),
            self.fk,
        );
        let above = lerp(
            plane(self.delta, corner + roughness, azimuth, fx, fc),
            plane(self.delta, corner + roughness + aspect, azimuth, fx, fc),
            self.fk,
        );
        lerp(below, above, self.fj)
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

/// Kulla & Conty's `F_ms = F_avg² E_avg / (1 − F_avg (1 − E_avg))` per channel, of the
/// lobe's `loss_avg = 1 − E_avg`.
#[inline(always)]
#[must_use]
pub fn fresnel_of_bounces<R: Lanes>(fresnel_average: Vec3, loss_avg: R) -> V3<R> {
    let Vec3 { x, y, z } = fresnel_average;
    // A grey F_avg (a grey index, FRESNEL_ONE) needs one division where a colour needs three.
    if x == y && y == z {
        return V3::splat(bounces(x, loss_avg));
    }
    V3::new(
        bounces(x, loss_avg),
        bounces(y, loss_avg),
        bounces(z, loss_avg),
    )
}

/// [`fresnel_of_bounces`] of one channel.
#[inline(always)]
fn bounces<R: Lanes>(fresnel_average: f32, loss_avg: R) -> R {
    let f = R::splat(fresnel_average);
    (R::splat(1.0) - loss_avg) * f * f / (f * -loss_avg + 1.0)
}

/// Turquin's factor less one, `(1 − E(μ_o)) / E(μ_o)`, of a lobe looked up at `μ_o` (and
/// `cos²φ_o`, for an anisotropic lobe).
#[inline(always)]
#[must_use]
pub fn scale_less_one<R: Lanes>(o: &Lookup<R>) -> R {
    o.loss / (R::splat(1.0) - o.loss)
}

/// Kulla & Conty's `(1 − E(ω_i))(1 − E(ω_o)) / (π (1 − E_avg))` of a lobe (the lobe without
/// `F_ms`), given `1 − E(ω_i)` and the lookup at `ω_o`.
#[inline(always)]
#[must_use]
pub fn lobe_shape<R: Lanes>(loss_i: R, o: &Lookup<R>) -> R {
    let average_loss = o.loss_avg.max(R::splat(MIN_ALBEDO));
    loss_i * o.loss / (average_loss * std::f32::consts::PI)
}
