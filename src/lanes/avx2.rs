//! Eight lanes of AVX2 with FMA: [`F32x8`] and its `f64` companion [`F64x8`] (two registers).
//!
//! Every method is one or a few intrinsics, `#[inline(always)]`, so that inside a kernel
//! compiled with `#[target_feature(enable = "avx2,fma")]` the whole model becomes one loop
//! body without calls.

use super::scalar::RECIP_SQRT_MAGIC;
use super::{Lanes, V3, WideLanes};
use crate::lanes::{Memory, Records};
use glam::Vec3;
use std::arch::x86_64::*;
use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// Eight `f32` lanes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct F32x8(__m256);

/// A mask of [`F32x8`]: all bits set in a true lane.
#[derive(Clone, Copy, Debug)]
pub(crate) struct M32x8(__m256);

/// Eight `f64` lanes in two registers: lanes 0–3, then 4–7.
#[derive(Clone, Copy, Debug)]
pub(crate) struct F64x8([__m256d; 2]);

/// A mask of [`F64x8`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct M64x8([__m256d; 2]);

/// Runs intrinsics. SAFETY (every use): values of these types exist only in kernels that run
/// after `Isa::Avx2.is_supported()` (see the module documentation of `crate::lanes`).
macro_rules! avx {
    ($e:expr) => {
        unsafe { $e }
    };
}

/// Implements a binary operator lane by lane with one intrinsic per register.
macro_rules! binary {
    ($trait:ident, $method:ident, $f32:ident, $f64:ident) => {
        impl $trait for F32x8 {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: Self) -> Self {
                F32x8(avx!($f32(self.0, o.0)))
            }
        }
        impl $trait<f32> for F32x8 {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: f32) -> Self {
                self.$method(<F32x8 as Lanes>::splat(o))
            }
        }
        impl $trait for F64x8 {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: Self) -> Self {
                let ([a0, a1], [b0, b1]) = (self.0, o.0);
                F64x8(avx!([$f64(a0, b0), $f64(a1, b1)]))
            }
        }
        impl $trait<f64> for F64x8 {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: f64) -> Self {
                self.$method(<F64x8 as WideLanes>::splat(o))
            }
        }
    };
}

binary!(Add, add, _mm256_add_ps, _mm256_add_pd);
binary!(Sub, sub, _mm256_sub_ps, _mm256_sub_pd);
binary!(Mul, mul, _mm256_mul_ps, _mm256_mul_pd);

impl Div for F32x8 {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        F32x8(avx!(_mm256_div_ps(self.0, o.0)))
    }
}

/// The lanes of `x` as indices, whole numbers limited to `[0, last]` (NaN to 0: `max`), exact
/// in `f32` for `last < 2²⁴`: what the loads of a gather use.
#[inline(always)]
fn indices(x: F32x8, last: usize) -> [i32; 8] {
    let mut index = [0i32; 8];
    let x = x.clamp(0.0, last as f32);
    // SAFETY: `index` is 32 bytes, what the unaligned store writes.
    avx!(_mm256_storeu_si256(
        index.as_mut_ptr().cast(),
        _mm256_cvttps_epi32(x.0)
    ));
    index
}

impl Neg for F32x8 {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        F32x8(avx!(_mm256_xor_ps(self.0, _mm256_set1_ps(-0.0))))
    }
}

impl Neg for F64x8 {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        let [a0, a1] = self.0;
        avx!({
            let sign = _mm256_set1_pd(-0.0);
            F64x8([_mm256_xor_pd(a0, sign), _mm256_xor_pd(a1, sign)])
        })
    }
}

impl BitAnd for M32x8 {
    type Output = Self;
    #[inline(always)]
    fn bitand(self, o: Self) -> Self {
        M32x8(avx!(_mm256_and_ps(self.0, o.0)))
    }
}

impl BitOr for M32x8 {
    type Output = Self;
    #[inline(always)]
    fn bitor(self, o: Self) -> Self {
        M32x8(avx!(_mm256_or_ps(self.0, o.0)))
    }
}

impl Not for M32x8 {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        M32x8(avx!(_mm256_xor_ps(
            self.0,
            _mm256_castsi256_ps(_mm256_set1_epi32(-1))
        )))
    }
}

impl BitAnd for M64x8 {
    type Output = Self;
    #[inline(always)]
    fn bitand(self, o: Self) -> Self {
        let ([a0, a1], [b0, b1]) = (self.0, o.0);
        M64x8(avx!([_mm256_and_pd(a0, b0), _mm256_and_pd(a1, b1)]))
    }
}

impl BitOr for M64x8 {
    type Output = Self;
    #[inline(always)]
    fn bitor(self, o: Self) -> Self {
        let ([a0, a1], [b0, b1]) = (self.0, o.0);
        M64x8(avx!([_mm256_or_pd(a0, b0), _mm256_or_pd(a1, b1)]))
    }
}

impl Not for M64x8 {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        let [a0, a1] = self.0;
        avx!({
            let ones = _mm256_castsi256_pd(_mm256_set1_epi32(-1));
            M64x8([_mm256_xor_pd(a0, ones), _mm256_xor_pd(a1, ones)])
        })
    }
}

impl Lanes for F32x8 {
    type Mask = M32x8;
    type Wide = F64x8;

    #[inline(always)]
    fn splat(x: f32) -> Self {
        F32x8(avx!(_mm256_set1_ps(x)))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        F32x8(avx!(_mm256_sqrt_ps(self.0)))
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        F32x8(avx!(_mm256_min_ps(self.0, other.0)))
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        F32x8(avx!(_mm256_max_ps(self.0, other.0)))
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        F32x8(avx!(_mm256_fmadd_ps(self.0, a.0, b.0)))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        F32x8(avx!(_mm256_andnot_ps(_mm256_set1_ps(-0.0), self.0)))
    }
    #[inline(always)]
    fn lt(self, other: Self) -> M32x8 {
        M32x8(avx!(_mm256_cmp_ps::<_CMP_LT_OQ>(self.0, other.0)))
    }
    #[inline(always)]
    fn le(self, other: Self) -> M32x8 {
        M32x8(avx!(_mm256_cmp_ps::<_CMP_LE_OQ>(self.0, other.0)))
    }
    #[inline(always)]
    fn eq(self, other: Self) -> M32x8 {
        M32x8(avx!(_mm256_cmp_ps::<_CMP_EQ_OQ>(self.0, other.0)))
    }
    #[inline(always)]
    fn select(mask: M32x8, a: Self, b: Self) -> Self {
        F32x8(avx!(_mm256_blendv_ps(b.0, a.0, mask.0)))
    }
    #[inline(always)]
    fn widen(self) -> F64x8 {
        avx!(F64x8([
            _mm256_cvtps_pd(_mm256_castps256_ps128(self.0)),
            _mm256_cvtps_pd(_mm256_extractf128_ps::<1>(self.0)),
        ]))
    }
    #[inline(always)]
    fn exp2i(self) -> Self {
        avx!({
            let biased = _mm256_add_epi32(_mm256_cvtps_epi32(self.0), _mm256_set1_epi32(127));
            F32x8(_mm256_castsi256_ps(_mm256_slli_epi32::<23>(biased)))
        })
    }
    #[inline(always)]
    fn frexp(self) -> (Self, Self) {
        avx!({
            let bits = _mm256_castps_si256(self.0);
            let biased = _mm256_and_si256(_mm256_srli_epi32::<23>(bits), _mm256_set1_epi32(0xff));
            let e = _mm256_cvtepi32_ps(_mm256_sub_epi32(biased, _mm256_set1_epi32(127)));
            let s = _mm256_or_si256(
                _mm256_and_si256(bits, _mm256_set1_epi32(0x007f_ffff)),
                _mm256_set1_epi32(0x3f80_0000),
            );
            (F32x8(e), F32x8(_mm256_castsi256_ps(s)))
        })
    }
    #[inline(always)]
    fn trunc(self) -> Self {
        F32x8(avx!(_mm256_cvtepi32_ps(_mm256_cvttps_epi32(self.0))))
    }
    #[inline(always)]
    fn gather(table: &[f32], x: Self) -> Self {
        assert!(!table.is_empty() && table.len() <= 1 << 24);
        let x = x.clamp(0.0, (table.len() - 1) as f32);
        // SAFETY: every index is a whole number in [0, table.len() − 1] (max gives 0 for NaN),
        // exact in f32 below 2²⁴, so every lane reads inside `table`.
        F32x8(avx!(_mm256_i32gather_ps::<4>(
            table.as_ptr(),
            _mm256_cvttps_epi32(x.0)
        )))
    }
    #[inline(always)]
    fn gather_eight(table: &[f32], x: Self) -> [Self; 8] {
        assert!(table.len() >= 8 && table.len() <= 1 << 24);
        let index = indices(x, table.len() - 8);
        // SAFETY: every index is in [0, table.len() − 8], so each lane's 32 bytes are eight
        // elements of `table` (loads of 32 bytes need no alignment).
        avx!({
            let base = table.as_ptr();
            // (No closure: it may compile to a call, out of the kernel's instruction set.)
            macro_rules! lane {
                ($k:expr) => {
                    _mm256_loadu_ps(base.add(index[$k] as usize))
                };
            }
            let (r0, r1, r2, r3) = (lane!(0), lane!(1), lane!(2), lane!(3));
            let (r4, r5, r6, r7) = (lane!(4), lane!(5), lane!(6), lane!(7));
            // An 8 × 8 transpose: in each half, elements (0 0 1 1), (2 2 3 3) of two lanes …
            let (t0, t1) = (_mm256_unpacklo_ps(r0, r1), _mm256_unpackhi_ps(r0, r1));
            let (t2, t3) = (_mm256_unpacklo_ps(r2, r3), _mm256_unpackhi_ps(r2, r3));
            let (t4, t5) = (_mm256_unpacklo_ps(r4, r5), _mm256_unpackhi_ps(r4, r5));
            let (t6, t7) = (_mm256_unpacklo_ps(r6, r7), _mm256_unpackhi_ps(r6, r7));
            // … then element e of lanes 0–3 in the low half of u_e (e + 4 in its high half),
            // of lanes 4–7 in u_{e+4} …
            // (The low and the high pairs of each block of a and b.)
            macro_rules! halves {
                ($a:expr, $b:expr) => {
                    (
                        _mm256_shuffle_ps::<0b01_00_01_00>($a, $b),
                        _mm256_shuffle_ps::<0b11_10_11_10>($a, $b),
                    )
                };
            }
            let ((u0, u1), (u2, u3)) = (halves!(t0, t2), halves!(t1, t3));
            let ((u4, u5), (u6, u7)) = (halves!(t4, t6), halves!(t5, t7));
            // … and the halves joined.
            [
                F32x8(_mm256_permute2f128_ps::<0x20>(u0, u4)),
                F32x8(_mm256_permute2f128_ps::<0x20>(u1, u5)),
                F32x8(_mm256_permute2f128_ps::<0x20>(u2, u6)),
                F32x8(_mm256_permute2f128_ps::<0x20>(u3, u7)),
                F32x8(_mm256_permute2f128_ps::<0x31>(u0, u4)),
                F32x8(_mm256_permute2f128_ps::<0x31>(u1, u5)),
                F32x8(_mm256_permute2f128_ps::<0x31>(u2, u6)),
                F32x8(_mm256_permute2f128_ps::<0x31>(u3, u7)),
            ]
        })
    }
    #[inline(always)]
    fn gather_pair(table: &[f32], x: Self) -> (Self, Self) {
        assert!(table.len() >= 2 && table.len() <= 1 << 24);
        let index = indices(x, table.len() - 2);
        // SAFETY: every index is in [0, table.len() − 2], so each lane's 8 bytes are two
        // elements of `table` (loads of 8 bytes need no alignment). Eight loads of a pair
        // each, not two 64-bit gathers: AMD's Zen runs the gather's microcode at 1.6 times the
        // time of the loads (5.8 and 3.5 ns per 8 lanes, measured alone).
        avx!({
            let base = table.as_ptr();
            // (No closure: it may compile to a call, out of the kernel's instruction set.)
            macro_rules! two {
                ($j:expr, $k:expr) => {
                    _mm_loadh_pd(
                        _mm_load_sd(base.add(index[$j] as usize).cast()),
                        base.add(index[$k] as usize).cast(),
                    )
                };
            }
            // Lanes 0–3 and 4–7: (a0 b0 a1 b1 | a2 b2 a3 b3) and (a4 b4 a5 b5 | a6 b6 a7 b7).
            let low = _mm256_castpd_ps(_mm256_insertf128_pd::<1>(
                _mm256_castpd128_pd256(two!(0, 1)),
                two!(2, 3),
            ));
            let high = _mm256_castpd_ps(_mm256_insertf128_pd::<1>(
                _mm256_castpd128_pd256(two!(4, 5)),
                two!(6, 7),
            ));
            // (a0 a1 a4 a5 | a2 a3 a6 a7), then its 64-bit quarters in the order 0, 2, 1, 3.
            let a = _mm256_castps_pd(_mm256_shuffle_ps::<0b10_00_10_00>(low, high));
            let b = _mm256_castps_pd(_mm256_shuffle_ps::<0b11_01_11_01>(low, high));
            (
                F32x8(_mm256_castpd_ps(_mm256_permute4x64_pd::<0b11_01_10_00>(a))),
                F32x8(_mm256_castpd_ps(_mm256_permute4x64_pd::<0b11_01_10_00>(b))),
            )
        })
    }
}

impl WideLanes for F64x8 {
    type Mask = M64x8;
    type Narrow = F32x8;

    #[inline(always)]
    fn splat(x: f64) -> Self {
        avx!(F64x8([_mm256_set1_pd(x); 2]))
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        let ([a0, a1], [b0, b1]) = (self.0, other.0);
        avx!(F64x8([_mm256_min_pd(a0, b0), _mm256_min_pd(a1, b1)]))
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        let ([a0, a1], [b0, b1]) = (self.0, other.0);
        avx!(F64x8([_mm256_max_pd(a0, b0), _mm256_max_pd(a1, b1)]))
    }
    #[inline(always)]
    fn lt(self, other: Self) -> M64x8 {
        let ([a0, a1], [b0, b1]) = (self.0, other.0);
        avx!(M64x8([
            _mm256_cmp_pd::<_CMP_LT_OQ>(a0, b0),
            _mm256_cmp_pd::<_CMP_LT_OQ>(a1, b1),
        ]))
    }
    #[inline(always)]
    fn select(mask: M64x8, a: Self, b: Self) -> Self {
        let ([m0, m1], [a0, a1], [b0, b1]) = (mask.0, a.0, b.0);
        avx!(F64x8([
            _mm256_blendv_pd(b0, a0, m0),
            _mm256_blendv_pd(b1, a1, m1)
        ]))
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        let ([x0, x1], [a0, a1], [b0, b1]) = (self.0, a.0, b.0);
        avx!(F64x8([
            _mm256_fmadd_pd(x0, a0, b0),
            _mm256_fmadd_pd(x1, a1, b1)
        ]))
    }
    #[inline(always)]
    fn neg_mul_add(self, a: Self, b: Self) -> Self {
        let ([x0, x1], [a0, a1], [b0, b1]) = (self.0, a.0, b.0);
        avx!(F64x8([
            _mm256_fnmadd_pd(x0, a0, b0),
            _mm256_fnmadd_pd(x1, a1, b1)
        ]))
    }
    #[inline(always)]
    fn narrow(self) -> F32x8 {
        let [a0, a1] = self.0;
        avx!(F32x8(_mm256_set_m128(
            _mm256_cvtpd_ps(a1),
            _mm256_cvtpd_ps(a0)
        )))
    }
    #[inline(always)]
    fn recip_sqrt_estimate(self) -> Self {
        let [a0, a1] = self.0;
        avx!({
            let magic = _mm256_set1_epi64x(RECIP_SQRT_MAGIC as i64);
            let (b0, b1) = (_mm256_castpd_si256(a0), _mm256_castpd_si256(a1));
            F64x8([
                _mm256_castsi256_pd(_mm256_sub_epi64(magic, _mm256_srli_epi64::<1>(b0))),
                _mm256_castsi256_pd(_mm256_sub_epi64(magic, _mm256_srli_epi64::<1>(b1))),
            ])
        })
    }
}

impl Memory for F32x8 {
    const LANES: usize = 8;

    #[inline(always)]
    fn load(src: &[f32]) -> Self {
        let src = &src[..8];
        F32x8(avx!(_mm256_loadu_ps(src.as_ptr())))
    }
    #[inline(always)]
    fn store(self, dst: &mut [f32]) {
        let dst = &mut dst[..8];
        avx!(_mm256_storeu_ps(dst.as_mut_ptr(), self.0));
    }
    #[inline(always)]
    fn load_aos(src: &[Vec3]) -> V3<Self> {
        let src = &src[..8];
        let [x, y, z] = avx!(load_aos8(src.as_ptr().cast()));
        V3::new(F32x8(x), F32x8(y), F32x8(z))
    }
    #[inline(always)]
    fn store_aos(value: V3<Self>, dst: &mut [Vec3]) {
        let dst = &mut dst[..8];
        avx!(store_aos8(
            [value.x.0, value.y.0, value.z.0],
            dst.as_mut_ptr().cast()
        ));
    }
    #[inline(always)]
    unsafe fn load_rows(row: impl FnMut(usize) -> *const Vec3) -> V3<Self> {
        // SAFETY: the caller's.
        let [x, y, z] = avx!(load_rows8(row));
        V3::new(F32x8(x), F32x8(y), F32x8(z))
    }
    #[inline(always)]
    fn from_fn(get: impl FnMut(usize) -> f32) -> Self {
        F32x8(avx!(from_fn8(get)))
    }
    #[inline(always)]
    fn bits(mask: M32x8) -> u32 {
        avx!(_mm256_movemask_ps(mask.0)) as u32
    }
}

/// The register whose lane `k` is `get(k)`, each value going straight into its lane: the
/// arguments of `_mm256_setr_ps` are evaluated in order (`array::from_fn` would be a call).
///
/// # Safety
/// AVX is supported.
#[inline(always)]
pub(crate) unsafe fn from_fn8(mut get: impl FnMut(usize) -> f32) -> __m256 {
    unsafe {
        _mm256_setr_ps(
            get(0),
            get(1),
            get(2),
            get(3),
            get(4),
            get(5),
            get(6),
            get(7),
        )
    }
}

/// `x`, `y` and `z` of the 8 three-float vectors at `p`, with six 128-bit loads and five
/// shuffles (Intel, "3D Vector Normalization Using 256-Bit Intel AVX", 2011): the loads put
/// `[x0 y0 z0 x1 | x4 y4 z4 x5]`, `[y1 z1 x2 y2 | y5 z5 x6 y6]`, `[z2 x3 y3 z3 | z6 x7 y7 z7]` in
/// three registers, and each 128-bit half is then transposed alike.
///
/// # Safety
/// AVX is supported; `p` points to 24 readable floats.
#[inline(always)]
pub(crate) unsafe fn load_aos8(p: *const f32) -> [__m256; 3] {
    unsafe {
        let m03 = _mm256_set_m128(_mm_loadu_ps(p.add(12)), _mm_loadu_ps(p));
        let m14 = _mm256_set_m128(_mm_loadu_ps(p.add(16)), _mm_loadu_ps(p.add(4)));
        let m25 = _mm256_set_m128(_mm_loadu_ps(p.add(20)), _mm_loadu_ps(p.add(8)));
        // [x2 y2 x3 y3] and [y0 z0 y1 z1] in each half.
        let xy = _mm256_shuffle_ps::<0b10_01_11_10>(m14, m25);
        let yz = _mm256_shuffle_ps::<0b01_00_10_01>(m03, m14);
        [
            _mm256_shuffle_ps::<0b10_00_11_00>(m03, xy),
            _mm256_shuffle_ps::<0b11_01_10_00>(yz, xy),
            _mm256_shuffle_ps::<0b11_00_11_01>(yz, m25),
        ]
    }
}

/// `x`, `y` and `z` of the 8 three-float vectors at `row(0)`, …, `row(7)`, with eight 16-byte
/// loads and eleven shuffles (the insertion of one float per lane takes 24): rows `k` and
/// `k + 4` share a register, and each 128-bit half is transposed alike.
///
/// # Safety
/// AVX is supported; `row` is called for `k < 8` only, and each address it returns is that of
/// 16 readable bytes.
#[inline(always)]
pub(crate) unsafe fn load_rows8(mut row: impl FnMut(usize) -> *const Vec3) -> [__m256; 3] {
    unsafe {
        let mut load = |k: usize| _mm_loadu_ps(row(k).cast());
        let (r0, r1, r2, r3) = (load(0), load(1), load(2), load(3));
        let (a0, a1, a2, a3) = (
            _mm256_set_m128(load(4), r0),
            _mm256_set_m128(load(5), r1),
            _mm256_set_m128(load(6), r2),
            _mm256_set_m128(load(7), r3),
        );
        // [x0 x1 y0 y1], [x2 x3 y2 y3], [z0 z1 _ _], [z2 z3 _ _] in each half.
        let (xy01, xy23) = (_mm256_unpacklo_ps(a0, a1), _mm256_unpacklo_ps(a2, a3));
        let (z01, z23) = (_mm256_unpackhi_ps(a0, a1), _mm256_unpackhi_ps(a2, a3));
        [
            _mm256_shuffle_ps::<0b01_00_01_00>(xy01, xy23),
            _mm256_shuffle_ps::<0b11_10_11_10>(xy01, xy23),
            _mm256_shuffle_ps::<0b01_00_01_00>(z01, z23),
        ]
    }
}

/// The inverse of [`load_aos8`]: writes 8 three-float vectors to `p`.
///
/// # Safety
/// AVX is supported; `p` points to 24 writable floats.
#[inline(always)]
pub(crate) unsafe fn store_aos8([x, y, z]: [__m256; 3], p: *mut f32) {
    unsafe {
        // [x0 x2 y0 y2], [y1 y3 z1 z3], [z0 z2 x1 x3] in each half.
        let xy = _mm256_shuffle_ps::<0b10_00_10_00>(x, y);
        let yz = _mm256_shuffle_ps::<0b11_01_11_01>(y, z);
        let zx = _mm256_shuffle_ps::<0b11_01_10_00>(z, x);
        let m03 = _mm256_shuffle_ps::<0b10_00_10_00>(xy, zx);
        let m14 = _mm256_shuffle_ps::<0b11_01_10_00>(yz, xy);
        let m25 = _mm256_shuffle_ps::<0b11_01_11_01>(zx, yz);
        _mm_storeu_ps(p, _mm256_castps256_ps128(m03));
        _mm_storeu_ps(p.add(4), _mm256_castps256_ps128(m14));
        _mm_storeu_ps(p.add(8), _mm256_castps256_ps128(m25));
        _mm_storeu_ps(p.add(12), _mm256_extractf128_ps::<1>(m03));
        _mm_storeu_ps(p.add(16), _mm256_extractf128_ps::<1>(m14));
        _mm_storeu_ps(p.add(20), _mm256_extractf128_ps::<1>(m25));
    }
}

impl Records for F32x8 {
    #[inline(always)]
    fn store_records([a, b, c, d, e, f, g, h]: [Self; 8], dst: &mut [[f32; 8]]) {
        let dst = &mut dst[..8];
        let words = [a.0, b.0, c.0, d.0, e.0, f.0, g.0, h.0];
        avx!(store_records8(words, dst.as_mut_ptr().cast()));
    }
}

/// Writes lane `k` of the eight `words` as the eight floats from `p + 8k`, `k` in `0..8`: the
/// 8 × 8 transpose of the words.
///
/// # Safety
/// AVX is supported; `p` points to 64 writable floats.
#[inline(always)]
unsafe fn store_records8([w0, w1, w2, w3, w4, w5, w6, w7]: [__m256; 8], p: *mut f32) {
    unsafe {
        // Pairs of words: [a0 b0 a1 b1], [a2 b2 a3 b3] in each half (lanes 0-3, 4-7).
        let (t0, t1) = (_mm256_unpacklo_ps(w0, w1), _mm256_unpackhi_ps(w0, w1));
        let (t2, t3) = (_mm256_unpacklo_ps(w2, w3), _mm256_unpackhi_ps(w2, w3));
        let (t4, t5) = (_mm256_unpacklo_ps(w4, w5), _mm256_unpackhi_ps(w4, w5));
        let (t6, t7) = (_mm256_unpacklo_ps(w6, w7), _mm256_unpackhi_ps(w6, w7));
        // Words 0-3 (s0-s3) and 4-7 (s4-s7) of lanes k and k + 4, in each half.
        let s = [
            _mm256_shuffle_ps::<0b01_00_01_00>(t0, t2),
            _mm256_shuffle_ps::<0b11_10_11_10>(t0, t2),
            _mm256_shuffle_ps::<0b01_00_01_00>(t1, t3),
            _mm256_shuffle_ps::<0b11_10_11_10>(t1, t3),
            _mm256_shuffle_ps::<0b01_00_01_00>(t4, t6),
            _mm256_shuffle_ps::<0b11_10_11_10>(t4, t6),
            _mm256_shuffle_ps::<0b01_00_01_00>(t5, t7),
            _mm256_shuffle_ps::<0b11_10_11_10>(t5, t7),
        ];
        for k in 0..4 {
            let (low, high) = (s[k], s[k + 4]);
            _mm256_storeu_ps(p.add(8 * k), _mm256_permute2f128_ps::<0x20>(low, high));
            _mm256_storeu_ps(
                p.add(8 * (k + 4)),
                _mm256_permute2f128_ps::<0x31>(low, high),
            );
        }
    }
}
