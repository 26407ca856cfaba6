//! A C program that calls every function of the header, linked once against the static and
//! once against the shared library; every line it prints is checked against the Rust side.

mod support;

use cook_torrance::model::{self, Material};
use glam::Vec3;
use std::process::Command;
use support::c::{self, Link};

fn numbers(line: &str) -> Vec<f32> {
    line.split_whitespace()
        .skip(1)
        .map(|x| x.parse().expect("number"))
        .collect()
}

fn rgb(v: Vec3) -> Vec<f32> {
    v.to_array().to_vec()
}

fn check_output(stdout: &str) {
    let lines: Vec<&str> = stdout.lines().collect();
    let key = |k: &str| -> Vec<&str> {
        lines
            .iter()
            .filter(|l| l.split_whitespace().next() == Some(k))
            .copied()
            .collect()
    };
    let first = |k: &str| {
        *key(k)
            .first()
            .unwrap_or_else(|| panic!("no {k} line in:\n{stdout}"))
    };

    assert_eq!(first("abi"), "abi 2 2");
    let version = env!("CARGO_PKG_VERSION");
    assert_eq!(first("version"), format!("version {version} {version}"));
    assert_eq!(
        first("status_str"),
        "status_str invalid material|unknown status"
    );
    let isa = cook_torrance::batch::kernel::active().name();
    assert_eq!(first("isa"), format!("isa {isa}"));

    let gold = Material::preset("gold").unwrap();
    let plastic = Material::DEFAULT;
    assert_eq!(numbers(first("gold_eta")), rgb(gold.eta));
    let (n, l, v) = (Vec3::Z, Vec3::new(0.4, 0.1, 1.0), Vec3::new(-0.3, 0.0, 1.0));
    assert_eq!(
        numbers(first("eval_gold")),
        rgb(model::eval(&gold, n, l, v))
    );

    let t = model::eval_terms(&plastic, n, l, v);
    assert_eq!(
        numbers(first("terms")),
        vec![t.n_dot_l, t.n_dot_v, t.n_dot_h, t.v_dot_h, t.d, t.g]
    );
    assert_eq!(numbers(first("terms_f")), rgb(t.f));
    assert_eq!(numbers(first("terms_specular")), rgb(t.specular));
    assert_eq!(numbers(first("terms_diffuse")), rgb(t.diffuse));

    let li = |i: usize| Vec3::new(0.1 * i as f32, 0.2, 1.0);
    let batch: Vec<_> = key("batch").into_iter().map(numbers).collect();
    let soa: Vec<_> = key("soa").into_iter().map(numbers).collect();
    let indexed: Vec<_> = key("indexed").into_iter().map(numbers).collect();
    assert_eq!((batch.len(), soa.len(), indexed.len()), (4, 4, 4));
    // What the batch kernels give (they fuse multiply–adds, the per-call functions do not).
    let kernel = |m: &Material, l: Vec3| {
        let mut out = [Vec3::ZERO];
        cook_torrance::batch::eval_aos(m, &[n], &[l], &[v], &mut out).expect("valid");
        rgb(out[0])
    };
    for i in 0..4 {
        let want = kernel(&gold, li(i));
        assert_eq!(batch[i], want, "batch {i}");
        assert_eq!(soa[i], want, "soa {i}");
        let m = if i % 2 == 0 { &gold } else { &plastic };
        assert_eq!(indexed[i], kernel(m, li(i)), "indexed {i}");
    }

    let message = "cook_torrance_eval: m->roughness = -1 must be > 0";
    assert_eq!(first("error"), format!("error {} {message}", message.len()));
    assert_eq!(
        first("error_null"),
        "error_null cook_torrance_eval: m is NULL"
    );
    let s = model::sample(&gold, n, v, [0.5, 0.25, 0.75]);
    let sample = numbers(first("sample"));
    assert_eq!(sample[..4], [s.l.x, s.l.y, s.l.z, s.pdf]);
    assert!(
        (sample[4] - s.pdf).abs() <= 1e-4 * s.pdf,
        "pdf of the sample"
    );
    assert_eq!(sample[5], s.lobe as u32 as f32);
    let b0 = model::sample(&gold, n, v, [0.5, 0.25, 0.75]).pdf;
    let b1 = model::sample(&gold, n, v, [0.9, 0.1, 0.2]).pdf;
    // The samples of the vector kernels, to their rounding.
    let batch = numbers(first("sample_batch"));
    assert_eq!(batch.len(), 2);
    for (got, want) in batch.iter().zip([b0, b1]) {
        assert!((got - want).abs() <= 1e-4 * want.abs(), "{got} vs {want}");
    }
    // ABI 2: the tangent functions and the shading points of two hit records.
    let brushed = Material {
        roughness_y: 0.05,
        ..gold
    };
    let t = Vec3::new(1.0, 0.2, 0.3);
    assert_eq!(
        numbers(first("eval_tangent")),
        rgb(model::eval_tangent(&brushed, n, t, l, v))
    );
    let s = model::sample_tangent(&brushed, n, t, v, [0.9, 0.3, 0.6]);
    assert_eq!(
        numbers(first("tangent")),
        vec![
            model::pdf_tangent(&brushed, n, t, l, v),
            s.l.x,
            s.l.y,
            s.pdf
        ]
    );
    let records = [
        (
            Vec3::new(0.4, 0.1, 1.0),
            Vec3::new(-0.3, 0.0, 1.0),
            0.2,
            0.6,
            &brushed,
            [0.5, 0.25, 0.75],
        ),
        (
            Vec3::new(0.1, 0.3, 1.0),
            Vec3::new(-0.3, 0.1, 1.0),
            0.5,
            0.1,
            &plastic,
            [0.9, 0.1, 0.2],
        ),
    ];
    let hits: Vec<_> = key("hits").into_iter().map(numbers).collect();
    let (mut pdfs, mut samples) = (vec![], vec![]);
    for (k, (l, v, roughness, roughness_y, m, u)) in records.into_iter().enumerate() {
        let m = Material {
            roughness,
            roughness_y,
            ..*m
        };
        let want = model::eval_tangent(&m, n, t, l, v);
        for c in 0..3 {
            let (got, want) = (hits[k][c], want[c]);
            assert!(
                (got - want).abs() <= 1e-5 * want.abs() + 1e-30,
                "hits {k}: {got} vs {want}"
            );
        }
        pdfs.push(model::pdf_tangent(&m, n, t, l, v));
        samples.push(model::sample_tangent(&m, n, t, v, u).pdf);
    }
    assert_eq!(numbers(first("pdf_hits")), pdfs);
    // The samples of the vector kernels, to their rounding.
    let sampled = numbers(first("sample_hits"));
    assert_eq!(sampled.len(), samples.len());
    for (got, want) in sampled.iter().zip(&samples) {
        assert!((got - want).abs() <= 1e-4 * want.abs(), "{got} vs {want}");
    }
    assert!(
        first("error_hits").starts_with("error_hits cook_torrance_eval_hits: hits->t[0]"),
        "{}",
        first("error_hits")
    );
    let f0 = gold
        .eta
        .to_array()
        .into_iter()
        .zip(gold.k.to_array())
        .map(|(n, k)| support::reference::f0(n as f64, k as f64));
    for (got, want) in numbers(first("fresnel_gold_normal")).iter().zip(f0) {
        assert!(
            (*got as f64 - want).abs() < 1e-6 * want,
            "F(0) of gold {got} vs {want}"
        );
    }
    assert_eq!(*lines.last().unwrap(), "done");
}

fn build_and_check(link: Link) {
    let dir = c::scratch(&format!("client-{link:?}"));
    let src = c::manifest_dir().join("tests/c/client.c");
    let exe = c::build(&src, &dir, "client", link, &[]);
    check_output(&c::run_ok(Command::new(exe).current_dir(&dir)));
    let written = image::open(dir.join("client.exr"))
        .expect("client.exr")
        .to_rgb32f();
    assert_eq!(written.as_raw(), &[0.18, 0.5, 1.0, 0.0, 0.25, 2.0]);
    assert!(!dir.join("client.bmp").exists());
}

#[test]
fn c_client_linked_statically() {
    build_and_check(Link::Static);
}

#[test]
fn c_client_linked_dynamically() {
    build_and_check(Link::Shared);
}

#[test]
fn c_client_compiles_as_cxx() {
    let dir = c::scratch("client-cxx");
    let src = c::manifest_dir().join("tests/c/client.c");
    let exe = dir.join("client");
    c::run_ok(
        Command::new("c++")
            .args(["-x", "c++", "-std=c++11"])
            .args(c::STRICT)
            .arg("-I")
            .arg(c::include_dir())
            .arg(&src)
            .arg("-x")
            .arg("none")
            .arg(c::static_lib())
            .args(c::static_deps())
            .arg("-o")
            .arg(&exe),
    );
    check_output(&c::run_ok(Command::new(exe).current_dir(&dir)));
}
