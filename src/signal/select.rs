//! The demodulation band, chosen for the fault lines it shows.
//!
//! The fast kurtogram picks the most impulsive band. That is the band of a
//! fault only when the fault's impulses are what is most impulsive: a few
//! random shocks outweigh a dense train at low SNR, and a band of pure
//! noise can reach a higher sample kurtosis than the resonance of a train
//! whose impulses overlap. When the fault frequencies are known, the band is
//! better judged by what it is for — its squared envelope spectrum — in the
//! manner of the IESFOgram (Mauricio et al., MSSP 2020) and of Smith, Borghesani
//! et al.'s envelope-spectrum indicators (MSSP 2016): every band of the same
//! 1/3-binary tree is demodulated, and scored by how far the first harmonics
//! of the best candidate fundamental of each fault family stand above the
//! spectrum's noise floor (less what noise alone gives on average). The band
//! with the highest score of any family is chosen.
//!
//! Each band's complex envelope is computed with enough zero padding that
//! its squared envelope spectrum is free of aliasing up to the harmonics
//! scored. The same shock clipping as the final analysis applies
//! ([`clip_shocks`]). The score's choice of band is one more place for noise
//! to look like a fault; the diagnosis threshold is calibrated with it.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use realfft::{RealFftPlanner, RealToComplex};
use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};

use super::kurtogram::{fast_len, KurtogramPlan};
use super::diagnosis::Fault;
use super::quantile::kth_smallest;
use super::search::Window;

/// Mean of dB⁺ = 10·log10(max(1, x)) for the largest of three unit
/// exponential bins: what noise alone gives a harmonic of the comb.
const NOISE_DB_PER_HARMONIC: f64 = 2.28;

/// A squared-envelope sample above this many times the typical impact's
/// level is clipped to it (an impact more than three times the amplitude of
/// the typical one is an isolated shock, not the fault's periodic train).
pub const SHOCK_RATIO: f64 = 9.0;

/// One family to look for.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Target {
    pub fault: Fault,
    /// The fundamental's window (for balls, BSF's).
    pub window: Window,
}

impl Target {
    /// Harmonics of the fundamental scored: 2 (balls: BSF to 4 × BSF, i.e.
    /// the strike rate 2 × BSF and its second harmonic).
    fn harmonics(&self) -> usize {
        if self.fault == Fault::Ball {
            4
        } else {
            2
        }
    }
}

/// The chosen band.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Pick {
    pub level_index: usize,
    pub level: f64,
    /// One-sided spectrum bins [lo, hi).
    pub bins: (usize, usize),
}

/// FFT planners shared by the threads of an analyzer (plans for the band
/// lengths a signal's fault frequencies ask for are made on first use).
pub(crate) struct Planners {
    complex: FftPlanner<f64>,
    real: RealFftPlanner<f64>,
}

impl Default for Planners {
    fn default() -> Self {
        Planners { complex: FftPlanner::new(), real: RealFftPlanner::new() }
    }
}

type Plans = (Arc<dyn Fft<f64>>, Arc<dyn RealToComplex<f64>>);

/// Per-thread buffers and plans.
#[derive(Default)]
pub(crate) struct SelectScratch {
    plans: HashMap<usize, Plans>,
    buffer: Vec<Complex<f64>>,
    fft_scratch: Vec<Complex<f64>>,
    env: Vec<f64>,
    ses: Vec<Complex<f64>>,
    ses_scratch: Vec<Complex<f64>>,
    power: Vec<f64>,
    floor: Vec<f64>,
    sort: Vec<f64>,
    products: Vec<f64>,
    ratios: Vec<f64>,
}

impl SelectScratch {
    fn plans(&mut self, len: usize, shared: &Mutex<Planners>) -> Plans {
        self.plans
            .entry(len)
            .or_insert_with(|| {
                let mut p = shared.lock().unwrap_or_else(|e| e.into_inner());
                (p.complex.plan_fft_inverse(len), p.real.plan_fft_forward(len))
            })
            .clone()
    }
}

/// Clips the isolated shocks of a squared envelope `env` (M samples over a
/// record that should hold about `impacts` fault impacts): the typical
/// impact's level is taken as the quantile that half the impacts' peak
/// samples exceed, and samples above [`SHOCK_RATIO`] times it are set to
/// that ceiling. Noise alone never reaches it (for M = 25 000 and 100
/// impacts the ceiling is 56 times the mean). Returns the number clipped.
pub(crate) fn clip_shocks(env: &mut [f64], impacts: f64, sort: &mut Vec<f64>) -> usize {
    let m = env.len();
    if m < 16 {
        return 0;
    }
    let above = (0.5 * impacts).clamp(2.0, m as f64 / 4.0);
    let index = m - 1 - (above as usize).min(m - 1);
    let ceiling = SHOCK_RATIO * kth_smallest(&[&*env], index, sort);
    if !(ceiling > 0.0) {
        return 0;
    }
    let mut clipped = 0;
    for e in env.iter_mut() {
        if *e > ceiling {
            *e = ceiling;
            clipped += 1;
        }
    }
    clipped
}

/// Piecewise-linear noise floor of `power[..n]` from medians of segments
/// (the mean of an exponential bin is its median over ln 2).
fn segment_floor(power: &[f64], floor: &mut Vec<f64>, sort: &mut Vec<f64>) {
    let n = power.len();
    floor.clear();
    floor.resize(n, 0.0);
    if n < 8 {
        floor.fill(power.iter().sum::<f64>() / n.max(1) as f64 + f64::MIN_POSITIVE);
        return;
    }
    let seg = (n / 8).max(16).min(n);
    let mut centres = Vec::new();
    let mut start = 1;
    while start < n {
        let end = (start + seg).min(n);
        let m = kth_smallest(&[&power[start..end]], (end - start) / 2, sort);
        centres.push(((start + end) as f64 / 2.0, (m / std::f64::consts::LN_2).max(f64::MIN_POSITIVE)));
        start = end;
    }
    // Centres before bin j (as a binary search would count them).
    let mut i = 0;
    for (j, f) in floor.iter_mut().enumerate() {
        let x = j as f64;
        while i < centres.len() && centres[i].0 < x {
            i += 1;
        }
        *f = match i {
            0 => centres[0].1,
            i if i >= centres.len() => centres[centres.len() - 1].1,
            i => {
                let (a, b) = (centres[i - 1], centres[i]);
                a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0)
            }
        };
    }
}

/// `x.round()` for x ≥ 0, inline where x + 0.5 is exact (1 ≤ x < 2⁵²):
/// there ⌊x + 0.5⌋ is the rounding half away from zero.
#[inline]
fn round(x: f64) -> f64 {
    if (1.0..4.0e15).contains(&x) {
        ((x + 0.5) as u64) as f64
    } else {
        x.round()
    }
}

/// The comb score of one family in one band's SES (see the module docs).
///
/// The best candidate's sum of dB is found from the products of the
/// harmonics' power ratios (one logarithm per candidate fewer than the
/// harmonics'): the sums are then taken, in the same order as always, only
/// for the candidates whose product is within rounding of the largest, so
/// the score is the one the sums of every candidate give.
fn family_score(power: &[f64], floor: &[f64], df: f64, t: &Target, shaft_hz: Option<f64>, products: &mut Vec<f64>, ratios: &mut Vec<f64>) -> f64 {
    let n = power.len();
    let hs = t.harmonics();
    let lo = t.window.lo_hz.max(2.0 * df);
    let hi = t.window.hi_hz;
    if hi < lo || ((hs as f64 * hi) / df).ceil() as usize + 2 >= n {
        return f64::NEG_INFINITY;
    }
    // Power over the floor of the strongest of three bins, at least 1, for
    // every bin a harmonic can reach (in one pass: candidates share bins).
    let j0 = ((lo / df).floor() as usize).max(1);
    let j1 = ((hs as f64 * hi) / df).ceil() as usize + 1;
    ratios.clear();
    ratios.extend((j0..=j1).map(|j| {
        let best = power[j - 1].max(power[j]).max(power[j + 1]);
        let x = best / floor[j];
        if x > 1.0 {
            x
        } else {
            1.0
        }
    }));
    let ratio = |j: usize| ratios[j - j0];
    let db = |j: usize| -> f64 {
        let best = power[j - 1].max(power[j]).max(power[j + 1]);
        let x = best / floor[j];
        if x > 1.0 {
            10.0 * x.log10()
        } else {
            0.0
        }
    };
    // The bin of harmonic h of f0, unless it sits on a shaft harmonic.
    let bin = |f0: f64, h: usize| -> Option<usize> {
        let fh = h as f64 * f0;
        let on_shaft = shaft_hz.is_some_and(|s| {
            let k = round(fh / s);
            k >= 1.0 && (fh - k * s).abs() <= 0.25 * df + 2e-4 * fh
        });
        (!on_shaft).then(|| (round(fh / df) as usize).max(1))
    };
    let step = 0.5 * df;
    let steps = ((hi - lo) / step).floor() as usize;
    products.clear();
    let mut top = 0.0f64;
    for i in 0..=steps {
        let f0 = lo + i as f64 * step;
        let mut prod = 1.0;
        for h in 1..=hs {
            if let Some(j) = bin(f0, h) {
                prod *= ratio(j);
            }
        }
        top = top.max(prod);
        products.push(prod);
    }
    // The sums' rounding (relative 1e-15 of scores of a few hundred dB)
    // is far inside this margin.
    let near = top * (1.0 - 1e-9);
    let mut best = f64::NEG_INFINITY;
    for (i, &prod) in products.iter().enumerate() {
        if prod < near {
            continue;
        }
        let f0 = lo + i as f64 * step;
        let mut total = 0.0;
        for h in 1..=hs {
            if let Some(j) = bin(f0, h) {
                total += db(j);
            }
        }
        best = best.max(total);
    }
    best - hs as f64 * NOISE_DB_PER_HARMONIC
}

/// The band of the tree (levels at least `min_band_hz` wide) whose squared
/// envelope spectrum shows one of `targets` best. `None` if no level is
/// wide enough. With `shaft_hz`, lines on shaft harmonics do not count.
#[allow(clippy::too_many_arguments)]
pub(crate) fn select(
    tree: &KurtogramPlan,
    spectrum: &[Complex<f64>],
    df: f64,
    min_band_hz: f64,
    targets: &[Target],
    impacts_per_record: f64,
    shaft_hz: Option<f64>,
    planners: &Mutex<Planners>,
    sc: &mut SelectScratch,
) -> Option<Pick> {
    let clean_hz = targets.iter().map(|t| t.harmonics() as f64 * t.window.hi_hz).fold(0.0, f64::max) + 3.0 * df;
    let extra = (clean_hz / df).ceil() as usize + 2;
    let mut best: Option<(f64, Pick)> = None;
    // A band must lie above the envelope content it is to show: below it
    // live the shaft's own harmonics and the structure's rigid-body response.
    let eligible = |lo: usize| lo as f64 * df >= clean_hz;
    let any_eligible = tree.levels().iter().any(|l| tree.bandwidth_hz(l.bands) >= min_band_hz && (0..l.bands).any(|b| eligible(tree.band_bins(l.bands, b).0)));
    for (li, level) in tree.levels().iter().enumerate() {
        if tree.bandwidth_hz(level.bands) < min_band_hz {
            continue;
        }
        for b in 0..level.bands {
            let (lo, hi) = tree.band_bins(level.bands, b);
            if any_eligible && !eligible(lo) {
                continue;
            }
            let nb = hi - lo;
            let len = fast_len(nb + extra);
            let (inverse, forward) = sc.plans(len, planners);
            sc.buffer.clear();
            sc.buffer.extend_from_slice(&spectrum[lo..hi]);
            sc.buffer.resize(len, Complex::new(0.0, 0.0));
            let need = inverse.get_inplace_scratch_len();
            if sc.fft_scratch.len() < need {
                sc.fft_scratch.resize(need, Complex::new(0.0, 0.0));
            }
            inverse.process_with_scratch(&mut sc.buffer, &mut sc.fft_scratch[..need]);
            sc.env.clear();
            sc.env.extend(sc.buffer.iter().map(|z| z.norm_sqr()));
            clip_shocks(&mut sc.env, impacts_per_record, &mut sc.sort);
            let mean = sc.env.iter().sum::<f64>() / len as f64;
            sc.env.iter_mut().for_each(|e| *e -= mean);
            sc.ses.resize(len / 2 + 1, Complex::new(0.0, 0.0));
            let need = forward.get_scratch_len();
            if sc.ses_scratch.len() < need {
                sc.ses_scratch.resize(need, Complex::new(0.0, 0.0));
            }
            forward.process_with_scratch(&mut sc.env, &mut sc.ses, &mut sc.ses_scratch[..need]).expect("buffers sized by the plan");
            // Bins clear of aliasing and inside the band's envelope content.
            let usable = (len - nb).min(nb).min(len / 2);
            sc.power.clear();
            sc.power.extend(sc.ses[..usable].iter().map(|c| c.norm_sqr()));
            segment_floor(&sc.power, &mut sc.floor, &mut sc.sort);
            let score = targets.iter().map(|t| family_score(&sc.power, &sc.floor, df, t, shaft_hz, &mut sc.products, &mut sc.ratios)).fold(f64::NEG_INFINITY, f64::max);
            // Ties go to the wider band (earlier level).
            if best.as_ref().is_none_or(|b| score > b.0) {
                best = Some((score, Pick { level_index: li, level: level.level, bins: (lo, hi) }));
            }
        }
    }
    best.map(|b| b.1)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The score as the plain scan gives it: the sum of dB of every candidate.
    fn plain_score(power: &[f64], floor: &[f64], df: f64, t: &Target, shaft_hz: Option<f64>) -> f64 {
        let hs = t.harmonics();
        let lo = t.window.lo_hz.max(2.0 * df);
        let hi = t.window.hi_hz;
        if hi < lo || ((hs as f64 * hi) / df).ceil() as usize + 2 >= power.len() {
            return f64::NEG_INFINITY;
        }
        let db = |j: usize| {
            let x = power[j - 1].max(power[j]).max(power[j + 1]) / floor[j];
            if x > 1.0 {
                10.0 * x.log10()
            } else {
                0.0
            }
        };
        let step = 0.5 * df;
        let mut best = f64::NEG_INFINITY;
        for i in 0..=((hi - lo) / step).floor() as usize {
            let f0 = lo + i as f64 * step;
            let mut total = 0.0;
            for h in 1..=hs {
                let fh = h as f64 * f0;
                let on_shaft = shaft_hz.is_some_and(|s| {
                    let k = (fh / s).round();
                    k >= 1.0 && (fh - k * s).abs() <= 0.25 * df + 2e-4 * fh
                });
                if !on_shaft {
                    total += db(((fh / df).round() as usize).max(1));
                }
            }
            best = best.max(total);
        }
        best - hs as f64 * NOISE_DB_PER_HARMONIC
    }

    #[test]
    fn band_scores_equal_the_plain_scan() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha12Rng::seed_from_u64(11);
        let (mut products, mut ratios) = (Vec::new(), Vec::new());
        for trial in 0..40 {
            let n = 6000;
            let df = [0.1, 0.37, 1.0 / 3.0, 0.25][trial % 4];
            let mut power: Vec<f64> = (0..n).map(|_| -(1.0 - rng.random::<f64>()).ln()).collect();
            // Combs of lines, some equal (ties between candidates).
            let f = rng.random_range(40.0..120.0);
            for h in 1..8 {
                let j = (h as f64 * f / df).round() as usize;
                if j + 1 < n {
                    power[j] += if trial % 2 == 0 { 50.0 } else { rng.random_range(1.0..500.0) };
                }
            }
            let floor: Vec<f64> = (0..n).map(|j| 1.0 + j as f64 / n as f64).collect();
            let shaft = (trial % 3 != 0).then(|| rng.random_range(5.0..30.0));
            for fault in [Fault::Outer, Fault::Ball] {
                let t = Target { fault, window: Window::relative(f * rng.random_range(0.9..1.1), 0.15) };
                let got = family_score(&power, &floor, df, &t, shaft, &mut products, &mut ratios);
                assert_eq!(got.to_bits(), plain_score(&power, &floor, df, &t, shaft).to_bits(), "trial {trial}");
            }
        }
    }

    #[test]
    fn clipping_spares_noise_and_a_periodic_train_but_not_a_shock() {
        // Exponential-like noise: nothing clipped.
        let mut noise: Vec<f64> = (0..20_000).map(|i| -((((i * 7919) % 10_007) as f64 + 0.5) / 10_007.0).ln()).collect();
        assert_eq!(clip_shocks(&mut noise, 100.0, &mut Vec::new()), 0);
        // 100 equal impacts and one 10× shock (100× in the squared envelope).
        let mut e = vec![1.0; 20_000];
        for k in 0..100 {
            e[k * 200 + 7] = 50.0;
        }
        e[12_345] = 5_000.0;
        assert_eq!(clip_shocks(&mut e, 100.0, &mut Vec::new()), 1);
        assert_eq!(e[12_345], SHOCK_RATIO * 50.0);
        assert_eq!(e[207], 50.0);
    }
}
