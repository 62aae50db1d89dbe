//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

/// The shared data directory (`$TEXSPACE_SHARED`, else `<workspace>/../shared`),
/// or `None` (with a printed reason) when it is absent.
pub fn shared_dir() -> Option<PathBuf> {
    let dir = match std::env::var_os("TEXSPACE_SHARED") {
        Some(d) => PathBuf::from(d),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared"),
    };
    if dir.join("data/meshes").is_dir() {
        Some(dir)
    } else {
        eprintln!(
            "SKIP: shared test data not found at {} (set TEXSPACE_SHARED to the folder holding data/meshes)",
            dir.display()
        );
        None
    }
}

/// Path of a real mesh under `data/meshes`, or `None` (with a printed reason).
pub fn mesh_path(rel: &str) -> Option<PathBuf> {
    let p = shared_dir()?.join("data/meshes").join(rel);
    if p.is_file() {
        Some(p)
    } else {
        eprintln!("SKIP: {} is missing", p.display());
        None
    }
}

/// The real meshes with their SOURCES.md triangle counts.
pub const REAL_MESHES: &[(&str, usize)] = &[
    ("spot/spot_triangulated.obj", 5_856),
    ("blub/blub_triangulated.obj", 14_208),
    ("bob/bob_tri.obj", 10_688),
    ("boat/boat.obj", 32_416),
    ("pizza/pizza.obj", 49_954),
    ("cube/cube.obj", 48),
    ("khronos/NormalTangentMirrorTest.glb", 5_240),
    ("khronos/NormalTangentTest.glb", 7_774),
];

/// A scratch directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("texspace-mesh-tests")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("create scratch dir");
    d
}

/// A seeded xorshift64 stream of integers below the bound it is called with.
pub fn xorshift(mut seed: u64) -> impl FnMut(u64) -> u64 {
    move |bound| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed % bound
    }
}
