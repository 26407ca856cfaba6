//! Comparing rendered pictures.

use std::path::Path;

/// The mean and the largest absolute difference, in 8-bit steps, between the RGB pixels of two
/// pictures of the same size.
///
/// # Panics
/// If a file cannot be read or the sizes differ.
pub fn difference(a: &Path, b: &Path) -> (f64, i32) {
    let load = |p: &Path| {
        image::open(p)
            .unwrap_or_else(|e| panic!("{}: {e}", p.display()))
            .to_rgb8()
    };
    let (a, b) = (load(a), load(b));
    assert_eq!(a.dimensions(), b.dimensions(), "picture sizes");
    let diffs: Vec<i32> = a
        .as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(x, y)| (i32::from(*x) - i32::from(*y)).abs())
        .collect();
    let mean = f64::from(diffs.iter().sum::<i32>()) / diffs.len() as f64;
    (mean, diffs.into_iter().max().unwrap_or(0))
}
