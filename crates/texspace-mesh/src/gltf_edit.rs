//! Adding per-corner attributes to a [`GltfDoc`] primitive, splitting vertices
//! where corners of one vertex disagree, and writing the document back.
//!
//! Nothing the edit does not own changes: the new data goes into bufferViews
//! appended after the existing buffer bytes; existing accessors keep their
//! bytes. Where a vertex must be split (its corners got different tangents, at
//! a mirror boundary or a hard edge), every attribute of the primitive, morph
//! targets included, is written again with the split vertices' elements
//! duplicated byte for byte, and the indices are rewritten (strips and fans
//! become TRIANGLES). An accessor that only this primitive uses is re-pointed
//! at the new data in place (its index, name, min/max, extras and extensions
//! kept), so nothing is left unused; a shared one is left alone and the
//! primitive gets a new accessor.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use base64::Engine as _;
use gltf::accessor::Dimensions;
use serde_json::{json, Value};

use crate::error::{Location, MeshError};
use crate::gltf_doc::{BufferSource, GltfDoc, PrimitiveGeometry};
use crate::gltf_read::{component_size, view_bytes};
use crate::gltf_write::{write_temp, AttributeValues};

const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const FLOAT: u32 = 5126;

/// Where an accessor names bufferViews.
const VIEW_REFS: [&str; 3] = ["/bufferView", "/sparse/indices/bufferView", "/sparse/values/bufferView"];

/// One attribute given per triangle corner (3 values per triangle, in the
/// order of [`PrimitiveGeometry::triangles`]).
#[derive(Debug, Clone, PartialEq)]
pub struct CornerAttribute {
    /// glTF semantic: `TANGENT`, or an application-specific `_NAME`.
    pub name: String,
    /// One value per corner, all finite.
    pub values: AttributeValues,
}

/// An accessor's stored elements (see `GltfDoc::element_bytes`).
struct Elements {
    base: Vec<u8>,
    esize: usize,
    has_view: bool,
    sparse: Option<Vec<(usize, Vec<u8>)>>,
}

/// What [`GltfDoc::set_corner_attributes`] did to a primitive.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EditReport {
    /// Vertices of the primitive before.
    pub vertices_before: usize,
    /// Vertices after (more when some were split).
    pub vertices_after: usize,
}

fn align4(v: &mut Vec<u8>) {
    while v.len() % 4 != 0 {
        v.push(0);
    }
}

/// Every accessor index the document refers to, with how often.
fn accessor_uses(json: &Value) -> HashMap<u64, usize> {
    let mut uses = HashMap::new();
    let mut add = |v: Option<&Value>| {
        if let Some(i) = v.and_then(Value::as_u64) {
            *uses.entry(i).or_insert(0) += 1;
        }
    };
    let arr = |v: &Value, k: &str| v.get(k).and_then(Value::as_array).cloned().unwrap_or_default();
    for m in arr(json, "meshes") {
        for p in arr(&m, "primitives") {
            add(p.get("indices"));
            for map in std::iter::once(p.get("attributes").cloned()).chain(arr(&p, "targets").into_iter().map(Some)) {
                if let Some(Value::Object(o)) = map {
                    o.values().for_each(|v| add(Some(v)));
                }
            }
        }
    }
    for s in arr(json, "skins") {
        add(s.get("inverseBindMatrices"));
    }
    for a in arr(json, "animations") {
        for s in arr(&a, "samplers") {
            add(s.get("input"));
            add(s.get("output"));
        }
    }
    for n in arr(json, "nodes") {
        if let Some(Value::Object(o)) = n.pointer("/extensions/EXT_mesh_gpu_instancing/attributes") {
            o.values().for_each(|v| add(Some(v)));
        }
    }
    uses
}

/// Vertices after splitting where corners disagree (see [`split_vertices`]).
pub(crate) struct Split {
    /// Output vertex -> the input vertex it copies (the first `n` are the input's own).
    pub source: Vec<u32>,
    /// Triangles over the output vertices.
    pub triangles: Vec<[u32; 3]>,
    /// Output vertex -> one corner (3·triangle + k) that uses it, if any.
    pub corner_of: Vec<Option<usize>>,
}

/// Splits the vertices of `triangles` (over `n` vertices) so that all corners
/// sharing an output vertex have bit-equal values (`-0.0` = `+0.0`) in every
/// `(components, per-corner values)` of `flats`. A vertex keeps its index
/// for the first value met; others get new indices from `n` on, in order.
pub(crate) fn split_vertices(n: usize, triangles: &[[u32; 3]], flats: &[(usize, Vec<f32>)]) -> Split {
    let mut source: Vec<u32> = (0..n as u32).collect();
    let mut used = vec![false; n];
    let mut ids: HashMap<(u32, Vec<u32>), u32> = HashMap::new();
    let mut tris = Vec::with_capacity(triangles.len());
    let mut corner_of: Vec<Option<usize>> = vec![None; n];
    for (t, tri) in triangles.iter().enumerate() {
        let mut out = [0u32; 3];
        for k in 0..3 {
            let c = 3 * t + k;
            let v = tri[k];
            let key: Vec<u32> = flats
                .iter()
                .flat_map(|(nc, f)| f[c * nc..(c + 1) * nc].iter().map(|x| if *x == 0.0 { 0 } else { x.to_bits() }))
                .collect();
            let id = *ids.entry((v, key)).or_insert_with(|| {
                if !std::mem::replace(&mut used[v as usize], true) {
                    v
                } else {
                    source.push(v);
                    source.len() as u32 - 1
                }
            });
            if id as usize >= corner_of.len() {
                corner_of.resize(id as usize + 1, None);
            }
            corner_of[id as usize].get_or_insert(c);
            out[k] = id;
        }
        tris.push(out);
    }
    Split { source, triangles: tris, corner_of }
}

impl crate::mesh::Mesh {
    /// This mesh with per-corner tangents (3 per triangle, as
    /// [`crate::mikktspace_corners`] gives them) as [`Mesh::tangents`](crate::Mesh::tangents),
    /// vertices split where the corners of one vertex disagree (every other
    /// per-vertex array duplicated; triangles and primitives in the same order).
    pub fn with_corner_tangents(&self, corners: &[[f32; 4]]) -> crate::mesh::Mesh {
        let flat = vec![(4, corners.iter().flatten().copied().collect::<Vec<f32>>())];
        let sp = split_vertices(self.positions.len(), &self.indices, &flat);
        let pick = |v: &[[f32; 3]]| sp.source.iter().map(|&s| v[s as usize]).collect::<Vec<_>>();
        let tangents = (0..sp.source.len())
            .map(|v| sp.corner_of[v].map_or([1.0, 0.0, 0.0, 1.0], |c| corners[c]))
            .collect();
        crate::mesh::Mesh {
            positions: pick(&self.positions),
            uvs: sp.source.iter().map(|&s| self.uvs[s as usize]).collect(),
            normals: self.normals.as_deref().map(pick),
            tangents: Some(tangents),
            indices: sp.triangles,
            position_ids: sp.source.iter().map(|&s| self.position_ids[s as usize]).collect(),
            primitives: self.primitives.clone(),
            warnings: self.warnings.clone(),
        }
    }
}

impl GltfDoc {
    fn loc(&self, mesh: usize, primitive: usize, accessor: Option<usize>) -> Location {
        Location::Primitive { mesh, primitive, accessor }
    }

    /// Appends a bufferView over `data` (4-byte aligned) and returns its index.
    fn push_view(&mut self, data: &[u8], stride: Option<usize>, target: u32) -> usize {
        let v = self.push_view_untargeted(data);
        if let Some(s) = stride {
            self.json["bufferViews"][v]["byteStride"] = json!(s);
        }
        self.json["bufferViews"][v]["target"] = json!(target);
        v
    }

    /// Appends a bufferView without `target` (sparse parts, images).
    fn push_view_untargeted(&mut self, data: &[u8]) -> usize {
        align4(&mut self.added);
        let v = json!({ "buffer": 0, "byteOffset": self.added.len(), "byteLength": data.len() });
        self.added.extend_from_slice(data);
        let views = self.json.as_object_mut().expect("checked object").entry("bufferViews").or_insert(json!([]));
        let list = views.as_array_mut().expect("bufferViews is an array (validated)");
        list.push(v);
        self.added_views.push(list.len() - 1);
        list.len() - 1
    }

    /// Stores `acc` for `existing` in place when only one reference uses it,
    /// else as a new accessor; returns the index to refer to.
    fn put_accessor(&mut self, existing: Option<u64>, uses: &HashMap<u64, usize>, mut acc: Value) -> u64 {
        let list = self.json.as_object_mut().expect("checked object").entry("accessors").or_insert(json!([]));
        let list = list.as_array_mut().expect("accessors is an array (validated)");
        if let Some(i) = existing.filter(|i| uses.get(i) == Some(&1)) {
            if let Some(old) = list.get(i as usize).cloned() {
                for k in ["name", "extras", "extensions"] {
                    if let Some(v) = old.get(k) {
                        acc[k] = v.clone();
                    }
                }
                list[i as usize] = acc;
                self.reuse_views(&old, i as usize);
                return i;
            }
        }
        list.push(acc);
        list.len() as u64 - 1
    }

    /// How many references (accessors, their sparse parts, images) name bufferView `v`.
    fn view_uses(&self, v: u64) -> usize {
        let mut uses = 0;
        for a in self.json["accessors"].as_array().into_iter().flatten() {
            uses += VIEW_REFS.iter().filter(|p| a.pointer(p).and_then(Value::as_u64) == Some(v)).count();
        }
        for im in self.json["images"].as_array().into_iter().flatten() {
            uses += usize::from(im.get("bufferView").and_then(Value::as_u64) == Some(v));
        }
        uses
    }

    /// Accessor `i`, re-pointed from `old` to views just appended: each view
    /// of `old` that nothing uses any more takes one of the new views (the
    /// last appended first), so no bufferView is left unused.
    fn reuse_views(&mut self, old: &Value, i: usize) {
        let mut free: Vec<u64> = VIEW_REFS.iter().filter_map(|p| old.pointer(p).and_then(Value::as_u64)).collect();
        free.sort_unstable();
        free.dedup();
        free.retain(|&v| self.view_uses(v) == 0);
        while let Some(&slot) = free.first() {
            let last = self.json["bufferViews"].as_array().map_or(0, Vec::len) as u64;
            let Some(last) = last.checked_sub(1) else { return };
            let Some(path) = VIEW_REFS.iter().find(|p| self.json["accessors"][i].pointer(p).and_then(Value::as_u64) == Some(last)) else { return };
            let Some(k) = self.added_views.iter().position(|&v| v == last as usize) else { return };
            if slot >= last {
                return;
            }
            let list = self.json["bufferViews"].as_array_mut().expect("bufferViews array");
            let moved = list.pop().expect("the appended view");
            list[slot as usize] = moved;
            self.added_views[k] = slot as usize;
            if let Some(r) = self.json["accessors"][i].pointer_mut(path) {
                *r = json!(slot);
            }
            free.remove(0);
        }
    }

    /// The elements of an accessor as tightly packed bytes, exactly as
    /// stored: the base (zeros without a bufferView) and, for a sparse
    /// accessor, its (index, value) substitutions, not applied.
    fn element_bytes(&self, index: usize, loc: Location) -> Result<Elements, MeshError> {
        let file = self.file.as_str();
        let bad = |m: &str| MeshError::malformed(file, loc.clone(), m.to_string());
        let acc = self.doc.accessors().nth(index).ok_or_else(|| bad("no such accessor"))?;
        if matches!(acc.dimensions(), Dimensions::Mat2 | Dimensions::Mat3 | Dimensions::Mat4) {
            return Err(MeshError::Unsupported { file: file.into(), reason: format!("{loc}: matrix vertex attribute") });
        }
        let esize = component_size(acc.data_type()) * acc.dimensions().multiplicity();
        let count = acc.count();
        let total = count.checked_mul(esize).ok_or_else(|| bad("accessor size overflows"))?;
        let mut out;
        let mut sparse = None;
        match acc.view() {
            Some(view) => {
                let data = view_bytes(&view, &self.buffers, file)?;
                let stride = view.stride().unwrap_or(esize);
                let need = stride
                    .checked_mul(count.saturating_sub(1))
                    .and_then(|x| x.checked_add(esize))
                    .and_then(|x| x.checked_add(acc.offset()));
                if count > 0 && need.is_none_or(|n| n > data.len() || stride < esize) {
                    return Err(bad("accessor extends past the end of its bufferView"));
                }
                out = Vec::with_capacity(total);
                for i in 0..count {
                    let o = acc.offset() + i * stride;
                    out.extend_from_slice(&data[o..o + esize]);
                }
            }
            None => {
                if count > (1 << 20) {
                    return Err(bad("accessor without bufferView is implausibly large"));
                }
                out = vec![0; total];
            }
        }
        if let Some(sp) = acc.sparse() {
            let iv = sp.indices();
            let isz = match iv.index_type() {
                gltf::accessor::sparse::IndexType::U8 => 1,
                gltf::accessor::sparse::IndexType::U16 => 2,
                gltf::accessor::sparse::IndexType::U32 => 4,
            };
            let idata = view_bytes(&iv.view(), &self.buffers, file)?;
            let vdata = view_bytes(&sp.values().view(), &self.buffers, file)?;
            let (io, vo, n) = (iv.offset(), sp.values().offset(), sp.count());
            let fits = |off: usize, sz: usize, len: usize| n.checked_mul(sz).and_then(|x| x.checked_add(off)).is_some_and(|e| e <= len);
            if !fits(io, isz, idata.len()) || !fits(vo, esize, vdata.len()) {
                return Err(bad("sparse indices or values extend past their bufferView"));
            }
            let mut entries = Vec::with_capacity(n);
            for k in 0..n {
                let b = &idata[io + k * isz..io + (k + 1) * isz];
                let t = b.iter().rev().fold(0usize, |a, &x| (a << 8) | x as usize);
                if t >= count {
                    return Err(bad("sparse index out of range"));
                }
                entries.push((t, vdata[vo + k * esize..vo + (k + 1) * esize].to_vec()));
            }
            sparse = Some(entries);
        }
        Ok(Elements { base: out, esize, has_view: acc.view().is_some(), sparse })
    }

    /// Adds (or replaces) attributes of primitive `primitive` of mesh `mesh`,
    /// given per corner of `geom.triangles` (from [`GltfDoc::geometry`] on
    /// the same primitive). Corners of one vertex with equal values (bit for
    /// bit) share it; otherwise the vertex is split (see the module notes).
    /// Vertices used by no triangle get `(1, 0, 0, 1)` as TANGENT and zeros
    /// for other attributes.
    pub fn set_corner_attributes(
        &mut self,
        mesh: usize,
        primitive: usize,
        geom: &PrimitiveGeometry,
        attrs: &[CornerAttribute],
    ) -> Result<EditReport, MeshError> {
        let file = self.file.clone();
        let corners = geom.triangles.len() * 3;
        let n = geom.positions.len();
        let mut flats = Vec::new();
        for a in attrs {
            let f = a.values.flat();
            if a.values.len() != corners || f.iter().any(|x| !x.is_finite()) {
                return Err(MeshError::InvalidMesh {
                    file,
                    location: self.loc(mesh, primitive, None),
                    message: format!("attribute {} needs {corners} finite corner values, got {}", a.name, a.values.len()),
                });
            }
            flats.push((f.len() / corners.max(1), f));
        }
        let Split { source, triangles: tris, corner_of } = split_vertices(n, &geom.triangles, &flats);
        let m = source.len();
        let uses = accessor_uses(&self.json);
        let prim_ptr = format!("/meshes/{mesh}/primitives/{primitive}");
        let prim = self.json.pointer(&prim_ptr).cloned().ok_or_else(|| {
            MeshError::malformed(&file, self.loc(mesh, primitive, None), "no such primitive")
        })?;
        let mut attributes = prim.get("attributes").cloned().unwrap_or(json!({}));
        let mut targets = prim.get("targets").cloned();
        let mut indices = prim.get("indices").cloned();
        let mut mode = prim.get("mode").cloned();
        if m > n {
            // Split: every attribute again, the split vertices duplicated.
            let rewrite = |doc: &mut GltfDoc, map: &mut Value| -> Result<(), MeshError> {
                let Value::Object(o) = map else { return Ok(()) };
                for (name, acc) in o.iter_mut() {
                    if attrs.iter().any(|a| &a.name == name) {
                        continue;
                    }
                    let Some(ai) = acc.as_u64() else { continue };
                    let loc = doc.loc(mesh, primitive, Some(ai as usize));
                    let el = doc.element_bytes(ai as usize, loc.clone())?;
                    let esize = el.esize;
                    if el.base.len() < n * esize {
                        return Err(MeshError::malformed(&doc.file, loc, format!("{name} has fewer elements than POSITION ({n})")));
                    }
                    let old = &doc.json["accessors"][ai as usize];
                    let mut new = json!({ "componentType": old["componentType"], "count": m, "type": old["type"] });
                    for k in ["normalized", "min", "max"] {
                        if let Some(v) = old.get(k) {
                            new[k] = v.clone();
                        }
                    }
                    if el.has_view {
                        let stride = esize.div_ceil(4) * 4;
                        let mut data = Vec::with_capacity(m * stride);
                        for &s in &source {
                            data.extend_from_slice(&el.base[s as usize * esize..(s as usize + 1) * esize]);
                            data.resize(data.len() + stride - esize, 0);
                        }
                        new["bufferView"] = json!(doc.push_view(&data, (stride != esize).then_some(stride), ARRAY_BUFFER));
                    }
                    if let Some(entries) = &el.sparse {
                        // Kept sparse: each substitution follows its vertex and its copies.
                        let mut at: HashMap<usize, &[u8]> = HashMap::new();
                        for (t, v) in entries {
                            at.insert(*t, v);
                        }
                        let hits: Vec<(usize, &[u8])> = source.iter().enumerate().filter_map(|(j, s)| at.get(&(*s as usize)).map(|v| (j, *v))).collect();
                        let wide = m > 65535;
                        let mut ix: Vec<u8> = hits.iter().flat_map(|(j, _)| if wide { (*j as u32).to_le_bytes().to_vec() } else { (*j as u16).to_le_bytes().to_vec() }).collect();
                        align4(&mut ix);
                        let vals: Vec<u8> = hits.iter().flat_map(|(_, v)| v.to_vec()).collect();
                        let iview = doc.push_view_untargeted(&ix);
                        let vview = doc.push_view_untargeted(&vals);
                        new["sparse"] = json!({ "count": hits.len(),
                            "indices": { "bufferView": iview, "componentType": if wide { 5125 } else { 5123 } },
                            "values": { "bufferView": vview } });
                    }
                    *acc = json!(doc.put_accessor(Some(ai), &uses, new));
                }
                Ok(())
            };
            rewrite(self, &mut attributes)?;
            if let Some(Value::Array(ts)) = &mut targets {
                for t in ts.iter_mut() {
                    rewrite(self, t)?;
                }
            }
            let max = tris.iter().flatten().copied().max().unwrap_or(0);
            let old_type = indices.as_ref().and_then(Value::as_u64).and_then(|i| self.json["accessors"][i as usize]["componentType"].as_u64());
            let ctype = match old_type {
                Some(5121) if max < 255 => 5121,
                Some(5123) | Some(5121) if max < 65535 => 5123,
                None if max < 65535 => 5123,
                _ => 5125,
            };
            let size = component_size(match ctype {
                5121 => gltf::accessor::DataType::U8,
                5123 => gltf::accessor::DataType::U16,
                _ => gltf::accessor::DataType::U32,
            });
            let mut data: Vec<u8> = tris.iter().flatten().flat_map(|&i| i.to_le_bytes()[..size].to_vec()).collect();
            align4(&mut data);
            let view = self.push_view(&data, None, ELEMENT_ARRAY_BUFFER);
            let acc = json!({ "bufferView": view, "componentType": ctype, "count": tris.len() * 3, "type": "SCALAR" });
            let existing = indices.as_ref().and_then(Value::as_u64);
            indices = Some(json!(self.put_accessor(existing, &uses, acc)));
            if mode.is_some() {
                mode = Some(json!(4));
            }
        }
        // The new attributes, one value per output vertex.
        for (a, (nc, f)) in attrs.iter().zip(&flats) {
            let nc = *nc;
            let mut vals = vec![0f32; m * nc];
            for v in 0..m {
                match corner_of.get(v).copied().flatten() {
                    Some(c) => vals[v * nc..(v + 1) * nc].copy_from_slice(&f[c * nc..(c + 1) * nc]),
                    None if a.name == "TANGENT" && nc == 4 => vals[v * 4..v * 4 + 4].copy_from_slice(&[1.0, 0.0, 0.0, 1.0]),
                    None => {}
                }
            }
            let bytes: Vec<u8> = vals.iter().flat_map(|x| x.to_le_bytes()).collect();
            let view = self.push_view(&bytes, None, ARRAY_BUFFER);
            let ty = match nc {
                1 => "SCALAR",
                2 => "VEC2",
                3 => "VEC3",
                _ => "VEC4",
            };
            let mut acc = json!({ "bufferView": view, "componentType": FLOAT, "count": m, "type": ty });
            let existing = attributes.get(&a.name).and_then(Value::as_u64);
            // Replacing an accessor that states its bounds: state the new ones.
            if existing.is_some_and(|i| self.json["accessors"][i as usize].get("min").is_some()) {
                let bound = |f: fn(f32, f32) -> f32| (0..nc).map(|c| (0..m).map(|v| vals[v * nc + c]).reduce(f).unwrap_or(0.0)).collect::<Vec<f32>>();
                acc["min"] = json!(bound(f32::min));
                acc["max"] = json!(bound(f32::max));
            }
            attributes[&a.name] = json!(self.put_accessor(existing, &uses, acc));
        }
        let p = self.json.pointer_mut(&prim_ptr).expect("looked up above");
        p["attributes"] = attributes;
        for (k, v) in [("targets", targets), ("indices", indices), ("mode", mode)] {
            if let Some(v) = v {
                p[k] = v;
            }
        }
        Ok(EditReport { vertices_before: n, vertices_after: m })
    }

    /// Writes the document at `path`: `.glb` (binary) or else `.gltf` (JSON),
    /// atomically, with external buffers and images copied beside it when
    /// `path` is in another folder. See the README's "glTF output" for where
    /// the added data goes. Refuses to overwrite a different existing file
    /// of the same name as an external file being copied.
    pub fn write(&self, path: &Path) -> Result<(), MeshError> {
        let files = self.files(path)?;
        // All or nothing: every temporary first, then the renames (main file last).
        let mut temps = Vec::new();
        for (dest, data) in &files {
            match write_temp(dest, data) {
                Ok(t) => temps.push((t, dest.clone())),
                Err(e) => {
                    temps.iter().for_each(|(t, _)| drop(std::fs::remove_file(t)));
                    return Err(e);
                }
            }
        }
        for (k, (t, dest)) in temps.iter().enumerate() {
            if let Err(source) = std::fs::rename(t, dest) {
                temps[k..].iter().for_each(|(t, _)| drop(std::fs::remove_file(t)));
                return Err(MeshError::Io { file: dest.display().to_string(), action: "cannot write", source });
            }
        }
        Ok(())
    }

    /// The files [`GltfDoc::write`] would write for `path`, each with its
    /// bytes, the document itself last: the external buffers and images to
    /// copy beside it (those already there with the same bytes left out)
    /// and the `.glb` or `.gltf`. For a caller that stages its own outputs.
    pub fn files(&self, path: &Path) -> Result<Vec<(PathBuf, Vec<u8>)>, MeshError> {
        let out = path.display().to_string();
        let glb = path.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("glb"));
        let out_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let mut json = self.json.clone();
        let bin_index = self.sources.iter().position(|s| *s == BufferSource::Bin);
        let has_added = !self.added.is_empty();
        let mut files: Vec<(PathBuf, Vec<u8>)> = Vec::new();
        let rebase = |json: &mut Value, buffer: usize, base: usize| {
            for &v in &self.added_views {
                let view = &mut json["bufferViews"][v];
                let off = view["byteOffset"].as_u64().unwrap_or(0) as usize;
                view["buffer"] = json!(buffer);
                view["byteOffset"] = json!(off + base);
            }
        };
        let extended = |b: usize| {
            let mut data = self.buffers[b].to_vec();
            if has_added {
                align4(&mut data);
                let base = data.len();
                data.extend_from_slice(&self.added);
                (data, base)
            } else {
                (data, 0)
            }
        };
        let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
        let external_names: Vec<String> = json["buffers"]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(|b| b["uri"].as_str().map(crate::uri::percent_decode))
            .chain(self.images.iter().map(|(u, _)| crate::uri::percent_decode(u)))
            .collect();
        let bin_name = ["", ".texspace", ".texspace2"]
            .iter()
            .map(|x| format!("{stem}{x}.bin"))
            .find(|n| !external_names.contains(n))
            .unwrap_or_else(|| format!("{stem}.texspace-{}.bin", std::process::id()));
        let mut bin_chunk = None;
        let mut embedded0 = false;
        match (glb, bin_index) {
            (true, Some(b)) => {
                let (data, base) = extended(b);
                if has_added {
                    json["buffers"][b]["byteLength"] = json!(data.len());
                    rebase(&mut json, b, base);
                }
                bin_chunk = Some(data);
            }
            (true, None) if !self.buffers.is_empty() => {
                // Buffer 0 (a data URI or a file) becomes the BIN chunk: a GLB is self-contained.
                let (data, base) = extended(0);
                if let Some(o) = json["buffers"][0].as_object_mut() {
                    o.remove("uri");
                }
                if has_added {
                    json["buffers"][0]["byteLength"] = json!(data.len());
                    rebase(&mut json, 0, base);
                }
                bin_chunk = Some(data);
                embedded0 = true;
            }
            (true, None) => {
                if has_added {
                    for v in json["bufferViews"].as_array_mut().into_iter().flatten() {
                        let b = v["buffer"].as_u64().unwrap_or(0);
                        v["buffer"] = json!(b + 1);
                    }
                    let bufs = json.as_object_mut().expect("object").entry("buffers").or_insert(json!([]));
                    bufs.as_array_mut().expect("buffers array").insert(0, json!({ "byteLength": self.added.len() }));
                    rebase(&mut json, 0, 0);
                    bin_chunk = Some(self.added.clone());
                }
            }
            (false, Some(b)) => {
                let (data, base) = extended(b);
                json["buffers"][b]["uri"] = json!(bin_name);
                if has_added {
                    json["buffers"][b]["byteLength"] = json!(data.len());
                    rebase(&mut json, b, base);
                }
                files.push((out_dir.join(&bin_name), data));
            }
            (false, None) => {
                if has_added {
                    let inline = self.sources.iter().all(|s| *s == BufferSource::DataUri);
                    let uri = if inline {
                        format!("data:application/octet-stream;base64,{}", base64::engine::general_purpose::STANDARD.encode(&self.added))
                    } else {
                        files.push((out_dir.join(&bin_name), self.added.clone()));
                        bin_name.clone()
                    };
                    let bufs = json.as_object_mut().expect("object").entry("buffers").or_insert(json!([]));
                    let bufs = bufs.as_array_mut().expect("buffers array");
                    bufs.push(json!({ "byteLength": self.added.len(), "uri": uri }));
                    let b = bufs.len() - 1;
                    rebase(&mut json, b, 0);
                }
            }
        }
        // External files the document names, copied beside the output.
        let mut copies: Vec<(PathBuf, &Path)> = Vec::new();
        for (i, s) in self.sources.iter().enumerate().skip(usize::from(embedded0)) {
            if let (BufferSource::External(src), Some(uri)) = (s, self.json["buffers"][i]["uri"].as_str()) {
                copies.push((out_dir.join(crate::uri::percent_decode(uri)), src));
            }
        }
        for (uri, src) in &self.images {
            copies.push((out_dir.join(crate::uri::percent_decode(uri)), src));
        }
        for (dest, src) in copies {
            if std::fs::canonicalize(&dest).ok().as_deref() == Some(src) {
                continue;
            }
            let data = std::fs::read(src).map_err(|source| MeshError::Io { file: src.display().to_string(), action: "cannot read", source })?;
            if let Ok(existing) = std::fs::read(&dest) {
                if existing == data {
                    continue;
                }
                return Err(MeshError::Unsupported {
                    file: out.clone(),
                    reason: format!("{} exists and differs from {}, which the document names; not overwritten", dest.display(), src.display()),
                });
            }
            if let Some(d) = dest.parent() {
                std::fs::create_dir_all(d).map_err(|source| MeshError::Io { file: d.display().to_string(), action: "cannot create folder", source })?;
            }
            files.push((dest, data));
        }
        let main = if glb {
            let js = serde_json::to_vec(&json).expect("JSON values always serialise");
            let g = gltf::binary::Glb {
                header: gltf::binary::Header { magic: *b"glTF", version: 2, length: 0 },
                json: js.into(),
                bin: bin_chunk.map(Into::into),
            };
            g.to_vec().map_err(|e| MeshError::Unsupported { file: out.clone(), reason: format!("cannot build the GLB: {e}") })?
        } else {
            let mut v = serde_json::to_vec_pretty(&json).expect("JSON values always serialise");
            v.push(b'\n');
            v
        };
        files.push((path.to_path_buf(), main));
        Ok(files)
    }
}
