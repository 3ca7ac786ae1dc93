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
//! The bands are ranked with their FFTs in single precision (half the
//! memory traffic, twice the SIMD lanes); only those ranked within a margin
//! far wider than single precision's error of the best are scored again in
//! double precision, so the choice is the one the double-precision scores
//! of every band give.
//!
//! Each band's complex envelope is computed with enough zero padding that
//! its squared envelope spectrum is free of aliasing up to the harmonics
//! scored. The same clipping as the final analysis applies
//! ([`clip_envelope`]). The score's choice of band is one more place for noise
//! to look like a fault; the diagnosis threshold is calibrated with it.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use realfft::{RealFftPlanner, RealToComplex};
use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};

use super::kurtogram::{fast_len, KurtogramPlan};
use super::diagnosis::Fault;
use super::quantile::kth_smallest;
use super::rounding::round_div;
use super::search::Window;

/// Mean of dB⁺ = 10·log10(max(1, x)) for the largest of three unit
/// exponential bins: what noise alone gives a harmonic of the comb.
const NOISE_DB_PER_HARMONIC: f64 = 2.28;

/// A squared-envelope sample above this many times the median sample is
/// clipped to it ([`clip_envelope`]).
pub const CLIP_RATIO: f64 = 20.0;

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
    complex32: FftPlanner<f32>,
    real32: RealFftPlanner<f32>,
}

impl Default for Planners {
    fn default() -> Self {
        Planners { complex: FftPlanner::new(), real: RealFftPlanner::new(), complex32: FftPlanner::new(), real32: RealFftPlanner::new() }
    }
}

type Plans = (Arc<dyn Fft<f64>>, Arc<dyn RealToComplex<f64>>);
type Plans32 = (Arc<dyn Fft<f32>>, Arc<dyn RealToComplex<f32>>);

/// Single-precision buffers and plans of the ranking pass.
#[derive(Default)]
struct Single {
    plans: HashMap<usize, Plans32>,
    buffer: Vec<Complex<f32>>,
    fft_scratch: Vec<Complex<f32>>,
    env: Vec<f32>,
    ses: Vec<Complex<f32>>,
    ses_scratch: Vec<Complex<f32>>,
}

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
    ranks: Vec<f64>,
    single: Single,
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

    fn plans32(&mut self, len: usize, shared: &Mutex<Planners>) -> Plans32 {
        self.single
            .plans
            .entry(len)
            .or_insert_with(|| {
                let mut p = shared.lock().unwrap_or_else(|e| e.into_inner());
                (p.complex32.plan_fft_inverse(len), p.real32.plan_fft_forward(len))
            })
            .clone()
    }
}

/// Limits a squared envelope `env` to [`CLIP_RATIO`] times its median
/// sample; returns the number of samples clipped.
///
/// Narrow-band Gaussian noise has an exponential squared envelope, which
/// exceeds 20 times its median (13.9 times its mean) with probability
/// 2⁻²⁰ ≈ 10⁻⁶: noise passes as it is, and so do the SES's noise statistics
/// that the significance tests assume. What stands higher is clipped: a
/// shock, whose flat spectrum would bury the train's lines, and the peaks
/// of the fault's own impacts at positive SNR. A train clipped keeps its
/// timing, so its lines stay, but not its impacts' strength scatter, whose
/// random part would raise the SES floor about every line (the pedestal a
/// strong train stands on), nor a strong train's dominance over a weaker
/// one (two faults at once).
pub(crate) fn clip_envelope(env: &mut [f64], sort: &mut Vec<f64>) -> usize {
    let m = env.len();
    if m < 16 {
        return 0;
    }
    let ceiling = CLIP_RATIO * kth_smallest(&[&*env], m / 2, sort);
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

/// The bins a family's comb reads for each candidate fundamental: the same
/// for every band (each band's SES has the record's resolution fs/N), so
/// found once per record.
struct CombBins {
    harmonics: usize,
    candidates: usize,
    /// Bins harmonics can reach: `j0..=j1`.
    j0: usize,
    j1: usize,
    /// Bin of harmonic h (1-based) of candidate i at `(h − 1) · candidates + i`;
    /// `u32::MAX` where it sits on a shaft harmonic.
    bins: Vec<u32>,
}

impl CombBins {
    /// `None` when the family's window is empty.
    fn new(df: f64, t: &Target, shaft_hz: Option<f64>) -> Option<Self> {
        let hs = t.harmonics();
        let lo = t.window.lo_hz.max(2.0 * df);
        let hi = t.window.hi_hz;
        if hi < lo {
            return None;
        }
        let j0 = ((lo / df).floor() as usize).max(1);
        let j1 = ((hs as f64 * hi) / df).ceil() as usize + 1;
        // The bin of harmonic h of f0, unless it sits on a shaft harmonic.
        let inv_df = 1.0 / df;
        let shaft = shaft_hz.map(|s| (s, 1.0 / s));
        let bin = |f0: f64, h: usize| -> u32 {
            let fh = h as f64 * f0;
            let on_shaft = shaft.is_some_and(|(s, inv_s)| {
                let k = round_div(fh, s, inv_s);
                k >= 1.0 && (fh - k * s).abs() <= 0.25 * df + 2e-4 * fh
            });
            if on_shaft {
                u32::MAX
            } else {
                (round_div(fh, df, inv_df) as usize).max(1) as u32
            }
        };
        let step = 0.5 * df;
        let candidates = ((hi - lo) / step).floor() as usize + 1;
        let mut bins = Vec::with_capacity(hs * candidates);
        for h in 1..=hs {
            bins.extend((0..candidates).map(|i| bin(lo + i as f64 * step, h)));
        }
        Some(CombBins { harmonics: hs, candidates, j0, j1, bins })
    }
}

/// The comb score of one family in one band's SES (see the module docs).
///
/// The best candidate's sum of dB is found from the products of the
/// harmonics' power ratios (one logarithm per candidate fewer than the
/// harmonics'): the sums are then taken, in the same order as always, only
/// for the candidates whose product is within rounding of the largest, so
/// the score is the one the sums of every candidate give.
fn family_score(power: &[f64], floor: &[f64], comb: Option<&CombBins>, products: &mut Vec<f64>, ratios: &mut Vec<f64>) -> f64 {
    let n = power.len();
    let Some(c) = comb.filter(|c| c.j1 + 1 < n) else { return f64::NEG_INFINITY };
    let (hs, j0) = (c.harmonics, c.j0);
    // Power over the floor of the strongest of three bins, at least 1, for
    // every bin a harmonic can reach (in one pass: candidates share bins).
    ratios.clear();
    ratios.extend((j0..=c.j1).map(|j| {
        let best = power[j - 1].max(power[j]).max(power[j + 1]);
        let x = best / floor[j];
        if x > 1.0 {
            x
        } else {
            1.0
        }
    }));
    let db = |j: usize| -> f64 {
        let best = power[j - 1].max(power[j]).max(power[j + 1]);
        let x = best / floor[j];
        if x > 1.0 {
            10.0 * x.log10()
        } else {
            0.0
        }
    };
    // Harmonic by harmonic over the candidates (each product formed in the
    // order of its harmonics, as one candidate at a time would).
    products.clear();
    products.resize(c.candidates, 1.0);
    for bins in c.bins.chunks_exact(c.candidates) {
        for (prod, &j) in products.iter_mut().zip(bins) {
            if j != u32::MAX {
                *prod *= ratios[j as usize - j0];
            }
        }
    }
    let top = products.iter().fold(0.0f64, |t, &p| t.max(p));
    // The sums' rounding (relative 1e-15 of scores of a few hundred dB)
    // is far inside this margin.
    let near = top * (1.0 - 1e-9);
    let mut best = f64::NEG_INFINITY;
    for (i, &prod) in products.iter().enumerate() {
        if prod < near {
            continue;
        }
        let mut total = 0.0;
        for h in 0..hs {
            let j = c.bins[h * c.candidates + i];
            if j != u32::MAX {
                total += db(j as usize);
            }
        }
        best = best.max(total);
    }
    best - hs as f64 * NOISE_DB_PER_HARMONIC
}

/// A ranking score within this many dB of the best band's ranking score is
/// scored again in double precision. The single-precision scores stay
/// within 10⁻² dB of the double-precision ones (a unit test holds them to it
/// on noise, fault trains and shocks), so every band the exact scores could
/// choose is among those scored again.
const RANK_MARGIN_DB: f64 = 0.5;

/// The squared envelope spectrum's power of bins [lo, hi) of `spectrum`,
/// in the first `usable` bins clear of aliasing, with the FFTs of length
/// `len` in double precision.
fn band_power_f64(spectrum: &[Complex<f64>], (lo, hi): (usize, usize), len: usize, planners: &Mutex<Planners>, sc: &mut SelectScratch) {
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
    clip_envelope(&mut sc.env, &mut sc.sort);
    let mean = sc.env.iter().sum::<f64>() / len as f64;
    sc.env.iter_mut().for_each(|e| *e -= mean);
    sc.ses.resize(len / 2 + 1, Complex::new(0.0, 0.0));
    let need = forward.get_scratch_len();
    if sc.ses_scratch.len() < need {
        sc.ses_scratch.resize(need, Complex::new(0.0, 0.0));
    }
    forward.process_with_scratch(&mut sc.env, &mut sc.ses, &mut sc.ses_scratch[..need]).expect("buffers sized by the plan");
    let usable = usable_bins(len, hi - lo);
    sc.power.clear();
    sc.power.extend(sc.ses[..usable].iter().map(|c| c.norm_sqr()));
}

/// As [`band_power_f64`], with both FFTs in single precision (the squared
/// envelope, its clipping and mean, and the power in double).
fn band_power_f32(spectrum: &[Complex<f64>], (lo, hi): (usize, usize), len: usize, planners: &Mutex<Planners>, sc: &mut SelectScratch) {
    let (inverse, forward) = sc.plans32(len, planners);
    let r = &mut sc.single;
    r.buffer.clear();
    r.buffer.extend(spectrum[lo..hi].iter().map(|z| Complex::new(z.re as f32, z.im as f32)));
    r.buffer.resize(len, Complex::new(0.0, 0.0));
    let need = inverse.get_inplace_scratch_len();
    if r.fft_scratch.len() < need {
        r.fft_scratch.resize(need, Complex::new(0.0, 0.0));
    }
    inverse.process_with_scratch(&mut r.buffer, &mut r.fft_scratch[..need]);
    sc.env.clear();
    sc.env.extend(r.buffer.iter().map(|z| {
        let (a, b) = (z.re as f64, z.im as f64);
        a * a + b * b
    }));
    clip_envelope(&mut sc.env, &mut sc.sort);
    let mean = sc.env.iter().sum::<f64>() / len as f64;
    r.env.clear();
    r.env.extend(sc.env.iter().map(|&e| (e - mean) as f32));
    r.ses.resize(len / 2 + 1, Complex::new(0.0, 0.0));
    let need = forward.get_scratch_len();
    if r.ses_scratch.len() < need {
        r.ses_scratch.resize(need, Complex::new(0.0, 0.0));
    }
    forward.process_with_scratch(&mut r.env, &mut r.ses, &mut r.ses_scratch[..need]).expect("buffers sized by the plan");
    let usable = usable_bins(len, hi - lo);
    sc.power.clear();
    sc.power.extend(r.ses[..usable].iter().map(|c| {
        let (a, b) = (c.re as f64, c.im as f64);
        a * a + b * b
    }));
}

/// SES bins clear of aliasing (an envelope of `nb` bins padded to `len`)
/// and inside the band's envelope content.
fn usable_bins(len: usize, nb: usize) -> usize {
    (len - nb).min(nb).min(len / 2)
}

/// The best family's score in the SES power `sc.power`.
fn power_score(combs: &[Option<CombBins>], sc: &mut SelectScratch) -> f64 {
    segment_floor(&sc.power, &mut sc.floor, &mut sc.sort);
    combs.iter().map(|c| family_score(&sc.power, &sc.floor, c.as_ref(), &mut sc.products, &mut sc.ratios)).fold(f64::NEG_INFINITY, f64::max)
}

/// Each target's comb bins.
fn comb_bins(df: f64, targets: &[Target], shaft_hz: Option<f64>) -> Vec<Option<CombBins>> {
    targets.iter().map(|t| CombBins::new(df, t, shaft_hz)).collect()
}

/// The bands [`select`] scores: (level index, level, bins, FFT length).
fn candidate_bands(tree: &KurtogramPlan, df: f64, min_band_hz: f64, targets: &[Target]) -> (Vec<(usize, f64, (usize, usize), usize)>, usize) {
    let clean_hz = targets.iter().map(|t| t.harmonics() as f64 * t.window.hi_hz).fold(0.0, f64::max) + 3.0 * df;
    let extra = (clean_hz / df).ceil() as usize + 2;
    // A band must lie above the envelope content it is to show: below it
    // live the shaft's own harmonics and the structure's rigid-body response.
    let eligible = |lo: usize| lo as f64 * df >= clean_hz;
    let any_eligible = tree.levels().iter().any(|l| tree.bandwidth_hz(l.bands) >= min_band_hz && (0..l.bands).any(|b| eligible(tree.band_bins(l.bands, b).0)));
    let mut bands = Vec::new();
    for (li, level) in tree.levels().iter().enumerate() {
        if tree.bandwidth_hz(level.bands) < min_band_hz {
            continue;
        }
        for b in 0..level.bands {
            let (lo, hi) = tree.band_bins(level.bands, b);
            if any_eligible && !eligible(lo) {
                continue;
            }
            bands.push((li, level.level, (lo, hi), fast_len(hi - lo + extra)));
        }
    }
    (bands, extra)
}

/// The band of the tree (levels at least `min_band_hz` wide) whose squared
/// envelope spectrum shows one of `targets` best. `None` if no level is
/// wide enough. With `shaft_hz`, lines on shaft harmonics do not count.
///
/// Every band is first ranked with its FFTs in single precision; the bands
/// whose ranking score is within [`RANK_MARGIN_DB`] of the best one's are
/// scored again in double precision, and the best of those is the choice
/// (the one the double-precision scores of every band give).
#[allow(clippy::too_many_arguments)]
pub(crate) fn select(
    tree: &KurtogramPlan,
    spectrum: &[Complex<f64>],
    df: f64,
    min_band_hz: f64,
    targets: &[Target],
    shaft_hz: Option<f64>,
    planners: &Mutex<Planners>,
    sc: &mut SelectScratch,
) -> Option<(Pick, Option<Pick>)> {
    let (bands, _) = candidate_bands(tree, df, min_band_hz, targets);
    let pick = |i: usize| {
        let (li, level, bins, _) = bands[i];
        Pick { level_index: li, level, bins }
    };
    if bands.len() <= 1 {
        return (!bands.is_empty()).then(|| (pick(0), None));
    }
    let combs = comb_bins(df, targets, shaft_hz);
    let mut ranks = std::mem::take(&mut sc.ranks);
    ranks.clear();
    for &(_, _, bins, len) in &bands {
        band_power_f32(spectrum, bins, len, planners, sc);
        ranks.push(power_score(&combs, sc));
    }
    let top = ranks.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let close: Vec<usize> = (0..bands.len()).filter(|&i| top == f64::NEG_INFINITY || ranks[i] >= top - RANK_MARGIN_DB).collect();
    // The band to look at when the chosen one shows no fault: the
    // best-ranked of those overlapping it by less than half.
    let runner_up = |chosen: usize, ranks: &[f64]| {
        (0..bands.len())
            .filter(|&i| apart(bands[i].2, bands[chosen].2))
            .max_by(|&a, &b| ranks[a].total_cmp(&ranks[b]).then(b.cmp(&a)))
            .map(pick)
    };
    if close.len() == 1 {
        let r = runner_up(close[0], &ranks);
        sc.ranks = ranks;
        return Some((pick(close[0]), r));
    }
    // Ties go to the wider band (earlier level).
    let mut best: Option<(f64, usize)> = None;
    for i in close {
        let (_, _, bins, len) = bands[i];
        band_power_f64(spectrum, bins, len, planners, sc);
        let score = power_score(&combs, sc);
        if best.is_none_or(|b| score > b.0) {
            best = Some((score, i));
        }
    }
    let out = best.map(|b| (pick(b.1), runner_up(b.1, &ranks)));
    sc.ranks = ranks;
    out
}

/// Whether bins `a` and `b` overlap by less than half the narrower's width.
fn apart(a: (usize, usize), b: (usize, usize)) -> bool {
    let overlap = a.1.min(b.1).saturating_sub(a.0.max(b.0));
    2 * overlap < (a.1 - a.0).min(b.1 - b.0)
}

/// [`select`] with every band scored in double precision (the reference
/// the ranking's choice is tested against).
#[cfg(test)]
#[allow(clippy::too_many_arguments)]
fn select_exact(
    tree: &KurtogramPlan,
    spectrum: &[Complex<f64>],
    df: f64,
    min_band_hz: f64,
    targets: &[Target],
    shaft_hz: Option<f64>,
    planners: &Mutex<Planners>,
    sc: &mut SelectScratch,
) -> (Option<Pick>, Vec<f64>) {
    let (bands, _) = candidate_bands(tree, df, min_band_hz, targets);
    let combs = comb_bins(df, targets, shaft_hz);
    let mut best: Option<(f64, Pick)> = None;
    let mut scores = Vec::new();
    for &(li, level, bins, len) in &bands {
        band_power_f64(spectrum, bins, len, planners, sc);
        let score = power_score(&combs, sc);
        scores.push(score);
        if best.as_ref().is_none_or(|b| score > b.0) {
            best = Some((score, Pick { level_index: li, level, bins }));
        }
    }
    (best.map(|b| b.1), scores)
}

#[cfg(test)]
mod tests;
