//! The report's animations of the study's worst failed cases: the failed runs ranked by their
//! [`largest_violation`], the first few ([`super::StudyOptions::worst`], default [`WORST`]) re-run at full fidelity (the study's settings
//! with `exo-sim stand`'s plant substeps, not the study's one-substep shortcut,
//! [`super::STUDY_SUBSTEPS`]) and animated into the report's directory as `exo-sim stand`
//! animates a run (a rapier case with the ideal plant's run as its ghost).

use std::path::{Path, PathBuf};

use rayon::prelude::*;

use super::{case_name, controller_settings, CaseRun, RobustnessError, Study};
use crate::closed_loop::{simulate, RunSettings};
use crate::metrics::{summarize, Summary};
use crate::outputs::{animation, WriteError};
use crate::plants::PlantKind;

/// How many of the worst failed cases the report animates by default.
pub const WORST: usize = 3;

/// A run's largest violation, the key the worst failed cases are ranked by: the largest
/// excess of a contact force over its friction cone, N, of the feet or the chair
/// (`summary.violations`, along x or y), the violation the paper's simulator reports. A run
/// that ends with its forces not finite counts as infinite.
pub fn largest_violation(s: &Summary) -> f64 {
    let v = s.violations.friction_feet_n.max().max(s.violations.friction_chair_n.max());
    let parts = [s.violations.friction_feet_n, s.violations.friction_chair_n];
    if parts.iter().any(|a| !(a.x.is_finite() && a.y.is_finite())) {
        f64::INFINITY
    } else {
        v
    }
}

/// The worst failed cases of `runs`: those that failed, a case that another table shares
/// (the same scenario, controller and plant) counted once, by decreasing
/// [`largest_violation`], ties by more failed criteria, then in study order; the first `n`.
pub fn worst_failed(runs: &[CaseRun], n: usize) -> Vec<&CaseRun> {
    let mut failed: Vec<&CaseRun> = Vec::new();
    for r in runs.iter().filter(|r| !r.summary.success) {
        let same = |o: &&CaseRun| {
            o.case.scenario == r.case.scenario && o.case.controller == r.case.controller && o.case.plant == r.case.plant
        };
        if !failed.iter().any(same) {
            failed.push(r);
        }
    }
    // A stable sort keeps the study's order among equals.
    failed.sort_by(|a, b| {
        let key = |r: &CaseRun| (largest_violation(&r.summary), r.summary.failures.len());
        let ((va, fa), (vb, fb)) = (key(a), key(b));
        vb.total_cmp(&va).then(fb.cmp(&fa))
    });
    failed.truncate(n);
    failed
}

/// One worst case's animation.
#[derive(Debug, Clone)]
pub struct WorstCase {
    /// `motion/test/key`.
    pub name: String,
    /// The study's summary of the case.
    pub study: Summary,
    /// The full-fidelity re-run's summary.
    pub rerun: Summary,
    /// The GIF.
    pub gif: PathBuf,
    /// Frames.
    pub frames: usize,
}

/// A file name of `name` (`motion/test/key`): letters, digits, `-` and `_` kept, the rest `_`.
fn file_stem(name: &str) -> String {
    name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' { c } else { '_' }).collect()
}

/// Re-runs the `study.options.worst` worst failed cases of `study` at full fidelity in
/// parallel and writes their animations into `dir` as `worst_<rank>_<case>.gif`.
pub fn animate(study: &Study, root: &Path, dir: &Path) -> Result<Vec<WorstCase>, RobustnessError> {
    let model = super::load_nominal(root)?;
    let full = RunSettings::default().plant.substeps;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(study.options.jobs)
        .build()
        .map_err(|e| RobustnessError::Threads(e.to_string()))?;
    let worst = worst_failed(&study.runs, study.options.worst);
    remove_stale(dir)?;
    pool.install(|| {
        worst
            .par_iter()
            .enumerate()
            .map(|(k, r)| {
                let name = case_name(&r.case);
                let mut settings = RunSettings {
                    controller: controller_settings(r.case.controller, &study.options.settings.controller),
                    plant_kind: r.case.plant,
                    ..study.options.settings
                };
                settings.plant.substeps = full;
                let run = simulate(root, &r.case.scenario, &settings, &mut |_| {})
                    .map_err(|source| RobustnessError::Sim { case: name.clone(), source: Box::new(source) })?;
                let rerun = summarize(&run, root, &model)
                    .map_err(|source| RobustnessError::Metrics { case: name.clone(), source })?;
                // On rapier, the ideal plant's run of the scenario as the ghost, as `stand` draws it.
                let ghost = match r.case.plant {
                    PlantKind::Rapier => {
                        let ideal = RunSettings { plant_kind: PlantKind::Ideal, ..settings };
                        Some(simulate(root, &r.case.scenario, &ideal, &mut |_| {}).map_err(|source| {
                            RobustnessError::Sim { case: format!("{name} (ideal plant)"), source: Box::new(source) }
                        })?)
                    }
                    PlantKind::Ideal => None,
                };
                let gif = dir.join(format!("worst_{}_{}.gif", k + 1, file_stem(&name)));
                let made = animation::write(&run, ghost.as_ref(), &gif).map_err(|e| RobustnessError::Case {
                    case: name.clone(),
                    message: format!("{}: {e}", gif.display()),
                })?;
                Ok(WorstCase { name, study: r.summary.clone(), rerun, gif, frames: made.frames })
            })
            .collect()
    })
}

/// Removes the `worst_*.gif` of an earlier study in `dir`: its cases may not fail now.
fn remove_stale(dir: &Path) -> Result<(), RobustnessError> {
    let io = |path: &Path, source| RobustnessError::Output(WriteError::Io { path: path.to_path_buf(), source });
    let entries = match std::fs::read_dir(dir) {
        Ok(entries) => entries,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(io(dir, e)),
    };
    for entry in entries {
        let path = entry.map_err(|e| io(dir, e))?.path();
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if name.starts_with("worst_") && name.ends_with(".gif") {
            std::fs::remove_file(&path).map_err(|e| io(&path, e))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::Axes;
    use crate::robustness::cases::{Case, ControllerChoice, Test};
    use crate::robustness::trace::Trace;
    use crate::scenario::{Scenario, UserForce};

    /// A case of `test`/`key` at `height` whose summary has these friction excesses (feet x,
    /// chair y) and failures.
    fn case(test: Test, key: &str, height: f64, feet: f64, chair: f64, failures: usize) -> CaseRun {
        let mut summary =
            Summary { success: failures == 0, failures: vec!["x".into(); failures], ..Summary::default() };
        summary.violations.friction_feet_n = Axes { x: feet, y: 0.0 };
        summary.violations.friction_chair_n = Axes { x: 0.0, y: chair };
        let scenario = Scenario { chair_height: Some(height), user_force: UserForce::Nominal, ..Scenario::default() };
        CaseRun {
            case: Case { test, key: key.into(), scenario, controller: ControllerChoice::Su, plant: PlantKind::Ideal },
            summary,
            trace: Trace::default(),
        }
    }

    #[test]
    fn an_earlier_studys_animations_are_removed_and_nothing_else() {
        let dir = std::env::temp_dir().join(format!("exo_worst_stale_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for f in ["worst_1_old_case.gif", "worst_notes.txt", "animation.gif"] {
            std::fs::write(dir.join(f), b"x").unwrap();
        }
        remove_stale(&dir).unwrap();
        let mut left: Vec<String> =
            std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
        left.sort();
        assert_eq!(left, ["animation.gif", "worst_notes.txt"]);
        std::fs::remove_dir_all(&dir).unwrap();
        remove_stale(&dir).unwrap();
    }

    #[test]
    fn the_worst_failed_cases_are_the_largest_friction_excesses_each_run_once() {
        let runs = vec![
            case(Test::ChairHeight, "0.50", 0.50, 0.0, 0.0, 0), // succeeds: never chosen
            case(Test::ChairHeight, "0.51", 0.51, 40.0, 10.0, 2), // 40 N
            case(Test::ChairHeight, "0.52", 0.52, 2.0, 80.0, 1), // 80 N (the chair's)
            case(Test::Users, "shared", 0.52, 2.0, 80.0, 1),    // the same run again
            case(Test::ChairHeight, "0.53", 0.53, 1e9, 0.0, 5), // diverged, finite
            case(Test::ChairHeight, "0.54", 0.54, f64::NAN, 0.0, 3), // not finite: the worst
            case(Test::ChairHeight, "0.55", 0.55, 40.0, 0.0, 4), // 40 N, more failures
            case(Test::ChairHeight, "0.56", 0.56, 1.0, 0.0, 0), // succeeds despite 1 N
        ];
        let keys = |n: usize| worst_failed(&runs, n).iter().map(|r| r.case.key.clone()).collect::<Vec<_>>();
        assert_eq!(keys(3), ["0.54", "0.53", "0.52"]);
        assert_eq!(keys(10), ["0.54", "0.53", "0.52", "0.55", "0.51"]);
        assert!(keys(0).is_empty());
        assert!(worst_failed(&runs[..1], 3).is_empty());
        assert_eq!(largest_violation(&runs[2].summary), 80.0);
        assert_eq!(largest_violation(&runs[5].summary), f64::INFINITY);
    }

    #[test]
    fn file_names_keep_only_safe_characters() {
        assert_eq!(
            file_stem("chair-to-stand/sensor_faults/encoders_2^17"),
            "chair-to-stand_sensor_faults_encoders_2_17"
        );
        assert_eq!(file_stem("chair-to-stand/baseline/lit1/0.62"), "chair-to-stand_baseline_lit1_0_62");
    }
}
