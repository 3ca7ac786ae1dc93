//! A small columnar table (one row per variant or example) written as CSV
//! and Parquet, so that pandas reads it with `read_csv` or `read_parquet`.

use std::path::Path;
use std::sync::Arc;

use parquet::basic::{Compression, LogicalType, Repetition, Type as Physical};
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;

#[derive(Clone, Debug, PartialEq)]
pub enum Column {
    F64(Vec<Option<f64>>),
    I64(Vec<Option<i64>>),
    Str(Vec<Option<String>>),
}

impl Column {
    pub fn len(&self) -> usize {
        match self {
            Column::F64(v) => v.len(),
            Column::I64(v) => v.len(),
            Column::Str(v) => v.len(),
        }
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    pub columns: Vec<(String, Column)>,
}

impl Table {
    pub fn rows(&self) -> usize {
        self.columns.first().map(|(_, c)| c.len()).unwrap_or(0)
    }

    /// A table from rows of JSON objects: numbers become float64 (integers
    /// int64 when every value is one), strings and booleans text; missing
    /// keys are nulls. Columns keep their first appearance order.
    pub fn from_json_rows(rows: &[serde_json::Value]) -> Self {
        let mut names: Vec<String> = Vec::new();
        for r in rows {
            if let Some(o) = r.as_object() {
                for (k, v) in o {
                    if !v.is_object() && !v.is_array() && !names.contains(k) {
                        names.push(k.clone());
                    }
                }
            }
        }
        let columns = names
            .into_iter()
            .map(|n| {
                let vals: Vec<Option<&serde_json::Value>> = rows.iter().map(|r| r.get(&n).filter(|v| !v.is_null())).collect();
                let numeric = vals.iter().all(|v| v.is_none_or(|v| v.is_number()));
                let integer = numeric && vals.iter().all(|v| v.is_none_or(|v| v.is_i64() || v.is_u64()));
                let col = if integer && vals.iter().any(|v| v.is_some()) {
                    Column::I64(vals.iter().map(|v| v.and_then(|v| v.as_i64())).collect())
                } else if numeric {
                    Column::F64(vals.iter().map(|v| v.and_then(|v| v.as_f64())).collect())
                } else {
                    Column::Str(
                        vals.iter()
                            .map(|v| v.map(|v| match v {
                                serde_json::Value::String(s) => s.clone(),
                                other => other.to_string(),
                            }))
                            .collect(),
                    )
                };
                (n, col)
            })
            .collect();
        Table { columns }
    }

    pub fn to_csv(&self) -> anyhow::Result<Vec<u8>> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(self.columns.iter().map(|(n, _)| n.as_str()))?;
        for i in 0..self.rows() {
            let row: Vec<String> = self
                .columns
                .iter()
                .map(|(_, c)| match c {
                    Column::F64(v) => v[i].map(|x| format!("{x}")).unwrap_or_default(),
                    Column::I64(v) => v[i].map(|x| x.to_string()).unwrap_or_default(),
                    Column::Str(v) => v[i].clone().unwrap_or_default(),
                })
                .collect();
            w.write_record(&row)?;
        }
        Ok(w.into_inner()?)
    }

    pub fn to_parquet(&self) -> anyhow::Result<Vec<u8>> {
        let fields: Vec<Arc<Type>> = self
            .columns
            .iter()
            .map(|(n, c)| {
                let (phys, logical) = match c {
                    Column::F64(_) => (Physical::DOUBLE, None),
                    Column::I64(_) => (Physical::INT64, None),
                    Column::Str(_) => (Physical::BYTE_ARRAY, Some(LogicalType::String)),
                };
                Arc::new(Type::primitive_type_builder(n, phys).with_repetition(Repetition::OPTIONAL).with_logical_type(logical).build().expect("column type"))
            })
            .collect();
        let schema = Arc::new(Type::group_type_builder("schema").with_fields(fields).build()?);
        let props = Arc::new(WriterProperties::builder().set_compression(Compression::UNCOMPRESSED).build());
        let mut buf = Vec::new();
        {
            let mut w = SerializedFileWriter::new(&mut buf, schema, props)?;
            let mut rg = w.next_row_group()?;
            for (_, c) in &self.columns {
                let mut col = rg.next_column()?.expect("one writer per column");
                match c {
                    Column::F64(v) => {
                        let (vals, defs) = split(v);
                        col.typed::<DoubleType>().write_batch(&vals, Some(&defs), None)?;
                    }
                    Column::I64(v) => {
                        let (vals, defs) = split(v);
                        col.typed::<Int64Type>().write_batch(&vals, Some(&defs), None)?;
                    }
                    Column::Str(v) => {
                        let (vals, defs) = split(v);
                        let b: Vec<ByteArray> = vals.into_iter().map(|s| ByteArray::from(s.as_str())).collect();
                        col.typed::<ByteArrayType>().write_batch(&b, Some(&defs), None)?;
                    }
                }
                col.close()?;
            }
            rg.close()?;
            w.close()?;
        }
        Ok(buf)
    }

    /// Writes `stem.csv` and `stem.parquet` atomically.
    pub fn write(&self, dir: &Path, stem: &str) -> anyhow::Result<()> {
        super::write_atomic(&dir.join(format!("{stem}.csv")), &self.to_csv()?)?;
        super::write_atomic(&dir.join(format!("{stem}.parquet")), &self.to_parquet()?)?;
        Ok(())
    }
}

fn split<T: Clone>(v: &[Option<T>]) -> (Vec<T>, Vec<i16>) {
    let defs = v.iter().map(|x| x.is_some() as i16).collect();
    (v.iter().flatten().cloned().collect(), defs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parquet_round_trips_through_the_reader() {
        use parquet::file::reader::{FileReader, SerializedFileReader};
        let t = Table::from_json_rows(&[
            serde_json::json!({"a": 1.5, "b": "x", "n": 3}),
            serde_json::json!({"a": null, "b": "y", "n": 4}),
        ]);
        let bytes = t.to_parquet().unwrap();
        let r = SerializedFileReader::new(bytes::Bytes::from(bytes)).unwrap();
        assert_eq!(r.metadata().file_metadata().num_rows(), 2);
        assert_eq!(r.metadata().file_metadata().schema_descr().num_columns(), 3);
        let csv = String::from_utf8(t.to_csv().unwrap()).unwrap();
        assert_eq!(csv, "a,b,n\n1.5,x,3\n,y,4\n");
    }
}
