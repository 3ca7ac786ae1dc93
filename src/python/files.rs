//! `study` and `dataset`: runs that write a folder (chunks, tables,
//! summaries), from a spec file or a dict shaped like one.

use std::path::{Path, PathBuf};

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use super::values::{table, to_py};
use super::{case_error, detached, run::backend};

/// A spec given as a dict, written to a temporary TOML file; a relative
/// path in it (`[study] base`, `[dataset] bearing`) is taken from the
/// working directory, as a path given to Python would be.
struct Spec {
    path: PathBuf,
    _file: Option<tempfile::NamedTempFile>,
}

fn spec(v: &Bound<'_, PyAny>, section: &str, key: &str) -> PyResult<Spec> {
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = table("", d)?;
        if let Some(toml::Value::Table(s)) = t.get_mut(section) {
            if let Some(toml::Value::String(p)) = s.get_mut(key) {
                if !crate::config::is_preset(p) && Path::new(p.as_str()).is_relative() {
                    let cwd = std::env::current_dir().map_err(case_error)?;
                    *p = cwd.join(&*p).display().to_string();
                }
            }
        }
        let text = toml::to_string(&t).map_err(case_error)?;
        let file = tempfile::Builder::new().prefix(&format!("ballpass-{section}-")).suffix(".toml").tempfile().map_err(case_error)?;
        std::fs::write(file.path(), text).map_err(case_error)?;
        return Ok(Spec { path: file.path().to_path_buf(), _file: Some(file) });
    }
    if v.is_instance_of::<PyString>() || v.hasattr("__fspath__")? {
        let os = v.py().import("os")?;
        let p: String = os.call_method1("fspath", (v,))?.extract()?;
        return Ok(Spec { path: PathBuf::from(p), _file: None });
    }
    Err(case_error(format!("{section} = {}: give a TOML path or a dict shaped like the file", v.repr()?)))
}

/// `--shard K/N` from "K/N" or (K, N).
fn shard(v: Option<&Bound<'_, PyAny>>) -> PyResult<(usize, usize)> {
    let text = match v.filter(|v| !v.is_none()) {
        None => None,
        Some(v) => Some(match v.extract::<(usize, usize)>() {
            Ok((k, n)) => format!("{k}/{n}"),
            Err(_) => v.extract::<String>().map_err(|_| case_error("shard: give \"K/N\" or (K, N)"))?,
        }),
    };
    crate::study::shard_from(text.as_deref()).map_err(case_error)
}

fn out_dir(out: Option<PathBuf>, spec: &Spec, suffix: &str) -> PyResult<PathBuf> {
    if out.is_none() && spec._file.is_some() {
        return Err(case_error("out: a spec given as a dict needs an output folder"));
    }
    let out = crate::cli::default_out(&out, &spec.path, suffix);
    crate::io::check_out_dir(&out, "out").map_err(case_error)?;
    Ok(out)
}

/// `ballpass study FILE --out DIR --backend B --shard K/N --chunk C --json`.
#[pyfunction]
#[pyo3(signature = (study, out=None, backend=None, shard=None, chunk=None, progress=None))]
pub(crate) fn study<'py>(
    py: Python<'py>,
    study: &Bound<'py, PyAny>,
    out: Option<PathBuf>,
    backend: Option<&str>,
    shard: Option<&Bound<'py, PyAny>>,
    chunk: Option<usize>,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = spec(study, "study", "base")?;
    let out = out_dir(out, &s, "_results")?;
    let opts = crate::study::Options { out: out.clone(), backend: backend_of(backend)?, shard: self::shard(shard)?, chunk, quiet: progress.is_none() };
    let o = detached(py, progress, |p| crate::study::run(&s.path, &opts, &mut |done, total, _| p.set(done as f64, total as f64)))?.map_err(case_error)?;
    let d = PyDict::new(py);
    d.set_item("out", out.display().to_string())?;
    d.set_item("summary", to_py(py, &o.summary)?)?;
    d.set_item("variants", o.variants)?;
    d.set_item("chunks", o.chunks)?;
    d.set_item("ran_chunks", o.ran_chunks)?;
    d.set_item("skipped_chunks", o.skipped_chunks)?;
    d.set_item("backend", o.backend)?;
    d.set_item("adapter", o.adapter)?;
    d.set_item("wall_seconds", o.wall_seconds)?;
    d.set_item("throughput", o.throughput)?;
    d.set_item("complete", o.complete)?;
    Ok(d)
}

fn backend_of(name: Option<&str>) -> PyResult<Option<crate::config::Backend>> {
    backend(name)
}

/// `ballpass dataset FILE --out DIR --backend B --shard K/N --json`.
#[pyfunction]
#[pyo3(signature = (spec, out=None, backend=None, shard=None, progress=None))]
pub(crate) fn dataset<'py>(
    py: Python<'py>,
    spec: &Bound<'py, PyAny>,
    out: Option<PathBuf>,
    backend: Option<&str>,
    shard: Option<&Bound<'py, PyAny>>,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = self::spec(spec, "dataset", "bearing")?;
    let out = out_dir(out, &s, "_data")?;
    let opts = crate::dataset::Options { out: out.clone(), backend: backend_of(backend)?, shard: self::shard(shard)?, quiet: progress.is_none() };
    let o = detached(py, progress, |p| crate::dataset::run(&s.path, &opts, &mut |x| p.set(x.simulations_done, x.simulations as f64)))?.map_err(case_error)?;
    let d = PyDict::new(py);
    d.set_item("out", out.display().to_string())?;
    d.set_item("report", to_py(py, &o.report)?)?;
    d.set_item("examples", o.examples)?;
    d.set_item("ran_chunks", o.ran_chunks)?;
    d.set_item("skipped_chunks", o.skipped_chunks)?;
    d.set_item("backend", o.backend)?;
    d.set_item("wall_seconds", o.wall_seconds)?;
    d.set_item("examples_per_second", o.examples_per_second)?;
    d.set_item("complete", o.complete)?;
    Ok(d)
}

/// A dict as TOML text (the form a spec or case file takes).
#[pyfunction]
pub(crate) fn to_toml(d: &Bound<'_, PyDict>) -> PyResult<String> {
    toml::to_string(&table("", d)?).map_err(case_error)
}
