//! BPFs from the simulated housing acceleration, as an accelerometer would
//! give them: the envelope analysis of `signal::envelope` on the housing
//! signal, searched near the kinematic frequencies (MODEL.md §7).

use serde::Serialize;

use crate::bearing::Geometry;
use crate::config::Case;
use crate::signal::envelope::{analyze_signal, EnvelopeConfig, FaultFrequencies};

/// Envelope-spectrum results of a run (null where a line was not found).
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct EnvelopeSummary {
    pub bpfo_hz_envelope: Option<f64>,
    pub bpfi_hz_envelope: Option<f64>,
    pub bsf_hz_envelope: Option<f64>,
    /// Eq. 23 with the envelope peak as f_d.
    pub bpfo_envelope_relative_error_percent: Option<f64>,
    pub bpfi_envelope_relative_error_percent: Option<f64>,
    pub envelope_diagnosis: Option<String>,
    pub envelope_band_hz: Option<[f64; 2]>,
    /// Which housing axis was analysed (the one with more RMS).
    pub envelope_channel: Option<String>,
    /// Why there is no envelope result, when there is none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub envelope_error: Option<String>,
}

fn summary(r: Result<crate::signal::envelope::Report, crate::signal::envelope::EnvelopeError>, faults: &FaultFrequencies, channel: &str) -> EnvelopeSummary {
    match r {
        Ok(r) => {
            let rel = |f: Option<f64>, k: f64| f.map(|f| (f - k) / k * 100.0);
            EnvelopeSummary {
                bpfo_hz_envelope: r.bpfo_hz(),
                bpfi_hz_envelope: r.bpfi_hz(),
                bsf_hz_envelope: r.bsf_hz(),
                bpfo_envelope_relative_error_percent: rel(r.bpfo_hz(), faults.bpfo_hz),
                bpfi_envelope_relative_error_percent: rel(r.bpfi_hz(), faults.bpfi_hz),
                envelope_diagnosis: Some(r.diagnosis.to_string()),
                envelope_band_hz: Some(r.band_hz),
                envelope_channel: Some(channel.into()),
                envelope_error: None,
            }
        }
        Err(e) => EnvelopeSummary { envelope_error: Some(e.to_string()), ..Default::default() },
    }
}

fn stronger<'a>(y: &'a [f64], z: &'a [f64]) -> (&'a [f64], &'static str) {
    let power = |s: &[f64]| s.iter().map(|v| v * v).sum::<f64>();
    if power(z) > power(y) {
        (z, "z")
    } else {
        (y, "y")
    }
}

/// A batch of runs with records of one length and rate: one analyzer (its
/// FFT plans made once) for all, signals in parallel.
pub fn envelope_batch(cases: &[&Case], signals: &[(&[f64], &[f64])]) -> Vec<EnvelopeSummary> {
    let Some(first) = cases.first() else { return Vec::new() };
    let len = signals[0].0.len();
    let picked: Vec<(&[f64], &'static str)> = signals.iter().map(|(y, z)| stronger(y, z)).collect();
    let faults: Result<Vec<FaultFrequencies>, String> = cases
        .iter()
        .map(|c| Geometry::from_config(&c.bearing).map(|g| FaultFrequencies::from_geometry(&g, c.shaft_hz())).map_err(|e| e.to_string()))
        .collect();
    let analyzer = crate::signal::envelope::Analyzer::new(len, first.simulation.output_rate_hz, EnvelopeConfig::default());
    match (faults, analyzer) {
        (Ok(f), Ok(a)) if signals.iter().all(|(y, _)| y.len() == len) => {
            let rows: Vec<&[f64]> = picked.iter().map(|p| p.0).collect();
            a.analyze_batch(&rows, &f).into_iter().zip(&f).zip(&picked).map(|((r, f), p)| summary(r, f, p.1)).collect()
        }
        _ => cases.iter().zip(signals).map(|(c, (y, z))| envelope(c, y, z)).collect(),
    }
}

/// Analyses the stronger housing axis of a run of `case`.
pub fn envelope(case: &Case, y: &[f64], z: &[f64]) -> EnvelopeSummary {
    let (x, channel) = stronger(y, z);
    let g = match Geometry::from_config(&case.bearing) {
        Ok(g) => g,
        Err(e) => return EnvelopeSummary { envelope_error: Some(e.to_string()), ..Default::default() },
    };
    let faults = FaultFrequencies::from_geometry(&g, case.shaft_hz());
    summary(analyze_signal(x, case.simulation.output_rate_hz, &faults, EnvelopeConfig::default()), &faults, channel)
}
