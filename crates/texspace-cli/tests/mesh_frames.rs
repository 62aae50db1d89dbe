//! The built binary on the real meshes: `frames MESH` against the core on
//! the mesh crate's arrays, --flip-v, per-vertex output, glTF output
//! (TANGENT handedness against the file's own, the Khronos validator),
//! `stats` against the quirks SOURCES.md lists, and the pictures.
//! Tests that need the shared data skip with a printed reason without it.

use std::path::{Path, PathBuf};
use std::process::Command;
use texspace::{batch, BatchOptions, MeshView, Status};
use texspace_mesh::{read_mesh, ReadOptions};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_texspace"))
}

/// `$TEXSPACE_SHARED`, else `<workspace>/../shared`; `None` with a reason.
fn shared() -> Option<PathBuf> {
    let dir = match std::env::var_os("TEXSPACE_SHARED") {
        Some(d) => PathBuf::from(d),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared"),
    };
    if dir.join("data/meshes").is_dir() {
        Some(dir)
    } else {
        eprintln!("SKIP: shared test data not found at {} (set TEXSPACE_SHARED)", dir.display());
        None
    }
}

fn mesh(rel: &str) -> Option<PathBuf> {
    let p = shared()?.join("data/meshes").join(rel);
    if p.is_file() {
        Some(p)
    } else {
        eprintln!("SKIP: {} is missing", p.display());
        None
    }
}

const REAL: &[&str] = &[
    "spot/spot_triangulated.obj",
    "blub/blub_triangulated.obj",
    "bob/bob_tri.obj",
    "boat/boat.obj",
    "pizza/pizza.obj",
    "cube/cube.obj",
    "khronos/NormalTangentMirrorTest.glb",
    "khronos/NormalTangentTest.glb",
];

fn run(args: &[&std::ffi::OsStr]) -> std::process::Output {
    let out = bin().args(args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "panic: {err}");
    out
}

fn ok(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{cmd:?} failed: {err}");
    String::from_utf8_lossy(&out.stdout).into_owned() + &err
}

fn read_npy<T: npyz::Deserialize>(p: &Path) -> (Vec<u64>, Vec<T>) {
    let npy = npyz::NpyFile::new(std::fs::File::open(p).unwrap()).unwrap();
    let shape = npy.shape().to_vec();
    (shape, npy.into_vec::<T>().unwrap())
}

fn delta(c: [[f32; 2]; 3]) -> f32 {
    let d0 = [c[1][0] - c[0][0], c[1][1] - c[0][1]];
    let d1 = [c[2][0] - c[1][0], c[2][1] - c[1][1]];
    d0[0] * d1[1] - d1[0] * d0[1]
}

#[test]
fn frames_of_every_real_mesh_match_the_core() {
    let d = tempfile::tempdir().unwrap();
    for rel in REAL {
        let Some(p) = mesh(rel) else { return };
        let m = read_mesh(&p, &ReadOptions::default()).unwrap();
        let view = MeshView { positions: &m.positions, uvs: &m.uvs, indices: Some(&m.indices) };
        let t = m.triangle_count();
        let mut want = vec![[[0f32; 3]; 3]; t];
        let mut st = vec![Status::OK; t];
        batch::frames(&view, &BatchOptions::default(), &mut want, &mut st).unwrap();
        let (f, s) = (d.path().join("f.npy"), d.path().join("s.npy"));
        ok(bin().arg("frames").arg(&p).arg("--out").arg(&f).arg("--status").arg(&s));
        let (shape, got) = read_npy::<f32>(&f);
        assert_eq!(shape, vec![t as u64, 3, 3], "{rel}");
        let flat: Vec<f32> = want.iter().flatten().flatten().copied().collect();
        assert_eq!(got, flat, "{rel}: binary and core disagree");
        let (_, codes) = read_npy::<u8>(&s);
        assert_eq!(codes, st.iter().map(|s| s.0).collect::<Vec<_>>(), "{rel}");
        // f64 and another rule: the same as the core in f64.
        ok(bin().arg("frames").arg(&p).args(["--precision", "f64", "--rule", "geometric", "--threads", "1", "--out"]).arg(&f));
        let p64: Vec<[f64; 3]> = m.positions.iter().map(|p| p.map(f64::from)).collect();
        let c64: Vec<[f64; 2]> = m.uvs.iter().map(|c| c.map(f64::from)).collect();
        let view = MeshView { positions: &p64, uvs: &c64, indices: Some(&m.indices) };
        let mut want = vec![[[0f64; 3]; 3]; t];
        let opts = BatchOptions {
            frame: texspace::FrameOptions { rule: texspace::NormalScale::Geometric, ..Default::default() },
            threads: Some(1),
            ..Default::default()
        };
        batch::frames(&view, &opts, &mut want, &mut st).unwrap();
        let (_, got) = read_npy::<f64>(&f);
        assert_eq!(got, want.iter().flatten().flatten().copied().collect::<Vec<f64>>(), "{rel} f64");
        eprintln!("{rel}: {t} triangles match");
    }
}

#[test]
fn flip_v_negates_the_second_row_and_inverts_mirroring() {
    let Some(p) = mesh("spot/spot_triangulated.obj") else { return };
    let d = tempfile::tempdir().unwrap();
    let (a, b) = (d.path().join("a.npy"), d.path().join("b.npy"));
    let ea = ok(bin().arg("frames").arg(&p).arg("--out").arg(&a));
    let eb = ok(bin().arg("frames").arg(&p).arg("--flip-v").arg("--out").arg(&b));
    assert!(ea.contains("; 177 mirrored"), "{ea}");
    assert!(eb.contains("; 5679 mirrored"), "{eb}");
    // The rows, on the same triangles as f64 arrays (1 − v is exact there).
    let m = read_mesh(&p, &ReadOptions::default()).unwrap();
    let write = |path: &Path, shape: &[u64], data: &[f64]| {
        use npyz::WriterBuilder;
        let f = std::fs::File::create(path).unwrap();
        let mut w = npyz::WriteOptions::new().default_dtype().shape(shape).writer(f).begin_nd().unwrap();
        w.extend(data.iter().copied()).unwrap();
        w.finish().unwrap();
    };
    let (pp, up, ip) = (d.path().join("p.npy"), d.path().join("uv.npy"), d.path().join("i.npy"));
    write(&pp, &[m.vertex_count() as u64, 3], &m.positions.iter().flatten().map(|&x| x as f64).collect::<Vec<_>>());
    write(&up, &[m.vertex_count() as u64, 2], &m.uvs.iter().flatten().map(|&x| x as f64).collect::<Vec<_>>());
    {
        use npyz::WriterBuilder;
        let f = std::fs::File::create(&ip).unwrap();
        let mut w = npyz::WriteOptions::new().default_dtype().shape(&[m.triangle_count() as u64, 3]).writer(f).begin_nd().unwrap();
        w.extend(m.indices.iter().flatten().copied()).unwrap();
        w.finish().unwrap();
    }
    let arrays = |flip: bool, out: &Path| {
        let mut c = bin();
        c.args(["frames", "--positions"]).arg(&pp).arg("--uvs").arg(&up).arg("--indices").arg(&ip).arg("--out").arg(out);
        if flip {
            c.arg("--flip-v");
        }
        ok(&mut c)
    };
    assert!(arrays(false, &a).contains("; 177 mirrored"));
    assert!(arrays(true, &b).contains("; 5679 mirrored"));
    let (_, fa) = read_npy::<f64>(&a);
    let (_, fb) = read_npy::<f64>(&b);
    for (t, (ma, mb)) in fa.chunks(9).zip(fb.chunks(9)).enumerate() {
        let norm = |r: &[f64]| (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
        for r in 0..3 {
            let sign = if r == 1 { -1.0 } else { 1.0 };
            let scale = norm(&ma[3 * r..3 * r + 3]).max(1e-30);
            for k in 0..3 {
                let (x, y) = (ma[3 * r + k], sign * mb[3 * r + k]);
                assert!((x - y).abs() <= 1e-7 * scale, "triangle {t} row {r}: {x} vs {y}");
            }
        }
    }
}

#[test]
fn per_vertex_output_never_mixes_signs() {
    let Some(p) = mesh("spot/spot_triangulated.obj") else { return };
    let d = tempfile::tempdir().unwrap();
    let f = |n: &str| d.path().join(n);
    let msg = ok(bin()
        .arg("frames")
        .arg(&p)
        .args(["--per", "vertex", "--out"])
        .arg(f("v.npy"))
        .arg("--remap")
        .arg(f("r.npy"))
        .arg("--indices-out")
        .arg(f("i.npy"))
        .arg("--signs")
        .arg(f("g.npy"))
        .arg("--status")
        .arg(f("s.npy")));
    let m = read_mesh(&p, &ReadOptions::default()).unwrap();
    let (vs, v) = read_npy::<f32>(&f("v.npy"));
    let (_, remap) = read_npy::<u32>(&f("r.npy"));
    let (is, ix) = read_npy::<u32>(&f("i.npy"));
    let (_, sign) = read_npy::<i8>(&f("g.npy"));
    let (_, status) = read_npy::<u8>(&f("s.npy"));
    let n = remap.len();
    assert_eq!(vs, vec![n as u64, 3, 3]);
    assert_eq!(is, vec![m.triangle_count() as u64, 3]);
    assert!(n > m.vertex_count(), "spot's mirrored region shares vertices with the rest: some must split ({msg})");
    let mut mirrored_vertices = 0;
    for (t, tri) in ix.chunks(3).enumerate() {
        let dl = delta([0, 1, 2].map(|k| m.uvs[m.indices[t][k] as usize]));
        for (k, &nv) in tri.iter().enumerate() {
            assert_eq!(remap[nv as usize], m.indices[t][k], "triangle {t}: re-indexing moved a corner");
            assert_eq!(sign[nv as usize] as f32, dl.signum(), "triangle {t}: vertex {nv} mixes signs");
        }
    }
    for k in 0..n {
        let mk = &v[9 * k..9 * k + 9];
        let det = mk[0] * (mk[4] * mk[8] - mk[5] * mk[7]) - mk[1] * (mk[3] * mk[8] - mk[5] * mk[6]) + mk[2] * (mk[3] * mk[7] - mk[4] * mk[6]);
        assert_eq!(det.signum(), sign[k] as f32, "vertex {k}");
        mirrored_vertices += (sign[k] < 0) as usize;
        assert!(status[k] == 0 || status[k] == 4, "spot has no degenerate triangles: status {}", status[k]);
    }
    assert!(mirrored_vertices > 0);
    // The split flag marks exactly the copies of input vertices that have
    // several (one per fan: a mirror boundary, or fans not joined by an edge).
    let mut copies = std::collections::HashMap::new();
    for &r in &remap {
        *copies.entry(r).or_insert(0usize) += 1;
    }
    for k in 0..n {
        assert_eq!(status[k] & 4 != 0, copies[&remap[k]] > 1, "vertex {k}");
    }
}

/// Minimal GLB reader for the tests: the JSON and a float accessor by name.
fn glb_attribute(bytes: &[u8], name: &str) -> Option<Vec<f32>> {
    let u = |o: usize| u32::from_le_bytes(bytes[o..o + 4].try_into().unwrap()) as usize;
    let jlen = u(12);
    let json: serde_json::Value = serde_json::from_slice(&bytes[20..20 + jlen]).unwrap();
    let bin = &bytes[20 + jlen + 8..];
    let acc = json["meshes"][0]["primitives"][0]["attributes"][name].as_u64()? as usize;
    let a = &json["accessors"][acc];
    let view = &json["bufferViews"][a["bufferView"].as_u64()? as usize];
    let comps = match a["type"].as_str()? {
        "SCALAR" => 1,
        "VEC2" => 2,
        "VEC3" => 3,
        "VEC4" => 4,
        _ => return None,
    };
    let off = view["byteOffset"].as_u64().unwrap_or(0) as usize + a["byteOffset"].as_u64().unwrap_or(0) as usize;
    let n = a["count"].as_u64()? as usize * comps;
    Some((0..n).map(|i| f32::from_le_bytes(bin[off + 4 * i..off + 4 * i + 4].try_into().unwrap())).collect())
}

fn angle_deg(a: [f32; 3], b: [f32; 3]) -> f64 {
    let (a, b) = (a.map(f64::from), b.map(f64::from));
    let d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let c = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt().atan2(d).to_degrees()
}

#[test]
fn gltf_tangent_w_matches_the_files_own() {
    // `--tangent texspace` writes texspace's frames; the file's vertices are
    // kept (split ones appended), so the comparison is per triangle corner.
    // (Before issue 11 this went through --remap over a re-indexed mesh.)
    let Some(p) = mesh("khronos/NormalTangentMirrorTest.glb") else { return };
    let d = tempfile::tempdir().unwrap();
    let (out, vnpy, inpy) = (d.path().join("out.glb"), d.path().join("v.npy"), d.path().join("i.npy"));
    ok(bin().arg("frames").arg(&p).args(["--tangent", "texspace", "--out"]).arg(&out));
    let orig = read_mesh(&p, &ReadOptions::default()).unwrap();
    let back = read_mesh(&out, &ReadOptions::default()).unwrap();
    let file_t = orig.tangents.as_ref().unwrap();
    let gen_t = back.tangents.as_ref().unwrap();
    let normals = back.normals.as_ref().unwrap();
    assert_eq!(orig.triangle_count(), back.triangle_count());
    let mut angles = Vec::new();
    for (t, (a, b)) in orig.indices.iter().zip(&back.indices).enumerate() {
        for k in 0..3 {
            let (f, g) = (file_t[a[k] as usize], gen_t[b[k] as usize]);
            assert_eq!(g[3], f[3], "triangle {t} corner {k}: generated w {} but the file has {}", g[3], f[3]);
            let n = normals[b[k] as usize];
            let dotn = g[0] * n[0] + g[1] * n[1] + g[2] * n[2];
            assert!(dotn.abs() < 1e-5, "triangle {t}: tangent not orthogonal to the normal ({dotn})");
            angles.push(angle_deg([g[0], g[1], g[2]], [f[0], f[1], f[2]]));
        }
    }
    assert_eq!(back.normals, orig.normals, "NORMAL is kept as it was");
    angles.sort_by(|a, b| a.total_cmp(b));
    let q = |p: f64| angles[((angles.len() - 1) as f64 * p).round() as usize];
    eprintln!(
        "NormalTangentMirrorTest TANGENT angle, texspace vs file: median {:.3}°, p90 {:.3}°, max {:.3}° over {} corners",
        q(0.5),
        q(0.9),
        q(1.0),
        angles.len()
    );
    assert!(q(0.5) < 5.0, "median {}", q(0.5));
    // The custom attributes are the per-vertex rows of M (the same V as
    // stored), corner by corner through both numberings.
    ok(bin().arg("frames").arg(&p).args(["--per", "vertex", "--out"]).arg(&vnpy).arg("--indices-out").arg(&inpy));
    let (_, v) = read_npy::<f32>(&vnpy);
    let (_, ix) = read_npy::<u32>(&inpy);
    let bytes = std::fs::read(&out).unwrap();
    let dpds = glb_attribute(&bytes, "_TEXSPACE_DPDS").unwrap();
    let dpdt = glb_attribute(&bytes, "_TEXSPACE_DPDT").unwrap();
    let ba = glb_attribute(&bytes, "_TEXSPACE_NORMAL_SCALE").unwrap();
    assert_eq!(ba.len(), back.vertex_count());
    for (c, &r) in ix.iter().enumerate() {
        let (k, r) = (back.indices[c / 3][c % 3] as usize, r as usize);
        assert_eq!(&dpds[3 * k..3 * k + 3], &v[9 * r..9 * r + 3]);
        assert_eq!(&dpdt[3 * k..3 * k + 3], &v[9 * r + 3..9 * r + 6]);
        let r2 = &v[9 * r + 6..9 * r + 9];
        let len = (r2[0] * r2[0] + r2[1] * r2[1] + r2[2] * r2[2]).sqrt();
        assert!((len - ba[k]).abs() <= 1e-5 * ba[k]);
    }
}

/// Node and the gltf-validator npm package, installed under the target dir
/// as the mesh crate's test does; `None` with a printed reason.
fn validator() -> Option<PathBuf> {
    if Command::new("node").arg("--version").output().map(|o| !o.status.success()).unwrap_or(true) {
        eprintln!("SKIP: node is not available; the Khronos glTF validator test did not run");
        return None;
    }
    let prefix = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("gltf-validator-npm");
    let pkg = prefix.join("node_modules/gltf-validator");
    if !pkg.join("package.json").is_file() {
        let status = Command::new("npm").args(["install", "--no-audit", "--no-fund", "--prefix"]).arg(&prefix).arg("gltf-validator").status();
        if !matches!(status, Ok(s) if s.success()) || !pkg.join("package.json").is_file() {
            eprintln!("SKIP: could not install the gltf-validator npm package ({status:?}); validator test did not run");
            return None;
        }
    }
    Some(pkg)
}

const VALIDATE_JS: &str = r#"
const fs = require('fs'), path = require('path');
const validator = require(process.argv[2]);
(async () => {
  for (const f of process.argv.slice(3)) {
    const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(f)), { uri: f, maxIssues: 0,
      externalResourceFunction: (u) => Promise.resolve(new Uint8Array(fs.readFileSync(path.join(path.dirname(f), u)))) });
    console.log(JSON.stringify({ file: f, numErrors: report.issues.numErrors, numWarnings: report.issues.numWarnings,
      errors: report.issues.messages.filter(m => m.severity === 0).slice(0, 5),
      warnings: report.issues.messages.filter(m => m.severity === 1).slice(0, 3) }));
  }
})().catch(e => { console.error(e); process.exit(2); });
"#;

#[test]
fn written_gltf_passes_the_khronos_validator() {
    let Some(_) = shared() else { return };
    let d = tempfile::tempdir().unwrap();
    let mut files = Vec::new();
    for (rel, out) in [
        ("khronos/NormalTangentMirrorTest.glb", "ntmt.glb"),
        ("khronos/NormalTangentTest.glb", "ntt.gltf"),
        ("spot/spot_triangulated.obj", "spot.glb"),
        ("cube/cube.obj", "cube.glb"),
        ("bob/bob_tri.obj", "bob.glb"),
    ] {
        let Some(p) = mesh(rel) else { return };
        let q = d.path().join(out);
        ok(bin().arg("frames").arg(&p).arg("--out").arg(&q));
        let back = read_mesh(&q, &ReadOptions::default()).unwrap();
        let m = read_mesh(&p, &ReadOptions::default()).unwrap();
        assert_eq!(back.triangle_count(), m.triangle_count(), "{rel}");
        assert!(back.tangents.is_some(), "{rel}");
        if rel.ends_with(".obj") {
            // OBJ's V up is written as glTF's V down.
            let (_, remap) = (0, ());
            let _ = remap;
            let v0 = m.uvs[m.indices[0][0] as usize][1];
            let w0 = back.uvs[back.indices[0][0] as usize][1];
            assert!((1.0 - v0 - w0).abs() < 1e-6, "{rel}: TEXCOORD_0 not converted to V down");
        }
        files.push(q);
    }
    let Some(pkg) = validator() else { return };
    // Negative control: a broken file must be reported.
    let control = d.path().join("control.glb");
    let mut bytes = std::fs::read(&files[0]).unwrap();
    let needle = b"\"TANGENT\":";
    let at = bytes.windows(needle.len()).position(|w| w == needle).unwrap();
    bytes[at + needle.len()] = b'9'; // a different (wrong-typed) accessor
    std::fs::write(&control, &bytes).unwrap();
    let script = d.path().join("validate.js");
    std::fs::write(&script, VALIDATE_JS).unwrap();
    let out = Command::new("node").arg(&script).arg(&pkg).args(&files).arg(&control).output().unwrap();
    assert!(out.status.success(), "validator failed: {}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let mut checked = 0;
    for line in text.lines() {
        let r: serde_json::Value = serde_json::from_str(line).unwrap();
        eprintln!("validator: {line}");
        if r["file"].as_str() == control.to_str() {
            assert!(r["numErrors"].as_u64().unwrap() > 0, "the validator missed the broken control file: {line}");
            continue;
        }
        assert_eq!(r["numErrors"], 0, "{line}");
        checked += 1;
    }
    assert_eq!(checked, files.len());
}

fn stats_json(p: &Path, extra: &[&str]) -> serde_json::Value {
    let out = ok(bin().arg("stats").arg(p).arg("--json").args(extra));
    let start = out.find('{').unwrap();
    let end = out.rfind('}').unwrap();
    serde_json::from_str(&out[start..=end]).unwrap()
}

#[test]
fn stats_reports_the_quirks_sources_md_lists() {
    if let Some(p) = mesh("spot/spot_triangulated.obj") {
        let r = stats_json(&p, &[]);
        assert_eq!(r["triangles"], 5856);
        assert_eq!(r["mirrored"], 177);
        assert_eq!(r["uv_seam_edges"], 288);
        assert_eq!(r["boundary_edges"], 0);
    }
    if let Some(p) = mesh("blub/blub_triangulated.obj") {
        let r = stats_json(&p, &[]);
        assert_eq!(r["near_degenerate_uv"], 83);
        assert_eq!(r["status"]["ok"], 14208, "near-degenerate, not degenerate");
    }
    if let Some(p) = mesh("pizza/pizza.obj") {
        let r = stats_json(&p, &[]);
        assert_eq!(r["mirrored"], r["triangles"]);
        assert_eq!(r["mirrored_fraction"], 1.0);
        assert_eq!(r["uv_seam_edges"], 19232);
        assert_eq!(r["boundary_edges"], 168);
        assert_eq!(r["edges"], 75015);
    }
    if let Some(p) = mesh("khronos/NormalTangentMirrorTest.glb") {
        // SOURCES.md's 40 mirrored counts with V up; glTF stores V down,
        // which flips every Δ: 5200 of 5240 as stored.
        let r = stats_json(&p, &[]);
        assert_eq!(r["mirrored"], 5200);
        assert_eq!(r["mirrored_if_v_flipped"], 40);
        let r = stats_json(&p, &["--flip-v"]);
        assert_eq!(r["mirrored"], 40);
    }
    if let Some(p) = mesh("cube/cube.obj") {
        let text = ok(bin().arg("stats").arg(&p));
        assert!(text.contains("triangles             48"), "{text}");
        assert!(text.contains("anisotropy"), "{text}");
    }
}

#[test]
fn stats_pictures_are_written() {
    let Some(p) = mesh("spot/spot_triangulated.obj") else { return };
    let d = tempfile::tempdir().unwrap();
    let dir = d.path().join("pics");
    ok(bin().arg("stats").arg(&p).arg("--plot").arg(&dir));
    for kind in ["hist", "uv-anisotropy", "uv-status", "mesh-anisotropy", "mesh-status"] {
        let f = dir.join(format!("spot_triangulated-{kind}.png"));
        let img = image::open(&f).unwrap_or_else(|e| panic!("{}: {e}", f.display())).to_rgb8();
        assert!(img.width() >= 800 && img.height() >= 600, "{kind}");
        // Something besides white, black and grey was drawn: the mesh in colour.
        let coloured = img.pixels().filter(|px| {
            let [r, g, b] = px.0;
            r.max(g).max(b) - r.min(g).min(b) > 40
        });
        assert!(coloured.count() > 10_000, "{kind}: too little drawn");
        assert!(std::fs::metadata(&f).unwrap().len() < 300_000, "{kind} is too large for docs");
    }
}

#[test]
fn bad_input_is_an_error_naming_the_file() {
    let d = tempfile::tempdir().unwrap();
    let bad = d.path().join("bad.obj");
    std::fs::write(&bad, "v 0 0 0\nv 1 0 0\nvt 0 0\nf 1/1 2/1 3/1\n").unwrap();
    let out = run(&["frames".as_ref(), bad.as_os_str(), "--out".as_ref(), d.path().join("o.npy").as_os_str()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.obj") && err.contains("line 4"), "{err}");
    assert!(!d.path().join("o.npy").exists());
    let glb = d.path().join("bad.glb");
    std::fs::write(&glb, b"glTF\x02\x00\x00\x00\xff\x00\x00\x00garbage").unwrap();
    for cmd in ["frames", "stats"] {
        let out = run(&[cmd.as_ref(), glb.as_os_str()]);
        assert!(!out.status.success());
        assert!(String::from_utf8_lossy(&out.stderr).contains("bad.glb"));
    }
    let out = run(&["stats".as_ref(), d.path().join("missing.ply").as_os_str()]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing.ply"));
    // Per-vertex outputs need --per vertex; glTF output needs a mesh.
    let good = d.path().join("tri.obj");
    std::fs::write(&good, "v 0 0 0\nv 2 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n").unwrap();
    let out = run(&["frames".as_ref(), good.as_os_str(), "--remap".as_ref(), d.path().join("r.npy").as_os_str()]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--per vertex"));
    let out = run(&["frames".as_ref(), good.as_os_str(), "--per".as_ref(), "triangle".as_ref(), "--out".as_ref(), d.path().join("x.glb").as_os_str()]);
    assert!(!out.status.success());
    // The tiny mesh round-trips to glb with the SPEC §9 frame.
    let q = d.path().join("tri.glb");
    ok(bin().arg("frames").arg(&good).args(["--tangent", "texspace", "--out"]).arg(&q));
    let bytes = std::fs::read(&q).unwrap();
    assert_eq!(glb_attribute(&bytes, "_TEXSPACE_DPDS").unwrap(), vec![2.0, 0.0, 0.0, 2.0, 0.0, 0.0, 2.0, 0.0, 0.0]);
    // V flipped to glTF's convention: ∂p/∂t with V down is −(0, 1, 0).
    assert_eq!(glb_attribute(&bytes, "_TEXSPACE_DPDT").unwrap()[..3], [0.0, -1.0, 0.0]);
    // Non-mirrored with V up: glTF w = +1 (the bitangent is +y = −∂p/∂t(V down)).
    let t = glb_attribute(&bytes, "TANGENT").unwrap();
    assert_eq!(&t[..4], &[1.0, 0.0, 0.0, 1.0]);
}

/// A one-node glTF (external .bin) of an anisotropic, non-planar quad; the
/// node rotates by 90° about z, scales by 2 and translates.
fn write_transformed_quad(dir: &Path) -> PathBuf {
    let pos: [[f32; 3]; 4] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.2], [1.0, 1.0, 0.0], [0.0, 1.0, 0.3]];
    let uv: [[f32; 2]; 4] = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]];
    let ix: [u16; 6] = [0, 1, 2, 0, 2, 3];
    let mut bin = Vec::new();
    pos.iter().flatten().chain(uv.iter().flatten()).for_each(|x| bin.extend(x.to_le_bytes()));
    ix.iter().for_each(|i| bin.extend(i.to_le_bytes()));
    std::fs::write(dir.join("quad.bin"), &bin).unwrap();
    let h = std::f32::consts::FRAC_1_SQRT_2;
    let gltf = format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}],
 "nodes": [{{"mesh": 0, "translation": [1, 2, 3], "rotation": [0, 0, {h}, {h}], "scale": [2, 2, 2]}}],
 "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0, "TEXCOORD_0": 1}}, "indices": 2}}]}}],
 "buffers": [{{"uri": "quad.bin", "byteLength": {}}}],
 "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": 48}}, {{"buffer": 0, "byteOffset": 48, "byteLength": 32}},
                 {{"buffer": 0, "byteOffset": 80, "byteLength": 12}}],
 "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0.3]}},
               {{"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"}},
               {{"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}}]}}"#,
        bin.len()
    );
    let p = dir.join("quad.gltf");
    std::fs::write(&p, gltf).unwrap();
    p
}

#[test]
fn world_applies_the_node_transform() {
    // Positions in world space are A·p + t with A = 2·R(z, 90°). The rows of
    // M are built from edge vectors (Eq. 14: b̃0/Δ, b̃1/Δ, n·b/(a|n|)), so
    // under a similarity each row is carried by A like a vector and all
    // three scale alike: M_world = M_local·Aᵀ, and M_world·A⁻ᵀ must give
    // M_local back. A⁻ᵀ = R/2.
    let dir = tempfile::tempdir().unwrap();
    let gltf = write_transformed_quad(dir.path());
    let a = [[0.0f64, -0.5, 0.0], [0.5, 0.0, 0.0], [0.0, 0.0, 0.5]];
    for rule in ["estimate", "upper", "isotropic"] {
        let frames = |world: bool, name: &str| {
            let out = dir.path().join(name);
            let mut cmd = bin();
            cmd.arg("frames").arg(&gltf).args(["--rule", rule, "--out"]).arg(&out);
            if world {
                cmd.arg("--world");
            }
            ok(&mut cmd);
            let (shape, m) = read_npy::<f32>(&out);
            assert_eq!(shape, vec![2, 3, 3]);
            m
        };
        let (local, world) = (frames(false, "local.npy"), frames(true, "world.npy"));
        assert!(local.iter().zip(&world).any(|(l, w)| (l - w).abs() > 0.1), "--world changed nothing");
        for t in 0..2 {
            for i in 0..3 {
                for j in 0..3 {
                    let back: f64 = (0..3).map(|k| world[9 * t + 3 * i + k] as f64 * a[k][j]).sum();
                    let want = local[9 * t + 3 * i + j] as f64;
                    assert!((back - want).abs() < 1e-5, "{rule}: triangle {t} M[{i}][{j}]: {back} vs {want}");
                }
            }
        }
    }
}
