//! The per-vertex `b/a` of [`crate::vertex_frames`] under another rule or
//! depth, without building the fans again: what a rule slider needs.
//!
//! The core's per-vertex driver (`texspace::vertex`, module documentation)
//! gives each output vertex the angle-weighted mean of `b/a` over the OK
//! triangles of its fan, `Σ w·(b/a)_t / Σ w`, with `w` the corner angle in
//! positional space, and `b/a = 1` where a vertex has no OK triangle. The
//! fans, the weights and the unit normal do not depend on the rule: only
//! the triangles' `b/a` does. So once a mesh's vertex frames are known (the
//! output index of every corner says which fan it pooled into), a new rule
//! costs one pass of the core's per-triangle kernel and a weighted sum per
//! corner, and the third row of each vertex frame is `(b/a)_v·n̂_v`.
//!
//! This holds for vertex frames without welded positions (what
//! [`crate::vertex_frames`] computes): every OK corner pools into the fan
//! its output vertex stands for. The sums run in triangle order in `f64`,
//! as the core accumulates them; `web/texspace/test` compares the result
//! with `vertexFrames` at the new rule.

use texspace::{batch, FrameOptions, Status};

use crate::Mesh;

/// The angle at every corner in positional space (`3T` weights, radians;
/// 0 where it is not finite), the weight the core's per-vertex driver
/// gives a corner: `atan2(|e1 × e2|, e1·e2)` of the corner's two edges, in
/// `f64`.
pub fn corner_weights(mesh: &Mesh, out: &mut [f64]) -> Result<(), String> {
    let t = mesh.triangles();
    if out.len() != 3 * t {
        return Err(format!("corner weights output holds {} values for {t} triangles", out.len()));
    }
    let nv = mesh.positions.len();
    for tri in 0..t {
        let mut p = [[0.0f64; 3]; 3];
        for (k, pk) in p.iter_mut().enumerate() {
            let v = mesh.corner(3 * tri + k);
            if v >= nv {
                return Err(crate::index_error(3 * tri + k, v as i64, nv));
            }
            *pk = mesh.positions[v].map(f64::from);
        }
        for k in 0..3 {
            out[3 * tri + k] = corner_angle(&p, k);
        }
    }
    Ok(())
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn corner_angle(p: &[[f64; 3]; 3], k: usize) -> f64 {
    let e1 = sub(p[(k + 1) % 3], p[k]);
    let e2 = sub(p[(k + 2) % 3], p[k]);
    let c = cross(e1, e2);
    let a = dot(c, c).sqrt().atan2(dot(e1, e2));
    if a.is_finite() {
        a
    } else {
        0.0
    }
}

/// Triangles per pass of the core (a bounded scratch buffer).
const CHUNK: usize = 16 * 1024;

/// `b/a` (depth included) of each output vertex under `opts`:
/// `out[v] = Σ w_c·(b/a)_t / Σ w_c` over the corners `c` of OK triangles
/// with `vertex_indices[c] = v`, 1 where there is none.
///
/// * `vertex_indices`: the `3T` output indices of the mesh's vertex frames.
/// * `weights`: the `3T` corner weights of [`corner_weights`].
/// * `out`: one value per output vertex.
pub fn vertex_normal_scales(mesh: &Mesh, opts: FrameOptions, vertex_indices: &[u32], weights: &[f64], out: &mut [f32]) -> Result<(), String> {
    let t = mesh.triangles();
    if vertex_indices.len() != 3 * t || weights.len() != 3 * t {
        return Err(format!(
            "{} vertex indices and {} corner weights for {t} triangles (need {} of each)",
            vertex_indices.len(),
            weights.len(),
            3 * t
        ));
    }
    let n = out.len();
    if let Some(c) = vertex_indices.iter().position(|&v| v as usize >= n) {
        return Err(format!("output vertex index {} of corner {c} is out of range (there are {n} output vertices)", vertex_indices[c]));
    }
    let view = mesh.view();
    let bo = crate::one_thread(opts);
    let mut m = vec![[[0.0f32; 3]; 3]; CHUNK.min(t)];
    let mut st = vec![Status::OK; CHUNK.min(t)];
    let mut wba = vec![0.0f64; n];
    let mut w = vec![0.0f64; n];
    let mut first = 0;
    while first < t {
        let len = CHUNK.min(t - first);
        let s = batch::frames_range(&view, &bo, first, &mut m[..len], &mut st[..len]).map_err(|e| e.to_string())?;
        mesh.finite(&s)?;
        for (i, (f, s)) in m[..len].iter().zip(&st[..len]).enumerate() {
            if !s.is_ok() {
                continue;
            }
            let r2 = f[2].map(f64::from);
            let ba = dot(r2, r2).sqrt();
            let c0 = 3 * (first + i);
            for c in c0..c0 + 3 {
                let v = vertex_indices[c] as usize;
                w[v] += weights[c];
                wba[v] += weights[c] * ba;
            }
        }
        first += len;
    }
    for ((o, &w), &wba) in out.iter_mut().zip(&w).zip(&wba) {
        *o = if w > 0.0 { (wba * (1.0 / w)) as f32 } else { 1.0 };
    }
    Ok(())
}
