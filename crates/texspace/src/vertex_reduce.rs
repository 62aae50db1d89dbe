//! The per-vertex batch driver behind [`crate::vertex`]: threaded, and the
//! same bit for bit for any thread count.
//!
//! 1. **Triangles** (parallel over contiguous parts, one per thread,
//!    [`batch::CHUNK`] triangles at a time, [`crate::vertex_records`]): the
//!    batch kernel's frames go into a buffer the size of one chunk and are
//!    reduced at once (on vector lanes) to what a vertex needs (`∂p/∂s`,
//!    `∂p/∂t`, `n̂`, `b/a`, the three corner angles, the corners' pooling
//!    keys, the sign group); the per-triangle frames of
//!    the whole mesh are never stored. Each corner is added straight away to
//!    its key's running state ([`vertex_fast`]) when the part owns the key
//!    (all of the key's corners lie in the part: a pass over the indices
//!    finds out, when there are several parts); the others are kept and
//!    added afterwards, part after part, so every key's corners are added in
//!    slot order (`3·triangle + corner`) whatever the number of parts.
//!    Where a quarter of the keys or more span parts (a vertex order
//!    unrelated to the triangle order, as in many OBJ files), the stage
//!    runs as one part: the same result, sooner.
//! 2. **Keys the fast path settles** (almost all): their corners form one
//!    fan and the running sums are its result.
//! 3. **The others** (a mirror line or a hard edge through them, degenerate
//!    triangles, several fans): their corners are listed in slot order,
//!    their triangles' records computed again (the kernel gives the same
//!    bits for a triangle wherever it is), and each key is split into fans
//!    and accumulated by the exact path ([`vertex_fans`]), in parallel over
//!    ranges of keys.
//! 4. **Output** (parallel over ranges of vertices, then of triangles):
//!    output vertices are numbered by a prefix sum in input-vertex order
//!    and written; the index list is re-numbered.
//!
//! Each stage is a function of its own, kept out of line, so that a
//! profile shows what each costs.
//!
//! With a [`VertexScratch`] kept between calls and an output reused
//! ([`crate::vertex::vertex_frames_into`]), no buffer is allocated afresh.

//!
//! # Precision
//!
//! Sums are formed in the input precision `S` (`f32` input: `f32`
//! accumulation, as MikkTSpace and meshoptimizer do; `f64`: `f64`). The
//! corner angle is `atan2(|e1 × e2|, e1 · e2)`; for `f32` it is a minimax
//! polynomial in `f32` ([`atan2_f32`], relative error below 4·2⁻²⁴ on top of
//! the rounding of its arguments), for `f64` the library `atan2`. For a fan
//! of `m` corners, every averaged component (`∂p/∂s`, `∂p/∂t`, `b/a`) of the
//! `f32` result differs from the same sums formed in `f64` from the same
//! `f32` inputs by at most `(2m + 11)·2⁻²⁴·max|x|`, `max|x|` the largest
//! magnitude of that component over the fan's triangles (`m + 1` roundings
//! of the weighted sum, one of the weight sum and the division, and the
//! angles' error times the spread of the values); the unit normal by the
//! same bound divided by `|Σ wᵢ n̂ᵢ| / Σ wᵢ`. `tests/vertex_driver.rs`
//! checks this against the `f64` path on jittered spheres, with and
//! without mirrored and degenerate triangles.

use crate::adjacency::Classes;
use crate::batch::{corner_indices, BatchError, BatchOptions, MeshView, Summary, CHUNK};
use crate::frame::Status;
use crate::par;
use crate::scalar::Real;
use crate::vertex::{VertexFrames, VertexStatus};
use crate::vertex_fans::{Entry, FanOut, Gather, KeysOut};
use crate::vertex_fast::{self as fast, KeyState, COMPLEX};
use crate::vertex_records::{Chunk, Tri};
use core::mem::MaybeUninit;
use core::sync::atomic::{AtomicU32, AtomicU8, AtomicUsize, Ordering::Relaxed};

/// Where the per-triangle frames come from.
pub(crate) enum Source<'a, S> {
    /// Already computed ([`batch::frames`] in direction mode).
    Frames(&'a [[[S; 3]; 3]], &'a [Status]),
    /// Computed here, chunk by chunk, with these options.
    Compute(&'a BatchOptions),
}

/// Group of a degenerate triangle.
pub(crate) const DEGENERATE: u8 = u8::MAX;
/// Vertices per work item of the output.
const VERTICES_PER_ITEM: usize = 8192;
/// Corners per work item of the exact path (at least).
const CORNERS_PER_ITEM: usize = 4096;
/// Key owner: no part yet; several parts.
const UNSET: u8 = u8::MAX;
const SHARED: u8 = u8::MAX - 1;
/// At most this many parts (part numbers are bytes below [`SHARED`]).
const MAX_PARTS: usize = 64;

/// Buffers kept between calls of the per-vertex driver
/// ([`crate::vertex::vertex_frames_into`]): with one kept and the output
/// reused, repeated calls on meshes of similar size allocate nothing.
pub struct VertexScratch<S> {
    /// Per key: its running state, written at the key's first corner and
    /// read only once its flags say [`fast::SEEN`] (never reset or initialised
    /// beforehand).
    state: Vec<MaybeUninit<KeyState<S>>>,
    /// Per key: the fast path's flags ([`crate::vertex_fast`]); once
    /// settled by stage 2, also what the key is (no corners, one fan, or
    /// left to the exact path).
    flags: Vec<u8>,
    own: Vec<AtomicU8>,
    refd: Vec<AtomicU8>,
    base: Vec<u32>,
}

impl<S> Default for VertexScratch<S> {
    fn default() -> Self {
        VertexScratch { state: Vec::new(), flags: Vec::new(), own: Vec::new(), refd: Vec::new(), base: Vec::new() }
    }
}

impl<S> core::fmt::Debug for VertexScratch<S> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "VertexScratch {{ keys: {} }}", self.state.capacity())
    }
}

pub(crate) fn zero<S: Real>() -> S {
    S::from_f64(0.0)
}
pub(crate) fn dot<S: Real>(a: [S; 3], b: [S; 3]) -> S {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
pub(crate) fn sub<S: Real>(a: [S; 3], b: [S; 3]) -> [S; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
pub(crate) fn cross<S: Real>(a: [S; 3], b: [S; 3]) -> [S; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
pub(crate) fn scale<S: Real>(a: [S; 3], k: S) -> [S; 3] {
    [a[0] * k, a[1] * k, a[2] * k]
}
pub(crate) fn add_to<S: Real>(acc: &mut [S; 3], v: [S; 3], w: S) {
    for k in 0..3 {
        acc[k] = acc[k] + w * v[k];
    }
}
pub(crate) fn unit<S: Real>(v: [S; 3]) -> Option<[S; 3]> {
    let l = dot(v, v).sqrt();
    if l > S::from_f64(1e-300) && l.to_f64().is_finite() {
        Some(scale(v, S::from_f64(1.0) / l))
    } else {
        None
    }
}

/// The key states and their flags, written by several parts at once, each
/// only at the keys it owns.
#[derive(Clone, Copy)]
struct States<S>(*mut MaybeUninit<KeyState<S>>, *mut u8);
// SAFETY: the pointer is only dereferenced through `at`, whose callers
// guarantee that no two threads reach the same key (see `at`).
#[allow(unsafe_code)]
unsafe impl<S: Send> Send for States<S> {}
#[allow(unsafe_code)]
unsafe impl<S: Send> Sync for States<S> {}

impl<S: Real> States<S> {
    /// # Safety
    /// `k` is within the states, and while the reference lives no other
    /// thread uses key `k` (each key is owned by one part).
    #[inline(always)]
    #[allow(unsafe_code)]
    unsafe fn at<'a>(self, k: u32) -> (&'a mut MaybeUninit<KeyState<S>>, &'a mut u8) {
        (&mut *self.0.add(k as usize), &mut *self.1.add(k as usize))
    }
}

/// `v[..n]`, every element `x` beyond the old length (the rest is
/// overwritten by the caller): no second pass over reused memory.
pub(crate) fn fit<T: Clone>(v: &mut Vec<T>, n: usize, x: T) {
    v.truncate(n);
    v.resize(n, x);
}

/// The owner of every key: the part all of its corners lie in, or
/// [`SHARED`]; also checks every index.
#[inline(never)]
fn owners<S: Real>(mesh: &MeshView<S>, cls: &Classes, bounds: &[usize], own: &mut Vec<AtomicU8>) -> Result<(), BatchError> {
    let nv = mesh.positions.len();
    own.truncate(nv);
    for o in own.iter_mut() {
        *o.get_mut() = UNSET;
    }
    own.resize_with(nv, || AtomicU8::new(UNSET));
    let own = &own[..];
    let res = par::map(bounds.len() - 1, |p| -> Result<(), BatchError> {
        let p = p as u8;
        for t in bounds[p as usize]..bounds[p as usize + 1] {
            for v in corner_indices(mesh, t, nv)? {
                let o = &own[cls.key_of(v) as usize];
                let now = o.load(Relaxed);
                if now == p || now == SHARED {
                    continue;
                }
                if now != UNSET || o.compare_exchange(UNSET, p, Relaxed, Relaxed).is_err_and(|x| x != p) {
                    o.store(SHARED, Relaxed);
                }
            }
        }
        Ok(())
    });
    res.into_iter().collect()
}

/// Fewer than `1/MOSTLY_SHARED` of the keys may be shared by parts for
/// the triangle stage to run in parts.
const MOSTLY_SHARED: usize = 4;

/// How many keys the owner pass found shared by parts, and how many used.
#[inline(never)]
fn shared_keys(own: &[AtomicU8]) -> (usize, usize) {
    let counts = par::map(own.len().div_ceil(VERTICES_PER_ITEM), |i| {
        let c = &own[i * VERTICES_PER_ITEM..own.len().min((i + 1) * VERTICES_PER_ITEM)];
        c.iter().fold((0, 0), |(s, u), o| {
            let o = o.load(Relaxed);
            (s + (o == SHARED) as usize, u + (o != UNSET) as usize)
        })
    });
    counts.into_iter().fold((0, 0), |a, b| (a.0 + b.0, a.1 + b.1))
}

/// What one part of the triangle stage hands on: its summary and the
/// corners of keys it does not own, in slot order.
type PartOut<S> = Result<(Summary, Vec<(Tri<S>, u8, u8)>), BatchError>;

/// Stage 1 for triangles `first..end`, part `p`.
#[allow(clippy::too_many_arguments)]
#[inline(never)]
fn part<S: Real>(mesh: &MeshView<S>, src: &Source<S>, cls: &Classes, first: usize, end: usize, p: u8, own: Option<&[AtomicU8]>, states: States<S>, refd: Option<&[AtomicU8]>) -> PartOut<S> {
    let mut ch = Chunk::default();
    let mut sum = Summary::default();
    let mut shared = Vec::new();
    let mut t0 = first;
    while t0 < end {
        let n = CHUNK.min(end - t0);
        sum = sum.merge(ch.load(mesh, src, cls, t0, n)?);
        let owned = |key: u32| own.is_none_or(|o| o[key as usize].load(Relaxed) == p);
        let rows = ch.rows(n);
        for i in 0..n {
            let (tr, g) = (rows.tri(i), rows.groups[i]);
            // The three corners one by one, so that each corner's position
            // is a constant where `add` is inlined.
            macro_rules! corner {
                ($k:literal) => {{
                    let key = tr.keys[$k];
                    if owned(key) {
                        // SAFETY: this part owns `key` (or is the only part):
                        // no other thread touches its state during this stage.
                        #[allow(unsafe_code)]
                        let (st, fl) = unsafe { states.at(key) };
                        fast::add(st, fl, &tr, g, $k, key);
                    } else {
                        shared.push((tr, g, $k));
                    }
                }};
            }
            corner!(0);
            corner!(1);
            corner!(2);
        }
        if let Some(r) = refd {
            for t in t0..t0 + n {
                for v in vertex_of(mesh, t) {
                    r[v].store(1, Relaxed);
                }
            }
        }
        t0 += n;
    }
    Ok((sum, shared))
}

/// A triangle's vertices (already checked).
#[inline(always)]
fn vertex_of<S>(mesh: &MeshView<S>, t: usize) -> [usize; 3] {
    match mesh.indices {
        Some(ix) => ix[t].map(|i| i as usize),
        None => [3 * t, 3 * t + 1, 3 * t + 2],
    }
}

/// The whole driver (see the [module documentation](self)); `threads` as
/// [`BatchOptions::threads`].
/// `exact_only` sends every key through the exact path (for tests).
pub(crate) fn run<S: Real>(mesh: &MeshView<S>, cls: &Classes, src: Source<S>, threads: Option<usize>, out: &mut VertexFrames<S>, scratch: &mut VertexScratch<S>, exact_only: bool) -> Result<Summary, BatchError> {
    par::install(threads, || run_here(mesh, cls, &src, out, scratch, exact_only))?
}

/// The keys the fast path could not settle: their output vertices and
/// every corner's output vertex within its input vertex.
#[derive(Default)]
struct Exact<S> {
    fans: Vec<FanOut<S>>,
    outs: Vec<(u32, u8)>,
    /// Per input vertex (of those keys): number of output vertices, first in `outs`.
    count: Vec<u32>,
    src: Vec<u32>,
    /// Slots of their corners, ascending, and each one's output vertex.
    slots: Vec<u32>,
    lab: Vec<u32>,
}

fn run_here<S: Real>(mesh: &MeshView<S>, cls: &Classes, src: &Source<S>, out: &mut VertexFrames<S>, scratch: &mut VertexScratch<S>, exact_only: bool) -> Result<Summary, BatchError> {
    let t = mesh.triangle_count()?;
    let nv = mesh.positions.len();
    let welded = cls.members.is_some();
    // Stage 1: contiguous parts, one per thread.
    let mut parts = par::threads().min(MAX_PARTS).min(t.div_ceil(CHUNK)).max(1);
    let split = |parts: usize| {
        let per = t.div_ceil(parts).div_ceil(CHUNK).max(1) * CHUNK;
        (0..=parts).map(|p| (p * per).min(t)).collect::<Vec<usize>>()
    };
    let mut bounds = split(parts);
    if parts > 1 {
        owners(mesh, cls, &bounds, &mut scratch.own)?;
        // Keys shared by parts are added afterwards, one part after the
        // other; where they are many (a vertex order unrelated to the
        // triangle order, as in many OBJ files) one part is faster.
        let (shared, used) = shared_keys(&scratch.own);
        if shared * MOSTLY_SHARED > used {
            parts = 1;
            bounds = split(1);
        }
    }
    let own = (parts > 1).then_some(&scratch.own[..]);
    // The states are neither reset nor initialised: a key's first corner
    // writes its state whole. Only the flags start afresh.
    let state = &mut scratch.state;
    if state.len() < nv {
        state.resize_with(nv, MaybeUninit::uninit);
    }
    let flags = &mut scratch.flags;
    flags.clear();
    flags.resize(nv, 0);
    let refd = &mut scratch.refd;
    if welded {
        refd.truncate(nv);
        par::chunks_mut(refd, VERTICES_PER_ITEM, |_, c| c.iter().for_each(|r| r.store(0, Relaxed)));
        refd.resize_with(nv, || AtomicU8::new(0));
    }
    let refd = welded.then_some(&refd[..]);
    let states = States(state.as_mut_ptr(), flags.as_mut_ptr());
    let results = par::map(parts, |p| part(mesh, src, cls, bounds[p], bounds[p + 1], p as u8, own, states, refd));
    let mut summary = Summary::default();
    let mut shared = Vec::with_capacity(parts);
    for r in results {
        let (s, sh) = r?;
        summary = summary.merge(s);
        shared.push(sh);
    }
    // The corners of shared keys, part after part: slot order.
    for (tr, g, k) in shared.into_iter().flatten() {
        let key = tr.keys[k as usize];
        fast::add(&mut state[key as usize], &mut flags[key as usize], &tr, g, k as usize, key);
    }
    // Stage 2: what each key is.
    let complex = classify(&mut scratch.flags, exact_only);
    let (state, flags) = (&scratch.state[..], &scratch.flags[..]);
    // Stage 3.
    let exact = if complex > 0 { exact(mesh, cls, src, flags)? } else { Exact::default() };
    // Stage 4: numbering in input-vertex order, then the vertices.
    number(cls, flags, &exact, refd, &mut scratch.base, nv);
    let base = &scratch.base[..];
    write_vertices(cls, state, flags, &exact, base, out, nv);
    // Stage 5: the index list over the output vertices.
    write_indices(mesh, &exact, base, &mut out.indices, t);
    Ok(summary)
}

/// Stage 4a: `base[v]`, the first output vertex of input vertex `v`.
#[inline(never)]
fn number<S: Real>(cls: &Classes, flags: &[u8], exact: &Exact<S>, refd: Option<&[AtomicU8]>, base: &mut Vec<u32>, nv: usize) {
    let is_complex = |v: usize| fast::exact(flags[cls.key_of(v) as usize]);
    fit(base, nv + 1, 0);
    base[0] = 0;
    for v in 0..nv {
        let c = if is_complex(v) {
            exact.count[v]
        } else if let Some(r) = refd {
            r[v].load(Relaxed) as u32
        } else {
            fast::one_fan(flags[v]) as u32
        };
        base[v + 1] = base[v] + c;
    }
}

/// Stage 4b: the output vertices.
#[inline(never)]
fn write_vertices<S: Real>(cls: &Classes, state: &[MaybeUninit<KeyState<S>>], flags: &[u8], exact: &Exact<S>, base: &[u32], out: &mut VertexFrames<S>, nv: usize) {
    let is_complex = |v: usize| fast::exact(flags[cls.key_of(v) as usize]);
    let n_out = base[nv] as usize;
    fit(&mut out.dpds, n_out, [zero(); 3]);
    fit(&mut out.dpdt, n_out, [zero(); 3]);
    fit(&mut out.normal, n_out, [zero(); 3]);
    fit(&mut out.normal_scale, n_out, zero());
    fit(&mut out.sign, n_out, 0);
    fit(&mut out.status, n_out, VertexStatus::OK);
    fit(&mut out.remap, n_out, 0);
    {
        let items = nv.div_ceil(VERTICES_PER_ITEM);
        let mut pieces = Vec::with_capacity(items);
        let mut rest = Piece { dpds: &mut out.dpds, dpdt: &mut out.dpdt, normal: &mut out.normal, ba: &mut out.normal_scale, sign: &mut out.sign, status: &mut out.status, remap: &mut out.remap };
        for i in 0..items {
            let (v0, v1) = (i * VERTICES_PER_ITEM, nv.min((i + 1) * VERTICES_PER_ITEM));
            let (a, b) = rest.split((base[v1] - base[v0]) as usize);
            pieces.push((v0..v1, a));
            rest = b;
        }
        par::each(pieces, |_, (vs, p)| {
            let mut o = 0;
            let mut put = |r: &FanOut<S>, st: u8, v: usize| {
                p.dpds[o] = r.dpds;
                p.dpdt[o] = r.dpdt;
                p.normal[o] = r.n;
                p.ba[o] = r.ba;
                p.sign[o] = if r.group == 1 { -1 } else { 1 };
                p.status[o] = VertexStatus(st);
                p.remap[o] = v as u32;
                o += 1;
            };
            for v in vs {
                if base[v + 1] == base[v] {
                    continue;
                }
                if is_complex(v) {
                    let s = exact.src[v] as usize;
                    for &(f, st) in &exact.outs[s..s + exact.count[v] as usize] {
                        put(&exact.fans[f as usize], st, v);
                    }
                } else {
                    let k = cls.key_of(v) as usize;
                    // SAFETY: the key is settled as one fan, so its flags say
                    // SEEN: its first corner wrote its state in this call.
                    #[allow(unsafe_code)]
                    let st = unsafe { state[k].assume_init_ref() };
                    put(&st.acc.finish(fast::group(flags[k])), 0, v);
                }
            }
        });
    }
}

/// Stage 5: the index list over the output vertices.
#[inline(never)]
fn write_indices<S: Real>(mesh: &MeshView<S>, exact: &Exact<S>, base: &[u32], indices: &mut Vec<[u32; 3]>, t: usize) {
    fit(indices, t, [0; 3]);
    let ex = exact;
    par::chunks_mut(indices, CHUNK, |t0, chunk| {
        let mut at = ex.slots.partition_point(|&s| (s as usize) < 3 * t0);
        if ex.slots.get(at).is_none_or(|&s| s as usize >= 3 * (t0 + chunk.len())) {
            // No corner of this chunk went through the exact path.
            for (i, o) in chunk.iter_mut().enumerate() {
                *o = vertex_of(mesh, t0 + i).map(|v| base[v]);
            }
            return;
        }
        for (i, o) in chunk.iter_mut().enumerate() {
            let vs = vertex_of(mesh, t0 + i);
            for k in 0..3 {
                let mut lab = 0;
                if at < ex.slots.len() && ex.slots[at] as usize == 3 * (t0 + i) + k {
                    lab = ex.lab[at];
                    at += 1;
                }
                o[k] = base[vs[k]] + lab;
            }
        }
    });
}

/// Stage 2: settle every key's flags (after which they say what the key
/// is: [`fast::exact`], [`fast::one_fan`] or neither, no corners); returns
/// the number of keys left to the exact path.
#[inline(never)]
fn classify(flags: &mut [u8], exact_only: bool) -> usize {
    let complex = AtomicUsize::new(0);
    par::chunks_mut(flags, VERTICES_PER_ITEM, |_, fl| {
        let mut n = 0;
        for s in fl {
            if exact_only && *s != 0 {
                *s |= COMPLEX;
            }
            n += fast::settle(s) as usize;
        }
        complex.fetch_add(n, Relaxed);
    });
    complex.into_inner()
}

/// Stage 3: the keys marked [`COMPLEX`], by the exact path.
#[inline(never)]
fn exact<S: Real>(mesh: &MeshView<S>, cls: &Classes, src: &Source<S>, flags: &[u8]) -> Result<Exact<S>, BatchError> {
    let t = mesh.triangle_count()?;
    let nv = mesh.positions.len();
    let is_complex = |v: usize| fast::exact(flags[cls.key_of(v) as usize]);
    // Their corners, in slot order: (slot, vertex).
    let lists = par::map(t.div_ceil(CHUNK), |c| {
        let mut l = Vec::new();
        for tt in c * CHUNK..t.min((c + 1) * CHUNK) {
            for (k, v) in vertex_of(mesh, tt).into_iter().enumerate() {
                if is_complex(v) {
                    l.push(((3 * tt + k) as u32, v as u32));
                }
            }
        }
        l
    });
    let corners: Vec<(u32, u32)> = lists.concat();
    // Their triangles' records, computed again.
    let mut tri_of = Vec::new();
    let mut rec = Vec::with_capacity(corners.len());
    for &(s, _) in &corners {
        if tri_of.last() != Some(&(s / 3)) {
            tri_of.push(s / 3);
        }
        rec.push(tri_of.len() as u32 - 1);
    }
    let sub_ix: Vec<[u32; 3]> = tri_of.iter().map(|&tt| vertex_of(mesh, tt as usize).map(|v| v as u32)).collect();
    let sub = MeshView { positions: mesh.positions, uvs: mesh.uvs, indices: Some(&sub_ix) };
    let (sub_f, sub_s): (Vec<_>, Vec<_>) = match src {
        Source::Frames(f, s) => tri_of.iter().map(|&tt| (f[tt as usize], s[tt as usize])).unzip(),
        Source::Compute(_) => (Vec::new(), Vec::new()),
    };
    let sub_src = match src {
        Source::Frames(..) => Source::Frames(&sub_f, &sub_s),
        Source::Compute(o) => Source::Compute(o),
    };
    let n = tri_of.len();
    let recs = par::map(n.div_ceil(CHUNK), |c| -> Result<(Vec<Tri<S>>, Vec<u8>), BatchError> {
        let mut ch = Chunk::default();
        let m = CHUNK.min(n - c * CHUNK);
        ch.load(&sub, &sub_src, cls, c * CHUNK, m)?;
        let rows = ch.rows(m);
        Ok(((0..m).map(|i| rows.tri(i)).collect(), rows.groups.to_vec()))
    });
    let (mut tris, mut groups) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for r in recs {
        let (a, b) = r?;
        tris.extend(a);
        groups.extend(b);
    }
    // The corners by key (a stable sort: slot order within a key).
    let mut entries: Vec<Entry> = corners.iter().zip(&rec).enumerate().map(|(at, (&(slot, v), &r))| Entry { key: cls.key_of(v as usize), slot, v, rec: r, at: at as u32 }).collect();
    entries.sort_by_key(|e| e.key);
    // Work items of whole keys.
    let mut items = Vec::new();
    let mut i = 0;
    while i < entries.len() {
        let mut j = (i + CORNERS_PER_ITEM).min(entries.len());
        while j < entries.len() && entries[j].key == entries[j - 1].key {
            j += 1;
        }
        items.push(i..j);
        i = j;
    }
    let lab: Vec<AtomicU32> = (0..corners.len()).map(|_| AtomicU32::new(0)).collect();
    let outs: Vec<KeysOut<S>> = par::map_owned(items, |_, range| {
        let mut g = Gather::default();
        let mut o = KeysOut::default();
        let es = &entries[range];
        let mut a = 0;
        while a < es.len() {
            let mut b = a + 1;
            while b < es.len() && es[b].key == es[a].key {
                b += 1;
            }
            g.key(&es[a..b], &tris, &groups, cls, &mut o, &lab);
            a = b;
        }
        o
    });
    let mut ex = Exact { count: vec![0; nv], src: vec![0; nv], ..Default::default() };
    for o in outs {
        let (f0, s0) = (ex.fans.len() as u32, ex.outs.len() as u32);
        ex.fans.extend(o.fans);
        ex.outs.extend(o.outs.into_iter().map(|(f, st)| (f + f0, st)));
        for (v, c, s) in o.verts {
            ex.count[v as usize] = c;
            ex.src[v as usize] = s + s0;
        }
    }
    ex.slots = corners.iter().map(|c| c.0).collect();
    ex.lab = lab.into_iter().map(AtomicU32::into_inner).collect();
    Ok(ex)
}

/// Mutable pieces of the output arrays, split by vertex range.
struct Piece<'a, S> {
    dpds: &'a mut [[S; 3]],
    dpdt: &'a mut [[S; 3]],
    normal: &'a mut [[S; 3]],
    ba: &'a mut [S],
    sign: &'a mut [i8],
    status: &'a mut [VertexStatus],
    remap: &'a mut [u32],
}

impl<'a, S> Piece<'a, S> {
    fn split(self, n: usize) -> (Piece<'a, S>, Piece<'a, S>) {
        let (a0, b0) = self.dpds.split_at_mut(n);
        let (a1, b1) = self.dpdt.split_at_mut(n);
        let (a2, b2) = self.normal.split_at_mut(n);
        let (a3, b3) = self.ba.split_at_mut(n);
        let (a4, b4) = self.sign.split_at_mut(n);
        let (a5, b5) = self.status.split_at_mut(n);
        let (a6, b6) = self.remap.split_at_mut(n);
        (
            Piece { dpds: a0, dpdt: a1, normal: a2, ba: a3, sign: a4, status: a5, remap: a6 },
            Piece { dpds: b0, dpdt: b1, normal: b2, ba: b3, sign: b4, status: b5, remap: b6 },
        )
    }
}
