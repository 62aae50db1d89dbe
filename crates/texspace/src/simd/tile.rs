//! The tile logic every lane width shares: where streaming stores can
//! start, the aligned stage, status codes and summary counts from one bit
//! per lane, the checked slow gather, the full-tile index check of the
//! register gathers, the scalar recomputation of the lanes that are not
//! OK, and the generic frames and lights drivers ([`frames_tiles`],
//! [`lights_tiles`]) that a lane type needs only loads, stores and mask
//! bits for, with optional register gather and frame writer ([`Lanes`]:
//! the NEON and SIMD128 lanes run them; AVX2 and AVX-512 have their own
//! drivers with wider transposes and streaming stores).

// The generic drivers are not used on x86-64 (AVX2 and AVX-512 have their own).
#![cfg_attr(target_arch = "x86_64", allow(dead_code))]

use crate::frame::{FrameOptions, LightStrategy, Mode, Status};
use crate::kernel;
use crate::rule::NormalScale;
use crate::scalar::Scalar;
use crate::view::{corner_indices, scalar_lights_one, BatchError, MeshView, Summary};

/// The number of leading records `h < tile` after which the output is at
/// an `align`-byte boundary (`addr + rec·h ≡ 0 mod align`), provided each
/// full tile of `tile` records is a whole number of `align`-byte blocks:
/// where streaming (non-temporal) stores of whole tiles can start. `None`
/// when there is no such `h` (the output then takes ordinary stores).
#[cfg(target_arch = "x86_64")]
pub(super) fn stream_head(addr: usize, rec: usize, tile: usize, align: usize) -> Option<usize> {
    if (tile * rec) % align != 0 {
        return None;
    }
    (0..tile).find(|h| (addr + rec * h) % align == 0)
}

/// A tile's worth of output assembled in cache before it is streamed out,
/// aligned for the 512-bit loads that read it back.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
#[repr(C, align(64))]
pub(super) struct Staged<T>(pub(super) T);

/// Status codes and summary counts of a tile from one bit per lane of each
/// guard mask (the same logic as `Status::from_guards` and `Summary::add`),
/// shared by the AVX2 and AVX-512 drivers. Returns the lanes that are not
/// OK, which the caller recomputes with the scalar path.
#[inline(always)]
pub(super) fn lane_statuses(
    [nf, pos, uvs, oor, mir]: [u32; 5],
    lanes: usize,
    status: &mut [Status],
    sum: &mut Summary,
) -> u32 {
    let valid = (1u32 << lanes) - 1;
    let [nf, pos, uvs, oor, mir] = [nf, pos, uvs, oor, mir].map(|m| m & valid);
    let bad = nf | pos | uvs | oor;
    sum.triangles += lanes;
    if bad == 0 {
        // (A fixed length for the full tiles of each width: one or two
        // stores in line, where a variable-length fill calls `memset`.)
        match lanes {
            16 => status[..16].copy_from_slice(&[Status::OK; 16]),
            8 => status[..8].copy_from_slice(&[Status::OK; 8]),
            4 => status[..4].copy_from_slice(&[Status::OK; 4]),
            _ => status[..lanes].fill(Status::OK),
        }
        sum.ok += lanes;
        sum.mirrored += mir.count_ones() as usize;
        return 0;
    }
    for (j, s) in status.iter_mut().enumerate().take(lanes) {
        let b = |m: u32| (m >> j) & 1 == 1;
        *s = if b(nf) {
            Status::NON_FINITE
        } else if b(pos) || b(uvs) {
            Status((b(pos) as u8) | ((b(uvs) as u8) << 1))
        } else if b(oor) {
            Status::OUT_OF_RANGE
        } else {
            Status::OK
        };
    }
    let pc = |m: u32| m.count_ones() as usize;
    sum.ok += lanes - pc(bad);
    sum.mirrored += pc(mir & !bad);
    sum.degenerate_positions += pc(pos & !nf);
    sum.degenerate_uvs += pc(uvs & !nf);
    sum.non_finite += pc(nf);
    sum.out_of_range += pc(oor & !nf & !pos & !uvs);
    bad
}

/// The corners of `L` triangles from `t0` (the last repeated when `n < L`)
/// in lane order, through checked indices: `p[k][d][j]` is coordinate `d`
/// of corner `k` of lane `j`. The slow gather of both widths; an index out
/// of range is the error that names the triangle.
#[allow(clippy::type_complexity)]
pub(super) fn gather_lanes<const L: usize>(
    mesh: &MeshView<f32>,
    t0: usize,
    n: usize,
) -> Result<([[[f32; L]; 3]; 3], [[[f32; L]; 2]; 3]), BatchError> {
    let mut gp = [[[0f32; L]; 3]; 3];
    let mut gc = [[[0f32; L]; 2]; 3];
    let v = mesh.positions.len();
    for j in 0..L {
        let ix = corner_indices(mesh, t0 + j.min(n - 1), v)?;
        for k in 0..3 {
            let (p, c) = (mesh.positions[ix[k]], mesh.uvs[ix[k]]);
            for d in 0..3 {
                gp[k][d][j] = p[d];
            }
            for d in 0..2 {
                gc[k][d][j] = c[d];
            }
        }
    }
    Ok((gp, gc))
}

/// The corners of triangle `t`, whose indices the gather already checked.
#[inline(always)]
pub(super) fn corners(mesh: &MeshView<f32>, t: usize) -> ([[f32; 3]; 3], [[f32; 2]; 3]) {
    mesh.triangle(t).expect("indices were checked when gathered")
}

/// The frames of the lanes in `bad` of the tile at triangle `t0`, by the
/// scalar entry point (which supplies the finite fallback).
#[inline(always)]
pub(super) fn redo_frames(mesh: &MeshView<f32>, t0: usize, fo: &FrameOptions, mut bad: u32, status: &[Status], o: &mut [[[f32; 3]; 3]]) {
    while bad != 0 {
        let j = bad.trailing_zeros() as usize;
        bad &= bad - 1;
        let (p, c) = corners(mesh, t0 + j);
        let f = crate::frame::texture_frame(&p, &c, fo);
        debug_assert_eq!(f.status, status[j]);
        o[j] = f.matrix;
    }
}

/// The light directions (`list.len()` per triangle) of the lanes in `bad` of
/// the tile at triangle `t0`, by the scalar driver's per-triangle function.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn redo_lights(
    mesh: &MeshView<f32>,
    t0: usize,
    fo: &FrameOptions,
    list: &[[f32; 3]],
    point: bool,
    strategy: LightStrategy,
    scratch: &mut [[f32; 3]],
    mut bad: u32,
    status: &[Status],
    o: &mut [[f32; 3]],
) {
    let n = list.len();
    while bad != 0 {
        let j = bad.trailing_zeros() as usize;
        bad &= bad - 1;
        let (p, c) = corners(mesh, t0 + j);
        let st = scalar_lights_one(&p, &c, fo, list, point, strategy, scratch, &mut o[j * n..(j + 1) * n]);
        debug_assert_eq!(st, status[j]);
    }
}

/// A lane type for the generic drivers: `N` `f32` lanes implementing
/// [`Scalar`], with loads and stores of `N` floats and one bit per lane of
/// a mask. `gather` may be overridden by a register gather; it must give
/// what the default (the checked stack gather) gives.
pub(super) trait Lanes<const N: usize>: Scalar {
    /// The `N` floats of `a`.
    fn load(a: &[f32; N]) -> Self;
    /// The lanes into `a`.
    fn store(self, a: &mut [f32; N]);
    /// Bit `j` set where lane `j` of `m` is.
    fn bits(m: Self::Mask) -> u32;
    /// A tile's frames `m` (lanes `0 .. lanes`) as row-major records of
    /// nine floats. May be overridden by a register transpose; it must give
    /// what the default gives.
    #[inline(always)]
    fn write_frames(m: &[[Self; 3]; 3], lanes: usize, out: &mut [[[f32; 3]; 3]]) {
        write_records::<Self, N>(m, lanes, out.as_flattened_mut().as_flattened_mut());
    }
    /// The corners of triangles `t0 .. t0 + n` (`n ≤ N`, unused lanes
    /// repeating the last) in lane order: `p[k][d]` is coordinate `d` of
    /// corner `k`. An index out of range is the error naming the triangle.
    #[inline(always)]
    #[allow(clippy::type_complexity)]
    fn gather(mesh: &MeshView<f32>, t0: usize, n: usize) -> Result<([[Self; 3]; 3], [[Self; 2]; 3]), BatchError> {
        gather_checked::<Self, N>(mesh, t0, n)
    }
}

/// The corner indices of the full tile of `N` triangles at `t0`, when
/// every one is below `v − 1` (so that a 16-byte load from a vertex's
/// position, its xyz and the next vertex's x, stays inside the array):
/// `ix[j][k]` is corner `k` of lane `j`. `None` for a short tile or one
/// touching the last vertex or an index out of range (the caller then
/// takes the checked gather, which names a bad index).
#[inline(always)]
pub(super) fn full_tile_indices<const N: usize>(mesh: &MeshView<f32>, t0: usize, n: usize) -> Option<[[usize; 3]; N]> {
    let v = mesh.positions.len();
    if n < N || v < 2 {
        return None;
    }
    // (Plain loops: an array `map` or `from_fn` may stay out of line.)
    let mut ix = [[0usize; 3]; N];
    match mesh.indices {
        Some(all) => {
            let t = &all[t0..t0 + N];
            let lim = (v - 2) as u64;
            let mut bad = false;
            for (o, c) in ix.iter_mut().zip(t) {
                for k in 0..3 {
                    bad |= c[k] as u64 > lim;
                    o[k] = c[k] as usize;
                }
            }
            (!bad).then_some(ix)
        }
        None if 3 * (t0 + N) < v => {
            for (j, o) in ix.iter_mut().enumerate() {
                for (k, x) in o.iter_mut().enumerate() {
                    *x = 3 * (t0 + j) + k;
                }
            }
            Some(ix)
        }
        None => None,
    }
}

/// The checked stack gather (the default of [`Lanes::gather`]).
#[inline(always)]
#[allow(clippy::type_complexity)]
pub(super) fn gather_checked<L: Lanes<N>, const N: usize>(
    mesh: &MeshView<f32>,
    t0: usize,
    n: usize,
) -> Result<([[L; 3]; 3], [[L; 2]; 3]), BatchError> {
    let (gp, gc) = gather_lanes::<N>(mesh, t0, n)?;
    let mut p = [[L::splat(0.0); 3]; 3];
    let mut c = [[L::splat(0.0); 2]; 3];
    for k in 0..3 {
        for d in 0..3 {
            p[k][d] = L::load(&gp[k][d]);
        }
        for d in 0..2 {
            c[k][d] = L::load(&gc[k][d]);
        }
    }
    Ok((p, c))
}

/// Lane vectors `cols[i / 3][i % 3]` (`C = 3·cols.len()` of them) as
/// `lanes` row-major records of `C` floats: `out[C·j + i] = col(i)[j]`.
#[inline(always)]
pub(super) fn write_records<L: Lanes<N>, const N: usize>(cols: &[[L; 3]], lanes: usize, out: &mut [f32]) {
    let c = 3 * cols.len();
    let mut lane = [0f32; N];
    for (i, col) in cols.iter().flatten().enumerate() {
        col.store(&mut lane);
        for (j, x) in lane.iter().enumerate().take(lanes) {
            out[c * j + i] = *x;
        }
    }
}

/// Status codes and summary counts of a tile (see [`lane_statuses`]).
#[inline(always)]
fn tile_statuses<L: Lanes<N>, const N: usize>(
    g: &kernel::Guards<L::Mask>,
    oor: L::Mask,
    mirrored: L::Mask,
    lanes: usize,
    status: &mut [Status],
    sum: &mut Summary,
) -> u32 {
    // (Written out, not an array `map`: a mapped array may stay in memory,
    // which in WebAssembly is a store and a load of every mask per tile.)
    let bits = [L::bits(g.non_finite), L::bits(g.positions), L::bits(g.uvs), L::bits(oor), L::bits(mirrored)];
    lane_statuses(bits, lanes, status, sum)
}

/// Frames of triangles `first .. first + out.len()` on lanes `L`, tile by
/// tile, with ordinary stores: the same kernel call, statuses and scalar
/// recomputation as the AVX2 driver.
#[inline(always)]
pub(super) fn frames_tiles<L: Lanes<N>, const N: usize>(
    mesh: &MeshView<f32>,
    first: usize,
    fo: &FrameOptions,
    out: &mut [[[f32; 3]; 3]],
    status: &mut [Status],
) -> Result<Summary, BatchError> {
    assert!(out.len() == status.len() && N <= 32);
    let depth = fo.depth_factor::<f32>().map(|d| L::splat(d as f64));
    let vector = fo.mode == Mode::Vector;
    // The common case with constant rule and mode (as the AVX-512 driver
    // does), so that its loop has no dispatch on them: one straight run of
    // lane operations from the gather to the stores, which a JIT's register
    // allocator (V8's, for SIMD128) handles far better than values live
    // across the rule's branches.
    if fo.rule == NormalScale::Estimate && depth.is_none() && !vector {
        frames_loop::<L, N>(mesh, first, fo, NormalScale::Estimate, None, false, out, status)
    } else {
        frames_loop::<L, N>(mesh, first, fo, fo.rule, depth, vector, out, status)
    }
}

/// The loop of [`frames_tiles`] with the rule, depth and mode given.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn frames_loop<L: Lanes<N>, const N: usize>(
    mesh: &MeshView<f32>,
    first: usize,
    fo: &FrameOptions,
    rule: NormalScale,
    depth: Option<L>,
    vector: bool,
    out: &mut [[[f32; 3]; 3]],
    status: &mut [Status],
) -> Result<Summary, BatchError> {
    let mut sum = Summary::default();
    let count = status.len();
    let mut i = 0;
    while i < count {
        let lanes = (count - i).min(N);
        let (p, c) = L::gather(mesh, first + i, lanes)?;
        let r = kernel::frame(&p, &c, rule, depth, vector);
        let o = &mut out[i..i + lanes];
        L::write_frames(&r.matrix, lanes, o);
        let st = &mut status[i..i + lanes];
        let bad = tile_statuses::<L, N>(&r.guards, r.out_of_range, r.mirrored, lanes, st, &mut sum);
        redo_frames(mesh, first + i, fo, bad, st, o);
        i += lanes;
    }
    Ok(sum)
}

/// Light directions of triangles `first .. first + status.len()` on lanes
/// `L` (`out`: `list.len()` per triangle): the same sequence as the scalar
/// driver's `scalar_lights_one`, lane-wise.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn lights_tiles<L: Lanes<N>, const N: usize>(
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
    assert!(out.len() == status.len() * n && N <= 32);
    let depth = fo.depth_factor::<f32>().map(|d| L::splat(d as f64));
    let deferred = strategy == LightStrategy::Deferred;
    let vector = fo.mode == Mode::Vector;
    let given: Vec<[L; 3]> = list.iter().map(|l| l.map(|x| L::splat(x as f64))).collect();
    let mut dirs = given.clone();
    let mut res = vec![[L::splat(0.0); 3]; n];
    let mut scratch = vec![[0f32; 3]; n];
    let mut sum = Summary::default();
    let count = status.len();
    let mut i = 0;
    while i < count {
        let lanes = (count - i).min(N);
        let (p, c) = L::gather(mesh, first + i, lanes)?;
        if point {
            kernel::point_directions(&p, &given, &mut dirs);
        }
        let r = kernel::lights(&p, &c, fo.rule, depth, vector, deferred, &dirs, &mut res);
        let o = &mut out[i * n..(i + lanes) * n];
        write_records::<L, N>(&res, lanes, o.as_flattened_mut());
        let st = &mut status[i..i + lanes];
        let bad = tile_statuses::<L, N>(&r.guards, r.out_of_range, r.mirrored, lanes, st, &mut sum);
        redo_lights(mesh, first + i, fo, list, point, strategy, &mut scratch, bad, st, o);
        i += lanes;
    }
    Ok(sum)
}
