use anyhow::Result;
use serde_json::json;

use crate::ensemble::{self, bench, Engines};

/// Throughput against ensemble size: kernels, their CPU twin and the f64 reference.
#[derive(clap::Args, Debug)]
#[command(after_help = "\
Healthy Table-1 bearings (14 balls, 11 strips) at speeds 6000–15000 r/min, 1 µs steps; set-up and
the first dispatch excluded. The CPU paths use every core (rayon). Example:
  ballpass bench --variants 1,16,256,4096 --check
  ballpass bench --variants 1024,4096,16384,65536 --peak-gflops 51200 --json   # an H100 PCIe")]
pub struct Args {
    /// Ensemble sizes, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "1,4,16,64,256,1024,4096,16384")]
    pub variants: Vec<usize>,
    /// Ball-steps per measurement (each size takes about this much work).
    #[arg(long, default_value_t = 2.0e7)]
    pub budget: f64,
    /// Also measure the CPU f64 reference and the f32 twin at each size.
    #[arg(long, default_value_t = true, action = clap::ArgAction::Set)]
    pub cpu: bool,
    /// First check a few variants (healthy, outer, inner, ball spall) against the f64 reference.
    #[arg(long)]
    pub check: bool,
    /// The device's FP32 peak in GFLOP/s, to report the fraction reached.
    #[arg(long)]
    pub peak_gflops: Option<f64>,
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: Args) -> Result<()> {
    // The kernels wherever they can run (a CPU Vulkan device too), else the reference.
    let mut sel = ensemble::select(crate::config::Backend::Gpu).or_else(|_| ensemble::select(crate::config::Backend::Auto)).map_err(anyhow::Error::msg)?;
    eprintln!("kernels on {}: {} ({})", sel.backend, sel.adapter, sel.note);
    let work = ensemble::cost::table1();
    eprintln!(
        "counted work per ball-step: {:.0} flops (+{:.1} sqrt, {:.1} transcendental) — Model<Counted>, {} strips, mean of {} steps",
        work.flops, work.sqrts, work.transcendentals, work.strips, work.steps
    );
    // A step costs the same whatever its length: simulated seconds at the
    // default (auto) step of the Fig. 12 case scale from those at 1 µs.
    let fig12 = crate::config::load_case(Some("niu2015"), None, &[])?;
    let auto_h = crate::sim::step::resolve(&fig12)?.1.step_s;
    eprintln!("simulated s/s: variants × simulated time per wall second at the Fig. 12 case's auto step, {:.3} µs", auto_h * 1e6);
    let mut report = json!({"backend": sel.backend, "adapter": sel.adapter, "flops_per_ball_step": work.flops, "auto_step_s": auto_h,
        "sqrts_per_ball_step": work.sqrts, "transcendentals_per_ball_step": work.transcendentals, "counted_work": work});
    let mut failed = Vec::new();
    if a.check {
        let c = check(&mut sel)?;
        failed = failed_cases(&c);
        report["check"] = c;
    }
    let mut rows = Vec::new();
    if !a.json {
        println!("{:>8} {:>8} {:>14} {:>12} {:>14} {:>12} {:>14} {:>9} {:>9} {:>10}", "variants", "steps", sel.backend.clone() + " bs/s", "sim s/s", "cpu-f64 bs/s", "sim s/s", "cpu-f32 bs/s", "÷f64", "÷f32", "GFLOP/s");
    }
    for &v in &a.variants {
        let steps = bench::steps_for(v, a.budget, 32, 20_000);
        let k = match &mut sel.engine {
            Engines::Gpu(g) => Some(bench::measure_engine(g.as_mut(), v, steps).map_err(anyhow::Error::msg)?),
            Engines::Twin(t) => Some(bench::measure_engine(t, v, steps).map_err(anyhow::Error::msg)?),
            Engines::Reference => None,
        };
        let (f64p, f32p) = if a.cpu {
            // The CPU paths get the same work budget, capped so large ensembles stay quick.
            let cs = bench::steps_for(v, a.budget.min(1e7), 8, 20_000);
            (Some(bench::measure_f64(v, cs)), Some(bench::measure_twin(v, cs).map_err(anyhow::Error::msg)?))
        } else {
            (None, None)
        };
        let g = |p: &Option<bench::Point>| p.as_ref().map(|p| p.ball_steps_per_second).unwrap_or(f64::NAN);
        let (kb, fb, tb) = (g(&k), g(&f64p), g(&f32p));
        let sim = |p: &Option<bench::Point>| p.as_ref().map(|p| p.simulated_seconds_per_second * auto_h / p.step_s).unwrap_or(f64::NAN);
        let gf = k.as_ref().map(|p| p.gflops).unwrap_or(f64::NAN);
        if !a.json {
            let peak = a.peak_gflops.map(|p| format!(" ({:.1} % of peak)", 100.0 * gf / p)).unwrap_or_default();
            println!("{v:>8} {steps:>8} {kb:>14.4e} {:>12.4} {fb:>14.4e} {:>12.4} {tb:>14.4e} {:>9.2} {:>9.2} {gf:>10.2}{peak}", sim(&k), sim(&f64p), kb / fb, kb / tb);
        }
        rows.push(json!({"variants": v, "kernel": k, "cpu_f64": f64p, "cpu_f32": f32p, "ratio_to_f64": kb / fb, "ratio_to_f32": kb / tb,
            "kernel_simulated_seconds_per_second_at_auto_step": sim(&k), "cpu_f64_simulated_seconds_per_second_at_auto_step": sim(&f64p),
            "fraction_of_peak": a.peak_gflops.map(|p| gf / p)}));
    }
    report["rows"] = json!(rows);
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    }
    if !failed.is_empty() {
        anyhow::bail!("bench --check: the kernels differ from the f64 reference by more than 2e-4 (relative) on: {}", failed.join(", "));
    }
    Ok(())
}

/// The cases of a check whose verdict is not `ok`.
fn failed_cases(check: &serde_json::Value) -> Vec<String> {
    check.as_array().into_iter().flatten().filter(|row| row["ok"] != json!(true)).map(|row| row["case"].as_str().unwrap_or("?").to_string()).collect()
}

/// Healthy, outer, inner and ball-spall cases on the selected kernels
/// against the f64 reference: the largest relative differences.
fn check(sel: &mut ensemble::Selection) -> Result<serde_json::Value> {
    let short = ["simulation.settle_s=0.01", "simulation.duration_s=0.01"];
    let mk = |extra: &[&str]| {
        let mut s: Vec<String> = short.iter().map(|x| x.to_string()).collect();
        s.extend(extra.iter().map(|x| x.to_string()));
        crate::config::load_case(Some("niu2015"), None, &s)
    };
    let cases = vec![
        mk(&[])?,
        mk(&["defect.race=outer", "defect.angle_deg=100"])?,
        mk(&["defect.race=inner", "defect.angle_deg=100"])?,
        mk(&["defect.race=ball", "defect.angle_deg=90", "operating.shaft_rpm=3000"])?,
    ];
    let names = ["healthy", "outer", "inner", "ball"];
    let gpu = ensemble::run_ensemble(&cases, sel, None, &mut |_| {}, &mut |_| {}).map_err(anyhow::Error::msg)?;
    let mut out = Vec::new();
    for ((c, g), name) in cases.iter().zip(&gpu).zip(names) {
        let f = crate::sim::run(c, None)?.summary;
        let g = g.summary.as_ref().ok_or_else(|| anyhow::anyhow!("{name}: {:?}", g.diverged))?;
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        let worst = [
            rel(g.ball_orbit_speed_rad_s, f.ball_orbit_speed_rad_s),
            rel(g.cage_speed_rad_s, f.cage_speed_rad_s),
            rel(g.bpfo_hz_dynamic, f.bpfo_hz_dynamic),
            rel(g.bpfi_hz_dynamic, f.bpfi_hz_dynamic),
        ]
        .into_iter()
        .fold(0.0, f64::max);
        eprintln!("check {name:>8}: orbit {:.4} vs {:.4} rad/s, BPFO {:.3} vs {:.3} Hz — largest relative difference {worst:.2e} {}", g.ball_orbit_speed_rad_s, f.ball_orbit_speed_rad_s, g.bpfo_hz_dynamic, f.bpfo_hz_dynamic, if worst < 2e-4 { "ok" } else { "FAIL (> 2e-4)" });
        out.push(json!({"case": name, "largest_relative_difference": worst, "ok": worst < 2e-4}));
    }
    Ok(json!(out))
}

#[cfg(test)]
mod tests {
    use serde_json::json;

    #[test]
    fn a_failed_case_is_named() {
        let c = json!([{"case": "healthy", "ok": true}, {"case": "inner", "ok": false}, {"case": "ball", "ok": true}]);
        assert_eq!(super::failed_cases(&c), vec!["inner".to_string()]);
        assert!(super::failed_cases(&json!([{"case": "outer", "ok": true}])).is_empty());
    }
}
