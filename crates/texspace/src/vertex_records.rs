//! The triangle stage of the per-vertex driver ([`crate::vertex_reduce`]):
//! one chunk of triangles at a time, the batch kernel's frames reduced to
//! what a vertex needs of each triangle (a **record**: `∂p/∂s`, `∂p/∂t`,
//! `n̂`, `b/a`, the three corner angles, the corners' pooling keys, the
//! rounded normal of the fast path's hard-edge test, the sign group).
//!
//! The records are kept one plane per quantity, so that the reduction
//! (`b/a = |(b/a)·n̂|`, `n̂`, the corner angles) runs on vector lanes: the
//! widest the machine has (AVX2, chosen at run time, on x86-64). Vector
//! lanes compute each lane as the scalar code would (no operation is fused
//! or reordered), so the records are the same bits on every machine.

use crate::adjacency::Classes;
use crate::batch::{self, corner_indices, BatchError, BatchOptions, MeshView, Stores, Summary};
use crate::frame::Status;
use crate::scalar::Real;
use crate::vertex_reduce::{cross, dot, fit, scale, sub, zero, Source, DEGENERATE};

/// Where each quantity sits in a record's (and a fan's sums') packed
/// values: `[1, ∂p/∂s, ∂p/∂t, n̂, b/a, 0]`. Adding `w·values` to the sums
/// adds the weight itself at [`W`] (`w·1 = w` exactly), and the twelve
/// lanes go to the vector unit as three 4-wide operations.
pub(crate) const W: usize = 0;
pub(crate) const DPDS: usize = 1;
pub(crate) const DPDT: usize = 4;
pub(crate) const N: usize = 7;
pub(crate) const BA: usize = 10;
/// Packed values per record.
pub(crate) const PACKED: usize = 12;

/// The three values from `at` on.
#[inline(always)]
pub(crate) fn vec3<S: Copy>(v: &[S; PACKED], at: usize) -> [S; 3] {
    [v[at], v[at + 1], v[at + 2]]
}

/// What a vertex needs of one triangle (the exact path keeps these).
#[derive(Clone, Copy)]
pub(crate) struct Tri<S> {
    /// `[1, ∂p/∂s, ∂p/∂t, n̂, b/a, 0]` ([`W`], [`DPDS`], [`DPDT`], [`N`],
    /// [`BA`]); `n̂` is the unit normal of an OK triangle, the fallback
    /// matrix's third row otherwise.
    pub v: [S; PACKED],
    pub angle: [S; 3],
    pub keys: [u32; 3],
    /// `n̂` rounded towards zero to multiples of 1/127 (the fast path's
    /// hard-edge test).
    pub q: [i8; 3],
}

impl<S: Real> Tri<S> {
    #[inline(always)]
    pub fn dpds(&self) -> [S; 3] {
        vec3(&self.v, DPDS)
    }
    #[inline(always)]
    pub fn dpdt(&self) -> [S; 3] {
        vec3(&self.v, DPDT)
    }
    #[inline(always)]
    pub fn n(&self) -> [S; 3] {
        vec3(&self.v, N)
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

/// One chunk's records, one plane per quantity.
#[derive(Default)]
pub(crate) struct Chunk<S> {
    /// The kernel's frames (`[∂p/∂s; ∂p/∂t; (b/a)·n̂]`) and statuses.
    mb: Vec<[[S; 3]; 3]>,
    sb: Vec<Status>,
    /// Corner positions, `pos[corner][axis][triangle]`.
    pos: [[Vec<S>; 3]; 3],
    n: [Vec<S>; 3],
    ba: Vec<S>,
    /// The packed values of each record ([`Tri::v`]).
    vals: Vec<[S; PACKED]>,
    angle: [Vec<S>; 3],
    q: [Vec<i8>; 3],
    keys: Vec<[u32; 3]>,
    groups: Vec<u8>,
}

/// A loaded chunk's planes, each sliced to its `n` triangles.
pub(crate) struct Rows<'a, S> {
    vals: &'a [[S; PACKED]],
    angle: [&'a [S]; 3],
    q: [&'a [i8]; 3],
    pub keys: &'a [[u32; 3]],
    pub groups: &'a [u8],
}

impl<S: Real> Rows<'_, S> {
    /// The record of triangle `i` of the chunk.
    #[inline(always)]
    pub fn tri(&self, i: usize) -> Tri<S> {
        Tri {
            v: self.vals[i],
            angle: self.angle.map(|p| p[i]),
            keys: self.keys[i],
            q: self.q.map(|p| p[i]),
        }
    }
}

impl<S: Real> Chunk<S> {
    /// The records and sign groups of triangles `t0 .. t0 + n` (`n ≤ CHUNK`)
    /// of `mesh`, and the kernel's summary of them.
    pub fn load(&mut self, mesh: &MeshView<S>, src: &Source<S>, cls: &Classes, t0: usize, n: usize) -> Result<Summary, BatchError> {
        let nv = mesh.positions.len();
        let mut sum = Summary::default();
        let ss: &[Status] = match src {
            Source::Frames(_, s) => &s[t0..t0 + n],
            Source::Compute(opts) => {
                fit(&mut self.mb, n, [[zero(); 3]; 3]);
                fit(&mut self.sb, n, Status::OK);
                let one = BatchOptions { threads: Some(1), stores: Stores::Cached, ..**opts };
                sum = batch::frames_range(mesh, &one, t0, &mut self.mb[..n], &mut self.sb[..n])?;
                &self.sb[..n]
            }
        };
        for plane in self.pos.iter_mut().flatten().chain(self.n.iter_mut()).chain(self.angle.iter_mut()) {
            fit(plane, n, zero());
        }
        fit(&mut self.ba, n, zero());
        fit(&mut self.vals, n, [zero(); PACKED]);
        for plane in &mut self.q {
            fit(plane, n, 0);
        }
        fit(&mut self.keys, n, [0; 3]);
        fit(&mut self.groups, n, 0);
        // Gather (per triangle): positions into planes, keys, sign group.
        {
            let [p0, p1, p2] = &mut self.pos;
            let mut planes = [p0, p1, p2].map(|[x, y, z]| [&mut x[..n], &mut y[..n], &mut z[..n]]);
            let (keys, groups) = (&mut self.keys[..n], &mut self.groups[..n]);
            for i in 0..n {
                let ix = corner_indices(mesh, t0 + i, nv)?;
                for (k, pl) in planes.iter_mut().enumerate() {
                    let p = mesh.positions[ix[k]];
                    pl[0][i] = p[0];
                    pl[1][i] = p[1];
                    pl[2][i] = p[2];
                }
                keys[i] = ix.map(|v| cls.key_of(v));
                let c = ix.map(|v| mesh.uvs[v]);
                let d0 = [c[1][0] - c[0][0], c[1][1] - c[0][1]];
                let d1 = [c[2][0] - c[1][0], c[2][1] - c[1][1]];
                groups[i] = ((d0[0] * d1[1] - d1[0] * d0[1]) < zero()) as u8;
            }
        }
        let ms: &[[[S; 3]; 3]] = match src {
            Source::Frames(f, _) => &f[t0..t0 + n],
            Source::Compute(_) => &self.mb[..n],
        };
        reduce(ms, &self.pos, &mut self.n, &mut self.ba, &mut self.angle, &mut self.q, n);
        let (one, nb) = (S::from_f64(1.0), [&self.n[0][..n], &self.n[1][..n], &self.n[2][..n]]);
        for (i, (v, m)) in self.vals[..n].iter_mut().zip(ms).enumerate() {
            *v = [one, m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], nb[0][i], nb[1][i], nb[2][i], self.ba[i], zero()];
        }
        // Degenerate triangles (rare): the fallback matrix's rows, no angle.
        for (i, st) in ss.iter().enumerate() {
            if !st.is_ok() {
                self.groups[i] = DEGENERATE;
                self.vals[i][BA] = zero();
                for (k, &x) in ms[i][2].iter().enumerate() {
                    self.vals[i][N + k] = x;
                    self.angle[k][i] = zero();
                    self.q[k][i] = 0;
                }
            }
        }
        Ok(sum)
    }

    /// The records of the `n` triangles last loaded.
    #[inline(always)]
    pub fn rows(&self, n: usize) -> Rows<'_, S> {
        Rows {
            vals: &self.vals[..n],
            angle: [0, 1, 2].map(|k| &self.angle[k][..n]),
            q: [0, 1, 2].map(|k| &self.q[k][..n]),
            keys: &self.keys[..n],
            groups: &self.groups[..n],
        }
    }
}

/// The planes' part of the records: `b/a`, `n̂`, its rounding and the
/// corner angles of triangles `0..n`, on the widest vector lanes there are.
fn reduce<S: Real>(ms: &[[[S; 3]; 3]], pos: &[[Vec<S>; 3]; 3], n_out: &mut [Vec<S>; 3], ba: &mut [S], ang: &mut [Vec<S>; 3], q: &mut [Vec<i8>; 3], n: usize) {
    #[cfg(target_arch = "x86_64")]
    if crate::simd::avx2_available() {
        // SAFETY: the CPU has AVX2 (checked just above).
        #[allow(unsafe_code)]
        unsafe {
            return reduce_avx2(ms, pos, n_out, ba, ang, q, n);
        }
    }
    reduce_lanes(ms, pos, n_out, ba, ang, q, n)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[allow(unsafe_code)]
unsafe fn reduce_avx2<S: Real>(ms: &[[[S; 3]; 3]], pos: &[[Vec<S>; 3]; 3], n_out: &mut [Vec<S>; 3], ba: &mut [S], ang: &mut [Vec<S>; 3], q: &mut [Vec<i8>; 3], n: usize) {
    reduce_lanes(ms, pos, n_out, ba, ang, q, n)
}

/// A unit normal's component `x` rounded for the fast path's hard-edge
/// test: `x·127` (exact in f64 for an f32 `x`) truncated towards zero, as
/// `as i32 as i8` gives it for `|x·127| ≤ 128` (a unit vector's components,
/// and zero); anything else (NaN, infinities) gives 0. The truncated value
/// is read off the bits of `y + 1.5·2⁵²`, which keeps the loop on vector
/// lanes (a saturating float-to-int conversion does not).
#[inline(always)]
fn round_q<S: Real>(x: S) -> i8 {
    let y = x.to_f64() * 127.0;
    let y = if y.abs() <= 128.0 { y.trunc() } else { 0.0 };
    (y + 6_755_399_441_055_744.0).to_bits() as i32 as i8
}

/// The loops of [`reduce`], each plane sliced to `n` first (no bounds
/// checks: the loops run on vector lanes).
#[inline(always)]
fn reduce_lanes<S: Real>(ms: &[[[S; 3]; 3]], pos: &[[Vec<S>; 3]; 3], n_out: &mut [Vec<S>; 3], ba: &mut [S], ang: &mut [Vec<S>; 3], q: &mut [Vec<i8>; 3], n: usize) {
    let ms = &ms[..n];
    let ba = &mut ba[..n];
    let [nx, ny, nz] = n_out;
    let (nx, ny, nz) = (&mut nx[..n], &mut ny[..n], &mut nz[..n]);
    let [qx, qy, qz] = q;
    let (qx, qy, qz) = (&mut qx[..n], &mut qy[..n], &mut qz[..n]);
    for i in 0..n {
        let m2 = ms[i][2];
        // |(b/a)·n̂| = b/a, and n̂ (as `unit` gives it).
        let b = dot(m2, m2).sqrt();
        let u = if b > S::from_f64(1e-300) && b.to_f64().is_finite() { scale(m2, S::from_f64(1.0) / b) } else { [zero(); 3] };
        ba[i] = b;
        (nx[i], ny[i], nz[i]) = (u[0], u[1], u[2]);
        (qx[i], qy[i], qz[i]) = (round_q(u[0]), round_q(u[1]), round_q(u[2]));
    }
    let pl = |k: usize, a: usize| &pos[k][a][..n];
    let (ax, ay, az) = (pl(0, 0), pl(0, 1), pl(0, 2));
    let (bx, by, bz) = (pl(1, 0), pl(1, 1), pl(1, 2));
    let (cx, cy, cz) = (pl(2, 0), pl(2, 1), pl(2, 2));
    let [w0, w1, w2] = ang;
    let (w0, w1, w2) = (&mut w0[..n], &mut w1[..n], &mut w2[..n]);
    for i in 0..n {
        let (a, b, c) = ([ax[i], ay[i], az[i]], [bx[i], by[i], bz[i]], [cx[i], cy[i], cz[i]]);
        w0[i] = angle(sub(b, a), sub(c, a));
        w1[i] = angle(sub(c, b), sub(a, b));
        w2[i] = angle(sub(a, c), sub(b, c));
    }
}

#[cfg(test)]
mod tests {
    use super::round_q;

    /// The lane-friendly rounding is `as i32 as i8` wherever a unit
    /// vector's component can be, and 0 for what is not a number.
    #[test]
    fn round_q_is_the_truncating_conversion() {
        // |x·127| ≤ 128.
        let mut x = -1.0078f32;
        while x <= 1.0078 {
            for y in [x, x.next_up(), x.next_down(), -x] {
                assert_eq!(round_q(y), (y as f64 * 127.0) as i32 as i8, "{y}");
                assert_eq!(round_q(y as f64), (y as f64 * 127.0) as i32 as i8, "{y}");
            }
            x += 1.0 / 4096.0;
        }
        for k in -127i32..=127 {
            // Right at and beside each multiple of 1/127.
            let x = k as f32 / 127.0;
            for y in [x, x.next_up(), x.next_down()] {
                assert_eq!(round_q(y), (y as f64 * 127.0) as i32 as i8, "{y}");
            }
        }
        for y in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 5.0, -5.0] {
            assert_eq!(round_q(y), 0, "{y}");
        }
    }
}
