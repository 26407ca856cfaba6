//! The C examples as a renderer author builds them: against an installed prefix
//! (`make install-files`), through pkg-config and through CMake, shared and static; `basic`'s
//! output checked; the Embree demo's picture compared with a golden image and checked for
//! facts no tuning fakes; OBJ parsing; valgrind. Where Embree (or CMake, or valgrind) is missing
//! the tests that need it say so loudly and skip, except under `make test`, which installs all
//! three first and sets `COOK_TORRANCE_NO_SKIP=1`: there a skip is a failure.

mod support;

use cook_torrance::model::{self, Material};
use glam::Vec3;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;
use support::c::{self, Link};

fn skip(what: &str) {
    let message = format!("{what} — `make test` installs it (make test-deps)");
    assert!(
        std::env::var_os("COOK_TORRANCE_NO_SKIP").is_none(),
        "COOK_TORRANCE_NO_SKIP is set, and {message}"
    );
    eprintln!("\n*** SKIPPED: {message} ***\n");
}

fn embree_libs() -> Option<Vec<&'static str>> {
    if Path::new("/usr/include/embree4/rtcore.h").exists() {
        Some(vec!["-lembree4", "-lpthread", "-lm"])
    } else if Path::new("/usr/include/embree3/rtcore.h").exists() {
        Some(vec!["-lembree3", "-lpthread", "-lm"])
    } else {
        skip("Embree (libembree-dev) is not installed");
        None
    }
}

fn have(tool: &str) -> bool {
    let found = Command::new(tool)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !found {
        skip(&format!("{tool} is not installed"));
    }
    found
}

/// A prefix holding this build installed by `make install-files`.
fn prefix() -> &'static Path {
    static PREFIX: OnceLock<PathBuf> = OnceLock::new();
    PREFIX.get_or_init(|| {
        let dir = c::scratch("prefix");
        c::run_ok(
            Command::new("make")
                .arg("-C")
                .arg(c::manifest_dir())
                .arg("install-files")
                .arg(format!("LIB_DIR={}", c::lib_dir().display()))
                .arg(format!("PREFIX={}", dir.display())),
        );
        dir
    })
}

fn run_with_prefix(exe: &Path, args: &[&str]) -> String {
    c::run_ok(
        Command::new(exe)
            .args(args)
            .env("LD_LIBRARY_PATH", prefix().join("lib")),
    )
}

/// The lines `basic` prints, each checked against the Rust model.
fn check_basic(stdout: &str) {
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(
        lines[0],
        format!("cook_torrance {}, ABI 2", env!("CARGO_PKG_VERSION"))
    );
    let gold = Material::preset("gold").unwrap();
    let (n, v) = (Vec3::Z, Vec3::new(-0.5, 0.0, 1.0));
    let fmt = |c: Vec3| format!("{:.6} {:.6} {:.6}", c.x, c.y, c.z);
    let mirror = model::eval(&gold, n, Vec3::new(0.5, 0.0, 1.0), v);
    assert_eq!(lines[1], format!("gold, mirror direction: {}", fmt(mirror)));
    assert_eq!(lines[2], "lecture / physical: 3.141593");
    for i in 0..5 {
        let l = Vec3::new(0.5 + 0.25 * i as f32, 0.0, 1.0);
        assert_eq!(
            lines[3 + i],
            format!("batch[{i}]: {}", fmt(model::eval(&gold, n, l, v)))
        );
    }
    assert_eq!(
        lines[8],
        "bad call: invalid material: cook_torrance_eval: m->roughness = -0.1 must be > 0"
    );
    assert_eq!(lines.len(), 9);
}

/// Runs the `basic` (and, with Embree, the `embree_demo`) built into `dir`.
fn check_built_examples(dir: &Path, embree: bool) {
    check_basic(&run_with_prefix(&dir.join("basic"), &[]));
    if embree {
        check_demo_runs(&dir.join("embree_demo"), dir);
    }
}

fn check_demo_runs(exe: &Path, dir: &Path) {
    let out = dir.join("tiny.png");
    let stdout = run_with_prefix(
        exe,
        &[
            "--width",
            "48",
            "--height",
            "27",
            "--spp",
            "1",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert!(stdout.contains("Mrays/s") && out.exists(), "{stdout}");
}

#[test]
fn examples_build_with_pkg_config_shared_and_static() {
    let embree = embree_libs().is_some();
    for static_link in [false, true] {
        let dir = c::scratch(&format!("pkg-config-{static_link}"));
        let mut make = Command::new("make");
        make.arg("-C")
            .arg(c::manifest_dir().join("c_examples"))
            .arg(format!("O={}", dir.display()))
            .env("PKG_CONFIG_PATH", prefix().join("lib/pkgconfig"))
            .arg(dir.join("basic"));
        if static_link {
            make.arg("STATIC=1");
        }
        if embree {
            make.arg(dir.join("embree_demo"));
        }
        c::run_ok(&mut make);
        check_built_examples(&dir, embree);
        let dynamic =
            c::run_ok(Command::new("ldd").arg(dir.join("basic"))).contains("libcook_torrance.so.0");
        assert_eq!(dynamic, !static_link, "linked as asked");
    }
}

#[test]
fn examples_build_with_cmake_shared_and_static() {
    if !have("cmake") {
        return;
    }
    let embree = embree_libs().is_some();
    for static_link in [false, true] {
        let dir = c::scratch(&format!("cmake-{static_link}"));
        c::run_ok(
            Command::new("cmake")
                .arg("-S")
                .arg(c::manifest_dir().join("c_examples"))
                .arg("-B")
                .arg(&dir)
                .arg(format!("-DCMAKE_PREFIX_PATH={}", prefix().display()))
                .arg(format!(
                    "-DCOOK_TORRANCE_STATIC={}",
                    if static_link { "ON" } else { "OFF" }
                )),
        );
        c::run_ok(Command::new("cmake").arg("--build").arg(&dir));
        check_built_examples(&dir, embree);
    }
}

#[test]
fn cmake_package_rejects_an_incompatible_version() {
    if !have("cmake") {
        return;
    }
    let dir = c::scratch("cmake-version");
    std::fs::write(
        dir.join("CMakeLists.txt"),
        "cmake_minimum_required(VERSION 3.13)\nproject(probe C)\nfind_package(cook_torrance 0.3 QUIET)\n\
         if(cook_torrance_FOUND)\n  message(FATAL_ERROR \"0.3 accepted\")\nendif()\n\
         find_package(cook_torrance 0.2 REQUIRED)\n",
    )
    .unwrap();
    c::run_ok(
        Command::new("cmake")
            .arg("-S")
            .arg(&dir)
            .arg("-B")
            .arg(dir.join("build"))
            .arg(format!("-DCMAKE_PREFIX_PATH={}", prefix().display())),
    );
}

/// The demo, built once against this build's static library.
fn demo() -> Option<&'static Path> {
    static DEMO: OnceLock<Option<PathBuf>> = OnceLock::new();
    DEMO.get_or_init(|| {
        let libs = embree_libs()?;
        let dir = c::scratch("demo");
        let sources = c::demo_sources();
        Some(c::build_sources(
            &sources,
            &dir,
            "embree_demo",
            Link::Static,
            &libs,
        ))
    })
    .as_deref()
}

fn render(name: &str, args: &[&str]) -> PathBuf {
    let out = c::scratch(name).join(format!(
        "{name}.{}",
        if name.ends_with("exr") { "exr" } else { "png" }
    ));
    let exe = demo().expect("demo built");
    c::run_ok(Command::new(exe).args(args).arg("--out").arg(&out));
    out
}

const SMALL: [&str; 4] = ["--width", "320", "--height", "180"];

#[test]
fn demo_matches_the_golden_image() {
    if demo().is_none() {
        return;
    }
    let args = [
        &SMALL[..],
        &["--spp", "1", "--bounces", "1", "--threads", "2"],
    ]
    .concat();
    let picture = render("golden", &args);
    let golden_path = c::manifest_dir().join("tests/golden/demo-320x180.png");
    if std::env::var_os("BLESS").is_some() {
        std::fs::copy(&picture, &golden_path).unwrap();
        return;
    }
    let (mean, max) = support::picture::difference(&picture, &golden_path);
    assert!(
        mean <= 1.0 && max <= 64,
        "differs from the golden image: mean {mean:.3}, max {max} (BLESS=1 rewrites it)"
    );
}

/// A sphere of `--describe`.
struct Sphere {
    preset: String,
    m: f32,
    m_y: f32,
    form: String,
    x: f32,
    y: f32,
    r: f32,
    shadow: Option<[f32; 4]>,
}

/// The value of `key=value` on a line of `--describe`.
fn field<'a>(line: &'a str, key: &str) -> Option<&'a str> {
    line.split_whitespace()
        .find_map(|w| w.strip_prefix(key).and_then(|w| w.strip_prefix('=')))
}

/// The lines of `--describe` for the scene of `args`.
fn describe(args: &[&str]) -> String {
    c::run_ok(
        Command::new(demo().unwrap())
            .args(SMALL)
            .args(args)
            .arg("--describe"),
    )
}

fn layout(args: &[&str]) -> Vec<Sphere> {
    describe(args)
        .lines()
        .filter(|line| line.starts_with("sphere "))
        .map(|line| {
            let field = |key: &str| field(line, key);
            let num = |key: &str| field(key).map(|v| v.parse::<f32>().unwrap());
            Sphere {
                preset: line.split_whitespace().nth(1).unwrap().to_owned(),
                m: num("m").unwrap(),
                m_y: num("m_y").unwrap(),
                form: field("form").unwrap().to_owned(),
                x: num("x").unwrap(),
                y: num("y").unwrap(),
                r: num("r").unwrap(),
                shadow: num("shadow_x").map(|sx| {
                    [
                        sx,
                        num("shadow_y").unwrap(),
                        num("lit_x").unwrap(),
                        num("lit_y").unwrap(),
                    ]
                }),
            }
        })
        .collect()
}

/// The pixels of `picture` inside a disc.
fn disc(picture: &image::Rgb32FImage, x: f32, y: f32, r: f32) -> Vec<[f32; 3]> {
    let mut out = Vec::new();
    for py in (y - r).floor() as i32..=(y + r).ceil() as i32 {
        for px in (x - r).floor() as i32..=(x + r).ceil() as i32 {
            let (dx, dy) = (px as f32 + 0.5 - x, py as f32 + 0.5 - y);
            if dx * dx + dy * dy <= r * r
                && px >= 0
                && py >= 0
                && (px as u32) < picture.width()
                && (py as u32) < picture.height()
            {
                let p = picture.get_pixel(px as u32, py as u32).0;
                out.push(p);
            }
        }
    }
    out
}

fn luminance(p: [f32; 3]) -> f32 {
    0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]
}

#[test]
fn demo_picture_shows_the_physics() {
    if demo().is_none() {
        return;
    }
    // Direct light only (no reflections), linear floats: the lobes as they are.
    let args = [&SMALL[..], &["--spp", "4", "--bounces", "0"]].concat();
    let picture = image::open(render("facts-exr", &args)).unwrap().to_rgb32f();
    let spheres = layout(&[]);
    let find = |preset: &str, m: f32, form: &str| {
        spheres
            .iter()
            .find(|s| s.preset == preset && (s.m - m).abs() < 1e-3 && s.form == form)
            .expect("sphere")
    };

    // Gold's lit pixels are redder than blue.
    let gold = find("gold", 0.2, "physical");
    let lit: Vec<_> = disc(&picture, gold.x, gold.y, 0.8 * gold.r)
        .into_iter()
        .filter(|p| luminance(*p) > 0.01)
        .collect();
    assert!(lit.len() > 10);
    let (red, blue): (f32, f32) = lit
        .iter()
        .fold((0.0, 0.0), |(r, b), p| (r + p[0], b + p[2]));
    assert!(red > 1.5 * blue, "gold: red {red}, blue {blue}");

    // Highlights shrink as m falls: the area at half the peak, on silver (no diffuse term).
    let half_max_area = |m: f32| {
        let s = find("silver", m, "physical");
        let pixels = disc(&picture, s.x, s.y, 0.95 * s.r);
        let peak = pixels.iter().map(|p| luminance(*p)).fold(0.0, f32::max);
        let area = pixels
            .iter()
            .filter(|p| luminance(**p) >= 0.5 * peak)
            .count() as f32;
        area / (s.r * s.r) // per unit of the sphere's size in the picture
    };
    let (sharp, medium, rough) = (half_max_area(0.05), half_max_area(0.2), half_max_area(0.6));
    assert!(
        sharp < medium && medium < rough,
        "highlight areas {sharp} {medium} {rough}"
    );

    // The TOG 1982 row reflects four times the physical specular: brighter highlights.
    let peak = |s: &Sphere| {
        disc(&picture, s.x, s.y, 0.95 * s.r)
            .iter()
            .map(|p| luminance(*p))
            .fold(0.0, f32::max)
    };
    let (tog, physical) = (
        peak(find("silver", 0.2, "tog1982")),
        peak(find("silver", 0.2, "physical")),
    );
    assert!(
        tog > 2.0 * physical,
        "TOG 1982 peak {tog}, physical {physical}"
    );

    // Shadows are darker than lit ground of the same colour.
    let pairs: Vec<_> = spheres.iter().filter_map(|s| s.shadow).collect();
    assert!(pairs.len() >= 5, "the demo finds visible shadows");
    let mut ratios: Vec<f32> = pairs
        .iter()
        .map(|&[sx, sy, lx, ly]| {
            let shadow = disc(&picture, sx, sy, 1.5)
                .iter()
                .map(|p| luminance(*p))
                .sum::<f32>();
            let lit = disc(&picture, lx, ly, 1.5)
                .iter()
                .map(|p| luminance(*p))
                .sum::<f32>();
            assert!(
                shadow < 0.95 * lit,
                "shadow at ({sx}, {sy}) {shadow} vs lit ({lx}, {ly}) {lit}"
            );
            shadow / lit
        })
        .collect();
    ratios.sort_by(f32::total_cmp);
    assert!(
        ratios[ratios.len() / 2] < 0.6,
        "shadow / lit ratios {ratios:?}"
    );
}

/// The spread of a highlight: the standard deviations along x and y of the pixels of the disc
/// at `s` that reach half its peak luminance.
fn highlight_spread(picture: &image::Rgb32FImage, s: &Sphere) -> (f32, f32) {
    let r = 0.95 * s.r;
    let mut pixels = Vec::new();
    for py in (s.y - r).floor() as u32..=(s.y + r).ceil() as u32 {
        for px in (s.x - r).floor() as u32..=(s.x + r).ceil() as u32 {
            let (dx, dy) = (px as f32 + 0.5 - s.x, py as f32 + 0.5 - s.y);
            if dx * dx + dy * dy <= r * r {
                pixels.push((dx, dy, luminance(picture.get_pixel(px, py).0)));
            }
        }
    }
    let peak = pixels.iter().map(|p| p.2).fold(0.0, f32::max);
    let bright: Vec<_> = pixels.iter().filter(|p| p.2 >= 0.5 * peak).collect();
    assert!(bright.len() >= 3, "a highlight on {}", s.preset);
    let n = bright.len() as f32;
    let spread = |coord: fn(&&(f32, f32, f32)) -> f32| {
        let mean = bright.iter().map(coord).sum::<f32>() / n;
        (bright
            .iter()
            .map(|p| (coord(p) - mean).powi(2))
            .sum::<f32>()
            / n)
            .sqrt()
    };
    (spread(|p| p.0), spread(|p| p.1))
}

#[test]
fn textured_demo_shows_brushed_highlights_and_puddles() {
    if demo().is_none() {
        return;
    }
    let scene = ["--scene", "textured"];
    let args = [&SMALL[..], &scene, &["--spp", "4", "--bounces", "0"]].concat();
    let picture = image::open(render("textured-exr", &args))
        .unwrap()
        .to_rgb32f();
    let spheres = layout(&scene);
    let find = |name: &str| spheres.iter().find(|s| s.preset == name).expect(name);

    // The tangent runs along the circles of latitude, horizontal in the picture where the key
    // light's highlight is: the highlight stretches along the larger roughness.
    let along = find("brushed_along");
    let across = find("brushed_across");
    assert!(along.m > along.m_y && across.m < across.m_y);
    let (ax, ay) = highlight_spread(&picture, along);
    let (cx, cy) = highlight_spread(&picture, across);
    let (ix, iy) = highlight_spread(&picture, find("isotropic"));
    eprintln!(
        "highlight spreads x/y in pixels: along {ax:.1}/{ay:.1}, across {cx:.1}/{cy:.1}, \
         isotropic {ix:.1}/{iy:.1}"
    );
    assert!(ax > 2.0 * ay, "brushed along t: {ax} x {ay}");
    assert!(cy > 2.0 * cx, "brushed across t: {cx} x {cy}");
    assert!(
        ix < 2.0 * iy && iy < 2.0 * ix,
        "isotropic round: {ix} x {iy}"
    );

    // The ground's colour comes from its map per hit: a wet patch is darker than dry ground
    // under the same lights.
    let describe = describe(&scene);
    let ground = describe
        .lines()
        .find(|l| l.starts_with("ground "))
        .expect("a wet and a dry ground point");
    let at = |x: &str, y: &str| {
        let (x, y) = (field(ground, x).unwrap(), field(ground, y).unwrap());
        let pixels = disc(&picture, x.parse().unwrap(), y.parse().unwrap(), 1.5);
        pixels.iter().map(|p| luminance(*p)).sum::<f32>() / pixels.len() as f32
    };
    let (wet, dry) = (at("wet_x", "wet_y"), at("dry_x", "dry_y"));
    assert!(wet < 0.5 * dry, "wet ground {wet}, dry ground {dry}");

    // The path tracer samples the brushed metals through cook_torrance_sample_hits.
    let out = render(
        "textured-path-png",
        &[&SMALL[..], &scene, &["--mode", "path", "--spp", "2"]].concat(),
    );
    assert!(image::open(out).is_ok());
}

#[test]
fn demo_rejects_bad_options() {
    let Some(exe) = demo() else { return };
    for args in [
        &["--width", "0"][..],
        &["--spp", "x"],
        &["--bogus"],
        &["--width"],
        &["--exposure", "nan"],
    ] {
        let out = c::run(Command::new(exe).args(args));
        assert!(!out.status.success(), "{args:?} accepted");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            stderr.contains("bad option") && stderr.contains("usage:"),
            "{stderr}"
        );
    }
    let help = c::run_ok(Command::new(exe).arg("--help"));
    assert!(help.contains("--scene"));
    let out = c::run(Command::new(exe).args([
        "--width",
        "8",
        "--height",
        "8",
        "--out",
        "/nonexistent/dir/x.png",
    ]));
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("No such file or directory"));
}

#[test]
fn obj_scenes_load_and_malformed_ones_are_reported_with_their_line() {
    let Some(exe) = demo() else { return };
    let data = c::manifest_dir().join("tests/data");
    let dir = c::scratch("obj");
    let tiny = [
        "--width",
        "32",
        "--height",
        "18",
        "--spp",
        "1",
        "--threads",
        "1",
    ];
    let out = dir.join("ok.png");
    c::run_ok(
        Command::new(exe)
            .args(tiny)
            .arg("--scene")
            .arg(data.join("all_index_forms.obj"))
            .arg("--out")
            .arg(&out),
    );
    let picture = image::open(&out).unwrap().to_rgb8();
    let centre = picture.get_pixel(16, 9).0;
    assert!(
        centre[0] > centre[2],
        "the gold mesh fills the middle of the picture: {centre:?}"
    );
    for (file, line, words) in [
        ("bad_vertex.obj", 3, "expected three numbers"),
        ("bad_index.obj", 5, "face index out of range"),
        ("bad_face.obj", 4, "a face needs at least three"),
        ("bad_token.obj", 4, "malformed face"),
    ] {
        let path = data.join(file);
        let out = c::run(
            Command::new(exe)
                .args(tiny)
                .arg("--scene")
                .arg(&path)
                .arg("--out")
                .arg(dir.join("x.png")),
        );
        assert!(!out.status.success(), "{file} accepted");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            stderr.contains(&format!("{file}:{line}: {words}")),
            "{file}: {stderr}"
        );
    }
    let missing = c::run(
        Command::new(exe)
            .args(tiny)
            .args(["--scene", "/nonexistent.obj"]),
    );
    assert!(String::from_utf8_lossy(&missing.stderr).contains("No such file or directory"));
    // The real meshes of the workplace's shared/data, when this checkout has it beside it
    // (Spot has vt and f v/vt): data outside the repository, which no install provides, so
    // its absence is noted, not a skip; tests/data covers every index form.
    let meshes = c::manifest_dir().join("../shared/data/meshes");
    for name in ["spot.obj", "teapot.obj"] {
        let path = meshes.join(name);
        if !path.exists() {
            eprintln!("note: {} is absent; not rendered", path.display());
            continue;
        }
        c::run_ok(
            Command::new(exe)
                .args(tiny)
                .arg("--scene")
                .arg(&path)
                .arg("--out")
                .arg(dir.join(format!("{name}.png"))),
        );
    }
}

#[test]
fn basic_and_a_tiny_render_are_clean_under_valgrind() {
    if !have("valgrind") {
        return;
    }
    let dir = c::scratch("valgrind");
    let basic = c::build(
        &c::manifest_dir().join("c_examples/basic.c"),
        &dir,
        "basic",
        Link::Static,
        &[],
    );
    let valgrind = |exe: &Path, args: &[&str]| {
        c::run_ok(
            Command::new("valgrind")
                .args([
                    "-q",
                    "--error-exitcode=99",
                    "--leak-check=full",
                    "--errors-for-leak-kinds=definite,indirect",
                ])
                .args(["--show-possibly-lost=no"])
                .arg(exe)
                .args(args),
        )
    };
    check_basic(&valgrind(&basic, &[]));
    if let Some(exe) = demo() {
        let out = dir.join("tiny.png");
        valgrind(
            exe,
            &[
                "--width",
                "32",
                "--height",
                "18",
                "--spp",
                "1",
                "--threads",
                "2",
                "--bounces",
                "1",
                "--out",
                out.to_str().unwrap(),
            ],
        );
        let obj = c::manifest_dir().join("tests/data/all_index_forms.obj");
        valgrind(
            exe,
            &[
                "--width",
                "16",
                "--height",
                "9",
                "--spp",
                "1",
                "--threads",
                "1",
                "--scene",
                obj.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ],
        );
        let bad = c::manifest_dir().join("tests/data/bad_index.obj");
        let failed = c::run(
            Command::new("valgrind")
                .args([
                    "-q",
                    "--error-exitcode=99",
                    "--leak-check=full",
                    "--errors-for-leak-kinds=definite,indirect",
                ])
                .arg(exe)
                .arg("--scene")
                .arg(bad),
        );
        assert_eq!(
            failed.status.code(),
            Some(1),
            "a malformed file fails cleanly, without leaks: {}",
            String::from_utf8_lossy(&failed.stderr)
        );
    }
}

#[test]
fn path_traced_furnace_shows_the_quadrature_albedo() {
    use cook_torrance::model::multiscatter::quadrature::furnace_albedo;
    use cook_torrance::model::{Distribution, Fresnel, Masking, Multiscatter};
    if demo().is_none() {
        return;
    }
    let size = ["--width", "192", "--height", "108"];
    let spheres = layout(&[&["--scene", "furnace"][..], &size].concat());
    assert_eq!(
        spheres.len(),
        12,
        "a row of 4 roughnesses per compensation mode"
    );
    let args = [
        &["--scene", "furnace", "--mode", "path", "--spp", "2048"][..],
        &size,
    ]
    .concat();
    let picture = image::open(render("furnace-exr", &args))
        .unwrap()
        .to_rgb32f();
    let published = Material {
        distribution: Distribution::Ggx,
        masking: Masking::Smith,
        fresnel: Fresnel::One,
        roughness: 0.5,
        diffuse: Vec3::ZERO,
        ..Material::DEFAULT
    };
    let e = furnace_albedo(&published, 1.0).x;
    assert!(
        (e - 0.6878).abs() < 2e-3,
        "quadrature {e} vs the published 0.6878"
    );
    for sphere in &spheres {
        // The centre of a sphere is seen at normal incidence: its pixels show E(μ = 1).
        let (cx, cy) = (sphere.x.floor() as u32, sphere.y.floor() as u32);
        assert!(sphere.r > 7.0, "{} px: too small to measure", sphere.r);
        let mut sum = 0.0f64;
        for y in cy - 1..=cy + 1 {
            for x in cx - 1..=cx + 1 {
                sum += f64::from(picture.get_pixel(x, y).0[1]);
            }
        }
        let measured = sum / 9.0;
        let multiscatter = match sphere.preset.as_str() {
            "none" => Multiscatter::None,
            "scale" => Multiscatter::Scale,
            "lobe" => Multiscatter::Lobe,
            other => panic!("a furnace sphere named {other}"),
        };
        // The directional albedo of the sphere's material by quadrature of eval (no sampling).
        let material = Material {
            roughness: sphere.m,
            multiscatter,
            ..published
        };
        let e = furnace_albedo(&material, 1.0).x;
        eprintln!(
            "furnace {multiscatter:?} m {}: pixel {measured:.4}, quadrature albedo {e:.4}",
            sphere.m
        );
        assert!(
            (measured - e).abs() < 0.01 * e,
            "{multiscatter:?} m {}: pixel {measured}, albedo {e}",
            sphere.m
        );
        if multiscatter != Multiscatter::None {
            // The contract's [0.99, 1], plus the tables' interpolation error and the noise.
            assert!(
                (0.99..1.002).contains(&e) && measured > 0.985,
                "{multiscatter:?} m {}: pixel {measured}, albedo {e}",
                sphere.m
            );
        }
    }
    // Path mode renders the default scene too.
    let out = render(
        "path-png",
        &[&SMALL[..], &["--mode", "path", "--spp", "2"]].concat(),
    );
    assert!(image::open(out).is_ok());
}
