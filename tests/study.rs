//! Studies: a 256-variant Monte Carlo on the kernels (lavapipe on CI),
//! reproduced exactly with another chunk size and by shards; clear errors
//! for bad study files.

use std::path::Path;
use std::process::Command;

fn ballpass(args: &[&str]) -> std::process::Output {
    // The kernels (lavapipe where there is no GPU) unless a test says otherwise: auto would take the f64 reference.
    let kernels: &[&str] = if args[0] == "study" && !args.contains(&"--backend") { &["--backend", "gpu"] } else { &[] };
    Command::new(env!("CARGO_BIN_EXE_ballpass"))
        .args(args)
        .args(kernels)
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .unwrap()
}

fn ok(args: &[&str]) {
    let o = ballpass(args);
    assert!(o.status.success(), "ballpass {args:?}: {}", String::from_utf8_lossy(&o.stderr));
}

const MC: &str = r#"
[study]
preset = "niu2015"
samples = 256
seed = 7
name = "outer spall, uncertain friction and loads"
[overrides]
"defect.race" = "outer"
"defect.angle_deg" = 100
"simulation.settle_s" = 0.0003
"simulation.duration_s" = 0.001
"simulation.output_rate_hz" = 100000
[[random]]
key = "traction.mu_inf"
distribution = "uniform"
low = 0.02
high = 0.08
[[random]]
key = "operating.axial_load_n"
distribution = "truncnormal"
mean = 2000
std = 200
low = 1500
high = 2500
[[random]]
key = "bearing.ball_diameter_m"
distribution = "normal"
mean = 0.0127
std = 2.5e-7
per_ball = true
"#;

fn results(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("results.csv")).unwrap()
}

#[test]
fn monte_carlo_of_256_variants_is_reproduced_by_another_chunking_in_shards() {
    let tmp = tempfile::tempdir().unwrap();
    let study = tmp.path().join("mc.toml");
    std::fs::write(&study, MC).unwrap();
    let s = study.to_str().unwrap();
    let t0 = std::time::Instant::now();
    let a = tmp.path().join("a");
    ok(&["study", s, "--out", a.to_str().unwrap(), "--chunk", "64", "--quiet"]);
    let once = t0.elapsed().as_secs_f64();
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(a.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["variants"], 256);
    assert_eq!(summary["diverged"], 0);
    let bpfo = &summary["outputs"]["bpfo_hz_dynamic"];
    println!(
        "256 variants in {once:.1} s; BPFO {:.2} ± {:.3} Hz (p5 {:.2}, p95 {:.2}); impact spacing std {:.3} %",
        bpfo["mean"].as_f64().unwrap(),
        bpfo["std"].as_f64().unwrap(),
        bpfo["p5"].as_f64().unwrap(),
        bpfo["p95"].as_f64().unwrap(),
        summary["outputs"]["impact_spacing_std_percent"]["mean"].as_f64().unwrap_or(f64::NAN)
    );
    assert!(bpfo["std"].as_f64().unwrap() > 0.0, "the draws scatter the BPFO");
    // Two shards of another chunk size, merged: the same table, byte for byte.
    let (s1, s2, m) = (tmp.path().join("s1"), tmp.path().join("s2"), tmp.path().join("m"));
    ok(&["study", s, "--out", s1.to_str().unwrap(), "--chunk", "25", "--shard", "1/2", "--quiet"]);
    ok(&["study", s, "--out", s2.to_str().unwrap(), "--chunk", "25", "--shard", "2/2", "--quiet"]);
    ok(&["merge", s1.to_str().unwrap(), s2.to_str().unwrap(), "--out", m.to_str().unwrap()]);
    assert_eq!(results(&a), results(&m), "chunking and sharding changed the results");
    let merged: serde_json::Value = serde_json::from_slice(&std::fs::read(m.join("summary.json")).unwrap()).unwrap();
    assert_eq!(merged["outputs"], summary["outputs"]);
    // Resuming skips the finished chunks.
    let o = ballpass(&["study", s, "--out", a.to_str().unwrap(), "--chunk", "64"]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("ran 0 chunks, 4 already done"));
}

#[test]
fn bad_study_files_get_clear_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let check = |body: &str, needles: &[&str]| {
        let p = tmp.path().join("bad.toml");
        std::fs::write(&p, body).unwrap();
        let o = ballpass(&["study", p.to_str().unwrap(), "--out", tmp.path().join("o").to_str().unwrap(), "--backend", "cpu"]);
        assert_eq!(o.status.code(), Some(2), "{body}");
        let e = String::from_utf8_lossy(&o.stderr);
        for n in needles {
            assert!(e.contains(n), "`{e}` lacks `{n}`");
        }
    };
    check("[study]\npreset = \"niu2015\"\nsamplez = 3\n", &["samplez"]);
    check("[study]\npreset = \"niu2015\"\n[[sweep]]\nkey = \"operating.shaft_speed\"\nvalues = [1, 2]\n", &["shaft_speed", "variant 0"]);
    check("[study]\npreset = \"niu2015\"\nsamples = 4\n[[random]]\nkey = \"traction.mu_inf\"\ndistribution = \"normal\"\nmean = 0.05\nstd = -1\n", &["traction.mu_inf", "std"]);
    check("[study]\npreset = \"niu2015\"\nsamples = 4\n[[random]]\nkey = \"traction.mu_inf\"\ndistribution = \"beta\"\n", &["beta", "uniform"]);
    // A study too large to hold is refused before anything is allocated.
    check("[study]\npreset = \"niu2015\"\nsamples = 100000000000\n[[random]]\nkey = \"traction.mu_inf\"\ndistribution = \"uniform\"\nlow = 0.02\nhigh = 0.08\n", &["samples", "GB", "--shard"]);
    // A key swept twice, or swept and drawn, would keep one of them silently.
    check("[study]\npreset = \"niu2015\"\n[[sweep]]\nkey = \"operating.shaft_rpm\"\nvalues = [3000.0]\n[[sweep]]\nkey = \"operating.shaft_rpm\"\nvalues = [6000.0]\n", &["operating.shaft_rpm", "again"]);
    check("[study]\npreset = \"niu2015\"\nsamples = 2\n[[sweep]]\nkey = \"traction.mu_inf\"\nvalues = [0.05]\n[[random]]\nkey = \"traction.mu_inf\"\ndistribution = \"uniform\"\nlow = 0.01\nhigh = 0.1\n", &["traction.mu_inf", "[[random]]"]);
    check("[study]\npreset = \"niu2015\"\nsamples = 4\n[[random]]\nkey = \"x.y\"\ndistribution = \"truncnormal\"\nmean = 0\nstd = 1\nlow = 10\nhigh = 11\n", &["truncnormal", "[10, 11]"]);
    check("[study]\npreset = \"niu2015\"\n[[sweep]]\nkey = \"bearing.ball_diameter_m\"\nvalues = [0.0127, 0.02]\n", &["variant 1", "bearing.ball"]);
    check("[study]\nbase = \"missing.toml\"\n", &["missing.toml"]);
}

const DRAWS: &str = "[study]\npreset = \"niu2015\"\nseed = 5\n[[sweep]]\nkey = \"bearing.outer_groove_curvature\"\nalso = [\"bearing.inner_groove_curvature\"]\nvalues = [0.51, 0.55]\n\
    [[random]]\nkey = \"traction.mu_inf\"\ndistribution = \"lognormal\"\nmedian = 0.05\nsigma = 0.2\n\
    [[random]]\nkey = \"bearing.ball_diameter_m\"\ndistribution = \"normal\"\nmean = 0.0127\nstd = 2.5e-7\nper_ball = true\n";

fn design(dir: &Path, name: &str, samples: usize, seed: u64) -> ballpass::study::Design {
    let p = dir.join(name);
    std::fs::write(&p, DRAWS.replace("seed = 5", &format!("seed = {seed}\nsamples = {samples}"))).unwrap();
    let (spec, _) = ballpass::study::StudySpec::load(&p).unwrap();
    ballpass::study::Design::new(spec, &p).unwrap()
}

/// Variant i's drawn values and every ball's drawn diameter.
fn draws(d: &ballpass::study::Design, i: usize) -> (Vec<(String, toml::Value)>, Vec<f64>) {
    let (c, v) = d.variant(i).unwrap();
    (v, c.bearing.ball_diameter_deviations_m.clone().unwrap_or_default())
}

#[test]
fn a_sweep_can_set_several_keys_together() {
    let tmp = tempfile::tempdir().unwrap();
    let d = design(tmp.path(), "s.toml", 3, 5);
    assert_eq!(d.variants(), 6);
    let (c, _) = d.variant(4).unwrap();
    assert_eq!(c.bearing.inner_groove_curvature, 0.55);
    assert_eq!(c.bearing.outer_groove_curvature, 0.55);
}

#[test]
fn variant_7_draws_the_same_alone_within_a_batch_in_any_design_size_and_shard() {
    let tmp = tempfile::tempdir().unwrap();
    // Alone: the first variant this design is asked for.
    let d = design(tmp.path(), "a.toml", 12, 5);
    let alone = draws(&d, 7);
    assert!(alone.0.iter().any(|(k, _)| k == "traction.mu_inf") && alone.1.len() == d.variant(0).unwrap().0.bearing.balls as usize);
    // Within a batch, drawn in order and in reverse.
    let batch: Vec<_> = (0..d.variants()).map(|i| draws(&d, i)).collect();
    assert_eq!(batch[7], alone, "variant 7 within a batch in order");
    let reverse: Vec<_> = (0..d.variants()).rev().map(|i| draws(&d, i)).collect();
    assert_eq!(reverse[d.variants() - 1 - 7], alone, "variant 7 within a batch in reverse");
    // In a design of another size (variant 7 its last, or one of many): same
    // sample, same point, same draws.
    let (small, big) = (design(tmp.path(), "b.toml", 8, 5), design(tmp.path(), "c.toml", 40, 5));
    assert_eq!(draws(&small, 7), alone, "draws in a design of 8 samples");
    assert_eq!(draws(&big, 7), alone, "draws in a design of 40 samples");
    // The draws do vary: with the index and with the seed.
    assert_ne!(batch[6], alone);
    assert_ne!(draws(&design(tmp.path(), "d.toml", 12, 6), 7), alone);

    // Across shard splits: variant 7 run alone (chunk 1, shard 8 of 12) and
    // within a chunk of 5 (shard 2 of 3) gives the same row, draws and outputs.
    let p = tmp.path().join("run.toml");
    let body = DRAWS.replace("seed = 5", "seed = 5\nsamples = 6")
        + "[overrides]\n\"simulation.settle_s\" = 0.0002\n\"simulation.duration_s\" = 0.001\n\"simulation.output_rate_hz\" = 100000\n";
    std::fs::write(&p, body).unwrap();
    let row7 = |chunk: &str, shard: &str, out: &str| {
        let out = tmp.path().join(out);
        ok(&["study", p.to_str().unwrap(), "--out", out.to_str().unwrap(), "--chunk", chunk, "--shard", shard, "--backend", "cpu", "--quiet"]);
        let mut r = csv::Reader::from_path(out.join("results.csv")).unwrap();
        let head: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
        let rows: Vec<Vec<String>> = r.records().map(|x| x.unwrap().iter().map(str::to_string).collect()).collect();
        let row = rows.into_iter().find(|x| x[head.iter().position(|h| h == "index").unwrap()] == "7").expect("variant 7's row");
        head.into_iter().zip(row).filter(|(h, _)| h != "backend").collect::<Vec<_>>()
    };
    let one = row7("1", "8/12", "one");
    let five = row7("5", "2/3", "five");
    assert!(one.iter().any(|(h, v)| h == "traction_mu_inf" && v.parse::<f64>().unwrap() == alone.0.iter().find(|(k, _)| k == "traction.mu_inf").unwrap().1.as_float().unwrap()));
    assert!(one.iter().any(|(h, v)| h == "diverged" && v == "false"), "{one:?}");
    assert_eq!(one, five, "variant 7 alone and within a chunk of 5");
}

#[test]
fn a_variant_refused_inside_a_chunk_is_named_by_its_study_index() {
    // 40 strips are more than the kernels hold: variant 1 is refused at preparation, alone in its chunk.
    let tmp = tempfile::tempdir().unwrap();
    let study = tmp.path().join("strips.toml");
    std::fs::write(
        &study,
        "[study]\npreset = \"niu2015\"\nsamples = 1\nseed = 1\nname = \"strips\"\n[overrides]\n\
         \"simulation.settle_s\" = 0.0003\n\"simulation.duration_s\" = 0.001\n\"simulation.output_rate_hz\" = 100000\n\
         [[sweep]]\nkey = \"traction.strips\"\nvalues = [11, 40]\n",
    )
    .unwrap();
    let out = tmp.path().join("out");
    ok(&["study", study.to_str().unwrap(), "--out", out.to_str().unwrap(), "--chunk", "1", "--backend", "cpu-f32", "--quiet"]);
    let table = results(&out);
    let refused: Vec<&str> = table.lines().filter(|l| l.contains("exceeds")).collect();
    assert_eq!(refused.len(), 1, "{table}");
    assert!(refused[0].contains("variant 1: ") && refused[0].contains("traction.strips = 40"), "not named by its study index: {}", refused[0]);
}
