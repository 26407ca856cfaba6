//! Bad input never crashes and never corrupts: every case gets its status code and a
//! last-error message naming the function and the argument, and outputs are left alone.

mod support;

use support::ffi::{expect, last_error};
use support::soa;

use cook_torrance::ffi::*;
use cook_torrance::model::{self, Material};
use cook_torrance_status as S;
use glam::Vec3;
use std::ffi::{CStr, c_char};
use std::ptr::{null, null_mut};

fn default_material() -> cook_torrance_material {
    (&Material::DEFAULT).into()
}

const N: cook_torrance_vec3 = cook_torrance_vec3 {
    x: 0.0,
    y: 0.0,
    z: 1.0,
};
const L: cook_torrance_vec3 = cook_torrance_vec3 {
    x: 0.3,
    y: 0.1,
    z: 1.0,
};
const V: cook_torrance_vec3 = cook_torrance_vec3 {
    x: -0.2,
    y: 0.0,
    z: 1.0,
};
const SENTINEL: cook_torrance_rgb = cook_torrance_rgb {
    r: -7.0,
    g: -7.0,
    b: -7.0,
};

fn vec3(x: f32, y: f32, z: f32) -> cook_torrance_vec3 {
    cook_torrance_vec3 { x, y, z }
}

#[test]
fn null_pointers_of_the_single_functions() {
    let m = default_material();
    let mut out = SENTINEL;
    let mut terms = cook_torrance_terms::default();
    let mut mat = default_material();
    unsafe {
        expect(
            cook_torrance_material_default(null_mut()),
            S::NullPointer,
            "cook_torrance_material_default",
            &["out"],
        );
        expect(
            cook_torrance_material_preset(null(), &mut mat),
            S::NullPointer,
            "cook_torrance_material_preset",
            &["name"],
        );
        expect(
            cook_torrance_material_preset(c"gold".as_ptr(), null_mut()),
            S::NullPointer,
            "cook_torrance_material_preset",
            &["out"],
        );
        expect(
            cook_torrance_material_validate(null()),
            S::NullPointer,
            "cook_torrance_material_validate",
            &["m"],
        );
        expect(
            cook_torrance_eval(null(), N, L, V, &mut out),
            S::NullPointer,
            "cook_torrance_eval",
            &["m"],
        );
        expect(
            cook_torrance_eval(&m, N, L, V, null_mut()),
            S::NullPointer,
            "cook_torrance_eval",
            &["out"],
        );
        expect(
            cook_torrance_eval_terms(null(), N, L, V, &mut terms),
            S::NullPointer,
            "cook_torrance_eval_terms",
            &["m"],
        );
        expect(
            cook_torrance_eval_terms(&m, N, L, V, null_mut()),
            S::NullPointer,
            "cook_torrance_eval_terms",
            &["out"],
        );
    }
    assert_eq!(out, SENTINEL);
    assert_eq!(terms, cook_torrance_terms::default());
}

#[test]
fn null_pointers_of_the_batches() {
    let m = default_material();
    let (n, l, v) = ([N; 4], [L; 4], [V; 4]);
    let mut out = [SENTINEL; 4];
    let (np, lp, vp, op) = (n.as_ptr(), l.as_ptr(), v.as_ptr(), out.as_mut_ptr());
    unsafe {
        let f = "cook_torrance_eval_batch";
        expect(
            cook_torrance_eval_batch(null(), np, lp, vp, op, 4),
            S::NullPointer,
            f,
            &["m is NULL"],
        );
        expect(
            cook_torrance_eval_batch(&m, null(), lp, vp, op, 4),
            S::NullPointer,
            f,
            &["n is NULL"],
        );
        expect(
            cook_torrance_eval_batch(&m, np, null(), vp, op, 4),
            S::NullPointer,
            f,
            &["l is NULL"],
        );
        expect(
            cook_torrance_eval_batch(&m, np, lp, null(), op, 4),
            S::NullPointer,
            f,
            &["v is NULL"],
        );
        expect(
            cook_torrance_eval_batch(&m, np, lp, vp, null_mut(), 4),
            S::NullPointer,
            f,
            &["out is NULL"],
        );

        let f = "cook_torrance_eval_batch_indexed";
        let ids = [0u32; 4];
        let ip = ids.as_ptr();
        expect(
            cook_torrance_eval_batch_indexed(null(), 1, ip, np, lp, vp, op, 4),
            S::NullPointer,
            f,
            &["materials is NULL"],
        );
        expect(
            cook_torrance_eval_batch_indexed(&m, 1, null(), np, lp, vp, op, 4),
            S::NullPointer,
            f,
            &["material_ids is NULL"],
        );
        expect(
            cook_torrance_eval_batch_indexed(&m, 1, ip, null(), lp, vp, op, 4),
            S::NullPointer,
            f,
            &["n is NULL"],
        );
        expect(
            cook_torrance_eval_batch_indexed(&m, 1, ip, np, null(), vp, op, 4),
            S::NullPointer,
            f,
            &["l is NULL"],
        );
        expect(
            cook_torrance_eval_batch_indexed(&m, 1, ip, np, lp, null(), op, 4),
            S::NullPointer,
            f,
            &["v is NULL"],
        );
        expect(
            cook_torrance_eval_batch_indexed(&m, 1, ip, np, lp, vp, null_mut(), 4),
            S::NullPointer,
            f,
            &["out is NULL"],
        );
    }
    assert!(out.iter().all(|&o| o == SENTINEL), "nothing written");
}

/// A SoA batch of `count` copies of (N, L, V).
struct Soa {
    coords: Vec<Vec<f32>>,
    out: Vec<Vec<f32>>,
}

impl Soa {
    fn new(count: usize) -> Self {
        let c = |x: f32| vec![x; count];
        Soa {
            coords: vec![
                c(N.x),
                c(N.y),
                c(N.z),
                c(L.x),
                c(L.y),
                c(L.z),
                c(V.x),
                c(V.y),
                c(V.z),
            ],
            out: vec![c(-7.0), c(-7.0), c(-7.0)],
        }
    }
    fn input(&self, i: usize) -> cook_torrance_vec3_soa {
        let p = |k: usize| self.coords[3 * i + k].as_ptr();
        cook_torrance_vec3_soa {
            x: p(0),
            y: p(1),
            z: p(2),
        }
    }
    fn output(&mut self) -> cook_torrance_rgb_soa {
        let [r, g, b] = &mut self.out[..] else {
            unreachable!()
        };
        cook_torrance_rgb_soa {
            r: r.as_mut_ptr(),
            g: g.as_mut_ptr(),
            b: b.as_mut_ptr(),
        }
    }
    fn untouched(&self) -> bool {
        self.out.iter().flatten().all(|&x| x == -7.0)
    }
}

#[test]
fn null_pointers_of_the_soa_batch() {
    let m = default_material();
    let f = "cook_torrance_eval_batch_soa";
    let mut soa = Soa::new(3);
    let (n, l, v) = (soa.input(0), soa.input(1), soa.input(2));
    let out = soa.output();
    unsafe {
        expect(
            cook_torrance_eval_batch_soa(null(), n, l, v, out, 3),
            S::NullPointer,
            f,
            &["m is NULL"],
        );
        for (arg, name) in [(0, "n"), (1, "l"), (2, "v")] {
            for axis in 0..3 {
                let mut inputs = [n, l, v];
                let w = &mut inputs[arg];
                match axis {
                    0 => w.x = null(),
                    1 => w.y = null(),
                    _ => w.z = null(),
                }
                let want = format!("{name}.{} is NULL", ["x", "y", "z"][axis]);
                expect(
                    cook_torrance_eval_batch_soa(&m, inputs[0], inputs[1], inputs[2], out, 3),
                    S::NullPointer,
                    f,
                    &[&want],
                );
            }
        }
        for channel in 0..3 {
            let mut o = out;
            match channel {
                0 => o.r = null_mut(),
                1 => o.g = null_mut(),
                _ => o.b = null_mut(),
            }
            let want = format!("out.{} is NULL", ["r", "g", "b"][channel]);
            expect(
                cook_torrance_eval_batch_soa(&m, n, l, v, o, 3),
                S::NullPointer,
                f,
                &[&want],
            );
        }
    }
    assert!(soa.untouched());
}

#[test]
fn empty_batches_succeed_with_null_pointers() {
    let soa = cook_torrance_vec3_soa {
        x: null(),
        y: null(),
        z: null(),
    };
    let out = cook_torrance_rgb_soa {
        r: null_mut(),
        g: null_mut(),
        b: null_mut(),
    };
    unsafe {
        assert_eq!(
            cook_torrance_eval_batch(null(), null(), null(), null(), null_mut(), 0),
            S::Ok
        );
        assert_eq!(
            cook_torrance_eval_batch_soa(null(), soa, soa, soa, out, 0),
            S::Ok
        );
        assert_eq!(
            cook_torrance_eval_batch_indexed(
                null(),
                0,
                null(),
                null(),
                null(),
                null(),
                null_mut(),
                0
            ),
            S::Ok
        );
    }
}

#[test]
fn zero_and_non_finite_vectors_in_a_single_evaluation() {
    let m = default_material();
    let bad = [
        vec3(0.0, 0.0, 0.0),
        vec3(f32::NAN, 0.0, 1.0),
        vec3(0.0, f32::INFINITY, 1.0),
        vec3(0.0, 0.0, f32::NEG_INFINITY),
    ];
    for w in bad {
        for (arg, (n, l, v)) in [("n", (w, L, V)), ("l", (N, w, V)), ("v", (N, L, w))] {
            let mut out = SENTINEL;
            let mut terms = cook_torrance_terms {
                d: -1.0,
                ..Default::default()
            };
            unsafe {
                let want = format!("{arg} is zero or not finite");
                expect(
                    cook_torrance_eval(&m, n, l, v, &mut out),
                    S::InvalidArgument,
                    "cook_torrance_eval",
                    &[&want],
                );
                expect(
                    cook_torrance_eval_terms(&m, n, l, v, &mut terms),
                    S::InvalidArgument,
                    "cook_torrance_eval_terms",
                    &[&want],
                );
            }
            assert_eq!(out, SENTINEL, "output written only on success");
            assert_eq!(terms.d, -1.0);
        }
    }
}

#[test]
fn invalid_batch_elements_are_zero_and_the_others_still_right() {
    let m = default_material();
    let count = 9;
    let mut n = vec![N; count];
    let mut l = vec![L; count];
    let mut v = vec![V; count];
    n[2] = vec3(0.0, 0.0, 0.0);
    l[5] = vec3(f32::NAN, 1.0, 1.0);
    v[7] = vec3(1.0, f32::INFINITY, 0.0);
    let mut good = cook_torrance_rgb::default();
    unsafe { assert_eq!(cook_torrance_eval(&m, N, L, V, &mut good), S::Ok) };
    let check_bad = |out: &[cook_torrance_rgb], bad: &[usize]| {
        for (i, o) in out.iter().enumerate() {
            let want = if bad.contains(&i) {
                cook_torrance_rgb::default()
            } else {
                good
            };
            assert_eq!(*o, want, "element {i}");
        }
    };
    let check = |out: &[cook_torrance_rgb]| check_bad(out, &[2, 5, 7]);
    let mut out = vec![SENTINEL; count];
    let status = unsafe {
        cook_torrance_eval_batch(
            &m,
            n.as_ptr(),
            l.as_ptr(),
            v.as_ptr(),
            out.as_mut_ptr(),
            count,
        )
    };
    expect(
        status,
        S::InvalidArgument,
        "cook_torrance_eval_batch",
        &["element 2", "n[2]", "3 invalid elements"],
    );
    check(&out);

    let mut ids = vec![0u32; count];
    ids[1] = 1; // out of range with one material
    let mut out = vec![SENTINEL; count];
    let status = unsafe {
        cook_torrance_eval_batch_indexed(
            &m,
            1,
            ids.as_ptr(),
            n.as_ptr(),
            l.as_ptr(),
            v.as_ptr(),
            out.as_mut_ptr(),
            count,
        )
    };
    expect(
        status,
        S::InvalidArgument,
        "cook_torrance_eval_batch_indexed",
        &["element 1", "material_ids[1]", "4 invalid elements"],
    );
    check_bad(&out, &[1, 2, 5, 7]);

    let (ns, ls, vs) = (soa::split(&n), soa::split(&l), soa::split(&v));
    let mut o = [vec![-7.0f32; count], vec![-7.0; count], vec![-7.0; count]];
    let out = soa::outputs(&mut o);
    let status = unsafe {
        cook_torrance_eval_batch_soa(
            &m,
            soa::view(&ns),
            soa::view(&ls),
            soa::view(&vs),
            out,
            count,
        )
    };
    expect(
        status,
        S::InvalidArgument,
        "cook_torrance_eval_batch_soa",
        &["element 2"],
    );
    let aos: Vec<cook_torrance_rgb> = (0..count)
        .map(|i| cook_torrance_rgb {
            r: o[0][i],
            g: o[1][i],
            b: o[2][i],
        })
        .collect();
    check(&aos);
}

/// Every way a material can be invalid, with the words its message must contain.
fn invalid_materials() -> Vec<(cook_torrance_material, &'static str)> {
    let d = default_material();
    let rgb = |r: f32| cook_torrance_rgb { r, g: 0.5, b: 0.5 };
    vec![
        (
            cook_torrance_material {
                roughness: 0.0,
                ..d
            },
            "roughness",
        ),
        (
            cook_torrance_material {
                roughness: -0.1,
                ..d
            },
            "roughness",
        ),
        (
            cook_torrance_material {
                roughness: f32::NAN,
                ..d
            },
            "roughness",
        ),
        (
            cook_torrance_material {
                roughness: f32::INFINITY,
                ..d
            },
            "roughness",
        ),
        (
            cook_torrance_material {
                roughness2: 0.0,
                weight2: 0.5,
                ..d
            },
            "roughness2",
        ),
        (
            cook_torrance_material {
                roughness2: f32::NAN,
                ..d
            },
            "roughness2",
        ),
        (
            cook_torrance_material {
                weight2: -0.01,
                ..d
            },
            "weight2",
        ),
        (cook_torrance_material { weight2: 1.01, ..d }, "weight2"),
        (
            cook_torrance_material {
                weight2: f32::NAN,
                ..d
            },
            "weight2",
        ),
        (
            cook_torrance_material {
                diffuse: rgb(-0.1),
                ..d
            },
            "diffuse.r",
        ),
        (
            cook_torrance_material {
                diffuse: cook_torrance_rgb {
                    b: f32::NAN,
                    ..rgb(0.5)
                },
                ..d
            },
            "diffuse.b",
        ),
        (
            cook_torrance_material {
                specular: cook_torrance_rgb {
                    g: -1.0,
                    ..rgb(1.0)
                },
                ..d
            },
            "specular.g",
        ),
        (
            cook_torrance_material {
                specular: rgb(f32::INFINITY),
                ..d
            },
            "specular.r",
        ),
        (cook_torrance_material { eta: rgb(0.0), ..d }, "eta.r"),
        (
            cook_torrance_material {
                eta: cook_torrance_rgb {
                    g: -1.5,
                    ..rgb(1.5)
                },
                ..d
            },
            "eta.g",
        ),
        (
            cook_torrance_material {
                k: cook_torrance_rgb {
                    b: -0.5,
                    ..rgb(0.0)
                },
                ..d
            },
            "k.b",
        ),
        (
            cook_torrance_material {
                k: rgb(f32::NEG_INFINITY),
                ..d
            },
            "k.r",
        ),
        (cook_torrance_material { form: 3, ..d }, "form = 3"),
        (
            cook_torrance_material {
                form: u32::MAX,
                ..d
            },
            "form",
        ),
        (
            cook_torrance_material {
                distribution: 3,
                ..d
            },
            "distribution = 3",
        ),
        (cook_torrance_material { masking: 2, ..d }, "masking = 2"),
        (cook_torrance_material { fresnel: 4, ..d }, "fresnel = 4"),
        (cook_torrance_material { flags: 2, ..d }, "flags = 2"),
        (
            cook_torrance_material {
                flags: 0x8000_0001,
                ..d
            },
            "flags",
        ),
    ]
}

#[test]
fn every_invalid_material_field_is_rejected_by_every_function() {
    for (bad, field) in invalid_materials() {
        let mut out = SENTINEL;
        let mut terms = cook_torrance_terms::default();
        let mut batch_out = [SENTINEL; 2];
        let (n, l, v) = ([N; 2], [L; 2], [V; 2]);
        let ids = [0u32, 1];
        let materials = [default_material(), bad];
        let want = format!("m->{field}");
        unsafe {
            expect(
                cook_torrance_material_validate(&bad),
                S::InvalidMaterial,
                "cook_torrance_material_validate",
                &[&want],
            );
            expect(
                cook_torrance_eval(&bad, N, L, V, &mut out),
                S::InvalidMaterial,
                "cook_torrance_eval",
                &[&want],
            );
            expect(
                cook_torrance_eval_terms(&bad, N, L, V, &mut terms),
                S::InvalidMaterial,
                "cook_torrance_eval_terms",
                &[&want],
            );
            expect(
                cook_torrance_eval_batch(
                    &bad,
                    n.as_ptr(),
                    l.as_ptr(),
                    v.as_ptr(),
                    batch_out.as_mut_ptr(),
                    2,
                ),
                S::InvalidMaterial,
                "cook_torrance_eval_batch",
                &[&want],
            );
            let soa = |w: &cook_torrance_vec3| cook_torrance_vec3_soa {
                x: &w.x,
                y: &w.y,
                z: &w.z,
            };
            let (mut r, mut g, mut b) = (-7.0f32, -7.0f32, -7.0f32);
            let o = cook_torrance_rgb_soa {
                r: &mut r,
                g: &mut g,
                b: &mut b,
            };
            expect(
                cook_torrance_eval_batch_soa(&bad, soa(&N), soa(&L), soa(&V), o, 1),
                S::InvalidMaterial,
                "cook_torrance_eval_batch_soa",
                &[&want],
            );
            assert_eq!((r, g, b), (-7.0, -7.0, -7.0));
            expect(
                cook_torrance_eval_batch_indexed(
                    materials.as_ptr(),
                    2,
                    ids.as_ptr(),
                    n.as_ptr(),
                    l.as_ptr(),
                    v.as_ptr(),
                    batch_out.as_mut_ptr(),
                    2,
                ),
                S::InvalidMaterial,
                "cook_torrance_eval_batch_indexed",
                &[&format!("materials[1].{field}")],
            );
        }
        assert_eq!(out, SENTINEL, "{field}");
        assert_eq!(terms, cook_torrance_terms::default());
        assert_eq!(
            batch_out, [SENTINEL; 2],
            "an invalid material writes nothing"
        );
    }
}

#[test]
fn edge_values_that_are_valid() {
    let d = default_material();
    let valid = [
        cook_torrance_material {
            roughness2: 0.0,
            weight2: 0.0,
            ..d
        },
        cook_torrance_material {
            roughness2: -1.0,
            weight2: 0.0,
            ..d
        },
        cook_torrance_material { weight2: 1.0, ..d },
        cook_torrance_material {
            roughness: 1e-30,
            ..d
        },
        cook_torrance_material {
            roughness: 1e30,
            ..d
        },
        cook_torrance_material {
            eta: cook_torrance_rgb {
                r: 1e-30,
                g: 1.0,
                b: 1e30,
            },
            ..d
        },
        cook_torrance_material {
            flags: COOK_TORRANCE_FLAG_TWO_SIDED,
            ..d
        },
    ];
    for m in valid {
        let mut out = SENTINEL;
        unsafe {
            assert_eq!(cook_torrance_material_validate(&m), S::Ok, "{m:?}");
            assert_eq!(cook_torrance_eval(&m, N, L, V, &mut out), S::Ok);
        }
        assert!(
            [out.r, out.g, out.b]
                .iter()
                .all(|x| x.is_finite() && *x >= 0.0),
            "{out:?}"
        );
    }
}

#[test]
fn fresnel_query_checks_its_arguments() {
    let m = default_material();
    let f = "cook_torrance_fresnel";
    let mut out = SENTINEL;
    unsafe {
        expect(
            cook_torrance_fresnel(null(), 0.5, &mut out),
            S::NullPointer,
            f,
            &["m is NULL"],
        );
        expect(
            cook_torrance_fresnel(&m, 0.5, null_mut()),
            S::NullPointer,
            f,
            &["out is NULL"],
        );
        for bad in [-0.1f32, 1.0001, f32::NAN, f32::INFINITY] {
            expect(
                cook_torrance_fresnel(&m, bad, &mut out),
                S::InvalidArgument,
                f,
                &["cos_theta"],
            );
        }
        let broken = cook_torrance_material { fresnel: 9, ..m };
        expect(
            cook_torrance_fresnel(&broken, 0.5, &mut out),
            S::InvalidMaterial,
            f,
            &["m->fresnel = 9"],
        );
        assert_eq!(out, SENTINEL);
        assert_eq!(cook_torrance_fresnel(&m, 1.0, &mut out), S::Ok);
    }
    assert!(
        (out.r - 0.04).abs() < 1e-6,
        "F0 of eta 1.5 is 0.04: {out:?}"
    );
}

#[test]
fn presets_by_name() {
    let mut m = default_material();
    unsafe {
        for name in [
            c"gold",
            c"GOLD",
            c"Silver",
            c"copper",
            c"aluminium",
            c"Aluminum",
            c"chromium",
            c"iron",
            c"titanium",
            c"glass",
            c"water",
            c"plastic",
            c"diamond",
        ] {
            assert_eq!(
                cook_torrance_material_preset(name.as_ptr(), &mut m),
                S::Ok,
                "{name:?}"
            );
            assert_eq!(cook_torrance_material_validate(&m), S::Ok);
        }
        let before = m;
        for name in [c"", c"unobtainium", c"gold ", c"\xff\xfe"] {
            expect(
                cook_torrance_material_preset(name.as_ptr(), &mut m),
                S::InvalidArgument,
                "cook_torrance_material_preset",
                &["name", "not a known preset"],
            );
        }
        assert_eq!(m, before, "output written only on success");
        assert_eq!(
            cook_torrance_material_preset(c"aluminum".as_ptr(), &mut m),
            S::Ok
        );
    }
    assert_eq!(m, (&Material::preset("aluminium").unwrap()).into());
    assert_eq!(m.eta.g, 0.9652);
    assert_eq!(m.fresnel, COOK_TORRANCE_FRESNEL_CONDUCTOR);
}

#[test]
fn outputs_overlapping_inputs_are_rejected() {
    let m = default_material();
    let count = 4;
    // One buffer seen as inputs and as output.
    let mut shared = vec![N; count * 2];
    let np = shared.as_ptr();
    let (l, v) = (vec![L; count], vec![V; count]);
    let out = unsafe { shared.as_mut_ptr().add(1) }.cast::<cook_torrance_rgb>();
    unsafe {
        expect(
            cook_torrance_eval_batch(&m, np, l.as_ptr(), v.as_ptr(), out, count),
            S::InvalidArgument,
            "cook_torrance_eval_batch",
            &["out overlaps n"],
        );
        expect(
            cook_torrance_eval_batch(&m, l.as_ptr(), l.as_ptr(), np.add(3), out, count),
            S::InvalidArgument,
            "cook_torrance_eval_batch",
            &["out overlaps v"],
        );
        // Inputs may alias each other.
        let mut fine = vec![SENTINEL; count];
        assert_eq!(
            cook_torrance_eval_batch(&m, np, l.as_ptr(), l.as_ptr(), fine.as_mut_ptr(), count),
            S::Ok
        );
    }
    assert!(shared.iter().all(|w| *w == N), "nothing written");

    let ids = vec![0u32; 3 * count];
    unsafe {
        let out = ids.as_ptr().cast_mut().cast::<cook_torrance_rgb>();
        expect(
            cook_torrance_eval_batch_indexed(
                &m,
                1,
                ids.as_ptr(),
                l.as_ptr(),
                l.as_ptr(),
                v.as_ptr(),
                out,
                count,
            ),
            S::InvalidArgument,
            "cook_torrance_eval_batch_indexed",
            &["out overlaps material_ids"],
        );
        let materials = [m; 2];
        let out = materials.as_ptr().cast_mut().cast::<cook_torrance_rgb>();
        expect(
            cook_torrance_eval_batch_indexed(
                materials.as_ptr(),
                2,
                ids.as_ptr(),
                l.as_ptr(),
                l.as_ptr(),
                v.as_ptr(),
                out,
                1,
            ),
            S::InvalidArgument,
            "cook_torrance_eval_batch_indexed",
            &["out overlaps materials"],
        );
    }
    assert!(ids.iter().all(|&i| i == 0));

    let mut soa = Soa::new(count);
    let (n, l, v) = (soa.input(0), soa.input(1), soa.input(2));
    let mut out = soa.output();
    out.g = out.r;
    unsafe {
        expect(
            cook_torrance_eval_batch_soa(&m, n, l, v, out, count),
            S::InvalidArgument,
            "cook_torrance_eval_batch_soa",
            &["out.r overlaps out.g"],
        );
        let mut out = soa.output();
        out.b = n.y.cast_mut();
        expect(
            cook_torrance_eval_batch_soa(&m, n, l, v, out, count),
            S::InvalidArgument,
            "cook_torrance_eval_batch_soa",
            &["out.b overlaps n.y"],
        );
    }
    assert!(soa.untouched());
}

#[test]
fn misaligned_pointers_are_rejected() {
    let m = default_material();
    // Room for a shifted copy of each argument.
    let mut bytes = vec![0u64; 64];
    let base = bytes.as_mut_ptr().cast::<u8>();
    let odd = unsafe { base.add(1) };
    let (n, l, v) = ([N; 2], [L; 2], [V; 2]);
    let mut out = [SENTINEL; 2];
    unsafe {
        expect(
            cook_torrance_eval(odd.cast(), N, L, V, out.as_mut_ptr()),
            S::InvalidArgument,
            "cook_torrance_eval",
            &["m is not aligned"],
        );
        expect(
            cook_torrance_eval(&m, N, L, V, odd.cast()),
            S::InvalidArgument,
            "cook_torrance_eval",
            &["out is not aligned"],
        );
        expect(
            cook_torrance_material_default(odd.cast()),
            S::InvalidArgument,
            "cook_torrance_material_default",
            &["out is not aligned"],
        );
        expect(
            cook_torrance_material_validate(odd.cast()),
            S::InvalidArgument,
            "cook_torrance_material_validate",
            &["m is not aligned"],
        );
        expect(
            cook_torrance_eval_batch(&m, odd.cast(), l.as_ptr(), v.as_ptr(), out.as_mut_ptr(), 2),
            S::InvalidArgument,
            "cook_torrance_eval_batch",
            &["n is not aligned"],
        );
        expect(
            cook_torrance_eval_batch(
                &m,
                n.as_ptr(),
                l.as_ptr(),
                v.as_ptr(),
                odd.add(200).cast(),
                2,
            ),
            S::InvalidArgument,
            "cook_torrance_eval_batch",
            &["out is not aligned"],
        );
        let ids = [0u32; 2];
        expect(
            cook_torrance_eval_batch_indexed(
                &m,
                1,
                odd.add(300).cast(),
                n.as_ptr(),
                l.as_ptr(),
                v.as_ptr(),
                out.as_mut_ptr(),
                2,
            ),
            S::InvalidArgument,
            "cook_torrance_eval_batch_indexed",
            &["material_ids is not aligned"],
        );
        expect(
            cook_torrance_eval_batch_indexed(
                odd.cast(),
                1,
                ids.as_ptr(),
                n.as_ptr(),
                l.as_ptr(),
                v.as_ptr(),
                out.as_mut_ptr(),
                2,
            ),
            S::InvalidArgument,
            "cook_torrance_eval_batch_indexed",
            &["materials is not aligned"],
        );
        let mut soa = Soa::new(2);
        let (sn, sl, sv) = (soa.input(0), soa.input(1), soa.input(2));
        let so = soa.output();
        let shifted = cook_torrance_vec3_soa {
            y: odd.cast(),
            ..sl
        };
        expect(
            cook_torrance_eval_batch_soa(&m, sn, shifted, sv, so, 2),
            S::InvalidArgument,
            "cook_torrance_eval_batch_soa",
            &["l.y is not aligned"],
        );
        assert!(soa.untouched());
    }
    assert_eq!(out, [SENTINEL; 2]);
}

#[test]
fn counts_beyond_the_address_space_are_rejected() {
    let m = default_material();
    let (n, l, v) = ([N; 1], [L; 1], [V; 1]);
    let mut out = [SENTINEL; 1];
    let status = unsafe {
        cook_torrance_eval_batch(
            &m,
            n.as_ptr(),
            l.as_ptr(),
            v.as_ptr(),
            out.as_mut_ptr(),
            usize::MAX / 4,
        )
    };
    expect(
        status,
        S::InvalidArgument,
        "cook_torrance_eval_batch",
        &["too large"],
    );
    assert_eq!(out, [SENTINEL]);
}

#[test]
fn last_error_buffer_handling() {
    unsafe {
        let _ = cook_torrance_material_validate(null());
        let full = last_error();
        assert_eq!(full, "cook_torrance_material_validate: m is NULL");
        let mut small = [1 as c_char; 8];
        assert_eq!(
            cook_torrance_last_error(small.as_mut_ptr(), small.len()),
            full.len()
        );
        assert_eq!(
            CStr::from_ptr(small.as_ptr()).to_str().unwrap(),
            &full[..7],
            "truncated, NUL-terminated"
        );
        let mut untouched = [1 as c_char; 4];
        assert_eq!(
            cook_torrance_last_error(untouched.as_mut_ptr(), 0),
            full.len()
        );
        assert_eq!(untouched, [1; 4], "len 0 writes nothing");
        // A success leaves the message in place.
        let mut m = default_material();
        assert_eq!(cook_torrance_material_default(&mut m), S::Ok);
        assert_eq!(last_error(), full);
    }
}

#[test]
fn status_strings() {
    let text = |s: u32| {
        unsafe { CStr::from_ptr(cook_torrance_status_str(s)) }
            .to_str()
            .unwrap()
            .to_owned()
    };
    assert_eq!(text(0), "ok");
    assert_eq!(text(1), "null pointer");
    assert_eq!(text(3), "invalid material");
    assert_eq!(text(6), "unknown status");
    assert_eq!(text(u32::MAX), "unknown status");
    let all: std::collections::HashSet<String> = (0..6).map(text).collect();
    assert_eq!(all.len(), 6, "distinct texts");
}

#[test]
fn versions() {
    assert_eq!(cook_torrance_abi_version(), COOK_TORRANCE_ABI_VERSION);
    let v = unsafe { CStr::from_ptr(cook_torrance_version_string()) };
    assert_eq!(v.to_str().unwrap(), env!("CARGO_PKG_VERSION"));
}

#[test]
fn threads_get_identical_results_and_their_own_last_error() {
    let m = Material::preset("gold").unwrap();
    let raw: cook_torrance_material = (&m).into();
    let dirs: Vec<(cook_torrance_vec3, cook_torrance_vec3)> = (0..2000)
        .map(|i| {
            let t = i as f32 * 0.001;
            (vec3(t.sin(), 0.2, 1.0), vec3(-t.cos(), t, 1.0))
        })
        .collect();
    let run = |bad: usize| -> (Vec<cook_torrance_rgb>, String) {
        let mut results = Vec::with_capacity(dirs.len());
        for (round, (l, v)) in dirs.iter().enumerate() {
            let mut out = cook_torrance_rgb::default();
            assert_eq!(
                unsafe { cook_torrance_eval(&raw, N, *l, *v, &mut out) },
                S::Ok
            );
            results.push(out);
            if round == 1000 {
                // Each thread fails differently; the message must stay its own.
                let zero = vec3(0.0, 0.0, 0.0);
                let (n, v) = if bad.is_multiple_of(2) {
                    (N, zero)
                } else {
                    (zero, V)
                };
                let s = unsafe { cook_torrance_eval(&raw, n, L, v, &mut out) };
                assert_eq!(s, S::InvalidArgument);
            }
        }
        std::thread::yield_now();
        (results, last_error())
    };
    let outcomes: Vec<_> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..4).map(|t| s.spawn(move || run(t))).collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (t, (results, message)) in outcomes.iter().enumerate() {
        assert_eq!(results, &outcomes[0].0, "thread {t}");
        let arg = if t.is_multiple_of(2) {
            "v is zero"
        } else {
            "n is zero"
        };
        assert!(message.contains(arg), "thread {t}: {message}");
        for (i, (l, v)) in dirs.iter().enumerate().step_by(97) {
            let want = model::eval(&m, glam::Vec3::Z, (*l).into(), (*v).into());
            assert_eq!(results[i], want.into());
        }
    }
}

/// Validation's fast path (`Material::is_in_range`) agrees with the field-by-field checks on every special value in every
/// field, one field at a time and in pairs with `weight2`.
#[test]
fn the_fast_range_check_agrees_with_the_field_checks() {
    const VALUES: [f32; 12] = [
        f32::NAN,
        f32::NEG_INFINITY,
        -1.0,
        -0.0,
        0.0,
        1e-40,
        0.5,
        1.0,
        1.5,
        f32::MAX,
        f32::INFINITY,
        -1e-40,
    ];
    let setters: [fn(&mut Material, f32); 18] = [
        |m, x| {
            if x > 1.0 {
                m.multiscatter = model::Multiscatter::Scale;
            }
        },
        |m, x| {
            if x > 1.0 {
                m.multiscatter = model::Multiscatter::Lobe;
            }
        },
        |m, x| {
            m.multiscatter = model::Multiscatter::Scale;
            if x > 1.0 {
                m.form = model::Form::Lecture;
            }
        },
        |m, x| {
            m.multiscatter = model::Multiscatter::Scale;
            m.distribution = model::Distribution::BlinnPhong;
            m.roughness = x;
        },
        |m, x| m.roughness_y = x,
        |m, x| {
            m.distribution = model::Distribution::BlinnPhong;
            m.roughness_y = x;
        },
        |m, x| m.roughness = x,
        |m, x| m.roughness2 = x,
        |m, x| m.weight2 = x,
        |m, x| m.diffuse.y = x,
        |m, x| m.specular.z = x,
        |m, x| m.eta.x = x,
        |m, x| m.k.y = x,
        |m, x| m.diffuse = Vec3::splat(x),
        |m, x| m.specular.x = x,
        |m, x| m.eta.z = x,
        |m, x| m.k.x = x,
        |m, x| m.k.z = x,
    ];
    let mut checked = 0;
    for set in setters {
        for weight2 in [0.0, 0.5, 1.0, -0.5, 1.5, f32::NAN] {
            for x in VALUES {
                let mut m = Material::DEFAULT;
                m.weight2 = weight2;
                set(&mut m, x);
                let detailed = m.check_fields().is_ok();
                assert_eq!(m.is_in_range(), detailed, "{m:?}");
                checked += usize::from(!detailed);
            }
        }
    }
    assert!(checked > 300, "only {checked} invalid materials");
}
