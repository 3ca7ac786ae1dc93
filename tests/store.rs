//! The chunk store shared by studies and data sets: a rerun skips the
//! chunks done, redoes a chunk of another run, merges only folders of one
//! run, and still reads the folders written before (hash as `study_hash`).

use std::path::Path;

use ballpass::store::{self, Kind, Store, StoreError};
use serde_json::{json, Map, Value};

const STUDY: Kind = Kind { name: "study", unit: "variants", side: &[] };
const DATASET: Kind = Kind { name: "dataset", unit: "examples", side: &["npy"] };

fn body(rows: &[u64]) -> Map<String, Value> {
    let mut m = Map::new();
    m.insert("rows".into(), json!(rows.iter().map(|i| json!({"index": i})).collect::<Vec<_>>()));
    m
}

fn manifest(chunk_size: usize, chunks: usize) -> Map<String, Value> {
    let mut m = Map::new();
    m.insert("chunk_size".into(), json!(chunk_size));
    m.insert("chunks".into(), json!(chunks));
    m
}

fn json_of(p: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(p).unwrap()).unwrap()
}

#[test]
fn a_rerun_skips_the_chunks_done_and_redoes_one_of_another_run() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let (h, other) = (store::spec_hash("seed = 1"), store::spec_hash("seed = 2"));
    assert_ne!(h, other);
    let s = Store::open(&dir, STUDY, &h, 3).unwrap();
    assert_eq!((s.chunks(10), s.range(3, 10)), (4, 9..10));
    s.commit(0, body(&[0, 1, 2])).unwrap();
    s.commit(2, body(&[6, 7, 8])).unwrap();
    // Chunk 1 left by a run of another spec (no manifest yet: an interrupted first run).
    Store::open(&dir, STUDY, &other, 3).unwrap().commit(1, body(&[3, 4, 5])).unwrap();
    let chunk = json_of(&s.file(0, "json"));
    assert_eq!((chunk["spec_hash"].as_str(), chunk["chunk"].as_u64()), (Some(h.as_str()), Some(0)));
    assert_eq!(s.todo(4, (1, 1)), (vec![1, 3], 2), "chunks 0 and 2 are done, 1 is another run's");
    // Shard 2 of 2 holds chunks 1 and 3, neither done.
    assert_eq!(s.todo(4, (2, 2)), (vec![1, 3], 0));
    let read: Vec<usize> = s.read_done(4).unwrap().into_iter().map(|(c, _)| c).collect();
    assert_eq!(read, vec![0, 2], "another run's chunk is not read back");
    // A data set's chunk is done only with its signals beside it.
    let d = Store::open(&tmp.path().join("data"), DATASET, &h, 2).unwrap();
    d.commit(0, body(&[0, 1])).unwrap();
    assert!(!d.is_done(0));
    std::fs::write(d.file(0, "npy"), b"x").unwrap();
    assert!(d.is_done(0));
}

#[test]
fn a_folder_of_another_run_is_refused_naming_the_folder_and_the_hash() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let (h, other) = (store::spec_hash("a"), store::spec_hash("b"));
    Store::open(&dir, STUDY, &h, 4).unwrap().write_manifest(manifest(4, 2)).unwrap();
    let e = Store::open(&dir, STUDY, &other, 4).err().expect("another hash");
    assert!(matches!(e, StoreError::AnotherRun { .. }), "{e}");
    let m = e.to_string();
    assert!(m.contains(&dir.display().to_string()) && m.contains(&h) && m.contains("another study"), "{m}");
    let e = Store::open(&dir, STUDY, &h, 5).err().expect("another chunk size").to_string();
    assert!(e.contains("--chunk 4"), "{e}");
    assert!(Store::open(&dir, STUDY, &h, 4).is_ok());
}

#[test]
fn merge_joins_shards_of_one_run_and_refuses_a_folder_of_another() {
    let tmp = tempfile::tempdir().unwrap();
    let (h, other) = (store::spec_hash("a"), store::spec_hash("b"));
    let (s1, s2, s3, out) = (tmp.path().join("s1"), tmp.path().join("s2"), tmp.path().join("s3"), tmp.path().join("out"));
    for (dir, c) in [(&s1, 0), (&s2, 1)] {
        let s = Store::open(dir, STUDY, &h, 2).unwrap();
        s.write_manifest(manifest(2, 2)).unwrap();
        s.commit(c, body(&[2 * c as u64, 2 * c as u64 + 1])).unwrap();
    }
    let s = Store::open(&s3, STUDY, &other, 2).unwrap();
    s.write_manifest(manifest(2, 2)).unwrap();
    s.commit(0, body(&[0, 1])).unwrap();
    let e = store::merge(&[s1.clone(), s3.clone()], &out, STUDY).err().expect("another run").to_string();
    assert!(e.contains(&s3.display().to_string()) && e.contains(&h) && e.contains(&other), "{e}");
    assert!(!out.join("chunks").exists(), "nothing merged before the check");
    let (merged, m) = store::merge(&[s1.clone(), s2.clone()], &out, STUDY).unwrap();
    assert_eq!(m["spec_hash"].as_str(), Some(h.as_str()));
    assert_eq!(merged.todo(2, (1, 1)), (vec![], 2));
    assert_eq!(merged.read_done(2).unwrap().len(), 2);
}

#[test]
fn a_study_folder_with_its_hash_as_study_hash_resumes_and_merges() {
    let tmp = tempfile::tempdir().unwrap();
    let h = store::spec_hash("[study]\nsamples = 4\n");
    let (old, out) = (tmp.path().join("old"), tmp.path().join("out"));
    // As studies wrote their folders before the store was shared.
    std::fs::create_dir_all(old.join("chunks")).unwrap();
    std::fs::write(old.join("manifest.json"), json!({"study_hash": h, "chunk_size": 2, "chunks": 2}).to_string()).unwrap();
    std::fs::write(old.join("chunks/chunk-000000.json"), json!({"study_hash": h, "chunk": 0, "rows": [{"index": 0}, {"index": 1}]}).to_string()).unwrap();
    let s = Store::open(&old, STUDY, &h, 2).expect("the old key is read");
    assert!(s.is_done(0) && !s.is_done(1));
    assert_eq!(s.todo(2, (1, 1)), (vec![1], 1));
    let (merged, m) = store::merge(&[old.clone()], &out, STUDY).unwrap();
    assert_eq!(merged.read_done(2).unwrap().len(), 1);
    assert_eq!(m.get("spec_hash").and_then(Value::as_str), Some(h.as_str()));
    assert!(!m.contains_key("study_hash"), "one key written");
    // A resumed old folder's manifest is rewritten with the one key.
    s.write_manifest(manifest(2, 2)).unwrap();
    let written = json_of(&old.join("manifest.json"));
    assert_eq!((written["spec_hash"].as_str(), written.get("study_hash")), (Some(h.as_str()), None));
}

#[test]
fn shards_come_from_the_flag_and_bad_ones_are_named() {
    assert_eq!(store::shard_from(Some("2/8")).unwrap(), (2, 8));
    for (bad, needle) in [("3/2", "1 ≤ K ≤ N"), ("x/2", "K is not a number"), ("2", "expected K/N")] {
        let e = store::shard_from(Some(bad)).unwrap_err().to_string();
        assert!(e.contains(&format!("--shard {bad}")) && e.contains(needle), "{e}");
    }
    assert_eq!(store::shard_chunks(7, (2, 3)), vec![1, 4]);
}
