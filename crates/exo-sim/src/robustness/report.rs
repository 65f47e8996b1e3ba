//! `REPORT.md` of a study: the conclusions, Tables 2-6 in the paper's layout with the paper's
//! cell beside ours, the ranges of operability, Section VIII and Section VI-C, the plots.

use std::fmt::Write as _;
use std::path::PathBuf;

use super::analysis::{self, interval, Verdict};
use super::cases::Test;
use super::paper::{self, Metric};
use super::worst::{largest_violation, WorstCase};
use super::{CaseRun, Study};
use crate::metrics::{Summary, COM_NOT_OVER_FEET, FINAL_COM_HEIGHT_FRACTION, JOINT_TOLERANCE_DEG};

/// Contact excess the tables list as a violation, N or N m (the paper lists 0.16 N), below the
/// success rule's thresholds.
const SHOWN: f64 = 1e-3;

/// A value of a run for a metric: the number and the stage where it occurs.
fn value(s: &Summary, metric: Metric) -> (f64, String) {
    let stage_of = |f: &dyn Fn(&crate::metrics::DomainSummary) -> f64| {
        s.domains
            .iter()
            .map(|d| (f(d), d.name.clone()))
            .max_by(|a, b| a.0.abs().total_cmp(&b.0.abs()))
            .unwrap_or((f64::NAN, String::new()))
    };
    match metric {
        Metric::Joint => (s.violations.joint_deg.max(0.0), String::new()),
        Metric::Friction => {
            (s.violations.friction_feet_n.max().max(s.violations.friction_chair_n.max()).max(0.0), String::new())
        }
        Metric::PitchAcc => stage_of(&|d| {
            if d.max_pitch_acc_deg_s2.abs() >= d.min_pitch_acc_deg_s2.abs() {
                d.max_pitch_acc_deg_s2
            } else {
                d.min_pitch_acc_deg_s2
            }
        }),
        Metric::UserForce => stage_of(&|d| d.max_user_force_n),
        Metric::Tracking => stage_of(&|d| if d.name == "stopping" { 0.0 } else { d.max_tracking_error }),
        Metric::SteadyPos => (s.max_steady_state_error_pos_m, String::new()),
        Metric::SteadyAngle => (s.max_steady_state_error_angle_rad, String::new()),
    }
}

/// What a run violates, in the paper's words (feet / chair / joints), empty if nothing.
fn violated(s: &Summary) -> Vec<String> {
    let v = &s.violations;
    let mut out = Vec::new();
    for (name, axes, tol) in [("feet", &v.friction_feet_n, SHOWN), ("chair", &v.friction_chair_n, SHOWN)] {
        let mut parts = Vec::new();
        if axes.x > tol {
            parts.push(format!("x {:.1}", axes.x));
        }
        if axes.y > tol {
            parts.push(format!("y {:.1}", axes.y));
        }
        if !parts.is_empty() {
            out.push(format!("{name} {}", parts.join(", ")));
        }
    }
    if v.torsion_feet_nm > SHOWN {
        out.push(format!("feet torsion {:.1}", v.torsion_feet_nm));
    }
    if v.joint_deg > JOINT_TOLERANCE_DEG {
        out.push(format!("joints {:.1} deg", v.joint_deg));
    }
    out
}

fn fmt_value(metric: Metric, v: f64) -> String {
    match metric {
        Metric::Joint | Metric::Friction | Metric::PitchAcc | Metric::UserForce => format!("{v:.1}"),
        Metric::Tracking | Metric::SteadyPos | Metric::SteadyAngle => format!("{v:.3}"),
    }
}

/// Our cell of a table: the cases that violate the row, and the largest value with its case.
fn our_cell(runs: &[&CaseRun], nominal: Option<&CaseRun>, metric: Metric) -> (String, String) {
    let breaks = |r: &CaseRun| match metric {
        Metric::Joint => r.summary.violations.joint_deg > JOINT_TOLERANCE_DEG,
        Metric::Friction => {
            let v = &r.summary.violations;
            v.friction_feet_n.max() > SHOWN || v.torsion_feet_nm > SHOWN || v.friction_chair_n.max() > SHOWN
        }
        _ => false,
    };
    let bad: Vec<String> = runs
        .iter()
        .filter(|r| breaks(r))
        .map(|r| {
            let what = violated(&r.summary);
            if metric == Metric::Friction {
                format!(
                    "{}: {}",
                    r.case.key,
                    what.iter().filter(|w| !w.starts_with("joints")).cloned().collect::<Vec<_>>().join("; ")
                )
            } else {
                r.case.key.clone()
            }
        })
        .collect();
    let worst = runs
        .iter()
        .map(|r| (value(&r.summary, metric), &r.case.key))
        .max_by(|a, b| a.0 .0.abs().total_cmp(&b.0 .0.abs()));
    let mut max = match worst {
        Some(((v, stage), key)) if v.is_finite() => {
            let at = if stage.is_empty() { key.clone() } else { format!("{key}, {stage}") };
            format!("{} ({at})", fmt_value(metric, v))
        }
        _ => "-".into(),
    };
    if let (Some(n), Metric::PitchAcc | Metric::UserForce) = (nominal, metric) {
        let _ = write!(max, "; nominal {}", fmt_value(metric, value(&n.summary, metric).0));
    }
    (if bad.is_empty() { "×".into() } else { bad.join("<br>") }, max)
}

fn table(out: &mut String, study: &Study, test: Test) {
    let _ = writeln!(out, "\n## {}\n", test.title());
    for &m in &study.options.motions {
        let runs: Vec<&CaseRun> = study.of(m, test).collect();
        if runs.is_empty() {
            continue;
        }
        let nominal = study.case(m, Test::Users, "nominal");
        let _ = writeln!(
            out,
            "**{}** (cases: {})\n",
            m.name(),
            runs.iter().map(|r| r.case.key.as_str()).collect::<Vec<_>>().join(", ")
        );
        let _ = writeln!(out, "| row | ours: violated | ours: max | paper: violated | paper: max |");
        let _ = writeln!(out, "|---|---|---|---|---|");
        for metric in Metric::ALL {
            let (v, max) = our_cell(&runs, nominal, metric);
            let p = paper::cell(test, m, metric);
            let _ = writeln!(
                out,
                "| {} | {v} | {max} | {} | {} |",
                metric.name(),
                p.map_or("-", |p| p.violated),
                p.map_or("-", |p| p.max)
            );
        }
        let _ = writeln!(out);
        case_table(out, &runs);
    }
}

/// Every case of a table: the verdict and its figures.
fn case_table(out: &mut String, runs: &[&CaseRun]) {
    let _ = writeln!(
        out,
        "| case | result | feet friction (N) | chair friction (N) | joints (deg) | pitch acc (deg/s²) | user force (N) | tracking | SP pos (m) / angle (rad) | failed criteria |"
    );
    let _ = writeln!(out, "|---|---|---:|---:|---:|---|---:|---:|---|---|");
    for r in runs {
        let s = &r.summary;
        let v = &s.violations;
        let _ = writeln!(
            out,
            "| {} | {} | {:.2} | {:.2} | {:.2} | {:.0} .. {:.0} | {:.1} | {:.4} | {:.4} / {:.4} | {} |",
            r.case.key,
            if s.success { "SUCCESS" } else { "FAILED" },
            v.friction_feet_n.max().max(v.torsion_feet_nm).max(0.0),
            v.friction_chair_n.max().max(0.0),
            v.joint_deg.max(0.0),
            s.min_pitch_acc_deg_s2,
            s.max_pitch_acc_deg_s2,
            s.max_user_force_n,
            s.max_tracking_error,
            s.max_steady_state_error_pos_m,
            s.max_steady_state_error_angle_rad,
            s.failures.join("; ")
        );
    }
    let _ = writeln!(out);
}

/// The sensor and actuator faults: which the controller survives, and what its checks reported.
fn fault_section(out: &mut String, study: &Study) {
    let _ = writeln!(out, "\n## {}\n", Test::SensorFaults.title());
    let _ = writeln!(
        out,
        "Each fault on the nominal user (`exo-sim stand` options in the README). *Survives*: the run succeeds \
         (success rule); *controller faults*: ticks whose frame the sensor checks or the watchdog refused (the \
         safe command) or flagged (a dead foot: the guard degraded), and the first one.\n"
    );
    for &m in &study.options.motions {
        let runs: Vec<&CaseRun> = study.of(m, Test::SensorFaults).collect();
        if runs.is_empty() {
            continue;
        }
        let _ = writeln!(out, "**{}**\n", m.name());
        let _ = writeln!(
            out,
            "| fault | survives | controller faults (ticks) | first fault | tracking | feet (N) | chair (N) | joints (deg) | pitch acc (deg/s²) | failed criteria |"
        );
        let _ = writeln!(out, "|---|---|---:|---|---:|---:|---:|---:|---|---|");
        for r in runs {
            let s = &r.summary;
            let v = &s.violations;
            let _ = writeln!(
                out,
                "| {} | {} | {} | {} | {:.4} | {:.2} | {:.2} | {:.2} | {:.0} .. {:.0} | {} |",
                r.case.key,
                if s.success { "yes" } else { "**no**" },
                s.qp.sensor_faults,
                s.first_fault.as_deref().unwrap_or("-"),
                s.max_tracking_error,
                v.friction_feet_n.max().max(v.torsion_feet_nm).max(0.0),
                v.friction_chair_n.max().max(0.0),
                v.joint_deg.max(0.0),
                s.min_pitch_acc_deg_s2,
                s.max_pitch_acc_deg_s2,
                s.failures.join("; ")
            );
        }
        let _ = writeln!(out);
    }
}

/// Whether a run ended standing: every stage run, not stopped, the final CoM at least
/// [`FINAL_COM_HEIGHT_FRACTION`] of the motion's height and over the feet (the success rule's criteria 1 and
/// 2 without the set-point errors).
fn stood_up(s: &Summary) -> bool {
    s.stopped.is_none()
        && s.domains.len() == 4
        && s.final_com_height_m >= FINAL_COM_HEIGHT_FRACTION * s.nominal_final_com_height_m
        && !s.failures.iter().any(|f| f == COM_NOT_OVER_FEET)
}

/// The friction cases on both plants: what the ideal plant counts beside what rapier does.
fn contact_section(out: &mut String, study: &Study) {
    let _ = writeln!(out, "\n## {}\n", Test::RealContacts.title());
    let _ = writeln!(
        out,
        "The paper's simulator holds every contact and counts its violations; the rapier plant (README, \
         \"Plants\") lets a foot or the seat slip, roll or lift off. Each case on both: the ideal plant's \
         verdict and contact excess (feet friction and torsion, chair friction, how far a foot's own centre of \
         pressure left its sole), then on rapier whether the exo-system stood up (every stage run, the final CoM \
         at least 0.95 of the motion's and over the feet) and the success rule's verdict, how far each contact \
         slid while touching, the feet's lift-offs and ticks rolled past 0.05 rad, and the final CoM height \
         against the motion's.\n"
    );
    for &m in &study.options.motions {
        let runs: Vec<&CaseRun> = study.of(m, Test::RealContacts).collect();
        let ideal: Vec<&CaseRun> = runs.iter().copied().filter(|r| r.case.key.ends_with("/ideal")).collect();
        if ideal.is_empty() {
            continue;
        }
        let _ = writeln!(out, "**{}**\n", m.name());
        let _ = writeln!(
            out,
            "| case | ideal | feet (N, N m) | chair (N) | foot CoP out (cm) | rapier: stood up | rapier | feet slip R / L (mm) | seat slip (mm) | lift-offs R / L | rolled ticks R / L | final CoM (m) | rapier's failed criteria |"
        );
        let _ = writeln!(out, "|---|---|---:|---:|---:|---|---|---|---:|---|---|---|---|");
        for i in ideal {
            let case = i.case.key.trim_end_matches("/ideal");
            let Some(r) = runs.iter().find(|r| r.case.key == format!("{case}/rapier")) else { continue };
            let (si, sr) = (&i.summary, &r.summary);
            let v = &si.violations;
            let slip = sr.slip.unwrap_or_default();
            let _ = writeln!(
                out,
                "| {case} | {} | {:.1} | {:.1} | {:.1} | {} | {} | {:.1} / {:.1} | {:.1} | {} / {} | {} / {} | {:.3} / {:.3} | {} |",
                if si.success { "SUCCESS" } else { "FAILED" },
                v.friction_feet_n.max().max(v.torsion_feet_nm).max(0.0),
                v.friction_chair_n.max().max(0.0),
                100.0 * v.foot_cop_m,
                if stood_up(sr) { "yes" } else { "**no**" },
                if sr.success { "SUCCESS" } else { "FAILED" },
                1e3 * slip.distance_m[0],
                1e3 * slip.distance_m[1],
                1e3 * slip.distance_m[2],
                slip.foot_lift_offs[0],
                slip.foot_lift_offs[1],
                slip.foot_rolls[0],
                slip.foot_rolls[1],
                sr.final_com_height_m,
                sr.nominal_final_com_height_m,
                sr.failures.join("; ")
            );
        }
        let _ = writeln!(out);
    }
}

/// The report's Markdown; `plots` are (file, caption) pairs in the same directory.
pub fn markdown(study: &Study, plots: &[(PathBuf, String)], worst: &[WorstCase]) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "# Robustness study (Sections VI-C, VII, VIII)\n");
    let _ = writeln!(
        out,
        "Motions: {}. {} cases ({} distinct closed-loop runs) on {} threads in {:.1} s wall. Every run is \
         judged by the success rule of `exo-sim stand` (README, \"Success\"); the paper's numbers come \
         from its Tables 2-6 and Section VIII. Fields of `robustness.json`: the README's \"Robustness study\".\n",
        study.options.motions.iter().map(|m| m.name()).collect::<Vec<_>>().join(", "),
        study.runs.len(),
        study.simulated,
        study.threads,
        study.wall_s
    );
    let _ = writeln!(out, "## The paper's conclusions on our model\n");
    let _ = writeln!(out, "| conclusion | on our model | evidence |");
    let _ = writeln!(out, "|---|---|---|");
    for c in analysis::conclusions(study) {
        let v = match c.verdict {
            Verdict::Reproduced => "reproduced",
            Verdict::NotReproduced => "**not reproduced**",
            Verdict::NotTested => "not tested",
        };
        let _ = writeln!(out, "| {} | {v} | {} |", c.claim, c.evidence);
    }

    let _ = writeln!(out, "\n## Ranges of operability\n");
    let _ = writeln!(out, "| motion | chair height by joint bounds | by success | heights that fail | user masses that succeed (kg) | that fail |");
    let _ = writeln!(out, "|---|---|---|---|---|---|");
    for &m in &study.options.motions {
        let r = analysis::chair_range(study, m);
        let (ok, failed) = analysis::user_masses(study, m);
        let heights = |v: &[f64]| v.iter().map(|h| format!("{h:.2}")).collect::<Vec<_>>().join(", ");
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {ok:?} | {failed:?} |",
            m.name(),
            interval(r.as_ref().and_then(|r| r.by_joint_bounds)),
            interval(r.as_ref().and_then(|r| r.by_success)),
            r.as_ref().map_or(String::new(), |r| heights(&r.failures)),
        );
    }
    let _ = writeln!(
        out,
        "\nThe paper's ranges by joint bounds: chair-to-stand 0.49-0.75 m (violations 0.45-0.48 m), \
         chair-to-crouch-to-stand 0.45-0.67 m (violations 0.68-0.75 m); Atalante's users 50-90 kg."
    );

    for test in [Test::Users, Test::ChairHeight, Test::ZeroUserForce, Test::Spasticity, Test::TorqueDeficiency] {
        table(&mut out, study, test);
    }

    let _ = writeln!(out, "\n## {}\n", Test::Baseline.title());
    let _ = writeln!(
        out,
        "The baseline QP I/O controller: the SU QP without the friction, torsion, CoP and ZMP rows (torque and \
         user-force error, the dynamics, the torque bounds), on the objectives of eq. 36 or ours; `ours_su` is \
         our SU controller. The paper (chair-to-stand, 0.62 m): feet violations lit1 {} N, lit2 {} N, ours under \
         the baseline {} N, none under SU; every user fails under the baselines, User 3 succeeds with ours.\n",
        paper::BASELINE_FEET_VIOLATION_062_N[0].1,
        paper::BASELINE_FEET_VIOLATION_062_N[1].1,
        paper::BASELINE_FEET_VIOLATION_062_N[2].1
    );
    for &m in &study.options.motions {
        let b = analysis::baseline(study, m);
        if b.is_empty() {
            continue;
        }
        let _ = writeln!(out, "**{}**\n", m.name());
        let _ = writeln!(out, "| objectives | case | result | feet friction (N) | feet torsion (N m) | chair friction (N) | max \\|pitch acc\\| (deg/s²) |");
        let _ = writeln!(out, "|---|---|---|---:|---:|---:|---:|");
        for (o, cells) in &b {
            for (k, c) in cells {
                let _ = writeln!(
                    out,
                    "| {o} | {k} | {} | {:.1} | {:.2} | {:.1} | {:.0} |",
                    if c.success { "SUCCESS" } else { "FAILED" },
                    c.feet_friction_n,
                    c.feet_torsion_nm,
                    c.chair_friction_n,
                    c.max_abs_pitch_acc_deg_s2
                );
            }
        }
        let _ = writeln!(out);
    }

    fault_section(&mut out, study);
    contact_section(&mut out, study);
    worst_section(&mut out, worst);

    let _ = writeln!(out, "\n## Section VI-C: stability of SP\n");
    for (m, s) in &study.stability {
        let eig: Vec<String> = s.eigenvalues.iter().map(|e| format!("{:.2}{:+.2}i", e[0], e[1])).collect();
        let _ =
            writeln!(out, "- **{}**: max real part {:.3}; eigenvalues {}", m.name(), s.max_real_part, eig.join(", "));
    }
    if !plots.is_empty() {
        let _ = writeln!(out, "\n## Plots\n");
        for (p, caption) in plots {
            let name = p.file_name().map_or(String::new(), |n| n.to_string_lossy().into_owned());
            let _ = writeln!(out, "![{caption}]({name})\n\n*{caption}*\n");
        }
    }
    out
}

/// The animations of the worst failed cases, each with its study verdict and its re-run's.
fn worst_section(out: &mut String, worst: &[WorstCase]) {
    if worst.is_empty() {
        return;
    }
    let _ = writeln!(out, "\n## The worst failed cases, animated\n");
    let _ = writeln!(
        out,
        "The {} failed runs with the largest violation (the largest friction-cone excess of a foot or the \
         chair, N; a case two tables share counted once; `robustness::worst`), re-run at full fidelity \
         ({} plant substeps a tick as `exo-sim stand`, not the study's {}) and animated as `exo-sim stand` \
         does.\n",
        worst.len(),
        crate::closed_loop::RunSettings::default().plant.substeps,
        super::STUDY_SUBSTEPS
    );
    for (k, w) in worst.iter().enumerate() {
        let name = w.gif.file_name().map_or(String::new(), |n| n.to_string_lossy().into_owned());
        let verdict = |s: &crate::metrics::Summary| match s.success {
            true => "SUCCESS".to_string(),
            false => format!("FAILED: {}", s.failures.join("; ")),
        };
        let caption = format!(
            "{}. `{}`: largest violation {:.4e} N in the study, {:.4e} N re-run at full fidelity ({} frames)",
            k + 1,
            w.name,
            largest_violation(&w.study),
            largest_violation(&w.rerun),
            w.frames
        );
        let _ = writeln!(
            out,
            "![{caption}]({name})\n\n*{caption}.* Study: {}. Re-run: {}.\n",
            verdict(&w.study),
            verdict(&w.rerun)
        );
    }
}
