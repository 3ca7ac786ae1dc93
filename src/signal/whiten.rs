//! Cepstral pre-whitening (Randall & Sawalhi, 2011).
//!
//! Zeroing the real cepstrum everywhere but at quefrency 0 leaves a spectrum
//! of unit magnitude with the original phase, i.e. X/|X|. Discrete tones
//! (gear mesh, shaft harmonics) and the resonances' coloration are flattened
//! alike, so that impulsive content dominates the envelope without choosing
//! a band. Done on the one-sided spectrum the analyzer already has.
//!
//! It suits real fault signals, whose slip makes them cyclostationary with a
//! continuous spectrum. A strictly periodic train over a long record is a
//! comb of discrete lines itself, and whitening flattens those too: leave it
//! off for such (synthetic, or noise-free simulated) signals.

use rustfft::num_complex::Complex;

/// Whitens a one-sided spectrum in place: every bin to unit magnitude,
/// DC to zero (it carries no envelope information). Bins that are exactly
/// zero stay zero.
pub fn whiten(spectrum: &mut [Complex<f64>]) {
    if let Some(dc) = spectrum.first_mut() {
        *dc = Complex::new(0.0, 0.0);
    }
    for c in spectrum.iter_mut().skip(1) {
        let m = c.norm();
        if m > 0.0 {
            *c /= m;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_magnitude_keeps_phase() {
        let mut s = vec![Complex::new(3.0, 0.0), Complex::new(3.0, 4.0), Complex::new(0.0, 0.0), Complex::new(-2.0, 0.0)];
        whiten(&mut s);
        assert_eq!(s[0], Complex::new(0.0, 0.0));
        assert!((s[1] - Complex::new(0.6, 0.8)).norm() < 1e-15);
        assert_eq!(s[2], Complex::new(0.0, 0.0));
        assert!((s[3] - Complex::new(-1.0, 0.0)).norm() < 1e-15);
    }
}
