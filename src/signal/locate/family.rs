//! A fault family as located: its lines, how they are assigned among the
//! families, and the comb test that tells a train of lines from noise.

use crate::signal::diagnosis::Fault;
use crate::signal::line::Line;

/// A fault family located in the SES.
#[derive(Clone, Debug)]
pub(crate) struct Family {
    pub fault: Fault,
    /// The search window's expected value (kinematic or the model's).
    pub expected_hz: f64,
    /// Best estimate of the fault's fundamental (BPFO, BPFI or BSF).
    pub fundamental_hz: f64,
    /// Harmonic h at index h − 1.
    pub harmonics: Vec<Line>,
    /// `Some(other)`: harmonic h (index h − 1) is better explained by another family.
    pub claimed_by: Vec<Option<Fault>>,
    /// Harmonic h (index h − 1) sits on a harmonic of the shaft speed, which
    /// unbalance, misalignment or looseness put in any envelope spectrum.
    pub at_shaft: Vec<bool>,
    /// (harmonic, order ±m, line, expected Hz).
    pub sidebands: Vec<(u32, i32, Line, f64)>,
    /// `Some(other)`: that sideband is explained by another family.
    pub side_claimed: Vec<Option<Fault>>,
    pub modulation_label: &'static str,
    /// The modulation's frequency (shaft for the inner race, FTF for balls).
    pub modulation_hz: Option<f64>,
    /// A race's lines that are still its own when lines are assigned and
    /// notched out, where the model predicts the cage line: the orders of
    /// the rate at which the spall meets the same ball again (balls that
    /// differ in spacing or load modulate the train at it) — FTF for an
    /// outer race, shaft − FTF for an inner one.
    pub pattern_modulation_hz: Option<f64>,
    pub score: f64,
    /// The part of `score` its lines give, each significant on its own.
    pub line_score: f64,
    /// A ball's cage line: the FTF line itself, significant, where the
    /// train's strikes come and go with the ball's passes through the load
    /// zone (once per cage revolution); its squared envelope then holds the
    /// modulation's own line, whatever is left of the carrier's.
    pub cage: Option<Line>,
    /// The cage line lies on an accepted family's pattern.
    pub cage_taken: bool,
    /// Located in the envelope order-tracked on its own rate ([`crate::signal::order`]).
    pub order_tracked: bool,
    /// Harmonic h (index h − 1) as the comb sees it: the power over the
    /// floor summed over every bin within its radius of h × the settled
    /// fundamental and, for a modulated family, of its ±1…±`sidebands`
    /// modulation orders (a bin counted once, for the lowest harmonic
    /// reaching it), and how many bins that is.
    pub comb: Vec<(f64, usize)>,
    /// The same over a bin either side of each centre (a coherent train's
    /// sharp lines, which the wider radius dilutes), with and without the
    /// modulation orders.
    pub comb_narrow: [Vec<(f64, usize)>; 2],
    /// A ball's narrow comb of its strike rate 2 × BSF alone, to as many
    /// harmonics of it as the races' combs reach of theirs (with ±FTF), and
    /// which of those harmonics another family's pattern or a shaft
    /// harmonic takes.
    pub comb_strikes: Vec<(f64, usize)>,
    /// `true` where harmonic j + 1 of the strike rate is taken.
    pub strikes_taken: Vec<bool>,
    /// Probability allowed to noise per candidate fundamental of the window
    /// (α over the positions the comb was searched at).
    pub comb_p: f64,
    /// What a family that shows as a comb scores at least: the threshold
    /// score (`min_score`), and the comb's excess above it.
    pub comb_worth: f64,
}

impl Family {
    /// A family searched for at `expected_hz` and not (yet) located: no
    /// lines, no comb, no score.
    pub(crate) fn unlocated(fault: Fault, expected_hz: f64, modulation_label: &'static str, modulation_hz: Option<f64>) -> Family {
        Family {
            fault,
            expected_hz,
            fundamental_hz: expected_hz,
            harmonics: Vec::new(),
            claimed_by: Vec::new(),
            at_shaft: Vec::new(),
            sidebands: Vec::new(),
            side_claimed: Vec::new(),
            modulation_label,
            modulation_hz,
            pattern_modulation_hz: None,
            score: 0.0,
            line_score: 0.0,
            cage: None,
            cage_taken: false,
            order_tracked: false,
            comb: Vec::new(),
            comb_narrow: [Vec::new(), Vec::new()],
            comb_strikes: Vec::new(),
            strikes_taken: Vec::new(),
            comb_p: 0.0,
            comb_worth: 0.0,
        }
    }
    /// Whether a line that defines the family is significant and its own:
    /// the fundamental or its second harmonic; for balls the strike rate
    /// 2 × BSF itself (BSF and the odd lines come from the difference of
    /// the alternating strikes, and never without it).
    fn fundamental_significant(&self) -> bool {
        (0..self.harmonics.len().min(2)).any(|h| self.defines(h) && self.harmonics[h].significant() && self.owns(h))
    }
    /// Whether harmonic index `i` (0: the fundamental) is one of the lines
    /// that define the family: the fundamental or its second harmonic; for
    /// balls 2 × BSF only.
    pub(crate) fn defines(&self, i: usize) -> bool {
        if self.fault == Fault::Ball {
            i == 1
        } else {
            i <= 1
        }
    }
    /// Significant harmonics of its own.
    pub(crate) fn own_harmonics(&self) -> usize {
        (0..self.harmonics.len()).filter(|&i| self.owns(i) && self.harmonics[i].significant()).count()
    }
    /// A family is present only with a defining line and a second harmonic
    /// (for a ball, or its cage line) (one line alone is what two tones a
    /// given distance apart make, not a train of impacts, whose squared
    /// envelope has harmonics), an inner race also with its BPFI line and
    /// both first shaft sidebands ([`Family::shaft_triplet`]), or when it
    /// shows as a comb ([`Family::comb_shows`]).
    pub fn present(&self) -> bool {
        let harmonics = self.own_harmonics() + (self.fault == Fault::Ball && self.cage_counts()) as usize;
        (self.fundamental_significant() && harmonics >= MIN_HARMONICS) || self.shaft_triplet() || self.comb_shows()
    }
    /// An inner race's BPFI line with both its first shaft sidebands, each
    /// significant and its own: three lines the known shaft speed apart, the
    /// mark of a train the shaft's turn modulates (the defect turns through
    /// the load zone), whose second harmonic may be too weak to show (a
    /// second fault beside a stronger one, a narrow band).
    fn shaft_triplet(&self) -> bool {
        let side = |m: i32| self.sidebands.iter().zip(&self.side_claimed).any(|((h, order, l, _), claimed)| *h == 1 && *order == m && l.significant() && claimed.is_none());
        self.fault == Fault::Inner && self.owns(0) && self.harmonics.first().is_some_and(|l| l.significant()) && side(-1) && side(1)
    }
    /// dB by which the comb of its own harmonics, the one that stands out
    /// most left out, exceeds what noise exceeds with probability α over the
    /// window's candidates (Gamma tail of the bins summed; −∞: no bins): the
    /// best of the wide comb, the narrow ones and a ball's strike-rate comb,
    /// each tested at that probability shared among them.
    pub(crate) fn comb_excess_db(&self) -> f64 {
        let variants = [&self.comb, &self.comb_narrow[0], &self.comb_narrow[1]];
        let tried = (variants.iter().filter(|c| !c.is_empty()).count() + (!self.comb_strikes.is_empty()) as usize).max(1) as f64;
        let own = |i: usize| self.owns(i);
        let strike_own = |j: usize| (2 * j + 1 >= self.harmonics.len() || self.owns(2 * j + 1)) && !self.strikes_taken.get(j).copied().unwrap_or(true);
        let best = variants.iter().map(|c| self.comb_variant_excess_db(c, &own, self.comb_p / tried)).fold(f64::NEG_INFINITY, f64::max);
        best.max(self.comb_variant_excess_db(&self.comb_strikes, &strike_own, self.comb_p / tried))
    }
    /// [`Family::comb_excess_db`] of one comb, at probability `p`.
    pub(crate) fn comb_variant_excess_db(&self, comb: &[(f64, usize)], owns: &dyn Fn(usize) -> bool, p: f64) -> f64 {
        let own = || (0..comb.len()).filter(|&i| owns(i) && comb[i].1 > 0);
        let strongest = own().max_by(|&a, &b| (comb[a].0 - comb[a].1 as f64).total_cmp(&(comb[b].0 - comb[b].1 as f64)));
        let (energy, bins) = own().filter(|&i| Some(i) != strongest).fold((0.0, 0), |(e, n), i| (e + comb[i].0, n + comb[i].1));
        if bins == 0 || p <= 0.0 {
            return f64::NEG_INFINITY;
        }
        10.0 * (energy / comb_threshold(bins, p)).max(1e-30).log10()
    }
    /// The train shows as a comb: its own harmonics' bins together (with
    /// their sidebands), the harmonic that stands out most left out (one
    /// line, with its sidebands, is what two tones or a gear make), exceed
    /// what noise exceeds with probability α over the window's candidates,
    /// and the defining line is its own (2 × BSF for balls). Weak trains
    /// whose lines each fall short of significance show so: a second fault
    /// beside a stronger one, a load-zone-modulated train.
    pub(crate) fn comb_shows(&self) -> bool {
        let defining = if self.fault == Fault::Ball { self.owns(1) && self.comb.len() > 1 } else { self.owns(0) || self.owns(1) };
        defining && self.comb_excess_db() > 0.0
    }
    /// The cage line is significant and this family's own.
    pub(crate) fn cage_counts(&self) -> bool {
        !self.cage_taken && self.cage.is_some_and(|l| l.significant())
    }
    /// Harmonic j + 1 of a ball's strike rate 2 × BSF (its strike-rate comb's centre j).
    pub(crate) fn strike_hz(&self, j: usize) -> f64 {
        2.0 * (j + 1) as f64 * self.fundamental_hz
    }
    /// Whether harmonic index `i` (h − 1) belongs to this family.
    pub fn owns(&self, i: usize) -> bool {
        self.claimed_by.get(i).is_some_and(|c| c.is_none()) && !self.at_shaft.get(i).copied().unwrap_or(false)
    }
    /// Relative deviation of the located fundamental from the expected one.
    pub fn deviation(&self) -> f64 {
        self.fundamental_hz / self.expected_hz - 1.0
    }
}


/// [`crate::signal::line::gamma_threshold`], remembered per thread: families are
/// scored again each time lines are assigned.
fn comb_threshold(bins: usize, p: f64) -> f64 {
    thread_local! {
        static KNOWN: std::cell::RefCell<std::collections::HashMap<(usize, u64), f64>> = Default::default();
    }
    KNOWN.with(|k| {
        let mut k = k.borrow_mut();
        if k.len() > 4096 {
            k.clear();
        }
        *k.entry((bins, p.to_bits())).or_insert_with(|| crate::signal::line::gamma_threshold(bins, p))
    })
}

/// Significant harmonics a family needs.
const MIN_HARMONICS: usize = 2;
