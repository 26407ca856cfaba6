//! Small numerical helpers that keep the formulas one line long.

/// `x²`.
#[inline(always)]
#[must_use]
pub fn sqr(x: f32) -> f32 {
    x * x
}

/// `x⁵`, for Schlick's `(1 − c)⁵`.
#[inline(always)]
#[must_use]
pub fn pow5(x: f32) -> f32 {
    let x2 = x * x;
    x2 * x2 * x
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
pub fn erfcx(x: f32) -> f32 {
    let t = 1.0 / (1.0 + 0.5 * x);
    let p = -1.265_512_2
        + t * (1.000_023_7
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_204
                                + t * (1.488_515_9 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    t * exp(p)
}

/// Below this `exp` returns 0: `e^−69 ≈ 1e-30`, and smaller results would bring subnormal
/// numbers into the arithmetic that follows, which x86 processors run through a slow microcode
/// path (a hundred times slower, for every lane of a vector).
pub const EXP_FLUSH: f32 = -69.0;

/// `e^x`, accurate to about 1 ulp; 0 below [`EXP_FLUSH`] and `∞` above 88.8. Branch-free
/// arithmetic (Cody–Waite reduction `x = n ln 2 + r`, a degree-7 polynomial for `e^r`, exponent
/// bits for `2^n`), so that loops over it vectorize, unlike calls into libm.
#[inline(always)]
#[must_use]
pub fn exp(x: f32) -> f32 {
    const LN2_HI: f32 = 0.693_145_75; // ln 2 with its low bits zero: n·LN2_HI is exact
    const LN2_LO: f32 = 1.428_606_8e-6;
    let flush = x < EXP_FLUSH;
    let x = x.clamp(EXP_FLUSH, 89.0);
    // Round to nearest by the 1.5·2^23 trick, which also leaves n as an integer in the low
    // mantissa bits: neither libm's roundf nor a float-to-int conversion, both of which stop
    // vectorization.
    const ROUND: f32 = 12_582_912.0;
    let shifted = x * std::f32::consts::LOG2_E + ROUND;
    let n = shifted - ROUND;
    let r = x - n * LN2_HI - n * LN2_LO;
    let p = 1.0
        + r * (1.0
            + r * (0.5
                + r * (1.0 / 6.0
                    + r * (1.0 / 24.0
                        + r * (1.0 / 120.0 + r * (1.0 / 720.0 + r * (1.0 / 5040.0)))))));
    // 2^n in two normal halves: n spans [−150, 128], beyond one exponent field.
    let n = shifted.to_bits() as i32 - ROUND.to_bits() as i32;
    let half = n >> 1;
    let e = p * pow2(half) * pow2(n - half);
    if flush { 0.0 } else { e }
}

/// `2^k` for `k` in [−126, 127].
#[inline(always)]
fn pow2(k: i32) -> f32 {
    f32::from_bits(((k + 127) as u32) << 23)
}

/// The natural logarithm of `x > 0` (subnormals included), accurate to a few ulp; branch-free
/// like [`exp`].
#[inline(always)]
#[must_use]
pub fn ln(x: f32) -> f32 {
    const LN2_HI: f32 = 0.693_145_75;
    const LN2_LO: f32 = 1.428_606_8e-6;
    // Subnormals: scale into the normal range first.
    let subnormal = x < f32::MIN_POSITIVE;
    let x = if subnormal { x * 8_388_608.0 } else { x };
    let bits = x.to_bits();
    let mut e = ((bits >> 23) & 0xff) as i32 - 127 - if subnormal { 23 } else { 0 };
    // x = 2^e · m with m in [1/√2, √2): ln m = 2 atanh((m − 1)/(m + 1)), a fast series there.
    let mut m = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000);
    if m > std::f32::consts::SQRT_2 {
        m *= 0.5;
        e += 1;
    }
    let s = (m - 1.0) / (m + 1.0);
    let s2 = s * s;
    let ln_m =
        2.0 * s * (1.0 + s2 * (1.0 / 3.0 + s2 * (1.0 / 5.0 + s2 * (1.0 / 7.0 + s2 * (1.0 / 9.0)))));
    let e = e as f32;
    e * LN2_HI + (e * LN2_LO + ln_m)
}

/// `ln(1 + x)` for `x > −1`, accurate for small `x` (Goldberg's correction: `ln(u)·x/(u − 1)`
/// with `u = 1 + x` rounded).
#[inline(always)]
#[must_use]
pub fn ln_1p(x: f32) -> f32 {
    let u = 1.0 + x;
    let d = u - 1.0;
    if d == 0.0 { x } else { ln(u) * (x / d) }
}
