//! `texspace relight`: render a mesh with a relightable texture (PTM, HSH)
//! or a photograph set (.lp), the light carried into each triangle's texture
//! space by M (SPEC §7).

use anyhow::{bail, Context, Result};
use clap::Args;
use std::path::{Path, PathBuf};
use texspace::{FrameOptions, Mode, NormalScale, Status};
use texspace_render::{render, sheet, Camera, FrameSource, Light, Mesh, PhotoKey, PhotoSet, RenderOptions, Scene, Selection, Shader};
use texspace_rti::{Limits, RelightableTexture};

use crate::relight_camera::{default_view_direction, fit_camera, len, projected_extent, rotate_about, sub};

/// Default most `--turntable` frames (raise with `TEXSPACE_MAX_FRAMES`).
pub const DEFAULT_MAX_FRAMES: usize = 3600;
/// Most `--samples` per axis.
pub const MAX_SAMPLES: u32 = 16;
/// Largest coordinate magnitude rendered: the frames are computed in `f32`
/// on texel-scaled texture coordinates, and beyond this their products of
/// edge vectors leave its range (spot scaled to 3e9 already has degenerate
/// triangles).
pub const MAX_COORDINATE: f32 = 1e9;

/// `texspace relight`.
#[derive(Args, Debug)]
pub struct RelightArgs {
    /// Mesh file (.obj, .ply, .gltf, .glb; glTF texture coordinates are
    /// flipped to V up), or the word `quad`: a flat quad with the texture's
    /// aspect ratio in the z = 0 plane, normal +z, seen straight down by an
    /// orthographic camera (for flat RTI files).
    pub mesh: String,
    /// glTF: apply the node transforms (world space), one copy of each mesh
    /// per node instance, as `frames --world` does (default: each mesh once,
    /// in its own local space).
    #[arg(long)]
    pub world: bool,
    /// The texture: a .ptm or HSH .rti file, a relight/OpenLIME directory or its
    /// info.json, or a .lp photograph set (photograph selection).
    #[arg(long, required_unless_present = "normal_map", conflicts_with = "normal_map")]
    pub texture: Option<PathBuf>,
    /// glTF only, instead of --texture: shade with the material's normal
    /// texture through the file's own TANGENT (`B = cross(N, T)·w`, as glTF
    /// viewers do), base colour from the material.
    #[arg(long, conflicts_with_all = ["smooth", "orthonormal"])]
    pub normal_map: bool,
    /// With --normal-map: a white base colour instead of the material's.
    #[arg(long, requires = "normal_map")]
    pub white: bool,
    /// Direction towards a directional light, world space (default 1,1,1.41:
    /// azimuth 45°, elevation 45°).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true, conflicts_with = "point_light")]
    pub light: Option<[f32; 3]>,
    /// Position of a point light, world space.
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub point_light: Option<[f32; 3]>,
    /// Camera position x,y,z (default: from the front, a little right and
    /// above, at the distance that fits the whole mesh in the image with a
    /// 5 % margin; for `quad`, above it).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub camera: Option<[f32; 3]>,
    /// Point the camera looks at (default: the centre of the mesh's bounds).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub target: Option<[f32; 3]>,
    /// Camera up direction (default 0,1,0; for `quad` 0,1,0 too).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub up: Option<[f32; 3]>,
    /// Vertical field of view in degrees (perspective), in (0, 180).
    #[arg(long, default_value_t = 40.0, allow_hyphen_values = true)]
    pub fov: f32,
    /// Orthographic camera covering the mesh (default for `quad`).
    #[arg(long)]
    pub ortho: bool,
    /// Normal-scale rule: estimate, lower, upper, arithmetic, geometric,
    /// harmonic, isotropic, or a fixed positive number.
    #[arg(long, default_value = "estimate", value_parser = crate::frames::parse_rule, allow_hyphen_values = true)]
    pub rule: NormalScale,
    /// Multiplier on the rule's b/a (bump depth: larger, shorter shadows).
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub depth: f64,
    /// direction (M, the paper's) or vector (B).
    #[arg(long, default_value = "direction", value_parser = parse_mode)]
    pub mode: Mode,
    /// Per-vertex frames interpolated across triangles (texspace::vertex).
    #[arg(long, conflicts_with = "orthonormal")]
    pub smooth: bool,
    /// The naive orthonormal tangent frame (TBN) instead of M, for comparison.
    #[arg(long)]
    pub orthonormal: bool,
    /// Image size WxH (default: 640 on the long side, shaped like the
    /// mesh's view (from 1:2 to 2:1); for `quad`, the texture's size up to
    /// 1024).
    #[arg(long, value_parser = parse_size)]
    pub size: Option<(u32, u32)>,
    /// Supersampling per axis (1..=16).
    #[arg(long, default_value_t = 2)]
    pub samples: u32,
    /// Photograph sets: nearest photograph or a blend of the nearest three.
    #[arg(long, default_value = "nearest", value_parser = parse_blend)]
    pub blend: Selection,
    /// Photograph sets: select by the camera direction instead of the light
    /// (view-dependent texture mapping).
    #[arg(long)]
    pub by_view: bool,
    /// Render N light azimuths (turning the light about the up axis, at its
    /// elevation) into a labelled contact sheet at --out (N at most 3600,
    /// raise with TEXSPACE_MAX_FRAMES; all frames together at most
    /// TEXSPACE_MAX_PIXELS pixels).
    #[arg(long)]
    pub turntable: Option<usize>,
    /// With --turntable: also write the frames as an animated GIF.
    #[arg(long)]
    pub gif: Option<PathBuf>,
    /// Threads (default: all cores; the image is the same).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output PNG.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn parse_vec3(s: &str) -> Result<[f32; 3], String> {
    let v: Vec<f32> = s.split(',').map(|x| x.trim().parse::<f32>()).collect::<Result<_, _>>().map_err(|e| format!("{s:?}: {e}"))?;
    match v[..] {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok([x, y, z]),
        _ => Err(format!("{s:?}: expected three finite numbers x,y,z")),
    }
}

pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(|| format!("{s:?}: expected WxH"))?;
    let w: u32 = w.trim().parse().map_err(|_| format!("{s:?}: bad width"))?;
    let h: u32 = h.trim().parse().map_err(|_| format!("{s:?}: bad height"))?;
    if w == 0 || h == 0 || w > 8192 || h > 8192 {
        return Err(format!("{s:?}: width and height must be 1..=8192"));
    }
    Ok((w, h))
}

fn parse_mode(s: &str) -> Result<Mode, String> {
    s.parse()
}

fn parse_blend(s: &str) -> Result<Selection, String> {
    match s {
        "nearest" | "1" => Ok(Selection::Nearest),
        "three" | "3" | "blend" => Ok(Selection::BlendThree),
        _ => Err(format!("{s:?}: expected nearest or three")),
    }
}

/// A loaded texture of either kind.
pub enum Texture {
    Rti(RelightableTexture),
    Photos(PhotoSet),
    /// A glTF material's normal map (`--normal-map`).
    Normal(texspace_render::NormalMapped),
}

/// The input limits: `TEXSPACE_MAX_PIXELS` or the default.
pub fn limits() -> Result<Limits> {
    Limits::from_env().map_err(anyhow::Error::msg)
}

impl Texture {
    /// Opens a texture within `limits`; notes on how a `.lp` named its
    /// photographs go to stderr.
    pub fn open(path: &Path, limits: &Limits) -> Result<Texture> {
        if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("lp")) {
            let (set, notes) = PhotoSet::from_lp_with(path, limits).map_err(anyhow::Error::msg).with_context(|| format!("photograph set {}", path.display()))?;
            for n in notes {
                eprintln!("note: {n}");
            }
            return Ok(Texture::Photos(set));
        }
        Ok(Texture::Rti(RelightableTexture::open_with(path, limits).with_context(|| format!("texture {}", path.display()))?))
    }
    pub fn shader(&self) -> &dyn Shader {
        match self {
            Texture::Rti(t) => t,
            Texture::Photos(p) => p,
            Texture::Normal(n) => n,
        }
    }
    pub fn size(&self) -> (u32, u32) {
        match self {
            Texture::Rti(t) => (t.width(), t.height()),
            Texture::Photos(p) => p.size(),
            Texture::Normal(n) => n.albedo.dimensions(),
        }
    }
}

/// Reads a mesh file into the renderer's mesh (V up); `world`: glTF node
/// transforms applied (texspace_mesh's `ReadOptions::world`).
pub fn load_mesh(path: &Path, world: bool) -> Result<Mesh> {
    let gltf = path.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"));
    let opts = texspace_mesh::ReadOptions { flip_v: gltf, world, ..Default::default() };
    let m = texspace_mesh::read_mesh(path, &opts).with_context(|| format!("mesh {}", path.display()))?;
    if m.indices.is_empty() {
        bail!("mesh {}: no triangles", path.display());
    }
    let mesh = Mesh { positions: m.positions, uvs: m.uvs, indices: m.indices };
    check_coordinates(&mesh, path)?;
    Ok(mesh)
}

/// Refuses positions that are not finite or too large to render (see
/// [`MAX_COORDINATE`]), naming the first such vertex.
pub(crate) fn check_coordinates(mesh: &Mesh, path: &Path) -> Result<()> {
    for (i, p) in mesh.positions.iter().enumerate() {
        if !p.iter().all(|c| c.is_finite()) {
            bail!("mesh {}: vertex {i} is at {p:?}: coordinates must be finite", path.display());
        }
        if p.iter().any(|c| c.abs() > MAX_COORDINATE) {
            bail!("mesh {}: vertex {i} is at {p:?}: coordinates too large to render (at most {MAX_COORDINATE:e} in magnitude; scale the mesh down)", path.display());
        }
    }
    Ok(())
}

/// `TEXSPACE_MAX_FRAMES` or [`DEFAULT_MAX_FRAMES`].
fn max_frames() -> Result<usize> {
    match std::env::var("TEXSPACE_MAX_FRAMES") {
        Err(_) => Ok(DEFAULT_MAX_FRAMES),
        Ok(s) => match s.trim().parse::<usize>() {
            Ok(n) if n > 0 => Ok(n),
            _ => bail!("TEXSPACE_MAX_FRAMES={s:?}: expected a positive integer"),
        },
    }
}

/// A light direction given on the command line: finite and non-zero (the
/// wording of `frames`).
fn check_direction(what: &str, d: [f32; 3]) -> Result<()> {
    if !d.iter().all(|c| c.is_finite()) || d.iter().all(|&c| c == 0.0) {
        bail!("{what} is {:?}: a light direction must be finite and non-zero", d.map(f64::from));
    }
    Ok(())
}

/// `texspace relight`.
pub fn run(a: &RelightArgs) -> Result<()> {
    if !(a.depth.is_finite() && a.depth > 0.0) {
        bail!("--depth must be a positive number, got {}", a.depth);
    }
    if a.threads == Some(0) {
        bail!("--threads must be at least 1");
    }
    if a.turntable == Some(0) {
        bail!("--turntable needs at least one frame");
    }
    if let Some(n) = a.turntable {
        let max = max_frames()?;
        if n > max {
            bail!("--turntable {n}: more than {max} frames (raise the limit with TEXSPACE_MAX_FRAMES)");
        }
    }
    if !(a.fov > 0.0 && a.fov < 180.0) {
        bail!("--fov must be in (0, 180) degrees, got {}", a.fov);
    }
    if !(1..=MAX_SAMPLES).contains(&a.samples) {
        bail!("--samples must be 1..={MAX_SAMPLES}, got {}", a.samples);
    }
    if let Some(d) = a.light {
        check_direction("--light", d)?;
    }
    let limits = limits()?;
    if a.gif.is_some() && a.turntable.is_none() {
        bail!("--gif needs --turntable N");
    }
    // Outputs checked against each other and the inputs before any reading.
    let mut outs = vec![("--out", a.out.as_path())];
    outs.extend(a.gif.as_deref().map(|g| ("--gif", g)));
    let mut ins: Vec<&Path> = a.texture.iter().map(PathBuf::as_path).collect();
    if a.mesh != "quad" {
        ins.push(Path::new(&a.mesh));
    }
    let mut outputs = crate::output::Outputs::plan(&outs, &ins)?;
    let is_quad = a.mesh == "quad";
    if a.normal_map && (is_quad || a.mode != Mode::Direction) {
        bail!("--normal-map renders a glTF mesh through its own TANGENT: not with the quad or --mode vector");
    }
    let normal = if a.normal_map { Some(crate::relight_normal::load(Path::new(&a.mesh), a.world, a.white, &limits)?) } else { None };
    let (mut texture, normal) = match (normal, &a.texture) {
        (Some(n), _) => (Texture::Normal(n.shader), Some((n.mesh, n.frames))),
        (None, Some(t)) => (Texture::open(t, &limits)?, None),
        (None, None) => bail!("--texture or --normal-map is needed"),
    };
    if let Texture::Photos(p) = &mut texture {
        p.selection = a.blend;
        p.key = if a.by_view { PhotoKey::View } else { PhotoKey::Light };
    }
    let (tw, th) = texture.size();
    if is_quad && a.world {
        bail!("--world applies to glTF meshes, not to the built-in quad");
    }
    let (mesh, normal_frames) = match normal {
        Some((m, f)) => (m, Some(f)),
        None => (if is_quad { Mesh::quad(tw as f32 / th as f32, 1.0) } else { load_mesh(Path::new(&a.mesh), a.world)? }, None),
    };

    let (lo, hi) = mesh.bounds();
    let centre = [0, 1, 2].map(|k| 0.5 * (lo[k] + hi[k]));
    let radius = (0.5 * len(sub(hi, lo))).max(1e-6);
    let upv = a.up.unwrap_or([0.0, 1.0, 0.0]);
    // The default view, when the camera is ours (its direction decides the
    // default image shape).
    let view_dir = (!is_quad && a.camera.is_none()).then(|| default_view_direction(&mesh.positions, upv, 4.0 / 3.0));
    let size = a.size.unwrap_or_else(|| {
        if is_quad {
            let k = (1024.0 / tw.max(th) as f32).min(1.0);
            (((tw as f32 * k).round() as u32).max(1), ((th as f32 * k).round() as u32).max(1))
        } else {
            // 640 on the long side, the mesh's projected aspect (within 1:2 .. 2:1).
            let (w, h) = view_dir.map_or((4.0, 3.0), |d| projected_extent(&mesh.positions, d, upv));
            let r = if w > 0.0 && h > 0.0 { (w / h).clamp(0.5, 2.0) } else { 4.0 / 3.0 };
            if r >= 1.0 {
                (640, ((640.0 / r).round() as u32).max(1))
            } else {
                (((640.0 * r).round() as u32).max(1), 640)
            }
        }
    });
    // Everything the outputs will hold, before rendering.
    let frames = a.turntable.unwrap_or(1) as u64;
    let held = (size.0 as u64 * size.1 as u64).saturating_mul((a.samples as u64).pow(2)).max((size.0 as u64 * size.1 as u64).saturating_mul(frames));
    if held > limits.max_pixels {
        bail!(
            "{}×{} pixels{}{} is {held} pixels, more than the limit of {} (raise it with TEXSPACE_MAX_PIXELS)",
            size.0,
            size.1,
            if a.samples > 1 { format!(" × {}² samples", a.samples) } else { String::new() },
            if frames > 1 { format!(" (or × {frames} frames)") } else { String::new() },
            limits.max_pixels
        );
    }
    let aspect = size.0 as f32 / size.1 as f32;
    let use_ortho = a.ortho || (is_quad && a.camera.is_none());
    let (eye, target, fitted_height) = match a.camera {
        Some(eye) => (eye, a.target.unwrap_or(centre), 2.0 * radius),
        None if is_quad => {
            let t = a.target.unwrap_or(centre);
            ([t[0], t[1], t[2] + 4.0 * radius], t, (hi[1] - lo[1]).max((hi[0] - lo[0]) / aspect))
        }
        None => {
            let d = view_dir.unwrap_or_else(|| default_view_direction(&mesh.positions, upv, aspect));
            fit_camera(&mesh.positions, d, upv, a.fov, aspect, use_ortho, a.target)
        }
    };
    let camera = if use_ortho {
        Camera::orthographic(eye, target, upv, fitted_height)
    } else {
        Camera::perspective(eye, target, upv, a.fov)
    };

    let frame = FrameOptions { rule: a.rule, depth: a.depth, mode: a.mode };
    let grid = texture.shader().texel_grid();
    let (mesh, vframes) = if a.smooth {
        if a.mode != Mode::Direction {
            bail!("--smooth averages the rows of M: use it with --mode direction");
        }
        let (m, f) = mesh.with_vertex_frames(grid, &frame, a.threads)?;
        (m, Some(f))
    } else {
        (mesh, normal_frames)
    };
    let frames = match (&vframes, a.orthonormal) {
        (Some(f), _) => FrameSource::PerVertex(f),
        (None, true) => FrameSource::Orthonormal,
        (None, false) => FrameSource::PerTriangle,
    };
    let opts = RenderOptions { frame, frames, samples: a.samples, background: [0.08, 0.08, 0.09], cull_back_faces: false, threads: a.threads };
    // The turntable's axis: +z for the quad (its normal), else the camera's up.
    let axis = if is_quad { [0.0, 0.0, 1.0] } else { let l = len(upv); upv.map(|c| c / l) };
    let base = match (a.light, a.point_light) {
        (_, Some(p)) => Light::Point(p),
        (Some(d), None) => Light::Directional(d),
        (None, None) => Light::Directional(if is_quad { [1.0, 1.0, 1.4142] } else { [0.6, 0.9, 1.0] }),
    };
    let shader = texture.shader();
    let draw = |light: Light| -> Result<texspace_render::Render> {
        Ok(render(&Scene { mesh: &mesh, camera, light, shader }, size.0, size.1, &opts)?)
    };
    match a.turntable {
        None => {
            let r = draw(base)?;
            outputs.write_path(&a.out, |p| sheet::save_png(&r.to_rgb8(), p).map_err(|e| anyhow::anyhow!("writing {e}")))?;
            outputs.commit()?;
            report(&r, &mesh, &a.out);
        }
        Some(n) => {
            let mut cells = Vec::with_capacity(n);
            let mut labels = Vec::with_capacity(n);
            for i in 0..n {
                let ang = 2.0 * std::f32::consts::PI * i as f32 / n as f32;
                let light = match base {
                    Light::Directional(d) => Light::Directional(rotate_about(d, axis, ang)),
                    Light::Point(p) => Light::Point([0, 1, 2].map(|k| target[k] + rotate_about(sub(p, target), axis, ang)[k])),
                };
                cells.push(draw(light)?.to_rgb8());
                labels.push(format!("+{:.0}", ang.to_degrees()));
            }
            let cols = (n as f64).sqrt().ceil() as usize;
            let cols = cols.max(1);
            let mut sheet_cells = Vec::with_capacity(n);
            for (c, l) in cells.iter().zip(&labels) {
                let mut c = c.clone();
                let scale = if c.width() >= 200 { 2 } else { 1 };
                sheet::draw_text(&mut c, 6, 6, l, [240, 240, 230], scale);
                sheet_cells.push(c);
            }
            let title = format!("LIGHT TURNTABLE, {} RULE", a.rule.name());
            let img = sheet::contact_sheet(&sheet_cells, cols, &[], &[], &title);
            outputs.write_path(&a.out, |p| sheet::save_png(&img, p).map_err(|e| anyhow::anyhow!("writing {e}")))?;
            if let Some(g) = &a.gif {
                outputs.write_path(g, |p| sheet::write_gif(p, &cells, 120).map_err(anyhow::Error::msg))?;
            }
            outputs.commit()?;
            outln!("wrote {} ({n} light azimuths about {:?}, {}×{} each)", a.out.display(), axis, size.0, size.1);
            if let Some(g) = &a.gif {
                outln!("wrote {} ({n} frames)", g.display());
            }
        }
    }
    Ok(())
}

fn report(r: &texspace_render::Render, mesh: &Mesh, out: &Path) {
    let covered: Vec<usize> = (0..r.coverage.len()).filter(|&i| r.coverage[i] > 0.0).collect();
    let mean_lw = covered.iter().map(|&i| r.light_w[i] as f64).sum::<f64>() / covered.len().max(1) as f64;
    let bad = r.status.iter().filter(|s| **s != Status::OK).count();
    outln!(
        "wrote {} ({}×{}, {} triangles, {bad} degenerate; {:.1}% of pixels covered; mean texture-space light elevation {:.1}°)",
        out.display(),
        r.width,
        r.height,
        mesh.indices.len(),
        100.0 * covered.len() as f64 / r.coverage.len().max(1) as f64,
        mean_lw.clamp(-1.0, 1.0).asin().to_degrees()
    );
}
