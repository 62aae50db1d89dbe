//! Per-vertex frames: plane equals per-triangle, mirror splits, seams,
//! degenerate borrowing, angle weighting and glTF tangent handedness.

use texspace::vertex::{self, VConvention, VertexStatus};
use texspace::{batch, BatchOptions, MeshView, Status};

fn opts() -> BatchOptions {
    BatchOptions {
        threads: Some(1),
        ..Default::default()
    }
}

/// An `n × n` grid of quads over [-1, 1]², uv = f(x, y).
fn grid(
    n: usize,
    uv: impl Fn(f64, f64) -> [f64; 2],
) -> (Vec<[f64; 3]>, Vec<[f64; 2]>, Vec<[u32; 3]>) {
    let mut p = Vec::new();
    let mut c = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let (x, y) = (
                -1.0 + 2.0 * i as f64 / n as f64,
                -1.0 + 2.0 * j as f64 / n as f64,
            );
            p.push([x, y, 0.1 * x * y]);
            c.push(uv(x, y));
        }
    }
    let mut ix = Vec::new();
    let w = (n + 1) as u32;
    for j in 0..n as u32 {
        for i in 0..n as u32 {
            let a = j * w + i;
            ix.push([a, a + 1, a + w + 1]);
            ix.push([a, a + w + 1, a + w]);
        }
    }
    (p, c, ix)
}

fn tri_frames(mesh: &MeshView<f64>) -> (Vec<[[f64; 3]; 3]>, Vec<Status>) {
    let t = mesh.triangle_count().unwrap();
    let mut m = vec![[[0.0; 3]; 3]; t];
    let mut s = vec![Status::OK; t];
    batch::frames(mesh, &opts(), &mut m, &mut s).unwrap();
    (m, s)
}

fn delta(c: &[[f64; 2]; 3]) -> f64 {
    let d0 = [c[1][0] - c[0][0], c[1][1] - c[0][1]];
    let d1 = [c[2][0] - c[1][0], c[2][1] - c[1][1]];
    d0[0] * d1[1] - d1[0] * d0[1]
}

#[test]
fn flat_plane_vertex_frames_equal_triangle_frames() {
    let mut p = Vec::new();
    let mut c = Vec::new();
    let mut ix = Vec::new();
    for j in 0..5u32 {
        for i in 0..5u32 {
            let (x, y) = (i as f64 * 0.3, j as f64 * 0.2);
            p.push([x, y, 0.0]);
            c.push([0.5 * x + 0.2 * y + 0.1, 0.1 * x + 0.7 * y]);
        }
    }
    for j in 0..4u32 {
        for i in 0..4u32 {
            let a = j * 5 + i;
            ix.push([a, a + 1, a + 6]);
            ix.push([a, a + 6, a + 5]);
        }
    }
    let mesh = MeshView {
        positions: &p,
        uvs: &c,
        indices: Some(&ix),
    };
    let (m, s) = tri_frames(&mesh);
    assert!(s.iter().all(|s| s.is_ok()));
    let (v, summary) = vertex::vertex_frames(&mesh, None, &opts()).unwrap();
    assert_eq!(summary.ok, ix.len());
    assert_eq!(v.len(), p.len(), "nothing to split on a plane");
    assert_eq!(v.indices, ix, "nothing split: the input numbering");
    assert!(
        v.remap.iter().enumerate().all(|(i, &r)| r as usize == i),
        "identity remap"
    );
    for (t, tri) in v.indices.iter().enumerate() {
        for &k in tri {
            let mv = v.matrix(k as usize);
            for r in 0..3 {
                for col in 0..3 {
                    assert!(
                        (mv[r][col] - m[t][r][col]).abs() < 1e-12,
                        "vertex {k} row {r}: {mv:?} vs {:?}",
                        m[t]
                    );
                }
            }
            assert_eq!(v.status[k as usize], VertexStatus::OK);
            assert_eq!(v.sign[k as usize], 1);
        }
    }
}

#[test]
fn mirrored_half_is_split_and_never_mixed() {
    // uv = (|x|, y): the left half is mirrored, the column x = 0 is shared.
    let n = 8;
    let (p, c, ix) = grid(n, |x, y| [x.abs(), y]);
    let mesh = MeshView {
        positions: &p,
        uvs: &c,
        indices: Some(&ix),
    };
    let (v, summary) = vertex::vertex_frames(&mesh, None, &opts()).unwrap();
    assert_eq!(summary.mirrored, ix.len() / 2);
    // Every output vertex gets triangles of one sign only, and that sign.
    for (t, tri) in v.indices.iter().enumerate() {
        let old = ix[t].map(|i| c[i as usize]);
        let s = delta(&old).signum() as i8;
        for &k in tri {
            assert_eq!(v.sign[k as usize], s, "triangle {t} vertex {k}");
        }
        // Re-indexing keeps the geometry.
        for (corner, &k) in tri.iter().enumerate() {
            assert_eq!(v.remap[k as usize], ix[t][corner]);
        }
    }
    // The centre column (n + 1 vertices) is split in two.
    assert_eq!(v.len(), p.len() + n + 1);
    let split = v
        .status
        .iter()
        .filter(|s| s.contains(VertexStatus::SPLIT))
        .count();
    assert_eq!(split, 2 * (n + 1));
    // Determinant sign of every vertex matrix follows its sign.
    for k in 0..v.len() {
        let m = v.matrix(k);
        let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
        assert_eq!(det.signum() as i8, v.sign[k], "vertex {k}");
    }
    // Tangent handedness: glTF (V down) w = −sign, V up w = +sign.
    let up = v.tangents(None, VConvention::Up);
    let down = v.tangents(None, VConvention::Down);
    for k in 0..v.len() {
        assert_eq!(up[k][3], v.sign[k] as f64);
        assert_eq!(down[k][3], -(v.sign[k] as f64));
        let n = v.normal[k];
        let t = up[k];
        assert!((t[0] * n[0] + t[1] * n[1] + t[2] * n[2]).abs() < 1e-12);
        assert!(((t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt() - 1.0).abs() < 1e-12);
    }
}

#[test]
fn seams_are_respected_and_normal_splits_pooled() {
    // Two triangles sharing the edge (1,0,0)-(0,1,0) in positions, cut by a
    // UV seam: vertices 1, 2 and 4, 5 are the same points with other uvs.
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.3],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
    ];
    let c = [
        [0.0, 0.0],
        [1.0, 0.0],
        [0.0, 1.0],
        [5.0, 5.0],
        [5.0, 3.0],
        [2.0, 5.0],
    ];
    let ix = [[0u32, 1, 2], [3, 5, 4]];
    let ids = [0u32, 1, 2, 3, 1, 2];
    let mesh = MeshView {
        positions: &p,
        uvs: &c,
        indices: Some(&ix),
    };
    let (m, _) = tri_frames(&mesh);
    let (v, _) = vertex::vertex_frames(&mesh, Some(&ids), &opts()).unwrap();
    assert_eq!(v.len(), 6);
    for (t, tri) in v.indices.iter().enumerate() {
        for &k in tri {
            let mv = v.matrix(k as usize);
            for r in 0..3 {
                for col in 0..3 {
                    assert!(
                        (mv[r][col] - m[t][r][col]).abs() < 1e-12,
                        "seam crossed at vertex {k}"
                    );
                }
            }
        }
    }
    // The same two triangles with vertex 2's twin (index 6) carrying the
    // same position and uv (an OBJ normal split): pooled with position ids.
    let p2 = [p[0], p[1], p[2], [-0.7, 0.2, 0.4], p[2]];
    let c2 = [c[0], c[1], c[2], [-0.5, 0.4], c[2]];
    let ix2 = [[0u32, 1, 2], [0, 4, 3]];
    let ids2 = [0u32, 1, 2, 3, 2];
    let mesh2 = MeshView {
        positions: &p2,
        uvs: &c2,
        indices: Some(&ix2),
    };
    let (pooled, _) = vertex::vertex_frames(&mesh2, Some(&ids2), &opts()).unwrap();
    let (apart, _) = vertex::vertex_frames(&mesh2, None, &opts()).unwrap();
    assert_eq!(pooled.len(), 5, "a normal split is not a re-index");
    assert_eq!(
        pooled.matrix(2),
        pooled.matrix(4),
        "same position and uv: one frame"
    );
    assert_ne!(
        apart.matrix(2),
        apart.matrix(4),
        "without position ids: separate"
    );
}

#[test]
fn angle_weighting() {
    // Vertex 0 has a 90° corner in triangle A and a 45° corner in triangle B
    // (adjacent across the edge 0–2).
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [-1.0, 1.0, 0.0],
    ];
    let c = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [-3.0, 1.0]];
    let ix = [[0u32, 1, 2], [0, 2, 3]];
    let mesh = MeshView {
        positions: &p,
        uvs: &c,
        indices: Some(&ix),
    };
    let (m, _) = tri_frames(&mesh);
    let (v, _) = vertex::vertex_frames(&mesh, None, &opts()).unwrap();
    assert_eq!(v.sign[0], 1);
    let (wa, wb) = (std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_4);
    for col in 0..3 {
        let want = (wa * m[0][0][col] + wb * m[1][0][col]) / (wa + wb);
        assert!(
            (v.dpds[0][col] - want).abs() < 1e-12,
            "{:?} vs {want}",
            v.dpds[0]
        );
        let want = (wa * m[0][1][col] + wb * m[1][1][col]) / (wa + wb);
        assert!((v.dpdt[0][col] - want).abs() < 1e-12);
    }
    let ba = |r: [f64; 3]| (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
    let want = (wa * ba(m[0][2]) + wb * ba(m[1][2])) / (wa + wb);
    assert!((v.normal_scale[0] - want).abs() < 1e-12);
}

#[test]
fn degenerate_triangles_borrow_from_neighbours() {
    // A fan around vertex 0; triangle 2 has collapsed UVs (status 2), and
    // triangle 3 is degenerate at a vertex (5) nobody else uses.
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, -1.0, 0.0],
        [-1.0, -1.0, 0.0],
    ];
    let c = [
        [0.0, 0.0],
        [1.0, 0.0],
        [0.0, 1.0],
        [-1.0, 0.0],
        [0.0, -1.0],
        [0.0, -1.0],
    ];
    let mut cc = c;
    cc[3] = [0.0, 1.0]; // triangle [0, 2, 3] has uv (0,0),(0,1),(0,1): degenerate
    let ix = [[0u32, 1, 2], [0, 2, 3], [0, 3, 4], [3, 5, 4]];
    let _ = c;
    let mesh = MeshView {
        positions: &p,
        uvs: &cc,
        indices: Some(&ix),
    };
    let (m, s) = tri_frames(&mesh);
    assert_eq!(s[1], Status::DEGENERATE_UVS);
    assert!(s[0].is_ok());
    assert_eq!(
        s[2],
        Status::DEGENERATE_UVS,
        "uv (0,0), (0,1), (0,-1) are collinear"
    );
    assert_eq!(s[3], Status::DEGENERATE_UVS);
    let (v, summary) = vertex::vertex_frames(&mesh, None, &opts()).unwrap();
    assert_eq!(summary.degenerate_uvs, 3);
    // Vertex 0 and 2 only have triangle 0 as a good neighbour: its frame.
    for old in [0u32, 2] {
        let k = v.remap.iter().position(|&r| r == old).unwrap();
        assert_eq!(v.status[k], VertexStatus::BORROWED);
        let mv = v.matrix(k);
        for r in 0..3 {
            for col in 0..3 {
                assert!((mv[r][col] - m[0][r][col]).abs() < 1e-12);
            }
        }
    }
    // Vertex 1 is used by triangle 0 only.
    let k1 = v.remap.iter().position(|&r| r == 1).unwrap();
    assert_eq!(v.status[k1], VertexStatus::OK);
    // Vertices 3, 4, 5 have only degenerate triangles: finite fallback.
    for old in [3u32, 4, 5] {
        let k = v.remap.iter().position(|&r| r == old).unwrap();
        assert!(
            v.status[k].contains(VertexStatus::FALLBACK),
            "{old}: {}",
            v.status[k]
        );
        assert_eq!(v.sign[k], 1);
        assert_eq!(v.normal_scale[k], 1.0);
        assert!(v.matrix(k).iter().flatten().all(|x| x.is_finite()));
        let n = v.normal[k];
        assert!(
            (n[2].abs() - 1.0).abs() < 1e-12,
            "the plane's normal: {n:?}"
        );
    }
    let t = v.tangents(None, VConvention::Down);
    assert!(t.iter().flatten().all(|x| x.is_finite()));
}

#[test]
fn errors_and_lights() {
    let p = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let c = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
    let bad = [[0u32, 1, 3]];
    let mesh = MeshView {
        positions: &p,
        uvs: &c,
        indices: Some(&bad),
    };
    assert!(matches!(
        vertex::vertex_frames(&mesh, None, &opts()),
        Err(texspace::BatchError::IndexOutOfRange { .. })
    ));
    let mesh = MeshView {
        positions: &p,
        uvs: &c,
        indices: None,
    };
    let mut o = opts();
    o.frame.mode = texspace::Mode::Vector;
    assert!(vertex::vertex_frames(&mesh, None, &o).is_err());
    assert!(
        vertex::from_triangle_frames(&mesh, Some(&[0, 1]), &[[[0.0; 3]; 3]], &[Status::OK])
            .is_err()
    );
    // SPEC §9 triangle: every vertex has M = diag(2, 1, b/a); lights agree with the per-triangle ones.
    let (v, _) = vertex::vertex_frames(&mesh, None, &opts()).unwrap();
    let lights = [[1.0, 1.0, 1.0], [0.0, 0.0, 1.0]];
    let mut out = vec![[0.0f64; 3]; 3 * 2];
    vertex::vertex_lights(&v, &p, texspace::Lights::Directional(&lights), &mut out).unwrap();
    let mut tri = vec![[0.0f64; 3]; 2];
    let mut st = vec![Status::OK; 1];
    batch::lights(
        &mesh,
        &opts(),
        texspace::Lights::Directional(&lights),
        &mut tri,
        &mut st,
    )
    .unwrap();
    for k in 0..3 {
        for i in 0..2 {
            for col in 0..3 {
                assert!((out[k * 2 + i][col] - tri[i][col]).abs() < 1e-12);
            }
        }
    }
    assert!(vertex::vertex_lights(
        &v,
        &p,
        texspace::Lights::Directional(&[[0.0, 0.0, 0.0]]),
        &mut out[..3]
    )
    .is_err());
}
