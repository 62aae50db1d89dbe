//! `texspace publish` through the built binary: the folder it writes (the
//! viewer's files, the mesh as .glb, the texture copied or converted), its
//! reported size, and its errors — a missing texture, a bad mesh, an
//! existing folder (refused; `--overwrite` keeps other files), no built
//! viewer — each leaving nothing behind. The built viewer here is a stand-in
//! folder of the same shape (index.html + assets/ with a .wasm); the browser
//! test (web/viewer/test/publish.test.js) opens folders made from the real
//! build.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use texspace_rti::{Ptm, PtmColor, PtmFormat, PtmJpegOptions, RelightableTexture, Rti};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_texspace"))
}

/// A stand-in for web/viewer/dist.
fn fake_viewer(dir: &Path) -> PathBuf {
    let v = dir.join("dist");
    std::fs::create_dir_all(v.join("assets")).unwrap();
    std::fs::write(
        v.join("index.html"),
        "<!doctype html>\n<html><head>\n<title>texspace viewer — relight</title>\n<script type=\"module\" src=\"./assets/index-x.js\"></script>\n</head><body></body></html>\n",
    )
    .unwrap();
    std::fs::write(v.join("assets/index-x.js"), "console.log('viewer');\n").unwrap();
    std::fs::write(v.join("assets/texspace_textures-x.wasm"), b"\0asm\x01\0\0\0").unwrap();
    v
}

/// A two-triangle quad with texture coordinates (OBJ: V up).
fn quad_obj(dir: &Path) -> PathBuf {
    let p = dir.join("quad.obj");
    std::fs::write(&p, "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\n").unwrap();
    p
}

fn ptm(color: PtmColor) -> Ptm {
    let (w, h) = (8u32, 6u32);
    let n = (w * h) as usize;
    let cpt = if color == PtmColor::Rgb { 18 } else { 6 };
    Ptm {
        width: w,
        height: h,
        color,
        scale: [0.5, 0.5, 0.5, 0.75, 0.75, 1.0],
        bias: [100, 100, 100, 128, 128, 0],
        coefficients: (0..n * cpt).map(|i| (60 + i * 7 % 120) as u8).collect(),
        rgb: if color == PtmColor::Rgb { Vec::new() } else { (0..3 * n).map(|i| (90 + i % 100) as u8).collect() },
        format: if color == PtmColor::Rgb { PtmFormat::Rgb } else { PtmFormat::Lrgb },
        jpeg: None,
    }
}

fn rti(order: u32) -> Rti {
    let (w, h) = (6u32, 4u32);
    let nt = (order * order) as usize;
    Rti {
        width: w,
        height: h,
        order,
        basis_type: 2,
        scale: vec![0.8; nt],
        bias: vec![-0.3; nt],
        coefficients: (0..(w * h) as usize * 3 * nt).map(|i| (i * 5 % 256) as u8).collect(),
        comments: vec!["made by a test".into()],
    }
}

fn publish(args: &[&Path], extra: &[&str], viewer: &Path) -> Output {
    let mut c = bin();
    c.arg("publish").args(args).args(extra).env("TEXSPACE_VIEWER_DIR", viewer);
    c.output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn folder_size(d: &Path) -> u64 {
    std::fs::read_dir(d)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            if e.file_type().unwrap().is_dir() {
                folder_size(&e.path())
            } else {
                e.metadata().unwrap().len()
            }
        })
        .sum()
}

fn run_ok(mesh: &Path, texture: &Path, out: &Path, viewer: &Path, extra: &[&str]) -> String {
    let o = publish(&[mesh, Path::new("--texture"), texture, Path::new("--out"), out], extra, viewer);
    assert!(o.status.success(), "{}", stderr(&o));
    stdout(&o)
}

/// The settings the page reads, from index.html.
fn settings(out: &Path) -> serde_json::Value {
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    let k = "id=\"texspace-publish\">";
    let s = html.find(k).unwrap() + k.len();
    serde_json::from_str(&html[s..s + html[s..].find("</script>").unwrap()]).unwrap()
}

#[test]
fn writes_the_viewer_the_mesh_and_the_texture_and_reports_the_size() {
    let d = tempfile::tempdir().unwrap();
    let viewer = fake_viewer(d.path());
    let mesh = quad_obj(d.path());

    // An uncompressed PTM: converted to the relight layout, the error reported.
    let p = d.path().join("t.ptm");
    ptm(PtmColor::Rgb).write(&p).unwrap();
    let out = d.path().join("site");
    let report = run_ok(&mesh, &p, &out, &viewer, &["--title", "A <quad>"]);
    assert!(report.contains("converted to the relight layout"), "{report}");
    assert!(report.contains("differs from the input by RMS"), "{report}");
    let s = settings(&out);
    assert_eq!((s["mesh"].as_str(), s["texture"].as_str(), s["title"].as_str()), (Some("object.glb"), Some("texture/"), Some("A <quad>")));
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(html.contains("<title>A &lt;quad&gt; — relightable (texspace)</title>"), "{html}");
    assert_eq!(std::fs::read(out.join("assets/index-x.js")).unwrap(), std::fs::read(viewer.join("assets/index-x.js")).unwrap());
    assert!(out.join("assets/texspace_textures-x.wasm").is_file());
    let back = RelightableTexture::open(out.join("texture")).unwrap();
    assert_eq!((back.width(), back.height()), (8, 6));
    // The mesh: a glTF of the same triangles, V turned down as glTF wants.
    let m = texspace_mesh::read_mesh(&out.join("object.glb"), &Default::default()).unwrap();
    assert_eq!(m.triangle_count(), 2);
    let top_left = m.positions.iter().position(|p| *p == [0.0, 1.0, 0.0]).unwrap();
    assert_eq!(m.uvs[top_left], [0.0, 0.0], "OBJ's v = 1 is glTF's v = 0");
    // The size it reports is the folder's.
    let kib: f64 = report.split(" files, ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
    let size = folder_size(&out) as f64;
    assert!((kib * 1024.0 - size).abs() <= 1024.0, "reported {kib} KiB, the folder holds {size} bytes");
    // Nothing else there (no temporary files).
    let mut names: Vec<String> = std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    assert_eq!(names, ["assets", "index.html", "object.glb", "texture"]);

    // A JPEG PTM and an order-4 .rti are copied byte for byte.
    let j = d.path().join("j.ptm");
    std::fs::write(&j, ptm(PtmColor::Lrgb).to_jpeg_bytes(&PtmJpegOptions::default()).unwrap()).unwrap();
    let r4 = d.path().join("r4.rti");
    rti(4).write(&r4).unwrap();
    for (tex, name) in [(&j, "texture.ptm"), (&r4, "texture.rti")] {
        let out = d.path().join(format!("site-{name}"));
        let report = run_ok(&mesh, tex, &out, &viewer, &[]);
        assert!(report.contains("copied"), "{report}");
        assert_eq!(std::fs::read(out.join(name)).unwrap(), std::fs::read(tex).unwrap());
        assert_eq!(settings(&out)["texture"], name);
        assert_eq!(settings(&out)["title"], "quad", "the title defaults to the mesh's name");
    }
    // An order-3 .rti becomes the relight layout; a layout is copied.
    let r3 = d.path().join("r3.rti");
    rti(3).write(&r3).unwrap();
    let o3 = d.path().join("site-r3");
    assert!(run_ok(&mesh, &r3, &o3, &viewer, &[]).contains("converted to the relight layout"));
    let o4 = d.path().join("site-copied-layout");
    assert!(run_ok(&mesh, &o3.join("texture"), &o4, &viewer, &[]).contains("the relight layout, copied"));
    for f in ["info.json", "plane_0.jpg", "plane_8.jpg"] {
        assert_eq!(std::fs::read(o4.join("texture").join(f)).unwrap(), std::fs::read(o3.join("texture").join(f)).unwrap(), "{f}");
    }
}

#[test]
fn errors_name_what_is_wrong_and_leave_nothing() {
    let d = tempfile::tempdir().unwrap();
    let viewer = fake_viewer(d.path());
    let mesh = quad_obj(d.path());
    let p = d.path().join("t.ptm");
    ptm(PtmColor::Lrgb).write(&p).unwrap();
    let out = d.path().join("site");
    let t = Path::new("--texture");
    let o = Path::new("--out");

    // A missing texture.
    let r = publish(&[&mesh, t, &d.path().join("nope.ptm"), o, &out], &[], &viewer);
    assert!(!r.status.success());
    assert!(stderr(&r).contains("nope.ptm") && stderr(&r).contains("no such file"), "{}", stderr(&r));
    assert!(!out.exists());

    // A texture that is not one.
    let bad_tex = d.path().join("photo.ptm");
    std::fs::write(&bad_tex, b"\xff\xd8\xff\xe0 not a ptm").unwrap();
    let r = publish(&[&mesh, t, &bad_tex, o, &out], &[], &viewer);
    assert!(!r.status.success() && stderr(&r).contains("photo.ptm"), "{}", stderr(&r));
    assert!(!out.exists());

    // A bad mesh: random bytes named .obj, and a file of no known format.
    let bad = d.path().join("bad.obj");
    std::fs::write(&bad, b"\x00\x01garbage\n").unwrap();
    let r = publish(&[&bad, t, &p, o, &out], &[], &viewer);
    assert!(!r.status.success() && stderr(&r).contains("bad.obj"), "{}", stderr(&r));
    let odd = d.path().join("mesh.xyz");
    std::fs::write(&odd, b"1 2 3\n").unwrap();
    let r = publish(&[&odd, t, &p, o, &out], &[], &viewer);
    assert!(!r.status.success() && stderr(&r).contains("mesh.xyz") && stderr(&r).contains("unknown mesh format"), "{}", stderr(&r));
    assert!(!out.exists(), "nothing written after a bad mesh");

    // No built viewer: says how to build one.
    let r = publish(&[&mesh, t, &p, o, &out], &[], &d.path().join("no-dist"));
    assert!(!r.status.success());
    assert!(stderr(&r).contains("npm --prefix web/viewer") && stderr(&r).contains("TEXSPACE_VIEWER_DIR"), "{}", stderr(&r));
    assert!(!out.exists());

    // An existing folder that is not empty: refused, untouched.
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    std::fs::write(out.join("index.html"), "my own page").unwrap();
    let r = publish(&[&mesh, t, &p, o, &out], &[], &viewer);
    assert!(!r.status.success());
    assert!(stderr(&r).contains("not empty") && stderr(&r).contains("--overwrite"), "{}", stderr(&r));
    assert_eq!(std::fs::read_to_string(out.join("index.html")).unwrap(), "my own page");
    // With --overwrite: texspace's files replaced, the others kept.
    let r = publish(&[&mesh, t, &p, o, &out], &["--overwrite"], &viewer);
    assert!(r.status.success(), "{}", stderr(&r));
    assert_eq!(std::fs::read_to_string(out.join("notes.txt")).unwrap(), "mine");
    assert!(std::fs::read_to_string(out.join("index.html")).unwrap().contains("texspace-publish"));
    // An empty existing folder is fine without it.
    let empty = d.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    assert!(publish(&[&mesh, t, &p, o, &empty], &[], &viewer).status.success());
    // A file where the folder should be.
    let file = d.path().join("file");
    std::fs::write(&file, "x").unwrap();
    let r = publish(&[&mesh, t, &p, o, &file], &[], &viewer);
    assert!(!r.status.success() && stderr(&r).contains("not a folder"), "{}", stderr(&r));
    // The folder's parent must exist.
    let r = publish(&[&mesh, t, &p, o, &d.path().join("a/b/c")], &[], &viewer);
    assert!(!r.status.success() && stderr(&r).contains("does not exist"), "{}", stderr(&r));
}
