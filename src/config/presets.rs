//! Built-in bearings (docs/model.md §8). Every preset is a complete case: the
//! geometry of the named bearing, and for all else the defaults of the
//! paper's Fig. 12 case, so that a preset alone can be simulated.

use super::schema::*;
use super::CaseError;

const INCH: f64 = 0.0254;

/// (name, one-line description), in the order `--help` lists them.
pub const PRESETS: &[(&str, &str)] = &[
    ("niu2015", "Niu et al. (2015) Table 1: 14 balls, D 12.7 mm, d_m 70 mm, α0 30°"),
    ("mfs-rotor-3/4in", "SpectraQuest MFS rotor kit, 3/4 in shaft: 8 balls, D 7.938 mm, d_m 33.477 mm, α0 9.08°"),
    ("h7018c", "H7018C angular-contact spindle bearing: 27 balls, D 11.113 mm, d_m 115 mm, α0 15°"),
    ("skf6205", "SKF 6205 (Case Western drive end): 9 balls, D 0.3126 in, d_m 1.537 in, α0 0°"),
    ("nice", "NICE bearing of the MFPT data set: 8 balls, D 0.235 in, d_m 1.245 in, α0 0°"),
];

fn fig12_case() -> Case {
    Case {
        bearing: BearingConfig {
            preset: "niu2015".into(),
            balls: 14,
            ball_diameter_m: 12.7e-3,
            pitch_diameter_m: 70.0e-3,
            contact_angle_deg: 30.0,
            inner_groove_curvature: 0.52,
            outer_groove_curvature: 0.52,
            radial_clearance_m: 0.0,
            youngs_modulus_pa: 2.0e11,
            poisson_ratio: 0.25,
            density_kg_m3: 7750.0,
            ball_race_damping_ns_m: 20.0,
            ball_diameter_deviations_m: None,
        },
        cage: CageConfig {
            pocket_clearance_m: 0.1e-3,
            guide_clearance_m: 0.25e-3,
            guidance: Guidance::Outer,
            density_kg_m3: 8500.0,
            youngs_modulus_pa: 1.0e11,
            poisson_ratio: 0.35,
            inner_radius_m: None,
            outer_radius_m: None,
            width_m: None,
            mass_kg: None,
            polar_inertia_kg_m2: None,
            pocket_friction: 0.1,
            land_friction: 0.1,
            land_width_m: None,
            pocket_damping_ns_m: 20.0,
            land_damping_ns_m: 200.0,
            friction_regularization_m_s: 0.05,
        },
        housing: HousingConfig { mass_kg: 1.0, stiffness_n_m: 15.0e6, damping_ns_m: 1800.0, mode: Vec::new() },
        inner_race: InnerRaceConfig {
            mass_kg: 1.0,
            tilt: Tilt::Free,
            misalignment_y_mrad: 0.0,
            misalignment_z_mrad: 0.0,
            transverse_inertia_kg_m2: None,
            polar_inertia_kg_m2: None,
        },
        operating: OperatingConfig {
            shaft_rpm: 15_000.0,
            axial_load_n: 2000.0,
            radial_load_n: 0.0,
            radial_load_azimuth_deg: 180.0,
            moment_y_n_m: 0.0,
            moment_z_n_m: 0.0,
            allow_overload: false,
        },
        traction: TractionConfig {
            model: TractionModel::Simple,
            mu_inf: 0.08,
            u_m_m_s: 1.0,
            mu_0: 0.0,
            mu_max: 0.1,
            strips: 11,
        },
        defect: Vec::new(),
        simulation: SimulationConfig {
            duration_s: 0.1,
            settle_s: 0.1,
            step_s: StepSize::Auto,
            step_reason: None,
            output_rate_hz: 50_000.0,
            integrator: Integrator::Rk4,
            backend: None,
            max_step_s: None,
            rtol: 1e-8,
            atol: 1e-12,
            gyroscopic_start: true,
            settle_revolutions: None,
            sample_rate_hz: None,
        },
        waviness: Default::default(),
        roughness: Default::default(),
        shaft: Default::default(),
    }
}

/// Bearing steel for the geometry-only presets *(assumed: AISI 52100)*.
fn steel(b: &mut BearingConfig) {
    b.youngs_modulus_pa = 2.08e11;
    b.poisson_ratio = 0.3;
    b.density_kg_m3 = 7850.0;
}

/// A housing suited to a geometry-only preset *(assumed)*, instead of the
/// paper's rig (Table 1, niu2015 only), which would let an 11 kN spindle
/// load move it 0.7 mm:
/// - stiffness C0r / (0.01 D): of the order of the bearing's own radial
///   stiffness at its ISO 76 static rating (at 4200 MPa the most loaded
///   ball's two contacts approach by about 0.7–0.9 % of D), so that a
///   housing deflects under a load about as much as its bearing does;
/// - mass Table 1's 1 kg scaled by geometric similarity, (d_m / 70 mm)³;
/// - Table 1's damping ratio, c / (2 √(k m)) = 0.232.
fn housing_for(b: &BearingConfig) -> HousingConfig {
    let c0 = crate::bearing::rating::c0r(
        b.balls as usize,
        b.ball_diameter_m,
        b.pitch_diameter_m,
        b.contact_angle_deg.to_radians(),
        b.inner_groove_curvature,
        b.outer_groove_curvature,
    )
    .expect("preset geometries lie within ISO 76's table");
    let stiffness = c0 / (0.01 * b.ball_diameter_m);
    let mass = 1.0 * (b.pitch_diameter_m / 70.0e-3).powi(3);
    let zeta = 1800.0 / (2.0 * (15.0e6f64 * 1.0).sqrt());
    HousingConfig { mass_kg: mass, stiffness_n_m: stiffness, damping_ns_m: 2.0 * zeta * (stiffness * mass).sqrt(), mode: Vec::new() }
}

/// A preset's typical highest shaft speed (r/min), the top of the speeds
/// its start is tested at: niu2015 the paper's 15,000 r/min (n·d_m =
/// 1.05·10⁶ mm/min); the others at a speed factor n·d_m = 10⁶ mm·r/min, the
/// customary limit of oil-lubricated ball bearings with machined cages
/// (beyond it bearings are designed for high speed).
pub fn typical_max_shaft_rpm(name: &str) -> Result<f64, CaseError> {
    let c = preset_case(name)?;
    Ok(if name == "niu2015" { 15_000.0 } else { (1.0e6 / (c.bearing.pitch_diameter_m * 1e3) / 100.0).floor() * 100.0 })
}

/// The complete case of a preset.
pub fn preset_case(name: &str) -> Result<Case, CaseError> {
    let mut c = fig12_case();
    let b = &mut c.bearing;
    b.preset = name.to_string();
    match name {
        "niu2015" => {}
        "mfs-rotor-3/4in" => {
            steel(b);
            b.balls = 8;
            b.ball_diameter_m = 7.938e-3;
            b.pitch_diameter_m = 33.477e-3;
            b.contact_angle_deg = 9.08;
            c.traction.mu_inf = 0.02; // grease
        }
        "h7018c" => {
            steel(b);
            b.balls = 27;
            b.ball_diameter_m = 11.113e-3;
            b.pitch_diameter_m = 115.0e-3;
            b.inner_groove_curvature = 0.56;
            b.outer_groove_curvature = 0.54;
            b.contact_angle_deg = 15.0;
            c.cage.guide_clearance_m = 0.1e-3;
        }
        "skf6205" => {
            steel(b);
            b.balls = 9;
            b.ball_diameter_m = 0.3126 * INCH;
            b.pitch_diameter_m = 1.537 * INCH;
            b.contact_angle_deg = 0.0;
        }
        "nice" => {
            steel(b);
            b.balls = 8;
            b.ball_diameter_m = 0.235 * INCH;
            b.pitch_diameter_m = 1.245 * INCH;
            b.contact_angle_deg = 0.0;
        }
        _ => {
            return Err(CaseError::UnknownPreset {
                name: name.into(),
                known: PRESETS.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", "),
            })
        }
    }
    if name != "niu2015" {
        c.housing = housing_for(&c.bearing);
    }
    Ok(c)
}
