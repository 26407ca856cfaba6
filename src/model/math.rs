//! Small numerical helpers that keep the formulas one line long.

/// `x²`.
#[inline]
#[must_use]
pub fn sqr(x: f32) -> f32 {
    x * x
}

/// `x⁵`, for Schlick's `(1 − c)⁵`.
#[inline]
#[must_use]
pub fn pow5(x: f32) -> f32 {
    let x2 = x * x;
    x2 * x2 * x
}

/// `1/√π`.
pub(crate) const FRAC_1_SQRT_PI: f32 = 0.564_189_6;

/// The complementary error function `erfc(x) = 1 − erf(x)` for `x >= 0`.
///
/// Chebyshev-fitted form `t·exp(−x² + P(t))` with `t = 1/(1 + x/2)` (Press et al., *Numerical
/// Recipes*, §6.2, `erfcc`): relative error below 1.2e-7 for every `x >= 0`, so `erfc` keeps its
/// relative accuracy far into the tail where `1 − erf(x)` would cancel to zero. One `exp`, no
/// branches: it vectorizes.
#[inline]
#[must_use]
pub fn erfc(x: f32) -> f32 {
    let t = 1.0 / (1.0 + 0.5 * x);
    let p = -1.265_512_2
        + t * (1.000_023_7
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_204
                                + t * (1.488_515_9 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    t * (-x * x + p).exp()
}
