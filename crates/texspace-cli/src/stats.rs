//! `texspace stats MESH`: what a UV layout does, triangle by triangle, as
//! text, JSON and pictures.

use crate::mesh_frames::{self, LoadedMesh};
use anyhow::Result;
use clap::Args;
use serde_json::{json, Value};
use std::path::PathBuf;
use crate::counts::Counts;
use texspace::{analysis::ISOTROPY_TOLERANCE, analyze_scales, batch, BatchOptions, MeshView, NormalScale, Real, Status};

/// `texspace stats`.
#[derive(Args, Debug)]
pub struct StatsArgs {
    /// A mesh file: glTF (.gltf, .glb), Wavefront OBJ or PLY.
    pub mesh: PathBuf,
    /// Replace every texture coordinate v by 1 − v first (mirrored and
    /// non-mirrored swap).
    #[arg(long)]
    pub flip_v: bool,
    /// glTF: apply the node transforms (world space).
    #[arg(long)]
    pub world: bool,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Write PNG pictures into this directory: anisotropy histogram, UV
    /// layout and mesh coloured by anisotropy and by status.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// A UV triangle is near-degenerate when its area is below this
    /// fraction of the median UV area.
    #[arg(long, default_value_t = 1e-3)]
    pub near_degenerate: f64,
    /// Threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Precision in which degenerate triangles (and so the ok and mirrored
    /// counts) are decided: f32, as `texspace frames` does on mesh files,
    /// or f64. Anisotropy and b/a are computed in f64 either way.
    #[arg(long, value_enum, default_value = "f32")]
    pub precision: crate::frames::Precision,
}

/// Percentiles reported for every distribution.
pub const PERCENTILES: [f64; 9] = [0.0, 1.0, 5.0, 25.0, 50.0, 75.0, 95.0, 99.0, 100.0];

/// Nearest-rank [`PERCENTILES`] of `v` (the values a sort gives, found
/// without reordering `v`: [`crate::ranks`]); empty gives zeros.
pub fn percentiles(v: &[f64]) -> Vec<f64> {
    crate::ranks::percentiles_of(v, &PERCENTILES).unwrap_or_else(|| vec![0.0; PERCENTILES.len()])
}

const RULES: [(&str, NormalScale); 7] = [
    ("estimate", NormalScale::Estimate),
    ("lower", NormalScale::Lower),
    ("upper", NormalScale::Upper),
    ("arithmetic", NormalScale::Arithmetic),
    ("geometric", NormalScale::Geometric),
    ("harmonic", NormalScale::Harmonic),
    ("isotropic", NormalScale::Isotropic),
];

/// What the report and the pictures know of one triangle.
#[derive(Clone, Copy, Debug, Default)]
pub struct Fact {
    /// Decided in the chosen precision by the batch engine of `texspace frames`.
    pub status: Status,
    /// `Δ < 0` in the chosen precision (false when not ok).
    pub mirrored: bool,
    /// Eq. 16–17 in f64.
    pub isotropic: bool,
    /// `sqrt(l0/l1)` in f64.
    pub anisotropy: f64,
}

/// Per-triangle facts the report and the pictures share, and the
/// whole-mesh figures computed from them.
pub struct TriangleFacts {
    /// Per triangle (empty unless asked for: the pictures need them).
    pub analysis: Vec<Fact>,
    /// Per triangle: UV area below the near-degenerate threshold (empty
    /// unless asked for).
    pub near_degenerate: Vec<bool>,
    /// The statuses and `Δ < 0` counted.
    pub counts: crate::counts::Counts,
    /// Ok triangles passing the isotropy test (Eq. 16–17).
    pub isotropic: usize,
    /// Triangles whose UV area is below the near-degenerate threshold.
    pub near_degenerate_count: usize,
    /// The nearest-rank median of twice the UV area, |Δ|, over every triangle.
    pub median_uv_area2: f64,
    /// [`PERCENTILES`] of the anisotropy, then of `b/a` under each of
    /// [`RULES`] (f64), over the ok triangles; `None` when none is ok.
    pub distributions: Vec<Option<Vec<f64>>>,
    /// The edge topology over welded positions.
    pub topology: texspace_mesh::Topology,
}

/// Triangles per task: the batch engine's statuses of a task and its f64
/// analysis run on one thread, while the scratch frames are in cache.
const TASK: usize = 1 << 14;

/// The statuses of triangles `first..first + st.len()` from the batch
/// engine (the one `texspace frames` runs, so both commands count alike),
/// on the calling thread, through `buf` (the frames are not kept).
fn decide<S: Real>(view: &MeshView<S>, first: usize, buf: &mut Vec<[[S; 3]; 3]>, st: &mut [Status]) -> Result<()> {
    buf.resize(st.len(), [[S::from_f64(0.0); 3]; 3]);
    let opts = BatchOptions { threads: Some(1), ..Default::default() };
    batch::frames_range(view, &opts, first, &mut buf[..st.len()], st)?;
    Ok(())
}

/// `Δ < 0` as the kernel computes it, in `S`.
fn mirrored_as<S: Real>(c: [[f32; 2]; 3]) -> bool {
    let c = c.map(|v| v.map(|x| S::from_f64(f64::from(x))));
    let d0 = [c[1][0] - c[0][0], c[1][1] - c[0][1]];
    let d1 = [c[2][0] - c[1][0], c[2][1] - c[1][1]];
    d0[0] * d1[1] - d1[0] * d0[1] < S::from_f64(0.0)
}

/// One task's outputs: per-triangle facts and the keys of the nine
/// distributions: the anisotropy and each rule's `b/a` (absent where the
/// triangle is not ok), and twice the UV area.
struct Task<'a> {
    first: usize,
    len: usize,
    /// Where the facts go (`None`: only counted).
    facts: Option<&'a mut [Fact]>,
    columns: Vec<&'a mut [u64]>,
}

/// Analyse every triangle (f64), the status and `Δ < 0` of each decided
/// in `precision` (the counts of [`crate::counts`]) by the batch engine,
/// with the edge topology alongside and the distributions' percentiles.
/// `per_triangle`: keep [`TriangleFacts::analysis`] and
/// [`TriangleFacts::near_degenerate`] (else only their counts).
pub fn facts(m: &texspace_mesh::Mesh, near: f64, threads: Option<usize>, precision: crate::frames::Precision, per_triangle: bool) -> Result<TriangleFacts> {
    use crate::frames::Precision;
    use rayon::prelude::*;
    let t = m.indices.len();
    let wide = match precision {
        Precision::F32 => None,
        Precision::F64 => Some((m.positions.iter().map(|v| v.map(f64::from)).collect::<Vec<_>>(), m.uvs.iter().map(|v| v.map(f64::from)).collect::<Vec<_>>())),
    };
    let mut analysis = if per_triangle { vec![Fact::default(); t] } else { Vec::new() };
    let mut fact_chunks = analysis.chunks_mut(TASK);
    // The distributions as order-preserving keys ([`crate::ranks::key`]).
    let mut columns: Vec<Vec<u64>> = (0..=RULES.len() + 1).map(|_| vec![0; t]).collect();
    let mut col_chunks: Vec<_> = columns.iter_mut().map(|c| c.chunks_mut(TASK)).collect();
    let tasks: Vec<Task> = (0..t.div_ceil(TASK))
        .map(|i| Task {
            first: i * TASK,
            len: TASK.min(t - i * TASK),
            facts: fact_chunks.next(),
            columns: col_chunks.iter_mut().map(|c| c.next().expect("as long")).collect(),
        })
        .collect();
    drop((col_chunks, fact_chunks));
    type Bufs = (Vec<[[f32; 3]; 3]>, Vec<[[f64; 3]; 3]>, Vec<Status>, Vec<Fact>);
    use crate::ranks::{key, Extent};
    let run = |task: Task, bufs: &mut Bufs| -> Result<([Extent; RULES.len() + 2], Counts, usize)> {
        let n = task.len;
        let st = &mut bufs.2;
        st.resize(n, Status::OK);
        match &wide {
            None => decide(&MeshView { positions: &m.positions, uvs: &m.uvs, indices: Some(&m.indices) }, task.first, &mut bufs.0, &mut st[..n])?,
            Some((p, c)) => decide(&MeshView { positions: p, uvs: c, indices: Some(&m.indices) }, task.first, &mut bufs.1, &mut st[..n])?,
        }
        let Task { first, facts, mut columns, .. } = task;
        let facts = match facts {
            Some(f) => f,
            None => {
                bufs.3.resize(n, Fact::default());
                &mut bufs.3[..n]
            }
        };
        let mut ext = [Extent::default(); RULES.len() + 2];
        for i in 0..n {
            let tri = m.indices[first + i];
            let c32 = tri.map(|v| m.uvs[v as usize]);
            let p = tri.map(|v| m.positions[v as usize].map(f64::from));
            let c = c32.map(|v| v.map(f64::from));
            let a = analyze_scales(&p, &c, ISOTROPY_TOLERANCE);
            // f64 has the numbers only where it finds the triangle ok (a
            // triangle degenerate in f64 and not in f32 has not been seen:
            // f32's threshold is 5e8 times coarser).
            let status = if a.status.is_ok() { st[i] } else { a.status };
            let ok = status.is_ok();
            let mirrored = ok
                && match precision {
                    Precision::F32 => mirrored_as::<f32>(c32),
                    Precision::F64 => mirrored_as::<f64>(c32),
                };
            facts[i] = Fact { status, mirrored, isotropic: a.isotropic, anisotropy: a.anisotropy };
            let [x, y, z] = c;
            let uv_area2 = ((y[0] - x[0]) * (z[1] - y[1]) - (z[0] - y[0]) * (y[1] - x[1])).abs();
            let mut values = [a.anisotropy; RULES.len() + 1];
            for (v, (_, r)) in values[1..].iter_mut().zip(RULES) {
                *v = a.normal_scales.get(r);
            }
            let mut put = |j: usize, k: u64| {
                columns[j][i] = k;
                ext[j].add(k);
            };
            if ok {
                values.iter().enumerate().for_each(|(j, &x)| put(j, key(x)));
            } else {
                (0..values.len()).for_each(|j| put(j, crate::ranks::ABSENT));
            }
            put(RULES.len() + 1, key(uv_area2));
        }
        let counts = Counts::from_statuses(facts.iter().map(|f| (f.status, f.mirrored)));
        let isotropic = facts.iter().filter(|f| f.status.is_ok() && f.isotropic).count();
        Ok((ext, counts, isotropic))
    };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads.unwrap_or(0)).build()?;
    // The topology (one thread) beside the analysis (the others, and this
    // one once the topology is done).
    let (topology, ext) = pool.install(|| rayon::join(|| m.topology(), || tasks.into_par_iter().map_init(Default::default, |b, task| run(task, b)).collect::<Result<Vec<_>>>()));
    drop(wide);
    // Each task's range of each distribution, and the whole's.
    let per_task = ext?;
    let counts = per_task.iter().fold(Counts::default(), |a, b| a.merge(&b.1));
    let isotropic = per_task.iter().map(|b| b.2).sum();
    let blocks: Vec<_> = per_task.into_iter().map(|b| b.0).collect();
    let ext = blocks.iter().fold([Extent::default(); RULES.len() + 2], |a, b| std::array::from_fn(|j| a[j].merge(b[j])));
    let mut distributions: Vec<Option<Vec<f64>>> = pool.install(|| {
        columns
            .par_iter()
            .zip(ext)
            .enumerate()
            .map(|(j, (c, e))| {
                let at: &[f64] = if j <= RULES.len() { &PERCENTILES } else { &[50.0] };
                let b: Vec<Extent> = blocks.iter().map(|b| b[j]).collect();
                crate::ranks::percentiles_of_blocks(c, e, &b, TASK, at)
            })
            .collect()
    });
    let median_uv_area2 = distributions.pop().flatten().map_or(0.0, |p| p[0]);
    // Below the threshold: keys order as the values do.
    let below = key(near * median_uv_area2);
    let areas = &columns[RULES.len() + 1];
    let near_degenerate_count = areas.iter().filter(|&&k| k < below).count();
    let near_degenerate = if per_triangle { areas.iter().map(|&k| k < below).collect() } else { Vec::new() };
    drop(columns);
    Ok(TriangleFacts { analysis, near_degenerate, counts, isotropic, near_degenerate_count, median_uv_area2, distributions, topology })
}

/// The report as JSON (the text form is printed from it).
pub fn report(path: &std::path::Path, loaded: &LoadedMesh, f: &TriangleFacts, args: &StatsArgs) -> Value {
    let m = &loaded.mesh;
    let counts = &f.counts;
    let t = counts.triangles;
    let ok = counts.ok;
    let mirrored = counts.mirrored;
    let isotropic = f.isotropic;
    let frac = |n: usize, d: usize| if d == 0 { 0.0 } else { n as f64 / d as f64 };
    let topo = &f.topology;
    // No ok triangle: every percentile is null ("n/a"), not 0.
    let pct = |p: &Option<Vec<f64>>| {
        let mut o = serde_json::Map::new();
        for (i, q) in PERCENTILES.iter().enumerate() {
            o.insert(format!("p{}", *q as u32), p.as_ref().map_or(Value::Null, |p| json!(p[i])));
        }
        Value::Object(o)
    };
    let aniso = pct(&f.distributions[0]);
    let mut rules = serde_json::Map::new();
    for ((name, _), p) in RULES.iter().zip(&f.distributions[1..]) {
        rules.insert((*name).into(), pct(p));
    }
    let median_area = f.median_uv_area2 / 2.0;
    json!({
        "file": path.display().to_string(),
        "format": format!("{:?}", loaded.format).to_lowercase(),
        "v_convention": if loaded.v_down() != args.flip_v { "down (as stored in glTF)" } else { "up" },
        "flip_v": args.flip_v,
        "vertices": m.vertex_count(),
        "triangles": t,
        "precision": args.precision.name(),
        "status": {
            "ok": counts.ok,
            "degenerate_positions": counts.positions_only,
            "degenerate_uvs": counts.uvs_only,
            "degenerate_both": counts.both,
            "non_finite": counts.non_finite,
            "out_of_range": counts.out_of_range,
        },
        "mirrored": mirrored,
        "mirrored_fraction": frac(mirrored, ok),
        "mirrored_if_v_flipped": ok - mirrored,
        "isotropic": isotropic,
        "isotropic_fraction": frac(isotropic, ok),
        "anisotropy": aniso,
        "normal_scale": Value::Object(rules),
        "edges": topo.edges,
        "uv_seam_edges": topo.uv_seam_edges.len(),
        "boundary_edges": topo.boundary_edges.len(),
        "non_manifold_edges": topo.non_manifold_edges.len(),
        "median_uv_area": median_area,
        "near_degenerate_threshold": args.near_degenerate,
        "near_degenerate_uv": f.near_degenerate_count,
    })
}

fn fmt_pct(v: &Value) -> String {
    if v["p50"].is_null() {
        return "n/a (no ok triangle)".into();
    }
    PERCENTILES
        .iter()
        .map(|q| format!("p{}={:.4}", *q as u32, v[format!("p{}", *q as u32)].as_f64().unwrap_or(0.0)))
        .collect::<Vec<_>>()
        .join("  ")
}

/// The text form of [`report`].
pub fn text(r: &Value) -> String {
    let u = |k: &str| r[k].as_u64().unwrap_or(0);
    let s = |k: &str| r["status"][k].as_u64().unwrap_or(0);
    let mut o = String::new();
    o += &format!("{} ({}, V {})\n", r["file"].as_str().unwrap_or(""), r["format"].as_str().unwrap_or(""), r["v_convention"].as_str().unwrap_or(""));
    o += &format!("  vertices              {}\n  triangles             {}\n", u("vertices"), u("triangles"));
    o += &format!(
        "  status ({})          {} ok, {} degenerate positions only, {} degenerate uvs only, {} both, {} non-finite, {} out of range (exclusive: they add up to the triangles)\n",
        r["precision"].as_str().unwrap_or(""),
        s("ok"),
        s("degenerate_positions"),
        s("degenerate_uvs"),
        s("degenerate_both"),
        s("non_finite"),
        s("out_of_range")
    );
    o += &format!(
        "  mirrored (Δ < 0)      {} ({:.2} % of ok; {} with V flipped)\n",
        u("mirrored"),
        100.0 * r["mirrored_fraction"].as_f64().unwrap_or(0.0),
        u("mirrored_if_v_flipped")
    );
    o += &format!("  isotropic             {} ({:.2} % of ok)\n", u("isotropic"), 100.0 * r["isotropic_fraction"].as_f64().unwrap_or(0.0));
    o += &format!(
        "  edges                 {} ({} UV seam, {} boundary, {} non-manifold)\n",
        u("edges"),
        u("uv_seam_edges"),
        u("boundary_edges"),
        u("non_manifold_edges")
    );
    o += &format!(
        "  near-degenerate UV    {} (UV area < {} of the median {:.3e})\n",
        u("near_degenerate_uv"),
        r["near_degenerate_threshold"],
        r["median_uv_area"].as_f64().unwrap_or(0.0)
    );
    o += &format!("  anisotropy sqrt(l0/l1)\n    {}\n", fmt_pct(&r["anisotropy"]));
    o += "  b/a by rule\n";
    for (name, _) in RULES {
        o += &format!("    {name:<10} {}\n", fmt_pct(&r["normal_scale"][name]));
    }
    o
}

/// Run `texspace stats`.
pub fn run(args: &StatsArgs) -> Result<()> {
    if args.threads == Some(0) {
        anyhow::bail!("--threads must be at least 1");
    }
    if !(args.near_degenerate.is_finite() && args.near_degenerate >= 0.0) {
        anyhow::bail!("--near-degenerate must be a non-negative number, got {}", args.near_degenerate);
    }
    // The pictures' folder made and every picture checked before reading.
    let plot = match &args.plot {
        Some(dir) => {
            if dir.exists() && !dir.is_dir() {
                anyhow::bail!("--plot {}: not a folder", dir.display());
            }
            std::fs::create_dir_all(dir).map_err(|e| anyhow::anyhow!("--plot {}: cannot create the folder: {e}", dir.display()))?;
            let paths = crate::plot::paths(dir, &args.mesh);
            let out = crate::output::Outputs::plan(&paths.iter().map(|p| ("--plot", p.as_path())).collect::<Vec<_>>(), &[args.mesh.as_path()])?;
            Some((paths, out))
        }
        None => None,
    };
    let loaded = mesh_frames::load(&args.mesh, args.flip_v, args.world)?;
    let f = facts(&loaded.mesh, args.near_degenerate, args.threads, args.precision, args.plot.is_some())?;
    let r = report(&args.mesh, &loaded, &f, args);
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&r)?);
    } else {
        out!("{}", text(&r));
    }
    if let Some((paths, mut out)) = plot {
        let v_down = loaded.v_down() != args.flip_v;
        crate::plot::all(&mut out, &paths, &args.mesh, &loaded.mesh, &f, v_down)?;
        out.commit()?;
        for p in paths {
            eprintln!("wrote {}", p.display());
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The selection gives what a full sort gives, with duplicates, signed
    /// zeros and every length up to a few hundred.
    #[test]
    fn percentiles_equal_those_of_a_sort() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut rand = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        for n in (1..300).chain([1000, 4097]) {
            let v: Vec<f64> = (0..n)
                .map(|_| match rand() % 5 {
                    0 => 0.0,
                    1 => -0.0,
                    2 => (rand() % 7) as f64,
                    _ => (rand() % 1_000_000) as f64 * 1e-3 - 300.0,
                })
                .collect();
            let mut sorted = v.clone();
            sorted.sort_by(|a, b| a.total_cmp(b));
            let want: Vec<u64> = PERCENTILES.iter().map(|&p| sorted[(((p / 100.0) * (n - 1) as f64).round() as usize).min(n - 1)].to_bits()).collect();
            let got: Vec<u64> = percentiles(&v).iter().map(|x| x.to_bits()).collect();
            assert_eq!(got, want, "n = {n}");
        }
        assert_eq!(percentiles(&[]), vec![0.0; PERCENTILES.len()]);
    }
}
