use super::*;

const P: [f32; 9] = [0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 1.0, 0.0];
const C: [f32; 6] = [0.0, 0.0, 1.0, 0.0, 0.0, 1.0];

#[test]
fn worked_example_through_the_flat_api() {
    let mut out = [0.0f32; 9];
    let mut st = [9u8; 1];
    frames(&P, &C, Indices::None, options(2, 0.0, 1.0, 0).unwrap(), &mut out, &mut st).unwrap();
    assert_eq!(out, [2.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 2.0]);
    assert_eq!(st, [0]);
}

#[test]
fn errors_name_the_triangle_for_every_index_type() {
    let mut out = [0.0f32; 9];
    let mut st = [0u8; 1];
    let o = FrameOptions::default();
    let e = frames(&P, &C, Indices::U32(&[0, 1, 7]), o, &mut out, &mut st).unwrap_err();
    assert!(e.contains("triangle 0, corner 2: vertex index 7 is out of range (there are 3 vertices)"), "{e}");
    let e = frames(&P, &C, Indices::U16(&[0, 3, 1]), o, &mut out, &mut st).unwrap_err();
    assert!(e.contains("triangle 0, corner 1: vertex index 3"), "{e}");
    let e = frames(&P, &C, Indices::U8(&[9, 1, 2]), o, &mut out, &mut st).unwrap_err();
    assert!(e.contains("triangle 0, corner 0: vertex index 9"), "{e}");
    let e = frames(&P, &C, Indices::I32(&[0, -1, 2]), o, &mut out, &mut st).unwrap_err();
    assert!(e.contains("triangle 0, corner 1: vertex index -1 is out of range"), "{e}");
    // Widened indices give the u32 result.
    let mut a = [0.0f32; 9];
    frames(&P, &C, Indices::U8(&[0, 1, 2]), o, &mut a, &mut st).unwrap();
    frames(&P, &C, Indices::I32(&[0, 1, 2]), o, &mut out, &mut st).unwrap();
    assert_eq!(a, out);
}

#[test]
fn a_non_finite_coordinate_of_a_used_vertex_is_an_error_naming_it() {
    let mut p = P;
    p[7] = f32::NAN;
    let mut out = [0.0f32; 9];
    let mut st = [0u8; 1];
    let o = FrameOptions::default();
    let e = frames(&p, &C, Indices::None, o, &mut out, &mut st).unwrap_err();
    assert_eq!(e, "positions: vertex 2 has a non-finite coordinate (y = NaN), used by triangle 0");
    let mut c = C;
    c[2] = f32::NEG_INFINITY;
    let e = frames(&P, &c, Indices::None, o, &mut out, &mut st).unwrap_err();
    assert_eq!(e, "uvs: vertex 1 has a non-finite coordinate (s = -Infinity), used by triangle 0");
    let mut l = vec![0.0f32; 3];
    let e = lights(&P, &c, Indices::None, o, &[0.0, 0.0, 1.0], false, &mut l, &mut st).unwrap_err();
    assert!(e.starts_with("uvs: vertex 1"), "{e}");
    let e = vertex_frames(&P, &c, Indices::None, o, None).err().unwrap();
    assert!(e.starts_with("uvs: vertex 1"), "{e}");
    // A vertex no triangle uses does not matter.
    let p4: Vec<f32> = P.iter().copied().chain([f32::NAN, 0.0, 0.0]).collect();
    let c4: Vec<f32> = C.iter().copied().chain([0.0, f32::INFINITY]).collect();
    frames(&p4, &c4, Indices::U32(&[0, 1, 2]), o, &mut out, &mut st).unwrap();
    assert_eq!(st, [0]);
}

/// A wavy grid with stretched, sheared uvs (b/a varies from triangle to
/// triangle), a mirrored strip, and a degenerate triangle.
fn grid(n: usize) -> (Vec<f32>, Vec<f32>, Vec<u32>) {
    let mut p = Vec::new();
    let mut c = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let (x, y) = (i as f32 / n as f32, j as f32 / n as f32);
            p.extend([x, y, 0.2 * (7.0 * x).sin() * (5.0 * y).cos()]);
            let s = x * (1.0 + 2.0 * y) + 0.3 * y * y;
            c.extend([if j > n / 2 { s } else { -s }, y * (0.5 + x)]);
        }
    }
    let mut ix = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let a = (j * (n + 1) + i) as u32;
            let r = (n + 1) as u32;
            ix.extend([a, a + 1, a + r + 1, a, a + r + 1, a + r]);
        }
    }
    ix.extend([0, 0, 1]);
    (p, c, ix)
}

#[test]
fn vertex_frames_with_and_without_triangle_output_agree() {
    let (p, c, ix) = grid(23);
    let t = ix.len() / 3;
    let o = options(6, 0.0, 1.5, 0).unwrap();
    let a = vertex_frames(&p, &c, Indices::U32(&ix), o, None).unwrap();
    let (mut tf, mut ts) = (vec![0.0f32; 9 * t], vec![0u8; t]);
    let b = vertex_frames(&p, &c, Indices::U32(&ix), o, Some((&mut tf, &mut ts))).unwrap();
    assert_eq!(a.matrices.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), b.matrices.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
    assert_eq!(a.frames.indices, b.frames.indices);
    assert_eq!(a.frames.remap, b.frames.remap);
    let (mut f, mut s) = (vec![0.0f32; 9 * t], vec![0u8; t]);
    frames(&p, &c, Indices::U32(&ix), o, &mut f, &mut s).unwrap();
    assert_eq!(tf, f);
    assert_eq!(ts, s);
    assert!(s.iter().any(|&x| x != 0), "the grid has a degenerate triangle: {:?}", s.iter().filter(|&&x| x != 0).collect::<Vec<_>>());
    assert!(a.frames.len() > p.len() / 3, "split vertices: {} of {}", a.frames.len(), p.len() / 3);
}

#[test]
fn the_scale_table_equals_vertex_frames_at_each_rule() {
    let (p, c, ix) = grid(31);
    let built = vertex_frames(&p, &c, Indices::U32(&ix), options(6, 0.0, 1.0, 0).unwrap(), None).unwrap();
    let n = built.frames.len();
    let flat: Vec<u32> = built.frames.indices.iter().flatten().copied().collect();
    let m = Mesh::new(&p, &c, Indices::U32(&ix)).unwrap();
    let mut table = vec![0.0f32; SCALE_COLUMNS * n];
    vertex_scale_table(&m, &flat, &mut table).unwrap();
    let mut spread = (f32::MAX, 0.0f32);
    let mut worst = 0.0f32;
    for col in 0..SCALE_COLUMNS {
        let rule = if col < 7 { col as u32 } else { RULE_FIXED };
        let fresh = vertex_frames(&p, &c, Indices::U32(&ix), options(rule, 1.0, 1.0, 0).unwrap(), None).unwrap();
        assert_eq!(fresh.frames.indices, built.frames.indices, "the fans do not depend on the rule");
        for v in 0..n {
            let want = fresh.frames.normal_scale[v];
            let got = table[col * n + v];
            // 0 marks a vertex without OK triangles (b/a 1 for every rule).
            let got = if got == 0.0 { 1.0 } else { got };
            // The same sums in the same order as the core today (bit for bit);
            // f32 rounding is what a different accumulation may change.
            worst = worst.max(((got - want) / want).abs());
            spread = (spread.0.min(want), spread.1.max(want));
        }
    }
    assert!(worst < 1e-5, "relative difference {worst:e}");
    assert!(spread.1 > 1.5 * spread.0, "b/a varies over the mesh and the rules: {spread:?}");
    // A plain (unweighted) mean is further off than that, so the comparison can fail.
    let upper = vertex_frames(&p, &c, Indices::U32(&ix), options(2, 0.0, 1.0, 0).unwrap(), None).unwrap();
    let t = ix.len() / 3;
    let (mut f, mut s) = (vec![0.0f32; 9 * t], vec![0u8; t]);
    frames(&p, &c, Indices::U32(&ix), options(2, 0.0, 1.0, 0).unwrap(), &mut f, &mut s).unwrap();
    let mut plain = vec![(0.0f64, 0.0f64); n];
    for (ci, &v) in flat.iter().enumerate() {
        if s[ci / 3] == 0 {
            let r = &f[9 * (ci / 3) + 6..9 * (ci / 3) + 9];
            plain[v as usize].0 += ((r[0] * r[0] + r[1] * r[1] + r[2] * r[2]) as f64).sqrt();
            plain[v as usize].1 += 1.0;
        }
    }
    let off = (0..n).map(|v| ((plain[v].0 / plain[v].1.max(1.0)) as f32 - upper.frames.normal_scale[v]).abs() / upper.frames.normal_scale[v]).fold(0.0f32, f32::max);
    assert!(off > 1e-3, "the plain mean differs by {off:e}");
}

#[test]
fn the_scale_table_marks_vertices_without_ok_triangles() {
    // An OK triangle and, on vertices of its own, a collinear one: the
    // core gives those vertices b/a = 1 (fallback); the table marks them 0.
    let p: Vec<f32> = P.iter().copied().chain([0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 2.0, 2.0, 1.0]).collect();
    let c: Vec<f32> = C.iter().copied().chain(C).collect();
    let ix = [0u32, 1, 2, 3, 4, 5];
    let vf = vertex_frames(&p, &c, Indices::U32(&ix), options(2, 0.0, 1.0, 0).unwrap(), None).unwrap();
    let n = vf.frames.len();
    assert_eq!(n, 6);
    let flat: Vec<u32> = vf.frames.indices.iter().flatten().copied().collect();
    let m = Mesh::new(&p, &c, Indices::U32(&ix)).unwrap();
    let mut table = vec![9.0f32; SCALE_COLUMNS * n];
    vertex_scale_table(&m, &flat, &mut table).unwrap();
    for v in 0..n {
        let fallback = vf.frames.status[v].0 & texspace::VertexStatus::FALLBACK.0 != 0;
        assert_eq!(fallback, flat[3..].contains(&(v as u32)), "vertex {v}");
        for col in 0..SCALE_COLUMNS {
            assert_eq!(table[col * n + v] == 0.0, fallback, "vertex {v}, column {col}");
        }
        if fallback {
            assert_eq!(vf.frames.normal_scale[v], 1.0);
        }
    }
}

#[test]
fn the_scale_table_checks_its_arguments() {
    let (p, c, ix) = grid(3);
    let t = ix.len() / 3;
    let m = Mesh::new(&p, &c, Indices::U32(&ix)).unwrap();
    let mut out = vec![0.0f32; SCALE_COLUMNS * 4];
    let vi = vec![5u32; 3 * t];
    let e = vertex_scale_table(&m, &vi, &mut out).unwrap_err();
    assert!(e.contains("output vertex index 5 of corner 0 is out of range (there are 4 output vertices)"), "{e}");
    let e = vertex_scale_table(&m, &vi[1..], &mut out).unwrap_err();
    assert!(e.contains("need"), "{e}");
}

#[test]
fn frames_range_over_consecutive_ranges_is_frames_and_names_triangles_in_the_whole_mesh() {
    // A strip of 11 triangles (one degenerate), soup and indexed.
    let n = 11;
    let mut p = Vec::new();
    let mut c = Vec::new();
    for i in 0..n + 2 {
        let x = i as f32;
        p.extend([x, (i % 2) as f32, 0.1 * x * x]);
        c.extend([0.5 * x, (i % 2) as f32]);
    }
    // Vertex 6 at vertex 5's uv: triangles 4, 5 and 6 have a repeated uv.
    c[12] = c[10];
    c[13] = c[11];
    let ix: Vec<u32> = (0..n as u32).flat_map(|t| [t, t + 1, t + 2]).collect();
    let soup_p: Vec<f32> = ix.iter().flat_map(|&v| p[3 * v as usize..3 * v as usize + 3].to_vec()).collect();
    let soup_c: Vec<f32> = ix.iter().flat_map(|&v| c[2 * v as usize..2 * v as usize + 2].to_vec()).collect();
    let o = FrameOptions::default();
    for (pp, cc, idx) in [(&p, &c, Indices::U32(&ix)), (&soup_p, &soup_c, Indices::None)] {
        let (mut whole, mut st) = (vec![0.0f32; 9 * n], vec![0u8; n]);
        frames(pp, cc, idx, o, &mut whole, &mut st).unwrap();
        assert!(st.iter().any(|&s| s != 0), "the strip has a degenerate triangle");
        for step in [1, 3, 4, 5, 11] {
            let (mut parts, mut ps) = (vec![0.0f32; 9 * n], vec![9u8; n]);
            for first in (0..n).step_by(step) {
                let k = step.min(n - first);
                frames_range(pp, cc, idx, o, first, &mut parts[9 * first..9 * (first + k)], &mut ps[first..first + k]).unwrap();
            }
            assert_eq!(parts.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), whole.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), "step {step}");
            assert_eq!(ps, st);
        }
    }
    // The same by parts of the index list (frames_part).
    let (mut whole, mut st) = (vec![0.0f32; 9 * n], vec![0u8; n]);
    frames(&p, &c, Indices::U32(&ix), o, &mut whole, &mut st).unwrap();
    for step in [1, 4, 11] {
        let (mut parts, mut ps) = (vec![0.0f32; 9 * n], vec![9u8; n]);
        for first in (0..n).step_by(step) {
            let k = step.min(n - first);
            frames_part(&p, &c, &ix[3 * first..3 * (first + k)], o, first, &mut parts[9 * first..9 * (first + k)], &mut ps[first..first + k]).unwrap();
        }
        assert_eq!(parts.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), whole.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), "part step {step}");
        assert_eq!(ps, st);
    }
    // A bad index of triangle 9, found by the range 8..10, is named as triangle 9.
    let mut bad = ix.clone();
    bad[3 * 9 + 1] = 99;
    let (mut out, mut st) = ([0.0f32; 18], [0u8; 2]);
    let e = frames_range(&p, &c, Indices::U32(&bad), o, 8, &mut out, &mut st).unwrap_err();
    assert!(e.contains("triangle 9, corner 1: vertex index 99 is out of range"), "{e}");
    let e = frames_part(&p, &c, &bad[24..30], o, 8, &mut out, &mut st).unwrap_err();
    assert!(e.contains("triangle 9, corner 1: vertex index 99 is out of range"), "{e}");
    let mut nan = p.clone();
    nan[3 * 11 + 2] = f32::NAN; // vertex 11: triangles 9, 10 (and 11, outside this part)
    let e = frames_part(&nan, &c, &ix[27..33], o, 9, &mut out, &mut st).unwrap_err();
    assert_eq!(e, "positions: vertex 11 has a non-finite coordinate (z = NaN), used by triangle 9");
    // A range past the end is an error, not a panic.
    let e = frames_range(&p, &c, Indices::U32(&ix), o, 10, &mut out, &mut st).unwrap_err();
    assert!(e.contains("out of range"), "{e}");
}

#[test]
fn a_vertex_slot_gives_vertex_frames_bit_for_bit_and_reuses_its_memory() {
    let (p, c, ix) = grid(24);
    let bits = |a: &[f32]| a.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let mut slot = VertexSlot::default();
    let mut first_ptr = None;
    // Rules that change b/a (row 2), then the first rule again: each call
    // must give what a fresh vertex_frames gives, not a leftover.
    for (k, rule) in [6u32, 0, 4, 6].into_iter().enumerate() {
        let o = options(rule, 0.0, 1.0 + k as f64, 0).unwrap();
        let want = vertex_frames(&p, &c, Indices::U32(&ix), o, None).unwrap();
        slot.compute(&p, &c, Indices::U32(&ix), o).unwrap();
        let got = slot.result();
        assert_eq!(bits(&got.matrices), bits(&want.matrices), "rule {rule}");
        assert_eq!(got.frames.status, want.frames.status);
        assert_eq!(got.frames.remap, want.frames.remap);
        assert_eq!(got.frames.indices, want.frames.indices);
        let ptr = (got.matrices.as_ptr(), got.frames.indices.as_ptr(), got.frames.remap.as_ptr());
        // After the first call the slot's vectors keep their memory (JavaScript's views stay valid).
        assert_eq!(*first_ptr.get_or_insert(ptr), ptr, "call {k} moved the result");
    }
    // Errors are the flat API's.
    let mut bad = ix.clone();
    bad[7] = 9999;
    let e = slot.compute(&p, &c, Indices::U32(&bad), FrameOptions::default()).unwrap_err();
    assert!(e.contains("triangle 2, corner 1: vertex index 9999 is out of range"), "{e}");
    let e = slot.compute(&p, &c, Indices::U32(&ix), options(6, 0.0, 1.0, 1).unwrap()).unwrap_err();
    assert!(e.contains("mode must be direction"), "{e}");
}
