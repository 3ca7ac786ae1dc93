//! The WGSL kernels, run for real on whatever wgpu adapter the machine has
//! (Mesa's lavapipe on CI), against the CPU f64 reference.

use ballpass::config::Case;
use ballpass::ensemble::{self, Engines, Selection, Variant, VariantResult};
use ballpass::kernel::Engine;
use ballpass::gpu::{context, GpuEngine};
use ballpass::integrate::Rk4;
use ballpass::model::state::ball;

fn engine() -> GpuEngine {
    let ctx = context::open(true).unwrap().expect(
        "no wgpu adapter: install Mesa's Vulkan drivers (apt-get install mesa-vulkan-drivers libvulkan1) or run scripts/test",
    );
    GpuEngine::new(ctx).unwrap()
}

fn selection(e: GpuEngine) -> Selection {
    let adapter = e.adapter();
    Selection { backend: e.backend(), engine: Engines::Gpu(Box::new(e)), adapter, note: String::new(), selftest: None }
}

mod branches;
use branches::case;

fn run_gpu(cases: &[Case], dispatch: Option<u32>, chunk: Option<usize>) -> Vec<VariantResult> {
    let mut e = engine();
    e.set_dispatch_steps(dispatch);
    let mut sel = selection(e);
    ensemble::run_ensemble(cases, &mut sel, chunk, &mut |_| {}, &mut |_| {}).unwrap()
}

const SHORT: [&str; 2] = ["simulation.settle_s=0.01", "simulation.duration_s=0.04"];

fn with(extra: &[&'static str]) -> Vec<&'static str> {
    let mut v = SHORT.to_vec();
    v.extend_from_slice(extra);
    v
}

#[test]
fn compensation_survives_the_adapters_compiler() {
    let ctx = context::open(true).unwrap().expect("adapter");
    let st = ballpass::gpu::selftest::run(&ctx).unwrap();
    println!("{}: Kahan {} (exact {}), plain {}, Kahan without the run-time one {}", ctx.describe(), st.compensated, st.exact, st.plain, st.unprotected);
    assert!(st.passed(), "{st:?}");
}

#[test]
fn wgsl_f32_agrees_with_cpu_f64() {
    let cases = vec![
        case(&with(&[])),
        case(&with(&["defect.race=outer", "defect.angle_deg=100"])),
        // Per-ball sizes within a tolerance class on this one.
        case(&with(&["defect.race=inner", "defect.angle_deg=100", "bearing.ball_diameter_deviations_m=[1e-6,-5e-7,0,2e-7,0,0,-1e-6,0,3e-7,0,0,0,-2e-7,0]"])),
        case(&with(&["defect.race=ball", "defect.angle_deg=90", "operating.shaft_rpm=3000"])),
        // Every distributed source and a flexible housing mode.
        case(&with(&[
            "defect.race=outer",
            "defect.angle_deg=100",
            "waviness.inner_rms_m=1e-7",
            "waviness.outer_rms_m=1e-7",
            "waviness.ball_rms_m=5e-8",
            "roughness.inner_rms_m=5e-8",
            "roughness.outer_rms_m=5e-8",
            "roughness.ball_rms_m=3e-8",
            "shaft.imbalance_kg_m=2e-5",
            "shaft.misalignment_2x_n=5",
            "housing.mode=[{frequency_hz = 4000.0, damping_ratio = 0.02, mass_kg = 0.5, participation = 0.3, sensor_participation = 1.0}]",
        ])),
    ];
    assert_agree(&cases);
}

/// Every model branch (tests/branches), in one ensemble: the kernel against the f64
/// reference in orbit speed and dynamic BPFs, cage speed and contact angles. A longer
/// validation (minutes on lavapipe): `cargo test --release --test gpu -- --ignored --nocapture`.
#[test]
#[ignore]
fn every_branch_agrees_with_cpu_f64() {
    // A 60 ms record: over 20 ms the unloaded balls' fluctuating slip under a radial load
    // moves the window's mean orbit speed by up to 6·10⁻⁵ between f32 and f64 (more than the
    // bound below), over 80 ms by 1·10⁻⁵, so the record is 60 ms long.
    let window = ["simulation.settle_s=0.01", "simulation.duration_s=0.06"];
    // The ball spall at 3000 r/min, as in the other ball-spall comparison: at 15,000 its
    // impacts make the run chaotic (2.8·10⁻⁵ over 60 ms there).
    let ball_spall_speed = [("ball spall", "operating.shaft_rpm=3000")];
    let dir = tempfile::tempdir().unwrap();
    let (branches, cases): (Vec<&str>, Vec<Case>) = branches::cases(dir.path(), &window, &ball_spall_speed).into_iter().unzip();
    // The f64 references on the other cores while the kernels run.
    let (gpu, reference) = rayon::join(|| run_gpu(&cases, None, None), || {
        use rayon::prelude::*;
        // At the step the ensemble shares (the smallest `auto` step of its variants).
        let stepped = ensemble::common_step(&cases).unwrap().0;
        stepped.par_iter().map(|c| ballpass::sim::run(c, None).unwrap().summary).collect::<Vec<_>>()
    });
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    let mut worst = Vec::new();
    for ((name, f), g) in branches.iter().zip(&reference).zip(&gpu) {
        let g = g.summary.as_ref().unwrap_or_else(|| panic!("{name}: {:?}", g.diverged));
        let tight = [rel(g.ball_orbit_speed_rad_s, f.ball_orbit_speed_rad_s), rel(g.bpfo_hz_dynamic, f.bpfo_hz_dynamic), rel(g.bpfi_hz_dynamic, f.bpfi_hz_dynamic)];
        let loose = [rel(g.cage_speed_rad_s, f.cage_speed_rad_s), rel(g.contact_angle_inner_deg, f.contact_angle_inner_deg), rel(g.contact_angle_outer_deg, f.contact_angle_outer_deg)];
        let (t, l) = (tight.iter().cloned().fold(0.0, f64::max), loose.iter().cloned().fold(0.0, f64::max));
        println!("{name:>33}: orbit/BPFs within {t:.2e}, cage/angles within {l:.2e}");
        worst.push((name, t, l));
    }
    for (name, t, l) in worst {
        // One bound for every branch but smooth traction with exactly identical balls. There
        // the balls' common motion is unstable: an asymmetry of 10⁻¹⁰ m (one ball 0.1 nm
        // larger) sets them rattling in their pockets and moves the f64 mean orbit speed by
        // 1.5·10⁻⁴ (tests/conditioning.rs), and f32's rounding is such an asymmetry. With the
        // balls a micrometre apart ("smooth traction, per-ball scatter") the same branch is
        // well conditioned and meets the common bound.
        let bound = if *name == "smooth traction" { 3e-4 } else { 2e-5 };
        assert!(t < bound, "{name}: orbit speed or dynamic BPF {t:e} relative from the f64 reference");
        assert!(l < 5e-4, "{name}: cage speed or contact angle {l:e} relative from the f64 reference");
    }
}

#[test]
fn a_filter_longer_than_the_kernel_holds_is_refused_at_load() {
    let c = case(&SHORT);
    let mut plan = ensemble::common_plan(std::slice::from_ref(&c)).unwrap();
    let v = Variant::prepare(&c, &plan).unwrap();
    let mut e = engine();
    assert!(e.load(&[v.gpu], &[v.surfaces], &[v.init.clone()], &plan).is_ok(), "{} slots fit", plan.slots);
    plan.slots = 1000;
    let err = e.load(&[v.gpu], &[v.surfaces], &[v.init.clone()], &plan).err().expect("refused").to_string();
    assert!(err.contains("1000 slots") && err.contains("--backend cpu"), "{err}");
}

/// A 3.5 mm × 0.1 mm outer spall, F_a = 1000 N: the ball drops into the
/// pit, hangs free of both races and strikes the far lip at kN.
const WIDE: [&str; 4] = ["defect.race=outer", "defect.angle_deg=90", "defect.width_m=3.5e-3", "operating.axial_load_n=1000"];

#[test]
fn a_wide_spall_agrees_with_cpu_f64() {
    // At 3000 r/min the run is not chaotic (a 10⁻⁶° shift of the spall
    // moves the f64 orbit speed by 10⁻⁷), so the summaries must agree as
    // closely as the narrow spall's; the record is too short for the
    // envelope, and the ball bounces on the far lip several times per
    // crossing, so impacts are compared by count and mean force.
    let mut sets = WIDE.to_vec();
    sets.extend_from_slice(&["operating.shaft_rpm=3000", "simulation.settle_s=0.005", "simulation.duration_s=0.02"]);
    let c = case(&sets);
    let g = run_gpu(std::slice::from_ref(&c), None, None).remove(0);
    let g = g.summary.unwrap_or_else(|| panic!("{:?}", g.diverged));
    let f = ballpass::sim::run(&c, None).unwrap().summary;
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    let d = [
        ("orbit", rel(g.ball_orbit_speed_rad_s, f.ball_orbit_speed_rad_s), 2e-5),
        ("BPFO", rel(g.bpfo_hz_dynamic, f.bpfo_hz_dynamic), 2e-5),
        ("BPFI", rel(g.bpfi_hz_dynamic, f.bpfi_hz_dynamic), 2e-5),
        ("cage", rel(g.cage_speed_rad_s, f.cage_speed_rad_s), 2e-4),
        ("alpha_i", rel(g.contact_angle_inner_deg, f.contact_angle_inner_deg), 2e-4),
        ("alpha_o", rel(g.contact_angle_outer_deg, f.contact_angle_outer_deg), 2e-4),
    ];
    println!("3.5 mm spall, 3000 r/min: {}", d.iter().map(|(k, v, _)| format!("{k} {v:.2e}")).collect::<Vec<_>>().join(", "));
    for (k, v, bound) in d {
        assert!(v < bound, "{k}: relative difference {v:e}");
    }
    let (a, b) = (&g.impacts[0], &f.impacts[0]);
    println!("   impacts {} vs {}, mean peak force {:.0} N vs {:.0} N", a.impacts, b.impacts, a.mean_peak_force_n, b.mean_peak_force_n);
    assert!(b.impacts >= 6 && a.impacts.abs_diff(b.impacts) <= 2, "{} vs {} impacts", a.impacts, b.impacts);
    assert!(rel(a.mean_peak_force_n, b.mean_peak_force_n) < 0.02);
}

#[test]
fn trajectories_agree_through_a_wide_spall_crossing() {
    // 15,000 r/min: the first ball strikes the far lip at 6.8 kN after
    // 0.34 ms, then hits the inner race at 9 kN and the outer at 9 kN. From
    // there the run is chaotic: differences grow some thirtyfold every
    // 0.15 ms (the kernel and its CPU f32 twin, 4·10⁻¹¹ m apart at 0.45 ms,
    // are 1.3·10⁻⁸ m and 1.3·10⁻⁴ in orbit speed apart at 1 ms; a 10⁻⁶°
    // shift of the spall moves the f64 mean orbit speed over 40 ms by
    // 3·10⁻³). So kernel and f64 are compared state by state through the
    // lip impact and the first bounce, at 0.45 ms.
    let mut sets = WIDE.to_vec();
    sets.extend_from_slice(&["operating.shaft_rpm=15000", "simulation.settle_s=0.00045", "simulation.duration_s=0.0007"]);
    let (pos, speed, spin) = trajectory_gap(&case(&sets));
    println!("after 0.45 ms through a 3.5 mm spall: ball positions within {pos:.2e} m, orbit speeds {speed:.2e}, spins {spin:.2e} (relative)");
    assert!(pos < 5e-9, "positions {pos:e} m");
    assert!(speed < 2e-5 && spin < 2e-5, "speeds {speed:e}, spins {spin:e}");
}

/// Orbit speeds and dynamic BPFs within 5·10⁻⁵, cage speeds and contact angles
/// within 2·10⁻⁴, envelope BPFs within a tenth of a bin, impact rates within 2·10⁻³.
fn assert_agree(cases: &[Case]) {
    let gpu = run_gpu(cases, None, None);
    let stepped = ensemble::common_step(cases).unwrap().0;
    for (c, g) in stepped.iter().zip(&gpu) {
        let f = ballpass::sim::run(c, None).unwrap().summary;
        let g = g.summary.as_ref().unwrap_or_else(|| panic!("{:?}", g.diverged));
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        let d = [
            ("orbit", rel(g.ball_orbit_speed_rad_s, f.ball_orbit_speed_rad_s), 5e-5),
            ("cage", rel(g.cage_speed_rad_s, f.cage_speed_rad_s), 2e-4),
            ("BPFO", rel(g.bpfo_hz_dynamic, f.bpfo_hz_dynamic), 5e-5),
            ("BPFI", rel(g.bpfi_hz_dynamic, f.bpfi_hz_dynamic), 5e-5),
            ("alpha_i", rel(g.contact_angle_inner_deg, f.contact_angle_inner_deg), 2e-4),
            ("alpha_o", rel(g.contact_angle_outer_deg, f.contact_angle_outer_deg), 2e-4),
        ];
        println!("{:?} defect: {}", c.defect.first().map(|d| d.race), d.iter().map(|(k, v, _)| format!("{k} {v:.2e}")).collect::<Vec<_>>().join(", "));
        for (k, v, bound) in d {
            assert!(v < bound, "{k}: relative difference {v:e} (bound {bound:e})");
        }
        // Envelope BPFs within a tenth of a bin (fs/N = 25 Hz here).
        let bin = c.simulation.output_rate_hz / (c.simulation.duration_s * c.simulation.output_rate_hz).floor();
        // The defect's own line: BPFO for the outer race, BPFI for the inner.
        let race = c.defect.first().map(|d| d.race);
        for (name, a, b, own) in [
            ("BPFO", g.envelope.bpfo_hz_envelope, f.envelope.bpfo_hz_envelope, race == Some(ballpass::config::DefectRace::Outer)),
            ("BPFI", g.envelope.bpfi_hz_envelope, f.envelope.bpfi_hz_envelope, race == Some(ballpass::config::DefectRace::Inner)),
        ] {
            if own {
                let (a, b) = (a.expect("line found on the GPU"), b.expect("line found on the CPU"));
                println!("   envelope {name} {a:.3} Hz vs {b:.3} Hz ({:.3} bin)", (a - b).abs() / bin);
                assert!((a - b).abs() < 0.1 * bin, "{name}: {a} vs {b}");
            }
        }
        assert_eq!(g.envelope.envelope_diagnosis, f.envelope.envelope_diagnosis);
        for (a, b) in g.impacts.iter().zip(&f.impacts) {
            println!("   impact rate {:.3} Hz vs {:.3} Hz", a.impact_rate_hz, b.impact_rate_hz);
            assert!(rel(a.impact_rate_hz, b.impact_rate_hz) < 2e-3);
        }
        assert_eq!(g.impacts.len(), f.impacts.len());
    }
}

#[test]
fn trajectories_agree_over_the_first_milliseconds() {
    // 2 ms of the outer-spall case, state by state (only the settling is
    // advanced; the record must hold one ball pass to be a valid run).
    let c = case(&["simulation.settle_s=0.002", "simulation.duration_s=0.002", "defect.race=outer", "defect.angle_deg=100"]);
    let (pos, speed, spin) = trajectory_gap(&c);
    println!("after 2 ms: ball positions within {pos:.2e} m, orbit speeds {speed:.2e}, spins {spin:.2e} (relative)");
    assert!(pos < 5e-9, "positions {pos:e} m");
    assert!(speed < 2e-5 && spin < 2e-5, "speeds {speed:e}, spins {spin:e}");
}

/// The largest differences between the kernel's and the f64 RK4's ball
/// states at the end of the settling time: positions (m), orbit speeds and
/// spins (relative).
fn trajectory_gap(c: &Case) -> (f64, f64, f64) {
    let plan = ensemble::common_plan(std::slice::from_ref(&c)).unwrap();
    let v = Variant::prepare(c, &plan).unwrap();
    let mut e = engine();
    e.load(&[v.gpu], &[v.surfaces], &[v.init.clone()], &plan).unwrap();
    let mut st = None;
    for seg in plan.segments(e.max_steps()).into_iter().take_while(|s| s.end <= plan.settle_steps) {
        let end = seg.end;
        e.submit(seg, end == plan.settle_steps).unwrap();
        st = e.collect().unwrap().snapshot.map(|mut s| s.remove(0)).or(st);
    }
    let st = st.unwrap();
    let got = ballpass::ensemble::variant::state_to_f64(&v.model, &st);
    let model = &v.model;
    let mut y = v.qs.initial_state(&model.params, &model.layout);
    let mut rk = Rk4::new(y.len());
    let mut f = |t: f64, y: &[f64], d: &mut [f64], _: bool| model.derivative(t, y, d, None);
    for i in 0..plan.settle_steps {
        rk.step(&mut f, i as f64 * plan.step_s, plan.step_s, &mut y);
    }
    let l = model.layout;
    let (mut pos, mut speed, mut spin) = (0f64, 0f64, 0f64);
    for j in 0..model.params.balls {
        let o = l.ball(j);
        pos = pos.max((got[o + ball::X] - y[o + ball::X]).abs()).max((got[o + ball::DR] - y[o + ball::DR]).abs());
        speed = speed.max((got[o + ball::THETA_DOT] - y[o + ball::THETA_DOT]).abs() / y[o + ball::THETA_DOT]);
        spin = spin.max((got[o + ball::WX] - y[o + ball::WX]).abs() / y[o + ball::WX].abs());
    }
    (pos, speed, spin)
}

#[test]
fn results_are_bit_identical_whatever_the_chunking() {
    let cases: Vec<Case> = (0..6)
        .map(|i| {
            let rpm = format!("operating.shaft_rpm={}", 9000 + 1000 * i);
            let sets = ["simulation.settle_s=0.004", "simulation.duration_s=0.004", "defect.race=outer", "defect.angle_deg=100", rpm.as_str()];
            case(&sets)
        })
        .collect();
    let a = run_gpu(&cases, None, None);
    let b = run_gpu(&cases, None, None);
    let c = run_gpu(&cases, Some(37), Some(4));
    for ((x, y), z) in a.iter().zip(&b).zip(&c) {
        let bits = |r: &VariantResult| r.signal_y.iter().chain(&r.signal_z).map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(x), bits(y), "rerun differs (variant {})", x.index);
        assert_eq!(bits(x), bits(z), "chunking changes variant {}", x.index);
        let (sx, sz) = (x.summary.as_ref().unwrap(), z.summary.as_ref().unwrap());
        assert_eq!(sx.ball_orbit_speed_rad_s.to_bits(), sz.ball_orbit_speed_rad_s.to_bits());
        assert_eq!(x.impacts, z.impacts);
    }
}

#[test]
fn a_diverging_variant_is_dropped_without_disturbing_the_others() {
    // A given 1 µs step for all (an automatic one would follow the bad housing
    // down, and the good variants with it: one plan shares one step).
    let good = case(&["simulation.settle_s=0.002", "simulation.duration_s=0.002", "simulation.step_s=1e-6"]);
    // A housing of a milligram on its 15 MN/m spring rings at 3.9·10⁶ rad/s: the
    // 1 µs step cannot follow it.
    let bad = case(&["simulation.settle_s=0.002", "simulation.duration_s=0.002", "simulation.step_s=1e-6", "housing.mass_kg=1e-6"]);
    let mixed = run_gpu(&[good.clone(), bad, good.clone()], None, None);
    let clean = run_gpu(&[good.clone(), good], None, None);
    let why = mixed[1].diverged.as_ref().expect("variant 1 diverges");
    println!("{why}");
    assert!(why.contains("variant 1") && why.contains("step") && (why.contains("housing") || why.contains("ball")), "{why}");
    assert_eq!(mixed[0].signal_y, clean[0].signal_y);
    assert_eq!(mixed[2].signal_y, clean[1].signal_y);
}

#[test]
fn impacts_of_a_wide_ball_spall_are_not_mistaken_for_divergence() {
    // Found in a data set: a 1.74 mm ball spall throws its ball at 2 m/s radially.
    // (A recorded window of at least one ball pass, which a run requires.)
    let c = case(&[
        "simulation.settle_s=0.02",
        "simulation.duration_s=0.0025",
        "operating.shaft_rpm=4989.7",
        "operating.axial_load_n=1368.6",
        "defect.race=ball",
        "defect.width_m=0.001739",
        "defect.ball=6",
        "defect.angle_deg=216.937",
    ]);
    let mut sel = ensemble::select(ballpass::config::Backend::CpuF32).unwrap();
    let r = ensemble::run_ensemble(std::slice::from_ref(&c), &mut sel, None, &mut |_| {}, &mut |_| {}).unwrap();
    assert!(r[0].diverged.is_none(), "{:?}", r[0].diverged);
}

/// `auto` never sends a run to a CPU Vulkan device: the kernels there run
/// slower than the f64 reference on the same cores. `gpu` still takes it.
#[test]
fn auto_takes_the_reference_when_the_only_vulkan_device_is_a_cpu() {
    let hardware = ballpass::gpu::context::open(false).unwrap().is_some();
    let sel = ensemble::select(ballpass::config::Backend::Auto).unwrap();
    if hardware {
        assert_ne!(sel.backend, "cpu-f64", "{}", sel.note);
        return;
    }
    assert_eq!(sel.backend, "cpu-f64", "{}", sel.note);
    if let Some(name) = ballpass::gpu::context::cpu_adapter_name() {
        assert!(sel.note.contains(&name) && sel.note.contains("--backend gpu"), "{}", sel.note);
        let gpu = ensemble::select(ballpass::config::Backend::Gpu).unwrap();
        assert_eq!(gpu.backend, "lavapipe", "{}", gpu.note);
    }
}
