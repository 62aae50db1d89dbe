//! Four `f32` lanes on AArch64 NEON (`core::arch::aarch64`, part of every
//! AArch64 target): the lane type for the generic drivers of
//! [`super::tile`]. `fadd`, `fsub`, `fmul`, `fdiv` and `fsqrt` on vectors
//! are correctly rounded like their scalar forms; there is no fused
//! multiply-add here (Rust never contracts `a * b + c`), so the lanes give
//! the scalar kernel's results bit for bit.

use super::tile::{full_tile_indices, gather_checked, write_records, Lanes};
use crate::scalar::{Mask, Scalar};
use crate::view::{BatchError, MeshView};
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

/// Lanes 0, 1 of `a` then 0, 1 of `b`.
#[inline(always)]
#[allow(unused_unsafe)]
fn low_halves(a: float32x4_t, b: float32x4_t) -> float32x4_t {
    unsafe { vreinterpretq_f32_f64(vzip1q_f64(vreinterpretq_f64_f32(a), vreinterpretq_f64_f32(b))) }
}

/// Lanes 2, 3 of `a` then 2, 3 of `b`.
#[inline(always)]
#[allow(unused_unsafe)]
fn high_halves(a: float32x4_t, b: float32x4_t) -> float32x4_t {
    unsafe { vreinterpretq_f32_f64(vzip2q_f64(vreinterpretq_f64_f32(a), vreinterpretq_f64_f32(b))) }
}

/// `out[j]` lane `i` = `r[i]` lane `j`.
#[inline(always)]
#[allow(unused_unsafe)]
fn transpose4(r: [float32x4_t; 4]) -> [float32x4_t; 4] {
    unsafe {
        let a = vzip1q_f32(r[0], r[1]);
        let b = vzip1q_f32(r[2], r[3]);
        let e = vzip2q_f32(r[0], r[1]);
        let f = vzip2q_f32(r[2], r[3]);
        [low_halves(a, b), high_halves(a, b), low_halves(e, f), high_halves(e, f)]
    }
}

impl Lanes<4> for F32x4 {
    /// A full tile whose indices are all below `v − 1` loads each corner's
    /// position as one 16-byte vector (its xyz and the next vertex's x) and
    /// its uv as one 8-byte load, and transposes them with zips; other
    /// tiles take the checked stack gather, which names a bad index.
    #[inline(always)]
    #[allow(clippy::type_complexity, unused_unsafe)]
    fn gather(mesh: &MeshView<f32>, t0: usize, n: usize) -> Result<([[Self; 3]; 3], [[Self; 2]; 3]), BatchError> {
        let Some(ix) = full_tile_indices::<4>(mesh, t0, n) else {
            return gather_checked::<Self, 4>(mesh, t0, n);
        };
        let pp = mesh.positions.as_ptr().cast::<f32>();
        let up = mesh.uvs.as_ptr().cast::<f32>();
        let zero = F32x4::splat(0.0);
        let (mut p, mut c) = ([[zero; 3]; 3], [[zero; 2]; 3]);
        for k in 0..3 {
            // SAFETY: every index is < v − 1, so the 16 bytes from vertex i
            // (its xyz and the next vertex's x) and the 8 bytes of uv i lie
            // inside the arrays; NEON loads need no alignment.
            unsafe {
                let r = quad!(|j| vld1q_f32(pp.add(3 * ix[j][k])));
                let u = quad!(|j| vld1_f32(up.add(2 * ix[j][k])));
                // x0 x1 y0 y1, x2 x3 y2 y3, z0 z1 . ., z2 z3 . .
                let a = vzip1q_f32(r[0], r[1]);
                let b = vzip1q_f32(r[2], r[3]);
                let e = vzip2q_f32(r[0], r[1]);
                let f = vzip2q_f32(r[2], r[3]);
                p[k] = [F32x4(low_halves(a, b)), F32x4(high_halves(a, b)), F32x4(low_halves(e, f))];
                // s0 t0 s1 t1, s2 t2 s3 t3
                let g = vcombine_f32(u[0], u[1]);
                let h = vcombine_f32(u[2], u[3]);
                c[k] = [F32x4(vuzp1q_f32(g, h)), F32x4(vuzp2q_f32(g, h))];
            }
        }
        Ok((p, c))
    }
    /// A full tile: columns 0–3 and 4–7 by two 4×4 transposes and two
    /// 16-byte stores per record, column 8 by a lane store.
    #[inline(always)]
    fn write_frames(m: &[[Self; 3]; 3], lanes: usize, out: &mut [[[f32; 3]; 3]]) {
        if lanes < 4 {
            return write_records::<Self, 4>(m, lanes, out.as_flattened_mut().as_flattened_mut());
        }
        let col = |i: usize| m[i / 3][i % 3].0;
        let lo = transpose4([col(0), col(1), col(2), col(3)]);
        let hi = transpose4([col(4), col(5), col(6), col(7)]);
        let mut last = [0f32; 4];
        F32x4(col(8)).store(&mut last);
        let dst = out[..4].as_flattened_mut().as_flattened_mut();
        for j in 0..4 {
            // SAFETY: record j is dst[9j .. 9j + 9], inside the 36 floats.
            unsafe {
                vst1q_f32(dst.as_mut_ptr().add(9 * j), lo[j]);
                vst1q_f32(dst.as_mut_ptr().add(9 * j + 4), hi[j]);
            }
            dst[9 * j + 8] = last[j];
        }
    }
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
