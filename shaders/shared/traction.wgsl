// Twin of src/model/traction.rs: μ(u)/u of the three traction curves.
#define_import_path ballpass::traction

// kind 0 simple: c = (μ∞, u_m); 1 Gupta: (A, B, C, D, u_ε); 2 smooth: (μ∞, u_m).
fn mu_over_u(kind: u32, mu_a: f32, mu_b: f32, mu_c: f32, mu_d: f32, mu_e: f32, u: f32) -> f32 {
    if kind == 0u {
        return mu_a / max(u, mu_b);
    }
    if kind == 1u {
        let ue = max(u, mu_e);
        return ((mu_a + mu_b * ue) * exp(-mu_c * ue) + mu_d) / ue;
    }
    let x = u / mu_b;
    if x < 1e-3 {
        return mu_a / mu_b * (1.0 - x * x / 3.0);
    }
    return mu_a * tanh(x) / u;
}

// μ(u)/u from u²: the simple curve's linear part needs no square root.
fn mu_over_u_sq(kind: u32, mu_a: f32, mu_b: f32, mu_c: f32, mu_d: f32, mu_e: f32, u_sq: f32) -> f32 {
    if kind == 0u && u_sq < mu_b * mu_b {
        return mu_a / mu_b;
    }
    return mu_over_u(kind, mu_a, mu_b, mu_c, mu_d, mu_e, sqrt(u_sq));
}
