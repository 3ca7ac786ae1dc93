//! Host side of `shaders/step.wgsl`: buffers, bind groups, dispatches and
//! double-buffered read-back, as a `kernel::Engine`.

use std::collections::VecDeque;
use std::mem::size_of;
use std::ops::Range;
use std::sync::{Arc, Mutex};

use wgpu::util::DeviceExt;

use super::context::GpuContext;
use crate::kernel::layout::{GpuBall, GpuBodies, GpuImpact, GpuParams, GpuRun, GpuSurfaces, WORKGROUP};
use super::shaders;
use crate::kernel::VariantState;
use crate::kernel::{Engine, EngineError, Segment};
use crate::kernel::Plan;

struct Buffers {
    run: wgpu::Buffer,
    params: wgpu::Buffer,
    /// Kept alive with the bind group that refers to it.
    _surfaces: wgpu::Buffer,
    balls: wgpu::Buffer,
    bodies: wgpu::Buffer,
    fir: wgpu::Buffer,
    signal: wgpu::Buffer,
    impacts: wgpu::Buffer,
    bind: wgpu::BindGroup,
    /// Two read-back buffers: the GPU fills one while the CPU reads the other.
    readback: [wgpu::Buffer; 2],
    snapshot: [wgpu::Buffer; 2],
    sizes: Sizes,
}

#[derive(Clone, Copy)]
struct Sizes {
    signal: u64,
    impacts: u64,
    bodies: u64,
    balls: u64,
    fir: u64,
}

struct Pending {
    steps: Range<u32>,
    outputs: Range<u32>,
    slot: usize,
    snapshot: bool,
    mapped: Arc<Mutex<Option<Result<(), wgpu::BufferAsyncError>>>>,
    snap_mapped: Arc<Mutex<Option<Result<(), wgpu::BufferAsyncError>>>>,
}

/// The WGSL kernels on a wgpu device.
pub struct GpuEngine {
    ctx: GpuContext,
    pipeline: wgpu::ComputePipeline,
    plan: Option<Plan>,
    lanes: u32,
    variants: u32,
    balls_per_variant: Vec<u32>,
    outputs_per_dispatch: u32,
    max_steps: u32,
    bufs: Option<Buffers>,
    pending: VecDeque<Pending>,
    next_slot: usize,
    /// Fixed dispatch length, when set (else chosen from the device).
    dispatch_steps: Option<u32>,
}

fn storage(dev: &wgpu::Device, label: &str, contents: &[u8], extra: wgpu::BufferUsages) -> wgpu::Buffer {
    dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::COPY_SRC | extra,
    })
}

impl GpuEngine {
    pub fn new(ctx: GpuContext) -> Result<Self, EngineError> {
        let module = shaders::compose(shaders::STEP).map_err(|e| EngineError::Setup(e.to_string()))?;
        let sm = unsafe {
            ctx.device.create_shader_module_trusted(
                wgpu::ShaderModuleDescriptor { label: Some("step"), source: wgpu::ShaderSource::Naga(std::borrow::Cow::Owned(module)) },
                // Every index in the kernel is bounded by construction.
                wgpu::ShaderRuntimeChecks::unchecked(),
            )
        };
        let pipeline = ctx.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("step"),
            layout: None,
            module: &sm,
            entry_point: Some("main"),
            compilation_options: Default::default(),
            cache: None,
        });
        Ok(Self {
            ctx,
            pipeline,
            plan: None,
            lanes: 8,
            variants: 0,
            balls_per_variant: Vec::new(),
            outputs_per_dispatch: 0,
            max_steps: 256,
            bufs: None,
            pending: VecDeque::new(),
            next_slot: 0,
            dispatch_steps: std::env::var("BALLPASS_DISPATCH_STEPS").ok().and_then(|v| v.parse::<u32>().ok()),
        })
    }

    /// Fixes the number of steps per dispatch (results do not depend on it).
    pub fn set_dispatch_steps(&mut self, steps: Option<u32>) {
        self.dispatch_steps = steps;
    }

    pub fn context(&self) -> &GpuContext {
        &self.ctx
    }

    /// Bytes one variant needs in the largest buffer, for chunking.
    fn bytes_per_variant(&self, lanes: u32, plan: &Plan) -> u64 {
        let balls = lanes as u64 * size_of::<GpuBall>() as u64;
        let impacts = plan.impact_capacity as u64 * size_of::<GpuImpact>() as u64;
        balls.max(impacts).max(size_of::<GpuParams>() as u64).max(size_of::<GpuSurfaces>() as u64)
    }
}

fn lanes_for(max_balls: u32) -> u32 {
    max_balls.next_power_of_two().max(8)
}

impl Engine for GpuEngine {
    fn backend(&self) -> String {
        self.ctx.backend_label()
    }
    fn adapter(&self) -> String {
        self.ctx.describe()
    }
    fn max_variants(&self) -> usize {
        let l = &self.ctx.limits;
        // The largest per-variant share of any one buffer, at its worst:
        // 64 lanes of balls, or the impact list of the longest dispatch.
        let worst = (64 * size_of::<GpuBall>() as u64)
            .max((64 + 20_000 / 32) * size_of::<GpuImpact>() as u64)
            .max(size_of::<GpuParams>() as u64)
            .max(size_of::<GpuSurfaces>() as u64);
        let by_buffer = l.max_storage_buffer_binding_size.min(l.max_buffer_size) / worst;
        let by_dispatch = l.max_compute_workgroups_per_dimension as u64 * l.max_compute_workgroups_per_dimension as u64;
        by_buffer.min(by_dispatch).min(1 << 20) as usize
    }
    fn max_steps(&self) -> u32 {
        self.max_steps
    }
    fn load(&mut self, params: &[GpuParams], surfaces: &[GpuSurfaces], states: &[VariantState], plan: &Plan) -> Result<(), EngineError> {
        let dev = &self.ctx.device;
        let zmax = params.iter().map(|p| p.balls).max().unwrap_or(1);
        self.lanes = lanes_for(zmax);
        self.variants = params.len() as u32;
        self.balls_per_variant = params.iter().map(|p| p.balls).collect();
        // Dispatch length: about 10⁸ ball-steps per dispatch on a GPU (tens of
        // milliseconds: no driver watchdog fires). Mesa's lavapipe stops any
        // invocation after 65535 loop iterations in all (its loop limiter),
        // so there a dispatch takes what that budget allows, with margin:
        // a step costs ~8 iterations per traction strip and ~160 besides.
        let ball_count: u64 = params.iter().map(|p| p.balls as u64).sum::<u64>().max(1);
        self.max_steps = if self.ctx.is_cpu() {
            let strips = params.iter().map(|p| p.strips).max().unwrap_or(11);
            let defects = params.iter().map(|p| p.defects).max().unwrap_or(0);
            // Waviness sums run a loop per order on three surfaces, roughness
            // four knots on four, at each of the four stages; the modes a
            // loop of their own in the leader.
            let surfaces = surfaces.iter().map(|s| if s.rough_scale.iter().any(|&r| r != 0.0) || s.orders.iter().any(|&n| n > 0) { s.orders.iter().sum::<u32>() + 20 } else { 0 }).max().unwrap_or(0);
            let per_step = 8 * strips + 160 + 2 * zmax + 24 * defects + 4 * surfaces + 8 * crate::kernel::layout::MAX_MODES as u32;
            (40_000 / per_step).max(16)
        } else {
            ((1e8 / ball_count as f64) as u32).clamp(16, 20_000)
        };
        if let Some(n) = self.dispatch_steps {
            self.max_steps = n.max(1);
        }
        // Each lane carries a fixed number of the filter's outputs in flight; more would be lost silently.
        let capacity = self.lanes * crate::kernel::layout::FIR_SLOTS_PER_LANE as u32;
        if plan.slots > capacity {
            return Err(EngineError::Setup(format!(
                "the output filter needs {} slots per variant, more than the kernel holds ({capacity}: {} lanes × {}); run this case on the CPU paths (--backend cpu or cpu-f32)",
                plan.slots,
                self.lanes,
                crate::kernel::layout::FIR_SLOTS_PER_LANE
            )));
        }
        let mut plan = plan.clone();
        plan.impact_capacity = 64 + self.max_steps / 32;
        let per = self.bytes_per_variant(self.lanes, &plan);
        let limit = self.ctx.limits.max_storage_buffer_binding_size.min(self.ctx.limits.max_buffer_size);
        if per * self.variants as u64 > limit {
            return Err(EngineError::Setup(format!(
                "{} variants need {} MB in one buffer; the adapter allows {} MB (the ensemble splits into chunks below this)",
                self.variants,
                (per * self.variants as u64) >> 20,
                limit >> 20
            )));
        }
        self.outputs_per_dispatch = self.max_steps / plan.decimation + 2;
        let lanes = self.lanes as usize;
        let mut balls = vec![GpuBall::default(); params.len() * lanes];
        for (v, st) in states.iter().enumerate() {
            balls[v * lanes..v * lanes + st.balls.len()].copy_from_slice(&st.balls);
        }
        let bodies: Vec<GpuBodies> = states.iter().map(|s| s.bodies).collect();
        let fir: Vec<f32> = states.iter().flat_map(|s| s.fir.iter().copied()).collect();
        let v = self.variants as u64;
        let sizes = Sizes {
            signal: v * self.outputs_per_dispatch as u64 * 8,
            impacts: v * plan.impact_capacity as u64 * size_of::<GpuImpact>() as u64,
            bodies: (bodies.len() * size_of::<GpuBodies>()) as u64,
            balls: (balls.len() * size_of::<GpuBall>()) as u64,
            fir: (fir.len() * 4) as u64,
        };
        let run = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("run"),
            size: size_of::<GpuRun>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let pbuf = storage(dev, "params", bytemuck::cast_slice(params), wgpu::BufferUsages::empty());
        let sbuf = storage(dev, "surfaces", bytemuck::cast_slice(surfaces), wgpu::BufferUsages::empty());
        let taps = storage(dev, "taps", bytemuck::cast_slice(&plan.taps), wgpu::BufferUsages::empty());
        let bbuf = storage(dev, "balls", bytemuck::cast_slice(&balls), wgpu::BufferUsages::empty());
        let bobuf = storage(dev, "bodies", bytemuck::cast_slice(&bodies), wgpu::BufferUsages::empty());
        let fbuf = storage(dev, "fir", bytemuck::cast_slice(&fir), wgpu::BufferUsages::empty());
        let zeros = |n: u64| vec![0u8; n.max(16) as usize];
        let signal = storage(dev, "signal", &zeros(sizes.signal), wgpu::BufferUsages::empty());
        let impacts = storage(dev, "impacts", &zeros(sizes.impacts), wgpu::BufferUsages::empty());
        let rb = |label: &str, size: u64| {
            dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: size.max(16),
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let rsize = sizes.signal + sizes.impacts + sizes.bodies;
        let ssize = sizes.balls + sizes.bodies + sizes.fir;
        let bind = dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("step"),
            layout: &self.pipeline.get_bind_group_layout(0),
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: run.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: pbuf.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 2, resource: taps.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 3, resource: bbuf.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 4, resource: bobuf.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 5, resource: fbuf.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 6, resource: signal.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 7, resource: impacts.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 8, resource: sbuf.as_entire_binding() },
            ],
        });
        self.bufs = Some(Buffers {
            run,
            params: pbuf,
            _surfaces: sbuf,
            balls: bbuf,
            bodies: bobuf,
            fir: fbuf,
            signal,
            impacts,
            bind,
            readback: [rb("readback 0", rsize), rb("readback 1", rsize)],
            snapshot: [rb("snapshot 0", ssize), rb("snapshot 1", ssize)],
            sizes,
        });
        self.plan = Some(plan);
        self.pending.clear();
        Ok(())
    }
    fn set_params(&mut self, params: &[GpuParams]) -> Result<(), EngineError> {
        let b = self.bufs.as_ref().expect("loaded");
        self.ctx.queue.write_buffer(&b.params, 0, bytemuck::cast_slice(params));
        Ok(())
    }
    fn submit(&mut self, steps: Range<u32>, snapshot: bool) -> Result<(), EngineError> {
        let plan = self.plan.as_ref().expect("loaded");
        let b = self.bufs.as_ref().expect("loaded");
        let run = plan.run(&steps, self.variants, self.lanes, self.outputs_per_dispatch);
        let outputs = plan.outputs_in(&steps);
        self.ctx.queue.write_buffer(&b.run, 0, bytemuck::bytes_of(&run));
        let slot = self.next_slot;
        self.next_slot ^= 1;
        let mut enc = self.ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("segment") });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("step"), timestamp_writes: None });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &b.bind, &[]);
            let vpg = WORKGROUP as u32 / self.lanes;
            let groups = self.variants.div_ceil(vpg);
            let max = self.ctx.limits.max_compute_workgroups_per_dimension.max(1);
            let gx = groups.min(max);
            pass.dispatch_workgroups(gx, groups.div_ceil(gx), 1);
        }
        let s = b.sizes;
        enc.copy_buffer_to_buffer(&b.signal, 0, &b.readback[slot], 0, s.signal);
        enc.copy_buffer_to_buffer(&b.impacts, 0, &b.readback[slot], s.signal, s.impacts);
        enc.copy_buffer_to_buffer(&b.bodies, 0, &b.readback[slot], s.signal + s.impacts, s.bodies);
        if snapshot {
            enc.copy_buffer_to_buffer(&b.balls, 0, &b.snapshot[slot], 0, s.balls);
            enc.copy_buffer_to_buffer(&b.bodies, 0, &b.snapshot[slot], s.balls, s.bodies);
            enc.copy_buffer_to_buffer(&b.fir, 0, &b.snapshot[slot], s.balls + s.bodies, s.fir);
        }
        self.ctx.queue.submit([enc.finish()]);
        let mapped = Arc::new(Mutex::new(None));
        let m = mapped.clone();
        b.readback[slot].map_async(wgpu::MapMode::Read, .., move |r| *m.lock().unwrap() = Some(r));
        let snap_mapped = Arc::new(Mutex::new(None));
        if snapshot {
            let m = snap_mapped.clone();
            b.snapshot[slot].map_async(wgpu::MapMode::Read, .., move |r| *m.lock().unwrap() = Some(r));
        }
        self.pending.push_back(Pending { steps, outputs, slot, snapshot, mapped, snap_mapped });
        Ok(())
    }
    fn collect(&mut self) -> Result<Segment, EngineError> {
        let p = self.pending.pop_front().ok_or_else(|| EngineError::Setup("nothing submitted".into()))?;
        let b = self.bufs.as_ref().expect("loaded");
        let dev = &self.ctx.device;
        let wait = |flag: &Arc<Mutex<Option<Result<(), wgpu::BufferAsyncError>>>>| -> Result<(), EngineError> {
            loop {
                if let Some(r) = flag.lock().unwrap().take() {
                    return r.map_err(|e| EngineError::Device(format!("read-back failed: {e}")));
                }
                dev.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| EngineError::Device(e.to_string()))?;
            }
        };
        wait(&p.mapped)?;
        let s = b.sizes;
        let plan = self.plan.as_ref().expect("loaded");
        let n_out = (p.outputs.end - p.outputs.start) as usize;
        let v = self.variants as usize;
        let (samples, impacts) = {
            let view = b.readback[p.slot].get_mapped_range(..).map_err(|e| EngineError::Device(e.to_string()))?;
            let sig: &[[f32; 2]] = bytemuck::cast_slice(&view[..s.signal as usize]);
            let imp: &[GpuImpact] = bytemuck::cast_slice(&view[s.signal as usize..(s.signal + s.impacts) as usize]);
            let bod: &[GpuBodies] = bytemuck::cast_slice(&view[(s.signal + s.impacts) as usize..(s.signal + s.impacts + s.bodies) as usize]);
            let per = self.outputs_per_dispatch as usize;
            let cap = plan.impact_capacity as usize;
            let samples: Vec<Vec<[f32; 2]>> = (0..v).map(|i| sig[i * per..i * per + n_out].to_vec()).collect();
            let impacts: Vec<Vec<GpuImpact>> = (0..v).map(|i| imp[i * cap..i * cap + (bod[i].impacts as usize).min(cap)].to_vec()).collect();
            let want = p.steps.end - p.steps.start;
            if let Some((i, b)) = bod.iter().enumerate().find(|(_, b)| b.steps_done != want) {
                return Err(EngineError::Device(format!(
                    "the device ended the kernel after {} of {want} steps (variant {i}); a smaller BALLPASS_DISPATCH_STEPS avoids the driver's loop limit",
                    b.steps_done
                )));
            }
            (samples, impacts)
        };
        b.readback[p.slot].unmap();
        let snapshot = if p.snapshot {
            wait(&p.snap_mapped)?;
            let view = b.snapshot[p.slot].get_mapped_range(..).map_err(|e| EngineError::Device(e.to_string()))?;
            let balls: &[GpuBall] = bytemuck::cast_slice(&view[..s.balls as usize]);
            let bodies: &[GpuBodies] = bytemuck::cast_slice(&view[s.balls as usize..(s.balls + s.bodies) as usize]);
            let fir: &[f32] = bytemuck::cast_slice(&view[(s.balls + s.bodies) as usize..(s.balls + s.bodies + s.fir) as usize]);
            let lanes = self.lanes as usize;
            let k = 2 * plan.slots as usize;
            let states = (0..v)
                .map(|i| VariantState {
                    balls: balls[i * lanes..i * lanes + self.balls_per_variant[i] as usize].to_vec(),
                    bodies: bodies[i],
                    fir: fir[i * k..(i + 1) * k].to_vec(),
                })
                .collect();
            drop(view);
            b.snapshot[p.slot].unmap();
            Some(states)
        } else {
            None
        };
        Ok(Segment { steps: p.steps, outputs: p.outputs, samples, impacts, snapshot })
    }
    fn pending(&self) -> usize {
        self.pending.len()
    }
}
