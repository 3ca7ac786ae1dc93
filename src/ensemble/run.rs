//! Driving an engine through a chunk of variants: dispatches in order with
//! two in flight, snapshots at the window's ends, and per-variant results.

use std::time::Instant;

use serde::Serialize;

use crate::kernel::{Engine, EngineError, Plan, Segment};
use super::variant::{unwrapped_angles, Variant};
use crate::kernel::layout::{FailedVariable, BALL_QUAT, SHAFT_ANGLE};
use crate::kernel::VariantState;
use crate::sim::impacts::{spacing_stats, Impact};
use crate::sim::{Summary, WindowStats};

/// One variant's outcome.
#[derive(Clone, Debug, Serialize)]
pub struct VariantResult {
    pub index: usize,
    pub adapter: String,
    #[serde(flatten)]
    pub summary: Option<Summary>,
    /// Set when the variant left the physical range and was dropped.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub diverged: Option<String>,
    #[serde(skip)]
    pub signal_y: Vec<f32>,
    #[serde(skip)]
    pub signal_z: Vec<f32>,
    #[serde(skip)]
    pub impacts: Vec<Impact>,
}

impl VariantResult {
    pub fn failed(index: usize, why: String) -> Self {
        Self { index, adapter: String::new(), summary: None, diverged: Some(why), signal_y: Vec::new(), signal_z: Vec::new(), impacts: Vec::new() }
    }
}

/// Per-variant bookkeeping while its chunk runs.
struct Track {
    start: Option<VariantState>,
    end: Option<VariantState>,
    signal_y: Vec<f32>,
    signal_z: Vec<f32>,
    impacts: Vec<Impact>,
}

/// Runs `variants` (one chunk that fits the engine) to the end of the plan.
/// `progress` gets (steps done, steps in all).
pub fn run_chunk(
    engine: &mut dyn Engine,
    variants: &mut [Variant],
    first_index: usize,
    plan: &Plan,
    progress: &mut dyn FnMut(u32, u32),
) -> Result<Vec<VariantResult>, EngineError> {
    let start = Instant::now();
    let params: Vec<_> = variants.iter().map(|v| v.gpu).collect();
    let surfaces: Vec<_> = variants.iter().map(|v| v.surfaces).collect();
    let init: Vec<_> = variants.iter().map(|v| v.init.clone()).collect();
    engine.load(&params, &surfaces, &init, plan)?;
    let n_out = plan.n_out as usize;
    let mut tracks: Vec<Track> = variants
        .iter()
        .map(|v| Track {
            start: (plan.settle_steps == 0).then(|| v.init.clone()),
            end: None,
            signal_y: vec![0.0; n_out],
            signal_z: vec![0.0; n_out],
            impacts: Vec::new(),
        })
        .collect();
    let spalls = variants.iter().any(|v| v.model.params.oriented > 0);
    let segments = plan.segments(engine.max_steps());
    let h = plan.step_s;
    let absorb = |seg: Segment, tracks: &mut Vec<Track>, variants: &mut [Variant]| -> bool {
        for (i, t) in tracks.iter_mut().enumerate() {
            for (k, s) in seg.samples[i].iter().enumerate() {
                let n = seg.outputs.start as usize + k;
                t.signal_y[n] = s[0];
                t.signal_z[n] = s[1];
            }
            for imp in &seg.impacts[i] {
                t.impacts.push(Impact {
                    ball: imp.ball as usize + 1,
                    race: if imp.race == 0 { "inner" } else { "outer" },
                    defect: imp.defect as usize,
                    entry_time_s: imp.entry_step as f64 * h,
                    time_s: (imp.step as f64 - 1.0 + imp.frac as f64) * h,
                    peak_force_n: imp.peak as f64,
                    peak_time_s: imp.peak_step as f64 * h,
                    progress_at_impact: imp.progress as f64,
                });
            }
        }
        let mut replaced = false;
        if let Some(snap) = seg.snapshot {
            for (i, st) in snap.into_iter().enumerate() {
                if seg.steps.end == plan.settle_steps {
                    variants[i].replace_spalls(&st);
                    replaced = true;
                    tracks[i].start = Some(st.clone());
                }
                if seg.steps.end == plan.end_window {
                    tracks[i].end = Some(st.clone());
                }
                if seg.steps.end == plan.total_steps && tracks[i].end.is_none() {
                    tracks[i].end = Some(st);
                }
            }
        }
        replaced
    };
    let total = plan.total_steps;
    for seg in &segments {
        crate::interrupt::check();
        let snap = seg.end == plan.settle_steps || seg.end == plan.end_window || seg.end == plan.total_steps;
        engine.submit(seg.clone(), snap)?;
        if spalls && seg.end == plan.settle_steps && plan.settle_steps > 0 {
            // Ball spalls are placed on their tracks as recording starts: wait for the state.
            while engine.pending() > 0 {
                let s = engine.collect()?;
                if absorb(s, &mut tracks, variants) {
                    let params: Vec<_> = variants.iter().map(|v| v.gpu).collect();
                    engine.set_params(&params)?;
                }
            }
        }
        while engine.pending() > 1 {
            let s = engine.collect()?;
            progress(s.steps.end, total);
            absorb(s, &mut tracks, variants);
        }
    }
    while engine.pending() > 0 {
        let s = engine.collect()?;
        progress(s.steps.end, total);
        absorb(s, &mut tracks, variants);
    }
    let wall = start.elapsed().as_secs_f64();
    let window = (plan.end_window - plan.settle_steps) as f64 * h;
    let backend = engine.backend();
    Ok(tracks
        .into_iter()
        .zip(variants.iter())
        .enumerate()
        .map(|(i, (t, v))| {
            let end = t.end.expect("final snapshot");
            let b = &end.bodies;
            if b.status != 0 {
                let var = match FailedVariable::from_code(b.fail_var) {
                    FailedVariable::Body(SHAFT_ANGLE) => "shaft angle".to_string(),
                    FailedVariable::Body(k) => v.model.layout.describe(v.model.layout.cage() + k),
                    FailedVariable::Ball { ball, var } if var < BALL_QUAT => v.model.layout.describe(v.model.layout.ball(ball) + var),
                    FailedVariable::Ball { ball, var } => format!("ball {} q{}", ball + 1, var - BALL_QUAT),
                };
                return VariantResult {
                    index: first_index + i,
                    adapter: String::new(),
                    summary: None,
                    diverged: Some(format!(
                        "variant {} diverged at t = {:.6e} s (step {}): {} left the physical range",
                        first_index + i,
                        b.fail_step as f64 * h,
                        b.fail_step,
                        var
                    )),
                    signal_y: Vec::new(),
                    signal_z: Vec::new(),
                    impacts: Vec::new(),
                };
            }
            let start = t.start.expect("window start snapshot");
            let (a0, c0) = unwrapped_angles(&start);
            let (a1, c1) = unwrapped_angles(&end);
            let orbit: Vec<f64> = a0.iter().zip(&a1).map(|(x, y)| (y - x) / window).collect();
            let z = end.balls.len() as f64;
            let inst = (end.bodies.instants.max(1)) as f64 * z;
            let sum = |k: usize| end.balls.iter().map(|bl| bl.sums[k] as f64 - bl.sums_c[k] as f64).sum::<f64>() / inst;
            let rms = ((t.signal_y.iter().chain(&t.signal_z).map(|a| (*a as f64) * (*a as f64)).sum::<f64>()) / (2 * n_out).max(1) as f64).sqrt();
            let stats = WindowStats {
                orbit_speeds: orbit,
                // The kernels keep the roll angle wrapped, not its turns.
                spin_speeds: Vec::new(),
                cage_speed: (c1 - c0) / window,
                inner_angle: sum(0),
                outer_angle: sum(1),
                inner_load: sum(2),
                outer_load: sum(3),
                steps: plan.total_steps as u64,
                wall_seconds: wall,
                accepted: 0,
                rejected: 0,
                largest_step: 0.0,
                housing_rms: rms,
                cage_speed_oscillation: f64::NAN,
                backend: backend.clone(),
            };
            let mut summary = Summary::new(&v.case, &v.qs, &stats);
            summary.ball_steps_per_second = plan.total_steps as f64 * z * variants.len() as f64 / wall.max(1e-12);
            summary.simulated_seconds_per_second = plan.total_steps as f64 * plan.step_s * variants.len() as f64 / wall.max(1e-12);
            summary.step_reason = plan.step_reason.clone();
            summary.impacts = spacing_stats(&t.impacts, v.model.params.defects.len());
            VariantResult {
                index: first_index + i,
                adapter: String::new(),
                summary: Some(summary),
                diverged: None,
                signal_y: t.signal_y,
                signal_z: t.signal_z,
                impacts: t.impacts,
            }
        })
        .collect())
}
