//! Bounded, seeded fuzzing of the `.npy` readers ([`crate::npy`]): mutated
//! valid arrays (float32/float64 `(N, 3)` and `(N, 2)`, integer `(T, 3)`,
//! version 1 and 2 headers) and random bytes, each read as positions, UVs
//! and indices. Every read must return Ok or a clean error: no panic (the
//! test profile checks integer overflow), no hang. `TEXSPACE_FUZZ_ITERS`
//! sets the number of inputs (default 2,000), `TEXSPACE_FUZZ_SEED` the seed.

use crate::npy::{read_floats, read_indices};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::{Duration, Instant};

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

fn npy(descr: &str, shape: &[u64], data: &[u8], version: u8) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    let shape = if dims.len() == 1 { format!("({},)", dims[0]) } else { format!("({})", dims.join(", ")) };
    let mut h = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    let pre = if version == 1 { 10 } else { 12 };
    while (h.len() + pre + 1) % 64 != 0 {
        h.push(' ');
    }
    h.push('\n');
    let mut b = b"\x93NUMPY".to_vec();
    b.extend([version, 0]);
    if version == 1 {
        b.extend((h.len() as u16).to_le_bytes());
    } else {
        b.extend((h.len() as u32).to_le_bytes());
    }
    b.extend(h.as_bytes());
    b.extend(data);
    b
}

fn corpus() -> Vec<Vec<u8>> {
    let f32s: Vec<u8> = (0..12).flat_map(|i| (i as f32 * 0.25).to_le_bytes()).collect();
    let f64s: Vec<u8> = (0..8).flat_map(|i| (i as f64 * 0.5).to_le_bytes()).collect();
    let ints: Vec<u8> = [0i32, 1, 2, 1, 3, 2].iter().flat_map(|i| i.to_le_bytes()).collect();
    vec![
        npy("<f4", &[4, 3], &f32s, 1),
        npy("<f4", &[6, 2], &f32s, 2),
        npy("<f8", &[4, 2], &f64s, 1),
        npy("<i4", &[2, 3], &ints, 1),
        npy("|u1", &[2, 3], &[0, 1, 2, 1, 3, 2], 1),
    ]
}

fn mutate(rng: &mut Rng, input: &[u8]) -> Vec<u8> {
    const INTERESTING: &[&[u8]] = &[b"9999999999999999999", b"-1", b"0", b"(", b")", b",", b"'<f8'", b"'>f4'", b"'|O'", b"True", b"\xff\xff\xff\xff", b"18446744073709551615", b"'shape': ("];
    let mut b = input.to_vec();
    for _ in 0..1 + rng.below(6) {
        match rng.below(5) {
            0 if !b.is_empty() => {
                let i = rng.below(b.len());
                b[i] ^= 1 << rng.below(8);
            }
            1 => {
                // Splice an interesting token, mostly into the header.
                let i = rng.below(b.len().min(80) + 1);
                let t = INTERESTING[rng.below(INTERESTING.len())];
                let n = rng.below(4).min(b.len() - i);
                b.splice(i..i + n, t.iter().copied());
            }
            2 => {
                let n = rng.below(b.len() + 1);
                b.truncate(n);
            }
            3 => {
                let k = rng.below(64);
                b.extend((0..k).map(|_| rng.next() as u8));
            }
            _ if b.len() > 9 => {
                // The header length field.
                b[8] = rng.next() as u8;
                b[9] = rng.next() as u8;
            }
            _ => {}
        }
    }
    b
}

#[test]
fn npy_readers_never_panic_on_mutated_input() {
    let iters: usize = std::env::var("TEXSPACE_FUZZ_ITERS").ok().and_then(|s| s.parse().ok()).unwrap_or(2_000);
    let seed: u64 = std::env::var("TEXSPACE_FUZZ_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(0x7e57_5eed);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fuzz.npy");
    let corpus = corpus();
    // The corpus itself reads.
    read_floats(&dir_write(&path, &corpus[0]), "positions", 3).unwrap();
    read_indices(&dir_write(&path, &corpus[3]), 4).unwrap();
    let mut rng = Rng(seed | 1);
    for run in 0..iters {
        let input = if rng.below(10) == 0 {
            let n = rng.below(256);
            (0..n).map(|_| rng.next() as u8).collect()
        } else {
            let pick = rng.below(corpus.len());
            mutate(&mut rng, &corpus[pick])
        };
        std::fs::write(&path, &input).unwrap();
        let start = Instant::now();
        let r = catch_unwind(AssertUnwindSafe(|| {
            let _ = read_floats(&path, "positions", 3);
            let _ = read_floats(&path, "uvs", 2);
            let _ = read_indices(&path, 4);
        }));
        if r.is_err() || start.elapsed() > Duration::from_secs(2) {
            let dump = std::env::temp_dir().join("texspace-npy-fuzz-failure.npy");
            std::fs::write(&dump, &input).unwrap();
            panic!("run {run}: {} (input saved to {})", if r.is_err() { "panicked" } else { "too slow" }, dump.display());
        }
    }
}

fn dir_write(path: &std::path::Path, b: &[u8]) -> std::path::PathBuf {
    std::fs::write(path, b).unwrap();
    path.to_path_buf()
}
