//! `RelightableTexture::coefficient_planes` / `quantised_planes`: the
//! documented layout (texel-major, RGB `c·terms + k`, LRGB luminance then
//! colour; scale and bias applied) checked against each source's own
//! fields, and `evaluate` as the documented dot product of the planes with
//! the basis weights.

mod common;

use common::{dome, render_relief, Rng};
use texspace_rti::{fit_ptm, Basis, ColorModel, PtmColor, RelightableTexture, Rti};

/// `clamp(Σ_k w_k · plane_k)` per channel, from the planes alone.
fn from_planes(
    t: &RelightableTexture,
    planes: &[f32],
    x: u32,
    y: u32,
    light: [f32; 3],
) -> [f32; 3] {
    let nb = t.basis().len();
    let np = t.plane_count();
    let n = light.iter().map(|c| c * c).sum::<f32>().sqrt();
    let w = t.basis().weights(light.map(|c| c / n));
    let v = &planes[(y * t.width() + x) as usize * np..][..np];
    let dot = |off: usize| (0..nb).map(|k| w[k] * v[off + k]).sum::<f32>();
    let c = match t.color_model() {
        ColorModel::Rgb => [dot(0), dot(nb), dot(2 * nb)],
        ColorModel::Lrgb => {
            let l = dot(0);
            [l * v[nb], l * v[nb + 1], l * v[nb + 2]]
        }
    };
    c.map(|x| x.clamp(0.0, 1.0))
}

const LIGHTS: [[f32; 3]; 3] = [[0.0, 0.0, 1.0], [0.48, -0.3, 0.824], [-0.6, 0.5, 0.6245]];

#[test]
fn rti_planes_are_the_files_coefficients_with_scale_and_bias() {
    let mut rng = Rng(11);
    for order in 2..=4u32 {
        let nt = (order * order) as usize;
        let (w, h) = (4u32, 3u32);
        let r = Rti {
            width: w,
            height: h,
            order,
            basis_type: 2,
            scale: (0..nt).map(|_| rng.range(0.01, 2.0)).collect(),
            bias: (0..nt).map(|_| rng.range(-1.0, 0.5)).collect(),
            coefficients: (0..(w * h) as usize * 3 * nt)
                .map(|_| rng.below(256) as u8)
                .collect(),
            comments: vec![],
        };
        let t = RelightableTexture::from_rti(&r).unwrap();
        assert_eq!(t.plane_count(), 3 * nt);
        let planes = t.coefficient_planes().unwrap();
        assert_eq!(planes.len(), (w * h) as usize * 3 * nt);
        for y in 0..h {
            for x in 0..w {
                for c in 0..3 {
                    for k in 0..nt {
                        let got = planes[(y * w + x) as usize * 3 * nt + c * nt + k];
                        let want = r.coefficient(x, y, c, k);
                        assert!(
                            (got - want).abs() <= 1e-6 * (1.0 + want.abs()),
                            "order {order} ({x},{y}) band {c} term {k}: {got} vs {want}"
                        );
                    }
                }
                for l in LIGHTS {
                    let want = from_planes(&t, &planes, x, y, l);
                    let got = t.evaluate(x, y, l);
                    for c in 0..3 {
                        assert!(
                            (got[c] - want[c]).abs() < 1e-5,
                            "order {order} light {l:?}: {got:?} vs {want:?}"
                        );
                    }
                }
            }
        }
        let (bytes, mul, add) = t.quantised_planes();
        assert_eq!(bytes, &r.coefficients[..]);
        assert_eq!((mul.len(), add.len()), (3 * nt, 3 * nt));
        assert!((bytes[5] as f32 * mul[5] + add[5] - planes[5]).abs() < 1e-6);
    }
}

#[test]
fn ptm_planes_are_hp_coefficients_over_255_and_lrgb_colour_last() {
    let (w, h) = (6u32, 5u32);
    let lights = dome();
    let imgs: Vec<_> = lights.iter().map(|&l| render_relief(w, h, l)).collect();
    for color in [PtmColor::Rgb, PtmColor::Lrgb] {
        let p = fit_ptm(&lights, &imgs, color).unwrap();
        let t = RelightableTexture::from_ptm(&p).unwrap();
        assert_eq!(t.basis(), Basis::Ptm);
        let nc = if color == PtmColor::Rgb { 3 } else { 1 };
        assert_eq!(t.plane_count(), if nc == 3 { 18 } else { 9 });
        let planes = t.coefficient_planes().unwrap();
        let np = t.plane_count();
        for y in 0..h {
            for x in 0..w {
                let v = &planes[(y * w + x) as usize * np..][..np];
                for c in 0..nc {
                    for i in 0..6 {
                        let want = p.coefficient(x, y, c, i) / 255.0;
                        assert!(
                            (v[c * 6 + i] - want).abs() < 1e-6,
                            "{color:?} ({x},{y}) {c} {i}"
                        );
                    }
                }
                if color == PtmColor::Lrgb {
                    let t3 = ((y * w + x) * 3) as usize;
                    for c in 0..3 {
                        assert!((v[6 + c] - p.rgb[t3 + c] as f32 / 255.0).abs() < 1e-6);
                    }
                }
                for l in LIGHTS {
                    let want = from_planes(&t, &planes, x, y, l);
                    let got = t.evaluate(x, y, l);
                    assert!(
                        (0..3).all(|c| (got[c] - want[c]).abs() < 1e-5),
                        "{color:?}: {got:?} vs {want:?}"
                    );
                }
            }
        }
    }
}

#[test]
fn relight_layout_planes_come_back_in_the_same_order() {
    // A PTM and an order-3 HSH written as relight layouts (relight's own
    // plane order, `1, x, y, x², x·y, y²` for PTM) and read back: the planes
    // are in this crate's order again, within the layout's JPEG error.
    let (w, h) = (16u32, 12u32);
    let lights = dome();
    let imgs: Vec<_> = lights.iter().map(|&l| render_relief(w, h, l)).collect();
    let ptm =
        RelightableTexture::from_ptm(&fit_ptm(&lights, &imgs, PtmColor::Rgb).unwrap()).unwrap();
    let hsh =
        RelightableTexture::from_rti(&texspace_rti::fit_hsh(&lights, &imgs, 3).unwrap()).unwrap();
    for (name, t) in [("ptm", ptm), ("hsh", hsh)] {
        let dir = common::scratch_dir(&format!("planes_layout_{name}"));
        for (file, bytes) in texspace_rti::relight_layout(&t, 100).unwrap() {
            std::fs::write(dir.join(file), bytes).unwrap();
        }
        let back = RelightableTexture::open(&dir).unwrap();
        assert_eq!(
            (back.basis(), back.plane_count()),
            (t.basis(), t.plane_count())
        );
        let (a, b) = (
            t.coefficient_planes().unwrap(),
            back.coefficient_planes().unwrap(),
        );
        let (_, mul, _) = t.quantised_planes();
        let np = t.plane_count();
        for p in 0..np {
            // 8-bit steps of each plane's range, plus JPEG's error at quality 100.
            let step = (mul[p].abs() * 255.0).max(1e-6) / 255.0;
            let worst = (0..(w * h) as usize)
                .map(|i| (a[i * np + p] - b[i * np + p]).abs())
                .fold(0f32, f32::max);
            let range = a
                .iter()
                .skip(p)
                .step_by(np)
                .fold(f32::MIN, |m, &x| m.max(x))
                - a.iter()
                    .skip(p)
                    .step_by(np)
                    .fold(f32::MAX, |m, &x| m.min(x));
            assert!(
                worst <= 0.03 * range.max(step) + 2.0 * step,
                "{name} plane {p}: {worst} (range {range})"
            );
        }
    }
}
