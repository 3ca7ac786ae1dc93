//! The band scores against the plain scan, the reciprocal rounding against
//! the division, the single-precision ranking against scoring every band in
//! double precision, and the clipping of the squared envelope.

use super::*;
use crate::signal::rounding::round;

/// The score as the plain scan gives it: the sum of dB of every candidate.
fn plain_score(power: &[f64], floor: &[f64], df: f64, t: &Target, shaft_hz: Option<f64>) -> f64 {
    let hs = t.harmonics();
    let lo = t.window.lo_hz.max(2.0 * df);
    let hi = t.window.hi_hz;
    if hi < lo || ((hs as f64 * hi) / df).ceil() as usize + 2 >= power.len() {
        return f64::NEG_INFINITY;
    }
    let db = |j: usize| {
        let x = power[j - 1].max(power[j]).max(power[j + 1]) / floor[j];
        if x > 1.0 {
            10.0 * x.log10()
        } else {
            0.0
        }
    };
    let step = 0.5 * df;
    let mut best = f64::NEG_INFINITY;
    for i in 0..=((hi - lo) / step).floor() as usize {
        let f0 = lo + i as f64 * step;
        let mut total = 0.0;
        for h in 1..=hs {
            let fh = h as f64 * f0;
            let on_shaft = shaft_hz.is_some_and(|s| {
                let k = (fh / s).round();
                k >= 1.0 && (fh - k * s).abs() <= 0.25 * df + 2e-4 * fh
            });
            if !on_shaft {
                total += db(((fh / df).round() as usize).max(1));
            }
        }
        best = best.max(total);
    }
    best - hs as f64 * NOISE_DB_PER_HARMONIC
}

#[test]
fn rounded_quotients_from_the_reciprocal_equal_the_division() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha12Rng::seed_from_u64(5);
    let mut near_half = 0;
    for trial in 0..200_000 {
        let b: f64 = match trial % 4 {
            0 => rng.random_range(0.01..400.0),
            1 => [0.25, 0.125, 50_000.0 / 262_144.0, 1.0 / 3.0, 0.1][trial / 4 % 5],
            _ => 50_000.0 / [65_536.0, 131_072.0, 262_144.0, 100_000.0, 48_000.0][trial / 4 % 5],
        };
        // Quotients at, next to and away from half-integers.
        let k = rng.random_range(0..200_000) as f64;
        let a = match trial % 3 {
            0 => (k + 0.5) * b,
            1 => f64::from_bits(((k + 0.5) * b).to_bits().wrapping_add(rng.random_range(0..5u64)).wrapping_sub(2)),
            _ => rng.random_range(0.0..1.0e5),
        };
        if a <= 0.0 {
            continue;
        }
        near_half += ((a / b).fract() - 0.5).abs().lt(&1e-9) as usize;
        assert_eq!(round_div(a, b, 1.0 / b).to_bits(), round(a / b).to_bits(), "{a} / {b}");
        assert_eq!(round(a / b), (a / b).round());
    }
    assert!(near_half > 50_000, "{near_half}");
}

#[test]
fn band_scores_equal_the_plain_scan() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha12Rng::seed_from_u64(11);
    let (mut products, mut ratios) = (Vec::new(), Vec::new());
    for trial in 0..40 {
        let n = 6000;
        let df = [0.1, 0.37, 1.0 / 3.0, 0.25][trial % 4];
        let mut power: Vec<f64> = (0..n).map(|_| -(1.0 - rng.random::<f64>()).ln()).collect();
        // Combs of lines, some equal (ties between candidates).
        let f = rng.random_range(40.0..120.0);
        for h in 1..8 {
            let j = (h as f64 * f / df).round() as usize;
            if j + 1 < n {
                power[j] += if trial % 2 == 0 { 50.0 } else { rng.random_range(1.0..500.0) };
            }
        }
        let floor: Vec<f64> = (0..n).map(|j| 1.0 + j as f64 / n as f64).collect();
        let shaft = (trial % 3 != 0).then(|| rng.random_range(5.0..30.0));
        for fault in [Fault::Outer, Fault::Ball] {
            let t = Target { fault, window: Window::relative(f * rng.random_range(0.9..1.1), 0.15) };
            let got = family_score(&power, &floor, CombBins::new(df, &t, shaft).as_ref(), &mut products, &mut ratios);
            assert_eq!(got.to_bits(), plain_score(&power, &floor, df, &t, shaft).to_bits(), "trial {trial}");
        }
    }
}

/// A record's one-sided spectrum: noise, a train of decaying resonance
/// ringings at `rate_hz` (none when 0), and `shocks` isolated big ones.
fn record_spectrum(n: usize, fs: f64, rate_hz: f64, resonance_hz: f64, amplitude: f64, shocks: usize, seed: u64) -> Vec<Complex<f64>> {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha12Rng::seed_from_u64(seed);
    let mut x: Vec<f64> = (0..n).map(|_| rng.random::<f64>() - 0.5 + (rng.random::<f64>() - 0.5)).collect();
    let ring = |x: &mut Vec<f64>, t0: f64, a: f64| {
        let i0 = (t0 * fs).ceil() as usize;
        for i in i0..(i0 + (0.004 * fs) as usize).min(n) {
            let t = i as f64 / fs - t0;
            x[i] += a * (-t * 900.0).exp() * (2.0 * std::f64::consts::PI * resonance_hz * t).sin();
        }
    };
    if rate_hz > 0.0 {
        let mut t = 0.001;
        while t < n as f64 / fs {
            ring(&mut x, t, amplitude * (1.0 + 0.2 * (rng.random::<f64>() - 0.5)));
            t += (1.0 + 0.005 * (rng.random::<f64>() - 0.5)) / rate_hz;
        }
    }
    for _ in 0..shocks {
        let t = rng.random_range(0.0..n as f64 / fs);
        ring(&mut x, t, 30.0 * amplitude.max(1.0));
    }
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
    let mut spectrum = fft.make_output_vec();
    fft.process(&mut x, &mut spectrum).unwrap();
    spectrum
}

#[test]
fn single_precision_ranking_chooses_the_exact_band() {
    let (n, fs) = (1 << 16, 50_000.0);
    let df = fs / n as f64;
    let tree = KurtogramPlan::new(n, fs, 64, &mut FftPlanner::new());
    let planners = Mutex::new(Planners::default());
    let mut sc = SelectScratch::default();
    let (bpfo, bpfi, bsf, shaft) = (147.5, 202.5, 67.2, 25.0);
    let targets = [
        Target { fault: Fault::Outer, window: Window::relative(bpfo, 0.15) },
        Target { fault: Fault::Inner, window: Window::relative(bpfi, 0.15) },
        Target { fault: Fault::Ball, window: Window::relative(bsf, 0.15) },
    ];
    let min_band = 2.0 * 1.15 * bpfi + 2.0 * shaft;
    let mut worst: f64 = 0.0;
    let mut rescored = 0;
    let mut bands_seen = 0;
    for trial in 0..12u64 {
        let rate = [bpfo * 1.03, bpfi * 0.97, 2.0 * bsf, 0.0][trial as usize % 4];
        let amplitude = [0.0, 0.3, 1.0, 3.0][(trial as usize / 4) % 3 + 1];
        let resonance = [4_000.0, 9_000.0, 17_000.0][trial as usize % 3];
        let spectrum = record_spectrum(n, fs, rate, resonance, amplitude, (trial % 3) as usize, trial);
        let shaft_hz = (trial % 2 == 0).then_some(shaft);
        let (bands, _) = candidate_bands(&tree, df, min_band, &targets);
        assert!(bands.len() > 10, "{} bands", bands.len());
        bands_seen += bands.len();
        let (exact, scores) = select_exact(&tree, &spectrum, df, min_band, &targets, shaft_hz, &planners, &mut sc);
        let top = scores.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        for (&(_, _, bins, len), &exact_score) in bands.iter().zip(&scores) {
            band_power_f32(&spectrum, bins, len, &planners, &mut sc);
            let single = power_score(&comb_bins(df, &targets, shaft_hz), &mut sc);
            if exact_score.is_finite() {
                worst = worst.max((single - exact_score).abs());
            } else {
                assert_eq!(single, exact_score);
            }
            if exact_score >= top - RANK_MARGIN_DB {
                rescored += 1;
            }
        }
        let (got, runner_up) = select(&tree, &spectrum, df, min_band, &targets, shaft_hz, &planners, &mut sc).unwrap();
        let exact = exact.unwrap();
        assert_eq!((got.level_index, got.bins), (exact.level_index, exact.bins), "trial {trial}: scores {scores:.3?}");
        // The runner-up is another place in the spectrum, not the choice again.
        let r = runner_up.expect("a tree of many bands has a runner-up").bins;
        assert!(apart(r, got.bins), "trial {trial}: runner-up {r:?} within the choice {:?}", got.bins);
    }
    // The single-precision scores are far inside the margin.
    assert!(worst < 0.01, "single-precision scores off by {worst} dB");
    // And the margin leaves few bands to score again.
    assert!(rescored * 4 < bands_seen, "{rescored} of {bands_seen} bands within the margin");
}

#[test]
fn clipping_spares_noise_keeps_a_trains_timing_and_takes_its_strength_scatter() {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha12Rng;
    let mut rng = ChaCha12Rng::seed_from_u64(11);
    // Exponential noise (a narrow-band Gaussian's squared envelope): it
    // exceeds the ceiling with probability 2⁻²⁰, so 200 000 samples keep
    // all but at most a few (0.19 expected).
    let noise: Vec<f64> = (0..200_000).map(|_| -(1.0 - rng.random::<f64>()).ln()).collect();
    let mut clipped = noise.clone();
    assert!(clip_envelope(&mut clipped, &mut Vec::new()) <= 2);
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    assert!((mean(&clipped) / mean(&noise) - 1.0).abs() < 1e-5);
    // A periodic train of impacts whose strengths scatter tenfold, and one
    // shock 100 times the strongest: every peak is clipped to the same
    // ceiling (20 times the median, the noise's), so the train's strengths
    // no longer differ, and the samples between stay.
    let mut e: Vec<f64> = noise[..20_000].to_vec();
    for k in 0..100 {
        e[k * 200 + 7] = 50.0 * (1.0 + 9.0 * rng.random::<f64>());
    }
    e[12_345] = 50_000.0;
    let before = e.clone();
    let ceiling = CLIP_RATIO * crate::signal::quantile::kth_smallest(&[&before], before.len() / 2, &mut Vec::new());
    clip_envelope(&mut e, &mut Vec::new());
    assert!((0..100).all(|k| e[k * 200 + 7] == ceiling), "every impact at the ceiling {ceiling}");
    assert_eq!(e[12_345], ceiling);
    assert!(ceiling > 12.0 && ceiling < 16.0, "the ceiling is the noise's: {ceiling}");
    assert!((0..e.len()).filter(|&i| before[i] <= ceiling).all(|i| e[i] == before[i]));
}

#[test]
fn bands_apart_overlap_by_less_than_half_the_narrower() {
    assert!(apart((0, 10), (20, 30)));
    assert!(apart((0, 10), (6, 16)));
    assert!(!apart((0, 10), (4, 14)));
    assert!(!apart((0, 10), (0, 10)));
    // A narrow band inside a wide one is the same place.
    assert!(!apart((2, 4), (0, 100)));
    assert!(!apart((0, 100), (2, 4)));
}
