//! `simulation.step_s = "auto"`: the step a case needs, chosen before the
//! run (docs/model.md §7), reported in the summary, shared by an
//! ensemble, and (ignored, minutes) as fast and as accurate as promised.

use ballpass::config::{load_case, Case, StepSize};
use ballpass::ensemble::common_step;
use ballpass::sim::{self, step};

fn case(sets: &[&str]) -> Case {
    let v: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    load_case(Some("niu2015"), None, &v).unwrap()
}

const SPALL: [&str; 4] = ["defect.race=outer", "defect.width_m=1e-3", "defect.depth_m=1e-4", "defect.angle_deg=100"];

#[test]
fn auto_is_the_default_and_divides_the_output_interval() {
    let c = case(&[]);
    assert_eq!(c.simulation.step_s, StepSize::Auto);
    let (resolved, plan) = step::resolve(&c).unwrap();
    assert!(plan.auto);
    let h = plan.step_s;
    assert_eq!(resolved.simulation.step_s, StepSize::Seconds(h));
    let ratio = 1.0 / (c.simulation.output_rate_hz * h);
    assert!((ratio - ratio.round()).abs() < 1e-9 && ratio >= 1.0, "1/(rate·h) = {ratio}");
    // Within the safety factor of the tightest limit, and not more than one divisor below it.
    let tau = plan.limits.iter().map(|l| l.time_s).fold(f64::INFINITY, f64::min);
    let target = step::SAFETY_FACTOR * tau;
    assert!(h <= target * (1.0 + 1e-12), "h = {h:e} above {target:e}");
    let next = 1.0 / (c.simulation.output_rate_hz * (ratio.round() - 1.0));
    assert!(ratio.round() == 1.0 || next > target, "a larger divisor {next:e} was allowed");
    assert!(plan.reason.contains(&plan.limit) && plan.reason.contains("safety factor"), "{}", plan.reason);
    // A given step wins.
    let (_, given) = step::resolve(&case(&["simulation.step_s=1e-6"])).unwrap();
    assert!(!given.auto);
    assert_eq!(given.step_s, 1e-6);
}

#[test]
fn a_defect_edge_needs_a_finer_step_than_the_healthy_bearing() {
    let healthy = step::resolve(&case(&[])).unwrap().1;
    let spall = step::resolve(&case(&SPALL)).unwrap().1;
    assert_eq!(spall.limit, "outer defect edge", "{:?}", spall.limits);
    assert!(spall.step_s < healthy.step_s, "{} vs {}", spall.step_s, healthy.step_s);
    // Contact, traction and cage limits are all there.
    for name in ["contact", "traction", "cage pocket", "cage land"] {
        assert!(healthy.limits.iter().any(|l| l.name == name), "{name} missing from {:?}", healthy.limits);
    }
}

#[test]
fn the_summary_and_its_json_say_which_step_and_why() {
    let out = sim::run(&case(&["simulation.settle_s=0", "simulation.duration_s=0.001"]), None).unwrap();
    let s = &out.summary;
    assert!(s.step_reason.starts_with("auto:"), "{}", s.step_reason);
    let v = serde_json::to_value(s).unwrap();
    assert_eq!(v["step_s"].as_f64(), Some(s.step_s));
    assert!(v["step_plan"]["limits"].as_array().is_some_and(|l| !l.is_empty()), "{v}");
    assert!(v["simulated_seconds_per_second"].as_f64().is_some_and(|x| x > 0.0));
    // Steps taken at the chosen step: the recorded millisecond and the filter's tail.
    assert!(s.steps as f64 * s.step_s >= 0.001 && s.steps as f64 * s.step_s < 0.002, "{} steps of {}", s.steps, s.step_s);
    let given = sim::run(&case(&["simulation.settle_s=0", "simulation.duration_s=0.001", "simulation.step_s=1e-6"]), None).unwrap().summary;
    assert!(given.step_reason.contains("as given") && given.step_plan.is_none(), "{}", given.step_reason);
}

#[test]
fn an_ensemble_shares_the_smallest_step_and_a_given_one_wins() {
    let cases = [case(&[]), case(&SPALL)];
    let healthy = step::resolve(&cases[0]).unwrap().1.step_s;
    let spall = step::resolve(&cases[1]).unwrap().1.step_s;
    let (resolved, why) = common_step(&cases).unwrap();
    for c in &resolved {
        assert_eq!(c.simulation.step_s, StepSize::Seconds(healthy.min(spall)));
    }
    assert!(why.contains("variant 1"), "{why}");
    // A step once chosen is carried by the cases with its reason: the estimate,
    // the run and the plan that follow neither solve each quasi-static start
    // again nor report the step as given, and a reference run says why too.
    let (again, why_again) = common_step(&resolved).unwrap();
    assert_eq!(why_again, why);
    assert_eq!(again, resolved);
    let mut one = resolved[0].clone();
    (one.simulation.settle_s, one.simulation.duration_s) = (0.002, 0.004);
    assert_eq!(sim::run(&one, None).unwrap().summary.step_reason, why);
    let given = [case(&["simulation.step_s=2e-6"]), case(&SPALL)];
    let (resolved, why) = common_step(&given).unwrap();
    assert!(resolved.iter().all(|c| c.simulation.step_s == StepSize::Seconds(2e-6)), "{why}");
}

#[test]
fn a_step_that_is_neither_a_number_nor_auto_is_refused_by_name() {
    let e = load_case(Some("niu2015"), None, &["simulation.step_s=fast".into()]).unwrap_err().to_string();
    assert!(e.contains("simulation.step_s") && e.contains("auto"), "{e}");
    let e = load_case(Some("niu2015"), None, &["simulation.step_s=0".into()]).unwrap_err().to_string();
    assert!(e.contains("simulation.step_s"), "{e}");
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// The promise of the default step on the Fig. 12 case and its outer
/// spall (0.05 s settling, 0.1 s recorded, one core each, run one after
/// the other so that they time the same machine).
#[test]
#[ignore = "about a minute: timings; cargo test --release --test step -- --ignored"]
fn the_default_step_is_faster_and_as_accurate_as_one_microsecond() {
    let window = ["simulation.settle_s=0.05", "simulation.duration_s=0.1"];
    let run = |extra: &[&str]| sim::run(&case(&[&window[..], extra].concat()), None).unwrap().summary;
    let fine = run(&["simulation.step_s=1e-6"]);
    let auto = run(&[]);
    let speed = fine.wall_seconds / auto.wall_seconds;
    let orbit = rel(auto.ball_orbit_speed_rad_s, fine.ball_orbit_speed_rad_s);
    println!("healthy: auto {:.3} µs, {speed:.2}× faster, orbit speed {orbit:.2e} relative", auto.step_s * 1e6);
    let fine_s = run(&[&SPALL[..], &["simulation.step_s=1e-6"]].concat());
    let auto_s = run(&SPALL);
    let speed_s = fine_s.wall_seconds / auto_s.wall_seconds;
    let dyn_bpfo = rel(auto_s.bpfo_hz_dynamic, fine_s.bpfo_hz_dynamic);
    let env_bpfo = rel(auto_s.envelope.bpfo_hz_envelope.unwrap(), fine_s.envelope.bpfo_hz_envelope.unwrap());
    let impact = rel(auto_s.impacts[0].mean_peak_force_n, fine_s.impacts[0].mean_peak_force_n);
    println!(
        "outer spall: auto {:.3} µs, {speed_s:.2}× faster, dynamic BPFO {dyn_bpfo:.2e}, envelope BPFO {env_bpfo:.2e}, mean impact force {:.2} %",
        auto_s.step_s * 1e6,
        impact * 100.0
    );
    assert!(orbit < 1e-5 && speed >= 3.0, "healthy: {speed:.2}×, orbit {orbit:e}");
    assert!(dyn_bpfo < 5e-5 && env_bpfo < 2e-4 && impact < 0.02 && speed_s >= 1.8, "spall: {speed_s:.2}×, {dyn_bpfo:e}, {env_bpfo:e}, {impact:e}");
}
