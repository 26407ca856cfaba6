//! `cook_torrance_image_write`: PNG is sRGB-encoded with the real transfer function, EXR keeps
//! exact floats, HDR is linear, and every error has its status, a message, and no file left.

mod support;

use cook_torrance::ffi::*;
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
