use super::System;
use crate::model::Real;

/// Classical fourth-order Runge–Kutta with preallocated stages.
#[derive(Clone, Debug)]
pub struct Rk4<T> {
    k1: Vec<T>,
    k2: Vec<T>,
    k3: Vec<T>,
    k4: Vec<T>,
    tmp: Vec<T>,
}

impl<T: Real> Rk4<T> {
    pub fn new(n: usize) -> Self {
        let z = vec![T::zero(); n];
        Self { k1: z.clone(), k2: z.clone(), k3: z.clone(), k4: z.clone(), tmp: z }
    }

    /// The derivative at the start of the last step.
    pub fn k1(&self) -> &[T] {
        &self.k1
    }

    /// Advances y from t to t + h.
    pub fn step(&mut self, sys: &mut impl System<T>, t: T, h: T, y: &mut [T]) {
        let half = h * T::c(0.5);
        let n = y.len();
        sys.rhs(t, y, &mut self.k1, true);
        for i in 0..n {
            self.tmp[i] = y[i] + half * self.k1[i];
        }
        sys.rhs(t + half, &self.tmp, &mut self.k2, false);
        for i in 0..n {
            self.tmp[i] = y[i] + half * self.k2[i];
        }
        sys.rhs(t + half, &self.tmp, &mut self.k3, false);
        for i in 0..n {
            self.tmp[i] = y[i] + h * self.k3[i];
        }
        sys.rhs(t + h, &self.tmp, &mut self.k4, false);
        let sixth = h / T::c(6.0);
        for i in 0..n {
            y[i] += sixth * (self.k1[i] + T::c(2.0) * (self.k2[i] + self.k3[i]) + self.k4[i]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fourth_order_on_harmonic_oscillator() {
        // y'' = −y from (1, 0): error after t = 1 scales as h⁴.
        let err = |h: f64| {
            let mut rk = Rk4::new(2);
            let mut y = [1.0, 0.0];
            let mut f = |_t: f64, y: &[f64], d: &mut [f64], _: bool| {
                d[0] = y[1];
                d[1] = -y[0];
            };
            let n = (1.0 / h).round() as usize;
            for i in 0..n {
                rk.step(&mut f, i as f64 * h, h, &mut y);
            }
            (y[0] - 1f64.cos()).abs()
        };
        let ratio = err(0.02) / err(0.01);
        assert!((ratio - 16.0).abs() < 1.0, "ratio {ratio}");
    }
}
