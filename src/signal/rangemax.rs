//! The strongest bin of a window of the spectrum: a scan for a window asked
//! for once, and a sliding window maximum for the family search, which asks
//! for the strongest bin near one harmonic of thousands of candidate
//! fundamentals half a bin apart — windows that move forward by a bin or so
//! and overlap almost entirely, so each bin is pushed and popped once
//! (a monotone queue of indices whose values decrease from front to back).
//!
//! Ties go to the last of equal maxima (as a forward scan with `>=` gives),
//! so that every caller finds exactly the bin a scan would. Values must be
//! comparable by `>=` (no NaN).

/// The last index of the maximum of `v[lo..=hi]` (`lo <= hi < v.len()`).
pub(crate) fn argmax(v: &[f64], lo: usize, hi: usize) -> usize {
    let mut best = lo;
    for i in lo + 1..=hi {
        if v[i] >= v[best] {
            best = i;
        }
    }
    best
}

/// Window maxima of one slice for windows whose ends mostly move forward.
#[derive(Default)]
pub(crate) struct SlidingArgmax {
    /// (value, index) of the window's candidates, values strictly
    /// decreasing from `head` on (the value kept beside its index spares the
    /// comparisons a dependent load).
    queue: Vec<(f64, usize)>,
    head: usize,
    /// The current window's first index and one past its last.
    lo: usize,
    end: usize,
}

impl SlidingArgmax {
    /// Forgets the window (the next call starts from scratch).
    pub fn reset(&mut self) {
        self.queue.clear();
        self.head = 0;
        self.lo = 0;
        self.end = 0;
    }

    /// The last index of the maximum of `v[lo..=hi]` (`lo <= hi < v.len()`).
    /// `v` must be the same slice between [`SlidingArgmax::reset`]s. A window
    /// that starts before the previous one or ends before its end is
    /// rebuilt from its own bins.
    pub fn argmax(&mut self, v: &[f64], lo: usize, hi: usize) -> usize {
        if lo < self.lo || hi + 1 < self.end || lo >= self.end {
            self.queue.clear();
            self.head = 0;
            self.end = lo;
        }
        for (j, &x) in v[self.end..=hi].iter().enumerate() {
            // `<=`: of equal values the later one stays (the last maximum).
            while self.queue.len() > self.head && self.queue[self.queue.len() - 1].0 <= x {
                self.queue.pop();
            }
            self.queue.push((x, self.end + j));
        }
        self.end = hi + 1;
        while self.queue[self.head].1 < lo {
            self.head += 1;
        }
        self.lo = lo;
        // The consumed front is dropped now and then so the queue stays short.
        if self.head > 4096 && self.head * 2 > self.queue.len() {
            self.queue.drain(..self.head);
            self.head = 0;
        }
        self.queue[self.head].1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn values() -> [Vec<f64>; 2] {
        // Values with many ties (a few levels) and distinct ones.
        let ties: Vec<f64> = (0..3000u64).map(|i| ((i * 7919 + 13) % 5) as f64).collect();
        let distinct: Vec<f64> = (0..3000u64).map(|i| ((i * 2_654_435_761) % 1_000_003) as f64 * 1e-3).collect();
        [ties, distinct]
    }

    #[test]
    fn the_scan_keeps_the_last_maximum() {
        let v = [1.0, 3.0, 2.0, 3.0, 0.0];
        assert_eq!(argmax(&v, 0, 4), 3);
        assert_eq!(argmax(&v, 0, 2), 1);
        assert_eq!(argmax(&v, 4, 4), 4);
    }

    /// Windows as the comb search moves them: the centre forward by half a
    /// bin or more a step, the radius growing with it (so that the start
    /// now and then steps back by one), with jumps and restarts.
    #[test]
    fn sliding_windows_match_a_scan() {
        for v in values() {
            let mut s = SlidingArgmax::default();
            for (h, jump) in [(1.0f64, false), (2.0, false), (3.0, true), (0.5, true)] {
                s.reset();
                let mut x = 40.0f64;
                let mut step = 0;
                while x < 2900.0 {
                    let c = (h * x).round() as usize;
                    let r = 1 + (0.01 * h * x).ceil() as usize;
                    let (lo, hi) = (c.saturating_sub(r).max(2), (c + r).min(v.len() - 3));
                    if lo <= hi {
                        assert_eq!(s.argmax(&v, lo, hi), argmax(&v, lo, hi), "h {h} window {lo}..={hi}");
                    }
                    x += 0.5;
                    step += 1;
                    if jump && step % 97 == 0 {
                        x += 60.0;
                    }
                }
            }
            // Arbitrary windows, forward and back.
            let mut s = SlidingArgmax::default();
            for i in 0..2000usize {
                let lo = (i * 37) % 2800;
                let hi = lo + (i * 13) % 150;
                assert_eq!(s.argmax(&v, lo, hi), argmax(&v, lo, hi), "window {lo}..={hi}");
            }
        }
    }
}
