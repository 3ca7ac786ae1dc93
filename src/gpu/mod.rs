//! The WGSL engine: device selection, shader composition, the step
//! kernel's host side and the start-up self-test of the compensated
//! arithmetic. The buffers it fills are `kernel::layout`'s.

pub mod context;
pub mod kernel;
pub mod selftest;
pub mod shaders;

pub use context::GpuContext;
pub use kernel::GpuEngine;

/// What can go wrong on the device side before an engine runs.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// A WGSL module that does not compose or parse (naga's report).
    #[error("{0}")]
    Shader(String),
    #[error("cannot open {adapter}: {message}")]
    Open { adapter: String, message: String },
    /// The device failed while polling or mapping a buffer.
    #[error("{0}")]
    Device(String),
}
