//! Pearson's chi-square goodness-of-fit test of a direction sampler against its density, as
//! pbrt and Mitsuba test BSDF samplers: samples binned over the upper hemisphere, expected counts
//! from numerical integration of the density, cells with small expectations pooled, the p-value
//! from the regularized incomplete gamma function.

use std::f64::consts::PI;

/// Bins in θ (uniform in angle, so that narrow lobes near the pole are resolved) and in φ.
pub const THETA_BINS: usize = 80;
/// See [`THETA_BINS`].
pub const PHI_BINS: usize = 160;
/// Integration points per bin and dimension for the expected counts.
const SUBSAMPLES: usize = 8;
/// The same where the density varies by more than a factor of 2 inside a bin.
const FINE_SUBSAMPLES: usize = 64;

/// The midpoint-rule integral of `pdf` over cell `(t, p)` with `k × k` points, and whether the
/// density varied by more than a factor 2 over them.
fn cell_integral(pdf: &impl Fn([f64; 3]) -> f64, t: usize, p: usize, k: usize) -> (f64, bool) {
    let (dt, dp) = (PI / 2.0 / THETA_BINS as f64, 2.0 * PI / PHI_BINS as f64);
    let (mut sum, mut lo, mut hi) = (0.0, f64::INFINITY, 0.0f64);
    for a in 0..k {
        let theta = (t as f64 + (a as f64 + 0.5) / k as f64) * dt;
        for b in 0..k {
            let phi = (p as f64 + (b as f64 + 0.5) / k as f64) * dp;
            let value = pdf([
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            ]);
            sum += value * theta.sin();
            lo = lo.min(value);
            hi = hi.max(value);
        }
    }
    (sum * dt * dp / (k * k) as f64, hi > 2.0 * lo && hi > 0.0)
}

/// The outcome of one test.
#[derive(Debug)]
pub struct Outcome {
    /// The p-value of the chi-square statistic.
    pub p_value: f64,
    /// Samples that fell where the density integrates to (almost) nothing.
    pub in_empty_cells: u64,
    /// Total expected count (the probability of a valid sample times the sample count).
    pub expected_total: f64,
    /// Valid samples.
    pub observed_total: u64,
}

fn cell_of(dir: [f64; 3]) -> Option<usize> {
    if dir[2].is_nan() || dir[2] <= 0.0 {
        return None;
    }
    let theta = dir[2].min(1.0).acos();
    let phi = dir[1].atan2(dir[0]).rem_euclid(2.0 * PI);
    let t = ((theta / (PI / 2.0)) * THETA_BINS as f64) as usize;
    let p = ((phi / (2.0 * PI)) * PHI_BINS as f64) as usize;
    Some(t.min(THETA_BINS - 1) * PHI_BINS + p.min(PHI_BINS - 1))
}

/// Runs the test: `sample(i)` gives sample `i` (a unit direction in the local frame, or `None`
/// when the sample failed), `pdf(dir)` the solid-angle density.
pub fn test(
    count: u64,
    sample: impl Fn(u64) -> Option<[f64; 3]>,
    pdf: impl Fn([f64; 3]) -> f64,
) -> Outcome {
    let mut observed = vec![0u64; THETA_BINS * PHI_BINS];
    for i in 0..count {
        if let Some(cell) = sample(i).and_then(cell_of) {
            observed[cell] += 1;
        }
    }
    let mut expected = vec![0.0f64; THETA_BINS * PHI_BINS];
    for t in 0..THETA_BINS {
        for p in 0..PHI_BINS {
            let (coarse, peaked) = cell_integral(&pdf, t, p, SUBSAMPLES);
            // A cell where the density varies steeply (a narrow lobe) is integrated again,
            // finer.
            let significant = coarse * count as f64 > 1.0;
            let integral = if peaked && significant {
                cell_integral(&pdf, t, p, FINE_SUBSAMPLES).0
            } else {
                coarse
            };
            expected[t * PHI_BINS + p] = integral * count as f64;
        }
    }
    let expected_total = expected.iter().sum();
    let observed_total = observed.iter().sum();
    let in_empty_cells = observed
        .iter()
        .zip(&expected)
        .filter(|(_, e)| **e < 1e-6)
        .map(|(o, _)| *o)
        .sum();
    Outcome {
        p_value: p_value(&observed, &expected),
        in_empty_cells,
        expected_total,
        observed_total,
    }
}

/// The chi-square p-value with cells sorted by expectation and those below 5 pooled.
fn p_value(observed: &[u64], expected: &[f64]) -> f64 {
    let mut cells: Vec<(f64, f64)> = expected
        .iter()
        .zip(observed)
        .filter(|(e, o)| **e > 0.0 || **o > 0)
        .map(|(e, o)| (*e, *o as f64))
        .collect();
    cells.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (mut chi2, mut dof) = (0.0, 0usize);
    let (mut pool_e, mut pool_o) = (0.0, 0.0);
    for (e, o) in cells {
        if e < 5.0 {
            pool_e += e;
            pool_o += o;
            if pool_e >= 5.0 {
                chi2 += (pool_o - pool_e) * (pool_o - pool_e) / pool_e;
                dof += 1;
                pool_e = 0.0;
                pool_o = 0.0;
            }
        } else {
            chi2 += (o - e) * (o - e) / e;
            dof += 1;
        }
    }
    if pool_e > 0.0 {
        chi2 += (pool_o - pool_e) * (pool_o - pool_e) / pool_e.max(1e-300);
        dof += 1;
    }
    let dof = dof.saturating_sub(1).max(1);
    upper_regularized_gamma(dof as f64 / 2.0, chi2 / 2.0)
}

/// ln Γ(x), Lanczos (g = 7, n = 9).
fn ln_gamma(x: f64) -> f64 {
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + 7.5;
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Q(a, x) = Γ(a, x)/Γ(a): series below a + 1, continued fraction above (Numerical Recipes §6.2).
pub fn upper_regularized_gamma(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    let prefix = (-x + a * x.ln() - ln_gamma(a)).exp();
    if x < a + 1.0 {
        let (mut sum, mut term, mut ap) = (1.0 / a, 1.0 / a, a);
        for _ in 0..10_000 {
            ap += 1.0;
            term *= x / ap;
            sum += term;
            if term.abs() < sum.abs() * 1e-15 {
                break;
            }
        }
        (1.0 - sum * prefix).max(0.0)
    } else {
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..10_000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let delta = d * c;
            h *= delta;
            if (delta - 1.0).abs() < 1e-15 {
                break;
            }
        }
        (prefix * h).min(1.0)
    }
}
