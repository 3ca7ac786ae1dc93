//! Equations of motion of the whole bearing (MODEL.md §2): per-ball forces
//! (the work of one shader invocation), reduced in ball order onto the
//! races, cage and housing, then the bodies' accelerations.

use super::cage::{self, CageMotion};
use super::contact::{self, BallMotion, ContactForce, RaceMotion};
use super::params::Params;
use super::real::{wrap_angle, Real, Vec3};
use super::state::{ball, Layout, BALL_STRIDE};

/// The bodies every ball interacts with, read once per evaluation.
#[derive(Clone, Copy, Debug)]
pub struct Bodies<T> {
    pub cage: CageMotion<T>,
    /// Inner race x, y, z, ẋ, ẏ, ż.
    pub inner: [T; 6],
    /// Housing y, z, ẏ, ż.
    pub housing: [T; 4],
    pub time: T,
}

/// Contact results of one ball, for outputs.
#[derive(Clone, Copy, Debug)]
pub struct BallProbe<T> {
    pub inner_load: T,
    pub outer_load: T,
    pub inner_angle: T,
    pub outer_angle: T,
    pub inner_deflection: T,
    pub outer_deflection: T,
    pub pocket_load: T,
}

impl<T: Real> Default for BallProbe<T> {
    fn default() -> Self {
        let z = T::zero();
        Self { inner_load: z, outer_load: z, inner_angle: z, outer_angle: z, inner_deflection: z, outer_deflection: z, pocket_load: z }
    }
}

/// What one ball contributes: its own derivative and the reactions.
#[derive(Clone, Copy, Debug)]
pub struct BallOutput<T> {
    pub derivative: [T; BALL_STRIDE],
    /// Force on the inner race, inertial x, y, z.
    pub inner_reaction: [T; 3],
    /// Force on the outer race (housing), inertial y, z.
    pub outer_reaction: [T; 2],
    /// Force (y, z) and torque on the cage.
    pub cage_reaction: [T; 3],
    pub probe: BallProbe<T>,
}

/// Output of a whole evaluation, beyond the derivative.
#[derive(Clone, Debug)]
pub struct Probe<T> {
    pub balls: Vec<BallProbe<T>>,
    pub land_load: T,
    /// Housing acceleration (y, z): the vibration signal.
    pub housing_acceleration: [T; 2],
}

impl<T: Real> Default for Probe<T> {
    fn default() -> Self {
        Self { balls: Vec::new(), land_load: T::zero(), housing_acceleration: [T::zero(); 2] }
    }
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

/// The dynamic model of one bearing.
#[derive(Clone, Debug)]
pub struct Model<T> {
    pub params: Params<T>,
    pub layout: Layout,
}

impl<T: Real> Model<T> {
    pub fn new(params: Params<T>) -> Self {
        let layout = Layout::new(params.balls, 0);
        Self { params, layout }
    }

    pub fn bodies(&self, t: T, y: &[T]) -> Bodies<T> {
        let l = &self.layout;
        let c = &y[l.cage()..l.cage() + 6];
        let i = &y[l.inner()..l.inner() + 6];
        let h = &y[l.housing()..l.housing() + 4];
        Bodies {
            cage: CageMotion { phi: c[0], y: c[1], z: c[2], phi_dot: c[3], vy: c[4], vz: c[5] },
            inner: [i[0], i[1], i[2], i[3], i[4], i[5]],
            housing: [h[0], h[1], h[2], h[3]],
            time: t,
        }
    }

    /// Forces on ball `j` and their reactions: one shader invocation's work.
    #[inline(always)]
    pub fn ball(&self, j: usize, s: &[T], b: &Bodies<T>) -> BallOutput<T> {
        let p = &self.params;
        let theta = s[ball::THETA];
        let theta_dot = s[ball::THETA_DOT];
        let r = p.pitch_radius + s[ball::DR];
        let (sin_t, cos_t) = theta.sin_cos();
        let motion = BallMotion {
            x: s[ball::X],
            dr: s[ball::DR],
            velocity: Vec3::new(s[ball::VX], r * theta_dot, s[ball::VR]),
            omega: Vec3::new(s[ball::WX], s[ball::WT], s[ball::WR]),
        };
        let (it, ir) = to_local(b.inner[1], b.inner[2], sin_t, cos_t);
        let (ivt, ivr) = to_local(b.inner[4], b.inner[5], sin_t, cos_t);
        let inner = RaceMotion {
            displacement: Vec3::new(b.inner[0], it, ir),
            velocity: Vec3::new(b.inner[3], ivt, ivr),
            spin: p.shaft_speed,
        };
        let (ot, or) = to_local(b.housing[0], b.housing[1], sin_t, cos_t);
        let (ovt, ovr) = to_local(b.housing[2], b.housing[3], sin_t, cos_t);
        let outer = RaceMotion {
            displacement: Vec3::new(T::zero(), ot, or),
            velocity: Vec3::new(T::zero(), ovt, ovr),
            spin: T::zero(),
        };
        let fi = self.race_contact(&p.inner, &motion, &inner);
        let fo = self.race_contact(&p.outer, &motion, &outer);
        let delta = wrap_angle(theta - b.cage.phi - T::c(j as f64) * p.pitch_angle);
        let fp = cage::pocket(p, &motion, &b.cage, delta, sin_t, cos_t);

        let f = fi.force + fo.force + fp.force;
        let m = fi.moment + fo.moment + fp.moment;
        let inv_m = T::one() / p.ball_mass;
        let inv_i = T::one() / p.ball_inertia;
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

        let (iy, iz) = to_inertial(&fi.force, sin_t, cos_t);
        let (oy, oz) = to_inertial(&fo.force, sin_t, cos_t);
        let (py, pz) = to_inertial(&fp.force, sin_t, cos_t);
        BallOutput {
            derivative: d,
            inner_reaction: [-fi.force.x, -iy, -iz],
            outer_reaction: [-oy, -oz],
            cage_reaction: [-py, -pz, fp.cage_torque],
            probe: BallProbe {
                inner_load: fi.load,
                outer_load: fo.load,
                inner_angle: fi.angle,
                outer_angle: fo.angle,
                inner_deflection: fi.deflection,
                outer_deflection: fo.deflection,
                pocket_load: fp.load,
            },
        }
    }

    #[inline(always)]
    fn race_contact(&self, race: &super::params::RaceParams<T>, ball: &BallMotion<T>, rm: &RaceMotion<T>) -> ContactForce<T> {
        let g = contact::geometry(&self.params, race, ball, rm);
        contact::force(&self.params, race, ball, rm, &g, g.deflection, g.normal)
    }

    /// dy/dt at (t, y); fills `probe` when given.
    pub fn derivative(&self, t: T, y: &[T], dy: &mut [T], mut probe: Option<&mut Probe<T>>) {
        let p = &self.params;
        let l = self.layout;
        let b = self.bodies(t, y);
        let mut inner_f = [p.load_x, p.load_y, p.load_z];
        let mut outer_f = [T::zero(); 2];
        let mut cage_f = [T::zero(); 3];
        if let Some(pr) = probe.as_deref_mut() {
            pr.balls.resize(p.balls, BallProbe::default());
        }
        // Reductions in ball order: the shader reduces in the same fixed order.
        for j in 0..p.balls {
            let o = l.ball(j);
            let out = self.ball(j, &y[o..o + BALL_STRIDE], &b);
            dy[o..o + BALL_STRIDE].copy_from_slice(&out.derivative);
            for k in 0..3 {
                inner_f[k] += out.inner_reaction[k];
                cage_f[k] += out.cage_reaction[k];
            }
            outer_f[0] += out.outer_reaction[0];
            outer_f[1] += out.outer_reaction[1];
            if let Some(pr) = probe.as_deref_mut() {
                pr.balls[j] = out.probe;
            }
        }
        let land_body = if cage::guided_by_outer(p) {
            [b.housing[0], b.housing[1], b.housing[2], b.housing[3], T::zero()]
        } else {
            [b.inner[1], b.inner[2], b.inner[4], b.inner[5], p.shaft_speed]
        };
        let lf = cage::land(p, &b.cage, land_body);
        if cage::guided_by_outer(p) {
            outer_f[0] -= lf.fy;
            outer_f[1] -= lf.fz;
        } else {
            inner_f[1] -= lf.fy;
            inner_f[2] -= lf.fz;
        }
        let cp = &p.cage;
        let c = l.cage();
        dy[c] = b.cage.phi_dot;
        dy[c + 1] = b.cage.vy;
        dy[c + 2] = b.cage.vz;
        dy[c + 3] = (cage_f[2] + lf.torque) / cp.polar_inertia;
        dy[c + 4] = (cage_f[0] + lf.fy) / cp.mass;
        dy[c + 5] = (cage_f[1] + lf.fz) / cp.mass;
        let i = l.inner();
        let inv = T::one() / p.inner_race_mass;
        for k in 0..3 {
            dy[i + k] = b.inner[3 + k];
            dy[i + 3 + k] = inner_f[k] * inv;
        }
        let h = l.housing();
        let inv = T::one() / p.housing_mass;
        dy[h] = b.housing[2];
        dy[h + 1] = b.housing[3];
        dy[h + 2] = (outer_f[0] - p.housing_damping * b.housing[2] - p.housing_stiffness * b.housing[0]) * inv;
        dy[h + 3] = (outer_f[1] - p.housing_damping * b.housing[3] - p.housing_stiffness * b.housing[1]) * inv;
        if let Some(pr) = probe {
            pr.land_load = lf.load;
            pr.housing_acceleration = [dy[h + 2], dy[h + 3]];
        }
    }
}
