//! Every constant the equations of motion need, derived once per case from
//! the TOML (SI units), in the scalar of the integrator.

use super::hertz_fit::HertzFit;
use super::surface::{Roughness, Waves};
use super::traction::Traction;
use crate::bearing::hertz::{effective_modulus, Curvature, HertzContact};
use crate::bearing::Geometry;
use crate::config::{BallModel, Case, CaseError, DefectRace, Guidance, Tilt};

/// One raceway's contact constants, in deviation form: positions of the
/// groove-centre circle relative to the pitch circle, never absolute radii.
#[derive(Clone, Copy, Debug)]
pub struct RaceParams<T> {
    /// Radius of the groove-centre circle minus the pitch radius d_m/2.
    pub groove_offset_r: T,
    /// Axial offset of the groove-centre circle from the balls' nominal plane.
    pub groove_offset_x: T,
    /// f·D.
    pub groove_radius: T,
    /// (f − ½)·D: distance ball centre–groove centre at first touch.
    pub free_distance: T,
    /// K in Q = K δ^1.5, at the free contact angle for a nominal ball.
    pub stiffness: T,
    /// a = axis_coefficient · √δ (major semi-axis of the ellipse), likewise.
    pub axis_coefficient: T,
    pub damping: T,
    /// Both at the running contact angle and ball size: what contacts use.
    pub hertz: HertzFit<T>,
}

#[derive(Clone, Copy, Debug)]
pub struct CageParams<T> {
    pub mass: T,
    pub polar_inertia: T,
    pub pocket_clearance: T,
    pub pocket_stiffness: T,
    pub pocket_damping: T,
    pub pocket_friction: T,
    pub guide_clearance: T,
    /// Q = land_coefficient · δ^(10/9) (Palmgren's line contact in SI).
    pub land_coefficient: T,
    pub land_damping: T,
    pub land_friction: T,
    /// Radius at which the cage touches its land.
    pub land_contact_radius: T,
    pub guidance: Guidance,
    pub friction_speed: T,
}

/// Forces of the shaft on the inner race, rotating with it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShaftForces<T> {
    /// m e Ω² (N) and the heavy spot's azimuth at t = 0.
    pub imbalance: T,
    pub imbalance_phase: T,
    pub misalignment_1x: T,
    pub misalignment_2x: T,
    pub misalignment_phase: T,
}

/// A flexible housing mode: q̈ = gain·F − damping·q̇ − omega_sq·q.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModeParams<T> {
    pub omega_sq: T,
    /// 2 ζ ω.
    pub damping: T,
    /// φ / m.
    pub gain: T,
    /// Mode shape at the bearing seat (φ) and the sensor (ψ).
    pub participation: T,
    pub sensor: T,
}

/// Where a defect sits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DefectSite {
    /// Fixed in the housing at azimuth `angle`.
    Outer,
    /// Turning with the inner race: azimuth `angle` + Ω_i t.
    Inner,
    /// On ball `ball` (0-based), whose orientation is state slot `slot`.
    Ball { ball: usize, slot: usize },
}

/// One spall (docs/model.md §6, §14).
#[derive(Clone, Copy, Debug)]
pub struct DefectParams<T> {
    pub site: DefectSite,
    /// w_d / 2, along the rolling direction (m).
    pub half_width: T,
    pub depth: T,
    /// Radius of the pit's rounded edges (`defect.edge_radius_m`, at most the depth; 0: knife edges).
    pub edge_radius: T,
    /// θ_d (outer), θ_d0 (inner); for a ball spall its angle from the outer
    /// contact along the rolling circle at t = 0 (rad).
    pub angle: T,
    /// The ball as a point (older models), for comparison.
    pub point_mass: bool,
    /// Ball spall: its direction in the ball's body frame (= inertial at t = 0);
    /// first on the great circle through the nominal outer contact, then put
    /// on the ball's actual rolling track by `quasistatic::Solution::place_ball_spalls`.
    pub body_direction: [T; 3],
}

#[derive(Clone, Debug)]
pub struct Params<T> {
    pub balls: usize,
    pub pitch_radius: T,
    pub ball_radius: T,
    pub ball_mass: T,
    pub ball_inertia: T,
    pub inner: RaceParams<T>,
    pub outer: RaceParams<T>,
    /// Strip centres along the major axis (fractions of a) and load shares.
    pub strip_position: Vec<T>,
    pub strip_weight: Vec<T>,
    pub traction: Traction<T>,
    pub cage: CageParams<T>,
    pub inner_race_mass: T,
    /// Inner race: moment of inertia about a radial axis and about its own axis.
    pub inner_race_transverse_inertia: T,
    pub inner_race_polar_inertia: T,
    /// Free tilt (about y and z), or held at `misalignment`.
    pub tilt_free: bool,
    /// Prescribed rotation (β_y, β_z) of a fixed ring, rad.
    pub misalignment: [T; 2],
    /// Applied moment on the inner race about y and z (N m).
    pub moment_y: T,
    pub moment_z: T,
    pub housing_mass: T,
    pub housing_stiffness: T,
    pub housing_damping: T,
    /// Ω_i, rad/s, in the direction of increasing θ.
    pub shaft_speed: T,
    /// Applied loads on the inner race, inertial components.
    pub load_x: T,
    pub load_y: T,
    pub load_z: T,
    /// Angular pitch 2π/z.
    pub pitch_angle: T,
    /// α0, rad.
    pub free_contact_angle: T,
    pub defects: Vec<DefectParams<T>>,
    /// Per ball: radius minus D/2 (from `bearing.ball_diameter_deviations_m`).
    pub ball_radius_offset: Vec<T>,
    /// Per ball: the orientation slot if a spall on it needs its attitude.
    pub ball_slot: Vec<Option<usize>>,
    pub oriented: usize,
    /// Waviness of the inner race, outer race and balls (`surface::{INNER, OUTER, BALL}`).
    pub waves: [Waves<T>; 3],
    pub roughness: Roughness<T>,
    pub shaft: ShaftForces<T>,
    pub modes: Vec<ModeParams<T>>,
}

/// Hertz constants of both raceways at the free contact angle.
pub fn race_hertz(g: &Geometry) -> (HertzContact, HertzContact) {
    let e = effective_modulus(g.youngs_modulus, g.poisson_ratio, g.youngs_modulus, g.poisson_ratio);
    let gamma = g.gamma(g.contact_angle);
    let ci = Curvature::ball_race(g.ball_diameter, gamma, g.inner_groove_curvature, true);
    let co = Curvature::ball_race(g.ball_diameter, gamma, g.outer_groove_curvature, false);
    (HertzContact::hamrock_brewe(ci, e), HertzContact::hamrock_brewe(co, e))
}

impl Params<f64> {
    pub fn from_case(case: &Case) -> Result<Self, CaseError> {
        case.validate()?;
        let g = Geometry::from_config(&case.bearing)?;
        let d = g.ball_diameter;
        let (ca, sa) = (g.contact_angle.cos(), g.contact_angle.sin());
        let (hi, ho) = race_hertz(&g);
        let damping = case.bearing.ball_race_damping_ns_m;
        let race = |f: f64, h: &HertzContact, inner: bool| {
            let k = h.stiffness();
            let (off_r, off_x) = if inner {
                ((f - 0.5) * d * ca, (f - 0.5) * d * sa)
            } else {
                (-(f - 0.5) * d * ca + 0.5 * g.radial_clearance, -(f - 0.5) * d * sa)
            };
            RaceParams {
                groove_offset_r: off_r,
                groove_offset_x: off_x,
                groove_radius: f * d,
                free_distance: (f - 0.5) * d,
                stiffness: k,
                // a = c_a Q^⅓ = c_a K^⅓ δ^½
                axis_coefficient: h.major_axis_coefficient() * k.cbrt(),
                damping,
                hertz: HertzFit::new(d, g.pitch_diameter, f * d, inner, h.effective_modulus),
            }
        };
        let inner = race(g.inner_groove_curvature, &hi, true);
        let outer = race(g.outer_groove_curvature, &ho, false);

        let n = case.traction.strips as usize;
        let (strip_position, strip_weight) = strips(n);

        let c = &case.cage;
        let (ri, ro, width) = case.cage_ring();
        let pocket_radius = 0.5 * d + c.pocket_clearance_m;
        let hole_half = 0.5 * width;
        // Pocket holes: cylinders of the pocket radius through the ring's
        // radial thickness, clipped to the ring's width.
        let hole_area = if pocket_radius <= hole_half {
            std::f64::consts::PI * pocket_radius * pocket_radius
        } else {
            let h = hole_half;
            2.0 * (h * (pocket_radius * pocket_radius - h * h).sqrt()
                + pocket_radius * pocket_radius * (h / pocket_radius).asin())
        };
        let volume = std::f64::consts::PI * (ro * ro - ri * ri) * width - g.balls as f64 * hole_area * (ro - ri);
        let mass = c.mass_kg.unwrap_or(c.density_kg_m3 * volume.max(1e-3 * std::f64::consts::PI * (ro * ro - ri * ri) * width));
        let polar_inertia = c.polar_inertia_kg_m2.unwrap_or(0.5 * mass * (ri * ri + ro * ro));
        let e_pocket = effective_modulus(g.youngs_modulus, g.poisson_ratio, c.youngs_modulus_pa, c.poisson_ratio);
        let pocket = HertzContact::hamrock_brewe(Curvature::ball_in_cylinder(d, pocket_radius), e_pocket);
        let land_width_mm = c.land_width_m.unwrap_or(0.3 * d) * 1e3;
        // Palmgren: δ[mm] = 3.84e-5 Q^0.9 / l^0.8  ⇒  Q = (δ[mm] l^0.8 / 3.84e-5)^(1/0.9)
        let land_coefficient = (1e3 * land_width_mm.powf(0.8) / 3.84e-5).powf(1.0 / 0.9);
        let cage = CageParams {
            mass,
            polar_inertia,
            pocket_clearance: c.pocket_clearance_m,
            pocket_stiffness: pocket.stiffness(),
            pocket_damping: c.pocket_damping_ns_m,
            pocket_friction: c.pocket_friction,
            guide_clearance: c.guide_clearance_m,
            land_coefficient,
            land_damping: c.land_damping_ns_m,
            land_friction: c.land_friction,
            land_contact_radius: match c.guidance {
                Guidance::Outer => ro,
                Guidance::Inner => ri,
            },
            guidance: c.guidance,
            friction_speed: c.friction_regularization_m_s,
        };
        let o = &case.operating;
        let az = o.radial_load_azimuth_deg.to_radians();
        // Inner race as a thin ring of its mass at radius (d_m − D)/2, width D *(assumed)*.
        let ir = &case.inner_race;
        let ring = 0.5 * (g.pitch_diameter - d);
        let ir_polar = ir.polar_inertia_kg_m2.unwrap_or(ir.mass_kg * ring * ring);
        let ir_transverse = ir.transverse_inertia_kg_m2.unwrap_or(ir.mass_kg * (0.5 * ring * ring + d * d / 12.0));
        let mut ball_slot = vec![None; g.balls];
        let mut oriented = 0;
        let mut defects = Vec::new();
        for df in case.active_defects() {
            let site = match df.race {
                DefectRace::Outer => DefectSite::Outer,
                DefectRace::Inner => DefectSite::Inner,
                DefectRace::Ball => {
                    let ball = df.ball as usize - 1;
                    let slot = *ball_slot[ball].get_or_insert_with(|| {
                        oriented += 1;
                        oriented - 1
                    });
                    DefectSite::Ball { ball, slot }
                }
                DefectRace::None => unreachable!("filtered by active_defects"),
            };
            let a = df.angle_deg.to_radians();
            let body_direction = if let DefectSite::Ball { ball, .. } = site {
                // On the rolling circle through the nominal outer contact
                // ê_o = (sin α0, 0, cos α0) and e_θ, in the ball's azimuth frame at t = 0.
                let (sa, ca) = a.sin_cos();
                let local = [ca * g.contact_angle.sin(), sa, ca * g.contact_angle.cos()];
                let (st, ct) = (ball as f64 * g.ball_pitch_angle()).sin_cos();
                [local[0], local[1] * ct + local[2] * st, -local[1] * st + local[2] * ct]
            } else {
                [0.0; 3]
            };
            defects.push(DefectParams {
                site,
                half_width: 0.5 * df.width_m,
                depth: df.depth_m,
                // A lip cannot be rounder than the wall it rounds is high.
                edge_radius: df.edge_radius_m.min(df.depth_m),
                angle: a,
                point_mass: df.ball_model == BallModel::Point,
                body_direction,
            });
        }
        Ok(Params {
            balls: g.balls,
            pitch_radius: 0.5 * g.pitch_diameter,
            ball_radius: 0.5 * d,
            ball_mass: g.ball_mass(),
            ball_inertia: g.ball_inertia(),
            inner,
            outer,
            strip_position,
            strip_weight,
            traction: Traction::from_config(&case.traction),
            cage,
            inner_race_mass: case.inner_race.mass_kg,
            inner_race_transverse_inertia: ir_transverse,
            inner_race_polar_inertia: ir_polar,
            tilt_free: case.inner_race.tilt == Tilt::Free,
            misalignment: [1e-3 * case.inner_race.misalignment_y_mrad, 1e-3 * case.inner_race.misalignment_z_mrad],
            moment_y: o.moment_y_n_m,
            moment_z: o.moment_z_n_m,
            housing_mass: case.housing.mass_kg,
            housing_stiffness: case.housing.stiffness_n_m,
            housing_damping: case.housing.damping_ns_m,
            shaft_speed: case.shaft_rad_s(),
            load_x: o.axial_load_n,
            load_y: o.radial_load_n * az.sin(),
            load_z: o.radial_load_n * az.cos(),
            pitch_angle: g.ball_pitch_angle(),
            free_contact_angle: g.contact_angle,
            defects,
            ball_radius_offset: match &case.bearing.ball_diameter_deviations_m {
                Some(v) => v.iter().map(|d| 0.5 * d).collect(),
                None => vec![0.0; g.balls],
            },
            ball_slot,
            oriented,
            waves: [
                Waves::draw(&case.waviness, case.waviness.inner_rms_m, super::surface::INNER),
                Waves::draw(&case.waviness, case.waviness.outer_rms_m, super::surface::OUTER),
                Waves::draw(&case.waviness, case.waviness.ball_rms_m, super::surface::BALL),
            ],
            // Rolling tracks: the races' contact circles at α0, a ball's great circle.
            roughness: Roughness::new(
                &case.roughness,
                [
                    std::f64::consts::PI * (g.pitch_diameter - d * ca),
                    std::f64::consts::PI * (g.pitch_diameter + d * ca),
                    std::f64::consts::PI * d,
                ],
            ),
            shaft: ShaftForces {
                imbalance: case.shaft.imbalance_kg_m * case.shaft_rad_s().powi(2),
                imbalance_phase: case.shaft.imbalance_phase_deg.to_radians(),
                misalignment_1x: case.shaft.misalignment_1x_n,
                misalignment_2x: case.shaft.misalignment_2x_n,
                misalignment_phase: case.shaft.misalignment_phase_deg.to_radians(),
            },
            modes: case
                .housing
                .mode
                .iter()
                .map(|m| {
                    let w = std::f64::consts::TAU * m.frequency_hz;
                    ModeParams { omega_sq: w * w, damping: 2.0 * m.damping_ratio * w, gain: m.participation / m.mass_kg, participation: m.participation, sensor: m.sensor_participation }
                })
                .collect(),
        })
    }
}

impl Params<f64> {
    /// The same constants in another scalar (each rounded by `Real::c`).
    pub fn to<T: super::real::Real>(&self) -> Params<T> {
        let c = T::c;
        let v = |x: &[f64]| x.iter().map(|&x| c(x)).collect::<Vec<T>>();
        let race = |r: &RaceParams<f64>| RaceParams {
            groove_offset_r: c(r.groove_offset_r),
            groove_offset_x: c(r.groove_offset_x),
            groove_radius: c(r.groove_radius),
            free_distance: c(r.free_distance),
            stiffness: c(r.stiffness),
            axis_coefficient: c(r.axis_coefficient),
            damping: c(r.damping),
            hertz: r.hertz.to(),
        };
        let traction = match self.traction {
            Traction::Simple { mu_inf, u_m } => Traction::Simple { mu_inf: c(mu_inf), u_m: c(u_m) },
            Traction::Gupta { a, b, c: cc, d, u_eps } => Traction::Gupta { a: c(a), b: c(b), c: c(cc), d: c(d), u_eps: c(u_eps) },
            Traction::Smooth { mu_inf, u_m } => Traction::Smooth { mu_inf: c(mu_inf), u_m: c(u_m) },
        };
        let g = &self.cage;
        let s = &self.shaft;
        Params {
            balls: self.balls,
            pitch_radius: c(self.pitch_radius),
            ball_radius: c(self.ball_radius),
            ball_mass: c(self.ball_mass),
            ball_inertia: c(self.ball_inertia),
            inner: race(&self.inner),
            outer: race(&self.outer),
            strip_position: v(&self.strip_position),
            strip_weight: v(&self.strip_weight),
            traction,
            cage: CageParams {
                mass: c(g.mass),
                polar_inertia: c(g.polar_inertia),
                pocket_clearance: c(g.pocket_clearance),
                pocket_stiffness: c(g.pocket_stiffness),
                pocket_damping: c(g.pocket_damping),
                pocket_friction: c(g.pocket_friction),
                guide_clearance: c(g.guide_clearance),
                land_coefficient: c(g.land_coefficient),
                land_damping: c(g.land_damping),
                land_friction: c(g.land_friction),
                land_contact_radius: c(g.land_contact_radius),
                guidance: g.guidance,
                friction_speed: c(g.friction_speed),
            },
            inner_race_mass: c(self.inner_race_mass),
            inner_race_transverse_inertia: c(self.inner_race_transverse_inertia),
            inner_race_polar_inertia: c(self.inner_race_polar_inertia),
            tilt_free: self.tilt_free,
            misalignment: self.misalignment.map(c),
            moment_y: c(self.moment_y),
            moment_z: c(self.moment_z),
            housing_mass: c(self.housing_mass),
            housing_stiffness: c(self.housing_stiffness),
            housing_damping: c(self.housing_damping),
            shaft_speed: c(self.shaft_speed),
            load_x: c(self.load_x),
            load_y: c(self.load_y),
            load_z: c(self.load_z),
            pitch_angle: c(self.pitch_angle),
            free_contact_angle: c(self.free_contact_angle),
            defects: self
                .defects
                .iter()
                .map(|d| DefectParams {
                    site: d.site,
                    half_width: c(d.half_width),
                    depth: c(d.depth),
                    edge_radius: c(d.edge_radius),
                    angle: c(d.angle),
                    point_mass: d.point_mass,
                    body_direction: d.body_direction.map(c),
                })
                .collect(),
            ball_radius_offset: v(&self.ball_radius_offset),
            ball_slot: self.ball_slot.clone(),
            oriented: self.oriented,
            waves: std::array::from_fn(|k| Waves { first_order: self.waves[k].first_order, cos: v(&self.waves[k].cos), sin: v(&self.waves[k].sin) }),
            roughness: Roughness { scale: self.roughness.scale.map(c), knots: self.roughness.knots, seed: self.roughness.seed },
            shaft: ShaftForces {
                imbalance: c(s.imbalance),
                imbalance_phase: c(s.imbalance_phase),
                misalignment_1x: c(s.misalignment_1x),
                misalignment_2x: c(s.misalignment_2x),
                misalignment_phase: c(s.misalignment_phase),
            },
            modes: self
                .modes
                .iter()
                .map(|m| ModeParams { omega_sq: c(m.omega_sq), damping: c(m.damping), gain: c(m.gain), participation: c(m.participation), sensor: c(m.sensor) })
                .collect(),
        }
    }
}

impl<T: super::real::Real> Params<T> {
    /// Mass and moment of inertia of ball j, whose diameter deviates from
    /// the nominal within its tolerance class (m ∝ D³, I ∝ D⁵).
    #[inline(always)]
    pub fn ball_mass_and_inertia(&self, j: usize) -> (T, T) {
        let s = T::one() + self.ball_radius_offset[j] / self.ball_radius;
        let s3 = s * s * s;
        (self.ball_mass * s3, self.ball_inertia * s3 * s * s)
    }
}

/// N equal strips across [−a, a]: centres as fractions of a, and each strip's
/// share of the load, ∫(1 − s²) ds over the strip, normalised to sum to one.
pub fn strips(n: usize) -> (Vec<f64>, Vec<f64>) {
    let w = 2.0 / n as f64;
    let prim = |s: f64| s - s * s * s / 3.0;
    let pos: Vec<f64> = (0..n).map(|k| -1.0 + (k as f64 + 0.5) * w).collect();
    let raw: Vec<f64> = (0..n).map(|k| {
        let lo = -1.0 + k as f64 * w;
        prim(lo + w) - prim(lo)
    }).collect();
    let total: f64 = raw.iter().sum();
    (pos, raw.iter().map(|x| x / total).collect())
}
