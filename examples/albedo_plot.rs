//! The white-furnace albedo of every distribution × masking against roughness, without energy
//! compensation (`NONE`) and with each mode (`SCALE`, `LOBE`), as a PNG and as a table.
//!
//! ```text
//! cargo run --release --example albedo_plot -- docs/multiscatter_albedo.png
//! ```
//!
//! Each panel is one distribution × masking; the x axis is the roughness `m` from 0 to 1, the y
//! axis the directional albedo with `F = 1`, `specular` 1 and no diffuse term, by the library's
//! own quadrature of its own `eval` (`quadrature::furnace_albedo`). Solid curves are views at
//! normal incidence (`μ_o = 1`), dashed ones at `μ_o = 0.2`; `LOBE`'s thin curve lies on
//! `SCALE`'s wide one. The table on standard output has
//! every plotted value; `make plot` writes the picture the README shows.

use cook_torrance::model::multiscatter::quadrature::{furnace_albedo, white_lobe};
use cook_torrance::model::{Distribution, Masking, Multiscatter};
use image::{Rgb, RgbImage};

/// The panels: distribution, masking and title.
const KINDS: [(Distribution, Masking, &str); 4] = [
    (
        Distribution::Beckmann,
        Masking::VCavity,
        "BECKMANN, V-CAVITY",
    ),
    (Distribution::Beckmann, Masking::Smith, "BECKMANN, SMITH"),
    (Distribution::Ggx, Masking::VCavity, "GGX, V-CAVITY"),
    (Distribution::Ggx, Masking::Smith, "GGX, SMITH"),
];
/// The curves: mode, colour, half width in pixels and legend. `LOBE` is drawn thin over a wide
/// `SCALE`: the two agree within a few 1e-4, less than a pixel.
const MODES: [(Multiscatter, [u8; 3], i32, &str); 3] = [
    (Multiscatter::None, [200, 40, 40], 1, "NONE"),
    (Multiscatter::Scale, [90, 140, 240], 3, "SCALE"),
    (Multiscatter::Lobe, [20, 110, 40], 0, "LOBE"),
];
/// The views: `μ_o` and whether its curve is dashed.
const VIEWS: [(f64, bool); 2] = [(1.0, false), (0.2, true)];
/// The roughnesses of the curves' points.
const POINTS: usize = 40;
/// The albedo range of the y axis.
const Y_RANGE: (f64, f64) = (0.2, 1.1);

const WIDTH: u32 = 1200;
const HEIGHT: u32 = 920;
const PANEL_W: i32 = 520;
const PANEL_H: i32 = 330;
const FONT_SCALE: i32 = 2;

fn main() {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "docs/multiscatter_albedo.png".into());
    let roughness: Vec<f32> = (1..=POINTS).map(|i| i as f32 / POINTS as f32).collect();
    let mut picture = RgbImage::from_pixel(WIDTH, HEIGHT, Rgb([255, 255, 255]));
    println!("distribution masking mu_o m NONE SCALE LOBE");
    for (k, &(distribution, masking, title)) in KINDS.iter().enumerate() {
        let origin = (70 + (k as i32 % 2) * 580, 60 + (k as i32 / 2) * 420);
        let panel = Panel { origin };
        panel.frame(&mut picture, title);
        for &(cos_theta_o, dashed) in &VIEWS {
            let mut curves = vec![Vec::new(); MODES.len()];
            for &m in &roughness {
                let albedos: Vec<f64> = MODES
                    .iter()
                    .map(|&(multiscatter, _, _, _)| {
                        let material = cook_torrance::model::Material {
                            multiscatter,
                            ..white_lobe(distribution, masking, m)
                        };
                        furnace_albedo(&material, cos_theta_o).x
                    })
                    .collect();
                println!(
                    "{distribution:?} {masking:?} {cos_theta_o} {m:.3} {:.5} {:.5} {:.5}",
                    albedos[0], albedos[1], albedos[2]
                );
                for (curve, &a) in curves.iter_mut().zip(&albedos) {
                    curve.push(panel.point(f64::from(m), a));
                }
            }
            for (curve, &(_, colour, half_width, _)) in curves.iter().zip(&MODES) {
                draw_curve(&mut picture, curve, Rgb(colour), half_width, dashed);
            }
        }
    }
    legend(&mut picture);
    picture.save(&out).unwrap_or_else(|e| {
        eprintln!("albedo_plot: cannot write {out}: {e}");
        std::process::exit(1)
    });
    eprintln!("albedo_plot: wrote {out}");
}

/// One panel's axes, in pixels: `origin` is its top-left corner.
struct Panel {
    origin: (i32, i32),
}

impl Panel {
    /// The pixel of roughness `m` and albedo `a`.
    fn point(&self, m: f64, a: f64) -> (f64, f64) {
        let (x0, y0) = (f64::from(self.origin.0), f64::from(self.origin.1));
        let t = (a - Y_RANGE.0) / (Y_RANGE.1 - Y_RANGE.0);
        (
            x0 + m * f64::from(PANEL_W),
            y0 + (1.0 - t) * f64::from(PANEL_H),
        )
    }

    /// The frame, the grid at every 0.1 of albedo (darker at 1), the ticks and the title.
    fn frame(&self, picture: &mut RgbImage, title: &str) {
        let (x0, y0) = self.origin;
        let grey = Rgb([225, 225, 225]);
        for i in 2..=11 {
            let a = f64::from(i) / 10.0;
            let (_, y) = self.point(0.0, a);
            let colour = if i == 10 { Rgb([120, 120, 120]) } else { grey };
            line(picture, (x0, y as i32), (x0 + PANEL_W, y as i32), colour);
            if i % 2 == 0 {
                let label = format!("{a:.1}");
                text(picture, x0 - 8 - text_width(&label), y as i32 - 7, &label);
            }
        }
        for i in 0..=4 {
            let m = f64::from(i) / 4.0;
            let (x, _) = self.point(m, Y_RANGE.0);
            line(picture, (x as i32, y0), (x as i32, y0 + PANEL_H), grey);
            let label = match i {
                0 => "0".to_string(),
                4 => "1".to_string(),
                _ => format!("{m}"),
            };
            text(
                picture,
                x as i32 - text_width(&label) / 2,
                y0 + PANEL_H + 8,
                &label,
            );
        }
        let black = Rgb([0, 0, 0]);
        for (a, b) in [
            ((x0, y0), (x0 + PANEL_W, y0)),
            ((x0, y0 + PANEL_H), (x0 + PANEL_W, y0 + PANEL_H)),
            ((x0, y0), (x0, y0 + PANEL_H)),
            ((x0 + PANEL_W, y0), (x0 + PANEL_W, y0 + PANEL_H)),
        ] {
            line(picture, a, b, black);
        }
        text(picture, x0 + 8, y0 - 24, title);
        text(
            picture,
            x0 + PANEL_W - 150,
            y0 + PANEL_H + 30,
            "ROUGHNESS M",
        );
    }
}

/// The legend under the panels.
fn legend(picture: &mut RgbImage) {
    let y = HEIGHT as i32 - 34;
    let mut x = 70;
    for &(_, colour, half_width, name) in &MODES {
        draw_curve(
            picture,
            &[
                (f64::from(x), f64::from(y + 7)),
                (f64::from(x + 40), f64::from(y + 7)),
            ],
            Rgb(colour),
            half_width,
            false,
        );
        text(picture, x + 50, y, name);
        x += 60 + text_width(name) + 30;
    }
    text(
        picture,
        x + 20,
        y,
        "SOLID: MU_O = 1, DASHED: MU_O = 0.2; ALBEDO WITH F = 1",
    );
}

/// A polyline `2 half_width + 1` pixels wide through `points`, dashed every 12 pixels when
/// `dashed`.
fn draw_curve(
    picture: &mut RgbImage,
    points: &[(f64, f64)],
    colour: Rgb<u8>,
    half_width: i32,
    dashed: bool,
) {
    let mut travelled = 0.0f64;
    for pair in points.windows(2) {
        let ((x0, y0), (x1, y1)) = (pair[0], pair[1]);
        let length = (x1 - x0).hypot(y1 - y0);
        let steps = (length * 2.0).ceil().max(1.0) as usize;
        for s in 0..=steps {
            let t = s as f64 / steps as f64;
            if dashed && ((travelled + t * length) / 12.0) as usize % 2 == 1 {
                continue;
            }
            let (x, y) = (x0 + (x1 - x0) * t, y0 + (y1 - y0) * t);
            let (x, y) = (x.round() as i32, y.round() as i32);
            for dy in -half_width..=half_width {
                for dx in -half_width..=half_width {
                    put(picture, x + dx, y + dy, colour);
                }
            }
        }
        travelled += length;
    }
}

/// A one-pixel line from `a` to `b` (horizontal or vertical).
fn line(picture: &mut RgbImage, a: (i32, i32), b: (i32, i32), colour: Rgb<u8>) {
    for x in a.0.min(b.0)..=a.0.max(b.0) {
        for y in a.1.min(b.1)..=a.1.max(b.1) {
            put(picture, x, y, colour);
        }
    }
}

/// Sets a pixel, ignoring those outside the picture.
fn put(picture: &mut RgbImage, x: i32, y: i32, colour: Rgb<u8>) {
    if let (Ok(x), Ok(y)) = (u32::try_from(x), u32::try_from(y))
        && x < picture.width()
        && y < picture.height()
    {
        picture.put_pixel(x, y, colour);
    }
}

/// The width in pixels of `s` in the 5 × 7 font.
fn text_width(s: &str) -> i32 {
    s.chars().count() as i32 * 6 * FONT_SCALE
}

/// `s` in black, its top-left corner at `(x, y)`, in the 5 × 7 font (upper case, digits and a
/// little punctuation; other characters are blank).
fn text(picture: &mut RgbImage, x: i32, y: i32, s: &str) {
    for (k, c) in s.chars().enumerate() {
        let Some(rows) = glyph(c) else { continue };
        for (row, bits) in rows.iter().enumerate() {
            for (col, bit) in bits.bytes().enumerate() {
                if bit != b'#' {
                    continue;
                }
                for dy in 0..FONT_SCALE {
                    for dx in 0..FONT_SCALE {
                        let px = x + (k as i32 * 6 + col as i32) * FONT_SCALE + dx;
                        let py = y + row as i32 * FONT_SCALE + dy;
                        put(picture, px, py, Rgb([0, 0, 0]));
                    }
                }
            }
        }
    }
}

/// The 5 × 7 bitmap of `c`.
fn glyph(c: char) -> Option<[&'static str; 7]> {
    Some(match c {
        '0' => [
            ".###.", "#...#", "#..##", "#.#.#", "##..#", "#...#", ".###.",
        ],
        '1' => [
            "..#..", ".##..", "..#..", "..#..", "..#..", "..#..", ".###.",
        ],
        '2' => [
            ".###.", "#...#", "....#", "...#.", "..#..", ".#...", "#####",
        ],
        '3' => [
            "####.", "....#", "....#", ".###.", "....#", "....#", "####.",
        ],
        '4' => [
            "...#.", "..##.", ".#.#.", "#..#.", "#####", "...#.", "...#.",
        ],
        '5' => [
            "#####", "#....", "####.", "....#", "....#", "#...#", ".###.",
        ],
        '6' => [
            ".###.", "#....", "#....", "####.", "#...#", "#...#", ".###.",
        ],
        '7' => [
            "#####", "....#", "...#.", "..#..", ".#...", ".#...", ".#...",
        ],
        '8' => [
            ".###.", "#...#", "#...#", ".###.", "#...#", "#...#", ".###.",
        ],
        '9' => [
            ".###.", "#...#", "#...#", ".####", "....#", "....#", ".###.",
        ],
        'A' => [
            ".###.", "#...#", "#...#", "#####", "#...#", "#...#", "#...#",
        ],
        'B' => [
            "####.", "#...#", "#...#", "####.", "#...#", "#...#", "####.",
        ],
        'C' => [
            ".###.", "#...#", "#....", "#....", "#....", "#...#", ".###.",
        ],
        'D' => [
            "####.", "#...#", "#...#", "#...#", "#...#", "#...#", "####.",
        ],
        'E' => [
            "#####", "#....", "#....", "####.", "#....", "#....", "#####",
        ],
        'F' => [
            "#####", "#....", "#....", "####.", "#....", "#....", "#....",
        ],
        'G' => [
            ".###.", "#...#", "#....", "#.###", "#...#", "#...#", ".####",
        ],
        'H' => [
            "#...#", "#...#", "#...#", "#####", "#...#", "#...#", "#...#",
        ],
        'I' => [
            ".###.", "..#..", "..#..", "..#..", "..#..", "..#..", ".###.",
        ],
        'K' => [
            "#...#", "#..#.", "#.#..", "##...", "#.#..", "#..#.", "#...#",
        ],
        'L' => [
            "#....", "#....", "#....", "#....", "#....", "#....", "#####",
        ],
        'M' => [
            "#...#", "##.##", "#.#.#", "#.#.#", "#...#", "#...#", "#...#",
        ],
        'N' => [
            "#...#", "##..#", "#.#.#", "#..##", "#...#", "#...#", "#...#",
        ],
        'O' => [
            ".###.", "#...#", "#...#", "#...#", "#...#", "#...#", ".###.",
        ],
        'P' => [
            "####.", "#...#", "#...#", "####.", "#....", "#....", "#....",
        ],
        'R' => [
            "####.", "#...#", "#...#", "####.", "#.#..", "#..#.", "#...#",
        ],
        'S' => [
            ".####", "#....", "#....", ".###.", "....#", "....#", "####.",
        ],
        'T' => [
            "#####", "..#..", "..#..", "..#..", "..#..", "..#..", "..#..",
        ],
        'U' => [
            "#...#", "#...#", "#...#", "#...#", "#...#", "#...#", ".###.",
        ],
        'V' => [
            "#...#", "#...#", "#...#", "#...#", "#...#", ".#.#.", "..#..",
        ],
        'W' => [
            "#...#", "#...#", "#...#", "#.#.#", "#.#.#", "##.##", "#...#",
        ],
        'X' => [
            "#...#", "#...#", ".#.#.", "..#..", ".#.#.", "#...#", "#...#",
        ],
        'Y' => [
            "#...#", "#...#", ".#.#.", "..#..", "..#..", "..#..", "..#..",
        ],
        '.' => [
            ".....", ".....", ".....", ".....", ".....", ".##..", ".##..",
        ],
        ',' => [
            ".....", ".....", ".....", ".....", ".##..", "..#..", ".#...",
        ],
        ':' => [
            ".....", ".##..", ".##..", ".....", ".##..", ".##..", ".....",
        ],
        ';' => [
            ".....", ".##..", ".##..", ".....", ".##..", "..#..", ".#...",
        ],
        '-' => [
            ".....", ".....", ".....", "#####", ".....", ".....", ".....",
        ],
        '=' => [
            ".....", ".....", "#####", ".....", "#####", ".....", ".....",
        ],
        '_' => [
            ".....", ".....", ".....", ".....", ".....", ".....", "#####",
        ],
        _ => return None,
    })
}
