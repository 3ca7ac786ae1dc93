//! NumPy `.npy` arrays (via npyz): what numpy and pandas open directly.

use std::io::Cursor;
use std::path::Path;

use npyz::WriterBuilder;

fn encode<T: npyz::Serialize + npyz::AutoSerialize + Copy>(shape: &[u64], data: &[T]) -> std::io::Result<Vec<u8>> {
    let mut buf = Vec::new();
    {
        let mut w = npyz::WriteOptions::<T>::new().default_dtype().shape(shape).writer(Cursor::new(&mut buf)).begin_nd()?;
        w.extend(data.iter().copied())?;
        w.finish()?;
    }
    Ok(buf)
}

/// A 1-D float64 array.
pub fn write_f64(path: &Path, data: &[f64]) -> std::io::Result<()> {
    super::write_atomic(path, &encode(&[data.len() as u64], data)?)
}

/// A C-ordered 2-D float32 array of `rows` × `data.len()/rows`.
pub fn write_f32_2d(path: &Path, rows: usize, data: &[f32]) -> std::io::Result<()> {
    let cols = data.len().checked_div(rows).unwrap_or(0);
    assert_eq!(rows * cols, data.len(), "ragged 2-D array");
    super::write_atomic(path, &encode(&[rows as u64, cols as u64], data)?)
}

/// A C-ordered 2-D float64 array.
pub fn write_f64_2d(path: &Path, rows: usize, data: &[f64]) -> std::io::Result<()> {
    let cols = data.len().checked_div(rows).unwrap_or(0);
    assert_eq!(rows * cols, data.len(), "ragged 2-D array");
    super::write_atomic(path, &encode(&[rows as u64, cols as u64], data)?)
}

/// An array read back as f64, with its shape. Accepts float and integer dtypes.
#[derive(Clone, Debug, PartialEq)]
pub struct Array {
    pub shape: Vec<usize>,
    pub data: Vec<f64>,
}

#[derive(Debug, thiserror::Error)]
pub enum NpyError {
    #[error("cannot read {path}: {message}")]
    Io { path: String, message: String },
    #[error("{path}: unsupported .npy dtype {dtype} (expected a float or integer array)")]
    Dtype { path: String, dtype: String },
    #[error("{path}: Fortran-ordered arrays are not supported; save with np.ascontiguousarray")]
    Order { path: String },
}

pub fn read(path: &Path) -> Result<Array, NpyError> {
    let p = path.display().to_string();
    let io = |e: std::io::Error| NpyError::Io { path: p.clone(), message: e.to_string() };
    let bytes = std::fs::read(path).map_err(io)?;
    let npy = npyz::NpyFile::new(&bytes[..]).map_err(io)?;
    if npy.order() == npyz::Order::Fortran && npy.shape().len() > 1 {
        return Err(NpyError::Order { path: p });
    }
    let shape: Vec<usize> = npy.shape().iter().map(|&s| s as usize).collect();
    let dtype = npy.dtype();
    let descr = match &dtype {
        npyz::DType::Plain(ts) => ts.to_string(),
        other => format!("{other:?}"),
    };
    let data: Vec<f64> = match descr.trim_start_matches(['<', '>', '|', '=']) {
        "f8" => npy.into_vec::<f64>().map_err(io)?,
        "f4" => npy.into_vec::<f32>().map_err(io)?.into_iter().map(f64::from).collect(),
        "i8" => npy.into_vec::<i64>().map_err(io)?.into_iter().map(|v| v as f64).collect(),
        "i4" => npy.into_vec::<i32>().map_err(io)?.into_iter().map(f64::from).collect(),
        "i2" => npy.into_vec::<i16>().map_err(io)?.into_iter().map(f64::from).collect(),
        "u2" => npy.into_vec::<u16>().map_err(io)?.into_iter().map(f64::from).collect(),
        _ => return Err(NpyError::Dtype { path: p, dtype: descr }),
    };
    Ok(Array { shape, data })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.npy");
        write_f64(&p, &[1.0, 2.5, -3.0]).unwrap();
        let a = read(&p).unwrap();
        assert_eq!(a.shape, vec![3]);
        assert_eq!(a.data, vec![1.0, 2.5, -3.0]);
        let q = dir.path().join("b.npy");
        write_f32_2d(&q, 2, &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]).unwrap();
        let b = read(&q).unwrap();
        assert_eq!(b.shape, vec![2, 3]);
        assert_eq!(b.data[5], 6.0);
    }
}
