// Twin of src/model/contact.rs: ball/raceway Hertz contact with damping and
// traction over strips across the contact ellipse (docs/model.md §3–4, §12).
#define_import_path ballpass::contact

#import ballpass::layout::GpuRace
#import ballpass::bindings::P
#import ballpass::math::sin_cos
#import ballpass::traction::mu_over_u_sq
#import ballpass::defect::PitContacts

struct BallMotion {
    x: f32,
    dr: f32,
    velocity: vec3<f32>,
    omega: vec3<f32>,
    radius_offset: f32,
}

struct RaceMotion {
    displacement: vec3<f32>,
    velocity: vec3<f32>,
    spin: f32,
    // What traction sees of the race surface beyond velocity and spin.
    surface_velocity: vec3<f32>,
    // Waviness and roughness of race and ball at this contact: adds to δ.
    profile: f32,
}

struct ContactGeometry {
    r_bc: vec3<f32>,
    distance: f32,
    deflection: f32,
    normal: vec3<f32>,
    across: vec3<f32>,
    angle_tan: f32,
    centre_offset: vec3<f32>,
}

struct ContactForce {
    force: vec3<f32>,
    moment: vec3<f32>,
    load: f32,
    angle_tan: f32,
    deflection: f32,
}

fn geometry(race: GpuRace, ball: BallMotion, rm: RaceMotion) -> ContactGeometry {
    let pitch_radius = P.pitch_radius;
    let u = rm.displacement;
    let a = pitch_radius + ball.dr - u.z;
    let ut = u.y;
    let rho = sqrt(a * a + ut * ut);
    let radial = (ball.dr - u.z - race.groove_offset_r) + ut * ut / (rho + a);
    let axial = ball.x - u.x - race.groove_offset_x;
    let n_rho = vec3<f32>(0.0, -ut / rho, a / rho);
    let r_bc = vec3<f32>(axial, 0.0, 0.0) + n_rho * radial;
    let distance = sqrt(axial * axial + radial * radial);
    let ex = axial / distance;
    let er = radial / distance;
    var g: ContactGeometry;
    g.r_bc = r_bc;
    g.distance = distance;
    g.deflection = distance - (race.free_distance - ball.radius_offset) + rm.profile;
    g.normal = r_bc / distance;
    g.across = vec3<f32>(-er, 0.0, 0.0) + n_rho * ex;
    g.angle_tan = axial / radial;
    g.centre_offset = vec3<f32>(ball.x - u.x, -ut, a);
    return g;
}

fn no_force(angle: f32, deflection: f32) -> ContactForce {
    return ContactForce(vec3<f32>(0.0), vec3<f32>(0.0), 0.0, angle, deflection);
}

struct Traction {
    force: vec3<f32>,
    moment: vec3<f32>,
}

// Traction of any contact at its own point and normal (twin of
// contact::traction_at): strips on an arc of radius `radius` about `origin`
// (relative to the ball centre) through origin + radius · normal, along `across`.
fn traction_at(ball: BallMotion, rm: RaceMotion, centre: vec3<f32>, origin: vec3<f32>, radius: f32, normal: vec3<f32>, across: vec3<f32>, load: f32, semi_major: f32) -> Traction {
    let fd = radius;
    let c = centre;
    let race_at_ball = rm.velocity + rm.surface_velocity + vec3<f32>(0.0, rm.spin * c.z, -rm.spin * c.y);
    let u_zero = race_at_ball - ball.velocity;
    let w = vec3<f32>(-rm.spin, 0.0, 0.0) - ball.omega;
    let groove = origin;
    let n = P.strips;
    let kind = P.traction_kind;
    var tc = P.traction;
    var dpsi = 0.0;
    if n > 1u {
        dpsi = semi_major * (P.strip_position[1] - P.strip_position[0]) / fd;
    }
    let sc_first = sin_cos(semi_major * P.strip_position[0] / fd);
    let scd = sin_cos(dpsi);
    var sk = sc_first.x;
    var ck = sc_first.y;
    var force = vec3<f32>(0.0);
    var moment = vec3<f32>(0.0);
    for (var k = 0u; k < n; k++) {
        let m = normal * ck + across * sk;
        let d = groove + m * fd;
        let uu = u_zero + cross(w, d);
        let ut = uu - m * dot(uu, m);
        let fk = ut * (mu_over_u_sq(kind, tc[0], tc[1], tc[2], tc[3], tc[4], dot(ut, ut)) * load * P.strip_weight[k]);
        force += fk;
        moment += cross(d, fk);
        let sn = sk * scd.y + ck * scd.x;
        ck = ck * scd.y - sk * scd.x;
        sk = sn;
    }
    return Traction(force, moment);
}

fn traction(race: GpuRace, ball: BallMotion, rm: RaceMotion, g: ContactGeometry, load: f32, semi_major: f32) -> Traction {
    return traction_at(ball, rm, g.centre_offset, -g.r_bc, race.groove_radius, g.normal, g.across, load, semi_major);
}

// Twin of model::hertz_fit::HertzFit::at: (K, axis coefficient) at the
// running contact angle (cos α) for a ball `radius_offset` above nominal.
fn hertz_at(race: GpuRace, cos_a_in: f32, radius_offset: f32) -> vec2<f32> {
    let c = max(cos_a_in, 0.258819045102520762);
    let x = (c - race.fit_centre) * race.fit_inv_half;
    var k = race.stiffness_fit[4];
    var a = race.axis_fit[4];
    for (var i = 3; i >= 0; i--) {
        k = k * x + race.stiffness_fit[i];
        a = a * x + race.axis_fit[i];
    }
    let r = radius_offset;
    let ks = 1.0 + r * (race.stiffness_size[0] + r * (race.stiffness_size[1] + r * race.stiffness_size[2]));
    let as_ = 1.0 + r * (race.axis_size[0] + r * (race.axis_size[1] + r * race.axis_size[2]));
    return vec2<f32>(k * ks, a * as_);
}

// Twin of HertzFit::stiffness_slope: dK/d(cos α).
fn hertz_slope(race: GpuRace, cos_a: f32, radius_offset: f32) -> f32 {
    if cos_a < 0.258819045102520762 {
        return 0.0;
    }
    let x = (cos_a - race.fit_centre) * race.fit_inv_half;
    var d = race.stiffness_fit[4] * 4.0;
    for (var i = 3; i >= 1; i--) {
        d = d * x + race.stiffness_fit[i] * f32(i);
    }
    let r = radius_offset;
    let ks = 1.0 + r * (race.stiffness_size[0] + r * (race.stiffness_size[1] + r * race.stiffness_size[2]));
    return d * race.fit_inv_half * ks;
}

// Twin of contact::angle_force: −(2/5) (dK/dcos α) d25 ∇cos α.
fn angle_force(race: GpuRace, ball: BallMotion, g: ContactGeometry, d25: f32) -> vec3<f32> {
    let slope = hertz_slope(race, abs(g.normal.z), ball.radius_offset);
    var gradient = g.normal.x / g.distance;
    if g.normal.z < 0.0 {
        gradient = -gradient;
    }
    return g.across * (-0.4 * slope * d25 * gradient);
}

fn force(race: GpuRace, ball: BallMotion, rm: RaceMotion, g: ContactGeometry) -> ContactForce {
    let deflection = g.deflection;
    if deflection <= 0.0 {
        return no_force(g.angle_tan, deflection);
    }
    let rate = dot(g.normal, ball.velocity - rm.velocity);
    let sqrt_d = sqrt(deflection);
    let ka = hertz_at(race, abs(g.normal.z), ball.radius_offset);
    let load = max(ka.x * deflection * sqrt_d + race.damping * rate, 0.0);
    var f = g.normal * (-load) + angle_force(race, ball, g, deflection * deflection * sqrt_d);
    var m = vec3<f32>(0.0);
    if load > 0.0 {
        let t = traction(race, ball, rm, g, load, ka.y * sqrt_d);
        f += t.force;
        m += t.moment;
    }
    return ContactForce(f, m, load, g.angle_tan, deflection);
}

struct PittedForce {
    f: ContactForce,
    low: f32,
    high: f32,
    bottom: f32,
}

// Twin of contact::pitted_force (without its power account): each point at
// its own normal and contact point, damping on its own approach velocity,
// traction over its own ellipse. `bottom`: (K_b/K, a_b/a, groove radius).
fn pitted_force(race: GpuRace, ball: BallMotion, rm: RaceMotion, g: ContactGeometry, pit: PitContacts, tangent: vec3<f32>, bottom: vec3<f32>, material_edges: bool) -> PittedForce {
    var f = vec3<f32>(0.0);
    var m = vec3<f32>(0.0);
    var total = 0.0;
    var loads = array<f32, 3>(0.0, 0.0, 0.0);
    var pts = array<ballpass::defect::PitPoint, 3>(pit.low, pit.high, pit.bottom);
    let c = g.centre_offset;
    // K and the axis coefficient at the running contact angle, as the raceway's.
    let ka = hertz_at(race, abs(g.normal.z), ball.radius_offset);
    for (var i = 0u; i < 3u; i++) {
        let pt = pts[i];
        if !pt.valid {
            continue;
        }
        let is_bottom = i == 2u;
        let dir = g.normal * pt.dir_n + tangent * pt.dir_t;
        let scale = length(dir);
        let normal = -dir / scale;
        var arm = g.normal * pt.arm_n + tangent * pt.arm_t;
        if material_edges {
            arm = normal * sqrt(pt.arm_n * pt.arm_n + pt.arm_t * pt.arm_t);
        }
        var ratio = 1.0;
        if is_bottom {
            ratio = bottom.x;
        }
        let stiffness = ka.x * ratio;
        let ov = pt.overlap;
        let hertz = stiffness * ov * sqrt(ov);
        let elastic = hertz * scale;
        let angle = angle_force(race, ball, g, ratio * ov * ov * sqrt(ov));
        let v_ball = ball.velocity + cross(ball.omega, arm);
        var v_race = rm.velocity;
        if material_edges && !is_bottom {
            let r = c + arm;
            v_race = rm.velocity + rm.surface_velocity + vec3<f32>(0.0, rm.spin * r.z, -rm.spin * r.y);
        }
        let rate = dot(normal, v_ball - v_race);
        let q = max(elastic + race.damping * rate, 0.0);
        let fn_ = normal * (-q);
        f += fn_ + angle;
        m += cross(arm, fn_);
        total += q;
        loads[i] = q;
        if q > 0.0 {
            var axis = 1.0;
            var radius = race.groove_radius;
            if is_bottom {
                axis = bottom.y;
                radius = bottom.z;
            }
            let semi_major = axis * ka.y * pow(q / ka.x, 1.0 / 3.0);
            let across = g.across - normal * dot(normal, g.across);
            let t = traction_at(ball, rm, c, arm - normal * radius, radius, normal, across, q, semi_major);
            f += t.force;
            m += t.moment;
        }
    }
    return PittedForce(ContactForce(f, m, total, g.angle_tan, g.deflection), loads[0], loads[1], loads[2]);
}
