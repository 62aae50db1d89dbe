//! `texspace frames`: per-triangle matrices (and light directions) from
//! `.npy` arrays.

use crate::npy::{self, FloatArray};
use crate::output::Outputs;
use anyhow::{bail, Context, Result};
use clap::Args;
use std::path::PathBuf;
use texspace::batch;
use crate::mesh_frames;
use texspace::vertex::{self, VertexStatus};
use texspace::{BatchOptions, FrameOptions, Lights, MeshView, Mode, NormalScale, Real, Status, Summary};

/// Floating-point precision of the computation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Precision {
    F32,
    F64,
}

/// Options shared by every command that computes frames.
#[derive(Args, Debug, Clone)]
pub struct FrameArgs {
    /// Normal-scale rule: estimate, lower, upper, arithmetic, geometric,
    /// harmonic, isotropic, or a fixed positive number.
    #[arg(long, default_value = "estimate", value_parser = parse_rule, allow_hyphen_values = true)]
    pub rule: NormalScale,
    /// Multiplier on the rule's b/a (bump depth control).
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub depth: f64,
    /// direction: M = (B⁻¹)ᵀ, the paper's matrix for light and view
    /// directions; vector: B, directions carried as tangent vectors.
    #[arg(long, default_value = "direction", value_parser = parse_mode)]
    pub mode: Mode,
    /// Threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
}

/// A rule name or a fixed b/a. A fixed b/a is a length (world units per
/// unit of texture coordinate, the third row's (b/a)·n̂): zero, negative
/// (which would turn the normal inwards) or non-finite is refused with
/// that reason.
pub fn parse_rule(s: &str) -> Result<NormalScale, String> {
    if let Ok(k) = s.trim().parse::<f64>() {
        if !(k.is_finite() && k > 0.0) {
            return Err(format!(
                "{k}: a fixed normal scale b/a is a length (world units per unit of texture coordinate) and must be a positive finite number; a negative one would point the normal into the surface"
            ));
        }
    }
    s.parse().map_err(|e: texspace::ParseRuleError| e.to_string())
}

fn parse_mode(s: &str) -> Result<Mode, String> {
    s.parse()
}

impl FrameArgs {
    pub fn batch_options(&self) -> Result<BatchOptions> {
        if !(self.depth.is_finite() && self.depth > 0.0) {
            bail!("--depth must be a positive number, got {}", self.depth);
        }
        if self.threads == Some(0) {
            bail!("--threads must be at least 1");
        }
        Ok(BatchOptions { frame: FrameOptions { rule: self.rule, depth: self.depth, mode: self.mode }, threads: self.threads, ..Default::default() })
    }
}

/// Per triangle or per vertex.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Per {
    Triangle,
    Vertex,
}

/// `texspace frames`.
#[derive(Args, Debug)]
pub struct FramesArgs {
    /// A mesh file: glTF (.gltf, .glb), Wavefront OBJ or PLY. Triangles in
    /// file order, texture coordinates exactly as stored (glTF's V points
    /// down, OBJ's and PLY's up). Instead of --positions/--uvs.
    #[arg(required_unless_present = "positions", conflicts_with_all = ["positions", "uvs", "indices"])]
    pub mesh: Option<PathBuf>,
    /// (V, 3) float32 or float64 vertex positions.
    #[arg(long, requires = "uvs")]
    pub positions: Option<PathBuf>,
    /// (V, 2) texture coordinates, one per position.
    #[arg(long, requires = "positions")]
    pub uvs: Option<PathBuf>,
    /// (T, 3) vertex indices of any integer type; without it, positions and
    /// uvs hold consecutive vertex triples (3T rows).
    #[arg(long)]
    pub indices: Option<PathBuf>,
    /// Replace every texture coordinate v by 1 − v before computing: ∂p/∂t
    /// (the second row) changes sign, Δ changes sign (mirrored and
    /// non-mirrored swap); ∂p/∂s and b/a are unchanged.
    #[arg(long)]
    pub flip_v: bool,
    /// glTF: apply the node transforms (world space), one copy of each mesh
    /// per node instance.
    #[arg(long)]
    pub world: bool,
    /// triangle: one M per triangle; vertex: angle-weighted per-vertex M,
    /// split at mirror boundaries and re-indexed (see --remap,
    /// --indices-out). glTF output is always per vertex.
    #[arg(long, value_enum)]
    pub per: Option<Per>,
    #[command(flatten)]
    pub frame: FrameArgs,
    /// Precision of the computation and outputs (default: that of the
    /// positions; mesh files are float32).
    #[arg(long, value_enum)]
    pub precision: Option<Precision>,
    /// Write (T, 3, 3) row-major matrices here (per vertex: (V', 3, 3) with
    /// rows ∂p/∂s, ∂p/∂t, (b/a)·n̂). A .glb or .gltf name writes glTF
    /// instead (mesh input only): a glTF input comes back whole with TANGENT
    /// added (see --tangent); OBJ/PLY input becomes a new glTF with NORMAL,
    /// TANGENT and the OBJ's material.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// glTF output: which TANGENT. keep: a primitive's own TANGENT stays, the
    /// others get MikkTSpace's (as glTF assumes and bakers use); mikktspace:
    /// MikkTSpace for all; texspace: texspace's per-vertex frames, with the
    /// _TEXSPACE_DPDS, _TEXSPACE_DPDT, _TEXSPACE_NORMAL_SCALE attributes.
    #[arg(long, value_enum, default_value_t = crate::gltf_tangents::Tangent::Keep)]
    pub tangent: crate::gltf_tangents::Tangent,
    /// Write status codes here: per triangle (T,) uint8 (0 ok, 1 degenerate
    /// positions, 2 degenerate uvs, 3 both, 4 non-finite input, 8 out of
    /// range); per vertex (V',) uint8 bits (0 ok, 1 borrowed from
    /// non-degenerate neighbours, 2 fallback, 4 split at a mirror boundary).
    #[arg(long)]
    pub status: Option<PathBuf>,
    /// Per vertex: write (V',) uint32, the input vertex each output vertex copies.
    #[arg(long)]
    pub remap: Option<PathBuf>,
    /// Per vertex: write (T, 3) uint32 triangle indices over the output vertices.
    #[arg(long)]
    pub indices_out: Option<PathBuf>,
    /// Per vertex: write (V',) int8, the sign of Δ (+1, or −1 for mirrored).
    #[arg(long)]
    pub signs: Option<PathBuf>,
    /// (N, 3) positional-space light directions.
    #[arg(long, requires = "out_lights")]
    pub lights: Option<PathBuf>,
    /// Treat --lights as light positions (point lights, direction from each
    /// triangle's centroid, or from each vertex per vertex) instead of directions.
    #[arg(long, requires = "lights")]
    pub point_lights: bool,
    /// Write (T, N, 3) unit texture-space light directions here ((V', N, 3) per vertex).
    #[arg(long, requires = "lights")]
    pub out_lights: Option<PathBuf>,
}

/// The one-line summary of a batch ([`crate::counts`]: exclusive parts,
/// the precision they were decided in).
pub fn describe(s: &Summary, precision: &str) -> String {
    crate::counts::Counts::from_summary(s).line(precision)
}

impl Precision {
    pub fn name(self) -> &'static str {
        match self {
            Precision::F32 => "f32",
            Precision::F64 => "f64",
        }
    }
}

fn flat3<S: Copy>(v: &[S]) -> &[[S; 3]] {
    let (chunks, rest) = v.as_chunks::<3>();
    debug_assert!(rest.is_empty());
    chunks
}

fn flat2<S: Copy>(v: &[S]) -> &[[S; 2]] {
    let (chunks, rest) = v.as_chunks::<2>();
    debug_assert!(rest.is_empty());
    chunks
}

/// Vertex coordinates: `.npy` arrays, or a mesh file's (float32, used as
/// they are: not copied for an f32 computation).
enum Coords {
    Arrays { positions: FloatArray, uvs: FloatArray },
    Mesh { positions: Vec<[f32; 3]>, uvs: Vec<[f32; 2]> },
}

impl Coords {
    fn is_f64(&self) -> bool {
        matches!(self, Coords::Arrays { positions, .. } if positions.is_f64())
    }
    fn f32(&self) -> (std::borrow::Cow<'_, [f32]>, std::borrow::Cow<'_, [f32]>) {
        match self {
            Coords::Arrays { positions, uvs } => (positions.to_f32().into(), uvs.to_f32().into()),
            Coords::Mesh { positions, uvs } => (positions.as_flattened().into(), uvs.as_flattened().into()),
        }
    }
    fn f64(&self) -> (Vec<f64>, Vec<f64>) {
        match self {
            Coords::Arrays { positions, uvs } => (positions.to_f64(), uvs.to_f64()),
            Coords::Mesh { positions, uvs } => {
                (positions.as_flattened().iter().map(|&x| x as f64).collect(), uvs.as_flattened().iter().map(|&x| x as f64).collect())
            }
        }
    }
}

/// Adds the counts of `b` to `a`.
fn add_summary(a: &mut Summary, b: &Summary) {
    a.triangles += b.triangles;
    a.ok += b.ok;
    a.degenerate_positions += b.degenerate_positions;
    a.degenerate_uvs += b.degenerate_uvs;
    a.non_finite += b.non_finite;
    a.out_of_range += b.out_of_range;
    a.mirrored += b.mirrored;
}

/// Triangles per call when frames are streamed to a file: 9 MiB of f32
/// frames, in cache for the writer (below the core's streaming-store size).
const STREAM_TRIANGLES: usize = 1 << 18;

struct Inputs {
    source: PathBuf,
    coords: Coords,
    indices: Option<Vec<[u32; 3]>>,
    position_ids: Option<Vec<u32>>,
    lights: Option<FloatArray>,
}

fn run_typed<S: Real + crate::output::NpyElem>(
    args: &FramesArgs,
    inp: &Inputs,
    (pos, uv): (&[S], &[S]),
    outputs: &mut Outputs,
    conv: impl Fn(&FloatArray) -> Vec<S>,
) -> Result<Summary> {
    let opts = args.frame.batch_options()?;
    let mesh = MeshView { positions: flat3(pos), uvs: flat2(uv), indices: inp.indices.as_deref() };
    let t = mesh.triangle_count().map_err(|e| anyhow::anyhow!("{}: {e}", inp.source.display()))?;
    if args.per == Some(Per::Vertex) {
        return run_vertex(args, inp, &mesh, &conv, outputs);
    }
    let mut summary = None;
    if args.out.is_some() || args.status.is_some() || args.lights.is_none() {
        // Computed a bounded range at a time and streamed to the file (the
        // whole (T, 3, 3) array is never held).
        let mut st = vec![Status::OK; t];
        let mut m = vec![[[S::from_f64(0.0); 3]; 3]; t.min(STREAM_TRIANGLES)];
        let mut total = Summary::default();
        let mut pass = |sink: &mut dyn FnMut(&[S]) -> Result<()>| -> Result<()> {
            for first in (0..t).step_by(STREAM_TRIANGLES) {
                let n = (t - first).min(STREAM_TRIANGLES);
                let s = batch::frames_range(&mesh, &opts, first, &mut m[..n], &mut st[first..first + n])?;
                add_summary(&mut total, &s);
                sink(m[..n].as_flattened().as_flattened())?;
            }
            Ok(())
        };
        match &args.out {
            Some(p) => outputs.npy_stream::<S>(p, &[t as u64, 3, 3], |w| pass(&mut |v| w.extend(v)))?,
            None => pass(&mut |_| Ok(()))?,
        }
        summary = Some(total);
        if let Some(p) = &args.status {
            let codes: Vec<u8> = st.iter().map(|s| s.0).collect();
            outputs.npy(p, &[t as u64], &codes)?;
        }
    }
    if let (Some(lp), Some(op)) = (&inp.lights, &args.out_lights) {
        let lv = conv(lp);
        let ls = flat3(&lv);
        let n = ls.len();
        let mut out = vec![[S::from_f64(0.0); 3]; t * n];
        let mut st = vec![Status::OK; t];
        let which = if args.point_lights { Lights::Point(ls) } else { Lights::Directional(ls) };
        let s = batch::lights(&mesh, &opts, which, &mut out, &mut st).map_err(|e| anyhow::anyhow!("{}: {e}", lp.path.display()))?;
        summary.get_or_insert(s);
        outputs.npy(op, &[t as u64, n as u64, 3], out.as_flattened())?;
    }
    Ok(summary.unwrap_or_default())
}

fn run_vertex<S: Real + crate::output::NpyElem>(
    args: &FramesArgs,
    inp: &Inputs,
    mesh: &MeshView<S>,
    conv: &impl Fn(&FloatArray) -> Vec<S>,
    outputs: &mut Outputs,
) -> Result<Summary> {
    let opts = args.frame.batch_options()?;
    let (vf, summary) = vertex::vertex_frames(mesh, inp.position_ids.as_deref(), &opts)
        .map_err(|e| anyhow::anyhow!("{}: {e}", inp.source.display()))?;
    let v = vf.len() as u64;
    if let Some(p) = &args.out {
        let flat: Vec<S> = (0..vf.len()).flat_map(|k| vf.matrix(k)).flatten().collect();
        outputs.npy(p, &[v, 3, 3], &flat)?;
    }
    if let Some(p) = &args.status {
        outputs.npy(p, &[v], &vf.status.iter().map(|s| s.0).collect::<Vec<u8>>())?;
    }
    if let Some(p) = &args.remap {
        outputs.npy(p, &[v], &vf.remap)?;
    }
    if let Some(p) = &args.indices_out {
        let flat: Vec<u32> = vf.indices.iter().flatten().copied().collect();
        outputs.npy(p, &[vf.indices.len() as u64, 3], &flat)?;
    }
    if let Some(p) = &args.signs {
        outputs.npy(p, &[v], &vf.sign)?;
    }
    if let (Some(lp), Some(op)) = (&inp.lights, &args.out_lights) {
        let lv = conv(lp);
        let ls = flat3(&lv);
        let n = ls.len();
        let mut out = vec![[S::from_f64(0.0); 3]; vf.len() * n];
        let which = if args.point_lights { Lights::Point(ls) } else { Lights::Directional(ls) };
        vertex::vertex_lights(&vf, mesh.positions, which, &mut out).map_err(|e| anyhow::anyhow!("{}: {e}", lp.path.display()))?;
        let flat: Vec<S> = out.iter().flatten().copied().collect();
        outputs.npy(op, &[v, n as u64, 3], &flat)?;
    }
    eprintln!("{}", describe_vertices(mesh.positions.len(), &vf));
    Ok(summary)
}

/// One line about a per-vertex result.
pub fn describe_vertices<S: Real>(input: usize, vf: &texspace::VertexFrames<S>) -> String {
    let count = |f: VertexStatus| vf.status.iter().filter(|s| s.contains(f)).count();
    format!(
        "{input} input vertices -> {} output vertices: {} split at a mirror boundary, {} borrowed from non-degenerate neighbours, {} fallback; {} mirrored (sign -1)",
        vf.len(),
        count(VertexStatus::SPLIT),
        count(VertexStatus::BORROWED),
        count(VertexStatus::FALLBACK),
        vf.sign.iter().filter(|&&s| s < 0).count()
    )
}

fn check_outputs(args: &FramesArgs) -> Result<Per> {
    let gltf_out = args.out.as_deref().and_then(mesh_frames::is_gltf_path).is_some();
    let per = match (args.per, gltf_out) {
        (Some(Per::Triangle), true) => bail!("--out {}: glTF output carries per-vertex frames; drop --per triangle", args.out.as_ref().unwrap().display()),
        (_, true) => Per::Vertex,
        (p, false) => p.unwrap_or(Per::Triangle),
    };
    if per == Per::Triangle {
        for (flag, given) in [("--remap", args.remap.is_some()), ("--indices-out", args.indices_out.is_some()), ("--signs", args.signs.is_some())] {
            if given {
                bail!("{flag} is a per-vertex output: add --per vertex");
            }
        }
    }
    if gltf_out {
        if args.mesh.is_none() {
            bail!("glTF output needs a mesh file as input (texspace frames MESH --out F.glb)");
        }
        if args.frame.mode != Mode::Direction {
            bail!("glTF output carries the rows of M: use --mode direction");
        }
        if args.out_lights.is_some() {
            bail!("--out-lights goes with .npy output, not glTF");
        }
        if args.precision == Some(Precision::F64) {
            bail!("glTF attributes are float32: drop --precision f64");
        }
    } else if per == Per::Vertex && args.frame.mode != Mode::Direction {
        bail!("--per vertex averages the rows of M: use --mode direction");
    }
    Ok(per)
}

/// v → 1 − v on a (N, 2) array.
fn flip_v(uvs: &mut FloatArray) {
    match &mut uvs.data {
        npy::Floats::F32(v) => v.iter_mut().skip(1).step_by(2).for_each(|x| *x = 1.0 - *x),
        npy::Floats::F64(v) => v.iter_mut().skip(1).step_by(2).for_each(|x| *x = 1.0 - *x),
    }
}

/// `texspace frames MESH --out F.glb|F.gltf`.
fn run_gltf(args: &FramesArgs, path: &std::path::Path, out: &std::path::Path, mut outputs: Outputs) -> Result<()> {
    use crate::gltf_tangents::{self, Tangent};
    let opts = args.frame.batch_options()?;
    // The format by the name or the first four bytes (not the whole file:
    // the reader reads it next).
    let gltf_in = mesh_frames::is_gltf_path(path).is_some() || {
        use std::io::Read;
        let mut head = Vec::with_capacity(4);
        std::fs::File::open(path).and_then(|f| f.take(4).read_to_end(&mut head)).is_ok()
            && texspace_mesh::detect_format(&head, path) == Some(texspace_mesh::Format::Gltf)
    };
    if gltf_in && !args.world {
        // The document written back whole, tangents added.
        if args.flip_v {
            bail!("--flip-v: glTF input keeps its own texture coordinates in glTF output; drop --flip-v");
        }
        for (flag, given) in [("--status", args.status.is_some()), ("--remap", args.remap.is_some()), ("--indices-out", args.indices_out.is_some()), ("--signs", args.signs.is_some())] {
            if given {
                bail!("{flag}: glTF input written as glTF keeps its own vertices (split only where tangents differ); per-vertex arrays go with `--per vertex --out F.npy`");
            }
        }
        gltf_tangents::run(path, out, args.tangent, &opts, &mut outputs)?;
        return outputs.commit();
    }
    let mut loaded = mesh_frames::load(path, args.flip_v, args.world)?;
    if !loaded.v_down() {
        // glTF's TEXCOORD_0 has V pointing down: convert OBJ/PLY coordinates,
        // and compute the frames on the coordinates as written.
        loaded.mesh.flip_v();
    }
    mesh_frames::check_writable(&loaded.mesh, out)?;
    let material = mesh_frames::obj_material(path, loaded.format)?;
    if args.tangent != Tangent::Texspace {
        // OBJ/PLY (or --world) carry no tangents to keep: MikkTSpace's.
        if [args.status.is_some(), args.remap.is_some(), args.indices_out.is_some(), args.signs.is_some()].contains(&true) {
            bail!("--status, --remap, --indices-out and --signs describe texspace's per-vertex frames: add --tangent texspace");
        }
        let (m, fallback) = gltf_tangents::mikktspace_mesh(&loaded.mesh);
        mesh_frames::write_gltf(out, &m, &texspace_mesh::ExtraAttributes::default(), material.as_ref(), &mut outputs)?;
        outputs.commit()?;
        eprintln!(
            "{}: MikkTSpace TANGENT for {} triangles, {} input vertices -> {} output vertices{}",
            out.display(),
            m.triangle_count(),
            loaded.mesh.vertex_count(),
            m.vertex_count(),
            if fallback > 0 { format!("; {fallback} corners of degenerate triangles got an arbitrary tangent") } else { String::new() }
        );
        return Ok(());
    }
    let g = mesh_frames::gltf_output(&loaded.mesh, &opts).with_context(|| format!("{}", path.display()))?;
    if let Some(p) = &args.status {
        outputs.npy(p, &[g.frames.len() as u64], &g.frames.status.iter().map(|s| s.0).collect::<Vec<u8>>())?;
    }
    if let Some(p) = &args.remap {
        outputs.npy(p, &[g.frames.len() as u64], &g.frames.remap)?;
    }
    if let Some(p) = &args.indices_out {
        let flat: Vec<u32> = g.frames.indices.iter().flatten().copied().collect();
        outputs.npy(p, &[g.frames.indices.len() as u64, 3], &flat)?;
    }
    if let Some(p) = &args.signs {
        outputs.npy(p, &[g.frames.len() as u64], &g.frames.sign)?;
    }
    mesh_frames::write_gltf(out, &g.mesh, &g.extra, material.as_ref(), &mut outputs)?;
    outputs.commit()?;
    eprintln!("{}", describe(&g.summary, "f32"));
    if !loaded.v_down() {
        let c = crate::counts::Counts::from_summary(&g.summary);
        eprintln!(
            "note: these counts are of the texture coordinates converted to glTF's V down (v -> 1 - v), the ones written; in {}'s own V-up coordinates (as `texspace stats` and .npy output count them) {} are mirrored",
            path.display(),
            c.ok - c.mirrored
        );
    }
    eprintln!("{}", describe_vertices(loaded.mesh.vertex_count(), &g.frames));
    Ok(())
}

/// Run `texspace frames`.
pub fn run(args: &FramesArgs) -> Result<()> {
    let per = check_outputs(args)?;
    let _ = per;
    let outputs = plan_outputs(args)?;
    if let Some(mp) = &args.mesh {
        if let Some(out) = args.out.as_deref().filter(|o| mesh_frames::is_gltf_path(o).is_some()) {
            return run_gltf(args, mp, out, outputs);
        }
        let loaded = mesh_frames::load(mp, args.flip_v, args.world)?;
        let m = loaded.mesh;
        let lights = args.lights.as_ref().map(|p| npy::read_floats(p, "lights", 3)).transpose()?;
        if args.out.is_none() && args.status.is_none() && args.out_lights.is_none() {
            eprintln!("note: no --out, --status or --out-lights given; computing and reporting only");
        }
        let inp = Inputs {
            source: mp.clone(),
            coords: Coords::Mesh { positions: m.positions, uvs: m.uvs },
            indices: Some(m.indices),
            position_ids: Some(m.position_ids),
            lights,
        };
        return finish(args, inp, outputs);
    }
    let (Some(ppath), Some(uvpath)) = (&args.positions, &args.uvs) else {
        bail!("give a mesh file, or --positions and --uvs");
    };
    let positions = npy::read_floats(ppath, "positions", 3)?;
    let mut uvs = npy::read_floats(uvpath, "uvs", 2)?;
    if args.flip_v {
        flip_v(&mut uvs);
    }
    if positions.rows != uvs.rows {
        bail!(
            "{} has {} rows but {} has {}: need one texture coordinate per vertex",
            ppath.display(),
            positions.rows,
            uvpath.display(),
            uvs.rows
        );
    }
    let indices = match &args.indices {
        Some(p) => Some(npy::read_indices(p, positions.rows)?),
        None => {
            if positions.rows % 3 != 0 {
                bail!(
                    "{}: without --indices the rows are consecutive vertex triples, but there are {} (not a multiple of 3)",
                    ppath.display(),
                    positions.rows
                );
            }
            None
        }
    };
    let lights = args.lights.as_ref().map(|p| npy::read_floats(p, "lights", 3)).transpose()?;
    if args.out.is_none() && args.status.is_none() && args.out_lights.is_none() {
        eprintln!("note: no --out, --status or --out-lights given; computing and reporting only");
    }
    let inp = Inputs { source: ppath.clone(), coords: Coords::Arrays { positions, uvs }, indices, position_ids: None, lights };
    finish(args, inp, outputs)
}

/// Every output checked against the others and the inputs before anything
/// is read.
fn plan_outputs(args: &FramesArgs) -> Result<Outputs> {
    let outs: Vec<(&str, &std::path::Path)> = [
        ("--out", &args.out),
        ("--status", &args.status),
        ("--remap", &args.remap),
        ("--indices-out", &args.indices_out),
        ("--signs", &args.signs),
        ("--out-lights", &args.out_lights),
    ]
    .into_iter()
    .filter_map(|(f, p)| p.as_deref().map(|p| (f, p)))
    .collect();
    let ins: Vec<&std::path::Path> = [&args.mesh, &args.positions, &args.uvs, &args.indices, &args.lights].into_iter().filter_map(|p| p.as_deref()).collect();
    Outputs::plan(&outs, &ins)
}

fn finish(args: &FramesArgs, inp: Inputs, mut outputs: Outputs) -> Result<()> {
    let precision = args.precision.unwrap_or(if inp.coords.is_f64() { Precision::F64 } else { Precision::F32 });
    let summary = match precision {
        Precision::F32 => {
            let (p, u) = inp.coords.f32();
            run_typed::<f32>(args, &inp, (&p, &u), &mut outputs, FloatArray::to_f32)
        }
        Precision::F64 => {
            let (p, u) = inp.coords.f64();
            run_typed::<f64>(args, &inp, (&p, &u), &mut outputs, FloatArray::to_f64)
        }
    }
    .context("texspace frames")?;
    outputs.commit()?;
    eprintln!("{}", describe(&summary, precision.name()));
    Ok(())
}
