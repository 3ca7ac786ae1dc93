//! One ball crossing a defect, at every step: the data of the paper's
//! Figs. 9–10 (contact forces, housing acceleration and orbit speed against
//! shaft revolutions).

use std::collections::VecDeque;

use crate::model::dynamics::{BallProbe, DefectProbe};

#[derive(Clone, Debug)]
struct Row {
    t: f64,
    acc: [f64; 2],
    orbit: Vec<f64>,
    balls: Vec<BallProbe<f64>>,
}

/// The first crossing after `from_time`, from `pre` steps before the
/// contact enters the pit to `post` steps after.
#[derive(Clone, Debug)]
pub struct Capture {
    pre: usize,
    post: usize,
    from_time: f64,
    ring: VecDeque<Row>,
    chosen: Option<(usize, usize, usize)>,
    rows: Vec<Row>,
    was_in: Vec<[bool; 2]>,
}

/// The captured series of one ball (step rate).
#[derive(Clone, Debug, Default)]
pub struct Crossing {
    pub ball: usize,
    pub race: &'static str,
    pub defect: usize,
    pub time_s: Vec<f64>,
    pub inner_load: Vec<f64>,
    pub outer_load: Vec<f64>,
    pub housing_acceleration_y: Vec<f64>,
    pub housing_acceleration_z: Vec<f64>,
    pub orbit_speed: Vec<f64>,
    /// −1 entry edge … +1 exit edge while over the pit, NaN elsewhere.
    pub progress: Vec<f64>,
    pub entry_edge_load: Vec<f64>,
    pub exit_edge_load: Vec<f64>,
    pub bottom_load: Vec<f64>,
}

impl Capture {
    pub fn new(balls: usize, pre: usize, post: usize, from_time: f64) -> Self {
        Self { pre, post, from_time, ring: VecDeque::with_capacity(pre + 1), chosen: None, rows: Vec::new(), was_in: vec![[false; 2]; balls] }
    }

    pub fn done(&self) -> bool {
        self.chosen.is_some() && self.rows.len() >= self.post
    }

    pub fn push(&mut self, t: f64, acc: [f64; 2], orbit: Vec<f64>, balls: &[BallProbe<f64>]) {
        if self.done() {
            return;
        }
        let row = Row { t, acc, orbit, balls: balls.to_vec() };
        if self.chosen.is_none() {
            for (j, b) in balls.iter().enumerate() {
                for (k, d) in [b.inner_defect, b.outer_defect].iter().enumerate() {
                    let now = d.defect >= 0;
                    if now && !self.was_in[j][k] && t >= self.from_time && self.chosen.is_none() {
                        self.chosen = Some((j, k, d.defect as usize));
                        self.rows.extend(self.ring.drain(..));
                    }
                    self.was_in[j][k] = now;
                }
            }
        }
        if self.chosen.is_some() {
            self.rows.push(row);
        } else {
            if self.ring.len() == self.pre {
                self.ring.pop_front();
            }
            self.ring.push_back(row);
        }
    }

    pub fn finish(self) -> Option<Crossing> {
        let (j, k, defect) = self.chosen?;
        let mut c = Crossing { ball: j + 1, race: if k == 0 { "inner" } else { "outer" }, defect, ..Default::default() };
        for r in &self.rows {
            let b = &r.balls[j];
            let d: &DefectProbe<f64> = if k == 0 { &b.inner_defect } else { &b.outer_defect };
            let here = d.defect == defect as i32;
            c.time_s.push(r.t);
            c.inner_load.push(b.inner_load);
            c.outer_load.push(b.outer_load);
            c.housing_acceleration_y.push(r.acc[0]);
            c.housing_acceleration_z.push(r.acc[1]);
            c.orbit_speed.push(r.orbit[j]);
            c.progress.push(if here { d.progress } else { f64::NAN });
            c.entry_edge_load.push(if here { d.entry_load } else { 0.0 });
            c.exit_edge_load.push(if here { d.exit_load } else { 0.0 });
            c.bottom_load.push(if here { d.bottom_load } else { 0.0 });
        }
        Some(c)
    }
}
