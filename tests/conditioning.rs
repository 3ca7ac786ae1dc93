//! How far a run's mean orbit speed depends on perturbations no bearing can
//! be built to: one ball 0.1 nm larger. This sets what agreement any second
//! arithmetic (the f32 kernels) can have with the f64 reference on a branch.
//!
//! Under smooth traction a set of exactly identical balls is on a knife
//! edge: their common motion is unstable, and an asymmetry of 10⁻¹⁰ m starts
//! them rattling in their pockets within the record, which moves the 60 ms
//! mean orbit speed by about 1.5·10⁻⁴. The f32 kernels' rounding is such an
//! asymmetry, and their gap to the f64 reference on that branch (1.75·10⁻⁴)
//! is this one. Balls a micrometre apart, as every real set is, are already
//! off the edge: there the same 0.1 nm moves nothing, and f32 agrees with f64
//! to 2·10⁻⁷ (`tests/gpu.rs`, "smooth traction, per-ball scatter").

use ballpass::config::load_case;
use rayon::prelude::*;

#[allow(dead_code)] // the kernel comparisons use the rest
mod branches;

/// Ball diameter deviations with `last` added to the last ball's.
fn deviations(base: &[f64; 14], last: f64) -> String {
    let mut d = *base;
    d[13] += last;
    format!("bearing.ball_diameter_deviations_m=[{}]", d.map(|x| format!("{x:e}")).join(","))
}

/// Relative change of the mean orbit speed when the last ball grows by 0.1 nm.
fn sensitivity(traction: &str, base: &[f64; 14]) -> f64 {
    let runs: Vec<f64> = [0.0, 1e-10]
        .par_iter()
        .map(|&extra| {
            let sets = [
                format!("traction.model={traction}"),
                "simulation.settle_s=0.01".into(),
                "simulation.duration_s=0.06".into(),
                deviations(base, extra),
            ];
            let case = load_case(Some("niu2015"), None, &sets).unwrap();
            ballpass::sim::run(&case, None).unwrap().summary.ball_orbit_speed_rad_s
        })
        .collect();
    (runs[1] - runs[0]).abs() / runs[0]
}

const ALIKE: [f64; 14] = [0.0; 14];

/// The scattered set the kernel comparisons use.
fn scattered() -> [f64; 14] {
    let list = branches::SCATTER.split_once('[').unwrap().1.trim_end_matches(']');
    let v: Vec<f64> = list.split(',').map(|x| x.parse().unwrap()).collect();
    v.try_into().unwrap()
}

#[test]
fn identical_balls_under_smooth_traction_are_on_a_knife_edge() {
    let alike = sensitivity("smooth", &ALIKE);
    let scattered = sensitivity("smooth", &scattered());
    let simple = sensitivity("simple", &ALIKE);
    println!("0.1 nm on one ball moves the 60 ms mean orbit speed by: smooth, identical balls {alike:.2e}; smooth, scattered balls {scattered:.2e}; simple, identical balls {simple:.2e}");
    // Measured 1.5·10⁻⁴, 5·10⁻⁹ and 1·10⁻⁷.
    assert!(alike > 5e-5, "identical balls under smooth traction are no longer sensitive ({alike:e}): tighten the kernels' bound on that branch");
    assert!(scattered < 1e-6, "scattered balls under smooth traction {scattered:e}");
    assert!(simple < 1e-6, "identical balls under simple traction {simple:e}");
}
