//! The one definition of everything the GPU ensemble keeps in buffers:
//! per-variant parameters, ball and body state, run controls, impact
//! records. `shaders/shared/layout.wgsl` mirrors these structs field by
//! field; `tests/gpu_layout.rs` checks every offset against naga's layouter.
//!
//! Only 4-byte scalars and arrays of them, so that the C layout and WGSL's
//! storage layout coincide without padding rules.

use bytemuck::{Pod, Zeroable};


pub const MAX_BALLS: usize = 64;
pub const MAX_STRIPS: usize = 32;
pub const MAX_DEFECTS: usize = 4;
pub const HERTZ_TERMS: usize = crate::model::hertz_fit::TERMS;
pub const MAX_MODES: usize = crate::config::MAX_HOUSING_MODES;
pub const MAX_WAVES: usize = crate::config::MAX_WAVINESS_ORDERS;
/// Per ball: the variables of `model::state::ball`, then the attitude quaternion.
pub const BALL_VARS: usize = crate::model::state::BALL_STRIDE + 4;
/// Index of the quaternion's first component among a ball's variables.
pub const BALL_QUAT: usize = crate::model::state::BALL_STRIDE;
/// The bodies of `model::state` (cage, inner race, housing, then room for
/// every flexible housing mode: `BODIES_MAX` values in its order), then the
/// shaft angle.
pub const BODY_VARS: usize = crate::model::state::BODIES_MAX + 1;
/// Index of the shaft angle among the body variables.
pub const SHAFT_ANGLE: usize = crate::model::state::BODIES_MAX;
/// Index of the first flexible mode's q_y.
pub const BODY_MODES: usize = crate::model::state::BODIES_LEN;
/// Offsets of the bodies among the body variables.
pub const BODY_CAGE: usize = 0;
pub const BODY_INNER: usize = crate::model::state::CAGE_LEN;
pub const BODY_HOUSING: usize = crate::model::state::CAGE_LEN + crate::model::state::INNER_LEN;
/// Invocations per workgroup.
pub const WORKGROUP: usize = 64;

/// "Not yet" in the u32 step and race fields (an impact not yet seen, a
/// crossing without a closed impact).
pub const UNSET: u32 = u32::MAX;
/// Divergence codes in `GpuBodies::fail_var`: ball j's variable k is
/// j · FAIL_BALL_STRIDE + k, body variable k is FAIL_BODIES + k.
pub const FAIL_BALL_STRIDE: usize = 16;
pub const FAIL_BODIES: usize = 1024;
/// Slots of the polyphase filter one lane of the kernel holds (step.wgsl's `acc_fir`): a variant
/// with `lanes` lanes carries at most `FIR_SLOTS_PER_LANE · lanes` outputs in flight.
pub const FIR_SLOTS_PER_LANE: usize = 8;
const _: () = assert!(BALL_VARS <= FAIL_BALL_STRIDE && MAX_BALLS * FAIL_BALL_STRIDE <= FAIL_BODIES);

/// The variable a divergence code names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FailedVariable {
    /// Ball `ball` (from 0), its state variable `var` (< BALL_VARS).
    Ball { ball: usize, var: usize },
    /// Body state variable `var` (< BODY_VARS).
    Body(usize),
}

impl FailedVariable {
    pub fn code(self) -> u32 {
        match self {
            Self::Ball { ball, var } => (ball * FAIL_BALL_STRIDE + var) as u32,
            Self::Body(var) => (FAIL_BODIES + var) as u32,
        }
    }

    pub fn from_code(code: u32) -> Self {
        let c = code as usize;
        if c >= FAIL_BODIES {
            Self::Body(c - FAIL_BODIES)
        } else {
            Self::Ball { ball: c / FAIL_BALL_STRIDE, var: c % FAIL_BALL_STRIDE }
        }
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct GpuRace {
    pub groove_offset_r: f32,
    pub groove_offset_x: f32,
    pub groove_radius: f32,
    pub free_distance: f32,
    pub stiffness: f32,
    pub axis_coefficient: f32,
    pub damping: f32,
    pub pad: f32,
    /// `model::hertz_fit::HertzFit`: K and the axis coefficient as
    /// polynomials in the running cos α, and their ball-size sensitivity.
    pub stiffness_fit: [f32; HERTZ_TERMS],
    pub axis_fit: [f32; HERTZ_TERMS],
    pub fit_centre: f32,
    pub fit_inv_half: f32,
    pub stiffness_size: [f32; 3],
    pub axis_size: [f32; 3],
}

/// `site`: 0 none, 1 outer race, 2 inner race, 3 ball.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct GpuDefect {
    pub site: u32,
    pub ball: u32,
    pub point_mass: u32,
    pub pad_a: u32,
    pub half_width: f32,
    pub depth: f32,
    pub angle: f32,
    /// Radius of the rounded edges (0: knife edges).
    pub edge_radius: f32,
    pub body_direction: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct GpuCage {
    pub mass: f32,
    pub polar_inertia: f32,
    pub pocket_clearance: f32,
    pub pocket_stiffness: f32,
    pub pocket_damping: f32,
    pub pocket_friction: f32,
    pub guide_clearance: f32,
    pub land_coefficient: f32,
    pub land_damping: f32,
    pub land_friction: f32,
    pub land_contact_radius: f32,
    pub friction_speed: f32,
}

/// The physics of one variant (docs/model.md §2–6, §11–15), as `model::Params` in f32.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct GpuParams {
    pub balls: u32,
    pub strips: u32,
    /// 0 simple, 1 Gupta, 2 smooth.
    pub traction_kind: u32,
    /// 0 outer land, 1 inner land.
    pub guidance: u32,
    pub defects: u32,
    /// 1: the inner race tilts freely; 0: held at its initial tilt.
    pub tilt_free: u32,
    /// Flexible housing modes in use.
    pub modes: u32,
    /// 1: waviness or roughness present (the `surfaces` buffer is read).
    pub surfaces: u32,
    pub pitch_radius: f32,
    pub ball_radius: f32,
    pub ball_mass: f32,
    pub ball_inertia: f32,
    pub inner: GpuRace,
    pub outer: GpuRace,
    /// simple/smooth: μ∞, u_m; Gupta: A, B, C, D, u_ε.
    pub traction: [f32; 8],
    pub cage: GpuCage,
    pub inner_race_mass: f32,
    pub housing_mass: f32,
    pub housing_stiffness: f32,
    pub housing_damping: f32,
    pub shaft_speed: f32,
    pub load_x: f32,
    pub load_y: f32,
    pub load_z: f32,
    pub pitch_angle: f32,
    pub free_contact_angle: f32,
    pub inner_race_transverse_inertia: f32,
    pub inner_race_polar_inertia: f32,
    pub moment_y: f32,
    pub moment_z: f32,
    /// Ω_i·h as a double-f32 (hi + lo), the exact per-step turn of the shaft.
    pub shaft_step_hi: f32,
    pub shaft_step_lo: f32,
    pub strip_position: [f32; MAX_STRIPS],
    pub strip_weight: [f32; MAX_STRIPS],
    pub defect: [GpuDefect; MAX_DEFECTS],
    /// Per ball: radius minus D/2.
    pub ball_radius_offset: [f32; MAX_BALLS],
    /// `model::params::ShaftForces`.
    pub imbalance: f32,
    pub imbalance_phase: f32,
    pub misalignment_1x: f32,
    pub misalignment_2x: f32,
    pub misalignment_phase: f32,
    pub pad_d: f32,
    pub pad_e: f32,
    pub pad_f: f32,
    pub mode: [GpuMode; MAX_MODES],
}

/// `model::params::ModeParams`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct GpuMode {
    pub omega_sq: f32,
    pub damping: f32,
    pub gain: f32,
    pub participation: f32,
    pub sensor: f32,
    pub pad_a: f32,
    pub pad_b: f32,
    pub pad_c: f32,
}

/// Waviness and roughness of a variant's surfaces (`model::surface`, in
/// its order inner, outer, ball), in a buffer of their own: read only by
/// variants that have them, and not copied with the parameters.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct GpuSurfaces {
    pub first_order: [u32; 3],
    pub orders: [u32; 3],
    pub knots: [u32; 3],
    pub seed: u32,
    pub pad_a: u32,
    pub pad_b: u32,
    pub rough_scale: [f32; 3],
    pub pad_c: f32,
    /// Surface k's coefficients at [k · MAX_WAVES ..].
    pub cos: [f32; 3 * MAX_WAVES],
    pub sin: [f32; 3 * MAX_WAVES],
}

/// One ball: state with its Kahan compensation, the orbit's whole turns,
/// sums over the output instants, and its two contacts' passage through pits.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct GpuBall {
    pub y: [f32; BALL_VARS],
    /// Kahan compensation: the true value is y − c.
    pub c: [f32; BALL_VARS],
    pub turns: i32,
    pub pad: u32,
    /// Σ α_i, Σ α_o, Σ Q_i, Σ Q_o over output instants, compensated.
    pub sums: [f32; 4],
    pub sums_c: [f32; 4],
    pub crossing: [GpuCrossing; 2],
}

/// One contact's passage through a pit (inner: 0, outer: 1).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct GpuCrossing {
    /// Defect index, or −1 when the contact is not over a pit.
    pub defect: i32,
    pub entry_step: u32,
    /// u32::MAX until the exit edge is first touched.
    pub impact_step: u32,
    pub peak_step: u32,
    pub last_overlap: f32,
    pub impact_frac: f32,
    pub progress: f32,
    pub peak: f32,
}

/// Cage, races and housing of one variant, and its run status.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct GpuBodies {
    pub y: [f32; BODY_VARS],
    pub c: [f32; BODY_VARS],
    pub cage_turns: i32,
    /// 0 running; otherwise the variant diverged and stopped.
    pub status: u32,
    pub fail_step: u32,
    /// Which variable: ball · 16 + index (balls), or 1024 + body index.
    pub fail_var: u32,
    /// Impacts written in this dispatch.
    pub impacts: u32,
    /// Output instants summed into the balls' `sums`.
    pub instants: u32,
    /// Steps the kernel took in its last dispatch: a device that cuts long
    /// loops short (lavapipe's loop limiter) is caught by the host.
    pub steps_done: u32,
    pub pad_b: u32,
}

/// One impact of a ball with a defect's exit edge.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct GpuImpact {
    /// First touch between steps `step − 1` and `step`, at fraction `frac` of the step.
    pub step: u32,
    pub frac: f32,
    pub ball: u32,
    /// 0 inner, 1 outer.
    pub race: u32,
    pub defect: u32,
    pub peak: f32,
    pub peak_step: u32,
    pub entry_step: u32,
    pub progress: f32,
    pub pad_a: u32,
    pub pad_b: u32,
    pub pad_c: u32,
}

/// Run controls shared by every variant of a dispatch (a uniform buffer).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct GpuRun {
    pub step_s: f32,
    /// 1.0, read at run time: multiplying by it keeps the compiler from
    /// folding the compensation terms of Kahan sums away.
    pub one: f32,
    pub variants: u32,
    pub lanes: u32,
    /// Global step number at the start of this dispatch, and how many to take.
    pub first_step: u32,
    pub steps: u32,
    pub settle_steps: u32,
    /// settle_steps + n_out · decimation: the end of the recorded window.
    pub end_window: u32,
    pub decimation: u32,
    pub half_length: u32,
    pub slots: u32,
    pub n_out: u32,
    /// Output sample index of the first slot of this dispatch's signal buffer.
    pub first_output: u32,
    /// Output samples that fit the signal buffer per variant.
    pub outputs_per_dispatch: u32,
    pub impact_capacity: u32,
    /// Steps by which settling is shorter than the filter's half length (padding).
    pub pad_inputs: u32,
}

impl Default for GpuBodies {
    fn default() -> Self {
        Self::zeroed()
    }
}
