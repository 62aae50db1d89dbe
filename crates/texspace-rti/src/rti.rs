//! RTIViewer's hemispherical-harmonics files (`.rti`, `#HSH1.2`), as
//! RTIBuilder's HSH fitter writes them.
//!
//! Layout:
//!
//! * A text header, one item per line: the magic line `#HSH1.2`, any number
//!   of further comment lines starting with `#`, the RTI type (`3`, HSH: the
//!   only one read), `width height bands` (bands: 3, R G B), `terms
//!   basis_type element_size` (terms 4, 9 or 16: orders 2, 3, 4; element
//!   size 1: one byte per coefficient; the basis type is kept as read and
//!   not otherwise used). The binary part starts after the newline ending
//!   the last header line.
//! * `terms` little-endian `f32` scales, then `terms` biases.
//! * `width · height · bands · terms` bytes: for each pixel (rows from the
//!   top, left to right), for each band R, G, B, its `terms` coefficients.
//!   Coefficient `k` is `byte / 255 · scale[k] + bias[k]`.
//! * Evaluated with [`crate::hsh_weights`] (see there for what was checked
//!   about the basis), the result in 0..1 units of the photographs.
//!
//! * The light frame is the crate's (`lu` right, `lv` up the image, `lw`
//!   out of the surface), as for relight's HSH layout, whose basis it shares.
//!
//! Not verified on a real file: no RTIBuilder-written `.rti` is available
//! to this project (see `shared/data/SOURCES.md`), so the layout above —
//! in particular the top-first row order and the light frame — follows the
//! format's published description and relight's HSH handling; a real file
//! that looks upside down or mirrored would show this to be wrong.
//!
//! Other RTI types (1 PTM-in-RTI, 2 spherical harmonics, …), other band
//! counts and element sizes are refused ([`RtiError::Unsupported`]);
//! declared sizes are checked against the limits and against the bytes
//! present before anything is allocated.

use std::path::{Path, PathBuf};

use crate::basis::Basis;
use crate::error::{Result, RtiError};
use crate::untrusted::{describe_found, read_bounded, try_zeroed, Limits};

/// The magic first line of an HSH `.rti` file.
pub const RTI_MAGIC: &str = "#HSH1.2";

/// The basis type RTIBuilder's HSH fitter writes (and [`fit_hsh`] uses).
///
/// [`fit_hsh`]: crate::fit_hsh
pub const RTI_HSH_BASIS_TYPE: u32 = 2;

/// The content of an HSH `.rti` file.
#[derive(Debug, Clone, PartialEq)]
pub struct Rti {
    /// Width in pixels (> 0).
    pub width: u32,
    /// Height in pixels (> 0).
    pub height: u32,
    /// HSH order: 2, 3 or 4 (`order²` terms).
    pub order: u32,
    /// The header's basis-type field, kept as read.
    pub basis_type: u32,
    /// Per-term scale (`order²` values).
    pub scale: Vec<f32>,
    /// Per-term bias (`order²` values).
    pub bias: Vec<f32>,
    /// `width · height · 3 · order²` bytes, top row first, then band R, G,
    /// B, then term.
    pub coefficients: Vec<u8>,
    /// Header comment lines after the magic one, without their `#`, kept so
    /// rewriting a file keeps them.
    pub comments: Vec<String>,
}

impl Rti {
    /// Number of terms, `order²`.
    pub fn terms(&self) -> usize {
        (self.order * self.order) as usize
    }

    /// The HSH basis of [`Self::order`].
    pub fn basis(&self) -> Basis {
        Basis::hsh(self.order).unwrap_or(Basis::Hsh)
    }

    /// Coefficient `k` of band `band` (0 R, 1 G, 2 B) at pixel `(x, y)`
    /// (`y = 0` the top row): `byte / 255 · scale[k] + bias[k]`.
    ///
    /// Panics if an index is out of range.
    pub fn coefficient(&self, x: u32, y: u32, band: usize, k: usize) -> f32 {
        assert!(x < self.width && y < self.height && band < 3 && k < self.terms());
        let nt = self.terms();
        let t = y as usize * self.width as usize + x as usize;
        let raw = self.coefficients[(t * 3 + band) * nt + k];
        raw as f32 / 255.0 * self.scale[k] + self.bias[k]
    }

    /// Reads an `.rti` file within [`Limits::from_env`]. Errors name it.
    pub fn read(path: impl AsRef<Path>) -> Result<Rti> {
        let path = path.as_ref();
        Rti::read_with(path, &Limits::from_env_for(path)?)
    }

    /// [`Rti::read`] within `limits`.
    pub fn read_with(path: impl AsRef<Path>, limits: &Limits) -> Result<Rti> {
        let path = path.as_ref();
        let bytes = read_bounded(path, limits)?;
        Rti::from_bytes_with(&bytes, path, limits)
    }

    /// Parses the bytes of an `.rti` file within `limits`. `name`: what
    /// errors call it. Never panics on malformed input.
    pub fn from_bytes_with(bytes: &[u8], name: impl AsRef<Path>, limits: &Limits) -> Result<Rti> {
        let file = name.as_ref().to_path_buf();
        let bad = |what: String| RtiError::BadHeader {
            file: file.clone(),
            what,
        };
        let unsupported = |what: String| RtiError::Unsupported {
            file: file.clone(),
            what,
        };
        let mut pos = 0usize;
        // One header line (without its newline); header lines are text of
        // at most 4 KiB.
        let mut next_line = |what: &str| -> Result<&[u8]> {
            let rest = &bytes[pos..];
            let end = rest.iter().take(4096).position(|&b| b == b'\n');
            match end {
                Some(e) => {
                    pos += e + 1;
                    let line = &rest[..e];
                    Ok(line.strip_suffix(b"\r").unwrap_or(line))
                }
                None if rest.len() >= 4096 => Err(RtiError::BadHeader {
                    file: file.clone(),
                    what: format!("{what}: no line end within 4096 bytes"),
                }),
                None => Err(RtiError::Truncated {
                    file: file.clone(),
                    what: format!("header ({what})"),
                    needed: rest.len() as u64 + 1,
                    available: rest.len() as u64,
                }),
            }
        };
        let magic = next_line("magic line")?;
        let trimmed = {
            let mut m = magic;
            while let [rest @ .., b' ' | b'\t'] = m {
                m = rest;
            }
            m
        };
        if trimmed != RTI_MAGIC.as_bytes() {
            return Err(RtiError::BadMagic {
                file: file.clone(),
                expected: RTI_MAGIC,
                found: describe_found(&magic[..magic.len().min(32)]),
            });
        }
        let mut comments = Vec::new();
        let mut numbers: Vec<u64> = Vec::new();
        let fields = [
            "RTI type",
            "width",
            "height",
            "bands",
            "terms",
            "basis type",
            "element size",
        ];
        let mut lines = 0;
        while numbers.len() < fields.len() {
            lines += 1;
            if lines > 1000 {
                return Err(bad("more than 1000 header lines".into()));
            }
            let what = fields[numbers.len()];
            let line = next_line(what)?;
            let text = std::str::from_utf8(line)
                .map_err(|_| bad(format!("{what}: not text: {}", describe_found(line))))?;
            if let Some(c) = text.strip_prefix('#') {
                if numbers.is_empty() {
                    comments.push(c.to_string());
                    continue;
                }
                return Err(bad(format!(
                    "a comment line within the numeric header (at {what})"
                )));
            }
            for tok in text.split_ascii_whitespace() {
                let what = fields
                    .get(numbers.len())
                    .copied()
                    .unwrap_or("end of header");
                if numbers.len() == fields.len() {
                    return Err(bad(format!("unexpected {tok:?} after the element size")));
                }
                let v = tok.parse::<u64>().map_err(|_| {
                    bad(format!(
                        "{what}: {} is not a non-negative integer",
                        describe_found(tok.as_bytes())
                    ))
                })?;
                numbers.push(v);
            }
        }
        let [rti_type, w, h, bands, terms, basis_type, element] = numbers[..] else {
            return Err(bad("incomplete header".into()));
        };
        if rti_type != 3 {
            let name = match rti_type {
                1 => " (PTM)",
                2 => " (spherical harmonics)",
                4 => " (adaptive basis)",
                9 => " (image-based)",
                _ => "",
            };
            return Err(unsupported(format!(
                "RTI type {rti_type}{name}: only type 3 (hemispherical harmonics) is read"
            )));
        }
        if !(1..=65_535).contains(&w) || !(1..=65_535).contains(&h) {
            return Err(bad(format!(
                "size {w}×{h}: width and height must be 1..=65535"
            )));
        }
        if bands != 3 {
            return Err(unsupported(format!(
                "{bands} bands: only 3 (R, G, B) are read"
            )));
        }
        let order = match terms {
            4 => 2,
            9 => 3,
            16 => 4,
            _ => {
                return Err(unsupported(format!(
                    "{terms} terms: only 4, 9 and 16 (HSH orders 2, 3, 4) are read"
                )))
            }
        };
        if element != 1 {
            return Err(unsupported(format!(
                "element size {element}: only 1 (one byte per coefficient) is read"
            )));
        }
        let basis_type = u32::try_from(basis_type)
            .map_err(|_| bad(format!("basis type {basis_type} is too large")))?;
        limits.check_pixels(&file, "the image", w, h)?;
        let nt = terms as usize;
        let floats_len = 8 * nt;
        let n = (w * h) as usize * 3 * nt;
        let available = (bytes.len() - pos) as u64;
        if available < (floats_len + n) as u64 {
            return Err(RtiError::Truncated {
                file: file.clone(),
                what: if available < floats_len as u64 {
                    "scale and bias".into()
                } else {
                    "coefficients".into()
                },
                needed: (floats_len + n) as u64,
                available,
            });
        }
        let floats: Vec<f32> = bytes[pos..pos + floats_len]
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect();
        if let Some(i) = floats.iter().position(|f| !f.is_finite()) {
            let (which, k) = if i < nt {
                ("scale", i)
            } else {
                ("bias", i - nt)
            };
            return Err(bad(format!("{which} {k} is not finite ({})", floats[i])));
        }
        pos += floats_len;
        let mut coefficients = try_zeroed(0, &file, "the coefficients")?;
        coefficients
            .try_reserve_exact(n)
            .map_err(|_| RtiError::TooLarge {
                file: file.clone(),
                message: format!("cannot allocate {n} bytes for the coefficients (out of memory)"),
            })?;
        coefficients.extend_from_slice(&bytes[pos..pos + n]);
        Ok(Rti {
            width: w as u32,
            height: h as u32,
            order,
            basis_type,
            scale: floats[..nt].to_vec(),
            bias: floats[nt..].to_vec(),
            coefficients,
            comments,
        })
    }

    /// Checks the buffers against the size and order; errors name `file`.
    pub(crate) fn check(&self, file: &Path) -> Result<()> {
        let bad = |what: String| RtiError::BadHeader {
            file: file.to_path_buf(),
            what,
        };
        if !(2..=4).contains(&self.order) {
            return Err(bad(format!("order {} (supported: 2, 3, 4)", self.order)));
        }
        let nt = self.terms();
        let n = self.width as usize * self.height as usize;
        if n == 0 || self.width > 65_535 || self.height > 65_535 {
            return Err(bad(format!("size {}×{}", self.width, self.height)));
        }
        if self.scale.len() != nt || self.bias.len() != nt || self.coefficients.len() != n * 3 * nt
        {
            return Err(bad(format!(
                "buffers do not match {}×{} order {}: {} scales, {} biases, {} coefficient bytes (want {nt}, {nt}, {})",
                self.width,
                self.height,
                self.order,
                self.scale.len(),
                self.bias.len(),
                self.coefficients.len(),
                n * 3 * nt
            )));
        }
        if self.scale.iter().chain(&self.bias).any(|f| !f.is_finite()) {
            return Err(bad("non-finite scale or bias".into()));
        }
        if self.comments.iter().any(|c| c.contains(['\n', '\r'])) {
            return Err(bad("a comment holds a line break".into()));
        }
        Ok(())
    }

    /// The bytes of the file: reading them back gives this `Rti` exactly.
    /// Fails (file `"<memory>"`) when the buffers do not match the size and
    /// order, a scale or bias is not finite, or a comment holds a newline.
    pub fn to_bytes(&self) -> Result<Vec<u8>> {
        self.check(&PathBuf::from("<memory>"))?;
        let mut out = format!("{RTI_MAGIC}\n").into_bytes();
        for c in &self.comments {
            out.extend_from_slice(format!("#{c}\n").as_bytes());
        }
        out.extend_from_slice(
            format!(
                "3\n{} {} 3\n{} {} 1\n",
                self.width,
                self.height,
                self.terms(),
                self.basis_type
            )
            .as_bytes(),
        );
        out.reserve(8 * self.terms() + self.coefficients.len());
        for f in self.scale.iter().chain(&self.bias) {
            out.extend_from_slice(&f.to_le_bytes());
        }
        out.extend_from_slice(&self.coefficients);
        Ok(out)
    }

    /// Writes [`Self::to_bytes`] to `path` (created or overwritten).
    pub fn write(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        let bytes = self.to_bytes().map_err(|e| match e {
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
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> Rti {
        Rti {
            width: 2,
            height: 1,
            order: 2,
            basis_type: 2,
            scale: vec![1.0, 2.0, 0.5, -0.25],
            bias: vec![0.0, -1.0, 0.125, 3.0],
            coefficients: (0..24).map(|i| (i * 10) as u8).collect(),
            comments: vec![" made by a test".into()],
        }
    }

    #[test]
    fn header_and_values() {
        let r = small();
        let b = r.to_bytes().unwrap();
        assert!(b.starts_with(b"#HSH1.2\n# made by a test\n3\n2 1 3\n4 2 1\n"));
        let back = Rti::from_bytes_with(&b, "x.rti", &Limits::default()).unwrap();
        assert_eq!(back, r);
        // Pixel 1, band G (1), term 1: byte (1·3 + 1)·4 + 1 = 17 → 170.
        assert_eq!(back.coefficient(1, 0, 1, 1), 170.0 / 255.0 * 2.0 - 1.0);
    }

    #[test]
    fn refusals_are_clear() {
        let lim = Limits::default();
        let mut b = small().to_bytes().unwrap();
        let e = Rti::from_bytes_with(&b[..b.len() - 1], "t.rti", &lim).unwrap_err();
        assert!(e.to_string().contains("truncated coefficients"), "{e}");
        let s = String::from_utf8_lossy(&b).replace("\n3\n2 1 3", "\n2\n2 1 3");
        let e = Rti::from_bytes_with(s.as_bytes(), "t.rti", &lim).unwrap_err();
        assert!(
            e.to_string().contains("RTI type 2 (spherical harmonics)"),
            "{e}"
        );
        let i = b.windows(6).position(|w| w == b"4 2 1\n").unwrap();
        b[i + 4] = b'2';
        let e = Rti::from_bytes_with(&b, "t.rti", &lim).unwrap_err();
        assert!(e.to_string().contains("element size 2"), "{e}");
        let e = Rti::from_bytes_with(b"PTM_1.2\n", "t.rti", &lim).unwrap_err();
        assert!(matches!(e, RtiError::BadMagic { .. }), "{e}");
        let big = b"#HSH1.2\n3\n60000 60000 3\n9 2 1\n";
        let e = Rti::from_bytes_with(big, "t.rti", &lim).unwrap_err();
        assert!(matches!(e, RtiError::TooLarge { .. }), "{e}");
        let e = Rti::from_bytes_with(big, "t.rti", &Limits::with_max_pixels(1 << 40)).unwrap_err();
        assert!(matches!(e, RtiError::Truncated { .. }), "{e}");
    }
}
