use clap::Args;

use crate::config::{load_case, Case, CaseError};

/// How a command names its case.
#[derive(Args, Debug, Clone, Default)]
pub struct CaseArgs {
    /// A case TOML file or a preset name (default: the paper's Fig. 12 case, preset niu2015).
    #[arg(value_name = "CASE")]
    pub case: Option<String>,
    /// Bearing preset to start from (see `ballpass presets`); keys in CASE still override it.
    #[arg(long, value_name = "PRESET")]
    pub bearing: Option<String>,
    /// Override any case key, e.g. --set operating.shaft_rpm=3000 --set traction.model=gupta.
    #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
    pub set: Vec<String>,
}

impl CaseArgs {
    pub fn load(&self) -> Result<Case, CaseError> {
        load_case(self.case.as_deref(), self.bearing.as_deref(), &self.set)
    }
}

/// A chunk progress bar (hidden with --quiet).
pub fn chunk_bar(quiet: bool) -> indicatif::ProgressBar {
    let bar = if quiet { indicatif::ProgressBar::hidden() } else { indicatif::ProgressBar::new(1) };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{spinner} [{bar:40}] {pos}/{len} chunks {msg} eta {eta}")
            .expect("template")
            .progress_chars("=> "),
    );
    bar
}

/// `--out`, or the input file's name with `suffix`, next to it.
pub fn default_out(out: &Option<std::path::PathBuf>, input: &std::path::Path, suffix: &str) -> std::path::PathBuf {
    out.clone().unwrap_or_else(|| {
        let stem = input.file_stem().map(|s| s.to_string_lossy().to_string()).unwrap_or_else(|| "run".into());
        input.with_file_name(format!("{stem}{suffix}"))
    })
}

/// `--out DIR --overwrite`: the output folder's policy (`io::out_dir`),
/// applied before anything runs. A study or dataset passes its spec hash,
/// so that its own folder resumes.
#[derive(Args, Debug, Clone, Default)]
pub struct Overwrite {
    /// Remove the files of an earlier run in --out first (only a folder that
    /// a ballpass run wrote, or an empty one; a study's chunks too: it starts over).
    #[arg(long)]
    pub overwrite: bool,
}

impl Overwrite {
    pub fn prepare(&self, dir: &std::path::Path, command: &str, spec_hash: Option<&str>, quiet: bool) -> Result<(), crate::io::out_dir::OutDirError> {
        use crate::io::out_dir::{prepare, Prepared, Run};
        if let Prepared::Overwritten(n) = prepare(dir, &Run { command, spec_hash }, self.overwrite)? {
            if !quiet {
                eprintln!("--overwrite: removed {n} entries of the earlier run in {}", dir.display());
            }
        }
        Ok(())
    }
}
