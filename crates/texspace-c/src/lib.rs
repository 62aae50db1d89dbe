//! # texspace-c
//!
//! The texspace core behind a C ABI: the functions declared in
//! `include/texspace.h`, built as `libtexspace.so` and `libtexspace.a`.
//! Each function checks every argument before it writes anything (NULL
//! pointers, strides, counts, indices, non-finite coordinates, options),
//! gathers interleaved or misaligned vertex arrays into the core's packed
//! layout (packed, aligned ones are used in place), and then calls the
//! core's batch driver, so the results are the Rust core's bit for bit
//! (SIMD lanes included). No panic crosses the boundary: a failure returns a
//! negative `TEXSPACE_ERROR_*` code and leaves a message for
//! `texspace_last_error()`.
//!
//! Conventions are the core's (README): row-major `M`, `L'' = M·L`, the
//! positional normal maps to `+u`, texture coordinates used as given.

mod error;
mod input;
mod scan;
#[cfg(test)]
mod tests;

use core::ffi::{c_char, c_int};
use error::*;
pub use input::texspace_options;
use input::Output;
use scan::Coord;
use texspace_core::{batch, vertex, BatchError, Lights, MeshView, Mode, Status, Summary, VertexStatus};

fn core_error(e: BatchError) -> Error {
    let code = match e {
        BatchError::IndexOutOfRange { .. } => TEXSPACE_ERROR_INDEX_OUT_OF_RANGE,
        BatchError::BadParameter(_) | BatchError::LengthMismatch { .. } | BatchError::SoupLength { .. } => {
            TEXSPACE_ERROR_BAD_ARGUMENT
        }
        BatchError::OutputLength { .. } | BatchError::ThreadPool(_) => TEXSPACE_ERROR_INTERNAL,
    };
    Error::new(code, e.to_string())
}

/// The mesh arguments of a call, as the caller passed them.
struct MeshArgs<S> {
    indices: *const u32,
    triangle_count: usize,
    positions: *const S,
    position_stride: usize,
    uvs: *const S,
    uv_stride: usize,
    vertex_count: usize,
}

/// The checked inputs of one mesh call, borrowed or gathered.
struct Mesh<'a, S: Coord> {
    positions: input::Rows<'a, S, 3>,
    uvs: input::Rows<'a, S, 2>,
    indices: Option<std::borrow::Cow<'a, [[u32; 3]]>>,
}

impl<S: Coord> Mesh<'_, S> {
    /// # Safety
    /// The pointers as the header's contract for the mesh arguments says.
    unsafe fn new(m: &MeshArgs<S>, call: &input::Call) -> Result<Self, Error> {
        let parallel = scan::parallel_scans(call.batch.threads);
        let check = call.scans();
        let indices = input::triangles(m.indices, m.triangle_count, m.vertex_count, parallel, check)?;
        let positions = input::rows(
            m.positions, m.position_stride, m.vertex_count, "positions", "position_stride", "vertex", parallel, check,
        )?;
        let uvs = input::rows(m.uvs, m.uv_stride, m.vertex_count, "uvs", "uv_stride", "vertex", parallel, check)?;
        Ok(Mesh { positions, uvs, indices })
    }
    fn view(&self) -> MeshView<'_, S> {
        MeshView { positions: &self.positions, uvs: &self.uvs, indices: self.indices.as_deref() }
    }
}

/// One batch call: the outputs (`len` elements of `T` at `out`, named
/// `what`; the status), then the mesh, are checked before `compute` writes.
unsafe fn batch_call<S: Coord, T: Copy + Default>(
    out: *mut S,
    len: usize,
    what: &str,
    status: *mut u8,
    m: &MeshArgs<S>,
    call: &input::Call,
    compute: impl FnOnce(&MeshView<S>, &mut [T], &mut [Status]) -> Result<Summary, BatchError>,
) -> Result<(), Error> {
    let mut o = Output::<T>::new(out.cast(), len, what, false)?;
    let mut st = Output::<Status>::new(status.cast(), m.triangle_count, "status", true)?;
    let mesh = Mesh::new(m, call)?;
    compute(&mesh.view(), o.slice(), st.slice()).map_err(core_error)?;
    o.finish();
    st.finish();
    Ok(())
}

unsafe fn frames<S: Coord>(out: *mut S, status: *mut u8, m: MeshArgs<S>, options: *const texspace_options) -> Result<(), Error> {
    let call = input::options(options)?;
    let opts = call.batch;
    batch_call::<S, [[S; 3]; 3]>(out, m.triangle_count, "frames", status, &m, &call, |mesh, o, st| {
        batch::frames(mesh, &opts, o, st)
    })
}

unsafe fn lights<S: Coord>(
    out: *mut S,
    status: *mut u8,
    lights: *const S,
    light_count: usize,
    point_lights: c_int,
    m: MeshArgs<S>,
    options: *const texspace_options,
) -> Result<(), Error> {
    let call = input::options(options)?;
    let opts = call.batch;
    let point = point_lights != 0;
    let t = m.triangle_count;
    let n = t.checked_mul(light_count).ok_or_else(|| {
        Error::new(TEXSPACE_ERROR_BAD_ARGUMENT, format!("directions: {t} triangles times {light_count} lights overflows"))
    })?;
    let list = input::lights(lights, light_count, point)?;
    let l = if point { Lights::Point(&list) } else { Lights::Directional(&list) };
    batch_call::<S, [S; 3]>(out, n, "directions", status, &m, &call, |mesh, o, st| batch::lights(mesh, &opts, l, o, st))
}

unsafe fn affine<S: Coord>(
    out: *mut S,
    status: *mut u8,
    inverse_transpose: c_int,
    m: MeshArgs<S>,
    options: *const texspace_options,
) -> Result<(), Error> {
    let call = input::options(options)?;
    let opts = call.batch;
    batch_call::<S, [[S; 4]; 4]>(out, m.triangle_count, "matrices", status, &m, &call, |mesh, o, st| {
        batch::point_matrices(mesh, &opts, inverse_transpose != 0, o, st)
    })
}

unsafe fn vertex_frames<S: Coord>(
    out: *mut S,
    vertex_status: *mut u8,
    remap: *mut u32,
    vertex_indices: *mut u32,
    vertex_count_out: *mut usize,
    m: MeshArgs<S>,
    options: *const texspace_options,
) -> Result<(), Error> {
    let call = input::options(options)?;
    let opts = call.batch;
    if opts.frame.mode != Mode::Direction {
        return Err(Error::new(
            TEXSPACE_ERROR_BAD_OPTION,
            "options->mode is TEXSPACE_MODE_VECTOR: per-vertex frames average the rows of M (TEXSPACE_MODE_DIRECTION); \
             the rows of B are gradients, kept per triangle",
        ));
    }
    if vertex_count_out.is_null() {
        return Err(Error::new(TEXSPACE_ERROR_NULL, "out_vertex_count is NULL"));
    }
    // An input vertex splits into one output vertex per connected fan of one
    // sign of Δ (and per side of a hard edge), and unused vertices are
    // dropped: at most one output vertex per corner.
    let cap = m.triangle_count.checked_mul(3).ok_or_else(|| {
        Error::new(TEXSPACE_ERROR_BAD_ARGUMENT, format!("triangle_count {} overflows", m.triangle_count))
    })?;
    let t = m.triangle_count;
    let mut f = Output::<[[S; 3]; 3]>::new(out.cast(), cap, "frames", false)?;
    let mut st = Output::<VertexStatus>::new(vertex_status.cast(), cap, "vertex_status", true)?;
    let mut rm = Output::<u32>::new(remap, cap, "remap", true)?;
    let mut ix = Output::<[u32; 3]>::new(vertex_indices.cast(), t, "vertex_indices", true)?;
    let mesh = Mesh::new(&m, &call)?;
    let (v, _) = vertex::vertex_frames(&mesh.view(), None, &opts).map_err(core_error)?;
    let n = v.len();
    if n > cap || v.indices.len() != t {
        return Err(Error::new(TEXSPACE_ERROR_INTERNAL, format!("{n} output vertices for {} input vertices", m.vertex_count)));
    }
    for (i, o) in f.slice()[..n].iter_mut().enumerate() {
        *o = v.matrix(i);
    }
    st.slice()[..n].copy_from_slice(&v.status);
    rm.slice()[..n].copy_from_slice(&v.remap);
    ix.slice().copy_from_slice(&v.indices);
    f.finish_first(n);
    st.finish_first(n);
    rm.finish_first(n);
    ix.finish();
    *vertex_count_out = n;
    Ok(())
}

/// Per-vertex frames of one precision (see `texspace.h`).
macro_rules! exported_vertex {
    ($s:ty, $name:ident) => {
        /// Per-vertex frames (see `texspace.h`).
        ///
        /// # Safety
        /// The pointer arguments as `texspace.h` documents them.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(
            frames_out: *mut $s,
            vertex_status: *mut u8,
            remap: *mut u32,
            vertex_indices: *mut u32,
            out_vertex_count: *mut usize,
            indices: *const u32,
            triangle_count: usize,
            positions: *const $s,
            position_stride: usize,
            uvs: *const $s,
            uv_stride: usize,
            vertex_count: usize,
            options: *const texspace_options,
        ) -> c_int {
            let m = MeshArgs { indices, triangle_count, positions, position_stride, uvs, uv_stride, vertex_count };
            guard(stringify!($name), || {
                vertex_frames(frames_out, vertex_status, remap, vertex_indices, out_vertex_count, m, options)
            })
        }
    };
}

exported_vertex!(f32, texspace_vertex_frames_f32);
exported_vertex!(f64, texspace_vertex_frames_f64);

/// Fills `options` with the defaults (see `texspace.h`). NULL: nothing.
///
/// # Safety
/// `options` is NULL or valid for writing one `texspace_options`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn texspace_options_default(options: *mut texspace_options) {
    if !options.is_null() {
        core::ptr::write_unaligned(options, texspace_options::default());
    }
}

/// The exported entry points of one precision: frames, lights and the
/// affine forms over `$s`, each running its generic body in [`guard`].
macro_rules! exported {
    ($s:ty, $frames:ident, $lights:ident, $affine:ident) => {
        /// Per-triangle frames (see `texspace.h`).
        ///
        /// # Safety
        /// The pointer arguments as `texspace.h` documents them.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $frames(
            frames_out: *mut $s,
            status: *mut u8,
            indices: *const u32,
            triangle_count: usize,
            positions: *const $s,
            position_stride: usize,
            uvs: *const $s,
            uv_stride: usize,
            vertex_count: usize,
            options: *const texspace_options,
        ) -> c_int {
            let m = MeshArgs { indices, triangle_count, positions, position_stride, uvs, uv_stride, vertex_count };
            guard(stringify!($frames), || frames(frames_out, status, m, options))
        }

        /// Texture-space light directions (see `texspace.h`).
        ///
        /// # Safety
        /// The pointer arguments as `texspace.h` documents them.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $lights(
            directions: *mut $s,
            status: *mut u8,
            lights_in: *const $s,
            light_count: usize,
            point_lights: c_int,
            indices: *const u32,
            triangle_count: usize,
            positions: *const $s,
            position_stride: usize,
            uvs: *const $s,
            uv_stride: usize,
            vertex_count: usize,
            options: *const texspace_options,
        ) -> c_int {
            let m = MeshArgs { indices, triangle_count, positions, position_stride, uvs, uv_stride, vertex_count };
            guard(stringify!($lights), || lights(directions, status, lights_in, light_count, point_lights, m, options))
        }

        /// The 4×4 affine forms `A` or `(A⁻¹)ᵀ` (see `texspace.h`).
        ///
        /// # Safety
        /// The pointer arguments as `texspace.h` documents them.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $affine(
            matrices: *mut $s,
            status: *mut u8,
            inverse_transpose: c_int,
            indices: *const u32,
            triangle_count: usize,
            positions: *const $s,
            position_stride: usize,
            uvs: *const $s,
            uv_stride: usize,
            vertex_count: usize,
            options: *const texspace_options,
        ) -> c_int {
            let m = MeshArgs { indices, triangle_count, positions, position_stride, uvs, uv_stride, vertex_count };
            guard(stringify!($affine), || affine(matrices, status, inverse_transpose, m, options))
        }
    };
}

exported!(f32, texspace_frames_f32, texspace_lights_f32, texspace_affine_f32);
exported!(f64, texspace_frames_f64, texspace_lights_f64, texspace_affine_f64);

/// The message of this thread's last failed call ("" before any).
#[unsafe(no_mangle)]
pub extern "C" fn texspace_last_error() -> *const c_char {
    error::last_error()
}

static VERSION: &str = concat!(env!("CARGO_PKG_VERSION"), "\0");

/// The library's version, `"MAJOR.MINOR.PATCH"`.
#[unsafe(no_mangle)]
pub extern "C" fn texspace_version() -> *const c_char {
    VERSION.as_ptr().cast()
}

/// Status names, the core's (`Status::name`), NUL-terminated.
static STATUS_NAMES: [(u8, &str); 7] = [
    (0, "ok\0"),
    (1, "degenerate positions\0"),
    (2, "degenerate uvs\0"),
    (3, "degenerate positions and uvs\0"),
    (4, "non-finite input\0"),
    (8, "out of range\0"),
    (u8::MAX, "invalid status\0"),
];

/// A short name for a status code (SPEC §6); "invalid status" for others.
#[unsafe(no_mangle)]
pub extern "C" fn texspace_status_name(status: u32) -> *const c_char {
    let s = STATUS_NAMES
        .iter()
        .find(|(c, _)| *c as u32 == status && *c != u8::MAX)
        .unwrap_or(&STATUS_NAMES[6]);
    s.1.as_ptr().cast()
}
