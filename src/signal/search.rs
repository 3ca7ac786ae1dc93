//! Where the analysis looks for each fault's fundamental.
//!
//! Without a model, a fundamental is searched within a relative window
//! around its kinematic value (±15 % by default: skidding moves real lines
//! by up to ~14 %). When the case is known, the dynamic model predicts the
//! line itself — BPFO and BPFI from the balls' orbit speeds, the ball-spall
//! strike rate 2 × BSF from the spall's impacts — and how much the located
//! line can scatter around that prediction; the window is then a few of
//! those scatters wide, plus the spectrum's resolution (a line is located
//! within a bin of where it is). A narrower window means fewer places for
//! noise to mimic a line, and no other fault's line inside it: a 6000 r/min
//! outer-race train can no longer pass for 2 × BSF.

use serde::Serialize;

use super::config::FaultFrequencies;
use super::line::Line;

/// Search range of one fundamental, Hz.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Window {
    /// The value expected: kinematic, or the model's prediction.
    pub expected_hz: f64,
    pub lo_hz: f64,
    pub hi_hz: f64,
}

impl Window {
    /// `expected` ± `rel` × `expected`.
    pub fn relative(expected_hz: f64, rel: f64) -> Self {
        Window { expected_hz, lo_hz: expected_hz * (1.0 - rel), hi_hz: expected_hz * (1.0 + rel) }
    }
    /// `expected` ± `half_width_hz`, never below a tenth of `expected`.
    pub fn around(expected_hz: f64, half_width_hz: f64) -> Self {
        Window { expected_hz, lo_hz: (expected_hz - half_width_hz).max(0.1 * expected_hz), hi_hz: expected_hz + half_width_hz }
    }
    pub fn contains(&self, f: f64) -> bool {
        f >= self.lo_hz && f <= self.hi_hz
    }
    /// The window of harmonic `h` (every bound scales with h).
    pub fn times(&self, h: f64) -> Self {
        Window { expected_hz: h * self.expected_hz, lo_hz: h * self.lo_hz, hi_hz: h * self.hi_hz }
    }
}

/// Where the model comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SearchSource {
    /// Relative windows around the kinematic frequencies.
    Kinematic,
    /// Windows around the dynamic model's predictions, sized by their scatter.
    Model,
}

/// The search windows of one analysis.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Search {
    pub bpfo: Window,
    pub bpfi: Window,
    /// BSF, the ball spin frequency (a ball defect strikes at 2 × BSF).
    pub bsf: Window,
    pub ftf: Window,
    /// The shaft speed is known: its window is a few bins.
    pub shaft: Window,
    pub source: SearchSource,
    /// The model's cage line, when it predicts one: the spacing of a ball
    /// fault's ±FTF sidebands, known better than a short record's bins show it.
    pub ftf_predicted: Option<Predicted>,
}

/// One line the model predicts: its frequency and the 1-σ scatter of the
/// line an envelope spectrum of the record would show around it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Predicted {
    pub hz: f64,
    pub scatter_hz: f64,
}

/// What the dynamic model predicts for a record (missing entries are
/// searched kinematically).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct ModelLines {
    pub bpfo: Option<Predicted>,
    pub bpfi: Option<Predicted>,
    /// The ball spin frequency BSF: half the ball-spall strike rate.
    pub bsf: Option<Predicted>,
    /// The cage speed / 2π.
    pub ftf: Option<Predicted>,
}

/// Windows around model predictions: this many scatters either side…
pub const MODEL_SIGMAS: f64 = 4.0;
/// …plus this many bins (a line is located within a bin of where it is;
/// two more keep its skirt inside).
pub const MODEL_BINS: f64 = 3.0;
/// The shaft line is searched within this many bins of the shaft speed.
pub const SHAFT_BINS: f64 = 3.0;
/// The cage slips like the balls: FTF's kinematic window.
pub const FTF_WINDOW: f64 = 0.15;

impl Search {
    /// ± `rel` around every kinematic frequency; the shaft within a few bins.
    pub fn kinematic(f: &FaultFrequencies, rel: f64, resolution_hz: f64) -> Self {
        Search {
            bpfo: Window::relative(f.bpfo_hz, rel),
            bpfi: Window::relative(f.bpfi_hz, rel),
            bsf: Window::relative(f.bsf_hz, rel),
            ftf: Window::relative(f.ftf_hz, rel.max(FTF_WINDOW)),
            shaft: Window::around(f.shaft_hz, SHAFT_BINS * resolution_hz),
            source: SearchSource::Kinematic,
            ftf_predicted: None,
        }
    }

    /// Around the model's predictions where it has them (± 4 σ + 3 bins),
    /// kinematic (± `rel`) where it has not.
    pub fn model(f: &FaultFrequencies, lines: &ModelLines, rel: f64, resolution_hz: f64) -> Self {
        let mut s = Self::kinematic(f, rel, resolution_hz);
        let w = |p: &Predicted| Window::around(p.hz, MODEL_SIGMAS * p.scatter_hz + MODEL_BINS * resolution_hz);
        if let Some(p) = &lines.bpfo {
            s.bpfo = w(p);
        }
        if let Some(p) = &lines.bpfi {
            s.bpfi = w(p);
        }
        if let Some(p) = &lines.bsf {
            // A BSF line is located from 2 × BSF as well: its bin counts half.
            s.bsf = Window::around(p.hz, MODEL_SIGMAS * p.scatter_hz + 0.5 * MODEL_BINS * resolution_hz);
        }
        if let Some(p) = &lines.ftf {
            s.ftf = w(p);
            s.ftf_predicted = Some(*p);
        }
        s.source = SearchSource::Model;
        s
    }

    /// The spacing of a ball fault's sidebands and the bins either side of
    /// each where they are looked for: the model's FTF when it predicts one
    /// (a line located near it in a short record may be another's, a shaft
    /// harmonic's or an inner race's sideband); else the located FTF line
    /// when it is significant; else the expected FTF, a few per cent wide.
    pub(crate) fn ball_modulation(&self, located: Option<&Line>, df: f64) -> (f64, usize) {
        match (self.ftf_predicted, located) {
            (Some(p), _) => (p.hz, (2.0 + MODEL_SIGMAS * p.scatter_hz / df).round() as usize),
            (None, Some(l)) if l.significant() => (l.freq_hz, 2),
            _ => (self.ftf.expected_hz, 2 + (0.05 * self.ftf.expected_hz / df).ceil() as usize),
        }
    }

    /// The highest fundamental searched (BPFO, BPFI or 2 × BSF) and its upper bound.
    pub fn highest(&self) -> (&'static str, f64) {
        [("BPFO", self.bpfo.hi_hz), ("BPFI", self.bpfi.hi_hz), ("2xBSF", 2.0 * self.bsf.hi_hz)]
            .into_iter()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .expect("three entries")
    }
}
