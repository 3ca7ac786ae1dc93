//! Removal of isolated tones from a record's spectrum before demodulation.
//!
//! A tone inside a demodulation band is no fault's, yet it shapes the
//! squared envelope: two tones beat at their distance (one line, or a few
//! with three tones, that can pass for a fault's harmonics), and a tone
//! multiplies a strictly periodic train's raw lines into combs offset from
//! the fault's harmonics by the tone's place between them. A fault train's
//! own raw lines come in combs: every line of a periodic train has
//! neighbours at the same distance on both sides — its rate (BPFO, BPFI,
//! the strike rate 2 × BSF, BSF) or its modulation's (the shaft for an inner
//! race, the cage for a ball). A line far above the local spectrum with no
//! such pair of neighbours is a tone: it is fitted and subtracted
//! ([`super::subtract`]). A gear's mesh with its sidebands keeps its pairs
//! and stays, as a train's lines do; a jittered train has no raw lines at
//! all at the orders a resonance holds.

use rustfft::num_complex::Complex;

use super::quantile::kth_smallest;
use super::subtract;

/// A candidate tone stands this far above the local median of the power
/// spectrum (30 dB: a tone this strong holds a sizeable share of a band's
/// power; noise never reaches it).
const TONE_OVER_MEDIAN: f64 = 1000.0;
/// A neighbour that makes a pair stands this far above the local median
/// (10 dB, about 1.4 × 10⁻³ for a noise bin) …
const NEIGHBOUR_OVER_MEDIAN: f64 = 10.0;
/// … and this far above the tone's own leakage at its distance.
const NEIGHBOUR_OVER_LEAKAGE: f64 = 100.0;
/// Neighbours nearer than this (bins) are the line's own leakage.
const MIN_DISTANCE_BINS: usize = 8;
/// Bins over which the local median is taken.
const BLOCK: usize = 512;
/// Bins either side from which a tone's kernel is subtracted: a 60 dB tone's
/// leakage at this distance is under the median.
const REACH: usize = 256;

/// Removes the isolated tones (see the module docs) from the one-sided
/// spectrum of an `n`-sample real record with bins `df` apart. `spacings`
/// are the ranges (Hz) of the distances at which a fault train's raw lines
/// have neighbours. Returns the frequencies (Hz) removed.
pub(crate) fn remove_isolated_tones(spectrum: &mut [Complex<f64>], n: usize, df: f64, spacings: &[(f64, f64)], scratch: &mut Vec<f64>) -> Vec<f64> {
    let bins = spectrum.len();
    let mut removed = Vec::new();
    if bins < 4 * BLOCK {
        return removed;
    }
    let mut power: Vec<f64> = spectrum.iter().map(|c| c.norm_sqr()).collect();
    // The local median, per block (the spectrum's level varies slowly), of
    // the spectrum as it came: found when first needed (NaN until then),
    // since most blocks hold no line that stands out and no neighbour of one.
    let original = power.clone();
    let blocks = bins.div_ceil(BLOCK);
    let block_bins = |b: usize| ((b * BLOCK).max(1), ((b + 1) * BLOCK).min(bins));
    let medians = std::cell::RefCell::new((vec![f64::NAN; blocks], scratch));
    let median = |k: usize| {
        let b = (k / BLOCK).min(blocks - 1);
        let (m, scratch) = &mut *medians.borrow_mut();
        if m[b].is_nan() {
            let (lo, hi) = block_bins(b);
            let part = &original[lo..hi];
            m[b] = kth_smallest(&[part], part.len() / 2, scratch);
        }
        m[b]
    };
    // A local maximum far above the median.
    let stands_out = |power: &[f64], k: usize| power[k] >= TONE_OVER_MEDIAN * median(k) && power[k] >= power[k - 1] && power[k] > power[k + 1];
    // A block whose median exceeds a thousandth of its largest value holds
    // no such maximum: more than half its values lie above that thousandth
    // (a count, not a selection).
    let may_stand_out = |b: usize| {
        let (lo, hi) = block_bins(b);
        let part = &original[lo..hi];
        let top = part.iter().fold(0.0f64, |a, &v| a.max(v)) / TONE_OVER_MEDIAN;
        part.iter().filter(|&&v| v <= top).count() > part.len() / 2
    };
    let mut candidates: Vec<usize> = (0..blocks)
        .filter(|&b| may_stand_out(b))
        .flat_map(|b| (b * BLOCK).max(2)..((b + 1) * BLOCK).min(bins - 2))
        .filter(|&k| stands_out(&power, k))
        .collect();
    candidates.sort_by(|&a, &b| power[b].total_cmp(&power[a]));
    let ranges: Vec<(usize, usize)> = spacings
        .iter()
        .filter(|(lo, hi)| lo.is_finite() && hi.is_finite() && hi >= lo && *lo > 0.0)
        .map(|&(lo, hi)| (((lo / df).floor() as usize).max(MIN_DISTANCE_BINS), (hi / df).ceil() as usize + 1))
        .filter(|(lo, hi)| hi >= lo)
        .collect();
    for k in candidates {
        // Earlier subtractions may have taken it (another tone's leakage).
        if !stands_out(&power, k) {
            continue;
        }
        let stands = |j: usize, d: usize| {
            let leak = power[k] / (std::f64::consts::PI * d as f64).powi(2);
            let best = power[j - 1].max(power[j]).max(power[j + 1]);
            best >= NEIGHBOUR_OVER_MEDIAN * median(j) && best >= NEIGHBOUR_OVER_LEAKAGE * leak
        };
        let paired = ranges.iter().any(|&(lo, hi)| (lo..=hi).any(|d| d + 2 <= k && k + d + 2 < bins && stands(k - d, d) && stands(k + d, d)));
        if paired {
            continue;
        }
        let Some(line) = best_fit(spectrum, n, k) else { continue };
        subtract::subtract(spectrum, n, &line, REACH);
        removed.push(line.p * df);
        let lo = k.saturating_sub(REACH).max(1);
        let hi = (k + REACH).min(bins - 1);
        for j in lo..=hi {
            power[j] = spectrum[j].norm_sqr();
        }
    }
    removed
}

/// The line near bin `k` at the fractional position that fits best (least
/// residual over its three bins): a golden-section search over ±0.6 bin.
fn best_fit(spectrum: &[Complex<f64>], n: usize, k: usize) -> Option<subtract::Fit> {
    let residual = |p: f64| subtract::fit(spectrum, n, p).map_or(f64::INFINITY, |f| f.residual);
    let (mut a, mut b) = (k as f64 - 0.6, k as f64 + 0.6);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fd) = (residual(c), residual(d));
    for _ in 0..40 {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = residual(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = residual(d);
        }
    }
    subtract::fit(spectrum, n, 0.5 * (a + b))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha12Rng;
    use rand_distr::{Distribution, StandardNormal};
    use realfft::RealFftPlanner;

    /// White noise, a strictly periodic comb (lines every 50 Hz under a
    /// resonance at 3 kHz, as a periodic train's raw spectrum is; its five
    /// strongest over 30 dB above the median) and two tones, one beside the
    /// comb and one between its lines.
    fn spectrum(with_tones: bool) -> (Vec<Complex<f64>>, usize, f64) {
        let (n, fs) = (1usize << 16, 16384.0);
        let mut rng = ChaCha12Rng::seed_from_u64(5);
        let tau = std::f64::consts::TAU;
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 / fs;
                let mut v: f64 = StandardNormal.sample(&mut rng);
                for k in 50..=70 {
                    let f = 50.0 * k as f64;
                    let a = 0.5 / (1.0 + ((f - 3000.0) / 150.0).powi(2));
                    v += a * (tau * f * t + k as f64).cos();
                }
                if with_tones {
                    v += 2.0 * (tau * 2217.31 * t).sin() + 1.5 * (tau * 3121.7 * t + 0.4).sin();
                }
                v
            })
            .collect();
        let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
        let mut input = x;
        let mut spec = fft.make_output_vec();
        fft.process(&mut input, &mut spec).unwrap();
        (spec, n, fs / n as f64)
    }

    #[test]
    fn tones_go_and_a_trains_comb_stays() {
        let (mut spec, n, df) = spectrum(true);
        let (reference, _, _) = spectrum(false);
        let removed = remove_isolated_tones(&mut spec, n, df, &[(42.5, 57.5)], &mut Vec::new());
        assert_eq!(removed.len(), 2, "removed {removed:?}");
        for want in [2217.31, 3121.7] {
            assert!(removed.iter().any(|r| (r - want).abs() < 0.01), "{want} Hz not among {removed:?}");
        }
        // Where the tones were, the spectrum is what it is without them
        // (their power, 10⁵–10⁶ times a noise bin's, gone to within a few).
        let bin = |f: f64| (f / df).round() as usize;
        for f in [2217.31, 3121.7] {
            let (k, p) = (bin(f), |s: &[Complex<f64>], k: usize| s[k - 3..=k + 3].iter().map(|c| c.norm_sqr()).sum::<f64>());
            let noise = p(&reference, k);
            assert!(p(&spec, k) < 3.0 * noise + 50.0 * n as f64 / 1e4, "{f} Hz: {:.3e} left against {noise:.3e}", p(&spec, k));
        }
        // Every line of the comb is as it was.
        for k in 50..=70 {
            let j = bin(50.0 * k as f64);
            let (a, b) = (spec[j].norm(), reference[j].norm());
            assert!((a - b).abs() <= 0.02 * b, "comb line {} Hz: {a:.3e} against {b:.3e}", 50 * k);
        }
    }

    #[test]
    fn without_spacings_a_comb_is_tones() {
        // The comb's own spacing is what keeps it: with none given, its
        // strongest lines (30 dB over the median) are isolated tones.
        let (mut spec, n, df) = spectrum(false);
        let removed = remove_isolated_tones(&mut spec, n, df, &[], &mut Vec::new());
        assert!(removed.iter().any(|f| (f - 3000.0).abs() < 0.01), "removed {removed:?}");
    }
}
