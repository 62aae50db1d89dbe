//! MikkTSpace tangents (the `bevy_mikktspace` port of Morten Mikkelsen's
//! reference code), in glTF's convention.
//!
//! glTF stores V pointing down, and its bitangent is `cross(N, T.xyz) · T.w`
//! with the normal texture's green channel pointing up the image. MikkTSpace's
//! bitangent follows increasing V of the coordinates it is given, so it is
//! given `(u, 1 − v)`: the bitangent then points up the image and its
//! orientation sign is glTF's `w` as is. (Equivalently: stored coordinates and
//! `w` negated, which is what three.js does with `negateSign`.) Blender,
//! whose UVs are V-up, gives the same tangents on export.

use rayon::prelude::*;

use crate::mikk_pieces::{auto_piece, in_pieces, Input, MikkOptions};

/// What [`mikktspace_corners`] produced.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MikkTangents {
    /// Per triangle corner (3 per triangle): unit xyz and w = ±1.
    pub corners: Vec<[f32; 4]>,
    /// Corners where MikkTSpace gave no usable tangent (degenerate triangle,
    /// zero normal): given a unit vector perpendicular to the normal, w = +1.
    pub fallback: usize,
    /// Whether the primitive went in pieces or in one call (and why).
    pub split: Split,
}

/// How [`mikktspace_corners`] ran MikkTSpace on a primitive.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Split {
    /// In this many pieces, in parallel (equal to one call bit for bit).
    Pieces(usize),
    /// In one call, for the reason given.
    Whole(&'static str),
}

impl Default for Split {
    fn default() -> Self {
        Split::Whole("")
    }
}

/// The texture coordinate MikkTSpace is given: `(u, 1 − v)` (see the module notes).
pub(crate) fn mikk_uv(t: [f32; 2]) -> [f32; 2] {
    [t[0], 1.0 - t[1]]
}

struct Geo<'a> {
    positions: &'a [[f32; 3]],
    normals: &'a [[f32; 3]],
    uvs: &'a [[f32; 2]],
    triangles: &'a [[u32; 3]],
    out: Vec<[f32; 4]>,
}

impl bevy_mikktspace::Geometry for Geo<'_> {
    fn num_faces(&self) -> usize {
        self.triangles.len()
    }
    fn num_vertices_of_face(&self, _: usize) -> usize {
        3
    }
    fn position(&self, f: usize, v: usize) -> [f32; 3] {
        self.positions[self.triangles[f][v] as usize]
    }
    fn normal(&self, f: usize, v: usize) -> [f32; 3] {
        self.normals[self.triangles[f][v] as usize]
    }
    fn tex_coord(&self, f: usize, v: usize) -> [f32; 2] {
        mikk_uv(self.uvs[self.triangles[f][v] as usize])
    }
    fn set_tangent(&mut self, ts: Option<bevy_mikktspace::TangentSpace>, f: usize, v: usize) {
        self.out[3 * f + v] = ts.map_or([f32::NAN; 4], |t| t.tangent_encoded());
    }
}

/// A unit vector perpendicular to `n` (or `(1, 0, 0)` when `n` is zero).
fn perpendicular(n: [f32; 3]) -> [f32; 3] {
    let ln = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    let n = if ln > 1e-12 && ln.is_finite() { n.map(|c| c / ln) } else { [0.0; 3] };
    let a = n.map(f32::abs);
    let axis = if a[0] <= a[1] && a[0] <= a[2] { [1.0, 0.0, 0.0] } else if a[1] <= a[2] { [0.0, 1.0, 0.0] } else { [0.0, 0.0, 1.0] };
    let d = axis[0] * n[0] + axis[1] * n[1] + axis[2] * n[2];
    let t = [axis[0] - d * n[0], axis[1] - d * n[1], axis[2] - d * n[2]];
    let l = (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt();
    if l > 1e-12 && l.is_finite() {
        t.map(|c| c / l)
    } else {
        [1.0, 0.0, 0.0]
    }
}

/// MikkTSpace tangents of an indexed triangle mesh, per corner, in glTF's
/// convention (see the module notes).
///
/// * `positions`, `normals`, `uvs`: per vertex; `uvs` V down as glTF stores them.
/// * `triangles`: vertex indices, each below `positions.len()` (the caller checks).
///
/// Like the reference code, corners identical in position, normal and
/// texture coordinate are welded before the tangents are averaged. Large
/// meshes (from 32,768 triangles) are done in pieces of consecutive
/// triangles in parallel, each with the triangles around its vertices
/// (grown through triangles of zero texture area), with the same result bit
/// for bit as [`mikktspace_whole`]; meshes where that cannot be ensured
/// cheaply go in one call ([`MikkTangents::split`] says which and why).
pub fn mikktspace_corners(positions: &[[f32; 3]], normals: &[[f32; 3]], uvs: &[[f32; 2]], triangles: &[[u32; 3]]) -> MikkTangents {
    mikktspace_corners_with(positions, normals, uvs, triangles, &MikkOptions::default())
}

/// [`mikktspace_corners`] with the piece size and halo chosen (for tests).
#[doc(hidden)]
pub fn mikktspace_corners_with(positions: &[[f32; 3]], normals: &[[f32; 3]], uvs: &[[f32; 2]], triangles: &[[u32; 3]], opts: &MikkOptions) -> MikkTangents {
    let piece = if opts.piece_triangles > 0 { opts.piece_triangles } else { auto_piece(triangles.len()) };
    let m = Input { positions, normals, uvs, triangles };
    let mut corners = vec![[f32::NAN; 4]; triangles.len() * 3];
    match in_pieces(m, piece, opts, &mut corners) {
        Ok(split) => {
            let fallback = finish(&mut corners, normals, triangles);
            MikkTangents { corners, fallback, split }
        }
        Err(why) => {
            drop(corners);
            MikkTangents { split: Split::Whole(why), ..mikktspace_whole(positions, normals, uvs, triangles) }
        }
    }
}

/// MikkTSpace in one call on the whole mesh (what [`mikktspace_corners`]
/// equals).
pub fn mikktspace_whole(positions: &[[f32; 3]], normals: &[[f32; 3]], uvs: &[[f32; 2]], triangles: &[[u32; 3]]) -> MikkTangents {
    // Written in place: NaN marks a corner MikkTSpace gave nothing for.
    let mut g = Geo { positions, normals, uvs, triangles, out: vec![[f32::NAN; 4]; triangles.len() * 3] };
    // The error type has no variants: generation cannot fail.
    let _ = bevy_mikktspace::generate_tangents(&mut g);
    let mut corners = g.out;
    let fallback = finish(&mut corners, normals, triangles);
    MikkTangents { corners, fallback, split: Split::Whole("asked for one call") }
}

/// Gives corners without a usable tangent a unit vector perpendicular to
/// the normal (w = +1); returns how many.
fn finish(corners: &mut [[f32; 4]], normals: &[[f32; 3]], triangles: &[[u32; 3]]) -> usize {
    corners
        .par_iter_mut()
        .enumerate()
        .map(|(c, t)| {
            let l = (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt();
            if t.iter().all(|x| x.is_finite()) && (l - 1.0).abs() < 1e-3 {
                return 0;
            }
            let n = normals[triangles[c / 3][c % 3] as usize];
            let p = perpendicular(n);
            *t = [p[0], p[1], p[2], 1.0];
            1
        })
        .sum()
}
