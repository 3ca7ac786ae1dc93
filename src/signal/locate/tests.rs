//! The comb test of a family: weak combs show, single lines and noise do not.

use super::*;
use rand::{Rng, SeedableRng};
use rustfft::num_complex::Complex;

const DF: f64 = 0.25;
const F0: f64 = 20.0;

fn settings(false_alarm: f64) -> LocatorSettings {
    LocatorSettings { harmonics: 5, sidebands: 2, false_alarm, min_score: 6.0, min_second_score: 6.0, model_windows: false }
}

/// An outer-race family located in exponential noise of unit mean, with
/// `lines[h − 1]` added at harmonic h of 20 Hz.
fn family_in_noise(seed: u64, lines: &[f64], false_alarm: f64) -> Family {
    family_of(Fault::Outer, seed, lines, false_alarm)
}

/// As [`family_in_noise`], for `fault`'s family (its fundamental 20 Hz).
fn family_of(fault: Fault, seed: u64, lines: &[f64], false_alarm: f64) -> Family {
    family_at(fault, seed, F0, lines, false_alarm)
}

/// As [`family_of`], the lines at harmonic h of `rate` Hz (the window's
/// expected value still 20 Hz, ±15 %).
fn family_at(fault: Fault, seed: u64, rate: f64, lines: &[f64], false_alarm: f64) -> Family {
    let n = 4096;
    let mut rng = rand_chacha::ChaCha12Rng::seed_from_u64(seed);
    let mut power: Vec<f64> = (0..n).map(|_| -(1.0 - rng.random::<f64>()).ln()).collect();
    for (i, &a) in lines.iter().enumerate() {
        power[((i + 1) as f64 * rate / DF).round() as usize] += a;
    }
    let complex: Vec<Complex<f64>> = power.iter().map(|&p| Complex::new(p.sqrt(), 0.0)).collect();
    let envelope = vec![0.0; 2 * (n - 1)];
    let view = SesView { complex: &complex, power: &power, envelope: &envelope, df: DF, fs_env: 2.0 * (n - 1) as f64 * DF, amp_scale: 1.0, max_bin: n - 2 };
    let mut scratch = LocatorScratch::default();
    let mut terms = Vec::new();
    let mut fam = view.family(fault, &Window::relative(F0, 0.15), None, &settings(false_alarm), &mut scratch, &mut terms);
    super::super::diagnosis::score(std::slice::from_mut(&mut fam));
    fam
}

#[test]
fn a_comb_of_lines_each_short_of_significance_shows() {
    let fam = family_in_noise(1, &[8.0; 5], 1e-3);
    assert_eq!(fam.own_harmonics(), 0, "no line significant on its own: {:?}", fam.harmonics.iter().map(|l| l.excess_db).collect::<Vec<_>>());
    assert!(fam.comb_shows() && fam.present(), "comb {:.1} dB", fam.comb_excess_db());
    assert!((fam.fundamental_hz - F0).abs() < DF, "{}", fam.fundamental_hz);
    assert!(fam.score >= fam.comb_worth, "score {:.1}", fam.score);
}

#[test]
fn one_strong_line_is_not_a_comb() {
    let fam = family_in_noise(2, &[400.0], 1e-3);
    assert!(fam.harmonics[0].significant());
    assert!(!fam.comb_shows() && !fam.present(), "comb {:.1} dB", fam.comb_excess_db());
}

#[test]
fn noise_alone_shows_a_comb_no_more_often_than_alpha() {
    // The comb is tested at α over the window's candidates: on noise it
    // shows less often than α (at 10 %: 2 of 1000 spectra; tested at α
    // per candidate instead, 84 of 1000 would).
    for (alpha, most) in [(1e-3, 1), (0.1, 100)] {
        let shown = (0..1000).filter(|&seed| family_in_noise(100 + seed, &[], alpha).comb_shows()).count();
        assert!(shown <= most, "α {alpha}: {shown} of 1000 noise spectra show a comb");
        let balls = (0..1000).filter(|&seed| family_of(Fault::Ball, 5000 + seed, &[], alpha).comb_shows()).count();
        assert!(balls <= most, "α {alpha}: a ball's combs show in {balls} of 1000 noise spectra");
    }
}

#[test]
fn sharp_lines_show_in_the_narrow_comb_more_often_than_in_the_wide_one() {
    // A coherent train's lines sit in one bin: summed over the wide radius
    // (±3 bins here) each is diluted by six bins of noise (measured: the
    // wide comb alone shows in 25 of 200, the best of the three in 89).
    let (mut wide, mut best) = (0, 0);
    for seed in 0..200 {
        let fam = family_in_noise(1000 + seed, &[6.0; 5], 1e-3);
        wide += (fam.comb_variant_excess_db(&fam.comb, &|i| fam.owns(i), fam.comb_p) > 0.0) as usize;
        best += fam.comb_shows() as usize;
    }
    eprintln!("of 200 spectra, the wide comb alone shows in {wide}, the best of the three in {best}");
    assert!(best >= 60 && best >= 2 * wide, "of 200: wide comb alone {wide}, best of the three {best}");
}

#[test]
fn a_balls_strike_rate_comb_reaches_its_higher_harmonics() {
    // Lines at 2, 4, …, 10 × BSF: the combs over BSF's first five harmonics
    // hold two of them (one left out as the strongest), the strike-rate
    // comb all five (measured: 0 and 133 of 200 show).
    let lines: Vec<f64> = (1..=10).map(|h| if h % 2 == 0 { 7.0 } else { 0.0 }).collect();
    let (mut bsf_combs, mut best) = (0, 0);
    for seed in 0..200 {
        let fam = family_of(Fault::Ball, 3000 + seed, &lines, 1e-3);
        let own = |i: usize| fam.owns(i);
        let p = fam.comb_p / 4.0;
        bsf_combs += [&fam.comb, &fam.comb_narrow[0], &fam.comb_narrow[1]].iter().any(|c| fam.comb_variant_excess_db(c, &own, p) > 0.0) as usize;
        best += fam.comb_shows() as usize;
    }
    eprintln!("of 200 spectra, BSF's combs show in {bsf_combs}, the best with the strike-rate comb in {best}");
    assert!(best >= 80 && 2 * bsf_combs <= best, "of 200: BSF's combs {bsf_combs}, with the strike-rate comb {best}");
}

/// A train just beyond the window (17 % above the expected 20 Hz, the
/// window ±15 %) is not the family searched for, though the comb's best
/// candidate on the window's edge reaches its lines; inside (13 %) it is.
#[test]
fn a_train_beyond_the_window_is_not_the_family() {
    for seed in 0..20 {
        let outside = family_at(Fault::Outer, 300 + seed, 1.17 * F0, &[400.0; 5], 1e-3);
        assert!(!outside.present(), "seed {seed}: located at {:.3} Hz, score {:.1}", outside.fundamental_hz, outside.score);
        let inside = family_at(Fault::Outer, 300 + seed, 1.13 * F0, &[400.0; 5], 1e-3);
        assert!(inside.present() && (inside.fundamental_hz - 1.13 * F0).abs() < DF, "seed {seed}: {:.3} Hz", inside.fundamental_hz);
    }
}

/// Counting a comb's bins interval by interval gives each bin once, to the
/// first interval that reaches it, in ascending order within each: what
/// testing each bin against every earlier interval gives.
#[test]
fn counted_bins_give_each_bin_once_to_its_first_interval() {
    use super::CountedBins;
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut next = |n: u64| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed % n) as usize
    };
    for _ in 0..500 {
        let mut counted = CountedBins::default();
        let mut earlier: Vec<(usize, usize)> = Vec::new();
        for _ in 0..1 + next(40) {
            let lo = next(300);
            let hi = lo + next(30);
            let mut got = Vec::new();
            counted.add(lo, hi, |a, b| got.extend(a..=b));
            let want: Vec<usize> = (lo..=hi).filter(|&j| !earlier.iter().any(|&(a, b)| a <= j && j <= b)).collect();
            assert_eq!(got, want, "interval {lo}..={hi} after {earlier:?}");
            earlier.push((lo, hi));
        }
        assert!(counted.0.windows(2).all(|w| w[0].1 + 1 < w[1].0), "disjoint, apart and ascending: {:?}", counted.0);
    }
}
