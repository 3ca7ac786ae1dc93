//! `ballpass envelope`: owned by the envelope-analysis work (issue 4).

use anyhow::{bail, Result};
use std::path::PathBuf;

/// Envelope analysis of a measured or simulated signal.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Signal file: CSV, .npy (1-D, or 2-D as a batch of rows) or WAV.
    pub file: PathBuf,
    /// Sampling rate in Hz.
    #[arg(long)]
    pub fs: f64,
    /// Bearing preset or file, for the fault frequencies.
    #[arg(long)]
    pub bearing: Option<String>,
    /// Shaft frequency in Hz.
    #[arg(long)]
    pub shaft_hz: Option<f64>,
    /// Demodulation band: auto (fast kurtogram) or LO:HI in Hz.
    #[arg(long, default_value = "auto")]
    pub band: String,
    /// CSV column to read.
    #[arg(long)]
    pub column: Option<String>,
    #[arg(long)]
    pub json: bool,
    /// Write a PNG of the envelope spectrum.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

pub fn run(_a: Args) -> Result<()> {
    bail!("envelope analysis is being built")
}
