//! Arbitrary bit patterns for every float of the vectors and the material, through the C entry
//! points: never a panic or undefined behaviour; either a status code or finite, non-negative
//! results.

use cook_torrance::ffi::*;
use cook_torrance::model::{Field, FieldKind, Material};
use proptest::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// How many single evaluations reached the formulas (reported by the last test).
static EVALUATED: AtomicUsize = AtomicUsize::new(0);

/// Any float: arbitrary bits (NaN, infinities, subnormals, negatives), non-negative bits, and
/// the edges a renderer produces.
fn float() -> impl Strategy<Value = f32> {
    prop_oneof![
        any::<u32>().prop_map(f32::from_bits),
        any::<u32>().prop_map(|b| f32::from_bits(b & 0x7fff_ffff)),
        0.0f32..4.0,
        prop::sample::select(vec![
            0.0,
            -0.0,
            1.0,
            f32::MIN_POSITIVE,
            1e-30,
            1e-7,
            1e30,
            f32::MAX
        ]),
    ]
}

/// A material float: usually non-negative (so that many materials pass validation and reach
/// the formulas), sometimes anything.
fn field() -> impl Strategy<Value = f32> {
    prop_oneof![
        1 => float(),
        3 => any::<u32>().prop_map(|b| f32::from_bits(b & 0x7f7f_ffff)),
        3 => 0.0f32..4.0,
    ]
}

fn rgb() -> impl Strategy<Value = cook_torrance_rgb> {
    (field(), field(), field()).prop_map(|(r, g, b)| cook_torrance_rgb { r, g, b })
}

fn vec3() -> impl Strategy<Value = cook_torrance_vec3> {
    (float(), float(), float()).prop_map(|(x, y, z)| cook_torrance_vec3 { x, y, z })
}

/// Mostly known enumerations, sometimes any integer.
fn enumeration() -> impl Strategy<Value = u32> {
    prop_oneof![12 => 0u32..3, 1 => any::<u32>()]
}

/// The 4-byte words of the field `of`: enumerations and flags mostly known, floats mostly
/// in range (`weight2`, a fraction, mostly in [0, 1)).
fn field_words(of: Field) -> BoxedStrategy<Vec<u32>> {
    match of.kind {
        FieldKind::Enum => enumeration().prop_map(|e| vec![e]).boxed(),
        FieldKind::Flags => prop_oneof![12 => 0u32..2, 1 => any::<u32>()]
            .prop_map(|f| vec![f])
            .boxed(),
        FieldKind::Float if of.name == "weight2" => prop_oneof![6 => 0.0f32..1.0, 1 => field()]
            .prop_map(|x| vec![x.to_bits()])
            .boxed(),
        FieldKind::Float => field().prop_map(|x| vec![x.to_bits()]).boxed(),
        FieldKind::Rgb => rgb()
            .prop_map(|c| vec![c.r.to_bits(), c.g.to_bits(), c.b.to_bits()])
            .boxed(),
    }
}

/// A material with every field of `Material::FIELDS` drawn by its kind: a new field is fuzzed
/// without an edit here.
fn material() -> impl Strategy<Value = cook_torrance_material> {
    let fields: Vec<_> = Material::FIELDS.iter().map(|&f| field_words(f)).collect();
    (fields, 0u8..4).prop_map(|(values, abi2)| {
        let mut words = [0u32; size_of::<cook_torrance_material>() / 4];
        for (field, value) in Material::FIELDS.iter().zip(values) {
            let at = field.offset / 4;
            words[at..at + value.len()].copy_from_slice(&value);
        }
        // SAFETY: cook_torrance_material is plain data of u32 and f32 words, every bit pattern
        // a value; the words array has its size and at least its alignment.
        let mut m = unsafe {
            std::mem::transmute::<
                [u32; size_of::<cook_torrance_material>() / 4],
                cook_torrance_material,
            >(words)
        };
        // Three materials in four keep the ABI 2 fields at their defaults, which the version 1
        // functions fuzzed here accept (anisotropy and multiscatter are refused by them).
        if abi2 != 0 {
            (m.roughness_y, m.multiscatter) = (0.0, COOK_TORRANCE_MULTISCATTER_NONE);
        }
        m
    })
}

fn sane(c: cook_torrance_rgb) -> bool {
    [c.r, c.g, c.b].iter().all(|x| x.is_finite() && *x >= 0.0)
}

const KNOWN: [cook_torrance_status; 4] = [
    cook_torrance_status::Ok,
    cook_torrance_status::InvalidArgument,
    cook_torrance_status::InvalidMaterial,
    cook_torrance_status::NullPointer,
];

proptest! {
    #![proptest_config(ProptestConfig { cases: 6000, ..ProptestConfig::default() })]

    #[test]
    fn single_evaluation_never_misbehaves(m in material(), n in vec3(), l in vec3(), v in vec3()) {
        let mut out = cook_torrance_rgb { r: -1.0, g: -1.0, b: -1.0 };
        let status = unsafe { cook_torrance_eval(&m, n, l, v, &mut out) };
        if status == cook_torrance_status::Ok {
            EVALUATED.fetch_add(1, Ordering::Relaxed);
        }
        prop_assert!(KNOWN.contains(&status));
        if status == cook_torrance_status::Ok {
            prop_assert!(sane(out), "{out:?}");
        } else {
            prop_assert_eq!(out.r, -1.0);
        }
        let mut t = cook_torrance_terms::default();
        let status_terms = unsafe { cook_torrance_eval_terms(&m, n, l, v, &mut t) };
        prop_assert_eq!(status_terms, status);
        if status == cook_torrance_status::Ok {
            let all = [t.n_dot_l, t.n_dot_v, t.n_dot_h, t.v_dot_h, t.d, t.g];
            prop_assert!(all.iter().all(|x| x.is_finite()), "{t:?}");
            prop_assert!(t.d >= 0.0 && (0.0..=1.0).contains(&t.g), "{t:?}");
            prop_assert!(sane(t.f) && sane(t.specular) && sane(t.diffuse), "{t:?}");
        }
    }

    #[test]
    fn sampling_never_misbehaves(m in material(), n in vec3(), v in vec3(), l in vec3(), u in (field(), field(), field())) {
        let mut out = cook_torrance_sample_result::default();
        let status = unsafe { cook_torrance_sample(&m, n, v, u.0, u.1, u.2, &mut out) };
        prop_assert!(KNOWN.contains(&status));
        if status == cook_torrance_status::Ok {
            prop_assert!(out.pdf.is_finite() && out.pdf >= 0.0, "{out:?}");
            prop_assert!(sane(out.weight), "{out:?}");
            // A failed sample has no weight.
            prop_assert!(out.pdf > 0.0 || out.weight == cook_torrance_rgb::default(), "{out:?}");
        }
        let mut p = 0.0f32;
        let status = unsafe { cook_torrance_pdf(&m, n, l, v, &mut p) };
        prop_assert!(KNOWN.contains(&status));
        if status == cook_torrance_status::Ok {
            prop_assert!(p.is_finite() && p >= 0.0, "{p}");
        }
    }

    #[test]
    fn batches_never_misbehave(m in material(), dirs in prop::collection::vec((vec3(), vec3(), vec3()), 1..12)) {
        let n: Vec<_> = dirs.iter().map(|d| d.0).collect();
        let l: Vec<_> = dirs.iter().map(|d| d.1).collect();
        let v: Vec<_> = dirs.iter().map(|d| d.2).collect();
        let mut out = vec![cook_torrance_rgb::default(); dirs.len()];
        let status = unsafe { cook_torrance_eval_batch(&m, n.as_ptr(), l.as_ptr(), v.as_ptr(), out.as_mut_ptr(), dirs.len()) };
        prop_assert!(KNOWN.contains(&status));
        prop_assert!(out.iter().all(|o| sane(*o)));
        let ids = vec![0u32; dirs.len()];
        let mut indexed = vec![cook_torrance_rgb::default(); dirs.len()];
        let status_indexed = unsafe {
            cook_torrance_eval_batch_indexed(&m, 1, ids.as_ptr(), n.as_ptr(), l.as_ptr(), v.as_ptr(), indexed.as_mut_ptr(), dirs.len())
        };
        prop_assert_eq!(status_indexed, status);
        prop_assert_eq!(indexed, out);
    }
}

#[test]
fn many_fuzzed_calls_reach_the_formulas() {
    // Run the property here too, so that the count does not depend on test order.
    single_evaluation_never_misbehaves();
    let evaluated = EVALUATED.load(Ordering::Relaxed);
    assert!(
        evaluated >= 1000,
        "only {evaluated} of 6000 fuzzed materials and vectors were valid"
    );
}
