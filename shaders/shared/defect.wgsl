// Twin of src/model/defect.rs: contacts of a ball whose nominal contact lies
// over a pit, on a race (concave outer, convex inner) or on the ball itself.
#define_import_path ballpass::defect

#import ballpass::math::sin_cos

struct PitPoint {
    valid: bool,
    overlap: f32,
    dir_n: f32,
    dir_t: f32,
    slope: f32,
}

struct PitContacts {
    inside: bool,
    low: PitPoint,
    high: PitPoint,
    bottom: PitPoint,
    low_overlap: f32,
    high_overlap: f32,
}

fn no_point() -> PitPoint {
    return PitPoint(false, 0.0, 0.0, 0.0, 0.0);
}

fn race_ray(delta: f32, d_b: f32, r_b: f32, psi: f32, concave: bool) -> PitPoint {
    let sc = sin_cos(psi);
    let s = sc.x;
    let c = sc.y;
    let q = d_b * d_b * s * s;
    let disc = r_b * r_b - q;
    if disc < 0.0 {
        return no_point();
    }
    let root = sqrt(disc);
    let half = sin_cos(psi * 0.5).x;
    let chord = 2.0 * d_b * half * half;
    var overlap = delta + chord - q / (r_b + root);
    var rho_cos_minus_d = -d_b * s * s - root * c;
    var rho_sin = (d_b * c - root) * s;
    var slope = d_b * s;
    if concave {
        overlap = delta - chord - q / (r_b + root);
        rho_cos_minus_d = -d_b * s * s + root * c;
        rho_sin = (d_b * c + root) * s;
        slope = -d_b * s;
    }
    let fn_ = -rho_cos_minus_d / r_b;
    let ft = -rho_sin / r_b;
    var dir_n = -fn_;
    if concave {
        dir_n = fn_;
    }
    slope = slope - d_b * d_b * s * c / root;
    return PitPoint(true, overlap, dir_n, ft, slope);
}

fn ball_ray(delta: f32, d_b: f32, r_b: f32, phi: f32, concave_race: bool) -> PitPoint {
    let half = sin_cos(phi * 0.5).x;
    let k = 4.0 * d_b * r_b * half * half;
    let sc = sin_cos(phi);
    var overlap = 0.0;
    var root = 0.0;
    if concave_race {
        let a = d_b + r_b;
        root = sqrt(max(a * a - k, 0.0));
        overlap = delta - k / (a + root);
    } else {
        let a = d_b - r_b;
        root = sqrt(a * a + k);
        overlap = delta - k / (root + a);
    }
    let slope = -d_b * r_b * sc.x / root;
    return PitPoint(true, overlap, -sc.y, -sc.x, slope);
}

fn centre_distance(delta: f32, r_b: f32, r_race: f32, concave: bool) -> f32 {
    if concave {
        return r_race - r_b + delta;
    }
    return r_race + r_b - delta;
}

// surface: 0 race, 1 ball. `concave`: the outer race.
fn pit_contacts(on_ball: bool, concave: bool, delta: f32, r_b: f32, r_race: f32, centre: f32, half_width: f32, depth: f32, point_mass: bool) -> PitContacts {
    var out: PitContacts;
    out.inside = false;
    out.low = no_point();
    out.high = no_point();
    out.bottom = no_point();
    let lo = centre - half_width;
    let hi = centre + half_width;
    if !(lo < 0.0 && hi > 0.0) {
        return out;
    }
    out.inside = true;
    let bottom_overlap = delta - depth;
    if bottom_overlap > 0.0 {
        out.bottom = PitPoint(true, bottom_overlap, -1.0, 0.0, 0.0);
    }
    if point_mass {
        out.low_overlap = -depth;
        out.high_overlap = -depth;
        return out;
    }
    let d_b = centre_distance(delta, r_b, r_race, concave);
    var low: PitPoint;
    var high: PitPoint;
    if on_ball {
        low = ball_ray(delta, d_b, r_b, lo, concave);
        high = ball_ray(delta, d_b, r_b, hi, concave);
    } else {
        low = race_ray(delta, d_b, r_b, lo, concave);
        high = race_ray(delta, d_b, r_b, hi, concave);
    }
    out.low_overlap = select(-r_b, low.overlap, low.valid);
    out.high_overlap = select(-r_b, high.overlap, high.valid);
    if low.valid && low.overlap > 0.0 {
        out.low = low;
    }
    if high.valid && high.overlap > 0.0 {
        out.high = high;
    }
    return out;
}
