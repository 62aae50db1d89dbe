//! The fast path of the per-vertex driver ([`crate::vertex_reduce`]): one
//! running state per pooling key, to which the triangle stage adds each
//! corner as it goes (in slot order), with what it takes to prove that the
//! key's corners form **one fan** — the common case, where the result is
//! that fan's sums, formed in the same order as the exact path
//! ([`crate::vertex_fans`]) forms them, so the two agree bit for bit. A
//! key whose proof fails is marked [`COMPLEX`] and settled by the exact path.
//!
//! The proof, all of it sufficient (never wrong, sometimes too cautious):
//!
//! * every corner's triangle is OK (not degenerate), and all have one sign
//!   of `Δ`;
//! * no triangle has the key at two corners;
//! * the triangles are **connected** around the key without crossing a
//!   hard edge. Each corner's opposite edge `{a, b}` (the other two keys)
//!   is an edge of the key's link; two corners whose edges share an
//!   endpoint `x` are adjacent (their triangles share the edge from the key
//!   to `x`). The link is followed as at most [`CHAINS`] paths, each known
//!   by its two ends and the normal of the triangle at each end: an edge
//!   that touches an end extends that path (or closes it, or joins two
//!   paths), and only if its triangle is certainly not across a hard edge
//!   from the end's (`n̂·n̂ₑ ≥ 0.04` on normals rounded to 1/127, which
//!   implies the exact test's `≥ −10⁻⁴`); an edge touching no end starts a
//!   new path. Every step joins adjacent triangles that the exact path
//!   would join too, so one path at the end proves the corners one fan;
//!   anything else (more paths, a possible hard edge, an edge meeting a
//!   closed path's middle) is left to the exact path. Triangles in mesh
//!   order (strips, rows, fans) meet this in practice.

use crate::scalar::Real;
use crate::vertex_fans::Acc;
use crate::vertex_records::Tri;
use crate::vertex_reduce::DEGENERATE;

/// Open paths followed per key.
pub(crate) const CHAINS: usize = 3;
/// A corner was added.
pub(crate) const SEEN: u8 = 1;
/// Sign groups seen (bit `1 << group`, shifted by one).
const GROUP0: u8 = 2;
const GROUP1: u8 = 4;
/// Left to the exact path.
pub(crate) const COMPLEX: u8 = 8;
/// An unused end slot, or a path's end after the path closed (no key is
/// this large: keys are vertex numbers of a slice).
const NO_END: u32 = u32::MAX;
/// End slots: two per path.
const SLOTS: usize = 2 * CHAINS;
/// `0.04·127²`: rounded normals whose dot product reaches this are less
/// than 90° apart (the rounding moves the dot product by less than 0.03).
const JOINABLE_Q: i32 = 645;

/// The running state of one pooling key.
#[derive(Clone, Copy)]
pub(crate) struct KeyState<S> {
    pub acc: Acc<S>,
    /// The keys at the two ends of each link path followed (path `p` at
    /// slots `2p`, `2p + 1`; [`NO_END`] where unused or closed).
    ends: [u32; SLOTS],
    /// The rounded normal of the triangle each end's path ends with.
    end_q: [[i8; 3]; SLOTS],
    paths: u8,
    pub flags: u8,
}

impl<S: Real> Default for KeyState<S> {
    fn default() -> Self {
        KeyState { acc: Acc::default(), ends: [NO_END; SLOTS], end_q: [[0; 3]; SLOTS], paths: 0, flags: 0 }
    }
}

/// Whether two rounded normals are certainly less than 90° apart.
#[inline(always)]
fn joinable(a: [i8; 3], b: [i8; 3]) -> bool {
    a[0] as i32 * b[0] as i32 + a[1] as i32 * b[1] as i32 + a[2] as i32 * b[2] as i32 >= JOINABLE_Q
}

/// The first of the first `used` slots holding key `x`, if any.
#[inline(always)]
fn find(ends: &[u32; SLOTS], used: usize, x: u32) -> Option<usize> {
    ends[..used].iter().position(|&e| e == x)
}

impl<S: Real> KeyState<S> {
    /// Add the corner at position `pos` of a triangle (its record and sign
    /// group), whose key is `key`.
    #[inline(always)]
    pub fn add(&mut self, tr: &Tri<S>, group: u8, pos: usize, key: u32) {
        if self.flags & COMPLEX != 0 {
            return;
        }
        if group == DEGENERATE {
            self.flags |= COMPLEX;
            return;
        }
        let (a, b) = (tr.keys[(pos + 1) % 3], tr.keys[(pos + 2) % 3]);
        if a == key || b == key || a == b || !self.link(a, b, tr.q) {
            self.flags |= COMPLEX;
            return;
        }
        self.flags |= SEEN | (GROUP0 << group);
        self.acc.add(tr, tr.angle[pos]);
    }

    /// Follow the link edge `{a, b}` of a triangle with rounded normal `q`;
    /// false when the paths cannot prove the corners one fan.
    #[inline(always)]
    fn link(&mut self, a: u32, b: u32, q: [i8; 3]) -> bool {
        let n = self.paths as usize;
        match (find(&self.ends, 2 * n, a), find(&self.ends, 2 * n, b)) {
            (None, None) => {
                if n == CHAINS {
                    return false;
                }
                self.ends[2 * n] = a;
                self.ends[2 * n + 1] = b;
                self.end_q[2 * n] = q;
                self.end_q[2 * n + 1] = q;
                self.paths += 1;
            }
            (Some(i), None) | (None, Some(i)) => {
                if !joinable(q, self.end_q[i]) {
                    return false;
                }
                self.ends[i] = if self.ends[i] == a { b } else { a };
                self.end_q[i] = q;
            }
            (Some(i), Some(j)) if i / 2 == j / 2 => {
                if !joinable(q, self.end_q[i]) && !joinable(q, self.end_q[j]) {
                    return false;
                }
                // Closed: the path still counts, its ends match nothing.
                self.ends[i] = NO_END;
                self.ends[j] = NO_END;
            }
            (Some(i), Some(j)) => {
                if !joinable(q, self.end_q[i]) || !joinable(q, self.end_q[j]) {
                    return false;
                }
                // Join: the far end of each path make one path at the lower
                // slot pair; the last path moves into the other.
                let (fi, fj) = (i ^ 1, j ^ 1);
                let joined = ([self.ends[fi], self.ends[fj]], [self.end_q[fi], self.end_q[fj]]);
                let (lo, hi) = ((i / 2).min(j / 2), (i / 2).max(j / 2));
                let last = n - 1;
                (self.ends[2 * lo], self.ends[2 * lo + 1]) = (joined.0[0], joined.0[1]);
                (self.end_q[2 * lo], self.end_q[2 * lo + 1]) = (joined.1[0], joined.1[1]);
                if hi != last {
                    (self.ends[2 * hi], self.ends[2 * hi + 1]) = (self.ends[2 * last], self.ends[2 * last + 1]);
                    (self.end_q[2 * hi], self.end_q[2 * hi + 1]) = (self.end_q[2 * last], self.end_q[2 * last + 1]);
                }
                self.ends[2 * last] = NO_END;
                self.ends[2 * last + 1] = NO_END;
                self.paths -= 1;
            }
        }
        true
    }

    /// After every corner: mark the key [`COMPLEX`] unless its corners are
    /// proven to form one fan. Returns whether it is complex.
    pub fn settle(&mut self) -> bool {
        if self.flags & SEEN != 0 && (self.flags & (GROUP0 | GROUP1) == GROUP0 | GROUP1 || self.paths != 1) {
            self.flags |= COMPLEX;
        }
        self.flags & COMPLEX != 0
    }

    /// The sign group of a settled one-fan key.
    pub fn group(&self) -> u8 {
        (self.flags & GROUP1 != 0) as u8
    }
}
