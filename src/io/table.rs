//! Tables (one row per variant, example or segment) as an Arrow record
//! batch, written as Parquet (parquet's Arrow writer) and as CSV, so that
//! pandas reads them with `read_parquet` (typed) or `read_csv`.
//!
//! Types come from every row's values: booleans are Boolean, integers
//! Int64 (UInt64 where one exceeds Int64's range, as 64-bit seeds do),
//! numbers with any fraction or exponent Float64, text Utf8, lists of
//! numbers List<Float64> and lists of text List<Utf8>; a missing key or a
//! JSON null is a null, and a field is nullable exactly when its column
//! holds one. A column that mixes kinds otherwise (text and numbers) is
//! Utf8, with the non-text values as JSON. Nested objects (and lists of
//! them) stay in the JSON outputs: a key holding one gets no column.
//!
//! Names: [`column_name`] turns every key into a Python identifier, so
//! `defect.race` is the column `defect_race` (`df.defect_race`).

use std::path::Path;
use std::sync::Arc;

use arrow::array::{Array, ArrayRef, AsArray, BooleanArray, Float64Array, Float64Builder, Int64Array, ListBuilder, NullArray, StringArray, StringBuilder, UInt64Array};
use arrow::datatypes::{DataType, Field, Float64Type, Int64Type, Schema, UInt64Type};
use arrow::error::ArrowError;
use arrow::record_batch::{RecordBatch, RecordBatchOptions};
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::errors::ParquetError;
use parquet::file::properties::WriterProperties;
use serde_json::Value;

#[derive(Debug, thiserror::Error)]
pub enum TableError {
    #[error("the keys `{first}` and `{second}` both give the column name `{name}`")]
    SameName { first: String, second: String, name: String },
    #[error(transparent)]
    Arrow(#[from] ArrowError),
    #[error(transparent)]
    Parquet(#[from] ParquetError),
    #[error(transparent)]
    Csv(#[from] csv::Error),
    #[error(transparent)]
    Io(#[from] std::io::Error),
}

/// The column name of a key: every character other than an ASCII letter,
/// digit or underscore becomes `_`, and a name that would start with a
/// digit (or be empty) gets a leading `_` — a Python identifier either
/// way. `defect.race` → `defect_race`, `defect0.angle_deg` →
/// `defect0_angle_deg`. JSON outputs keep the keys as they are.
pub fn column_name(key: &str) -> String {
    let mut name: String = key.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' }).collect();
    if name.is_empty() || name.starts_with(|c: char| c.is_ascii_digit()) {
        name.insert(0, '_');
    }
    name
}

/// A table of JSON values by column, typed when it becomes a batch.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    /// (key, one value per row); `Value::Null` where a row lacks the key.
    columns: Vec<(String, Vec<Value>)>,
    rows: usize,
}

impl Table {
    /// A table from rows of JSON objects; columns keep their first
    /// appearance order.
    pub fn from_json_rows(rows: &[Value]) -> Self {
        let mut keys: Vec<&str> = Vec::new();
        for r in rows {
            for k in r.as_object().into_iter().flat_map(|o| o.keys()) {
                if !keys.contains(&k.as_str()) {
                    keys.push(k);
                }
            }
        }
        let columns = keys.into_iter().map(|k| (k.to_string(), rows.iter().map(|r| r.get(k).cloned().unwrap_or(Value::Null)).collect())).collect();
        Self::from_columns(columns, rows.len())
    }

    /// A table from named columns of `rows` values each, in this order.
    pub fn from_columns(columns: Vec<(String, Vec<Value>)>, rows: usize) -> Self {
        let columns = columns
            .into_iter()
            .filter(|(_, v)| {
                debug_assert_eq!(v.len(), rows, "one value per row");
                v.iter().all(|x| kind(x) != Some(Kind::Nested))
            })
            .collect();
        Table { columns, rows }
    }

    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The record batch: one typed array per column, named by [`column_name`].
    pub fn to_batch(&self) -> Result<RecordBatch, TableError> {
        let mut fields = Vec::with_capacity(self.columns.len());
        let mut arrays = Vec::with_capacity(self.columns.len());
        let mut names: Vec<(String, &str)> = Vec::new();
        for (key, values) in &self.columns {
            let name = column_name(key);
            if let Some((_, first)) = names.iter().find(|(n, _)| *n == name) {
                return Err(TableError::SameName { first: first.to_string(), second: key.clone(), name });
            }
            let array = array(values);
            fields.push(Field::new(&name, array.data_type().clone(), array.null_count() > 0 || array.data_type() == &DataType::Null));
            arrays.push(array);
            names.push((name, key));
        }
        let options = RecordBatchOptions::new().with_row_count(Some(self.rows));
        Ok(RecordBatch::try_new_with_options(Arc::new(Schema::new(fields)), arrays, &options)?)
    }

    pub fn to_csv(&self) -> Result<Vec<u8>, TableError> {
        batch_to_csv(&self.to_batch()?)
    }

    pub fn to_parquet(&self) -> Result<Vec<u8>, TableError> {
        batch_to_parquet(&self.to_batch()?)
    }

    /// Writes `stem.csv` and `stem.parquet` atomically, from one batch.
    pub fn write(&self, dir: &Path, stem: &str) -> anyhow::Result<()> {
        let batch = self.to_batch()?;
        super::write_atomic(&dir.join(format!("{stem}.csv")), &batch_to_csv(&batch)?)?;
        super::write_atomic(&dir.join(format!("{stem}.parquet")), &batch_to_parquet(&batch)?)?;
        Ok(())
    }
}

/// Parquet through parquet's Arrow writer, uncompressed (no codec to build
/// or to install for a reader), one row group.
pub fn batch_to_parquet(batch: &RecordBatch) -> Result<Vec<u8>, TableError> {
    let props = WriterProperties::builder().set_compression(Compression::UNCOMPRESSED).build();
    let mut buf = Vec::new();
    let mut w = ArrowWriter::try_new(&mut buf, batch.schema(), Some(props))?;
    w.write(batch)?;
    w.close()?;
    Ok(buf)
}

/// CSV with a header of the column names: nulls are empty cells, floats
/// keep a decimal point or an exponent (so that `read_csv` types them as
/// the Parquet does), lists are JSON text.
pub fn batch_to_csv(batch: &RecordBatch) -> Result<Vec<u8>, TableError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let schema = batch.schema();
    w.write_record(schema.fields().iter().map(|f| f.name().as_str()))?;
    for i in 0..batch.num_rows() {
        w.write_record(batch.columns().iter().map(|c| cell(c.as_ref(), i)))?;
    }
    Ok(w.into_inner().map_err(|e| e.into_error())?)
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    Bool,
    Int,
    /// An integer above Int64's range.
    UInt,
    Float,
    Text,
    Numbers,
    Texts,
    EmptyList,
    /// An object, or a list holding anything but numbers, text and nulls.
    Nested,
}

/// The kind of a value; None for a null.
fn kind(v: &Value) -> Option<Kind> {
    Some(match v {
        Value::Null => return None,
        Value::Bool(_) => Kind::Bool,
        Value::Number(n) if n.is_i64() => Kind::Int,
        Value::Number(n) if n.is_u64() => Kind::UInt,
        Value::Number(_) => Kind::Float,
        Value::String(_) => Kind::Text,
        Value::Array(a) if a.is_empty() => Kind::EmptyList,
        Value::Array(a) if a.iter().all(|x| x.is_number() || x.is_null()) => Kind::Numbers,
        Value::Array(a) if a.iter().all(|x| x.is_string() || x.is_null()) => Kind::Texts,
        _ => Kind::Nested,
    })
}

/// The Arrow type of a column's values, from all of them.
fn data_type(values: &[Value]) -> DataType {
    let kinds: Vec<Kind> = values.iter().filter_map(kind).collect();
    let only = |allowed: &[Kind]| kinds.iter().all(|k| allowed.contains(k));
    let list = |item: DataType| DataType::List(Arc::new(Field::new_list_field(item, true)));
    if kinds.is_empty() {
        DataType::Null
    } else if only(&[Kind::Bool]) {
        DataType::Boolean
    } else if only(&[Kind::Int]) {
        DataType::Int64
    } else if only(&[Kind::Int, Kind::UInt]) && values.iter().all(|v| v.as_i64().is_none_or(|i| i >= 0)) {
        DataType::UInt64
    } else if only(&[Kind::Int, Kind::UInt, Kind::Float]) {
        DataType::Float64
    } else if only(&[Kind::Text]) {
        DataType::Utf8
    } else if only(&[Kind::Numbers, Kind::EmptyList]) || only(&[Kind::EmptyList]) {
        list(DataType::Float64)
    } else if only(&[Kind::Texts, Kind::EmptyList]) {
        list(DataType::Utf8)
    } else {
        DataType::Utf8
    }
}

fn array(values: &[Value]) -> ArrayRef {
    match data_type(values) {
        DataType::Null => Arc::new(NullArray::new(values.len())),
        DataType::Boolean => Arc::new(values.iter().map(Value::as_bool).collect::<BooleanArray>()),
        DataType::Int64 => Arc::new(values.iter().map(Value::as_i64).collect::<Int64Array>()),
        DataType::UInt64 => Arc::new(values.iter().map(Value::as_u64).collect::<UInt64Array>()),
        DataType::Float64 => Arc::new(values.iter().map(Value::as_f64).collect::<Float64Array>()),
        DataType::List(item) if item.data_type() == &DataType::Float64 => {
            let mut b = ListBuilder::new(Float64Builder::new());
            for v in values {
                match v.as_array() {
                    Some(a) => {
                        b.values().extend(a.iter().map(Value::as_f64));
                        b.append(true);
                    }
                    None => b.append(false),
                }
            }
            Arc::new(b.finish())
        }
        DataType::List(_) => {
            let mut b = ListBuilder::new(StringBuilder::new());
            for v in values {
                match v.as_array() {
                    Some(a) => {
                        for x in a {
                            b.values().append_option(x.as_str());
                        }
                        b.append(true);
                    }
                    None => b.append(false),
                }
            }
            Arc::new(b.finish())
        }
        _ => Arc::new(
            values
                .iter()
                .map(|v| match v {
                    Value::Null => None,
                    Value::String(s) => Some(s.clone()),
                    other => Some(other.to_string()),
                })
                .collect::<StringArray>(),
        ),
    }
}

/// A float as JSON writes it: shortest round trip, and `3000.0` rather
/// than `3000`. Table values come from JSON, so they are finite.
fn float_text(x: f64) -> String {
    serde_json::Number::from_f64(x).map(|n| n.to_string()).unwrap_or_default()
}

/// The CSV text of row `i` of a column.
fn cell(c: &dyn Array, i: usize) -> String {
    if c.data_type() == &DataType::Null || c.is_null(i) {
        return String::new();
    }
    match c.data_type() {
        DataType::Boolean => c.as_boolean().value(i).to_string(),
        DataType::Int64 => c.as_primitive::<Int64Type>().value(i).to_string(),
        DataType::UInt64 => c.as_primitive::<UInt64Type>().value(i).to_string(),
        DataType::Float64 => float_text(c.as_primitive::<Float64Type>().value(i)),
        DataType::Utf8 => c.as_string::<i32>().value(i).to_string(),
        DataType::List(_) => {
            let items = c.as_list::<i32>().value(i);
            let json: Vec<String> = (0..items.len())
                .map(|j| match items.data_type() {
                    _ if items.is_null(j) => "null".to_string(),
                    DataType::Float64 => float_text(items.as_primitive::<Float64Type>().value(j)),
                    _ => Value::String(items.as_string::<i32>().value(j).to_string()).to_string(),
                })
                .collect();
            format!("[{}]", json.join(","))
        }
        other => unreachable!("tables hold no {other} column"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn read_back(bytes: Vec<u8>) -> RecordBatch {
        use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
        let mut r = ParquetRecordBatchReaderBuilder::try_new(bytes::Bytes::from(bytes)).unwrap().build().unwrap();
        let batch = r.next().expect("a row group").unwrap();
        assert!(r.next().is_none());
        batch
    }

    #[test]
    fn bool_int_float_null_and_list_columns_keep_their_types_through_parquet() {
        let t = Table::from_json_rows(&[
            json!({"diverged": false, "index": 3, "a": 1.5, "defect.race": "outer", "band_hz": [8320.0, 16660.0], "mixed": 1, "seed": 12_000_000_000_000_000_000u64, "reason": null, "names": ["outer"], "crossing": {"t": 1.0}}),
            json!({"diverged": true, "index": 4, "a": null, "defect.race": "inner", "band_hz": [], "mixed": 2.5, "seed": 5, "names": []}),
        ]);
        let b = read_back(t.to_parquet().unwrap());
        let s = b.schema();
        let field = |n: &str| s.field_with_name(n).unwrap_or_else(|_| panic!("no column {n} in {s:?}")).clone();
        let list = |item| DataType::List(Arc::new(Field::new_list_field(item, true)));
        for (name, ty, nullable) in [
            ("diverged", DataType::Boolean, false),
            ("index", DataType::Int64, false),
            ("a", DataType::Float64, true),
            ("defect_race", DataType::Utf8, false),
            ("band_hz", list(DataType::Float64), false),
            ("mixed", DataType::Float64, false),
            ("seed", DataType::UInt64, false),
            ("reason", DataType::Null, true),
            ("names", list(DataType::Utf8), false),
        ] {
            assert_eq!((field(name).data_type().clone(), field(name).is_nullable()), (ty, nullable), "{name}");
        }
        assert!(s.field_with_name("crossing").is_err(), "a nested object gets no column");
        let col = |n: &str| b.column_by_name(n).unwrap().clone();
        assert_eq!(col("diverged").as_boolean().iter().collect::<Vec<_>>(), [Some(false), Some(true)]);
        assert_eq!(col("index").as_primitive::<Int64Type>().values().to_vec(), [3, 4]);
        let a = col("a");
        assert_eq!((a.as_primitive::<Float64Type>().value(0), a.is_null(1)), (1.5, true), "a null, not NaN");
        assert_eq!(col("mixed").as_primitive::<Float64Type>().values().to_vec(), [1.0, 2.5]);
        assert_eq!(col("seed").as_primitive::<UInt64Type>().values().to_vec(), [12_000_000_000_000_000_000u64, 5]);
        assert_eq!(col("defect_race").as_string::<i32>().value(1), "inner");
        let band = col("band_hz");
        let band = band.as_list::<i32>();
        assert_eq!(band.value(0).as_primitive::<Float64Type>().values().to_vec(), [8320.0, 16660.0]);
        assert_eq!(band.value(1).len(), 0);
        let csv = String::from_utf8(t.to_csv().unwrap()).unwrap();
        // Columns in key order (the rows are JSON objects), a null as an empty cell.
        assert_eq!(
            csv,
            "a,band_hz,defect_race,diverged,index,mixed,names,reason,seed\n\
             1.5,\"[8320.0,16660.0]\",outer,false,3,1.0,\"[\"\"outer\"\"]\",,12000000000000000000\n\
             ,[],inner,true,4,2.5,[],,5\n"
        );
    }

    #[test]
    fn names_become_python_identifiers_and_a_clash_is_refused() {
        assert_eq!(column_name("defect.race"), "defect_race");
        assert_eq!(column_name("defect0.angle_deg"), "defect0_angle_deg");
        assert_eq!(column_name("bearing.ball_diameter_m"), "bearing_ball_diameter_m");
        assert_eq!(column_name("a-b c[0]"), "a_b_c_0_");
        assert_eq!(column_name("2x"), "_2x");
        assert_eq!(column_name("shaft_rpm"), "shaft_rpm");
        let t = Table::from_json_rows(&[json!({"defect.race": "outer", "defect_race": "inner"})]);
        let e = t.to_batch().unwrap_err().to_string();
        assert!(e.contains("`defect.race`") && e.contains("`defect_race`"), "{e}");
    }

    #[test]
    fn a_table_without_rows_or_columns_is_still_written() {
        use parquet::file::reader::{FileReader, SerializedFileReader};
        let t = Table::from_json_rows(&[]);
        let r = SerializedFileReader::new(bytes::Bytes::from(t.to_parquet().unwrap())).unwrap();
        assert_eq!(r.metadata().file_metadata().num_rows(), 0);
        // The csv crate writes an empty record as one empty quoted field.
        assert_eq!(t.to_csv().unwrap(), b"\"\"\n");
    }
}
