//! Batched envelope analysis: from vibration signals to fault frequencies
//! and a diagnosis (Randall & Antoni, "Rolling element bearing
//! diagnostics — A tutorial", MSSP 25, 2011).
//!
//! The chain, for each signal of a batch:
//! 1. real FFT of the mean-removed signal (one realfft plan for all signals);
//! 2. optional cepstral pre-whitening ([`super::whiten`]);
//! 3. the demodulation band: fixed; or, with fault frequencies, the band of
//!    the 1/3-binary tree whose squared envelope spectrum shows a fault
//!    family best ([`super::select`]); or, without them, Antoni's fast
//!    kurtogram ([`super::kurtogram`]) — all on the same spectrum;
//! 4. band-pass and analytic signal at once: the band's bins, doubled and
//!    shifted to baseband, through one complex inverse FFT of M ≥ 2× the
//!    band's bins — so the squared envelope |z|² is computed decimated
//!    (it is band-limited to the band's width) yet exact, at the record's
//!    full resolution fs/N;
//! 5. the squared envelope clipped at 20 times its median
//!    ([`super::select::clip_envelope`]: shocks, and the impacts' strength
//!    scatter), then the squared envelope spectrum (SES): real FFT of
//!    |z|² − mean;
//! 6. fault-frequency location in the search windows ([`super::search`]:
//!    kinematic, or the dynamic model's), harmonics, sidebands, scores,
//!    every family present, diagnosis ([`super::findings`]);
//! 7. with a band chosen for the fault families that shows none, steps 4–6
//!    again on the runner-up band, kept if it shows a fault.
//!
//! [`Analyzer`] holds the plans for one (length, fs, config) and a pool of
//! per-thread work buffers; it is `Sync`, so one analyzer serves a rayon
//! batch ([`Analyzer::analyze_batch`]) or a single signal
//! ([`Analyzer::analyze`], [`analyze_signal`]).
//!
//! **Cost.** Per signal of N samples: one real FFT of N, one complex inverse
//! FFT and one real FFT of M ≈ 2 × the band's bins (M ≈ 0.42 N for a 10 kHz
//! band at 50 kHz), a few passes over the data, and one pass over the
//! M-sample envelope per significant line the phase tracker refines. The
//! FFT of the signal is about half the time. `Band::Auto` adds, per tree
//! level searched, one inverse FFT and one real FFT of about N/2 points (a
//! little more for the narrowest levels, padded so that their envelope
//! spectra do not alias).
//! `scripts/bench-envelope` compares the whole chain with scipy.
//!
//! ```
//! use ballpass::signal::config::{Band, EnvelopeConfig, FaultFrequencies};
//! use ballpass::signal::envelope::Analyzer;
//! use ballpass::signal::synth::SynthConfig;
//! let faults = FaultFrequencies { shaft_hz: 29.95, bpfo_hz: 107.36, bpfi_hz: 162.19, bsf_hz: 70.58, ftf_hz: 11.93 };
//! let x = SynthConfig::outer(25_600.0, 1.0, 104.0).resonance(4_000.0, 0.1).snr_db(0.0).generate().signal;
//! let cfg = EnvelopeConfig { band: Band::Fixed { lo_hz: 2_500.0, hi_hz: 6_000.0 }, ..Default::default() };
//! let analyzer = Analyzer::new(x.len(), 25_600.0, cfg).unwrap();
//! let report = analyzer.analyze(&x, &faults).unwrap();
//! assert_eq!(report.diagnosis.to_string(), "outer");
//! assert!((report.bpfo_hz().unwrap() - 104.0).abs() < 0.05);
//! ```

use std::sync::{Arc, Mutex};

use rayon::prelude::*;
use realfft::{RealFftPlanner, RealToComplex};
use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};

use super::config::{validate_config, Band, EnvelopeConfig, EnvelopeError, FaultFrequencies};
pub use super::diagnosis::{Diagnosis, Fault};
use super::findings::{self, peak};
use super::kurtogram::{fast_len, KurtogramPlan};
use super::line::{LocatorScratch, SesView};
use super::locate::LocatorSettings;
pub use super::report::{EnvelopeSpectrum, FaultScores, Located, LocatedFrequencies, Peak, Report};
pub use super::search::{ModelLines, Predicted, Search, SearchSource, Window};
use super::select::{self, Planners, SelectScratch, Target};

/// Plans for one demodulation band size.
struct EnvelopePlan {
    m: usize,
    inverse: Arc<dyn Fft<f64>>,
    ses: Arc<dyn RealToComplex<f64>>,
}

/// Per-thread buffers, reused from signal to signal.
struct Workspace {
    input: Vec<f64>,
    spectrum: Vec<Complex<f64>>,
    forward_scratch: Vec<Complex<f64>>,
    band: Vec<Complex<f64>>,
    complex_scratch: Vec<Complex<f64>>,
    envelope: Vec<f64>,
    ses_input: Vec<f64>,
    ses: Vec<Complex<f64>>,
    ses_scratch: Vec<Complex<f64>>,
    power: Vec<f64>,
    kurt_buffer: Vec<Complex<f64>>,
    locator: LocatorScratch,
    select: SelectScratch,
    sort: Vec<f64>,
}

/// Plans and buffers for analysing signals of one length and sampling rate.
pub struct Analyzer {
    len: usize,
    fs: f64,
    cfg: EnvelopeConfig,
    forward: Arc<dyn RealToComplex<f64>>,
    kurtogram: Option<KurtogramPlan>,
    fixed_bins: Option<(usize, usize)>,
    /// Fixed band: one plan; automatic: one per kurtogram level.
    plans: Vec<EnvelopePlan>,
    pool: Mutex<Vec<Workspace>>,
    /// For the band lengths of the targeted band choice, made on first use.
    planners: Mutex<Planners>,
}

impl std::fmt::Debug for Analyzer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Analyzer").field("len", &self.len).field("fs", &self.fs).field("cfg", &self.cfg).finish_non_exhaustive()
    }
}

/// Shortest signal accepted.
pub const MIN_LEN: usize = 256;
/// Fewest spectrum bins in a band.
const MIN_BAND_BINS: usize = 16;
/// Narrowest kurtogram bands, in bins.
const MIN_KURTOGRAM_BINS: usize = 32;

impl Analyzer {
    /// Plans the analysis of `len`-sample signals at `fs` Hz.
    pub fn new(len: usize, fs: f64, cfg: EnvelopeConfig) -> Result<Self, EnvelopeError> {
        if len == 0 {
            return Err(EnvelopeError::Empty { min: MIN_LEN });
        }
        if len < MIN_LEN {
            return Err(EnvelopeError::TooShort { len, min: MIN_LEN });
        }
        if !(fs.is_finite() && fs > 0.0) {
            return Err(EnvelopeError::SamplingRate { fs });
        }
        validate_config(&cfg)?;
        let mut real_planner = RealFftPlanner::<f64>::new();
        let mut planner = FftPlanner::<f64>::new();
        let forward = real_planner.plan_fft_forward(len);
        let df = fs / len as f64;
        let nyquist = fs / 2.0;
        let half = len / 2;
        let plan_band = |bins: usize, planner: &mut FftPlanner<f64>, real_planner: &mut RealFftPlanner<f64>| {
            let m = fast_len(2 * bins).max(64);
            EnvelopePlan { m, inverse: planner.plan_fft_inverse(m), ses: real_planner.plan_fft_forward(m) }
        };
        let (kurtogram, fixed_bins, plans) = match cfg.band {
            Band::Fixed { lo_hz, hi_hz } => {
                if !(lo_hz.is_finite() && hi_hz.is_finite() && lo_hz > 0.0 && hi_hz < nyquist && lo_hz < hi_hz) {
                    return Err(EnvelopeError::BandOutside { lo_hz, hi_hz, nyquist_hz: nyquist });
                }
                let lo = (lo_hz / df).ceil() as usize;
                let hi = ((hi_hz / df).floor() as usize + 1).min(half);
                let bins = hi.saturating_sub(lo);
                if bins < MIN_BAND_BINS {
                    return Err(EnvelopeError::BandTooNarrow {
                        lo_hz,
                        hi_hz,
                        bins,
                        min_bins: MIN_BAND_BINS,
                        df_hz: df,
                        min_hz: MIN_BAND_BINS as f64 * df,
                    });
                }
                (None, Some((lo, hi)), vec![plan_band(bins, &mut planner, &mut real_planner)])
            }
            Band::Auto => {
                let k = KurtogramPlan::new(len, fs, MIN_KURTOGRAM_BINS, &mut planner);
                let plans = k.levels().iter().map(|l| plan_band(half.div_ceil(l.bands), &mut planner, &mut real_planner)).collect();
                (Some(k), None, plans)
            }
        };
        Ok(Self { len, fs, cfg, forward, kurtogram, fixed_bins, plans, pool: Mutex::new(Vec::new()), planners: Mutex::new(Planners::default()) })
    }

    pub fn len(&self) -> usize {
        self.len
    }
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
    pub fn fs(&self) -> f64 {
        self.fs
    }
    pub fn config(&self) -> &EnvelopeConfig {
        &self.cfg
    }

    /// Analyses one signal against the bearing's fault frequencies, each
    /// searched ± `search_window` around its kinematic value.
    pub fn analyze(&self, x: &[f64], faults: &FaultFrequencies) -> Result<Report, EnvelopeError> {
        self.with_workspace(|ws| self.run(ws, x, Some((faults, None)), false)).map(|r| r.0)
    }

    /// Analyses one signal against the dynamic model's predicted lines
    /// (windows sized by their scatter); lines the model does not predict are
    /// searched kinematically.
    pub fn analyze_model(&self, x: &[f64], faults: &FaultFrequencies, model: &ModelLines) -> Result<Report, EnvelopeError> {
        self.with_workspace(|ws| self.run(ws, x, Some((faults, Some(model))), false)).map(|r| r.0)
    }

    /// Analyses one signal without fault frequencies: band, kurtosis and the
    /// strongest SES lines; the diagnosis is `unknown`.
    pub fn analyze_without_bearing(&self, x: &[f64]) -> Result<Report, EnvelopeError> {
        self.with_workspace(|ws| self.run(ws, x, None, false)).map(|r| r.0)
    }

    /// As [`Analyzer::analyze`], also returning the SES (for plots).
    pub fn analyze_with_spectrum(&self, x: &[f64], faults: Option<&FaultFrequencies>) -> Result<(Report, EnvelopeSpectrum), EnvelopeError> {
        self.analyze_with_spectrum_model(x, faults, None)
    }

    /// As [`Analyzer::analyze_model`] (or without a model), also returning the SES.
    pub fn analyze_with_spectrum_model(
        &self,
        x: &[f64],
        faults: Option<&FaultFrequencies>,
        model: Option<&ModelLines>,
    ) -> Result<(Report, EnvelopeSpectrum), EnvelopeError> {
        self.with_workspace(|ws| self.run(ws, x, faults.map(|f| (f, model)), true)).map(|(r, s)| (r, s.expect("requested")))
    }

    /// Analyses a batch in parallel (rayon). `faults` holds 0 sets (no
    /// bearing), 1 (shared by all rows) or one per row.
    pub fn analyze_batch(&self, rows: &[&[f64]], faults: &[FaultFrequencies]) -> Vec<Result<Report, EnvelopeError>> {
        let targets: Vec<(FaultFrequencies, Option<ModelLines>)> = faults.iter().map(|f| (*f, None)).collect();
        self.analyze_batch_model(rows, &targets)
    }

    /// As [`Analyzer::analyze_batch`], each set with the model's predicted
    /// lines when it has them: 0 sets, 1 shared, or one per row.
    pub fn analyze_batch_model(&self, rows: &[&[f64]], targets: &[(FaultFrequencies, Option<ModelLines>)]) -> Vec<Result<Report, EnvelopeError>> {
        if targets.len() > 1 && targets.len() != rows.len() {
            let e = EnvelopeError::FaultCount { got: targets.len(), rows: rows.len() };
            return rows.iter().map(|_| Err(e.clone())).collect();
        }
        rows.par_iter()
            .enumerate()
            .map(|(i, row)| {
                let t = match targets.len() {
                    0 => None,
                    1 => Some(&targets[0]),
                    _ => Some(&targets[i]),
                };
                self.with_workspace(|ws| self.run(ws, row, t.map(|(f, m)| (f, m.as_ref())), false)).map(|r| r.0)
            })
            .collect()
    }

    /// The search windows this analyzer uses for `faults` (and the model's
    /// lines, when given).
    pub fn search(&self, faults: &FaultFrequencies, model: Option<&ModelLines>) -> Search {
        let df = self.fs / self.len as f64;
        match model {
            Some(m) => Search::model(faults, m, self.cfg.search_window, df),
            None => Search::kinematic(faults, self.cfg.search_window, df),
        }
    }

    fn with_workspace<T>(&self, f: impl FnOnce(&mut Workspace) -> T) -> T {
        let popped = self.pool.lock().unwrap_or_else(|p| p.into_inner()).pop();
        let mut ws = popped.unwrap_or_else(|| self.workspace());
        let out = f(&mut ws);
        self.pool.lock().unwrap_or_else(|p| p.into_inner()).push(ws);
        out
    }

    fn workspace(&self) -> Workspace {
        let m = self.plans.iter().map(|p| p.m).max().unwrap_or(64);
        let inv_scratch = self.plans.iter().map(|p| p.inverse.get_inplace_scratch_len()).max().unwrap_or(0);
        let kurt_scratch = self.kurtogram.as_ref().map(|k| k.scratch_len()).unwrap_or(0);
        let ses_scratch = self.plans.iter().map(|p| p.ses.get_scratch_len()).max().unwrap_or(0);
        let zero = Complex::new(0.0, 0.0);
        Workspace {
            input: vec![0.0; self.len],
            spectrum: self.forward.make_output_vec(),
            forward_scratch: self.forward.make_scratch_vec(),
            band: vec![zero; m],
            complex_scratch: vec![zero; inv_scratch.max(kurt_scratch)],
            envelope: vec![0.0; m],
            ses_input: vec![0.0; m],
            ses: vec![zero; m / 2 + 1],
            ses_scratch: vec![zero; ses_scratch],
            power: vec![0.0; m / 2 + 1],
            kurt_buffer: vec![zero; self.kurtogram.as_ref().map(|k| k.buffer_len()).unwrap_or(0)],
            locator: LocatorScratch::default(),
            select: SelectScratch::default(),
            sort: Vec::new(),
        }
    }

    fn locator_settings(&self) -> LocatorSettings {
        LocatorSettings {
            harmonics: self.cfg.harmonics,
            sidebands: self.cfg.sidebands,
            false_alarm: self.cfg.false_alarm,
            min_score: self.cfg.min_score,
            min_second_score: self.cfg.min_second_score,
            model_windows: false,
        }
    }

    /// Narrowest band that shows the highest fundamental, its 2nd harmonic
    /// and shaft sidebands.
    fn min_band_hz(&self, target: Option<(&FaultFrequencies, &Search)>) -> f64 {
        let df = self.fs / self.len as f64;
        if let Some(m) = self.cfg.min_band_hz {
            return m;
        }
        match target {
            Some((f, s)) => 2.0 * s.highest().1 + 2.0 * f.shaft_hz,
            None => (self.fs / 128.0).max(64.0 * df),
        }
    }

    fn check_faults(&self, f: &FaultFrequencies, search: &Search) -> Result<(), EnvelopeError> {
        for (name, value) in f.named() {
            if !(value.is_finite() && value > 0.0) {
                return Err(EnvelopeError::InvalidFault { name, value });
            }
        }
        for (name, w) in [("BPFO", &search.bpfo), ("BPFI", &search.bpfi), ("BSF", &search.bsf), ("FTF", &search.ftf)] {
            if !(w.lo_hz.is_finite() && w.hi_hz.is_finite() && w.lo_hz > 0.0 && w.lo_hz < w.hi_hz) {
                return Err(EnvelopeError::InvalidFault { name, value: w.expected_hz });
            }
        }
        let nyquist = self.fs / 2.0;
        let (name, searched) = search.highest();
        if searched >= nyquist {
            return Err(EnvelopeError::FaultAboveNyquist { name, searched_hz: searched, nyquist_hz: nyquist, fs: self.fs, needed_fs: 2.0 * searched });
        }
        let duration = self.len as f64 / self.fs;
        let slowest = f.shaft_hz.min(f.ftf_hz);
        let needed = 4.0 / slowest;
        if duration < needed {
            return Err(EnvelopeError::RecordTooShort {
                duration_s: duration,
                len: self.len,
                fs: self.fs,
                df_hz: self.fs / self.len as f64,
                shaft_hz: f.shaft_hz,
                ftf_hz: f.ftf_hz,
                needed_s: needed,
                needed_len: (needed * self.fs).ceil() as usize,
            });
        }
        match self.cfg.band {
            Band::Fixed { lo_hz, hi_hz } => {
                if hi_hz - lo_hz <= searched {
                    return Err(EnvelopeError::BandNarrowerThanFault { lo_hz, hi_hz, width_hz: hi_hz - lo_hz, name, searched_hz: searched });
                }
            }
            Band::Auto => {
                let need = self.min_band_hz(Some((f, search)));
                if need > nyquist {
                    return Err(EnvelopeError::NoBandWideEnough { name, needed_hz: need, nyquist_hz: nyquist, min_hz: searched });
                }
            }
        }
        Ok(())
    }

    /// The whole chain for one signal.
    fn run(
        &self,
        ws: &mut Workspace,
        x: &[f64],
        target: Option<(&FaultFrequencies, Option<&ModelLines>)>,
        want_ses: bool,
    ) -> Result<(Report, Option<EnvelopeSpectrum>), EnvelopeError> {
        if x.is_empty() {
            return Err(EnvelopeError::Empty { min: MIN_LEN });
        }
        if x.len() != self.len {
            return Err(EnvelopeError::LengthMismatch { expected: self.len, got: x.len() });
        }
        let target = target.map(|(f, m)| (f, self.search(f, m)));
        if let Some((f, s)) = &target {
            self.check_faults(f, s)?;
        }
        // Two vectorisable passes: the sum (a NaN or infinity makes it
        // non-finite, then the culprit is looked for), then the copy less
        // the mean with the largest deviation (zero: a constant signal).
        let sum = lanes_sum(x, |v| v);
        if !sum.is_finite() {
            if let Some((index, &value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(EnvelopeError::NonFinite { index, value });
            }
        }
        let n = x.len() as f64;
        let mean = if sum.is_finite() { sum / n } else { lanes_sum(x, |v| v / n) };
        for (d, &v) in ws.input.iter_mut().zip(x) {
            *d = v - mean;
        }
        let variance = lanes_sum(&ws.input, |d| d * d) / n;
        if variance.sqrt() <= 1e-12 * mean.abs() || variance == 0.0 {
            return Err(EnvelopeError::Constant { value: x[0] });
        }
        self.forward
            .process_with_scratch(&mut ws.input, &mut ws.spectrum, &mut ws.forward_scratch)
            .expect("buffers sized by the plan");
        let df = self.fs / self.len as f64;
        let tones = super::condition::condition(&mut ws.spectrum, self.len, df, target.as_ref().map(|(f, s)| (*f, s)), self.cfg.whiten, &mut ws.sort);
        let tones_line = (!tones.is_empty()).then(|| {
            let hz: Vec<String> = tones.iter().map(|f| format!("{f:.2}")).collect();
            format!("isolated tones removed before demodulation (no pair of neighbours at a fault's spacing): {} Hz", hz.join(", "))
        });

        let targets: Option<[Target; 3]> = target.as_ref().map(|(_, s)| {
            [Target { fault: Fault::Outer, window: s.bpfo }, Target { fault: Fault::Inner, window: s.bpfi }, Target { fault: Fault::Ball, window: s.bsf }]
        });
        let no_band = |min_band: f64| {
            let (name, top) = target.as_ref().map(|t| t.1.highest()).unwrap_or(("the band", 0.0));
            EnvelopeError::NoBandWideEnough { name, needed_hz: min_band, nyquist_hz: self.fs / 2.0, min_hz: top }
        };
        let mut runner_up = None;
        let (plan_index, (b0, b1), level, band_source) = match (self.fixed_bins, &self.kurtogram) {
            (Some(bins), _) => (0, bins, None, "fixed"),
            (None, Some(k)) => {
                let min_band = self.min_band_hz(target.as_ref().map(|(f, s)| (*f, s)));
                match &targets {
                    Some(t) => {
                        let shaft = target.as_ref().filter(|t| t.1.source == SearchSource::Kinematic).map(|t| t.0.shaft_hz);
                        let (pick, next) = select::select(k, &ws.spectrum, df, min_band, t, shaft, &self.planners, &mut ws.select).ok_or_else(|| no_band(min_band))?;
                        runner_up = next;
                        (pick.level_index, pick.bins, Some(pick.level), "targeted")
                    }
                    None => {
                        let kg = k.compute(&ws.spectrum, min_band, &mut ws.kurt_buffer, &mut ws.complex_scratch).ok_or_else(|| no_band(min_band))?;
                        (kg.best.level_index, kg.best.bins, Some(kg.best.level), "kurtogram")
                    }
                }
            }
            (None, None) => unreachable!("a band mode is always planned"),
        };
        let target = target.as_ref().map(|(f, s)| (*f, s));
        let mut first = self.demodulated(ws, x.len(), plan_index, (b0, b1), level, band_source, target, want_ses)?;
        // The band ranking's score is a cheaper statistic than the
        // findings': where its best band shows no fault, the runner-up's
        // may (another resonance, one a tone or a gear does not occupy).
        // A runner-up that cannot be demodulated (a band the record holds
        // no energy in) leaves the chosen band's findings as they are.
        if first.0.detected.is_empty() {
            if let Some(p) = runner_up {
                let second = self.demodulated(ws, x.len(), p.level_index, p.bins, Some(p.level), "targeted", target, want_ses);
                if let Some((mut report, ses)) = second.ok().filter(|(r, _)| !r.detected.is_empty()) {
                    report.evidence.push(format!(
                        "band: the best-ranked band [{:.0}, {:.0}] Hz showed no fault; this is the runner-up",
                        first.0.band_hz[0], first.0.band_hz[1]
                    ));
                    report.evidence.extend(tones_line);
                    return Ok((report, ses));
                }
            }
        }
        first.0.evidence.extend(tones_line);
        Ok(first)
    }

    /// Demodulates band `(b0, b1)` of the signal's spectrum in `ws` and
    /// writes the findings of its squared envelope spectrum.
    #[allow(clippy::too_many_arguments)]
    fn demodulated(
        &self,
        ws: &mut Workspace,
        len: usize,
        plan_index: usize,
        (b0, b1): (usize, usize),
        level: Option<f64>,
        band_source: &'static str,
        target: Option<(&FaultFrequencies, &Search)>,
        want_ses: bool,
    ) -> Result<(Report, Option<EnvelopeSpectrum>), EnvelopeError> {
        let df = self.fs / len as f64;
        let plan = &self.plans[plan_index];
        let m = plan.m;
        let nb = b1 - b0;

        // Band-pass + analytic signal: the band's bins ×2/N at baseband.
        let scale = 2.0 / self.len as f64;
        let band = &mut ws.band[..m];
        for (d, s) in band.iter_mut().zip(&ws.spectrum[b0..b1]) {
            *d = s * scale;
        }
        band[nb..].fill(Complex::new(0.0, 0.0));
        if ws.complex_scratch.len() < plan.inverse.get_inplace_scratch_len() {
            ws.complex_scratch.resize(plan.inverse.get_inplace_scratch_len(), Complex::new(0.0, 0.0));
        }
        plan.inverse.process_with_scratch(band, &mut ws.complex_scratch);

        // Squared envelope, its moments (spectral kurtosis), clipped, mean removed.
        let env = &mut ws.envelope[..m];
        let (mut m2, mut m4) = (0.0, 0.0);
        for (e, z) in env.iter_mut().zip(band.iter()) {
            let p = z.norm_sqr();
            *e = p;
            m2 += p;
            m4 += p * p;
        }
        let band_hz = [b0 as f64 * df, b1 as f64 * df];
        if m2 <= 0.0 {
            return Err(EnvelopeError::EmptyBand { lo_hz: band_hz[0], hi_hz: band_hz[1] });
        }
        let kurtosis = (m4 / m as f64) / (m2 / m as f64).powi(2) - 2.0;
        let clipped = select::clip_envelope(env, &mut ws.sort);
        let env_mean = lanes_sum(env, |e| e) / m as f64;
        env.iter_mut().for_each(|e| *e -= env_mean);

        // SES.
        let ses_in = &mut ws.ses_input[..m];
        ses_in.copy_from_slice(env);
        let ses = &mut ws.ses[..m / 2 + 1];
        plan.ses.process_with_scratch(ses_in, ses, &mut ws.ses_scratch).expect("buffers sized by the plan");
        let power = &mut ws.power[..m / 2 + 1];
        for (p, c) in power.iter_mut().zip(ses.iter()) {
            *p = c.norm_sqr();
        }
        let view = SesView {
            complex: ses,
            power,
            envelope: env,
            df,
            fs_env: self.fs * m as f64 / self.len as f64,
            amp_scale: 2.0 / m as f64,
            max_bin: (nb - 1).min(m / 2 - 1),
        };

        let settings = self.locator_settings();
        ws.locator.reset();
        let mut report = Report {
            band_hz,
            band_source,
            kurtogram_level: level,
            kurtosis,
            whitened: self.cfg.whiten,
            resolution_hz: df,
            peaks: Vec::new(),
            fault_scores: None,
            diagnosis: Diagnosis::Unknown,
            detected: Vec::new(),
            evidence: Vec::new(),
            located: None,
            search: target.map(|t| *t.1),
            clipped_fraction: clipped as f64 / m as f64,
        };
        match target {
            Some((f, search)) => findings::locate(&view, f, search, &settings, &mut ws.locator, &mut report),
            None => {
                for l in view.strongest(self.cfg.strongest_lines, &settings, &mut ws.locator) {
                    report.peaks.push(peak("line", 1, 0, &l, None));
                }
                report.evidence.push(
                    "no fault frequencies given: a diagnosis needs the bearing and the shaft speed (--bearing and --shaft-hz, or --case)".into(),
                );
            }
        }
        let spectrum = want_ses.then(|| EnvelopeSpectrum {
            df_hz: df,
            amplitude: ses.iter().take(view.max_bin + 1).map(|c| c.norm() * view.amp_scale).collect(),
        });
        Ok((report, spectrum))
    }
}

/// Σ f(x) with four independent accumulators, so that it vectorises
/// (a single running sum is a serial dependency chain).
fn lanes_sum(x: &[f64], f: impl Fn(f64) -> f64) -> f64 {
    let mut acc = [0.0f64; 4];
    let mut quads = x.chunks_exact(4);
    for q in &mut quads {
        for j in 0..4 {
            acc[j] += f(q[j]);
        }
    }
    let tail: f64 = quads.remainder().iter().map(|&v| f(v)).sum();
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}


/// One signal, one call: plans an [`Analyzer`] and analyses `x`. For many
/// signals of the same length, keep an `Analyzer` instead.
pub fn analyze_signal(x: &[f64], fs: f64, faults: &FaultFrequencies, cfg: EnvelopeConfig) -> Result<Report, EnvelopeError> {
    Analyzer::new(x.len(), fs, cfg)?.analyze(x, faults)
}

/// As [`analyze_signal`], searching around the dynamic model's predicted
/// lines (see [`super::search`]) where it has them.
pub fn analyze_signal_model(x: &[f64], fs: f64, faults: &FaultFrequencies, model: &ModelLines, cfg: EnvelopeConfig) -> Result<Report, EnvelopeError> {
    Analyzer::new(x.len(), fs, cfg)?.analyze_model(x, faults, model)
}
