//! The header against the library: struct layout and constants as the C
//! compiler sees them, the declared functions against the exported ones,
//! and a few calls through the ABI from Rust.

use super::*;
use crate::input::*;
use core::mem::{offset_of, size_of};
use std::ffi::CStr;
use std::path::PathBuf;
use std::process::Command;

fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Compiles a C program printing what the header defines, as `name value`
/// lines; `None` (with a message) where no C compiler runs.
fn c_values() -> Option<Vec<(String, String)>> {
    let dir = std::env::temp_dir().join(format!("texspace-c-probe-{}", std::process::id()));
    std::fs::create_dir_all(&dir).ok()?;
    let src = dir.join("probe.c");
    let mut prog = String::from(
        "#include <stdio.h>\n#include <stddef.h>\n#include \"texspace.h\"\n#define P(x) printf(\"%s\\t%lld\\n\", #x, (long long)(x))\nint main(void) {\n",
    );
    for f in ["size", "rule", "fixed_scale", "depth", "mode", "threads", "flags"] {
        prog += &format!("P(offsetof(texspace_options, {f})); P(sizeof(((texspace_options*)0)->{f}));\n");
    }
    prog += "P(sizeof(texspace_options)); P(_Alignof(texspace_options)); P(sizeof(texspace_rule)); P(sizeof(texspace_mode));\n";
    for (name, _) in constants() {
        prog += &format!("P({name});\n");
    }
    prog += "printf(\"TEXSPACE_VERSION\\t%s\\n\", TEXSPACE_VERSION);\nreturn 0;\n}\n";
    std::fs::write(&src, prog).ok()?;
    let exe = dir.join("probe");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let built = Command::new(&cc)
        .args(["-std=c11", "-Wall", "-Wextra", "-Werror", "-pedantic", "-I"])
        .arg(crate_dir().join("include"))
        .arg(&src)
        .arg("-o")
        .arg(&exe)
        .status();
    match built {
        Ok(s) if s.success() => {}
        Ok(s) => panic!("the probe did not compile against texspace.h ({s})"),
        Err(e) => {
            eprintln!("skipped: no C compiler `{cc}` ({e}); tests.d/c.sh checks the header against the library too");
            return None;
        }
    }
    let out = Command::new(&exe).output().expect("run the probe");
    let _ = std::fs::remove_dir_all(&dir);
    Some(
        String::from_utf8(out.stdout)
            .unwrap()
            .lines()
            .map(|l| {
                let (k, v) = l.split_once('\t').unwrap();
                (k.to_string(), v.to_string())
            })
            .collect(),
    )
}

/// Every constant of the header with this library's value.
fn constants() -> Vec<(&'static str, i64)> {
    vec![
        ("TEXSPACE_OK", TEXSPACE_OK as i64),
        ("TEXSPACE_ERROR_NULL", TEXSPACE_ERROR_NULL as i64),
        ("TEXSPACE_ERROR_INDEX_OUT_OF_RANGE", TEXSPACE_ERROR_INDEX_OUT_OF_RANGE as i64),
        ("TEXSPACE_ERROR_NON_FINITE", TEXSPACE_ERROR_NON_FINITE as i64),
        ("TEXSPACE_ERROR_BAD_OPTION", TEXSPACE_ERROR_BAD_OPTION as i64),
        ("TEXSPACE_ERROR_OPTIONS_SIZE", TEXSPACE_ERROR_OPTIONS_SIZE as i64),
        ("TEXSPACE_ERROR_BAD_ARGUMENT", TEXSPACE_ERROR_BAD_ARGUMENT as i64),
        ("TEXSPACE_ERROR_OUT_OF_MEMORY", TEXSPACE_ERROR_OUT_OF_MEMORY as i64),
        ("TEXSPACE_ERROR_INTERNAL", TEXSPACE_ERROR_INTERNAL as i64),
        ("TEXSPACE_STATUS_OK", Status::OK.0 as i64),
        ("TEXSPACE_STATUS_DEGENERATE_POSITIONS", Status::DEGENERATE_POSITIONS.0 as i64),
        ("TEXSPACE_STATUS_DEGENERATE_UVS", Status::DEGENERATE_UVS.0 as i64),
        ("TEXSPACE_STATUS_NON_FINITE", Status::NON_FINITE.0 as i64),
        ("TEXSPACE_STATUS_OUT_OF_RANGE", Status::OUT_OF_RANGE.0 as i64),
        ("TEXSPACE_MAX_THREADS", MAX_THREADS as i64),
        ("TEXSPACE_FLAG_SINGLE_PASS", FLAG_SINGLE_PASS as i64),
        ("TEXSPACE_VERTEX_BORROWED", texspace_core::VertexStatus::BORROWED.0 as i64),
        ("TEXSPACE_VERTEX_FALLBACK", texspace_core::VertexStatus::FALLBACK.0 as i64),
        ("TEXSPACE_VERTEX_SPLIT", texspace_core::VertexStatus::SPLIT.0 as i64),
        ("TEXSPACE_RULE_ESTIMATE", RULE_ESTIMATE as i64),
        ("TEXSPACE_RULE_ISOTROPIC", RULE_ISOTROPIC as i64),
        ("TEXSPACE_RULE_LOWER", RULE_LOWER as i64),
        ("TEXSPACE_RULE_UPPER", RULE_UPPER as i64),
        ("TEXSPACE_RULE_ARITHMETIC", RULE_ARITHMETIC as i64),
        ("TEXSPACE_RULE_GEOMETRIC", RULE_GEOMETRIC as i64),
        ("TEXSPACE_RULE_HARMONIC", RULE_HARMONIC as i64),
        ("TEXSPACE_RULE_FIXED", RULE_FIXED as i64),
        ("TEXSPACE_MODE_DIRECTION", MODE_DIRECTION as i64),
        ("TEXSPACE_MODE_VECTOR", MODE_VECTOR as i64),
        ("TEXSPACE_VERSION_MAJOR", env!("CARGO_PKG_VERSION_MAJOR").parse().unwrap()),
        ("TEXSPACE_VERSION_MINOR", env!("CARGO_PKG_VERSION_MINOR").parse().unwrap()),
        ("TEXSPACE_VERSION_PATCH", env!("CARGO_PKG_VERSION_PATCH").parse().unwrap()),
    ]
}

#[test]
fn options_layout_and_constants_match_the_c_compiler() {
    let Some(c) = c_values() else { return };
    let get = |k: &str| {
        c.iter()
            .find(|(n, _)| n == k)
            .unwrap_or_else(|| panic!("{k} not printed"))
            .1
            .clone()
    };
    type O = texspace_options;
    let fields = [
        ("size", offset_of!(O, size), 4),
        ("rule", offset_of!(O, rule), 4),
        ("fixed_scale", offset_of!(O, fixed_scale), 4),
        ("depth", offset_of!(O, depth), 4),
        ("mode", offset_of!(O, mode), 4),
        ("threads", offset_of!(O, threads), 4),
        ("flags", offset_of!(O, flags), 4),
    ];
    for (f, off, size) in fields {
        assert_eq!(get(&format!("offsetof(texspace_options, {f})")), off.to_string(), "offset of {f}");
        assert_eq!(get(&format!("sizeof(((texspace_options*)0)->{f})")), size.to_string(), "size of {f}");
    }
    assert_eq!(get("sizeof(texspace_options)"), size_of::<O>().to_string());
    assert_eq!(get("_Alignof(texspace_options)"), core::mem::align_of::<O>().to_string());
    assert_eq!(get("sizeof(texspace_rule)"), "4");
    assert_eq!(get("sizeof(texspace_mode)"), "4");
    for (name, value) in constants() {
        assert_eq!(get(name), value.to_string(), "{name}");
    }
    assert_eq!(get("TEXSPACE_VERSION"), env!("CARGO_PKG_VERSION"));
}

/// The `texspace_*` names in `text` that follow `after` (skipping `*` and
/// spaces) and are followed by `end`.
fn names(text: &str, after: &str, end: char) -> Vec<String> {
    let mut v: Vec<String> = text
        .match_indices(after)
        .filter_map(|(i, _)| {
            let rest = &text[i + after.len()..];
            let rest = rest.trim_start_matches(['*', ' ']);
            let stop = rest.find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))?;
            (rest[stop..].starts_with(end) && rest.starts_with("texspace_")).then(|| rest[..stop].to_string())
        })
        .collect();
    v.sort();
    v.dedup();
    v
}

#[test]
fn the_header_declares_exactly_the_exported_functions() {
    let header = std::fs::read_to_string(crate_dir().join("include/texspace.h")).unwrap();
    let source = std::fs::read_to_string(crate_dir().join("src/lib.rs")).unwrap();
    let mut declared = Vec::new();
    for ty in ["void ", "int ", "const char* "] {
        declared.extend(names(&header, ty, '('));
    }
    declared.sort();
    // Functions written out, and those the `exported!` macro makes (its
    // invocations list the names after the scalar type).
    let mut exported = names(&source, "extern \"C\" fn ", '(');
    for inv in source.match_indices("\nexported").filter(|(i, _)| source[*i..].contains('(')).map(|(i, _)| &source[i..]) {
        if !inv[1..].starts_with("exported!(") && !inv[1..].starts_with("exported_vertex!(") {
            continue;
        }
        let args = &inv[inv.find('(').unwrap() + 1..inv.find(')').unwrap()];
        exported.extend(args.split(',').skip(1).map(|a| a.trim().to_string()));
    }
    exported.sort();
    assert_eq!(exported.len(), 12, "{exported:?}");
    assert_eq!(declared, exported);
}

#[test]
fn status_names_are_the_cores() {
    for code in 0..=255u8 {
        let c = unsafe { CStr::from_ptr(texspace_status_name(code as u32)) };
        assert_eq!(c.to_str().unwrap(), Status(code).name(), "status {code}");
    }
    let c = unsafe { CStr::from_ptr(texspace_status_name(256)) };
    assert_eq!(c.to_str().unwrap(), "invalid status");
}

fn last_error() -> String {
    unsafe { CStr::from_ptr(texspace_last_error()) }.to_string_lossy().into_owned()
}

#[test]
fn worked_example_through_the_abi_is_the_cores_texture_frame() {
    // SPEC §9, every rule, in f64, interleaved (xyz st) against the core.
    let p = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let c = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
    let buf: Vec<f64> = (0..3).flat_map(|i| [p[i][0], p[i][1], p[i][2], c[i][0], c[i][1]]).collect();
    for rule in 0..=RULE_FIXED {
        let mut o = texspace_options::default();
        unsafe { texspace_options_default(&mut o) };
        o.rule = rule;
        o.fixed_scale = 0.75;
        let opts = unsafe { input::options(&o) }.unwrap().batch;
        let want = texspace_core::texture_frame(&p, &c, &opts.frame);
        let mut m = [0.0f64; 9];
        let mut st = [9u8];
        let r = unsafe {
            texspace_frames_f64(m.as_mut_ptr(), st.as_mut_ptr(), core::ptr::null(), 1, buf.as_ptr(), 40, buf.as_ptr().add(3), 40, 3, &o)
        };
        assert_eq!(r, 0, "{}", last_error());
        assert_eq!(m, *want.matrix.as_flattened(), "rule {rule}");
        assert_eq!(st[0], 0);
        // b/a of SPEC §9 by hand (estimate sqrt(2.5), isotropic |q0|/|d0| = 2, lower 1, upper 2, ...).
        let ba = [2.5f64.sqrt(), 2.0, 1.0, 2.0, 1.5, 2f64.sqrt(), 4.0 / 3.0, 0.75][rule as usize];
        assert!((m[8] - ba).abs() <= 4.0 * f64::EPSILON * ba, "rule {rule}: b/a {} vs {ba}", m[8]);
        assert_eq!([m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7]], [2.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
    }
}

#[test]
fn an_error_writes_nothing_and_names_the_vertex() {
    let p = [0.0f32, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, f32::NAN, 0.0];
    let c = [0.0f32, 0.0, 1.0, 0.0, 0.0, 1.0];
    let mut m = [7.0f32; 9];
    let mut st = [9u8];
    let r = unsafe {
        texspace_frames_f32(m.as_mut_ptr(), st.as_mut_ptr(), core::ptr::null(), 1, p.as_ptr(), 0, c.as_ptr(), 0, 3, core::ptr::null())
    };
    assert_eq!(r, TEXSPACE_ERROR_NON_FINITE);
    assert_eq!((m, st), ([7.0; 9], [9]));
    assert_eq!(last_error(), "texspace_frames_f32: positions: vertex 2 is [0.0, NaN, 0.0]: every coordinate must be finite");
}

#[test]
fn vertex_frames_through_the_abi_are_the_cores_from_an_interleaved_buffer() {
    use texspace_core::{vertex, BatchOptions, MeshView};
    // A random indexed mesh with mirrored triangles (split vertices) and
    // repeated corners (degenerate triangles), as f32 xyz_st interleaved.
    let mut x = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    let v = 300;
    let p: Vec<[f32; 3]> = (0..v).map(|_| [next() as f32, next() as f32, next() as f32]).collect();
    let c: Vec<[f32; 2]> = (0..v).map(|_| [next() as f32, next() as f32]).collect();
    let ix: Vec<[u32; 3]> = (0..700)
        .map(|t| {
            let a = (next() * v as f64) as u32;
            if t % 50 == 0 { [a, a, (a + 1) % v as u32] } else { [a, (next() * v as f64) as u32, (next() * v as f64) as u32] }
        })
        .collect();
    let buf: Vec<f32> = (0..v).flat_map(|i| [p[i][0], p[i][1], p[i][2], c[i][0], c[i][1]]).collect();
    for rule in [RULE_ESTIMATE, RULE_GEOMETRIC] {
        let o = texspace_options { rule, ..Default::default() };
        let opts = unsafe { input::options(&o) }.unwrap().batch;
        let mesh = MeshView { positions: &p, uvs: &c, indices: Some(&ix) };
        let (want, _) = vertex::vertex_frames(&mesh, None, &BatchOptions { ..opts }).unwrap();
        assert!(want.status.iter().any(|s| s.contains(texspace_core::VertexStatus::SPLIT)));
        let (mut m, mut st, mut rm, mut vi, mut n) = (vec![7f32; 27 * ix.len()], vec![9u8; 3 * ix.len()], vec![0u32; 3 * ix.len()], vec![0u32; 3 * ix.len()], 0usize);
        let r = unsafe {
            texspace_vertex_frames_f32(
                m.as_mut_ptr(), st.as_mut_ptr(), rm.as_mut_ptr(), vi.as_mut_ptr(), &mut n, ix.as_ptr().cast(), ix.len(),
                buf.as_ptr(), 20, buf.as_ptr().add(3), 20, v, &o,
            )
        };
        assert_eq!(r, 0, "{}", last_error());
        assert_eq!(n, want.len());
        for i in 0..n {
            assert_eq!(m[9 * i..9 * i + 9], *want.matrix(i).as_flattened(), "vertex {i}");
        }
        assert!(m[9 * n..].iter().all(|&x| x == 7.0), "wrote past out_vertex_count");
        assert_eq!(st[..n], want.status.iter().map(|s| s.0).collect::<Vec<_>>());
        assert_eq!(rm[..n], want.remap[..]);
        assert_eq!(vi, want.indices.as_flattened());
    }
    // Mode vector is refused, naming the option; nothing is written.
    let mut o = texspace_options { mode: MODE_VECTOR, ..Default::default() };
    let (mut m, mut n) = (vec![7f32; 18 * v], 5usize);
    let r = unsafe {
        texspace_vertex_frames_f32(m.as_mut_ptr(), core::ptr::null_mut(), core::ptr::null_mut(), core::ptr::null_mut(), &mut n,
            ix.as_ptr().cast(), ix.len(), buf.as_ptr(), 20, buf.as_ptr().add(3), 20, v, &o)
    };
    assert_eq!((r, n), (TEXSPACE_ERROR_BAD_OPTION, 5));
    assert!(last_error().contains("options->mode"), "{}", last_error());
    assert!(m.iter().all(|&x| x == 7.0));
    o.mode = MODE_DIRECTION;
    let r = unsafe {
        texspace_vertex_frames_f32(m.as_mut_ptr(), core::ptr::null_mut(), core::ptr::null_mut(), core::ptr::null_mut(),
            core::ptr::null_mut(), ix.as_ptr().cast(), ix.len(), buf.as_ptr(), 20, buf.as_ptr().add(3), 20, v, &o)
    };
    assert_eq!(r, TEXSPACE_ERROR_NULL);
    assert!(m.iter().all(|&x| x == 7.0));
}

/// A random indexed mesh of `t` triangles over `v` vertices (f32), with
/// some repeated corners (degenerate triangles).
fn random_mesh(t: usize, v: usize, seed: u64) -> (Vec<[f32; 3]>, Vec<[f32; 2]>, Vec<[u32; 3]>) {
    let mut x = seed;
    let mut next = move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    let p: Vec<[f32; 3]> = (0..v).map(|_| [next() as f32, next() as f32, next() as f32]).collect();
    let c: Vec<[f32; 2]> = (0..v).map(|_| [next() as f32, next() as f32]).collect();
    let ix = (0..t)
        .map(|k| {
            let a = (next() * v as f64) as u32;
            if k % 97 == 0 { [a, a, (a + 1) % v as u32] } else { [a, (next() * v as f64) as u32, (next() * v as f64) as u32] }
        })
        .collect();
    (p, c, ix)
}

#[test]
fn single_pass_gives_the_same_results_and_keeps_its_documented_contract() {
    let (t, v) = (20_011, 7_001); // several of the core's chunks, a ragged tail
    let (p, c, mut ix) = random_mesh(t, v, 0x9e37_79b9_7f4a_7c15);
    let buf: Vec<f32> = (0..v).flat_map(|i| [p[i][0], p[i][1], p[i][2], c[i][0], c[i][1], 0.0]).collect();
    let frames = |o: &texspace_options, ix: &[[u32; 3]], p: &[[f32; 3]], interleaved: bool| {
        let (mut m, mut st) = (vec![7f32; 9 * t], vec![9u8; t]);
        let r = unsafe {
            if interleaved {
                texspace_frames_f32(m.as_mut_ptr(), st.as_mut_ptr(), ix.as_ptr().cast(), t, buf.as_ptr(), 24, buf.as_ptr().add(3), 24, v, o)
            } else {
                texspace_frames_f32(m.as_mut_ptr(), st.as_mut_ptr(), ix.as_ptr().cast(), t, p.as_ptr().cast(), 0, c.as_ptr().cast(), 0, v, o)
            }
        };
        (r, m, st)
    };
    let checked = texspace_options::default();
    let single = texspace_options { flags: FLAG_SINGLE_PASS, ..Default::default() };
    for threads in [1, 0] {
        for interleaved in [false, true] {
            let (a, b) = (texspace_options { threads, ..checked }, texspace_options { threads, ..single });
            let (ra, ma, sa) = frames(&a, &ix, &p, interleaved);
            let (rb, mb, sb) = frames(&b, &ix, &p, interleaved);
            assert_eq!((ra, rb), (0, 0), "{}", last_error());
            assert!(ma.iter().zip(&mb).all(|(x, y)| x.to_bits() == y.to_bits()), "threads {threads} interleaved {interleaved}");
            assert_eq!(sa, sb);
            assert!(sa.iter().any(|&s| s != 0), "the mesh has degenerate triangles");
        }
    }
    // The first layout (24 bytes, no flags) is still read, as flags 0.
    let v1: [u32; 6] = [SIZE_WITHOUT_FLAGS, RULE_GEOMETRIC, 1f32.to_bits(), 2f32.to_bits(), MODE_DIRECTION, 1];
    let (r1, m1, _) = frames(unsafe { &*v1.as_ptr().cast::<texspace_options>() }, &ix, &p, false);
    let (r2, m2, _) = frames(&texspace_options { rule: RULE_GEOMETRIC, depth: 2.0, threads: 1, ..checked }, &ix, &p, false);
    assert_eq!((r1, m1), (r2, m2));
    // Unknown flag bits are refused, naming the field.
    let (r, m, _) = frames(&texspace_options { flags: 6, ..checked }, &ix, &p, false);
    assert_eq!(r, TEXSPACE_ERROR_BAD_OPTION);
    assert!(last_error().contains("options->flags is 0x6"), "{}", last_error());
    assert!(m.iter().all(|&x| x == 7.0));
    // A non-finite vertex: an error by default (nothing written), the
    // status of its triangles with the flag (finite frames everywhere).
    let mut bad = p.clone();
    let nv = ix[5_000][1] as usize;
    bad[nv][2] = f32::INFINITY;
    let (r, m, st) = frames(&checked, &ix, &bad, false);
    assert_eq!(r, TEXSPACE_ERROR_NON_FINITE);
    assert!(m.iter().all(|&x| x == 7.0) && st.iter().all(|&s| s == 9));
    let (r, m, st) = frames(&single, &ix, &bad, false);
    assert_eq!(r, 0, "{}", last_error());
    assert!(m.iter().all(|x| x.is_finite()));
    for (k, tri) in ix.iter().enumerate() {
        let uses = tri.contains(&(nv as u32));
        assert_eq!(st[k] == Status::NON_FINITE.0, uses, "triangle {k}");
    }
    // An index out of range: an error naming the triangle either way.
    ix[12_345][2] = v as u32 + 3;
    for o in [checked, single] {
        let (r, _, _) = frames(&o, &ix, &p, false);
        assert_eq!(r, TEXSPACE_ERROR_INDEX_OUT_OF_RANGE);
        assert!(last_error().contains("triangle 12345"), "{}", last_error());
    }
    // With the bad index in the last triangle (one thread), the flag's
    // call reports it after the core has written the chunks before it (the
    // partial write the header documents); the default writes nothing.
    ix[12_345][2] = ix[12_344][2];
    ix[t - 1][0] = v as u32;
    let one = |o: texspace_options| frames(&texspace_options { threads: 1, ..o }, &ix, &p, false);
    let (r, m, st) = one(checked);
    assert_eq!(r, TEXSPACE_ERROR_INDEX_OUT_OF_RANGE);
    assert!(m.iter().all(|&x| x == 7.0) && st.iter().all(|&s| s == 9));
    let (r, _, st) = one(single);
    assert_eq!(r, TEXSPACE_ERROR_INDEX_OUT_OF_RANGE);
    assert!(last_error().contains(&format!("triangle {}", t - 1)), "{}", last_error());
    assert_ne!(st[0], 9, "the chunks before the error are written with the flag");
    ix[t - 1][0] = 0;
    ix[12_345][2] = v as u32 + 3;
    // Per-vertex frames compute before they write: nothing written on that
    // error even with the flag.
    let (mut m, mut n) = (vec![7f32; 27 * t], 5usize);
    let r = unsafe {
        texspace_vertex_frames_f32(m.as_mut_ptr(), core::ptr::null_mut(), core::ptr::null_mut(), core::ptr::null_mut(), &mut n,
            ix.as_ptr().cast(), t, p.as_ptr().cast(), 0, c.as_ptr().cast(), 0, v, &single)
    };
    assert_eq!((r, n), (TEXSPACE_ERROR_INDEX_OUT_OF_RANGE, 5));
    assert!(m.iter().all(|&x| x == 7.0));
}
