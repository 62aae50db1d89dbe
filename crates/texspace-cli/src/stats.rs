//! `texspace stats MESH`: what a UV layout does, triangle by triangle, as
//! text, JSON and pictures.

use crate::mesh_frames::{self, LoadedMesh};
use anyhow::Result;
use clap::Args;
use serde_json::{json, Value};
use std::path::PathBuf;
use texspace::{analysis::ISOTROPY_TOLERANCE, analyze, batch, BatchOptions, MeshView, NormalScale, Real, Status};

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

/// Nearest-rank percentiles of `v` (reordered in place: each rank found
/// by selection on what lies above the previous one, O(n) rather than a
/// sort; the same values a sort gives); empty gives zeros.
pub fn percentiles(v: &mut [f64]) -> Vec<f64> {
    ranks(v, &PERCENTILES)
}

/// `f64::total_cmp`'s order as an integer key (and back): integer
/// comparisons select several times faster than `total_cmp`.
fn key(x: f64) -> i64 {
    let b = x.to_bits() as i64;
    b ^ (((b >> 63) as u64) >> 1) as i64
}

fn unkey(k: i64) -> f64 {
    f64::from_bits((k ^ (((k >> 63) as u64) >> 1) as i64) as u64)
}

/// Nearest-rank values of `v` at the ascending percentages `at`.
fn ranks(v: &mut [f64], at: &[f64]) -> Vec<f64> {
    if v.is_empty() {
        return vec![0.0; at.len()];
    }
    let n = v.len();
    let mut keys: Vec<i64> = v.iter().map(|&x| key(x)).collect();
    let idx: Vec<usize> = at.iter().map(|&p| (((p / 100.0) * (n - 1) as f64).round() as usize).min(n - 1)).collect();
    let mut out = vec![0i64; at.len()];
    select_ranks(&mut keys, 0, &idx, &mut out);
    out.into_iter().map(unkey).collect()
}

/// The values of rank `ranks[i]` (ascending, within `base..base + keys.len()`)
/// into `out[i]`: the middle rank selected first, then the ranks below it
/// in the part below and those above in the part above, so each selection
/// runs on a shrinking part (about 2.5 passes over the data for the nine
/// percentiles, against one sort).
fn select_ranks(keys: &mut [i64], base: usize, ranks: &[usize], out: &mut [i64]) {
    if ranks.is_empty() {
        return;
    }
    let mid = ranks.len() / 2;
    let m = ranks[mid] - base;
    let (lo, x, hi) = keys.select_nth_unstable(m);
    let x = *x;
    let below = ranks[..mid].iter().take_while(|&&r| r - base < m).count();
    let above = mid + 1 + ranks[mid + 1..].iter().take_while(|&&r| r - base == m).count();
    out[below..above].iter_mut().for_each(|o| *o = x);
    let (out_lo, rest) = out.split_at_mut(below);
    select_ranks(lo, base, &ranks[..below], out_lo);
    select_ranks(hi, base + m + 1, &ranks[above..], &mut rest[above - below..]);
}

/// The nearest-rank median.
fn median(v: &mut [f64]) -> f64 {
    ranks(v, &[50.0])[0]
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

/// Per-triangle facts the report and the pictures share.
pub struct TriangleFacts {
    pub analysis: Vec<Fact>,
    /// `b/a` under each of [`RULES`] (f64), of the ok triangles in order.
    pub scales: Vec<Vec<f64>>,
    /// Twice the UV area, |Δ|.
    pub uv_area2: Vec<f64>,
    /// UV area below the near-degenerate threshold.
    pub near_degenerate: Vec<bool>,
}

/// Triangles per call of the batch engine (bounded scratch for its frames).
const RANGE: usize = 1 << 16;

/// Every triangle's status from the batch engine (the one `texspace
/// frames` runs, so both commands count alike), a range at a time (the
/// frames themselves are not kept).
fn statuses<S: Real>(view: &MeshView<S>, t: usize, opts: &BatchOptions) -> Result<Vec<Status>> {
    let mut st = vec![Status::OK; t];
    let mut buf = vec![[[S::from_f64(0.0); 3]; 3]; t.min(RANGE)];
    for first in (0..t).step_by(RANGE) {
        let n = (t - first).min(RANGE);
        batch::frames_range(view, opts, first, &mut buf[..n], &mut st[first..first + n])?;
    }
    Ok(st)
}

/// Analyse every triangle (f64), the status and `Δ < 0` of each decided
/// in `precision` (the counts of [`crate::counts`]) by the batch engine.
pub fn facts(m: &texspace_mesh::Mesh, near: f64, threads: Option<usize>, precision: crate::frames::Precision) -> Result<TriangleFacts> {
    use rayon::prelude::*;
    let opts = BatchOptions { threads, ..Default::default() };
    let t = m.indices.len();
    let decided = match precision {
        crate::frames::Precision::F32 => statuses(&MeshView { positions: &m.positions, uvs: &m.uvs, indices: Some(&m.indices) }, t, &opts)?,
        crate::frames::Precision::F64 => {
            let p: Vec<[f64; 3]> = m.positions.iter().map(|v| v.map(f64::from)).collect();
            let c: Vec<[f64; 2]> = m.uvs.iter().map(|v| v.map(f64::from)).collect();
            statuses(&MeshView { positions: &p, uvs: &c, indices: Some(&m.indices) }, t, &opts)?
        }
    };
    // Δ < 0 as the kernel computes it, in the chosen precision.
    let mirrored_in = |tri: &[u32; 3]| -> bool {
        let c = tri.map(|i| m.uvs[i as usize]);
        match precision {
            crate::frames::Precision::F32 => {
                let d0 = [c[1][0] - c[0][0], c[1][1] - c[0][1]];
                let d1 = [c[2][0] - c[1][0], c[2][1] - c[1][1]];
                d0[0] * d1[1] - d1[0] * d0[1] < 0.0
            }
            crate::frames::Precision::F64 => {
                let c = c.map(|v| v.map(f64::from));
                let d0 = [c[1][0] - c[0][0], c[1][1] - c[0][1]];
                let d1 = [c[2][0] - c[1][0], c[2][1] - c[1][1]];
                d0[0] * d1[1] - d1[0] * d0[1] < 0.0
            }
        }
    };
    // The f64 analysis, triangle by triangle in parallel, kept compact.
    struct Row {
        fact: Fact,
        scales: [f64; 7],
        uv_area2: f64,
    }
    let row = |k: usize| -> Row {
        let tri = m.indices[k];
        let p = tri.map(|i| m.positions[i as usize].map(f64::from));
        let c = tri.map(|i| m.uvs[i as usize].map(f64::from));
        let a = analyze(&p, &c, ISOTROPY_TOLERANCE);
        // f64 has the numbers only where it finds the triangle ok (a
        // triangle degenerate in f64 and not in f32 has not been seen:
        // f32's threshold is 5e8 times coarser).
        let status = if a.status.is_ok() { decided[k] } else { a.status };
        let fact = Fact { status, mirrored: status.is_ok() && mirrored_in(&tri), isotropic: a.isotropic, anisotropy: a.anisotropy };
        let [x, y, z] = c;
        let uv_area2 = ((y[0] - x[0]) * (z[1] - y[1]) - (z[0] - y[0]) * (y[1] - x[1])).abs();
        Row { fact, scales: RULES.map(|(_, r)| a.normal_scales.get(r)), uv_area2 }
    };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads.unwrap_or(0)).build()?;
    let rows: Vec<Row> = pool.install(|| (0..t).into_par_iter().with_min_len(4096).map(row).collect());
    let analysis: Vec<Fact> = rows.iter().map(|r| r.fact).collect();
    let scales = (0..RULES.len()).map(|j| rows.iter().filter(|r| r.fact.status.is_ok()).map(|r| r.scales[j]).collect()).collect();
    let uv_area2: Vec<f64> = rows.iter().map(|r| r.uv_area2).collect();
    drop(rows);
    let mut sorted = uv_area2.clone();
    let median = median(&mut sorted);
    let near_degenerate = uv_area2.iter().map(|&a| a < near * median).collect();
    Ok(TriangleFacts { analysis, scales, uv_area2, near_degenerate })
}

/// The report as JSON (the text form is printed from it).
pub fn report(path: &std::path::Path, loaded: &LoadedMesh, f: &TriangleFacts, args: &StatsArgs) -> Value {
    let m = &loaded.mesh;
    let a = &f.analysis;
    let t = a.len();
    let ok: Vec<&Fact> = a.iter().filter(|x| x.status.is_ok()).collect();
    let counts = crate::counts::Counts::from_statuses(a.iter().map(|x| (x.status, x.mirrored)));
    let mirrored = counts.mirrored;
    let isotropic = ok.iter().filter(|x| x.isotropic).count();
    let frac = |n: usize, d: usize| if d == 0 { 0.0 } else { n as f64 / d as f64 };
    // The distributions' percentiles side by side (each an O(n) selection).
    let (topo, (aniso, scales)) = rayon::join(
        || m.topology(),
        || {
            use rayon::prelude::*;
            let aniso: Vec<f64> = ok.iter().map(|x| x.anisotropy).collect();
            let mut lists: Vec<Vec<f64>> = std::iter::once(aniso).chain(f.scales.iter().cloned()).collect();
            let ps: Vec<(bool, Vec<f64>)> = lists.par_iter_mut().map(|v| (v.is_empty(), percentiles(v))).collect();
            let mut ps = ps.into_iter();
            (ps.next().expect("anisotropy"), ps.collect::<Vec<_>>())
        },
    );
    // No ok triangle: every percentile is null ("n/a"), not 0.
    let pct = |(empty, p): (bool, Vec<f64>)| {
        let mut o = serde_json::Map::new();
        for (q, x) in PERCENTILES.iter().zip(p) {
            o.insert(format!("p{}", *q as u32), if empty { Value::Null } else { json!(x) });
        }
        Value::Object(o)
    };
    let mut rules = serde_json::Map::new();
    for ((name, _), p) in RULES.iter().zip(scales) {
        rules.insert((*name).into(), pct(p));
    }
    let mut sorted = f.uv_area2.clone();
    let median_area = median(&mut sorted) / 2.0;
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
        "anisotropy": pct(aniso),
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
            let got: Vec<u64> = percentiles(&mut v.clone()).iter().map(|x| x.to_bits()).collect();
            assert_eq!(got, want, "n = {n}");
            assert_eq!(median(&mut v.clone()).to_bits(), want[4]);
        }
        assert_eq!(percentiles(&mut []), vec![0.0; PERCENTILES.len()]);
    }
}
