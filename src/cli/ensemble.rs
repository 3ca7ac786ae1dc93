use std::path::PathBuf;

use anyhow::{bail, Result};
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::json;

use super::CaseArgs;
use crate::config::Backend;
use crate::ensemble::{self, vary};

/// Many variants of a case in lockstep on the GPU (or lavapipe, or the CPU).
#[derive(clap::Args, Debug)]
#[command(after_help = "\
Every variant is the base case with the --vary values applied; any case key can vary.
  ballpass ensemble --variants 8 --vary operating.shaft_rpm=3000:15000
  ballpass ensemble my_case.toml --variants 1024 --vary traction.mu_inf=0.02:0.08 --random --seed 7 --out runs/mu
  ballpass ensemble --variants 3 --vary traction.model=simple,gupta,smooth --json
LO:HI spreads values evenly over the variants (or uniformly at random with --random, from the
seed and each variant's index alone, as a study's uniform [[random]] draws); a,b,c cycles a list. The simulation.* settings must be
common to all variants. BALLPASS_BACKEND overrides --backend; BALLPASS_ADAPTER picks an adapter
by name.")]
pub struct Args {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Number of variants.
    #[arg(long, default_value_t = 8)]
    pub variants: usize,
    /// A key to vary: section.key=LO:HI or section.key=a,b,c (repeatable).
    #[arg(long, value_name = "SECTION.KEY=LO:HI")]
    pub vary: Vec<String>,
    /// Draw LO:HI values uniformly at random instead of evenly spaced.
    #[arg(long)]
    pub random: bool,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Where to run: auto takes a hardware GPU, else the CPU f64 reference; gpu also takes a CPU Vulkan device (lavapipe).
    #[arg(long, value_enum)]
    pub backend: Option<Backend>,
    /// Variants per chunk (default: as many as the device holds, up to 4096).
    #[arg(long)]
    pub chunk: Option<usize>,
    /// Write results.json/.csv/.parquet, the housing signals (.npy), impacts.csv and run.json here.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub overwrite: super::Overwrite,
    /// Print per-variant results as a JSON array.
    #[arg(long)]
    pub json: bool,
    #[arg(long, short)]
    pub quiet: bool,
    /// Print the estimate of memory and time (from a short calibration run
    /// on the backend) and stop before simulating.
    #[arg(long)]
    pub estimate: bool,
}

/// The built-in default: the Fig. 12 case with a 1 mm × 0.1 mm outer-race
/// spall, short records, shaft speed varied.
fn defaults(a: &mut Args) {
    if a.case.case.is_none() && a.vary.is_empty() {
        a.vary.push("operating.shaft_rpm=6000:15000".into());
        // A record of 0.1 s holds four cage periods at 6000 r/min: enough for the envelope analysis.
        for s in ["defect.race=outer", "defect.angle_deg=100", "simulation.settle_s=0.03", "simulation.duration_s=0.1"] {
            if !a.case.set.iter().any(|x| x.starts_with(s.split('=').next().unwrap())) {
                a.case.set.push(s.into());
            }
        }
    }
}

pub fn run(mut a: Args) -> Result<()> {
    defaults(&mut a);
    if a.variants == 0 {
        bail!("--variants must be at least 1");
    }
    let axes: Vec<vary::Axis> = a.vary.iter().map(|s| vary::parse_axis(s)).collect::<Result<_, _>>()?;
    let made = vary::cases(a.case.case.as_deref(), a.case.bearing.as_deref(), &a.case.set, &axes, a.variants, a.random.then_some(a.seed))?;
    let (cases, params): (Vec<_>, Vec<_>) = made.into_iter().unzip();
    // An automatic step is chosen once (each variant's quasi-static start)
    // and carried by the cases to the estimate, the run and the plan.
    let (cases, _) = ensemble::common_step(&cases).map_err(anyhow::Error::msg)?;
    if let (Some(dir), false) = (&a.out, a.estimate) {
        a.overwrite.prepare(dir, "ensemble", None, a.quiet)?;
    }
    let flag = a.backend.or(cases[0].simulation.backend).unwrap_or(crate::config::Backend::Auto);
    let mut sel = ensemble::select(flag).map_err(anyhow::Error::msg)?;
    if !a.quiet {
        eprintln!("backend {}: {} ({})", sel.backend, sel.adapter, sel.note);
    }
    ensemble::estimate::estimate(&cases, ensemble::estimate::Target::Selection(&mut sel), None)?.print(a.quiet && !a.estimate);
    if a.estimate {
        return Ok(());
    }
    let bar = if a.quiet { ProgressBar::hidden() } else { ProgressBar::new(cases.len() as u64) };
    bar.set_style(ProgressStyle::with_template("{spinner} [{bar:40}] {pos}/{len} variants {msg} eta {eta}").expect("template").progress_chars("=> "));
    let start = std::time::Instant::now();
    // Chunks arrive as they are read back, so that a failing device keeps them.
    let mut kept: Vec<ensemble::VariantResult> = Vec::new();
    let results = ensemble::run_ensemble(
        &cases,
        &mut sel,
        a.chunk,
        &mut |p| {
            bar.set_position(p.variants_done as u64);
            bar.set_message(format!("(step {}/{}) {:.3} simulated s/s", p.steps_done, p.steps, p.simulated_per_wall));
        },
        &mut |chunk| kept.extend_from_slice(chunk),
    );
    bar.finish_and_clear();
    let plan = ensemble::common_plan(&cases).map_err(anyhow::Error::msg)?;
    let results = match results {
        Ok(r) => r,
        Err(e) => {
            if let (Some(dir), false) = (&a.out, kept.is_empty()) {
                let info = json!({"backend": sel.backend, "adapter": sel.adapter, "error": e.to_string(), "variants": cases.len(), "kept": kept.len()});
                ensemble::files::write(dir, &kept, &params, &info, cases[0].simulation.output_rate_hz)?;
                eprintln!("kept the {} variants read back before the failure in {}", kept.len(), dir.display());
            }
            anyhow::bail!("{e}");
        }
    };
    let wall = start.elapsed().as_secs_f64();
    let balls: usize = cases.iter().map(|c| c.bearing.balls as usize).sum();
    let run_info = json!({
        "backend": sel.backend,
        "adapter": sel.adapter,
        "note": sel.note,
        "selftest": sel.selftest,
        "variants": cases.len(),
        "steps": plan.total_steps,
        "wall_seconds": wall,
        "ball_steps_per_second": balls as f64 * plan.total_steps as f64 / wall,
        "simulated_seconds_per_second": cases.len() as f64 * plan.total_steps as f64 * plan.step_s / wall,
        "step_s": plan.step_s,
        "step_reason": plan.step_reason,
        "varied": axes.iter().map(|x| x.key()).collect::<Vec<_>>(),
    });
    if let Some(dir) = &a.out {
        let files = ensemble::files::write(dir, &results, &params, &run_info, cases[0].simulation.output_rate_hz)?;
        if !a.quiet {
            eprintln!("wrote {} files to {}", files.len(), dir.display());
        }
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&ensemble::files::result_objects(&results, &params))?);
        return Ok(());
    }
    let diverged = results.iter().filter(|r| r.diverged.is_some()).count();
    println!(
        "{} variants on {} in {:.2} s ({:.3e} ball-steps/s, {:.4} simulated s/s; step {}){}",
        results.len(),
        sel.backend,
        wall,
        run_info["ball_steps_per_second"].as_f64().unwrap_or(0.0),
        run_info["simulated_seconds_per_second"].as_f64().unwrap_or(0.0),
        plan.step_reason,
        if diverged > 0 { format!(", {diverged} diverged") } else { String::new() }
    );
    let keys: Vec<String> = axes.iter().map(|x| x.key()).collect();
    println!(
        "{:>4}  {:>24}  {:>9} {:>10} {:>10} {:>10} {:>8} {:>8}  diagnosis",
        "#", keys.join(", "), "orbit", "BPFO dyn", "BPFO env", "BPFI dyn", "ΔBPFO%", "skid%"
    );
    for r in &results {
        let p: Vec<String> = params[r.index].iter().map(|(_, v)| short(v)).collect();
        match (&r.summary, &r.diverged) {
            (Some(s), _) => println!(
                "{:>4}  {:>24}  {:>9.3} {:>10.3} {:>10} {:>10.3} {:>+8.3} {:>+8.3}  {}",
                r.index,
                p.join(", "),
                s.ball_orbit_speed_rad_s,
                s.bpfo_hz_dynamic,
                s.envelope.bpfo_hz_envelope.map(|v| format!("{v:.3}")).unwrap_or_else(|| "—".into()),
                s.bpfi_hz_dynamic,
                s.bpfo_relative_error_percent,
                s.skidding_percent,
                s.envelope.envelope_diagnosis.as_deref().unwrap_or("—")
            ),
            (None, Some(d)) => println!("{:>4}  {:>24}  {d}", r.index, p.join(", ")),
            _ => {}
        }
    }
    Ok(())
}

/// A parameter value for the table: floats to six significant digits.
fn short(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(f) => {
            let s = format!("{:.*}", (5 - f.abs().max(1e-300).log10().floor() as i64).clamp(0, 12) as usize, f);
            if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s }
        }
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}
