//! Rational resampling of a record (rubato's FFT resampler, anti-aliased),
//! with its block delay removed (a fixed half-input-sample offset remains:
//! irrelevant for the datasets it serves, which never align to absolute time).

use rubato::{FftFixedInOut, Resampler};

/// `x` at `fs_in` Hz resampled to `fs_out` Hz (both whole numbers of Hz).
pub fn resample(x: &[f64], fs_in: usize, fs_out: usize) -> Result<Vec<f64>, String> {
    if fs_in == fs_out {
        return Ok(x.to_vec());
    }
    let mut r = FftFixedInOut::<f64>::new(fs_in, fs_out, 1024, 1).map_err(|e| e.to_string())?;
    let want = (x.len() as f64 * fs_out as f64 / fs_in as f64).round() as usize;
    let delay = r.output_delay();
    let mut out = Vec::with_capacity(want + delay + 4096);
    let mut pos = 0;
    while out.len() < want + delay {
        let n = r.input_frames_next();
        let mut chunk = vec![0.0; n];
        if pos < x.len() {
            let m = n.min(x.len() - pos);
            chunk[..m].copy_from_slice(&x[pos..pos + m]);
        }
        pos += n;
        let y = r.process(&[chunk], None).map_err(|e| e.to_string())?;
        out.extend_from_slice(&y[0]);
    }
    Ok(out[delay..delay + want].to_vec())
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_tone_keeps_its_frequency_and_amplitude() {
        let (fi, fo) = (50_000usize, 25_600usize);
        let f = 3_000.0;
        let x: Vec<f64> = (0..50_000).map(|i| (std::f64::consts::TAU * f * i as f64 / fi as f64).sin()).collect();
        let y = super::resample(&x, fi, fo).unwrap();
        assert_eq!(y.len(), 25_600);
        // Amplitude and frequency kept: correlate with a tone at the output rate.
        let (mut s, mut c, mut e) = (0.0, 0.0, 0.0);
        for (k, v) in y.iter().enumerate().skip(200).take(25_000) {
            let t = std::f64::consts::TAU * f * k as f64 / fo as f64;
            s += v * t.sin();
            c += v * t.cos();
            e += v * v;
        }
        let amp = 2.0 * (s * s + c * c).sqrt() / 25_000.0;
        assert!((amp - 1.0).abs() < 1e-3, "amplitude {amp}");
        // All the power is in that tone (no alias, no distortion).
        assert!((e / 25_000.0 - 0.5).abs() < 1e-3, "power {}", e / 25_000.0);
        // An alias-prone tone above the new Nyquist is removed.
        let hi: Vec<f64> = (0..50_000).map(|i| (std::f64::consts::TAU * 15_000.0 * i as f64 / fi as f64).sin()).collect();
        let yh = super::resample(&hi, fi, fo).unwrap();
        let p = yh[200..25_000].iter().map(|v| v * v).sum::<f64>() / 24_800.0;
        assert!(p < 1e-6, "alias power {p}");
    }
}
