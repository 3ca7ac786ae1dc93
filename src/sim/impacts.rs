//! Impacts of balls with defects, found at every step: the entry of a
//! contact into a pit, the first touch of its exit edge (the impact, timed by
//! interpolating the edge's interference through zero), and the peak force.
//! Their spacing is the quantity behind the literature's '1–2 % slip'.

use serde::Serialize;

use crate::model::probe::{DefectProbe, Probe};

/// One impact of a ball with a defect's exit edge.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Impact {
    /// 1-based ball number.
    pub ball: usize,
    /// "inner" or "outer": the race of the contact that hit.
    pub race: &'static str,
    pub defect: usize,
    pub entry_time_s: f64,
    /// First touch of the exit edge.
    pub time_s: f64,
    pub peak_force_n: f64,
    pub peak_time_s: f64,
    /// Where the contact ray was in the pit at first touch: −1 entry, +1 exit edge.
    pub progress_at_impact: f64,
}

/// Spacing of successive impacts on one defect.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct SpacingStats {
    pub defect: usize,
    pub impacts: usize,
    pub mean_spacing_s: f64,
    /// Standard deviation as a percentage of the mean.
    pub spacing_std_percent: f64,
    /// 1 / mean spacing.
    pub impact_rate_hz: f64,
    pub mean_peak_force_n: f64,
    pub max_peak_force_n: f64,
    /// The same ball's successive impacts (≈ the period of its orbit relative to the defect).
    pub same_ball_mean_spacing_s: f64,
    pub same_ball_spacing_std_percent: f64,
    /// The period of one ball's strikes on one race when a strike may be
    /// skipped: the gaps, each divided by the whole number of periods it
    /// spans, averaged (`strike_period`). A spalled ball's is its spin period
    /// relative to the cage (1 / BSF), whatever strikes its spall misses.
    pub same_ball_period_s: f64,
    /// Standard deviation of those per-period gaps, as a percentage of the period.
    pub same_ball_period_std_percent: f64,
}

/// The period of a train some of whose events are missing: the shortest
/// recurring gap (the 20th percentile, so that at least one gap in five must
/// be a single period) refined over every gap as gap / round(gap / period).
/// Returns (period, standard deviation of the per-period gaps).
pub fn strike_period(gaps: &[f64]) -> (f64, f64) {
    let mut sorted: Vec<f64> = gaps.iter().copied().filter(|g| g.is_finite() && *g > 0.0).collect();
    if sorted.len() < 2 {
        return (f64::NAN, f64::NAN);
    }
    sorted.sort_by(f64::total_cmp);
    let shortest = sorted[(sorted.len() - 1) / 5];
    let per: Vec<f64> = sorted.iter().map(|g| g / (g / shortest).round().max(1.0)).collect();
    mean_std(&per)
}

#[derive(Clone, Debug, Default)]
struct Open {
    defect: Option<usize>,
    entry: f64,
    last_overlap: f64,
    impact: Option<(f64, f64)>,
    peak: (f64, f64),
}

/// Tracks every (ball, race) contact's passage through pits.
#[derive(Clone, Debug)]
pub struct Tracker {
    open: Vec<[Open; 2]>,
    pub impacts: Vec<Impact>,
    /// Only impacts whose first touch is at or after this time are kept.
    pub from_time: f64,
}

impl Tracker {
    pub fn new(balls: usize, from_time: f64) -> Self {
        Self { open: vec![Default::default(); balls], impacts: Vec::new(), from_time }
    }

    /// Feeds the probe of the state at time `t` (step `h`).
    pub fn observe(&mut self, t: f64, h: f64, probe: &Probe<f64>) {
        for (j, b) in probe.balls.iter().enumerate() {
            for (k, (dp, race)) in [(&b.inner_defect, "inner"), (&b.outer_defect, "outer")].into_iter().enumerate() {
                self.step(j, k, race, t, h, dp);
            }
        }
    }

    fn step(&mut self, j: usize, k: usize, race: &'static str, t: f64, h: f64, dp: &DefectProbe<f64>) {
        let o = &mut self.open[j][k];
        let now = (dp.defect >= 0).then_some(dp.defect as usize);
        if o.defect.is_some() && now != o.defect {
            // The contact left the pit: close the passage.
            if let Some((time, progress)) = o.impact {
                if time >= self.from_time {
                    self.impacts.push(Impact {
                        ball: j + 1,
                        race,
                        defect: o.defect.unwrap(),
                        entry_time_s: o.entry,
                        time_s: time,
                        peak_force_n: o.peak.0,
                        peak_time_s: o.peak.1,
                        progress_at_impact: progress,
                    });
                }
            }
            *o = Open::default();
        }
        let Some(d) = now else { return };
        if o.defect.is_none() {
            *o = Open { defect: Some(d), entry: t, last_overlap: dp.exit_overlap, impact: None, peak: (0.0, t) };
        } else if o.impact.is_none() && o.last_overlap <= 0.0 && dp.exit_overlap > 0.0 {
            let frac = -o.last_overlap / (dp.exit_overlap - o.last_overlap);
            o.impact = Some((t - h + frac * h, dp.progress));
        }
        o.last_overlap = dp.exit_overlap;
        if dp.exit_load > o.peak.0 {
            o.peak = (dp.exit_load, t);
        }
    }

    /// Spacing statistics per defect, over impacts sorted in time.
    pub fn stats(&self, defects: usize) -> Vec<SpacingStats> {
        spacing_stats(&self.impacts, defects)
    }
}

/// Spacing statistics per defect of a list of impacts.
pub fn spacing_stats(impacts: &[Impact], defects: usize) -> Vec<SpacingStats> {
    {
        (0..defects)
            .filter_map(|d| {
                let mut hits: Vec<&Impact> = impacts.iter().filter(|i| i.defect == d).collect();
                if hits.len() < 3 {
                    return None;
                }
                hits.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
                let gaps: Vec<f64> = hits.windows(2).map(|w| w[1].time_s - w[0].time_s).collect();
                let (m, sd) = mean_std(&gaps);
                let mut same = Vec::new();
                let balls = hits.iter().map(|i| i.ball).max().unwrap_or(0);
                for b in 1..=balls {
                    for race in ["inner", "outer"] {
                        let t: Vec<f64> = hits.iter().filter(|i| i.ball == b && i.race == race).map(|i| i.time_s).collect();
                        same.extend(t.windows(2).map(|w| w[1] - w[0]));
                    }
                }
                let (sm, ssd) = mean_std(&same);
                let (period, period_sd) = strike_period(&same);
                let peaks: Vec<f64> = hits.iter().map(|i| i.peak_force_n).collect();
                Some(SpacingStats {
                    defect: d,
                    impacts: hits.len(),
                    mean_spacing_s: m,
                    spacing_std_percent: 100.0 * sd / m,
                    impact_rate_hz: 1.0 / m,
                    mean_peak_force_n: mean_std(&peaks).0,
                    max_peak_force_n: peaks.iter().cloned().fold(0.0, f64::max),
                    same_ball_mean_spacing_s: sm,
                    same_ball_spacing_std_percent: if same.len() > 1 { 100.0 * ssd / sm } else { f64::NAN },
                    same_ball_period_s: period,
                    same_ball_period_std_percent: 100.0 * period_sd / period,
                })
            })
            .collect()
    }
}

fn mean_std(v: &[f64]) -> (f64, f64) {
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let m = v.iter().sum::<f64>() / v.len() as f64;
    let var = v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (v.len().max(2) - 1) as f64;
    (m, var.sqrt())
}

#[cfg(test)]
mod tests {
    use super::strike_period;

    /// A train with a third of its events missing, singly and in runs, and
    /// 1 % timing jitter: the period comes back, not the mean gap.
    #[test]
    fn the_strike_period_survives_missing_strikes() {
        let period = 2.452e-3;
        let mut times = Vec::new();
        let mut state = 7u64;
        for k in 0..120 {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let u = (state >> 11) as f64 / (1u64 << 53) as f64;
            // Missing: every event in 30..40, and one in three elsewhere.
            if (30..40).contains(&k) || u < 0.33 {
                continue;
            }
            times.push(k as f64 * period + 0.01 * period * (2.0 * u - 1.0));
        }
        let gaps: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
        let mean_gap = gaps.iter().sum::<f64>() / gaps.len() as f64;
        let (p, sd) = strike_period(&gaps);
        assert!((p / period - 1.0).abs() < 2e-3, "period {p} against {period}");
        assert!(sd / p < 0.02, "spread {sd}");
        assert!(mean_gap / period > 1.4, "the test's train must skip strikes ({mean_gap})");
        // No skips: the mean gap itself.
        let regular = vec![1.0e-3; 10];
        assert!((strike_period(&regular).0 - 1.0e-3).abs() < 1e-15);
        assert!(strike_period(&[1.0]).0.is_nan());
    }
}
