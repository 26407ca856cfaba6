//! `cook_torrance_image_write`: PNG is sRGB-encoded with the real transfer function, EXR keeps
//! exact floats, HDR is linear, and every error has its status, a message, and no file left.

mod support;

use cook_torrance::ffi::*;
use cook_torrance::picture::rgbe::encode;
use cook_torrance_status as S;
use std::ffi::{CStr, CString, c_char};
use std::path::Path;
use std::ptr::null;

fn write(path: &Path, rgb: &[f32], w: u32, h: u32, exposure: f32) -> S {
    let c = CString::new(path.to_str().unwrap()).unwrap();
    unsafe { cook_torrance_image_write(c.as_ptr(), rgb.as_ptr(), w, h, exposure) }
}

fn last_error() -> String {
    let mut buf = [0 as c_char; 512];
    unsafe { cook_torrance_last_error(buf.as_mut_ptr(), buf.len()) };
    unsafe { CStr::from_ptr(buf.as_ptr()) }
        .to_string_lossy()
        .into_owned()
}

/// The sRGB curve, written from IEC 61966-2-1 in f64.
fn srgb(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    if x <= 0.0031308 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

/// Linear levels across the curve's two pieces, the clamp, and its ends.
const LEVELS: [f32; 10] = [0.0, 0.001, 0.0031308, 0.01, 0.05, 0.18, 0.5, 0.75, 1.0, 3.0];

fn gradient() -> Vec<f32> {
    // One row per channel offset so that r, g and b differ.
    let mut rgb = Vec::new();
    for row in 0..2 {
        for (i, &x) in LEVELS.iter().enumerate() {
            let y = LEVELS[(i + row) % LEVELS.len()];
            rgb.extend([x, y, 0.5 * x]);
        }
    }
    rgb
}

#[test]
fn png_is_srgb_encoded_and_clamped() {
    let dir = support::c::scratch("png");
    let rgb = gradient();
    for (exposure, name) in [(0.0f32, "gradient.png"), (1.0, "GRADIENT.PNG")] {
        let path = dir.join(name);
        assert_eq!(
            write(&path, &rgb, LEVELS.len() as u32, 2, exposure),
            S::Ok,
            "{}",
            last_error()
        );
        let decoded = image::open(&path).expect("decodes").to_rgb8();
        assert_eq!(decoded.dimensions(), (LEVELS.len() as u32, 2));
        let scale = 2f64.powf(exposure as f64);
        for (got, &x) in decoded.as_raw().iter().zip(&rgb) {
            let want = (255.0 * srgb(x as f64 * scale)).round() as u8;
            assert_eq!(*got, want, "linear {x} at exposure {exposure}");
        }
    }
    // A few values of the curve, by hand: 0.18 (middle grey) is 118, 0.5 is 188.
    let decoded = image::open(dir.join("gradient.png")).unwrap().to_rgb8();
    assert_eq!(decoded.get_pixel(5, 0)[0], 118);
    assert_eq!(decoded.get_pixel(6, 0)[0], 188);
    assert_eq!(decoded.get_pixel(9, 0)[0], 255, "3.0 is clamped");
}

#[test]
fn exr_keeps_exact_floats_and_hdr_is_linear() {
    let dir = support::c::scratch("exr");
    let rgb: Vec<f32> = (0..4 * 3 * 3)
        .map(|i| (i as f32 * 0.37).sin().abs() * 10.0 + 1e-3 * i as f32)
        .collect();
    let path = dir.join("exact.exr");
    assert_eq!(write(&path, &rgb, 4, 3, 0.0), S::Ok, "{}", last_error());
    let decoded = image::open(&path).expect("decodes").to_rgb32f();
    assert_eq!(decoded.as_raw(), &rgb, "EXR round trip is exact");
    let path = dir.join("scaled.Exr");
    assert_eq!(write(&path, &rgb, 4, 3, 2.0), S::Ok);
    let decoded = image::open(&path).unwrap().to_rgb32f();
    let scaled: Vec<f32> = rgb.iter().map(|x| x * 4.0).collect();
    assert_eq!(
        decoded.as_raw(),
        &scaled,
        "exposure 2 multiplies by 4 exactly"
    );

    let path = dir.join("linear.hdr");
    assert_eq!(write(&path, &rgb, 4, 3, 0.0), S::Ok, "{}", last_error());
    let decoded = image::open(&path).unwrap().to_rgb32f();
    for (got, want) in decoded.as_raw().iter().zip(&rgb) {
        // RGBE keeps an 8-bit mantissa per channel, relative to the pixel's largest channel.
        assert!((got - want).abs() <= 0.01 * 10.0, "{got} vs {want}");
    }
}

fn entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn invalid_arguments() {
    let dir = support::c::scratch("bad-args");
    let rgb = [0.5f32; 3 * 4];
    let f = "cook_torrance_image_write";
    let check = |status: S, want: S, words: &[&str]| {
        assert_eq!(status, want, "{}", last_error());
        let message = last_error();
        assert!(message.starts_with(f), "{message}");
        for w in words {
            assert!(message.contains(w), "{message:?} lacks {w:?}");
        }
    };
    unsafe {
        check(
            cook_torrance_image_write(null(), rgb.as_ptr(), 2, 2, 0.0),
            S::NullPointer,
            &["path is NULL"],
        );
        let p = CString::new(dir.join("x.png").to_str().unwrap()).unwrap();
        check(
            cook_torrance_image_write(p.as_ptr(), null(), 2, 2, 0.0),
            S::NullPointer,
            &["rgb is NULL"],
        );
        check(
            cook_torrance_image_write(p.as_ptr(), rgb.as_ptr(), 0, 2, 0.0),
            S::InvalidArgument,
            &["width and height"],
        );
        check(
            cook_torrance_image_write(p.as_ptr(), rgb.as_ptr(), 2, 0, 0.0),
            S::InvalidArgument,
            &["width and height"],
        );
        check(
            cook_torrance_image_write(p.as_ptr(), rgb.as_ptr(), u32::MAX, u32::MAX, 0.0),
            S::InvalidArgument,
            &["overflow"],
        );
        check(
            cook_torrance_image_write(p.as_ptr(), rgb.as_ptr(), 2, 2, f32::NAN),
            S::InvalidArgument,
            &["exposure"],
        );
        check(
            cook_torrance_image_write(p.as_ptr(), rgb.as_ptr(), 2, 2, f32::INFINITY),
            S::InvalidArgument,
            &["exposure"],
        );
        for name in ["x.jpg", "x", "x.png.txt", "png"] {
            let p = CString::new(dir.join(name).to_str().unwrap()).unwrap();
            check(
                cook_torrance_image_write(p.as_ptr(), rgb.as_ptr(), 2, 2, 0.0),
                S::InvalidArgument,
                &["extension"],
            );
        }
        let not_utf8 = c"/tmp/\xff\xfe.png";
        check(
            cook_torrance_image_write(not_utf8.as_ptr(), rgb.as_ptr(), 2, 2, 0.0),
            S::InvalidArgument,
            &["UTF-8"],
        );
    }
    assert!(
        entries(&dir).is_empty(),
        "no file written: {:?}",
        entries(&dir)
    );
}

#[test]
fn unwritable_paths_give_io_with_the_system_message_and_leave_nothing() {
    let dir = support::c::scratch("io");
    let rgb = [0.5f32; 3 * 4];
    std::fs::write(dir.join("a-file"), b"x").unwrap();
    let cases = [
        (
            dir.join("missing/folder/x.png"),
            "No such file or directory",
        ),
        (dir.join("a-file/x.exr"), "Not a directory"),
    ];
    for (path, os_message) in &cases {
        assert_eq!(write(path, &rgb, 2, 2, 0.0), S::Io, "{path:?}");
        let message = last_error();
        assert!(
            message.contains("cannot write") && message.contains(os_message),
            "{message}"
        );
        assert!(
            message.contains(path.to_str().unwrap()),
            "names the file asked for: {message}"
        );
    }
    assert_eq!(
        entries(&dir),
        vec!["a-file".to_string()],
        "no partial files"
    );
}

#[test]
fn rust_api_checks_the_pixel_count() {
    let e = cook_torrance::picture::write(Path::new("/tmp/never.png"), &[0.0; 5], 2, 1, 0.0)
        .unwrap_err();
    assert!(e.to_string().contains("rgb holds 5 floats"), "{e}");
    assert!(!Path::new("/tmp/never.png").exists());
}

/// Pixel values across the whole `f32` range, non-finite ones included.
const EXTREMES: [f32; 12] = [
    0.0,
    f32::from_bits(1), // 2^-149
    1e-39,
    f32::MIN_POSITIVE,
    6.2e-31,
    0.18,
    1.0,
    1e30,
    f32::MAX,
    -1.0,
    f32::INFINITY,
    f32::NAN,
];
const EXPOSURES: [f32; 9] = [
    -1000.0, -200.0, -128.0, -0.5, 0.0, 1.0, 128.0, 200.0, 1000.0,
];

/// `x · 2^exposure` in `f64` with the documented treatment of non-finite pixels (NaN is 0,
/// `±∞` is `±FLT_MAX`): the value every format must store, or its nearest representable.
fn exact_exposed(x: f32, exposure: f32) -> f64 {
    let x = if x.is_nan() {
        0.0
    } else {
        f64::from(x).clamp(-f64::from(f32::MAX), f64::from(f32::MAX))
    };
    if x == 0.0 {
        return 0.0;
    }
    x * 2f64.powf(f64::from(exposure))
}

/// Every format stores the correctly rounded value of every finite pixel at every exposure, or
/// the nearest value it holds, and treats NaN and infinities the same way.
#[test]
fn every_format_stores_every_value_at_every_exposure() {
    let dir = support::c::scratch("extremes");
    // One pixel per value, each channel the same value: a picture of 12 × 1.
    let rgb: Vec<f32> = EXTREMES.iter().flat_map(|&x| [x, x, x]).collect();
    let width = EXTREMES.len() as u32;
    // RGBE: m · 2^(E − 136), m ≤ 255, 1 ≤ E ≤ 255.
    let hdr_max = 255.0 * 2f64.powi(119);
    let hdr_step = |v: f64| 2f64.powi(((v.log2().floor() as i32 + 1 + 128).clamp(1, 255)) - 136);
    for exposure in EXPOSURES {
        for ext in ["exr", "hdr", "png"] {
            let path = dir.join(format!("x{exposure}.{ext}"));
            assert_eq!(
                write(&path, &rgb, width, 1, exposure),
                S::Ok,
                "{}",
                last_error()
            );
            let decoded = image::open(&path).unwrap();
            for (i, &x) in EXTREMES.iter().enumerate() {
                let want = exact_exposed(x, exposure);
                let what = format!("{ext}, pixel {x:e}, exposure {exposure}");
                match ext {
                    "exr" => {
                        let got = decoded.to_rgb32f().as_raw()[3 * i];
                        let nearest = want.clamp(-f64::from(f32::MAX), f64::from(f32::MAX)) as f32;
                        assert_eq!(got, nearest, "{what}");
                        assert!(!got.is_nan(), "{what}");
                    }
                    "hdr" => {
                        let got = f64::from(decoded.to_rgb32f().as_raw()[3 * i]);
                        let want = want.max(0.0);
                        if want >= hdr_max {
                            assert_eq!(got, hdr_max, "{what}");
                        } else if want > 0.0 {
                            assert!(
                                (got - want).abs() <= 0.5 * hdr_step(want),
                                "{what}: {got:e}"
                            );
                        } else {
                            assert_eq!(got, 0.0, "{what}");
                        }
                    }
                    _ => {
                        let got = decoded.to_rgb8().as_raw()[3 * i];
                        let linear = want.clamp(0.0, 1.0);
                        assert_eq!(f64::from(got), (srgb(linear) * 255.0).round(), "{what}");
                    }
                }
            }
        }
    }
}

/// A picture written under a file-size limit fails with an I/O error (the system's message,
/// no file left), in every format; the limit is set in a child process running this test.
#[test]
fn write_failures_are_io_in_every_format() {
    const CHILD: &str = "COOK_TORRANCE_IMAGE_WRITE_CHILD";
    if let Some(dir) = std::env::var_os(CHILD) {
        let dir = Path::new(&dir);
        let rgb: Vec<f32> = (0..64 * 64 * 3).map(|i| (i % 97) as f32 / 97.0).collect();
        for ext in ["png", "exr", "hdr"] {
            let path = dir.join(format!("big.{ext}"));
            let status = write(&path, &rgb, 64, 64, 0.0);
            println!("{ext} {status:?} {}", last_error());
        }
        return;
    }
    use std::os::unix::process::CommandExt;
    let dir = support::c::scratch("fsize");
    let mut child = std::process::Command::new(std::env::current_exe().unwrap());
    child
        .args([
            "--exact",
            "write_failures_are_io_in_every_format",
            "--nocapture",
        ])
        .env(CHILD, &dir);
    // SAFETY: only async-signal-safe calls between fork and exec.
    unsafe {
        child.pre_exec(|| {
            let limit = libc::rlimit {
                rlim_cur: 1024,
                rlim_max: 1024,
            };
            libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
            if libc::setrlimit(libc::RLIMIT_FSIZE, &limit) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let out = support::c::run_ok(&mut child);
    for ext in ["png", "exr", "hdr"] {
        let line = out
            .lines()
            .find(|l| l.starts_with(&format!("{ext} ")))
            .unwrap_or_else(|| panic!("{out}"));
        assert!(
            line.starts_with(&format!("{ext} Io cook_torrance_image_write: cannot write")),
            "{line}"
        );
        assert!(line.contains("File too large"), "{line}");
    }
    assert!(
        entries(&dir).is_empty(),
        "no partial files: {:?}",
        entries(&dir)
    );
}

/// The longest file name the file system takes is written: the temporary name beside it is
/// short.
#[test]
fn the_longest_file_name_is_written() {
    let dir = support::c::scratch("long-name");
    let rgb = [0.5f32; 3 * 4];
    for ext in ["png", "exr", "hdr"] {
        let name = format!("{}.{ext}", "n".repeat(255 - 1 - ext.len()));
        assert_eq!(name.len(), 255);
        let path = dir.join(&name);
        assert_eq!(write(&path, &rgb, 2, 2, 0.0), S::Ok, "{}", last_error());
        assert!(path.exists());
    }
    assert_eq!(
        entries(&dir).len(),
        3,
        "nothing else left: {:?}",
        entries(&dir)
    );
}

/// Value of an RGBE mantissa step at exponent byte `e`: `2^(e − 136)` (Ward, "Real Pixels",
/// Graphics Gems II, 1991).
fn step(e: i32) -> f64 {
    (f64::from(e) - 136.0).exp2()
}

/// The value of RGBE bytes.
fn decode(p: [u8; 4]) -> [f64; 3] {
    if p[3] == 0 {
        return [0.0; 3];
    }
    [0, 1, 2].map(|i| f64::from(p[i]) * step(i32::from(p[3])))
}

/// Every encoding is the nearest the format holds for its largest channel: at most half a
/// mantissa step away, and its neighbours in that exponent no closer.
#[test]
fn rgbe_encodings_are_correctly_rounded() {
    let mut x = f32::from_bits(1);
    while x.is_finite() {
        for v in [x, x * 1.3, x * 0.77, x.next_up()] {
            let got = decode(encode([v, 0.5 * v, 0.0]));
            let max_representable = 255.0 * step(255);
            let want = f64::from(v).min(max_representable);
            let e = encode([v, 0.0, 0.0])[3].max(1);
            assert!(
                (got[0] - want).abs() <= 0.5 * step(i32::from(e)) * (1.0 + 1e-12)
                    || f64::from(v) > max_representable,
                "{v:e}: {got:?}"
            );
        }
        x *= 2.0;
    }
    assert_eq!(encode([f32::MAX; 3]), [255, 255, 255, 255]);
    assert_eq!(encode([f32::from_bits(1); 3]), [0; 4]);
    assert_eq!(encode([-1.0, 0.0, f32::NAN]), [0; 4]);
    assert_eq!(decode(encode([1.0, 0.5, 0.25])), [1.0, 0.5, 0.25]);
}
