//! Per-vertex frames: the rows of `M` averaged over the triangles around
//! each vertex, for shading pipelines that interpolate a frame across a
//! triangle (tangent-space normal maps, per-vertex light directions).
//!
//! # What is averaged, and how
//!
//! For every triangle the paper's matrix `M = [∂p/∂s; ∂p/∂t; (b/a)·n̂]`
//! (Eq. 14, [`Mode::Direction`]) is split into `∂p/∂s`, `∂p/∂t`, the unit
//! normal `n̂` and the scalar `b/a`. A vertex gets the **angle-weighted**
//! mean of each over the triangles of its fan (below): each triangle is
//! weighted by its corner angle at the vertex, measured in positional space
//! (MikkTSpace's weight; it does not depend on how finely the surface
//! around the vertex is cut into triangles). Unlike MikkTSpace, which
//! normalises each triangle's tangent (projected onto the vertex normal)
//! before weighting, texspace weights the **unnormalised** rows:
//! `∂p/∂s`, `∂p/∂t` and `b/a` are plain weighted means, so the vertex
//! matrix keeps the paper's scale (a texel's extent in positional space),
//! which the light transform and `b/a` need; `n̂` is the normalised weighted
//! sum. The vertex matrix is `[∂p/∂s; ∂p/∂t; (b/a)·n̂]` of those means
//! ([`VertexFrames::matrix`]).
//!
//! # Which corners are pooled: one fan
//!
//! Corners are pooled only when all of these hold (as MikkTSpace groups
//! them):
//!
//! * **One vertex.** They are corners of one input vertex, or, with
//!   `position_ids` (welded positions, as the mesh crate gives them), of
//!   input vertices with the same welded position, bit-equal texture
//!   coordinates and, when [`Pooling::normals`] is given, bit-equal normals
//!   (the vertices MikkTSpace welds). A mesh split at its UV seams (every
//!   glTF, OBJ and PLY reader splits a vertex whose texture coordinates
//!   differ) keeps its sides apart; a vertex split by its normal (a hard
//!   edge in the file) stays split when the normals are given.
//! * **One connected fan.** Their triangles are joined around the vertex by
//!   a chain of triangles each sharing an edge through it with the next.
//!   Triangles that merely touch the vertex (a bow tie, or twins of one
//!   position in distant parts of the mesh) are not averaged together.
//! * **One mirror group.** Triangles with `Δ > 0` and `Δ < 0` are never
//!   joined, so nothing is averaged across a mirror boundary.
//! * **No hard edge.** Two triangles whose unit normals are more than 90°
//!   apart are not joined.
//!
//! A vertex used by several fans is split into one output vertex per fan
//! (flag [`VertexStatus::SPLIT`]). The output is therefore **re-indexed**:
//! new vertex arrays, a new index list ([`VertexFrames::indices`],
//! triangles in the input order) and a table [`VertexFrames::remap`] from
//! each new vertex to the input vertex it copies. New vertices keep the
//! input order (the copies of one input vertex are adjacent, the `Δ > 0`
//! side first), so the remap is the identity when nothing is split; input
//! vertices that no triangle uses are dropped. The sign of a vertex
//! ([`VertexFrames::sign`]) is its fan's sign of `Δ`, and the handedness
//! `w` of [`VertexFrames::tangents`] follows it.
//!
//! # Degenerate triangles
//!
//! A triangle whose status is not OK (SPEC §6) contributes nothing: its
//! corners borrow the frame of their non-degenerate neighbours (the vertex
//! gets [`VertexStatus::BORROWED`]): the fan of the same input vertex with
//! the largest angle weight, else that of a vertex pooled with it. A vertex all of whose triangles are
//! degenerate gets the plain mean of those triangles' finite fallback
//! matrices (see [`crate::fallback_matrix`]; identity when that mean has no
//! direction), `b/a = 1`, sign `+1` and [`VertexStatus::FALLBACK`].
//!
//! ```
//! use texspace::{vertex, BatchOptions, MeshView};
//! // A unit square in two triangles, UVs = xy: every frame is the identity.
//! let p = [[0.0f64, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
//! let c = [[0.0f64, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
//! let ix = [[0u32, 1, 2], [0, 2, 3]];
//! let mesh = MeshView { positions: &p, uvs: &c, indices: Some(&ix) };
//! let opts = BatchOptions { frame: texspace::FrameOptions { rule: texspace::NormalScale::Fixed(1.0), ..Default::default() }, threads: Some(1), ..Default::default() };
//! let (v, _summary) = vertex::vertex_frames(&mesh, None, &opts).unwrap();
//! assert_eq!(v.len(), 4);
//! assert_eq!(v.matrix(2), [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
//! ```

use crate::adjacency::{self, key_bits};
use crate::batch::{BatchError, BatchOptions, Lights, MeshView, Summary};
use crate::frame::{Mode, Status};
use crate::scalar::Real;
use crate::vertex_reduce::{self, Source};
use core::fmt;

/// What happened at an output vertex. A bit set; `0` is OK (every incident
/// triangle was OK and of one sign).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[repr(transparent)]
pub struct VertexStatus(pub u8);

impl VertexStatus {
    /// Every incident triangle was OK.
    pub const OK: VertexStatus = VertexStatus(0);
    /// Some incident triangles were degenerate; the frame comes from the
    /// others.
    pub const BORROWED: VertexStatus = VertexStatus(1);
    /// Every incident triangle was degenerate: the mean of their fallback
    /// matrices, `b/a = 1`, sign `+1`.
    pub const FALLBACK: VertexStatus = VertexStatus(2);
    /// The input vertex was used by several fans (both signs of `Δ`,
    /// triangles that are not adjacent around it, or a hard edge) and was
    /// split; this is one of its copies.
    pub const SPLIT: VertexStatus = VertexStatus(4);

    /// True when no flag is set.
    pub fn is_ok(self) -> bool {
        self.0 == 0
    }
    /// True if every bit of `other` is set in `self`.
    pub fn contains(self, other: VertexStatus) -> bool {
        self.0 & other.0 == other.0 && other.0 != 0
    }
}

impl fmt::Display for VertexStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_ok() {
            return f.write_str("ok");
        }
        let mut names = Vec::new();
        if self.contains(Self::BORROWED) {
            names.push("borrowed");
        }
        if self.contains(Self::FALLBACK) {
            names.push("fallback");
        }
        if self.contains(Self::SPLIT) {
            names.push("split");
        }
        f.write_str(&names.join("+"))
    }
}

/// Vertices per work item of [`VertexFrames::tangents`].
const TANGENTS_PER_ITEM: usize = 16_384;

/// Which way the second texture coordinate points, for [`VertexFrames::tangents`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VConvention {
    /// `v` grows upwards in the image (OBJ, PLY, OpenGL): the bitangent of
    /// a tangent frame is `+∂p/∂t`.
    Up,
    /// `v` grows downwards in the image (glTF 2.0): the bitangent that
    /// glTF's `+Y`-up normal maps expect is `−∂p/∂t`.
    Down,
}

/// Per-vertex frames of a re-indexed mesh. Every vector has one entry per
/// output vertex; see the [module documentation](self).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VertexFrames<S> {
    /// Angle-weighted mean of `∂p/∂s` (the first row of `M`).
    pub dpds: Vec<[S; 3]>,
    /// Angle-weighted mean of `∂p/∂t` (the second row of `M`).
    pub dpdt: Vec<[S; 3]>,
    /// Normalised angle-weighted sum of the triangles' unit normals `n̂`.
    pub normal: Vec<[S; 3]>,
    /// Angle-weighted mean of `b/a` (the rule's value times the depth
    /// multiplier).
    pub normal_scale: Vec<S>,
    /// `+1` or `−1`: the sign of `Δ` of the triangles averaged (`+1` for
    /// [`VertexStatus::FALLBACK`] vertices).
    pub sign: Vec<i8>,
    /// What happened at each vertex.
    pub status: Vec<VertexStatus>,
    /// For each output vertex, the input vertex it copies.
    pub remap: Vec<u32>,
    /// The triangles, in input order, over the output vertices.
    pub indices: Vec<[u32; 3]>,
}

impl<S: Real> VertexFrames<S> {
    /// Number of output vertices.
    pub fn len(&self) -> usize {
        self.remap.len()
    }
    /// True when there are no output vertices.
    pub fn is_empty(&self) -> bool {
        self.remap.is_empty()
    }
    /// The per-vertex `M`: rows `∂p/∂s`, `∂p/∂t`, `(b/a)·n̂`.
    pub fn matrix(&self, v: usize) -> [[S; 3]; 3] {
        let k = self.normal_scale[v];
        let n = self.normal[v];
        [self.dpds[v], self.dpdt[v], [n[0] * k, n[1] * k, n[2] * k]]
    }

    /// Unit tangents with a handedness, one per output vertex, in the form
    /// glTF's `TANGENT` attribute takes (`xyz`, `w = ±1`).
    ///
    /// * `normals`: the vertex normals the tangents must be orthogonal to
    ///   (those the file will carry); `None` uses [`VertexFrames::normal`].
    /// * `v`: which way the second texture coordinate points.
    ///
    /// `xyz` is `∂p/∂s` made orthogonal to the normal (Gram–Schmidt) and
    /// normalised; where that has no direction, `normalize(∂p/∂t × N)` and
    /// failing that any unit vector orthogonal to `N`. `w` is the vertex's
    /// mirror group: `sign` with [`VConvention::Up`], `−sign` with
    /// [`VConvention::Down`], so that `cross(N, xyz)·w` points along the
    /// bitangent the convention expects (`+∂p/∂t` for `Up`, `−∂p/∂t` for
    /// `Down`) on every triangle of the fan. For a non-mirrored triangle
    /// (`Δ > 0`) `w` is `+1` with `Up`, `−1` with `Down`.
    pub fn tangents(&self, normals: Option<&[[S; 3]]>, v: VConvention) -> Vec<[S; 4]> {
        let conv = match v {
            VConvention::Up => 1.0,
            VConvention::Down => -1.0,
        };
        let tangent = |i: usize| {
            let n = unit(f3(normals.map_or(self.normal[i], |ns| ns[i]))).unwrap_or([0.0, 0.0, 1.0]);
            let s = f3(self.dpds[i]);
            let t = f3(self.dpdt[i]);
            let gs = |x: [f64; 3]| unit(sub(x, scale(n, dot(x, n))));
            let xyz = gs(s)
                .or_else(|| unit(cross(t, n)))
                .or_else(|| gs([1.0, 0.0, 0.0]))
                .or_else(|| gs([0.0, 1.0, 0.0]))
                .unwrap_or([1.0, 0.0, 0.0]);
            // The handedness is the vertex's mirror group (the sign of
            // Δ of the fan it averages), as MikkTSpace's is: never a
            // guess from averaged vectors, which can contradict it.
            let w = self.sign[i] as f64 * conv;
            [xyz[0], xyz[1], xyz[2], w].map(S::from_f64)
        };
        // Each vertex on its own: in parallel, the same for any thread count.
        let mut out = vec![[S::from_f64(0.0); 4]; self.len()];
        crate::par::chunks_mut(&mut out, TANGENTS_PER_ITEM, |first, c| {
            for (k, t) in c.iter_mut().enumerate() {
                *t = tangent(first + k);
            }
        });
        out
    }
}

fn f3<S: Real>(v: [S; 3]) -> [f64; 3] {
    v.map(|x| x.to_f64())
}
fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn scale(a: [f64; 3], k: f64) -> [f64; 3] {
    a.map(|x| x * k)
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn unit(v: [f64; 3]) -> Option<[f64; 3]> {
    let l = dot(v, v).sqrt();
    if l > 1e-300 && l.is_finite() {
        Some(scale(v, 1.0 / l))
    } else {
        None
    }
}
/// Which corners may share a frame (see the [module documentation](self)).
#[derive(Clone, Copy, Debug)]
pub struct Pooling<'a, S> {
    /// Optional welded position id per input vertex: input vertices with the
    /// same id and bit-equal texture coordinates (and normals, when
    /// `normals` is given) pool their corners, within one connected fan.
    /// `None` pools only the corners of one input vertex.
    pub position_ids: Option<&'a [u32]>,
    /// Optional normal per input vertex (the file's): with `position_ids`,
    /// vertices pool only when their normals are bit-equal too (as
    /// MikkTSpace welds), so a vertex split by its normal (a hard edge)
    /// stays split.
    pub normals: Option<&'a [[S; 3]]>,
}

impl<S> Default for Pooling<'_, S> {
    fn default() -> Self {
        Pooling {
            position_ids: None,
            normals: None,
        }
    }
}

/// Per-vertex frames from per-triangle frames already computed (on the
/// global thread pool; the result does not depend on the thread count).
///
/// * `mesh`: the triangles (indexed or soup).
/// * `position_ids`: optional welded position id per vertex (see the
///   [module documentation](self)); `None` keeps every vertex separate.
/// * `frames`, `status`: one per triangle, as [`crate::batch::frames`] gives them
///   in [`Mode::Direction`] (rows `∂p/∂s`, `∂p/∂t`, `(b/a)·n̂`; the fallback
///   matrix where the status is not OK).
///
/// The same as [`from_triangle_frames_with`] with no normals.
///
/// Errors: lengths that disagree, an index out of range.
pub fn from_triangle_frames<S: Real>(
    mesh: &MeshView<S>,
    position_ids: Option<&[u32]>,
    frames: &[[[S; 3]; 3]],
    status: &[Status],
) -> Result<VertexFrames<S>, BatchError> {
    let pooling = Pooling {
        position_ids,
        normals: None,
    };
    from_triangle_frames_with(mesh, &pooling, frames, status)
}

/// [`from_triangle_frames`] with the pooling spelled out ([`Pooling`]).
///
/// Errors: lengths that disagree (frames, status, position ids, normals),
/// an index out of range.
pub fn from_triangle_frames_with<S: Real>(
    mesh: &MeshView<S>,
    pooling: &Pooling<S>,
    frames: &[[[S; 3]; 3]],
    status: &[Status],
) -> Result<VertexFrames<S>, BatchError> {
    let t = mesh.triangle_count()?;
    check_len("per-triangle frames", t, frames.len())?;
    check_len("per-triangle status", t, status.len())?;
    let cls = classes(mesh, pooling)?;
    let mut out = VertexFrames::default();
    vertex_reduce::run(mesh, &cls, Source::Frames(frames, status), None, &mut out, &mut VertexScratch::default(), false)?;
    Ok(out)
}

fn check_len(what: &'static str, expected: usize, got: usize) -> Result<(), BatchError> {
    if expected != got {
        Err(BatchError::OutputLength { what, expected, got })
    } else {
        Ok(())
    }
}

/// The pooling classes of the mesh's vertices ([`Pooling`]), after checking
/// the lengths of the ids and normals.
fn classes<S: Real>(mesh: &MeshView<S>, pooling: &Pooling<S>) -> Result<adjacency::Classes, BatchError> {
    let nv = mesh.positions.len();
    if let Some(ids) = pooling.position_ids {
        check_len("position ids", nv, ids.len())?;
    }
    if let Some(ns) = pooling.normals {
        check_len("normals", nv, ns.len())?;
    }
    Ok(adjacency::classes(nv, pooling.position_ids, |v| {
        let uv = mesh.uvs[v];
        let n = pooling.normals.map_or([0u64; 3], |ns| ns[v].map(key_bits));
        [key_bits(uv[0]), key_bits(uv[1]), n[0], n[1], n[2]]
    }))
}

/// Per-vertex frames of a mesh: the same as [`crate::batch::frames`] in
/// [`Mode::Direction`] with `opts` followed by [`from_triangle_frames`], but
/// fused: the per-triangle frames are computed a chunk at a time and
/// reduced at once, never stored for the whole mesh, on `opts.threads`
/// threads (the result does not depend on the count). Returns the frames
/// and the per-triangle summary.
///
/// Errors as [`crate::batch::frames`], and [`BatchError::BadParameter`] when
/// `opts.frame.mode` is [`Mode::Vector`] (the rows of `B` are gradients,
/// not tangents, and are not averaged here).
pub fn vertex_frames<S: Real>(
    mesh: &MeshView<S>,
    position_ids: Option<&[u32]>,
    opts: &BatchOptions,
) -> Result<(VertexFrames<S>, Summary), BatchError> {
    let pooling = Pooling {
        position_ids,
        normals: None,
    };
    vertex_frames_with(mesh, &pooling, opts)
}

/// [`vertex_frames`] with the pooling spelled out ([`Pooling`]: welded
/// position ids and the file's normals).
pub fn vertex_frames_with<S: Real>(
    mesh: &MeshView<S>,
    pooling: &Pooling<S>,
    opts: &BatchOptions,
) -> Result<(VertexFrames<S>, Summary), BatchError> {
    let mut out = VertexFrames::default();
    let summary = vertex_frames_into(mesh, pooling, opts, &mut out, &mut VertexScratch::default())?;
    Ok((out, summary))
}

/// [`vertex_frames_with`] into an existing result, with the driver's
/// buffers kept in `scratch`: for repeated calls (an editor, a rule or
/// depth control), which then allocate nothing once the buffers have
/// grown to the mesh. `out` is overwritten whole (its vectors keep their
/// memory); the result is the same bit for bit as [`vertex_frames_with`]'s.
/// On error `out` is left in an unspecified but valid state.
///
/// ```
/// use texspace::vertex::{self, Pooling, VertexFrames, VertexScratch};
/// use texspace::{BatchOptions, MeshView};
/// let p = [[0.0f32, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 1.0, 0.0], [2.0, 1.0, 0.0]];
/// let c = [[0.0f32, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]];
/// let ix = [[0u32, 1, 2], [1, 3, 2]];
/// let mesh = MeshView { positions: &p, uvs: &c, indices: Some(&ix) };
/// let (mut out, mut scratch) = (VertexFrames::default(), VertexScratch::default());
/// for _ in 0..3 {
///     vertex::vertex_frames_into(&mesh, &Pooling::default(), &BatchOptions::default(), &mut out, &mut scratch).unwrap();
/// }
/// assert_eq!(out.len(), 4);
/// assert_eq!(out.dpds[0], [2.0, 0.0, 0.0]); // ∂p/∂s: one unit of s is two of x
/// ```
pub fn vertex_frames_into<S: Real>(
    mesh: &MeshView<S>,
    pooling: &Pooling<S>,
    opts: &BatchOptions,
    out: &mut VertexFrames<S>,
    scratch: &mut VertexScratch<S>,
) -> Result<Summary, BatchError> {
    if opts.frame.mode != Mode::Direction {
        return Err(BatchError::BadParameter(
            "per-vertex frames average the rows of M (mode direction); mode vector is per triangle only".into(),
        ));
    }
    mesh.triangle_count()?;
    let cls = classes(mesh, pooling)?;
    vertex_reduce::run(mesh, &cls, Source::Compute(opts), opts.threads, out, scratch, false)
}

/// [`vertex_frames_with`] with every pooling key settled by the exact fan
/// path, none by the fast path: the reference the fast path is tested
/// against (the two agree bit for bit). Slower; for tests and benchmarks.
#[doc(hidden)]
pub fn vertex_frames_by_fans<S: Real>(
    mesh: &MeshView<S>,
    pooling: &Pooling<S>,
    opts: &BatchOptions,
) -> Result<(VertexFrames<S>, Summary), BatchError> {
    mesh.triangle_count()?;
    let cls = classes(mesh, pooling)?;
    let mut out = VertexFrames::default();
    let s = vertex_reduce::run(mesh, &cls, Source::Compute(opts), opts.threads, &mut out, &mut VertexScratch::default(), true)?;
    Ok((out, s))
}

/// Unit texture-space light directions per output vertex:
/// `out[v·N + i] = normalise(M_v · L_i)` with the vertex matrix
/// ([`VertexFrames::matrix`]). Point lights use the direction from the
/// vertex (`positions[remap[v]]`) to the light. A zero result is `+u`.
///
/// * `positions`: the input vertex positions (those `remap` refers to).
/// * `out`: `V'·N` entries, overwritten.
///
/// Errors: a wrong output length, a light that is not finite, a zero
/// directional light.
pub fn vertex_lights<S: Real>(
    frames: &VertexFrames<S>,
    positions: &[[S; 3]],
    lights: Lights<S>,
    out: &mut [[S; 3]],
) -> Result<(), BatchError> {
    let n = lights.len();
    if out.len() != frames.len() * n {
        return Err(BatchError::OutputLength {
            what: "vertex light directions",
            expected: frames.len() * n,
            got: out.len(),
        });
    }
    let (list, point) = match lights {
        Lights::Directional(l) => (l, false),
        Lights::Point(l) => (l, true),
    };
    for (i, l) in list.iter().enumerate() {
        let d = f3(*l);
        if !d.iter().all(|x| x.is_finite()) || (!point && d == [0.0; 3]) {
            return Err(BatchError::BadParameter(format!(
                "light {i} is {d:?}: a {} must be finite{}",
                if point {
                    "light position"
                } else {
                    "light direction"
                },
                if point { "" } else { " and non-zero" }
            )));
        }
    }
    for v in 0..frames.len() {
        let m = frames.matrix(v).map(f3);
        let pv = positions
            .get(frames.remap[v] as usize)
            .map(|p| f3(*p))
            .unwrap_or([0.0; 3]);
        for (i, l) in list.iter().enumerate() {
            let l = if point { sub(f3(*l), pv) } else { f3(*l) };
            let r = [dot(m[0], l), dot(m[1], l), dot(m[2], l)];
            out[v * n + i] = unit(r).unwrap_or([0.0, 0.0, 1.0]).map(S::from_f64);
        }
    }
    Ok(())
}

/// The `f32` arctangent the per-vertex corner weights use (`y ≥ 0`): a
/// polynomial within 4·2⁻²⁴ relative error of `atan2` on exact arguments.
pub use crate::vertex_records::atan2_f32;
pub use crate::vertex_reduce::VertexScratch;
