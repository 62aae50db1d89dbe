//! Writing JPEG-compressed PTMs (`PTM_FORMAT_JPEG_RGB`,
//! `PTM_FORMAT_JPEG_LRGB`) by the rules of HP's format document (see the
//! [`crate::Ptm`] module docs for the layout the reader implements).
//!
//! What is written: the compression parameter (the JPEG quality), every
//! plane coded on its own (transform 0, motion vector 0 0, reference −1,
//! reconstruction order = plane order), each plane a baseline grayscale JPEG
//! of the image's size with its rows bottom-up like the uncompressed
//! variants. With [`PtmJpegOptions::max_error`] set, every texel whose
//! decoded byte differs from the true one by more than that is corrected by
//! a side-information record (a 4-byte big-endian texel offset in the
//! JPEG's own row order, then the exact byte), so the file reads back
//! within that error everywhere.

use std::path::Path;

use image::codecs::jpeg::JpegEncoder;
use image::ExtendedColorType;

use crate::error::{Result, RtiError};
use crate::ptm::{Ptm, PtmColor, PtmFormat};
use crate::untrusted::Limits;

/// How [`Ptm::to_jpeg_bytes`] compresses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PtmJpegOptions {
    /// JPEG quality, 1..=100 (written as the compression parameter).
    pub quality: u8,
    /// Largest error allowed in any coefficient or colour byte; texels the
    /// JPEG misses by more are stored exactly as side information. `None`:
    /// no side information (the JPEG error alone).
    pub max_error: Option<u8>,
}

impl Default for PtmJpegOptions {
    /// Quality 90, no side information.
    fn default() -> Self {
        PtmJpegOptions {
            quality: 90,
            max_error: None,
        }
    }
}

impl Ptm {
    /// The bytes of this PTM as `PTM_FORMAT_JPEG_RGB` or
    /// `PTM_FORMAT_JPEG_LRGB` (after [`Ptm::color`]). Reading them back
    /// gives the same size, scale and bias, and coefficient and colour bytes
    /// within the JPEG error (within `max_error` when it is set).
    ///
    /// Fails (file `"<memory>"`) for a quality outside 1..=100, buffers
    /// that do not match the size, or a non-finite scale.
    pub fn to_jpeg_bytes(&self, opts: &PtmJpegOptions) -> Result<Vec<u8>> {
        if !(1..=100).contains(&opts.quality) {
            return Err(RtiError::BadHeader {
                file: "<memory>".into(),
                what: format!("JPEG quality {} (must be 1..=100)", opts.quality),
            });
        }
        // The uncompressed writer checks the buffers and scale; its header
        // lines (up to the bias line) are this file's too.
        let plain = self.to_bytes()?;
        let (w, h) = (self.width as usize, self.height as usize);
        let format = match self.color {
            PtmColor::Rgb => PtmFormat::JpegRgb,
            PtmColor::Lrgb => PtmFormat::JpegLrgb,
        };
        let np = match self.color {
            PtmColor::Rgb => 18,
            PtmColor::Lrgb => 9,
        };
        let mut streams = Vec::with_capacity(np);
        let mut sides = Vec::with_capacity(np);
        let mut plane = vec![0u8; w * h];
        for p in 0..np {
            // Plane p, bottom row first.
            for r in 0..h {
                let y = h - 1 - r;
                for x in 0..w {
                    let t = y * w + x;
                    plane[r * w + x] = match (self.color, p) {
                        (PtmColor::Rgb, p) => self.coefficients[t * 18 + p],
                        (PtmColor::Lrgb, p) if p < 6 => self.coefficients[t * 6 + p],
                        (PtmColor::Lrgb, p) => self.rgb[t * 3 + p - 6],
                    };
                }
            }
            let mut jpeg = Vec::new();
            JpegEncoder::new_with_quality(&mut jpeg, opts.quality)
                .encode(&plane, w as u32, h as u32, ExtendedColorType::L8)
                .map_err(|e| RtiError::Image {
                    file: "<memory>".into(),
                    what: format!("plane {p}"),
                    message: format!("JPEG encoding failed: {e}"),
                })?;
            let mut side = Vec::new();
            if let Some(tol) = opts.max_error {
                let back = crate::ptm::decode_gray_jpeg(
                    &jpeg,
                    w,
                    h,
                    Path::new("<memory>"),
                    p,
                    &Limits::with_max_pixels((w * h) as u64),
                )?;
                for (i, (&want, &got)) in plane.iter().zip(&back).enumerate() {
                    if want.abs_diff(got) > tol {
                        side.extend_from_slice(&(i as u32).to_be_bytes());
                        side.push(want);
                    }
                }
            }
            streams.push(jpeg);
            sides.push(side);
        }
        let line = |f: &dyn Fn(usize) -> String| -> String {
            (0..np).map(f).collect::<Vec<_>>().join(" ")
        };
        // `plain` starts "PTM_1.2\n<format>\n<w>\n<h>\n<scale>\n<bias>\n".
        let header_end = plain
            .iter()
            .enumerate()
            .filter(|(_, &b)| b == b'\n')
            .nth(5)
            .map(|(i, _)| i + 1)
            .unwrap_or(0);
        let header = String::from_utf8_lossy(&plain[..header_end]).replacen(
            self.format_name_uncompressed(),
            format.name(),
            1,
        );
        let mut out = header.into_bytes();
        out.extend_from_slice(
            format!(
                "{}\n{}\n{}\n{}\n{}\n{}\n{}\n{}\n",
                opts.quality,
                line(&|_| "0".into()),
                line(&|_| "0".into()),
                line(&|_| "0".into()),
                line(&|p| p.to_string()),
                line(&|_| "-1".into()),
                line(&|p| streams[p].len().to_string()),
                line(&|p| sides[p].len().to_string()),
            )
            .as_bytes(),
        );
        for (s, side) in streams.iter().zip(&sides) {
            out.extend_from_slice(s);
            out.extend_from_slice(side);
        }
        Ok(out)
    }

    /// Writes [`Self::to_jpeg_bytes`] to `path` (created or overwritten).
    pub fn write_jpeg(&self, path: impl AsRef<Path>, opts: &PtmJpegOptions) -> Result<()> {
        let path = path.as_ref();
        let bytes = self.to_jpeg_bytes(opts).map_err(|e| match e {
            RtiError::BadHeader { what, .. } => RtiError::BadHeader {
                file: path.to_path_buf(),
                what,
            },
            e => e,
        })?;
        std::fs::write(path, bytes).map_err(|e| RtiError::Io {
            file: path.to_path_buf(),
            source: e,
        })
    }

    fn format_name_uncompressed(&self) -> &'static str {
        match self.color {
            PtmColor::Rgb => PtmFormat::Rgb.name(),
            PtmColor::Lrgb => PtmFormat::Lrgb.name(),
        }
    }
}
