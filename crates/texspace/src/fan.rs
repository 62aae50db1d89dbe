//! Which triangle corners share a per-vertex frame (used by
//! [`crate::vertex`]): the connected fans around each vertex, as MikkTSpace
//! groups its corners.
//!
//! Two corners are pooled when
//!
//! * they belong to the same **pooling key**: the same input vertex, or,
//!   with welded position ids, input vertices with the same welded position
//!   and bit-equal texture coordinates (and bit-equal normals when normals
//!   are given: the vertices MikkTSpace would weld);
//! * their triangles are joined around that key by a chain of triangles
//!   each sharing an **edge** through it with the next (an edge is a pair
//!   of pooling keys), all of one **sign of `Δ`** (never across a mirror
//!   boundary), and with no step between two triangles whose unit normals
//!   are more than 90° apart (a **hard edge**).
//!
//! Degenerate triangles join nothing: their corners are attached afterwards
//! by the caller.

/// Cosine below which two adjacent triangles' normals count as more than
/// 90° apart (a hard edge). Slightly below zero, so that round-off on an
/// exact right angle (the faces of a cube) does not split a fan.
pub(crate) const HARD_EDGE_COSINE: f64 = -1e-4;

/// How many of the following triangles on one (non-manifold) edge each
/// triangle is compared with.
const MAX_EDGE_PARTNERS: usize = 16;

/// A triangle as the fan builder sees it.
#[derive(Clone, Copy)]
pub(crate) struct FanTriangle {
    /// Pooling key of each corner.
    pub keys: [u32; 3],
    /// `0` for `Δ > 0`, `1` for `Δ < 0`, `u8::MAX` for a degenerate triangle.
    pub group: u8,
    /// Unit normal `n̂` (unused for degenerate triangles).
    pub normal: [f64; 3],
}

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let p = parent[x as usize];
        parent[x as usize] = parent[p as usize];
        x = p;
    }
    x
}

/// Join two sets; the smaller slot number becomes the root (so a fan's
/// root is its first corner in triangle order).
fn union(parent: &mut [u32], a: u32, b: u32) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
        parent[hi as usize] = lo;
    }
}

/// For every corner slot `3·t + k`, the root slot of its fan (for a
/// degenerate triangle, the slot itself).
pub(crate) fn fans(tris: &[FanTriangle]) -> Vec<u32> {
    let slots = 3 * tris.len();
    let mut parent: Vec<u32> = (0..slots as u32).collect();
    // Every edge of every non-degenerate triangle as (key pair, triangle,
    // edge), sorted so that the triangles sharing an edge are adjacent.
    let mut edges: Vec<(u32, u32, u32, u8)> = Vec::with_capacity(slots);
    for (t, tri) in tris.iter().enumerate() {
        if tri.group == u8::MAX {
            continue;
        }
        for e in 0..3u8 {
            let (a, b) = (tri.keys[e as usize], tri.keys[(e as usize + 1) % 3]);
            if a != b {
                edges.push((a.min(b), a.max(b), t as u32, e));
            }
        }
    }
    edges.sort_unstable();
    let mut i = 0;
    while i < edges.len() {
        let mut j = i + 1;
        while j < edges.len() && edges[j].0 == edges[i].0 && edges[j].1 == edges[i].1 {
            j += 1;
        }
        // Triangles i..j share the edge {k0, k1}: join their corners at both
        // ends where they may be pooled.
        // (Each triangle is tried against the next few only, so that a
        // hostile edge shared by millions of triangles stays linear.)
        for x in i..j {
            for y in x + 1..j.min(x + 1 + MAX_EDGE_PARTNERS) {
                let (ta, tb) = (edges[x].2 as usize, edges[y].2 as usize);
                let (a, b) = (&tris[ta], &tris[tb]);
                let cos = a.normal[0] * b.normal[0]
                    + a.normal[1] * b.normal[1]
                    + a.normal[2] * b.normal[2];
                if ta == tb || a.group != b.group || cos.is_nan() || cos < HARD_EDGE_COSINE {
                    continue;
                }
                for key in [edges[i].0, edges[i].1] {
                    let ka = a.keys.iter().position(|&k| k == key);
                    let kb = b.keys.iter().position(|&k| k == key);
                    if let (Some(ka), Some(kb)) = (ka, kb) {
                        union(&mut parent, (3 * ta + ka) as u32, (3 * tb + kb) as u32);
                    }
                }
            }
        }
        i = j;
    }
    (0..slots as u32).map(|s| find(&mut parent, s)).collect()
}
