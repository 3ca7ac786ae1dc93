//! `simulation.step_s = "auto"`: the fixed RK4 step a case needs, chosen
//! before the run from the time scales that limit it (docs/model.md §7).
//!
//! Each limit is a time τ = 1/ω of the fastest mode it names, at the
//! quasi-static loads; a load transient of duration t counts as the half
//! period of a mode, τ = t/π. The step is [`SAFETY_FACTOR`] × the smallest
//! τ, rounded down to a whole divisor of the output interval; the factor's
//! grounds are at its definition.

use serde::Serialize;

use crate::config::{Case, DefectRace, StepSize};
use crate::model::Params;
use crate::quasistatic::Solution;

/// Step over the smallest limiting time τ. At 0.9 the Fig. 12 case runs at
/// 5 µs (h/τ = 0.77; orbit speed 2·10⁻⁹ from 1 µs) and its 1.0 × 0.1 mm
/// outer spall at 2.5 µs (h/τ = 0.90; dynamic BPFO 4·10⁻⁶, envelope BPFO
/// 3·10⁻⁵, mean impact force −0.6 % from 1 µs), while 4 µs on the spall
/// (h/τ = 1.43) moves its BPFO by 2·10⁻⁵, past the 10⁻⁵ criterion
/// (README, "Step size"; `ballpass validate --steps` runs the full study).
pub const SAFETY_FACTOR: f64 = 0.9;

/// What the step of a run is and why.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct StepPlan {
    pub step_s: f64,
    /// true: chosen by `step_s = "auto"`; false: given.
    pub auto: bool,
    /// The limit that set it (e.g. "contact"), or "given".
    pub limit: String,
    /// One line for the summary.
    pub reason: String,
    /// Applied to the smallest limiting time.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub safety_factor: Option<f64>,
    /// Every limiting time τ (s), by name.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub limits: Vec<Limit>,
}

#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Limit {
    pub name: String,
    pub time_s: f64,
}

/// Linearised Hertz stiffness dQ/dδ = 1.5 K^⅔ Q^⅓ of Q = K δ^1.5.
fn hertz_stiffness(k: f64, q: f64) -> f64 {
    1.5 * k.powf(2.0 / 3.0) * q.max(0.0).cbrt()
}

/// The limiting times of a case at its quasi-static equilibrium.
pub fn limits(case: &Case, p: &Params<f64>, qs: &Solution) -> Vec<Limit> {
    let mut out = Vec::new();
    let mut push = |name: &str, rate: f64| {
        if rate.is_finite() && rate > 0.0 {
            out.push(Limit { name: name.into(), time_s: 1.0 / rate });
        }
    };
    let mb = p.ball_mass;
    let q_max = qs.balls.iter().map(|b| b.inner_load_n.max(b.outer_load_n)).fold(0.0, f64::max);
    // A ball between its two loaded contacts.
    let contact = qs.balls.iter().map(|b| hertz_stiffness(p.inner.stiffness, b.inner_load_n) + hertz_stiffness(p.outer.stiffness, b.outer_load_n)).fold(0.0, f64::max);
    push("contact", (contact / mb).sqrt());
    // Traction's slip damping dμ/du·Q at zero slip (its steepest point)
    // against the ball's mass and, at the radius, its inertia.
    let slope = p.traction.mu_over_u(0.0);
    let damping = qs.balls.iter().map(|b| slope * (b.inner_load_n.max(0.0) + b.outer_load_n.max(0.0))).fold(0.0, f64::max);
    let r = p.ball_radius;
    push("traction", damping / mb.min(p.ball_inertia / (r * r)));
    // Cage contacts carry at most what traction can push: μ at its largest
    // times the largest contact load.
    let mu_top = [1e-3, 0.1, 0.3, 1.0, 3.0, 10.0].iter().map(|&x| p.traction.mu(x * case.traction.u_m_m_s)).fold(0.0, f64::max);
    let q_cage = (mu_top * q_max).max(1e-3);
    let c = &p.cage;
    let m_pair = mb * c.mass / (mb + c.mass);
    push("cage pocket", (hertz_stiffness(c.pocket_stiffness, q_cage) / m_pair).sqrt());
    push("cage pocket damping", c.pocket_damping / m_pair);
    // Q = C δ^(10/9): dQ/dδ = (10/9) C^0.9 Q^0.1.
    let land = 10.0 / 9.0 * c.land_coefficient.powf(0.9) * q_cage.powf(0.1);
    push("cage land", (land / c.mass).sqrt());
    push("cage land damping", c.land_damping / c.mass);
    push("housing", (p.housing_stiffness / p.housing_mass).sqrt());
    for m in &p.modes {
        push("housing mode", m.omega_sq.sqrt());
    }
    // A defect: the load leaves the edge while the ball centre moves by
    // √(2 (R + r_e) δ) (the ball's and the edge's curvature against the
    // contact's deflection), at the speed of the contact over that surface;
    // the entry and the impact each take about that long, and the free
    // flight the width over the same speed.
    let cage_speed = qs.cage_speed_rad_s.abs();
    let shaft = p.shaft_speed.abs();
    for (d, dc) in p.defects.iter().zip(case.active_defects()) {
        let gamma = |angle: f64| p.ball_radius * angle.cos();
        let b0 = qs.balls.iter().max_by(|a, b| a.inner_load_n.total_cmp(&b.inner_load_n));
        let Some(b0) = b0 else { continue };
        let (race, speed, delta) = match dc.race {
            DefectRace::Outer => ("outer", cage_speed * (p.pitch_radius + gamma(b0.outer_contact_angle_deg.to_radians())), b0.outer_deflection_m),
            DefectRace::Inner => ("inner", (shaft - cage_speed).abs() * (p.pitch_radius - gamma(b0.inner_contact_angle_deg.to_radians())), b0.inner_deflection_m),
            DefectRace::Ball => {
                // Spin about the ball's own axis, from the orbit and the inner race's speed.
                let rho = p.ball_radius * p.free_contact_angle.cos() / p.pitch_radius;
                let spin = 0.5 * (p.pitch_radius / p.ball_radius) * (1.0 - rho * rho) * shaft;
                ("ball", spin * p.ball_radius, b0.inner_deflection_m.max(b0.outer_deflection_m))
            }
            DefectRace::None => continue,
        };
        if !(speed > 0.0) {
            continue;
        }
        let edge = (2.0 * (p.ball_radius + d.edge_radius) * delta.max(0.0)).sqrt();
        let flight = 2.0 * d.half_width;
        let name = format!("{race} defect edge");
        push(&name, std::f64::consts::PI * speed / edge.min(flight).max(1e-9));
    }
    out
}

/// The plan for a case whose step is `auto` (or given: then it only says so).
pub fn plan(case: &Case, p: &Params<f64>, qs: &Solution) -> StepPlan {
    let interval = 1.0 / case.simulation.output_rate_hz;
    match case.simulation.step_s {
        StepSize::Seconds(h) => given(h),
        StepSize::Auto => {
            let limits = limits(case, p, qs);
            let tightest = limits.iter().min_by(|a, b| a.time_s.total_cmp(&b.time_s)).cloned().unwrap_or(Limit { name: "output interval".into(), time_s: interval });
            let target = SAFETY_FACTOR * tightest.time_s;
            let h = divisor_at_most(interval, target);
            StepPlan {
                step_s: h,
                auto: true,
                limit: tightest.name.clone(),
                reason: format!(
                    "auto: {} limits it (τ = {:.3e} s), × safety factor {SAFETY_FACTOR} = {:.3e} s, rounded down to 1/{} of the output interval",
                    tightest.name,
                    tightest.time_s,
                    target,
                    (interval / h).round()
                ),
                safety_factor: Some(SAFETY_FACTOR),
                limits,
            }
        }
    }
}

fn given(h: f64) -> StepPlan {
    StepPlan { step_s: h, auto: false, limit: "given".into(), reason: format!("simulation.step_s = {h:e} s as given"), safety_factor: None, limits: Vec::new() }
}

/// The largest interval/n (n whole) not above `target`, and no smaller than
/// a nanosecond (the range `step_s` allows).
pub fn divisor_at_most(interval: f64, target: f64) -> f64 {
    let n = (interval / target.max(1e-9) * (1.0 - 1e-12)).ceil().max(1.0);
    interval / n
}

/// The case with its step chosen (a given step stays), and the plan.
pub fn resolve(case: &Case) -> Result<(Case, StepPlan), super::SimError> {
    if let StepSize::Seconds(h) = case.simulation.step_s {
        let mut plan = given(h);
        if let Some(why) = &case.simulation.step_reason {
            plan.reason = why.clone();
        }
        return Ok((case.clone(), plan));
    }
    let p = Params::from_case(case)?;
    let qs = crate::quasistatic::solve_case(case, &p)?;
    let plan = plan(case, &p, &qs);
    let mut c = case.clone();
    c.simulation.step_s = StepSize::Seconds(plan.step_s);
    c.simulation.step_reason = Some(plan.reason.clone());
    c.validate()?;
    Ok((c, plan))
}
