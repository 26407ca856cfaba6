//! Compiling and running C programs against the library built by this `cargo test`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Warnings every C program of the project compiles without.
pub const STRICT: [&str; 4] = ["-Wall", "-Wextra", "-Wpedantic", "-Werror"];

/// The crate's top folder.
pub fn manifest_dir() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// `include/`.
pub fn include_dir() -> PathBuf {
    manifest_dir().join("include")
}

/// The folder holding `libcook_torrance.{a,so}` of this build: `target/<profile>/deps`, beside
/// the test executable, where `cargo test` builds every crate type of the library it links the
/// Rust tests against. The C programs link that very build.
pub fn lib_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let dir = exe.parent().expect("target/<profile>/deps").to_path_buf();
    assert!(
        dir.join("libcook_torrance.a").exists() && dir.join("libcook_torrance.so").exists(),
        "libcook_torrance.a/.so not found in {}, where cargo test builds them",
        dir.display()
    );
    dir
}

/// The static library.
pub fn static_lib() -> PathBuf {
    lib_dir().join("libcook_torrance.a")
}

/// The system libraries the static library needs after it (`rustc --print native-static-libs`),
/// as the Makefile's `STATIC_LIBS` lists them: the one place they are written.
pub fn static_deps() -> Vec<String> {
    let makefile = std::fs::read_to_string(manifest_dir().join("Makefile")).expect("Makefile");
    let line = makefile
        .lines()
        .find_map(|l| l.strip_prefix("STATIC_LIBS := "))
        .expect("the Makefile sets STATIC_LIBS");
    line.split_whitespace().map(str::to_owned).collect()
}

/// A fresh scratch folder for one test: unique to the process and the call, so that tests
/// running in parallel never share one.
pub fn scratch(name: &str) -> PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    let unique = NEXT.fetch_add(1, Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!(
        "cook_torrance-{}-{unique}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

/// Runs a command, returning its output.
pub fn run(cmd: &mut Command) -> Output {
    cmd.output()
        .unwrap_or_else(|e| panic!("cannot run {cmd:?}: {e}"))
}

/// Runs a command and asserts that it succeeds; returns its stdout.
pub fn run_ok(cmd: &mut Command) -> String {
    let out = run(cmd);
    assert!(
        out.status.success(),
        "{cmd:?} failed ({}):\n--- stdout\n{}\n--- stderr\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("UTF-8 output")
}

/// Compiles `source` (a program including the header) to an object file that is thrown away.
pub fn try_syntax_check(compiler: &str, std: &str, source: &str) -> Output {
    let dir = scratch(&format!("syntax-{std}"));
    let ext = if compiler == "c++" { "cpp" } else { "c" };
    let file = dir.join(format!("probe.{ext}"));
    std::fs::write(&file, source).expect("write probe");
    run(Command::new(compiler)
        .arg(format!("-std={std}"))
        .args(STRICT)
        .args(["-c", "-o", "/dev/null"])
        .arg("-I")
        .arg(include_dir())
        .arg(&file))
}

/// As [`try_syntax_check`], asserting success.
pub fn syntax_check(compiler: &str, std: &str, source: &str) {
    let out = try_syntax_check(compiler, std, source);
    assert!(
        out.status.success(),
        "header does not compile as {std}:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The SONAME of the shared library (`libcook_torrance.so.0.<minor>` below 1.0).
pub fn soname() -> String {
    match env!("CARGO_PKG_VERSION_MAJOR") {
        "0" => format!("libcook_torrance.so.0.{}", env!("CARGO_PKG_VERSION_MINOR")),
        major => format!("libcook_torrance.so.{major}"),
    }
}

/// A folder under `dir` where the built shared library is found both as `libcook_torrance.so`
/// (for the linker) and under its SONAME (for the loader), as an installation lays it out.
pub fn shared_lib_dir(dir: &Path) -> PathBuf {
    let lib = dir.join("lib");
    std::fs::create_dir_all(&lib).expect("lib folder");
    let built = lib_dir().join("libcook_torrance.so");
    for name in ["libcook_torrance.so".to_owned(), soname()] {
        let link = lib.join(name);
        let _ = std::fs::remove_file(&link);
        std::os::unix::fs::symlink(&built, &link).expect("symlink");
    }
    lib
}

/// How a C program links the library.
#[derive(Clone, Copy, Debug)]
pub enum Link {
    /// `libcook_torrance.a` and its system libraries.
    Static,
    /// `-lcook_torrance` with an rpath to the build folder.
    Shared,
}

/// Compiles the C99 program `source` (a file) into `dir/name`, strict warnings, linked as `link`;
/// `extra` (flags or further libraries) comes last.
pub fn build(source: &Path, dir: &Path, name: &str, link: Link, extra: &[&str]) -> PathBuf {
    build_sources(&[source.to_path_buf()], dir, name, link, extra)
}

/// The sources of the Embree demo: every `.c` file of `c_examples/demo` and
/// `c_examples/common`, in name order, as the README's `cc` line takes them.
pub fn demo_sources() -> Vec<PathBuf> {
    let mut sources = Vec::new();
    for folder in ["c_examples/demo", "c_examples/common"] {
        let mut files: Vec<PathBuf> = std::fs::read_dir(manifest_dir().join(folder))
            .expect("c_examples folder")
            .map(|e| e.expect("entry").path())
            .filter(|p| p.extension().is_some_and(|e| e == "c"))
            .collect();
        files.sort();
        sources.extend(files);
    }
    sources
}

/// [`build`] for a program of several source files.
pub fn build_sources(
    sources: &[PathBuf],
    dir: &Path,
    name: &str,
    link: Link,
    extra: &[&str],
) -> PathBuf {
    let exe = dir.join(name);
    let mut cmd = Command::new("cc");
    cmd.arg("-std=c99")
        .args(STRICT)
        .arg("-O1")
        .arg("-g")
        .arg("-I")
        .arg(include_dir())
        .arg("-I")
        .arg(manifest_dir().join("c_examples/common"));
    cmd.args(sources).arg("-o").arg(&exe);
    match link {
        Link::Static => {
            cmd.arg(static_lib()).args(static_deps());
        }
        Link::Shared => {
            let lib = shared_lib_dir(dir);
            cmd.arg("-L")
                .arg(&lib)
                .arg(format!("-Wl,-rpath,{}", lib.display()));
            cmd.arg("-lcook_torrance").arg("-lm");
        }
    }
    cmd.args(extra);
    run_ok(&mut cmd);
    exe
}
