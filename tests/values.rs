//! Every distribution × masking × Fresnel × form, compared with the independent f64 reference
//! at thousands of seeded random configurations, grazing ones included: through the Rust API,
//! through `cook_torrance_eval_terms`, and through each batch entry point.

mod support;

use cook_torrance::ffi::*;
use cook_torrance::model;
use glam::Vec3;
use support::cases::{PEAK_FRACTION, cases};
use support::reference::{self as r, V};
use support::relative_error;
use support::soa;

const TOLERANCE: f64 = 1e-5;

fn check_rgb(what: &str, got: Vec3, want: V, floor: f64, worst: &mut f64) {
    for (c, (&g, &w)) in got.to_array().iter().zip(want.iter()).enumerate() {
        let e = relative_error(g as f64, w, floor);
        *worst = worst.max(e);
        assert!(
            e <= TOLERANCE,
            "{what}[{c}] = {g:e}, reference {w:e} (relative error {e:e})"
        );
    }
}

#[test]
fn eval_matches_the_reference_for_every_combination() {
    let mut worst = [0.0f64; 3];
    let cases = cases(0xC00C_7022, 120);
    for (i, c) in cases.iter().enumerate() {
        let got = model::eval(&c.m, c.n, c.l, c.v);
        let floor = (PEAK_FRACTION * c.peak).max(f64::MIN_POSITIVE);
        let what = format!("case {i} {:?}", c.m);
        check_rgb(
            &what,
            got,
            c.reference.total(),
            floor,
            &mut worst[c.m.form as usize],
        );
    }
    eprintln!(
        "{} cases; max relative error: physical {:.2e}, tog1982 {:.2e}, lecture {:.2e}",
        cases.len(),
        worst[0],
        worst[1],
        worst[2]
    );
}

#[test]
fn eval_terms_through_the_c_abi_match_the_reference() {
    for (i, c) in cases(0x7E2A5, 40).iter().enumerate() {
        let raw: cook_torrance_material = (&c.m).into();
        let mut t = cook_torrance_terms::default();
        let status =
            unsafe { cook_torrance_eval_terms(&raw, c.n.into(), c.l.into(), c.v.into(), &mut t) };
        assert_eq!(status, cook_torrance_status::Ok);
        let want = &c.reference;
        let what = format!("case {i} {:?}", c.m);
        let close = |name: &str, got: f32, want: f64, floor: f64| {
            let e = relative_error(got as f64, want, floor);
            assert!(
                e <= TOLERANCE,
                "{what}: {name} = {got:e}, reference {want:e}"
            );
        };
        close("n_dot_l", t.n_dot_l, want.n_dot_l, 1e-7);
        close("n_dot_v", t.n_dot_v, want.n_dot_v, 1e-7);
        if want.n_dot_l <= 0.0 || want.n_dot_v <= 0.0 {
            assert_eq!((t.d, t.g), (0.0, 0.0), "{what}: below the horizon");
            continue;
        }
        close("n_dot_h", t.n_dot_h, want.n_dot_h, 1e-7);
        close("v_dot_h", t.v_dot_h, want.v_dot_h, 1e-7);
        let peak_d = r::d(
            c.m.distribution,
            c.m.roughness.min(c.m.roughness2) as f64,
            1.0,
            0.0,
        );
        let d_floor = PEAK_FRACTION * peak_d * std::f64::consts::PI;
        close("d", t.d, want.d, d_floor);
        if want.d >= d_floor {
            // The D-weighted mean G of two lobes is 0/0-like where both D vanish.
            close("g", t.g, want.g, 1e-6);
        }
        let mut worst = 0.0;
        check_rgb(&format!("{what} f"), t.f.into(), want.f, 1e-6, &mut worst);
        let floor = PEAK_FRACTION * c.peak;
        check_rgb(
            &format!("{what} specular"),
            t.specular.into(),
            want.specular,
            floor,
            &mut worst,
        );
        check_rgb(
            &format!("{what} diffuse"),
            t.diffuse.into(),
            want.diffuse,
            floor,
            &mut worst,
        );
    }
}

#[test]
fn batch_entry_points_match_the_reference_and_each_other() {
    let cases = cases(0xBA7C4, 12);
    let materials: Vec<cook_torrance_material> = cases.iter().map(|c| (&c.m).into()).collect();
    let ids: Vec<u32> = (0..cases.len() as u32).collect();
    let n: Vec<cook_torrance_vec3> = cases.iter().map(|c| c.n.into()).collect();
    let l: Vec<cook_torrance_vec3> = cases.iter().map(|c| c.l.into()).collect();
    let v: Vec<cook_torrance_vec3> = cases.iter().map(|c| c.v.into()).collect();
    let single: Vec<cook_torrance_rgb> = cases
        .iter()
        .zip(&materials)
        .map(|(c, m)| {
            let mut out = cook_torrance_rgb::default();
            let s = unsafe { cook_torrance_eval(m, c.n.into(), c.l.into(), c.v.into(), &mut out) };
            assert_eq!(s, cook_torrance_status::Ok);
            out
        })
        .collect();
    let count = cases.len();

    let mut indexed = vec![cook_torrance_rgb::default(); count];
    let s = unsafe {
        cook_torrance_eval_batch_indexed(
            materials.as_ptr(),
            count,
            ids.as_ptr(),
            n.as_ptr(),
            l.as_ptr(),
            v.as_ptr(),
            indexed.as_mut_ptr(),
            count,
        )
    };
    assert_eq!(s, cook_torrance_status::Ok);
    // Each path within the bound of the reference (the per-call functions and the batch
    // kernels may differ in the last bits: the kernels fuse multiply–adds).
    for (i, c) in cases.iter().enumerate() {
        let floor = c.floor();
        let mut worst = 0.0;
        check_rgb(
            &format!("per call {i}"),
            single[i].into(),
            c.reference.total(),
            floor,
            &mut worst,
        );
        check_rgb(
            &format!("indexed {i}"),
            indexed[i].into(),
            c.reference.total(),
            floor,
            &mut worst,
        );
    }

    // One material per AoS / SoA batch: group the cases by material.
    for (i, m) in materials.iter().enumerate() {
        let mut aos = vec![cook_torrance_rgb::default(); count];
        let s = unsafe {
            cook_torrance_eval_batch(
                m,
                n.as_ptr(),
                l.as_ptr(),
                v.as_ptr(),
                aos.as_mut_ptr(),
                count,
            )
        };
        assert_eq!(s, cook_torrance_status::Ok);
        let mut soa_out = [
            vec![0.0f32; count],
            vec![0.0f32; count],
            vec![0.0f32; count],
        ];
        let (ns, ls, vs) = (soa::split(&n), soa::split(&l), soa::split(&v));
        let out = soa::outputs(&mut soa_out);
        let s = unsafe {
            cook_torrance_eval_batch_soa(
                m,
                soa::view(&ns),
                soa::view(&ls),
                soa::view(&vs),
                out,
                count,
            )
        };
        assert_eq!(s, cook_torrance_status::Ok);
        // The indexed batch ran the same kernel on element i.
        assert_eq!(aos[i], indexed[i], "AoS element {i}, material {i}");
        for j in 0..count {
            assert_eq!(
                [soa_out[0][j], soa_out[1][j], soa_out[2][j]],
                [aos[j].r, aos[j].g, aos[j].b],
                "SoA element {j}"
            );
        }
        // Every element within the bound of the reference, for a few of the materials.
        if i % 16 == 0 {
            let model = cases[i].m;
            for j in 0..count {
                let (nj, lj, vj) = (cases[j].n, cases[j].l, cases[j].v);
                support::cases::assert_near_reference(
                    "AoS",
                    &model,
                    nj,
                    lj,
                    vj,
                    aos[j].into(),
                    TOLERANCE,
                );
            }
        }
    }
}

#[test]
fn rust_batches_match_the_reference() {
    use cook_torrance::batch;
    let cases = cases(0x5EED, 4);
    let m = cases[7].m;
    let n: Vec<Vec3> = cases.iter().map(|c| c.n).collect();
    let l: Vec<Vec3> = cases.iter().map(|c| c.l).collect();
    let v: Vec<Vec3> = cases.iter().map(|c| c.v).collect();
    let mut out = vec![Vec3::ZERO; cases.len()];
    batch::eval_aos(&m, &n, &l, &v, &mut out).expect("valid batch");
    for i in 0..cases.len() {
        support::cases::assert_near_reference("eval_aos", &m, n[i], l[i], v[i], out[i], TOLERANCE);
    }
}
