//! Turning Python arguments into what the crate takes, and back: parsing of
//! the scalar options, borrowing NumPy buffers (read-only inputs, writable
//! outputs checked against every input's memory), errors with the
//! argument's name, the panic guard and the chunked, interruptible run.
//!
//! No panic may reach Python (it would surface as `PanicException`, a
//! `BaseException` that `except Exception` misses): every entry point runs
//! in [`guard`], and nothing here unwraps.

use numpy::ndarray::Dimension;
use numpy::{BorrowError, Element, PyArray, PyArrayMethods, PyReadonlyArray, PyReadwriteArray, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat, PyInt, PyString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use texspace::{BatchError, BatchOptions, FrameOptions, Mode, NormalScale, Real, Status};

pub fn value_error(msg: impl Into<String>) -> PyErr {
    PyValueError::new_err(msg.into())
}

/// `BatchError` as the Python exception SPEC §6 asks for.
pub fn batch_error(e: BatchError) -> PyErr {
    match e {
        BatchError::IndexOutOfRange { triangle, corner, index, vertices } => value_error(index_message(triangle, corner, index as i128, vertices)),
        BatchError::ThreadPool(_) => PyRuntimeError::new_err(e.to_string()),
        other => value_error(other.to_string()),
    }
}

/// The one wording of an out-of-range index (the Python half uses the same).
pub fn index_message(triangle: usize, corner: usize, index: i128, vertices: usize) -> String {
    format!("indices[{triangle}, {corner}] = {index} is out of range: triangle {triangle}, corner {corner} must index one of the {vertices} vertices (0 <= index < {vertices})")
}

/// Run an entry point; a panic (a bug, never expected) becomes a
/// `RuntimeError`, an `Exception` subclass, instead of `PanicException`.
pub fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(p) => {
            let what = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(PyRuntimeError::new_err(format!("texspace internal error (please report it): {what}")))
        }
    }
}

/// True for Python's `bool` and NumPy's `bool_` (which would otherwise pass
/// as the numbers 0 and 1).
fn is_bool(obj: &Bound<'_, PyAny>) -> bool {
    obj.is_instance_of::<PyBool>() || obj.get_type().name().map(|n| n.to_cow().map(|s| s == "bool_" || s == "bool").unwrap_or(false)).unwrap_or(false)
}

/// A real number argument (not a bool, not a string).
pub fn number(obj: &Bound<'_, PyAny>, name: &str, what: &str) -> PyResult<f64> {
    let numeric = obj.is_instance_of::<PyFloat>() || obj.is_instance_of::<PyInt>() || obj.hasattr("__float__")?;
    if is_bool(obj) || !numeric || obj.is_instance_of::<PyString>() {
        return Err(PyTypeError::new_err(format!("{name} must be {what}, got {}", obj.get_type().name()?)));
    }
    obj.extract::<f64>().map_err(|_| PyTypeError::new_err(format!("{name} must be {what}, got {}", describe(obj))))
}

/// Parse `rule`: a name of SPEC §4's table or a positive finite number.
pub fn parse_rule(rule: &Bound<'_, PyAny>) -> PyResult<NormalScale> {
    if let Ok(s) = rule.downcast::<PyString>() {
        let s = s.to_cow()?;
        return s.parse::<NormalScale>().map_err(|e| value_error(format!("rule: {e}")));
    }
    let is_number = rule.is_instance_of::<PyFloat>() || rule.is_instance_of::<PyInt>() || rule.hasattr("__float__")?;
    if is_number && !is_bool(rule) {
        let k: f64 = rule.extract()?;
        if k.is_finite() && k > 0.0 {
            return Ok(NormalScale::Fixed(k));
        }
        return Err(value_error(format!("rule: a fixed normal scale must be positive and finite, got {k}")));
    }
    Err(PyTypeError::new_err(format!("rule must be a rule name (str) or a positive number, got {}", rule.get_type().name()?)))
}

pub fn parse_mode(mode: &str) -> PyResult<Mode> {
    match mode.trim().to_ascii_lowercase().as_str() {
        "direction" => Ok(Mode::Direction),
        "vector" => Ok(Mode::Vector),
        _ => Err(value_error(format!("mode must be \"direction\" (M, the paper's matrix) or \"vector\" (B), got {mode:?}"))),
    }
}

/// `threads`: `None` or an int ≥ 1 (a bool is refused).
pub fn parse_threads(threads: Option<&Bound<'_, PyAny>>) -> PyResult<Option<usize>> {
    let Some(t) = threads else { return Ok(None) };
    if t.is_none() {
        return Ok(None);
    }
    if is_bool(t) || !t.is_instance_of::<PyInt>() && !t.hasattr("__index__")? {
        return Err(PyTypeError::new_err(format!("threads must be an int or None, got {}", t.get_type().name()?)));
    }
    match t.extract::<i64>() {
        Ok(n) if n >= 1 => Ok(Some(n as usize)),
        Ok(n) => Err(value_error(format!("threads must be at least 1 (or None for all cores), got {n}"))),
        Err(_) => Err(value_error("threads must be at least 1 (or None for all cores)")),
    }
}

/// `depth`: a positive finite number (a bool is refused).
pub fn parse_depth(depth: &Bound<'_, PyAny>) -> PyResult<f64> {
    let d = number(depth, "depth", "a positive number")?;
    if !(d.is_finite() && d > 0.0) {
        return Err(value_error(format!("depth must be a positive finite number, got {d}")));
    }
    Ok(d)
}

pub fn options(rule: &Bound<'_, PyAny>, depth: &Bound<'_, PyAny>, mode: &str, threads: Option<&Bound<'_, PyAny>>) -> PyResult<BatchOptions> {
    let frame = FrameOptions { rule: parse_rule(rule)?, depth: parse_depth(depth)?, mode: parse_mode(mode)? };
    Ok(BatchOptions { frame, threads: parse_threads(threads)?, ..Default::default() })
}

pub fn describe(obj: &Bound<'_, PyAny>) -> String {
    match obj.downcast::<numpy::PyUntypedArray>() {
        Ok(a) => format!(
            "a {} array of shape {:?}{}{}",
            a.dtype(),
            a.shape(),
            if a.is_c_contiguous() { "" } else { ", not C-contiguous" },
            if readonly_flag(a) { ", read-only" } else { "" }
        ),
        Err(_) => obj.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "an object".into()),
    }
}

fn readonly_flag(a: &Bound<'_, numpy::PyUntypedArray>) -> bool {
    a.getattr("flags").and_then(|f| f.getattr("writeable")).and_then(|w| w.extract::<bool>()).map(|w| !w).unwrap_or(false)
}

/// The byte range `[lo, hi)` an array's elements occupy (empty for an
/// empty array).
pub fn byte_range<T: Element, D: Dimension>(a: &Bound<'_, PyArray<T, D>>) -> (usize, usize) {
    let shape = a.shape();
    if shape.contains(&0) {
        return (0, 0);
    }
    let base = a.data() as usize as i128;
    let (mut lo, mut hi) = (base, base + core::mem::size_of::<T>() as i128);
    for (&n, &s) in shape.iter().zip(a.strides()) {
        let reach = (n as i128 - 1) * s as i128;
        if reach < 0 {
            lo += reach;
        } else {
            hi += reach;
        }
    }
    (lo.max(0) as usize, hi.max(0) as usize)
}

fn overlap(a: (usize, usize), b: (usize, usize)) -> bool {
    a.0 < a.1 && b.0 < b.1 && a.0 < b.1 && b.0 < a.1
}

/// Borrow an input read-only. A wrong type or dtype is a `TypeError`; an
/// array that another call is writing right now (an `out=` of a call
/// running in another thread) is a `ValueError` naming the argument.
pub fn readonly<'py, T: Element, D: Dimension>(obj: &Bound<'py, PyAny>, name: &str, what: &str) -> PyResult<PyReadonlyArray<'py, T, D>> {
    let a = obj.downcast::<PyArray<T, D>>().map_err(|_| PyTypeError::new_err(format!("{name} must be {what}, got {}", describe(obj))))?;
    a.try_readonly().map_err(|_| {
        value_error(format!("{name} is being written by another texspace call (it is the out= of a call running in another thread); pass a copy or wait for that call"))
    })
}

/// Borrow an output for writing. It must not share memory with any of
/// `inputs` (name, byte range): that is a `ValueError` naming both. An
/// output that another call is using (one `out=` shared by calls in several
/// threads) is a `ValueError` too, never a panic.
pub fn writable<'py, T: Element, D: Dimension>(obj: &Bound<'py, PyAny>, name: &str, what: &str, inputs: &[(&str, (usize, usize))]) -> PyResult<PyReadwriteArray<'py, T, D>> {
    let a = obj.downcast::<PyArray<T, D>>().map_err(|_| value_error(format!("{name} must be {what}, got {}", describe(obj))))?;
    let mine = byte_range(a);
    if let Some((input, _)) = inputs.iter().find(|(_, r)| overlap(mine, *r)) {
        return Err(value_error(format!("{name} overlaps {input}: an output must not share memory with an input (pass a separate array, or a copy of the input)")));
    }
    a.try_readwrite().map_err(|e| match e {
        BorrowError::NotWriteable => value_error(format!("{name} must be {what}, got {}", describe(obj))),
        _ => value_error(format!("{name} is in use by another texspace call (one {name}= array shared by calls running in several threads); give each call its own array")),
    })
}

pub fn check_shape(name: &str, got: &[usize], want: &[usize]) -> PyResult<()> {
    if got != want {
        return Err(value_error(format!("{name} must have shape {want:?}, got {got:?}")));
    }
    Ok(())
}

/// The first row holding a NaN or an infinity.
pub fn first_non_finite<S: Real, const W: usize>(rows: &[[S; W]]) -> Option<usize> {
    rows.iter().position(|r| !r.iter().all(|v| v.to_f64().is_finite()))
}

pub fn non_finite_error<S: Real, const W: usize>(name: &str, rows: &[[S; W]], i: usize) -> PyErr {
    // Python's spelling of the values (nan, inf, -inf, 0.0).
    let py = |v: f64| match v {
        v if v.is_nan() => "nan".to_string(),
        v if v.is_infinite() => (if v > 0.0 { "inf" } else { "-inf" }).to_string(),
        v => format!("{v:?}"),
    };
    let r: Vec<String> = rows.get(i).map(|row| row.iter().map(|v| py(v.to_f64())).collect()).unwrap_or_default();
    value_error(format!("{name} row {i} is not finite: ({}); every value must be finite (SPEC §6)", r.join(", ")))
}

pub fn write_status(dst: &mut PyReadwriteArray<'_, u8, numpy::Ix1>, src: &[Status]) -> PyResult<()> {
    let d = dst.as_slice_mut().map_err(|_| value_error("status must be C-contiguous"))?;
    for (d, s) in d.iter_mut().zip(src) {
        *d = s.0;
    }
    Ok(())
}

/// Triangles per thread in one stretch of work between two checks for
/// signals: about 40 ms on one core, so Ctrl-C is honoured well within
/// 0.2 s.
const CHUNK_PER_THREAD: usize = 1 << 19;

/// Run `work(first, end)` over consecutive ranges of the `total` items,
/// each with the GIL released, checking for signals (Ctrl-C) between them:
/// a pending `KeyboardInterrupt` ends the call. `per_item` scales the range
/// length for work heavier than a frame per item.
pub fn chunked<E: Send>(py: Python<'_>, total: usize, threads: Option<usize>, divisor: usize, mut work: impl FnMut(usize, usize) -> Result<(), E> + Send) -> PyResult<Result<(), E>> {
    let cores = threads.unwrap_or_else(|| std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)).max(1);
    let per = (CHUNK_PER_THREAD.saturating_mul(cores) / divisor.max(1)).max(1);
    let mut first = 0;
    while first < total {
        let end = total.min(first.saturating_add(per));
        let r = py.allow_threads(|| work(first, end));
        if r.is_err() {
            return Ok(r);
        }
        first = end;
        if first < total {
            py.check_signals()?;
        }
    }
    Ok(Ok(()))
}
