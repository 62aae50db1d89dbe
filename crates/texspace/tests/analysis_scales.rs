//! `analyze_scales` against `analyze`: the same status, anisotropy, b/a
//! under every rule and isotropy flag, bit for bit, on seeded triangles
//! from well-shaped to slivers, mirrored, at extreme magnitudes, degenerate
//! and with non-finite inputs, in f32 and f64.

use texspace::{analyze, analyze_scales, Real, ISOTROPY_TOLERANCE};

fn check<S: Real + std::fmt::Debug>(p: &[[S; 3]; 3], c: &[[S; 2]; 3]) {
    let a = analyze(p, c, ISOTROPY_TOLERANCE);
    let b = analyze_scales(p, c, ISOTROPY_TOLERANCE);
    let bits = |x: S| x.to_f64().to_bits();
    assert_eq!(a.status, b.status, "{p:?} {c:?}");
    assert_eq!(a.isotropic, b.isotropic, "{p:?} {c:?}");
    assert_eq!(bits(a.anisotropy), bits(b.anisotropy), "{p:?} {c:?}");
    let (x, y) = (a.normal_scales, b.normal_scales);
    for (u, v) in [
        (x.isotropic, y.isotropic),
        (x.lower, y.lower),
        (x.upper, y.upper),
        (x.arithmetic, y.arithmetic),
        (x.geometric, y.geometric),
        (x.harmonic, y.harmonic),
        (x.estimate, y.estimate),
    ] {
        assert_eq!(bits(u), bits(v), "{p:?} {c:?}");
    }
}

#[test]
fn the_same_numbers_and_statuses_as_analyze() {
    let mut seed = 0x6a09_e667_f3bc_c908u64;
    let mut unit = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let specials = [0.0, -0.0, 1e-300, 1e300, f64::MAX, f64::MIN_POSITIVE, 1e-45, 3e38, f64::INFINITY, f64::NAN];
    let mut n = 0;
    for case in 0..60_000usize {
        // Scales from 1e-40 to 1e40 (and the f64 extremes below), slivers
        // by squashing one axis, exact copies of a corner for degeneracy.
        let scale = 10f64.powi((case % 81) as i32 - 40);
        let squash = if case % 7 == 0 { 1e-9 } else { 1.0 };
        let mut p = [[0.0f64; 3]; 3].map(|_| [unit() * scale, unit() * scale * squash, unit() * scale]);
        let mut c = [[0.0f64; 2]; 3].map(|_| [unit(), unit() * if case % 11 == 0 { 1e-12 } else { 1.0 }]);
        match case % 13 {
            0 => p[2] = p[1],
            1 => c[2] = c[0],
            2 => p[1][(case / 13) % 3] = specials[(case / 39) % specials.len()],
            3 => c[0][(case / 13) % 2] = specials[(case / 26) % specials.len()],
            _ => {}
        }
        check(&p, &c);
        check(&p.map(|v| v.map(|x| x as f32)), &c.map(|v| v.map(|x| x as f32)));
        n += 1;
    }
    assert_eq!(n, 60_000);
}
