//! `ballpass envelope`: envelope analysis of measured or simulated signals.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};

use crate::bearing::Geometry;
use crate::config::load_case;
use crate::signal::envelope::{Analyzer, Band, EnvelopeConfig, FaultFrequencies, Report};
use crate::signal::input::read_signals;

/// Envelope analysis of a measured or simulated signal.
#[derive(clap::Args, Debug)]
#[command(
    long_about = "Envelope analysis (Randall & Antoni 2011): band-pass around a structural resonance, \
demodulate, take the squared envelope spectrum (SES), locate the bearing's fault frequencies near their \
kinematic values (±15 % for skidding) to a small fraction of a bin, and say which fault the spectrum shows: \
outer, inner, ball or none.",
    after_help = "Examples:\n  \
ballpass envelope accel.csv --fs 25600 --bearing skf6205 --shaft-hz 29.95\n  \
ballpass envelope batch.npy --fs 50000 --bearing niu2015 --shaft-hz 250 --band 8000:20000 --json\n  \
ballpass envelope run.wav --bearing skf6205 --shaft-hz 29.95 --plot ses.png\n\n\
Files: CSV with one numeric column (or --column NAME; a header line is optional), .npy 1-D or 2-D \
(each row a signal: a batch, analysed in parallel), WAV (each channel a signal; --fs defaults to the header).\n\
Without --bearing the band and the strongest envelope lines are reported; a diagnosis needs the fault \
frequencies, i.e. --bearing and --shaft-hz.\n\
--band auto chooses the band with Antoni's fast kurtogram; give LO:HI when the resonance is known or the \
signal is very noisy (the kurtogram needs the impulses to stand out of the noise)."
)]
pub struct Args {
    /// Signal file: CSV, .npy (1-D, or 2-D as a batch of rows) or WAV.
    pub file: PathBuf,
    /// Sampling rate in Hz (WAV: defaults to the file's).
    #[arg(long, value_name = "HZ")]
    pub fs: Option<f64>,
    /// Bearing preset (see `ballpass presets`) or case/bearing TOML file, for the fault frequencies.
    #[arg(long, value_name = "PRESET|FILE")]
    pub bearing: Option<String>,
    /// Shaft (inner race) frequency in Hz (r/min ÷ 60).
    #[arg(long, value_name = "HZ")]
    pub shaft_hz: Option<f64>,
    /// Demodulation band: auto (fast kurtogram) or LO:HI in Hz.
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

pub fn run(a: Args) -> Result<()> {
    let band: Band = a.band.parse().map_err(anyhow::Error::msg)?;
    let faults = match (&a.bearing, a.shaft_hz) {
        (Some(b), Some(shaft)) => {
            if !(shaft.is_finite() && shaft > 0.0) {
                bail!("--shaft-hz {shaft}: the shaft frequency must be a finite number of Hz > 0");
            }
            let case = load_case(Some(b), None, &[])?;
            let g = Geometry::from_config(&case.bearing)?;
            Some(FaultFrequencies::from_geometry(&g, shaft))
        }
        (Some(_), None) => bail!("--bearing needs --shaft-hz: the fault frequencies scale with the shaft speed"),
        (None, Some(_)) => bail!("--shaft-hz needs --bearing: the fault frequencies come from the bearing's geometry"),
        (None, None) => None,
    };
    let signals = read_signals(&a.file, a.column.as_deref())?;
    let fs = match (a.fs, signals.fs_hz) {
        (Some(fs), Some(header)) if (fs - header).abs() > 1e-9 * header => {
            eprintln!("note: --fs {fs} Hz overrides the {header} Hz of {}", a.file.display());
            fs
        }
        (Some(fs), _) => fs,
        (None, Some(header)) => header,
        (None, None) => bail!("--fs is required: {} does not say its sampling rate", a.file.display()),
    };
    let cfg = EnvelopeConfig { band, whiten: a.whiten, search_window: a.window, harmonics: a.harmonics, ..Default::default() };
    let len = signals.rows[0].len();
    let analyzer = Analyzer::new(len, fs, cfg).with_context(|| format!("{}", a.file.display()))?;
    let rows: Vec<&[f64]> = signals.rows.iter().map(Vec::as_slice).collect();
    let want_plot = a.plot.is_some();
    let results: Vec<_> = if want_plot {
        // Plots need the spectrum; a plotted batch is small enough to run one by one.
        rows.iter().map(|r| analyzer.analyze_with_spectrum(r, faults.as_ref()).map(|(rep, ses)| (rep, Some(ses)))).collect()
    } else {
        analyzer.analyze_batch(&rows, faults.as_slice()).into_iter().map(|r| r.map(|rep| (rep, None))).collect()
    };

    let batch = rows.len() > 1;
    let mut failures = 0;
    let mut json = Vec::new();
    for (i, res) in results.iter().enumerate() {
        let name = &signals.names[i];
        match res {
            Ok((report, ses)) => {
                if let (Some(p), Some(ses)) = (&a.plot, ses) {
                    let path = if batch { row_path(p, i) } else { p.clone() };
                    let title = format!(
                        "{} — {}: band {:.0}–{:.0} Hz, diagnosis {}",
                        a.file.file_name().and_then(|n| n.to_str()).unwrap_or("signal"),
                        name,
                        report.band_hz[0],
                        report.band_hz[1],
                        report.diagnosis
                    );
                    crate::signal::plot::plot_envelope_spectrum(&path, ses, report, faults.as_ref(), a.window, &title)
                        .map_err(anyhow::Error::msg)
                        .with_context(|| format!("plotting {}", path.display()))?;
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
    if a.json {
        let out = if batch { serde_json::to_string_pretty(&json)? } else { serde_json::to_string_pretty(&json[0])? };
        println!("{out}");
    }
    if failures > 0 {
        bail!("{failures} of {} signals could not be analysed", rows.len());
    }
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
    let how = match r.kurtogram_level {
        Some(l) => format!("fast kurtogram, level {l:.1}"),
        None => "fixed".to_string(),
    };
    println!(
        "  band {:.1}–{:.1} Hz ({how}), spectral kurtosis {:.2}{}, SES resolution {:.4} Hz",
        r.band_hz[0],
        r.band_hz[1],
        r.kurtosis,
        if r.whitened { ", whitened" } else { "" },
        r.resolution_hz
    );
    match &r.fault_scores {
        Some(s) => println!("  diagnosis: {}   (scores: outer {:.1}, inner {:.1}, ball {:.1})", r.diagnosis, s.outer, s.inner, s.ball),
        None => println!("  diagnosis: {} — give --bearing and --shaft-hz for a diagnosis", r.diagnosis),
    }
    let shown: Vec<_> = r.peaks.iter().filter(|p| p.significant && p.explained_by.is_none()).collect();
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
