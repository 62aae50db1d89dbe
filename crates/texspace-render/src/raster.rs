//! Triangle set-up, near-plane clipping and rasterization into a buffer of
//! (triangle, perspective-correct barycentrics) per sample.
//!
//! Determinism: the image is cut into bands of rows; each band is written by
//! one task, which visits the triangles in index order and keeps the first of
//! equal depths (strict `<`). No sample is written by two tasks, so the result
//! does not depend on the thread count. Shared edges are owned by exactly one
//! of their triangles (an antisymmetric fill rule), so no sample is covered
//! twice or missed along an edge.

use crate::camera::{Camera, Projection};
use crate::math::up;
use rayon::prelude::*;

/// Rows per band (a unit of parallel work).
pub(crate) const BAND: usize = 16;

/// A rasterized sample: which triangle, and its barycentric weights.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Sample {
    pub tri: u32,
    pub bary: [f32; 3],
    depth: f64,
}

impl Sample {
    pub(crate) const EMPTY: Sample = Sample { tri: u32::MAX, bary: [0.0; 3], depth: f64::INFINITY };
}

/// One screen-space triangle (a piece of a clipped source triangle).
pub(crate) struct Piece {
    tri: u32,
    xy: [[f64; 2]; 3],
    /// `1/w` at each corner (1 for orthographic).
    inv_w: [f64; 3],
    /// Source-triangle barycentrics divided by `w`.
    bw: [[f64; 3]; 3],
    /// Depth key, linear in screen space; smaller is nearer.
    depth: [f64; 3],
    ymin: usize,
    ymax: usize,
}

#[derive(Clone, Copy)]
struct ClipVertex {
    v: [f64; 3],
    b: [f64; 3],
}

fn clip_near(poly: &[ClipVertex], near: f64) -> Vec<ClipVertex> {
    // Keep z ≤ −near (in front of the camera).
    let inside = |c: &ClipVertex| c.v[2] <= -near;
    let mut out = Vec::with_capacity(poly.len() + 2);
    for i in 0..poly.len() {
        let a = poly[i];
        let b = poly[(i + 1) % poly.len()];
        if inside(&a) {
            out.push(a);
        }
        if inside(&a) != inside(&b) {
            let t = (-near - a.v[2]) / (b.v[2] - a.v[2]);
            let lerp = |x: f64, y: f64| x + t * (y - x);
            out.push(ClipVertex {
                v: [lerp(a.v[0], b.v[0]), lerp(a.v[1], b.v[1]), -near],
                b: [lerp(a.b[0], b.b[0]), lerp(a.b[1], b.b[1]), lerp(a.b[2], b.b[2])],
            });
        }
    }
    out
}

/// Projects and clips every triangle (in index order).
pub(crate) fn setup(
    camera: &Camera,
    positions: &[[f32; 3]],
    indices: &[[u32; 3]],
    width: usize,
    height: usize,
    cull_back: bool,
) -> Vec<Vec<Piece>> {
    let axes = camera.axes();
    let aspect = width as f64 / height as f64;
    let near = camera.near as f64;
    let (persp, sx, sy) = match camera.projection {
        Projection::Perspective { fov_y_degrees } => {
            let f = 1.0 / ((fov_y_degrees as f64).to_radians() * 0.5).tan();
            (true, f / aspect, f)
        }
        Projection::Orthographic { height: h } => (false, 2.0 / (h as f64 * aspect), 2.0 / h as f64),
    };
    let view: Vec<[f64; 3]> = positions.iter().map(|p| camera.to_view(&axes, up(*p))).collect();
    indices
        .par_iter()
        .enumerate()
        .map(|(t, ix)| {
            let corners = [0, 1, 2].map(|k| ClipVertex {
                v: view[ix[k] as usize],
                b: [(k == 0) as u8 as f64, (k == 1) as u8 as f64, (k == 2) as u8 as f64],
            });
            let poly = if corners.iter().any(|c| c.v[2] > -near) { clip_near(&corners, near) } else { corners.to_vec() };
            if poly.len() < 3 {
                return Vec::new();
            }
            let proj: Vec<([f64; 2], f64, [f64; 3], f64)> = poly
                .iter()
                .map(|c| {
                    let (w, dz) = if persp { (-c.v[2], 0.0) } else { (1.0, -c.v[2]) };
                    let nx = sx * c.v[0] / w;
                    let ny = sy * c.v[1] / w;
                    let xy = [(nx + 1.0) * 0.5 * width as f64, (1.0 - ny) * 0.5 * height as f64];
                    let iw = 1.0 / w;
                    let depth = if persp { -iw } else { dz };
                    (xy, iw, [c.b[0] * iw, c.b[1] * iw, c.b[2] * iw], depth)
                })
                .collect();
            let mut pieces = Vec::new();
            for k in 1..proj.len() - 1 {
                let c = [proj[0], proj[k], proj[k + 1]];
                let area = (c[1].0[0] - c[0].0[0]) * (c[2].0[1] - c[0].0[1]) - (c[1].0[1] - c[0].0[1]) * (c[2].0[0] - c[0].0[0]);
                if !(area.abs() > 0.0) {
                    continue;
                }
                // Screen y points down, so a front face (counter-clockwise in
                // view space) has negative area here.
                if cull_back && area > 0.0 {
                    continue;
                }
                let c = if area < 0.0 { [c[0], c[2], c[1]] } else { c };
                let ylo = c.iter().map(|q| q.0[1]).fold(f64::INFINITY, f64::min);
                let yhi = c.iter().map(|q| q.0[1]).fold(f64::NEG_INFINITY, f64::max);
                if yhi < 0.0 || ylo > height as f64 || !ylo.is_finite() || !yhi.is_finite() {
                    continue;
                }
                pieces.push(Piece {
                    tri: t as u32,
                    xy: c.map(|q| q.0),
                    inv_w: c.map(|q| q.1),
                    bw: c.map(|q| q.2),
                    depth: c.map(|q| q.3),
                    ymin: (ylo - 0.5).ceil().max(0.0) as usize,
                    ymax: ((yhi - 0.5).floor().min(height as f64 - 1.0)).max(-1.0) as isize as usize,
                });
            }
            pieces
        })
        .collect()
}

/// Does this edge own samples lying exactly on it? Antisymmetric in the
/// edge's direction, so of two triangles sharing an edge exactly one does.
fn owns(a: [f64; 2], b: [f64; 2]) -> bool {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    dy > 0.0 || (dy == 0.0 && dx < 0.0)
}

fn edge(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
}

/// Rasterizes all pieces into a `width × height` sample buffer.
pub(crate) fn rasterize(pieces: &[Vec<Piece>], width: usize, height: usize) -> Result<Vec<Sample>, crate::RenderError> {
    let mut buf = crate::try_filled(width * height, Sample::EMPTY, "the sample buffer")?;
    let flat: Vec<&Piece> = pieces.iter().flatten().filter(|p| p.ymax >= p.ymin && p.ymax < height).collect();
    buf.par_chunks_mut(width * BAND).enumerate().for_each(|(band, rows)| {
        let y0 = band * BAND;
        let y1 = y0 + rows.len() / width; // exclusive
        for p in &flat {
            if p.ymax < y0 || p.ymin >= y1 {
                continue;
            }
            draw(p, rows, width, y0, y1);
        }
    });
    Ok(buf)
}

fn draw(p: &Piece, rows: &mut [Sample], width: usize, y0: usize, y1: usize) {
    let [a, b, c] = p.xy;
    let area = edge(a, b, c);
    let xlo = a[0].min(b[0]).min(c[0]);
    let xhi = a[0].max(b[0]).max(c[0]);
    let x_first = (xlo - 0.5).ceil().max(0.0) as usize;
    let x_last = (xhi - 0.5).floor().min(width as f64 - 1.0);
    if x_last < 0.0 {
        return;
    }
    let x_last = x_last as usize;
    let own = [owns(b, c), owns(c, a), owns(a, b)];
    for y in p.ymin.max(y0)..=p.ymax.min(y1 - 1) {
        let py = y as f64 + 0.5;
        let row = &mut rows[(y - y0) * width..(y - y0 + 1) * width];
        for x in x_first..=x_last {
            let q = [x as f64 + 0.5, py];
            let e = [edge(b, c, q), edge(c, a, q), edge(a, b, q)];
            let inside = (0..3).all(|k| e[k] > 0.0 || (e[k] == 0.0 && own[k]));
            if !inside {
                continue;
            }
            let l = [e[0] / area, e[1] / area, e[2] / area];
            let depth = l[0] * p.depth[0] + l[1] * p.depth[1] + l[2] * p.depth[2];
            let s = &mut row[x];
            if !(depth < s.depth) {
                continue;
            }
            // Perspective-correct: interpolate b/w and 1/w linearly in screen space.
            let iw = l[0] * p.inv_w[0] + l[1] * p.inv_w[1] + l[2] * p.inv_w[2];
            let mut bary = [0f32; 3];
            for (i, out) in bary.iter_mut().enumerate() {
                *out = ((l[0] * p.bw[0][i] + l[1] * p.bw[1][i] + l[2] * p.bw[2][i]) / iw) as f32;
            }
            *s = Sample { tri: p.tri, bary, depth };
        }
    }
}
