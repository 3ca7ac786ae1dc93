//! What varies, as a study file writes it: `[[sweep]]` tables (keys and
//! their values at each point) and `[[random]]` tables (a key and its
//! distribution). A contract: extend it, rename nothing.

use serde::{Deserialize, Serialize};

use super::DesignError;

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Sweep {
    pub key: String,
    /// Further keys that take the same value at every point (e.g. both
    /// groove curvature factors swept together).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub also: Vec<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub values: Option<Vec<toml::Value>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub from: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steps: Option<usize>,
    /// "linear" (default) or "log" spacing of from/to/steps.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale: Option<String>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Random {
    pub key: String,
    pub distribution: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub low: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub high: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mean: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub std: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub median: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub values: Option<Vec<toml::Value>>,
    /// One draw per ball (only `bearing.ball_diameter_m`: each ball's diameter
    /// within a tolerance class, the physical source of BPF scatter).
    #[serde(default)]
    pub per_ball: bool,
}

/// The values of a sweep, point by point: its `values`, or `steps` values
/// evenly spaced from `from` to `to` (linearly, or on a log scale).
pub fn sweep_values(s: &Sweep) -> Result<Vec<toml::Value>, DesignError> {
    let bad = |m: &str| DesignError::Invalid(format!("sweep `{}`: {m}", s.key));
    match (&s.values, s.from, s.to, s.steps) {
        (Some(v), None, None, None) => {
            if v.is_empty() {
                return Err(bad("`values` is empty"));
            }
            Ok(v.clone())
        }
        (None, Some(a), Some(b), Some(n)) => {
            if n == 0 || !a.is_finite() || !b.is_finite() {
                return Err(bad("from/to must be finite and steps ≥ 1"));
            }
            let log = match s.scale.as_deref() {
                None | Some("linear") => false,
                Some("log") => {
                    if !(a > 0.0 && b > 0.0) {
                        return Err(bad("a log scale needs from, to > 0"));
                    }
                    true
                }
                Some(o) => return Err(bad(&format!("scale `{o}` is not linear or log"))),
            };
            Ok((0..n)
                .map(|i| {
                    let f = if n == 1 { 0.0 } else { i as f64 / (n - 1) as f64 };
                    toml::Value::Float(if log { (a.ln() + f * (b.ln() - a.ln())).exp() } else { a + f * (b - a) })
                })
                .collect())
        }
        _ => Err(bad("give either `values` or all of `from`, `to`, `steps`")),
    }
}
