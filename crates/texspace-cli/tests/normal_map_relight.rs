//! `texspace relight MESH.glb --normal-map`: a glTF shaded through its own
//! TANGENT and its material's normal texture.
//!
//! * NormalTangentMirrorTest.glb (Khronos; CC BY 4.0 © 2017-2018 Analytical
//!   Graphics, Inc., Ed Mackey), built so that correct tangents light every
//!   tile alike: the file's own tangents (`--tangent keep`) and MikkTSpace's
//!   render the same; TANGENT with `w` forced to +1 (the handedness ignored)
//!   inverts the bumps of the mirrored tiles. With `TEXSPACE_PICTURE=F.png`
//!   the four renders are also written as a labelled contact sheet (the
//!   README's docs/tangents-mirror-test.png).
//! * A hand-built quad with a constant tilted normal map (hand-derived: the
//!   map's `(T, B, N)` components are world `+x` or `−x`, `+y`, `+z`), plain
//!   and mirrored (`w = −1`): brightest when the light is tilted the way the
//!   map's normal is, so a swapped or negated T or B fails.

mod common;

use common::{bin, ok, shared_mesh};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

fn rgb(p: &Path) -> image::RgbImage {
    image::open(p).unwrap_or_else(|e| panic!("{}: {e}", p.display())).to_rgb8()
}

/// Mean |Δ| over all pixels and channels, in 8-bit levels.
fn mean_abs_diff(a: &image::RgbImage, b: &image::RgbImage) -> f64 {
    assert_eq!(a.dimensions(), b.dimensions());
    let s: u64 = a.as_raw().iter().zip(b.as_raw()).map(|(x, y)| x.abs_diff(*y) as u64).sum();
    s as f64 / a.as_raw().len() as f64
}

/// The GLB's JSON, and where its BIN chunk's data starts.
fn glb_json(b: &[u8]) -> (Value, usize) {
    assert_eq!(&b[..4], b"glTF");
    let l = u32::from_le_bytes(b[12..16].try_into().unwrap()) as usize;
    (serde_json::from_slice(&b[20..20 + l]).unwrap(), 20 + l + 8)
}

/// A copy of a one-primitive GLB with every TANGENT `w` set to +1 (the
/// classic bug: the handedness ignored). Returns how many were −1.
fn force_w_plus(src: &Path, dst: &Path) -> usize {
    let mut b = std::fs::read(src).unwrap();
    let (j, bin0) = glb_json(&b);
    let a = &j["accessors"][j["meshes"][0]["primitives"][0]["attributes"]["TANGENT"].as_u64().unwrap() as usize];
    assert_eq!(a["componentType"], 5126, "float tangents");
    let v = &j["bufferViews"][a["bufferView"].as_u64().unwrap() as usize];
    let off = bin0 + v["byteOffset"].as_u64().unwrap_or(0) as usize + a["byteOffset"].as_u64().unwrap_or(0) as usize;
    let stride = v["byteStride"].as_u64().unwrap_or(16) as usize;
    let mut flipped = 0;
    for i in 0..a["count"].as_u64().unwrap() as usize {
        let p = off + i * stride + 12;
        if f32::from_le_bytes(b[p..p + 4].try_into().unwrap()) < 0.0 {
            flipped += 1;
        }
        b[p..p + 4].copy_from_slice(&1f32.to_le_bytes());
    }
    std::fs::write(dst, b).unwrap();
    flipped
}

const MIRROR_VIEW: [&str; 10] = ["--camera", "0,0.05,3.6", "--target", "0,0.05,0", "--light", "-1,1,1.2", "--size", "480x400", "--samples", "2"];

#[test]
fn mirror_test_keep_equals_mikktspace_and_wrong_w_differs() {
    let Some(src) = shared_mesh("khronos/NormalTangentMirrorTest.glb") else { return };
    let d = tmp();
    let mut cells = Vec::new();
    let choices = ["keep", "mikktspace", "texspace", "wrong"];
    for t in choices {
        let glb = d.path().join(format!("{t}.glb"));
        if t == "wrong" {
            let n = force_w_plus(&d.path().join("keep.glb"), &glb);
            assert!(n > 0, "the file's own tangents have mirrored (w = -1) vertices");
        } else {
            ok(bin().arg("frames").arg(&src).arg("--out").arg(&glb).args(["--tangent", t]));
        }
        let png = d.path().join(format!("{t}.png"));
        ok(bin().arg("relight").arg(&glb).arg("--normal-map").args(MIRROR_VIEW).arg("--out").arg(&png));
        cells.push(rgb(&png));
    }
    let keep_mikk = mean_abs_diff(&cells[0], &cells[1]);
    let keep_texspace = mean_abs_diff(&cells[0], &cells[2]);
    let keep_wrong = mean_abs_diff(&cells[0], &cells[3]);
    eprintln!("mean |Δ| (8-bit levels) vs keep: mikktspace {keep_mikk:.4}, texspace {keep_texspace:.4}, w forced +1 {keep_wrong:.4}");
    assert!(keep_mikk < 0.05, "keep vs mikktspace {keep_mikk}");
    assert!(keep_texspace < 0.5, "keep vs texspace {keep_texspace}");
    assert!(keep_wrong > 1.0 && keep_wrong > 20.0 * keep_texspace.max(keep_mikk), "w forced +1 differs by only {keep_wrong}");
    if let Some(out) = std::env::var_os("TEXSPACE_PICTURE") {
        let labels = ["--TANGENT KEEP", "--TANGENT MIKKTSPACE", "--TANGENT TEXSPACE", "WRONG: W FORCED TO +1"];
        let mut labelled = cells.clone();
        for (c, l) in labelled.iter_mut().zip(labels) {
            texspace_render::sheet::draw_text(c, 10, 10, l, [240, 240, 230], 2);
        }
        let sheet = texspace_render::sheet::contact_sheet(&labelled, 2, &[], &[], "NORMALTANGENTMIRRORTEST.GLB, LIT FROM THE UPPER LEFT");
        texspace_render::sheet::save_png(&sheet, Path::new(&out)).unwrap();
        eprintln!("wrote {}", PathBuf::from(out).display());
    }
}

/// A 1×1 quad in z = 0 (normal +z) with TANGENT `(tx, 0, 0, w)` and a 4×4
/// normal map of the constant normal `n` (tangent space), as a GLB.
/// `mirrored`: u increases along −x (so T = −x and w = −1 keep B = +y).
fn quad_glb(path: &Path, n: [f32; 3], mirrored: bool, w: f32) {
    let png = {
        let e = n.map(|c| ((0.5 + 0.5 * c) * 255.0).round() as u8);
        let mut bytes = Vec::new();
        image::RgbImage::from_pixel(4, 4, image::Rgb(e)).write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png).unwrap();
        bytes
    };
    let (u0, u1) = if mirrored { (1.0f32, 0.0f32) } else { (0.0, 1.0) };
    let tx = if mirrored { -1.0f32 } else { 1.0 };
    // glTF V points down: v = 0 along the top edge (y = +0.5).
    let pos = [[-0.5f32, -0.5, 0.0], [0.5, -0.5, 0.0], [0.5, 0.5, 0.0], [-0.5, 0.5, 0.0]];
    let uv = [[u0, 1.0f32], [u1, 1.0], [u1, 0.0], [u0, 0.0]];
    let mut bin = Vec::new();
    let f = |bin: &mut Vec<u8>, v: &[f32]| v.iter().for_each(|x| bin.extend_from_slice(&x.to_le_bytes()));
    pos.iter().for_each(|p| f(&mut bin, p));
    (0..4).for_each(|_| f(&mut bin, &[0.0, 0.0, 1.0]));
    uv.iter().for_each(|c| f(&mut bin, c));
    (0..4).for_each(|_| f(&mut bin, &[tx, 0.0, 0.0, w]));
    let ix_off = bin.len();
    [0u16, 1, 2, 0, 2, 3].iter().for_each(|i| bin.extend_from_slice(&i.to_le_bytes()));
    bin.extend_from_slice(&[0, 0]);
    let img_off = bin.len();
    bin.extend_from_slice(&png);
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let j = json!({
        "asset": {"version": "2.0"},
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2, "TANGENT": 3}, "indices": 4, "material": 0}]}],
        "materials": [{"normalTexture": {"index": 0}}],
        "textures": [{"source": 0}],
        "images": [{"bufferView": 5, "mimeType": "image/png"}],
        "buffers": [{"byteLength": bin.len()}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 48},
            {"buffer": 0, "byteOffset": 48, "byteLength": 48},
            {"buffer": 0, "byteOffset": 96, "byteLength": 32},
            {"buffer": 0, "byteOffset": 128, "byteLength": 64},
            {"buffer": 0, "byteOffset": ix_off, "byteLength": 12},
            {"buffer": 0, "byteOffset": img_off, "byteLength": png.len()}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-0.5, -0.5, 0.0], "max": [0.5, 0.5, 0.0]},
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5126, "count": 4, "type": "VEC4"},
            {"bufferView": 4, "componentType": 5123, "count": 6, "type": "SCALAR"}
        ]
    });
    let mut js = serde_json::to_vec(&j).unwrap();
    while js.len() % 4 != 0 {
        js.push(b' ');
    }
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&((12 + 8 + js.len() + 8 + bin.len()) as u32).to_le_bytes());
    out.extend_from_slice(&(js.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&js);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    std::fs::write(path, out).unwrap();
}

/// Mean red level of the centre of the quad seen straight down (+z), white base colour.
fn brightness(glb: &Path, light: [f32; 3], d: &Path) -> f64 {
    let png = d.join("q.png");
    let l = format!("{},{},{}", light[0], light[1], light[2]);
    ok(bin().arg("relight").arg(glb).args(["--normal-map", "--camera", "0,0,3", "--target", "0,0,0", "--ortho", "--size", "16x16", "--samples", "1", "--light", &l]).arg("--out").arg(&png));
    let img = rgb(&png);
    let c: Vec<u64> = (6..10).flat_map(|y| (6..10).map(move |x| (x, y))).map(|(x, y)| img.get_pixel(x, y).0[0] as u64).collect();
    c.iter().sum::<u64>() as f64 / c.len() as f64
}

#[test]
fn tilted_normal_map_is_brightest_under_the_light_tilted_its_way() {
    let d = tmp();
    let (s, c) = (0.5f32, 0.75f32.sqrt()); // a 30° tilt
    for mirrored in [false, true] {
        let w = if mirrored { -1.0 } else { 1.0 };
        // World axes of the map's T and B (hand-derived from the quad's
        // layout): T along +u (−x when mirrored), B up the image = +y.
        let t_world = if mirrored { [-1.0f32, 0.0, 0.0] } else { [1.0, 0.0, 0.0] };
        let b_world = [0.0f32, 1.0, 0.0];
        for (axis, n) in [(t_world, [s, 0.0, c]), (b_world, [0.0, s, c])] {
            let other = if axis == t_world { b_world } else { t_world };
            let glb = d.path().join("quad.glb");
            quad_glb(&glb, n, mirrored, w);
            let tilt = |a: [f32; 3], k: f32| [k * s * a[0], k * s * a[1], c];
            let along = brightness(&glb, tilt(axis, 1.0), d.path());
            let against = brightness(&glb, tilt(axis, -1.0), d.path());
            let across = brightness(&glb, tilt(other, 1.0), d.path());
            let what = format!("mirrored {mirrored}, map normal {n:?}");
            // n·L: 1 along, cos 60° = 0.5 against, cos² 30° = 0.75 across.
            assert!((along - 255.0).abs() <= 2.0, "{what}: along {along}");
            assert!((against - 127.5).abs() <= 3.0, "{what}: against {against}");
            assert!((across - 191.25).abs() <= 3.0, "{what}: across {across}");
        }
    }
}

#[test]
fn normal_map_without_tangent_is_refused_by_name() {
    let d = tmp();
    let glb = d.path().join("quad.glb");
    quad_glb(&glb, [0.0, 0.0, 1.0], false, 1.0);
    // Drop TANGENT from the JSON (the bytes stay, unused).
    let b = std::fs::read(&glb).unwrap();
    let (mut j, _) = glb_json(&b);
    j["meshes"][0]["primitives"][0]["attributes"].as_object_mut().unwrap().remove("TANGENT");
    let l = u32::from_le_bytes(b[12..16].try_into().unwrap()) as usize;
    let mut js = serde_json::to_vec(&j).unwrap();
    while js.len() < l {
        js.push(b' ');
    }
    assert_eq!(js.len(), l, "shorter JSON padded to the same chunk length");
    let mut out = b[..20].to_vec();
    out.extend_from_slice(&js);
    out.extend_from_slice(&b[20 + l..]);
    std::fs::write(&glb, out).unwrap();
    let o = bin().arg("relight").arg(&glb).args(["--normal-map", "--out"]).arg(d.path().join("x.png")).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("TANGENT") && err.contains("quad.glb"), "{err}");
    assert!(!d.path().join("x.png").exists());
}
