//! Batch evaluation over slices: arrays of structures, structures of arrays, and one material
//! per element chosen by index; importance sampling and its density over slices ([`sample_aos`],
//! [`pdf_aos`]).
//!
//! An element whose `n`, `l` or `v` is zero or not finite gets `(0, 0, 0)`; the others are still
//! evaluated, and the first bad element is reported. The work is done by the vectorized
//! [`kernel`], on the instruction set chosen at run time; nothing allocates. The per-call
//! functions run one element on that instruction set too ([`single`]).

mod hits;
pub mod kernel;
mod sample;
pub mod single;

pub use hits::{Hits, InvalidHits, Stream, eval_hits, pdf_hits, sample_hits};
pub use sample::{pdf_aos, sample_aos};

use kernel::{Directions, Values};

use crate::model::{Material, is_valid_direction};
use glam::Vec3;
use std::fmt;
use std::ops::Range;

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

/// Whether the runs of one id in `ids` fill kernel blocks on average (sorted ids, or a single
/// id): such runs are evaluated in place, in order; shorter ones are grouped by id first.
fn has_long_runs(ids: &[u32]) -> bool {
    // At most this many runs; counted a stretch at a time until there are more (a few dozen
    // ids of random ones), each stretch without a branch per id, so that it vectorizes.
    const STRETCH: usize = 256;
    let most = ids.len() / kernel::BLOCK;
    let mut runs = 1;
    let after = ids.get(1..).unwrap_or_default();
    for (a, b) in ids.chunks(STRETCH).zip(after.chunks(STRETCH)) {
        let changes: u32 = a.iter().zip(b).map(|(x, y)| u32::from(x != y)).sum();
        runs += changes as usize;
        if runs > most {
            return false;
        }
    }
    runs <= most
}

/// Ids below this are grouped by a counting sort; a chunk with a larger one is sorted.
const BUCKETS: usize = 64;

/// Where the elements of each id start in an order of a counting sort: id `b`'s are at
/// `starts[b]..starts[b + 1]`.
type Starts = [u16; BUCKETS + 1];

/// The most ids [`group_by_id`] takes.
const MAX_GROUPED: usize = 2048;

/// Writes the indices of the elements of `ids` (at most [`MAX_GROUPED`]) into `order`, grouped
/// by id in increasing order: a counting sort when every id is below [`BUCKETS`] (the common case
/// of a few materials), which returns where each id starts, a comparison sort otherwise.
/// Neither allocates.
fn group_by_id(ids: &[u32], order: &mut [u16]) -> Option<Starts> {
    assert!(ids.len() <= MAX_GROUPED, "too many ids to group");
    // next[b + 1] counts the ids b, and next[BUCKETS + 1] those too large for a bucket.
    let mut next = [0u16; BUCKETS + 2];
    for &id in ids {
        next[(id as usize).min(BUCKETS) + 1] += 1;
    }
    if next[BUCKETS + 1] > 0 {
        for (k, e) in order.iter_mut().enumerate() {
            *e = k as u16;
        }
        order.sort_unstable_by_key(|&k| ids[k as usize]);
        return None;
    }
    for b in 0..BUCKETS {
        next[b + 1] += next[b];
    }
    let mut starts = [0; BUCKETS + 1];
    starts.copy_from_slice(&next[..=BUCKETS]);
    // Each element's position first, then the order: stores to `order` at addresses that
    // depend on loaded counts would hold back every later load of a count (about 1 ns per
    // element more, measured with 8 ids in random order).
    let mut position = [0u16; MAX_GROUPED];
    for (p, &id) in position.iter_mut().zip(ids) {
        let slot = &mut next[id as usize];
        *p = *slot;
        *slot += 1;
    }
    for (k, &p) in position[..ids.len()].iter().enumerate() {
        order[usize::from(p)] = k as u16;
    }
    Some(starts)
}

/// The runs of one id of an order that [`group_by_id`] wrote (`starts` its result, `id_at(k)`
/// the id of the element at position `k`, `len` the positions): from the starts of a counting
/// sort, else by comparing neighbours.
fn grouped_runs(
    starts: Option<Starts>,
    len: usize,
    id_at: impl Fn(usize) -> u32,
) -> impl Iterator<Item = (u32, Range<usize>)> {
    let counted = starts.into_iter().flat_map(|s| {
        (0..BUCKETS)
            .filter(move |&b| s[b] < s[b + 1])
            .map(move |b| (b as u32, usize::from(s[b])..usize::from(s[b + 1])))
    });
    let compared = starts.is_none().then(|| runs(len, id_at));
    counted.chain(compared.into_iter().flatten())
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

/// The runs of equal ids in `id_at(0)`, …, `id_at(len − 1)`: `(id, range)`, in order.
fn runs(len: usize, id_at: impl Fn(usize) -> u32) -> impl Iterator<Item = (u32, Range<usize>)> {
    const EIGHT: usize = 8;
    let mut start = 0;
    std::iter::from_fn(move || {
        if start == len {
            return None;
        }
        let id = id_at(start);
        let mut end = start + 1;
        // Eight ids a step while all eight are the run's, without a branch per id (sorted ids
        // make runs of hundreds); then one at a time.
        while end + EIGHT <= len && (end..end + EIGHT).fold(0, |d, k| d | (id_at(k) ^ id)) == 0 {
            end += EIGHT;
        }
        while end < len && id_at(end) == id {
            end += 1;
        }
        let run = start..end;
        start = end;
        Some((id, run))
    })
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
