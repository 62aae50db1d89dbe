//! Mesh input/output for texspace: glTF 2.0 (`.gltf`, `.glb`), Wavefront OBJ
//! and PLY readers producing one [`Mesh`] type with per-vertex texture
//! coordinates, welded position ids for finding UV seams, edge
//! [`Topology`] helpers, a glTF writer for texspace's results
//! ([`write_glb`], with an OBJ's material: [`write_gltf_with_material`]),
//! and [`GltfDoc`]: a glTF kept whole, to which attributes such as TANGENT
//! ([`mikktspace_corners`]) are added without changing anything else.
//!
//! This crate only moves data in and out; it does not depend on the texspace
//! core. Readers never panic: every malformed input gives a [`MeshError`]
//! naming the file and the place in it.
//!
//! # Choices made here
//!
//! * Faces without texture coordinates are an error ([`MeshError::MissingUvs`]):
//!   OBJ `f v` / `f v//vn`, PLY without UV properties, glTF primitives without
//!   TEXCOORD_0. texspace cannot do anything with them.
//! * glTF modes: TRIANGLES, TRIANGLE_STRIP and TRIANGLE_FAN are read;
//!   POINTS and LINES* primitives are skipped with a warning in
//!   [`Mesh::warnings`].
//! * Texture coordinates are returned as stored (glTF V down, OBJ/PLY V up);
//!   [`ReadOptions::flip_v`] converts, and does not touch tangents.
//! * Welding ([`Mesh::position_ids`]): OBJ uses the `v` index; glTF and PLY
//!   weld by bit equality of the position, treating `-0.0` as `+0.0`.
//! * UV seams ([`Topology`]) compare texture coordinate *values*, so an OBJ
//!   vertex split only by its normal is not a seam; this reproduces the
//!   counts given for the shared test meshes.
//! * The writer computes area-weighted normals when the mesh has none, and
//!   renormalises normals and tangents that are not unit length (the glTF
//!   validator requires unit vectors).
//! * Empty meshes read fine (zero triangles) but cannot be written (glTF
//!   accessors need at least one element).
//! * External glTF buffers and images (and an OBJ's `.mtl` and maps) are
//!   read only when they resolve inside the file's folder and are regular
//!   files; a buffer no longer than its `byteLength`.
//! * A glTF accessor without a buffer view (all zeros, optionally sparse) is
//!   limited to 2^20 elements, so a tiny file cannot demand gigabytes.
//! * OBJ and PLY are parsed as they are read ([`read_obj_from`],
//!   [`read_ply_from`]; [`read_mesh`] and [`read_from`] use them), a block
//!   at a time: the file is never held whole. A PLY's row counts are checked
//!   against the input's length, when it is known, before anything is
//!   allocated for them.

#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod error;
mod gltf_accessor;
mod gltf_doc;
mod gltf_edit;
mod gltf_image;
mod gltf_out;
mod gltf_read;
mod gltf_write;
mod mesh;
mod mikk;
mod mikk_edges;
mod mikk_pieces;
mod mtl;
mod obj;
mod ply;
mod stream;
mod topology;
mod uri;

use std::io::Read;
use std::path::Path;

pub use error::{Location, MeshError};
pub use gltf_doc::{GltfDoc, PrimitiveGeometry, PrimitiveInfo};
pub use gltf_edit::{CornerAttribute, EditReport};
pub use gltf_image::{MaterialMap, MaterialTexture};
pub use gltf_out::OutputFile;
pub use gltf_read::read_gltf;
pub use mikk::{mikktspace_corners, mikktspace_corners_with, mikktspace_whole, MikkTangents, Split};
#[doc(hidden)]
pub use mikk_pieces::{Halo, MikkOptions};
pub use mtl::{read_obj_material, ObjMaterial};
pub use gltf_write::{
    glb_bytes, gltf_bytes_with_material, gltf_embedded_bytes, write_glb, write_gltf_embedded, write_gltf_with_material, AttributeValues,
    CustomAttribute, ExtraAttributes,
};
pub use mesh::{Mesh, Primitive, ReadOptions};
pub use obj::{read_obj, read_obj_from};
pub use ply::{read_ply, read_ply_from};
pub use topology::Topology;

/// A mesh file format this crate reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Wavefront OBJ.
    Obj,
    /// Stanford PLY (ASCII or binary).
    Ply,
    /// glTF 2.0, JSON (`.gltf`) or binary (`.glb`).
    Gltf,
}

/// Guesses the format of a file from its first bytes, then from its extension.
///
/// * `bytes`: the start of the file (or all of it).
/// * `path`: the file name, used for its extension (case-insensitive:
///   `obj`, `ply`, `gltf`, `glb`).
///
/// The `glTF` magic means binary glTF and a leading `ply` line means PLY
/// whatever the extension says. Returns `None` when nothing matches.
pub fn detect_format(bytes: &[u8], path: &Path) -> Option<Format> {
    if bytes.starts_with(b"glTF") {
        return Some(Format::Gltf);
    }
    if bytes.starts_with(b"ply\n") || bytes.starts_with(b"ply\r\n") {
        return Some(Format::Ply);
    }
    let ext = path.extension()?.to_str()?.to_ascii_lowercase();
    match ext.as_str() {
        "obj" => Some(Format::Obj),
        "ply" => Some(Format::Ply),
        "gltf" | "glb" => Some(Format::Gltf),
        _ => None,
    }
}

/// Reads a mesh file, choosing the reader with [`detect_format`].
///
/// * `path`: the file; external glTF buffers are resolved relative to its directory.
/// * `opts`: see [`ReadOptions`].
///
/// Errors: the file cannot be read ([`MeshError::Io`]), its format is unknown
/// ([`MeshError::Unsupported`]), or whatever the format's reader reports.
pub fn read_mesh(path: &Path, opts: &ReadOptions) -> Result<Mesh, MeshError> {
    let file = path.display().to_string();
    let io = |source| MeshError::Io {
        file: file.clone(),
        action: "cannot read",
        source,
    };
    let mut f = std::fs::File::open(path).map_err(io)?;
    // The first bytes tell the format; OBJ and PLY are then parsed as the
    // rest is read (a regular file's length bounds a PLY's counts).
    let mut head = [0u8; 8];
    let mut n = 0;
    while n < head.len() {
        match f.read(&mut head[n..]) {
            Ok(0) => break,
            Ok(k) => n += k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(io(e)),
        }
    }
    let total = f.metadata().ok().filter(|m| m.is_file()).map(|m| m.len());
    let rest = (&head[..n]).chain(f);
    match detect_format(&head[..n], path) {
        Some(Format::Obj) => read_obj_from(rest, total, &file, opts),
        Some(Format::Ply) => read_ply_from(rest, total, &file, opts),
        Some(Format::Gltf) => {
            let mut bytes = Vec::new();
            let mut rest = rest;
            rest.read_to_end(&mut bytes).map_err(io)?;
            let dir = path.parent().unwrap_or(Path::new("."));
            read_gltf(&bytes, Some(dir), &file, opts)
        }
        None => Err(MeshError::Unsupported {
            file,
            reason: "unknown mesh format (expected .obj, .ply, .gltf or .glb)".into(),
        }),
    }
}

/// Reads a mesh of a known format from any reader (a pipe, a network stream).
///
/// * `reader`: OBJ and PLY are parsed as they are read ([`read_obj_from`],
///   [`read_ply_from`] without a length: a PLY's row counts are then not
///   checked against the length ahead, and nothing is reserved for them);
///   glTF is read to its end first.
/// * `format`: which reader to use.
/// * `file`: the name used in errors and warnings.
/// * `opts`: see [`ReadOptions`].
///
/// glTF input must be self-contained (`.glb` or data-URI buffers): there is no
/// directory to resolve external buffers against.
pub fn read_from<R: Read>(
    mut reader: R,
    format: Format,
    file: &str,
    opts: &ReadOptions,
) -> Result<Mesh, MeshError> {
    match format {
        Format::Obj => read_obj_from(reader, None, file, opts),
        Format::Ply => read_ply_from(reader, None, file, opts),
        Format::Gltf => {
            let mut bytes = Vec::new();
            reader
                .read_to_end(&mut bytes)
                .map_err(|source| MeshError::Io {
                    file: file.to_string(),
                    action: "cannot read",
                    source,
                })?;
            read_gltf(&bytes, None, file, opts)
        }
    }
}
