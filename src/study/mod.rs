//! Studies: parametric sweeps and Monte Carlo uncertainty of BPFs, run in
//! resumable, shardable chunks on the ensemble; results as CSV/Parquet,
//! summary statistics and plots.

pub mod design;
pub mod plots;
pub mod run;
pub mod spec;
pub mod summary;

pub use design::Design;
pub use crate::store::shard_from;
pub use run::{merge, run, Options, Outcome};
pub use spec::{StudyError, StudySpec};

/// What aggregation needs to know of a study (kept in its manifest).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Meta {
    pub name: Option<String>,
    pub sweep_keys: Vec<String>,
    pub points: Vec<Vec<toml::Value>>,
    pub samples: usize,
}

impl Meta {
    pub fn of(d: &Design) -> Self {
        Meta { name: d.spec.study.name.clone(), sweep_keys: d.sweep_keys().to_vec(), points: d.points().to_vec(), samples: d.samples() }
    }
}
