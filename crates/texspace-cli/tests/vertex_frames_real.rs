//! texspace's own per-vertex frames on every mesh in the shared data
//! (issue 11 item 3), read by `texspace-mesh` as the CLI reads them: on every
//! corner of every non-degenerate triangle the vertex's sign and the
//! tangent's `w` follow that triangle's mirror group (sign of `Δ`), and a
//! vertex used by one triangle only has exactly that triangle's frame.
//! Skipped, with a message, where `../shared/data` is absent.

use std::path::{Path, PathBuf};
use texspace::vertex::{self, Pooling, VConvention};
use texspace::{batch, BatchOptions, MeshView, Status};
use texspace_mesh::{read_mesh, ReadOptions};

fn shared_meshes() -> Option<PathBuf> {
    let dir = match std::env::var_os("TEXSPACE_SHARED") {
        Some(d) => PathBuf::from(d),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared"),
    };
    let m = dir.join("data/meshes");
    if m.is_dir() {
        Some(m)
    } else {
        eprintln!(
            "SKIP: shared test data not found at {} (set TEXSPACE_SHARED to the folder holding data/meshes)",
            m.display()
        );
        None
    }
}

fn mesh_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir).unwrap().flatten().map(|e| e.path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            mesh_files(&p, out);
        } else if matches!(
            p.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).as_deref(),
            Some("obj" | "ply" | "glb" | "gltf")
        ) {
            out.push(p);
        }
    }
}

/// Every readable mesh with triangles and a uv per vertex under
/// `../shared/data` (named by its path there), or `None` where it is absent.
fn uv_meshes() -> Option<Vec<(String, texspace_mesh::Mesh)>> {
    let dir = shared_meshes()?;
    let mut files = Vec::new();
    mesh_files(&dir, &mut files);
    let mut out = Vec::new();
    for path in &files {
        let name = path.strip_prefix(&dir).unwrap().display().to_string();
        let Ok(mesh) = read_mesh(path, &ReadOptions::default()) else { continue };
        if mesh.triangle_count() > 0 && mesh.uvs.len() == mesh.positions.len() {
            out.push((name, mesh));
        }
    }
    Some(out)
}

fn delta(c: [[f32; 2]; 3]) -> f32 {
    let d0 = [c[1][0] - c[0][0], c[1][1] - c[0][1]];
    let d1 = [c[2][0] - c[1][0], c[2][1] - c[1][1]];
    d0[0] * d1[1] - d1[0] * d0[1]
}

#[test]
fn w_follows_the_mirror_group_on_every_real_mesh() {
    let Some(dir) = shared_meshes() else { return };
    let mut files = Vec::new();
    mesh_files(&dir, &mut files);
    assert!(!files.is_empty(), "no meshes under {}", dir.display());
    let opts = BatchOptions::default();
    let mut checked = 0;
    for path in &files {
        let name = path.strip_prefix(&dir).unwrap().display().to_string();
        let mesh = match read_mesh(path, &ReadOptions::default()) {
            Ok(m) => m,
            Err(e) => {
                eprintln!("SKIP {name}: not readable as a mesh here: {e}");
                continue;
            }
        };
        if mesh.triangle_count() == 0 || mesh.uvs.len() != mesh.positions.len() {
            eprintln!("SKIP {name}: no textured triangles");
            continue;
        }
        let view = MeshView {
            positions: &mesh.positions,
            uvs: &mesh.uvs,
            indices: Some(&mesh.indices),
        };
        let t = mesh.triangle_count();
        let mut m = vec![[[0f32; 3]; 3]; t];
        let mut st = vec![Status::OK; t];
        batch::frames(&view, &opts, &mut m, &mut st).unwrap();
        let normals = mesh.normals.as_deref();
        let poolings = [
            Pooling { position_ids: Some(&mesh.position_ids[..]), normals: None },
            Pooling { position_ids: Some(&mesh.position_ids[..]), normals },
        ];
        for pooling in &poolings {
            let v = vertex::from_triangle_frames_with(&view, pooling, &m, &st).unwrap();
            let file_normals: Option<Vec<[f32; 3]>> =
                normals.map(|ns| v.remap.iter().map(|&r| ns[r as usize]).collect());
            let up = v.tangents(None, VConvention::Up);
            let down = v.tangents(file_normals.as_deref(), VConvention::Down);
            // How many corners each pooling key (welded position, uv bits,
            // normal bits where pooled by normals) has: a key with one
            // corner must have exactly that triangle's frame.
            let key = |k: usize| {
                let r = v.remap[k] as usize;
                let n = pooling.normals.map_or([0; 3], |ns| ns[r].map(f32::to_bits));
                (mesh.position_ids[r], mesh.uvs[r].map(f32::to_bits), n)
            };
            let mut uses = std::collections::HashMap::new();
            for tri in &v.indices {
                for &k in tri {
                    *uses.entry(key(k as usize)).or_insert(0u32) += 1;
                }
            }
            let mut bad = Vec::new();
            for (tri, ix) in v.indices.iter().enumerate() {
                if !st[tri].is_ok() {
                    continue;
                }
                let d = delta(mesh.indices[tri].map(|i| mesh.uvs[i as usize]));
                let sign = if d < 0.0 { -1i8 } else { 1 };
                for &k in ix {
                    let k = k as usize;
                    if v.sign[k] != sign || up[k][3] != sign as f32 || down[k][3] != -sign as f32 {
                        bad.push((tri, k, sign, v.sign[k], up[k][3], down[k][3]));
                    }
                    if uses[&key(k)] == 1 {
                        let mv = v.matrix(k);
                        for r in 0..3 {
                            for c in 0..3 {
                                let (a, b) = (mv[r][c], m[tri][r][c]);
                                assert!(
                                    (a - b).abs() <= 1e-5 * (1.0 + b.abs()),
                                    "{name}: vertex {k} has one triangle ({tri}) but not its frame: {mv:?} vs {:?}",
                                    m[tri]
                                );
                            }
                        }
                    }
                }
            }
            assert!(
                bad.is_empty(),
                "{name} (normals {}): {} corners whose w contradicts their triangle's mirror group, e.g. \
                 (triangle, vertex, sign of Δ, vertex sign, w up, w down) {:?}",
                pooling.normals.is_some(),
                bad.len(),
                &bad[..bad.len().min(5)]
            );
        }
        eprintln!("{name}: {t} triangles, w checked on every corner of every non-degenerate triangle");
        checked += 1;
    }
    assert!(checked > 0, "no mesh was checked");
}

/// Issue 12: on every real mesh (welded as the CLI welds it, with the file's
/// normals), the per-vertex driver gives the same bits on 1 and 3 threads,
/// and its `f32` sums are within the stated bound of the `f64` sums of the
/// same `f32` frames: `(2m + 11)·2⁻²⁴·max|x|` per averaged component, over
/// the corners pooled with the vertex (a superset of its fan: the bound
/// only grows), with the topology (remap, indices, signs, status) equal.
#[test]
fn f32_sums_within_bound_and_thread_counts_agree_on_every_real_mesh() {
    let Some(meshes) = uv_meshes() else { return };
    let eps = f32::EPSILON as f64 / 2.0;
    let mut checked = 0;
    for (name, mesh) in &meshes {
        let view = MeshView { positions: &mesh.positions, uvs: &mesh.uvs, indices: Some(&mesh.indices) };
        let pooling = Pooling { position_ids: Some(&mesh.position_ids[..]), normals: mesh.normals.as_deref() };
        let one = |threads| vertex::vertex_frames_with(&view, &pooling, &BatchOptions { threads: Some(threads), ..Default::default() }).unwrap().0;
        let (a, b) = (one(1), one(3));
        let bits = |v: &vertex::VertexFrames<f32>| -> Vec<u32> { (0..v.len()).flat_map(|k| v.matrix(k)).flatten().map(f32::to_bits).collect() };
        assert!(a == b && bits(&a) == bits(&b), "{name}: 1 and 3 threads differ");
        let t = mesh.triangle_count();
        let mut m = vec![[[0f32; 3]; 3]; t];
        let mut st = vec![Status::OK; t];
        batch::frames(&view, &BatchOptions::default(), &mut m, &mut st).unwrap();
        let v32 = vertex::from_triangle_frames_with(&view, &pooling, &m, &st).unwrap();
        assert!(v32 == a, "{name}: two-step and fused differ");
        let w = |x: &[[f32; 3]]| -> Vec<[f64; 3]> { x.iter().map(|r| r.map(f64::from)).collect() };
        let (p64, n64) = (w(&mesh.positions), mesh.normals.as_deref().map(w));
        let c64: Vec<[f64; 2]> = mesh.uvs.iter().map(|r| r.map(f64::from)).collect();
        let m64: Vec<[[f64; 3]; 3]> = m.iter().map(|x| x.map(|r| r.map(f64::from))).collect();
        let view64 = MeshView { positions: &p64, uvs: &c64, indices: Some(&mesh.indices) };
        let pool64 = Pooling { position_ids: Some(&mesh.position_ids[..]), normals: n64.as_deref() };
        let v64 = vertex::from_triangle_frames_with(&view64, &pool64, &m64, &st).unwrap();
        assert_eq!((&v32.remap, &v32.indices, &v32.sign, &v32.status), (&v64.remap, &v64.indices, &v64.sign, &v64.status), "{name}: topology");
        // Corners pooled with each output vertex: same welded key and sign.
        let key = |k: usize| {
            let r = v32.remap[k] as usize;
            let n = mesh.normals.as_ref().map_or([0; 3], |ns| ns[r].map(f32::to_bits));
            (mesh.position_ids[r], mesh.uvs[r].map(f32::to_bits), n, v32.sign[k])
        };
        let mut pooled: std::collections::HashMap<_, (usize, [f64; 7])> = std::collections::HashMap::new();
        for (tri, ix) in v32.indices.iter().enumerate() {
            if st[tri].is_ok() {
                for &k in ix {
                    let e = pooled.entry(key(k as usize)).or_insert((0, [0.0; 7]));
                    e.0 += 1;
                    let r = m64[tri];
                    let ba = (r[2][0] * r[2][0] + r[2][1] * r[2][1] + r[2][2] * r[2][2]).sqrt();
                    for (i, x) in r[0].iter().chain(&r[1]).chain([ba].iter()).enumerate() {
                        e.1[i] = e.1[i].max(x.abs());
                    }
                }
            }
        }
        let mut worst = 0.0f64;
        for k in 0..v32.len() {
            let st = v32.status[k];
            if st.contains(vertex::VertexStatus::BORROWED) || st.contains(vertex::VertexStatus::FALLBACK) {
                continue;
            }
            let Some(&(count, max)) = pooled.get(&key(k)) else { continue };
            let (ba32, ba64) = ([v32.normal_scale[k]], [v64.normal_scale[k]]);
            let got = v32.dpds[k].iter().chain(&v32.dpdt[k]).chain(&ba32).map(|&x| x as f64);
            let want = v64.dpds[k].iter().chain(&v64.dpdt[k]).chain(&ba64);
            for (i, (g, w)) in got.zip(want).enumerate() {
                let bound = (2.0 * count as f64 + 11.0) * eps * max[i];
                if (g - w).abs() > 0.0 {
                    worst = worst.max((g - w).abs() / bound);
                }
            }
        }
        assert!(worst <= 1.0, "{name}: f32 error reaches {worst:.2}× the stated bound");
        eprintln!("{name}: {t} triangles, threads agree, f32 error at most {worst:.3} of the bound");
        checked += 1;
    }
    if checked == 0 {
        eprintln!("SKIP: no readable textured mesh");
    }
}

/// The per-vertex driver's fast path (keys proven one fan as the triangles
/// go) against the exact fan path for every key, on every real mesh, welded
/// as the readers weld it and not, on 1 and 3 threads: the same bits.
#[test]
fn fast_path_equals_the_exact_fan_path_on_every_real_mesh() {
    let Some(meshes) = uv_meshes() else { return };
    let mut checked = 0;
    for (name, mesh) in &meshes {
        let view = MeshView { positions: &mesh.positions, uvs: &mesh.uvs, indices: Some(&mesh.indices) };
        let welded = Pooling { position_ids: Some(&mesh.position_ids[..]), normals: mesh.normals.as_deref() };
        for pooling in [Pooling::default(), welded] {
            let (want, _) = vertex::vertex_frames_by_fans(&view, &pooling, &BatchOptions { threads: Some(1), ..Default::default() }).unwrap();
            let bits = |v: &vertex::VertexFrames<f32>| -> Vec<u32> { (0..v.len()).flat_map(|k| v.matrix(k)).flatten().map(f32::to_bits).collect() };
            for threads in [1, 3] {
                let (got, _) = vertex::vertex_frames_with(&view, &pooling, &BatchOptions { threads: Some(threads), ..Default::default() }).unwrap();
                assert!(got == want && bits(&got) == bits(&want), "{name}: fast path differs from the exact path ({threads} threads, welded {})", pooling.position_ids.is_some());
            }
        }
        checked += 1;
    }
    assert!(checked >= 5, "only {checked} meshes checked");
    eprintln!("fast path = exact path on {checked} real meshes");
}
