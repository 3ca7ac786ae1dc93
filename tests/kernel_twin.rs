//! The WGSL kernels (on whatever wgpu adapter the machine has: lavapipe on
//! CI) against their CPU f32 twin (`src/cpu/step.rs`), segment by segment:
//! every segment starts both from the kernel's state, so what is compared is
//! one segment's arithmetic, not the growth of a difference over a run.

use ballpass::config::Case;
use ballpass::cpu::CpuTwin;
use ballpass::ensemble::{self, Variant};
use ballpass::gpu::{context, GpuEngine};
use ballpass::kernel::{Engine, VariantState};
use ballpass::model::state::ball;

mod branches;

const BALL_NAMES: [&str; 14] = ["ball x", "ball Δr", "ball θ", "ball ẋ", "ball ṙ", "ball θ̇", "ball ω_x", "ball ω_θ", "ball ω_r", "ball ψ", "ball q_w", "ball q_x", "ball q_y", "ball q_z"];
const BODY_NAMES: [&str; 21] = [
    "cage φ", "cage y", "cage z", "cage φ̇", "cage ẏ", "cage ż", "ring x", "ring y", "ring z", "ring ẋ", "ring ẏ", "ring ż",
    "ring β_y", "ring β_z", "ring β̇_y", "ring β̇_z", "housing y", "housing z", "housing ẏ", "housing ż", "mode or shaft angle",
];

fn groups(n: usize) -> Vec<std::ops::Range<usize>> {
    let mut groups: Vec<std::ops::Range<usize>> = vec![0..1, 1..3, 3..4, 4..6, 6..9, 9..12, 12..14, 14..16, 16..18, 18..20];
    groups.extend((20..n - 1).step_by(2).map(|k| k..k + 2));
    groups.push(n - 1..n);
    groups
}

/// Spacing of f32 at |x|.
fn ulp(x: f32) -> f64 {
    let a = x.abs();
    (f32::from_bits(a.to_bits() + 1) - a) as f64
}

/// Worst differences of one variant's state, in ulps of the scales given
/// (see the caller), and the count of values not bit-identical.
#[derive(Default, Clone, Copy, Debug)]
struct Gap {
    ulps: f64,
    var: &'static str,
    differ: usize,
    values: usize,
}

fn gap(a: &VariantState, b: &VariantState, ball_scale: &[f32], body_scale: &[f32]) -> Gap {
    let mut g = Gap::default();
    let mut see = |x: f32, y: f32, scale: f32, wrapped: bool, name: &'static str| {
        g.values += 1;
        if x.to_bits() == y.to_bits() {
            return;
        }
        g.differ += 1;
        let mut d = (x as f64 - y as f64).abs();
        if wrapped {
            d = d.min((d - std::f64::consts::TAU).abs());
        }
        let u = d / ulp(scale.max(f32::MIN_POSITIVE));
        if u > g.ulps {
            g.ulps = u;
            g.var = name;
        }
    };
    let nb = a.balls[0].y.len();
    for k in 0..nb {
        let scale = ball_scale[k];
        let wrapped = k == ball::THETA || k == ball::PSI;
        for (x, y) in a.balls.iter().zip(&b.balls) {
            see(x.y[k], y.y[k], scale, wrapped, BALL_NAMES[k]);
            // A compensation's difference is one of the true value: in ulps of the value.
            see(x.c[k], y.c[k], scale, false, "ball compensation");
        }
    }
    // Body variables in groups of one kind (cage φ, cage y z, φ̇, ẏ ż, ring x y z, their
    // rates, tilts, tilt rates, housing y z, their rates, each mode's q and q̇, the shaft
    // angle), each scaled by its group's largest magnitude.
    let n = a.bodies.y.len();
    for (gi, r) in groups(n).into_iter().enumerate() {
        let scale = body_scale[gi];
        for k in r {
            let wrapped = k == 0 || k == n - 1;
            see(a.bodies.y[k], b.bodies.y[k], scale, wrapped, BODY_NAMES[k.min(BODY_NAMES.len() - 1)]);
            see(a.bodies.c[k], b.bodies.c[k], scale, false, "body compensation");
        }
    }
    for (x, y) in a.fir.iter().zip(&b.fir) {
        let scale = a.fir.iter().map(|v| v.abs()).fold(0.0, f32::max);
        see(*x, *y, scale, false, "FIR");
    }
    g
}

/// Runs every branch `segments` × `seg` steps on the kernel and, from the
/// kernel's state at each segment's start, on the twin; the worst gap per branch.
fn kernel_against_twin(window: &[&str], seg: u32, segments: usize) -> Vec<(&'static str, Gap)> {
    let dir = tempfile::tempdir().unwrap();
    let named = branches::cases(dir.path(), window, &[]);
    let cases: Vec<Case> = named.iter().map(|(_, c)| c.clone()).collect();
    let stepped = ensemble::common_step(&cases).unwrap().0;
    let plan = ensemble::common_plan(&stepped).unwrap();
    let vs: Vec<Variant> = stepped.iter().map(|c| Variant::prepare(c, &plan).unwrap()).collect();
    let params: Vec<_> = vs.iter().map(|v| v.gpu).collect();
    let surfaces: Vec<_> = vs.iter().map(|v| v.surfaces).collect();
    let mut state: Vec<VariantState> = vs.iter().map(|v| v.init.clone()).collect();
    let ctx = context::open(true).unwrap().expect("no wgpu adapter: install Mesa's Vulkan drivers or run scripts/test");
    let mut kernel = GpuEngine::new(ctx).unwrap();
    kernel.load(&params, &surfaces, &state, &plan).unwrap();
    let mut twin = CpuTwin::new();
    let mut worst = vec![Gap::default(); vs.len()];
    for s in plan.segments(seg).into_iter().take(segments) {
        twin.load(&params, &surfaces, &state, &plan).unwrap();
        twin.submit(s.clone(), true).unwrap();
        kernel.submit(s, true).unwrap();
        let t = twin.collect().unwrap().snapshot.unwrap();
        let k = kernel.collect().unwrap().snapshot.unwrap();
        // Each difference in ulps of the largest magnitude its variable (a body's: its group)
        // takes over every ball and branch: a variable at rest but for noise (a ring's tilt
        // without a moment, a ball's ṙ in steady rolling) has no scale of its own.
        let ball_scale: Vec<f32> = (0..k[0].balls[0].y.len()).map(|i| k.iter().flat_map(|v| v.balls.iter().map(move |bl| bl.y[i].abs())).fold(0.0, f32::max)).collect();
        let body_scale: Vec<f32> = groups(k[0].bodies.y.len()).into_iter().map(|r| k.iter().flat_map(|v| r.clone().map(|i| v.bodies.y[i].abs())).fold(0.0, f32::max)).collect();
        for (i, (a, b)) in k.iter().zip(&t).enumerate() {
            assert_eq!(a.bodies.status, 0, "{}: the kernel's run diverged", named[i].0);
            assert_eq!(b.bodies.status, 0, "{}: the twin's run diverged", named[i].0);
            let g = gap(a, b, &ball_scale, &body_scale);
            let w = &mut worst[i];
            if g.ulps >= w.ulps {
                *w = Gap { differ: w.differ + g.differ, values: w.values + g.values, ..g };
            } else {
                w.differ += g.differ;
                w.values += g.values;
            }
        }
        state = k;
    }
    named.iter().map(|(n, _)| *n).zip(worst).collect()
}

fn report(gaps: &[(&'static str, Gap)]) {
    for (name, g) in gaps {
        println!("{name:>28}: worst {:.1} ulp ({}), {} of {} values not bit-identical", g.ulps, g.var, g.differ, g.values);
    }
}

/// Kernel and twin are not bit-identical: the built-in pow, exp, log, normalize
/// and division are the driver's, the model and the shaders still differ in
/// operation order in places, and the driver may contract a·b + c. Measured
/// over 25-step segments on lavapipe: at most 61 ulp (21–61 per branch). A
/// sine off by 10⁻⁴ of its cubic coefficient in the twin alone gives 5493 ulp.
const BOUND_ULPS: f64 = 256.0;

#[test]
fn kernel_agrees_with_its_twin_on_every_branch() {
    // 20 segments of 25 steps from the quasi-static start (a few seconds on lavapipe).
    let gaps = kernel_against_twin(&["simulation.settle_s=0.002", "simulation.duration_s=0.002"], 25, 20);
    report(&gaps);
    for (name, g) in gaps {
        assert!(g.ulps <= BOUND_ULPS, "{name}: kernel and twin {:.1} ulp apart in a {} variable", g.ulps, g.var);
    }
}
