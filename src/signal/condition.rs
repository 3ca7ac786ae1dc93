//! What is taken out of a record's spectrum before a band is chosen and
//! demodulated: with only kinematic knowledge, the shaft-synchronous lines
//! ([`super::synchronous`]) and the isolated tones ([`super::tones`]); and,
//! where asked for, the magnitudes (cepstral pre-whitening,
//! [`super::whiten`]). With the model's lines the record is trusted as it
//! is: a simulated record holds the model's lines only, a dense set of
//! combinations whose single lines are not interference.

use rustfft::num_complex::Complex;

use super::config::FaultFrequencies;
use super::search::{Search, SearchSource, Window};

/// Conditions the one-sided `spectrum` of an `n`-sample record with bins
/// `df` apart; returns the frequencies (Hz) of the tones removed.
pub(crate) fn condition(spectrum: &mut [Complex<f64>], n: usize, df: f64, target: Option<(&FaultFrequencies, &Search)>, whiten: bool, scratch: &mut Vec<f64>) -> Vec<f64> {
    let mut tones = Vec::new();
    if let Some((f, s)) = target {
        if s.source == SearchSource::Kinematic {
            super::synchronous::remove_shaft_synchronous(spectrum, n, df, f.shaft_hz);
            // A train's raw lines have neighbours at its rates and modulations.
            let w = |w: &Window, k: f64| (k * w.lo_hz, k * w.hi_hz);
            let spacings = [w(&s.bpfo, 1.0), w(&s.bpfi, 1.0), w(&s.bsf, 1.0), w(&s.bsf, 2.0), w(&s.ftf, 1.0), w(&s.shaft, 1.0)];
            tones = super::tones::remove_isolated_tones(spectrum, n, df, &spacings, scratch);
        }
    }
    if whiten {
        super::whiten::whiten(spectrum);
    }
    tones
}
