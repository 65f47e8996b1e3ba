//! The robustness study (Sections VI-C, VII, VIII): every test of the paper on our model, for
//! each motion, run in parallel, summarised by the success rule of [`crate::metrics`] and
//! reported beside the paper's tables ([`report`]).
//!
//! - [`cases`]: the cases of Tables 2-6 and of Section VIII, and the controllers;
//! - [`trace`]: what the plots keep of a run;
//! - [`analysis`]: the ranges of operability, the baseline comparison, the paper's conclusions
//!   checked one by one, and `robustness.json`;
//! - [`paper`]: the paper's values;
//! - [`worst`]: the worst failed cases, re-run at full fidelity and animated;
//! - `report`, `plots`: `REPORT.md` and its PNGs.

pub mod analysis;
pub mod cases;
pub mod paper;
mod plots;
mod report;
pub mod trace;
pub mod worst;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use exo_control::controller::{ControllerSettings, Objectives as ControlObjectives};
use exo_dynamics::urdf::Base;
use exo_dynamics::Model;
use rayon::prelude::*;

use crate::closed_loop::{simulate, RunSettings};
use crate::error::SimError;
use crate::metrics::{summarize, MetricsError, Summary};
use crate::outputs::WriteError;
use crate::plants::PlantKind;
use crate::scenario::{MotionChoice, Scenario};
use crate::stability::{linearise, Stability, StabilityError, StabilitySettings};
use cases::{Case, ControllerChoice, Objectives, Selection};
use trace::Trace;

/// What a study runs.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyOptions {
    /// The motions (default: both).
    pub motions: Vec<MotionChoice>,
    /// Every case, or a few per table.
    pub selection: Selection,
    /// Worker threads (0: one per core).
    pub jobs: usize,
    /// Plant and controller settings of every run (the baseline runs change the controller's
    /// objectives and contact rows only). Default: [`RunSettings::default`] with
    /// [`STUDY_SUBSTEPS`] plant substeps.
    pub settings: RunSettings,
    /// How many of the worst failed cases [`Study::write`] re-runs and animates (default
    /// [`worst::WORST`]; 0: none).
    pub worst: usize,
}

/// RK4 substeps a tick in the study (`exo-sim stand`: 4). One 1 ms step changes no metric of
/// the success rule: on the nominal runs, the left spasticity and User 1 of both motions, every
/// summary figure agreed with 4 substeps to 5 significant digits (User 1's violent chair-to-stand:
/// pitch acceleration 2339.27 against 2339.30 deg/s², foot friction 162.4493 against 162.4491 N),
/// contact drift stayed below 1e-9 m, and a run takes about a third less time; the tests check a
/// case both ways.
pub const STUDY_SUBSTEPS: usize = 1;

impl Default for StudyOptions {
    fn default() -> Self {
        let mut settings = RunSettings::default();
        settings.plant.substeps = STUDY_SUBSTEPS;
        StudyOptions {
            motions: vec![MotionChoice::ChairToStand, MotionChoice::ChairToCrouchToStand],
            selection: Selection::Full,
            jobs: 0,
            settings,
            worst: worst::WORST,
        }
    }
}

/// One case's result.
#[derive(Debug, Clone)]
pub struct CaseRun {
    /// The case.
    pub case: Case,
    /// Its `summary.json` content.
    pub summary: Summary,
    /// Its plotted signals.
    pub trace: Trace,
}

/// A finished study.
#[derive(Debug, Clone)]
pub struct Study {
    /// The options it ran with.
    pub options: StudyOptions,
    /// Every case, in the order of [`cases::cases`] per motion.
    pub runs: Vec<CaseRun>,
    /// Section VI-C for each motion.
    pub stability: BTreeMap<MotionChoice, Stability>,
    /// Distinct closed-loop runs simulated (cases shared by two tables run once).
    pub simulated: usize,
    /// Worker threads used.
    pub threads: usize,
    /// Wall time of the whole study, s.
    pub wall_s: f64,
}

/// Why a study failed (a case that fails the success rule is a result, not an error).
#[derive(Debug, thiserror::Error)]
pub enum RobustnessError {
    /// A case could not be set up.
    #[error("case {case}: {message}")]
    Case {
        /// The case.
        case: String,
        /// What is wrong.
        message: String,
    },
    /// A run could not be simulated.
    #[error("{case}: {source}")]
    Sim {
        /// The case.
        case: String,
        /// The simulator's error (boxed: it is large).
        source: Box<SimError>,
    },
    /// A run could not be summarised.
    #[error("{case}: metrics: {source}")]
    Metrics {
        /// The case.
        case: String,
        /// The error.
        source: MetricsError,
    },
    /// The stability analysis failed.
    #[error("stability of {motion}: {source}")]
    Stability {
        /// The motion.
        motion: &'static str,
        /// The error.
        source: Box<StabilityError>,
    },
    /// The worker threads could not be started.
    #[error("worker threads: {0}")]
    Threads(String),
    /// The outputs could not be written.
    #[error(transparent)]
    Output(#[from] WriteError),
}

impl CaseRun {
    /// `motion/test/key`, the case's name in errors and logs.
    pub fn name(&self) -> String {
        case_name(&self.case)
    }
}

fn case_name(c: &Case) -> String {
    format!("{}/{}/{}", c.scenario.motion.name(), c.test.key(), c.key)
}

/// The controller settings of `choice` on top of `base`.
pub fn controller_settings(choice: ControllerChoice, base: &ControllerSettings) -> ControllerSettings {
    let mut s = *base;
    if let ControllerChoice::Baseline(o) = choice {
        s.domain.contact_constraints = false;
        s.domain.soft_outputs = true;
        // Section VIII's controller is the paper's: no disturbance estimate either.
        s.disturbance.enabled = false;
        s.objectives = match o {
            Objectives::Ours => ControlObjectives::Motion,
            Objectives::Lit1 => ControlObjectives::Literature1,
            Objectives::Lit2 => ControlObjectives::Literature2,
        };
    }
    s
}

/// Runs the study of `options` with the repository at `root`; `progress(done, total)` after
/// each distinct run.
pub fn run(
    root: &Path,
    options: &StudyOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Study, RobustnessError> {
    let start = Instant::now();
    let mut all: Vec<Case> = Vec::new();
    for &motion in &options.motions {
        let cs = cases::cases(motion, crate::plan::DEFAULT_CHAIR_HEIGHT_M, options.selection)
            .map_err(|message| RobustnessError::Case { case: motion.name().into(), message })?;
        all.extend(cs);
    }
    // Distinct runs: a case that another table already runs (the nominal, the Section VIII
    // cases of SU) is simulated once.
    let mut distinct: Vec<(Scenario, ControllerChoice, PlantKind)> = Vec::new();
    let index: Vec<usize> = all
        .iter()
        .map(|c| {
            let key = (c.scenario.clone(), c.controller, c.plant);
            distinct.iter().position(|d| *d == key).unwrap_or_else(|| {
                distinct.push(key);
                distinct.len() - 1
            })
        })
        .collect();
    let first_case: Vec<&Case> =
        (0..distinct.len()).filter_map(|d| index.iter().position(|&i| i == d).map(|k| &all[k])).collect();

    let model = load_nominal(root)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs)
        .build()
        .map_err(|e| RobustnessError::Threads(e.to_string()))?;
    let threads = pool.current_num_threads();
    let done = AtomicUsize::new(0);
    let total = distinct.len() + options.motions.len();
    let results: Vec<Result<(Summary, Trace), RobustnessError>> = pool.install(|| {
        distinct
            .par_iter()
            .zip(first_case.par_iter())
            .map(|((scenario, controller, plant_kind), case)| {
                let settings = RunSettings {
                    controller: controller_settings(*controller, &options.settings.controller),
                    plant_kind: *plant_kind,
                    ..options.settings
                };
                let name = case_name(case);
                let run = simulate(root, scenario, &settings, &mut |_| {})
                    .map_err(|source| RobustnessError::Sim { case: name.clone(), source: Box::new(source) })?;
                let summary =
                    summarize(&run, root, &model).map_err(|source| RobustnessError::Metrics { case: name, source })?;
                let trace = Trace::of(&run);
                progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
                Ok((summary, trace))
            })
            .collect()
    });
    let results = results.into_iter().collect::<Result<Vec<_>, _>>()?;
    let stability: Vec<Result<(MotionChoice, Stability), RobustnessError>> = pool.install(|| {
        options
            .motions
            .par_iter()
            .map(|&motion| {
                let s = linearise(root, motion, &StabilitySettings::default())
                    .map_err(|source| RobustnessError::Stability { motion: motion.name(), source: Box::new(source) })?;
                progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
                Ok((motion, s))
            })
            .collect()
    });
    let stability = stability.into_iter().collect::<Result<BTreeMap<_, _>, _>>()?;
    let runs = all
        .into_iter()
        .zip(index)
        .map(|(case, i)| {
            let (summary, trace) = results[i].clone();
            CaseRun { case, summary, trace }
        })
        .collect();
    Ok(Study {
        options: options.clone(),
        runs,
        stability,
        simulated: distinct.len(),
        threads,
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// The controller's model (the nominal URDF), for the SP outputs of the metrics.
fn load_nominal(root: &Path) -> Result<Model, RobustnessError> {
    let path = root.join("assets/urdf/exo_nominal.urdf");
    Model::from_urdf_file(&path, Base::Floating).map_err(|e| RobustnessError::Case {
        case: "nominal model".into(),
        message: format!("{}: {e}", path.display()),
    })
}

impl Study {
    /// The runs of one motion and test.
    pub fn of(&self, motion: MotionChoice, test: cases::Test) -> impl Iterator<Item = &CaseRun> {
        self.runs.iter().filter(move |r| r.case.scenario.motion == motion && r.case.test == test)
    }

    /// One case's run.
    pub fn case(&self, motion: MotionChoice, test: cases::Test, key: &str) -> Option<&CaseRun> {
        self.of(motion, test).find(|r| r.case.key == key)
    }

    /// Writes `robustness.json`, `REPORT.md`, the plots and the animations of the worst failed
    /// cases (re-run at full fidelity, [`worst`]) into `dir` (`root`: the repository); returns
    /// the files.
    pub fn write(&self, dir: &Path, root: &Path) -> Result<Vec<PathBuf>, RobustnessError> {
        std::fs::create_dir_all(dir).map_err(|source| WriteError::Io { path: dir.to_path_buf(), source })?;
        let json = dir.join("robustness.json");
        let text = serde_json::to_string_pretty(&analysis::json(self)).map_err(WriteError::Json)?;
        crate::outputs::write_file(&json, (text + "\n").as_bytes())?;
        let plots = plots::draw_all(self, root, dir)?;
        let worst = worst::animate(self, root, dir)?;
        let md = dir.join("REPORT.md");
        crate::outputs::write_file(&md, report::markdown(self, &plots, &worst).as_bytes())?;
        let mut files = vec![json, md];
        files.extend(plots.into_iter().map(|(p, _)| p));
        files.extend(worst.into_iter().map(|w| w.gif));
        Ok(files)
    }
}
