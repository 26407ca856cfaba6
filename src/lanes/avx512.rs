//! Sixteen lanes of AVX-512 (F, VL, DQ, BW): [`F32x16`] and its `f64` companion [`F64x16`] (two
//! registers), with masks in mask registers (`u16`, bit `k` for lane `k`).
//!
//! The same operations as [`super::avx2`], one or a few intrinsics each, `#[inline(always)]`.
//! Loads and stores of three-float vectors go through the AVX2 shuffles of each half; pairs and
//! runs of eight of a table's neighbours are read by loads and a transpose, not gathers.

use super::avx2::{from_fn8, load_aos8, store_aos8};
use super::scalar::RECIP_SQRT_MAGIC;
use super::{Lanes, Memory, V3, WideLanes};
use glam::Vec3;
use std::arch::x86_64::*;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Sixteen `f32` lanes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct F32x16(__m512);

/// Sixteen `f64` lanes in two registers: lanes 0–7, then 8–15.
#[derive(Clone, Copy, Debug)]
pub(crate) struct F64x16([__m512d; 2]);

/// Runs intrinsics. SAFETY (every use): values of these types exist only in kernels that run
/// after `Isa::Avx512.is_supported()` (see the module documentation of `crate::lanes`).
macro_rules! avx512 {
    ($e:expr) => {
        unsafe { $e }
    };
}

/// Implements a binary operator lane by lane with one intrinsic per register.
macro_rules! binary {
    ($trait:ident, $method:ident, $f32:ident, $f64:ident) => {
        impl $trait for F32x16 {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: Self) -> Self {
                F32x16(avx512!($f32(self.0, o.0)))
            }
        }
        impl $trait<f32> for F32x16 {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: f32) -> Self {
                self.$method(<F32x16 as Lanes>::splat(o))
            }
        }
        impl $trait for F64x16 {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: Self) -> Self {
                let ([a0, a1], [b0, b1]) = (self.0, o.0);
                F64x16(avx512!([$f64(a0, b0), $f64(a1, b1)]))
            }
        }
        impl $trait<f64> for F64x16 {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: f64) -> Self {
                self.$method(<F64x16 as WideLanes>::splat(o))
            }
        }
    };
}

binary!(Add, add, _mm512_add_ps, _mm512_add_pd);
binary!(Sub, sub, _mm512_sub_ps, _mm512_sub_pd);
binary!(Mul, mul, _mm512_mul_ps, _mm512_mul_pd);

impl Div for F32x16 {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        F32x16(avx512!(_mm512_div_ps(self.0, o.0)))
    }
}

impl Neg for F32x16 {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        F32x16(avx512!(_mm512_xor_ps(self.0, _mm512_set1_ps(-0.0))))
    }
}

impl Neg for F64x16 {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        let [a0, a1] = self.0;
        avx512!({
            let sign = _mm512_set1_pd(-0.0);
            F64x16([_mm512_xor_pd(a0, sign), _mm512_xor_pd(a1, sign)])
        })
    }
}

impl Lanes for F32x16 {
    type Mask = u16;
    type Wide = F64x16;

    #[inline(always)]
    fn splat(x: f32) -> Self {
        F32x16(avx512!(_mm512_set1_ps(x)))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        F32x16(avx512!(_mm512_sqrt_ps(self.0)))
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        F32x16(avx512!(_mm512_min_ps(self.0, other.0)))
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        F32x16(avx512!(_mm512_max_ps(self.0, other.0)))
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        F32x16(avx512!(_mm512_fmadd_ps(self.0, a.0, b.0)))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        F32x16(avx512!(_mm512_abs_ps(self.0)))
    }
    #[inline(always)]
    fn lt(self, other: Self) -> u16 {
        avx512!(_mm512_cmp_ps_mask::<_CMP_LT_OQ>(self.0, other.0))
    }
    #[inline(always)]
    fn le(self, other: Self) -> u16 {
        avx512!(_mm512_cmp_ps_mask::<_CMP_LE_OQ>(self.0, other.0))
    }
    #[inline(always)]
    fn eq(self, other: Self) -> u16 {
        avx512!(_mm512_cmp_ps_mask::<_CMP_EQ_OQ>(self.0, other.0))
    }
    #[inline(always)]
    fn select(mask: u16, a: Self, b: Self) -> Self {
        // The blend takes its second operand where the mask is set.
        F32x16(avx512!(_mm512_mask_blend_ps(mask, b.0, a.0)))
    }
    #[inline(always)]
    fn widen(self) -> F64x16 {
        avx512!(F64x16([
            _mm512_cvtps_pd(_mm512_castps512_ps256(self.0)),
            _mm512_cvtps_pd(_mm512_extractf32x8_ps::<1>(self.0)),
        ]))
    }
    #[inline(always)]
    fn exp2i(self) -> Self {
        avx512!({
            let biased = _mm512_add_epi32(_mm512_cvtps_epi32(self.0), _mm512_set1_epi32(127));
            F32x16(_mm512_castsi512_ps(_mm512_slli_epi32::<23>(biased)))
        })
    }
    #[inline(always)]
    fn frexp(self) -> (Self, Self) {
        avx512!({
            let bits = _mm512_castps_si512(self.0);
            let biased = _mm512_and_si512(_mm512_srli_epi32::<23>(bits), _mm512_set1_epi32(0xff));
            let e = _mm512_cvtepi32_ps(_mm512_sub_epi32(biased, _mm512_set1_epi32(127)));
            let s = _mm512_or_si512(
                _mm512_and_si512(bits, _mm512_set1_epi32(0x007f_ffff)),
                _mm512_set1_epi32(0x3f80_0000),
            );
            (F32x16(e), F32x16(_mm512_castsi512_ps(s)))
        })
    }
    #[inline(always)]
    fn trunc(self) -> Self {
        F32x16(avx512!(_mm512_cvtepi32_ps(_mm512_cvttps_epi32(self.0))))
    }
    #[inline(always)]
    fn gather(table: &[f32], x: Self) -> Self {
        assert!(!table.is_empty() && table.len() <= 1 << 24);
        let x = x.clamp(0.0, (table.len() - 1) as f32);
        // SAFETY: every index is a whole number in [0, table.len() − 1] (max gives 0 for NaN),
        // exact in f32 below 2²⁴, so every lane reads inside `table`.
        F32x16(avx512!(_mm512_i32gather_ps::<4>(
            _mm512_cvttps_epi32(x.0),
            table.as_ptr().cast()
        )))
    }
    #[inline(always)]
    fn gather_eight(table: &[f32], x: Self) -> [Self; 8] {
        assert!(table.len() >= 8 && table.len() <= 1 << 24);
        let index = indices(x, table.len() - 8);
        // SAFETY: every index is in [0, table.len() − 8], so each lane's 32 bytes are eight
        // elements of `table` (loads of 32 bytes need no alignment). Sixteen loads, not eight
        // gathers: AMD's Zen runs gathers as microcode, as for AVX2 (`F32x8::gather_pair`).
        avx512!({
            let base = table.as_ptr();
            // (No closure: it may compile to a call, out of the kernel's instruction set.)
            // Lane k's eight in the low half, lane k + 8's in the high half.
            macro_rules! lanes {
                ($k:expr) => {
                    _mm512_insertf32x8::<1>(
                        _mm512_castps256_ps512(_mm256_loadu_ps(base.add(index[$k] as usize))),
                        _mm256_loadu_ps(base.add(index[$k + 8] as usize)),
                    )
                };
            }
            let (r0, r1, r2, r3) = (lanes!(0), lanes!(1), lanes!(2), lanes!(3));
            let (r4, r5, r6, r7) = (lanes!(4), lanes!(5), lanes!(6), lanes!(7));
            // `F32x8::gather_eight`'s transpose in each half: element e of lanes 0–3 in block
            // 0 of u_e and of lanes 8–11 in block 2 (e + 4 in blocks 1 and 3), of lanes 4–7
            // and 12–15 in u_{e+4} …
            let (t0, t1) = (_mm512_unpacklo_ps(r0, r1), _mm512_unpackhi_ps(r0, r1));
            let (t2, t3) = (_mm512_unpacklo_ps(r2, r3), _mm512_unpackhi_ps(r2, r3));
            let (t4, t5) = (_mm512_unpacklo_ps(r4, r5), _mm512_unpackhi_ps(r4, r5));
            let (t6, t7) = (_mm512_unpacklo_ps(r6, r7), _mm512_unpackhi_ps(r6, r7));
            // (The low and the high pairs of each block of a and b.)
            macro_rules! halves {
                ($a:expr, $b:expr) => {
                    (
                        _mm512_shuffle_ps::<0b01_00_01_00>($a, $b),
                        _mm512_shuffle_ps::<0b11_10_11_10>($a, $b),
                    )
                };
            }
            let ((u0, u1), (u2, u3)) = (halves!(t0, t2), halves!(t1, t3));
            let ((u4, u5), (u6, u7)) = (halves!(t4, t6), halves!(t5, t7));
            // … and the blocks of each element in lane order: 0–3, 4–7, 8–11, 12–15.
            let low = _mm512_set_epi32(27, 26, 25, 24, 11, 10, 9, 8, 19, 18, 17, 16, 3, 2, 1, 0);
            let high = _mm512_set_epi32(31, 30, 29, 28, 15, 14, 13, 12, 23, 22, 21, 20, 7, 6, 5, 4);
            [
                F32x16(_mm512_permutex2var_ps(u0, low, u4)),
                F32x16(_mm512_permutex2var_ps(u1, low, u5)),
                F32x16(_mm512_permutex2var_ps(u2, low, u6)),
                F32x16(_mm512_permutex2var_ps(u3, low, u7)),
                F32x16(_mm512_permutex2var_ps(u0, high, u4)),
                F32x16(_mm512_permutex2var_ps(u1, high, u5)),
                F32x16(_mm512_permutex2var_ps(u2, high, u6)),
                F32x16(_mm512_permutex2var_ps(u3, high, u7)),
            ]
        })
    }
    #[inline(always)]
    fn gather_pair(table: &[f32], x: Self) -> (Self, Self) {
        assert!(table.len() >= 2 && table.len() <= 1 << 24);
        let index = indices(x, table.len() - 2);
        // SAFETY: every index is in [0, table.len() − 2], so each lane's 8 bytes are two
        // elements of `table` (loads of 8 bytes need no alignment). Sixteen loads of a pair
        // each, not two gathers (`F32x8::gather_pair`).
        avx512!({
            let base = table.as_ptr();
            macro_rules! two {
                ($j:expr) => {
                    _mm_loadh_pd(
                        _mm_load_sd(base.add(index[$j] as usize).cast()),
                        base.add(index[$j + 1] as usize).cast(),
                    )
                };
            }
            // Lanes 2b and 2b + 1 in block b: (a0 b0 a1 b1 | a2 b2 a3 b3 | …), lanes 0–7 and
            // 8–15.
            macro_rules! eight {
                ($j:expr) => {
                    _mm512_castpd_ps(_mm512_insertf64x2::<3>(
                        _mm512_insertf64x2::<2>(
                            _mm512_insertf64x2::<1>(_mm512_castpd128_pd512(two!($j)), two!($j + 2)),
                            two!($j + 4),
                        ),
                        two!($j + 6),
                    ))
                };
            }
            let (low, high) = (eight!(0), eight!(8));
            // Block b: (a_2b a_2b+1 a_2b+8 a_2b+9); its 64-bit halves then in lane order.
            let a = _mm512_castps_pd(_mm512_shuffle_ps::<0b10_00_10_00>(low, high));
            let b = _mm512_castps_pd(_mm512_shuffle_ps::<0b11_01_11_01>(low, high));
            let order = _mm512_set_epi64(7, 5, 3, 1, 6, 4, 2, 0);
            (
                F32x16(_mm512_castpd_ps(_mm512_permutexvar_pd(order, a))),
                F32x16(_mm512_castpd_ps(_mm512_permutexvar_pd(order, b))),
            )
        })
    }
}

/// The lanes of `x` as indices, whole numbers limited to `[0, last]` (NaN to 0: `max`), exact
/// in `f32` for `last < 2²⁴`: what the loads of a gather use.
#[inline(always)]
fn indices(x: F32x16, last: usize) -> [i32; 16] {
    let mut index = [0i32; 16];
    let x = x.clamp(0.0, last as f32);
    // SAFETY: `index` is 64 bytes, what the unaligned store writes.
    avx512!(_mm512_storeu_si512(
        index.as_mut_ptr().cast(),
        _mm512_cvttps_epi32(x.0)
    ));
    index
}

impl WideLanes for F64x16 {
    type Mask = u16;
    type Narrow = F32x16;

    #[inline(always)]
    fn splat(x: f64) -> Self {
        avx512!(F64x16([_mm512_set1_pd(x); 2]))
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        let ([a0, a1], [b0, b1]) = (self.0, other.0);
        avx512!(F64x16([_mm512_min_pd(a0, b0), _mm512_min_pd(a1, b1)]))
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        let ([a0, a1], [b0, b1]) = (self.0, other.0);
        avx512!(F64x16([_mm512_max_pd(a0, b0), _mm512_max_pd(a1, b1)]))
    }
    #[inline(always)]
    fn lt(self, other: Self) -> u16 {
        let ([a0, a1], [b0, b1]) = (self.0, other.0);
        let (lo, hi) = avx512!((
            _mm512_cmp_pd_mask::<_CMP_LT_OQ>(a0, b0),
            _mm512_cmp_pd_mask::<_CMP_LT_OQ>(a1, b1),
        ));
        u16::from(lo) | (u16::from(hi) << 8)
    }
    #[inline(always)]
    fn select(mask: u16, a: Self, b: Self) -> Self {
        let ([a0, a1], [b0, b1]) = (a.0, b.0);
        let (lo, hi) = (mask as u8, (mask >> 8) as u8);
        avx512!(F64x16([
            _mm512_mask_blend_pd(lo, b0, a0),
            _mm512_mask_blend_pd(hi, b1, a1),
        ]))
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        let ([x0, x1], [a0, a1], [b0, b1]) = (self.0, a.0, b.0);
        avx512!(F64x16([
            _mm512_fmadd_pd(x0, a0, b0),
            _mm512_fmadd_pd(x1, a1, b1)
        ]))
    }
    #[inline(always)]
    fn neg_mul_add(self, a: Self, b: Self) -> Self {
        let ([x0, x1], [a0, a1], [b0, b1]) = (self.0, a.0, b.0);
        avx512!(F64x16([
            _mm512_fnmadd_pd(x0, a0, b0),
            _mm512_fnmadd_pd(x1, a1, b1)
        ]))
    }
    #[inline(always)]
    fn narrow(self) -> F32x16 {
        let [a0, a1] = self.0;
        avx512!(F32x16(_mm512_insertf32x8::<1>(
            _mm512_castps256_ps512(_mm512_cvtpd_ps(a0)),
            _mm512_cvtpd_ps(a1),
        )))
    }
    #[inline(always)]
    fn recip_sqrt_estimate(self) -> Self {
        let [a0, a1] = self.0;
        avx512!({
            let magic = _mm512_set1_epi64(RECIP_SQRT_MAGIC as i64);
            let (b0, b1) = (_mm512_castpd_si512(a0), _mm512_castpd_si512(a1));
            F64x16([
                _mm512_castsi512_pd(_mm512_sub_epi64(magic, _mm512_srli_epi64::<1>(b0))),
                _mm512_castsi512_pd(_mm512_sub_epi64(magic, _mm512_srli_epi64::<1>(b1))),
            ])
        })
    }
}

impl Memory for F32x16 {
    const LANES: usize = 16;

    #[inline(always)]
    fn load(src: &[f32]) -> Self {
        let src = &src[..16];
        F32x16(avx512!(_mm512_loadu_ps(src.as_ptr())))
    }
    #[inline(always)]
    fn store(self, dst: &mut [f32]) {
        let dst = &mut dst[..16];
        avx512!(_mm512_storeu_ps(dst.as_mut_ptr(), self.0));
    }
    #[inline(always)]
    fn load_aos(src: &[Vec3]) -> V3<Self> {
        let src = &src[..16];
        let p: *const f32 = src.as_ptr().cast();
        avx512!({
            let ([x0, y0, z0], [x1, y1, z1]) = (load_aos8(p), load_aos8(p.add(24)));
            V3::new(
                F32x16(_mm512_insertf32x8::<1>(_mm512_castps256_ps512(x0), x1)),
                F32x16(_mm512_insertf32x8::<1>(_mm512_castps256_ps512(y0), y1)),
                F32x16(_mm512_insertf32x8::<1>(_mm512_castps256_ps512(z0), z1)),
            )
        })
    }
    #[inline(always)]
    fn store_aos(value: V3<Self>, dst: &mut [Vec3]) {
        let dst = &mut dst[..16];
        let p: *mut f32 = dst.as_mut_ptr().cast();
        let [x, y, z] = [value.x.0, value.y.0, value.z.0];
        avx512!({
            let low = [
                _mm512_castps512_ps256(x),
                _mm512_castps512_ps256(y),
                _mm512_castps512_ps256(z),
            ];
            let high = [
                _mm512_extractf32x8_ps::<1>(x),
                _mm512_extractf32x8_ps::<1>(y),
                _mm512_extractf32x8_ps::<1>(z),
            ];
            store_aos8(low, p);
            store_aos8(high, p.add(24));
        });
    }
    #[inline(always)]
    fn from_fn(mut get: impl FnMut(usize) -> f32) -> Self {
        avx512!({
            let low = from_fn8(&mut get);
            let high = from_fn8(|k| get(8 + k));
            F32x16(_mm512_insertf32x8::<1>(_mm512_castps256_ps512(low), high))
        })
    }
    #[inline(always)]
    fn bits(mask: u16) -> u32 {
        u32::from(mask)
    }
}
