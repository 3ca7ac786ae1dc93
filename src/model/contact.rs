//! Ball/raceway contact (docs/model.md §3–4, §12, Eqs. 3–10): Hertz normal force with
//! damping along the groove-centre line, and traction integrated over strips
//! along the major axis of the contact ellipse.

use super::params::{Params, RaceParams};
use super::real::{Real, Vec3};

/// A ball's motion in its own azimuth frame (components x, θ, r).
#[derive(Clone, Copy, Debug)]
pub struct BallMotion<T> {
    pub x: T,
    /// r − d_m/2.
    pub dr: T,
    /// Inertial velocity of the centre: (ẋ, r θ̇, ṙ).
    pub velocity: Vec3<T>,
    /// Inertial angular velocity.
    pub omega: Vec3<T>,
    /// This ball's radius minus the nominal D/2 (its size within the tolerance class).
    pub radius_offset: T,
}

/// A raceway's rigid motion seen from one ball's azimuth frame.
#[derive(Clone, Copy, Debug)]
pub struct RaceMotion<T> {
    /// Displacement of the race centre.
    pub displacement: Vec3<T>,
    pub velocity: Vec3<T>,
    /// Spin about the bearing axis, positive in the direction of increasing θ.
    pub spin: T,
    /// Velocity of the race surface beyond `velocity` and the spin (a tilted
    /// ring's wobble); traction sees it, the normal approach does not.
    pub surface_velocity: Vec3<T>,
    /// Material standing proud of the nominal surfaces of the race and the
    /// ball at this contact (waviness, roughness): it adds to the deflection.
    pub profile: T,
}

impl<T: Real> RaceMotion<T> {
    /// A race that is displaced by `displacement` and neither moves nor spins.
    pub fn at_rest(displacement: Vec3<T>) -> Self {
        Self { displacement, velocity: Vec3::zeros(), spin: T::zero(), surface_velocity: Vec3::zeros(), profile: T::zero() }
    }
}

/// Where the ball touches the groove, before any force.
#[derive(Clone, Copy, Debug)]
pub struct ContactGeometry<T> {
    /// From the groove centre to the ball centre (r_bc, Eq. 3).
    pub r_bc: Vec3<T>,
    pub distance: T,
    /// δ = |r_bc| − (f − ½)D; positive means contact.
    pub deflection: T,
    /// Unit normal ê = r_bc/|r_bc| (the force on the ball acts along −ê).
    pub normal: Vec3<T>,
    /// In-plane unit vector ⟂ ê across the groove (the ellipse's major axis).
    pub across: Vec3<T>,
    /// tan α = r_bc,axial / r_bc,radial (Eq. 5); the arctangent is taken
    /// only where an angle is reported, off the hot path.
    pub angle_tan: T,
    /// Ball centre relative to the race centre.
    pub centre_offset: Vec3<T>,
}

/// Geometry of Eqs. 3–6, exact for the torus groove, in deviation form.
#[inline(always)]
pub fn geometry<T: Real>(p: &Params<T>, race: &RaceParams<T>, ball: &BallMotion<T>, rm: &RaceMotion<T>) -> ContactGeometry<T> {
    let u = rm.displacement;
    // Ball centre relative to the race axis: radial A, tangential −u_θ.
    let a = p.pitch_radius + ball.dr - u.z;
    let ut = u.y;
    let rho = (a * a + ut * ut).sqrt();
    // ρ − R_g without forming either: (A − R_g) + (ρ − A).
    let radial = (ball.dr - u.z - race.groove_offset_r) + ut * ut / (rho + a);
    let axial = ball.x - u.x - race.groove_offset_x;
    let n_rho = Vec3::new(T::zero(), -ut / rho, a / rho);
    let r_bc = Vec3::new(axial, T::zero(), T::zero()) + n_rho * radial;
    let distance = (axial * axial + radial * radial).sqrt();
    let ex = axial / distance;
    let er = radial / distance;
    let normal = r_bc / distance;
    let across = Vec3::new(-er, T::zero(), T::zero()) + n_rho * ex;
    ContactGeometry {
        r_bc,
        distance,
        deflection: distance - (race.free_distance - ball.radius_offset) + rm.profile,
        normal,
        across,
        angle_tan: axial / radial,
        centre_offset: Vec3::new(ball.x - u.x, -ut, a),
    }
}

/// Forces of one contact on the ball, in its azimuth frame.
#[derive(Clone, Copy, Debug)]
pub struct ContactForce<T> {
    pub force: Vec3<T>,
    pub moment: Vec3<T>,
    /// Total normal load Q (elastic + damping, clipped at zero).
    pub load: T,
    /// tan of the contact angle.
    pub angle_tan: T,
    pub deflection: T,
}

impl<T: Real> ContactForce<T> {
    pub fn none(angle_tan: T, deflection: T) -> Self {
        Self { force: Vec3::zeros(), moment: Vec3::zeros(), load: T::zero(), angle_tan, deflection }
    }
}

/// Normal force along −ê given the deflection (possibly reduced by a
/// defect), then traction strip by strip.
#[inline(always)]
pub fn force<T: Real>(
    p: &Params<T>,
    race: &RaceParams<T>,
    ball: &BallMotion<T>,
    rm: &RaceMotion<T>,
    g: &ContactGeometry<T>,
    deflection: T,
    normal: Vec3<T>,
) -> ContactForce<T> {
    if deflection <= T::zero() {
        return ContactForce::none(g.angle_tan, deflection);
    }
    // δ̇ = ê·(v_ball − v_race): the groove-centre circle is axisymmetric, so
    // the race's spin does not change the distance.
    let rate = normal.dot(&(ball.velocity - rm.velocity));
    let sqrt_d = deflection.sqrt();
    // K and the ellipse at this ball's running contact angle and size.
    let (stiffness, axis) = race.hertz.at(normal.z.abs(), ball.radius_offset);
    let load = (stiffness * deflection * sqrt_d + race.damping * rate).max(T::zero());
    let mut f = normal * (-load) + angle_force(race, ball, g, deflection * deflection * sqrt_d);
    let mut m = Vec3::zeros();
    if load > T::zero() {
        let (tf, tm) = traction(p, race, ball, rm, g, load, axis * sqrt_d);
        f += tf;
        m += tm;
    }
    ContactForce { force: f, moment: m, load, angle_tan: g.angle_tan, deflection }
}

/// The part of −∇U, U = (2/5) K(α) δ^2.5, that comes from K's change with
/// the running contact angle: −(2/5) (dK/dcos α) δ^2.5 ∇cos α, where
/// cos α = |r_bc,radial| / |r_bc| has the gradient ±(ê_x / |r_bc|) `across`
/// with respect to the ball centre. A few newtons under kN loads, but
/// without it a contact whose angle moves (a ball bouncing between the
/// races after an impact slides across the grooves) makes or destroys
/// energy. `d25`: Σ δ^2.5 of the contact's points, each times its K/K_race.
#[inline(always)]
pub fn angle_force<T: Real>(race: &RaceParams<T>, ball: &BallMotion<T>, g: &ContactGeometry<T>, d25: T) -> Vec3<T> {
    let slope = race.hertz.stiffness_slope(g.normal.z.abs(), ball.radius_offset);
    let gradient = g.normal.x / g.distance * if g.normal.z < T::zero() { -T::one() } else { T::one() };
    g.across * (-T::c(0.4) * slope * d25 * gradient)
}

/// Where a contact lies, for its traction: the strips across the contact
/// ellipse lie on an arc of radius `radius` about `origin` (relative to the
/// ball centre), through the contact point `origin + radius · normal`.
#[derive(Clone, Copy, Debug)]
pub struct ContactFrame<T> {
    pub origin: Vec3<T>,
    pub radius: T,
    /// Unit normal from the ball centre towards the contact (the force on
    /// the ball acts along −normal).
    pub normal: Vec3<T>,
    /// Unit vector ⟂ normal across the contact (the ellipse's major axis).
    pub across: Vec3<T>,
}

impl<T: Real> ContactFrame<T> {
    /// The raceway contact: strips along the groove about its centre.
    #[inline(always)]
    pub fn groove(race: &RaceParams<T>, g: &ContactGeometry<T>) -> Self {
        Self { origin: -g.r_bc, radius: race.groove_radius, normal: g.normal, across: g.across }
    }

    /// A contact at `point` (relative to the ball centre) with unit `normal`,
    /// whose strips follow an arc of radius `radius` across it along
    /// `across` (made ⟂ normal here).
    #[inline(always)]
    pub fn at(point: Vec3<T>, normal: Vec3<T>, across: Vec3<T>, radius: T) -> Self {
        Self { origin: point - normal * radius, radius, normal, across: across - normal * normal.dot(&across) }
    }
}

/// Traction over strips whose centres follow the groove across the contact
/// (docs/model.md §4): slip u = v_race(p) − v_ball(p) in the tangent plane at each
/// strip, force μ(|u|) dQ û on the ball, moment (p − c) × force.
#[inline(always)]
pub fn traction<T: Real>(
    p: &Params<T>,
    race: &RaceParams<T>,
    ball: &BallMotion<T>,
    rm: &RaceMotion<T>,
    g: &ContactGeometry<T>,
    load: T,
    semi_major: T,
) -> (Vec3<T>, Vec3<T>) {
    traction_at(p, ball, rm, g.centre_offset, &ContactFrame::groove(race, g), load, semi_major)
}

/// Traction of any contact (raceway, pit edge, pit bottom) at its own point
/// and normal: the strips of `frame`, the race's velocity at each strip point
/// (`centre` is the ball centre relative to the race centre).
#[inline(always)]
pub fn traction_at<T: Real>(p: &Params<T>, ball: &BallMotion<T>, rm: &RaceMotion<T>, centre: Vec3<T>, frame: &ContactFrame<T>, load: T, semi_major: T) -> (Vec3<T>, Vec3<T>) {
    let fd = frame.radius;
    // Relative velocity at a point d from the ball centre: u0 + w × d.
    let c = centre;
    // (−Ω e_x) × (a e_x + t e_θ + r e_r) = Ω (r e_θ − t e_r)
    let race_at_ball = rm.velocity + rm.surface_velocity + Vec3::new(T::zero(), rm.spin * c.z, -rm.spin * c.y);
    let u0 = race_at_ball - ball.velocity;
    let w = Vec3::new(-rm.spin, T::zero(), T::zero()) - ball.omega;
    let groove = frame.origin;
    // Strip angles ψ_k = a σ_k / (fD), stepped by rotation.
    let n = p.strip_position.len();
    let dpsi = if n > 1 { semi_major * (p.strip_position[1] - p.strip_position[0]) / fd } else { T::zero() };
    let (s0, c0) = (semi_major * p.strip_position[0] / fd).sin_cos();
    let (sd, cd) = dpsi.sin_cos();
    let (mut sk, mut ck) = (s0, c0);
    let mut force = Vec3::zeros();
    let mut moment = Vec3::zeros();
    for k in 0..n {
        let m = frame.normal * ck + frame.across * sk;
        let d = groove + m * fd;
        let u = u0 + w.cross(&d);
        let ut = u - m * u.dot(&m);
        let fk = ut * (p.traction.mu_over_u_sq(ut.norm_squared()) * load * p.strip_weight[k]);
        force += fk;
        moment += d.cross(&fk);
        let sn = sk * cd + ck * sd;
        ck = ck * cd - sk * sd;
        sk = sn;
    }
    (force, moment)
}

/// Loads of the points of a pitted contact.
#[derive(Clone, Copy, Debug, Default)]
pub struct PitLoads<T> {
    pub low_edge: T,
    pub high_edge: T,
    pub bottom: T,
}

/// The power of one race contact's forces on the ball (W), split by kind,
/// and the elastic energy stored in it (J): what a crossing's energy
/// account integrates. Elastic parts are K δ^1.5 of each point, damping the
/// rest of its (clipped) normal load.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactPower<T> {
    /// Elastic normal forces of the pit's entry and exit edges and bottom.
    pub entry_edge: T,
    pub exit_edge: T,
    pub bottom: T,
    /// Elastic normal force of the unpitted raceway.
    pub raceway: T,
    pub damping: T,
    pub traction: T,
    /// Σ (2/5) K δ^2.5 over the contact's points.
    pub potential: T,
}

impl<T: Real> Default for ContactPower<T> {
    fn default() -> Self {
        let z = T::zero();
        Self { entry_edge: z, exit_edge: z, bottom: z, raceway: z, damping: z, traction: z, potential: z }
    }
}

/// Power split of a raceway contact computed by `force` (K at the running
/// contact angle, as there; the rest of its load is damping).
#[inline(always)]
pub fn raceway_power<T: Real>(race: &RaceParams<T>, ball: &BallMotion<T>, g: &ContactGeometry<T>, f: &ContactForce<T>) -> ContactPower<T> {
    if f.deflection <= T::zero() {
        return ContactPower::default();
    }
    let (stiffness, _) = race.hertz.at(g.normal.z.abs(), ball.radius_offset);
    let elastic = stiffness * f.deflection * f.deflection.sqrt();
    let vn = g.normal.dot(&ball.velocity);
    let angle = angle_force(race, ball, g, f.deflection * f.deflection * f.deflection.sqrt());
    // The normal part of the force is −ê Q, the angle part elastic; the rest is traction.
    let tf = f.force + g.normal * f.load - angle;
    ContactPower {
        raceway: -elastic * vn + angle.dot(&ball.velocity),
        damping: -(f.load - elastic) * vn,
        traction: tf.dot(&ball.velocity) + f.moment.dot(&ball.omega),
        potential: T::c(0.4) * elastic * f.deflection,
        ..Default::default()
    }
}

/// The pit bottom's contact constants relative to the raceway's.
#[derive(Clone, Copy, Debug)]
pub struct BottomContact<T> {
    /// K_b / K and a_b / a at equal load (`defect::bottom_hertz`).
    pub stiffness_ratio: T,
    pub axis_ratio: T,
    /// Radius of the bottom's groove, across the contact.
    pub strip_radius: T,
}

/// A contact whose nominal point lies over a pit (docs/model.md §6): each point
/// of `pit` is a contact of its own, at its own point and normal — load
/// K δ_p^1.5 (the bottom with its own K), damping on its own normal
/// approach velocity, traction over its own ellipse from its own slip;
/// K and the ellipse at the running contact angle (`RaceParams::hertz`).
/// A point's elastic force is K δ_p^1.5 (dir_n ê + dir_t `tangent`), its
/// normal that direction: `dir` need not be a unit vector (a rounded
/// edge's force is the exact gradient of its potential). `material_edges`: the edges
/// belong to the race (a race spall), so their approach sees the race
/// material's motion, spin included; a ball spall's points touch the
/// smooth raceway, whose spin does not change any distance. `exit_high`:
/// the contact leaves the pit over its high-angle edge.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn pitted_force<T: Real>(
    p: &Params<T>,
    race: &RaceParams<T>,
    ball: &BallMotion<T>,
    rm: &RaceMotion<T>,
    g: &ContactGeometry<T>,
    pit: &super::defect::PitContacts<T>,
    tangent: Vec3<T>,
    bottom: &BottomContact<T>,
    material_edges: bool,
    exit_high: bool,
) -> (ContactForce<T>, PitLoads<T>, ContactPower<T>) {
    let mut f = Vec3::zeros();
    let mut m = Vec3::zeros();
    let mut total = T::zero();
    let mut loads = [T::zero(); 3];
    let mut power = ContactPower::default();
    let c = g.centre_offset;
    // K and the ellipse at the running contact angle and ball size, as the
    // raceway contact has them: the paper's "K as in normal conditions".
    let (k_run, axis_run) = race.hertz.at(g.normal.z.abs(), ball.radius_offset);
    let spin_at = |r: Vec3<T>| Vec3::new(T::zero(), rm.spin * r.z, -rm.spin * r.y);
    for (i, point) in [pit.low_edge, pit.high_edge, pit.bottom].into_iter().enumerate() {
        let Some(pt) = point else { continue };
        let is_bottom = i == 2;
        let dir = g.normal * pt.dir_n + tangent * pt.dir_t;
        let scale = dir.norm();
        let normal = -dir / scale;
        // A race spall's points push through the ball centre; a ball spall's
        // rounded lip at its own point on the race.
        let arm = if material_edges { normal * (pt.arm_n * pt.arm_n + pt.arm_t * pt.arm_t).sqrt() } else { g.normal * pt.arm_n + tangent * pt.arm_t };
        let ratio = if is_bottom { bottom.stiffness_ratio } else { T::one() };
        let stiffness = k_run * ratio;
        let ov = pt.overlap;
        let hertz = stiffness * ov * ov.sqrt();
        let elastic = hertz * scale;
        let angle = angle_force(race, ball, g, ratio * ov * ov * ov.sqrt());
        let v_ball = ball.velocity + ball.omega.cross(&arm);
        let v_race = if material_edges && !is_bottom { rm.velocity + rm.surface_velocity + spin_at(c + arm) } else { rm.velocity };
        let rate = normal.dot(&(v_ball - v_race));
        let q = (elastic + race.damping * rate).max(T::zero());
        let fn_ = normal * (-q);
        f += fn_ + angle;
        m += arm.cross(&fn_);
        total += q;
        loads[i] = q;
        let vn = normal.dot(&v_ball);
        let work = -elastic * vn + angle.dot(&ball.velocity);
        match i {
            2 => power.bottom += work,
            _ if (i == 1) == exit_high => power.exit_edge += work,
            _ => power.entry_edge += work,
        }
        power.damping += -(q - elastic) * vn;
        power.potential += T::c(0.4) * hertz * ov;
        if q > T::zero() {
            // Ellipse of this point's load: a = c_a Q^⅓ = axis coefficient · (Q/K)^⅓.
            let (axis, radius) = if is_bottom { (bottom.axis_ratio, bottom.strip_radius) } else { (T::one(), race.groove_radius) };
            let semi_major = axis * axis_run * (q / k_run).powf(T::c(1.0 / 3.0));
            let frame = ContactFrame::at(arm, normal, g.across, radius);
            let (tf, tm) = traction_at(p, ball, rm, c, &frame, q, semi_major);
            f += tf;
            m += tm;
            power.traction += tf.dot(&ball.velocity) + tm.dot(&ball.omega);
        }
    }
    (
        ContactForce { force: f, moment: m, load: total, angle_tan: g.angle_tan, deflection: g.deflection },
        PitLoads { low_edge: loads[0], high_edge: loads[1], bottom: loads[2] },
        power,
    )
}
