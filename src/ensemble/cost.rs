//! The census of the model's arithmetic (`model::cost`): RK4 steps of a
//! real case taken in `Model<Counted>`, spread over one passage period of its
//! defect, so that the mean includes the balls' share of pit crossings and
//! pocket contacts as a run meets them. The GFLOP/s of `ballpass bench` and
//! of `cargo bench --bench model` rest on `table1()`.

use std::sync::OnceLock;

use super::EnsembleError;
use crate::config::{load_case, Case, CaseError};
use crate::integrate::Rk4;
use crate::model::cost::BallStepCost;
use crate::model::counted::{counting, Counted, Counts};
use crate::model::params::DefectSite;
use crate::model::{Model, Params};
use crate::sim::SimError;

/// Counted steps per census, evenly spread over the passage period.
pub const SAMPLES: u32 = 64;
/// The step the bench measures at; a step's work does not depend on it
/// except through which contacts are closed.
pub const STEP_S: f64 = 1e-6;
/// The shaft speed of the middle of the bench's 6000–15000 r/min spread.
pub const SHAFT_RPM: f64 = 10500.0;

pub const TRACTIONS: [&str; 3] = ["simple", "gupta", "smooth"];

/// Defect kinds: name and the case keys that make it.
pub const DEFECTS: [(&str, &[&str]); 6] = [
    ("healthy", &[]),
    ("outer", &["defect.race=outer", "defect.angle_deg=100"]),
    ("inner", &["defect.race=inner", "defect.angle_deg=100"]),
    ("ball", &["defect.race=ball", "defect.angle_deg=90"]),
    ("outer point-mass", &["defect.race=outer", "defect.angle_deg=100", "defect.ball_model=point"]),
    ("inner point-mass", &["defect.race=inner", "defect.angle_deg=100", "defect.ball_model=point"]),
];

/// The Table-1 bearing at `SHAFT_RPM` with a traction model, a defect's
/// keys and a strip count.
pub fn case(traction: &str, defect: &[&str], strips: u32) -> Result<Case, CaseError> {
    let mut keys = vec![
        format!("operating.shaft_rpm={SHAFT_RPM}"),
        format!("simulation.step_s={STEP_S}"),
        format!("traction.model={traction}"),
        format!("traction.strips={strips}"),
    ];
    keys.extend(defect.iter().map(|k| k.to_string()));
    load_case(Some("niu2015"), None, &keys)
}

/// Work per ball-step of `case`, from its quasi-static start.
pub fn census(case: &Case) -> Result<BallStepCost, EnsembleError> {
    let p = Params::from_case(case).map_err(SimError::from)?;
    let qs = crate::quasistatic::solve_case(case, &p).map_err(SimError::from)?;
    let mut m = Model::new(p.clone());
    let mut y = qs.initial_state(&p, &m.layout);
    m.place_ball_spalls(&y);
    // One passage: of a ball over a race spall, or of a ball spall past a race.
    let f = crate::quasistatic::loaded_frequencies(&p, &qs);
    let hz = match p.defects.first().map(|d| d.site) {
        Some(DefectSite::Inner) => f.bpfi_hz,
        Some(DefectSite::Ball { .. }) => f.bsf_hz,
        _ => f.bpfo_hz,
    };
    let stride = ((1.0 / (hz * STEP_S)) / SAMPLES as f64).ceil().max(1.0) as u32;
    let mc = Model::new(m.params.to::<Counted>());
    let n = y.len();
    let (mut rk, mut rkc) = (Rk4::new(n), Rk4::new(n));
    let mut total = Counts::default();
    for s in 0..SAMPLES * stride {
        let t = s as f64 * STEP_S;
        if s % stride == 0 {
            // The counted step is the run's step: its values are f64's.
            let mut yc: Vec<Counted> = y.iter().map(|&v| Counted(v)).collect();
            let mut fc = |t: Counted, y: &[Counted], d: &mut [Counted], _: bool| mc.derivative(t, y, d, None);
            let ((), c) = counting(|| rkc.step(&mut fc, Counted(t), Counted(STEP_S), &mut yc));
            total = total + c;
            for (a, b) in y.iter_mut().zip(&yc) {
                *a = b.0;
            }
        } else {
            let mut f = |t: f64, y: &[f64], d: &mut [f64], _: bool| m.derivative(t, y, d, None);
            rk.step(&mut f, t, STEP_S, &mut y);
        }
    }
    Ok(BallStepCost::from_counts(&total, SAMPLES as u64, p.balls, p.strip_position.len()))
}

/// The bench's case: a healthy Table-1 bearing, simple traction, 11 strips
/// (counted once per process).
pub fn table1() -> &'static BallStepCost {
    static COST: OnceLock<BallStepCost> = OnceLock::new();
    COST.get_or_init(|| census(&case("simple", &[], 11).expect("Table-1 case")).expect("Table-1 census"))
}

/// Every traction model against every defect kind at `strips`.
pub fn table(strips: u32) -> Result<Vec<(String, String, BallStepCost)>, EnsembleError> {
    let mut out = Vec::new();
    for t in TRACTIONS {
        for (name, keys) in DEFECTS {
            let c = case(t, keys, strips).map_err(SimError::from)?;
            out.push((t.to_string(), name.to_string(), census(&c)?));
        }
    }
    Ok(out)
}
