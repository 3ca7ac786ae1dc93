//! Stopping a long run from outside it (Ctrl-C in an embedding program).
//!
//! A run polls [`check`] where it reports progress (every 4096 steps of the
//! f64 reference, every dispatched segment of the kernels). Once
//! [`request`] has been called, the next poll unwinds the run with an
//! [`Interrupted`] payload: nothing half-done is returned or written as a
//! result (a study or data set keeps its chunks already committed, as after
//! a kill). [`catching`] turns that unwind back into an error. The flag is
//! process-wide — an interrupt stops every run in flight — and nothing in
//! the command line sets it, so its runs never unwind this way.

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// The payload of a run stopped by [`request`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Interrupted;

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("interrupted")
    }
}

impl std::error::Error for Interrupted {}

/// Asks every run in flight to stop at its next poll.
pub fn request() {
    REQUESTED.store(true, Ordering::SeqCst);
}

/// Lets runs go on (after the interrupted ones have stopped).
pub fn clear() {
    REQUESTED.store(false, Ordering::SeqCst);
}

pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}

/// A run's poll: unwinds with [`Interrupted`] once a stop was requested.
/// `resume_unwind` skips the panic hook, so nothing is printed.
pub fn check() {
    if requested() {
        std::panic::resume_unwind(Box::new(Interrupted));
    }
}

/// Runs `f`, returning `Err(Interrupted)` if it was stopped by [`request`];
/// any other panic goes on unwinding.
pub fn catching<T>(f: impl FnOnce() -> T) -> Result<T, Interrupted> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(v) => Ok(v),
        Err(payload) if payload.is::<Interrupted>() => Err(Interrupted),
        Err(payload) => std::panic::resume_unwind(payload),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // The flag itself is left alone here: it is process-wide, and other
    // tests of the library run simulations in parallel threads. The Python
    // package's tests interrupt a real run.
    #[test]
    fn catching_turns_the_interrupt_unwind_into_an_error_and_lets_other_panics_pass() {
        assert_eq!(catching(|| 7), Ok(7));
        assert_eq!(catching(|| -> i32 { std::panic::resume_unwind(Box::new(Interrupted)) }), Err(Interrupted));
        let other = std::panic::catch_unwind(|| catching(|| -> i32 { std::panic::resume_unwind(Box::new("boom")) }));
        assert!(other.is_err(), "a panic that is not an interrupt must not be swallowed");
    }
}
