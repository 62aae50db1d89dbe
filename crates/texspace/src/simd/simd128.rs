//! Four `f32` lanes on WebAssembly SIMD128 (`core::arch::wasm32`, when the
//! build enables `simd128`): the lane type for the generic drivers of
//! [`super::tile`]. `f32x4.add`, `sub`, `mul`, `div` and `sqrt` are
//! correctly rounded like the scalar `f32` instructions, and there is no
//! fused multiply-add (relaxed SIMD is not used), so the lanes give the
//! scalar kernel's results bit for bit. (NaN payloads may differ between
//! engines, but no NaN reaches the output: such lanes take the fallback.)

use super::tile::{frames_tiles, lights_tiles, Lanes};
use crate::frame::{FrameOptions, LightStrategy, Status};
use crate::scalar::{Mask, Scalar};
use crate::view::{BatchError, MeshView, Summary};
use core::arch::wasm32::*;
use core::ops::{Add, BitAnd, BitOr, Div, Mul, Not, Sub};

/// Four `f32` lanes.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(super) struct F32x4(v128);

/// Four lane masks (all-ones or all-zeros per lane).
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(super) struct M32x4(v128);

macro_rules! binop {
    ($tr:ident, $f:ident, $t:ident, $intr:ident) => {
        impl $tr for $t {
            type Output = $t;
            #[inline(always)]
            fn $f(self, o: $t) -> $t {
                $t($intr(self.0, o.0))
            }
        }
    };
}
binop!(Add, add, F32x4, f32x4_add);
binop!(Sub, sub, F32x4, f32x4_sub);
binop!(Mul, mul, F32x4, f32x4_mul);
binop!(Div, div, F32x4, f32x4_div);
binop!(BitAnd, bitand, M32x4, v128_and);
binop!(BitOr, bitor, M32x4, v128_or);

impl Not for M32x4 {
    type Output = M32x4;
    #[inline(always)]
    fn not(self) -> M32x4 {
        M32x4(v128_not(self.0))
    }
}

impl Mask for M32x4 {
    #[inline(always)]
    fn any(self) -> bool {
        v128_any_true(self.0)
    }
}

impl Scalar for F32x4 {
    type Mask = M32x4;
    const EPSILON: f64 = f32::EPSILON as f64;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        // The same rounding as `<f32 as Scalar>::splat`.
        F32x4(f32x4_splat(v as f32))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        F32x4(f32x4_sqrt(self.0))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        F32x4(f32x4_abs(self.0))
    }
    #[inline(always)]
    fn le(self, o: Self) -> M32x4 {
        // False where either is NaN, like `<=`.
        M32x4(f32x4_le(self.0, o.0))
    }
    #[inline(always)]
    fn lt(self, o: Self) -> M32x4 {
        M32x4(f32x4_lt(self.0, o.0))
    }
    #[inline(always)]
    fn is_finite(self) -> M32x4 {
        // |x| < ∞ is false for ±∞ and NaN, like `f32::is_finite`.
        self.abs().lt(F32x4::splat(f64::INFINITY))
    }
    #[inline(always)]
    fn select(m: M32x4, a: Self, b: Self) -> Self {
        F32x4(v128_bitselect(a.0, b.0, m.0))
    }
}

impl Lanes<4> for F32x4 {
    #[inline(always)]
    fn load(a: &[f32; 4]) -> Self {
        // SAFETY: reads exactly the 16 bytes of `a` (unaligned load).
        unsafe { F32x4(v128_load(a.as_ptr().cast())) }
    }
    #[inline(always)]
    fn store(self, a: &mut [f32; 4]) {
        // SAFETY: writes exactly the 16 bytes of `a`.
        unsafe { v128_store(a.as_mut_ptr().cast(), self.0) }
    }
    #[inline(always)]
    fn bits(m: M32x4) -> u32 {
        i32x4_bitmask(m.0) as u32
    }
}

/// Frames on the SIMD128 lanes (see [`super::frames_chunk`]).
pub(super) fn frames_chunk(
    mesh: &MeshView<f32>,
    first: usize,
    fo: &FrameOptions,
    out: &mut [[[f32; 3]; 3]],
    status: &mut [Status],
) -> Result<Summary, BatchError> {
    frames_tiles::<F32x4, 4>(mesh, first, fo, out, status)
}

/// Light directions on the SIMD128 lanes (see [`super::lights_chunk`]).
#[allow(clippy::too_many_arguments)]
pub(super) fn lights_chunk(
    mesh: &MeshView<f32>,
    first: usize,
    fo: &FrameOptions,
    list: &[[f32; 3]],
    point: bool,
    strategy: LightStrategy,
    out: &mut [[f32; 3]],
    status: &mut [Status],
) -> Result<Summary, BatchError> {
    lights_tiles::<F32x4, 4>(mesh, first, fo, list, point, strategy, out, status)
}
