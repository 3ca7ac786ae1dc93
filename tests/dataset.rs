//! Datasets: generated on the f64 reference (what `auto` takes without a
//! hardware GPU; the kernels' ensemble is tested in gpu.rs and study.rs),
//! loaded by numpy and pandas, byte-identical when rerun as two shards and
//! merged.

use std::path::Path;
use std::process::Command;

const SPEC: &str = r#"
[dataset]
bearing = "niu2015"
classes = ["healthy", "outer", "inner", "ball"]
examples_per_class = 2
seed = 3
sampling_rate_hz = 25600
segment_samples = 512
segments_per_example = 2
chunk = 4
splits = { train = 0.5, validation = 0.5, test = 0.0 }
[dataset.choices]
"operating.shaft_rpm" = [3000, 6000]
[dataset.ranges]
"defect.width_m" = [0.5e-3, 1.5e-3]
"operating.axial_load_n" = [1500, 2000]
[dataset.noise]
snr_db = [10, 20]
[dataset.sensor]
noise_floor_m_s2_per_sqrt_hz = 3e-5
gain_scatter_db = 1.0
[dataset.simulation]
duration_s = 0.045
settle_s = 0.005
"#;

/// Runs ballpass (stderr not a terminal: progress comes as log lines); returns stderr.
fn ballpass(args: &[&str]) -> String {
    let backend: &[&str] = if args[0] == "dataset" { &["--backend", "cpu"] } else { &[] };
    let o = Command::new(env!("CARGO_BIN_EXE_ballpass"))
        .args(args)
        .args(backend)
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .env("BALLPASS_PROGRESS_INTERVAL_S", "0")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(o.status.success(), "ballpass {args:?}: {err}");
    err
}

fn python_ready() {
    let ok = |c: &mut Command| c.output().map(|o| o.status.success()).unwrap_or(false);
    if !ok(Command::new("python3").args(["-c", "import numpy, pandas, pyarrow"])) {
        assert!(
            ok(Command::new("python3").args(["-m", "pip", "install", "-q", "numpy", "pandas", "pyarrow"])),
            "numpy, pandas and pyarrow are needed and `pip install` failed"
        );
    }
}

fn same(a: &Path, b: &Path, files: &[&str]) {
    for f in files {
        assert_eq!(std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap(), "{f} differs");
    }
}

#[test]
fn dataset_loads_in_python_reruns_identically_and_merges_from_shards() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("small.toml");
    std::fs::write(&spec, SPEC).unwrap();
    let s = spec.to_str().unwrap();
    let a = tmp.path().join("a");
    let log = ballpass(&["dataset", s, "--out", a.to_str().unwrap()]);
    // Progress within a chunk (a fraction of its simulations), with a rate and an ETA.
    let lines: Vec<&str> = log.lines().filter(|l| l.starts_with("dataset: ")).collect();
    let count = |l: &str| l.trim_start_matches("dataset: ").split('/').next().and_then(|x| x.parse::<f64>().ok()).unwrap();
    assert!(lines.iter().any(|l| (0.0..4.0).contains(&count(l)) && count(l) > 0.0 && l.contains("/8 simulations") && l.contains("chunk 1/2") && l.contains("simulations/s, ETA")), "{log}");
    assert!(lines.last().is_some_and(|l| l.starts_with("dataset: 8/8 simulations (100 %)")), "{log}");
    // The shortcut check's warning reaches stderr exactly when the report has one.
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(a.join("report.json")).unwrap()).unwrap();
    assert_eq!(log.contains("warning: shortcut:"), report["shortcut"]["passes"] == false, "{log}");
    python_ready();
    let check = r#"
import json, sys
import numpy as np, pandas as pd
d = sys.argv[1]
x = np.load(d + "/signals.npy")
m = json.load(open(d + "/manifest.json"))
labels = pd.read_parquet(d + "/labels.parquet")
csv = pd.read_csv(d + "/labels.csv")
assert x.dtype == np.float32 and x.flags["C_CONTIGUOUS"], x.dtype
assert x.shape == (16, 512) == tuple(m["signals"]["shape"]), x.shape
assert len(labels) == len(csv) == 16
assert list(labels["example_id"]) == list(csv["example_id"])
assert sorted(labels["class"].unique()) == ["ball", "healthy", "inner", "outer"]
assert sorted(labels.operating_shaft_rpm.unique()) == [3000, 6000]
assert list(labels.columns) == list(csv.columns) and all(c.isidentifier() for c in labels.columns), list(labels.columns)
assert labels.diverged.dtype == np.bool_ and not labels.diverged.any(), labels.diverged.dtype
# Seeds span all 64 bits: none lost to a signed column.
assert labels.seed.notna().all() and labels.seed.dtype == np.uint64 and labels.seed.max() >= 2**63, labels.seed.dtype
per_class = labels[labels.segment == 0].groupby("class").size().to_dict()
counts = {k: sum(v.values()) for k, v in m["class_counts"].items()}
assert per_class == counts == {"ball": 2, "healthy": 2, "inner": 2, "outer": 2}, (per_class, counts)
# No simulation in two splits (segments of one example stay together).
assert labels.groupby("example_id")["split"].nunique().max() == 1
assert set(labels["split"]) == {"train", "validation"}
assert labels[labels["class"] == "healthy"]["severity_width_m"].isna().all()
assert np.isfinite(x).all() and (x.std(axis=1) > 0).all()
assert labels.groupby("example_id")["sensor_gain_db"].nunique().max() == 1 and labels["sensor_gain_db"].std() > 0
r = json.load(open(d + "/report.json"))
for k in ["chance", "level_only_accuracy", "rms_kurtosis_accuracy", "passes", "warning"]:
    assert k in r["shortcut"] and k in m["shortcut"], k
assert r["shortcut"]["chance"] == 0.25 and r["shortcut"]["segments"] == 16, r["shortcut"]
sc = r["shortcut"]
assert (sc["warning"] is None) == sc["passes"] and r["warnings"] == ([] if sc["passes"] else [sc["warning"]]), r["warnings"]
assert r["faulty_to_healthy_rms_ratio"] > 0
print("python ok:", x.shape, dict(labels.groupby(["class", "split"]).size()))
"#;
    let py = Command::new("python3").args(["-c", check, a.to_str().unwrap()]).output().unwrap();
    println!("{}", String::from_utf8_lossy(&py.stdout));
    assert!(py.status.success(), "{}", String::from_utf8_lossy(&py.stderr));
    let (s1, s2, m) = (tmp.path().join("s1"), tmp.path().join("s2"), tmp.path().join("m"));
    ballpass(&["dataset", s, "--out", s1.to_str().unwrap(), "--shard", "1/2", "--quiet"]);
    ballpass(&["dataset", s, "--out", s2.to_str().unwrap(), "--shard", "2/2", "--quiet"]);
    ballpass(&["merge", s1.to_str().unwrap(), s2.to_str().unwrap(), "--out", m.to_str().unwrap()]);
    // A rerun, split in two shards and merged: the same bytes.
    same(&a, &m, &["signals.npy", "labels.parquet", "labels.csv", "report.json"]);
}
