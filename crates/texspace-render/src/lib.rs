//! # texspace-render
//!
//! A small, deterministic software rasterizer for light-dependent texture
//! mapping: it carries the light (and view) direction into each triangle's
//! texture space with texspace's matrix `M = (B⁻¹)ᵀ` (HPL-1999-103, Eq. 14;
//! SPEC §7) and hands the texture-space direction to a [`Shader`] — a
//! relightable texture (PTM / HSH, [`texspace_rti::RelightableTexture`]), a
//! photograph set ([`PhotoSet`], the light-dependent texture mapping of the
//! paper's §1) or an ordinary texture with a tangent-space normal map
//! ([`NormalMapped`]).
//!
//! * Cameras: look-at, perspective (vertical fov) or orthographic
//!   ([`Camera`]); depth buffer; near-plane clipping; perspective-correct
//!   interpolation of texture coordinates, positions and per-vertex frames.
//! * Frames ([`FrameSource`]): per triangle from `M` (or `B` with
//!   [`texspace::Mode::Vector`]), per vertex (interpolated, the smooth mode),
//!   or the naive orthonormal tangent frame (Gram–Schmidt of `M`'s rows).
//! * Lights ([`Light`]): directional, or a point light (the direction from
//!   each shaded point).
//! * Output: linear-filtered (box) supersampled RGB, [`Render::to_rgb8`];
//!   [`sheet`] composes labelled contact sheets and GIFs.
//!
//! Conventions: mesh texture coordinates `(u, v)` have `v` **up** (OBJ/PLY;
//! flip glTF's on reading), and the texture image is sampled at
//! `(s, t) = (u, 1 − v)` with `t = 0` the top row, so the texture-space light
//! `(lu, lv, lw) = normalise(M·L)` is exactly the frame of
//! [`texspace_rti::RelightableTexture::evaluate`]: `lu` right, `lv` towards
//! the top of the image, `lw` out of the surface. Frames are computed on
//! `(u·W, v·H)` where `W × H` is [`Shader::texel_grid`] (the texture's size):
//! a texel is square, so a quad with the texture's aspect ratio is an
//! isotropic binding.
//!
//! Determinism: the same inputs give the same bytes on every run and thread
//! count (see `raster.rs`; shading is per sample, in a fixed order).

#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod camera;
mod math;
mod normalmap;
mod photos;
mod raster;
pub mod sheet;
mod tangent_frames;

pub use camera::{Camera, Projection};
pub use normalmap::NormalMapped;
pub use photos::{PhotoKey, PhotoSet, Selection};
pub use tangent_frames::{gltf_tangent_frames, TangentFrameError};

use crate::math::{dot32, mat_vec32, norm32};
use core::fmt;
use rayon::prelude::*;
use texspace::{batch, BatchOptions, FrameOptions, MeshView, Mode, Status};

/// A triangle mesh with per-vertex texture coordinates (`v` up).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// `(V, 3)` positions.
    pub positions: Vec<[f32; 3]>,
    /// `(V, 2)` texture coordinates `(u, v)`, `v` up; one per position.
    pub uvs: Vec<[f32; 2]>,
    /// `(T, 3)` vertex indices.
    pub indices: Vec<[u32; 3]>,
}

impl Mesh {
    /// A flat quad in the `z = 0` plane, `x ∈ [−w/2, w/2]`, `y ∈ [−h/2, h/2]`,
    /// normal `+z`, with `(u, v) = (0, 0)` at the lower-left corner and
    /// `(1, 1)` at the upper right (two triangles, counter-clockwise from
    /// `+z`). Seen from `+z` with `+y` up it shows the texture upright.
    pub fn quad(w: f32, h: f32) -> Mesh {
        let (x, y) = (w / 2.0, h / 2.0);
        Mesh {
            positions: vec![[-x, -y, 0.0], [x, -y, 0.0], [x, y, 0.0], [-x, y, 0.0]],
            uvs: vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
            indices: vec![[0, 1, 2], [0, 2, 3]],
        }
    }

    /// Axis-aligned bounds `(min, max)` of the positions (zeros when empty).
    pub fn bounds(&self) -> ([f32; 3], [f32; 3]) {
        if self.positions.is_empty() {
            return ([0.0; 3], [0.0; 3]);
        }
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for p in &self.positions {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (lo, hi)
    }

    /// The mesh re-indexed for smooth shading, with one frame per new vertex:
    /// texspace's per-vertex frames ([`texspace::vertex::vertex_frames`],
    /// angle-weighted means of `M`'s rows, never averaged across a UV seam or
    /// a mirror boundary — a vertex used by both signs of `Δ` is split, hence
    /// the new mesh). Texture coordinates are scaled by `grid` (the texture's
    /// size, [`Shader::texel_grid`]) for the frames, as in flat mode; the
    /// returned mesh keeps the original ones. Pass the frames as
    /// [`FrameSource::PerVertex`] with the returned mesh.
    ///
    /// `opts.mode` must be [`Mode::Direction`] (per-vertex `B` is not offered).
    pub fn with_vertex_frames(&self, grid: [f32; 2], opts: &FrameOptions, threads: Option<usize>) -> Result<(Mesh, Vec<[[f32; 3]; 3]>), RenderError> {
        let uvs: Vec<[f32; 2]> = self.uvs.iter().map(|c| [c[0] * grid[0], c[1] * grid[1]]).collect();
        let view = MeshView { positions: &self.positions, uvs: &uvs, indices: Some(&self.indices) };
        let (vf, _) = texspace::vertex::vertex_frames(&view, None, &BatchOptions { frame: *opts, threads, ..Default::default() }).map_err(RenderError::Frames)?;
        let mesh = Mesh {
            positions: vf.remap.iter().map(|&i| self.positions[i as usize]).collect(),
            uvs: vf.remap.iter().map(|&i| self.uvs[i as usize]).collect(),
            indices: vf.indices.clone(),
        };
        let frames = (0..vf.len()).map(|v| vf.matrix(v)).collect();
        Ok((mesh, frames))
    }

    /// The mesh with every position mapped by `f`.
    pub fn map_positions(&self, f: impl Fn([f32; 3]) -> [f32; 3]) -> Mesh {
        Mesh { positions: self.positions.iter().map(|p| f(*p)).collect(), ..self.clone() }
    }
}

/// A light, in world space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// A direction towards the light, the same for every point (need not be unit).
    Directional([f32; 3]),
    /// A light position: the direction is from each shaded point to it.
    Point([f32; 3]),
}

impl Light {
    fn direction(&self, p: [f32; 3]) -> [f32; 3] {
        match *self {
            Light::Directional(d) => d,
            Light::Point(q) => [q[0] - p[0], q[1] - p[1], q[2] - p[2]],
        }
    }
}

/// What a shader is given for one sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fragment {
    /// Texture coordinates `(u, v)`, `v` up, as interpolated (not wrapped).
    pub uv: [f32; 2],
    /// Unit light direction in texture space `(lu, lv, lw)`.
    pub light: [f32; 3],
    /// Unit direction towards the camera in texture space.
    pub view: [f32; 3],
    /// World position of the sample.
    pub position: [f32; 3],
    /// Source triangle.
    pub triangle: u32,
}

/// Colour from texture-space directions: what the renderer calls per sample.
pub trait Shader: Sync {
    /// RGB (0..=1) of one sample.
    fn shade(&self, f: &Fragment) -> [f32; 3];
    /// The texture's size in texels `(W, H)`; frames are computed on
    /// `(u·W, v·H)`, so that square texels make an isotropic binding.
    /// Default `(1, 1)`: texture coordinates as given.
    fn texel_grid(&self) -> [f32; 2] {
        [1.0, 1.0]
    }
}

/// Wraps a texture coordinate outside `[0, 1]` (repeat); inside, unchanged.
pub fn wrap(x: f32) -> f32 {
    if (0.0..=1.0).contains(&x) {
        x
    } else if x.is_finite() {
        x.rem_euclid(1.0)
    } else {
        0.0
    }
}

impl Shader for texspace_rti::RelightableTexture {
    /// Bilinear [`sample`](texspace_rti::RelightableTexture::sample) at
    /// `(u, 1 − v)` (repeating outside `[0, 1]`) under the texture-space light.
    fn shade(&self, f: &Fragment) -> [f32; 3] {
        self.sample(wrap(f.uv[0]), 1.0 - wrap(f.uv[1]), f.light)
    }
    fn texel_grid(&self) -> [f32; 2] {
        [self.width() as f32, self.height() as f32]
    }
}

/// Where each sample's frame (the matrix that carries directions into
/// texture space) comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FrameSource<'a> {
    /// Per triangle: `M` (or `B` in [`Mode::Vector`]) with the options'
    /// rule and depth — flat, like the paper's per-triangle computation.
    PerTriangle,
    /// Per vertex (one row-major 3×3 per mesh vertex, e.g. from
    /// `texspace::vertex`), interpolated perspective-correctly across each
    /// triangle: the smooth mode.
    PerVertex(&'a [[[f32; 3]; 3]]),
    /// The naive orthonormal frame per triangle: rows `T̂ = ∂p/∂s / |∂p/∂s|`,
    /// `B̂` = `∂p/∂t` made orthogonal to `T̂` and normalised, `N̂` — the usual
    /// tangent-space (TBN) frame, angle-preserving, ignoring the stretch.
    Orthonormal,
}

/// Render settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderOptions<'a> {
    /// Rule, depth multiplier and mode (`M` or `B`) for the frames.
    pub frame: FrameOptions,
    /// Where frames come from (default per triangle).
    pub frames: FrameSource<'a>,
    /// Supersampling factor per axis (1 = one sample per pixel centre).
    pub samples: u32,
    /// Colour where no triangle covers a sample.
    pub background: [f32; 3],
    /// Skip triangles facing away from the camera (default: two-sided).
    pub cull_back_faces: bool,
    /// Threads; `None`: rayon's global pool; the result is the same either way.
    pub threads: Option<usize>,
}

impl Default for RenderOptions<'_> {
    fn default() -> Self {
        RenderOptions {
            frame: FrameOptions::default(),
            frames: FrameSource::PerTriangle,
            samples: 1,
            background: [0.0; 3],
            cull_back_faces: false,
            threads: None,
        }
    }
}

/// What to draw.
#[derive(Clone, Copy)]
pub struct Scene<'a> {
    /// The mesh.
    pub mesh: &'a Mesh,
    /// The camera.
    pub camera: Camera,
    /// The light.
    pub light: Light,
    /// The texture.
    pub shader: &'a dyn Shader,
}

/// A rendered image and per-pixel facts, top row first.
#[derive(Clone, Debug, PartialEq)]
pub struct Render {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// RGB in 0..=1 (mean over the pixel's samples).
    pub color: Vec<[f32; 3]>,
    /// Fraction of the pixel's samples covered by the mesh.
    pub coverage: Vec<f32>,
    /// Mean `lw` (the texture-space light's component along the normal) over
    /// the pixel's covered samples; 0 where uncovered.
    pub light_w: Vec<f32>,
    /// Triangle statuses (SPEC §6) from the frame computation.
    pub status: Vec<Status>,
}

impl Render {
    /// 8-bit RGB, `round(255·c)`.
    pub fn to_rgb8(&self) -> image::RgbImage {
        let mut img = image::RgbImage::new(self.width, self.height);
        for (px, c) in img.pixels_mut().zip(&self.color) {
            px.0 = c.map(to_u8);
        }
        img
    }
}

/// `round(255·clamp(c, 0, 1))`.
pub fn to_u8(c: f32) -> u8 {
    (c.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// Why a render could not run.
#[derive(Clone, Debug, PartialEq)]
pub enum RenderError {
    /// A bad argument (size, camera, options), with a message.
    Invalid(String),
    /// The frame computation refused the mesh (lengths, indices, options).
    Frames(texspace::BatchError),
}

impl fmt::Display for RenderError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RenderError::Invalid(s) => f.write_str(s),
            RenderError::Frames(e) => write!(f, "mesh: {e}"),
        }
    }
}

impl std::error::Error for RenderError {}

/// `n` copies of `value`, or an error (not an abort) when the memory
/// cannot be had.
pub(crate) fn try_filled<T: Clone>(n: usize, value: T, what: &str) -> Result<Vec<T>, RenderError> {
    let mut v = Vec::new();
    v.try_reserve_exact(n).map_err(|_| {
        RenderError::Invalid(format!("cannot allocate {} bytes for {what} (out of memory)", n as u128 * std::mem::size_of::<T>() as u128))
    })?;
    v.resize(n, value);
    Ok(v)
}

/// Gram–Schmidt of a frame's rows: `T̂`, `B̂ ⟂ T̂`, `N̂`; rows that vanish
/// fall back to the identity's.
fn orthonormal(m: &[[f32; 3]; 3]) -> [[f32; 3]; 3] {
    let t = norm32(m[0]);
    let d = dot32(m[1], t);
    let b = norm32([m[1][0] - d * t[0], m[1][1] - d * t[1], m[1][2] - d * t[2]]);
    let n = norm32(m[2]);
    if t == [0.0; 3] || b == [0.0; 3] || n == [0.0; 3] {
        return texspace::identity();
    }
    [t, b, n]
}

/// Per-triangle frames for the mesh (texel-scaled texture coordinates).
fn triangle_frames(mesh: &Mesh, grid: [f32; 2], opts: &RenderOptions) -> Result<(Vec<[[f32; 3]; 3]>, Vec<Status>), RenderError> {
    let uvs: Vec<[f32; 2]> = mesh.uvs.iter().map(|c| [c[0] * grid[0], c[1] * grid[1]]).collect();
    let view = MeshView { positions: &mesh.positions, uvs: &uvs, indices: Some(&mesh.indices) };
    let t = mesh.indices.len();
    let mut frames = vec![[[0f32; 3]; 3]; t];
    let mut status = vec![Status::OK; t];
    let mut fo = opts.frame;
    if opts.frames == FrameSource::Orthonormal {
        fo.mode = Mode::Direction;
    }
    batch::frames(&view, &BatchOptions { frame: fo, threads: opts.threads, ..Default::default() }, &mut frames, &mut status).map_err(RenderError::Frames)?;
    if opts.frames == FrameSource::Orthonormal {
        for m in &mut frames {
            *m = orthonormal(m);
        }
    }
    Ok((frames, status))
}

/// Renders `scene` at `width × height` pixels.
///
/// Errors: a zero size or supersampling factor, a bad camera, per-vertex
/// frames of the wrong length, or a mesh the frame computation refuses
/// (index out of range, mismatched lengths).
pub fn render(scene: &Scene, width: u32, height: u32, opts: &RenderOptions) -> Result<Render, RenderError> {
    if width == 0 || height == 0 || opts.samples == 0 {
        return Err(RenderError::Invalid(format!("image size {width}×{height} with {} samples per axis", opts.samples)));
    }
    let k = opts.samples as usize;
    let (sw, sh) = (width as usize * k, height as usize * k);
    if sw.checked_mul(sh).map_or(true, |n| n > 1 << 28) {
        return Err(RenderError::Invalid(format!("image {width}×{height} × {k}² samples is too large")));
    }
    scene.camera.check().map_err(RenderError::Invalid)?;
    if let Some(0) = opts.threads {
        return Err(RenderError::Invalid("threads must be at least 1".into()));
    }
    match opts.threads {
        None => render_in_pool(scene, width, height, opts),
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| RenderError::Invalid(format!("thread pool: {e}")))?
            .install(|| render_in_pool(scene, width, height, opts)),
    }
}

fn render_in_pool(scene: &Scene, width: u32, height: u32, opts: &RenderOptions) -> Result<Render, RenderError> {
    let mesh = scene.mesh;
    let k = opts.samples as usize;
    let (sw, sh) = (width as usize * k, height as usize * k);
    let nv = mesh.positions.len();
    if mesh.uvs.len() != nv {
        return Err(RenderError::Frames(texspace::BatchError::LengthMismatch { positions: nv, uvs: mesh.uvs.len() }));
    }
    if let FrameSource::PerVertex(f) = opts.frames {
        if f.len() != nv {
            return Err(RenderError::Invalid(format!("{} per-vertex frames for {nv} vertices", f.len())));
        }
    }
    let (frames, status) = triangle_frames(mesh, scene.shader.texel_grid(), opts)?;
    let pieces = raster::setup(&scene.camera, &mesh.positions, &mesh.indices, sw, sh, opts.cull_back_faces);
    let samples = raster::rasterize(&pieces, sw, sh)?;

    let shade = |s: &raster::Sample| -> Option<([f32; 3], f32)> {
        if s.tri == u32::MAX {
            return None;
        }
        let ix = mesh.indices[s.tri as usize].map(|i| i as usize);
        let b = s.bary;
        let lerp2 = |a: [[f32; 2]; 3]| [0, 1].map(|c| b[0] * a[0][c] + b[1] * a[1][c] + b[2] * a[2][c]);
        let lerp3 = |a: [[f32; 3]; 3]| [0, 1, 2].map(|c| b[0] * a[0][c] + b[1] * a[1][c] + b[2] * a[2][c]);
        let uv = lerp2(ix.map(|i| mesh.uvs[i]));
        let p = lerp3(ix.map(|i| mesh.positions[i]));
        let m = match opts.frames {
            FrameSource::PerVertex(f) => {
                let fv = ix.map(|i| f[i]);
                [0, 1, 2].map(|r| lerp3([fv[0][r], fv[1][r], fv[2][r]]))
            }
            _ => frames[s.tri as usize],
        };
        let light = norm32(mat_vec32(&m, scene.light.direction(p)));
        let light = if light == [0.0; 3] { [0.0, 0.0, 1.0] } else { light };
        let view = norm32(mat_vec32(&m, scene.camera.view_direction(p)));
        let f = Fragment { uv, light, view, position: p, triangle: s.tri };
        Some((scene.shader.shade(&f), light[2]))
    };

    let n = width as usize * height as usize;
    let mut color = try_filled(n, [0f32; 3], "the image")?;
    let mut coverage = try_filled(n, 0f32, "the coverage")?;
    let mut light_w = try_filled(n, 0f32, "the light elevations")?;
    let inv = 1.0 / (k * k) as f32;
    color
        .par_chunks_mut(width as usize)
        .zip(coverage.par_chunks_mut(width as usize))
        .zip(light_w.par_chunks_mut(width as usize))
        .enumerate()
        .for_each(|(y, ((crow, cov), lw))| {
            for x in 0..width as usize {
                let mut acc = [0f32; 3];
                let (mut hit, mut w) = (0u32, 0f32);
                for sy in 0..k {
                    for sx in 0..k {
                        let s = &samples[(y * k + sy) * sw + x * k + sx];
                        let c = match shade(s) {
                            Some((c, l)) => {
                                hit += 1;
                                w += l;
                                c
                            }
                            None => opts.background,
                        };
                        for i in 0..3 {
                            acc[i] += c[i];
                        }
                    }
                }
                crow[x] = acc.map(|a| a * inv);
                cov[x] = hit as f32 * inv;
                lw[x] = if hit > 0 { w / hit as f32 } else { 0.0 };
            }
        });
    Ok(Render { width, height, color, coverage, light_w, status })
}
