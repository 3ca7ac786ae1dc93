//! What can go wrong with a dataset: its file, its folder, its chunks.

#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    #[error("cannot read {path}: {message}")]
    Read { path: String, message: String },
    #[error("cannot write {path}: {message}")]
    Write { path: String, message: String },
    #[error("{path}: {message}")]
    Parse { path: String, message: String },
    #[error("{0}")]
    Invalid(String),
    #[error(transparent)]
    Case(#[from] crate::config::CaseError),
    #[error(transparent)]
    Store(#[from] crate::store::StoreError),
}

impl DatasetError {
    pub fn read(p: &std::path::Path, e: impl std::fmt::Display) -> Self {
        DatasetError::Read { path: p.display().to_string(), message: e.to_string() }
    }

    pub fn write(p: &std::path::Path, e: impl std::fmt::Display) -> Self {
        DatasetError::Write { path: p.display().to_string(), message: e.to_string() }
    }
}
