//! Generating a dataset in resumable, shardable chunks of simulations,
//! assembling signals.npy + labels.{csv,parquet} + manifest.json, and the
//! balance and sanity report (RMS, kurtosis, envelope diagnosis vs label).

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
use crate::study::StudyError;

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

fn io_err(p: &Path, e: impl std::fmt::Display) -> StudyError {
    StudyError::Io { path: p.display().to_string(), message: e.to_string() }
}

fn chunk_stem(dir: &Path, c: usize) -> PathBuf {
    dir.join("chunks").join(format!("chunk-{c:06}"))
}

pub fn run(path: &Path, opts: &Options, progress: &mut dyn FnMut(&Progress)) -> Result<Outcome, StudyError> {
    let b = Build::new(path)?;
    for w in &b.warnings {
        eprintln!("warning: {w}");
    }
    let hash = crate::study::run::spec_hash(&b.text);
    let dir = &opts.out;
    std::fs::create_dir_all(dir.join("chunks")).map_err(|e| io_err(dir, e))?;
    let n = b.examples.len();
    let size = b.spec.chunk.unwrap_or(32).max(1);
    let chunks = n.div_ceil(size);
    if let Ok(m) = std::fs::read(dir.join("manifest.json")) {
        let m: Value = serde_json::from_slice(&m).unwrap_or(Value::Null);
        if m["spec_hash"].as_str() != Some(hash.as_str()) {
            return Err(StudyError::Invalid(format!("{} holds another dataset (hash {}); choose another --out", dir.display(), m["spec_hash"])));
        }
    }
    let (k, shards) = opts.shard;
    let mine: Vec<usize> = (0..chunks).filter(|c| c % shards == k - 1).collect();
    let done = |c: usize| {
        std::fs::read(chunk_stem(dir, c).with_extension("json"))
            .ok()
            .and_then(|x| serde_json::from_slice::<Value>(&x).ok())
            .is_some_and(|v| v["spec_hash"].as_str() == Some(hash.as_str()))
            && chunk_stem(dir, c).with_extension("npy").exists()
    };
    let todo: Vec<usize> = mine.iter().copied().filter(|&c| !done(c)).collect();
    let flag = opts.backend.or(b.examples.first().and_then(|e| e.case.simulation.backend)).unwrap_or(Backend::Auto);
    let mut sel = ensemble::select(flag).map_err(|e| StudyError::Invalid(e.to_string()))?;
    if !opts.quiet {
        eprintln!("backend {}: {} ({})", sel.backend, sel.adapter, sel.note);
        eprintln!("{n} simulations in {chunks} chunks of {size}; shard {k}/{shards}: {} chunks, {} already done", mine.len(), mine.len() - todo.len());
    }
    // The chunks still to run, estimated before they run.
    let pending: Vec<crate::config::Case> = todo.iter().flat_map(|&c| b.examples[c * size..((c + 1) * size).min(n)].iter().map(|e| e.case.clone())).collect();
    if !pending.is_empty() {
        ensemble::estimate::estimate(&pending, ensemble::estimate::Target::Selection(&mut sel), Some(size)).map_err(|e| StudyError::Invalid(e.to_string()))?.print(opts.quiet);
    }
    let start = std::time::Instant::now();
    let mut ran = 0usize;
    let of_run: usize = todo.iter().map(|&c| ((c + 1) * size).min(n) - c * size).sum();
    let mut shown = 0.0f64;
    progress(&Progress { simulations_done: 0.0, simulations: of_run, chunks_done: 0, chunks: todo.len() });
    for (i, &c) in todo.iter().enumerate() {
        let r = c * size..((c + 1) * size).min(n);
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
        let results = ensemble::run_ensemble(&cases, &mut sel, None, &mut within, &mut |_| {}).map_err(|e| StudyError::Invalid(e.to_string()))?;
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
                    let y = sensor::measure(&x, b.sim_rate_hz, b.spec.sampling_rate_hz, &b.spec.sensor, &draw).map_err(StudyError::Invalid)?;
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
        let stem = chunk_stem(dir, c);
        npy::write_f32_2d(&stem.with_extension("npy"), rows.len(), &data).map_err(|e| io_err(&stem, e))?;
        let body = json!({"spec_hash": hash, "chunk": c, "examples": [r.start, r.end], "rows": rows});
        crate::io::write_atomic(&stem.with_extension("json"), &serde_json::to_vec(&body).unwrap()).map_err(|e| io_err(&stem, e))?;
        ran += r.len();
        shown = ran as f64;
        progress(&Progress { simulations_done: shown, simulations: of_run, chunks_done: i + 1, chunks: todo.len() });
    }
    let wall = start.elapsed().as_secs_f64();
    let info = Info { spec: b.spec.clone(), sim_rate_hz: b.sim_rate_hz, examples: b.examples.len() };
    let (report, complete) = assemble(dir, &b.text, &hash, &info, chunks, &sel.backend)?;
    Ok(Outcome {
        examples: n,
        ran_chunks: todo.len(),
        skipped_chunks: mine.len() - todo.len(),
        backend: sel.backend,
        wall_seconds: wall,
        examples_per_second: ran as f64 / wall.max(1e-9),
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
fn assemble(dir: &Path, text: &str, hash: &str, b: &Info, chunks: usize, backend: &str) -> Result<(Value, bool), StudyError> {
    let mut rows = Vec::new();
    let mut data: Vec<f32> = Vec::new();
    let mut present = 0;
    for c in 0..chunks {
        let stem = chunk_stem(dir, c);
        let (Ok(j), true) = (std::fs::read(stem.with_extension("json")), stem.with_extension("npy").exists()) else { continue };
        let v: Value = serde_json::from_slice(&j).map_err(|e| io_err(&stem, e))?;
        let a = npy::read(&stem.with_extension("npy")).map_err(|e| io_err(&stem, e))?;
        data.extend(a.data.iter().map(|&x| x as f32));
        rows.extend(v["rows"].as_array().cloned().unwrap_or_default());
        present += 1;
    }
    let seg = b.spec.segment_samples;
    npy::write_f32_2d(&dir.join("signals.npy"), rows.len(), &data).map_err(|e| io_err(dir, e))?;
    let mut table_rows = rows.clone();
    for (i, r) in table_rows.iter_mut().enumerate() {
        r.as_object_mut().unwrap().insert("row".into(), json!(i));
    }
    crate::io::table::Table::from_json_rows(&table_rows).write(dir, "labels").map_err(|e| io_err(dir, e))?;
    let report = report(b, &rows, &data);
    let spec_json = serde_json::to_value(&b.spec).unwrap_or(Value::Null);
    let manifest = json!({
        "kind": "dataset",
        "ballpass_version": env!("CARGO_PKG_VERSION"),
        "spec": spec_json,
        "spec_toml": text,
        "spec_hash": hash,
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
    });
    crate::io::write_atomic(&dir.join("manifest.json"), &serde_json::to_vec_pretty(&manifest).unwrap()).map_err(|e| io_err(dir, e))?;
    crate::io::write_atomic(&dir.join("report.json"), &serde_json::to_vec_pretty(&report).unwrap()).map_err(|e| io_err(dir, e))?;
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
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Value, StudyError> {
    let first = &dirs[0];
    let m: Value = serde_json::from_slice(&std::fs::read(first.join("manifest.json")).map_err(|e| io_err(first, e))?).map_err(|e| io_err(first, e))?;
    let hash = m["spec_hash"].as_str().unwrap_or("").to_string();
    std::fs::create_dir_all(out.join("chunks")).map_err(|e| io_err(out, e))?;
    for d in dirs {
        let dm: Value = serde_json::from_slice(&std::fs::read(d.join("manifest.json")).map_err(|e| io_err(d, e))?).map_err(|e| io_err(d, e))?;
        if dm["spec_hash"].as_str() != Some(hash.as_str()) {
            return Err(StudyError::Invalid(format!("{} holds another dataset", d.display())));
        }
        for e in std::fs::read_dir(d.join("chunks")).map_err(|e| io_err(d, e))?.flatten() {
            if d.as_path() != out {
                let bytes = std::fs::read(e.path()).map_err(|x| io_err(&e.path(), x))?;
                crate::io::write_atomic(&out.join("chunks").join(e.file_name()), &bytes).map_err(|x| io_err(out, x))?;
            }
        }
    }
    let text = m["spec_toml"].as_str().unwrap_or("").to_string();
    let spec: super::spec::DatasetSpec = serde_json::from_value(m["spec"].clone()).map_err(|e| io_err(&first.join("manifest.json"), e))?;
    let info = Info { spec, sim_rate_hz: m["simulation_output_rate_hz"].as_f64().unwrap_or(0.0), examples: m["examples"].as_u64().unwrap_or(0) as usize };
    let chunks = m["chunks"].as_u64().unwrap_or(0) as usize;
    let (report, _) = assemble(out, &text, &hash, &info, chunks, m["backend"].as_str().unwrap_or(""))?;
    Ok(report)
}
