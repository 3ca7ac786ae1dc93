//! Running a study: its variants in chunks on the selected backend, each
//! finished chunk committed atomically under `DIR/chunks/`, so that a rerun
//! skips what is done and an interrupt loses at most the chunk in flight.
//! Shard K of N runs chunks c with c mod N = K − 1; `merge` joins shards.

use std::path::{Path, PathBuf};

use serde_json::{json, Map, Value};
use sha2::{Digest, Sha256};

use super::design::Design;
use super::spec::{StudyError, StudySpec};
use crate::config::Backend;
use crate::ensemble::{self, VariantResult};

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
    pub complete: bool,
    pub summary: Value,
}

pub fn spec_hash(text: &str) -> String {
    let mut h = Sha256::new();
    h.update(text.as_bytes());
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

/// Shard (K, N) from `--shard K/N` or Slurm's job-array variables.
pub fn shard_from(arg: Option<&str>) -> Result<(usize, usize), String> {
    let parse = |s: &str| -> Result<(usize, usize), String> {
        let (k, n) = s.split_once('/').ok_or_else(|| format!("--shard {s}: expected K/N, e.g. 2/8"))?;
        let (k, n): (usize, usize) = (k.trim().parse().map_err(|_| format!("--shard {s}: K is not a number"))?, n.trim().parse().map_err(|_| format!("--shard {s}: N is not a number"))?);
        if n == 0 || k == 0 || k > n {
            return Err(format!("--shard {s}: need 1 ≤ K ≤ N"));
        }
        Ok((k, n))
    };
    if let Some(s) = arg {
        return parse(s);
    }
    if let (Ok(id), Ok(count)) = (std::env::var("SLURM_ARRAY_TASK_ID"), std::env::var("SLURM_ARRAY_TASK_COUNT")) {
        let min: usize = std::env::var("SLURM_ARRAY_TASK_MIN").ok().and_then(|v| v.parse().ok()).unwrap_or(0);
        let id: usize = id.parse().map_err(|_| format!("SLURM_ARRAY_TASK_ID = {id} is not a number"))?;
        let n: usize = count.parse().map_err(|_| format!("SLURM_ARRAY_TASK_COUNT = {count} is not a number"))?;
        return parse(&format!("{}/{}", id - min + 1, n));
    }
    Ok((1, 1))
}

fn chunk_path(dir: &Path, c: usize) -> PathBuf {
    dir.join("chunks").join(format!("chunk-{c:06}.json"))
}

/// The row of one variant: its parameters, every output, a diverged flag.
pub fn row(design: &Design, r: &VariantResult, values: &[(String, toml::Value)], case: &crate::config::Case) -> Value {
    let mut o = Map::new();
    o.insert("index".into(), json!(r.index));
    let races: Vec<String> = case.active_defects().map(|d| format!("{:?}", d.race).to_lowercase()).collect();
    o.insert("defects".into(), json!(if races.is_empty() { "none".to_string() } else { races.join("+") }));
    o.insert("point".into(), json!(design.point_of(r.index)));
    o.insert("sample".into(), json!(r.index % design.samples));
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
    crate::io::check_memory(n, ensemble::vary::HELD_VARIANT_BYTES, "study variants ([study] samples × the sweep points)").map_err(StudyError::Invalid)?;
    let mut cases = Vec::with_capacity(n);
    for i in 0..n {
        cases.push(design.variant(i)?);
    }
    ensemble::common_plan(&cases.iter().map(|(c, _)| c.clone()).collect::<Vec<_>>()).map_err(|e| StudyError::Invalid(e.to_string()))?;
    let hash = spec_hash(&text);
    let dir = &opts.out;
    std::fs::create_dir_all(dir.join("chunks")).map_err(|e| StudyError::Io { path: dir.display().to_string(), message: e.to_string() })?;
    let size = opts.chunk.or(spec.study.chunk).unwrap_or(64).max(1);
    let chunks = n.div_ceil(size);
    let manifest_path = dir.join("manifest.json");
    if let Ok(m) = std::fs::read(&manifest_path) {
        let m: Value = serde_json::from_slice(&m).unwrap_or(Value::Null);
        if m["study_hash"].as_str() != Some(hash.as_str()) {
            return Err(StudyError::Invalid(format!("{} holds the results of another study (hash {}); choose another --out", dir.display(), m["study_hash"])));
        }
        if m["chunk_size"].as_u64() != Some(size as u64) {
            return Err(StudyError::Invalid(format!("{} was run with chunks of {} variants; rerun with --chunk {}", dir.display(), m["chunk_size"], m["chunk_size"])));
        }
    }
    let io = |p: &Path, e: anyhow::Error| StudyError::Io { path: p.display().to_string(), message: e.to_string() };
    crate::io::write_atomic(&dir.join("study.toml"), text.as_bytes()).map_err(|e| io(dir, e.into()))?;
    let manifest = json!({
        "ballpass_version": env!("CARGO_PKG_VERSION"),
        "study": study_file.display().to_string(),
        "study_hash": hash,
        "variants": n,
        "chunk_size": size,
        "chunks": chunks,
        "sweep_keys": design.sweep_keys,
        "random_keys": design.randoms.iter().map(|(k, _, _)| k.clone()).collect::<Vec<_>>(),
        "samples_per_point": design.samples,
        "points": design.points.len(),
        "meta": super::Meta::of(&design),
    });
    crate::io::write_atomic(&manifest_path, &serde_json::to_vec_pretty(&manifest).unwrap()).map_err(|e| io(&manifest_path, e.into()))?;

    let (k, shards) = opts.shard;
    let mine: Vec<usize> = (0..chunks).filter(|c| c % shards == k - 1).collect();
    let todo: Vec<usize> = mine.iter().copied().filter(|&c| !chunk_done(dir, c, &hash)).collect();
    let skipped = mine.len() - todo.len();
    let flag = opts.backend.or(cases.first().and_then(|(c, _)| c.simulation.backend)).unwrap_or(Backend::Auto);
    let mut sel = ensemble::select(flag).map_err(|e| StudyError::Invalid(e.to_string()))?;
    if !opts.quiet {
        eprintln!("backend {}: {} ({})", sel.backend, sel.adapter, sel.note);
        eprintln!(
            "{n} variants in {chunks} chunks of {size}; shard {k}/{shards}: {} chunks, {skipped} already done",
            mine.len()
        );
    }
    // The chunks still to run, estimated before they run.
    let pending: Vec<crate::config::Case> = todo.iter().flat_map(|&c| cases[c * size..((c + 1) * size).min(n)].iter().map(|(c, _)| c.clone())).collect();
    if !pending.is_empty() {
        ensemble::estimate::estimate(&pending, ensemble::estimate::Target::Selection(&mut sel), Some(size)).map_err(|e| StudyError::Invalid(e.to_string()))?.print(opts.quiet);
    }
    let start = std::time::Instant::now();
    let sim_t = cases[0].0.simulation.duration_s + cases[0].0.simulation.settle_s;
    let mut ran = 0usize;
    for (done, &c) in todo.iter().enumerate() {
        let range = c * size..((c + 1) * size).min(n);
        let part: Vec<_> = cases[range.clone()].iter().map(|(c, _)| c.clone()).collect();
        progress(done, todo.len(), &format!("chunk {c} (variants {}–{})", range.start, range.end - 1));
        let results = ensemble::run_ensemble(&part, &mut sel, None, &mut |_| {}, &mut |_| {}).map_err(|e| StudyError::Invalid(e.to_string()))?;
        let rows: Vec<Value> = results
            .iter()
            .map(|r| {
                let mut r = r.clone();
                r.index += range.start;
                row(&design, &r, &cases[r.index].1, &cases[r.index].0)
            })
            .collect();
        let body = json!({"study_hash": hash, "chunk": c, "variants": [range.start, range.end], "rows": rows});
        let p = chunk_path(dir, c);
        crate::io::write_atomic(&p, &serde_json::to_vec(&body).unwrap()).map_err(|e| io(&p, e.into()))?;
        ran += range.len();
    }
    progress(todo.len(), todo.len(), "aggregating");
    let wall = start.elapsed().as_secs_f64();
    let (summary, complete) = aggregate(dir, &super::Meta::of(&design), chunks)?;
    Ok(Outcome {
        variants: n,
        chunks,
        ran_chunks: todo.len(),
        skipped_chunks: skipped,
        backend: sel.backend,
        adapter: sel.adapter,
        wall_seconds: wall,
        throughput: ran as f64 * sim_t / wall.max(1e-9),
        complete,
        summary,
    })
}

fn chunk_done(dir: &Path, c: usize, hash: &str) -> bool {
    std::fs::read(chunk_path(dir, c))
        .ok()
        .and_then(|b| serde_json::from_slice::<Value>(&b).ok())
        .is_some_and(|v| v["study_hash"].as_str() == Some(hash))
}

/// Reads every chunk present and writes results.csv/.parquet, summary.json
/// and the plots. Returns the summary and whether every chunk was there.
pub fn aggregate(dir: &Path, meta: &super::Meta, chunks: usize) -> Result<(Value, bool), StudyError> {
    let mut rows: Vec<Value> = Vec::new();
    let mut present = 0;
    for c in 0..chunks {
        if let Ok(b) = std::fs::read(chunk_path(dir, c)) {
            let v: Value = serde_json::from_slice(&b).map_err(|e| StudyError::Parse { path: chunk_path(dir, c).display().to_string(), message: e.to_string() })?;
            rows.extend(v["rows"].as_array().cloned().unwrap_or_default());
            present += 1;
        }
    }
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
    let first = dirs.first().ok_or_else(|| StudyError::Invalid("merge needs at least one folder".into()))?;
    let read = |p: &Path| -> Result<Value, StudyError> {
        let b = std::fs::read(p).map_err(|e| StudyError::Io { path: p.display().to_string(), message: e.to_string() })?;
        serde_json::from_slice(&b).map_err(|e| StudyError::Parse { path: p.display().to_string(), message: e.to_string() })
    };
    let manifest = read(&first.join("manifest.json"))?;
    let hash = manifest["study_hash"].as_str().unwrap_or("").to_string();
    std::fs::create_dir_all(out.join("chunks")).map_err(|e| StudyError::Io { path: out.display().to_string(), message: e.to_string() })?;
    for d in dirs {
        let m = read(&d.join("manifest.json"))?;
        if m["study_hash"].as_str() != Some(hash.as_str()) {
            return Err(StudyError::Invalid(format!("{} holds another study (hash {} vs {hash})", d.display(), m["study_hash"])));
        }
        if m["chunk_size"] != manifest["chunk_size"] {
            return Err(StudyError::Invalid(format!("{} used another chunk size", d.display())));
        }
        let entries = std::fs::read_dir(d.join("chunks")).map_err(|e| StudyError::Io { path: d.display().to_string(), message: e.to_string() })?;
        for e in entries.flatten() {
            let name = e.file_name();
            if name.to_string_lossy().starts_with("chunk-") && name.to_string_lossy().ends_with(".json") {
                let target = out.join("chunks").join(&name);
                if d.as_path() != out {
                    let bytes = std::fs::read(e.path()).map_err(|x| StudyError::Io { path: e.path().display().to_string(), message: x.to_string() })?;
                    crate::io::write_atomic(&target, &bytes).map_err(|x| StudyError::Io { path: target.display().to_string(), message: x.to_string() })?;
                }
            }
        }
    }
    let text = std::fs::read_to_string(first.join("study.toml")).map_err(|e| StudyError::Io { path: first.display().to_string(), message: e.to_string() })?;
    let meta: super::Meta = serde_json::from_value(manifest["meta"].clone()).map_err(|e| StudyError::Parse { path: "manifest.json".into(), message: e.to_string() })?;
    crate::io::write_atomic(&out.join("study.toml"), text.as_bytes()).map_err(|e| StudyError::Io { path: out.display().to_string(), message: e.to_string() })?;
    crate::io::write_atomic(&out.join("manifest.json"), &serde_json::to_vec_pretty(&manifest).unwrap()).map_err(|e| StudyError::Io { path: out.display().to_string(), message: e.to_string() })?;
    let chunks = manifest["chunks"].as_u64().unwrap_or(0) as usize;
    let (summary, complete) = aggregate(out, &meta, chunks)?;
    if !complete {
        eprintln!("warning: merged folders hold only part of the study's {chunks} chunks");
    }
    Ok(summary)
}
