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
