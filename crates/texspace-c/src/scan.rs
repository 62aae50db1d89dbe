//! The input scans every call makes before it writes: every vertex
//! coordinate finite, every index below the vertex count. Written to
//! vectorise (no early exit inside a block; non-finite is an exponent of all
//! ones, tested on the bits) and spread over the core's thread pool for
//! large inputs, so that the checks cost a small part of the batch they
//! guard.

use texspace_core::Real;

/// A coordinate type whose non-finite values can be told from the bits.
pub trait Coord: Real {
    /// True for ±∞ and NaN: the exponent field is all ones.
    fn non_finite(self) -> bool;
}

impl Coord for f32 {
    #[inline(always)]
    fn non_finite(self) -> bool {
        const EXP: u32 = 0x7f80_0000;
        self.to_bits() & EXP == EXP
    }
}

impl Coord for f64 {
    #[inline(always)]
    fn non_finite(self) -> bool {
        const EXP: u64 = 0x7ff0_0000_0000_0000;
        self.to_bits() & EXP == EXP
    }
}

/// Elements from which a scan is split over threads.
const PARALLEL_FROM: usize = 1 << 16;

/// Whether a scan may use threads: not when the call asked for one.
pub fn parallel_scans(threads: Option<usize>) -> bool {
    threads != Some(1)
}

/// `find(part)` over consecutive parts of `items` (in parallel on the
/// global rayon pool, the core's, when large and `parallel`); the first
/// part's answer, offset to an index into `items`.
fn first_in_parts<T: Sync>(items: &[T], parallel: bool, find: impl Fn(&[T]) -> Option<usize> + Sync) -> Option<usize> {
    use rayon::prelude::*;
    if !parallel || items.len() < PARALLEL_FROM {
        return find(items);
    }
    let part = PARALLEL_FROM / 4;
    items
        .par_chunks(part)
        .enumerate()
        .find_map_first(|(k, chunk)| find(chunk).map(|i| k * part + i))
}

/// How many of `xs` are not finite (the loop that must vectorise).
#[inline(always)]
fn count_non_finite<S: Coord>(xs: &[S]) -> u32 {
    xs.iter().fold(0u32, |n, &x| n + x.non_finite() as u32)
}

/// How many of `ix` are `>= v`.
#[inline(always)]
fn count_at_least(ix: &[u32], v: u32) -> u32 {
    ix.iter().fold(0u32, |n, &i| n + (i >= v) as u32)
}

/// The same loops compiled for AVX2, taken when the CPU has it (twice the
/// lanes of the x86-64 baseline the library is built for).
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::Coord;
    #[target_feature(enable = "avx2")]
    pub unsafe fn count_non_finite<S: Coord>(xs: &[S]) -> u32 {
        super::count_non_finite(xs)
    }
    #[target_feature(enable = "avx2")]
    pub unsafe fn count_at_least(ix: &[u32], v: u32) -> u32 {
        super::count_at_least(ix, v)
    }
}

#[cfg(target_arch = "x86_64")]
fn has_avx2() -> bool {
    std::arch::is_x86_feature_detected!("avx2")
}

fn count_non_finite_fast<S: Coord>(xs: &[S], avx2: bool) -> u32 {
    #[cfg(target_arch = "x86_64")]
    if avx2 {
        // SAFETY: the CPU has AVX2 (checked by the caller with has_avx2).
        return unsafe { avx2::count_non_finite(xs) };
    }
    let _ = avx2;
    count_non_finite(xs)
}

fn count_at_least_fast(ix: &[u32], v: u32, avx2: bool) -> u32 {
    #[cfg(target_arch = "x86_64")]
    if avx2 {
        // SAFETY: as above.
        return unsafe { avx2::count_at_least(ix, v) };
    }
    let _ = avx2;
    count_at_least(ix, v)
}

#[cfg(not(target_arch = "x86_64"))]
fn has_avx2() -> bool {
    false
}

/// The first row holding an infinite or NaN coordinate.
pub fn first_non_finite<S: Coord, const N: usize>(rows: &[[S; N]], parallel: bool) -> Option<usize> {
    let avx2 = has_avx2();
    first_in_parts(rows, parallel, |rows| {
        const BLOCK: usize = 1024;
        rows.chunks(BLOCK).enumerate().find_map(|(b, block)| {
            let bad = count_non_finite_fast(block.as_flattened(), avx2);
            if bad == 0 {
                return None;
            }
            block
                .iter()
                .position(|r| r.iter().any(|&x| x.non_finite()))
                .map(|i| b * BLOCK + i)
        })
    })
}

/// The first triangle with an index `>= vertex_count`, and its corner.
pub fn first_out_of_range(ix: &[[u32; 3]], vertex_count: usize, parallel: bool) -> Option<(usize, usize)> {
    if vertex_count > u32::MAX as usize {
        return None; // every u32 index is in range
    }
    let v = vertex_count as u32;
    let avx2 = has_avx2();
    let t = first_in_parts(ix, parallel, |ix| {
        const BLOCK: usize = 1024;
        ix.chunks(BLOCK).enumerate().find_map(|(b, block)| {
            let bad = count_at_least_fast(block.as_flattened(), v, avx2);
            if bad == 0 {
                return None;
            }
            block.iter().position(|tri| tri.iter().any(|&i| i >= v)).map(|i| b * BLOCK + i)
        })
    })?;
    Some((t, ix[t].iter().position(|&i| i >= v).unwrap_or(0)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_finite_is_exactly_not_is_finite() {
        for x in [0.0f32, -0.0, 1.0, f32::MAX, f32::MIN_POSITIVE, 1e-45, f32::INFINITY, f32::NEG_INFINITY, f32::NAN, -f32::NAN] {
            assert_eq!(x.non_finite(), !x.is_finite(), "{x}");
            assert_eq!((x as f64).non_finite(), !(x as f64).is_finite(), "{x}");
        }
        assert!(f32::from_bits(0x7f80_0001).non_finite() && f64::from_bits(0xfff0_0000_0000_0001).non_finite());
    }

    #[test]
    fn the_avx2_and_baseline_loops_agree() {
        let xs: Vec<f32> = (0..5000).map(|i| if i % 97 == 3 { f32::NAN } else if i % 89 == 1 { f32::NEG_INFINITY } else { i as f32 }).collect();
        let ix: Vec<u32> = (0..5000).map(|i| (i * 7919) % 6007).collect();
        let want = xs.iter().filter(|x| !x.is_finite()).count() as u32;
        for avx2 in [false, has_avx2()] {
            assert_eq!(count_non_finite_fast(&xs, avx2), want);
            let ys: Vec<f64> = xs.iter().map(|&x| x as f64).collect();
            assert_eq!(count_non_finite_fast(&ys, avx2), want);
            assert_eq!(count_at_least_fast(&ix, 5000, avx2), ix.iter().filter(|&&i| i >= 5000).count() as u32);
        }
    }

    #[test]
    fn the_first_bad_row_is_found_at_every_position_and_thread_count() {
        let n = 3 * PARALLEL_FROM + 5;
        let mut rows = vec![[1.0f32, 2.0, 3.0]; n];
        let mut ix = vec![[0u32, 1, 2]; n];
        assert_eq!(first_non_finite(&rows, true), None);
        assert_eq!(first_out_of_range(&ix, 3, true), None);
        for bad in [0, 1023, 1024, PARALLEL_FROM + 7, n - 1] {
            for threads in [false, true] {
                rows[bad][2] = f32::NAN;
                rows[n - 1 - bad / 2][0] = f32::INFINITY; // a later one loses
                assert_eq!(first_non_finite(&rows, threads), Some(bad.min(n - 1 - bad / 2)), "{bad} {threads}");
                rows[bad] = [1.0, 2.0, 3.0];
                rows[n - 1 - bad / 2] = [1.0, 2.0, 3.0];
                ix[bad][1] = 3;
                assert_eq!(first_out_of_range(&ix, 3, threads), Some((bad, 1)), "{bad} {threads}");
                ix[bad][1] = 1;
            }
        }
        assert_eq!(first_out_of_range(&[[u32::MAX, 0, 0]], 1 << 33, false), None);
    }
}

#[cfg(test)]
mod speed {
    #[test]
    #[ignore]
    fn scan_speed() {
        let v: usize = std::env::var("SCAN_V").map_or(2_000_000, |s| s.parse().unwrap());
        let p = vec![[0.5f32, 1.0, 2.0]; v];
        let ix: Vec<[u32; 3]> = (0..2 * v as u32).map(|i| [i / 2, i / 2 + 1, i / 2 + 2]).collect();
        for threads in [false, true] {
            let s = std::time::Instant::now();
            for _ in 0..10 {
                assert!(super::first_non_finite(&p, threads).is_none());
            }
            let a = s.elapsed().as_secs_f64() * 100.0;
            let s = std::time::Instant::now();
            for _ in 0..10 {
                assert!(super::first_out_of_range(&ix, v + 3, threads).is_none());
            }
            let b = s.elapsed().as_secs_f64() * 100.0;
            eprintln!("parallel {threads}: positions {a:.2} ms, indices {b:.2} ms");
        }
    }
}
