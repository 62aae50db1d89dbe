//! The built `texspace` binary on `.npy` files, including every bad-input
//! case: each must exit non-zero, name the file and the offending row, and
//! leave no output behind.

use npyz::WriterBuilder;
use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_texspace"))
}

fn write<T: npyz::AutoSerialize + Copy>(path: &Path, shape: &[u64], data: &[T]) {
    let f = std::fs::File::create(path).unwrap();
    let mut w = npyz::WriteOptions::new().default_dtype().shape(shape).writer(f).begin_nd().unwrap();
    w.extend(data.iter().copied()).unwrap();
    w.finish().unwrap();
}

fn read_f64(path: &Path) -> (Vec<u64>, Vec<f64>) {
    let npy = npyz::NpyFile::new(std::fs::File::open(path).unwrap()).unwrap();
    let shape = npy.shape().to_vec();
    (shape, npy.into_vec::<f64>().unwrap())
}

fn read_f32(path: &Path) -> (Vec<u64>, Vec<f32>) {
    let npy = npyz::NpyFile::new(std::fs::File::open(path).unwrap()).unwrap();
    let shape = npy.shape().to_vec();
    (shape, npy.into_vec::<f32>().unwrap())
}

struct Dir(tempfile::TempDir);
impl Dir {
    fn new() -> Dir {
        Dir(tempfile::tempdir().unwrap())
    }
    fn p(&self, name: &str) -> PathBuf {
        self.0.path().join(name)
    }
    /// Files in the directory other than the inputs named.
    fn extra(&self, inputs: &[&str]) -> Vec<String> {
        std::fs::read_dir(self.0.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| !inputs.contains(&n.as_str()))
            .collect()
    }
}

/// SPEC §9 through the command line, f64, soup (no indices).
#[test]
fn worked_example() {
    let d = Dir::new();
    write(&d.p("p.npy"), &[3, 3], &[0.0f64, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
    write(&d.p("uv.npy"), &[3, 2], &[0.0f64, 0.0, 1.0, 0.0, 0.0, 1.0]);
    for (rule, ba) in [("estimate", 2.5f64.sqrt()), ("lower", 1.0), ("upper", 2.0), ("arithmetic", 1.5), ("geometric", 2f64.sqrt()), ("harmonic", 4.0 / 3.0), ("0.5", 0.5)] {
        let out = bin()
            .args(["frames", "--positions"])
            .arg(d.p("p.npy"))
            .arg("--uvs")
            .arg(d.p("uv.npy"))
            .args(["--rule", rule, "--out"])
            .arg(d.p("m.npy"))
            .arg("--status")
            .arg(d.p("s.npy"))
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let (shape, m) = read_f64(&d.p("m.npy"));
        assert_eq!(shape, vec![1, 3, 3]);
        let want = [2.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, ba];
        for k in 0..9 {
            assert!((m[k] - want[k]).abs() <= 1e-15 * want[k].abs().max(1.0), "{rule}: {m:?}");
        }
        let npy = npyz::NpyFile::new(std::fs::File::open(d.p("s.npy")).unwrap()).unwrap();
        assert_eq!(npy.into_vec::<u8>().unwrap(), vec![0]);
    }
    // --mode vector gives B = M⁻ᵀ, --depth scales b/a.
    let out = bin()
        .args(["frames", "--positions"])
        .arg(d.p("p.npy"))
        .arg("--uvs")
        .arg(d.p("uv.npy"))
        .args(["--rule", "upper", "--depth", "2", "--mode", "vector", "--out"])
        .arg(d.p("b.npy"))
        .output()
        .unwrap();
    assert!(out.status.success());
    assert_eq!(read_f64(&d.p("b.npy")).1, vec![0.5, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.25]);
}

/// An indexed f32 mesh with int16 indices, a degenerate triangle, lights
/// and point lights, against the core library.
#[test]
fn indexed_mesh_with_lights_matches_the_library() {
    use texspace::{batch, BatchOptions, Lights, MeshView, Status};
    let d = Dir::new();
    let pos: Vec<[f32; 3]> = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.1], [1.0, 1.0, 0.0], [0.0, 1.0, 0.3], [2.0, 2.0, 2.0]];
    let uv: Vec<[f32; 2]> = vec![[0.0, 0.0], [3.0, 0.0], [3.0, 1.0], [0.0, 1.0], [0.5, 0.5]];
    let ix: Vec<[u32; 3]> = vec![[0, 1, 2], [0, 2, 3], [3, 2, 1], [4, 4, 0]];
    write(&d.p("p.npy"), &[5, 3], &pos.iter().flatten().copied().collect::<Vec<_>>());
    write(&d.p("uv.npy"), &[5, 2], &uv.iter().flatten().copied().collect::<Vec<_>>());
    write(&d.p("i.npy"), &[4, 3], &ix.iter().flatten().map(|&i| i as i16).collect::<Vec<_>>());
    let lights = [[0.2f32, 0.3, 1.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.5], [0.3, 0.3, 0.3]];
    write(&d.p("l.npy"), &[4, 3], &lights.iter().flatten().copied().collect::<Vec<_>>());
    let run = |extra: &[&str], out_l: &str| {
        let o = bin()
            .args(["frames", "--positions"])
            .arg(d.p("p.npy"))
            .arg("--uvs")
            .arg(d.p("uv.npy"))
            .arg("--indices")
            .arg(d.p("i.npy"))
            .arg("--out")
            .arg(d.p("m.npy"))
            .arg("--status")
            .arg(d.p("s.npy"))
            .arg("--lights")
            .arg(d.p("l.npy"))
            .arg("--out-lights")
            .arg(d.p(out_l))
            .args(extra)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let log = run(&["--threads", "1"], "ld.npy");
    assert!(log.contains("4 triangles: 3 ok, 0 degenerate positions only, 0 degenerate uvs only, 1 both"), "{log}");
    run(&["--point-lights"], "lp.npy");
    let mesh = MeshView { positions: &pos, uvs: &uv, indices: Some(&ix) };
    let mut m = vec![[[0f32; 3]; 3]; 4];
    let mut st = vec![Status::OK; 4];
    batch::frames(&mesh, &BatchOptions::default(), &mut m, &mut st).unwrap();
    let (shape, got) = read_f32(&d.p("m.npy"));
    assert_eq!(shape, vec![4, 3, 3]);
    assert_eq!(got, m.iter().flatten().flatten().copied().collect::<Vec<_>>());
    let npy = npyz::NpyFile::new(std::fs::File::open(d.p("s.npy")).unwrap()).unwrap();
    // [4, 4, 0]: coincident positions and coincident uvs.
    assert_eq!(npy.into_vec::<u8>().unwrap(), vec![0, 0, 0, 3]);
    for (file, which) in [("ld.npy", Lights::Directional(&lights[..])), ("lp.npy", Lights::Point(&lights[..]))] {
        let mut want = vec![[0f32; 3]; 16];
        batch::lights(&mesh, &BatchOptions::default(), which, &mut want, &mut st).unwrap();
        let (shape, got) = read_f32(&d.p(file));
        assert_eq!(shape, vec![4, 4, 3]);
        assert_eq!(got, want.iter().flatten().copied().collect::<Vec<_>>(), "{file}");
    }
    // --precision f64 on f32 input writes float64.
    let o = bin()
        .args(["frames", "--precision", "f64", "--positions"])
        .arg(d.p("p.npy"))
        .arg("--uvs")
        .arg(d.p("uv.npy"))
        .arg("--indices")
        .arg(d.p("i.npy"))
        .arg("--out")
        .arg(d.p("m64.npy"))
        .output()
        .unwrap();
    assert!(o.status.success());
    let (_, m64) = read_f64(&d.p("m64.npy"));
    for (a, b) in m64.iter().zip(got_f32(&d.p("m.npy"))) {
        assert!((a - b as f64).abs() <= 1e-5 * a.abs().max(1.0));
    }
}

fn got_f32(p: &Path) -> Vec<f32> {
    read_f32(p).1
}

/// Run `frames` expecting failure; return stderr. Checks that nothing was
/// written next to the inputs.
fn fails(d: &Dir, inputs: &[&str], args: &[&str], pos: &str, uv: &str, idx: Option<&str>) -> String {
    let mut c = bin();
    c.args(["frames", "--positions"]).arg(d.p(pos)).arg("--uvs").arg(d.p(uv));
    if let Some(i) = idx {
        c.arg("--indices").arg(d.p(i));
    }
    c.arg("--out").arg(d.p("out.npy")).arg("--status").arg(d.p("st.npy")).args(args);
    let o = c.output().unwrap();
    assert!(!o.status.success(), "expected failure for {args:?}");
    assert_eq!(d.extra(inputs), Vec::<String>::new(), "a failed run left files behind");
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn bad_input_is_a_clear_error() {
    let d = Dir::new();
    write(&d.p("p.npy"), &[4, 3], &[0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0]);
    write(&d.p("uv.npy"), &[4, 2], &[0.0f32, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0]);
    write(&d.p("p2.npy"), &[4, 2], &[0.0f32; 8]);
    write(&d.p("pi.npy"), &[4, 3], &[0i32; 12]);
    write(&d.p("uv3.npy"), &[3, 2], &[0.0f32; 6]);
    write(&d.p("pnan.npy"), &[4, 3], &[0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, f32::NAN, 0.0, 1.0, 1.0, 0.0]);
    write(&d.p("uvinf.npy"), &[4, 2], &[0.0f32, 0.0, 1.0, 0.0, 0.0, 1.0, f32::INFINITY, 1.0]);
    write(&d.p("i.npy"), &[2, 3], &[0u8, 1, 2, 1, 3, 2]);
    write(&d.p("ibig.npy"), &[2, 3], &[0i64, 1, 2, 1, 3, 4]);
    write(&d.p("ineg.npy"), &[2, 3], &[0i32, 1, 2, 1, -1, 2]);
    write(&d.p("if.npy"), &[2, 3], &[0.0f32; 6]);
    write(&d.p("i2.npy"), &[3, 2], &[0u32; 6]);
    std::fs::write(d.p("junk.npy"), b"this is not numpy").unwrap();
    let inputs = ["p.npy", "uv.npy", "p2.npy", "pi.npy", "uv3.npy", "pnan.npy", "uvinf.npy", "i.npy", "ibig.npy", "ineg.npy", "if.npy", "i2.npy", "junk.npy"];
    let check = |msg: String, parts: &[&str]| {
        for p in parts {
            assert!(msg.contains(p), "message {msg:?} should mention {p:?}");
        }
    };
    check(fails(&d, &inputs, &[], "p2.npy", "uv.npy", Some("i.npy")), &["p2.npy", "shape (N, 3)", "(4, 2)"]);
    check(fails(&d, &inputs, &[], "pi.npy", "uv.npy", Some("i.npy")), &["pi.npy", "float32 or float64", "i4"]);
    check(fails(&d, &inputs, &[], "p.npy", "uv3.npy", Some("i.npy")), &["uv3.npy", "4 rows", "3"]);
    check(fails(&d, &inputs, &[], "pnan.npy", "uv.npy", Some("i.npy")), &["pnan.npy", "row 2", "NaN"]);
    check(fails(&d, &inputs, &[], "p.npy", "uvinf.npy", Some("i.npy")), &["uvinf.npy", "row 3", "inf"]);
    check(fails(&d, &inputs, &[], "p.npy", "uv.npy", Some("ibig.npy")), &["ibig.npy", "row 1", "index 4", "4 vertices"]);
    check(fails(&d, &inputs, &[], "p.npy", "uv.npy", Some("ineg.npy")), &["ineg.npy", "row 1", "index -1"]);
    check(fails(&d, &inputs, &[], "p.npy", "uv.npy", Some("if.npy")), &["if.npy", "integer"]);
    check(fails(&d, &inputs, &[], "p.npy", "uv.npy", Some("i2.npy")), &["i2.npy", "shape (T, 3)"]);
    check(fails(&d, &inputs, &[], "p.npy", "uv.npy", None), &["p.npy", "not a multiple of 3"]);
    check(fails(&d, &inputs, &[], "junk.npy", "uv.npy", None), &["junk.npy", "not a valid .npy"]);
    check(fails(&d, &inputs, &[], "missing.npy", "uv.npy", None), &["missing.npy", "cannot open"]);
    check(fails(&d, &inputs, &["--rule", "median"], "p.npy", "uv.npy", Some("i.npy")), &["median"]);
    check(fails(&d, &inputs, &["--depth", "-2"], "p.npy", "uv.npy", Some("i.npy")), &["depth"]);
    // A zero light direction.
    write(&d.p("l0.npy"), &[1, 3], &[0.0f32; 3]);
    let mut inputs2 = inputs.to_vec();
    inputs2.push("l0.npy");
    let msg = fails(&d, &inputs2, &["--lights", d.p("l0.npy").to_str().unwrap(), "--out-lights", d.p("ol.npy").to_str().unwrap()], "p.npy", "uv.npy", Some("i.npy"));
    check(msg, &["l0.npy", "light 0"]);
}

#[test]
fn fortran_order_is_rejected() {
    let d = Dir::new();
    let f = std::fs::File::create(d.p("pf.npy")).unwrap();
    let mut w = npyz::WriteOptions::new().default_dtype().shape(&[3, 3]).order(npyz::Order::Fortran).writer(f).begin_nd().unwrap();
    w.extend([0.0f32; 9]).unwrap();
    w.finish().unwrap();
    write(&d.p("uv.npy"), &[3, 2], &[0.0f32; 6]);
    let msg = fails(&d, &["pf.npy", "uv.npy"], &[], "pf.npy", "uv.npy", None);
    assert!(msg.contains("Fortran"), "{msg}");
}

#[test]
fn demo_runs_and_writes_its_files() {
    let d = Dir::new();
    let o = bin().args(["demo", "--lon", "40", "--lat", "20", "--cell", "64x32", "--texels", "32", "--samples", "1", "--out-dir"]).arg(d.p("demo")).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    for row in ["triangles", "degenerate", "mirrored", "isotropic", "estimate", "geometric"] {
        assert!(text.contains(row), "{text}");
    }
    // 40 quads around × 20 from pole to pole: 1,600 triangles, 80 at the poles degenerate.
    assert!(text.contains("1600 triangles: 1520 ok, 80 degenerate positions"), "{text}");
    let (shape, _) = read_f32(&d.p("demo/frames.npy"));
    assert_eq!(shape, vec![1600, 3, 3]);
}
