//! The viewer's texture decoders (feature `textures`): texspace-rti's
//! readers for HP `.ptm` files (all four variants, the JPEG-compressed ones
//! included) and RTIViewer's HSH `.rti` (orders 2, 3, 4), compiled into a
//! separate wasm module (`web/viewer/scripts/prepare.mjs`) so that the npm
//! package's core stays small.
//!
//! A decoded texture comes out in the viewer's one representation
//! (`web/viewer/src/ptm.js`): images of four bytes a texel (RGBA, A = 255),
//! **bottom row first** (texture order, uploaded without a flip), plane `p`
//! being channel `p % 3` of image `p / 3`, its value in the shader
//! `byte/255 · mul[p] + add[p]`:
//!
//! * PTM RGB: image `j` holds term `j` of R, G, B in relight's order
//!   `1, lu, lv, lu², lu·lv, lv²` (HP's `a5, a3, a4, a0, a2, a1`); HP's
//!   coefficient `(raw − bias)·scale` in 0..255 units is
//!   `raw/255 · scale − bias·scale/255` in 0..1 units.
//! * PTM LRGB: image 0 the colour (raw bytes, `mul` 1, `add` 0), images 1
//!   and 2 the six luminance terms; colour = luminance × base colour.
//! * HSH (`.rti`): image `k` holds term `k` of R, G, B (`order²` images),
//!   the coefficient `byte/255 · scale[k] + bias[k]` as the file defines it.
//!
//! ABI: [`ts_texture_decode`] with the file's bytes and name, then
//! [`ts_texture_meta_ptr`] / [`ts_texture_meta_len`] (a JSON object) and
//! [`ts_texture_planes_ptr`] / [`ts_texture_planes_len`], then
//! [`ts_texture_release`]. Errors leave a message at `ts_error_ptr`.

use std::sync::Mutex;

use texspace_rti::{Limits, Ptm, PtmColor, Rti};

/// The largest texture decoded in the browser, in texels (2²³, about
/// 2900²): a wasm32 module has 4 GiB of memory, and an order-4 HSH texture
/// takes 112 bytes a texel while it is converted (48 read, 64 written).
pub const MAX_TEXELS: u64 = 1 << 23;

/// relight's PTM term order, as HP indices (`a0..a5` = lu², lv², lu·lv, lu, lv, 1).
const HP_OF: [usize; 6] = [5, 3, 4, 0, 2, 1];

/// A texture in the viewer's representation (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct ViewerTexture {
    pub width: u32,
    pub height: u32,
    /// `"ptm"` or `"hsh"`.
    pub basis: &'static str,
    /// Basis terms: 6 (PTM), 4, 9 or 16 (HSH orders 2, 3, 4).
    pub terms: usize,
    /// `"rgb"` or `"lrgb"`.
    pub color: &'static str,
    /// What the file was: `PTM_FORMAT_JPEG_LRGB`, `HSH order 3`, ….
    pub format: String,
    /// Per plane (3 per image): value = byte/255 · mul + add.
    pub mul: Vec<f32>,
    pub add: Vec<f32>,
    /// `images` RGBA images of `width × height`, bottom row first.
    pub planes: Vec<u8>,
}

impl ViewerTexture {
    /// Number of RGBA images.
    pub fn images(&self) -> usize {
        self.mul.len() / 3
    }

    /// The metadata as a JSON object (everything but the planes).
    pub fn meta_json(&self) -> String {
        let list = |v: &[f32]| v.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join(",");
        format!(
            "{{\"width\":{},\"height\":{},\"basis\":\"{}\",\"terms\":{},\"color\":\"{}\",\"format\":\"{}\",\"images\":{},\"mul\":[{}],\"add\":[{}]}}",
            self.width,
            self.height,
            self.basis,
            self.terms,
            self.color,
            self.format,
            self.images(),
            list(&self.mul),
            list(&self.add)
        )
    }
}

/// The limits the browser reads files within (see [`MAX_TEXELS`]).
pub fn limits() -> Limits {
    Limits::with_max_pixels(MAX_TEXELS)
}

/// Decodes a `.ptm` or `.rti` file (told by its first bytes, else by the
/// extension of `name`). `name`: what errors call the file.
pub fn decode(bytes: &[u8], name: &str) -> Result<ViewerTexture, String> {
    let lower = name.to_ascii_lowercase();
    let limits = limits();
    if bytes.starts_with(b"PTM_1.2") || (lower.ends_with(".ptm") && !bytes.starts_with(b"#HSH")) {
        let ptm = Ptm::from_bytes_with(bytes, name, &limits).map_err(|e| e.to_string())?;
        from_ptm(&ptm)
    } else if bytes.starts_with(b"#HSH") || lower.ends_with(".rti") {
        let rti = Rti::from_bytes_with(bytes, name, &limits).map_err(|e| e.to_string())?;
        from_rti(&rti)
    } else {
        Err(format!("{name}: not a texture the viewer reads (a .ptm starts with PTM_1.2, an HSH .rti with #HSH1.2; or choose info.json with its plane_N.jpg)"))
    }
}

fn finite(name: &str, v: &[f32]) -> Result<(), String> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(format!("{name}: a scale or bias is not finite"))
    }
}

/// Room for `images` RGBA images of `n` texels, alpha 255; an allocation
/// that fails is an error, not an abort.
fn rgba_images(images: usize, n: usize) -> Result<Vec<u8>, String> {
    let len = images.checked_mul(n).and_then(|x| x.checked_mul(4)).ok_or("texture too large")?;
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| format!("cannot allocate {len} bytes for the texture's planes (out of memory)"))?;
    v.resize(len, 255);
    Ok(v)
}

/// A PTM (read by texspace-rti, rows top first) in the viewer's layout.
pub fn from_ptm(ptm: &Ptm) -> Result<ViewerTexture, String> {
    finite("PTM", &ptm.scale)?;
    let (w, h) = (ptm.width as usize, ptm.height as usize);
    let n = w * h;
    let rgb = ptm.color == PtmColor::Rgb;
    let images = if rgb { 6 } else { 3 };
    let cpt = ptm.coefficients_per_texel();
    if ptm.coefficients.len() != n * cpt || (!rgb && ptm.rgb.len() != 3 * n) {
        return Err("PTM buffers do not match its size".into());
    }
    let mut planes = rgba_images(images, n)?;
    let (mut mul, mut add) = (vec![1.0f32; 3 * images], vec![0.0f32; 3 * images]);
    for row in 0..h {
        // Output row `row` (from the bottom) is the PTM's row h − 1 − row.
        let src = (h - 1 - row) * w;
        let dst = row * w;
        for x in 0..w {
            let (s, d) = (src + x, dst + x);
            let coef = &ptm.coefficients[s * cpt..(s + 1) * cpt];
            if rgb {
                for c in 0..3 {
                    for (j, &hp) in HP_OF.iter().enumerate() {
                        planes[4 * (j * n + d) + c] = coef[6 * c + hp];
                    }
                }
            } else {
                for (j, &hp) in HP_OF.iter().enumerate() {
                    planes[4 * ((1 + j / 3) * n + d) + j % 3] = coef[hp];
                }
                planes[4 * d..4 * d + 3].copy_from_slice(&ptm.rgb[3 * s..3 * s + 3]);
            }
        }
    }
    for (j, &hp) in HP_OF.iter().enumerate() {
        let (m, a) = (ptm.scale[hp], -(ptm.bias[hp] as f32) * ptm.scale[hp] / 255.0);
        if rgb {
            for c in 0..3 {
                mul[3 * j + c] = m;
                add[3 * j + c] = a;
            }
        } else {
            mul[3 + j] = m;
            add[3 + j] = a;
        }
    }
    Ok(ViewerTexture {
        width: ptm.width,
        height: ptm.height,
        basis: "ptm",
        terms: 6,
        color: if rgb { "rgb" } else { "lrgb" },
        format: ptm.format.name().to_string(),
        mul,
        add,
        planes,
    })
}

/// An HSH `.rti` (rows top first; band, then term innermost) in the
/// viewer's layout.
pub fn from_rti(rti: &Rti) -> Result<ViewerTexture, String> {
    finite("RTI", &rti.scale)?;
    finite("RTI", &rti.bias)?;
    let (w, h) = (rti.width as usize, rti.height as usize);
    let n = w * h;
    let nt = rti.terms();
    if rti.coefficients.len() != n * 3 * nt || rti.scale.len() != nt || rti.bias.len() != nt {
        return Err("RTI buffers do not match its size".into());
    }
    let mut planes = rgba_images(nt, n)?;
    for row in 0..h {
        let src = (h - 1 - row) * w;
        let dst = row * w;
        for x in 0..w {
            let texel = &rti.coefficients[(src + x) * 3 * nt..(src + x + 1) * 3 * nt];
            for band in 0..3 {
                for k in 0..nt {
                    planes[4 * (k * n + dst + x) + band] = texel[band * nt + k];
                }
            }
        }
    }
    let mul = (0..3 * nt).map(|p| rti.scale[p / 3]).collect();
    let add = (0..3 * nt).map(|p| rti.bias[p / 3]).collect();
    Ok(ViewerTexture {
        width: rti.width,
        height: rti.height,
        basis: "hsh",
        terms: nt,
        color: "rgb",
        format: format!("HSH order {}", rti.order),
        mul,
        add,
        planes,
    })
}

// ---------------------------------------------------------------- the C ABI

/// The last decoded texture: its metadata JSON and its planes.
static DECODED: Mutex<Option<(Vec<u8>, Vec<u8>)>> = Mutex::new(None);

fn decoded() -> std::sync::MutexGuard<'static, Option<(Vec<u8>, Vec<u8>)>> {
    DECODED.lock().unwrap_or_else(|p| p.into_inner())
}

/// Decode the file `bytes[..len]` named `name[..name_len]` (UTF-8); keeps
/// the result until [`ts_texture_release`] or the next decode. Returns 0,
/// or 1 with a message at `ts_error_ptr`.
///
/// # Safety
/// Both pointers must be valid for their lengths.
#[no_mangle]
pub unsafe extern "C" fn ts_texture_decode(bytes: *const u8, len: usize, name: *const u8, name_len: usize) -> i32 {
    *decoded() = None;
    let name = String::from_utf8_lossy(super::slice(name, name_len)).into_owned();
    match decode(super::slice(bytes, len), &name) {
        Ok(t) => {
            let meta = t.meta_json().into_bytes();
            *decoded() = Some((meta, t.planes));
            0
        }
        Err(e) => super::set_error(e),
    }
}

/// Pointer to the decoded texture's metadata (UTF-8 JSON).
#[no_mangle]
pub extern "C" fn ts_texture_meta_ptr() -> *const u8 {
    decoded().as_ref().map_or(core::ptr::null(), |d| d.0.as_ptr())
}

/// Length of the metadata in bytes (0 when nothing is decoded).
#[no_mangle]
pub extern "C" fn ts_texture_meta_len() -> usize {
    decoded().as_ref().map_or(0, |d| d.0.len())
}

/// Pointer to the decoded planes (`images · width · height · 4` bytes).
#[no_mangle]
pub extern "C" fn ts_texture_planes_ptr() -> *const u8 {
    decoded().as_ref().map_or(core::ptr::null(), |d| d.1.as_ptr())
}

/// Length of the planes in bytes.
#[no_mangle]
pub extern "C" fn ts_texture_planes_len() -> usize {
    decoded().as_ref().map_or(0, |d| d.1.len())
}

/// Free the decoded texture.
#[no_mangle]
pub extern "C" fn ts_texture_release() {
    *decoded() = None;
}

#[cfg(test)]
mod tests {
    use super::*;
    use texspace_rti::{PtmFormat, RelightableTexture};

    /// A 3×2 LRGB PTM with distinct bytes everywhere.
    fn ptm(color: PtmColor) -> Ptm {
        let (w, h) = (3u32, 2u32);
        let n = (w * h) as usize;
        let cpt = if color == PtmColor::Rgb { 18 } else { 6 };
        Ptm {
            width: w,
            height: h,
            color,
            scale: [0.5, 0.75, 1.0, 1.25, 1.5, 2.0],
            bias: [10, 20, 30, 40, 50, 60],
            coefficients: (0..n * cpt).map(|i| (i * 7 % 251) as u8).collect(),
            rgb: if color == PtmColor::Rgb { Vec::new() } else { (0..3 * n).map(|i| (40 + i * 11) as u8).collect() },
            format: if color == PtmColor::Rgb { PtmFormat::Rgb } else { PtmFormat::Lrgb },
            jpeg: None,
        }
    }

    /// Evaluates the viewer layout as the shader does (PTM: relight order).
    fn shade(t: &ViewerTexture, x: usize, row_from_bottom: usize, l: [f32; 3]) -> [f32; 3] {
        let n = (t.width * t.height) as usize;
        let d = row_from_bottom * t.width as usize + x;
        let v = |p: usize| t.planes[4 * ((p / 3) * n + d) + p % 3] as f32 / 255.0 * t.mul[p] + t.add[p];
        let w: Vec<f32> = if t.basis == "ptm" {
            vec![1.0, l[0], l[1], l[0] * l[0], l[0] * l[1], l[1] * l[1]]
        } else {
            texspace_rti::hsh_weights(l)[..t.terms].to_vec()
        };
        if t.color == "lrgb" {
            let lum: f32 = (0..6).map(|j| w[j] * v(3 + j)).sum();
            return [0, 1, 2].map(|c| t.planes[4 * d + c] as f32 / 255.0 * lum);
        }
        [0, 1, 2].map(|c| (0..t.terms).map(|k| w[k] * v(3 * k + c)).sum::<f32>())
    }

    /// The layout, evaluated as the shader does, equals texspace-rti's own
    /// evaluation (before its clamp to 0..1) texel by texel, rows flipped.
    fn agrees(tex: &RelightableTexture, t: &ViewerTexture) {
        for l in [[0.3f32, 0.2, 0.932], [-0.5, 0.4, 0.768], [0.1, -0.6, 0.794]] {
            let r = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt();
            let l = l.map(|v| v / r);
            for y in 0..t.height {
                for x in 0..t.width {
                    let want = tex.evaluate(x, y, l);
                    let got = shade(t, x as usize, (t.height - 1 - y) as usize, l).map(|v| v.clamp(0.0, 1.0));
                    for c in 0..3 {
                        assert!((want[c] - got[c]).abs() < 2e-5, "texel ({x},{y}) channel {c} light {l:?}: {} vs {}", want[c], got[c]);
                    }
                }
            }
        }
    }

    #[test]
    fn ptm_rgb_and_lrgb_match_texspace_rti() {
        for color in [PtmColor::Rgb, PtmColor::Lrgb] {
            let p = ptm(color);
            let t = from_ptm(&p).unwrap();
            assert_eq!(t.images(), if color == PtmColor::Rgb { 6 } else { 3 });
            agrees(&RelightableTexture::from_ptm(&p).unwrap(), &t);
        }
    }

    #[test]
    fn rti_orders_2_3_4_match_texspace_rti() {
        for order in [2u32, 3, 4] {
            let nt = (order * order) as usize;
            let (w, h) = (2u32, 3u32);
            let r = Rti {
                width: w,
                height: h,
                order,
                basis_type: 2,
                scale: (0..nt).map(|k| 0.5 + 0.1 * k as f32).collect(),
                bias: (0..nt).map(|k| -0.2 + 0.03 * k as f32).collect(),
                coefficients: (0..(w * h) as usize * 3 * nt).map(|i| (i * 13 % 256) as u8).collect(),
                comments: Vec::new(),
            };
            let t = from_rti(&r).unwrap();
            assert_eq!((t.terms, t.images()), (nt, nt));
            agrees(&RelightableTexture::from_rti(&r).unwrap(), &t);
            // Through the bytes, as the browser gets them.
            assert_eq!(decode(&r.to_bytes().unwrap(), "x.rti").unwrap(), t);
        }
    }

    #[test]
    fn other_files_are_refused_by_name() {
        let e = decode(b"\x89PNG\r\n\x1a\n....", "photo.png").unwrap_err();
        assert!(e.contains("photo.png") && e.contains("not a texture"), "{e}");
        let e = decode(b"PTM_1.2\nPTM_FORMAT_LUM\n2 2\n", "a.ptm").unwrap_err();
        assert!(e.contains("a.ptm"), "{e}");
    }
}
