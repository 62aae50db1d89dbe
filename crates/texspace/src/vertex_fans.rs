//! The exact fan path of the per-vertex driver ([`crate::vertex_reduce`]):
//! for the pooling keys the fast path cannot settle (a mirror line or a
//! hard edge through them, a degenerate triangle, several fans, an unusual
//! topology), the corners of each key are split into fans ([`fan::fans`])
//! and each fan is accumulated in slot order; each input vertex's output
//! vertices are decided here. Keys are independent, so ranges of them run
//! in parallel with the same result.

use crate::adjacency::Classes;
use crate::fan::{self, Corner, HARD_EDGE_COSINE};
use crate::scalar::Real;
use crate::vertex::VertexStatus;
use crate::vertex_records::{vec3, Tri, BA, DPDS, DPDT, N, PACKED, W};
use crate::vertex_reduce::{add_to, cross, scale, unit, zero, DEGENERATE};
use core::sync::atomic::{AtomicU32, Ordering::Relaxed};

/// No fan.
const NONE: u32 = u32::MAX;

/// A fan's result (or a key's fallback).
#[derive(Clone, Copy)]
pub(crate) struct FanOut<S> {
    pub dpds: [S; 3],
    pub dpdt: [S; 3],
    pub n: [S; 3],
    pub ba: S,
    /// Angle weight (for "the heaviest fan").
    pub w: S,
    /// Sign group (0, 1), or 2 for a key's fallback.
    pub group: u8,
}

/// What one range of keys produced.
#[derive(Default)]
pub(crate) struct KeysOut<S> {
    pub fans: Vec<FanOut<S>>,
    /// Output vertices of each input vertex of these keys: (fan, status).
    pub outs: Vec<(u32, u8)>,
    /// (input vertex, its number of output vertices, its first entry in `outs`).
    pub verts: Vec<(u32, u32, u32)>,
}

/// Running sums of one fan, packed as the records' values
/// ([`Tri::v`]): the angle sum, then `Σ w·∂p/∂s`, `Σ w·∂p/∂t`, `Σ w·n̂`,
/// `Σ w·b/a`.
#[derive(Clone, Copy)]
pub(crate) struct Acc<S> {
    pub s: [S; PACKED],
}

impl<S: Real> Default for Acc<S> {
    fn default() -> Self {
        Acc { s: [zero(); PACKED] }
    }
}

impl<S: Real> Acc<S> {
    /// Add one corner of weight `w` (the corner angle): the one order of
    /// operations both paths use, so that they agree bit for bit (each sum
    /// `s + w·x`, the weight's own as `s + w·1`).
    #[inline(always)]
    pub fn add(&mut self, tr: &Tri<S>, w: S) {
        for (s, &x) in self.s.iter_mut().zip(&tr.v) {
            *s = *s + w * x;
        }
    }

    /// The sums of one corner of weight `w`, as [`Acc::add`] forms them
    /// from zero (`0 + w·x`, which keeps the sign of a zero as the add does).
    #[inline(always)]
    pub fn first(tr: &Tri<S>, w: S) -> Acc<S> {
        Acc { s: tr.v.map(|x| zero::<S>() + w * x) }
    }

    /// The fan's means: `∂p/∂s`, `∂p/∂t` and `b/a` divided by the angle sum,
    /// the normal normalised (failing that, that of `∂p/∂s × ∂p/∂t`, then `+z`).
    #[inline]
    pub fn finish(&self, group: u8) -> FanOut<S> {
        let (w, dpds, dpdt) = (self.s[W], vec3(&self.s, DPDS), vec3(&self.s, DPDT));
        let inv = S::from_f64(1.0) / w;
        let n = unit(vec3(&self.s, N)).or_else(|| unit(cross(dpds, dpdt))).unwrap_or([zero(), zero(), S::from_f64(1.0)]);
        FanOut { dpds: scale(dpds, inv), dpdt: scale(dpdt, inv), n, ba: self.s[BA] * inv, w, group }
    }
}

/// One corner at a key the exact path settles.
#[derive(Clone, Copy)]
pub(crate) struct Entry {
    pub key: u32,
    /// Slot number `3·triangle + corner`.
    pub slot: u32,
    /// Input vertex.
    pub v: u32,
    /// Index of its triangle's record.
    pub rec: u32,
    /// Index of the corner in slot order (where its label goes).
    pub at: u32,
}

/// The exact path's buffers, reused from key to key.
#[derive(Default)]
pub(crate) struct Gather<S> {
    /// (slot, input vertex, label index) of every corner of the key loaded.
    gathered: Vec<(u32, u32, u32)>,
    recs: Vec<Tri<S>>,
    grp: Vec<u8>,
    corners: Vec<Corner>,
    parent: Vec<u32>,
    acc: Vec<Acc<S>>,
    fan_at: Vec<u32>,
    by_vertex: Vec<u32>,
    here: Vec<(u8, u32, bool)>,
    scratch: fan::Scratch,
}

impl<S: Real> Gather<S> {
    /// The fans of one key from its corners (`entries`, in slot order) and
    /// the records of their triangles, and the output vertices of every
    /// input vertex pooled under it: appended to `out`, each corner's
    /// output vertex (within its input vertex) stored in `lab[entry.at]`.
    pub fn key(&mut self, entries: &[Entry], tris: &[Tri<S>], groups: &[u8], cls: &Classes, out: &mut KeysOut<S>, lab: &[AtomicU32]) {
        let Some(k) = entries.first().map(|e| e.key) else { return };
        self.gathered.clear();
        self.recs.clear();
        self.grp.clear();
        self.corners.clear();
        for e in entries {
            let tr = tris[e.rec as usize];
            let g = groups[e.rec as usize];
            self.gathered.push((e.slot, e.v, e.at));
            self.corners.push(Corner { tri: e.slot / 3, keys: tr.keys, pos: (e.slot % 3) as u8, usable: g != DEGENERATE });
            self.recs.push(tr);
            self.grp.push(g);
        }
        let members = cls.of(k);
        let m = self.corners.len();
        let (recs, grp) = (&self.recs, &self.grp);
        let joinable = |i: usize, j: usize| {
            let (na, nb) = (recs[i].n(), recs[j].n());
            let cos = na[0].to_f64() * nb[0].to_f64() + na[1].to_f64() * nb[1].to_f64() + na[2].to_f64() * nb[2].to_f64();
            grp[i] == grp[j] && !cos.is_nan() && cos >= HARD_EDGE_COSINE
        };
        fan::fans(&self.corners, k, joinable, &mut self.parent, &mut self.scratch);
        // Accumulate each fan in slot order; the degenerate corners into the
        // key's fallback (the plain mean of their fallback matrices).
        self.acc.clear();
        self.acc.resize(m, Acc::default());
        let mut fb_count = 0usize;
        let mut fb = [[zero::<S>(); 3]; 3];
        for i in 0..m {
            let c = &self.corners[i];
            let tr = &self.recs[i];
            if !c.usable {
                fb_count += 1;
                let one = S::from_f64(1.0);
                add_to(&mut fb[0], tr.dpds(), one);
                add_to(&mut fb[1], tr.dpdt(), one);
                add_to(&mut fb[2], tr.n(), one);
                continue;
            }
            self.acc[self.parent[i] as usize].add(tr, tr.angle[c.pos as usize]);
        }
        // Finished fans, numbered in root (slot) order.
        self.fan_at.clear();
        self.fan_at.resize(m, NONE);
        let mut best = NONE;
        for i in 0..m {
            if self.corners[i].usable && self.parent[i] == i as u32 {
                let f = out.fans.len() as u32;
                self.fan_at[i] = f;
                out.fans.push(self.acc[i].finish(self.grp[i]));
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
            let g = &self.gathered;
            self.by_vertex.sort_by_key(|&i| (g[i as usize].1, i));
        }
        let vert = |g: &Vec<(u32, u32, u32)>, i: u32| g[i as usize].1;
        let mut i = 0;
        while i < m {
            let v = vert(&self.gathered, self.by_vertex[i]);
            let mut j = i;
            while j < m && vert(&self.gathered, self.by_vertex[j]) == v {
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
            let mut fan_of = |c: usize, fans: &mut Vec<FanOut<S>>| -> (u32, bool) {
                if self.corners[c].usable {
                    (self.fan_at[self.parent[c] as usize], false)
                } else if own != NONE {
                    (own, true)
                } else if best != NONE {
                    (best, true)
                } else {
                    if fallback == NONE {
                        fallback = fans.len() as u32;
                        fans.push(fallback_out(fb, fb_count));
                    }
                    (fallback, true)
                }
            };
            for &c in cs {
                let (f, borrowed) = fan_of(c as usize, &mut out.fans);
                match self.here.iter_mut().find(|e| e.1 == f) {
                    Some(e) => e.2 |= borrowed,
                    None => self.here.push((out.fans[f as usize].group, f, borrowed)),
                }
            }
            self.here.sort_unstable_by_key(|e| (e.0, e.1));
            out.verts.push((v, self.here.len() as u32, out.outs.len() as u32));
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
                let (f, _) = fan_of(c as usize, &mut out.fans);
                let at = self.here.iter().position(|e| e.1 == f).unwrap_or(0);
                lab[self.gathered[c as usize].2 as usize].store(at as u32, Relaxed);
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
