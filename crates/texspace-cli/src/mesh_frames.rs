//! Mesh files in (glTF, OBJ, PLY through `texspace-mesh`), progress bars,
//! and the glTF writer path of `texspace frames MESH --out F.glb`.

use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use std::io::{IsTerminal, Read};
use std::path::Path;
use std::time::Duration;
use texspace::vertex::{self, VConvention, VertexFrames};
use texspace::{BatchOptions, MeshView, Summary};
use texspace_mesh::{AttributeValues, CustomAttribute, ExtraAttributes, Format, Mesh, ReadOptions};

/// A mesh read from a file, with what the CLI needs to know about it.
pub struct LoadedMesh {
    pub mesh: Mesh,
    pub format: Format,
}

impl LoadedMesh {
    /// glTF stores V pointing down; OBJ and PLY up.
    pub fn v_down(&self) -> bool {
        self.format == Format::Gltf
    }
}

fn bar_target() -> ProgressDrawTarget {
    if std::io::stderr().is_terminal() {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    }
}

/// A progress bar on stderr (hidden when stderr is not a terminal).
pub fn progress_bar(msg: &str, unit: &str) -> ProgressBar {
    let pb = ProgressBar::with_draw_target(Some(0), bar_target());
    let tmpl = format!("{{msg}} [{{bar:40}}] {{pos}}/{{len}} {unit} ({{eta}})");
    if let Ok(style) = ProgressStyle::with_template(&tmpl) {
        pb.set_style(style.progress_chars("=> "));
    }
    pb.set_message(msg.to_string());
    pb
}

/// A spinner on stderr for a step without a known length (hidden when
/// stderr is not a terminal).
pub fn spinner(msg: String) -> ProgressBar {
    let pb = ProgressBar::with_draw_target(None, bar_target());
    if let Ok(style) = ProgressStyle::with_template("{spinner} {msg} ({elapsed})") {
        pb.set_style(style);
    }
    pb.set_message(msg);
    pb.enable_steady_tick(Duration::from_millis(120));
    pb
}

/// Read a mesh file with a progress bar. Errors name the file and what is
/// wrong (the mesh crate's messages).
pub fn load(path: &Path, flip_v: bool, world: bool) -> Result<LoadedMesh> {
    let mut head = [0u8; 8];
    let n = std::fs::File::open(path)
        .and_then(|mut f| f.read(&mut head))
        .with_context(|| format!("{}: cannot open", path.display()))?;
    let format = texspace_mesh::detect_format(&head[..n], path).with_context(|| {
        format!("{}: unknown mesh format (expected .obj, .ply, .gltf or .glb, or use --positions/--uvs for .npy arrays)", path.display())
    })?;
    let unit = if format == Format::Gltf { "primitives" } else { "bytes" };
    let pb = progress_bar(&format!("reading {}", path.display()), unit);
    let cb = |done: u64, total: u64| {
        pb.set_length(total);
        pb.set_position(done);
    };
    let opts = ReadOptions { flip_v, world, progress: Some(&cb) };
    let mesh = texspace_mesh::read_mesh(path, &opts);
    pb.finish_and_clear();
    let mesh = mesh.map_err(anyhow::Error::new)?;
    if mesh.indices.is_empty() {
        bail!("no faces found in {}", path.display());
    }
    for w in &mesh.warnings {
        eprintln!("warning: {w}");
    }
    Ok(LoadedMesh { mesh, format })
}

fn unit3(v: [f32; 3]) -> Option<[f32; 3]> {
    // In f64 the squares of f32 values neither overflow nor underflow: no
    // need for `hypot`'s care (or its cost).
    let d = v.map(|c| c as f64);
    let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    if l > 1e-30 && l.is_finite() {
        Some(v.map(|c| (c as f64 / l) as f32))
    } else {
        None
    }
}

/// The re-indexed mesh of per-vertex frames, with glTF TANGENT and the
/// `_TEXSPACE_*` attributes, ready for the writer.
pub struct GltfOutput {
    pub mesh: Mesh,
    pub extra: ExtraAttributes,
    pub frames: VertexFrames<f32>,
    pub summary: Summary,
}

/// texspace's per-vertex frames of a mesh with what glTF output writes
/// per output vertex: NORMAL and TANGENT.
pub struct VertexOutput {
    pub frames: VertexFrames<f32>,
    pub summary: Summary,
    pub normals: Vec<[f32; 3]>,
    pub tangents: Vec<[f32; 4]>,
}

/// The per-vertex frames of `mesh` (texture coordinates in glTF's V-down
/// convention) with NORMAL and TANGENT per output vertex, without a
/// re-indexed copy of the mesh.
pub fn vertex_output(mesh: &Mesh, opts: &BatchOptions) -> Result<VertexOutput> {
    let view = MeshView { positions: &mesh.positions, uvs: &mesh.uvs, indices: Some(&mesh.indices) };
    // Corners pool across input vertices only where position, UV and the
    // file's normal are all equal (as MikkTSpace welds), so a hard edge the
    // file's normals draw stays split.
    let pooling = vertex::Pooling { position_ids: Some(&mesh.position_ids), normals: mesh.normals.as_deref() };
    let (vf, summary) = vertex::vertex_frames_with(&view, &pooling, opts)?;
    let r = |i: &u32| *i as usize;
    // NORMAL: the file's (renormalised), else area-weighted over welded
    // positions (smooth across seams); zero ones replaced by the latter.
    // Output vertex k copies input vertex remap[k] and the triangles are
    // the same, in the same order, over the same welded positions, so its
    // area-weighted normal is its input vertex's (computed only when needed).
    let smooth = || {
        let s = mesh.area_weighted_normals();
        vf.remap.par_iter().map(|i| s[r(i)]).collect::<Vec<_>>()
    };
    let given: Option<Vec<Option<[f32; 3]>>> = mesh.normals.as_ref().map(|g| vf.remap.par_iter().map(|i| unit3(g[r(i)])).collect());
    let normals: Vec<[f32; 3]> = match given {
        Some(g) if g.par_iter().all(Option::is_some) => g.par_iter().map(|n| n.unwrap_or_default()).collect(),
        Some(g) => g.into_iter().zip(smooth()).map(|(n, s)| n.unwrap_or(s)).collect(),
        None => smooth(),
    };
    let tangents = vf.tangents(Some(&normals), VConvention::Down);
    Ok(VertexOutput { frames: vf, summary, normals, tangents })
}

/// The `_TEXSPACE_*` attributes of [`vertex_output`]'s frames (moved out of them).
pub fn texspace_attributes(vf: &mut VertexFrames<f32>) -> Vec<CustomAttribute> {
    vec![
        CustomAttribute { name: "_TEXSPACE_DPDS".into(), values: AttributeValues::Vec3(std::mem::take(&mut vf.dpds)) },
        CustomAttribute { name: "_TEXSPACE_DPDT".into(), values: AttributeValues::Vec3(std::mem::take(&mut vf.dpdt)) },
        CustomAttribute { name: "_TEXSPACE_NORMAL_SCALE".into(), values: AttributeValues::Scalar(std::mem::take(&mut vf.normal_scale)) },
    ]
}

/// Build the output mesh. `mesh` must carry texture coordinates in glTF's
/// V-down convention (the caller converts OBJ and PLY input).
pub fn gltf_output(mesh: &Mesh, opts: &BatchOptions) -> Result<GltfOutput> {
    let v = vertex_output(mesh, opts)?;
    let vf = v.frames;
    let r = |i: &u32| *i as usize;
    let out = Mesh {
        positions: vf.remap.iter().map(|i| mesh.positions[r(i)]).collect(),
        uvs: vf.remap.iter().map(|i| mesh.uvs[r(i)]).collect(),
        normals: Some(v.normals),
        tangents: None,
        indices: vf.indices.clone(),
        position_ids: vf.remap.iter().map(|i| mesh.position_ids[r(i)]).collect(),
        primitives: mesh.primitives.clone(),
        warnings: Vec::new(),
    };
    let mut rows = VertexFrames { dpds: vf.dpds.clone(), dpdt: vf.dpdt.clone(), normal_scale: vf.normal_scale.clone(), ..VertexFrames::default() };
    let extra = ExtraAttributes { tangents: Some(v.tangents), custom: texspace_attributes(&mut rows) };
    Ok(GltfOutput { mesh: out, extra, frames: vf, summary: v.summary })
}

/// Stage `.glb` or `.gltf` (embedded buffer) by the extension in
/// `outputs` (written when the caller commits), with an OBJ's material
/// when given.
pub fn write_gltf(
    path: &Path,
    mesh: &Mesh,
    extra: &ExtraAttributes,
    material: Option<&texspace_mesh::ObjMaterial>,
    outputs: &mut crate::output::Outputs,
) -> Result<()> {
    let pb = spinner(format!("writing {}", path.display()));
    let r = texspace_mesh::gltf_bytes_with_material(path, mesh, extra, material)
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))
        .and_then(|b| outputs.bytes(path, &b));
    pb.finish_and_clear();
    r
}

/// The material of an OBJ file (its .mtl), with a note of what was found.
pub fn obj_material(path: &Path, format: Format) -> Result<Option<texspace_mesh::ObjMaterial>> {
    if format != Format::Obj {
        return Ok(None);
    }
    let bytes = std::fs::read(path).with_context(|| format!("{}: cannot read", path.display()))?;
    let m = texspace_mesh::read_obj_material(path, &bytes)?;
    if let Some(m) = &m {
        let name = |p: &Option<std::path::PathBuf>| p.as_ref().and_then(|p| p.file_name()).map_or("none".to_string(), |n| n.to_string_lossy().into_owned());
        eprintln!(
            "note: {}: material '{}' written as glTF (base colour map {}, normal map {})",
            path.display(),
            m.name,
            name(&m.diffuse_map),
            name(&m.normal_map)
        );
        m.notes.iter().for_each(|n| eprintln!("note: {n}"));
    }
    Ok(m)
}

/// `Some(true)` for `.glb`, `Some(false)` for `.gltf`, `None` otherwise.
pub fn is_gltf_path(path: &Path) -> Option<bool> {
    match path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).as_deref() {
        Some("glb") => Some(true),
        Some("gltf") => Some(false),
        _ => None,
    }
}

/// Refuse outputs the mesh writer cannot take.
pub fn check_writable(mesh: &Mesh, path: &Path) -> Result<()> {
    if mesh.indices.is_empty() {
        bail!("{}: the mesh has no triangles; there is nothing to write", path.display());
    }
    Ok(())
}
