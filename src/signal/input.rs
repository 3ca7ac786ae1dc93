//! Reading vibration signals: CSV (one numeric column, or the one named;
//! header optional), `.npy` (1-D, or 2-D as a batch of rows) and WAV (each
//! channel a row, or the one chosen). Values are checked here, so that a bad
//! file is reported by row and column rather than by sample index.

use std::path::Path;

/// Signals read from one file: one row per signal, all of one length.
#[derive(Clone, Debug, PartialEq)]
pub struct Signals {
    pub rows: Vec<Vec<f64>>,
    /// The sampling rate the file declares (WAV only).
    pub fs_hz: Option<f64>,
    /// What each row is, for messages: "column x", "row 3", "channel 1".
    pub names: Vec<String>,
}

#[derive(Debug, thiserror::Error)]
pub enum InputError {
    #[error("cannot read {path}: {message}")]
    Io { path: String, message: String },
    #[error("{path} holds no samples")]
    Empty { path: String },
    #[error("{path}: unknown file type; give a .csv (or .txt/.tsv), .npy or .wav file")]
    UnknownFormat { path: String },
    #[error("{path}, line {line}: {message}")]
    Csv { path: String, line: u64, message: String },
    #[error("{path}, line {line}, column {column}: `{text}` is not a number")]
    NotNumber { path: String, line: u64, column: String, text: String },
    #[error("{path}, {place}: {value} is not a valid sample (signals must be finite: no NaN or infinity)")]
    NonFinite { path: String, place: String, value: f64 },
    #[error("{path} has {count} columns ({columns}): choose one with --column NAME (or a 0-based index)")]
    ChooseColumn { path: String, count: usize, columns: String },
    #[error("{path} has no column `{name}`; its columns are: {columns}")]
    NoColumn { path: String, name: String, columns: String },
    #[error("{0}")]
    Npy(#[from] crate::io::npy::NpyError),
    #[error("{path}: a .npy array of shape {shape:?}; expected 1-D (one signal) or 2-D (one signal per row)")]
    NpyShape { path: String, shape: Vec<usize> },
    #[error("{path}: {message}")]
    Wav { path: String, message: String },
}

/// Reads the signals of `path`; `column` picks a CSV column (name or
/// 0-based index) or a WAV channel (index).
pub fn read_signals(path: &Path, column: Option<&str>) -> Result<Signals, InputError> {
    let ext = path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).unwrap_or_default();
    let p = path.display().to_string();
    if !path.exists() {
        return Err(InputError::Io { path: p, message: "no such file".into() });
    }
    let signals = match ext.as_str() {
        "csv" | "txt" | "tsv" | "dat" => read_csv(path, column, if ext == "tsv" { b'\t' } else { b',' })?,
        "npy" => read_npy(path)?,
        "wav" | "wave" => read_wav(path, column)?,
        _ => return Err(InputError::UnknownFormat { path: p }),
    };
    if signals.rows.iter().all(|r| r.is_empty()) {
        return Err(InputError::Empty { path: p });
    }
    Ok(signals)
}

fn read_csv(path: &Path, column: Option<&str>, delimiter: u8) -> Result<Signals, InputError> {
    let p = path.display().to_string();
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .delimiter(delimiter)
        .comment(Some(b'#'))
        .from_path(path)
        .map_err(|e| InputError::Io { path: p.clone(), message: e.to_string() })?;
    let mut records = reader.records();
    let csv_err = |e: csv::Error| {
        let line = e.position().map(|pos| pos.line()).unwrap_or(0);
        InputError::Csv { path: p.clone(), line, message: e.to_string() }
    };
    let Some(first) = records.next().transpose().map_err(csv_err)? else {
        return Err(InputError::Empty { path: p });
    };
    // A header is a first record with any field that is not a number.
    let is_header = first.iter().any(|f| f.parse::<f64>().is_err());
    let names: Vec<String> =
        if is_header { first.iter().map(str::to_string).collect() } else { (0..first.len()).map(|i| i.to_string()).collect() };
    let listing = names.join(", ");
    let index = match column {
        Some(c) => match names.iter().position(|n| n == c).or_else(|| names.iter().position(|n| n.eq_ignore_ascii_case(c))) {
            Some(i) => i,
            None => match c.parse::<usize>() {
                Ok(i) if i < names.len() => i,
                _ => return Err(InputError::NoColumn { path: p, name: c.into(), columns: listing }),
            },
        },
        None if names.len() == 1 => 0,
        None => return Err(InputError::ChooseColumn { path: p, count: names.len(), columns: listing }),
    };
    let column_name = names[index].clone();
    let mut values = Vec::new();
    let mut parse = |rec: &csv::StringRecord| -> Result<(), InputError> {
        let line = rec.position().map(|pos| pos.line()).unwrap_or(0);
        let text = rec.get(index).ok_or_else(|| InputError::Csv {
            path: p.clone(),
            line,
            message: format!("{} fields, column {} missing", rec.len(), column_name),
        })?;
        let v: f64 = text
            .parse()
            .map_err(|_| InputError::NotNumber { path: p.clone(), line, column: column_name.clone(), text: text.into() })?;
        if !v.is_finite() {
            return Err(InputError::NonFinite { path: p.clone(), place: format!("line {line}, column {column_name}"), value: v });
        }
        values.push(v);
        Ok(())
    };
    if !is_header {
        parse(&first)?;
    }
    for rec in records {
        let rec = rec.map_err(csv_err)?;
        if rec.iter().all(|f| f.is_empty()) {
            continue;
        }
        parse(&rec)?;
    }
    Ok(Signals { rows: vec![values], fs_hz: None, names: vec![format!("column {column_name}")] })
}

fn read_npy(path: &Path) -> Result<Signals, InputError> {
    let p = path.display().to_string();
    let a = crate::io::npy::read(path)?;
    let (rows, cols) = match a.shape.as_slice() {
        [n] => (1, *n),
        [r, c] => (*r, *c),
        _ => return Err(InputError::NpyShape { path: p, shape: a.shape }),
    };
    if let Some(i) = a.data.iter().position(|v| !v.is_finite()) {
        let place = if a.shape.len() == 1 { format!("sample {i}") } else { format!("row {}, sample {}", i / cols, i % cols) };
        return Err(InputError::NonFinite { path: p, place, value: a.data[i] });
    }
    let data = a.data;
    let rows_v: Vec<Vec<f64>> = if cols == 0 { vec![Vec::new(); rows.max(1)] } else { data.chunks(cols).map(<[f64]>::to_vec).collect() };
    let names = (0..rows_v.len()).map(|r| format!("row {r}")).collect();
    Ok(Signals { rows: rows_v, fs_hz: None, names })
}

fn read_wav(path: &Path, channel: Option<&str>) -> Result<Signals, InputError> {
    let p = path.display().to_string();
    let wav_err = |e: hound::Error| InputError::Wav { path: p.clone(), message: e.to_string() };
    let mut reader = hound::WavReader::open(path).map_err(wav_err)?;
    let spec = reader.spec();
    let channels = spec.channels as usize;
    let samples: Vec<f64> = match spec.sample_format {
        hound::SampleFormat::Float => reader.samples::<f32>().map(|s| s.map(f64::from)).collect::<Result<_, _>>().map_err(wav_err)?,
        hound::SampleFormat::Int => {
            // Full scale maps to ±1.
            let scale = 1.0 / (1u64 << (spec.bits_per_sample.max(1) - 1)) as f64;
            reader.samples::<i32>().map(|s| s.map(|v| v as f64 * scale)).collect::<Result<_, _>>().map_err(wav_err)?
        }
    };
    if let Some(i) = samples.iter().position(|v| !v.is_finite()) {
        return Err(InputError::NonFinite { path: p, place: format!("frame {}, channel {}", i / channels, i % channels), value: samples[i] });
    }
    let mut rows = vec![Vec::with_capacity(samples.len() / channels.max(1)); channels];
    for (i, v) in samples.into_iter().enumerate() {
        rows[i % channels].push(v);
    }
    let mut names: Vec<String> = (0..channels).map(|c| format!("channel {c}")).collect();
    if let Some(c) = channel {
        let i = c.parse::<usize>().ok().filter(|&i| i < channels).ok_or_else(|| InputError::Wav {
            path: p.clone(),
            message: format!("no channel `{c}`: the file has {channels} channel(s), 0 to {}", channels.saturating_sub(1)),
        })?;
        rows = vec![rows.swap_remove(i)];
        names = vec![names.swap_remove(i)];
    }
    Ok(Signals { rows, fs_hz: Some(spec.sample_rate as f64), names })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_with_and_without_header() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a.csv");
        std::fs::write(&a, "1.5\n-2\n3e-1\n").unwrap();
        assert_eq!(read_signals(&a, None).unwrap().rows, vec![vec![1.5, -2.0, 0.3]]);
        let b = dir.path().join("b.csv");
        std::fs::write(&b, "time,accel\n0,1\n0.1,2\n").unwrap();
        assert!(matches!(read_signals(&b, None), Err(InputError::ChooseColumn { count: 2, .. })));
        assert_eq!(read_signals(&b, Some("accel")).unwrap().rows, vec![vec![1.0, 2.0]]);
        assert_eq!(read_signals(&b, Some("0")).unwrap().rows, vec![vec![0.0, 0.1]]);
        assert!(matches!(read_signals(&b, Some("nope")), Err(InputError::NoColumn { .. })));
    }

    #[test]
    fn csv_nan_and_text_are_located() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a.csv");
        std::fs::write(&a, "x\n1\nNaN\n").unwrap();
        let e = read_signals(&a, None).unwrap_err().to_string();
        assert!(e.contains("line 3") && e.contains("NaN"), "{e}");
        std::fs::write(&a, "1\n2\nabc\n").unwrap();
        let e = read_signals(&a, None).unwrap_err().to_string();
        assert!(e.contains("line 3") && e.contains("abc"), "{e}");
    }

    #[test]
    fn npy_rows_and_wav_channels() {
        let dir = tempfile::tempdir().unwrap();
        let n = dir.path().join("b.npy");
        crate::io::npy::write_f64_2d(&n, 2, &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]).unwrap();
        let s = read_signals(&n, None).unwrap();
        assert_eq!(s.rows, vec![vec![1.0, 2.0, 3.0], vec![4.0, 5.0, 6.0]]);
        let w = dir.path().join("c.wav");
        let spec = hound::WavSpec { channels: 2, sample_rate: 8000, bits_per_sample: 16, sample_format: hound::SampleFormat::Int };
        let mut wr = hound::WavWriter::create(&w, spec).unwrap();
        for v in [16384i16, -16384, 0, 8192] {
            wr.write_sample(v).unwrap();
        }
        wr.finalize().unwrap();
        let s = read_signals(&w, None).unwrap();
        assert_eq!(s.fs_hz, Some(8000.0));
        assert_eq!(s.rows, vec![vec![0.5, 0.0], vec![-0.5, 0.25]]);
        assert_eq!(read_signals(&w, Some("1")).unwrap().rows, vec![vec![-0.5, 0.25]]);
    }

    #[test]
    fn unreadable_files_say_why() {
        let e = read_signals(Path::new("/nonexistent/x.csv"), None).unwrap_err().to_string();
        assert!(e.contains("/nonexistent/x.csv"), "{e}");
        let dir = tempfile::tempdir().unwrap();
        let q = dir.path().join("q.xyz");
        std::fs::write(&q, "1").unwrap();
        assert!(matches!(read_signals(&q, None), Err(InputError::UnknownFormat { .. })));
        let z = dir.path().join("z.npy");
        std::fs::write(&z, "not numpy").unwrap();
        assert!(read_signals(&z, None).is_err());
    }
}
