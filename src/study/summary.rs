//! summary.json: per output its mean, standard deviation and 5/50/95
//! percentiles, over all variants and per sweep point.

use serde_json::{json, Map, Value};

use super::Meta;

/// Outputs summarised per sweep point (all numeric ones are summarised overall).
pub const KEY_OUTPUTS: &[&str] = &[
    "bpfo_relative_error_percent",
    "bpfi_relative_error_percent",
    "bpfo_envelope_relative_error_percent",
    "bpfi_envelope_relative_error_percent",
    "bpfo_hz_dynamic",
    "bpfi_hz_dynamic",
    "bpfo_hz_envelope",
    "bpfi_hz_envelope",
    "skidding_percent",
    "contact_angle_inner_deg",
    "contact_angle_outer_deg",
    "impact_spacing_std_percent",
];

pub fn stats(v: &[f64]) -> Value {
    let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if s.is_empty() {
        return json!({"count": 0});
    }
    s.sort_by(f64::total_cmp);
    let n = s.len() as f64;
    let mean = s.iter().sum::<f64>() / n;
    let std = if s.len() > 1 { (s.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0)).sqrt() } else { 0.0 };
    // Linear interpolation between order statistics (numpy's default).
    let q = |p: f64| {
        let h = p * (n - 1.0);
        let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
        s[lo] + (h - lo as f64) * (s[hi] - s[lo])
    };
    json!({"count": s.len(), "mean": mean, "std": std, "p5": q(0.05), "p50": q(0.5), "p95": q(0.95)})
}

fn column(rows: &[&Value], k: &str) -> Vec<f64> {
    rows.iter().filter_map(|r| r.get(k).and_then(|v| v.as_f64())).collect()
}

pub fn summarise(meta: &Meta, rows: &[Value], complete: bool) -> Value {
    let ok: Vec<&Value> = rows.iter().filter(|r| r["diverged"] != json!(true)).collect();
    let skip = ["index", "point", "sample"];
    let mut outputs = Map::new();
    if let Some(first) = ok.first().and_then(|r| r.as_object()) {
        for (k, v) in first {
            if v.is_number() && !skip.contains(&k.as_str()) {
                outputs.insert(k.clone(), stats(&column(&ok, k)));
            }
        }
    }
    let mut by_point = Vec::new();
    if !meta.sweep_keys.is_empty() {
        for (p, values) in meta.points.iter().enumerate() {
            let at: Vec<&Value> = ok.iter().copied().filter(|r| r["point"].as_u64() == Some(p as u64)).collect();
            let mut o = Map::new();
            let params: Map<String, Value> =
                meta.sweep_keys.iter().cloned().zip(values.iter().map(|v| serde_json::to_value(v).unwrap_or(Value::Null))).collect();
            o.insert("point".into(), json!(p));
            o.insert("parameters".into(), Value::Object(params));
            o.insert("variants".into(), json!(at.len()));
            for k in KEY_OUTPUTS {
                let c = column(&at, k);
                if !c.is_empty() {
                    o.insert((*k).into(), stats(&c));
                }
            }
            by_point.push(Value::Object(o));
        }
    }
    json!({
        "name": meta.name,
        "variants": rows.len(),
        "diverged": rows.len() - ok.len(),
        "complete": complete,
        "sweep_keys": meta.sweep_keys,
        "samples_per_point": meta.samples,
        "outputs": outputs,
        "by_point": by_point,
    })
}
