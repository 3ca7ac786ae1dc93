//! Generating a dataset in chunks of simulations (resumed, sharded and
//! merged by the shared store, each chunk a `.npy` of its segments beside
//! its JSON rows), assembling signals.npy + labels.{csv,parquet} +
//! manifest.json, and the balance and sanity report (RMS, kurtosis,
//! envelope diagnosis vs label).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde_json::{json, Map, Value};

use super::build::Build;
use super::sensor;
use super::shortcut::{self, Sample};
use crate::config::Backend;
use crate::ensemble;
use crate::io::npy;
use crate::signal::config::{EnvelopeConfig, FaultFrequencies};
use crate::signal::envelope::analyze_signal;
use crate::store::{self, Kind, Store};
use super::DatasetError;

/// A dataset's chunk: its rows (JSON) and their signal segments (`.npy`).
pub const KIND: Kind = Kind { name: "dataset", unit: "examples", side: &["npy"] };

pub struct Options {
    pub out: PathBuf,
    /// `--backend`; absent: the case's `simulation.backend`, else auto.
    pub backend: Option<Backend>,
    pub shard: (usize, usize),
    pub quiet: bool,
}

pub struct Outcome {
    pub examples: usize,
    pub ran_chunks: usize,
    pub skipped_chunks: usize,
    pub backend: String,
    pub wall_seconds: f64,
    pub examples_per_second: f64,
    /// Simulations × simulated seconds, and balls × steps, per wall second.
    pub simulated_seconds_per_second: f64,
    pub ball_steps_per_second: f64,
    pub step_s: f64,
    pub step_reason: String,
    pub report: Value,
    pub complete: bool,
}

/// How far a run is: simulations of this run's chunks finished (with the
/// fraction of the chunk in flight: its variants advance in lockstep, so
/// they move together), and chunks written.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    pub simulations_done: f64,
    pub simulations: usize,
    pub chunks_done: usize,
    pub chunks: usize,
}

pub fn run(path: &Path, opts: &Options, progress: &mut dyn FnMut(&Progress)) -> Result<Outcome, DatasetError> {
    let mut b = Build::new(path)?;
    // One step for the whole data set (an `auto` one: the smallest any
    // example needs), so that every chunk and shard runs at the same step.
    let all: Vec<crate::config::Case> = b.examples.iter().map(|e| e.case.clone()).collect();
    let (stepped, step_reason) = ensemble::common_step(&all).map_err(|e| DatasetError::Invalid(e.to_string()))?;
    drop(all);
    for (e, c) in b.examples.iter_mut().zip(stepped) {
        e.case = c;
    }
    let plan = ensemble::common_plan(&b.examples.iter().take(1).map(|e| e.case.clone()).collect::<Vec<_>>()).map_err(|e| DatasetError::Invalid(e.to_string()))?;
    for w in &b.warnings {
        eprintln!("warning: {w}");
    }
    let hash = store::spec_hash(&b.text);
    let n = b.examples.len();
    // The chunk size is the spec's, so the hash covers it.
    let chunks_store = Store::open(&opts.out, KIND, &hash, b.spec.chunk.unwrap_or(32))?;
    let size = chunks_store.chunk_size();
    let chunks = chunks_store.chunks(n);
    let (k, shards) = opts.shard;
    let (todo, skipped) = chunks_store.todo(chunks, (k, shards));
    let flag = opts.backend.or(b.examples.first().and_then(|e| e.case.simulation.backend)).unwrap_or(Backend::Auto);
    let mut sel = ensemble::select(flag).map_err(|e| DatasetError::Invalid(e.to_string()))?;
    if !opts.quiet {
        eprintln!("backend {}: {} ({})", sel.backend, sel.adapter, sel.note);
        eprintln!("{n} simulations in {chunks} chunks of {size}; shard {k}/{shards}: {} chunks, {skipped} already done", todo.len() + skipped);
    }
    // The chunks still to run, estimated before they run.
    let pending: Vec<crate::config::Case> = todo.iter().flat_map(|&c| b.examples[c * size..((c + 1) * size).min(n)].iter().map(|e| e.case.clone())).collect();
    if !pending.is_empty() {
        ensemble::estimate::estimate(&pending, ensemble::estimate::Target::Selection(&mut sel), Some(size)).map_err(|e| DatasetError::Invalid(e.to_string()))?.print(opts.quiet);
    }
    let start = std::time::Instant::now();
    let mut ran = 0usize;
    let mut ran_balls = 0usize;
    let of_run: usize = todo.iter().map(|&c| chunks_store.range(c, n).len()).sum();
    let mut shown = 0.0f64;
    progress(&Progress { simulations_done: 0.0, simulations: of_run, chunks_done: 0, chunks: todo.len() });
    for (i, &c) in todo.iter().enumerate() {
        let r = chunks_store.range(c, n);
        let cases: Vec<_> = b.examples[r.clone()].iter().map(|e| e.case.clone()).collect();
        let mut within = |p: &ensemble::Progress| {
            // A step count of a chunk in flight, or variants finished; never backwards.
            let mut done = p.variants_done as f64;
            if p.steps > 0 && p.steps_done < p.steps {
                done += p.steps_done as f64 / p.steps as f64 * (p.variants - p.variants_done) as f64;
            }
            shown = shown.max(ran as f64 + done.min(r.len() as f64));
            progress(&Progress { simulations_done: shown, simulations: of_run, chunks_done: i, chunks: todo.len() });
        };
        let results = ensemble::run_ensemble_from(&cases, r.start, &mut sel, None, &mut within, &mut |_| {}).map_err(|e| DatasetError::Invalid(e.to_string()))?;
        let seg = b.spec.segment_samples;
        let mut rows = Vec::new();
        let mut data: Vec<f32> = Vec::new();
        for (res, ex) in results.iter().zip(&b.examples[r.clone()]) {
            let mut base = Map::new();
            base.insert("example_id".into(), json!(ex.index));
            base.insert("split".into(), json!(ex.split));
            base.insert("class".into(), json!(ex.class));
            let first = ex.case.active_defects().next();
            base.insert("severity_width_m".into(), json!(first.map(|d| d.width_m)));
            base.insert("severity_depth_m".into(), json!(first.map(|d| d.depth_m)));
            for (k, v) in &ex.params {
                base.insert(k.clone(), json!(v));
            }
            base.insert("snr_db".into(), json!(ex.snr_db));
            if b.spec.sensor.gain_scatter_db.is_some() {
                base.insert("sensor_gain_db".into(), json!(ex.gain_db.unwrap_or(0.0)));
            }
            base.insert("seed".into(), json!(ex.seed));
            let mut record = vec![0f64; b.record_samples];
            match &res.summary {
                Some(s) => {
                    for key in ["shaft_rpm", "shaft_hz", "bpfo_hz_kinematic", "bpfi_hz_kinematic", "bsf_hz_kinematic", "ftf_hz_kinematic", "bpfo_hz_dynamic", "bpfi_hz_dynamic", "skidding_percent"] {
                        base.insert(key.into(), serde_json::to_value(s).ok().and_then(|v| v.get(key).cloned()).unwrap_or(Value::Null));
                    }
                    let x: Vec<f64> = if b.spec.sensor.axis == "z" { &res.signal_z } else { &res.signal_y }.iter().map(|&v| v as f64).collect();
                    let draw = sensor::Draw { snr_db: ex.snr_db, gain_db: ex.gain_db, noise_seed: ex.seed ^ 0x5eed };
                    let y = sensor::measure(&x, b.sim_rate_hz, b.spec.sampling_rate_hz, &b.spec.sensor, &draw).map_err(DatasetError::Invalid)?;
                    for (t, v) in record.iter_mut().zip(&y) {
                        *t = *v;
                    }
                    base.insert("diverged".into(), json!(false));
                    base.insert("rms".into(), json!(sensor::rms(&record)));
                    base.insert("kurtosis".into(), json!(sensor::kurtosis(&record)));
                    let g = crate::bearing::Geometry::from_config(&ex.case.bearing).expect("validated");
                    let f = FaultFrequencies::from_geometry(&g, ex.case.shaft_hz());
                    let d = analyze_signal(&record, b.spec.sampling_rate_hz, &f, EnvelopeConfig::default())
                        .map(|r| r.diagnosis.to_string())
                        .unwrap_or_else(|e| format!("error: {e}"));
                    base.insert("diagnosis".into(), json!(d));
                }
                None => {
                    base.insert("diverged".into(), json!(true));
                    base.insert("reason".into(), json!(res.diverged));
                    base.insert("diagnosis".into(), Value::Null);
                }
            }
            for (si, &at) in b.segment_starts.iter().enumerate() {
                let mut row = base.clone();
                row.insert("segment".into(), json!(si));
                row.insert("segment_start_s".into(), json!(at as f64 / b.spec.sampling_rate_hz));
                rows.push(Value::Object(row));
                data.extend(record[at..at + seg].iter().map(|&v| v as f32));
            }
        }
        let signals = chunks_store.file(c, "npy");
        npy::write_f32_2d(&signals, rows.len(), &data).map_err(|e| DatasetError::write(&signals, e))?;
        let mut body = Map::new();
        body.insert("examples".into(), json!([r.start, r.end]));
        body.insert("rows".into(), Value::Array(rows));
        chunks_store.commit(c, body)?;
        ran += r.len();
        ran_balls += cases.iter().map(|c| c.bearing.balls as usize).sum::<usize>();
        shown = ran as f64;
        progress(&Progress { simulations_done: shown, simulations: of_run, chunks_done: i + 1, chunks: todo.len() });
    }
    let wall = start.elapsed().as_secs_f64();
    let info = Info { spec: b.spec.clone(), sim_rate_hz: b.sim_rate_hz, examples: b.examples.len() };
    let (report, complete) = assemble(&chunks_store, &b.text, &info, chunks, &sel.backend)?;
    Ok(Outcome {
        examples: n,
        ran_chunks: todo.len(),
        skipped_chunks: skipped,
        backend: sel.backend,
        wall_seconds: wall,
        examples_per_second: ran as f64 / wall.max(1e-9),
        simulated_seconds_per_second: ran as f64 * plan.total_steps as f64 * plan.step_s / wall.max(1e-9),
        ball_steps_per_second: ran_balls as f64 * plan.total_steps as f64 / wall.max(1e-9),
        step_s: plan.step_s,
        step_reason,
        report,
        complete,
    })
}

/// What assembling needs of a dataset (kept in its manifest for merges).
struct Info {
    spec: super::spec::DatasetSpec,
    sim_rate_hz: f64,
    examples: usize,
}

/// Joins the chunks present into signals.npy and labels, writes the
/// manifest and the report. Examples keep their order; rows are segments.
fn assemble(chunks_store: &Store, text: &str, b: &Info, chunks: usize, backend: &str) -> Result<(Value, bool), DatasetError> {
    let dir = chunks_store.dir();
    let mut rows = Vec::new();
    let mut data: Vec<f32> = Vec::new();
    let done = chunks_store.read_done(chunks)?;
    let present = done.len();
    for (c, v) in done {
        let signals = chunks_store.file(c, "npy");
        let a = npy::read(&signals).map_err(|e| DatasetError::read(&signals, e))?;
        data.extend(a.data.iter().map(|&x| x as f32));
        rows.extend(v["rows"].as_array().cloned().unwrap_or_default());
    }
    let seg = b.spec.segment_samples;
    npy::write_f32_2d(&dir.join("signals.npy"), rows.len(), &data).map_err(|e| DatasetError::write(&dir.join("signals.npy"), e))?;
    let mut table_rows = rows.clone();
    for (i, r) in table_rows.iter_mut().enumerate() {
        r.as_object_mut().unwrap().insert("row".into(), json!(i));
    }
    crate::io::table::Table::from_json_rows(&table_rows).write(dir, "labels").map_err(|e| DatasetError::write(dir, e))?;
    let report = report(b, &rows, &data);
    let spec_json = serde_json::to_value(&b.spec).unwrap_or(Value::Null);
    let Value::Object(manifest) = json!({
        "kind": "dataset",
        "ballpass_version": env!("CARGO_PKG_VERSION"),
        "spec": spec_json,
        "spec_toml": text,
        "examples": b.examples,
        "rows": rows.len(),
        "complete": present == chunks,
        "chunks": chunks,
        "signals": {"file": "signals.npy", "dtype": "float32", "shape": [rows.len(), seg], "order": "C",
                    "units": format!("housing acceleration in m/s² along {} × sensor gain {}", b.spec.sensor.axis, b.spec.sensor.gain)},
        "sampling_rate_hz": b.spec.sampling_rate_hz,
        "segment_samples": seg,
        "segments_per_example": b.spec.segments_per_example,
        "simulation_output_rate_hz": b.sim_rate_hz,
        "class_counts": report["counts"].clone(),
        "faulty_to_healthy_rms_ratio": report["faulty_to_healthy_rms_ratio"].clone(),
        "shortcut": report["shortcut"].clone(),
        "warnings": report["warnings"].clone(),
        "labels": ["labels.parquet", "labels.csv"],
        "backend": backend,
    }) else {
        unreachable!("a JSON object")
    };
    chunks_store.write_manifest(manifest)?;
    let p = dir.join("report.json");
    crate::io::write_atomic(&p, &serde_json::to_vec_pretty(&report).unwrap()).map_err(|e| DatasetError::write(&p, e))?;
    Ok((report, present == chunks))
}

/// Counts per class and split, RMS and kurtosis per class, the envelope
/// diagnosis of each simulation against its label, and the shortcut check
/// on the segments (`data`, a row of `segment_samples` per row).
fn report(b: &Info, rows: &[Value], data: &[f32]) -> Value {
    let examples: Vec<&Value> = rows.iter().filter(|r| r["segment"] == json!(0)).collect();
    let mut counts: BTreeMap<String, BTreeMap<String, usize>> = BTreeMap::new();
    let mut confusion: BTreeMap<String, BTreeMap<String, usize>> = BTreeMap::new();
    let mut rms: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    let mut kurt: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for r in &examples {
        let class = r["class"].as_str().unwrap_or("?").to_string();
        *counts.entry(class.clone()).or_default().entry(r["split"].as_str().unwrap_or("?").to_string()).or_default() += 1;
        let d = r["diagnosis"].as_str().map(|s| if s.starts_with("error") { "error" } else { s }).unwrap_or("diverged").to_string();
        *confusion.entry(class.clone()).or_default().entry(d).or_default() += 1;
        if let Some(v) = r["rms"].as_f64() {
            rms.entry(class.clone()).or_default().push(v);
        }
        if let Some(v) = r["kurtosis"].as_f64() {
            kurt.entry(class).or_default().push(v);
        }
    }
    let expect = |class: &str| -> Option<&'static str> {
        match class {
            "healthy" => Some("none"),
            "outer" => Some("outer"),
            "inner" => Some("inner"),
            "ball" => Some("ball"),
            _ => None,
        }
    };
    let mut agree = Map::new();
    let (mut hit_faulty, mut n_faulty) = (0, 0);
    for (class, m) in &confusion {
        let total: usize = m.values().sum();
        if let Some(e) = expect(class) {
            let hit = m.get(e).copied().unwrap_or(0);
            agree.insert(class.clone(), json!(hit as f64 / total.max(1) as f64));
            if class != "healthy" {
                hit_faulty += hit;
                n_faulty += total;
            }
        }
    }
    let dist = |m: &BTreeMap<String, Vec<f64>>| -> Value {
        m.iter().map(|(k, v)| (k.clone(), crate::study::summary::stats(v))).collect::<Map<String, Value>>().into()
    };
    let faulty_rate = hit_faulty as f64 / n_faulty.max(1) as f64;
    let seg = b.spec.segment_samples;
    let samples: Vec<Sample> = rows
        .iter()
        .enumerate()
        .filter(|(_, r)| r["diverged"] == json!(false))
        .filter_map(|(i, r)| {
            let class = b.spec.classes.iter().position(|c| r["class"].as_str() == Some(c))?;
            let features = shortcut::features(data.get(i * seg..(i + 1) * seg)?)?;
            Some(Sample { group: r["example_id"].as_u64()? as usize, class, split: r["split"].as_str()?.to_string(), features })
        })
        .collect();
    let shortcut = shortcut::check(&samples, b.spec.classes.len());
    let ratio = level_ratio(&rms);
    let mut warnings: Vec<String> = super::check::empty_splits(&b.spec).into_iter().collect();
    warnings.extend(shortcut["warning"].as_str().map(str::to_string));
    json!({
        "examples": examples.len(),
        "counts": counts,
        "rms": dist(&rms),
        "kurtosis": dist(&kurt),
        "confusion": confusion,
        "agreement_by_class": agree,
        "faulty_examples_diagnosed_as_labelled": faulty_rate,
        "note": if n_faulty > 0 && faulty_rate <= 0.5 {
            "the envelope analysis does not recover the label of most faulty examples: the physics (or the noise, record length, sensor band) does not show the fault clearly in this dataset"
        } else {
            "the envelope analysis recovers the label of most faulty examples"
        },
        "segments_per_example": b.spec.segments_per_example,
        "faulty_to_healthy_rms_ratio": ratio,
        "shortcut": shortcut,
        "warnings": warnings,
    })
}

/// Median RMS of the faulty examples over that of the healthy ones (None
/// without both): real rigs show 2–10.
fn level_ratio(rms: &BTreeMap<String, Vec<f64>>) -> Option<f64> {
    let median = |mut v: Vec<f64>| -> Option<f64> {
        v.sort_by(f64::total_cmp);
        let n = v.len();
        (n > 0).then(|| if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) })
    };
    let healthy = median(rms.get("healthy")?.clone())?;
    let faulty = median(rms.iter().filter(|(c, _)| *c != "healthy").flat_map(|(_, v)| v.iter().copied()).collect())?;
    (healthy > 0.0).then(|| faulty / healthy)
}

/// Joins dataset shards (folders of one spec) into `out`.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Value, DatasetError> {
    let (chunks_store, m) = store::merge(dirs, out, KIND)?;
    let text = m["spec_toml"].as_str().unwrap_or("").to_string();
    let where_ = dirs[0].join("manifest.json");
    let spec: super::spec::DatasetSpec = serde_json::from_value(m["spec"].clone()).map_err(|e| DatasetError::Parse { path: where_.display().to_string(), message: e.to_string() })?;
    let info = Info { spec, sim_rate_hz: m["simulation_output_rate_hz"].as_f64().unwrap_or(0.0), examples: m["examples"].as_u64().unwrap_or(0) as usize };
    let chunks = m["chunks"].as_u64().unwrap_or(0) as usize;
    let (report, _) = assemble(&chunks_store, &text, &info, chunks, m["backend"].as_str().unwrap_or(""))?;
    Ok(report)
}
