//! Eight `f32` lanes on AVX2: the lane type, the register gather of a full
//! tile (16-byte corner loads and in-register transposes), the 8×8
//! transpose for row-major records, and the frames and lights drivers.

use super::tile::{gather_lanes, lane_statuses, redo_frames, redo_lights, stream_head, Staged};
use crate::frame::{FrameOptions, LightStrategy, Mode, Status};
use crate::kernel;
use crate::scalar::{Mask, Scalar};
use crate::view::{BatchError, MeshView, Summary};
use core::arch::x86_64::*;
use core::ops::{Add, BitAnd, BitOr, Div, Mul, Not, Sub};

/// Eight `f32` lanes. Values of this type only exist inside functions
/// entered after AVX2 was detected (it is private to this module).
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(super) struct F32x8(pub(super) __m256);

/// Eight lane masks (all-ones or all-zeros per lane).
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(super) struct M32x8(__m256);

// SAFETY (every `unsafe` block below): the intrinsics need AVX/AVX2,
// which was detected before any F32x8 or M32x8 value was made; they
// take and return vectors by value and touch no memory unless noted.
macro_rules! binop {
    ($tr:ident, $f:ident, $t:ty, $intr:ident) => {
        impl $tr for $t {
            type Output = $t;
            #[inline(always)]
            fn $f(self, o: $t) -> $t {
                unsafe { Self($intr(self.0, o.0)) }
            }
        }
    };
}
binop!(Add, add, F32x8, _mm256_add_ps);
binop!(Sub, sub, F32x8, _mm256_sub_ps);
binop!(Mul, mul, F32x8, _mm256_mul_ps);
binop!(Div, div, F32x8, _mm256_div_ps);
binop!(BitAnd, bitand, M32x8, _mm256_and_ps);
binop!(BitOr, bitor, M32x8, _mm256_or_ps);

impl Not for M32x8 {
    type Output = M32x8;
    #[inline(always)]
    fn not(self) -> M32x8 {
        unsafe {
            M32x8(_mm256_xor_ps(
                self.0,
                _mm256_castsi256_ps(_mm256_set1_epi32(-1)),
            ))
        }
    }
}

impl Mask for M32x8 {
    #[inline(always)]
    fn any(self) -> bool {
        unsafe { _mm256_movemask_ps(self.0) != 0 }
    }
}

impl M32x8 {
    /// One bit per lane.
    #[inline(always)]
    fn bits(self) -> u32 {
        unsafe { _mm256_movemask_ps(self.0) as u32 }
    }
}

impl Scalar for F32x8 {
    type Mask = M32x8;
    const EPSILON: f64 = f32::EPSILON as f64;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        // The same rounding as `<f32 as Scalar>::splat`.
        unsafe { F32x8(_mm256_set1_ps(v as f32)) }
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        unsafe { F32x8(_mm256_sqrt_ps(self.0)) }
    }
    #[inline(always)]
    fn abs(self) -> Self {
        unsafe {
            F32x8(_mm256_and_ps(
                self.0,
                _mm256_castsi256_ps(_mm256_set1_epi32(0x7fff_ffff)),
            ))
        }
    }
    #[inline(always)]
    fn le(self, o: Self) -> M32x8 {
        // Ordered, non-signalling: false where either is NaN, like `<=`.
        unsafe { M32x8(_mm256_cmp_ps::<_CMP_LE_OQ>(self.0, o.0)) }
    }
    #[inline(always)]
    fn lt(self, o: Self) -> M32x8 {
        unsafe { M32x8(_mm256_cmp_ps::<_CMP_LT_OQ>(self.0, o.0)) }
    }
    #[inline(always)]
    fn is_finite(self) -> M32x8 {
        // |x| < ∞ is false for ±∞ and NaN, like `f32::is_finite`.
        self.abs().lt(F32x8::splat(f64::INFINITY))
    }
    #[inline(always)]
    fn select(m: M32x8, a: Self, b: Self) -> Self {
        unsafe { F32x8(_mm256_blendv_ps(b.0, a.0, m.0)) }
    }
}

impl F32x8 {
    #[inline(always)]
    fn load(a: &[f32; 8]) -> F32x8 {
        // SAFETY: reads exactly the 8 floats of `a`.
        unsafe { F32x8(_mm256_loadu_ps(a.as_ptr())) }
    }
}

/// The corners of up to eight triangles in lane order: `p[k][d]` is
/// coordinate `d` of corner `k`, one triangle per lane. Unused lanes
/// repeat the last triangle.
struct Tile {
    p: [[F32x8; 3]; 3],
    c: [[F32x8; 2]; 3],
}

/// Gather triangles `t0 .. t0 + n` (`n ≤ 8`) into lane order, checking
/// every index: a full tile loads each corner's position as one 16-byte
/// vector and its uv as one 8-byte vector and transposes them in
/// registers; a tail, or a tile touching the last vertex (where the
/// 16-byte load would run past the array), goes through the stack.
#[inline(always)]
fn gather(mesh: &MeshView<f32>, t0: usize, n: usize) -> Result<Tile, BatchError> {
    let v = mesh.positions.len();
    if n < 8 {
        return gather_slow(mesh, t0, n);
    }
    // The tile's 24 indices, checked in three vector compares: any index
    // ≥ v − 1 (out of range, or the last vertex, whose 16-byte load would
    // run past the array) sends the tile to the slow path, which reports
    // a bad index exactly.
    let mut flat = [0u32; 24];
    match mesh.indices {
        Some(all) => {
            let src = &all[t0..t0 + 8];
            // SAFETY: `src` is 8 × [u32; 3] = 96 contiguous bytes; unaligned loads.
            unsafe {
                let b = src.as_ptr().cast::<__m256i>();
                let sign = _mm256_set1_epi32(i32::MIN);
                // Unsigned `x > v − 2`, as a signed compare after flipping the sign bit.
                let lim = _mm256_xor_si256(
                    _mm256_set1_epi32(v.saturating_sub(2).min(u32::MAX as usize) as u32 as i32),
                    sign,
                );
                let mut bad = _mm256_setzero_si256();
                for q in 0..3 {
                    let x = _mm256_loadu_si256(b.add(q));
                    bad = _mm256_or_si256(
                        bad,
                        _mm256_cmpgt_epi32(_mm256_xor_si256(x, sign), lim),
                    );
                    _mm256_storeu_si256(flat.as_mut_ptr().cast::<__m256i>().add(q), x);
                }
                if v < 2 || _mm256_movemask_epi8(bad) != 0 {
                    return gather_slow(mesh, t0, n);
                }
            }
        }
        None => {
            if 3 * (t0 + 8) >= v {
                return gather_slow(mesh, t0, n);
            }
            for (q, x) in flat.iter_mut().enumerate() {
                *x = (3 * t0 + q) as u32;
            }
        }
    }
    let ix = |j: usize, k: usize| flat[3 * j + k] as usize;
    let pp = mesh.positions.as_ptr().cast::<f32>();
    let up = mesh.uvs.as_ptr().cast::<f32>();
    let mut p = [[F32x8::splat(0.0); 3]; 3];
    let mut c = [[F32x8::splat(0.0); 2]; 3];
    for k in 0..3 {
        // SAFETY: every index is < v − 1, so the 16 bytes from vertex i
        // (its xyz and the next vertex's x) and the 8 bytes of uv i are
        // inside the arrays; both loads are unaligned loads.
        unsafe {
            // (Plain loops, not array `map`: closures may stay out of
            // line, and intrinsics outside the AVX2 function would not
            // be inlined.)
            let mut r = [_mm_setzero_ps(); 8];
            let mut u = [_mm_setzero_ps(); 8];
            for j in 0..8 {
                r[j] = _mm_loadu_ps(pp.add(3 * ix(j, k)));
                u[j] =
                    _mm_castsi128_ps(_mm_loadl_epi64(up.add(2 * ix(j, k)).cast::<__m128i>()));
            }
            let y0 = _mm256_set_m128(r[4], r[0]);
            let y1 = _mm256_set_m128(r[5], r[1]);
            let y2 = _mm256_set_m128(r[6], r[2]);
            let y3 = _mm256_set_m128(r[7], r[3]);
            let t0 = _mm256_unpacklo_ps(y0, y1);
            let t1 = _mm256_unpackhi_ps(y0, y1);
            let t2 = _mm256_unpacklo_ps(y2, y3);
            let t3 = _mm256_unpackhi_ps(y2, y3);
            p[k] = [
                F32x8(_mm256_shuffle_ps::<0x44>(t0, t2)),
                F32x8(_mm256_shuffle_ps::<0xEE>(t0, t2)),
                F32x8(_mm256_shuffle_ps::<0x44>(t1, t3)),
            ];
            let ya = _mm256_set_m128(_mm_movelh_ps(u[4], u[5]), _mm_movelh_ps(u[0], u[1]));
            let yb = _mm256_set_m128(_mm_movelh_ps(u[6], u[7]), _mm_movelh_ps(u[2], u[3]));
            c[k] = [
                F32x8(_mm256_shuffle_ps::<0x88>(ya, yb)),
                F32x8(_mm256_shuffle_ps::<0xDD>(ya, yb)),
            ];
        }
    }
    Ok(Tile { p, c })
}

/// Gather triangles `t0 .. t0 + n` (`n ≤ 8`) into lane order through a
/// stack tile, one float at a time, checking every index.
#[inline(always)]
fn gather_slow(mesh: &MeshView<f32>, t0: usize, n: usize) -> Result<Tile, BatchError> {
    let (gp, gc) = gather_lanes::<8>(mesh, t0, n)?;
    let mut tile = Tile {
        p: [[F32x8::splat(0.0); 3]; 3],
        c: [[F32x8::splat(0.0); 2]; 3],
    };
    for k in 0..3 {
        for d in 0..3 {
            tile.p[k][d] = F32x8::load(&gp[k][d]);
        }
        for d in 0..2 {
            tile.c[k][d] = F32x8::load(&gc[k][d]);
        }
    }
    Ok(tile)
}

/// Transpose eight lane vectors: `out[j][i] = rows[i][j]`.
#[inline(always)]
fn transpose8(r: [__m256; 8]) -> [__m256; 8] {
    unsafe {
        let t0 = _mm256_unpacklo_ps(r[0], r[1]);
        let t1 = _mm256_unpackhi_ps(r[0], r[1]);
        let t2 = _mm256_unpacklo_ps(r[2], r[3]);
        let t3 = _mm256_unpackhi_ps(r[2], r[3]);
        let t4 = _mm256_unpacklo_ps(r[4], r[5]);
        let t5 = _mm256_unpackhi_ps(r[4], r[5]);
        let t6 = _mm256_unpacklo_ps(r[6], r[7]);
        let t7 = _mm256_unpackhi_ps(r[6], r[7]);
        let s0 = _mm256_shuffle_ps::<0x44>(t0, t2);
        let s1 = _mm256_shuffle_ps::<0xEE>(t0, t2);
        let s2 = _mm256_shuffle_ps::<0x44>(t1, t3);
        let s3 = _mm256_shuffle_ps::<0xEE>(t1, t3);
        let s4 = _mm256_shuffle_ps::<0x44>(t4, t6);
        let s5 = _mm256_shuffle_ps::<0xEE>(t4, t6);
        let s6 = _mm256_shuffle_ps::<0x44>(t5, t7);
        let s7 = _mm256_shuffle_ps::<0xEE>(t5, t7);
        [
            _mm256_permute2f128_ps::<0x20>(s0, s4),
            _mm256_permute2f128_ps::<0x20>(s1, s5),
            _mm256_permute2f128_ps::<0x20>(s2, s6),
            _mm256_permute2f128_ps::<0x20>(s3, s7),
            _mm256_permute2f128_ps::<0x31>(s0, s4),
            _mm256_permute2f128_ps::<0x31>(s1, s5),
            _mm256_permute2f128_ps::<0x31>(s2, s6),
            _mm256_permute2f128_ps::<0x31>(s3, s7),
        ]
    }
}

/// A slice of `f32` arrays (`[f32; 3]`, `[[f32; 3]; 3]`) as its floats.
#[inline(always)]
pub(super) fn flat_mut<T: Copy>(s: &mut [T]) -> &mut [f32] {
    assert!(core::mem::size_of::<T>() % 4 == 0 && core::mem::align_of::<T>() == 4);
    let n = s.len() * (core::mem::size_of::<T>() / 4);
    // SAFETY: only used with arrays of f32, which have no padding.
    unsafe { core::slice::from_raw_parts_mut(s.as_mut_ptr().cast::<f32>(), n) }
}

/// Write `C = 3·cols3.len()` lane vectors as `lanes` row-major records
/// of `C` floats: `out[C·j + i] = col(i)[j]`, `col(i) = cols3[i / 3][i % 3]`.
#[inline(always)]
pub(super) fn write_aos(cols3: &[[F32x8; 3]], lanes: usize, out: &mut [f32]) {
    let c = 3 * cols3.len();
    let col = |i: usize| cols3[i / 3][i % 3];
    assert!(out.len() >= c * lanes && lanes <= 8);
    let dst = out.as_mut_ptr();
    let mut g = 0;
    while g < c {
        let w = (c - g).min(8);
        if w >= 3 {
            let mut rows = [unsafe { _mm256_setzero_ps() }; 8];
            for (i, r) in rows.iter_mut().enumerate().take(w) {
                *r = col(g + i).0;
            }
            let t = transpose8(rows);
            // SAFETY: record j covers out[C·j + g .. C·j + g + w], inside
            // `out` (asserted); masked lanes are not written.
            unsafe {
                if w == 8 {
                    for (j, v) in t.iter().enumerate().take(lanes) {
                        _mm256_storeu_ps(dst.add(c * j + g), *v);
                    }
                } else {
                    let idx = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
                    let m = _mm256_cmpgt_epi32(_mm256_set1_epi32(w as i32), idx);
                    for (j, v) in t.iter().enumerate().take(lanes) {
                        _mm256_maskstore_ps(dst.add(c * j + g), m, *v);
                    }
                }
            }
        } else {
            for i in 0..w {
                let mut a = [0f32; 8];
                // SAFETY: writes the 8 floats of `a`.
                unsafe { _mm256_storeu_ps(a.as_mut_ptr(), col(g + i).0) };
                for (j, x) in a.iter().enumerate().take(lanes) {
                    out[c * j + g + i] = *x;
                }
            }
        }
        g += w;
    }
}

/// A full tile of eight 3×3 frames, written as eight row-major records
/// of nine floats: the first eight columns by one 8×8 transpose and
/// eight vector stores, the ninth by scalar stores.
#[inline(always)]
fn write_frames8(m: &[[F32x8; 3]; 3], out: &mut [[[f32; 3]; 3]]) {
    assert!(out.len() >= 8);
    let dst = out.as_mut_ptr().cast::<f32>();
    let rows = [
        m[0][0].0, m[0][1].0, m[0][2].0, m[1][0].0, m[1][1].0, m[1][2].0, m[2][0].0, m[2][1].0,
    ];
    let t = transpose8(rows);
    let mut last = [0f32; 8];
    // SAFETY: `out` holds at least 8 records of 9 floats (asserted):
    // record j is dst[9j .. 9j + 9]; `last` is 8 floats.
    unsafe {
        _mm256_storeu_ps(last.as_mut_ptr(), m[2][2].0);
        for j in 0..8 {
            _mm256_storeu_ps(dst.add(9 * j), t[j]);
            *dst.add(9 * j + 8) = last[j];
        }
    }
}

/// Status codes and summary counts from the lane masks (the same logic
/// as `Status::from_guards` and `Summary::add`).
#[inline(always)]
fn statuses(
    g: &kernel::Guards<M32x8>,
    oor: M32x8,
    mirrored: M32x8,
    lanes: usize,
    status: &mut [Status],
    sum: &mut Summary,
) -> u32 {
    let bits = [g.non_finite, g.positions, g.uvs, oor, mirrored].map(M32x8::bits);
    lane_statuses(bits, lanes, status, sum)
}

/// Stream `blocks` 32-byte blocks from `src` (32-byte aligned, in
/// cache) to `dst` (32-byte aligned) with non-temporal stores.
///
/// Safety: both hold `8 · blocks` floats and are 32-byte aligned.
#[inline(always)]
pub(super) unsafe fn stream_blocks(src: *const f32, dst: *mut f32, blocks: usize) {
    for k in 0..blocks {
        _mm256_stream_ps(dst.add(8 * k), _mm256_load_ps(src.add(8 * k)));
    }
}

#[target_feature(enable = "avx2")]
pub(super) unsafe fn frames_chunk(
    stream: bool,
    mesh: &MeshView<f32>,
    first: usize,
    fo: &FrameOptions,
    out: &mut [[[f32; 3]; 3]],
    status: &mut [Status],
) -> Result<Summary, BatchError> {
    let depth = fo.depth_factor::<f32>().map(|d| F32x8::splat(d as f64));
    let vector = fo.mode == Mode::Vector;
    let mut sum = Summary::default();
    let count = status.len();
    // Streaming: after `head` triangles of ordinary stores every full
    // tile (8 × 36 bytes = 9 blocks of 32) starts on a 32-byte boundary
    // and is assembled in `stage`, then streamed out.
    let head = if stream { stream_head(out.as_ptr() as usize, 36, 8, 32) } else { None };
    let (stream, head) = (head.is_some(), head.unwrap_or(0));
    let mut stage = Staged([[[0f32; 3]; 3]; 8]);
    let mut i = 0;
    while i < count {
        let lanes = if i < head { (head - i).min(count - i) } else { (count - i).min(8) };
        let tile = gather(mesh, first + i, lanes)?;
        let r = kernel::frame(&tile.p, &tile.c, fo.rule, depth, vector);
        let staged = stream && lanes == 8;
        let o: &mut [[[f32; 3]; 3]] = if staged { &mut stage.0 } else { &mut out[i..i + lanes] };
        if lanes == 8 {
            write_frames8(&r.matrix, o);
        } else {
            write_aos(&r.matrix, lanes, flat_mut(o));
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
            // SAFETY: the tile's 72 floats at a 32-byte boundary
            // (i ≥ head, 8 · 36 ≡ 0 mod 32); the stage is aligned.
            stream_blocks(stage.0.as_ptr().cast(), out[i..i + 8].as_mut_ptr().cast(), 9);
        }
        i += lanes;
    }
    if stream {
        // Order the non-temporal stores before the caller's next ones.
        _mm_sfence();
    }
    Ok(sum)
}

#[target_feature(enable = "avx2")]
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
    let depth = fo.depth_factor::<f32>().map(|d| F32x8::splat(d as f64));
    let deferred = strategy == LightStrategy::Deferred;
    let vector = fo.mode == Mode::Vector;
    let splat3 = |l: &[f32; 3]| l.map(|x| F32x8::splat(x as f64));
    let given: Vec<[F32x8; 3]> = list.iter().map(splat3).collect();
    let mut dirs = given.clone();
    let mut res = vec![[F32x8::splat(0.0); 3]; n];
    let mut scratch = vec![[0f32; 3]; n];
    let mut sum = Summary::default();
    let count = status.len();
    // Streaming: a full tile is 8 × 12n bytes = 3n blocks of 32,
    // assembled in `stage` (a vector of __m256: 32-byte aligned).
    let head = if stream { stream_head(out.as_ptr() as usize, 12 * n, 8, 32) } else { None };
    let (stream, head) = (head.is_some(), head.unwrap_or(0));
    let mut stage = vec![_mm256_setzero_ps(); if stream { 3 * n } else { 0 }];
    let mut i = 0;
    while i < count {
        let lanes = if i < head { (head - i).min(count - i) } else { (count - i).min(8) };
        let tile = gather(mesh, first + i, lanes)?;
        let (p, c) = (&tile.p, &tile.c);
        // The same sequence as the scalar driver (`scalar_lights_one`).
        if point {
            kernel::point_directions(p, &given, &mut dirs);
        }
        let r = kernel::lights(p, c, fo.rule, depth, vector, deferred, &dirs, &mut res);
        let (g, oor, mirrored) = (r.guards, r.out_of_range, r.mirrored);
        let staged = stream && lanes == 8;
        let o: &mut [[f32; 3]] = if staged {
            // SAFETY: 3n vectors of 8 floats are 8n records of 3.
            core::slice::from_raw_parts_mut(stage.as_mut_ptr().cast(), 8 * n)
        } else {
            &mut out[i * n..(i + lanes) * n]
        };
        write_aos(&res, lanes, flat_mut(o));
        let bad = statuses(
            &g,
            oor,
            mirrored,
            lanes,
            &mut status[i..i + lanes],
            &mut sum,
        );
        redo_lights(mesh, first + i, fo, list, point, strategy, &mut scratch, bad, &status[i..i + lanes], o);
        if staged {
            // SAFETY: the tile's 24n floats at a 32-byte boundary
            // (i ≥ head, 8 · 12n ≡ 0 mod 32); the stage is aligned.
            stream_blocks(stage.as_ptr().cast(), out[i * n..(i + 8) * n].as_mut_ptr().cast(), 3 * n);
        }
        i += lanes;
    }
    if stream {
        // Order the non-temporal stores before the caller's next ones.
        _mm_sfence();
    }
    Ok(sum)
}
