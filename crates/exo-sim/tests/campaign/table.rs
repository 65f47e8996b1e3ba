//! `runs.parquet` (`exo_sim::campaign::runs_table`): every journal row read back from the file
//! as it was journalled, each column typed by its values, null where a run lacks a metric.

use std::path::{Path, PathBuf};

use exo_sim::campaign::runs_table::{self, Kind, RUNS_TABLE_FILE};
use exo_sim::campaign::{Case, Row};
use parquet::basic::{LogicalType, Type as Physical};
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::record::Field;
use serde_json::{json, Map, Value};

fn temp(tag: &str) -> PathBuf {
    let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
    let dir = std::env::temp_dir().join(format!("exo-table-{tag}-{}-{nanos}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    dir
}

/// The table's rows as JSON maps, by column name (null where the file holds null).
fn read_table(path: &Path) -> Vec<Map<String, Value>> {
    let reader = SerializedFileReader::new(std::fs::File::open(path).expect("open")).expect("parquet");
    reader
        .get_row_iter(None)
        .expect("rows")
        .map(|row| {
            row.expect("row")
                .get_column_iter()
                .map(|(name, field)| {
                    let v = match field {
                        Field::Null => Value::Null,
                        Field::Bool(b) => json!(b),
                        Field::Long(i) => json!(i),
                        Field::ULong(u) => json!(u),
                        Field::Double(x) => json!(x),
                        Field::Str(s) => json!(s),
                        other => panic!("{name}: an unexpected field {other:?}"),
                    };
                    (name.clone(), v)
                })
                .collect()
        })
        .collect()
}

/// Asserts that the table at `path` holds `rows` (by index) value for value, a text column
/// holding a non-text value as its JSON.
pub fn assert_table_holds(path: &Path, rows: &[Row]) {
    let table = read_table(path);
    assert_eq!(table.len(), rows.len(), "a row a run");
    for (got, row) in table.iter().zip(rows) {
        let Value::Object(mut want) = serde_json::to_value(&row.case).expect("case") else { panic!("case") };
        want.insert("outcome".into(), json!(row.outcome));
        want.insert("detail".into(), json!(row.detail));
        for (name, v) in &row.metrics {
            let column = runs_table::metric_column(name, |n| want.contains_key(n));
            want.insert(column, v.clone());
        }
        for (name, v) in &want {
            let g = got.get(name).unwrap_or_else(|| panic!("run {}: no column {name}", row.case.index));
            let same =
                g == v || (g.is_string() && !v.is_string() && !v.is_null() && g.as_str() == Some(&v.to_string()));
            assert!(same, "run {} column {name}: {g} in the table, {v} in the journal", row.case.index);
        }
        for (name, g) in got {
            assert!(want.contains_key(name) || g.is_null(), "run {}: {name} = {g}, not in its row", row.case.index);
        }
    }
}

fn row(index: u64, seed: u64, metrics: Value) -> Row {
    let Value::Object(metrics) = metrics else { panic!("metrics") };
    Row { case: Case::nominal(index, seed), outcome: "success".into(), detail: String::new(), metrics }
}

#[test]
fn the_table_types_each_column_by_its_values() {
    let rows = vec![
        row(
            0,
            u64::MAX - 1,
            json!({"a": 1.5, "b": true, "c": 3, "d": "x", "only_first": 2.0, "mixed": 1.0, "plant": "p"}),
        ),
        row(1, 7, json!({"a": null, "b": false, "c": -4, "d": "y", "only_second": 7, "mixed": true})),
    ];
    let dir = temp("types");
    runs_table::write(&dir, &rows).expect("write");
    assert!(!dir.join(format!("{RUNS_TABLE_FILE}.tmp")).exists(), "the temporary file is renamed");
    let path = dir.join(RUNS_TABLE_FILE);
    assert_table_holds(&path, &rows);
    let columns = runs_table::columns(&rows).expect("columns");
    let kind = |n: &str| columns.iter().find(|c| c.name == n).map(|c| c.kind);
    let names: Vec<&str> = columns.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names[..2], ["index", "seed"]);
    assert_eq!(kind("seed"), Some(Kind::UInt));
    assert_eq!(kind("latency_ticks"), Some(Kind::UInt));
    assert_eq!(kind("mu_feet"), Some(Kind::Float), "all null: a double column");
    assert_eq!(kind("plant"), Some(Kind::Text));
    assert_eq!(kind("a"), Some(Kind::Float));
    assert_eq!(kind("b"), Some(Kind::Bool));
    assert_eq!(kind("c"), Some(Kind::Int));
    assert_eq!(kind("only_second"), Some(Kind::Int));
    assert_eq!(kind("mixed"), Some(Kind::Text));
    assert_eq!(kind("summary.plant"), Some(Kind::Text), "a metric named as a case column");
    // The file's own schema says the same.
    let reader = SerializedFileReader::new(std::fs::File::open(&path).expect("open")).expect("parquet");
    let schema = reader.metadata().file_metadata().schema_descr_ptr();
    let physical = |n: &str| (0..schema.num_columns()).map(|i| schema.column(i)).find(|c| c.name() == n).expect(n);
    assert_eq!(physical("a").physical_type(), Physical::DOUBLE);
    assert_eq!(physical("b").physical_type(), Physical::BOOLEAN);
    assert_eq!(physical("c").physical_type(), Physical::INT64);
    assert_eq!(physical("seed").logical_type_ref(), Some(&LogicalType::integer(64, false)));
    assert_eq!(physical("d").logical_type_ref(), Some(&LogicalType::String));
    // Rewritten (a resumed campaign): the new rows replace the old.
    runs_table::write(&dir, &rows[..1]).expect("rewrite");
    assert_table_holds(&path, &rows[..1]);
}
