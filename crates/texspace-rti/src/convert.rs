//! Between formats: refitting a texture to another basis (an
//! approximation, with its error measured), and writing the relight/OpenLIME
//! web layout.

use image::Rgb32FImage;

use crate::basis::Basis;
use crate::error::{Result, RtiError};
use crate::fit::fit_ptm;
use crate::fit_hsh::fit_hsh;
use crate::ptm::{Ptm, PtmColor};
use crate::rti::Rti;
use crate::texture::{relight_plane_index, ColorModel, RelightableTexture};

/// The lights refitting samples a texture under: a dome of 89 directions
/// (the zenith and rings at 10°, 20°, …, 80° elevation, alternating offsets).
pub fn refit_lights() -> Vec<[f32; 3]> {
    dome(
        &[10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0],
        &[16, 15, 14, 12, 11, 9, 7, 4],
        0.0,
    )
}

/// Lights for measuring a conversion, none of them among
/// [`refit_lights`]: rings at 15°, 35°, 55°, 75°, turned half a step.
pub fn check_lights() -> Vec<[f32; 3]> {
    dome(&[15.0, 35.0, 55.0, 75.0], &[12, 10, 8, 4], 0.5)
}

fn dome(elevations: &[f32], counts: &[usize], turn: f32) -> Vec<[f32; 3]> {
    let mut l = if turn == 0.0 {
        vec![[0.0, 0.0, 1.0]]
    } else {
        vec![]
    };
    for (ring, (&el, &n)) in elevations.iter().zip(counts).enumerate() {
        let e = el.to_radians();
        for i in 0..n {
            let a = (i as f32 + turn + 0.5 * (ring % 2) as f32) / n as f32 * std::f32::consts::TAU;
            l.push([e.cos() * a.cos(), e.cos() * a.sin(), e.sin()]);
        }
    }
    l
}

/// `tex` evaluated (unclamped) under every one of `lights`.
fn sample(tex: &RelightableTexture, lights: &[[f32; 3]]) -> Vec<Rgb32FImage> {
    lights.iter().map(|&l| tex.render_unclamped(l)).collect()
}

/// A PTM reproducing `tex`: least squares over its values under
/// [`refit_lights`]. Exact up to requantisation when `tex` is already a
/// PTM of the same colour model; an approximation otherwise.
pub fn refit_ptm(tex: &RelightableTexture, color: PtmColor) -> Result<Ptm> {
    let lights = refit_lights();
    fit_ptm(&lights, &sample(tex, &lights), color)
}

/// An HSH `.rti` of `order` reproducing `tex` (as [`refit_ptm`]). Only
/// RGB: an LRGB source's colour is multiplied in.
pub fn refit_hsh(tex: &RelightableTexture, order: u32) -> Result<Rti> {
    let lights = refit_lights();
    fit_hsh(&lights, &sample(tex, &lights), order)
}

/// How far `b` is from `a` relit under `lights`: RMS and largest
/// difference in 8-bit levels over all texels and channels (the two must
/// have the same size).
pub fn relit_difference(
    a: &RelightableTexture,
    b: &RelightableTexture,
    lights: &[[f32; 3]],
) -> Result<(f64, f64)> {
    if (a.width(), a.height()) != (b.width(), b.height()) {
        return Err(RtiError::Fit(format!(
            "sizes differ: {}×{} and {}×{}",
            a.width(),
            a.height(),
            b.width(),
            b.height()
        )));
    }
    let (mut se, mut n, mut max) = (0f64, 0f64, 0f64);
    for &l in lights {
        let (x, y) = (a.relight_image(l), b.relight_image(l));
        for (p, q) in x.as_raw().iter().zip(y.as_raw()) {
            let d = *p as f64 - *q as f64;
            se += d * d;
            max = max.max(d.abs());
            n += 1.0;
        }
    }
    Ok(((se / n.max(1.0)).sqrt(), max))
}

/// The files of the relight/OpenLIME web layout for `tex` (`info.json`,
/// `plane_0.jpg`, …), as (name, bytes), to be written into one folder.
///
/// relight's layout holds the PTM basis and order-3 HSH (nine terms), RGB
/// or LRGB; other bases are refused (refit first with [`refit_hsh`]).
/// Each plane is quantised over its own range (`scale` = range, `bias` =
/// −min/range, so a value is `(byte/255 − bias)·scale`), three planes to a
/// JPEG of `quality` (1..=100); LRGB base colours are stored raw (scale 1,
/// bias 0) as relight does.
pub fn relight_layout(tex: &RelightableTexture, quality: u8) -> Result<Vec<(String, Vec<u8>)>> {
    let mem = || std::path::PathBuf::from("<memory>");
    if !matches!(tex.basis(), Basis::Ptm | Basis::Hsh) {
        return Err(RtiError::Unsupported {
            file: mem(),
            what: format!(
                "{:?} in the relight layout: it holds PTM and order-3 HSH only (refit to order 3 first)",
                tex.basis()
            ),
        });
    }
    if !(1..=100).contains(&quality) {
        return Err(RtiError::BadHeader {
            file: mem(),
            what: format!("JPEG quality {quality} (must be 1..=100)"),
        });
    }
    let (w, h) = (tex.width() as usize, tex.height() as usize);
    let n = w * h;
    let np = tex.plane_count();
    let raw_colour = |p: usize| tex.color_model() == ColorModel::Lrgb && p < 3;
    let mut scale = vec![1f64; np];
    let mut bias = vec![0f64; np];
    for p in 0..np {
        if raw_colour(p) {
            continue;
        }
        let c = relight_plane_index(tex.basis(), tex.color_model(), p);
        let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
        for t in 0..n {
            let v = tex.plane_value(t, c);
            lo = lo.min(v);
            hi = hi.max(v);
        }
        let range = (hi - lo) as f64;
        if range > 0.0 {
            scale[p] = range;
            bias[p] = -(lo as f64) / range;
        } else {
            // A constant plane: byte 255 carries the value.
            scale[p] = if lo != 0.0 { lo.abs() as f64 } else { 1.0 };
            bias[p] = if lo < 0.0 { 2.0 } else { 0.0 };
        }
    }
    let mut files = Vec::new();
    for j in 0..np.div_ceil(3) {
        let mut rgb = vec![0u8; n * 3];
        for c in 0..3 {
            let p = 3 * j + c;
            if p >= np {
                break;
            }
            let ci = relight_plane_index(tex.basis(), tex.color_model(), p);
            for t in 0..n {
                let v = tex.plane_value(t, ci) as f64;
                let b = if raw_colour(p) {
                    255.0 * v
                } else {
                    255.0 * (v / scale[p] + bias[p])
                };
                rgb[t * 3 + c] = b.round().clamp(0.0, 255.0) as u8;
            }
        }
        let mut jpeg = Vec::new();
        image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, quality)
            .encode(&rgb, w as u32, h as u32, image::ExtendedColorType::Rgb8)
            .map_err(|e| RtiError::Image {
                file: mem(),
                what: format!("plane_{j}.jpg"),
                message: format!("JPEG encoding failed: {e}"),
            })?;
        files.push((format!("plane_{j}.jpg"), jpeg));
    }
    let info = serde_json::json!({
        "width": w,
        "height": h,
        "format": "jpg",
        "type": if tex.basis() == Basis::Ptm { "ptm" } else { "hsh" },
        "colorspace": if tex.color_model() == ColorModel::Rgb { "rgb" } else { "lrgb" },
        "nplanes": np,
        "quality": quality,
        "materials": [{ "scale": scale, "bias": bias }],
        "lights": tex.listed_lights().iter().flatten().collect::<Vec<_>>(),
    });
    files.insert(
        0,
        (
            "info.json".to_string(),
            serde_json::to_vec_pretty(&info).unwrap_or_default(),
        ),
    );
    Ok(files)
}
