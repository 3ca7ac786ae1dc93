//! The distributions of `[[random]]` draws.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use super::spec::Random;
use super::DesignError;

/// A parsed distribution.
#[derive(Clone, Debug, PartialEq)]
pub enum Dist {
    Uniform { low: f64, high: f64 },
    Normal { mean: f64, std: f64 },
    TruncNormal { mean: f64, std: f64, low: f64, high: f64 },
    LogNormal { median: f64, sigma: f64 },
    Choice(Vec<toml::Value>),
}

fn need(r: &Random, name: &str, v: Option<f64>) -> Result<f64, DesignError> {
    let v = v.ok_or_else(|| DesignError::Invalid(format!("random `{}`: distribution {} needs `{name}`", r.key, r.distribution)))?;
    if !v.is_finite() {
        return Err(DesignError::Invalid(format!("random `{}`: `{name}` = {v} must be finite", r.key)));
    }
    Ok(v)
}

fn phi(x: f64) -> f64 {
    0.5 * libm::erfc(-x / std::f64::consts::SQRT_2)
}

impl Dist {
    pub fn parse(r: &Random) -> Result<Self, DesignError> {
        let bad = |m: String| DesignError::Invalid(format!("random `{}`: {m}", r.key));
        let d = match r.distribution.as_str() {
            "uniform" => {
                let (low, high) = (need(r, "low", r.low)?, need(r, "high", r.high)?);
                if !(low < high) {
                    return Err(bad(format!("uniform needs low < high (got {low}, {high})")));
                }
                Dist::Uniform { low, high }
            }
            "normal" => {
                let (mean, std) = (need(r, "mean", r.mean)?, need(r, "std", r.std)?);
                if std < 0.0 {
                    return Err(bad(format!("std = {std} must be ≥ 0")));
                }
                Dist::Normal { mean, std }
            }
            "truncnormal" => {
                let (mean, std, low, high) = (need(r, "mean", r.mean)?, need(r, "std", r.std)?, need(r, "low", r.low)?, need(r, "high", r.high)?);
                if !(std > 0.0) {
                    return Err(bad(format!("std = {std} must be > 0")));
                }
                if !(low < high) {
                    return Err(bad(format!("truncnormal needs low < high (got {low}, {high})")));
                }
                let mass = phi((high - mean) / std) - phi((low - mean) / std);
                if mass < 1e-3 {
                    return Err(bad(format!("truncnormal: [{low}, {high}] holds only {mass:.1e} of N({mean}, {std}); move the interval or widen std")));
                }
                Dist::TruncNormal { mean, std, low, high }
            }
            "lognormal" => {
                let (median, sigma) = (need(r, "median", r.median)?, need(r, "sigma", r.sigma)?);
                if !(median > 0.0) || sigma < 0.0 {
                    return Err(bad(format!("lognormal needs median > 0 and sigma ≥ 0 (got {median}, {sigma})")));
                }
                Dist::LogNormal { median, sigma }
            }
            "choice" => {
                let v = r.values.clone().unwrap_or_default();
                if v.is_empty() {
                    return Err(bad("choice needs a non-empty `values` list".into()));
                }
                Dist::Choice(v)
            }
            other => return Err(bad(format!("unknown distribution `{other}` (uniform, normal, truncnormal, lognormal, choice)"))),
        };
        Ok(d)
    }

    pub fn sample(&self, rng: &mut ChaCha8Rng) -> toml::Value {
        let n = |rng: &mut ChaCha8Rng| -> f64 { StandardNormal.sample(rng) };
        let f = match self {
            Dist::Uniform { low, high } => low + (high - low) * rng.random::<f64>(),
            Dist::Normal { mean, std } => mean + std * n(rng),
            Dist::TruncNormal { mean, std, low, high } => loop {
                let x = mean + std * n(rng);
                if x >= *low && x <= *high {
                    break x;
                }
            },
            Dist::LogNormal { median, sigma } => median * (sigma * n(rng)).exp(),
            Dist::Choice(v) => return v[rng.random_range(0..v.len())].clone(),
        };
        toml::Value::Float(f)
    }
}
