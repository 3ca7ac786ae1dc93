//! Lines that mirror each other about an accepted outer race's harmonic
//! are its modulation sidebands.
//!
//! A train whose impacts are amplitude-modulated puts line pairs
//! h·f₀ ± m about its harmonics, at whatever rates modulate it: the shaft
//! and the cage, which the patterns know, but also rates no pattern
//! predicts (in simulated bearings, sidebands at ±103.9 Hz about an outer
//! race's 1534.4 Hz lines at 15,000 r/min, beside the cage's 109.6 Hz). One
//! line of such a pair, taken for another family's harmonic, makes a
//! second fault that is not there. So a line of another family whose
//! mirror image about the accepted family's nearest harmonic is a
//! significant line too is the accepted family's. A second fault's own
//! line has no such image, unless another line lies there by chance.
//!
//! Applied beside an accepted outer race only: an inner race's shaft
//! orders and a ball's cage orders are in their patterns already, and
//! beside them the rule took second faults' lines (docs/envelope.md,
//! Simulated cases).

use super::diagnosis::{explains_hz, pattern_tolerance, Fault};
use super::line::{Line, LocatorScratch, SesView};
use super::locate::{Family, LocatorSettings};

/// Whether `l` (a line of `other`) and its mirror image about `first`'s
/// nearest harmonic are both significant lines of `view` (each searched
/// within the pattern's tolerance), `l` lying off that harmonic and the
/// image off `other`'s own pattern.
pub(crate) fn mirrored(view: &SesView, first: &Family, other: &Family, l: &Line, s: &LocatorSettings, scratch: &mut LocatorScratch) -> bool {
    let f0 = first.fundamental_hz;
    if first.fault != Fault::Outer || !(f0.is_finite() && f0 > 0.0) {
        return false;
    }
    let tol = pattern_tolerance(l, view.df);
    let h = (l.freq_hz / f0).round();
    let d = l.freq_hz - h * f0;
    if h < 1.0 || d.abs() <= tol {
        return false;
    }
    // An image on the other family's own pattern makes the pair its own.
    if explains_hz(other, h * f0 - d, tol, 4) {
        return false;
    }
    let r = (tol / view.df).ceil() as usize;
    let measured = |centre: f64, scratch: &mut LocatorScratch| view.best_near(centre, r).map(|k| view.measure(k, 2 * r + 1, s.false_alarm, scratch));
    let (Some(line), Some(image)) = (measured(l.freq_hz, scratch), measured(h * f0 - d, scratch)) else { return false };
    line.significant() && image.significant()
}

/// Marks `fam`'s harmonics that [`mirrored`] finds `first`'s, and scores it again.
pub(crate) fn claim_mirrored(view: &SesView, first: &Family, fam: &mut Family, s: &LocatorSettings, scratch: &mut LocatorScratch) {
    for i in 0..fam.harmonics.len() {
        if fam.claimed_by[i].is_none() && mirrored(view, first, fam, &fam.harmonics[i], s, scratch) {
            fam.claimed_by[i] = Some(first.fault);
        }
    }
    super::diagnosis::score(std::slice::from_mut(fam));
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha12Rng;
    use rustfft::num_complex::Complex;

    fn line(freq_hz: f64, df: f64) -> Line {
        Line { bin: (freq_hz / df).round() as usize, freq_hz, amplitude: 1.0, snr_db: 20.0, excess_db: 10.0, var_hz2: 0.0, tracked: false, snr_total: 100.0, diffusion: f64::NAN, width_bins: 1 }
    }

    /// An outer-race train at 100 Hz modulated at 13 Hz (no pattern's
    /// rate): another family's line at 87 Hz, whose image 113 Hz is a line
    /// too, is the train's; a line at 71 Hz, whose image 129 Hz is noise, is
    /// not, nor a line whose image lies on the other family's own pattern.
    #[test]
    fn a_line_mirrored_about_the_accepted_harmonic_is_its_sideband() {
        let df = 0.25;
        let n = 4001;
        let mut rng = ChaCha12Rng::seed_from_u64(3);
        let mut power: Vec<f64> = (0..n).map(|_| -(1.0 - rng.random::<f64>()).ln()).collect();
        for f in [100.0, 200.0, 300.0, 87.0, 113.0, 187.0, 213.0, 71.0] {
            power[(f / df) as usize] += 400.0;
        }
        let complex: Vec<Complex<f64>> = power.iter().map(|&p| Complex::new(p.sqrt(), 0.0)).collect();
        let envelope = vec![0.0; 2 * (n - 1)];
        let view = SesView { complex: &complex, power: &power, envelope: &envelope, df, fs_env: 2.0 * (n - 1) as f64 * df, amp_scale: 1.0, max_bin: n - 2 };
        let outer = Family {
            harmonics: (1..=3).map(|h| line(100.0 * h as f64, df)).collect(),
            claimed_by: vec![None; 3],
            at_shaft: vec![false; 3],
            fundamental_hz: 100.0,
            ..Family::unlocated(Fault::Outer, 100.0, "", None)
        };
        let ball = Family {
            harmonics: vec![line(43.5, df), line(87.0, df), line(71.0 * 2.0, df)],
            claimed_by: vec![None; 3],
            at_shaft: vec![false; 3],
            fundamental_hz: 43.5,
            ..Family::unlocated(Fault::Ball, 43.5, "FTF", Some(5.0))
        };
        let s = LocatorSettings { harmonics: 5, sidebands: 2, false_alarm: 1e-3, min_score: 6.0, min_second_score: 6.0, model_windows: false };
        let mut scratch = LocatorScratch::default();
        assert!(mirrored(&view, &outer, &ball, &line(87.0, df), &s, &mut scratch));
        assert!(!mirrored(&view, &outer, &ball, &line(71.0, df), &s, &mut scratch), "its image is noise");
        // 187 Hz mirrors 213 Hz about 200 Hz; for a ball at 42.6 Hz, whose
        // fifth harmonic 213 Hz is, the pair is the ball's.
        let ball_213 = Family { fundamental_hz: 42.6, ..ball.clone() };
        assert!(!mirrored(&view, &outer, &ball_213, &line(187.0, df), &s, &mut scratch));
        assert!(mirrored(&view, &outer, &ball, &line(187.0, df), &s, &mut scratch));
        // Only an outer race's pairs: an inner race's and a ball's
        // modulations are in their patterns already.
        assert!(!mirrored(&view, &Family { fault: Fault::Inner, ..outer.clone() }, &ball, &line(87.0, df), &s, &mut scratch));
        let mut fam = ball;
        claim_mirrored(&view, &outer, &mut fam, &s, &mut scratch);
        assert_eq!(fam.claimed_by, vec![None, Some(Fault::Outer), None]);
    }
}
