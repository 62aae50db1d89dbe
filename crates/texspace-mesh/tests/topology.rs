//! `Mesh::topology` against a plain map-of-edges reading of its contract,
//! on seeded random meshes with welded positions, shared and split UVs,
//! `-0.0` against `+0.0`, collapsed sides, repeated and non-manifold
//! edges, and out-of-range indices.

mod common;

use std::collections::BTreeMap;
use texspace_mesh::{Mesh, Topology};

/// The contract of [`Topology`], written directly: every side's edge in a
/// map from (lo id, hi id) to the UV bits at both ends of each side.
fn reference(m: &Mesh) -> Topology {
    let n = m.positions.len().min(m.uvs.len()).min(m.position_ids.len());
    let bits = |v: u32| m.uvs[v as usize].map(|c| if c == 0.0 { 0 } else { c.to_bits() });
    let mut edges: BTreeMap<(u32, u32), Vec<([u32; 2], [u32; 2])>> = BTreeMap::new();
    let mut collapsed = 0;
    for tri in &m.indices {
        if tri.iter().any(|&i| i as usize >= n) {
            continue;
        }
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            let (pa, pb) = (m.position_ids[a as usize], m.position_ids[b as usize]);
            if pa == pb {
                collapsed += 1;
            } else if pa < pb {
                edges.entry((pa, pb)).or_default().push((bits(a), bits(b)));
            } else {
                edges.entry((pb, pa)).or_default().push((bits(b), bits(a)));
            }
        }
    }
    let mut t = Topology {
        edges: edges.len(),
        collapsed_sides: collapsed,
        ..Topology::default()
    };
    for ((lo, hi), sides) in edges {
        if sides.len() == 1 {
            t.boundary_edges.push([lo, hi]);
            continue;
        }
        if sides.len() > 2 {
            t.non_manifold_edges.push([lo, hi]);
        }
        if sides.iter().any(|s| *s != sides[0]) {
            t.uv_seam_edges.push([lo, hi]);
        }
    }
    t
}

fn mesh(
    positions: Vec<[f32; 3]>,
    uvs: Vec<[f32; 2]>,
    indices: Vec<[u32; 3]>,
    position_ids: Vec<u32>,
) -> Mesh {
    Mesh {
        positions,
        uvs,
        indices,
        position_ids,
        ..Mesh::default()
    }
}

#[test]
fn topology_follows_its_contract_on_random_meshes() {
    let mut rand = common::xorshift(0x853c_49e6_748f_ea9bu64);
    for case in 0..300 {
        let points = 1 + rand(12) as u32;
        let verts = 1 + rand(30) as usize;
        let uv_choices = [
            [0.0f32, 0.0],
            [-0.0, 0.0],
            [0.5, 0.25],
            [1.0, 1.0],
            [0.5, -0.0],
        ];
        let position_ids: Vec<u32> = (0..verts).map(|_| rand(points as u64) as u32).collect();
        let uvs: Vec<[f32; 2]> = (0..verts).map(|_| uv_choices[rand(5) as usize]).collect();
        let positions: Vec<[f32; 3]> = position_ids.iter().map(|&p| [p as f32, 0.0, 0.0]).collect();
        let tris = rand(40) as usize;
        // Now and then an index one past the end (ignored by the contract).
        let index = |r: &mut dyn FnMut(u64) -> u64| {
            if r(50) == 0 {
                verts as u32
            } else {
                r(verts as u64) as u32
            }
        };
        let indices: Vec<[u32; 3]> = (0..tris)
            .map(|_| [index(&mut rand), index(&mut rand), index(&mut rand)])
            .collect();
        let m = mesh(positions, uvs, indices, position_ids);
        assert_eq!(m.topology(), reference(&m), "case {case}: {m:?}");
    }
}

/// A closed tetrahedron whose UVs are cut along one edge: counted by hand.
#[test]
fn a_tetrahedron_with_one_cut_edge() {
    // Positions 0..4; vertex 4 is a second copy of position 3 with other UVs.
    let uvs = vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0], [0.5, 0.5]];
    let position_ids = vec![0, 1, 2, 3, 3];
    let indices = vec![[0, 1, 2], [0, 3, 1], [1, 3, 2], [2, 4, 0]];
    let positions = vec![[0.0; 3]; 5];
    let m = mesh(positions, uvs, indices, position_ids);
    let t = m.topology();
    assert_eq!(t.edges, 6);
    assert!(t.boundary_edges.is_empty() && t.non_manifold_edges.is_empty());
    // Position 3 carries (1, 1) in two triangles and (0.5, 0.5) in the
    // last, which shares edges 2–3 and 0–3 with them: both are seams.
    assert_eq!(t.uv_seam_edges, vec![[0, 3], [2, 3]]);
    assert_eq!(t.collapsed_sides, 0);
}
