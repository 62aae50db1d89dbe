//! Which neighbour links one whole MikkTSpace call would miss.
//!
//! The reference code (and `bevy_mikktspace`'s default, byte-compatible
//! build) pairs triangle edges after a quick sort with a known off-by-one:
//! the edges whose smaller welded corner id is the largest such id (`M`)
//! are left in an order that is only partly sorted, so two edges of one
//! shared side can end up apart and are then not linked as neighbours.
//! Which ids the welded corners get (the first member of each weld class in
//! the order the weld's bucket sort and k-d split leave them) and where the
//! quick sort leaves the `M` edges both depend on the whole mesh.
//!
//! The pieces of [`crate::mikk_pieces`] each end with a spare triangle
//! that takes the role of `M`, so they miss no link; they can equal one
//! whole call only where that call misses none either. This module works
//! out, exactly as the whole call would, the welded ids, `M`, and the order
//! the quick sort leaves the `M` edges in, and says whether a link is lost.
//! It runs the weld's bucket split in parallel and follows the quick sort
//! only into the parts that hold `M` edges (about two passes over the edges).
//! Usually neither is needed: bounds on each class's id single out the few
//! edges that can hold `M`, only their buckets are welded, and where no
//! order of the `M` edges can lose a link the quick sort is not followed
//! ([`no_link_lost_near_the_end`]; tested against the full simulation).

use rayon::prelude::*;

/// The weld's bucket count along the longest side of the bounding box.
const BUCKETS: usize = 2048;
/// The quick sort's fixed seed in the reference code.
const SORT_SEED: u32 = 39_871_946;

/// Inputs shared with the piece driver.
pub(crate) struct Corners<'a> {
    pub positions: &'a [[f32; 3]],
    pub triangles: &'a [[u32; 3]],
    /// Weld class of every vertex (equal position, normal and texture
    /// coordinate under `==`).
    pub class: &'a [u32],
    /// Position-degenerate triangles (two corners at one position).
    pub degenerate: &'a [bool],
}

/// Whether one whole call would leave a shared side unlinked; `None` when it
/// cannot be told (more than 2^30 triangles).
pub(crate) fn whole_call_drops_links(c: &Corners) -> Option<bool> {
    whole_call_drops_links_with(c, true)
}

/// [`whole_call_drops_links`], with or without the shortcut for the common case.
fn whole_call_drops_links_with(c: &Corners, shortcut: bool) -> Option<bool> {
    let n = c.triangles.len();
    if n >= 1 << 30 {
        return None;
    }
    // The corner list in the order MikkTSpace builds it: good triangles,
    // then degenerate ones, each in the mesh's order, three corners each.
    let order: Vec<u32> = (0..n as u32).filter(|&t| !c.degenerate[t as usize]).chain((0..n as u32).filter(|&t| c.degenerate[t as usize])).collect();
    let good = n - c.degenerate.iter().filter(|&&d| d).count();
    let corners = 3 * n;
    if corners == 0 {
        return Some(false);
    }
    let classes = c.class.iter().max().map_or(0, |&m| m as usize + 1);
    if shortcut && no_link_lost_near_the_end(c, &order, good, classes) {
        return Some(false);
    }
    let rep = welded_ids(c, &order, corners, None)?;
    let id = |t: usize, k: usize| rep[c.class[c.triangles[t][k] as usize] as usize];
    // Edges of the good triangles: (min id, index 3 g + side).
    let mut edges: Vec<(u32, u32)> = (0..good)
        .into_par_iter()
        .flat_map_iter(|g| {
            let t = order[g] as usize;
            (0..3).map(move |s| (id(t, s).min(id(t, (s + 1) % 3)), (3 * g + s) as u32))
        })
        .collect();
    let Some(m) = edges.iter().map(|e| e.0).max() else {
        return Some(false);
    };
    if !sort_keys_holding(&mut edges, m) {
        return None;
    }
    let start = edges.iter().rposition(|e| e.0 != m).map_or(0, |p| p + 1);
    // (larger id, directed ids, good-triangle index) of each `M` edge, in
    // the order the quick sort left them.
    let mut bad: Vec<BadEdge> = edges[start..]
        .iter()
        .map(|e| {
            let (g, s) = (e.1 as usize / 3, e.1 as usize % 3);
            let t = order[g] as usize;
            let dir = (id(t, s), id(t, (s + 1) % 3));
            BadEdge { i1: dir.0.max(dir.1), dir, f: g as u32 }
        })
        .collect();
    drop(edges);
    // The reference then sorts each run of equal larger ids by triangle,
    // all runs but the last.
    let mut runs: Vec<(usize, usize)> = Vec::new();
    for (k, e) in bad.iter().enumerate() {
        match runs.last_mut() {
            Some(r) if bad[r.0].i1 == e.i1 => r.1 = k + 1,
            _ => runs.push((k, k + 1)),
        }
    }
    runs.pop();
    for (a, b) in runs {
        bad[a..b].sort_unstable_by_key(|e| e.f);
    }
    let mut sorted = bad.clone();
    sorted.sort_unstable_by_key(|e| (e.i1, e.f));
    Some(links(&bad) != links(&sorted))
}

/// The common case, without following the quick sort: where the `M` edges
/// (worked out from the weld ids of the few classes that can hold `M`) are
/// such that no order of them loses a link. False: not shown (the full
/// simulation decides).
///
/// A class's id is the id of one of its corners, so each edge's smaller id
/// lies between bounds from its classes' smallest and largest corner ids;
/// `M` is at least the largest lower bound, and only edges whose upper
/// bound reaches it can hold `M`. On meshes whose triangle order follows
/// the surface these are a few edges at the end of the mesh, in a few
/// weld buckets.
fn no_link_lost_near_the_end(c: &Corners, order: &[u32], good: usize, classes: usize) -> bool {
    let (mut lo, mut hi) = (vec![u32::MAX; classes], vec![0u32; classes]);
    for &t in order {
        for k in 0..3 {
            let cl = c.class[c.triangles[t as usize][k] as usize] as usize;
            let id = (t << 2) | k as u32;
            lo[cl] = lo[cl].min(id);
            hi[cl] = hi[cl].max(id);
        }
    }
    let ends = |g: usize, s: usize| {
        let t = &c.triangles[order[g] as usize];
        (c.class[t[s] as usize] as usize, c.class[t[(s + 1) % 3] as usize] as usize)
    };
    let Some(floor) = (0..good).into_par_iter().flat_map_iter(|g| (0..3).map(move |s| ends(g, s))).map(|(a, b)| lo[a].min(lo[b])).max() else {
        return true;
    };
    let candidates: Vec<(usize, usize)> = (0..good)
        .into_par_iter()
        .flat_map_iter(|g| (0..3).map(move |s| (g, s)))
        .filter(|&(g, s)| {
            let (a, b) = ends(g, s);
            hi[a].min(hi[b]) >= floor
        })
        .collect();
    if candidates.len() > 1 << 18 {
        return false;
    }
    let mut need = vec![false; classes];
    for &(g, s) in &candidates {
        let (a, b) = ends(g, s);
        need[a] = true;
        need[b] = true;
    }
    let wanted = |cl: u32| need[cl as usize];
    let Some(rep) = welded_ids(c, order, 3 * c.triangles.len(), Some((&wanted, BUCKETS / 8))) else { return false };
    let dir = |g: usize, s: usize| {
        let (a, b) = ends(g, s);
        (rep[a], rep[b])
    };
    let Some(m) = candidates.iter().map(|&(g, s)| dir(g, s).0.min(dir(g, s).1)).max() else { return true };
    let bad: Vec<(u32, u32)> = candidates.iter().map(|&(g, s)| dir(g, s)).filter(|d| d.0.min(d.1) == m).collect();
    let key = |d: &(u32, u32)| d.0.max(d.1);
    let one_key = bad.iter().all(|d| key(d) == key(&bad[0]));
    // Two edges: in either order they are next to each other.
    if bad.len() <= 1 || (one_key && bad.len() <= 2) {
        return true;
    }
    // No two edges that could be linked at all.
    !bad.iter().enumerate().any(|(i, a)| bad[i + 1..].iter().any(|b| (b.1, b.0) == *a))
}

#[derive(Clone, Copy)]
struct BadEdge {
    i1: u32,
    dir: (u32, u32),
    f: u32,
}

/// The reference's pairing of edges in the given order: each unlinked edge
/// links to the first unlinked edge of opposite direction among the run of
/// equal keys right after it. Returned as sorted (triangle, triangle, key).
fn links(edges: &[BadEdge]) -> Vec<(u32, u32, u32)> {
    let key = |e: &BadEdge| (e.dir.0.min(e.dir.1), e.i1);
    let mut linked = vec![false; edges.len()];
    let mut out = Vec::new();
    for a in 0..edges.len() {
        if linked[a] {
            continue;
        }
        let ea = &edges[a];
        let partner = (a + 1..edges.len()).take_while(|&b| key(&edges[b]) == key(ea)).find(|&b| !linked[b] && edges[b].dir == (ea.dir.1, ea.dir.0));
        if let Some(b) = partner {
            linked[a] = true;
            linked[b] = true;
            let (x, y) = (ea.f.min(edges[b].f), ea.f.max(edges[b].f));
            out.push((x, y, ea.i1));
        }
    }
    out.sort_unstable();
    out
}

/// The id each weld class gets in a whole call: the corner id
/// (`face << 2 | corner`) of its first member in the order the weld's
/// bucket sort and k-d split leave the corners.
///
/// With `only` = (wanted class, most buckets): only the buckets holding a
/// wanted class are split (None where they are more than that).
fn welded_ids(c: &Corners, order: &[u32], corners: usize, only: Option<(&(dyn Fn(u32) -> bool + Sync), usize)>) -> Option<Vec<u32>> {
    let vertex = |i: usize| c.triangles[order[i / 3] as usize][i % 3] as usize;
    let pos = |i: usize| c.positions[vertex(i)];
    let fv = |i: usize| (order[i / 3] << 2) | (i % 3) as u32;
    let (min, max) = (0..corners)
        .into_par_iter()
        .fold(
            || ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]),
            |(mut lo, mut hi), i| {
                let p = pos(i);
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
                (lo, hi)
            },
        )
        .reduce(
            || ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]),
            |(a, b), (x, y)| (std::array::from_fn(|k| a[k].min(x[k])), std::array::from_fn(|k| b[k].max(y[k]))),
        );
    let d = [max[0] - min[0], max[1] - min[1], max[2] - min[2]];
    let axis = if d[1] > d[0] && d[1] > d[2] {
        1
    } else if d[2] > d[0] {
        2
    } else {
        0
    };
    let bucket = |i: usize| {
        let t = (pos(i)[axis] - min[axis]) / d[axis];
        ((BUCKETS as f32 * t.clamp(0.0, 1.0)) as u16).min(BUCKETS as u16 - 1) as usize
    };
    // A stable counting sort by bucket (the reference's sort is stable).
    let buckets: Vec<u16> = (0..corners).into_par_iter().map(|i| bucket(i) as u16).collect();
    // Only the buckets holding a wanted class (all without a filter).
    let mut wanted = vec![only.is_none(); BUCKETS];
    if let Some((f, most)) = only {
        for (i, &b) in buckets.iter().enumerate() {
            if !wanted[b as usize] && f(c.class[vertex(i)]) {
                wanted[b as usize] = true;
            }
        }
        if wanted.iter().filter(|&&w| w).count() > most {
            return None;
        }
    }
    let mut start = vec![0usize; BUCKETS + 1];
    for &b in buckets.iter().filter(|&&b| wanted[b as usize]) {
        start[b as usize + 1] += 1;
    }
    for b in 0..BUCKETS {
        start[b + 1] += start[b];
    }
    let mut fill = start.clone();
    let mut sorted = vec![0u32; start[BUCKETS]];
    for (i, &b) in buckets.iter().enumerate() {
        if wanted[b as usize] {
            sorted[fill[b as usize]] = i as u32;
            fill[b as usize] += 1;
        }
    }
    drop(buckets);
    let classes = c.class.iter().max().map_or(0, |&m| m as usize + 1);
    let firsts: Vec<Vec<(u32, u32)>> = (0..BUCKETS)
        .into_par_iter()
        .filter(|&b| wanted[b])
        .map(|b| {
            let mut buf: Vec<Welded> = sorted[start[b]..start[b + 1]]
                .iter()
                .map(|&i| {
                    let i = i as usize;
                    Welded { p: pos(i), class: c.class[vertex(i)], id: fv(i) }
                })
                .collect();
            let mut out = Vec::new();
            let mut seen: Vec<u32> = Vec::new();
            split(&mut buf, &mut |leaf: &[Welded]| {
                // The first member of each class in the leaf gives its id.
                seen.clear();
                for w in leaf {
                    let first = if seen.len() < 64 { !seen.contains(&w.class) } else { !leaf.iter().take_while(|x| x.id != w.id).any(|x| x.class == w.class) };
                    if first {
                        seen.push(w.class);
                        out.push((w.class, w.id));
                    }
                }
            });
            out
        })
        .collect();
    let mut rep = vec![u32::MAX; classes];
    for (cl, id) in firsts.into_iter().flatten() {
        rep[cl as usize] = id;
    }
    Some(rep)
}

/// A corner in the weld: position, weld class, corner id.
struct Welded {
    p: [f32; 3],
    class: u32,
    id: u32,
}

/// The weld's k-d split of one bucket: halves at the middle of the longest
/// side of the bounding box (pairs swapped from both ends), down to groups
/// whose middle no longer lies strictly inside; `leaf` sees each group in
/// the order the split leaves it.
fn split<F: FnMut(&[Welded])>(buf: &mut [Welded], leaf: &mut F) {
    if buf.len() < 2 {
        leaf(buf);
        return;
    }
    let (mut lo, mut hi) = (buf[0].p, buf[0].p);
    for Welded { p, .. } in buf.iter() {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let d = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
    let c = if d[1] > d[0] && d[1] > d[2] {
        1
    } else if d[2] > d[0] {
        2
    } else {
        0
    };
    let sep = 0.5f32 * (hi[c] + lo[c]);
    // (A non-finite middle, where the reference stops welding, cannot occur:
    // positions beyond 1e30 are done in one call.)
    if !(sep.is_finite() && lo[c] < sep && sep < hi[c]) {
        leaf(buf);
        return;
    }
    // [first, end): not yet placed. Take the first from the left at or
    // above `sep` and the last from the right below it; swap.
    let (mut first, mut end) = (0usize, buf.len());
    while end - first >= 2 {
        let a = (first..end).find(|&i| buf[i].p[c] >= sep);
        let from = a.map_or(end, |a| a + 1);
        let b = (from..end).rev().find(|&i| buf[i].p[c] < sep);
        (first, end) = match (a, b) {
            (Some(a), Some(b)) => {
                buf.swap(a, b);
                (a + 1, b)
            }
            (None, Some(b)) => (end, b + 1),
            (Some(a), None) => (a, a + 1),
            (None, None) => (end, end),
        };
    }
    let part = if first < end && buf[first].p[c] < sep { first + 1 } else { first };
    let (l, g) = buf.split_at_mut(part);
    split(l, leaf);
    split(g, leaf);
}

/// Runs the reference's quick sort by key on `edges`, but only into the parts
/// that hold key `m` (the largest), so that those end where the full sort
/// leaves them. False if the sort's scans run off (they cannot on valid keys).
fn sort_keys_holding(edges: &mut [(u32, u32)], m: u32) -> bool {
    let mut stack = vec![(0usize, edges.len(), SORT_SEED)];
    while let Some((s, e, seed)) = stack.pop() {
        let v = &mut edges[s..e];
        if !v.iter().any(|x| x.0 == m) {
            continue;
        }
        if v.len() <= 2 {
            if v.len() == 2 && v[1].0 < v[0].0 {
                v.swap(0, 1);
            }
            continue;
        }
        let seed = {
            let t = seed & 31;
            let t = seed.wrapping_shl(t) | seed.wrapping_shr(32u32.wrapping_sub(t));
            seed.wrapping_add(t).wrapping_add(3)
        };
        let len = v.len();
        let pivot = v[seed.wrapping_rem(len as u32) as usize].0;
        let (mut a, mut b) = (0usize, len - 1);
        while a <= b {
            let Some(na) = (a..len).find(|&i| v[i].0 >= pivot) else {
                return false;
            };
            let Some(nb) = (0..=b).rev().find(|&i| v[i].0 <= pivot) else {
                return false;
            };
            (a, b) = (na, nb);
            if a <= b {
                v.swap(a, b);
                a = a.saturating_add(1);
                b = b.saturating_sub(1);
            }
        }
        if a < b + 1 {
            return false;
        }
        stack.push((s, s + b + 1, seed));
        stack.push((s + a, e, seed));
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A jittered k × k grid of unique vertices, its triangles in row order
    /// with nearby swaps (seeded).
    fn grid(k: u32, seed: u64) -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
        let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        let mut rnd = move |b: u64| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x % b
        };
        let mut p = vec![];
        for i in 0..=k {
            for j in 0..=k {
                p.push([j as f32 + rnd(100) as f32 * 1e-3, i as f32 + rnd(100) as f32 * 1e-3, rnd(100) as f32 * 1e-3]);
            }
        }
        let w = k + 1;
        let mut t = vec![];
        for i in 0..k {
            for j in 0..k {
                let (a, b, c, d) = (i * w + j, i * w + j + 1, (i + 1) * w + j, (i + 1) * w + j + 1);
                t.push([a, b, c]);
                t.push([b, d, c]);
            }
        }
        let n = t.len() as u64;
        for _ in 0..rnd(n) {
            let a = rnd(n) as usize;
            let b = (a + rnd(3 * k as u64) as usize).min(n as usize - 1);
            t.swap(a, b);
        }
        (p, t)
    }

    #[test]
    fn the_shortcut_never_contradicts_the_full_simulation() {
        let (mut short, mut lost) = (0, 0);
        for seed in 0..1500u64 {
            let (p, t) = grid(3 + (seed % 23) as u32, seed);
            let class: Vec<u32> = (0..p.len() as u32).collect();
            let degenerate = vec![false; t.len()];
            let c = Corners { positions: &p, triangles: &t, class: &class, degenerate: &degenerate };
            let full = whole_call_drops_links_with(&c, false).unwrap();
            let with = whole_call_drops_links_with(&c, true).unwrap();
            assert_eq!(full, with, "seed {seed}");
            let order: Vec<u32> = (0..t.len() as u32).collect();
            if no_link_lost_near_the_end(&c, &order, t.len(), class.len()) {
                short += 1;
            }
            lost += full as usize;
        }
        eprintln!("shortcut taken {short} times, links lost {lost} times");
        // Both branches are exercised.
        assert!(short >= 500 && lost >= 2, "shortcut taken {short} times, links lost {lost} times");
    }
}
