//! Tacholess order tracking of a fault's own rate.
//!
//! A train whose rate wanders slowly (speed fluctuations of a few per cent)
//! spreads harmonic h of its squared envelope over ± h times the wander:
//! at the record's full resolution hundreds of bins each hold too little of
//! the line for any significance test. Its phase, though, can be followed:
//! the squared envelope demodulated at one of the family's lines (the
//! reference) and summed over windows short enough to follow the wander
//! gives the line's phase through the record. Resampled at uniform steps of
//! that phase, the envelope shows the train strictly periodic again, at its
//! mean rate over the record, and every harmonic is one sharp line.
//!
//! The reference line itself is made coherent by construction, noise or
//! not (its windows' phases are the ones followed), so it carries no
//! evidence in the resampled spectrum; the other harmonics' noise is
//! independent of the reference's and keeps its statistics there.

use realfft::RealFftPlanner;
use rustfft::num_complex::Complex;

use super::line::SesView;
use super::tracker::sub_block_sums;

/// Sub-blocks of the phase estimate (windows are built from these).
const SUB_BLOCKS: usize = 1024;

/// The order-tracked squared envelope and its spectrum.
pub(crate) struct Resampled {
    pub envelope: Vec<f64>,
    pub complex: Vec<Complex<f64>>,
    pub power: Vec<f64>,
    /// The reference's mean rate over the record, Hz (one cycle of its phase).
    pub reference_hz: f64,
}

/// Reusable FFT plans and buffers of the resampled spectra (an envelope
/// of a long record is megabytes: fresh buffers per call cost page faults).
#[derive(Default)]
pub(crate) struct OrderScratch {
    planner: Option<RealFftPlanner<f64>>,
    sums: Vec<Complex<f64>>,
    prefix: Vec<Complex<f64>>,
    centres: Vec<f64>,
    phase: Vec<f64>,
    cycles: Vec<f64>,
    input: Vec<f64>,
    fft_scratch: Vec<Complex<f64>>,
    /// A spectrum handed back by [`OrderScratch::recycle`], whose buffers the next one reuses.
    spare: Option<Resampled>,
}

impl OrderScratch {
    /// Gives a resampled spectrum's buffers back for the next call.
    pub(crate) fn recycle(&mut self, r: Resampled) {
        self.spare = Some(r);
    }
}

impl<'a> SesView<'a> {
    /// The envelope resampled at uniform phase of the line near `fc` Hz,
    /// whose energy spreads over ± `breadth_hz`; `spacing_hz` is the distance
    /// to the nearest other line expected beside it (windows are at least two
    /// of its periods, so that it does not wobble the phase). `None` when the
    /// windows that follow the breadth could not reject that line, or the
    /// record is too short.
    pub(crate) fn order_tracked(&self, fc: f64, breadth_hz: f64, spacing_hz: f64, scratch: &mut OrderScratch) -> Option<Resampled> {
        let m = self.envelope.len();
        let blocks = SUB_BLOCKS.min(m / 4);
        if blocks < 16 || !(fc > 0.0 && spacing_hz > 0.0) {
            return None;
        }
        let duration = m as f64 / self.fs_env;
        // A window of length T follows a line that moves by up to ± B Hz when
        // B·T ≤ 1/4 (the phase turns by less than π/2 over it).
        let t_follow = 0.25 / breadth_hz.max(self.df);
        let t_reject = 2.0 / spacing_hz;
        if t_reject > t_follow * 2.0 || t_reject > duration / 4.0 {
            return None;
        }
        let t_win = t_follow.max(t_reject).min(duration / 4.0);
        let len = ((t_win / duration * blocks as f64).round() as usize).clamp(1, blocks / 4);
        let OrderScratch { planner, sums, prefix, centres, phase, cycles, input, fft_scratch, spare } = scratch;
        sub_block_sums(self.envelope, self.fs_env, fc, blocks, sums);
        prefix.clear();
        prefix.push(Complex::new(0.0, 0.0));
        for s in sums.iter() {
            prefix.push(prefix[prefix.len() - 1] + s);
        }
        // Windows one sub-block apart: the phase turns little between them
        // and unwraps without ambiguity.
        let start = |b: usize| (b * m / blocks) as f64;
        let count = blocks - len + 1;
        centres.clear();
        phase.clear();
        let mut prev: Option<Complex<f64>> = None;
        let mut acc = 0.0;
        for b in 0..count {
            let z = prefix[b + len] - prefix[b];
            if let Some(p) = prev {
                acc += (z * p.conj()).arg();
            }
            prev = Some(z);
            centres.push(0.5 * (start(b) + start(b + len)));
            phase.push(acc);
        }
        // The line's phase in cycles at every sample: fc·t plus the tracked
        // deviation, interpolated between window centres and held at the ends
        // (the deviation first, segment by segment, then the cycles).
        cycles.clear();
        let mut n = 0;
        while n < m && n as f64 <= centres[0] {
            cycles.push(phase[0]);
            n += 1;
        }
        for j in 0..count - 1 {
            let (a, b) = (centres[j], centres[j + 1]);
            let slope = (phase[j + 1] - phase[j]) / (b - a);
            while n < m && (n as f64) < b {
                cycles.push(phase[j] + (n as f64 - a) * slope);
                n += 1;
            }
        }
        cycles.resize(m, phase[count - 1]);
        let (rate, per_radian) = (fc / self.fs_env, 1.0 / std::f64::consts::TAU);
        // The phase only goes forward (a rate is positive).
        let mut last = f64::NEG_INFINITY;
        for (n, c) in cycles.iter_mut().enumerate() {
            last = (rate * n as f64 + *c * per_radian).max(last);
            *c = last;
        }
        let (c0, c1) = (cycles[0], cycles[m - 1]);
        if !(c1 > c0) {
            return None;
        }
        // Uniform steps of phase, as many samples as the record: linear
        // interpolation of the envelope at the times those phases are reached.
        let step = (c1 - c0) / (m - 1) as f64;
        let Resampled { mut envelope, mut complex, mut power, .. } =
            spare.take().unwrap_or_else(|| Resampled { envelope: Vec::new(), complex: Vec::new(), power: Vec::new(), reference_hz: 0.0 });
        envelope.clear();
        let mut n = 0;
        for i in 0..m {
            let u = c0 + i as f64 * step;
            while n + 2 < m && cycles[n + 1] < u {
                n += 1;
            }
            let d = cycles[n + 1] - cycles[n];
            let t = if d > 0.0 { ((u - cycles[n]) / d).clamp(0.0, 1.0) } else { 0.0 };
            envelope.push(self.envelope[n] + t * (self.envelope[n + 1] - self.envelope[n]));
        }
        let mean = envelope.iter().sum::<f64>() / m as f64;
        envelope.iter_mut().for_each(|e| *e -= mean);
        let plan = planner.get_or_insert_with(RealFftPlanner::new).plan_fft_forward(m);
        input.clear();
        input.extend_from_slice(&envelope);
        complex.resize(m / 2 + 1, Complex::new(0.0, 0.0));
        fft_scratch.resize(plan.get_scratch_len(), Complex::new(0.0, 0.0));
        plan.process_with_scratch(input, &mut complex, fft_scratch).ok()?;
        power.clear();
        power.extend(complex.iter().map(|c| c.norm_sqr()));
        Some(Resampled { envelope, complex, power, reference_hz: (c1 - c0) / ((m - 1) as f64 / self.fs_env) })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A wandering train's harmonics, spread over many bins at the record's
    /// resolution, are sharp lines after order tracking.
    #[test]
    fn order_tracking_sharpens_a_wandering_line() {
        let fs = 2000.0;
        let m = 8192;
        let f0 = 50.0;
        // 3 % peak rate wander at 0.7 Hz: harmonic 3 moves by ± 4.5 Hz (± 18 bins).
        let mut ph = 0.0;
        let env: Vec<f64> = (0..m)
            .map(|n| {
                let t = n as f64 / fs;
                ph += std::f64::consts::TAU * f0 * (1.0 + 0.03 * (std::f64::consts::TAU * 0.7 * t).sin()) / fs;
                ph.cos() + 0.5 * (3.0 * ph).cos()
            })
            .collect();
        let spectrum = |e: &[f64]| {
            let mut planner = RealFftPlanner::<f64>::new();
            let plan = planner.plan_fft_forward(e.len());
            let mut input = e.to_vec();
            let mut out = plan.make_output_vec();
            plan.process(&mut input, &mut out).unwrap();
            out
        };
        let complex = spectrum(&env);
        let power: Vec<f64> = complex.iter().map(|c| c.norm_sqr()).collect();
        let df = fs / m as f64;
        let view = SesView { complex: &complex, power: &power, envelope: &env, df, fs_env: fs, amp_scale: 2.0 / m as f64, max_bin: m / 2 - 1 };
        let peak_share = |p: &[f64], f: f64| {
            let k = (f / df).round() as usize;
            let total: f64 = p[k - 40..=k + 40].iter().sum();
            p[k - 1..=k + 1].iter().sum::<f64>() / total
        };
        assert!(peak_share(&power, 3.0 * f0) < 0.2, "the wandering line is broad");
        let mut scratch = OrderScratch::default();
        let r = view.order_tracked(f0, 1.5, f0, &mut scratch).expect("trackable");
        assert!((r.reference_hz - f0).abs() < 0.02 * f0, "{}", r.reference_hz);
        let share = peak_share(&r.power, 3.0 * r.reference_hz);
        assert!(share > 0.8, "harmonic 3 after tracking: {share:.2} of its power within ± 1 bin");
    }
}
