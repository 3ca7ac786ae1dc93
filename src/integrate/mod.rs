//! Time integration: fixed-step RK4 (the twin of the shader's scheme) and
//! adaptive Runge–Kutta–Fehlberg 4(5) for the f64 reference.

mod rk4;
mod rkf45;

pub use rk4::Rk4;
pub use rkf45::{Rkf45, StepReport};

/// A right-hand side dy/dt = f(t, y). `first` marks the evaluation at the
/// start of a step (RK4's k1), where outputs are sampled.
pub trait System<T> {
    fn rhs(&mut self, t: T, y: &[T], dy: &mut [T], first: bool);
}

impl<T, F: FnMut(T, &[T], &mut [T], bool)> System<T> for F {
    fn rhs(&mut self, t: T, y: &[T], dy: &mut [T], first: bool) {
        self(t, y, dy, first)
    }
}
