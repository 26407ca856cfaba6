//! The whole input domain, by property test: vector lengths from subnormal to 2^120 (each
//! vector its own), cosines down to 1e-8, roughness from 1e-4 to 1e4, configurations near the
//! mirror direction, every combination of form, distribution, masking, Fresnel term, two-sided
//! flag and second lobe. `eval` (per call and through every batch kernel) and `pdf` are finite, non-negative and within the accuracy
//! bound of the reference (whose geometry is double-double) at the exact f32 inputs; a sample
//! is a unit vector whose `pdf` is `pdf(l)` and whose weight is the reference's `eval/pdf`.

mod support;

use cook_torrance::batch::kernel::{self, Directions, Isa, Values};
use cook_torrance::model::{self, Distribution, Flags, Form, Fresnel, Masking, Material};
use glam::Vec3;
use proptest::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};
use support::reference::{self as r, V};
use support::relative_error;

/// Cases run, and cases whose value was not zero (reported by the last test).
static RUN: AtomicUsize = AtomicUsize::new(0);
static REFLECTING: AtomicUsize = AtomicUsize::new(0);
static SAMPLED: AtomicUsize = AtomicUsize::new(0);

/// The accuracy bound of DEVELOPERS.md and API.md: 1e-5 relative where the value is at least
/// 1e-6 of the lobe's peak (within 1e-6 of the peak below that); densities and weights 1e-4.
const EVAL_TOLERANCE: f64 = 1e-5;
const SAMPLE_TOLERANCE: f64 = 1e-4;
const PEAK_FRACTION: f64 = 1e-6;

fn material() -> impl Strategy<Value = Material> {
    let enums = (
        prop::sample::select(Form::ALL.to_vec()),
        prop::sample::select(Distribution::ALL.to_vec()),
        prop::sample::select(Masking::ALL.to_vec()),
        prop::sample::select(Fresnel::ALL.to_vec()),
        any::<bool>(),
    );
    let rough = || (-4.0f64..4.0).prop_map(|e| 10f64.powf(e) as f32);
    let colour = || prop_oneof![1 => Just(Vec3::ZERO), 4 => (0.0f32..1.0, 0.0f32..1.0, 0.0f32..1.0).prop_map(|(a, b, c)| Vec3::new(a, b, c))];
    let numbers = (
        rough(),
        rough(),
        prop_oneof![3 => Just(0.0f32), 1 => 0.0f32..1.0, 1 => Just(1.0f32)],
        colour(),
        colour(),
        (0.2f32..3.0, 0.2f32..3.0, 0.2f32..3.0),
        (0.0f32..5.0, 0.0f32..5.0, 0.0f32..5.0),
    );
    (enums, numbers).prop_map(
        |((form, distribution, masking, fresnel, two_sided), (m1, m2, w2, kd, ks, eta, k))| {
            Material {
                form,
                distribution,
                masking,
                fresnel,
                flags: if two_sided {
                    Flags::TWO_SIDED
                } else {
                    Flags::NONE
                },
                roughness: m1,
                roughness2: m2,
                weight2: w2,
                diffuse: kd,
                specular: ks,
                eta: Vec3::new(eta.0, eta.1, eta.2),
                k: Vec3::new(k.0, k.1, k.2),
                ..Material::DEFAULT
            }
        },
    )
}

/// A unit vector in f64 from two uniform numbers.
fn unit(a: f64, b: f64) -> V {
    let z = 2.0 * a - 1.0;
    let s = (1.0 - z * z).max(0.0).sqrt();
    let phi = std::f64::consts::TAU * b;
    [s * phi.cos(), s * phi.sin(), z]
}

/// The direction at cosine `c` from `n`, azimuth `phi` in a frame about `n`.
fn at_cosine(n: V, c: f64, phi: f64) -> V {
    let t = if n[0].abs() < 0.6 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let x = r::normalize(r::cross(t, n));
    let y = r::cross(n, x);
    let s = (1.0 - c * c).max(0.0).sqrt();
    r::add(
        r::add(r::scale(x, s * phi.cos()), r::scale(y, s * phi.sin())),
        r::scale(n, c),
    )
}

/// `w` scaled by `2^k` as an f32 input (`None` when that leaves no finite, non-zero vector).
fn input(w: V, k: i32) -> Option<Vec3> {
    let x = r::to_f32(r::scale(w, 2f64.powi(k)));
    (x.is_finite() && x != Vec3::ZERO).then_some(x)
}

/// A configuration: `n` in any frame; `v` at a cosine down to 1e-8; `l` at such a cosine too,
/// or near `v`'s mirror direction (tilted by a small multiple of the roughness), or below the
/// surface; each vector with its own length.
#[derive(Clone, Debug)]
struct Configuration {
    n: Vec3,
    l: Vec3,
    v: Vec3,
    u: [f32; 3],
}

fn configuration(roughness: f32) -> impl Strategy<Value = Configuration> {
    let cosine = prop_oneof![3 => (-8.0f64..0.0).prop_map(|e| 10f64.powf(e)), 1 => -1.0f64..1.0];
    (
        (0.0f64..1.0, 0.0f64..1.0),
        (cosine.clone(), 0.0f64..std::f64::consts::TAU),
        (
            cosine,
            0.0f64..std::f64::consts::TAU,
            any::<bool>(),
            -3.0f64..3.0,
            -3.0f64..3.0,
        ),
        (-140i32..120, -140i32..120, -140i32..120),
        (0.0f32..=1.0, 0.0f32..=1.0, 0.0f32..=1.0),
    )
        .prop_filter_map(
            "vectors representable in f32",
            move |(nd, vd, ld, ks, u)| {
                let n = unit(nd.0, nd.1);
                let v = at_cosine(n, vd.0, vd.1);
                let l = if ld.2 {
                    // Near the mirror direction of v, tilted by up to 3 roughnesses.
                    let mirror = r::add(r::scale(n, 2.0 * r::dot(n, v)), r::scale(v, -1.0));
                    let x = r::normalize(r::cross(n, mirror));
                    let tilt = f64::from(roughness.min(1.0));
                    r::normalize(r::add(
                        mirror,
                        r::add(r::scale(x, ld.3 * tilt), r::scale(n, ld.4 * tilt * tilt)),
                    ))
                } else {
                    at_cosine(n, ld.0, ld.1)
                };
                Some(Configuration {
                    n: input(n, ks.0)?,
                    l: input(l, ks.1)?,
                    v: input(v, ks.2)?,
                    u: [u.0, u.1, u.2],
                })
            },
        )
}

fn case() -> impl Strategy<Value = (Material, Configuration)> {
    material().prop_flat_map(|m| (Just(m), configuration(m.roughness.min(m.roughness2))))
}

/// The peak of the lobe at this `v`: the reference at `v`'s mirror direction (or at `l` when
/// larger), of the value or the density.
fn peak(f: impl Fn(V) -> f64, n: V, v: V, at_l: f64) -> f64 {
    let (n, v) = (r::normalize(n), r::normalize(v));
    let n = if r::dot(n, v) < 0.0 {
        r::scale(n, -1.0)
    } else {
        n
    };
    let mirror = r::add(r::scale(n, 2.0 * r::dot(n, v)), r::scale(v, -1.0));
    f(mirror).max(at_l)
}

fn check(value: f64, reference: f64, peak: f64, tolerance: f64) -> Result<(), String> {
    let floor = (PEAK_FRACTION * peak).max(f64::MIN_POSITIVE);
    let e = relative_error(value, reference, floor);
    if e <= tolerance {
        Ok(())
    } else {
        Err(format!(
            "{value:e} vs reference {reference:e} (relative error {e:e}, peak {peak:e})"
        ))
    }
}

/// The value of `(n, l, v)` from each batch kernel this CPU supports, as the one element of a
/// batch (a vector's first lane, the others padding) and as the last element of a batch whose
/// other elements differ.
fn kernel_values(m: &Material, n: Vec3, l: Vec3, v: Vec3) -> Vec<(&'static str, Vec3)> {
    let mut out = Vec::new();
    for isa in Isa::ALL.into_iter().filter(|i| i.is_supported()) {
        let kernel = kernel::select(isa, m);
        let mut one = [Vec3::ZERO];
        let directions = Directions::Aos {
            n: &[n],
            l: &[l],
            v: &[v],
        };
        // SAFETY: the path is supported and the lengths agree.
        unsafe { kernel(m, directions, Values::Aos(&mut one)) };
        out.push((isa.name(), one[0]));
        let (ns, ls, vs) = (
            [Vec3::Z, Vec3::X, n],
            [Vec3::Z, Vec3::Y, l],
            [Vec3::Z, Vec3::Z, v],
        );
        let mut three = [Vec3::ZERO; 3];
        let directions = Directions::Aos {
            n: &ns,
            l: &ls,
            v: &vs,
        };
        // SAFETY: as above.
        unsafe { kernel(m, directions, Values::Aos(&mut three)) };
        out.push((isa.name(), three[2]));
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4000, ..ProptestConfig::default() })]

    #[test]
    fn eval_pdf_and_sample_hold_over_the_whole_domain((m, c) in case()) {
        let (n, l, v) = (r::from_f32(c.n), r::from_f32(c.l), r::from_f32(c.v));
        // eval, channel by channel.
        let got = model::eval(&m, c.n, c.l, c.v);
        prop_assert!(got.is_finite() && got.min_element() >= 0.0, "{got}");
        RUN.fetch_add(1, Ordering::Relaxed);
        REFLECTING.fetch_add(usize::from(got.max_element() > 0.0), Ordering::Relaxed);
        let want = r::eval(&m, n, l, v).total();
        let peaks: Vec<f64> = (0..3)
            .map(|ch| peak(|mirror| r::eval(&m, n, mirror, v).total()[ch], n, v, want[ch]))
            .collect();
        // The per-call function and every batch kernel this CPU runs.
        for (path, got) in std::iter::once(("eval", got)).chain(kernel_values(&m, c.n, c.l, c.v)) {
            prop_assert!(got.is_finite() && got.min_element() >= 0.0, "{path}: {got}");
            for ch in 0..3 {
                check(f64::from(got[ch]), want[ch], peaks[ch], EVAL_TOLERANCE)
                    .map_err(|e| TestCaseError::fail(format!("{path}[{ch}]: {e}")))?;
            }
        }
        // pdf.
        let p = model::pdf(&m, c.n, c.l, c.v);
        prop_assert!(p.is_finite() && p >= 0.0, "{p}");
        let want_p = r::pdf(&m, n, l, v);
        let peak_p = peak(|mirror| r::pdf(&m, n, mirror, v), n, v, want_p);
        check(f64::from(p), want_p, peak_p, SAMPLE_TOLERANCE)
            .map_err(|e| TestCaseError::fail(format!("pdf: {e}")))?;
        // sample.
        let s = model::sample(&m, c.n, c.v, c.u);
        prop_assert!(s.l.is_finite() && s.pdf.is_finite() && s.weight.is_finite(), "{s:?}");
        prop_assert!((s.l.length() - 1.0).abs() <= 1e-6, "{s:?}");
        if s.pdf > 0.0 {
            SAMPLED.fetch_add(1, Ordering::Relaxed);
            prop_assert_eq!(s.pdf, model::pdf(&m, c.n, s.l, c.v));
            let sl = r::from_f32(s.l);
            let (e, q) = (r::eval(&m, n, sl, v).total(), r::pdf(&m, n, sl, v));
            for ch in 0..3 {
                let peak = peak(|mirror| r::eval(&m, n, mirror, v).total()[ch] / q, n, v, e[ch] / q);
                check(f64::from(s.weight[ch]), e[ch] / q, peak, SAMPLE_TOLERANCE)
                    .map_err(|e| TestCaseError::fail(format!("weight[{ch}]: {e}")))?;
            }
        } else {
            prop_assert_eq!(s.weight, Vec3::ZERO);
        }
    }
}

#[test]
fn the_domain_test_reaches_the_formulas() {
    // Run the property here too, so that the counts do not depend on test order.
    eval_pdf_and_sample_hold_over_the_whole_domain();
    let (run, reflecting, sampled) = (
        RUN.load(Ordering::Relaxed),
        REFLECTING.load(Ordering::Relaxed),
        SAMPLED.load(Ordering::Relaxed),
    );
    eprintln!("{run} cases, {reflecting} reflecting, {sampled} valid samples");
    assert!(
        run >= 4000 && reflecting >= 1500 && sampled >= 1500,
        "{run} {reflecting} {sampled}"
    );
}
