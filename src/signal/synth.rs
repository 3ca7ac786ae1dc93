//! Synthetic bearing-fault vibration signals whose truth is known.
//!
//! The classic test signal of Randall & Antoni's tutorial (MSSP 2011): a
//! train of impulses, each ringing a structural resonance, with
//! - outer-race faults: impulses at BPFO, constant amplitude;
//! - inner-race faults: impulses at BPFI, amplitude modulated at the shaft
//!   frequency (the defect turns through the load zone);
//! - ball faults: impulses at 2×BSF (the defect hits both races, alternately,
//!   so odd BSF harmonics appear through the unequal amplitudes), modulated at
//!   the cage frequency FTF;
//! - optional random jitter of the spacing (slip), which makes the impulse
//!   phase a random walk, white noise at a given SNR and a strong gear-mesh
//!   sinusoid as interference.
//!
//! Everything is deterministic from `seed` (ChaCha8). Impulses start at exact,
//! off-grid times: a strictly periodic train has exactly the requested rate.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal, StandardNormal};

/// Which fault the impulses come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FaultClass {
    Outer,
    Inner,
    Ball,
    /// No impulses: noise (and gear) only.
    None,
}

/// A gear-mesh-like interference: a tone and its second harmonic.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gear {
    pub mesh_hz: f64,
    /// Power of the gear component over that of the fault component, dB.
    pub power_db: f64,
}

/// Recipe of one synthetic signal. Build with [`SynthConfig::outer`],
/// [`SynthConfig::inner`], [`SynthConfig::ball`] or [`SynthConfig::noise`],
/// then adjust with the builder methods.
#[derive(Clone, Debug, PartialEq)]
pub struct SynthConfig {
    pub fs: f64,
    pub len: usize,
    pub class: FaultClass,
    /// Impulse rate: BPFO, BPFI, or 2×BSF for a ball fault.
    pub rate_hz: f64,
    /// Standard deviation of each spacing relative to the mean period
    /// (0.01–0.02 is typical slip); the spacings are independent, so the
    /// impulse phase performs a random walk.
    pub jitter: f64,
    pub resonance_hz: f64,
    pub damping_ratio: f64,
    /// Amplitude modulation frequency: shaft (inner) or FTF (ball).
    pub modulation_hz: f64,
    /// Modulation depth m in a = 1 + m·cos(2π f t), 0 ≤ m ≤ 1.
    pub modulation_depth: f64,
    /// Ball faults: amplitude of the inner-race contact relative to the outer.
    pub ball_alternation: f64,
    /// Fault power over noise power, dB; `None`: no noise.
    pub snr_db: Option<f64>,
    /// Noise RMS for [`FaultClass::None`] (there is no fault power to refer to).
    pub noise_rms: f64,
    pub gear: Option<Gear>,
    pub seed: u64,
}

/// A generated signal and its truth.
#[derive(Clone, Debug)]
pub struct Synth {
    pub signal: Vec<f64>,
    /// Start times of the impulses, s.
    pub impulse_times: Vec<f64>,
    /// The requested impulse rate.
    pub rate_hz: f64,
    /// (impulses − 1) / (last − first impulse time): what slip really produced.
    pub realised_rate_hz: f64,
    /// RMS of the fault component alone.
    pub fault_rms: f64,
    pub noise_rms: f64,
}

impl SynthConfig {
    fn base(fs: f64, duration_s: f64, class: FaultClass, rate_hz: f64) -> Self {
        Self {
            fs,
            len: (duration_s * fs).round() as usize,
            class,
            rate_hz,
            jitter: 0.0,
            resonance_hz: 0.15 * fs,
            damping_ratio: 0.1,
            modulation_hz: 0.0,
            modulation_depth: 0.0,
            ball_alternation: 0.6,
            snr_db: None,
            noise_rms: 1.0,
            gear: None,
            seed: 0,
        }
    }
    /// Outer-race fault: impulses at `bpfo_hz`.
    pub fn outer(fs: f64, duration_s: f64, bpfo_hz: f64) -> Self {
        Self::base(fs, duration_s, FaultClass::Outer, bpfo_hz)
    }
    /// Inner-race fault: impulses at `bpfi_hz`, modulated (depth 0.8) at `shaft_hz`.
    pub fn inner(fs: f64, duration_s: f64, bpfi_hz: f64, shaft_hz: f64) -> Self {
        Self { modulation_hz: shaft_hz, modulation_depth: 0.8, ..Self::base(fs, duration_s, FaultClass::Inner, bpfi_hz) }
    }
    /// Ball fault: impulses at 2×`bsf_hz`, alternating amplitudes, modulated (depth 0.8) at `ftf_hz`.
    pub fn ball(fs: f64, duration_s: f64, bsf_hz: f64, ftf_hz: f64) -> Self {
        Self { modulation_hz: ftf_hz, modulation_depth: 0.8, ..Self::base(fs, duration_s, FaultClass::Ball, 2.0 * bsf_hz) }
    }
    /// Noise only, of RMS 1 (add a gear with [`SynthConfig::gear`]; its power is then relative to the noise).
    pub fn noise(fs: f64, duration_s: f64) -> Self {
        Self::base(fs, duration_s, FaultClass::None, 0.0)
    }
    pub fn jitter(mut self, relative_std: f64) -> Self {
        self.jitter = relative_std;
        self
    }
    pub fn resonance(mut self, hz: f64, damping_ratio: f64) -> Self {
        self.resonance_hz = hz;
        self.damping_ratio = damping_ratio;
        self
    }
    pub fn modulation(mut self, hz: f64, depth: f64) -> Self {
        self.modulation_hz = hz;
        self.modulation_depth = depth;
        self
    }
    pub fn snr_db(mut self, db: f64) -> Self {
        self.snr_db = Some(db);
        self
    }
    pub fn gear(mut self, mesh_hz: f64, power_db: f64) -> Self {
        self.gear = Some(Gear { mesh_hz, power_db });
        self
    }
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
    pub fn len(mut self, len: usize) -> Self {
        self.len = len;
        self
    }

    /// Generates the signal.
    pub fn generate(&self) -> Synth {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let n = self.len;
        let fs = self.fs;
        let duration = n as f64 / fs;
        let mut x = vec![0.0; n];
        let mut times = Vec::new();

        if self.class != FaultClass::None && self.rate_hz > 0.0 {
            let period = 1.0 / self.rate_hz;
            let jitter = Normal::new(0.0, self.jitter.max(0.0)).expect("finite jitter");
            let mut t = rng.random::<f64>() * period;
            while t < duration {
                times.push(t);
                // Clamped so that a spacing can never turn negative.
                let step = 1.0 + jitter.sample(&mut rng).clamp(-0.5, 0.5);
                t += period * step;
            }
            let phase_mod = rng.random::<f64>() * std::f64::consts::TAU;
            let wn = std::f64::consts::TAU * self.resonance_hz;
            let zeta = self.damping_ratio.clamp(1e-4, 0.99);
            let wd = wn * (1.0 - zeta * zeta).sqrt();
            let sigma = zeta * wn;
            // Ring until the envelope falls below 1e-5.
            let ring = ((1e5f64).ln() / sigma * fs).ceil() as usize;
            let (step_re, step_im) = {
                let mag = (-sigma / fs).exp();
                (mag * (wd / fs).cos(), mag * (wd / fs).sin())
            };
            for (k, &tk) in times.iter().enumerate() {
                let mut a = 1.0 + self.modulation_depth * (std::f64::consts::TAU * self.modulation_hz * tk + phase_mod).cos();
                if self.class == FaultClass::Ball && k % 2 == 1 {
                    a *= self.ball_alternation;
                }
                let i0 = (tk * fs).ceil() as usize;
                let tau0 = i0 as f64 / fs - tk;
                // exp((−σ + iω_d)τ) by recurrence from the exact first sample.
                let mag0 = (-sigma * tau0).exp();
                let (mut zr, mut zi) = (mag0 * (wd * tau0).cos(), mag0 * (wd * tau0).sin());
                for v in x.iter_mut().skip(i0).take(ring) {
                    *v += a * zi;
                    let nr = zr * step_re - zi * step_im;
                    zi = zr * step_im + zi * step_re;
                    zr = nr;
                }
            }
        }
        let fault_power = x.iter().map(|v| v * v).sum::<f64>() / n.max(1) as f64;
        let fault_rms = fault_power.sqrt();
        let reference_power = if self.class == FaultClass::None { self.noise_rms * self.noise_rms } else { fault_power };

        if let Some(g) = self.gear {
            // Mesh tone plus half-amplitude second harmonic, total power as asked.
            let p = reference_power * 10f64.powf(g.power_db / 10.0);
            let a1 = (2.0 * p / 1.25).sqrt();
            let (p1, p2) = (rng.random::<f64>() * std::f64::consts::TAU, rng.random::<f64>() * std::f64::consts::TAU);
            for (i, v) in x.iter_mut().enumerate() {
                let t = i as f64 / fs;
                let w = std::f64::consts::TAU * g.mesh_hz * t;
                *v += a1 * (w + p1).sin() + 0.5 * a1 * (2.0 * w + p2).sin();
            }
        }
        let noise_rms = match (self.class, self.snr_db) {
            (FaultClass::None, _) => self.noise_rms,
            (_, Some(db)) => fault_rms / 10f64.powf(db / 20.0),
            (_, None) => 0.0,
        };
        if noise_rms > 0.0 {
            for v in x.iter_mut() {
                let z: f64 = StandardNormal.sample(&mut rng);
                *v += noise_rms * z;
            }
        }
        let realised_rate_hz = if times.len() >= 2 {
            (times.len() - 1) as f64 / (times[times.len() - 1] - times[0])
        } else {
            self.rate_hz
        };
        Synth { signal: x, impulse_times: times, rate_hz: self.rate_hz, realised_rate_hz, fault_rms, noise_rms }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn periodic_train_has_the_exact_rate_and_snr() {
        let s = SynthConfig::outer(25_600.0, 2.0, 107.3).snr_db(-10.0).seed(3).generate();
        assert_eq!(s.signal.len(), 51_200);
        assert!((s.realised_rate_hz - 107.3).abs() < 1e-9);
        let total: f64 = s.signal.iter().map(|v| v * v).sum::<f64>() / s.signal.len() as f64;
        let expected = s.fault_rms.powi(2) * (1.0 + 10.0);
        assert!((total / expected - 1.0).abs() < 0.05, "{total} vs {expected}");
    }

    #[test]
    fn jitter_changes_the_realised_rate_and_is_deterministic() {
        let c = SynthConfig::outer(25_600.0, 2.0, 500.0).jitter(0.02).seed(7);
        let a = c.generate();
        let b = c.generate();
        assert_eq!(a.signal, b.signal);
        assert!((a.realised_rate_hz - 500.0).abs() > 1e-6);
        assert!((a.realised_rate_hz / 500.0 - 1.0).abs() < 0.01);
        let other = c.clone().seed(8).generate();
        assert_ne!(a.signal, other.signal);
    }
}
