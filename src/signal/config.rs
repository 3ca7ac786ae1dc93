//! What an envelope analysis is given — the bearing's fault frequencies, the
//! demodulation band and the settings — and the errors that name each input
//! it refuses.

use serde::Serialize;

use crate::bearing::kinematics::KinematicFrequencies;
use crate::bearing::Geometry;

/// The bearing's fault frequencies for one operating point, Hz.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FaultFrequencies {
    pub shaft_hz: f64,
    pub bpfo_hz: f64,
    pub bpfi_hz: f64,
    pub bsf_hz: f64,
    pub ftf_hz: f64,
}

impl From<KinematicFrequencies> for FaultFrequencies {
    fn from(k: KinematicFrequencies) -> Self {
        Self { shaft_hz: k.shaft_hz, bpfo_hz: k.bpfo_hz, bpfi_hz: k.bpfi_hz, bsf_hz: k.bsf_hz, ftf_hz: k.ftf_hz }
    }
}

impl FaultFrequencies {
    /// Kinematic frequencies at the free contact angle.
    pub fn from_geometry(geometry: &Geometry, shaft_hz: f64) -> Self {
        KinematicFrequencies::at_free_angle(geometry, shaft_hz).into()
    }

    /// The highest fundamental the analysis searches (BPFO, BPFI or 2×BSF).
    pub fn highest(&self) -> (&'static str, f64) {
        [("BPFO", self.bpfo_hz), ("BPFI", self.bpfi_hz), ("2xBSF", 2.0 * self.bsf_hz)]
            .into_iter()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .expect("three entries")
    }

    pub(super) fn named(&self) -> [(&'static str, f64); 5] {
        [("shaft", self.shaft_hz), ("BPFO", self.bpfo_hz), ("BPFI", self.bpfi_hz), ("BSF", self.bsf_hz), ("FTF", self.ftf_hz)]
    }
}

/// The demodulation band.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Band {
    /// Chosen per signal by the fast kurtogram.
    Auto,
    Fixed { lo_hz: f64, hi_hz: f64 },
}

impl std::str::FromStr for Band {
    type Err = String;
    /// `auto` or `LO:HI` in Hz.
    fn from_str(s: &str) -> Result<Self, String> {
        let s = s.trim();
        if s.eq_ignore_ascii_case("auto") {
            return Ok(Band::Auto);
        }
        let (lo, hi) = s.split_once(':').ok_or_else(|| format!("band `{s}`: expected `auto` or LO:HI in Hz, e.g. 2000:6000"))?;
        let parse = |v: &str| v.trim().parse::<f64>().map_err(|_| format!("band `{s}`: `{v}` is not a number (expected LO:HI in Hz)"));
        Ok(Band::Fixed { lo_hz: parse(lo)?, hi_hz: parse(hi)? })
    }
}

/// How the analysis runs. `Default` is the usual choice.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvelopeConfig {
    pub band: Band,
    /// Cepstral pre-whitening before band selection.
    pub whiten: bool,
    /// Relative search window around each kinematic frequency (skidding
    /// moves real peaks by up to ~15 %).
    pub search_window: f64,
    /// Harmonics located per fault (1–20).
    pub harmonics: usize,
    /// Sideband orders located around the first three harmonics (0–4).
    pub sidebands: usize,
    /// Probability that noise alone makes a searched peak significant.
    pub false_alarm: f64,
    /// A family must score at least this much to be the diagnosis.
    pub min_score: f64,
    /// A second family, beside the strongest, must score at least this much.
    /// It is looked for in the SES without the first's whole pattern
    /// (harmonics, far modulation orders and skirts, [`super::notch`]); on
    /// one-fault calibration records no other family then scores at all
    /// (98 % quantile 0; 99 %: 7.8, a weak comb), so the default is the
    /// first family's threshold.
    pub min_second_score: f64,
    /// Narrowest band the kurtogram may choose; default: wide enough for the
    /// highest fundamental's first two harmonics and shaft sidebands.
    pub min_band_hz: Option<f64>,
    /// Strongest lines reported when no fault frequencies are given.
    pub strongest_lines: usize,
}

impl Default for EnvelopeConfig {
    fn default() -> Self {
        Self {
            band: Band::Auto,
            whiten: false,
            search_window: 0.15,
            harmonics: 5,
            sidebands: 2,
            false_alarm: 1e-3,
            min_score: 6.0,
            min_second_score: 6.0,
            min_band_hz: None,
            strongest_lines: 10,
        }
    }
}

/// Why a signal could not be analysed. Each names the problem and the range allowed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EnvelopeError {
    #[error("the signal is empty: envelope analysis needs at least {min} samples")]
    Empty { min: usize },
    #[error("the signal has {len} samples: envelope analysis needs at least {min}")]
    TooShort { len: usize, min: usize },
    #[error("the analyzer was planned for {expected} samples but got {got}; make one analyzer per signal length")]
    LengthMismatch { expected: usize, got: usize },
    #[error("sample {index} is {value}: signals must be finite (no NaN or infinity)")]
    NonFinite { index: usize, value: f64 },
    #[error("the signal is constant ({value}): there is no vibration to demodulate")]
    Constant { value: f64 },
    #[error("sampling rate {fs} Hz: it must be a finite number > 0")]
    SamplingRate { fs: f64 },
    #[error("band {lo_hz}:{hi_hz} Hz is not inside (0, {nyquist_hz}) Hz with LO < HI: choose 0 < LO < HI < fs/2 = {nyquist_hz} Hz")]
    BandOutside { lo_hz: f64, hi_hz: f64, nyquist_hz: f64 },
    #[error("band {lo_hz}:{hi_hz} Hz holds {bins} spectrum bins of {df_hz:.4} Hz; it needs at least {min_bins} (≥ {min_hz:.3} Hz wide)")]
    BandTooNarrow { lo_hz: f64, hi_hz: f64, bins: usize, min_bins: usize, df_hz: f64, min_hz: f64 },
    #[error("band {lo_hz}:{hi_hz} Hz is {width_hz:.1} Hz wide, but its envelope spectrum only reaches its width and {name} is searched up to {searched_hz:.1} Hz: widen the band to at least {searched_hz:.1} Hz")]
    BandNarrowerThanFault { lo_hz: f64, hi_hz: f64, width_hz: f64, name: &'static str, searched_hz: f64 },
    #[error("{name} = {value} Hz: fault frequencies must be finite and > 0")]
    InvalidFault { name: &'static str, value: f64 },
    #[error("{name} is searched up to {searched_hz:.1} Hz, at or above the Nyquist frequency {nyquist_hz} Hz of fs = {fs} Hz: sample above {needed_fs:.0} Hz (the envelope band must also be wider than that)")]
    FaultAboveNyquist { name: &'static str, searched_hz: f64, nyquist_hz: f64, fs: f64, needed_fs: f64 },
    #[error("{name} needs a demodulation band at least {needed_hz:.1} Hz wide (to show it, its second harmonic and shaft sidebands) but fs/2 is {nyquist_hz} Hz: sample faster, or give a fixed band (--band LO:HI) at least {min_hz:.1} Hz wide")]
    NoBandWideEnough { name: &'static str, needed_hz: f64, nyquist_hz: f64, min_hz: f64 },
    #[error("the record lasts {duration_s:.4} s ({len} samples at {fs} Hz, bins of {df_hz:.3} Hz): too short to resolve the shaft frequency {shaft_hz:.3} Hz and its cage frequency FTF {ftf_hz:.3} Hz; it needs at least {needed_s:.4} s ({needed_len} samples), four periods of the slower one")]
    RecordTooShort { duration_s: f64, len: usize, fs: f64, df_hz: f64, shaft_hz: f64, ftf_hz: f64, needed_s: f64, needed_len: usize },
    #[error("the demodulated band {lo_hz:.1}:{hi_hz:.1} Hz holds no energy (the signal has none there)")]
    EmptyBand { lo_hz: f64, hi_hz: f64 },
    #[error("{got} fault-frequency sets for {rows} signals: give 0 (no bearing), 1 (shared) or one per signal")]
    FaultCount { got: usize, rows: usize },
    #[error("invalid configuration: {0}")]
    Config(String),
}

pub(super) fn validate_config(c: &EnvelopeConfig) -> Result<(), EnvelopeError> {
    let bad = |m: String| Err(EnvelopeError::Config(m));
    if !(c.search_window > 0.0 && c.search_window <= 0.5) {
        return bad(format!("search window {} must be in (0, 0.5] (relative; 0.15 = ±15 %)", c.search_window));
    }
    if !(1..=20).contains(&c.harmonics) {
        return bad(format!("harmonics {} must be in 1..=20", c.harmonics));
    }
    if c.sidebands > 4 {
        return bad(format!("sidebands {} must be in 0..=4", c.sidebands));
    }
    if !(c.false_alarm > 0.0 && c.false_alarm < 0.5) {
        return bad(format!("false-alarm probability {} must be in (0, 0.5)", c.false_alarm));
    }
    if !(c.min_score.is_finite() && c.min_score >= 0.0) {
        return bad(format!("minimum score {} must be finite and ≥ 0", c.min_score));
    }
    if !(c.min_second_score.is_finite() && c.min_second_score >= 0.0) {
        return bad(format!("minimum second-family score {} must be finite and ≥ 0", c.min_second_score));
    }
    if let Some(m) = c.min_band_hz {
        if !(m.is_finite() && m > 0.0) {
            return bad(format!("minimum band {m} Hz must be finite and > 0"));
        }
    }
    Ok(())
}
