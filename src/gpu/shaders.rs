//! The WGSL sources, composed from `shaders/shared/` modules with naga_oil.
//! Embedded at build time, so the binary runs anywhere without the tree.

use super::GpuError;
use naga_oil::compose::{ComposableModuleDescriptor, Composer, NagaModuleDescriptor, ShaderLanguage};

/// Shared modules in import order (each imports only earlier ones).
pub const SHARED: &[(&str, &str)] = &[
    ("shaders/shared/layout.wgsl", include_str!("../../shaders/shared/layout.wgsl")),
    ("shaders/shared/math.wgsl", include_str!("../../shaders/shared/math.wgsl")),
    ("shaders/shared/bindings.wgsl", include_str!("../../shaders/shared/bindings.wgsl")),
    ("shaders/shared/traction.wgsl", include_str!("../../shaders/shared/traction.wgsl")),
    ("shaders/shared/defect.wgsl", include_str!("../../shaders/shared/defect.wgsl")),
    ("shaders/shared/contact.wgsl", include_str!("../../shaders/shared/contact.wgsl")),
    ("shaders/shared/ring.wgsl", include_str!("../../shaders/shared/ring.wgsl")),
    ("shaders/shared/surface.wgsl", include_str!("../../shaders/shared/surface.wgsl")),
    ("shaders/shared/cage.wgsl", include_str!("../../shaders/shared/cage.wgsl")),
    ("shaders/shared/ball.wgsl", include_str!("../../shaders/shared/ball.wgsl")),
];

pub const STEP: (&str, &str) = ("shaders/step.wgsl", include_str!("../../shaders/step.wgsl"));
pub const SELFTEST: (&str, &str) = ("shaders/selftest.wgsl", include_str!("../../shaders/selftest.wgsl"));

/// A validated naga module of `main` with the shared modules composed in.
pub fn compose(main: (&str, &str)) -> Result<naga::Module, GpuError> {
    let mut composer = Composer::default();
    for (path, source) in SHARED {
        let added = composer.add_composable_module(ComposableModuleDescriptor {
            source,
            file_path: path,
            language: ShaderLanguage::Wgsl,
            ..Default::default()
        });
        if let Err(e) = added {
            return Err(GpuError::Shader(e.emit_to_string(&composer)));
        }
    }
    let made = composer.make_naga_module(NagaModuleDescriptor { source: main.1, file_path: main.0, ..Default::default() });
    made.map_err(|e| GpuError::Shader(e.emit_to_string(&composer)))
}

/// The shared layout module alone (for the layout tests).
pub fn layout_module() -> Result<naga::Module, GpuError> {
    naga::front::wgsl::parse_str(&SHARED[0].1.replace("#define_import_path ballpass::layout", "")).map_err(|e| GpuError::Shader(e.emit_to_string(SHARED[0].1)))
}
