// The ensemble's kernel: each workgroup advances 64 / lanes variants by
// run.steps fixed RK4 steps in f32, one invocation per ball. Reactions are
// reduced in ball order in workgroup memory (no float atomics, so results do
// not depend on scheduling). Twin: src/cpu/step.rs.

#import ballpass::layout::{GpuCrossing, GpuImpact, BODY_VARS, SHAFT_ANGLE, BALL_VARS, BODY_MODES, MAX_MODES, UNSET, FAIL_BALL_STRIDE, FAIL_BODIES, FIR_SLOTS_PER_LANE}
#import ballpass::bindings::{run, params, taps, balls, bodies, fir, signal, impacts, VID, P}
#import ballpass::math::{kahan, not_finite, atan_acc, PI, TWO_PI_HI, TWO_PI_LO}
#import ballpass::ball::{Bodies, BallOutput, DefectProbe, ball_forces, bodies_derivative, spall_of}
#import ballpass::cage::CageMotion

var<workgroup> wg_body: array<array<f32, BODY_VARS>, 8>;
var<workgroup> wg_react: array<array<f32, 10>, 64>;
var<workgroup> wg_signal: array<vec2<f32>, 8>;
var<workgroup> wg_status: array<u32, 8>;
var<workgroup> wg_fail: array<u32, 64>;
var<workgroup> wg_close: array<GpuImpact, 128>;
var<workgroup> wg_closed: array<u32, 128>;

// Body variables in the order of model::state (cage, inner race,
// housing), then the shaft angle.
fn body_of(y: array<f32, BODY_VARS>) -> Bodies {
    var b: Bodies;
    b.cage = CageMotion(y[0], y[1], y[2], y[3], y[4], y[5]);
    b.inner_disp = vec3<f32>(y[6], y[7], y[8]);
    b.inner_vel = vec3<f32>(y[9], y[10], y[11]);
    b.inner_tilt = vec4<f32>(y[12], y[13], y[14], y[15]);
    b.support = vec4<f32>(y[16], y[17], y[18], y[19]);
    // Twin of Model::seat: the bearing seat moves with every mode's φ q.
    b.housing = b.support;
    for (var k = 0u; k < MAX_MODES; k++) {
        let o = BODY_MODES + 4u * k;
        b.modes[k] = vec4<f32>(y[o], y[o + 1u], y[o + 2u], y[o + 3u]);
        if k < P.modes {
            b.housing += P.mode[k].participation * b.modes[k];
        }
    }
    b.shaft_angle = y[SHAFT_ANGLE];
    return b;
}

// Wraps (y, c) into [−π, π) counting turns; 2π's f32 error goes into c.
fn wrap_turns(yc: vec2<f32>, turns: ptr<function, i32>) -> vec2<f32> {
    if yc.x >= PI {
        *turns += 1;
        return vec2<f32>(yc.x - TWO_PI_HI, yc.y + TWO_PI_LO);
    }
    if yc.x < -PI {
        *turns -= 1;
        return vec2<f32>(yc.x + TWO_PI_HI, yc.y - TWO_PI_LO);
    }
    return yc;
}

fn out_of_range(v: f32, lim: f32) -> bool {
    return not_finite(v) || abs(v) > lim;
}

// Twin of cpu::step::check for one ball: 1 + the first bad variable, or 0.
// The limits are model::bounds' table (the f64 path's too), wrapped angles apart.
fn check_ball(y: array<f32, BALL_VARS>) -> u32 {
    let d = 2.0 * P.ball_radius;
    let omega = max(abs(P.shaft_speed), 1.0);
    for (var k = 0u; k < BALL_VARS; k++) {
        var lim = 2.0;
        if k == 0u || k == 1u {
            lim = 0.5 * d;
        } else if k == 2u || k == 9u {
            lim = 4.0;
        } else if k == 3u || k == 4u {
            // Impacts throw balls at metres per second: only absurd speeds count.
            lim = 1.0e3;
        } else if k == 5u {
            lim = 4.0 * omega;
        } else if k >= 6u && k <= 8u {
            lim = 100.0 * omega;
        }
        if out_of_range(y[k], lim) {
            return k + 1u;
        }
    }
    return 0u;
}

fn check_bodies(y: array<f32, BODY_VARS>) -> u32 {
    let d = 2.0 * P.ball_radius;
    for (var k = 0u; k < BODY_VARS; k++) {
        var lim = 3.0e38;
        if k == 1u || k == 2u || k == 16u || k == 17u {
            lim = d;
        } else if k >= 6u && k <= 8u {
            lim = 0.5 * d;
        } else if k == 12u || k == 13u {
            // Tilt: the ring leaves its balls long before 50 mrad.
            lim = 0.05;
        } else if k >= BODY_MODES && k < SHAFT_ANGLE && (k - BODY_MODES) % 4u < 2u {
            lim = d;
        } else if k == 0u || k == SHAFT_ANGLE {
            lim = 4.0;
        }
        if out_of_range(y[k], lim) {
            return k + 1u;
        }
    }
    return 0u;
}

// Twin of cpu::step::track: returns an impact record with `race` = 1 when a
// passage closes with an impact.
fn track(cr: ptr<function, GpuCrossing>, dp: DefectProbe, n: u32) -> GpuImpact {
    var closed: GpuImpact;
    closed.race = UNSET;
    if (*cr).defect >= 0 && dp.defect != (*cr).defect {
        if (*cr).impact_step != UNSET && (f32((*cr).impact_step) - 1.0 + (*cr).impact_frac) >= f32(run.settle_steps) {
            closed.step = (*cr).impact_step;
            closed.frac = (*cr).impact_frac;
            closed.defect = u32((*cr).defect);
            closed.peak = (*cr).peak;
            closed.peak_step = (*cr).peak_step;
            closed.entry_step = (*cr).entry_step;
            closed.progress = (*cr).progress;
            closed.race = 0u;
        }
        *cr = GpuCrossing(-1, 0u, 0u, 0u, 0.0, 0.0, 0.0, 0.0);
    }
    if dp.defect >= 0 {
        if (*cr).defect < 0 {
            *cr = GpuCrossing(dp.defect, n, UNSET, n, dp.exit_overlap, 0.0, 0.0, 0.0);
        } else if (*cr).impact_step == UNSET && (*cr).last_overlap <= 0.0 && dp.exit_overlap > 0.0 {
            (*cr).impact_frac = -(*cr).last_overlap / (dp.exit_overlap - (*cr).last_overlap);
            (*cr).impact_step = n;
            (*cr).progress = dp.progress;
        }
        (*cr).last_overlap = dp.exit_overlap;
        if dp.exit_load > (*cr).peak {
            (*cr).peak = dp.exit_load;
            (*cr).peak_step = n;
        }
    }
    return closed;
}

@compute @workgroup_size(64)
fn main(@builtin(local_invocation_index) li: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let lanes = run.lanes;
    let vpg = 64u / lanes;
    let lv = li / lanes;
    let lane = li % lanes;
    let v = (wid.x + wid.y * nwg.x) * vpg + lv;
    let valid = v < run.variants;
    let vs = min(v, run.variants - 1u);
    VID = vs;
    P = params[vs];
    let z = P.balls;
    let is_ball = valid && lane < z;
    let leader = valid && lane == 0u;
    let base = lv * lanes;
    let bi = vs * lanes + lane;
    let h = run.step_s;
    let one = run.one;

    var y: array<f32, BALL_VARS>;
    var c: array<f32, BALL_VARS>;
    var turns = 0;
    var sums: array<f32, 4>;
    var sums_c: array<f32, 4>;
    var passage: array<GpuCrossing, 2>;
    if is_ball {
        let b = balls[bi];
        y = b.y;
        c = b.c;
        turns = b.turns;
        sums = b.sums;
        sums_c = b.sums_c;
        passage = b.crossing;
    }
    let has_spall = is_ball && spall_of(lane) >= 0;
    var by: array<f32, BODY_VARS>;
    var bc: array<f32, BODY_VARS>;
    var cage_turns = 0;
    var shaft_turns = 0;
    var status = 0u;
    var fail_step = 0u;
    var fail_var = 0u;
    var n_impacts = 0u;
    var instants = 0u;
    if leader {
        let bd = bodies[vs];
        by = bd.y;
        bc = bd.c;
        cage_turns = bd.cage_turns;
        status = bd.status;
        fail_step = bd.fail_step;
        fail_var = bd.fail_var;
        instants = bd.instants;
        wg_status[lv] = status;
    }
    // This lane's filter slots: lane, lane + lanes, …
    var acc_fir: array<vec2<f32>, FIR_SLOTS_PER_LANE>;
    if valid {
        for (var k = 0u; k < FIR_SLOTS_PER_LANE; k++) {
            let s = lane + k * lanes;
            if s < run.slots {
                acc_fir[k] = fir[vs * run.slots + s];
            }
        }
    }
    workgroupBarrier();

    var steps_done = 0u;
    for (var i = 0u; i < run.steps; i++) {
        let n = run.first_step + i;
        steps_done = i + 1u;
        let running = valid && wg_status[lv] == 0u;
        var ys = y;
        var acc: array<f32, BALL_VARS>;
        var accb: array<f32, 32>;
        var probe: BallOutput;
        if running && leader {
            wg_body[lv] = by;
        }
        workgroupBarrier();
        for (var stage = 0u; stage < 4u; stage++) {
            var a_next = 0.5;
            var w = 2.0;
            if stage == 0u {
                w = 1.0;
            } else if stage == 2u {
                a_next = 1.0;
            } else if stage == 3u {
                a_next = 0.0;
                w = 1.0;
            }
            var o: BallOutput;
            if running && is_ball {
                o = ball_forces(lane, ys, has_spall, body_of(wg_body[lv]));
                wg_react[li] = array<f32, 10>(o.inner_reaction.x, o.inner_reaction.y, o.inner_reaction.z, o.outer_reaction.x, o.outer_reaction.y, o.cage_reaction.x, o.cage_reaction.y, o.cage_reaction.z, o.inner_moment.x, o.inner_moment.y);
                if stage == 0u {
                    probe = o;
                }
            }
            workgroupBarrier();
            if running && leader {
                var inner_f = vec3<f32>(P.load_x, P.load_y, P.load_z);
                var inner_m = vec2<f32>(P.moment_y, P.moment_z);
                var outer_f = vec2<f32>(0.0);
                var cage_f = vec3<f32>(0.0);
                for (var k = 0u; k < z; k++) {
                    let r = wg_react[base + k];
                    inner_f += vec3<f32>(r[0], r[1], r[2]);
                    outer_f += vec2<f32>(r[3], r[4]);
                    cage_f += vec3<f32>(r[5], r[6], r[7]);
                    inner_m += vec2<f32>(r[8], r[9]);
                }
                let rate = bodies_derivative(body_of(wg_body[lv]), inner_f, inner_m, outer_f, cage_f);
                let kb = rate.d;
                if stage == 0u {
                    wg_signal[lv] = rate.sensor;
                }
                var next: array<f32, BODY_VARS>;
                for (var k = 0u; k < SHAFT_ANGLE; k++) {
                    accb[k] += w * kb[k];
                    next[k] = by[k] + a_next * h * kb[k];
                }
                next[SHAFT_ANGLE] = by[SHAFT_ANGLE] + a_next * (P.shaft_step_hi + P.shaft_step_lo);
                wg_body[lv] = next;
            }
            workgroupBarrier();
            if running && is_ball {
                for (var k = 0u; k < BALL_VARS; k++) {
                    acc[k] += w * o.d[k];
                    ys[k] = y[k] + a_next * h * o.d[k];
                }
            }
        }
        // Compensated update, wrapping and the range check.
        let sixth = h / 6.0;
        if running && is_ball {
            for (var k = 0u; k < BALL_VARS; k++) {
                let r = kahan(vec2<f32>(y[k], c[k]), sixth * acc[k], one);
                y[k] = r.x;
                c[k] = r.y;
            }
            let t = wrap_turns(vec2<f32>(y[2], c[2]), &turns);
            y[2] = t.x;
            c[2] = t.y;
            var rolls = 0;
            let ps = wrap_turns(vec2<f32>(y[9], c[9]), &rolls);
            y[9] = ps.x;
            c[9] = ps.y;
            wg_fail[li] = check_ball(y);
        }
        if running && leader {
            for (var k = 0u; k < SHAFT_ANGLE; k++) {
                let r = kahan(vec2<f32>(by[k], bc[k]), sixth * accb[k], one);
                by[k] = r.x;
                bc[k] = r.y;
            }
            var r = kahan(vec2<f32>(by[SHAFT_ANGLE], bc[SHAFT_ANGLE]), P.shaft_step_hi, one);
            r = kahan(r, P.shaft_step_lo, one);
            r = wrap_turns(r, &shaft_turns);
            by[SHAFT_ANGLE] = r.x;
            bc[SHAFT_ANGLE] = r.y;
            let cg = wrap_turns(vec2<f32>(by[0], bc[0]), &cage_turns);
            by[0] = cg.x;
            bc[0] = cg.y;
        }
        workgroupBarrier();
        if running && leader {
            for (var k = 0u; k < z; k++) {
                let f = wg_fail[base + k];
                if f != 0u && status == 0u {
                    status = 1u;
                    fail_step = n + 1u;
                    fail_var = k * FAIL_BALL_STRIDE + f - 1u;
                }
            }
            let fb = check_bodies(by);
            if fb != 0u && status == 0u {
                status = 1u;
                fail_step = n + 1u;
                fail_var = FAIL_BODIES + fb - 1u;
            }
            wg_status[lv] = status;
        }
        workgroupBarrier();
        let live = running && wg_status[lv] == 0u;
        // The housing signal through the polyphase FIR (twin: cpu::step::fir_push).
        if live {
            let x = wg_signal[lv];
            let iv = i32(n) + i32(run.half_length) - i32(run.settle_steps);
            if iv >= 0 {
                var first_iv = iv;
                if n == 0u {
                    first_iv = 0;
                }
                let m = run.decimation;
                let kk = run.slots;
                let len = arrayLength(&taps);
                for (var vi = first_iv; vi <= iv; vi++) {
                    let ivu = u32(vi);
                    let n_max = ivu / m;
                    for (var k = 0u; k < FIR_SLOTS_PER_LANE; k++) {
                        let slot = lane + k * lanes;
                        if slot >= kk {
                            break;
                        }
                        let r = (n_max % kk + kk - slot) % kk;
                        if r > n_max {
                            continue;
                        }
                        let no = n_max - r;
                        let tap = ivu - no * m;
                        if tap >= len || no >= run.n_out {
                            continue;
                        }
                        acc_fir[k] += taps[tap] * x;
                        if tap == len - 1u {
                            let at = no - run.first_output;
                            if at < run.outputs_per_dispatch {
                                signal[vs * run.outputs_per_dispatch + at] = acc_fir[k];
                            }
                            acc_fir[k] = vec2<f32>(0.0);
                        }
                    }
                }
            }
        }
        // Sums at the output instants.
        let instant = n >= run.settle_steps && n < run.end_window && (n - run.settle_steps) % run.decimation == 0u;
        if live && is_ball && instant {
            let vals = array<f32, 4>(atan_acc(probe.inner_angle_tan), atan_acc(probe.outer_angle_tan), probe.inner_load, probe.outer_load);
            for (var k = 0u; k < 4u; k++) {
                let r = kahan(vec2<f32>(sums[k], sums_c[k]), vals[k], one);
                sums[k] = r.x;
                sums_c[k] = r.y;
            }
        }
        if live && leader && instant {
            instants += 1u;
        }
        // Impacts, appended in ball order by the leader.
        let observe = n >= run.settle_steps && n <= run.end_window;
        if live && is_ball && observe {
            var cr_inner = passage[0];
            let close_inner = track(&cr_inner, probe.inner_defect, n);
            passage[0] = cr_inner;
            var cr_outer = passage[1];
            let close_outer = track(&cr_outer, probe.outer_defect, n);
            passage[1] = cr_outer;
            wg_close[2u * li] = close_inner;
            wg_close[2u * li + 1u] = close_outer;
        }
        workgroupBarrier();
        if live && leader && observe {
            for (var k = 0u; k < 2u * z; k++) {
                var imp = wg_close[2u * base + k];
                if imp.race != UNSET && n_impacts < run.impact_capacity {
                    imp.ball = k / 2u;
                    imp.race = k % 2u;
                    impacts[vs * run.impact_capacity + n_impacts] = imp;
                    n_impacts += 1u;
                }
            }
        }
    }

    if is_ball {
        var b: ballpass::layout::GpuBall;
        b.y = y;
        b.c = c;
        b.turns = turns;
        b.sums = sums;
        b.sums_c = sums_c;
        b.crossing = passage;
        balls[bi] = b;
    }
    if leader {
        var bd: ballpass::layout::GpuBodies;
        bd.y = by;
        bd.c = bc;
        bd.cage_turns = cage_turns;
        bd.status = status;
        bd.fail_step = fail_step;
        bd.fail_var = fail_var;
        bd.impacts = n_impacts;
        bd.instants = instants;
        bd.steps_done = steps_done;
        bodies[vs] = bd;
    }
    if valid {
        for (var k = 0u; k < FIR_SLOTS_PER_LANE; k++) {
            let s = lane + k * lanes;
            if s < run.slots {
                fir[vs * run.slots + s] = acc_fir[k];
            }
        }
    }
}
