//! Conversions between `.ptm`, `.rti` and the relight layout, each within
//! its stated error (relit under lights none of the refits used).

mod common;

use common::{dome, render_relief, scratch_dir};
use texspace_rti::{
    check_lights, fit_hsh, fit_ptm, refit_hsh, refit_ptm, relight_layout, relit_difference, Basis,
    ColorModel, PtmColor, RelightableTexture,
};

fn photos() -> (Vec<[f32; 3]>, Vec<image::Rgb32FImage>) {
    let lights = dome();
    let p = lights.iter().map(|&l| render_relief(40, 30, l)).collect();
    (lights, p)
}

fn through_relight_layout(tex: &RelightableTexture, name: &str) -> RelightableTexture {
    let dir = scratch_dir(name);
    for (f, bytes) in relight_layout(tex, 95).unwrap() {
        std::fs::write(dir.join(f), bytes).unwrap();
    }
    RelightableTexture::open(&dir).unwrap()
}

/// Bounds are RMS 8-bit levels over 34 check lights. Measured when written:
/// ptm → relight 0.74 (RGB) / 0.99 (LRGB); ptm → ptm 0.00 / 0.39;
/// ptm → hsh3 1.30, → hsh4 0.81; hsh3 → relight 0.61, → hsh2 3.10,
/// → hsh4 0.00, → ptm 6.35 (max 18).
#[test]
fn conversions_stay_within_their_stated_errors() {
    let (lights, photos) = photos();
    let check = check_lights();
    let mut report = String::new();
    let mut measure = |what: &str, a: &RelightableTexture, b: &RelightableTexture, bound: f64| {
        let (rms, max) = relit_difference(a, b, &check).unwrap();
        report += &format!("{what}: RMS {rms:.2} max {max:.0}; ");
        assert!(rms < bound, "{what}: RMS {rms:.2} ≥ {bound} ({report})");
    };
    for color in [PtmColor::Rgb, PtmColor::Lrgb] {
        let ptm = RelightableTexture::from_ptm(&fit_ptm(&lights, &photos, color).unwrap()).unwrap();
        // PTM → relight layout (requantised, JPEG q95) → back.
        let r = through_relight_layout(&ptm, &format!("convert-ptm-{color:?}"));
        assert_eq!(
            (r.basis(), r.color_model()),
            (Basis::Ptm, ptm.color_model())
        );
        measure(&format!("ptm {color:?} → relight"), &ptm, &r, 1.5);
        // PTM → PTM by refitting: the same basis, so requantisation only.
        let p2 = RelightableTexture::from_ptm(&refit_ptm(&ptm, color).unwrap()).unwrap();
        measure(&format!("ptm {color:?} → ptm"), &ptm, &p2, 0.8);
        // PTM → HSH 3 and 4: a different basis, approximated.
        for order in [3, 4] {
            let h = RelightableTexture::from_rti(&refit_hsh(&ptm, order).unwrap()).unwrap();
            measure(&format!("ptm {color:?} → hsh{order}"), &ptm, &h, 2.0);
        }
    }
    let hsh = RelightableTexture::from_rti(&fit_hsh(&lights, &photos, 3).unwrap()).unwrap();
    let r = through_relight_layout(&hsh, "convert-hsh");
    assert_eq!((r.basis(), r.color_model()), (Basis::Hsh, ColorModel::Rgb));
    measure("hsh3 → relight", &hsh, &r, 1.5);
    for order in [2, 4] {
        let h = RelightableTexture::from_rti(&refit_hsh(&hsh, order).unwrap()).unwrap();
        measure(
            &format!("hsh3 → hsh{order}"),
            &hsh,
            &h,
            if order == 4 { 0.8 } else { 4.5 },
        );
    }
    let p = RelightableTexture::from_ptm(&refit_ptm(&hsh, PtmColor::Rgb).unwrap()).unwrap();
    measure("hsh3 → ptm", &hsh, &p, 8.0);
    eprintln!("{report}");
    // Order 4 is refused by the relight layout, with a clear message.
    let h4 = RelightableTexture::from_rti(&fit_hsh(&lights, &photos, 4).unwrap()).unwrap();
    let e = relight_layout(&h4, 90).unwrap_err().to_string();
    assert!(e.contains("order-3 HSH only"), "{e}");
}
