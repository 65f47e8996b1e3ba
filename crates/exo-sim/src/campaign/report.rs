//! `REPORT.md` of a campaign: the success rate and its interval, the outcomes, success by
//! chair height and user mass and the outcomes by factor (tables and their PNGs), and the worst
//! failed runs each with the `exo-sim stand` line that runs it again.

use std::fmt::Write as _;
use std::path::Path;

use super::bins::{controller_user, factor_bins, SuccessMap};
use super::plots::{self, Plots};
use super::scenario::stand_command;
use super::{CampaignSummary, Outcome, Row};

/// How many failed runs the report lists.
pub const WORST: usize = 10;

/// Writes `dir/REPORT.md` for `rows` summarised in `summary`, and its plots beside it.
pub fn write(dir: &Path, rows: &[Row], summary: &CampaignSummary) -> std::io::Result<()> {
    let plots = plots::draw(dir, rows)?;
    std::fs::write(dir.join("REPORT.md"), render(rows, summary, &plots))
}

/// The report's text, linking the PNGs `plots` (file names in its directory, none without a
/// font).
pub fn render(rows: &[Row], summary: &CampaignSummary, plots: &Plots) -> String {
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
         `aborted_seated` (the controller aborted and sat the person back down: before lift-off, \
         or by a descent after it), `aborted_standing` (it aborted after lift-off and held a \
         standing set point), `fell` (the CoM below 0.6 of standing, a foot pulling or lifting off \
         while the seat does not carry the person, or the dynamics diverged), \
         `unfinished` (none of these when the run ended), `error` (the run could not be set \
         up).\n\n",
    );
    success_table(&mut md, rows, plots.success_map.as_deref());
    by_factor(&mut md, rows, plots.failure_modes.as_deref());
    worst(&mut md, rows);
    md
}

fn success_table(md: &mut String, rows: &[Row], plot: Option<&str>) {
    let map = SuccessMap::of(rows, Outcome::Success.name());
    md.push_str("## Success by chair height and user mass\n\n");
    if let Some(png) = plot {
        let _ = writeln!(md, "![Success by chair height and user mass]({png})\n");
    }
    md.push_str("Successes / runs in each cell.\n\n| chair \\ mass |");
    for w in map.mass_edges.windows(2) {
        let _ = write!(md, " {:.0}-{:.0} kg |", w[0], w[1]);
    }
    md.push_str("\n| --- |");
    md.push_str(&" ---: |".repeat(map.mass_edges.len() - 1));
    md.push('\n');
    for (w, cells) in map.chair_edges.windows(2).zip(&map.cells) {
        let _ = write!(md, "| {:.2}-{:.2} m |", w[0], w[1]);
        for (ok, n) in cells {
            let _ = write!(md, " {ok}/{n} |");
        }
        md.push('\n');
    }
    md.push('\n');
}

/// Each factor's runs by its bins (equal widths, its value, or a fault's off runs apart): the
/// share of each outcome.
fn by_factor(md: &mut String, rows: &[Row], plot: Option<&str>) {
    md.push_str("## Outcomes by factor\n\n");
    if let Some(png) = plot {
        let _ = writeln!(md, "![Outcomes by factor]({png})\n");
    }
    md.push_str("Each factor's runs in bins of equal width (by value where it takes few; a fault's off runs apart); the share of each outcome.\n\n| factor | runs |");
    for o in Outcome::ALL {
        let _ = write!(md, " {} |", o.name());
    }
    md.push_str("\n| --- | --- |");
    md.push_str(&" ---: |".repeat(Outcome::ALL.len()));
    md.push('\n');
    for (name, bins) in factor_bins(rows) {
        for bin in bins {
            let n = bin.rows.len().max(1) as f64;
            let _ = write!(md, "| {name} {} | {} |", bin.label, bin.rows.len());
            for o in Outcome::ALL {
                let k = bin.rows.iter().filter(|r| r.outcome == o.name()).count();
                let _ = write!(md, " {:.0} % |", 100.0 * k as f64 / n);
            }
            md.push('\n');
        }
    }
    md.push('\n');
}

/// The failed runs whose ZMP went farthest outside its support polygon (the balance they lost),
/// each with its `exo-sim stand` line (`error` runs, which did not run, are counted above).
fn worst(md: &mut String, rows: &[Row]) {
    let margin = |r: &Row| r.metrics.get("min_zmp_margin_m").and_then(|v| v.as_f64()).unwrap_or(f64::NEG_INFINITY);
    let mut failed: Vec<&Row> =
        rows.iter().filter(|r| r.outcome != Outcome::Success.name() && r.outcome != Outcome::Error.name()).collect();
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
