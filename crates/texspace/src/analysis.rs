//! What a triangle's binding does (§3.3–3.5): the plane block of
//! `G = M·Mᵀ` (Eq. 21), its eigenvalues (Eq. 22) and axes, every rule's
//! normal scale, and the division-free isotropy test (Eq. 16–17).

use crate::frame::Status;
use crate::kernel::{self, Hrows};
use crate::rule::NormalScale;
use crate::scalar::Real;

/// Default relative tolerance of the isotropy test (Eq. 16–17): two sides
/// `a`, `b` of each equation count as equal when `|a − b| ≤ tol·max(|a|, |b|)`.
/// `1e-4` on these squared products is about `5e-5` on lengths and angles
/// (a relative change `e` of a length or a sine changes its square by about
/// `2e`): loose enough for `f32` round-off (which reaches about
/// `1e-6` on well-conditioned triangles) and tight enough that any visible
/// stretch fails.
pub const ISOTROPY_TOLERANCE: f64 = 1e-4;

/// `b/a` under every named rule (SPEC §4).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NormalScales<S> {
    /// `|q0|/|d0|` (Eq. 18).
    pub isotropic: S,
    /// `sqrt(l1)` (Eq. 23).
    pub lower: S,
    /// `sqrt(l0)` (Eq. 23).
    pub upper: S,
    /// `(sqrt(l0) + sqrt(l1))/2`.
    pub arithmetic: S,
    /// `(l0·l1)^(1/4)`.
    pub geometric: S,
    /// `2 sqrt(l0) sqrt(l1) / (sqrt(l0) + sqrt(l1))`.
    pub harmonic: S,
    /// `sqrt((h + x)/2)` (Eq. 24).
    pub estimate: S,
}

impl<S: Copy> NormalScales<S> {
    /// The value for a named rule (`Fixed(k)` gives `k`).
    pub fn get(&self, rule: NormalScale) -> S
    where
        S: Real,
    {
        match rule {
            NormalScale::Isotropic => self.isotropic,
            NormalScale::Lower => self.lower,
            NormalScale::Upper => self.upper,
            NormalScale::Arithmetic => self.arithmetic,
            NormalScale::Geometric => self.geometric,
            NormalScale::Harmonic => self.harmonic,
            NormalScale::Estimate => self.estimate,
            NormalScale::Fixed(k) => S::from_f64(k),
        }
    }
}

/// Everything the paper derives about one triangle's binding.
///
/// When `status` is not OK every number is `0`, the axes are `+s`/`+t`
/// (and `q̂0`-free zeros in positional space), and both flags are false.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TriangleAnalysis<S> {
    /// `Δ` (Eq. 13): signed, twice the texture-space area.
    pub delta: S,
    /// `|n|`: twice the positional area.
    pub normal_length: S,
    /// `h = |b̃0|²/Δ²` (Eq. 21): `|∂p/∂s|²`.
    pub h: S,
    /// `x = |b̃1|²/Δ²` (Eq. 21): `|∂p/∂t|²`.
    pub x: S,
    /// `r = b̃0·b̃1/Δ²` (Eq. 21).
    pub r: S,
    /// The larger eigenvalue of `[[h, r], [r, x]]` (Eq. 22).
    pub l0: S,
    /// The smaller eigenvalue (Eq. 22), computed as `(|n|²/Δ²)/l0`.
    pub l1: S,
    /// `sqrt(l0/l1) ≥ 1`: how elongated the binding is (1 = isotropic).
    pub anisotropy: S,
    /// `b/a` under every rule.
    pub normal_scales: NormalScales<S>,
    /// Unit texture-space (s, t) direction of the eigenvector of `l0`: the
    /// direction in which one texture unit spans the most positional
    /// distance (`sqrt(l0)`). This is the paper's `v̂0`, which §3.4 calls
    /// the *minor* axis (of the ellipsoid `dᵀGd = 1`, half-length `1/sqrt(l0)`).
    pub major_axis: [S; 2],
    /// Unit texture-space direction of the eigenvector of `l1` (perpendicular):
    /// the paper's `v̂1`, which §3.4 calls the *major* axis.
    pub minor_axis: [S; 2],
    /// `Mᵀ·(major, 0)`: the major axis mapped back to positional space,
    /// length `sqrt(l0)`.
    pub major_axis_positional: [S; 3],
    /// `Mᵀ·(minor, 0)`, length `sqrt(l1)`.
    pub minor_axis_positional: [S; 3],
    /// The division-free isotropy test of Eq. 16–17 passed.
    pub isotropic: bool,
    /// `Δ < 0`: the UV layout is mirrored relative to the positions.
    pub mirrored: bool,
    /// SPEC §6 status.
    pub status: Status,
}

fn rel_eq(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs())
}

/// The isotropy test of Eq. 16–17 without divisions or roots:
/// `(q0·q0)(d1·d1) = (q1·q1)(d0·d0)` and
/// `Δ²(q0·q0)(q1·q1) = (n·n)(d0·d0)(d1·d1)`, each within the relative
/// tolerance `tol` (see [`ISOTROPY_TOLERANCE`]), and the cosines of the
/// edge angle of the same sign in both spaces, `(q0·q1)(d0·d1) > 0` (or
/// both within the tolerance of zero: `(q0·q1)² ≤ tol·(q0·q0)(q1·q1)` and
/// likewise for `d`). Eq. 17 compares squared sines, which cannot tell an
/// angle from its supplement (SPEC §4, erratum): without the sign test a
/// 2:1 stretch with edges at ±atan(√2) would pass. Mirrored isotropic
/// bindings pass (a reflection keeps the angles' cosines).
pub fn is_isotropic<S: Real>(positions: &[[S; 3]; 3], uvs: &[[S; 2]; 3], tol: f64) -> bool {
    let h = kernel::hrows(positions, uvs);
    isotropic_from(&h, tol)
}

fn isotropic_from<S: Real>(h: &Hrows<S>, tol: f64) -> bool {
    let f = |x: S| x.to_f64();
    let dot3 = |a: [S; 3]| f(a[0]) * f(a[0]) + f(a[1]) * f(a[1]) + f(a[2]) * f(a[2]);
    let dot2 = |a: [S; 2]| f(a[0]) * f(a[0]) + f(a[1]) * f(a[1]);
    let (qq0, qq1, dd0, dd1) = (dot3(h.q0), dot3(h.q1), dot2(h.d0), dot2(h.d1));
    // Eq. 16: |q0|/|d0| = |q1|/|d1|, squared and cross-multiplied.
    let eq16 = rel_eq(qq0 * dd1, qq1 * dd0, tol);
    // Eq. 17: equal angles between the edges, as sines squared, cross-multiplied.
    let eq17 = rel_eq(f(h.delta2) * qq0 * qq1, f(h.n2) * dd0 * dd1, tol);
    // Erratum to Eq. 17: the cosines agree in sign (still no division or root).
    let (qd, dd) = (
        f(h.q0[0]) * f(h.q1[0]) + f(h.q0[1]) * f(h.q1[1]) + f(h.q0[2]) * f(h.q1[2]),
        f(h.d0[0]) * f(h.d1[0]) + f(h.d0[1]) * f(h.d1[1]),
    );
    let cosines = qd * dd > 0.0 || (qd * qd <= tol * qq0 * qq1 && dd * dd <= tol * dd0 * dd1);
    eq16 && eq17 && cosines
}

/// The plane metric's entries (Eq. 21), its eigenvalues (Eq. 22),
/// `|n|` and every rule's `b/a` of an ok triangle: what [`analyze`] and
/// [`analyze_scales`] share.
struct Metric<S> {
    hh: S,
    xx: S,
    rr: S,
    l0: S,
    l1: S,
    n_len: S,
    scales: NormalScales<S>,
}

#[inline]
fn metric<S: Real>(h: &Hrows<S>) -> Metric<S> {
    let id2 = h.inv_delta * h.inv_delta;
    let hh = h.hd2 * id2;
    let xx = h.xd2 * id2;
    let rr = kernel::dot3(h.b0, h.b1) * id2;
    // Eq. 22 for l0; l1 from l0·l1 = |n|²/Δ².
    let l0 = kernel::l0_times_delta2(h) * id2;
    let l1 = h.n2 * id2 / l0;
    let s0 = l0.sqrt();
    let s1 = l1.sqrt();
    let two = S::from_f64(2.0);
    let n_len = h.n2.sqrt();
    let scales = NormalScales {
        isotropic: (kernel::dot3(h.q0, h.q0) / (h.d0[0] * h.d0[0] + h.d0[1] * h.d0[1])).sqrt(),
        lower: s1,
        upper: s0,
        arithmetic: (s0 + s1) / two,
        geometric: (n_len / h.delta.abs()).sqrt(),
        harmonic: two * (n_len / h.delta.abs()) / (s0 + s1),
        estimate: ((hh + xx) / two).sqrt(),
    };
    Metric { hh, xx, rr, l0, l1, n_len, scales }
}

/// Analyse one triangle's binding (in the precision `S`). See
/// [`TriangleAnalysis`]. `tol` is the isotropy tolerance.
#[must_use]
#[inline]
pub fn analyze<S: Real>(
    positions: &[[S; 3]; 3],
    uvs: &[[S; 2]; 3],
    tol: f64,
) -> TriangleAnalysis<S> {
    let h = kernel::hrows(positions, uvs);
    let g = kernel::guards(positions, uvs, &h);
    let zero = S::from_f64(0.0);
    let mut status = Status::from_guards(&g, false);
    let mut a = TriangleAnalysis::<S> {
        major_axis: [S::from_f64(1.0), zero],
        minor_axis: [zero, S::from_f64(1.0)],
        ..Default::default()
    };
    if !status.is_ok() {
        a.status = status;
        return a;
    }
    let Metric { hh, xx, rr, l0, l1, n_len, scales } = metric(&h);
    // Eigenvector of l0 for the symmetric [[h, r], [r, x]]: (l0 − x, r) or
    // (r, l0 − h), whichever has the larger component (the other loses digits).
    let (ex, ey) = if hh >= xx {
        (l0 - xx, rr)
    } else {
        (rr, l0 - hh)
    };
    let el = (ex * ex + ey * ey).sqrt();
    let major = if el > zero && el.to_f64().is_finite() {
        [ex / el, ey / el]
    } else {
        [S::from_f64(1.0), zero]
    };
    let minor = [zero - major[1], major[0]];
    let t = kernel::scale3(h.b0, h.inv_delta); // ∂p/∂s
    let u = kernel::scale3(h.b1, h.inv_delta); // ∂p/∂t
    let back = |v: [S; 2]| {
        [
            t[0] * v[0] + u[0] * v[1],
            t[1] * v[0] + u[1] * v[1],
            t[2] * v[0] + u[2] * v[1],
        ]
    };
    a = TriangleAnalysis {
        delta: h.delta,
        normal_length: n_len,
        h: hh,
        x: xx,
        r: rr,
        l0,
        l1,
        anisotropy: (l0 / l1).sqrt(),
        normal_scales: scales,
        major_axis: major,
        minor_axis: minor,
        major_axis_positional: back(major),
        minor_axis_positional: back(minor),
        isotropic: isotropic_from(&h, tol),
        mirrored: h.delta < zero,
        status,
    };
    let finite = [
        a.delta,
        a.normal_length,
        a.h,
        a.x,
        a.r,
        a.l0,
        a.l1,
        a.anisotropy,
    ]
    .iter()
    .chain(
        [
            scales.isotropic,
            scales.lower,
            scales.upper,
            scales.arithmetic,
            scales.geometric,
            scales.harmonic,
            scales.estimate,
        ]
        .iter(),
    )
    .chain(a.major_axis_positional.iter())
    .chain(a.minor_axis_positional.iter())
    .all(|v| v.to_f64().is_finite());
    if !finite {
        status = Status::OUT_OF_RANGE;
        a = TriangleAnalysis {
            major_axis: [S::from_f64(1.0), zero],
            minor_axis: [zero, S::from_f64(1.0)],
            status,
            ..Default::default()
        };
    }
    a
}

/// What a whole-mesh report reads of [`analyze`] (the status, anisotropy,
/// every rule's `b/a` and the isotropy test): the same values bit for bit,
/// and the same status, without the axes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BindingScales<S> {
    /// As [`TriangleAnalysis::anisotropy`].
    pub anisotropy: S,
    /// As [`TriangleAnalysis::normal_scales`].
    pub normal_scales: NormalScales<S>,
    /// As [`TriangleAnalysis::isotropic`].
    pub isotropic: bool,
    /// As [`TriangleAnalysis::status`].
    pub status: Status,
}

/// [`analyze`] less the axes (see [`BindingScales`]). Every number is
/// computed by the same operations in the same order; the axes [`analyze`]
/// also checks for finiteness are finite whenever `h` and `x` are (their
/// components are bounded by `sqrt(h) + sqrt(x)`), so the status agrees.
#[must_use]
#[inline]
pub fn analyze_scales<S: Real>(positions: &[[S; 3]; 3], uvs: &[[S; 2]; 3], tol: f64) -> BindingScales<S> {
    let h = kernel::hrows(positions, uvs);
    let g = kernel::guards(positions, uvs, &h);
    let status = Status::from_guards(&g, false);
    if !status.is_ok() {
        return BindingScales { status, ..Default::default() };
    }
    let Metric { hh, xx, rr, l0, l1, n_len, scales } = metric(&h);
    let anisotropy = (l0 / l1).sqrt();
    let finite = [h.delta, n_len, hh, xx, rr, l0, l1, anisotropy]
        .iter()
        .chain([scales.isotropic, scales.lower, scales.upper, scales.arithmetic, scales.geometric, scales.harmonic, scales.estimate].iter())
        .all(|v| v.to_f64().is_finite());
    if !finite {
        return BindingScales { status: Status::OUT_OF_RANGE, ..Default::default() };
    }
    BindingScales { anisotropy, normal_scales: scales, isotropic: isotropic_from(&h, tol), status }
}
