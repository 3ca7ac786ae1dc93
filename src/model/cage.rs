//! Cage contacts (docs/model.md §5): ball/pocket (Hertz on a cylindrical pocket
//! with Coulomb friction) and cage/guiding land (Palmgren line contact).

use super::contact::BallMotion;
use super::params::Params;
use super::real::{Real, Vec3};
use crate::config::Guidance;

/// The cage's rigid motion (inertial y, z; rotation φ positive like θ).
#[derive(Clone, Copy, Debug)]
pub struct CageMotion<T> {
    pub phi: T,
    pub y: T,
    pub z: T,
    pub phi_dot: T,
    pub vy: T,
    pub vz: T,
}

/// What a pocket does to its ball (ball frame) and to the cage.
#[derive(Clone, Copy, Debug)]
pub struct PocketForce<T> {
    /// On the ball, in its azimuth frame (x, θ, r).
    pub force: Vec3<T>,
    pub moment: Vec3<T>,
    /// Torque on the cage about the axis, positive like φ.
    pub cage_torque: T,
    pub load: T,
}

/// Rotates (θ, r) components of the ball frame into the pocket frame, which
/// lags the ball by Δ = θ_ball − φ_pocket.
#[inline(always)]
fn to_pocket<T: Real>(v: Vec3<T>, s: T, c: T) -> Vec3<T> {
    Vec3::new(v.x, s * v.z + c * v.y, c * v.z - s * v.y)
}

#[inline(always)]
fn to_ball<T: Real>(v: Vec3<T>, s: T, c: T) -> Vec3<T> {
    Vec3::new(v.x, c * v.y - s * v.z, s * v.y + c * v.z)
}

/// Ball in its pocket. `delta` is the ball's angular lead over the pocket
/// centre, wrapped; (`sin_t`, `cos_t`) of the ball's azimuth θ.
#[inline(always)]
pub fn pocket<T: Real>(p: &Params<T>, ball: &BallMotion<T>, cage: &CageMotion<T>, delta: T, sin_t: T, cos_t: T) -> PocketForce<T> {
    let cp = &p.cage;
    let (s, c) = delta.sin_cos_acc();
    let r = p.pitch_radius + ball.dr;
    // Cage centre displacement and velocity in the ball frame, then the pocket frame.
    let cage_disp = to_pocket(Vec3::new(T::zero(), cage.y * cos_t - cage.z * sin_t, cage.y * sin_t + cage.z * cos_t), s, c);
    let cage_vel = to_pocket(Vec3::new(T::zero(), cage.vy * cos_t - cage.vz * sin_t, cage.vy * sin_t + cage.vz * cos_t), s, c);
    // Ball centre relative to the cage centre, pocket frame.
    let rel = Vec3::new(ball.x, s * r - cage_disp.y, c * r - cage_disp.z);
    let dist = (rel.x * rel.x + rel.y * rel.y).sqrt();
    let pen = dist - cp.pocket_clearance;
    if pen <= T::zero() {
        return PocketForce { force: Vec3::zeros(), moment: Vec3::zeros(), cage_torque: T::zero(), load: T::zero() };
    }
    let n = Vec3::new(rel.x / dist, rel.y / dist, T::zero());
    let vb = to_pocket(ball.velocity, s, c);
    let wb = to_pocket(ball.omega, s, c);
    // The pocket axis point level with the ball moves with the cage.
    let spin = |q: Vec3<T>| Vec3::new(T::zero(), cage.phi_dot * q.z, -cage.phi_dot * q.y);
    let axis_point = Vec3::new(T::zero(), T::zero(), rel.z);
    let v_axis = cage_vel + spin(axis_point);
    let rate = n.dot(&(vb - v_axis));
    let load = (cp.pocket_stiffness * pen * pen.sqrt() + cp.pocket_damping * rate).max(T::zero());
    let arm = n * p.ball_radius;
    let contact = rel + arm;
    let slip = vb + wb.cross(&arm) - (cage_vel + spin(contact));
    let slip_t = slip - n * slip.dot(&n);
    let speed = slip_t.norm();
    let friction = slip_t * (-cp.pocket_friction * load / speed.max(cp.friction_speed));
    let f_pocket = n * (-load) + friction;
    let m_pocket = arm.cross(&friction);
    // Reaction −f at the contact point: torque q_r F_θ − q_θ F_r about the axis.
    let cage_torque = -(contact.z * f_pocket.y - contact.y * f_pocket.z);
    PocketForce { force: to_ball(f_pocket, s, c), moment: to_ball(m_pocket, s, c), cage_torque, load }
}

/// Force (inertial y, z) and torque on the cage from its guiding land.
#[derive(Clone, Copy, Debug)]
pub struct LandForce<T> {
    pub fy: T,
    pub fz: T,
    pub torque: T,
    pub load: T,
}

/// Cage/land contact; `land` = (y, z, vy, vz, spin) of the guiding race.
#[inline(always)]
pub fn land<T: Real>(p: &Params<T>, cage: &CageMotion<T>, land: [T; 5]) -> LandForce<T> {
    let cp = &p.cage;
    let ey = cage.y - land[0];
    let ez = cage.z - land[1];
    let e = (ey * ey + ez * ez).sqrt();
    let pen = e - cp.guide_clearance;
    if pen <= T::zero() {
        return LandForce { fy: T::zero(), fz: T::zero(), torque: T::zero(), load: T::zero() };
    }
    let (ny, nz) = (ey / e, ez / e);
    let rate = ny * (cage.vy - land[2]) + nz * (cage.vz - land[3]);
    let load = (cp.land_coefficient * pen.powf(T::c(10.0 / 9.0)) + cp.land_damping * rate).max(T::zero());
    // Tangent e_θ at the contact azimuth: (n_z, −n_y) in (y, z).
    let (ty, tz) = (nz, -ny);
    let rc = cp.land_contact_radius;
    let slip = (cage.vy - land[2]) * ty + (cage.vz - land[3]) * tz + (cage.phi_dot - land[4]) * rc;
    let friction = -cp.land_friction * load * slip / slip.abs().max(cp.friction_speed);
    LandForce { fy: -load * ny + friction * ty, fz: -load * nz + friction * tz, torque: friction * rc, load }
}

/// Which body carries the land.
pub fn guided_by_outer<T>(p: &Params<T>) -> bool {
    p.cage.guidance == Guidance::Outer
}
