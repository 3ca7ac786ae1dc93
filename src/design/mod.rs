//! Variants of a base case, as studies and ensembles build them: a grid of
//! axes (each a set of keys that take their values together, point by
//! point) times `samples` draws per point. Variant i is point i / samples;
//! its draws come from (seed, i) alone, so that no variant depends on how
//! many run with it, how they are chunked, sharded or on which backend.
//! A float set on a key the base case holds as an integer (balls, strips,
//! defect.ball) becomes the nearest integer, whichever table set it.

pub mod dist;
pub mod spec;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

pub use dist::Dist;
pub use spec::{sweep_values, Random, Sweep};

use crate::config::{self, Case, CaseError};

#[derive(Debug, thiserror::Error)]
pub enum DesignError {
    #[error("{0}")]
    Invalid(String),
    /// A variant whose values the case does not accept.
    #[error("variant {index} ({values}): {source}")]
    Variant { index: usize, values: String, source: CaseError },
    #[error(transparent)]
    Case(#[from] CaseError),
}

/// One key an axis sets, its value at each of the axis's points, and the
/// further keys set to the same value (recorded under `key` alone).
#[derive(Clone, Debug)]
pub struct Column {
    pub key: String,
    pub also: Vec<String>,
    pub values: Vec<toml::Value>,
}

/// Keys that move together over `points` points (none: the points repeat the base).
#[derive(Clone, Debug)]
pub struct Axis {
    pub points: usize,
    pub columns: Vec<Column>,
}

/// A key drawn per variant (per ball: every ball's diameter).
#[derive(Clone, Debug)]
pub struct Draw {
    pub key: String,
    pub dist: Dist,
    pub per_ball: bool,
}

/// What one resolved variant holds in memory before anything runs: its case
/// and varied values, with a few kilobytes of their tables.
pub const HELD_VARIANT_BYTES: usize = std::mem::size_of::<(Case, Vec<(String, toml::Value)>)>() + 4096;

/// The expanded design.
pub struct Design {
    user: toml::Table,
    preset: Option<String>,
    /// The base case without the design's values, for the integer rule.
    base: toml::Table,
    overrides: Vec<(Vec<String>, toml::Value)>,
    /// The recorded key of every column, in the order of a point's values.
    keys: Vec<String>,
    also: Vec<Vec<String>>,
    /// The grid of the axes' points (row-major: the last axis fastest).
    points: Vec<Vec<toml::Value>>,
    draws: Vec<Draw>,
    samples: usize,
    seed: u64,
}

fn path(key: &str) -> Vec<String> {
    key.split('.').map(str::to_string).collect()
}

impl Design {
    /// The design over a base (a user table with an optional bearing preset)
    /// with `overrides` applied to every variant.
    pub fn new(
        user: toml::Table,
        preset: Option<String>,
        overrides: Vec<(Vec<String>, toml::Value)>,
        axes: Vec<Axis>,
        draws: Vec<Draw>,
        samples: usize,
        seed: u64,
    ) -> Self {
        let base = config::resolve(user.clone(), preset.as_deref(), &[]).map(|c| c.to_table()).unwrap_or_default();
        let mut points: Vec<Vec<toml::Value>> = vec![Vec::new()];
        let (mut keys, mut also) = (Vec::new(), Vec::new());
        for a in &axes {
            for c in &a.columns {
                keys.push(c.key.clone());
                also.push(c.also.clone());
            }
            points = points
                .into_iter()
                .flat_map(|p| {
                    (0..a.points).map(move |j| {
                        let mut q = p.clone();
                        q.extend(a.columns.iter().map(|c| c.values[j].clone()));
                        q
                    })
                })
                .collect();
        }
        Design { user, preset, base, overrides, keys, also, points, draws, samples: samples.max(1), seed }
    }

    pub fn variants(&self) -> usize {
        self.points.len() * self.samples
    }

    /// Grid point of variant i.
    pub fn point_of(&self, i: usize) -> usize {
        i / self.samples
    }

    pub fn keys(&self) -> &[String] {
        &self.keys
    }

    pub fn points(&self) -> &[Vec<toml::Value>] {
        &self.points
    }

    pub fn draws(&self) -> &[Draw] {
        &self.draws
    }

    pub fn samples(&self) -> usize {
        self.samples
    }

    /// `values` (key, value) under the integer rule, as the case takes them.
    pub fn rounded(&self, values: &[(String, toml::Value)]) -> Vec<(String, toml::Value)> {
        let o: Vec<_> = values.iter().map(|(k, v)| (path(k), v.clone())).collect();
        values.iter().zip(round_integers(&o, &self.base)).map(|((k, _), (_, v))| (k.clone(), v)).collect()
    }

    /// Variant i's case and the values it took, key by key: the axes'
    /// columns in order, then the draws in order (as drawn: a study's
    /// table has always shown a float swept on an integer key unrounded).
    pub fn variant(&self, i: usize) -> Result<(Case, Vec<(String, toml::Value)>), DesignError> {
        let p = &self.points[self.point_of(i)];
        let mut o = self.overrides.clone();
        let mut values = Vec::new();
        for ((k, also), v) in self.keys.iter().zip(&self.also).zip(p) {
            o.push((path(k), v.clone()));
            for a in also {
                o.push((path(a), v.clone()));
            }
            values.push((k.clone(), v.clone()));
        }
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (i as u64));
        let mut per_ball = None;
        for d in &self.draws {
            if d.per_ball {
                per_ball = Some(d.dist.clone());
                continue;
            }
            let v = d.dist.sample(&mut rng);
            values.push((d.key.clone(), v.clone()));
            o.push((path(&d.key), v));
        }
        let named = |values: &[(String, toml::Value)], e: CaseError| DesignError::Variant { index: i, values: describe(values), source: e };
        let o = round_integers(&o, &self.base);
        let mut case = config::resolve(self.user.clone(), self.preset.as_deref(), &o).map_err(|e| named(&values, e))?;
        if let Some(d) = per_ball {
            // Each ball's diameter drawn; stored as deviations from the nominal.
            let nominal = case.bearing.ball_diameter_m;
            let dev: Vec<f64> = (0..case.bearing.balls).map(|_| d.sample(&mut rng).as_float().unwrap_or(nominal) - nominal).collect();
            let spread = dev.iter().map(|x| x * x).sum::<f64>().sqrt() / (dev.len() as f64).sqrt();
            values.push(("bearing.ball_diameter_rms_deviation_m".into(), toml::Value::Float(spread)));
            let mut o = o;
            o.push((vec!["bearing".into(), "ball_diameter_deviations_m".into()], toml::Value::Array(dev.into_iter().map(toml::Value::Float).collect())));
            case = config::resolve(self.user.clone(), self.preset.as_deref(), &o).map_err(|e| named(&values, e))?;
        }
        Ok((case, values))
    }
}

/// The integer rule: a float set on a key that the base case holds as an
/// integer becomes the nearest integer (a section that is an array of
/// tables, such as `defect`, is looked up in its first table, as
/// `config::set_path` sets it).
pub fn round_integers(o: &[(Vec<String>, toml::Value)], base: &toml::Table) -> Vec<(Vec<String>, toml::Value)> {
    o.iter()
        .map(|(p, v)| {
            let mut cur = Some(base);
            for s in &p[..p.len() - 1] {
                cur = cur.and_then(|t| t.get(s)).and_then(|x| x.as_table().or_else(|| x.as_array().and_then(|a| a.first()).and_then(|x| x.as_table())));
            }
            let is_int = matches!(cur.and_then(|t| t.get(&p[p.len() - 1])), Some(toml::Value::Integer(_)));
            match (v, is_int) {
                (toml::Value::Float(f), true) => (p.clone(), toml::Value::Integer(f.round() as i64)),
                _ => (p.clone(), v.clone()),
            }
        })
        .collect()
}

pub fn describe(values: &[(String, toml::Value)]) -> String {
    values.iter().map(|(k, v)| format!("{k} = {v}")).collect::<Vec<_>>().join(", ")
}
