//! Bounded fuzzing of the lossless glTF path: mutated GLBs (generated, and
//! the small khronos-features files when ../shared is present) through
//! `GltfDoc::from_bytes`, `geometry`, `mikktspace_corners`,
//! `set_corner_attributes` and `write`. Every step must return Ok or a clean
//! Err, never panic. About 2 s (`TEXSPACE_FUZZ_SECS` for longer).

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::time::{Duration, Instant};

use texspace_mesh::{glb_bytes, mikktspace_corners, read_obj, AttributeValues, CornerAttribute, ExtraAttributes, GltfDoc, ReadOptions};

fn corpus() -> Vec<Vec<u8>> {
    let obj = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0 0\nvn 0 0 1\n\
f 1/1/1 2/2/1 3/3/1 4/4/1\nf 2/2/1 5/5/1 3/3/1\n";
    let quad = read_obj(obj, "q", &ReadOptions::default()).unwrap();
    let mut c = vec![glb_bytes(&quad, &ExtraAttributes::default()).unwrap()];
    let dir = match std::env::var_os("TEXSPACE_SHARED") {
        Some(d) => PathBuf::from(d),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared"),
    };
    for f in ["AnimatedMorphCube.glb", "BoxAnimated.glb", "MultiUVTest.glb", "RiggedSimple.glb"] {
        match std::fs::read(dir.join("data/meshes/khronos-features").join(f)) {
            Ok(b) => c.push(b),
            Err(_) => eprintln!("SKIP: {f} not found under {} (shared data); generated corpus only", dir.display()),
        }
    }
    c
}

fn exercise(bytes: &[u8], out: &std::path::Path) {
    let Ok(mut doc) = GltfDoc::from_bytes(bytes, None, "fuzz.glb") else { return };
    for info in doc.primitives() {
        let Ok(g) = doc.geometry(info.mesh, info.primitive, info.uv_set) else { continue };
        let (Some(n), false) = (g.normals.as_deref(), g.uvs.is_empty()) else { continue };
        let t = mikktspace_corners(&g.positions, n, &g.uvs, &g.triangles);
        let attrs = [CornerAttribute { name: "TANGENT".into(), values: AttributeValues::Vec4(t.corners) }];
        let _ = doc.set_corner_attributes(info.mesh, info.primitive, &g, &attrs);
    }
    let _ = doc.write(out);
}

#[test]
fn mutated_glbs_never_panic_the_lossless_writer() {
    let secs: u64 = std::env::var("TEXSPACE_FUZZ_SECS").ok().and_then(|s| s.parse().ok()).unwrap_or(2);
    let corpus = corpus();
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o.glb");
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut rnd = move |n: usize| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state % n.max(1) as u64) as usize
    };
    let start = Instant::now();
    let mut runs = 0;
    while start.elapsed() < Duration::from_secs(secs) {
        let mut b = corpus[rnd(corpus.len())].clone();
        for _ in 0..1 + rnd(8) {
            if b.is_empty() {
                break;
            }
            match rnd(3) {
                0 => {
                    let i = rnd(b.len());
                    b[i] = rnd(256) as u8;
                }
                1 => b.truncate(rnd(b.len() + 1)),
                _ => {
                    // Digits in the JSON chunk: indices, counts and offsets.
                    let i = rnd(b.len());
                    if b[i].is_ascii_digit() {
                        b[i] = b'0' + rnd(10) as u8;
                    }
                }
            }
        }
        let r = catch_unwind(AssertUnwindSafe(|| exercise(&b, &out)));
        assert!(r.is_ok(), "panic on a mutated GLB (run {runs})");
        runs += 1;
    }
    eprintln!("{runs} mutated GLBs through the lossless writer");
}
