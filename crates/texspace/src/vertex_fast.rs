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
use core::mem::MaybeUninit;
use crate::vertex_fans::Acc;
use crate::vertex_records::Tri;
use crate::vertex_reduce::DEGENERATE;

/// Open paths followed per key.
pub(crate) const CHAINS: usize = 3;
// A key's flags, one byte per key kept apart from its running state, so
// that a call needs no pass over the states (a state is written whole at
// its key's first corner) and stage 2 reads one byte per key.
/// A corner was added (the state holds this call's sums).
pub(crate) const SEEN: u8 = 1;
/// Sign groups seen (bit `1 << group`, shifted by one).
const GROUP0: u8 = 2;
const GROUP1: u8 = 4;
/// Left to the exact path.
pub(crate) const COMPLEX: u8 = 8;
/// The number of open paths, in bits 4 and 5.
const PATHS_SHIFT: u32 = 4;
const PATHS_MASK: u8 = 3 << PATHS_SHIFT;
/// A path's end after the path closed.
const CLOSED: u32 = u32::MAX;
/// `0.04·127²`: rounded normals whose dot product reaches this are less
/// than 90° apart (the rounding moves the dot product by less than 0.03).
const JOINABLE_Q: i32 = 645;

/// One end of a link path: the key there and the rounded unit normal of
/// the triangle the path ends with.
#[derive(Clone, Copy, Default)]
struct End {
    key: u32,
    q: [i8; 3],
}

/// The running state of one pooling key (its flags, [`SEEN`] and the
/// rest, are a byte of their own). The driver keeps the states
/// uninitialised until a key's first corner writes its state whole
/// ([`add`]): a fresh buffer is never written twice, a reused one never
/// reset.
#[derive(Clone, Copy)]
pub(crate) struct KeyState<S> {
    pub acc: Acc<S>,
    /// The two ends of each open link path (keys [`CLOSED`] once closed);
    /// the flags count the paths.
    ends: [[End; 2]; CHAINS],
}

/// Whether two rounded normals are certainly less than 90° apart.
#[inline(always)]
fn joinable(a: [i8; 3], b: [i8; 3]) -> bool {
    a[0] as i32 * b[0] as i32 + a[1] as i32 * b[1] as i32 + a[2] as i32 * b[2] as i32 >= JOINABLE_Q
}

/// Add the corner at position `pos` of a triangle (its record and sign
/// group) to the state of its key `key`, whose flags are `fl`. The key's
/// first corner writes the state whole; the state is read only once the
/// flags say [`SEEN`], which they do only after that write.
#[inline(always)]
pub(crate) fn add<S: Real>(slot: &mut MaybeUninit<KeyState<S>>, fl: &mut u8, tr: &Tri<S>, group: u8, pos: usize, key: u32) {
    let f = *fl;
    if f & COMPLEX != 0 {
        return;
    }
    let (a, b) = (tr.keys[(pos + 1) % 3], tr.keys[(pos + 2) % 3]);
    if group == DEGENERATE || a == key || b == key || a == b {
        *fl = f | COMPLEX;
        return;
    }
    let q = tr.q;
    if f & SEEN == 0 {
        let end = End::default();
        slot.write(KeyState { acc: Acc::first(tr, tr.angle[pos]), ends: [[End { key: a, q }, End { key: b, q }], [end; 2], [end; 2]] });
        *fl = SEEN | (GROUP0 << group) | (1 << PATHS_SHIFT);
        return;
    }
    // SAFETY: the flags say SEEN, which is set only just above, after the
    // state was written whole.
    #[allow(unsafe_code)]
    let st = unsafe { slot.assume_init_mut() };
    let mut n = ((f & PATHS_MASK) >> PATHS_SHIFT) as usize;
    if !st.link(a, b, q, &mut n) {
        *fl = f | COMPLEX;
        return;
    }
    *fl = (f & !PATHS_MASK) | (GROUP0 << group) | ((n as u8) << PATHS_SHIFT);
    st.acc.add(tr, tr.angle[pos]);
}

impl<S: Real> KeyState<S> {
    /// Follow the link edge `{a, b}` of a triangle with rounded normal `q`,
    /// `n` paths open; false when the paths cannot prove the corners one fan.
    #[inline(always)]
    fn link(&mut self, a: u32, b: u32, q: [i8; 3], n: &mut usize) -> bool {
        let m = *n;
        let find = |x: u32, ends: &[[End; 2]; CHAINS]| (0..2 * m).find(|&i| ends[i / 2][i % 2].key == x);
        match (find(a, &self.ends), find(b, &self.ends)) {
            (None, None) => {
                if m == CHAINS {
                    return false;
                }
                self.ends[m] = [End { key: a, q }, End { key: b, q }];
                *n += 1;
            }
            (Some(i), None) | (None, Some(i)) => {
                let e = &mut self.ends[i / 2][i % 2];
                if !joinable(q, e.q) {
                    return false;
                }
                *e = End { key: if e.key == a { b } else { a }, q };
            }
            (Some(i), Some(j)) if i / 2 == j / 2 => {
                let p = &mut self.ends[i / 2];
                if !joinable(q, p[0].q) && !joinable(q, p[1].q) {
                    return false;
                }
                *p = [End { key: CLOSED, q }; 2];
            }
            (Some(i), Some(j)) => {
                let (ei, ej) = (self.ends[i / 2][i % 2], self.ends[j / 2][j % 2]);
                if !joinable(q, ei.q) || !joinable(q, ej.q) {
                    return false;
                }
                // Join: the far end of each path.
                let joined = [self.ends[i / 2][1 - i % 2], self.ends[j / 2][1 - j % 2]];
                let (lo, hi) = ((i / 2).min(j / 2), (i / 2).max(j / 2));
                self.ends[lo] = joined;
                self.ends[hi] = self.ends[m - 1];
                *n -= 1;
            }
        }
        true
    }
}

/// After every corner: mark a key with flags `fl` [`COMPLEX`] unless its
/// corners are proven to form one fan. Returns whether it is complex.
#[inline(always)]
pub(crate) fn settle(fl: &mut u8) -> bool {
    let f = *fl;
    if f & SEEN != 0 && (f & (GROUP0 | GROUP1) == GROUP0 | GROUP1 || f & PATHS_MASK != 1 << PATHS_SHIFT) {
        *fl = f | COMPLEX;
    }
    *fl & COMPLEX != 0
}

/// A settled key (flags `fl`) left to the exact path.
#[inline(always)]
pub(crate) fn exact(fl: u8) -> bool {
    fl & COMPLEX != 0
}

/// A settled key (flags `fl`) whose corners are proven one fan: its
/// running sums are its result.
#[inline(always)]
pub(crate) fn one_fan(fl: u8) -> bool {
    fl & (SEEN | COMPLEX) == SEEN
}

/// The sign group of a settled one-fan key with flags `fl`.
#[inline(always)]
pub(crate) fn group(fl: u8) -> u8 {
    (fl & GROUP1 != 0) as u8
}
