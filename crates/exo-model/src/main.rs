//! `exo-model`: the URDF of a user from the model parameters, on stdout.
//!
//! ```text
//! exo-model urdf --mass KG --height M [--parameters FILE]
//! exo-model urdf --table STEM [--parameters FILE]
//! ```
//! Without `--parameters`, the bundled `assets/model_parameters.json`. Exit code 2 on bad
//! arguments, 1 on a bad parameter file or user.

use exo_model::{generate_urdf, table_urdf, Parameters, UserSpec};
use std::process::ExitCode;

const USAGE: &str = "usage: exo-model urdf (--mass KG --height M | --table STEM) [--parameters FILE]";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(text) => {
            print!("{text}");
            ExitCode::SUCCESS
        }
        Err((code, message)) => {
            eprintln!("exo-model: {message}");
            ExitCode::from(code)
        }
    }
}

fn run(args: &[String]) -> Result<String, (u8, String)> {
    let usage = |what: String| (2, format!("{what}\n{USAGE}"));
    let Some((command, rest)) = args.split_first() else { return Err(usage("no command".into())) };
    if command != "urdf" {
        return Err(usage(format!("unknown command `{command}`")));
    }
    let (mut mass, mut height, mut table, mut parameters) = (None, None, None, None);
    let mut it = rest.iter();
    while let Some(flag) = it.next() {
        let value = it.next().ok_or_else(|| usage(format!("{flag} needs a value")))?;
        let number = || value.parse::<f64>().map_err(|_| usage(format!("{flag} {value}: not a number")));
        match flag.as_str() {
            "--mass" => mass = Some(number()?),
            "--height" => height = Some(number()?),
            "--table" => table = Some(value.clone()),
            "--parameters" => parameters = Some(value.clone()),
            _ => return Err(usage(format!("unknown option `{flag}`"))),
        }
    }
    let p = match &parameters {
        Some(path) => Parameters::load(path),
        None => Parameters::bundled(),
    }
    .map_err(|e| (1, e.to_string()))?;
    let text = match (mass, height, table) {
        (Some(mass_kg), Some(height_m), None) => generate_urdf(&p, &UserSpec { mass_kg, height_m }),
        (None, None, Some(stem)) => {
            let user = p.table_user(&stem).ok_or_else(|| (1, format!("--table {stem}: no such user")))?;
            table_urdf(&p, user)
        }
        _ => return Err(usage("give --mass and --height, or --table".into())),
    };
    text.map_err(|e| (1, e.to_string()))
}
