//! A small campaign (`exo_sim::campaign::run`): each run on its sampled user's own model,
//! every row journalled; an interrupted campaign (rows lost mid-write) resumes to the same rows
//! bit for bit without re-running the finished ones; the summary counts every outcome.

use std::path::PathBuf;

use exo_sim::campaign::{
    self, CampaignOptions, CampaignSummary, Config, Local, Outcome, DEFAULT_CONFIG, JOURNAL_FILE, RUNS_TABLE_FILE,
};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn temp(tag: &str) -> PathBuf {
    let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
    std::env::temp_dir().join(format!("exo-campaign-{tag}-{}-{nanos}", std::process::id()))
}

const LOCAL: Local = Local { jobs: 2 };

fn options(runs: u64) -> CampaignOptions {
    let config = Config::default_config().expect("default");
    CampaignOptions { config, config_text: DEFAULT_CONFIG.into(), runs, seed: 42 }
}

#[test]
fn an_interrupted_campaign_resumes_to_the_same_rows() {
    let (a, b) = (temp("whole"), temp("resumed"));
    let whole = campaign::run(&root(), &a, &options(2), &LOCAL, &|_, _| {}).expect("campaign");
    assert_eq!(whole.rows.len(), 2);
    assert_eq!(whole.ran, 2);
    for r in &whole.rows {
        assert!(Outcome::from_name(&r.outcome).is_some(), "{}", r.outcome);
        assert_ne!(r.outcome, "error", "run {}: {}", r.case.index, r.detail);
        assert!(r.metrics.contains_key("final_com_height_m") && r.metrics.contains_key("violations.zmp_m"));
    }
    // Interrupted after its first row and in the middle of writing the second.
    let text = std::fs::read_to_string(a.join(JOURNAL_FILE)).expect("journal");
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 3, "a header and two rows");
    std::fs::create_dir_all(&b).expect("dir");
    let torn = format!("{}\n{}\n{}", lines[0], lines[1], &lines[2][..lines[2].len() / 2]);
    std::fs::write(b.join(JOURNAL_FILE), torn).expect("write");
    let resumed = campaign::run(&root(), &b, &options(2), &LOCAL, &|_, _| {}).expect("resumed");
    assert_eq!(resumed.ran, 1, "only the unfinished run ran again");
    assert_eq!(resumed.rows, whole.rows, "bit for bit");
    // Grown to 3 runs: one more, the first two kept.
    let grown = campaign::run(&root(), &b, &options(3), &LOCAL, &|_, _| {}).expect("grown");
    assert_eq!((grown.ran, grown.rows.len()), (1, 3));
    assert_eq!(grown.rows[..2], whole.rows[..]);
    let s = CampaignSummary::of(&grown, &options(3));
    assert_eq!(s.outcomes.values().sum::<u64>(), 3);
    assert!(s.success_wilson95[0] <= s.success_rate && s.success_rate <= s.success_wilson95[1]);
    // The table of the grown campaign holds its journal's rows.
    campaign::runs_table::write(&b, &grown.rows).expect("runs.parquet");
    crate::table::assert_table_holds(&b.join(RUNS_TABLE_FILE), &grown.rows);
    let users: Vec<_> = std::fs::read_dir(b.join("users")).expect("users").collect();
    assert!(users.is_empty(), "the runs' models are removed");
    // A row's `exo-sim stand` line runs it again, bit for bit.
    let row = &grown.rows[2];
    let line = campaign::scenario::stand_command(&row.case, campaign::bins::controller_user(row));
    let out = temp("stand");
    let mut args: Vec<String> = line.split(' ').skip(1).map(String::from).collect();
    args.extend(["--no-animation".into(), "--out".into(), out.display().to_string()]);
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_exo-sim"))
        .args(&args)
        .current_dir(root())
        .stdout(std::process::Stdio::null())
        .status()
        .expect("exo-sim stand");
    assert!(status.code().is_some_and(|c| c == 0 || c == 3), "{line}: {status}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary")).expect("json");
    for (k, v) in &row.metrics {
        let path: Vec<&str> = k.split('.').collect();
        let got = path.iter().fold(&summary, |s, p| &s[*p]);
        let got = if k == "failures" {
            let texts: Vec<&str> = got.as_array().expect("failures").iter().filter_map(|f| f.as_str()).collect();
            serde_json::Value::String(texts.join("; "))
        } else {
            got.clone()
        };
        assert_eq!(&got, v, "{k}: {line}");
    }
    // Another seed is another campaign: its journal is refused.
    let other = CampaignOptions { seed: 43, ..options(3) };
    assert!(campaign::run(&root(), &b, &other, &LOCAL, &|_, _| {}).is_err());
}
