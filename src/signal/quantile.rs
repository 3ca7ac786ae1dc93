//! Order statistics of large spectra and envelopes without sorting them:
//! the k-th smallest of a set of slices, the same value (in `total_cmp`'s
//! order) as `select_nth_unstable_by(k, f64::total_cmp)` on their
//! concatenation gives.
//!
//! The clipping's median, the band scores' segment medians and the
//! tones' local medians ask for one order statistic of many values each
//! (the noise floors' medians are estimated instead: `floor_median`). A strided sample brackets the
//! wanted rank between two of its own order statistics; one counting pass
//! over the values keeps only those inside the bracket (a few per cent
//! of them), and the selection runs on those. When the bracket misses the
//! rank (rarely: it is six standard deviations of the sample's rank wide),
//! the plain selection over every value is done instead, so the result is
//! always exact.

/// Below this many values a plain selection is as fast.
const DIRECT: usize = 2048;
/// Sample size for the bracket.
const SAMPLE: usize = 256;

/// `total_cmp`'s order as a plain integer order.
#[inline]
fn key(v: f64) -> i64 {
    let b = v.to_bits() as i64;
    b ^ ((((b >> 63) as u64) >> 1) as i64)
}

/// The `k`-th smallest (0-based) of the values of `parts` taken together,
/// in `f64::total_cmp`'s order. `k` must be below their total length.
pub(crate) fn kth_smallest(parts: &[&[f64]], k: usize, scratch: &mut Vec<f64>) -> f64 {
    let n: usize = parts.iter().map(|p| p.len()).sum();
    assert!(k < n, "rank {k} of {n} values");
    if n >= DIRECT {
        if let Some(v) = bracketed(parts, n, k, scratch) {
            return v;
        }
    }
    scratch.clear();
    for p in parts {
        scratch.extend_from_slice(p);
    }
    *scratch.select_nth_unstable_by(k, |a, b| a.total_cmp(b)).1
}

/// The value at position `i` of the concatenation.
fn at(parts: &[&[f64]], mut i: usize) -> f64 {
    for p in parts {
        if i < p.len() {
            return p[i];
        }
        i -= p.len();
    }
    unreachable!("index inside the parts")
}

/// The bracketed selection (see the module docs); `None` when the bracket
/// misses the rank.
fn bracketed(parts: &[&[f64]], n: usize, k: usize, scratch: &mut Vec<f64>) -> Option<f64> {
    let sample = if n >= 4 * SAMPLE * 8 { 2 * SAMPLE } else { SAMPLE };
    if scratch.len() < n.max(sample) {
        scratch.resize(n.max(sample), 0.0);
    }
    for (j, s) in scratch[..sample].iter_mut().enumerate() {
        *s = at(parts, j * n / sample + n / (2 * sample));
    }
    // The wanted rank's place in the sample, ± 3 standard deviations of it.
    let p = (k as f64 + 0.5) / n as f64;
    let centre = p * sample as f64;
    let spread = 3.0 * (sample as f64 * p * (1.0 - p)).sqrt() + 2.0;
    let lo_rank = (centre - spread).floor();
    let hi_rank = (centre + spread).ceil();
    let s = &mut scratch[..sample];
    let lo = if lo_rank < 0.0 { i64::MIN } else { key(*s.select_nth_unstable_by(lo_rank as usize, |a, b| a.total_cmp(b)).1) };
    let hi = if hi_rank >= sample as f64 { i64::MAX } else { key(*s.select_nth_unstable_by(hi_rank as usize, |a, b| a.total_cmp(b)).1) };
    select_in(parts, n, k, lo, hi, scratch)
}

/// The `k`-th smallest if it lies in the bracket of keys [lo, hi].
fn select_in(parts: &[&[f64]], n: usize, k: usize, lo: i64, hi: i64, scratch: &mut Vec<f64>) -> Option<f64> {
    if scratch.len() < n {
        scratch.resize(n, 0.0);
    }
    // Values below the bracket counted, those inside kept (without a branch:
    // a good part of them are kept, in no order a predictor could follow).
    let mut below = 0usize;
    let mut kept = 0usize;
    for part in parts {
        for &v in part.iter() {
            let c = key(v);
            below += (c < lo) as usize;
            scratch[kept] = v;
            kept += (c >= lo && c <= hi) as usize;
        }
    }
    if k < below || k >= below + kept {
        return None;
    }
    Some(*scratch[..kept].select_nth_unstable_by(k - below, |a, b| a.total_cmp(b)).1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha12Rng;

    fn plain(parts: &[&[f64]], k: usize) -> f64 {
        let mut v: Vec<f64> = parts.iter().flat_map(|p| p.iter().copied()).collect();
        *v.select_nth_unstable_by(k, |a, b| a.total_cmp(b)).1
    }

    #[test]
    fn equals_the_plain_selection() {
        let mut rng = ChaCha12Rng::seed_from_u64(3);
        let mut scratch = Vec::new();
        for trial in 0..60 {
            let n = [100, 2047, 2048, 5000, 20_000][trial % 5];
            // Exponential bins, a few strong lines, and many ties.
            let mut v: Vec<f64> = (0..n).map(|_| -(1.0 - rng.random::<f64>()).ln()).collect();
            for j in (0..n).step_by(97) {
                v[j] = 1e6;
            }
            if trial % 3 == 0 {
                v.iter_mut().for_each(|x| *x = (*x * 4.0).round());
            }
            let cut = rng.random_range(0..n);
            let (a, b) = v.split_at(cut);
            for k in [0, 1, n / 2, n - 1 - n / 100, n - 3, n - 1, rng.random_range(0..n)] {
                let want = plain(&[a, b], k);
                assert_eq!(kth_smallest(&[a, b], k, &mut scratch).to_bits(), want.to_bits(), "n {n} k {k}");
            }
        }
    }

    #[test]
    fn a_missed_bracket_falls_back() {
        // A sample that sees only one value while the rank lies elsewhere.
        let n = 4096;
        let v: Vec<f64> = (0..n).map(|i| if i % 16 == 8 { 5.0 } else { i as f64 }).collect();
        let mut scratch = Vec::new();
        for k in [10, n / 2, n - 5] {
            assert_eq!(kth_smallest(&[&v], k, &mut scratch), plain(&[&v], k));
        }
    }
}
