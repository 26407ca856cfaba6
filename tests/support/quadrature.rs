//! Directional albedo by deterministic quadrature of `eval`, independent of any sampling.

use cook_torrance::model::{Material, eval};
use glam::Vec3;
use std::f64::consts::PI;

/// `∫ eval(l) dω_l` over the upper hemisphere of `n = z` for view `v` (green channel), by a
/// `q × q` midpoint rule uniform in `(cos θ, φ)`: accurate for lobes that are not sharp.
pub fn albedo(m: &Material, v: Vec3, q: usize) -> f64 {
    hemisphere_integral(q, |l| eval(m, Vec3::Z, l, v).y as f64)
}

/// `∫ f(l) dω_l` over the upper hemisphere of `z` by the `q × q` rule of [`albedo`].
pub fn hemisphere_integral(q: usize, f: impl Fn(Vec3) -> f64) -> f64 {
    let mut e = 0.0;
    for a in 0..q {
        let z = (a as f64 + 0.5) / q as f64;
        let r = (1.0 - z * z).sqrt();
        for b in 0..q {
            let phi = 2.0 * PI * (b as f64 + 0.5) / q as f64;
            let l = Vec3::new((r * phi.cos()) as f32, (r * phi.sin()) as f32, z as f32);
            e += f(l);
        }
    }
    e * 2.0 * PI / (q * q) as f64
}
