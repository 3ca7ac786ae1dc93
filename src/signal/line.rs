//! One line of a squared envelope spectrum (SES): the noise floor around
//! it, its frequency to a small fraction of a bin, and its significance.
//!
//! **Location.** The strongest bin of the search window (±15 % around the
//! kinematic value by default, after normalising by the local noise floor)
//! is refined by Candan's three-bin interpolator (IEEE SPL 2011, with the
//! tan/atan bias correction), exact for a pure tone under the rectangular
//! window; the phase tracker ([`super::tracker`]) refines it further.
//!
//! **Significance.** The noise floor is the median of the neighbouring bins
//! over ln 2 (the mean of an exponential periodogram bin, robust to lines;
//! the median estimated to within 0.2 % by `floor_median`).
//! A line's energy is the SES power summed over ±n bins around its peak,
//! over the floor; with n the best of 1, 2, 4, 8, 16 (a slipping train's
//! harmonics broaden as h²). Noise alone sums to a Gamma(2n+1) variable, so
//! a line searched over W positions is significant if its energy exceeds
//! the level noise exceeds with probability α (default 10⁻³) over the W
//! positions and the widths tried. Its *excess* is the dB above that level.

use rustfft::num_complex::Complex;

use super::floor_median::{kth_estimate, FloorMedian};
use super::rangemax::{argmax, SlidingArgmax};

/// The squared envelope and its spectrum, as the locator reads them.
pub(crate) struct SesView<'a> {
    /// SES bins E[j], j = 0..=M/2, of the M-sample squared envelope.
    pub complex: &'a [Complex<f64>],
    /// |E[j]|².
    pub power: &'a [f64],
    /// The squared envelope, mean removed (M samples over the whole record).
    pub envelope: &'a [f64],
    /// Bin spacing fs/N, Hz.
    pub df: f64,
    /// Sampling rate of `envelope`.
    pub fs_env: f64,
    /// |E|·amp_scale is the amplitude of a line in the squared envelope.
    pub amp_scale: f64,
    /// Last bin with envelope content (the band's width).
    pub max_bin: usize,
}

/// One measured spectral line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Line {
    pub bin: usize,
    pub freq_hz: f64,
    pub amplitude: f64,
    /// Peak power over the local noise floor, dB.
    pub snr_db: f64,
    /// dB above the significance level (negative: not significant).
    pub excess_db: f64,
    /// Predicted variance of `freq_hz` when phase-tracked.
    pub var_hz2: f64,
    pub tracked: bool,
    /// Line power over ±8 bins over the floor (linear): the SNR the tracker sees.
    pub snr_total: f64,
    /// Phase diffusion measured by the tracker, rad²/s (NaN: unknown).
    pub diffusion: f64,
    /// Half-width (bins) over which the line's energy stood out best.
    pub width_bins: usize,
}

impl Line {
    pub fn significant(&self) -> bool {
        self.excess_db > 0.0
    }
}

/// Reusable buffers of the locator.
#[derive(Default)]
pub(crate) struct LocatorScratch {
    /// Noise floors of the current signal at the default exclusion, by grid
    /// bin (NaN: not yet computed) — the search asks for them thousands of
    /// times per family, so a plain index beats hashing.
    default_floors: Vec<f64>,
    /// Noise floors at a wider exclusion, by (grid bin, exclusion).
    floors: std::collections::HashMap<(usize, usize), f64>,
    /// (bins summed, positions searched) → threshold, linear.
    thresholds: std::collections::HashMap<(usize, usize), f64>,
    pub(super) sums: Vec<Complex<f64>>,
    pub(super) windows: Vec<Complex<f64>>,
    /// Window maxima along one comb term's candidates.
    pub(super) sliding_max: SlidingArgmax,
    /// The family searches' comb terms (a buffer reused from search to search).
    pub(super) comb_terms: Vec<f64>,
    /// dB over the floor of the current signal's bins, by bin (NaN: not yet
    /// computed): neighbouring candidates of a comb share their bins.
    bin_db: Vec<f64>,
    /// The floors' median estimator (and the sweep of [`SesView::prefill_floors`]).
    median: FloorMedian,
    /// Plans of the order-tracked spectra.
    pub(super) order: super::order::OrderScratch,
}

impl LocatorScratch {
    /// Forgets the previous signal's floors.
    pub fn reset(&mut self) {
        self.default_floors.clear();
        self.floors.clear();
        self.sliding_max.reset();
        self.bin_db.clear();
    }
}

/// Grid cells per half-width of a floor's neighbourhood.
const FLOOR_CELLS: usize = 32;

/// Widths (±n bins) tried for a line's energy.
const ENERGY_WIDTHS: [usize; 5] = [1, 2, 4, 8, 16];

/// Q(m, x) = P(Gamma(m, 1) > x) for integer m: e^(−x) Σ_{i<m} x^i / i!.
/// Beyond x = 700 (a sum of some 600 bins or more: long records' combs)
/// e^(−x) underflows and the sum overflows, so there the terms are summed
/// relative to the largest, in logarithms.
fn gamma_tail(m: usize, x: f64) -> f64 {
    if x < 700.0 {
        let mut term = 1.0;
        let mut sum = 1.0;
        for i in 1..m {
            term *= x / i as f64;
            sum += term;
        }
        return (-x).exp() * sum;
    }
    // ln of term i: −x + i·ln x − ln i!, largest at i = min(m − 1, ⌊x⌋).
    let peak = (m - 1).min(x as usize);
    let ln_peak = -x + peak as f64 * x.ln() - libm::lgamma(peak as f64 + 1.0);
    let mut sum = 1.0;
    let mut ratio = 1.0;
    for i in (1..=peak).rev() {
        // term i−1 / term i = i / x
        ratio *= i as f64 / x;
        sum += ratio;
        if ratio < 1e-18 * sum {
            break;
        }
    }
    ratio = 1.0;
    for i in peak + 1..m {
        ratio *= x / i as f64;
        sum += ratio;
        if ratio < 1e-18 * sum {
            break;
        }
    }
    ln_peak.exp() * sum
}

/// The energy (in floor units) that the sum of `bins` noise bins exceeds
/// with probability `p`.
pub(crate) fn gamma_threshold(bins: usize, p: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, bins as f64 + 10.0);
    while gamma_tail(bins, hi) > p {
        hi *= 2.0;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if gamma_tail(bins, mid) > p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

impl<'a> SesView<'a> {
    /// Mean noise power near bin `k`: median of the neighbours / ln 2.
    /// Bins on each side of `k` that the floor leaves out (the line's own).
    fn exclusion(k: usize) -> usize {
        ((k / 8).max(24) / 8).max(3)
    }

    /// The floors' grid near bin `k`: cells of 1/`FLOOR_CELLS` of the
    /// neighbourhood's half-width.
    fn grid_step(k: usize) -> usize {
        ((k / 8).max(24) / FLOOR_CELLS).max(1)
    }

    pub(super) fn floor(&self, k: usize, scratch: &mut LocatorScratch) -> f64 {
        self.floor_excluding(k, 0, scratch)
    }

    /// As [`SesView::floor`], leaving out at least ±`excl` bins (a broad
    /// line's own), from a neighbourhood at least three times as wide.
    pub(super) fn floor_excluding(&self, k: usize, excl: usize, scratch: &mut LocatorScratch) -> f64 {
        // The floor varies slowly: medians are taken on a grid a 64th of
        // the neighbourhood wide and cached for the signal, since the search
        // asks for the floor near the same bins many times.
        let step = Self::grid_step(k);
        let centre = (k / step) * step + step / 2;
        let default = excl <= Self::exclusion(centre);
        let excl = Self::exclusion(centre).max(excl);
        if default {
            if let Some(&f) = scratch.default_floors.get(centre).filter(|f| !f.is_nan()) {
                return f;
            }
        } else if let Some(&f) = scratch.floors.get(&(centre, excl)) {
            return f;
        }
        let [l, r] = self.neighbourhood(centre, excl);
        let (left, right) = (&self.power[l.0..l.1], &self.power[r.0..r.1]);
        let hi_lim = self.max_bin.min(self.power.len() - 1);
        let m = if left.len() + right.len() < 8 {
            // Too close to the edges for a neighbourhood: use the whole usable spectrum.
            let all = &self.power[1..=hi_lim.max(1)];
            kth_estimate([all, &[]], all.len() / 2, f64::NAN, &mut scratch.median)
        } else {
            // A neighbouring cell's median (or this cell's at the default
            // exclusion) centres the count.
            let near = [centre, centre.saturating_sub(step), centre + step]
                .iter()
                .find_map(|&c| scratch.default_floors.get(c).copied().filter(|f| !f.is_nan()))
                .map_or(f64::NAN, |f| f * std::f64::consts::LN_2);
            kth_estimate([left, right], (left.len() + right.len()) / 2, near, &mut scratch.median)
        };
        let f = (m / std::f64::consts::LN_2).max(f64::MIN_POSITIVE);
        if default {
            if scratch.default_floors.len() <= centre {
                scratch.default_floors.resize(centre + 1, f64::NAN);
            }
            scratch.default_floors[centre] = f;
        } else {
            scratch.floors.insert((centre, excl), f);
        }
        f
    }

    /// 10·log10 of bin `k`'s power over its floor, at least 0 dB.
    pub(super) fn db_over_floor(&self, k: usize, scratch: &mut LocatorScratch) -> f64 {
        if let Some(&d) = scratch.bin_db.get(k).filter(|d| !d.is_nan()) {
            return d;
        }
        let d = 10.0 * (self.power[k] / self.floor(k, scratch)).max(1.0).log10();
        if scratch.bin_db.len() <= k {
            scratch.bin_db.resize(k + 1, f64::NAN);
        }
        scratch.bin_db[k] = d;
        d
    }

    /// The bins whose median is the floor at grid centre `centre` leaving
    /// out ±`excl`: two half-open ranges, either side of the line.
    fn neighbourhood(&self, centre: usize, excl: usize) -> [(usize, usize); 2] {
        let half = (centre / 8).max(24).max(3 * excl);
        let hi_lim = self.max_bin.min(self.power.len() - 1);
        let lo = centre.saturating_sub(half).max(1);
        let left = if centre > excl { (lo, (centre - excl).max(lo)) } else { (lo, lo) };
        let right = if centre + excl < hi_lim { (centre + excl + 1, (centre + half).min(hi_lim) + 1) } else { (hi_lim, hi_lim) };
        [left, right]
    }

    /// Computes the default floors of every grid cell of bins `k_lo..=k_hi`
    /// not yet known, in one sweep: consecutive cells' neighbourhoods are
    /// almost the same bins, so their medians are updated, not recomputed
    /// (the values are those [`SesView::floor`] gives).
    pub(super) fn prefill_floors(&self, k_lo: usize, k_hi: usize, scratch: &mut LocatorScratch) {
        let k_hi = k_hi.min(self.max_bin.saturating_sub(2)).min(self.power.len().saturating_sub(3));
        scratch.median.reset();
        let mut k = k_lo.max(1);
        let mut guess = f64::NAN;
        while k <= k_hi {
            let step = Self::grid_step(k);
            let centre = (k / step) * step + step / 2;
            k = (k / step + 1) * step;
            if scratch.default_floors.get(centre).is_some_and(|f| !f.is_nan()) {
                continue;
            }
            let w = self.neighbourhood(centre, Self::exclusion(centre));
            let n = w[0].1 - w[0].0 + w[1].1 - w[1].0;
            if n < 8 {
                continue;
            }
            let m = scratch.median.kth(self.power, w, n / 2, guess);
            guess = m;
            let f = (m / std::f64::consts::LN_2).max(f64::MIN_POSITIVE);
            if scratch.default_floors.len() <= centre {
                scratch.default_floors.resize(centre + 1, f64::NAN);
            }
            scratch.default_floors[centre] = f;
        }
    }

    /// Sub-bin offset of a peak at bin k (Candan 2011, bias-corrected).
    pub(super) fn candan(&self, k: usize) -> f64 {
        if k == 0 || k + 1 >= self.complex.len() {
            return 0.0;
        }
        let (a, b, c) = (self.complex[k - 1], self.complex[k], self.complex[k + 1]);
        let den = b * 2.0 - a - c;
        if den.norm_sqr() == 0.0 {
            return 0.0;
        }
        let r = ((a - c) / den).re;
        let m = self.envelope.len() as f64;
        let pi_m = std::f64::consts::PI / m;
        ((pi_m.tan() * r).atan() / pi_m).clamp(-0.5, 0.5)
    }

    /// SES power over ±`n` bins around `k`, in units of `floor`.
    fn energy(&self, k: usize, n: usize, floor: f64) -> f64 {
        let hi_lim = self.max_bin.min(self.power.len() - 1);
        self.power[k.saturating_sub(n).max(1)..=(k + n).min(hi_lim)].iter().sum::<f64>() / floor
    }

    /// Measures the line at bin `k`, found by searching `searched` positions.
    pub(super) fn measure(&self, k: usize, searched: usize, alpha: f64, scratch: &mut LocatorScratch) -> Line {
        let floor = self.floor(k, scratch);
        let snr = self.power[k] / floor;
        let snr_db = 10.0 * snr.max(1e-30).log10();
        // Wider sums for broader lines (a slipping or wandering train's
        // harmonics), each against a floor that leaves the line out.
        let room = self.max_bin.min(self.power.len() - 1);
        let widths: Vec<usize> = ENERGY_WIDTHS.iter().copied().filter(|&n| n <= Self::exclusion(k) || (k > 4 * n && k + 4 * n < room)).collect();
        let mut excess_db = f64::NEG_INFINITY;
        let mut width_bins = 1;
        for &n in &widths {
            let key = (2 * n + 1, searched * widths.len());
            let thr = *scratch.thresholds.entry(key).or_insert_with(|| gamma_threshold(key.0, alpha / key.1 as f64));
            let floor_n = if n <= Self::exclusion(k) { floor } else { self.floor_excluding(k, n + 2, scratch) };
            let e = 10.0 * (self.energy(k, n, floor_n) / thr).max(1e-30).log10();
            if e > excess_db {
                excess_db = e;
                width_bins = n;
            }
        }
        let d = self.candan(k);
        let x = std::f64::consts::PI * d;
        // The rectangular window loses sinc(δ) of a tone between bins.
        let gain = if x.abs() < 1e-9 { 1.0 } else { x / x.sin() };
        Line {
            bin: k,
            freq_hz: (k as f64 + d) * self.df,
            amplitude: self.complex[k].norm() * self.amp_scale * gain,
            snr_db,
            excess_db,
            var_hz2: 0.0,
            tracked: false,
            snr_total: (self.energy(k, 8, floor) - 17.0).max(0.0),
            diffusion: f64::NAN,
            width_bins,
        }
    }

    /// The `count` strongest local maxima (over the local floor) in [lo, hi],
    /// best first.
    pub(super) fn candidates_in(&self, lo: usize, hi: usize, count: usize, scratch: &mut LocatorScratch) -> Vec<usize> {
        let lo = lo.max(2);
        let hi = hi.min(self.max_bin.saturating_sub(2)).min(self.power.len().saturating_sub(3));
        if lo > hi {
            return Vec::new();
        }
        // The floor slopes across wide windows: interpolate it from three points.
        let mid = (lo + hi) / 2;
        let (f0, f1, f2) = (self.floor(lo, scratch), self.floor(mid, scratch), self.floor(hi, scratch));
        let floor_at = |j: usize| {
            if j <= mid {
                let t = if mid > lo { (j - lo) as f64 / (mid - lo) as f64 } else { 0.0 };
                f0 + t * (f1 - f0)
            } else {
                let t = (j - mid) as f64 / (hi - mid).max(1) as f64;
                f1 + t * (f2 - f1)
            }
        };
        let p = self.power;
        let mut maxima: Vec<(usize, f64)> =
            (lo..=hi).filter(|&j| p[j] > p[j - 1] && p[j] >= p[j + 1]).map(|j| (j, p[j] / floor_at(j))).collect();
        if maxima.is_empty() {
            // A monotonic window: its larger end.
            let j = if p[lo] / floor_at(lo) >= p[hi] / floor_at(hi) { lo } else { hi };
            return vec![j];
        }
        maxima.sort_by(|a, b| b.1.total_cmp(&a.1));
        maxima.truncate(count);
        maxima.into_iter().map(|m| m.0).collect()
    }

    /// The bins within ±r of `centre` that a line may be at (`None`: none).
    fn near(&self, centre: f64, r: usize) -> Option<(usize, usize)> {
        self.window_at(super::rounding::round(centre / self.df), r)
    }

    /// The bins within ±r of bin `c` (rounded) that a line may be at.
    fn window_at(&self, c: f64, r: usize) -> Option<(usize, usize)> {
        if !(c.is_finite() && c >= 0.0) {
            return None;
        }
        let c = c as usize;
        let lo = c.saturating_sub(r).max(2);
        let hi = (c + r).min(self.max_bin.saturating_sub(2)).min(self.power.len().saturating_sub(3));
        (lo <= hi).then_some((lo, hi))
    }

    /// Strongest bin within ±r of `centre` (small windows: raw power); the
    /// last of equal maxima. Powers are finite and ≥ 0 (a non-finite signal
    /// is refused before), so `>=` orders them as `total_cmp` would.
    pub(super) fn best_near(&self, centre: f64, r: usize) -> Option<usize> {
        self.near(centre, r).map(|(lo, hi)| argmax(self.power, lo, hi))
    }

    /// As [`SesView::best_near`] at bin `c` (`centre / df` rounded), for
    /// windows that slide forward along a comb term's candidates
    /// (`scratch.sliding_max` reset at the term's start).
    pub(super) fn best_near_sliding(&self, c: f64, r: usize, scratch: &mut LocatorScratch) -> Option<usize> {
        self.window_at(c, r).map(|(lo, hi)| scratch.sliding_max.argmax(self.power, lo, hi))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gamma_threshold_matches_known_tails() {
        // One bin: exponential tail, x = ln(1/p).
        assert!((gamma_threshold(1, 1e-3) - 1000f64.ln()).abs() < 1e-9);
        // Three bins: Q(3, x) = e^−x (1 + x + x²/2).
        let x = gamma_threshold(3, 1e-4);
        assert!(((-x).exp() * (1.0 + x + x * x / 2.0) - 1e-4).abs() < 1e-12);
        assert!(gamma_threshold(33, 1e-3) > gamma_threshold(3, 1e-3));
    }

    /// Sums of many bins (a long record's comb): 2·Gamma(m, 1) is χ² with
    /// 2m degrees of freedom, whose quantiles Wilson and Hilferty's cube
    /// gives to a few parts in 10⁴ there.
    #[test]
    fn gamma_threshold_holds_for_sums_of_thousands_of_bins() {
        let wilson_hilferty = |m: usize, z: f64| {
            let k = 2.0 * m as f64;
            0.5 * k * (1.0 - 2.0 / (9.0 * k) + z * (2.0 / (9.0 * k)).sqrt()).powi(3)
        };
        let mut last = 0.0;
        for m in [500usize, 600, 700, 800, 1000, 2000, 5000, 20_000] {
            for (p, z) in [(1e-3, 3.090_232_306_167_813), (1e-5, 4.264_890_793_922_825)] {
                let x = gamma_threshold(m, p);
                let want = wilson_hilferty(m, z);
                assert!((x / want - 1.0).abs() < 1e-3, "m {m}, p {p}: {x} against {want}");
                assert!((gamma_tail(m, x) / p - 1.0).abs() < 1e-6, "m {m}, p {p}: tail {}", gamma_tail(m, x));
            }
            let x = gamma_threshold(m, 1e-5);
            assert!(x > last, "the threshold grows with the bins summed");
            last = x;
        }
    }
}
