//! `texspace frames IN.glb|gltf --out OUT.glb|gltf` keeps the input document
//! and only adds TANGENT: on the Khronos files, on every khronos-features
//! file (SOURCES.md lists their quirks) and on a generated glTF with every
//! feature (two scenes, nested TRS and matrix nodes, a skin, animations,
//! morph targets, two UV sets with a mirrored normal-map set, vertex
//! colours interleaved with texture coordinates, a sparse morph target, a
//! camera, KHR_materials_* and KHR_texture_transform, extras, external .bin
//! and images, accessors shared by two primitives).
//!
//! Both files are parsed here independently of the writer (GLB chunks, data
//! URIs and external files by hand) and compared: the JSON documents
//! structurally, every original bufferView byte for byte, and every
//! attribute (morph targets included) of every primitive corner by corner
//! through the new indices, so split vertices must carry the same bytes.
//! The Khronos validator must report nothing new except UNUSED_MESH_TANGENT
//! on primitives whose material has no normal texture.

use base64::Engine as _;
use serde_json::{json, Value};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

mod common;
use common::{bin, ok, shared_mesh};

fn validator() -> Option<PathBuf> {
    common::npm_package("gltf-validator", "gltf-validator", "the Khronos glTF validator part")
}




struct Asset {
    json: Value,
    buffers: Vec<Vec<u8>>,
}

fn load(p: &Path) -> Asset {
    let bytes = std::fs::read(p).unwrap();
    let (json, blob): (Value, Option<Vec<u8>>) = if bytes.starts_with(b"glTF") {
        let u = |o: usize| u32::from_le_bytes(bytes[o..o + 4].try_into().unwrap()) as usize;
        assert_eq!(u(8), bytes.len(), "{}: GLB length", p.display());
        let jl = u(12);
        assert_eq!(&bytes[16..20], b"JSON");
        let json = serde_json::from_slice(&bytes[20..20 + jl]).unwrap();
        let blob = (bytes.len() > 20 + jl).then(|| {
            let o = 20 + jl;
            assert_eq!(&bytes[o + 4..o + 8], b"BIN\0");
            bytes[o + 8..o + 8 + u(o)].to_vec()
        });
        (json, blob)
    } else {
        (serde_json::from_slice(&bytes).unwrap(), None)
    };
    let dir = p.parent().unwrap();
    let buffers = json["buffers"]
        .as_array()
        .into_iter()
        .flatten()
        .map(|b| match b["uri"].as_str() {
            None => blob.clone().expect("BIN chunk"),
            Some(u) if u.starts_with("data:") => {
                base64::engine::general_purpose::STANDARD.decode(u.split_once(',').unwrap().1).unwrap()
            }
            Some(u) => std::fs::read(dir.join(u)).unwrap_or_else(|e| panic!("{}: buffer {u}: {e}", p.display())),
        })
        .collect();
    Asset { json, buffers }
}

fn view_bytes(a: &Asset, v: usize) -> &[u8] {
    let view = &a.json["bufferViews"][v];
    let off = view["byteOffset"].as_u64().unwrap_or(0) as usize;
    &a.buffers[view["buffer"].as_u64().unwrap() as usize][off..off + view["byteLength"].as_u64().unwrap() as usize]
}

fn element_size(acc: &Value) -> usize {
    let c = match acc["componentType"].as_u64().unwrap() {
        5120 | 5121 => 1,
        5122 | 5123 => 2,
        _ => 4,
    };
    let n = match acc["type"].as_str().unwrap() {
        "SCALAR" => 1,
        "VEC2" => 2,
        "VEC3" => 3,
        "VEC4" | "MAT2" => 4,
        "MAT3" => 9,
        _ => 16,
    };
    c * n
}

/// Element `i` of accessor `acc`, as stored.
fn element(a: &Asset, acc: u64, i: usize) -> Vec<u8> {
    let ac = &a.json["accessors"][acc as usize];
    let es = element_size(ac);
    if let Some(sp) = ac.get("sparse") {
        // Sparse: the substituted value where the index list names `i`.
        let (ix, vals) = (&sp["indices"], &sp["values"]);
        let isz = if ix["componentType"] == 5121 { 1 } else if ix["componentType"] == 5123 { 2 } else { 4 };
        let ib = &view_bytes(a, ix["bufferView"].as_u64().unwrap() as usize)[ix["byteOffset"].as_u64().unwrap_or(0) as usize..];
        let vb = &view_bytes(a, vals["bufferView"].as_u64().unwrap() as usize)[vals["byteOffset"].as_u64().unwrap_or(0) as usize..];
        for k in 0..sp["count"].as_u64().unwrap() as usize {
            let t = ib[k * isz..(k + 1) * isz].iter().rev().fold(0usize, |s, &b| (s << 8) | b as usize);
            if t == i {
                return vb[k * es..(k + 1) * es].to_vec();
            }
        }
    }
    let Some(v) = ac["bufferView"].as_u64() else { return vec![0; es] };
    let stride = a.json["bufferViews"][v as usize]["byteStride"].as_u64().map_or(es, |s| s as usize);
    let o = ac["byteOffset"].as_u64().unwrap_or(0) as usize + i * stride;
    view_bytes(a, v as usize)[o..o + es].to_vec()
}

fn f32s(b: &[u8]) -> Vec<f32> {
    b.chunks_exact(4).map(|c| f32::from_le_bytes(c.try_into().unwrap())).collect()
}

/// The corners of a TRIANGLES primitive: its index list, or 0..count.
fn corner_list(a: &Asset, p: &Value) -> Vec<usize> {
    assert!(p.get("mode").is_none_or(|m| m == 4), "test files are TRIANGLES");
    match p["indices"].as_u64() {
        Some(ix) => {
            let n = a.json["accessors"][ix as usize]["count"].as_u64().unwrap() as usize;
            (0..n)
                .map(|i| {
                    let e = element(a, ix, i);
                    e.iter().rev().fold(0usize, |s, &b| (s << 8) | b as usize)
                })
                .collect()
        }
        None => (0..a.json["accessors"][p["attributes"]["POSITION"].as_u64().unwrap() as usize]["count"].as_u64().unwrap() as usize)
            .collect(),
    }
}

fn without(v: &Value, keys: &[&str]) -> Value {
    let mut v = v.clone();
    if let Some(o) = v.as_object_mut() {
        keys.iter().for_each(|k| drop(o.remove(*k)));
    }
    v
}

/// Output = input plus TANGENT (and `extra` attribute names): see the module notes.
fn check_roundtrip(input: &Path, output: &Path, extra: &[&str], replaces_tangents: bool) -> usize {
    let (a, b) = (load(input), load(output));
    let what = format!("{} -> {}", input.display(), output.display());
    let (ao, bo) = (a.json.as_object().unwrap(), b.json.as_object().unwrap());
    for (k, v) in ao {
        if !["meshes", "accessors", "bufferViews", "buffers"].contains(&k.as_str()) {
            assert_eq!(&bo[k], v, "{what}: top-level '{k}' changed");
        }
    }
    for k in bo.keys() {
        assert!(ao.contains_key(k) || ["bufferViews", "buffers", "accessors"].contains(&k.as_str()), "{what}: new key {k}");
    }
    let accs = |j: &Value| j["accessors"].as_array().cloned().unwrap_or_default();
    let (aa, ba) = (accs(&a.json), accs(&b.json));
    // TANGENT accessors of the input, which --tangent mikktspace|texspace may rewrite.
    let input_tangents: BTreeSet<u64> = a.json["meshes"]
        .as_array()
        .into_iter()
        .flatten()
        .flat_map(|m| m["primitives"].as_array().cloned().unwrap_or_default())
        .filter_map(|p| p["attributes"]["TANGENT"].as_u64())
        .collect();
    let mut repointed = BTreeSet::new();
    // A bufferView may change only where every accessor now on it is a
    // primitive's (checked corner by corner below): the data of a
    // re-pointed accessor takes the index of its old view.
    let mut prim_accessors = BTreeSet::new();
    for m in b.json["meshes"].as_array().into_iter().flatten() {
        for p in m["primitives"].as_array().into_iter().flatten() {
            prim_accessors.extend(p["indices"].as_u64());
            let maps = std::iter::once(&p["attributes"]).chain(p["targets"].as_array().into_iter().flatten());
            maps.filter_map(Value::as_object).for_each(|o| prim_accessors.extend(o.values().filter_map(Value::as_u64)));
        }
    }
    let mut views_moved = BTreeSet::new();
    let mut views_other = BTreeSet::new();
    for (i, acc) in ba.iter().enumerate() {
        for path in ["/bufferView", "/sparse/indices/bufferView", "/sparse/values/bufferView"] {
            if let Some(v) = acc.pointer(path).and_then(Value::as_u64) {
                if prim_accessors.contains(&(i as u64)) { views_moved.insert(v) } else { views_other.insert(v) };
            }
        }
    }
    for im in b.json["images"].as_array().into_iter().flatten() {
        views_other.extend(im["bufferView"].as_u64());
    }
    let views_moved: BTreeSet<u64> = views_moved.difference(&views_other).copied().collect();
    for (i, acc) in aa.iter().enumerate() {
        if replaces_tangents && input_tangents.contains(&(i as u64)) {
            repointed.insert(i as u64);
            continue;
        }
        if &ba[i] != acc {
            let moved = ["bufferView", "byteOffset", "count", "sparse"];
            assert_eq!(without(&ba[i], &moved), without(acc, &moved), "{what}: accessor {i} changed beyond its data");
            repointed.insert(i as u64);
        }
    }
    let views = |j: &Value| j["bufferViews"].as_array().cloned().unwrap_or_default();
    let (av, bv) = (views(&a.json), views(&b.json));
    for (i, v) in av.iter().enumerate() {
        if views_moved.contains(&(i as u64)) {
            continue; // only primitives' accessors on it: checked corner by corner
        }
        // Its bytes may move (the bytes no view names any more are left
        // out), at the same offset modulo 16.
        assert_eq!(without(&bv[i], &["buffer", "byteOffset"]), without(v, &["buffer", "byteOffset"]), "{what}: bufferView {i} changed");
        let off = |v: &Value| v["byteOffset"].as_u64().unwrap_or(0) % 16;
        assert_eq!(off(&bv[i]), off(v), "{what}: bufferView {i} moved off its alignment");
        assert_eq!(view_bytes(&b, i), view_bytes(&a, i), "{what}: bytes of bufferView {i} changed");
    }
    // Nothing is kept that no view names (16 bytes of alignment per view at most).
    let named: usize = bv.iter().map(|v| v["byteLength"].as_u64().unwrap() as usize + 16).sum();
    let stored: usize = b.buffers.iter().map(|x| x.len()).sum();
    assert!(stored <= named + 16, "{what}: {stored} bytes stored in buffers, only {named} named by views (with alignment)");
    let (am, bm) = (a.json["meshes"].as_array().cloned().unwrap_or_default(), b.json["meshes"].as_array().cloned().unwrap_or_default());
    assert_eq!(am.len(), bm.len(), "{what}: meshes");
    let mut tangents_added = 0;
    for (mi, (ma, mb)) in am.iter().zip(&bm).enumerate() {
        assert_eq!(without(ma, &["primitives"]), without(mb, &["primitives"]), "{what}: mesh {mi}");
        let (pa, pb) = (ma["primitives"].as_array().unwrap(), mb["primitives"].as_array().unwrap());
        assert_eq!(pa.len(), pb.len());
        for (pi, (p, q)) in pa.iter().zip(pb).enumerate() {
            let w = format!("{what}: mesh {mi} primitive {pi}");
            let keys = ["attributes", "indices", "targets"];
            assert_eq!(without(p, &keys), without(q, &keys), "{w}");
            let (attrs_a, attrs_b) = (p["attributes"].as_object().unwrap(), q["attributes"].as_object().unwrap());
            for k in attrs_b.keys() {
                assert!(attrs_a.contains_key(k) || k == "TANGENT" || extra.contains(&k.as_str()), "{w}: attribute {k} added");
            }
            let normal_texture = p["material"].as_u64().map(|m| &a.json["materials"][m as usize]["normalTexture"]);
            let uv_set = normal_texture.and_then(|t| t["texCoord"].as_u64()).unwrap_or(0);
            let want = attrs_a.contains_key("TANGENT")
                || (attrs_a.contains_key("NORMAL") && attrs_a.contains_key(&format!("TEXCOORD_{uv_set}")));
            assert_eq!(attrs_b.contains_key("TANGENT"), want, "{w}: TANGENT expected: {want}");
            let (ca, cb) = (corner_list(&a, p), corner_list(&b, q));
            assert_eq!(ca.len(), cb.len(), "{w}: corner count");
            let mut pairs: Vec<(u64, u64)> = attrs_a.iter().map(|(k, v)| (v.as_u64().unwrap(), attrs_b[k].as_u64().unwrap())).collect();
            if let Some(ta) = p["targets"].as_array() {
                let tb = q["targets"].as_array().expect("targets kept");
                assert_eq!(ta.len(), tb.len());
                for (x, y) in ta.iter().zip(tb) {
                    let (x, y) = (x.as_object().unwrap(), y.as_object().unwrap());
                    assert_eq!(x.keys().collect::<Vec<_>>(), y.keys().collect::<Vec<_>>(), "{w}: target attributes");
                    pairs.extend(x.iter().map(|(k, v)| (v.as_u64().unwrap(), y[k].as_u64().unwrap())));
                }
            }
            let replaced = attrs_a.contains_key("TANGENT") && attrs_a["TANGENT"] != attrs_b["TANGENT"] || repointed.contains(&attrs_a.get("TANGENT").and_then(Value::as_u64).unwrap_or(u64::MAX));
            for (ia, ib) in pairs {
                if replaced && Some(ia) == attrs_a.get("TANGENT").and_then(Value::as_u64) {
                    continue;
                }
                for (c, (&va, &vb)) in ca.iter().zip(&cb).enumerate() {
                    assert_eq!(element(&a, ia, va), element(&b, ib, vb), "{w}: accessor {ia} -> {ib}, corner {c}: bytes differ");
                }
            }
            if let (false, Some(t)) = (attrs_a.contains_key("TANGENT"), attrs_b.get("TANGENT")) {
                tangents_added += 1;
                let t = t.as_u64().unwrap();
                for &v in &cb {
                    let x = f32s(&element(&b, t, v));
                    let len = (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
                    assert!((len - 1.0).abs() < 1e-4 && x[3].abs() == 1.0, "{w}: TANGENT {x:?} at vertex {v}");
                }
            }
        }
    }
    tangents_added
}


const VALIDATE_JS: &str = r#"
const fs = require('fs'), path = require('path');
const validator = require(process.argv[2]);
(async () => {
  const f = process.argv[3];
  const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(f)), { uri: f, maxIssues: 0,
    externalResourceFunction: (u) => new Promise((ok, no) => {
      try { ok(new Uint8Array(fs.readFileSync(path.join(path.dirname(f), decodeURIComponent(u))))); } catch (e) { no(e.toString()); }
    }) });
  console.log(JSON.stringify(report.issues.messages.map(m => [m.code, m.pointer || '', m.severity])));
})().catch(e => { console.error(e); process.exit(2); });
"#;

fn messages(pkg: &Path, f: &Path) -> BTreeSet<(String, String, i64)> {
    // One script file per call: tests run in parallel.
    static N: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let k = N.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let js = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("roundtrip-validate-{}-{k}.js", std::process::id()));
    std::fs::write(&js, VALIDATE_JS).unwrap();
    let out = Command::new("node").arg(&js).arg(pkg).arg(f).output().unwrap();
    let _ = std::fs::remove_file(&js);
    assert!(out.status.success(), "validator: {}", String::from_utf8_lossy(&out.stderr));
    let v: Vec<(String, String, i64)> = serde_json::from_slice(&out.stdout).unwrap();
    v.into_iter().collect()
}

/// Nothing new from the validator but UNUSED_MESH_TANGENT on primitives
/// whose material has no normal texture.
fn check_validator(pkg: &Path, input: &Path, output: &Path) {
    let (a, b) = (messages(pkg, input), messages(pkg, output));
    let doc = load(input).json;
    for m in b.difference(&a) {
        let pointer = m.1.trim_end_matches("/attributes/TANGENT");
        let material = doc.pointer(pointer).and_then(|p| p["material"].as_u64());
        let has_nt = material.is_some_and(|i| doc["materials"][i as usize].get("normalTexture").is_some());
        // A .gltf's external images stay external (copied beside) in a .glb: an info.
        // So do buffers other than the first (buffer 0 becomes the BIN chunk).
        let converted = input.extension() != output.extension();
        let image_uri = converted
            && (m.0 == "URI_GLB" || m.0 == "DATA_URI_GLB")
            && m.1 != "/buffers/0/uri";
        assert!(m.0 == "UNUSED_MESH_TANGENT" && !has_nt || image_uri, "{}: new validator message {m:?}", output.display());
    }
    assert!(b.iter().all(|m| m.2 != 0), "{}: validator errors {b:?}", output.display());
}

const FILES: &[&str] = &[
    "khronos/NormalTangentTest.glb",
    "khronos/NormalTangentMirrorTest.glb",
    "khronos-features/MultiUVTest.glb",
    "khronos-features/TextureTransformTest/TextureTransformTest.gltf",
    "khronos-features/RiggedSimple.glb",
    "khronos-features/Fox.glb",
    "khronos-features/AnimatedMorphCube.glb",
    "khronos-features/SimpleMorph.gltf",
    "khronos-features/BoxTextured/BoxTextured.gltf",
    "khronos-features/BoxAnimated.glb",
];

#[test]
fn real_files_come_back_whole_with_tangents() {
    let d = tempfile::tempdir().unwrap();
    let pkg = validator();
    for rel in FILES {
        let Some(p) = shared_mesh(rel) else { continue };
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        let ext = p.extension().unwrap().to_string_lossy().into_owned();
        for (mode, other) in [("keep", false), ("mikktspace", false), ("keep", true)] {
            // Same container, and the other one (external files copied / embedded).
            let out_ext = if other { if ext == "glb" { "gltf" } else { "glb" } } else { &ext };
            let sub = d.path().join(format!("{mode}-{other}"));
            std::fs::create_dir_all(&sub).unwrap();
            let out = sub.join(format!("{}.{out_ext}", name.trim_end_matches(&format!(".{ext}"))));
            ok(bin().arg("frames").arg(&p).args(["--tangent", mode, "--out"]).arg(&out));
            let added = check_roundtrip(&p, &out, &[], mode != "keep");
            eprintln!("{rel} --tangent {mode} -> .{out_ext}: TANGENT added to {added} primitives");
            if let Some(pkg) = &pkg {
                check_validator(pkg, &p, &out);
            }
        }
    }
}

/// The bytes of an accessor's elements appended to `bin`, returning its index.
struct Builder {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Builder {
    fn add(&mut self, data: &[u8], target: Option<u32>, acc: Value) -> usize {
        while self.bin.len() % 4 != 0 {
            self.bin.push(0);
        }
        let mut v = json!({ "buffer": 0, "byteOffset": self.bin.len(), "byteLength": data.len() });
        if let Some(t) = target {
            v["target"] = json!(t);
        }
        self.bin.extend_from_slice(data);
        self.views.push(v);
        let mut acc = acc;
        acc["bufferView"] = json!(self.views.len() - 1);
        self.accessors.push(acc);
        self.accessors.len() - 1
    }
    fn floats(&mut self, v: &[f32], ty: &str, n: usize, target: Option<u32>, minmax: bool) -> usize {
        let bytes: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
        let mut acc = json!({ "componentType": 5126, "count": n, "type": ty });
        if minmax {
            let k = v.len() / n;
            let min: Vec<f32> = (0..k).map(|c| (0..n).map(|i| v[i * k + c]).fold(f32::MAX, f32::min)).collect();
            let max: Vec<f32> = (0..k).map(|c| (0..n).map(|i| v[i * k + c]).fold(f32::MIN, f32::max)).collect();
            acc["min"] = json!(min);
            acc["max"] = json!(max);
        }
        self.add(&bytes, target, acc)
    }
}

fn png(p: &Path, rgb: [u8; 3]) {
    image::RgbImage::from_pixel(4, 4, image::Rgb(rgb)).save(p).unwrap();
}

/// The generated glTF with every feature (see the module notes), as
/// `dir/feat.gltf` + `feat.bin` + `tex/base.png`, `tex/normal.png`.
fn write_every_feature(dir: &Path) -> PathBuf {
    let mut b = Builder { bin: Vec::new(), views: Vec::new(), accessors: Vec::new() };
    // A 3×2 grid of vertices (x = 0, 1, 2; y = 0, 1), bent at x = 1.
    let pos: Vec<f32> = (0..6).flat_map(|i| { let (x, y) = ((i % 3) as f32, (i / 3) as f32); [x, y, if i % 3 == 1 { 0.3 } else { 0.0 }] }).collect();
    let nrm: Vec<f32> = (0..6).flat_map(|_| [0.0, 0.0, 1.0]).collect();
    let uv0: Vec<f32> = (0..6).flat_map(|i| [(i % 3) as f32 / 2.0, 1.0 - (i / 3) as f32]).collect();
    // Set 1 (the normal map's) is mirrored at x = 1: vertices 1 and 4 must split.
    let uv1: Vec<f32> = (0..6).flat_map(|i| [((i % 3) as f32 - 1.0).abs(), 1.0 - (i / 3) as f32]).collect();
    let p = b.floats(&pos, "VEC3", 6, Some(34962), true);
    let n = b.floats(&nrm, "VEC3", 6, Some(34962), false);
    // TEXCOORD_0 and COLOR_0 interleaved in one view (byteStride 12).
    let inter: Vec<u8> = (0..6)
        .flat_map(|i| {
            let mut e: Vec<u8> = uv0[2 * i..2 * i + 2].iter().flat_map(|x| x.to_le_bytes()).collect();
            e.extend([40 * i as u8, 255 - 40 * i as u8, 7, 255]);
            e
        })
        .collect();
    let t0 = b.add(&inter, Some(34962), json!({ "componentType": 5126, "count": 6, "type": "VEC2" }));
    let view = b.views.len() - 1;
    b.views[view]["byteStride"] = json!(12);
    b.accessors.push(json!({ "bufferView": view, "byteOffset": 8, "componentType": 5121, "normalized": true, "count": 6, "type": "VEC4" }));
    let c0 = b.accessors.len() - 1;
    // A sparse morph target: zeros but for vertices 2 and 4.
    let si = b.add(&[2u8, 0, 4, 0], None, json!({}));
    b.accessors.pop();
    let sv = b.floats(&[0.0, 0.5, 0.0, 0.0, 0.0, -0.5], "VEC3", 2, None, false);
    b.accessors.pop();
    b.accessors.push(json!({ "componentType": 5126, "count": 6, "type": "VEC3", "min": [0.0, 0.0, -0.5], "max": [0.0, 0.5, 0.0],
        "sparse": { "count": 2, "indices": { "bufferView": b.views.len() - 2, "componentType": 5123 }, "values": { "bufferView": b.views.len() - 1 } } }));
    let sparse = b.accessors.len() - 1;
    let _ = (si, sv);
    let t1 = b.floats(&uv1, "VEC2", 6, Some(34962), false);
    let joints = b.add(&[0u8; 24], Some(34962), json!({ "componentType": 5121, "count": 6, "type": "VEC4" }));
    let wts: Vec<f32> = (0..6).flat_map(|_| [1.0, 0.0, 0.0, 0.0]).collect();
    let w0 = b.floats(&wts, "VEC4", 6, Some(34962), false);
    let dp: Vec<f32> = (0..6).flat_map(|i| [0.0, 0.0, 0.1 * i as f32]).collect();
    let tp = b.floats(&dp, "VEC3", 6, Some(34962), true);
    let dn: Vec<f32> = (0..6).flat_map(|_| [0.0, 0.1, 0.0]).collect();
    let tn = b.floats(&dn, "VEC3", 6, Some(34962), false);
    let idx: Vec<u8> = [0u16, 1, 4, 0, 4, 3, 1, 2, 5, 1, 5, 4].iter().flat_map(|i| i.to_le_bytes()).collect();
    let i0 = b.add(&idx, Some(34963), json!({ "componentType": 5123, "count": 12, "type": "SCALAR" }));
    let idx1: Vec<u8> = [0u16, 1, 4, 0, 4, 3].iter().flat_map(|i| i.to_le_bytes()).collect();
    let i1 = b.add(&idx1, Some(34963), json!({ "componentType": 5123, "count": 6, "type": "SCALAR" }));
    let ibm: Vec<f32> = [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0].to_vec();
    let ib = b.floats(&ibm, "MAT4", 1, None, false);
    let times = b.floats(&[0.0, 1.0], "SCALAR", 2, None, true);
    let rots = b.floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.7071068, 0.7071068], "VEC4", 2, None, false);
    let mw = b.floats(&[0.0, 0.0, 1.0, 0.5], "SCALAR", 4, None, false);
    std::fs::write(dir.join("feat.bin"), &b.bin).unwrap();
    std::fs::create_dir_all(dir.join("tex")).unwrap();
    png(&dir.join("tex/base.png"), [200, 120, 40]);
    png(&dir.join("tex/normal.png"), [128, 128, 255]);
    let doc = json!({
        "asset": { "version": "2.0", "generator": "roundtrip.rs", "copyright": "test", "extras": { "made": "by hand" } },
        "extensionsUsed": ["KHR_texture_transform", "KHR_materials_emissive_strength", "KHR_materials_clearcoat"],
        "scene": 0,
        "scenes": [{ "nodes": [0], "name": "main", "extras": { "k": [1, 2] } }, { "nodes": [4], "name": "second" }],
        "nodes": [
            { "name": "root", "children": [1, 3], "translation": [1.0, 2.0, 3.0], "rotation": [0.0, 0.7071068, 0.0, 0.7071068], "scale": [2.0, 2.0, 2.0] },
            { "name": "body", "mesh": 0, "skin": 0, "children": [2], "matrix": [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.5, 0.0, 0.0, 1.0], "weights": [0.25, 0.75] },
            { "name": "joint", "translation": [0.0, 1.0, 0.0], "extras": { "bone": true } },
            { "name": "eye", "camera": 0, "translation": [0.0, 0.0, 5.0] },
            { "name": "copy", "mesh": 0, "scale": [0.5, 0.5, 0.5] }
        ],
        "meshes": [{
            "name": "strip",
            "weights": [0.0, 0.0],
            "extras": { "targetNames": ["up", "tilt"] },
            "primitives": [
                { "attributes": { "POSITION": p, "NORMAL": n, "TEXCOORD_0": t0, "TEXCOORD_1": t1, "COLOR_0": c0, "JOINTS_0": joints, "WEIGHTS_0": w0 },
                  "indices": i0, "material": 0, "targets": [{ "POSITION": tp, "NORMAL": tn }, { "POSITION": sparse }], "extras": { "part": "mirrored" } },
                { "attributes": { "POSITION": p, "NORMAL": n, "TEXCOORD_0": t0, "JOINTS_0": joints, "WEIGHTS_0": w0 },
                  "indices": i1, "material": 1, "targets": [{ "POSITION": tp, "NORMAL": tn }, { "POSITION": tp }] }
            ]
        }],
        "skins": [{ "joints": [2], "inverseBindMatrices": ib, "name": "rig" }],
        "animations": [{ "name": "wave", "samplers": [
                { "input": times, "output": rots, "interpolation": "LINEAR" },
                { "input": times, "output": mw }
            ], "channels": [
                { "sampler": 0, "target": { "node": 2, "path": "rotation" } },
                { "sampler": 1, "target": { "node": 1, "path": "weights" } }
            ] }],
        "cameras": [{ "type": "perspective", "perspective": { "yfov": 0.8, "znear": 0.1, "aspectRatio": 1.5 }, "extras": { "lens": 35 } }],
        "materials": [
            { "name": "mirrored",
              "pbrMetallicRoughness": { "baseColorTexture": { "index": 0, "texCoord": 0,
                  "extensions": { "KHR_texture_transform": { "offset": [0.1, 0.2], "scale": [2.0, 2.0], "rotation": 0.3 } } },
                  "metallicFactor": 0.0 },
              "normalTexture": { "index": 1, "texCoord": 1, "scale": 0.8 },
              "emissiveFactor": [1.0, 0.5, 0.0],
              "extensions": { "KHR_materials_emissive_strength": { "emissiveStrength": 2.5 }, "KHR_materials_clearcoat": { "clearcoatFactor": 0.5 } },
              "extras": { "note": "uses set 1 for the normal map" } },
            { "name": "plain", "doubleSided": true }
        ],
        "textures": [{ "source": 0, "sampler": 0 }, { "source": 1, "sampler": 0 }],
        "images": [{ "uri": "tex/base.png", "name": "base" }, { "uri": "tex/normal.png" }],
        "samplers": [{ "magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 33648 }],
        "buffers": [{ "uri": "feat.bin", "byteLength": b.bin.len() }],
        "bufferViews": b.views,
        "accessors": b.accessors
    });
    let path = dir.join("feat.gltf");
    std::fs::write(&path, serde_json::to_vec_pretty(&doc).unwrap()).unwrap();
    path
}

#[test]
fn a_gltf_with_every_feature_comes_back_whole() {
    let d = tempfile::tempdir().unwrap();
    let input = write_every_feature(d.path());
    let pkg = validator();
    for (mode, ext, extra) in [
        ("keep", "gltf", vec![]),
        ("keep", "glb", vec![]),
        ("mikktspace", "gltf", vec![]),
        ("texspace", "glb", vec!["_TEXSPACE_DPDS", "_TEXSPACE_DPDT", "_TEXSPACE_NORMAL_SCALE"]),
    ] {
        let outdir = d.path().join(format!("out-{mode}-{ext}"));
        std::fs::create_dir_all(&outdir).unwrap();
        let out = outdir.join(format!("feat-out.{ext}"));
        let err = ok(bin().arg("frames").arg(&input).args(["--tangent", mode, "--out"]).arg(&out));
        assert_eq!(check_roundtrip(&input, &out, &extra, mode != "keep"), 2, "{mode} .{ext}: both primitives get TANGENT");
        // The mirrored set split vertices 1 and 4 of the first primitive.
        assert!(err.contains(if mode == "texspace" { "vertices split" } else { " 2 vertices split" }), "{mode}: {err}");
        // External images are copied beside the output; so is the .bin of a .gltf
        // (a .glb takes buffer 0 into its BIN chunk).
        for img in ["tex/base.png", "tex/normal.png", "feat.bin"].into_iter().filter(|f| ext == "gltf" || !f.ends_with(".bin")) {
            assert_eq!(std::fs::read(outdir.join(img)).unwrap(), std::fs::read(d.path().join(img)).unwrap(), "{img} copied");
        }
        if let Some(pkg) = &pkg {
            check_validator(pkg, &input, &out);
        }
    }
}

/// The image bytes a material's texture slot names (embedded by bufferView).
fn texture_bytes(a: &Asset, slot: &Value) -> Vec<u8> {
    let tex = &a.json["textures"][slot["index"].as_u64().unwrap() as usize];
    let img = &a.json["images"][tex["source"].as_u64().unwrap() as usize];
    view_bytes(a, img["bufferView"].as_u64().unwrap() as usize).to_vec()
}

#[test]
fn an_obj_material_becomes_a_gltf_material() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path().join("obj");
    std::fs::create_dir_all(dir.join("maps")).unwrap();
    png(&dir.join("maps/albedo.png"), [10, 200, 30]);
    png(&dir.join("maps/normal.png"), [128, 128, 255]);
    std::fs::write(dir.join("quad.mtl"), "newmtl other\nKd 1 0 0\nnewmtl skin\nKd 0.5 0.25 1.0\nmap_Kd maps/albedo.png\nnorm -bm 1.0 maps/normal.png\n").unwrap();
    let obj = "mtllib quad.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl skin\nf 1/1 2/2 3/3 4/4\n";
    std::fs::write(dir.join("quad.obj"), obj).unwrap();
    let pkg = validator();
    for (ext, mode) in [("glb", "keep"), ("gltf", "texspace")] {
        let out = d.path().join(format!("quad.{ext}"));
        let err = ok(bin().arg("frames").arg(dir.join("quad.obj")).args(["--tangent", mode, "--out"]).arg(&out));
        assert!(err.contains("material 'skin'"), "{err}");
        let a = load(&out);
        let m = &a.json["materials"][0];
        assert_eq!(m["name"], "skin");
        assert_eq!(m["pbrMetallicRoughness"]["baseColorFactor"], json!([0.5, 0.25, 1.0, 1.0]));
        assert_eq!(texture_bytes(&a, &m["pbrMetallicRoughness"]["baseColorTexture"]), std::fs::read(dir.join("maps/albedo.png")).unwrap());
        assert_eq!(texture_bytes(&a, &m["normalTexture"]), std::fs::read(dir.join("maps/normal.png")).unwrap());
        assert_eq!(a.json["meshes"][0]["primitives"][0]["material"], 0);
        if let Some(pkg) = &pkg {
            let msgs = messages(pkg, &out);
            assert!(msgs.iter().all(|m| m.2 > 1), "{ext}: validator errors or warnings {msgs:?}");
            assert!(!msgs.iter().any(|m| m.0 == "UNUSED_MESH_TANGENT"), "{ext}: the normal map uses TANGENT: {msgs:?}");
        }
    }
    // The .mtl and its images are read inside the OBJ's folder only.
    std::fs::write(d.path().join("outside.png"), b"\x89PNG\r\n\x1a\n").unwrap();
    for (mtl, uri) in [("newmtl skin\nmap_Kd ../outside.png\n", "../outside.png"), ("newmtl skin\nnorm /etc/passwd\n", "/etc/passwd")] {
        std::fs::write(dir.join("quad.mtl"), mtl).unwrap();
        let out = bin().arg("frames").arg(dir.join("quad.obj")).arg("--out").arg(d.path().join("x.glb")).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && err.contains(uri) && err.contains("quad.obj"), "{err}");
    }
}

#[test]
fn bob_comes_with_its_texture() {
    let Some(p) = shared_mesh("bob/bob_tri.obj") else { return };
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("bob.glb");
    ok(bin().arg("frames").arg(&p).arg("--out").arg(&out));
    let a = load(&out);
    let m = &a.json["materials"][0];
    assert_eq!(m["name"], "feathers");
    let want = std::fs::read(p.parent().unwrap().join("bob_diffuse.png")).unwrap();
    assert_eq!(texture_bytes(&a, &m["pbrMetallicRoughness"]["baseColorTexture"]), want);
}
