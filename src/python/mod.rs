//! The `ballpass._native` extension module of the Python package (feature
//! `python`). It binds the library's own entry points — case loading with
//! presets, files and `set` overrides, kinematics, the quasi-static
//! equilibrium, simulate, ensemble, envelope, study and dataset — so that
//! results and error messages are those of the command line. The
//! pure-Python layer (python/ballpass/) documents and shapes them.

mod analysis;
mod case;
mod files;
mod run;
mod values;

use std::sync::{Arc, Mutex};
use std::time::Duration;

use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(ballpass, CaseError, PyValueError, "A case, study or data-set input out of its range; the message names the key, as the command line's does.");
pyo3::create_exception!(ballpass, SimulationError, PyRuntimeError, "A run that could not finish: divergence, no quasi-static equilibrium, a device failure.");

/// Bad input (exit code 2 on the command line) → `CaseError`.
pub(crate) fn case_error(e: impl std::fmt::Display) -> PyErr {
    CaseError::new_err(e.to_string())
}

/// A failed run (exit code 1 on the command line) → `SimulationError`.
pub(crate) fn run_error(e: impl std::fmt::Display) -> PyErr {
    SimulationError::new_err(e.to_string())
}

/// The latest progress of a run, handed from its thread to the caller's.
#[derive(Default)]
pub(crate) struct Progress {
    latest: Mutex<Option<(f64, f64)>>,
}

impl Progress {
    pub fn set(&self, done: f64, total: f64) {
        *self.latest.lock().unwrap_or_else(|e| e.into_inner()) = Some((done, total));
    }
    fn take(&self) -> Option<(f64, f64)> {
        self.latest.lock().unwrap_or_else(|e| e.into_inner()).take()
    }
}

/// This process's thread pool for the library's parallel loops. A pool is
/// made per process id: a worker process forked from one that already ran
/// (a PyTorch data loader's) inherits the pool but not its threads.
fn pool() -> Arc<rayon::ThreadPool> {
    static POOL: Mutex<Option<(u32, Arc<rayon::ThreadPool>)>> = Mutex::new(None);
    let pid = std::process::id();
    let mut g = POOL.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((p, pool)) = g.as_ref() {
        if *p == pid {
            return pool.clone();
        }
    }
    let pool = Arc::new(rayon::ThreadPoolBuilder::new().build().expect("a thread pool"));
    if let Some(old) = g.take() {
        // Its threads died with the fork: dropping it would wait on them.
        std::mem::forget(old);
    }
    *g = Some((pid, pool.clone()));
    pool
}

/// Runs `f` on a thread of its own with the GIL released, while this
/// thread polls Python's signal handlers (and hands progress to `callback`)
/// every 50 ms. Ctrl-C — or an exception from the callback — stops the run
/// at its next poll (`crate::interrupt`) and is raised here.
pub(crate) fn detached<T: Send>(py: Python<'_>, callback: Option<&Bound<'_, PyAny>>, f: impl FnOnce(&Progress) -> T + Send) -> PyResult<T> {
    let progress = Progress::default();
    let cb: Option<Py<PyAny>> = callback.map(|c| c.clone().unbind());
    let out = py.detach(|| {
        std::thread::scope(|s| {
            let (tx, rx) = std::sync::mpsc::channel::<()>();
            let p = &progress;
            let worker = s.spawn(move || {
                let r = crate::interrupt::catching(|| pool().install(|| f(p)));
                let _ = tx.send(());
                r
            });
            loop {
                match rx.recv_timeout(Duration::from_millis(50)) {
                    Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {}
                    _ => break,
                }
                let polled = Python::attach(|py| -> PyResult<()> {
                    py.check_signals()?;
                    if let (Some(cb), Some((done, total))) = (&cb, progress.take()) {
                        cb.call1(py, (done, total))?;
                    }
                    Ok(())
                });
                if let Err(e) = polled {
                    crate::interrupt::request();
                    let _ = worker.join();
                    crate::interrupt::clear();
                    return Err(e);
                }
            }
            match worker.join() {
                Ok(Ok(v)) => Ok(v),
                Ok(Err(crate::interrupt::Interrupted)) => Err(PyKeyboardInterrupt::new_err("interrupted")),
                Err(panic) => std::panic::resume_unwind(panic),
            }
        })
    })?;
    if let (Some(cb), Some((done, total))) = (&cb, progress.take()) {
        cb.call1(py, (done, total))?;
    }
    Ok(out)
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("CaseError", py.get_type::<CaseError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(analysis::presets, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::kinematics, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::quasistatic, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::envelope, m)?)?;
    m.add_function(wrap_pyfunction!(case::load_case, m)?)?;
    m.add_function(wrap_pyfunction!(run::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(run::ensemble, m)?)?;
    m.add_function(wrap_pyfunction!(files::study, m)?)?;
    m.add_function(wrap_pyfunction!(files::dataset, m)?)?;
    m.add_function(wrap_pyfunction!(files::to_toml, m)?)?;
    Ok(())
}
