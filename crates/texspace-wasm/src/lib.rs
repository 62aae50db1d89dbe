//! # texspace-wasm
//!
//! The texspace core (f32, one thread) behind a plain C ABI over linear
//! memory, compiled to `wasm32-unknown-unknown` for the npm package
//! `web/texspace` — twice: a scalar build, and one with
//! `-C target-feature=+simd128` that the package picks where the engine
//! validates it (both give the same bits; `web/texspace/test`). No
//! wasm-bindgen: the JavaScript side allocates buffers with [`ts_alloc`],
//! copies typed arrays in once, calls [`ts_frames`], [`ts_lights`] or
//! [`ts_vertex_frames`], copies the results out once and frees the buffers
//! with [`ts_free`]. A call that fails returns a non-zero code and leaves a
//! UTF-8 message at [`ts_error_ptr`] / [`ts_error_len`].
//!
//! Every check that reads the whole mesh happens here, not in JavaScript:
//! indices against the vertex count (the core's own check; 16-bit, 8-bit
//! and signed 32-bit indices are widened and checked in one pass), and
//! non-finite coordinates, which cost nothing on good input: the core marks
//! a triangle with a non-finite corner (status 4), and only when the
//! summary counts one is the mesh scanned for the vertex to name.
//!
//! The safe functions [`frames`], [`lights`] and [`vertex_frames`] take flat
//! slices (the layout the JavaScript typed arrays have) and are what the ABI
//! functions call. Conventions are the core's (README): row-major `M`,
//! `L'' = M·L`, the positional normal maps to `+u`, texture coordinates used
//! as given.

use std::borrow::Cow;
use std::sync::Mutex;

#[cfg(feature = "textures")]
pub mod textures;

use texspace::{batch, BatchOptions, FrameOptions, Lights, MeshView, Mode, NormalScale, Status, Summary, VertexFrames};

mod rescale;
mod slot;
pub use slot::VertexSlot;
pub use rescale::{vertex_scale_table, COLUMNS as SCALE_COLUMNS};

/// Rule codes of the ABI, in the order of SPEC §4's table; [`RULE_FIXED`]
/// takes its value from the `rule_k` argument.
pub const RULES: [NormalScale; 7] = NormalScale::NAMED;
/// The rule code for a fixed `b/a`.
pub const RULE_FIXED: u32 = 7;

/// Frame options from ABI arguments: `rule` (0..=6 as [`RULES`], 7 fixed
/// with `rule_k`), `depth`, `mode` (0 direction `M`, 1 vector `B`).
pub fn options(rule: u32, rule_k: f64, depth: f64, mode: u32) -> Result<FrameOptions, String> {
    let rule = match rule {
        r if (r as usize) < RULES.len() => RULES[r as usize],
        RULE_FIXED => NormalScale::Fixed(rule_k),
        r => return Err(format!("unknown rule code {r}")),
    };
    let mode = match mode {
        0 => Mode::Direction,
        1 => Mode::Vector,
        m => return Err(format!("unknown mode code {m}")),
    };
    Ok(FrameOptions { rule, depth, mode })
}

/// The index array as JavaScript passed it: its element type is kept, and
/// anything but `u32` is widened (and checked) here.
#[derive(Clone, Copy, Debug)]
pub enum Indices<'a> {
    /// A soup: consecutive vertex triples.
    None,
    U32(&'a [u32]),
    U16(&'a [u16]),
    U8(&'a [u8]),
    I32(&'a [i32]),
}

/// ABI codes of [`Indices`]: 0 none, 1 u32, 2 u16, 3 u8, 4 i32.
pub const INDEX_KINDS: [&str; 5] = ["none", "u32", "u16", "u8", "i32"];

impl<'a> Indices<'a> {
    fn len(&self) -> usize {
        match self {
            Indices::None => 0,
            Indices::U32(a) => a.len(),
            Indices::U16(a) => a.len(),
            Indices::U8(a) => a.len(),
            Indices::I32(a) => a.len(),
        }
    }

    /// `u32` indices, borrowed when they are `u32` already, else widened
    /// with every index checked against `vertices` (the core checks `u32`).
    fn widen(self, vertices: usize) -> Result<Option<Cow<'a, [u32]>>, String> {
        fn wide<T: Copy>(a: &[T], vertices: usize, to: impl Fn(T) -> i64) -> Result<Cow<'static, [u32]>, String> {
            let mut out = Vec::with_capacity(a.len());
            for (i, &x) in a.iter().enumerate() {
                let ix = to(x);
                if ix < 0 || ix >= vertices as i64 {
                    return Err(index_error(i, ix, vertices));
                }
                out.push(ix as u32);
            }
            Ok(Cow::Owned(out))
        }
        Ok(match self {
            Indices::None => None,
            Indices::U32(a) => Some(Cow::Borrowed(a)),
            Indices::U16(a) => Some(wide(a, vertices, i64::from)?),
            Indices::U8(a) => Some(wide(a, vertices, i64::from)?),
            Indices::I32(a) => Some(wide(a, vertices, i64::from)?),
        })
    }
}

fn index_error(i: usize, ix: i64, vertices: usize) -> String {
    format!(
        "triangle {}, corner {}: vertex index {ix} is out of range (there are {vertices} vertices)",
        i / 3,
        i % 3
    )
}

fn as_rows<'a, const N: usize>(flat: &'a [f32], what: &str, per: &str) -> Result<&'a [[f32; N]], String> {
    if !flat.len().is_multiple_of(N) {
        return Err(format!("{what} has length {}, not a multiple of {N} ({N} floats per {per})", flat.len()));
    }
    // SAFETY: [f32; N] has the size N·4 and the alignment of f32, so a slice
    // of `len` floats is a slice of `len / N` rows.
    Ok(unsafe { core::slice::from_raw_parts(flat.as_ptr().cast::<[f32; N]>(), flat.len() / N) })
}

fn as_rows_mut<const N: usize>(flat: &mut [f32]) -> &mut [[f32; N]] {
    debug_assert_eq!(flat.len() % N, 0);
    // SAFETY: as in `as_rows`.
    unsafe { core::slice::from_raw_parts_mut(flat.as_mut_ptr().cast::<[f32; N]>(), flat.len() / N) }
}

fn as_matrices_mut(flat: &mut [f32]) -> &mut [[[f32; 3]; 3]] {
    debug_assert_eq!(flat.len() % 9, 0);
    // SAFETY: nine f32 are one [[f32; 3]; 3] (size 36, alignment of f32).
    unsafe { core::slice::from_raw_parts_mut(flat.as_mut_ptr().cast::<[[f32; 3]; 3]>(), flat.len() / 9) }
}

fn as_status_mut(bytes: &mut [u8]) -> &mut [Status] {
    // SAFETY: `Status` is `#[repr(transparent)]` over `u8`.
    unsafe { core::slice::from_raw_parts_mut(bytes.as_mut_ptr().cast::<Status>(), bytes.len()) }
}

/// A mesh checked for shape (lengths) and with its indices as `u32`; the
/// index range is checked by the core (or by the widening).
pub struct Mesh<'a> {
    positions: &'a [[f32; 3]],
    uvs: &'a [[f32; 2]],
    indices: Option<Cow<'a, [u32]>>,
}

impl<'a> Mesh<'a> {
    pub fn new(positions: &'a [f32], uvs: &'a [f32], indices: Indices<'a>) -> Result<Self, String> {
        let positions = as_rows::<3>(positions, "positions", "vertex")?;
        let uvs = as_rows::<2>(uvs, "uvs", "vertex")?;
        let v = positions.len();
        if uvs.len() != v {
            return Err(format!("positions has {v} vertices but uvs has {}: need one texture coordinate per vertex", uvs.len()));
        }
        if matches!(indices, Indices::None) && v % 3 != 0 {
            return Err(format!("without indices the vertices are consecutive triples, but there are {v} (not a multiple of 3)"));
        }
        if !indices.len().is_multiple_of(3) {
            return Err(format!("indices has length {}, not a multiple of 3 (3 per triangle)", indices.len()));
        }
        Ok(Mesh { positions, uvs, indices: indices.widen(v)? })
    }

    pub fn view(&self) -> MeshView<'_, f32> {
        let indices = self.indices.as_deref().map(|ix| {
            // SAFETY: as in `as_rows`, for u32 (the length is a multiple of 3).
            unsafe { core::slice::from_raw_parts(ix.as_ptr().cast::<[u32; 3]>(), ix.len() / 3) }
        });
        MeshView { positions: self.positions, uvs: self.uvs, indices }
    }

    pub fn triangles(&self) -> usize {
        self.indices.as_ref().map_or(self.positions.len() / 3, |ix| ix.len() / 3)
    }

    fn corner(&self, c: usize) -> usize {
        self.indices.as_ref().map_or(c, |ix| ix[c] as usize)
    }

    /// The error for a mesh the core found a non-finite corner in (status
    /// 4): the first such vertex in triangle order, named as JavaScript
    /// numbers are written.
    fn non_finite_error(&self) -> String {
        self.non_finite_error_from(0)
    }

    /// [`Mesh::non_finite_error`] for a part of a mesh whose first
    /// triangle is triangle `first` of the whole.
    fn non_finite_error_from(&self, first: usize) -> String {
        let js = |x: f32| {
            if x.is_nan() {
                "NaN".to_string()
            } else if x > 0.0 {
                "Infinity".to_string()
            } else {
                "-Infinity".to_string()
            }
        };
        for c in 0..3 * self.triangles() {
            let v = self.corner(c);
            if let Some(a) = self.positions[v].iter().position(|x| !x.is_finite()) {
                return format!(
                    "positions: vertex {v} has a non-finite coordinate ({} = {}), used by triangle {}",
                    ["x", "y", "z"][a],
                    js(self.positions[v][a]),
                    first + c / 3
                );
            }
            if let Some(a) = self.uvs[v].iter().position(|x| !x.is_finite()) {
                return format!(
                    "uvs: vertex {v} has a non-finite coordinate ({} = {}), used by triangle {}",
                    ["s", "t"][a],
                    js(self.uvs[v][a]),
                    first + c / 3
                );
            }
        }
        "a triangle has a non-finite coordinate".into()
    }

    fn finite(&self, s: &Summary) -> Result<(), String> {
        if s.non_finite > 0 {
            Err(self.non_finite_error())
        } else {
            Ok(())
        }
    }
}

fn one_thread(frame: FrameOptions) -> BatchOptions {
    BatchOptions { frame, threads: Some(1), ..Default::default() }
}

/// Frames of every triangle: `out` gets `T·9` floats (row-major `M` or `B`
/// per triangle), `status` `T` codes (SPEC §6). `positions` is `V·3`,
/// `uvs` `V·2`, `indices` `T·3` (or none: consecutive vertex triples).
/// A non-finite coordinate of a vertex a triangle uses is an error.
pub fn frames(positions: &[f32], uvs: &[f32], indices: Indices, opts: FrameOptions, out: &mut [f32], status: &mut [u8]) -> Result<Summary, String> {
    let m = Mesh::new(positions, uvs, indices)?;
    let t = m.triangles();
    if out.len() != 9 * t || status.len() != t {
        return Err(format!("output buffers hold {} floats and {} codes for {t} triangles", out.len(), status.len()));
    }
    frames_of(&m, 0, opts, out, status)
}

/// [`frames`] of a part of an indexed mesh: `indices` are the `3n`
/// indices of its triangles `first .. first + n` (and `out`, `status`
/// their `9n` floats and `n` codes), so that a caller can copy the indices
/// in a range at a time; a bad triangle is named by its number in the
/// whole mesh. Not for a soup (use [`frames_range`]).
pub fn frames_part(positions: &[f32], uvs: &[f32], indices: &[u32], opts: FrameOptions, first: usize, out: &mut [f32], status: &mut [u8]) -> Result<Summary, String> {
    let m = Mesh::new(positions, uvs, Indices::U32(indices))?;
    let t = m.triangles();
    if out.len() != 9 * t || status.len() != t {
        return Err(format!("output buffers hold {} floats and {} codes for {t} triangles", out.len(), status.len()));
    }
    let s = batch::frames(&m.view(), &one_thread(opts), as_matrices_mut(out), as_status_mut(status)).map_err(|e| match e {
        texspace::BatchError::IndexOutOfRange { triangle, corner, index, vertices } => {
            texspace::BatchError::IndexOutOfRange { triangle: first + triangle, corner, index, vertices }.to_string()
        }
        e => e.to_string(),
    })?;
    if s.non_finite > 0 {
        return Err(m.non_finite_error_from(first));
    }
    Ok(s)
}

/// [`frames`] of triangles `first .. first + status.len()` only (`out`
/// gets their `9·status.len()` floats): the results and messages of
/// [`frames`] for those triangles (a triangle is named by its number in
/// the whole mesh). For copying results out a cache-sized range at a time.
pub fn frames_range(positions: &[f32], uvs: &[f32], indices: Indices, opts: FrameOptions, first: usize, out: &mut [f32], status: &mut [u8]) -> Result<Summary, String> {
    let m = Mesh::new(positions, uvs, indices)?;
    if out.len() != 9 * status.len() {
        return Err(format!("output buffers hold {} floats and {} codes", out.len(), status.len()));
    }
    frames_of(&m, first, opts, out, status)
}

fn frames_of(m: &Mesh, first: usize, opts: FrameOptions, out: &mut [f32], status: &mut [u8]) -> Result<Summary, String> {
    let s = batch::frames_range(&m.view(), &one_thread(opts), first, as_matrices_mut(out), as_status_mut(status)).map_err(|e| e.to_string())?;
    m.finite(&s)?;
    Ok(s)
}

/// Unit texture-space light directions: `out[(t·N + i)·3 ..]` is light `i`
/// of triangle `t`; `lights` is `N·3` directions (or positions when `point`).
#[allow(clippy::too_many_arguments)]
pub fn lights(
    positions: &[f32],
    uvs: &[f32],
    indices: Indices,
    opts: FrameOptions,
    lights: &[f32],
    point: bool,
    out: &mut [f32],
    status: &mut [u8],
) -> Result<Summary, String> {
    let m = Mesh::new(positions, uvs, indices)?;
    let t = m.triangles();
    let l = as_rows::<3>(lights, "lights", "light")?;
    if out.len() != 3 * t * l.len() || status.len() != t {
        return Err(format!(
            "output buffers hold {} floats and {} codes for {t} triangles and {} lights",
            out.len(),
            status.len(),
            l.len()
        ));
    }
    let ls = if point { Lights::Point(l) } else { Lights::Directional(l) };
    let s = batch::lights(&m.view(), &one_thread(opts), ls, as_rows_mut::<3>(out), as_status_mut(status)).map_err(|e| e.to_string())?;
    m.finite(&s)?;
    Ok(s)
}

/// Per-vertex frames of [`vertex_frames`], flattened for JavaScript.
#[derive(Default)]
pub struct VertexResult {
    /// The core's result (remap, indices, status, the rows' parts).
    pub frames: VertexFrames<f32>,
    /// `9V'` floats: [`VertexFrames::matrix`] of each output vertex, row-major.
    pub matrices: Vec<f32>,
}

/// Per-vertex frames by the core's [`texspace::vertex::vertex_frames`]
/// (angle-weighted rows of `M` over each vertex's fan, vertices split where
/// fans differ, so the mesh is re-indexed), called directly: the core
/// computes the per-triangle frames it needs itself and stores none for
/// the caller. With `triangles = Some((frames, status))` the per-triangle
/// frames (`9T` floats) and status (`T`) are wanted too: they are computed
/// once, into those buffers, and the vertex frames made from them
/// ([`texspace::vertex::from_triangle_frames`], what `vertex_frames` does
/// inside) — the same results either way.
pub fn vertex_frames(positions: &[f32], uvs: &[f32], indices: Indices, opts: FrameOptions, triangles: Option<(&mut [f32], &mut [u8])>) -> Result<VertexResult, String> {
    let m = Mesh::new(positions, uvs, indices)?;
    let t = m.triangles();
    if opts.mode != Mode::Direction {
        return Err("per-vertex frames average the rows of M: mode must be direction".into());
    }
    let bo = one_thread(opts);
    let view = m.view();
    let v = match triangles {
        None => {
            let (v, s) = texspace::vertex::vertex_frames(&view, None, &bo).map_err(|e| e.to_string())?;
            m.finite(&s)?;
            v
        }
        Some((out, status)) => {
            if out.len() != 9 * t || status.len() != t {
                return Err(format!("output buffers hold {} floats and {} codes for {t} triangles", out.len(), status.len()));
            }
            let out = as_matrices_mut(out);
            let status = as_status_mut(status);
            let s = batch::frames(&view, &bo, out, status).map_err(|e| e.to_string())?;
            m.finite(&s)?;
            texspace::vertex::from_triangle_frames(&view, None, out, status).map_err(|e| e.to_string())?
        }
    };
    let mut matrices = Vec::new();
    flatten_matrices(&v, &mut matrices);
    Ok(VertexResult { frames: v, matrices })
}

/// `m` = [`VertexFrames::matrix`] of every output vertex, row-major (its
/// memory reused).
fn flatten_matrices(v: &VertexFrames<f32>, m: &mut Vec<f32>) {
    m.clear();
    m.reserve(9 * v.len());
    for i in 0..v.len() {
        m.extend(v.matrix(i).iter().flatten());
    }
}

// ---------------------------------------------------------------- the C ABI

static ERROR: Mutex<Vec<u8>> = Mutex::new(Vec::new());

fn set_error(msg: String) -> i32 {
    let mut e = ERROR.lock().unwrap_or_else(|p| p.into_inner());
    *e = msg.into_bytes();
    1
}

fn code<T>(r: Result<T, String>) -> i32 {
    match r {
        Ok(_) => 0,
        Err(e) => set_error(e),
    }
}

/// Pointer to the last error message (UTF-8, [`ts_error_len`] bytes).
#[no_mangle]
pub extern "C" fn ts_error_ptr() -> *const u8 {
    ERROR.lock().unwrap_or_else(|p| p.into_inner()).as_ptr()
}

/// Length in bytes of the last error message.
#[no_mangle]
pub extern "C" fn ts_error_len() -> usize {
    ERROR.lock().unwrap_or_else(|p| p.into_inner()).len()
}

const ALIGN: usize = 8;

/// Allocate `len` bytes aligned to 8 (never null; a zero length gives a
/// dangling, aligned pointer that [`ts_free`] accepts). Returns 0 when the
/// memory cannot grow (JavaScript reports it; no trap).
#[no_mangle]
pub extern "C" fn ts_alloc(len: usize) -> *mut u8 {
    if len == 0 {
        return ALIGN as *mut u8;
    }
    match std::alloc::Layout::from_size_align(len, ALIGN) {
        // SAFETY: the layout has a non-zero size.
        Ok(layout) => unsafe { std::alloc::alloc(layout) },
        Err(_) => core::ptr::null_mut(),
    }
}

/// Free a buffer from [`ts_alloc`] of the same `len`.
///
/// # Safety
/// `ptr` must come from `ts_alloc(len)` and not have been freed.
#[no_mangle]
pub unsafe extern "C" fn ts_free(ptr: *mut u8, len: usize) {
    if len == 0 || ptr.is_null() {
        return;
    }
    std::alloc::dealloc(ptr, std::alloc::Layout::from_size_align_unchecked(len, ALIGN));
}

unsafe fn slice<'a, T>(ptr: *const T, len: usize) -> &'a [T] {
    if len == 0 {
        &[]
    } else {
        core::slice::from_raw_parts(ptr, len)
    }
}

unsafe fn slice_mut<'a, T>(ptr: *mut T, len: usize) -> &'a mut [T] {
    if len == 0 {
        &mut []
    } else {
        core::slice::from_raw_parts_mut(ptr, len)
    }
}

/// The index argument triple of the ABI: `kind` (0 none, 1 u32, 2 u16,
/// 3 u8, 4 i32; [`INDEX_KINDS`]) and `len` elements at `ptr`.
unsafe fn indices<'a>(ptr: *const u8, len: usize, kind: u32) -> Result<Indices<'a>, String> {
    Ok(match kind {
        0 => Indices::None,
        1 => Indices::U32(slice(ptr.cast::<u32>(), len)),
        2 => Indices::U16(slice(ptr.cast::<u16>(), len)),
        3 => Indices::U8(slice(ptr, len)),
        4 => Indices::I32(slice(ptr.cast::<i32>(), len)),
        k => return Err(format!("unknown index kind {k}")),
    })
}

/// Triangles of a mesh of `vertices` vertices and `index_len` indices of
/// `kind` (for sizing the outputs; the mesh checks say what is wrong).
fn triangle_count(vertices: usize, index_len: usize, kind: u32) -> usize {
    if kind == 0 {
        vertices / 3
    } else {
        index_len / 3
    }
}

/// [`frames`] over linear memory. `vertices` is V (positions hold `3V`
/// floats, uvs `2V`); `indices` holds `index_len` elements of `index_kind`
/// (see [`INDEX_KINDS`]; 0: none, `T = V/3`). `out` holds `9T` floats,
/// `status` `T` bytes. Returns 0, or 1 with a message at [`ts_error_ptr`].
///
/// # Safety
/// Every pointer must be valid for the lengths above.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn ts_frames(
    positions: *const f32,
    uvs: *const f32,
    vertices: usize,
    index_ptr: *const u8,
    index_len: usize,
    index_kind: u32,
    rule: u32,
    rule_k: f64,
    depth: f64,
    mode: u32,
    out: *mut f32,
    status: *mut u8,
) -> i32 {
    let t = triangle_count(vertices, index_len, index_kind);
    code(indices(index_ptr, index_len, index_kind).and_then(|ix| {
        let o = options(rule, rule_k, depth, mode)?;
        frames(slice(positions, 3 * vertices), slice(uvs, 2 * vertices), ix, o, slice_mut(out, 9 * t), slice_mut(status, t))
    }))
}

/// [`frames_range`] over linear memory: arguments as [`ts_frames`], plus
/// `first` and `count` (the triangles `first .. first + count`); `out`
/// holds `9·count` floats, `status` `count` bytes.
///
/// # Safety
/// Every pointer must be valid for the lengths above.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn ts_frames_range(
    positions: *const f32,
    uvs: *const f32,
    vertices: usize,
    index_ptr: *const u8,
    index_len: usize,
    index_kind: u32,
    rule: u32,
    rule_k: f64,
    depth: f64,
    mode: u32,
    first: usize,
    count: usize,
    out: *mut f32,
    status: *mut u8,
) -> i32 {
    code(indices(index_ptr, index_len, index_kind).and_then(|ix| {
        let o = options(rule, rule_k, depth, mode)?;
        frames_range(slice(positions, 3 * vertices), slice(uvs, 2 * vertices), ix, o, first, slice_mut(out, 9 * count), slice_mut(status, count))
    }))
}

/// [`frames_part`] over linear memory: `indices` holds `3·count` u32 (the
/// triangles `first .. first + count`), `out` `9·count` floats, `status`
/// `count` bytes; the other arguments as [`ts_frames`].
///
/// # Safety
/// Every pointer must be valid for the lengths above.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn ts_frames_part(
    positions: *const f32,
    uvs: *const f32,
    vertices: usize,
    indices: *const u32,
    count: usize,
    rule: u32,
    rule_k: f64,
    depth: f64,
    mode: u32,
    first: usize,
    out: *mut f32,
    status: *mut u8,
) -> i32 {
    code(options(rule, rule_k, depth, mode).and_then(|o| {
        frames_part(slice(positions, 3 * vertices), slice(uvs, 2 * vertices), slice(indices, 3 * count), o, first, slice_mut(out, 9 * count), slice_mut(status, count))
    }))
}

/// [`lights`] over linear memory: arguments as [`ts_frames`], plus `lights`
/// (`3N` floats), `point` (1: light positions, direction from each
/// triangle's centroid) and `out` of `3·T·N` floats.
///
/// # Safety
/// Every pointer must be valid for the lengths above.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn ts_lights(
    positions: *const f32,
    uvs: *const f32,
    vertices: usize,
    index_ptr: *const u8,
    index_len: usize,
    index_kind: u32,
    rule: u32,
    rule_k: f64,
    depth: f64,
    mode: u32,
    lights_ptr: *const f32,
    nlights: usize,
    point: u32,
    out: *mut f32,
    status: *mut u8,
) -> i32 {
    let t = triangle_count(vertices, index_len, index_kind);
    code(indices(index_ptr, index_len, index_kind).and_then(|ix| {
        let o = options(rule, rule_k, depth, mode)?;
        lights(
            slice(positions, 3 * vertices),
            slice(uvs, 2 * vertices),
            ix,
            o,
            slice(lights_ptr, 3 * nlights),
            point != 0,
            slice_mut(out, 3 * t * nlights),
            slice_mut(status, t),
        )
    }))
}

/// The last [`ts_vertex_frames`] result, until [`ts_vertex_release`].
static VERTEX: Mutex<Option<VertexResult>> = Mutex::new(None);

/// [`vertex_frames`] over linear memory: arguments as [`ts_frames`] (the
/// mode is direction). `tri_out` / `tri_status` (`9T` floats, `T` bytes)
/// receive the per-triangle frames when `triangles` is 1. The result stays
/// in the module (read it with [`ts_vertex_count`] and [`ts_vertex_ptr`])
/// until [`ts_vertex_release`] or the next call.
///
/// # Safety
/// Every pointer must be valid for the lengths above.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn ts_vertex_frames(
    positions: *const f32,
    uvs: *const f32,
    vertices: usize,
    index_ptr: *const u8,
    index_len: usize,
    index_kind: u32,
    rule: u32,
    rule_k: f64,
    depth: f64,
    triangles: u32,
    tri_out: *mut f32,
    tri_status: *mut u8,
) -> i32 {
    ts_vertex_release();
    let t = triangle_count(vertices, index_len, index_kind);
    code(indices(index_ptr, index_len, index_kind).and_then(|ix| {
        let o = options(rule, rule_k, depth, 0)?;
        let tri = (triangles != 0).then(|| (slice_mut(tri_out, 9 * t), slice_mut(tri_status, t)));
        let r = vertex_frames(slice(positions, 3 * vertices), slice(uvs, 2 * vertices), ix, o, tri)?;
        *VERTEX.lock().unwrap_or_else(|p| p.into_inner()) = Some(r);
        Ok(())
    }))
}

/// `V'`, the output vertex count of the held [`ts_vertex_frames`] result
/// (0 when none is held).
#[no_mangle]
pub extern "C" fn ts_vertex_count() -> usize {
    VERTEX.lock().unwrap_or_else(|p| p.into_inner()).as_ref().map_or(0, |r| r.frames.len())
}

/// A field of the held result: 0 the matrices (`9V'` f32), 1 the vertex
/// status (`V'` bytes), 2 the remap (`V'` u32), 3 the new indices (`3T`
/// u32). Null when no result is held or the field is unknown.
#[no_mangle]
pub extern "C" fn ts_vertex_ptr(field: u32) -> *const u8 {
    let g = VERTEX.lock().unwrap_or_else(|p| p.into_inner());
    let Some(r) = g.as_ref() else { return core::ptr::null() };
    result_ptr(r, field)
}

/// Field `field` of `r` for the ABI (see [`ts_vertex_ptr`]).
fn result_ptr(r: &VertexResult, field: u32) -> *const u8 {
    match field {
        0 => r.matrices.as_ptr().cast(),
        1 => r.frames.status.as_ptr().cast(),
        2 => r.frames.remap.as_ptr().cast(),
        3 => r.frames.indices.as_ptr().cast(),
        _ => core::ptr::null(),
    }
}

/// Drop the held [`ts_vertex_frames`] result.
#[no_mangle]
pub extern "C" fn ts_vertex_release() {
    *VERTEX.lock().unwrap_or_else(|p| p.into_inner()) = None;
}

/// [`vertex_scale_table`] over linear memory: mesh arguments as
/// [`ts_frames`], then the output indices of a [`ts_vertex_frames`] result
/// (`3T` u32) and `out` of `8·nverts` floats.
///
/// # Safety
/// Every pointer must be valid for the lengths given.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn ts_vertex_scale_table(
    positions: *const f32,
    uvs: *const f32,
    vertices: usize,
    index_ptr: *const u8,
    index_len: usize,
    index_kind: u32,
    vertex_indices: *const u32,
    nverts: usize,
    out: *mut f32,
) -> i32 {
    let t = triangle_count(vertices, index_len, index_kind);
    code(indices(index_ptr, index_len, index_kind).and_then(|ix| {
        let m = Mesh::new(slice(positions, 3 * vertices), slice(uvs, 2 * vertices), ix)?;
        vertex_scale_table(&m, slice(vertex_indices, 3 * t), slice_mut(out, SCALE_COLUMNS * nverts))
    }))
}

#[cfg(test)]
mod tests;
