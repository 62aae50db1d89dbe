//! JPEG-compressed PTMs written here read back by texspace's own reader
//! (HP's format document, JPEG variants) within the compression error.

mod common;

use common::{dome, render_relief, scratch_dir};
use texspace_rti::{fit_ptm, Ptm, PtmColor, PtmFormat, PtmJpegOptions, RelightableTexture};

fn fitted(color: PtmColor) -> Ptm {
    let (w, h) = (37, 29); // not multiples of the 8×8 JPEG block
    let lights = dome();
    let photos: Vec<_> = lights.iter().map(|&l| render_relief(w, h, l)).collect();
    fit_ptm(&lights, &photos, color).unwrap()
}

/// Largest and mean absolute byte difference of coefficients and colours.
fn byte_error(a: &Ptm, b: &Ptm) -> (u8, f64) {
    let pairs = a
        .coefficients
        .iter()
        .zip(&b.coefficients)
        .chain(a.rgb.iter().zip(&b.rgb));
    let (mut max, mut sum, mut n) = (0u8, 0f64, 0f64);
    for (x, y) in pairs {
        let d = x.abs_diff(*y);
        max = max.max(d);
        sum += d as f64;
        n += 1.0;
    }
    (max, sum / n)
}

#[test]
fn jpeg_ptm_write_read_within_quantisation() {
    let dir = scratch_dir("ptm_jpeg_write");
    for (color, format) in [
        (PtmColor::Rgb, PtmFormat::JpegRgb),
        (PtmColor::Lrgb, PtmFormat::JpegLrgb),
    ] {
        let ptm = fitted(color);
        let plain_len = ptm.to_bytes().unwrap().len();
        for quality in [75u8, 95] {
            let path = dir.join(format!("{color:?}-{quality}.ptm"));
            ptm.write_jpeg(
                &path,
                &PtmJpegOptions {
                    quality,
                    max_error: None,
                },
            )
            .unwrap();
            let back = Ptm::read(&path).unwrap();
            assert_eq!(back.format, format);
            assert_eq!(
                (back.width, back.height, back.color),
                (ptm.width, ptm.height, ptm.color)
            );
            assert_eq!((back.scale, back.bias), (ptm.scale, ptm.bias));
            let j = back.jpeg.as_ref().unwrap();
            assert_eq!(j.quality, quality as i32);
            let (max, mean) = byte_error(&ptm, &back);
            eprintln!("{color:?} q{quality}: {} bytes (uncompressed {plain_len}), byte error max {max} mean {mean:.2}", std::fs::metadata(&path).unwrap().len());
            // Smooth fitted planes: JPEG at these qualities is off by about
            // a level on average (measured: mean 1.13 RGB, 1.03 LRGB at q75;
            // 0.50, 0.45 at q95; largest 12 and 6).
            assert!(
                mean < if quality == 75 { 1.5 } else { 0.8 },
                "{color:?} q{quality}: mean {mean}"
            );
            // Relit, the compressed file stays close to the original.
            let (a, b) = (
                RelightableTexture::from_ptm(&ptm).unwrap(),
                RelightableTexture::from_ptm(&back).unwrap(),
            );
            let l = [0.3, -0.4, 0.866];
            let d = common::mean_abs_diff(&a.relight_image(l), &b.relight_image(l));
            assert!(
                d < 3.0,
                "{color:?} q{quality}: relit mean difference {d} levels"
            );
        }
        // Side information bounds every byte's error.
        for tol in [0u8, 2] {
            let bytes = ptm
                .to_jpeg_bytes(&PtmJpegOptions {
                    quality: 60,
                    max_error: Some(tol),
                })
                .unwrap();
            let back = Ptm::from_bytes(&bytes, "side.ptm").unwrap();
            let (max, _) = byte_error(&ptm, &back);
            assert!(
                max <= tol,
                "{color:?} max_error {tol}: a byte is off by {max}"
            );
            assert!(back.jpeg.unwrap().side_info_sizes.iter().any(|&s| s > 0));
        }
    }
}

#[test]
fn jpeg_ptm_rejects_bad_quality() {
    let ptm = fitted(PtmColor::Lrgb);
    for q in [0u8, 101] {
        let e = ptm
            .to_jpeg_bytes(&PtmJpegOptions {
                quality: q,
                max_error: None,
            })
            .unwrap_err();
        assert!(e.to_string().contains("JPEG quality"), "{e}");
    }
}
