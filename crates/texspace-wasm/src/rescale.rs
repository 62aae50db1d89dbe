//! The per-vertex `b/a` of [`crate::vertex_frames`] under every rule at
//! once, so that a rule or depth control on per-vertex frames costs one
//! pass over the output vertices instead of a new computation.
//!
//! The core's per-vertex driver (`texspace::vertex`, module documentation)
//! gives each output vertex the angle-weighted mean of `b/a` over the OK
//! triangles of its fan, `Σ w·(b/a)_t / Σ w`, with `w` the corner angle in
//! positional space, and `b/a = 1` where a vertex has no OK triangle. The
//! fans, the weights and the unit normal do not depend on the rule: only
//! the triangles' `b/a` does. So once a mesh's vertex frames are known (the
//! output index of every corner says which fan it pooled into), one pass
//! over the triangles gives the table of every rule's per-vertex `b/a`: the
//! core's kernel (`hrows`, `guards`, then each rule's `normal_scale` and
//! third row, with the status `kernel::frame` gives) and the weighted sums,
//! in triangle order and in `f64`, as the core accumulates them. The third
//! row of vertex frame `v` under a rule is then `(b/a)_v·n̂_v`.
//!
//! This holds for vertex frames without welded positions (what
//! [`crate::vertex_frames`] computes): every OK corner pools into the fan
//! its output vertex stands for. `web/texspace/test` compares the table
//! with `vertexFrames` at each rule.

use texspace::kernel;
use texspace::{NormalScale, Status};

use crate::Mesh;

/// Columns of [`vertex_scale_table`]: the seven named rules in the ABI's
/// order ([`crate::RULES`]), then a fixed `b/a` of 1.
pub const COLUMNS: usize = 8;

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn corner_angle(p: &[[f64; 3]; 3], k: usize) -> f64 {
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let e1 = sub(p[(k + 1) % 3], p[k]);
    let e2 = sub(p[(k + 2) % 3], p[k]);
    let c = [e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]];
    let a = dot(c, c).sqrt().atan2(dot(e1, e2));
    if a.is_finite() {
        a
    } else {
        0.0
    }
}

/// The `b/a` (depth 1) of every output vertex under every rule:
/// `out[r·n + v]` for rule column `r` ([`COLUMNS`]: the named rules, then
/// fixed 1), `Σ w_c·(b/a)_t / Σ w_c` over the corners `c` of triangles OK
/// under that rule with `vertex_indices[c] = v`, and 0 where there is none
/// (the core gives such a vertex `b/a = 1` whatever the rule and depth).
///
/// * `vertex_indices`: the `3T` output indices of the mesh's vertex frames.
/// * `out`: `COLUMNS · n` floats for `n` output vertices.
pub fn vertex_scale_table(mesh: &Mesh, vertex_indices: &[u32], out: &mut [f32]) -> Result<(), String> {
    let t = mesh.triangles();
    if vertex_indices.len() != 3 * t {
        return Err(format!("{} vertex indices for {t} triangles (need {})", vertex_indices.len(), 3 * t));
    }
    if !out.len().is_multiple_of(COLUMNS) {
        return Err(format!("the table holds {} values, not a multiple of {COLUMNS}", out.len()));
    }
    let n = out.len() / COLUMNS;
    if let Some(c) = vertex_indices.iter().position(|&v| v as usize >= n) {
        return Err(format!("output vertex index {} of corner {c} is out of range (there are {n} output vertices)", vertex_indices[c]));
    }
    let view = mesh.view();
    let rules: [NormalScale; COLUMNS] = {
        let mut r = [NormalScale::Fixed(1.0); COLUMNS];
        r[..7].copy_from_slice(&crate::RULES);
        r
    };
    // Σ w and Σ w·(b/a) per output vertex and rule, vertex-major (one
    // vertex's sums share cache lines).
    let mut acc = vec![[0.0f64; 2 * COLUMNS]; n];
    for tri in 0..t {
        let (p, c) = view.triangle(tri).map_err(|e| e.to_string())?;
        let h = kernel::hrows(&p, &c);
        let g = kernel::guards(&p, &c, &h);
        if g.non_finite {
            return Err(mesh.non_finite_error());
        }
        if g.positions || g.uvs {
            continue;
        }
        // kernel::direction_matrix's rows 0 and 1 do not depend on the rule.
        let rows01 = kernel::direction_matrix(&h, 1.0f32);
        let finite01 = rows01[..2].iter().flatten().all(|x| x.is_finite());
        let pf = p.map(|v| v.map(f64::from));
        let cw = [0, 1, 2].map(|k| corner_angle(&pf, k));
        let mut ba = [f64::NAN; COLUMNS];
        for (r, &rule) in rules.iter().enumerate() {
            // As kernel::frame: row 2 = n·k, and the status of the matrix.
            let k = kernel::normal_scale(&h, rule);
            let r2 = kernel::scale3(h.n, k);
            let out_of_range = !(finite01 && r2.iter().all(|x| x.is_finite())) | !kernel::scale_in_range(&h, k);
            if Status::from_guards(&g, out_of_range).is_ok() {
                let r2 = r2.map(f64::from);
                ba[r] = dot(r2, r2).sqrt();
            }
        }
        for (j, &wc) in cw.iter().enumerate() {
            let a = &mut acc[vertex_indices[3 * tri + j] as usize];
            for (r, &b) in ba.iter().enumerate() {
                if !b.is_nan() {
                    a[2 * r] += wc;
                    a[2 * r + 1] += wc * b;
                }
            }
        }
    }
    for (v, a) in acc.iter().enumerate() {
        for r in 0..COLUMNS {
            let (w, wba) = (a[2 * r], a[2 * r + 1]);
            out[r * n + v] = if w > 0.0 { (wba * (1.0 / w)) as f32 } else { 0.0 };
        }
    }
    Ok(())
}
