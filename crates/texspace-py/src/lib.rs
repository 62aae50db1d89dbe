//! `texspace._texspace`: the native half of the `texspace` Python package.
//!
//! Thin wrappers over the `texspace` crate's batch drivers. The Python half
//! (`python/texspace/__init__.py`) turns array-likes into C-contiguous
//! `float32`/`float64` arrays and `uint32` indices, checks shapes and
//! allocates outputs; these functions check again what they rely on (dtype,
//! dimensions, contiguity, lengths), refuse non-finite input (SPEC §6: bad
//! input at the Python boundary is an error, not status 4), and run the
//! computation with the GIL released. Every buffer is borrowed, never
//! copied: `&[f64]` views of NumPy memory are re-viewed as `&[[f64; 3]]`
//! with `as_chunks`, so the crate needs no `unsafe`.

#![forbid(unsafe_code)]

mod args;
mod per_vertex;
mod textures;

use args::{batch_error, byte_range, check_shape, chunked, first_non_finite, guard, non_finite_error, options, parse_threads, readonly, value_error, writable, write_status};
use numpy::{Element, PyArray1, PyArrayMethods, PyReadonlyArray2, PyReadonlyArray3, PyReadwriteArray1, PyReadwriteArray3, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use texspace::affine::Mat4;
use texspace::batch::{self, analyze_all};
use texspace::batch::Stores;
use texspace::{BatchError, BatchOptions, Lights, MeshView, NormalScale, Real, Status};

/// The precisions the package computes in.
trait Float: Real + Element {}
impl Float for f32 {}
impl Float for f64 {}

/// A C-contiguous 2-D array of `S` with `width` columns, as rows.
fn rows<'a, S: Element, const W: usize>(a: &'a PyReadonlyArray2<'_, S>, name: &str) -> PyResult<&'a [[S; W]]> {
    let shape = a.shape();
    if shape.get(1) != Some(&W) {
        return Err(value_error(format!("{name} must have shape (n, {W}), got {shape:?}")));
    }
    let flat = a.as_slice().map_err(|_| value_error(format!("{name} must be C-contiguous")))?;
    Ok(flat.as_chunks::<W>().0)
}

/// Borrowed mesh arrays of one precision.
struct Input<'py, S: Float> {
    positions: PyReadonlyArray2<'py, S>,
    uvs: PyReadonlyArray2<'py, S>,
    indices: Option<PyReadonlyArray2<'py, u32>>,
}

impl<'py, S: Float> Input<'py, S> {
    fn new(positions: &Bound<'py, PyAny>, uvs: &Bound<'py, PyAny>, indices: Option<&Bound<'py, PyAny>>) -> PyResult<Self> {
        let what = format!("a C-contiguous {} array", S::NAME);
        Ok(Input {
            positions: readonly(positions, "positions", &format!("{what} of shape (V, 3)"))?,
            uvs: readonly(uvs, "uvs", &format!("{what} of shape (V, 2)"))?,
            indices: indices.map(|i| readonly(i, "indices", "a C-contiguous uint32 array of shape (T, 3)")).transpose()?,
        })
    }

    /// The inputs' names and memory, for the overlap check of outputs.
    fn ranges(&self) -> Vec<(&'static str, (usize, usize))> {
        let mut r = vec![("positions", byte_range(&self.positions)), ("uvs", byte_range(&self.uvs))];
        if let Some(i) = &self.indices {
            r.push(("indices", byte_range(i)));
        }
        r
    }

    /// The mesh view and its triangle count, after the checks every entry
    /// point shares (non-finite values are found with the GIL released).
    fn view(&self, py: Python<'_>) -> PyResult<(MeshView<'_, S>, usize)> {
        let p = rows::<S, 3>(&self.positions, "positions")?;
        let c = rows::<S, 2>(&self.uvs, "uvs")?;
        let ix = self.indices.as_ref().map(|i| rows::<u32, 3>(i, "indices")).transpose()?;
        if p.len() != c.len() {
            return Err(value_error(format!("uvs must have shape ({}, 2), one per position, got ({}, 2)", p.len(), c.len())));
        }
        let (bp, bc) = py.allow_threads(|| (first_non_finite(p), first_non_finite(c)));
        if let Some(i) = bp {
            return Err(non_finite_error("positions", p, i));
        }
        if let Some(i) = bc {
            return Err(non_finite_error("uvs", c, i));
        }
        let mesh = MeshView { positions: p, uvs: c, indices: ix };
        let t = mesh.triangle_count().map_err(batch_error)?;
        Ok((mesh, t))
    }
}

/// The stores the whole call would use (streaming for a large output), fixed
/// before the call is cut into chunks: a chunk alone is below the
/// streaming threshold and would otherwise go through the cache.
fn whole_call_stores(mut opts: BatchOptions, out_bytes: usize) -> BatchOptions {
    opts.stores = if opts.stores.streams(out_bytes) { Stores::Streaming } else { Stores::Cached };
    opts
}

/// Triangles `a..b` of a mesh as a mesh of their own.
fn sub_mesh<'m, S>(mesh: &MeshView<'m, S>, a: usize, b: usize) -> MeshView<'m, S> {
    match mesh.indices {
        Some(ix) => MeshView { positions: mesh.positions, uvs: mesh.uvs, indices: ix.get(a..b) },
        None => MeshView { positions: mesh.positions.get(3 * a..3 * b).unwrap_or(&[]), uvs: mesh.uvs.get(3 * a..3 * b).unwrap_or(&[]), indices: None },
    }
}

/// An error of [`sub_mesh`] `a..` renumbered to the whole mesh's triangles.
fn shifted(e: BatchError, a: usize) -> BatchError {
    match e {
        BatchError::IndexOutOfRange { triangle, corner, index, vertices } => BatchError::IndexOutOfRange { triangle: triangle + a, corner, index, vertices },
        other => other,
    }
}

fn status_array<'py>(obj: &Bound<'py, PyAny>, t: usize, inputs: &[(&str, (usize, usize))]) -> PyResult<PyReadwriteArray1<'py, u8>> {
    let s: PyReadwriteArray1<u8> = writable(obj, "status", "a writable uint8 array", inputs)?;
    check_shape("status", s.shape(), &[t])?;
    Ok(s)
}

fn is_f32(positions: &Bound<'_, PyAny>) -> bool {
    positions.downcast::<numpy::PyArray2<f32>>().is_ok()
}

/// `out` `(T, …)` of `S`, checked, not overlapping `inputs`.
fn out3<'py, S: Float>(out: &Bound<'py, PyAny>, shape: [usize; 3], inputs: &[(&str, (usize, usize))]) -> PyResult<PyReadwriteArray3<'py, S>> {
    let o: PyReadwriteArray3<S> = writable(out, "out", &format!("a writable C-contiguous {} array of shape ({}, {}, {})", S::NAME, shape[0], shape[1], shape[2]), inputs)?;
    check_shape("out", o.shape(), &shape)?;
    Ok(o)
}

// ---------------------------------------------------------------- frames

fn frames_impl<S: Float>(
    py: Python<'_>,
    positions: &Bound<'_, PyAny>,
    uvs: &Bound<'_, PyAny>,
    indices: Option<&Bound<'_, PyAny>>,
    out: &Bound<'_, PyAny>,
    status: &Bound<'_, PyAny>,
    opts: BatchOptions,
) -> PyResult<()> {
    let input = Input::<S>::new(positions, uvs, indices)?;
    let (mesh, t) = input.view(py)?;
    let mut inputs = input.ranges();
    let mut o = out3::<S>(out, [t, 3, 3], &inputs)?;
    inputs.push(("out", byte_range(&o)));
    let mut st = status_array(status, t, &inputs)?;
    let flat = o.as_slice_mut().map_err(|_| value_error("out must be C-contiguous"))?;
    let m = flat.as_chunks_mut::<3>().0.as_chunks_mut::<3>().0;
    let opts = whole_call_stores(opts, core::mem::size_of_val(m));
    let mut s = vec![Status::OK; t];
    chunked(py, t, opts.threads, 1, |a, b| batch::frames_range(&mesh, &opts, a, &mut m[a..b], &mut s[a..b]).map(|_| ()))?.map_err(batch_error)?;
    write_status(&mut st, &s)
}

/// Frames `M` (or `B`) of every triangle into `out` `(T, 3, 3)` and their
/// SPEC §6 codes into `status` `(T,)`. See `texspace.frames`.
#[pyfunction]
#[pyo3(signature = (positions, uvs, indices, out, status, rule, depth, mode, threads))]
#[allow(clippy::too_many_arguments)]
fn frames(
    py: Python<'_>,
    positions: &Bound<'_, PyAny>,
    uvs: &Bound<'_, PyAny>,
    indices: Option<&Bound<'_, PyAny>>,
    out: &Bound<'_, PyAny>,
    status: &Bound<'_, PyAny>,
    rule: &Bound<'_, PyAny>,
    depth: &Bound<'_, PyAny>,
    mode: &str,
    threads: Option<&Bound<'_, PyAny>>,
) -> PyResult<()> {
    guard(|| {
        let opts = options(rule, depth, mode, threads)?;
        if is_f32(positions) {
            frames_impl::<f32>(py, positions, uvs, indices, out, status, opts)
        } else {
            frames_impl::<f64>(py, positions, uvs, indices, out, status, opts)
        }
    })
}

// ---------------------------------------------------------------- lights

#[allow(clippy::too_many_arguments)]
fn mesh_lights_impl<S: Float>(
    py: Python<'_>,
    positions: &Bound<'_, PyAny>,
    uvs: &Bound<'_, PyAny>,
    indices: Option<&Bound<'_, PyAny>>,
    lights: &Bound<'_, PyAny>,
    point: bool,
    out: &Bound<'_, PyAny>,
    status: &Bound<'_, PyAny>,
    opts: BatchOptions,
) -> PyResult<()> {
    let input = Input::<S>::new(positions, uvs, indices)?;
    let (mesh, t) = input.view(py)?;
    let name = if point { "points" } else { "directions" };
    let la: PyReadonlyArray2<S> = readonly(lights, name, &format!("a C-contiguous {} array of shape (N, 3)", S::NAME))?;
    let l = rows::<S, 3>(&la, name)?;
    if let Some(i) = first_non_finite(l) {
        return Err(non_finite_error(name, l, i));
    }
    if !point {
        if let Some(i) = l.iter().position(|r| r.iter().all(|v| v.to_f64() == 0.0)) {
            return Err(value_error(format!("directions row {i} is zero: a light direction must be non-zero")));
        }
    }
    let n = l.len();
    let mut inputs = input.ranges();
    inputs.push((name, byte_range(&la)));
    let mut o = out3::<S>(out, [t, n, 3], &inputs)?;
    inputs.push(("out", byte_range(&o)));
    let mut st = status_array(status, t, &inputs)?;
    let flat = o.as_slice_mut().map_err(|_| value_error("out must be C-contiguous"))?;
    let dst = flat.as_chunks_mut::<3>().0;
    let ls = if point { Lights::Point(l) } else { Lights::Directional(l) };
    let opts = whole_call_stores(opts, core::mem::size_of_val(dst));
    let mut s = vec![Status::OK; t];
    chunked(py, t, opts.threads, n.max(1), |a, b| batch::lights_range(&mesh, &opts, ls, a, &mut dst[a * n..b * n], &mut s[a..b]).map(|_| ()))?.map_err(batch_error)?;
    write_status(&mut st, &s)
}

/// Unit texture-space light directions of every triangle and light into
/// `out` `(T, N, 3)`, without materialising frames. See `texspace.mesh_lights`.
#[pyfunction]
#[pyo3(signature = (positions, uvs, indices, lights, point, out, status, rule, depth, mode, threads))]
#[allow(clippy::too_many_arguments)]
fn mesh_lights(
    py: Python<'_>,
    positions: &Bound<'_, PyAny>,
    uvs: &Bound<'_, PyAny>,
    indices: Option<&Bound<'_, PyAny>>,
    lights: &Bound<'_, PyAny>,
    point: bool,
    out: &Bound<'_, PyAny>,
    status: &Bound<'_, PyAny>,
    rule: &Bound<'_, PyAny>,
    depth: &Bound<'_, PyAny>,
    mode: &str,
    threads: Option<&Bound<'_, PyAny>>,
) -> PyResult<()> {
    guard(|| {
        let opts = options(rule, depth, mode, threads)?;
        if is_f32(positions) {
            mesh_lights_impl::<f32>(py, positions, uvs, indices, lights, point, out, status, opts)
        } else {
            mesh_lights_impl::<f64>(py, positions, uvs, indices, lights, point, out, status, opts)
        }
    })
}

fn transform_impl<S: Float>(py: Python<'_>, frames: &Bound<'_, PyAny>, directions: &Bound<'_, PyAny>, out: &Bound<'_, PyAny>) -> PyResult<()> {
    let fa: PyReadonlyArray3<S> = readonly(frames, "frames", &format!("a C-contiguous {} array of shape (T, 3, 3)", S::NAME))?;
    let shape = fa.shape();
    if shape.len() != 3 || shape[1] != 3 || shape[2] != 3 {
        return Err(value_error(format!("frames must have shape (T, 3, 3), got {shape:?}")));
    }
    let t = shape[0];
    let ff = fa.as_slice().map_err(|_| value_error("frames must be C-contiguous"))?;
    let m = ff.as_chunks::<3>().0;
    let da: PyReadonlyArray2<S> = readonly(directions, "directions", &format!("a C-contiguous {} array of shape (N, 3)", S::NAME))?;
    let l = rows::<S, 3>(&da, "directions")?;
    if let Some(i) = first_non_finite(l) {
        return Err(non_finite_error("directions", l, i));
    }
    if let Some(i) = l.iter().position(|r| r.iter().all(|v| v.to_f64() == 0.0)) {
        return Err(value_error(format!("directions row {i} is zero: a light direction must be non-zero")));
    }
    if let Some(i) = py.allow_threads(|| first_non_finite(m)) {
        return Err(value_error(format!("frames[{}] row {} is not finite; every value must be finite", i / 3, i % 3)));
    }
    let m = m.as_chunks::<3>().0;
    let n = l.len();
    let inputs = [("frames", byte_range(&fa)), ("directions", byte_range(&da))];
    let mut o = out3::<S>(out, [t, n, 3], &inputs)?;
    let flat = o.as_slice_mut().map_err(|_| value_error("out must be C-contiguous"))?;
    let dst = flat.as_chunks_mut::<3>().0;
    if n == 0 {
        return Ok(());
    }
    let r: Result<(), BatchError> = chunked(py, t, Some(1), n, |a, b| {
        for (mi, d) in m[a..b].iter().zip(dst[a * n..b * n].chunks_mut(n)) {
            texspace::kernel::lights_folded(mi, l, d);
        }
        Ok(())
    })?;
    r.map_err(batch_error)
}

/// `out[t, i] = normalise(frames[t] · directions[i])`. See `texspace.lights`.
#[pyfunction]
#[pyo3(signature = (frames, directions, out))]
fn transform_lights(py: Python<'_>, frames: &Bound<'_, PyAny>, directions: &Bound<'_, PyAny>, out: &Bound<'_, PyAny>) -> PyResult<()> {
    guard(|| {
        if frames.downcast::<numpy::PyArray3<f32>>().is_ok() {
            transform_impl::<f32>(py, frames, directions, out)
        } else {
            transform_impl::<f64>(py, frames, directions, out)
        }
    })
}

// ---------------------------------------------------------------- affine

#[allow(clippy::too_many_arguments)]
fn point_impl<S: Float>(
    py: Python<'_>,
    positions: &Bound<'_, PyAny>,
    uvs: &Bound<'_, PyAny>,
    indices: Option<&Bound<'_, PyAny>>,
    out: &Bound<'_, PyAny>,
    status: &Bound<'_, PyAny>,
    opts: BatchOptions,
    inverse_transpose: bool,
) -> PyResult<()> {
    let input = Input::<S>::new(positions, uvs, indices)?;
    let (mesh, t) = input.view(py)?;
    let mut inputs = input.ranges();
    let mut o = out3::<S>(out, [t, 4, 4], &inputs)?;
    inputs.push(("out", byte_range(&o)));
    let mut st = status_array(status, t, &inputs)?;
    let flat = o.as_slice_mut().map_err(|_| value_error("out must be C-contiguous"))?;
    let dst: &mut [Mat4<S>] = flat.as_chunks_mut::<4>().0.as_chunks_mut::<4>().0;
    let mut s = vec![Status::OK; t];
    chunked(py, t, opts.threads, 2, |a, b| {
        texspace::batch::point_matrices(&sub_mesh(&mesh, a, b), &opts, inverse_transpose, &mut dst[a..b], &mut s[a..b]).map(|_| ()).map_err(|e| shifted(e, a))
    })?
    .map_err(batch_error)?;
    write_status(&mut st, &s)
}

/// `A` of Eq. 5 (or `(A⁻¹)ᵀ`) of every triangle into `out` `(T, 4, 4)`.
/// See `texspace.point_matrices`.
#[pyfunction]
#[pyo3(signature = (positions, uvs, indices, out, status, rule, depth, inverse_transpose, threads))]
#[allow(clippy::too_many_arguments)]
fn point_matrices(
    py: Python<'_>,
    positions: &Bound<'_, PyAny>,
    uvs: &Bound<'_, PyAny>,
    indices: Option<&Bound<'_, PyAny>>,
    out: &Bound<'_, PyAny>,
    status: &Bound<'_, PyAny>,
    rule: &Bound<'_, PyAny>,
    depth: &Bound<'_, PyAny>,
    inverse_transpose: bool,
    threads: Option<&Bound<'_, PyAny>>,
) -> PyResult<()> {
    guard(|| {
        let opts = options(rule, depth, "direction", threads)?;
        if is_f32(positions) {
            point_impl::<f32>(py, positions, uvs, indices, out, status, opts, inverse_transpose)
        } else {
            point_impl::<f64>(py, positions, uvs, indices, out, status, opts, inverse_transpose)
        }
    })
}

// ---------------------------------------------------------------- analysis

fn analyze_impl<'py, S: Float>(
    py: Python<'py>,
    positions: &Bound<'py, PyAny>,
    uvs: &Bound<'py, PyAny>,
    indices: Option<&Bound<'py, PyAny>>,
    tol: f64,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let input = Input::<S>::new(positions, uvs, indices)?;
    let (mesh, t) = input.view(py)?;
    let mut all = Vec::new();
    all.try_reserve_exact(t).map_err(|_| pyo3::exceptions::PyMemoryError::new_err(format!("analyze: cannot allocate the analysis of {t} triangles")))?;
    chunked(py, t, threads, 4, |a, b| {
        all.extend(analyze_all(&sub_mesh(&mesh, a, b), tol, threads).map_err(|e| shifted(e, a))?);
        Ok::<(), BatchError>(())
    })?
    .map_err(batch_error)?;
    let d = PyDict::new(py);
    macro_rules! column {
        ($name:literal, $f:expr) => {
            d.set_item($name, PyArray1::from_vec(py, all.iter().map($f).collect::<Vec<_>>()))?;
        };
    }
    macro_rules! vectors {
        ($name:literal, $w:literal, $f:expr) => {
            let v: Vec<S> = all.iter().flat_map($f).collect();
            d.set_item($name, PyArray1::from_vec(py, v).reshape([t, $w])?)?;
        };
    }
    column!("delta", |a| a.delta);
    column!("normal_length", |a| a.normal_length);
    column!("h", |a| a.h);
    column!("x", |a| a.x);
    column!("r", |a| a.r);
    column!("l0", |a| a.l0);
    column!("l1", |a| a.l1);
    column!("anisotropy", |a| a.anisotropy);
    column!("scale_isotropic", |a| a.normal_scales.isotropic);
    column!("scale_lower", |a| a.normal_scales.lower);
    column!("scale_upper", |a| a.normal_scales.upper);
    column!("scale_arithmetic", |a| a.normal_scales.arithmetic);
    column!("scale_geometric", |a| a.normal_scales.geometric);
    column!("scale_harmonic", |a| a.normal_scales.harmonic);
    column!("scale_estimate", |a| a.normal_scales.estimate);
    vectors!("major_axis", 2, |a| a.major_axis);
    vectors!("minor_axis", 2, |a| a.minor_axis);
    vectors!("major_axis_positional", 3, |a| a.major_axis_positional);
    vectors!("minor_axis_positional", 3, |a| a.minor_axis_positional);
    column!("isotropic", |a| a.isotropic);
    column!("mirrored", |a| a.mirrored);
    column!("status", |a| a.status.0);
    Ok(d)
}

/// Everything `texspace::analyze` derives, per triangle, as a dict of
/// arrays. See `texspace.analyze`.
#[pyfunction]
#[pyo3(signature = (positions, uvs, indices, tol, threads))]
fn analyze<'py>(
    py: Python<'py>,
    positions: &Bound<'py, PyAny>,
    uvs: &Bound<'py, PyAny>,
    indices: Option<&Bound<'py, PyAny>>,
    tol: &Bound<'py, PyAny>,
    threads: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let tol = args::number(tol, "tol", "a finite number >= 0")?;
        if !(tol.is_finite() && tol >= 0.0) {
            return Err(value_error(format!("tol must be a finite number >= 0, got {tol}")));
        }
        let threads = parse_threads(threads)?;
        if is_f32(positions) {
            analyze_impl::<f32>(py, positions, uvs, indices, tol, threads)
        } else {
            analyze_impl::<f64>(py, positions, uvs, indices, tol, threads)
        }
    })
}

/// The canonical spelling of a rule (`"estimate"`, …) or the fixed value
/// as a float: lets the Python half validate `rule` before allocating.
#[pyfunction]
fn normalize_rule(py: Python<'_>, rule: &Bound<'_, PyAny>) -> PyResult<PyObject> {
    guard(|| {
        Ok(match args::parse_rule(rule)? {
            NormalScale::Fixed(k) => k.into_pyobject(py)?.into_any().unbind(),
            r => r.name().into_pyobject(py)?.into_any().unbind(),
        })
    })
}

/// The native module.
#[pymodule]
fn _texspace(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(frames, m)?)?;
    m.add_function(wrap_pyfunction!(mesh_lights, m)?)?;
    m.add_function(wrap_pyfunction!(transform_lights, m)?)?;
    m.add_function(wrap_pyfunction!(point_matrices, m)?)?;
    m.add_function(wrap_pyfunction!(analyze, m)?)?;
    m.add_function(wrap_pyfunction!(normalize_rule, m)?)?;
    m.add_function(wrap_pyfunction!(per_vertex::vertex_frames, m)?)?;
    m.add_function(wrap_pyfunction!(per_vertex::mikktspace_tangents, m)?)?;
    textures::register(m)?;
    m.add("ISOTROPY_TOLERANCE", texspace::ISOTROPY_TOLERANCE)?;
    m.add("RULES", PyTuple::new(m.py(), NormalScale::NAMED.iter().map(|r| r.name()))?)?;
    Ok(())
}
