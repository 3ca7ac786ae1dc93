//! The plots a design review wants: relative BPF error against each swept
//! parameter, one curve per value of the other axes (the paper's Figs.
//! 13–19), and histograms of BPF scatter for Monte Carlo studies.

use std::collections::BTreeMap;
use std::path::Path;

use serde_json::Value;

use super::Meta;
use crate::io::plot::{histogram, xy, XySeries, PALETTE};

fn num(v: &Value) -> Option<f64> {
    v.as_f64()
}

fn label(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

fn toml_num(v: &toml::Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

fn file_key(k: &str) -> String {
    k.replace(['.', '/'], "_")
}

pub fn write(dir: &Path, meta: &Meta, rows: &[Value]) -> Result<(), String> {
    let ok: Vec<&Value> = rows.iter().filter(|r| r["diverged"] != Value::Bool(true)).collect();
    if ok.is_empty() {
        return Ok(());
    }
    for (a, key) in meta.sweep_keys.iter().enumerate() {
        if !meta.points.iter().all(|p| p[a].is_float() || p[a].is_integer()) {
            continue;
        }
        for (stem, outputs, what) in [
            ("error", ["bpfo_relative_error_percent", "bpfi_relative_error_percent"], "dynamic (orbit speeds)"),
            ("envelope_error", ["bpfo_envelope_relative_error_percent", "bpfi_envelope_relative_error_percent"], "envelope spectrum"),
        ] {
            // Curves: one per combination of the other axes' values.
            let mut curves: BTreeMap<String, BTreeMap<usize, (f64, Vec<f64>, Vec<f64>)>> = BTreeMap::new();
            let envelope = stem == "envelope_error";
            for r in &ok {
                // An envelope line counts only for the defect that makes it:
                // BPFO for an outer-race spall, BPFI for an inner-race one.
                let defects = r["defects"].as_str().unwrap_or("");
                let p = r["point"].as_u64().unwrap_or(0) as usize;
                let Some(values) = meta.points.get(p) else { continue };
                let others: Vec<String> = meta.sweep_keys.iter().zip(values).enumerate().filter(|(b, _)| *b != a).map(|(_, (k, v))| format!("{k} = {}", label(v))).collect();
                let x = toml_num(&values[a]).unwrap_or(f64::NAN);
                let e = curves.entry(others.join(", ")).or_default().entry(p).or_insert((x, Vec::new(), Vec::new()));
                if let Some(v) = num(&r[outputs[0]]).filter(|_| !envelope || defects.contains("outer")) {
                    e.1.push(v);
                }
                if let Some(v) = num(&r[outputs[1]]).filter(|_| !envelope || defects.contains("inner")) {
                    e.2.push(v);
                }
            }
            let mean = |v: &[f64]| if v.is_empty() { f64::NAN } else { v.iter().sum::<f64>() / v.len() as f64 };
            let mut series = Vec::new();
            for (i, (name, pts)) in curves.iter().enumerate() {
                let mut bo: Vec<(f64, f64)> = pts.values().map(|(x, o, _)| (*x, mean(o))).collect();
                let mut bi: Vec<(f64, f64)> = pts.values().map(|(x, _, n)| (*x, mean(n))).collect();
                bo.sort_by(|p, q| p.0.total_cmp(&q.0));
                bi.sort_by(|p, q| p.0.total_cmp(&q.0));
                let tag = if name.is_empty() { String::new() } else { format!(" ({name})") };
                if bo.iter().any(|p| p.1.is_finite()) {
                    series.push(XySeries { label: format!("BPFO{tag}"), points: bo, color: PALETTE[(2 * i) % PALETTE.len()] });
                }
                if bi.iter().any(|p| p.1.is_finite()) {
                    series.push(XySeries { label: format!("BPFI{tag}"), points: bi, color: PALETTE[(2 * i + 1) % PALETTE.len()] });
                }
            }
            if series.is_empty() {
                continue;
            }
            let title = format!("{}: relative error of the BPFs, {what}", meta.name.as_deref().unwrap_or("study"));
            xy(&dir.join(format!("{stem}_vs_{}.png", file_key(key))), &title, key, "Δf = (f_d − f_p)/f_p [%]", &series)?;
        }
    }
    // Spread of the impact spacing (the '1–2 % slip' of the literature) against each swept parameter.
    for (a, key) in meta.sweep_keys.iter().enumerate() {
        if !meta.points.iter().all(|p| p[a].is_float() || p[a].is_integer()) {
            continue;
        }
        let mut curves: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
        for r in &ok {
            let p = r["point"].as_u64().unwrap_or(0) as usize;
            let (Some(values), Some(v)) = (meta.points.get(p), num(&r["impact_spacing_std_percent"])) else { continue };
            let others: Vec<String> = meta.sweep_keys.iter().zip(values).enumerate().filter(|(b, _)| *b != a).map(|(_, (k, v))| format!("{k} = {}", label(v))).collect();
            curves.entry(others.join(", ")).or_default().push((toml_num(&values[a]).unwrap_or(f64::NAN), v));
        }
        let series: Vec<XySeries> = curves
            .into_iter()
            .enumerate()
            .map(|(i, (name, mut pts))| {
                pts.sort_by(|p, q| p.0.total_cmp(&q.0));
                XySeries { label: if name.is_empty() { "impact spacing".into() } else { name }, points: pts, color: PALETTE[i % PALETTE.len()] }
            })
            .collect();
        if !series.is_empty() {
            let title = format!("{}: spread of the impact spacing", meta.name.as_deref().unwrap_or("study"));
            xy(&dir.join(format!("impact_spacing_vs_{}.png", file_key(key))), &title, key, "standard deviation / mean [%]", &series)?;
        }
    }
    if meta.samples > 1 {
        for k in ["bpfo_hz_dynamic", "bpfi_hz_dynamic", "bpfo_hz_envelope", "bpfi_hz_envelope", "skidding_percent"] {
            let v: Vec<f64> = ok.iter().filter_map(|r| num(&r[k])).collect();
            if v.len() > 1 {
                histogram(&dir.join(format!("histogram_{k}.png")), &format!("{}: {k} over {} variants", meta.name.as_deref().unwrap_or("study"), v.len()), k, &v, 30)?;
            }
        }
    }
    Ok(())
}
