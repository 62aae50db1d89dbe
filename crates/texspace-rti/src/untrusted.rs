//! Reading files from elsewhere: size limits, the files a file names, and
//! guarded image decoding.
//!
//! The rules (README, "Relightable files you did not make"):
//!
//! * Every image this crate decodes or allocates from a declared size (a
//!   `.ptm`'s planes, a relight plane, a photograph) has at most
//!   [`Limits::max_pixels`] pixels, checked **before** anything is allocated;
//!   every file it reads is at most [`Limits::max_file_bytes`] bytes. Both
//!   can be raised (see [`Limits::from_env`]).
//! * A JPEG stream of `n` bytes cannot hold more than 512·n pixels (every
//!   8×8 block of a baseline or progressive JPEG costs at least one bit), so
//!   a declared size larger than `1024·n` is refused as a decompression bomb
//!   before decoding; JPEGs are decoded with the decoder's own dimension and
//!   allocation limits set to the size the header promises.
//! * A file named by another file (the planes of an `info.json`, the
//!   photographs of a `.lp`) must resolve (after following symbolic links)
//!   inside the folder of the file that names it, and be a regular file:
//!   checked on its metadata before it is opened, so a FIFO cannot block.
//! * Allocation failure is an error ([`RtiError::TooLarge`]), never an abort.

use std::fs::File;
use std::io::{Cursor, Read};
use std::path::{Component, Path, PathBuf};

use crate::error::{Result, RtiError};

/// Default [`Limits::max_pixels`]: 2²⁶ = 67 108 864 (8192 × 8192).
pub const DEFAULT_MAX_PIXELS: u64 = 1 << 26;

/// Pixels a JPEG stream may declare per byte it holds (twice the most a
/// real stream can reach: one bit per 8×8 block).
const JPEG_PIXELS_PER_BYTE: u64 = 1024;

/// What reading a file may cost.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Largest image read or allocated, in pixels (texels): the size of a
    /// `.ptm`, of a relight layout, of one photograph, and of all the
    /// photographs of a `.lp` set together (they are held at once).
    pub max_pixels: u64,
    /// Largest file read, in bytes (a `.ptm`, an `info.json`, a plane, a
    /// photograph, a `.lp`).
    pub max_file_bytes: u64,
}

impl Default for Limits {
    /// [`DEFAULT_MAX_PIXELS`], and files up to 32 bytes per pixel of that
    /// (2 GiB: more than any uncompressed RGB PTM of that size).
    fn default() -> Self {
        Limits::with_max_pixels(DEFAULT_MAX_PIXELS)
    }
}

impl Limits {
    /// Limits for images up to `max_pixels`, files up to 32 bytes a pixel
    /// (plus 1 MiB for headers).
    pub fn with_max_pixels(max_pixels: u64) -> Limits {
        Limits {
            max_pixels,
            max_file_bytes: max_pixels.saturating_mul(32).saturating_add(1 << 20),
        }
    }

    /// The defaults, with `max_pixels` taken from the environment variable
    /// `TEXSPACE_MAX_PIXELS` when it is set (a positive integer; `max_file_bytes`
    /// follows as in [`Limits::with_max_pixels`]). Errors name the variable.
    pub fn from_env() -> std::result::Result<Limits, String> {
        match std::env::var("TEXSPACE_MAX_PIXELS") {
            Err(std::env::VarError::NotPresent) => Ok(Limits::default()),
            Err(_) => Err("TEXSPACE_MAX_PIXELS is not valid text".into()),
            Ok(s) => match s.trim().replace('_', "").parse::<u64>() {
                Ok(n) if n > 0 => Ok(Limits::with_max_pixels(n)),
                _ => Err(format!(
                    "TEXSPACE_MAX_PIXELS={s:?}: expected a positive integer (pixels)"
                )),
            },
        }
    }

    /// [`Limits::from_env`] as an [`RtiError`] naming `file`.
    pub(crate) fn from_env_for(file: &Path) -> Result<Limits> {
        Limits::from_env().map_err(|message| RtiError::TooLarge {
            file: file.to_path_buf(),
            message,
        })
    }

    /// Refuses `w × h` (`what` names it) above `max_pixels`.
    pub(crate) fn check_pixels(&self, file: &Path, what: &str, w: u64, h: u64) -> Result<()> {
        let n = w.saturating_mul(h);
        if n > self.max_pixels {
            return Err(RtiError::TooLarge {
                file: file.to_path_buf(),
                message: format!(
                    "{what} is {w}×{h} = {n} pixels, more than the limit of {} (raise it with TEXSPACE_MAX_PIXELS)",
                    self.max_pixels
                ),
            });
        }
        Ok(())
    }
}

/// A zero-filled buffer of `n` elements, or [`RtiError::TooLarge`] when the
/// memory cannot be had.
pub(crate) fn try_zeroed<T: Clone + Default>(n: usize, file: &Path, what: &str) -> Result<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(n).map_err(|_| RtiError::TooLarge {
        file: file.to_path_buf(),
        message: format!(
            "cannot allocate {} bytes for {what} (out of memory)",
            (n as u128) * std::mem::size_of::<T>() as u128
        ),
    })?;
    v.resize(n, T::default());
    Ok(v)
}

/// What kind of thing, other than a regular file, `meta` describes.
fn kind(meta: &std::fs::Metadata) -> &'static str {
    let t = meta.file_type();
    if t.is_dir() {
        return "a directory";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    "not a regular file"
}

/// Reads `path` (named by the user), at most `limits.max_file_bytes`.
///
/// A regular file larger than the limit is refused before reading; anything
/// else (a FIFO, `/dev/stdin`) is read up to the limit and refused beyond
/// it, so `/dev/zero` cannot take unbounded memory.
pub(crate) fn read_bounded(path: &Path, limits: &Limits) -> Result<Vec<u8>> {
    let io = |e: std::io::Error| RtiError::Io {
        file: path.to_path_buf(),
        source: e,
    };
    let f = File::open(path).map_err(io)?;
    let meta = f.metadata().map_err(io)?;
    if meta.is_dir() {
        return Err(RtiError::Refused {
            file: path.to_path_buf(),
            message: "is a directory, not a file".into(),
        });
    }
    read_open(f, meta.is_file().then_some(meta.len()), path, limits)
}

fn read_open(f: File, len: Option<u64>, path: &Path, limits: &Limits) -> Result<Vec<u8>> {
    let io = |e: std::io::Error| RtiError::Io {
        file: path.to_path_buf(),
        source: e,
    };
    let too_large = |n: String| RtiError::TooLarge {
        file: path.to_path_buf(),
        message: format!(
            "is {n} bytes, more than the limit of {} (raise it with TEXSPACE_MAX_PIXELS)",
            limits.max_file_bytes
        ),
    };
    if let Some(n) = len {
        if n > limits.max_file_bytes {
            return Err(too_large(n.to_string()));
        }
    }
    let mut buf = Vec::new();
    let want = len.unwrap_or(1 << 16).min(limits.max_file_bytes) as usize;
    buf.try_reserve_exact(want)
        .map_err(|_| RtiError::TooLarge {
            file: path.to_path_buf(),
            message: format!("cannot allocate {want} bytes to read it (out of memory)"),
        })?;
    f.take(limits.max_file_bytes + 1)
        .read_to_end(&mut buf)
        .map_err(io)?;
    if buf.len() as u64 > limits.max_file_bytes {
        return Err(too_large("more than that".into()));
    }
    Ok(buf)
}

/// Resolves `name`, which the file `referrer` names, inside `referrer`'s
/// folder, refusing what resolves outside it (absolute paths, `..` climbing
/// out, symbolic links out) and what is not a regular file (checked on the
/// metadata, before opening). Returns the path to open (the joined one, for
/// messages) and its canonical form.
pub(crate) fn resolve_reference(referrer: &Path, name: &str, limits: &Limits) -> Result<PathBuf> {
    let refuse = |message: String| RtiError::Refused {
        file: referrer.to_path_buf(),
        message,
    };
    let rel = Path::new(name);
    if name.is_empty() {
        return Err(refuse("names an empty file name".into()));
    }
    if rel.is_absolute()
        || rel
            .components()
            .any(|c| matches!(c, Component::Prefix(_) | Component::RootDir))
    {
        return Err(refuse(format!(
            "names {name:?}, an absolute path: only files in its own folder are read"
        )));
    }
    let dir = match referrer.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let joined = dir.join(rel);
    let outside = || {
        refuse(format!(
            "names {name:?}, which resolves outside its folder {}: refused",
            dir.display()
        ))
    };
    let canon_dir = dir.canonicalize().map_err(|e| RtiError::Io {
        file: dir.clone(),
        source: e,
    })?;
    let canon = match joined.canonicalize() {
        Ok(c) => c,
        Err(e) => {
            // Missing: still refuse a name that climbs out, else report the file.
            if rel.components().any(|c| matches!(c, Component::ParentDir)) {
                return Err(outside());
            }
            return Err(RtiError::Io {
                file: joined,
                source: e,
            });
        }
    };
    if !canon.starts_with(&canon_dir) || canon == canon_dir {
        return Err(refuse(format!(
            "names {name:?}, which resolves to {}, outside its folder {}: refused",
            canon.display(),
            dir.display()
        )));
    }
    let meta = std::fs::metadata(&canon).map_err(|e| RtiError::Io {
        file: joined.clone(),
        source: e,
    })?;
    if !meta.is_file() {
        return Err(refuse(format!(
            "names {name:?}, which is {}: only regular files are read",
            kind(&meta)
        )));
    }
    if meta.len() > limits.max_file_bytes {
        return Err(RtiError::TooLarge {
            file: joined,
            message: format!(
                "is {} bytes, more than the limit of {} (raise it with TEXSPACE_MAX_PIXELS)",
                meta.len(),
                limits.max_file_bytes
            ),
        });
    }
    Ok(canon)
}

/// Reads a file [`resolve_reference`] accepted (`shown` is the name for
/// messages), checking again on the open file that it is a regular file.
pub(crate) fn read_reference(canon: &Path, shown: &Path, limits: &Limits) -> Result<Vec<u8>> {
    let io = |e: std::io::Error| RtiError::Io {
        file: shown.to_path_buf(),
        source: e,
    };
    let f = File::open(canon).map_err(io)?;
    let meta = f.metadata().map_err(io)?;
    if !meta.is_file() {
        return Err(RtiError::Refused {
            file: shown.to_path_buf(),
            message: format!("is {}: only regular files are read", kind(&meta)),
        });
    }
    read_open(f, Some(meta.len()), shown, limits)
}

/// The format of an in-memory image, from its first bytes.
pub(crate) fn sniff(bytes: &[u8]) -> Option<image::ImageFormat> {
    image::guess_format(bytes).ok()
}

/// The size an image's header declares (nothing decoded).
pub(crate) fn image_dimensions(
    bytes: &[u8],
    format: image::ImageFormat,
) -> std::result::Result<(u32, u32), String> {
    let r = std::panic::catch_unwind(|| {
        image::ImageReader::with_format(Cursor::new(bytes), format).into_dimensions()
    });
    match r {
        Ok(Ok(d)) => Ok(d),
        Ok(Err(e)) => Err(e.to_string()),
        Err(_) => Err("the decoder failed on this header".into()),
    }
}

/// Decodes an image whose header declares `w × h` after checking that size
/// against `limits` and (for JPEG) against the bytes present, with the
/// decoder's own limits set to that size. Errors are messages for
/// [`RtiError::Image`] (or [`RtiError::TooLarge`] through `file`).
pub(crate) fn decode_checked(
    bytes: &[u8],
    format: image::ImageFormat,
    file: &Path,
    what: &str,
    limits: &Limits,
) -> Result<image::DynamicImage> {
    let img_err = |message: String| RtiError::Image {
        file: file.to_path_buf(),
        what: what.into(),
        message,
    };
    let (w, h) = image_dimensions(bytes, format).map_err(img_err)?;
    limits.check_pixels(file, what, w as u64, h as u64)?;
    let pixels = w as u64 * h as u64;
    if format == image::ImageFormat::Jpeg && pixels > JPEG_PIXELS_PER_BYTE * bytes.len() as u64 {
        return Err(RtiError::TooLarge {
            file: file.to_path_buf(),
            message: format!(
                "{what}: a JPEG stream of {} bytes cannot hold {w}×{h} pixels (at least {} bytes needed): refused as a decompression bomb",
                bytes.len(),
                pixels.div_ceil(JPEG_PIXELS_PER_BYTE)
            ),
        });
    }
    let mut dl = image::Limits::default();
    dl.max_image_width = Some(w);
    dl.max_image_height = Some(h);
    // The output (up to 16-bit RGBA) plus the decoder's own copy of the input.
    dl.max_alloc = Some(
        pixels
            .saturating_mul(8)
            .saturating_add(2 * bytes.len() as u64 + (1 << 20)),
    );
    let r = std::panic::catch_unwind(|| {
        let mut reader = image::ImageReader::with_format(Cursor::new(bytes), format);
        reader.limits(dl);
        reader.decode()
    });
    match r {
        Ok(Ok(img)) => Ok(img),
        Ok(Err(image::ImageError::Limits(e))) => Err(RtiError::TooLarge {
            file: file.to_path_buf(),
            message: format!("{what}: {e}"),
        }),
        Ok(Err(e)) => Err(img_err(e.to_string())),
        Err(_) => Err(img_err("the decoder failed on this stream".into())),
    }
}

/// A short, printable description of `bytes` found where text was
/// expected: the text itself (at most 32 characters) when it is printable,
/// else what the bytes look like (never the raw bytes).
pub(crate) fn describe_found(bytes: &[u8]) -> String {
    let printable = bytes.iter().all(|&b| b.is_ascii_graphic() || b == b' ');
    if printable && std::str::from_utf8(bytes).is_ok() {
        let s: String = String::from_utf8_lossy(bytes).chars().take(32).collect();
        return if bytes.len() > 32 {
            format!("{s:?}…")
        } else {
            format!("{s:?}")
        };
    }
    let kind = match sniff(bytes) {
        Some(f) => format!("{f:?} image data"),
        None => "binary data".to_string(),
    };
    let hex: Vec<String> = bytes.iter().take(8).map(|b| format!("{b:02x}")).collect();
    format!("{kind} (first bytes {})", hex.join(" "))
}
