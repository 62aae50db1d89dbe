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

use gltf::accessor::Dimensions;
use serde_json::{json, Value};
use rayon::prelude::*;

use crate::error::{Location, MeshError};
use crate::gltf_doc::{GltfDoc, PrimitiveGeometry};
use crate::gltf_accessor::{component_size, view_bytes};
use crate::gltf_write::AttributeValues;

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

/// An accessor's stored elements (see `GltfDoc::element_bytes`): where
/// they lie in the buffer (borrowed, not copied), and the sparse
/// substitutions.
struct Elements<'b> {
    /// The bytes from the first element on and the stride (`None`: no
    /// bufferView, all zeros).
    base: Option<(&'b [u8], usize)>,
    count: usize,
    esize: usize,
    sparse: Option<Vec<(usize, Vec<u8>)>>,
}

impl Elements<'_> {
    /// Elements `source[0], source[1], ...` packed at `stride` (≥ esize, zero padding).
    fn gather(&self, source: &[u32], stride: usize) -> Vec<u8> {
        let mut data = vec![0u8; source.len() * stride];
        if let Some((bytes, from)) = self.base {
            // The common element sizes as constants: a move, not a call.
            let d = &mut data;
            match self.esize {
                4 => gather_sized(d, bytes, from, stride, source, 4),
                8 => gather_sized(d, bytes, from, stride, source, 8),
                12 => gather_sized(d, bytes, from, stride, source, 12),
                16 => gather_sized(d, bytes, from, stride, source, 16),
                e => gather_sized(d, bytes, from, stride, source, e),
            }
        }
        data
    }
}

/// [`Elements::gather`] for elements of `esize` bytes (inlined, so that a
/// literal size makes each copy a move), in parallel over blocks of
/// elements.
#[inline(always)]
fn gather_sized(data: &mut [u8], bytes: &[u8], from: usize, stride: usize, source: &[u32], esize: usize) {
    data.par_chunks_mut(stride * ELEMENTS_PER_TASK).zip(source.par_chunks(ELEMENTS_PER_TASK)).for_each(|(data, source)| {
        for (d, &s) in data.chunks_exact_mut(stride).zip(source) {
            let o = s as usize * from;
            d[..esize].copy_from_slice(&bytes[o..o + esize]);
        }
    });
}

/// Elements (vertices, indices, values) per parallel task of the edit's
/// bulk copies.
const ELEMENTS_PER_TASK: usize = 1 << 15;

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

/// Per-corner values of one attribute: `values[index[t][k]]` at corner `k`
/// of triangle `t` (or `values[3t + k]` without an index), so per-vertex
/// results of a re-indexed mesh need no per-corner copy.
#[derive(Clone, Copy)]
pub(crate) struct CornerValues<'a> {
    pub values: &'a AttributeValues,
    pub index: Option<&'a [[u32; 3]]>,
}

impl CornerValues<'_> {
    #[inline]
    fn at(&self, c: usize) -> &[f32] {
        let i = match self.index {
            Some(ix) => ix[c / 3][c % 3] as usize,
            None => c,
        };
        self.values.value(i)
    }
}

const NONE: u32 = u32::MAX;

/// Bit-equal, with `-0.0` equal to `+0.0` (values are finite).
#[inline]
fn same(a: &[f32], b: &[f32]) -> bool {
    a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits() || (*x == 0.0 && *y == 0.0))
}

/// Splits the vertices of `triangles` (over `n` vertices) so that all corners
/// sharing an output vertex have bit-equal values (`-0.0` = `+0.0`) in every
/// attribute of `attrs`. A vertex keeps its index for the first value met;
/// others get new indices from `n` on, in order of first use.
///
/// Each output vertex remembers the first corner that made it, and the
/// copies of one input vertex form a chain, so a corner is compared only
/// with the copies of its own vertex: no hashing, no per-corner allocation.
pub(crate) fn split_vertices(n: usize, triangles: &[[u32; 3]], attrs: &[CornerValues]) -> Split {
    // Room for a few percent of split vertices, so that the common case
    // never doubles these arrays (a doubled one briefly needs three times
    // its memory while it moves).
    let room = n + n / 16 + 64;
    let mut source: Vec<u32> = Vec::with_capacity(room);
    source.extend(0..n as u32);
    let mut corner_of: Vec<Option<usize>> = Vec::with_capacity(room);
    corner_of.resize(n, None);
    // Output vertex -> the next copy of the same input vertex.
    let mut next: Vec<u32> = Vec::with_capacity(room);
    next.resize(n, NONE);
    // Values given through one index for every attribute: corners naming
    // the same value are equal without comparing it (`named[o]`: the value
    // the corner that made output vertex `o` names).
    let shared_index = attrs.first().and_then(|a| a.index).filter(|ix| attrs.iter().all(|a| a.index.is_some_and(|j| core::ptr::eq(j, *ix))));
    let mut named: Vec<u32> = Vec::new();
    if shared_index.is_some() {
        named.reserve_exact(room);
        named.resize(n, NONE);
    }
    let equal = |c: usize, d: usize| attrs.iter().all(|a| same(a.at(c), a.at(d)));
    let mut tris = Vec::with_capacity(triangles.len());
    for (t, tri) in triangles.iter().enumerate() {
        let mut out = [0u32; 3];
        for k in 0..3 {
            let c = 3 * t + k;
            let v = tri[k];
            let x = shared_index.map_or(NONE, |ix| ix[t][k]);
            let mut id = v;
            out[k] = loop {
                match corner_of[id as usize] {
                    None => {
                        corner_of[id as usize] = Some(c);
                        if let Some(m) = named.get_mut(id as usize) {
                            *m = x;
                        }
                        break id;
                    }
                    Some(_) if x != NONE && named[id as usize] == x => break id,
                    Some(d) if equal(c, d) => break id,
                    Some(_) if next[id as usize] != NONE => id = next[id as usize],
                    Some(_) => {
                        let new = source.len() as u32;
                        source.push(v);
                        corner_of.push(Some(c));
                        if shared_index.is_some() {
                            named.push(x);
                        }
                        next.push(NONE);
                        next[id as usize] = new;
                        break new;
                    }
                }
            };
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
        let values = AttributeValues::Vec4(corners.to_vec());
        let sp = split_vertices(self.positions.len(), &self.indices, &[CornerValues { values: &values, index: None }]);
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
    fn push_view(&mut self, data: Vec<u8>, stride: Option<usize>, target: u32) -> usize {
        let v = self.push_view_untargeted(data);
        if let Some(s) = stride {
            self.json["bufferViews"][v]["byteStride"] = json!(s);
        }
        self.json["bufferViews"][v]["target"] = json!(target);
        v
    }

    /// Appends a bufferView without `target` (sparse parts, images); the
    /// bytes are kept as a piece of their own (see `GltfDoc::added`).
    fn push_view_untargeted(&mut self, data: Vec<u8>) -> usize {
        let pad = (4 - self.added_len % 4) % 4;
        if pad > 0 {
            self.added.push(vec![0; pad]);
        }
        let offset = self.added_len + pad;
        let v = json!({ "buffer": 0, "byteOffset": offset, "byteLength": data.len() });
        self.added_len = offset + data.len();
        self.added.push(data);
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
    fn element_bytes(&self, index: usize, loc: Location) -> Result<Elements<'_>, MeshError> {
        let file = self.file.as_str();
        let bad = |m: &str| MeshError::malformed(file, loc.clone(), m.to_string());
        let acc = self.doc.accessors().nth(index).ok_or_else(|| bad("no such accessor"))?;
        if matches!(acc.dimensions(), Dimensions::Mat2 | Dimensions::Mat3 | Dimensions::Mat4) {
            return Err(MeshError::Unsupported { file: file.into(), reason: format!("{loc}: matrix vertex attribute") });
        }
        let esize = component_size(acc.data_type()) * acc.dimensions().multiplicity();
        let count = acc.count();
        let total = count.checked_mul(esize).ok_or_else(|| bad("accessor size overflows"))?;
        let _ = total;
        let mut sparse = None;
        let base = match acc.view() {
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
                Some((&data[acc.offset().min(data.len())..], stride))
            }
            None => {
                if count > (1 << 20) {
                    return Err(bad("accessor without bufferView is implausibly large"));
                }
                None
            }
        };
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
        Ok(Elements { base, count, esize, sparse })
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
        self.set_attributes(mesh, primitive, geom, None, attrs)
    }

    /// As [`GltfDoc::set_corner_attributes`], with the corner values given
    /// through an index: corner `k` of triangle `t` takes value
    /// `corners[t][k]` of each attribute (for per-vertex results over a
    /// re-indexed copy of the primitive, such as texspace's per-vertex
    /// frames, without expanding them to one value per corner). The result
    /// is the same as [`GltfDoc::set_corner_attributes`] with the values so
    /// expanded.
    pub fn set_indexed_attributes(
        &mut self,
        mesh: usize,
        primitive: usize,
        geom: &PrimitiveGeometry,
        corners: &[[u32; 3]],
        attrs: &[CornerAttribute],
    ) -> Result<EditReport, MeshError> {
        self.set_attributes(mesh, primitive, geom, Some(corners), attrs)
    }

    fn set_attributes(
        &mut self,
        mesh: usize,
        primitive: usize,
        geom: &PrimitiveGeometry,
        index: Option<&[[u32; 3]]>,
        attrs: &[CornerAttribute],
    ) -> Result<EditReport, MeshError> {
        let file = self.file.clone();
        let corners = geom.triangles.len() * 3;
        let n = geom.positions.len();
        let invalid = |message: String| MeshError::InvalidMesh { file: file.clone(), location: Location::Primitive { mesh, primitive, accessor: None }, message };
        // How many values each attribute needs, and the largest index used.
        let needed = match index {
            None => corners,
            Some(ix) => {
                if ix.len() != geom.triangles.len() {
                    return Err(invalid(format!("corner index has {} triangles, the primitive {}", ix.len(), geom.triangles.len())));
                }
                ix.par_chunks(ELEMENTS_PER_TASK).map(|c| c.iter().flatten().map(|&i| i as usize + 1).max().unwrap_or(0)).max().unwrap_or(0)
            }
        };
        let mut sources = Vec::new();
        for a in attrs {
            let bad_len = match index {
                None => a.values.len() != corners,
                Some(_) => a.values.len() < needed,
            };
            if bad_len || a.values.all().par_chunks(4 * ELEMENTS_PER_TASK).any(|c| c.iter().any(|x| !x.is_finite())) {
                return Err(invalid(format!("attribute {} needs {needed} finite corner values, got {}", a.name, a.values.len())));
            }
            sources.push(CornerValues { values: &a.values, index });
        }
        let Split { source, triangles: tris, corner_of } = split_vertices(n, &geom.triangles, &sources);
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
                    if el.count < n {
                        return Err(MeshError::malformed(&doc.file, loc, format!("{name} has fewer elements than POSITION ({n})")));
                    }
                    let old = &doc.json["accessors"][ai as usize];
                    let mut new = json!({ "componentType": old["componentType"], "count": m, "type": old["type"] });
                    for k in ["normalized", "min", "max"] {
                        if let Some(v) = old.get(k) {
                            new[k] = v.clone();
                        }
                    }
                    let stride = esize.div_ceil(4) * 4;
                    let data = el.base.is_some().then(|| el.gather(&source, stride));
                    let entries = el.sparse;
                    if let Some(data) = data {
                        new["bufferView"] = json!(doc.push_view(data, (stride != esize).then_some(stride), ARRAY_BUFFER));
                    }
                    if let Some(entries) = &entries {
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
                        let iview = doc.push_view_untargeted(ix);
                        let vview = doc.push_view_untargeted(vals);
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
            let mut data: Vec<u8> = vec![0; tris.len() * 3 * size];
            let flat = tris.as_flattened();
            data.par_chunks_mut(size * ELEMENTS_PER_TASK).zip(flat.par_chunks(ELEMENTS_PER_TASK)).for_each(|(data, flat)| match size {
                4 => data.chunks_exact_mut(4).zip(flat).for_each(|(d, i)| d.copy_from_slice(&i.to_le_bytes())),
                2 => data.chunks_exact_mut(2).zip(flat).for_each(|(d, &i)| d.copy_from_slice(&(i as u16).to_le_bytes())),
                _ => data.iter_mut().zip(flat).for_each(|(d, &i)| *d = i as u8),
            });
            align4(&mut data);
            let view = self.push_view(data, None, ELEMENT_ARRAY_BUFFER);
            let acc = json!({ "bufferView": view, "componentType": ctype, "count": tris.len() * 3, "type": "SCALAR" });
            let existing = indices.as_ref().and_then(Value::as_u64);
            indices = Some(json!(self.put_accessor(existing, &uses, acc)));
            if mode.is_some() {
                mode = Some(json!(4));
            }
        }
        // The new attributes, one value per output vertex.
        for (a, src) in attrs.iter().zip(&sources) {
            let nc = a.values.components();
            let mut bytes = vec![0u8; m * nc * 4];
            let default_tangent = [1.0f32, 0.0, 0.0, 1.0];
            let tangent = a.name == "TANGENT" && nc == 4;
            bytes.par_chunks_mut(nc * 4 * ELEMENTS_PER_TASK).enumerate().for_each(|(b, block)| {
                for (i, out) in block.chunks_exact_mut(nc * 4).enumerate() {
                    let value: &[f32] = match corner_of.get(b * ELEMENTS_PER_TASK + i).copied().flatten() {
                        Some(c) => src.at(c),
                        None if tangent => &default_tangent,
                        None => continue,
                    };
                    for (o, x) in out.chunks_exact_mut(4).zip(value) {
                        o.copy_from_slice(&x.to_le_bytes());
                    }
                }
            });
            let value_of = |v: usize, c: usize| f32::from_le_bytes(bytes[(v * nc + c) * 4..(v * nc + c) * 4 + 4].try_into().expect("4 bytes"));
            let ty = match nc {
                1 => "SCALAR",
                2 => "VEC2",
                3 => "VEC3",
                _ => "VEC4",
            };
            let existing = attributes.get(&a.name).and_then(Value::as_u64);
            // Replacing an accessor that states its bounds: state the new ones.
            let bounds = existing.is_some_and(|i| self.json["accessors"][i as usize].get("min").is_some()).then(|| {
                let bound = |f: fn(f32, f32) -> f32| (0..nc).map(|c| (0..m).map(|v| value_of(v, c)).reduce(f).unwrap_or(0.0)).collect::<Vec<f32>>();
                (bound(f32::min), bound(f32::max))
            });
            let view = self.push_view(bytes, None, ARRAY_BUFFER);
            let mut acc = json!({ "bufferView": view, "componentType": FLOAT, "count": m, "type": ty });
            if let Some((lo, hi)) = bounds {
                acc["min"] = json!(lo);
                acc["max"] = json!(hi);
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
}
