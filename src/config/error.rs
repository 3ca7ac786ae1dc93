use thiserror::Error;

/// Everything that can be wrong with a case; each message names the key.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum CaseError {
    #[error("cannot read {path}: {message}")]
    Io { path: String, message: String },
    #[error("{path} is not valid TOML: {message}")]
    Parse { path: String, message: String },
    #[error("invalid case: {message}")]
    Schema { message: String },
    #[error("invalid override `{text}`: {message}")]
    Override { text: String, message: String },
    #[error("unknown preset `{name}`; known presets: {known}")]
    UnknownPreset { name: String, known: String },
    #[error("{key} = {value} is out of range: {allowed}")]
    Range { key: String, value: String, allowed: String },
}

impl CaseError {
    pub fn range(key: &str, value: impl std::fmt::Display, allowed: impl Into<String>) -> Self {
        CaseError::Range { key: key.into(), value: value.to_string(), allowed: allowed.into() }
    }
}
