//! `exo-sim`: the command line of exo.

use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use exo_control::qp::QpBackend;
use exo_sim::closed_loop::RunSettings;
use exo_sim::plants::PlantKind;
use exo_sim::run::Stage;
use exo_sim::scenario::faults::{Encoders, Faults, FootFault, ImuFault, Ripple};
use exo_sim::scenario::{MotionChoice, Scenario, Spasticity, TorqueDeficiency, UserChoice, UserForce};

#[derive(Parser)]
#[command(name = "exo-sim", version, about = "Sit-to-stand simulation of a lower-limb exoskeleton")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print the summary of a model: DoF, joint table with limits, masses, standing CoM, frames.
    Model {
        /// The URDF (floating base added); default: the nominal model of the repository.
        #[arg(long)]
        urdf: Option<PathBuf>,
    },
    /// Stand the exo-system up from the chair under the controller (closed loop) and write
    /// summary.json, report.md, plots and run.mcap.
    Stand(Box<StandArgs>),
    /// The robustness study of the paper (Sections VI-C, VII, VIII) for both motions: write
    /// robustness.json, REPORT.md and plots.
    Robustness(RobustnessArgs),
    /// The operating envelope: success by chair height (0.45-0.75 m every 0.01) x user x motion
    /// on the ideal and the rapier plant, controller fitted to the user: write envelope.json,
    /// ENVELOPE.md and heat maps.
    Envelope(EnvelopeArgs),
    /// A Monte-Carlo campaign: runs drawn from a config of factors (default: the device's
    /// designed range), each on its user's own model, journalled (an interrupted campaign
    /// resumes); write runs.jsonl, runs.parquet, campaign.json (the success rate and its 95 %
    /// interval) and REPORT.md with its plots.
    Campaign(CampaignArgs),
    /// Write a motion and its model as the firmware image the controller core reads in place
    /// from flash (versioned, CRC-32 checksummed; README, "Firmware"; docs/firmware.md); print its sizes as JSON.
    ExportImage {
        /// The motion file (MCAP); its model is the URDF its meta names, checked by hash.
        #[arg(long)]
        motion: PathBuf,
        /// The image file to write.
        #[arg(long)]
        out: PathBuf,
    },
}

#[derive(clap::Args)]
struct CampaignArgs {
    /// The config (TOML, one table a factor); default: the designed range.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Runs in all.
    #[arg(long, default_value_t = 1000)]
    runs: u64,
    /// The campaign's seed (each run's own seed is drawn from it and its index).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Worker threads (default: one per core).
    #[arg(long, default_value_t = 0)]
    jobs: usize,
    /// Output directory (its journal is resumed).
    #[arg(long, default_value = "out/campaign")]
    out: PathBuf,
}

#[derive(clap::Args)]
struct EnvelopeArgs {
    /// Worker threads (default: one per core).
    #[arg(long, default_value_t = 0)]
    jobs: usize,
    /// Only this motion (default: both).
    #[arg(long, value_parser = MotionChoice::parse)]
    motion: Option<MotionChoice>,
    /// Only this plant (default: both).
    #[arg(long, value_parser = exo_sim::scenario::parse_plant)]
    plant: Option<PlantKind>,
    /// Only this user (default: the four of Table 1).
    #[arg(long, value_parser = Scenario::parse_controller_user)]
    user: Option<String>,
    /// The chair heights' step, m.
    #[arg(long, default_value_t = 0.01)]
    step: f64,
    /// The user's arm force in every run: nominal (zeta*), zero (Table 4) or a factor on zeta*.
    #[arg(long, default_value = "nominal", value_parser = UserForce::parse)]
    user_force: UserForce,
    /// Output directory.
    #[arg(long, default_value = "out/envelope")]
    out: PathBuf,
}

#[derive(clap::Args)]
struct RobustnessArgs {
    /// Only this motion (default: both).
    #[arg(long, value_parser = MotionChoice::parse)]
    motion: Option<MotionChoice>,
    /// Worker threads (default: one per core).
    #[arg(long, default_value_t = 0)]
    jobs: usize,
    /// A few cases per table instead of all of them.
    #[arg(long)]
    reduced: bool,
    /// The controller's QP solver in every run: clarabel or embedded.
    #[arg(long, default_value = "clarabel", value_parser = exo_sim::scenario::parse_qp_backend)]
    qp_backend: QpBackend,
    /// How many of the worst failed cases the report re-runs at full fidelity and animates.
    #[arg(long, default_value_t = exo_sim::robustness::worst::WORST)]
    worst: usize,
    /// Output directory.
    #[arg(long, default_value = "out/robustness")]
    out: PathBuf,
}

#[derive(clap::Args)]
struct StandArgs {
    /// The nominal motion.
    #[arg(long, default_value = "chair-to-stand", value_parser = MotionChoice::parse)]
    motion: MotionChoice,
    /// Pin one motion file (e.g. trajectories/chair_to_stand.mcap), the controller on its
    /// model; default: the motion library (trajectories/library/), the controller choosing its
    /// motion by the chair height it estimates.
    #[arg(long)]
    motion_file: Option<PathBuf>,
    /// The plant's model (Table 1): nominal, user1, user2, user3 or a URDF path.
    #[arg(long, default_value = "nominal", value_parser = UserChoice::parse)]
    user: UserChoice,
    /// The user the controller is fitted to on the library (default: the plant's; nominal on
    /// another user is Table 2's mismatch case).
    #[arg(long, value_parser = Scenario::parse_controller_user)]
    controller_user: Option<String>,
    /// Chair height, m (default: the pinned motion's, or 0.60).
    #[arg(long, allow_negative_numbers = true)]
    chair_height: Option<f64>,
    /// The user's arm force: nominal (zeta*), zero, or a factor on zeta*.
    #[arg(long, default_value = "nominal", value_parser = UserForce::parse)]
    user_force: UserForce,
    /// Knee spasticity: left, right or both, optionally :NM (default 15 N m of flexion).
    #[arg(long, value_parser = Spasticity::parse)]
    spasticity: Option<Spasticity>,
    /// Motor torque deficiency: right, left, all or joint names (r_knee,r_hip_sagittal),
    /// optionally :FRACTION (default 0.15).
    #[arg(long, value_parser = TorqueDeficiency::parse)]
    torque_deficiency: Option<TorqueDeficiency>,
    /// Simulated time, s (default: the motion's duration + 1 s).
    #[arg(long, allow_negative_numbers = true)]
    duration: Option<f64>,
    /// Sensor fault: encoder quantisation, counts a turn (e.g. 131072 = 2^17), optionally :HZ,
    /// the cutoff of a first-order filter on the rates (default: the raw one-tick difference).
    #[arg(long, value_parser = Faults::parse_encoders)]
    encoders: Option<Encoders>,
    /// Sensor fault: IMU white noise, orientation std deg, optionally :rate std deg/s.
    #[arg(long, value_parser = Faults::parse_imu_noise)]
    imu_noise: Option<(f64, f64)>,
    /// Sensor fault: IMU bias on pitch and roll, deg.
    #[arg(long, allow_negative_numbers = true, value_parser = Faults::parse_imu_bias)]
    imu_bias: Option<f64>,
    /// Sensor fault: the controller gets the frame read this many ticks earlier.
    #[arg(long, value_parser = Faults::parse_latency)]
    latency: Option<u32>,
    /// Sensor fault: a foot's force sensors stuck at zero or dropping out (NaN):
    /// right|left:stuck[@T] or right|left:dropout[@T][+D] (T s, default 0; D s, default 0.02).
    #[arg(long, value_parser = Faults::parse_foot)]
    foot_fault: Option<FootFault>,
    /// Actuator fault: torque ripple, relative amplitude A, optionally @HZ (default 50 Hz).
    #[arg(long, value_parser = Faults::parse_ripple)]
    torque_ripple: Option<Ripple>,
    /// Seed of the sensor noise.
    #[arg(long, default_value = "0", value_parser = Faults::parse_seed)]
    fault_seed: u64,
    /// The plant: ideal (every contact held, violations counted) or rapier (feet and seat can
    /// slip, tip and lift off).
    #[arg(long, default_value = "ideal", value_parser = exo_sim::scenario::parse_plant)]
    plant: PlantKind,
    /// The controller's QP solver: clarabel (the reference) or embedded (the no_std dual
    /// active-set solver firmware runs).
    #[arg(long, default_value = "clarabel", value_parser = exo_sim::scenario::parse_qp_backend)]
    qp_backend: QpBackend,
    /// Run the controller without its joint-torque disturbance estimate (the paper's controller;
    /// README, "Faults").
    #[arg(long)]
    no_disturbance_estimate: bool,
    /// The plant is a user of this mass, kg, on their own model (with --user-height-m; the
    /// `assets/` generator's, written to OUT/user.urdf); the controller fitted to the nearest
    /// library user unless --controller-user says.
    #[arg(long, requires = "user_height_m", conflicts_with = "user")]
    user_mass_kg: Option<f64>,
    /// The height of that user, m.
    #[arg(long, requires = "user_mass_kg")]
    user_height_m: Option<f64>,
    /// The plant's foot friction (default: the motion's; the controller keeps the motion's).
    #[arg(long, allow_negative_numbers = true)]
    mu_feet: Option<f64>,
    /// The plant's chair friction (as above).
    #[arg(long, allow_negative_numbers = true)]
    mu_chair: Option<f64>,
    /// RK4 substeps a tick of the ideal plant (default 4; the studies and campaigns run 1).
    #[arg(long)]
    substeps: Option<usize>,
    /// Output directory.
    #[arg(long, default_value = "out/stand")]
    out: PathBuf,
    /// Skip animation.gif (the report then opens with its metrics).
    #[arg(long)]
    no_animation: bool,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Model { urdf } => {
            exo_sim::model_summary::summary(&urdf.unwrap_or_else(|| repo_root().join("assets/urdf/exo_nominal.urdf")))
                .map(|s| {
                    print!("{s}");
                    true
                })
                .map_err(|e| e.to_string())
        }
        Command::Stand(args) => stand(*args),
        Command::Robustness(args) => robustness(args),
        Command::Envelope(args) => envelope(args),
        Command::Campaign(args) => campaign(args),
        Command::ExportImage { motion, out } => exo_sim::image_export::export(&repo_root(), &motion, &out)
            .map_err(|e| e.to_string())
            .and_then(|summary| serde_json::to_string(&summary).map_err(|e| e.to_string()))
            .map(|json| {
                println!("{json}");
                true
            }),
    };
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(3),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// Runs the closed loop; Ok(success).
fn stand(args: StandArgs) -> Result<bool, String> {
    let root = repo_root();
    let (user, controller_user) = match (args.user_mass_kg, args.user_height_m) {
        (Some(mass_kg), Some(height_m)) => {
            let params = exo_model::Parameters::bundled().map_err(|e| e.to_string())?;
            let text = exo_model::generate_urdf(&params, &exo_model::UserSpec { mass_kg, height_m })
                .map_err(|e| e.to_string())?;
            std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;
            let urdf = args.out.join("user.urdf");
            std::fs::write(&urdf, text).map_err(|e| format!("{}: {e}", urdf.display()))?;
            let fitted = args
                .controller_user
                .unwrap_or_else(|| exo_sim::campaign::scenario::nearest_user(&params, mass_kg, height_m));
            (UserChoice::Path(urdf), Some(fitted))
        }
        _ => (args.user, args.controller_user),
    };
    let scenario = Scenario {
        motion: args.motion,
        motion_file: args.motion_file,
        user,
        controller_user,
        chair_height: args.chair_height,
        user_force: args.user_force,
        spasticity: args.spasticity,
        torque_deficiency: args.torque_deficiency,
        duration: args.duration,
        faults: Faults {
            encoders: args.encoders,
            imu: ImuFault {
                noise_deg: args.imu_noise.map_or(0.0, |n| n.0),
                gyro_noise_deg_s: args.imu_noise.map_or(0.0, |n| n.1),
                bias_deg: args.imu_bias.unwrap_or(0.0),
            },
            latency_ticks: args.latency.unwrap_or(0),
            foot: args.foot_fault,
            torque_ripple: args.torque_ripple,
            seed: args.fault_seed,
        },
    };
    scenario.validate().map_err(|e| e.to_string())?;
    let bar = indicatif::ProgressBar::new(1000);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {percent}% ({elapsed})")
            .map_err(|e| e.to_string())?
            .progress_chars("=> "),
    );
    bar.set_message(format!("simulating {}", scenario.motion.name()));
    let mut settings = RunSettings { plant_kind: args.plant, ..RunSettings::default() };
    settings.plant.friction = exo_sim::campaign::scenario::plant_friction(args.mu_feet, args.mu_chair);
    if let Some(n) = args.substeps {
        settings.plant.substeps = n;
    }
    settings.controller.domain.backend = args.qp_backend;
    settings.controller.disturbance.enabled = !args.no_disturbance_estimate;
    // On rapier, the ideal plant runs the same scenario as the report's reference.
    let mut stage = Stage::IdealPlant;
    let done = exo_sim::run::stand(&root, &scenario, &settings, true, &mut |s, f| {
        if s != stage {
            stage = s;
            bar.set_message("the ideal plant's reference run");
        }
        bar.set_position((f * 1000.0) as u64);
    })
    .map_err(|e| e.to_string())?;
    bar.finish_and_clear();
    let files = done.write(&args.out, &root, !args.no_animation).map_err(|e| e.to_string())?;
    let (run, summary) = (&done.run, &done.summary);
    println!(
        "{} on the {} model, {} plant, chair {:.2} m, {:.2} s simulated",
        summary.motion, summary.user, summary.plant, summary.chair_height_m, summary.duration_s
    );
    if let Some(p) = &summary.plan {
        let cells: Vec<String> =
            p.cells.iter().map(|c| format!("{:.2} m x {:.2}", c.chair_height_m, c.weight)).collect();
        println!(
            "controller on {}, chair estimated {:.4} m ({:+.1} mm), library cells {}",
            p.controller_user,
            p.chair_height_estimate_m,
            1000.0 * p.chair_height_estimate_error_m,
            cells.join(" + ")
        );
    }
    print!("{}", exo_sim::outputs::metrics_table(summary));
    if let Some(f) = &summary.first_fault {
        println!("first controller fault {f}");
    }
    if run.wall_s > 0.0 {
        println!(
            "real-time factor {:.1}x ({:.2} s simulated in {:.2} s)",
            run.sim_s / run.wall_s,
            run.sim_s,
            run.wall_s
        );
    }
    println!("wrote {}", files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>().join(", "));
    println!("{}", exo_sim::outputs::verdict(summary));
    Ok(summary.success)
}

/// The progress bar of a batch of runs (`robustness`, `envelope`): done of total.
fn runs_bar(message: &'static str) -> Result<indicatif::ProgressBar, String> {
    let bar = indicatif::ProgressBar::new(1);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} runs ({elapsed})")
            .map_err(|e| e.to_string())?
            .progress_chars("=> "),
    );
    bar.set_message(message);
    Ok(bar)
}

/// Runs the robustness study; Ok(true): it ran (its cases' verdicts are results, not errors).
fn robustness(args: RobustnessArgs) -> Result<bool, String> {
    use exo_sim::robustness::{self, cases::Selection, StudyOptions};
    let root = repo_root();
    let mut options = StudyOptions {
        selection: if args.reduced { Selection::Reduced } else { Selection::Full },
        jobs: args.jobs,
        worst: args.worst,
        ..StudyOptions::default()
    };
    if let Some(m) = args.motion {
        options.motions = vec![m];
    }
    options.settings.controller.domain.backend = args.qp_backend;
    let bar = runs_bar("robustness")?;
    let study = robustness::run(&root, &options, &|done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    })
    .map_err(|e| e.to_string())?;
    bar.finish_and_clear();
    let writing = std::time::Instant::now();
    let files = study.write(&args.out, &root).map_err(|e| e.to_string())?;
    println!(
        "{} cases ({} runs) on {} threads in {:.1} s; the report, its plots and the worst failed cases \
         re-run and animated in {:.1} s",
        study.runs.len(),
        study.simulated,
        study.threads,
        study.wall_s,
        writing.elapsed().as_secs_f64()
    );
    for c in robustness::analysis::conclusions(&study) {
        println!("{:>15}: {:?}: {}", c.key, c.verdict, c.evidence);
    }
    println!("wrote {}", files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>().join(", "));
    Ok(true)
}

/// Runs the envelope; Ok(true): it ran (its cells' verdicts are results, not errors).
fn envelope(args: EnvelopeArgs) -> Result<bool, String> {
    use exo_sim::envelope::{self, EnvelopeOptions};
    let root = repo_root();
    if !(args.step.is_finite() && args.step >= 0.001 && args.step <= 0.3) {
        return Err(format!("--step {} m is outside 0.001-0.3 m", args.step));
    }
    let mut options = EnvelopeOptions { jobs: args.jobs, user_force: args.user_force, ..EnvelopeOptions::default() };
    options.heights.2 = args.step;
    if let Some(m) = args.motion {
        options.motions = vec![m];
    }
    if let Some(p) = args.plant {
        options.plants = vec![p];
    }
    if let Some(u) = args.user {
        options.users = vec![u];
    }
    let bar = runs_bar("envelope")?;
    let env = envelope::run(&root, &options, &|done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    })
    .map_err(|e| e.to_string())?;
    bar.finish_and_clear();
    let files = env.write(&args.out).map_err(|e| e.to_string())?;
    let ok = env.cells.iter().filter(|c| c.success).count();
    println!(
        "{ok} of {} cells succeed ({} runs on {} threads in {:.1} s)",
        env.cells.len(),
        env.cells.iter().filter(|c| c.ran).count(),
        env.threads,
        env.wall_s
    );
    for p in &options.plants {
        for u in &options.users {
            let gaps = env.uncovered(u, p.name());
            println!("{:>6} {:>7}: {} heights without a motion that stands up", p.name(), u, gaps.len());
        }
    }
    println!("wrote {}", files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>().join(", "));
    Ok(true)
}

/// The repository: the working directory when it holds `assets/urdf`, else the one this binary
/// was built from.
/// Runs a campaign; Ok(true): it ran (its runs' outcomes are results, not errors).
fn campaign(args: CampaignArgs) -> Result<bool, String> {
    let bar = runs_bar("campaign")?;
    let summary = exo_sim::campaign::campaign(
        &repo_root(),
        &args.out,
        args.config.as_deref(),
        args.runs,
        args.seed,
        args.jobs,
        &|done, total| {
            bar.set_length(total);
            bar.set_position(done);
        },
    )
    .map_err(|e| e.to_string())?;
    bar.finish_and_clear();
    let [lo, hi] = summary.success_wilson95;
    println!(
        "{} of {} runs succeed ({:.1} %, 95 % interval {:.1}-{:.1} %); {}",
        summary.outcomes.get("success").copied().unwrap_or(0),
        summary.runs,
        100.0 * summary.success_rate,
        100.0 * lo,
        100.0 * hi,
        summary.outcomes.iter().map(|(k, v)| format!("{k} {v}")).collect::<Vec<_>>().join(", ")
    );
    println!(
        "ran {} runs on {} threads in {:.1} s ({:.1} runs/min, {})",
        summary.ran, summary.threads, summary.wall_s, summary.runs_per_min, summary.cpu
    );
    println!("wrote {} (and runs.parquet, REPORT.md with its plots)", args.out.join("campaign.json").display());
    Ok(true)
}

fn repo_root() -> PathBuf {
    if Path::new("assets/urdf/exo_nominal.urdf").exists() {
        PathBuf::from(".")
    } else {
        PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
    }
}
