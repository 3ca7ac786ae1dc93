//! Cases from Python: a dict shaped like the TOML file, a path, or a preset
//! name, with `set` overrides turned into the command line's
//! `section.key=value` text, so that they take its parser and validation
//! and fail with its messages.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};

use super::values::{table, to_py, to_toml, toml_text};
use super::case_error;
use crate::config::{Case, CaseError};

/// Where a case comes from.
pub(crate) enum Source {
    /// The default case (preset niu2015).
    Default,
    /// A preset name or a TOML path, as the command line's CASE argument.
    Text(String),
    /// A dict, written out as TOML for the library's loader.
    Table(toml::Table),
}

pub(crate) fn source(case: Option<&Bound<'_, PyAny>>) -> PyResult<Source> {
    let Some(c) = case.filter(|c| !c.is_none()) else { return Ok(Source::Default) };
    if let Ok(d) = c.cast::<PyDict>() {
        return Ok(Source::Table(table("", d)?));
    }
    if c.is_instance_of::<PyString>() || c.hasattr("__fspath__")? {
        let os = c.py().import("os")?;
        return Ok(Source::Text(os.call_method1("fspath", (c,))?.extract()?));
    }
    Err(case_error(format!("case = {}: give a dict, a TOML path or a preset name", c.repr()?)))
}

/// The `--set` texts of `set`: a dict of `"section.key": value`, or a list
/// of `"section.key=value"` strings taken as the command line takes them.
pub(crate) fn overrides(set: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<String>> {
    let Some(s) = set.filter(|s| !s.is_none()) else { return Ok(Vec::new()) };
    if let Ok(d) = s.cast::<PyDict>() {
        let mut out = Vec::new();
        for (k, v) in d.iter() {
            let key: String = k.extract().map_err(|_| case_error(format!("set: keys must be \"section.key\" strings, got {}", k.repr().map(|r| r.to_string()).unwrap_or_default())))?;
            if v.is_none() {
                return Err(case_error(format!("set[{key:?}] = None: give a value")));
            }
            out.push(format!("{key}={}", toml_text(&to_toml(&key, &v)?)));
        }
        return Ok(out);
    }
    if s.is_instance_of::<PyList>() || s.is_instance_of::<PyTuple>() {
        return s.try_iter()?.map(|x| x?.extract::<String>()).collect();
    }
    Err(case_error(format!("set = {}: give a dict {{\"section.key\": value}}", s.repr()?)))
}

/// Calls `f` with the case source as the command line's CASE argument: a
/// dict is written to a temporary TOML file first.
pub(crate) fn with_path<T>(src: &Source, f: impl FnOnce(Option<&str>) -> Result<T, CaseError>) -> Result<T, CaseError> {
    match src {
        Source::Default => f(None),
        Source::Text(s) => f(Some(s)),
        Source::Table(t) => {
            let io = |e: std::io::Error| CaseError::Io { path: "a temporary case file".into(), message: e.to_string() };
            let file = tempfile::Builder::new().prefix("ballpass-case-").suffix(".toml").tempfile().map_err(io)?;
            let text = toml::to_string(t).map_err(|e| CaseError::Schema { message: e.to_string() })?;
            std::fs::write(file.path(), text).map_err(io)?;
            let path = file.path().to_str().ok_or_else(|| CaseError::Io { path: file.path().display().to_string(), message: "not UTF-8".into() })?.to_string();
            f(Some(&path))
        }
    }
}

/// A case from Python's arguments, resolved and validated.
pub(crate) fn load(case: Option<&Bound<'_, PyAny>>, bearing: Option<&str>, set: Option<&Bound<'_, PyAny>>) -> PyResult<Case> {
    let src = source(case)?;
    let sets = overrides(set)?;
    with_path(&src, |p| crate::config::load_case(p, bearing, &sets)).map_err(case_error)
}

/// The resolved case as a dict: every key, the preset's values filled in.
#[pyfunction]
#[pyo3(signature = (case=None, set=None, bearing=None))]
pub(crate) fn load_case<'py>(py: Python<'py>, case: Option<&Bound<'py, PyAny>>, set: Option<&Bound<'py, PyAny>>, bearing: Option<&str>) -> PyResult<Bound<'py, PyAny>> {
    let c = load(case, bearing, set)?;
    let v = serde_json::to_value(c.to_table()).map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    to_py(py, &v)
}
