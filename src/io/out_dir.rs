//! The one policy for output folders (`--out DIR`) of every command that
//! writes one. Checked before anything is computed:
//! - DIR must be a folder (or absent: it is created) that accepts a file;
//! - a fresh folder (absent, empty, or holding only a marker) is used as is;
//! - a folder of the same run (a study or dataset of the same spec hash) is
//!   resumed: its finished chunks are kept;
//! - a folder of another ballpass run is refused unless `--overwrite`, which
//!   removes its files first, so that no stale file of the earlier run (a
//!   spall's crossing series beside a healthy run's) is read as this run's;
//! - a non-empty folder without a ballpass marker is never emptied, even
//!   with `--overwrite`: it may hold anything.
//!
//! Each run leaves the marker `.ballpass.json` (command, version, spec hash)
//! before it writes anything else, so that an interrupted run's folder is
//! recognised too. Folders of earlier versions carry no marker; a study or
//! dataset `manifest.json` (with its hash) stands in for it.

use std::path::{Path, PathBuf};

use serde_json::{json, Value};

/// The marker file every run leaves in its output folder.
pub const MARKER: &str = ".ballpass.json";

/// The run about to write into a folder.
#[derive(Clone, Copy, Debug)]
pub struct Run<'a> {
    /// The command: "simulate", "ensemble", "study", "dataset", "envelope".
    pub command: &'a str,
    /// Runs that resume (study, dataset, their merge): the hash of the spec
    /// file; a folder of the same command and hash is the same run.
    pub spec_hash: Option<&'a str>,
}

/// What `prepare` found in the folder.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Prepared {
    /// Absent, empty or holding only a marker.
    Fresh,
    /// A folder of the same run: its files are kept (a study's chunks).
    Resumed,
    /// A folder of another ballpass run, emptied by `--overwrite`: the
    /// number of entries removed.
    Overwritten(usize),
}

#[derive(Debug, thiserror::Error)]
pub enum OutDirError {
    #[error("--out {}: is a file, not a folder; choose a folder", .0.display())]
    NotAFolder(PathBuf),
    #[error("--out {}: cannot create the folder ({source})", path.display())]
    Create { path: PathBuf, source: std::io::Error },
    #[error("--out {}: cannot write into the folder ({source})", path.display())]
    Unwritable { path: PathBuf, source: std::io::Error },
    #[error("--out {}: cannot read the folder ({source})", path.display())]
    Unreadable { path: PathBuf, source: std::io::Error },
    #[error("--out {}: holds the files of another run ({found}); add --overwrite to remove them first, or choose another folder", path.display())]
    OtherRun { path: PathBuf, found: String },
    #[error("--out {}: holds {entries} entries that no ballpass run wrote (no .ballpass.json in it); they are not removed, even with --overwrite: empty the folder yourself or choose another", path.display())]
    NotOurs { path: PathBuf, entries: usize },
    #[error("--out {}: cannot remove {} of the earlier run ({source})", path.display(), entry.display())]
    Remove { path: PathBuf, entry: PathBuf, source: std::io::Error },
}

/// The run a folder holds, from its marker (or an older version's manifest).
#[derive(Clone, Debug, PartialEq, Eq)]
struct Found {
    command: String,
    version: String,
    spec_hash: Option<String>,
}

impl Found {
    fn describe(&self) -> String {
        let hash = self.spec_hash.as_deref().map(|h| format!(", spec hash {}", &h[..h.len().min(12)])).unwrap_or_default();
        format!("{}, ballpass {}{hash}", self.command, self.version)
    }
}

fn read_json(p: &Path) -> Option<Value> {
    serde_json::from_slice(&std::fs::read(p).ok()?).ok()
}

/// The run `dir` holds, if a ballpass run wrote it.
fn found(dir: &Path) -> Option<Found> {
    let text = |v: &Value| v.as_str().map(str::to_string);
    if let Some(m) = read_json(&dir.join(MARKER)) {
        return Some(Found {
            command: text(&m["command"]).unwrap_or_else(|| "unknown".into()),
            version: text(&m["ballpass_version"]).unwrap_or_else(|| "unknown".into()),
            spec_hash: text(&m["spec_hash"]),
        });
    }
    // Study and dataset folders of versions before the marker.
    let m = read_json(&dir.join("manifest.json"))?;
    let hash = text(&m["spec_hash"]).or_else(|| text(&m["study_hash"]))?;
    Some(Found {
        command: if m["kind"] == "dataset" { "dataset" } else { "study" }.into(),
        version: text(&m["ballpass_version"]).unwrap_or_else(|| "unknown".into()),
        spec_hash: Some(hash),
    })
}

/// Applies the policy to `dir` for `run` and leaves the marker in it; call
/// it before anything is computed, so that a bad folder costs nothing.
pub fn prepare(dir: &Path, run: &Run, overwrite: bool) -> Result<Prepared, OutDirError> {
    if dir.exists() && !dir.is_dir() {
        return Err(OutDirError::NotAFolder(dir.to_path_buf()));
    }
    let mut prepared = Prepared::Fresh;
    if dir.is_dir() {
        let unreadable = |source| OutDirError::Unreadable { path: dir.to_path_buf(), source };
        let mut entries = Vec::new();
        for e in std::fs::read_dir(dir).map_err(unreadable)? {
            let e = e.map_err(unreadable)?;
            if e.file_name() != MARKER {
                entries.push(e.path());
            }
        }
        if !entries.is_empty() {
            let Some(f) = found(dir) else {
                return Err(OutDirError::NotOurs { path: dir.to_path_buf(), entries: entries.len() });
            };
            let same = run.spec_hash.is_some() && f.command == run.command && f.spec_hash.as_deref() == run.spec_hash;
            if same && !overwrite {
                prepared = Prepared::Resumed;
            } else if overwrite {
                for p in &entries {
                    // A link is removed, never followed.
                    let is_dir = std::fs::symlink_metadata(p).map(|m| m.is_dir()).unwrap_or(false);
                    let r = if is_dir { std::fs::remove_dir_all(p) } else { std::fs::remove_file(p) };
                    r.map_err(|source| OutDirError::Remove { path: dir.to_path_buf(), entry: p.clone(), source })?;
                }
                prepared = Prepared::Overwritten(entries.len());
            } else {
                return Err(OutDirError::OtherRun { path: dir.to_path_buf(), found: f.describe() });
            }
        }
    }
    std::fs::create_dir_all(dir).map_err(|source| OutDirError::Create { path: dir.to_path_buf(), source })?;
    let marker = json!({
        "written_by": "ballpass",
        "command": run.command,
        "ballpass_version": env!("CARGO_PKG_VERSION"),
        "spec_hash": run.spec_hash,
    });
    // Writing the marker is the check that the folder takes a file.
    super::write_atomic(&dir.join(MARKER), &serde_json::to_vec_pretty(&marker).expect("json"))
        .map_err(|source| OutDirError::Unwritable { path: dir.to_path_buf(), source })?;
    Ok(prepared)
}

#[cfg(test)]
mod tests {
    use super::*;

    const SIM: Run = Run { command: "simulate", spec_hash: None };

    #[test]
    fn the_policy_on_each_kind_of_folder() {
        let d = tempfile::tempdir().unwrap();
        let out = d.path().join("run");
        assert_eq!(prepare(&out, &SIM, false).unwrap(), Prepared::Fresh, "absent");
        assert_eq!(prepare(&out, &SIM, false).unwrap(), Prepared::Fresh, "only a marker");
        std::fs::write(out.join("summary.json"), b"{}").unwrap();
        std::fs::create_dir(out.join("chunks")).unwrap();
        std::fs::write(out.join("chunks").join("c"), b"").unwrap();
        let e = prepare(&out, &SIM, false).unwrap_err().to_string();
        assert!(e.contains("another run (simulate, ballpass") && e.contains("--overwrite"), "{e}");
        assert_eq!(prepare(&out, &SIM, true).unwrap(), Prepared::Overwritten(2));
        let left: Vec<_> = std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(left, vec![std::ffi::OsString::from(MARKER)]);
        // A study resumes its own folder and refuses another study's.
        let s = Run { command: "study", spec_hash: Some("abc") };
        prepare(&out, &s, true).unwrap();
        std::fs::write(out.join("manifest.json"), b"{}").unwrap();
        assert_eq!(prepare(&out, &s, false).unwrap(), Prepared::Resumed);
        assert!(out.join("manifest.json").exists());
        assert!(prepare(&out, &Run { command: "study", spec_hash: Some("abd") }, false).is_err());
        assert!(prepare(&out, &Run { command: "dataset", spec_hash: Some("abc") }, false).is_err());
        // A folder of an earlier version: its manifest stands for the marker.
        std::fs::remove_file(out.join(MARKER)).unwrap();
        std::fs::write(out.join("manifest.json"), br#"{"study_hash": "abc"}"#).unwrap();
        assert_eq!(prepare(&out, &s, false).unwrap(), Prepared::Resumed);
        // Anything else is never emptied.
        let mine = d.path().join("mine");
        std::fs::create_dir(&mine).unwrap();
        std::fs::write(mine.join("thesis.tex"), b"x").unwrap();
        let e = prepare(&mine, &SIM, true).unwrap_err().to_string();
        assert!(e.contains("no ballpass run wrote") && e.contains("not removed"), "{e}");
        assert!(mine.join("thesis.tex").exists());
    }
}
