//! The per-vertex batch driver behind [`crate::vertex`]: threaded, and the
//! same bit for bit for any thread count.
//!
//! 1. **Triangles** (parallel over contiguous parts, [`batch::CHUNK`]
//!    triangles at a time): the batch kernel's frames go into a buffer the
//!    size of one chunk and are reduced at once to what the gather needs
//!    (`∂p/∂s`, `∂p/∂t`, `n̂`, `b/a`, the three corner angles, the corners'
//!    pooling keys, the sign group); the per-triangle frames of the whole
//!    mesh are never stored. Each part also counts its corners per vertex.
//! 2. **Adjacency**: the corners of every vertex in slot order, by a
//!    counting sort per part ([`adjacency::corners`], one table per part,
//!    read part after part).
//! 3. **Fans** (parallel over ranges of keys): each pooling key's corners
//!    are split into fans ([`fan::fans`]) and each fan is accumulated in a
//!    fixed order (its corners in slot order), so no sum depends on which
//!    thread ran it. Each input vertex's output vertices are decided here.
//! 4. **Output** (parallel over ranges of vertices, then of triangles):
//!    output vertices are numbered by a prefix sum in input-vertex order
//!    and written; the index list is re-numbered.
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

use crate::adjacency::{self, Classes, Corners};
use crate::batch::{self, corner_indices, BatchError, BatchOptions, MeshView, Stores, Summary, CHUNK};
use crate::fan::{self, Corner, HARD_EDGE_COSINE};
use crate::frame::Status;
use crate::par;
use crate::scalar::Real;
use crate::vertex::{VertexFrames, VertexStatus};
use core::sync::atomic::{AtomicU32, Ordering::Relaxed};

/// Where the per-triangle frames come from.
pub(crate) enum Source<'a, S> {
    /// Already computed ([`batch::frames`] in direction mode).
    Frames(&'a [[[S; 3]; 3]], &'a [Status]),
    /// Computed here, chunk by chunk, with these options.
    Compute(&'a BatchOptions),
}

/// What the gather needs of one triangle.
#[derive(Clone, Copy, Default)]
struct Tri<S> {
    dpds: [S; 3],
    dpdt: [S; 3],
    /// Unit normal (OK triangles); the fallback matrix's third row otherwise.
    n: [S; 3],
    ba: S,
    angle: [S; 3],
    keys: [u32; 3],
}

/// Group of a degenerate triangle.
const DEGENERATE: u8 = u8::MAX;
/// No fan.
const NONE: u32 = u32::MAX;
/// Keys per work item of the fan stage, vertices per work item of the output.
const KEYS_PER_ITEM: usize = 2048;

/// A fan's result (or a key's fallback).
#[derive(Clone, Copy)]
struct FanOut<S> {
    dpds: [S; 3],
    dpdt: [S; 3],
    n: [S; 3],
    ba: S,
    /// Angle weight (for "the heaviest fan").
    w: S,
    /// Sign group (0, 1), or 2 for a key's fallback.
    group: u8,
}

/// What one range of keys produced.
#[derive(Default)]
struct KeysOut<S> {
    fans: Vec<FanOut<S>>,
    /// Output vertices of each input vertex of these keys: (fan, status).
    outs: Vec<(u32, u8)>,
}

fn zero<S: Real>() -> S {
    S::from_f64(0.0)
}
fn dot<S: Real>(a: [S; 3], b: [S; 3]) -> S {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn sub<S: Real>(a: [S; 3], b: [S; 3]) -> [S; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn cross<S: Real>(a: [S; 3], b: [S; 3]) -> [S; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
fn scale<S: Real>(a: [S; 3], k: S) -> [S; 3] {
    [a[0] * k, a[1] * k, a[2] * k]
}
fn add_to<S: Real>(acc: &mut [S; 3], v: [S; 3], w: S) {
    for k in 0..3 {
        acc[k] = acc[k] + w * v[k];
    }
}
fn unit<S: Real>(v: [S; 3]) -> Option<[S; 3]> {
    let l = dot(v, v).sqrt();
    if l > S::from_f64(1e-300) && l.to_f64().is_finite() {
        Some(scale(v, S::from_f64(1.0) / l))
    } else {
        None
    }
}

/// `atan2(y, x)` for `y ≥ 0` in `f32`: `a·P(a²)` on `a = min/max ∈ [0, 1]`
/// (a least-squares fit of `atan(a)/a` in relative error, 1.6e-8 in exact
/// arithmetic; below 4·2⁻²⁴ evaluated in `f32`, octant included). Zero for
/// a zero or non-finite argument.
#[inline(always)]
pub fn atan2_f32(y: f32, x: f32) -> f32 {
    const P: [f32; 9] = [
        0.999_999_98,
        -0.333_330_67,
        0.199_924_84,
        -0.142_025_7,
        0.106_367_54,
        -0.074_954_45,
        0.042_587_608,
        -0.016_005_03,
        0.002_834_064_3,
    ];
    // Branch-free (selects), so that a loop over corners runs on vector lanes.
    let ax = x.abs();
    let swap = y > ax;
    let lo = if swap { ax } else { y };
    let hi = if swap { y } else { ax };
    let a = lo / hi;
    let t = a * a;
    let mut p = P[8];
    for &c in P[..8].iter().rev() {
        p = p * t + c;
    }
    let r = a * p;
    let r = if swap { core::f32::consts::FRAC_PI_2 - r } else { r };
    let r = if x < 0.0 { core::f32::consts::PI - r } else { r };
    #[allow(clippy::eq_op)]
    let finite = hi > 0.0 && hi < f32::INFINITY && lo == lo;
    if finite {
        r
    } else {
        0.0
    }
}

/// The angle between `e1` and `e2`: `atan2(|e1 × e2|, e1 · e2)`.
#[inline(always)]
fn angle<S: Real>(e1: [S; 3], e2: [S; 3]) -> S {
    let c = cross(e1, e2);
    let (y, x) = (dot(c, c).sqrt(), dot(e1, e2));
    if S::EPSILON > 1e-10 {
        S::from_f64(atan2_f32(y.to_f64() as f32, x.to_f64() as f32) as f64)
    } else {
        let a = y.to_f64().atan2(x.to_f64());
        S::from_f64(if a.is_finite() { a } else { 0.0 })
    }
}

/// The corner angles (in positional space) of triangles `0..n` from their
/// corner positions, `p[corner][axis][triangle]`: one plane per coordinate,
/// so that the loop runs on vector lanes.
fn corner_angles<S: Real>(p: &[[Vec<S>; 3]; 3], out: &mut [[S; 3]]) {
    for (i, o) in out.iter_mut().enumerate() {
        let q = |k: usize| [p[k][0][i], p[k][1][i], p[k][2][i]];
        let (a, b, c) = (q(0), q(1), q(2));
        *o = [angle(sub(b, a), sub(c, a)), angle(sub(c, b), sub(a, b)), angle(sub(a, c), sub(b, c))];
    }
}

/// One triangle reduced to what the gather needs, and its sign group.
fn reduce<S: Real>(mesh: &MeshView<S>, ix: [usize; 3], key: &[u32], m: &[[S; 3]; 3], st: Status) -> (Tri<S>, u8) {
    let keys = ix.map(|v| key[v]);
    if !st.is_ok() {
        return (Tri { dpds: m[0], dpdt: m[1], n: m[2], keys, ..Default::default() }, DEGENERATE);
    }
    let c = ix.map(|v| mesh.uvs[v]);
    let d0 = [c[1][0] - c[0][0], c[1][1] - c[0][1]];
    let d1 = [c[2][0] - c[1][0], c[2][1] - c[1][1]];
    let group = ((d0[0] * d1[1] - d1[0] * d0[1]) < zero()) as u8;
    let tri = Tri {
        dpds: m[0],
        dpdt: m[1],
        n: unit(m[2]).unwrap_or([zero(); 3]),
        ba: dot(m[2], m[2]).sqrt(),
        angle: [zero(); 3],
        keys,
    };
    (tri, group)
}

/// A part's summary and corner count per vertex.
type PartResult = Result<(Summary, Vec<u32>), BatchError>;

/// Stage 1 for triangles `first..first + tris.len()`: records, groups and
/// the part's corner count per vertex.
fn part<S: Real>(mesh: &MeshView<S>, src: &Source<S>, key: &[u32], first: usize, tris: &mut [Tri<S>], groups: &mut [u8]) -> PartResult {
    let nv = mesh.positions.len();
    let mut count = vec![0u32; nv];
    let mut sum = Summary::default();
    let (mut mb, mut sb) = (Vec::new(), Vec::new());
    let mut pos: [[Vec<S>; 3]; 3] = Default::default();
    let mut angles = Vec::new();
    for (c, (tc, gc)) in tris.chunks_mut(CHUNK).zip(groups.chunks_mut(CHUNK)).enumerate() {
        let t0 = first + c * CHUNK;
        let (ms, ss): (&[[[S; 3]; 3]], &[Status]) = match src {
            Source::Frames(f, s) => (&f[t0..t0 + tc.len()], &s[t0..t0 + tc.len()]),
            Source::Compute(opts) => {
                mb.resize(tc.len(), [[zero::<S>(); 3]; 3]);
                sb.resize(tc.len(), Status::OK);
                let one = BatchOptions { threads: Some(1), stores: Stores::Cached, ..**opts };
                sum = merge(sum, batch::frames_range(mesh, &one, t0, &mut mb, &mut sb)?);
                (&mb, &sb)
            }
        };
        let n = tc.len();
        for plane in pos.iter_mut().flatten() {
            plane.resize(n, zero());
        }
        angles.resize(n, [zero(); 3]);
        for i in 0..n {
            let ix = corner_indices(mesh, t0 + i, nv)?;
            for (k, &v) in ix.iter().enumerate() {
                count[v] += 1;
                for a in 0..3 {
                    pos[k][a][i] = mesh.positions[v][a];
                }
            }
            (tc[i], gc[i]) = reduce(mesh, ix, key, &ms[i], ss[i]);
        }
        corner_angles(&pos, &mut angles);
        for (t, a) in tc.iter_mut().zip(&angles) {
            t.angle = *a;
        }
    }
    Ok((sum, count))
}

fn merge(a: Summary, b: Summary) -> Summary {
    Summary {
        triangles: a.triangles + b.triangles,
        ok: a.ok + b.ok,
        degenerate_positions: a.degenerate_positions + b.degenerate_positions,
        degenerate_uvs: a.degenerate_uvs + b.degenerate_uvs,
        non_finite: a.non_finite + b.non_finite,
        out_of_range: a.out_of_range + b.out_of_range,
        mirrored: a.mirrored + b.mirrored,
    }
}

fn atomics(n: usize) -> Vec<AtomicU32> {
    par::map(n, |_| AtomicU32::new(0))
}

/// The whole driver (see the [module documentation](self)); `threads` as
/// [`BatchOptions::threads`].
pub(crate) fn run<S: Real>(mesh: &MeshView<S>, cls: &Classes, src: Source<S>, threads: Option<usize>) -> Result<(VertexFrames<S>, Summary), BatchError> {
    par::install(threads, || run_here(mesh, cls, &src))?
}

fn run_here<S: Real>(mesh: &MeshView<S>, cls: &Classes, src: &Source<S>) -> Result<(VertexFrames<S>, Summary), BatchError> {
    let t = mesh.triangle_count()?;
    let nv = mesh.positions.len();
    // Stage 1: contiguous parts, one per thread (at most 8: each holds a
    // count per vertex).
    let parts = par::threads().min(8).min(t.div_ceil(CHUNK)).max(1);
    let per = t.div_ceil(parts).div_ceil(CHUNK).max(1) * CHUNK;
    let bounds: Vec<usize> = (0..=parts).map(|p| (p * per).min(t)).collect();
    let mut tris = vec![Tri::<S>::default(); t];
    let mut groups = vec![0u8; t];
    let mut results: Vec<Option<PartResult>> = (0..parts).map(|_| None).collect();
    {
        let mut items = Vec::with_capacity(parts);
        let (mut tr, mut gr, mut rr) = (&mut tris[..], &mut groups[..], &mut results[..]);
        for p in 0..parts {
            let n = bounds[p + 1] - bounds[p];
            let (a, b) = tr.split_at_mut(n);
            let (c, d) = gr.split_at_mut(n);
            let (e, f) = rr.split_at_mut(1);
            items.push((bounds[p], a, c, &mut e[0]));
            (tr, gr, rr) = (b, d, f);
        }
        par::each(items, |_, (first, a, c, r)| *r = Some(part(mesh, src, &cls.key, first, a, c)));
    }
    let mut summary = Summary::default();
    let mut counts = Vec::with_capacity(parts);
    for r in results {
        let (s, c) = r.expect("every part ran")?;
        summary = merge(summary, s);
        counts.push(c);
    }
    // Stage 2.
    let vertex = |t: usize| match mesh.indices {
        Some(ix) => ix[t].map(|i| i as usize),
        None => [3 * t, 3 * t + 1, 3 * t + 2],
    };
    let adj = adjacency::corners(&bounds, counts, vertex);
    // Stage 3.
    // Each corner's output vertex within its input vertex, later the output index.
    let lab: Vec<[AtomicU32; 3]> = par::map(t, |_| Default::default());
    let count = atomics(nv);
    let src_at = atomics(nv);
    let items = nv.div_ceil(KEYS_PER_ITEM);
    let keys_out: Vec<KeysOut<S>> = par::map(items, |i| {
        let mut out = KeysOut::default();
        let mut g = Gather::default();
        let end = nv.min((i + 1) * KEYS_PER_ITEM);
        let mut k = i * KEYS_PER_ITEM;
        while k < end {
            let next = end.min(k + KEY_BATCH);
            g.load(k..next, cls, &adj, &tris, &groups);
            for span in 0..g.spans.len() {
                g.key(span, cls, &mut out, &lab, &count, &src_at);
            }
            k = next;
        }
        out
    });
    drop(tris);
    drop(groups);
    // Stage 4: numbering in input-vertex order.
    let mut base = vec![0u32; nv + 1];
    for v in 0..nv {
        base[v + 1] = base[v] + count[v].load(Relaxed);
    }
    let n_out = base[nv] as usize;
    let mut out = VertexFrames::<S> {
        dpds: vec![[zero(); 3]; n_out],
        dpdt: vec![[zero(); 3]; n_out],
        normal: vec![[zero(); 3]; n_out],
        normal_scale: vec![zero(); n_out],
        sign: vec![0; n_out],
        status: vec![VertexStatus::OK; n_out],
        remap: vec![0; n_out],
        indices: Vec::new(),
    };
    {
        let mut pieces = Vec::with_capacity(items);
        let mut rest = Piece { dpds: &mut out.dpds, dpdt: &mut out.dpdt, normal: &mut out.normal, ba: &mut out.normal_scale, sign: &mut out.sign, status: &mut out.status, remap: &mut out.remap };
        for i in 0..items {
            let (v0, v1) = (i * KEYS_PER_ITEM, nv.min((i + 1) * KEYS_PER_ITEM));
            let (a, b) = rest.split((base[v1] - base[v0]) as usize);
            pieces.push((v0..v1, a));
            rest = b;
        }
        par::each(pieces, |_, (vs, p)| {
            let mut o = 0;
            for v in vs {
                let k = cls.key[v] as usize;
                let ko = &keys_out[k / KEYS_PER_ITEM];
                let s = src_at[v].load(Relaxed) as usize;
                for &(f, st) in &ko.outs[s..s + count[v].load(Relaxed) as usize] {
                    let r = &ko.fans[f as usize];
                    p.dpds[o] = r.dpds;
                    p.dpdt[o] = r.dpdt;
                    p.normal[o] = r.n;
                    p.ba[o] = r.ba;
                    p.sign[o] = if r.group == 1 { -1 } else { 1 };
                    p.status[o] = VertexStatus(st);
                    p.remap[o] = v as u32;
                    o += 1;
                }
            }
        });
    }
    let mut lab = lab;
    par::chunks_mut(&mut lab, CHUNK, |t0, chunk| {
        for (i, o) in chunk.iter_mut().enumerate() {
            let vs = vertex(t0 + i);
            for k in 0..3 {
                *o[k].get_mut() += base[vs[k]];
            }
        }
    });
    // The same memory, as plain integers (an in-place collect).
    out.indices = lab.into_iter().map(|o| o.map(AtomicU32::into_inner)).collect();
    Ok((out, summary))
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

/// Running sums of one fan.
#[derive(Clone, Copy, Default)]
struct Acc<S> {
    w: S,
    dpds: [S; 3],
    dpdt: [S; 3],
    n: [S; 3],
    ba: S,
}

/// Keys whose corners are read together: the records of a few keys'
/// corners are copied in one burst of independent loads (which the CPU
/// overlaps), then each key works from the copies.
const KEY_BATCH: usize = 16;

/// Stage 3's buffers, reused from key to key.
#[derive(Default)]
struct Gather<S> {
    /// (key, first, end) into `gathered`, `recs` and `grp`, per key loaded.
    spans: Vec<(u32, usize, usize)>,
    /// (slot, input vertex) of every corner of the keys loaded.
    gathered: Vec<(u32, u32)>,
    recs: Vec<Tri<S>>,
    grp: Vec<u8>,
    corners: Vec<Corner>,
    slot: Vec<u32>,
    vert: Vec<u32>,
    parent: Vec<u32>,
    acc: Vec<Acc<S>>,
    fan_at: Vec<u32>,
    by_vertex: Vec<u32>,
    here: Vec<(u8, u32, bool)>,
    scratch: fan::Scratch,
}

impl<S: Real> Gather<S> {
    /// The corners of keys `keys` (those that are keys), and copies of
    /// their triangles' records.
    fn load(&mut self, keys: core::ops::Range<usize>, cls: &Classes, adj: &Corners, tris: &[Tri<S>], groups: &[u8]) {
        self.spans.clear();
        self.gathered.clear();
        for k in keys {
            if cls.key[k] != k as u32 {
                continue;
            }
            let first = self.gathered.len();
            let members = cls.of(k as u32);
            for &v in members {
                self.gathered.extend(adj.of(v).map(|s| (s, v)));
            }
            if members.len() > 1 {
                self.gathered[first..].sort_unstable();
            }
            self.spans.push((k as u32, first, self.gathered.len()));
        }
        self.recs.clear();
        self.grp.clear();
        for &(s, _) in &self.gathered {
            let t = (s / 3) as usize;
            self.recs.push(tris[t]);
            self.grp.push(groups[t]);
        }
    }

    /// The fans of the `span`-th key loaded, and the output vertices of
    /// every input vertex pooled under it.
    fn key(&mut self, span: usize, cls: &Classes, out: &mut KeysOut<S>, lab: &[[AtomicU32; 3]], count: &[AtomicU32], src_at: &[AtomicU32]) {
        let (k, first, end) = self.spans[span];
        let members = cls.of(k);
        let (recs, grp) = (&self.recs[first..end], &self.grp[first..end]);
        self.corners.clear();
        self.slot.clear();
        self.vert.clear();
        for (i, &(s, v)) in self.gathered[first..end].iter().enumerate() {
            self.corners.push(Corner { tri: s / 3, keys: recs[i].keys, pos: (s % 3) as u8, usable: grp[i] != DEGENERATE });
            self.slot.push(s);
            self.vert.push(v);
        }
        let m = self.corners.len();
        if m == 0 {
            return;
        }
        let cs = &self.corners;
        let joinable = |i: usize, j: usize| {
            let (na, nb) = (recs[i].n, recs[j].n);
            let cos = na[0].to_f64() * nb[0].to_f64() + na[1].to_f64() * nb[1].to_f64() + na[2].to_f64() * nb[2].to_f64();
            grp[i] == grp[j] && !cos.is_nan() && cos >= HARD_EDGE_COSINE
        };
        fan::fans(cs, k, joinable, &mut self.parent, &mut self.scratch);
        // Accumulate each fan in slot order; the degenerate corners into the
        // key's fallback (the plain mean of their fallback matrices).
        self.acc.clear();
        self.acc.resize(m, Acc::default());
        let mut fb_count = 0usize;
        let mut fb = [[zero::<S>(); 3]; 3];
        for i in 0..m {
            let c = &self.corners[i];
            let tr = &recs[i];
            if !c.usable {
                fb_count += 1;
                let one = S::from_f64(1.0);
                add_to(&mut fb[0], tr.dpds, one);
                add_to(&mut fb[1], tr.dpdt, one);
                add_to(&mut fb[2], tr.n, one);
                continue;
            }
            let w = tr.angle[c.pos as usize];
            let a = &mut self.acc[self.parent[i] as usize];
            a.w = a.w + w;
            add_to(&mut a.dpds, tr.dpds, w);
            add_to(&mut a.dpdt, tr.dpdt, w);
            add_to(&mut a.n, tr.n, w);
            a.ba = a.ba + w * tr.ba;
        }
        // Finished fans, numbered in root (slot) order.
        self.fan_at.clear();
        self.fan_at.resize(m, NONE);
        let mut best = NONE;
        for i in 0..m {
            if self.corners[i].usable && self.parent[i] == i as u32 {
                let a = self.acc[i];
                let inv = S::from_f64(1.0) / a.w;
                let n = unit(a.n).or_else(|| unit(cross(a.dpds, a.dpdt))).unwrap_or([zero(), zero(), S::from_f64(1.0)]);
                let f = out.fans.len() as u32;
                self.fan_at[i] = f;
                out.fans.push(FanOut { dpds: scale(a.dpds, inv), dpdt: scale(a.dpdt, inv), n, ba: a.ba * inv, w: a.w, group: grp[i] });
                if best == NONE || heavier(&out.fans, f, best) {
                    best = f;
                }
            }
        }
        let mut fallback = NONE;
        // Output vertices, member by member.
        self.by_vertex.clear();
        self.by_vertex.extend(0..m as u32);
        if members.len() > 1 {
            let vert = &self.vert;
            self.by_vertex.sort_by_key(|&i| (vert[i as usize], i));
        }
        let mut i = 0;
        while i < m {
            let v = self.vert[self.by_vertex[i] as usize];
            let mut j = i;
            while j < m && self.vert[self.by_vertex[j] as usize] == v {
                j += 1;
            }
            let cs = &self.by_vertex[i..j];
            // This vertex's own heaviest fan (for its degenerate corners).
            let mut own = NONE;
            for &c in cs {
                let c = c as usize;
                if self.corners[c].usable {
                    let f = self.fan_at[self.parent[c] as usize];
                    if own == NONE || heavier(&out.fans, f, own) {
                        own = f;
                    }
                }
            }
            self.here.clear();
            for &c in cs {
                let c = c as usize;
                let (f, borrowed) = if self.corners[c].usable {
                    (self.fan_at[self.parent[c] as usize], false)
                } else if own != NONE {
                    (own, true)
                } else if best != NONE {
                    (best, true)
                } else {
                    if fallback == NONE {
                        fallback = out.fans.len() as u32;
                        out.fans.push(fallback_out(fb, fb_count));
                    }
                    (fallback, true)
                };
                match self.here.iter_mut().find(|e| e.1 == f) {
                    Some(e) => e.2 |= borrowed,
                    None => self.here.push((out.fans[f as usize].group, f, borrowed)),
                }
            }
            self.here.sort_unstable_by_key(|e| (e.0, e.1));
            count[v as usize].store(self.here.len() as u32, Relaxed);
            src_at[v as usize].store(out.outs.len() as u32, Relaxed);
            let split = if self.here.len() > 1 { VertexStatus::SPLIT.0 } else { 0 };
            for &(g, f, b) in &self.here {
                let st = split
                    | if g == 2 {
                        VertexStatus::FALLBACK.0
                    } else if b {
                        VertexStatus::BORROWED.0
                    } else {
                        0
                    };
                out.outs.push((f, st));
            }
            for &c in cs {
                let c = c as usize;
                let f = if self.corners[c].usable {
                    self.fan_at[self.parent[c] as usize]
                } else if own != NONE {
                    own
                } else if best != NONE {
                    best
                } else {
                    fallback
                };
                let at = self.here.iter().position(|e| e.1 == f).unwrap_or(0);
                let s = self.slot[c] as usize;
                lab[s / 3][s % 3].store(at as u32, Relaxed);
            }
            i = j;
        }
    }
}

/// Whether fan `a` outweighs fan `b` (ties: the earlier fan).
fn heavier<S: Real>(fans: &[FanOut<S>], a: u32, b: u32) -> bool {
    let (wa, wb) = (fans[a as usize].w, fans[b as usize].w);
    wa > wb || (wa == wb && a < b)
}

/// A key all of whose triangles are degenerate: the mean of their fallback
/// matrices, `b/a = 1`, sign `+1` (the identity when it has no normal).
fn fallback_out<S: Real>(rows: [[S; 3]; 3], count: usize) -> FanOut<S> {
    let inv = S::from_f64(1.0 / count.max(1) as f64);
    let r = rows.map(|row| scale(row, inv));
    let one = S::from_f64(1.0);
    let (dpds, dpdt, n) = match unit(r[2]) {
        Some(n) => (r[0], r[1], n),
        None => ([one, zero(), zero()], [zero(), one, zero()], [zero(), zero(), one]),
    };
    FanOut { dpds, dpdt, n, ba: one, w: zero(), group: 2 }
}
