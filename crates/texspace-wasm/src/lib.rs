//! # texspace-wasm
//!
//! The texspace core (f32, one thread) behind a plain C ABI over linear
//! memory, compiled to `wasm32-unknown-unknown` for the npm package
//! `web/texspace`. No wasm-bindgen: the JavaScript side allocates buffers
//! with [`ts_alloc`], copies typed arrays in, calls [`ts_frames`] or
//! [`ts_lights`], reads the results out and frees the buffers with
//! [`ts_free`]. A call that fails returns a non-zero code and leaves a UTF-8
//! message at [`ts_error_ptr`] / [`ts_error_len`].
//!
//! The safe functions [`frames`] and [`lights`] take flat slices (the layout
//! the JavaScript typed arrays have) and are what the ABI functions call.
//!
//! Conventions are the core's (README): row-major `M`, `L'' = M·L`, the
//! positional normal maps to `+u`, texture coordinates used as given.

use std::sync::Mutex;

#[cfg(feature = "textures")] pub mod textures;

use texspace::{batch, BatchOptions, FrameOptions, Lights, MeshView, Mode, NormalScale, Status};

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

fn as_rows<'a, const N: usize>(flat: &'a [f32], what: &str) -> Result<&'a [[f32; N]], String> {
    if flat.len() % N != 0 {
        return Err(format!("{what} has length {}, not a multiple of {N}", flat.len()));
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

fn as_status_mut(bytes: &mut [u8]) -> &mut [Status] {
    // SAFETY: `Status` is `#[repr(transparent)]` over `u8`.
    unsafe { core::slice::from_raw_parts_mut(bytes.as_mut_ptr().cast::<Status>(), bytes.len()) }
}

fn mesh<'a>(positions: &'a [f32], uvs: &'a [f32], indices: Option<&'a [u32]>) -> Result<MeshView<'a, f32>, String> {
    let positions = as_rows::<3>(positions, "positions")?;
    let uvs = as_rows::<2>(uvs, "uvs")?;
    let indices = match indices {
        Some(ix) => {
            if ix.len() % 3 != 0 {
                return Err(format!("indices has length {}, not a multiple of 3", ix.len()));
            }
            // SAFETY: as in `as_rows`, for u32.
            Some(unsafe { core::slice::from_raw_parts(ix.as_ptr().cast::<[u32; 3]>(), ix.len() / 3) })
        }
        None => None,
    };
    Ok(MeshView { positions, uvs, indices })
}

/// Frames of every triangle: `out` gets `T·9` floats (row-major `M` or `B`
/// per triangle), `status` `T` codes (SPEC §6). `positions` is `V·3`,
/// `uvs` `V·2`, `indices` `T·3` (or `None`: consecutive vertex triples).
pub fn frames(
    positions: &[f32],
    uvs: &[f32],
    indices: Option<&[u32]>,
    opts: FrameOptions,
    out: &mut [f32],
    status: &mut [u8],
) -> Result<(), String> {
    let m = mesh(positions, uvs, indices)?;
    let t = m.triangle_count().map_err(|e| e.to_string())?;
    if out.len() != 9 * t || status.len() != t {
        return Err(format!("output buffers hold {} floats and {} codes for {t} triangles", out.len(), status.len()));
    }
    let out = as_rows_mut::<3>(out);
    // SAFETY: three rows of three floats are one 3×3 matrix.
    let out = unsafe { core::slice::from_raw_parts_mut(out.as_mut_ptr().cast::<[[f32; 3]; 3]>(), t) };
    let bo = BatchOptions { frame: opts, threads: Some(1), ..Default::default() };
    batch::frames(&m, &bo, out, as_status_mut(status)).map(|_| ()).map_err(|e| e.to_string())
}

/// Unit texture-space light directions: `out[(t·N + i)·3 ..]` is light `i`
/// of triangle `t`; `lights` is `N·3` directions (or positions when `point`).
#[allow(clippy::too_many_arguments)]
pub fn lights(
    positions: &[f32],
    uvs: &[f32],
    indices: Option<&[u32]>,
    opts: FrameOptions,
    lights: &[f32],
    point: bool,
    out: &mut [f32],
    status: &mut [u8],
) -> Result<(), String> {
    let m = mesh(positions, uvs, indices)?;
    let t = m.triangle_count().map_err(|e| e.to_string())?;
    let l = as_rows::<3>(lights, "lights")?;
    if out.len() != 3 * t * l.len() || status.len() != t {
        return Err(format!(
            "output buffers hold {} floats and {} codes for {t} triangles and {} lights",
            out.len(),
            status.len(),
            l.len()
        ));
    }
    let ls = if point { Lights::Point(l) } else { Lights::Directional(l) };
    let bo = BatchOptions { frame: opts, threads: Some(1), ..Default::default() };
    batch::lights(&m, &bo, ls, as_rows_mut::<3>(out), as_status_mut(status)).map(|_| ()).map_err(|e| e.to_string())
}

/// Per-vertex frames by the core's [`texspace::vertex::vertex_frames`]
/// (angle-weighted rows of `M`, vertices split at mirror boundaries, so the
/// mesh is re-indexed): writes `V'` matrices (`9V'` floats), `V'` vertex
/// status codes and the remap to input vertices, and the `3T` new indices.
/// The buffers hold room for `capacity` output vertices (`2V` always
/// suffices: a vertex is split in two at most). Returns `V'`.
#[allow(clippy::too_many_arguments)]
pub fn vertex_frames(
    positions: &[f32],
    uvs: &[f32],
    indices: Option<&[u32]>,
    opts: FrameOptions,
    capacity: usize,
    frames_out: &mut [f32],
    status_out: &mut [u8],
    remap_out: &mut [u32],
    indices_out: &mut [u32],
) -> Result<usize, String> {
    let m = mesh(positions, uvs, indices)?;
    let t = m.triangle_count().map_err(|e| e.to_string())?;
    if frames_out.len() < 9 * capacity || status_out.len() < capacity || remap_out.len() < capacity || indices_out.len() != 3 * t {
        return Err("vertex frame output buffers are too small".into());
    }
    let bo = BatchOptions { frame: opts, threads: Some(1), ..Default::default() };
    let (v, _) = texspace::vertex::vertex_frames(&m, None, &bo).map_err(|e| e.to_string())?;
    let n = v.len();
    if n > capacity {
        return Err(format!("{n} output vertices exceed the capacity {capacity}"));
    }
    for i in 0..n {
        let mat = v.matrix(i);
        for (r, row) in mat.iter().enumerate() {
            frames_out[9 * i + 3 * r..9 * i + 3 * r + 3].copy_from_slice(row);
        }
        status_out[i] = v.status[i].0;
        remap_out[i] = v.remap[i];
    }
    for (k, tri) in v.indices.iter().enumerate() {
        indices_out[3 * k..3 * k + 3].copy_from_slice(tri);
    }
    Ok(n)
}

// ---------------------------------------------------------------- the C ABI

static ERROR: Mutex<Vec<u8>> = Mutex::new(Vec::new());

fn set_error(msg: String) -> i32 {
    let mut e = ERROR.lock().unwrap_or_else(|p| p.into_inner());
    *e = msg.into_bytes();
    1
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
/// dangling, aligned pointer that [`ts_free`] accepts).
#[no_mangle]
pub extern "C" fn ts_alloc(len: usize) -> *mut u8 {
    if len == 0 {
        return ALIGN as *mut u8;
    }
    let layout = std::alloc::Layout::from_size_align(len, ALIGN).expect("allocation size");
    // SAFETY: the layout has a non-zero size.
    let p = unsafe { std::alloc::alloc(layout) };
    if p.is_null() {
        std::alloc::handle_alloc_error(layout);
    }
    p
}

/// Free a buffer from [`ts_alloc`] of the same `len`.
///
/// # Safety
/// `ptr` must come from `ts_alloc(len)` and not have been freed.
#[no_mangle]
pub unsafe extern "C" fn ts_free(ptr: *mut u8, len: usize) {
    if len == 0 {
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

/// [`frames`] over linear memory. `vertices` is V (positions hold `3V`
/// floats, uvs `2V`); `indices` holds `3T` u32 when `indexed` is 1, else it
/// is ignored and `T = V/3`. `out` holds `9T` floats, `status` `T` bytes.
/// Returns 0, or 1 with a message at [`ts_error_ptr`].
///
/// # Safety
/// Every pointer must be valid for the lengths above.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn ts_frames(
    positions: *const f32,
    uvs: *const f32,
    vertices: usize,
    indices: *const u32,
    triangles: usize,
    indexed: u32,
    rule: u32,
    rule_k: f64,
    depth: f64,
    mode: u32,
    out: *mut f32,
    status: *mut u8,
) -> i32 {
    let t = if indexed != 0 { triangles } else { vertices / 3 };
    let ix = (indexed != 0).then(|| slice(indices, 3 * t));
    let r = options(rule, rule_k, depth, mode).and_then(|o| {
        frames(slice(positions, 3 * vertices), slice(uvs, 2 * vertices), ix, o, slice_mut(out, 9 * t), slice_mut(status, t))
    });
    match r {
        Ok(()) => 0,
        Err(e) => set_error(e),
    }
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
    indices: *const u32,
    triangles: usize,
    indexed: u32,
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
    let t = if indexed != 0 { triangles } else { vertices / 3 };
    let ix = (indexed != 0).then(|| slice(indices, 3 * t));
    let r = options(rule, rule_k, depth, mode).and_then(|o| {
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
    });
    match r {
        Ok(()) => 0,
        Err(e) => set_error(e),
    }
}

/// [`vertex_frames`] over linear memory: arguments as [`ts_frames`] (mode
/// must be 0), then `capacity` and the outputs (`9·capacity` floats,
/// `capacity` bytes, `capacity` u32, `3T` u32); `count` receives `V'`.
///
/// # Safety
/// Every pointer must be valid for the lengths above.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn ts_vertex_frames(
    positions: *const f32,
    uvs: *const f32,
    vertices: usize,
    indices: *const u32,
    triangles: usize,
    indexed: u32,
    rule: u32,
    rule_k: f64,
    depth: f64,
    capacity: usize,
    frames_out: *mut f32,
    status_out: *mut u8,
    remap_out: *mut u32,
    indices_out: *mut u32,
    count: *mut u32,
) -> i32 {
    let t = if indexed != 0 { triangles } else { vertices / 3 };
    let ix = (indexed != 0).then(|| slice(indices, 3 * t));
    let r = options(rule, rule_k, depth, 0).and_then(|o| {
        vertex_frames(
            slice(positions, 3 * vertices),
            slice(uvs, 2 * vertices),
            ix,
            o,
            capacity,
            slice_mut(frames_out, 9 * capacity),
            slice_mut(status_out, capacity),
            slice_mut(remap_out, capacity),
            slice_mut(indices_out, 3 * t),
        )
    });
    match r {
        Ok(n) => {
            *count = n as u32;
            0
        }
        Err(e) => set_error(e),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn worked_example_through_the_flat_api() {
        let p = [0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 1.0, 0.0];
        let c = [0.0, 0.0, 1.0, 0.0, 0.0, 1.0];
        let mut out = [0.0f32; 9];
        let mut st = [9u8; 1];
        frames(&p, &c, None, options(2, 0.0, 1.0, 0).unwrap(), &mut out, &mut st).unwrap();
        assert_eq!(out, [2.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 2.0]);
        assert_eq!(st, [0]);
    }

    #[test]
    fn errors_name_the_triangle() {
        let p = [0.0; 9];
        let c = [0.0; 6];
        let mut out = [0.0f32; 9];
        let mut st = [0u8; 1];
        let e = frames(&p, &c, Some(&[0, 1, 7]), FrameOptions::default(), &mut out, &mut st).unwrap_err();
        assert!(e.contains("triangle 0, corner 2"), "{e}");
    }
}
