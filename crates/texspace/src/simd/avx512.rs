//! Sixteen lanes on AVX-512F/DQ: the same kernel and the same drivers as
//! [`super::avx2`], with a 16-lane vector, `__mmask16` masks (`vcmpps` into mask
//! registers, `vfpclassps` for finiteness), a 16-triangle gather through
//! 128-bit loads and in-register transposes, and a frame store of eight
//! 256-bit rows plus one scatter. Tails and light outputs are written as two
//! 8-lane halves through the AVX2 code.

use super::avx2::{flat_mut, write_aos, F32x8};
use super::tile::{gather_lanes, lane_statuses, redo_frames, redo_lights, stream_head, Staged};
use crate::frame::{FrameOptions, LightStrategy, Mode, Status};
use crate::kernel;
use crate::rule::NormalScale;
use crate::scalar::{Mask, Scalar};
use crate::view::{BatchError, MeshView, Summary};
use core::arch::x86_64::*;
use core::ops::{Add, BitAnd, BitOr, Div, Mul, Not, Sub};

/// Sixteen `f32` lanes. Values of this type only exist inside functions
/// entered after AVX-512F/DQ were detected (private to this module).
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(super) struct F32x16(__m512);

/// Sixteen lane masks, one bit per lane.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(super) struct M16(__mmask16);

// SAFETY (every `unsafe` block below that is not commented otherwise):
// the intrinsics need AVX-512F/DQ, which were detected before any
// F32x16 value was made; they take and return vectors by value and
// touch no memory.
macro_rules! binop {
    ($tr:ident, $f:ident, $intr:ident) => {
        impl $tr for F32x16 {
            type Output = F32x16;
            #[inline(always)]
            fn $f(self, o: F32x16) -> F32x16 {
                unsafe { F32x16($intr(self.0, o.0)) }
            }
        }
    };
}
binop!(Add, add, _mm512_add_ps);
binop!(Sub, sub, _mm512_sub_ps);
binop!(Mul, mul, _mm512_mul_ps);
binop!(Div, div, _mm512_div_ps);

impl BitAnd for M16 {
    type Output = M16;
    #[inline(always)]
    fn bitand(self, o: M16) -> M16 {
        M16(self.0 & o.0)
    }
}
impl BitOr for M16 {
    type Output = M16;
    #[inline(always)]
    fn bitor(self, o: M16) -> M16 {
        M16(self.0 | o.0)
    }
}
impl Not for M16 {
    type Output = M16;
    #[inline(always)]
    fn not(self) -> M16 {
        M16(!self.0)
    }
}
impl Mask for M16 {
    #[inline(always)]
    fn any(self) -> bool {
        self.0 != 0
    }
}

impl Scalar for F32x16 {
    type Mask = M16;
    const EPSILON: f64 = f32::EPSILON as f64;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        // The same rounding as `<f32 as Scalar>::splat`.
        unsafe { F32x16(_mm512_set1_ps(v as f32)) }
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        unsafe { F32x16(_mm512_sqrt_ps(self.0)) }
    }
    #[inline(always)]
    fn abs(self) -> Self {
        unsafe { F32x16(_mm512_abs_ps(self.0)) }
    }
    #[inline(always)]
    fn le(self, o: Self) -> M16 {
        // Ordered, non-signalling: false where either is NaN, like `<=`.
        unsafe { M16(_mm512_cmp_ps_mask::<_CMP_LE_OQ>(self.0, o.0)) }
    }
    #[inline(always)]
    fn lt(self, o: Self) -> M16 {
        unsafe { M16(_mm512_cmp_ps_mask::<_CMP_LT_OQ>(self.0, o.0)) }
    }
    #[inline(always)]
    fn is_finite(self) -> M16 {
        // Not (QNaN | +∞ | −∞ | SNaN), like `f32::is_finite`.
        unsafe { M16(!_mm512_fpclass_ps_mask::<0x99>(self.0)) }
    }
    #[inline(always)]
    fn select(m: M16, a: Self, b: Self) -> Self {
        unsafe { F32x16(_mm512_mask_blend_ps(m.0, b.0, a.0)) }
    }
}

impl F32x16 {
    /// Lanes 0–7 and 8–15 as AVX2 vectors.
    #[inline(always)]
    fn halves(self) -> (F32x8, F32x8) {
        unsafe {
            (
                F32x8(_mm512_castps512_ps256(self.0)),
                F32x8(_mm512_extractf32x8_ps::<1>(self.0)),
            )
        }
    }
}

const ZERO: F32x16 = F32x16(unsafe { core::mem::transmute::<[f32; 16], __m512>([0.0; 16]) });

/// The corners of up to sixteen triangles in lane order (as `avx::Tile`).
struct Tile {
    p: [[F32x16; 3]; 3],
    c: [[F32x16; 2]; 3],
}

/// Where the corners of a full tile at `t0` are: the index of corner
/// `k` of lane `j` is `ix[3j + k]` (indexed), or `3(t0 + j) + k` (soup,
/// `ix` null). `None` when some index is ≥ v − 1 (out of range, or the
/// last vertex, whose 16-byte load would run past the array) or the
/// tile is short: the caller then uses [`gather_slow`], which reports a
/// bad index exactly.
#[inline(always)]
fn fast_tile(mesh: &MeshView<f32>, t0: usize, n: usize) -> Option<*const u32> {
    let v = mesh.positions.len();
    if n < 16 || v < 2 {
        return None;
    }
    match mesh.indices {
        Some(all) => {
            let src = &all[t0..t0 + 16];
            let b = src.as_ptr().cast::<u32>();
            // SAFETY: `src` is 16 × [u32; 3] = 192 contiguous bytes; unaligned loads.
            let bad = unsafe {
                let lim = _mm512_set1_epi32(
                    v.saturating_sub(2).min(u32::MAX as usize) as u32 as i32,
                );
                let mut bad = 0u16;
                for q in 0..3 {
                    let x = _mm512_loadu_si512(b.add(16 * q).cast());
                    bad |= _mm512_cmpgt_epu32_mask(x, lim);
                }
                bad
            };
            (bad == 0).then_some(b)
        }
        None => (3 * (t0 + 16) < v).then_some(core::ptr::null()),
    }
}

/// The register gather of the full tile at `t0` that [`fast_tile`]
/// accepted (`ix` is what it returned).
#[inline(always)]
fn gather_fast(mesh: &MeshView<f32>, t0: usize, ix: *const u32) -> Tile {
    let pp = mesh.positions.as_ptr().cast::<f32>();
    let up = mesh.uvs.as_ptr().cast::<f32>();
    // SAFETY: `fast_tile` checked every index against v − 1.
    unsafe {
        if ix.is_null() {
            gather_at(pp, up, |j, k| 3 * (t0 + j) + k)
        } else {
            // (Volatile: one plain load per index, rather than LLVM
            // extracting them from the vectors of the range check.)
            gather_at(pp, up, |j, k| ix.add(3 * j + k).read_volatile() as usize)
        }
    }
}

/// The register gather of a full tile. Safety: `ix(j, k) < v − 1` for
/// every `j < 16`, `k < 3`, where `pp`, `up` point at `v` positions and
/// uvs.
#[inline(always)]
unsafe fn gather_at(pp: *const f32, up: *const f32, ix: impl Fn(usize, usize) -> usize) -> Tile {
    // (Macros, not closures or loops over arrays: intrinsics in a
    // closure may stay out of line, and arrays filled in a loop may stay
    // on the stack.)
    macro_rules! row {
        ($i:expr) => {
            // 16 bytes from vertex i: its xyz and the next vertex's x.
            _mm_loadu_ps(pp.add(3 * $i))
        };
    }
    macro_rules! pair {
        ($a:expr, $b:expr) => {
            // uv of vertices a and b.
            _mm_castpd_ps(_mm_loadh_pd(
                _mm_load_sd(up.add(2 * $a).cast::<f64>()),
                up.add(2 * $b).cast::<f64>(),
            ))
        };
    }
    macro_rules! quad {
        ($a:expr, $b:expr, $c:expr, $d:expr) => {
            _mm512_insertf32x4::<3>(
                _mm512_insertf32x4::<2>(
                    _mm512_insertf32x4::<1>(_mm512_castps128_ps512($a), $b),
                    $c,
                ),
                $d,
            )
        };
    }
    // Corner k of triangles 4b .. 4b + 3: each index read once, for its
    // position row and its uv (the pairs 4b, 4b + 1 and 4b + 2, 4b + 3).
    macro_rules! block {
        ($b:expr, $k:expr) => {{
            let i = [ix(4 * $b, $k), ix(4 * $b + 1, $k), ix(4 * $b + 2, $k), ix(4 * $b + 3, $k)];
            ([row!(i[0]), row!(i[1]), row!(i[2]), row!(i[3])], pair!(i[0], i[1]), pair!(i[2], i[3]))
        }};
    }
    macro_rules! corner {
        ($k:expr) => {{
            let (r0, a0, b0) = block!(0, $k);
            let (r1, a1, b1) = block!(1, $k);
            let (r2, a2, b2) = block!(2, $k);
            let (r3, a3, b3) = block!(3, $k);
            // y[q], block b: triangle 4b + q.
            let y0 = quad!(r0[0], r1[0], r2[0], r3[0]);
            let y1 = quad!(r0[1], r1[1], r2[1], r3[1]);
            let y2 = quad!(r0[2], r1[2], r2[2], r3[2]);
            let y3 = quad!(r0[3], r1[3], r2[3], r3[3]);
            let t0 = _mm512_unpacklo_ps(y0, y1);
            let t1 = _mm512_unpackhi_ps(y0, y1);
            let t2 = _mm512_unpacklo_ps(y2, y3);
            let t3 = _mm512_unpackhi_ps(y2, y3);
            // ua, block b: uv of triangles 4b, 4b + 1; ub: 4b + 2, 4b + 3.
            let ua = quad!(a0, a1, a2, a3);
            let ub = quad!(b0, b1, b2, b3);
            (
                [
                    F32x16(_mm512_shuffle_ps::<0x44>(t0, t2)),
                    F32x16(_mm512_shuffle_ps::<0xEE>(t0, t2)),
                    F32x16(_mm512_shuffle_ps::<0x44>(t1, t3)),
                ],
                [
                    F32x16(_mm512_shuffle_ps::<0x88>(ua, ub)),
                    F32x16(_mm512_shuffle_ps::<0xDD>(ua, ub)),
                ],
            )
        }};
    }
    let (p0, c0) = corner!(0);
    let (p1, c1) = corner!(1);
    let (p2, c2) = corner!(2);
    Tile {
        p: [p0, p1, p2],
        c: [c0, c1, c2],
    }
}

/// Gather triangles `t0 .. t0 + n` (`n ≤ 16`) through a stack tile, one
/// float at a time, checking every index. Unused lanes repeat the last
/// triangle.
#[inline(always)]
fn gather_slow(mesh: &MeshView<f32>, t0: usize, n: usize) -> Result<Tile, BatchError> {
    let (gp, gc) = gather_lanes::<16>(mesh, t0, n)?;
    let mut tile = Tile {
        p: [[ZERO; 3]; 3],
        c: [[ZERO; 2]; 3],
    };
    // SAFETY: each load reads the 16 floats of one array.
    unsafe {
        for k in 0..3 {
            for d in 0..3 {
                tile.p[k][d] = F32x16(_mm512_loadu_ps(gp[k][d].as_ptr()));
            }
            for d in 0..2 {
                tile.c[k][d] = F32x16(_mm512_loadu_ps(gc[k][d].as_ptr()));
            }
        }
    }
    Ok(tile)
}

/// A full tile of sixteen 3×3 frames as sixteen row-major records of
/// nine floats: columns 0–7 by a 16-lane 8×8 transpose (in-block
/// unpacks and shuffles, then one two-source permute per pair of
/// triangles) and sixteen 256-bit stores; column 8 by one scatter.
#[inline(always)]
fn write_frames16(m: &[[F32x16; 3]; 3], out: &mut [[[f32; 3]; 3]]) {
    assert!(out.len() >= 16);
    let dst = out.as_mut_ptr().cast::<f32>();
    let r = [
        m[0][0].0, m[0][1].0, m[0][2].0, m[1][0].0, m[1][1].0, m[1][2].0, m[2][0].0, m[2][1].0,
    ];
    // SAFETY: `out` holds at least 16 records of 9 floats (asserted):
    // record j is dst[9j .. 9j + 9]; the masked stores write 9j .. 9j + 8
    // (their masked-off lanes stay inside the tile and are not written),
    // the scatter 9j + 8.
    unsafe {
        let t0 = _mm512_unpacklo_ps(r[0], r[1]);
        let t1 = _mm512_unpackhi_ps(r[0], r[1]);
        let t2 = _mm512_unpacklo_ps(r[2], r[3]);
        let t3 = _mm512_unpackhi_ps(r[2], r[3]);
        let t4 = _mm512_unpacklo_ps(r[4], r[5]);
        let t5 = _mm512_unpackhi_ps(r[4], r[5]);
        let t6 = _mm512_unpacklo_ps(r[6], r[7]);
        let t7 = _mm512_unpackhi_ps(r[6], r[7]);
        // s[q], block b: columns 0–3 (q < 4) or 4–7 of triangle 4b + q % 4.
        let s = [
            _mm512_shuffle_ps::<0x44>(t0, t2),
            _mm512_shuffle_ps::<0xEE>(t0, t2),
            _mm512_shuffle_ps::<0x44>(t1, t3),
            _mm512_shuffle_ps::<0xEE>(t1, t3),
            _mm512_shuffle_ps::<0x44>(t4, t6),
            _mm512_shuffle_ps::<0xEE>(t4, t6),
            _mm512_shuffle_ps::<0x44>(t5, t7),
            _mm512_shuffle_ps::<0xEE>(t5, t7),
        ];
        let lo = _mm512_setr_epi32(0, 1, 2, 3, 16, 17, 18, 19, 4, 5, 6, 7, 20, 21, 22, 23);
        let hi = _mm512_setr_epi32(8, 9, 10, 11, 24, 25, 26, 27, 12, 13, 14, 15, 28, 29, 30, 31);
        for q in 0..4 {
            // Columns 0–7 of triangles q and q + 4 (lo), q + 8 and q + 12 (hi).
            let a = _mm512_permutex2var_ps(s[q], lo, s[q + 4]);
            let b = _mm512_permutex2var_ps(s[q], hi, s[q + 4]);
            // Masked 512-bit stores of each half (the upper half at
            // 8 floats before its record, masked off below it).
            _mm512_mask_storeu_ps(dst.add(9 * q), 0x00ff, a);
            _mm512_mask_storeu_ps(dst.add(9 * (q + 4) - 8), 0xff00, a);
            _mm512_mask_storeu_ps(dst.add(9 * (q + 8)), 0x00ff, b);
            _mm512_mask_storeu_ps(dst.add(9 * (q + 12) - 8), 0xff00, b);
        }
        let at = _mm512_setr_epi32(8, 17, 26, 35, 44, 53, 62, 71, 80, 89, 98, 107, 116, 125, 134, 143);
        _mm512_i32scatter_ps::<4>(dst.cast(), at, m[2][2].0);
    }
}

/// Indices for [`interleave3`]: output float `e` of the 48 is lane
/// `e / 3` of input `e % 3`. Step 1 (`X`, `Y` as sources 0–15, 16–31)
/// places the x and y values, step 2 (the step-1 result, `Z`) the z.
const fn interleave3_index(k: usize, step: usize) -> [i32; 16] {
    let mut ix = [0i32; 16];
    let mut p = 0;
    while p < 16 {
        let e = 16 * k + p;
        let (j, d) = ((e / 3) as i32, e % 3);
        ix[p] = match (step, d) {
            (1, 0) => j,
            (1, 1) => 16 + j,
            (1, _) => 0,
            (_, 2) => 16 + j,
            _ => p as i32,
        };
        p += 1;
    }
    ix
}
const INTERLEAVE3: [[[i32; 16]; 3]; 2] = {
    let mut t = [[[0i32; 16]; 3]; 2];
    let mut k = 0;
    while k < 3 {
        t[0][k] = interleave3_index(k, 1);
        t[1][k] = interleave3_index(k, 2);
        k += 1;
    }
    t
};

/// Three 16-lane vectors `x`, `y`, `z` as sixteen records `(x, y, z)`:
/// 48 floats in three vectors, two two-source permutes each.
#[inline(always)]
fn interleave3(v: &[F32x16; 3]) -> [__m512; 3] {
    // SAFETY: loads of the 64-byte index constants; register permutes.
    // (No closures: they would not inherit the caller's AVX-512 feature.)
    unsafe {
        let mut out = [_mm512_setzero_ps(); 3];
        for (k, o) in out.iter_mut().enumerate() {
            let i1 = _mm512_loadu_si512(INTERLEAVE3[0][k].as_ptr().cast());
            let i2 = _mm512_loadu_si512(INTERLEAVE3[1][k].as_ptr().cast());
            let xy = _mm512_permutex2var_ps(v[0].0, i1, v[1].0);
            *o = _mm512_permutex2var_ps(xy, i2, v[2].0);
        }
        out
    }
}

/// A 16×16 transpose: `out[j][i] = r[i][j]` (unpacks, in-block
/// shuffles, then two rounds of 128-bit block shuffles).
#[inline(always)]
fn transpose16(r: &[__m512; 16]) -> [__m512; 16] {
    // SAFETY: register shuffles only.
    unsafe {
        let mut t = [_mm512_setzero_ps(); 16];
        for i in 0..8 {
            t[2 * i] = _mm512_unpacklo_ps(r[2 * i], r[2 * i + 1]);
            t[2 * i + 1] = _mm512_unpackhi_ps(r[2 * i], r[2 * i + 1]);
        }
        // u[4q + e], block b: element 4b + e of rows 4q .. 4q + 3.
        let mut u = [_mm512_setzero_ps(); 16];
        for q in 0..4 {
            u[4 * q] = _mm512_shuffle_ps::<0x44>(t[4 * q], t[4 * q + 2]);
            u[4 * q + 1] = _mm512_shuffle_ps::<0xEE>(t[4 * q], t[4 * q + 2]);
            u[4 * q + 2] = _mm512_shuffle_ps::<0x44>(t[4 * q + 1], t[4 * q + 3]);
            u[4 * q + 3] = _mm512_shuffle_ps::<0xEE>(t[4 * q + 1], t[4 * q + 3]);
        }
        let mut out = [_mm512_setzero_ps(); 16];
        for e in 0..4 {
            let vlo = _mm512_shuffle_f32x4::<0x44>(u[e], u[4 + e]);
            let vhi = _mm512_shuffle_f32x4::<0xEE>(u[e], u[4 + e]);
            let wlo = _mm512_shuffle_f32x4::<0x44>(u[8 + e], u[12 + e]);
            let whi = _mm512_shuffle_f32x4::<0xEE>(u[8 + e], u[12 + e]);
            out[e] = _mm512_shuffle_f32x4::<0x88>(vlo, wlo);
            out[4 + e] = _mm512_shuffle_f32x4::<0xDD>(vlo, wlo);
            out[8 + e] = _mm512_shuffle_f32x4::<0x88>(vhi, whi);
            out[12 + e] = _mm512_shuffle_f32x4::<0xDD>(vhi, whi);
        }
        out
    }
}

/// A full tile of light directions (`res[l]` = light `l`, 16 lanes) as
/// sixteen row-major records of `3n` floats: one light by
/// [`interleave3`] and three full stores; more by 16×16 transposes of
/// up to sixteen columns at a time and one 16-float store per record.
/// `out` has 16 floats of padding after the `16 · 3n` that take the
/// overrun of the last record's store.
#[inline(always)]
fn write_lights16(res: &[[F32x16; 3]], out: &mut [f32]) {
    let c = 3 * res.len();
    assert!(out.len() >= 16 * c + 16);
    let dst = out.as_mut_ptr();
    if res.len() == 1 {
        let v = interleave3(&res[0]);
        // SAFETY: `out` holds the 48 floats (asserted).
        unsafe {
            for (k, x) in v.iter().enumerate() {
                _mm512_storeu_ps(dst.add(16 * k), *x);
            }
        }
        return;
    }
    // Groups of up to sixteen columns, the last (narrowest) first: each
    // record store writes 16 floats, and the overrun past a group of
    // w < 16 columns lands in the next record's first group, which is
    // written afterwards (or, for the last record, in the padding).
    let mut groups = (0..c).step_by(16).rev();
    for g in &mut groups {
        let w = (c - g).min(16);
        // SAFETY: register work; the store of record j covers
        // out[c·j + g .. c·j + g + 16], inside `out` (asserted).
        unsafe {
            let mut rows = [_mm512_setzero_ps(); 16];
            for (i, r) in rows.iter_mut().enumerate().take(w) {
                *r = res[(g + i) / 3][(g + i) % 3].0;
            }
            let t = transpose16(&rows);
            for (j, v) in t.iter().enumerate() {
                _mm512_storeu_ps(dst.add(c * j + g), *v);
            }
        }
    }
}

/// `cols3` (16 lanes) as `lanes` row-major records, through the AVX2
/// writer on each 8-lane half.
#[inline(always)]
fn write_halves(cols3: &[[F32x16; 3]], lanes: usize, lo: &mut [[F32x8; 3]], hi: &mut [[F32x8; 3]], out: &mut [f32]) {
    let c = 3 * cols3.len();
    for ((a, l), h) in cols3.iter().zip(lo.iter_mut()).zip(hi.iter_mut()) {
        for d in 0..3 {
            (l[d], h[d]) = a[d].halves();
        }
    }
    write_aos(&lo[..cols3.len()], lanes.min(8), out);
    if lanes > 8 {
        write_aos(&hi[..cols3.len()], lanes - 8, &mut out[8 * c..]);
    }
}

/// Status codes and summary counts from the lane masks (the same logic
/// as `Status::from_guards` and `Summary::add`).
#[inline(always)]
fn statuses(
    g: &kernel::Guards<M16>,
    oor: M16,
    mirrored: M16,
    lanes: usize,
    status: &mut [Status],
    sum: &mut Summary,
) -> u32 {
    let bits = [g.non_finite, g.positions, g.uvs, oor, mirrored].map(|m| m.0 as u32);
    lane_statuses(bits, lanes, status, sum)
}

#[inline(always)]
fn depth_lanes(fo: &FrameOptions) -> Option<F32x16> {
    match fo.depth_factor::<f32>() {
        Some(d) => Some(F32x16::splat(d as f64)),
        None => None,
    }
}

/// Stream `blocks` 64-byte blocks from `src` (64-byte aligned, in
/// cache) to `dst` (64-byte aligned) with non-temporal stores.
///
/// Safety: both hold `16 · blocks` floats and are 64-byte aligned.
#[inline(always)]
unsafe fn stream_blocks(src: *const f32, dst: *mut f32, blocks: usize) {
    for k in 0..blocks {
        _mm512_stream_ps(dst.add(16 * k), _mm512_load_ps(src.add(16 * k)));
    }
}

#[target_feature(enable = "avx512f,avx512dq,avx2,popcnt")]
pub(super) unsafe fn frames_chunk(
    stream: bool,
    mesh: &MeshView<f32>,
    first: usize,
    fo: &FrameOptions,
    out: &mut [[[f32; 3]; 3]],
    status: &mut [Status],
) -> Result<Summary, BatchError> {
    let depth = depth_lanes(fo);
    let vector = fo.mode == Mode::Vector;
    // The common case with constant rule and mode, so that the loop has
    // no dispatch on them.
    let sum = if fo.rule == NormalScale::Estimate && depth.is_none() && !vector {
        frames_loop(stream, mesh, first, fo, NormalScale::Estimate, None, false, out, status)
    } else {
        frames_loop(stream, mesh, first, fo, fo.rule, depth, vector, out, status)
    };
    if stream {
        // Order the non-temporal stores before the caller's next ones.
        _mm_sfence();
    }
    sum
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn frames_loop(
    stream: bool,
    mesh: &MeshView<f32>,
    first: usize,
    fo: &FrameOptions,
    rule: NormalScale,
    depth: Option<F32x16>,
    vector: bool,
    out: &mut [[[f32; 3]; 3]],
    status: &mut [Status],
) -> Result<Summary, BatchError> {
    let mut sum = Summary::default();
    let count = status.len();
    // Streaming: the first `head` triangles take ordinary stores, so
    // that every full tile after them (16 × 36 bytes = 9 blocks of 64)
    // starts on a 64-byte boundary.
    let head = if stream { stream_head(out.as_ptr() as usize, 36, 16, 64) } else { None };
    let (stream, head) = (head.is_some(), head.unwrap_or(0));
    let mut stage = Staged([[[0f32; 3]; 3]; 16]);
    let mut i = 0;
    // One tile, full or not: the kernel, the store, the status and the
    // scalar recomputation of the lanes that are not OK.
    macro_rules! tile {
        ($tile:expr, $lanes:expr, $full:expr) => {{
            let lanes = $lanes;
            let tile = $tile;
            let r = kernel::frame(&tile.p, &tile.c, rule, depth, vector);
            // A streamed tile is assembled in `stage`, then streamed out.
            let staged = $full && stream;
            let o: &mut [[[f32; 3]; 3]] = if staged { &mut stage.0 } else { &mut out[i..i + lanes] };
            if $full {
                write_frames16(&r.matrix, o);
            } else {
                let h8 = [F32x8(unsafe { _mm256_setzero_ps() }); 3];
                let (mut lo, mut hi) = ([h8; 3], [h8; 3]);
                write_halves(&r.matrix, lanes, &mut lo, &mut hi, flat_mut(o));
            }
            let bad = statuses(
                &r.guards,
                r.out_of_range,
                r.mirrored,
                lanes,
                &mut status[i..i + lanes],
                &mut sum,
            );
            redo_frames(mesh, first + i, fo, bad, &status[i..i + lanes], o);
            if staged {
                let dst = out[i..i + 16].as_mut_ptr().cast::<f32>();
                // SAFETY: `dst` holds the tile's 144 floats and is
                // 64-byte aligned (i ≥ head and 16 · 36 ≡ 0 mod 64);
                // the stage is aligned by its type.
                unsafe { stream_blocks(stage.0.as_ptr().cast(), dst, 9) };
            }
            i += lanes;
        }};
    }
    while i < count {
        let lanes = if i < head { (head - i).min(count - i) } else { (count - i).min(16) };
        match fast_tile(mesh, first + i, lanes) {
            Some(ix) => tile!(gather_fast(mesh, first + i, ix), 16, true),
            None => tile!(gather_slow(mesh, first + i, lanes)?, lanes, false),
        }
    }
    Ok(sum)
}

#[target_feature(enable = "avx512f,avx512dq,avx2,popcnt")]
#[allow(clippy::too_many_arguments)]
pub(super) unsafe fn lights_chunk(
    stream: bool,
    mesh: &MeshView<f32>,
    first: usize,
    fo: &FrameOptions,
    list: &[[f32; 3]],
    point: bool,
    strategy: LightStrategy,
    out: &mut [[f32; 3]],
    status: &mut [Status],
) -> Result<Summary, BatchError> {
    let n = list.len();
    let depth = depth_lanes(fo);
    let deferred = strategy == LightStrategy::Deferred;
    let vector = fo.mode == Mode::Vector;
    let mut given = vec![[ZERO; 3]; n];
    for (g, l) in given.iter_mut().zip(list) {
        for d in 0..3 {
            g[d] = F32x16::splat(l[d] as f64);
        }
    }
    let mut dirs = given.clone();
    let mut res = vec![[ZERO; 3]; n];
    let h8 = [F32x8(_mm256_setzero_ps()); 3];
    let (mut lo, mut hi) = (vec![h8; n], vec![h8; n]);
    let mut scratch = vec![[0f32; 3]; n];
    let mut sum = Summary::default();
    let count = status.len();
    // Streaming: a full tile is 16 × 12n bytes = 3n blocks of 64,
    // assembled in `stage` (64-byte aligned: a vector of __m512) after
    // `head` triangles of ordinary stores.
    let head = if stream { stream_head(out.as_ptr() as usize, 12 * n, 16, 64) } else { None };
    let (stream, head) = (head.is_some(), head.unwrap_or(0));
    // Full tiles are assembled in `stage` (3n vectors, and one more that
    // takes the overrun of the record stores of [`write_lights16`]).
    let mut stage = vec![_mm512_setzero_ps(); 3 * n + 1];
    let mut i = 0;
    while i < count {
        let lanes = if i < head { (head - i).min(count - i) } else { (count - i).min(16) };
        let tile = match fast_tile(mesh, first + i, lanes) {
            Some(ix) => gather_fast(mesh, first + i, ix),
            None => gather_slow(mesh, first + i, lanes)?,
        };
        let (p, c) = (&tile.p, &tile.c);
        // The same sequence as the scalar driver (`scalar_lights_one`).
        if point {
            kernel::point_directions(p, &given, &mut dirs);
        }
        let r = kernel::lights(p, c, fo.rule, depth, vector, deferred, &dirs, &mut res);
        let (g, oor, mirrored) = (r.guards, r.out_of_range, r.mirrored);
        // One light without streaming is written in place (exactly its
        // 48 floats); everything else of a full tile through the stage.
        let staged = lanes == 16 && (stream || n > 1);
        let o: &mut [[f32; 3]] = if staged {
            // SAFETY: 3n + 1 vectors of 16 floats hold 16n records of 3.
            let all = unsafe { core::slice::from_raw_parts_mut(stage.as_mut_ptr().cast::<f32>(), 48 * n + 16) };
            write_lights16(&res, all);
            // SAFETY: as above; the first 16n records.
            unsafe { core::slice::from_raw_parts_mut(stage.as_mut_ptr().cast(), 16 * n) }
        } else {
            let o = &mut out[i * n..(i + lanes) * n];
            if lanes == 16 {
                let v = interleave3(&res[0]);
                let dst = flat_mut(o).as_mut_ptr();
                for (k, x) in v.iter().enumerate() {
                    // SAFETY: the tile's 48 floats (n = 1, 16 lanes).
                    unsafe { _mm512_storeu_ps(dst.add(16 * k), *x) };
                }
            } else {
                write_halves(&res, lanes, &mut lo, &mut hi, flat_mut(o));
            }
            o
        };
        let bad = statuses(&g, oor, mirrored, lanes, &mut status[i..i + lanes], &mut sum);
        redo_lights(mesh, first + i, fo, list, point, strategy, &mut scratch, bad, &status[i..i + lanes], o);
        if staged {
            let dst = out[i * n..(i + 16) * n].as_mut_ptr().cast::<f32>();
            if stream {
                // SAFETY: `dst` holds the tile's 48n floats, 64-byte
                // aligned (i ≥ head, 16 · 12n ≡ 0 mod 64); so does the stage.
                unsafe { stream_blocks(stage.as_ptr().cast(), dst, 3 * n) };
            } else {
                for (k, v) in stage[..3 * n].iter().enumerate() {
                    // SAFETY: `dst` holds the tile's 48n floats.
                    unsafe { _mm512_storeu_ps(dst.add(16 * k), *v) };
                }
            }
        }
        i += lanes;
    }
    if stream {
        // Order the non-temporal stores before the caller's next ones.
        _mm_sfence();
    }
    Ok(sum)
}
