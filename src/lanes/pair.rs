//! Two vectors of lanes as one: [`Pair`] applies every operation to both halves, so that a
//! kernel over `Pair<F32x8>` interleaves two independent 8-lane computations instruction by
//! instruction. The model's dependency chains are long (four reciprocal square roots, `exp`,
//! divisions one after the other); two chains side by side keep the processor's pipelines busy
//! where one would wait on its own latency.

use super::{Lanes, Memory, V3, WideLanes};
use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// Two vectors of lanes: lanes `0..N` in the first, `N..2N` in the second.
#[derive(Clone, Copy, Debug)]
pub struct Pair<T>(pub T, pub T);

/// Implements a binary operator half by half, with a right-hand side of the same type or a
/// scalar of type `$scalar`.
macro_rules! binary {
    ($trait:ident, $method:ident) => {
        impl<T: $trait<Output = T>> $trait for Pair<T> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: Self) -> Self {
                Pair(self.0.$method(o.0), self.1.$method(o.1))
            }
        }
        impl<T: $trait<f32, Output = T>> $trait<f32> for Pair<T> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: f32) -> Self {
                Pair(self.0.$method(o), self.1.$method(o))
            }
        }
        impl<T: $trait<f64, Output = T>> $trait<f64> for Pair<T> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: f64) -> Self {
                Pair(self.0.$method(o), self.1.$method(o))
            }
        }
    };
}

binary!(Add, add);
binary!(Sub, sub);
binary!(Mul, mul);

impl<T: Div<Output = T>> Div for Pair<T> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        Pair(self.0 / o.0, self.1 / o.1)
    }
}

impl<T: Neg<Output = T>> Neg for Pair<T> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Pair(-self.0, -self.1)
    }
}

impl<T: BitAnd<Output = T>> BitAnd for Pair<T> {
    type Output = Self;
    #[inline(always)]
    fn bitand(self, o: Self) -> Self {
        Pair(self.0 & o.0, self.1 & o.1)
    }
}

impl<T: BitOr<Output = T>> BitOr for Pair<T> {
    type Output = Self;
    #[inline(always)]
    fn bitor(self, o: Self) -> Self {
        Pair(self.0 | o.0, self.1 | o.1)
    }
}

impl<T: Not<Output = T>> Not for Pair<T> {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        Pair(!self.0, !self.1)
    }
}

impl<R: Lanes> Lanes for Pair<R> {
    type Mask = Pair<R::Mask>;
    type Wide = Pair<R::Wide>;

    #[inline(always)]
    fn splat(x: f32) -> Self {
        Pair(R::splat(x), R::splat(x))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Pair(self.0.sqrt(), self.1.sqrt())
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        Pair(self.0.min(o.0), self.1.min(o.1))
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        Pair(self.0.max(o.0), self.1.max(o.1))
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        Pair(self.0.mul_add(a.0, b.0), self.1.mul_add(a.1, b.1))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Pair(self.0.abs(), self.1.abs())
    }
    #[inline(always)]
    fn lt(self, o: Self) -> Self::Mask {
        Pair(self.0.lt(o.0), self.1.lt(o.1))
    }
    #[inline(always)]
    fn le(self, o: Self) -> Self::Mask {
        Pair(self.0.le(o.0), self.1.le(o.1))
    }
    #[inline(always)]
    fn eq(self, o: Self) -> Self::Mask {
        Pair(self.0.eq(o.0), self.1.eq(o.1))
    }
    #[inline(always)]
    fn select(mask: Self::Mask, a: Self, b: Self) -> Self {
        Pair(R::select(mask.0, a.0, b.0), R::select(mask.1, a.1, b.1))
    }
    #[inline(always)]
    fn widen(self) -> Self::Wide {
        Pair(self.0.widen(), self.1.widen())
    }
    #[inline(always)]
    fn exp2i(self) -> Self {
        Pair(self.0.exp2i(), self.1.exp2i())
    }
    #[inline(always)]
    fn trunc(self) -> Self {
        Pair(self.0.trunc(), self.1.trunc())
    }
    #[inline(always)]
    fn gather(table: &[f32], x: Self) -> Self {
        Pair(R::gather(table, x.0), R::gather(table, x.1))
    }
    #[inline(always)]
    fn gather_pair(table: &[f32], x: Self) -> (Self, Self) {
        let ((a0, b0), (a1, b1)) = (R::gather_pair(table, x.0), R::gather_pair(table, x.1));
        (Pair(a0, a1), Pair(b0, b1))
    }
    #[inline(always)]
    fn gather_eight(table: &[f32], x: Self) -> [Self; 8] {
        let (low, high) = (R::gather_eight(table, x.0), R::gather_eight(table, x.1));
        // (No closure or `array::map`: they may compile to calls, out of the kernels'
        // instruction sets.)
        [
            Pair(low[0], high[0]),
            Pair(low[1], high[1]),
            Pair(low[2], high[2]),
            Pair(low[3], high[3]),
            Pair(low[4], high[4]),
            Pair(low[5], high[5]),
            Pair(low[6], high[6]),
            Pair(low[7], high[7]),
        ]
    }
    #[inline(always)]
    fn frexp(self) -> (Self, Self) {
        let ((e0, s0), (e1, s1)) = (self.0.frexp(), self.1.frexp());
        (Pair(e0, e1), Pair(s0, s1))
    }
}

impl<W: WideLanes> WideLanes for Pair<W> {
    type Mask = Pair<W::Mask>;
    type Narrow = Pair<W::Narrow>;

    #[inline(always)]
    fn splat(x: f64) -> Self {
        Pair(W::splat(x), W::splat(x))
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        Pair(self.0.min(o.0), self.1.min(o.1))
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        Pair(self.0.max(o.0), self.1.max(o.1))
    }
    #[inline(always)]
    fn lt(self, o: Self) -> Self::Mask {
        Pair(self.0.lt(o.0), self.1.lt(o.1))
    }
    #[inline(always)]
    fn select(mask: Self::Mask, a: Self, b: Self) -> Self {
        Pair(W::select(mask.0, a.0, b.0), W::select(mask.1, a.1, b.1))
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        Pair(self.0.mul_add(a.0, b.0), self.1.mul_add(a.1, b.1))
    }
    #[inline(always)]
    fn neg_mul_add(self, a: Self, b: Self) -> Self {
        Pair(self.0.neg_mul_add(a.0, b.0), self.1.neg_mul_add(a.1, b.1))
    }
    #[inline(always)]
    fn narrow(self) -> Self::Narrow {
        Pair(self.0.narrow(), self.1.narrow())
    }
    #[inline(always)]
    fn recip_sqrt_estimate(self) -> Self {
        Pair(self.0.recip_sqrt_estimate(), self.1.recip_sqrt_estimate())
    }
    #[inline(always)]
    fn recip_sqrt(self) -> Self {
        Pair(self.0.recip_sqrt(), self.1.recip_sqrt())
    }
}

impl<R: Memory> Memory for Pair<R> {
    const LANES: usize = 2 * R::LANES;

    #[inline(always)]
    fn load(src: &[f32]) -> Self {
        Pair(R::load(src), R::load(&src[R::LANES..]))
    }
    #[inline(always)]
    fn store(self, dst: &mut [f32]) {
        self.0.store(dst);
        self.1.store(&mut dst[R::LANES..]);
    }
    #[inline(always)]
    fn load_aos(src: &[glam::Vec3]) -> V3<Self> {
        let (a, b) = (R::load_aos(src), R::load_aos(&src[R::LANES..]));
        V3::new(Pair(a.x, b.x), Pair(a.y, b.y), Pair(a.z, b.z))
    }
    #[inline(always)]
    fn store_aos(value: V3<Self>, dst: &mut [glam::Vec3]) {
        R::store_aos(V3::new(value.x.0, value.y.0, value.z.0), dst);
        R::store_aos(
            V3::new(value.x.1, value.y.1, value.z.1),
            &mut dst[R::LANES..],
        );
    }
    #[inline(always)]
    fn from_fn(mut get: impl FnMut(usize) -> f32) -> Self {
        Pair(R::from_fn(&mut get), R::from_fn(|k| get(R::LANES + k)))
    }
    #[inline(always)]
    fn bits(mask: Self::Mask) -> u32 {
        R::bits(mask.0) | (R::bits(mask.1) << R::LANES)
    }
}
