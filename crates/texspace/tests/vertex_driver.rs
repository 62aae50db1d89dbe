//! The per-vertex batch driver (issue 12, item 1): the same bit for bit for
//! any thread count and across chunk boundaries, fused (frames computed
//! inside) equal to the two-step form, welded soups equal to the indexed
//! mesh corner by corner, large fans (the edge-list path) against
//! hand-derived means, and `f32` accumulation within its stated bound of
//! the `f64` sums.

use texspace::vertex::{self, Pooling, VertexFrames, VertexScratch, VertexStatus};
use texspace::{batch, BatchOptions, FrameOptions, MeshView, NormalScale, Status};

const EPS: f64 = f32::EPSILON as f64 / 2.0; // 2⁻²⁴, the unit round-off

/// A jittered UV sphere (`s` stacks, `2s` segments, seam vertices
/// duplicated), its `u` mirrored on the half `x < 0` when `mirror` (so
/// vertices on the mirror line split), and every `bad`-th triangle made
/// degenerate (a repeated uv), so vertices borrow. About `4s²` triangles.
fn sphere(s: usize, mirror: bool, bad: usize) -> (Vec<[f32; 3]>, Vec<[f32; 2]>, Vec<[u32; 3]>) {
    let seg = 2 * s;
    let mut p = Vec::new();
    let mut c = Vec::new();
    let mut h = 12345u64;
    let mut rnd = move || {
        h ^= h << 13;
        h ^= h >> 7;
        h ^= h << 17;
        (h % 10_000) as f64 / 10_000.0 - 0.5
    };
    for i in 0..=s {
        for j in 0..=seg {
            let th = std::f64::consts::PI * i as f64 / s as f64;
            let ph = 2.0 * std::f64::consts::PI * j as f64 / seg as f64;
            let r = 1.0 + 0.02 * rnd();
            let x = r * th.sin() * ph.cos();
            p.push([x as f32, (r * th.sin() * ph.sin()) as f32, (r * th.cos()) as f32]);
            let u = j as f64 / seg as f64;
            let u = if mirror && x < 0.0 { 1.0 - u } else { u };
            c.push([u as f32, (1.0 - i as f64 / s as f64) as f32]);
        }
    }
    let w = (seg + 1) as u32;
    let mut ix = Vec::new();
    for i in 0..s as u32 {
        for j in 0..seg as u32 {
            let a = i * w + j;
            if i > 0 {
                ix.push([a, a + w, a + 1]);
            }
            if i + 1 < s as u32 {
                ix.push([a + 1, a + w, a + w + 1]);
            }
        }
    }
    if bad > 0 {
        for t in (0..ix.len()).step_by(bad) {
            let v = ix[t][2] as usize;
            // A copy of vertex 2 whose uv repeats vertex 0's: zero uv area.
            p.push(p[v]);
            c.push(c[ix[t][0] as usize]);
            ix[t][2] = (p.len() - 1) as u32;
        }
    }
    (p, c, ix)
}

fn opts(threads: Option<usize>) -> BatchOptions {
    BatchOptions { frame: FrameOptions { rule: NormalScale::Estimate, ..Default::default() }, threads, ..Default::default() }
}

fn frames_of<S: texspace::Real>(mesh: &MeshView<S>) -> (Vec<[[S; 3]; 3]>, Vec<Status>) {
    let t = mesh.triangle_count().unwrap();
    let mut m = vec![[[S::from_f64(0.0); 3]; 3]; t];
    let mut st = vec![Status::OK; t];
    batch::frames(mesh, &opts(None), &mut m, &mut st).unwrap();
    (m, st)
}

/// Bit equality of every field (`==` on floats would let −0 = +0 pass).
fn assert_bits(a: &VertexFrames<f32>, b: &VertexFrames<f32>, what: &str) {
    let bits = |v: &VertexFrames<f32>| -> Vec<u32> {
        v.dpds.iter().chain(&v.dpdt).chain(&v.normal).flatten().chain(&v.normal_scale).map(|x| x.to_bits()).collect()
    };
    assert_eq!(a.remap, b.remap, "{what}: remap");
    assert_eq!(a.indices, b.indices, "{what}: indices");
    assert_eq!(a.sign, b.sign, "{what}: signs");
    assert_eq!(a.status, b.status, "{what}: status");
    assert!(bits(a) == bits(b), "{what}: values differ");
}

#[test]
fn any_thread_count_and_chunk_boundary_gives_the_same_bits() {
    // Triangle counts on both sides of the 4096-triangle chunk and of the
    // 2048-key work items, and one of several parts per thread.
    for (s, bad) in [(32usize, 7usize), (33, 0), (45, 11), (46, 5), (120, 13)] {
        let (p, c, ix) = sphere(s, true, bad);
        let mesh = MeshView { positions: &p, uvs: &c, indices: Some(&ix) };
        let (m, st) = frames_of(&mesh);
        let two_step = vertex::from_triangle_frames(&mesh, None, &m, &st).unwrap();
        assert!(two_step.status.iter().any(|s| s.contains(VertexStatus::SPLIT)), "the mirror line splits");
        if bad > 0 {
            assert!(two_step.status.iter().any(|s| s.contains(VertexStatus::BORROWED)), "degenerate triangles borrow");
        }
        for threads in [Some(1), Some(2), Some(3), Some(7), None] {
            let (fused, sum) = vertex::vertex_frames(&mesh, None, &opts(threads)).unwrap();
            assert_eq!(sum.triangles, ix.len());
            assert_eq!(sum.degenerate(), st.iter().filter(|s| !s.is_ok()).count());
            assert_bits(&fused, &two_step, &format!("{} triangles, {threads:?} threads", ix.len()));
        }
    }
}

/// The triangles of `ix` in a scrambled order (a fixed permutation), so
/// that a vertex's corners come from far-apart parts and out of fan order.
fn shuffled(ix: &[[u32; 3]]) -> Vec<[u32; 3]> {
    let mut out = ix.to_vec();
    let mut h = 0x9e37_79b9_7f4a_7c15u64;
    for i in (1..out.len()).rev() {
        h ^= h << 13;
        h ^= h >> 7;
        h ^= h << 17;
        out.swap(i, (h % (i as u64 + 1)) as usize);
    }
    out
}

/// The triangles of `ix` with one in `every` swapped with a far one: most
/// keys stay within one part of the driver's triangle stage, a few span
/// parts (added after the parts, in slot order), fewer than the share at
/// which the driver runs the stage in one part.
fn partly_shuffled(ix: &[[u32; 3]], every: usize) -> Vec<[u32; 3]> {
    let mut out = ix.to_vec();
    let n = out.len();
    for i in (0..n).step_by(every) {
        out.swap(i, (i * 7919 + n / 2) % n);
    }
    out
}

/// The fast path (one running state per key, for keys proven to be one
/// fan) against the exact fan path for every key: the same bits, on
/// spheres with and without a mirror line and degenerate triangles, in
/// mesh order and scrambled, indexed and as a welded soup, with a crease
/// folded in (hard edges), on every thread count.
#[test]
fn fast_path_equals_the_exact_fan_path_bit_for_bit() {
    let mut meshes = Vec::new();
    for (s, mirror, bad) in [(24usize, false, 0usize), (33, true, 0), (46, true, 7), (70, false, 13)] {
        let (p, c, ix) = sphere(s, mirror, bad);
        meshes.push((format!("sphere {s} mirror {mirror} bad {bad}"), p.clone(), c.clone(), ix.clone()));
        meshes.push((format!("sphere {s} partly scrambled"), p.clone(), c.clone(), partly_shuffled(&ix, 60)));
        meshes.push((format!("sphere {s} scrambled"), p, c, shuffled(&ix)));
    }
    // A crease: the upper cap pushed through the middle, so that its
    // triangles fold back against their neighbours (normals > 90° apart).
    let (mut p, c, ix) = sphere(30, false, 0);
    for q in p.iter_mut() {
        if q[2] > 0.3 {
            q[2] = 0.6 - q[2] * 2.5;
        }
    }
    meshes.push(("folded sphere".into(), p, c, ix));
    for (what, p, c, ix) in &meshes {
        let mesh = MeshView { positions: p, uvs: c, indices: Some(ix) };
        // Welded ids: the first vertex with the same position bits.
        let mut first = std::collections::HashMap::new();
        let ids: Vec<u32> = p.iter().enumerate().map(|(i, q)| *first.entry(q.map(f32::to_bits)).or_insert(i as u32)).collect();
        for pooling in [Pooling::default(), Pooling { position_ids: Some(&ids), normals: None }] {
            let (want, want_sum) = vertex::vertex_frames_by_fans(&mesh, &pooling, &opts(Some(1))).unwrap();
            for threads in [Some(1), Some(2), Some(3), None] {
                let (got, sum) = vertex::vertex_frames_with(&mesh, &pooling, &opts(threads)).unwrap();
                assert_eq!(sum, want_sum, "{what}");
                assert_bits(&got, &want, &format!("{what}, welded {}, {threads:?} threads", pooling.position_ids.is_some()));
            }
        }
    }
}

/// One scratch and one output reused across meshes of different sizes
/// (larger, smaller, larger again) give what fresh calls give.
#[test]
fn reused_scratch_and_output_give_the_fresh_result() {
    let (mut out, mut scratch) = (VertexFrames::default(), VertexScratch::default());
    for (s, mirror, bad) in [(50usize, true, 7usize), (12, false, 0), (40, true, 0), (50, false, 3)] {
        let (p, c, ix) = sphere(s, mirror, bad);
        let mesh = MeshView { positions: &p, uvs: &c, indices: Some(&ix) };
        let (fresh, fs) = vertex::vertex_frames(&mesh, None, &opts(None)).unwrap();
        let sum = vertex::vertex_frames_into(&mesh, &Pooling::default(), &opts(None), &mut out, &mut scratch).unwrap();
        assert_eq!(sum, fs);
        assert_bits(&out, &fresh, &format!("sphere {s} into reused buffers"));
    }
}

/// Welded position ids over a triangle soup: every corner gets the frame
/// of the same corner of the indexed mesh (the same fan, summed in the same
/// order), though each soup vertex is its own output vertex.
#[test]
fn welded_soup_equals_the_indexed_mesh_corner_by_corner() {
    let (p, c, ix) = sphere(40, true, 9);
    let mesh = MeshView { positions: &p, uvs: &c, indices: Some(&ix) };
    let (indexed, _) = vertex::vertex_frames(&mesh, None, &opts(None)).unwrap();
    let sp: Vec<[f32; 3]> = ix.iter().flatten().map(|&v| p[v as usize]).collect();
    let sc: Vec<[f32; 2]> = ix.iter().flatten().map(|&v| c[v as usize]).collect();
    let ids: Vec<u32> = ix.iter().flatten().copied().collect();
    let soup = MeshView { positions: &sp, uvs: &sc, indices: None };
    for threads in [Some(1), Some(2), Some(3)] {
        let pooling = Pooling { position_ids: Some(&ids), normals: None };
        let (v, _) = vertex::vertex_frames_with(&soup, &pooling, &opts(threads)).unwrap();
        assert_eq!(v.len(), sp.len(), "one output vertex per soup vertex");
        for t in 0..ix.len() {
            for k in 0..3 {
                let (a, b) = (v.indices[t][k] as usize, indexed.indices[t][k] as usize);
                assert_eq!(v.remap[a] as usize, 3 * t + k);
                assert_eq!(v.sign[a], indexed.sign[b], "triangle {t} corner {k}");
                let bits = |f: &VertexFrames<f32>, i: usize| f.matrix(i).map(|r| r.map(f32::to_bits));
                assert_eq!(bits(&v, a), bits(&indexed, b), "triangle {t} corner {k}, {threads:?} threads");
            }
        }
    }
}

/// A disk of `n` equal wedges around vertex 0 with uv = (|x|, y) + ½: the
/// wedges with `x < 0` are mirrored (folded onto the others), so vertex 0
/// splits into exactly two fans, each the plain mean of its wedges (equal
/// corner angles). `n = 8` takes the pairwise path, `n = 40` the edge-list
/// path.
#[test]
fn large_fans_split_at_the_mirror_like_small_ones() {
    for n in [8usize, 40] {
        let mut p = vec![[0.0f64, 0.0, 0.0]];
        for i in 0..n {
            let a = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
            p.push([a.cos(), a.sin(), 0.0]);
        }
        let c: Vec<[f64; 2]> = p.iter().map(|q| [0.5 + 0.5 * q[0].abs(), 0.5 + 0.5 * q[1]]).collect();
        let ix: Vec<[u32; 3]> = (0..n as u32).map(|i| [0, 1 + i, 1 + (i + 1) % n as u32]).collect();
        let mesh = MeshView { positions: &p, uvs: &c, indices: Some(&ix) };
        let o = BatchOptions { frame: FrameOptions { rule: NormalScale::Fixed(1.0), ..Default::default() }, threads: Some(2), ..Default::default() };
        let (m, _) = frames_of(&mesh);
        let (v, _) = vertex::vertex_frames(&mesh, None, &o).unwrap();
        let centre: Vec<usize> = (0..v.len()).filter(|&k| v.remap[k] == 0).collect();
        assert_eq!(centre.len(), 2, "n = {n}: two fans at the centre");
        assert_eq!([v.sign[centre[0]], v.sign[centre[1]]], [1, -1], "n = {n}: the Δ > 0 side first");
        for &k in &centre {
            assert_eq!(v.status[k], VertexStatus::SPLIT);
            let tris: Vec<usize> = (0..ix.len()).filter(|&t| v.indices[t][0] as usize == k).collect();
            assert_eq!(tris.len(), n / 2, "n = {n}: half the wedges each");
            for r in 0..2 {
                for col in 0..3 {
                    let want = tris.iter().map(|&t| m[t][r][col]).sum::<f64>() / tris.len() as f64;
                    assert!((v.matrix(k)[r][col] - want).abs() < 1e-12, "n = {n}, row {r}: {} vs {want}", v.matrix(k)[r][col]);
                }
            }
        }
    }
}

/// The `f32` corner-angle arctangent against `f64` `atan2` on exact `f32`
/// arguments: relative error below 4·2⁻²⁴ (as the driver states).
#[test]
fn f32_arctangent_within_four_units_of_round_off() {
    let mut worst = 0.0f64;
    for i in 0..200_000u32 {
        let a = i as f64 / 200_000.0 * std::f64::consts::PI;
        for r in [1e-3f64, 0.7, 3.0, 1e4] {
            let (y, x) = ((r * a.sin()).abs() as f32, (r * a.cos()) as f32);
            let want = (y as f64).atan2(x as f64);
            if want > 0.0 {
                let got = vertex::atan2_f32(y, x) as f64;
                worst = worst.max((got - want).abs() / want);
            }
        }
    }
    assert!(worst < 4.0 * EPS, "worst relative error {worst:e}");
    assert_eq!(vertex::atan2_f32(0.0, 0.0), 0.0);
    assert_eq!(vertex::atan2_f32(f32::NAN, 1.0), 0.0);
    assert_eq!(vertex::atan2_f32(0.0, -1.0) as f64, std::f32::consts::PI as f64);
}

/// Checks the driver's stated bound of `f32` sums against the `f64` sums of
/// the same `f32` frames: the topology is the same, each averaged component
/// is within `(2m + 11)·2⁻²⁴·max|x|`, the normal within that over the fan's
/// normal coherence. Returns the worst ratio of error to bound.
pub fn check_f32_bound(p: &[[f32; 3]], c: &[[f32; 2]], ix: Option<&[[u32; 3]]>) -> f64 {
    let mesh = MeshView { positions: p, uvs: c, indices: ix };
    let (m, st) = frames_of(&mesh);
    let v32 = vertex::from_triangle_frames(&mesh, None, &m, &st).unwrap();
    let p64: Vec<[f64; 3]> = p.iter().map(|x| x.map(f64::from)).collect();
    let c64: Vec<[f64; 2]> = c.iter().map(|x| x.map(f64::from)).collect();
    let m64: Vec<[[f64; 3]; 3]> = m.iter().map(|x| x.map(|r| r.map(f64::from))).collect();
    let mesh64 = MeshView { positions: &p64, uvs: &c64, indices: ix };
    let v64 = vertex::from_triangle_frames(&mesh64, None, &m64, &st).unwrap();
    assert_eq!(v32.remap, v64.remap);
    assert_eq!(v32.indices, v64.indices);
    assert_eq!(v32.sign, v64.sign);
    assert_eq!(v32.status, v64.status);
    // The OK triangles of each output vertex.
    let mut tris = vec![Vec::new(); v32.len()];
    for (t, tri) in v32.indices.iter().enumerate() {
        if st[t].is_ok() {
            for &k in tri {
                tris[k as usize].push(t);
            }
        }
    }
    let unit = |r: [f64; 3]| {
        let l = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
        r.map(|x| x / l)
    };
    let mut worst = 0.0f64;
    for k in 0..v32.len() {
        let st = v32.status[k];
        if st.contains(VertexStatus::BORROWED) || st.contains(VertexStatus::FALLBACK) || tris[k].is_empty() {
            continue;
        }
        let ts = &tris[k];
        let bound = |x: f64| (2.0 * ts.len() as f64 + 11.0) * EPS * x;
        for r in 0..2 {
            let (a, b) = if r == 0 { (v32.dpds[k], v64.dpds[k]) } else { (v32.dpdt[k], v64.dpdt[k]) };
            for col in 0..3 {
                let max = ts.iter().map(|&t| m64[t][r][col].abs()).fold(0.0, f64::max);
                let e = (a[col] as f64 - b[col]).abs();
                worst = worst.max(e / bound(max).max(f64::MIN_POSITIVE));
            }
        }
        let ba = ts.iter().map(|&t| (m64[t][2][0].powi(2) + m64[t][2][1].powi(2) + m64[t][2][2].powi(2)).sqrt()).fold(0.0, f64::max);
        worst = worst.max((v32.normal_scale[k] as f64 - v64.normal_scale[k]).abs() / bound(ba));
        let coherence = ts.iter().map(|&t| {
            let n = unit(m64[t][2]);
            n[0] * v64.normal[k][0] + n[1] * v64.normal[k][1] + n[2] * v64.normal[k][2]
        });
        let coherence = coherence.fold(1.0, f64::min);
        if coherence > 0.1 {
            for col in 0..3 {
                let e = (v32.normal[k][col] as f64 - v64.normal[k][col]).abs();
                worst = worst.max(e / (bound(1.0) / coherence));
            }
        }
    }
    worst
}

#[test]
fn f32_accumulation_within_the_stated_bound_of_f64() {
    for (s, mirror, bad) in [(30usize, false, 0usize), (60, true, 17)] {
        let (p, c, ix) = sphere(s, mirror, bad);
        let worst = check_f32_bound(&p, &c, Some(&ix));
        eprintln!("sphere {s}: worst error {worst:.3} of the bound");
        assert!(worst <= 1.0, "sphere {s}: error reaches {worst:.2}× the bound");
        assert!(worst > 0.0, "the f32 and f64 sums differ somewhere (else this checks nothing)");
    }
}
