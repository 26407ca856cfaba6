//! Grouping the elements of a window of mixed material ids by id, so that each id's elements
//! go to its kernel together ([`group_by_id`]), and finding the runs of one id in an order
//! ([`runs`], [`grouped_runs`]).

#[cfg(target_arch = "x86_64")]
use super::kernel::Isa;
use super::kernel::{self, BLOCK};
use std::ops::Range;

/// Whether the runs of one id in `ids` fill kernel blocks on average (sorted ids, or a single
/// id): such runs are evaluated in place, in order; shorter ones are grouped by id first.
pub(super) fn has_long_runs(ids: &[u32]) -> bool {
    // At most this many runs; counted a stretch at a time until there are more (a few dozen
    // ids of random ones), each stretch without a branch per id, so that it vectorizes.
    const STRETCH: usize = 256;
    let most = ids.len() / BLOCK;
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

/// Ids below this are grouped by a counting sort (or [`compressed`]); a chunk with a larger one
/// is sorted.
const BUCKETS: usize = 64;

/// Where the elements of each id start in an order of a counting sort: id `b`'s are at
/// `starts[b]..starts[b + 1]`.
pub(super) type Starts = [u16; BUCKETS + 1];

/// The most ids [`group_by_id`] takes.
const MAX_GROUPED: usize = 2048;

/// Writes the indices of the elements of `ids` (at most [`MAX_GROUPED`], as many as `order`
/// has) into `order`, grouped by id in increasing order, each id's in increasing order: when
/// every id is below [`BUCKETS`] (the common case of a few materials), by a counting sort or, on
/// the AVX-512 path with at most [`COMPRESSED`] distinct ids, by compressing each id's indices
/// ([`compressed`]: the same order), and returns where each id starts; a comparison sort
/// otherwise. None allocates.
pub(super) fn group_by_id(ids: &[u32], order: &mut [u16]) -> Option<Starts> {
    assert!(ids.len() <= MAX_GROUPED, "too many ids to group");
    assert_eq!(ids.len(), order.len(), "ids and order differ in length");
    #[cfg(target_arch = "x86_64")]
    if kernel::active() == Isa::Avx512 && is_x86_feature_detected!("popcnt") {
        // SAFETY: the path is active only where the CPU has AVX-512 F, VL, DQ and BW; POPCNT
        // was just checked (every AVX-512 processor has it).
        if let Some(starts) = unsafe { compressed(ids, order) } {
            return Some(starts);
        }
    }
    counted(ids, order)
}

/// [`group_by_id`] by a counting sort, or a comparison sort when an id is [`BUCKETS`] or more.
fn counted(ids: &[u32], order: &mut [u16]) -> Option<Starts> {
    // next[b + 1] counts the ids b, and next[BUCKETS + 1] those too large for a bucket.
    let mut next = [0u16; BUCKETS + 2];
    for &id in ids {
        next[(id as usize).min(BUCKETS) + 1] += 1;
    }
    if next[BUCKETS + 1] > 0 {
        for (k, e) in order.iter_mut().enumerate() {
            *e = k as u16;
        }
        // Each id's elements in increasing order too (neighbours in memory read together).
        order.sort_unstable_by_key(|&k| (ids[usize::from(k)], k));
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
pub(super) fn grouped_runs(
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

/// The runs of equal ids in `id_at(0)`, …, `id_at(len − 1)`: `(id, range)`, in order.
pub(super) fn runs(
    len: usize,
    id_at: impl Fn(usize) -> u32,
) -> impl Iterator<Item = (u32, Range<usize>)> {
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

/// The most distinct ids [`compressed`] takes: it reads the ids once for each.
const COMPRESSED: u32 = 16;

/// [`group_by_id`] on AVX-512 when every id is below [`BUCKETS`] and there are at most
/// [`COMPRESSED`] distinct ones (else `None`, nothing written): for each id present, in
/// increasing order, the indices of its elements are compressed out of each vector of 16 ids
/// and stored after the previous ones. A counting sort's increments of a count loaded at an
/// address that depends on the id wait for each other through memory (1.1 ns an element with
/// 8 ids in random order on an AVX-512 machine); here no load waits on a store and nothing
/// branches on the ids (0.7 ns an element in the same measurement).
///
/// # Safety
/// The CPU supports AVX-512 F, VL and BW, and POPCNT.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx512bw,popcnt")]
unsafe fn compressed(ids: &[u32], order: &mut [u16]) -> Option<Starts> {
    use std::arch::x86_64::*;
    const LANES: usize = 16;
    let (mut present, mut largest) = (0u64, 0);
    for &id in ids {
        present |= 1 << (id % 64);
        largest = largest.max(id);
    }
    if largest >= BUCKETS as u32 || present.count_ones() > COMPRESSED {
        return None;
    }
    // The ids in whole vectors, the last one padded with an id that no element has (each is
    // below BUCKETS): each pass reads whole vectors, without a mask to work out per vector.
    let mut padded = [u32::MAX; MAX_GROUPED + LANES];
    padded[..ids.len()].copy_from_slice(ids);
    let padded = &padded[..ids.len().next_multiple_of(LANES)];
    // The indices as 32-bit lanes, each vector stored whole after the last index so far: room
    // for one vector beyond the indices.
    let mut wide = [0u32; MAX_GROUPED + LANES];
    let mut starts = [0; BUCKETS + 1];
    // Where the next id's indices go, and the first bucket whose start is not yet written.
    let (mut at, mut unwritten) = (0, 0);
    while present != 0 {
        let id = present.trailing_zeros() as usize;
        present &= present - 1;
        // The absent ids before this one start (and end) where it starts.
        starts[unwritten..=id].fill(at as u16);
        unwritten = id + 1;
        let key = _mm512_set1_epi32(id as i32);
        let mut index = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
        for block in padded.chunks_exact(LANES) {
            // SAFETY: the block has 16 lanes.
            let block = unsafe { _mm512_loadu_epi32(block.as_ptr().cast()) };
            let hits = _mm512_cmpeq_epi32_mask(block, key);
            // `at` counts the hits so far, at most `ids.len()`: the vector fits (the `min`
            // tells the compiler so, in place of a bounds check that branches).
            let dst = &mut wide[at.min(MAX_GROUPED)..][..LANES];
            // SAFETY: `dst` has room for the 16 lanes.
            unsafe {
                _mm512_storeu_epi32(
                    dst.as_mut_ptr().cast(),
                    _mm512_maskz_compress_epi32(hits, index),
                );
            }
            at += hits.count_ones() as usize;
            index = _mm512_add_epi32(index, _mm512_set1_epi32(LANES as i32));
        }
    }
    starts[unwritten..].fill(at as u16);
    // Every index is below MAX_GROUPED.
    for (o, &w) in order.iter_mut().zip(&wide) {
        *o = w as u16;
    }
    Some(starts)
}
