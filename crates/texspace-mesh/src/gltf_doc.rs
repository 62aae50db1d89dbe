//! A glTF document kept whole, for adding per-vertex attributes losslessly.
//!
//! [`GltfDoc::open`] keeps the JSON document as a `serde_json` value (so every
//! object, extension and `extras` the `gltf` crate does not model survives),
//! the bytes of every buffer, and where each external buffer and image came
//! from. The `gltf` crate validates the same document and reads accessors.
//! [`GltfDoc::set_corner_attributes`] (in `gltf_edit`) adds attributes to a
//! primitive; [`GltfDoc::write`] writes the result as `.glb` or `.gltf`.

use std::ops::{Deref, Range};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use gltf::accessor::Dimensions;
use gltf::mesh::{Mode, Semantic};
use serde_json::Value;

use crate::error::{Location, MeshError};
use crate::gltf_accessor::{read_indices, read_vecs};
use crate::gltf_read::{load_buffers, parse_document};

/// Extensions that store geometry in a way this writer cannot carry.
const GEOMETRY_EXTENSIONS: [&str; 3] = ["KHR_draco_mesh_compression", "EXT_meshopt_compression", "KHR_meshopt_compression"];

/// Where a buffer's bytes came from.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum BufferSource {
    /// The GLB BIN chunk.
    Bin,
    /// A `data:` URI.
    DataUri,
    /// A file beside the glTF (canonical path).
    External(PathBuf),
}

/// A buffer's bytes: a range of the file that was read (a GLB's BIN chunk,
/// not copied out of it) or bytes of its own (data URIs, external files).
#[derive(Clone)]
pub(crate) struct Buffer {
    bytes: Arc<Vec<u8>>,
    range: Range<usize>,
}

impl Buffer {
    fn own(bytes: Vec<u8>) -> Buffer {
        let range = 0..bytes.len();
        Buffer { bytes: Arc::new(bytes), range }
    }
}

impl Deref for Buffer {
    type Target = [u8];
    fn deref(&self) -> &[u8] {
        &self.bytes[self.range.clone()]
    }
}

impl AsRef<[u8]> for Buffer {
    fn as_ref(&self) -> &[u8] {
        self
    }
}

impl std::fmt::Debug for Buffer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Buffer({} bytes)", self.range.len())
    }
}

/// A glTF asset held whole: document, buffers and external files.
#[derive(Debug)]
pub struct GltfDoc {
    /// The file name used in errors and notes.
    pub file: String,
    pub(crate) json: Value,
    pub(crate) doc: gltf::Document,
    pub(crate) buffers: Vec<Buffer>,
    pub(crate) sources: Vec<BufferSource>,
    /// External images: (URI as written, canonical source path).
    pub(crate) images: Vec<(String, PathBuf)>,
    /// Bytes of bufferViews added by edits, written after the existing
    /// data: the pieces in order (4-byte padding as pieces of their own),
    /// kept apart so that nothing is copied into one large array.
    pub(crate) added: Vec<Vec<u8>>,
    /// Their total length (the end of the last view).
    pub(crate) added_len: usize,
    /// Indices of the bufferViews whose byteOffset is relative to `added`.
    pub(crate) added_views: Vec<usize>,
}

/// One primitive of the document, as [`GltfDoc::primitives`] lists it.
#[derive(Debug, Clone, PartialEq)]
pub struct PrimitiveInfo {
    /// Index of the glTF mesh.
    pub mesh: usize,
    /// Index of the primitive in the mesh.
    pub primitive: usize,
    /// TRIANGLES, TRIANGLE_STRIP or TRIANGLE_FAN (others are listed with `triangles == false`).
    pub triangles: bool,
    /// The primitive has NORMAL.
    pub has_normal: bool,
    /// The primitive has TANGENT.
    pub has_tangent: bool,
    /// The texture coordinate set tangents belong to: the material's
    /// `normalTexture.texCoord` (or its `KHR_texture_transform` override), else 0.
    pub uv_set: u32,
    /// The primitive has `TEXCOORD_<uv_set>`.
    pub has_uv_set: bool,
    /// The primitive's material has a normal texture.
    pub normal_texture: bool,
}

/// The geometry of one primitive, in its own vertex numbering.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PrimitiveGeometry {
    /// POSITION per vertex.
    pub positions: Vec<[f32; 3]>,
    /// NORMAL per vertex, when present.
    pub normals: Option<Vec<[f32; 3]>>,
    /// TEXCOORD_n (the set asked for) per vertex, V down as stored.
    pub uvs: Vec<[f32; 2]>,
    /// TANGENT per vertex, when present.
    pub tangents: Option<Vec<[f32; 4]>>,
    /// Triangles (strips and fans converted as glTF defines them), as vertex indices.
    pub triangles: Vec<[u32; 3]>,
}

impl GltfDoc {
    /// Reads a `.glb` or `.gltf` file whole.
    ///
    /// External buffers and images are resolved inside the file's folder only
    /// (see the crate's notes on untrusted files). Refused: documents using
    /// Draco or meshopt compression (named in the error), invalid documents.
    pub fn open(path: &Path) -> Result<GltfDoc, MeshError> {
        let file = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|source| MeshError::Io { file: file.clone(), action: "cannot read", source })?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Self::from_vec(bytes, Some(&dir), &file)
    }

    /// As [`GltfDoc::open`] from the file's bytes; `base_dir` `None` refuses external files.
    pub fn from_bytes(bytes: &[u8], base_dir: Option<&Path>, file: &str) -> Result<GltfDoc, MeshError> {
        Self::from_vec(bytes.to_vec(), base_dir, file)
    }

    /// As [`GltfDoc::from_bytes`], keeping `bytes`: a GLB's BIN chunk is
    /// used where it lies in them, not copied.
    pub fn from_vec(bytes: Vec<u8>, base_dir: Option<&Path>, file: &str) -> Result<GltfDoc, MeshError> {
        // The gltf crate unwraps on some values its validation lets through.
        let bytes = Arc::new(bytes);
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| Self::from_bytes_inner(&bytes, base_dir, file))).unwrap_or_else(|_| {
            Err(MeshError::malformed(file, Location::File, "glTF document rejected (internal panic caught)"))
        })
    }

    fn from_bytes_inner(shared: &Arc<Vec<u8>>, base_dir: Option<&Path>, file: &str) -> Result<GltfDoc, MeshError> {
        let bytes: &[u8] = shared;
        let bad = |m: String| MeshError::malformed(file, Location::File, m);
        let json_bytes: std::borrow::Cow<[u8]> = if bytes.starts_with(b"glTF") {
            gltf::Glb::from_slice(bytes).map_err(|e| bad(format!("not a valid GLB container: {e}")))?.json
        } else {
            bytes.into()
        };
        let json: Value = serde_json::from_slice(&json_bytes).map_err(|e| bad(format!("not valid JSON: {e}")))?;
        for key in ["extensionsUsed", "extensionsRequired"] {
            if let Some(list) = json.get(key).and_then(Value::as_array) {
                for e in list.iter().filter_map(Value::as_str) {
                    if GEOMETRY_EXTENSIONS.contains(&e) {
                        return Err(MeshError::Unsupported {
                            file: file.into(),
                            reason: format!(
                                "{e} (compressed geometry) cannot be carried through: decompress the file first (e.g. `gltf-transform copy`), then add tangents"
                            ),
                        });
                    }
                }
            }
        }
        let (document, bin) = parse_document(bytes, file)?;
        // The BIN chunk stays where it is in the file's bytes; the other
        // buffers (decoded data URIs, external files) are their own.
        let buffers: Vec<Buffer> = load_buffers(&document, bin.clone().map(|r| &bytes[r]), base_dir, file)?
            .into_iter()
            .map(|c| match (c, &bin) {
                (std::borrow::Cow::Borrowed(_), Some(r)) => Buffer { bytes: Arc::clone(shared), range: r.clone() },
                (c, _) => Buffer::own(c.into_owned()),
            })
            .collect();
        let mut sources = Vec::new();
        for b in document.buffers() {
            sources.push(match b.source() {
                gltf::buffer::Source::Bin => BufferSource::Bin,
                gltf::buffer::Source::Uri(u) if u.starts_with("data:") => BufferSource::DataUri,
                gltf::buffer::Source::Uri(u) => {
                    let dir = base_dir.unwrap_or(Path::new("."));
                    BufferSource::External(crate::uri::resolve(dir, u, file, &format!("buffer {}", b.index()))?.0)
                }
            });
        }
        let mut images = Vec::new();
        // From the JSON: the gltf crate's image source unwraps on a bad image.
        for (i, im) in json.get("images").and_then(Value::as_array).into_iter().flatten().enumerate() {
            if let Some(uri) = im.get("uri").and_then(Value::as_str) {
                if uri.starts_with("data:") {
                    continue;
                }
                let what = format!("image {i}");
                let dir = base_dir.ok_or_else(|| MeshError::Unsupported {
                    file: file.into(),
                    reason: format!("{what}: external image '{uri}' but no base directory given"),
                })?;
                images.push((uri.to_string(), crate::uri::resolve(dir, uri, file, &what)?.0));
            }
        }
        Ok(GltfDoc {
            file: file.to_string(),
            json,
            doc: document,
            buffers,
            sources,
            images,
            added: Vec::new(),
            added_len: 0,
            added_views: Vec::new(),
        })
    }

    /// The JSON document (as edited so far).
    pub fn json(&self) -> &Value {
        &self.json
    }

    /// Every primitive of every mesh, in order.
    pub fn primitives(&self) -> Vec<PrimitiveInfo> {
        let mut out = Vec::new();
        for m in self.doc.meshes() {
            for p in m.primitives() {
                let nt = p.material().normal_texture();
                // KHR_texture_transform may name another set for the normal map.
                let over = p.material().index().and_then(|i| {
                    self.json.pointer(&format!("/materials/{i}/normalTexture/extensions/KHR_texture_transform/texCoord"))?.as_u64()
                });
                let uv_set = over.map(|t| t as u32).unwrap_or_else(|| nt.as_ref().map_or(0, |t| t.tex_coord()));
                out.push(PrimitiveInfo {
                    mesh: m.index(),
                    primitive: p.index(),
                    triangles: matches!(p.mode(), Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan),
                    has_normal: p.get(&Semantic::Normals).is_some(),
                    has_tangent: p.get(&Semantic::Tangents).is_some(),
                    uv_set,
                    has_uv_set: p.get(&Semantic::TexCoords(uv_set)).is_some(),
                    normal_texture: nt.is_some(),
                });
            }
        }
        out
    }

    pub(crate) fn primitive(&self, mesh: usize, primitive: usize) -> Result<gltf::Primitive<'_>, MeshError> {
        self.doc.meshes().nth(mesh).and_then(|m| m.primitives().nth(primitive)).ok_or_else(|| {
            MeshError::malformed(&self.file, Location::Primitive { mesh, primitive, accessor: None }, "no such primitive")
        })
    }

    /// Reads the geometry of a primitive: POSITION, NORMAL, TEXCOORD_`uv_set`,
    /// TANGENT and the triangles. Errors name the mesh, primitive and accessor.
    pub fn geometry(&self, mesh: usize, primitive: usize, uv_set: u32) -> Result<PrimitiveGeometry, MeshError> {
        let p = self.primitive(mesh, primitive)?;
        let file = self.file.as_str();
        let loc = |a: Option<usize>| Location::Primitive { mesh, primitive, accessor: a };
        let pos = p
            .get(&Semantic::Positions)
            .ok_or_else(|| MeshError::malformed(file, loc(None), "primitive has no POSITION attribute"))?;
        let n = pos.count();
        let check = |a: &gltf::Accessor, what: &str| {
            if a.count() != n {
                return Err(MeshError::malformed(file, loc(Some(a.index())), format!("{what} has {} elements but POSITION has {n}", a.count())));
            }
            Ok(())
        };
        // Each attribute decoded from the buffer in one pass, no f64 copy.
        macro_rules! attribute {
            ($sem:expr, $n:literal, $dims:expr, $what:literal) => {
                match p.get(&$sem) {
                    None => Ok(None),
                    Some(a) => check(&a, $what).and_then(|()| read_vecs::<$n, _>(&a, $dims, &self.buffers, file, loc(Some(a.index())), $what).map(Some)),
                }
            };
        }
        // The accessors are independent: read side by side (the first error
        // in this order is the one reported, whatever the thread count).
        let triangles = || -> Result<Vec<[u32; 3]>, MeshError> {
            let idx: Vec<u32> = match p.indices() {
                Some(a) => {
                    let raw = read_indices(&a, &self.buffers, file, loc(Some(a.index())))?;
                    if let Some(&bad) = raw.iter().find(|&&i| i as usize >= n) {
                        return Err(MeshError::IndexOutOfRange {
                            file: file.into(),
                            location: loc(Some(a.index())),
                            what: "vertex",
                            index: bad as i64,
                            count: n,
                        });
                    }
                    raw
                }
                None => (0..n as u32).collect(),
            };
            Ok(triangles_of(p.mode(), &idx))
        };
        let ((positions, normals), ((uvs, tangents), triangles)) = rayon::join(
            || rayon::join(|| attribute!(Semantic::Positions, 3, Dimensions::Vec3, "position"), || attribute!(Semantic::Normals, 3, Dimensions::Vec3, "normal")),
            || {
                rayon::join(
                    || rayon::join(|| attribute!(Semantic::TexCoords(uv_set), 2, Dimensions::Vec2, "texture coordinate"), || attribute!(Semantic::Tangents, 4, Dimensions::Vec4, "tangent")),
                    triangles,
                )
            },
        );
        let (positions, normals, uvs, tangents) = (positions?.unwrap_or_default(), normals?, uvs?.unwrap_or_default(), tangents?);
        Ok(PrimitiveGeometry { positions, normals, uvs, tangents, triangles: triangles? })
    }
}

/// The triangles of an index list under a glTF mode (strips alternate their
/// winding, fans pivot on the first vertex, as the specification defines).
pub(crate) fn triangles_of(mode: Mode, idx: &[u32]) -> Vec<[u32; 3]> {
    match mode {
        Mode::Triangles => idx.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect(),
        Mode::TriangleStrip => (0..idx.len().saturating_sub(2))
            .map(|i| if i % 2 == 0 { [idx[i], idx[i + 1], idx[i + 2]] } else { [idx[i + 1], idx[i], idx[i + 2]] })
            .collect(),
        Mode::TriangleFan => (1..idx.len().saturating_sub(1)).map(|i| [idx[i], idx[i + 1], idx[0]]).collect(),
        _ => Vec::new(),
    }
}
