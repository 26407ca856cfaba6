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
        text.contains(&c::static_deps().join(" ")),
        "README lists the static link flags"
    );
}

#[test]
fn the_preset_table_matches_the_library() {
    use cook_torrance::model::{Material, PRESETS};
    let text = readme();
    let numbers = |cell: &str| -> Vec<f32> {
        cell.split(',')
            .map(|x| x.trim().parse().expect("a number"))
            .collect()
    };
    let mut seen = 0;
    for preset in PRESETS {
        let row = text
            .lines()
            .find(|l| l.starts_with(&format!("| {} |", preset.name)))
            .unwrap_or_else(|| panic!("the README's preset table has no row {}", preset.name));
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        let m: Material = preset.material;
        assert_eq!(numbers(cells[2]), [m.roughness], "{row}");
        assert_eq!(numbers(cells[3]), [m.diffuse.x], "{row}");
        assert_eq!(m.diffuse, glam::Vec3::splat(m.diffuse.x), "{row}");
        assert_eq!(numbers(cells[4]), m.eta.to_array(), "{row}");
        assert_eq!(numbers(cells[5]), m.k.to_array(), "{row}");
        seen += 1;
    }
    let rows = text
        .lines()
        .filter(|l| l.contains("| Rakić") || l.contains("| Johnson"))
        .count();
    assert_eq!(rows, 7, "seven conductor rows");
    assert_eq!(seen, PRESETS.len());
}
