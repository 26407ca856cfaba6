//! One lane: `f32` and `f64` themselves, for the per-call functions and the portable kernel.

use super::{Lanes, Memory, Records, V3, WideLanes};
use glam::Vec3;

impl Lanes for f32 {
    const ONE_LANE: bool = true;
    type Mask = bool;
    type Wide = f64;

    #[inline(always)]
    fn splat(x: f32) -> Self {
        x
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f32::sqrt(self)
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        f32::min(self, other)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        f32::max(self, other)
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        // Unfused: without FMA in the baseline instruction set, f32::mul_add is a libm call.
        self * a + b
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f32::abs(self)
    }
    #[inline(always)]
    fn lt(self, other: Self) -> bool {
        self < other
    }
    #[inline(always)]
    fn le(self, other: Self) -> bool {
        self <= other
    }
    #[inline(always)]
    fn eq(self, other: Self) -> bool {
        self == other
    }
    #[inline(always)]
    fn select(mask: bool, a: Self, b: Self) -> Self {
        // Both sides are computed, as in the vectors: a branch on a lane's data (l and v on
        // either side of the normal plane, say) is mispredicted about half the time.
        std::hint::select_unpredictable(mask, a, b)
    }
    #[inline(always)]
    fn widen(self) -> f64 {
        f64::from(self)
    }
    #[inline(always)]
    fn exp2i(self) -> Self {
        f32::from_bits(((self as i32 + 127) as u32) << 23)
    }
    #[inline(always)]
    fn frexp(self) -> (Self, Self) {
        let bits = self.to_bits();
        let e = ((bits >> 23) & 0xff) as i32 - 127;
        (e as f32, f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000))
    }
    #[inline(always)]
    fn trunc(self) -> Self {
        // A conversion, not f32::trunc (a libm call without SSE4.1).
        self as i32 as f32
    }
    #[inline(always)]
    fn gather(table: &[f32], x: Self) -> Self {
        assert!(!table.is_empty() && table.len() <= 1 << 24);
        table[x.clamp(0.0, (table.len() - 1) as f32) as usize]
    }
}

impl WideLanes for f64 {
    type Mask = bool;
    type Narrow = f32;

    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        f64::min(self, other)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        f64::max(self, other)
    }
    #[inline(always)]
    fn lt(self, other: Self) -> bool {
        self < other
    }
    #[inline(always)]
    fn select(mask: bool, a: Self, b: Self) -> Self {
        // Both sides are computed, as in the vectors: a branch on a lane's data (l and v on
        // either side of the normal plane, say) is mispredicted about half the time.
        std::hint::select_unpredictable(mask, a, b)
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        self * a + b
    }
    #[inline(always)]
    fn neg_mul_add(self, a: Self, b: Self) -> Self {
        b - self * a
    }
    #[inline(always)]
    fn narrow(self) -> f32 {
        self as f32
    }
    #[inline(always)]
    fn recip_sqrt(self) -> Self {
        // √x · (1/x): the square root and the division side by side, not one after the other.
        // Every x here is a sum of squares of f32 numbers (floored where it may vanish), or the
        // half vector's a·q (|h|² q²), whose 0 (no half vector) the geometry discards: 1/x
        // neither overflows nor underflows.
        self.sqrt() * (1.0 / self)
    }
    #[inline(always)]
    fn recip(self) -> Self {
        1.0 / self
    }
    #[inline(always)]
    fn recip_sqrt_estimate(self) -> Self {
        // Wrapping: invalid elements may bring NaNs with the sign bit set.
        f64::from_bits(RECIP_SQRT_MAGIC.wrapping_sub(self.to_bits() >> 1))
    }
}

/// The exponent-halving constant of the `1/√x` estimate for `f64` (Lomont 2003, the `f64`
/// analogue of the well-known `0x5f3759df`).
pub(crate) const RECIP_SQRT_MAGIC: u64 = 0x5fe6_eb50_c7b5_37a9;

impl Memory for f32 {
    const LANES: usize = 1;

    #[inline(always)]
    fn load(src: &[f32]) -> Self {
        src[0]
    }
    #[inline(always)]
    fn store(self, dst: &mut [f32]) {
        dst[0] = self;
    }
    #[inline(always)]
    fn load_aos(src: &[Vec3]) -> V3<Self> {
        src[0].into()
    }
    #[inline(always)]
    fn store_aos(value: V3<Self>, dst: &mut [Vec3]) {
        dst[0] = value.to_vec3();
    }
    #[inline(always)]
    fn from_fn(mut get: impl FnMut(usize) -> f32) -> Self {
        get(0)
    }
    #[inline(always)]
    fn bits(mask: bool) -> u32 {
        u32::from(mask)
    }
}

impl Records for f32 {
    #[inline(always)]
    fn store_records(words: [Self; 8], dst: &mut [[f32; 8]]) {
        dst[0] = words;
    }
}
