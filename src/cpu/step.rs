//! Twin of `shaders/step.wgsl`: advances one variant by `run.steps` RK4
//! steps in f32, exactly as a workgroup does — per-ball forces, reductions
//! onto the bodies in ball order, Kahan-compensated state updates with the
//! opaque one, wrapped angles with whole-turn counters, the polyphase FIR of
//! the housing signal, sums at the output instants, and impact tracking.

use crate::kernel::layout::{FailedVariable, UNSET, GpuBall, GpuBodies, GpuCrossing, GpuImpact, GpuParams, GpuRun, BALL_QUAT, BALL_VARS, BODY_HOUSING, BODY_INNER, BODY_MODES, BODY_VARS, SHAFT_ANGLE};
use crate::model::cage::CageMotion;
use crate::model::dynamics::Bodies;
use crate::model::probe::{BallProbe, DefectProbe};
use crate::config::MAX_HOUSING_MODES;
use crate::model::state::{ball, housing, BALL_STRIDE, BODIES_MAX, INNER_LEN, MODE_LEN};
use crate::kernel::VariantState;
use crate::model::bounds::{self, WRAPPED_ANGLE};
use crate::model::real::{two_sum, Real};
use crate::model::Model;

pub const PI: f32 = std::f32::consts::PI;
/// 2π as hi + lo: hi is the f32 nearest 2π, lo what it misses.
pub const TWO_PI_HI: f32 = std::f32::consts::TAU;
pub const TWO_PI_LO: f32 = (std::f64::consts::TAU - std::f32::consts::TAU as f64) as f32;
/// Largest tilt of the inner race (rad) before a run counts as diverged.
pub const MAX_TILT: f32 = bounds::MAX_TILT as f32;

/// Kahan's compensated y += incr, c holding the error (true value y − c).
/// `one` must be 1.0 known only at run time: the shader needs it so that the
/// compiler cannot simplify (t − y) − corr to zero; the twin keeps the form.
#[inline(always)]
pub fn kahan_add(y: &mut f32, c: &mut f32, incr: f32, one: f32) {
    let corr = incr - *c;
    let t = *y + corr;
    *c = (t * one - *y) - corr;
    *y = t;
}

/// Wraps an angle held as (y, c) into [−π, π), counting whole turns.
#[inline(always)]
pub fn wrap_turns(y: &mut f32, c: &mut f32, turns: &mut i32) {
    // Exact by Sterbenz's lemma near ±π; 2π's f32 error goes to the compensation.
    if *y >= PI {
        *y -= TWO_PI_HI;
        *c += TWO_PI_LO;
        *turns += 1;
    } else if *y < -PI {
        *y += TWO_PI_HI;
        *c -= TWO_PI_LO;
        *turns -= 1;
    }
}


fn bodies_of(model: &Model<f32>, y: &[f32; BODY_VARS], time: f32) -> Bodies<f32> {
    let mut ring = [0f32; INNER_LEN];
    ring.copy_from_slice(&y[BODY_INNER..BODY_INNER + INNER_LEN]);
    let h = BODY_HOUSING;
    let support = [y[h + housing::Y], y[h + housing::Z], y[h + housing::VY], y[h + housing::VZ]];
    let modes: [[f32; 4]; MAX_HOUSING_MODES] = std::array::from_fn(|k| {
        let o = BODY_MODES + MODE_LEN * k;
        [y[o], y[o + 1], y[o + 2], y[o + 3]]
    });
    Bodies {
        cage: CageMotion { phi: y[0], y: y[1], z: y[2], phi_dot: y[3], vy: y[4], vz: y[5] },
        inner: ring,
        housing: model.seat(&support, &modes),
        support,
        modes,
        time,
        shaft_angle: y[SHAFT_ANGLE],
    }
}

/// What the host gets back from a dispatch of one variant.
#[derive(Default)]
pub struct Emitted {
    /// (output index, [a_y, a_z]).
    pub samples: Vec<(u32, [f32; 2])>,
    pub impacts: Vec<GpuImpact>,
}

/// Divergence check (the twin of `sim::check_state`): the first variable
/// out of range, as `fail_var`'s code.
pub fn check(p: &GpuParams, balls: &[GpuBall], b: &GpuBodies) -> Option<u32> {
    // The limits of model::bounds (as the f64 path has them), in f32; the
    // angles kept wrapped here may not escape their wrap.
    let d = 2.0 * p.ball_radius as f64;
    let shaft = p.shaft_speed as f64;
    for (j, bl) in balls.iter().enumerate() {
        for (k, v) in bl.y.iter().enumerate() {
            let lim = match k {
                ball::THETA | ball::PSI => WRAPPED_ANGLE as f32,
                k => bounds::ball(k, d, shaft).map_or(f32::MAX, |b| b.limit as f32),
            };
            if !(v.abs() <= lim) {
                return Some(FailedVariable::Ball { ball: j, var: k }.code());
            }
        }
    }
    for (k, v) in b.y.iter().enumerate() {
        let lim = match k {
            0 | SHAFT_ANGLE => WRAPPED_ANGLE as f32,
            k => bounds::body(k, d).map_or(f32::MAX, |b| b.limit as f32),
        };
        if !(v.abs() <= lim) {
            return Some(FailedVariable::Body(k).code());
        }
    }
    None
}

/// Advances `st` by `run.steps` steps from global step `run.first_step`.
pub fn advance(p: &GpuParams, model: &Model<f32>, run: &GpuRun, taps: &[f32], st: &mut VariantState, out: &mut Emitted) {
    let z = p.balls as usize;
    let h = run.step_s;
    let one = run.one;
    let b = &mut st.bodies;
    let mut probe = vec![BallProbe::<f32>::default(); z];
    for i in 0..run.steps {
        if b.status != 0 {
            return;
        }
        let n = run.first_step + i;
        // ---- RK4 stages
        let mut ys: Vec<[f32; BALL_VARS]> = st.balls.iter().map(|bl| bl.y).collect();
        let mut yb = b.y;
        let mut acc = vec![[0f32; BALL_VARS]; z];
        let mut accb = [0f32; BODY_VARS];
        let mut k0_sensor = [0f32; 2];
        // What the stage values of θ and φ_c miss of the true angles (y − c
        // plus the stage increment): the pocket lead adds it (`pocket_lead`).
        let mut theta_lo: Vec<f32> = st.balls.iter().map(|bl| -bl.c[ball::THETA]).collect();
        let mut phi_lo = -b.c[0];
        for stage in 0..4 {
            let (a_next, w) = match stage {
                0 => (0.5, 1.0),
                1 => (0.5, 2.0),
                2 => (1.0, 2.0),
                _ => (0.0, 1.0),
            };
            let time = (n as f32 + [0.0, 0.5, 0.5, 1.0][stage]) * h;
            let bodies = bodies_of(model, &yb, time);
            let mut inner_f = [p.load_x, p.load_y, p.load_z];
            let mut inner_m = [p.moment_y, p.moment_z];
            let mut outer_f = [0f32; 2];
            let mut cage_f = [0f32; 3];
            let mut kball = vec![[0f32; BALL_VARS]; z];
            for j in 0..z {
                let q = model.params.ball_slot[j].map(|_| &ys[j][BALL_QUAT..BALL_QUAT + 4]);
                let o = model.ball_compensated(j, &ys[j][..BALL_STRIDE], theta_lo[j] - phi_lo, q, &bodies);
                kball[j][..BALL_STRIDE].copy_from_slice(&o.derivative);
                kball[j][BALL_QUAT..BALL_QUAT + 4].copy_from_slice(&o.orientation_derivative);
                for k in 0..3 {
                    inner_f[k] += o.inner_reaction[k];
                    cage_f[k] += o.cage_reaction[k];
                }
                outer_f[0] += o.outer_reaction[0];
                outer_f[1] += o.outer_reaction[1];
                inner_m[0] += o.inner_moment[0];
                inner_m[1] += o.inner_moment[1];
                if stage == 0 {
                    probe[j] = o.probe;
                }
            }
            let rate = model.bodies_derivative(&bodies, inner_f, inner_m, outer_f, cage_f);
            let kb = rate.derivative;
            if stage == 0 {
                k0_sensor = rate.sensor;
            }
            for j in 0..z {
                for v in 0..BALL_VARS {
                    acc[j][v] += w * kball[j][v];
                    ys[j][v] = st.balls[j].y[v] + a_next * h * kball[j][v];
                }
                let th = ball::THETA;
                theta_lo[j] = two_sum(st.balls[j].y[th], a_next * h * kball[j][th]).1 - st.balls[j].c[th];
            }
            for v in 0..BODIES_MAX {
                accb[v] += w * kb[v];
                yb[v] = b.y[v] + a_next * h * kb[v];
            }
            phi_lo = two_sum(b.y[0], a_next * h * kb[0]).1 - b.c[0];
            yb[SHAFT_ANGLE] = b.y[SHAFT_ANGLE] + a_next * (p.shaft_step_hi + p.shaft_step_lo);
        }
        // ---- compensated update and wrapping
        let sixth = h / 6.0;
        for j in 0..z {
            let bl = &mut st.balls[j];
            for v in 0..BALL_VARS {
                kahan_add(&mut bl.y[v], &mut bl.c[v], sixth * acc[j][v], one);
            }
            let (mut th, mut c) = (bl.y[ball::THETA], bl.c[ball::THETA]);
            wrap_turns(&mut th, &mut c, &mut bl.turns);
            bl.y[ball::THETA] = th;
            bl.c[ball::THETA] = c;
            let (mut ps, mut c, mut rolls) = (bl.y[ball::PSI], bl.c[ball::PSI], 0);
            wrap_turns(&mut ps, &mut c, &mut rolls);
            bl.y[ball::PSI] = ps;
            bl.c[ball::PSI] = c;
        }
        for v in 0..BODIES_MAX {
            kahan_add(&mut b.y[v], &mut b.c[v], sixth * accb[v], one);
        }
        // The shaft turns by exactly Ω h (hi + lo) each step.
        let sa = SHAFT_ANGLE;
        kahan_add(&mut b.y[sa], &mut b.c[sa], p.shaft_step_hi, one);
        kahan_add(&mut b.y[sa], &mut b.c[sa], p.shaft_step_lo, one);
        let mut dummy = 0;
        let (mut ph, mut pc) = (b.y[sa], b.c[sa]);
        wrap_turns(&mut ph, &mut pc, &mut dummy);
        b.y[sa] = ph;
        b.c[sa] = pc;
        let (mut ph, mut pc) = (b.y[0], b.c[0]);
        wrap_turns(&mut ph, &mut pc, &mut b.cage_turns);
        b.y[0] = ph;
        b.c[0] = pc;
        if let Some(var) = check(p, &st.balls, b) {
            b.status = 1;
            b.fail_step = n + 1;
            b.fail_var = var;
            return;
        }
        // ---- housing signal through the polyphase FIR
        let x = k0_sensor;
        // Input index n + H − settle; a settling time shorter than H is padded
        // with the first sample, as `signal::decimate` does.
        let iv = n as i64 + run.half_length as i64 - run.settle_steps as i64;
        if iv >= 0 {
            let from = if n == 0 { 0 } else { iv };
            for v in from..=iv {
                fir_push(v as u32, x, run, taps, &mut st.fir, &mut out.samples);
            }
        }
        // ---- sums at the output instants
        if n >= run.settle_steps && n < run.end_window && (n - run.settle_steps) % run.decimation == 0 {
            for j in 0..z {
                let bl = &mut st.balls[j];
                let pr = &probe[j];
                for (k, v) in [pr.inner_angle_tan.atan_acc(), pr.outer_angle_tan.atan_acc(), pr.inner_load, pr.outer_load].into_iter().enumerate() {
                    kahan_add(&mut bl.sums[k], &mut bl.sums_c[k], v, one);
                }
            }
            b.instants += 1;
        }
        // ---- impacts
        if n >= run.settle_steps && n <= run.end_window {
            for j in 0..z {
                for (k, dp) in [probe[j].inner_defect, probe[j].outer_defect].into_iter().enumerate() {
                    if let Some(imp) = track(&mut st.balls[j].crossing[k], &dp, n, run.settle_steps) {
                        if b.impacts < run.impact_capacity {
                            out.impacts.push(GpuImpact { ball: j as u32, race: k as u32, ..imp });
                            b.impacts += 1;
                        }
                    }
                }
            }
        }
    }
}

/// One input of the polyphase decimator: output n collects taps
/// i_v − n·M ∈ [0, L) and lives in slot n mod K.
pub fn fir_push(iv: u32, x: [f32; 2], run: &GpuRun, taps: &[f32], fir: &mut [f32], samples: &mut Vec<(u32, [f32; 2])>) {
    let m = run.decimation;
    let k = run.slots;
    let len = taps.len() as u32;
    let n_max = iv / m;
    for slot in 0..k {
        let r = (n_max % k + k - slot) % k;
        if r > n_max {
            continue;
        }
        let n = n_max - r;
        let tap = iv - n * m;
        if tap >= len || n >= run.n_out {
            continue;
        }
        let s = slot as usize * 2;
        fir[s] += taps[tap as usize] * x[0];
        fir[s + 1] += taps[tap as usize] * x[1];
        if tap == len - 1 {
            samples.push((n, [fir[s], fir[s + 1]]));
            fir[s] = 0.0;
            fir[s + 1] = 0.0;
        }
    }
}

/// A contact's passage through pits; returns an impact when one closes.
pub fn track(cr: &mut GpuCrossing, dp: &DefectProbe<f32>, n: u32, settle: u32) -> Option<GpuImpact> {
    let mut closed = None;
    if cr.defect >= 0 && dp.defect != cr.defect {
        if cr.impact_step != UNSET && (cr.impact_step as f32 - 1.0 + cr.impact_frac) >= settle as f32 {
            closed = Some(GpuImpact {
                step: cr.impact_step,
                frac: cr.impact_frac,
                defect: cr.defect as u32,
                peak: cr.peak,
                peak_step: cr.peak_step,
                entry_step: cr.entry_step,
                progress: cr.progress,
                ..Default::default()
            });
        }
        *cr = GpuCrossing { defect: -1, ..Default::default() };
    }
    if dp.defect >= 0 {
        if cr.defect < 0 {
            *cr = GpuCrossing {
                defect: dp.defect,
                entry_step: n,
                impact_step: UNSET,
                peak_step: n,
                last_overlap: dp.exit_overlap,
                impact_frac: 0.0,
                progress: 0.0,
                peak: 0.0,
            };
        } else if cr.impact_step == UNSET && cr.last_overlap <= 0.0 && dp.exit_overlap > 0.0 {
            cr.impact_frac = -cr.last_overlap / (dp.exit_overlap - cr.last_overlap);
            cr.impact_step = n;
            cr.progress = dp.progress;
        }
        cr.last_overlap = dp.exit_overlap;
        if dp.exit_load > cr.peak {
            cr.peak = dp.exit_load;
            cr.peak_step = n;
        }
    }
    closed
}
