//! The medians behind the SES noise floors, from a histogram of the
//! values' logarithms: to within 0.2 % of the exact median, at a cost
//! proportional to the bins a sliding neighbourhood gains and loses.
//!
//! A floor is the median of a neighbourhood thousands of bins wide, asked
//! for on a grid whose cells' neighbourhoods overlap by 97 %. An exact
//! order statistic must keep the window's values in order; here they are
//! counted in buckets of a 512th of an octave's span (the exponent and the
//! top nine mantissa bits of the f64: 0.1–0.2 % of their values wide), the
//! bucket holding the wanted rank is found by walking from the last one,
//! and the value is interpolated in it by rank. The statistical scatter of such a median (1.44/√n of itself, 2–3 %
//! for n of a few thousand) is ten or twenty times the bucket's width, so
//! the floor is as good an estimate of the noise as the exact median (the
//! envelope benchmark's 4001 diagnoses came out identical).
//!
//! The counts span ±3 octaves around a centre (the previous cell's median,
//! or a strided sample's; the exact median when the rank walks off them).
//! Results depend only on the values and the window, never on the centre:
//! the same window gives the same floor from a sweep or from scratch.

use super::quantile::kth_smallest;

/// Buckets per octave, as mantissa bits.
const MANTISSA_BITS: u32 = 9;
const SHIFT: u32 = 52 - MANTISSA_BITS;
/// Octaves counted either side of the centre (a neighbouring cell's median
/// or a sample's is well within a factor of 8 of the window's).
const OCTAVES: i64 = 3;
const BUCKETS: usize = (2 * OCTAVES as usize) << MANTISSA_BITS;

/// The bucket of a non-negative value: its bits' top (exponent and
/// mantissa) part, increasing with the value.
#[inline]
fn bucket_key(v: f64) -> i64 {
    (v.to_bits() >> SHIFT) as i64
}

/// The smallest value of bucket `b`.
#[inline]
fn bucket_start(b: i64) -> f64 {
    f64::from_bits((b as u64) << SHIFT)
}

/// `r` less `a` and `b` (half-open ranges), as non-empty ranges.
fn minus(r: (usize, usize), a: (usize, usize), b: (usize, usize)) -> impl Iterator<Item = (usize, usize)> {
    // Each cut splits a piece in at most two.
    let cut = |pieces: [(usize, usize); 4], c: (usize, usize)| {
        let mut out = [(0, 0); 4];
        let mut n = 0;
        for p in pieces.into_iter().filter(|p| p.0 < p.1) {
            if c.0 >= c.1 {
                out[n] = p;
                n += 1;
                continue;
            }
            for q in [(p.0, p.1.min(c.0)), (p.0.max(c.1), p.1)] {
                if q.0 < q.1 {
                    out[n] = q;
                    n += 1;
                }
            }
        }
        out
    };
    cut(cut([r, (0, 0), (0, 0), (0, 0)], a), b).into_iter().filter(|q| q.0 < q.1)
}

/// The median estimator over a window of one slice of non-negative values
/// (two disjoint half-open index ranges: a neighbourhood less the line's
/// own bins), kept as the window slides.
pub(crate) struct FloorMedian {
    /// Values per bucket, and last those above the counted buckets or below.
    counts: Vec<u32>,
    /// Bucket key of `counts[0]`.
    base: i64,
    /// The walk's bucket, and the window values in buckets below it (and
    /// below the counted buckets).
    at: usize,
    under: usize,
    window: Option<[(usize, usize); 2]>,
    exact: Vec<f64>,
}

impl Default for FloorMedian {
    fn default() -> Self {
        Self { counts: vec![0; BUCKETS + 1], base: 0, at: 0, under: 0, window: None, exact: Vec::new() }
    }
}

impl FloorMedian {
    /// Forgets the window (the next call counts it from scratch).
    pub fn reset(&mut self) {
        self.window = None;
    }

    /// The estimate of the `k`-th smallest (0-based) of `values` over the
    /// two ranges of `window`; `guess` (a neighbouring window's result, or
    /// NaN) centres the counts when they are set anew. `values` must be the
    /// same slice between [`FloorMedian::reset`]s.
    pub fn kth(&mut self, values: &[f64], window: [(usize, usize); 2], k: usize, guess: f64) -> f64 {
        let n = window[0].1 - window[0].0 + window[1].1 - window[1].0;
        assert!(k < n, "rank {k} of {n} values");
        if let Some(old) = self.window {
            for r in old {
                for (a, b) in minus(r, window[0], window[1]) {
                    self.count(&values[a..b], false);
                }
            }
            for r in window {
                for (a, b) in minus(r, old[0], old[1]) {
                    self.count(&values[a..b], true);
                }
            }
            self.window = Some(window);
            if let Some(v) = self.find(k) {
                return v;
            }
        }
        let parts = [&values[window[0].0..window[0].1], &values[window[1].0..window[1].1]];
        // Walked off the counts: they are centred anew on a sample of the window.
        let guess = if self.window.is_some() { f64::NAN } else { guess };
        let v = self.count_anew(parts, k, guess);
        self.window = Some(window);
        v
    }

    /// The estimate for `parts` counted anew, around `guess` if it is a
    /// value, else around the value at the rank's place in a strided sample
    /// (the rank's bucket is then well inside the counts). Only when the
    /// rank falls outside them is the exact order statistic found, and the
    /// count centred on it.
    fn count_anew(&mut self, parts: [&[f64]; 2], k: usize, guess: f64) -> f64 {
        let centre = if guess.is_finite() && guess >= 0.0 { guess } else { self.sample_quantile(parts, k) };
        self.recount(&parts, centre);
        if let Some(v) = self.find(k) {
            return v;
        }
        let exact = kth_smallest(&parts, k, &mut self.exact);
        self.recount(&parts, exact);
        self.find(k).unwrap_or(exact)
    }

    /// The value at rank k's place in a strided sample of `parts`.
    fn sample_quantile(&mut self, parts: [&[f64]; 2], k: usize) -> f64 {
        const SAMPLE: usize = 64;
        let n = parts[0].len() + parts[1].len();
        let at = |i: usize| if i < parts[0].len() { parts[0][i] } else { parts[1][i - parts[0].len()] };
        let s = SAMPLE.min(n);
        self.exact.clear();
        self.exact.extend((0..s).map(|j| at(j * n / s + n / (2 * s))));
        let r = (k * s / n).min(s - 1);
        *self.exact.select_nth_unstable_by(r, |a, b| a.total_cmp(b)).1
    }

    /// Counts the window anew around `centre`, the walk starting at its bucket.
    fn recount(&mut self, parts: &[&[f64]; 2], centre: f64) {
        self.counts.fill(0);
        self.base = bucket_key(centre.max(0.0)) - (OCTAVES << MANTISSA_BITS);
        self.at = (OCTAVES << MANTISSA_BITS) as usize;
        self.under = 0;
        for p in parts {
            self.count(p, true);
        }
    }

    /// Adds (or removes) `values` to the counts. Branch-free: a value's
    /// side of the walk is a coin toss, and one in ten falls outside the
    /// counted octaves (those go to a last bucket that no walk reads).
    #[inline]
    fn count(&mut self, values: &[f64], add: bool) {
        let at = self.at as i64;
        let mut under = 0usize;
        for &v in values {
            debug_assert!(v >= 0.0, "floors are medians of powers");
            let b = bucket_key(v) - self.base;
            under += usize::from(b < at);
            let c = &mut self.counts[(b as u64).min(BUCKETS as u64) as usize];
            if add {
                *c += 1
            } else {
                *c -= 1
            }
        }
        if add {
            self.under += under;
        } else {
            self.under -= under;
        }
    }

    /// The `k`-th smallest's estimate: the bucket holding the rank, walked
    /// to from the last one, and the value at the rank's place in it;
    /// `None` when the rank lies outside the counted buckets.
    fn find(&mut self, k: usize) -> Option<f64> {
        while self.under > k {
            if self.at == 0 {
                return None;
            }
            self.at -= 1;
            self.under -= self.counts[self.at] as usize;
        }
        while self.at < BUCKETS && self.under + self.counts[self.at] as usize <= k {
            self.under += self.counts[self.at] as usize;
            self.at += 1;
        }
        if self.at >= BUCKETS {
            // Leave the walk inside the counts for the next window.
            self.at = BUCKETS - 1;
            self.under -= self.counts[self.at] as usize;
            return None;
        }
        let c = self.counts[self.at] as f64;
        let b = self.base + self.at as i64;
        let (lo, hi) = (bucket_start(b), bucket_start(b + 1));
        let r = (k - self.under) as f64;
        Some(lo + (hi - lo) * (r + 0.5) / c)
    }
}

/// The estimate of the `k`-th smallest of the values of `parts` taken
/// together, counted from scratch (the value a [`FloorMedian`] sweep gives
/// for the same window).
pub(crate) fn kth_estimate(parts: [&[f64]; 2], k: usize, guess: f64, median: &mut FloorMedian) -> f64 {
    let n = parts[0].len() + parts[1].len();
    assert!(k < n, "rank {k} of {n} values");
    median.reset();
    median.count_anew(parts, k, guess)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha12Rng;

    fn exact(parts: &[&[f64]], k: usize) -> f64 {
        let mut v: Vec<f64> = parts.iter().flat_map(|p| p.iter().copied()).collect();
        *v.select_nth_unstable_by(k, |a, b| a.total_cmp(b)).1
    }

    /// An exponential periodogram whose level rises tenfold, with lines.
    fn spectrum(n: usize, seed: u64) -> Vec<f64> {
        let mut rng = ChaCha12Rng::seed_from_u64(seed);
        let mut v: Vec<f64> = (0..n).map(|i| -(1.0 - rng.random::<f64>()).ln() * (1.0 + i as f64 / 4000.0)).collect();
        for j in (0..n).step_by(1234) {
            v[j] = 1e5;
        }
        v
    }

    #[test]
    fn a_sweep_is_within_a_fraction_of_a_bucket_and_equals_a_fresh_count() {
        let v = spectrum(40_000, 5);
        let mut sweep = FloorMedian::default();
        let mut fresh = FloorMedian::default();
        let mut c = 3000;
        let mut worst: f64 = 0.0;
        while c < 30_000 {
            // The shape of a floor's neighbourhood: c/8 either side, less c/64.
            let (half, excl) = (c / 8, c / 64);
            let w = [(c - half, c - excl), (c + excl + 1, c + half + 1)];
            let k = (w[0].1 - w[0].0 + w[1].1 - w[1].0) / 2;
            let want = exact(&[&v[w[0].0..w[0].1], &v[w[1].0..w[1].1]], k);
            // Guesses near, and far off (a re-centred count).
            let guess = if c % 7 == 0 { 1e-9 } else { want * 1.05 };
            let got = sweep.kth(&v, w, k, guess);
            worst = worst.max((got / want - 1.0).abs());
            let scratch = kth_estimate([&v[w[0].0..w[0].1], &v[w[1].0..w[1].1]], k, f64::NAN, &mut fresh);
            assert_eq!(got.to_bits(), scratch.to_bits(), "centre {c}");
            c += 1 + c / 256 + if c % 11 == 0 { 2000 } else { 0 };
        }
        // A bucket is 2⁻⁹ = 0.195 % of its values wide at most (0.113 % seen).
        assert!(worst < 1.95e-3, "worst relative error {worst}");
        assert!(worst > 0.0, "an estimate, not the order statistic");
    }

    #[test]
    fn zeros_and_wide_ranges_are_estimated() {
        let mut m = FloorMedian::default();
        // More than half zeros: the median is 0.
        let mut v = vec![0.0; 3000];
        v.extend((0..2000).map(|i| 1.0 + i as f64));
        assert!(kth_estimate([&v, &[]], 2500, 1.0, &mut m) < 1e-300);
        // Values spread over 60 octaves, a guess far off.
        let w: Vec<f64> = (0..5001).map(|i| 2f64.powf(-30.0 + 60.0 * i as f64 / 5000.0)).collect();
        let got = kth_estimate([&w[..2000], &w[2000..]], 2500, 1e200, &mut m);
        assert!((got / exact(&[&w], 2500) - 1.0).abs() < 1.95e-3, "{got}");
    }
}
