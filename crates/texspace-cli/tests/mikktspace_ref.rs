//! TANGENT from `frames --tangent mikktspace` (and the default on files
//! without tangents) against an independent build of the reference
//! algorithm: the npm `mikktspace` package (gltf-rs' translation of Morten
//! Mikkelsen's C code, compiled to WebAssembly), run by node on the same
//! corners. Also NormalTangentMirrorTest: our MikkTSpace against the
//! file's own TANGENT. Bounds (issue 11): 99th percentile angle ≤ 0.1°,
//! `w` equal on ≥ 99.9 % of corners. Skips with a reason without node/npm
//! or the shared data.

use std::path::{Path, PathBuf};
use std::process::Command;
use texspace_mesh::{read_mesh, Mesh, ReadOptions};

mod common;
use common::{bin, ok, shared_mesh as mesh};

fn reference() -> Option<PathBuf> {
    common::npm_package("mikktspace", "mikktspace@1", "the MikkTSpace reference comparison")
}





const REF_JS: &str = r#"
const fs = require('fs');
const { generateTangents } = require(process.argv[2]);
const f32 = (p) => { const b = fs.readFileSync(p); return new Float32Array(b.buffer, b.byteOffset, b.length / 4); };
const t = generateTangents(f32(process.argv[3]), f32(process.argv[4]), f32(process.argv[5]));
fs.writeFileSync(process.argv[6], Buffer.from(t.buffer, t.byteOffset, t.byteLength));
"#;

fn write_f32(p: &Path, v: impl Iterator<Item = f32>) {
    let bytes: Vec<u8> = v.flat_map(f32::to_le_bytes).collect();
    std::fs::write(p, bytes).unwrap();
}

/// The reference tangents of `m`'s corners (unindexed, as the package
/// wants), in glTF's convention: MikkTSpace on (u, 1 − v).
fn reference_corners(pkg: &Path, dir: &Path, m: &Mesh) -> Vec<[f32; 4]> {
    let corners: Vec<usize> = m.indices.iter().flatten().map(|&i| i as usize).collect();
    let normals = m.normals.as_ref().expect("written glTF has NORMAL");
    let (pp, np, up, op, js) = (dir.join("p.f32"), dir.join("n.f32"), dir.join("uv.f32"), dir.join("t.f32"), dir.join("ref.js"));
    write_f32(&pp, corners.iter().flat_map(|&i| m.positions[i]));
    write_f32(&np, corners.iter().flat_map(|&i| normals[i]));
    write_f32(&up, corners.iter().flat_map(|&i| [m.uvs[i][0], 1.0 - m.uvs[i][1]]));
    std::fs::write(&js, REF_JS).unwrap();
    let out = Command::new("node").arg(&js).arg(pkg).args([&pp, &np, &up, &op]).output().unwrap();
    assert!(out.status.success(), "node: {}", String::from_utf8_lossy(&out.stderr));
    let b = std::fs::read(&op).unwrap();
    assert_eq!(b.len(), corners.len() * 16);
    b.chunks_exact(16)
        .map(|c| [0, 1, 2, 3].map(|k| f32::from_le_bytes(c[4 * k..4 * k + 4].try_into().unwrap())))
        .collect()
}

fn angle_deg(a: &[f32], b: &[f32]) -> f64 {
    let a: Vec<f64> = a[..3].iter().map(|&x| x as f64).collect();
    let b: Vec<f64> = b[..3].iter().map(|&x| x as f64).collect();
    let d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let c = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt().atan2(d).to_degrees()
}

/// Checks the issue's bounds on corner pairs; returns (p99 angle, w agreement).
fn agree(what: &str, ours: &[[f32; 4]], theirs: &[[f32; 4]]) -> (f64, f64) {
    assert_eq!(ours.len(), theirs.len(), "{what}");
    let mut angles: Vec<f64> = ours.iter().zip(theirs).map(|(a, b)| angle_deg(a, b)).collect();
    let same_w = ours.iter().zip(theirs).filter(|(a, b)| a[3] == b[3]).count() as f64 / ours.len() as f64;
    angles.sort_by(f64::total_cmp);
    let p99 = angles[((angles.len() - 1) as f64 * 0.99).round() as usize];
    eprintln!("{what}: {} corners, p99 angle {p99:.4}°, max {:.3}°, w equal on {:.3} %", ours.len(), angles[angles.len() - 1], 100.0 * same_w);
    assert!(p99 <= 0.1, "{what}: 99th percentile angle {p99}° > 0.1°");
    assert!(same_w >= 0.999, "{what}: w equal on only {:.3} % of corners", 100.0 * same_w);
    (p99, same_w)
}

fn corner_tangents(m: &Mesh) -> Vec<[f32; 4]> {
    let t = m.tangents.as_ref().expect("written glTF has TANGENT");
    m.indices.iter().flatten().map(|&i| t[i as usize]).collect()
}

#[test]
fn mikktspace_tangents_match_the_reference_code() {
    let Some(pkg) = reference() else { return };
    let d = tempfile::tempdir().unwrap();
    let mut n = 0;
    for rel in [
        "khronos/NormalTangentTest.glb",
        "khronos/NormalTangentMirrorTest.glb",
        "spot/spot_triangulated.obj",
        "blub/blub_triangulated.obj",
        "bob/bob_tri.obj",
        "boat/boat.obj",
        "pizza/pizza.obj",
        "cube/cube.obj",
    ] {
        let Some(p) = mesh(rel) else { continue };
        // Pieces of 97 triangles: MikkTSpace in pieces against the reference too.
        for (mode, piece) in [("mikktspace", "0"), ("mikktspace", "97"), ("keep", "0")] {
            if mode == "keep" && rel.contains("Mirror") {
                continue; // keeps the file's own TANGENT: compared below
            }
            let out = d.path().join(format!("{mode}.glb"));
            ok(bin().env("TEXSPACE_MIKK_PIECE_TRIANGLES", piece).arg("frames").arg(&p).args(["--tangent", mode, "--out"]).arg(&out));
            let m = read_mesh(&out, &ReadOptions::default()).unwrap();
            let theirs = reference_corners(&pkg, d.path(), &m);
            agree(&format!("{rel} --tangent {mode} (pieces of {piece}) vs npm mikktspace"), &corner_tangents(&m), &theirs);
            n += 1;
        }
    }
    eprintln!("{n} comparisons");
}

#[test]
fn mikktspace_matches_the_tangents_of_normal_tangent_mirror_test() {
    let Some(p) = mesh("khronos/NormalTangentMirrorTest.glb") else { return };
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("m.glb");
    ok(bin().arg("frames").arg(&p).args(["--tangent", "mikktspace", "--out"]).arg(&out));
    let (a, b) = (read_mesh(&p, &ReadOptions::default()).unwrap(), read_mesh(&out, &ReadOptions::default()).unwrap());
    assert_eq!(a.triangle_count(), b.triangle_count());
    // Same corners: the triangles come in file order in both.
    for (t, (x, y)) in a.indices.iter().zip(&b.indices).enumerate() {
        for k in 0..3 {
            assert_eq!(a.positions[x[k] as usize], b.positions[y[k] as usize], "triangle {t} corner {k} moved");
        }
    }
    agree("NormalTangentMirrorTest: --tangent mikktspace vs the file's own TANGENT", &corner_tangents(&b), &corner_tangents(&a));
    // And the default keeps the file's TANGENT exactly.
    let kept = d.path().join("k.glb");
    ok(bin().arg("frames").arg(&p).arg("--out").arg(&kept));
    let k = read_mesh(&kept, &ReadOptions::default()).unwrap();
    assert_eq!(k.tangents, a.tangents);
    assert_eq!(k.normals, a.normals);
}
