//! BPFs from the simulated housing acceleration, as an accelerometer would
//! give them: the envelope analysis of `signal::envelope` on the housing
//! signal (docs/model.md §7), searched around the run's own dynamic BPFs.
//!
//! The model knows where its lines are: BPFO and BPFI from the balls' mean
//! orbit speed, the ball-spall strike rate (2 × BSF, the ball's spin
//! relative to the cage) from the spall's impacts, FTF from the cage speed.
//! Each is searched within a few of its predicted scatters (see
//! [`model_lines`]) plus the spectrum's resolution, not ±15 % around the
//! kinematic value: a narrow window leaves no room for another fault's
//! line or for noise to pass as the fault.

use serde::Serialize;

use crate::bearing::Geometry;
use crate::config::{Case, DefectRace};
use crate::signal::config::{EnvelopeConfig, EnvelopeError, FaultFrequencies};
use crate::signal::envelope::{Analyzer, ModelLines, Predicted, Report};
use crate::sim::Summary;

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
    /// Every fault family the envelope spectrum shows, strongest first.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub envelope_detected: Option<Vec<String>>,
    pub envelope_band_hz: Option<[f64; 2]>,
    /// Which housing axis was analysed (the one with more RMS).
    pub envelope_channel: Option<String>,
    /// `model` (windows around the run's dynamic BPFs) or `kinematic`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub envelope_search: Option<String>,
    /// Why there is no envelope result, when there is none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub envelope_error: Option<String>,
}

fn summary(r: Result<Report, EnvelopeError>, faults: &FaultFrequencies, channel: &str) -> EnvelopeSummary {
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
                envelope_detected: Some(r.detected.iter().map(|f| f.name().to_string()).collect()),
                envelope_band_hz: Some(r.band_hz),
                envelope_channel: Some(channel.into()),
                envelope_search: r.search.map(|s| serde_json::to_value(s.source).ok().and_then(|v| v.as_str().map(String::from)).unwrap_or_default()),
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

/// 1 σ of the difference between a spalled ball's strike rate on one race
/// and the balls' mean spin / 2π, relative (measured on the Table-1 bearing:
/// 0.02 %, 0.10 % and 0.15 % at 3000, 9000 and 15,000 r/min).
pub const SPIN_TO_STRIKE: f64 = 1e-3;

/// The lines a run's dynamic model predicts, with their scatter (1 σ) in
/// an envelope spectrum of its record:
/// - BPFO, BPFI: from the mean orbit speed; scatter from the cage speed's
///   oscillation and the balls' spread of orbit speeds (relative), the
///   spread of the impact spacings over √impacts, and the difference
///   between the impacts' mean rate and the orbit-speed BPF of a spall on
///   that race, where that spall is struck on every pass;
/// - BSF: the period of a spalled ball's strikes on one race, scattered by
///   its spread over √impacts; without a ball spall, the balls' mean spin /
///   2π, scattered by their spread and [`SPIN_TO_STRIKE`]; absent where
///   neither is known (the f32 paths without a ball spall: searched
///   kinematically);
/// - FTF: the cage speed / 2π, scattered by its oscillation.
///
/// A term that is not known (the f32 kernels do not sample the cage speed)
/// counts zero; the window adds the spectrum's resolution in any case.
pub fn model_lines(case: &Case, s: &Summary) -> ModelLines {
    serde_json::to_value(s).ok().and_then(|v| model_lines_from_json(case, &v)).unwrap_or_default()
}

/// As [`model_lines`], from a run's `summary.json` (what `simulate --out`
/// writes); `None` if it lacks the dynamic BPFs.
pub fn model_lines_from_json(case: &Case, s: &serde_json::Value) -> Option<ModelLines> {
    let num = |v: &serde_json::Value, k: &str| v.get(k).and_then(|x| x.as_f64()).unwrap_or(f64::NAN);
    let finite = |v: f64| if v.is_finite() { v } else { 0.0 };
    let (bpfo_dyn, bpfi_dyn) = (num(s, "bpfo_hz_dynamic"), num(s, "bpfi_hz_dynamic"));
    if !(bpfo_dyn.is_finite() && bpfi_dyn.is_finite()) {
        return None;
    }
    let cage = num(s, "cage_speed_rad_s").abs().max(f64::MIN_POSITIVE);
    let rel_cage = finite(num(s, "cage_speed_oscillation_rad_s") / cage);
    let rel_orbit = finite(num(s, "ball_orbit_speed_spread_rad_s") / num(s, "ball_orbit_speed_rad_s").abs().max(f64::MIN_POSITIVE));
    let defects: Vec<DefectRace> = case.active_defects().map(|d| d.race).collect();
    // The impact statistics of the defect on `race`, if it struck twice.
    let stats_of = |race: DefectRace| -> Option<&serde_json::Value> {
        s.get("impacts")?.as_array()?.iter().find(|i| {
            let d = i.get("defect").and_then(|d| d.as_u64()).map(|d| d as usize);
            d.and_then(|d| defects.get(d)) == Some(&race) && num(i, "impacts") >= 2.0
        })
    };
    // (impacts, spacing spread relative, mean rate) of the defect on `race`.
    let impacts_on = |race: DefectRace| stats_of(race).map(|i| (num(i, "impacts"), finite(num(i, "spacing_std_percent") / 100.0), num(i, "impact_rate_hz")));
    let predicted = |hz: f64, race: DefectRace| {
        let mut var = (rel_cage * rel_cage + rel_orbit * rel_orbit) * hz * hz;
        // Only a spall struck on every pass (its impacts' rate within the
        // kinematic search window of the BPF) scatters the line by its
        // spacings; one struck on some passes only (an inner spall turning
        // through a radial load zone) leaves the line at the pass rate, its
        // spacings measuring which passes strike.
        let every_pass = |rate: f64| (rate / hz - 1.0).abs() <= EnvelopeConfig::default().search_window;
        if let Some((n, spread, rate)) = impacts_on(race).filter(|i| every_pass(i.2)) {
            let spread = spread * hz / n.sqrt();
            let offset = finite(rate - hz);
            var += spread * spread + offset * offset;
        }
        (hz.is_finite() && hz > 0.0).then(|| Predicted { hz, scatter_hz: var.sqrt() })
    };
    // A spalled ball strikes a race once per spin relative to the cage, but
    // not on every spin (its spall's track may pass beside the contact for
    // a while): the line is at the strikes' period on one race, not at half
    // their mean rate.
    let bsf = stats_of(DefectRace::Ball).and_then(|i| {
        let n = num(i, "impacts");
        let hz = 1.0 / num(i, "same_ball_period_s");
        let spread = finite(num(i, "same_ball_period_std_percent") / 100.0);
        (hz.is_finite() && hz > 0.0).then(|| Predicted { hz, scatter_hz: spread * hz / n.sqrt() })
    });
    // Without a ball spall, the balls' own spin (any one ball may carry
    // it): their spread, and the difference between a spalled ball's strike
    // period and the mean spin (up to 0.15 % at 3000-15,000 r/min: the spin
    // axis wanders), SPIN_TO_STRIKE of BSF.
    let bsf = bsf.or_else(|| {
        let hz = num(s, "bsf_hz_dynamic");
        let spread = finite(num(s, "bsf_hz_dynamic_spread"));
        (hz.is_finite() && hz > 0.0).then(|| Predicted { hz, scatter_hz: spread.hypot(SPIN_TO_STRIKE * hz) })
    });
    let ftf_hz = cage / std::f64::consts::TAU;
    Some(ModelLines {
        bpfo: predicted(bpfo_dyn, DefectRace::Outer),
        bpfi: predicted(bpfi_dyn, DefectRace::Inner),
        bsf,
        ftf: Some(Predicted { hz: ftf_hz, scatter_hz: rel_cage * ftf_hz }),
    })
}

fn kinematic(case: &Case) -> Result<FaultFrequencies, String> {
    Geometry::from_config(&case.bearing).map(|g| FaultFrequencies::from_geometry(&g, case.shaft_hz())).map_err(|e| e.to_string())
}

/// A batch of runs with records of one length and rate: one analyzer (its
/// FFT plans made once) for all, signals in parallel; each searched around
/// its own run's dynamic BPFs when its summary is given.
pub fn envelope_batch_model(cases: &[&Case], summaries: &[Option<&Summary>], signals: &[(&[f64], &[f64])]) -> Vec<EnvelopeSummary> {
    let Some(first) = cases.first() else { return Vec::new() };
    let len = signals[0].0.len();
    let picked: Vec<(&[f64], &'static str)> = signals.iter().map(|(y, z)| stronger(y, z)).collect();
    let faults: Result<Vec<FaultFrequencies>, String> = cases.iter().map(|c| kinematic(c)).collect();
    let analyzer = Analyzer::new(len, first.simulation.output_rate_hz, EnvelopeConfig::default());
    let same_rate = cases.iter().all(|c| c.simulation.output_rate_hz == first.simulation.output_rate_hz);
    match (faults, analyzer) {
        (Ok(f), Ok(a)) if same_rate && signals.iter().all(|(y, _)| y.len() == len) => {
            let targets: Vec<(FaultFrequencies, Option<ModelLines>)> =
                f.iter().zip(cases).zip(summaries).map(|((f, c), s)| (*f, s.map(|s| model_lines(c, s)))).collect();
            let rows: Vec<&[f64]> = picked.iter().map(|p| p.0).collect();
            a.analyze_batch_model(&rows, &targets).into_iter().zip(&f).zip(&picked).map(|((r, f), p)| summary(r, f, p.1)).collect()
        }
        _ => cases.iter().zip(summaries).zip(signals).map(|((c, s), (y, z))| envelope_model(c, *s, y, z)).collect(),
    }
}

/// As [`envelope_batch_model`], searching kinematically (no summaries).
pub fn envelope_batch(cases: &[&Case], signals: &[(&[f64], &[f64])]) -> Vec<EnvelopeSummary> {
    envelope_batch_model(cases, &vec![None; cases.len()], signals)
}

/// Analyses the stronger housing axis of a run of `case`, around the run's
/// dynamic BPFs when its summary is given.
pub fn envelope_model(case: &Case, run: Option<&Summary>, y: &[f64], z: &[f64]) -> EnvelopeSummary {
    let (x, channel) = stronger(y, z);
    let faults = match kinematic(case) {
        Ok(f) => f,
        Err(e) => return EnvelopeSummary { envelope_error: Some(e), ..Default::default() },
    };
    let r = Analyzer::new(x.len(), case.simulation.output_rate_hz, EnvelopeConfig::default()).and_then(|a| match run {
        Some(s) => a.analyze_model(x, &faults, &model_lines(case, s)),
        None => a.analyze(x, &faults),
    });
    summary(r, &faults, channel)
}

/// Analyses the stronger housing axis of a run of `case` (kinematic search).
pub fn envelope(case: &Case, y: &[f64], z: &[f64]) -> EnvelopeSummary {
    envelope_model(case, None, y, z)
}
