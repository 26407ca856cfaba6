//! An independent double-precision implementation of every formula, written from the
//! contract's formulas and the textbooks, not from the library's code: Snell-law
//! `r_s`/`r_p` Fresnel for dielectrics, complex arithmetic for conductors, `tan²` forms of the
//! distributions, `erf` by its Taylor series and `erfc` by its continued fraction.

use cook_torrance::model::{Distribution, Form, Fresnel, Masking, Material};
use std::f64::consts::PI;

/// A vector in f64.
pub type V = [f64; 3];

pub fn dot(a: V, b: V) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
pub fn add(a: V, b: V) -> V {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
pub fn scale(a: V, s: f64) -> V {
    [a[0] * s, a[1] * s, a[2] * s]
}
/// `a × b`.
pub fn cross(a: V, b: V) -> V {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub fn normalize(a: V) -> V {
    scale(a, 1.0 / dot(a, a).sqrt())
}
pub fn from_f32(v: glam::Vec3) -> V {
    [v.x as f64, v.y as f64, v.z as f64]
}
pub fn to_f32(v: V) -> glam::Vec3 {
    glam::Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32)
}

/// `erf(x)`: Taylor series for |x| < 3, `1 − erfc` beyond.
pub fn erf(x: f64) -> f64 {
    if x.abs() >= 3.0 {
        return x.signum() * (1.0 - erfc_continued_fraction(x.abs()));
    }
    let (mut term, mut sum, x2) = (x, x, x * x);
    for n in 1..200 {
        term *= -x2 / n as f64;
        let t = term / (2 * n + 1) as f64;
        sum += t;
        if t.abs() < 1e-17 * sum.abs() {
            break;
        }
    }
    2.0 / PI.sqrt() * sum
}

/// `erfc(x)` for `x >= 0`.
pub fn erfc(x: f64) -> f64 {
    if x >= 3.0 {
        erfc_continued_fraction(x)
    } else {
        1.0 - erf(x)
    }
}

/// `erfc(x) = exp(−x²)/√π · 1/(x + (1/2)/(x + 1/(x + (3/2)/(x + …))))`, evaluated backwards.
fn erfc_continued_fraction(x: f64) -> f64 {
    let mut f = x;
    for k in (1..200).rev() {
        f = x + (k as f64 / 2.0) / f;
    }
    (-x * x).exp() / PI.sqrt() / f
}

/// A complex number, just enough for the conductor Fresnel term.
#[derive(Clone, Copy, Debug)]
struct C(f64, f64);
impl C {
    fn mul(self, o: C) -> C {
        C(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
    }
    fn div(self, o: C) -> C {
        let d = o.0 * o.0 + o.1 * o.1;
        C(
            (self.0 * o.0 + self.1 * o.1) / d,
            (self.1 * o.0 - self.0 * o.1) / d,
        )
    }
    fn add(self, o: C) -> C {
        C(self.0 + o.0, self.1 + o.1)
    }
    fn sub(self, o: C) -> C {
        C(self.0 - o.0, self.1 - o.1)
    }
    fn norm2(self) -> f64 {
        self.0 * self.0 + self.1 * self.1
    }
    fn sqrt(self) -> C {
        let r = self.norm2().sqrt();
        let re = ((r + self.0) / 2.0).sqrt();
        let im = ((r - self.0) / 2.0).max(0.0).sqrt();
        C(re, if self.1 < 0.0 { -im } else { im })
    }
}

/// Unpolarized Fresnel reflectance of the interface to index `eta + i k` at incidence cosine
/// `cos_i`, from `r_s` and `r_p` of the (complex) Snell law.
pub fn fresnel_complex(cos_i: f64, eta: f64, k: f64) -> f64 {
    let n = C(eta, k);
    let n2 = n.mul(n);
    let sin2 = 1.0 - cos_i * cos_i;
    let w = n2.sub(C(sin2, 0.0)).sqrt(); // n cos θ_t
    let ci = C(cos_i, 0.0);
    let rs = ci.sub(w).div(ci.add(w));
    let rp = n2.mul(ci).sub(w).div(n2.mul(ci).add(w));
    0.5 * (rs.norm2() + rp.norm2())
}

/// Dielectric Fresnel from Snell's law, total internal reflection giving 1.
pub fn fresnel_dielectric(cos_i: f64, eta: f64) -> f64 {
    let sin_t2 = (1.0 - cos_i * cos_i) / (eta * eta);
    if sin_t2 >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin_t2).sqrt();
    let rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    let rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    0.5 * (rs * rs + rp * rp)
}

pub fn f0(eta: f64, k: f64) -> f64 {
    ((eta - 1.0).powi(2) + k * k) / ((eta + 1.0).powi(2) + k * k)
}

pub fn fresnel(kind: Fresnel, c: f64, eta: f64, k: f64) -> f64 {
    match kind {
        Fresnel::Dielectric => fresnel_dielectric(c, eta),
        Fresnel::Conductor => fresnel_complex(c, eta, k),
        Fresnel::Schlick => f0(eta, k) + (1.0 - f0(eta, k)) * (1.0 - c).powi(5),
        Fresnel::One => 1.0,
    }
}

pub fn blinn_phong_exponent(m: f64) -> f64 {
    (2.0 / (m * m) - 2.0).max(0.0)
}

/// Area-normalized `D_n` at `cos δ = c`, `sin δ = s`.
pub fn d(dist: Distribution, m: f64, c: f64, s: f64) -> f64 {
    if c <= 0.0 {
        return 0.0;
    }
    let tan2 = (s / c).powi(2);
    let m2 = m * m;
    match dist {
        Distribution::Beckmann => (-tan2 / m2).exp() / (PI * m2 * c.powi(4)),
        Distribution::Ggx => m2 / (PI * c.powi(4) * (m2 + tan2).powi(2)),
        Distribution::BlinnPhong => {
            let e = blinn_phong_exponent(m);
            (e + 2.0) / (2.0 * PI) * c.powf(e)
        }
    }
}

/// Smith `Λ` at `cos θ = c`, with `tan θ` taken from the sine `s` given separately.
pub fn lambda(dist: Distribution, m: f64, c: f64, s: f64) -> f64 {
    let tan = s / c;
    if tan == 0.0 {
        return 0.0;
    }
    let beckmann = |m: f64| {
        let a = 1.0 / (m * tan);
        (erf(a) - 1.0) / 2.0 + (-a * a).exp() / (2.0 * a * PI.sqrt())
    };
    match dist {
        Distribution::Beckmann => beckmann(m),
        Distribution::Ggx => ((1.0 + m * m * tan * tan).sqrt() - 1.0) / 2.0,
        Distribution::BlinnPhong => beckmann((2.0 / (blinn_phong_exponent(m) + 2.0)).sqrt()),
    }
}

/// The reference factors of one evaluation.
#[derive(Clone, Copy, Debug, Default)]
pub struct Terms {
    pub n_dot_l: f64,
    pub n_dot_v: f64,
    pub n_dot_h: f64,
    pub v_dot_h: f64,
    pub d: f64,
    pub g: f64,
    pub f: V,
    pub specular: V,
    pub diffuse: V,
}

impl Terms {
    pub fn total(&self) -> V {
        add(self.specular, self.diffuse)
    }
}

/// The tangent frame of a reference evaluation: `x` is `t` made orthogonal to the unit normal
/// `z` (after the two-sided flip) and normalized, `y = z × x`.
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    pub x: V,
    pub y: V,
    pub z: V,
}

impl Frame {
    pub fn new(n: V, t: V) -> Self {
        let z = normalize(n);
        let x = normalize(add(t, scale(z, -dot(t, z))));
        Frame {
            x,
            y: cross(z, x),
            z,
        }
    }

    /// `(w_x, w_y, w_z)` of `w` in the frame.
    pub fn local(&self, w: V) -> V {
        [dot(w, self.x), dot(w, self.y), dot(w, self.z)]
    }
}

/// One lobe's anisotropic roughness `(m_x, m_y)` in `frame`: `D` of the half vector `h` and
/// `Λ` of a direction `w` (both any length), straight from the anisotropic forms (Heitz 2014
/// eqs. 82, 85, 80, 86): `D` from `h`'s local components, `Λ` from the projected roughness
/// `α² = (w_x² m_x² + w_y² m_y²)/(w_x² + w_y²)`.
pub fn anisotropic_d(dist: Distribution, (mx, my): (f64, f64), frame: &Frame, h: V) -> f64 {
    let [x, y, z] = frame.local(normalize(h));
    if z <= 0.0 {
        return 0.0;
    }
    let q = (x / mx).powi(2) + (y / my).powi(2);
    match dist {
        Distribution::Beckmann => (-q / (z * z)).exp() / (PI * mx * my * z.powi(4)),
        Distribution::Ggx => 1.0 / (PI * mx * my * (q + z * z).powi(2)),
        Distribution::BlinnPhong => unreachable!("Blinn–Phong is isotropic"),
    }
}

/// See [`anisotropic_d`].
pub fn anisotropic_lambda(dist: Distribution, (mx, my): (f64, f64), frame: &Frame, w: V) -> f64 {
    let [x, y, z] = frame.local(normalize(w));
    let s2 = x * x + y * y;
    if s2 == 0.0 {
        return 0.0;
    }
    let alpha = ((x * x * mx * mx + y * y * my * my) / s2).sqrt();
    lambda(dist, alpha, z, s2.sqrt())
}

/// The reference evaluation of `m` (whose roughness must lie in the unclamped range).
pub fn eval(m: &Material, n: V, l: V, v: V) -> Terms {
    eval_in(m, n, None, l, v)
}

/// [`eval`] with the tangent `t`: anisotropic.
pub fn eval_tangent(m: &Material, n: V, t: V, l: V, v: V) -> Terms {
    eval_in(m, n, Some(t), l, v)
}

/// The two lobes' `(m_x, m_y)`: the second keeps the first one's aspect.
pub fn lobe_roughnesses(m: &Material) -> [(f64, f64); 2] {
    let (r, r2) = (f64::from(m.roughness), f64::from(m.roughness2));
    let ry = if m.roughness_y > 0.0 {
        f64::from(m.roughness_y)
    } else {
        r
    };
    [(r, ry), (r2, r2 * ry / r)]
}

/// The unit normal after the two-sided flip.
fn flipped_normal(m: &Material, n: V, v: V) -> V {
    if m.two_sided() && dot(n, v) < 0.0 {
        scale(n, -1.0)
    } else {
        n
    }
}

fn eval_in(m: &Material, n: V, t: Option<V>, l: V, v: V) -> Terms {
    let frame = t.map(|t| Frame::new(flipped_normal(m, n, v), t));
    let h = add(normalize(l), normalize(v));
    // The geometry in double-double arithmetic (`exact`), the formulas in f64.
    let a = super::exact::angles(n, l, v, m.two_sided());
    let (nl, nv, nh, vh) = (a.nl, a.nv, a.nh, a.vh);
    let mut t = Terms {
        n_dot_l: nl,
        n_dot_v: nv,
        n_dot_h: nh,
        v_dot_h: vh,
        ..Terms::default()
    };
    if nl <= 0.0 || nv <= 0.0 {
        return t;
    }
    let (sl, sv) = (a.sin_l, a.sin_v);
    let lobe = |rough: (f64, f64)| -> (f64, f64) {
        let (d, lambda_v, lambda_l) = match &frame {
            Some(frame) => (
                anisotropic_d(m.distribution, rough, frame, h),
                anisotropic_lambda(m.distribution, rough, frame, v),
                anisotropic_lambda(m.distribution, rough, frame, l),
            ),
            None => (
                d(m.distribution, rough.0, nh, a.sin_h),
                lambda(m.distribution, rough.0, nv, sv),
                lambda(m.distribution, rough.0, nl, sl),
            ),
        };
        let g = match m.masking {
            Masking::VCavity => (2.0 * nh * nv / vh).min(2.0 * nh * nl / vh).min(1.0),
            Masking::Smith => 1.0 / (1.0 + lambda_v + lambda_l),
        };
        (d, g)
    };
    let w2 = m.weight2 as f64;
    let [lobe1, lobe2] = lobe_roughnesses(m);
    let (d1, g1) = lobe(lobe1);
    let (d2, g2) = if w2 > 0.0 { lobe(lobe2) } else { (0.0, 0.0) };
    let dsum = (1.0 - w2) * d1 + w2 * d2;
    let dg = (1.0 - w2) * d1 * g1 + w2 * d2 * g2;
    t.g = match m.masking {
        Masking::VCavity => g1,
        Masking::Smith if dsum > 0.0 => dg / dsum,
        Masking::Smith => (1.0 - w2) * g1 + w2 * g2,
    };
    let ch = |x: glam::Vec3| from_f32(x);
    let (eta, k, ks, kd) = (ch(m.eta), ch(m.k), ch(m.specular), ch(m.diffuse));
    for c in 0..3 {
        t.f[c] = fresnel(m.fresnel, vh, eta[c], k[c]);
        // The three forms, written as the contract's table prints them.
        let (spec, diff) = match m.form {
            Form::Physical => (ks[c] * t.f[c] * dg / (4.0 * nl * nv), kd[c] / PI),
            Form::Tog1982 => (ks[c] * (t.f[c] / PI) * (PI * dg) / (nl * nv), kd[c] / PI),
            Form::Lecture => {
                // kd (n·l) + ks F D G/(n·v), D = (π/4) D_n: divide by n·l to share the shape.
                (ks[c] * t.f[c] * (PI / 4.0) * dg / (nv * nl), kd[c])
            }
        };
        t.specular[c] = nl * spec;
        t.diffuse[c] = nl * diff;
    }
    t.d = dsum
        * match m.form {
            Form::Physical => 1.0,
            Form::Tog1982 => PI,
            Form::Lecture => PI / 4.0,
        };
    t
}

/// The reference density of `cook_torrance_sample` (the contract's strategies): the diffuse lobe
/// with probability `Y(kd)/(Y(kd) + Y(ks·F(n·v)))` (1 when both are 0), cosine-weighted; each
/// specular lobe by its weight, visible normals `G1(v) (v·h) D / (n·v)` for Smith masking with
/// Beckmann or GGX and `D (n·h)` otherwise, over solid angle `1/(4 v·h)` of the half vector.
pub fn pdf(m: &Material, n: V, l: V, v: V) -> f64 {
    pdf_in(m, n, None, l, v)
}

/// [`pdf`] with the tangent `t`: anisotropic.
pub fn pdf_tangent(m: &Material, n: V, t: V, l: V, v: V) -> f64 {
    pdf_in(m, n, Some(t), l, v)
}

fn pdf_in(m: &Material, n: V, t: Option<V>, l: V, v: V) -> f64 {
    let frame = t.map(|t| Frame::new(flipped_normal(m, n, v), t));
    let h = add(normalize(l), normalize(v));
    let a = super::exact::angles(n, l, v, m.two_sided());
    if a.nl <= 0.0 || a.nv <= 0.0 {
        return 0.0;
    }
    let luminance = |c: V| 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    let ch = |x: glam::Vec3| from_f32(x);
    let (eta, k) = (ch(m.eta), ch(m.k));
    let f = [0, 1, 2].map(|c| fresnel(m.fresnel, a.nv.min(1.0), eta[c], k[c]));
    let a_d = luminance(ch(m.diffuse));
    let a_s = luminance([0, 1, 2].map(|c| ch(m.specular)[c] * f[c]));
    let p_d = if a_d + a_s > 0.0 {
        a_d / (a_d + a_s)
    } else {
        1.0
    };
    let visible = m.masking == Masking::Smith && m.distribution != Distribution::BlinnPhong;
    let specular = if a.nh > 0.0 && a.vh > 0.0 {
        let lobe = |rough: (f64, f64)| {
            let (d, lambda_v) = match &frame {
                Some(frame) => (
                    anisotropic_d(m.distribution, rough, frame, h),
                    anisotropic_lambda(m.distribution, rough, frame, v),
                ),
                None => (
                    d(m.distribution, rough.0, a.nh, a.sin_h),
                    lambda(m.distribution, rough.0, a.nv, a.sin_v),
                ),
            };
            if visible {
                let g1 = 1.0 / (1.0 + lambda_v);
                g1 * a.vh * d / a.nv
            } else {
                d * a.nh
            }
        };
        let w2 = f64::from(m.weight2);
        let [lobe1, lobe2] = lobe_roughnesses(m);
        let mut p_h = (1.0 - w2) * lobe(lobe1);
        if w2 > 0.0 {
            p_h += w2 * lobe(lobe2);
        }
        p_h / (4.0 * a.vh)
    } else {
        0.0
    };
    p_d * a.nl / PI + (1.0 - p_d) * specular
}
