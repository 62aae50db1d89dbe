//! `texspace bench`, per-vertex frames: `vertex::vertex_frames` (the core's
//! per-vertex driver, all outputs allocated and filled) timed against the
//! per-triangle frames of the same mesh on the same threads, alternately in
//! one run, and single-threaded against the per-vertex tangent generators
//! of the peers (MikkTSpace, meshoptimizer, three.js).

use std::collections::HashMap;
use std::fmt::Write;
use texspace::vertex::{self, Pooling, VertexFrames, VertexScratch};

/// How a per-vertex row calls the driver.
#[derive(Clone, Copy)]
enum How {
    /// `vertex_frames_with`: every output and buffer allocated afresh.
    Fresh,
    /// `vertex_frames_into` with the output and scratch of the previous pass.
    Reused,
    /// Every key through the exact fan path (the fast path's reference).
    Fans,
}
use texspace::{batch, BatchOptions, MeshView, Status};

/// One measured per-vertex row.
pub struct VertexRow {
    what: &'static str,
    threads: usize,
    ns: f64,
    triangle_ns: f64,
}

/// Welded position ids (bit-equal positions share one), as the mesh readers
/// give them to the command line.
fn position_ids(p: &[[f32; 3]]) -> Vec<u32> {
    let mut map: HashMap<[u32; 3], u32> = HashMap::with_capacity(p.len());
    p.iter()
        .map(|v| {
            let next = map.len() as u32;
            *map.entry(v.map(|x| if x == 0.0 { 0 } else { x.to_bits() })).or_insert(next)
        })
        .collect()
}

/// Per-vertex frames (no pooling; welded position ids) against per-triangle
/// frames, on 1 thread and on all `all` threads.
pub fn measure(mesh: &MeshView<f32>, all: usize, runs: usize, time_pair: impl Fn(usize, &mut dyn FnMut(), &mut dyn FnMut()) -> (f64, f64)) -> Vec<VertexRow> {
    let t = mesh.triangle_count().unwrap_or(0).max(1);
    let ids = position_ids(mesh.positions);
    let mut frames = vec![[[0.0f32; 3]; 3]; t];
    let mut status = vec![Status::OK; t];
    let mut rows = Vec::new();
    for threads in [1usize, all] {
        let opts = BatchOptions { threads: if threads == all && all > 1 { None } else { Some(threads) }, ..Default::default() };
        let welded = Pooling { position_ids: Some(&ids), normals: None };
        let mut reused = (VertexFrames::default(), VertexScratch::default());
        for (what, pooling, how) in [
            ("texspace vertex frames", Pooling::default(), How::Fresh),
            ("texspace vertex frames, welded ids", welded, How::Fresh),
            ("texspace vertex frames, reused buffers", Pooling::default(), How::Reused),
            ("exact fan path for every key (baseline)", Pooling::default(), How::Fans),
        ] {
            let (v, f) = time_pair(
                runs,
                &mut || match how {
                    How::Fresh => {
                        let r = vertex::vertex_frames_with(mesh, &pooling, &opts).expect("vertex frames");
                        std::hint::black_box(r);
                    }
                    How::Reused => {
                        vertex::vertex_frames_into(mesh, &pooling, &opts, &mut reused.0, &mut reused.1).expect("vertex frames");
                        std::hint::black_box(&reused.0);
                    }
                    How::Fans => {
                        let r = vertex::vertex_frames_by_fans(mesh, &pooling, &opts).expect("vertex frames");
                        std::hint::black_box(r);
                    }
                },
                &mut || {
                    batch::frames(mesh, &opts, &mut frames, &mut status).expect("frames");
                },
            );
            rows.push(VertexRow { what, threads, ns: v * 1e9 / t as f64, triangle_ns: f * 1e9 / t as f64 });
        }
        if all == 1 {
            break;
        }
    }
    rows
}

/// The per-vertex table, and the per-vertex peers against texspace's
/// single-thread per-vertex time.
pub fn report(rows: &[VertexRow], peers: Option<&[(String, f64)]>, fmt_ns: impl Fn(f64) -> String, out: &mut String) -> std::fmt::Result {
    writeln!(out, "\nPer-vertex frames (re-indexed output allocated and filled, unless reused) against per-triangle frames (into reused buffers), alternating in one run:\n")?;
    writeln!(out, "| path | threads | ns/triangle | per-triangle frames ns/tri | ÷ per-triangle |")?;
    writeln!(out, "|---|---:|---:|---:|---:|")?;
    for r in rows {
        writeln!(out, "| {} | {} | {} | {} | {:.2} |", r.what, r.threads, fmt_ns(r.ns), fmt_ns(r.triangle_ns), r.ns / r.triangle_ns)?;
    }
    let Some(peers) = peers else { return Ok(()) };
    let Some(one) = rows.iter().find(|r| r.threads == 1) else { return Ok(()) };
    writeln!(out, "\nSingle thread, per-vertex generators against texspace vertex frames ({} ns/triangle, 1 thread):\n", fmt_ns(one.ns))?;
    writeln!(out, "| peer | ns/triangle | peer ÷ texspace vertex frames |")?;
    writeln!(out, "|---|---:|---:|")?;
    for (n, v) in peers.iter().filter(|(n, _)| ["mikktspace", "meshopt", "three"].contains(&n.as_str())) {
        writeln!(out, "| {n} | {} | {:.1}× |", fmt_ns(*v), v / one.ns)?;
    }
    Ok(())
}
