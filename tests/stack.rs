//! How much of the calling thread's stack the library uses: the batch and hits functions keep
//! their working memory there (nothing allocates on the evaluation paths), so a renderer's
//! worker threads must have room for it. `tests/c/stack.c` measures each function's deepest
//! reach on a painted stack, in the heavy cases (4096 elements, eight materials in random
//! order, every stream of the hits given); every one must fit in [`LIMIT`], the README's
//! promise.

mod support;

use std::process::Command;
use support::c::{self, Link};

/// The most stack a call may use: three quarters of musl's default thread stack (128 KiB),
/// the smallest default among the C libraries a renderer runs on.
const LIMIT: usize = 96 * 1024;

/// The functions `stack.c` measures.
const FUNCTIONS: [&str; 7] = [
    "cook_torrance_eval",
    "cook_torrance_eval_batch",
    "cook_torrance_eval_batch_indexed",
    "cook_torrance_sample_batch",
    "cook_torrance_eval_hits",
    "cook_torrance_pdf_hits",
    "cook_torrance_sample_hits",
];

#[test]
fn every_function_fits_in_a_small_thread_stack() {
    let dir = c::scratch("stack");
    let source = c::manifest_dir().join("tests/c/stack.c");
    let exe = c::build(&source, &dir, "stack", Link::Static, &[]);
    let out = c::run_ok(&mut Command::new(exe));
    let mut measured = Vec::new();
    for line in out.lines() {
        let words: Vec<&str> = line.split_whitespace().collect();
        if let ["stack", name, bytes] = words[..] {
            let bytes: usize = bytes.parse().expect("a number of bytes");
            measured.push(name);
            assert!(
                bytes <= LIMIT,
                "{name} used {bytes} bytes of the thread's stack, more than {LIMIT}:\n{out}"
            );
        }
    }
    assert_eq!(measured, FUNCTIONS, "{out}");
    println!("{out}");
}
