//! The diagnosis: which fault families are present, and their verdict.
//!
//! **Scores and diagnosis.** A family's score is the sum of the excesses of
//! its harmonics plus half those of its sidebands (±shaft for the inner race,
//! ±FTF for balls) and, for balls, of the cage line FTF itself (a ball's
//! strikes come and go with its passes through the load zone, once per cage
//! revolution). A line two families both explain goes to the family
//! whose fundamental deviates least from its kinematic value. A family
//! scores only if its fundamental (or, for balls, BSF or 2×BSF) is
//! significant and its own. The diagnosis is the family with the highest
//! score above `min_score`, else `none`. A family whose lines each fall
//! short of significance may still show as a comb (all its own harmonics'
//! bins together, the strongest harmonic left out, tested at α over the
//! window's candidates): it then scores at least `min_score` plus the comb's
//! excess in dB.

use serde::Serialize;

use super::line::Line;
use super::locate::Family;

/// The three localized faults a squared envelope spectrum can show.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Fault {
    Outer,
    Inner,
    Ball,
}

impl Fault {
    pub const ALL: [Fault; 3] = [Fault::Outer, Fault::Inner, Fault::Ball];
    pub fn label(self) -> &'static str {
        match self {
            Fault::Outer => "BPFO",
            Fault::Inner => "BPFI",
            Fault::Ball => "BSF",
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Fault::Outer => "outer",
            Fault::Inner => "inner",
            Fault::Ball => "ball",
        }
    }
}

/// What the spectrum shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Diagnosis {
    Outer,
    Inner,
    Ball,
    /// No fault family above the score threshold.
    None,
    /// No fault frequencies were given (no bearing): no diagnosis possible.
    Unknown,
}

impl From<Fault> for Diagnosis {
    fn from(f: Fault) -> Self {
        match f {
            Fault::Outer => Diagnosis::Outer,
            Fault::Inner => Diagnosis::Inner,
            Fault::Ball => Diagnosis::Ball,
        }
    }
}

impl std::fmt::Display for Diagnosis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Diagnosis::Outer => "outer",
            Diagnosis::Inner => "inner",
            Diagnosis::Ball => "ball",
            Diagnosis::None => "none",
            Diagnosis::Unknown => "unknown",
        })
    }
}

/// Whether line `l` lies on the pattern of `fam`: a multiple of its
/// fundamental, or (a modulated family) such a multiple ± the modulation
/// orders it shows ([`shown_orders`]), within a bin or so and the line's
/// own breadth.
///
/// A modulation order's line is the family's only if it does not outgrow
/// the carrier it sits beside: the impacts' strengths are never negative,
/// so no modulation of them puts more into a sideband than into its
/// carrier (|Σ aᵢ e^(−iωtᵢ)| ≤ Σ aᵢ at each harmonic's pulse spectrum).
/// A line [`SIDEBAND_MARGIN`] above every carrier it could flank (the
/// margin: a bin's scalloping and the noise on both) is another's.
pub(crate) fn on_pattern(fam: &Family, l: &Line, df: f64) -> bool {
    let tol = pattern_tolerance(l, df);
    if on_carrier(fam, l.freq_hz, tol) {
        return true;
    }
    let within = |k: usize| fam.harmonics.get(k - 1).is_none_or(|c| l.amplitude <= SIDEBAND_MARGIN * c.amplitude);
    sideband_places(fam, l.freq_hz, tol, shown_orders(fam), 4).any(within)
}

/// How far (amplitude ratio) a line may exceed the carrier it flanks and
/// still be that carrier's sideband: 6 dB.
const SIDEBAND_MARGIN: f64 = 2.0;

/// The harmonics k ≥ 1 of `fam` beside which `f` lies at a modulation
/// order m ≠ 0 (within `tol`): up to `orders` of the measured modulation
/// and `pattern_orders` of the pattern's own rate.
fn sideband_places(fam: &Family, f: f64, tol: f64, orders: i32, pattern_orders: i32) -> impl Iterator<Item = usize> + '_ {
    let f0 = fam.fundamental_hz;
    let measured = fam.modulation_hz.map(|m| (m, orders));
    let pattern = fam.pattern_modulation_hz.map(|m| (m, pattern_orders));
    measured.into_iter().chain(pattern).flat_map(move |(modulation, n)| {
        (-n..=n).filter(|&m| m != 0).filter_map(move |m| {
            let g = f - m as f64 * modulation;
            let k = (g / f0).round();
            (k >= 1.0 && (g - k * f0).abs() <= tol).then_some(k as usize)
        })
    })
}

/// The modulation orders of `fam`'s pattern that hold its lines: up to
/// four where it shows a significant sideband of its own at the farthest
/// order measured (a narrow load zone makes many beyond it), else the
/// farthest order it shows. A family whose measured orders are noise
/// predicts no line at its far orders: a line there is another's.
pub(crate) fn shown_orders(fam: &Family) -> i32 {
    let measured = fam.sidebands.iter().map(|s| s.1.abs()).max().unwrap_or(0);
    let shown = fam
        .sidebands
        .iter()
        .zip(&fam.side_claimed)
        .filter(|((h, _, l, _), c)| c.is_none() && fam.owns(*h as usize - 1) && l.significant())
        .map(|((_, m, _, _), _)| m.abs())
        .max()
        .unwrap_or(0);
    if shown >= measured && shown > 0 { 4 } else { shown }
}

/// How far from a place of a pattern line `l` may lie and still be on it.
pub(crate) fn pattern_tolerance(l: &Line, df: f64) -> f64 {
    (0.6 + 0.3 * l.width_bins as f64) * df + 5e-4 * l.freq_hz
}

/// Whether `accepted`'s pattern takes harmonic `i` of `other`: any place
/// of it, except that a ball's ±FTF orders do not take the lines that
/// define `other` (its fundamental or second harmonic, a ball's 2 × BSF):
/// only a multiple of BSF does. Four cage orders either side of every BSF
/// harmonic are dense (a slow cage puts one every few hertz), so almost any
/// line is one of them; a race's defining line on one is the race's. An
/// inner race's shaft orders keep taking lines: a shaft-modulated train's
/// sidebands are often stronger than its carriers.
fn takes_harmonic(accepted: &Family, other: &Family, i: usize, df: f64) -> bool {
    let l = &other.harmonics[i];
    if other.defines(i) && accepted.fault == Fault::Ball {
        explains_hz(accepted, l.freq_hz, pattern_tolerance(l, df), 0)
    } else {
        on_pattern(accepted, l, df)
    }
}

/// Whether frequency `f` lies within `tol` of `fam`'s pattern: a multiple
/// of its fundamental or, for a modulated family, such a multiple ± up to
/// `orders` orders of its modulation or of its pattern's own (the rate at
/// which the spall meets the same ball again, where the model gives it).
pub(crate) fn explains_hz(fam: &Family, f: f64, tol: f64, orders: i32) -> bool {
    explains_hz_orders(fam, f, tol, orders, orders)
}

/// As [`explains_hz`], with `orders` of the measured modulation and
/// `pattern_orders` of the pattern's own rate (the model's, not measured).
fn explains_hz_orders(fam: &Family, f: f64, tol: f64, orders: i32, pattern_orders: i32) -> bool {
    on_carrier(fam, f, tol) || sideband_places(fam, f, tol, orders, pattern_orders).next().is_some()
}

/// Whether `f` lies within `tol` of a multiple k ≥ 1 of `fam`'s fundamental.
fn on_carrier(fam: &Family, f: f64, tol: f64) -> bool {
    let f0 = fam.fundamental_hz;
    let k = (f / f0).round();
    k >= 1.0 && (f - k * f0).abs() <= tol
}

/// The evidence of `other`'s own significant harmonics that `fam`'s
/// pattern explains (dB above significance).
fn explained_carriers(fam: &Family, other: &Family, df: f64) -> f64 {
    (0..other.harmonics.len())
        .filter(|&i| other.owns(i) && other.harmonics[i].significant() && takes_harmonic(fam, other, i, df))
        .map(|i| other.harmonics[i].excess_db)
        .sum()
}

/// The evidence of `other`'s own significant lines that `fam`'s pattern
/// explains (dB above significance; sidebands count half).
fn explained_evidence(fam: &Family, other: &Family, df: f64) -> f64 {
    let carriers = explained_carriers(fam, other, df);
    let sides: f64 = other
        .sidebands
        .iter()
        .enumerate()
        .filter(|(j, (h, _, l, _))| other.owns(*h as usize - 1) && other.side_claimed[*j].is_none() && l.significant() && on_pattern(fam, l, df))
        .map(|(_, (_, _, l, _))| l.excess_db)
        .sum();
    carriers + 0.5 * sides
}

/// Decides which families are there when their patterns overlap (2 × BSF
/// near BPFO or BPFI, 3 × BSF near BPFI, an inner race's shaft sidebands
/// inside the ball window, …). Repeatedly, of the families still present,
/// the one that accounts for the most evidence — its own score and the
/// lines of the others that its pattern explains — is accepted (ties: the
/// higher score), and every line its pattern explains is taken from the
/// others, which are scored again. A ball fault's comb at BSF contains an
/// alias at 2 × BSF but not the other way round, so the ball is chosen; an
/// outer-race train and a ball alias at BPFO / 2 explain each other's lines
/// alike: a ball alias without its cage line is not the train, and else
/// the one nearer its expected value is. A second
/// fault keeps the lines that are not on the first's pattern.
///
/// With the model's windows (`model`), both expected values of such a pair
/// are the model's own lines, and one can lie on the other (a ball sliding
/// on its inner contact at low friction spins at 2 × BSF = BPFO within
/// 10⁻⁴): nearness then says nothing, and the richer comb of its own wins
/// (the ball alias lacks its odd lines), nearness deciding only a tie.
pub(crate) fn resolve(families: &mut [Family], df: f64, model: bool) {
    score(families);
    let mut open: Vec<usize> = (0..families.len()).filter(|&i| families[i].score > 0.0).collect();
    while !open.is_empty() {
        let total = |a: usize| families[a].score + open.iter().filter(|&&b| b != a).map(|&b| explained_evidence(&families[a], &families[b], df)).sum::<f64>();
        let best = *open
            .iter()
            .max_by(|&&a, &&b| total(a).total_cmp(&total(b)).then(families[a].score.total_cmp(&families[b].score)))
            .expect("open is not empty");
        // Two families that explain (nearly) all of each other's evidence
        // are one train seen twice (an outer-race train and a ball alias at
        // BPFO / 2 whose odd lines are absent): a ball without its cage line
        // loses, then the one nearer its expected value is the train. Only
        // the harmonics are compared: ±FTF
        // sidebands are not a ball's alone, since unequal ball spacing
        // modulates an outer-race train at the cage speed too.
        let own = |a: usize| explained_carriers(&families[a], &families[a], df).max(1e-9);
        let mutual = |a: usize, b: usize| {
            explained_carriers(&families[a], &families[b], df) >= 0.8 * own(b) && explained_carriers(&families[b], &families[a], df) >= 0.8 * own(a)
        };
        let pick = open
            .iter()
            .copied()
            .filter(|&b| b == best || mutual(best, b))
            .min_by(|&a, &b| {
                let nearer = families[a].deviation().abs().total_cmp(&families[b].deviation().abs());
                if model {
                    families[b].own_harmonics().cmp(&families[a].own_harmonics()).then(nearer)
                } else {
                    // A ball predicts its cage line (its strikes come and go
                    // with the load zone); without it, the race's train is the
                    // simpler account of the same lines.
                    let uncaged_ball = |f: &Family| f.fault == Fault::Ball && !f.cage_counts();
                    uncaged_ball(&families[a]).cmp(&uncaged_ball(&families[b])).then(nearer)
                }
            })
            .unwrap_or(best);
        open.retain(|&i| i != pick);
        let accepted = families[pick].clone();
        for &i in &open {
            claim(&accepted, &mut families[i], df);
        }
        open.retain(|&i| families[i].score > 0.0);
    }
}

/// Takes from `fam` every line on `accepted`'s pattern, and scores it again.
pub(crate) fn claim(accepted: &Family, fam: &mut Family, df: f64) {
    for h in 0..fam.harmonics.len() {
        if fam.claimed_by[h].is_none() && takes_harmonic(accepted, fam, h, df) {
            fam.claimed_by[h] = Some(accepted.fault);
        }
    }
    for j in 0..fam.sidebands.len() {
        if fam.side_claimed[j].is_none() && on_pattern(accepted, &fam.sidebands[j].2, df) {
            fam.side_claimed[j] = Some(accepted.fault);
        }
    }
    fam.cage_taken |= fam.cage.is_some_and(|l| on_pattern(accepted, &l, df));
    // A ball's strike-rate comb, as a sharp line at each of its harmonics would be.
    for j in 0..fam.strikes_taken.len() {
        let f = fam.strike_hz(j);
        if explains_hz(accepted, f, 0.9 * df + 5e-4 * f, 4) {
            fam.strikes_taken[j] = true;
        }
    }
    score(std::slice::from_mut(fam));
}

/// Marks the harmonics that sit on a shaft harmonic (within a quarter bin
/// and 0.02 %): they are not counted for the fault. Used when the fault
/// frequencies are only known kinematically (a model's narrow window is
/// trusted instead).
pub(crate) fn mark_shaft_harmonics(families: &mut [Family], shaft_hz: f64, df: f64) {
    let on_shaft = |hz: f64| {
        let k = (hz / shaft_hz).round();
        k >= 1.0 && (hz - k * shaft_hz).abs() <= 0.25 * df + 2e-4 * hz
    };
    for f in families.iter_mut() {
        for (i, l) in f.harmonics.iter().enumerate() {
            f.at_shaft[i] = on_shaft(l.freq_hz);
        }
        for j in 0..f.strikes_taken.len() {
            f.strikes_taken[j] |= on_shaft(f.strike_hz(j));
        }
    }
}

/// Scores each family (see the module docs).
pub(crate) fn score(families: &mut [Family]) {
    for f in families.iter_mut() {
        if !f.present() {
            f.score = 0.0;
            f.line_score = 0.0;
            continue;
        }
        let carriers: f64 = (0..f.harmonics.len()).filter(|&i| f.owns(i)).map(|i| f.harmonics[i].excess_db.max(0.0)).sum();
        let sides: f64 = f
            .sidebands
            .iter()
            .enumerate()
            .filter(|(j, (h, _, _, _))| f.owns(*h as usize - 1) && f.side_claimed[*j].is_none())
            .map(|(_, (_, _, l, _))| l.excess_db.max(0.0))
            .sum();
        // The cage line counts as a sideband does (it is the modulation's own line).
        let cage = if f.cage_counts() { f.cage.map_or(0.0, |l| l.excess_db) } else { 0.0 };
        f.line_score = carriers + 0.5 * (sides + cage);
        // A comb that shows is a detection at α of its own: it is worth the
        // threshold score and its excess above noise's level.
        f.score = if f.comb_shows() { f.line_score.max(f.comb_worth + f.comb_excess_db()) } else { f.line_score };
    }
}

/// The diagnosis and its evidence.
pub(crate) fn diagnose(families: &[Family], min_score: f64, min_second_score: f64) -> (Diagnosis, Vec<Fault>, Vec<String>) {
    let mut evidence = Vec::new();
    for f in families {
        let sig: Vec<String> = f
            .harmonics
            .iter()
            .enumerate()
            .filter(|(i, l)| l.significant() && f.owns(*i))
            .map(|(i, l)| format!("{}×{:.1} dB", i + 1, l.snr_db))
            .collect();
        let sides = f.sidebands.iter().filter(|(_, _, l, _)| l.significant()).count();
        let sides = if f.modulation_label.is_empty() { String::new() } else { format!("; {sides} significant ±{} sidebands", f.modulation_label) };
        let claimed: Vec<String> = f.claimed_by.iter().enumerate().filter_map(|(i, c)| c.map(|c| format!("{}× to {}", i + 1, c.name()))).collect();
        let claimed = if claimed.is_empty() { String::new() } else { format!("; lines explained by another fault: {}", claimed.join(", ")) };
        let shaft: Vec<String> = f.at_shaft.iter().enumerate().filter(|(_, &a)| a).map(|(i, _)| format!("{}×", i + 1)).collect();
        let claimed = if shaft.is_empty() { claimed } else { format!("{claimed}; on shaft harmonics: {}", shaft.join(", ")) };
        let claimed = if f.order_tracked { format!("{claimed}; order-tracked on its own rate (frequencies: the mean rate's)") } else { claimed };
        evidence.push(format!(
            "{}: {} at {:.3} Hz (expected {:.3} Hz, {:+.2} %); significant harmonics [{}]{sides}{claimed}; score {:.1}{}",
            f.fault.name(),
            f.fault.label(),
            f.fundamental_hz,
            f.expected_hz,
            100.0 * f.deviation(),
            sig.join(", "),
            f.score,
            if f.comb_shows() { format!(" (its comb {:+.1} dB over noise's level, the strongest harmonic left out)", f.comb_excess_db()) } else { String::new() }
        ));
    }
    // Every family above the threshold is present (two faults at once show
    // two families); the diagnosis names the strongest.
    let mut present: Vec<&Family> = families.iter().filter(|f| f.score >= min_score).collect();
    present.sort_by(|a, b| b.score.total_cmp(&a.score));
    let mut rank = 0;
    present.retain(|f| {
        rank += 1;
        rank == 1 || f.score >= min_second_score
    });
    let detected: Vec<Fault> = present.iter().map(|f| f.fault).collect();
    let best = families.iter().max_by(|a, b| a.score.total_cmp(&b.score));
    match (present.first(), best) {
        (Some(b), _) => {
            let also: Vec<String> = present[1..].iter().map(|f| format!("{} (score {:.1})", f.fault.name(), f.score)).collect();
            let also = if also.is_empty() { String::new() } else { format!("; also {}", also.join(", ")) };
            evidence.insert(0, format!("{} fault: score {:.1} ≥ {:.1}{also}", b.fault.name(), b.score, min_score));
            (b.fault.into(), detected, evidence)
        }
        (None, Some(b)) => {
            evidence.insert(0, format!("no fault: best score {:.1} ({}) < {:.1}", b.score, b.fault.name(), min_score));
            (Diagnosis::None, detected, evidence)
        }
        (None, None) => (Diagnosis::None, detected, evidence),
    }
}

#[cfg(test)]
mod tests;
