//! Tables as pandas reads them: a study's and an ensemble's results.parquet
//! keep booleans, lists and nulls typed, the columns of dotted keys are
//! reachable as attributes (`df.defect_race`), and the CSV has the same
//! columns. Short runs on the f64 reference (about 10 s).

use std::path::Path;
use std::process::Command;

fn ballpass(args: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_ballpass")).args(args).env("XDG_RUNTIME_DIR", std::env::temp_dir()).output().unwrap();
    assert!(o.status.success(), "ballpass {args:?}: {}", String::from_utf8_lossy(&o.stderr));
}

fn python(check: &str, dir: &Path) {
    let ok = |c: &mut Command| c.output().map(|o| o.status.success()).unwrap_or(false);
    if !ok(Command::new("python3").args(["-c", "import numpy, pandas, pyarrow"])) {
        assert!(
            ok(Command::new("python3").args(["-m", "pip", "install", "-q", "numpy", "pandas", "pyarrow"])),
            "numpy, pandas and pyarrow are needed and `pip install` failed"
        );
    }
    let py = Command::new("python3").args(["-c", check, dir.to_str().unwrap()]).output().unwrap();
    println!("{}", String::from_utf8_lossy(&py.stdout));
    assert!(py.status.success(), "{}", String::from_utf8_lossy(&py.stderr));
}

/// Two races, every ball's diameter drawn.
const STUDY: &str = r#"
[study]
preset = "niu2015"
samples = 1
seed = 5
[overrides]
"defect.angle_deg" = 100
"simulation.settle_s" = 0.0003
"simulation.duration_s" = 0.001
"simulation.output_rate_hz" = 100000
[[sweep]]
key = "defect.race"
values = ["outer", "inner"]
[[random]]
key = "bearing.ball_diameter_m"
distribution = "normal"
mean = 0.0127
std = 2.5e-7
per_ball = true
"#;

#[test]
fn study_results_read_by_pandas_are_typed_and_dot_accessible() {
    let tmp = tempfile::tempdir().unwrap();
    let study = tmp.path().join("races.toml");
    std::fs::write(&study, STUDY).unwrap();
    let out = tmp.path().join("out");
    ballpass(&["study", study.to_str().unwrap(), "--backend", "cpu", "--out", out.to_str().unwrap(), "--quiet"]);
    python(
        r#"
import sys, numpy as np, pandas as pd
d = sys.argv[1]
df = pd.read_parquet(d + "/results.parquet")
csv = pd.read_csv(d + "/results.csv")
assert len(df) == len(csv) == 2, (len(df), len(csv))
assert list(df.columns) == list(csv.columns), (list(df.columns), list(csv.columns))
assert not [c for c in df.columns if not c.isidentifier()], list(df.columns)
assert df["diverged"].dtype == np.bool_ and csv["diverged"].dtype == np.bool_, (df["diverged"].dtype, csv["diverged"].dtype)
assert not df.diverged.any()
assert sorted(df.defect_race) == ["inner", "outer"], list(df.defect_race)
assert df.bearing_ball_diameter_rms_deviation_m.dtype == np.float64 and (df.bearing_ball_diameter_rms_deviation_m > 0).all()
assert df.bpfo_hz_dynamic.dtype == np.float64 and df["index"].dtype == np.int64, (df.bpfo_hz_dynamic.dtype, df["index"].dtype)
assert df.reason.isna().all(), list(df.reason)
print("study columns:", dict(df.dtypes.astype(str)))
"#,
        &out,
    );
}

#[test]
fn ensemble_results_come_as_parquet_too_with_lists_nulls_and_the_varied_key_dot_accessible() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    ballpass(&[
        // At 12000 r/min the 40 ms record is too short for the envelope (no band: a null); at 15000 it has one.
        "ensemble", "--variants", "2", "--vary", "operating.shaft_rpm=12000:15000", "--backend", "cpu", "--set", "defect.race=outer",
        "--set", "defect.angle_deg=100", "--set", "simulation.settle_s=0.01", "--set", "simulation.duration_s=0.04", "--out",
        out.to_str().unwrap(), "--quiet",
    ]);
    python(
        r#"
import sys, json, numpy as np, pandas as pd
d = sys.argv[1]
df = pd.read_parquet(d + "/results.parquet")
csv = pd.read_csv(d + "/results.csv")
js = json.load(open(d + "/results.json"))
assert list(df.columns) == list(csv.columns) and len(df) == len(csv) == len(js) == 2
assert list(df.operating_shaft_rpm) == [12000.0, 15000.0] == [r["parameters"]["operating.shaft_rpm"] for r in js], list(df.operating_shaft_rpm)
band = df.envelope_band_hz
assert band.iloc[0] is None and js[0]["envelope_band_hz"] is None, band.iloc[0]
assert isinstance(band.iloc[1], np.ndarray) and band.iloc[1].dtype == np.float64 and list(band.iloc[1]) == js[1]["envelope_band_hz"], band.iloc[1]
assert list(df.envelope_detected.iloc[1]) == js[1]["envelope_detected"]
assert list(df.bpfo_hz_dynamic) == [r["bpfo_hz_dynamic"] for r in js]
assert df.steps.dtype == np.int64 and df.bpfo_hz_dynamic.dtype == np.float64
assert "impacts" not in df.columns and "crossing" not in df.columns and "parameters" not in df.columns
print("ensemble columns:", dict(df.dtypes.astype(str)))
"#,
        &out,
    );
}
