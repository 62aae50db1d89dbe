//! The tile logic every lane width shares: where streaming stores can
//! start, the aligned stage, status codes and summary counts from one bit
//! per lane, the checked slow gather, and the scalar recomputation of the
//! lanes that are not OK.

use crate::frame::{FrameOptions, LightStrategy, Status};
use crate::view::{corner_indices, scalar_lights_one, BatchError, MeshView, Summary};

/// The number of leading records `h < tile` after which the output is at
/// an `align`-byte boundary (`addr + rec·h ≡ 0 mod align`), provided each
/// full tile of `tile` records is a whole number of `align`-byte blocks:
/// where streaming (non-temporal) stores of whole tiles can start. `None`
/// when there is no such `h` (the output then takes ordinary stores).
pub(super) fn stream_head(addr: usize, rec: usize, tile: usize, align: usize) -> Option<usize> {
    if (tile * rec) % align != 0 {
        return None;
    }
    (0..tile).find(|h| (addr + rec * h) % align == 0)
}

/// A tile's worth of output assembled in cache before it is streamed out,
/// aligned for the 512-bit loads that read it back.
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
        status[..lanes].fill(Status::OK);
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
