//! Which corners share a per-vertex frame (`texspace::vertex`, issue 11
//! item 3): only the corners of one input vertex (or of vertices identical
//! in position, uv and normal, as MikkTSpace welds them), within one fan of
//! triangles joined by edges through the vertex, of one sign of Δ, and not
//! across a hard edge (normals more than 90° apart). Hand-built meshes whose
//! expected frames are each triangle's own.

use texspace::vertex::{self, Pooling, VConvention, VertexFrames, VertexStatus};
use texspace::{batch, BatchOptions, FrameOptions, MeshView, NormalScale, Status};

fn opts() -> BatchOptions {
    BatchOptions {
        frame: FrameOptions {
            rule: NormalScale::Estimate,
            ..Default::default()
        },
        threads: Some(1),
        ..Default::default()
    }
}

fn tri_frames(mesh: &MeshView<f64>) -> Vec<[[f64; 3]; 3]> {
    let t = mesh.triangle_count().unwrap();
    let mut m = vec![[[0.0; 3]; 3]; t];
    let mut st = vec![Status::OK; t];
    batch::frames(mesh, &opts(), &mut m, &mut st).unwrap();
    assert!(st.iter().all(|s| s.is_ok()));
    m
}

/// Every corner's vertex frame equals its own triangle's frame.
fn assert_own_frames(v: &VertexFrames<f64>, m: &[[[f64; 3]; 3]], what: &str) {
    for (t, tri) in v.indices.iter().enumerate() {
        for &k in tri {
            let mv = v.matrix(k as usize);
            for r in 0..3 {
                for c in 0..3 {
                    assert!(
                        (mv[r][c] - m[t][r][c]).abs() < 1e-12,
                        "{what}: triangle {t}, output vertex {k} (input {}): {mv:?} vs {:?}",
                        v.remap[k as usize],
                        m[t]
                    );
                }
            }
        }
    }
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Two triangles that share vertex 0 and nothing else (a bow tie), with
/// ∂p/∂s in opposite directions: not one fan, so vertex 0 is split and each
/// copy has its own triangle's frame.
#[test]
fn bow_tie_vertex_is_split() {
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [-1.0, 0.0, 0.0],
        [-1.0, -1.0, 0.0],
    ];
    // Triangle B's UVs are rotated by 180° against its positions.
    let c = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [1.0, 0.0], [1.0, 1.0]];
    let ix = [[0u32, 1, 2], [0, 3, 4]];
    let mesh = MeshView {
        positions: &p,
        uvs: &c,
        indices: Some(&ix),
    };
    let m = tri_frames(&mesh);
    assert!(dot(m[0][0], m[1][0]) < 0.0, "∂p/∂s opposite");
    let (v, _) = vertex::vertex_frames(&mesh, None, &opts()).unwrap();
    assert_eq!(v.len(), 6, "vertex 0 in two fans: two copies");
    assert_eq!(&v.remap[..2], &[0, 0]);
    assert!(v.status[0].contains(VertexStatus::SPLIT));
    assert_own_frames(&v, &m, "bow tie");
}

/// Two input vertices with the same position and uv (an OBJ vertex split
/// by its normal, welded by position id) used by triangles that are not
/// adjacent: not pooled. The pooled frame would point 180° from the
/// smaller triangle's own ∂p/∂s.
#[test]
fn same_position_and_uv_but_not_adjacent_is_not_pooled() {
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 0.0, 0.0], // the twin of vertex 0
        [-1.0, 0.0, 0.0],
        [-1.0, -0.2, 0.0],
    ];
    let c = [
        [0.0, 0.0],
        [1.0, 0.0],
        [1.0, 1.0],
        [0.0, 0.0],
        [1.0, 0.0],
        [1.0, 0.2],
    ];
    let ids = [0u32, 1, 2, 0, 3, 4];
    let ix = [[0u32, 1, 2], [3, 4, 5]];
    let mesh = MeshView {
        positions: &p,
        uvs: &c,
        indices: Some(&ix),
    };
    let m = tri_frames(&mesh);
    assert!(dot(m[0][0], m[1][0]) < 0.0);
    let (v, _) = vertex::vertex_frames(&mesh, Some(&ids), &opts()).unwrap();
    assert_own_frames(&v, &m, "twins in separate triangles");
    // And the tangent at the twin is that triangle's own ∂p/∂s direction.
    let tan = v.tangents(None, VConvention::Up);
    let k = v.indices[1][0] as usize;
    let s = m[1][0];
    let len = dot(s, s).sqrt();
    let cos = (tan[k][0] * s[0] + tan[k][1] * s[1] + tan[k][2] * s[2]) / len;
    assert!(cos > 0.999, "tangent {:?} vs ∂p/∂s {s:?}", tan[k]);
}

/// Two triangles sharing an edge folded by 150° (normals 150° apart: a
/// hard edge), on shared input vertices: not pooled.
#[test]
fn hard_edge_is_not_pooled() {
    // p3 at angle a around the edge 0–1 from +x: normals 180° − a apart.
    let a = 30f64.to_radians();
    let p = [
        [0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 0.0, 0.0],
        [a.cos(), 0.0, a.sin()],
    ];
    let c = [[0.0, 0.0], [0.0, 1.0], [1.0, 0.0], [-1.0, 0.0]];
    // Triangle 0 (0, 2, 1) and triangle 1 (0, 1, 3) share the edge 0–1.
    let ix = [[0u32, 2, 1], [0, 1, 3]];
    let mesh = MeshView {
        positions: &p,
        uvs: &c,
        indices: Some(&ix),
    };
    let m = tri_frames(&mesh);
    let (n0, n1) = (m[0][2], m[1][2]);
    let cos = dot(n0, n1) / (dot(n0, n0) * dot(n1, n1)).sqrt();
    assert!(cos < -0.8, "a fold of 150°: cos {cos}");
    let (v, _) = vertex::vertex_frames(&mesh, None, &opts()).unwrap();
    assert_eq!(v.len(), 6, "vertices 0 and 1 split at the hard edge");
    assert_own_frames(&v, &m, "hard edge");

    // The same fold at 60° (normals 60° apart) is one smooth fan.
    let a = 120f64.to_radians();
    let mut p2 = p;
    p2[3] = [a.cos(), 0.0, a.sin()];
    let mesh2 = MeshView {
        positions: &p2,
        uvs: &c,
        indices: Some(&ix),
    };
    let (v2, _) = vertex::vertex_frames(&mesh2, None, &opts()).unwrap();
    assert_eq!(v2.len(), 4);
    assert!(v2.status.iter().all(|s| s.is_ok()));
}

/// Adjacent triangles on twin vertices (same position and uv) pool when
/// only position ids are given, and not when the file's normals differ
/// (MikkTSpace welds on position, normal and uv).
#[test]
fn normal_split_pools_only_with_equal_normals() {
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [-1.0, 0.5, 0.2],
        [0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
    ];
    let c = [
        [0.0, 0.0],
        [1.0, 0.0],
        [0.0, 1.0],
        [-1.0, 0.6],
        [0.0, 0.0],
        [0.0, 1.0],
    ];
    let ids = [0u32, 1, 2, 3, 0, 2];
    let ix = [[0u32, 1, 2], [4, 5, 3]];
    let mesh = MeshView {
        positions: &p,
        uvs: &c,
        indices: Some(&ix),
    };
    let m = tri_frames(&mesh);
    let (welded, _) = vertex::vertex_frames(&mesh, Some(&ids), &opts()).unwrap();
    assert_eq!(welded.matrix(0), welded.matrix(4), "twins pooled");
    assert_ne!(welded.matrix(0)[0], m[0][0]);
    let flat = [0.0, 0.0, 1.0];
    let same = [flat; 6];
    let pooling = Pooling {
        position_ids: Some(&ids),
        normals: Some(&same),
    };
    let (v, _) = vertex::vertex_frames_with(&mesh, &pooling, &opts()).unwrap();
    assert_eq!(v.matrix(0), v.matrix(4), "equal normals: pooled");
    let mut split = same;
    split[4] = [0.3, 0.0, 0.95];
    split[5] = [0.3, 0.0, 0.95];
    let pooling = Pooling {
        position_ids: Some(&ids),
        normals: Some(&split),
    };
    let (v, _) = vertex::vertex_frames_with(&mesh, &pooling, &opts()).unwrap();
    assert_own_frames(&v, &m, "normal split");
    // Lengths are checked.
    let short = [flat; 2];
    let pooling = Pooling {
        position_ids: Some(&ids),
        normals: Some(&short),
    };
    assert!(vertex::vertex_frames_with(&mesh, &pooling, &opts()).is_err());
}

/// `w` is the vertex's mirror group on every corner, whatever normals the
/// tangents are made orthogonal to.
#[test]
fn handedness_is_the_mirror_group() {
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [-1.0, 0.0, 0.0],
    ];
    // Triangle 1 mirrored (Δ < 0) across the edge 0–2.
    let c = [[0.5, 0.0], [1.0, 0.0], [0.5, 1.0], [1.0, 0.0]];
    let ix = [[0u32, 1, 2], [0, 2, 3]];
    let mesh = MeshView {
        positions: &p,
        uvs: &c,
        indices: Some(&ix),
    };
    let (v, _) = vertex::vertex_frames(&mesh, None, &opts()).unwrap();
    // A file whose normals point away from the faces' (a flipped normal).
    let flipped = vec![[0.0, 0.0, -1.0]; v.len()];
    for normals in [None, Some(&flipped[..])] {
        for (conv, k) in [(VConvention::Up, 1.0), (VConvention::Down, -1.0)] {
            let tan = v.tangents(normals, conv);
            for (t, tri) in v.indices.iter().enumerate() {
                let want = if t == 0 { k } else { -k };
                for &i in tri {
                    assert_eq!(tan[i as usize][3], want, "triangle {t}, vertex {i}, {conv:?}");
                    assert_eq!(v.sign[i as usize] as f64 * k, want);
                }
            }
        }
    }
}
