//! Inputs at the edges of the domain that once returned a wrong value with an OK status: vector
//! lengths across the whole `f32` range, `sample` against `pdf` at any lengths, the half
//! vector of `l = −v`, grazing mirror configurations, and the lobe choice at `u0` of 0 and 1.

mod support;

use cook_torrance::ffi::*;
use cook_torrance::model::{self, Distribution, Fresnel, Masking, Material, Multiscatter};
use cook_torrance_status as S;
use glam::Vec3;
use support::reference::{self as r, V};
use support::rng::Rng;
use support::samples::assert_kernel_sample;

fn c_vec(w: Vec3) -> cook_torrance_vec3 {
    w.into()
}

/// The materials the sweeps use: every distribution and masking, a conductor, two lobes,
/// two-sided.
fn materials() -> Vec<Material> {
    let mut all = vec![Material::DEFAULT, Material::preset("gold").unwrap()];
    for distribution in [
        Distribution::Beckmann,
        Distribution::Ggx,
        Distribution::BlinnPhong,
    ] {
        for masking in [Masking::VCavity, Masking::Smith] {
            all.push(Material {
                distribution,
                masking,
                roughness: 0.15,
                roughness2: 0.6,
                weight2: 0.4,
                flags: model::Flags::TWO_SIDED,
                ..Material::DEFAULT
            });
        }
    }
    all
}

/// Configurations: random ones (some below the horizon), grazing ones, near the mirror
/// direction.
fn configurations() -> Vec<(Vec3, Vec3, Vec3)> {
    let mut rng = Rng::new(0x5CA1E);
    let mut unit = || {
        let w = rng.unit_vector();
        Vec3::new(w[0] as f32, w[1] as f32, w[2] as f32)
    };
    let mut out: Vec<_> = (0..24).map(|_| (unit(), unit(), unit())).collect();
    out.push((
        Vec3::Z,
        Vec3::new(-1.0, 0.0, 1e-4),
        Vec3::new(1.0, 0.0, 1e-4),
    ));
    out.push((
        Vec3::Z,
        Vec3::new(0.3, 0.1, 0.9),
        Vec3::new(-0.3, -0.1, 0.9),
    ));
    out.push((
        Vec3::new(0.1, 0.2, 1.0),
        Vec3::new(0.5, 0.0, 0.2),
        Vec3::new(-0.4, 0.3, 1.0),
    ));
    out
}

/// `w · 2^k` as the caller would pass it, and the same vector at scale 1 (`(w·2^k)·2^−k`,
/// exact): their results must be identical, bit for bit.
fn scaled(w: Vec3, k: i32) -> Option<(Vec3, Vec3)> {
    let s = 2f32.powi(k.clamp(-126, 127)) * 2f32.powi((k - k.clamp(-126, 127)).clamp(-126, 127));
    let x = w * s;
    if !x.is_finite() || x == Vec3::ZERO {
        return None;
    }
    // Undo in two halves so that no factor overflows.
    let back = x
        * 2f32.powi((-k).clamp(-126, 127))
        * 2f32.powi((-k - (-k).clamp(-126, 127)).clamp(-126, 127));
    Some((x, back))
}

/// The exponents of the sweep: every scale from subnormal to 2^127.
fn exponents() -> impl Iterator<Item = i32> {
    -160..=127
}

/// Every entry point gives the same result for `s·n`, `s·l`, `s·v` as for `n`, `l`, `v`, for
/// every power of two `s` that keeps the vectors finite and non-zero (the vectors rounded to
/// what `s` leaves of them, where `s·w` is subnormal).
#[test]
fn every_entry_point_is_invariant_under_the_lengths_of_the_vectors() {
    let mut compared = 0;
    for material in materials() {
        for (n, l, v) in configurations() {
            for k in exponents() {
                // Each vector scaled alone, then all three.
                for which in 0..4 {
                    let pick = |i: usize, w: Vec3| {
                        if which == i || which == 3 {
                            scaled(w, k)
                        } else {
                            Some((w, w))
                        }
                    };
                    let (Some((sn, bn)), Some((sl, bl)), Some((sv, bv))) =
                        (pick(0, n), pick(1, l), pick(2, v))
                    else {
                        continue;
                    };
                    check_same(&material, [sn, sl, sv], [bn, bl, bv]);
                    compared += 1;
                }
            }
        }
    }
    assert!(compared > 30_000, "{compared}");
}

/// The results of every entry point at the scaled and at the unscaled vectors are identical.
fn check_same(material: &Material, scaled: [Vec3; 3], unscaled: [Vec3; 3]) {
    let raw: &cook_torrance_material = &material.into();
    let what = format!("{scaled:?} vs {unscaled:?}");
    let eval = |[n, l, v]: [Vec3; 3]| {
        let mut out = cook_torrance_rgb::default();
        assert_eq!(
            unsafe { cook_torrance_eval(raw, c_vec(n), c_vec(l), c_vec(v), &mut out) },
            S::Ok
        );
        let mut terms = cook_torrance_terms::default();
        assert_eq!(
            unsafe { cook_torrance_eval_terms(raw, c_vec(n), c_vec(l), c_vec(v), &mut terms) },
            S::Ok
        );
        let mut p = 0.0f32;
        assert_eq!(
            unsafe { cook_torrance_pdf(raw, c_vec(n), c_vec(l), c_vec(v), &mut p) },
            S::Ok
        );
        let mut s = cook_torrance_sample_result::default();
        let u = [0.3f32, 0.7, 0.2];
        assert_eq!(
            unsafe { cook_torrance_sample(raw, c_vec(n), c_vec(v), u[0], u[1], u[2], &mut s) },
            S::Ok
        );
        // The batch forms, one element.
        let (cn, cl, cv) = (c_vec(n), c_vec(l), c_vec(v));
        let mut batch = cook_torrance_rgb::default();
        assert_eq!(
            unsafe { cook_torrance_eval_batch(raw, &cn, &cl, &cv, &mut batch, 1) },
            S::Ok
        );
        let mut indexed = cook_torrance_rgb::default();
        assert_eq!(
            unsafe { cook_torrance_eval_batch_indexed(raw, 1, &0, &cn, &cl, &cv, &mut indexed, 1) },
            S::Ok
        );
        let mut soa = [0.0f32; 3];
        let soa_in = |w: &Vec3| cook_torrance_vec3_soa {
            x: &w.x,
            y: &w.y,
            z: &w.z,
        };
        let [r, g, b] = &mut soa;
        let soa_out = cook_torrance_rgb_soa { r, g, b };
        assert_eq!(
            unsafe {
                cook_torrance_eval_batch_soa(raw, soa_in(&n), soa_in(&l), soa_in(&v), soa_out, 1)
            },
            S::Ok
        );
        let mut sampled = cook_torrance_sample_result::default();
        assert_eq!(
            unsafe { cook_torrance_sample_batch(raw, &cn, &cv, u.as_ptr(), &mut sampled, 1) },
            S::Ok
        );
        assert_eq!(batch, out_of(soa), "{what}");
        assert_eq!(batch, indexed, "{what}");
        // The batch draws with the vector sampler: the single call's sample to its rounding.
        assert_kernel_sample(material, n, None, v, u, &sampled);
        (out, terms, p, s, batch, sampled)
    };
    let (a, b) = (eval(scaled), eval(unscaled));
    assert_eq!(a.0, b.0, "eval {what}");
    assert_eq!(a.1, b.1, "eval_terms {what}");
    assert_eq!(a.2.to_bits(), b.2.to_bits(), "pdf {what}");
    assert_eq!(a.3, b.3, "sample {what}");
    assert_eq!(a.4, b.4, "eval_batch {what}");
    assert_eq!(a.5, b.5, "sample_batch {what}");
    assert!(
        a.0.r.is_finite() && a.3.pdf.is_finite() && a.3.l.x.is_finite(),
        "{what}: {a:?}"
    );
}

fn out_of(soa: [f32; 3]) -> cook_torrance_rgb {
    cook_torrance_rgb {
        r: soa[0],
        g: soa[1],
        b: soa[2],
    }
}

/// The cases of the report: a tiny or huge normal or view direction gives the sample of the
/// unit one.
#[test]
fn sampling_at_extreme_lengths_gives_the_unit_lengths_sample() {
    let m = Material::DEFAULT;
    let u = [0.5, 0.5, 0.5];
    let unit = model::sample(&m, Vec3::Z, Vec3::Z, u);
    assert!(unit.pdf > 0.0 && unit.l.is_finite(), "{unit:?}");
    for s in [1e-30f32, 1e20, 1e-38, 1e38, f32::from_bits(1)] {
        assert_eq!(
            model::sample(&m, Vec3::Z * s, Vec3::Z, u),
            unit,
            "n × {s:e}"
        );
        assert_eq!(
            model::sample(&m, Vec3::Z, Vec3::Z * s, u),
            unit,
            "v × {s:e}"
        );
    }
}

/// `sample.pdf` is `pdf(n, sample.l, v)` and `sample.weight` is `eval/pdf`, exactly, for any
/// lengths of `n` and `v`.
#[test]
fn sample_and_pdf_agree_at_any_lengths() {
    let smith = Material {
        masking: Masking::Smith,
        roughness: 1e-4,
        ..Material::DEFAULT
    };
    // The report's case.
    let (n, v, u) = (Vec3::Z, Vec3::new(0.3, 0.2, 0.9), [0.99, 0.999, 0.25]);
    let s = model::sample(&smith, n, v, u);
    assert!(s.pdf > 0.0);
    assert_eq!(s.pdf, model::pdf(&smith, n, s.l, v));
    let mut rng = Rng::new(77);
    let mut checked = 0;
    for material in materials().into_iter().chain([smith]) {
        for _ in 0..400 {
            let w = |rng: &mut Rng| {
                let d = rng.unit_vector();
                let length = 10f64.powf(rng.uniform() * 60.0 - 30.0);
                Vec3::new(d[0] as f32, d[1] as f32, d[2] as f32) * length as f32
            };
            let (n, v) = (w(&mut rng), w(&mut rng));
            let u = [
                rng.uniform() as f32,
                rng.uniform() as f32,
                rng.uniform() as f32,
            ];
            let s = model::sample(&material, n, v, u);
            if s.pdf == 0.0 {
                continue;
            }
            assert_eq!(s.pdf, model::pdf(&material, n, s.l, v), "{n} {v} {u:?}");
            let weight = (model::eval(&material, n, s.l, v) / s.pdf).min(Vec3::splat(f32::MAX));
            assert_eq!(s.weight, weight, "{n} {v} {u:?}");
            checked += 1;
        }
    }
    assert!(checked > 1500, "{checked}");
}

/// `l = −v` (or any negative multiple that is exact in `f32`) has no half vector:
/// `eval_terms` reports 0 for `n·h` and `v·h`, as the header says. Multiples that round
/// (`−3v`, usually) are not exactly opposite: their `v·h` is that of the reference.
#[test]
fn opposite_directions_have_no_half_vector() {
    let raw: cook_torrance_material = (&Material::DEFAULT).into();
    let mut rng = Rng::new(3);
    for _ in 0..200 {
        let d = rng.unit_vector();
        let v = Vec3::new(d[0] as f32, d[1] as f32, d[2] as f32);
        for s in [1.0f32, 2.0, 0.5, 2f32.powi(-70), 2f32.powi(70), 3.0, 0.1] {
            let l = -s * v;
            let mut t = cook_torrance_terms::default();
            let status = unsafe {
                cook_torrance_eval_terms(&raw, c_vec(Vec3::Z), c_vec(l), c_vec(v), &mut t)
            };
            assert_eq!(status, S::Ok);
            let reference = r::eval(
                &Material::DEFAULT,
                r::from_f32(Vec3::Z),
                r::from_f32(l),
                r::from_f32(v),
            );
            // Exactly opposite when the f32 product was exact.
            let exact = (0..3).all(|i| f64::from(l[i]) == -f64::from(s) * f64::from(v[i]));
            if exact {
                assert_eq!((t.n_dot_h, t.v_dot_h), (0.0, 0.0), "l = −{s}·{v}: {t:?}");
            } else {
                let e = support::relative_error(t.v_dot_h as f64, reference.v_dot_h, 1e-30);
                assert!(
                    e < 1e-4,
                    "l = −{s}·{v}: v·h {} vs {}",
                    t.v_dot_h,
                    reference.v_dot_h
                );
            }
        }
    }
}

/// `l` and `v` both grazing with `h = n`, the normal along `z` and in random rotated frames:
/// the specular value keeps its accuracy down to cosines of 1e-8, for roughness 1e-4 to 1,
/// against the reference (whose geometry is double-double) at the exact f32 inputs, wherever
/// it is at least 1e-6 of the lobe's peak.
#[test]
fn grazing_mirror_configurations_keep_their_peak() {
    let mut worst: f64 = 0.0;
    let mut rng = Rng::new(0x6A2);
    let mut rotations: Vec<[V; 3]> = vec![[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]];
    for _ in 0..6 {
        let z = rng.unit_vector();
        let a = r::normalize(r::add(rng.unit_vector(), r::scale(z, 0.0)));
        let x = r::normalize(r::cross(a, z));
        rotations.push([x, r::cross(z, x), z]);
    }
    let mut checked = 0;
    for distribution in [Distribution::Beckmann, Distribution::Ggx] {
        for masking in [Masking::VCavity, Masking::Smith] {
            for m in [1e-4f32, 1e-3, 0.01, 0.1, 0.3, 1.0] {
                let material = Material {
                    distribution,
                    masking,
                    roughness: m,
                    diffuse: Vec3::ZERO,
                    ..Material::DEFAULT
                };
                for c in [1e-3f64, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8] {
                    let s = (1.0 - c * c).sqrt();
                    for [x, y, z] in &rotations {
                        let frame = |w: V| {
                            r::add(
                                r::add(r::scale(*x, w[0]), r::scale(*y, w[1])),
                                r::scale(*z, w[2]),
                            )
                        };
                        let (n, l, v) = (
                            frame([0.0, 0.0, 1.0]),
                            frame([-s, 0.0, c]),
                            frame([s, 0.0, c]),
                        );
                        let (n32, l32, v32) = (r::to_f32(n), r::to_f32(l), r::to_f32(v));
                        let got = model::eval(&material, n32, l32, v32);
                        let exact = |w: Vec3| r::from_f32(w);
                        let want = r::eval(&material, exact(n32), exact(l32), exact(v32)).total();
                        // The peak of this lobe: the mirror of the input v about the input n.
                        let (nn, vv) = (r::normalize(exact(n32)), r::normalize(exact(v32)));
                        let mirror = r::add(r::scale(nn, 2.0 * r::dot(nn, vv)), r::scale(vv, -1.0));
                        let peak = r::eval(&material, nn, mirror, vv).total()[0].max(want[0]);
                        if want[0] < 1e-6 * peak {
                            continue;
                        }
                        let e = support::relative_error(got.x as f64, want[0], 1e-6 * peak);
                        worst = worst.max(e);
                        checked += 1;
                        assert!(
                            e <= 1e-5,
                            "{distribution:?} {masking:?} m = {m}, cos = {c}, frame {z:?}: {} vs {} (peak {peak})",
                            got.x,
                            want[0]
                        );
                    }
                }
            }
        }
    }
    assert!(checked > 600, "{checked}");
    eprintln!("grazing mirrors: {checked} configurations, largest relative error {worst:.2e}");
}

/// The lobe a sample reports always had a positive probability of being chosen, for every
/// mixture (probabilities 0 and 1 included) and `u0` at 0, −0, 1 and just below 1.
#[test]
fn a_lobe_of_probability_zero_is_never_chosen() {
    let below_one = 1.0f32.next_down();
    let none = Multiscatter::None;
    let lobe = Multiscatter::Lobe;
    let mixtures = [
        ("diffuse only", Vec3::splat(0.5), Vec3::ZERO, 0.0, none),
        ("specular only", Vec3::ZERO, Vec3::ONE, 0.0, none),
        ("both", Vec3::splat(0.5), Vec3::ONE, 0.0, none),
        ("two lobes", Vec3::splat(0.5), Vec3::ONE, 0.5, none),
        ("second lobe only", Vec3::ZERO, Vec3::ONE, 1.0, none),
        ("black", Vec3::ZERO, Vec3::ZERO, 0.0, none),
        ("three lobes", Vec3::splat(0.5), Vec3::ONE, 0.0, lobe),
        ("multiscatter, no diffuse", Vec3::ZERO, Vec3::ONE, 0.5, lobe),
        (
            "multiscatter diffuse only",
            Vec3::splat(0.5),
            Vec3::ZERO,
            0.0,
            lobe,
        ),
        ("multiscatter black", Vec3::ZERO, Vec3::ZERO, 0.0, lobe),
    ];
    for (name, diffuse, specular, weight2, multiscatter) in mixtures {
        let material = Material {
            diffuse,
            specular,
            weight2,
            multiscatter,
            roughness: 0.8,
            masking: Masking::Smith,
            fresnel: Fresnel::Schlick,
            ..Material::DEFAULT
        };
        for v in [Vec3::Z, Vec3::new(0.5, 0.0, 1.0), Vec3::new(1.0, 0.0, 0.01)] {
            let p = model::sample::lobe_probabilities(&material, v.normalize().z);
            assert!(
                (p.iter().sum::<f32>() - 1.0).abs() < 1e-6 && p.iter().all(|&p| p >= 0.0),
                "{name}: {p:?}"
            );
            // The multiscatter lobe exists exactly for LOBE materials with a specular part.
            assert_eq!(
                p[2] > 0.0,
                multiscatter == lobe && specular != Vec3::ZERO,
                "{name}"
            );
            let (p_d, p_cosine) = (p[0], p[0] + p[2]);
            for u0 in [
                0.0f32,
                -0.0,
                1.0,
                below_one,
                p_d,
                p_d.next_down(),
                p_d.next_up().min(1.0),
                p_cosine,
                p_cosine.next_down(),
                p_cosine.next_up().min(1.0),
            ] {
                for u in [[u0, 0.5, 0.5], [u0, 0.0, 0.0], [u0, 1.0, below_one]] {
                    let s = model::sample(&material, Vec3::Z, v, u);
                    let chosen = p[s.lobe as usize];
                    assert!(
                        chosen > 0.0,
                        "{name}, v = {v}, u = {u:?}: {s:?} (p = {p:?})"
                    );
                    assert!(
                        s.pdf.is_finite() && s.weight.is_finite(),
                        "{name} {u:?}: {s:?}"
                    );
                }
            }
        }
    }
}
