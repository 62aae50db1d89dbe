//! `.lp` light-position files and the photographs they name.

use std::path::{Component, Path, PathBuf};

use image::Rgb32FImage;

use crate::error::{Result, RtiError};
use crate::untrusted::{
    decode_checked, describe_found, image_dimensions, read_bounded, read_reference,
    resolve_reference, Limits,
};

/// Largest image count a `.lp` may declare.
const MAX_LP_COUNT: usize = 1_000_000;

/// One entry of a `.lp` light-position file.
#[derive(Debug, Clone, PartialEq)]
pub struct LpEntry {
    /// The photograph: the `.lp` file's directory joined with
    /// [`LpEntry::name`].
    pub image: PathBuf,
    /// The photograph's path relative to the `.lp` file's directory, as it
    /// is looked up (`/`-separated).
    pub name: String,
    /// The light direction, normalised to unit length.
    pub light: [f32; 3],
    /// Set when the listed path was not taken as written: an absolute path
    /// (of another machine, as RTIBuilder writes them) resolved by its file
    /// name inside the `.lp`'s folder. A sentence for the user.
    pub note: Option<String>,
}

/// Whether `s` is an absolute path on Unix or Windows (`/x`, `\x`, `C:\x`,
/// `C:/x`, `\\server\x`).
fn is_absolute_anywhere(s: &str) -> bool {
    let b = s.as_bytes();
    s.starts_with('/')
        || s.starts_with('\\')
        || (b.len() >= 2 && b[0].is_ascii_alphabetic() && b[1] == b':')
}

/// `v / |v|` computed without overflow or underflow (the largest component
/// is divided out first), or `None` for a zero vector.
pub(crate) fn normalise_safely(v: [f32; 3]) -> Option<[f32; 3]> {
    let m = v.iter().fold(0f32, |m, c| m.max(c.abs()));
    if !(m > 0.0 && m.is_finite()) {
        return None;
    }
    let s = v.map(|c| (c as f64) / (m as f64));
    let n = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
    Some(s.map(|c| (c / n) as f32))
}

/// Reads a `.lp` file within [`Limits::from_env`]: see [`read_lp_with`].
///
/// `path`: the `.lp` file. Errors name it and the 1-based line.
pub fn read_lp(path: impl AsRef<Path>) -> Result<Vec<LpEntry>> {
    let path = path.as_ref();
    read_lp_with(path, &Limits::from_env_for(path)?)
}

/// Reads a `.lp` file: a first line with the count `N`, then `N` lines
/// `image_path lx ly lz` (the path may contain spaces: the last three fields
/// are the direction). Blank lines after the entries are ignored.
///
/// Photographs are files in the `.lp` file's folder or below it: a relative
/// path is taken relative to that folder (a `\` counts as a separator, as
/// in the files Windows tools write), and one climbing out of it (`..`) is
/// refused. An absolute path (`/home/x/img_001.jpg`, `C:\captures\img_001.jpg`:
/// RTIBuilder writes those of the machine it ran on) is resolved by its file
/// name inside the folder, and the entry's [`LpEntry::note`] says so.
/// Nothing is opened here; [`read_photographs`] checks the files.
///
/// `path`: the `.lp` file, at most 64 MiB (and `limits.max_file_bytes`).
pub fn read_lp_with(path: impl AsRef<Path>, limits: &Limits) -> Result<Vec<LpEntry>> {
    let path = path.as_ref();
    let lp_limits = Limits {
        max_file_bytes: limits.max_file_bytes.min(64 << 20),
        ..*limits
    };
    let bytes = read_bounded(path, &lp_limits)?;
    let text = String::from_utf8_lossy(&bytes);
    let base = path.parent().unwrap_or(Path::new(""));
    let bad = |line: usize, message: String| RtiError::LpLine {
        file: path.to_path_buf(),
        line,
        message,
    };
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim()));
    let (ln, first) = lines
        .by_ref()
        .find(|(_, l)| !l.is_empty())
        .ok_or_else(|| bad(1, "empty file (expected the image count)".into()))?;
    let count: usize = first.parse().map_err(|_| {
        let raw = &bytes[..bytes.len().min(64)];
        let shown =
            if first.len() <= 64 && first.chars().all(|c| !c.is_control() && c != '\u{fffd}') {
                format!("{first:?}")
            } else {
                describe_found(raw)
            };
        bad(ln, format!("{shown} is not an image count"))
    })?;
    if count > MAX_LP_COUNT {
        return Err(bad(
            ln,
            format!("image count {count} is implausible (at most {MAX_LP_COUNT})"),
        ));
    }
    let mut out = Vec::with_capacity(count.min(4096));
    let mut last = ln;
    for (ln, line) in lines.by_ref() {
        last = ln;
        if out.len() == count {
            if line.is_empty() {
                continue;
            }
            return Err(bad(ln, format!("more entries than the count {count}")));
        }
        if line.is_empty() {
            return Err(bad(ln, "blank line where an entry was expected".into()));
        }
        let mut parts = line.rsplitn(4, char::is_whitespace);
        let mut nums = [0f32; 3];
        for k in (0..3).rev() {
            let tok = parts
                .next()
                .ok_or_else(|| bad(ln, "expected `image_path lx ly lz`".into()))?;
            nums[k] = match tok.parse::<f32>() {
                Ok(v) if v.is_finite() => v,
                _ => {
                    return Err(bad(
                        ln,
                        format!("{} is not a finite number", describe_found(tok.as_bytes())),
                    ))
                }
            };
        }
        let listed = parts.next().map(str::trim).unwrap_or("");
        if listed.is_empty() {
            return Err(bad(ln, "missing image path".into()));
        }
        let light = normalise_safely(nums)
            .ok_or_else(|| bad(ln, "zero light direction (0, 0, 0)".into()))?;
        let (name, note) = if is_absolute_anywhere(listed) {
            let file = listed.rsplit(['/', '\\']).next().unwrap_or("");
            if file.is_empty() || file == "." || file == ".." {
                return Err(bad(ln, format!("{listed:?} names no file")));
            }
            let note = format!(
                "{}: line {ln}: {listed:?} is an absolute path (from the machine that wrote the file?): read as {file:?} in the .lp's folder",
                path.display()
            );
            (file.to_string(), Some(note))
        } else {
            let rel = listed.replace('\\', "/");
            // Lexically: a `..` may not climb above the folder.
            let mut depth = 0i64;
            for c in Path::new(&rel).components() {
                match c {
                    Component::ParentDir => depth -= 1,
                    Component::Normal(_) => depth += 1,
                    _ => {}
                }
                if depth < 0 {
                    return Err(RtiError::Refused {
                        file: path.to_path_buf(),
                        message: format!("line {ln}: photograph {listed:?} resolves outside the .lp's folder: refused"),
                    });
                }
            }
            (rel, None)
        };
        out.push(LpEntry {
            image: base.join(&name),
            name,
            light,
            note,
        });
    }
    if out.len() < count {
        return Err(bad(
            last + 1,
            format!("file ends after {} of {count} entries", out.len()),
        ));
    }
    Ok(out)
}

/// The size `(width, height)` of an entry's photograph, from its header,
/// after the checks of [`read_photographs`] on the file.
///
/// `lp`: the `.lp` file the entry came from.
pub fn photograph_dimensions(lp: &Path, entry: &LpEntry, limits: &Limits) -> Result<(u32, u32)> {
    let (bytes, format) = photograph_bytes(lp, entry, limits)?;
    image_dimensions(&bytes, format).map_err(|message| RtiError::Image {
        file: entry.image.clone(),
        what: "photograph".into(),
        message,
    })
}

fn photograph_bytes(
    lp: &Path,
    entry: &LpEntry,
    limits: &Limits,
) -> Result<(Vec<u8>, image::ImageFormat)> {
    let canon = resolve_reference(lp, &entry.name, limits)?;
    let bytes = read_reference(&canon, &entry.image, limits)?;
    let format = image::guess_format(&bytes)
        .ok()
        .or_else(|| image::ImageFormat::from_path(&entry.image).ok())
        .ok_or_else(|| RtiError::Image {
            file: entry.image.clone(),
            what: "photograph".into(),
            message: format!(
                "not an image this build reads (PNG, JPEG): starts with {}",
                describe_found(&bytes[..bytes.len().min(16)])
            ),
        })?;
    Ok((bytes, format))
}

/// Reads the photographs of a `.lp` set as RGB `f32` (0..=1), in entry
/// order.
///
/// Each must be a regular file inside the `.lp`'s folder (after following
/// links; checked before opening), in a format this build decodes (PNG,
/// JPEG), and of the same size as the first; the set together holds at most
/// `limits.max_pixels` pixels (checked on the first photograph's header,
/// before decoding anything).
///
/// `lp`: the `.lp` file the entries came from ([`read_lp_with`]).
pub fn read_photographs(
    lp: &Path,
    entries: &[LpEntry],
    limits: &Limits,
) -> Result<Vec<Rgb32FImage>> {
    let mut out: Vec<Rgb32FImage> = Vec::new();
    let mut size = None;
    for (j, e) in entries.iter().enumerate() {
        let (bytes, format) = photograph_bytes(lp, e, limits)?;
        let img_err = |message: String| RtiError::Image {
            file: e.image.clone(),
            what: "photograph".into(),
            message,
        };
        let (w, h) = image_dimensions(&bytes, format).map_err(img_err)?;
        match size {
            None => {
                limits.check_pixels(&e.image, "the photograph", w as u64, h as u64)?;
                let total = (w as u64 * h as u64).saturating_mul(entries.len() as u64);
                if total > limits.max_pixels {
                    return Err(RtiError::TooLarge {
                        file: lp.to_path_buf(),
                        message: format!(
                            "{} photographs of {w}×{h} hold {total} pixels together, more than the limit of {} (raise it with TEXSPACE_MAX_PIXELS)",
                            entries.len(),
                            limits.max_pixels
                        ),
                    });
                }
                out.try_reserve_exact(entries.len())
                    .map_err(|_| RtiError::TooLarge {
                        file: lp.to_path_buf(),
                        message: "cannot allocate the photograph list (out of memory)".into(),
                    })?;
                size = Some((w, h));
            }
            Some((w0, h0)) if (w, h) != (w0, h0) => {
                return Err(img_err(format!(
                    "photograph {j} is {w}×{h}, photograph 0 is {w0}×{h0}"
                )));
            }
            Some(_) => {}
        }
        let img = decode_checked(&bytes, format, &e.image, "photograph", limits)?;
        drop(bytes);
        out.push(img.to_rgb32f());
    }
    Ok(out)
}
