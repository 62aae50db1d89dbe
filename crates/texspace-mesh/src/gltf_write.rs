//! glTF 2.0 writer (`.glb`, or `.gltf` with the buffer embedded as a data URI).

use std::collections::HashSet;
use std::path::Path;

use base64::Engine as _;
use serde_json::{json, Value};

use crate::error::{Location, MeshError};
use crate::mesh::Mesh;
use crate::mtl::ObjMaterial;

/// Values of one custom per-vertex attribute (one entry per vertex).
#[derive(Debug, Clone, PartialEq)]
pub enum AttributeValues {
    /// One float per vertex (glTF `SCALAR`).
    Scalar(Vec<f32>),
    /// Two floats per vertex (glTF `VEC2`).
    Vec2(Vec<[f32; 2]>),
    /// Three floats per vertex (glTF `VEC3`).
    Vec3(Vec<[f32; 3]>),
    /// Four floats per vertex (glTF `VEC4`).
    Vec4(Vec<[f32; 4]>),
}

impl AttributeValues {
    pub(crate) fn len(&self) -> usize {
        match self {
            AttributeValues::Scalar(v) => v.len(),
            AttributeValues::Vec2(v) => v.len(),
            AttributeValues::Vec3(v) => v.len(),
            AttributeValues::Vec4(v) => v.len(),
        }
    }
    fn type_name(&self) -> &'static str {
        match self {
            AttributeValues::Scalar(_) => "SCALAR",
            AttributeValues::Vec2(_) => "VEC2",
            AttributeValues::Vec3(_) => "VEC3",
            AttributeValues::Vec4(_) => "VEC4",
        }
    }
    /// Components per value (1 to 4).
    pub(crate) fn components(&self) -> usize {
        match self {
            AttributeValues::Scalar(_) => 1,
            AttributeValues::Vec2(_) => 2,
            AttributeValues::Vec3(_) => 3,
            AttributeValues::Vec4(_) => 4,
        }
    }
    /// Value `i`'s components.
    #[inline]
    pub(crate) fn value(&self, i: usize) -> &[f32] {
        match self {
            AttributeValues::Scalar(v) => std::slice::from_ref(&v[i]),
            AttributeValues::Vec2(v) => &v[i],
            AttributeValues::Vec3(v) => &v[i],
            AttributeValues::Vec4(v) => &v[i],
        }
    }
    /// Every component of every value, in order.
    pub(crate) fn all(&self) -> &[f32] {
        match self {
            AttributeValues::Scalar(v) => v,
            AttributeValues::Vec2(v) => v.as_flattened(),
            AttributeValues::Vec3(v) => v.as_flattened(),
            AttributeValues::Vec4(v) => v.as_flattened(),
        }
    }
    pub(crate) fn flat(&self) -> Vec<f32> {
        match self {
            AttributeValues::Scalar(v) => v.clone(),
            AttributeValues::Vec2(v) => v.iter().flatten().copied().collect(),
            AttributeValues::Vec3(v) => v.iter().flatten().copied().collect(),
            AttributeValues::Vec4(v) => v.iter().flatten().copied().collect(),
        }
    }
}

/// A named application-specific per-vertex attribute.
#[derive(Debug, Clone, PartialEq)]
pub struct CustomAttribute {
    /// glTF attribute semantic; must start with an underscore (e.g. `_TEXSPACE_DPDS`).
    pub name: String,
    /// One value per vertex of the mesh, all finite.
    pub values: AttributeValues,
}

/// Per-vertex data written beside the mesh's own attributes.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ExtraAttributes {
    /// TANGENT (xyz, w = ±1) per vertex; when `None`, [`Mesh::tangents`] is
    /// written if present, else no TANGENT.
    pub tangents: Option<Vec<[f32; 4]>>,
    /// Custom attributes, written in this order as `FLOAT` accessors.
    pub custom: Vec<CustomAttribute>,
}

/// Writes `mesh` as a binary glTF (`.glb`) file at `path`, atomically (a
/// temporary file in the same directory, then a rename).
///
/// Writes POSITION (with min/max), NORMAL, TEXCOORD_0 (as stored in the mesh;
/// glTF expects V down, so call [`Mesh::flip_v`] first on a mesh read from
/// OBJ or PLY without `flip_v`), TANGENT and the custom attributes, all
/// `FLOAT`, one tightly packed buffer view each, and `UNSIGNED_INT` indices.
/// Each [`Mesh::primitives`] entry becomes a glTF primitive (sharing the
/// vertex accessors), grouped into glTF meshes by [`crate::Primitive::mesh`],
/// one node per glTF mesh, no transform and no material.
///
/// NORMAL: the mesh's normals, renormalised where they are not unit length;
/// when the mesh has none (or for zero-length ones) area-weighted normals
/// ([`Mesh::area_weighted_normals`]). TANGENT xyz is renormalised where not
/// unit, w replaced by its sign; a zero, non-finite or w = 0 tangent is an
/// error. Errors: an invalid mesh ([`Mesh::validate`]), an empty mesh, a
/// custom attribute whose name does not start with `_`, is repeated, has the
/// wrong length or a non-finite value; and I/O errors.
pub fn write_glb(path: &Path, mesh: &Mesh, extra: &ExtraAttributes) -> Result<(), MeshError> {
    let file = path.display().to_string();
    let bytes = build(mesh, extra, &file)?.into_glb();
    write_atomic(path, &bytes)
}

/// Writes `mesh` as a JSON glTF (`.gltf`) file at `path` with its buffer
/// embedded as a base64 data URI, atomically; otherwise as [`write_glb`].
pub fn write_gltf_embedded(
    path: &Path,
    mesh: &Mesh,
    extra: &ExtraAttributes,
) -> Result<(), MeshError> {
    let file = path.display().to_string();
    let bytes = build(mesh, extra, &file)?.into_embedded_gltf();
    write_atomic(path, &bytes)
}

/// Writes `mesh` as [`write_glb`] (`path` ending in `.glb`) or
/// [`write_gltf_embedded`] (otherwise) would, with `material` (an OBJ's, see
/// [`crate::read_obj_material`]) as the glTF material of every primitive:
/// `Kd` as baseColorFactor, `map_Kd` as baseColorTexture, the normal map as
/// normalTexture, metallicFactor 0; the images (PNG or JPEG) embedded.
pub fn write_gltf_with_material(
    path: &Path,
    mesh: &Mesh,
    extra: &ExtraAttributes,
    material: Option<&ObjMaterial>,
) -> Result<(), MeshError> {
    let bytes = gltf_bytes_with_material(path, mesh, extra, material)?;
    write_atomic(path, &bytes)
}

/// The bytes [`write_gltf_with_material`] would write at `path` (`.glb` by
/// its extension, else `.gltf` with the buffer embedded).
pub fn gltf_bytes_with_material(
    path: &Path,
    mesh: &Mesh,
    extra: &ExtraAttributes,
    material: Option<&ObjMaterial>,
) -> Result<Vec<u8>, MeshError> {
    let file = path.display().to_string();
    let mut built = build(mesh, extra, &file)?;
    if let Some(m) = material {
        add_material(&mut built, m, &file)?;
    }
    let glb = path.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("glb"));
    Ok(if glb { built.into_glb() } else { built.into_embedded_gltf() })
}

/// Adds an OBJ material (images embedded as bufferViews) used by every primitive.
fn add_material(b: &mut Built, m: &ObjMaterial, file: &str) -> Result<(), MeshError> {
    let mut images = Vec::new();
    let mut textures = Vec::new();
    let mut texture = |b: &mut Built, path: &Path| -> Result<usize, MeshError> {
        let bytes = std::fs::read(path).map_err(|source| MeshError::Io { file: path.display().to_string(), action: "cannot read", source })?;
        let mime = crate::mtl::image_mime(&bytes).ok_or_else(|| MeshError::Unsupported {
            file: file.into(),
            reason: format!("{}: not a PNG or JPEG image (glTF core takes only those)", path.display()),
        })?;
        while b.bin.len() % 4 != 0 {
            b.bin.push(0);
        }
        let views = b.json["bufferViews"].as_array_mut().expect("built with bufferViews");
        views.push(json!({ "buffer": 0, "byteOffset": b.bin.len(), "byteLength": bytes.len() }));
        let view = views.len() - 1;
        b.bin.extend_from_slice(&bytes);
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        images.push(json!({ "bufferView": view, "mimeType": mime, "name": name }));
        textures.push(json!({ "source": images.len() - 1, "sampler": 0 }));
        Ok(textures.len() - 1)
    };
    let mut pbr = json!({ "metallicFactor": 0.0 });
    if let Some(kd) = m.diffuse {
        pbr["baseColorFactor"] = json!([kd[0], kd[1], kd[2], 1.0]);
    }
    if let Some(p) = &m.diffuse_map {
        pbr["baseColorTexture"] = json!({ "index": texture(b, p)? });
    }
    let mut mat = json!({ "name": m.name, "pbrMetallicRoughness": pbr });
    if let Some(p) = &m.normal_map {
        mat["normalTexture"] = json!({ "index": texture(b, p)? });
    }
    b.json["materials"] = json!([mat]);
    if !textures.is_empty() {
        b.json["textures"] = json!(textures);
        b.json["images"] = json!(images);
        b.json["samplers"] = json!([{ "wrapS": 10497, "wrapT": 10497 }]);
    }
    for mesh in b.json["meshes"].as_array_mut().into_iter().flatten() {
        for p in mesh["primitives"].as_array_mut().into_iter().flatten() {
            p["material"] = json!(0);
        }
    }
    Ok(())
}

/// The bytes [`write_glb`] would write (for tests and in-memory use).
pub fn glb_bytes(mesh: &Mesh, extra: &ExtraAttributes) -> Result<Vec<u8>, MeshError> {
    Ok(build(mesh, extra, "<memory>")?.into_glb())
}

/// The bytes [`write_gltf_embedded`] would write.
pub fn gltf_embedded_bytes(mesh: &Mesh, extra: &ExtraAttributes) -> Result<Vec<u8>, MeshError> {
    Ok(build(mesh, extra, "<memory>")?.into_embedded_gltf())
}

struct Built {
    json: Value,
    bin: Vec<u8>,
}

impl Built {
    fn into_glb(mut self) -> Vec<u8> {
        self.json["buffers"] = json!([{ "byteLength": self.bin.len() }]);
        let mut js = serde_json::to_vec(&self.json).expect("JSON values always serialise");
        while js.len() % 4 != 0 {
            js.push(b' ');
        }
        while self.bin.len() % 4 != 0 {
            self.bin.push(0);
        }
        let total = 12 + 8 + js.len() + 8 + self.bin.len();
        let mut out = Vec::with_capacity(total);
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(js.len() as u32).to_le_bytes());
        out.extend_from_slice(&0x4E4F_534Au32.to_le_bytes()); // "JSON"
        out.extend_from_slice(&js);
        out.extend_from_slice(&(self.bin.len() as u32).to_le_bytes());
        out.extend_from_slice(&0x004E_4942u32.to_le_bytes()); // "BIN\0"
        out.extend_from_slice(&self.bin);
        out
    }

    fn into_embedded_gltf(mut self) -> Vec<u8> {
        let uri = format!(
            "data:application/octet-stream;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(&self.bin)
        );
        self.json["buffers"] = json!([{ "byteLength": self.bin.len(), "uri": uri }]);
        serde_json::to_vec_pretty(&self.json).expect("JSON values always serialise")
    }
}

const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const FLOAT: u32 = 5126;
const UNSIGNED_INT: u32 = 5125;

fn build(mesh: &Mesh, extra: &ExtraAttributes, file: &str) -> Result<Built, MeshError> {
    mesh.validate(file)?;
    let n = mesh.vertex_count();
    let invalid = |location, message: String| MeshError::InvalidMesh {
        file: file.to_string(),
        location,
        message,
    };
    if n == 0 || mesh.indices.is_empty() {
        return Err(invalid(
            Location::File,
            "empty mesh (glTF accessors need at least one element)".into(),
        ));
    }
    if n >= u32::MAX as usize {
        return Err(invalid(Location::File, "too many vertices".into()));
    }

    // NORMAL
    let mut fallback: Option<Vec<[f32; 3]>> = None;
    let normals: Vec<[f32; 3]> = match &mesh.normals {
        None => mesh.area_weighted_normals(),
        Some(given) => {
            let mut out = Vec::with_capacity(n);
            for (i, &v) in given.iter().enumerate() {
                match unitise(v) {
                    Some(u) => out.push(u),
                    None => {
                        let f = fallback.get_or_insert_with(|| mesh.area_weighted_normals());
                        out.push(f[i]);
                    }
                }
            }
            out
        }
    };

    // TANGENT
    let tangents_in = extra.tangents.as_ref().or(mesh.tangents.as_ref());
    let tangents: Option<Vec<[f32; 4]>> = match tangents_in {
        None => None,
        Some(t) => {
            if t.len() != n {
                return Err(invalid(
                    Location::File,
                    format!("{} tangents for {n} vertices", t.len()),
                ));
            }
            let mut out = Vec::with_capacity(n);
            for (i, v) in t.iter().enumerate() {
                let xyz = unitise([v[0], v[1], v[2]]).ok_or_else(|| {
                    invalid(
                        Location::Vertex(i),
                        format!("tangent {v:?} has no direction"),
                    )
                })?;
                let w = if v[3] > 0.0 {
                    1.0
                } else if v[3] < 0.0 {
                    -1.0
                } else {
                    return Err(invalid(
                        Location::Vertex(i),
                        format!("tangent w is {} (must be ±1)", v[3]),
                    ));
                };
                out.push([xyz[0], xyz[1], xyz[2], w]);
            }
            Some(out)
        }
    };

    // Custom attributes
    let mut seen = HashSet::new();
    for a in &extra.custom {
        if !a.name.starts_with('_') || a.name.len() < 2 {
            return Err(invalid(
                Location::File,
                format!("custom attribute '{}' must start with '_' (glTF application-specific semantic)", a.name),
            ));
        }
        if !seen.insert(a.name.as_str()) {
            return Err(invalid(
                Location::File,
                format!("custom attribute '{}' given twice", a.name),
            ));
        }
        if a.values.len() != n {
            return Err(invalid(
                Location::File,
                format!(
                    "custom attribute '{}' has {} values for {n} vertices",
                    a.name,
                    a.values.len()
                ),
            ));
        }
        let ncomp = a.values.flat().len() / n;
        if let Some(k) = a.values.flat().iter().position(|x| !x.is_finite()) {
            return Err(MeshError::NonFinite {
                file: file.into(),
                location: Location::Vertex(k / ncomp),
                what: "custom attribute value",
            });
        }
    }

    let mut bin: Vec<u8> = Vec::new();
    let mut views: Vec<Value> = Vec::new();
    let mut accessors: Vec<Value> = Vec::new();
    let mut push_view = |bin: &mut Vec<u8>, data: &[u8], target: u32| -> usize {
        while bin.len() % 4 != 0 {
            bin.push(0);
        }
        views.push(json!({ "buffer": 0, "byteOffset": bin.len(), "byteLength": data.len(), "target": target }));
        bin.extend_from_slice(data);
        views.len() - 1
    };
    let f32_bytes = |v: &[f32]| -> Vec<u8> { v.iter().flat_map(|x| x.to_le_bytes()).collect() };
    let mut attributes = serde_json::Map::new();
    let mut add_attr = |bin: &mut Vec<u8>,
                        accessors: &mut Vec<Value>,
                        name: &str,
                        ty: &str,
                        flat: &[f32],
                        minmax: Option<(Vec<f32>, Vec<f32>)>| {
        let view = push_view(bin, &f32_bytes(flat), ARRAY_BUFFER);
        let mut acc = json!({ "bufferView": view, "componentType": FLOAT, "count": n, "type": ty });
        if let Some((mn, mx)) = minmax {
            acc["min"] = json!(mn.iter().map(|&x| x as f64).collect::<Vec<_>>());
            acc["max"] = json!(mx.iter().map(|&x| x as f64).collect::<Vec<_>>());
        }
        accessors.push(acc);
        attributes.insert(name.to_string(), json!(accessors.len() - 1));
    };

    let flat_pos: Vec<f32> = mesh.positions.iter().flatten().copied().collect();
    let mut mn = mesh.positions[0].to_vec();
    let mut mx = mn.clone();
    for p in &mesh.positions {
        for k in 0..3 {
            mn[k] = mn[k].min(p[k]);
            mx[k] = mx[k].max(p[k]);
        }
    }
    add_attr(
        &mut bin,
        &mut accessors,
        "POSITION",
        "VEC3",
        &flat_pos,
        Some((mn, mx)),
    );
    let flat_n: Vec<f32> = normals.iter().flatten().copied().collect();
    add_attr(&mut bin, &mut accessors, "NORMAL", "VEC3", &flat_n, None);
    let flat_uv: Vec<f32> = mesh.uvs.iter().flatten().copied().collect();
    add_attr(
        &mut bin,
        &mut accessors,
        "TEXCOORD_0",
        "VEC2",
        &flat_uv,
        None,
    );
    if let Some(t) = &tangents {
        let flat_t: Vec<f32> = t.iter().flatten().copied().collect();
        add_attr(&mut bin, &mut accessors, "TANGENT", "VEC4", &flat_t, None);
    }
    for a in &extra.custom {
        add_attr(
            &mut bin,
            &mut accessors,
            &a.name,
            a.values.type_name(),
            &a.values.flat(),
            None,
        );
    }

    // Indices: one view, one accessor per primitive.
    let flat_idx: Vec<u8> = mesh
        .indices
        .iter()
        .flatten()
        .flat_map(|i| i.to_le_bytes())
        .collect();
    let index_view = push_view(&mut bin, &flat_idx, ELEMENT_ARRAY_BUFFER);
    let ranges: Vec<(u32, std::ops::Range<u32>)> = if mesh.primitives.is_empty() {
        vec![(0, 0..mesh.indices.len() as u32)]
    } else {
        mesh.primitives
            .iter()
            .map(|p| (p.mesh, p.triangles.clone()))
            .collect()
    };
    let mut gmeshes: Vec<(u32, Vec<Value>)> = Vec::new();
    for (m, r) in ranges {
        if r.is_empty() {
            continue;
        }
        let mut iacc = json!({
            "bufferView": index_view,
            "componentType": UNSIGNED_INT,
            "count": (r.end - r.start) as usize * 3,
            "type": "SCALAR",
        });
        if r.start > 0 {
            iacc["byteOffset"] = json!(r.start as usize * 12);
        }
        accessors.push(iacc);
        let prim = json!({ "attributes": Value::Object(attributes.clone()), "indices": accessors.len() - 1, "mode": 4 });
        match gmeshes.iter_mut().find(|(k, _)| *k == m) {
            Some((_, prims)) => prims.push(prim),
            None => gmeshes.push((m, vec![prim])),
        }
    }
    let meshes_json: Vec<Value> = gmeshes
        .into_iter()
        .map(|(_, prims)| json!({ "primitives": prims }))
        .collect();
    let nodes: Vec<Value> = (0..meshes_json.len())
        .map(|i| json!({ "mesh": i }))
        .collect();
    let json = json!({
        "asset": { "version": "2.0", "generator": concat!("texspace-mesh ", env!("CARGO_PKG_VERSION")) },
        "scene": 0,
        "scenes": [{ "nodes": (0..nodes.len()).collect::<Vec<_>>() }],
        "nodes": nodes,
        "meshes": meshes_json,
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [],
    });
    Ok(Built { json, bin })
}

/// Unit-length version of `v`: unchanged when already unit to 1e-6, renormalised
/// otherwise; `None` when it has no direction or is not finite.
fn unitise(v: [f32; 3]) -> Option<[f32; 3]> {
    let d = v.map(f64::from);
    let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    if !(len > 1e-30 && len.is_finite()) {
        return None;
    }
    if (len - 1.0).abs() <= 1e-6 {
        return Some(v);
    }
    Some(d.map(|c| (c / len) as f32))
}

/// Writes `bytes` to a new temporary file beside `path` (same directory, so a
/// rename onto `path` is atomic) and returns the temporary's path.
pub(crate) fn write_temp(path: &Path, bytes: &[u8]) -> Result<std::path::PathBuf, MeshError> {
    use std::io::Write;
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let file = path.display().to_string();
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let name = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = dir.join(format!(
        ".{name}.tmp-{}-{}",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    let io = |action, source| MeshError::Io {
        file: file.clone(),
        action,
        source,
    };
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        Ok(())
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(io("cannot write", e));
    }
    Ok(tmp)
}

/// Writes `bytes` to `path` via a temporary file in the same directory and a rename.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), MeshError> {
    let tmp = write_temp(path, bytes)?;
    std::fs::rename(&tmp, path).map_err(|source| {
        let _ = std::fs::remove_file(&tmp);
        MeshError::Io { file: path.display().to_string(), action: "cannot write", source }
    })
}
