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
    let lo = k0.saturating_sub(reach).max(1);
    let (mut plus, mut minus) = (Kernels::new(line.p, lo, n as f64), Kernels::new(-line.p, lo, n as f64));
    let i = Complex::new(0.0, 1.0);
    for k in lo..=hi {
        let (kp, km) = (plus.next(), minus.next());
        let (u, v) = (kp + km, i * (kp - km));
        spectrum[k] -= u * line.x + v * line.y;
    }
}

/// [`kernel`] at x = q − k for k = k₀, k₀ + 1, … without a sine per bin:
/// with θ = π x / n, sin(π x) e^(iπx(n−1)/n) = sin(π q) e^(iπq) e^(−iθ)
/// (the signs (−1)^k of both factors cancel), so the kernel is
/// sin(π q) e^(iπq) e^(−iθ) / (n sin θ), and e^(iθ) turns by e^(−iπ/n) a bin.
struct Kernels {
    q: f64,
    /// The bin the next call is for.
    k: usize,
    numerator: Complex<f64>,
    turn: Complex<f64>,
    rotor: Complex<f64>,
    n: f64,
}

impl Kernels {
    fn new(q: f64, k0: usize, n: f64) -> Self {
        let pi = std::f64::consts::PI;
        let numerator = Complex::from_polar((pi * q).sin(), pi * q);
        Kernels { q, k: k0, numerator, turn: Complex::from_polar(1.0, -pi / n), rotor: Complex::from_polar(1.0, pi * (q - k0 as f64) / n), n }
    }

    /// The kernel at the next bin.
    fn next(&mut self) -> Complex<f64> {
        let w = self.rotor;
        self.rotor *= self.turn;
        let x = self.q - self.k as f64;
        self.k += 1;
        if x.abs() < 1e-12 {
            return Complex::new(1.0, 0.0);
        }
        self.numerator * w.conj() / (self.n * w.im)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_kernels_recurrence_equals_the_kernel() {
        for (q, n) in [(37.3f64, 4096.0), (-37.3, 4096.0), (1000.0, 8192.0), (0.45, 1024.0), (-2000.71, 65536.0)] {
            let k0 = q.abs().round() as usize;
            let k0 = k0.saturating_sub(256).max(1);
            let mut r = Kernels::new(q, k0, n);
            for k in k0..k0 + 513 {
                let x = q - k as f64;
                let (want, got) = (kernel(x, n), r.next());
                // The kernel is at most 1; its far bins are ~1/(π·distance).
                assert!((got - want).norm() <= 1e-12, "q {q} k {k}: {got} vs {want}");
            }
        }
    }
}
