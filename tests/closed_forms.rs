//! Closed forms: kinematic BPFs (docs/model.md §1), Hertz coefficients (§3, §10).

use ballpass::bearing::hertz::{effective_modulus, Curvature, HertzContact};
use ballpass::bearing::kinematics::KinematicFrequencies;
use ballpass::bearing::Geometry;
use ballpass::config::load_case;
use ballpass::model::params::race_hertz;

fn geometry(preset: &str) -> Geometry {
    Geometry::from_config(&load_case(Some(preset), None, &[]).unwrap().bearing).unwrap()
}

#[test]
fn kinematic_bpfs_of_table1_bearing() {
    let k = KinematicFrequencies::at_free_angle(&geometry("niu2015"), 250.0);
    assert!((k.bpfo_hz - 1475.04).abs() < 0.005, "BPFO {}", k.bpfo_hz);
    assert!((k.bpfi_hz - 2024.96).abs() < 0.005, "BPFI {}", k.bpfi_hz);
    // Identities: BPFO + BPFI = z f_s, FTF = BPFO / z.
    assert!((k.bpfo_hz + k.bpfi_hz - 14.0 * 250.0).abs() < 1e-9);
    assert!((k.ftf_hz - k.bpfo_hz / 14.0).abs() < 1e-12);
}

#[test]
fn kinematic_bpfs_of_cwru_bearing() {
    // SKF 6205 at 1797 r/min: the widely quoted 3.5848, 5.4152, 4.7135 (BSF ×2 = 2.357 × 2) multiples of f_s.
    let fs = 1797.0 / 60.0;
    let k = KinematicFrequencies::at_free_angle(&geometry("skf6205"), fs);
    assert!((k.bpfo_hz / fs - 3.5848).abs() < 2e-4, "{}", k.bpfo_hz / fs);
    assert!((k.bpfi_hz / fs - 5.4152).abs() < 2e-4, "{}", k.bpfi_hz / fs);
    assert!((k.bsf_hz / fs - 2.357).abs() < 1e-3, "{}", k.bsf_hz / fs);
}

#[test]
fn hertz_fits_against_exact_solution() {
    // docs/model.md §3 check: E = 208 GPa, ν = 0.3, D = 12.7 mm, d_m = 70 mm, f = 0.52, α = 0.
    let e = effective_modulus(208e9, 0.3, 208e9, 0.3);
    let gamma = 12.7 / 70.0;
    for (inner, expect) in [(true, 3.2e10), (false, 3.4e10)] {
        let c = Curvature::ball_race(12.7e-3, gamma, 0.52, inner);
        let fit = HertzContact::hamrock_brewe(c, e);
        let exact = HertzContact::exact(c, e);
        let (kf, ke) = (fit.stiffness(), exact.stiffness());
        println!("inner={inner}: K fit {kf:.4e}, exact {ke:.4e}, k {:.4}/{:.4}", fit.ellipticity, exact.ellipticity);
        assert!((kf - ke).abs() / ke < 0.02, "fit {kf:e} vs exact {ke:e}");
        assert!((ke - expect).abs() / expect < 0.04, "exact {ke:e} vs ≈{expect:e}");
        // Semi-axes agree too, and a/b is the ellipticity.
        let (af, bf) = fit.semi_axes(300.0);
        let (ae, be) = exact.semi_axes(300.0);
        assert!((af - ae).abs() / ae < 0.03 && (bf - be).abs() / be < 0.03);
        // The approach from the pressure on the half-spaces (Johnson, Contact Mechanics, §3.4):
        // δ = p0 b K(e) / E*, with p0 = 3Q/(2πab), e² = 1 − b²/a² and E* = E'/2 — a route
        // through the semi-axes and a quadrature of K, independent of the stiffness formula.
        for q in [30.0, 300.0, 3000.0] {
            let (a, b) = exact.semi_axes(q);
            let p0 = 3.0 * q / (2.0 * std::f64::consts::PI * a * b);
            let delta = p0 * b * elliptic_k_by_quadrature(1.0 - (b / a).powi(2)) / (0.5 * e);
            let d = exact.deflection(q);
            assert!((delta - d).abs() / d < 1e-6, "Q {q}: δ from the pressure {delta:e} vs the load law {d:e}");
        }
    }
}

#[test]
fn exact_hertz_reduces_to_sphere_on_sphere() {
    // Equal curvatures: a circle of Johnson's radius a = (3 Q R_J / 4E*)^⅓ with R_J = 2R
    // (R the curvature-sum radius used here) and E* = E'/2, i.e. a = (3 Q R / E')^⅓.
    let e = effective_modulus(200e9, 0.3, 200e9, 0.3);
    let c = Curvature { rx: 0.01, ry: 0.01 };
    let h = HertzContact::exact(c, e);
    assert!((h.ellipticity - 1.0).abs() < 1e-9);
    let (a, b) = h.semi_axes(100.0);
    let r = c.effective_radius();
    let expect = (3.0 * 100.0 * r / e).cbrt();
    assert!((a - expect).abs() / expect < 1e-9 && (b - expect).abs() / expect < 1e-9, "{a} {expect}");
}

#[test]
fn table1_checkpoints_of_model_md_section_10() {
    let g = geometry("niu2015");
    assert!((g.ball_mass() - 8.31e-3).abs() < 0.005e-3, "{}", g.ball_mass());
    assert!((g.ball_inertia() - 1.341e-7).abs() < 0.001e-7, "{}", g.ball_inertia());
    let (hi, ho) = race_hertz(&g);
    assert!((hi.stiffness() - 3.087e10).abs() < 0.002e10, "K_i {}", hi.stiffness());
    assert!((ho.stiffness() - 3.202e10).abs() < 0.002e10, "K_o {}", ho.stiffness());
    let mut g0 = g.clone();
    g0.contact_angle = 0.0;
    let (hi0, ho0) = race_hertz(&g0);
    assert!((hi0.stiffness() - 3.078e10).abs() < 0.002e10, "K_i(0) {}", hi0.stiffness());
    assert!((ho0.stiffness() - 3.210e10).abs() < 0.002e10, "K_o(0) {}", ho0.stiffness());
}

#[test]
fn strip_loads_sum_to_one_and_follow_the_ellipse() {
    let (pos, w) = ballpass::model::params::strips(11);
    assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-14);
    assert!(pos.iter().zip(pos.iter().rev()).all(|(a, b)| (a + b).abs() < 1e-14));
    assert!(w[5] > w[4] && w[4] > w[0]);
    // Midpoint share ≈ (3/4)(1 − s²)·(2/11).
    assert!((w[5] - 0.75 * 2.0 / 11.0).abs() < 0.01 * w[5]);
}

/// K(m) = ∫₀^{π/2} dθ / √(1 − m sin²θ) by composite Simpson's rule.
fn elliptic_k_by_quadrature(m: f64) -> f64 {
    let n = 2000;
    let h = 0.5 * std::f64::consts::PI / n as f64;
    let f = |t: f64| 1.0 / (1.0 - m * t.sin().powi(2)).sqrt();
    let inner: f64 = (1..n).map(|i| f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 }).sum();
    (f(0.0) + inner + f(n as f64 * h)) * h / 3.0
}
