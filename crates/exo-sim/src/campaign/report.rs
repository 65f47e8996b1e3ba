//! `REPORT.md` of a campaign: the success rate and its interval, the outcomes, success by
//! chair height and user mass, the outcomes by factor, and the worst failed runs each with
//! the `exo-sim stand` line that runs it again.

use std::fmt::Write as _;
use std::path::Path;

use super::scenario::stand_command;
use super::{CampaignSummary, Row};
use crate::outcome::Outcome;

/// How many failed runs the report lists.
pub const WORST: usize = 10;

/// The chair-height bins of the success table, m (lower edges; the last is closed).
const CHAIR_BINS: [f64; 7] = [0.45, 0.50, 0.55, 0.60, 0.65, 0.70, 0.75];
/// The user-mass bins, kg.
const MASS_BINS: [f64; 5] = [50.0, 60.0, 70.0, 80.0, 90.0];

/// Writes `dir/REPORT.md` for `rows` summarised in `summary`.
pub fn write(dir: &Path, rows: &[Row], summary: &CampaignSummary) -> std::io::Result<()> {
    std::fs::write(dir.join("REPORT.md"), render(rows, summary))
}

/// The report's text.
pub fn render(rows: &[Row], summary: &CampaignSummary) -> String {
    let mut md = String::new();
    let [lo, hi] = summary.success_wilson95;
    let _ = writeln!(md, "# Campaign: {} runs, seed {}\n", summary.runs, summary.seed);
    let _ = writeln!(
        md,
        "**Success: {:.2} %** (Wilson 95 % interval {:.2}-{:.2} %).\n",
        100.0 * summary.success_rate,
        100.0 * lo,
        100.0 * hi
    );
    let _ = writeln!(md, "| outcome | runs | share |\n| --- | ---: | ---: |");
    for (name, n) in &summary.outcomes {
        let _ = writeln!(md, "| {name} | {n} | {:.1} % |", 100.0 * *n as f64 / summary.runs.max(1) as f64);
    }
    let _ = writeln!(
        md,
        "\n{} runs this call on {} threads in {:.1} s: {:.1} runs/min, {:.1} runs/min a thread ({}).\n",
        summary.ran,
        summary.threads,
        summary.wall_s,
        summary.runs_per_min,
        summary.runs_per_min_per_thread,
        summary.cpu
    );
    md.push_str(
        "Outcomes: `success` (the success rule holds), `stood` (stood up, the rule failed), \
         `aborted_seated` (the controller aborted before lift-off and sat the person back down), \
         `aborted_standing` (it aborted after lift-off and held a standing set point), `fell` (the \
         CoM below 0.6 of standing, a foot pulling or lifting off, or the dynamics diverged), \
         `unfinished` (none of these when the run ended), `error` (the run could not be set \
         up).\n\n",
    );
    success_table(&mut md, rows);
    by_factor(&mut md, rows);
    worst(&mut md, rows);
    md
}

fn bin(edges: &[f64], x: f64) -> Option<usize> {
    let last = edges.len().checked_sub(2)?;
    (0..=last).find(|&i| x >= edges[i] && (x < edges[i + 1] || (i == last && x <= edges[i + 1])))
}

fn success_table(md: &mut String, rows: &[Row]) {
    md.push_str("## Success by chair height and user mass\n\nSuccesses / runs in each cell.\n\n| chair \\ mass |");
    for w in MASS_BINS.windows(2) {
        let _ = write!(md, " {:.0}-{:.0} kg |", w[0], w[1]);
    }
    md.push_str("\n| --- |");
    md.push_str(&" ---: |".repeat(MASS_BINS.len() - 1));
    md.push('\n');
    for (i, w) in CHAIR_BINS.windows(2).enumerate() {
        let _ = write!(md, "| {:.2}-{:.2} m |", w[0], w[1]);
        for j in 0..MASS_BINS.len() - 1 {
            let cell: Vec<&Row> = rows
                .iter()
                .filter(|r| {
                    bin(&CHAIR_BINS, r.case.chair_height_m) == Some(i)
                        && bin(&MASS_BINS, r.case.user_mass_kg) == Some(j)
                })
                .collect();
            let ok = cell.iter().filter(|r| r.outcome == "success").count();
            let _ = write!(md, " {ok}/{} |", cell.len());
        }
        md.push('\n');
    }
    md.push('\n');
}

/// A numeric factor's value in a row.
type Factor = fn(&Row) -> f64;
/// A word factor's value in a row.
type Word = fn(&Row) -> String;

/// Each factor's runs split at its median (numbers) or by value (words): their outcomes.
fn by_factor(md: &mut String, rows: &[Row]) {
    md.push_str("## Outcomes by factor\n\nEach factor's runs split at its median, or by its value; the share of each outcome.\n\n");
    let names: Vec<&str> = Outcome::ALL.iter().map(|o| o.name()).collect();
    let _ = writeln!(md, "| factor | runs | {} |\n| --- | --- |{}", names.join(" | "), " ---: |".repeat(names.len()));
    let numeric: [(&str, Factor); 10] = [
        ("user_mass_kg", |r| r.case.user_mass_kg),
        ("user_height_m", |r| r.case.user_height_m),
        ("chair_height_m", |r| r.case.chair_height_m),
        ("user_force_scale", |r| r.case.user_force_scale),
        ("spasticity_nm", |r| r.case.spasticity_nm),
        ("torque_deficiency", |r| r.case.torque_deficiency),
        ("imu_noise_deg", |r| r.case.imu_noise_deg),
        ("latency_ticks", |r| f64::from(r.case.latency_ticks)),
        ("mu_feet", |r| r.case.mu_feet.unwrap_or(f64::NAN)),
        ("mu_chair", |r| r.case.mu_chair.unwrap_or(f64::NAN)),
    ];
    for (name, value) in numeric {
        let mut xs: Vec<f64> = rows.iter().map(value).filter(|x| x.is_finite()).collect();
        if xs.is_empty() {
            continue;
        }
        xs.sort_by(f64::total_cmp);
        let median = xs[xs.len() / 2];
        let known = rows.iter().filter(|r| value(r).is_finite());
        // A factor off in most runs (its median its least value) splits into off and on.
        if median == xs[0] {
            let (on, off): (Vec<&Row>, Vec<&Row>) = known.partition(|r| value(r) > median);
            outcome_row(md, name, &format!("= {median}"), &off);
            if !on.is_empty() {
                outcome_row(md, name, &format!("> {median}"), &on);
            }
        } else {
            let (low, high): (Vec<&Row>, Vec<&Row>) = known.partition(|r| value(r) < median);
            outcome_row(md, name, &format!("< {median:.3}"), &low);
            outcome_row(md, name, &format!(">= {median:.3}"), &high);
        }
    }
    let words: [(&str, Word); 2] =
        [("plan.controller_user", |r| controller_user(r).to_string()), ("plant", |r| r.case.plant.clone())];
    for (name, key) in words {
        let mut values: Vec<String> = rows.iter().map(key).collect();
        values.sort();
        values.dedup();
        for v in values {
            let group: Vec<&Row> = rows.iter().filter(|r| key(r) == v).collect();
            outcome_row(md, name, &v, &group);
        }
    }
    md.push('\n');
}

fn outcome_row(md: &mut String, factor: &str, range: &str, group: &[&Row]) {
    let n = group.len().max(1) as f64;
    let share = |o: Outcome| 100.0 * group.iter().filter(|r| r.outcome == o.name()).count() as f64 / n;
    let shares: Vec<String> = Outcome::ALL.iter().map(|&o| format!("{:.0} %", share(o))).collect();
    let _ = writeln!(md, "| {factor} {range} | {} | {} |", group.len(), shares.join(" | "));
}

/// The library user a run's controller was fitted to (its summary's `plan.controller_user`).
pub fn controller_user(row: &Row) -> &str {
    row.metrics.get("plan.controller_user").and_then(|v| v.as_str()).unwrap_or("-")
}

/// The failed runs whose ZMP went farthest outside its support polygon (the balance they lost),
/// each with its `exo-sim stand` line (`error` runs, which did not run, are counted above).
fn worst(md: &mut String, rows: &[Row]) {
    let margin = |r: &Row| r.metrics.get("min_zmp_margin_m").and_then(|v| v.as_f64()).unwrap_or(f64::NEG_INFINITY);
    let mut failed: Vec<&Row> = rows.iter().filter(|r| r.outcome != "success" && r.outcome != "error").collect();
    failed.sort_by(|a, b| margin(a).total_cmp(&margin(b)).then(a.case.index.cmp(&b.case.index)));
    let _ = writeln!(md, "## The worst failed runs\n\nBy the ZMP's largest distance outside its support polygon; each line runs it again, bit for bit.\n");
    for r in failed.iter().take(WORST) {
        let _ = writeln!(
            md,
            "- run {} ({}, ZMP margin {:.3} m): {} kg, {:.3} m, chair {:.3} m; {}\n  `{}`",
            r.case.index,
            r.outcome,
            margin(r),
            format_args!("{:.1}", r.case.user_mass_kg),
            r.case.user_height_m,
            r.case.chair_height_m,
            r.detail.split("; ").next().unwrap_or(""),
            stand_command(&r.case, controller_user(r))
        );
    }
}
