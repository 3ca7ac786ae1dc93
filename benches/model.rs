//! The f64 reference model: ball-RK4-steps per second on one core, and the
//! speed-up of independent variants run in parallel with rayon.
//!
//! Throughput is reported in elements = balls × RK4 steps. The parallel
//! efficiency is throughput(threads = 2) / (2 × throughput(threads = 1)).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rayon::prelude::*;

use ballpass::config::load_case;
use ballpass::integrate::Rk4;
use ballpass::ensemble::cost;
use ballpass::model::{Model, Params};
use ballpass::quasistatic;

struct Bearing {
    model: Model<f64>,
    y: Vec<f64>,
    rk: Rk4<f64>,
    t: f64,
}

impl Bearing {
    fn new(rpm: f64) -> Self {
        let case = load_case(Some("niu2015"), None, &[format!("operating.shaft_rpm={rpm}")]).unwrap();
        let p = Params::from_case(&case).unwrap();
        let qs = quasistatic::solve(&p, Default::default()).unwrap();
        let model = Model::new(p.clone());
        let y = qs.initial_state(&p, &model.layout);
        let n = y.len();
        Self { model, y, rk: Rk4::new(n), t: 0.0 }
    }

    fn steps(&mut self, n: usize) {
        let h = 1e-6;
        let model = &self.model;
        let mut f = |t: f64, y: &[f64], d: &mut [f64], _: bool| model.derivative(t, y, d, None);
        for _ in 0..n {
            self.rk.step(&mut f, self.t, h, &mut self.y);
            self.t += h;
        }
    }
}

fn single_core(c: &mut Criterion) {
    let steps = 2000;
    let mut g = c.benchmark_group("rk4_f64_one_core");
    g.throughput(Throughput::Elements(14 * steps as u64));
    let w = cost::table1();
    eprintln!("counted work: {:.0} flops, {:.1} sqrt, {:.1} transcendental per ball-RK4-step ({} strips, Model<Counted>)", w.flops, w.sqrts, w.transcendentals, w.strips);
    let mut b = Bearing::new(15000.0);
    b.steps(1000); // past the start transient
    g.bench_function("table1_15000rpm", |bench| bench.iter(|| b.steps(steps)));
    g.finish();
}

fn parallel(c: &mut Criterion) {
    let steps = 1000;
    let variants = 8;
    let mut g = c.benchmark_group("rk4_f64_parallel_variants");
    g.throughput(Throughput::Elements((variants * 14 * steps) as u64));
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let mut bs: Vec<Bearing> = (0..variants).map(|i| Bearing::new(9000.0 + 1000.0 * i as f64)).collect();
        g.bench_with_input(BenchmarkId::new("threads", threads), &threads, |bench, _| {
            bench.iter(|| pool.install(|| bs.par_iter_mut().for_each(|b| b.steps(steps))))
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).measurement_time(std::time::Duration::from_secs(8));
    targets = single_core, parallel
}
criterion_main!(benches);
