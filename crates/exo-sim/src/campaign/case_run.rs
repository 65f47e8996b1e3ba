//! One campaign run, by its index: drawn from the config and the campaign's seed, simulated on
//! the sampled user's own model, judged and flattened into a journal [`Row`]. Every backend
//! (the local cores, Ray's tasks through the wheel) runs a case through this one function, so
//! their rows agree bit for bit.

use std::path::Path;

use exo_model::{generate_urdf, Parameters, UserSpec};
use serde_json::{Map, Value};

use super::{scenario, CampaignError, Case, Config, Row};
use crate::closed_loop::simulate;
use crate::metrics::summarize;
use crate::outcome::Outcome;

/// An `error` row of run `index`: its drawn case (the nominal one where it cannot be drawn),
/// `detail` saying why.
pub fn error_row(config: &Config, seed: u64, index: u64, detail: String) -> Row {
    let case = Case::draw(config, seed, index).unwrap_or_else(|_| Case::nominal(index, 0));
    Row { case, outcome: Outcome::Error.name().into(), detail, metrics: Map::new() }
}

/// Runs `indices` of the campaign of `config` seeded `seed` (what a remote worker calls), their
/// rows in that order, the users' models written to `scratch` while they run.
pub fn run_cases(
    root: &Path,
    scratch: &Path,
    config: &Config,
    seed: u64,
    indices: &[u64],
) -> Result<Vec<Row>, CampaignError> {
    let params = Parameters::bundled().map_err(|e| CampaignError::Parameters(e.to_string()))?;
    std::fs::create_dir_all(scratch).map_err(|source| CampaignError::Io { path: scratch.to_path_buf(), source })?;
    Ok(indices.iter().map(|&index| run_case(root, scratch, &params, config, seed, index)).collect())
}

/// Run `index` of the campaign of `config` seeded `seed`, on the data at `root`, its user's
/// model written to `scratch` while it runs: its row, an `error` row where it could not be
/// drawn, set up or judged.
pub fn run_case(root: &Path, scratch: &Path, params: &Parameters, config: &Config, seed: u64, index: u64) -> Row {
    let error =
        |case: Case, detail: String| Row { case, outcome: Outcome::Error.name().into(), detail, metrics: Map::new() };
    let case = match Case::draw(config, seed, index) {
        Ok(c) => c,
        Err(e) => return error(Case::nominal(index, 0), e.to_string()),
    };
    let urdf = scratch.join(format!("run_{index}.urdf"));
    let result = (|| -> Result<Row, String> {
        let text = generate_urdf(params, &UserSpec { mass_kg: case.user_mass_kg, height_m: case.user_height_m })
            .map_err(|e| e.to_string())?;
        std::fs::write(&urdf, text).map_err(|e| format!("{}: {e}", urdf.display()))?;
        let (scenario, settings) = scenario::scenario(params, &case, &urdf).map_err(|e| e.to_string())?;
        let run = simulate(root, &scenario, &settings, &mut |_| {}).map_err(|e| e.to_string())?;
        let model_file = root.join(&run.motion.meta.urdf.file);
        let model = exo_dynamics::Model::from_urdf_file(&model_file, exo_dynamics::urdf::Base::Floating)
            .map_err(|e| format!("{}: {e}", model_file.display()))?;
        let summary = summarize(&run, root, &model).map_err(|e| e.to_string())?;
        let detail = summary.failures.join("; ");
        let value = serde_json::to_value(&summary).map_err(|e| e.to_string())?;
        let mut metrics = Map::new();
        flatten("", &value, &mut metrics);
        // The plant's model file is the run's temporary one; the case holds the user, the row
        // its outcome.
        metrics.remove("user");
        metrics.remove("outcome");
        Ok(Row { case: case.clone(), outcome: summary.outcome.clone(), detail, metrics })
    })();
    // The model is re-made from the row's values; it is not kept.
    let _ = std::fs::remove_file(&urdf);
    result.unwrap_or_else(|detail| error(case, detail))
}

/// The scalars of `value` under dotted names (`violations.zmp_m`); lists are left out but for
/// the failures (one text).
fn flatten(prefix: &str, value: &Value, out: &mut Map<String, Value>) {
    match value {
        Value::Object(map) => {
            for (k, v) in map {
                let name = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                flatten(&name, v, out);
            }
        }
        Value::Array(items) if prefix == "failures" => {
            let texts: Vec<&str> = items.iter().filter_map(Value::as_str).collect();
            out.insert(prefix.into(), Value::String(texts.join("; ")));
        }
        Value::Array(_) => {}
        v => {
            out.insert(prefix.into(), v.clone());
        }
    }
}
