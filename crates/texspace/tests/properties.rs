//! Property tests: every closed form against the paper's general 4×4
//! formulation (in f64), and the properties SPEC §3–4 state.

mod common;
use common::*;
use proptest::prelude::*;
use texspace::affine::{inverse_transpose_point_matrix, point_matrix};
use texspace::reference;
use texspace::{
    analyze, texture_frame, texture_lights_with, FrameOptions, LightStrategy, Mode,
    Status, ISOTROPY_TOLERANCE,
};


proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    /// M (Eq. 14) and B (Eq. 10) for every rule and a depth multiplier
    /// equal the blocks of (A⁻¹)ᵀ and A from the general formulation.
    #[test]
    fn closed_forms_match_general_formulation(case in cases(6.0, 4.0), depth in 0.25f64..4.0) {
        let (pc, cc) = centred(&case);
        let bound = f64_bound(&case);
        for rule in rules() {
            for (mode, depth) in [(Mode::Direction, 1.0), (Mode::Vector, 1.0), (Mode::Direction, depth)] {
                let f = texture_frame(&case.p, &case.c, &FrameOptions { rule, depth, mode });
                prop_assert_eq!(f.status, Status::OK);
                let r = match mode {
                    Mode::Direction => reference::direction_matrix(&pc, &cc, rule, depth),
                    Mode::Vector => reference::vector_matrix(&pc, &cc, rule, depth),
                }.unwrap();
                let e = row_rel_err(&f.matrix, &r);
                prop_assert!(e <= bound, "{} {:?}: error {:e} > bound {:e}\n{:?}\nvs {:?}", rule, mode, e, bound, f.matrix, r);
            }
        }
    }

    /// A·p_i = (s_i, t_i, 0, 1), A·(p0 + (b/a) n̂) = (s0, t0, 1, 1), and the
    /// block-method (A⁻¹)ᵀ is the general inverse-transpose of A.
    #[test]
    fn affine_forms(case in cases(3.0, 3.0)) {
        let opts = FrameOptions::default();
        let (a, st) = point_matrix(&case.p, &case.c, &opts);
        prop_assert_eq!(st, Status::OK);
        let scale = a.iter().take(3).map(|r| r[..3].iter().map(|v| v * v).sum::<f64>().sqrt()).fold(0.0, f64::max);
        let pmax = case.p.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        let tol = f64_bound(&case) * (1.0 + scale * pmax + case.c.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs())));
        let apply = |x: [f64; 3]| [0, 1, 2, 3].map(|i| a[i][0] * x[0] + a[i][1] * x[1] + a[i][2] * x[2] + a[i][3]);
        for i in 0..3 {
            let r = apply(case.p[i]);
            let want = [case.c[i][0], case.c[i][1], 0.0, 1.0];
            for k in 0..4 { prop_assert!((r[k] - want[k]).abs() <= tol, "vertex {} row {}: {} vs {}", i, k, r[k], want[k]); }
        }
        let ba = analyze(&case.p, &case.c, ISOTROPY_TOLERANCE).normal_scales.estimate;
        let n = unit_normal(&case.p);
        let top = apply([0, 1, 2].map(|k| case.p[0][k] + ba * n[k]));
        let want = [case.c[0][0], case.c[0][1], 1.0, 1.0];
        for k in 0..4 { prop_assert!((top[k] - want[k]).abs() <= tol, "normal tip row {}: {} vs {}", k, top[k], want[k]); }
        // (A⁻¹)ᵀ by Eq. 11 against the general inverse of A.
        let (ait, _) = inverse_transpose_point_matrix(&case.p, &case.c, &opts);
        let inv = reference::transpose4(&reference::invert4(&a).unwrap());
        let mag = inv.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        for i in 0..4 { for j in 0..4 {
            prop_assert!((ait[i][j] - inv[i][j]).abs() <= tol * mag, "({},{}) {} vs {}", i, j, ait[i][j], inv[i][j]);
        }}
    }

    /// The normal maps to +u (whatever the sign of Δ), det(M) has the sign
    /// of Δ, and the mirrored flag says so.
    #[test]
    fn normal_to_plus_u_and_determinant_sign(case in cases(4.0, 4.0)) {
        for rule in rules() {
            let m = texture_frame(&case.p, &case.c, &FrameOptions { rule, ..Default::default() }).matrix;
            let n = unit_normal(&case.p);
            let mn = mat_vec(&m, n);
            let rows = (dot(m[0], m[0]) + dot(m[1], m[1])).sqrt();
            prop_assert!(mn[2] > 0.0, "normal must map to +u, got {:?}", mn);
            prop_assert!(mn[0].abs() + mn[1].abs() <= f64_bound(&case) * rows, "M·n̂ = {:?}", mn);
            prop_assert_eq!(det(&m) < 0.0, case.mirrored);
        }
        let a = analyze(&case.p, &case.c, ISOTROPY_TOLERANCE);
        prop_assert_eq!(a.mirrored, case.mirrored);
        prop_assert_eq!(a.delta < 0.0, case.mirrored);
    }

    /// Every rule's b/a against the reference's eigenvalues; estimate within
    /// [√l1, √l0] and ≥ √(l0/2) (Eq. 25–26); geometric = √(|n|/|Δ|).
    #[test]
    fn normal_scale_rules(case in cases(3.0, 4.0)) {
        let a = analyze(&case.p, &case.c, ISOTROPY_TOLERANCE);
        let (pc, cc) = centred(&case);
        let tol = f64_bound(&case);
        for rule in rules() {
            let want = reference::normal_scale(&pc, &cc, rule).unwrap();
            let got = a.normal_scales.get(rule);
            // Every rule, l1's included (l1 = (|n|²/Δ²)/l0 in both), within
            // the same bound: no slack for elongated bindings.
            prop_assert!((got - want).abs() <= tol * want, "{}: {} vs {}", rule, got, want);
        }
        let s = a.normal_scales;
        let slack = 1.0 + 1e-12;
        prop_assert!(s.lower <= s.estimate * slack && s.estimate <= s.upper * slack);
        prop_assert!(s.estimate * slack >= (a.l0 / 2.0).sqrt());
        prop_assert!(s.lower <= s.harmonic * slack && s.harmonic <= s.geometric * slack && s.geometric <= s.arithmetic * slack && s.arithmetic <= s.upper * slack);
        let geo = (a.normal_length / a.delta.abs()).sqrt();
        prop_assert!((s.geometric - geo).abs() <= 1e-14 * geo);
        prop_assert!(((s.upper * s.lower).sqrt() - geo).abs() <= tol * geo);
        prop_assert!((a.anisotropy / case.anisotropy - 1.0).abs() <= tol * case.anisotropy);
    }

    /// Isotropic bindings (rotation + uniform scale, mirrored or not): the
    /// isotropy test passes and every rule gives the same b/a.
    #[test]
    fn rules_agree_on_isotropic_bindings(case in cases(3.0, 0.0)) {
        let a = analyze(&case.p, &case.c, ISOTROPY_TOLERANCE);
        prop_assert!(a.isotropic, "{:?}", case);
        let want = a.normal_scales.estimate;
        for rule in rules().iter().take(7) {
            let got = a.normal_scales.get(*rule);
            prop_assert!((got - want).abs() <= 1e-9 * want, "{}: {} vs {}", rule, got, want);
            let m = texture_frame(&case.p, &case.c, &FrameOptions { rule: *rule, ..Default::default() }).matrix;
            // M is a scaled rotation (or reflection): M·Mᵀ = k² I.
            let k2 = dot(m[0], m[0]);
            for i in 0..3 { for j in 0..3 {
                let g = dot(m[i], m[j]);
                let e = if i == j { k2 } else { 0.0 };
                prop_assert!((g - e).abs() <= 1e-8 * k2, "G[{}][{}] = {} vs {}", i, j, g, e);
            }}
        }
    }

    /// Any visible stretch fails the isotropy test.
    #[test]
    fn anisotropic_bindings_fail_isotropy_test(case in cases(3.0, 4.0)) {
        prop_assume!(case.anisotropy > 1.001);
        prop_assert!(!analyze(&case.p, &case.c, ISOTROPY_TOLERANCE).isotropic);
    }

    /// With normals carried by M and lights by B, N·L is preserved; and the
    /// light transform equals normalise(M·L) with either strategy.
    #[test]
    fn lights_and_vector_mode(case in cases(3.0, 3.0), ls in prop::collection::vec(prop::array::uniform3(-1.0f64..1.0), 1..6), nrm in prop::array::uniform3(-1.0f64..1.0)) {
        prop_assume!(ls.iter().all(|l| dot(*l, *l) > 1e-4));
        let m = texture_frame(&case.p, &case.c, &FrameOptions::default()).matrix;
        let b = texture_frame(&case.p, &case.c, &FrameOptions { mode: Mode::Vector, ..Default::default() }).matrix;
        for l in &ls {
            let (mn, bl) = (mat_vec(&m, nrm), mat_vec(&b, *l));
            let scale = (dot(mn, mn) * dot(bl, bl)).sqrt().max(dot(nrm, nrm).sqrt() * dot(*l, *l).sqrt());
            prop_assert!((dot(mn, bl) - dot(nrm, *l)).abs() <= f64_bound(&case) * scale, "{} vs {}", dot(mn, bl), dot(nrm, *l));
        }
        let mut out = vec![[0.0; 3]; ls.len()];
        for strategy in [LightStrategy::Deferred, LightStrategy::Folded] {
            texture_lights_with(&case.p, &case.c, &FrameOptions::default(), &ls, &mut out, strategy);
            for (o, l) in out.iter().zip(&ls) {
                let w = mat_vec(&m, *l);
                let len = dot(w, w).sqrt();
                prop_assert!((dot(*o, *o) - 1.0).abs() < 1e-12);
                for k in 0..3 { prop_assert!((o[k] - w[k] / len).abs() <= 1e-9, "{:?} vs {:?}", o, w); }
            }
        }
    }
}
