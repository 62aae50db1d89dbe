//! Table 1 of HPL-1999-103 (§3.6), reproduced by counting the operations the
//! kernel performs on the counting scalar, for N = 0…8 lights.

use texspace::count::{measure, Counted, OpCounts};
use texspace::kernel::{self, direction_matrix, hrows, lights_deferred, lights_folded, normal_scale};
use texspace::{texture_lights_with, FrameOptions, LightStrategy, NormalScale};

fn triangle() -> ([[Counted; 3]; 3], [[Counted; 2]; 3]) {
    let p = [[0.1, 0.2, 0.3], [2.0, 0.5, -0.25], [0.3, 1.7, 0.4]].map(|v| v.map(Counted));
    let c = [[0.05, 0.1], [0.9, 0.2], [0.2, 0.8]].map(|v| v.map(Counted));
    (p, c)
}

fn lights(n: usize) -> Vec<[Counted; 3]> {
    (0..n)
        .map(|i| [0.3 + i as f64, -0.2, 1.0].map(Counted))
        .collect()
}

fn expect(add: u64, mul: u64, div: u64, sqrt: u64) -> (u64, u64, u64, u64) {
    (add, mul, div, sqrt)
}

fn arith(c: OpCounts) -> (u64, u64, u64, u64) {
    (c.add, c.mul, c.div, c.sqrt)
}

#[test]
fn table1_deferred_scaling() {
    let (p, c) = triangle();
    for n in 0..=8u64 {
        let ls = lights(n as usize);
        let mut out = vec![[Counted(0.0); 3]; n as usize];
        let ((), counts) = measure(|| {
            let h = hrows(&p, &c);
            let k = normal_scale(&h, NormalScale::Estimate);
            lights_deferred(&h, k, &ls, &mut out);
        });
        assert_eq!(
            arith(counts),
            expect(27 + 8 * n, 32 + 18 * n, 2 + n, 1 + n),
            "N = {n}"
        );
    }
}

#[test]
fn table1_folded_scaling() {
    let (p, c) = triangle();
    for n in 0..=8u64 {
        let ls = lights(n as usize);
        let mut out = vec![[Counted(0.0); 3]; n as usize];
        let ((), counts) = measure(|| {
            let h = hrows(&p, &c);
            let k = normal_scale(&h, NormalScale::Estimate);
            let m = direction_matrix(&h, k);
            lights_folded(&m, &ls, &mut out);
        });
        assert_eq!(
            arith(counts),
            expect(27 + 8 * n, 41 + 15 * n, 2 + n, 1 + n),
            "N = {n}"
        );
    }
}

/// The public entry point runs exactly the paper's sequence plus the
/// degeneracy guards of SPEC §6 (6 add and 14 mult, no divisions or roots),
/// and picks the cheaper strategy for each N.
#[test]
fn entry_point_is_table1_plus_guards() {
    let (p, c) = triangle();
    let opts = FrameOptions::default();
    for n in 0..=8u64 {
        let ls = lights(n as usize);
        let mut out = vec![[Counted(0.0); 3]; n as usize];
        for strategy in [LightStrategy::Deferred, LightStrategy::Folded] {
            let (_, counts) =
                measure(|| texture_lights_with(&p, &c, &opts, &ls, &mut out, strategy));
            let mul = match strategy {
                LightStrategy::Deferred => 32 + 18 * n,
                LightStrategy::Folded => 41 + 15 * n,
            };
            assert_eq!(
                arith(counts),
                expect(27 + 8 * n + 6, mul + 14, 2 + n, 1 + n),
                "N = {n}, {strategy:?}"
            );
        }
        let chosen = LightStrategy::for_lights(n as usize);
        let (d, f) = (32 + 18 * n, 41 + 15 * n);
        assert!(match chosen {
            LightStrategy::Deferred => d < f,
            LightStrategy::Folded => f <= d,
        });
    }
}

/// Both strategies give the same directions (up to rounding).
#[test]
fn strategies_agree() {
    let (p, c) = triangle();
    let ls = lights(5);
    let mut a = vec![[Counted(0.0); 3]; 5];
    let mut b = a.clone();
    texture_lights_with(
        &p,
        &c,
        &FrameOptions::default(),
        &ls,
        &mut a,
        LightStrategy::Deferred,
    );
    texture_lights_with(
        &p,
        &c,
        &FrameOptions::default(),
        &ls,
        &mut b,
        LightStrategy::Folded,
    );
    for (x, y) in a.iter().zip(&b) {
        for k in 0..3 {
            assert!((x[k].0 - y[k].0).abs() < 1e-15, "{x:?} vs {y:?}");
        }
    }
}

/// `kernel::frame`, the function the batch drivers and both SIMD widths run
/// for every triangle, is Table 1's folded sequence with N = 0 (27 add,
/// 41 mult, 2 div, 1 sqrt) plus the guards (6 add, 14 mult); a depth
/// multiplier costs exactly one more multiplication. `texture_frame` (the
/// per-triangle entry point) runs the same and nothing more on a good
/// triangle.
#[test]
fn kernel_frame_is_table1_plus_guards() {
    let (p, c) = triangle();
    for depth in [None, Some(Counted(1.5))] {
        let ((), counts) = measure(|| {
            let r = kernel::frame(&p, &c, NormalScale::Estimate, depth, false);
            std::hint::black_box(r.matrix);
        });
        let extra = depth.is_some() as u64;
        assert_eq!(arith(counts), expect(27 + 6, 41 + 14 + extra, 2, 1), "depth {depth:?}");
    }
    for (depth, extra) in [(1.0, 0), (1.5, 1)] {
        let opts = FrameOptions { depth, ..Default::default() };
        let (f, counts) = measure(|| texspace::texture_frame(&p, &c, &opts));
        assert!(f.status.is_ok());
        assert_eq!(arith(counts), expect(27 + 6, 41 + 14 + extra, 2, 1), "depth {depth}");
    }
}
