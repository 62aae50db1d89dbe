//! Bounded, seeded fuzzing of every reader this crate has: `.ptm` (all four
//! variants), HSH `.rti` files, relight `info.json` layouts and `.lp`
//! photograph sets.
//! Mutated valid files must give `Ok` or a clean `Err`: no panic, no hang
//! (each call under 10 s), and no allocation larger than a small multiple
//! of the limits the call runs under (a counting allocator checks).
//!
//! About 2 s per reader by default. Longer runs:
//! `TEXSPACE_FUZZ_SECS=600 cargo test --release -p texspace-rti --test fuzz`;
//! `TEXSPACE_FUZZ_ITERS=N` stops after N inputs per reader instead,
//! `TEXSPACE_FUZZ_SEED` changes the seed.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use std::time::{Duration, Instant};

use common::Rng;
use image::codecs::jpeg::JpegEncoder;
use image::ExtendedColorType;
use texspace_rti::{
    read_lp_with, read_photographs, Limits, Ptm, PtmColor, PtmFormat, RelightableTexture, Rti,
};

/// The system allocator, remembering the largest single request per thread.
struct Counting;

thread_local! {
    static LARGEST: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let _ = LARGEST.try_with(|m| m.set(m.get().max(l.size())));
        System.alloc(l)
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        System.dealloc(p, l)
    }
    unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
        let _ = LARGEST.try_with(|m| m.set(m.get().max(l.size())));
        System.alloc_zeroed(l)
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        let _ = LARGEST.try_with(|m| m.set(m.get().max(n)));
        System.realloc(p, l, n)
    }
}

#[global_allocator]
static A: Counting = Counting;

/// The limits every fuzzed call runs under, and the largest single
/// allocation they allow (texture planes, decoder output, file buffers).
const MAX_PIXELS: u64 = 1 << 18;
const LARGEST_ALLOWED: usize = 48 << 20;

fn limits() -> Limits {
    Limits::with_max_pixels(MAX_PIXELS)
}

fn env(name: &str) -> Option<u64> {
    std::env::var(name).ok().and_then(|s| s.parse().ok())
}

/// Runs `one(rng, i)` on mutated inputs for the configured time or count.
fn fuzz(reader: &str, mut one: impl FnMut(&mut Rng, usize) -> Result<(), String>) {
    let secs = env("TEXSPACE_FUZZ_SECS").unwrap_or(2);
    let iters = env("TEXSPACE_FUZZ_ITERS").unwrap_or(u64::MAX);
    let seed = env("TEXSPACE_FUZZ_SEED").unwrap_or(0x5eed_0010);
    let mut rng = Rng((seed ^ (reader.len() as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)) | 1);
    let t0 = Instant::now();
    let (mut n, mut ok) = (0u64, 0u64);
    while n < iters && t0.elapsed() < Duration::from_secs(secs) {
        LARGEST.with(|m| m.set(0));
        let start = Instant::now();
        let r = catch_unwind(AssertUnwindSafe(|| one(&mut rng, n as usize)));
        let took = start.elapsed();
        let largest = LARGEST.with(|m| m.get());
        match r {
            Err(_) => panic!("{reader}: input {n} (seed {seed}) panicked; again: TEXSPACE_FUZZ_SEED={seed} TEXSPACE_FUZZ_ITERS={}", n + 1),
            Ok(res) => ok += res.is_ok() as u64,
        }
        assert!(
            took < Duration::from_secs(10),
            "{reader}: input {n} (seed {seed}) took {took:?}"
        );
        assert!(
            largest <= LARGEST_ALLOWED,
            "{reader}: input {n} (seed {seed}) allocated {largest} bytes at once"
        );
        n += 1;
    }
    println!(
        "{reader}: {n} inputs in {:.1?} ({ok} read), seed {seed}",
        t0.elapsed()
    );
    assert!(n > 0);
}

fn mutate(rng: &mut Rng, input: &[u8]) -> Vec<u8> {
    const INTERESTING: &[u8] = b"\0\xff-.0123456789e \n\t\"{}[],:";
    let mut b = input.to_vec();
    for _ in 0..1 + rng.below(6) {
        // Headers are where sizes live: half the edits hit the first 512 bytes.
        let span = if rng.below(2) == 0 {
            b.len().min(512)
        } else {
            b.len()
        };
        let at = if span == 0 { 0 } else { rng.below(span) };
        let last = b.len().saturating_sub(1);
        match rng.below(8) {
            0 if !b.is_empty() => b[at.min(last)] ^= 1 << rng.below(8),
            1 if !b.is_empty() => b[at.min(last)] = INTERESTING[rng.below(INTERESTING.len())],
            2 => b.truncate(at),
            3 => {
                let n = 1 + rng.below(8);
                let end = (at + n).min(b.len());
                b.drain(at.min(end)..end);
            }
            4 => {
                // A long run of digits: a huge declared number.
                let digits: Vec<u8> = (0..1 + rng.below(20))
                    .map(|_| b'0' + rng.below(10) as u8)
                    .collect();
                b.splice(at.min(b.len())..at.min(b.len()), digits);
            }
            5 if b.len() > 8 => {
                // Copy a chunk elsewhere.
                let s = rng.below(b.len() - 4);
                let chunk = b[s..(s + 1 + rng.below(64)).min(b.len())].to_vec();
                let at = at.min(b.len());
                b.splice(at..at, chunk);
            }
            _ => b.insert(at.min(b.len()), INTERESTING[rng.below(INTERESTING.len())]),
        }
    }
    b
}

fn gray_jpeg(w: u32, h: u32, seed: u64) -> Vec<u8> {
    let mut rng = Rng(seed);
    let px: Vec<u8> = (0..w * h).map(|_| 100 + rng.below(40) as u8).collect();
    let mut out = Vec::new();
    JpegEncoder::new_with_quality(&mut out, 85)
        .encode(&px, w, h, ExtendedColorType::L8)
        .unwrap();
    out
}

fn rgb_jpeg(w: u32, h: u32, seed: u64) -> Vec<u8> {
    let mut rng = Rng(seed);
    let px: Vec<u8> = (0..w * h * 3).map(|_| rng.below(256) as u8).collect();
    let mut out = Vec::new();
    JpegEncoder::new_with_quality(&mut out, 85)
        .encode(&px, w, h, ExtendedColorType::Rgb8)
        .unwrap();
    out
}

/// Valid `.ptm` files of every variant (small), plus the shared HP file's
/// first 64 KiB when present.
fn ptm_corpus() -> Vec<Vec<u8>> {
    let mut rng = Rng(3);
    let (w, h) = (12u32, 7u32);
    let n = (w * h) as usize;
    let mut c = Vec::new();
    for color in [PtmColor::Rgb, PtmColor::Lrgb] {
        let per = if color == PtmColor::Rgb { 18 } else { 6 };
        let p = Ptm {
            width: w,
            height: h,
            color,
            scale: [1.5, 2.0, 0.5, 1.0, 3.0, 1.25],
            bias: [120, 130, 128, 100, 90, 0],
            coefficients: (0..n * per).map(|_| rng.below(256) as u8).collect(),
            rgb: if color == PtmColor::Lrgb {
                (0..n * 3).map(|_| rng.below(256) as u8).collect()
            } else {
                vec![]
            },
            format: if color == PtmColor::Rgb {
                PtmFormat::Rgb
            } else {
                PtmFormat::Lrgb
            },
            jpeg: None,
        };
        c.push(p.to_bytes().unwrap());
    }
    for (name, np) in [
        ("PTM_FORMAT_JPEG_RGB", 18usize),
        ("PTM_FORMAT_JPEG_LRGB", 9),
    ] {
        let streams: Vec<Vec<u8>> = (0..np).map(|i| gray_jpeg(w, h, i as u64 + 1)).collect();
        let list = |f: &dyn Fn(usize) -> String| (0..np).map(f).collect::<Vec<_>>().join(" ");
        let mut b = format!(
            "PTM_1.2\n{name}\n{w}\n{h}\n1.5 1.5 1.5 1.5 1.5 1.5\n100 100 100 100 100 0\n90\n{}\n{}\n{}\n{}\n{}\n{}\n{}\n",
            list(&|i| (i % 2).to_string()),
            list(&|_| "0".into()),
            list(&|_| "0".into()),
            list(&|i| i.to_string()),
            list(&|i| if i % 3 == 1 { (i - 1).to_string() } else { "-1".into() }),
            list(&|i| streams[i].len().to_string()),
            list(&|i| if i == 2 { "5".into() } else { "0".into() }),
        )
        .into_bytes();
        for (i, s) in streams.iter().enumerate() {
            b.extend(s);
            if i == 2 {
                b.extend([0, 0, 0, 3, 77]);
            }
        }
        c.push(b);
    }
    if let Some(d) = common::ptm_data("fuzz ptm corpus (shared tablet1.ptm)") {
        let mut b = std::fs::read(d.join("hp-tablet/tablet1.ptm")).unwrap();
        b.truncate(64 << 10);
        c.push(b);
    }
    c
}

#[test]
fn fuzz_ptm() {
    let corpus = ptm_corpus();
    // Every variant reads before mutation.
    for (i, b) in corpus.iter().enumerate().take(4) {
        Ptm::from_bytes_with(b, format!("corpus {i}"), &limits()).unwrap();
    }
    let lim = limits();
    fuzz("ptm", |rng, _| {
        let k = rng.below(corpus.len());
        let input = mutate(rng, &corpus[k]);
        match Ptm::from_bytes_with(&input, "fuzz.ptm", &lim) {
            Ok(p) => {
                // What was read can be evaluated and written.
                let t = RelightableTexture::from_ptm(&p).map_err(|e| e.to_string())?;
                let c = t.evaluate(0, 0, [0.3, 0.2, 0.9]);
                assert!(c.iter().all(|v| (0.0..=1.0).contains(v)));
                p.to_bytes().map_err(|e| e.to_string())?;
                Ok(())
            }
            Err(e) => Err(e.to_string()),
        }
    });
}

#[test]
fn fuzz_rti() {
    let mut rng = Rng(0x271);
    let corpus: Vec<Vec<u8>> = [(2u32, 7u32, 5u32), (3, 4, 9), (4, 3, 2)]
        .iter()
        .map(|&(order, w, h)| {
            let nt = (order * order) as usize;
            Rti {
                width: w,
                height: h,
                order,
                basis_type: 2,
                scale: (0..nt).map(|_| rng.range(0.1, 2.0)).collect(),
                bias: (0..nt).map(|_| rng.range(-1.0, 0.5)).collect(),
                coefficients: (0..(w * h) as usize * 3 * nt)
                    .map(|_| rng.below(256) as u8)
                    .collect(),
                comments: vec![" fuzz corpus".into()],
            }
            .to_bytes()
            .unwrap()
        })
        .collect();
    for (i, b) in corpus.iter().enumerate() {
        Rti::from_bytes_with(b, format!("corpus {i}"), &limits()).unwrap();
    }
    let lim = limits();
    fuzz("rti", |rng, _| {
        let k = rng.below(corpus.len());
        let input = mutate(rng, &corpus[k]);
        match Rti::from_bytes_with(&input, "fuzz.rti", &lim) {
            Ok(r) => {
                let t = RelightableTexture::from_rti(&r).map_err(|e| e.to_string())?;
                let c = t.evaluate(0, 0, [0.3, 0.2, 0.9]);
                assert!(c.iter().all(|v| (0.0..=1.0).contains(v)));
                r.to_bytes().map_err(|e| e.to_string())?;
                Ok(())
            }
            Err(e) => Err(e.to_string()),
        }
    });
}

#[test]
fn fuzz_relight_info_json() {
    let d = common::scratch_dir("fuzz-relight");
    let (w, h) = (10u32, 6u32);
    let info = format!(
        r#"{{"width": {w}, "height": {h}, "format": "jpg", "type": "hsh", "colorspace": "rgb", "nplanes": 27,
  "materials": [{{"scale": [{s}], "bias": [{b}]}}],
  "lights": [0.1, 0.2, 0.97, -0.5, 0.1, 0.86]}}"#,
        s = vec!["1.5"; 27].join(", "),
        b = vec!["0.25"; 27].join(", ")
    );
    let planes: Vec<Vec<u8>> = (0..9).map(|j| rgb_jpeg(w, h, j + 7)).collect();
    let write_all = |info: &[u8], planes: &[Vec<u8>]| {
        std::fs::write(d.join("info.json"), info).unwrap();
        for (j, p) in planes.iter().enumerate() {
            std::fs::write(d.join(format!("plane_{j}.jpg")), p).unwrap();
        }
    };
    write_all(info.as_bytes(), &planes);
    RelightableTexture::open_with(&d, &limits()).unwrap();
    let lim = limits();
    fuzz("info.json", |rng, _| {
        // Mutate the JSON, or one plane, or both.
        let which = rng.below(3);
        let info2 = if which != 1 {
            mutate(rng, info.as_bytes())
        } else {
            info.clone().into_bytes()
        };
        let mut p2 = planes.clone();
        if which != 0 {
            let j = rng.below(9);
            p2[j] = mutate(rng, &planes[j]);
        }
        write_all(&info2, &p2);
        let t = RelightableTexture::open_with(&d, &lim).map_err(|e| e.to_string())?;
        let c = t.sample(0.5, 0.5, [0.0, 0.0, 1.0]);
        assert!(c.iter().all(|v| (0.0..=1.0).contains(v)));
        Ok(())
    });
}

#[test]
fn fuzz_lp() {
    let d = common::scratch_dir("fuzz-lp");
    let mut lp = String::from("8\n");
    for j in 0..8 {
        let name = format!("photo {j}.png");
        image::RgbImage::from_fn(9, 5, |x, y| {
            image::Rgb([x as u8 * 20, y as u8 * 40, j * 30])
        })
        .save(d.join(&name))
        .unwrap();
        let a = j as f32 * 0.785;
        lp += &format!("{name} {} {} 0.7\n", a.cos(), a.sin());
    }
    std::fs::write(d.join("b.jpg"), rgb_jpeg(9, 5, 1)).unwrap();
    let lim = limits();
    let path = d.join("set.lp");
    let run = |bytes: &[u8], lim: &Limits| -> Result<(), String> {
        std::fs::write(&path, bytes).unwrap();
        let entries = read_lp_with(&path, lim).map_err(|e| e.to_string())?;
        for e in &entries {
            let n = e.light.iter().map(|c| c * c).sum::<f32>();
            assert!((n - 1.0).abs() < 1e-4, "{:?}", e.light);
            assert!(
                e.image.starts_with(&d) || e.image.starts_with(Path::new(".")),
                "{}",
                e.image.display()
            );
        }
        let photos = read_photographs(&path, &entries, lim).map_err(|e| e.to_string())?;
        assert_eq!(photos.len(), entries.len());
        Ok(())
    };
    run(lp.as_bytes(), &lim).unwrap();
    fuzz(".lp", |rng, _| run(&mutate(rng, lp.as_bytes()), &lim));
}
