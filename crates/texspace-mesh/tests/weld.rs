//! The position weld (`Mesh::weld_positions`): dense ids in order of first
//! appearance, bit-equal positions (`−0` = `+0`) together, the same on any
//! number of threads, against a plain map written here.

use std::collections::HashMap;
use texspace_mesh::Mesh;

/// First-appearance ids by a map from the position's bits.
fn reference(p: &[[f32; 3]]) -> Vec<u32> {
    let mut map = HashMap::new();
    p.iter()
        .map(|q| {
            let k = q.map(|c| if c == 0.0 { 0 } else { c.to_bits() });
            let next = map.len() as u32;
            *map.entry(k).or_insert(next)
        })
        .collect()
}

/// `n` positions drawn from `distinct` values, some of them signed zeros
/// and NaNs, in a seeded random order.
fn positions(n: usize, distinct: usize, seed: u64) -> Vec<[f32; 3]> {
    let mut s = seed | 1;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        s
    };
    (0..n)
        .map(|_| {
            let r = next() as usize % distinct;
            match r % 97 {
                0 => [0.0, -0.0, r as f32],
                1 => [-0.0, 0.0, r as f32],
                2 => [f32::NAN, 1.0, 2.0],
                _ => [r as f32 * 0.5, (r % 7) as f32, -(r as f32)],
            }
        })
        .collect()
}

#[test]
fn weld_matches_a_plain_map_on_any_thread_count() {
    // Below and above the size from which the weld runs on every thread.
    for (n, distinct) in [(1000, 300), (200_000, 150_000), (300_000, 7), (250_000, 1_000_000)] {
        let p = positions(n, distinct, n as u64);
        let want = reference(&p);
        for threads in [1, 2, 3, 8] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            let mut m = Mesh { positions: p.clone(), ..Mesh::default() };
            pool.install(|| m.weld_positions());
            assert_eq!(m.position_ids, want, "{n} positions, {distinct} distinct, {threads} threads");
        }
    }
}
