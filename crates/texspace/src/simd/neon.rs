//! Four `f32` lanes on AArch64 NEON (`core::arch::aarch64`, part of every
//! AArch64 target): the lane type for the generic drivers of
//! [`super::tile`]. `fadd`, `fsub`, `fmul`, `fdiv` and `fsqrt` on vectors
//! are correctly rounded like their scalar forms; there is no fused
//! multiply-add here (Rust never contracts `a * b + c`), so the lanes give
//! the scalar kernel's results bit for bit.

use super::tile::{frames_tiles, lights_tiles, Lanes};
use crate::frame::{FrameOptions, LightStrategy, Status};
use crate::scalar::{Mask, Scalar};
use crate::view::{BatchError, MeshView, Summary};
use core::arch::aarch64::*;
use core::ops::{Add, BitAnd, BitOr, Div, Mul, Not, Sub};

/// Four `f32` lanes.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(super) struct F32x4(float32x4_t);

/// Four lane masks (all-ones or all-zeros per lane).
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(super) struct M32x4(uint32x4_t);

// SAFETY (every `unsafe` block below not commented otherwise): NEON is
// enabled for the whole target (this module is compiled only then); the
// intrinsics take and return vectors by value and touch no memory.
macro_rules! binop {
    ($tr:ident, $f:ident, $t:ident, $intr:ident) => {
        impl $tr for $t {
            type Output = $t;
            #[inline(always)]
            #[allow(unused_unsafe)]
            fn $f(self, o: $t) -> $t {
                unsafe { $t($intr(self.0, o.0)) }
            }
        }
    };
}
binop!(Add, add, F32x4, vaddq_f32);
binop!(Sub, sub, F32x4, vsubq_f32);
binop!(Mul, mul, F32x4, vmulq_f32);
binop!(Div, div, F32x4, vdivq_f32);
binop!(BitAnd, bitand, M32x4, vandq_u32);
binop!(BitOr, bitor, M32x4, vorrq_u32);

impl Not for M32x4 {
    type Output = M32x4;
    #[inline(always)]
    #[allow(unused_unsafe)]
    fn not(self) -> M32x4 {
        unsafe { M32x4(vmvnq_u32(self.0)) }
    }
}

impl Mask for M32x4 {
    #[inline(always)]
    #[allow(unused_unsafe)]
    fn any(self) -> bool {
        unsafe { vmaxvq_u32(self.0) != 0 }
    }
}

#[allow(unused_unsafe)]
impl Scalar for F32x4 {
    type Mask = M32x4;
    const EPSILON: f64 = f32::EPSILON as f64;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        // The same rounding as `<f32 as Scalar>::splat`.
        unsafe { F32x4(vdupq_n_f32(v as f32)) }
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        unsafe { F32x4(vsqrtq_f32(self.0)) }
    }
    #[inline(always)]
    fn abs(self) -> Self {
        unsafe { F32x4(vabsq_f32(self.0)) }
    }
    #[inline(always)]
    fn le(self, o: Self) -> M32x4 {
        // `fcmge` with swapped operands: false where either is NaN, like `<=`.
        unsafe { M32x4(vcleq_f32(self.0, o.0)) }
    }
    #[inline(always)]
    fn lt(self, o: Self) -> M32x4 {
        unsafe { M32x4(vcltq_f32(self.0, o.0)) }
    }
    #[inline(always)]
    fn is_finite(self) -> M32x4 {
        // |x| < ∞ is false for ±∞ and NaN, like `f32::is_finite`.
        self.abs().lt(F32x4::splat(f64::INFINITY))
    }
    #[inline(always)]
    fn select(m: M32x4, a: Self, b: Self) -> Self {
        unsafe { F32x4(vbslq_f32(m.0, a.0, b.0)) }
    }
}

impl Lanes<4> for F32x4 {
    #[inline(always)]
    fn load(a: &[f32; 4]) -> Self {
        // SAFETY: reads exactly the 4 floats of `a`.
        unsafe { F32x4(vld1q_f32(a.as_ptr())) }
    }
    #[inline(always)]
    fn store(self, a: &mut [f32; 4]) {
        // SAFETY: writes exactly the 4 floats of `a`.
        unsafe { vst1q_f32(a.as_mut_ptr(), self.0) }
    }
    #[inline(always)]
    #[allow(unused_unsafe)]
    fn bits(m: M32x4) -> u32 {
        // Lane j's all-ones (or zero) masked to 2^j, then summed.
        const WEIGHTS: [u32; 4] = [1, 2, 4, 8];
        // SAFETY: reads the 4 words of `WEIGHTS`.
        unsafe { vaddvq_u32(vandq_u32(m.0, vld1q_u32(WEIGHTS.as_ptr()))) }
    }
}

/// Frames on the NEON lanes (see [`super::frames_chunk`]).
pub(super) fn frames_chunk(
    mesh: &MeshView<f32>,
    first: usize,
    fo: &FrameOptions,
    out: &mut [[[f32; 3]; 3]],
    status: &mut [Status],
) -> Result<Summary, BatchError> {
    frames_tiles::<F32x4, 4>(mesh, first, fo, out, status)
}

/// Light directions on the NEON lanes (see [`super::lights_chunk`]).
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
