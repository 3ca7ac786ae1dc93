//! Ensembles: many bearing variants advanced in lockstep by the WGSL
//! kernels (on a GPU or on a CPU Vulkan device such as lavapipe) or by their
//! CPU twin, with results comparable key by key with `simulate`.

pub mod engine;
pub mod plan;
pub mod run;
pub mod variant;

pub use engine::{CpuTwin, Engine, EngineError};
pub use plan::Plan;
pub use run::{run_chunk, VariantResult};
pub use variant::Variant;
