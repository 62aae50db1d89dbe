//! HP polynomial texture map files (`.ptm`, version 1.2).
//!
//! Format facts, after the HP Labs document "Polynomial Texture Map (.ptm)
//! File Format" (Malzbender, Gelb, Wolters; HPL-2001-104, version 1.2,
//! 11/2001), cross-checked against the real file
//! `shared/data/ptm/hp-tablet/tablet1.ptm` and public readers:
//!
//! * ASCII header, fields separated by white space (the document asks for
//!   newlines between sections; width and height may share a line or not):
//!   `PTM_1.2`, the format string, width, height, six scale floats, six bias
//!   integers. The binary payload starts right after the newline that ends
//!   the last header field (an optional space may precede that newline).
//! * Coefficient reconstruction: `a_i = (raw_i − bias_i) · scale_i`, raw in
//!   0..=255; `a_i` is then in units of 8-bit intensity (0..255), so the
//!   polynomial `a0·lu² + a1·lv² + a2·lu·lv + a3·lu + a4·lv + a5` is a
//!   0..255 intensity: for `PTM_FORMAT_RGB` directly the channel value, for
//!   `PTM_FORMAT_LRGB` a luminance factor `L/255` multiplying the stored
//!   8-bit colour.
//! * **Row order: the file stores rows bottom-up** (its first row is the
//!   bottom of the image: `(u, v)` has its origin at the lower-left corner,
//!   `v` pointing up). Everything this crate exposes is top row first; the
//!   light's `lv` component keeps pointing towards the top of the image.
//! * `PTM_FORMAT_RGB`: three blocks, red, green, blue, each `width·height`
//!   texels of six coefficient bytes (`a0..a5`).
//! * `PTM_FORMAT_LRGB`: one block of `width·height × 6` luminance
//!   coefficient bytes, then one block of `width·height × 3` RGB bytes (in
//!   version 1.2 the colour is a separate block, not interleaved).
//! * `PTM_FORMAT_JPEG_RGB` (18 planes) and `PTM_FORMAT_JPEG_LRGB` (9
//!   planes): after the bias line come the compression parameter (the JPEG
//!   quality), then one value per plane for each of: transforms, motion
//!   vector x, motion vector y, order, reference plane, compressed size,
//!   side-information size. The payload is, for plane `i = 0, 1, …` in plane
//!   order, its grayscale JPEG stream (`compressed size[i]` bytes) followed by
//!   its side information (`side-information size[i]` bytes). Plane `i` is
//!   coefficient `i` for LRGB planes 0..=5 and the colour channels R, G, B for
//!   planes 6..=8; for RGB it is channel `i / 6`, coefficient `i % 6`.
//!   The JPEG rows are bottom-up like the uncompressed blocks.
//! * Planes are reconstructed in increasing `order[i]`. A plane whose
//!   reference plane `r ≥ 0` was predicted from plane `r` (already
//!   reconstructed): `value = (stored + ref' − 128) mod 256`, with
//!   `ref' = 255 − ref` when bit 0 of the plane's transform is set (plane
//!   inversion) and `ref' = ref` otherwise. Bit 1 of the transform is motion
//!   compensation (the reference shifted by the plane's motion vector).
//!   Side information is a list of 5-byte records — a 4-byte big-endian texel
//!   offset into the plane (row-major in the JPEG's own row order) and the
//!   exact byte for that texel — applied after prediction.
//!
//! Deviations / things to know, document vs real file:
//!
//! * The document states the file is little-endian; the only multi-byte
//!   binary integers in these variants (the side-information offsets) are
//!   read most-significant byte first by every public reader; this reader
//!   does the same. `tablet1.ptm` has no side information, so this is
//!   untested on real data.
//! * `tablet1.ptm` writes the scale line with six decimals (`2.000000`) and
//!   puts width and height on separate lines; the writer here puts them on
//!   separate lines too and writes the shortest decimal that reads back to
//!   the same `f32`.
//! * `tablet1.ptm` uses inversion and prediction (transforms `0 1 0 0 0 1 0 0
//!   0`, reference planes `-1 5 -1 -1 -1 0 7 -1 7`), all-zero motion vectors
//!   and no side information. Motion compensation with a non-zero vector is
//!   refused ([`RtiError::Unsupported`]): its sign convention is not pinned
//!   down by any file available here.
//! * Only `PTM_1.2` is read. `PTM_FORMAT_LUM`, the LUT formats and the
//!   JPEG-LS formats are refused as unsupported.

use std::path::{Path, PathBuf};

use crate::error::{Result, RtiError};
use crate::untrusted::{decode_checked, describe_found, read_bounded, try_zeroed, Limits};

/// The colour model of a PTM: one polynomial per channel, or one luminance
/// polynomial times a per-texel colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PtmColor {
    /// `PTM_FORMAT_RGB` / `PTM_FORMAT_JPEG_RGB`: a polynomial per channel.
    Rgb,
    /// `PTM_FORMAT_LRGB` / `PTM_FORMAT_JPEG_LRGB`: luminance polynomial × RGB.
    Lrgb,
}

/// The on-disk variant of a `.ptm` file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PtmFormat {
    /// `PTM_FORMAT_RGB` (uncompressed).
    Rgb,
    /// `PTM_FORMAT_LRGB` (uncompressed).
    Lrgb,
    /// `PTM_FORMAT_JPEG_RGB` (18 JPEG planes).
    JpegRgb,
    /// `PTM_FORMAT_JPEG_LRGB` (9 JPEG planes).
    JpegLrgb,
}

impl PtmFormat {
    /// The format string as it appears on the file's second line.
    pub fn name(self) -> &'static str {
        match self {
            PtmFormat::Rgb => "PTM_FORMAT_RGB",
            PtmFormat::Lrgb => "PTM_FORMAT_LRGB",
            PtmFormat::JpegRgb => "PTM_FORMAT_JPEG_RGB",
            PtmFormat::JpegLrgb => "PTM_FORMAT_JPEG_LRGB",
        }
    }

    /// The colour model this variant stores.
    pub fn color(self) -> PtmColor {
        match self {
            PtmFormat::Rgb | PtmFormat::JpegRgb => PtmColor::Rgb,
            PtmFormat::Lrgb | PtmFormat::JpegLrgb => PtmColor::Lrgb,
        }
    }

    fn plane_count(self) -> usize {
        match self.color() {
            PtmColor::Rgb => 18,
            PtmColor::Lrgb => 9,
        }
    }
}

/// The compression parameters of a JPEG-compressed `.ptm` header, kept as
/// read (one entry per plane, plane order as described in the module docs).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PtmJpegHeader {
    /// The compression parameter (JPEG quality the encoder used).
    pub quality: i32,
    /// Per plane: bit 0 plane inversion, bit 1 motion compensation.
    pub transforms: Vec<i32>,
    /// Per plane motion vector, x component.
    pub motion_x: Vec<i32>,
    /// Per plane motion vector, y component.
    pub motion_y: Vec<i32>,
    /// Per plane: its rank in the reconstruction order (a permutation).
    pub order: Vec<i32>,
    /// Per plane: the plane it is predicted from, or −1.
    pub reference_planes: Vec<i32>,
    /// Per plane: bytes of its JPEG stream.
    pub compressed_sizes: Vec<u64>,
    /// Per plane: bytes of its side information.
    pub side_info_sizes: Vec<u64>,
}

/// A polynomial texture map as 8-bit coefficients plus per-coefficient scale
/// and bias — the content of a `.ptm` file.
///
/// Images are stored **top row first** (the file's bottom-up rows are
/// flipped on reading and writing).
#[derive(Debug, Clone, PartialEq)]
pub struct Ptm {
    /// Width in texels (> 0).
    pub width: u32,
    /// Height in texels (> 0).
    pub height: u32,
    /// RGB (a polynomial per channel) or LRGB (luminance × colour).
    pub color: PtmColor,
    /// Per-coefficient scale: `a_i = (raw_i − bias_i) · scale_i`.
    pub scale: [f32; 6],
    /// Per-coefficient bias (an integer, as in the file).
    pub bias: [i32; 6],
    /// Raw coefficient bytes, top row first, texel-major: LRGB has 6 bytes per
    /// texel (`a0..a5`), RGB 18 (red `a0..a5`, green `a0..a5`, blue `a0..a5`).
    pub coefficients: Vec<u8>,
    /// LRGB only: 3 colour bytes per texel, top row first. Empty for RGB.
    pub rgb: Vec<u8>,
    /// The variant the data was read from; for a PTM built in memory, the
    /// uncompressed variant of `color`.
    pub format: PtmFormat,
    /// For a JPEG variant, its compression header as read.
    pub jpeg: Option<PtmJpegHeader>,
}

/// Largest accepted width or height (JPEG's own limit).
const MAX_SIDE: u64 = 65_535;

impl Ptm {
    /// Number of raw coefficient bytes per texel: 6 (LRGB) or 18 (RGB).
    pub fn coefficients_per_texel(&self) -> usize {
        match self.color {
            PtmColor::Rgb => 18,
            PtmColor::Lrgb => 6,
        }
    }

    /// Reconstructed coefficient `a_i = (raw_i − bias_i)·scale_i` (0..255
    /// intensity units) of texel `(x, y)` (y = 0 the top row) for `channel`
    /// (0, 1, 2 for RGB; ignored, use 0, for LRGB), coefficient `i` in 0..6.
    ///
    /// Panics if `x`, `y`, `channel` or `i` is out of range.
    pub fn coefficient(&self, x: u32, y: u32, channel: usize, i: usize) -> f32 {
        assert!(x < self.width && y < self.height && i < 6);
        let ch = match self.color {
            PtmColor::Rgb => {
                assert!(channel < 3);
                channel
            }
            PtmColor::Lrgb => 0,
        };
        let t = (y as usize) * (self.width as usize) + x as usize;
        let raw = self.coefficients[t * self.coefficients_per_texel() + ch * 6 + i];
        (raw as f32 - self.bias[i] as f32) * self.scale[i]
    }

    /// Reads a `.ptm` file (any of the four supported variants) within
    /// [`Limits::from_env`].
    ///
    /// `path`: the file. Errors name it.
    pub fn read(path: impl AsRef<Path>) -> Result<Ptm> {
        let path = path.as_ref();
        Ptm::read_with(path, &Limits::from_env_for(path)?)
    }

    /// [`Ptm::read`] within `limits`: the file is at most
    /// `limits.max_file_bytes`, the image at most `limits.max_pixels`.
    pub fn read_with(path: impl AsRef<Path>, limits: &Limits) -> Result<Ptm> {
        let path = path.as_ref();
        let bytes = read_bounded(path, limits)?;
        Ptm::from_bytes_with(&bytes, path, limits)
    }

    /// Parses the bytes of a `.ptm` file within [`Limits::from_env`].
    ///
    /// `bytes`: the whole file. `name`: what errors call it (a path, or e.g.
    /// `"<memory>"`). Never panics on malformed input.
    pub fn from_bytes(bytes: &[u8], name: impl AsRef<Path>) -> Result<Ptm> {
        let name = name.as_ref();
        Ptm::from_bytes_with(bytes, name, &Limits::from_env_for(name)?)
    }

    /// [`Ptm::from_bytes`] within `limits`. The declared size is checked
    /// against `limits.max_pixels` and against the bytes present before
    /// anything is allocated; JPEG planes are decoded one at a time with the
    /// decoder's limits set to the declared size, so reading takes the
    /// result's memory plus one plane.
    pub fn from_bytes_with(bytes: &[u8], name: impl AsRef<Path>, limits: &Limits) -> Result<Ptm> {
        let file = name.as_ref().to_path_buf();
        let mut h = Header {
            bytes,
            pos: 0,
            file: &file,
        };
        let magic_bytes = h.token_bytes("version string")?;
        let magic = String::from_utf8_lossy(magic_bytes).into_owned();
        if magic != "PTM_1.2" {
            if magic.starts_with("PTM_1.") {
                return Err(RtiError::Unsupported {
                    file: file.clone(),
                    what: format!(
                        "version {} (only PTM_1.2 is read)",
                        describe_found(magic_bytes)
                    ),
                });
            }
            let text = magic_bytes.iter().all(|b| b.is_ascii_graphic());
            return Err(RtiError::BadMagic {
                file: file.clone(),
                expected: "PTM_1.2",
                found: describe_found(if text {
                    magic_bytes
                } else {
                    &bytes[..bytes.len().min(64)]
                }),
            });
        }
        let fmt_bytes = h.token_bytes("format string")?;
        let fmt_name = String::from_utf8_lossy(fmt_bytes).into_owned();
        let format = match fmt_name.as_str() {
            "PTM_FORMAT_RGB" => PtmFormat::Rgb,
            "PTM_FORMAT_LRGB" => PtmFormat::Lrgb,
            "PTM_FORMAT_JPEG_RGB" => PtmFormat::JpegRgb,
            "PTM_FORMAT_JPEG_LRGB" => PtmFormat::JpegLrgb,
            "PTM_FORMAT_LUM"
            | "PTM_FORMAT_PTM_LUT"
            | "PTM_FORMAT_PTM_C_LUT"
            | "PTM_FORMAT_JPEGLS_RGB"
            | "PTM_FORMAT_JPEGLS_LRGB" => {
                return Err(RtiError::Unsupported {
                    file,
                    what: format!("format {fmt_name}"),
                })
            }
            _ => {
                return Err(RtiError::UnknownFormat {
                    file: file.clone(),
                    format: describe_found(fmt_bytes),
                })
            }
        };
        let width = h.uint("width")?;
        let height = h.uint("height")?;
        if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE {
            return Err(RtiError::BadHeader {
                file,
                what: format!("image size {width}×{height} (each side must be 1..={MAX_SIDE})"),
            });
        }
        limits.check_pixels(&file, "the image", width, height)?;
        let mut scale = [0f32; 6];
        for (i, s) in scale.iter_mut().enumerate() {
            *s = h.float(&format!("scale {i}"))?;
        }
        let mut bias = [0i32; 6];
        for (i, b) in bias.iter_mut().enumerate() {
            *b = h.int(&format!("bias {i}"))?;
        }
        let (w, hgt) = (width as usize, height as usize);
        let n = w * hgt;
        match format {
            PtmFormat::Rgb | PtmFormat::Lrgb => {
                h.end_of_header()?;
                let data = &bytes[h.pos..];
                let color = format.color();
                let (coeff_len, rgb_len) = match color {
                    PtmColor::Rgb => (n * 18, 0),
                    PtmColor::Lrgb => (n * 6, n * 3),
                };
                if data.len() < coeff_len + rgb_len {
                    let what = if data.len() < coeff_len {
                        "coefficient block"
                    } else {
                        "RGB block"
                    };
                    return Err(RtiError::Truncated {
                        file,
                        what: what.into(),
                        needed: (coeff_len + rgb_len) as u64,
                        available: data.len() as u64,
                    });
                }
                let mut coefficients = try_zeroed(coeff_len, &file, "the coefficients")?;
                let mut rgb = try_zeroed(rgb_len, &file, "the colours")?;
                match color {
                    PtmColor::Rgb => {
                        for ch in 0..3 {
                            let block = &data[ch * n * 6..(ch + 1) * n * 6];
                            for (r, row) in block.chunks_exact(w * 6).enumerate() {
                                let y = hgt - 1 - r;
                                for (x, c) in row.chunks_exact(6).enumerate() {
                                    let o = (y * w + x) * 18 + ch * 6;
                                    coefficients[o..o + 6].copy_from_slice(c);
                                }
                            }
                        }
                    }
                    PtmColor::Lrgb => {
                        flip_rows(&data[..coeff_len], &mut coefficients, w * 6, hgt);
                        flip_rows(&data[coeff_len..coeff_len + rgb_len], &mut rgb, w * 3, hgt);
                    }
                }
                Ok(Ptm {
                    width: width as u32,
                    height: height as u32,
                    color,
                    scale,
                    bias,
                    coefficients,
                    rgb,
                    format,
                    jpeg: None,
                })
            }
            PtmFormat::JpegRgb | PtmFormat::JpegLrgb => {
                let np = format.plane_count();
                let quality = h.int("compression parameter")?;
                let transforms = h.ints("transforms", np)?;
                let motion_x = h.ints("motion vector x", np)?;
                let motion_y = h.ints("motion vector y", np)?;
                let order = h.ints("order", np)?;
                let reference_planes = h.ints("reference planes", np)?;
                let compressed_sizes = h.uints("compressed sizes", np)?;
                let side_info_sizes = h.uints("side information sizes", np)?;
                h.end_of_header()?;
                let header = PtmJpegHeader {
                    quality,
                    transforms,
                    motion_x,
                    motion_y,
                    order,
                    reference_planes,
                    compressed_sizes,
                    side_info_sizes,
                };
                let color = format.color();
                let mut coefficients = try_zeroed(
                    n * if color == PtmColor::Rgb { 18 } else { 6 },
                    &file,
                    "the coefficients",
                )?;
                let mut rgb = try_zeroed(
                    if color == PtmColor::Lrgb { n * 3 } else { 0 },
                    &file,
                    "the colours",
                )?;
                decode_jpeg_planes(
                    &bytes[h.pos..],
                    &header,
                    (w, hgt),
                    &mut coefficients,
                    &mut rgb,
                    &file,
                    limits,
                )?;
                Ok(Ptm {
                    width: width as u32,
                    height: height as u32,
                    color,
                    scale,
                    bias,
                    coefficients,
                    rgb,
                    format,
                    jpeg: Some(header),
                })
            }
        }
    }

    /// Writes the PTM uncompressed: `PTM_FORMAT_RGB` or `PTM_FORMAT_LRGB`
    /// after [`Ptm::color`] (whatever [`Ptm::format`] says). Reading the file
    /// back gives the same coefficients, colours, scale and bias exactly.
    ///
    /// `path`: the file to create or overwrite.
    pub fn write(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        let bytes = self.to_bytes().map_err(|e| with_file(e, path))?;
        std::fs::write(path, bytes).map_err(|e| RtiError::Io {
            file: path.to_path_buf(),
            source: e,
        })
    }

    /// The bytes [`Ptm::write`] writes. Fails (with file `"<memory>"`) if
    /// the buffers' lengths do not match the size and colour model, or a
    /// scale is not finite.
    pub fn to_bytes(&self) -> Result<Vec<u8>> {
        let file = PathBuf::from("<memory>");
        let (w, h) = (self.width as usize, self.height as usize);
        let n = w * h;
        let per = self.coefficients_per_texel();
        let rgb_len = if self.color == PtmColor::Lrgb {
            n * 3
        } else {
            0
        };
        if n == 0 || self.coefficients.len() != n * per || self.rgb.len() != rgb_len {
            return Err(RtiError::BadHeader {
                file,
                what: format!(
                    "buffers do not match {}×{} {:?}: {} coefficient bytes (want {}), {} rgb bytes (want {})",
                    w,
                    h,
                    self.color,
                    self.coefficients.len(),
                    n * per,
                    self.rgb.len(),
                    rgb_len
                ),
            });
        }
        if self.scale.iter().any(|s| !s.is_finite()) {
            return Err(RtiError::BadHeader {
                file,
                what: "non-finite scale".into(),
            });
        }
        let fmt = match self.color {
            PtmColor::Rgb => PtmFormat::Rgb,
            PtmColor::Lrgb => PtmFormat::Lrgb,
        };
        let scale: Vec<String> = self.scale.iter().map(|s| format!("{s}")).collect();
        let bias: Vec<String> = self.bias.iter().map(|b| b.to_string()).collect();
        let mut out = format!(
            "PTM_1.2\n{}\n{}\n{}\n{}\n{}\n",
            fmt.name(),
            w,
            h,
            scale.join(" "),
            bias.join(" ")
        )
        .into_bytes();
        out.reserve(n * per + rgb_len);
        match self.color {
            PtmColor::Rgb => {
                for ch in 0..3 {
                    for y in (0..h).rev() {
                        for x in 0..w {
                            let o = (y * w + x) * 18 + ch * 6;
                            out.extend_from_slice(&self.coefficients[o..o + 6]);
                        }
                    }
                }
            }
            PtmColor::Lrgb => {
                for y in (0..h).rev() {
                    out.extend_from_slice(&self.coefficients[y * w * 6..(y + 1) * w * 6]);
                }
                for y in (0..h).rev() {
                    out.extend_from_slice(&self.rgb[y * w * 3..(y + 1) * w * 3]);
                }
            }
        }
        Ok(out)
    }
}

fn with_file(e: RtiError, path: &Path) -> RtiError {
    match e {
        RtiError::BadHeader { what, .. } => RtiError::BadHeader {
            file: path.to_path_buf(),
            what,
        },
        other => other,
    }
}

/// Copies `rows` rows of `row_len` bytes from `src` to `dst` in reverse order.
fn flip_rows(src: &[u8], dst: &mut [u8], row_len: usize, rows: usize) {
    for r in 0..rows {
        let y = rows - 1 - r;
        dst[y * row_len..(y + 1) * row_len].copy_from_slice(&src[r * row_len..(r + 1) * row_len]);
    }
}

/// A cursor over the ASCII header.
struct Header<'a> {
    bytes: &'a [u8],
    pos: usize,
    file: &'a PathBuf,
}

impl<'a> Header<'a> {
    fn bad(&self, what: String) -> RtiError {
        RtiError::BadHeader {
            file: self.file.clone(),
            what,
        }
    }

    /// Next white-space separated token (at most 64 bytes).
    fn token(&mut self, what: &str) -> Result<String> {
        Ok(String::from_utf8_lossy(self.token_bytes(what)?).into_owned())
    }

    /// The bytes of the next token (at most 64).
    fn token_bytes(&mut self, what: &str) -> Result<&'a [u8]> {
        while self.pos < self.bytes.len() && self.bytes[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        let start = self.pos;
        while self.pos < self.bytes.len()
            && !self.bytes[self.pos].is_ascii_whitespace()
            && self.pos - start < 64
        {
            self.pos += 1;
        }
        if start == self.pos {
            return Err(self.bad(format!("missing {what} (file ends in the header)")));
        }
        let bytes: &'a [u8] = self.bytes;
        Ok(&bytes[start..self.pos])
    }

    fn float(&mut self, what: &str) -> Result<f32> {
        let t = self.token(what)?;
        match t.parse::<f32>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(self.bad(format!(
                "{what}: {} is not a finite number",
                describe_found(t.as_bytes())
            ))),
        }
    }

    fn int(&mut self, what: &str) -> Result<i32> {
        let t = self.token(what)?;
        if let Ok(v) = t.parse::<i32>() {
            return Ok(v);
        }
        // Tolerate integral values written as floats ("160.0").
        match t.parse::<f64>() {
            Ok(v) if v.fract() == 0.0 && v.abs() <= i32::MAX as f64 => Ok(v as i32),
            _ => Err(self.bad(format!(
                "{what}: {} is not an integer",
                describe_found(t.as_bytes())
            ))),
        }
    }

    fn uint(&mut self, what: &str) -> Result<u64> {
        let t = self.token(what)?;
        t.parse::<u64>().map_err(|_| {
            self.bad(format!(
                "{what}: {} is not a non-negative integer",
                describe_found(t.as_bytes())
            ))
        })
    }

    fn ints(&mut self, what: &str, n: usize) -> Result<Vec<i32>> {
        (0..n).map(|i| self.int(&format!("{what}[{i}]"))).collect()
    }

    fn uints(&mut self, what: &str, n: usize) -> Result<Vec<u64>> {
        (0..n).map(|i| self.uint(&format!("{what}[{i}]"))).collect()
    }

    /// Skips optional spaces (and a CR) and the newline ending the header.
    fn end_of_header(&mut self) -> Result<()> {
        while self.pos < self.bytes.len() && matches!(self.bytes[self.pos], b' ' | b'\t' | b'\r') {
            self.pos += 1;
        }
        if self.pos < self.bytes.len() && self.bytes[self.pos] == b'\n' {
            self.pos += 1;
            Ok(())
        } else if self.pos >= self.bytes.len() {
            Err(RtiError::Truncated {
                file: self.file.clone(),
                what: "header (no data after it)".into(),
                needed: 1,
                available: 0,
            })
        } else {
            Err(self.bad("expected a newline after the last header field".into()))
        }
    }
}

/// Decodes, predicts and corrects the JPEG planes of a compressed PTM,
/// one at a time, straight into the (top-row-first) output buffers; a
/// reference plane is read back from them, so memory beyond the result is
/// one plane and its stream.
fn decode_jpeg_planes(
    data: &[u8],
    hd: &PtmJpegHeader,
    (w, h): (usize, usize),
    coefficients: &mut [u8],
    rgb: &mut [u8],
    file: &Path,
    limits: &Limits,
) -> Result<()> {
    let np = hd.transforms.len();
    let bad = |what: String| RtiError::BadHeader {
        file: file.to_path_buf(),
        what,
    };
    // Validate the order (a permutation) and the references.
    let mut rank_to_plane = vec![usize::MAX; np];
    for (p, &o) in hd.order.iter().enumerate() {
        if o < 0 || o as usize >= np || rank_to_plane[o as usize] != usize::MAX {
            return Err(bad(format!(
                "order {:?} is not a permutation of 0..{np}",
                hd.order
            )));
        }
        rank_to_plane[o as usize] = p;
    }
    for p in 0..np {
        let r = hd.reference_planes[p];
        if r < -1 || r >= np as i32 || r == p as i32 {
            return Err(bad(format!("reference plane of plane {p} is {r}")));
        }
        if r >= 0 && hd.order[r as usize] >= hd.order[p] {
            return Err(bad(format!(
                "plane {p} is predicted from plane {r}, which comes later in the order"
            )));
        }
        let t = hd.transforms[p];
        if !(0..=3).contains(&t) {
            return Err(bad(format!("transform {t} of plane {p} (known: 0..=3)")));
        }
        if r >= 0 && t & 2 != 0 && (hd.motion_x[p] != 0 || hd.motion_y[p] != 0) {
            return Err(RtiError::Unsupported {
                file: file.to_path_buf(),
                what: format!(
                    "motion compensation with vector ({}, {}) on plane {p}",
                    hd.motion_x[p], hd.motion_y[p]
                ),
            });
        }
        if hd.side_info_sizes[p] % 5 != 0 {
            return Err(bad(format!(
                "side information of plane {p} is {} bytes, not a multiple of 5",
                hd.side_info_sizes[p]
            )));
        }
    }
    // Check the payload is long enough before decoding anything.
    let total: u64 = hd
        .compressed_sizes
        .iter()
        .zip(&hd.side_info_sizes)
        .try_fold(0u64, |acc, (a, b)| acc.checked_add(*a)?.checked_add(*b))
        .ok_or_else(|| bad("plane sizes overflow".into()))?;
    let mut starts = Vec::with_capacity(np);
    let mut pos = 0u64;
    for p in 0..np {
        let need = hd.compressed_sizes[p] + hd.side_info_sizes[p];
        if pos + need > data.len() as u64 {
            return Err(RtiError::Truncated {
                file: file.to_path_buf(),
                what: format!("plane {p}"),
                needed: need,
                available: (data.len() as u64).saturating_sub(pos),
            });
        }
        starts.push(pos as usize);
        pos += need;
    }
    debug_assert_eq!(pos, total);
    // Where texel `i` of plane `p` (file order: bottom row first) goes.
    let slot = |p: usize| -> (bool, usize, usize) {
        // (into rgb?, bytes per texel, offset in texel)
        if np == 18 {
            (false, 18, p)
        } else if p < 6 {
            (false, 6, p)
        } else {
            (true, 3, p - 6)
        }
    };
    let dst_index = |i: usize, stride: usize, off: usize| -> usize {
        let (r, x) = (i / w, i % w);
        ((h - 1 - r) * w + x) * stride + off
    };
    // Reconstruct in order.
    for &p in &rank_to_plane {
        let (s0, len) = (starts[p], hd.compressed_sizes[p] as usize);
        let side = &data[s0 + len..s0 + len + hd.side_info_sizes[p] as usize];
        let mut plane = decode_gray_jpeg(&data[s0..s0 + len], w, h, file, p, limits)?;
        let r = hd.reference_planes[p];
        if r >= 0 {
            let (in_rgb, stride, off) = slot(r as usize);
            let src: &[u8] = if in_rgb { rgb } else { coefficients };
            let invert = hd.transforms[p] & 1 != 0;
            for (i, v) in plane.iter_mut().enumerate() {
                let rv = src[dst_index(i, stride, off)];
                let rv = if invert { 255 - rv } else { rv };
                *v = v.wrapping_add(rv).wrapping_sub(128);
            }
        }
        for rec in side.chunks_exact(5) {
            let off = u32::from_be_bytes([rec[0], rec[1], rec[2], rec[3]]) as usize;
            if off >= plane.len() {
                return Err(bad(format!(
                    "side information of plane {p} addresses texel {off} of {}",
                    plane.len()
                )));
            }
            plane[off] = rec[4];
        }
        let (in_rgb, stride, off) = slot(p);
        let dst: &mut [u8] = if in_rgb { rgb } else { coefficients };
        for (i, &v) in plane.iter().enumerate() {
            dst[dst_index(i, stride, off)] = v;
        }
    }
    Ok(())
}

/// Decodes one grayscale JPEG stream of the expected size (checked on its
/// header, against `limits` and against the stream's length first).
pub(crate) fn decode_gray_jpeg(
    stream: &[u8],
    w: usize,
    h: usize,
    file: &Path,
    plane: usize,
    limits: &Limits,
) -> Result<Vec<u8>> {
    let what = format!("plane {plane}");
    let err = |message: String| RtiError::Image {
        file: file.to_path_buf(),
        what: what.clone(),
        message,
    };
    let (dw, dh) =
        crate::untrusted::image_dimensions(stream, image::ImageFormat::Jpeg).map_err(err)?;
    if dw as usize != w || dh as usize != h {
        return Err(err(format!("is {dw}×{dh}, header says {w}×{h}")));
    }
    let img = decode_checked(stream, image::ImageFormat::Jpeg, file, &what, limits)?;
    match img {
        image::DynamicImage::ImageLuma8(g) => Ok(g.into_raw()),
        other => Err(err(format!(
            "is {:?}, expected 8-bit grayscale",
            other.color()
        ))),
    }
}
