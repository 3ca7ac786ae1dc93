//! Removal of the shaft-synchronous part of a spectrum: every line at an
//! integer multiple of the shaft speed, which is what a time-synchronous
//! average of the record would keep. Unbalance, misalignment and looseness
//! put the shaft's harmonics there, and a gear on the bearing's shaft puts
//! its whole mesh family there (mesh z × shaft, sidebands (z ± m) × shaft).
//! In a demodulation band they beat with each other and with the fault's
//! own lines, and their products fill the envelope spectrum with lines
//! that no bearing makes. A bearing's lines are not shaft-synchronous
//! (BPFO, BPFI and BSF are not integer multiples of the shaft speed), so
//! subtracting the synchronous part costs the fault only the few of its
//! lines that happen to fall within a bin of a shaft harmonic.
//!
//! Each line is a real sinusoid at exactly m × shaft, fitted to the three
//! bins nearest it and subtracted over ±[`REACH`] bins
//! ([`super::subtract`]; its leakage beyond is 30 dB down and falling).

use rustfft::num_complex::Complex;

use super::subtract;

/// Bins on each side of a line from which its kernel is subtracted.
pub const REACH: usize = 16;

/// Subtracts the lines at every multiple of `shaft_hz` from the one-sided
/// spectrum of an `n`-sample real signal with bins `df` apart.
pub fn remove_shaft_synchronous(spectrum: &mut [Complex<f64>], n: usize, df: f64, shaft_hz: f64) {
    let bins = spectrum.len();
    if !(shaft_hz > 2.0 * df) {
        return;
    }
    let mut m = 1.0;
    while m * shaft_hz / df < (bins - 2) as f64 {
        if let Some(line) = subtract::fit(spectrum, n, m * shaft_hz / df) {
            subtract::subtract(spectrum, n, &line, REACH);
        }
        m += 1.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use realfft::RealFftPlanner;

    #[test]
    fn shaft_harmonics_go_and_other_lines_stay() {
        let (n, fs) = (8192usize, 8192.0);
        let shaft = 29.37;
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 / fs;
                let tau = std::f64::consts::TAU;
                5.0 * (tau * shaft * t).sin() + 3.0 * (tau * 7.0 * shaft * t + 1.0).cos() + 0.1 * (tau * 107.3 * t).sin()
            })
            .collect();
        let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
        let mut input = x.clone();
        let mut spec = fft.make_output_vec();
        fft.process(&mut input, &mut spec).unwrap();
        let bin = |s: &[Complex<f64>], f: f64| s[(f / (fs / n as f64)).round() as usize].norm() * 2.0 / n as f64;
        let before = bin(&spec, 107.3);
        remove_shaft_synchronous(&mut spec, n, fs / n as f64, shaft);
        let at = |f: f64| bin(&spec, f);
        // Shaft lines of 5 and 3 go to under 0.1 % of their amplitude …
        assert!(at(shaft) < 0.005 && at(7.0 * shaft) < 0.005, "{} {}", at(shaft), at(7.0 * shaft));
        // … and the line between them stays as it was (its bin also holds
        // the far leakage of the 5-amplitude line, which is left alone).
        assert!((at(107.3) - before).abs() < 0.05 * before, "{} vs {before}", at(107.3));
    }
}
