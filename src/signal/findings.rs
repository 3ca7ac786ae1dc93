//! The findings of one squared envelope spectrum, written into its report:
//! each fault's family located ([`super::locate`]) with the FTF and shaft
//! lines, the families resolved and diagnosed ([`super::diagnosis`]), and
//! the peaks, located fundamentals and scores.

use super::config::FaultFrequencies;
use super::diagnosis::{self, Fault};
use super::line::{Line, LocatorScratch, SesView};
use super::locate::{Family, LocatorSettings};
use super::report::{FaultScores, Located, LocatedFrequencies, Peak, Report};
use super::search::{Search, SearchSource, Window};

/// Half-width (bins) of a line sharp enough to be a train's own, not a
/// wandering train's skirt.
const SHARP_BINS: usize = 2;

pub(super) fn locate(view: &SesView, f: &FaultFrequencies, search: &Search, s: &LocatorSettings, scratch: &mut LocatorScratch, report: &mut Report) {
    let ftf = view.single(&search.ftf, s, scratch);
    let shaft = view.single(&search.shaft, s, scratch);
    // Ball sidebands sit at ±FTF.
    let (ftf_hz, ftf_r) = search.ball_modulation(ftf.as_ref(), view.df);
    let targets = [
        (Fault::Outer, &search.bpfo, None),
        (Fault::Inner, &search.bpfi, Some(("shaft", f.shaft_hz, 2))),
        (Fault::Ball, &search.bsf, Some(("FTF", ftf_hz, ftf_r))),
    ];
    let kinematic = search.source == SearchSource::Kinematic;
    let s = &LocatorSettings { model_windows: !kinematic, ..*s };
    // The comb-term buffer leaves the scratch while the searches borrow both.
    let mut terms = std::mem::take(&mut scratch.comb_terms);
    // With the model's cage line, a race train's orders of the rate at which
    // its spall meets the same ball again are its own: ±FTF about an outer
    // race's lines, ±(shaft − FTF) about an inner race's (unequal balls).
    let outer_pattern = search.ftf_predicted.map(|p| p.hz);
    let inner_pattern = search.ftf_predicted.map(|p| f.shaft_hz - p.hz).filter(|&m| m > 0.0);
    let cage = ftf.filter(|l| l.significant());
    let with_pattern = |mut fam: Family| {
        match fam.fault {
            Fault::Outer => fam.pattern_modulation_hz = outer_pattern,
            Fault::Ball => fam.cage = cage,
            Fault::Inner => fam.pattern_modulation_hz = inner_pattern,
        }
        fam
    };
    let mut families: Vec<Family> = targets.iter().map(|&(fault, window, modulation)| with_pattern(view.family(fault, window, modulation, s, scratch, &mut terms))).collect();
    if kinematic {
        diagnosis::mark_shaft_harmonics(&mut families, f.shaft_hz, view.df);
    }
    let shaft_hz = kinematic.then_some(f.shaft_hz);
    retrack(view, &targets, &mut families, None, shaft_hz, s, scratch);
    diagnosis::resolve(&mut families, view.df, !kinematic);
    // A second fault: with the strongest family accepted and kept as it is,
    // the others are located again among the lines it does not explain (its
    // comb can capture another family's candidate fundamental, whose own
    // lines then go unseen), each gives up the lines on the first's pattern
    // that it still measured, and they are resolved among themselves.
    if let Some(first) = families.iter().filter(|fam| fam.score >= s.min_score).max_by(|a, b| a.score.total_cmp(&b.score)).cloned() {
        // They are located in the SES without the first's whole pattern
        // (its skirts, far orders and harmonics beyond those measured: the
        // lines a fault leaves unexplained, which other combs took for
        // theirs), against that spectrum's own floors: a search of its own,
        // whose comb terms are not the first search's.
        // A sharp line that another family located as its own, off the
        // first's pattern (the claim found it not the first's), is that
        // family's: the notch keeps its peak. A wide line is not kept: its
        // breadth may be the first's skirt.
        let keep: Vec<usize> = families
            .iter()
            .filter(|fam| fam.fault != first.fault && fam.score > 0.0)
            .flat_map(|fam| (0..fam.harmonics.len()).filter(|&i| fam.owns(i)).map(|i| fam.harmonics[i]))
            .filter(|l| l.significant() && l.width_bins <= SHARP_BINS && !diagnosis::on_pattern(&first, l, view.df))
            .map(|l| l.bin)
            .collect();
        let notched = super::notch::without_family(view, &first, &keep, scratch);
        let rest = SesView { power: &notched, ..*view };
        scratch.reset();
        let mut others: Vec<Family> = targets
            .iter()
            .filter(|t| t.0 != first.fault)
            .map(|&(fault, window, modulation)| {
                let mut fam = with_pattern(rest.family(fault, window, modulation, s, scratch, &mut terms));
                if kinematic {
                    diagnosis::mark_shaft_harmonics(std::slice::from_mut(&mut fam), f.shaft_hz, view.df);
                }
                fam
            })
            .collect();
        // Tracked on the whole record's envelope, the first's pattern then
        // taken out of the resampled spectrum.
        retrack(view, &targets, &mut others, Some(&first), shaft_hz, s, scratch);
        // Lines mirrored about the first's harmonics are its sidebands,
        // measured in the record's own SES (its floors afresh).
        scratch.reset();
        for fam in others.iter_mut() {
            diagnosis::claim(&first, fam, view.df);
            super::mirror::claim_mirrored(view, &first, fam, s, scratch);
        }
        diagnosis::resolve(&mut others, view.df, !kinematic);
        for fam in families.iter_mut().filter(|fam| fam.fault != first.fault) {
            if let Some(new) = others.iter().find(|o| o.fault == fam.fault) {
                *fam = new.clone();
            }
        }
    }
    scratch.comb_terms = terms;
    let (diagnosis, detected, evidence) = diagnosis::diagnose(&families, s.min_score, s.min_second_score);

    for fam in &families {
        for (i, l) in fam.harmonics.iter().enumerate() {
            let h = i as u32 + 1;
            let mut p = peak(fam.fault.label(), h, 0, l, Some(h as f64 * fam.expected_hz));
            p.explained_by = fam.claimed_by[i];
            p.at_shaft_harmonic = fam.at_shaft[i];
            report.peaks.push(p);
        }
        for (h, order, l, expected) in &fam.sidebands {
            if l.significant() {
                let label = format!("{}{}{}x{}", fam.fault.label(), if *order < 0 { '-' } else { '+' }, order.abs(), fam.modulation_label);
                report.peaks.push(peak(&label, *h, *order, l, Some(*expected)));
            }
        }
    }
    if let Some(l) = ftf {
        report.peaks.push(peak("FTF", 1, 0, &l, Some(search.ftf.expected_hz)));
    }
    if let Some(l) = shaft {
        report.peaks.push(peak("shaft", 1, 0, &l, Some(f.shaft_hz)));
    }
    let windows = [search.bpfo, search.bpfi, search.bsf];
    let located = |fam: &Family, w: &Window| {
        let first = fam.harmonics.first();
        let defining = if fam.fault == Fault::Ball { 4 } else { 2 };
        let strongest = (0..fam.harmonics.len().min(defining))
            .filter(|&i| fam.owns(i))
            .map(|i| &fam.harmonics[i])
            .max_by(|a, b| a.excess_db.total_cmp(&b.excess_db));
        Located {
            freq_hz: fam.fundamental_hz,
            expected_hz: fam.expected_hz,
            window_hz: [w.lo_hz, w.hi_hz],
            deviation: fam.deviation(),
            snr_db: strongest.or(first).map(|l| l.snr_db).unwrap_or(f64::NEG_INFINITY),
            significant: strongest.is_some_and(|l| l.significant()),
        }
    };
    let single = |l: Option<Line>, w: &Window| {
        l.map(|l| Located {
            freq_hz: l.freq_hz,
            expected_hz: w.expected_hz,
            window_hz: [w.lo_hz, w.hi_hz],
            deviation: l.freq_hz / w.expected_hz - 1.0,
            snr_db: l.snr_db,
            significant: l.significant(),
        })
    };
    report.located = Some(LocatedFrequencies {
        bpfo: located(&families[0], &windows[0]),
        bpfi: located(&families[1], &windows[1]),
        bsf: located(&families[2], &windows[2]),
        ftf: single(ftf, &search.ftf),
        shaft: single(shaft, &search.shaft),
    });
    report.fault_scores = Some(FaultScores { outer: families[0].score, inner: families[1].score, ball: families[2].score });
    report.diagnosis = diagnosis;
    report.detected = detected;
    report.evidence = evidence;
}

/// Every family that its lines at the record's resolution do not show is
/// located again in the spectrum order-tracked on its own rate
/// ([`super::order`]: a wandering rate spreads each line over many bins),
/// and the better-scoring of the two is kept.
fn retrack(
    view: &SesView,
    targets: &[(Fault, &Window, Option<(&'static str, f64, usize)>)],
    families: &mut [Family],
    without: Option<&Family>,
    shaft_hz: Option<f64>,
    s: &LocatorSettings,
    scratch: &mut LocatorScratch,
) {
    for fam in families.iter_mut() {
        diagnosis::score(std::slice::from_mut(fam));
        // A family its lines show needs no tracking; one only its comb shows
        // (weak lines, each short of significance) may show better tracked.
        if fam.line_score >= s.min_score {
            continue;
        }
        let Some(&(_, window, modulation)) = targets.iter().find(|t| t.0 == fam.fault) else { continue };
        let Some(mut tracked) = view.family_tracked(fam, window, modulation, without, s, scratch) else { continue };
        tracked.pattern_modulation_hz = fam.pattern_modulation_hz;
        tracked.cage = fam.cage;
        if let Some(shaft) = shaft_hz {
            diagnosis::mark_shaft_harmonics(std::slice::from_mut(&mut tracked), shaft, view.df);
        }
        diagnosis::score(std::slice::from_mut(&mut tracked));
        if tracked.score > fam.score {
            *fam = tracked;
        }
    }
}

pub(super) fn peak(label: &str, harmonic: u32, sideband: i32, l: &Line, expected_hz: Option<f64>) -> Peak {
    Peak {
        label: label.to_string(),
        harmonic,
        sideband,
        freq_hz: l.freq_hz,
        expected_hz,
        amplitude: l.amplitude,
        snr_db: l.snr_db,
        significant: l.significant(),
        explained_by: None,
        at_shaft_harmonic: false,
    }
}
