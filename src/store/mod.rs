//! The chunk store of studies and data sets: a run's variants (or examples)
//! in chunks of a fixed size under `DIR/chunks/`, each chunk committed as
//! `chunk-NNNNNN.json` (last, after any side files such as its `.npy`), so
//! that an interrupt loses at most the chunk in flight. A chunk is done when
//! its JSON carries the run's hash (the SHA-256 of its spec file's text) and
//! its side files are there; shard K of N runs chunks c with c mod N = K − 1;
//! `merge` joins the chunks of shard folders of one run.
//!
//! The hash is written under `spec_hash`; folders written before studies
//! shared this store carry it as `study_hash`, which is still read.

mod shard;

use std::ops::Range;
use std::path::{Path, PathBuf};

use serde_json::{Map, Value};
use sha2::{Digest, Sha256};

pub use shard::{shard_chunks, shard_from};

/// The key of the run's hash in manifests and chunk files.
pub const HASH_KEY: &str = "spec_hash";
/// The same hash in study folders written before (read, never written).
const OLD_HASH_KEY: &str = "study_hash";

#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("cannot read {path}: {message}")]
    Read { path: String, message: String },
    #[error("cannot write {path}: {message}")]
    Write { path: String, message: String },
    #[error("{path}: {message}")]
    Parse { path: String, message: String },
    #[error("{dir} holds the results of another {kind} (hash {found}); choose another --out")]
    AnotherRun { dir: String, kind: &'static str, found: String },
    #[error("{dir} was run with chunks of {found} {unit}; rerun with --chunk {found}")]
    ChunkSize { dir: String, found: String, unit: &'static str },
    #[error("{dir} holds another {kind} (hash {found} vs {hash})")]
    MergeAnotherRun { dir: String, kind: &'static str, found: String, hash: String },
    #[error("{dir} used another chunk size ({found} vs {want})")]
    MergeChunkSize { dir: String, found: String, want: String },
    #[error("merge needs at least one folder")]
    NoFolders,
    #[error("{text}: {message}")]
    Shard { text: String, message: String },
}

fn read_err(p: &Path, e: impl std::fmt::Display) -> StoreError {
    StoreError::Read { path: p.display().to_string(), message: e.to_string() }
}

fn write_err(p: &Path, e: impl std::fmt::Display) -> StoreError {
    StoreError::Write { path: p.display().to_string(), message: e.to_string() }
}

/// What kind of run a folder holds, for messages and for the files a chunk
/// has beside its JSON.
#[derive(Clone, Copy, Debug)]
pub struct Kind {
    /// "study", "dataset".
    pub name: &'static str,
    /// What a chunk holds: "variants", "examples".
    pub unit: &'static str,
    /// Extensions of a chunk's side files, written before its JSON.
    pub side: &'static [&'static str],
}

/// The hash of a run's spec text.
pub fn spec_hash(text: &str) -> String {
    let mut h = Sha256::new();
    h.update(text.as_bytes());
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

/// The hash a manifest or chunk file carries, under either key.
pub fn hash_of(v: &Value) -> Option<&str> {
    v.get(HASH_KEY).or_else(|| v.get(OLD_HASH_KEY)).and_then(Value::as_str)
}

fn shown(v: Option<&str>) -> String {
    v.unwrap_or("none").to_string()
}

fn read_json(p: &Path) -> Result<Value, StoreError> {
    let b = std::fs::read(p).map_err(|e| read_err(p, e))?;
    serde_json::from_slice(&b).map_err(|e| StoreError::Parse { path: p.display().to_string(), message: e.to_string() })
}

/// Does `dir` hold this run (or nothing yet)? Refuses a folder whose
/// manifest carries another hash, or, when the manifest records one, another
/// chunk size. The one place that decides whether a folder may be resumed.
pub fn holds(dir: &Path, kind: Kind, hash: &str, chunk_size: usize) -> Result<(), StoreError> {
    let Ok(bytes) = std::fs::read(dir.join("manifest.json")) else { return Ok(()) };
    let m: Value = serde_json::from_slice(&bytes).unwrap_or(Value::Null);
    if hash_of(&m) != Some(hash) {
        return Err(StoreError::AnotherRun { dir: dir.display().to_string(), kind: kind.name, found: shown(hash_of(&m)) });
    }
    match m.get("chunk_size") {
        Some(found) if found.as_u64() != Some(chunk_size as u64) => {
            Err(StoreError::ChunkSize { dir: dir.display().to_string(), found: found.to_string(), unit: kind.unit })
        }
        _ => Ok(()),
    }
}

/// A run's chunks in one folder.
pub struct Store {
    dir: PathBuf,
    kind: Kind,
    hash: String,
    chunk_size: usize,
}

impl Store {
    /// The store of run `hash` in `dir`, refused if `dir` holds another run.
    pub fn open(dir: &Path, kind: Kind, hash: &str, chunk_size: usize) -> Result<Self, StoreError> {
        let chunk_size = chunk_size.max(1);
        holds(dir, kind, hash, chunk_size)?;
        std::fs::create_dir_all(dir.join("chunks")).map_err(|e| write_err(dir, e))?;
        Ok(Store { dir: dir.to_path_buf(), kind, hash: hash.to_string(), chunk_size })
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    pub fn hash(&self) -> &str {
        &self.hash
    }

    pub fn chunk_size(&self) -> usize {
        self.chunk_size
    }

    /// Chunks of a run of `n` variants.
    pub fn chunks(&self, n: usize) -> usize {
        n.div_ceil(self.chunk_size)
    }

    /// The variants of chunk `c` of a run of `n`.
    pub fn range(&self, c: usize, n: usize) -> Range<usize> {
        (c * self.chunk_size).min(n)..((c + 1) * self.chunk_size).min(n)
    }

    /// Chunk `c`'s file with extension `ext` ("json" or a side file's).
    pub fn file(&self, c: usize, ext: &str) -> PathBuf {
        chunk_file(&self.dir, c, ext)
    }

    /// Chunk `c` is done: its JSON carries this run's hash and its side files are there.
    pub fn is_done(&self, c: usize) -> bool {
        std::fs::read(self.file(c, "json"))
            .ok()
            .and_then(|b| serde_json::from_slice::<Value>(&b).ok())
            .is_some_and(|v| hash_of(&v) == Some(self.hash.as_str()))
            && self.kind.side.iter().all(|ext| self.file(c, ext).exists())
    }

    /// Of `chunks`, those of shard `shard` not yet done.
    pub fn todo(&self, chunks: usize, shard: (usize, usize)) -> (Vec<usize>, usize) {
        let mine = shard_chunks(chunks, shard);
        let todo: Vec<usize> = mine.iter().copied().filter(|&c| !self.is_done(c)).collect();
        let skipped = mine.len() - todo.len();
        (todo, skipped)
    }

    /// Commits chunk `c`: `body` with the run's hash and the chunk number,
    /// written atomically after the side files the caller has written.
    pub fn commit(&self, c: usize, mut body: Map<String, Value>) -> Result<(), StoreError> {
        body.insert(HASH_KEY.into(), Value::String(self.hash.clone()));
        body.insert("chunk".into(), Value::from(c));
        let p = self.file(c, "json");
        let bytes = serde_json::to_vec(&Value::Object(body)).map_err(|e| write_err(&p, e))?;
        crate::io::write_atomic(&p, &bytes).map_err(|e| write_err(&p, e))
    }

    /// The bodies of the done chunks among the first `chunks`, in order.
    pub fn read_done(&self, chunks: usize) -> Result<Vec<(usize, Value)>, StoreError> {
        let mut out = Vec::new();
        for c in 0..chunks {
            let p = self.file(c, "json");
            if !p.exists() {
                continue;
            }
            let v = read_json(&p)?;
            if hash_of(&v) == Some(self.hash.as_str()) && self.kind.side.iter().all(|ext| self.file(c, ext).exists()) {
                out.push((c, v));
            }
        }
        Ok(out)
    }

    /// Writes `manifest.json`: `manifest` with the run's hash.
    pub fn write_manifest(&self, mut manifest: Map<String, Value>) -> Result<(), StoreError> {
        manifest.remove(OLD_HASH_KEY);
        manifest.insert(HASH_KEY.into(), Value::String(self.hash.clone()));
        let p = self.dir.join("manifest.json");
        let bytes = serde_json::to_vec_pretty(&Value::Object(manifest)).map_err(|e| write_err(&p, e))?;
        crate::io::write_atomic(&p, &bytes).map_err(|e| write_err(&p, e))
    }
}

fn chunk_file(dir: &Path, c: usize, ext: &str) -> PathBuf {
    dir.join("chunks").join(format!("chunk-{c:06}.{ext}"))
}

/// Joins the chunks of shard folders of one run into `out` (which may be one
/// of them): every folder must carry the first one's hash and chunk size.
/// Returns the store of `out` and the first folder's manifest (its hash under
/// `spec_hash`), from which the caller assembles the outputs.
pub fn merge(dirs: &[PathBuf], out: &Path, kind: Kind) -> Result<(Store, Map<String, Value>), StoreError> {
    let first = dirs.first().ok_or(StoreError::NoFolders)?;
    let mut manifest = match read_json(&first.join("manifest.json"))? {
        Value::Object(m) => m,
        _ => return Err(StoreError::Parse { path: first.join("manifest.json").display().to_string(), message: "not a JSON object".into() }),
    };
    let hash = hash_of(&Value::Object(manifest.clone())).unwrap_or("").to_string();
    for d in dirs {
        let m = read_json(&d.join("manifest.json"))?;
        if hash_of(&m) != Some(hash.as_str()) {
            return Err(StoreError::MergeAnotherRun { dir: d.display().to_string(), kind: kind.name, found: shown(hash_of(&m)), hash });
        }
        if m.get("chunk_size") != manifest.get("chunk_size") {
            let size = |v: Option<&Value>| v.map(Value::to_string).unwrap_or_else(|| "none".into());
            return Err(StoreError::MergeChunkSize { dir: d.display().to_string(), found: size(m.get("chunk_size")), want: size(manifest.get("chunk_size")) });
        }
    }
    let chunk_size = manifest.get("chunk_size").and_then(Value::as_u64).unwrap_or(1) as usize;
    // The output folder may be new, one of the shards, or an earlier merge of this run.
    let store = Store::open(out, kind, &hash, chunk_size)?;
    for d in dirs {
        if same_folder(d, out) {
            continue;
        }
        let entries = std::fs::read_dir(d.join("chunks")).map_err(|e| read_err(&d.join("chunks"), e))?;
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().to_string();
            let ours = name.starts_with("chunk-") && std::iter::once("json").chain(kind.side.iter().copied()).any(|ext| name.ends_with(&format!(".{ext}")));
            if ours {
                let bytes = std::fs::read(e.path()).map_err(|x| read_err(&e.path(), x))?;
                let target = out.join("chunks").join(&name);
                crate::io::write_atomic(&target, &bytes).map_err(|x| write_err(&target, x))?;
            }
        }
    }
    manifest.remove(OLD_HASH_KEY);
    manifest.insert(HASH_KEY.into(), Value::String(hash));
    Ok((store, manifest))
}

fn same_folder(a: &Path, b: &Path) -> bool {
    a == b || matches!((a.canonicalize(), b.canonicalize()), (Ok(x), Ok(y)) if x == y)
}
