//! The vectorized kernels: every instruction-set path this CPU supports gives, bit for bit,
//! what the scalar model gives, for every form × distribution × masking × Fresnel (grey and
//! coloured indices), in both layouts, with the tails of lengths that are not a multiple of any
//! vector width; and the branch-free `exp`/`ln`/`ln_1p` that make vectorization possible are
//! accurate.

mod support;

use cook_torrance::batch::kernel::{self, Directions, Isa, Values};
use cook_torrance::model::math::{EXP_FLUSH, exp, ln, ln_1p};
use cook_torrance::model::{self, Flags, Material};
use glam::Vec3;
use support::reference as r;
use support::rng::Rng;
use support::soa::{slices, slices_mut, split_vec3};

fn materials() -> Vec<Material> {
    support::combinations::all()
        .enumerate()
        .map(|(k, (form, distribution, masking, fresnel))| Material {
            form,
            distribution,
            masking,
            fresnel,
            flags: if k % 3 == 0 {
                Flags::TWO_SIDED
            } else {
                Flags::NONE
            },
            roughness: 0.05 + 0.01 * (k % 40) as f32,
            roughness2: 0.6,
            weight2: if k % 2 == 0 { 0.0 } else { 0.3 },
            // Every other material has a grey index, which gets kernels of its own.
            eta: if k % 4 < 2 {
                Vec3::new(0.2, 1.5, 2.4)
            } else {
                Vec3::splat(1.7)
            },
            k: if k % 4 < 2 {
                Vec3::new(3.0, 0.0, 1.0)
            } else {
                Vec3::splat(0.4)
            },
            ..Material::DEFAULT
        })
        .collect()
}

#[test]
fn every_supported_path_equals_the_scalar_model_bit_for_bit() {
    let mut rng = Rng::new(42);
    let count = 1000 + 37; // a tail for every vector width
    let dir = |rng: &mut Rng| r::to_f32(r::scale(rng.unit_vector(), rng.log_range(0.1, 10.0)));
    let mut n: Vec<Vec3> = (0..count).map(|_| dir(&mut rng)).collect();
    let mut l: Vec<Vec3> = (0..count).map(|_| dir(&mut rng)).collect();
    let v: Vec<Vec3> = (0..count).map(|_| dir(&mut rng)).collect();
    // Invalid elements among them.
    n[5] = Vec3::ZERO;
    n[700] = Vec3::new(f32::NAN, 0.0, 1.0);
    // A NaN with its sign bit set, and an infinity.
    l[301] = Vec3::new(-f32::NAN, 0.0, 1.0);
    l[302] = Vec3::new(0.0, f32::NEG_INFINITY, 1.0);
    let supported: Vec<Isa> = Isa::ALL.into_iter().filter(|i| i.is_supported()).collect();
    eprintln!(
        "paths tested: {:?} (active: {})",
        supported,
        kernel::active().name()
    );
    for m in materials() {
        let want: Vec<Vec3> = (0..count)
            .map(|i| {
                if [5, 301, 302, 700].contains(&i) {
                    Vec3::ZERO
                } else {
                    model::eval(&m, n[i], l[i], v[i])
                }
            })
            .collect();
        for &isa in &supported {
            for len in [count, 1, 7, 17, 33] {
                let k = kernel::select(isa, &m);
                let (n, l, v) = (&n[..len], &l[..len], &v[..len]);
                let mut out = vec![Vec3::splat(-1.0); len];
                let aos = Directions::Aos { n, l, v };
                let invalid = unsafe { k(&m, aos, Values::Aos(&mut out)) };
                let (sn, sl, sv) = (split_vec3(n), split_vec3(l), split_vec3(v));
                let mut rgb = split_vec3(&vec![Vec3::splat(-1.0); len]);
                let soa = Directions::Soa {
                    n: slices(&sn),
                    l: slices(&sl),
                    v: slices(&sv),
                };
                let soa_invalid = unsafe { k(&m, soa, Values::Soa(slices_mut(&mut rgb))) };
                let want_invalid = (0..len).filter(|i| [5, 301, 302, 700].contains(i)).count();
                assert_eq!((invalid, soa_invalid), (want_invalid, want_invalid));
                for i in 0..len {
                    let want = want[i].to_array().map(f32::to_bits);
                    assert_eq!(
                        out[i].to_array().map(f32::to_bits),
                        want,
                        "{isa:?} {m:?} element {i}"
                    );
                    let soa = [rgb[0][i], rgb[1][i], rgb[2][i]].map(f32::to_bits);
                    assert_eq!(soa, want, "SoA, {isa:?} {m:?} element {i}");
                }
            }
        }
    }
}

#[test]
fn the_environment_variable_names_the_path() {
    let want = std::env::var("COOK_TORRANCE_ISA").ok();
    let active = kernel::active();
    match want
        .as_deref()
        .and_then(|w| Isa::ALL.into_iter().find(|i| i.name() == w))
    {
        Some(isa) if isa.is_supported() => assert_eq!(active, isa),
        _ => assert_eq!(
            active,
            Isa::ALL
                .into_iter()
                .rev()
                .find(|i| i.is_supported())
                .unwrap()
        ),
    }
    let name = unsafe { std::ffi::CStr::from_ptr(cook_torrance::ffi::cook_torrance_isa_name()) };
    assert_eq!(name.to_str().unwrap(), active.name());
}

/// Distance in units in the last place between two positive floats.
fn ulps(a: f32, b: f64) -> f64 {
    let b32 = b as f32;
    (a.to_bits() as i64 - b32.to_bits() as i64).abs() as f64
}

#[test]
fn exp_ln_and_ln_1p_are_accurate() {
    let mut worst = [0.0f64; 3];
    for i in 0..200_000 {
        let t = i as f64 / 200_000.0;
        let x = EXP_FLUSH as f64 + t * (88.0 - EXP_FLUSH as f64);
        worst[0] = worst[0].max(ulps(exp(x as f32), (x as f32 as f64).exp()));
        let y = (t * 80.0 - 40.0).exp2(); // 2^-40 .. 2^40
        worst[1] = worst[1].max(
            (ln(y as f32) as f64 - (y as f32 as f64).ln()).abs()
                / (y as f32 as f64).ln().abs().max(1e-3),
        );
        let z = -0.75 + 1.5 * t; // ln_1p on (−0.75, 0.75), and tiny arguments
        for z in [z, z * 1e-6] {
            let want = (z as f32 as f64).ln_1p();
            worst[2] = worst[2].max((ln_1p(z as f32) as f64 - want).abs() / want.abs().max(1e-30));
        }
    }
    assert!(worst[0] <= 2.0, "exp: {} ulp", worst[0]);
    assert!(worst[1] <= 3e-7, "ln: relative {}", worst[1]);
    assert!(worst[2] <= 3e-7, "ln_1p: relative {}", worst[2]);
    assert_eq!(exp(EXP_FLUSH - 1.0), 0.0);
    assert_eq!(exp(100.0), f32::INFINITY);
    assert!(
        (ln(f32::from_bits(1)) as f64 - (f32::from_bits(1) as f64).ln()).abs() < 1e-5,
        "subnormal"
    );
}

#[test]
fn indexed_batches_with_random_sorted_and_large_ids_equal_single_evaluations() {
    use cook_torrance::batch::eval_indexed;
    let mats = materials();
    let mut rng = Rng::new(7);
    // Three chunks of the indexed batch (2048 elements each), the last one partial.
    let count = 2 * 2048 + 777;
    let dir = |rng: &mut Rng| r::to_f32(rng.unit_vector());
    let n: Vec<Vec3> = (0..count).map(|_| dir(&mut rng)).collect();
    let l: Vec<Vec3> = (0..count).map(|_| dir(&mut rng)).collect();
    let v: Vec<Vec3> = (0..count).map(|_| dir(&mut rng)).collect();
    let random_few: Vec<u32> = (0..count).map(|_| rng.below(8) as u32).collect();
    let sorted: Vec<u32> = (0..count).map(|i| (i * 8 / count) as u32).collect();
    let random_many: Vec<u32> = (0..count)
        .map(|_| rng.below(mats.len() + 3) as u32)
        .collect();
    // Runs of about 66 elements, evaluated in place; the last two ids are out of range.
    let sorted_many: Vec<u32> = (0..count)
        .map(|i| (i * (mats.len() + 2) / count) as u32)
        .collect();
    let one_id = vec![3; count];
    for ids in [random_few, sorted, random_many, sorted_many, one_id] {
        let mut out = vec![Vec3::splat(-1.0); count];
        let result = eval_indexed(&mats, &ids, &n, &l, &v, &mut out);
        let bad: Vec<usize> = (0..count)
            .filter(|&i| ids[i] as usize >= mats.len())
            .collect();
        match result {
            Ok(()) => assert!(bad.is_empty()),
            Err(e) => assert_eq!(
                (e.first, e.argument, e.count),
                (bad[0], "material_ids", bad.len())
            ),
        }
        for i in 0..count {
            let want = mats
                .get(ids[i] as usize)
                .map_or(Vec3::ZERO, |m| model::eval(m, n[i], l[i], v[i]));
            assert_eq!(out[i], want, "element {i}, id {}", ids[i]);
        }
    }
}
