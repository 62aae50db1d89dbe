//! MikkTSpace in pieces equals one whole call bit for bit: on the shared
//! meshes, spheres (seams, degenerate pole triangles), mirrored UVs,
//! regions of zero texture area, degenerate triangles and non-manifold
//! sides; and weakened halos or skipped checks make the same meshes differ
//! (so these tests can fail).

mod common;

use texspace_mesh::{mikktspace_corners_with, mikktspace_whole, read_mesh, Halo, MikkOptions, ReadOptions, Split};

struct M {
    p: Vec<[f32; 3]>,
    n: Vec<[f32; 3]>,
    uv: Vec<[f32; 2]>,
    t: Vec<[u32; 3]>,
}

fn opts(piece: usize, halo: Halo, checks: bool) -> MikkOptions {
    MikkOptions { piece_triangles: piece, halo, checks }
}

fn bits(c: &[[f32; 4]]) -> Vec<[u32; 4]> {
    c.iter().map(|t| t.map(f32::to_bits)).collect()
}

/// Pieces of `piece` triangles against one call: (equal, split used).
fn compare(m: &M, o: &MikkOptions) -> (bool, Split) {
    let whole = mikktspace_whole(&m.p, &m.n, &m.uv, &m.t);
    let parts = mikktspace_corners_with(&m.p, &m.n, &m.uv, &m.t, o);
    let same = bits(&whole.corners) == bits(&parts.corners) && whole.fallback == parts.fallback;
    (same, parts.split)
}

/// Asserts equality for several piece sizes, in pieces (not a fallback).
fn assert_equal_in_pieces(what: &str, m: &M) {
    for piece in [7, 31, 100, 257] {
        if m.t.len() < 2 * piece {
            continue;
        }
        let (same, split) = compare(m, &opts(piece, Halo::Full, true));
        assert!(matches!(split, Split::Pieces(_)), "{what}, pieces of {piece}: went whole ({split:?})");
        assert!(same, "{what}, pieces of {piece}: differs from one call");
    }
}

/// Asserts that some piece size gives a different result with `o` (the
/// property under test matters for this mesh).
fn assert_differs_somewhere(what: &str, m: &M, halo: Halo, checks: bool) {
    let differs = [7, 13, 31, 100].into_iter().any(|piece| !compare(m, &opts(piece, halo, checks)).0);
    assert!(differs, "{what}: {halo:?} (checks {checks}) agreed with one call for every piece size; the test mesh does not exercise it");
}

/// A UV sphere in row order: `stacks` × `slices` quads, each two
/// triangles; seam column and pole rows duplicated (so the pole triangles
/// are position-degenerate); positions jittered by `jitter`.
fn sphere(stacks: u32, slices: u32, jitter: f32, seed: u64) -> M {
    let mut rnd = common::xorshift(seed);
    let mut r = move || (rnd(1 << 20) as f32 / (1 << 20) as f32 - 0.5) * jitter;
    let (mut p, mut n, mut uv, mut t) = (vec![], vec![], vec![], vec![]);
    for i in 0..=stacks {
        let th = std::f32::consts::PI * i as f32 / stacks as f32;
        for j in 0..=slices {
            let ph = 2.0 * std::f32::consts::PI * j as f32 / slices as f32;
            let q = [th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin()];
            let pole = i == 0 || i == stacks;
            let q = if pole { q } else { [q[0] + r(), q[1] + r(), q[2] + r()] };
            let l = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]).sqrt();
            p.push(q);
            n.push(q.map(|c| c / l));
            uv.push([j as f32 / slices as f32, i as f32 / stacks as f32]);
        }
    }
    let w = slices + 1;
    for i in 0..stacks {
        for j in 0..slices {
            let (a, b, c, d) = (i * w + j, i * w + j + 1, (i + 1) * w + j, (i + 1) * w + j + 1);
            t.push([a, c, b]);
            t.push([b, c, d]);
        }
    }
    M { p, n, uv, t }
}

#[test]
fn spheres_in_pieces_equal_one_call() {
    for (stacks, slices, jitter, seed) in [(12, 24, 0.0, 1), (20, 33, 0.01, 2), (31, 17, 0.05, 3), (40, 60, 0.002, 4)] {
        let m = sphere(stacks, slices, jitter, seed);
        assert_equal_in_pieces(&format!("sphere {stacks}×{slices}"), &m);
    }
}

#[test]
fn pieces_without_a_halo_differ() {
    let m = sphere(20, 33, 0.01, 2);
    assert_differs_somewhere("sphere 20×33", &m, Halo::Own, true);
}

#[test]
fn mirrored_uvs_in_pieces_equal_one_call() {
    // The half x < 0 mirrors u (the orientation flips across the mirror line).
    let mut m = sphere(24, 40, 0.01, 6);
    for (q, t) in m.p.iter().zip(m.uv.iter_mut()) {
        if q[0] < 0.0 {
            t[0] = 1.0 - t[0];
        }
    }
    assert_equal_in_pieces("mirrored sphere", &m);
}

/// Zero texture area: whole bands of triangles (all UVs of some rows equal)
/// and scattered triangles with collinear UVs.
fn zero_area_sphere() -> M {
    let mut m = sphere(30, 40, 0.01, 6);
    let w = 41;
    for i in 0..m.uv.len() {
        let row = i / w;
        if (8..=11).contains(&row) {
            m.uv[i] = [0.25, 0.25];
        }
        if row == 20 && i % 3 == 0 {
            m.uv[i] = m.uv[i - w];
        }
    }
    m
}

#[test]
fn zero_texture_area_in_pieces_equal_one_call() {
    assert_equal_in_pieces("sphere with zero-UV-area bands", &zero_area_sphere());
}

#[test]
fn degenerate_triangles_in_pieces_equal_one_call() {
    // Besides the poles: triangles repeating a vertex, and triangles with two
    // distinct vertices at one position, spread through the mesh.
    let mut m = sphere(20, 30, 0.01, 7);
    let n = m.t.len();
    for k in (0..n).step_by(13) {
        let [a, b, _] = m.t[k];
        m.t.insert(k, [a, a, b]);
    }
    for k in (5..m.t.len()).step_by(29) {
        let [a, b, c] = m.t[k];
        let i = m.p.len() as u32;
        m.p.push(m.p[a as usize]);
        m.n.push(m.n[b as usize]);
        m.uv.push(m.uv[c as usize]);
        m.t.insert(k, [i, a, c]);
    }
    assert_equal_in_pieces("sphere with degenerate triangles", &m);
}

#[test]
fn non_manifold_sides_in_pieces_equal_one_call() {
    // Fins: extra triangles on existing sides (three triangles per side).
    let mut m = sphere(16, 24, 0.01, 8);
    let n = m.t.len();
    for k in (0..n).step_by(17) {
        let [a, b, _] = m.t[k];
        let i = m.p.len() as u32;
        let q = m.p[a as usize];
        m.p.push([q[0] * 1.3, q[1] * 1.3, q[2] * 1.3]);
        m.n.push(m.n[a as usize]);
        m.uv.push([m.uv[a as usize][0] + 0.01, m.uv[a as usize][1] + 0.02]);
        m.t.push([b, a, i]);
    }
    assert_equal_in_pieces("sphere with fins", &m);
    // Fins in the middle of the triangle order too.
    let fins = m.t.split_off(n);
    for (k, f) in fins.into_iter().enumerate() {
        m.t.insert(k * 13, f);
    }
    assert_equal_in_pieces("sphere with fins in between", &m);
}

fn from_mesh(m: texspace_mesh::Mesh) -> M {
    let n = match &m.normals {
        Some(n) => n.clone(),
        None => m.area_weighted_normals(),
    };
    M { p: m.positions, n, uv: m.uvs, t: m.indices }
}

#[test]
fn shared_meshes_in_pieces_equal_one_call() {
    let Some(dir) = common::shared_dir() else {
        return;
    };
    let mut files = vec![];
    let mut stack = vec![dir.join("data/meshes")];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if matches!(p.extension().and_then(|x| x.to_str()), Some("obj" | "glb" | "gltf")) {
                files.push(p);
            }
        }
    }
    files.sort();
    let mut tested = 0;
    for f in files {
        let m = match read_mesh(&f, &ReadOptions::default()) {
            Ok(m) if !m.uvs.is_empty() && !m.indices.is_empty() => m,
            Ok(_) => {
                eprintln!("{}: no texture coordinates; skipped", f.display());
                continue;
            }
            Err(e) => {
                eprintln!("{}: not read ({e}); skipped", f.display());
                continue;
            }
        };
        let m = from_mesh(m);
        for piece in [64, 1000] {
            if m.t.len() < 2 * piece {
                continue;
            }
            let (same, split) = compare(&m, &opts(piece, Halo::Full, true));
            eprintln!("{}: {} triangles, pieces of {piece}: {split:?}", f.display(), m.t.len());
            assert!(same, "{}: pieces of {piece} differ from one call", f.display());
        }
        tested += 1;
    }
    assert!(tested >= 5, "only {tested} shared meshes read");
}

/// A jittered grid patch (open: boundary fans), columns of u mirrored at
/// random, patches of UVs collapsed to a point (zero texture area), and the
/// triangles shuffled in runs.
fn patch(k: u32, seed: u64) -> M {
    let mut rnd = common::xorshift(seed);
    let (mut p, mut n, mut uv, mut t) = (vec![], vec![], vec![], vec![]);
    let flip: Vec<bool> = (0..=k).map(|_| rnd(3) == 0).collect();
    let collapse = |i: u32, j: u32, c: &[(u32, u32)]| c.iter().any(|&(a, b)| i.abs_diff(a) <= 1 && j.abs_diff(b) <= 1);
    let centres: Vec<(u32, u32)> = (0..(k / 3).max(1)).map(|_| (rnd(k as u64 + 1) as u32, rnd(k as u64 + 1) as u32)).collect();
    for i in 0..=k {
        for j in 0..=k {
            let z = (rnd(1000) as f32) * 1e-4;
            p.push([j as f32 + (rnd(100) as f32) * 1e-3, i as f32, z]);
            n.push([0.0, 0.0, 1.0]);
            let u = j as f32 / k as f32;
            let u = if flip[j as usize] { 1.0 - u } else { u };
            let w = if collapse(i, j, &centres) { [0.5, 0.5] } else { [u, i as f32 / k as f32] };
            uv.push(w);
        }
    }
    let w = k + 1;
    for i in 0..k {
        for j in 0..k {
            let (a, b, c, d) = (i * w + j, i * w + j + 1, (i + 1) * w + j, (i + 1) * w + j + 1);
            t.push([a, b, c]);
            t.push([b, d, c]);
        }
    }
    let len = t.len();
    for _ in 0..len / 4 {
        let a = rnd(len as u64) as usize;
        let b = (a + rnd(40) as usize).min(len - 1);
        t.swap(a, b);
    }
    M { p, n, uv, t }
}

#[test]
fn random_patches_in_pieces_equal_one_call_and_need_the_grown_halo() {
    let mut one_ring_differs = 0;
    for seed in 1..120u64 {
        let m = patch(6 + (seed % 9) as u32, seed);
        let (same, split) = compare(&m, &opts(5, Halo::Full, true));
        assert!(matches!(split, Split::Pieces(_)), "patch {seed}: went whole ({split:?})");
        assert!(same, "patch {seed}: pieces differ from one call");
        if !compare(&m, &opts(5, Halo::OneRing, true)).0 {
            one_ring_differs += 1;
        }
    }
    // Without the halo grown through zero-area triangles, many differ.
    assert!(one_ring_differs >= 20, "one ring differed on only {one_ring_differs} patches");
}

#[test]
fn a_link_the_whole_call_loses_sends_the_mesh_whole() {
    // Found by search: meshes where one whole call's edge sort leaves a
    // shared side unlinked and that changes tangents. Without the check,
    // pieces (which link it) differ; with it, the mesh goes whole.
    for (what, m) in [("sphere 12×14 #723", sphere(12, 14, 0.02, 723)), ("patch 3 #968", patch(3, 968))] {
        let (same, split) = compare(&m, &opts(5, Halo::Full, true));
        assert!(matches!(split, Split::Whole(_)), "{what}: went in pieces");
        assert!(same, "{what}");
        assert!(!compare(&m, &opts(5, Halo::Full, false)).0, "{what}: unchecked pieces agree; the mesh does not exercise the check");
    }
}

/// A wider search over spheres, patches and fins (2,500 meshes, about 20 s
/// in a debug build; run by hand with `--ignored`): pieces always equal one
/// call, and every mesh where unchecked pieces differ is one the check sends
/// whole. The meshes in the test above were found this way.
#[test]
#[ignore]
fn search_for_lost_links() {
    let (mut hit, mut diff) = (0, 0);
    for seed in 1..2500u64 {
        let mut m = if seed % 2 == 0 {
            patch(3 + (seed % 11) as u32, seed)
        } else {
            let mut m = sphere(4 + (seed % 13) as u32, 5 + (seed % 17) as u32, 0.02, seed);
            if seed % 4 == 1 {
                for (q, t) in m.p.iter().zip(m.uv.iter_mut()) {
                    if q[0] < 0.0 {
                        t[0] = 1.0 - t[0];
                    }
                }
            }
            m
        };
        if seed % 3 == 0 {
            let n = m.t.len();
            for k in (seed as usize % 5..n).step_by(7) {
                let [a, b, _] = m.t[k];
                let i = m.p.len() as u32;
                let q = m.p[a as usize];
                m.p.push([q[0] * 1.3 + 0.1, q[1] * 1.3, q[2] * 1.3 + 0.2]);
                m.n.push(m.n[a as usize]);
                m.uv.push([m.uv[a as usize][0] + 0.01, m.uv[a as usize][1] + 0.02]);
                let f = if k % 2 == 0 { [b, a, i] } else { [a, b, i] };
                m.t.insert((k * 7919) % m.t.len(), f);
            }
        }
        if m.t.len() < 10 {
            continue;
        }
        let (same, split) = compare(&m, &opts(5, Halo::Full, true));
        assert!(same, "seed {seed} {split:?}");
        let whole = matches!(split, Split::Whole(_));
        let (usame, _) = compare(&m, &opts(5, Halo::Full, false));
        if whole {
            hit += 1;
        }
        if !usame {
            diff += 1;
        }
        if whole || !usame {
            eprintln!("seed {seed}: {split:?} unchecked-same {usame}");
        }
        assert!(usame || whole, "seed {seed}: quirk missed");
    }
    eprintln!("hits {hit} diffs {diff}");
}

#[test]
fn weld_classes_mixing_signed_zeros_go_whole_and_agree() {
    // Corners welded by MikkTSpace (0.0 == -0.0) whose bits differ: which
    // one's bits a whole call uses depends on the whole mesh.
    let mut m = sphere(12, 24, 0.0, 1);
    let n = m.t.len();
    for k in (0..n).step_by(2) {
        for c in 0..3 {
            let v = m.t[k][c] as usize;
            if m.p[v][2] == 0.0 && m.p[v][2].is_sign_positive() {
                let i = m.p.len() as u32;
                m.p.push([m.p[v][0], m.p[v][1], -0.0]);
                m.n.push(m.n[v]);
                m.uv.push(m.uv[v]);
                m.t[k][c] = i;
            }
        }
    }
    for piece in [7, 31] {
        let (same, split) = compare(&m, &opts(piece, Halo::Full, true));
        assert_eq!(split, Split::Whole("a weld class with both 0.0 and -0.0"), "pieces of {piece}");
        assert!(same);
    }
}
