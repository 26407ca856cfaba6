//! Small numerical helpers that keep the formulas one line long.

use crate::lanes::{Lanes, Memory, polynomial, polynomial_in_pairs};

/// `x²`.
#[inline(always)]
#[must_use]
pub fn sqr<R: Lanes>(x: R) -> R {
    x * x
}

/// `x⁵`, for Schlick's `(1 − c)⁵`.
#[inline(always)]
#[must_use]
pub fn pow5<R: Lanes>(x: R) -> R {
    let x2 = x * x;
    x2 * x2 * x
}

/// `a + (b − a) t`.
#[inline(always)]
#[must_use]
pub fn lerp<R: Lanes>(a: R, b: R, t: R) -> R {
    (b - a).mul_add(t, a)
}

/// `(⌊x⌋, x − ⌊x⌋)` for `x` in `[0, nodes − 1]`, the cell's first node at most `nodes − 2`:
/// the cell of a table's `nodes` nodes that holds `x`, and the position in it.
#[inline(always)]
#[must_use]
pub fn cell<R: Lanes>(x: R, nodes: usize) -> (R, R) {
    let i = x.trunc().min(R::splat((nodes - 2) as f32));
    (i, x - i)
}

/// `table[k] + (table[k + 1] − table[k]) t` per lane, `k` a whole number with `k + 1` in
/// `table`.
#[inline(always)]
#[must_use]
pub fn pair<R: Lanes>(table: &[f32], k: R, t: R) -> R {
    let (a, b) = R::gather_pair(table, k);
    lerp(a, b, t)
}

/// The bilinear interpolation of `table` from node `k` along two axes: the next node at `k + 1`
/// (position `s` between them) and at `k + stride` (position `t`).
#[inline(always)]
#[must_use]
pub fn plane<R: Lanes>(table: &[f32], k: R, stride: f32, s: R, t: R) -> R {
    lerp(pair(table, k, s), pair(table, k + stride, s), t)
}

/// `1/√π`.
pub(crate) const FRAC_1_SQRT_PI: f32 = 0.564_189_6;

/// The scaled complementary error function `erfcx(x) = e^{x²} erfc(x)` for `x >= 0`, so that
/// `erfc(x) = e^{−x²} erfcx(x)`.
///
/// Chebyshev-fitted form `erfc(x) = t·exp(−x² + P(t))` with `t = 1/(1 + x/2)` (Press et al.,
/// *Numerical Recipes*, §6.2, `erfcc`): relative error below 1.2e-7 for every `x >= 0`, so it
/// keeps its relative accuracy far into the tail where `1 − erf(x)` would cancel to zero. One
/// `exp`, no branches: it vectorizes; a caller that needs `e^{−x²}` anyway shares it.
#[inline(always)]
#[must_use]
pub fn erfcx<R: Lanes>(x: R) -> R {
    let t = (x * 0.5 + 1.0).recip();
    // (The exponent's error is absolute, the same order in either scheme.)
    let p = polynomial_in_pairs(
        t,
        [
            -1.265_512_2,
            1.000_023_7,
            0.374_091_96,
            0.096_784_18,
            -0.186_288_06,
            0.278_868_07,
            -1.135_204,
            1.488_515_9,
            -0.822_152_23,
            0.170_872_77,
        ],
    );
    t * exp(p)
}

/// Below this `exp` returns 0: `e^−69 ≈ 1e-30`, and smaller results would bring subnormal
/// numbers into the arithmetic that follows, which x86 processors run through a slow microcode
/// path (a hundred times slower, for every lane of a vector).
pub const EXP_FLUSH: f32 = -69.0;

/// `e^x`, accurate to about 1 ulp; 0 below [`EXP_FLUSH`] and `∞` above 88.8. Branch-free
/// arithmetic (Cody–Waite reduction `x = n ln 2 + r`, a degree-7 polynomial for `e^r`, exponent
/// bits for `2^n`), so that it vectorizes, unlike calls into libm.
#[inline(always)]
#[must_use]
pub fn exp<R: Lanes>(x: R) -> R {
    const LN2_HI: f32 = 0.693_145_75; // ln 2 with its low bits zero: n·LN2_HI is exact
    const LN2_LO: f32 = 1.428_606_8e-6;
    let flush = x.lt(R::splat(EXP_FLUSH));
    let x = x.clamp(EXP_FLUSH, 89.0);
    // Round to nearest by the 1.5·2^23 trick: no rounding instruction or call.
    const ROUND: f32 = 12_582_912.0;
    let n = x.mul_add(R::splat(std::f32::consts::LOG2_E), R::splat(ROUND)) - ROUND;
    let r = x - n * LN2_HI - n * LN2_LO;
    // (A chain of 5 steps in place of 7 for one lane.)
    let p = polynomial_in_pairs(
        r,
        [
            1.0,
            1.0,
            0.5,
            1.0 / 6.0,
            1.0 / 24.0,
            1.0 / 120.0,
            1.0 / 720.0,
            1.0 / 5040.0,
        ],
    );
    // n is in [−100, 129]: 2^n = 2·2^(n−1), two normal factors, exact.
    let e = (p * 2.0) * (n - 1.0).exp2i();
    R::select(flush, R::splat(0.0), e)
}

/// The natural logarithm of `x > 0` (subnormals included), accurate to a few ulp; branch-free
/// like [`exp`].
#[inline(always)]
#[must_use]
pub fn ln<R: Lanes>(x: R) -> R {
    const LN2_HI: f32 = 0.693_145_75;
    const LN2_LO: f32 = 1.428_606_8e-6;
    // Subnormals: scale into the normal range first.
    let subnormal = x.lt(R::splat(f32::MIN_POSITIVE));
    let x = R::select(subnormal, x * 8_388_608.0, x);
    let (e, m) = x.frexp();
    let e = e - R::select(subnormal, R::splat(23.0), R::splat(0.0));
    // x = 2^e · m with m in [1/√2, √2): ln m = 2 atanh((m − 1)/(m + 1)), a fast series there.
    let high = m.gt(R::splat(std::f32::consts::SQRT_2));
    let (m, e) = (R::select(high, m * 0.5, m), R::select(high, e + 1.0, e));
    let s = (m - 1.0) / (m + 1.0);
    let s2 = s * s;
    let series = polynomial(s2, [1.0, 1.0 / 3.0, 1.0 / 5.0, 1.0 / 7.0, 1.0 / 9.0]);
    let ln_m = s * 2.0 * series;
    e * LN2_HI + (e * LN2_LO + ln_m)
}

/// `ln(1 + x)` for `x > −1`, accurate for small `x` (Goldberg's correction: `ln(u)·x/(u − 1)`
/// with `u = 1 + x` rounded).
#[inline(always)]
#[must_use]
pub fn ln_1p<R: Lanes>(x: R) -> R {
    let u = x + 1.0;
    let d = u - 1.0;
    // d = 0: x is below half an ulp of 1, and ln(1 + x) = x to f32 precision.
    R::select(d.eq(R::splat(0.0)), x, ln(u) * (x / d))
}

/// `(sin 2πu, cos 2πu)` for `u` in `[0, 1]`, within a few 1e-8: with `θ = π(u − ½)` in
/// `[−π/2, π/2]`, `2πu = 2θ + π`, so `sin 2πu = −2 sin θ cos θ` and `cos 2πu = sin²θ − cos²θ`;
/// `sin θ` and `cos θ` are their Taylor polynomials, whose first omitted terms are below 6e-8
/// there. Branch-free (no range reduction beyond the shift), so that it vectorizes.
#[inline(always)]
#[must_use]
pub fn sin_cos_turn<R: Lanes>(u: R) -> (R, R) {
    let theta = (u - 0.5) * std::f32::consts::PI;
    let t2 = theta * theta;
    let sin = theta
        * polynomial(
            t2,
            [
                1.0,
                -1.0 / 6.0,
                1.0 / 120.0,
                -1.0 / 5040.0,
                1.0 / 362_880.0,
                -1.0 / 39_916_800.0,
            ],
        );
    let cos = polynomial(
        t2,
        [
            1.0,
            -0.5,
            1.0 / 24.0,
            -1.0 / 720.0,
            1.0 / 40_320.0,
            -1.0 / 3_628_800.0,
            1.0 / 479_001_600.0,
        ],
    );
    (-(sin * cos * 2.0), (sin - cos) * (sin + cos))
}

/// `arccos x` for `x` in `[0, 1]` within 7e-5 (Abramowitz & Stegun 4.4.45): a starting point,
/// not a result.
#[inline(always)]
#[must_use]
pub fn acos_estimate<R: Lanes>(x: R) -> R {
    let root = (R::splat(1.0) - x).max(R::splat(0.0)).sqrt();
    root * polynomial(x, [1.570_728_8, -0.212_114_4, 0.074_261, -0.018_729_3])
}

/// `erf(x)` for `x >= 0` from [`erfcx`]: `1 − e^{−x²} erfcx(x)`.
#[inline(always)]
#[must_use]
pub fn erf<R: Lanes>(x: R) -> R {
    R::splat(1.0) - exp(-(x * x)) * erfcx(x)
}

/// The inverse of `erf` on `[−1, 1]` (Giles 2010, "Approximating the erfinv function", its
/// single-precision pair of polynomials, the tail's evaluated only when a lane needs it);
/// `±∞` at `±1`.
#[inline(always)]
#[must_use]
pub fn erf_inv<R: Memory>(x: R) -> R {
    let one = R::splat(1.0);
    let q = (one - x) * (one + x);
    let inside = R::splat(0.0).lt(q);
    // ln(1) = 0 in the lanes at ±1, whose result is the infinity below.
    let w = -ln(R::select(inside, q, one));
    let central = polynomial(
        w - 2.5,
        [
            1.501_409_4,
            0.246_640_73,
            -4.177_681_6e-3,
            -1.253_725e-3,
            2.185_808_7e-4,
            -4.391_506_5e-6,
            -3.523_387_7e-6,
            3.432_739_4e-7,
            2.810_226_4e-8,
        ],
    );
    let central_lanes = w.lt(R::splat(5.0));
    if R::bits(!central_lanes) == 0 {
        return R::select(inside, central * x, x * f32::INFINITY);
    }
    let tail = polynomial(
        w.sqrt() - 3.0,
        [
            2.832_976_8,
            1.001_674,
            9.438_870_5e-3,
            -7.622_461_3e-3,
            5.739_507_7e-3,
            -3.673_428_4e-3,
            1.349_343_2e-3,
            1.009_505_6e-4,
            -2.002_142_6e-4,
        ],
    );
    let p = R::select(central_lanes, central, tail);
    R::select(inside, p * x, x * f32::INFINITY)
}

/// `x^y` for `x` in `[0, 1]` and `y > 0`, as `e^{y ln x}`; 0 at `x = 0`.
#[inline(always)]
#[must_use]
pub fn pow_unit<R: Lanes>(x: R, y: R) -> R {
    let positive = R::splat(0.0).lt(x);
    let power = exp(ln(R::select(positive, x, R::splat(1.0))) * y);
    R::select(positive, power, R::splat(0.0))
}
