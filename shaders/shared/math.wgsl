// Arithmetic the model needs at f32 accuracy on any device. WGSL lets sin,
// cos and atan be as coarse as 2^-11 absolute or 4096 ulp; the ball azimuths
// and contact angles need an ulp or two, so they are computed here
// (Cody–Waite reduction and Cephes' minimax polynomials).
#define_import_path ballpass::math

const PI: f32 = 3.14159265358979;
const TWO_PI_HI: f32 = 6.28318548202514648;
// 2π − TWO_PI_HI
const TWO_PI_LO: f32 = -1.7484555314695172e-7;
const HALF_PI_A: f32 = 1.5703125;
const HALF_PI_B: f32 = 4.83751296997070312e-4;
const HALF_PI_C: f32 = 7.54978995489188216e-8;

// (sin x, cos x) for |x| up to a few thousand radians.
fn sin_cos(x: f32) -> vec2<f32> {
    let k = round(x * 0.636619772367581);
    let r = ((x - k * HALF_PI_A) - k * HALF_PI_B) - k * HALF_PI_C;
    let r_sq = r * r;
    let s = r + r * r_sq * (-1.6666654611e-1 + r_sq * (8.3321608736e-3 + r_sq * -1.9515295891e-4));
    let c = 1.0 - 0.5 * r_sq + r_sq * r_sq * (4.166664568298827e-2 + r_sq * (-1.388731625493765e-3 + r_sq * 2.443315711809948e-5));
    let q = i32(k) & 3;
    if q == 0 {
        return vec2<f32>(s, c);
    } else if q == 1 {
        return vec2<f32>(c, -s);
    } else if q == 2 {
        return vec2<f32>(-s, -c);
    }
    return vec2<f32>(-c, s);
}

fn sin_acc(x: f32) -> f32 {
    return sin_cos(x).x;
}

// atan(x), Cephes atanf: ~2 ulp.
fn atan_acc(x_in: f32) -> f32 {
    let sgn = sign(x_in);
    var x = abs(x_in);
    var y = 0.0;
    if x > 2.414213562373095 {
        y = 1.5707963267948966;
        x = -1.0 / x;
    } else if x > 0.4142135623730950 {
        y = 0.7853981633974483;
        x = (x - 1.0) / (x + 1.0);
    }
    let z = x * x;
    y = y + (((8.05374449538e-2 * z - 1.38776856032e-1) * z + 1.99777106478e-1) * z - 3.33329491539e-1) * z * x + x;
    return sgn * y;
}

fn atan2_acc(y: f32, x: f32) -> f32 {
    if x > 0.0 {
        return atan_acc(y / x);
    }
    if x < 0.0 {
        if y >= 0.0 {
            return atan_acc(y / x) + PI;
        }
        return atan_acc(y / x) - PI;
    }
    if y > 0.0 {
        return 0.5 * PI;
    }
    if y < 0.0 {
        return -0.5 * PI;
    }
    return 0.0;
}

// Wraps into [−π, π).
fn wrap_angle(a: f32) -> f32 {
    return a - TWO_PI_HI * floor((a + PI) / TWO_PI_HI);
}

// a + b as (s, e) with s + e exact: Fast2Sum on the larger magnitude first
// (twin: model::real::two_sum); `one` as in `kahan`.
fn two_sum(a: f32, b: f32, one: f32) -> vec2<f32> {
    let big = abs(a) >= abs(b);
    let x = select(b, a, big);
    let y = select(a, b, big);
    let s = x + y;
    return vec2<f32>(s, y - (s * one - x));
}

// A ball's lead over its pocket centre, θ − φ − pocket wrapped, with lo the
// part of θ − φ the two values miss (twin: model::real::pocket_lead). The
// heads are subtracted exactly, so δ keeps its own precision, not an ulp of
// angles near ±π.
fn pocket_lead(theta: f32, phi: f32, lo: f32, pocket: f32, one: f32) -> f32 {
    let a = two_sum(theta, -phi, one);
    let b = two_sum(a.x, -pocket, one);
    // k ∈ {−2, …, 1}: k·2π_hi and t − k·2π_hi are exact (Sterbenz).
    let k = floor((b.x + PI) / TWO_PI_HI);
    return (b.x - k * TWO_PI_HI) + (((a.y + b.y) + lo) - k * TWO_PI_LO);
}

// (e_θ, e_r) components of inertial (y, z) at azimuth with (sin, cos) = sc.
fn to_local(y: f32, z: f32, sc: vec2<f32>) -> vec2<f32> {
    return vec2<f32>(y * sc.y - z * sc.x, y * sc.x + z * sc.y);
}

// Inertial (y, z) of ball-frame (θ, r) components.
fn to_inertial(v: vec3<f32>, sc: vec2<f32>) -> vec2<f32> {
    return vec2<f32>(v.y * sc.y + v.z * sc.x, -v.y * sc.x + v.z * sc.y);
}

// Rotates v by the unit quaternion q = (w, x, y, z).
fn rotate(q: vec4<f32>, v: vec3<f32>) -> vec3<f32> {
    let u = q.yzw;
    let t = cross(u, v) * 2.0;
    return v + t * q.x + cross(u, t);
}

// Kahan's compensated y += incr with the error in c (true value y − c).
// `one` is 1.0 read from a uniform at run time: (t·one − y) cannot be
// simplified without knowing it, whereas a compiler allowed to reassociate
// (NIR, for one) folds a plain (t − y) − corr to zero.
fn kahan(yc: vec2<f32>, incr: f32, one: f32) -> vec2<f32> {
    let corr = incr - yc.y;
    let t = yc.x + corr;
    return vec2<f32>(t, (t * one - yc.x) - corr);
}

// Bits say NaN or ±∞ (a compiler may assume NaN away in comparisons).
fn not_finite(v: f32) -> bool {
    return (bitcast<u32>(v) & 0x7f800000u) == 0x7f800000u;
}
