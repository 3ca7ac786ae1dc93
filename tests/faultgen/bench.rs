//! The benchmark over generated records: random conditions (every factor
//! drawn independently per record, from the record set's seed and the
//! record's index alone), the analysis of each record as a user would run
//! it (default configuration, the bearing's kinematic frequencies), and
//! accuracy tables per condition.

use std::collections::{BTreeMap, HashMap};
use std::sync::{Arc, Mutex};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;
use rayon::prelude::*;

use ballpass::signal::config::{EnvelopeConfig, FaultFrequencies};
use ballpass::signal::envelope::{Analyzer, Fault, Report};

use super::{Bearing, Defect, Gear, Record, Spec, Timing, BEARINGS};

/// Independent record sets: the healthy calibration set and the evaluation set never share a seed.
pub const CALIBRATION_SET: u64 = 0xCA11B;
pub const EVALUATION_SET: u64 = 0xE7A1;

pub const SNR_LEVELS: [f64; 7] = [-10.0, -8.0, -6.0, -3.0, 0.0, 5.0, 10.0];

/// One record of the benchmark and the levels of its factors.
#[derive(Clone, Debug)]
pub struct Case {
    pub index: usize,
    pub spec: Spec,
    pub factors: Vec<(&'static str, String)>,
}

impl Case {
    pub fn factor(&self, name: &str) -> &str {
        self.factors.iter().find(|f| f.0 == name).map(|f| f.1.as_str()).unwrap_or("")
    }
}

fn class_name(d: &[(Defect, f64)]) -> String {
    if d.is_empty() {
        return "none".into();
    }
    d.iter().map(|(d, _)| format!("{d:?}").to_lowercase()).collect::<Vec<_>>().join("+")
}

/// Draws record `index` of `set`. `healthy_only` keeps every factor's draw but removes the defects.
pub fn draw(set: u64, index: usize, healthy_only: bool) -> Case {
    draw_with(set, index, healthy_only, false)
}

/// As [`draw`]; `foreign_gear` adds a gear mesh on another shaft (sidebands
/// at a rotation rate the analysis does not know) to every record.
pub fn draw_with(set: u64, index: usize, healthy_only: bool, foreign_gear: bool) -> Case {
    let mut rng = ChaCha12Rng::seed_from_u64(set.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ index as u64);
    let bearing: Bearing = BEARINGS[rng.random_range(0..BEARINGS.len())];
    let fs: f64 = [12_000.0, 25_600.0, 48_000.0, 51_200.0][rng.random_range(0..4)];
    let resonance_hz = rng.random_range(2_000.0..(0.4 * fs).min(12_000.0));
    let q = [5.0, 10.0, 20.0, 40.0][rng.random_range(0..4)];
    // Shaft speed: log-uniform in what this bearing, resonance and rate allow.
    let k1 = bearing.kinematics(1.0);
    let highest = k1.bpfi.max(2.0 * k1.bsf);
    let hi = (250.0f64).min(resonance_hz / (4.0 * highest)).min(fs / (12.0 * highest));
    let lo = 8.0f64.min(hi);
    let shaft_hz = (lo.ln() + rng.random::<f64>() * (hi.ln() - lo.ln())).exp();
    let k = bearing.kinematics(shaft_hz);
    // Records: at least 1 s and 10 cage periods, at most 4 s.
    let duration = (10.0 / k.ftf).clamp(1.0, 4.0);
    let len = (duration * fs).round() as usize;

    let u: f64 = rng.random();
    let mut defects: Vec<Defect> = match u {
        u if u < 0.25 => vec![],
        u if u < 0.45 => vec![Defect::Outer],
        u if u < 0.65 => vec![Defect::Inner],
        u if u < 0.85 => vec![Defect::Ball],
        u if u < 0.90 => vec![Defect::Outer, Defect::Inner],
        u if u < 0.95 => vec![Defect::Outer, Defect::Ball],
        _ => vec![Defect::Inner, Defect::Ball],
    };
    if healthy_only {
        defects.clear();
    }
    let defects: Vec<(Defect, f64)> = defects.into_iter().map(|d| (d, rng.random_range(-0.05..0.05))).collect();
    let (timing_name, timing) = match rng.random_range(0..7) {
        0 => ("periodic", Timing { iid: 0.0, wander: 0.0 }),
        1 => ("iid 0.5%", Timing { iid: 0.005, wander: 0.0 }),
        2 => ("iid 1%", Timing { iid: 0.01, wander: 0.0 }),
        3 => ("iid 2%", Timing { iid: 0.02, wander: 0.0 }),
        4 => ("wander 0.5%", Timing { iid: 0.0, wander: 0.005 }),
        5 => ("wander 2%", Timing { iid: 0.0, wander: 0.02 }),
        _ => ("iid 1% + wander 1%", Timing { iid: 0.01, wander: 0.01 }),
    };
    let snr_db = SNR_LEVELS[rng.random_range(0..SNR_LEVELS.len())];
    let coloured = rng.random::<f64>() < 0.5;
    let (coloured_share, colour_pole) = if coloured { (rng.random_range(0.5..0.9), rng.random_range(0.9..0.995)) } else { (0.0, 0.0) };
    let second_mode = (rng.random::<f64>() < 0.5).then(|| (resonance_hz * rng.random_range(1.3..2.0), rng.random_range(5.0..30.0), rng.random_range(0.2..0.8)));
    let second_mode = second_mode.filter(|m| m.0 < 0.45 * fs);

    let interference = ["none", "tones", "gear", "shocks", "shaft harmonics", "all"][rng.random_range(0..6)];
    let mut tones = Vec::new();
    let mut gear = None;
    let mut shaft_harmonics = 0.0;
    let mut shocks = 0.0;
    let mut shock_strength = 0.0;
    if matches!(interference, "tones" | "all") {
        for _ in 0..rng.random_range(1..=2) {
            // Half of them inside the resonance, where they hurt most.
            let f = if rng.random::<f64>() < 0.5 { resonance_hz * rng.random_range(0.7..1.3) } else { rng.random_range(100.0..0.45 * fs) };
            tones.push((f.min(0.45 * fs), rng.random_range(0.5..2.0) * std::f64::consts::SQRT_2));
        }
    }
    if matches!(interference, "gear" | "all") {
        // A gear on the bearing's shaft: mesh at teeth × shaft, sidebands at ± shaft.
        let teeth = rng.random_range(15..80) as f64;
        let mesh_hz = (teeth * shaft_hz).min(0.3 * fs);
        gear = Some(Gear { mesh_hz, gear_hz: shaft_hz, power_db: rng.random_range(0.0..10.0) });
    }
    if foreign_gear {
        // A gear on another shaft, whose speed the analysis is not told.
        let gear_hz = shaft_hz * rng.random_range(0.3..3.0);
        let teeth = rng.random_range(15..80) as f64;
        gear = Some(Gear { mesh_hz: (teeth * gear_hz).min(0.3 * fs), gear_hz, power_db: rng.random_range(0.0..10.0) });
    }
    if matches!(interference, "shaft harmonics" | "all") {
        shaft_harmonics = rng.random_range(3.0..30.0);
    }
    if matches!(interference, "shocks" | "all") {
        shocks = rng.random_range(1.0..5.0);
        shock_strength = rng.random_range(3.0..10.0);
    }
    let spec = Spec {
        fs,
        len,
        bearing,
        shaft_hz,
        defects: defects.clone(),
        timing,
        resonance_hz,
        q,
        second_mode,
        strength_scatter: rng.random_range(0.05..0.3),
        load_zone: rng.random_range(0.3..1.0),
        snr_db,
        coloured_share,
        colour_pole,
        tones,
        gear,
        shaft_harmonics,
        shocks,
        shock_strength,
        seed: rng.random(),
    };
    let band = |f: f64| if f < 4_000.0 { "2-4 kHz" } else if f < 8_000.0 { "4-8 kHz" } else { "8-12 kHz" };
    let factors = vec![
        ("class", class_name(&defects)),
        ("snr", format!("{snr_db:+} dB")),
        ("timing", timing_name.to_string()),
        ("resonance", band(resonance_hz).to_string()),
        ("Q", format!("{q}")),
        ("interference", interference.to_string()),
        ("noise", if coloured { "coloured" } else { "white" }.to_string()),
        ("bearing", bearing.name.to_string()),
        ("shaft", if shaft_hz < 20.0 { "< 20 Hz" } else if shaft_hz < 60.0 { "20-60 Hz" } else { "> 60 Hz" }.to_string()),
        ("fs", format!("{fs}")),
    ];
    Case { index, spec, factors }
}

/// What the analysis made of one record.
#[derive(Clone, Debug)]
pub struct Outcome {
    pub case: Case,
    pub truth: Vec<super::Truth>,
    pub detected: Vec<Fault>,
    pub diagnosis: String,
    pub right: bool,
    /// Per true defect: (defect, located rate, truth used, periodic?).
    pub rates: Vec<(Defect, Option<f64>, f64, bool)>,
    pub error: Option<String>,
    /// Family scores (outer, inner, ball) and the band chosen.
    pub scores: [f64; 3],
    pub band_hz: [f64; 2],
}

fn fault_of(d: Defect) -> Fault {
    match d {
        Defect::Outer => Fault::Outer,
        Defect::Inner => Fault::Inner,
        Defect::Ball => Fault::Ball,
    }
}

pub fn faults(r: &Record) -> FaultFrequencies {
    let k = r.kinematics;
    FaultFrequencies { shaft_hz: k.shaft, bpfo_hz: k.bpfo, bpfi_hz: k.bpfi, bsf_hz: k.bsf, ftf_hz: k.ftf }
}

const MAX_CACHED_ANALYZERS: usize = 32;

/// Analyzers are costly to plan: one per (length, rate), shared.
#[derive(Default)]
pub struct Analyzers {
    map: Mutex<HashMap<(usize, u64), Arc<Analyzer>>>,
    pub cfg: EnvelopeConfig,
}

impl Analyzers {
    pub fn new(cfg: EnvelopeConfig) -> Self {
        Analyzers { map: Mutex::new(HashMap::new()), cfg }
    }
    pub fn get(&self, len: usize, fs: f64) -> Arc<Analyzer> {
        let key = (len, fs.to_bits());
        if let Some(a) = self.map.lock().unwrap().get(&key) {
            return a.clone();
        }
        let a = Arc::new(Analyzer::new(len, fs, self.cfg.clone()).expect("analyzer"));
        let mut map = self.map.lock().unwrap();
        // Record lengths vary with the cage speed, so most analyzers serve
        // one record: a bounded cache keeps memory flat over thousands.
        if map.len() >= MAX_CACHED_ANALYZERS {
            map.clear();
        }
        map.entry(key).or_insert(a).clone()
    }
}

/// The families the report says are present.
pub fn detected(r: &Report) -> Vec<Fault> {
    r.detected.clone()
}

/// Development aid: with BENCH_ORACLE_BAND=1, the band the record's resonance really
/// occupies (what band selection should find), to tell selection misses from the rest.
pub fn oracle_band(case: &Case, f: &FaultFrequencies) -> Option<ballpass::signal::config::Band> {
    std::env::var("BENCH_ORACLE_BAND").ok()?;
    let fr = case.spec.resonance_hz;
    let half = (1.5 * fr / case.spec.q).max(4.0 * f.highest().1);
    Some(ballpass::signal::config::Band::Fixed { lo_hz: (fr - half).max(1.0), hi_hz: (fr + half).min(0.499 * case.spec.fs) })
}

pub fn evaluate_one(case: &Case, analyzers: &Analyzers) -> Outcome {
    let rec = case.spec.generate();
    let f = faults(&rec);
    let an = match oracle_band(case, &f) {
        Some(band) => Arc::new(Analyzer::new(rec.signal.len(), case.spec.fs, EnvelopeConfig { band, ..analyzers.cfg.clone() }).expect("analyzer")),
        None => analyzers.get(rec.signal.len(), case.spec.fs),
    };
    let periodic = case.spec.timing.iid == 0.0 && case.spec.timing.wander == 0.0;
    match an.analyze(&rec.signal, &f) {
        Ok(r) => {
            let det = detected(&r);
            let mut want: Vec<Fault> = rec.truth.iter().map(|t| fault_of(t.defect)).collect();
            want.sort_by_key(|f| f.name());
            let mut got = det.clone();
            got.sort_by_key(|f| f.name());
            let right = got == want;
            let l = r.located.expect("fault frequencies given");
            let rates = rec
                .truth
                .iter()
                .map(|t| {
                    let loc = match t.defect {
                        Defect::Outer => l.bpfo,
                        Defect::Inner => l.bpfi,
                        Defect::Ball => l.bsf,
                    };
                    let scale = if t.defect == Defect::Ball { 2.0 } else { 1.0 };
                    let truth = if periodic { t.rate_hz } else { t.realised_hz };
                    (t.defect, loc.significant.then_some(scale * loc.freq_hz), truth, periodic)
                })
                .collect();
            let s = r.fault_scores.expect("fault frequencies given");
            // Development aid: BENCH_FALSE_SHOW=1 prints each healthy record called faulty, with the
            // gear's speed (the foreign-gear set's false alarms).
            if std::env::var("BENCH_FALSE_SHOW").is_ok() && rec.truth.is_empty() && !det.is_empty() {
                let g = case.spec.gear.as_ref().map(|g| (g.gear_hz, g.mesh_hz)).unwrap_or((f64::NAN, f64::NAN));
                let fams: Vec<String> = det.iter().map(|d| {
                    let loc = match d { Fault::Outer => l.bpfo, Fault::Inner => l.bpfi, Fault::Ball => l.bsf };
                    format!("{d:?} f0 {:.2} (f0/g {:.3})", loc.freq_hz, loc.freq_hz / g.0)
                }).collect();
                eprintln!("FALSE {} gear {:.2} mesh {:.0} band {:.0?} shaft {:.2} {:?} scores {:.1?}", case.index, g.0, g.1, r.band_hz, f.shaft_hz, fams, [s.outer, s.inner, s.ball]);
            }
            Outcome {
                case: case.clone(),
                truth: rec.truth,
                detected: det,
                diagnosis: r.diagnosis.to_string(),
                right,
                rates,
                error: None,
                scores: [s.outer, s.inner, s.ball],
                band_hz: r.band_hz,
            }
        }
        Err(e) => Outcome {
            case: case.clone(),
            truth: rec.truth,
            detected: vec![],
            diagnosis: "error".into(),
            right: false,
            rates: vec![],
            error: Some(e.to_string()),
            scores: [0.0; 3],
            band_hz: [0.0; 2],
        },
    }
}

pub fn evaluate(set: u64, range: std::ops::Range<usize>, healthy_only: bool, analyzers: &Analyzers) -> Vec<Outcome> {
    range.into_par_iter().map(|i| evaluate_one(&draw(set, i, healthy_only), analyzers)).collect()
}

/// As [`evaluate`], every record with a gear on another shaft.
pub fn evaluate_foreign_gear(set: u64, range: std::ops::Range<usize>, analyzers: &Analyzers) -> Vec<Outcome> {
    range.into_par_iter().map(|i| evaluate_one(&draw_with(set, i, false, true), analyzers)).collect()
}

/// Accuracy per level of every factor, overall, the healthy false-alarm
/// rate and the frequency errors; `min_snr` restricts the per-condition
/// minimum to records at or above that SNR.
pub fn table(outcomes: &[Outcome], min_snr: f64) -> (String, Summary) {
    let mut out = String::new();
    let n = outcomes.len();
    let right = outcomes.iter().filter(|o| o.right).count();
    let healthy: Vec<&Outcome> = outcomes.iter().filter(|o| o.truth.is_empty()).collect();
    let false_alarms = healthy.iter().filter(|o| !o.detected.is_empty()).count();
    out += &format!("records {n}: right {right} ({:.2} %); healthy called faulty {false_alarms}/{} ({:.2} %)\n", 100.0 * right as f64 / n as f64, healthy.len(), 100.0 * false_alarms as f64 / healthy.len().max(1) as f64);
    // Why the wrong ones are wrong: a true family missed, or one too many.
    let (mut missed, mut extra) = (0, 0);
    for o in outcomes.iter().filter(|o| !o.right) {
        missed += o.truth.iter().any(|t| !o.detected.contains(&fault_of(t.defect))) as usize;
        extra += o.detected.iter().any(|d| !o.truth.iter().any(|t| fault_of(t.defect) == *d)) as usize;
    }
    out += &format!("  wrong: {missed} with a true family missed, {extra} with a family too many\n");
    let mut worst = (100.0f64, String::new());
    let names: Vec<&str> = outcomes[0].case.factors.iter().map(|f| f.0).collect();
    for name in names {
        let mut levels: BTreeMap<String, (usize, usize, usize, usize)> = BTreeMap::new();
        for o in outcomes {
            let e = levels.entry(o.case.factor(name).to_string()).or_default();
            e.0 += 1;
            e.1 += o.right as usize;
            let snr: f64 = o.case.spec.snr_db;
            if snr >= min_snr {
                e.2 += 1;
                e.3 += o.right as usize;
            }
        }
        out += &format!("  {name:12}");
        for (level, (t, r, th, rh)) in &levels {
            let acc = 100.0 * *r as f64 / *t as f64;
            let acc_hi = 100.0 * *rh as f64 / (*th).max(1) as f64;
            out += &format!(" | {level}: {acc:.1} % ({acc_hi:.1} % ≥ {min_snr} dB, n {t})");
            if *th > 0 && acc_hi < worst.0 {
                worst = (acc_hi, format!("{name} = {level}"));
            }
        }
        out += "\n";
    }
    // Each true defect found or not, by its own SNR (its train's power over
    // the noise's): in a two-fault record each has less than the record's.
    let bucket = |snr: f64| match snr {
        s if s < -12.0 => "< -12 dB",
        s if s < -6.0 => "-12..-6 dB",
        s if s < 0.0 => "-6..0 dB",
        s if s < 6.0 => "0..6 dB",
        _ => ">= 6 dB",
    };
    for (label, faults) in [("one fault", 1usize), ("two faults", 2)] {
        let mut levels: BTreeMap<&str, (usize, usize)> = BTreeMap::new();
        for o in outcomes.iter().filter(|o| o.truth.len() == faults) {
            for t in &o.truth {
                let e = levels.entry(bucket(t.snr_db)).or_default();
                e.0 += 1;
                e.1 += o.detected.contains(&fault_of(t.defect)) as usize;
            }
        }
        out += &format!("  defects found by their own SNR, {label}:");
        for (level, (t, f)) in &levels {
            out += &format!(" | {level}: {:.1} % (n {t})", 100.0 * *f as f64 / (*t).max(1) as f64);
        }
        out += "\n";
        // The same per kind of defect: beside another fault, which kinds go unseen.
        for kind in [Defect::Outer, Defect::Inner, Defect::Ball] {
            let mut levels: BTreeMap<&str, (usize, usize)> = BTreeMap::new();
            for o in outcomes.iter().filter(|o| o.truth.len() == faults) {
                for t in o.truth.iter().filter(|t| t.defect == kind) {
                    let e = levels.entry(bucket(t.snr_db)).or_default();
                    e.0 += 1;
                    e.1 += o.detected.contains(&fault_of(t.defect)) as usize;
                }
            }
            out += &format!("    {:5}:", format!("{kind:?}").to_lowercase());
            for (level, (t, f)) in &levels {
                out += &format!(" | {level}: {:.1} % (n {t})", 100.0 * *f as f64 / (*t).max(1) as f64);
            }
            out += "\n";
        }
    }
    // Frequency errors, of the located defects that are also detected.
    let mut periodic_hz = Vec::new();
    let mut jittered_rel = Vec::new();
    for o in outcomes.iter() {
        for (d, loc, truth, periodic) in &o.rates {
            if let Some(f) = loc {
                if !o.detected.contains(&fault_of(*d)) {
                    continue;
                }
                // A ball's BSF line is half the impact rate: compare BSF with BSF.
                let (f, truth) = if *d == Defect::Ball { (f / 2.0, truth / 2.0) } else { (*f, *truth) };
                if *periodic {
                    periodic_hz.push((f - truth).abs());
                } else {
                    jittered_rel.push((f / truth - 1.0).abs());
                }
            }
        }
    }
    let q = |v: &mut Vec<f64>, p: f64| {
        if v.is_empty() {
            return f64::NAN;
        }
        v.sort_by(|a, b| a.total_cmp(b));
        v[((v.len() - 1) as f64 * p).round() as usize]
    };
    let within_p = periodic_hz.iter().filter(|&&e| e <= 0.02).count();
    let within_j = jittered_rel.iter().filter(|&&e| e <= 5e-4).count();
    let summary = Summary {
        records: n,
        accuracy: right as f64 / n as f64,
        false_alarm: false_alarms as f64 / healthy.len().max(1) as f64,
        worst_condition: worst.clone(),
        periodic_within: within_p as f64 / periodic_hz.len().max(1) as f64,
        jittered_within: within_j as f64 / jittered_rel.len().max(1) as f64,
        periodic_median_hz: q(&mut periodic_hz, 0.5),
        jittered_median_rel: q(&mut jittered_rel, 0.5),
    };
    out += &format!(
        "  worst condition at ≥ {min_snr} dB: {} ({:.1} %)\n  periodic trains: {} located, {:.1} % within 0.02 Hz (median {:.4} Hz, 95 % {:.4} Hz)\n  jittered trains: {} located, {:.1} % within 0.05 % of the realised rate (median {:.4} %, 95 % {:.4} %)\n",
        worst.1,
        worst.0,
        periodic_hz.len(),
        100.0 * summary.periodic_within,
        q(&mut periodic_hz, 0.5),
        q(&mut periodic_hz, 0.95),
        jittered_rel.len(),
        100.0 * summary.jittered_within,
        100.0 * q(&mut jittered_rel, 0.5),
        100.0 * q(&mut jittered_rel, 0.95),
    );
    (out, summary)
}

#[derive(Clone, Debug)]
pub struct Summary {
    pub records: usize,
    pub accuracy: f64,
    pub false_alarm: f64,
    pub worst_condition: (f64, String),
    pub periodic_within: f64,
    pub jittered_within: f64,
    pub periodic_median_hz: f64,
    pub jittered_median_rel: f64,
}

/// The best family score of each healthy record of `set` (and its conditions).
pub fn healthy_scores(set: u64, range: std::ops::Range<usize>, analyzers: &Analyzers) -> Vec<(f64, String)> {
    range
        .into_par_iter()
        .filter_map(|i| {
            let case = draw(set, i, true);
            let rec = case.spec.generate();
            let an = analyzers.get(rec.signal.len(), case.spec.fs);
            let r = an.analyze(&rec.signal, &faults(&rec)).ok()?;
            let s = r.fault_scores?;
            let best = s.outer.max(s.inner).max(s.ball);
            Some((best, format!("#{i} {:?} scores {:.1}/{:.1}/{:.1}", case.factors, s.outer, s.inner, s.ball)))
        })
        .collect()
}
