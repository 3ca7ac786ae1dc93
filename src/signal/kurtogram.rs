//! Antoni's fast kurtogram (MSSP 21, 2007): the spectral kurtosis of the
//! complex envelope of every band of a 1/3-binary tree, to find the band
//! where the signal is most impulsive.
//!
//! The tree is Antoni's: level k splits [0, fs/2] into 2^k bands, and the
//! intermediate levels k + log2(3) − 1 ("1.6", "2.6", …) into 3·2^(k−1), so
//! the band counts run 1, 2, 3, 4, 6, 8, 12, 16, … The complex envelope of a
//! band is obtained from the one-sided spectrum the analyzer already has
//! (ideal band-pass, shift to baseband, inverse FFT, critically sampled)
//! rather than from Antoni's quasi-analytic FIR filter bank: the bands and
//! the estimator K = ⟨|c|⁴⟩/⟨|c|²⟩² − 2 are the same, the filters sharper,
//! and the one forward FFT is reused. Gaussian noise gives K ≈ 0, a
//! sinusoid K = −1, a train of short impulses K ≫ 0.

use std::sync::Arc;

use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};
use serde::Serialize;

/// One level of the tree, with its inverse-FFT plan.
pub struct KurtogramLevel {
    /// log2 of the number of bands (0, 1, 1.585, 2, 2.585, …).
    pub level: f64,
    pub bands: usize,
    /// Inverse FFT length (≥ the widest band's bins).
    len: usize,
    ifft: Arc<dyn Fft<f64>>,
}

impl std::fmt::Debug for KurtogramLevel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("KurtogramLevel").field("level", &self.level).field("bands", &self.bands).field("len", &self.len).finish()
    }
}

/// The plans of a kurtogram for spectra of one FFT length.
#[derive(Debug)]
pub struct KurtogramPlan {
    n_fft: usize,
    fs: f64,
    levels: Vec<KurtogramLevel>,
}

/// The chosen band.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct KurtogramPick {
    pub level: f64,
    /// Index of the level in [`KurtogramPlan::levels`].
    #[serde(skip)]
    pub level_index: usize,
    pub band_index: usize,
    pub band_hz: [f64; 2],
    /// One-sided spectrum bins [lo, hi) of the band.
    #[serde(skip)]
    pub bins: (usize, usize),
    pub kurtosis: f64,
}

/// Spectral kurtosis of every band of every level searched.
#[derive(Clone, Debug, Serialize)]
pub struct Kurtogram {
    pub levels: Vec<f64>,
    pub bandwidth_hz: Vec<f64>,
    /// `kurtosis[l][b]`: level l, band b.
    pub kurtosis: Vec<Vec<f64>>,
    pub best: KurtogramPick,
}

/// Smallest 2^a·3^b ≥ n (rustfft's fastest sizes), at least 2.
pub fn fast_len(n: usize) -> usize {
    let n = n.max(2);
    let mut best = usize::MAX;
    let mut p3 = 1usize;
    while p3 < 2 * n {
        let mut m = p3;
        while m < n {
            m *= 2;
        }
        best = best.min(m);
        p3 *= 3;
    }
    best
}

/// Band counts of the 1/3-binary tree up to `max_bands`: 1, 2, 3, 4, 6, 8, …
pub fn tree_band_counts(max_bands: usize) -> Vec<usize> {
    let mut counts = vec![1usize];
    let mut k = 1usize;
    loop {
        let binary = 1usize << k;
        let third = 3usize << (k - 1);
        if binary > max_bands {
            break;
        }
        counts.push(binary);
        if third <= max_bands {
            counts.push(third);
        }
        k += 1;
    }
    counts
}

impl KurtogramPlan {
    /// Plans every level whose bands keep at least `min_band_bins` bins of
    /// the one-sided spectrum of an `n_fft`-point real FFT at `fs`.
    pub fn new(n_fft: usize, fs: f64, min_band_bins: usize, planner: &mut FftPlanner<f64>) -> Self {
        let half = n_fft / 2;
        let max_bands = (half / min_band_bins.max(1)).max(1);
        let levels = tree_band_counts(max_bands)
            .into_iter()
            .map(|bands| {
                let widest = half.div_ceil(bands);
                let len = fast_len(widest);
                KurtogramLevel { level: (bands as f64).log2(), bands, len, ifft: planner.plan_fft_inverse(len) }
            })
            .collect();
        Self { n_fft, fs, levels }
    }

    pub fn levels(&self) -> &[KurtogramLevel] {
        &self.levels
    }

    /// Bins [lo, hi) of band `b` of a level with `bands` bands.
    pub fn band_bins(&self, bands: usize, b: usize) -> (usize, usize) {
        let half = self.n_fft / 2;
        (b * half / bands, (b + 1) * half / bands)
    }

    /// Bandwidth of the bands of a level, Hz.
    pub fn bandwidth_hz(&self, bands: usize) -> f64 {
        0.5 * self.fs / bands as f64
    }

    /// Length of the scratch buffers [`KurtogramPlan::compute`] needs.
    pub fn buffer_len(&self) -> usize {
        self.levels.iter().map(|l| l.len).max().unwrap_or(2)
    }
    pub fn scratch_len(&self) -> usize {
        self.levels.iter().map(|l| l.ifft.get_inplace_scratch_len()).max().unwrap_or(0)
    }

    /// The kurtogram of a one-sided spectrum (length n_fft/2 + 1), over the
    /// levels whose bandwidth is at least `min_band_hz`. `None` if no level
    /// qualifies. `buffer` and `scratch` are reused across calls.
    pub fn compute(
        &self,
        spectrum: &[Complex<f64>],
        min_band_hz: f64,
        buffer: &mut Vec<Complex<f64>>,
        scratch: &mut Vec<Complex<f64>>,
    ) -> Option<Kurtogram> {
        let mut levels = Vec::new();
        let mut widths = Vec::new();
        let mut table = Vec::new();
        let mut best: Option<KurtogramPick> = None;
        for (li, level) in self.levels.iter().enumerate() {
            let width = self.bandwidth_hz(level.bands);
            if width < min_band_hz {
                continue;
            }
            buffer.resize(level.len, Complex::new(0.0, 0.0));
            scratch.resize(level.ifft.get_inplace_scratch_len().max(scratch.len()), Complex::new(0.0, 0.0));
            let mut row = Vec::with_capacity(level.bands);
            for b in 0..level.bands {
                let (lo, hi) = self.band_bins(level.bands, b);
                let buf = &mut buffer[..level.len];
                buf[..hi - lo].copy_from_slice(&spectrum[lo..hi]);
                buf[hi - lo..].fill(Complex::new(0.0, 0.0));
                level.ifft.process_with_scratch(buf, scratch);
                let k = kurtosis(buf);
                row.push(k);
                // Ties go to the wider band (earlier level): more of the
                // envelope spectrum survives.
                if best.is_none_or(|p| k > p.kurtosis) {
                    best = Some(KurtogramPick {
                        level: level.level,
                        level_index: li,
                        band_index: b,
                        band_hz: [lo as f64 * self.fs / self.n_fft as f64, hi as f64 * self.fs / self.n_fft as f64],
                        bins: (lo, hi),
                        kurtosis: k,
                    });
                }
            }
            levels.push(level.level);
            widths.push(width);
            table.push(row);
        }
        best.map(|best| Kurtogram { levels, bandwidth_hz: widths, kurtosis: table, best })
    }
}

/// K = ⟨|c|⁴⟩/⟨|c|²⟩² − 2 of a complex envelope (0 for circular Gaussian noise).
pub fn kurtosis(c: &[Complex<f64>]) -> f64 {
    let (mut m2, mut m4) = (0.0, 0.0);
    for v in c {
        let p = v.norm_sqr();
        m2 += p;
        m4 += p * p;
    }
    if m2 <= 0.0 {
        return 0.0;
    }
    let n = c.len() as f64;
    (m4 / n) / (m2 / n).powi(2) - 2.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use realfft::RealFftPlanner;

    #[test]
    fn tree_counts_follow_antoni() {
        assert_eq!(tree_band_counts(16), vec![1, 2, 3, 4, 6, 8, 12, 16]);
        assert_eq!(tree_band_counts(1), vec![1]);
        assert_eq!(fast_len(5), 6);
        assert_eq!(fast_len(1000), 1024);
        assert_eq!(fast_len(1025), 1152);
    }

    #[test]
    fn picks_the_band_of_the_impulses_not_the_tone() {
        // A strong tone at 1 kHz, impulses ringing at 6 kHz, fs 16 kHz.
        let fs = 16_000.0;
        let s = crate::signal::synth::SynthConfig::outer(fs, 1.0, 37.0)
            .resonance(6_000.0, 0.03)
            .snr_db(0.0)
            .gear(1_000.0, 10.0)
            .seed(1)
            .len(16_384)
            .generate();
        let n = s.signal.len();
        let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
        let mut x = s.signal.clone();
        let mut spec = fft.make_output_vec();
        fft.process(&mut x, &mut spec).unwrap();
        let plan = KurtogramPlan::new(n, fs, 32, &mut FftPlanner::new());
        let k = plan.compute(&spec, 0.0, &mut Vec::new(), &mut Vec::new()).unwrap();
        let [lo, hi] = k.best.band_hz;
        assert!(lo < 6_000.0 && hi > 6_000.0, "band {lo}–{hi}");
        assert!(!(lo < 1_000.0 && hi > 1_000.0), "band {lo}–{hi} holds the tone");
        assert!(k.best.kurtosis > 1.0);
        assert_eq!(k.kurtosis.len(), k.levels.len());
    }

    #[test]
    fn gaussian_noise_has_near_zero_kurtosis() {
        let s = crate::signal::synth::SynthConfig::noise(8_000.0, 4.0).seed(5).generate();
        let n = s.signal.len();
        let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
        let mut x = s.signal.clone();
        let mut spec = fft.make_output_vec();
        fft.process(&mut x, &mut spec).unwrap();
        let plan = KurtogramPlan::new(n, 8_000.0, 64, &mut FftPlanner::new());
        let k = plan.compute(&spec, 0.0, &mut Vec::new(), &mut Vec::new()).unwrap();
        assert!(k.kurtosis[0][0].abs() < 0.05, "{}", k.kurtosis[0][0]);
    }
}
