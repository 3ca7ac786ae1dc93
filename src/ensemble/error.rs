//! What can go wrong choosing a backend and driving an ensemble.

use crate::gpu::GpuError;
use crate::kernel::EngineError;

#[derive(Debug, thiserror::Error)]
pub enum EnsembleError {
    #[error("an ensemble needs at least one variant")]
    Empty,
    #[error("simulation.{key} differs in variant {index} ({value} vs {first}): the variants of an ensemble advance in lockstep")]
    Lockstep { key: &'static str, index: usize, value: f64, first: f64 },
    /// The schedule cannot be laid out (too many steps for the f32 ensemble).
    #[error("{0}")]
    Plan(String),
    #[error("BALLPASS_BACKEND = {0:?} is not one of auto, gpu, cpu, cpu-f32")]
    BackendVariable(String),
    #[error("backend gpu: no GPU or CPU Vulkan adapter found (install mesa-vulkan-drivers for lavapipe, or use --backend cpu)")]
    NoAdapter,
    #[error("{adapter}: the compensated arithmetic self-test failed (Kahan {compensated} vs exact {exact}, plain {plain}): its compiler drops compensation terms")]
    SelfTest { adapter: String, compensated: f32, exact: f64, plain: f32 },
    #[error(transparent)]
    Gpu(#[from] GpuError),
    #[error(transparent)]
    Engine(#[from] EngineError),
    /// A device that failed part way: the chunks read back before are kept.
    #[error("{source}; the {kept} variants read back before it are kept")]
    Failed { source: EngineError, kept: usize },
    /// A case that cannot be prepared (measurements of its cost).
    #[error(transparent)]
    Case(#[from] crate::sim::SimError),
}
