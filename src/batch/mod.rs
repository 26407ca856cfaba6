//! Batch evaluation over slices: arrays of structures, structures of arrays, and one material
//! per element chosen by index.
//!
//! An element whose `n`, `l` or `v` is zero or not finite gets `(0, 0, 0)`; the others are still
//! evaluated, and the first bad element is reported. The kernels here are the scalar reference:
//! one [`model::eval`](crate::model::eval) per element, no allocation.

use crate::model::{self, Material, is_valid_direction};
use glam::Vec3;
use std::fmt;

/// The first invalid element of a batch, and how many there were.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InvalidElements {
    /// Index of the first invalid element.
    pub first: usize,
    /// Which input made it invalid: `"n"`, `"l"`, `"v"` or `"material_ids"`.
    pub argument: &'static str,
    /// How many elements were invalid (and set to zero).
    pub count: usize,
}

impl fmt::Display for InvalidElements {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let why = if self.argument == "material_ids" {
            "is not below the material count"
        } else {
            "is zero or not finite"
        };
        write!(
            f,
            "element {}: {}[{}] {why} ({} invalid element{} set to 0)",
            self.first,
            self.argument,
            self.first,
            self.count,
            if self.count == 1 { "" } else { "s" }
        )
    }
}

impl std::error::Error for InvalidElements {}

/// Three coordinate arrays of equal length: a structure of arrays of vectors.
#[derive(Clone, Copy, Debug)]
pub struct Vec3Slices<'a> {
    /// x coordinates.
    pub x: &'a [f32],
    /// y coordinates.
    pub y: &'a [f32],
    /// z coordinates.
    pub z: &'a [f32],
}

impl Vec3Slices<'_> {
    #[inline]
    fn get(&self, i: usize) -> Vec3 {
        Vec3::new(self.x[i], self.y[i], self.z[i])
    }

    fn len(&self) -> usize {
        assert!(
            self.x.len() == self.y.len() && self.y.len() == self.z.len(),
            "SoA lengths differ"
        );
        self.x.len()
    }
}

/// Three mutable channel arrays of equal length: a structure of arrays of colours.
#[derive(Debug)]
pub struct RgbSlicesMut<'a> {
    /// Red.
    pub r: &'a mut [f32],
    /// Green.
    pub g: &'a mut [f32],
    /// Blue.
    pub b: &'a mut [f32],
}

/// Collects the invalid elements of one batch.
#[derive(Default)]
struct Tally(Option<InvalidElements>);

impl Tally {
    /// The result of element `i` (zero, and counted, when `bad` names an invalid input).
    #[inline]
    fn element(
        &mut self,
        i: usize,
        bad: Option<&'static str>,
        value: impl FnOnce() -> Vec3,
    ) -> Vec3 {
        match bad {
            None => value(),
            Some(argument) => {
                let t = self.0.get_or_insert(InvalidElements {
                    first: i,
                    argument,
                    count: 0,
                });
                t.count += 1;
                Vec3::ZERO
            }
        }
    }

    fn finish(self) -> Result<(), InvalidElements> {
        self.0.map_or(Ok(()), Err)
    }
}

/// Which of `n`, `l`, `v` is invalid first, if any.
#[inline]
fn invalid_direction(n: Vec3, l: Vec3, v: Vec3) -> Option<&'static str> {
    [("n", n), ("l", l), ("v", v)]
        .into_iter()
        .find(|(_, w)| !is_valid_direction(*w))
        .map(|(a, _)| a)
}

fn assert_lengths(lengths: &[usize]) -> usize {
    assert!(
        lengths.windows(2).all(|w| w[0] == w[1]),
        "batch slices differ in length: {lengths:?}"
    );
    lengths[0]
}

/// `out[i] = eval(m, n[i], l[i], v[i])`. `m` must be valid.
///
/// # Errors
/// The invalid elements, which are set to zero while the others are evaluated.
///
/// # Panics
/// If the slices differ in length.
pub fn eval_aos(
    m: &Material,
    n: &[Vec3],
    l: &[Vec3],
    v: &[Vec3],
    out: &mut [Vec3],
) -> Result<(), InvalidElements> {
    let count = assert_lengths(&[n.len(), l.len(), v.len(), out.len()]);
    let mut tally = Tally::default();
    for i in 0..count {
        let (n, l, v) = (n[i], l[i], v[i]);
        out[i] = tally.element(i, invalid_direction(n, l, v), || model::eval(m, n, l, v));
    }
    tally.finish()
}

/// The structure-of-arrays form of [`eval_aos`].
///
/// # Errors
/// The invalid elements, which are set to zero while the others are evaluated.
///
/// # Panics
/// If the slices differ in length.
pub fn eval_soa(
    m: &Material,
    n: Vec3Slices<'_>,
    l: Vec3Slices<'_>,
    v: Vec3Slices<'_>,
    out: RgbSlicesMut<'_>,
) -> Result<(), InvalidElements> {
    let count = assert_lengths(&[
        n.len(),
        l.len(),
        v.len(),
        out.r.len(),
        out.g.len(),
        out.b.len(),
    ]);
    let mut tally = Tally::default();
    for i in 0..count {
        let (n, l, v) = (n.get(i), l.get(i), v.get(i));
        let rgb = tally.element(i, invalid_direction(n, l, v), || model::eval(m, n, l, v));
        (out.r[i], out.g[i], out.b[i]) = (rgb.x, rgb.y, rgb.z);
    }
    tally.finish()
}

/// `out[i] = eval(materials[material_ids[i]], n[i], l[i], v[i])`; an id out of range makes the
/// element invalid. Every material must be valid.
///
/// # Errors
/// The invalid elements, which are set to zero while the others are evaluated.
///
/// # Panics
/// If the slices differ in length.
pub fn eval_indexed(
    materials: &[Material],
    material_ids: &[u32],
    n: &[Vec3],
    l: &[Vec3],
    v: &[Vec3],
    out: &mut [Vec3],
) -> Result<(), InvalidElements> {
    let count = assert_lengths(&[material_ids.len(), n.len(), l.len(), v.len(), out.len()]);
    let mut tally = Tally::default();
    for i in 0..count {
        let (n, l, v) = (n[i], l[i], v[i]);
        let material = usize::try_from(material_ids[i])
            .ok()
            .and_then(|id| materials.get(id));
        let bad = match material {
            None => Some("material_ids"),
            Some(_) => invalid_direction(n, l, v),
        };
        out[i] = tally.element(i, bad, || {
            material.map_or(Vec3::ZERO, |m| model::eval(m, n, l, v))
        });
    }
    tally.finish()
}
