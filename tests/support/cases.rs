//! Seeded test configurations with their f64 reference values: random materials of every
//! kind, directions with a quarter of them grazing, inputs at random scales, and the lobe's
//! peak that sets the floor of a relative comparison.

use super::reference::{self as r, V};
use super::rng::Rng;
use cook_torrance::model::{Distribution, Flags, Form, Fresnel, Masking, Material, Multiscatter};
use glam::Vec3;

/// Values below this fraction of the lobe's peak are compared against it, not against
/// themselves (they are "vanishingly small").
pub const PEAK_FRACTION: f64 = 1e-6;

/// A random material of the given kind with parameters in the range renderers use.
pub fn random_material(
    rng: &mut Rng,
    form: Form,
    d: Distribution,
    g: Masking,
    f: Fresnel,
) -> Material {
    let rgb = |rng: &mut Rng, lo: f64, hi: f64| {
        Vec3::new(
            rng.range(lo, hi) as f32,
            rng.range(lo, hi) as f32,
            rng.range(lo, hi) as f32,
        )
    };
    let conductor = matches!(f, Fresnel::Conductor);
    let two_lobes = rng.uniform() < 0.3;
    Material {
        form,
        distribution: d,
        masking: g,
        fresnel: f,
        flags: if rng.uniform() < 0.2 {
            Flags::TWO_SIDED
        } else {
            Flags::NONE
        },
        roughness: rng.log_range(0.05, 1.0) as f32,
        roughness2: rng.log_range(0.05, 1.0) as f32,
        weight2: if two_lobes { rng.uniform() as f32 } else { 0.0 },
        diffuse: rgb(rng, 0.0, 1.0),
        specular: rgb(rng, 0.0, 1.0),
        eta: if conductor {
            rgb(rng, 0.1, 3.0)
        } else {
            rgb(rng, 1.05, 3.0)
        },
        k: if conductor || rng.uniform() < 0.5 {
            rgb(rng, 0.0, 8.0)
        } else {
            Vec3::ZERO
        },
        roughness_y: 0.0,
        multiscatter: Multiscatter::None,
    }
}

/// A direction above the plane of unit normal `n`, with `cos θ` drawn so that a quarter are
/// grazing (down to 1e-4).
pub fn direction_above(rng: &mut Rng, n: V) -> V {
    let cos = if rng.uniform() < 0.25 {
        rng.log_range(1e-4, 1e-1)
    } else {
        rng.range(0.0, 1.0)
    };
    let t = loop {
        let a = rng.unit_vector();
        let t = r::add(a, r::scale(n, -r::dot(a, n)));
        if r::dot(t, t) > 1e-6 {
            break r::normalize(t);
        }
    };
    r::add(r::scale(n, cos), r::scale(t, (1.0 - cos * cos).sqrt()))
}

/// Rounds to f32 the way a caller's data would be, at a random scale (not unit length).
pub fn as_input(rng: &mut Rng, w: V) -> Vec3 {
    r::to_f32(r::scale(w, rng.log_range(0.1, 10.0)))
}

/// One configuration, its material and its reference.
pub struct Case {
    /// The material.
    pub m: Material,
    /// The directions, as f32 inputs.
    pub n: Vec3,
    pub l: Vec3,
    pub v: Vec3,
    /// The reference terms at the f32 inputs.
    pub reference: r::Terms,
    /// The reference value at the mirror configuration: the scale of the lobe.
    pub peak: f64,
}

/// `per_combination` cases of every form × distribution × masking × Fresnel.
pub fn cases(seed: u64, per_combination: usize) -> Vec<Case> {
    let mut rng = Rng::new(seed);
    let mut out = Vec::new();
    for (form, d, g, f) in super::combinations::all() {
        for _ in 0..per_combination {
            let m = random_material(&mut rng, form, d, g, f);
            out.push(case(&mut rng, m));
        }
    }
    out
}

/// A case of material `m` with directions above a random normal.
pub fn case(rng: &mut Rng, m: Material) -> Case {
    let n_unit = rng.unit_vector();
    let (l_dir, v_dir) = (direction_above(rng, n_unit), direction_above(rng, n_unit));
    case_at(rng, m, n_unit, l_dir, v_dir)
}

/// The case of material `m` at the unit directions `n_unit`, `l_dir`, `v_dir` (`l` and `v`
/// above `n_unit`), each given at a random scale; a two-sided material sees the normal from
/// below half of the time.
pub fn case_at(rng: &mut Rng, m: Material, n_unit: V, l_dir: V, v_dir: V) -> Case {
    // Two-sided materials also see the normal from below.
    let n_dir = if m.two_sided() && rng.uniform() < 0.5 {
        r::scale(n_unit, -1.0)
    } else {
        n_unit
    };
    let (n, l, v) = (
        as_input(rng, n_dir),
        as_input(rng, l_dir),
        as_input(rng, v_dir),
    );
    let (reference, peak) = reference_and_peak(&m, n, l, v);
    Case {
        m,
        n,
        l,
        v,
        reference,
        peak,
    }
}

/// The reference terms of `m` at the f32 inputs `n`, `l`, `v` (in any frame and at any
/// lengths), and the lobe's peak there: the largest channel at `v`'s mirror direction (about
/// the normal facing `v`, for a two-sided material) or at `l`.
pub fn reference_and_peak(m: &Material, n: Vec3, l: Vec3, v: Vec3) -> (r::Terms, f64) {
    let reference = r::eval(m, r::from_f32(n), r::from_f32(l), r::from_f32(v));
    let [n_unit, mirror, v_unit] = mirror_configuration(m, n, v);
    let at_mirror = r::eval(m, n_unit, mirror, v_unit).total();
    let peak = at_mirror
        .iter()
        .chain(reference.total().iter())
        .fold(0.0f64, |a, &b| a.max(b));
    (reference, peak)
}

/// `[n̂, mirror, v̂]`: the unit normal facing `v` for a two-sided material, `v`'s mirror
/// direction about it, and the unit `v`, where a lobe has its peak.
pub fn mirror_configuration(m: &Material, n: Vec3, v: Vec3) -> [V; 3] {
    let (n_unit, v_unit) = (r::normalize(r::from_f32(n)), r::normalize(r::from_f32(v)));
    let n_unit = if m.two_sided() && r::dot(n_unit, v_unit) < 0.0 {
        r::scale(n_unit, -1.0)
    } else {
        n_unit
    };
    let mirror = r::add(
        r::scale(n_unit, 2.0 * r::dot(v_unit, n_unit)),
        r::scale(v_unit, -1.0),
    );
    [n_unit, mirror, v_unit]
}

/// Asserts that `got` is within `tolerance` (relative, with the floor [`PEAK_FRACTION`] of
/// the peak) of the reference of `m` at `n`, `l`, `v`.
pub fn assert_near_reference(
    what: &str,
    m: &Material,
    n: Vec3,
    l: Vec3,
    v: Vec3,
    got: Vec3,
    tolerance: f64,
) {
    let (reference, peak) = reference_and_peak(m, n, l, v);
    let floor = (PEAK_FRACTION * peak).max(f64::MIN_POSITIVE);
    let want = reference.total();
    for ch in 0..3 {
        let e = super::relative_error(f64::from(got[ch]), want[ch], floor);
        assert!(
            e <= tolerance,
            "{what} {m:?} n {n} l {l} v {v}: [{ch}] = {:e}, reference {:e} (error {e:e})",
            got[ch],
            want[ch]
        );
    }
}

impl Case {
    /// The relative-error floor of this case: [`PEAK_FRACTION`] of the peak.
    pub fn floor(&self) -> f64 {
        (PEAK_FRACTION * self.peak).max(f64::MIN_POSITIVE)
    }
}
