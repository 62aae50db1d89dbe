//! HSH `.rti` files: write → read exactly, evaluation against an
//! independently written hemispherical-harmonics basis, and HSH vs PTM
//! fitting of a rendered Lambertian relief.

mod common;

use common::{dome, render_relief, scratch_dir, Rng};
use image::Rgb32FImage;
use texspace_rti::{
    fit_hsh, fit_ptm, Basis, ColorModel, Limits, PtmColor, RelightableTexture, Rti, RtiError,
};

fn random_rti(rng: &mut Rng, order: u32, w: u32, h: u32) -> Rti {
    let nt = (order * order) as usize;
    Rti {
        width: w,
        height: h,
        order,
        basis_type: 2,
        scale: (0..nt).map(|_| rng.range(0.01, 3.0)).collect(),
        bias: (0..nt).map(|_| rng.range(-1.5, 0.5)).collect(),
        coefficients: (0..w as usize * h as usize * 3 * nt)
            .map(|_| rng.below(256) as u8)
            .collect(),
        comments: vec![" test file".into(), "".into()],
    }
}

#[test]
fn rti_write_read_is_exact_for_every_order() {
    let dir = scratch_dir("rti_write_read");
    let mut rng = Rng(7);
    for order in 2..=4 {
        let r = random_rti(&mut rng, order, 5, 3);
        let path = dir.join(format!("o{order}.rti"));
        r.write(&path).unwrap();
        let back = Rti::read(&path).unwrap();
        assert_eq!(back, r, "order {order}");
        let t = RelightableTexture::open(&path).unwrap();
        assert_eq!(t.basis(), Basis::hsh(order).unwrap());
        assert_eq!(t.basis().len(), (order * order) as usize);
        assert_eq!(t.color_model(), ColorModel::Rgb);
        assert_eq!((t.width(), t.height()), (5, 3));
        assert_eq!(t, RelightableTexture::from_rti(&r).unwrap());
    }
}

/// `P_l^m(x)`, no Condon–Shortley phase, written out per degree.
fn p(l: u32, m: u32, x: f64) -> f64 {
    let s = (1.0 - x * x).max(0.0).sqrt();
    match (l, m) {
        (0, 0) => 1.0,
        (1, 0) => x,
        (1, 1) => s,
        (2, 0) => (3.0 * x * x - 1.0) / 2.0,
        (2, 1) => 3.0 * x * s,
        (2, 2) => 3.0 * s * s,
        (3, 0) => (5.0 * x * x * x - 3.0 * x) / 2.0,
        (3, 1) => 1.5 * (5.0 * x * x - 1.0) * s,
        (3, 2) => 15.0 * x * s * s,
        (3, 3) => 15.0 * s * s * s,
        _ => unreachable!(),
    }
}

/// Gautron et al. 2004's hemispherical harmonics at a unit light, in
/// RTIViewer's term order (per degree: cos lφ … cos φ, zonal, sin φ … sin
/// lφ), with the degree-2 |m| = 2 pair negated as relight/RTIViewer do.
fn hsh_reference(light: [f64; 3], terms: usize) -> Vec<f64> {
    use std::f64::consts::PI;
    let theta = light[2].acos().min(PI / 2.0 - 0.01);
    let phi = light[1].atan2(light[0]);
    let x = 2.0 * theta.cos() - 1.0;
    let fact = |n: u32| (1..=n).map(|k| k as f64).product::<f64>();
    let mut out = Vec::new();
    for l in 0..4u32 {
        for mi in -(l as i32)..=(l as i32) {
            let m = mi.unsigned_abs();
            // Normalised over the hemisphere (dω = dx/2 dφ).
            let k = ((2 * l + 1) as f64 / (2.0 * PI) * fact(l - m) / fact(l + m)).sqrt();
            let az = if mi < 0 {
                2f64.sqrt() * (m as f64 * phi).cos()
            } else if mi > 0 {
                2f64.sqrt() * (m as f64 * phi).sin()
            } else {
                1.0
            };
            let sign = if l == 2 && m == 2 { -1.0 } else { 1.0 };
            out.push(sign * k * p(l, m, x) * az);
        }
    }
    out.truncate(terms);
    out
}

#[test]
fn hand_made_rti_relit_matches_the_reference_basis() {
    // A 4×2 "flat quad" texture, every texel its own coefficients (both
    // sides are clamped to 0..1 as a viewer does; most values lie inside).
    let dir = scratch_dir("rti_hand_made");
    for order in 2..=4u32 {
        let nt = (order * order) as usize;
        let (w, h) = (4u32, 2u32);
        let scale: Vec<f32> = (0..nt).map(|k| if k == 0 { 1.2 } else { 0.16 }).collect();
        let bias: Vec<f32> = (0..nt).map(|k| if k == 0 { 0.3 } else { -0.08 }).collect();
        let mut coefficients = Vec::new();
        for t in 0..(w * h) as usize {
            for b in 0..3 {
                for k in 0..nt {
                    coefficients.push(((t * 37 + b * 91 + k * 53) % 256) as u8);
                }
            }
        }
        let r = Rti {
            width: w,
            height: h,
            order,
            basis_type: 2,
            scale: scale.clone(),
            bias: bias.clone(),
            coefficients: coefficients.clone(),
            comments: vec![],
        };
        let path = dir.join(format!("hand{order}.rti"));
        std::fs::write(&path, r.to_bytes().unwrap()).unwrap();
        let tex = RelightableTexture::open(&path).unwrap();
        for &(lu, lv) in &[
            (0.0f64, 0.0f64),
            (0.5, 0.2),
            (-0.3, 0.6),
            (0.1, -0.8),
            (-0.7, -0.5),
        ] {
            let light = [lu, lv, (1.0 - lu * lu - lv * lv).sqrt()];
            let hw = hsh_reference(light, nt);
            let img = tex.relight_image(light.map(|c| c as f32));
            for y in 0..h {
                for x in 0..w {
                    let t = (y * w + x) as usize;
                    for b in 0..3 {
                        let v: f64 = (0..nt)
                            .map(|k| {
                                let byte = coefficients[(t * 3 + b) * nt + k] as f64;
                                (byte / 255.0 * scale[k] as f64 + bias[k] as f64) * hw[k]
                            })
                            .sum();
                        let want = (255.0 * v.clamp(0.0, 1.0)).round();
                        let got = img.get_pixel(x, y).0[b] as f64;
                        assert!(
                            (got - want).abs() <= 1.0,
                            "order {order} light ({lu}, {lv}) texel ({x}, {y}) band {b}: {got} vs {want} (v {v})"
                        );
                        let e = tex.evaluate(x, y, light.map(|c| c as f32))[b] as f64;
                        assert!((e - v.clamp(0.0, 1.0)).abs() < 1e-4, "{e} vs {v}");
                    }
                }
            }
        }
    }
}

/// RMS and largest difference, in 8-bit levels, between `tex` relit and
/// the relief rendered under each of `lights`.
fn held_out_error(tex: &RelightableTexture, lights: &[[f32; 3]], w: u32, h: u32) -> (f64, f64) {
    let (mut se, mut n, mut max) = (0f64, 0f64, 0f64);
    for &l in lights {
        let truth = render_relief(w, h, l);
        let img = tex.relight_image(l);
        for (a, b) in img.pixels().zip(truth.pixels()) {
            for c in 0..3 {
                let d = a.0[c] as f64 - (b.0[c] as f64 * 255.0).round();
                se += d * d;
                n += 1.0;
                max = max.max(d.abs());
            }
        }
    }
    ((se / n).sqrt(), max)
}

#[test]
fn hsh_and_ptm_fits_reproduce_held_out_lights() {
    let (w, h) = (48, 40);
    let all = dome();
    // Every fifth light is left out of the fit (all rings represented).
    let (held, used): (Vec<_>, Vec<_>) = all.iter().enumerate().partition(|(i, _)| i % 5 == 3);
    let held: Vec<[f32; 3]> = held.into_iter().map(|(_, l)| *l).collect();
    let used: Vec<[f32; 3]> = used.into_iter().map(|(_, l)| *l).collect();
    let photos: Vec<Rgb32FImage> = used.iter().map(|&l| render_relief(w, h, l)).collect();
    let ptm =
        RelightableTexture::from_ptm(&fit_ptm(&used, &photos, PtmColor::Rgb).unwrap()).unwrap();
    let (ptm_rms, ptm_max) = held_out_error(&ptm, &held, w, h);
    // Stated bounds (RMS over the held-out photographs, 8-bit levels).
    // Measured when written: PTM 6.23 (max 16), HSH2 3.79 (max 18), HSH3
    // 2.04 (max 16), HSH4 1.71 (max 14); the largest errors are at the
    // 15° lights, where attached shadows are sharpest.
    let bound = [(2, 4.5), (3, 2.5), (4, 2.2)];
    let mut report = format!(
        "held-out {} lights: PTM RMS {ptm_rms:.2} (max {ptm_max:.0})",
        held.len()
    );
    let mut hsh_rms = Vec::new();
    for &(order, b) in &bound {
        let rti = fit_hsh(&used, &photos, order).unwrap();
        // The fitted file survives writing and reading.
        let back =
            Rti::from_bytes_with(&rti.to_bytes().unwrap(), "fit.rti", &Limits::default()).unwrap();
        assert_eq!(back, rti);
        let tex = RelightableTexture::from_rti(&rti).unwrap();
        let (rms, max) = held_out_error(&tex, &held, w, h);
        report += &format!("; HSH{order} RMS {rms:.2} (max {max:.0})");
        assert!(rms < b, "order {order}: RMS {rms:.2} ≥ {b} ({report})");
        hsh_rms.push(rms);
    }
    eprintln!("{report}");
    assert!(ptm_rms < 7.0, "{report}");
    // Every HSH order is at least as close as PTM on a Lambertian relief,
    // and a higher order at least as close as a lower one.
    assert!(hsh_rms.iter().all(|&r| r <= ptm_rms), "{report}");
    assert!(
        hsh_rms[0] >= hsh_rms[1] && hsh_rms[1] >= hsh_rms[2],
        "{report}"
    );
}

#[test]
fn hsh_fit_refuses_bad_input() {
    let photos = vec![render_relief(4, 4, [0.0, 0.0, 1.0]); 3];
    let lights = [[0.0, 0.0, 1.0], [0.5, 0.0, 0.8], [0.0, 0.5, 0.8]];
    let e = fit_hsh(&lights, &photos, 2).unwrap_err();
    assert!(e.to_string().contains("needs at least 4"), "{e}");
    let e = fit_hsh(&lights, &photos, 5).unwrap_err();
    assert!(
        matches!(e, RtiError::Fit(_)) && e.to_string().contains("orders are 2, 3 and 4"),
        "{e}"
    );
    // Nine lights on one ring cannot separate the zonal terms of order 3.
    let ring: Vec<[f32; 3]> = (0..9)
        .map(|i| {
            let a = i as f32 * 0.7;
            [0.6 * a.cos(), 0.6 * a.sin(), 0.8]
        })
        .collect();
    let photos = vec![render_relief(4, 4, [0.0, 0.0, 1.0]); 9];
    let e = fit_hsh(&ring, &photos, 3).unwrap_err();
    assert!(e.to_string().contains("degenerate"), "{e}");
}
