//! SPEC §9, checked digit for digit: p = (0,0,0), (2,0,0), (0,1,0);
//! c = (0,0), (1,0), (0,1). Every value below is derived by hand in SPEC.md.

use texspace::kernel::hrows;
use texspace::{
    analyze, texture_frame, FrameOptions, Mode, NormalScale, Status, ISOTROPY_TOLERANCE,
};

const P: [[f64; 3]; 3] = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
const C: [[f64; 2]; 3] = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];

#[test]
fn worked_example_intermediates() {
    let h = hrows(&P, &C);
    assert_eq!(h.q0, [2.0, 0.0, 0.0]);
    assert_eq!(h.q1, [-2.0, 1.0, 0.0]);
    assert_eq!(h.d0, [1.0, 0.0]);
    assert_eq!(h.d1, [-1.0, 1.0]);
    assert_eq!(h.delta, 1.0);
    assert_eq!(h.n, [0.0, 0.0, 2.0]);
    assert_eq!(h.b0, [2.0, 0.0, 0.0]);
    assert_eq!(h.b1, [0.0, 1.0, 0.0]);
    let a = analyze(&P, &C, ISOTROPY_TOLERANCE);
    assert_eq!((a.h, a.x, a.r), (4.0, 1.0, 0.0));
    assert_eq!((a.l0, a.l1), (4.0, 1.0));
    assert_eq!(a.status, Status::OK);
    assert!(!a.isotropic, "the texture is stretched 2x along x");
    assert!(!a.mirrored);
    assert_eq!(a.anisotropy, 2.0);
    assert_eq!(a.major_axis, [1.0, 0.0]);
    assert_eq!(a.major_axis_positional, [2.0, 0.0, 0.0]);
    assert_eq!(a.minor_axis_positional, [0.0, 1.0, 0.0]);
}

#[test]
fn worked_example_rules() {
    let a = analyze(&P, &C, ISOTROPY_TOLERANCE);
    let s = a.normal_scales;
    assert_eq!(s.lower, 1.0);
    assert_eq!(s.upper, 2.0);
    assert_eq!(s.arithmetic, 1.5);
    assert_eq!(s.geometric, 2f64.sqrt());
    assert!((s.harmonic - 4.0 / 3.0).abs() < 1e-15);
    assert_eq!(s.estimate, 2.5f64.sqrt());
    assert_eq!(format!("{:.4}", s.estimate), "1.5811");
}

#[test]
fn worked_example_matrix_for_every_rule() {
    let expect = [
        (NormalScale::Lower, 1.0),
        (NormalScale::Upper, 2.0),
        (NormalScale::Arithmetic, 1.5),
        (NormalScale::Geometric, 2f64.sqrt()),
        (NormalScale::Harmonic, 4.0 / 3.0),
        (NormalScale::Estimate, 2.5f64.sqrt()),
        (NormalScale::Isotropic, 2.0), // |q0|/|d0| = 2/1
        (NormalScale::Fixed(0.75), 0.75),
    ];
    for (rule, ba) in expect {
        let f = texture_frame(
            &P,
            &C,
            &FrameOptions {
                rule,
                ..Default::default()
            },
        );
        assert_eq!(f.status, Status::OK);
        let m = f.matrix;
        assert_eq!(m[0], [2.0, 0.0, 0.0], "{rule}");
        assert_eq!(m[1], [0.0, 1.0, 0.0], "{rule}");
        assert_eq!(m[2][0], 0.0);
        assert_eq!(m[2][1], 0.0);
        assert!(
            (m[2][2] - ba).abs() <= 1e-15 * ba,
            "{rule}: {} vs {ba}",
            m[2][2]
        );
        // Vector mode: B = M⁻ᵀ = diag(1/2, 1, a/b).
        let b = texture_frame(
            &P,
            &C,
            &FrameOptions {
                rule,
                mode: Mode::Vector,
                ..Default::default()
            },
        )
        .matrix;
        assert_eq!(b[0], [0.5, 0.0, 0.0]);
        assert_eq!(b[1], [0.0, 1.0, 0.0]);
        assert!((b[2][2] - 1.0 / ba).abs() <= 1e-15 / ba);
    }
    // The depth multiplier scales b/a.
    let f = texture_frame(
        &P,
        &C,
        &FrameOptions {
            rule: NormalScale::Upper,
            depth: 3.0,
            ..Default::default()
        },
    );
    assert_eq!(f.matrix[2][2], 6.0);
}

/// Erratum of Eq. 17 (SPEC §4): squared sines cannot tell an angle from its
/// supplement. UV edges `d0 = (1, √2)`, `d1 = (1, −√2)` (at ±atan(√2) to
/// `s`), positions stretched 2:1 along `s`: `q0 = (2, √2, 0)`,
/// `q1 = (2, −√2, 0)`. Then `|q0|/|d0| = |q1|/|d1| = √2` (Eq. 16 holds) and
/// the sines of the edge angles agree (8/9 squared, Eq. 17 holds), but the
/// cosines are `−1/3` in texture space and `+1/3` in positional space: the
/// binding is anisotropic (anisotropy exactly 2), and the test must say so.
#[test]
fn supplementary_edge_angles_are_not_isotropic() {
    let r2 = 2f64.sqrt();
    let c = [[0.0, 0.0], [1.0, r2], [2.0, 0.0]];
    let p = c.map(|v| [2.0 * v[0], v[1], 0.0]);
    let h = hrows(&p, &c);
    let (qq0, qq1) = (dot3(h.q0, h.q0), dot3(h.q1, h.q1));
    let (dd0, dd1) = (dot2(h.d0, h.d0), dot2(h.d1, h.d1));
    // Both of Eq. 16–17's equalities hold as written...
    assert!((qq0 * dd1 - qq1 * dd0).abs() <= 1e-12 * qq0 * dd1);
    let (lhs, rhs) = (h.delta2 * qq0 * qq1, h.n2 * dd0 * dd1);
    assert!((lhs - rhs).abs() <= 1e-12 * lhs, "{lhs} vs {rhs}");
    // ...and the cosines have opposite signs.
    assert!(dot3(h.q0, h.q1) > 0.0 && dot2(h.d0, h.d1) < 0.0);
    let a = analyze(&p, &c, ISOTROPY_TOLERANCE);
    assert!((a.anisotropy - 2.0).abs() < 1e-12, "{}", a.anisotropy);
    assert!(!a.isotropic, "a 2:1 stretch is not isotropic");
    assert!(!texspace::is_isotropic(&p, &c, ISOTROPY_TOLERANCE));
    // The same edges without the stretch (angles equal, cosines equal) pass,
    // mirrored or not.
    let p1 = c.map(|v| [v[0], v[1], 0.0]);
    assert!(texspace::is_isotropic(&p1, &c, ISOTROPY_TOLERANCE));
    let cm = c.map(|v| [v[0], -v[1]]);
    assert!(texspace::is_isotropic(&p1, &cm, ISOTROPY_TOLERANCE));
    // Right angles in both spaces (cosines both zero) pass.
    let cr = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]];
    let pr = cr.map(|v| [3.0 * v[1], -3.0 * v[0], 0.0]);
    assert!(texspace::is_isotropic(&pr, &cr, ISOTROPY_TOLERANCE));
}

fn dot3(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn dot2(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}
