//! `GltfDoc` on hand-built documents: compressed geometry is refused naming
//! the extension; an edit without splits leaves every original byte and
//! object; a split duplicates the other attributes; `Mesh::with_corner_tangents`.

use serde_json::json;
use texspace_mesh::{glb_bytes, read_obj, AttributeValues, CornerAttribute, ExtraAttributes, GltfDoc, ReadOptions};

fn quad_glb() -> Vec<u8> {
    let obj = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\nf 1/1/1 2/2/1 3/3/1 4/4/1\n";
    let quad = read_obj(obj, "q", &ReadOptions::default()).unwrap();
    glb_bytes(&quad, &ExtraAttributes::default()).unwrap()
}

/// The GLB's JSON with `f` applied, as a .gltf with the BIN as a data URI.
fn edited(f: impl FnOnce(&mut serde_json::Value)) -> Vec<u8> {
    let raw = quad_glb();
    let glb = gltf::Glb::from_slice(&raw).unwrap();
    let mut json: serde_json::Value = serde_json::from_slice(&glb.json).unwrap();
    use base64::Engine as _;
    let uri = format!("data:application/octet-stream;base64,{}", base64::engine::general_purpose::STANDARD.encode(glb.bin.unwrap()));
    json["buffers"][0]["uri"] = json!(uri);
    f(&mut json);
    serde_json::to_vec(&json).unwrap()
}

#[test]
fn compressed_geometry_is_refused_naming_the_extension() {
    for ext in ["KHR_draco_mesh_compression", "EXT_meshopt_compression"] {
        let bytes = edited(|j| j["extensionsUsed"] = json!([ext]));
        let e = GltfDoc::from_bytes(&bytes, None, "c.gltf").unwrap_err().to_string();
        assert!(e.contains(ext) && e.contains("c.gltf"), "{e}");
    }
}

fn tangents(doc: &GltfDoc, w: impl Fn(usize) -> f32) -> (texspace_mesh::PrimitiveGeometry, Vec<CornerAttribute>) {
    let g = doc.geometry(0, 0, 0).unwrap();
    let corners = (0..g.triangles.len() * 3).map(|c| [1.0, 0.0, 0.0, w(c)]).collect();
    (g, vec![CornerAttribute { name: "TANGENT".into(), values: AttributeValues::Vec4(corners) }])
}

#[test]
fn an_edit_without_splits_only_appends() {
    let bytes = edited(|j| j["asset"]["extras"] = json!({ "keep": "me" }));
    let mut doc = GltfDoc::from_bytes(&bytes, None, "q.gltf").unwrap();
    let before = doc.json().clone();
    let (g, attrs) = tangents(&doc, |_| 1.0);
    let r = doc.set_corner_attributes(0, 0, &g, &attrs).unwrap();
    assert_eq!((r.vertices_before, r.vertices_after), (4, 4));
    let after = doc.json();
    for k in ["asset", "nodes", "scenes", "buffers"] {
        assert_eq!(after[k], before[k], "{k}");
    }
    let nacc = before["accessors"].as_array().unwrap().len();
    assert_eq!(after["accessors"].as_array().unwrap()[..nacc], before["accessors"].as_array().unwrap()[..]);
    let prim = &after["meshes"][0]["primitives"][0];
    assert_eq!(prim["attributes"]["TANGENT"], json!(nacc));
    assert_eq!(prim["indices"], before["meshes"][0]["primitives"][0]["indices"]);
}

#[test]
fn a_split_duplicates_the_other_attributes() {
    let mut doc = GltfDoc::from_bytes(&edited(|_| {}), None, "q.gltf").unwrap();
    // Triangle 1's corners get w = −1: vertices 0 and 2 (shared) split.
    let (g, attrs) = tangents(&doc, |c| if c >= 3 { -1.0 } else { 1.0 });
    let r = doc.set_corner_attributes(0, 0, &g, &attrs).unwrap();
    assert_eq!((r.vertices_before, r.vertices_after), (4, 6));
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("s.glb");
    doc.write(&out).unwrap();
    let back = GltfDoc::open(&out).unwrap();
    let h = back.geometry(0, 0, 0).unwrap();
    assert_eq!(h.positions.len(), 6);
    for (t, (a, b)) in g.triangles.iter().zip(&h.triangles).enumerate() {
        for k in 0..3 {
            let (i, j) = (a[k] as usize, b[k] as usize);
            assert_eq!(g.positions[i], h.positions[j], "triangle {t}");
            assert_eq!(g.uvs[i], h.uvs[j]);
            assert_eq!(g.normals.as_ref().unwrap()[i], h.normals.as_ref().unwrap()[j]);
            assert_eq!(h.tangents.as_ref().unwrap()[j][3], if t == 1 { -1.0 } else { 1.0 });
        }
    }
}

#[test]
fn mesh_with_corner_tangents_splits_where_corners_differ() {
    let obj = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n";
    let m = read_obj(obj, "q", &ReadOptions::default()).unwrap();
    let corners: Vec<[f32; 4]> = (0..6).map(|c| [1.0, 0.0, 0.0, if c >= 3 { -1.0 } else { 1.0 }]).collect();
    let s = m.with_corner_tangents(&corners);
    assert_eq!(s.vertex_count(), 6);
    s.validate("q").unwrap();
    for (t, (a, b)) in m.indices.iter().zip(&s.indices).enumerate() {
        for k in 0..3 {
            assert_eq!(m.positions[a[k] as usize], s.positions[b[k] as usize]);
            assert_eq!(s.tangents.as_ref().unwrap()[b[k] as usize], corners[3 * t + k]);
        }
    }
}

/// A grid of `n × n` quads as a GLB (many shared vertices).
fn grid_glb(n: usize) -> Vec<u8> {
    let mut obj = String::new();
    for j in 0..=n {
        for i in 0..=n {
            obj += &format!("v {i} {j} 0\nvt {} {}\n", i as f32 / n as f32, j as f32 / n as f32);
        }
    }
    obj += "vn 0 0 1\n";
    let w = n + 1;
    for j in 0..n {
        for i in 0..n {
            let a = j * w + i + 1;
            obj += &format!("f {a}/{a}/1 {}/{}/1 {}/{}/1\nf {a}/{a}/1 {}/{}/1 {}/{}/1\n", a + 1, a + 1, a + w + 1, a + w + 1, a + w + 1, a + w + 1, a + w, a + w);
        }
    }
    let m = read_obj(obj.as_bytes(), "g", &ReadOptions::default()).unwrap();
    glb_bytes(&m, &ExtraAttributes::default()).unwrap()
}

/// The split by its definition (a map from (vertex, values) to the output
/// vertex, first value keeps the index, new ones appended in order of
/// first use): what the chained splitter must reproduce.
fn reference_split(n: usize, tris: &[[u32; 3]], value: impl Fn(usize) -> Vec<u32>) -> (usize, Vec<[u32; 3]>) {
    let mut ids = std::collections::HashMap::new();
    let mut used = vec![false; n];
    let mut next = n as u32;
    let out = tris
        .iter()
        .enumerate()
        .map(|(t, tri)| {
            std::array::from_fn(|k| {
                let v = tri[k];
                *ids.entry((v, value(3 * t + k))).or_insert_with(|| {
                    if !std::mem::replace(&mut used[v as usize], true) {
                        v
                    } else {
                        next += 1;
                        next - 1
                    }
                })
            })
        })
        .collect();
    (next as usize, out)
}

#[test]
fn indexed_attributes_equal_corner_attributes_and_the_split_its_definition() {
    let bytes = grid_glb(12);
    let base = GltfDoc::from_bytes(&bytes, None, "g.glb").unwrap();
    let g = base.geometry(0, 0, 0).unwrap();
    // Per "output vertex" values: a few distinct tangents (signs and
    // directions, −0.0 against +0.0 too) scattered over the corners.
    let distinct: Vec<[f32; 4]> = vec![[1.0, 0.0, 0.0, 1.0], [1.0, -0.0, 0.0, 1.0], [0.0, 1.0, 0.0, -1.0], [0.6, 0.8, 0.0, 1.0]];
    let index: Vec<[u32; 3]> = (0..g.triangles.len()).map(|t| std::array::from_fn(|k| ((t * 7 + k * 3 + t / 5) % 11 % 4) as u32)).collect();
    let corner_values: Vec<[f32; 4]> = index.iter().flatten().map(|&i| distinct[i as usize]).collect();
    let (mut a, mut b) = (GltfDoc::from_bytes(&bytes, None, "g.glb").unwrap(), GltfDoc::from_bytes(&bytes, None, "g.glb").unwrap());
    let ra = a.set_corner_attributes(0, 0, &g, &[CornerAttribute { name: "TANGENT".into(), values: AttributeValues::Vec4(corner_values.clone()) }]).unwrap();
    let rb = b.set_indexed_attributes(0, 0, &g, &index, &[CornerAttribute { name: "TANGENT".into(), values: AttributeValues::Vec4(distinct.clone()) }]).unwrap();
    assert_eq!(ra, rb);
    let d = tempfile::tempdir().unwrap();
    let (pa, pb) = (d.path().join("a.glb"), d.path().join("b.glb"));
    a.write(&pa).unwrap();
    b.write(&pb).unwrap();
    assert_eq!(std::fs::read(&pa).unwrap(), std::fs::read(&pb).unwrap(), "indexed and per-corner edits differ");
    // The streamed pieces are the bytes `files` gives.
    let files = a.files(&pa).unwrap();
    let pieces = a.output_files(&pa).unwrap();
    assert_eq!(files.len(), pieces.len());
    for (f, p) in files.iter().zip(&pieces) {
        let mut w = Vec::new();
        p.write_to(&mut w).unwrap();
        assert_eq!((&f.0, &f.1), (&p.path, &w));
        assert_eq!(p.len(), w.len() as u64);
    }
    // The split against its definition (-0.0 equal to +0.0).
    let key = |c: usize| corner_values[c].iter().map(|x| if *x == 0.0 { 0 } else { x.to_bits() }).collect::<Vec<u32>>();
    let (m, tris) = reference_split(g.positions.len(), &g.triangles, key);
    assert_eq!(ra.vertices_after, m);
    let h = GltfDoc::open(&pa).unwrap().geometry(0, 0, 0).unwrap();
    assert_eq!(h.triangles, tris);
    assert!(m > g.positions.len(), "the case must split vertices");
}

/// The BIN chunk's length of a written GLB.
fn bin_len(path: &std::path::Path) -> usize {
    let raw = std::fs::read(path).unwrap();
    gltf::Glb::from_slice(&raw).unwrap().bin.map_or(0, |b| b.len())
}

#[test]
fn a_split_leaves_out_the_bytes_no_view_names_unless_something_else_may_name_them() {
    // With a split, the old attribute bytes are named by no view any more:
    // left out of the output, the kept views' bytes unchanged.
    let write_split = |bytes: &[u8], name: &str| {
        let mut doc = GltfDoc::from_bytes(bytes, None, "q.gltf").unwrap();
        let (g, attrs) = tangents(&doc, |c| if c >= 3 { -1.0 } else { 1.0 });
        doc.set_corner_attributes(0, 0, &g, &attrs).unwrap();
        let d = tempfile::tempdir().unwrap();
        let out = d.path().join(name);
        doc.write(&out).unwrap();
        let back = GltfDoc::open(&out).unwrap();
        let h = back.geometry(0, 0, 0).unwrap();
        (bin_len(&out), h.positions.len(), back.json().clone(), d)
    };
    let plain = edited(|_| {});
    let (compact, n, json, _d) = write_split(&plain, "s.glb");
    assert_eq!(n, 6);
    let named: usize = json["bufferViews"].as_array().unwrap().iter().map(|v| v["byteLength"].as_u64().unwrap() as usize + 16).sum();
    assert!(compact <= named, "{compact} bytes for {named} named");
    // An object other than a bufferView with a `buffer` member (as an
    // extension's may have): every input byte is kept.
    let named_elsewhere = edited(|j| j["asset"]["extras"] = json!({ "buffer": 0, "byteOffset": 0, "byteLength": 4 }));
    let (whole, n, _, _d2) = write_split(&named_elsewhere, "w.glb");
    assert_eq!(n, 6);
    let raw = quad_glb();
    let input_bin = gltf::Glb::from_slice(&raw).unwrap().bin.unwrap().len();
    assert!(whole >= input_bin && whole > compact, "kept {whole}, input {input_bin}, compacted {compact}");
}
