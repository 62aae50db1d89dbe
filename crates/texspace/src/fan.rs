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
/// degenerate triangle, the slot itself). `keys` is the number of pooling
/// keys (every key is below it).
pub(crate) fn fans(tris: &[FanTriangle], keys: usize) -> Vec<u32> {
    let slots = 3 * tris.len();
    let mut parent: Vec<u32> = (0..slots as u32).collect();
    // Every edge of every non-degenerate triangle, bucketed by its smaller
    // key (a counting sort: linear), as (larger key, triangle, edge).
    let edge = |tri: &FanTriangle, e: usize| (tri.keys[e], tri.keys[(e + 1) % 3]);
    let mut start = vec![0u32; keys + 1];
    for tri in tris.iter().filter(|t| t.group != u8::MAX) {
        for e in 0..3 {
            let (a, b) = edge(tri, e);
            if a != b {
                start[a.min(b) as usize + 1] += 1;
            }
        }
    }
    for k in 0..keys {
        start[k + 1] += start[k];
    }
    let mut fill = start.clone();
    let mut edges = vec![(0u32, 0u32); start[keys] as usize];
    for (t, tri) in tris.iter().enumerate().filter(|(_, t)| t.group != u8::MAX) {
        for e in 0..3 {
            let (a, b) = edge(tri, e);
            if a != b {
                let lo = a.min(b) as usize;
                edges[fill[lo] as usize] = (a.max(b), t as u32);
                fill[lo] += 1;
            }
        }
    }
    drop(fill);
    for lo in 0..keys {
        let bucket = &mut edges[start[lo] as usize..start[lo + 1] as usize];
        bucket.sort_unstable();
        let mut i = 0;
        while i < bucket.len() {
            let mut j = i + 1;
            while j < bucket.len() && bucket[j].0 == bucket[i].0 {
                j += 1;
            }
            // Triangles i..j share the edge {lo, hi}: join their corners at
            // both ends where they may be pooled. (Each triangle is tried
            // against the next few only, so that a hostile edge shared by
            // millions of triangles stays linear.)
            let hi = bucket[i].0;
            for x in i..j {
                for y in x + 1..j.min(x + 1 + MAX_EDGE_PARTNERS) {
                    let (ta, tb) = (bucket[x].1 as usize, bucket[y].1 as usize);
                    let (a, b) = (&tris[ta], &tris[tb]);
                    let cos = a.normal[0] * b.normal[0] + a.normal[1] * b.normal[1] + a.normal[2] * b.normal[2];
                    if ta == tb || a.group != b.group || cos.is_nan() || cos < HARD_EDGE_COSINE {
                        continue;
                    }
                    for key in [lo as u32, hi] {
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
    }
    (0..slots as u32).map(|s| find(&mut parent, s)).collect()
}
