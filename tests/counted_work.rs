//! The flop counts behind the GFLOP/s figures: the counting scalar counts
//! what it is asked to, a counted step is the real step, the census follows
//! the model (strips, traction curves, defects), and `bench --json` reports
//! the census.

use std::process::Command;

use ballpass::ensemble::cost::{case, census, table1, DEFECTS};
use ballpass::integrate::Rk4;
use ballpass::model::counted::{counting, Counted, Op};
use ballpass::model::{Model, Params};
use nalgebra::{ComplexField, RealField};

#[test]
fn each_kind_is_counted_once_per_operation() {
    let (a, b, c, d) = (Counted(2.0), Counted(3.0), Counted(0.5), Counted(4.0));
    let (r, n) = counting(|| {
        let x = (a * b + c - d) / d;
        let m = if a < b { RealField::max(x, c) } else { x };
        let (s, co) = m.sin_cos();
        (s * co).sqrt() + m.atan2(d).tanh()
    });
    let x: f64 = (2.0 * 3.0 + 0.5 - 4.0) / 4.0;
    let m = x.max(0.5);
    let (s, co) = m.sin_cos();
    assert_eq!(r.0, (s * co).sqrt() + m.atan2(4.0).tanh(), "the values are f64's");
    let want = [(Op::Add, 3), (Op::Mul, 2), (Op::Div, 1), (Op::Cmp, 2), (Op::Sqrt, 1), (Op::SinCos, 1), (Op::Atan2, 1), (Op::Hyperbolic, 1)];
    for (op, k) in want {
        assert_eq!(n.get(op), k, "{}", op.name());
    }
    assert_eq!((n.flops(), n.transcendentals(), n.sqrts()), (8, 3, 1));
}

#[test]
fn nalgebra_vectors_count_their_arithmetic() {
    let v = nalgebra::Vector3::new(Counted(1.0), Counted(2.0), Counted(2.0));
    let w = nalgebra::Vector3::new(Counted(0.5), Counted(-1.0), Counted(3.0));
    let (r, n) = counting(|| (v.cross(&w).dot(&v), v.norm()));
    assert_eq!((r.0 .0, r.1 .0), (0.0, 3.0));
    // Cross: 6 × and 3 −; dot: 3 × and 2 +; norm: 3 squares summed from zero, one root.
    assert_eq!((n.get(Op::Mul), n.get(Op::Add), n.sqrts()), (12, 8, 1), "{n:?}");
}

/// A Table-1 model and its quasi-static start for `keys`.
fn start(traction: &str, defect: &[&str]) -> (Model<f64>, Vec<f64>) {
    let c = case(traction, defect, 11).unwrap();
    let p = Params::from_case(&c).unwrap();
    let qs = ballpass::quasistatic::solve_case(&c, &p).unwrap();
    let mut m = Model::new(p.clone());
    let y = qs.initial_state(&p, &m.layout);
    m.place_ball_spalls(&y);
    (m, y)
}

#[test]
fn a_counted_step_is_the_f64_step() {
    for (traction, defect) in [("simple", DEFECTS[0].1), ("smooth", DEFECTS[1].1), ("gupta", DEFECTS[3].1)] {
        let (m, mut y) = start(traction, defect);
        let mc = Model::new(m.params.to::<Counted>());
        let mut yc: Vec<Counted> = y.iter().map(|&v| Counted(v)).collect();
        let (mut rk, mut rkc) = (Rk4::new(y.len()), Rk4::new(y.len()));
        for i in 0..20 {
            let t = i as f64 * 1e-6;
            rk.step(&mut |t: f64, y: &[f64], d: &mut [f64], _: bool| m.derivative(t, y, d, None), t, 1e-6, &mut y);
            rkc.step(&mut |t: Counted, y: &[Counted], d: &mut [Counted], _: bool| mc.derivative(t, y, d, None), Counted(t), Counted(1e-6), &mut yc);
        }
        for (k, (a, b)) in y.iter().zip(&yc).enumerate() {
            assert_eq!(a.to_bits(), b.0.to_bits(), "{traction} {defect:?}: state {k} {a} vs {}", b.0);
        }
    }
}

#[test]
fn each_strip_adds_the_work_of_the_strip_loop() {
    let (c11, c5) = (census(&case("simple", &[], 11).unwrap()).unwrap(), census(&case("simple", &[], 5).unwrap()).unwrap());
    // Two contacts, four evaluations per step. The loop body of
    // contact::traction_at: 40 ×, 31 ±, one ÷ and one comparison in the
    // linear part of the simple curve (73 flops); a second comparison and a
    // root once it saturates (74).
    let per_strip = (c11.flops - c5.flops) / (6.0 * 2.0 * 4.0);
    assert!((72.9..=74.1).contains(&per_strip), "{per_strip} flops per strip ({} at 11, {} at 5)", c11.flops, c5.flops);
    assert_eq!((c11.strips, c5.strips), (11, 5));
}

#[test]
fn traction_curves_and_defects_cost_what_they_evaluate() {
    let simple = census(&case("simple", &[], 11).unwrap()).unwrap();
    let smooth = census(&case("smooth", &[], 11).unwrap()).unwrap();
    let gupta = census(&case("gupta", &[], 11).unwrap()).unwrap();
    // One exp (Gupta) per strip of each loaded contact and evaluation: 11 × 2 × 4;
    // one tanh (smooth) likewise, but for strips slipping below 10⁻³ u_m (its series).
    assert_eq!(gupta.op("exp"), 88.0, "{gupta:?}");
    let tanh = smooth.op("hyperbolic");
    assert!((87.0..=88.0).contains(&tanh), "{smooth:?}");
    assert_eq!(simple.op("hyperbolic") + simple.op("exp"), 0.0);
    assert!(smooth.flops + smooth.sqrts + smooth.transcendentals > simple.flops + simple.sqrts + simple.transcendentals);
    // A spall adds its rejection test to every contact, and pit geometry where a ball is over it.
    for (name, keys) in &DEFECTS[1..] {
        let d = census(&case("simple", keys, 11).unwrap()).unwrap();
        assert!(d.flops > simple.flops, "{name}: {} vs healthy {}", d.flops, simple.flops);
    }
}

#[test]
fn bench_json_reports_the_census() {
    let out = Command::new(env!("CARGO_BIN_EXE_ballpass"))
        // 32 steps of two variants (the fewest a measurement takes): far below a ball pass,
        // which the measured cases' records must still see.
        .args(["bench", "--variants", "2", "--budget", "1000", "--cpu", "false", "--json"])
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let w = table1();
    assert_eq!(j["flops_per_ball_step"].as_f64(), Some(w.flops));
    assert_eq!(j["sqrts_per_ball_step"].as_f64(), Some(w.sqrts));
    assert_eq!(j["transcendentals_per_ball_step"].as_f64(), Some(w.transcendentals));
    assert_eq!(j["counted_work"]["strips"], 11);
    // The kernels' GFLOP/s are their ball-steps per second times the census.
    if let Some(k) = j["rows"][0]["kernel"].as_object() {
        let (bs, gf) = (k["ball_steps_per_second"].as_f64().unwrap(), k["gflops"].as_f64().unwrap());
        assert!((gf - bs * w.flops * 1e-9).abs() <= 1e-12 * gf, "{gf} vs {bs} × {}", w.flops);
    }
}

#[test]
fn every_traction_and_defect_has_a_census() {
    let t = ballpass::ensemble::cost::table(11).unwrap();
    assert_eq!(t.len(), 18);
    eprintln!("{:>8} {:>17} {:>9} {:>7} {:>9}", "traction", "defect", "flops", "sqrt", "transc.");
    for (traction, defect, c) in &t {
        eprintln!("{traction:>8} {defect:>17} {:>9.1} {:>7.2} {:>9.2}", c.flops, c.sqrts, c.transcendentals);
        assert!(c.flops.is_finite() && c.flops > 5000.0, "{traction} {defect}: {c:?}");
    }
}
