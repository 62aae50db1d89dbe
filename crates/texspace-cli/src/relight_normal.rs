//! `texspace relight MESH.glb --normal-map`: a glTF lit through its own
//! TANGENT and its material's normal texture, as a glTF viewer shades it
//! (per-vertex `[T; B; N]` with `B = cross(N, T)·w`, interpolated per
//! sample; Lambert's cosine with the map's normal), to see whether a file's
//! tangents suit its normal map.

use anyhow::{bail, Context, Result};
use image::{Rgb, Rgb32FImage};
use std::path::Path;
use texspace_mesh::{GltfDoc, MaterialMap, MaterialTexture, ReadOptions};
use texspace_render::{gltf_tangent_frames, Mesh, NormalMapped};
use texspace_rti::Limits;

/// A glTF ready to render with its normal map.
pub struct NormalMappedMesh {
    /// The triangles, texture coordinates flipped to V up.
    pub mesh: Mesh,
    /// `[T; B; N]` per vertex, from the file's NORMAL and TANGENT.
    pub frames: Vec<[[f32; 3]; 3]>,
    /// The material's normal texture and base colour (or white).
    pub shader: NormalMapped,
}

/// Reads `path` (glTF) with its normals, tangents and the normal texture of
/// its primitives' material (all must share one normal texture sampled with
/// TEXCOORD_0). `white`: ignore the base colour (texture and factor).
pub fn load(path: &Path, world: bool, white: bool, limits: &Limits) -> Result<NormalMappedMesh> {
    let name = path.display();
    if !path.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb")) {
        bail!("mesh {name}: --normal-map reads a glTF's material and TANGENT: give a .gltf or .glb (`texspace frames MESH --out MESH.glb` makes one)");
    }
    let m = texspace_mesh::read_mesh(path, &ReadOptions { flip_v: true, world, ..Default::default() }).with_context(|| format!("mesh {name}"))?;
    if m.indices.is_empty() {
        bail!("mesh {name}: no triangles");
    }
    let doc = GltfDoc::open(path).with_context(|| format!("mesh {name}"))?;
    let normals = m.normals.as_ref().with_context(|| format!("mesh {name}: --normal-map needs NORMAL on every primitive (glTF viewers use flat normals and ignore TANGENT without it)"))?;
    let tangents = m.tangents.as_ref().with_context(|| {
        format!("mesh {name}: --normal-map shades with the file's own TANGENT, and it has none; add one with `texspace frames {name} --out WITH_TANGENTS.glb --tangent mikktspace`")
    })?;
    let frames = gltf_tangent_frames(normals, tangents).map_err(|e| anyhow::anyhow!("mesh {name}: vertex {}: {}", e.vertex, e.message))?;
    // One material texture for the whole render.
    let mut material = None;
    for p in &m.primitives {
        let (mi, pi) = (p.mesh as usize, p.primitive as usize);
        let mat = doc.primitive_material(mi, pi)?;
        match material {
            None => material = Some(mat),
            Some(prev) if prev != mat => bail!("mesh {name}: mesh {mi} primitive {pi} uses material {mat:?} but an earlier primitive uses {prev:?}: --normal-map renders one material"),
            _ => {}
        }
    }
    let material = material.flatten();
    let Some(mi) = material else { bail!("mesh {name}: the primitives have no material, so no normal texture") };
    let normal = doc.material_texture(mi, MaterialMap::Normal)?.with_context(|| format!("mesh {name}: material {mi} has no normalTexture"))?;
    let normals_img = decode(&normal, &name.to_string(), "normalTexture", limits)?;
    let normals_img = scaled_normals(normals_img, normal.scale);
    let factor = if white { [1.0; 4] } else { doc.base_color_factor(Some(mi)) };
    let base = if white { None } else { doc.material_texture(mi, MaterialMap::BaseColor)? };
    let albedo = match base {
        Some(t) => {
            let mut img = decode(&t, &name.to_string(), "baseColorTexture", limits)?;
            img.pixels_mut().for_each(|p| p.0 = [0, 1, 2].map(|k| p.0[k] * factor[k]));
            img
        }
        None => Rgb32FImage::from_pixel(1, 1, Rgb([factor[0], factor[1], factor[2]])),
    };
    let mesh = Mesh { positions: m.positions, uvs: m.uvs, indices: m.indices };
    crate::relight::check_coordinates(&mesh, path)?;
    Ok(NormalMappedMesh { mesh, frames, shader: NormalMapped { albedo, normals: normals_img, ambient: 0.0 } })
}

/// Decodes a material image within `limits` (its declared size checked before decoding).
fn decode(t: &MaterialTexture, file: &str, what: &str, limits: &Limits) -> Result<Rgb32FImage> {
    if t.tex_coord != 0 {
        bail!("mesh {file}: {what} is sampled with TEXCOORD_{}; --normal-map reads TEXCOORD_0 only", t.tex_coord);
    }
    let mut reader = image::ImageReader::new(std::io::Cursor::new(&t.bytes[..])).with_guessed_format().with_context(|| format!("mesh {file}: image {} ({what})", t.image))?;
    let mut lim = image::Limits::default();
    lim.max_alloc = Some(limits.max_pixels.saturating_mul(16));
    reader.limits(lim);
    let (w, h) = reader.into_dimensions().with_context(|| format!("mesh {file}: image {} ({what}): cannot read (PNG only)", t.image))?;
    if w as u64 * h as u64 > limits.max_pixels {
        bail!("mesh {file}: image {} ({what}) is {w}×{h}, more than the limit of {} pixels (raise it with TEXSPACE_MAX_PIXELS)", t.image, limits.max_pixels);
    }
    let img = image::load_from_memory(&t.bytes).with_context(|| format!("mesh {file}: image {} ({what})", t.image))?;
    Ok(img.to_rgb32f())
}

/// glTF's `normalTexture.scale`: `normalize((2·e − 1) · (s, s, 1))`, re-encoded.
fn scaled_normals(mut img: Rgb32FImage, s: f32) -> Rgb32FImage {
    if s == 1.0 || !s.is_finite() {
        return img;
    }
    for p in img.pixels_mut() {
        let n = [(2.0 * p.0[0] - 1.0) * s, (2.0 * p.0[1] - 1.0) * s, 2.0 * p.0[2] - 1.0];
        let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        if l > 0.0 {
            p.0 = n.map(|c| 0.5 + 0.5 * c / l);
        }
    }
    img
}
