//! Equations of motion of the whole bearing (docs/model.md §2): per-ball forces
//! (the work of one shader invocation), reduced in ball order onto the
//! races, cage and housing, then the bodies' accelerations.

use super::cage::{self, CageMotion};
use super::contact::{self, BallMotion, ContactForce, RaceMotion};
use super::defect;
use super::params::{DefectSite, Params};
use super::probe::{BallOutput, BallProbe, BodiesRate, DefectProbe, Probe};
use super::real::{wrap_angle, Real, Vec3};
use super::ring::{self, RingState};
use super::state::{ball, cage as cg, housing as hs, inner as ir, Layout, BALL_STRIDE, BODIES_LEN, BODIES_MAX, CAGE_LEN, INNER_LEN, MODE_LEN};
use super::surface;
use crate::config::MAX_HOUSING_MODES;

/// The bodies every ball interacts with, read once per evaluation.
#[derive(Clone, Copy, Debug)]
pub struct Bodies<T> {
    pub cage: CageMotion<T>,
    /// Inner race translation, tilt and their rates (`state::inner`).
    pub inner: RingState<T>,
    /// The outer race's y, z, ẏ, ż: the housing's rigid support plus its
    /// flexible modes at the bearing seat.
    pub housing: [T; 4],
    /// The rigid support's own y, z, ẏ, ż (the housing's state).
    pub support: [T; 4],
    /// Flexible modes' q_y, q_z, q̇_y, q̇_z (unused ones zero).
    pub modes: [[T; 4]; MAX_HOUSING_MODES],
    pub time: T,
    /// Angle the inner race has turned through: Ω_i t in f64; a compensated
    /// state variable in the f32 ensemble (it turns an inner-race defect).
    pub shaft_angle: T,
}

/// What a contact needs to know about where its ball is.
struct Crossing<T> {
    j: usize,
    theta: T,
    theta_dot: T,
    shaft_angle: T,
    spall: Option<Vec3<T>>,
}

/// Ball-frame (θ, r) components to inertial (y, z).
#[inline(always)]
pub fn to_inertial<T: Real>(v: &Vec3<T>, s: T, c: T) -> (T, T) {
    (v.y * c + v.z * s, -v.y * s + v.z * c)
}

/// Inertial (y, z) to ball-frame (θ, r).
#[inline(always)]
pub fn to_local<T: Real>(y: T, z: T, s: T, c: T) -> (T, T) {
    (y * c - z * s, y * s + z * c)
}

/// Which raceway a contact is with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RaceKind {
    Inner,
    Outer,
}

/// The dynamic model of one bearing.
#[derive(Clone, Debug)]
pub struct Model<T> {
    pub params: Params<T>,
    pub layout: Layout,
}

/// Rotates v by the unit quaternion q = (w, x, y, z).
#[inline(always)]
pub fn rotate<T: Real>(q: &[T], v: [T; 3]) -> [T; 3] {
    let (w, u) = (q[0], Vec3::new(q[1], q[2], q[3]));
    let v = Vec3::new(v[0], v[1], v[2]);
    let t = u.cross(&v) * T::c(2.0);
    let r = v + t * w + u.cross(&t);
    [r.x, r.y, r.z]
}

impl<T: Real> Model<T> {
    pub fn new(params: Params<T>) -> Self {
        let layout = Layout::new(params.balls, params.oriented, params.modes.len());
        Self { params, layout }
    }

    pub fn bodies(&self, t: T, y: &[T]) -> Bodies<T> {
        let l = &self.layout;
        let c = &y[l.cage()..l.cage() + 6];
        let mut inner = [T::zero(); INNER_LEN];
        inner.copy_from_slice(&y[l.inner()..l.inner() + INNER_LEN]);
        let h = &y[l.housing()..l.housing() + 4];
        let support = [h[hs::Y], h[hs::Z], h[hs::VY], h[hs::VZ]];
        let mut modes = [[T::zero(); 4]; MAX_HOUSING_MODES];
        for (k, m) in modes.iter_mut().enumerate().take(l.modes) {
            m.copy_from_slice(&y[l.mode(k)..l.mode(k) + MODE_LEN]);
        }
        Bodies {
            cage: CageMotion { phi: c[cg::PHI], y: c[cg::Y], z: c[cg::Z], phi_dot: c[cg::PHI_DOT], vy: c[cg::VY], vz: c[cg::VZ] },
            inner,
            housing: self.seat(&support, &modes),
            support,
            modes,
            time: t,
            shaft_angle: self.params.shaft_speed * t,
        }
    }

    /// The bearing seat's motion: the rigid support plus φ_k q_k of each mode.
    #[inline(always)]
    pub fn seat(&self, support: &[T; 4], modes: &[[T; 4]; MAX_HOUSING_MODES]) -> [T; 4] {
        let mut s = *support;
        for (m, q) in self.params.modes.iter().zip(modes) {
            for k in 0..4 {
                s[k] += m.participation * q[k];
            }
        }
        s
    }

    /// The surfaces' deviations (waviness, roughness) at the inner and outer
    /// contacts of a ball at azimuth θ (sin θ, cos θ) and roll angle ψ.
    #[inline(always)]
    pub fn profiles(&self, theta: T, sin_t: T, cos_t: T, shaft_angle: T, psi: T) -> (T, T) {
        let p = &self.params;
        let w = &p.waves;
        let (mut inner, mut outer) = (T::zero(), T::zero());
        let theta = wrap_angle(theta);
        // The inner race's own azimuth under the ball.
        let phi_i = wrap_angle(theta - shaft_angle);
        let psi = wrap_angle(psi);
        let first = |n: u32, a: T| (T::c(n as f64) * a).sin_cos_acc();
        if !w[surface::OUTER].cos.is_empty() {
            let (s0, c0) = first(w[surface::OUTER].first_order, theta);
            outer += w[surface::OUTER].at(sin_t, cos_t, s0, c0);
        }
        if !w[surface::INNER].cos.is_empty() {
            let (s1, c1) = phi_i.sin_cos_acc();
            let (s0, c0) = first(w[surface::INNER].first_order, phi_i);
            inner += w[surface::INNER].at(s1, c1, s0, c0);
        }
        if !w[surface::BALL].cos.is_empty() {
            let (s1, c1) = psi.sin_cos_acc();
            let (s0, c0) = first(w[surface::BALL].first_order, psi);
            let (here, there) = w[surface::BALL].at_and_opposite(s1, c1, s0, c0);
            outer += here;
            inner += there;
        }
        let r = &p.roughness;
        if !r.is_off() {
            outer += r.at(surface::OUTER, theta) + r.at(surface::BALL, psi);
            inner += r.at(surface::INNER, phi_i) + r.at(surface::BALL, wrap_angle(psi + T::pi()));
        }
        (inner, outer)
    }

    /// Forces on ball `j` and their reactions: one shader invocation's work.
    /// `q` is the ball's attitude when a spall on it is tracked.
    #[inline(always)]
    pub fn ball(&self, j: usize, s: &[T], q: Option<&[T]>, b: &Bodies<T>) -> BallOutput<T> {
        self.ball_compensated(j, s, T::zero(), q, b)
    }

    /// `ball`, with `lead_lo` the part of θ − φ_c the values in `s` and `b`
    /// do not hold (the f32 kernels' compensations; see `pocket_lead`).
    #[inline(always)]
    pub fn ball_compensated(&self, j: usize, s: &[T], lead_lo: T, q: Option<&[T]>, b: &Bodies<T>) -> BallOutput<T> {
        let p = &self.params;
        let theta = s[ball::THETA];
        let theta_dot = s[ball::THETA_DOT];
        let r = p.pitch_radius + s[ball::DR];
        let (sin_t, cos_t) = theta.sin_cos_acc();
        let motion = BallMotion {
            x: s[ball::X],
            dr: s[ball::DR],
            velocity: Vec3::new(s[ball::VX], r * theta_dot, s[ball::VR]),
            omega: Vec3::new(s[ball::WX], s[ball::WT], s[ball::WR]),
            radius_offset: p.ball_radius_offset[j],
        };
        let (profile_i, profile_o) = self.profiles(theta, sin_t, cos_t, b.shaft_angle, s[ball::PSI]);
        let inner = RaceMotion { profile: profile_i, ..ring::inner_race_motion(p, &b.inner, theta_dot, sin_t, cos_t) };
        let (ot, or) = to_local(b.housing[0], b.housing[1], sin_t, cos_t);
        let (ovt, ovr) = to_local(b.housing[2], b.housing[3], sin_t, cos_t);
        let outer = RaceMotion {
            displacement: Vec3::new(T::zero(), ot, or),
            velocity: Vec3::new(T::zero(), ovt, ovr),
            spin: T::zero(),
            surface_velocity: Vec3::zeros(),
            profile: profile_o,
        };
        // A spall on this ball: its direction in the azimuth frame.
        let (spall, mut dq) = (q.map(|q| {
            let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
            let qn = [q[0] / n, q[1] / n, q[2] / n, q[3] / n];
            let slot = p.ball_slot[j].expect("oriented ball");
            let d = p.defects.iter().find(|d| d.site == DefectSite::Ball { ball: j, slot }).expect("ball defect").body_direction;
            let di = rotate(&qn, d);
            let (dt, dr) = to_local(di[1], di[2], sin_t, cos_t);
            Vec3::new(di[0], dt, dr)
        }), [T::zero(); 4]);
        let ctx = Crossing { j, theta, theta_dot, shaft_angle: b.shaft_angle, spall };
        let (fi, pi) = self.race_contact(RaceKind::Inner, &motion, &inner, &ctx);
        let (fo, po) = self.race_contact(RaceKind::Outer, &motion, &outer, &ctx);
        let delta = T::pocket_lead(theta, b.cage.phi, lead_lo, T::c(j as f64) * p.pitch_angle);
        let fp = cage::pocket(p, &motion, &b.cage, delta, sin_t, cos_t);

        let f = fi.force + fo.force + fp.force;
        let m = fi.moment + fo.moment + fp.moment;
        let (mass, inertia) = p.ball_mass_and_inertia(j);
        let inv_m = T::one() / mass;
        let inv_i = T::one() / inertia;
        let vr = s[ball::VR];
        let mut d = [T::zero(); BALL_STRIDE];
        d[ball::X] = s[ball::VX];
        d[ball::DR] = vr;
        d[ball::THETA] = theta_dot;
        d[ball::VX] = f.x * inv_m;
        d[ball::VR] = f.z * inv_m + r * theta_dot * theta_dot;
        d[ball::THETA_DOT] = (f.y * inv_m - T::c(2.0) * vr * theta_dot) / r;
        // Euler in the azimuth frame, which turns at −θ̇ e_x: ω̇ = M/I + θ̇ e_x × ω.
        d[ball::WX] = m.x * inv_i;
        d[ball::WT] = m.y * inv_i - theta_dot * s[ball::WR];
        d[ball::WR] = m.z * inv_i + theta_dot * s[ball::WT];
        // The roll angle turns with the ball's spin relative to the orbiting frame.
        let wx = s[ball::WX] + theta_dot;
        d[ball::PSI] = (wx * wx + s[ball::WT] * s[ball::WT] + s[ball::WR] * s[ball::WR]).sqrt();
        if let Some(q) = q {
            // q̇ = ½ (0, ω) ⊗ q with ω in inertial axes.
            let (wy, wz) = to_inertial(&motion.omega, sin_t, cos_t);
            let w = Vec3::new(motion.omega.x, wy, wz);
            let v = Vec3::new(q[1], q[2], q[3]);
            let half = T::c(0.5);
            let vd = (w * q[0] + w.cross(&v)) * half;
            dq = [-w.dot(&v) * half, vd.x, vd.y, vd.z];
        }

        // The ball centre relative to the ring centre, for the ring's moment.
        let (ct, cr) = to_local(b.inner[ir::Y], b.inner[ir::Z], sin_t, cos_t);
        let centre = Vec3::new(s[ball::X] - b.inner[ir::X], -ct, r - cr);
        let inner_moment = ring::reaction_moment(centre, fi.force, fi.moment, sin_t, cos_t);
        let (iy, iz) = to_inertial(&fi.force, sin_t, cos_t);
        let (oy, oz) = to_inertial(&fo.force, sin_t, cos_t);
        let (py, pz) = to_inertial(&fp.force, sin_t, cos_t);
        BallOutput {
            derivative: d,
            orientation_derivative: dq,
            inner_reaction: [-fi.force.x, -iy, -iz],
            inner_moment,
            outer_reaction: [-oy, -oz],
            cage_reaction: [-py, -pz, fp.cage_torque],
            probe: BallProbe {
                inner_load: fi.load,
                outer_load: fo.load,
                inner_angle_tan: fi.angle_tan,
                outer_angle_tan: fo.angle_tan,
                inner_deflection: fi.deflection,
                outer_deflection: fo.deflection,
                pocket_load: fp.load,
                inner_defect: pi,
                outer_defect: po,
            },
        }
    }

    /// A ball/race contact, pitted when a defect lies under it.
    #[inline(always)]
    fn race_contact(&self, kind: RaceKind, ball: &BallMotion<T>, rm: &RaceMotion<T>, cx: &Crossing<T>) -> (ContactForce<T>, DefectProbe<T>) {
        let p = &self.params;
        let race = if kind == RaceKind::Inner { &p.inner } else { &p.outer };
        let g = contact::geometry(p, race, ball, rm);
        let raceway = |g: &contact::ContactGeometry<T>| {
            let f = contact::force(p, race, ball, rm, g, g.deflection, g.normal);
            let power = contact::raceway_power(race, ball, g, &f);
            (f, DefectProbe { power, ..DefectProbe::default() })
        };
        // A pit only removes material: without nominal overlap no point of
        // it touches, but a contact over a pit still reports it (progress,
        // the exit edge's signed interference), so that a ball hanging or
        // bouncing inside a wide pit stays in one passage.
        if p.defects.is_empty() {
            return raceway(&g);
        }
        let concave = kind == RaceKind::Outer;
        let cos_a = g.normal.z.abs();
        let r_b = p.ball_radius + ball.radius_offset;
        // Distance of the contact point from the race axis, and the race's
        // radius of curvature along the rolling direction (Meusnier).
        let r_c = g.centre_offset.z + (r_b - g.deflection) * g.normal.z;
        let r_race = r_c / cos_a;
        // The rolling direction in the contact's tangent plane.
        let e_t = Vec3::new(T::zero(), T::one(), T::zero());
        let tangent = (e_t - g.normal * g.normal.y).normalize();
        // The reference rolling plane of rounded race edges: the raceway's
        // radius of curvature along the rolling direction at α0, fixed, so
        // that a lip's interference depends on the ball's position only
        // through δ and its azimuth — the force below is then its exact
        // gradient and the lip conservative (the running r_race moves with
        // the contact across the groove, 25× faster than the ball).
        let cos_a0 = p.free_contact_angle.cos_acc();
        let r_ref = if concave { (p.pitch_radius + p.ball_radius * cos_a0) / cos_a0 } else { (p.pitch_radius - p.ball_radius * cos_a0) / cos_a0 };
        for (i, d) in p.defects.iter().enumerate() {
            let rounded = d.edge_radius > T::zero() && !d.point_mass;
            let (surface, centre, half, rate, speed, r_geom) = match d.site {
                DefectSite::Outer | DefectSite::Inner => {
                    let inner_site = d.site == DefectSite::Inner;
                    if inner_site != (kind == RaceKind::Inner) {
                        continue;
                    }
                    let (theta_d, speed) = if inner_site { (d.angle + cx.shaft_angle, p.shaft_speed) } else { (d.angle, T::zero()) };
                    let rel = wrap_angle(theta_d - cx.theta);
                    // Cheap rejection before any trigonometry (rounded lips reach r_e beyond the edges).
                    if rel.abs() * r_c > T::c(2.0) * (d.half_width + d.edge_radius) {
                        continue;
                    }
                    let rate = (speed - cx.theta_dot) * cos_a;
                    if rounded {
                        // The pit spans θ_d ± w_d/(2 r_c0) in azimuth about the race's own
                        // centre (it moves with the race), r_c0 the contact's radius at α0.
                        let c = g.centre_offset;
                        let rel = rel + (-c.y).atan2_acc(c.z);
                        (defect::Surface::Race { concave }, rel * cos_a0, d.half_width / r_ref, rate, rate.abs() * r_race, r_ref)
                    } else {
                        (defect::Surface::Race { concave }, rel * cos_a, d.half_width / r_race, rate, rate.abs() * r_race, r_race)
                    }
                }
                DefectSite::Ball { ball: b, .. } => {
                    if b != cx.j {
                        continue;
                    }
                    let Some(sd) = cx.spall else { continue };
                    let binormal = g.normal.cross(&tangent);
                    let (dn, dt, db) = (sd.dot(&g.normal), sd.dot(&tangent), sd.dot(&binormal));
                    let half = d.half_width / r_b;
                    if dn <= T::zero() || db.abs() > half.sin_acc() {
                        continue;
                    }
                    // The spall turns with the ball relative to the orbiting contact frame.
                    let rel_omega = ball.omega + Vec3::new(cx.theta_dot, T::zero(), T::zero());
                    let rate = rel_omega.dot(&binormal);
                    (defect::Surface::Ball { concave_race: concave }, dt.atan2_acc(dn), half, rate, rate.abs() * r_b, r_race)
                }
            };
            let shape = defect::PitShape { centre, half_width: half, depth: d.depth, edge_radius: d.edge_radius, point_mass: d.point_mass, profile: rm.profile };
            let Some(mut pit) = defect::pit_contacts(surface, g.deflection, r_b, r_geom, &shape) else {
                continue;
            };
            let mut along = tangent;
            if rounded && matches!(surface, defect::Surface::Race { .. }) {
                // f(δ, rel) in the reference plane: ∇f = ∂f/∂δ ê − ∂f/∂rel e_θ / ρ, with
                // ∂f/∂δ = −dir_n and ∂f/∂rel = d cos α0 dir_t (the lip's 2-D gradient), ρ the
                // ball centre's distance from the race's axis and e_θ the azimuthal direction about it.
                let c = g.centre_offset;
                let rho = c.y.hypot(c.z);
                let k = defect::centre_distance(g.deflection - rm.profile, r_b, r_ref, concave) * cos_a0 / rho;
                for e in [&mut pit.low_edge, &mut pit.high_edge].into_iter().flatten() {
                    e.dir_t *= k;
                }
                // e_θ about the race's centre (⟂ ê exactly).
                along = Vec3::new(T::zero(), c.z, -c.y) / rho;
            }
            // The bottom's Hertz constants at the reference curvature (fixed, like K of the raceway).
            let bottom = if pit.bottom.is_some() {
                let (stiffness_ratio, axis_ratio, strip_radius) = defect::bottom_hertz(surface, r_b, r_ref, race.groove_radius, d.depth);
                contact::BottomContact { stiffness_ratio, axis_ratio, strip_radius }
            } else {
                contact::BottomContact { stiffness_ratio: T::one(), axis_ratio: T::one(), strip_radius: race.groove_radius }
            };
            let material_edges = matches!(surface, defect::Surface::Race { .. });
            // The contact ray leaves the pit through the edge the pit moves away from.
            let exit_high = rate < T::zero();
            let (f, loads, power) = contact::pitted_force(p, race, ball, rm, &g, &pit, along, &bottom, material_edges, exit_high);
            let progress = if exit_high { -centre / half } else { centre / half };
            let probe = DefectProbe {
                defect: i as i32,
                progress,
                entry_load: if exit_high { loads.low_edge } else { loads.high_edge },
                exit_load: if exit_high { loads.high_edge } else { loads.low_edge },
                bottom_load: loads.bottom,
                exit_overlap: if exit_high { pit.high_overlap } else { pit.low_overlap },
                contact_speed: speed,
                power,
            };
            return (f, probe);
        }
        raceway(&g)
    }

    /// Puts each ball spall on its ball's rolling track as it is in state `y`:
    /// the circle of body points passing through the outer contact, i.e. the
    /// orbit of ê_o about the ball's rotation relative to the orbiting frame,
    /// ω + θ̇ e_x, at the defect's angle from the contact. With α_i ≠ α_o the
    /// inner contact runs on another track, so at speed a ball spall may
    /// strike one race only; at low speed both contacts share the track.
    pub fn place_ball_spalls(&mut self, y: &[T]) {
        let l = self.layout;
        for i in 0..self.params.defects.len() {
            let d = self.params.defects[i];
            let DefectSite::Ball { ball: j, slot } = d.site else { continue };
            let s = &y[l.ball(j)..l.ball(j) + BALL_STRIDE];
            let (sin_t, cos_t) = s[ball::THETA].sin_cos();
            let b = self.bodies(T::zero(), y);
            let (ot, or) = to_local(b.housing[0], b.housing[1], sin_t, cos_t);
            let rm = RaceMotion::at_rest(Vec3::new(T::zero(), ot, or));
            let motion = BallMotion { x: s[ball::X], dr: s[ball::DR], velocity: Vec3::zeros(), omega: Vec3::zeros(), radius_offset: self.params.ball_radius_offset[j] };
            let e = contact::geometry(&self.params, &self.params.outer, &motion, &rm).normal;
            let w = Vec3::new(s[ball::WX] + s[ball::THETA_DOT], s[ball::WT], s[ball::WR]);
            let k = if w.norm() > T::zero() { w.normalize() } else { Vec3::new(T::one(), T::zero(), T::zero()) };
            let (sa, ca) = d.angle.sin_cos();
            let v = e * ca + k.cross(&e) * sa + k * (k.dot(&e) * (T::one() - ca));
            let (vy, vz) = to_inertial(&v, sin_t, cos_t);
            // Into the body frame: the inverse rotation of the current attitude.
            let q = &y[l.orientation(slot)..l.orientation(slot) + 4];
            let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
            let conj = [q[0] / n, -q[1] / n, -q[2] / n, -q[3] / n];
            self.params.defects[i].body_direction = rotate(&conj, [v.x, vy, vz]);
        }
    }

    /// The bodies' derivative (cage, inner race, housing, then the flexible
    /// modes: the first `layout.bodies_len()` of `BODIES_MAX` values in state
    /// order) from the reactions the balls reduced onto them, the land
    /// contact, and the acceleration at the sensor: one lane's work on the
    /// GPU. `inner_f` already holds the applied load, `inner_m` the applied
    /// moment.
    #[inline(always)]
    pub fn bodies_derivative(&self, b: &Bodies<T>, mut inner_f: [T; 3], inner_m: [T; 2], mut outer_f: [T; 2], cage_f: [T; 3]) -> BodiesRate<T> {
        let p = &self.params;
        let land_body = if cage::guided_by_outer(p) {
            [b.housing[0], b.housing[1], b.housing[2], b.housing[3], T::zero()]
        } else {
            [b.inner[ir::Y], b.inner[ir::Z], b.inner[ir::VY], b.inner[ir::VZ], p.shaft_speed]
        };
        let lf = cage::land(p, &b.cage, land_body);
        if cage::guided_by_outer(p) {
            outer_f[0] -= lf.fy;
            outer_f[1] -= lf.fz;
        } else {
            inner_f[1] -= lf.fy;
            inner_f[2] -= lf.fz;
        }
        let [sy, sz] = self.shaft_force(b.shaft_angle);
        inner_f[1] += sy;
        inner_f[2] += sz;
        let cp = &p.cage;
        let mut d = [T::zero(); BODIES_MAX];
        d[cg::PHI] = b.cage.phi_dot;
        d[cg::Y] = b.cage.vy;
        d[cg::Z] = b.cage.vz;
        d[cg::PHI_DOT] = (cage_f[2] + lf.torque) / cp.polar_inertia;
        d[cg::VY] = (cage_f[0] + lf.fy) / cp.mass;
        d[cg::VZ] = (cage_f[1] + lf.fz) / cp.mass;
        let i = CAGE_LEN;
        let inv = T::one() / p.inner_race_mass;
        for k in 0..3 {
            d[i + ir::X + k] = b.inner[ir::VX + k];
            d[i + ir::VX + k] = inner_f[k] * inv;
        }
        if p.tilt_free {
            // I_t β̈ = M + I_p Ω (β̇ × e_x): the ring spins about −e_x at Ω.
            let gyro = p.inner_race_polar_inertia * p.shaft_speed;
            let inv_t = T::one() / p.inner_race_transverse_inertia;
            let (wy, wz) = (b.inner[ir::TILT_RATE_Y], b.inner[ir::TILT_RATE_Z]);
            d[i + ir::TILT_Y] = wy;
            d[i + ir::TILT_Z] = wz;
            d[i + ir::TILT_RATE_Y] = (inner_m[0] + gyro * wz) * inv_t;
            d[i + ir::TILT_RATE_Z] = (inner_m[1] - gyro * wy) * inv_t;
        }
        let h = CAGE_LEN + INNER_LEN;
        let s = &b.support;
        let inv = T::one() / p.housing_mass;
        d[h + hs::Y] = s[2];
        d[h + hs::Z] = s[3];
        d[h + hs::VY] = (outer_f[0] - p.housing_damping * s[2] - p.housing_stiffness * s[0]) * inv;
        d[h + hs::VZ] = (outer_f[1] - p.housing_damping * s[3] - p.housing_stiffness * s[1]) * inv;
        let mut sensor = [d[h + hs::VY], d[h + hs::VZ]];
        for (k, m) in p.modes.iter().enumerate() {
            let (o, q) = (BODIES_LEN + MODE_LEN * k, &b.modes[k]);
            d[o] = q[2];
            d[o + 1] = q[3];
            d[o + 2] = m.gain * outer_f[0] - m.damping * q[2] - m.omega_sq * q[0];
            d[o + 3] = m.gain * outer_f[1] - m.damping * q[3] - m.omega_sq * q[1];
            sensor[0] += m.sensor * d[o + 2];
            sensor[1] += m.sensor * d[o + 3];
        }
        BodiesRate { derivative: d, land: lf, sensor }
    }

    /// Imbalance and misalignment forces (inertial y, z) on the inner race
    /// at shaft angle φ: rotating vectors e_r(φ + phase) and e_r(2φ + phase).
    #[inline(always)]
    pub fn shaft_force(&self, shaft_angle: T) -> [T; 2] {
        let s = &self.params.shaft;
        let mut f = [T::zero(); 2];
        for (amp, angle) in [
            (s.imbalance, shaft_angle + s.imbalance_phase),
            (s.misalignment_1x, shaft_angle + s.misalignment_phase),
            (s.misalignment_2x, T::c(2.0) * shaft_angle + s.misalignment_phase),
        ] {
            if amp != T::zero() {
                let (sa, ca) = angle.sin_cos_acc();
                f[0] += amp * sa;
                f[1] += amp * ca;
            }
        }
        f
    }

    /// dy/dt at (t, y); fills `probe` when given.
    pub fn derivative(&self, t: T, y: &[T], dy: &mut [T], mut probe: Option<&mut Probe<T>>) {
        let p = &self.params;
        let l = self.layout;
        let b = self.bodies(t, y);
        let mut inner_f = [p.load_x, p.load_y, p.load_z];
        let mut inner_m = [p.moment_y, p.moment_z];
        let mut outer_f = [T::zero(); 2];
        let mut cage_f = [T::zero(); 3];
        if let Some(pr) = probe.as_deref_mut() {
            pr.balls.resize(p.balls, BallProbe::default());
        }
        // Reductions in ball order: the shader reduces in the same fixed order.
        for j in 0..p.balls {
            let o = l.ball(j);
            let slot = p.ball_slot[j].map(|k| l.orientation(k));
            let out = self.ball(j, &y[o..o + BALL_STRIDE], slot.map(|q| &y[q..q + 4]), &b);
            dy[o..o + BALL_STRIDE].copy_from_slice(&out.derivative);
            if let Some(q) = slot {
                dy[q..q + 4].copy_from_slice(&out.orientation_derivative);
            }
            for k in 0..3 {
                inner_f[k] += out.inner_reaction[k];
                cage_f[k] += out.cage_reaction[k];
            }
            outer_f[0] += out.outer_reaction[0];
            outer_f[1] += out.outer_reaction[1];
            inner_m[0] += out.inner_moment[0];
            inner_m[1] += out.inner_moment[1];
            if let Some(pr) = probe.as_deref_mut() {
                pr.balls[j] = out.probe;
            }
        }
        let rate = self.bodies_derivative(&b, inner_f, inner_m, outer_f, cage_f);
        let c = l.cage();
        let n = l.bodies_len();
        dy[c..c + n].copy_from_slice(&rate.derivative[..n]);
        if let Some(pr) = probe {
            pr.land_load = rate.land.load;
            pr.housing_acceleration = rate.sensor;
        }
    }

    /// The acceleration at the sensor (y, z) from a state derivative: the
    /// rigid support's plus ψ_k q̈_k of each flexible mode.
    pub fn sensor_acceleration(&self, dy: &[T]) -> [T; 2] {
        let l = &self.layout;
        let h = l.housing();
        let mut a = [dy[h + hs::VY], dy[h + hs::VZ]];
        for (k, m) in self.params.modes.iter().enumerate() {
            a[0] += m.sensor * dy[l.mode(k) + 2];
            a[1] += m.sensor * dy[l.mode(k) + 3];
        }
        a
    }
}
