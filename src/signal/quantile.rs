//! Order statistics of large spectra and envelopes without sorting them:
//! the k-th smallest of a set of slices, the same value (in `total_cmp`'s
//! order) as `select_nth_unstable_by(k, f64::total_cmp)` on their
//! concatenation gives.
//!
//! The noise floors (medians of neighbourhoods thousands of bins wide), the
//! shock-clipping quantile and the band scores' segment medians ask for one
//! order statistic of many values each. A strided sample brackets the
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

/// As [`kth_smallest`], with a guess of the value (a neighbouring
/// neighbourhood's): a bracket of a few standard deviations of a median
/// around it is tried first, without sampling.
pub(crate) fn kth_smallest_near(parts: &[&[f64]], k: usize, guess: f64, scratch: &mut Vec<f64>) -> f64 {
    let n: usize = parts.iter().map(|p| p.len()).sum();
    assert!(k < n, "rank {k} of {n} values");
    if n >= DIRECT && guess.is_finite() && guess > 0.0 {
        // A median of n exponential values scatters by 1.44/√n of itself.
        let d = 6.0 / (n as f64).sqrt();
        if let Some(v) = select_in(parts, n, k, key(guess * (1.0 - d)), key(guess * (1.0 + d)), scratch) {
            return v;
        }
    }
    kth_smallest(parts, k, scratch)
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

/// The k-th smallest of a window of one slice that moves forward in steps
/// much shorter than itself (the noise floors of consecutive cells): the
/// values below a bracket are counted and those inside it kept in order,
/// and only the values that enter or leave the window are looked at (those
/// entering are sorted among themselves and merged in), until the rank
/// leaves the bracket and it is set anew. The k-th is then read off.
#[derive(Default)]
pub(crate) struct Sliding {
    lo: i64,
    hi: i64,
    below: usize,
    /// (key, index) of the window's values inside the bracket, by key.
    kept: Vec<(i64, usize)>,
    /// Those entering at this step, then the merge's output.
    entering: Vec<(i64, usize)>,
    merged: Vec<(i64, usize)>,
    /// The window: two disjoint half-open index ranges.
    window: Option<[(usize, usize); 2]>,
}

/// The value of a [`key`].
#[inline]
fn from_key(c: i64) -> f64 {
    f64::from_bits((c ^ ((((c >> 63) as u64) >> 1) as i64)) as u64)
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

impl Sliding {
    /// Forgets the window (the next call sets it from scratch).
    pub fn reset(&mut self) {
        self.window = None;
    }

    /// The `k`-th smallest of `values` over the two ranges of `window`, in
    /// `total_cmp`'s order; `guess` (finite, > 0) centres a new bracket.
    /// `values` must be the same slice between [`Sliding::reset`]s.
    pub fn kth(&mut self, values: &[f64], window: [(usize, usize); 2], k: usize, guess: f64, scratch: &mut Vec<f64>) -> f64 {
        let n = window[0].1 - window[0].0 + window[1].1 - window[1].0;
        assert!(k < n, "rank {k} of {n} values");
        if let Some(old) = self.window {
            let inside = |i: usize| (window[0].0 <= i && i < window[0].1) || (window[1].0 <= i && i < window[1].1);
            self.kept.retain(|&(_, i)| inside(i));
            for r in old {
                for (a, b) in minus(r, window[0], window[1]) {
                    self.below -= values[a..b].iter().filter(|&&v| key(v) < self.lo).count();
                }
            }
            self.entering.clear();
            for r in window {
                for (a, b) in minus(r, old[0], old[1]) {
                    self.add(values, a, b);
                }
            }
            self.merge();
            self.window = Some(window);
            if let Some(v) = self.pick(k) {
                return v;
            }
        }
        // A new bracket around the guess; if it misses, around the value.
        let parts = [&values[window[0].0..window[0].1], &values[window[1].0..window[1].1]];
        for attempt in 0..2 {
            let centre = if attempt == 0 && guess.is_finite() && guess > 0.0 { guess } else { kth_smallest(&parts, k, scratch) };
            // A median of n exponential values scatters by 1.44/√n of itself.
            let d = (8.0 / (n as f64).sqrt()).min(0.5);
            self.lo = key(centre * (1.0 - d));
            self.hi = key(centre * (1.0 + d));
            self.below = 0;
            self.kept.clear();
            self.entering.clear();
            for r in window {
                self.add(values, r.0, r.1);
            }
            self.merge();
            self.window = Some(window);
            if let Some(v) = self.pick(k) {
                return v;
            }
        }
        // A value of zero (an empty stretch of spectrum) brackets nothing.
        self.window = None;
        kth_smallest(&parts, k, scratch)
    }

    fn add(&mut self, values: &[f64], a: usize, b: usize) {
        for (i, &v) in values[a..b].iter().enumerate() {
            let c = key(v);
            if c < self.lo {
                self.below += 1;
            } else if c <= self.hi {
                self.entering.push((c, a + i));
            }
        }
    }

    /// The entering values sorted into the kept ones.
    fn merge(&mut self) {
        if self.entering.is_empty() {
            return;
        }
        self.entering.sort_unstable_by_key(|p| p.0);
        if self.kept.is_empty() {
            std::mem::swap(&mut self.kept, &mut self.entering);
            return;
        }
        self.merged.clear();
        let (mut i, mut j) = (0, 0);
        let (a, b) = (&self.kept, &self.entering);
        while i < a.len() && j < b.len() {
            if b[j].0 < a[i].0 {
                self.merged.push(b[j]);
                j += 1;
            } else {
                self.merged.push(a[i]);
                i += 1;
            }
        }
        self.merged.extend_from_slice(&a[i..]);
        self.merged.extend_from_slice(&b[j..]);
        std::mem::swap(&mut self.kept, &mut self.merged);
    }

    fn pick(&self, k: usize) -> Option<f64> {
        if k < self.below || k >= self.below + self.kept.len() {
            return None;
        }
        Some(from_key(self.kept[k - self.below].0))
    }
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
            // Guesses right, near, and far off.
            for g in [want, want * 1.01, want * 3.0, 1e-9] {
                assert_eq!(kth_smallest_near(&[a, b], k, g, &mut scratch).to_bits(), want.to_bits(), "n {n} k {k} guess {g}");
            }
            }
        }
    }

    #[test]
    fn a_sliding_window_equals_the_plain_selection() {
        let mut rng = ChaCha12Rng::seed_from_u64(5);
        let n = 40_000;
        let mut v: Vec<f64> = (0..n).map(|i| -(1.0 - rng.random::<f64>()).ln() * (1.0 + i as f64 / 4000.0)).collect();
        for j in (0..n).step_by(1234) {
            v[j] = 1e5;
        }
        let mut s = Sliding::default();
        let mut scratch = Vec::new();
        let mut c = 3000;
        while c < 30_000 {
            // The shape of a floor's neighbourhood: c/8 either side, less c/64.
            let (half, excl) = (c / 8, c / 64);
            let w = [(c - half, c - excl), (c + excl + 1, c + half + 1)];
            let k = (w[0].1 - w[0].0 + w[1].1 - w[1].0) / 2;
            let want = plain(&[&v[w[0].0..w[0].1], &v[w[1].0..w[1].1]], k);
            let guess = if c % 7 == 0 { 1e-3 } else { want * 1.05 };
            assert_eq!(s.kth(&v, w, k, guess, &mut scratch).to_bits(), want.to_bits(), "centre {c}");
            c += 1 + c / 256 + if c % 11 == 0 { 2000 } else { 0 };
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
