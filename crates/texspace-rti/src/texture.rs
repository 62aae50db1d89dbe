//! One evaluable type for every supported relightable texture.

use std::path::Path;

use image::RgbImage;

use crate::basis::{Basis, HSH_TERMS};
use crate::error::{Result, RtiError};
use crate::ptm::{Ptm, PtmColor};
use crate::rti::Rti;
use crate::untrusted::{
    decode_checked, image_dimensions, read_reference, resolve_reference, try_zeroed, Limits,
};

/// How colour is modelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ColorModel {
    /// One set of basis coefficients per channel.
    Rgb,
    /// One set of luminance coefficients; colour = luminance × per-texel RGB.
    Lrgb,
}
/// Largest number of coefficient planes of any supported layout (HSH order 4, RGB).
const MAX_PLANES: usize = 48;

/// A relightable texture ready for evaluation: 8-bit coefficient planes with
/// a per-plane affine dequantisation, a basis and a colour model.
///
/// Conventions, for every source format:
///
/// * Texel `(x, y)` has `y = 0` at the **top** row of the image.
/// * The light is a unit vector `(lu, lv, lw)` in texture space: `lu` along
///   increasing `x` (right), `lv` towards the top of the image (decreasing
///   `y`, i.e. increasing texture `v = 1 − t`), `lw` out of the surface.
///   This is the frame of the HP PTM format (origin lower-left) and of
///   relight's light directions (relight's own `.ptm` export maps its
///   `(x, y)` to HP's `(u, v)` unchanged while flipping rows).
/// * Results are RGB in 0..=1 in the encoding of the photographs the texture
///   was fitted from (normally sRGB-encoded; no transfer function is applied
///   here), clamped to 0..=1.
/// * A light with `lw < 0` (below the surface) gives black `[0, 0, 0]`, as
///   does a zero or non-finite light vector. The light is normalised before
///   use, so a non-unit vector is accepted.
#[derive(Debug, Clone, PartialEq)]
pub struct RelightableTexture {
    width: u32,
    height: u32,
    basis: Basis,
    color: ColorModel,
    nplanes: usize,
    /// value = raw · mul + add, per plane.
    mul: Vec<f32>,
    add: Vec<f32>,
    /// Texel-major raw bytes, `nplanes` per texel, top row first.
    /// Plane order: RGB `channel·nb + k`; LRGB `k` (luminance) then
    /// `nb + channel` (colour).
    data: Vec<u8>,
    lights: Vec<[f32; 3]>,
}

impl RelightableTexture {
    /// Opens a relightable texture: a `.ptm` file, an HSH `.rti` file
    /// (told by its extension), or a relight/OpenLIME directory (or its
    /// `info.json`), within [`Limits::from_env`].
    ///
    /// `path`: the file or directory.
    pub fn open(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        Self::open_with(path, &Limits::from_env_for(path)?)
    }

    /// [`Self::open`] within `limits` (see [`Ptm::read_with`] and
    /// [`Self::open_relight_dir_with`]).
    pub fn open_with(path: impl AsRef<Path>, limits: &Limits) -> Result<Self> {
        let path = path.as_ref();
        if path.is_dir() {
            return Self::open_relight_dir_with(path, limits);
        }
        if path.file_name().and_then(|n| n.to_str()) == Some("info.json") {
            let dir = match path.parent() {
                Some(d) if !d.as_os_str().is_empty() => d,
                _ => Path::new("."),
            };
            return Self::open_relight_dir_with(dir, limits);
        }
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase());
        if ext.as_deref() == Some("rti") {
            return Self::from_rti_owned(Rti::read_with(path, limits)?, path);
        }
        Self::from_ptm_owned(Ptm::read_with(path, limits)?)
    }

    /// Converts an HSH [`Rti`] for evaluation (no requantisation: the
    /// bytes, scales and biases are used as they are).
    ///
    /// `rti`: buffers matching its size and order, else
    /// [`RtiError::BadHeader`] naming `"<memory>"`.
    pub fn from_rti(rti: &Rti) -> Result<Self> {
        rti.check(Path::new("<memory>"))?;
        let mut data = try_zeroed(0, Path::new("<memory>"), "")?;
        data.try_reserve_exact(rti.coefficients.len())
            .map_err(|_| RtiError::TooLarge {
                file: "<memory>".into(),
                message: "cannot allocate a copy of the coefficients (out of memory)".into(),
            })?;
        data.extend_from_slice(&rti.coefficients);
        let mut owned = rti.clone();
        owned.coefficients = Vec::new();
        Self::from_rti_parts(owned, data)
    }

    fn from_rti_owned(mut rti: Rti, file: &Path) -> Result<Self> {
        rti.check(file)?;
        let data = std::mem::take(&mut rti.coefficients);
        Self::from_rti_parts(rti, data)
    }

    /// The `.rti` layout is this type's RGB plane order (band-major, term
    /// innermost); coefficient `byte/255·scale + bias`.
    fn from_rti_parts(rti: Rti, data: Vec<u8>) -> Result<Self> {
        let basis = rti.basis();
        let nb = basis.len();
        let nplanes = 3 * nb;
        let mut mul = vec![0.0; nplanes];
        let mut add = vec![0.0; nplanes];
        for c in 0..3 {
            for k in 0..nb {
                mul[c * nb + k] = rti.scale[k] / 255.0;
                add[c * nb + k] = rti.bias[k];
            }
        }
        Ok(RelightableTexture {
            width: rti.width,
            height: rti.height,
            basis,
            color: ColorModel::Rgb,
            nplanes,
            mul,
            add,
            data,
            lights: Vec::new(),
        })
    }

    /// Converts a [`Ptm`] for evaluation.
    ///
    /// `ptm`: a PTM whose buffers match its size and colour model (as
    /// [`Ptm::read`] returns); otherwise [`RtiError::BadHeader`] naming
    /// `"<memory>"`.
    pub fn from_ptm(ptm: &Ptm) -> Result<Self> {
        Self::check_ptm(ptm)?;
        let data = match ptm.color {
            PtmColor::Rgb => {
                let mut d = try_zeroed(0, Path::new("<memory>"), "")?;
                d.try_reserve_exact(ptm.coefficients.len())
                    .map_err(|_| RtiError::TooLarge {
                        file: "<memory>".into(),
                        message: "cannot allocate a copy of the coefficients (out of memory)"
                            .into(),
                    })?;
                d.extend_from_slice(&ptm.coefficients);
                d
            }
            PtmColor::Lrgb => Self::interleave_lrgb(ptm)?,
        };
        Ok(Self::from_ptm_data(ptm, data))
    }

    /// [`Self::from_ptm`] without copying an RGB PTM's coefficients.
    fn from_ptm_owned(mut ptm: Ptm) -> Result<Self> {
        Self::check_ptm(&ptm)?;
        let data = match ptm.color {
            PtmColor::Rgb => std::mem::take(&mut ptm.coefficients),
            PtmColor::Lrgb => {
                let d = Self::interleave_lrgb(&ptm)?;
                ptm.coefficients = Vec::new();
                ptm.rgb = Vec::new();
                d
            }
        };
        Ok(Self::from_ptm_data(&ptm, data))
    }

    /// LRGB: six luminance coefficients then three colour bytes per texel.
    fn interleave_lrgb(ptm: &Ptm) -> Result<Vec<u8>> {
        let n = ptm.width as usize * ptm.height as usize;
        let mut d = try_zeroed(0, Path::new("<memory>"), "")?;
        d.try_reserve_exact(n * 9).map_err(|_| RtiError::TooLarge {
            file: "<memory>".into(),
            message: format!(
                "cannot allocate {} bytes for the texture (out of memory)",
                n * 9
            ),
        })?;
        for t in 0..n {
            d.extend_from_slice(&ptm.coefficients[t * 6..t * 6 + 6]);
            d.extend_from_slice(&ptm.rgb[t * 3..t * 3 + 3]);
        }
        Ok(d)
    }

    fn check_ptm(ptm: &Ptm) -> Result<()> {
        let n = ptm.width as usize * ptm.height as usize;
        let (_, color) = match ptm.color {
            PtmColor::Rgb => (18, ColorModel::Rgb),
            PtmColor::Lrgb => (9, ColorModel::Lrgb),
        };
        let rgb_len = if color == ColorModel::Lrgb { n * 3 } else { 0 };
        if n == 0
            || ptm.coefficients.len() != n * ptm.coefficients_per_texel()
            || ptm.rgb.len() != rgb_len
        {
            return Err(RtiError::BadHeader {
                file: "<memory>".into(),
                what: format!(
                    "PTM buffers ({} coefficient, {} rgb bytes) do not match {}×{} {:?}",
                    ptm.coefficients.len(),
                    ptm.rgb.len(),
                    ptm.width,
                    ptm.height,
                    ptm.color
                ),
            });
        }
        Ok(())
    }

    fn from_ptm_data(ptm: &Ptm, data: Vec<u8>) -> Self {
        let (nplanes, color) = match ptm.color {
            PtmColor::Rgb => (18, ColorModel::Rgb),
            PtmColor::Lrgb => (9, ColorModel::Lrgb),
        };
        let mut mul = vec![1.0 / 255.0; nplanes];
        let mut add = vec![0.0; nplanes];
        let nc = if color == ColorModel::Rgb { 3 } else { 1 };
        for ch in 0..nc {
            for i in 0..6 {
                mul[ch * 6 + i] = ptm.scale[i] / 255.0;
                add[ch * 6 + i] = -(ptm.bias[i] as f32) * ptm.scale[i] / 255.0;
            }
        }
        // RGB: the coefficient layout already is channel·6 + i.
        RelightableTexture {
            width: ptm.width,
            height: ptm.height,
            basis: Basis::Ptm,
            color,
            nplanes,
            mul,
            add,
            data,
            lights: Vec::new(),
        }
    }

    /// Opens a relight/OpenLIME web layout: `info.json` plus `plane_N.jpg`.
    ///
    /// Supported: `type` `"ptm"` (6-term biquadratic) or `"hsh"` (9-term),
    /// `colorspace` `"rgb"` or `"lrgb"`. The layout's facts (from relight's
    /// builder and loader and OpenLIME's shader):
    ///
    /// * `nplanes` coefficient planes, three per JPEG: plane `p` is component
    ///   `p % 3` (R, G, B) of `plane_{p/3}.jpg`; the JPEGs are top row first.
    /// * Dequantisation per plane: `(byte/255 − bias[p]) · scale[p]`, with
    ///   `scale`/`bias` from `materials[0]`; results are in 0..1 units.
    /// * RGB: plane `3j + c` is basis coefficient `j` of channel `c`.
    /// * LRGB: planes 0..3 are the base colour; plane `3 + j` is luminance
    ///   coefficient `j`; colour = luminance × base colour.
    /// * relight's PTM basis order is `1, x, y, x², x·y, y²` (it is reordered
    ///   here to HP's order, see [`Basis::Ptm`]).
    ///
    /// The LRGB base colour planes are taken raw (`byte/255`), ignoring their
    /// `scale`/`bias`, as relight's C++ renderer does; relight's current
    /// builder writes scale 1, bias 0 for them anyway. OpenLIME's shader
    /// applies scale and bias to them too; that differs only for older files
    /// such as the shared `relight-ptm-lrgb`, which carries one common scale
    /// (1.3406) for all nine planes. On that coin, relit at the capture's
    /// lights, the raw base colour agrees with the RGB PTM of the same
    /// capture to a mean absolute difference of 5–8 levels of 255, the scaled
    /// one to 11–31 levels (about 1.34× too bright).
    ///
    /// `dir`: the directory holding `info.json`. Read within
    /// [`Limits::from_env`].
    pub fn open_relight_dir(dir: impl AsRef<Path>) -> Result<Self> {
        let dir = dir.as_ref();
        Self::open_relight_dir_with(dir, &Limits::from_env_for(dir)?)
    }

    /// [`Self::open_relight_dir`] within `limits`. The planes are files in
    /// `info.json`'s own folder (one that is a link to outside it, or not a
    /// regular file, is refused); the declared size is checked against
    /// `limits.max_pixels` and against every plane's header (and, for
    /// JPEG, its length) before the texture is allocated.
    pub fn open_relight_dir_with(dir: impl AsRef<Path>, limits: &Limits) -> Result<Self> {
        let dir = dir.as_ref();
        let info_path = dir.join("info.json");
        let info_limits = Limits {
            max_file_bytes: limits.max_file_bytes.min(64 << 20),
            ..*limits
        };
        let text = crate::untrusted::read_bounded(&info_path, &info_limits)?;
        let info = RelightInfo::parse(&text, &info_path)?;
        limits.check_pixels(
            &info_path,
            "the texture",
            info.width as u64,
            info.height as u64,
        )?;
        let nplanes = info.nplanes;
        let canon = |p: usize| relight_plane_index(info.basis, info.color, p);
        let mut mul = vec![0.0; nplanes];
        let mut add = vec![0.0; nplanes];
        for p in 0..nplanes {
            let c = canon(p);
            if info.color == ColorModel::Lrgb && p < 3 {
                // Base colour: the raw byte (see the doc comment).
                mul[c] = 1.0 / 255.0;
                add[c] = 0.0;
            } else {
                mul[c] = info.scale[p] / 255.0;
                add[c] = -info.bias[p] * info.scale[p];
            }
        }
        let (w, h) = (info.width as usize, info.height as usize);
        let n = w * h;
        let njpegs = nplanes.div_ceil(3);
        // Every plane's file and declared size, before allocating.
        let mut planes = Vec::with_capacity(njpegs);
        for j in 0..njpegs {
            let name = format!("plane_{j}.jpg");
            let canon = resolve_reference(&info_path, &name, limits)?;
            let file = dir.join(&name);
            let bytes = read_reference(&canon, &file, limits)?;
            let (pw, ph) =
                image_dimensions(&bytes, image::ImageFormat::Jpeg).map_err(|message| {
                    RtiError::Image {
                        file: file.clone(),
                        what: name.clone(),
                        message,
                    }
                })?;
            if pw as usize != w || ph as usize != h {
                return Err(RtiError::Image {
                    file,
                    what: name,
                    message: format!("is {pw}×{ph}, info.json says {w}×{h}"),
                });
            }
            planes.push((file, name, bytes));
        }
        let mut data = try_zeroed(n * nplanes, &info_path, "the texture")?;
        for (j, (file, name, bytes)) in planes.into_iter().enumerate() {
            let img =
                decode_checked(&bytes, image::ImageFormat::Jpeg, &file, &name, limits)?.into_rgb8();
            drop(bytes);
            if img.width() as usize != w || img.height() as usize != h {
                return Err(RtiError::Image {
                    file,
                    what: name,
                    message: format!(
                        "is {}×{}, info.json says {w}×{h}",
                        img.width(),
                        img.height()
                    ),
                });
            }
            let raw = img.into_raw();
            for c in 0..3 {
                let p = j * 3 + c;
                if p >= nplanes {
                    break;
                }
                let dst = canon(p);
                for t in 0..n {
                    data[t * nplanes + dst] = raw[t * 3 + c];
                }
            }
        }
        Ok(RelightableTexture {
            width: info.width,
            height: info.height,
            basis: info.basis,
            color: info.color,
            nplanes,
            mul,
            add,
            data,
            lights: info.lights,
        })
    }

    /// Number of coefficient planes: `terms × 3` for RGB, `terms + 3` for
    /// LRGB (see [`Self::coefficient_planes`]).
    pub fn plane_count(&self) -> usize {
        self.nplanes
    }

    /// Every coefficient plane, dequantised, for any source format (`.ptm`,
    /// `.rti`, relight layout): `width · height · plane_count` values,
    /// texel-major (texel `y · width + x`, `y = 0` the top row), then
    /// plane, in this order:
    ///
    /// * RGB: plane `c · terms + k` is basis coefficient `k` of channel `c`
    ///   (R, G, B);
    /// * LRGB: planes `0..terms` are the luminance coefficients, planes
    ///   `terms + c` the per-texel colour (R, G, B, 0..1).
    ///
    /// Basis term `k` is the `k`-th function of [`Basis::weights`]: HP's
    /// order `lu², lv², lu·lv, lu, lv, 1` for PTM (a relight layout's
    /// `1, x, y, x², x·y, y²` planes are reordered to it), RTIViewer's HSH
    /// order ([`hsh_weights`](crate::hsh_weights)) for HSH. Each value is
    /// the stored byte with the file's scale and bias applied, in the
    /// photographs' 0..1 units (a `.ptm` coefficient `(byte − bias)·scale`
    /// is divided by 255), so that [`Self::evaluate`] is
    /// `clamp(Σ_k weights[k] · value[k])` per channel (LRGB: the luminance
    /// sum times the colour).
    ///
    /// Errors: [`RtiError::TooLarge`] if the result cannot be allocated.
    pub fn coefficient_planes(&self) -> Result<Vec<f32>> {
        let mut out: Vec<f32> = Vec::new();
        out.try_reserve_exact(self.data.len())
            .map_err(|_| RtiError::TooLarge {
                file: "<memory>".into(),
                message: format!(
                    "cannot allocate {} coefficient values (out of memory)",
                    self.data.len()
                ),
            })?;
        let np = self.nplanes;
        out.extend(
            self.data
                .iter()
                .enumerate()
                .map(|(i, &b)| b as f32 * self.mul[i % np] + self.add[i % np]),
        );
        Ok(out)
    }

    /// The stored 8-bit planes and their dequantisation, for callers that
    /// keep the bytes (as a GPU texture does): `(bytes, mul, add)` with
    /// `bytes` laid out as [`Self::coefficient_planes`] and plane `p`'s
    /// value `bytes[t · plane_count + p] as f32 · mul[p] + add[p]`.
    pub fn quantised_planes(&self) -> (&[u8], &[f32], &[f32]) {
        (&self.data, &self.mul, &self.add)
    }

    /// Dequantised value of plane `p` (this type's plane order, see the
    /// `data` field) at texel index `t` (row-major, top row first).
    pub(crate) fn plane_value(&self, t: usize, p: usize) -> f32 {
        self.data[t * self.nplanes + p] as f32 * self.mul[p] + self.add[p]
    }

    /// The texture evaluated under `light` without clamping to 0..1 (the
    /// basis's own values: what refitting to another basis should see).
    /// A light below the surface gives zeros.
    pub(crate) fn render_unclamped(&self, light: [f32; 3]) -> image::Rgb32FImage {
        let mut img = image::Rgb32FImage::new(self.width, self.height);
        let Some(weights) = self.light_weights(light) else {
            return img;
        };
        let nb = self.basis.len();
        let mut v = [0f32; MAX_PLANES];
        for (t, px) in img.pixels_mut().enumerate() {
            self.texel_values(t, &mut v);
            let dot = |off: usize| -> f32 { (0..nb).map(|k| weights[k] * v[off + k]).sum() };
            px.0 = match self.color {
                ColorModel::Rgb => [dot(0), dot(nb), dot(2 * nb)],
                ColorModel::Lrgb => {
                    let l = dot(0);
                    [l * v[nb], l * v[nb + 1], l * v[nb + 2]]
                }
            };
        }
        img
    }

    /// Width in texels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in texels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The light basis.
    pub fn basis(&self) -> Basis {
        self.basis
    }

    /// The colour model.
    pub fn color_model(&self) -> ColorModel {
        self.color
    }

    /// The capture's light directions listed by a relight `info.json`
    /// (`lights`), converted to this crate's frame (unchanged: relight's
    /// `(x, y, z)` is `(lu, lv, lw)`); empty for `.ptm` files.
    pub fn listed_lights(&self) -> &[[f32; 3]] {
        &self.lights
    }

    /// Colour of texel `(x, y)` under `light`.
    ///
    /// `x`, `y`: texel indices, `y = 0` the top row; out-of-range indices are
    /// clamped to the nearest edge texel. `light`: texture-space direction
    /// towards the light (see the type's docs; `lw < 0` gives black).
    /// Returns RGB clamped to 0..=1.
    pub fn evaluate(&self, x: u32, y: u32, light: [f32; 3]) -> [f32; 3] {
        let Some(w) = self.light_weights(light) else {
            return [0.0; 3];
        };
        let x = x.min(self.width - 1) as usize;
        let y = y.min(self.height - 1) as usize;
        let mut v = [0f32; MAX_PLANES];
        self.texel_values(y * self.width as usize + x, &mut v);
        self.shade(&v, &w)
    }

    /// Bilinearly filtered colour at continuous texture coordinates.
    ///
    /// `s`, `t`: in 0..=1 across the image, `s = 0` the left edge, **`t = 0`
    /// the top edge** (`t = 1 − v`); texel `(x, y)`'s centre is at
    /// `((x + ½)/width, (y + ½)/height)`; coordinates beyond the outer texel
    /// centres clamp to the edge. The dequantised coefficients are
    /// interpolated and then evaluated (as a GPU viewer sampling coefficient
    /// textures does). `light`: as for [`Self::evaluate`].
    pub fn sample(&self, s: f32, t: f32, light: [f32; 3]) -> [f32; 3] {
        let Some(w) = self.light_weights(light) else {
            return [0.0; 3];
        };
        let s = if s.is_finite() { s } else { 0.0 };
        let t = if t.is_finite() { t } else { 0.0 };
        let fx = (s * self.width as f32 - 0.5).clamp(0.0, (self.width - 1) as f32);
        let fy = (t * self.height as f32 - 0.5).clamp(0.0, (self.height - 1) as f32);
        let (x0, y0) = (fx.floor() as usize, fy.floor() as usize);
        let x1 = (x0 + 1).min(self.width as usize - 1);
        let y1 = (y0 + 1).min(self.height as usize - 1);
        let (ax, ay) = (fx - x0 as f32, fy - y0 as f32);
        let wd = self.width as usize;
        let mut acc = [0f32; MAX_PLANES];
        let mut tmp = [0f32; MAX_PLANES];
        for (ti, k) in [
            (y0 * wd + x0, (1.0 - ax) * (1.0 - ay)),
            (y0 * wd + x1, ax * (1.0 - ay)),
            (y1 * wd + x0, (1.0 - ax) * ay),
            (y1 * wd + x1, ax * ay),
        ] {
            if k == 0.0 {
                continue;
            }
            self.texel_values(ti, &mut tmp);
            for p in 0..self.nplanes {
                acc[p] += k * tmp[p];
            }
        }
        self.shade(&acc, &w)
    }

    /// The whole texture relit by `light`, top row first, 8-bit
    /// (`round(255·value)` of [`Self::evaluate`]).
    pub fn relight_image(&self, light: [f32; 3]) -> RgbImage {
        let (w, h) = (self.width, self.height);
        let mut img = RgbImage::new(w, h);
        let Some(weights) = self.light_weights(light) else {
            return img;
        };
        let mut v = [0f32; MAX_PLANES];
        for (t, px) in img.pixels_mut().enumerate() {
            self.texel_values(t, &mut v);
            let c = self.shade(&v, &weights);
            px.0 = c.map(|x| (x * 255.0).round() as u8);
        }
        img
    }

    /// Normalises the light and returns the basis weights, or `None` for a
    /// light below the surface, zero or non-finite.
    fn light_weights(&self, light: [f32; 3]) -> Option<[f32; HSH_TERMS]> {
        let n = (light[0] * light[0] + light[1] * light[1] + light[2] * light[2]).sqrt();
        if !n.is_finite() || n == 0.0 || light[2] < 0.0 {
            return None;
        }
        Some(self.basis.weights(light.map(|c| c / n)))
    }

    fn texel_values(&self, t: usize, out: &mut [f32; MAX_PLANES]) {
        let raw = &self.data[t * self.nplanes..(t + 1) * self.nplanes];
        for p in 0..self.nplanes {
            out[p] = raw[p] as f32 * self.mul[p] + self.add[p];
        }
    }

    fn shade(&self, v: &[f32; MAX_PLANES], w: &[f32; HSH_TERMS]) -> [f32; 3] {
        let nb = self.basis.len();
        let dot = |off: usize| -> f32 { (0..nb).map(|k| w[k] * v[off + k]).sum() };
        let c = match self.color {
            ColorModel::Rgb => [dot(0), dot(nb), dot(2 * nb)],
            ColorModel::Lrgb => {
                let l = dot(0);
                [l * v[nb], l * v[nb + 1], l * v[nb + 2]]
            }
        };
        c.map(|x| if x.is_nan() { 0.0 } else { x.clamp(0.0, 1.0) })
    }
}

/// For plane `p` of a relight layout (file order: `plane_{p/3}.jpg`,
/// channel `p % 3`), its index in [`RelightableTexture`]'s plane order.
/// relight's PTM basis order is `1, x, y, x², x·y, y²` (HP's `i` for
/// relight's `j`: 5, 3, 4, 0, 2, 1).
pub(crate) fn relight_plane_index(basis: Basis, color: ColorModel, p: usize) -> usize {
    let nb = basis.len();
    let basis_index = |j: usize| match basis {
        Basis::Ptm => [5usize, 3, 4, 0, 2, 1][j],
        _ => j,
    };
    match color {
        ColorModel::Rgb => (p % 3) * nb + basis_index(p / 3),
        ColorModel::Lrgb => {
            if p < 3 {
                nb + p
            } else {
                basis_index(p - 3)
            }
        }
    }
}

/// The fields of a relight `info.json` this crate uses.
struct RelightInfo {
    width: u32,
    height: u32,
    basis: Basis,
    color: ColorModel,
    nplanes: usize,
    scale: Vec<f32>,
    bias: Vec<f32>,
    lights: Vec<[f32; 3]>,
}

impl RelightInfo {
    fn parse(text: &[u8], file: &Path) -> Result<Self> {
        let jerr = |message: String| RtiError::Json {
            file: file.to_path_buf(),
            message,
        };
        let v: serde_json::Value =
            serde_json::from_slice(text).map_err(|e| jerr(format!("invalid JSON: {e}")))?;
        let dim = |k: &str| -> Result<u32> {
            match v.get(k).and_then(|x| x.as_u64()) {
                Some(d) if (1..=65_535).contains(&d) => Ok(d as u32),
                Some(d) => Err(jerr(format!("\"{k}\" is {d}, must be 1..=65535"))),
                None => Err(jerr(format!("missing or non-integer \"{k}\""))),
            }
        };
        let width = dim("width")?;
        let height = dim("height")?;
        if width as u64 * height as u64 > 1 << 28 {
            return Err(jerr(format!("{width}×{height} is too large")));
        }
        let string = |k: &str| -> Result<&str> {
            v.get(k)
                .and_then(|x| x.as_str())
                .ok_or_else(|| jerr(format!("missing or non-string \"{k}\"")))
        };
        let unknown = |what: &str, s: &str| RtiError::UnknownFormat {
            file: file.to_path_buf(),
            format: format!("{what} {s:?}"),
        };
        let basis = match string("type")? {
            "ptm" => Basis::Ptm,
            "hsh" => Basis::Hsh,
            s @ ("sh" | "h" | "rbf" | "bilinear" | "bln" | "dmd") => {
                return Err(RtiError::Unsupported {
                    file: file.to_path_buf(),
                    what: format!("type {s:?}"),
                })
            }
            s => return Err(unknown("type", s)),
        };
        let color = match string("colorspace")? {
            "rgb" => ColorModel::Rgb,
            "lrgb" => ColorModel::Lrgb,
            s @ ("mrgb" | "mycc" | "ycc") => {
                return Err(RtiError::Unsupported {
                    file: file.to_path_buf(),
                    what: format!("colorspace {s:?}"),
                })
            }
            s => return Err(unknown("colorspace", s)),
        };
        if let Some(f) = v.get("format") {
            if f.as_str() != Some("jpg") {
                return Err(RtiError::Unsupported {
                    file: file.to_path_buf(),
                    what: format!("plane format {f}"),
                });
            }
        }
        let nb = basis.len();
        let expected = match color {
            ColorModel::Rgb => 3 * nb,
            ColorModel::Lrgb => 3 + nb,
        };
        let nplanes = match v.get("nplanes").and_then(|x| x.as_u64()) {
            Some(n) => n as usize,
            None => return Err(jerr("missing or non-integer \"nplanes\"".into())),
        };
        if nplanes != expected {
            return Err(RtiError::Unsupported {
                file: file.to_path_buf(),
                what: format!(
                    "nplanes {nplanes} for {basis:?} {color:?} (supported: {expected}, the full basis)"
                ),
            });
        }
        let material = v
            .get("materials")
            .and_then(|m| m.get(0))
            .ok_or_else(|| jerr("missing \"materials\"[0]".into()))?;
        let floats = |k: &str| -> Result<Vec<f32>> {
            let arr = material
                .get(k)
                .and_then(|x| x.as_array())
                .ok_or_else(|| jerr(format!("missing \"materials\"[0].{k}")))?;
            if arr.len() != nplanes {
                return Err(jerr(format!(
                    "\"materials\"[0].{k} has {} values, nplanes is {nplanes}",
                    arr.len()
                )));
            }
            arr.iter()
                .map(|x| match x.as_f64() {
                    Some(f) if f.is_finite() => Ok(f as f32),
                    _ => Err(jerr(format!("\"materials\"[0].{k} holds {x}"))),
                })
                .collect()
        };
        let scale = floats("scale")?;
        let bias = floats("bias")?;
        let mut lights = Vec::new();
        if let Some(arr) = v.get("lights").and_then(|x| x.as_array()) {
            let vals: Vec<f32> = arr
                .iter()
                .filter_map(|x| x.as_f64())
                .map(|f| f as f32)
                .collect();
            if vals.len() == arr.len() && vals.len() % 3 == 0 {
                lights = vals.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
            } else {
                return Err(jerr("\"lights\" is not a list of number triples".into()));
            }
        }
        Ok(RelightInfo {
            width,
            height,
            basis,
            color,
            nplanes,
            scale,
            bias,
            lights,
        })
    }
}
