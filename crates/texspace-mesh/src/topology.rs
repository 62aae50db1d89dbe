//! Edge topology over welded positions: boundary, non-manifold and UV-seam edges.

use crate::mesh::Mesh;

/// Edge statistics of a mesh, over edges between welded positions
/// ([`Mesh::position_ids`]).
///
/// An edge is an unordered pair of distinct position ids joined by a side of
/// at least one triangle. Its incident triangle sides are counted (a triangle
/// using the same edge twice counts twice).
///
/// * boundary edge: exactly one incident side;
/// * non-manifold edge: more than two incident sides;
/// * UV-seam edge: at least two incident sides that do not all carry the same
///   texture coordinates (bit-equal) at both ends, i.e. the texture is cut
///   along the edge. Vertices that differ only in their normal (an OBJ `vn`
///   split) are not a seam. Boundary edges are never seams.
///
/// Triangle sides whose two ends have the same position id (welded-degenerate
/// triangles) belong to no edge; they are counted in `collapsed_sides`.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Topology {
    /// Number of distinct edges.
    pub edges: usize,
    /// Edges with exactly one incident triangle side.
    pub boundary_edges: Vec<[u32; 2]>,
    /// Edges with more than two incident triangle sides.
    pub non_manifold_edges: Vec<[u32; 2]>,
    /// Edges along which the texture coordinates are discontinuous.
    pub uv_seam_edges: Vec<[u32; 2]>,
    /// Triangle sides whose ends weld to the same position.
    pub collapsed_sides: usize,
}

impl Mesh {
    /// Computes the [`Topology`] of the mesh (edges as sorted pairs of
    /// position ids, each list sorted). Triangles with out-of-range indices
    /// are ignored.
    pub fn topology(&self) -> Topology {
        let n = self
            .positions
            .len()
            .min(self.uvs.len())
            .min(self.position_ids.len());
        // Each side as (hi id, vertex at lo, vertex at hi) in the bucket of
        // its lo id: a counting sort on the lo id (dense: ids are 0..max),
        // then each bucket's few sides sorted by the hi id. O(sides), 12
        // bytes a side; the texture coordinates are compared only within
        // an edge's group.
        let uvkey = |v: u32| self.uvs[v as usize].map(|c| if c == 0.0 { 0 } else { c.to_bits() });
        let valid = |tri: &&[u32; 3]| tri.iter().all(|&i| (i as usize) < n);
        // (lo id, hi id, vertex at lo, vertex at hi); `None` when collapsed.
        let side = |tri: &[u32; 3], k: usize| {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            let (pa, pb) = (self.position_ids[a as usize], self.position_ids[b as usize]);
            match pa.cmp(&pb) {
                std::cmp::Ordering::Equal => None,
                std::cmp::Ordering::Less => Some((pa, pb, a, b)),
                std::cmp::Ordering::Greater => Some((pb, pa, b, a)),
            }
        };
        let ids = self.position_ids[..n]
            .iter()
            .copied()
            .max()
            .map_or(0, |m| m as usize + 1);
        // `end[lo]`: first the count of lo's sides, then (prefix sums) where
        // its bucket begins, then (after the scatter) where it ends.
        let mut end = vec![0usize; ids];
        let mut collapsed = 0;
        for tri in self.indices.iter().filter(valid) {
            for k in 0..3 {
                match side(tri, k) {
                    None => collapsed += 1,
                    Some((lo, ..)) => end[lo as usize] += 1,
                }
            }
        }
        let mut total = 0;
        for e in end.iter_mut() {
            (*e, total) = (total, total + *e);
        }
        let mut sides: Vec<(u32, u32, u32)> = vec![(0, 0, 0); total];
        for tri in self.indices.iter().filter(valid) {
            for k in 0..3 {
                if let Some((lo, hi, a, b)) = side(tri, k) {
                    let at = &mut end[lo as usize];
                    sides[*at] = (hi, a, b);
                    *at += 1;
                }
            }
        }
        let mut topo = Topology {
            collapsed_sides: collapsed,
            ..Topology::default()
        };
        let mut begin = 0;
        for (lo, &stop) in end.iter().enumerate() {
            let bucket = &mut sides[begin..stop];
            begin = stop;
            bucket.sort_unstable_by_key(|s| s.0);
            let lo = lo as u32;
            for group in bucket.chunk_by(|x, y| x.0 == y.0) {
                let (hi, a0, b0) = group[0];
                topo.edges += 1;
                match group.len() {
                    1 => topo.boundary_edges.push([lo, hi]),
                    len => {
                        if len > 2 {
                            topo.non_manifold_edges.push([lo, hi]);
                        }
                        let same = |v: u32, w: u32| v == w || uvkey(v) == uvkey(w);
                        if !group[1..]
                            .iter()
                            .all(|&(_, a, b)| same(a, a0) && same(b, b0))
                        {
                            topo.uv_seam_edges.push([lo, hi]);
                        }
                    }
                }
            }
        }
        topo
    }
}
