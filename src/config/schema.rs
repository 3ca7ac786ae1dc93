//! The case schema. Key names are a contract; add keys, rename none.

use serde::{Deserialize, Deserializer, Serialize};

pub use super::sources::{HousingMode, RoughnessConfig, ShaftConfig, WavinessConfig};

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Case {
    pub bearing: BearingConfig,
    pub cage: CageConfig,
    pub housing: HousingConfig,
    pub inner_race: InnerRaceConfig,
    pub operating: OperatingConfig,
    pub traction: TractionConfig,
    /// Zero or more defects: a single `[defect]` table or `[[defect]]` tables.
    #[serde(default, deserialize_with = "one_or_many", skip_serializing_if = "Vec::is_empty")]
    pub defect: Vec<DefectConfig>,
    pub simulation: SimulationConfig,
    /// Distributed sources (off by default).
    #[serde(default)]
    pub waviness: WavinessConfig,
    #[serde(default)]
    pub roughness: RoughnessConfig,
    #[serde(default)]
    pub shaft: ShaftConfig,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BearingConfig {
    pub preset: String,
    pub balls: u32,
    pub ball_diameter_m: f64,
    pub pitch_diameter_m: f64,
    pub contact_angle_deg: f64,
    pub inner_groove_curvature: f64,
    pub outer_groove_curvature: f64,
    pub radial_clearance_m: f64,
    pub youngs_modulus_pa: f64,
    pub poisson_ratio: f64,
    pub density_kg_m3: f64,
    pub ball_race_damping_ns_m: f64,
    /// Per ball (one value per ball): its diameter minus ball_diameter_m, the
    /// scatter within a tolerance class. Absent: all balls nominal.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ball_diameter_deviations_m: Option<Vec<f64>>,
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Guidance {
    Outer,
    Inner,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CageConfig {
    /// δ_bp: how far a ball centre may move from its pocket centre before contact.
    pub pocket_clearance_m: f64,
    /// Radial clearance between the cage and its guiding land.
    pub guide_clearance_m: f64,
    pub guidance: Guidance,
    /// Cage material *(assumed brass)*.
    pub density_kg_m3: f64,
    pub youngs_modulus_pa: f64,
    pub poisson_ratio: f64,
    /// Ring radii and width; absent = d_m/2 ∓ 0.35 D and 1.0 D *(assumed)*.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inner_radius_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outer_radius_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub width_m: Option<f64>,
    /// Explicit mass and polar inertia; absent = from the ring minus pocket holes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_kg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub polar_inertia_kg_m2: Option<f64>,
    /// μ_bc, ball/pocket friction *(assumed 0.1)*.
    pub pocket_friction: f64,
    /// μ_cg, cage/land friction *(assumed 0.1)*.
    pub land_friction: f64,
    /// Land width l for Palmgren's line contact; absent = 0.3 D *(assumed)*.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub land_width_m: Option<f64>,
    /// Damping of the ball/pocket and cage/land contacts *(assumed)*.
    pub pocket_damping_ns_m: f64,
    pub land_damping_ns_m: f64,
    /// Sliding speed over which Coulomb friction at cage contacts ramps up
    /// from zero *(assumed; regularises the sign function)*.
    pub friction_regularization_m_s: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HousingConfig {
    /// The rigid support of the outer race: mass, stiffness and damping in y and in z.
    pub mass_kg: f64,
    pub stiffness_n_m: f64,
    pub damping_ns_m: f64,
    /// Flexible modes beyond it (`[[housing.mode]]` tables).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub mode: Vec<HousingMode>,
}

/// Whether the inner race may tilt about the two radial axes.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum Tilt {
    /// The ring finds its own misalignment under the loads and any applied moment.
    #[default]
    Free,
    /// Held at the prescribed misalignment (zero by default).
    Fixed,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct InnerRaceConfig {
    /// Race plus its share of the shaft *(assumed 1.0 kg)*.
    pub mass_kg: f64,
    #[serde(default)]
    pub tilt: Tilt,
    /// With `tilt = "fixed"`: the ring's rotation about y and about z (mrad).
    #[serde(default)]
    pub misalignment_y_mrad: f64,
    #[serde(default)]
    pub misalignment_z_mrad: f64,
    /// Moments of inertia about a radial axis and about the bearing axis;
    /// absent = a thin ring of the race's mass at radius (d_m − D)/2 and
    /// width D *(assumed)*.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transverse_inertia_kg_m2: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub polar_inertia_kg_m2: Option<f64>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OperatingConfig {
    pub shaft_rpm: f64,
    pub axial_load_n: f64,
    pub radial_load_n: f64,
    /// Azimuth of the radial load on the inner race, measured like θ (from +z
    /// towards +y); 180° is −z, the default.
    pub radial_load_azimuth_deg: f64,
    /// Moment applied to the inner race about y and about z (N m); needs
    /// `inner_race.tilt = "free"`.
    #[serde(default)]
    pub moment_y_n_m: f64,
    #[serde(default)]
    pub moment_z_n_m: f64,
    /// Accept an equilibrium beyond the validity limits (Hertz pressure
    /// above 7 GPa, deflection above 2 % of D, an ellipse over the groove
    /// shoulder), with warnings, instead of refusing it.
    #[serde(default)]
    pub allow_overload: bool,
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum TractionModel {
    Simple,
    Gupta,
    Smooth,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TractionConfig {
    pub model: TractionModel,
    pub mu_inf: f64,
    pub u_m_m_s: f64,
    /// Gupta curve: μ at zero slip and its peak μ(u_m).
    pub mu_0: f64,
    pub mu_max: f64,
    /// Strips along the major axis of each contact ellipse.
    pub strips: u32,
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum DefectRace {
    #[default]
    None,
    Outer,
    Inner,
    Ball,
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum BallModel {
    /// The ball's circle against the pit profile (docs/model.md §6, Eqs. 15–19).
    #[default]
    Finite,
    /// The ball as a point: the pit only adds clearance under its centre.
    Point,
}

/// Default radius of a spall's edges *(assumed)*: the width of the land to
/// which one over-rolling at a static ball load of 200–400 N flattens a
/// knife edge of hardened bearing steel (hardness ≈ 7 GPa, Hertz contact
/// ~2.7 mm long along the edge); docs/wide-spalls.md gives the derivation.
pub const DEFAULT_EDGE_RADIUS_M: f64 = 20e-6;

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct DefectConfig {
    pub race: DefectRace,
    pub width_m: f64,
    pub depth_m: f64,
    /// Centre azimuth θ_d (outer), θ_d0 at t = 0 (inner), or the spall's
    /// position on the ball's circumference at t = 0 (ball).
    pub angle_deg: f64,
    /// For `race = "ball"`: which ball (1-based).
    pub ball: u32,
    pub ball_model: BallModel,
    /// Radius of the rounded pit edges (lips); 0 keeps knife edges. A radius
    /// above the depth rounds the whole wall (it is taken as the depth).
    pub edge_radius_m: f64,
}

impl Default for DefectConfig {
    fn default() -> Self {
        Self {
            race: DefectRace::None,
            width_m: 1.0e-3,
            depth_m: 0.1e-3,
            angle_deg: 0.0,
            ball: 1,
            ball_model: BallModel::Finite,
            edge_radius_m: DEFAULT_EDGE_RADIUS_M,
        }
    }
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Integrator {
    Rk4,
    Rkf45,
}

/// Where a run executes. `auto` takes a hardware GPU, else the CPU f64
/// reference (a CPU Vulkan device such as lavapipe runs the kernels slower
/// than the reference on the same cores); `gpu` takes any wgpu adapter
/// (hardware first, then a CPU Vulkan device) and fails without one; `cpu`
/// is the f64 reference; `cpu-f32` the CPU twin of the shaders.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    Auto,
    Gpu,
    Cpu,
    #[serde(rename = "cpu-f32")]
    #[value(name = "cpu-f32")]
    CpuF32,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SimulationConfig {
    /// Recorded time after the settling time.
    pub duration_s: f64,
    /// Simulated, then discarded, before recording starts.
    pub settle_s: f64,
    /// Fixed RK4 step (the output grid for RKF45, which may sub-step it):
    /// seconds, or `"auto"`: chosen per case before the run from what
    /// limits it (docs/model.md §7).
    pub step_s: StepSize,
    /// Why `step_s` has its value, once an automatic step was chosen for this
    /// case (by `ensemble::common_step`): later stages report it rather than
    /// "as given", without solving the quasi-static start again. Never read
    /// from a case file.
    #[serde(skip)]
    pub step_reason: Option<String>,
    /// Housing-signal rate: 1/(output_rate_hz · step_s) must be an integer.
    pub output_rate_hz: f64,
    pub integrator: Integrator,
    /// Where the case runs when no `--backend` is given (absent: each
    /// command's default — `simulate` the f64 reference, the ensemble
    /// commands auto).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub backend: Option<Backend>,
    /// Longest RKF45 step over the settling time before anything is recorded
    /// (absent: step_s, each step landing on the output grid).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_step_s: Option<f64>,
    /// RKF45 relative and absolute tolerances (absolute in state units).
    pub rtol: f64,
    pub atol: f64,
    /// Include the gyroscopic moment in the quasi-static start.
    pub gyroscopic_start: bool,
    /// Settling time in shaft revolutions; when given it sets settle_s
    /// (settle_s = settle_revolutions / shaft frequency).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settle_revolutions: Option<f64>,
    /// Rate (whole Hz) to resample the recorded housing signals to with the
    /// anti-aliased resampler, when the sensor's rate is not a whole divisor
    /// of 1/step_s (CPU reference runs: `simulate`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample_rate_hz: Option<f64>,
}

/// `simulation.step_s`: a number of seconds, or the word `auto`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepSize {
    Auto,
    Seconds(f64),
}

impl StepSize {
    pub fn seconds(self) -> Option<f64> {
        match self {
            StepSize::Seconds(h) => Some(h),
            StepSize::Auto => None,
        }
    }

    pub fn is_auto(self) -> bool {
        self == StepSize::Auto
    }
}

impl From<f64> for StepSize {
    fn from(h: f64) -> Self {
        StepSize::Seconds(h)
    }
}

impl Serialize for StepSize {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            StepSize::Auto => s.serialize_str("auto"),
            StepSize::Seconds(h) => s.serialize_f64(*h),
        }
    }
}

impl<'de> Deserialize<'de> for StepSize {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            Float(f64),
            Int(i64),
            Word(String),
        }
        match Raw::deserialize(d).map_err(|_| serde::de::Error::custom("simulation.step_s must be a step in seconds or \"auto\""))? {
            Raw::Float(h) => Ok(StepSize::Seconds(h)),
            Raw::Int(h) => Ok(StepSize::Seconds(h as f64)),
            Raw::Word(w) if w == "auto" => Ok(StepSize::Auto),
            Raw::Word(w) => Err(serde::de::Error::custom(format!("simulation.step_s = {w:?}: must be a step in seconds or \"auto\""))),
        }
    }
}

fn one_or_many<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<DefectConfig>, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum OneOrMany {
        One(DefectConfig),
        Many(Vec<DefectConfig>),
    }
    Ok(match OneOrMany::deserialize(d).map_err(|_| {
        serde::de::Error::custom(
            "`defect` must be a [defect] table or [[defect]] tables with keys race, width_m, depth_m, angle_deg, ball, ball_model",
        )
    })? {
        OneOrMany::One(d) => vec![d],
        OneOrMany::Many(v) => v,
    })
}

impl Case {
    /// Cage ring (inner radius, outer radius, width), defaults filled in.
    pub fn cage_ring(&self) -> (f64, f64, f64) {
        let d = self.bearing.ball_diameter_m;
        let rp = 0.5 * self.bearing.pitch_diameter_m;
        (
            self.cage.inner_radius_m.unwrap_or(rp - 0.35 * d),
            self.cage.outer_radius_m.unwrap_or(rp + 0.35 * d),
            self.cage.width_m.unwrap_or(d),
        )
    }

    /// The defects that are present (race ≠ none).
    pub fn active_defects(&self) -> impl Iterator<Item = &DefectConfig> {
        self.defect.iter().filter(|d| d.race != DefectRace::None)
    }

    pub fn to_table(&self) -> toml::Table {
        toml::Table::try_from(self).expect("a case always serialises")
    }

    pub fn to_toml_string(&self) -> String {
        toml::to_string_pretty(self).expect("a case always serialises")
    }

    pub fn shaft_rad_s(&self) -> f64 {
        self.operating.shaft_rpm * std::f64::consts::PI / 30.0
    }

    pub fn shaft_hz(&self) -> f64 {
        self.operating.shaft_rpm / 60.0
    }

    /// The fixed step; an `auto` step must have been chosen first
    /// (`sim::step::resolve`), which every run does.
    pub fn step_seconds(&self) -> Result<f64, super::CaseError> {
        self.simulation.step_s.seconds().ok_or_else(|| super::CaseError::Schema {
            message: "simulation.step_s = \"auto\" is chosen when the case runs; this needs it chosen first".into(),
        })
    }

    /// Steps between output samples at step `h`.
    pub fn decimation_at(&self, h: f64) -> usize {
        (1.0 / (self.simulation.output_rate_hz * h)).round() as usize
    }
}
