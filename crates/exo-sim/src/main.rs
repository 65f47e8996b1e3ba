//! `exo-sim`: the command line of exo.

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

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
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Model { urdf } => match exo_sim::model_summary::summary(&urdf.unwrap_or_else(nominal_urdf)) {
            Ok(s) => {
                print!("{s}");
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::FAILURE
            }
        },
    }
}

/// The nominal URDF: `assets/urdf/exo_nominal.urdf` of the working directory when run from
/// the repository root, else the one of the repository this binary was built from.
fn nominal_urdf() -> PathBuf {
    let relative = PathBuf::from("assets/urdf/exo_nominal.urdf");
    if relative.exists() {
        relative
    } else {
        PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/urdf/exo_nominal.urdf"))
    }
}
