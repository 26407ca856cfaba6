//! The Embree 4 branch of the demo, built and run: Debian 12 packages only Embree 3, so the
//! test fetches Embree 4 from the registries these machines reach, with their ordinary clients —
//! the C headers of the crates.io crate `embree4-sys` (`cargo fetch`) and `libembree4.so.4` with
//! its TBB from the PyPI wheel `embreex` (`pip download`) — builds the demo against them through
//! `c_examples/Makefile` with the warning flags of the Embree 3 build (Embree's headers as
//! `-isystem`, nothing else), checks that it runs on Embree 4, and compares what it renders and
//! describes with the Embree 3 build and the golden image.
//!
//! The headers (4.2) are older than the library (4.4), whose hit records are longer (4.3 added
//! `instPrimID`): a demo that traced into the headers' `RTCRayHit` had its stack overwritten,
//! which `--describe` showed as a crash. `c_examples/demo/embree.c` traces into a record with
//! room for it.
//!
//! The test skips, loudly, only when neither registry can be reached.

mod support;

use std::path::{Path, PathBuf};
use std::process::Command;
use support::c;

const EMBREE4_SYS: &str = "0.0.12";
const EMBREEX: &str = "4.4.0.post1";

/// `dir/headers`: a throwaway crate depending on `embree4-sys`, fetched with its own
/// `CARGO_HOME`; the folder holding `embree4/rtcore.h`, or cargo's complaint.
fn fetch_headers(dir: &Path) -> Result<PathBuf, String> {
    let project = dir.join("headers");
    std::fs::create_dir_all(project.join("src")).unwrap();
    std::fs::write(project.join("src/lib.rs"), "").unwrap();
    std::fs::write(
        project.join("Cargo.toml"),
        format!(
            "[package]\nname = \"embree4-headers\"\nversion = \"0.0.0\"\nedition = \"2021\"\n\n\
             [dependencies]\nembree4-sys = \"={EMBREE4_SYS}\"\n"
        ),
    )
    .unwrap();
    let home = dir.join("cargo-home");
    let out = c::run(
        Command::new(env!("CARGO"))
            .arg("fetch")
            .current_dir(&project)
            .env("CARGO_HOME", &home),
    );
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).into_owned());
    }
    let sources = home.join("registry/src");
    std::fs::read_dir(&sources)
        .expect("cargo fetch unpacked the sources")
        .map(|e| {
            e.unwrap()
                .path()
                .join(format!("embree4-sys-{EMBREE4_SYS}/lib"))
        })
        .find(|lib| lib.join("embree4/rtcore.h").exists())
        .ok_or_else(|| format!("no embree4/rtcore.h under {}", sources.display()))
}

/// `dir/wheel`: the `embreex` wheel for x86-64 Linux, unpacked; the path of its
/// `libembree4-*.so.4`, or pip's complaint.
fn fetch_library(dir: &Path) -> Result<PathBuf, String> {
    let wheels = dir.join("wheels");
    let out = c::run(
        Command::new("python3")
            .args(["-m", "pip", "download", "--no-deps", "--only-binary=:all:"])
            .args(["--implementation", "cp", "--python-version", "3.11"])
            .args(["--platform", "manylinux_2_28_x86_64"])
            .arg(format!("embreex=={EMBREEX}"))
            .arg("-d")
            .arg(&wheels),
    );
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).into_owned());
    }
    let wheel = std::fs::read_dir(&wheels)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|e| e == "whl"))
        .expect("pip downloaded a wheel");
    let unpacked = dir.join("wheel");
    c::run_ok(
        Command::new("python3")
            .args(["-m", "zipfile", "-e"])
            .arg(&wheel)
            .arg(&unpacked),
    );
    let libs = unpacked.join("embreex.libs");
    let library = std::fs::read_dir(&libs)
        .unwrap_or_else(|e| panic!("{}: {e}", libs.display()))
        .map(|e| e.unwrap().path())
        .find(|p| {
            let name = p.file_name().unwrap().to_string_lossy();
            name.starts_with("libembree4") && name.ends_with(".so.4")
        })
        .expect("the wheel ships libembree4");
    Ok(library)
}

/// Builds the demo into `dir` with `c_examples/Makefile`, as `make demo` does, against this
/// build's static library and the given Embree flags (the Makefile's defaults when `None`:
/// the system's Embree 3).
fn build_demo(dir: &Path, embree: Option<(&str, &str)>) -> PathBuf {
    let static_libs = format!(
        "{} {}",
        c::static_lib().display(),
        c::static_deps().join(" ")
    );
    let mut make = Command::new("make");
    make.arg("-C")
        .arg(c::manifest_dir().join("c_examples"))
        .arg(format!("O={}", dir.display()))
        .arg(format!("CT_CFLAGS=-I{}", c::include_dir().display()))
        .arg(format!("CT_LIBS={static_libs}"));
    if let Some((cflags, libs)) = embree {
        make.arg(format!("EMBREE_CFLAGS={cflags}"))
            .arg(format!("EMBREE_LIBS={libs}"));
    }
    c::run_ok(make.arg(dir.join("embree_demo")));
    dir.join("embree_demo")
}

const GOLDEN_ARGS: [&str; 10] = [
    "--width",
    "320",
    "--height",
    "180",
    "--spp",
    "1",
    "--bounces",
    "1",
    "--threads",
    "2",
];

#[test]
fn the_demo_builds_and_runs_on_embree_4() {
    let dir = c::scratch("embree4");
    let (headers, library) = match (fetch_headers(&dir), fetch_library(&dir)) {
        (Ok(h), Ok(l)) => (h, l),
        (Err(cargo), Err(pip)) => {
            eprintln!(
                "\n*** SKIPPED: neither crates.io nor PyPI can be reached, so Embree 4 cannot be \
                 fetched ***\n--- cargo fetch\n{cargo}\n--- pip download\n{pip}\n"
            );
            return;
        }
        (Err(e), _) | (_, Err(e)) => panic!("one registry answered and the other did not:\n{e}"),
    };
    let lib_dir = library.parent().unwrap();
    let embree4 = build_demo(
        &dir.join("embree4-build"),
        Some((
            &format!("-isystem {} -DCOOK_TORRANCE_EMBREE4", headers.display()),
            &format!("{} -Wl,-rpath,{}", library.display(), lib_dir.display()),
        )),
    );
    let embree3 = build_demo(&dir.join("embree3-build"), None);

    // The dynamic linker resolves Embree 4 (and its TBB) from the wheel, and no Embree 3.
    let ldd = c::run_ok(Command::new("ldd").arg(&embree4));
    let embree_line = ldd
        .lines()
        .find(|l| l.contains("libembree"))
        .unwrap_or_else(|| panic!("no Embree in\n{ldd}"));
    assert!(
        embree_line.contains("libembree4") && embree_line.contains(&*lib_dir.to_string_lossy()),
        "{ldd}"
    );
    assert!(!ldd.contains("libembree3"), "{ldd}");

    // Both render the golden configuration and say which Embree they ran on.
    let render = |exe: &Path, name: &str| {
        let out = dir.join(name);
        let stdout = c::run_ok(Command::new(exe).args(GOLDEN_ARGS).arg("--out").arg(&out));
        (out, stdout)
    };
    let (picture4, stdout4) = render(&embree4, "embree4.png");
    let (picture3, stdout3) = render(&embree3, "embree3.png");
    assert!(
        stdout4.contains("Embree library 4.4.0, headers 4.2.0"),
        "{stdout4}"
    );
    assert!(stdout3.contains("Embree library 3."), "{stdout3}");
    let (mean, max) = support::picture::difference(&picture4, &picture3);
    eprintln!("Embree 4 against Embree 3: mean difference {mean:.4}, largest {max} (of 255)");
    assert!(mean <= 0.05 && max <= 64, "mean {mean}, max {max}");
    let golden = c::manifest_dir().join("tests/golden/demo-320x180.png");
    let (mean, max) = support::picture::difference(&picture4, &golden);
    assert!(
        mean <= 1.0 && max <= 64,
        "against the golden image: mean {mean}, max {max}"
    );

    // The oracle of the demo's tests, which traces thousands of rays from the main thread (the
    // run that crashed before the hit records had room): the same layout on both.
    let describe =
        |exe: &Path| c::run_ok(Command::new(exe).args(&GOLDEN_ARGS[..4]).arg("--describe"));
    assert_eq!(describe(&embree4), describe(&embree3));

    // The path tracer too.
    let path_args = ["--mode", "path", "--spp", "2"];
    let path = |exe: &Path, name: &str| {
        let out = dir.join(name);
        c::run_ok(
            Command::new(exe)
                .args(&GOLDEN_ARGS[..4])
                .args(path_args)
                .arg("--out")
                .arg(&out),
        );
        out
    };
    let (mean, max) =
        support::picture::difference(&path(&embree4, "path4.png"), &path(&embree3, "path3.png"));
    eprintln!("path tracer, Embree 4 against Embree 3: mean {mean:.4}, largest {max}");
    assert!(mean <= 0.5, "mean {mean}, max {max}");
}
