//! Choosing where an ensemble runs, and saying so.

use super::EnsembleError;
use crate::config::Backend;
use crate::gpu::selftest::SelfTest;
use crate::gpu::{context, GpuEngine};

use crate::cpu::CpuTwin;

pub enum Engines {
    Gpu(Box<GpuEngine>),
    Twin(CpuTwin),
    /// The CPU f64 reference (`sim::run`), variants in parallel.
    Reference,
}

pub struct Selection {
    pub engine: Engines,
    /// "gpu", "lavapipe", "cpu-f32" or "cpu-f64".
    pub backend: String,
    pub adapter: String,
    /// Why this one, in a sentence for the user.
    pub note: String,
    pub selftest: Option<SelfTest>,
}

/// `BALLPASS_BACKEND` (auto, gpu, cpu, cpu-f32) overrides the request.
pub fn requested(flag: Backend) -> Result<Backend, EnsembleError> {
    match std::env::var("BALLPASS_BACKEND") {
        Ok(v) if !v.is_empty() => <Backend as clap::ValueEnum>::from_str(&v, true)
            .map_err(|_| EnsembleError::BackendVariable(v.clone())),
        _ => Ok(flag),
    }
}

fn reference(note: String) -> Selection {
    Selection {
        engine: Engines::Reference,
        backend: "cpu-f64".into(),
        adapter: format!("CPU f64 reference, {} threads", rayon::current_num_threads()),
        note,
        selftest: None,
    }
}

pub fn select(flag: Backend) -> Result<Selection, EnsembleError> {
    let want = requested(flag)?;
    match want {
        Backend::Cpu => Ok(reference("backend cpu: the CPU f64 reference".into())),
        Backend::CpuF32 => {
            let t = CpuTwin::new();
            let adapter = crate::kernel::Engine::adapter(&t);
            Ok(Selection { engine: Engines::Twin(t), backend: "cpu-f32".into(), adapter, note: "backend cpu-f32: the shaders' CPU twin".into(), selftest: None })
        }
        Backend::Gpu | Backend::Auto => {
            // Auto takes hardware GPUs only: the kernels on a CPU Vulkan
            // device (lavapipe) run several times slower than the f64
            // reference on the same cores (`ballpass bench` measures both),
            // so they run there only when asked for with `gpu`.
            let ctx = match context::open(want == Backend::Gpu)? {
                Some(c) => c,
                None if want == Backend::Auto => {
                    let cpu_device = context::cpu_adapter_name();
                    let why = match cpu_device {
                        Some(name) => format!(
                            "no hardware GPU adapter: the CPU f64 reference, faster here than the kernels on the CPU Vulkan device {name} (--backend gpu runs them there)"
                        ),
                        None => "no GPU or CPU Vulkan adapter found: falling back to the CPU f64 reference".into(),
                    };
                    return Ok(reference(why));
                }
                None => return Err(EnsembleError::NoAdapter),
            };
            let st = crate::gpu::selftest::run(&ctx)?;
            let adapter = ctx.describe();
            if !st.passed() {
                let e = EnsembleError::SelfTest { adapter: adapter.clone(), compensated: st.compensated, exact: st.exact, plain: st.plain };
                if want == Backend::Auto {
                    return Ok(reference(format!("{e}; falling back to the CPU f64 reference")));
                }
                return Err(e);
            }
            let label = ctx.backend_label();
            let note = if ctx.is_cpu() {
                format!("no hardware GPU: running the WGSL kernels on the CPU Vulkan device {}", ctx.info.name)
            } else {
                format!("running the WGSL kernels on {}", ctx.info.name)
            };
            let engine = GpuEngine::new(ctx)?;
            Ok(Selection { engine: Engines::Gpu(Box::new(engine)), backend: label, adapter, note, selftest: Some(st) })
        }
    }
}
