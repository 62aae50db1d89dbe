//! Nearest-rank percentiles of large `f64` columns without reordering them:
//! a histogram of the values' order-preserving integer keys finds the bin
//! of each wanted rank, and only those bins' values are gathered and
//! narrowed further (16 bits of the key per level, so at most four
//! levels). Three streaming passes over a column (range, histogram,
//! gather) instead of the swaps of a selection; the values are exactly
//! those a sort gives.

/// Bits of the key resolved per level (65,536 bins: the histogram stays in
/// the L2 cache).
const BITS: u32 = 16;

/// Candidates sorted directly once they are this few.
const SMALL: usize = 2048;

/// `f64::total_cmp`'s order as an unsigned key (NaN, which marks a value
/// that is absent, as [`ABSENT`]).
pub fn key(x: f64) -> u64 {
    let b = x.to_bits();
    if x.is_nan() {
        ABSENT
    } else if b >> 63 == 1 {
        !b
    } else {
        b | 1 << 63
    }
}

/// The key of a value that is absent (above every other key).
pub const ABSENT: u64 = u64::MAX;

fn unkey(k: u64) -> f64 {
    f64::from_bits(if k >> 63 == 1 { k & !(1 << 63) } else { !k })
}

/// The nearest rank of the percentage `p` among `n` values (0-based).
pub fn rank_of(p: f64, n: usize) -> usize {
    (((p / 100.0) * (n - 1) as f64).round() as usize).min(n - 1)
}

/// How many keys are present and their range, gathered a part at a time
/// (while the keys are written) and merged.
#[derive(Clone, Copy, Debug)]
pub struct Extent {
    pub n: usize,
    pub lo: u64,
    pub hi: u64,
}

impl Default for Extent {
    fn default() -> Self {
        Extent { n: 0, lo: u64::MAX, hi: 0 }
    }
}

impl Extent {
    /// Count `k` in (absent keys are not).
    pub fn add(&mut self, k: u64) {
        if k != ABSENT {
            self.n += 1;
            self.lo = self.lo.min(k);
            self.hi = self.hi.max(k);
        }
    }

    pub fn merge(self, o: Extent) -> Extent {
        Extent { n: self.n + o.n, lo: self.lo.min(o.lo), hi: self.hi.max(o.hi) }
    }
}

/// The nearest-rank values at the ascending percentages `at` of the
/// values of `v` that are not NaN (NaN marks a value that is absent), or
/// `None` when every value is absent. `-0.0` ranks below `+0.0`, as in
/// `f64::total_cmp`.
pub fn percentiles_of(v: &[f64], at: &[f64]) -> Option<Vec<f64>> {
    let keys: Vec<u64> = v.iter().map(|&x| key(x)).collect();
    let e = keys.iter().fold(Extent::default(), |mut e, &k| {
        e.add(k);
        e
    });
    percentiles_of_keys(&keys, e, at)
}

/// [`percentiles_of`] on the values' keys ([`key`]), whose [`Extent`] is `e`.
pub fn percentiles_of_keys(keys: &[u64], e: Extent, at: &[f64]) -> Option<Vec<f64>> {
    percentiles_of_blocks(keys, e, &[], 0, at)
}

/// [`percentiles_of_keys`] with the [`Extent`] of each `block` keys in
/// `blocks` (or none): blocks outside every wanted bin are not read again,
/// and a block inside one bin is counted whole.
pub fn percentiles_of_blocks(keys: &[u64], e: Extent, blocks: &[Extent], block: usize, at: &[f64]) -> Option<Vec<f64>> {
    if e.n == 0 {
        return None;
    }
    let ranks: Vec<usize> = at.iter().map(|&p| rank_of(p, e.n)).collect();
    let mut out = vec![0u64; ranks.len()];
    let blocks = if block > 0 && blocks.len() == keys.len().div_ceil(block) { blocks } else { &[] };
    select(keys, e.lo, e.hi, blocks, block, &ranks, &mut out);
    Some(out.into_iter().map(unkey).collect())
}

/// Adds how many of `keys` fall in each bin to `hist`. Four interleaved
/// counters per bin, so that runs of keys in one bin (a smooth mesh's
/// neighbouring triangles) do not wait on one counter's store.
fn histogram(keys: &[u64], hist: &mut [usize], bin: impl Fn(u64) -> usize) {
    // u32 counters, each block short enough not to overflow them.
    let mut lanes = vec![[0u32; 4]; hist.len()];
    for block in keys.chunks(1 << 31) {
        let mut quads = block.chunks_exact(4);
        for q in &mut quads {
            for (j, &k) in q.iter().enumerate() {
                lanes[bin(k)][j] += 1;
            }
        }
        for &k in quads.remainder() {
            lanes[bin(k)][0] += 1;
        }
        for (h, l) in hist.iter_mut().zip(lanes.iter_mut()) {
            *h += l.iter().map(|&c| c as usize).sum::<usize>();
            *l = [0; 4];
        }
    }
}

/// `out[i]` = the key of rank `ranks[i]` (ascending) among the keys of
/// `keys` within `lo..=hi` (the others are absent); `blocks`: as in
/// [`percentiles_of_blocks`].
fn select(keys: &[u64], lo: u64, hi: u64, blocks: &[Extent], block: usize, ranks: &[usize], out: &mut [u64]) {
    if lo == hi {
        out.fill(lo);
        return;
    }
    let span = hi - lo;
    let shift = (64 - span.leading_zeros()).saturating_sub(BITS);
    let bins = (span >> shift) as usize + 1;
    // Keys outside lo..=hi go to a bin past the last (`bins`).
    let bin = |k: u64| {
        let d = k.wrapping_sub(lo);
        if d > span {
            bins
        } else {
            (d >> shift) as usize
        }
    };
    let mut hist = vec![0usize; bins + 1];
    if blocks.is_empty() {
        histogram(keys, &mut hist, bin);
    } else {
        // A run of blocks that need reading is read as one.
        let mut run = 0..0;
        for (i, (ks, e)) in keys.chunks(block).zip(blocks).enumerate() {
            let whole = if e.n == 0 {
                Some(bins)
            } else if e.n == ks.len() && bin(e.lo) == bin(e.hi) {
                Some(bin(e.lo))
            } else {
                None
            };
            match whole {
                Some(b) => {
                    hist[b] += ks.len();
                    histogram(&keys[run.start * block..(run.end * block).min(keys.len())], &mut hist, bin);
                    run = i + 1..i + 1;
                }
                None => run.end = i + 1,
            }
        }
        histogram(&keys[(run.start * block).min(keys.len())..(run.end * block).min(keys.len())], &mut hist, bin);
    }
    // Each rank's bin and its rank within the bin.
    let mut want: Vec<(usize, usize)> = Vec::with_capacity(ranks.len());
    let (mut b, mut below) = (0usize, 0usize);
    for &r in ranks {
        while below + hist[b] <= r {
            below += hist[b];
            b += 1;
        }
        want.push((b, r - below));
    }
    // The needed bins' keys, gathered in one pass (over the blocks that
    // can hold them).
    let mut needed: Vec<usize> = want.iter().map(|w| w.0).collect();
    needed.dedup();
    let mut slot = vec![u16::MAX; bins + 1];
    let mut gathered: Vec<Vec<u64>> = needed.iter().map(|&b| Vec::with_capacity(hist[b])).collect();
    for (i, &b) in needed.iter().enumerate() {
        slot[b] = i as u16;
    }
    drop(hist);
    let mut gather = |ks: &[u64]| {
        for &k in ks {
            let s = slot[bin(k)];
            if s != u16::MAX {
                gathered[s as usize].push(k);
            }
        }
    };
    if blocks.is_empty() {
        gather(keys);
    } else {
        for (ks, e) in keys.chunks(block).zip(blocks) {
            if e.n > 0 {
                let (b0, b1) = (bin(e.lo), bin(e.hi));
                if needed[needed.partition_point(|&b| b < b0)..].first().is_some_and(|&b| b <= b1) {
                    gather(ks);
                }
            }
        }
    }
    for (g, &b) in gathered.iter_mut().zip(&needed) {
        let (first, last) = (want.partition_point(|w| w.0 < b), want.partition_point(|w| w.0 <= b));
        let inner: Vec<usize> = want[first..last].iter().map(|w| w.1).collect();
        if g.len() <= SMALL {
            g.sort_unstable();
            for (o, &r) in out[first..last].iter_mut().zip(&inner) {
                *o = g[r];
            }
        } else {
            let (glo, ghi) = g.iter().fold((u64::MAX, 0), |(a, b), &k| (a.min(k), b.max(k)));
            select(g, glo, ghi, &[], 0, &inner, &mut out[first..last]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn by_sort(v: &[f64], at: &[f64]) -> Option<Vec<u64>> {
        let mut s: Vec<f64> = v.iter().copied().filter(|x| !x.is_nan()).collect();
        if s.is_empty() {
            return None;
        }
        s.sort_by(|a, b| a.total_cmp(b));
        Some(at.iter().map(|&p| s[rank_of(p, s.len())].to_bits()).collect())
    }

    fn bits(v: Option<Vec<f64>>) -> Option<Vec<u64>> {
        v.map(|v| v.into_iter().map(f64::to_bits).collect())
    }

    const AT: [f64; 11] = [0.0, 0.1, 1.0, 5.0, 25.0, 50.0, 75.0, 95.0, 99.0, 99.9, 100.0];

    #[test]
    fn keys_keep_the_total_order() {
        let v = [f64::NEG_INFINITY, -f64::MAX, -1.0, -f64::MIN_POSITIVE, -1e-320, -0.0, 0.0, 1e-320, 1.0, f64::MAX, f64::INFINITY];
        for w in v.windows(2) {
            assert!(key(w[0]) < key(w[1]), "{} {}", w[0], w[1]);
        }
        for x in v {
            assert_eq!(unkey(key(x)).to_bits(), x.to_bits());
        }
        assert_eq!(key(f64::NAN), ABSENT);
        assert!(key(f64::INFINITY) < ABSENT);
    }

    /// Against a sort on distributions that defeat a fixed binning: nearly
    /// all values in one bin (several levels deep), two far clusters,
    /// duplicates, signed zeros, subnormals, extremes, absent values.
    #[test]
    fn equal_to_a_sort_on_hostile_distributions() {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut rand = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        let n = 60_000;
        let mut cases: Vec<Vec<f64>> = vec![
            (0..n).map(|_| 1.0 + (rand() % 1000) as f64 * 1e-15).collect(),
            (0..n).map(|i| if i % 1000 == 0 { 1e300 } else { 1.0 + (rand() % 7) as f64 * f64::EPSILON }).collect(),
            (0..n).map(|i| if i % 2 == 0 { -1e-300 * (rand() % 5) as f64 } else { 1e200 + (rand() % 3) as f64 * 1e184 }).collect(),
            (0..n).map(|_| [0.0, -0.0, 5e-324, -5e-324, f64::MAX, -f64::MAX, f64::INFINITY, f64::NAN][(rand() % 8) as usize]).collect(),
            (0..n).map(|_| [f64::INFINITY, f64::NAN, f64::MAX][(rand() % 3) as usize]).collect(),
            (0..n).map(|_| f64::from_bits(rand() >> 1)).map(|x| if x.is_nan() { 2.0 } else { x }).collect(),
            (0..n).map(|i| if i % 3 == 0 { f64::NAN } else { (rand() % 1_000_000) as f64 * 1e-3 }).collect(),
            vec![3.25; n],
            vec![f64::NAN; 10],
            vec![],
        ];
        for n in [1usize, 2, 3, 7, 100, 2049, 5000] {
            cases.push((0..n).map(|_| (rand() % 17) as f64 - 8.0).collect());
        }
        // Sorted runs too: blocks inside one bin, blocks outside every
        // wanted bin.
        let mut sorted: Vec<f64> = (0..n).map(|_| (rand() % 5000) as f64).collect();
        sorted.sort_by(f64::total_cmp);
        cases.push(sorted);
        for (i, v) in cases.iter().enumerate() {
            let want = by_sort(v, &AT);
            assert_eq!(bits(percentiles_of(v, &AT)), want, "case {i}");
            let keys: Vec<u64> = v.iter().map(|&x| key(x)).collect();
            for block in [1, 7, 1000, 1 << 14] {
                let ext = |ks: &[u64]| {
                    let mut e = Extent::default();
                    ks.iter().for_each(|&k| e.add(k));
                    e
                };
                let blocks: Vec<Extent> = keys.chunks(block).map(ext).collect();
                let got = percentiles_of_blocks(&keys, ext(&keys), &blocks, block, &AT);
                assert_eq!(bits(got), want, "case {i}, blocks of {block}");
            }
        }
    }
}
