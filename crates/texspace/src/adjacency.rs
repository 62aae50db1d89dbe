//! Vertex pooling for the per-vertex driver ([`crate::vertex`]): the
//! pooling key of every input vertex and the vertices of every key.

use crate::scalar::Real;

/// Bits of a coordinate for bit-equality (`−0` and `+0` alike).
pub(crate) fn key_bits<S: Real>(x: S) -> u64 {
    let x = x.to_f64();
    if x == 0.0 {
        0
    } else {
        x.to_bits()
    }
}

/// Pooling classes: `key[v]` is the smallest input vertex with the same
/// welded position id, bit-equal texture coordinates and (when given)
/// bit-equal normals; `members` lists every class's vertices, ascending.
pub(crate) struct Classes {
    /// Pooling key per input vertex (itself when nothing is welded).
    pub key: Vec<u32>,
    /// CSR of the vertices of each key (`start[k]..start[k + 1]`), only
    /// when some class has several vertices.
    pub members: Option<(Vec<u32>, Vec<u32>)>,
}

impl Classes {
    /// The pooling key of vertex `v` (without a load when nothing is welded).
    #[inline(always)]
    pub fn key_of(&self, v: usize) -> u32 {
        if self.members.is_none() {
            v as u32
        } else {
            self.key[v]
        }
    }

    /// The vertices pooled under key `k` (`k` itself when nothing is welded).
    pub fn of(&self, k: u32) -> &[u32] {
        match &self.members {
            Some((start, list)) => &list[start[k as usize] as usize..start[k as usize + 1] as usize],
            None => core::slice::from_ref(&self.key[k as usize]),
        }
    }
}

/// The pooling classes of `nv` vertices. `ids`: welded position id per
/// vertex; `bits(v)`: the texture coordinate and normal bits that must
/// also agree. Linear: vertices are bucketed by id (a counting sort, or a
/// sort when the ids are sparse), and each bucket is split by its bits.
pub(crate) fn classes(nv: usize, ids: Option<&[u32]>, bits: impl Fn(usize) -> [u64; 5]) -> Classes {
    let Some(ids) = ids else {
        return Classes { key: (0..nv as u32).collect(), members: None };
    };
    // Vertices grouped by id, ascending within a group.
    let mut order: Vec<u32> = (0..nv as u32).collect();
    let max_id = ids.iter().copied().max().unwrap_or(0) as usize;
    let mut bounds: Vec<u32> = Vec::new();
    if max_id < 2 * nv + 1024 {
        let mut start = vec![0u32; max_id + 2];
        for &i in ids {
            start[i as usize + 1] += 1;
        }
        for i in 0..=max_id {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        for (v, &i) in ids.iter().enumerate() {
            order[fill[i as usize] as usize] = v as u32;
            fill[i as usize] += 1;
        }
        bounds = start;
    } else {
        order.sort_unstable_by_key(|&v| (ids[v as usize], v));
        bounds.push(0);
        for w in 1..=nv {
            if w == nv || ids[order[w] as usize] != ids[order[w - 1] as usize] {
                bounds.push(w as u32);
            }
        }
    }
    let mut key: Vec<u32> = (0..nv as u32).collect();
    let mut welded = false;
    let mut reps: Vec<(u32, [u64; 5])> = Vec::new();
    let mut sorted: Vec<([u64; 5], u32)> = Vec::new();
    for w in bounds.windows(2) {
        let group = &order[w[0] as usize..w[1] as usize];
        if group.len() < 2 {
            continue;
        }
        if group.len() <= 16 {
            reps.clear();
            for &v in group {
                let b = bits(v as usize);
                match reps.iter().find(|r| r.1 == b) {
                    Some(r) => {
                        key[v as usize] = r.0;
                        welded = true;
                    }
                    None => reps.push((v, b)),
                }
            }
        } else {
            sorted.clear();
            sorted.extend(group.iter().map(|&v| (bits(v as usize), v)));
            sorted.sort_unstable();
            for i in 1..sorted.len() {
                if sorted[i].0 == sorted[i - 1].0 {
                    key[sorted[i].1 as usize] = key[sorted[i - 1].1 as usize];
                    welded = true;
                }
            }
        }
    }
    if !welded {
        return Classes { key, members: None };
    }
    // Vertices by key, ascending (a counting sort: keys are vertices).
    let mut start = vec![0u32; nv + 1];
    for &k in &key {
        start[k as usize + 1] += 1;
    }
    for i in 0..nv {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut list = vec![0u32; nv];
    for (v, &k) in key.iter().enumerate() {
        list[fill[k as usize] as usize] = v as u32;
        fill[k as usize] += 1;
    }
    Classes { key, members: Some((start, list)) }
}
