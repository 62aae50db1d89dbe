//! A material's textures as encoded image bytes (PNG, JPEG), for renderers:
//! which image a primitive's normal or base colour texture names, with its
//! `texCoord`, normal `scale` and base colour factor.
//!
//! Images are read from a buffer view (GLB), a base64 `data:` URI, or a file
//! beside the glTF resolved inside its folder when the document was opened
//! ([`GltfDoc::open`]); every offset and length is checked against the
//! buffer before anything is copied.

use base64::Engine as _;
use serde_json::Value;

use crate::error::{Location, MeshError};
use crate::gltf_doc::GltfDoc;

/// Largest image file read from beside a glTF (bytes).
const MAX_EXTERNAL_IMAGE: u64 = 1 << 30;

/// Which texture of a material.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MaterialMap {
    /// `normalTexture` (tangent-space normals, OpenGL convention: green up the image).
    Normal,
    /// `pbrMetallicRoughness.baseColorTexture`.
    BaseColor,
}

/// A texture of a material, as stored.
#[derive(Debug, Clone, PartialEq)]
pub struct MaterialTexture {
    /// The `images` entry it samples.
    pub image: usize,
    /// The encoded image (PNG, JPEG, ...).
    pub bytes: Vec<u8>,
    /// `texCoord`: the `TEXCOORD_n` set it is sampled with.
    pub tex_coord: u32,
    /// Normal maps: `normalTexture.scale` (1 when absent); base colour: 1.
    pub scale: f32,
}

impl GltfDoc {
    /// The material index of a primitive (`None`: the default material).
    pub fn primitive_material(&self, mesh: usize, primitive: usize) -> Result<Option<usize>, MeshError> {
        Ok(self.primitive(mesh, primitive)?.material().index())
    }

    /// `pbrMetallicRoughness.baseColorFactor` of a material (white when absent
    /// or `None`).
    pub fn base_color_factor(&self, material: Option<usize>) -> [f32; 4] {
        material
            .and_then(|m| self.doc.materials().nth(m))
            .map_or([1.0; 4], |m| m.pbr_metallic_roughness().base_color_factor())
    }

    /// The texture `map` of `material`, with its image's bytes; `Ok(None)`
    /// when the material has none.
    pub fn material_texture(&self, material: usize, map: MaterialMap) -> Result<Option<MaterialTexture>, MeshError> {
        let m = self.json.pointer(&format!("/materials/{material}")).ok_or_else(|| self.bad("material", material, "no such material".into()))?;
        let t = match map {
            MaterialMap::Normal => m.get("normalTexture"),
            MaterialMap::BaseColor => m.pointer("/pbrMetallicRoughness/baseColorTexture"),
        };
        let Some(t) = t else { return Ok(None) };
        let texture = t.get("index").and_then(Value::as_u64).ok_or_else(|| self.bad("material", material, "texture without an index".into()))? as usize;
        let tex_coord = t.get("texCoord").and_then(Value::as_u64).unwrap_or(0).min(u32::MAX as u64) as u32;
        let scale = match map {
            MaterialMap::Normal => t.get("scale").and_then(Value::as_f64).unwrap_or(1.0) as f32,
            MaterialMap::BaseColor => 1.0,
        };
        let image = self
            .json
            .pointer(&format!("/textures/{texture}/source"))
            .and_then(Value::as_u64)
            .ok_or_else(|| self.bad("texture", texture, "no such texture, or no image source (extension-only textures are not read)".into()))?
            as usize;
        Ok(Some(MaterialTexture { image, bytes: self.image_bytes(image)?, tex_coord, scale }))
    }

    /// The encoded bytes of `images[index]`.
    pub fn image_bytes(&self, index: usize) -> Result<Vec<u8>, MeshError> {
        let im = self.json.pointer(&format!("/images/{index}")).ok_or_else(|| self.bad("image", index, "no such image".into()))?;
        if let Some(bv) = im.get("bufferView").and_then(Value::as_u64) {
            let bv = bv as usize;
            let view = self.json.pointer(&format!("/bufferViews/{bv}")).ok_or_else(|| self.bad("bufferView", bv, "no such buffer view".into()))?;
            let buffer = view.get("buffer").and_then(Value::as_u64).unwrap_or(u64::MAX) as usize;
            let offset = view.get("byteOffset").and_then(Value::as_u64).unwrap_or(0);
            let length = view.get("byteLength").and_then(Value::as_u64).unwrap_or(0);
            let data = self.buffers.get(buffer).ok_or_else(|| self.bad("bufferView", bv, format!("names buffer {buffer}, which does not exist")))?;
            let end = offset.checked_add(length).filter(|&e| e <= data.len() as u64).ok_or_else(|| {
                self.bad("bufferView", bv, format!("bytes {offset}..{offset}+{length} lie outside buffer {buffer} ({} bytes)", data.len()))
            })?;
            return Ok(data[offset as usize..end as usize].to_vec());
        }
        let uri = im.get("uri").and_then(Value::as_str).ok_or_else(|| self.bad("image", index, "neither bufferView nor uri".into()))?;
        if let Some(rest) = uri.strip_prefix("data:") {
            let (meta, payload) = rest.split_once(',').ok_or_else(|| self.bad("image", index, "data URI without ','".into()))?;
            if !meta.ends_with(";base64") {
                return Err(MeshError::Unsupported { file: self.file.clone(), reason: format!("image {index}: data URI that is not base64") });
            }
            return base64::engine::general_purpose::STANDARD
                .decode(payload.trim_end())
                .map_err(|e| self.bad("image", index, format!("bad base64 in data URI: {e}")));
        }
        let path = self.images.iter().find(|(u, _)| u == uri).map(|(_, p)| p).ok_or_else(|| self.bad("image", index, format!("external image '{uri}' was not resolved")))?;
        let io = |source| MeshError::Io { file: format!("{} (image {index} of {})", path.display(), self.file), action: "cannot read", source };
        let len = std::fs::metadata(path).map_err(io)?.len();
        if len > MAX_EXTERNAL_IMAGE {
            return Err(self.bad("image", index, format!("{} holds {len} bytes, more than the {MAX_EXTERNAL_IMAGE} read", path.display())));
        }
        std::fs::read(path).map_err(io)
    }

    fn bad(&self, what: &'static str, index: usize, message: String) -> MeshError {
        MeshError::malformed(&self.file, Location::Gltf { what, index }, message)
    }
}
