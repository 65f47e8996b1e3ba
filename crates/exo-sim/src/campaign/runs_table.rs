//! `runs.parquet`: the journal's rows as one typed table, a row a run, for pandas and polars.
//!
//! Columns: `index` and `seed`, every other value of the [`Case`](super::Case), `outcome`,
//! `detail`, then every summary metric by its dotted name (`violations.zmp_m`; `summary.` before
//! one the case has too: `summary.chair_height_m`, `summary.plant`). Each column's
//! type follows its values: bool, int64, uint64 (the case's integers, unsigned in Rust, and any
//! integer past int64), double, or utf8; a column whose values disagree is written as their JSON
//! text. A metric a run lacks (or its NaN, `null` in the journal) is null. The file is written
//! beside itself and renamed over the old one, so it never holds a half-written row.

use std::collections::BTreeSet;
use std::fs::File;
use std::path::Path;
use std::sync::Arc;

use parquet::basic::{LogicalType, Repetition, Type as Physical};
use parquet::data_type::{BoolType, ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::errors::ParquetError;
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;
use serde_json::Value;

use super::Row;

/// The table's file name in the campaign's output directory.
pub const RUNS_TABLE_FILE: &str = "runs.parquet";

/// The case's columns that come first, in this order.
const LEADING: [&str; 2] = ["index", "seed"];

/// A column's type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// true / false.
    Bool,
    /// A signed 64-bit integer.
    Int,
    /// An unsigned 64-bit integer.
    UInt,
    /// A double.
    Float,
    /// UTF-8 text.
    Text,
}

impl Kind {
    /// The kind of one JSON value (`None`: null); `unsigned` turns an integer's into `UInt`.
    fn of(value: &Value, unsigned: bool) -> Option<Kind> {
        match value {
            Value::Null => None,
            Value::Bool(_) => Some(Kind::Bool),
            Value::Number(n) if n.is_f64() => Some(Kind::Float),
            Value::Number(n) if n.is_i64() && !unsigned => Some(Kind::Int),
            Value::Number(_) => Some(Kind::UInt),
            _ => Some(Kind::Text),
        }
    }

    /// The kind of a column holding both `self` and `other`.
    fn join(self, other: Kind) -> Kind {
        use Kind::*;
        match (self, other) {
            (a, b) if a == b => a,
            (Int, UInt) | (UInt, Int) => UInt,
            (Int | UInt | Float, Int | UInt | Float) => Float,
            _ => Text,
        }
    }
}

/// One column: its name, type and a value a row (`Null` where absent).
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// Its name.
    pub name: String,
    /// Its type.
    pub kind: Kind,
    /// One value a row.
    pub values: Vec<Value>,
}

/// The columns of `rows`, in the table's order.
pub fn columns(rows: &[Row]) -> Result<Vec<Column>, serde_json::Error> {
    let cases: Vec<serde_json::Map<String, Value>> = rows
        .iter()
        .map(|r| -> Result<serde_json::Map<String, Value>, serde_json::Error> {
            match serde_json::to_value(&r.case)? {
                Value::Object(m) => Ok(m),
                other => Err(serde::ser::Error::custom(format!("a case is not an object: {other}"))),
            }
        })
        .collect::<Result<_, _>>()?;
    let mut case_names: Vec<String> = cases.first().map(|m| m.keys().cloned().collect()).unwrap_or_default();
    case_names.sort_by_key(|n| (LEADING.iter().position(|l| l == n).unwrap_or(LEADING.len()), n.clone()));
    let mut out = Vec::new();
    for name in &case_names {
        let values = cases.iter().map(|m| m.get(name).cloned().unwrap_or(Value::Null)).collect();
        out.push(column(name, values, true));
    }
    out.push(column("outcome", rows.iter().map(|r| Value::String(r.outcome.clone())).collect(), false));
    out.push(column("detail", rows.iter().map(|r| Value::String(r.detail.clone())).collect(), false));
    let metric_names: BTreeSet<&String> = rows.iter().flat_map(|r| r.metrics.keys()).collect();
    for name in metric_names {
        let values = rows.iter().map(|r| r.metrics.get(name).cloned().unwrap_or(Value::Null)).collect();
        let column_name = metric_column(name, |n| out.iter().any(|c: &Column| c.name == n));
        out.push(column(&column_name, values, false));
    }
    Ok(out)
}

/// The column of the metric `name`: its name, or `summary.` before it where the case (or
/// `outcome`, `detail`) has a column of that name (the summary's `chair_height_m` is the
/// motion's chair, the case's the one drawn).
pub fn metric_column(name: &str, taken: impl Fn(&str) -> bool) -> String {
    if taken(name) {
        format!("summary.{name}")
    } else {
        name.to_string()
    }
}

/// A column of `values`, its kind joined over them (all null: a double column).
fn column(name: &str, values: Vec<Value>, unsigned: bool) -> Column {
    let kind = values.iter().filter_map(|v| Kind::of(v, unsigned)).reduce(Kind::join).unwrap_or(Kind::Float);
    Column { name: name.to_string(), kind, values }
}

/// Writes `rows` as `dir/runs.parquet` (through a temporary file renamed over it).
pub fn write(dir: &Path, rows: &[Row]) -> Result<(), ParquetError> {
    let columns = columns(rows).map_err(|e| ParquetError::General(e.to_string()))?;
    let path = dir.join(RUNS_TABLE_FILE);
    let temp = dir.join(format!("{RUNS_TABLE_FILE}.tmp"));
    let file = File::create(&temp)?;
    let fields = columns.iter().map(field).collect::<Result<Vec<_>, _>>()?;
    let schema = Arc::new(Type::group_type_builder("runs").with_fields(fields).build()?);
    let mut writer = SerializedFileWriter::new(file, schema, Arc::new(WriterProperties::builder().build()))?;
    let mut group = writer.next_row_group()?;
    for c in &columns {
        let mut out = group.next_column()?.ok_or_else(|| ParquetError::General(format!("no column {}", c.name)))?;
        let levels: Vec<i16> = c.values.iter().map(|v| i16::from(!v.is_null())).collect();
        let present = c.values.iter().filter(|v| !v.is_null());
        match c.kind {
            Kind::Bool => {
                let values: Vec<bool> = present.map(|v| v.as_bool().unwrap_or_default()).collect();
                out.typed::<BoolType>().write_batch(&values, Some(&levels), None)?;
            }
            Kind::Int => {
                let values: Vec<i64> = present.map(|v| v.as_i64().unwrap_or_default()).collect();
                out.typed::<Int64Type>().write_batch(&values, Some(&levels), None)?;
            }
            // Parquet keeps an unsigned integer's bits in an int64, the type saying unsigned.
            Kind::UInt => {
                let values: Vec<i64> = present.map(|v| v.as_u64().unwrap_or_default() as i64).collect();
                out.typed::<Int64Type>().write_batch(&values, Some(&levels), None)?;
            }
            Kind::Float => {
                let values: Vec<f64> = present.map(|v| v.as_f64().unwrap_or(f64::NAN)).collect();
                out.typed::<DoubleType>().write_batch(&values, Some(&levels), None)?;
            }
            Kind::Text => {
                let values: Vec<ByteArray> = present.map(|v| ByteArray::from(text(v).as_str())).collect();
                out.typed::<ByteArrayType>().write_batch(&values, Some(&levels), None)?;
            }
        }
        out.close()?;
    }
    group.close()?;
    writer.close()?;
    std::fs::rename(&temp, &path)?;
    Ok(())
}

/// The text of a value in a text column: a string as is, anything else as JSON.
pub fn text(value: &Value) -> String {
    value.as_str().map_or_else(|| value.to_string(), str::to_string)
}

/// The schema field of `column` (every column nullable).
fn field(column: &Column) -> Result<Arc<Type>, ParquetError> {
    let (physical, logical) = match column.kind {
        Kind::Bool => (Physical::BOOLEAN, None),
        Kind::Int => (Physical::INT64, None),
        Kind::UInt => (Physical::INT64, Some(LogicalType::integer(64, false))),
        Kind::Float => (Physical::DOUBLE, None),
        Kind::Text => (Physical::BYTE_ARRAY, Some(LogicalType::String)),
    };
    let t = Type::primitive_type_builder(&column.name, physical)
        .with_repetition(Repetition::OPTIONAL)
        .with_logical_type(logical)
        .build()?;
    Ok(Arc::new(t))
}
