//! What `ensemble --out DIR` writes: per-variant results (JSON, and a
//! table as CSV and Parquet), the housing signals as one float32 matrix,
//! the impacts, and the run.

use std::path::Path;

use serde_json::{json, Value};

use super::run::VariantResult;
use crate::io::npy;

/// Per-variant JSON objects: the `simulate --json` keys plus index,
/// backend, adapter, the varied parameters and any divergence.
pub fn result_objects(results: &[VariantResult], params: &[Vec<(String, toml::Value)>]) -> Vec<Value> {
    results
        .iter()
        .map(|r| {
            let mut v = serde_json::to_value(r).expect("serialisable");
            let o = v.as_object_mut().unwrap();
            if let Some(p) = params.get(r.index) {
                let m: serde_json::Map<String, Value> =
                    p.iter().map(|(k, val)| (k.clone(), serde_json::to_value(val).unwrap_or(Value::Null))).collect();
                o.insert("parameters".into(), Value::Object(m));
            }
            if r.summary.is_none() {
                o.insert("backend".into(), json!(null));
            }
            v
        })
        .collect()
}

pub fn write(dir: &Path, results: &[VariantResult], params: &[Vec<(String, toml::Value)>], run: &Value, output_rate_hz: f64) -> anyhow::Result<Vec<String>> {
    std::fs::create_dir_all(dir)?;
    let mut written = Vec::new();
    let objects = result_objects(results, params);
    crate::io::write_atomic(&dir.join("results.json"), &serde_json::to_vec_pretty(&objects)?)?;
    written.push("results.json".into());
    // The table: a row per variant, the top-level keys then the varied
    // parameters (nested values stay in results.json).
    let mut keys: Vec<&str> = Vec::new();
    for o in &objects {
        for k in o.as_object().unwrap().keys().filter(|k| *k != "parameters") {
            if !keys.contains(&k.as_str()) {
                keys.push(k);
            }
        }
    }
    let column = |pick: &dyn Fn(&Value) -> Option<&Value>| objects.iter().map(|o| pick(o).cloned().unwrap_or(Value::Null)).collect::<Vec<_>>();
    let mut columns: Vec<(String, Vec<Value>)> = keys.iter().map(|&k| (k.to_string(), column(&|o| o.get(k)))).collect();
    for (k, _) in params.first().map(|p| p.as_slice()).unwrap_or_default() {
        columns.push((k.clone(), column(&|o| o.get("parameters").and_then(|p| p.get(k)))));
    }
    crate::io::table::Table::from_columns(columns, objects.len()).write(dir, "results")?;
    written.push("results.csv".into());
    written.push("results.parquet".into());
    let n = results.iter().map(|r| r.signal_y.len()).max().unwrap_or(0);
    for (name, pick) in [("housing_acceleration_y.npy", 0), ("housing_acceleration_z.npy", 1)] {
        let mut m = vec![f32::NAN; results.len() * n];
        for (i, r) in results.iter().enumerate() {
            let s = if pick == 0 { &r.signal_y } else { &r.signal_z };
            m[i * n..i * n + s.len()].copy_from_slice(s);
        }
        npy::write_f32_2d(&dir.join(name), results.len(), &m)?;
        written.push(name.into());
    }
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["variant", "ball", "race", "defect", "entry_time_s", "time_s", "peak_force_n", "peak_time_s", "progress_at_impact"])?;
    for r in results {
        for i in &r.impacts {
            w.write_record([
                r.index.to_string(),
                i.ball.to_string(),
                i.race.to_string(),
                i.defect.to_string(),
                i.entry_time_s.to_string(),
                i.time_s.to_string(),
                i.peak_force_n.to_string(),
                i.peak_time_s.to_string(),
                i.progress_at_impact.to_string(),
            ])?;
        }
    }
    crate::io::write_atomic(&dir.join("impacts.csv"), &w.into_inner()?)?;
    written.push("impacts.csv".into());
    let mut run = run.clone();
    run["output_rate_hz"] = json!(output_rate_hz);
    crate::io::write_atomic(&dir.join("run.json"), &serde_json::to_vec_pretty(&run)?)?;
    written.push("run.json".into());
    Ok(written)
}
