//! Shading points (ABI 2): `cook_torrance_eval_hits`, `_pdf_hits` and `_sample_hits` over
//! strided streams. Every element equals the per-call function of its material with the
//! streamed fields substituted; hit records (AoS), separate arrays and stride 0 give the same
//! bits; call errors write nothing; element errors zero their element only and name the field.

mod support;

use cook_torrance::ffi::*;
use cook_torrance::model::{self, Distribution, Form, Material, Multiscatter};
use cook_torrance_status as S;
use glam::Vec3;
use proptest::prelude::*;
use std::ffi::c_void;
use std::mem::size_of;
use std::ptr::{null, null_mut};
use support::cases::{as_input, direction_above, random_material};
use support::combinations;
use support::ffi::{expect, last_error};
use support::relative_error;
use support::rng::Rng;
use support::samples::assert_kernel_sample;

/// A renderer's hit record: the fields of one shading point, streamed with stride
/// `sizeof(Record)`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
struct Record {
    n: Vec3,
    t: Vec3,
    l: Vec3,
    v: Vec3,
    material_id: u32,
    roughness: f32,
    roughness_y: f32,
    diffuse: Vec3,
    specular: Vec3,
    u: [f32; 3],
    /// Something else the renderer keeps in its records.
    _primitive: u32,
}

/// A stream of `data` with `stride` bytes.
fn stream<T>(data: *const T, stride: usize) -> cook_torrance_stream {
    cook_torrance_stream {
        data: data.cast::<c_void>(),
        stride,
    }
}

const NOT_GIVEN: cook_torrance_stream = cook_torrance_stream {
    data: null(),
    stride: 0,
};

/// Which optional streams a test gives.
#[derive(Clone, Copy, Debug)]
struct Given {
    t: bool,
    ids: bool,
    params: bool,
}

/// The streams of the fields of `records`, as a renderer passes its hit records.
fn record_streams(records: &[Record], given: Given) -> cook_torrance_hits {
    let r = records.as_ptr();
    let s = size_of::<Record>();
    // SAFETY (of the field pointers): fields of the first record, in bounds.
    let field = |offset: usize| stream(unsafe { r.cast::<u8>().add(offset) }, s);
    let opt = |on: bool, offset: usize| if on { field(offset) } else { NOT_GIVEN };
    cook_torrance_hits {
        n: field(std::mem::offset_of!(Record, n)),
        t: opt(given.t, std::mem::offset_of!(Record, t)),
        l: field(std::mem::offset_of!(Record, l)),
        v: field(std::mem::offset_of!(Record, v)),
        material_id: opt(given.ids, std::mem::offset_of!(Record, material_id)),
        roughness: opt(given.params, std::mem::offset_of!(Record, roughness)),
        roughness_y: opt(given.params, std::mem::offset_of!(Record, roughness_y)),
        diffuse: opt(given.params, std::mem::offset_of!(Record, diffuse)),
        specular: opt(given.params, std::mem::offset_of!(Record, specular)),
        u: field(std::mem::offset_of!(Record, u)),
    }
}

/// The same data as separate arrays.
struct Arrays {
    n: Vec<Vec3>,
    t: Vec<Vec3>,
    l: Vec<Vec3>,
    v: Vec<Vec3>,
    ids: Vec<u32>,
    roughness: Vec<f32>,
    roughness_y: Vec<f32>,
    diffuse: Vec<Vec3>,
    specular: Vec<Vec3>,
    u: Vec<[f32; 3]>,
}

impl Arrays {
    fn of(records: &[Record]) -> Self {
        Arrays {
            n: records.iter().map(|r| r.n).collect(),
            t: records.iter().map(|r| r.t).collect(),
            l: records.iter().map(|r| r.l).collect(),
            v: records.iter().map(|r| r.v).collect(),
            ids: records.iter().map(|r| r.material_id).collect(),
            roughness: records.iter().map(|r| r.roughness).collect(),
            roughness_y: records.iter().map(|r| r.roughness_y).collect(),
            diffuse: records.iter().map(|r| r.diffuse).collect(),
            specular: records.iter().map(|r| r.specular).collect(),
            u: records.iter().map(|r| r.u).collect(),
        }
    }

    fn streams(&self, given: Given) -> cook_torrance_hits {
        fn s<T>(v: &[T], on: bool) -> cook_torrance_stream {
            if on {
                stream(v.as_ptr(), size_of::<T>())
            } else {
                NOT_GIVEN
            }
        }
        cook_torrance_hits {
            n: s(&self.n, true),
            t: s(&self.t, given.t),
            l: s(&self.l, true),
            v: s(&self.v, true),
            material_id: s(&self.ids, given.ids),
            roughness: s(&self.roughness, given.params),
            roughness_y: s(&self.roughness_y, given.params),
            diffuse: s(&self.diffuse, given.params),
            specular: s(&self.specular, given.params),
            u: s(&self.u, true),
        }
    }
}

/// Eight materials of random kinds, some anisotropic, and some of those that may compensate
/// energy (the physical form of Beckmann and GGX) with SCALE or LOBE, which have packet kernels
/// of their own.
fn materials(rng: &mut Rng) -> Vec<cook_torrance_material> {
    let all: Vec<_> = combinations::all().collect();
    (0..8)
        .map(|k| {
            let (form, d, g, f) = all[rng.below(all.len())];
            let mut m = random_material(rng, form, d, g, f);
            if d != Distribution::BlinnPhong && k % 2 == 0 {
                m.roughness_y = rng.log_range(0.05, 1.0) as f32;
            }
            if form == Form::Physical && d != Distribution::BlinnPhong {
                m.multiscatter =
                    [Multiscatter::None, Multiscatter::Scale, Multiscatter::Lobe][rng.below(3)];
            }
            (&m).into()
        })
        .collect()
}

/// `count` random hit records over `materials`: random frames, streamed parameters valid for
/// each element's material (Blinn–Phong stays isotropic).
fn records(rng: &mut Rng, materials: &[cook_torrance_material], count: usize) -> Vec<Record> {
    (0..count)
        .map(|_| {
            let n_unit = rng.unit_vector();
            let id = rng.below(materials.len()) as u32;
            let blinn = materials[id as usize].distribution == Distribution::BlinnPhong as u32;
            let roughness = rng.log_range(0.05, 1.0) as f32;
            let t = loop {
                let t = rng.unit_vector();
                if support::reference::dot(t, n_unit).abs() < 0.99 {
                    break as_input(rng, t);
                }
            };
            let (l, v) = (direction_above(rng, n_unit), direction_above(rng, n_unit));
            let rgb = |rng: &mut Rng| {
                Vec3::new(
                    rng.uniform() as f32,
                    rng.uniform() as f32,
                    rng.uniform() as f32,
                )
            };
            Record {
                n: as_input(rng, n_unit),
                t,
                l: as_input(rng, l),
                v: as_input(rng, v),
                material_id: id,
                roughness,
                roughness_y: if blinn {
                    0.0
                } else {
                    rng.log_range(0.05, 1.0) as f32
                },
                diffuse: rgb(rng),
                specular: rgb(rng),
                u: [0; 3].map(|_| rng.uniform() as f32),
                _primitive: 7,
            }
        })
        .collect()
}

/// The material of a record with its streamed fields substituted.
fn substituted(materials: &[cook_torrance_material], r: &Record, given: Given) -> Material {
    let raw = materials[if given.ids { r.material_id as usize } else { 0 }];
    let mut m = *validated(&raw);
    if given.params {
        m.roughness = r.roughness;
        m.roughness_y = r.roughness_y;
        m.diffuse = r.diffuse;
        m.specular = r.specular;
    }
    m
}

fn validated(raw: &cook_torrance_material) -> &Material {
    assert_eq!(
        unsafe { cook_torrance_material_validate(raw) },
        S::Ok,
        "{}",
        last_error()
    );
    // SAFETY: validated; the layouts agree (tests/abi.rs).
    unsafe { &*(raw as *const cook_torrance_material).cast::<Material>() }
}

fn eval_hits(
    materials: &[cook_torrance_material],
    hits: &cook_torrance_hits,
    count: usize,
) -> (S, Vec<Vec3>) {
    let mut out = vec![Vec3::splat(-1.0); count];
    let status = unsafe {
        cook_torrance_eval_hits(
            materials.as_ptr(),
            materials.len(),
            hits,
            out.as_mut_ptr().cast(),
            count,
        )
    };
    (status, out)
}

fn bits(values: &[Vec3]) -> Vec<[u32; 3]> {
    values
        .iter()
        .map(|v| v.to_array().map(f32::to_bits))
        .collect()
}

const EVERY_COMBINATION: [Given; 4] = [
    Given {
        t: true,
        ids: true,
        params: true,
    },
    Given {
        t: true,
        ids: true,
        params: false,
    },
    Given {
        t: false,
        ids: true,
        params: true,
    },
    Given {
        t: true,
        ids: false,
        params: true,
    },
];

/// Eight random materials and `count` records over them, every element valid for the streams
/// of `given`: isotropic without `t`, and without ids (every element of `materials[0]`) no
/// streamed roughness_y on a Blinn–Phong material.
fn valid_case(
    rng: &mut Rng,
    given: Given,
    count: usize,
) -> (Vec<cook_torrance_material>, Vec<Record>) {
    let mut materials = materials(rng);
    let mut records = records(rng, &materials, count);
    if !given.t {
        isotropic(&mut materials, &mut records);
    }
    if !given.ids && materials[0].distribution == Distribution::BlinnPhong as u32 {
        records.iter_mut().for_each(|r| r.roughness_y = 0.0);
    }
    (materials, records)
}

/// Without `t`, the records must be isotropic: drop roughness_y and anisotropic materials.
fn isotropic(materials: &mut [cook_torrance_material], records: &mut [Record]) {
    for m in materials {
        m.roughness_y = 0.0;
    }
    for r in records {
        r.roughness_y = 0.0;
    }
}

#[test]
fn every_element_is_the_per_call_result_of_its_substituted_material() {
    let mut rng = Rng::new(21);
    for given in EVERY_COMBINATION {
        for count in [1, 7, 300, 1000] {
            let (materials, records) = valid_case(&mut rng, given, count);
            let (status, out) = eval_hits(&materials, &record_streams(&records, given), count);
            assert_eq!(status, S::Ok, "{given:?}: {}", last_error());
            for (r, got) in records.iter().zip(&out) {
                assert_per_call_eval(&substituted(&materials, r, given), r, given.t, *got);
            }
        }
    }
}

#[test]
fn elements_keep_their_material_whatever_the_number_of_distinct_ids() {
    // A window of mixed ids is grouped by id before its kernels run: on the AVX-512 path by
    // compressing each id's indices (up to 16 distinct ids), else by a counting sort (ids
    // below 64) or a sort. `make test` runs this file on each path; the counts cross vectors,
    // windows (2048) and the bounds of each way.
    let mut rng = Rng::new(40);
    let all: Vec<_> = combinations::all().collect();
    let mut materials: Vec<cook_torrance_material> = (0..70)
        .map(|_| {
            let (form, d, g, f) = all[rng.below(all.len())];
            (&random_material(&mut rng, form, d, g, f)).into()
        })
        .collect();
    let given = Given {
        t: false,
        ids: true,
        params: true,
    };
    for distinct in [1, 2, 9, 16, 17, 64, 65, 70] {
        for count in [17, 2047, 2049, 4100] {
            let mut records = records(&mut rng, &materials[..distinct], count);
            isotropic(&mut materials, &mut records);
            let (status, out) = eval_hits(&materials, &record_streams(&records, given), count);
            assert_eq!(status, S::Ok, "{distinct} ids, {count}: {}", last_error());
            for (r, got) in records.iter().zip(&out) {
                assert_per_call_eval(&substituted(&materials, r, given), r, false, *got);
            }
        }
    }
}

/// Asserts that `got`, what `eval_hits` gave for record `r`, is the per-call result of its
/// substituted material `m` (`eval_tangent` when `with_t`).
fn assert_per_call_eval(m: &Material, r: &Record, with_t: bool, got: Vec3) {
    let want = if with_t {
        model::eval_tangent(m, r.n, r.t, r.l, r.v)
    } else {
        model::eval(m, r.n, r.l, r.v)
    };
    let (_, peak) = support::cases::reference_and_peak(
        &Material {
            roughness_y: 0.0,
            ..*m
        },
        r.n,
        r.l,
        r.v,
    );
    for c in 0..3 {
        // Within the accuracy bound of each other (the kernels fuse multiply–adds), relative
        // to a small fraction of the lobe's scale.
        let floor = (1e-6 * peak).max(1e-30) + 1e-6 * f64::from(want[c]).abs();
        let e = relative_error(f64::from(got[c]), f64::from(want[c]), floor);
        assert!(e < 2e-5, "{m:?} {r:?}: {got} vs {want}");
    }
}

#[test]
fn records_arrays_and_stride_zero_give_the_same_bits() {
    let mut rng = Rng::new(22);
    for given in EVERY_COMBINATION {
        let (materials, records) = valid_case(&mut rng, given, 700);
        let arrays = Arrays::of(&records);
        let (s1, aos) = eval_hits(&materials, &record_streams(&records, given), records.len());
        let (s2, soa) = eval_hits(&materials, &arrays.streams(given), records.len());
        assert_eq!((s1, s2), (S::Ok, S::Ok), "{}", last_error());
        assert_eq!(bits(&aos), bits(&soa), "{given:?}");
        // Stride 0: element 5 for everyone equals element 5 alone.
        let mut one = record_streams(&records[5..6], given);
        for s in [
            &mut one.n,
            &mut one.t,
            &mut one.l,
            &mut one.v,
            &mut one.material_id,
            &mut one.roughness,
            &mut one.roughness_y,
            &mut one.diffuse,
            &mut one.specular,
            &mut one.u,
        ] {
            s.stride = 0;
        }
        let (s3, repeated) = eval_hits(&materials, &one, 100);
        assert_eq!(s3, S::Ok, "{}", last_error());
        assert!(
            repeated
                .iter()
                .all(|x| x.to_array().map(f32::to_bits) == bits(&aos[5..6])[0])
        );
    }
}

#[test]
fn pdf_and_sample_are_the_per_call_results() {
    let mut rng = Rng::new(23);
    let (mut close, mut all) = (0, 0);
    for given in EVERY_COMBINATION {
        let (materials, records) = valid_case(&mut rng, given, 300);
        let hits = record_streams(&records, given);
        let mut pdf = vec![-1.0f32; records.len()];
        let mut samples = vec![cook_torrance_sample_result::default(); records.len()];
        let (p, s) = unsafe {
            (
                cook_torrance_pdf_hits(
                    materials.as_ptr(),
                    8,
                    &hits,
                    pdf.as_mut_ptr(),
                    records.len(),
                ),
                cook_torrance_sample_hits(
                    materials.as_ptr(),
                    8,
                    &hits,
                    samples.as_mut_ptr(),
                    records.len(),
                ),
            )
        };
        assert_eq!((p, s), (S::Ok, S::Ok), "{}", last_error());
        for ((r, got_pdf), got) in records.iter().zip(&pdf).zip(&samples) {
            let m = substituted(&materials, r, given);
            close += usize::from(assert_per_call_pdf_and_sample(
                &m, r, given.t, *got_pdf, got,
            ));
            all += 1;
        }
    }
    // The vector sampler rounds differently (fused multiply–adds) and Newton's iteration may
    // stop at another point within its tolerance, where the slope density is low.
    assert!(
        100 * close >= 99 * all,
        "{close} of {all} samples within 1e-5"
    );
}

/// Asserts that `got_pdf`, what `pdf_hits` gave for record `r`, is the per-call result of its
/// substituted material `m` bit for bit, and that `got`, what `sample_hits` gave, is the
/// per-call sample up to the rounding of the vector kernels ([`assert_kernel_sample`]).
/// Returns whether the direction is within 1e-5 of the per-call one.
fn assert_per_call_pdf_and_sample(
    m: &Material,
    r: &Record,
    with_t: bool,
    got_pdf: f32,
    got: &cook_torrance_sample_result,
) -> bool {
    let pdf = if with_t {
        model::pdf_tangent(m, r.n, r.t, r.l, r.v)
    } else {
        model::pdf(m, r.n, r.l, r.v)
    };
    assert_eq!(got_pdf.to_bits(), pdf.to_bits(), "{m:?} {r:?}");
    assert_kernel_sample(m, r.n, with_t.then_some(r.t), r.v, r.u, got)
}

/// A change that makes a record invalid.
type Spoil = fn(&mut Record);

#[test]
fn element_errors_zero_their_element_only_and_name_the_field() {
    let mut rng = Rng::new(24);
    let materials = materials(&mut rng);
    let given = Given {
        t: true,
        ids: true,
        params: true,
    };
    let good = records(&mut rng, &materials, 40);
    let (_, clean) = eval_hits(&materials, &record_streams(&good, given), good.len());
    // Blinn–Phong, isotropic: a streamed roughness_y makes its elements invalid.
    let blinn = cook_torrance_material {
        distribution: Distribution::BlinnPhong as u32,
        roughness_y: 0.0,
        ..materials[0]
    };
    let bad: [(&str, Spoil); 12] = [
        ("n", |r| r.n = Vec3::ZERO),
        ("t", |r| r.t = Vec3::new(f32::NAN, 0.0, 1.0)),
        ("t", |r| r.t = r.n * 3.0),
        ("l", |r| r.l = Vec3::new(0.0, f32::INFINITY, 1.0)),
        ("v", |r| r.v = Vec3::ZERO),
        ("material_id", |r| r.material_id = 9),
        ("roughness", |r| r.roughness = 0.0),
        ("roughness", |r| r.roughness = f32::NAN),
        ("roughness_y", |r| r.roughness_y = -0.5),
        ("diffuse", |r| r.diffuse.y = -1.0),
        ("specular", |r| r.specular.z = f32::INFINITY),
        ("roughness_y", |r| r.material_id = 8),
    ];
    let mut with_blinn = materials.clone();
    with_blinn.push(blinn);
    for (field, spoil) in bad {
        let mut records = good.clone();
        spoil(&mut records[17]);
        spoil(&mut records[30]);
        let (status, out) = eval_hits(&with_blinn, &record_streams(&records, given), records.len());
        let words = [
            format!("hits->{field}[17]"),
            "2 invalid elements".to_owned(),
        ];
        expect(
            status,
            S::InvalidArgument,
            "cook_torrance_eval_hits",
            &words.iter().map(String::as_str).collect::<Vec<_>>(),
        );
        for (i, (got, want)) in out.iter().zip(&clean).enumerate() {
            if i == 17 || i == 30 {
                assert_eq!(*got, Vec3::ZERO, "{field}");
            } else if records[i].material_id < 8 {
                assert_eq!(got.to_array(), want.to_array(), "{field}: element {i}");
            }
        }
    }
    // An anisotropic element without a tangent.
    let (status, _) = eval_hits(
        &materials,
        &record_streams(&good, Given { t: false, ..given }),
        good.len(),
    );
    expect(
        status,
        S::InvalidArgument,
        "cook_torrance_eval_hits",
        &["hits->t[", "anisotropic"],
    );
    // u outside [0, 1] for the sampler.
    let mut records = good.clone();
    records[3].u[1] = 1.5;
    let mut samples = vec![cook_torrance_sample_result::default(); records.len()];
    let status = unsafe {
        cook_torrance_sample_hits(
            materials.as_ptr(),
            8,
            &record_streams(&records, given),
            samples.as_mut_ptr(),
            records.len(),
        )
    };
    expect(
        status,
        S::InvalidArgument,
        "cook_torrance_sample_hits",
        &["hits->u[3]"],
    );
    assert_eq!(samples[3].weight, cook_torrance_rgb::default());
    assert_eq!(samples[3].pdf, 0.0);
    let n = good[3].n.normalize();
    assert!(
        (Vec3::from(samples[3].l) - n).length() < 1e-6,
        "the unit normal"
    );
}

/// The kernels check the rows they evaluate: a tangent within a hair of the 1e-6 rad limit is
/// rejected by `eval_hits` exactly when `cook_torrance_eval_tangent` rejects it, and the others
/// are its values.
#[test]
fn tangents_at_the_parallel_limit_are_judged_as_per_call() {
    let mut rng = Rng::new(27);
    use support::reference::{add, dot, normalize, scale};
    let material = Material::preset("gold").expect("gold");
    let raw: [cook_torrance_material; 1] = [(&material).into()];
    let count = 700;
    let mut records = records(&mut rng, &raw, count);
    for (k, r) in records.iter_mut().enumerate() {
        // n rotated by θ about an axis perpendicular to it, θ across 1e-6 rad (f64, rounded).
        let n = rng.unit_vector();
        let axis = loop {
            let a = rng.unit_vector();
            let a = add(a, scale(n, -dot(a, n)));
            if dot(a, a) > 1e-3 {
                break normalize(a);
            }
        };
        let theta = 1e-6 * (0.95 + 0.1 * k as f64 / count as f64);
        let t = add(scale(n, theta.cos()), scale(axis, theta.sin()));
        let (l, v) = (direction_above(&mut rng, n), direction_above(&mut rng, n));
        r.n = as_input(&mut rng, n);
        r.t = as_input(&mut rng, t);
        r.l = as_input(&mut rng, l);
        r.v = as_input(&mut rng, v);
        r.roughness_y = 0.0;
    }
    let given = Given {
        t: true,
        ids: false,
        params: false,
    };
    // The per-call judgement first: each call sets the last error.
    let accepted: Vec<bool> = records
        .iter()
        .map(|r| {
            let mut value = cook_torrance_rgb::default();
            let call = unsafe {
                cook_torrance_eval_tangent(
                    &raw[0],
                    r.n.into(),
                    r.t.into(),
                    r.l.into(),
                    r.v.into(),
                    &mut value,
                )
            };
            call == S::Ok
        })
        .collect();
    let rejected: Vec<usize> = (0..count).filter(|&i| !accepted[i]).collect();
    assert!(
        rejected.len() > count / 4 && rejected.len() < 3 * count / 4,
        "the cases straddle the limit: {} rejected",
        rejected.len()
    );
    let (status, out) = eval_hits(&raw, &record_streams(&records, given), count);
    let words = [
        format!("hits->t[{}]", rejected[0]),
        format!("{} invalid elements", rejected.len()),
    ];
    expect(
        status,
        S::InvalidArgument,
        "cook_torrance_eval_hits",
        &words.iter().map(String::as_str).collect::<Vec<_>>(),
    );
    for (i, r) in records.iter().enumerate() {
        if accepted[i] {
            assert_per_call_eval(&material, r, true, out[i]);
        } else {
            assert_eq!(out[i], Vec3::ZERO, "element {i}");
        }
    }
}

#[test]
fn call_errors_write_nothing() {
    let mut rng = Rng::new(25);
    let mut materials = materials(&mut rng);
    let given = Given {
        t: true,
        ids: true,
        params: true,
    };
    let records = records(&mut rng, &materials, 20);
    let hits = record_streams(&records, given);
    let count = records.len();
    let function = "cook_torrance_eval_hits";
    let untouched = |out: &[Vec3]| out.iter().all(|x| *x == Vec3::splat(-1.0));
    let call = |materials: *const cook_torrance_material,
                material_count: usize,
                hits: *const cook_torrance_hits,
                out: *mut cook_torrance_rgb| unsafe {
        cook_torrance_eval_hits(materials, material_count, hits, out, count)
    };
    let mut out = vec![Vec3::splat(-1.0); count];
    let o = out.as_mut_ptr().cast::<cook_torrance_rgb>();
    expect(
        call(null(), 8, &hits, o),
        S::NullPointer,
        function,
        &["materials"],
    );
    expect(
        call(materials.as_ptr(), 8, null(), o),
        S::NullPointer,
        function,
        &["hits"],
    );
    expect(
        call(materials.as_ptr(), 8, &hits, null_mut()),
        S::NullPointer,
        function,
        &["out"],
    );
    expect(
        call(materials.as_ptr(), 0, &hits, o),
        S::InvalidArgument,
        function,
        &["material_count"],
    );
    for (name, strip) in [
        (
            "hits->n",
            (|h: &mut cook_torrance_hits| h.n.data = null()) as fn(&mut _),
        ),
        ("hits->l", |h| h.l.data = null()),
        ("hits->v", |h| h.v.data = null()),
    ] {
        let mut h = hits;
        strip(&mut h);
        expect(
            call(materials.as_ptr(), 8, &h, o),
            S::NullPointer,
            function,
            &[name],
        );
    }
    // Streams a function ignores are not read: no u for eval, no l for sample.
    let mut no_u = hits;
    no_u.u.data = null();
    assert_eq!(
        call(materials.as_ptr(), 8, &no_u, o),
        S::Ok,
        "{}",
        last_error()
    );
    out.fill(Vec3::splat(-1.0));
    let o = out.as_mut_ptr().cast::<cook_torrance_rgb>();
    // An invalid material, used or not.
    let saved = materials[6];
    materials[6].roughness = -1.0;
    expect(
        call(materials.as_ptr(), 8, &hits, o),
        S::InvalidMaterial,
        function,
        &["materials[6]", "roughness"],
    );
    materials[6] = saved;
    materials[6].multiscatter = 7;
    expect(
        call(materials.as_ptr(), 8, &hits, o),
        S::InvalidMaterial,
        function,
        &["materials[6]", "multiscatter"],
    );
    materials[6] = saved;
    // Misaligned data, strides not a multiple of 4, lengths beyond the address space.
    let mut h = hits;
    h.roughness.data = unsafe { h.roughness.data.cast::<u8>().add(1) }.cast();
    expect(
        call(materials.as_ptr(), 8, &h, o),
        S::InvalidArgument,
        function,
        &["hits->roughness", "aligned"],
    );
    let mut h = hits;
    h.diffuse.stride = 6;
    expect(
        call(materials.as_ptr(), 8, &h, o),
        S::InvalidArgument,
        function,
        &["hits->diffuse", "stride"],
    );
    let mut h = hits;
    h.specular.stride = usize::MAX / 4 * 4;
    expect(
        call(materials.as_ptr(), 8, &h, o),
        S::InvalidArgument,
        function,
        &["hits->specular"],
    );
    // out overlapping a stream's bytes, or the materials.
    let mut aliased = records.clone();
    let h = record_streams(&aliased, given);
    let inside = unsafe { aliased.as_mut_ptr().cast::<u8>().add(8) }.cast::<cook_torrance_rgb>();
    expect(
        call(materials.as_ptr(), 8, &h, inside),
        S::InvalidArgument,
        function,
        &["overlaps"],
    );
    expect(
        call(materials.as_ptr(), 8, &hits, materials.as_mut_ptr().cast()),
        S::InvalidArgument,
        function,
        &["overlaps", "materials"],
    );
    assert!(untouched(&out));
    // count == 0 succeeds at once, whatever the pointers.
    assert_eq!(
        unsafe { cook_torrance_eval_hits(null(), 0, null(), null_mut(), 0) },
        S::Ok
    );
}

#[test]
fn version_one_functions_refuse_anisotropic_materials_and_name_the_tangent_function() {
    let m: cook_torrance_material = (&Material {
        roughness: 0.2,
        roughness_y: 0.6,
        ..Material::DEFAULT
    })
        .into();
    let (n, l, v) = (
        cook_torrance_vec3 {
            x: 0.0,
            y: 0.0,
            z: 1.0,
        },
        cook_torrance_vec3 {
            x: 0.3,
            y: 0.0,
            z: 1.0,
        },
        cook_torrance_vec3 {
            x: -0.3,
            y: 0.1,
            z: 1.0,
        },
    );
    let mut rgb = cook_torrance_rgb::default();
    let mut terms = cook_torrance_terms::default();
    let mut p = 0.0f32;
    let mut s = cook_torrance_sample_result::default();
    unsafe {
        expect(
            cook_torrance_eval(&m, n, l, v, &mut rgb),
            S::InvalidArgument,
            "cook_torrance_eval",
            &["cook_torrance_eval_tangent", "roughness_y"],
        );
        expect(
            cook_torrance_eval_terms(&m, n, l, v, &mut terms),
            S::InvalidArgument,
            "cook_torrance_eval_terms",
            &["cook_torrance_eval_terms_tangent"],
        );
        expect(
            cook_torrance_pdf(&m, n, l, v, &mut p),
            S::InvalidArgument,
            "cook_torrance_pdf",
            &["cook_torrance_pdf_tangent"],
        );
        expect(
            cook_torrance_sample(&m, n, v, 0.5, 0.5, 0.5, &mut s),
            S::InvalidArgument,
            "cook_torrance_sample",
            &["cook_torrance_sample_tangent"],
        );
        expect(
            cook_torrance_eval_batch(&m, &n, &l, &v, &mut rgb, 1),
            S::InvalidArgument,
            "cook_torrance_eval_batch",
            &["cook_torrance_eval_hits"],
        );
        assert_eq!(rgb, cook_torrance_rgb::default(), "nothing written");
        // With a tangent they work, and a bad tangent is an invalid argument naming t.
        assert_eq!(cook_torrance_eval_tangent(&m, n, l, l, v, &mut rgb), S::Ok);
        assert!(rgb.r > 0.0);
        assert_eq!(
            cook_torrance_eval_terms_tangent(&m, n, l, l, v, &mut terms),
            S::Ok
        );
        assert_eq!(cook_torrance_pdf_tangent(&m, n, l, l, v, &mut p), S::Ok);
        assert!(p > 0.0);
        assert_eq!(
            cook_torrance_sample_tangent(&m, n, l, v, 0.9, 0.3, 0.6, &mut s),
            S::Ok
        );
        assert!(s.pdf > 0.0);
        let zero = cook_torrance_vec3::default();
        let nan = cook_torrance_vec3 {
            x: f32::NAN,
            y: 0.0,
            z: 0.0,
        };
        let parallel = cook_torrance_vec3 {
            x: 0.0,
            y: 0.0,
            z: -2.0,
        };
        for t in [zero, nan, parallel] {
            expect(
                cook_torrance_eval_tangent(&m, n, t, l, v, &mut rgb),
                S::InvalidArgument,
                "cook_torrance_eval_tangent",
                &["t "],
            );
            expect(
                cook_torrance_pdf_tangent(&m, n, t, l, v, &mut p),
                S::InvalidArgument,
                "cook_torrance_pdf_tangent",
                &["t "],
            );
            expect(
                cook_torrance_sample_tangent(&m, n, t, v, 0.5, 0.5, 0.5, &mut s),
                S::InvalidArgument,
                "cook_torrance_sample_tangent",
                &["t "],
            );
        }
    }
}

#[test]
fn abi_two_material_fields_are_validated() {
    let base = Material::DEFAULT;
    let cases: [(Material, &str); 5] = [
        (
            Material {
                roughness_y: -0.1,
                ..base
            },
            "roughness_y",
        ),
        (
            Material {
                roughness_y: f32::NAN,
                ..base
            },
            "roughness_y",
        ),
        (
            Material {
                distribution: Distribution::BlinnPhong,
                roughness_y: 0.5,
                ..base
            },
            "roughness_y",
        ),
        (
            Material {
                multiscatter: model::Multiscatter::Scale,
                distribution: Distribution::BlinnPhong,
                ..base
            },
            "multiscatter",
        ),
        (
            Material {
                form: model::Form::Lecture,
                multiscatter: model::Multiscatter::Lobe,
                ..base
            },
            "multiscatter",
        ),
    ];
    for (m, field) in cases {
        let raw: cook_torrance_material = (&m).into();
        expect(
            unsafe { cook_torrance_material_validate(&raw) },
            S::InvalidMaterial,
            "cook_torrance_material_validate",
            &[field],
        );
    }
    let mut raw: cook_torrance_material = (&base).into();
    raw.multiscatter = 3;
    expect(
        unsafe { cook_torrance_material_validate(&raw) },
        S::InvalidMaterial,
        "cook_torrance_material_validate",
        &["multiscatter = 3"],
    );
    // Valid: 0 (isotropic), equal to roughness, and Blinn–Phong with roughness_y = roughness.
    for m in [
        Material {
            roughness_y: 0.0,
            ..base
        },
        Material {
            roughness_y: 0.7,
            ..base
        },
        Material {
            distribution: Distribution::BlinnPhong,
            roughness_y: base.roughness,
            ..base
        },
    ] {
        let raw: cook_torrance_material = (&m).into();
        assert_eq!(
            unsafe { cook_torrance_material_validate(&raw) },
            S::Ok,
            "{}",
            last_error()
        );
    }
    let mut d = cook_torrance_material::from(&base);
    d.roughness_y = 9.0;
    assert_eq!(unsafe { cook_torrance_material_default(&mut d) }, S::Ok);
    assert_eq!(
        (d.roughness_y, d.multiscatter),
        (0.0, COOK_TORRANCE_MULTISCATTER_NONE)
    );
}

/// Where the property test puts a stream: a field of a shared hit record, an array of its own
/// with `pad` unused words after each element, or one value for every element (stride 0).
#[derive(Clone, Copy, Debug)]
enum Layout {
    Record,
    Array { pad: usize },
    Repeated,
}

/// The fields of [`Record`] a stream can carry, in the order of `cook_torrance_hits`.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Field {
    N,
    T,
    L,
    V,
    MaterialId,
    Roughness,
    RoughnessY,
    Diffuse,
    Specular,
    U,
}

const FIELDS: [Field; 10] = [
    Field::N,
    Field::T,
    Field::L,
    Field::V,
    Field::MaterialId,
    Field::Roughness,
    Field::RoughnessY,
    Field::Diffuse,
    Field::Specular,
    Field::U,
];

impl Field {
    /// The offset and size of the field in [`Record`].
    fn place(self) -> (usize, usize) {
        use std::mem::offset_of;
        match self {
            Field::N => (offset_of!(Record, n), 12),
            Field::T => (offset_of!(Record, t), 12),
            Field::L => (offset_of!(Record, l), 12),
            Field::V => (offset_of!(Record, v), 12),
            Field::MaterialId => (offset_of!(Record, material_id), 4),
            Field::Roughness => (offset_of!(Record, roughness), 4),
            Field::RoughnessY => (offset_of!(Record, roughness_y), 4),
            Field::Diffuse => (offset_of!(Record, diffuse), 12),
            Field::Specular => (offset_of!(Record, specular), 12),
            Field::U => (offset_of!(Record, u), 12),
        }
    }

    /// Copies this field of `from` into `to`.
    fn copy(self, from: &Record, to: &mut Record) {
        let (offset, size) = self.place();
        // SAFETY: a field of two distinct records, in bounds.
        unsafe {
            let from = (from as *const Record).cast::<u8>().add(offset);
            let to = (to as *mut Record).cast::<u8>().add(offset);
            std::ptr::copy_nonoverlapping(from, to, size);
        }
    }

    /// The stream of this field in `hits`.
    fn stream(self, hits: &mut cook_torrance_hits) -> &mut cook_torrance_stream {
        let h = hits;
        match self {
            Field::N => &mut h.n,
            Field::T => &mut h.t,
            Field::L => &mut h.l,
            Field::V => &mut h.v,
            Field::MaterialId => &mut h.material_id,
            Field::Roughness => &mut h.roughness,
            Field::RoughnessY => &mut h.roughness_y,
            Field::Diffuse => &mut h.diffuse,
            Field::Specular => &mut h.specular,
            Field::U => &mut h.u,
        }
    }
}

/// Lays the fields of `records` out as `layouts` says (None: the stream is not given) in
/// 4-byte-aligned buffers, which the returned streams point into: the fields laid out as
/// `Record` share one record of their own, one word longer than they need.
fn lay_out(
    records: &[Record],
    layouts: &[Option<Layout>; 10],
) -> (Vec<Vec<u32>>, cook_torrance_hits) {
    let count = records.len();
    let mut record_size = 4;
    let mut places = [(0usize, 0usize, 0usize); 10]; // (buffer, offset, stride)
    let mut buffers = vec![Vec::new()];
    for (k, (field, layout)) in FIELDS.iter().zip(layouts).enumerate() {
        let size = field.place().1;
        places[k] = match layout {
            None => continue,
            Some(Layout::Record) => {
                record_size += size;
                (0, record_size - size, 0)
            }
            Some(Layout::Array { pad }) => {
                buffers.push(vec![0u32; (count.max(1) * (size / 4 + pad)).max(1)]);
                (buffers.len() - 1, 0, size + 4 * pad)
            }
            Some(Layout::Repeated) => {
                buffers.push(vec![0u32; size / 4]);
                (buffers.len() - 1, 0, 0)
            }
        };
    }
    buffers[0] = vec![0u32; count.max(1) * record_size / 4];
    for (place, layout) in places.iter_mut().zip(layouts) {
        if let Some(Layout::Record) = layout {
            place.2 = record_size;
        }
    }
    let mut hits = cook_torrance_hits {
        n: NOT_GIVEN,
        t: NOT_GIVEN,
        l: NOT_GIVEN,
        v: NOT_GIVEN,
        material_id: NOT_GIVEN,
        roughness: NOT_GIVEN,
        roughness_y: NOT_GIVEN,
        diffuse: NOT_GIVEN,
        specular: NOT_GIVEN,
        u: NOT_GIVEN,
    };
    for (k, (field, layout)) in FIELDS.iter().zip(layouts).enumerate() {
        if layout.is_none() {
            continue;
        }
        let (buffer, offset, stride) = places[k];
        let (from, size) = field.place();
        let base = buffers[buffer].as_mut_ptr().cast::<u8>();
        let written = if stride == 0 { count.min(1) } else { count };
        for (i, r) in records.iter().take(written).enumerate() {
            // SAFETY: the buffer holds `written` elements of `stride` bytes from `offset`.
            unsafe {
                let src = (r as *const Record).cast::<u8>().add(from);
                std::ptr::copy_nonoverlapping(src, base.add(offset + i * stride), size);
            }
        }
        // SAFETY: in bounds of the buffer (offset < its length).
        *field.stream(&mut hits) = stream(unsafe { base.add(offset) }, stride);
    }
    (buffers, hits)
}

/// An element error the property test may plant.
#[derive(Clone, Copy, Debug)]
enum Planted {
    ZeroNormal,
    NanView,
    IdOutOfRange,
    NegativeRoughness,
}

fn layout_strategy() -> impl Strategy<Value = Layout> {
    prop_oneof![
        Just(Layout::Record),
        (0usize..3).prop_map(|pad| Layout::Array { pad }),
        Just(Layout::Repeated),
    ]
}

fn planted_strategy() -> impl Strategy<Value = Planted> {
    prop_oneof![
        Just(Planted::ZeroNormal),
        Just(Planted::NanView),
        Just(Planted::IdOutOfRange),
        Just(Planted::NegativeRoughness),
    ]
}

/// How the material ids of [`check_random_streams`]'s records are arranged.
#[derive(Clone, Copy, Debug)]
enum Ids {
    /// Each record's own, random.
    Random,
    /// Sorted, in runs of one id.
    Sorted,
    /// One id for every record.
    Single,
}

/// Runs the three `_hits` functions on random records laid out as `layouts` and checks every
/// element against the per-call functions, and every element error.
fn check_random_streams(
    seed: u64,
    count: usize,
    layouts: [Option<Layout>; 10],
    spoil: Option<(Planted, usize)>,
    ids: Ids,
) {
    let mut rng = Rng::new(seed);
    let mut materials = materials(&mut rng);
    let mut records = records(&mut rng, &materials, count);
    match ids {
        Ids::Random => {}
        // Runs of one id long enough to be read in order (from 8 × 64 elements on).
        Ids::Sorted => records.sort_by_key(|r| r.material_id),
        Ids::Single => {
            let id = records.first().map_or(0, |r| r.material_id);
            let blinn = materials[id as usize].distribution == Distribution::BlinnPhong as u32;
            for r in &mut records {
                r.material_id = id;
                // Blinn–Phong stays isotropic, as `records` makes it.
                if blinn {
                    r.roughness_y = 0.0;
                }
            }
        }
    }
    let given = |f: Field| layouts[f as usize].is_some();
    if !given(Field::T) {
        isotropic(&mut materials, &mut records);
    }
    // What each element sees: repeated values, material 0 without ids, each material's own
    // field where its stream is not given.
    for field in FIELDS {
        if matches!(layouts[field as usize], Some(Layout::Repeated)) && count > 0 {
            let first = records[0];
            records.iter_mut().for_each(|r| field.copy(&first, r));
        }
    }
    for r in &mut records {
        if !given(Field::MaterialId) {
            r.material_id = 0;
        }
        let m = validated(&materials[r.material_id as usize]);
        if !given(Field::Roughness) {
            r.roughness = m.roughness;
        }
        if !given(Field::RoughnessY) {
            r.roughness_y = m.roughness_y;
        }
        if !given(Field::Diffuse) {
            r.diffuse = m.diffuse;
        }
        if !given(Field::Specular) {
            r.specular = m.specular;
        }
    }
    // The planted error, where its stream is given (on a repeated stream it spoils everyone).
    let mut spoiled = vec![false; count];
    if let Some((kind, at)) = spoil.filter(|_| count > 0) {
        let at = at % count;
        let field = match kind {
            Planted::ZeroNormal => Field::N,
            Planted::NanView => Field::V,
            Planted::IdOutOfRange => Field::MaterialId,
            Planted::NegativeRoughness => Field::Roughness,
        };
        if given(field) {
            let repeated = matches!(layouts[field as usize], Some(Layout::Repeated));
            for (i, r) in records.iter_mut().enumerate() {
                if i == at || repeated {
                    match kind {
                        Planted::ZeroNormal => r.n = Vec3::ZERO,
                        Planted::NanView => r.v.y = f32::NAN,
                        Planted::IdOutOfRange => r.material_id = materials.len() as u32,
                        Planted::NegativeRoughness => r.roughness = -1.0,
                    }
                    spoiled[i] = true;
                }
            }
        }
    }
    // Blinn–Phong with a streamed roughness_y of another element is an element error too.
    let substituted: Vec<Option<Material>> = records
        .iter()
        .zip(&spoiled)
        .map(|(r, &bad)| {
            let all = Given {
                t: true,
                ids: true,
                params: true,
            };
            let m = (!bad).then(|| substituted(&materials, r, all))?;
            let anisotropic = m.roughness_y > 0.0 && m.roughness_y != m.roughness;
            (!(m.distribution == Distribution::BlinnPhong && anisotropic)).then_some(m)
        })
        .collect();
    let first_bad = substituted.iter().position(Option::is_none);

    let (_buffers, hits) = lay_out(&records, &layouts);
    let check = |status: S, name: &str| match first_bad {
        None => assert_eq!(status, S::Ok, "{name}: {}", last_error()),
        Some(i) => expect(
            status,
            S::InvalidArgument,
            &format!("cook_torrance_{name}_hits"),
            &[&format!("[{i}]")],
        ),
    };
    let (status, out) = eval_hits(&materials, &hits, count);
    check(status, "eval");
    let (m, k) = (materials.as_ptr(), materials.len());
    let mut pdf = vec![-1.0f32; count];
    check(
        unsafe { cook_torrance_pdf_hits(m, k, &hits, pdf.as_mut_ptr(), count) },
        "pdf",
    );
    let mut samples = vec![cook_torrance_sample_result::default(); count];
    check(
        unsafe { cook_torrance_sample_hits(m, k, &hits, samples.as_mut_ptr(), count) },
        "sample",
    );
    for (i, m) in substituted.iter().enumerate() {
        match m {
            Some(m) => {
                assert_per_call_eval(m, &records[i], given(Field::T), out[i]);
                assert_per_call_pdf_and_sample(
                    m,
                    &records[i],
                    given(Field::T),
                    pdf[i],
                    &samples[i],
                );
            }
            None => {
                assert_eq!(out[i], Vec3::ZERO, "element {i}");
                assert_eq!(pdf[i], 0.0, "element {i}");
                assert_eq!(
                    (samples[i].weight, samples[i].pdf),
                    (cook_torrance_rgb::default(), 0.0)
                );
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    /// Random streams: every layout of every field (record fields, padded arrays, stride 0),
    /// optional streams given or not, random, sorted or single ids and counts across chunk
    /// boundaries, and now and then an element error.
    #[test]
    fn random_streams_strides_and_ids(
        seed in any::<u64>(),
        count in prop_oneof![0usize..40, 240usize..600],
        required in proptest::array::uniform4(layout_strategy()),
        optional in proptest::array::uniform6(proptest::option::of(layout_strategy())),
        spoil in proptest::option::weighted(0.3, (planted_strategy(), any::<usize>())),
        ids in prop_oneof![Just(Ids::Random), Just(Ids::Sorted), Just(Ids::Single)],
    ) {
        let [n, l, v, u] = required;
        let [t, material_id, roughness, roughness_y, diffuse, specular] = optional;
        let layouts = [
            Some(n), t, Some(l), Some(v), material_id, roughness, roughness_y, diffuse,
            specular, Some(u),
        ];
        check_random_streams(seed, count, layouts, spoil, ids);
    }
}

/// Anonymous memory holding one stream whose last value ends where a page that faults when
/// touched begins: a read beyond the stream's bytes (from `data` to the end of the last value)
/// crashes the test.
struct Guarded {
    mapping: *mut c_void,
    len: usize,
    data: *const u8,
    stride: usize,
}

impl Guarded {
    /// `values` laid out `stride` bytes apart (stride 0: the first value alone).
    fn new<T: Copy>(values: &[T], stride: usize) -> Self {
        // SAFETY: sysconf has no preconditions.
        let page = usize::try_from(unsafe { libc::sysconf(libc::_SC_PAGESIZE) }).unwrap();
        let span = (values.len() - 1) * stride + size_of::<T>();
        let len = (span.div_ceil(page) + 1) * page;
        // SAFETY: a new private anonymous mapping, then the protection of its last page.
        let mapping = unsafe {
            libc::mmap(
                null_mut(),
                len,
                libc::PROT_READ | libc::PROT_WRITE,
                libc::MAP_PRIVATE | libc::MAP_ANONYMOUS,
                -1,
                0,
            )
        };
        assert_ne!(mapping, libc::MAP_FAILED);
        let guard = unsafe { mapping.cast::<u8>().add(len - page) };
        assert_eq!(
            unsafe { libc::mprotect(guard.cast(), page, libc::PROT_NONE) },
            0
        );
        let data = unsafe { guard.sub(span) };
        let written = if stride == 0 { 1 } else { values.len() };
        for (i, value) in values.iter().take(written).enumerate() {
            // SAFETY: value i spans data + i·stride .. + size, within the writable pages.
            unsafe { data.add(i * stride).cast::<T>().write_unaligned(*value) };
        }
        Self {
            mapping,
            len,
            data,
            stride,
        }
    }

    fn stream(&self) -> cook_torrance_stream {
        stream(self.data, self.stride)
    }
}

impl Drop for Guarded {
    fn drop(&mut self) {
        // SAFETY: the mapping of `new`, unmapped once.
        assert_eq!(unsafe { libc::munmap(self.mapping, self.len) }, 0);
    }
}

/// What eval_hits, pdf_hits and sample_hits give for `hits`.
fn all_three(
    materials: &[cook_torrance_material],
    hits: &cook_torrance_hits,
    count: usize,
) -> [(S, Vec<u32>); 3] {
    let (s, value) = eval_hits(materials, hits, count);
    let mut pdf = vec![-1.0f32; count];
    let mut samples = vec![cook_torrance_sample_result::default(); count];
    let (p, q) = unsafe {
        (
            cook_torrance_pdf_hits(
                materials.as_ptr(),
                materials.len(),
                hits,
                pdf.as_mut_ptr(),
                count,
            ),
            cook_torrance_sample_hits(
                materials.as_ptr(),
                materials.len(),
                hits,
                samples.as_mut_ptr(),
                count,
            ),
        )
    };
    let sample_bits = samples
        .iter()
        .flat_map(|x| {
            [
                x.l.x, x.l.y, x.l.z, x.weight.r, x.weight.g, x.weight.b, x.pdf,
            ]
            .map(f32::to_bits)
            .into_iter()
            .chain([x.lobe])
        })
        .collect();
    [
        (s, bits(&value).concat()),
        (p, pdf.iter().map(|x| x.to_bits()).collect()),
        (q, sample_bits),
    ]
}

#[test]
fn streams_are_read_within_their_bytes_only() {
    // The readers load a vector with the four bytes after it where those are the stream's: each
    // stream here ends at a page that faults, and the results equal those of plain arrays.
    let mut rng = Rng::new(31);
    let given = Given {
        t: true,
        ids: true,
        params: true,
    };
    // Counts with tails of every length, one beyond a window of 2048; strides of the values'
    // size (adjacent), of records, and 0.
    for (count, extra) in [(301, 0), (300, 4), (2500, 28), (37, 60), (64, 0)] {
        let (materials, mut records) = valid_case(&mut rng, given, count);
        for ids in ["random", "sorted", "one"] {
            match ids {
                "sorted" => records.sort_by_key(|r| r.material_id),
                "one" => {
                    let id = records[count - 1].material_id;
                    records.iter_mut().for_each(|r| r.material_id = id);
                }
                _ => {}
            }
            let arrays = Arrays::of(&records);
            let expected = all_three(&materials, &arrays.streams(given), count);
            let first = all_three(&materials, &Arrays::of(&records[..1]).streams(given), 1);
            for stride_zero in [false, true] {
                let stride = |size: usize| if stride_zero { 0 } else { size + extra };
                let g = |values: &[Vec3]| Guarded::new(values, stride(12));
                let streams = (
                    [&arrays.n, &arrays.t, &arrays.l, &arrays.v].map(|values| g(values)),
                    [&arrays.diffuse, &arrays.specular].map(|values| g(values)),
                    Guarded::new(&arrays.ids, stride(4)),
                    [&arrays.roughness, &arrays.roughness_y]
                        .map(|values| Guarded::new(values, stride(4))),
                    Guarded::new(&arrays.u, stride(12)),
                );
                let ([n, t, l, v], [diffuse, specular], id, [roughness, roughness_y], u) = &streams;
                let hits = cook_torrance_hits {
                    n: n.stream(),
                    t: t.stream(),
                    l: l.stream(),
                    v: v.stream(),
                    material_id: id.stream(),
                    roughness: roughness.stream(),
                    roughness_y: roughness_y.stream(),
                    diffuse: diffuse.stream(),
                    specular: specular.stream(),
                    u: u.stream(),
                };
                let got = all_three(&materials, &hits, count);
                if stride_zero {
                    // Every element is element 0: its results, repeated.
                    for ((s, values), (s0, one)) in got.iter().zip(&first) {
                        assert_eq!(s, s0, "{count} {extra} {ids}");
                        assert!(values.chunks(one.len()).all(|c| c == one.as_slice()));
                    }
                } else {
                    assert!(got == expected, "{count} {extra} {ids}");
                }
            }
        }
    }
}
