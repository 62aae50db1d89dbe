//! What the batch drivers ([`crate::batch`]) and the SIMD lanes
//! ([`crate::simd`]) share: the mesh view, the error, the summary, the
//! checked corner indices and the scalar light step of one triangle. Both
//! import this module; neither imports the other's internals through it, so
//! the dependencies point one way (`batch` → `simd` → `view`).

use crate::frame::{FrameOptions, LightStrategy, Status};
use crate::kernel;
use crate::scalar::Real;
use core::fmt;

/// A mesh as flat arrays, borrowed.
#[derive(Clone, Copy, Debug)]
pub struct MeshView<'a, S> {
    /// `(V, 3)` vertex positions.
    pub positions: &'a [[S; 3]],
    /// `(V, 2)` texture coordinates, one per position.
    pub uvs: &'a [[S; 2]],
    /// `(T, 3)` vertex indices; `None`: consecutive vertex triples (soup).
    pub indices: Option<&'a [[u32; 3]]>,
}

/// Why a batch could not run. Every variant names what is wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum BatchError {
    /// `positions` and `uvs` have different lengths.
    LengthMismatch {
        /// Number of positions.
        positions: usize,
        /// Number of texture coordinates.
        uvs: usize,
    },
    /// Without indices the vertex count must be a multiple of three.
    SoupLength {
        /// Number of vertices.
        vertices: usize,
    },
    /// A triangle refers to a vertex that does not exist.
    IndexOutOfRange {
        /// Triangle number.
        triangle: usize,
        /// Corner (0, 1, 2).
        corner: usize,
        /// The index found.
        index: u32,
        /// Number of vertices.
        vertices: usize,
    },
    /// An output slice has the wrong length.
    OutputLength {
        /// Which output.
        what: &'static str,
        /// Required length.
        expected: usize,
        /// Given length.
        got: usize,
    },
    /// A light direction is zero or not finite, or the depth is not positive.
    BadParameter(String),
    /// The thread pool could not be built.
    ThreadPool(String),
}

impl fmt::Display for BatchError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BatchError::LengthMismatch { positions, uvs } => {
                write!(f, "positions has {positions} rows but uvs has {uvs}: need one texture coordinate per vertex")
            }
            BatchError::SoupLength { vertices } => {
                write!(f, "without indices the vertices are consecutive triples, but there are {vertices} (not a multiple of 3)")
            }
            BatchError::IndexOutOfRange { triangle, corner, index, vertices } => write!(
                f,
                "triangle {triangle}, corner {corner}: vertex index {index} is out of range (there are {vertices} vertices)"
            ),
            BatchError::OutputLength { what, expected, got } => {
                write!(f, "{what} output has length {got}, expected {expected}")
            }
            BatchError::BadParameter(s) => f.write_str(s),
            BatchError::ThreadPool(s) => write!(f, "could not start the thread pool: {s}"),
        }
    }
}

impl std::error::Error for BatchError {}

/// Counts over a batch.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Summary {
    /// Triangles processed.
    pub triangles: usize,
    /// Status OK.
    pub ok: usize,
    /// Positions collinear (status 1 or 3).
    pub degenerate_positions: usize,
    /// Texture coordinates collinear (status 2 or 3).
    pub degenerate_uvs: usize,
    /// Non-finite input (status 4).
    pub non_finite: usize,
    /// Result out of range (status 8).
    pub out_of_range: usize,
    /// `Δ < 0` among the OK triangles.
    pub mirrored: usize,
}

impl Summary {
    pub(crate) fn add(&mut self, s: Status, mirrored: bool) {
        self.triangles += 1;
        if s.is_ok() {
            self.ok += 1;
            self.mirrored += mirrored as usize;
        }
        self.degenerate_positions += s.contains(Status::DEGENERATE_POSITIONS) as usize;
        self.degenerate_uvs += s.contains(Status::DEGENERATE_UVS) as usize;
        self.non_finite += (s == Status::NON_FINITE) as usize;
        self.out_of_range += (s == Status::OUT_OF_RANGE) as usize;
    }
    pub(crate) fn merge(mut self, o: Summary) -> Summary {
        self.triangles += o.triangles;
        self.ok += o.ok;
        self.degenerate_positions += o.degenerate_positions;
        self.degenerate_uvs += o.degenerate_uvs;
        self.non_finite += o.non_finite;
        self.out_of_range += o.out_of_range;
        self.mirrored += o.mirrored;
        self
    }
    /// Triangles whose status is not OK.
    pub fn degenerate(&self) -> usize {
        self.triangles - self.ok
    }
}

impl<'a, S: Real> MeshView<'a, S> {
    /// Number of triangles, after checking that the arrays agree.
    pub fn triangle_count(&self) -> Result<usize, BatchError> {
        if self.positions.len() != self.uvs.len() {
            return Err(BatchError::LengthMismatch {
                positions: self.positions.len(),
                uvs: self.uvs.len(),
            });
        }
        match self.indices {
            Some(ix) => Ok(ix.len()),
            None if self.positions.len() % 3 == 0 => Ok(self.positions.len() / 3),
            None => Err(BatchError::SoupLength {
                vertices: self.positions.len(),
            }),
        }
    }

    /// The corners of triangle `t` (bounds-checked).
    #[inline(always)]
    pub fn triangle(&self, t: usize) -> Result<([[S; 3]; 3], [[S; 2]; 3]), BatchError> {
        let [a, b, c] = corner_indices(self, t, self.positions.len())?;
        Ok((
            [self.positions[a], self.positions[b], self.positions[c]],
            [self.uvs[a], self.uvs[b], self.uvs[c]],
        ))
    }
}

/// One triangle's light directions on the scalar path (`dirs`: scratch of
/// `list.len()` entries for point lights).
#[allow(clippy::too_many_arguments)]
#[inline]
pub(crate) fn scalar_lights_one<S: Real>(
    p: &[[S; 3]; 3],
    c: &[[S; 2]; 3],
    fo: &FrameOptions,
    list: &[[S; 3]],
    point: bool,
    strategy: LightStrategy,
    dirs: &mut [[S; 3]],
    dst: &mut [[S; 3]],
) -> Status {
    let ls: &[[S; 3]] = if point {
        let n = kernel::point_directions(p, list, dirs);
        &dirs[..n]
    } else {
        list
    };
    crate::frame::texture_lights_with(p, c, fo, ls, dst, strategy)
}

/// The vertex indices of triangle `t`, checked against `v` vertices.
#[inline(always)]
pub(crate) fn corner_indices<S>(
    mesh: &MeshView<S>,
    t: usize,
    v: usize,
) -> Result<[usize; 3], BatchError> {
    let ix = match mesh.indices {
        Some(ix) => ix[t],
        None => {
            let b = 3 * t as u32;
            [b, b + 1, b + 2]
        }
    };
    if (ix[0] as usize) < v && (ix[1] as usize) < v && (ix[2] as usize) < v {
        return Ok(ix.map(|i| i as usize));
    }
    let corner = ix.iter().position(|&i| i as usize >= v).unwrap_or(0);
    Err(BatchError::IndexOutOfRange {
        triangle: t,
        corner,
        index: ix[corner],
        vertices: v,
    })
}
