//! Identities that no tuning can satisfy by accident: Fresnel limits, the normalization of
//! every distribution, the factors between the forms, reciprocity, white-furnace energy, and
//! published reference values.

mod support;

use cook_torrance::model::fresnel::{conductor, dielectric, reflectance_at_normal, schlick};
use cook_torrance::model::{self, Distribution, Form, Fresnel, Masking, Material};
use glam::Vec3;
use std::f64::consts::PI;
use support::reference as r;
use support::relative_error;
use support::rng::Rng;

#[test]
fn fresnel_at_normal_incidence_is_the_f0_formula() {
    for eta in [1.0001f32, 1.1, 1.333, 1.5, 2.42, 4.0] {
        let want = ((eta as f64 - 1.0) / (eta as f64 + 1.0)).powi(2);
        assert!(
            relative_error(dielectric(1.0, 0.0, eta) as f64, want, 1e-12) < 1e-5,
            "dielectric eta {eta}"
        );
    }
    for (eta, k) in [
        (0.4211f32, 2.3459f32),
        (0.1451, 3.19),
        (0.9652, 6.3995),
        (2.9497, 2.9318),
        (1.5, 0.0),
    ] {
        let want = r::f0(eta as f64, k as f64);
        assert!(
            relative_error(conductor(1.0, eta, k) as f64, want, 1e-12) < 1e-5,
            "conductor {eta} {k}"
        );
        assert!(relative_error(reflectance_at_normal(eta, k) as f64, want, 1e-12) < 1e-6);
        assert_eq!(
            schlick(1.0, reflectance_at_normal(eta, k)),
            reflectance_at_normal(eta, k)
        );
    }
}

#[test]
fn fresnel_at_grazing_incidence_is_one() {
    for eta in [1.01f32, 1.333, 1.5, 2.42] {
        assert!(
            (dielectric(0.0, 0.0, eta) - 1.0).abs() < 1e-6,
            "dielectric {eta}"
        );
        assert_eq!(schlick(0.0, reflectance_at_normal(eta, 0.0)), 1.0);
    }
    for (eta, k) in [
        (0.4211f32, 2.3459f32),
        (0.1451, 3.19),
        (2.9497, 2.9318),
        (1.5, 0.0),
    ] {
        assert!(
            (conductor(0.0, eta, k) - 1.0).abs() < 1e-4,
            "conductor {eta} {k}"
        );
    }
}

/// η = 1 (k = 0) is no interface: F = 0 at every angle, down to the smallest cosines, where
/// the intermediate squares underflow (a fuzzed case once gave 0/0 there); and near it the
/// dielectric and conductor terms stay finite and in [0, 1].
#[test]
fn fresnel_of_no_interface_is_zero_at_every_angle() {
    let cosines = [1e-45f32, 1e-38, 1e-30, 1e-19, 7.45e-9, 1e-6, 1e-3, 0.5, 1.0];
    for c in cosines {
        assert_eq!(dielectric(c, 0.0, 1.0), 0.0, "dielectric c = {c}");
        assert!(conductor(c, 1.0, 0.0) < 1e-10, "conductor c = {c}");
        for (eta, k) in [
            (1.0f32 + 1e-7, 0.0f32),
            (1.0 - 1e-7, 0.0),
            (1.0, 1e-7),
            (1e-3, 0.0),
        ] {
            for f in [dielectric(c, 0.0, eta), conductor(c, eta, k)] {
                assert!(
                    (0.0..=1.0).contains(&f),
                    "F = {f} at c = {c}, eta {eta}, k {k}"
                );
            }
        }
    }
}

#[test]
fn fresnel_matches_the_published_tables() {
    // microfacet-theory.md §1.5, computed in double precision from the exact formulas.
    let deg = [0.0f64, 30.0, 45.0, 60.0, 75.0, 85.0, 89.0];
    let dielectric_rows: [(f32, [f64; 7]); 3] = [
        (
            1.333,
            [
                0.02037, 0.02144, 0.02790, 0.05969, 0.21238, 0.58352, 0.89628,
            ],
        ),
        (
            1.5,
            [
                0.04000, 0.04152, 0.05024, 0.08919, 0.25306, 0.61280, 0.90418,
            ],
        ),
        (
            2.42,
            [
                0.17239, 0.17388, 0.18152, 0.21160, 0.33063, 0.62162, 0.89969,
            ],
        ),
    ];
    for (eta, row) in dielectric_rows {
        for (a, want) in deg.iter().zip(row) {
            let c = a.to_radians().cos() as f32;
            let got = Fresnel::Dielectric.eval(c, Vec3::splat(eta), Vec3::ZERO).x as f64;
            assert!(
                (got - want).abs() < 6e-6,
                "eta {eta} at {a}°: {got} vs {want}"
            );
        }
    }
    let deg = [0.0f64, 60.0, 75.0, 82.0, 85.0, 89.0];
    let conductor_rows: [(f32, f32, [f64; 6]); 4] = [
        (
            0.4211,
            2.3459,
            [0.7761, 0.7803, 0.8226, 0.8820, 0.9201, 0.9826],
        ),
        (
            0.1451,
            3.1900,
            [0.9495, 0.9452, 0.9479, 0.9622, 0.9739, 0.9943],
        ),
        (
            0.9652,
            6.3995,
            [0.9139, 0.8988, 0.8699, 0.8623, 0.8813, 0.9667],
        ),
        (
            2.9497,
            2.9318,
            [0.5124, 0.4974, 0.5006, 0.5688, 0.6536, 0.8990],
        ),
    ];
    for (eta, k, row) in conductor_rows {
        for (a, want) in deg.iter().zip(row) {
            let got = conductor(a.to_radians().cos() as f32, eta, k) as f64;
            assert!(
                (got - want).abs() < 6e-5,
                "({eta}, {k}) at {a}°: {got} vs {want}"
            );
        }
    }
}

#[test]
fn distributions_match_the_published_values() {
    // (α, θ in degrees, D_GGX, D_Beckmann), microfacet-theory.md §1.5.
    let rows = [
        (0.1f32, 0.0f64, 31.831, 31.831),
        (0.1, 30.0, 0.048006, 1.88906e-13),
        (0.5, 0.0, 1.27324, 1.27324),
        (0.5, 30.0, 0.415752, 0.596662),
        (0.5, 60.0, 0.120543, 0.000125169),
        (0.5, 80.0, 0.0833027, 1.87334e-53),
    ];
    for (m, deg, ggx, beckmann) in rows {
        let t = deg.to_radians();
        let (c, s2) = (t.cos() as f32, t.sin().powi(2) as f32);
        let got = Distribution::Ggx.d(m * m, c, s2) as f64;
        assert!(
            relative_error(got, ggx, 1e-30) < 2e-5,
            "GGX {m} {deg}: {got}"
        );
        let got = Distribution::Beckmann.d(m * m, c, s2) as f64;
        if beckmann > 1e-30 {
            assert!(
                relative_error(got, beckmann, 1e-30) < 2e-5,
                "Beckmann {m} {deg}: {got}"
            );
        } else {
            assert_eq!(got, 0.0, "below f32's range");
        }
    }
    // Mitsuba's regression values for Beckmann, α = 0.1.
    let d = |t: f64| Distribution::Beckmann.d(0.01, t.cos() as f32, t.sin().powi(2) as f32) as f64;
    assert!(relative_error(d(0.0), 31.830_987_9, 0.0) < 1e-6);
    assert!(relative_error(d(0.1), 11.867_091_18, 0.0) < 1e-5);
    // GGX with α = 1 is uniform: 1/π everywhere.
    for deg in [0.0f64, 20.0, 45.0, 70.0, 89.0] {
        let t = deg.to_radians();
        let got = Distribution::Ggx.d(1.0, t.cos() as f32, t.sin().powi(2) as f32) as f64;
        assert!(relative_error(got, 1.0 / PI, 0.0) < 1e-6);
    }
}

#[test]
fn smith_g1_matches_the_published_values() {
    // G1 = 1/(1 + Λ): (α, θ in degrees, GGX, Beckmann exact).
    let rows = [
        (0.1f32, 30.0f64, 0.999168, 1.000000),
        (0.1, 80.0, 0.930395, 0.999181),
        (0.5, 30.0, 0.979992, 1.000000),
        (0.5, 60.0, 0.861002, 0.987009),
        (0.5, 80.0, 0.499151, 0.715620),
    ];
    for (m, deg, ggx, beckmann) in rows {
        let t = deg.to_radians();
        let (c, s2) = (t.cos() as f32, t.sin().powi(2) as f32);
        let g1 = |d: Distribution| 1.0 / (1.0 + d.lambda(m * m, c, s2) as f64);
        assert!((g1(Distribution::Ggx) - ggx).abs() < 2e-6, "GGX {m} {deg}");
        assert!(
            (g1(Distribution::Beckmann) - beckmann).abs() < 2e-6,
            "Beckmann {m} {deg}"
        );
    }
}

/// `∫ D_n (n·h) dω_h` by composite Simpson in θ.
fn normalization(d: Distribution, m: f32) -> f64 {
    let steps = 40_000;
    let h = (PI / 2.0) / steps as f64;
    let f = |t: f64| {
        if t >= PI / 2.0 {
            return 0.0;
        }
        d.d(m * m, t.cos() as f32, t.sin().powi(2) as f32) as f64 * t.cos() * t.sin()
    };
    let mut sum = f(0.0) + f(PI / 2.0);
    for i in 1..steps {
        sum += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    2.0 * PI * sum * h / 3.0
}

#[test]
fn every_distribution_is_area_normalized() {
    for d in [
        Distribution::Beckmann,
        Distribution::Ggx,
        Distribution::BlinnPhong,
    ] {
        for m in [0.05f32, 0.1, 0.3, 0.6, 1.0] {
            let integral = normalization(d, m);
            assert!(
                (integral - 1.0).abs() < 2e-4,
                "{d:?} m = {m}: ∫ D cos = {integral}"
            );
        }
    }
}

/// Random reflecting configurations: (n, l, v) with n = z.
fn configurations(seed: u64, count: usize) -> Vec<(Vec3, Vec3, Vec3)> {
    let mut rng = Rng::new(seed);
    let above = |rng: &mut Rng| loop {
        let w = rng.unit_vector();
        if w[2] > 1e-3 {
            break r::to_f32(w);
        }
    };
    (0..count)
        .map(|_| (Vec3::Z, above(&mut rng), above(&mut rng)))
        .collect()
}

fn every_material() -> Vec<Material> {
    use support::combinations::{DISTRIBUTIONS, FRESNELS, MASKINGS};
    let mut out = Vec::new();
    for distribution in DISTRIBUTIONS {
        for masking in MASKINGS {
            for fresnel in FRESNELS {
                for (roughness, weight2) in [(0.1, 0.0), (0.4, 0.0), (0.2, 0.4)] {
                    out.push(Material {
                        distribution,
                        masking,
                        fresnel,
                        roughness,
                        roughness2: 0.7,
                        weight2,
                        eta: Vec3::new(0.4, 1.5, 2.4),
                        k: Vec3::new(2.3, 0.0, 1.0),
                        diffuse: Vec3::new(0.2, 0.5, 0.8),
                        ..Material::DEFAULT
                    });
                }
            }
        }
    }
    out
}

#[test]
fn lecture_is_pi_times_physical_and_tog1982_specular_is_four_times() {
    for m in every_material() {
        for (n, l, v) in configurations(7, 200) {
            let physical = model::eval_terms(&m, n, l, v);
            let lecture = model::eval_terms(
                &Material {
                    form: Form::Lecture,
                    ..m
                },
                n,
                l,
                v,
            );
            let tog = model::eval_terms(
                &Material {
                    form: Form::Tog1982,
                    ..m
                },
                n,
                l,
                v,
            );
            for c in 0..3 {
                let p = physical.total()[c] as f64;
                assert!(relative_error(lecture.total()[c] as f64, PI * p, 1e-30) < 1e-6);
                let ps = physical.specular[c] as f64;
                assert!(relative_error(tog.specular[c] as f64, 4.0 * ps, 1e-30) < 1e-6);
                assert_eq!(tog.diffuse[c], physical.diffuse[c], "same Lambertian term");
            }
            assert!(relative_error(lecture.d as f64, PI / 4.0 * physical.d as f64, 1e-30) < 1e-6);
            assert!(relative_error(tog.d as f64, PI * physical.d as f64, 1e-30) < 1e-6);
        }
    }
}

#[test]
fn physical_form_is_reciprocal() {
    for m in every_material() {
        for (n, l, v) in configurations(11, 200) {
            let forward = model::eval(&m, n, l, v) / n.dot(l.normalize());
            let backward = model::eval(&m, n, v, l) / n.dot(v.normalize());
            for c in 0..3 {
                let e = relative_error(forward[c] as f64, backward[c] as f64, 1e-30);
                assert!(e < 1e-5, "{m:?} l {l} v {v}: {forward} vs {backward}");
            }
        }
    }
}

/// Directional albedo `E(μ_o) = ∫ eval(l) dω_l` of a specular-only material, by a 600×600
/// midpoint rule over half vectors distributed as a Beckmann or GGX lobe of width `m` (the
/// change of variables `dω_l = 4 (v·h) dω_h`).
fn albedo(m: &Material, mu: f64) -> f64 {
    let v = [(1.0 - mu * mu).sqrt(), 0.0, mu];
    let q = 600;
    let width = (m.roughness as f64).max(0.02);
    let ggx = matches!(m.distribution, Distribution::Ggx);
    let mut sum = 0.0;
    for i in 0..q {
        let xi = (i as f64 + 0.5) / q as f64;
        let tan2 = if ggx {
            width * width * xi / (1.0 - xi)
        } else {
            -width * width * (1.0 - xi).ln()
        };
        let cos_h = 1.0 / (1.0 + tan2).sqrt();
        let sin_h = (1.0 - cos_h * cos_h).sqrt();
        let dist = if ggx {
            Distribution::Ggx
        } else {
            Distribution::Beckmann
        };
        let pdf = r::d(dist, width, cos_h, sin_h) * cos_h;
        for j in 0..q {
            let phi = 2.0 * PI * (j as f64 + 0.5) / q as f64;
            let h = [sin_h * phi.cos(), sin_h * phi.sin(), cos_h];
            let vh = r::dot(v, h);
            let l = r::add(r::scale(h, 2.0 * vh), r::scale(v, -1.0));
            if l[2] <= 0.0 || vh <= 0.0 {
                continue;
            }
            let f = model::eval(m, Vec3::Z, r::to_f32(l), r::to_f32(v)).x as f64;
            sum += f * 4.0 * vh / pdf;
        }
    }
    sum / (q * q) as f64
}

fn furnace(distribution: Distribution, masking: Masking, roughness: f32) -> Material {
    Material {
        distribution,
        masking,
        fresnel: Fresnel::One,
        roughness,
        diffuse: Vec3::ZERO,
        ..Material::DEFAULT
    }
}

#[test]
fn ggx_smith_albedo_at_alpha_one_and_normal_incidence_is_one_minus_ln_2() {
    let e = albedo(&furnace(Distribution::Ggx, Masking::Smith, 1.0), 1.0);
    assert!(
        (e - (1.0 - 2f64.ln())).abs() < 2e-4,
        "E = {e}, 1 − ln 2 = {}",
        1.0 - 2f64.ln()
    );
}

#[test]
fn white_furnace_albedo_matches_the_table_and_never_exceeds_one() {
    // microfacet-theory.md §1.5 (quadrature error ≲ 1e-3).
    let table = [
        (
            Distribution::Ggx,
            Masking::Smith,
            0.1,
            [0.9884, 0.9690, 0.9053],
        ),
        (
            Distribution::Ggx,
            Masking::Smith,
            0.5,
            [0.6878, 0.6983, 0.7898],
        ),
        (
            Distribution::Ggx,
            Masking::Smith,
            1.0,
            [0.3069, 0.4507, 0.6417],
        ),
        (
            Distribution::Ggx,
            Masking::VCavity,
            0.5,
            [0.6992, 0.8147, 0.9205],
        ),
        (
            Distribution::Beckmann,
            Masking::Smith,
            0.5,
            [0.9430, 0.8694, 0.9209],
        ),
        (
            Distribution::Beckmann,
            Masking::Smith,
            1.0,
            [0.4616, 0.7666, 0.9074],
        ),
        (
            Distribution::Beckmann,
            Masking::VCavity,
            0.5,
            [0.8924, 0.8869, 0.9486],
        ),
        (
            Distribution::Beckmann,
            Masking::VCavity,
            1.0,
            [0.4534, 0.7917, 0.9287],
        ),
    ];
    for (d, g, m, row) in table {
        for (mu, want) in [1.0, 0.5, 0.2].into_iter().zip(row) {
            let e = albedo(&furnace(d, g, m), mu);
            assert!(
                (e - want).abs() < 2.5e-3,
                "{d:?} {g:?} m {m} μ {mu}: E = {e}, table {want}"
            );
        }
    }
    // Blinn–Phong borrows Beckmann's Λ (the contract), which is only accurate while the two
    // distributions match, m ≲ 0.3: at grazing view and m = 0.5, E reaches 1.07 (README).
    let sweep = [
        (Distribution::Beckmann, &[0.05f32, 0.3, 0.7, 1.0][..]),
        (Distribution::Ggx, &[0.05, 0.3, 0.7, 1.0][..]),
        (Distribution::BlinnPhong, &[0.05, 0.2, 0.3][..]),
    ];
    for (d, roughnesses) in sweep {
        for &m in roughnesses {
            for mu in [0.9, 0.3, 0.05] {
                let e = albedo(&furnace(d, Masking::Smith, m), mu);
                assert!(e <= 1.0 + 1e-3, "{d:?} m {m} μ {mu}: E = {e} > 1");
            }
        }
    }
    // The factor-4 trap of the TOG printing: the same material reflects ~4× in that form.
    let physical = albedo(&furnace(Distribution::Beckmann, Masking::VCavity, 0.1), 1.0);
    let tog = albedo(
        &Material {
            form: Form::Tog1982,
            ..furnace(Distribution::Beckmann, Masking::VCavity, 0.1)
        },
        1.0,
    );
    assert!(
        (tog / physical - 4.0).abs() < 1e-4 && (physical - 1.0).abs() < 2e-3,
        "{physical} {tog}"
    );
}
