//! Ensembles: many bearing variants advanced in lockstep by the WGSL
//! kernels (on a GPU or on a CPU Vulkan device such as lavapipe) or by their
//! CPU twin, with results comparable key by key with `simulate`.

pub mod backend;
pub mod bench;
pub mod cost;
pub mod error;
pub mod estimate;
pub mod files;
pub mod run;
pub mod variant;
pub mod vary;

pub use backend::{select, Engines, Selection};
pub use error::EnsembleError;
pub use run::{run_chunk, VariantResult};
pub use variant::Variant;

use rayon::prelude::*;

use crate::config::Case;
use crate::kernel::{Engine, Plan};

/// Progress of an ensemble: variants finished of all, and simulated
/// seconds advanced per wall second (variants × simulated time).
pub struct Progress {
    pub variants_done: usize,
    pub variants: usize,
    pub steps_done: u64,
    pub steps: u64,
    pub simulated_per_wall: f64,
}

impl Progress {
    /// `done` of `all` variants finished, each `sim_t` simulated seconds.
    fn finished(done: usize, all: usize, steps: u32, sim_t: f64, start: std::time::Instant) -> Self {
        Progress {
            variants_done: done,
            variants: all,
            steps_done: steps as u64,
            steps: steps as u64,
            simulated_per_wall: done as f64 * sim_t / start.elapsed().as_secs_f64().max(1e-9),
        }
    }
}

/// The step every variant shares: a given `step_s` wins (and must be the
/// same for all); otherwise the smallest `auto` step any variant needs
/// (each divides the common output interval, so the smallest does too).
/// Returns the cases with that step, and why.
pub fn common_step(cases: &[Case]) -> Result<(Vec<Case>, String), EnsembleError> {
    use crate::config::StepSize;
    if cases.is_empty() {
        return Err(EnsembleError::Empty);
    }
    let given: Vec<f64> = cases.iter().filter_map(|c| c.simulation.step_s.seconds()).collect();
    let (h, why) = if let Some(&h) = given.first() {
        if given.len() == cases.len() {
            // A step chosen earlier (this function, once) keeps its reason.
            let why = cases[0].simulation.step_reason.clone().unwrap_or_else(|| format!("simulation.step_s = {h:e} s as given"));
            (h, why)
        } else {
            (h, format!("simulation.step_s = {h:e} s as given (for every variant)"))
        }
    } else {
        // Each variant's limits at its own quasi-static start.
        let plans: Vec<Result<crate::sim::step::StepPlan, crate::sim::SimError>> =
            cases.par_iter().map(|c| crate::sim::step::resolve(c).map(|(_, p)| p)).collect();
        let mut best: Option<(usize, crate::sim::step::StepPlan)> = None;
        for (i, p) in plans.into_iter().enumerate() {
            let p = p?;
            if best.as_ref().is_none_or(|(_, b)| p.step_s < b.step_s) {
                best = Some((i, p));
            }
        }
        let (i, p) = best.expect("at least one case");
        let who = if cases.len() > 1 { format!(" (the smallest over {} variants, set by variant {i})", cases.len()) } else { String::new() };
        (p.step_s, format!("{}{who}", p.reason))
    };
    let out = cases
        .iter()
        .map(|c| {
            let mut c = c.clone();
            c.simulation.step_s = StepSize::Seconds(h);
            c.simulation.step_reason = Some(why.clone());
            c
        })
        .collect();
    Ok((out, why))
}

/// Every simulation setting must be common to all variants (they advance in
/// lockstep); an `auto` step is chosen first ([`common_step`]).
pub fn common_plan(cases: &[Case]) -> Result<Plan, EnsembleError> {
    if cases.iter().any(|c| c.simulation.step_s.is_auto()) {
        let (resolved, why) = common_step(cases)?;
        let mut plan = common_plan(&resolved)?;
        plan.step_reason = why;
        return Ok(plan);
    }
    let first = &cases.first().ok_or(EnsembleError::Empty)?.simulation;
    // Settling given in shaft revolutions: every variant settles for the longest.
    let by_revolutions = cases.iter().all(|c| c.simulation.settle_revolutions.is_some());
    let settle = cases.iter().map(|c| c.simulation.settle_s).fold(0.0, f64::max);
    for (i, c) in cases.iter().enumerate() {
        let s = &c.simulation;
        let same_settle = if by_revolutions { settle } else { s.settle_s };
        for (key, a, b) in [
            ("step_s", first.step_s.seconds().unwrap_or(f64::NAN), s.step_s.seconds().unwrap_or(f64::NAN)),
            ("settle_s", if by_revolutions { settle } else { first.settle_s }, same_settle),
            ("duration_s", first.duration_s, s.duration_s),
            ("output_rate_hz", first.output_rate_hz, s.output_rate_hz),
        ] {
            if a != b {
                return Err(EnsembleError::Lockstep { key, index: i, value: b, first: a });
            }
        }
    }
    Plan::new(&crate::config::SimulationConfig { settle_s: if by_revolutions { settle } else { first.settle_s }, ..first.clone() }).map_err(EnsembleError::Plan)
}

/// Runs every case on the selected backend, `chunk` variants at a time
/// (bounded by what the device holds). Results are in case order; a
/// variant that diverges is reported and the others carry on. `done` gets
/// each chunk's results as soon as they are read back.
pub fn run_ensemble(
    cases: &[Case],
    sel: &mut Selection,
    chunk: Option<usize>,
    progress: &mut dyn FnMut(&Progress),
    done: &mut dyn FnMut(&[VariantResult]),
) -> Result<Vec<VariantResult>, EnsembleError> {
    run_ensemble_from(cases, 0, sel, chunk, progress, done)
}

/// [`run_ensemble`] for cases that are part of a larger set (a study's or
/// a data set's chunk) starting at index `base`: results and messages name
/// each variant by its index in that set.
pub fn run_ensemble_from(
    cases: &[Case],
    base: usize,
    sel: &mut Selection,
    chunk: Option<usize>,
    progress: &mut dyn FnMut(&Progress),
    done: &mut dyn FnMut(&[VariantResult]),
) -> Result<Vec<VariantResult>, EnsembleError> {
    let (resolved, why) = common_step(cases)?;
    let cases = &resolved[..];
    let mut plan = common_plan(cases)?;
    plan.step_reason = why;
    let start = std::time::Instant::now();
    let sim_t = plan.total_steps as f64 * plan.step_s;
    let mut results = Vec::with_capacity(cases.len());
    let adapter = sel.adapter.clone();
    let engine: &mut dyn Engine = match &mut sel.engine {
        Engines::Gpu(g) => g.as_mut(),
        Engines::Twin(t) => t,
        Engines::Reference => {
            // The f64 reference, one simulation per thread at a time, so that
            // progress and partial results flow within a caller's chunk.
            let size = chunk.unwrap_or(rayon::current_num_threads()).max(1);
            for (k, part) in cases.chunks(size).enumerate() {
                let rs: Vec<VariantResult> = part
                    .par_iter()
                    .enumerate()
                    .map(|(i, c)| reference_result(base + k * size + i, c, &adapter))
                    .collect();
                done(&rs);
                results.extend(rs);
                progress(&Progress::finished(results.len(), cases.len(), plan.total_steps, sim_t, start));
            }
            return Ok(results);
        }
    };
    let size = chunk.unwrap_or(4096).min(engine.max_variants()).max(1);
    // Each chunk's signals go through the envelope analysis on the CPU while
    // the device runs the next chunk.
    std::thread::scope(|scope| -> Result<(), EnsembleError> {
        let mut analysing: Option<std::thread::ScopedJoinHandle<Vec<VariantResult>>> = None;
        for (k, part) in cases.chunks(size).enumerate() {
            let first = base + k * size;
            let mut variants = Vec::with_capacity(part.len());
            let mut failed = Vec::new();
            for (i, c) in part.iter().enumerate() {
                match Variant::prepare(c, &plan) {
                    Ok(v) => variants.push((first + i, v)),
                    Err(e) => failed.push(VariantResult::failed(first + i, format!("variant {}: {e}", first + i))),
                }
            }
            let (idx, mut vs): (Vec<usize>, Vec<Variant>) = variants.into_iter().unzip();
            let done_before = results.len();
            let mut rs = if vs.is_empty() {
                Vec::new()
            } else {
                let mut on_step = |s: u32, total: u32| {
                    let el = start.elapsed().as_secs_f64().max(1e-9);
                    let frac = s as f64 / total as f64;
                    progress(&Progress {
                        variants_done: done_before,
                        variants: cases.len(),
                        steps_done: s as u64,
                        steps: total as u64,
                        simulated_per_wall: (done_before as f64 + frac * part.len() as f64) * sim_t / el,
                    });
                };
                match run_chunk(engine, &mut vs, first, &plan, &mut on_step) {
                    Ok(r) => r,
                    Err(e) => {
                        if let Some(h) = analysing.take() {
                            let rs = h.join().expect("analysis thread");
                            done(&rs);
                            results.extend(rs);
                        }
                        return Err(EnsembleError::Failed { source: e, kept: results.len() });
                    }
                }
            };
            for (r, i) in rs.iter_mut().zip(&idx) {
                r.index = *i;
                r.adapter = adapter.clone();
            }
            rs.extend(failed);
            rs.sort_by_key(|r| r.index);
            if let Some(h) = analysing.take() {
                let prev = h.join().expect("analysis thread");
                done(&prev);
                results.extend(prev);
            }
            analysing = Some(scope.spawn(move || analyse(rs, part, first)));
        }
        if let Some(h) = analysing.take() {
            let prev = h.join().expect("analysis thread");
            done(&prev);
            results.extend(prev);
        }
        Ok(())
    })?;
    progress(&Progress::finished(results.len(), cases.len(), plan.total_steps, sim_t, start));
    Ok(results)
}

/// Envelope BPFs of a chunk's read-back signals (defective variants), as
/// one batch through one analyzer, each searched around its own variant's
/// dynamic BPFs.
fn analyse(mut rs: Vec<VariantResult>, cases: &[Case], first: usize) -> Vec<VariantResult> {
    let pick: Vec<usize> = (0..rs.len()).filter(|&i| rs[i].summary.is_some() && cases[rs[i].index - first].active_defects().next().is_some()).collect();
    let sig: Vec<(Vec<f64>, Vec<f64>)> = pick
        .par_iter()
        .map(|&i| (rs[i].signal_y.iter().map(|&v| v as f64).collect(), rs[i].signal_z.iter().map(|&v| v as f64).collect()))
        .collect();
    let refs: Vec<(&[f64], &[f64])> = sig.iter().map(|(y, z)| (y.as_slice(), z.as_slice())).collect();
    let cs: Vec<&Case> = pick.iter().map(|&i| &cases[rs[i].index - first]).collect();
    let runs: Vec<Option<&crate::sim::Summary>> = pick.iter().map(|&i| rs[i].summary.as_ref()).collect();
    let analysed = crate::sim::analysis::envelope_batch_model(&cs, &runs, &refs);
    for (i, e) in pick.iter().zip(analysed) {
        if let Some(s) = rs[*i].summary.as_mut() {
            s.envelope = e;
        }
    }
    rs
}

/// One case on the f64 reference, as an ensemble result.
pub fn reference_result(index: usize, case: &Case, adapter: &str) -> VariantResult {
    match crate::sim::run(case, None) {
        Ok(out) => VariantResult {
            index,
            adapter: adapter.to_string(),
            signal_y: out.series.housing_acceleration_y.iter().map(|&v| v as f32).collect(),
            signal_z: out.series.housing_acceleration_z.iter().map(|&v| v as f32).collect(),
            impacts: out.impacts,
            summary: Some(out.summary),
            diverged: None,
        },
        Err(e) => VariantResult::failed(index, format!("variant {index}: {e}")),
    }
}
