// Mirror of src/kernel/layout.rs, field by field (tests/gpu_layout.rs checks
// every offset with naga's layouter). Only 4-byte scalars and arrays.
#define_import_path ballpass::layout

const MAX_BALLS: u32 = 64u;
const MAX_STRIPS: u32 = 32u;
const MAX_DEFECTS: u32 = 4u;
const HERTZ_TERMS: u32 = 5u;
const BALL_VARS: u32 = 14u;
const BALL_QUAT: u32 = 10u;
const MAX_MODES: u32 = 3u;
const MAX_WAVES: u32 = 24u;
// Twins of kernel::layout's BODY_* constants (tests/gpu_layout.rs compares them).
const BODY_VARS: u32 = 33u;
const SHAFT_ANGLE: u32 = 32u;
const BODY_MODES: u32 = 20u;
const BODY_CAGE: u32 = 0u;
const BODY_INNER: u32 = 6u;
const BODY_HOUSING: u32 = 16u;
const WORKGROUP: u32 = 64u;
// Twins of kernel::layout's UNSET and divergence codes.
const UNSET: u32 = 0xffffffffu;
const FAIL_BALL_STRIDE: u32 = 16u;
const FAIL_BODIES: u32 = 1024u;
// Twin of kernel::layout::FIR_SLOTS_PER_LANE: the polyphase filter's slots one lane holds.
const FIR_SLOTS_PER_LANE: u32 = 8u;

struct GpuRace {
    groove_offset_r: f32,
    groove_offset_x: f32,
    groove_radius: f32,
    free_distance: f32,
    stiffness: f32,
    axis_coefficient: f32,
    damping: f32,
    pad: f32,
    stiffness_fit: array<f32, 5>,
    axis_fit: array<f32, 5>,
    fit_centre: f32,
    fit_inv_half: f32,
    stiffness_size: array<f32, 3>,
    axis_size: array<f32, 3>,
}

struct GpuDefect {
    site: u32,
    ball: u32,
    point_mass: u32,
    pad_a: u32,
    half_width: f32,
    depth: f32,
    angle: f32,
    edge_radius: f32,
    body_direction: array<f32, 4>,
}

struct GpuCage {
    mass: f32,
    polar_inertia: f32,
    pocket_clearance: f32,
    pocket_stiffness: f32,
    pocket_damping: f32,
    pocket_friction: f32,
    guide_clearance: f32,
    land_coefficient: f32,
    land_damping: f32,
    land_friction: f32,
    land_contact_radius: f32,
    friction_speed: f32,
}

struct GpuParams {
    balls: u32,
    strips: u32,
    traction_kind: u32,
    guidance: u32,
    defects: u32,
    tilt_free: u32,
    modes: u32,
    surfaces: u32,
    pitch_radius: f32,
    ball_radius: f32,
    ball_mass: f32,
    ball_inertia: f32,
    inner: GpuRace,
    outer: GpuRace,
    traction: array<f32, 8>,
    cage: GpuCage,
    inner_race_mass: f32,
    housing_mass: f32,
    housing_stiffness: f32,
    housing_damping: f32,
    shaft_speed: f32,
    load_x: f32,
    load_y: f32,
    load_z: f32,
    pitch_angle: f32,
    free_contact_angle: f32,
    inner_race_transverse_inertia: f32,
    inner_race_polar_inertia: f32,
    moment_y: f32,
    moment_z: f32,
    shaft_step_hi: f32,
    shaft_step_lo: f32,
    strip_position: array<f32, 32>,
    strip_weight: array<f32, 32>,
    defect: array<GpuDefect, 4>,
    ball_radius_offset: array<f32, 64>,
    imbalance: f32,
    imbalance_phase: f32,
    misalignment_1x: f32,
    misalignment_2x: f32,
    misalignment_phase: f32,
    pad_d: f32,
    pad_e: f32,
    pad_f: f32,
    mode: array<GpuMode, 3>,
}

struct GpuMode {
    omega_sq: f32,
    damping: f32,
    gain: f32,
    participation: f32,
    sensor: f32,
    pad_a: f32,
    pad_b: f32,
    pad_c: f32,
}

struct GpuSurfaces {
    first_order: array<u32, 3>,
    orders: array<u32, 3>,
    knots: array<u32, 3>,
    seed: u32,
    pad_a: u32,
    pad_b: u32,
    rough_scale: array<f32, 3>,
    pad_c: f32,
    cos: array<f32, 72>,
    sin: array<f32, 72>,
}

struct GpuCrossing {
    defect: i32,
    entry_step: u32,
    impact_step: u32,
    peak_step: u32,
    last_overlap: f32,
    impact_frac: f32,
    progress: f32,
    peak: f32,
}

struct GpuBall {
    y: array<f32, 14>,
    c: array<f32, 14>,
    turns: i32,
    pad: u32,
    sums: array<f32, 4>,
    sums_c: array<f32, 4>,
    crossing: array<GpuCrossing, 2>,
}

struct GpuBodies {
    y: array<f32, 33>,
    c: array<f32, 33>,
    cage_turns: i32,
    status: u32,
    fail_step: u32,
    fail_var: u32,
    impacts: u32,
    instants: u32,
    steps_done: u32,
    pad_b: u32,
}

struct GpuImpact {
    step: u32,
    frac: f32,
    ball: u32,
    race: u32,
    defect: u32,
    peak: f32,
    peak_step: u32,
    entry_step: u32,
    progress: f32,
    pad_a: u32,
    pad_b: u32,
    pad_c: u32,
}

struct GpuRun {
    step_s: f32,
    one: f32,
    variants: u32,
    lanes: u32,
    first_step: u32,
    steps: u32,
    settle_steps: u32,
    end_window: u32,
    decimation: u32,
    half_length: u32,
    slots: u32,
    n_out: u32,
    first_output: u32,
    outputs_per_dispatch: u32,
    impact_capacity: u32,
    pad_inputs: u32,
}
