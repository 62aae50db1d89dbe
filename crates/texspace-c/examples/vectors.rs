//! Writes test vectors for the C tests (`tests/c/test_texspace.c`): random
//! meshes (with degenerate and overflowing triangles mixed in), every rule,
//! both modes, soup and indexed, f32 and f64, frames, lights (directional and
//! point, 0 to 11 of them) and the affine forms, each with the output the
//! Rust core computes for it through `texspace::batch` directly. The C test
//! feeds the same meshes through the C ABI (packed, interleaved and
//! misaligned) and compares bit for bit.
//!
//! `cargo run --release -p texspace-c --example vectors -- OUT.bin [--small]`
//!
//! Format (little endian): `b"TSVEC1\0\0"`, `u32` case count, then per case
//! `u32` kind (0 frames, 1 lights, 2 affine), `u32` scalar bytes (4, 8),
//! `u32` rule, `f32` fixed_scale, `f32` depth, `u32` mode, `u32` threads,
//! `u32` indexed, `u64` T, `u64` V, `u32` lights N, `u32` flag (point lights
//! or inverse transpose), positions `V·3`, uvs `V·2`, indices `T·3` (if
//! indexed), lights `N·3`, the expected output, the expected status `T` bytes.

use std::io::Write;
use texspace_core::{batch, BatchOptions, FrameOptions, Lights, MeshView, Mode, NormalScale, Real, Status};

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        // xorshift64*
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

struct Mesh {
    positions: Vec<[f64; 3]>,
    uvs: Vec<[f64; 2]>,
    indices: Option<Vec<[u32; 3]>>,
}

/// `t` random triangles; about one in twelve is made degenerate (repeated
/// vertex, collinear positions, coincident texture coordinates) or extreme
/// (huge positions over tiny texture coordinates, which overflows in f32).
fn mesh(rng: &mut Rng, t: usize, indexed: bool) -> Mesh {
    let v = if indexed { (t / 2).max(3) + rng.below(8) as usize } else { 3 * t };
    let mut positions: Vec<[f64; 3]> = (0..v)
        .map(|_| [rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0)])
        .collect();
    let mut uvs: Vec<[f64; 2]> = (0..v).map(|_| [rng.uniform(-1.0, 2.0), rng.uniform(-1.0, 2.0)]).collect();
    let mut indices: Vec<[u32; 3]> = (0..t)
        .map(|i| {
            if indexed {
                [0, 1, 2].map(|_| rng.below(v as u64) as u32)
            } else {
                [0, 1, 2].map(|k| (3 * i + k) as u32)
            }
        })
        .collect();
    let mut scaled = vec![false; v];
    for tri in indices.iter_mut() {
        let [a, b, c] = tri.map(|i| i as usize);
        match rng.below(24) {
            0 if indexed => tri[2] = tri[0],
            1 if a != b && b != c && a != c => {
                let d = [0, 1, 2].map(|k| positions[b][k] - positions[a][k]);
                positions[c] = [0, 1, 2].map(|k| positions[a][k] + 2.0 * d[k]);
                scaled[c] = true; // may be huge already: never scaled again
            }
            2 if b != c => uvs[c] = uvs[b],
            3 if a != b && b != c && a != c && ![a, b, c].iter().any(|&i| scaled[i]) => {
                for i in [a, b, c] {
                    scaled[i] = true;
                    positions[i] = positions[i].map(|x| x * 1e25);
                    uvs[i] = uvs[i].map(|x| x * 1e-25);
                }
            }
            _ => {}
        }
    }
    Mesh { positions, uvs, indices: indexed.then_some(indices) }
}

const RULES: [NormalScale; 8] = [
    NormalScale::Estimate,
    NormalScale::Isotropic,
    NormalScale::Lower,
    NormalScale::Upper,
    NormalScale::Arithmetic,
    NormalScale::Geometric,
    NormalScale::Harmonic,
    NormalScale::Fixed(0.0), // the case's fixed_scale
];

struct Case {
    kind: u32,
    rule: u32,
    fixed_scale: f32,
    depth: f32,
    mode: u32,
    threads: u32,
    lights: usize,
    flag: bool,
    mesh: Mesh,
    light_list: Vec<[f64; 3]>,
}

fn write_scalars<S: Real>(w: &mut Vec<u8>, xs: impl IntoIterator<Item = S>) {
    for x in xs {
        if S::NAME == "f32" {
            w.extend_from_slice(&(x.to_f64() as f32).to_le_bytes());
        } else {
            w.extend_from_slice(&x.to_f64().to_le_bytes());
        }
    }
}

fn emit<S: Real>(w: &mut Vec<u8>, c: &Case, seen: &mut [usize; 16]) {
    let cast3 = |v: &[[f64; 3]]| v.iter().map(|r| r.map(S::from_f64)).collect::<Vec<_>>();
    let positions = cast3(&c.mesh.positions);
    let uvs: Vec<[S; 2]> = c.mesh.uvs.iter().map(|r| r.map(S::from_f64)).collect();
    let lights = cast3(&c.light_list);
    let view = MeshView { positions: &positions, uvs: &uvs, indices: c.mesh.indices.as_deref() };
    let t = view.triangle_count().unwrap();
    let rule = match RULES[c.rule as usize] {
        NormalScale::Fixed(_) => NormalScale::Fixed(c.fixed_scale as f64),
        r => r,
    };
    let mode = if c.mode == 1 { Mode::Vector } else { Mode::Direction };
    let opts = BatchOptions {
        frame: FrameOptions { rule, depth: c.depth as f64, mode },
        threads: (c.threads != 0).then_some(c.threads as usize),
        ..Default::default()
    };
    let mut status = vec![Status::OK; t];
    let out: Vec<S> = match c.kind {
        0 => {
            let mut m = vec![[[S::from_f64(0.0); 3]; 3]; t];
            batch::frames(&view, &opts, &mut m, &mut status).unwrap();
            m.into_iter().flatten().flatten().collect()
        }
        1 => {
            let mut d = vec![[S::from_f64(0.0); 3]; t * c.lights];
            let l = if c.flag { Lights::Point(&lights) } else { Lights::Directional(&lights) };
            batch::lights(&view, &opts, l, &mut d, &mut status).unwrap();
            d.into_iter().flatten().collect()
        }
        _ => {
            let mut a = vec![[[S::from_f64(0.0); 4]; 4]; t];
            batch::point_matrices(&view, &opts, c.flag, &mut a, &mut status).unwrap();
            a.into_iter().flatten().flatten().collect()
        }
    };
    for s in &status {
        seen[s.0 as usize & 15] += 1;
    }
    for x in [c.kind, core::mem::size_of::<S>() as u32, c.rule] {
        w.extend_from_slice(&x.to_le_bytes());
    }
    w.extend_from_slice(&c.fixed_scale.to_le_bytes());
    w.extend_from_slice(&c.depth.to_le_bytes());
    for x in [c.mode, c.threads, c.mesh.indices.is_some() as u32] {
        w.extend_from_slice(&x.to_le_bytes());
    }
    w.extend_from_slice(&(t as u64).to_le_bytes());
    w.extend_from_slice(&(positions.len() as u64).to_le_bytes());
    w.extend_from_slice(&(c.lights as u32).to_le_bytes());
    w.extend_from_slice(&(c.flag as u32).to_le_bytes());
    write_scalars(w, positions.iter().flatten().copied());
    write_scalars(w, uvs.iter().flatten().copied());
    if let Some(ix) = &c.mesh.indices {
        for i in ix.iter().flatten() {
            w.extend_from_slice(&i.to_le_bytes());
        }
    }
    write_scalars(w, lights.iter().flatten().copied());
    write_scalars(w, out);
    w.extend(status.iter().map(|s| s.0));
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let Some(path) = args.get(1) else {
        eprintln!("usage: vectors OUT.bin [--small]");
        std::process::exit(2);
    };
    let small = args.iter().any(|a| a == "--small");
    let mut rng = Rng(0x7e85_9ace_2026_1215);
    let mut cases = Vec::new();
    let threads = [0u32, 1, 3];
    let light_counts = [1usize, 2, 3, 5, 0, 11, 4];
    let mut k = 0usize;
    for kind in 0..3u32 {
        for rule in 0..8u32 {
            for mode in 0..2u32 {
                for indexed in [false, true] {
                    if kind == 2 && mode == 1 {
                        continue; // the affine forms ignore the mode
                    }
                    k += 1;
                    let t = 1 + rng.below(if small { 60 } else { 400 }) as usize;
                    let lights = if kind == 1 { light_counts[k % light_counts.len()] } else { 0 };
                    let flag = kind != 0 && k.is_multiple_of(2);
                    let light_list = (0..lights)
                        .map(|_| [rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0)])
                        .collect();
                    cases.push(Case {
                        kind,
                        rule,
                        fixed_scale: 0.375 + rng.below(5) as f32 * 0.5,
                        depth: if k.is_multiple_of(3) { 2.5 } else { 1.0 },
                        mode,
                        threads: threads[k % 3],
                        lights,
                        flag,
                        mesh: mesh(&mut rng, t, indexed),
                        light_list,
                    });
                }
            }
        }
    }
    if !small {
        // Larger than the core's work chunk (4096 triangles): the threaded path.
        for (kind, lights, threads) in [(0u32, 0usize, 0u32), (0, 0, 2), (1, 4, 0), (1, 1, 2)] {
            let light_list = (0..lights).map(|i| [1.0, i as f64 - 1.5, 2.0]).collect();
            cases.push(Case {
                kind,
                rule: RULE_COUNT_ESTIMATE,
                fixed_scale: 1.0,
                depth: 1.0,
                mode: 0,
                threads,
                lights,
                flag: false,
                mesh: mesh(&mut rng, 9000 + 17 * lights, true),
                light_list,
            });
        }
    }
    let mut w = b"TSVEC1\0\0".to_vec();
    w.extend_from_slice(&(2 * cases.len() as u32).to_le_bytes());
    let mut seen = [0usize; 16];
    for c in &cases {
        emit::<f32>(&mut w, c, &mut seen);
        emit::<f64>(&mut w, c, &mut seen);
    }
    // Every status the ABI can return occurs in the vectors; non-finite
    // input (status 4) is an error there, so none may.
    for s in [0, 1, 2, 3, 8] {
        assert!(seen[s] > 0, "no triangle with status {s}: {seen:?}");
    }
    assert_eq!(seen[4], 0, "a mesh with non-finite coordinates");
    let tmp = format!("{path}.tmp");
    std::fs::File::create(&tmp).and_then(|mut f| f.write_all(&w)).expect("write the vectors");
    std::fs::rename(&tmp, path).expect("rename the vectors");
    eprintln!("{} cases, statuses {:?} -> {path}", 2 * cases.len(), &seen[..9]);
}

const RULE_COUNT_ESTIMATE: u32 = 0;
