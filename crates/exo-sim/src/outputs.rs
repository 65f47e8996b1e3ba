//! The files of a run: `summary.json` ([`crate::metrics::Summary`]), `report.md` with its PNG
//! plots (and, given a reference run on the other plant, their differences: [`comparison`]),
//! `animation.gif` ([`animation`]) and `run.mcap` (the Foxglove log, [`run_log`]).

pub mod animation;
pub mod comparison;
pub mod plots;
pub mod run_log;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::closed_loop::Run;
use crate::metrics::{
    Summary, CHAIR_FRICTION_TOLERANCE_N, FEET_TOLERANCE, JOINT_TOLERANCE_DEG, PITCH_ACC_BAND_DEG_S2,
    STEADY_STATE_TOLERANCE, ZMP_TOLERANCE_M,
};
use comparison::Comparison;

/// Why the outputs could not be written.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    /// A file could not be written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// The summary could not be serialised.
    #[error("summary.json: {0}")]
    Json(#[from] serde_json::Error),
    /// A plot could not be drawn.
    #[error("plot {name}: {message}")]
    Plot {
        /// The plot's file name.
        name: String,
        /// What went wrong.
        message: String,
    },
    /// The animation could not be made.
    #[error("animation.gif: {0}")]
    Animation(String),
    /// The MCAP log could not be written.
    #[error("run.mcap: {0}")]
    Mcap(String),
}

pub(crate) fn write_file(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    std::fs::write(path, bytes).map_err(|source| WriteError::Io { path: path.to_path_buf(), source })
}

/// Writes `summary.json`, `report.md`, the plots and `run.mcap` into `dir` (created if
/// needed); returns the files written. `root` is the repository (the URDFs the log names).
/// With `reference` (the same scenario on the other plant) the report adds their differences;
/// with `animate`, `animation.gif` opens the report (the reference drawn underneath as a
/// ghost).
pub fn write_all(
    run: &Run,
    summary: &Summary,
    reference: Option<&Run>,
    dir: &Path,
    root: &Path,
    animate: bool,
) -> Result<Vec<PathBuf>, WriteError> {
    std::fs::create_dir_all(dir).map_err(|source| WriteError::Io { path: dir.to_path_buf(), source })?;
    let mut files = Vec::new();
    let json = dir.join("summary.json");
    write_file(&json, (serde_json::to_string_pretty(summary)? + "\n").as_bytes())?;
    files.push(json);
    let gif = dir.join("animation.gif");
    let animation = match animate {
        // The reference run as a ghost (a rapier run's ideal plant).
        true => Some((animation::write(run, reference, &gif)?, gif)),
        false => None,
    };
    let mut plots = plots::draw_all(run, dir)?;
    let comparison = reference.map(|r| Comparison::of(run, r));
    let mut against = String::new();
    if let Some(c) = &comparison {
        against = c.markdown(run.plant_kind.name());
        if let Some(plot) = c.draw(dir)? {
            let _ = writeln!(against, "\n![{}]({})\n", plot.1, file_name(&plot.0));
            plots.push(plot);
        }
    }
    let report = dir.join("report.md");
    let shown = animation.as_ref().map(|(a, p)| (a, file_name(p)));
    write_file(&report, report_markdown(summary, shown, &plots, &against).as_bytes())?;
    files.push(report);
    files.extend(animation.map(|(_, p)| p));
    files.extend(plots.iter().map(|(p, _)| p.clone()));
    let log = dir.join("run.mcap");
    run_log::write(run, &log, root)?;
    files.push(log);
    Ok(files)
}

/// The short metrics table printed at the end of `exo-sim stand` and opening the report.
pub fn metrics_table(s: &Summary) -> String {
    let v = &s.violations;
    let mut rows: Vec<(String, String, String)> = vec![
        ("max tracking error (SU)".into(), format!("{:.2e}", s.max_tracking_error), "-".into()),
        (
            "SP steady-state error".into(),
            format!("{:.4} m / {:.4} rad", s.max_steady_state_error_pos_m, s.max_steady_state_error_angle_rad),
            format!("<= {} m / {} rad", STEADY_STATE_TOLERANCE[0], STEADY_STATE_TOLERANCE[1]),
        ),
        (
            "torso pitch acceleration".into(),
            format!("{:.0} .. {:.0} deg/s^2", s.min_pitch_acc_deg_s2, s.max_pitch_acc_deg_s2),
            format!("{} .. {}", PITCH_ACC_BAND_DEG_S2[0], PITCH_ACC_BAND_DEG_S2[1]),
        ),
        ("max user force (both hands)".into(), format!("{:.1} N", s.max_user_force_n), "-".into()),
        ("min ZMP margin".into(), format!("{:.3} m", s.min_zmp_margin_m), format!("ZMP excess <= {ZMP_TOLERANCE_M} m")),
        (
            "feet friction excess x / y".into(),
            format!("{:.3} / {:.3} N", v.friction_feet_n.x, v.friction_feet_n.y),
            format!("<= {FEET_TOLERANCE}"),
        ),
        (
            "chair friction excess x / y".into(),
            format!("{:.3} / {:.3} N", v.friction_chair_n.x, v.friction_chair_n.y),
            format!("<= {CHAIR_FRICTION_TOLERANCE_N}"),
        ),
        ("feet torsion excess".into(), format!("{:.3} N m", v.torsion_feet_nm), format!("<= {FEET_TOLERANCE}")),
        ("joint limit excess (Table 7)".into(), format!("{:.3} deg", v.joint_deg), format!("<= {JOINT_TOLERANCE_DEG}")),
        ("torque excess (Table 8)".into(), format!("{:.3} N m", v.torque_nm), "0".into()),
        ("foot lift-off".into(), format!("{}", v.foot_lift_off), "false".into()),
        (
            "QP fallbacks / holds / max iterations".into(),
            format!("{} / {} / {}", s.qp.fallbacks, s.qp.holds, s.qp.max_iterations),
            "-".into(),
        ),
        (
            "final CoM height".into(),
            format!("{:.3} m", s.final_com_height_m),
            format!("nominal {:.3}", s.nominal_final_com_height_m),
        ),
        ("controller faults (ticks)".into(), format!("{}", s.qp.sensor_faults), "0".into()),
    ];
    if let Some(slip) = &s.slip {
        let d = slip.distance_m;
        rows.push((
            "slip right foot / left foot / seat".into(),
            format!("{:.4} / {:.4} / {:.4} m", d[0], d[1], d[2]),
            "-".into(),
        ));
        rows.push((
            "foot lift-offs / rolls (right, left)".into(),
            format!("{:?} / {:?}", slip.foot_lift_offs, slip.foot_rolls),
            "-".into(),
        ));
    }
    let w0 = rows.iter().map(|r| r.0.len()).max().unwrap_or(0);
    let w1 = rows.iter().map(|r| r.1.len()).max().unwrap_or(0);
    let mut out = String::new();
    for (a, b, c) in rows {
        let _ = writeln!(out, "  {a:<w0$}  {b:<w1$}  {c}");
    }
    out
}

/// `SUCCESS` or `FAILED: reasons`.
pub fn verdict(s: &Summary) -> String {
    if s.success {
        format!("SUCCESS: {} stood up ({} user, chair {:.2} m)", s.motion, s.user, s.chair_height_m)
    } else {
        format!("FAILED: {}", s.failures.join("; "))
    }
}

fn file_name(p: &Path) -> String {
    p.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default()
}

/// The report; `animation` the GIF and its file name, `against` the comparison with the
/// reference run (empty: none).
fn report_markdown(
    s: &Summary,
    animation: Option<(&animation::Animation, String)>,
    plots: &[(PathBuf, String)],
    against: &str,
) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "# Closed-loop run: {}\n", s.motion);
    if let Some((a, file)) = animation {
        let caption =
            format!(
                "The run at real speed ({} frames, {} a second): side view from the right and front view, \
             the left side blue, the right red, the CoM orange, the ZMP a green triangle over the \
             stage's support polygon (green band: its extent in x, resp. y), contact forces \
             magenta ({} N per m)",
                a.frames,
                animation::FPS,
                animation::NEWTONS_PER_M
            ) + if a.ghost { "; lighter, underneath: the ideal plant's run of the same scenario" } else { "" };
        let _ = writeln!(out, "![{caption}]({file})\n\n*{caption}.*\n");
    }
    let _ = writeln!(out, "**{}**\n", verdict(s));
    let abort = match &s.abort {
        Some(a) => format!(" (the controller aborted at t = {:.3} s: {}, {})", a.t_s, a.reason, a.mode),
        None => String::new(),
    };
    let _ = writeln!(out, "Outcome: `{}`{abort}.\n", s.outcome);
    let _ = writeln!(
        out,
        "User model `{}`, chair height {:.3} m, user force {}, spasticity {}, torque deficiency {}; {:.2} s simulated.\n",
        s.user,
        s.chair_height_m,
        s.user_force,
        s.spasticity.as_deref().unwrap_or("none"),
        s.torque_deficiency.as_deref().unwrap_or("none"),
        s.duration_s
    );
    match &s.plan {
        Some(p) => {
            let cells: Vec<String> = p.cells.iter().map(|c| format!("`{}` x {:.3}", c.file, c.weight)).collect();
            let _ = writeln!(
                out,
                "The controller, fitted to `{}`, estimated the chair at {:.4} m ({:+.1} mm) from its first sensor frame and tracks the library motion of {}.\n",
                p.controller_user,
                p.chair_height_estimate_m,
                1000.0 * p.chair_height_estimate_error_m,
                cells.join(" + ")
            );
        }
        None => {
            let _ = writeln!(out, "The controller tracks the pinned motion file.\n");
        }
    }
    let _ = writeln!(out, "## Metrics (Section VII-A)\n\n```\n{}```\n", metrics_table(s));
    let _ = writeln!(out, "## Stages\n");
    let _ = writeln!(
        out,
        "| stage | motion domain | start (s) | end (s) | max \\|y\\| | pitch acc (deg/s^2) | max user force (N) | min ZMP margin (m) | feet friction (N) | chair friction (N) |"
    );
    let _ = writeln!(out, "|---|---|---|---|---|---|---|---|---|---|");
    for d in &s.domains {
        let v = &d.violations;
        let _ = writeln!(
            out,
            "| {} | {} | {:.3} | {:.3} | {:.2e} | {:.0} .. {:.0} | {:.1} | {:.3} | {:.3} / {:.3} | {:.3} / {:.3} |",
            d.name,
            d.motion_domain,
            d.start,
            d.end,
            d.max_tracking_error,
            d.min_pitch_acc_deg_s2,
            d.max_pitch_acc_deg_s2,
            d.max_user_force_n,
            d.min_zmp_margin_m,
            v.friction_feet_n.x,
            v.friction_feet_n.y,
            v.friction_chair_n.x,
            v.friction_chair_n.y
        );
    }
    let _ = writeln!(
        out,
        "\nThe plant left the chair at {}.\n",
        s.lift_off_s.map_or("no time".into(), |t| format!("{t:.4} s"))
    );
    if !against.is_empty() {
        let _ = writeln!(out, "## Against the other plant\n\n{against}");
    }
    let _ = writeln!(out, "## Plots\n");
    for (path, caption) in plots.iter().filter(|(p, _)| !against.contains(&file_name(p))) {
        let _ = writeln!(out, "![{caption}]({})\n\n*{caption}*\n", file_name(path));
    }
    out
}
