//! The campaign's journal (`exo_sim::campaign::journal`): rows survive a reopen, a torn last
//! line is dropped and cut off, another campaign's (or another build's) journal is refused, a
//! damaged whole line is named.

use std::io::Write;
use std::path::PathBuf;

use exo_sim::campaign::{Case, Header, Journal, JournalError, Row, BUILD_ID, JOURNAL_VERSION};

fn temp(tag: &str) -> PathBuf {
    let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
    let dir = std::env::temp_dir().join(format!("exo-journal-{tag}-{}-{nanos}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    dir.join("runs.jsonl")
}

fn header(seed: u64) -> Header {
    Header { journal: JOURNAL_VERSION, seed, config_sha256: "ab".repeat(32), build: BUILD_ID.into() }
}

fn row(i: u64) -> Row {
    let mut metrics = serde_json::Map::new();
    metrics.insert("max_com_error_m".into(), serde_json::json!(0.01 * i as f64 + 1.0 / 3.0));
    metrics.insert("lift_off_s".into(), serde_json::Value::Null);
    Row { case: Case::nominal(i, 1000 + i), outcome: "success".into(), detail: String::new(), metrics }
}

#[test]
fn rows_survive_and_a_torn_line_is_dropped() {
    let path = temp("torn");
    let (mut j, rows) = Journal::open(&path, &header(7)).expect("new");
    assert!(rows.is_empty());
    for i in 0..3 {
        j.append(&row(i)).expect("append");
    }
    drop(j);
    let whole = std::fs::read(&path).expect("read").len();
    // A run stopped mid-row: half a line, no newline.
    let text = serde_json::to_string(&row(3)).expect("json");
    std::fs::OpenOptions::new().append(true).open(&path).expect("open").write_all(&text.as_bytes()[..40]).expect("w");
    let (mut j, rows) = Journal::open(&path, &header(7)).expect("reopen");
    assert_eq!(rows, (0..3).map(row).collect::<Vec<_>>(), "bit for bit, floats included");
    assert_eq!(std::fs::read(&path).expect("read").len(), whole, "the torn line is cut off");
    j.append(&row(3)).expect("append");
    drop(j);
    let (_, rows) = Journal::open(&path, &header(7)).expect("again");
    assert_eq!(rows.len(), 4);
    assert_eq!(rows[3], row(3));
}

#[test]
fn another_builds_journal_is_refused() {
    let path = temp("build");
    let other = Header { build: "0.1.0-0000000000000000".into(), ..header(7) };
    drop(Journal::open(&path, &other).expect("new"));
    let e = Journal::open(&path, &header(7)).expect_err("other build");
    assert!(matches!(e, JournalError::Mismatch { .. }), "{e}");
    assert!(e.to_string().contains("build 0.1.0-0000000000000000") && e.to_string().contains(BUILD_ID), "{e}");
    // A version 1 journal (no build in its header) is another build's too.
    let v1 = temp("v1");
    let line = format!("{{\"journal\":1,\"seed\":7,\"config_sha256\":\"{}\"}}\n", "ab".repeat(32));
    std::fs::write(&v1, line).expect("write");
    let e = Journal::open(&v1, &header(7)).expect_err("version 1");
    assert!(matches!(e, JournalError::Mismatch { .. }) && e.to_string().contains("journal version 1"), "{e}");
}

#[test]
fn another_campaigns_journal_is_refused() {
    let path = temp("other");
    drop(Journal::open(&path, &header(7)).expect("new"));
    let e = Journal::open(&path, &header(8)).expect_err("other seed");
    assert!(matches!(e, JournalError::Mismatch { .. }), "{e}");
    assert!(e.to_string().contains("seed 7") && e.to_string().contains("not seed 8"), "{e}");
}

#[test]
fn a_damaged_whole_line_is_named() {
    let path = temp("damaged");
    let (mut j, _) = Journal::open(&path, &header(1)).expect("new");
    j.append(&row(0)).expect("append");
    drop(j);
    std::fs::OpenOptions::new().append(true).open(&path).expect("open").write_all(b"{not json}\n").expect("w");
    match Journal::open(&path, &header(1)) {
        Err(JournalError::Line { line, .. }) => assert_eq!(line, 3),
        other => panic!("{other:?}"),
    }
}
