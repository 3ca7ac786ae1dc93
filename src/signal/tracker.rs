//! The phase tracker: a line's mean frequency over the whole record.
//!
//! The squared envelope is demodulated at the line's interpolated frequency
//! ([`super::line`]), summed over short windows, and the unwrapped phase from
//! the first window to the last gives the mean frequency over the record.
//! Noise then enters only through the two end windows, and for a jittered
//! (slipping) impulse train the result is the realised mean rate, which a
//! spectral peak of the random-walk-broadened line is not. The window length
//! is chosen from the measured phase diffusion and the line's SNR (short
//! enough to follow the random walk, long enough that the phase does not
//! slip).
//!
//! **Limits.** A slipping train's phase random-walks: over n impulses with
//! spacing jitter σ, no estimator recovers the realised mean rate better
//! than about σ·√(0.2/n) (the tracker's end windows, not the record's ends,
//! bound it): 1 % jitter on ~200 impulses (BPFO 107 Hz over 2 s) leaves up
//! to ~0.08 %. A strong interfering line a few bins from a fault line (a
//! gear harmonic inside the demodulation band makes such cross-terms) pulls
//! the located frequency: pre-whiten, or choose a band without the gear.

use rustfft::num_complex::Complex;

use super::line::{Line, LocatorScratch, SesView};

/// Phase-tracker sub-blocks: window sums are built from these.
const MAX_SUB_BLOCKS: usize = 1024;
/// Per-window SNR the tracker needs to trust the phase (10 dB).
const MIN_WINDOW_SNR: f64 = 10.0;

impl<'a> SesView<'a> {
    /// Refines a significant line with the phase tracker (see the module
    /// docs). Returns the line with `freq_hz`, `var_hz2` and `tracked` set;
    /// `tracked` stays false when the line is too weak or too diffuse.
    ///
    /// `spacing_hz`: the distance to the nearest line expected beside this
    /// one (the next harmonic: the fundamental; a modulation's sidebands: the
    /// shaft or FTF). Windows shorter than 2/spacing would pass that line and
    /// let it wobble the phase (or slip it, when it is the stronger), so the
    /// windows stay longer.
    ///
    /// `diffusion`: the phase diffusion if already known (a harmonic's is h²
    /// times the fundamental's); otherwise measured from this line.
    pub(super) fn track(&self, line: Line, spacing_hz: f64, diffusion: Option<f64>, scratch: &mut LocatorScratch) -> Line {
        let m = self.envelope.len();
        let sub_blocks = {
            let mut b = MAX_SUB_BLOCKS;
            while b > 16 && b * 4 > m {
                b /= 2;
            }
            b
        };
        if m < sub_blocks * 4 {
            return line;
        }
        let snr_total = line.snr_total;
        if !(snr_total.is_finite() && snr_total > 4.0 * MIN_WINDOW_SNR) {
            return line;
        }
        let fc = line.freq_hz;
        sub_block_sums(self.envelope, self.fs_env, fc, sub_blocks, &mut scratch.sums);
        let sums = &scratch.sums;
        let duration = m as f64 / self.fs_env;
        let start = |b: usize| b * m / sub_blocks;

        let max_windows = (duration * spacing_hz / 2.0).floor().clamp(4.0, (sub_blocks / 4) as f64);
        // Windows span whole periods of the neighbour's offset (at least
        // two), where a boxcar nulls it and its multiples exactly.
        let period = sub_blocks as f64 / (duration * spacing_hz);
        let snap = |len: f64| -> usize {
            let len = if period >= 2.0 { (len / period).round().max(2.0) * period } else { len };
            (len.round() as usize).clamp(1, sub_blocks)
        };
        // Phase diffusion D (rad²/s) from the increments between
        // non-overlapping windows, less the noise. Few long windows see the
        // walk best against the noise (walk ∝ 1/J, noise ∝ J) but wrap a
        // fast walk, so several counts are tried and the largest estimate
        // kept. Only what exceeds the noise by three standard errors of a
        // variance estimate counts, so that a coherent line is not mistaken
        // for a wandering one.
        let w = &mut scratch.windows;
        let mut measured = 0.0f64;
        for je in [8usize, 16, 32, 64] {
            if je as f64 > max_windows || je as f64 > snr_total / 2.0 {
                break;
            }
            let per = snap(sub_blocks as f64 / je as f64);
            let je = sub_blocks / per;
            if je < 4 {
                continue;
            }
            w.clear();
            w.extend((0..je).map(|j| sums[j * per..(j + 1) * per].iter().sum::<Complex<f64>>()));
            let incs: Vec<f64> = w.windows(2).map(|p| (p[1] * p[0].conj()).arg()).collect();
            let mean = incs.iter().sum::<f64>() / incs.len() as f64;
            let var_inc = incs.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / incs.len() as f64;
            let noise = je as f64 / snr_total * (1.0 + 3.0 * (2.0 / (incs.len() - 1) as f64).sqrt());
            // Adjacent window means of a Wiener phase differ by 2D·(2L/3).
            let window_s = duration * per as f64 / sub_blocks as f64;
            measured = measured.max((var_inc - noise).max(0.0) / (2.0 * 2.0 / 3.0 * window_s));
        }
        let diffusion = diffusion.unwrap_or(measured);

        // Short enough windows to follow the walk, long enough against noise;
        // J windows per record, overlapping by 3/4.
        let walk = 2.0 * diffusion * duration;
        // (walk/J: the variance a window's phase wanders; J/snr: its noise.)
        let j_need = walk.max((walk * snr_total).sqrt());
        // Never so short that noise could slip the phase by a cycle.
        let j = j_need.clamp(4.0, max_windows.min(snr_total / MIN_WINDOW_SNR).max(4.0));
        let len = snap(sub_blocks as f64 / j).min(sub_blocks / 4);
        let j = sub_blocks as f64 / len as f64;
        let step = (len / 4).max(1);
        w.clear();
        let mut first_t = 0.0;
        let mut last_t = 0.0;
        let mut s = 0;
        while s + len <= sub_blocks {
            w.push(sums[s..s + len].iter().sum());
            let t = (start(s) + start(s + len) - 1) as f64 / 2.0 / self.fs_env;
            if s == 0 {
                first_t = t;
            }
            last_t = t;
            s += step;
        }
        let span = last_t - first_t;
        if w.len() < 2 || span <= 0.0 {
            return line;
        }
        let phase: f64 = w.windows(2).map(|p| (p[1] * p[0].conj()).arg()).sum();
        let f = fc + phase / (std::f64::consts::TAU * span);
        let trackable = j_need <= max_windows && snr_total / j >= MIN_WINDOW_SNR;
        // A lock on a neighbour moves the estimate far; a broad line's Candan
        // estimate may sit anywhere within the line, so only jumps beyond a
        // few bins and the line's width are refused.
        if (f - fc).abs() > ((3 + line.width_bins) as f64 * self.df).min(3.0 * self.df + 0.01 * fc) {
            return line;
        }
        let var = (walk / j + j / snr_total) / (std::f64::consts::TAU * span).powi(2);
        Line { freq_hz: f, var_hz2: var.max(1e-18), tracked: trackable, diffusion, ..line }
    }
}

/// Sums of e[n]·exp(−i2πf n/fs) over `blocks` consecutive sub-blocks.
/// Each sub-block's sum is its start's phasor times Σ e[a+j]·exp(−i2πf j/fs),
/// the phasors of j taken from one table shared by every sub-block: a real
/// by complex product per sample (no phasor recurrence), each phasor exact.
pub(super) fn sub_block_sums(e: &[f64], fs: f64, f: f64, blocks: usize, out: &mut Vec<Complex<f64>>) {
    let m = e.len();
    let theta = -std::f64::consts::TAU * f / fs;
    let longest = m.div_ceil(blocks.max(1));
    let (cos, sin): (Vec<f64>, Vec<f64>) = (0..longest).map(|j| (theta * j as f64).sin_cos()).map(|(s, c)| (c, s)).unzip();
    out.clear();
    for b in 0..blocks {
        let (a, z) = (b * m / blocks, (b + 1) * m / blocks);
        let chunk = &e[a..z];
        // Four lanes each, so that the sums vectorise.
        let (mut re, mut im) = ([0.0f64; 4], [0.0f64; 4]);
        let (quads, c4, s4) = (chunk.chunks_exact(4), cos[..chunk.len()].chunks_exact(4), sin[..chunk.len()].chunks_exact(4));
        let tail = quads.remainder().len();
        for ((q, c), s) in quads.zip(c4).zip(s4) {
            for j in 0..4 {
                re[j] += q[j] * c[j];
                im[j] += q[j] * s[j];
            }
        }
        let base = chunk.len() - tail;
        for j in base..chunk.len() {
            re[j - base] += chunk[j] * cos[j];
            im[j - base] += chunk[j] * sin[j];
        }
        let sum = Complex::new((re[0] + re[1]) + (re[2] + re[3]), (im[0] + im[1]) + (im[2] + im[3]));
        out.push(Complex::from_polar(1.0, theta * a as f64) * sum);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rustfft::num_complex::Complex;

    #[test]
    fn sub_block_sums_match_direct_evaluation() {
        let e: Vec<f64> = (0..1003).map(|i| ((i as f64) * 0.37).sin() + 0.1 * i as f64).collect();
        let mut out = Vec::new();
        sub_block_sums(&e, 1000.0, 123.4, 7, &mut out);
        for (b, s) in out.iter().enumerate() {
            let (a, z) = (b * e.len() / 7, (b + 1) * e.len() / 7);
            let direct: Complex<f64> = (a..z).map(|n| Complex::from_polar(e[n], -std::f64::consts::TAU * 123.4 * n as f64 / 1000.0)).sum();
            assert!((s - direct).norm() < 1e-9 * direct.norm().max(1.0), "{b}: {s} vs {direct}");
        }
    }
}
