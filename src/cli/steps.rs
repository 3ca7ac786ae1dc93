//! The accuracy-versus-step study behind `simulation.step_s = "auto"`
//! (`ballpass validate --steps`): healthy and spalled bearings, axial and
//! radial loads, 3000–15,000 r/min, each run at fixed steps from 1 µs up
//! to where it diverges and at its `auto` step, against a 0.25 µs reference.
//!
//! A spalled bearing's run is sensitive: a shift of the spall by 10⁻⁶°
//! moves its BPFs and impact forces by about as much as a coarser step does.
//! So each case also runs its reference perturbed (the spall, or for a
//! healthy bearing the shaft speed by 10⁻¹⁰ relative), and a step meets a
//! criterion when its error is within the criterion or within what that
//! perturbation alone does: no step can be asked to agree better than the
//! reference agrees with itself.

use anyhow::Result;
use rayon::prelude::*;
use serde_json::json;

use crate::config::load_case;
use crate::model::Params;
use crate::sim::{self, step, Summary};

/// (name, overrides) of the study's cases, all on the niu2015 bearing.
const CASES: &[(&str, &[&str])] = &[
    ("healthy, axial 2000 N, 15000 r/min", &[]),
    ("healthy, radial 2000 N, 3000 r/min", &["operating.axial_load_n=200", "operating.radial_load_n=2000", "operating.shaft_rpm=3000"]),
    ("outer spall, axial, 15000 r/min", &["defect.race=outer", "defect.width_m=1e-3", "defect.depth_m=1e-4", "defect.angle_deg=100"]),
    ("outer spall, radial, 6000 r/min", &["defect.race=outer", "defect.width_m=1e-3", "defect.depth_m=1e-4", "defect.angle_deg=180", "operating.axial_load_n=200", "operating.radial_load_n=2000", "operating.shaft_rpm=6000"]),
    ("inner spall, axial, 15000 r/min", &["defect.race=inner", "defect.width_m=1e-3", "defect.depth_m=1e-4"]),
    ("inner spall, radial, 9000 r/min", &["defect.race=inner", "defect.width_m=1e-3", "defect.depth_m=1e-4", "operating.axial_load_n=200", "operating.radial_load_n=2000", "operating.shaft_rpm=9000"]),
    ("ball spall, axial, 15000 r/min", &["defect.race=ball", "defect.width_m=1e-3", "defect.depth_m=1e-4"]),
    ("ball spall, radial, 3000 r/min", &["defect.race=ball", "defect.width_m=1e-3", "defect.depth_m=1e-4", "operating.axial_load_n=200", "operating.radial_load_n=2000", "operating.shaft_rpm=3000"]),
];

/// The fixed steps tried (s); each divides the 20 µs output interval.
const STEPS: &[f64] = &[1e-6, 2e-6, 2.5e-6, 4e-6, 5e-6, 10e-6, 20e-6];
const REFERENCE: f64 = 0.25e-6;
/// The study's criteria: BPFs within 1e-5 relative, impact forces within 2 %.
const BPF_TOL: f64 = 1e-5;
const IMPACT_TOL: f64 = 0.02;

fn rel(a: f64, b: f64) -> f64 {
    (a - b) / b
}

/// The defect family's envelope BPF and dynamic BPF of a run (None: healthy).
fn bpfs(s: &Summary, sets: &[&str]) -> (f64, Option<f64>) {
    let race = sets.iter().find_map(|s| s.strip_prefix("defect.race=")).unwrap_or("none");
    let e = &s.envelope;
    match race {
        "outer" => (s.bpfo_hz_dynamic, e.bpfo_hz_envelope),
        "inner" => (s.bpfi_hz_dynamic, e.bpfi_hz_envelope),
        "ball" => (s.bpfo_hz_dynamic, e.bsf_hz_envelope),
        _ => (s.bpfo_hz_dynamic, None),
    }
}

struct Row {
    case: usize,
    step_s: f64,
    auto: bool,
    /// The reference itself, perturbed: its errors are the case's floor.
    perturbed: bool,
    over_tau: f64,
    /// Relative errors: orbit, cage, dynamic BPF, envelope BPF, mean impact force; spacing std (points).
    errors: Option<[f64; 6]>,
    /// What the perturbation alone does to each (absolute values).
    floor: [f64; 6],
    wall_s: f64,
    note: String,
}

impl Row {
    /// Within the criterion, or within the perturbed reference's own error.
    fn passes(&self) -> bool {
        // A floor that is NaN: the perturbed reference itself lost or gained
        // the statistic (a spall that strikes a few times per record), which
        // then says nothing about the step.
        let within = |x: f64, tol: f64, floor: f64| floor.is_nan() || x.abs() <= tol.max(floor);
        self.errors.is_some_and(|e| (0..4).all(|k| within(e[k], BPF_TOL, self.floor[k])) && within(e[4], IMPACT_TOL, self.floor[4]))
    }
}

/// The errors of run `s` against the reference `r` (BPFs of the case's family).
fn errors(s: &Summary, r: &Summary, sets: &[&str]) -> [f64; 6] {
    let (d, e) = bpfs(s, sets);
    let (r_dyn, r_env) = bpfs(r, sets);
    let env = match (e, r_env) {
        (Some(a), Some(b)) => rel(a, b),
        (None, None) => 0.0,
        _ => f64::NAN,
    };
    let (imp, sp) = match (s.impacts.first(), r.impacts.first()) {
        (Some(i), Some(j)) => (rel(i.mean_peak_force_n, j.mean_peak_force_n), i.spacing_std_percent - j.spacing_std_percent),
        (None, None) => (0.0, 0.0),
        _ => (f64::NAN, f64::NAN),
    };
    [rel(s.ball_orbit_speed_rad_s, r.ball_orbit_speed_rad_s), rel(s.cage_speed_rad_s, r.cage_speed_rad_s), rel(d, r_dyn), env, imp, sp]
}

/// Runs the study and prints its table (or JSON); the largest step over the
/// smallest limiting time that meets the criteria in every case is what
/// `sim::step::SAFETY_FACTOR` may be.
pub fn run(json_out: bool) -> Result<()> {
    let base = ["simulation.settle_s=0.05", "simulation.duration_s=0.1", "simulation.output_rate_hz=50000"];
    let rows: Vec<Vec<Row>> = CASES
        .par_iter()
        .enumerate()
        .map(|(ci, (_, sets))| -> Result<Vec<Row>> {
            let load = |h: Option<f64>| {
                let mut v: Vec<String> = base.iter().chain(sets.iter()).map(|s| s.to_string()).collect();
                v.push(match h {
                    Some(h) => format!("simulation.step_s={h:e}"),
                    None => "simulation.step_s=\"auto\"".into(),
                });
                load_case(Some("niu2015"), None, &v)
            };
            let auto_case = load(None)?;
            let p = Params::from_case(&auto_case)?;
            let qs = crate::quasistatic::solve_case(&auto_case, &p)?;
            let plan = step::plan(&auto_case, &p, &qs);
            let tau = plan.limits.iter().map(|l| l.time_s).fold(f64::INFINITY, f64::min);
            let reference_case = load(Some(REFERENCE))?;
            let reference = sim::run(&reference_case, None)?.summary;
            let mut perturbed_case = reference_case.clone();
            match perturbed_case.defect.first_mut() {
                Some(d) => d.angle_deg += 1e-6,
                None => perturbed_case.operating.shaft_rpm *= 1.0 + 1e-10,
            }
            let perturbed = sim::run(&perturbed_case, None)?.summary;
            let floor = errors(&perturbed, &reference, sets).map(f64::abs);
            let mut out = vec![Row {
                case: ci,
                step_s: REFERENCE,
                auto: false,
                perturbed: true,
                over_tau: REFERENCE / tau,
                errors: Some(errors(&perturbed, &reference, sets)),
                floor,
                wall_s: perturbed.wall_seconds,
                note: String::new(),
            }];
            let mut steps: Vec<(f64, bool)> = STEPS.iter().map(|&h| (h, false)).collect();
            steps.push((plan.step_s, true));
            steps.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut diverged = false;
            for (h, auto) in steps {
                if diverged && !auto {
                    continue;
                }
                let c = if auto { auto_case.clone() } else { load(Some(h))? };
                let mut row = Row { case: ci, step_s: h, auto, perturbed: false, over_tau: h / tau, errors: None, floor, wall_s: 0.0, note: String::new() };
                match sim::run(&c, None) {
                    Ok(o) => {
                        row.errors = Some(errors(&o.summary, &reference, sets));
                        row.wall_s = o.summary.wall_seconds;
                    }
                    Err(e) => {
                        diverged = true;
                        row.note = format!("{e}").chars().take(60).collect();
                    }
                }
                out.push(row);
            }
            let ok = out.iter().filter(|r| !r.perturbed).take_while(|r| r.passes()).last().map_or(0.0, |r| r.over_tau);
            eprintln!("steps: {} done (steps up to h/τ = {ok:.2} meet the criteria)", CASES[ci].0);
            Ok(out)
        })
        .collect::<Result<_>>()?;
    // Per case, the largest h/τ up to which every step met the criteria.
    let mut factor = f64::INFINITY;
    for case in &rows {
        let mut best = 0.0;
        for r in case.iter().filter(|r| !r.perturbed) {
            if !r.passes() {
                break;
            }
            best = r.over_tau;
        }
        factor = factor.min(best);
    }
    // The criterion that matters: each case's own auto step meets it.
    let missed: Vec<&str> = rows.iter().flatten().filter(|r| r.auto && !r.passes()).map(|r| CASES[r.case].0).collect();
    let one_us = rows.iter().flatten().filter(|r| !r.perturbed && !r.auto && r.step_s == STEPS[0] && r.passes()).count();
    let verdict = || -> Result<()> {
        if missed.is_empty() {
            Ok(())
        } else {
            anyhow::bail!("the auto step misses the study's criteria in {} of {} cases: {}", missed.len(), CASES.len(), missed.join("; "))
        }
    };
    if json_out {
        let list: Vec<_> = rows
            .iter()
            .flatten()
            .map(|r| {
                let e = r.errors.unwrap_or([f64::NAN; 6]);
                json!({"case": CASES[r.case].0, "step_s": r.step_s, "auto": r.auto, "perturbed_reference": r.perturbed, "step_over_tau": r.over_tau,
                    "orbit_rel": e[0], "cage_rel": e[1], "bpf_dynamic_rel": e[2], "bpf_envelope_rel": e[3],
                    "impact_force_rel": e[4], "spacing_std_points": e[5], "wall_s": r.wall_s, "passes": r.passes(), "note": r.note})
            })
            .collect();
        println!("{}", serde_json::to_string_pretty(&json!({"rows": list, "largest_step_over_tau": factor, "safety_factor": step::SAFETY_FACTOR, "auto_misses": missed, "one_microsecond_passes": one_us}))?);
        return verdict();
    }
    println!("| case | step [µs] | h/τ | orbit | cage | BPF dyn. | BPF env. | impact force | spacing std [pts] | wall [s] | ok |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for r in rows.iter().flatten() {
        let h = format!("{:.3}{}", r.step_s * 1e6, if r.auto { " (auto)" } else if r.perturbed { " (reference, perturbed)" } else { "" });
        match r.errors {
            Some(e) => println!(
                "| {} | {h} | {:.2} | {:.1e} | {:.1e} | {:.1e} | {:.1e} | {:+.2} % | {:+.3} | {:.1} | {} |",
                CASES[r.case].0, r.over_tau, e[0], e[1], e[2], e[3], e[4] * 100.0, e[5], r.wall_s, if r.perturbed { "floor" } else if r.passes() { "yes" } else { "no" }
            ),
            None => println!("| {} | {h} | {:.2} | diverged: {} | | | | | | | no |", CASES[r.case].0, r.over_tau, r.note),
        }
    }
    println!();
    println!(
        "largest step / smallest limiting time τ up to which every step meets |BPF| ≤ {BPF_TOL:e} and |impact force| ≤ {} % \
         (or the perturbed reference's own error, the 'floor' rows) in every case: {factor:.3} (safety factor in use: {})",
        IMPACT_TOL * 100.0,
        step::SAFETY_FACTOR
    );
    println!(
        "the auto step meets the criteria in {} of {} cases, the {} µs step in {one_us}",
        CASES.len() - missed.len(),
        CASES.len(),
        STEPS[0] * 1e6
    );
    verdict()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(errors: [f64; 6], floor: [f64; 6]) -> Row {
        Row { case: 0, step_s: 1e-6, auto: true, perturbed: false, over_tau: 0.5, errors: Some(errors), floor, wall_s: 0.0, note: String::new() }
    }

    #[test]
    fn a_step_passes_within_the_criteria_or_the_perturbed_references_own_error() {
        let z = [0.0; 6];
        assert!(row([5e-6, 0.0, 5e-6, 5e-6, 0.01, 0.0], z).passes());
        assert!(!row([2e-5, 0.0, 0.0, 0.0, 0.0, 0.0], z).passes(), "orbit beyond 1e-5");
        assert!(!row([0.0, 0.0, 0.0, 0.0, 0.03, 0.0], z).passes(), "impact force beyond 2 %");
        // The reference moves 3e-5 under a 1e-6° shift of its spall: 2e-5 is within that.
        assert!(row([2e-5, 0.0, 0.0, 0.0, 0.0, 0.0], [3e-5, 0.0, 0.0, 0.0, 0.0, 0.0]).passes());
        // A statistic the step lost while the perturbed reference kept it.
        assert!(!row([0.0, 0.0, 0.0, 0.0, f64::NAN, 0.0], z).passes());
        // One the perturbed reference lost itself says nothing about the step.
        assert!(row([0.0, 0.0, 0.0, 0.0, 0.4, 0.0], [0.0, 0.0, 0.0, 0.0, f64::NAN, 0.0]).passes());
        // A diverged step never passes.
        assert!(!Row { errors: None, ..row(z, z) }.passes());
    }
}
