//! The README stays true: its C example compiles with the project's strict flags and runs,
//! and the numbers it quotes are the ones the code has.

mod support;

use std::process::Command;
use support::c::{self, Link};

fn readme() -> String {
    std::fs::read_to_string(c::manifest_dir().join("README.md")).expect("README.md")
}

/// The fenced blocks of `language` in the README.
fn blocks(language: &str) -> Vec<String> {
    let text = readme();
    let fence = format!("```{language}\n");
    text.split(&fence)
        .skip(1)
        .map(|rest| rest.split("```").next().unwrap().to_owned())
        .collect()
}

#[test]
fn the_c_example_compiles_and_runs() {
    let examples = blocks("c");
    assert!(!examples.is_empty(), "the README has a C example");
    for (i, source) in examples.iter().enumerate() {
        let dir = c::scratch(&format!("readme-{i}"));
        let file = dir.join("example.c");
        std::fs::write(&file, source).unwrap();
        for link in [Link::Static, Link::Shared] {
            let exe = c::build(&file, &dir, &format!("example-{link:?}"), link, &[]);
            c::run_ok(&mut Command::new(exe));
        }
    }
}

#[test]
fn the_quoted_soname_and_static_flags_are_current() {
    let text = readme();
    assert!(
        text.contains(&c::soname()),
        "README names the SONAME {}",
        c::soname()
    );
    assert!(
        text.contains(&c::STATIC_DEPS.join(" ")),
        "README lists the static link flags"
    );
}
