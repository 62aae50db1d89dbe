//! `texspace relight` and `texspace ptm` on careless arguments and hostile
//! inputs (issue 10), and `relight --world` / the default camera (issue 11
//! item 4), through the built binary. Every input is generated here.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use texspace_rti::{Ptm, PtmColor, PtmFormat};

fn texspace(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_texspace"));
    c.args(args).env_remove("TEXSPACE_MAX_PIXELS").env_remove("TEXSPACE_MAX_FRAMES");
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().unwrap()
}

/// Runs and expects success; returns stdout + stderr.
fn ok(args: &[&str]) -> String {
    let o = texspace(args, &[]);
    let text = format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(o.status.success(), "texspace {args:?} failed:\n{text}");
    text
}

/// Runs and expects the clean failure of an error (exit 1, no signal);
/// returns stderr.
fn fails(args: &[&str], env: &[(&str, &str)]) -> String {
    let o = texspace(args, env);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(1), "texspace {args:?}: {:?}\n{err}", o.status);
    assert!(err.lines().any(|l| l.starts_with("error: ")), "{err}");
    err
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `$TEXSPACE_SHARED`, else `<workspace>/../shared`, when it holds the data.
fn shared() -> Option<PathBuf> {
    let p = std::env::var_os("TEXSPACE_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared"));
    p.join("data/meshes").is_dir().then_some(p)
}

/// An 8×8 LRGB PTM whose luminance is 1 whatever the light, white in its
/// top half and black in its bottom half.
fn half_white_ptm(path: &Path) {
    let mut coefficients = vec![0u8; 64 * 6];
    for t in 0..64 {
        coefficients[t * 6 + 5] = 255;
    }
    let rgb = (0..64 * 3).map(|i| if i / 3 < 32 { 255 } else { 0 }).collect();
    Ptm { width: 8, height: 8, color: PtmColor::Lrgb, scale: [1.0; 6], bias: [0; 6], coefficients, rgb, format: PtmFormat::Lrgb, jpeg: None }
        .write(path)
        .unwrap();
}

/// A unit quad in the z = 0 plane (OBJ), coordinates multiplied by `k`.
fn quad_obj(path: &Path, k: f64) {
    let mut t = String::new();
    for (x, y) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
        t += &format!("v {} {} 0\n", x * k, y * k);
    }
    t += "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\n";
    std::fs::write(path, t).unwrap();
}

fn covered(text: &str) -> f64 {
    let at = text.find("% of pixels covered").unwrap_or_else(|| panic!("{text}"));
    let start = text[..at].rfind(' ').unwrap() + 1;
    text[start..at].parse().unwrap()
}

// ------------------------------------------------------------------ arguments

#[test]
fn turntable_counts_and_output_sizes_are_limited_before_anything_is_read() {
    let d = tempfile::tempdir().unwrap();
    let ptm = d.path().join("t.ptm");
    half_white_ptm(&ptm);
    let out = d.path().join("sheet.png");
    let e = fails(&["relight", "quad", "--texture", s(&ptm), "--turntable", "4294967295", "--out", s(&out)], &[]);
    assert!(e.contains("--turntable 4294967295") && e.contains("TEXSPACE_MAX_FRAMES"), "{e}");
    // Frames × pixels against TEXSPACE_MAX_PIXELS, which can be raised.
    let args = ["relight", "quad", "--texture", s(&ptm), "--turntable", "10", "--size", "100x100", "--samples", "1", "--out", s(&out)];
    let e = fails(&args, &[("TEXSPACE_MAX_PIXELS", "50000")]);
    assert!(e.contains("100000 pixels") && e.contains("TEXSPACE_MAX_PIXELS"), "{e}");
    let o = texspace(&args, &[("TEXSPACE_MAX_PIXELS", "100000")]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let e = fails(&args, &[("TEXSPACE_MAX_FRAMES", "9")]);
    assert!(e.contains("more than 9 frames"), "{e}");
    let e = fails(&args, &[("TEXSPACE_MAX_PIXELS", "lots")]);
    assert!(e.contains("TEXSPACE_MAX_PIXELS=\"lots\""), "{e}");
}

#[test]
fn camera_samples_and_light_arguments_get_the_right_message() {
    let d = tempfile::tempdir().unwrap();
    let ptm = d.path().join("t.ptm");
    half_white_ptm(&ptm);
    let obj = d.path().join("q.obj");
    quad_obj(&obj, 1.0);
    let out = d.path().join("o.png");
    for fov in ["0", "NaN", "180", "-5"] {
        let e = fails(&["relight", s(&obj), "--texture", s(&ptm), "--fov", fov, "--out", s(&out)], &[]);
        assert!(e.contains("--fov must be in (0, 180) degrees"), "--fov {fov}: {e}");
    }
    let e = fails(&["relight", s(&obj), "--texture", s(&ptm), "--samples", "0", "--out", s(&out)], &[]);
    assert!(e.contains("--samples must be 1..=16, got 0"), "{e}");
    // A zero light: relight says what frames says.
    let e = fails(&["relight", s(&obj), "--texture", s(&ptm), "--light", "0,0,0", "--out", s(&out)], &[]);
    let lights = d.path().join("l.npy");
    let mut npy = b"\x93NUMPY\x01\x00".to_vec();
    let header = "{'descr': '<f4', 'fortran_order': False, 'shape': (1, 3), }";
    let header = format!("{header:<117}\n");
    npy.extend((header.len() as u16).to_le_bytes());
    npy.extend(header.as_bytes());
    npy.extend([0u8; 12]);
    std::fs::write(&lights, npy).unwrap();
    let f = fails(&["frames", s(&obj), "--lights", s(&lights), "--out-lights", s(&d.path().join("ol.npy"))], &[]);
    let wording = "a light direction must be finite and non-zero";
    assert!(e.contains(wording) && f.contains(wording), "relight: {e}\nframes: {f}");
    assert!(!out.exists());
}

#[test]
fn meshes_with_huge_coordinates_are_refused_as_such() {
    let d = tempfile::tempdir().unwrap();
    let ptm = d.path().join("t.ptm");
    half_white_ptm(&ptm);
    let obj = d.path().join("huge.obj");
    quad_obj(&obj, 1e30);
    let e = fails(&["relight", s(&obj), "--texture", s(&ptm), "--out", s(&d.path().join("o.png"))], &[]);
    assert!(e.contains("huge.obj") && e.contains("vertex 0") && e.contains("coordinates too large"), "{e}");
    assert!(!e.contains("camera"), "{e}");
    // Large but renderable.
    quad_obj(&obj, 1e8);
    let t = ok(&["relight", s(&obj), "--texture", s(&ptm), "--size", "32x32", "--out", s(&d.path().join("o.png"))]);
    assert!(t.contains("0 degenerate") && covered(&t) > 30.0, "{t}");
}

// ------------------------------------------------------------ hostile inputs

#[test]
fn lp_sets_from_other_machines_and_out_of_their_folder() {
    let d = tempfile::tempdir().unwrap();
    let set = d.path().join("set");
    std::fs::create_dir(&set).unwrap();
    let mut lp = String::from("6\n");
    for j in 0..6 {
        let name = format!("img_{j:03}.png");
        image::RgbImage::from_fn(8, 6, |x, _| image::Rgb([(x * 30) as u8, 90, (j * 40) as u8])).save(set.join(&name)).unwrap();
        let a = j as f32;
        // RTIBuilder-style absolute paths of another machine, and a light of 1e38.
        let listed = if j % 2 == 0 { format!("C:\\captures\\{name}") } else { format!("/home/someone/capture/{name}") };
        lp += &format!("{listed} {} {} {}\n", 1e38 * a.cos(), 1e38 * a.sin(), 1e38 * (0.4 + 0.3 * a));
    }
    let lpf = set.join("capture.lp");
    std::fs::write(&lpf, &lp).unwrap();
    let out = d.path().join("o.png");
    let t = ok(&["relight", "quad", "--texture", s(&lpf), "--light", "1,0,1", "--out", s(&out)]);
    assert!(t.contains("note: ") && t.contains("absolute path") && t.contains("\"img_000.png\""), "{t}");
    let info = ok(&["ptm", "info", s(&lpf)]);
    assert!(info.contains("6 photographs") && info.contains("size: 8×6") && info.contains("note: "), "{info}");
    let fit = ok(&["ptm", "fit", s(&lpf), "--out", s(&d.path().join("f.ptm"))]);
    assert!(fit.contains("fitted to 6 photographs"), "{fit}");
    // A photograph outside the folder, by `..` and by a link.
    image::RgbImage::new(8, 6).save(d.path().join("outside.png")).unwrap();
    std::fs::write(&lpf, lp.replacen("C:\\captures\\img_000.png", "../outside.png", 1)).unwrap();
    let e = fails(&["relight", "quad", "--texture", s(&lpf), "--out", s(&out)], &[]);
    assert!(e.contains("capture.lp") && e.contains("../outside.png") && e.contains("outside the .lp's folder"), "{e}");
    std::fs::remove_file(set.join("img_000.png")).unwrap();
    std::os::unix::fs::symlink(d.path().join("outside.png"), set.join("img_000.png")).unwrap();
    std::fs::write(&lpf, &lp).unwrap();
    let e = fails(&["ptm", "fit", s(&lpf), "--out", s(&d.path().join("g.ptm"))], &[]);
    assert!(e.contains("img_000.png") && e.contains("outside its folder"), "{e}");
}

#[test]
fn a_jpeg_given_as_a_ptm_is_described_not_dumped() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("photo.ptm");
    let mut jpeg = Vec::new();
    image::codecs::jpeg::JpegEncoder::new(&mut jpeg).encode(&[10u8; 8 * 8 * 3], 8, 8, image::ExtendedColorType::Rgb8).unwrap();
    std::fs::write(&p, &jpeg).unwrap();
    for args in [vec!["ptm", "info", s(&p)], vec!["relight", "quad", "--texture", s(&p), "--out", "unused.png"]] {
        let e = fails(&args, &[]);
        assert!(e.contains("bad magic") && e.contains("Jpeg image data"), "{e}");
        assert!(!e.contains('\u{fffd}') && !e.contains("\\u{") && !e.contains("JFIF"), "{e}");
    }
}

// ------------------------------------------------------ --world and the camera

/// A glTF quad in its local x–z plane (lying flat), turned upright by its
/// node's rotation of +90° about x; texture coordinates glTF-style (v
/// down), so that with the node transform the image's top is up.
fn rotated_quad_gltf(dir: &Path) -> PathBuf {
    let pos: [[f32; 3]; 4] = [[-1.0, 0.0, -1.0], [1.0, 0.0, -1.0], [1.0, 0.0, 1.0], [-1.0, 0.0, 1.0]];
    let uv: [[f32; 2]; 4] = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    // Wound so that the world normal is +z (towards the camera below).
    let idx: [u16; 6] = [0, 2, 1, 0, 3, 2];
    let mut bin = Vec::new();
    pos.iter().flatten().for_each(|f| bin.extend(f.to_le_bytes()));
    uv.iter().flatten().for_each(|f| bin.extend(f.to_le_bytes()));
    idx.iter().for_each(|i| bin.extend(i.to_le_bytes()));
    std::fs::write(dir.join("quad.bin"), &bin).unwrap();
    let h = std::f32::consts::FRAC_1_SQRT_2;
    let json = format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}],
  "nodes": [{{"mesh": 0, "rotation": [{h}, 0, 0, {h}]}}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0, "TEXCOORD_0": 1}}, "indices": 2}}]}}],
  "buffers": [{{"uri": "quad.bin", "byteLength": {n}}}],
  "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": 48}}, {{"buffer": 0, "byteOffset": 48, "byteLength": 32}},
                  {{"buffer": 0, "byteOffset": 80, "byteLength": 12}}],
  "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1, 0, -1], "max": [1, 0, 1]}},
                {{"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"}},
                {{"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}}]}}"#,
        n = bin.len()
    );
    let p = dir.join("quad.gltf");
    std::fs::write(&p, json).unwrap();
    p
}

#[test]
fn relight_world_applies_the_node_transform_and_renders_upright() {
    let d = tempfile::tempdir().unwrap();
    let ptm = d.path().join("t.ptm");
    half_white_ptm(&ptm);
    let gltf = rotated_quad_gltf(d.path());
    let view = ["--camera", "0,0,5", "--target", "0,0,0", "--size", "64x64", "--samples", "1", "--light", "0,0,1"];
    let flat = d.path().join("flat.png");
    let t = ok(&[&["relight", s(&gltf), "--texture", s(&ptm), "--out", s(&flat)][..], &view].concat());
    assert!(covered(&t) < 3.0, "without --world the quad is seen edge-on: {t}");
    let up = d.path().join("up.png");
    let t = ok(&[&["relight", s(&gltf), "--world", "--texture", s(&ptm), "--out", s(&up)][..], &view].concat());
    assert!(covered(&t) > 20.0, "with --world the quad faces the camera: {t}");
    // Upright: the texture's white half is at the top of the image.
    let img = image::open(&up).unwrap().to_rgb8();
    let mean = |rows: std::ops::Range<u32>| {
        let v: Vec<f64> = rows.flat_map(|y| (24..40).map(move |x| (x, y))).map(|(x, y)| img.get_pixel(x, y).0[1] as f64).collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    let (top, bottom) = (mean(22..30), mean(34..42));
    assert!(top > 200.0 && bottom < 40.0, "top {top}, bottom {bottom}");
    // The default camera frames it too.
    let t = ok(&["relight", s(&gltf), "--world", "--texture", s(&ptm), "--out", s(&d.path().join("default.png"))]);
    assert!(covered(&t) > 35.0, "{t}");
    // --world is for meshes, not for the built-in quad.
    let e = fails(&["relight", "quad", "--world", "--texture", s(&ptm), "--out", s(&up)], &[]);
    assert!(e.contains("--world"), "{e}");
}

#[test]
fn the_default_camera_frames_a_real_mesh() {
    let Some(sh) = shared() else {
        eprintln!("skipped: no shared data (set TEXSPACE_SHARED or put it at <workspace>/../shared)");
        return;
    };
    let d = tempfile::tempdir().unwrap();
    let ptm = d.path().join("t.ptm");
    half_white_ptm(&ptm);
    for (mesh, min) in [("spot/spot_triangulated.obj", 35.0), ("bob/bob_tri.obj", 35.0)] {
        let out = d.path().join("o.png");
        let t = ok(&["relight", s(&sh.join("data/meshes").join(mesh)), "--texture", s(&ptm), "--samples", "1", "--out", s(&out)]);
        assert!(covered(&t) > min, "{mesh}: {t}");
        // Nothing is cut off: the border rows and columns are background.
        let img = image::open(&out).unwrap().to_rgb8();
        let (w, h) = img.dimensions();
        let bg = img.get_pixel(0, 0).0;
        let border = (0..w).flat_map(|x| [(x, 0), (x, h - 1)]).chain((0..h).flat_map(|y| [(0, y), (w - 1, y)]));
        assert!(border.into_iter().all(|(x, y)| img.get_pixel(x, y).0 == bg), "{mesh}: the mesh touches the border");
    }
}

#[test]
fn a_render_too_large_for_memory_is_an_error_not_an_abort() {
    // 8192² samples is within the default pixel limit but needs about
    // 3 GB; under `ulimit -v 1.5 GiB` the allocation fails.
    let d = tempfile::tempdir().unwrap();
    let ptm = d.path().join("t.ptm");
    half_white_ptm(&ptm);
    let out = d.path().join("o.png");
    let o = Command::new("sh")
        .arg("-c")
        .arg("ulimit -v 1572864 && exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_texspace"))
        .args(["relight", "quad", "--texture", s(&ptm), "--size", "8192x8192", "--samples", "1", "--threads", "2", "--out", s(&out)])
        .env_remove("TEXSPACE_MAX_PIXELS")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{:?}\n{err}", o.status);
    assert!(err.contains("cannot allocate") && err.contains("out of memory"), "{err}");
    assert!(!out.exists());
}
