//! `ballpass envelope`: envelope analysis of measured or simulated signals.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};

use crate::bearing::Geometry;
use crate::config::{load_case, Case};
use crate::signal::config::{Band, EnvelopeConfig, FaultFrequencies};
use crate::signal::envelope::{Analyzer, EnvelopeSpectrum, ModelLines, Report};
use crate::signal::input::read_signals;

/// Envelope analysis of a measured or simulated signal.
#[derive(clap::Args, Debug)]
#[command(
    long_about = "Envelope analysis (Randall & Antoni 2011): band-pass around a structural resonance, \
demodulate, take the squared envelope spectrum (SES), locate the bearing's fault frequencies — near their \
kinematic values (±15 % for skidding), or, for a simulated run, around the run's own dynamic BPFs — to a small \
fraction of a bin, and say which faults the spectrum shows: outer, inner, ball (one or several) or none.",
    after_help = "Examples:\n  \
ballpass envelope accel.csv --fs 25600 --bearing skf6205 --shaft-hz 29.95\n  \
ballpass envelope out/spall/housing_acceleration_y.npy --case out/spall --out out/spall/envelope\n  \
ballpass envelope batch.npy --fs 50000 --bearing niu2015 --shaft-hz speeds.npy --json\n  \
ballpass envelope run.wav --bearing skf6205 --shaft-hz 29.95 --plot ses.png\n\n\
Files: CSV with one numeric column (or --column NAME; a header line is optional), .npy 1-D or 2-D \
(each row a signal: a batch, analysed in parallel), WAV (each channel a signal; --fs defaults to the header).\n\
--case takes a case TOML or a run folder (simulate --out: case.toml and summary.json): the bearing, the \
shaft speed and the sampling rate come from the case, and with the folder's summary.json the faults are \
searched around the run's dynamic BPFs, in windows sized by their predicted scatter. --bearing, --shaft-hz \
and --fs given as well win over the case (and a changed bearing or speed drops the run's dynamic BPFs, which \
belong to the case's).\n\
A batch takes a shaft speed per row: --shaft-hz FILE (.npy, 1-D, or .csv; --shaft-hz-column picks the column).\n\
Without a bearing the band and the strongest envelope lines are reported; a diagnosis needs the fault \
frequencies (--bearing and --shaft-hz, or --case).\n\
--band auto chooses, with fault frequencies, the band whose envelope spectrum shows a fault best, and \
without them the fast kurtogram's; give LO:HI when the resonance is known.\n\
--out DIR writes the SES (ses.csv: frequency_hz, amplitude; ses.npy: the same two columns), the band \
(band.csv, band.npy: lo_hz, hi_hz), report.json and ses.png (a batch: _row<i> appended)."
)]
pub struct Args {
    /// Signal file: CSV, .npy (1-D, or 2-D as a batch of rows) or WAV.
    pub file: PathBuf,
    /// Sampling rate in Hz (WAV: defaults to the file's; --case: to the case's output rate).
    #[arg(long, value_name = "HZ")]
    pub fs: Option<f64>,
    /// Bearing preset (see `ballpass presets`) or case/bearing TOML file, for the fault frequencies.
    #[arg(long, value_name = "PRESET|FILE")]
    pub bearing: Option<String>,
    /// Shaft (inner race) frequency in Hz (r/min ÷ 60), or a file of one per row (.npy or .csv).
    #[arg(long, value_name = "HZ|FILE")]
    pub shaft_hz: Option<String>,
    /// Column of the --shaft-hz CSV file (name, or 0-based index).
    #[arg(long, value_name = "NAME")]
    pub shaft_hz_column: Option<String>,
    /// A case TOML, or a run folder (case.toml, and summary.json for the run's dynamic BPFs).
    #[arg(long, value_name = "FILE|DIR")]
    pub case: Option<PathBuf>,
    /// Demodulation band: auto or LO:HI in Hz.
    #[arg(long, default_value = "auto", value_name = "auto|LO:HI")]
    pub band: String,
    /// CSV column to read (name, or 0-based index); WAV channel index.
    #[arg(long, value_name = "NAME")]
    pub column: Option<String>,
    /// Print JSON: one object, or an array for a batch.
    #[arg(long)]
    pub json: bool,
    /// Write a PNG of the envelope spectrum (a batch: one per row, _row<i> appended).
    #[arg(long, value_name = "PNG")]
    pub plot: Option<PathBuf>,
    /// Write the SES and the band (.npy and CSV), report.json and ses.png here.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub overwrite: super::Overwrite,
    /// The signal's units, for the plot's axis (default: m/s² with --case, else none).
    #[arg(long, value_name = "UNITS")]
    pub units: Option<String>,
    /// Cepstral pre-whitening before band selection (flattens gear tones and resonances).
    #[arg(long)]
    pub whiten: bool,
    /// Relative search window around each kinematic frequency.
    #[arg(long, value_name = "REL", default_value_t = 0.15)]
    pub window: f64,
    /// Harmonics located per fault.
    #[arg(long, value_name = "N", default_value_t = 5)]
    pub harmonics: usize,
}

/// What the case (or run folder) supplies.
struct FromCase {
    case: Case,
    model: Option<ModelLines>,
}

fn read_case(path: &Path) -> Result<FromCase> {
    let (toml, summary) = if path.is_dir() { (path.join("case.toml"), Some(path.join("summary.json"))) } else { (path.to_path_buf(), None) };
    if !toml.exists() {
        bail!("--case {}: no case file there (a run folder holds case.toml, written by simulate --out)", path.display());
    }
    let case = load_case(Some(toml.to_str().context("case path is not UTF-8")?), None, &[])?;
    let model = match summary.filter(|s| s.exists()) {
        Some(s) => {
            let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&s).with_context(|| format!("reading {}", s.display()))?)
                .with_context(|| format!("{}: not JSON", s.display()))?;
            let m = crate::sim::analysis::model_lines_from_json(&case, &v);
            if m.is_none() {
                eprintln!("note: {} has no dynamic BPFs; searching kinematically", s.display());
            }
            m
        }
        None => None,
    };
    Ok(FromCase { case, model })
}

/// Shaft speeds: one number, or one per row from a .npy or CSV file.
fn shaft_speeds(spec: &str, column: Option<&str>, rows: usize) -> Result<Vec<f64>> {
    let speeds = match spec.trim().parse::<f64>() {
        Ok(v) => vec![v],
        Err(_) => {
            let path = Path::new(spec);
            if !path.exists() {
                bail!("--shaft-hz {spec}: neither a number of Hz nor an existing .npy/.csv file of one speed per row");
            }
            let s = read_signals(path, column).with_context(|| format!("--shaft-hz {spec}"))?;
            if s.rows.len() != 1 {
                bail!("--shaft-hz {spec}: expected one column of speeds (a 1-D .npy, or one CSV column), got {} rows", s.rows.len());
            }
            s.rows.into_iter().next().unwrap_or_default()
        }
    };
    if speeds.len() != 1 && speeds.len() != rows {
        bail!("--shaft-hz {spec}: {} speeds for {rows} signals: give one, or one per row", speeds.len());
    }
    if let Some((i, v)) = speeds.iter().enumerate().find(|(_, v)| !(v.is_finite() && **v > 0.0)) {
        bail!("--shaft-hz: speed {i} is {v}: the shaft frequency must be a finite number of Hz > 0");
    }
    Ok(speeds)
}

pub fn run(a: Args) -> Result<()> {
    let band: Band = a.band.parse().map_err(anyhow::Error::msg)?;
    let signals = read_signals(&a.file, a.column.as_deref())?;
    let rows: Vec<&[f64]> = signals.rows.iter().map(Vec::as_slice).collect();
    let from_case = a.case.as_deref().map(read_case).transpose()?;

    // The explicit flags win over the case.
    let geometry = match (&a.bearing, &from_case) {
        (Some(b), _) => Some(Geometry::from_config(&load_case(Some(b), None, &[])?.bearing)?),
        (None, Some(c)) => Some(Geometry::from_config(&c.case.bearing)?),
        (None, None) => None,
    };
    let speeds = match (&a.shaft_hz, &from_case) {
        (Some(s), _) => Some(shaft_speeds(s, a.shaft_hz_column.as_deref(), rows.len())?),
        (None, Some(c)) => Some(vec![c.case.shaft_hz()]),
        (None, None) => None,
    };
    let faults: Vec<FaultFrequencies> = match (&geometry, &speeds) {
        (Some(g), Some(s)) => s.iter().map(|&hz| FaultFrequencies::from_geometry(g, hz)).collect(),
        (Some(_), None) => bail!("--bearing needs --shaft-hz: the fault frequencies scale with the shaft speed"),
        (None, Some(_)) => bail!("--shaft-hz needs --bearing (or --case): the fault frequencies come from the bearing's geometry"),
        (None, None) => Vec::new(),
    };
    let model = from_case.as_ref().and_then(|c| c.model);
    let model = match (&model, &a.bearing, &a.shaft_hz) {
        (Some(_), Some(_), _) | (Some(_), _, Some(_)) => {
            eprintln!("note: --bearing/--shaft-hz override the case: the run's dynamic BPFs belong to its own bearing and speed and are not used");
            None
        }
        (m, _, _) => *m,
    };
    let case_fs = from_case.as_ref().map(|c| c.case.simulation.output_rate_hz);
    let fs = match (a.fs, signals.fs_hz.or(case_fs)) {
        (Some(fs), Some(other)) if (fs - other).abs() > 1e-9 * other => {
            eprintln!("note: --fs {fs} Hz overrides the {other} Hz of {}", if signals.fs_hz.is_some() { a.file.display().to_string() } else { "the case".into() });
            fs
        }
        (Some(fs), _) => fs,
        (None, Some(other)) => other,
        (None, None) => bail!("--fs is required: {} does not say its sampling rate (or give --case)", a.file.display()),
    };
    let units = a.units.clone().or_else(|| from_case.as_ref().map(|_| "m/s²".to_string()));

    if let Some(dir) = &a.out {
        // --overwrite empties the folder: never the one the inputs are in.
        let inside = |p: &Path| matches!((p.canonicalize(), dir.canonicalize()), (Ok(p), Ok(d)) if p.starts_with(&d));
        if a.overwrite.overwrite && (inside(&a.file) || a.case.as_deref().is_some_and(|p| inside(p))) {
            bail!("--out {}: holds the input; --overwrite would remove it (choose another folder)", dir.display());
        }
        a.overwrite.prepare(dir, "envelope", None, a.json)?;
    }
    let cfg = EnvelopeConfig { band, whiten: a.whiten, search_window: a.window, harmonics: a.harmonics, ..Default::default() };
    let len = rows[0].len();
    let analyzer = Analyzer::new(len, fs, cfg).with_context(|| format!("{}", a.file.display()))?;
    let targets: Vec<(FaultFrequencies, Option<ModelLines>)> = faults.iter().map(|f| (*f, model)).collect();
    let want_spectrum = a.plot.is_some() || a.out.is_some();
    let results: Vec<Result<(Report, Option<EnvelopeSpectrum>), _>> = if want_spectrum {
        // Plots and files need the spectrum; such a batch is small enough to run one by one.
        rows.iter()
            .enumerate()
            .map(|(i, r)| {
                let t = targets.get(if targets.len() == 1 { 0 } else { i });
                analyzer.analyze_with_spectrum_model(r, t.map(|t| &t.0), t.and_then(|t| t.1.as_ref())).map(|(rep, ses)| (rep, Some(ses)))
            })
            .collect()
    } else {
        analyzer.analyze_batch_model(&rows, &targets).into_iter().map(|r| r.map(|rep| (rep, None))).collect()
    };

    let batch = rows.len() > 1;
    let mut failures = 0;
    let mut json = Vec::new();
    let mut band_rows = Vec::new();
    for (i, res) in results.iter().enumerate() {
        let name = &signals.names[i];
        let f = faults.get(if faults.len() == 1 { 0 } else { i });
        match res {
            Ok((report, ses)) => {
                let title = format!(
                    "{} — {}: band {:.0}–{:.0} Hz, diagnosis {}",
                    a.file.file_name().and_then(|n| n.to_str()).unwrap_or("signal"),
                    name,
                    report.band_hz[0],
                    report.band_hz[1],
                    report.diagnosis
                );
                if let (Some(p), Some(ses)) = (&a.plot, ses) {
                    let path = if batch { row_path(p, i) } else { p.clone() };
                    crate::signal::plot::plot_envelope_spectrum(&path, ses, report, f, units.as_deref(), &title)
                        .map_err(anyhow::Error::msg)
                        .with_context(|| format!("plotting {}", path.display()))?;
                }
                if let (Some(dir), Some(ses)) = (&a.out, ses) {
                    write_outputs(dir, batch.then_some(i), ses, report, f, units.as_deref(), &title)?;
                    band_rows.push(format!("{},{},{},{}", csv_field(name), report.band_hz[0], report.band_hz[1], report.diagnosis));
                }
                if a.json {
                    json.push(JsonRow::Report(Named { signal: batch.then_some(name.as_str()), report }));
                } else {
                    print_report(&a.file, name, len, fs, report);
                }
            }
            Err(e) => {
                if !batch {
                    bail!("{} ({name}): {e}", a.file.display());
                }
                failures += 1;
                if a.json {
                    json.push(JsonRow::Failed { signal: name, error: e.to_string() });
                } else {
                    eprintln!("error: {} ({name}): {e}", a.file.display());
                }
            }
        }
    }
    if let (Some(dir), true) = (&a.out, batch) {
        let mut t = String::from("signal,lo_hz,hi_hz,diagnosis\n");
        for r in &band_rows {
            t.push_str(r);
            t.push('\n');
        }
        crate::io::write_atomic(&dir.join("bands.csv"), t.as_bytes()).with_context(|| format!("writing {}", dir.display()))?;
    }
    if a.json {
        let out = if batch { serde_json::to_string_pretty(&json)? } else { serde_json::to_string_pretty(&json[0])? };
        println!("{out}");
    }
    if failures > 0 {
        bail!("{failures} of {} signals could not be analysed", rows.len());
    }
    Ok(())
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// ses.csv/.npy (frequency_hz, amplitude), band.csv/.npy, report.json and
/// ses.png in `dir` (`_row<i>` appended for row `i` of a batch).
fn write_outputs(dir: &Path, row: Option<usize>, ses: &EnvelopeSpectrum, report: &Report, f: Option<&FaultFrequencies>, units: Option<&str>, title: &str) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let name = |stem: &str, ext: &str| match row {
        Some(i) => dir.join(format!("{stem}_row{i}.{ext}")),
        None => dir.join(format!("{stem}.{ext}")),
    };
    let unit = crate::signal::plot::amplitude_label(report, units);
    let mut csv = format!("# {unit}\nfrequency_hz,amplitude\n");
    let mut flat = Vec::with_capacity(2 * ses.amplitude.len());
    for (fr, am) in ses.frequencies().zip(&ses.amplitude) {
        csv.push_str(&format!("{fr},{am}\n"));
        flat.push(fr);
        flat.push(*am);
    }
    let io = |p: &Path| format!("writing {}", p.display());
    let p = name("ses", "csv");
    crate::io::write_atomic(&p, csv.as_bytes()).with_context(|| io(&p))?;
    let p = name("ses", "npy");
    crate::io::npy::write_f64_2d(&p, ses.amplitude.len(), &flat).with_context(|| io(&p))?;
    let p = name("band", "csv");
    crate::io::write_atomic(&p, format!("lo_hz,hi_hz\n{},{}\n", report.band_hz[0], report.band_hz[1]).as_bytes()).with_context(|| io(&p))?;
    let p = name("band", "npy");
    crate::io::npy::write_f64(&p, &report.band_hz).with_context(|| io(&p))?;
    let p = name("report", "json");
    crate::io::write_atomic(&p, &serde_json::to_vec_pretty(report)?).with_context(|| io(&p))?;
    let p = name("ses", "png");
    crate::signal::plot::plot_envelope_spectrum(&p, ses, report, f, units, title).map_err(anyhow::Error::msg).with_context(|| io(&p))?;
    Ok(())
}

/// A report, with the signal's name first in a batch.
#[derive(serde::Serialize)]
struct Named<'a> {
    #[serde(skip_serializing_if = "Option::is_none")]
    signal: Option<&'a str>,
    #[serde(flatten)]
    report: &'a Report,
}

/// One JSON entry: a report, or why a row of a batch failed.
#[derive(serde::Serialize)]
#[serde(untagged)]
enum JsonRow<'a> {
    Report(Named<'a>),
    Failed { signal: &'a str, error: String },
}

fn row_path(p: &Path, i: usize) -> PathBuf {
    let stem = p.file_stem().and_then(|s| s.to_str()).unwrap_or("ses");
    let ext = p.extension().and_then(|s| s.to_str()).unwrap_or("png");
    p.with_file_name(format!("{stem}_row{i}.{ext}"))
}

fn print_report(file: &Path, name: &str, len: usize, fs: f64, r: &Report) {
    println!("{} — {name}: {len} samples, {:.3} s at {fs} Hz", file.display(), len as f64 / fs);
    let how = match (r.band_source, r.kurtogram_level) {
        ("targeted", Some(l)) => format!("chosen for its fault lines, tree level {l:.1}"),
        (_, Some(l)) => format!("fast kurtogram, level {l:.1}"),
        _ => "fixed".to_string(),
    };
    println!(
        "  band {:.1}–{:.1} Hz ({how}), spectral kurtosis {:.2}{}, SES resolution {:.4} Hz",
        r.band_hz[0],
        r.band_hz[1],
        r.kurtosis,
        if r.whitened { ", whitened" } else { "" },
        r.resolution_hz
    );
    if let Some(s) = &r.search {
        let src = serde_json::to_value(s.source).ok().and_then(|v| v.as_str().map(String::from)).unwrap_or_default();
        println!(
            "  searched ({src}): BPFO {:.2}–{:.2}, BPFI {:.2}–{:.2}, BSF {:.2}–{:.2} Hz",
            s.bpfo.lo_hz, s.bpfo.hi_hz, s.bpfi.lo_hz, s.bpfi.hi_hz, s.bsf.lo_hz, s.bsf.hi_hz
        );
    }
    match &r.fault_scores {
        Some(s) => {
            let all: Vec<&str> = r.detected.iter().map(|f| f.name()).collect();
            let also = if all.len() > 1 { format!("   (present: {})", all.join(", ")) } else { String::new() };
            println!("  diagnosis: {}   (scores: outer {:.1}, inner {:.1}, ball {:.1}){also}", r.diagnosis, s.outer, s.inner, s.ball)
        }
        None => println!("  diagnosis: {} — give --bearing and --shaft-hz (or --case) for a diagnosis", r.diagnosis),
    }
    let shown: Vec<_> = r.peaks.iter().filter(|p| p.significant && p.explained_by.is_none() && !p.at_shaft_harmonic).collect();
    if shown.is_empty() {
        println!("  no significant envelope lines");
    } else {
        println!("  {:<16} {:>3} {:>12} {:>12} {:>8} {:>7} {:>11}", "line", "h", "located Hz", "expected Hz", "dev %", "SNR dB", "amplitude");
        for p in shown {
            let (exp, dev) = match p.expected_hz {
                Some(e) => (format!("{e:.3}"), format!("{:+.2}", 100.0 * (p.freq_hz / e - 1.0))),
                None => ("-".into(), "-".into()),
            };
            println!("  {:<16} {:>3} {:>12.3} {:>12} {:>8} {:>7.1} {:>11.4e}", p.label, p.harmonic, p.freq_hz, exp, dev, p.snr_db, p.amplitude);
        }
    }
    for e in &r.evidence {
        println!("  · {e}");
    }
}
