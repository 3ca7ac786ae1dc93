//! The numbers a run reports (`simulate --json`); key names are a contract.

use serde::Serialize;

use crate::bearing::kinematics::KinematicFrequencies;
use crate::bearing::Geometry;
use crate::config::{Case, Integrator};
use crate::quasistatic::Solution;

/// What a run measured over its recorded window.
pub struct WindowStats {
    pub orbit_speeds: Vec<f64>,
    /// Each ball's mean spin relative to its orbiting frame (the rate of
    /// its roll angle), rad/s; empty where the path does not keep the turns.
    pub spin_speeds: Vec<f64>,
    pub cage_speed: f64,
    pub inner_angle: f64,
    pub outer_angle: f64,
    pub inner_load: f64,
    pub outer_load: f64,
    pub steps: u64,
    pub wall_seconds: f64,
    pub accepted: u64,
    pub rejected: u64,
    /// Longest RKF45 step accepted, s.
    pub largest_step: f64,
    /// RMS of the housing acceleration over both axes.
    pub housing_rms: f64,
    /// Standard deviation of the sampled cage speed (NaN when not sampled).
    pub cage_speed_oscillation: f64,
    /// e.g. "cpu-f64", "gpu-f32".
    pub backend: String,
}

#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    pub preset: String,
    pub shaft_rpm: f64,
    pub shaft_hz: f64,
    pub axial_load_n: f64,
    pub radial_load_n: f64,
    /// Mean over balls of the mean orbit speed in the recorded window.
    pub ball_orbit_speed_rad_s: f64,
    /// Spread of the balls' mean orbit speeds (standard deviation).
    pub ball_orbit_speed_spread_rad_s: f64,
    pub cage_speed_rad_s: f64,
    /// Standard deviation of the sampled cage speed (pocket impacts).
    pub cage_speed_oscillation_rad_s: f64,
    pub pure_rolling_cage_speed_rad_s: f64,
    pub quasi_static_cage_speed_rad_s: f64,
    /// Eq. 22: (θ̇_dy − θ̇_p)/θ̇_p × 100.
    pub skidding_percent: f64,
    pub contact_angle_inner_deg: f64,
    pub contact_angle_outer_deg: f64,
    pub contact_load_inner_n: f64,
    pub contact_load_outer_n: f64,
    pub bpfo_hz_dynamic: f64,
    pub bpfi_hz_dynamic: f64,
    pub bpfo_hz_kinematic: f64,
    pub bpfi_hz_kinematic: f64,
    pub ftf_hz_kinematic: f64,
    pub bsf_hz_kinematic: f64,
    /// BSF from the balls' mean spin relative to their orbiting frame / 2π:
    /// the rate at which a spall on a ball meets each race (paths that keep
    /// the roll angle's turns: CPU f64).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bsf_hz_dynamic: Option<f64>,
    /// Spread of the balls' spin rates / 2π (standard deviation), Hz.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bsf_hz_dynamic_spread: Option<f64>,
    /// Eq. 23 against the kinematic values at α0.
    pub bpfo_relative_error_percent: f64,
    pub bpfi_relative_error_percent: f64,
    pub housing_acceleration_rms_m_s2: f64,
    pub integrator: String,
    pub backend: String,
    pub step_s: f64,
    /// How the step was set: given, or chosen by `step_s = "auto"` (sim::step).
    pub step_reason: String,
    /// The chosen step's limits (auto steps only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub step_plan: Option<super::step::StepPlan>,
    pub settle_s: f64,
    pub duration_s: f64,
    pub steps: u64,
    pub wall_seconds: f64,
    /// Balls × RK4 steps per wall second.
    pub ball_steps_per_second: f64,
    /// Simulated (settling and recorded) seconds per wall second.
    pub simulated_seconds_per_second: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rkf45_accepted_steps: Option<u64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rkf45_rejected_steps: Option<u64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rkf45_largest_step_s: Option<f64>,
    /// Per defect: spacing of successive impacts in the recorded window.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub impacts: Vec<super::SpacingStats>,
    /// The first crossing of a defect in the recorded window (Figs. 9–10).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub crossing: Option<CrossingSummary>,
    /// BPFs from the housing signal's envelope spectrum (defective bearings).
    #[serde(flatten)]
    pub envelope: super::analysis::EnvelopeSummary,
}

/// The landmarks of one crossing.
#[derive(Clone, Debug, Serialize)]
pub struct CrossingSummary {
    pub ball: usize,
    pub race: String,
    pub defect: usize,
    pub entry_time_s: f64,
    /// Load on the defective race just before entry, and its minimum while over the pit.
    pub load_before_n: f64,
    pub min_load_in_pit_n: f64,
    /// Time with no load at all on the defective race (the 'hanging' stage).
    pub hanging_s: f64,
    pub impact_time_s: Option<f64>,
    /// The contact ray's position in the pit at first touch of the exit edge (−1 … +1).
    pub progress_at_impact: Option<f64>,
    pub peak_force_n: f64,
    pub orbit_speed_at_entry_rad_s: f64,
    pub max_orbit_speed_in_pit_rad_s: f64,
    pub orbit_speed_after_impact_rad_s: f64,
    /// The smaller of the two contact loads during the crossing window.
    pub min_inner_load_n: f64,
    pub min_outer_load_n: f64,
    /// impact_time_s − entry_time_s: the interval spall-size estimators measure.
    pub entry_to_impact_s: Option<f64>,
    /// Speed of the contact point relative to the pitted surface at entry (m/s).
    pub contact_speed_m_s: f64,
    /// entry_to_impact_s over w_d / contact_speed_m_s: the share of the width
    /// the contact point travels between entry and impact (1 where an
    /// estimator w = Δt·v would be exact).
    pub entry_to_impact_ratio: Option<f64>,
    /// When the contact ray left the pit (None: still in it when the capture ended).
    pub exit_time_s: Option<f64>,
    /// The ball's energy account from entry to exit (J): its kinetic energy
    /// (translation and rotation, inertial) before and after, and the work
    /// done on it by traction and by contact damping at both races, by the
    /// elastic forces of the pit's entry edge, exit edge and bottom, of the
    /// unpitted raceways, and by its pocket; the residual is the change in
    /// kinetic energy minus the sum of the works (the quadrature's error).
    pub kinetic_energy_before_j: f64,
    pub kinetic_energy_after_j: f64,
    pub traction_work_j: f64,
    pub damping_work_j: f64,
    pub entry_edge_work_j: f64,
    pub exit_edge_work_j: f64,
    /// entry_edge_work_j + exit_edge_work_j.
    pub edge_work_j: f64,
    pub bottom_work_j: f64,
    pub raceway_work_j: f64,
    pub pocket_work_j: f64,
    pub energy_residual_j: f64,
}

/// Work from row `a` to row `b` of a power averaged over each step `h`.
fn work(p: &[f64], a: usize, b: usize, h: f64) -> f64 {
    p[a..b].iter().sum::<f64>() * h
}

impl CrossingSummary {
    pub fn new(c: &super::Crossing) -> Self {
        let in_pit: Vec<usize> = (0..c.time_s.len()).filter(|&i| c.progress[i].is_finite()).collect();
        let first = in_pit.first().copied().unwrap_or(0);
        let last = in_pit.last().copied().unwrap_or(0);
        let load = if c.race == "inner" { &c.inner_load } else { &c.outer_load };
        let h = if c.time_s.len() > 1 { c.time_s[1] - c.time_s[0] } else { 0.0 };
        let impact = (first..=last).find(|&i| c.exit_edge_load[i] > 0.0);
        let peak_i = (first..c.time_s.len()).max_by(|&a, &b| load[a].total_cmp(&load[b])).unwrap_or(first);
        let after = impact.map(|i| (i..c.time_s.len()).take((20e-6 / h.max(1e-12)) as usize).map(|k| c.orbit_speed[k]).fold(f64::INFINITY, f64::min));
        // The crossing ends at the first row off the pit (or the capture's last row).
        let exit = (last + 1 < c.time_s.len()).then_some(last + 1);
        let end = exit.unwrap_or(last);
        let w = |p: &[f64]| work(p, first, end, h);
        let (traction, damping, entry, exit_edge, bottom, raceway, pocket) =
            (w(&c.traction_power), w(&c.damping_power), w(&c.entry_edge_power), w(&c.exit_edge_power), w(&c.bottom_power), w(&c.raceway_power), w(&c.pocket_power));
        let (ke0, ke1) = (c.kinetic_energy[first], c.kinetic_energy[end]);
        let speed = c.contact_speed[first];
        let entry_to_impact = impact.map(|i| c.time_s[i] - c.time_s[first]);
        CrossingSummary {
            ball: c.ball,
            race: c.race.to_string(),
            defect: c.defect,
            entry_time_s: c.time_s[first],
            load_before_n: load[first.saturating_sub(1)],
            min_load_in_pit_n: (first..=last).map(|i| load[i]).fold(f64::INFINITY, f64::min),
            hanging_s: (first..=last).filter(|&i| load[i] == 0.0).count() as f64 * h,
            impact_time_s: impact.map(|i| c.time_s[i]),
            progress_at_impact: impact.map(|i| c.progress[i]),
            peak_force_n: load[peak_i],
            orbit_speed_at_entry_rad_s: c.orbit_speed[first],
            max_orbit_speed_in_pit_rad_s: (first..impact.unwrap_or(last).max(first)).map(|i| c.orbit_speed[i]).fold(f64::NEG_INFINITY, f64::max),
            orbit_speed_after_impact_rad_s: after.unwrap_or(f64::NAN),
            min_inner_load_n: c.inner_load.iter().cloned().fold(f64::INFINITY, f64::min),
            min_outer_load_n: c.outer_load.iter().cloned().fold(f64::INFINITY, f64::min),
            entry_to_impact_s: entry_to_impact,
            contact_speed_m_s: speed,
            entry_to_impact_ratio: entry_to_impact.map(|dt| dt * speed / c.width_m),
            exit_time_s: exit.map(|i| c.time_s[i]),
            kinetic_energy_before_j: ke0,
            kinetic_energy_after_j: ke1,
            traction_work_j: traction,
            damping_work_j: damping,
            entry_edge_work_j: entry,
            exit_edge_work_j: exit_edge,
            edge_work_j: entry + exit_edge,
            bottom_work_j: bottom,
            raceway_work_j: raceway,
            pocket_work_j: pocket,
            energy_residual_j: (ke1 - ke0) - (traction + damping + entry + exit_edge + bottom + raceway + pocket),
        }
    }
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

pub(crate) fn std(v: &[f64]) -> f64 {
    let m = mean(v);
    (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / v.len().max(1) as f64).sqrt()
}

impl Summary {
    pub fn new(case: &Case, qs: &Solution, w: &WindowStats) -> Self {
        let g = Geometry::from_config(&case.bearing).expect("validated");
        let kin = KinematicFrequencies::at_free_angle(&g, case.shaft_hz());
        let z = g.balls as f64;
        let orbit = mean(&w.orbit_speeds);
        let pure = g.pure_rolling_cage_speed(case.shaft_rad_s());
        let bpfo = z * orbit / std::f64::consts::TAU;
        let bpfi = z * (case.shaft_rad_s() - orbit) / std::f64::consts::TAU;
        let rkf = case.simulation.integrator == Integrator::Rkf45;
        Summary {
            preset: case.bearing.preset.clone(),
            shaft_rpm: case.operating.shaft_rpm,
            shaft_hz: case.shaft_hz(),
            axial_load_n: case.operating.axial_load_n,
            radial_load_n: case.operating.radial_load_n,
            ball_orbit_speed_rad_s: orbit,
            ball_orbit_speed_spread_rad_s: std(&w.orbit_speeds),
            cage_speed_rad_s: w.cage_speed,
            cage_speed_oscillation_rad_s: w.cage_speed_oscillation,
            pure_rolling_cage_speed_rad_s: pure,
            quasi_static_cage_speed_rad_s: qs.cage_speed_rad_s,
            skidding_percent: (orbit - pure) / pure * 100.0,
            contact_angle_inner_deg: w.inner_angle.to_degrees(),
            contact_angle_outer_deg: w.outer_angle.to_degrees(),
            contact_load_inner_n: w.inner_load,
            contact_load_outer_n: w.outer_load,
            bpfo_hz_dynamic: bpfo,
            bpfi_hz_dynamic: bpfi,
            bpfo_hz_kinematic: kin.bpfo_hz,
            bpfi_hz_kinematic: kin.bpfi_hz,
            ftf_hz_kinematic: kin.ftf_hz,
            bsf_hz_kinematic: kin.bsf_hz,
            bsf_hz_dynamic: (!w.spin_speeds.is_empty()).then(|| mean(&w.spin_speeds) / std::f64::consts::TAU),
            bsf_hz_dynamic_spread: (!w.spin_speeds.is_empty()).then(|| std(&w.spin_speeds) / std::f64::consts::TAU),
            bpfo_relative_error_percent: (bpfo - kin.bpfo_hz) / kin.bpfo_hz * 100.0,
            bpfi_relative_error_percent: (bpfi - kin.bpfi_hz) / kin.bpfi_hz * 100.0,
            housing_acceleration_rms_m_s2: w.housing_rms,
            integrator: if rkf { "rkf45".into() } else { "rk4".into() },
            backend: w.backend.clone(),
            // Runs take resolved cases (sim::step::resolve).
            step_s: case.simulation.step_s.seconds().unwrap_or(f64::NAN),
            step_reason: String::new(),
            step_plan: None,
            settle_s: case.simulation.settle_s,
            duration_s: case.simulation.duration_s,
            steps: w.steps,
            wall_seconds: w.wall_seconds,
            ball_steps_per_second: w.steps as f64 * z / w.wall_seconds.max(1e-12),
            simulated_seconds_per_second: w.steps as f64 * case.simulation.step_s.seconds().unwrap_or(f64::NAN) / w.wall_seconds.max(1e-12),
            rkf45_accepted_steps: rkf.then_some(w.accepted),
            rkf45_rejected_steps: rkf.then_some(w.rejected),
            rkf45_largest_step_s: rkf.then_some(w.largest_step),
            impacts: Vec::new(),
            crossing: None,
            envelope: Default::default(),
        }
    }
}
