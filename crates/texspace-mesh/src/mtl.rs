//! The material of a Wavefront OBJ (its `.mtl`), for writing it as glTF.
//!
//! Only what has a glTF counterpart is read: the diffuse colour `Kd`, the
//! diffuse map `map_Kd` (glTF base colour) and a normal map (`norm`, or
//! `bump`/`map_Bump`, which exporters commonly use for normal maps). The
//! `.mtl` and its images are resolved inside the OBJ's folder only, with the
//! checks glTF URIs get (no absolute paths, nothing outside, regular files).

use std::path::{Path, PathBuf};

use crate::error::MeshError;

/// The glTF-relevant part of one OBJ material.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ObjMaterial {
    /// `newmtl` name.
    pub name: String,
    /// `Kd`, the diffuse colour (glTF `baseColorFactor`).
    pub diffuse: Option<[f32; 3]>,
    /// `map_Kd` image (glTF `baseColorTexture`), checked to be inside the OBJ's folder.
    pub diffuse_map: Option<PathBuf>,
    /// `norm` / `bump` / `map_Bump` image (glTF `normalTexture`).
    pub normal_map: Option<PathBuf>,
    /// What was read, skipped or not found, one sentence each.
    pub notes: Vec<String>,
}

/// The last whitespace-separated token: the file name after any `-opt value` options.
fn map_file(rest: &str) -> Option<&str> {
    rest.split_whitespace().last()
}

/// Reads the material the OBJ at `obj_path` uses: its first `usemtl` in its
/// first `mtllib` (or that library's first material). `Ok(None)` when the
/// OBJ names no library. Errors: a library or image that is absolute, outside
/// the OBJ's folder or not a regular file; an unreadable library.
pub fn read_obj_material(obj_path: &Path, obj_bytes: &[u8]) -> Result<Option<ObjMaterial>, MeshError> {
    let file = obj_path.display().to_string();
    let text = String::from_utf8_lossy(obj_bytes);
    let (mut lib, mut used) = (None, None);
    for line in text.lines() {
        let line = line.trim();
        if let Some(r) = line.strip_prefix("mtllib ") {
            lib.get_or_insert_with(|| r.trim().to_string());
        } else if let Some(r) = line.strip_prefix("usemtl ") {
            used.get_or_insert_with(|| r.trim().to_string());
        }
        if lib.is_some() && used.is_some() {
            break;
        }
    }
    let Some(lib) = lib else { return Ok(None) };
    let dir = obj_path.parent().map(Path::to_path_buf).unwrap_or_default();
    let lib_bytes = crate::uri::read_external(&dir, &lib, &file, "mtllib", 64 << 20)?;
    let mtl = String::from_utf8_lossy(&lib_bytes);
    let mut m = ObjMaterial::default();
    let mut inside = false;
    let mut found = false;
    for line in mtl.lines() {
        let line = line.trim();
        let (key, rest) = line.split_once(char::is_whitespace).unwrap_or((line, ""));
        if key == "newmtl" {
            if found {
                break;
            }
            inside = used.as_deref().is_none_or(|u| u == rest.trim());
            if inside {
                found = true;
                m.name = rest.trim().to_string();
            }
            continue;
        }
        if !inside {
            continue;
        }
        let image = |what: &str| -> Result<Option<PathBuf>, MeshError> {
            match map_file(rest) {
                Some(name) => Ok(Some(crate::uri::resolve(&dir, name, &format!("{file} ({lib})"), what)?.0)),
                None => Ok(None),
            }
        };
        match key {
            "Kd" => {
                let v: Vec<f32> = rest.split_whitespace().filter_map(|x| x.parse().ok()).collect();
                if let [r, g, b] = v[..] {
                    m.diffuse = [r, g, b].iter().all(|c| c.is_finite()).then(|| [r, g, b].map(|c| c.clamp(0.0, 1.0)));
                }
            }
            "map_Kd" => m.diffuse_map = image("map_Kd")?,
            "norm" | "bump" | "map_Bump" | "map_bump" if m.normal_map.is_none() => m.normal_map = image(key)?,
            _ => {}
        }
    }
    if !found {
        m.notes.push(format!("{file}: material '{}' not found in {lib}", used.unwrap_or_default()));
        return Ok(None);
    }
    Ok(Some(m))
}

/// The MIME type glTF needs for an embedded image, from its first bytes.
pub(crate) fn image_mime(bytes: &[u8]) -> Option<&'static str> {
    if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        Some("image/png")
    } else if bytes.starts_with(&[0xFF, 0xD8, 0xFF]) {
        Some("image/jpeg")
    } else {
        None
    }
}
