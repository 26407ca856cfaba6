//! Importance sampling: chi-square goodness of fit of `sample` against `pdf` for every
//! distribution × masking × roughness × incidence (and a diffuse + specular and a two-lobe
//! material, and the multiscatter lobe of `LOBE`), `pdf(sample.l) = sample.pdf`, `weight = eval/pdf`, and the Monte Carlo albedo
//! against a quadrature of `eval`.

mod support;

use cook_torrance::model::geometry::{Geometry, unit_normal_and_view};
use cook_torrance::model::{self, Distribution, Fresnel, Masking, Material, Multiscatter};
use glam::Vec3;
use support::chi2;
use support::combinations::{DISTRIBUTIONS, MASKINGS};
use support::reference;
use support::rng::Rng;
use support::samples::{assert_kernel_sample, kernel_samples};

const SAMPLES: u64 = 1_000_000;
const ROUGHNESSES: [f32; 4] = [0.05, 0.2, 0.5, 1.0];
const INCIDENCES: [f64; 4] = [0.0, 45.0, 80.0, 89.0];

fn view(degrees: f64) -> Vec3 {
    let t = degrees.to_radians();
    Vec3::new(t.sin() as f32, 0.0, t.cos() as f32)
}

/// The uniform numbers of sample `i` of a seeded stream.
fn uniforms(seed: u64, i: u64) -> [f32; 3] {
    let mut rng = Rng::new(seed ^ i.wrapping_mul(0x9E37_79B9_7F4A_7C15));
    [
        rng.uniform() as f32,
        rng.uniform() as f32,
        rng.uniform() as f32,
    ]
}

/// Where the samples of a χ² test come from.
#[derive(Clone, Copy)]
enum Sampler {
    /// `model::sample`, one call per sample.
    PerCall,
    /// The packet kernels, through `batch::sample_hits`.
    Kernels,
}

fn run_chi2(m: &Material, v: Vec3, seed: u64, sampler: Sampler) -> chi2::Outcome {
    let u: Vec<[f32; 3]> = (0..SAMPLES).map(|i| uniforms(seed, i)).collect();
    let samples = match sampler {
        Sampler::PerCall => u.iter().map(|&u| model::sample(m, Vec3::Z, v, u)).collect(),
        Sampler::Kernels => kernel_samples(m, Vec3::Z, None, v, &u),
    };
    chi2::test(
        SAMPLES,
        |i| {
            let s = samples[i as usize];
            (s.pdf > 0.0).then_some([s.l.x as f64, s.l.y as f64, s.l.z as f64])
        },
        |d| {
            model::pdf(
                m,
                Vec3::Z,
                Vec3::new(d[0] as f32, d[1] as f32, d[2] as f32),
                v,
            ) as f64
        },
    )
}

struct Case {
    name: String,
    m: Material,
    v: Vec3,
}

fn cases() -> Vec<Case> {
    let mut out = Vec::new();
    for d in DISTRIBUTIONS {
        for g in MASKINGS {
            for r in ROUGHNESSES {
                for deg in INCIDENCES {
                    let m = Material {
                        distribution: d,
                        masking: g,
                        roughness: r,
                        diffuse: Vec3::ZERO,
                        ..Material::DEFAULT
                    };
                    out.push(Case {
                        name: format!("{d:?} {g:?} m={r} θ={deg}°"),
                        m,
                        v: view(deg),
                    });
                }
            }
        }
    }
    let mixed = Material {
        masking: Masking::Smith,
        roughness: 0.3,
        diffuse: Vec3::new(0.5, 0.3, 0.2),
        ..Material::DEFAULT
    };
    let two_lobes = Material {
        distribution: Distribution::Ggx,
        masking: Masking::Smith,
        roughness: 0.1,
        roughness2: 0.6,
        weight2: 0.4,
        diffuse: Vec3::ZERO,
        ..Material::DEFAULT
    };
    // The multiscatter lobe of LOBE, drawn beside a diffuse and a specular lobe (F = 1, so
    // that it is drawn often), and beside two specular lobes.
    let lobe = Material {
        distribution: Distribution::Ggx,
        masking: Masking::Smith,
        roughness: 0.7,
        fresnel: Fresnel::One,
        diffuse: Vec3::splat(0.3),
        multiscatter: Multiscatter::Lobe,
        ..Material::DEFAULT
    };
    let two_lobes_and_multiscatter = Material {
        fresnel: Fresnel::Conductor,
        roughness: 1.0,
        roughness2: 0.2,
        weight2: 0.3,
        diffuse: Vec3::ZERO,
        multiscatter: Multiscatter::Lobe,
        ..Material::preset("gold").unwrap()
    };
    // Incidence angles, and the materials drawn at each.
    type Group = (&'static [f64], [(&'static str, Material); 2]);
    let groups: [Group; 2] = [
        (
            &[0.0, 60.0, 85.0],
            [
                ("LOBE + diffuse", lobe),
                ("LOBE two lobes gold", two_lobes_and_multiscatter),
            ],
        ),
        (
            &[0.0, 60.0],
            [("diffuse + specular", mixed), ("two lobes", two_lobes)],
        ),
    ];
    for (angles, materials) in groups {
        for &deg in angles {
            for (name, m) in materials {
                out.push(Case {
                    name: format!("{name} θ={deg}°"),
                    m,
                    v: view(deg),
                });
            }
        }
    }
    out
}

#[test]
fn chi_square_goodness_of_fit_for_every_combination() {
    chi_square_goodness_of_fit(Sampler::PerCall);
}

/// The same cases drawn by the packet kernels (`sample_hits`, `sample_batch`).
#[test]
fn chi_square_goodness_of_fit_of_the_kernels() {
    chi_square_goodness_of_fit(Sampler::Kernels);
}

/// χ² of every case of [`cases`] with the samples of `sampler`.
fn chi_square_goodness_of_fit(sampler: Sampler) {
    let cases = cases();
    // Šidák correction of significance 0.01 over all tests.
    let alpha = 1.0 - 0.99f64.powf(1.0 / cases.len() as f64);
    let outcomes: Vec<(String, chi2::Outcome)> = std::thread::scope(|s| {
        let chunks: Vec<_> = cases.chunks(cases.len().div_ceil(2)).collect();
        let handles: Vec<_> = chunks
            .into_iter()
            .map(|chunk| {
                s.spawn(move || {
                    chunk
                        .iter()
                        .enumerate()
                        .map(|(k, c)| {
                            let seed = 1000 + k as u64;
                            (c.name.clone(), run_chi2(&c.m, c.v, seed, sampler))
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
    let mut failures = Vec::new();
    let mut table = String::new();
    for (name, o) in &outcomes {
        table += &format!(
            "{name:<36} p = {:.4}  valid {:.4}\n",
            o.p_value,
            o.observed_total as f64 / SAMPLES as f64
        );
        if o.p_value < alpha || o.in_empty_cells > 0 || o.expected_total > 1.01 * SAMPLES as f64 {
            failures.push(format!("{name}: {o:?}"));
        }
        // The density integrates to the probability of a valid sample.
        let valid = o.observed_total as f64;
        assert!(
            (o.expected_total - valid).abs() < 0.01 * SAMPLES as f64 + 5.0 * valid.sqrt(),
            "{name}: ∫pdf {} vs valid {valid}",
            o.expected_total
        );
    }
    eprintln!("{table}");
    assert!(
        failures.is_empty(),
        "chi-square failures (α = {alpha:.2e}):\n{}",
        failures.join("\n")
    );
}

#[test]
fn pdf_of_a_sample_and_its_weight_are_consistent() {
    for c in cases() {
        for i in 0..2000u64 {
            let u = uniforms(77, i);
            let s = model::sample(&c.m, Vec3::Z, c.v, u);
            if s.pdf == 0.0 {
                assert_eq!(s.weight, Vec3::ZERO);
                continue;
            }
            assert!((s.l.length() - 1.0).abs() < 1e-5);
            let p = model::pdf(&c.m, Vec3::Z, s.l, c.v);
            assert!(
                (p - s.pdf).abs() <= 1e-4 * p,
                "{}: pdf {p} vs {}",
                c.name,
                s.pdf
            );
            let f = model::eval(&c.m, Vec3::Z, s.l, c.v);
            for k in 0..3 {
                let want = f[k] / s.pdf;
                assert!(
                    (s.weight[k] - want).abs() <= 1e-4 * want.abs().max(1e-30),
                    "{}: weight",
                    c.name
                );
                assert!(s.weight[k].is_finite() && s.weight[k] >= 0.0);
            }
        }
        // The edges of the unit square, grazing views and the smallest roughness.
        for u in [
            [0.0, 0.0, 0.0],
            [1.0, 1.0, 1.0],
            [0.0, 1.0, 0.5],
            [1.0, 0.0, 0.5],
            [0.5, 1.0, 0.0],
        ] {
            for v in [c.v, view(89.99), Vec3::new(1.0, 0.0, 1e-7)] {
                for m in [
                    c.m,
                    Material {
                        roughness: 1e-9,
                        ..c.m
                    },
                ] {
                    let s = model::sample(&m, Vec3::Z, v, u);
                    assert!(
                        s.pdf.is_finite() && s.pdf >= 0.0 && s.weight.is_finite(),
                        "{} {u:?} {v}: {s:?}",
                        c.name
                    );
                    if s.pdf == 0.0 {
                        assert_eq!(s.weight, Vec3::ZERO, "a failed sample has no weight");
                    }
                }
            }
        }
    }
}

#[test]
fn monte_carlo_albedo_matches_a_quadrature_of_eval() {
    for (m, deg) in [
        (
            Material {
                masking: Masking::Smith,
                roughness: 0.4,
                fresnel: Fresnel::One,
                diffuse: Vec3::ZERO,
                ..Material::DEFAULT
            },
            30.0,
        ),
        (
            Material {
                distribution: Distribution::Ggx,
                masking: Masking::Smith,
                roughness: 0.6,
                ..Material::DEFAULT
            },
            60.0,
        ),
        (
            Material {
                distribution: Distribution::BlinnPhong,
                roughness: 0.3,
                ..Material::DEFAULT
            },
            10.0,
        ),
        (Material::preset("gold").unwrap(), 45.0),
        // The multiscatter lobe: with F = 1 the lobes together reflect everything.
        (
            Material {
                distribution: Distribution::Ggx,
                masking: Masking::Smith,
                roughness: 0.9,
                fresnel: Fresnel::One,
                diffuse: Vec3::ZERO,
                multiscatter: Multiscatter::Lobe,
                ..Material::DEFAULT
            },
            40.0,
        ),
        (
            Material {
                roughness: 0.6,
                multiscatter: Multiscatter::Lobe,
                ..Material::preset("gold").unwrap()
            },
            70.0,
        ),
    ] {
        let v = view(deg);
        let n = 400_000u64;
        let (mut sum, mut sum2) = (0.0f64, 0.0f64);
        for i in 0..n {
            let w = model::sample(&m, Vec3::Z, v, uniforms(5, i)).weight.y as f64;
            sum += w;
            sum2 += w * w;
        }
        let mean = sum / n as f64;
        let sigma = ((sum2 / n as f64 - mean * mean) / n as f64).sqrt();
        let e = support::quadrature::albedo(&m, v, 1200);
        assert!(
            (mean - e).abs() <= 3.0 * sigma + 2e-3 * e,
            "{m:?} at {deg}°: MC {mean} ± {sigma}, quadrature {e}"
        );
    }
}

/// The sampler's cosine is the geometry's `n·v`, bit for bit, at any lengths and angles.
#[test]
fn the_samplers_cosine_is_the_geometrys() {
    let mut rng = Rng::new(0x9E37_79B9);
    let mut next = || (rng.uniform() * 2.0 - 1.0) as f32;
    for i in 0..10_000 {
        let scale = 2f32.powi(i % 200 - 100);
        let n = Vec3::new(next(), next(), next()) * scale;
        let v = Vec3::new(next(), next(), next() * 1e-6);
        if n == Vec3::ZERO || v == Vec3::ZERO {
            continue;
        }
        let g = Geometry::from_directions(n, v, v, false);
        let (_, _, cos_theta) = unit_normal_and_view::<f32>(n.into(), v.into());
        assert_eq!(cos_theta.to_bits(), g.cos_theta_o.to_bits(), "{n} {v}");
    }
}

mod through_the_c_abi {
    use super::*;
    use cook_torrance::ffi::*;
    use cook_torrance_status as S;
    use std::ptr::{null, null_mut};

    fn last_error() -> String {
        let mut buf = [0 as std::ffi::c_char; 256];
        unsafe { cook_torrance_last_error(buf.as_mut_ptr(), buf.len()) };
        unsafe { std::ffi::CStr::from_ptr(buf.as_ptr()) }
            .to_string_lossy()
            .into_owned()
    }

    /// Every sample of the batch (packet kernels) is the single call's up to the kernels'
    /// rounding, and 99 % of them within 1e-5 of its direction.
    #[test]
    fn batch_is_the_single_calls_and_pdf_agrees() {
        let material = Material::preset("plastic").unwrap();
        let raw: cook_torrance_material = (&material).into();
        let count = 777;
        let mut rng = Rng::new(9);
        let mut dir = || {
            let w = rng.unit_vector();
            cook_torrance_vec3 {
                x: w[0] as f32,
                y: w[1] as f32,
                z: w[2].abs() as f32 + 0.01,
            }
        };
        let n: Vec<_> = (0..count)
            .map(|_| cook_torrance_vec3 {
                x: 0.1,
                y: -0.2,
                z: 1.0,
            })
            .collect();
        let v: Vec<_> = (0..count).map(|_| dir()).collect();
        let u: Vec<f32> = (0..count as u64).flat_map(|i| uniforms(4, i)).collect();
        let mut out = vec![cook_torrance_sample_result::default(); count];
        let s = unsafe {
            cook_torrance_sample_batch(
                &raw,
                n.as_ptr(),
                v.as_ptr(),
                u.as_ptr(),
                out.as_mut_ptr(),
                count,
            )
        };
        assert_eq!(s, S::Ok, "{}", last_error());
        let (mut diffuse, mut close) = (0, 0);
        for i in 0..count {
            let ui = [u[3 * i], u[3 * i + 1], u[3 * i + 2]];
            close += usize::from(assert_kernel_sample(
                &material,
                n[i].into(),
                None,
                v[i].into(),
                ui,
                &out[i],
            ));
            let mut one = cook_torrance_sample_result::default();
            let s = unsafe {
                cook_torrance_sample(
                    &raw,
                    n[i],
                    v[i],
                    u[3 * i],
                    u[3 * i + 1],
                    u[3 * i + 2],
                    &mut one,
                )
            };
            assert_eq!(s, S::Ok);
            diffuse += usize::from(one.lobe == COOK_TORRANCE_LOBE_DIFFUSE);
            if one.pdf > 0.0 {
                let mut p = 0.0f32;
                assert_eq!(
                    unsafe { cook_torrance_pdf(&raw, n[i], one.l, v[i], &mut p) },
                    S::Ok
                );
                assert!((p - one.pdf).abs() <= 1e-4 * p);
            }
        }
        assert!(
            diffuse > 0 && diffuse < count,
            "both lobes are chosen: {diffuse}"
        );
        assert!(100 * close >= 99 * count, "{close} of {count} within 1e-5");
    }

    #[test]
    fn bad_input_gets_its_status() {
        let raw: cook_torrance_material = (&Material::DEFAULT).into();
        let n = cook_torrance_vec3 {
            x: 0.0,
            y: 0.0,
            z: 1.0,
        };
        let zero = cook_torrance_vec3::default();
        let nan = cook_torrance_vec3 {
            x: f32::NAN,
            y: 0.0,
            z: 1.0,
        };
        let mut out = cook_torrance_sample_result {
            pdf: -1.0,
            ..Default::default()
        };
        let mut p = -1.0f32;
        unsafe {
            assert_eq!(
                cook_torrance_sample(null(), n, n, 0.5, 0.5, 0.5, &mut out),
                S::NullPointer
            );
            assert_eq!(
                cook_torrance_sample(&raw, n, n, 0.5, 0.5, 0.5, null_mut()),
                S::NullPointer
            );
            assert!(last_error().contains("out is NULL"));
            for u in [-0.1f32, 1.1, f32::NAN] {
                assert_eq!(
                    cook_torrance_sample(&raw, n, n, u, 0.5, 0.5, &mut out),
                    S::InvalidArgument
                );
                assert_eq!(
                    cook_torrance_sample(&raw, n, n, 0.5, 0.5, u, &mut out),
                    S::InvalidArgument
                );
            }
            assert!(last_error().contains("[0, 1]"), "{}", last_error());
            assert_eq!(
                cook_torrance_sample(&raw, zero, n, 0.5, 0.5, 0.5, &mut out),
                S::InvalidArgument
            );
            assert!(last_error().contains("n is zero"));
            assert_eq!(
                cook_torrance_sample(&raw, n, nan, 0.5, 0.5, 0.5, &mut out),
                S::InvalidArgument
            );
            assert!(last_error().contains("v is zero or not finite"));
            let bad = cook_torrance_material {
                roughness: 0.0,
                ..raw
            };
            assert_eq!(
                cook_torrance_sample(&bad, n, n, 0.5, 0.5, 0.5, &mut out),
                S::InvalidMaterial
            );
            assert_eq!(out.pdf, -1.0, "written only on success");
            assert_eq!(cook_torrance_pdf(null(), n, n, n, &mut p), S::NullPointer);
            assert_eq!(cook_torrance_pdf(&raw, n, n, n, null_mut()), S::NullPointer);
            assert_eq!(
                cook_torrance_pdf(&raw, n, nan, n, &mut p),
                S::InvalidArgument
            );
            assert!(last_error().contains("l is zero or not finite"));
            assert_eq!(p, -1.0);
            // A view below the surface is a failed sample, not an error.
            let below = cook_torrance_vec3 {
                x: 0.0,
                y: 0.3,
                z: -1.0,
            };
            assert_eq!(
                cook_torrance_sample(&raw, n, below, 0.5, 0.5, 0.5, &mut out),
                S::Ok
            );
            assert_eq!((out.pdf, out.weight), (0.0, cook_torrance_rgb::default()));

            // Batches.
            let f = "cook_torrance_sample_batch";
            assert_eq!(
                cook_torrance_sample_batch(null(), null(), null(), null(), null_mut(), 0),
                S::Ok
            );
            let ns = [n; 3];
            let vs = [n, nan, n];
            let mut us = [0.5f32; 9];
            us[8] = 2.0;
            let mut outs = [cook_torrance_sample_result {
                pdf: -1.0,
                ..Default::default()
            }; 3];
            let s = cook_torrance_sample_batch(
                &raw,
                ns.as_ptr(),
                vs.as_ptr(),
                us.as_ptr(),
                outs.as_mut_ptr(),
                3,
            );
            assert_eq!(s, S::InvalidArgument);
            let message = last_error();
            assert!(
                message.starts_with(f)
                    && message.contains("element 1: v[1]")
                    && message.contains("2 invalid"),
                "{message}"
            );
            assert!(outs[0].pdf > 0.0);
            assert_eq!(outs[1], cook_torrance_sample_result::default());
            assert_eq!(outs[2], cook_torrance_sample_result::default());
            for (i, ptrs) in [(0, "m"), (1, "n"), (2, "v"), (3, "u"), (4, "out")] {
                let mut o = [cook_torrance_sample_result::default(); 3];
                let s = cook_torrance_sample_batch(
                    if i == 0 { null() } else { &raw },
                    if i == 1 { null() } else { ns.as_ptr() },
                    if i == 2 { null() } else { vs.as_ptr() },
                    if i == 3 { null() } else { us.as_ptr() },
                    if i == 4 { null_mut() } else { o.as_mut_ptr() },
                    3,
                );
                assert_eq!(s, S::NullPointer);
                assert!(last_error().contains(&format!("{ptrs} is NULL")));
            }
            // out overlapping u.
            let mut shared = [0.5f32; 64];
            let s = cook_torrance_sample_batch(
                &raw,
                ns.as_ptr(),
                ns.as_ptr(),
                shared.as_ptr(),
                shared.as_mut_ptr().cast(),
                1,
            );
            assert_eq!(s, S::InvalidArgument);
            assert!(last_error().contains("out overlaps u"), "{}", last_error());
        }
    }
}

/// The Rust batch API: every element of `batch::pdf_aos` is the single call's, and of
/// `batch::sample_aos` up to the packet kernels' rounding; a bad element is zeroed and
/// reported while the others are computed.
#[test]
fn rust_sampling_batches_are_the_single_calls() {
    use cook_torrance::batch::{pdf_aos, sample_aos};
    let material = Material::preset("copper").unwrap();
    let count = 300;
    let mut rng = Rng::new(21);
    let mut dir = || {
        let w = rng.unit_vector();
        Vec3::new(w[0] as f32, w[1] as f32, w[2].abs() as f32 + 0.05)
    };
    let n: Vec<Vec3> = (0..count).map(|_| dir()).collect();
    let mut v: Vec<Vec3> = (0..count).map(|_| dir()).collect();
    let l: Vec<Vec3> = (0..count).map(|_| dir()).collect();
    let mut u: Vec<[f32; 3]> = (0..count as u64).map(|i| uniforms(5, i)).collect();
    v[7] = Vec3::ZERO;
    u[11][2] = 1.5;
    let mut samples = vec![model::sample(&material, Vec3::Z, Vec3::Z, [0.5; 3]); count];
    let error = sample_aos(&material, &n, &v, &u, &mut samples).unwrap_err();
    assert_eq!((error.first, error.argument, error.count), (7, "v", 2));
    let mut pdfs = vec![-1.0f32; count];
    let error = pdf_aos(&material, &n, &l, &v, &mut pdfs).unwrap_err();
    assert_eq!((error.first, error.argument, error.count), (7, "v", 1));
    // What v1 documents for an invalid element: an all-zero sample.
    const INVALID: model::Sample = model::Sample {
        l: Vec3::ZERO,
        weight: Vec3::ZERO,
        pdf: 0.0,
        lobe: model::Lobe::Diffuse,
    };
    let mut close = 0;
    for i in 0..count {
        if i == 7 || i == 11 {
            assert_eq!(samples[i], INVALID);
            continue;
        }
        close += usize::from(assert_kernel_sample(
            &material,
            n[i],
            None,
            v[i],
            u[i],
            &samples[i].into(),
        ));
        assert_eq!(pdfs[i], model::pdf(&material, n[i], l[i], v[i]), "{i}");
    }
    assert!(100 * close >= 99 * (count - 2), "{close} within 1e-5");
    assert_eq!(pdfs[7], 0.0);
    // Without tangents an anisotropic material samples as isotropic of m = roughness, as the
    // single call does.
    let anisotropic = Material {
        roughness_y: 3.0 * material.roughness,
        ..material
    };
    assert!(anisotropic.is_anisotropic() && anisotropic.validate().is_ok());
    let mut anisotropic_samples = samples.clone();
    let error = sample_aos(&anisotropic, &n, &v, &u, &mut anisotropic_samples).unwrap_err();
    assert_eq!((error.first, error.argument, error.count), (7, "v", 2));
    assert_eq!(anisotropic_samples, samples);
    for i in [0, 1, 2] {
        assert_eq!(
            model::sample(&anisotropic, n[i], v[i], u[i]),
            model::sample(&material, n[i], v[i], u[i])
        );
    }
}

/// Jakob's slope CDF at incidence `theta` (roughness 1) as a function of the slope `x`, times
/// its normalization: `1 + erf(x) + tan θ/√π · e^{−x²}`, in f64 (the reference's `erf`); and
/// its value at the largest slope, `cot θ`.
fn slope_cdf(theta: f64) -> (impl Fn(f64) -> f64, f64) {
    let (cos, sin) = (theta.cos(), theta.sin());
    let k = sin / cos / std::f64::consts::PI.sqrt();
    let cdf = move |x: f64| 1.0 + reference::erf(x) + k * (-x * x).exp();
    let whole = cdf(cos / sin);
    (cdf, whole)
}

/// The `x` in `[lo, hi]` where the increasing `f` reaches `target`, by 200 bisections.
fn bisect(f: impl Fn(f64) -> f64, target: f64, (mut lo, mut hi): (f64, f64)) -> f64 {
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The solution `b = erf(x)` of `C(b) = u` at incidence `theta`: bisection of the slope `x`.
fn slope_cdf_inverse(theta: f64, u: f64) -> f64 {
    let (cdf, whole) = slope_cdf(theta);
    reference::erf(bisect(cdf, u * whole, (-30.0, theta.cos() / theta.sin())))
}

/// Where the Newton iteration of Beckmann's visible slopes starts, computed: node `(i, j)` is
/// the solution at `θ_i` (inside `[1e-4, π/2 − 1e-4]`, where the CDF has its limits) and `u_j`,
/// exactly `−1` at `u = 0` and `erf(cot θ)` at `u = 1`.
fn slope_starts() -> Vec<f32> {
    use cook_torrance::model::slope_starts::{THETA_NODES, U_NODES, theta_of_node, u_of_node};
    let mut out = Vec::with_capacity(THETA_NODES * U_NODES);
    for i in 0..THETA_NODES {
        let theta = theta_of_node(i).clamp(1e-4, std::f64::consts::FRAC_PI_2 - 1e-4);
        for j in 0..U_NODES {
            let b = match j {
                0 => -1.0,
                _ if j == U_NODES - 1 => reference::erf(theta.cos() / theta.sin()),
                _ => slope_cdf_inverse(theta, u_of_node(j)),
            };
            out.push(b as f32);
        }
    }
    out
}

/// The committed starts of the Beckmann slope inversion are the solutions at their nodes
/// (`BLESS=1` writes them again), and, interpolated, within 1e-3 of `u` in the CDF anywhere.
#[test]
fn the_slope_starts_are_the_inverse_of_the_slope_cdf() {
    use cook_torrance::model::slope_starts::{STARTS, start};
    let computed = slope_starts();
    if std::env::var_os("BLESS").is_some() {
        let text = format!(
            "//! Where the Newton iteration of Beckmann's visible slopes starts: generated by \
             `BLESS=1 cargo test\n//! --test sampling` from the test's double-precision \
             inversion of the slope CDF. Do not edit.\n\nuse super::{{THETA_NODES, \
             U_NODES}};\n\n/// The solution `b` at `(θ_i, u_j)`, at `i · U_NODES + j`.\n\
             #[rustfmt::skip]\npub static STARTS: [f32; THETA_NODES * U_NODES] = [\n{}];\n",
            support::rust_numbers(&computed)
        );
        let path = support::c::manifest_dir().join("src/model/slope_starts/table.rs");
        std::fs::write(path, text).unwrap();
    }
    for (k, (&committed, &b)) in STARTS.iter().zip(&computed).enumerate() {
        assert!(
            (committed - b).abs() <= 1e-6,
            "node {k}: committed {committed}, computed {b}; run BLESS=1 cargo test --test sampling"
        );
    }
    // The interpolated start's error in the CDF, at random (θ, u) away from normal incidence
    // (where the sampler has its own branch).
    let mut rng = Rng::new(17);
    let mut worst: f64 = 0.0;
    for _ in 0..20_000 {
        let theta = (0.0045 + rng.uniform() * (std::f64::consts::FRAC_PI_2 - 0.009)) as f32;
        let u = rng.uniform() as f32;
        let b = f64::from(start::<f32>(theta, u)).clamp(-1.0, 1.0);
        let (cdf, whole) = slope_cdf(f64::from(theta));
        let x = bisect(reference::erf, b, (-30.0, 30.0));
        let error = (cdf(x) / whole - f64::from(u)).abs();
        worst = worst.max(error);
    }
    eprintln!("the interpolated start is within {worst:.2e} of u in the CDF");
    assert!(
        worst <= 1e-3,
        "the start misses u by {worst:.2e} in the CDF"
    );
}

/// Beckmann's visible slopes solve Jakob's CDF to the iteration's tolerance, per call and in
/// the kernels, wherever the iteration stops (its residual measured, or bounded after a small
/// step): the slope of each sample at roughness 1, recovered from `l` in f64, is put in the
/// double-precision CDF, from grazing to near-normal incidence and out to the ends of `u1`.
#[test]
fn beckmann_visible_slopes_solve_the_slope_cdf() {
    let m = Material {
        masking: Masking::Smith,
        roughness: 1.0,
        diffuse: Vec3::ZERO,
        ..Material::DEFAULT
    };
    let mut u1: Vec<f64> = (1..2048).map(|k| f64::from(k) / 2048.0).collect();
    u1.extend([1e-7, 1e-5, 1e-3, 1.0 - 1e-3, 1.0 - 1e-5, 1.0 - 1e-7]);
    let u: Vec<[f32; 3]> = u1.iter().map(|&u| [0.5, u as f32, 0.5]).collect();
    let (mut worst, mut checked) = (0.0f64, 0);
    for cos_theta in [0.02, 0.05, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99, 0.9999] {
        let theta = f64::acos(cos_theta);
        let v = Vec3::new(theta.sin() as f32, 0.0, cos_theta as f32);
        let v_hat = v.as_dvec3().normalize();
        let (cdf, whole) = slope_cdf(v_hat.x.atan2(v_hat.z));
        let per_call = u.iter().map(|&u| model::sample(&m, Vec3::Z, v, u));
        let kernels = kernel_samples(&m, Vec3::Z, None, v, &u);
        for (s, &u) in per_call.chain(kernels).zip(u.iter().cycle()) {
            if s.pdf == 0.0 {
                continue;
            }
            // The micro-normal reflecting v into l, and its slope along the view's azimuth.
            let wm = (s.l.as_dvec3().normalize() + v_hat).normalize();
            assert!(
                wm.y.abs() <= 1e-6,
                "u {u:?}: micro-normal {wm} off the plane of v"
            );
            let x = -wm.x / wm.z;
            let error = (cdf(x) / whole - f64::from(u[1])).abs();
            // The iteration's tolerance is 1e-6 (measured 1.08e-6 at worst); near the normal
            // the sampler's θ, from the f32 cos θ, is off by up to an ulp of cos θ over sin θ
            // (4e-6 at cos θ = 0.9999, 1.2e-6 in u): measured 2.8e-6 there.
            let bound = if cos_theta > 0.999 { 4e-6 } else { 1.5e-6 };
            assert!(
                error <= bound,
                "cos θ {cos_theta}, u1 {}: the slope {x} misses u1 by {error:.2e}",
                u[1]
            );
            worst = worst.max(error);
            checked += 1;
        }
    }
    eprintln!("{checked} visible slopes within {worst:.2e} of u1 in the CDF");
    assert!(
        4 * checked >= 3 * 9 * 2 * u.len(),
        "only {checked} samples above the surface"
    );
}
