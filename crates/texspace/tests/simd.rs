//! The SIMD lanes against the scalar kernel, bit for bit: random triangles
//! with degenerate and non-finite lanes, every rule and mode, directional and
//! point lights, tails shorter than the lane width, every thread count; and
//! the streaming (range) form against the whole-mesh form.

mod common;
use common::rules;
use proptest::prelude::*;
use texspace::batch::{self, CHUNK};
use texspace::simd::{
    available, avx2_available, avx512_available, lanes, neon_available, resolve, simd128_available,
};
use texspace::{Backend, BatchOptions, FrameOptions, Lights, MeshView, Mode, Status, Stores};


/// The SIMD backends this CPU runs (each is compared with scalar), empty
/// (with a note) on a CPU without one.
fn simd() -> Vec<Backend> {
    let b: Vec<Backend> = Backend::ALL
        .into_iter()
        .filter(|&b| lanes(b) > 1 && available::<f32>(b))
        .collect();
    if b.is_empty() {
        eprintln!("no SIMD backend on this CPU: only the scalar path is checked");
    }
    b
}

fn bits3(v: &[[f32; 3]]) -> Vec<u32> {
    v.iter().flatten().map(|x| x.to_bits()).collect()
}

fn bits33(v: &[[[f32; 3]; 3]]) -> Vec<u32> {
    v.iter().flatten().flatten().map(|x| x.to_bits()).collect()
}

/// One vertex coordinate: ordinary values, exact repeats (degenerate
/// triangles), huge values (overflow), tiny values (underflow) and
/// non-finite values (about a third of the triangles are free of the
/// special values).
fn coord() -> impl Strategy<Value = f32> {
    prop_oneof![
        60 => -10.0f32..10.0,
        3 => Just(0.0f32),
        3 => Just(1.0f32),
        1 => Just(3.0e19f32),
        1 => Just(1.0e-25f32),
        1 => Just(f32::NAN),
        1 => Just(f32::INFINITY),
        1 => Just(f32::NEG_INFINITY),
    ]
}

/// A soup of `T` triangles (3T vertices); some triangles made exactly
/// degenerate by repeating a corner.
fn soup() -> impl Strategy<Value = (Vec<[f32; 3]>, Vec<[f32; 2]>)> {
    (1usize..40).prop_flat_map(|t| {
        (
            prop::collection::vec([coord(), coord(), coord()], 3 * t),
            prop::collection::vec([coord(), coord()], 3 * t),
            prop::collection::vec(0u8..6, t),
        )
            .prop_map(|(mut p, mut c, kinds)| {
                for (i, k) in kinds.iter().enumerate() {
                    match k {
                        0 => p[3 * i + 2] = p[3 * i + 1], // coincident corners
                        1 => c[3 * i + 2] = c[3 * i],     // coincident uvs
                        2 => {
                            // collinear positions
                            let (a, b) = (p[3 * i], p[3 * i + 1]);
                            p[3 * i + 2] = [0, 1, 2].map(|d| 2.0 * b[d] - a[d]);
                        }
                        _ => {}
                    }
                }
                (p, c)
            })
    })
}

fn frames_on(
    mesh: &MeshView<f32>,
    opts: &BatchOptions,
    b: Backend,
) -> (Vec<[[f32; 3]; 3]>, Vec<Status>, texspace::Summary) {
    frames_at(mesh, opts, b, 0)
}

/// The frames written `off` records into a larger array, so that the
/// output starts at every alignment the streaming stores must handle.
fn frames_at(
    mesh: &MeshView<f32>,
    opts: &BatchOptions,
    b: Backend,
    off: usize,
) -> (Vec<[[f32; 3]; 3]>, Vec<Status>, texspace::Summary) {
    let t = mesh.triangle_count().unwrap();
    let mut out = vec![[[f32::NAN; 3]; 3]; t + off];
    let mut st = vec![Status(99); t];
    let s = batch::frames_range_with(mesh, opts, b, 0, &mut out[off..], &mut st).unwrap();
    assert!(out[..off].iter().flatten().flatten().all(|x| x.is_nan()), "wrote before the output");
    (out.split_off(off), st, s)
}

fn lights_on(
    mesh: &MeshView<f32>,
    opts: &BatchOptions,
    b: Backend,
    l: Lights<f32>,
) -> (Vec<[f32; 3]>, Vec<Status>, texspace::Summary) {
    lights_at(mesh, opts, b, l, 0)
}

/// As [`frames_at`], for light directions.
fn lights_at(
    mesh: &MeshView<f32>,
    opts: &BatchOptions,
    b: Backend,
    l: Lights<f32>,
    off: usize,
) -> (Vec<[f32; 3]>, Vec<Status>, texspace::Summary) {
    let t = mesh.triangle_count().unwrap();
    let mut out = vec![[f32::NAN; 3]; t * l.len() + off];
    let mut st = vec![Status(99); t];
    let s = batch::lights_range_with(mesh, opts, b, l, 0, &mut out[off..], &mut st).unwrap();
    assert!(out[..off].iter().flatten().all(|x| x.is_nan()), "wrote before the output");
    (out.split_off(off), st, s)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, .. ProptestConfig::default() })]

    /// Indexed meshes with random (in-range and out-of-range) indices over a
    /// small vertex array, so full tiles touch the last vertex and bad indices
    /// land anywhere in a tile: same frames, or the same error, on every backend.
    #[test]
    fn simd_indexed_bitwise_equal_scalar(
        (p, c) in soup(),
        picks in prop::collection::vec(prop::array::uniform3(0u32..64), 1..60),
        bad in prop::option::of((0usize..60, 0usize..3)),
    ) {
        let v = p.len() as u32;
        prop_assume!(v > 0);
        let mut ix: Vec<[u32; 3]> = picks.iter().map(|t| t.map(|i| i % v)).collect();
        if let Some((t, k)) = bad {
            let t = t % ix.len();
            ix[t][k] = v + (t as u32 % 3);
        }
        let mesh = MeshView { positions: &p, uvs: &c, indices: Some(&ix) };
        let opts = BatchOptions { threads: Some(1), ..Default::default() };
        let t = ix.len();
        let run = |backend| {
            let mut out = vec![[[f32::NAN; 3]; 3]; t];
            let mut st = vec![Status(99); t];
            batch::frames_range_with(&mesh, &opts, backend, 0, &mut out, &mut st).map(|s| (bits33(&out), st, s))
        };
        for b in simd() {
            prop_assert_eq!(run(Backend::Scalar), run(b), "{:?}", b);
        }
    }

    #[test]
    fn simd_frames_bitwise_equal_scalar(
        (p, c) in soup(),
        rule in 0usize..8,
        vector in any::<bool>(),
        depth in prop_oneof![Just(1.0f64), 0.1f64..4.0],
        streaming in any::<bool>(),
        off in 0usize..16,
    ) {
        let mesh = MeshView { positions: &p, uvs: &c, indices: None };
        let mode = if vector { Mode::Vector } else { Mode::Direction };
        let stores = if streaming { Stores::Streaming } else { Stores::Cached };
        let opts = BatchOptions { frame: FrameOptions { rule: rules()[rule], depth, mode }, threads: Some(1), stores };
        let (o1, s1, m1) = frames_on(&mesh, &opts, Backend::Scalar);
        for b in simd() {
            let (o2, s2, m2) = frames_at(&mesh, &opts, b, off);
            prop_assert_eq!(bits33(&o1), bits33(&o2), "{:?}", b);
            prop_assert_eq!(&s1, &s2);
            prop_assert_eq!(m1, m2);
            prop_assert!(o2.iter().flatten().flatten().all(|x| x.is_finite()));
        }
    }

    #[test]
    fn simd_lights_bitwise_equal_scalar(
        (p, c) in soup(),
        rule in 0usize..8,
        vector in any::<bool>(),
        point in any::<bool>(),
        ls in prop::collection::vec([-5.0f32..5.0, -5.0f32..5.0, 0.1f32..5.0], 0..6),
        depth in prop_oneof![Just(1.0f64), 0.1f64..4.0],
        streaming in any::<bool>(),
        off in 0usize..16,
    ) {
        let mesh = MeshView { positions: &p, uvs: &c, indices: None };
        let mode = if vector { Mode::Vector } else { Mode::Direction };
        let stores = if streaming { Stores::Streaming } else { Stores::Cached };
        let opts = BatchOptions { frame: FrameOptions { rule: rules()[rule], depth, mode }, threads: Some(1), stores };
        let l = if point { Lights::Point(&ls) } else { Lights::Directional(&ls) };
        let (o1, s1, m1) = lights_on(&mesh, &opts, Backend::Scalar, l);
        for b in simd() {
            let (o2, s2, m2) = lights_at(&mesh, &opts, b, l, off);
            prop_assert_eq!(bits3(&o1), bits3(&o2), "{:?}", b);
            prop_assert_eq!(&s1, &s2);
            prop_assert_eq!(m1, m2);
            prop_assert!(o2.iter().flatten().all(|x| x.is_finite()));
        }
    }
}

/// An indexed mesh large enough for several chunks, with a tail that is not
/// a multiple of the lane width and a few bad triangles.
fn big_mesh() -> (Vec<[f32; 3]>, Vec<[f32; 2]>, Vec<[u32; 3]>) {
    let n = 120usize;
    let (mut pos, mut uv) = (Vec::new(), Vec::new());
    for j in 0..=n {
        for i in 0..=n {
            let (x, y) = (i as f32 / n as f32, j as f32 / n as f32);
            pos.push([x, y, (9.0 * x).sin() * (4.0 * y).cos() * 0.3]);
            uv.push([if x < 0.4 { 2.0 * x } else { 1.6 - 2.0 * x }, y * y]);
        }
    }
    let w = (n + 1) as u32;
    let mut ix = Vec::new();
    for j in 0..n as u32 {
        for i in 0..n as u32 {
            let a = j * w + i;
            ix.push([a, a + 1, a + w + 1]);
            ix.push([a, a + w + 1, a + w]);
        }
    }
    ix.truncate(ix.len() - 5); // a tail of 3 lanes
    ix[17] = [4, 4, 5];
    ix[CHUNK + 3] = [9, 10, 9];
    pos[200][1] = f32::NAN;
    uv[300] = uv[301];
    (pos, uv, ix)
}

#[test]
fn bitwise_identical_across_backends_and_threads() {
    let (pos, uv, ix) = big_mesh();
    assert!(ix.len() > 3 * CHUNK && ix.len() % 8 != 0);
    let mesh = MeshView {
        positions: &pos,
        uvs: &uv,
        indices: Some(&ix),
    };
    let mut backends = vec![Backend::Scalar];
    backends.extend(simd());
    let dirs = [
        [0.1f32, 0.2, 1.0],
        [1.0, -1.0, 0.5],
        [0.0, 1.0, 0.0],
        [-0.3, 0.4, 0.8],
    ];
    let lamps = [
        [0.5f32, 0.5, 2.0],
        [3.0, -1.0, 0.5],
        [0.0, 0.0, -1.0],
        [1.0, 1.0, 1.0],
    ];
    for mode in [Mode::Direction, Mode::Vector] {
        let base = BatchOptions {
            frame: FrameOptions {
                mode,
                ..Default::default()
            },
            threads: Some(1),
            ..Default::default()
        };
        let (o0, s0, m0) = frames_on(&mesh, &base, Backend::Scalar);
        assert!(m0.degenerate() >= 3, "{m0:?}");
        for &b in &backends {
            for (threads, stores, off) in [
                (Some(1), Stores::Cached, 0),
                (Some(2), Stores::Streaming, 0),
                (Some(3), Stores::Streaming, 5),
                (None, Stores::Auto, 3),
            ] {
                let opts = BatchOptions { threads, stores, ..base };
                let (o, s, m) = frames_at(&mesh, &opts, b, off);
                assert_eq!(bits33(&o0), bits33(&o), "{b:?} {threads:?} {stores:?}");
                assert_eq!((&s0, m0), (&s, m));
                for n in [0usize, 1, 2, 3, 4] {
                    for l in [Lights::Directional(&dirs[..n]), Lights::Point(&lamps[..n])] {
                        let (r0, t0, _) = lights_on(&mesh, &base, Backend::Scalar, l);
                        let (r, t, _) = lights_at(&mesh, &opts, b, l, off);
                        assert_eq!(bits3(&r0), bits3(&r), "{b:?} {threads:?} {stores:?} {n} lights");
                        assert_eq!(t0, t);
                    }
                }
            }
        }
    }
}

#[test]
fn ranges_reassemble_the_whole_mesh() {
    let (pos, uv, ix) = big_mesh();
    let mesh = MeshView {
        positions: &pos,
        uvs: &uv,
        indices: Some(&ix),
    };
    let opts = BatchOptions::default();
    let (whole, st, sum) = frames_on(&mesh, &opts, Backend::Auto);
    let dirs = [[0.1f32, 0.2, 1.0], [1.0, -1.0, 0.5]];
    let (lw, _, _) = lights_on(&mesh, &opts, Backend::Auto, Lights::Directional(&dirs));
    for step in [1usize, 7, 1000, CHUNK + 5] {
        let mut out = vec![[[0.0f32; 3]; 3]; step];
        let mut s = vec![Status::OK; step];
        let mut lo = vec![[0.0f32; 3]; 2 * step];
        let mut total = texspace::Summary::default();
        let mut first = 0;
        while first < ix.len() {
            let n = step.min(ix.len() - first);
            let part =
                batch::frames_range(&mesh, &opts, first, &mut out[..n], &mut s[..n]).unwrap();
            assert_eq!(bits33(&out[..n]), bits33(&whole[first..first + n]));
            assert_eq!(&s[..n], &st[first..first + n]);
            batch::lights_range(
                &mesh,
                &opts,
                Lights::Directional(&dirs),
                first,
                &mut lo[..2 * n],
                &mut s[..n],
            )
            .unwrap();
            assert_eq!(bits3(&lo[..2 * n]), bits3(&lw[2 * first..2 * (first + n)]));
            total.triangles += part.triangles;
            total.ok += part.ok;
            total.mirrored += part.mirrored;
            first += n;
            if step == 1 && first > 300 {
                break; // enough for the smallest step
            }
        }
        if step > 1 {
            assert_eq!(
                (total.triangles, total.ok, total.mirrored),
                (sum.triangles, sum.ok, sum.mirrored)
            );
        }
    }
    let mut out = vec![[[0.0f32; 3]; 3]; 10];
    let mut s = vec![Status::OK; 10];
    let e = batch::frames_range(&mesh, &opts, ix.len() - 5, &mut out, &mut s).unwrap_err();
    assert!(e.to_string().contains("out of range"), "{e}");
}

#[test]
fn index_errors_name_the_triangle_on_every_backend() {
    let (pos, uv, mut ix) = big_mesh();
    ix[CHUNK + 11] = [1, 2, 1_000_000];
    ix[2 * CHUNK + 1] = [7_000_000, 2, 3];
    let mesh = MeshView {
        positions: &pos,
        uvs: &uv,
        indices: Some(&ix),
    };
    let mut backends = vec![Backend::Scalar];
    backends.extend(simd());
    for b in backends {
        for threads in [Some(1), None] {
            let opts = BatchOptions {
                threads,
                ..Default::default()
            };
            let mut out = vec![[[0.0f32; 3]; 3]; ix.len()];
            let mut st = vec![Status::OK; ix.len()];
            let e = batch::frames_range_with(&mesh, &opts, b, 0, &mut out, &mut st).unwrap_err();
            assert_eq!(e.to_string(), format!("triangle {}, corner 2: vertex index 1000000 is out of range (there are {} vertices)", CHUNK + 11, pos.len()));
        }
    }
}

#[test]
fn backend_selection() {
    assert_eq!(resolve::<f64>(Backend::Auto).unwrap(), Backend::Scalar);
    assert!(resolve::<f64>(Backend::Avx2).is_err());
    assert_eq!(resolve::<f32>(Backend::Scalar).unwrap(), Backend::Scalar);
    assert_eq!(resolve::<f32>(Backend::Avx2).is_ok(), avx2_available());
    assert!(resolve::<f64>(Backend::Avx512).is_err());
    assert_eq!(resolve::<f32>(Backend::Avx512).is_ok(), avx512_available());
    assert_eq!(resolve::<f32>(Backend::Neon).is_ok(), neon_available());
    assert!(resolve::<f64>(Backend::Neon).is_err());
    assert_eq!(resolve::<f32>(Backend::Simd128).is_ok(), simd128_available());
    assert!(resolve::<f64>(Backend::Simd128).is_err());
    // NEON is part of every AArch64 target: the lanes must not silently
    // fall back to scalar there (tests.d/arm.sh runs this under qemu).
    assert_eq!(neon_available(), cfg!(target_arch = "aarch64"));
    assert_eq!(simd128_available(), cfg!(all(target_arch = "wasm32", target_feature = "simd128")));
    let best = if avx512_available() {
        Backend::Avx512
    } else if avx2_available() {
        Backend::Avx2
    } else if neon_available() {
        Backend::Neon
    } else if simd128_available() {
        Backend::Simd128
    } else {
        Backend::Scalar
    };
    assert_eq!(resolve::<f32>(Backend::Auto).unwrap(), best);
    assert_eq!("avx2".parse::<Backend>().unwrap(), Backend::Avx2);
    assert_eq!("avx512".parse::<Backend>().unwrap(), Backend::Avx512);
    assert_eq!("neon".parse::<Backend>().unwrap(), Backend::Neon);
    assert_eq!("simd128".parse::<Backend>().unwrap(), Backend::Simd128);
    assert!("sse".parse::<Backend>().unwrap_err().contains("neon or simd128"));
    for b in Backend::ALL {
        assert_eq!(b.name().parse::<Backend>().unwrap(), b);
    }
}

/// Many lights: light records wider than one 16-float group (6 lights =
/// 18 floats, 11 = 33: two and three groups in the AVX-512 writer), with
/// both kinds of stores and both strategies' sides of N = 3.
#[test]
fn many_lights_bitwise_equal_scalar() {
    let (pos, uv, ix) = big_mesh();
    let mesh = MeshView {
        positions: &pos,
        uvs: &uv,
        indices: Some(&ix),
    };
    let all: Vec<[f32; 3]> = (0..11)
        .map(|k| {
            let a = k as f32 * 0.7;
            [a.cos(), a.sin(), 0.3 + 0.1 * k as f32]
        })
        .collect();
    for n in [5usize, 6, 7, 11] {
        for stores in [Stores::Cached, Stores::Streaming] {
            for mode in [Mode::Direction, Mode::Vector] {
                let opts = BatchOptions {
                    frame: FrameOptions { mode, ..Default::default() },
                    threads: Some(2),
                    stores,
                };
                for l in [Lights::Directional(&all[..n]), Lights::Point(&all[..n])] {
                    let (r0, s0, m0) = lights_on(&mesh, &opts, Backend::Scalar, l);
                    for b in simd() {
                        for off in [0usize, 3] {
                            let (r, s, m) = lights_at(&mesh, &opts, b, l, off);
                            assert_eq!(bits3(&r0), bits3(&r), "{b:?} {n} lights {stores:?} {mode:?} off {off}");
                            assert_eq!((&s0, m0), (&s, m));
                        }
                    }
                }
            }
        }
    }
}

/// Inputs at every 16-byte alignment: the positions (12-byte records), uvs
/// (8-byte) and indices (12-byte) start 0–3 records into their arrays, so
/// the lane gathers see every misalignment a caller's slices can have; the
/// range also starts mid-tile and crosses a chunk boundary.
#[test]
fn inputs_at_every_alignment_bitwise_equal_scalar() {
    let (pos, uv, ix) = big_mesh();
    let dirs = [[0.1f32, 0.2, 1.0], [1.0, -1.0, 0.5]];
    for shift in 0..4usize {
        // Vertex `i` of the shifted arrays is vertex `i` of the mesh.
        let mut p = vec![[7.0f32; 3]; shift];
        p.extend_from_slice(&pos);
        let mut c = vec![[7.0f32; 2]; shift];
        c.extend_from_slice(&uv);
        let mut x = vec![[0u32; 3]; shift];
        x.extend_from_slice(&ix);
        let mesh = MeshView { positions: &p[shift..], uvs: &c[shift..], indices: Some(&x[shift..]) };
        assert_eq!(mesh.positions.as_ptr() as usize % 16, (12 * shift) % 16);
        for threads in [Some(1), Some(2)] {
            let opts = BatchOptions { threads, stores: Stores::Cached, ..Default::default() };
            // Triangles 3 .. CHUNK + 40: a start that is not a tile boundary.
            let (first, t) = (3usize, CHUNK + 37);
            let run = |b: Backend| {
                let mut out = vec![[[f32::NAN; 3]; 3]; t];
                let mut st = vec![Status(99); t];
                let s = batch::frames_range_with(&mesh, &opts, b, first, &mut out, &mut st).unwrap();
                let mut lo = vec![[f32::NAN; 3]; 2 * t];
                let mut lst = vec![Status(99); t];
                batch::lights_range_with(&mesh, &opts, b, Lights::Point(&dirs), first, &mut lo, &mut lst).unwrap();
                (bits33(&out), st, s, bits3(&lo), lst)
            };
            let want = run(Backend::Scalar);
            assert!(want.2.degenerate() >= 1, "{:?}", want.2);
            for b in simd() {
                assert_eq!(want, run(b), "{b:?} shift {shift} {threads:?}");
            }
        }
    }
}
