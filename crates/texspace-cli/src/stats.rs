//! `texspace stats MESH`: what a UV layout does, triangle by triangle, as
//! text, JSON and pictures.

use crate::mesh_frames::{self, LoadedMesh};
use anyhow::Result;
use clap::Args;
use serde_json::{json, Value};
use std::path::PathBuf;
use texspace::{analysis::ISOTROPY_TOLERANCE, batch, MeshView, NormalScale, TriangleAnalysis};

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

/// Nearest-rank percentiles of `v` (sorted in place); empty gives zeros.
pub fn percentiles(v: &mut [f64]) -> Vec<f64> {
    v.sort_by(|a, b| a.total_cmp(b));
    PERCENTILES
        .iter()
        .map(|&p| {
            if v.is_empty() {
                0.0
            } else {
                let i = ((p / 100.0) * (v.len() - 1) as f64).round() as usize;
                v[i.min(v.len() - 1)]
            }
        })
        .collect()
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

/// Per-triangle facts the report and the pictures share.
pub struct TriangleFacts {
    pub analysis: Vec<TriangleAnalysis<f64>>,
    /// Twice the UV area, |Δ|.
    pub uv_area2: Vec<f64>,
    /// UV area below the near-degenerate threshold.
    pub near_degenerate: Vec<bool>,
}

/// Analyse every triangle (f64), the status and `Δ < 0` of each decided
/// in `precision` (the counts of [`crate::counts`]).
pub fn facts(m: &texspace_mesh::Mesh, near: f64, threads: Option<usize>, precision: crate::frames::Precision) -> Result<TriangleFacts> {
    let p: Vec<[f64; 3]> = m.positions.iter().map(|p| p.map(f64::from)).collect();
    let c: Vec<[f64; 2]> = m.uvs.iter().map(|c| c.map(f64::from)).collect();
    let view = MeshView { positions: &p, uvs: &c, indices: Some(&m.indices) };
    let mut analysis = batch::analyze_all(&view, ISOTROPY_TOLERANCE, threads)?;
    if precision == crate::frames::Precision::F32 {
        let view32 = MeshView { positions: &m.positions, uvs: &m.uvs, indices: Some(&m.indices) };
        let a32 = batch::analyze_all(&view32, ISOTROPY_TOLERANCE, threads)?;
        for (a, b) in analysis.iter_mut().zip(&a32) {
            // f64 has the numbers only where it finds the triangle ok (a
            // triangle degenerate in f64 and not in f32 has not been seen:
            // f32's threshold is 5e8 times coarser).
            if a.status.is_ok() {
                a.status = b.status;
                a.mirrored = b.mirrored;
            }
        }
    }
    let uv_area2: Vec<f64> = m
        .indices
        .iter()
        .map(|t| {
            let [a, b, d] = t.map(|i| c[i as usize]);
            ((b[0] - a[0]) * (d[1] - b[1]) - (d[0] - b[0]) * (b[1] - a[1])).abs()
        })
        .collect();
    let mut sorted = uv_area2.clone();
    let median = percentiles(&mut sorted)[4];
    let near_degenerate = uv_area2.iter().map(|&a| a < near * median).collect();
    Ok(TriangleFacts { analysis, uv_area2, near_degenerate })
}

/// The report as JSON (the text form is printed from it).
pub fn report(path: &std::path::Path, loaded: &LoadedMesh, f: &TriangleFacts, args: &StatsArgs) -> Value {
    let m = &loaded.mesh;
    let a = &f.analysis;
    let t = a.len();
    let ok: Vec<&TriangleAnalysis<f64>> = a.iter().filter(|x| x.status.is_ok()).collect();
    let counts = crate::counts::Counts::from_statuses(a.iter().map(|x| (x.status, x.mirrored)));
    let mirrored = counts.mirrored;
    let isotropic = ok.iter().filter(|x| x.isotropic).count();
    let frac = |n: usize, d: usize| if d == 0 { 0.0 } else { n as f64 / d as f64 };
    // No ok triangle: every percentile is null ("n/a"), not 0.
    let pct = |mut v: Vec<f64>| {
        let empty = v.is_empty();
        let p = percentiles(&mut v);
        let mut o = serde_json::Map::new();
        for (q, x) in PERCENTILES.iter().zip(p) {
            o.insert(format!("p{}", *q as u32), if empty { Value::Null } else { json!(x) });
        }
        Value::Object(o)
    };
    let mut rules = serde_json::Map::new();
    for (name, r) in RULES {
        rules.insert(name.into(), pct(ok.iter().map(|x| x.normal_scales.get(r)).collect()));
    }
    let topo = m.topology();
    let mut sorted = f.uv_area2.clone();
    let median_area = percentiles(&mut sorted)[4] / 2.0;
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
        "mirrored_fraction": frac(mirrored, ok.len()),
        "mirrored_if_v_flipped": ok.len() - mirrored,
        "isotropic": isotropic,
        "isotropic_fraction": frac(isotropic, ok.len()),
        "anisotropy": pct(ok.iter().map(|x| x.anisotropy).collect()),
        "normal_scale": Value::Object(rules),
        "edges": topo.edges,
        "uv_seam_edges": topo.uv_seam_edges.len(),
        "boundary_edges": topo.boundary_edges.len(),
        "non_manifold_edges": topo.non_manifold_edges.len(),
        "median_uv_area": median_area,
        "near_degenerate_threshold": args.near_degenerate,
        "near_degenerate_uv": f.near_degenerate.iter().filter(|&&b| b).count(),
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
    let f = facts(&loaded.mesh, args.near_degenerate, args.threads, args.precision)?;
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
