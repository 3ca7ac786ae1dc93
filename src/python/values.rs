//! Values across the boundary: JSON results to Python objects (through
//! Python's own `json`, so that every float reads back to the same double
//! the command line prints) and Python values to TOML.

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

use super::case_error;

/// A JSON value as Python dicts, lists, floats, ints, strings and None.
pub(crate) fn to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(v).map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// A Python value as TOML: bool, int, float, str, lists and tuples (arrays),
/// dicts (tables); numpy scalars through `__index__` / `__float__`.
/// `key` names the value in errors.
pub(crate) fn to_toml(key: &str, v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        let i: i64 = v.extract().map_err(|_| case_error(format!("{key} = {v}: the integer does not fit in 64 bits")))?;
        return Ok(toml::Value::Integer(i));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        return Ok(toml::Value::Table(table(key, d)?));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let mut a = Vec::new();
        for (i, x) in v.try_iter()?.enumerate() {
            a.push(to_toml(&format!("{key}[{i}]"), &x?)?);
        }
        return Ok(toml::Value::Array(a));
    }
    // numpy scalars and 0-d arrays: integers first (they also have __float__).
    if v.hasattr("dtype")? {
        let kind: String = v.getattr("dtype")?.getattr("kind")?.extract()?;
        match kind.as_str() {
            "b" => return Ok(toml::Value::Boolean(v.call_method0("__bool__")?.extract()?)),
            "i" | "u" => return Ok(toml::Value::Integer(v.call_method0("__index__")?.extract()?)),
            "f" => return Ok(toml::Value::Float(v.call_method0("__float__")?.extract()?)),
            _ => {}
        }
        if v.hasattr("tolist")? {
            return to_toml(key, &v.call_method0("tolist")?);
        }
    }
    let ty = v.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into());
    Err(case_error(format!("{key} = {}: a {ty} is not a case value (give a number, string, bool, list or dict)", v.repr().map(|r| r.to_string()).unwrap_or_default())))
}

/// A dict of str keys as a TOML table.
pub(crate) fn table(key: &str, d: &Bound<'_, PyDict>) -> PyResult<toml::Table> {
    let mut t = toml::Table::new();
    for (k, v) in d.iter() {
        let name: String = k.extract().map_err(|_| case_error(format!("{key}: keys must be strings, got {}", k.repr().map(|r| r.to_string()).unwrap_or_default())))?;
        let path = if key.is_empty() { name.clone() } else { format!("{key}.{name}") };
        if v.is_none() {
            return Err(case_error(format!("{path} = None: leave the key out to take the preset's value")));
        }
        t.insert(name, to_toml(&path, &v)?);
    }
    Ok(t)
}

/// A value as the text of `--set key=TEXT`: TOML, which the override
/// parser reads back to the same value.
pub(crate) fn toml_text(v: &toml::Value) -> String {
    v.to_string()
}
