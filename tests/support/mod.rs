//! Helpers shared by the test files: an independent double-precision reference of every
//! formula, a seeded random source, approximate comparison, and a C toolchain driver.
//! Each test file uses part of them.
#![allow(dead_code)]

pub mod c;
pub mod cases;
pub mod picture;
pub mod chi2;
pub mod combinations;
pub mod exact;
pub mod ffi;
pub mod quadrature;
pub mod reference;
pub mod rng;
pub mod samples;
pub mod soa;

/// `|a − b| / max(|b|, floor)`: relative error of `a` against the reference `b`, with errors
/// on values below `floor` measured against `floor`.
pub fn relative_error(a: f64, b: f64, floor: f64) -> f64 {
    (a - b).abs() / b.abs().max(floor)
}

/// `values` as the lines of an array literal, 8 numbers a line (for the generated tables).
pub fn rust_numbers(values: &[f32]) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    for row in values.chunks(8) {
        s.push_str("       ");
        for x in row {
            write!(s, " {x:e},").unwrap();
        }
        s.push('\n');
    }
    s
}
