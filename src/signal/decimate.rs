//! Anti-aliased decimation of a signal sampled at every integration step.
//!
//! A linear-phase Kaiser-windowed sinc low-pass, evaluated only at the output
//! instants (polyphase in effect): passband to 0.4·f_out, stopband from
//! 0.5·f_out at −80 dB, so nothing folds into the band the envelope
//! analysis reads. Output sample n is centred exactly on input sample n·M.

use std::collections::VecDeque;

#[derive(Clone, Debug)]
pub struct Decimator {
    factor: usize,
    taps: Vec<f64>,
    history: VecDeque<f64>,
    /// Inputs seen so far.
    count: usize,
}

/// Zeroth-order modified Bessel function of the first kind (series).
fn bessel_i0(x: f64) -> f64 {
    let mut sum = 1.0;
    let mut term = 1.0;
    let q = 0.25 * x * x;
    for k in 1..200 {
        term *= q / (k * k) as f64;
        sum += term;
        if term < 1e-17 * sum {
            break;
        }
    }
    sum
}

/// Low-pass taps: cutoff `fc` as a fraction of the input rate, `len` odd.
pub fn kaiser_lowpass(fc: f64, len: usize, beta: f64) -> Vec<f64> {
    let mid = (len - 1) as f64 / 2.0;
    let i0b = bessel_i0(beta);
    let mut taps: Vec<f64> = (0..len)
        .map(|i| {
            let x = i as f64 - mid;
            let sinc = if x == 0.0 { 2.0 * fc } else { (2.0 * std::f64::consts::PI * fc * x).sin() / (std::f64::consts::PI * x) };
            let r = x / mid.max(1.0);
            sinc * bessel_i0(beta * (1.0 - r * r).max(0.0).sqrt()) / i0b
        })
        .collect();
    let dc: f64 = taps.iter().sum();
    taps.iter_mut().for_each(|t| *t /= dc);
    taps
}

impl Decimator {
    /// Decimation by `factor` (1 = pass-through).
    pub fn new(factor: usize) -> Self {
        let taps = if factor <= 1 {
            vec![1.0]
        } else {
            // Transition 0.4 → 0.5 of the output rate; Kaiser's length formula for 80 dB.
            let transition = 0.1 / factor as f64;
            let n = ((80.0 - 8.0) / (2.285 * 2.0 * std::f64::consts::PI * transition)).ceil() as usize;
            kaiser_lowpass(0.45 / factor as f64, n | 1, 0.1102 * (80.0 - 8.7))
        };
        Self { factor: factor.max(1), history: VecDeque::with_capacity(taps.len()), taps, count: 0 }
    }

    /// Input samples by which an output lags its centre: feed this many
    /// samples before the first output instant, and after the last.
    pub fn half_length(&self) -> usize {
        (self.taps.len() - 1) / 2
    }

    /// The filter's taps (odd length, unit DC gain).
    pub fn taps(&self) -> &[f64] {
        &self.taps
    }

    pub fn factor(&self) -> usize {
        self.factor
    }

    /// Feeds one input sample; returns an output when one is complete. The
    /// first output is centred on input number `half_length()`, the next
    /// `factor` inputs later, and so on.
    pub fn push(&mut self, x: f64) -> Option<f64> {
        if self.history.len() == self.taps.len() {
            self.history.pop_front();
        }
        self.history.push_back(x);
        self.count += 1;
        if self.count < self.taps.len() {
            return None;
        }
        if (self.count - self.taps.len()) % self.factor != 0 {
            return None;
        }
        Some(self.history.iter().zip(&self.taps).map(|(a, b)| a * b).sum())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn passes_the_band_and_stops_aliases() {
        let m = 20;
        let fs = 1.0e6;
        let gain = |f: f64| {
            let mut d = Decimator::new(m);
            let mut out = Vec::new();
            for i in 0..200_000 {
                if let Some(v) = d.push((2.0 * std::f64::consts::PI * f * i as f64 / fs).sin()) {
                    out.push(v);
                }
            }
            let tail = &out[out.len() / 2..];
            (2.0 * tail.iter().map(|v| v * v).sum::<f64>() / tail.len() as f64).sqrt()
        };
        let f_out = fs / m as f64;
        assert!((gain(0.2 * f_out) - 1.0).abs() < 1e-3);
        assert!((gain(0.38 * f_out) - 1.0).abs() < 2e-3);
        assert!(gain(0.55 * f_out) < 1e-3, "{}", gain(0.55 * f_out));
        assert!(gain(1.3 * f_out) < 1e-3);
    }

    #[test]
    fn output_is_centred_on_its_input() {
        let mut d = Decimator::new(10);
        let half = d.half_length();
        // A ramp comes out unchanged (linear phase, unit DC gain).
        let mut first = None;
        for i in 0..5000 {
            if let Some(v) = d.push(i as f64) {
                first.get_or_insert(v);
            }
        }
        assert!((first.unwrap() - half as f64).abs() < 1e-9);
    }
}
