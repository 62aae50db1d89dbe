//! The error type of every reader and writer in this crate.

use std::fmt;

/// Where in a file a problem was found.
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum Location {
    /// The whole file (or no finer location is known).
    File,
    /// A 1-based line of a text file (OBJ, PLY header, ASCII PLY body).
    Line(usize),
    /// A 0-based row of a PLY element (`element` is the element's name).
    Row {
        /// Name of the PLY element, e.g. `vertex` or `face`.
        element: String,
        /// 0-based row within that element.
        row: u64,
    },
    /// A glTF mesh primitive, optionally naming the accessor involved.
    Primitive {
        /// Index of the glTF mesh.
        mesh: usize,
        /// Index of the primitive within that mesh.
        primitive: usize,
        /// Index of the accessor involved, when one is.
        accessor: Option<usize>,
    },
    /// A glTF accessor, buffer view or buffer (`what` says which, `index` its index).
    Gltf {
        /// Kind of glTF object: `"accessor"`, `"bufferView"`, `"buffer"`, `"node"`.
        what: &'static str,
        /// Its index in the document.
        index: usize,
    },
    /// A vertex of an in-memory [`crate::Mesh`] (writer input).
    Vertex(usize),
    /// A triangle of an in-memory [`crate::Mesh`] (writer input).
    Triangle(usize),
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::File => write!(f, "file"),
            Location::Line(l) => write!(f, "line {l}"),
            Location::Row { element, row } => write!(f, "element '{element}' row {row}"),
            Location::Primitive {
                mesh,
                primitive,
                accessor,
            } => {
                write!(f, "mesh {mesh} primitive {primitive}")?;
                if let Some(a) = accessor {
                    write!(f, " accessor {a}")?;
                }
                Ok(())
            }
            Location::Gltf { what, index } => write!(f, "{what} {index}"),
            Location::Vertex(v) => write!(f, "vertex {v}"),
            Location::Triangle(t) => write!(f, "triangle {t}"),
        }
    }
}

/// Everything that can go wrong reading or writing a mesh.
///
/// Every variant names the file (`file`, the path or the name given to a
/// bytes-based reader) and, where it makes sense, the [`Location`] in it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MeshError {
    /// The file could not be read or written.
    #[error("{file}: {action}: {source}")]
    Io {
        /// Path of the file.
        file: String,
        /// What was being done (`"cannot read"`, `"cannot write"`, ...).
        action: &'static str,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The file's format is not recognised or a feature of it is not supported.
    #[error("{file}: unsupported: {reason}")]
    Unsupported {
        /// Path or name of the file.
        file: String,
        /// What is not supported.
        reason: String,
    },
    /// The file is malformed (bad header, bad token, truncated data, invalid JSON, ...).
    #[error("{file}: {location}: malformed: {message}")]
    Malformed {
        /// Path or name of the file.
        file: String,
        /// Where the problem is.
        location: Location,
        /// What is wrong.
        message: String,
    },
    /// A vertex index refers past the end of the data it indexes.
    #[error("{file}: {location}: {what} index {index} out of range (there are {count})")]
    IndexOutOfRange {
        /// Path or name of the file.
        file: String,
        /// Where the index is.
        location: Location,
        /// What the index refers to (`"position"`, `"texture coordinate"`, `"vertex"`, ...).
        what: &'static str,
        /// The index as written in the file (OBJ indices are 1-based or negative).
        index: i64,
        /// How many items there were to index.
        count: usize,
    },
    /// A coordinate is NaN or infinite (or overflows `f32`).
    #[error("{file}: {location}: non-finite {what}")]
    NonFinite {
        /// Path or name of the file.
        file: String,
        /// Where the value is.
        location: Location,
        /// Which quantity (`"position"`, `"texture coordinate"`, `"normal"`, `"tangent"`, ...).
        what: &'static str,
    },
    /// Faces without texture coordinates: texspace needs UVs on every vertex.
    #[error("{file}: {location}: no texture coordinates ({detail})")]
    MissingUvs {
        /// Path or name of the file.
        file: String,
        /// Where UVs were missing.
        location: Location,
        /// Extra detail.
        detail: String,
    },
    /// An in-memory mesh or attribute handed to a writer is inconsistent.
    #[error("{file}: {location}: invalid mesh: {message}")]
    InvalidMesh {
        /// Path of the file being written (or `"<memory>"`).
        file: String,
        /// Where the problem is.
        location: Location,
        /// What is wrong.
        message: String,
    },
    /// The file was read but holds no face (triangle or polygon): nothing
    /// to compute frames on. Random bytes named `.obj` end here too.
    #[error("no faces found in {file}")]
    NoFaces {
        /// Path or name of the file.
        file: String,
    },
}

/// Text from a file made safe to put in a message: control characters
/// escaped, invalid UTF-8 shown as `?`, at most `max` characters.
pub(crate) fn shown_max(bytes: &[u8], max: usize) -> String {
    let s = String::from_utf8_lossy(bytes);
    let mut o = String::new();
    for (n, c) in s.chars().enumerate() {
        if n == max {
            o.push('…');
            break;
        }
        match c {
            '\u{fffd}' => o.push('?'),
            c if c.is_control() => o.extend(c.escape_default()),
            c => o.push(c),
        }
    }
    o
}

/// [`shown_max`] with 40 characters: a token or a name.
pub(crate) fn shown(bytes: &[u8]) -> String {
    shown_max(bytes, 40)
}

impl MeshError {
    pub(crate) fn malformed(file: &str, location: Location, message: impl Into<String>) -> Self {
        MeshError::Malformed {
            file: file.to_string(),
            location,
            message: message.into(),
        }
    }
}
