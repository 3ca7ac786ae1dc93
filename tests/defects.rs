//! Localized defects (docs/model.md §6, §9, §14): the crossing sequence of Figs. 9–10,
//! finite size against point mass, impact trains at the dynamic BPFs.

use ballpass::config::load_case;
use ballpass::sim::{self, Output};

fn run(sets: &[&str]) -> Output {
    // Figs. 9–10 are sampled at the paper's 1 µs step, which the crossing's
    // step-by-step checks below count in.
    let mut all = vec!["simulation.step_s=1e-6", "simulation.settle_s=0.04", "simulation.duration_s=0.05", "defect.width_m=1e-3", "defect.depth_m=1e-4", "defect.angle_deg=100"];
    all.extend_from_slice(sets);
    let sets: Vec<String> = all.iter().map(|s| s.to_string()).collect();
    sim::run(&load_case(Some("niu2015"), None, &sets).unwrap(), None).unwrap()
}

/// Checks the sequence of docs/model.md §9 on a captured crossing; returns the
/// (load before, peak) of the defective race.
fn assert_crossing_sequence(out: &Output, race: &str) -> (f64, f64) {
    let c = out.crossing.as_ref().expect("a crossing in the window");
    assert_eq!(c.race, race);
    let s = out.summary.crossing.as_ref().unwrap();
    let load = if race == "inner" { &c.inner_load } else { &c.outer_load };
    let first = c.progress.iter().position(|p| p.is_finite()).unwrap();
    // The force drops on entry, but not at once: the ball still touches the entry edge.
    assert!(load[first + 1] > 0.8 * s.load_before_n, "1 µs in: {} of {}", load[first + 1], s.load_before_n);
    assert!(load[first + 3] < load[first], "the load falls as the ball enters");
    assert!(s.min_load_in_pit_n < 0.1 * s.load_before_n, "min in pit {}", s.min_load_in_pit_n);
    // Impact on the exit edge while the contact ray is still short of it.
    let progress = s.progress_at_impact.expect("an impact on the exit edge");
    assert!(progress < 0.9, "progress at first touch {progress}");
    assert!(s.peak_force_n > 1.5 * s.load_before_n, "impact {} vs static {}", s.peak_force_n, s.load_before_n);
    // Orbit speed, along the ball's motion relative to the pitted race: up
    // slightly on entry, sharply down at the impact. The outer race stands
    // still; the inner race overtakes its balls, so there the signs turn over
    // (the exit edge strikes the ball from behind and speeds it up).
    let sign = if race == "inner" { -1.0 } else { 1.0 };
    let impact = c.time_s.iter().position(|&t| Some(t) == s.impact_time_s).unwrap();
    let rel = |k: usize| sign * (c.orbit_speed[k] - c.orbit_speed[first]);
    let rise = (first..impact).map(rel).fold(f64::NEG_INFINITY, f64::max);
    let after = (impact..(impact + 20).min(c.time_s.len())).map(rel).fold(f64::INFINITY, f64::min);
    let drop = rel(impact) - after;
    assert!(rise > 0.0, "no speed-up on entry (relative to the race)");
    assert!(drop > 5.0 * rise, "drop at impact {drop} vs rise on entry {rise}");
    println!(
        "{race}: load before {:.1} N → min {:.1} N in the pit (hanging {:.0} µs); impact at progress {:.3} \
         ({:.3} mm short of the edge), peak {:.0} N; orbit speed relative to the race: +{:.3} rad/s on entry, −{:.3} rad/s at impact",
        s.load_before_n, s.min_load_in_pit_n, s.hanging_s * 1e6, progress, (1.0 - progress) * 0.5, s.peak_force_n, rise, drop
    );
    (s.load_before_n, s.peak_force_n)
}

#[test]
fn outer_race_crossing_follows_figure_9() {
    let out = run(&["defect.race=outer"]);
    assert_crossing_sequence(&out, "outer");
    // The impact train runs at the dynamic BPFO, near the paper's 1531–1534 Hz, not Eq. 1's 1475 Hz.
    let st = &out.summary.impacts[0];
    let bpfo = out.summary.bpfo_hz_dynamic;
    let env = out.summary.envelope.bpfo_hz_envelope.expect("a BPFO line in the envelope spectrum");
    println!(
        "impact rate {:.2} Hz (spacing std {:.3} %), BPFO from orbit speeds {:.2} Hz, envelope peak {:.2} Hz (Eq. 1: {:.2} Hz)",
        st.impact_rate_hz, st.spacing_std_percent, bpfo, env, out.summary.bpfo_hz_kinematic
    );
    assert!((st.impact_rate_hz - bpfo).abs() / bpfo < 1e-3);
    assert!((env - bpfo).abs() / bpfo < 1e-3, "envelope {env} vs dynamic {bpfo}");
    assert_eq!(out.summary.envelope.envelope_diagnosis.as_deref(), Some("outer"));
    assert!(bpfo > 1520.0 && bpfo < 1545.0, "BPFO {bpfo}");
}

#[test]
fn inner_race_crossing_keeps_the_outer_contact_loaded() {
    let out = run(&["defect.race=inner"]);
    assert_crossing_sequence(&out, "inner");
    let s = out.summary.crossing.as_ref().unwrap();
    assert!(s.min_outer_load_n > 0.0, "outer contact unloaded: {}", s.min_outer_load_n);
    let st = &out.summary.impacts[0];
    let bpfi = out.summary.bpfi_hz_dynamic;
    let env = out.summary.envelope.bpfi_hz_envelope.expect("a BPFI line");
    println!("inner: outer load ≥ {:.1} N; impact rate {:.2} Hz, BPFI from orbit speeds {:.2} Hz, envelope {:.2} Hz", s.min_outer_load_n, st.impact_rate_hz, bpfi, env);
    assert!((st.impact_rate_hz - bpfi).abs() / bpfi < 1e-3);
    assert!((env - bpfi).abs() / bpfi < 1e-3);
    assert_eq!(out.summary.envelope.envelope_diagnosis.as_deref(), Some("inner"));
}

#[test]
fn finite_size_ball_strikes_softer_than_a_point_mass() {
    let finite = run(&["defect.race=outer", "simulation.duration_s=0.005"]);
    let point = run(&["defect.race=outer", "simulation.duration_s=0.005", "defect.ball_model=point"]);
    let (f, p) = (&finite.summary.impacts, &point.summary.crossing.as_ref().unwrap());
    let finite_peak = f[0].mean_peak_force_n;
    // The point mass has no edge contact: its impact is the load when the centre leaves the pit.
    let point_peak = p.peak_force_n;
    println!("mean impact force: finite ball {finite_peak:.0} N, point mass {point_peak:.0} N");
    assert!(finite_peak < point_peak, "finite {finite_peak} vs point {point_peak}");
}

#[test]
fn ball_spall_strikes_both_races_at_twice_the_spin_frequency() {
    // At 3000 r/min both contacts share the ball's rolling track.
    let out = run(&["defect.race=ball", "defect.angle_deg=90", "operating.shaft_rpm=3000", "simulation.settle_s=0.1", "simulation.duration_s=0.05"]);
    let races: Vec<&str> = out.impacts.iter().map(|i| i.race).collect();
    assert!(races.contains(&"inner") && races.contains(&"outer"), "{races:?}");
    assert!(races.windows(2).all(|w| w[0] != w[1]), "alternating races: {races:?}");
    let st = &out.summary.impacts[0];
    let bsf = out.summary.bsf_hz_kinematic;
    println!("ball spall: impact rate {:.2} Hz vs 2 × BSF = {:.2} Hz", st.impact_rate_hz, 2.0 * bsf);
    assert!((st.impact_rate_hz - 2.0 * bsf).abs() / (2.0 * bsf) < 0.02);
    // The model's BSF for every run, from the balls' spin: the spalled
    // ball's strikes on one race come once per turn of its roll angle.
    let spin = out.summary.bsf_hz_dynamic.expect("the f64 path keeps the roll angles' turns");
    let strike = 1.0 / st.same_ball_period_s;
    println!("BSF from the spin {spin:.3} Hz, from the strikes on one race {strike:.3} Hz");
    assert!((spin - strike).abs() / strike < 2.0 * ballpass::sim::analysis::SPIN_TO_STRIKE, "spin {spin} vs strikes {strike}");
}

#[test]
fn several_defects_in_one_case() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("case.toml");
    std::fs::write(
        &p,
        "[[defect]]\nrace = \"outer\"\nwidth_m = 1e-3\ndepth_m = 1e-4\nangle_deg = 100\n\
         [[defect]]\nrace = \"inner\"\nwidth_m = 0.5e-3\ndepth_m = 1e-4\nangle_deg = 40\n\
         [simulation]\nsettle_s = 0.03\nduration_s = 0.01\n",
    )
    .unwrap();
    let case = load_case(Some(p.to_str().unwrap()), None, &[]).unwrap();
    let out = sim::run(&case, None).unwrap();
    let stats = &out.summary.impacts;
    assert_eq!(stats.len(), 2, "{stats:?}");
    let (o, i) = (&stats[0], &stats[1]);
    // Each spall is struck at its own rate. The 0.5 mm inner spall is barely
    // wider than its contact ellipse: on some crossings the exit edge is
    // touched from the entry on, with no separate impact, so the mean
    // spacing of all impacts can count a missed pass; each ball's returns
    // to the spall (z balls, one period of the ball set apart) cannot.
    let z = case.bearing.balls as f64;
    let rate = |st: &ballpass::sim::SpacingStats| z / st.same_ball_mean_spacing_s;
    println!(
        "outer: {:.2} impacts/s, {:.2} from each ball's returns, BPFO {:.2} Hz; inner: {:.2}, {:.2}, BPFI {:.2} Hz",
        o.impact_rate_hz,
        rate(o),
        out.summary.bpfo_hz_dynamic,
        i.impact_rate_hz,
        rate(i),
        out.summary.bpfi_hz_dynamic
    );
    assert!((o.impact_rate_hz - out.summary.bpfo_hz_dynamic).abs() < 0.01 * o.impact_rate_hz);
    assert!((rate(o) - out.summary.bpfo_hz_dynamic).abs() < 1e-3 * rate(o));
    assert!((rate(i) - out.summary.bpfi_hz_dynamic).abs() < 1e-3 * rate(i));
}

#[test]
fn defects_that_do_not_fit_are_rejected() {
    for (set, key) in [
        ("defect.width_m=0", "defect.width_m"),
        ("defect.depth_m=-1e-4", "defect.depth_m"),
        ("defect.depth_m=0.007", "defect.depth_m"),
        ("defect.width_m=0.02", "ball spacing"),
        ("defect.angle_deg=nan", "defect.angle_deg"),
    ] {
        let e = load_case(Some("niu2015"), None, &["defect.race=outer".into(), set.into()]).unwrap_err().to_string();
        assert!(e.contains(key), "{set}: {e}");
    }
    let e = load_case(Some("niu2015"), None, &["defect.race=ball".into(), "defect.ball=15".into()]).unwrap_err().to_string();
    assert!(e.contains("defect.ball"), "{e}");
}

#[test]
fn inner_race_spall_at_15000_rpm_is_diagnosed_inner() {
    // The speed study's set-up (examples/studies/speed.toml). Here BPFI
    // (~1966 Hz) falls within a few bins of the ball family's 3rd harmonic
    // window and BPFI − 2·f_s lands in the BPFO window: the diagnosis once
    // read `outer`. A line at h·f0 of one family but off the other's comb
    // must stay with the first.
    let out = run(&[
        "defect.race=inner",
        "defect.width_m=0.5e-3",
        "operating.shaft_rpm=15000",
        "bearing.contact_angle_deg=30",
        "bearing.inner_groove_curvature=0.52",
        "bearing.outer_groove_curvature=0.52",
        "traction.model=simple",
        "traction.mu_inf=0.08",
        "traction.u_m_m_s=1.0",
        "cage.pocket_clearance_m=0.1e-3",
        "simulation.settle_s=0.05",
        "simulation.duration_s=0.3",
    ]);
    let e = &out.summary.envelope;
    let bpfi = out.summary.bpfi_hz_dynamic;
    let env = e.bpfi_hz_envelope.expect("a BPFI line");
    println!("inner spall at 15,000 r/min: diagnosis {:?}, BPFI envelope {env:.3} Hz vs dynamic {bpfi:.3} Hz", e.envelope_diagnosis);
    assert!((env - bpfi).abs() / bpfi < 1e-3, "envelope {env} vs dynamic {bpfi}");
    assert_eq!(e.envelope_diagnosis.as_deref(), Some("inner"));
}
