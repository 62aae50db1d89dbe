//! Bounded fuzzing: mutated and truncated real and hand-written files, and
//! random bytes, fed to every reader. Each call must return (Ok or a clean
//! Err) without panicking, and every Ok mesh must satisfy `Mesh::validate`.
//! Runs for about 3 s (set `TEXSPACE_FUZZ_SECS` for longer runs and
//! `TEXSPACE_FUZZ_SEED` to vary the seed).
//!
//! Then one seeded run per reader (`fuzz_obj`, `fuzz_ply`, `fuzz_gltf`):
//! `TEXSPACE_FUZZ_ITERS` mutated inputs each (default 2,000, a second or
//! two), every one within a time limit (no hang) and a heap budget of a
//! small multiple of its size (no unbounded allocation; measured by a
//! counting allocator on the reading thread).

mod common;
mod heap;

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::{Duration, Instant};

use texspace_mesh::{glb_bytes, read_gltf, read_obj, read_ply, ExtraAttributes, ReadOptions};

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        // xorshift64*
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next() % n as u64) as usize
        }
    }
}

fn corpus() -> Vec<Vec<u8>> {
    let obj = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n\
f 1/1/1 2/2/1 3/3/1 4/4/1\nf -4/-4 -2/-2 -1/-1\nusemtl x\n"
        .to_vec();
    let ply_ascii = b"ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n\
property float s\nproperty float t\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n\
0 0 0 0 0\n1 0 0 1 0\n1 1 0 1 1\n0 1 0 0 1\n4 0 1 2 3\n"
        .to_vec();
    let mut ply_bin = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
property float z\nproperty float u\nproperty float v\nelement face 1\nproperty list uchar uint vertex_indices\nend_header\n"
        .to_vec();
    for i in 0..3 {
        for c in [i as f32, (i % 2) as f32, 0.0, 0.5, i as f32 * 0.25] {
            ply_bin.extend(c.to_le_bytes());
        }
    }
    ply_bin.push(3);
    for i in 0u32..3 {
        ply_bin.extend(i.to_le_bytes());
    }
    let quad = read_obj(&obj, "q", &ReadOptions::default()).unwrap();
    let extra = ExtraAttributes::default();
    let glb = glb_bytes(&quad, &extra).unwrap();
    let gltf = texspace_mesh::gltf_embedded_bytes(&quad, &extra).unwrap();
    let mut c = vec![obj, ply_ascii, ply_bin, glb, gltf];
    for (rel, limit) in [
        ("cube/cube.obj", usize::MAX),
        ("spot/spot_triangulated.obj", 64 << 10),
        ("khronos/NormalTangentMirrorTest.glb", usize::MAX),
    ] {
        if let Some(p) = common::mesh_path(rel) {
            let mut b = std::fs::read(p).unwrap();
            b.truncate(limit);
            c.push(b);
        }
    }
    c
}

fn mutate(rng: &mut Rng, input: &[u8]) -> Vec<u8> {
    const INTERESTING: &[u8] = b"\0\xff-/.0123456789enaif \n\r#{}[]\":,";
    let mut b = input.to_vec();
    let rounds = 1 + rng.below(8);
    for _ in 0..rounds {
        // Half the edits land in the first 4 KiB (headers, GLB JSON).
        let span = if rng.below(2) == 0 {
            b.len().min(4096)
        } else {
            b.len()
        };
        match rng.below(6) {
            0 if !b.is_empty() => {
                let i = rng.below(span);
                b[i] ^= 1 << rng.below(8);
            }
            1 if !b.is_empty() => {
                let i = rng.below(span);
                b[i] = INTERESTING[rng.below(INTERESTING.len())];
            }
            2 => {
                let n = rng.below(b.len() + 1);
                b.truncate(n);
            }
            3 => {
                let i = rng.below(span + 1).min(b.len());
                let k = rng.below(16);
                for _ in 0..k {
                    b.insert(i, rng.next() as u8);
                }
            }
            4 if !b.is_empty() => {
                let i = rng.below(span);
                let n = rng.below(64).min(b.len() - i);
                b.drain(i..i + n);
            }
            _ if b.len() >= 4 => {
                // overwrite a 4-byte word with an extreme integer / float
                let i = rng.below(b.len() - 3);
                let w: [u8; 4] = match rng.below(4) {
                    0 => u32::MAX.to_le_bytes(),
                    1 => 0x7fc0_0000u32.to_le_bytes(), // NaN
                    2 => (rng.next() as u32).to_le_bytes(),
                    _ => 0x8000_0000u32.to_le_bytes(),
                };
                b[i..i + 4].copy_from_slice(&w);
            }
            _ => {}
        }
    }
    b
}

fn feed(bytes: &[u8], world: bool) -> Result<(), String> {
    let opts = ReadOptions {
        world,
        flip_v: world,
        progress: None,
    };
    type Reader<'a> = &'a dyn Fn() -> Result<texspace_mesh::Mesh, texspace_mesh::MeshError>;
    let readers: [(&str, Reader); 3] = [
        ("obj", &|| read_obj(bytes, "fuzz.obj", &opts)),
        ("ply", &|| read_ply(bytes, "fuzz.ply", &opts)),
        ("gltf", &|| read_gltf(bytes, None, "fuzz.gltf", &opts)),
    ];
    for (name, f) in readers {
        let r = catch_unwind(AssertUnwindSafe(|| {
            if let Ok(m) = f() {
                m.validate("fuzz")
                    .map_err(|e| format!("reader returned an invalid mesh: {e}"))?;
                let _ = m.topology();
                if m.triangle_count() > 0 {
                    let _ = glb_bytes(&m, &ExtraAttributes::default());
                }
            }
            Ok::<(), String>(())
        }));
        match r {
            Ok(Ok(())) => {}
            Ok(Err(e)) => return Err(format!("{name}: {e}")),
            Err(_) => return Err(format!("{name}: panicked")),
        }
    }
    Ok(())
}

#[test]
fn readers_never_panic_on_mutated_input() {
    let secs: f64 = std::env::var("TEXSPACE_FUZZ_SECS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3.0);
    let seed: u64 = std::env::var("TEXSPACE_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0x7e57_5eed);
    let corpus = corpus();
    let mut rng = Rng(seed | 1);
    let deadline = Instant::now() + Duration::from_secs_f64(secs);
    let mut runs = 0u64;
    // Every corpus entry unmutated, then truncated at a few points, first.
    for c in &corpus {
        feed(c, false).unwrap();
        feed(c, true).unwrap();
        for k in 1..8 {
            let cut = c.len() * k / 8;
            if let Err(e) = feed(&c[..cut], false) {
                panic!("truncated input ({cut} of {} bytes): {e}", c.len());
            }
        }
    }
    while Instant::now() < deadline {
        let input = if rng.below(10) == 0 {
            let n = rng.below(512);
            (0..n).map(|_| rng.next() as u8).collect()
        } else {
            let base = &corpus[rng.below(corpus.len())];
            mutate(&mut rng, base)
        };
        let world = rng.below(2) == 0;
        if let Err(e) = feed(&input, world) {
            let dump =
                std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fuzz-failure.bin");
            let _ = std::fs::write(&dump, &input);
            panic!("after {runs} runs: {e} (input saved to {})", dump.display());
        }
        runs += 1;
    }
    eprintln!(
        "fuzz: {runs} mutated inputs in {secs} s, corpus of {}",
        corpus.len()
    );
    assert!(runs > 0);
}

fn iters() -> usize {
    std::env::var("TEXSPACE_FUZZ_ITERS").ok().and_then(|s| s.parse().ok()).unwrap_or(2_000)
}

/// `iters()` seeded mutations of `corpus` fed to `read`: no panic, a clean
/// result within 2 s, a peak heap of at most 64 bytes per input byte plus
/// 4 MiB, a valid mesh when Ok.
fn fuzz_one(name: &str, corpus: &[Vec<u8>], read: &dyn Fn(&[u8]) -> Result<texspace_mesh::Mesh, texspace_mesh::MeshError>) {
    let seed: u64 = std::env::var("TEXSPACE_FUZZ_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(0x7e57_5eed);
    let mut rng = Rng(seed ^ name.len() as u64 ^ 0x9e37_79b9_7f4a_7c15);
    let n = iters();
    for run in 0..n {
        let input = if rng.below(10) == 0 {
            let k = rng.below(1024);
            (0..k).map(|_| rng.next() as u8).collect()
        } else {
            let pick = rng.below(corpus.len());
            mutate(&mut rng, &corpus[pick])
        };
        let start = Instant::now();
        let (r, peak) = heap::peak_during(|| catch_unwind(AssertUnwindSafe(|| read(&input).map(|m| m.validate("fuzz").map_err(|e| e.to_string())))));
        let took = start.elapsed();
        let fail = |why: String| {
            let dump = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("fuzz-{name}-failure.bin"));
            let _ = std::fs::write(&dump, &input);
            panic!("{name}, run {run}: {why} (input saved to {})", dump.display());
        };
        match r {
            Err(_) => fail("panicked".into()),
            Ok(Ok(Err(e))) => fail(format!("invalid mesh: {e}")),
            _ => {}
        }
        if took > Duration::from_secs(2) {
            fail(format!("took {took:?}"));
        }
        if peak > 64 * input.len() + (4 << 20) {
            fail(format!("{peak} bytes of heap for {} bytes of input", input.len()));
        }
    }
    eprintln!("fuzz {name}: {n} inputs");
}

fn corpus_of(kind: &str) -> Vec<Vec<u8>> {
    corpus()
        .into_iter()
        .filter(|c| match kind {
            "obj" => c.starts_with(b"v ") || c.starts_with(b"#") || c.starts_with(b"mtllib"),
            "ply" => c.starts_with(b"ply"),
            _ => c.starts_with(b"glTF") || c.starts_with(b"{"),
        })
        .collect()
}

#[test]
fn fuzz_obj() {
    let c = corpus_of("obj");
    assert!(!c.is_empty());
    fuzz_one("obj", &c, &|b| read_obj(b, "fuzz.obj", &ReadOptions::default()));
}

#[test]
fn fuzz_ply() {
    let c = corpus_of("ply");
    assert_eq!(c.len(), 2);
    fuzz_one("ply", &c, &|b| read_ply(b, "fuzz.ply", &ReadOptions::default()));
}

#[test]
fn fuzz_gltf() {
    let c = corpus_of("gltf");
    assert!(c.len() >= 2);
    fuzz_one("gltf", &c, &|b| read_gltf(b, None, "fuzz.gltf", &ReadOptions { world: true, ..Default::default() }));
}
