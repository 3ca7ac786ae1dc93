//! Floating-point work of one ball per RK4 step, counted, not written: the
//! model runs in `counted::Counted` (the derivative evaluations and the RK4
//! update the CPU f64 path runs, on the same values) and every +, −, ×, ÷,
//! comparison (min, max, abs, clamp) and rounding counts one flop; square
//! roots and transcendental functions are counted apart. The bodies' work
//! (cage, inner race, housing), shared by the balls, is divided among them:
//! flops per ball-step × ball-steps per second is the whole bearing's rate.
//! `ensemble::cost` takes the census on real cases.
//!
//! The WGSL kernel's work differs from this count: math.wgsl evaluates
//! sin_cos by a range reduction and two polynomials (≈ 28 flops) and atan by
//! Cephes' reduction and polynomial (≈ 18), each counted here as one
//! transcendental (exp and tanh stay the device's built-ins); its compiler
//! may contract a·b + c into one FMA (two flops here, one instruction there);
//! and its time stepping keeps compensated (Kahan) sums of the f32 state, a
//! few flops per variable that the f64 RK4 has not.
//! GFLOP/s figures are therefore rates of the model's counted arithmetic,
//! not of the instructions a device issued.

use std::collections::BTreeMap;

use super::counted::{Counts, Op};

/// Work per ball-step: mean counts over the steps a census sampled, divided
/// by the balls.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct BallStepCost {
    pub strips: usize,
    pub flops: f64,
    pub sqrts: f64,
    pub transcendentals: f64,
    /// Each kind of operation (`counted::Op::name`) per ball-step.
    pub by_op: BTreeMap<&'static str, f64>,
    /// Steps the mean is over.
    pub steps: u64,
}

impl BallStepCost {
    /// From the counts of `steps` RK4 steps of a bearing of `balls` balls.
    pub fn from_counts(c: &Counts, steps: u64, balls: usize, strips: usize) -> Self {
        let per = |n: u64| n as f64 / (steps as f64 * balls as f64);
        Self {
            strips,
            flops: per(c.flops()),
            sqrts: per(c.sqrts()),
            transcendentals: per(c.transcendentals()),
            by_op: Op::ALL.iter().map(|&o| (o.name(), per(c.get(o)))).filter(|&(_, n)| n > 0.0).collect(),
            steps,
        }
    }

    pub fn op(&self, name: &str) -> f64 {
        self.by_op.get(name).copied().unwrap_or(0.0)
    }
}
