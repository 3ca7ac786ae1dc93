//! Criterion benchmarks of the envelope chain: a batch of synthetic
//! outer-race signals (Niu 2015 bearing, 15 000 r/min, 50 kHz) through
//! `Analyzer::analyze_batch`, with a fixed band and with the kurtogram.
//! Throughput is reported in signals/s. The full-size comparison with scipy
//! (256 × 2^18) is `scripts/bench-envelope`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};

use ballpass::bearing::Geometry;
use ballpass::config::load_case;
use ballpass::signal::envelope::{Analyzer, Band, EnvelopeConfig, FaultFrequencies};
use ballpass::signal::synth::SynthConfig;

fn faults() -> FaultFrequencies {
    let case = load_case(Some("niu2015"), None, &["operating.shaft_rpm=15000".to_string()]).unwrap();
    FaultFrequencies::from_geometry(&Geometry::from_config(&case.bearing).unwrap(), case.shaft_hz())
}

fn batch(signals: usize, len: usize, fs: f64, rate: f64) -> Vec<Vec<f64>> {
    (0..signals)
        .map(|i| SynthConfig::outer(fs, len as f64 / fs, rate).len(len).resonance(8_000.0, 0.1).jitter(0.01).snr_db(-5.0).seed(i as u64).generate().signal)
        .collect()
}

fn envelope(c: &mut Criterion) {
    let fs = 50_000.0;
    let f = faults();
    let mut group = c.benchmark_group("envelope_batch");
    group.sample_size(10);
    for (signals, log2_len) in [(16usize, 16u32), (16, 18)] {
        let len = 1usize << log2_len;
        let data = batch(signals, len, fs, 0.97 * f.bpfo_hz);
        let rows: Vec<&[f64]> = data.iter().map(Vec::as_slice).collect();
        group.throughput(Throughput::Elements(signals as u64));
        for (name, band) in [("fixed", Band::Fixed { lo_hz: 5_000.0, hi_hz: 15_000.0 }), ("kurtogram", Band::Auto)] {
            let analyzer = Analyzer::new(len, fs, EnvelopeConfig { band, ..Default::default() }).unwrap();
            group.bench_with_input(BenchmarkId::new(name, format!("{signals}x2^{log2_len}")), &rows, |b, rows| {
                b.iter(|| analyzer.analyze_batch(rows, &[f]))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, envelope);
criterion_main!(benches);
