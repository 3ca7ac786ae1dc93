//! The strongest bin of a window of the spectrum in O(1): a sparse table of
//! window maxima over power-of-two lengths, built once per spectrum and only
//! up to the longest window asked for. The family search asks for the
//! strongest bin near every harmonic of thousands of candidate fundamentals
//! half a bin apart, whose windows overlap almost entirely.
//!
//! Ties go to the last of equal maxima (as a forward scan with `>=` gives),
//! so that every caller finds exactly the bin a scan would.

/// Windows up to this length are scanned: a table lookup costs as much.
const SCAN_LEN: usize = 8;

/// Sparse table of argmax over `v[i..i + 2^j]` for j = 1..=levels built.
#[derive(Default)]
pub(crate) struct RangeArgmax {
    /// `levels[j - 1][i]`: the last index of the maximum of `v[i..i + 2^j]`.
    levels: Vec<Vec<u32>>,
    /// Levels valid for the current spectrum.
    built: usize,
}

impl RangeArgmax {
    /// Forgets the previous spectrum (the buffers are kept).
    pub fn clear(&mut self) {
        self.built = 0;
    }

    /// The last index of the maximum of `v[lo..=hi]` (`lo <= hi < v.len()`).
    /// `v` must be the same slice between [`RangeArgmax::clear`]s; its values
    /// must be comparable by `>=` (no NaN).
    pub fn argmax(&mut self, v: &[f64], lo: usize, hi: usize) -> usize {
        let len = hi - lo + 1;
        if len <= SCAN_LEN {
            let mut best = lo;
            for i in lo + 1..=hi {
                if v[i] >= v[best] {
                    best = i;
                }
            }
            return best;
        }
        let level = (usize::BITS - 1 - len.leading_zeros()) as usize;
        self.build(v, level);
        let t = &self.levels[level - 1];
        let (a, b) = (t[lo] as usize, t[hi + 1 - (1 << level)] as usize);
        // b's window ends at hi: on a tie it holds the last maximum.
        if v[b] >= v[a] {
            b
        } else {
            a
        }
    }

    fn build(&mut self, v: &[f64], level: usize) {
        assert!(v.len() <= u32::MAX as usize, "spectrum too long for the window-maximum table");
        while self.built < level {
            let j = self.built + 1;
            if self.levels.len() < j {
                self.levels.push(Vec::new());
            }
            let half = 1usize << (j - 1);
            let n = (v.len() + 1).saturating_sub(1 << j);
            let (done, rest) = self.levels.split_at_mut(j - 1);
            let t = &mut rest[0];
            t.clear();
            if j == 1 {
                t.extend((0..n).map(|i| if v[i + 1] >= v[i] { i as u32 + 1 } else { i as u32 }));
            } else {
                let prev = &done[j - 2];
                t.extend((0..n).map(|i| {
                    let (a, b) = (prev[i], prev[i + half]);
                    if v[b as usize] >= v[a as usize] {
                        b
                    } else {
                        a
                    }
                }));
            }
            self.built = j;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A forward scan keeping the last of equal maxima.
    fn naive(v: &[f64], lo: usize, hi: usize) -> usize {
        let mut best = lo;
        for i in lo..=hi {
            if v[i] >= v[best] {
                best = i;
            }
        }
        best
    }

    #[test]
    fn matches_a_scan_on_every_window() {
        // Values with many ties (a few levels) and distinct ones.
        let ties: Vec<f64> = (0..300u64).map(|i| ((i * 7919 + 13) % 5) as f64).collect();
        let distinct: Vec<f64> = (0..300u64).map(|i| ((i * 2_654_435_761) % 1_000_003) as f64 * 1e-3).collect();
        for v in [&ties, &distinct] {
            let mut t = RangeArgmax::default();
            for lo in 0..v.len() {
                for hi in lo..v.len().min(lo + 140) {
                    assert_eq!(t.argmax(v, lo, hi), naive(v, lo, hi), "window {lo}..={hi}");
                }
            }
        }
    }

    #[test]
    fn a_cleared_table_follows_the_new_spectrum() {
        let a: Vec<f64> = (0..100).map(|i| i as f64).collect();
        let b: Vec<f64> = (0..100).map(|i| -(i as f64)).collect();
        let mut t = RangeArgmax::default();
        assert_eq!(t.argmax(&a, 10, 60), 60);
        t.clear();
        assert_eq!(t.argmax(&b, 10, 60), 10);
    }
}
