//! Running a study: its variants in chunks of the shared store (resumed,
//! sharded and merged there) on the selected backend; the rows, summary and
//! plots are the study's own.

use std::path::{Path, PathBuf};

use serde_json::{json, Map, Value};

use super::design::Design;
use super::spec::{StudyError, StudySpec};
use crate::config::Backend;
use crate::ensemble::{self, VariantResult};
use crate::store::{self, Kind, Store};

/// A study's chunks hold variants and nothing beside their JSON.
pub const KIND: Kind = Kind { name: "study", unit: "variants", side: &[] };

pub struct Options {
    pub out: PathBuf,
    /// `--backend`; absent: the case's `simulation.backend`, else auto.
    pub backend: Option<Backend>,
    /// (K, N): this process is shard K of N (1-based K).
    pub shard: (usize, usize),
    pub chunk: Option<usize>,
    pub quiet: bool,
}

/// What a study run did.
pub struct Outcome {
    pub variants: usize,
    pub chunks: usize,
    pub ran_chunks: usize,
    pub skipped_chunks: usize,
    pub backend: String,
    pub adapter: String,
    pub wall_seconds: f64,
    /// Variants × simulated seconds per wall second, over the chunks run now.
    pub throughput: f64,
    /// Balls × steps per wall second, over the chunks run now.
    pub ball_steps_per_second: f64,
    pub step_s: f64,
    pub step_reason: String,
    pub complete: bool,
    pub summary: Value,
}

/// The row of one variant: its parameters, every output, a diverged flag.
pub fn row(design: &Design, r: &VariantResult, values: &[(String, toml::Value)], case: &crate::config::Case) -> Value {
    let mut o = Map::new();
    o.insert("index".into(), json!(r.index));
    let races: Vec<String> = case.active_defects().map(|d| format!("{:?}", d.race).to_lowercase()).collect();
    o.insert("defects".into(), json!(if races.is_empty() { "none".to_string() } else { races.join("+") }));
    o.insert("point".into(), json!(design.point_of(r.index)));
    o.insert("sample".into(), json!(r.index % design.samples()));
    for (k, v) in values {
        o.insert(k.clone(), serde_json::to_value(v).unwrap_or(Value::Null));
    }
    o.insert("diverged".into(), json!(r.diverged.is_some()));
    o.insert("reason".into(), json!(r.diverged));
    if let Some(s) = &r.summary {
        let v = serde_json::to_value(s).unwrap_or(Value::Null);
        for k in [
            "shaft_rpm", "shaft_hz", "axial_load_n", "radial_load_n", "ball_orbit_speed_rad_s", "cage_speed_rad_s", "pure_rolling_cage_speed_rad_s",
            "skidding_percent", "contact_angle_inner_deg", "contact_angle_outer_deg", "contact_load_inner_n", "contact_load_outer_n",
            "bpfo_hz_kinematic", "bpfi_hz_kinematic", "ftf_hz_kinematic", "bsf_hz_kinematic", "bpfo_hz_dynamic", "bpfi_hz_dynamic",
            "bpfo_relative_error_percent", "bpfi_relative_error_percent", "bpfo_hz_envelope", "bpfi_hz_envelope", "bsf_hz_envelope",
            "bpfo_envelope_relative_error_percent", "bpfi_envelope_relative_error_percent", "envelope_diagnosis",
            "housing_acceleration_rms_m_s2", "backend",
        ] {
            o.insert(k.into(), v.get(k).cloned().unwrap_or(Value::Null));
        }
        if let Some(st) = s.impacts.first() {
            o.insert("impact_rate_hz".into(), json!(st.impact_rate_hz));
            o.insert("impact_spacing_std_percent".into(), json!(st.spacing_std_percent));
            o.insert("impact_mean_peak_force_n".into(), json!(st.mean_peak_force_n));
            o.insert("impact_max_peak_force_n".into(), json!(st.max_peak_force_n));
        }
        // The first crossing's landmarks and energy account, as crossing_<key>.
        if let Some(Value::Object(c)) = v.get("crossing") {
            for (k, x) in c.iter().filter(|(_, x)| x.is_number()) {
                o.insert(format!("crossing_{k}"), x.clone());
            }
        }
    }
    Value::Object(o)
}

/// Runs (the shard's share of) a study into `opts.out`.
pub fn run(study_file: &Path, opts: &Options, progress: &mut dyn FnMut(usize, usize, &str)) -> Result<Outcome, StudyError> {
    let (spec, text) = StudySpec::load(study_file)?;
    let design = Design::new(spec.clone(), study_file)?;
    let n = design.variants();
    // Every variant must resolve before anything runs, each case held.
    crate::io::check_memory(n, crate::design::HELD_VARIANT_BYTES, "study variants ([study] samples × the sweep points)").map_err(StudyError::Invalid)?;
    let mut cases = Vec::with_capacity(n);
    for i in 0..n {
        cases.push(design.variant(i)?);
    }
    // One step for the whole study (an `auto` one: the smallest any variant
    // needs), so that every chunk and every shard runs at the same step.
    let (stepped, step_reason) = ensemble::common_step(&cases.iter().map(|(c, _)| c.clone()).collect::<Vec<_>>()).map_err(|e| StudyError::Invalid(e.to_string()))?;
    for ((c, _), s) in cases.iter_mut().zip(stepped) {
        *c = s;
    }
    let plan = ensemble::common_plan(&cases.iter().map(|(c, _)| c.clone()).collect::<Vec<_>>()).map_err(|e| StudyError::Invalid(e.to_string()))?;
    let hash = store::spec_hash(&text);
    let dir = &opts.out;
    let size = opts.chunk.or(spec.study.chunk).unwrap_or(64).max(1);
    let chunks_store = Store::open(dir, KIND, &hash, size)?;
    let chunks = chunks_store.chunks(n);
    let io = |p: &Path, e: anyhow::Error| StudyError::Io { path: p.display().to_string(), message: e.to_string() };
    crate::io::write_atomic(&dir.join("study.toml"), text.as_bytes()).map_err(|e| io(dir, e.into()))?;
    let manifest = json!({
        "ballpass_version": env!("CARGO_PKG_VERSION"),
        "study": study_file.display().to_string(),
        "variants": n,
        "chunk_size": size,
        "chunks": chunks,
        "sweep_keys": design.sweep_keys(),
        "random_keys": design.random_keys(),
        "samples_per_point": design.samples(),
        "points": design.points().len(),
        "meta": super::Meta::of(&design),
    });
    let Value::Object(manifest) = manifest else { unreachable!("a JSON object") };
    chunks_store.write_manifest(manifest)?;

    let (k, shards) = opts.shard;
    let (todo, skipped) = chunks_store.todo(chunks, (k, shards));
    let flag = opts.backend.or(cases.first().and_then(|(c, _)| c.simulation.backend)).unwrap_or(Backend::Auto);
    let mut sel = ensemble::select(flag).map_err(|e| StudyError::Invalid(e.to_string()))?;
    if !opts.quiet {
        eprintln!("backend {}: {} ({})", sel.backend, sel.adapter, sel.note);
        eprintln!(
            "{n} variants in {chunks} chunks of {size}; shard {k}/{shards}: {} chunks, {skipped} already done",
            todo.len() + skipped
        );
    }
    // The chunks still to run, estimated before they run.
    let pending: Vec<crate::config::Case> = todo.iter().flat_map(|&c| cases[c * size..((c + 1) * size).min(n)].iter().map(|(c, _)| c.clone())).collect();
    if !pending.is_empty() {
        ensemble::estimate::estimate(&pending, ensemble::estimate::Target::Selection(&mut sel), Some(size)).map_err(|e| StudyError::Invalid(e.to_string()))?.print(opts.quiet);
    }
    let start = std::time::Instant::now();
    let sim_t = plan.total_steps as f64 * plan.step_s;
    let mut ran = 0usize;
    let mut ran_balls = 0usize;
    for (done, &c) in todo.iter().enumerate() {
        let range = chunks_store.range(c, n);
        let part: Vec<_> = cases[range.clone()].iter().map(|(c, _)| c.clone()).collect();
        progress(done, todo.len(), &format!("chunk {c} (variants {}–{})", range.start, range.end - 1));
        // Indexed from the chunk's start, so that a refused or diverged variant is named by its study index.
        let results = ensemble::run_ensemble_from(&part, range.start, &mut sel, None, &mut |_| {}, &mut |_| {}).map_err(|e| StudyError::Invalid(e.to_string()))?;
        let rows: Vec<Value> = results.iter().map(|r| row(&design, r, &cases[r.index].1, &cases[r.index].0)).collect();
        let mut body = Map::new();
        body.insert("variants".into(), json!([range.start, range.end]));
        body.insert("rows".into(), Value::Array(rows));
        chunks_store.commit(c, body)?;
        ran += range.len();
        ran_balls += cases[range].iter().map(|(c, _)| c.bearing.balls as usize).sum::<usize>();
    }
    progress(todo.len(), todo.len(), "aggregating");
    let wall = start.elapsed().as_secs_f64();
    let (summary, complete) = aggregate(&chunks_store, &super::Meta::of(&design), chunks)?;
    Ok(Outcome {
        variants: n,
        chunks,
        ran_chunks: todo.len(),
        skipped_chunks: skipped,
        backend: sel.backend,
        adapter: sel.adapter,
        wall_seconds: wall,
        throughput: ran as f64 * sim_t / wall.max(1e-9),
        ball_steps_per_second: ran_balls as f64 * plan.total_steps as f64 / wall.max(1e-9),
        step_s: plan.step_s,
        step_reason,
        complete,
        summary,
    })
}

/// Reads every done chunk and writes results.csv/.parquet, summary.json
/// and the plots. Returns the summary and whether every chunk was there.
pub fn aggregate(chunks_store: &Store, meta: &super::Meta, chunks: usize) -> Result<(Value, bool), StudyError> {
    let dir = chunks_store.dir();
    let done = chunks_store.read_done(chunks)?;
    let present = done.len();
    let mut rows: Vec<Value> = done.into_iter().flat_map(|(_, v)| v["rows"].as_array().cloned().unwrap_or_default()).collect();
    rows.sort_by_key(|r| r["index"].as_u64().unwrap_or(0));
    let io = |e: anyhow::Error| StudyError::Io { path: dir.display().to_string(), message: e.to_string() };
    crate::io::table::Table::from_json_rows(&rows).write(dir, "results").map_err(io)?;
    let summary = super::summary::summarise(meta, &rows, present == chunks);
    crate::io::write_atomic(&dir.join("summary.json"), &serde_json::to_vec_pretty(&summary).unwrap()).map_err(|e| io(e.into()))?;
    super::plots::write(dir, meta, &rows).map_err(StudyError::Invalid)?;
    Ok((summary, present == chunks))
}

/// `ballpass merge`: joins the chunks of several shard folders into `out`.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Value, StudyError> {
    let (chunks_store, manifest) = store::merge(dirs, out, KIND)?;
    let first = &dirs[0];
    let io = |p: &Path, e: std::io::Error| StudyError::Io { path: p.display().to_string(), message: e.to_string() };
    let text = std::fs::read_to_string(first.join("study.toml")).map_err(|e| io(first, e))?;
    let meta: super::Meta = serde_json::from_value(manifest["meta"].clone()).map_err(|e| StudyError::Parse { path: "manifest.json".into(), message: e.to_string() })?;
    crate::io::write_atomic(&out.join("study.toml"), text.as_bytes()).map_err(|e| io(out, e))?;
    let chunks = manifest["chunks"].as_u64().unwrap_or(0) as usize;
    chunks_store.write_manifest(manifest)?;
    let (summary, complete) = aggregate(&chunks_store, &meta, chunks)?;
    if !complete {
        eprintln!("warning: merged folders hold only part of the study's {chunks} chunks");
    }
    Ok(summary)
}
