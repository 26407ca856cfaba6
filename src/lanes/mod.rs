//! The number types the model is written over: `f32` itself, and vectors of `f32` lanes for the
//! batch kernels, each with an `f64` companion for the geometry.
//!
//! Every formula of [`crate::model`] is a generic function of a [`Lanes`] type, written once:
//! the per-call functions run it on `f32` ([`scalar`]), the batch kernels on 8 lanes of AVX2
//! (`avx2`) or 16 of AVX-512 (`avx512`). A lane type supplies only IEEE operations (`+ − × ÷`,
//! `√`, fused multiply–add, comparisons, selects) and exponent-bit manipulations; no estimate
//! instructions, whose results differ between instruction sets. So the AVX2 and AVX-512 kernels
//! compute the same sequence of correctly rounded operations and agree bit for bit; `f32` uses
//! `a·b + c` for [`Lanes::mul_add`] (a fused multiply–add in software would be slow), and agrees
//! with them to the last bits only.
//!
//! The data-dependent branches of a scalar formula become selects: both sides are computed on
//! every lane and the mask picks one. A lane's value never depends on another lane's.
//!
//! # Safety of the vector types
//! `avx2::F32x8` and `avx512::F32x16` call intrinsics of their instruction sets in safe
//! methods. Their values are created only inside the kernels of [`crate::batch::kernel`], which
//! run only after the CPU was found to support the instruction set; the types are not exported.

pub mod pair;
pub mod scalar;

#[cfg(target_arch = "x86_64")]
pub(crate) mod avx2;
#[cfg(target_arch = "x86_64")]
pub(crate) mod avx512;

use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// Operations of a mask: one boolean per lane.
pub trait Mask: Copy + BitAnd<Output = Self> + BitOr<Output = Self> + Not<Output = Self> {}

impl<M: Copy + BitAnd<Output = M> + BitOr<Output = M> + Not<Output = M>> Mask for M {}

/// `f32` lanes: the arithmetic of the model.
pub trait Lanes:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f32, Output = Self>
    + Sub<f32, Output = Self>
    + Mul<f32, Output = Self>
{
    /// Whether this is one lane (`f32`: the per-call functions and the portable kernel), whose
    /// evaluations wait on the length of each chain of dependent operations, where vectors are
    /// bound by the number of operations ([`polynomial_in_pairs`] chooses its scheme by it).
    const ONE_LANE: bool = false;
    /// One boolean per lane.
    type Mask: Mask;
    /// The `f64` lanes of the same count.
    type Wide: WideLanes<Narrow = Self>;
    /// Every lane `x`.
    fn splat(x: f32) -> Self;
    /// `√x`, correctly rounded.
    #[must_use]
    fn sqrt(self) -> Self;
    /// The smaller of `self` and `other`; `other` when `self` is NaN.
    #[must_use]
    fn min(self, other: Self) -> Self;
    /// The larger of `self` and `other`; `other` when `self` is NaN.
    #[must_use]
    fn max(self, other: Self) -> Self;
    /// `self·a + b`: fused (one rounding) on the vector types, `a·b + c` on `f32`.
    #[must_use]
    fn mul_add(self, a: Self, b: Self) -> Self;
    /// `|x|`.
    #[must_use]
    fn abs(self) -> Self;
    /// `self < other` (false for NaN).
    fn lt(self, other: Self) -> Self::Mask;
    /// `self <= other`.
    fn le(self, other: Self) -> Self::Mask;
    /// `self == other`.
    fn eq(self, other: Self) -> Self::Mask;
    /// `a` where `mask`, else `b`.
    #[must_use]
    fn select(mask: Self::Mask, a: Self, b: Self) -> Self;
    /// The lanes in `f64`, exactly.
    #[must_use]
    fn widen(self) -> Self::Wide;
    /// `2^n` for integral `n` in `[−126, 127]`, from the exponent bits.
    #[must_use]
    fn exp2i(self) -> Self;
    /// `(e, s)` with `x = 2^e·s`, `s` in `[1, 2)`, for normal `x > 0`, from the exponent bits.
    #[must_use]
    fn frexp(self) -> (Self, Self);
    /// `x` rounded towards zero, for `x` in `[0, 2²⁴]`.
    #[must_use]
    fn trunc(self) -> Self;
    /// Lane `k` is `table[x_k]`, for whole numbers `x_k` (a gather). Each index is first
    /// limited to `[0, table.len() − 1]`, NaN to 0, so no lane reads outside `table`.
    ///
    /// # Panics
    /// If `table` is empty or longer than 2²⁴.
    #[must_use]
    fn gather(table: &[f32], x: Self) -> Self;

    /// `(table[x_k], table[x_k + 1])` per lane, for whole numbers `x_k`: two neighbours, each
    /// index first limited to `[0, table.len() − 2]`, NaN to 0. Two gathers unless a lane type
    /// loads each pair at once.
    ///
    /// # Panics
    /// If `table` has fewer than two elements or more than 2²⁴.
    #[inline(always)]
    #[must_use]
    fn gather_pair(table: &[f32], x: Self) -> (Self, Self) {
        assert!(table.len() >= 2);
        let x = x.clamp(0.0, (table.len() - 2) as f32);
        (Self::gather(table, x), Self::gather(table, x + 1.0))
    }

    /// `table[x_k..x_k + 8]` per lane, for whole numbers `x_k`: eight neighbours, each index
    /// first limited to `[0, table.len() − 8]`, NaN to 0. Four [`Lanes::gather_pair`]s unless a
    /// lane type loads the eight at once (what a lane does not use, the compiler drops).
    ///
    /// # Panics
    /// If `table` has fewer than eight elements or more than 2²⁴.
    #[inline(always)]
    #[must_use]
    fn gather_eight(table: &[f32], x: Self) -> [Self; 8] {
        assert!(table.len() >= 8);
        let x = x.clamp(0.0, (table.len() - 8) as f32);
        let ((a, b), (c, d)) = (
            Self::gather_pair(table, x),
            Self::gather_pair(table, x + 2.0),
        );
        let ((e, f), (g, h)) = (
            Self::gather_pair(table, x + 4.0),
            Self::gather_pair(table, x + 6.0),
        );
        [a, b, c, d, e, f, g, h]
    }

    /// `1/x`.
    #[inline(always)]
    #[must_use]
    fn recip(self) -> Self {
        Self::splat(1.0) / self
    }

    /// `x` limited to `[lo, hi]`.
    #[inline(always)]
    #[must_use]
    fn clamp(self, lo: f32, hi: f32) -> Self {
        self.max(Self::splat(lo)).min(Self::splat(hi))
    }

    /// `self > other`.
    #[inline(always)]
    fn gt(self, other: Self) -> Self::Mask {
        other.lt(self)
    }

    /// `self >= other`.
    #[inline(always)]
    fn ge(self, other: Self) -> Self::Mask {
        other.le(self)
    }
}

/// `f64` lanes: the geometry's arithmetic, paired with the `f32` lanes [`WideLanes::Narrow`].
pub trait WideLanes:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
{
    /// One boolean per lane.
    type Mask: Mask;
    /// The `f32` lanes of the same count.
    type Narrow: Lanes<Wide = Self>;
    /// Every lane `x`.
    fn splat(x: f64) -> Self;
    /// The smaller of `self` and `other`; `other` when `self` is NaN.
    #[must_use]
    fn min(self, other: Self) -> Self;
    /// The larger of `self` and `other`; `other` when `self` is NaN.
    #[must_use]
    fn max(self, other: Self) -> Self;
    /// `self < other` (false for NaN).
    fn lt(self, other: Self) -> Self::Mask;
    /// `a` where `mask`, else `b`.
    #[must_use]
    fn select(mask: Self::Mask, a: Self, b: Self) -> Self;
    /// `self·a + b`: fused on the vector types, `a·b + c` on `f64`.
    #[must_use]
    fn mul_add(self, a: Self, b: Self) -> Self;
    /// `b − self·a`: fused on the vector types, `b − a·c` on `f64`.
    #[must_use]
    fn neg_mul_add(self, a: Self, b: Self) -> Self;
    /// The lanes rounded to `f32`.
    #[must_use]
    fn narrow(self) -> Self::Narrow;
    /// The first estimate of `1/√x` from the exponent bits, `x·r² − 1` within 0.07 for every
    /// normal `x > 0` (any bits for other `x`).
    #[must_use]
    fn recip_sqrt_estimate(self) -> Self;

    /// `1/√x` for a normal `x > 0`, within 2e-16 relative. Vectors use the estimate and
    /// multiplications only (f64 division and square root vectorize at a fraction of the
    /// speed of multiplications): one third-order step (`r(1 + e/2 + 3e²/8)`, `e = 1 − x r²`)
    /// brings the estimate's 0.07 to 2e-4, two Newton steps to 3e-8 and then 1.2e-15. One lane
    /// ([`f64`]) multiplies `√x` by `1/x` instead, the two side by side: shorter in latency.
    #[inline(always)]
    #[must_use]
    fn recip_sqrt(self) -> Self {
        let (one, three_halves) = (Self::splat(1.0), Self::splat(1.5));
        let r = self.recip_sqrt_estimate();
        let e = (self * r).neg_mul_add(r, one);
        let r = (r * e).mul_add(e.mul_add(Self::splat(0.375), Self::splat(0.5)), r);
        let half_x = self * 0.5;
        let r = r * (half_x * r).neg_mul_add(r, three_halves);
        r * (half_x * r).neg_mul_add(r, three_halves)
    }

    /// `1/x` for a normal `x > 0`, within 5e-16 relative: the square of
    /// [`WideLanes::recip_sqrt`] on vectors (no division); one lane ([`f64`]) divides, which is
    /// shorter in latency (a division, not a square root, a division and a product).
    #[inline(always)]
    #[must_use]
    fn recip(self) -> Self {
        let r = self.recip_sqrt();
        r * r
    }

    /// `x` limited to `[lo, hi]`.
    #[inline(always)]
    #[must_use]
    fn clamp(self, lo: f64, hi: f64) -> Self {
        self.max(Self::splat(lo)).min(Self::splat(hi))
    }
}

/// Moving lanes between memory and registers, for the batch kernels.
pub trait Memory: Lanes {
    /// The number of lanes.
    const LANES: usize;
    /// The first [`Memory::LANES`] numbers of `src`.
    ///
    /// # Panics
    /// If `src` is shorter.
    fn load(src: &[f32]) -> Self;
    /// Writes the lanes to the first [`Memory::LANES`] numbers of `dst`.
    ///
    /// # Panics
    /// If `dst` is shorter.
    fn store(self, dst: &mut [f32]);
    /// The first [`Memory::LANES`] vectors of `src`, one per lane.
    ///
    /// # Panics
    /// If `src` is shorter.
    fn load_aos(src: &[glam::Vec3]) -> V3<Self>;
    /// Writes one vector per lane to the first [`Memory::LANES`] entries of `dst`.
    ///
    /// # Panics
    /// If `dst` is shorter.
    fn store_aos(value: V3<Self>, dst: &mut [glam::Vec3]);
    /// The vectors at `row(0)`, …, `row(LANES − 1)`, one per lane: on AVX2 each read with the
    /// four bytes after it (one 16-byte load) and transposed in registers, elsewhere a float at a
    /// time into its lane ([`Memory::from_fn`]).
    ///
    /// # Safety
    /// `row` is called for `k` in `0..LANES` only, and each address it returns is that of a
    /// readable `Vec3` followed by four more readable bytes that nothing writes meanwhile.
    #[inline(always)]
    unsafe fn load_rows(row: impl FnMut(usize) -> *const glam::Vec3) -> V3<Self> {
        // SAFETY: the caller's, and more (load_lanes reads the vectors alone).
        unsafe { load_lanes(row) }
    }
    /// The vector whose lane `k` is `get(k)`, built in registers (a value that `get` loads
    /// goes straight into its lane). `get` is called for `k` in `0..LANES` only (callers'
    /// safety arguments rely on it).
    fn from_fn(get: impl FnMut(usize) -> f32) -> Self;
    /// Bit `k` set when lane `k` of `mask` is true.
    fn bits(mask: Self::Mask) -> u32;
}

/// Storing lanes as records, for the types that move the shading points' data in and out of
/// their packets (`f32`, and AVX2's lanes on x86-64: `batch::hits`).
pub trait Records: Memory {
    /// Writes lane `k` of the eight `words` as the record `dst[k]`, for `k` in
    /// `0..`[`Memory::LANES`]: on AVX2 an 8 × 8 transpose in registers and a 32-byte store per
    /// record.
    ///
    /// # Panics
    /// If `dst` is shorter.
    fn store_records(words: [Self; 8], dst: &mut [[f32; 8]]);
}

/// The vectors at `row(0)`, …, `row(LANES − 1)`, one per lane, a float at a time straight into
/// its lane ([`Memory::from_fn`]).
///
/// # Safety
/// `row` is called for `k` in `0..LANES` only, and each address it returns is that of a
/// readable `Vec3` that nothing writes meanwhile.
#[inline(always)]
pub unsafe fn load_lanes<R: Memory>(mut row: impl FnMut(usize) -> *const glam::Vec3) -> V3<R> {
    // SAFETY (every `read`): the caller's, for the lanes `from_fn` asks for.
    V3::new(
        R::from_fn(|k| unsafe { row(k).read() }.x),
        R::from_fn(|k| unsafe { row(k).read() }.y),
        R::from_fn(|k| unsafe { row(k).read() }.z),
    )
}

/// Three lanes: a vector (`x, y, z`) or a colour (`r, g, b` in `x, y, z`) per lane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V3<R> {
    /// x, or red.
    pub x: R,
    /// y, or green.
    pub y: R,
    /// z, or blue.
    pub z: R,
}

impl<R: Copy> V3<R> {
    /// `(x, y, z)`.
    #[inline(always)]
    pub const fn new(x: R, y: R, z: R) -> Self {
        Self { x, y, z }
    }

    /// `(x, x, x)`.
    #[inline(always)]
    pub const fn splat(x: R) -> Self {
        Self { x, y: x, z: x }
    }
}

impl<R: Lanes> std::ops::Mul for V3<R> {
    type Output = Self;
    /// Component by component product.
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Self::new(self.x * o.x, self.y * o.y, self.z * o.z)
    }
}

impl<R: Lanes> std::ops::Add for V3<R> {
    type Output = Self;
    /// Component by component sum.
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}

// Written out per component rather than through closures: a closure cannot be marked
// `#[inline(always)]` on stable Rust, and one left as a call in a kernel passes its vectors
// through memory.
impl<R: Lanes> V3<R> {
    /// `w` in every lane.
    #[inline(always)]
    #[must_use]
    pub fn splat_vec3(w: glam::Vec3) -> Self {
        Self::new(R::splat(w.x), R::splat(w.y), R::splat(w.z))
    }

    /// Each component times `s`.
    #[inline(always)]
    #[must_use]
    pub fn scale(self, s: R) -> Self {
        Self::new(self.x * s, self.y * s, self.z * s)
    }

    /// Each component limited to at most `hi` ([`Lanes::min`]).
    #[inline(always)]
    #[must_use]
    pub fn min(self, hi: R) -> Self {
        Self::new(self.x.min(hi), self.y.min(hi), self.z.min(hi))
    }

    /// Each component of `a` where `mask`, else of `b`.
    #[inline(always)]
    #[must_use]
    pub fn select(mask: R::Mask, a: Self, b: Self) -> Self {
        Self::new(
            R::select(mask, a.x, b.x),
            R::select(mask, a.y, b.y),
            R::select(mask, a.z, b.z),
        )
    }
}

impl<T: Copy + Add<Output = T> + Sub<Output = T> + Mul<Output = T>> V3<T> {
    /// `a·b` summed plainly, without fused operations: the same bits on every path (f32 or
    /// f64 lanes, with or without FMA).
    #[inline(always)]
    #[must_use]
    pub fn dot_unfused(self, o: Self) -> T {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    /// `a × b`.
    #[inline(always)]
    #[must_use]
    pub fn cross(self, o: Self) -> Self {
        Self::new(
            self.y * o.z - self.z * o.y,
            self.z * o.x - self.x * o.z,
            self.x * o.y - self.y * o.x,
        )
    }
}

impl V3<f32> {
    /// The `glam` vector.
    #[inline(always)]
    #[must_use]
    pub fn to_vec3(self) -> glam::Vec3 {
        glam::Vec3::new(self.x, self.y, self.z)
    }
}

impl From<glam::Vec3> for V3<f32> {
    #[inline(always)]
    fn from(w: glam::Vec3) -> Self {
        Self::new(w.x, w.y, w.z)
    }
}

/// `c₀ + x(c₁ + x(c₂ + …))` for the coefficients `c` (`c₀` first), by Horner's rule with
/// [`Lanes::mul_add`].
#[inline(always)]
#[must_use]
pub fn polynomial<R: Lanes, const N: usize>(x: R, c: [f32; N]) -> R {
    let mut acc = R::splat(c[N - 1]);
    for &coefficient in c[..N - 1].iter().rev() {
        acc = acc.mul_add(x, R::splat(coefficient));
    }
    acc
}

/// [`polynomial`] with a shorter chain for one lane ([`Lanes::ONE_LANE`]): Horner's rule in
/// `x²` over the pairs `c₂ₖ + c₂ₖ₊₁x` (Estrin's first step), computed independently of each
/// other, `N/2 + 1` dependent steps instead of `N − 1` for one more product and multiply–add
/// (which vectors, bound by the number of operations, keep Horner's rule for). It rounds the
/// pairs apart, about an ulp more than Horner's rule where the sum is near its first pair
/// (`e^r`'s); not for series that must keep their last bit.
#[inline(always)]
#[must_use]
pub fn polynomial_in_pairs<R: Lanes, const N: usize>(x: R, c: [f32; N]) -> R {
    if !R::ONE_LANE || N < 4 {
        return polynomial(x, c);
    }
    let x2 = x * x;
    // The highest pair, or the highest coefficient alone when N is odd.
    let mut k = N - 2 + N % 2;
    let mut acc = if N % 2 == 1 {
        R::splat(c[k])
    } else {
        R::splat(c[k + 1]).mul_add(x, R::splat(c[k]))
    };
    while k >= 2 {
        k -= 2;
        acc = acc.mul_add(x2, R::splat(c[k + 1]).mul_add(x, R::splat(c[k])));
    }
    acc
}
