//! Batch evaluation over slices: arrays of structures, structures of arrays, and one material
//! per element chosen by index; importance sampling and its density over slices ([`sample_aos`],
//! [`pdf_aos`]).
//!
//! An element whose `n`, `l` or `v` is zero or not finite gets `(0, 0, 0)`; the others are still
//! evaluated, and the first bad element is reported. The work is done by the vectorized
//! [`kernel`], on the instruction set chosen at run time; nothing allocates. The per-call
//! functions run one element on that instruction set too ([`single`]).

mod grouping;
mod hits;
pub mod kernel;
mod sample;
pub mod single;

pub use hits::{Hits, InvalidHits, Stream, eval_hits, pdf_hits, sample_hits};
pub use sample::{pdf_aos, sample_aos};

use grouping::{group_by_id, grouped_runs, has_long_runs, runs};
use kernel::{Directions, Values};

use crate::model::{Material, is_valid_direction};
use glam::Vec3;
use std::fmt;

/// The first invalid element of a batch, and how many there were.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InvalidElements {
    /// Index of the first invalid element.
    pub first: usize,
    /// Which input made it invalid: `"n"`, `"l"`, `"v"`, `"material_ids"` (or `"u"` for a
    /// sample batch).
    pub argument: &'static str,
    /// How many elements were invalid (and set to zero).
    pub count: usize,
}

impl fmt::Display for InvalidElements {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let i = self.first;
        write!(f, "element {i}: ")?;
        match self.argument {
            "material_ids" => write!(f, "material_ids[{i}] is not below the material count")?,
            "u" => write!(
                f,
                "u[{}..={}] has a number outside [0, 1]",
                3 * i,
                3 * i + 2
            )?,
            argument => write!(f, "{argument}[{i}] is zero or not finite")?,
        }
        let plural = if self.count == 1 { "" } else { "s" };
        write!(f, " ({} invalid element{plural} set to 0)", self.count)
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

/// `Ok` when no element was invalid; else the first one, found by `why` (which names the bad
/// input of element `i`, if any).
fn report(
    invalid: usize,
    count: usize,
    why: impl Fn(usize) -> Option<&'static str>,
) -> Result<(), InvalidElements> {
    if invalid == 0 {
        return Ok(());
    }
    let (first, argument) = (0..count)
        .find_map(|i| why(i).map(|a| (i, a)))
        .expect("an invalid element");
    Err(InvalidElements {
        first,
        argument,
        count: invalid,
    })
}

/// Runs the kernel for `material` on the active instruction set; returns the number of invalid
/// elements.
#[inline]
fn run_kernel(material: &Material, directions: Directions<'_>, values: Values<'_>) -> usize {
    let kernel = kernel::select(kernel::active(), material);
    // SAFETY: `active` only chooses instruction sets this CPU supports; the callers check that
    // the directions and values have one length.
    unsafe { kernel(material, directions, values) }
}

/// [`run_kernel`] on arrays of structures.
#[inline]
fn run_kernel_aos(
    material: &Material,
    n: &[Vec3],
    l: &[Vec3],
    v: &[Vec3],
    out: &mut [Vec3],
) -> usize {
    run_kernel(material, Directions::Aos { n, l, v }, Values::Aos(out))
}

/// Elements an indexed batch takes at a time: a chunk of mixed ids is sorted on the stack (4 KiB
/// of indices), and each id's run should fill whole kernel blocks.
const CHUNK: usize = 2048;

/// `out[i] = eval(material, n[i], l[i], v[i])`. `material` must be valid.
///
/// # Errors
/// The invalid elements, which are set to zero while the others are evaluated.
///
/// # Panics
/// If the slices differ in length.
pub fn eval_aos(
    material: &Material,
    n: &[Vec3],
    l: &[Vec3],
    v: &[Vec3],
    out: &mut [Vec3],
) -> Result<(), InvalidElements> {
    let count = assert_lengths(&[n.len(), l.len(), v.len(), out.len()]);
    let invalid = run_kernel_aos(material, n, l, v, out);
    report(invalid, count, |i| invalid_direction(n[i], l[i], v[i]))
}

/// The structure-of-arrays form of [`eval_aos`].
///
/// # Errors
/// The invalid elements, which are set to zero while the others are evaluated.
///
/// # Panics
/// If the slices differ in length.
pub fn eval_soa(
    material: &Material,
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
    let invalid = run_kernel(material, Directions::Soa { n, l, v }, Values::Soa(out));
    report(invalid, count, |i| {
        invalid_direction(n.get(i), l.get(i), v.get(i))
    })
}

/// `out[i] = eval(materials[material_ids[i]], n[i], l[i], v[i])`; an id out of range makes the
/// element invalid. Every material must be valid.
///
/// Elements are taken `CHUNK` at a time. In a chunk of long runs of one id (a single id, or
/// sorted ids) each run goes to the kernel as it is; any other chunk is grouped by id (on the
/// stack) and each id's elements are gathered, evaluated together and scattered back by the
/// kernel, so random ids still run at vector speed.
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
    let material_of = |id: u32| usize::try_from(id).ok().and_then(|id| materials.get(id));
    let mut invalid = 0;
    for start in (0..count).step_by(CHUNK) {
        let end = (start + CHUNK).min(count);
        let ids = &material_ids[start..end];
        let range = start..end;
        let (n, l, v) = (&n[range.clone()], &l[range.clone()], &v[range.clone()]);
        let out = &mut out[range];
        invalid += if has_long_runs(ids) {
            eval_runs(&material_of, ids, n, l, v, out)
        } else {
            eval_mixed_chunk(&material_of, ids, n, l, v, out)
        };
    }
    report(invalid, count, |i| match material_of(material_ids[i]) {
        None => Some("material_ids"),
        Some(_) => invalid_direction(n[i], l[i], v[i]),
    })
}

/// One chunk of [`eval_indexed`] (`ids`, `n`, `l`, `v`, `out` are the chunk's), each run of
/// one id evaluated in place. Returns the number of invalid elements.
fn eval_runs<'m>(
    material_of: &impl Fn(u32) -> Option<&'m Material>,
    ids: &[u32],
    n: &[Vec3],
    l: &[Vec3],
    v: &[Vec3],
    out: &mut [Vec3],
) -> usize {
    let mut invalid = 0;
    for (id, run) in runs(ids.len(), |k| ids[k]) {
        invalid += match material_of(id) {
            Some(material) => run_kernel_aos(
                material,
                &n[run.clone()],
                &l[run.clone()],
                &v[run.clone()],
                &mut out[run],
            ),
            None => {
                out[run.clone()].fill(Vec3::ZERO);
                run.len()
            }
        };
    }
    invalid
}

/// One chunk of [`eval_indexed`] with several ids (`ids`, `n`, `l`, `v`, `out` are the chunk's):
/// its elements are grouped by id, and each id's run goes to the kernel, which gathers and
/// scatters them a block at a time. Returns the number of invalid elements.
fn eval_mixed_chunk<'m>(
    material_of: &impl Fn(u32) -> Option<&'m Material>,
    ids: &[u32],
    n: &[Vec3],
    l: &[Vec3],
    v: &[Vec3],
    out: &mut [Vec3],
) -> usize {
    let len = ids.len();
    let mut order = [0u16; CHUNK];
    let order = &mut order[..len];
    let starts = group_by_id(ids, order);
    let mut invalid = 0;
    for (id, run) in grouped_runs(starts, len, |k| ids[usize::from(order[k])]) {
        let index = &order[run];
        match material_of(id) {
            Some(material) => {
                let directions = Directions::Gather { n, l, v, index };
                invalid += run_kernel(material, directions, Values::Scatter { out, index });
            }
            None => {
                for &e in index {
                    out[usize::from(e)] = Vec3::ZERO;
                }
                invalid += index.len();
            }
        }
    }
    invalid
}
