//! Anisotropic roughness (ABI 2): `eval_tangent` and `pdf_tangent` against the independent f64
//! reference on random frames (tangents not orthogonal to the normal) and on sharp, grazing
//! and near-mirror configurations; the identities that cannot be tuned (an isotropic material
//! with a tangent is the isotropic result, swapping the roughnesses rotates the tangent by 90°,
//! reciprocity, `∫ D (n·h) dω = 1`, white furnace ≤ 1); and the χ² fit of anisotropic sampling.

mod support;

use cook_torrance::model::{self, Distribution, Form, Fresnel, Masking, Material};
use glam::Vec3;
use std::f64::consts::PI;
use support::cases::{
    PEAK_FRACTION, as_input, direction_above, mirror_configuration, random_material,
};
use support::reference::{self as r, V};
use support::rng::Rng;
use support::samples::kernel_samples;
use support::{chi2, combinations, quadrature, relative_error};

/// The accuracy bound of the contract.
const BOUND: f64 = 1e-5;

/// Every combination with an anisotropic distribution.
fn anisotropic_combinations() -> impl Iterator<Item = (Form, Distribution, Masking, Fresnel)> {
    combinations::all().filter(|&(_, d, _, _)| d != Distribution::BlinnPhong)
}

/// The reference of `m` at the f32 inputs and the lobe's peak (at `v`'s mirror direction,
/// where the half vector is the normal and `D` is largest).
fn reference_and_peak(m: &Material, n: Vec3, t: Vec3, l: Vec3, v: Vec3) -> (V, f64) {
    let f = r::from_f32;
    let want = r::eval_tangent(m, f(n), f(t), f(l), f(v)).total();
    let [n_unit, mirror, v_unit] = mirror_configuration(m, n, v);
    let at_mirror = r::eval_tangent(m, n_unit, f(t), mirror, v_unit).total();
    let peak = at_mirror.iter().chain(&want).fold(0.0f64, |a, &b| a.max(b));
    (want, peak)
}

/// The largest error of a test and where it was.
#[derive(Default)]
struct Worst {
    error: f64,
    case: String,
}

impl Worst {
    /// Keeps `error` if it is the largest yet, with the description of its case.
    fn add(&mut self, error: f64, case: impl FnOnce() -> String) {
        if error > self.error {
            (self.error, self.case) = (error, case());
        }
    }

    /// Prints the largest error and asserts it is at most `bound`.
    #[track_caller]
    fn assert_within(&self, bound: f64) {
        eprintln!("largest relative error {:.3e}", self.error);
        assert!(self.error <= bound, "{:e}: {}", self.error, self.case);
    }
}

/// The largest relative error of `eval_tangent` (floored at the peak fraction).
fn error(m: &Material, n: Vec3, t: Vec3, l: Vec3, v: Vec3) -> f64 {
    let got = model::eval_tangent(m, n, t, l, v);
    let (want, peak) = reference_and_peak(m, n, t, l, v);
    let floor = (PEAK_FRACTION * peak).max(f64::MIN_POSITIVE);
    (0..3)
        .map(|c| relative_error(f64::from(got[c]), want[c], floor))
        .fold(0.0, f64::max)
}

/// A random tangent: any direction at least 6° away from `n`, at a random scale.
fn random_tangent(rng: &mut Rng, n: V) -> Vec3 {
    loop {
        let t = rng.unit_vector();
        if r::dot(t, n).abs() < 0.99 {
            return as_input(rng, t);
        }
    }
}

/// A random anisotropic material of the given kind: `roughness_y` drawn independently.
fn anisotropic_material(
    rng: &mut Rng,
    (form, d, g, f): (Form, Distribution, Masking, Fresnel),
) -> Material {
    Material {
        roughness_y: rng.log_range(0.05, 1.0) as f32,
        ..random_material(rng, form, d, g, f)
    }
}

#[test]
fn values_match_the_reference_on_random_frames() {
    let mut rng = Rng::new(11);
    let mut worst = Worst::default();
    for combination in anisotropic_combinations() {
        for _ in 0..400 {
            let m = anisotropic_material(&mut rng, combination);
            let n_unit = rng.unit_vector();
            let t = random_tangent(&mut rng, n_unit);
            let (l, v) = (
                direction_above(&mut rng, n_unit),
                direction_above(&mut rng, n_unit),
            );
            let (n, l, v) = (
                as_input(&mut rng, n_unit),
                as_input(&mut rng, l),
                as_input(&mut rng, v),
            );
            let e = error(&m, n, t, l, v);
            worst.add(e, || format!("{m:?} n {n} t {t} l {l} v {v}"));
        }
    }
    worst.assert_within(BOUND);
}

/// Where the bound is hardest to keep: sharp lobes (m down to 1e-3) with aspects up to 100,
/// light directions a fraction of the lobe's width from the mirror direction, grazing views
/// down to cos θ = 1e-6.
#[test]
fn values_match_the_reference_near_the_mirror_direction_and_at_grazing_angles() {
    let mut rng = Rng::new(12);
    let mut worst = Worst::default();
    for combination in anisotropic_combinations() {
        for _ in 0..300 {
            let m_x = rng.log_range(1e-3, 1.0);
            let m = Material {
                roughness: m_x as f32,
                roughness_y: (m_x * rng.log_range(0.01, 100.0)).clamp(1e-3, 2.0) as f32,
                weight2: 0.0,
                ..anisotropic_material(&mut rng, combination)
            };
            let n = [0.0, 0.0, 1.0];
            let cos_o = if rng.uniform() < 0.5 {
                rng.log_range(1e-6, 1e-2)
            } else {
                rng.uniform()
            };
            let phi = rng.range(0.0, 2.0 * PI);
            let sin_o = (1.0 - cos_o * cos_o).sqrt();
            let v = [sin_o * phi.cos(), sin_o * phi.sin(), cos_o];
            // The mirror direction, tilted by a few widths of the lobe.
            let mirror = [-v[0], -v[1], v[2]];
            let tilt = rng.unit_vector();
            let width = m_x.max(f64::from(m.roughness_y)) * rng.log_range(1e-3, 3.0);
            let l = r::normalize(r::add(mirror, r::scale(tilt, width)));
            if l[2] <= 0.0 {
                continue;
            }
            let t = random_tangent(&mut rng, n);
            let f = r::to_f32;
            let e = error(&m, f(n), t, f(l), f(v));
            worst.add(e, || format!("{m:?} t {t} l {l:?} v {v:?}"));
        }
    }
    worst.assert_within(BOUND);
}

#[test]
fn pdf_matches_the_reference() {
    let mut rng = Rng::new(13);
    for combination in anisotropic_combinations() {
        for _ in 0..100 {
            let m = anisotropic_material(&mut rng, combination);
            let n_unit = rng.unit_vector();
            let t = random_tangent(&mut rng, n_unit);
            let (l, v) = (
                direction_above(&mut rng, n_unit),
                direction_above(&mut rng, n_unit),
            );
            let (n, l, v) = (
                as_input(&mut rng, n_unit),
                as_input(&mut rng, l),
                as_input(&mut rng, v),
            );
            let f = r::from_f32;
            let want = r::pdf_tangent(&m, f(n), f(t), f(l), f(v));
            let got = f64::from(model::pdf_tangent(&m, n, t, l, v));
            assert!(
                relative_error(got, want, 1e-6) < 1e-4,
                "{m:?} n {n} t {t} l {l} v {v}: {got} vs {want}"
            );
        }
    }
}

#[test]
fn an_isotropic_material_with_a_tangent_is_the_isotropic_result() {
    let mut rng = Rng::new(14);
    for (form, d, g, f) in combinations::all() {
        for k in 0..50 {
            let mut m = random_material(&mut rng, form, d, g, f);
            m.roughness_y = if k % 2 == 0 { 0.0 } else { m.roughness };
            let n_unit = rng.unit_vector();
            let t = random_tangent(&mut rng, n_unit);
            let (l, v) = (
                direction_above(&mut rng, n_unit),
                direction_above(&mut rng, n_unit),
            );
            let (l, v) = (as_input(&mut rng, l), as_input(&mut rng, v));
            let n = as_input(&mut rng, n_unit);
            let (iso, tangent) = (
                model::eval(&m, n, l, v),
                model::eval_tangent(&m, n, t, l, v),
            );
            assert_eq!(
                iso.to_array().map(f32::to_bits),
                tangent.to_array().map(f32::to_bits)
            );
            let (iso, tangent) = (model::pdf(&m, n, l, v), model::pdf_tangent(&m, n, t, l, v));
            assert_eq!(iso.to_bits(), tangent.to_bits(), "{m:?}");
        }
    }
}

#[test]
fn swapping_the_roughnesses_rotates_the_tangent_by_ninety_degrees() {
    let mut rng = Rng::new(15);
    for combination in anisotropic_combinations() {
        for _ in 0..100 {
            let m = Material {
                weight2: 0.0,
                ..anisotropic_material(&mut rng, combination)
            };
            let swapped = Material {
                roughness: m.roughness_y,
                roughness_y: m.roughness,
                ..m
            };
            let n_unit = rng.unit_vector();
            let t = random_tangent(&mut rng, n_unit);
            let rotated = r::to_f32(r::cross(n_unit, r::from_f32(t)));
            let (l, v) = (
                direction_above(&mut rng, n_unit),
                direction_above(&mut rng, n_unit),
            );
            let (l, v) = (as_input(&mut rng, l), as_input(&mut rng, v));
            let n = r::to_f32(n_unit);
            let (a, b) = (
                model::eval_tangent(&m, n, t, l, v),
                model::eval_tangent(&swapped, n, rotated, l, v),
            );
            let (_, peak) = reference_and_peak(&m, n, t, l, v);
            for c in 0..3 {
                let e = relative_error(f64::from(a[c]), f64::from(b[c]), PEAK_FRACTION * peak);
                assert!(e < 2.0 * BOUND, "{m:?} n {n} t {t} l {l} v {v}: {a} vs {b}");
            }
        }
    }
}

#[test]
fn the_specular_term_is_reciprocal() {
    let mut rng = Rng::new(16);
    for (form, d, g, f) in anisotropic_combinations() {
        for _ in 0..100 {
            let m = Material {
                diffuse: Vec3::ZERO,
                flags: model::Flags::NONE,
                ..anisotropic_material(&mut rng, (form, d, g, f))
            };
            let n_unit = rng.unit_vector();
            let t = random_tangent(&mut rng, n_unit);
            let (l, v) = (
                direction_above(&mut rng, n_unit),
                direction_above(&mut rng, n_unit),
            );
            let (l, v) = (as_input(&mut rng, l), as_input(&mut rng, v));
            let n = as_input(&mut rng, n_unit);
            // The cosines of the f32 inputs, which the library sees.
            let cos = |w: Vec3| r::dot(r::normalize(r::from_f32(w)), r::normalize(r::from_f32(n)));
            // Without the diffuse term, eval/(n·l) is F·D·G/(n·l)(n·v) times a constant of
            // the form: symmetric in l and v.
            let brdf = |a: Vec3, b: Vec3| model::eval_tangent(&m, n, t, a, b).y as f64 / cos(a);
            let (x, y) = (brdf(l, v), brdf(v, l));
            let (_, peak) = reference_and_peak(&m, n, t, l, v);
            let floor = PEAK_FRACTION * peak / cos(l).min(cos(v));
            assert!(
                relative_error(x, y, floor) < 3.0 * BOUND,
                "{m:?} n {n} t {t} l {l} v {v}: {x} vs {y}"
            );
        }
    }
}

/// `∫ D(h) (n·h) dω_h` by Simpson in θ and the trapezoid rule in φ (exact for a periodic,
/// smooth integrand), with `D` read from `eval_terms_tangent` at `l = v = h`.
fn normalization(d: Distribution, m_x: f32, m_y: f32) -> f64 {
    let m = Material {
        distribution: d,
        roughness: m_x,
        roughness_y: m_y,
        ..Material::DEFAULT
    };
    let (theta_steps, phi_steps) = (3000, 128);
    let dt = (PI / 2.0) / theta_steps as f64;
    let ring = |theta: f64| {
        if theta >= PI / 2.0 {
            return 0.0;
        }
        let (s, c) = theta.sin_cos();
        let sum: f64 = (0..phi_steps)
            .map(|k| {
                let phi = 2.0 * PI * k as f64 / phi_steps as f64;
                let h = Vec3::new((s * phi.cos()) as f32, (s * phi.sin()) as f32, c as f32);
                let t = Vec3::new(1.0, 0.2, 0.3);
                f64::from(model::eval_terms_tangent(&m, Vec3::Z, t, h, h).d)
            })
            .sum();
        sum * 2.0 * PI / phi_steps as f64 * c * s
    };
    let mut sum = ring(0.0) + ring(PI / 2.0);
    for i in 1..theta_steps {
        sum += ring(i as f64 * dt) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    sum * dt / 3.0
}

#[test]
fn the_anisotropic_distributions_are_normalized() {
    for d in [Distribution::Beckmann, Distribution::Ggx] {
        for (m_x, m_y) in [(0.3, 0.1), (0.05, 0.5), (1.0, 0.2)] {
            let integral = normalization(d, m_x, m_y);
            // GGX's tail beyond θ = 90° − ε is the only loss at α = 1.
            assert!(
                (integral - 1.0).abs() < 2e-3,
                "{d:?} {m_x}/{m_y}: ∫ D (n·h) dω = {integral}"
            );
        }
    }
}

#[test]
fn white_furnace_albedo_is_at_most_one() {
    for d in [Distribution::Beckmann, Distribution::Ggx] {
        for g in combinations::MASKINGS {
            for (m_x, m_y) in [(0.3, 0.1), (0.1, 0.8), (1.0, 0.2)] {
                let m = Material {
                    distribution: d,
                    masking: g,
                    fresnel: Fresnel::One,
                    roughness: m_x,
                    roughness_y: m_y,
                    diffuse: Vec3::ZERO,
                    ..Material::DEFAULT
                };
                let t = Vec3::new(0.6, 0.8, 0.0);
                for deg in [0.0f64, 30.0, 60.0, 85.0] {
                    for phi in [0.0f64, 1.0] {
                        let th = deg.to_radians();
                        let v = Vec3::new(
                            (th.sin() * phi.cos()) as f32,
                            (th.sin() * phi.sin()) as f32,
                            th.cos() as f32,
                        );
                        let albedo = quadrature::hemisphere_integral(600, |l| {
                            f64::from(model::eval_tangent(&m, Vec3::Z, t, l, v).y)
                        });
                        assert!(
                            albedo <= 1.0 + 5e-3,
                            "{d:?} {g:?} {m_x}/{m_y} θ {deg}° φ {phi}: albedo {albedo}"
                        );
                        assert!(albedo > 0.2, "{d:?} {g:?} {m_x}/{m_y}: albedo {albedo}");
                    }
                }
            }
        }
    }
}

/// χ² against `pdf_tangent` of 1e6 samples of `sample_tangent` (`kernels` false) or of the
/// packet kernels (`sample_hits`).
fn run_chi2(m: &Material, t: Vec3, v: Vec3, seed: u64, kernels: bool) -> chi2::Outcome {
    let u: Vec<[f32; 3]> = (0..1_000_000u64)
        .map(|i| {
            let mut rng = Rng::new(seed ^ i.wrapping_mul(0x9E37_79B9_7F4A_7C15));
            [0; 3].map(|_| rng.uniform() as f32)
        })
        .collect();
    let samples = if kernels {
        kernel_samples(m, Vec3::Z, Some(t), v, &u)
    } else {
        u.iter()
            .map(|&u| model::sample_tangent(m, Vec3::Z, t, v, u))
            .collect()
    };
    chi2::test(
        1_000_000,
        |i| {
            let s = samples[i as usize];
            (s.pdf > 0.0).then_some([s.l.x as f64, s.l.y as f64, s.l.z as f64])
        },
        |d| {
            let l = Vec3::new(d[0] as f32, d[1] as f32, d[2] as f32);
            f64::from(model::pdf_tangent(m, Vec3::Z, t, l, v))
        },
    )
}

#[test]
fn anisotropic_sampling_fits_its_density() {
    anisotropic_chi_square(false);
}

/// The same cases drawn by the packet kernels (`sample_hits`).
#[test]
fn anisotropic_kernel_sampling_fits_its_density() {
    anisotropic_chi_square(true);
}

/// χ² of the anisotropic cases, sampled per call or by the packet kernels (`kernels`).
fn anisotropic_chi_square(kernels: bool) {
    let mut cases = Vec::new();
    for d in [Distribution::Beckmann, Distribution::Ggx] {
        for g in combinations::MASKINGS {
            for (m_x, m_y) in [(0.05, 0.5), (0.3, 0.1), (1.0, 0.2)] {
                for (deg, phi) in [(0.0f64, 0.0f64), (50.0, 0.7), (80.0, 2.0)] {
                    let m = Material {
                        distribution: d,
                        masking: g,
                        roughness: m_x,
                        roughness_y: m_y,
                        diffuse: Vec3::ZERO,
                        ..Material::DEFAULT
                    };
                    let th = deg.to_radians();
                    let v = Vec3::new(
                        (th.sin() * phi.cos()) as f32,
                        (th.sin() * phi.sin()) as f32,
                        th.cos() as f32,
                    );
                    cases.push((format!("{d:?} {g:?} {m_x}/{m_y} θ {deg}° φ {phi}"), m, v));
                }
            }
        }
    }
    let alpha = 1.0 - 0.99f64.powf(1.0 / cases.len() as f64);
    // A tangent not orthogonal to the normal: the frame is (1, 1, 0)/√2 after Gram–Schmidt.
    let t = Vec3::new(1.0, 1.0, 0.7);
    let outcomes: Vec<_> = std::thread::scope(|s| {
        let handles: Vec<_> = cases
            .chunks(cases.len().div_ceil(2))
            .map(|chunk| {
                s.spawn(move || {
                    chunk
                        .iter()
                        .enumerate()
                        .map(|(k, (name, m, v))| {
                            let seed = 77 + k as u64;
                            (name.clone(), run_chi2(m, t, *v, seed, kernels))
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect()
    });
    let failures: Vec<_> = outcomes
        .iter()
        .filter(|(_, o)| o.p_value < alpha || o.in_empty_cells > 0)
        .map(|(name, o)| format!("{name}: {o:?}"))
        .collect();
    assert!(
        failures.is_empty(),
        "χ² failures (α = {alpha:.2e}):\n{}",
        failures.join("\n")
    );
}
