//! Resolving the external URIs of a glTF file (buffers, images) safely.
//!
//! A glTF from elsewhere is untrusted: a `uri` may name an absolute path, climb
//! out of the file's folder (`../../etc/passwd`), or name something that is not
//! a regular file (a FIFO that would block forever, a device, a directory).
//! Every relative URI is resolved against the folder of the file that names
//! it, canonicalised (so symbolic links are followed before the check), and
//! refused unless it is a regular file inside that folder. `http(s)://` and
//! any other scheme are refused; `data:` URIs are handled by the callers.

use std::io::Read;
use std::path::{Component, Path, PathBuf};

use crate::error::MeshError;

/// Percent-decodes a URI path (`%20` → space); invalid escapes are kept as is.
pub(crate) fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' && i + 2 < b.len() {
            let hex = |c: u8| (c as char).to_digit(16);
            if let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

fn refuse(file: &str, what: &str, uri: &str, why: impl std::fmt::Display) -> MeshError {
    MeshError::Unsupported {
        file: file.to_string(),
        reason: format!("{what} URI '{uri}' refused: {why}"),
    }
}

/// The path an external (non-`data:`) URI names, checked: relative, inside
/// `base_dir` once canonicalised, and a regular file.
///
/// * `base_dir`: the folder of the glTF file naming the URI.
/// * `uri`: as written in the document (percent-encoded).
/// * `file`: the glTF file, for errors; `what`: `"buffer 0"`, `"image 2"`, ...
///
/// Returns the canonical path and the file's length.
pub(crate) fn resolve(
    base_dir: &Path,
    uri: &str,
    file: &str,
    what: &str,
) -> Result<(PathBuf, u64), MeshError> {
    if uri.contains("://") || uri.starts_with("file:") {
        return Err(refuse(file, what, uri, "only relative file names are read (no URI schemes)"));
    }
    let rel = PathBuf::from(percent_decode(uri));
    if rel.is_absolute() || rel.components().any(|c| matches!(c, Component::Prefix(_) | Component::RootDir)) {
        return Err(refuse(file, what, uri, "absolute paths are not read; give a name relative to the glTF file's folder"));
    }
    let base = std::fs::canonicalize(if base_dir.as_os_str().is_empty() { Path::new(".") } else { base_dir })
        .map_err(|source| MeshError::Io { file: base_dir.display().to_string(), action: "cannot resolve the glTF file's folder", source })?;
    let joined = base.join(&rel);
    let real = std::fs::canonicalize(&joined).map_err(|source| MeshError::Io {
        file: format!("{} ({what} of {file})", joined.display()),
        action: "cannot open",
        source,
    })?;
    if !real.starts_with(&base) {
        return Err(refuse(
            file,
            what,
            uri,
            format!("it resolves to {}, outside the glTF file's folder {}", real.display(), base.display()),
        ));
    }
    // Checked before opening: opening a FIFO for reading would block.
    let meta = std::fs::metadata(&real).map_err(|source| MeshError::Io {
        file: format!("{} ({what} of {file})", real.display()),
        action: "cannot open",
        source,
    })?;
    if !meta.is_file() {
        return Err(refuse(file, what, uri, format!("{} is not a regular file", real.display())));
    }
    Ok((real, meta.len()))
}

/// Reads the external file an URI names (see [`resolve`]), refusing one
/// longer than `max_len` bytes (a buffer's `byteLength`, rounded up to the
/// 4-byte padding a writer may add) without reading more than that.
pub(crate) fn read_external(
    base_dir: &Path,
    uri: &str,
    file: &str,
    what: &str,
    max_len: u64,
) -> Result<Vec<u8>, MeshError> {
    let (path, len) = resolve(base_dir, uri, file, what)?;
    if len > max_len {
        return Err(refuse(
            file,
            what,
            uri,
            format!("{} holds {len} bytes, more than the {max_len} declared", path.display()),
        ));
    }
    let io = |source| MeshError::Io { file: format!("{} ({what} of {file})", path.display()), action: "cannot read", source };
    let f = std::fs::File::open(&path).map_err(io)?;
    // The file could have been swapped since the check: look again at what was opened.
    if !f.metadata().map_err(io)?.is_file() {
        return Err(refuse(file, what, uri, format!("{} is not a regular file", path.display())));
    }
    let mut data = Vec::with_capacity(len as usize);
    f.take(max_len + 1).read_to_end(&mut data).map_err(io)?;
    if data.len() as u64 > max_len {
        return Err(refuse(file, what, uri, format!("{} grew past the {max_len} bytes declared", path.display())));
    }
    Ok(data)
}
