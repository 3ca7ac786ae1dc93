//! Floating-point work of one ball per RK4 step, counted operation by
//! operation from the code of `contact`, `cage` and `dynamics` (+, −, ×, ÷
//! and comparisons each one flop; square roots and transcendental functions
//! counted apart). The count is for a ball not touching its pocket, the
//! steady state of a healthy bearing; a pocket contact adds about 120 flops.

/// Per contact: geometry (36), normal force (17), traction set-up (18),
/// accumulation (6), and 71 per strip.
pub const CONTACT_FIXED: u64 = 36 + 17 + 18 + 6;
pub const PER_STRIP: u64 = 71;
/// Frames (26), pocket test (49), sums and accelerations (31), reactions
/// to inertial axes and their reduction (26).
pub const BALL_FIXED: u64 = 26 + 49 + 31 + 26;
/// RK4 stages and update for the 9 state variables of a ball.
pub const RK4_UPDATE: u64 = 9 * 12;

/// Flops of one derivative evaluation of one ball.
pub const fn flops_per_ball_evaluation(strips: u64) -> u64 {
    BALL_FIXED + 2 * (CONTACT_FIXED + PER_STRIP * strips)
}

/// Flops of one RK4 step of one ball (four evaluations and the update).
pub const fn flops_per_ball_step(strips: u64) -> u64 {
    4 * flops_per_ball_evaluation(strips) + RK4_UPDATE
}

/// Square roots per ball-step: 3 per contact plus 1 per strip, 1 for the pocket.
pub const fn sqrts_per_ball_step(strips: u64) -> u64 {
    4 * (2 * (3 + strips) + 1)
}

/// sin/cos pairs and arctangents per ball-step.
pub const fn transcendentals_per_ball_step() -> u64 {
    // θ, the pocket offset, and per contact the strip start and step angles; one atan per contact.
    4 * (1 + 1 + 2 * 2 + 2)
}

#[cfg(test)]
mod tests {
    #[test]
    fn table1_count() {
        // 11 strips: about 7.5 kflop per ball-step.
        let f = super::flops_per_ball_step(11);
        assert!((7000..8000).contains(&f), "{f}");
    }
}
