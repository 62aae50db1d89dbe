//! Batch drivers: indexed meshes or triangle soup, frames and light
//! directions, on a thread pool. Results do not depend on the thread count
//! (each triangle is computed independently, in the same order of
//! operations).

use crate::affine::{inverse_transpose_point_matrix, point_matrix, Mat4};
use crate::analysis::{analyze, TriangleAnalysis};
use crate::frame::{fallback_matrix, FrameOptions, LightStrategy, Mode, Status};
use crate::kernel;
use crate::scalar::Real;
use crate::simd::{self, Backend};
pub use crate::view::{BatchError, MeshView, Summary};
pub(crate) use crate::view::{corner_indices, scalar_lights_one};

/// Triangles per work item: large enough to amortise scheduling, small
/// enough that a chunk's inputs stay in L2.
pub const CHUNK: usize = 4096;

/// Batch settings.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BatchOptions {
    /// Rule, depth and mode.
    pub frame: FrameOptions,
    /// Number of threads; `None` uses the global pool (all cores), `Some(1)`
    /// runs on the calling thread.
    pub threads: Option<usize>,
    /// How the SIMD paths write their output (the values do not depend on it).
    pub stores: Stores,
}

/// How the SIMD batch paths write frames and light directions. The result
/// is the same bit for bit; only where it ends up differs.
///
/// An ordinary store first reads the cache line it writes into (a
/// read-for-ownership), so a plain output of 36 bytes per triangle costs
/// 72 bytes of memory traffic. Non-temporal ("streaming") stores write
/// whole lines past the cache and skip that read, which is what a batch
/// over a large mesh wants, but they leave nothing in the cache for a
/// caller that reads the output straight back.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Stores {
    /// Streaming when the call's output is at least [`STREAM_BYTES`]
    /// (larger than the caches of common CPUs), ordinary otherwise.
    #[default]
    Auto,
    /// Ordinary stores through the cache.
    Cached,
    /// Non-temporal stores for every whole tile whose output starts on a
    /// vector boundary (the few triangles before the first such boundary,
    /// and the tail, take ordinary stores).
    Streaming,
}

/// The output size (bytes, per call) from which [`Stores::Auto`] streams.
pub const STREAM_BYTES: usize = 32 << 20;

impl Stores {
    /// Whether a call writing `bytes` of output streams.
    pub fn streams(self, bytes: usize) -> bool {
        match self {
            Stores::Auto => bytes >= STREAM_BYTES,
            Stores::Cached => false,
            Stores::Streaming => true,
        }
    }
}

/// Light directions for a batch.
#[derive(Clone, Copy, Debug)]
pub enum Lights<'a, S> {
    /// The same positional-space directions for every triangle.
    Directional(&'a [[S; 3]]),
    /// Light positions: the direction is from the triangle's centroid to
    /// each light.
    Point(&'a [[S; 3]]),
}

impl<'a, S> Lights<'a, S> {
    /// Number of lights.
    pub fn len(&self) -> usize {
        match self {
            Lights::Directional(l) | Lights::Point(l) => l.len(),
        }
    }
    /// True when there are no lights.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

fn check_depth(opts: &FrameOptions) -> Result<(), BatchError> {
    if !(opts.depth.is_finite() && opts.depth > 0.0) {
        return Err(BatchError::BadParameter(format!(
            "depth must be a positive finite number, got {}",
            opts.depth
        )));
    }
    if let crate::NormalScale::Fixed(k) = opts.rule {
        if !(k.is_finite() && k > 0.0) {
            return Err(BatchError::BadParameter(format!(
                "a fixed normal scale must be positive and finite, got {k}"
            )));
        }
    }
    Ok(())
}

fn check_len(what: &'static str, expected: usize, got: usize) -> Result<(), BatchError> {
    if expected != got {
        Err(BatchError::OutputLength {
            what,
            expected,
            got,
        })
    } else {
        Ok(())
    }
}

/// Run `work(first_triangle, a_chunk, b_chunk)` over chunks of [`CHUNK`]
/// triangles (`a` holds `a_per` entries per triangle, `b` one), in parallel
/// when enabled, and merge the summaries. The first error (lowest triangle)
/// wins.
fn for_chunks<A, B, F>(
    a: &mut [A],
    a_per: usize,
    b: &mut [B],
    threads: Option<usize>,
    work: F,
) -> Result<Summary, BatchError>
where
    A: Send,
    B: Send,
    F: Fn(usize, &mut [A], &mut [B]) -> Result<Summary, BatchError> + Sync,
{
    let count = b.len();
    let serial = |a: &mut [A], b: &mut [B]| {
        let mut s = Summary::default();
        for (c, (ca, cb)) in a
            .chunks_mut((CHUNK * a_per).max(1))
            .zip(b.chunks_mut(CHUNK))
            .enumerate()
        {
            s = s.merge(work(c * CHUNK, ca, cb)?);
        }
        // Zero lights: `a` is empty, so the zip above saw no chunk.
        if a_per == 0 {
            for (c, cb) in b.chunks_mut(CHUNK).enumerate() {
                s = s.merge(work(c * CHUNK, &mut [], cb)?);
            }
        }
        Ok(s)
    };
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        if a_per == 0 || count <= CHUNK || threads == Some(1) {
            return serial(a, b);
        }
        let par = |a: &mut [A], b: &mut [B]| {
            a.par_chunks_mut(CHUNK * a_per)
                .zip(b.par_chunks_mut(CHUNK))
                .enumerate()
                .map(|(c, (ca, cb))| work(c * CHUNK, ca, cb))
                .reduce(
                    || Ok(Summary::default()),
                    |x, y| match (x, y) {
                        (Ok(x), Ok(y)) => Ok(x.merge(y)),
                        (Err(x), Err(y)) => Err(first_error(x, y)),
                        (Err(e), _) | (_, Err(e)) => Err(e),
                    },
                )
        };
        match threads {
            None => par(a, b),
            Some(n) => rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| BatchError::ThreadPool(e.to_string()))?
                .install(|| par(a, b)),
        }
    }
    #[cfg(not(feature = "parallel"))]
    {
        let _ = (threads, count);
        serial(a, b)
    }
}

#[cfg(feature = "parallel")]
fn first_error(a: BatchError, b: BatchError) -> BatchError {
    let t = |e: &BatchError| match e {
        BatchError::IndexOutOfRange { triangle, .. } => *triangle,
        _ => 0,
    };
    if t(&b) < t(&a) {
        b
    } else {
        a
    }
}

/// Frames for every triangle: `out[t]` is `M` (or `B`) of triangle `t`,
/// `status[t]` its SPEC §6 status.
///
/// * `out`: `T` row-major 3×3 matrices, overwritten.
/// * `status`: `T` entries, overwritten.
///
/// Runs on SIMD lanes where the CPU has them ([`Backend::Auto`]); the result
/// is bit-for-bit the same on every backend and thread count.
///
/// Errors: mismatched array lengths, an index out of range (naming the
/// triangle and corner), a bad depth or fixed scale. Non-finite inputs are
/// not errors here: those triangles get status 4 and the identity.
pub fn frames<S: Real>(
    mesh: &MeshView<S>,
    opts: &BatchOptions,
    out: &mut [[[S; 3]; 3]],
    status: &mut [Status],
) -> Result<Summary, BatchError> {
    let t = mesh.triangle_count()?;
    check_len("frames", t, out.len())?;
    frames_range_with(mesh, opts, Backend::Auto, 0, out, status)
}

/// The streaming form of [`frames`]: triangles `first .. first + out.len()`
/// only, into caller-provided slices (`out[i]`, `status[i]` belong to
/// triangle `first + i`). Call it over consecutive ranges of a bounded size
/// to keep memory flat; the results are those [`frames`] gives for the same
/// triangles, and the summaries add up to its summary.
///
/// ```
/// use texspace::{batch, BatchOptions, MeshView, Status};
/// let p = [[0.0f32, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 1.0, 0.0], [2.0, 1.0, 0.0]];
/// let c = [[0.0f32, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]];
/// let ix = [[0u32, 1, 2], [1, 3, 2], [0, 1, 3]];
/// let mesh = MeshView { positions: &p, uvs: &c, indices: Some(&ix) };
/// let (mut out, mut st) = ([[[0.0f32; 3]; 3]; 2], [Status::OK; 2]); // bounded buffers
/// let mut total = 0;
/// for first in (0..ix.len()).step_by(2) {
///     let n = (ix.len() - first).min(2);
///     let s = batch::frames_range(&mesh, &BatchOptions::default(), first, &mut out[..n], &mut st[..n]).unwrap();
///     total += s.ok; // consume out[..n] here
/// }
/// assert_eq!(total, 3);
/// ```
pub fn frames_range<S: Real>(
    mesh: &MeshView<S>,
    opts: &BatchOptions,
    first: usize,
    out: &mut [[[S; 3]; 3]],
    status: &mut [Status],
) -> Result<Summary, BatchError> {
    frames_range_with(mesh, opts, Backend::Auto, first, out, status)
}

/// [`frames_range`] on a chosen [`Backend`] (for tests and benchmarks; the
/// result does not depend on it).
pub fn frames_range_with<S: Real>(
    mesh: &MeshView<S>,
    opts: &BatchOptions,
    backend: Backend,
    first: usize,
    out: &mut [[[S; 3]; 3]],
    status: &mut [Status],
) -> Result<Summary, BatchError> {
    let t = mesh.triangle_count()?;
    check_depth(&opts.frame)?;
    check_range(t, first, out.len())?;
    check_len("status", out.len(), status.len())?;
    let fo = opts.frame;
    let backend = simd::resolve::<S>(backend)?;
    if simd::lanes(backend) > 1 {
        if let (Some(m), Some(o)) = (
            simd::mesh_f32(mesh),
            simd::slice_f32_mut::<S, _, [[f32; 3]; 3]>(out),
        ) {
            let stream = opts.stores.streams(core::mem::size_of_val(o));
            return for_chunks(o, 1, status, opts.threads, |a, o, s| {
                simd::frames_chunk(backend, stream, &m, first + a, &fo, o, s)
            });
        }
    }
    let depth = fo.depth_factor::<S>();
    let vector = fo.mode == Mode::Vector;
    for_chunks(out, 1, status, opts.threads, |a, o, s| {
        let mut sum = Summary::default();
        for (i, (o, s)) in o.iter_mut().zip(s.iter_mut()).enumerate() {
            let (p, c) = mesh.triangle(first + a + i)?;
            let r = kernel::frame(&p, &c, fo.rule, depth, vector);
            let st = Status::from_guards(&r.guards, r.out_of_range);
            *o = if st.is_ok() {
                r.matrix
            } else {
                fallback_matrix(&p, st)
            };
            *s = st;
            sum.add(st, r.mirrored);
        }
        Ok(sum)
    })
}

/// Unit texture-space light directions for every triangle and light:
/// `out[t·N + i] = normalise(M_t · L_i)` (or with `B` in vector mode), the
/// Table 1 strategy chosen by `N` ([`LightStrategy::for_lights`]). Point
/// lights use the direction from the triangle's centroid to the light; a
/// light at the centroid gives `+u`.
///
/// * `out`: `T·N` directions, overwritten.
/// * `status`: `T` entries, overwritten.
///
/// Errors as [`frames`], and a directional light that is zero or not finite
/// or a point light that is not finite.
pub fn lights<S: Real>(
    mesh: &MeshView<S>,
    opts: &BatchOptions,
    lights: Lights<S>,
    out: &mut [[S; 3]],
    status: &mut [Status],
) -> Result<Summary, BatchError> {
    let t = mesh.triangle_count()?;
    check_len("light directions", t * lights.len(), out.len())?;
    check_len("status", t, status.len())?;
    lights_range_with(mesh, opts, Backend::Auto, lights, 0, out, status)
}

/// The streaming form of [`lights`]: triangles `first .. first + status.len()`
/// only; `out[i·N + k]` is light `k` of triangle `first + i`.
pub fn lights_range<S: Real>(
    mesh: &MeshView<S>,
    opts: &BatchOptions,
    lights: Lights<S>,
    first: usize,
    out: &mut [[S; 3]],
    status: &mut [Status],
) -> Result<Summary, BatchError> {
    lights_range_with(mesh, opts, Backend::Auto, lights, first, out, status)
}

/// [`lights_range`] on a chosen [`Backend`] (the result does not depend on it).
pub fn lights_range_with<S: Real>(
    mesh: &MeshView<S>,
    opts: &BatchOptions,
    backend: Backend,
    lights: Lights<S>,
    first: usize,
    out: &mut [[S; 3]],
    status: &mut [Status],
) -> Result<Summary, BatchError> {
    let t = mesh.triangle_count()?;
    check_depth(&opts.frame)?;
    let n = lights.len();
    check_range(t, first, status.len())?;
    check_len("light directions", status.len() * n, out.len())?;
    let (list, point) = match lights {
        Lights::Directional(l) => (l, false),
        Lights::Point(l) => (l, true),
    };
    for (i, l) in list.iter().enumerate() {
        let finite = l.iter().all(|v| v.to_f64().is_finite());
        let zero = l.iter().all(|v| v.to_f64() == 0.0);
        if !finite || (!point && zero) {
            return Err(BatchError::BadParameter(format!(
                "light {i} is {:?}: a {} must be finite{}",
                l.map(|v| v.to_f64()),
                if point {
                    "light position"
                } else {
                    "light direction"
                },
                if point { "" } else { " and non-zero" }
            )));
        }
    }
    let fo = opts.frame;
    let strategy = LightStrategy::for_lights(n);
    let backend = simd::resolve::<S>(backend)?;
    if simd::lanes(backend) > 1 && n > 0 {
        if let (Some(m), Some(l), Some(o)) = (
            simd::mesh_f32(mesh),
            simd::slice_f32::<S, _, [f32; 3]>(list),
            simd::slice_f32_mut::<S, _, [f32; 3]>(out),
        ) {
            let stream = opts.stores.streams(core::mem::size_of_val(o));
            return for_chunks(o, n, status, opts.threads, |a, o, s| {
                simd::lights_chunk(backend, stream, &m, first + a, &fo, l, point, strategy, o, s)
            });
        }
    }
    for_chunks(out, n, status, opts.threads, |a, o, s| {
        let mut sum = Summary::default();
        let mut dirs = vec![[S::from_f64(0.0); 3]; if point { n } else { 0 }];
        for (i, st) in s.iter_mut().enumerate() {
            let (p, c) = mesh.triangle(first + a + i)?;
            *st = scalar_lights_one(
                &p,
                &c,
                &fo,
                list,
                point,
                strategy,
                &mut dirs,
                &mut o[i * n..(i + 1) * n],
            );
            sum.add(*st, c_mirrored(&c));
        }
        Ok(sum)
    })
}

fn check_range(triangles: usize, first: usize, len: usize) -> Result<(), BatchError> {
    match first.checked_add(len) {
        Some(end) if end <= triangles => Ok(()),
        _ => Err(BatchError::BadParameter(format!(
            "triangles {first}..{} are out of range: the mesh has {triangles}",
            first.saturating_add(len)
        ))),
    }
}

fn c_mirrored<S: Real>(c: &[[S; 2]; 3]) -> bool {
    let d0 = [c[1][0] - c[0][0], c[1][1] - c[0][1]];
    let d1 = [c[2][0] - c[1][0], c[2][1] - c[1][1]];
    (d0[0] * d1[1] - d1[0] * d0[1]) < S::from_f64(0.0)
}

/// The full affine forms of every triangle: `A` of Eq. 5 / 9, or `(A⁻¹)ᵀ`
/// of Eq. 11 with `inverse_transpose`, as row-major 4×4 matrices (see
/// [`crate::affine`]; `opts.frame.mode` is ignored). A triangle whose status
/// is not OK gets the forms built on its finite fallback. Threads as for
/// [`frames`]; the result does not depend on them.
///
/// * `out`, `status`: `T` entries each, overwritten.
pub fn point_matrices<S: Real>(
    mesh: &MeshView<S>,
    opts: &BatchOptions,
    inverse_transpose: bool,
    out: &mut [Mat4<S>],
    status: &mut [Status],
) -> Result<Summary, BatchError> {
    let t = mesh.triangle_count()?;
    check_depth(&opts.frame)?;
    check_len("out", t, out.len())?;
    check_len("status", t, status.len())?;
    let fo = opts.frame;
    for_chunks(out, 1, status, opts.threads, |a, o, s| {
        let mut sum = Summary::default();
        for (i, (o, s)) in o.iter_mut().zip(s.iter_mut()).enumerate() {
            let (p, c) = mesh.triangle(a + i)?;
            let (m, st) = if inverse_transpose {
                inverse_transpose_point_matrix(&p, &c, &fo)
            } else {
                point_matrix(&p, &c, &fo)
            };
            *o = m;
            *s = st;
            sum.add(st, c_mirrored(&c));
        }
        Ok(sum)
    })
}

/// [`analyze`] for every triangle (serial order, parallel work).
pub fn analyze_all<S: Real>(
    mesh: &MeshView<S>,
    tol: f64,
    threads: Option<usize>,
) -> Result<Vec<TriangleAnalysis<S>>, BatchError> {
    let t = mesh.triangle_count()?;
    let mut out = vec![TriangleAnalysis::<S>::default(); t];
    let mut unit = vec![(); t];
    for_chunks(&mut out, 1, &mut unit, threads, |a, o, _| {
        for i in a..a + o.len() {
            let (p, c) = mesh.triangle(i)?;
            o[i - a] = analyze(&p, &c, tol);
        }
        Ok(Summary::default())
    })?;
    Ok(out)
}
