//! Files in and out: `.npy` arrays, PNG plots, atomic writes, the output-folder policy.

pub mod npy;
pub mod out_dir;
pub mod plot;
pub mod table;

use std::path::Path;

/// Memory the system can still give this process (MemAvailable of
/// /proc/meminfo), where the system says.
pub fn available_memory_bytes() -> Option<u64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// Refuses to hold `count` items of about `bytes_each` in memory when they
/// would take more than half of what is available; `what` names the items
/// and the keys that set their number.
pub fn check_memory(count: usize, bytes_each: usize, what: &str) -> Result<(), String> {
    let need = count as f64 * bytes_each as f64;
    match available_memory_bytes() {
        Some(avail) if need > 0.5 * avail as f64 => Err(format!(
            "{what}: {count} of them hold about {:.3} GB in memory before anything runs, more than half of the {:.1} GB available; split the work (fewer variants per run, or --shard K/N of a study)",
            need * 1e-9,
            avail as f64 * 1e-9
        )),
        _ => Ok(()),
    }
}

/// Writes `bytes` to `path` atomically: a temporary file in the same folder,
/// then a rename, so that a reader never sees half a file. A failed write
/// (a full disk, a folder in the way) removes its temporary file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    let mut tmp = tempfile::Builder::new().prefix(&format!(".{name}.")).suffix(".tmp").tempfile_in(dir)?;
    tmp.write_all(bytes)?;
    tmp.persist(path).map(|_| ()).map_err(|e| e.error)
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_failed_write_leaves_no_temporary_file() {
        let d = tempfile::tempdir().unwrap();
        let target = d.path().join("summary.json");
        std::fs::create_dir(&target).unwrap();
        std::fs::write(target.join("inside"), b"x").unwrap();
        assert!(super::write_atomic(&target, b"{}").is_err());
        let left: Vec<_> = std::fs::read_dir(d.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(left, vec![std::ffi::OsString::from("summary.json")], "{left:?}");
        super::write_atomic(&d.path().join("ok.json"), b"{}").unwrap();
        assert_eq!(std::fs::read(d.path().join("ok.json")).unwrap(), b"{}");
    }
}
