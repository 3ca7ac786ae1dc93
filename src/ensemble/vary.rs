//! Variants of a base case from `--vary section.key=LO:HI` (or a list
//! `a,b,c`), as a one-axis design (`crate::design`): every `--vary` key is a
//! column of the one axis of `--variants` points, LO:HI evenly spaced over
//! them (a study's `from`/`to`/`steps` sweep) and a list cycled. With
//! `random`, each LO:HI key is instead a uniform draw of the design, from
//! (seed, variant index) alone as a study's draws are, so that a variant's
//! values never depend on how many others run with it or how they are
//! chunked. Floats on integer keys round as in studies.

use crate::config::{self, Case, CaseError};
use crate::design::{self, Column, Design, DesignError, Dist, Draw, Sweep};

pub use crate::design::HELD_VARIANT_BYTES;

#[derive(Clone, Debug, PartialEq)]
pub enum Axis {
    Range { path: Vec<String>, lo: f64, hi: f64 },
    List { path: Vec<String>, values: Vec<toml::Value> },
}

impl Axis {
    pub fn key(&self) -> String {
        match self {
            Axis::Range { path, .. } | Axis::List { path, .. } => path.join("."),
        }
    }
}

pub fn parse_axis(s: &str) -> Result<Axis, CaseError> {
    let (path, value) = config::parse_override(s)?;
    let text = s.split_once('=').map(|(_, v)| v.trim()).unwrap_or("");
    let bad = |m: &str| CaseError::Override { text: s.into(), message: m.into() };
    if let Some((a, b)) = text.split_once(':') {
        let lo: f64 = a.trim().parse().map_err(|_| bad("LO:HI must be two numbers, e.g. operating.shaft_rpm=3000:15000"))?;
        let hi: f64 = b.trim().parse().map_err(|_| bad("LO:HI must be two numbers, e.g. operating.shaft_rpm=3000:15000"))?;
        if !(lo.is_finite() && hi.is_finite()) {
            return Err(bad("LO and HI must be finite"));
        }
        return Ok(Axis::Range { path, lo, hi });
    }
    let values: Vec<toml::Value> = if text.contains(',') {
        text.split(',').map(|v| config::parse_value(v.trim())).collect()
    } else {
        vec![value]
    };
    Ok(Axis::List { path, values })
}

/// The cases of an ensemble: `base` (a preset/file and overrides) with the
/// axes applied; each varied value is returned with its key, in the order
/// the axes were given.
pub fn cases(
    source: Option<&str>,
    bearing: Option<&str>,
    sets: &[String],
    axes: &[Axis],
    n: usize,
    random: Option<u64>,
) -> Result<Vec<(Case, Vec<(String, toml::Value)>)>, CaseError> {
    crate::io::check_memory(n, HELD_VARIANT_BYTES, "ensemble variants").map_err(|m| CaseError::range("--variants", n, m))?;
    // The base must hold as given: the integer rule applies to varied values only.
    let base = config::load_case(source, bearing, sets)?;
    for (k, a) in axes.iter().enumerate() {
        if axes[..k].iter().any(|b| b.key() == a.key()) {
            return Err(CaseError::range(&a.key(), "--vary given twice", "each key may be varied once"));
        }
    }
    let user = match source {
        Some(s) if !config::is_preset(s) => config::read_table(std::path::Path::new(s))?,
        _ => base.to_table(),
    };
    let mut ov = Vec::new();
    for s in sets {
        ov.push(config::parse_override(s)?);
    }
    if n == 0 {
        return Ok(Vec::new());
    }
    let d = one_axis(user, bearing.map(str::to_string), ov, axes, n, random);
    let order: Vec<String> = axes.iter().map(Axis::key).collect();
    (0..n)
        .map(|i| {
            let (case, mut values) = d.variant(i).map_err(|e| match e {
                DesignError::Variant { source: CaseError::Range { key, value, allowed }, .. } => {
                    CaseError::Range { key: format!("{key} (variant {i})"), value, allowed }
                }
                DesignError::Variant { source, .. } | DesignError::Case(source) => source,
                DesignError::Invalid(m) => CaseError::Schema { message: m },
            })?;
            // Draws come after the axis's columns in a design; the table keeps the --vary order.
            values.sort_by_key(|(k, _)| order.iter().position(|o| o == k));
            // An ensemble's table shows integer keys as the case took them.
            Ok((case, d.rounded(&values)))
        })
        .collect()
}

/// The one-axis design of `--vary`: lists cycled and LO:HI evenly spaced
/// over `n` points, or LO:HI drawn uniformly with `random`.
pub fn one_axis(user: toml::Table, preset: Option<String>, overrides: Vec<(Vec<String>, toml::Value)>, axes: &[Axis], n: usize, random: Option<u64>) -> Design {
    let mut columns = Vec::new();
    let mut draws = Vec::new();
    for a in axes {
        let key = a.key();
        let values = match a {
            Axis::List { values, .. } => (0..n).map(|i| values[i % values.len()].clone()).collect(),
            Axis::Range { lo, hi, .. } if random.is_some() => {
                draws.push(Draw { key, dist: Dist::Uniform { low: *lo, high: *hi }, per_ball: false });
                continue;
            }
            Axis::Range { lo, hi, .. } => {
                let s = Sweep { key: key.clone(), also: Vec::new(), values: None, from: Some(*lo), to: Some(*hi), steps: Some(n), scale: None };
                design::sweep_values(&s).expect("finite LO:HI over n ≥ 1 points")
            }
        };
        columns.push(Column { key, also: Vec::new(), values });
    }
    Design::new(user, preset, overrides, vec![design::Axis { points: n, columns }], draws, 1, random.unwrap_or(0))
}
