//! Training data for fault-diagnosis classifiers: labelled, physically
//! simulated vibration examples (`ballpass dataset`).

pub mod build;
pub mod check;
pub mod error;
pub mod run;
pub mod sensor;
pub mod shortcut;
pub mod spec;

pub use build::{Build, Example};
pub use error::DatasetError;
pub use run::{merge, run, Options, Outcome, Progress};
pub use spec::{DatasetFile, DatasetSpec};
