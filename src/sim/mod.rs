//! Running one case on the CPU reference: quasi-static start, settling,
//! recording, and the derived quantities of docs/model.md §7.

pub mod analysis;
mod check;
pub mod crossing;
pub mod files;
pub mod impacts;
pub mod step;
mod summary;

pub use check::{check_state, Divergence};
pub use crossing::Crossing;
pub use impacts::{Impact, SpacingStats};
pub use summary::{Summary, WindowStats};

use std::time::Instant;

use thiserror::Error;

use crate::config::{Case, CaseError, Integrator};
use crate::integrate::{Rk4, Rkf45, StepReport};
use crate::model::energy;
use crate::model::state::{ball, BALL_STRIDE};
use crate::model::{Model, Params, Probe};
use crate::quasistatic::{self, QuasiStaticError, Solution};
use crate::signal::resample::resample;
use crate::signal::decimate::Decimator;

#[derive(Debug, Error)]
pub enum SimError {
    #[error(transparent)]
    Case(#[from] CaseError),
    #[error(transparent)]
    QuasiStatic(#[from] QuasiStaticError),
    #[error("{0}")]
    Diverged(Divergence),
    #[error("resampling the housing signal failed: {0}")]
    Resample(String),
    #[error("RKF45 step fell below {h_min:.3e} s at t = {time_s:.6e} s: the problem is too stiff for simulation.rtol = {rtol:e}")]
    StepTooSmall { time_s: f64, h_min: f64, rtol: f64 },
}

/// Time series at the output rate over the recorded window.
#[derive(Clone, Debug, Default)]
pub struct Series {
    pub time_s: Vec<f64>,
    /// Housing acceleration, low-passed and decimated from every step.
    pub housing_acceleration_y: Vec<f64>,
    pub housing_acceleration_z: Vec<f64>,
    /// Point samples at the output instants.
    pub cage_speed: Vec<f64>,
    pub ball_orbit_speed: Vec<f64>,
    pub inner_load: Vec<f64>,
    pub outer_load: Vec<f64>,
    pub inner_angle_deg: Vec<f64>,
    pub outer_angle_deg: Vec<f64>,
    pub shaft_revolutions: Vec<f64>,
    /// With defects: the contact load on the defective race of the ball
    /// nearest the (first) defect, and that ball's orbit speed.
    pub defect_zone_load: Vec<f64>,
    pub defect_zone_orbit_speed: Vec<f64>,
    /// The housing acceleration resampled to `simulation.sample_rate_hz`.
    pub resampled_rate_hz: Option<f64>,
    pub resampled_y: Vec<f64>,
    pub resampled_z: Vec<f64>,
}

pub struct Output {
    pub summary: Summary,
    pub series: Series,
    pub quasi_static: Solution,
    pub impacts: Vec<Impact>,
    pub crossing: Option<Crossing>,
}

/// Progress: (steps done, steps in all).
pub type Progress<'a> = &'a mut dyn FnMut(u64, u64);

/// The CPU f64 reference run of a case.
pub fn run(case: &Case, mut progress: Option<Progress>) -> Result<Output, SimError> {
    case.validate()?;
    let (resolved, step_plan) = step::resolve(case)?;
    let case = &resolved;
    let warnings = case.validate_dynamic()?;
    let params = Params::from_case(case)?;
    let mut qs = quasistatic::solve_case(case, &params)?;
    qs.warnings.extend(warnings);
    let mut model = Model::new(params.clone());
    let mut y = qs.initial_state(&params, &model.layout);
    model.place_ball_spalls(&y);
    let sim = &case.simulation;
    let h = step_plan.step_s;
    let m = case.decimation_at(h);
    let mut decimator = Decimator::new(m);
    let half = decimator.half_length() as u64;
    let settle_steps = (sim.settle_s / h).round() as u64;
    let n_out = (sim.duration_s * sim.output_rate_hz).floor() as u64;
    let window_steps = n_out * m as u64;
    let end_window = settle_steps + window_steps;
    // Feed the filter from `half` steps before the first output instant
    // (padding with the first sample if the settling time is shorter).
    let feed_from = settle_steps.saturating_sub(half);
    let pad = half.saturating_sub(settle_steps);
    let total_steps = settle_steps + (n_out.saturating_sub(1)) * m as u64 + half + 1;

    let n = model.layout.len();
    let l = model.layout;
    let mut rk4 = Rk4::new(n);
    let mut rkf = Rkf45::new(n, sim.rtol, sim.atol, h);
    let mut k1 = vec![0.0; n];
    let mut probe = Probe::default();
    let mut series = Series::default();
    let mut theta_start = vec![0.0; params.balls];
    let mut theta_end = vec![0.0; params.balls];
    // The balls' roll angles (their spin relative to the orbiting frame).
    let mut psi_start = vec![0.0; params.balls];
    let mut psi_end = vec![0.0; params.balls];
    let (mut phi_start, mut phi_end) = (0.0, 0.0);
    let mut acc_y = Vec::with_capacity(n_out as usize);
    let mut acc_z = Vec::with_capacity(n_out as usize);
    let mut dec_z = Decimator::new(m);
    let mut angle_sum = [0.0f64; 2];
    let mut load_sum = [0.0f64; 2];
    let mut angle_count = 0u64;
    let start = Instant::now();
    let shaft = params.shaft_speed;
    let has_defects = !params.defects.is_empty();
    let settle_t = settle_steps as f64 * h;
    let end_t = end_window as f64 * h;
    let mut tracker = impacts::Tracker::new(params.balls, settle_t);
    // Figs. 9–10 window: 100 µs before a contact enters a pit to 500 µs after
    // (and at least until it leaves the pit).
    let widths = params.defects.iter().map(|d| 2.0 * d.half_width).collect();
    let mut capture = crossing::Capture::new(params.balls, (100e-6 / h).round() as usize, (500e-6 / h).round() as usize, settle_t, widths);
    let mut y_start = vec![0.0; n];
    // The capture's powers, per ball, averaged over each step with the RK4
    // weights of its stages (so that they integrate as the state does).
    let mut stage_probe = Probe::default();
    let mut step_power = vec![crossing::BallEnergy::default(); params.balls];

    let mut first_step = 0;
    if let (Integrator::Rkf45, Some(longest)) = (sim.integrator, sim.max_step_s) {
        // Nothing is sampled before the filter's feed starts: RKF45 steps up
        // to max_step_s there, as the tolerance allows, then on the grid.
        if feed_from > 0 && longest > h {
            rkf.h_max = longest;
            let t_end = feed_from as f64 * h;
            let mut sys = |tt: f64, yy: &[f64], dy: &mut [f64], _first: bool| model.derivative(tt, yy, dy, None);
            if let StepReport::StepTooSmall { t } = rkf.advance(&mut sys, 0.0, t_end, &mut y, &mut k1) {
                return Err(SimError::StepTooSmall { time_s: t, h_min: rkf.h_min, rtol: sim.rtol });
            }
            if let Some(mut d) = check_state(&params, &l, &y, t_end, feed_from) {
                d.advice = check::advice(&params, &qs, h, feed_from, settle_steps);
                return Err(SimError::Diverged(d));
            }
            first_step = feed_from;
        }
    }
    for step in first_step..total_steps {
        let t = step as f64 * h;
        if step == settle_steps && step > 0 {
            // Where a ball spall sits is defined on the track as recording starts.
            model.place_ball_spalls(&y);
        }
        let in_window = step >= settle_steps && step < end_window && (step - settle_steps) % m as u64 == 0;
        let want_probe = in_window || (has_defects && step >= settle_steps && step <= end_window);
        let capturing = want_probe && has_defects && t < end_t && !capture.done();
        if capturing {
            y_start.copy_from_slice(&y);
            step_power.iter_mut().for_each(|e| *e = crossing::BallEnergy::default());
        }
        {
            let rk4_weights = sim.integrator == Integrator::Rk4;
            let mut stage = 0usize;
            let mut sys = |tt: f64, yy: &[f64], dy: &mut [f64], first: bool| {
                if !capturing {
                    model.derivative(tt, yy, dy, if first && want_probe { Some(&mut probe) } else { None });
                    return;
                }
                let pr = if first { &mut probe } else { &mut stage_probe };
                model.derivative(tt, yy, dy, Some(&mut *pr));
                // RK4: stages weighted 1, 2, 2, 1 (/6); otherwise the step's start alone.
                let w = if rk4_weights { [1.0, 2.0, 2.0, 1.0].get(stage).map_or(0.0, |w| w / 6.0) } else if stage == 0 { 1.0 } else { 0.0 };
                stage += 1;
                if w == 0.0 {
                    return;
                }
                for (j, e) in step_power.iter_mut().enumerate() {
                    let o = l.ball(j);
                    e.add(w, &pr.balls[j], energy::ball_power(&model, j, &yy[o..o + BALL_STRIDE], &dy[o..o + BALL_STRIDE]));
                }
            };
            if step == settle_steps {
                for j in 0..params.balls {
                    theta_start[j] = y[l.ball(j) + ball::THETA];
                    psi_start[j] = y[l.ball(j) + ball::PSI];
                }
                phi_start = y[l.cage()];
            }
            if step == end_window {
                for j in 0..params.balls {
                    theta_end[j] = y[l.ball(j) + ball::THETA];
                    psi_end[j] = y[l.ball(j) + ball::PSI];
                }
                phi_end = y[l.cage()];
            }
            match sim.integrator {
                Integrator::Rk4 => {
                    rk4.step(&mut sys, t, h, &mut y);
                    k1.copy_from_slice(rk4.k1());
                }
                Integrator::Rkf45 => {
                    if let StepReport::StepTooSmall { t } = rkf.advance(&mut sys, t, t + h, &mut y, &mut k1) {
                        return Err(SimError::StepTooSmall { time_s: t, h_min: rkf.h_min, rtol: sim.rtol });
                    }
                }
            }
        }
        if let Some(mut d) = check_state(&params, &l, &y, (step + 1) as f64 * h, step + 1) {
            d.advice = check::advice(&params, &qs, h, step + 1, settle_steps);
            return Err(SimError::Diverged(d));
        }
        if want_probe && has_defects {
            tracker.observe(t, h, &probe);
            if t < end_t && !capture.done() {
                let orbit: Vec<f64> = (0..params.balls).map(|j| k1[l.ball(j) + ball::THETA]).collect();
                // Kinetic energy at the start of the step, powers over it.
                let energy = (0..params.balls)
                    .map(|j| {
                        let o = l.ball(j);
                        crossing::BallEnergy { kinetic: energy::ball_kinetic_energy(&model, j, &y_start[o..o + BALL_STRIDE]), ..step_power[j] }
                    })
                    .collect();
                capture.push(t, model.sensor_acceleration(&k1), orbit, &probe.balls, energy);
            }
        }
        // The signal: housing acceleration at the start of this step.
        if step >= feed_from {
            let [ay, az] = model.sensor_acceleration(&k1);
            let reps = if step == feed_from { pad + 1 } else { 1 };
            for _ in 0..reps {
                if let Some(v) = decimator.push(ay) {
                    acc_y.push(v);
                }
                if let Some(v) = dec_z.push(az) {
                    acc_z.push(v);
                }
            }
        }
        if in_window {
            let b1 = &probe.balls[0];
            series.time_s.push(t);
            series.shaft_revolutions.push(t * shaft / std::f64::consts::TAU);
            // State at the start of the step: k1 was evaluated there, and the
            // state itself has since moved on; rebuild the rates from k1.
            series.cage_speed.push(k1[l.cage()]);
            series.ball_orbit_speed.push(k1[l.ball(0) + ball::THETA]);
            series.inner_load.push(b1.inner_load);
            series.outer_load.push(b1.outer_load);
            series.inner_angle_deg.push(b1.inner_angle_tan.atan().to_degrees());
            series.outer_angle_deg.push(b1.outer_angle_tan.atan().to_degrees());
            if let Some(d) = params.defects.first() {
                let (j, load) = defect_zone(&params, d, &l, &y, &probe, t);
                series.defect_zone_load.push(load);
                series.defect_zone_orbit_speed.push(k1[l.ball(j) + ball::THETA]);
            }
            for bp in &probe.balls {
                angle_sum[0] += bp.inner_angle_tan.atan();
                angle_sum[1] += bp.outer_angle_tan.atan();
                load_sum[0] += bp.inner_load;
                load_sum[1] += bp.outer_load;
            }
            angle_count += probe.balls.len() as u64;
        }
        if step % 4096 == 0 || step + 1 == total_steps {
            crate::interrupt::check();
            if let Some(p) = progress.as_deref_mut() {
                p(step + 1, total_steps);
            }
        }
    }
    if end_window >= total_steps {
        for j in 0..params.balls {
            theta_end[j] = y[l.ball(j) + ball::THETA];
            psi_end[j] = y[l.ball(j) + ball::PSI];
        }
        phi_end = y[l.cage()];
    }
    let wall = start.elapsed().as_secs_f64();
    acc_y.truncate(n_out as usize);
    acc_z.truncate(n_out as usize);
    series.housing_acceleration_y = acc_y;
    series.housing_acceleration_z = acc_z;
    // The sensor's rate, when it is not a whole divisor of the step rate.
    let mut recorded = case.clone();
    if let Some(fs) = sim.sample_rate_hz {
        let fo = sim.output_rate_hz as usize;
        let r = |x: &[f64]| resample(x, fo, fs as usize).map_err(|e| SimError::Resample(format!("simulation.sample_rate_hz = {fs}: {e}")));
        series.resampled_y = r(&series.housing_acceleration_y)?;
        series.resampled_z = r(&series.housing_acceleration_z)?;
        series.resampled_rate_hz = Some(fs);
        recorded.simulation.output_rate_hz = fs;
    }

    let window = window_steps as f64 * h;
    let orbit: Vec<f64> = theta_start.iter().zip(&theta_end).map(|(a, b)| (b - a) / window).collect();
    let cage_speed = (phi_end - phi_start) / window;
    let spin: Vec<f64> = psi_start.iter().zip(&psi_end).map(|(a, b)| (b - a) / window).collect();
    let stats = summary::WindowStats {
        orbit_speeds: orbit,
        spin_speeds: spin,
        cage_speed,
        inner_angle: angle_sum[0] / angle_count.max(1) as f64,
        outer_angle: angle_sum[1] / angle_count.max(1) as f64,
        inner_load: load_sum[0] / angle_count.max(1) as f64,
        outer_load: load_sum[1] / angle_count.max(1) as f64,
        steps: total_steps,
        wall_seconds: wall,
        accepted: rkf.accepted,
        rejected: rkf.rejected,
        largest_step: rkf.largest_step,
        housing_rms: (series.housing_acceleration_y.iter().chain(&series.housing_acceleration_z).map(|a| a * a).sum::<f64>()
            / (2 * series.housing_acceleration_y.len()).max(1) as f64)
            .sqrt(),
        cage_speed_oscillation: summary::std(&series.cage_speed),
        backend: "cpu-f64".into(),
    };
    let impact_stats = tracker.stats(params.defects.len());
    let crossing = capture.finish();
    let mut summary = Summary::new(case, &qs, &stats);
    summary.impacts = impact_stats;
    summary.step_reason = step_plan.reason.clone();
    summary.step_plan = step_plan.auto.then_some(step_plan);
    summary.crossing = crossing.as_ref().map(summary::CrossingSummary::new);
    if !params.defects.is_empty() {
        summary.envelope = if series.resampled_rate_hz.is_some() {
            analysis::envelope_model(&recorded, Some(&summary), &series.resampled_y, &series.resampled_z)
        } else {
            analysis::envelope_model(case, Some(&summary), &series.housing_acceleration_y, &series.housing_acceleration_z)
        };
    }
    Ok(Output { summary, series, quasi_static: qs, impacts: tracker.impacts, crossing })
}

/// The ball nearest the defect and its load on the defective race.
fn defect_zone(p: &Params<f64>, d: &crate::model::params::DefectParams<f64>, l: &crate::model::Layout, y: &[f64], probe: &Probe<f64>, t: f64) -> (usize, f64) {
    use crate::model::params::DefectSite;
    use crate::model::real::wrap_angle;
    match d.site {
        DefectSite::Ball { ball, .. } => (ball, probe.balls[ball].outer_load.max(probe.balls[ball].inner_load)),
        DefectSite::Outer | DefectSite::Inner => {
            let theta_d = if d.site == DefectSite::Inner { d.angle + p.shaft_speed * t } else { d.angle };
            let j = (0..p.balls)
                .min_by(|&a, &b| {
                    let th = |j: usize| wrap_angle(theta_d - y[l.ball(j) + ball::THETA]).abs();
                    th(a).total_cmp(&th(b))
                })
                .unwrap_or(0);
            let b = &probe.balls[j];
            (j, if d.site == DefectSite::Inner { b.inner_load } else { b.outer_load })
        }
    }
}
