//! The crate's error type.

use std::path::PathBuf;

/// Everything that can go wrong while reading, writing or fitting a
/// relightable texture.
///
/// Every variant names the file concerned (`file`); data parsed from memory
/// is named by the caller (see [`crate::Ptm::from_bytes`]).
#[derive(Debug, thiserror::Error)]
pub enum RtiError {
    /// The file could not be opened, read or written.
    #[error("{file}: {source}")]
    Io {
        /// The file concerned.
        file: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// The file does not start with the expected magic string.
    #[error("{file}: bad magic: expected {expected:?}, found {found}")]
    BadMagic {
        /// The file concerned.
        file: PathBuf,
        /// What the format requires.
        expected: &'static str,
        /// What the file holds: its first characters when they are text,
        /// else a description (never raw bytes).
        found: String,
    },
    /// The format string (or `type`/`colorspace`) is not one this crate knows.
    #[error("{file}: unknown format {format}")]
    UnknownFormat {
        /// The file concerned.
        file: PathBuf,
        /// The format name found (quoted), or a description of non-text.
        format: String,
    },
    /// A known but unsupported variant or feature (e.g. `PTM_FORMAT_LUM`,
    /// motion compensation with a non-zero motion vector).
    #[error("{file}: unsupported: {what}")]
    Unsupported {
        /// The file concerned.
        file: PathBuf,
        /// What is unsupported.
        what: String,
    },
    /// A header field is missing or has an invalid value.
    #[error("{file}: bad header: {what}")]
    BadHeader {
        /// The file concerned.
        file: PathBuf,
        /// Which field and why.
        what: String,
    },
    /// The data ends before a plane (or block) is complete.
    #[error("{file}: truncated {what}: needs {needed} bytes, {available} available")]
    Truncated {
        /// The file concerned.
        file: PathBuf,
        /// The plane or block being read.
        what: String,
        /// Bytes it needs.
        needed: u64,
        /// Bytes left in the file.
        available: u64,
    },
    /// An embedded or referenced image (JPEG plane, photograph) could not be
    /// decoded or does not have the expected size.
    #[error("{file}: image {what}: {message}")]
    Image {
        /// The file concerned.
        file: PathBuf,
        /// Which image (e.g. `"plane 3"`).
        what: String,
        /// The decoder's message or the mismatch.
        message: String,
    },
    /// A relight `info.json` is not valid JSON or lacks a required field.
    #[error("{file}: {message}")]
    Json {
        /// The file concerned.
        file: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A line of a `.lp` light-position file is malformed.
    #[error("{file}: bad .lp line {line}: {message}")]
    LpLine {
        /// The file concerned.
        file: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A file named by `file` (a plane, a photograph) is refused: it
    /// resolves outside `file`'s folder or is not a regular file.
    #[error("{file}: {message}")]
    Refused {
        /// The file that names it (or the file itself).
        file: PathBuf,
        /// What is refused and why.
        message: String,
    },
    /// A declared size or a file is over a documented limit, or its memory
    /// cannot be allocated.
    #[error("{file}: {message}")]
    TooLarge {
        /// The file concerned.
        file: PathBuf,
        /// What is too large, the limit and how to raise it.
        message: String,
    },
    /// Fitting is impossible with the given input (too few or degenerate
    /// light directions, images of different sizes, …).
    #[error("fit: {0}")]
    Fit(String),
}

/// Shorthand for `Result<T, RtiError>`.
pub type Result<T> = std::result::Result<T, RtiError>;
