//! The vocabulary of an envelope analysis's result: located lines, scores,
//! the diagnosis and the squared envelope spectrum itself.

use serde::Serialize;

pub use super::diagnosis::{Diagnosis, Fault};
use super::search::Search;

/// One located spectral line of the report.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Peak {
    /// BPFO, BPFI, BSF (its harmonic 2 is 2×BSF), FTF, shaft; sidebands as
    /// `BPFI-1xshaft`, `BSF+1xFTF`; `line` for unlabelled lines (no bearing).
    pub label: String,
    pub harmonic: u32,
    /// Sideband order: 0 for the carrier, ±m for ±m × the modulation.
    pub sideband: i32,
    pub freq_hz: f64,
    /// Where the search expected it: h × the search window's expected value
    /// (kinematic, or the model's prediction) ± sidebands; null for unlabelled lines.
    pub expected_hz: Option<f64>,
    /// Amplitude of the line in the squared envelope (signal units²;
    /// dimensionless when whitened).
    pub amplitude: f64,
    /// Peak over the local noise floor, dB.
    pub snr_db: f64,
    /// Above the significance level for the bins searched.
    pub significant: bool,
    /// Set when another fault's harmonic explains this line better (its
    /// fundamental deviates less from its expected value); the line then
    /// counts for that fault only.
    pub explained_by: Option<Fault>,
    /// The line sits on a harmonic of the shaft speed and is not counted
    /// for the fault (kinematic search only).
    pub at_shaft_harmonic: bool,
}

/// Per-fault scores: dB above the significance level, summed over the
/// family's harmonics plus half its sidebands; 0 means nothing beyond chance.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct FaultScores {
    pub outer: f64,
    pub inner: f64,
    pub ball: f64,
}

/// A located fundamental.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Located {
    pub freq_hz: f64,
    /// The search window's expected value (kinematic, or the model's prediction).
    pub expected_hz: f64,
    /// The search window [lo, hi] of the fundamental, Hz.
    pub window_hz: [f64; 2],
    /// freq / expected − 1.
    pub deviation: f64,
    pub snr_db: f64,
    pub significant: bool,
}

/// The fundamentals located in their search windows.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct LocatedFrequencies {
    pub bpfo: Located,
    pub bpfi: Located,
    /// BSF, located from BSF and 2×BSF together.
    pub bsf: Located,
    pub ftf: Option<Located>,
    pub shaft: Option<Located>,
}

/// The analysis of one signal.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub band_hz: [f64; 2],
    /// `fixed`; `targeted` (the band of the 1/3-binary tree whose envelope
    /// spectrum shows a fault family best, when fault frequencies are given);
    /// `kurtogram` (the most impulsive band, without them).
    pub band_source: &'static str,
    /// Tree level (log2 of the band count) when the band is automatic.
    pub kurtogram_level: Option<f64>,
    /// Spectral kurtosis of the demodulated band (0 for Gaussian noise).
    pub kurtosis: f64,
    pub whitened: bool,
    /// SES bin spacing fs/N, Hz.
    pub resolution_hz: f64,
    pub peaks: Vec<Peak>,
    /// `None` without fault frequencies.
    pub fault_scores: Option<FaultScores>,
    /// The strongest family present, or none.
    pub diagnosis: Diagnosis,
    /// Every family present (scoring at least the threshold), strongest
    /// first: two faults at once show two.
    pub detected: Vec<Fault>,
    pub evidence: Vec<String>,
    pub located: Option<LocatedFrequencies>,
    /// The search windows used (absent without fault frequencies).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub search: Option<Search>,
    /// Share of the squared envelope's samples clipped (above 20 times the median sample).
    pub clipped_fraction: f64,
}

impl Report {
    fn significant(l: Option<Located>) -> Option<f64> {
        l.filter(|l| l.significant).map(|l| l.freq_hz)
    }
    /// The located BPFO, if its line is significant (`bpfo_hz_envelope`).
    pub fn bpfo_hz(&self) -> Option<f64> {
        Self::significant(self.located.map(|l| l.bpfo))
    }
    /// The located BPFI, if significant.
    pub fn bpfi_hz(&self) -> Option<f64> {
        Self::significant(self.located.map(|l| l.bpfi))
    }
    /// The located BSF, if BSF or 2×BSF is significant.
    pub fn bsf_hz(&self) -> Option<f64> {
        Self::significant(self.located.map(|l| l.bsf))
    }
    /// The located FTF, if significant.
    pub fn ftf_hz(&self) -> Option<f64> {
        Self::significant(self.located.and_then(|l| l.ftf))
    }
}

/// The squared envelope spectrum, for plots and files: amplitude per bin
/// from 0 Hz, in the squared envelope's units (signal units², or
/// dimensionless when whitened).
#[derive(Clone, Debug)]
pub struct EnvelopeSpectrum {
    pub df_hz: f64,
    pub amplitude: Vec<f64>,
}

impl EnvelopeSpectrum {
    pub fn frequencies(&self) -> impl Iterator<Item = f64> + '_ {
        (0..self.amplitude.len()).map(|j| j as f64 * self.df_hz)
    }
}

