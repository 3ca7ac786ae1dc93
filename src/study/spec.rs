//! The study file (a contract: extend it, rename nothing).
//!
//! ```toml
//! [study]
//! base = "case.toml"            # a case file, relative to the study file; or preset = "niu2015"
//! samples = 1024                # Monte Carlo variants (per sweep point, when both are given)
//! seed = 7
//! [overrides]                   # optional: "section.key" = value applied to the base case
//! "defect.race" = "outer"
//! [[sweep]]
//! key = "operating.shaft_rpm"
//! values = [3000, 6000, 10000, 15000]     # or: from = 3000, to = 15000, steps = 5
//! [[random]]
//! key = "traction.mu_inf"
//! distribution = "uniform"      # uniform: low, high | normal: mean, std | truncnormal: mean, std, low, high
//! low = 0.02                    # lognormal: median, sigma | choice: values
//! high = 0.08
//! ```

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

pub use crate::design::{Random, Sweep};

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StudySpec {
    pub study: StudySection,
    #[serde(default)]
    pub overrides: toml::Table,
    #[serde(default)]
    pub sweep: Vec<Sweep>,
    #[serde(default)]
    pub random: Vec<Random>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StudySection {
    /// A case file, relative to the study file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<String>,
    /// Or a preset.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    /// Monte Carlo variants (per sweep point when there are sweeps).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub samples: Option<usize>,
    #[serde(default)]
    pub seed: u64,
    /// A title for plots and reports.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Variants per chunk: the unit of resuming, sharding and read-back.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub chunk: Option<usize>,
}

#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    #[error("cannot read {path}: {message}")]
    Io { path: String, message: String },
    #[error("{path}: {message}")]
    Parse { path: String, message: String },
    #[error("{0}")]
    Invalid(String),
    #[error(transparent)]
    Case(#[from] crate::config::CaseError),
    #[error(transparent)]
    Design(#[from] crate::design::DesignError),
    #[error(transparent)]
    Store(#[from] crate::store::StoreError),
}

impl StudySpec {
    pub fn load(path: &Path) -> Result<(Self, String), StudyError> {
        let text = std::fs::read_to_string(path).map_err(|e| StudyError::Io { path: path.display().to_string(), message: e.to_string() })?;
        let spec: StudySpec = toml::from_str(&text).map_err(|e| StudyError::Parse { path: path.display().to_string(), message: e.to_string() })?;
        Ok((spec, text))
    }

    /// The base case file, resolved against the study file's folder.
    pub fn base_path(&self, study_file: &Path) -> Option<PathBuf> {
        self.study.base.as_ref().map(|b| {
            let p = Path::new(b);
            if p.is_absolute() {
                p.to_path_buf()
            } else {
                study_file.parent().unwrap_or(Path::new(".")).join(p)
            }
        })
    }
}
