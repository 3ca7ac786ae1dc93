//! An independent generator of bearing vibration records with known truth,
//! for benchmarking the envelope analysis. It shares no code with
//! `ballpass::signal` (nor its synthetic generator): its own kinematics, its
//! own impulse timing and its own structural response.
//!
//! A record is what an accelerometer on a bearing housing sees:
//! - impacts of each localized defect, each ringing one or two structural
//!   modes (exponentially decaying sinusoids, started at exact off-grid
//!   times) with a scatter of impact strengths;
//! - the impact rate: the kinematic fault frequency shifted by slip, with
//!   independent spacing jitter and/or a slowly wandering rate (speed
//!   fluctuation), or strictly periodic;
//! - inner-race defects turn with the shaft through the load zone (Stribeck's
//!   load distribution, parameter ε) and past the sensor: their impacts are
//!   modulated at the shaft frequency; a ball defect strikes the outer and the
//!   inner race alternately (2 × BSF, the inner strike weaker), and goes
//!   through the load zone once per cage revolution (FTF modulation);
//! - interference: shaft harmonics, tones, gear-mesh families (harmonics
//!   with shaft sidebands), random shocks;
//! - white and coloured (one-pole low-passed) Gaussian noise at a given SNR
//!   (fault power over noise power, whole band).
//!
//! Everything is deterministic from the seed.

#![allow(dead_code)]

pub mod bench;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;
use rand_distr::{Distribution, Normal, Poisson, StandardNormal};

use std::f64::consts::{PI, TAU};

/// Geometry of a ball bearing (outer race fixed, inner race on the shaft).
#[derive(Clone, Copy, Debug)]
pub struct Bearing {
    pub name: &'static str,
    pub balls: u32,
    pub ball_mm: f64,
    pub pitch_mm: f64,
    pub contact_deg: f64,
}

/// Kinematic frequencies, Hz. `bsf` is the ball spin frequency (a ball
/// defect strikes at 2 × BSF).
#[derive(Clone, Copy, Debug)]
pub struct Kinematics {
    pub shaft: f64,
    pub bpfo: f64,
    pub bpfi: f64,
    pub bsf: f64,
    pub ftf: f64,
}

impl Bearing {
    pub fn kinematics(&self, shaft_hz: f64) -> Kinematics {
        let r = self.ball_mm / self.pitch_mm * self.contact_deg.to_radians().cos();
        let z = self.balls as f64;
        Kinematics {
            shaft: shaft_hz,
            ftf: shaft_hz / 2.0 * (1.0 - r),
            bpfo: z * shaft_hz / 2.0 * (1.0 - r),
            bpfi: z * shaft_hz / 2.0 * (1.0 + r),
            bsf: self.pitch_mm / (2.0 * self.ball_mm) * shaft_hz * (1.0 - r * r),
        }
    }
}

/// Bearings of the benchmark: deep-groove and angular-contact, 8 to 27 balls.
pub const BEARINGS: [Bearing; 6] = [
    Bearing { name: "6205", balls: 9, ball_mm: 7.94, pitch_mm: 39.04, contact_deg: 0.0 },
    Bearing { name: "7014-like", balls: 14, ball_mm: 12.7, pitch_mm: 70.0, contact_deg: 30.0 },
    Bearing { name: "ER-12K", balls: 8, ball_mm: 7.94, pitch_mm: 33.5, contact_deg: 0.0 },
    Bearing { name: "7018-like", balls: 27, ball_mm: 11.11, pitch_mm: 115.0, contact_deg: 15.0 },
    Bearing { name: "6308", balls: 8, ball_mm: 15.08, pitch_mm: 65.0, contact_deg: 0.0 },
    Bearing { name: "7206-like", balls: 13, ball_mm: 9.53, pitch_mm: 46.0, contact_deg: 40.0 },
];

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Defect {
    Outer,
    Inner,
    Ball,
}

/// How the impacts are timed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    /// Standard deviation of each spacing, relative to the mean (independent).
    pub iid: f64,
    /// RMS of the slow relative rate fluctuation (speed wander).
    pub wander: f64,
}

/// A gear mesh: harmonics of `mesh_hz` with sidebands at ± `gear_hz`.
#[derive(Clone, Copy, Debug)]
pub struct Gear {
    pub mesh_hz: f64,
    pub gear_hz: f64,
    /// Power of the whole family over the fault power, dB.
    pub power_db: f64,
}

#[derive(Clone, Debug)]
pub struct Spec {
    pub fs: f64,
    pub len: usize,
    pub bearing: Bearing,
    pub shaft_hz: f64,
    /// Defects and their rate deviations from the kinematic value (slip).
    pub defects: Vec<(Defect, f64)>,
    pub timing: Timing,
    pub resonance_hz: f64,
    pub q: f64,
    /// A second mode: (frequency, Q, amplitude relative to the first).
    pub second_mode: Option<(f64, f64, f64)>,
    /// Impact strength scatter (lognormal σ).
    pub strength_scatter: f64,
    /// Stribeck load-zone parameter ε (0.5: half the circumference loaded).
    pub load_zone: f64,
    /// Fault power over noise power, dB.
    pub snr_db: f64,
    /// Share of the noise power that is coloured (low-passed).
    pub coloured_share: f64,
    /// Pole of the one-pole low-pass that colours the noise.
    pub colour_pole: f64,
    /// Interfering tones: (Hz, amplitude over the fault RMS).
    pub tones: Vec<(f64, f64)>,
    pub gear: Option<Gear>,
    /// Shaft harmonics 1–4: amplitude of the first over the fault RMS.
    pub shaft_harmonics: f64,
    /// Mean number of random shocks in the record.
    pub shocks: f64,
    /// Shock amplitude over the mean fault impact amplitude.
    pub shock_strength: f64,
    pub seed: u64,
}

/// The truth of one defect in a record.
#[derive(Clone, Debug)]
pub struct Truth {
    pub defect: Defect,
    /// The nominal impact rate (BPFO, BPFI or 2 × BSF, slip included).
    pub rate_hz: f64,
    /// (impacts − 1) / (last − first impact time).
    pub realised_hz: f64,
    pub impacts: usize,
    /// This defect's own SNR: its train's mean power over the noise's (dB).
    pub snr_db: f64,
}

#[derive(Clone, Debug)]
pub struct Record {
    pub signal: Vec<f64>,
    pub truth: Vec<Truth>,
    pub kinematics: Kinematics,
}

/// A decaying mode rung by impacts at exact times.
struct Mode {
    omega: f64,
    sigma: f64,
    ring: usize,
}

impl Mode {
    fn new(f: f64, q: f64, fs: f64) -> Self {
        let zeta = 1.0 / (2.0 * q);
        let wn = TAU * f;
        let sigma = zeta * wn;
        Mode { omega: wn * (1.0 - zeta * zeta).sqrt(), sigma, ring: ((12.0 / sigma) * fs).ceil() as usize }
    }
    /// Adds a·e^(−στ)·sin(ωτ), τ = t − t0 ≥ 0, to x.
    fn add(&self, x: &mut [f64], fs: f64, t0: f64, a: f64) {
        let i0 = (t0 * fs).ceil().max(0.0) as usize;
        if i0 >= x.len() {
            return;
        }
        let dt = 1.0 / fs;
        let tau0 = i0 as f64 * dt - t0;
        // A rotating phasor: p_n = a·e^((−σ + iω)(τ0 + n dt)).
        let step = (-self.sigma * dt, self.omega * dt);
        let (sr, si) = (step.0.exp() * step.1.cos(), step.0.exp() * step.1.sin());
        let m0 = a * (-self.sigma * tau0).exp();
        let (mut pr, mut pi) = (m0 * (self.omega * tau0).cos(), m0 * (self.omega * tau0).sin());
        let end = (i0 + self.ring).min(x.len());
        for v in &mut x[i0..end] {
            *v += pi;
            let r = pr * sr - pi * si;
            pi = pr * si + pi * sr;
            pr = r;
        }
    }
    /// Mean power of unit impacts at `rate` per second.
    fn power_per_rate(&self) -> f64 {
        // ∫ e^(−2στ) sin²(ωτ) dτ ≈ 1/(4σ) for a lightly damped mode.
        1.0 / (4.0 * self.sigma) * (1.0 - self.sigma * self.sigma / (self.sigma * self.sigma + self.omega * self.omega))
    }
}

/// Stribeck's load-zone factor at angle θ from the load's line.
fn load_zone(theta: f64, eps: f64) -> f64 {
    let v = 1.0 - (1.0 - theta.cos()) / (2.0 * eps);
    if v > 0.0 {
        v.powf(1.5)
    } else {
        0.0
    }
}

/// A slowly wandering relative rate: a sum of a few random sinusoids below
/// 2 Hz (and above the record's lowest frequency), unit RMS.
struct Wander {
    parts: Vec<(f64, f64, f64)>,
}

impl Wander {
    fn new(rng: &mut ChaCha12Rng, duration: f64) -> Self {
        let n = 3;
        let parts = (0..n)
            .map(|_| {
                let f = rng.random_range(0.5 / duration..2.0f64.max(1.0 / duration));
                (f, rng.random_range(0.5..1.0), rng.random_range(0.0..TAU))
            })
            .collect::<Vec<_>>();
        let rms = (parts.iter().map(|p| p.1 * p.1 / 2.0).sum::<f64>()).sqrt();
        Wander { parts: parts.into_iter().map(|(f, a, p)| (f, a / rms, p)).collect() }
    }
    fn at(&self, t: f64) -> f64 {
        self.parts.iter().map(|&(f, a, p)| a * (TAU * f * t + p).sin()).sum()
    }
}

/// Impact times of a train at mean `rate`: phase integrated from the
/// wandering rate, each spacing jittered independently.
fn impact_times(rng: &mut ChaCha12Rng, rate: f64, timing: Timing, duration: f64) -> Vec<f64> {
    let wander = Wander::new(rng, duration);
    let jitter = Normal::new(0.0, timing.iid).unwrap();
    let mut t = rng.random::<f64>() / rate;
    let mut times = Vec::new();
    while t < duration {
        times.push(t);
        // Midpoint rule over one spacing (the wander is slow).
        let r0 = rate * (1.0 + timing.wander * wander.at(t));
        let r1 = rate * (1.0 + timing.wander * wander.at(t + 0.5 / r0));
        let e: f64 = if timing.iid > 0.0 { jitter.sample(rng) } else { 0.0 };
        t += (1.0 + e.clamp(-0.3, 0.3)) / r1;
    }
    times
}

impl Spec {
    pub fn duration(&self) -> f64 {
        self.len as f64 / self.fs
    }

    pub fn generate(&self) -> Record {
        let mut rng = ChaCha12Rng::seed_from_u64(self.seed ^ 0x5eed_fa17);
        let fs = self.fs;
        let n = self.len;
        let duration = self.duration();
        let k = self.bearing.kinematics(self.shaft_hz);
        let mode = Mode::new(self.resonance_hz, self.q, fs);
        let second = self.second_mode.map(|(f, q, a)| (Mode::new(f, q, fs), a));
        let strength = Normal::new(0.0, self.strength_scatter).unwrap();
        let sensor_angle: f64 = rng.random_range(-PI..PI);

        let mut fault = vec![0.0; n];
        let mut truth = Vec::new();
        let mut own_power = Vec::new();
        let mut mean_amp = 0.0;
        let mut amp_count = 0usize;
        for &(d, slip) in &self.defects {
            let base = match d {
                Defect::Outer => k.bpfo,
                Defect::Inner => k.bpfi,
                Defect::Ball => 2.0 * k.bsf,
            };
            let rate = base * (1.0 + slip);
            let times = impact_times(&mut rng, rate, self.timing, duration);
            let before = fault.clone();
            let phase0: f64 = rng.random_range(-PI..PI);
            let outer_at: f64 = rng.random_range(-0.5..0.5); // outer defect within the load zone
            let inner_strike = rng.random_range(0.3..0.8);
            let skip = if d == Defect::Ball { rng.random_range(0.0..0.15) } else { 0.0 };
            let defect_strength = rng.random_range(0.6..1.0);
            for (i, &t) in times.iter().enumerate() {
                let mut a = defect_strength * (strength.sample(&mut rng)).exp();
                match d {
                    Defect::Outer => a *= load_zone(outer_at, self.load_zone).max(0.05),
                    Defect::Inner => {
                        // The defect turns with the shaft: load zone and path to the sensor.
                        let theta = TAU * k.shaft * t + phase0;
                        a *= (0.1 + load_zone(theta, self.load_zone)) * (0.75 + 0.25 * (theta - sensor_angle).cos());
                    }
                    Defect::Ball => {
                        let theta = TAU * k.ftf * t + phase0;
                        a *= 0.1 + load_zone(theta, self.load_zone);
                        if i % 2 == 1 {
                            a *= inner_strike;
                        }
                        if rng.random::<f64>() < skip {
                            a = 0.0;
                        }
                    }
                }
                mode.add(&mut fault, fs, t, a);
                if let Some((m2, a2)) = &second {
                    m2.add(&mut fault, fs, t, a * a2);
                }
                mean_amp += a;
                amp_count += 1;
            }
            let realised = if times.len() > 1 { (times.len() - 1) as f64 / (times[times.len() - 1] - times[0]) } else { rate };
            own_power.push(fault.iter().zip(&before).map(|(a, b)| (a - b) * (a - b)).sum::<f64>() / n as f64);
            // Its SNR once the noise's power is known.
            truth.push(Truth { defect: d, rate_hz: rate, realised_hz: realised, impacts: times.len(), snr_db: f64::NAN });
        }
        let fault_power = fault.iter().map(|v| v * v).sum::<f64>() / n as f64;
        // Healthy records: the power an outer-race fault of unit impacts would have.
        let reference_power = if self.defects.is_empty() { k.bpfo * mode.power_per_rate() } else { fault_power };
        let fault_rms = reference_power.sqrt();
        let mean_amp = if amp_count > 0 { mean_amp / amp_count as f64 } else { 1.0 };
        let mut x = fault;

        // Shaft harmonics (unbalance, misalignment), falling with order.
        if self.shaft_harmonics > 0.0 {
            for h in 1..=4 {
                let a = self.shaft_harmonics * fault_rms / h as f64;
                let p = rng.random_range(0.0..TAU);
                add_tone(&mut x, fs, h as f64 * k.shaft, a, p);
            }
        }
        for &(f, rel) in &self.tones {
            let p = rng.random_range(0.0..TAU);
            add_tone(&mut x, fs, f, rel * fault_rms, p);
        }
        if let Some(g) = self.gear {
            // Harmonics 1–3 (amplitudes 1, 0.5, 0.3), each amplitude
            // modulated at the gear's shaft: sidebands ±1, ±2.
            let mut parts = Vec::new();
            for (h, ah) in [(1.0, 1.0), (2.0, 0.5), (3.0, 0.3)] {
                let fc = h * g.mesh_hz;
                if fc + 2.0 * g.gear_hz >= 0.48 * fs {
                    break;
                }
                parts.push((fc, ah));
                for (m, am) in [(1.0, rng.random_range(0.1..0.4)), (2.0, rng.random_range(0.02..0.15))] {
                    parts.push((fc - m * g.gear_hz, ah * am));
                    parts.push((fc + m * g.gear_hz, ah * am));
                }
            }
            let total: f64 = parts.iter().map(|p| p.1 * p.1 / 2.0).sum();
            let scale = (reference_power * 10f64.powf(g.power_db / 10.0) / total).sqrt();
            for (f, a) in parts {
                let p = rng.random_range(0.0..TAU);
                add_tone(&mut x, fs, f, a * scale, p);
            }
        }
        if self.shocks > 0.0 {
            let count = Poisson::new(self.shocks).unwrap().sample(&mut rng) as usize;
            // Healthy records: impacts of the reference outer fault's size.
            let unit = if self.defects.is_empty() { 1.0 } else { mean_amp };
            for _ in 0..count {
                let t = rng.random_range(0.0..duration);
                let a = self.shock_strength * unit * rng.random_range(0.7..1.3);
                // Shocks ring the same structure, or another mode.
                if rng.random::<f64>() < 0.5 {
                    mode.add(&mut x, fs, t, a);
                } else {
                    let f = rng.random_range(0.05..0.45) * fs;
                    Mode::new(f, rng.random_range(5.0..30.0), fs).add(&mut x, fs, t, a);
                }
            }
        }
        let noise_power = reference_power / 10f64.powf(self.snr_db / 10.0);
        for (t, p) in truth.iter_mut().zip(&own_power) {
            t.snr_db = 10.0 * (p / noise_power).log10();
        }
        let white_sd = (noise_power * (1.0 - self.coloured_share)).sqrt();
        // One-pole low-pass of unit-variance input: variance 1/(1 − a²).
        let a = self.colour_pole;
        let coloured_sd = (noise_power * self.coloured_share * (1.0 - a * a)).sqrt();
        let mut state = 0.0;
        for v in x.iter_mut() {
            let w: f64 = StandardNormal.sample(&mut rng);
            let c: f64 = StandardNormal.sample(&mut rng);
            state = a * state + c;
            *v += white_sd * w + coloured_sd * state;
        }
        Record { signal: x, truth, kinematics: k }
    }
}

fn add_tone(x: &mut [f64], fs: f64, f: f64, a: f64, phase: f64) {
    // Rotating phasor, re-anchored every 4096 samples against drift.
    let w = TAU * f / fs;
    let (c, s) = (w.cos(), w.sin());
    for (b, chunk) in x.chunks_mut(4096).enumerate() {
        let start = phase + w * (b * 4096) as f64;
        let (mut pr, mut pi) = (start.cos(), start.sin());
        for v in chunk {
            *v += a * pi;
            let r = pr * c - pi * s;
            pi = pr * s + pi * c;
            pr = r;
        }
    }
}
