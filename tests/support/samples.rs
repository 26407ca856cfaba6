//! Samples of the vector kernels against the per-call sampler, which has the χ² tests.

use super::relative_error;
use cook_torrance::ffi::cook_torrance_sample_result;
use cook_torrance::model::{self, Material};
use glam::Vec3;

/// Asserts that `got`, a sample that a packet kernel drew for material `m` at `n` (with the
/// tangent `t` where given), `v` and the numbers `u`, is the per-call sample up to the rounding
/// of the vector kernels: the same lobe and outcome, a direction within 1e-2, and the density
/// and weight of its own direction within the accuracy bound. Returns whether the direction is
/// within 1e-5 of the per-call one (the callers require it of 99 % of their samples: the
/// vector sampler rounds differently, with fused multiply–adds, and Newton's iteration may stop
/// at another point within its tolerance where the slope density is low).
pub fn assert_kernel_sample(
    m: &Material,
    n: Vec3,
    t: Option<Vec3>,
    v: Vec3,
    u: [f32; 3],
    got: &cook_torrance_sample_result,
) -> bool {
    let got_l = Vec3::from(got.l);
    let (sample, eval) = match t {
        Some(t) => (
            model::sample_tangent(m, n, t, v, u),
            model::eval_tangent(m, n, t, got_l, v),
        ),
        None => (model::sample(m, n, v, u), model::eval(m, n, got_l, v)),
    };
    let want = cook_torrance_sample_result::from(sample);
    let at = format!("{m:?} n {n} t {t:?} v {v} u {u:?}: {got:?} vs {want:?}");
    assert_eq!(got.lobe, want.lobe, "{at}");
    assert_eq!(got.pdf > 0.0, want.pdf > 0.0, "{at}");
    let distance = (got_l - Vec3::from(want.l)).abs().max_element();
    assert!(distance < 1e-2, "{at}");
    if got.pdf > 0.0 {
        let own_pdf = match t {
            Some(t) => model::pdf_tangent(m, n, t, got_l, v),
            None => model::pdf(m, n, got_l, v),
        };
        let e = relative_error(f64::from(got.pdf), f64::from(own_pdf), 1e-30);
        assert!(e < 2e-5, "{at}: pdf at its l {own_pdf}");
        let weight = Vec3::from(got.weight);
        let want_weight = eval / own_pdf;
        let floor = 1e-6 * f64::from(want_weight.max_element()) + 1e-30;
        for c in 0..3 {
            let e = relative_error(f64::from(weight[c]), f64::from(want_weight[c]), floor);
            assert!(e < 4e-5, "{at}: weight {weight} vs {want_weight}");
        }
    }
    distance < 1e-5
}

/// The samples that `batch::sample_hits` (the packet kernels) draws for material `m` at the
/// normal `n`, the tangent `t` (where given) and the view `v`, one per numbers of `u`.
pub fn kernel_samples(
    m: &Material,
    n: Vec3,
    t: Option<Vec3>,
    v: Vec3,
    u: &[[f32; 3]],
) -> Vec<model::Sample> {
    use cook_torrance::batch::{Hits, Stream, sample_hits};
    let count = u.len();
    // SAFETY: stride 0 reads element 0 of each stream, a live local.
    let uniform = |w: &Vec3| unsafe { Stream::new(w, 0, count) };
    let hits = Hits {
        t: t.as_ref().map(uniform),
        u: Some(Stream::of(u)),
        ..Hits::new(uniform(&n), uniform(&v))
    };
    let mut out = vec![model::sample(m, n, v, [0.5; 3]); count];
    sample_hits(std::slice::from_ref(m), &hits, &mut out).expect("valid hits");
    out
}
