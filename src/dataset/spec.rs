//! The dataset file (a contract: extend it, rename nothing).
//!
//! ```toml
//! [dataset]
//! bearing = "niu2015"                    # a preset or a bearing file
//! classes = ["healthy", "outer", "inner", "ball"]
//! examples_per_class = 100               # simulations per class
//! seed = 1
//! sampling_rate_hz = 25600
//! segment_samples = 4096
//! segments_per_example = 4
//! splits = { train = 0.7, validation = 0.15, test = 0.15 }
//! [dataset.ranges]                       # "section.key" = [low, high], drawn uniformly per example
//! "operating.shaft_rpm" = [1800, 6000]
//! "operating.axial_load_n" = [500, 2000]
//! "defect.width_m" = [0.3e-3, 2.0e-3]
//! [dataset.noise]
//! snr_db = [0, 20]
//! [dataset.simulation]                   # overrides of the case's [simulation]
//! duration_s = 0.5
//! settle_s = 0.1
//! ```

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DatasetFile {
    pub dataset: DatasetSpec,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DatasetSpec {
    /// A preset or a case/bearing TOML file (relative to the dataset file).
    pub bearing: String,
    /// `healthy`, `outer`, `inner`, `ball`, or combinations such as `outer+inner`.
    pub classes: Vec<String>,
    pub examples_per_class: usize,
    #[serde(default)]
    pub seed: u64,
    pub sampling_rate_hz: f64,
    pub segment_samples: usize,
    #[serde(default = "one")]
    pub segments_per_example: usize,
    #[serde(default = "default_splits")]
    pub splits: BTreeMap<String, f64>,
    /// "section.key" = [low, high], drawn uniformly per example.
    #[serde(default)]
    pub ranges: BTreeMap<String, [f64; 2]>,
    /// "section.key" = [a, b, …], one drawn uniformly per example.
    #[serde(default)]
    pub choices: BTreeMap<String, Vec<toml::Value>>,
    #[serde(default)]
    pub noise: Noise,
    #[serde(default)]
    pub sensor: Sensor,
    /// Manufacturing scatter within a tolerance class.
    #[serde(default)]
    pub scatter: Scatter,
    /// Overrides of the case's [simulation].
    #[serde(default)]
    pub simulation: toml::Table,
    /// Other case overrides applied to every example ("section.key" = value).
    #[serde(default)]
    pub overrides: toml::Table,
    /// Simulations per chunk: the unit of resuming and sharding.
    #[serde(default)]
    pub chunk: Option<usize>,
}

fn one() -> usize {
    1
}

fn default_splits() -> BTreeMap<String, f64> {
    [("train".to_string(), 0.7), ("validation".to_string(), 0.15), ("test".to_string(), 0.15)].into_iter().collect()
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct Noise {
    /// Additive white noise at an SNR drawn uniformly from [low, high] dB
    /// (relative to the example's signal RMS); absent: no noise.
    #[serde(default)]
    pub snr_db: Option<[f64; 2]>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Sensor {
    /// The housing axis the accelerometer measures: "y" or "z".
    pub axis: String,
    /// Mounted resonance of the sensor / transfer path (a second-order
    /// low-pass with this natural frequency), absent: flat.
    pub resonance_hz: Option<f64>,
    pub damping_ratio: f64,
    /// Output per m/s² (e.g. 0.0102 for 100 mV/g in volts).
    pub gain: f64,
}

impl Default for Sensor {
    fn default() -> Self {
        Self { axis: "y".into(), resonance_hz: None, damping_ratio: 0.05, gain: 1.0 }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct Scatter {
    /// Standard deviation of each ball's diameter (normal, per ball), m.
    #[serde(default)]
    pub ball_diameter_std_m: Option<f64>,
}
