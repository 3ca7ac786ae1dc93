//! The SES without an accepted family's lines, in which a second fault is
//! looked for.
//!
//! A fault's pattern reaches beyond the lines its family measures: its
//! harmonics above the fifth, far modulation orders, and skirts that a
//! wandering rate spreads over many bins (harmonic h over ± h times the
//! fundamental's breadth). Left in the spectrum, these lines give another
//! family's comb and significance test evidence that is the first fault's.
//! So, before the second search, every place of the accepted family's
//! pattern that holds excess power is replaced by the local noise floor
//! over the extent of its skirt: from the peak outward while the power,
//! averaged over the line's breadth, stays above what noise reaches there.
//! That average also climbs over a neighbouring line, so the peaks another
//! family located as its own (sharp, and off the accepted pattern) are
//! given as bins to keep: a second fault's lines beside the first's dense
//! modulation orders (a ball's ±FTF about every BSF harmonic) stay.

use super::line::{LocatorScratch, SesView};
use super::locate::Family;

/// Modulation orders of the accepted family whose lines are taken out:
/// the orders a narrow load zone makes (as the comb search leaves out).
const ORDERS: i32 = 12;

/// Mean power over a breadth of w bins that noise alone exceeds rarely
/// (about 1 %), in units of the floor: the mean of w exponential bins has
/// a standard deviation of 1/√w.
fn skirt_level(w: usize) -> f64 {
    1.0 + 2.5 / (w as f64).sqrt()
}

/// `view`'s power with `fam`'s pattern replaced by the noise floor (see
/// the module docs), except at the bins `keep` (another family's own
/// peaks). `scratch` holds `view`'s floors.
pub(crate) fn without_family(view: &SesView, fam: &Family, keep: &[usize], scratch: &mut LocatorScratch) -> Vec<f64> {
    let p = view.power;
    let mut out = p.to_vec();
    let top = view.max_bin.min(p.len().saturating_sub(2));
    let f0 = fam.fundamental_hz;
    if !(f0.is_finite() && f0 > 0.0) || top < 4 {
        return out;
    }
    let df = view.df;
    let mut prefix = Vec::with_capacity(p.len() + 1);
    prefix.push(0.0);
    for &v in p {
        prefix.push(prefix.last().copied().unwrap_or(0.0) + v);
    }
    let mean = |a: usize, b: usize| (prefix[b + 1] - prefix[a]) / (b + 1 - a) as f64;
    // Breadth of harmonic h: h times the fundamental's, as the measured
    // harmonics show it (a phase wander broadens harmonic h h-fold).
    let breadth = fam
        .harmonics
        .iter()
        .enumerate()
        .filter(|(i, l)| l.significant() && fam.owns(*i))
        .map(|(i, l)| l.width_bins as f64 / (i + 1) as f64)
        .fold(0.0, f64::max);
    let fm = fam.modulation_hz.filter(|&m| m.is_finite() && m > 0.0 && m < f0);
    let orders = if fm.is_some() { ORDERS } else { 0 };
    let fm = fm.unwrap_or(0.0);
    let max_hz = top as f64 * df;
    let mut h = 1usize;
    while h as f64 * f0 - orders as f64 * fm <= max_hz {
        let half = ((breadth * h as f64).round() as usize).max(1);
        let w = 2 * half + 1;
        let level = skirt_level(w);
        for m in -orders..=orders {
            let c = h as f64 * f0 + m as f64 * fm;
            if c <= 2.0 * df || c >= max_hz {
                continue;
            }
            let r = 1 + (5e-4 * c / df).ceil() as usize;
            let Some(k) = view.best_near(c, r) else { continue };
            // A broad line's floor leaves the line out, as its measurement's does.
            let fl = view.floor_excluding(k, half + 2, scratch);
            let at = |j: usize| mean(j.saturating_sub(half).max(1), (j + half).min(top));
            if at(k) < level * fl {
                continue;
            }
            // The skirt: outward while the line's breadth still averages
            // above the level, never beyond a few breadths and the spread a
            // 3 % wander gives harmonic h.
            let reach = (4 * w).max((0.03 * c / df).ceil() as usize);
            let mut lo = k;
            while lo > 2 && k - lo < reach && at(lo - 1) >= level * fl {
                lo -= 1;
            }
            let mut hi = k;
            while hi < top && hi - k < reach && at(hi + 1) >= level * fl {
                hi += 1;
            }
            out[lo..=hi].fill(fl);
        }
        h += 1;
    }
    for &k in keep.iter().filter(|&&k| k < p.len()) {
        out[k] = p[k];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::signal::diagnosis::Fault;
    use crate::signal::line::Line;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha12Rng;
    use rustfft::num_complex::Complex;

    /// A noise SES (exponential bins of mean 1) with a broadened comb at
    /// 20 Hz (harmonic h over ± 2h bins) and a sharp line at 47 Hz.
    #[test]
    fn takes_out_the_family_and_its_skirts_only() {
        let df = 0.25;
        let n = 2049;
        let mut rng = ChaCha12Rng::seed_from_u64(7);
        let mut power: Vec<f64> = (0..n).map(|_| -(1.0 - rng.random::<f64>()).ln()).collect();
        for h in 1..=12usize {
            let k = (h as f64 * 20.0 / df) as usize;
            let half = 2 * h;
            for j in k - half..=k + half {
                power[j] += 40.0 / half as f64;
            }
        }
        let other = (47.0 / df) as usize;
        power[other] += 200.0;
        let complex: Vec<Complex<f64>> = power.iter().map(|&p| Complex::new(p.sqrt(), 0.0)).collect();
        let envelope = vec![0.0; 2 * (n - 1)];
        let view = SesView { complex: &complex, power: &power, envelope: &envelope, df, fs_env: 2.0 * (n - 1) as f64 * df, amp_scale: 1.0, max_bin: n - 2 };
        let line = |h: usize| Line {
            bin: (h as f64 * 20.0 / df) as usize,
            freq_hz: h as f64 * 20.0,
            amplitude: 1.0,
            snr_db: 20.0,
            excess_db: 10.0,
            var_hz2: 0.0,
            tracked: false,
            snr_total: 100.0,
            diffusion: f64::NAN,
            width_bins: 2 * h,
        };
        let fam = Family {
            harmonics: (1..=5).map(line).collect(),
            claimed_by: vec![None; 5],
            at_shaft: vec![false; 5],
            score: 50.0,
            line_score: 50.0,
            ..Family::unlocated(Fault::Outer, 20.0, "", None)
        };
        let mut scratch = LocatorScratch::default();
        let out = without_family(&view, &fam, &[], &mut scratch);
        // Every harmonic's skirt, the ones beyond those measured too, is at
        // the floor (from the eighth on, the skirts fill a quarter of the
        // floor's neighbourhood and raise the floor itself: a limit of the
        // median, left as it is).
        for h in [1usize, 3, 6, 7] {
            let k = (h as f64 * 20.0 / df) as usize;
            let left: f64 = out[k - 2 * h..=k + 2 * h].iter().sum::<f64>() / (4 * h + 1) as f64;
            assert!(left < 1.6, "harmonic {h}: mean {left:.2} left of {:.2}", 1.0 + 40.0 / (2 * h) as f64);
        }
        // The other line and the noise between the harmonics stay.
        assert_eq!(out[other], power[other]);
        let between = (30.0 / df) as usize;
        assert_eq!(out[between - 3..=between + 3], power[between - 3..=between + 3]);

        // A sharp line 1.5 Hz above the third harmonic joins its skirt and
        // goes with it, unless its bin is kept.
        let near = (61.5 / df) as usize;
        let mut power = power.clone();
        power[near] += 200.0;
        let complex: Vec<Complex<f64>> = power.iter().map(|&p| Complex::new(p.sqrt(), 0.0)).collect();
        let view = SesView { complex: &complex, power: &power, ..view };
        let mut scratch = LocatorScratch::default();
        let out = without_family(&view, &fam, &[], &mut scratch);
        assert!(out[near] < 3.0, "the neighbour is taken with the skirt: {:.1}", out[near]);
        let mut scratch = LocatorScratch::default();
        let kept = without_family(&view, &fam, &[near], &mut scratch);
        assert_eq!(kept[near], power[near]);
        let k3 = (60.0 / df) as usize;
        assert!(kept[k3 - 2..=k3 + 2].iter().all(|&v| v < 3.0), "the harmonic itself still goes");
    }
}
