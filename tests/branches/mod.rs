//! The model branches the f32 kernels are compared on — against the f64
//! reference (tests/gpu.rs) and against their CPU twin (tests/kernel_twin.rs):
//! one list, so a branch added to one comparison is in both.

use ballpass::config::{load_case, Case};

/// Ball diameters up to a micrometre from nominal (a real set is never
/// exactly alike).
pub const SCATTER: &str = "bearing.ball_diameter_deviations_m=[1e-6,-5e-7,0,2e-7,0,0,-1e-6,0,3e-7,0,0,0,-2e-7,0]";

/// A niu2015 case with `sets` applied.
pub fn case(sets: &[&str]) -> Case {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    load_case(Some("niu2015"), None, &sets).unwrap()
}

/// Every model branch with `window` (settle and record overrides) applied,
/// and `extra`'s (branch, override) pairs on the branches they name; the
/// two-defect case is written as a case file into `dir`.
pub fn cases(dir: &std::path::Path, window: &[&str], extra: &[(&str, &'static str)]) -> Vec<(&'static str, Case)> {
    let list: Vec<(&'static str, Vec<&str>)> = vec![
        ("simple traction, outer spall", vec!["defect.race=outer", "defect.angle_deg=100"]),
        ("Gupta traction", vec!["traction.model=gupta"]),
        ("smooth traction", vec!["traction.model=smooth"]),
        ("inner-land guidance", vec!["cage.guidance=inner"]),
        ("point-mass inner spall", vec!["defect.race=inner", "defect.angle_deg=100", "defect.ball_model=point"]),
        ("radial load, outer spall", vec!["operating.radial_load_n=1000", "defect.race=outer", "defect.angle_deg=100"]),
        ("per-ball scatter", vec![SCATTER]),
        ("smooth traction, per-ball scatter", vec!["traction.model=smooth", SCATTER]),
        ("ball spall", vec!["defect.race=ball", "defect.angle_deg=90"]),
    ];
    let mut out: Vec<(&'static str, Case)> = list
        .into_iter()
        .map(|(n, mut s)| {
            s.extend(extra.iter().filter(|e| e.0 == n).map(|e| e.1));
            (n, case(&[window, &s[..]].concat()))
        })
        .collect();
    let two = dir.join("two-defects.toml");
    std::fs::write(
        &two,
        "[[defect]]\nrace = \"outer\"\nwidth_m = 1e-3\ndepth_m = 1e-4\nangle_deg = 100\n\
         [[defect]]\nrace = \"inner\"\nwidth_m = 0.5e-3\ndepth_m = 1e-4\nangle_deg = 40\n",
    )
    .unwrap();
    let sets: Vec<String> = window.iter().map(|s| s.to_string()).collect();
    out.push(("two defects", load_case(Some(two.to_str().unwrap()), None, &sets).unwrap()));
    out
}
