//! Unit tests of the families' resolution and diagnosis.

use super::*;

fn line(freq_hz: f64, excess_db: f64) -> Line {
    Line { bin: freq_hz as usize, freq_hz, amplitude: 1.0, snr_db: excess_db + 10.0, excess_db, var_hz2: 0.0, tracked: false, snr_total: 0.0, diffusion: f64::NAN, width_bins: 1 }
}

/// A ball whose strike rate 2 × BSF shows alone (BSF and the other
/// harmonics short of significance) is present with its cage line, and
/// scores half that line's excess, as a sideband does; a cage line on an
/// accepted family's pattern is not its own.
#[test]
fn the_cage_line_is_a_ball_families_evidence() {
    let (bsf, ftf) = (27.7, 5.22);
    let harmonics = vec![line(bsf, -2.0), line(2.0 * bsf, 6.0), line(3.0 * bsf, -1.0), line(4.0 * bsf, -3.0)];
    let alone = Family { claimed_by: vec![None; 4], at_shaft: vec![false; 4], harmonics, ..Family::unlocated(Fault::Ball, bsf, "FTF", Some(ftf)) };
    let mut fams = [alone.clone(), Family { cage: Some(line(ftf, 8.0)), ..alone.clone() }];
    score(&mut fams);
    assert!(!fams[0].present() && fams[0].score == 0.0, "2 × BSF alone is one line: {}", fams[0].score);
    assert!(fams[1].present() && (fams[1].score - (6.0 + 4.0)).abs() < 1e-9, "with its cage line: {}", fams[1].score);
    // An accepted outer-race train whose harmonic lies at FTF's place takes it.
    let outer = Family { claimed_by: vec![None; 2], at_shaft: vec![false; 2], harmonics: vec![line(ftf, 20.0), line(2.0 * ftf, 20.0)], ..Family::unlocated(Fault::Outer, ftf, "", None) };
    let mut taken = Family { cage: Some(line(ftf, 8.0)), ..alone };
    claim(&outer, &mut taken, 1.0);
    assert!(!taken.present() && taken.score == 0.0);
}

/// An inner race's BPFI line with both its first shaft sidebands is
/// present though its second harmonic is too weak to show; with one
/// sideband short of significance, or taken by another family, it is not.
#[test]
fn an_inner_race_shows_by_its_shaft_triplet() {
    let (bpfi, shaft) = (488.2, 62.5);
    let side = |m: i32, excess: f64| (1u32, m, line(bpfi + m as f64 * shaft, excess), bpfi + m as f64 * shaft);
    let fam = Family {
        claimed_by: vec![None; 3],
        at_shaft: vec![false; 3],
        harmonics: vec![line(bpfi, 8.0), line(2.0 * bpfi, -2.0), line(3.0 * bpfi, -3.0)],
        sidebands: vec![side(-1, 5.0), side(1, 6.0)],
        side_claimed: vec![None; 2],
        ..Family::unlocated(Fault::Inner, 470.8, "shaft", Some(shaft))
    };
    let mut fams = [fam.clone()];
    score(&mut fams);
    assert!(fams[0].present() && (fams[0].score - (8.0 + 0.5 * 11.0)).abs() < 1e-9, "score {}", fams[0].score);
    assert!(!Family { sidebands: vec![side(-1, 5.0), side(1, -1.0)], ..fam.clone() }.present());
    assert!(!Family { side_claimed: vec![None, Some(Fault::Outer)], ..fam.clone() }.present());
    // The same lines about a ball's BSF are not a ball's train.
    assert!(!Family { fault: Fault::Ball, ..fam }.present());
}

/// An accepted ball: four harmonics 10 dB above significance and its
/// first cage orders about BSF significant (so it shows ±4 orders).
fn ball_showing_its_cage_orders(bsf: f64, ftf: f64) -> Family {
    Family {
        claimed_by: vec![None; 4],
        at_shaft: vec![false; 4],
        sidebands: vec![(1, -1, line(bsf - ftf, 6.0), bsf - ftf), (1, 1, line(bsf + ftf, 6.0), bsf + ftf)],
        side_claimed: vec![None; 2],
        harmonics: (1..=4).map(|h| line(h as f64 * bsf, 10.0)).collect(),
        fundamental_hz: bsf,
        ..Family::unlocated(Fault::Ball, bsf, "FTF", Some(ftf))
    }
}

/// A line at an accepted ball's cage order beside its fourth harmonic
/// is the ball's while it is no stronger than twice that carrier's
/// amplitude; far stronger, no modulation of the ball's strikes puts it
/// there, and it stays the other family's.
#[test]
fn a_sideband_stronger_than_its_carrier_is_anothers() {
    let (bsf, ftf) = (100.0, 12.0);
    let ball = ball_showing_its_cage_orders(bsf, ftf);
    let bpfi = 150.7;
    let inner = |amplitude: f64| Family {
        claimed_by: vec![None; 3],
        at_shaft: vec![false; 3],
        harmonics: vec![line(bpfi, 8.0), line(2.0 * bpfi, 5.0), Line { amplitude, ..line(4.0 * bsf + ftf, 4.0) }],
        fundamental_hz: bpfi,
        ..Family::unlocated(Fault::Inner, bpfi, "shaft", Some(31.0))
    };
    let mut strong = inner(4.0);
    claim(&ball, &mut strong, 1.0);
    assert_eq!(strong.claimed_by, vec![None, None, None]);
    let mut weak = inner(1.5);
    claim(&ball, &mut weak, 1.0);
    assert_eq!(weak.claimed_by, vec![None, None, Some(Fault::Ball)]);
}

/// Beside an accepted ball whose ±FTF orders are dense (it shows them),
/// an inner race keeps its BPFI line where it lies on 3 × BSF − FTF (a
/// sideband of the ball), but a further harmonic of it there goes to the
/// ball, and so does a defining line on a multiple of BSF itself.
#[test]
fn a_balls_cage_orders_do_not_take_a_races_defining_line() {
    let (bsf, ftf) = (261.95, 38.88);
    let ball = ball_showing_its_cage_orders(bsf, ftf);
    let bpfi = 3.0 * bsf - ftf + 0.3;
    let inner = |third: f64| Family {
        claimed_by: vec![None; 3],
        at_shaft: vec![false; 3],
        harmonics: vec![line(bpfi, 8.0), line(2.0 * bpfi, 5.0), line(third, 4.0)],
        fundamental_hz: bpfi,
        ..Family::unlocated(Fault::Inner, 747.3, "shaft", Some(92.26))
    };
    let mut fam = inner(9.0 * bsf + ftf);
    claim(&ball, &mut fam, 1.0);
    assert_eq!(fam.claimed_by, vec![None, None, Some(Fault::Ball)]);
    assert!(fam.present() && (fam.score - 13.0).abs() < 1e-9, "score {}", fam.score);
    let mut on_carrier = Family { harmonics: vec![line(3.0 * bsf, 8.0), line(6.0 * bsf, 5.0), line(11.5 * bsf, 4.0)], ..inner(0.0) };
    claim(&ball, &mut on_carrier, 1.0);
    assert_eq!(on_carrier.claimed_by, vec![Some(Fault::Ball), Some(Fault::Ball), None]);
}

/// An inner race meets the same ball again at shaft − FTF (140.4 Hz
/// in the simulated Niu bearing at 15,000 r/min, BPFI = 14 × 140.4 Hz):
/// where the model gives that rate, the train's lines at BPFI ±
/// (shaft − FTF), which unequal balls put there, are its own and not a
/// ball's at BSF ≈ 5 × 140.4 Hz (seen in a simulated inner spall under a
/// pure axial load: a ball family scoring 33 from them). Without the rate
/// only the shaft orders are the inner race's.
#[test]
fn an_inner_races_same_ball_orders_are_its_own() {
    let (shaft, ftf) = (250.0, 109.6);
    let meet = shaft - ftf;
    let bpfi = 14.0 * meet;
    let inner = Family {
        claimed_by: vec![None; 3],
        at_shaft: vec![false; 3],
        harmonics: (1..=3).map(|h| line(h as f64 * bpfi, 30.0)).collect(),
        fundamental_hz: bpfi,
        pattern_modulation_hz: Some(meet),
        ..Family::unlocated(Fault::Inner, bpfi, "shaft", Some(shaft))
    };
    let bsf = 5.0 * meet - 7.0;
    let ball = Family {
        claimed_by: vec![None; 3],
        at_shaft: vec![false; 3],
        harmonics: vec![line(bsf, -3.0), line(2.0 * bsf, 3.0), line(bpfi + meet, 12.0)],
        fundamental_hz: bsf,
        ..Family::unlocated(Fault::Ball, bsf, "FTF", Some(ftf))
    };
    let mut taken = ball.clone();
    claim(&inner, &mut taken, 5.0);
    assert_eq!(taken.claimed_by, vec![None, None, Some(Fault::Inner)]);
    let mut kept = ball;
    claim(&Family { pattern_modulation_hz: None, ..inner }, &mut kept, 5.0);
    assert_eq!(kept.claimed_by, vec![None, None, None]);
}

/// One train seen twice: an outer-race train at 313.6 Hz (expected 330,
/// −5 %) and a ball alias at BSF = 156.8 Hz (expected 150.3, +4.3 %) whose
/// odd lines are absent. With kinematic windows the alias without its
/// cage line loses, though nearer; with its cage line it is the train.
#[test]
fn a_ball_alias_without_its_cage_line_is_not_the_train() {
    let rate = 313.6;
    let outer = Family {
        claimed_by: vec![None; 3],
        at_shaft: vec![false; 3],
        harmonics: (1..=3).map(|h| line(h as f64 * rate, 15.0)).collect(),
        fundamental_hz: rate,
        ..Family::unlocated(Fault::Outer, 330.0, "", None)
    };
    let ball = Family {
        claimed_by: vec![None; 4],
        at_shaft: vec![false; 4],
        harmonics: (1..=4).map(|h| line(h as f64 * rate / 2.0, if h % 2 == 0 { 15.0 } else { -3.0 })).collect(),
        fundamental_hz: rate / 2.0,
        ..Family::unlocated(Fault::Ball, 150.3, "FTF", Some(23.6))
    };
    let detected = |ball: &Family| {
        let mut fams = [outer.clone(), ball.clone()];
        resolve(&mut fams, 1.0, false);
        fams.iter().filter(|f| f.score > 0.0).map(|f| f.fault).collect::<Vec<_>>()
    };
    assert_eq!(detected(&ball), vec![Fault::Outer]);
    assert_eq!(detected(&Family { cage: Some(line(23.6, 5.0)), ..ball }), vec![Fault::Ball]);
}

/// An accepted family takes lines at the modulation orders it shows: an
/// inner race whose ±2 shaft orders are noise does not explain a line at
/// its third order (a ball's there by chance); once its ±2 orders show,
/// a narrow load zone's farther orders are its own too.
#[test]
fn a_family_takes_lines_at_the_orders_it_shows() {
    let (shaft, bpfi) = (30.0, 162.0);
    let sides = |far: f64| {
        let mut v = Vec::new();
        for m in [-2i32, -1, 1, 2] {
            let excess = if m.abs() == 1 { 8.0 } else { far };
            v.push((1u32, m, line(bpfi + m as f64 * shaft, excess), bpfi + m as f64 * shaft));
        }
        v
    };
    let inner = |far: f64| Family {
        claimed_by: vec![None; 2],
        at_shaft: vec![false; 2],
        harmonics: vec![line(bpfi, 20.0), line(2.0 * bpfi, 12.0)],
        side_claimed: vec![None; 4],
        sidebands: sides(far),
        fundamental_hz: bpfi,
        ..Family::unlocated(Fault::Inner, bpfi, "shaft", Some(shaft))
    };
    let bsf = (bpfi + 3.0 * shaft) / 3.0;
    let ball = Family {
        claimed_by: vec![None; 3],
        at_shaft: vec![false; 3],
        harmonics: vec![line(bsf, -3.0), line(2.0 * bsf, 9.0), line(3.0 * bsf, 12.0)],
        fundamental_hz: bsf,
        ..Family::unlocated(Fault::Ball, bsf, "FTF", Some(11.0))
    };
    assert_eq!(shown_orders(&inner(-5.0)), 1);
    assert_eq!(shown_orders(&inner(4.0)), 4);
    let mut kept = ball.clone();
    claim(&inner(-5.0), &mut kept, 1.0);
    assert_eq!(kept.claimed_by, vec![None, None, None]);
    let mut taken = ball;
    claim(&inner(4.0), &mut taken, 1.0);
    assert_eq!(taken.claimed_by, vec![None, None, Some(Fault::Inner)]);
}
