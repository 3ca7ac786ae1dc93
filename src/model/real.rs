//! The scalar the model is written in: f64 for the reference, f32 for the
//! CPU twin of the shaders. One generic implementation, two precisions.

use nalgebra::RealField;

pub trait Real: RealField + Copy + Send + Sync + std::fmt::Debug + 'static {
    /// Converts a constant (rounding to nearest for f32).
    fn c(x: f64) -> Self;
    fn to_f64(self) -> f64;
    /// The functions the shaders compute themselves (`shaders/shared/math.wgsl`)
    /// rather than take from WGSL's built-ins. Here the standard library's;
    /// f32 overrides them with a port of math.wgsl, so that the CPU twin of the
    /// kernels computes what they compute.
    #[inline(always)]
    fn sin_cos_acc(self) -> (Self, Self) {
        self.sin_cos()
    }
    #[inline(always)]
    fn sin_acc(self) -> Self {
        self.sin()
    }
    #[inline(always)]
    fn cos_acc(self) -> Self {
        self.cos()
    }
    #[inline(always)]
    fn atan_acc(self) -> Self {
        self.atan()
    }
    /// atan2(self, x).
    #[inline(always)]
    fn atan2_acc(self, x: Self) -> Self {
        self.atan2(x)
    }
    /// asin of a small ratio (the shaders: atan2(x, √(1 − x²))).
    #[inline(always)]
    fn asin_acc(self) -> Self {
        self.asin()
    }
    /// A ball's lead over its pocket centre, θ − φ_c − `pocket` wrapped, `lo`
    /// the part of θ − φ_c the two values miss. Plain here: an unwrapped f64
    /// angle's ulp is 10⁻¹⁴ rad, and the reference stays bit for bit what it
    /// was (a chaotic run, a spall at speed, amplifies any last-bit change).
    /// f32 forms it compensated (`pocket_lead`), as the kernels do.
    #[inline(always)]
    fn pocket_lead(theta: Self, phi: Self, lo: Self, pocket: Self) -> Self {
        wrap_angle(theta - phi - pocket) + lo
    }
    /// 2π as a head and the tail it misses (the f32 kernels' split; f64 keeps no tail).
    #[inline(always)]
    fn two_pi_hi_lo() -> (Self, Self) {
        let hi = Self::c(std::f64::consts::TAU);
        (hi, Self::c(std::f64::consts::TAU - hi.to_f64()))
    }
}

impl Real for f64 {
    #[inline(always)]
    fn c(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
}

impl Real for f32 {
    #[inline(always)]
    fn c(x: f64) -> Self {
        x as f32
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self as f64
    }
    #[inline(always)]
    fn sin_cos_acc(self) -> (Self, Self) {
        wgsl::sin_cos(self)
    }
    #[inline(always)]
    fn sin_acc(self) -> Self {
        wgsl::sin_cos(self).0
    }
    #[inline(always)]
    fn cos_acc(self) -> Self {
        wgsl::sin_cos(self).1
    }
    #[inline(always)]
    fn atan_acc(self) -> Self {
        wgsl::atan(self)
    }
    #[inline(always)]
    fn atan2_acc(self, x: Self) -> Self {
        wgsl::atan2(self, x)
    }
    #[inline(always)]
    fn asin_acc(self) -> Self {
        wgsl::atan2(self, (1.0 - self * self).sqrt())
    }
    #[inline(always)]
    fn pocket_lead(theta: Self, phi: Self, lo: Self, pocket: Self) -> Self {
        pocket_lead(theta, phi, lo, pocket)
    }
}

/// `shaders/shared/math.wgsl` in Rust: the same constants (WGSL's abstract
/// literals are f64, rounded once to f32), the same operations in the same order.
pub mod wgsl {
    /// A WGSL literal as the shader sees it.
    const fn f(x: f64) -> f32 {
        x as f32
    }
    pub const PI: f32 = f(3.14159265358979);
    pub const TWO_PI_HI: f32 = f(6.28318548202514648);
    pub const TWO_PI_LO: f32 = f(-1.7484555314695172e-7);
    const HALF_PI_A: f32 = f(1.5703125);
    const HALF_PI_B: f32 = f(4.83751296997070312e-4);
    const HALF_PI_C: f32 = f(7.54978995489188216e-8);
    const TWO_OVER_PI: f32 = f(0.636619772367581);
    const S1: f32 = f(-1.6666654611e-1);
    const S2: f32 = f(8.3321608736e-3);
    const S3: f32 = f(-1.9515295891e-4);
    const C1: f32 = f(4.166664568298827e-2);
    const C2: f32 = f(-1.388731625493765e-3);
    const C3: f32 = f(2.443315711809948e-5);
    const T1: f32 = f(8.05374449538e-2);
    const T2: f32 = f(1.38776856032e-1);
    const T3: f32 = f(1.99777106478e-1);
    const T4: f32 = f(3.33329491539e-1);
    const TAN_3PI_8: f32 = f(2.414213562373095);
    const TAN_PI_8: f32 = f(0.4142135623730950);
    const HALF_PI: f32 = f(1.5707963267948966);
    const QUARTER_PI: f32 = f(0.7853981633974483);

    /// (sin x, cos x): Cody–Waite reduction by π/2 in three parts, Cephes' polynomials.
    #[inline(always)]
    pub fn sin_cos(x: f32) -> (f32, f32) {
        // WGSL's round() takes ties to even.
        let k = (x * TWO_OVER_PI).round_ties_even();
        let r = ((x - k * HALF_PI_A) - k * HALF_PI_B) - k * HALF_PI_C;
        let r_sq = r * r;
        let s = r + r * r_sq * (S1 + r_sq * (S2 + r_sq * S3));
        let c = 1.0 - 0.5 * r_sq + r_sq * r_sq * (C1 + r_sq * (C2 + r_sq * C3));
        match (k as i32) & 3 {
            0 => (s, c),
            1 => (c, -s),
            2 => (-s, -c),
            _ => (-c, s),
        }
    }

    /// Cephes atanf.
    #[inline(always)]
    pub fn atan(x_in: f32) -> f32 {
        // WGSL's sign(): 0 at 0.
        let sgn = if x_in > 0.0 { 1.0 } else if x_in < 0.0 { -1.0 } else { 0.0 };
        let mut x = x_in.abs();
        let mut y = 0.0;
        if x > TAN_3PI_8 {
            y = HALF_PI;
            x = -1.0 / x;
        } else if x > TAN_PI_8 {
            y = QUARTER_PI;
            x = (x - 1.0) / (x + 1.0);
        }
        let z = x * x;
        y = y + (((T1 * z - T2) * z + T3) * z - T4) * z * x + x;
        sgn * y
    }

    #[inline(always)]
    pub fn atan2(y: f32, x: f32) -> f32 {
        if x > 0.0 {
            return atan(y / x);
        }
        if x < 0.0 {
            if y >= 0.0 {
                return atan(y / x) + PI;
            }
            return atan(y / x) - PI;
        }
        if y > 0.0 {
            return 0.5 * PI;
        }
        if y < 0.0 {
            return -0.5 * PI;
        }
        0.0
    }
}

pub type Vec3<T> = nalgebra::Vector3<T>;

/// Wraps an angle into [−π, π) (math.wgsl's formula, with 2π's head).
#[inline(always)]
pub fn wrap_angle<T: Real>(a: T) -> T {
    let two_pi = T::two_pi_hi_lo().0;
    a - two_pi * ((a + T::pi()) / two_pi).floor()
}

/// a + b as s + e exactly (Fast2Sum on the larger magnitude first; the
/// shaders' `two_sum` in the same operations).
#[inline(always)]
pub fn two_sum<T: Real>(a: T, b: T) -> (T, T) {
    let (x, y) = if a.abs() >= b.abs() { (a, b) } else { (b, a) };
    let s = x + y;
    (s, y - (s - x))
}

/// A ball's lead over its pocket centre, δ = θ − φ_c − jΔ wrapped into
/// [−π, π), with `lo` the part of θ − φ_c below the two values given (the
/// kernels' Kahan compensations and stage increments): math.wgsl's `pocket_lead`. The heads
/// are subtracted exactly and the tails added at the end, so that δ, small,
/// keeps its own precision rather than the ulp of angles near ±π.
#[inline(always)]
pub fn pocket_lead<T: Real>(theta: T, phi: T, lo: T, pocket: T) -> T {
    let (hi2, lo2) = T::two_pi_hi_lo();
    let (s, e1) = two_sum(theta, -phi);
    let (t, e2) = two_sum(s, -pocket);
    // k ∈ {−2, …, 1} for wrapped angles: k·2π_hi and t − k·2π_hi are exact (Sterbenz).
    let k = ((t + T::pi()) / hi2).floor();
    (t - k * hi2) + (((e1 + e2) + lo) - k * lo2)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The port keeps math.wgsl's promise (an ulp or two) against f64, over
    /// the wrapped angles and a few turns beyond.
    #[test]
    fn the_wgsl_port_is_accurate_to_an_ulp_or_two() {
        let ulp = |x: f64| (f32::from_bits((x as f32).abs().to_bits() + 1) - (x as f32).abs()) as f64;
        let (mut worst_s, mut worst_t) = (0f64, 0f64);
        for i in 0..20001 {
            let x = -20.0 + 40.0 * i as f64 / 20000.0;
            let (s, c) = (x as f32).sin_cos_acc();
            let xf = (x as f32) as f64;
            worst_s = worst_s.max((s as f64 - xf.sin()).abs() / ulp(1.0)).max((c as f64 - xf.cos()).abs() / ulp(1.0));
            let t = (x as f32).atan_acc() as f64;
            worst_t = worst_t.max((t - xf.atan()).abs() / ulp(xf.atan()));
        }
        assert!(worst_s < 2.0 && worst_t < 3.0, "sin/cos {worst_s} ulp of 1, atan {worst_t} ulp");
        // The compensated lead of two angles near ±π against f64.
        let (th, ph) = (3.1415f64 + 1e-8, -3.1414f64);
        let lead = f32::pocket_lead(th as f32, ph as f32, (th - (th as f32) as f64 - (ph - (ph as f32) as f64)) as f32, 0.0);
        let exact = th - ph - std::f64::consts::TAU;
        // Within an ulp of δ (3·10⁻¹¹ rad); the plain f32 difference misses by up to 2.4·10⁻⁷.
        assert!((lead as f64 - exact).abs() < 6e-11, "{lead} vs {exact}");
    }
}
