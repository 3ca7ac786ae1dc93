//! Envelope analysis on synthetic bearing-fault signals whose truth is
//! known: location accuracy, diagnosis on every class, edge cases,
//! and the `ballpass envelope` command.
//!
//! Fault frequencies come from real presets: SKF 6205 at 1797 r/min (the
//! Case Western rig; BPFO 107.4 Hz) sampled at 25.6 kHz, and the Niu 2015
//! bearing at 6000 r/min (BPFO 590 Hz) sampled at 50 kHz as the simulator
//! writes. Records last 2 s (0.5 Hz bins). The true rates are offset from
//! the kinematic ones (skidding), so the search windows are exercised.

use std::process::Command;

use ballpass::bearing::Geometry;
use ballpass::config::load_case;
use ballpass::signal::config::{Band, EnvelopeConfig, EnvelopeError, FaultFrequencies};
use ballpass::signal::envelope::{Analyzer, Diagnosis, Report};
use ballpass::signal::synth::{Synth, SynthConfig};

const SKF_FS: f64 = 25_600.0;
const NIU_FS: f64 = 50_000.0;
const SECONDS: f64 = 2.0;

fn faults(preset: &str, rpm: f64) -> FaultFrequencies {
    let case = load_case(Some(preset), None, &[format!("operating.shaft_rpm={rpm}")]).unwrap();
    let g = Geometry::from_config(&case.bearing).unwrap();
    FaultFrequencies::from_geometry(&g, case.shaft_hz())
}

fn skf() -> FaultFrequencies {
    faults("skf6205", 1797.0)
}

fn niu() -> FaultFrequencies {
    faults("niu2015", 6000.0)
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Class {
    Outer,
    Inner,
    Ball,
    Noise,
}

/// A signal of `class` with the real fault rates offset from the kinematic
/// ones (outer −3 %, inner +1 %, ball −2 %), resonance at 4 kHz.
fn signal(class: Class, f: &FaultFrequencies, fs: f64, jitter: f64, snr_db: f64, gear: bool, seed: u64) -> Synth {
    let c = match class {
        Class::Outer => SynthConfig::outer(fs, SECONDS, 0.97 * f.bpfo_hz),
        Class::Inner => SynthConfig::inner(fs, SECONDS, 1.01 * f.bpfi_hz, f.shaft_hz),
        Class::Ball => SynthConfig::ball(fs, SECONDS, 0.98 * f.bsf_hz, 0.98 * f.ftf_hz),
        Class::Noise => SynthConfig::noise(fs, SECONDS),
    };
    let mut c = c.resonance(4_000.0, 0.1).jitter(jitter).seed(seed);
    if class != Class::Noise {
        c = c.snr_db(snr_db);
    }
    if gear {
        // A gear mesh (24 teeth on the shaft) 10 dB above the fault signal.
        c = c.gear(24.0 * f.shaft_hz, 10.0);
    }
    c.generate()
}

fn expected(class: Class) -> Diagnosis {
    match class {
        Class::Outer => Diagnosis::Outer,
        Class::Inner => Diagnosis::Inner,
        Class::Ball => Diagnosis::Ball,
        Class::Noise => Diagnosis::None,
    }
}

/// The located fault rate: BPFO, BPFI, or 2×BSF (the impulse rate of a ball fault).
fn located_rate(class: Class, r: &Report) -> f64 {
    let l = r.located.expect("fault frequencies were given");
    match class {
        Class::Outer => l.bpfo.freq_hz,
        Class::Inner => l.bpfi.freq_hz,
        Class::Ball => 2.0 * l.bsf.freq_hz,
        Class::Noise => f64::NAN,
    }
}

fn analyzer(len: usize, fs: f64, band: Band) -> Analyzer {
    Analyzer::new(len, fs, EnvelopeConfig { band, ..Default::default() }).unwrap()
}

const NIU_BAND: Band = Band::Fixed { lo_hz: 2_500.0, hi_hz: 7_000.0 };

#[test]
fn periodic_trains_are_located_within_0_02_hz() {
    // SNR −10 dB with the kurtogram's band (SKF) and a fixed band (Niu at
    // 590–820 Hz: the kurtogram cannot see such dense impulses at −10 dB).
    let cases = [
        (skf(), SKF_FS, Band::Auto, -10.0),
        (niu(), NIU_FS, NIU_BAND, -10.0),
        (niu(), NIU_FS, Band::Auto, -5.0),
    ];
    let mut worst = 0.0f64;
    for (f, fs, band, snr) in cases {
        let an = analyzer((fs * SECONDS) as usize, fs, band);
        for class in [Class::Outer, Class::Inner, Class::Ball] {
            for seed in 0..8 {
                let s = signal(class, &f, fs, 0.0, snr, false, seed);
                let r = an.analyze(&s.signal, &f).unwrap();
                assert_eq!(r.diagnosis, expected(class), "{class:?} seed {seed} fs {fs}: {:?}", r.evidence);
                let err = (located_rate(class, &r) - s.rate_hz).abs();
                // A ball fault's rate is 2×BSF: BSF itself is twice as close.
                let err = if class == Class::Ball { err / 2.0 } else { err };
                worst = worst.max(err);
                assert!(err < 0.02, "{class:?} seed {seed} fs {fs} {band:?}: located {:.4} Hz, true {:.4} Hz", located_rate(class, &r), s.rate_hz);
            }
        }
    }
    eprintln!("periodic trains: worst error {worst:.4} Hz (bin 0.5 Hz)");
}

#[test]
fn jittered_trains_are_located_within_0_1_percent_of_the_realised_rate() {
    // 1 % and 2 % random spacing: the impulse phase random-walks, so the
    // realised mean rate differs from the nominal one by more than 0.1 %.
    let f = niu();
    let an = analyzer((NIU_FS * SECONDS) as usize, NIU_FS, NIU_BAND);
    let mut worst = 0.0f64;
    let mut moved = 0.0f64;
    for jitter in [0.01, 0.02] {
        for class in [Class::Outer, Class::Inner, Class::Ball] {
            for seed in 0..6 {
                let s = signal(class, &f, NIU_FS, jitter, -5.0, false, 10 + seed);
                let r = an.analyze(&s.signal, &f).unwrap();
                assert_eq!(r.diagnosis, expected(class), "{class:?} jitter {jitter} seed {seed}: {:?}", r.evidence);
                let rel = (located_rate(class, &r) / s.realised_rate_hz - 1.0).abs();
                worst = worst.max(rel);
                moved = moved.max((s.realised_rate_hz / s.rate_hz - 1.0).abs());
                assert!(
                    rel < 1e-3,
                    "{class:?} jitter {jitter} seed {seed}: located {:.4} Hz, realised {:.4} Hz ({:.3} %)",
                    located_rate(class, &r),
                    s.realised_rate_hz,
                    100.0 * rel
                );
            }
        }
    }
    eprintln!("jittered trains: worst {:.4} % of the realised rate (which moved up to {:.3} % from nominal)", 100.0 * worst, 100.0 * moved);
}

#[test]
fn diagnosis_is_right_on_every_class_at_minus_10_db_with_a_gear() {
    for (name, f, fs, band) in [("skf6205", skf(), SKF_FS, Band::Auto), ("niu2015", niu(), NIU_FS, NIU_BAND)] {
        let an = analyzer((fs * SECONDS) as usize, fs, band);
        for class in [Class::Outer, Class::Inner, Class::Ball, Class::Noise] {
            for seed in 0..6 {
                let s = signal(class, &f, fs, 0.01, -10.0, true, 100 + seed);
                let r = an.analyze(&s.signal, &f).unwrap();
                assert_eq!(r.diagnosis, expected(class), "{name} {class:?} seed {seed}: {:#?}", r.evidence);
                let scores = r.fault_scores.unwrap();
                let best = scores.outer.max(scores.inner).max(scores.ball);
                if class == Class::Noise {
                    assert!(best < EnvelopeConfig::default().min_score, "{name} noise seed {seed}: {scores:?}");
                    assert!(r.bpfo_hz().is_none() && r.bpfi_hz().is_none() && r.bsf_hz().is_none(), "{name} noise seed {seed}: {:?}", r.located);
                }
            }
        }
    }
}

#[test]
fn inner_race_shows_shaft_sidebands_and_ball_ftf_sidebands() {
    let f = skf();
    let an = analyzer((SKF_FS * SECONDS) as usize, SKF_FS, Band::Auto);
    let inner = an.analyze(&signal(Class::Inner, &f, SKF_FS, 0.0, -5.0, false, 7).signal, &f).unwrap();
    let sides: Vec<_> = inner.peaks.iter().filter(|p| p.label.starts_with("BPFI") && p.sideband != 0 && p.significant).collect();
    assert!(sides.iter().any(|p| p.sideband == -1) && sides.iter().any(|p| p.sideband == 1), "{:?}", inner.peaks);
    for p in &sides {
        // h·BPFI ± shaft, to within a bin.
        let carrier = p.harmonic as f64 * inner.located.unwrap().bpfi.freq_hz;
        assert!((p.freq_hz - (carrier + p.sideband as f64 * f.shaft_hz)).abs() < 0.6, "{p:?}");
    }
    let ball = an.analyze(&signal(Class::Ball, &f, SKF_FS, 0.0, -5.0, false, 7).signal, &f).unwrap();
    assert!(ball.peaks.iter().any(|p| p.label == "BSF+1xFTF" && p.significant), "{:?}", ball.peaks);
    let ftf = ball.ftf_hz().expect("the cage frequency shows in a ball fault's SES");
    assert!((ftf - 0.98 * f.ftf_hz).abs() < 0.05, "FTF {ftf}");
    // The SES amplitudes are physical: the fundamental's line is below the squared envelope's mean.
    assert!(ball.peaks.iter().all(|p| p.amplitude.is_finite() && p.amplitude >= 0.0));
}

#[test]
fn whitening_keeps_the_diagnosis_with_a_gear_inside_the_band() {
    // A gear tone 20 dB above a slipping (1 %) outer-race train, inside the
    // demodulation band: its cross-terms with the impulses would swamp the
    // SES. The plain analysis takes it out as an isolated tone (no pair of
    // neighbours at a fault's spacing; without that step it called this
    // record something else). Pre-whitening flattens the tone as well; the
    // slipping train's spectrum is continuous (cyclostationary), so it survives.
    let f = skf();
    let s = SynthConfig::outer(SKF_FS, SECONDS, 0.97 * f.bpfo_hz).resonance(4_000.0, 0.1).jitter(0.01).snr_db(-5.0).gear(3_900.0, 20.0).seed(3).generate();
    let band = Band::Fixed { lo_hz: 2_500.0, hi_hz: 6_000.0 };
    let plain = Analyzer::new(s.signal.len(), SKF_FS, EnvelopeConfig { band, ..Default::default() }).unwrap().analyze(&s.signal, &f).unwrap();
    assert_eq!(plain.diagnosis, Diagnosis::Outer, "{:?}", plain.evidence);
    assert!(plain.evidence.iter().any(|e| e.starts_with("isolated tones removed") && e.contains("3900.0")), "{:?}", plain.evidence);
    let cfg = EnvelopeConfig { band, whiten: true, ..Default::default() };
    let r = Analyzer::new(s.signal.len(), SKF_FS, cfg).unwrap().analyze(&s.signal, &f).unwrap();
    assert!(r.whitened);
    assert_eq!(r.diagnosis, Diagnosis::Outer, "{:?}", r.evidence);
    assert!((r.bpfo_hz().unwrap() / s.realised_rate_hz - 1.0).abs() < 1e-3);
}

/// Long records (40 s at 12 kHz: 0.025 Hz bins) sum combs of many hundred
/// bins, where a noise sum's threshold must still hold: white noise with
/// shaft harmonics is healthy, and an inner race's train (its own impulses
/// here, not `synth`'s) is still found.
#[test]
fn long_records_keep_the_false_alarm_rate() {
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal, StandardNormal};
    let (fs, seconds) = (12_000.0, 40.0);
    let n = (fs * seconds) as usize;
    let f = skf();
    let analyzer = Analyzer::new(n, fs, EnvelopeConfig::default()).unwrap();
    let noise = |seed: u64| -> Vec<f64> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|i| {
                let t = i as f64 / fs;
                let shaft: f64 = (1..=5).map(|h| 0.3 * (std::f64::consts::TAU * f.shaft_hz * h as f64 * t + h as f64).sin()).sum();
                <StandardNormal as Distribution<f64>>::sample(&StandardNormal, &mut rng) + shaft
            })
            .collect::<Vec<f64>>()
    };
    for seed in 0..4 {
        let r = analyzer.analyze(&noise(seed), &f).unwrap();
        assert_eq!(r.diagnosis, Diagnosis::None, "healthy record {seed}: {:?}, scores {:?}", r.diagnosis, r.fault_scores);
    }
    // Impacts at BPFI (0.5 % spacing jitter) ringing 3 kHz (Q 10), their
    // strength following the shaft's turn, under noise of twice their RMS.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let jitter = Normal::new(0.0, 0.005).unwrap();
    let mut x = vec![0.0; n];
    let (fr, q) = (3_000.0, 10.0);
    let ring: Vec<f64> = (0..400)
        .map(|j| {
            let t = j as f64 / fs;
            (-std::f64::consts::PI * fr / q * t).exp() * (std::f64::consts::TAU * fr * t).sin()
        })
        .collect();
    let mut t = 0.0;
    while t < seconds {
        let k = (t * fs) as usize;
        let a = 1.0 + 0.8 * (std::f64::consts::TAU * f.shaft_hz * t).cos();
        for (j, r) in ring.iter().enumerate().filter(|(j, _)| k + j < n) {
            x[k + j] += a * r;
        }
        t += (1.0 + Distribution::<f64>::sample(&jitter, &mut rng)) / f.bpfi_hz;
    }
    let rms = (x.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
    let bed = noise(11);
    let faulty: Vec<f64> = x.iter().zip(&bed).map(|(v, b)| v / rms + 2.0 * b).collect();
    let r = analyzer.analyze(&faulty, &f).unwrap();
    assert_eq!(r.diagnosis, Diagnosis::Inner, "{:?}", r.fault_scores);
    assert!(r.detected.len() == 1, "{:?}", r.detected);
}

#[test]
fn batch_matches_single_signals_and_is_deterministic() {
    let f = skf();
    let an = analyzer((SKF_FS * SECONDS) as usize, SKF_FS, Band::Auto);
    let classes = [Class::Outer, Class::Inner, Class::Ball, Class::Noise, Class::Outer, Class::Ball];
    let signals: Vec<Vec<f64>> = classes.iter().enumerate().map(|(i, &c)| signal(c, &f, SKF_FS, 0.01, -5.0, false, i as u64).signal).collect();
    let rows: Vec<&[f64]> = signals.iter().map(Vec::as_slice).collect();
    let batch = an.analyze_batch(&rows, &[f]);
    let again = an.analyze_batch(&rows, &vec![f; rows.len()]);
    for (i, (b, c)) in batch.iter().zip(&classes).enumerate() {
        let b = b.as_ref().unwrap();
        let single = an.analyze(rows[i], &f).unwrap();
        assert_eq!(b.diagnosis, expected(*c));
        assert_eq!(serde_json::to_string(b).unwrap(), serde_json::to_string(&single).unwrap(), "row {i}");
        assert_eq!(serde_json::to_string(b).unwrap(), serde_json::to_string(again[i].as_ref().unwrap()).unwrap());
    }
    // Without a bearing: the band and the strongest lines, no diagnosis.
    let blind = an.analyze_batch(&rows[..1], &[]);
    let blind = blind[0].as_ref().unwrap();
    assert_eq!(blind.diagnosis, Diagnosis::Unknown);
    assert!(blind.fault_scores.is_none() && blind.located.is_none());
    let top = &blind.peaks[0];
    let bpfo = 0.97 * f.bpfo_hz;
    // The strongest line is a harmonic of the outer-race rate.
    let h = (top.freq_hz / bpfo).round();
    assert!(h >= 1.0 && (top.freq_hz - h * bpfo).abs() < 0.6, "{top:?}");
    assert!(blind.evidence[0].contains("--bearing"));
    let mismatch = an.analyze_batch(&rows, &[f, f]);
    assert!(matches!(mismatch[0], Err(EnvelopeError::FaultCount { got: 2, rows: 6 })));
}

#[test]
fn edge_cases_give_clear_errors() {
    let f = skf();
    let fs = SKF_FS;
    let n = (fs * SECONDS) as usize;
    let an = analyzer(n, fs, Band::Auto);
    let good = signal(Class::Outer, &f, fs, 0.0, 0.0, false, 1).signal;

    assert!(matches!(Analyzer::new(0, fs, EnvelopeConfig::default()), Err(EnvelopeError::Empty { .. })));
    assert!(matches!(an.analyze(&[], &f), Err(EnvelopeError::Empty { .. })));
    let e = an.analyze(&vec![3.5; n], &f).unwrap_err();
    assert!(matches!(e, EnvelopeError::Constant { .. }) && e.to_string().contains("constant"), "{e}");
    let mut nan = good.clone();
    nan[1234] = f64::NAN;
    let e = an.analyze(&nan, &f).unwrap_err();
    assert!(matches!(e, EnvelopeError::NonFinite { index: 1234, .. }), "{e}");
    assert!(e.to_string().contains("sample 1234") && e.to_string().contains("NaN"), "{e}");
    assert!(matches!(an.analyze(&good[..n - 1], &f), Err(EnvelopeError::LengthMismatch { .. })));

    // A sampling rate that puts BPFI (+15 %) above Nyquist.
    let slow = Analyzer::new(4096, 300.0, EnvelopeConfig::default()).unwrap();
    let e = slow.analyze(&good[..4096], &f).unwrap_err();
    assert!(matches!(e, EnvelopeError::FaultAboveNyquist { name: "BPFI", .. }), "{e}");
    assert!(e.to_string().contains("Nyquist") && e.to_string().contains("150"), "{e}");

    // Bands outside (0, fs/2), reversed, or too narrow for the fault frequencies.
    for (lo, hi) in [(0.0, 3000.0), (2000.0, 12_800.0), (5000.0, 4000.0), (-1.0, 100.0), (f64::NAN, 10.0)] {
        let e = Analyzer::new(n, fs, EnvelopeConfig { band: Band::Fixed { lo_hz: lo, hi_hz: hi }, ..Default::default() }).unwrap_err();
        assert!(matches!(e, EnvelopeError::BandOutside { .. }), "{lo}:{hi}: {e}");
        assert!(e.to_string().contains("12800"), "{e}");
    }
    let narrow = Analyzer::new(n, fs, EnvelopeConfig { band: Band::Fixed { lo_hz: 4000.0, hi_hz: 4100.0 }, ..Default::default() }).unwrap();
    let e = narrow.analyze(&good, &f).unwrap_err();
    assert!(matches!(e, EnvelopeError::BandNarrowerThanFault { .. }) && e.to_string().contains("widen"), "{e}");
    assert!(matches!(
        Analyzer::new(n, fs, EnvelopeConfig { band: Band::Fixed { lo_hz: 4000.0, hi_hz: 4002.0 }, ..Default::default() }),
        Err(EnvelopeError::BandTooNarrow { .. })
    ));

    // A record too short to resolve the shaft (and cage) frequency.
    let short = Analyzer::new(4096, fs, EnvelopeConfig::default()).unwrap();
    let e = short.analyze(&good[..4096], &f).unwrap_err();
    assert!(matches!(e, EnvelopeError::RecordTooShort { .. }), "{e}");
    assert!(e.to_string().contains("shaft") && e.to_string().contains("0.3353"), "{e}");

    // Invalid inputs to the analyzer itself.
    assert!(matches!(Analyzer::new(n, f64::NAN, EnvelopeConfig::default()), Err(EnvelopeError::SamplingRate { .. })));
    assert!(matches!(Analyzer::new(n, -5.0, EnvelopeConfig::default()), Err(EnvelopeError::SamplingRate { .. })));
    assert!(matches!(Analyzer::new(100, fs, EnvelopeConfig::default()), Err(EnvelopeError::TooShort { .. })));
    assert!(matches!(
        Analyzer::new(n, fs, EnvelopeConfig { search_window: 0.0, ..Default::default() }),
        Err(EnvelopeError::Config(_))
    ));
    let bad = FaultFrequencies { ftf_hz: -1.0, ..f };
    assert!(matches!(an.analyze(&good, &bad), Err(EnvelopeError::InvalidFault { name: "FTF", .. })));
    // "auto" and LO:HI parse; anything else says what is expected.
    assert_eq!("auto".parse::<Band>().unwrap(), Band::Auto);
    assert_eq!("2000:6000".parse::<Band>().unwrap(), Band::Fixed { lo_hz: 2000.0, hi_hz: 6000.0 });
    assert!("2000-6000".parse::<Band>().unwrap_err().contains("LO:HI"));
}

// ---- the command line -------------------------------------------------------

fn ballpass() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ballpass"))
}

fn write_csv(path: &std::path::Path, x: &[f64]) {
    let mut t = String::new();
    for v in x {
        t.push_str(&format!("{v}\n"));
    }
    std::fs::write(path, t).unwrap();
}

#[test]
fn cli_reports_json_for_a_signal_and_a_batch() {
    let dir = tempfile::tempdir().unwrap();
    let f = skf();
    let s = signal(Class::Inner, &f, SKF_FS, 0.0, -5.0, false, 21);
    let csv = dir.path().join("accel.csv");
    let mut t = String::from("time_s,accel\n");
    for (i, v) in s.signal.iter().enumerate() {
        t.push_str(&format!("{},{v}\n", i as f64 / SKF_FS));
    }
    std::fs::write(&csv, t).unwrap();
    let png = dir.path().join("ses.png");
    let out = ballpass()
        .args(["envelope", csv.to_str().unwrap(), "--fs", "25600", "--bearing", "skf6205", "--shaft-hz", "29.95", "--column", "accel", "--json", "--plot"])
        .arg(&png)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["diagnosis"], "inner");
    assert_eq!(v["band_hz"].as_array().unwrap().len(), 2);
    for key in ["outer", "inner", "ball"] {
        assert!(v["fault_scores"][key].is_number(), "{key}");
    }
    let peaks = v["peaks"].as_array().unwrap();
    let bpfi = peaks.iter().find(|p| p["label"] == "BPFI" && p["harmonic"] == 1).unwrap();
    for key in ["freq_hz", "expected_hz", "amplitude"] {
        assert!(bpfi[key].is_number(), "{key}");
    }
    assert!((bpfi["freq_hz"].as_f64().unwrap() - s.rate_hz).abs() < 0.02);
    assert!(std::fs::metadata(&png).unwrap().len() > 10_000, "the plot is written");

    // A batch: a 2-D .npy of three rows gives an array.
    let rows: Vec<f64> = (0..3).flat_map(|i| signal([Class::Outer, Class::Ball, Class::Noise][i], &f, SKF_FS, 0.0, -5.0, false, i as u64).signal).collect();
    let npy = dir.path().join("batch.npy");
    ballpass::io::npy::write_f64_2d(&npy, 3, &rows).unwrap();
    let out = ballpass().args(["envelope", npy.to_str().unwrap(), "--fs", "25600", "--bearing", "skf6205", "--shaft-hz", "29.95", "--json"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let d: Vec<&str> = v.as_array().unwrap().iter().map(|r| r["diagnosis"].as_str().unwrap()).collect();
    assert_eq!(d, ["outer", "ball", "none"]);

    // No bearing: the band and the lines, and a clear word on the diagnosis.
    let out = ballpass().args(["envelope", npy.to_str().unwrap(), "--fs", "25600"]).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("band") && text.contains("--bearing"), "{text}");
}

#[test]
fn cli_errors_name_the_problem() {
    let dir = tempfile::tempdir().unwrap();
    let nan = dir.path().join("nan.csv");
    std::fs::write(&nan, "x\n1\n2\nnan\n4\n").unwrap();
    let check = |args: &[&str], needle: &str| {
        let out = ballpass().arg("envelope").args(args).output().unwrap();
        assert!(!out.status.success(), "{args:?} should fail");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    };
    check(&[nan.to_str().unwrap(), "--fs", "1000"], "line 4");
    check(&["/no/such/file.csv", "--fs", "1000"], "/no/such/file.csv");
    let empty = dir.path().join("empty.csv");
    std::fs::write(&empty, "").unwrap();
    check(&[empty.to_str().unwrap(), "--fs", "1000"], "no samples");
    let junk = dir.path().join("junk.npy");
    std::fs::write(&junk, "not an array").unwrap();
    check(&[junk.to_str().unwrap(), "--fs", "1000"], "junk.npy");
    let ok = dir.path().join("ok.csv");
    write_csv(&ok, &signal(Class::Outer, &skf(), SKF_FS, 0.0, 0.0, false, 2).signal);
    check(&[ok.to_str().unwrap()], "--fs is required");
    check(&[ok.to_str().unwrap(), "--fs", "25600", "--band", "0:20000"], "fs/2 = 12800");
    check(&[ok.to_str().unwrap(), "--fs", "25600", "--bearing", "skf6205"], "--shaft-hz");
    check(&[ok.to_str().unwrap(), "--fs", "300", "--bearing", "skf6205", "--shaft-hz", "29.95"], "Nyquist");
}

/// The accuracy figures over many seeds (not run by default):
/// `cargo test --release --test envelope -- --ignored --nocapture`.
#[test]
#[ignore]
fn accuracy_over_many_seeds() {
    let seeds = 40;
    let cases: [(&str, FaultFrequencies, f64, Band, f64, f64); 6] = [
        ("skf6205 periodic -10 dB, kurtogram", skf(), SKF_FS, Band::Auto, 0.0, -10.0),
        ("skf6205 1% jitter -10 dB, kurtogram", skf(), SKF_FS, Band::Auto, 0.01, -10.0),
        ("niu2015 periodic -10 dB, 2.5-7 kHz", niu(), NIU_FS, NIU_BAND, 0.0, -10.0),
        ("niu2015 periodic -5 dB, kurtogram", niu(), NIU_FS, Band::Auto, 0.0, -5.0),
        ("niu2015 2% jitter -5 dB, 2.5-7 kHz", niu(), NIU_FS, NIU_BAND, 0.02, -5.0),
        ("niu2015 2% jitter -10 dB, 2.5-7 kHz", niu(), NIU_FS, NIU_BAND, 0.02, -10.0),
    ];
    for (name, f, fs, band, jitter, snr) in cases {
        let an = analyzer((fs * SECONDS) as usize, fs, band);
        for class in [Class::Outer, Class::Inner, Class::Ball, Class::Noise] {
            let (mut right, mut worst_hz, mut worst_rel) = (0, 0.0f64, 0.0f64);
            for seed in 0..seeds {
                let s = signal(class, &f, fs, jitter, snr, false, 1000 + seed);
                let r = an.analyze(&s.signal, &f).unwrap();
                right += (r.diagnosis == expected(class)) as usize;
                if class != Class::Noise {
                    let truth = if jitter > 0.0 { s.realised_rate_hz } else { s.rate_hz };
                    let div = if class == Class::Ball { 2.0 } else { 1.0 };
                    worst_hz = worst_hz.max((located_rate(class, &r) - truth).abs() / div);
                    worst_rel = worst_rel.max((located_rate(class, &r) / truth - 1.0).abs());
                }
            }
            eprintln!("{name:38} {class:6?}: diagnosis {right}/{seeds}, worst {worst_hz:.4} Hz = {:.4} %", 100.0 * worst_rel);
        }
    }
}
