//! Importance sampling and its density over slices: an element with a zero or non-finite
//! vector, or a number outside [0, 1], gets a failed sample (or a density of 0), the others
//! are still computed, and the first bad element is reported. Samples are drawn by the packet
//! kernels of the shading points ([`super::hits`]), densities element by element. Nothing
//! allocates.

use super::hits::{Hits, Stream, sample_hits_with};
use super::{InvalidElements, assert_lengths, invalid_direction, report};
use crate::model::{self, Lobe, Material, Sample};
use glam::Vec3;

/// What an invalid element of a sample batch gets: all zero.
const INVALID_SAMPLE: Sample = Sample {
    l: Vec3::ZERO,
    weight: Vec3::ZERO,
    pdf: 0.0,
    lobe: Lobe::Diffuse,
};

/// `out[i] = sample(material, n[i], v[i], u[i])`, up to the rounding of the vector kernels
/// (within the accuracy bound of the per-call sample's density and weight at its direction).
/// `material` must be valid; without tangents every lobe is isotropic of `m = roughness`, as
/// in [`model::sample()`].
///
/// # Errors
/// The invalid elements, which get an all-zero sample while the others are sampled.
///
/// # Panics
/// If the slices differ in length.
pub fn sample_aos(
    material: &Material,
    n: &[Vec3],
    v: &[Vec3],
    u: &[[f32; 3]],
    out: &mut [Sample],
) -> Result<(), InvalidElements> {
    assert_lengths(&[n.len(), v.len(), u.len(), out.len()]);
    let hits = Hits {
        u: Some(Stream::of(u)),
        ..Hits::new(Stream::of(n), Stream::of(v))
    };
    // Isotropic, as without tangents; the shading points would ask an anisotropic material's
    // elements for `t`.
    let isotropic = Material {
        roughness_y: 0.0,
        ..*material
    };
    // The shading points check n, v and u in this order, and nothing else of an isotropic
    // material's element: their field is the argument.
    sample_hits_with(std::slice::from_ref(&isotropic), &hits, out, |_| {
        INVALID_SAMPLE
    })
    .map_err(|e| InvalidElements {
        first: e.first,
        argument: e.field,
        count: e.count,
    })
}

/// `out[i] = pdf(material, n[i], l[i], v[i])`. `material` must be valid.
///
/// # Errors
/// The invalid elements, which get 0 while the others are computed.
///
/// # Panics
/// If the slices differ in length.
pub fn pdf_aos(
    material: &Material,
    n: &[Vec3],
    l: &[Vec3],
    v: &[Vec3],
    out: &mut [f32],
) -> Result<(), InvalidElements> {
    assert_lengths(&[n.len(), l.len(), v.len(), out.len()]);
    per_element(
        out,
        0.0,
        |i| invalid_direction(n[i], l[i], v[i]),
        |i| model::pdf(material, n[i], l[i], v[i]),
    )
}

/// `out[i] = value(i)`, or `invalid` where `why(i)` names a bad input; the invalid elements
/// reported.
fn per_element<T: Copy>(
    out: &mut [T],
    invalid: T,
    why: impl Fn(usize) -> Option<&'static str>,
    value: impl Fn(usize) -> T,
) -> Result<(), InvalidElements> {
    let mut count = 0;
    for (i, o) in out.iter_mut().enumerate() {
        *o = if why(i).is_some() {
            count += 1;
            invalid
        } else {
            value(i)
        };
    }
    report(count, out.len(), why)
}
