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
        /// The URDF (floating base added).
        #[arg(long, default_value = "assets/urdf/exo_nominal.urdf")]
        urdf: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Model { urdf } => match exo_sim::model_summary::summary(&urdf) {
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
