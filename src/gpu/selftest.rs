//! Start-up self-test on the adapter in use: the compensation terms of the
//! Kahan updates must survive its shader compiler. A compiler free to
//! reassociate turns a Kahan sum into a plain one and the f32 ensemble would
//! lose the small increments of slowly varying state; this catches it.

use wgpu::util::DeviceExt;

use super::context::GpuContext;
use super::shaders;
use super::GpuError;
use crate::kernel::selftest::{exact, TERMS, TINY};

#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct SelfTest {
    pub compensated: f32,
    pub plain: f32,
    /// The same Kahan sum without the run-time one: shows whether this
    /// compiler would have removed the compensation.
    pub unprotected: f32,
    pub exact: f64,
}

impl SelfTest {
    /// The compensated sum must keep the increments a plain f32 sum drops.
    pub fn passed(&self) -> bool {
        (self.compensated as f64 - self.exact).abs() < 1e-6 && (self.plain as f64 - self.exact).abs() > 1e-4
    }
}

pub fn run(ctx: &GpuContext) -> Result<SelfTest, GpuError> {
    let module = shaders::compose(shaders::SELFTEST)?;
    let dev = &ctx.device;
    let sm = unsafe {
        dev.create_shader_module_trusted(
            wgpu::ShaderModuleDescriptor { label: Some("selftest"), source: wgpu::ShaderSource::Naga(std::borrow::Cow::Owned(module)) },
            wgpu::ShaderRuntimeChecks::unchecked(),
        )
    };
    let pipeline = dev.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("selftest"),
        layout: None,
        module: &sm,
        entry_point: Some("main"),
        compilation_options: Default::default(),
        cache: None,
    });
    let input: [u32; 4] = [TINY.to_bits(), TERMS, 1.0f32.to_bits(), 0];
    let ubuf = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("selftest input"),
        contents: bytemuck::cast_slice(&input),
        usage: wgpu::BufferUsages::UNIFORM,
    });
    let out = dev.create_buffer(&wgpu::BufferDescriptor {
        label: Some("selftest result"),
        size: 12,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let read = dev.create_buffer(&wgpu::BufferDescriptor {
        label: Some("selftest readback"),
        size: 12,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let bind = dev.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[
            wgpu::BindGroupEntry { binding: 0, resource: ubuf.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 1, resource: out.as_entire_binding() },
        ],
    });
    let mut enc = dev.create_command_encoder(&Default::default());
    {
        let mut pass = enc.begin_compute_pass(&Default::default());
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.dispatch_workgroups(1, 1, 1);
    }
    enc.copy_buffer_to_buffer(&out, 0, &read, 0, 12);
    ctx.queue.submit([enc.finish()]);
    read.map_async(wgpu::MapMode::Read, .., |_| {});
    dev.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| GpuError::Device(e.to_string()))?;
    let v: Vec<f32> = bytemuck::cast_slice(&read.get_mapped_range(..).map_err(|e| GpuError::Device(e.to_string()))?).to_vec();
    read.unmap();
    Ok(SelfTest { compensated: v[0], plain: v[1], unprotected: v[2], exact: exact() })
}
