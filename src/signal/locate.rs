//! Locating each fault's family of lines in the squared envelope spectrum:
//! the fundamental that the comb of its harmonics (and, for a modulated
//! family, its sidebands) shows best in the search window, the harmonics
//! and sidebands measured around it ([`super::line`]), and its frequency
//! refined by the phase tracker ([`super::tracker`]); also single lines (FTF,
//! shaft) and, without a bearing, the strongest lines.
//!
//! For a sharp line the harmonics carry h times the phase information, so
//! consistent harmonics are combined with the fundamental, weighted by the
//! inverse of their predicted variance.

use super::diagnosis::Fault;
use super::line::{Line, LocatorScratch, SesView};
#[cfg(doc)]
use super::rangemax::SlidingArgmax;
use super::rounding::{ceil_div, ceil_usize, round_div};
use super::search::Window;

mod family;
pub(crate) use family::Family;

/// Settings of the locator (from `EnvelopeConfig`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct LocatorSettings {
    pub harmonics: usize,
    pub sidebands: usize,
    pub false_alarm: f64,
    pub min_score: f64,
    pub min_second_score: f64,
    /// The windows are the model's, a few bins wide: a harmonic off the
    /// settled fundamental's pattern is not the train searched for.
    pub model_windows: bool,
}

/// Bins either side of h × a located fundamental where harmonic h is
/// measured (a bin or so, and 0.2 % for jitter).
fn line_radius(expected: f64, df: f64) -> usize {
    2 + ceil_usize(0.002 * expected / df)
}

/// Bins either side of a comb harmonic's centre searched for its line
/// (±0.2 %), from the product with `inv_df` = 1/df, rounded exactly as the
/// quotient is (see `rounding`).
fn comb_radius(centre: f64, df: f64, inv_df: f64) -> usize {
    1 + ceil_div(0.002 * centre, df, inv_df)
}

impl<'a> SesView<'a> {
    /// The comb's terms of every candidate `lo + i·step`, i = 0..=steps, in
    /// `out` (`count + 2` per candidate): the dB above the floor of the
    /// strongest bin near each harmonic 1..=count, then of the sidebands
    /// f0 ∓ `modulation_hz` of a modulated family (NaN: no bin there, or no
    /// sideband). Term by term along the candidates, so that each term's
    /// windows slide ([`SlidingArgmax`]).
    fn comb_terms(&self, lo: f64, step: f64, steps: usize, count: usize, modulation_hz: Option<f64>, scratch: &mut LocatorScratch, out: &mut Vec<f64>) {
        let stride = count + 2;
        out.clear();
        out.resize((steps + 1) * stride, f64::NAN);
        let fm = modulation_hz.filter(|&fm| fm > 0.0);
        // The bin from the product with 1/df, rounded exactly as the
        // quotient is (see `rounding`).
        let (df, inv_df) = (self.df, 1.0 / self.df);
        for t in 0..stride {
            if t >= count && fm.is_none() {
                continue;
            }
            scratch.sliding_max.reset();
            for i in 0..=steps {
                let f0 = lo + i as f64 * step;
                let centre = match fm {
                    _ if t < count => (t + 1) as f64 * f0,
                    Some(fm) if f0 > fm => {
                        if t == count {
                            f0 - fm
                        } else {
                            f0 + fm
                        }
                    }
                    _ => continue,
                };
                let (c, r) = (round_div(centre, df, inv_df), comb_radius(centre, df, inv_df));
                if let Some(k) = self.best_near_sliding(c, r, scratch) {
                    out[i * stride + t] = self.db_over_floor(k, scratch);
                }
            }
        }
    }

    /// How well the harmonics of `f0` stand out, from its comb terms: Σ over
    /// harmonics 1..=count of the dB above the floor (0 for bins below it),
    /// plus, for a modulated family, the weaker of the two sidebands
    /// ±`modulation_hz`. A carrier beats its own sidebands here: their
    /// harmonics are higher-order sidebands, and only the carrier has strong
    /// lines on both sides.
    fn comb(&self, f0: f64, count: usize, modulation_hz: Option<f64>, terms: &[f64]) -> f64 {
        let db_at = |term: f64| (!term.is_nan()).then_some(term);
        let mut total = 0.0;
        for h in 1..=count {
            let Some(db) = db_at(terms[h - 1]) else { break };
            total += db;
        }
        if modulation_hz.is_some_and(|fm| fm > 0.0 && f0 > fm) {
            let lower = db_at(terms[count]).unwrap_or(0.0);
            let upper = db_at(terms[count + 1]).unwrap_or(0.0);
            total += lower.min(upper);
        }
        total
    }

    /// The candidate fundamentals of a family's window (clipped to the
    /// spectrum) and their step; `None` if nothing of it is in the spectrum.
    fn candidates(&self, window: &Window) -> Option<(f64, f64, usize)> {
        let lo = window.lo_hz.max(2.0 * self.df);
        let hi = window.hi_hz.min((self.max_bin.saturating_sub(2)) as f64 * self.df);
        if hi < lo {
            return None;
        }
        let step = 0.5 * self.df;
        Some((lo, hi, ((hi - lo) / step).floor() as usize))
    }

    /// Locates one family (outer, inner or ball) whose fundamental lies in
    /// `window`; `terms` is the buffer for every candidate's comb terms.
    pub fn family(
        &self,
        fault: Fault,
        window: &Window,
        modulation: Option<(&'static str, f64, usize)>,
        s: &LocatorSettings,
        scratch: &mut LocatorScratch,
        terms: &mut Vec<f64>,
    ) -> Family {
        terms.clear();
        let choice = self.choose(fault, window, modulation.map(|m| m.1), terms, scratch);
        self.measure_family(fault, window, modulation, choice, s, scratch)
    }

    /// `plain` (located in this view) located again in the spectrum order-
    /// tracked on its reference line ([`super::order`]): the stronger of
    /// its first two harmonics (2 × BSF for balls), whose breadth sets how
    /// fast the phase is followed. The reference keeps its measure from this
    /// view, since tracking makes it coherent whatever it holds; the search
    /// counts the positions of `window` as here. `without`: an accepted
    /// family whose pattern is taken out first. `None`: no significant
    /// reference, or not trackable.
    /// Leaves `scratch` reset (its floors are of whichever view came last).
    pub fn family_tracked(
        &self,
        plain: &Family,
        window: &Window,
        modulation: Option<(&'static str, f64, usize)>,
        without: Option<&Family>,
        s: &LocatorSettings,
        scratch: &mut LocatorScratch,
    ) -> Option<Family> {
        let ri = if plain.fault == Fault::Ball {
            1
        } else {
            (0..plain.harmonics.len().min(2)).max_by(|&a, &b| plain.harmonics[a].excess_db.total_cmp(&plain.harmonics[b].excess_db))?
        };
        // Only a line that shows already gives a phase to follow (a noise
        // bin's phase is noise, and the envelope resampled on it smears every
        // other line of the record), only a line of the family's own (not on
        // a shaft harmonic), and only a broad one: a line within a bin or
        // so of its peak has no wander to follow.
        let reference = *plain.harmonics.get(ri).filter(|l| l.significant() && l.width_bins > 1 && plain.owns(ri))?;
        let order = ri + 1;
        let f0 = reference.freq_hz / order as f64;
        let spacing = modulation.map_or(f0, |m| m.1.min(f0));
        let breadth = (reference.width_bins as f64 + 0.5) * self.df;
        let mut order_scratch = std::mem::take(&mut scratch.order);
        let resampled = self.order_tracked(reference.freq_hz, breadth, spacing, &mut order_scratch);
        let Some(r) = resampled else {
            scratch.order = order_scratch;
            return None;
        };
        let view = SesView { complex: &r.complex, power: &r.power, envelope: &r.envelope, ..*self };
        scratch.reset();
        // Beside an accepted family, that family's pattern is taken out of
        // the resampled spectrum too, as out of the record's.
        let notched = without.map(|first| super::notch::without_family(&view, first, &[], scratch));
        let view = SesView { power: notched.as_deref().unwrap_or(&r.power), ..view };
        scratch.reset();
        let choice = view.best_near(r.reference_hz, 1).map(|k| (order, k));
        let mut fam = view.measure_family(plain.fault, window, modulation, choice, s, scratch);
        scratch.reset();
        if fam.harmonics.len() > ri {
            fam.harmonics[ri] = reference;
        }
        fam.order_tracked = true;
        order_scratch.recycle(r);
        scratch.order = order_scratch;
        Some(fam)
    }

    /// The defining line (order, bin) of the family in `window`: the
    /// fundamental with the best comb, then its fundamental's or second
    /// harmonic's bin.
    fn choose(&self, fault: Fault, window: &Window, f_mod: Option<f64>, terms: &mut Vec<f64>, scratch: &mut LocatorScratch) -> Option<(usize, usize)> {
        // The comb of every candidate fundamental in the window (half-bin
        // steps), so that a train whose fundamental is buried but whose
        // harmonics show is found, and a sideband stronger than its carrier,
        // or a stray line, is not taken for it.
        let comb_harmonics = if fault == Fault::Ball { 4 } else { 3 };
        let (lo, _, steps) = self.candidates(window)?;
        let step = 0.5 * self.df;
        let stride = comb_harmonics + 2;
        // The floors these combs read, in one sweep along each term's bins.
        let top = lo + steps as f64 * step;
        let inv_df = 1.0 / self.df;
        let sweep = |a: f64, b: f64, scratch: &mut LocatorScratch| {
            let (ka, kb) = ((a / self.df).floor() as usize, (b / self.df).ceil() as usize);
            self.prefill_floors(ka.saturating_sub(comb_radius(a, self.df, inv_df)), kb + comb_radius(b, self.df, inv_df), scratch);
        };
        for h in 1..=comb_harmonics {
            sweep(h as f64 * lo, h as f64 * top, scratch);
        }
        if let Some(fm) = f_mod.filter(|&fm| fm > 0.0) {
            sweep((lo - fm).max(0.0), (top - fm).max(0.0), scratch);
            sweep(lo + fm, top + fm, scratch);
        }
        self.comb_terms(lo, step, steps, comb_harmonics, f_mod, scratch, terms);
        let mut best: Option<(f64, f64)> = None;
        for (i, t) in terms.chunks_exact(stride).enumerate() {
            let f0 = lo + i as f64 * step;
            let c = self.comb(f0, comb_harmonics, f_mod, t);
            if best.is_none_or(|b| c > b.0) {
                best = Some((c, f0));
            }
        }
        let (_, coarse) = best?;
        // The defining line: the fundamental or, when stronger, the second
        // harmonic (a weak fundamental; 2 × BSF for balls), refined.
        let mut defining: Option<(usize, usize, f64)> = None; // (order, bin, P/floor)
        for order in [1usize, 2] {
            let r = 1 + (0.5 * order as f64).ceil() as usize;
            if let Some(k) = self.best_near(order as f64 * coarse, r) {
                let v = self.power[k] / self.floor(k, scratch);
                if defining.is_none_or(|d| v > d.2) {
                    defining = Some((order, k, v));
                }
            }
        }
        defining.map(|(order, k, _)| (order, k))
    }

    /// The family measured from its defining line (`None`: no family: no
    /// lines): harmonics, the fundamental refined, sidebands.
    fn measure_family(
        &self,
        fault: Fault,
        window: &Window,
        modulation: Option<(&'static str, f64, usize)>,
        choice: Option<(usize, usize)>,
        s: &LocatorSettings,
        scratch: &mut LocatorScratch,
    ) -> Family {
        let mut family = Family::unlocated(fault, window.expected_hz, modulation.map(|m| m.0).unwrap_or(""), modulation.map(|m| m.1));
        let (Some((order, k)), Some((lo, hi, _))) = (choice, self.candidates(window)) else { return family };
        let f_mod = modulation.map(|m| m.1);
        let window_bins = ((hi - lo) / self.df).ceil() as usize + 1;
        let duration = self.envelope.len() as f64 / self.fs_env;
        let max_hz = self.max_bin as f64 * self.df;
        let f_cand = (k as f64 + self.candan(k)) * self.df / order as f64;
        let spacing = f_mod.map_or(f_cand, |fm| fm.min(f_cand));
        // Harmonic h (≠ the defining one) near `expected`: within r bins of it
        // (a bin or so and 0.2 % for jitter), its significance over the
        // positions searched (the window's, for the first two).
        let radius = |expected: f64| line_radius(expected, self.df);
        let searched = |h: usize, r: usize| if h <= 2 { window_bins * h } else { 2 * r + 1 };
        for h in 1..=s.harmonics {
            if h == order {
                family.harmonics.push(self.measure(k, window_bins * order, s.false_alarm, scratch));
                continue;
            }
            let expected = h as f64 * f_cand;
            if expected >= max_hz {
                break;
            }
            let r = radius(expected);
            let Some(kh) = self.best_near(expected, r) else { break };
            family.harmonics.push(self.measure(kh, searched(h, r), s.false_alarm, scratch));
        }
        // Reference: the stronger of the first two harmonics (balls and weak
        // fundamentals show 2× best); tracked, it gives the phase diffusion.
        let reference = (0..family.harmonics.len().min(2))
            .filter(|&i| family.harmonics[i].significant())
            .max_by(|&a, &b| family.harmonics[a].snr_total.total_cmp(&family.harmonics[b].snr_total));
        let mut f0 = f_cand;
        let (mut num, mut den) = (0.0, 0.0);
        if let Some(ri) = reference {
            let hr = (ri + 1) as f64;
            let line = self.track(family.harmonics[ri], spacing, None, scratch);
            family.harmonics[ri] = line;
            f0 = line.freq_hz / hr;
            let base_var = line.var_hz2 / (hr * hr);
            if line.tracked {
                num = f0 / base_var;
                den = 1.0 / base_var;
                // Inverse-variance combination of the consistent harmonics:
                // tracked ones, and, while the train is coherent at that
                // harmonic (phase walk h²·2DT < 1 rad²), Candan's estimate
                // with its Cramér–Rao variance.
                let walk = 2.0 * line.diffusion / (hr * hr) * duration;
                for i in 0..family.harmonics.len() {
                    if i == ri || !family.harmonics[i].significant() {
                        continue;
                    }
                    let hf = (i + 1) as f64;
                    let l = self.track(family.harmonics[i], spacing, Some(line.diffusion * (hf / hr).powi(2)), scratch);
                    family.harmonics[i] = l;
                    let estimate = if l.tracked {
                        Some((l.freq_hz / hf, l.var_hz2 / (hf * hf)))
                    } else if hf * hf * walk < 1.0 && l.snr_total > 0.0 {
                        let var = 6.0 / ((std::f64::consts::TAU * duration).powi(2) * l.snr_total);
                        Some((l.freq_hz / hf, var / (hf * hf)))
                    } else {
                        None
                    };
                    if let Some((fh, vh)) = estimate {
                        if (fh - f0).abs() <= 3.0 * (base_var + vh).sqrt() {
                            num += fh / vh;
                            den += 1.0 / vh;
                        }
                    }
                }
            }
        }
        if den > 0.0 {
            f0 = num / den;
        }
        family.fundamental_hz = f0;
        // A fundamental refined out of its window (a defining line at the
        // window's edge, tracked onto a stronger line beside it, or the
        // comb's best candidate on the edge, climbing towards a line beyond
        // it) is not the line searched for: the family is absent. The
        // kinematic windows already hold the slip a fault's rate can have.
        if !window.contains(f0) {
            family.harmonics.clear();
            return family;
        }
        // The harmonics on the pattern of the fundamental settled: one found
        // near h × the first candidate but farther than its tolerance from
        // h × f0 was not a line of this train (three lines within a few bins
        // of a harmonic series at 10 Hz resolution need not be one), and is
        // measured again where the train's harmonic is.
        for i in (0..family.harmonics.len()).filter(|&i| s.model_windows && Some(i) != reference) {
            let expected = (i + 1) as f64 * f0;
            let r = radius(expected);
            if (family.harmonics[i].freq_hz - expected).abs() <= r as f64 * self.df {
                continue;
            }
            let Some(kh) = self.best_near(expected, r) else { continue };
            family.harmonics[i] = self.measure(kh, searched(i + 1, r), s.false_alarm, scratch);
        }
        family.claimed_by = vec![None; family.harmonics.len()];
        family.at_shaft = vec![false; family.harmonics.len()];
        let comb_count = family.harmonics.len();
        family.comb = self.comb_energies(f0, comb_count, f_mod, s.sidebands, None, scratch);
        family.comb_narrow = [
            self.comb_energies(f0, comb_count, f_mod, s.sidebands, Some(1), scratch),
            if f_mod.is_some_and(|fm| fm > 0.0) && s.sidebands > 0 { self.comb_energies(f0, comb_count, None, 0, Some(1), scratch) } else { Vec::new() },
        ];
        if fault == Fault::Ball {
            family.comb_strikes = self.comb_energies(2.0 * f0, s.harmonics, f_mod, s.sidebands, Some(1), scratch);
            family.strikes_taken = vec![false; family.comb_strikes.len()];
        }
        // The comb was searched at half-bin steps over the window.
        family.comb_p = s.false_alarm / (2 * window_bins) as f64;
        family.comb_worth = s.min_score;

        if let Some((_, f_mod, r)) = modulation {
            for (hi, carrier) in family.harmonics.iter().enumerate().take(3) {
                if !carrier.significant() {
                    continue;
                }
                let h = hi as u32 + 1;
                for m in 1..=s.sidebands as i32 {
                    for sign in [-1, 1] {
                        let order = sign * m;
                        let centre = h as f64 * f0 + order as f64 * f_mod;
                        if centre <= 2.0 * self.df {
                            continue;
                        }
                        // A sideband is a peak of its own: a window's highest bin on the
                        // rising skirt of a stronger line beside it (a carrier a few bins
                        // away in a short record) is that line, not a sideband.
                        if let Some(k) = self.best_near(centre, r).filter(|&k| self.power[k] >= self.power[k - 1] && self.power[k] >= self.power[k + 1]) {
                            let line = self.measure(k, 2 * r + 1, s.false_alarm, scratch);
                            family.sidebands.push((h, order, line, h as f64 * family.expected_hz + order as f64 * f_mod));
                        }
                    }
                }
            }
        }
        family.side_claimed = vec![None; family.sidebands.len()];
        family
    }

    /// [`Family::comb`] of harmonics 1..=`count` of `f0`: the power over
    /// the floor of every bin within [`line_radius`] of each harmonic and,
    /// with a modulation, of its ±1…±`orders` orders; a bin counted once,
    /// for the lowest harmonic reaching it.
    fn comb_energies(&self, f0: f64, count: usize, f_mod: Option<f64>, orders: usize, radius: Option<usize>, scratch: &mut LocatorScratch) -> Vec<(f64, usize)> {
        let hi_lim = self.max_bin.min(self.power.len() - 1);
        let fm = f_mod.filter(|&fm| fm > 0.0);
        let orders = if fm.is_some() { orders as i32 } else { 0 };
        // The bins already summed, as disjoint intervals in ascending order.
        let mut counted = CountedBins::default();
        (1..=count)
            .map(|h| {
                let (mut energy, mut bins) = (0.0, 0);
                for m in -orders..=orders {
                    let centre = h as f64 * f0 + m as f64 * fm.unwrap_or(0.0);
                    let k = (centre / self.df).round() as usize;
                    if centre <= 2.0 * self.df || k > hi_lim {
                        continue;
                    }
                    let (floor, r) = (self.floor(k, scratch), radius.unwrap_or_else(|| line_radius(centre, self.df)));
                    let (lo, hi) = (k.saturating_sub(r).max(1), (k + r).min(hi_lim));
                    counted.add(lo, hi, |a, b| {
                        for p in &self.power[a..=b] {
                            energy += p / floor;
                        }
                        bins += b - a + 1;
                    });
                }
                (energy, bins)
            })
            .collect()
    }

    /// Locates a single line (FTF, shaft) in `window`.
    pub fn single(&self, window: &Window, s: &LocatorSettings, scratch: &mut LocatorScratch) -> Option<Line> {
        let (lo, hi) = ((window.lo_hz / self.df).floor() as usize, (window.hi_hz / self.df).ceil() as usize);
        let k = *self.candidates_in(lo, hi, 1, scratch).first()?;
        let line = self.measure(k, hi.saturating_sub(lo) + 1, s.false_alarm, scratch);
        Some(if line.significant() { self.track(line, line.freq_hz, None, scratch) } else { line })
    }

    /// The strongest lines of the whole SES (no bearing known), best first.
    pub fn strongest(&self, count: usize, s: &LocatorSettings, scratch: &mut LocatorScratch) -> Vec<Line> {
        let hi = self.max_bin.saturating_sub(2).min(self.power.len().saturating_sub(3));
        let mut maxima: Vec<usize> = (2..=hi).filter(|&k| self.power[k] > self.power[k - 1] && self.power[k] >= self.power[k + 1]).collect();
        // Medians only for the strongest few candidates.
        maxima.sort_by(|&a, &b| self.power[b].total_cmp(&self.power[a]));
        maxima.truncate(count.saturating_mul(5).max(20));
        let searched = hi.saturating_sub(1);
        let mut lines: Vec<Line> = maxima.into_iter().map(|k| self.measure(k, searched, s.false_alarm, scratch)).filter(|l| l.significant()).collect();
        lines.sort_by(|a, b| b.snr_db.total_cmp(&a.snr_db));
        lines.truncate(count);
        lines
    }
}

/// Bins already summed by a comb: disjoint inclusive intervals in ascending
/// order (a few dozen at most), so that each new interval is split into its
/// bins not yet counted in one pass, not each bin tested against every
/// interval before it.
#[derive(Default)]
struct CountedBins(Vec<(usize, usize)>);

impl CountedBins {
    /// Calls `uncounted(a, b)` for each maximal run `a..=b` of `lo..=hi` not
    /// yet counted, in ascending order, and counts `lo..=hi`.
    fn add(&mut self, lo: usize, hi: usize, mut uncounted: impl FnMut(usize, usize)) {
        let mut next = lo;
        for &(a, b) in self.0.iter().filter(|&&(a, b)| b >= lo && a <= hi) {
            if a > next {
                uncounted(next, a - 1);
            }
            next = next.max(b + 1);
        }
        if next <= hi {
            uncounted(next, hi);
        }
        // Merge: the intervals touching or overlapping lo..=hi become one.
        let (mut a, mut b) = (lo, hi);
        self.0.retain(|&(x, y)| {
            let apart = y + 1 < lo || x > hi + 1;
            if !apart {
                a = a.min(x);
                b = b.max(y);
            }
            apart
        });
        let at = self.0.partition_point(|&(x, _)| x < a);
        self.0.insert(at, (a, b));
    }
}

#[cfg(test)]
mod tests;
