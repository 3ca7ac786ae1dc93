//! Throughput of the ensemble against its size, on the kernels (GPU or
//! lavapipe), their CPU twin (f32) and the f64 reference, measured in the
//! same run on the same machine.

use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;

use crate::cpu::CpuTwin;
use crate::kernel::{Engine, Plan};
use super::variant::Variant;
use super::EnsembleError;
use crate::config::{load_case, Case};
use crate::integrate::Rk4;

/// One measurement.
#[derive(Clone, Debug, Serialize)]
pub struct Point {
    pub backend: String,
    pub variants: usize,
    pub steps: u32,
    pub seconds: f64,
    pub ball_steps_per_second: f64,
    /// The step measured at, and variants × simulated seconds per wall second at it.
    pub step_s: f64,
    pub simulated_seconds_per_second: f64,
    /// Counted flops per second (`cost::table1`, the healthy Table-1 census).
    pub gflops: f64,
}

/// `v` healthy Table-1 bearings at speeds spread over 6000–15000 r/min.
pub fn bench_cases(v: usize, steps: u32) -> Vec<Case> {
    (0..v)
        .map(|i| {
            let rpm = 6000.0 + 9000.0 * (i as f64 + 0.5) / v as f64;
            // A case must see a ball pass to be a run (1.7 ms at 6000 r/min); a
            // measurement advances `steps` steps of it whatever its length.
            let dur = ((steps as f64 + 1.0) * 1e-6).max(2e-3);
            load_case(
                Some("niu2015"),
                None,
                &[
                    format!("operating.shaft_rpm={rpm}"),
                    // The cost of a step is measured at the step it was tuned at.
                    "simulation.step_s=1e-6".into(),
                    "simulation.settle_s=0".into(),
                    format!("simulation.duration_s={dur}"),
                    "simulation.output_rate_hz=1000000".into(),
                ],
            )
            .expect("bench case")
        })
        .collect()
}

/// Steps that keep one measurement near `budget` ball-steps.
pub fn steps_for(variants: usize, budget: f64, min: u32, max: u32) -> u32 {
    ((budget / (variants as f64 * 14.0)) as u32).clamp(min, max)
}

/// `balls`: of all `variants` together.
fn point(backend: &str, variants: usize, balls: usize, steps: u32, seconds: f64, h: f64) -> Point {
    let bs = balls as f64 * steps as f64 / seconds;
    Point {
        backend: backend.into(),
        variants,
        steps,
        seconds,
        ball_steps_per_second: bs,
        step_s: h,
        simulated_seconds_per_second: variants as f64 * steps as f64 * h / seconds,
        gflops: bs * super::cost::table1().flops * 1e-9,
    }
}

/// The engine over `steps` steps of `v` variants (set-up excluded).
pub fn measure_engine(engine: &mut dyn Engine, v: usize, steps: u32) -> Result<Point, EnsembleError> {
    measure_engine_on(engine, &bench_cases(v, steps), v, steps)
}

/// A case cut to `steps` recorded steps, every step an output: what a
/// measurement of its cost per step runs.
pub fn shortened(case: &Case, steps: u32) -> Case {
    let mut c = case.clone();
    let s = &mut c.simulation;
    s.settle_s = 0.0;
    s.settle_revolutions = None;
    s.sample_rate_hz = None;
    // An `auto` step not chosen yet is measured at 1 µs: what a step costs
    // does not depend on its length.
    let h = s.step_s.seconds().unwrap_or(1e-6);
    s.step_s = h.into();
    s.duration_s = (steps as f64 + 1.0) * h;
    s.output_rate_hz = 1.0 / h;
    c
}

/// The engine over `steps` steps of `v` variants cycled from `cases`
/// (already `shortened` to `steps`; set-up excluded).
pub fn measure_engine_on(engine: &mut dyn Engine, cases: &[Case], v: usize, steps: u32) -> Result<Point, EnsembleError> {
    let plan = Plan::new(&cases[0].simulation).map_err(EnsembleError::Plan)?;
    let prepared: Vec<Variant> = cases.iter().take(v).map(|c| Variant::prepare(c, &plan)).collect::<Result<_, _>>()?;
    let variants: Vec<&Variant> = prepared.iter().cycle().take(v).collect();
    let balls: usize = variants.iter().map(|x| x.case.bearing.balls as usize).sum();
    let params: Vec<_> = variants.iter().map(|x| x.gpu).collect();
    let surfaces: Vec<_> = variants.iter().map(|x| x.surfaces).collect();
    let states: Vec<_> = variants.iter().map(|x| x.init.clone()).collect();
    engine.load(&params, &surfaces, &states, &plan)?;
    // Warm-up dispatch (shader compilation, first touch of buffers).
    let warm = engine.max_steps().min(steps).max(1);
    engine.submit(0..warm, false)?;
    engine.collect()?;
    let t0 = Instant::now();
    let mut s = warm;
    let end = warm + steps;
    while s < end {
        let e = (s + engine.max_steps()).min(end);
        engine.submit(s..e, false)?;
        if engine.pending() > 1 {
            engine.collect()?;
        }
        s = e;
    }
    while engine.pending() > 0 {
        engine.collect()?;
    }
    Ok(point(&engine.backend(), v, balls, steps, t0.elapsed().as_secs_f64(), plan.step_s))
}

/// The f64 reference: `v` independent RK4 integrations, variants in parallel.
pub fn measure_f64(v: usize, steps: u32) -> Point {
    let cases = bench_cases(v, steps);
    let mut runs: Vec<_> = cases
        .par_iter()
        .map(|c| {
            let p = crate::model::Params::from_case(c).expect("case");
            let qs = crate::quasistatic::solve(&p, Default::default()).expect("qs");
            let m = crate::model::Model::new(p.clone());
            let y = qs.initial_state(&p, &m.layout);
            let n = y.len();
            (m, y, Rk4::new(n))
        })
        .collect();
    time_f64(&mut runs, steps, 1e-6)
}

/// The f64 reference on `cases` (their own start and defects), in parallel.
pub fn measure_f64_on(cases: &[Case], steps: u32) -> Result<Point, EnsembleError> {
    let mut runs: Vec<_> = cases
        .par_iter()
        .map(|c| -> Result<_, EnsembleError> {
            let p = crate::model::Params::from_case(c).map_err(crate::sim::SimError::from)?;
            let qs = crate::quasistatic::solve_case(c, &p).map_err(crate::sim::SimError::from)?;
            let mut m = crate::model::Model::new(p.clone());
            let y = qs.initial_state(&p, &m.layout);
            m.place_ball_spalls(&y);
            let n = y.len();
            Ok((m, y, Rk4::new(n)))
        })
        .collect::<Result<_, _>>()?;
    Ok(time_f64(&mut runs, steps, cases[0].simulation.step_s.seconds().unwrap_or(1e-6)))
}

fn time_f64(runs: &mut [(crate::model::Model<f64>, Vec<f64>, Rk4<f64>)], steps: u32, h: f64) -> Point {
    let balls = runs.iter().map(|(m, _, _)| m.params.balls).sum();
    let t0 = Instant::now();
    runs.par_iter_mut().for_each(|(m, y, rk)| {
        let mut f = |t: f64, y: &[f64], d: &mut [f64], _: bool| m.derivative(t, y, d, None);
        for i in 0..steps {
            rk.step(&mut f, i as f64 * h, h, y);
        }
    });
    point("cpu-f64", runs.len(), balls, steps, t0.elapsed().as_secs_f64(), h)
}

pub fn measure_twin(v: usize, steps: u32) -> Result<Point, EnsembleError> {
    let mut t = CpuTwin::new();
    measure_engine(&mut t, v, steps)
}
