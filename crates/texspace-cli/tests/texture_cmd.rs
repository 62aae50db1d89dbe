//! `texspace texture info | fit | convert` and `relight --texture X.rti`,
//! through the built binary.

use std::path::{Path, PathBuf};
use std::process::Command;

use texspace_rti::{RelightableTexture, Rti};

fn run(args: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_texspace"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "texspace {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn fails(args: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_texspace"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        !o.status.success(),
        "texspace {args:?} succeeded: {}",
        String::from_utf8_lossy(&o.stdout)
    );
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A Lambertian relief (a bump, varying albedo) photographed under a dome
/// of 41 lights, as PNGs and a `.lp`.
fn photo_set(dir: &Path) -> PathBuf {
    let mut lights = vec![[0.0f32, 0.0, 1.0]];
    for (ring, (el, n)) in [(20f32, 14), (40.0, 12), (60.0, 9), (80.0, 5)]
        .into_iter()
        .enumerate()
    {
        for i in 0..n {
            let a = (i as f32 + 0.5 * ring as f32) / n as f32 * std::f32::consts::TAU;
            let e = el.to_radians();
            lights.push([e.cos() * a.cos(), e.cos() * a.sin(), e.sin()]);
        }
    }
    let mut lp = format!("{}\n", lights.len());
    for (i, l) in lights.iter().enumerate() {
        let img = image::RgbImage::from_fn(20, 16, |x, y| {
            let (u, v) = (x as f32 / 10.0 - 1.0, 1.0 - y as f32 / 8.0);
            let g = 0.3 * (-3.0 * (u * u + v * v)).exp();
            let n = [6.0 * u * g, 6.0 * v * g, 1.0];
            let d = ((n[0] * l[0] + n[1] * l[1] + l[2]) / (n[0] * n[0] + n[1] * n[1] + 1.0).sqrt())
                .max(0.0);
            let albedo = [0.8, 0.6 + 0.2 * u.abs(), 0.5];
            image::Rgb(albedo.map(|a| ((a * d).clamp(0.0, 1.0) * 255.0).round() as u8))
        });
        let name = format!("img_{i:02}.png");
        img.save(dir.join(&name)).unwrap();
        lp += &format!("{name} {} {} {}\n", l[0], l[1], l[2]);
    }
    let p = dir.join("set.lp");
    std::fs::write(&p, lp).unwrap();
    p
}

/// The number after `key` in `text`.
fn number_after(text: &str, key: &str) -> f64 {
    text.split(key)
        .nth(1)
        .unwrap_or_else(|| panic!("no {key:?} in {text}"))
        .split([' ', ','])
        .next()
        .unwrap()
        .parse()
        .unwrap()
}

#[test]
fn texture_fit_info_and_convert() {
    let d = tempfile::tempdir().unwrap();
    let lp = photo_set(d.path());
    let (rti, ptm, jptm, dir) = (
        d.path().join("f.rti"),
        d.path().join("f.ptm"),
        d.path().join("j.ptm"),
        d.path().join("web"),
    );
    let t = run(&[
        "texture",
        "fit",
        s(&lp),
        "--basis",
        "hsh",
        "--order",
        "4",
        "--out",
        s(&rti),
    ]);
    assert!(
        t.contains("HSH order 4 .rti, 20×16") && t.contains("41 photographs"),
        "{t}"
    );
    let hsh_rms = number_after(&t, "RMS difference from them ");
    let t = run(&[
        "texture",
        "fit",
        s(&lp),
        "--basis",
        "ptm",
        "--rgb",
        "--out",
        s(&ptm),
    ]);
    let ptm_rms = number_after(&t, "RMS difference from them ");
    assert!(
        hsh_rms <= ptm_rms && hsh_rms < 3.0,
        "HSH {hsh_rms} PTM {ptm_rms}"
    );
    let t = run(&[
        "texture",
        "fit",
        s(&lp),
        "--jpeg-quality",
        "85",
        "--out",
        s(&jptm),
    ]);
    assert!(t.contains("PTM_FORMAT_JPEG_LRGB"), "{t}");
    let t = run(&[
        "texture",
        "fit",
        s(&lp),
        "--basis",
        "hsh",
        "--out-dir",
        s(&dir),
    ]);
    assert!(t.contains("relight layout, Hsh Rgb, 20×16"), "{t}");

    // Written through a temporary file, yet with ordinary permissions.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        for f in [&rti, &ptm, &jptm, &dir.join("info.json"), &dir.join("plane_0.jpg")] {
            assert_eq!(std::fs::metadata(f).unwrap().permissions().mode() & 0o777, 0o644, "{}", f.display());
        }
    }
    let info = run(&["texture", "info", s(&rti)]);
    for want in [
        "format: RTI HSH",
        "size: 20×16",
        "hemispherical harmonics, order 4",
        "terms: 16",
        "scale: ",
        "bias: ",
        "lights listed: 0",
    ] {
        assert!(info.contains(want), "{want:?} in {info}");
    }
    let info = run(&["texture", "info", s(&jptm)]);
    assert!(
        info.contains("PTM_FORMAT_JPEG_LRGB")
            && info.contains("jpeg: quality 85")
            && info.contains("terms: 6"),
        "{info}"
    );
    let info = run(&["ptm", "info", s(&dir)]);
    assert!(
        info.contains("relight/OpenLIME layout, Hsh basis (9 terms)") && info.contains("scale: "),
        "{info}"
    );
    let info = run(&["texture", "info", s(&lp)]);
    assert!(
        info.contains("41 photographs") && info.contains("lights listed: 41"),
        "{info}"
    );

    // .rti → .rti at its own order: exact.
    let copy = d.path().join("copy.rti");
    let t = run(&["texture", "convert", s(&rti), "--out", s(&copy)]);
    assert!(
        t.contains("exact") && number_after(&t, "RMS ") == 0.0,
        "{t}"
    );
    assert_eq!(Rti::read(&copy).unwrap(), Rti::read(&rti).unwrap());
    // HSH → PTM approximates, and says so with its error.
    let conv = d.path().join("c.ptm");
    let t = run(&["texture", "convert", s(&rti), "--out", s(&conv)]);
    assert!(
        t.contains("approximating") && number_after(&t, "RMS ") < 8.0,
        "{t}"
    );
    // PTM → relight layout → .rti (order 3).
    let web2 = d.path().join("web2");
    let t = run(&["texture", "convert", s(&ptm), "--out", s(&web2)]);
    assert!(
        t.contains("requantised") && number_after(&t, "RMS ") < 1.5,
        "{t}"
    );
    let back = d.path().join("back.rti");
    let t = run(&[
        "texture",
        "convert",
        s(&web2),
        "--out",
        s(&back),
        "--order",
        "3",
    ]);
    assert!(
        t.contains("approximating") && number_after(&t, "RMS ") < 3.0,
        "{t}"
    );
    assert_eq!(Rti::read(&back).unwrap().order, 3);

    // Refusals.
    let e = fails(&["texture", "convert", s(&rti), "--out", s(&rti)]);
    assert!(e.contains("is also an input"), "{e}");
    let e = fails(&[
        "texture",
        "fit",
        s(&lp),
        "--basis",
        "hsh",
        "--out",
        s(&conv),
    ]);
    assert!(e.contains("written as .rti"), "{e}");
    let e = fails(&[
        "texture",
        "fit",
        s(&lp),
        "--basis",
        "hsh",
        "--order",
        "4",
        "--out-dir",
        s(&dir),
    ]);
    assert!(e.contains("order 3 only"), "{e}");
    let bad = d.path().join("bad.rti");
    std::fs::write(&bad, b"#HSH1.2\n2\n4 4 3\n9 2 1\n").unwrap();
    let e = fails(&["texture", "info", s(&bad)]);
    assert!(e.contains("bad.rti") && e.contains("RTI type 2"), "{e}");
}

/// HSH basis terms used below, written out (Gautron et al. 2004, hemisphere
/// normalisation, RTIViewer's term order): 0, 2 (cos θ zonal), 3 (sin φ)
/// and 12 (degree-3 zonal).
fn reference(k: usize, l: [f64; 3]) -> f64 {
    use std::f64::consts::PI;
    let c = l[2].acos().min(PI / 2.0 - 0.01).cos();
    let phi = l[1].atan2(l[0]);
    match k {
        0 => 1.0 / (2.0 * PI).sqrt(),
        2 => (3.0 / (2.0 * PI)).sqrt() * (2.0 * c - 1.0),
        3 => (6.0 / PI).sqrt() * phi.sin() * (c - c * c).sqrt(),
        12 => (7.0 / (2.0 * PI)).sqrt() * (20.0 * c * c * c - 30.0 * c * c + 12.0 * c - 1.0),
        _ => 0.0,
    }
}

#[test]
fn relight_takes_a_hand_made_rti_on_a_flat_quad() {
    let d = tempfile::tempdir().unwrap();
    let (w, h) = (12u32, 8u32);
    let terms = [0usize, 2, 3, 12];
    let mut coefficients = vec![0u8; (w * h) as usize * 3 * 16];
    for t in 0..(w * h) as usize {
        for b in 0..3 {
            for (i, &k) in terms.iter().enumerate() {
                coefficients[(t * 3 + b) * 16 + k] = ((t * 29 + b * 70 + i * 41) % 256) as u8;
            }
        }
    }
    // Coefficient k = byte/255·scale + bias; zero for the unused terms.
    let mut scale = vec![0f32; 16];
    let mut bias = vec![0f32; 16];
    (scale[0], bias[0]) = (1.0, 0.4);
    for k in [2, 3, 12] {
        (scale[k], bias[k]) = (0.2, -0.1);
    }
    let rti = Rti {
        width: w,
        height: h,
        order: 4,
        basis_type: 2,
        scale: scale.clone(),
        bias: bias.clone(),
        coefficients: coefficients.clone(),
        comments: vec![],
    };
    let path = d.path().join("hand.rti");
    std::fs::write(&path, rti.to_bytes().unwrap()).unwrap();
    for light in [[0.0f64, 0.0, 1.0], [0.3, 0.5, 0.8124], [-0.6, -0.2, 0.7746]] {
        let png = d.path().join("r.png");
        let arg = format!("{},{},{}", light[0], light[1], light[2]);
        run(&[
            "relight",
            "quad",
            "--texture",
            s(&path),
            "--light",
            &arg,
            "--size",
            &format!("{w}x{h}"),
            "--samples",
            "1",
            "--out",
            s(&png),
        ]);
        let img = image::open(&png).unwrap().to_rgb8();
        let mut worst = 0f64;
        for y in 0..h {
            for x in 0..w {
                let t = (y * w + x) as usize;
                for b in 0..3 {
                    let v: f64 = terms
                        .iter()
                        .map(|&k| {
                            (coefficients[(t * 3 + b) * 16 + k] as f64 / 255.0 * scale[k] as f64
                                + bias[k] as f64)
                                * reference(k, light)
                        })
                        .sum();
                    let want = 255.0 * v.clamp(0.0, 1.0);
                    worst = worst.max((img.get_pixel(x, y).0[b] as f64 - want).abs());
                }
            }
        }
        // The renderer's own rounding and sRGB handling aside, every pixel
        // is the texel's value under that light.
        assert!(
            worst <= 1.5,
            "light {light:?}: a pixel is off by {worst} levels"
        );
    }
    // The library's own reading agrees on the texture's basis.
    assert_eq!(RelightableTexture::open(&path).unwrap().basis().len(), 16);
}
