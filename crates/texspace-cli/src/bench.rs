//! `texspace bench`: the batch engine against the memory-bandwidth floor and
//! the tangent generators people use today, measured in one run.
//!
//! On the same meshes (seeded procedural indexed UV spheres, by default 1M
//! and 4M triangles, and the largest OBJ meshes of a data folder when
//! present) it times, each figure the median of `--runs` passes after a
//! warm-up:
//!
//! * texspace frames (`(T,3,3)` + status) and light directions (`(T,N,3)` +
//!   status, N = 1 and 4, directional; point lights for N = 4), estimate rule,
//!   on 1 thread and on all threads, SIMD (auto) and scalar;
//! * the floor: a plain copy that reads as many bytes as texspace must read
//!   (indices 12 B/triangle + positions 12 B and uvs 8 B per vertex) and
//!   writes as many as it writes (36 B frame or 12·N B lights, + 1 B status
//!   per triangle), on 1 thread and on all threads;
//! * per-vertex frames (`vertex::vertex_frames`, re-indexed output) against
//!   per-triangle frames on the same threads, alternately (`bench_vertex.rs`);
//! * with `--peers DIR` (the repository's `bench/`, prepared by
//!   `bench/run.sh`): NumPy (closed form and the general 4×4 inversion),
//!   MikkTSpace (bevy_mikktspace), meshoptimizer's tangent generator and
//!   three.js `computeTangents()`, single-threaded, on a copy of the same
//!   mesh written to a file.
//!
//! It prints a Markdown report with ratios against the same-run floor and
//! against texspace's single-thread time.

use anyhow::{anyhow, bail, Context, Result};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;
use texspace::batch;
use texspace::{Backend, BatchOptions, Lights, MeshView, Status, Stores};

/// Options of `texspace bench`.
#[derive(clap::Args, Debug, Clone)]
pub struct BenchArgs {
    /// Triangle counts of the procedural UV spheres (comma separated).
    #[arg(long, value_delimiter = ',', default_values_t = vec![1_000_000usize, 4_000_000])]
    pub triangles: Vec<usize>,
    /// Timed passes per figure (the median is reported).
    #[arg(long, default_value_t = 7)]
    pub runs: usize,
    /// Timed passes per peer figure (the slow peers take seconds a pass).
    #[arg(long, default_value_t = 3)]
    pub peer_runs: usize,
    /// Seed of the sphere's radial jitter.
    #[arg(long, default_value_t = 1999)]
    pub seed: u64,
    /// Folder of real meshes: the `--largest` biggest `.obj` files under it
    /// are added when it exists.
    #[arg(long, default_value = "/work/shared/data/meshes")]
    pub data: PathBuf,
    /// How many of the largest OBJ meshes of `--data` to add (0: none).
    #[arg(long, default_value_t = 2)]
    pub largest: usize,
    /// Extra OBJ meshes to add.
    #[arg(long)]
    pub mesh: Vec<PathBuf>,
    /// The peer harness folder (`bench/`); peers whose tools are missing
    /// there are skipped with a note.
    #[arg(long)]
    pub peers: Option<PathBuf>,
    /// Smoke test: one 2,000-triangle sphere, 2 passes, no real meshes.
    #[arg(long)]
    pub tiny: bool,
    /// Also write the report to this file.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// An indexed mesh with per-vertex normals (for the peers).
struct BenchMesh {
    name: String,
    pos: Vec<[f32; 3]>,
    uv: Vec<[f32; 2]>,
    nrm: Vec<[f32; 3]>,
    ix: Vec<[u32; 3]>,
}

impl BenchMesh {
    fn view(&self) -> MeshView<'_, f32> {
        MeshView { positions: &self.pos, uvs: &self.uv, indices: Some(&self.ix) }
    }
    /// Bytes texspace must read: indices and every vertex once.
    fn read_bytes(&self) -> usize {
        12 * self.ix.len() + 20 * self.pos.len()
    }
}

/// A seeded indexed UV sphere with about `target` triangles: `s` stacks and
/// `2s` segments, one triangle per quad at the poles, the seam duplicated so
/// the uvs are continuous, the radius jittered by ±5 % of the stack
/// spacing (π/s), so that neighbouring faces stay within a few degrees
/// at every size, as a scanned or modelled surface does (a jitter of a
/// fixed ±1 % of the radius, as before, exceeds the edges from about 1M
/// triangles on: the per-vertex normals become noise and most vertices sit
/// on hard edges, which no real mesh does).
fn uv_sphere(target: usize, seed: u64) -> BenchMesh {
    let s = ((target as f64 / 4.0).sqrt().round() as usize).max(3);
    let m = 2 * s;
    let mut rng = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut next = || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        (rng >> 11) as f64 / (1u64 << 53) as f64
    };
    let (mut pos, mut uv, mut nrm) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..=s {
        let v = i as f64 / s as f64;
        let th = v * std::f64::consts::PI;
        for j in 0..=m {
            let u = j as f64 / m as f64;
            let ph = u * 2.0 * std::f64::consts::PI;
            let n = [th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()];
            let r = 1.0 + 0.05 * (std::f64::consts::PI / s as f64) * (2.0 * next() - 1.0);
            pos.push(n.map(|x| (x * r) as f32));
            nrm.push(n.map(|x| x as f32));
            uv.push([u as f32, v as f32]);
        }
    }
    let w = (m + 1) as u32;
    let mut ix = Vec::with_capacity(2 * m * s);
    for i in 0..s as u32 {
        for j in 0..m as u32 {
            let (a, b, c, d) = (i * w + j, i * w + j + 1, (i + 1) * w + j, (i + 1) * w + j + 1);
            if i > 0 {
                ix.push([a, c, b]);
            }
            if i + 1 < s as u32 {
                ix.push([b, c, d]);
            }
        }
    }
    BenchMesh { name: format!("UV sphere {} tri", ix.len()), pos, uv, nrm, ix }
}

/// A minimal OBJ reader: `v`, `vt` and `f` (polygons fanned, negative
/// indices allowed); each distinct (position, uv) pair becomes a vertex.
/// Faces without uvs get uv (0, 0). Normals are recomputed (area-weighted)
/// for the peers.
fn read_obj(path: &Path) -> Result<BenchMesh> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let (mut v, mut vt) = (Vec::<[f32; 3]>::new(), Vec::<[f32; 2]>::new());
    let mut map: HashMap<(usize, usize), u32> = HashMap::new();
    let mut m = BenchMesh { name: String::new(), pos: vec![], uv: vec![], nrm: vec![], ix: vec![] };
    for (ln, line) in text.lines().enumerate() {
        let mut it = line.split_whitespace();
        let num = |s: Option<&str>| -> Result<f32> {
            s.ok_or_else(|| anyhow!("line {}: missing number", ln + 1))?.parse().with_context(|| format!("line {}", ln + 1))
        };
        match it.next() {
            Some("v") => v.push([num(it.next())?, num(it.next())?, num(it.next())?]),
            Some("vt") => vt.push([num(it.next())?, num(it.next())?]),
            Some("f") => {
                let mut corners = Vec::new();
                for c in it {
                    let mut f = c.split('/');
                    let res = |s: Option<&str>, n: usize| -> Result<Option<usize>> {
                        match s {
                            None | Some("") => Ok(None),
                            Some(s) => {
                                let k: i64 = s.parse().with_context(|| format!("line {}: bad index {s:?}", ln + 1))?;
                                let i = if k < 0 { n as i64 + k } else { k - 1 };
                                if i < 0 || i as usize >= n {
                                    bail!("line {}: index {k} out of range ({n})", ln + 1);
                                }
                                Ok(Some(i as usize))
                            }
                        }
                    };
                    let pi = res(f.next(), v.len())?.ok_or_else(|| anyhow!("line {}: face without position", ln + 1))?;
                    let ti = res(f.next(), vt.len())?.unwrap_or(usize::MAX);
                    let id = *map.entry((pi, ti)).or_insert_with(|| {
                        m.pos.push(v[pi]);
                        m.uv.push(if ti == usize::MAX { [0.0, 0.0] } else { vt[ti] });
                        (m.pos.len() - 1) as u32
                    });
                    corners.push(id);
                }
                for k in 2..corners.len() {
                    m.ix.push([corners[0], corners[k - 1], corners[k]]);
                }
            }
            _ => {}
        }
    }
    if m.ix.is_empty() {
        bail!("{}: no faces", path.display());
    }
    let mut nrm = vec![[0.0f32; 3]; m.pos.len()];
    for t in &m.ix {
        let p = t.map(|i| m.pos[i as usize]);
        let (a, b) = ([0, 1, 2].map(|d| p[1][d] - p[0][d]), [0, 1, 2].map(|d| p[2][d] - p[0][d]));
        let n = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
        for &i in t {
            for d in 0..3 {
                nrm[i as usize][d] += n[d];
            }
        }
    }
    m.nrm = nrm
        .into_iter()
        .map(|n| {
            let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            if l > 0.0 { n.map(|x| x / l) } else { [0.0, 0.0, 1.0] }
        })
        .collect();
    let stem = path.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    m.name = format!("{stem} {} tri", m.ix.len());
    Ok(m)
}

/// The mesh file the peers read: b"TXSB", u32 V, u32 T, f32 positions,
/// uvs, normals, u32 indices (little endian).
fn write_mesh_file(m: &BenchMesh, path: &Path) -> Result<()> {
    let mut b = Vec::with_capacity(12 + 32 * m.pos.len() + 12 * m.ix.len());
    b.extend_from_slice(b"TXSB");
    b.extend_from_slice(&(m.pos.len() as u32).to_le_bytes());
    b.extend_from_slice(&(m.ix.len() as u32).to_le_bytes());
    for x in m.pos.iter().flatten().chain(m.uv.iter().flatten()).chain(m.nrm.iter().flatten()) {
        b.extend_from_slice(&x.to_le_bytes());
    }
    for x in m.ix.iter().flatten() {
        b.extend_from_slice(&x.to_le_bytes());
    }
    std::fs::write(path, b).with_context(|| format!("writing {}", path.display()))
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

/// Medians of `runs` passes of `a` and of `b`, interleaved (a, b, a, b, …)
/// after one warm-up pass of each, so both see the same machine load.
fn time_pair(runs: usize, mut a: impl FnMut(), mut b: impl FnMut()) -> (f64, f64) {
    a();
    b();
    let (mut ta, mut tb) = (Vec::new(), Vec::new());
    for _ in 0..runs.max(1) {
        let s = Instant::now();
        a();
        ta.push(s.elapsed().as_secs_f64());
        let s = Instant::now();
        b();
        tb.push(s.elapsed().as_secs_f64());
    }
    (median(ta), median(tb))
}

/// The floor: copy `src` (as many bytes as texspace reads) into `dst` (as
/// many as it writes), on `threads` threads, in pieces of 64 KiB of source;
/// when `dst` is larger each source piece is copied again (from cache) to
/// fill its share of `dst`; when it is smaller the rest of the source is
/// read (xor-folded) so that every source byte is read once.
fn copy_floor(src: &[u8], dst: &mut [u8], threads: usize) {
    const PIECE: usize = 64 << 10;
    let pieces = src.len().div_ceil(PIECE).max(1);
    let (sl, dl) = (src.len(), dst.len());
    // Pieces k0..k1 into `d`, which holds dst[off ..].
    let work = |k0: usize, k1: usize, d: &mut [u8], off: usize| {
        for k in k0..k1 {
            let s = &src[k * sl / pieces..(k + 1) * sl / pieces];
            let d = &mut d[k * dl / pieces - off..(k + 1) * dl / pieces - off];
            for c in d.chunks_mut(s.len().max(1)) {
                c.copy_from_slice(&s[..c.len()]);
            }
            if s.len() > d.len() {
                // Writes fewer bytes than it reads: read the rest too.
                let x = s[d.len()..].chunks(8).fold(0u64, |a, b| a ^ b.iter().fold(0u64, |x, &y| x << 8 | y as u64));
                std::hint::black_box(x);
            }
        }
    };
    if threads <= 1 {
        work(0, pieces, dst, 0);
        return;
    }
    std::thread::scope(|sc| {
        let mut rest = dst;
        let mut taken = 0;
        for t in 0..threads {
            let (k0, k1) = (t * pieces / threads, (t + 1) * pieces / threads);
            let end = k1 * dl / pieces;
            let (mine, r) = std::mem::take(&mut rest).split_at_mut(end - taken);
            rest = r;
            let off = taken;
            taken = end;
            let work = &work;
            sc.spawn(move || work(k0, k1, mine, off));
        }
    });
}

/// One row of the report.
struct Row {
    what: String,
    threads: usize,
    ns: f64,
    bytes_per_tri: f64,
    floor_ns: f64,
}

fn run_peer(cmd: &mut Command) -> Result<Vec<(String, f64)>> {
    let out = cmd.output().with_context(|| format!("running {cmd:?}"))?;
    if !out.status.success() {
        bail!("{cmd:?} failed: {}", String::from_utf8_lossy(&out.stderr).lines().last().unwrap_or(""));
    }
    let mut r = Vec::new();
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        if line.starts_with('#') {
            eprintln!("  {line}");
            continue;
        }
        let mut it = line.split_whitespace();
        if let (Some(n), Some(v)) = (it.next(), it.next()) {
            if let Ok(v) = v.parse() {
                r.push((n.to_string(), v));
            }
        }
    }
    Ok(r)
}

/// Run the peers found under `dir` on the mesh file; notes for the missing ones.
fn peers(dir: &Path, file: &Path, runs: usize, notes: &mut Vec<String>) -> Vec<(String, f64)> {
    let mut res = Vec::new();
    let f = file.to_string_lossy().into_owned();
    let r = runs.to_string();
    let py = dir.join(".venv/bin/python");
    let tries: Vec<(&str, PathBuf, Command)> = vec![
        ("NumPy", py.clone(), {
            let mut c = Command::new(&py);
            c.arg(dir.join("numpy_bench.py")).arg(&f).arg(&r);
            c
        }),
        ("MikkTSpace/meshoptimizer", dir.join("peers/target/release/texspace-bench-peers"), {
            let mut c = Command::new(dir.join("peers/target/release/texspace-bench-peers"));
            c.arg(&f).arg(&r);
            c
        }),
        ("three.js", dir.join("three/node_modules/three/package.json"), {
            let mut c = Command::new("node");
            c.arg(dir.join("three/bench.mjs")).arg(&f).arg(&r);
            c
        }),
    ];
    for (name, need, mut cmd) in tries {
        if !need.exists() {
            notes.push(format!("{name} skipped: {} not found (run bench/run.sh to set it up)", need.display()));
            continue;
        }
        eprintln!("  peer {name} ...");
        match run_peer(&mut cmd) {
            Ok(v) => res.extend(v),
            Err(e) => notes.push(format!("{name} skipped: {e:#}")),
        }
    }
    res
}

fn fmt_ns(x: f64) -> String {
    if x >= 100.0 {
        format!("{x:.0}")
    } else if x >= 10.0 {
        format!("{x:.1}")
    } else {
        format!("{x:.2}")
    }
}

/// Measure one mesh; append its section to `report`.
fn bench_mesh(m: &BenchMesh, args: &BenchArgs, all: usize, runs: usize, report: &mut String) -> Result<()> {
    use std::fmt::Write;
    let t = m.ix.len();
    let mesh = m.view();
    let read = m.read_bytes();
    eprintln!("{}: {} vertices, reading {:.1} B/triangle", m.name, m.pos.len(), read as f64 / t as f64);
    let src: Vec<u8> = (0..read).map(|i| (i * 31 % 251) as u8).collect();
    let mut frames = vec![[[0.0f32; 3]; 3]; t];
    let mut status = vec![Status::OK; t];
    let mut lights = vec![[0.0f32; 3]; 4 * t];
    let dirs = [[0.3f32, 0.4, 1.0], [-1.0, 0.2, 0.5], [0.0, 1.0, 0.2], [0.5, -0.5, 0.7]];
    let lamps = [[3.0f32, 1.0, 2.0], [-2.0, 4.0, 0.5], [0.0, -3.0, 3.0], [5.0, 5.0, -5.0]];
    let mut dst = vec![0u8; 49 * t];
    let mut rows = Vec::new();
    let mut summary = None;
    // The default path, the same with ordinary (cached) stores, then the
    // narrower lanes it stands on, so the report shows what each buys here.
    let mut variants = vec![(Backend::Auto, Stores::Auto), (Backend::Auto, Stores::Cached)];
    if texspace::simd::resolve::<f32>(Backend::Auto).ok() == Some(Backend::Avx512) {
        variants.push((Backend::Avx2, Stores::Auto));
    }
    variants.push((Backend::Scalar, Stores::Auto));
    let per = |s: f64| s * 1e9 / t as f64;
    for &threads in &[1usize, all] {
        for &(b, stores) in &variants {
            let opts = BatchOptions { threads: if threads == all && all > 1 { None } else { Some(threads) }, stores, ..Default::default() };
            let name = texspace::simd::resolve::<f32>(b).map(|b| b.name()).unwrap_or("?");
            let name = if stores == Stores::Cached { format!("{name}, cached stores") } else { name.to_string() };
            let w = 37 * t;
            let (s, f) = time_pair(
                runs,
                || summary = Some(batch::frames_range_with(&mesh, &opts, b, 0, &mut frames, &mut status).expect("frames")),
                || copy_floor(&src, &mut dst[..w], threads),
            );
            rows.push(Row { what: format!("texspace frames, {name}"), threads, ns: per(s), bytes_per_tri: (read + w) as f64 / t as f64, floor_ns: per(f) });
            for (n, point) in [(1usize, false), (4, false), (4, true)] {
                if b == Backend::Scalar && n == 1 {
                    continue;
                }
                let l = if point { Lights::Point(&lamps[..n]) } else { Lights::Directional(&dirs[..n]) };
                let out = &mut lights[..n * t];
                let w = (12 * n + 1) * t;
                let (s, f) = time_pair(
                    runs,
                    || {
                        batch::lights_range_with(&mesh, &opts, b, l, 0, out, &mut status).expect("lights");
                    },
                    || copy_floor(&src, &mut dst[..w], threads),
                );
                rows.push(Row {
                    what: format!("texspace {n} {} light{}, {name}", if point { "point" } else { "dir." }, if n > 1 { "s" } else { "" }),
                    threads,
                    ns: per(s),
                    bytes_per_tri: (read + w) as f64 / t as f64,
                    floor_ns: per(f),
                });
            }
        }
    }
    let sum = summary.expect("ran");
    writeln!(report, "\n### {} ({} vertices)\n", m.name, m.pos.len())?;
    writeln!(
        report,
        "Reads {:.1} B/triangle (12 index + {:.1} vertex), writes 37 B (frames + status) or 12·N + 1 B (lights). Status: {} ok, {} degenerate.\n",
        read as f64 / t as f64,
        (read - 12 * t) as f64 / t as f64,
        sum.ok,
        sum.degenerate()
    )?;
    writeln!(report, "| path | threads | ns/triangle | GB/s (read + write) | copy floor ns/tri | ÷ floor |")?;
    writeln!(report, "|---|---:|---:|---:|---:|---:|")?;
    for r in &rows {
        writeln!(
            report,
            "| {} | {} | {} | {:.1} | {} | {:.2} |",
            r.what,
            r.threads,
            fmt_ns(r.ns),
            r.bytes_per_tri / r.ns,
            fmt_ns(r.floor_ns),
            r.ns / r.floor_ns
        )?;
    }
    let tx1 = rows.iter().find(|r| r.threads == 1).map(|r| r.ns).unwrap_or(f64::NAN);
    let vertex_rows = crate::bench_vertex::measure(&mesh, all, runs, |n, a, b| time_pair(n, a, b));
    let mut peer_times = None;
    if let Some(dir) = &args.peers {
        let file = std::env::temp_dir().join(format!("texspace-bench-{}-{}.bin", std::process::id(), t));
        // A scratch file for the peers: removed on SIGINT/SIGTERM too.
        let scratch = crate::output::Scratch::new(file.clone());
        write_mesh_file(m, &file)?;
        let mut notes = Vec::new();
        let p = peers(dir, &file, if args.tiny { 1 } else { args.peer_runs }, &mut notes);
        drop(scratch);
        writeln!(report, "\nSingle thread against texspace frames ({} ns/triangle, 1 thread, auto):\n", fmt_ns(tx1))?;
        writeln!(report, "| peer | ns/triangle | peer ÷ texspace |")?;
        writeln!(report, "|---|---:|---:|")?;
        for (n, v) in &p {
            writeln!(report, "| {n} | {} | {:.0}× |", fmt_ns(*v), v / tx1)?;
        }
        for n in notes {
            writeln!(report, "\n_{n}_")?;
        }
        peer_times = Some(p);
    }
    crate::bench_vertex::report(&vertex_rows, peer_times.as_deref(), fmt_ns, report)?;
    Ok(())
}

/// `texspace bench`.
pub fn run(args: &BenchArgs) -> Result<()> {
    let ins: Vec<&Path> = args.mesh.iter().map(|p| p.as_path()).collect();
    let planned = args.out.as_deref().map(|o| crate::output::Outputs::plan(&[("--out", o)], &ins)).transpose()?;
    let all = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    let runs = if args.tiny { 2 } else { args.runs.max(1) };
    let mut meshes = Vec::new();
    if args.tiny {
        meshes.push(uv_sphere(2_000, args.seed));
    } else {
        for &t in &args.triangles {
            meshes.push(uv_sphere(t, args.seed));
        }
    }
    let mut objs: Vec<PathBuf> = args.mesh.clone();
    if !args.tiny && args.largest > 0 && args.data.is_dir() {
        let mut found = Vec::new();
        let mut stack = vec![args.data.clone()];
        while let Some(d) = stack.pop() {
            for e in std::fs::read_dir(&d)?.flatten() {
                let p = e.path();
                if p.is_dir() {
                    stack.push(p);
                } else if p.extension().is_some_and(|x| x.eq_ignore_ascii_case("obj")) {
                    found.push((e.metadata().map(|m| m.len()).unwrap_or(0), p));
                }
            }
        }
        found.sort();
        objs.extend(found.into_iter().rev().take(args.largest).map(|(_, p)| p));
    }
    for p in objs {
        match read_obj(&p) {
            Ok(m) => meshes.push(m),
            Err(e) => eprintln!("skipping {}: {e:#}", p.display()),
        }
    }
    let simd = texspace::simd::resolve::<f32>(Backend::Auto).map(|b| b.name()).unwrap_or("?");
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| s.lines().find(|l| l.starts_with("model name")).map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string()))
        .unwrap_or_else(|| "unknown CPU".into());
    let mut report = format!(
        "## texspace bench\n\n{cpu}, {all} threads available; SIMD backend: {simd}; f32, estimate rule; median of {runs} passes (peers: {}).\n",
        if args.tiny { 1 } else { args.peer_runs }
    );
    for m in &meshes {
        bench_mesh(m, args, all, runs, &mut report)?;
    }
    out!("{report}");
    if let Some(mut w) = planned {
        w.bytes(args.out.as_deref().unwrap_or(Path::new("")), report.as_bytes())?;
        w.commit()?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_is_closed_and_valid() {
        let m = uv_sphere(2_000, 1);
        assert!(m.ix.len() > 1_500 && m.ix.len() < 2_500);
        let mut f = vec![[[0.0f32; 3]; 3]; m.ix.len()];
        let mut s = vec![Status::OK; m.ix.len()];
        let sum = batch::frames(&m.view(), &BatchOptions::default(), &mut f, &mut s).unwrap();
        assert_eq!(sum.ok, m.ix.len(), "no degenerate triangles on the sphere");
    }

    #[test]
    fn floor_copies_every_byte() {
        let src: Vec<u8> = (0..200_000).map(|i| i as u8).collect();
        for threads in [1, 2, 3] {
            let mut dst = vec![0u8; 333_333];
            copy_floor(&src, &mut dst, threads);
            assert!(dst.iter().filter(|&&b| b == 0).count() < dst.len() / 200, "{threads}");
        }
    }

    #[test]
    fn tiny_run_with_peers_if_present() {
        let peers = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../bench");
        let out = std::env::temp_dir().join(format!("texspace-bench-tiny-{}.md", std::process::id()));
        let args = BenchArgs {
            triangles: vec![],
            runs: 1,
            peer_runs: 1,
            seed: 1,
            data: PathBuf::from("/nonexistent"),
            largest: 0,
            mesh: vec![],
            peers: Some(peers),
            tiny: true,
            out: Some(out.clone()),
        };
        run(&args).unwrap();
        let r = std::fs::read_to_string(&out).unwrap();
        let _ = std::fs::remove_file(&out);
        assert!(r.contains("texspace frames") && r.contains("÷ floor"), "{r}");
    }
}
