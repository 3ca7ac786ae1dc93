//! Training data for fault-diagnosis classifiers: labelled, physically
//! simulated vibration examples (`ballpass dataset`).

pub mod build;
pub mod run;
pub mod sensor;
pub mod spec;

pub use build::{Build, Example};
pub use run::{merge, run, Options, Outcome};
pub use spec::{DatasetFile, DatasetSpec};
