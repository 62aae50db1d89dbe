//! Four `f32` lanes on WebAssembly SIMD128 (`core::arch::wasm32`, when the
//! build enables `simd128`): the lane type for the generic drivers of
//! [`super::tile`]. `f32x4.add`, `sub`, `mul`, `div` and `sqrt` are
//! correctly rounded like the scalar `f32` instructions, and there is no
//! fused multiply-add (relaxed SIMD is not used), so the lanes give the
//! scalar kernel's results bit for bit. (NaN payloads may differ between
//! engines, but no NaN reaches the output: such lanes take the fallback.)

use super::tile::{full_tile_indices, gather_checked, Lanes};
use crate::scalar::{Mask, Scalar};
use crate::view::{BatchError, MeshView};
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
    /// A full tile whose indices are all below `v − 1` loads each corner's
    /// position as one 16-byte vector (its xyz and the next vertex's x) and
    /// its uv as one 8-byte load, and transposes them with shuffles; other
    /// tiles take the checked stack gather, which names a bad index.
    ///
    /// (Each corner written out, no loop over `k` and no zeroed arrays to
    /// fill: an array indexed in a loop stays in linear memory in
    /// WebAssembly, where every access is a real load or store and the
    /// zeroing a `memory.fill`, which V8 compiles to a call.)
    #[inline(always)]
    #[allow(clippy::type_complexity)]
    fn gather(mesh: &MeshView<f32>, t0: usize, n: usize) -> Result<([[Self; 3]; 3], [[Self; 2]; 3]), BatchError> {
        let Some(ix) = full_tile_indices::<4>(mesh, t0, n) else {
            return gather_checked::<Self, 4>(mesh, t0, n);
        };
        let pp = mesh.positions.as_ptr().cast::<f32>();
        let up = mesh.uvs.as_ptr().cast::<f32>();
        // SAFETY: every index is < v − 1 (full_tile_indices), as `corner` needs.
        let (p0, c0) = unsafe { corner(pp, up, [ix[0][0], ix[1][0], ix[2][0], ix[3][0]]) };
        let (p1, c1) = unsafe { corner(pp, up, [ix[0][1], ix[1][1], ix[2][1], ix[3][1]]) };
        let (p2, c2) = unsafe { corner(pp, up, [ix[0][2], ix[1][2], ix[2][2], ix[3][2]]) };
        Ok(([p0, p1, p2], [c0, c1, c2]))
    }
    /// A full tile: columns 0–3 and 4–7 by two 4×4 shuffle transposes and
    /// two 16-byte stores per record, column 8 by a lane store.
    #[inline(always)]
    fn write_frames(m: &[[Self; 3]; 3], lanes: usize, out: &mut [[[f32; 3]; 3]]) {
        let col = |i: usize| m[i / 3][i % 3].0;
        if lanes < 4 {
            // The columns stored one by one (constant indices) before the
            // generic loop over them: `m` itself is then never indexed by a
            // variable, so it stays in registers rather than being stored
            // to linear memory on every tile.
            let mut lane = [[0f32; 4]; 9];
            for (i, l) in lane.iter_mut().enumerate() {
                F32x4(col(i)).store(l);
            }
            let dst = out.as_flattened_mut().as_flattened_mut();
            for (j, rec) in dst.chunks_exact_mut(9).take(lanes).enumerate() {
                for (i, x) in rec.iter_mut().enumerate() {
                    *x = lane[i][j];
                }
            }
            return;
        }
        let lo = transpose4([col(0), col(1), col(2), col(3)]);
        let hi = transpose4([col(4), col(5), col(6), col(7)]);
        let last = col(8);
        let dst = out[..4].as_flattened_mut().as_flattened_mut();
        let last = [
            f32x4_extract_lane::<0>(last),
            f32x4_extract_lane::<1>(last),
            f32x4_extract_lane::<2>(last),
            f32x4_extract_lane::<3>(last),
        ];
        for j in 0..4 {
            // SAFETY: record j is dst[9j .. 9j + 9], inside the 36 floats.
            unsafe {
                v128_store(dst.as_mut_ptr().add(9 * j).cast::<v128>(), lo[j]);
                v128_store(dst.as_mut_ptr().add(9 * j + 4).cast::<v128>(), hi[j]);
            }
            dst[9 * j + 8] = last[j];
        }
    }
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

/// One corner of a tile: the positions `[x, y, z]` and uvs `[s, t]` of
/// vertices `i[0..4]` in lane order.
///
/// # Safety
/// Every `i[j]` must be below `v − 1` for `pp` of `3v` and `up` of `2v`
/// floats: the 16 bytes from vertex `i[j]` (its xyz and the next vertex's
/// x) and the 8 bytes of its uv are read (wasm loads are unaligned).
#[inline(always)]
unsafe fn corner(pp: *const f32, up: *const f32, i: [usize; 4]) -> ([F32x4; 3], [F32x4; 2]) {
    let r = quad!(|j| v128_load(pp.add(3 * i[j]).cast::<v128>()));
    let u = quad!(|j| v128_load64_zero(up.add(2 * i[j]).cast::<u64>()));
    // x0 x1 y0 y1, x2 x3 y2 y3, z0 z1 . ., z2 z3 . .
    let a = i32x4_shuffle::<0, 4, 1, 5>(r[0], r[1]);
    let b = i32x4_shuffle::<0, 4, 1, 5>(r[2], r[3]);
    let e = i32x4_shuffle::<2, 6, 3, 7>(r[0], r[1]);
    let f = i32x4_shuffle::<2, 6, 3, 7>(r[2], r[3]);
    // s0 t0 s1 t1, s2 t2 s3 t3
    let g = i32x4_shuffle::<0, 1, 4, 5>(u[0], u[1]);
    let h = i32x4_shuffle::<0, 1, 4, 5>(u[2], u[3]);
    (
        [
            F32x4(i32x4_shuffle::<0, 1, 4, 5>(a, b)),
            F32x4(i32x4_shuffle::<2, 3, 6, 7>(a, b)),
            F32x4(i32x4_shuffle::<0, 1, 4, 5>(e, f)),
        ],
        [F32x4(i32x4_shuffle::<0, 2, 4, 6>(g, h)), F32x4(i32x4_shuffle::<1, 3, 5, 7>(g, h))],
    )
}

/// `out[j]` lane `i` = `r[i]` lane `j`.
#[inline(always)]
fn transpose4(r: [v128; 4]) -> [v128; 4] {
    let a = i32x4_shuffle::<0, 4, 1, 5>(r[0], r[1]);
    let b = i32x4_shuffle::<0, 4, 1, 5>(r[2], r[3]);
    let e = i32x4_shuffle::<2, 6, 3, 7>(r[0], r[1]);
    let f = i32x4_shuffle::<2, 6, 3, 7>(r[2], r[3]);
    [
        i32x4_shuffle::<0, 1, 4, 5>(a, b),
        i32x4_shuffle::<2, 3, 6, 7>(a, b),
        i32x4_shuffle::<0, 1, 4, 5>(e, f),
        i32x4_shuffle::<2, 3, 6, 7>(e, f),
    ]
}
