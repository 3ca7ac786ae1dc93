//! Files in and out: `.npy` arrays, PNG plots, atomic writes.

pub mod npy;
pub mod plot;
pub mod table;

use std::path::Path;

/// Writes `bytes` to `path` atomically: a temporary file in the same folder,
/// then a rename, so that a reader never sees half a file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    let tmp = dir.join(format!(
        ".{}.tmp{}",
        path.file_name().and_then(|n| n.to_str()).unwrap_or("out"),
        std::process::id()
    ));
    std::fs::write(&tmp, bytes)?;
    std::fs::rename(&tmp, path)
}
