//! MikkTSpace in pieces, in parallel, equal bit for bit to one whole call.
//!
//! What MikkTSpace gives a corner depends on the triangles around that
//! corner's welded vertex (equal position, normal and texture coordinate)
//! and their order only: the triangle's own first-order tangent, the fan of
//! neighbours reached across the sides at that vertex (the "groups") and,
//! for the averaging, their tangents and corner angles. Three things reach
//! further, and each is handled here:
//!
//! * A triangle with (nearly) zero texture area or zero derivative
//!   ("group with any") takes the orientation of the first group, at any of
//!   its three vertices, that reaches it; that group's extent depends on
//!   other such triangles at that vertex, and so on. The halo is therefore
//!   the triangles around the piece's vertices, grown through every such
//!   triangle to the triangles around its other vertices, until none is
//!   left (on an ordinary mesh: one ring).
//! * Sides shared by three or more triangles are paired in the order of
//!   the triangles (the sort puts one side's edges together, ordered by
//!   triangle), which a piece keeps.
//! * The reference edge sort's off-by-one may leave one shared side near
//!   the end of the mesh unlinked in a whole call ([`crate::mikk_edges`]
//!   tells exactly when); every piece ends with a spare triangle that takes
//!   that role, and a mesh where the whole call does lose a link is done in
//!   one call.
//!
//! Position-degenerate triangles copy the tangent of the first good triangle
//! at the same welded vertex: that triangle is in the ring. The welded ids
//! themselves differ between a piece and the whole mesh, which is harmless
//! only where members of one weld class are equal bit for bit (a class with
//! both `0.0` and `-0.0` is done in one call), all values are finite and
//! positions stay far from overflow.
//!
//! Each piece keeps its own triangles' corners and writes them straight
//! into the output; the pieces are many more than the threads, so only a
//! few pieces' MikkTSpace arrays are alive at once.

use std::collections::HashSet;
use std::hash::{BuildHasherDefault, Hasher};
use std::ops::Range;

use rayon::prelude::*;

use crate::mikk::{mikk_uv, Split};
use crate::mikk_edges::{whole_call_drops_links, Corners};

/// Which triangles a piece is given besides its own (tests weaken it to show
/// that the full halo is needed).
#[doc(hidden)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Halo {
    /// The rings around the piece's vertices, grown through triangles of
    /// zero texture area (what is exact).
    Full,
    /// Only the rings around the piece's own vertices.
    OneRing,
    /// Only the piece's own triangles.
    Own,
}

/// How [`crate::mikktspace_corners_with`] splits a primitive.
#[doc(hidden)]
#[derive(Clone, Copy, Debug)]
pub struct MikkOptions {
    /// Triangles per piece; 0 picks a size from the mesh and the threads.
    pub piece_triangles: usize,
    /// The halo given to each piece.
    pub halo: Halo,
    /// False skips the checks that send a mesh to one whole call (tests
    /// use it to show that the checks matter).
    pub checks: bool,
}

impl Default for MikkOptions {
    fn default() -> Self {
        MikkOptions { piece_triangles: 0, halo: Halo::Full, checks: true }
    }
}

/// A small multiplicative hasher for `u32` class ids.
#[derive(Default)]
struct IdHasher(u64);

impl Hasher for IdHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0.rotate_left(8) ^ b as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        }
    }
    fn write_u32(&mut self, i: u32) {
        self.0 = (i as u64 ^ self.0).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    }
}

type IdSet = HashSet<u32, BuildHasherDefault<IdHasher>>;

/// The mesh as given.
#[derive(Clone, Copy)]
pub(crate) struct Input<'a> {
    pub positions: &'a [[f32; 3]],
    pub normals: &'a [[f32; 3]],
    pub uvs: &'a [[f32; 2]],
    pub triangles: &'a [[u32; 3]],
}

/// What the pieces share: weld classes, triangle kinds, rings.
struct Prepared {
    class: Vec<u32>,
    /// Position-degenerate triangles.
    degenerate: Vec<bool>,
    /// Good triangles whose texture area or derivative is (nearly) zero.
    any: Vec<bool>,
    /// Triangles around each class: `ring[start[c]..start[c + 1]]`, in order.
    start: Vec<u32>,
    ring: Vec<u32>,
}

impl Prepared {
    fn ring(&self, c: u32) -> &[u32] {
        &self.ring[self.start[c as usize] as usize..self.start[c as usize + 1] as usize]
    }
}

/// The piece size picked when none is asked for: several pieces per thread.
pub(crate) fn auto_piece(triangles: usize) -> usize {
    (triangles / (8 * rayon::current_num_threads().max(1))).clamp(16_384, 65_536)
}

/// Tangents per corner in pieces, or `Err(why)` where the mesh must be done
/// in one call. `out` has three entries per triangle; NaN where MikkTSpace
/// gave nothing.
pub(crate) fn in_pieces(m: Input, piece: usize, opts: &MikkOptions, out: &mut [[f32; 4]]) -> Result<Split, &'static str> {
    let n = m.triangles.len();
    if piece == 0 || n < 2 * piece {
        return Err("fewer triangles than two pieces");
    }
    if m.normals.len() != m.positions.len() || m.uvs.len() != m.positions.len() {
        return Err("attributes of different lengths");
    }
    let p = prepare(m, opts.checks)?;
    // The edge-sort check runs beside the pieces (its sequential parts
    // leave a core free); where it fails, the pieces are thrown away.
    let corners = Corners { positions: m.positions, triangles: m.triangles, class: &p.class, degenerate: &p.degenerate };
    let (lost, pieces) = rayon::join(
        || opts.checks.then(|| whole_call_drops_links(&corners)),
        || {
            out.par_chunks_mut(3 * piece).enumerate().try_for_each(|(k, out)| {
                let own = k * piece..(k * piece + piece).min(n);
                let tris = halo(m, &p, own.clone(), opts.halo, 8 * piece + 65_536).ok_or("zero-texture-area regions too large for pieces")?;
                run_piece(m, &tris, own, out);
                Ok(())
            })
        },
    );
    match lost {
        Some(Some(true)) => return Err("one whole call leaves a shared side unlinked (the reference edge sort)"),
        Some(None) => return Err("too many triangles"),
        _ => {}
    }
    pieces?;
    Ok(Split::Pieces(n.div_ceil(piece)))
}

/// Weld classes, triangle kinds and rings, and the checks that send a mesh
/// to one whole call.
fn prepare(m: Input, checks: bool) -> Result<Prepared, &'static str> {
    let v = m.positions.len();
    if m.triangles.len() >= 1 << 30 {
        return Err("too many triangles");
    }
    if checks {
        let bad = (0..v).into_par_iter().any(|i| {
            m.positions[i].iter().any(|x| x.is_nan() || x.abs() > 1e30)
                || m.normals[i].iter().any(|x| !x.is_finite())
                || mikk_uv(m.uvs[i]).iter().any(|x| !x.is_finite())
        });
        if bad {
            return Err("non-finite or huge values");
        }
    }
    let class = weld_classes(m, checks)?;
    let (degenerate, any): (Vec<bool>, Vec<bool>) = m
        .triangles
        .par_iter()
        .map(|t| {
            let p = t.map(|i| m.positions[i as usize]);
            let tx = t.map(|i| mikk_uv(m.uvs[i as usize]));
            triangle_kind(p, tx)
        })
        .unzip();
    let classes = class.iter().max().map_or(0, |&c| c as usize + 1);
    let distinct = |t: &[u32; 3]| {
        let c = t.map(|i| class[i as usize]);
        [Some(c[0]), (c[1] != c[0]).then_some(c[1]), (c[2] != c[0] && c[2] != c[1]).then_some(c[2])]
    };
    let mut start = vec![0u32; classes + 1];
    for t in m.triangles {
        for c in distinct(t).into_iter().flatten() {
            start[c as usize + 1] += 1;
        }
    }
    for c in 0..classes {
        start[c + 1] += start[c];
    }
    let mut fill = start.clone();
    let mut ring = vec![0u32; start[classes] as usize];
    for (i, t) in m.triangles.iter().enumerate() {
        for c in distinct(t).into_iter().flatten() {
            ring[fill[c as usize] as usize] = i as u32;
            fill[c as usize] += 1;
        }
    }
    drop(fill);
    Ok(Prepared { class, degenerate, any, start, ring })
}

/// Weld classes as MikkTSpace welds: position, normal and texture coordinate
/// equal under `==`. Err where a class mixes `0.0` and `-0.0`.
fn weld_classes(m: Input, checks: bool) -> Result<Vec<u32>, &'static str> {
    let raw = |i: usize| {
        let (p, n, t) = (m.positions[i], m.normals[i], mikk_uv(m.uvs[i]));
        [p[0], p[1], p[2], n[0], n[1], n[2], t[0], t[1]].map(f32::to_bits)
    };
    // -0.0 == 0.0: one key for both.
    let key = |i: usize| raw(i).map(|b| if b == 0x8000_0000 { 0 } else { b });
    let mut keys: Vec<([u32; 8], u32)> = (0..m.positions.len()).into_par_iter().map(|i| (key(i), i as u32)).collect();
    keys.par_sort_unstable();
    let mut class = vec![0u32; m.positions.len()];
    let mut c = 0u32;
    for (j, (k, i)) in keys.iter().enumerate() {
        if j > 0 && keys[j - 1].0 != *k {
            c += 1;
        } else if j > 0 && checks && raw(keys[j - 1].1 as usize) != raw(*i as usize) {
            return Err("a weld class with both 0.0 and -0.0");
        }
        class[*i as usize] = c;
    }
    Ok(class)
}

/// (position-degenerate, group-with-any) of one triangle, computed as
/// MikkTSpace does (same f32 operations in the same order), with a margin:
/// anything within 1e-30 of its zero tests counts as group-with-any (more
/// halo, never less).
fn triangle_kind(p: [[f32; 3]; 3], tx: [[f32; 2]; 3]) -> (bool, bool) {
    if p[0] == p[1] || p[1] == p[2] || p[2] == p[0] {
        return (true, false);
    }
    let dt = [1, 2].map(|k| [tx[k][0] - tx[0][0], tx[k][1] - tx[0][1]]);
    let dv = [1, 2].map(|k| [p[k][0] - p[0][0], p[k][1] - p[0][1], p[k][2] - p[0][2]]);
    let area = (dt[0][0] * dt[1][1] - dt[0][1] * dt[1][0]).abs();
    let s: [f32; 3] = std::array::from_fn(|c| dt[1][1] * dv[0][c] - dt[0][1] * dv[1][c]);
    let t: [f32; 3] = std::array::from_fn(|c| -dt[1][0] * dv[0][c] + dt[0][0] * dv[1][c]);
    let len = |v: [f32; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let ok = |x: f32| x > 1e-30 && x.is_finite();
    (false, !(ok(area) && (len(s) / area) > 1e-30 && (len(t) / area) > 1e-30))
}

/// The triangles given to the piece `own` (sorted, its own among them), or
/// None when the halo grows past `cap`.
fn halo(m: Input, p: &Prepared, own: Range<usize>, how: Halo, cap: usize) -> Option<Vec<u32>> {
    if how == Halo::Own {
        return Some((own.start as u32..own.end as u32).collect());
    }
    let mut seen = IdSet::default();
    let mut work = Vec::new();
    for t in &m.triangles[own] {
        for &i in t {
            if seen.insert(p.class[i as usize]) {
                work.push(p.class[i as usize]);
            }
        }
    }
    let mut tris = Vec::new();
    while let Some(c) = work.pop() {
        for &t in p.ring(c) {
            tris.push(t);
            if how == Halo::Full && p.any[t as usize] {
                for &i in &m.triangles[t as usize] {
                    if seen.insert(p.class[i as usize]) {
                        work.push(p.class[i as usize]);
                    }
                }
            }
        }
        if tris.len() > 3 * cap {
            return None;
        }
    }
    tris.sort_unstable();
    tris.dedup();
    (tris.len() <= cap).then_some(tris)
}

/// The spare last triangle's (y, z) and texture coordinates.
const SPARE: [[f32; 2]; 3] = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];

/// One piece's call: its triangles (mesh order kept) and a spare triangle
/// beyond every position (x past the largest), so that the edge sort's
/// off-by-one falls on the spare triangle's own side.
struct PieceGeo<'a> {
    m: Input<'a>,
    tris: &'a [u32],
    own: Range<usize>,
    spare_x: f32,
    out: &'a mut [[f32; 4]],
}

impl bevy_mikktspace::Geometry for PieceGeo<'_> {
    fn num_faces(&self) -> usize {
        self.tris.len() + 1
    }
    fn num_vertices_of_face(&self, _: usize) -> usize {
        3
    }
    fn position(&self, f: usize, v: usize) -> [f32; 3] {
        match self.tris.get(f) {
            Some(&t) => self.m.positions[self.m.triangles[t as usize][v] as usize],
            None => [self.spare_x, SPARE[v][0], SPARE[v][1]],
        }
    }
    fn normal(&self, f: usize, v: usize) -> [f32; 3] {
        match self.tris.get(f) {
            Some(&t) => self.m.normals[self.m.triangles[t as usize][v] as usize],
            None => [1.0, 0.0, 0.0],
        }
    }
    fn tex_coord(&self, f: usize, v: usize) -> [f32; 2] {
        match self.tris.get(f) {
            Some(&t) => mikk_uv(self.m.uvs[self.m.triangles[t as usize][v] as usize]),
            None => SPARE[v],
        }
    }
    fn set_tangent(&mut self, ts: Option<bevy_mikktspace::TangentSpace>, f: usize, v: usize) {
        if let Some(&t) = self.tris.get(f) {
            let t = t as usize;
            if self.own.contains(&t) {
                self.out[3 * (t - self.own.start) + v] = ts.map_or([f32::NAN; 4], |t| t.tangent_encoded());
            }
        }
    }
}

fn run_piece(m: Input, tris: &[u32], own: Range<usize>, out: &mut [[f32; 4]]) {
    let max_x = tris.iter().flat_map(|&t| m.triangles[t as usize]).map(|i| m.positions[i as usize][0]).fold(f32::NEG_INFINITY, f32::max);
    let max_x = if max_x.is_finite() { max_x } else { 0.0 };
    // Strictly past every x of the piece: 2x for x > 0, 0 for x < 0, 1 for 0.
    let spare_x = max_x + max_x.abs().max(1.0);
    let mut g = PieceGeo { m, tris, own, spare_x, out };
    let _ = bevy_mikktspace::generate_tangents(&mut g);
}
