// Twin of src/model/dynamics.rs: the forces on one ball and their
// reactions (one invocation's work), and the bodies' equations (one lane's).
#define_import_path ballpass::ball

#import ballpass::bindings::{P, run}
#import ballpass::layout::GpuRace
#import ballpass::math::{sin_cos, to_local, to_inertial, rotate, wrap_angle, atan2_acc, pocket_lead}
#import ballpass::contact::{BallMotion, RaceMotion, ContactForce, geometry, force, pitted_force}
#import ballpass::cage::{CageMotion, pocket, land}
#import ballpass::ring::{inner_race_motion, reaction_moment}
#import ballpass::surface::profiles
#import ballpass::layout::{BALL_VARS, MAX_MODES}
#import ballpass::defect::{pit_contacts, centre_distance, bottom_hertz}

struct Bodies {
    cage: CageMotion,
    inner_disp: vec3<f32>,
    inner_vel: vec3<f32>,
    // β_y, β_z, β̇_y, β̇_z
    inner_tilt: vec4<f32>,
    // The bearing seat's y, z, ẏ, ż: the rigid support plus the modes' φ q.
    housing: vec4<f32>,
    // The rigid support's own state, and each flexible mode's q_y, q_z, q̇_y, q̇_z.
    support: vec4<f32>,
    modes: array<vec4<f32>, MAX_MODES>,
    shaft_angle: f32,
}

struct DefectProbe {
    defect: i32,
    progress: f32,
    entry_load: f32,
    exit_load: f32,
    bottom_load: f32,
    exit_overlap: f32,
}

struct BallOutput {
    d: array<f32, BALL_VARS>,
    inner_reaction: vec3<f32>,
    inner_moment: vec2<f32>,
    outer_reaction: vec2<f32>,
    cage_reaction: vec3<f32>,
    inner_load: f32,
    outer_load: f32,
    inner_angle_tan: f32,
    outer_angle_tan: f32,
    inner_defect: DefectProbe,
    outer_defect: DefectProbe,
}

struct RaceContact {
    f: ContactForce,
    probe: DefectProbe,
}

fn no_probe() -> DefectProbe {
    return DefectProbe(-1, 0.0, 0.0, 0.0, 0.0, 0.0);
}

// The spall on ball j, if any: the index of its defect, or −1.
fn spall_of(j: u32) -> i32 {
    for (var i = 0u; i < P.defects; i++) {
        if P.defect[i].site == 3u && P.defect[i].ball == j {
            return i32(i);
        }
    }
    return -1;
}

fn race_contact(inner: bool, ball: BallMotion, rm: RaceMotion, j: u32, theta: f32, theta_dot: f32, shaft_angle: f32, spall: vec3<f32>, has_spall: bool) -> RaceContact {
    var race: GpuRace;
    if inner {
        race = P.inner;
    } else {
        race = P.outer;
    }
    let g = geometry(race, ball, rm);
    // Without nominal overlap no pit point touches, but the probe still
    // reports a contact over a pit (see the twin).
    if P.defects == 0u {
        return RaceContact(force(race, ball, rm, g), no_probe());
    }
    let concave = !inner;
    let r_b = P.ball_radius + ball.radius_offset;
    let cos_a = abs(g.normal.z);
    let r_c = g.centre_offset.z + (r_b - g.deflection) * g.normal.z;
    let r_race = r_c / cos_a;
    let e_t = vec3<f32>(0.0, 1.0, 0.0);
    let tangent = normalize(e_t - g.normal * g.normal.y);
    // The reference rolling plane of rounded race edges (at α0; see the twin).
    let cos_a0 = sin_cos(P.free_contact_angle).y;
    var r_ref = (P.pitch_radius - P.ball_radius * cos_a0) / cos_a0;
    if concave {
        r_ref = (P.pitch_radius + P.ball_radius * cos_a0) / cos_a0;
    }
    for (var i = 0u; i < P.defects; i++) {
        let d = P.defect[i];
        let rounded = d.edge_radius > 0.0 && d.point_mass == 0u;
        var centre = 0.0;
        var half = 0.0;
        var rate = 0.0;
        var on_ball = false;
        var r_geom = r_race;
        if d.site == 1u || d.site == 2u {
            let inner_site = d.site == 2u;
            if inner_site != inner {
                continue;
            }
            var theta_d = d.angle;
            var speed = 0.0;
            if inner_site {
                theta_d = d.angle + shaft_angle;
                speed = P.shaft_speed;
            }
            let rel = wrap_angle(theta_d - theta);
            if abs(rel) * r_c > 2.0 * (d.half_width + d.edge_radius) {
                continue;
            }
            rate = (speed - theta_dot) * cos_a;
            if rounded {
                let c = g.centre_offset;
                centre = (rel + atan2_acc(-c.y, c.z)) * cos_a0;
                half = d.half_width / r_ref;
                r_geom = r_ref;
            } else {
                centre = rel * cos_a;
                half = d.half_width / r_race;
            }
        } else if d.site == 3u {
            if d.ball != j || !has_spall {
                continue;
            }
            let binormal = cross(g.normal, tangent);
            let dn = dot(spall, g.normal);
            let dt = dot(spall, tangent);
            let db = dot(spall, binormal);
            half = d.half_width / r_b;
            if dn <= 0.0 || abs(db) > sin_cos(half).x {
                continue;
            }
            let rel_omega = ball.omega + vec3<f32>(theta_dot, 0.0, 0.0);
            centre = atan2_acc(dt, dn);
            rate = dot(rel_omega, binormal);
            on_ball = true;
        } else {
            continue;
        }
        var pit = pit_contacts(on_ball, concave, g.deflection, rm.profile, r_b, r_geom, centre, half, d.depth, d.edge_radius, d.point_mass != 0u);
        if !pit.inside {
            continue;
        }
        var along = tangent;
        if rounded && !on_ball {
            // The lips' force is the gradient of their potential (see the twin).
            let c = g.centre_offset;
            let rho = sqrt(c.y * c.y + c.z * c.z);
            let k = centre_distance(g.deflection - rm.profile, r_b, r_ref, concave) * cos_a0 / rho;
            pit.low.dir_t = pit.low.dir_t * k;
            pit.high.dir_t = pit.high.dir_t * k;
            along = vec3<f32>(0.0, c.z, -c.y) / rho;
        }
        var bottom = vec3<f32>(1.0, 1.0, race.groove_radius);
        if pit.bottom.valid {
            bottom = bottom_hertz(on_ball, concave, r_b, r_ref, race.groove_radius, d.depth);
        }
        let pf = pitted_force(race, ball, rm, g, pit, along, bottom, !on_ball);
        let exit_high = rate < 0.0;
        var probe: DefectProbe;
        probe.defect = i32(i);
        if exit_high {
            probe.progress = -centre / half;
            probe.entry_load = pf.low;
            probe.exit_load = pf.high;
            probe.exit_overlap = pit.high_overlap;
        } else {
            probe.progress = centre / half;
            probe.entry_load = pf.high;
            probe.exit_load = pf.low;
            probe.exit_overlap = pit.low_overlap;
        }
        probe.bottom_load = pf.bottom;
        return RaceContact(pf.f, probe);
    }
    return RaceContact(force(race, ball, rm, g), no_probe());
}

// lead_lo: the part of θ − φ_c that s[2] and b.cage.phi miss (their
// compensations and stage increments).
fn ball_forces(j: u32, s: array<f32, BALL_VARS>, lead_lo: f32, has_spall: bool, b: Bodies) -> BallOutput {
    let theta = s[2];
    let theta_dot = s[5];
    let r = P.pitch_radius + s[1];
    let sc = sin_cos(theta);
    let sin_t = sc.x;
    let cos_t = sc.y;
    var motion: BallMotion;
    motion.x = s[0];
    motion.dr = s[1];
    motion.velocity = vec3<f32>(s[3], r * theta_dot, s[4]);
    motion.omega = vec3<f32>(s[6], s[7], s[8]);
    motion.radius_offset = P.ball_radius_offset[j];
    var prof = vec2<f32>(0.0);
    if P.surfaces != 0u {
        prof = profiles(theta, sc, b.shaft_angle, s[9]);
    }
    var inner = inner_race_motion(b.inner_disp, b.inner_vel, b.inner_tilt, theta_dot, sc);
    inner.profile = prof.x;
    let ol = to_local(b.housing.x, b.housing.y, sc);
    let ovl = to_local(b.housing.z, b.housing.w, sc);
    let outer = RaceMotion(vec3<f32>(0.0, ol.x, ol.y), vec3<f32>(0.0, ovl.x, ovl.y), 0.0, vec3<f32>(0.0), prof.y);
    var spall = vec3<f32>(0.0);
    if has_spall {
        let q = vec4<f32>(s[10], s[11], s[12], s[13]);
        let qn = q / sqrt(dot(q, q));
        let k = spall_of(j);
        let bd = P.defect[k].body_direction;
        let di = rotate(qn, vec3<f32>(bd[0], bd[1], bd[2]));
        let dl = to_local(di.y, di.z, sc);
        spall = vec3<f32>(di.x, dl.x, dl.y);
    }
    let ci = race_contact(true, motion, inner, j, theta, theta_dot, b.shaft_angle, spall, has_spall);
    let co = race_contact(false, motion, outer, j, theta, theta_dot, b.shaft_angle, spall, has_spall);
    let delta = pocket_lead(theta, b.cage.phi, lead_lo, f32(j) * P.pitch_angle, run.one);
    let fp = pocket(motion, b.cage, delta, sin_t, cos_t);
    let f = ci.f.force + co.f.force + fp.force;
    let m = ci.f.moment + co.f.moment + fp.moment;
    // Twin of Params::ball_mass_and_inertia: m ∝ D³, I ∝ D⁵.
    let size = 1.0 + P.ball_radius_offset[j] / P.ball_radius;
    let s3 = size * size * size;
    let inv_m = 1.0 / (P.ball_mass * s3);
    let inv_i = 1.0 / (P.ball_inertia * s3 * size * size);
    let vr = s[4];
    var out: BallOutput;
    out.d[0] = s[3];
    out.d[1] = vr;
    out.d[2] = theta_dot;
    out.d[3] = f.x * inv_m;
    out.d[4] = f.z * inv_m + r * theta_dot * theta_dot;
    out.d[5] = (f.y * inv_m - 2.0 * vr * theta_dot) / r;
    out.d[6] = m.x * inv_i;
    out.d[7] = m.y * inv_i - theta_dot * s[8];
    out.d[8] = m.z * inv_i + theta_dot * s[7];
    let wx = s[6] + theta_dot;
    out.d[9] = sqrt(wx * wx + s[7] * s[7] + s[8] * s[8]);
    if has_spall {
        let wi = to_inertial(motion.omega, sc);
        let w = vec3<f32>(motion.omega.x, wi.x, wi.y);
        let v = vec3<f32>(s[11], s[12], s[13]);
        let vd = (w * s[10] + cross(w, v)) * 0.5;
        out.d[10] = -dot(w, v) * 0.5;
        out.d[11] = vd.x;
        out.d[12] = vd.y;
        out.d[13] = vd.z;
    }
    let cl = to_local(b.inner_disp.y, b.inner_disp.z, sc);
    let centre = vec3<f32>(s[0] - b.inner_disp.x, -cl.x, r - cl.y);
    out.inner_moment = reaction_moment(centre, ci.f.force, ci.f.moment, sc);
    let i_yz = to_inertial(ci.f.force, sc);
    let o_yz = to_inertial(co.f.force, sc);
    let p_yz = to_inertial(fp.force, sc);
    out.inner_reaction = vec3<f32>(-ci.f.force.x, -i_yz.x, -i_yz.y);
    out.outer_reaction = vec2<f32>(-o_yz.x, -o_yz.y);
    out.cage_reaction = vec3<f32>(-p_yz.x, -p_yz.y, fp.cage_torque);
    out.inner_load = ci.f.load;
    out.outer_load = co.f.load;
    out.inner_angle_tan = ci.f.angle_tan;
    out.outer_angle_tan = co.f.angle_tan;
    out.inner_defect = ci.probe;
    out.outer_defect = co.probe;
    return out;
}

struct BodiesRate {
    d: array<f32, 32>,
    // Acceleration at the sensor (y, z): the signal.
    sensor: vec2<f32>,
}

// Twin of Model::shaft_force: imbalance and misalignment on the inner race.
fn shaft_force(phi: f32) -> vec2<f32> {
    var f = vec2<f32>(0.0);
    let amps = array<f32, 3>(P.imbalance, P.misalignment_1x, P.misalignment_2x);
    let angles = array<f32, 3>(phi + P.imbalance_phase, phi + P.misalignment_phase, 2.0 * phi + P.misalignment_phase);
    for (var k = 0u; k < 3u; k++) {
        if amps[k] != 0.0 {
            let sc = sin_cos(angles[k]);
            f += amps[k] * sc;
        }
    }
    return f;
}

// Twin of Model::bodies_derivative: cage (6), inner race (10), housing (4)
// and the flexible modes (4 each) in the order of model::state, from the
// reactions; inner_f and inner_m hold the applied load and moment.
fn bodies_derivative(b: Bodies, inner_in: vec3<f32>, inner_m: vec2<f32>, outer_in: vec2<f32>, cage_f: vec3<f32>) -> BodiesRate {
    var inner_f = inner_in;
    var outer_f = outer_in;
    let outer_guided = P.guidance == 0u;
    var lf: ballpass::cage::LandForce;
    if outer_guided {
        lf = land(b.cage, b.housing.x, b.housing.y, b.housing.z, b.housing.w, 0.0);
        outer_f = outer_f - vec2<f32>(lf.fy, lf.fz);
    } else {
        lf = land(b.cage, b.inner_disp.y, b.inner_disp.z, b.inner_vel.y, b.inner_vel.z, P.shaft_speed);
        inner_f.y -= lf.fy;
        inner_f.z -= lf.fz;
    }
    let sf = shaft_force(b.shaft_angle);
    inner_f.y += sf.x;
    inner_f.z += sf.y;
    let cp = P.cage;
    var d: array<f32, 32>;
    d[0] = b.cage.phi_dot;
    d[1] = b.cage.vy;
    d[2] = b.cage.vz;
    d[3] = (cage_f.z + lf.torque) / cp.polar_inertia;
    d[4] = (cage_f.x + lf.fy) / cp.mass;
    d[5] = (cage_f.y + lf.fz) / cp.mass;
    let inv = 1.0 / P.inner_race_mass;
    d[6] = b.inner_vel.x;
    d[7] = b.inner_vel.y;
    d[8] = b.inner_vel.z;
    d[9] = inner_f.x * inv;
    d[10] = inner_f.y * inv;
    d[11] = inner_f.z * inv;
    if P.tilt_free != 0u {
        let gyro = P.inner_race_polar_inertia * P.shaft_speed;
        let inv_t = 1.0 / P.inner_race_transverse_inertia;
        d[12] = b.inner_tilt.z;
        d[13] = b.inner_tilt.w;
        d[14] = (inner_m.x + gyro * b.inner_tilt.w) * inv_t;
        d[15] = (inner_m.y - gyro * b.inner_tilt.z) * inv_t;
    }
    let s = b.support;
    let inv_h = 1.0 / P.housing_mass;
    d[16] = s.z;
    d[17] = s.w;
    d[18] = (outer_f.x - P.housing_damping * s.z - P.housing_stiffness * s.x) * inv_h;
    d[19] = (outer_f.y - P.housing_damping * s.w - P.housing_stiffness * s.y) * inv_h;
    var sensor = vec2<f32>(d[18], d[19]);
    for (var k = 0u; k < P.modes; k++) {
        let m = P.mode[k];
        let q = b.modes[k];
        let o = 20u + 4u * k;
        d[o] = q.z;
        d[o + 1u] = q.w;
        d[o + 2u] = m.gain * outer_f.x - m.damping * q.z - m.omega_sq * q.x;
        d[o + 3u] = m.gain * outer_f.y - m.damping * q.w - m.omega_sq * q.y;
        sensor += m.sensor * vec2<f32>(d[o + 2u], d[o + 3u]);
    }
    return BodiesRate(d, sensor);
}
