//! Per-vertex results kept in the module, one slot per JavaScript
//! `meshBuffer`: the core's [`texspace::vertex::vertex_frames_into`] with
//! the driver's scratch buffers and the result's vectors reused by the
//! slot's next call, so that repeated calls (a rule or depth control)
//! allocate nothing once they have grown to the mesh, and JavaScript reads
//! the results as views of the slot's vectors (no copy out). The results
//! are those of [`crate::vertex_frames`] bit for bit.

use texspace::vertex::{self, Pooling, VertexScratch};
use texspace::Mode;

use crate::{code, flatten_matrices, indices, one_thread, options, slice, FrameOptions, Mesh, VertexResult};

/// One kept result and the driver's buffers.
#[derive(Default)]
pub struct VertexSlot {
    result: VertexResult,
    scratch: VertexScratch<f32>,
}

impl VertexSlot {
    /// Per-vertex frames of the mesh into this slot (as [`crate::vertex_frames`]
    /// without the per-triangle frames).
    pub fn compute(&mut self, positions: &[f32], uvs: &[f32], ix: crate::Indices, opts: FrameOptions) -> Result<(), String> {
        let m = Mesh::new(positions, uvs, ix)?;
        if opts.mode != Mode::Direction {
            return Err("per-vertex frames average the rows of M: mode must be direction".into());
        }
        let r = &mut self.result;
        let s = vertex::vertex_frames_into(&m.view(), &Pooling::default(), &one_thread(opts), &mut r.frames, &mut self.scratch).map_err(|e| e.to_string())?;
        m.finite(&s)?;
        flatten_matrices(&r.frames, &mut r.matrices);
        Ok(())
    }

    /// The result (valid after a successful [`VertexSlot::compute`]).
    pub fn result(&self) -> &VertexResult {
        &self.result
    }
}

/// A new, empty slot (freed by [`ts_vertex_slot_free`]).
#[no_mangle]
pub extern "C" fn ts_vertex_slot_new() -> *mut VertexSlot {
    Box::into_raw(Box::default())
}

/// Free a slot from [`ts_vertex_slot_new`].
///
/// # Safety
/// `slot` must come from [`ts_vertex_slot_new`] and not have been freed.
#[no_mangle]
pub unsafe extern "C" fn ts_vertex_slot_free(slot: *mut VertexSlot) {
    if !slot.is_null() {
        drop(Box::from_raw(slot));
    }
}

/// [`VertexSlot::compute`] over linear memory: mesh arguments as
/// `ts_frames`. Returns 0, or 1 with a message at `ts_error_ptr` (the
/// slot's result is then unspecified but valid).
///
/// # Safety
/// `slot` must be a live slot and every pointer valid for its length.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn ts_vertex_slot_frames(
    slot: *mut VertexSlot,
    positions: *const f32,
    uvs: *const f32,
    vertices: usize,
    index_ptr: *const u8,
    index_len: usize,
    index_kind: u32,
    rule: u32,
    rule_k: f64,
    depth: f64,
) -> i32 {
    let slot = &mut *slot;
    code(indices(index_ptr, index_len, index_kind).and_then(|ix| {
        let o = options(rule, rule_k, depth, 0)?;
        slot.compute(slice(positions, 3 * vertices), slice(uvs, 2 * vertices), ix, o)
    }))
}

/// `V'`, the output vertex count of the slot's result.
///
/// # Safety
/// `slot` must be a live slot.
#[no_mangle]
pub unsafe extern "C" fn ts_vertex_slot_count(slot: *const VertexSlot) -> usize {
    (*slot).result.frames.len()
}

/// A field of the slot's result, as `ts_vertex_ptr`: 0 the matrices
/// (`9V'` f32), 1 the vertex status (`V'` bytes), 2 the remap (`V'` u32),
/// 3 the new indices (`3T` u32); null for an unknown field.
///
/// # Safety
/// `slot` must be a live slot.
#[no_mangle]
pub unsafe extern "C" fn ts_vertex_slot_ptr(slot: *const VertexSlot, field: u32) -> *const u8 {
    crate::result_ptr(&(*slot).result, field)
}
