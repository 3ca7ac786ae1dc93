//! Geometry-only and signal-only entry points: presets, kinematic and
//! loaded fault frequencies, the quasi-static equilibrium, and envelope
//! analysis of arrays.

use numpy::{IntoPyArray, PyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use super::case::{load, overrides, source, with_path, Source};
use super::values::to_py;
use super::{case_error, detached, run_error};
use crate::bearing::kinematics::KinematicFrequencies;
use crate::bearing::Geometry;
use crate::config::load_case;
use crate::model::Params;
use crate::quasistatic::{loaded_frequencies, solve, Limits, Options};
use crate::signal::config::{Band, EnvelopeConfig, FaultFrequencies};
use crate::signal::envelope::Analyzer;

fn json<T: serde::Serialize>(v: &T) -> PyResult<serde_json::Value> {
    serde_json::to_value(v).map_err(run_error)
}

/// The built-in bearing presets: name → description.
#[pyfunction]
pub(crate) fn presets(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    for (name, what) in crate::config::PRESETS {
        d.set_item(*name, *what)?;
    }
    Ok(d)
}

/// `ballpass kinematics [CASE] --bearing --shaft-rpm --contact-angle-deg
/// --set … [--loaded [--no-gyroscopic]] --json`.
#[pyfunction]
#[pyo3(signature = (bearing=None, shaft_rpm=None, loaded=false, set=None, case=None, contact_angle_deg=None, gyroscopic=true))]
pub(crate) fn kinematics<'py>(
    py: Python<'py>,
    bearing: Option<&str>,
    shaft_rpm: Option<f64>,
    loaded: bool,
    set: Option<&Bound<'py, PyAny>>,
    case: Option<&Bound<'py, PyAny>>,
    contact_angle_deg: Option<f64>,
    gyroscopic: bool,
) -> PyResult<Bound<'py, PyAny>> {
    // The same override texts as the command line builds from its flags.
    let mut sets = Vec::new();
    if let Some(rpm) = shaft_rpm {
        sets.push(format!("operating.shaft_rpm={rpm}"));
    }
    if let Some(deg) = contact_angle_deg {
        sets.push(format!("bearing.contact_angle_deg={deg}"));
    }
    sets.extend(overrides(set)?);
    let case = match source(case)? {
        Source::Default => load_case(Some(bearing.unwrap_or("niu2015")), None, &sets),
        src => with_path(&src, |p| load_case(p, bearing, &sets)),
    }
    .map_err(case_error)?;
    let g = Geometry::from_config(&case.bearing).map_err(case_error)?;
    if !loaded {
        return to_py(py, &json(&KinematicFrequencies::at_free_angle(&g, case.shaft_hz()))?);
    }
    let p = Params::from_case(&case).map_err(case_error)?;
    let limits = Limits { allow_overload: case.operating.allow_overload, ..Default::default() };
    let s = solve(&p, Options { gyroscopic, limits, ..Default::default() }).map_err(run_error)?;
    warn_all(py, &s.warnings)?;
    to_py(py, &json(&loaded_frequencies(&p, &s))?)
}

fn warn_all(py: Python<'_>, warnings: &[String]) -> PyResult<()> {
    let w = py.import("warnings")?;
    for m in warnings {
        w.call_method1("warn", (m.as_str(),))?;
    }
    Ok(())
}

/// `ballpass quasistatic [CASE] --set … [--no-gyroscopic] [--force] --json`.
#[pyfunction]
#[pyo3(signature = (case=None, set=None, bearing=None, gyroscopic=true, force=false))]
pub(crate) fn quasistatic<'py>(py: Python<'py>, case: Option<&Bound<'py, PyAny>>, set: Option<&Bound<'py, PyAny>>, bearing: Option<&str>, gyroscopic: bool, force: bool) -> PyResult<Bound<'py, PyAny>> {
    let case = load(case, bearing, set)?;
    let p = Params::from_case(&case).map_err(case_error)?;
    let limits = Limits { allow_overload: force || case.operating.allow_overload, ..Default::default() };
    let s = solve(&p, Options { gyroscopic, limits, ..Default::default() }).map_err(run_error)?;
    to_py(py, &json(&s)?)
}

/// Shaft speeds: one, or one per row; each finite and > 0.
fn shaft_speeds(v: &Bound<'_, PyAny>, rows: usize) -> PyResult<Vec<f64>> {
    let speeds: Vec<f64> = match v.extract::<f64>() {
        Ok(x) => vec![x],
        Err(_) => v.extract().map_err(|_| PyValueError::new_err(format!("shaft_hz = {}: give a number of Hz, or one per row", v.repr().map(|r| r.to_string()).unwrap_or_default())))?,
    };
    if speeds.len() != 1 && speeds.len() != rows {
        return Err(PyValueError::new_err(format!("shaft_hz: {} speeds for {rows} signals: give one, or one per row", speeds.len())));
    }
    if let Some((i, s)) = speeds.iter().enumerate().find(|(_, s)| !(s.is_finite() && **s > 0.0)) {
        return Err(PyValueError::new_err(format!("shaft_hz: speed {i} is {s}: the shaft frequency must be a finite number of Hz > 0")));
    }
    Ok(speeds)
}

/// `ballpass envelope` on the rows of a 2-D float64 array: one report per
/// row (the `--json` keys) with its squared envelope spectrum as arrays.
/// `run_case` and `run_summary` (a simulation's case and summary, as JSON
/// text) centre the search on that run's dynamic BPFs, as `--case DIR` does.
#[pyfunction]
#[pyo3(signature = (x, fs, bearing=None, shaft_hz=None, band=None, whiten=false, window=0.15, harmonics=5, run_case=None, run_summary=None))]
pub(crate) fn envelope<'py>(
    py: Python<'py>,
    x: PyReadonlyArray2<'py, f64>,
    fs: f64,
    bearing: Option<&Bound<'py, PyAny>>,
    shaft_hz: Option<&Bound<'py, PyAny>>,
    band: Option<&str>,
    whiten: bool,
    window: f64,
    harmonics: usize,
    run_case: Option<&Bound<'py, PyAny>>,
    run_summary: Option<&str>,
) -> PyResult<Bound<'py, PyList>> {
    let band: Band = band.unwrap_or("auto").parse().map_err(PyValueError::new_err)?;
    let a = x.as_array();
    let (rows, len) = (a.nrows(), a.ncols());
    if rows == 0 {
        return Err(PyValueError::new_err("the array holds no signal (0 rows)"));
    }
    let data: Vec<Vec<f64>> = a.rows().into_iter().map(|r| r.to_vec()).collect();
    let from_run = run_case.map(|c| load(Some(c), None, None)).transpose()?;
    let geometry = match (bearing, &from_run) {
        (Some(b), _) => Some(Geometry::from_config(&load(Some(b), None, None)?.bearing).map_err(case_error)?),
        (None, Some(c)) => Some(Geometry::from_config(&c.bearing).map_err(case_error)?),
        (None, None) => None,
    };
    let speeds = match (shaft_hz.filter(|s| !s.is_none()), &from_run) {
        (Some(s), _) => Some(shaft_speeds(s, rows)?),
        (None, Some(c)) => Some(vec![c.shaft_hz()]),
        (None, None) => None,
    };
    let faults: Vec<FaultFrequencies> = match (&geometry, &speeds) {
        (Some(g), Some(s)) => s.iter().map(|&hz| FaultFrequencies::from_geometry(g, hz)).collect(),
        (Some(_), None) => return Err(PyValueError::new_err("bearing needs shaft_hz: the fault frequencies scale with the shaft speed")),
        (None, Some(_)) => return Err(PyValueError::new_err("shaft_hz needs bearing: the fault frequencies come from the bearing's geometry")),
        (None, None) => Vec::new(),
    };
    // The run's dynamic BPFs belong to its own bearing and speed.
    let model = match (&from_run, run_summary, bearing.is_some() || shaft_hz.is_some_and(|s| !s.is_none())) {
        (Some(c), Some(s), false) => {
            let v: serde_json::Value = serde_json::from_str(s).map_err(|e| PyValueError::new_err(format!("run summary: {e}")))?;
            crate::sim::analysis::model_lines_from_json(c, &v)
        }
        _ => None,
    };
    let cfg = EnvelopeConfig { band, whiten, search_window: window, harmonics, ..Default::default() };
    let analyzer = Analyzer::new(len, fs, cfg).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let results = detached(py, None, |_| {
        use rayon::prelude::*;
        data.par_iter()
            .enumerate()
            .map(|(i, r)| analyzer.analyze_with_spectrum_model(r, faults.get(if faults.len() == 1 { 0 } else { i }), model.as_ref()))
            .collect::<Vec<_>>()
    })?;
    let out = PyList::empty(py);
    for (i, r) in results.into_iter().enumerate() {
        let (report, ses) = r.map_err(|e| PyValueError::new_err(if rows > 1 { format!("row {i}: {e}") } else { e.to_string() }))?;
        let d = to_py(py, &json(&report)?)?;
        let freq: Vec<f64> = ses.frequencies().collect();
        d.set_item("ses_frequency_hz", PyArray1::from_vec(py, freq))?;
        d.set_item("ses_amplitude", ses.amplitude.into_pyarray(py))?;
        out.append(d)?;
    }
    Ok(out)
}
