//! What `simulate --out DIR` writes: the resolved case, the summary, the
//! quasi-static start, the time series as .npy and a Fig. 12-style plot.

use std::path::Path;

use super::Output;
use crate::config::Case;
use crate::io::npy;
use crate::io::plot::{self, Curve, Panel, PALETTE};

pub fn write(dir: &Path, case: &Case, out: &Output) -> anyhow::Result<Vec<String>> {
    std::fs::create_dir_all(dir)?;
    let mut written = Vec::new();
    let mut put = |name: &str, bytes: Vec<u8>| -> anyhow::Result<()> {
        crate::io::write_atomic(&dir.join(name), &bytes)?;
        written.push(name.to_string());
        Ok(())
    };
    put("case.toml", case.to_toml_string().into_bytes())?;
    put("summary.json", serde_json::to_vec_pretty(&out.summary)?)?;
    put("quasistatic.json", serde_json::to_vec_pretty(&out.quasi_static)?)?;
    let s = &out.series;
    let arrays: [(&str, &[f64]); 10] = [
        ("time_s.npy", &s.time_s),
        ("shaft_revolutions.npy", &s.shaft_revolutions),
        ("housing_acceleration_y.npy", &s.housing_acceleration_y),
        ("housing_acceleration_z.npy", &s.housing_acceleration_z),
        ("cage_speed_rad_s.npy", &s.cage_speed),
        ("ball1_orbit_speed_rad_s.npy", &s.ball_orbit_speed),
        ("ball1_inner_load_n.npy", &s.inner_load),
        ("ball1_outer_load_n.npy", &s.outer_load),
        ("ball1_inner_contact_angle_deg.npy", &s.inner_angle_deg),
        ("ball1_outer_contact_angle_deg.npy", &s.outer_angle_deg),
    ];
    for (name, data) in arrays {
        npy::write_f64(&dir.join(name), data)?;
        written.push(name.to_string());
    }
    let sum = &out.summary;
    let alpha0 = case.bearing.contact_angle_deg;
    plot::stacked(
        &dir.join("speeds.png"),
        &format!(
            "{} at {} r/min, F_a = {} N: skidding {:+.2} %",
            case.bearing.preset, case.operating.shaft_rpm, case.operating.axial_load_n, sum.skidding_percent
        ),
        "shaft revolutions",
        &s.shaft_revolutions,
        &[
            Panel {
                y_label: "speed [rad/s]".into(),
                curves: vec![
                    Curve { label: "ball 1 orbit".into(), y: &s.ball_orbit_speed, color: PALETTE[0] },
                    Curve { label: "cage".into(), y: &s.cage_speed, color: PALETTE[1] },
                ],
                reference: Some((sum.pure_rolling_cage_speed_rad_s, "pure rolling".into())),
            },
            Panel {
                y_label: "contact angle [°]".into(),
                curves: vec![
                    Curve { label: "inner".into(), y: &s.inner_angle_deg, color: PALETTE[2] },
                    Curve { label: "outer".into(), y: &s.outer_angle_deg, color: PALETTE[3] },
                ],
                reference: Some((alpha0, "α0".into())),
            },
        ],
    )
    .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
    written.push("speeds.png".into());
    Ok(written)
}
