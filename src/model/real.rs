//! The scalar the model is written in: f64 for the reference, f32 for the
//! CPU twin of the shaders. One generic implementation, two precisions.

use nalgebra::RealField;

pub trait Real: RealField + Copy + Send + Sync + std::fmt::Debug + 'static {
    /// Converts a constant (rounding to nearest for f32).
    fn c(x: f64) -> Self;
    fn to_f64(self) -> f64;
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
}

pub type Vec3<T> = nalgebra::Vector3<T>;

/// Wraps an angle into [−π, π).
#[inline(always)]
pub fn wrap_angle<T: Real>(a: T) -> T {
    let two_pi = T::two_pi();
    a - two_pi * ((a + T::pi()) / two_pi).floor()
}
