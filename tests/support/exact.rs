//! Double-double arithmetic (about 106 bits: Dekker 1971, Knuth's two-sum, an FMA two-product)
//! for the reference's geometry, where plain `f64` is not enough: at a grazing mirror
//! configuration in a rotated frame the half vector `l̂ + v̂` is a difference of unit vectors
//! whose components are of order 1, and its direction must be known to about 1e-10 of its
//! length (1e-8) for a lobe of roughness 1e-4.

/// `hi + lo`, `|lo| <= ulp(hi)/2`.
#[derive(Clone, Copy, Debug)]
pub struct Dd(pub f64, pub f64);

fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

fn fast_two_sum(a: f64, b: f64) -> Dd {
    let s = a + b;
    Dd(s, b - (s - a))
}

fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

impl Dd {
    pub fn from(x: f64) -> Dd {
        Dd(x, 0.0)
    }
    pub fn add(self, o: Dd) -> Dd {
        let (s, e) = two_sum(self.0, o.0);
        let (t, f) = two_sum(self.1, o.1);
        let r = fast_two_sum(s, e + t);
        fast_two_sum(r.0, r.1 + f)
    }
    pub fn neg(self) -> Dd {
        Dd(-self.0, -self.1)
    }
    pub fn sub(self, o: Dd) -> Dd {
        self.add(o.neg())
    }
    pub fn mul(self, o: Dd) -> Dd {
        let (p, e) = two_prod(self.0, o.0);
        fast_two_sum(p, e + (self.0 * o.1 + self.1 * o.0))
    }
    pub fn div(self, o: Dd) -> Dd {
        let q1 = self.0 / o.0;
        let r = self.sub(o.mul(Dd::from(q1)));
        let q2 = r.0 / o.0;
        let r = r.sub(o.mul(Dd::from(q2)));
        let q3 = r.0 / o.0;
        fast_two_sum(q1, q2).add(Dd::from(q3))
    }
    pub fn sqrt(self) -> Dd {
        if self.0 <= 0.0 {
            return Dd::from(0.0);
        }
        let s = self.0.sqrt();
        let r = self.sub(Dd::from(s).mul(Dd::from(s)));
        fast_two_sum(s, r.0 / (2.0 * s))
    }
    pub fn f64(self) -> f64 {
        self.0 + self.1
    }
}

pub type Dd3 = [Dd; 3];

pub fn dd3(v: [f64; 3]) -> Dd3 {
    v.map(Dd::from)
}
pub fn dot(a: Dd3, b: Dd3) -> Dd {
    a[0].mul(b[0]).add(a[1].mul(b[1])).add(a[2].mul(b[2]))
}
pub fn add(a: Dd3, b: Dd3) -> Dd3 {
    [a[0].add(b[0]), a[1].add(b[1]), a[2].add(b[2])]
}
pub fn scale(a: Dd3, s: Dd) -> Dd3 {
    a.map(|x| x.mul(s))
}
pub fn cross(a: Dd3, b: Dd3) -> Dd3 {
    [
        a[1].mul(b[2]).sub(a[2].mul(b[1])),
        a[2].mul(b[0]).sub(a[0].mul(b[2])),
        a[0].mul(b[1]).sub(a[1].mul(b[0])),
    ]
}
pub fn length(a: Dd3) -> Dd {
    dot(a, a).sqrt()
}
pub fn normalize(a: Dd3) -> Dd3 {
    let r = Dd::from(1.0).div(length(a));
    scale(a, r)
}

/// The cosines and sines of one configuration, to about 1e-30: `n·l`, `n·v`, `n·h`, `v·h`, and
/// the sines of the angles of `l`, `v` and `h` from `n` (from cross products). `n` is flipped
/// when `two_sided` and `n·v < 0`; `h` of `l = −v` is zero (its cosines 0, its sine 1).
pub struct Angles {
    pub nl: f64,
    pub nv: f64,
    pub nh: f64,
    pub vh: f64,
    pub sin_l: f64,
    pub sin_v: f64,
    pub sin_h: f64,
}

pub fn angles(n: [f64; 3], l: [f64; 3], v: [f64; 3], two_sided: bool) -> Angles {
    let (mut n, l, v) = (normalize(dd3(n)), normalize(dd3(l)), normalize(dd3(v)));
    if two_sided && dot(n, v).f64() < 0.0 {
        n = n.map(Dd::neg);
    }
    let h = add(l, v);
    let h_len = length(h);
    let sine = |w: Dd3| length(cross(n, w)).f64();
    let (nh, vh, sin_h) = if h_len.0 > 0.0 {
        let h = scale(h, Dd::from(1.0).div(h_len));
        (dot(n, h).f64(), 0.5 * h_len.f64(), sine(h))
    } else {
        (0.0, 0.0, 1.0)
    };
    Angles {
        nl: dot(n, l).f64(),
        nv: dot(n, v).f64(),
        nh,
        vh,
        sin_l: sine(l),
        sin_v: sine(v),
        sin_h,
    }
}
