//! The envelope analysis on records from an independent generator
//! (tests/faultgen: its own kinematics, impact timing and structural
//! response, no code shared with `ballpass::signal`): diagnosis accuracy
//! per condition, the false-alarm rate on healthy records, and frequency
//! errors. The analysis runs as a user runs it: default configuration, the
//! bearing's kinematic frequencies, the record's own length and rate.
//!
//! - default suite: a seeded subset of the evaluation set;
//! - `--ignored benchmark_full`: the whole evaluation set (`BENCH_RECORDS`,
//!   default 4000), and the same with a gear on a shaft the analysis is not
//!   told about;
//! - `BENCH_ORACLE_BAND=1`: every record demodulated in its true resonance band;
//! - `--ignored calibrate`: the best family score on the healthy
//!   calibration set (its own seeds), from which the threshold comes.

mod faultgen;

use ballpass::signal::config::EnvelopeConfig;
use faultgen::bench::{self, Analyzers};

/// The configuration under test (development: `BENCH_MIN_SCORE` overrides the threshold).
fn config() -> EnvelopeConfig {
    let mut c = EnvelopeConfig::default();
    if let Some(v) = std::env::var("BENCH_MIN_SCORE").ok().and_then(|v| v.parse().ok()) {
        c.min_score = v;
    }
    if let Some(v) = std::env::var("BENCH_MIN_SECOND").ok().and_then(|v| v.parse().ok()) {
        c.min_second_score = v;
    }
    c
}

fn count(default: usize) -> usize {
    std::env::var("BENCH_RECORDS").ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// The figures the default suite holds the analysis to on its subset (the
/// full benchmark's report is in docs/envelope.md).
const SUBSET_RECORDS: usize = 320;
const SUBSET_MIN_ACCURACY: f64 = 0.70;
const MAX_FALSE_ALARM: f64 = 0.02;
/// What the full benchmark's 4000 records measure, as README quotes it.
const README_ACCURACY: f64 = 0.84425;
const README_FALSE_ALARM: f64 = 0.0062;

#[test]
fn benchmark_subset() {
    let analyzers = Analyzers::new(config());
    let out = bench::evaluate(bench::EVALUATION_SET, 0..SUBSET_RECORDS, false, &analyzers);
    let (text, s) = bench::table(&out, -6.0);
    eprintln!("{text}");
    assert!(s.false_alarm <= MAX_FALSE_ALARM, "healthy records called faulty: {:.1} %", 100.0 * s.false_alarm);
    assert!(s.accuracy >= SUBSET_MIN_ACCURACY, "accuracy {:.1} %", 100.0 * s.accuracy);
    assert!(s.periodic_median_hz <= 0.02, "periodic trains: median error {:.4} Hz", s.periodic_median_hz);
    assert!(s.jittered_median_rel <= 5e-4, "jittered trains: median error {:.4} %", 100.0 * s.jittered_median_rel);
}

/// A wandering train that its lines at the record's resolution do not show
/// is found in the envelope order-tracked on its own rate: evaluation record
/// 367, an inner race at −10 dB with a 2 % RMS rate wander (BPFI about
/// 220 Hz, harmonic h spread over ± 4 h Hz in its 1 s record). Its BPFI is
/// the tracked phase's mean rate: within 1 % of the realised one (0.45 %
/// above it), the phase of windows short enough to follow the wander
/// walking with their noise (the reference line is just significant).
/// Evaluation record `index`, checked to be of `class` and `timing`,
/// analysed as the benchmark analyses it.
fn analyzed(index: usize, class: &str, timing: &str) -> (faultgen::Record, ballpass::signal::envelope::Report) {
    let case = bench::draw(bench::EVALUATION_SET, index, false);
    assert_eq!((case.factor("class"), case.factor("timing")), (class, timing));
    let rec = case.spec.generate();
    let r = ballpass::signal::envelope::Analyzer::new(rec.signal.len(), case.spec.fs, config()).unwrap().analyze(&rec.signal, &bench::faults(&rec)).unwrap();
    (rec, r)
}

#[test]
fn wandering_rate_found_by_order_tracking() {
    use ballpass::signal::envelope::Fault;
    let (rec, r) = analyzed(367, "inner", "wander 2%");
    assert_eq!(r.detected, vec![Fault::Inner], "{:#?}", r.evidence);
    assert!(r.evidence.iter().any(|e| e.starts_with("inner:") && e.contains("order-tracked")), "{:#?}", r.evidence);
    let located = r.located.as_ref().unwrap().bpfi.freq_hz;
    let truth = rec.truth[0].realised_hz;
    assert!((located / truth - 1.0).abs() < 1e-2, "BPFI {located:.4} Hz, realised mean rate {truth:.4} Hz");
}

/// A second fault whose lines lie between the first's dense modulation
/// orders is found beside it: evaluation record 3735, a ball (2 × BSF 1254 Hz,
/// FTF 100 Hz) and an inner race (BPFI 1942 Hz) at +10 dB, strictly periodic.
/// The ball's notch (±12 cage orders about every BSF harmonic) took the
/// BPFI line and its second harmonic with the skirts of orders beside them,
/// and the chain called the ball alone; the notch now keeps another family's
/// own sharp peaks off the ball's pattern.
#[test]
fn a_second_fault_beside_dense_cage_orders() {
    use ballpass::signal::envelope::Fault;
    let (rec, r) = analyzed(3735, "inner+ball", "periodic");
    let mut detected = r.detected.clone();
    detected.sort_by_key(|f| *f as u8);
    assert_eq!(detected, vec![Fault::Inner, Fault::Ball], "{:#?}", r.evidence);
    let located = r.located.as_ref().unwrap();
    for (hz, truth) in [(located.bpfi.freq_hz, rec.truth[0].realised_hz), (2.0 * located.bsf.freq_hz, rec.truth[1].realised_hz)] {
        assert!((hz - truth).abs() < 0.05, "located {hz:.4} Hz, truth {truth:.4} Hz");
    }
}

/// Where the best-ranked band shows no fault, the runner-up band is looked
/// at: evaluation record 1109, a strictly periodic outer-race train (BPFO
/// 44.46 Hz) ringing an 8.5 kHz mode of Q 5 at −6 dB, among random shocks.
/// The ranking chose the band [2133, 2666] Hz, which shows no fault; the
/// runner-up, [8000, 8800] Hz inside the resonance, finds it, located within
/// 0.02 Hz.
#[test]
fn the_runner_up_band_when_the_chosen_one_shows_no_fault() {
    use ballpass::signal::envelope::Fault;
    let (rec, r) = analyzed(1109, "outer", "periodic");
    assert_eq!(r.detected, vec![Fault::Outer], "{:#?}", r.evidence);
    assert!(r.evidence.iter().any(|e| e.contains("runner-up")), "{:#?}", r.evidence);
    let located = r.located.as_ref().unwrap().bpfo.freq_hz;
    let truth = rec.truth[0].realised_hz;
    assert!((located - truth).abs() < 0.02, "BPFO {located:.4} Hz, truth {truth:.4} Hz");
}

#[test]
#[ignore]
fn benchmark_full() {
    let n = count(4000);
    let analyzers = Analyzers::new(config());
    let t = std::time::Instant::now();
    let out = bench::evaluate(bench::EVALUATION_SET, 0..n, false, &analyzers);
    let (text, summary) = bench::table(&out, -6.0);
    eprintln!("{text}\n{n} records in {:.1} s", t.elapsed().as_secs_f64());
    // The figures README and docs/envelope.md quote for the default 4000 records.
    if n == 4000 {
        assert!(summary.accuracy >= README_ACCURACY, "accuracy {:.2} % below the {:.1} % quoted", 100.0 * summary.accuracy, 100.0 * README_ACCURACY);
        assert!(summary.false_alarm <= README_FALSE_ALARM, "healthy records called faulty {:.2} % above the {:.2} % quoted", 100.0 * summary.false_alarm, 100.0 * README_FALSE_ALARM);
    }
    if let Ok(limit) = std::env::var("BENCH_MISSES") {
        for o in out.iter().filter(|o| !o.right).take(limit.parse().unwrap_or(200)) {
            let f: Vec<&str> = o.case.factors.iter().map(|f| f.1.as_str()).collect();
            eprintln!(
                "MISS {} {} own SNR {:.1?} -> {:?} scores {:.1?} band {:.0?} {:?} {:?}",
                o.case.index,
                f.join("|"),
                o.truth.iter().map(|t| t.snr_db).collect::<Vec<_>>(),
                o.detected,
                o.scores,
                o.band_hz,
                o.error,
                o.rates.iter().map(|r| (r.1.map(|v| (v * 1000.0).round() / 1000.0), (r.2 * 1000.0).round() / 1000.0)).collect::<Vec<_>>()
            );
        }
    }
    if std::env::var("BENCH_SKIP_FOREIGN").is_err() {
        let m = (n / 4).max(100);
        let out = bench::evaluate_foreign_gear(bench::EVALUATION_SET, 0..m, &analyzers);
        let (text, _) = bench::table(&out, -6.0);
        eprintln!("with a gear on another shaft (its speed not given to the analysis):\n{text}");
    }
}

/// The diagnosis threshold from the false-alarm rate on healthy records:
/// the quantiles of the best family score over the healthy calibration set
/// (its own seeds, never the evaluation set's).
/// `cargo test --release --test envelope_benchmark -- --ignored calibrate --nocapture`.
#[test]
#[ignore]
fn calibrate() {
    let n = count(2000);
    let analyzers = Analyzers::new(config());
    let scores: Vec<(f64, String)> = bench::healthy_scores(bench::CALIBRATION_SET, 0..n, &analyzers);
    let mut v: Vec<f64> = scores.iter().map(|s| s.0).collect();
    v.sort_by(|a, b| a.total_cmp(b));
    for p in [0.5, 0.9, 0.95, 0.98, 0.99, 0.995, 0.999] {
        eprintln!("healthy best-family score, {:5.1} %: {:.2}", 100.0 * p, v[((v.len() - 1) as f64 * p).round() as usize]);
    }
    for cond in ["none", "tones", "gear", "shocks", "shaft harmonics", "all"] {
        let sel: Vec<f64> = scores.iter().filter(|s| s.1.contains(&format!("(\"interference\", \"{cond}\")"))).map(|s| s.0).collect();
        let fa = |t: f64| 100.0 * sel.iter().filter(|&&v| v >= t).count() as f64 / sel.len().max(1) as f64;
        eprintln!("  {cond:16} n {:4}: called faulty at a threshold of 6: {:.1} %, 10: {:.1} %, 20: {:.1} %", sel.len(), fa(6.0), fa(10.0), fa(20.0));
    }
    let mut top: Vec<&(f64, String)> = scores.iter().collect();
    top.sort_by(|a, b| b.0.total_cmp(&a.0));
    for s in top.iter().take(10) {
        eprintln!("  {:.2} {}", s.0, s.1);
    }
}

/// Development aid: `BENCH_SHOW=i,j,… cargo test --release --test envelope_benchmark -- --ignored show --nocapture`
/// (`BENCH_CALIBRATION=1`: records of the healthy calibration set;
/// `BENCH_FOREIGN=1`: with the gear on another shaft; `BENCH_DUMP=DIR`: each
/// record written as `DIR/rec<i>.npy`, to look at with numpy).
#[test]
#[ignore]
fn show() {
    use ballpass::signal::envelope::Analyzer;
    let Ok(list) = std::env::var("BENCH_SHOW") else { return };
    for i in list.split(',').map(|v| v.trim().parse::<usize>().unwrap()) {
        let healthy = std::env::var("BENCH_CALIBRATION").is_ok();
        let foreign = std::env::var("BENCH_FOREIGN").is_ok();
        let case = bench::draw_with(if healthy { bench::CALIBRATION_SET } else { bench::EVALUATION_SET }, i, healthy, foreign);
        let rec = case.spec.generate();
        let f = bench::faults(&rec);
        if let Ok(dir) = std::env::var("BENCH_DUMP") {
            std::fs::create_dir_all(&dir).unwrap();
            ballpass::io::npy::write_f64_2d(&std::path::Path::new(&dir).join(format!("rec{i}.npy")), 1, &rec.signal).unwrap();
        }
        eprintln!("== record {i}: {:?}\n   truth {:?}\n   faults {:?}\n   spec {:?}", case.factors, rec.truth, f, case.spec);
        let cfg = match bench::oracle_band(&case, &f) {
            Some(band) => ballpass::signal::config::EnvelopeConfig { band, ..config() },
            None => config(),
        };
        match Analyzer::new(rec.signal.len(), case.spec.fs, cfg).unwrap().analyze(&rec.signal, &f) {
            Ok(r) => eprintln!(
                "   band {:?} K {:.2} clipped {:.5} -> {:?} {:?}\n   {:#?}\n   {:?}",
                r.band_hz,
                r.kurtosis,
                r.clipped_fraction,
                r.detected,
                r.fault_scores,
                r.evidence,
                r.peaks.iter().filter(|p| p.significant).map(|p| (p.label.clone(), p.harmonic, (p.freq_hz * 100.0).round() / 100.0, (p.snr_db * 10.0).round() / 10.0)).collect::<Vec<_>>()
            ),
            Err(e) => eprintln!("   {e}"),
        }
    }
}

/// The threshold for a second family: the quantiles of the best score of a
/// family other than the true one on one-fault records of the calibration
/// set whose fault was found (what a second, absent fault scores).
/// `cargo test --release --test envelope_benchmark -- --ignored calibrate_second --nocapture`.
#[test]
#[ignore]
fn calibrate_second() {
    let n = count(3000);
    let analyzers = Analyzers::new(config());
    let cases: Vec<bench::Case> = (0..n).map(|i| bench::draw(bench::CALIBRATION_SET, i, false)).filter(|c| matches!(c.factor("class"), "outer" | "inner" | "ball")).collect();
    let mut v: Vec<f64> = cases
        .iter()
        .map(|c| bench::evaluate_one(c, &analyzers))
        .filter(|o| o.detected.contains(&match o.case.factor("class") { "outer" => ballpass::signal::envelope::Fault::Outer, "inner" => ballpass::signal::envelope::Fault::Inner, _ => ballpass::signal::envelope::Fault::Ball }))
        .map(|o| {
            let t = match o.case.factor("class") { "outer" => 0, "inner" => 1, _ => 2 };
            (0..3).filter(|&j| j != t).map(|j| o.scores[j]).fold(0.0, f64::max)
        })
        .collect();
    v.sort_by(|a, b| a.total_cmp(b));
    eprintln!("{} one-fault records found", v.len());
    for p in [0.5, 0.9, 0.95, 0.98, 0.99] {
        eprintln!("best other-family score, {:5.1} %: {:.2}", 100.0 * p, v[((v.len() - 1) as f64 * p).round() as usize]);
    }
}

/// Development aid for changes that must leave the analysis unchanged:
/// `BENCH_RECORDS_OUT=DIR BENCH_RECORDS=n cargo test --release --test envelope_benchmark -- --ignored write_records`
/// writes the first n evaluation records whose bearing is a preset as
/// `DIR/rec<i>.npy`, and `DIR/list.txt` with a line `i fs preset shaft_hz`
/// per record, so that two builds' `ballpass envelope --json` reports on
/// them can be compared byte for byte (the records come from the
/// independent generator, whatever the analysis).
#[test]
#[ignore]
fn write_records() {
    let Ok(dir) = std::env::var("BENCH_RECORDS_OUT") else { return };
    let dir = std::path::Path::new(&dir);
    std::fs::create_dir_all(dir).unwrap();
    let preset = |name: &str| match name {
        "6205" => Some("skf6205"),
        "7014-like" => Some("niu2015"),
        "ER-12K" => Some("mfs-rotor-3/4in"),
        "7018-like" => Some("h7018c"),
        _ => None,
    };
    let mut list = String::new();
    let mut i = 0;
    let mut written = 0;
    while written < count(96) {
        let case = bench::draw(bench::EVALUATION_SET, i, false);
        if let Some(p) = preset(case.spec.bearing.name) {
            let rec = case.spec.generate();
            ballpass::io::npy::write_f64_2d(&dir.join(format!("rec{i}.npy")), 1, &rec.signal).unwrap();
            list += &format!("{i} {} {p} {}\n", case.spec.fs, rec.kinematics.shaft);
            written += 1;
        }
        i += 1;
    }
    std::fs::write(dir.join("list.txt"), list).unwrap();
}
