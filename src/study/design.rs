//! A study file as a design: its `[[sweep]]` tables as the axes of the
//! grid, its `[[random]]` tables as the draws, `samples` per point (see
//! `crate::design`: variant i's draws come from (seed, i) alone).

use super::spec::{StudyError, StudySpec};
use crate::config::{self, Case};
use crate::design::{self, Axis, Column, Dist, Draw};

pub use crate::design::describe;

/// The expanded study.
pub struct Design {
    pub spec: StudySpec,
    pub design: design::Design,
}

impl Design {
    pub fn new(spec: StudySpec, study_file: &std::path::Path) -> Result<Self, StudyError> {
        let (user, preset) = match (spec.base_path(study_file), &spec.study.preset) {
            (Some(p), None) => (config::read_table(&p)?, None),
            (None, Some(p)) => (toml::Table::new(), Some(p.clone())),
            (None, None) => (toml::Table::new(), Some("niu2015".to_string())),
            (Some(_), Some(_)) => return Err(StudyError::Invalid("[study] takes `base` or `preset`, not both".into())),
        };
        let mut overrides = Vec::new();
        for (k, v) in &spec.overrides {
            let path: Vec<String> = k.split('.').map(str::to_string).collect();
            if path.len() < 2 {
                return Err(StudyError::Invalid(format!("[overrides] key `{k}` must be section.key")));
            }
            overrides.push((path, v.clone()));
        }
        // A key set by two tables would silently keep one of them.
        let mut seen = std::collections::BTreeMap::new();
        let set_by = spec.sweep.iter().flat_map(|s| std::iter::once(&s.key).chain(&s.also).map(move |k| (k, format!("[[sweep]] `{}`", s.key))));
        for (k, table) in set_by.chain(spec.random.iter().map(|r| (&r.key, format!("[[random]] `{}`", r.key)))) {
            if let Some(first) = seen.insert(k.clone(), table.clone()) {
                return Err(StudyError::Invalid(format!("`{k}` is set by {first} and again by {table}: give each key one sweep or random draw")));
            }
        }
        let mut axes = Vec::new();
        for s in &spec.sweep {
            let values = design::sweep_values(s)?;
            axes.push(Axis { points: values.len(), columns: vec![Column { key: s.key.clone(), also: s.also.clone(), values }] });
        }
        let mut draws = Vec::new();
        for r in &spec.random {
            if r.per_ball && r.key != "bearing.ball_diameter_m" {
                return Err(StudyError::Invalid(format!("random `{}`: per_ball applies to bearing.ball_diameter_m only", r.key)));
            }
            draws.push(Draw { key: r.key.clone(), dist: Dist::parse(r)?, per_ball: r.per_ball });
        }
        let samples = if draws.is_empty() { 1 } else { spec.study.samples.unwrap_or(1).max(1) };
        if !draws.is_empty() && spec.study.samples == Some(0) {
            return Err(StudyError::Invalid("[study] samples must be ≥ 1".into()));
        }
        let design = design::Design::new(user, preset, overrides, axes, draws, samples, spec.study.seed);
        let d = Design { spec, design };
        // Fail early, naming the variant, on keys or values that do not fit.
        for i in [0, d.variants() - 1] {
            d.variant(i)?;
        }
        Ok(d)
    }

    pub fn variants(&self) -> usize {
        self.design.variants()
    }

    /// Sweep point of variant i.
    pub fn point_of(&self, i: usize) -> usize {
        self.design.point_of(i)
    }

    /// Variant i's case and the values it took, key by key.
    pub fn variant(&self, i: usize) -> Result<(Case, Vec<(String, toml::Value)>), StudyError> {
        Ok(self.design.variant(i)?)
    }

    /// The swept keys (one per `[[sweep]]`), in the order of a point's values.
    pub fn sweep_keys(&self) -> &[String] {
        self.design.keys()
    }

    pub fn points(&self) -> &[Vec<toml::Value>] {
        self.design.points()
    }

    pub fn random_keys(&self) -> Vec<String> {
        self.design.draws().iter().map(|d| d.key.clone()).collect()
    }

    /// Monte Carlo variants per sweep point.
    pub fn samples(&self) -> usize {
        self.design.samples()
    }
}
