//! Everything a call checks before it writes anything: the options, the
//! vertex arrays with their strides (gathered into the core's packed layout
//! where they are interleaved or misaligned), the indices and the outputs.

use crate::error::*;
use core::mem::size_of;
use std::borrow::Cow;
use crate::scan::{first_non_finite, first_out_of_range, Coord};
use texspace_core::{BatchOptions, FrameOptions, Mode, NormalScale, Stores};

/// The ABI's options struct (`texspace_options` in `texspace.h`). The enum
/// fields are plain integers here: a C caller may store any value in them,
/// and each is checked before use.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
#[allow(non_camel_case_types)]
pub struct texspace_options {
    pub size: u32,
    pub rule: u32,
    pub fixed_scale: f32,
    pub depth: f32,
    pub mode: u32,
    pub threads: u32,
    pub flags: u32,
}

/// The size of the first layout of `texspace_options` (no `flags`), which
/// callers compiled against that header still pass: read as `flags` 0.
pub const SIZE_WITHOUT_FLAGS: u32 = 24;
/// `TEXSPACE_FLAG_SINGLE_PASS`: check the input during the computation
/// instead of scanning it before (see `texspace.h`).
pub const FLAG_SINGLE_PASS: u32 = 1;
/// Every flag this library knows.
pub const FLAGS_KNOWN: u32 = FLAG_SINGLE_PASS;

/// The checked options of one call: the core's, and how the input is checked.
#[derive(Clone, Copy, Debug)]
pub struct Call {
    pub batch: BatchOptions,
    /// `TEXSPACE_FLAG_SINGLE_PASS`: no scans before the call; an index out
    /// of range is still an error (found by the core's checked gathers), a
    /// non-finite coordinate is the status of its triangles.
    pub single_pass: bool,
}

impl Call {
    /// Whether the inputs are scanned before anything is written.
    pub fn scans(&self) -> bool {
        !self.single_pass
    }
}

/// `texspace_rule` values, in the header's order.
pub const RULE_ESTIMATE: u32 = 0;
pub const RULE_ISOTROPIC: u32 = 1;
pub const RULE_LOWER: u32 = 2;
pub const RULE_UPPER: u32 = 3;
pub const RULE_ARITHMETIC: u32 = 4;
pub const RULE_GEOMETRIC: u32 = 5;
pub const RULE_HARMONIC: u32 = 6;
pub const RULE_FIXED: u32 = 7;
/// `texspace_mode` values.
pub const MODE_DIRECTION: u32 = 0;
pub const MODE_VECTOR: u32 = 1;
/// The largest `options->threads` (`TEXSPACE_MAX_THREADS`).
pub const MAX_THREADS: u32 = 1024;

impl Default for texspace_options {
    fn default() -> Self {
        texspace_options {
            size: size_of::<texspace_options>() as u32,
            rule: RULE_ESTIMATE,
            fixed_scale: 1.0,
            depth: 1.0,
            mode: MODE_DIRECTION,
            threads: 0,
            flags: 0,
        }
    }
}

fn bad_option(message: String) -> Error {
    Error::new(TEXSPACE_ERROR_BAD_OPTION, message)
}

/// The core's batch options from `options` (NULL: the defaults).
///
/// # Safety
/// `options` is NULL or points to at least `options->size` readable bytes.
pub unsafe fn options(options: *const texspace_options) -> Result<Call, Error> {
    let o = if options.is_null() {
        texspace_options::default()
    } else {
        // The size first: only as many bytes as the caller's layout has are
        // read (the first layout ends before `flags`).
        let size = core::ptr::read_unaligned(options.cast::<u32>());
        if size as usize == size_of::<texspace_options>() {
            core::ptr::read_unaligned(options)
        } else if size == SIZE_WITHOUT_FLAGS {
            let f = core::ptr::read_unaligned(options.cast::<[u32; 6]>());
            texspace_options {
                size,
                rule: f[1],
                fixed_scale: f32::from_bits(f[2]),
                depth: f32::from_bits(f[3]),
                mode: f[4],
                threads: f[5],
                flags: 0,
            }
        } else {
            return Err(Error::new(
                TEXSPACE_ERROR_OPTIONS_SIZE,
                format!(
                    "options->size is {size}, but this library ({}) knows only {} = sizeof(texspace_options) \
                     (and {SIZE_WITHOUT_FLAGS}, the layout before `flags`): fill the struct with texspace_options_default",
                    env!("CARGO_PKG_VERSION"),
                    size_of::<texspace_options>()
                ),
            ));
        }
    };
    if o.flags & !FLAGS_KNOWN != 0 {
        return Err(bad_option(format!(
            "options->flags is {:#x}: the bits {:#x} are not TEXSPACE_FLAG_* values this library knows",
            o.flags,
            o.flags & !FLAGS_KNOWN
        )));
    }
    let rule = match o.rule {
        RULE_ESTIMATE => NormalScale::Estimate,
        RULE_ISOTROPIC => NormalScale::Isotropic,
        RULE_LOWER => NormalScale::Lower,
        RULE_UPPER => NormalScale::Upper,
        RULE_ARITHMETIC => NormalScale::Arithmetic,
        RULE_GEOMETRIC => NormalScale::Geometric,
        RULE_HARMONIC => NormalScale::Harmonic,
        RULE_FIXED => {
            let k = o.fixed_scale;
            if !(k.is_finite() && k > 0.0) {
                return Err(bad_option(format!(
                    "options->fixed_scale is {k}: TEXSPACE_RULE_FIXED needs a positive finite b/a"
                )));
            }
            NormalScale::Fixed(k as f64)
        }
        r => {
            return Err(bad_option(format!(
                "options->rule is {r}: not a texspace_rule (TEXSPACE_RULE_ESTIMATE {RULE_ESTIMATE} .. TEXSPACE_RULE_FIXED {RULE_FIXED})"
            )))
        }
    };
    let mode = match o.mode {
        MODE_DIRECTION => Mode::Direction,
        MODE_VECTOR => Mode::Vector,
        m => {
            return Err(bad_option(format!(
                "options->mode is {m}: not a texspace_mode (TEXSPACE_MODE_DIRECTION {MODE_DIRECTION} or TEXSPACE_MODE_VECTOR {MODE_VECTOR})"
            )))
        }
    };
    if !(o.depth.is_finite() && o.depth > 0.0) {
        return Err(bad_option(format!(
            "options->depth is {}: the b/a multiplier must be positive and finite",
            o.depth
        )));
    }
    if o.threads > MAX_THREADS {
        return Err(bad_option(format!(
            "options->threads is {}: at most {MAX_THREADS} (0: all cores)",
            o.threads
        )));
    }
    let batch = BatchOptions {
        frame: FrameOptions {
            rule,
            depth: o.depth as f64,
            mode,
        },
        threads: (o.threads != 0).then_some(o.threads as usize),
        stores: Stores::Auto,
    };
    Ok(Call { batch, single_pass: o.flags & FLAG_SINGLE_PASS != 0 })
}

/// Rows of `N` coordinates: the caller's memory when it is already packed
/// and aligned, otherwise a gathered copy.
pub type Rows<'a, S, const N: usize> = Cow<'a, [[S; N]]>;

/// `count` rows of `N` scalars from `ptr`, `stride` bytes apart (0: packed),
/// each coordinate checked finite. `what` names the array, `stride_name`
/// its stride argument, `unit` a row in messages ("vertex", "light").
///
/// # Safety
/// `ptr` is NULL or valid for reads of `(count − 1)·stride + N·sizeof(S)`
/// bytes.
#[allow(clippy::too_many_arguments)]
pub unsafe fn rows<'a, S: Coord, const N: usize>(
    ptr: *const S,
    stride: usize,
    count: usize,
    what: &str,
    stride_name: &str,
    unit: &str,
    parallel: bool,
    check: bool,
) -> Result<Rows<'a, S, N>, Error> {
    let elem = N * size_of::<S>();
    let stride = if stride == 0 { elem } else { stride };
    if stride < elem {
        return Err(Error::new(
            TEXSPACE_ERROR_BAD_ARGUMENT,
            format!(
                "{stride_name} is {stride}: less than the {elem} bytes of one {N}-component {} row (0 means tightly packed)",
                S::NAME
            ),
        ));
    }
    if count == 0 {
        return Ok(Cow::Borrowed(&[]));
    }
    if ptr.is_null() {
        return Err(Error::new(TEXSPACE_ERROR_NULL, format!("{what} is NULL but vertex_count is {count}")));
    }
    let extent = (count - 1)
        .checked_mul(stride)
        .and_then(|x| x.checked_add(elem))
        .filter(|&x| x <= isize::MAX as usize);
    if extent.is_none() {
        return Err(Error::new(
            TEXSPACE_ERROR_BAD_ARGUMENT,
            format!("{what}: vertex_count {count} with a stride of {stride} bytes exceeds the address space"),
        ));
    }
    let (rows, bad): (Rows<S, N>, Option<usize>) = if stride == elem && ptr.is_aligned() {
        // SAFETY: packed, aligned and valid for `count · elem` bytes (the
        // caller's contract); `[S; N]` has the layout of N consecutive S.
        let rows = core::slice::from_raw_parts(ptr.cast::<[S; N]>(), count);
        (Cow::Borrowed(rows), if check { first_non_finite(rows, parallel) } else { None })
    } else {
        let mut v: Vec<[S; N]> = Vec::new();
        v.try_reserve_exact(count).map_err(|_| {
            Error::new(
                TEXSPACE_ERROR_OUT_OF_MEMORY,
                format!("{what}: could not allocate {count} rows to gather the strided input"),
            )
        })?;
        // SAFETY: row i starts at byte i·stride < extent, at any alignment
        // inside an interleaved buffer (hence read_unaligned).
        let bad = gather(ptr.cast::<u8>(), stride, &mut v.spare_capacity_mut()[..count], parallel, check);
        // SAFETY: `gather` wrote every one of the `count` rows.
        v.set_len(count);
        (Cow::Owned(v), bad)
    };
    if let Some(i) = bad {
        return Err(Error::new(
            TEXSPACE_ERROR_NON_FINITE,
            format!(
                "{what}: {unit} {i} is {:?}: every coordinate must be finite",
                rows[i].map(|x| x.to_f64())
            ),
        ));
    }
    Ok(rows)
}

/// Copies rows `stride` bytes apart from `base` into `dst` (every entry is
/// written) in blocks, each checked finite while it is in cache when
/// `check`, on the core's thread pool when large; the first row with a
/// non-finite entry (always `None` without `check`).
///
/// # Safety
/// `base` is valid for reads of `(dst.len() − 1)·stride + N·sizeof(S)` bytes.
unsafe fn gather<S: Coord, const N: usize>(
    base: *const u8,
    stride: usize,
    dst: &mut [core::mem::MaybeUninit<[S; N]>],
    parallel: bool,
    check: bool,
) -> Option<usize> {
    use rayon::prelude::*;
    const BLOCK: usize = 4096;
    let base = base as usize; // a plain number, to cross threads
    let block = |(k, dst): (usize, &mut [core::mem::MaybeUninit<[S; N]>])| {
        let first = k * BLOCK;
        for (j, d) in dst.iter_mut().enumerate() {
            // SAFETY: row first + j < dst.len() lies inside the caller's buffer.
            d.write(unsafe { core::ptr::read_unaligned((base as *const u8).add((first + j) * stride).cast()) });
        }
        if !check {
            return None;
        }
        // SAFETY: every entry of `dst` was written just above.
        let rows = unsafe { core::slice::from_raw_parts(dst.as_ptr().cast::<[S; N]>(), dst.len()) };
        first_non_finite(rows, false).map(|i| first + i)
    };
    if parallel && dst.len() >= 4 * BLOCK {
        dst.par_chunks_mut(BLOCK).enumerate().filter_map(block).min()
    } else {
        dst.chunks_mut(BLOCK).enumerate().filter_map(block).min()
    }
}

/// The triangles: `triangle_count` index triples checked against
/// `vertex_count`, or `None` for a soup (`indices` NULL), whose vertex count
/// must then be three per triangle.
///
/// # Safety
/// `indices` is NULL or valid for reads of `3·triangle_count` `u32`s.
pub unsafe fn triangles<'a>(
    indices: *const u32,
    triangle_count: usize,
    vertex_count: usize,
    parallel: bool,
    check: bool,
) -> Result<Option<Cow<'a, [[u32; 3]]>>, Error> {
    if indices.is_null() {
        if triangle_count.checked_mul(3) != Some(vertex_count) {
            return Err(Error::new(
                TEXSPACE_ERROR_BAD_ARGUMENT,
                format!(
                    "indices is NULL (the vertices are consecutive triples), so vertex_count must be \
                     3 * triangle_count = 3 * {triangle_count}, but it is {vertex_count}"
                ),
            ));
        }
        return Ok(None);
    }
    if triangle_count
        .checked_mul(12)
        .is_none_or(|b| b > isize::MAX as usize)
    {
        return Err(Error::new(
            TEXSPACE_ERROR_BAD_ARGUMENT,
            format!("triangle_count {triangle_count} exceeds the address space"),
        ));
    }
    let ix: Cow<[[u32; 3]]> = if indices.is_aligned() {
        // SAFETY: aligned and valid for 3·triangle_count u32 (the contract).
        Cow::Borrowed(core::slice::from_raw_parts(indices.cast::<[u32; 3]>(), triangle_count))
    } else {
        let mut v: Vec<[u32; 3]> = Vec::new();
        v.try_reserve_exact(triangle_count)
            .map_err(|_| Error::new(TEXSPACE_ERROR_OUT_OF_MEMORY, "indices: could not allocate a copy"))?;
        let base = indices.cast::<[u32; 3]>();
        v.extend((0..triangle_count).map(|t| core::ptr::read_unaligned(base.add(t))));
        Cow::Owned(v)
    };
    // Not `.filter(|_| check)`: that would still run the scan.
    let bad = if check { first_out_of_range(&ix, vertex_count, parallel) } else { None };
    if let Some((t, corner)) = bad {
        return Err(Error::new(
            TEXSPACE_ERROR_INDEX_OUT_OF_RANGE,
            format!(
                "indices: triangle {t}, corner {corner} refers to vertex {}, but vertex_count is {vertex_count}",
                ix[t][corner]
            ),
        ));
    }
    Ok(Some(ix))
}

/// Lights: `count` packed triples, each finite and, for directions, not zero.
///
/// # Safety
/// `lights` is NULL or valid for reads of `3·count` scalars.
pub unsafe fn lights<'a, S: Coord>(
    lights: *const S,
    count: usize,
    point: bool,
) -> Result<Rows<'a, S, 3>, Error> {
    if count > 0 && lights.is_null() {
        return Err(Error::new(TEXSPACE_ERROR_NULL, format!("lights is NULL but light_count is {count}")));
    }
    let list = rows::<S, 3>(lights, 0, count, "lights", "the light stride", "light", false, true)?;
    if !point {
        if let Some(i) = list.iter().position(|l| l.iter().all(|x| x.to_f64() == 0.0)) {
            return Err(Error::new(
                TEXSPACE_ERROR_BAD_ARGUMENT,
                format!("lights: light {i} is (0, 0, 0): a light direction must not be zero"),
            ));
        }
    }
    Ok(list)
}

/// An output of `count` elements of `T`: the caller's memory, or a scratch
/// buffer copied there at the end when the caller's pointer is not aligned
/// for `T` (or NULL where NULL is allowed: the scratch is then dropped).
pub struct Output<'a, T: Copy + Default> {
    dst: *mut T,
    scratch: Option<Vec<T>>,
    len: usize,
    _life: core::marker::PhantomData<&'a mut [T]>,
}

impl<'a, T: Copy + Default> Output<'a, T> {
    /// # Safety
    /// `dst` is NULL or valid for writes of `len` elements of `T` and not
    /// aliased by any input.
    pub unsafe fn new(dst: *mut T, len: usize, what: &str, nullable: bool) -> Result<Self, Error> {
        if len.checked_mul(size_of::<T>()).is_none_or(|b| b > isize::MAX as usize) {
            return Err(Error::new(
                TEXSPACE_ERROR_BAD_ARGUMENT,
                format!("{what}: {len} elements exceed the address space"),
            ));
        }
        if len > 0 && dst.is_null() && !nullable {
            return Err(Error::new(TEXSPACE_ERROR_NULL, format!("{what} is NULL")));
        }
        let scratch = if len > 0 && (dst.is_null() || !dst.is_aligned()) {
            let mut v = Vec::new();
            v.try_reserve_exact(len)
                .map_err(|_| Error::new(TEXSPACE_ERROR_OUT_OF_MEMORY, format!("{what}: could not allocate scratch")))?;
            v.resize(len, T::default());
            Some(v)
        } else {
            None
        };
        Ok(Output { dst, scratch, len, _life: core::marker::PhantomData })
    }

    /// Where the core writes.
    pub fn slice(&mut self) -> &mut [T] {
        match &mut self.scratch {
            Some(v) => v,
            None if self.len == 0 => &mut [],
            // SAFETY: aligned, non-NULL and valid for `len` writes (`new`).
            None => unsafe { core::slice::from_raw_parts_mut(self.dst, self.len) },
        }
    }

    /// Copies a scratch buffer to the caller's memory (after success only).
    pub fn finish(self) {
        let len = self.len;
        self.finish_first(len);
    }

    /// Copies the first `n` elements of a scratch buffer to the caller's
    /// memory (after success only); the rest of the caller's memory is left
    /// as it was.
    pub fn finish_first(self, n: usize) {
        if let Some(v) = self.scratch {
            if !self.dst.is_null() {
                // SAFETY: `dst` is valid for `len · size_of::<T>()` bytes and
                // n ≤ len; a byte copy needs no alignment.
                unsafe {
                    core::ptr::copy_nonoverlapping(
                        v.as_ptr().cast::<u8>(),
                        self.dst.cast::<u8>(),
                        n.min(self.len) * size_of::<T>(),
                    )
                };
            }
        }
    }
}
