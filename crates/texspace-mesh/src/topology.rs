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
        // (lo id, hi id, uv at lo, uv at hi), sorted. Sorted by a counting
        // sort on the lo id (dense: ids are 0..max), then each lo id's few
        // sides by a small sort: O(sides), the order of a full sort.
        let uvkey = |v: u32| self.uvs[v as usize].map(|c| if c == 0.0 { 0 } else { c.to_bits() });
        let valid = |tri: &&[u32; 3]| tri.iter().all(|&i| (i as usize) < n);
        let side = |tri: &[u32; 3], k: usize| {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            let (pa, pb) = (self.position_ids[a as usize], self.position_ids[b as usize]);
            (pa, pb, a, b)
        };
        let ids = self.position_ids[..n].iter().copied().max().map_or(0, |m| m as usize + 1);
        let mut start = vec![0usize; ids + 1];
        let mut collapsed = 0;
        for tri in self.indices.iter().filter(valid) {
            for k in 0..3 {
                let (pa, pb, _, _) = side(tri, k);
                match pa.cmp(&pb) {
                    std::cmp::Ordering::Equal => collapsed += 1,
                    _ => start[pa.min(pb) as usize + 1] += 1,
                }
            }
        }
        for i in 0..ids {
            start[i + 1] += start[i];
        }
        let mut sides: Vec<(u32, u32, [u32; 2], [u32; 2])> = vec![(0, 0, [0; 2], [0; 2]); start[ids]];
        let mut at = start.clone();
        for tri in self.indices.iter().filter(valid) {
            for k in 0..3 {
                let (pa, pb, a, b) = side(tri, k);
                let s = match pa.cmp(&pb) {
                    std::cmp::Ordering::Equal => continue,
                    std::cmp::Ordering::Less => (pa, pb, uvkey(a), uvkey(b)),
                    std::cmp::Ordering::Greater => (pb, pa, uvkey(b), uvkey(a)),
                };
                sides[at[s.0 as usize]] = s;
                at[s.0 as usize] += 1;
            }
        }
        drop(at);
        for w in start.windows(2) {
            sides[w[0]..w[1]].sort_unstable();
        }
        let mut topo = Topology {
            collapsed_sides: collapsed,
            ..Topology::default()
        };
        let mut i = 0;
        while i < sides.len() {
            let (a, b) = (sides[i].0, sides[i].1);
            let mut j = i + 1;
            while j < sides.len() && sides[j].0 == a && sides[j].1 == b {
                j += 1;
            }
            topo.edges += 1;
            let group = &sides[i..j];
            match group.len() {
                1 => topo.boundary_edges.push([a, b]),
                len => {
                    if len > 2 {
                        topo.non_manifold_edges.push([a, b]);
                    }
                    // Sorted, so the group is uniform iff first == last.
                    if group[0] != group[len - 1] {
                        topo.uv_seam_edges.push([a, b]);
                    }
                }
            }
            i = j;
        }
        topo
    }
}
