//! Which triangle corners share a per-vertex frame (used by
//! [`crate::vertex`]): the connected fans around one pooling key, as
//! MikkTSpace groups its corners.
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
//!
//! Every edge through a key has all its triangles among the key's corners,
//! so the fans of one key are found from that key's corners alone (a
//! union-find over a handful of corners), which lets the driver run keys in
//! parallel and in any order with the same result.

/// Cosine below which two adjacent triangles' normals count as more than
/// 90° apart (a hard edge). Slightly below zero, so that round-off on an
/// exact right angle (the faces of a cube) does not split a fan.
pub(crate) const HARD_EDGE_COSINE: f64 = -1e-4;

/// How many of the following triangles on one (non-manifold) edge each
/// triangle is compared with, in triangle order.
const MAX_EDGE_PARTNERS: usize = 16;

/// Up to this many corners at a key, every pair is compared directly: no
/// edge through the key can then carry more than `1 + MAX_EDGE_PARTNERS`
/// entries, so the partner limit never applies and the result is that of
/// the edge lists.
const PAIRWISE: usize = MAX_EDGE_PARTNERS / 2;

/// One corner at a key, as the fan builder sees it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Corner {
    /// Triangle number.
    pub tri: u32,
    /// Pooling keys of the triangle's three corners.
    pub keys: [u32; 3],
    /// Position of this corner in its triangle.
    pub pos: u8,
    /// False for a degenerate triangle (it joins nothing).
    pub usable: bool,
}

impl Corner {
    /// Whether this corner is the first of its key in its triangle (a
    /// triangle with a repeated key joins through its first such corner).
    fn first(&self, key: u32) -> bool {
        self.keys.iter().position(|&k| k == key) == Some(self.pos as usize)
    }
    /// The keys of the other two corners, those equal to `key` replaced by
    /// values no other corner's can equal (`tag` is the corner's index).
    fn others(&self, key: u32, tag: usize) -> [u32; 2] {
        let p = self.pos as usize;
        let o = [self.keys[(p + 1) % 3], self.keys[(p + 2) % 3]];
        let t = u32::MAX - 2 * tag as u32;
        [if o[0] == key { t } else { o[0] }, if o[1] == key { t - 1 } else { o[1] }]
    }
}

/// The root of `x` (path halving).
pub(crate) fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let p = parent[x as usize];
        parent[x as usize] = parent[p as usize];
        x = p;
    }
    x
}

/// Join two sets; the smaller index becomes the root (corners are in slot
/// order, so a fan's root is its first corner in triangle order).
fn union(parent: &mut [u32], a: u32, b: u32) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
        parent[hi as usize] = lo;
    }
}

/// The other endpoint of every edge of a triangle through `key` (once per
/// edge: a triangle with a repeated key lists an endpoint twice).
fn edges_through(keys: [u32; 3], key: u32) -> impl Iterator<Item = u32> {
    (0..3).filter_map(move |e| {
        let (a, b) = (keys[e], keys[(e + 1) % 3]);
        if a == b {
            None
        } else if a == key {
            Some(b)
        } else if b == key {
            Some(a)
        } else {
            None
        }
    })
}

/// Reusable buffers.
#[derive(Default)]
pub(crate) struct Scratch {
    entries: Vec<(u32, u32, u32)>,
}

/// The fans of the corners at `key` (in slot order): on return `parent[i]`
/// is the index of the root corner of corner `i`'s fan (itself for a
/// degenerate triangle). `joinable(i, j)` says whether two corners'
/// triangles may be joined (one sign of `Δ`, no hard edge).
pub(crate) fn fans(corners: &[Corner], key: u32, joinable: impl Fn(usize, usize) -> bool, parent: &mut Vec<u32>, scratch: &mut Scratch) {
    let m = corners.len();
    parent.clear();
    parent.extend(0..m as u32);
    if m <= PAIRWISE {
        // Two corners' triangles share an edge through the key when they
        // share another corner's key.
        let mut o = [[0u32; 2]; PAIRWISE];
        let mut joins = 0u32;
        for (i, c) in corners.iter().enumerate() {
            o[i] = c.others(key, i);
            if c.usable && c.first(key) {
                joins |= 1 << i;
            }
        }
        for i in 0..m {
            if joins >> i & 1 == 0 {
                continue;
            }
            let a = o[i];
            for j in i + 1..m {
                let b = o[j];
                let shared = a[0] == b[0] || a[0] == b[1] || a[1] == b[0] || a[1] == b[1];
                if shared && joins >> j & 1 == 1 && joinable(i, j) {
                    union(parent, i as u32, j as u32);
                }
            }
        }
    } else {
        // The edge lists through `key`: (other endpoint, triangle, corner),
        // sorted, as a whole-mesh edge sort would give them.
        let e = &mut scratch.entries;
        e.clear();
        for (i, c) in corners.iter().enumerate() {
            if c.usable && c.first(key) {
                e.extend(edges_through(c.keys, key).map(|x| (x, c.tri, i as u32)));
            }
        }
        e.sort_unstable();
        let mut i = 0;
        while i < e.len() {
            let mut j = i + 1;
            while j < e.len() && e[j].0 == e[i].0 {
                j += 1;
            }
            // Each triangle is tried against the next few on the edge only,
            // so that a hostile edge shared by millions of triangles stays
            // linear.
            for x in i..j {
                for y in x + 1..j.min(x + 1 + MAX_EDGE_PARTNERS) {
                    let (a, b) = (e[x], e[y]);
                    if a.1 != b.1 && joinable(a.2 as usize, b.2 as usize) {
                        union(parent, a.2, b.2);
                    }
                }
            }
            i = j;
        }
    }
    for i in 0..m as u32 {
        let r = find(parent, i);
        parent[i as usize] = r;
    }
}
