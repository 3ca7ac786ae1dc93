//! Subtraction of one stationary line from the spectrum of a real record.
//!
//! The line is modelled as a real sinusoid at a known (fractional) bin
//! position p: a e^(iωt) + ā e^(−iωt). Its two images leak into the
//! positive bins with the rectangular window's kernel, so both kernels are
//! fitted by least squares to the three bins nearest p and subtracted over
//! a reach of bins either side. Used for the shaft-synchronous lines
//! ([`super::synchronous`]) and for isolated tones ([`super::tones`]).

use rustfft::num_complex::Complex;

/// The DFT of e^(i2πpn/N), n < N, at bin k, for p − k = x (the rectangular
/// window's kernel).
fn kernel(x: f64, n: f64) -> Complex<f64> {
    if x.abs() < 1e-12 {
        return Complex::new(1.0, 0.0);
    }
    let pi = std::f64::consts::PI;
    let mag = (pi * x).sin() / (n * (pi * x / n).sin());
    Complex::from_polar(mag, pi * x * (n - 1.0) / n)
}

/// A line fitted at bin position `p`: its amplitude's real and imaginary
/// parts, and the power left in the three bins fitted.
pub(crate) struct Fit {
    pub p: f64,
    x: f64,
    y: f64,
    pub residual: f64,
}

/// The two real basis spectra at bin k: the negative-frequency image leaks
/// into the positive bins too (−45 dB at 30 bins, more than the fit's
/// tolerance for a strong line), so s_k = x (K₊ + K₋) + y i (K₊ − K₋), a = x + iy.
fn basis(p: f64, k: usize, n: f64) -> (Complex<f64>, Complex<f64>) {
    let (kp, km) = (kernel(p - k as f64, n), kernel(-p - k as f64, n));
    (kp + km, Complex::new(0.0, 1.0) * (kp - km))
}

/// Least-squares fit of the line at `p` (bins) of the one-sided spectrum
/// of an `n`-sample record to the three bins nearest it; `None` too near
/// the edges.
pub(crate) fn fit(spectrum: &[Complex<f64>], n: usize, p: f64) -> Option<Fit> {
    let k0 = p.round() as usize;
    if k0 < 2 || k0 + 2 > spectrum.len() {
        return None;
    }
    let nf = n as f64;
    let (mut g, mut r) = ([[0.0f64; 2]; 2], [0.0f64; 2]);
    for k in k0 - 1..=k0 + 1 {
        let (u, v) = basis(p, k, nf);
        g[0][0] += u.norm_sqr();
        g[0][1] += (u * v.conj()).re;
        g[1][1] += v.norm_sqr();
        r[0] += (spectrum[k] * u.conj()).re;
        r[1] += (spectrum[k] * v.conj()).re;
    }
    let det = g[0][0] * g[1][1] - g[0][1] * g[0][1];
    if det.abs() <= 1e-300 {
        return None;
    }
    let x = (r[0] * g[1][1] - r[1] * g[0][1]) / det;
    let y = (g[0][0] * r[1] - g[0][1] * r[0]) / det;
    let residual = (k0 - 1..=k0 + 1)
        .map(|k| {
            let (u, v) = basis(p, k, nf);
            (spectrum[k] - u * x - v * y).norm_sqr()
        })
        .sum();
    Some(Fit { p, x, y, residual })
}

/// Subtracts a fitted line from `spectrum` over ±`reach` bins of it.
pub(crate) fn subtract(spectrum: &mut [Complex<f64>], n: usize, line: &Fit, reach: usize) {
    let k0 = line.p.round() as usize;
    let hi = (k0 + reach).min(spectrum.len() - 1);
    for k in k0.saturating_sub(reach).max(1)..=hi {
        let (u, v) = basis(line.p, k, n as f64);
        spectrum[k] -= u * line.x + v * line.y;
    }
}
