//! [`Parameters`]: a checked parameter file and what follows from it alone.

use crate::error::ParametersError;
use crate::exo_lengths::SoleSize;
use crate::parameter_file::{ParameterFile, TableUser};
use crate::standing::centred_sole_ahead;
use crate::validation::validate;
use std::path::Path;

/// The file this crate carries, `assets/model_parameters.json` of the same commit.
const BUNDLED: &str = include_str!("../../../assets/model_parameters.json");
/// How errors name the bundled file.
const BUNDLED_NAME: &str = "assets/model_parameters.json (bundled)";

/// The model parameters: a file of the `assets/model_parameters.json` layout whose values
/// passed the checks, and the sole centre they imply.
#[derive(Debug, Clone)]
pub struct Parameters {
    file: ParameterFile,
    sole: SoleSize,
}

impl Parameters {
    /// Reads and checks the file at `path`; errors name the file and the field.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ParametersError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let text =
            std::fs::read_to_string(path).map_err(|source| ParametersError::Io { path: name.clone(), source })?;
        Self::from_json(&text, &name)
    }

    /// The parameters of the file this crate was built with (`assets/model_parameters.json`).
    pub fn bundled() -> Result<Self, ParametersError> {
        Self::from_json(BUNDLED, BUNDLED_NAME)
    }

    /// Parses and checks `text`; `name` is how errors call the file.
    pub fn from_json(text: &str, name: &str) -> Result<Self, ParametersError> {
        let mut de = serde_json::Deserializer::from_str(text);
        let file: ParameterFile = serde_path_to_error::deserialize(&mut de).map_err(|e| ParametersError::Layout {
            path: name.to_string(),
            field: e.path().to_string(),
            message: e.inner().to_string(),
        })?;
        de.end().map_err(|e| ParametersError::Layout {
            path: name.to_string(),
            field: ".".to_string(),
            message: e.to_string(),
        })?;
        validate(name, &file)?;
        let ahead = centred_sole_ahead(&file);
        let sole = SoleSize { length: file.sole.length_m, width: file.sole.width_m, ahead };
        Ok(Self { file, sole })
    }

    /// The file's content.
    pub fn file(&self) -> &ParameterFile {
        &self.file
    }

    /// The sole plate: its length, width and the derived centre ahead of the ankle.
    pub fn sole(&self) -> SoleSize {
        self.sole
    }

    /// The users of Table 1.
    pub fn table_users(&self) -> &[TableUser] {
        &self.file.users.table
    }

    /// The Table 1 user of file stem `stem` (e.g. `exo_nominal`).
    pub fn table_user(&self, stem: &str) -> Option<&TableUser> {
        self.file.users.table.iter().find(|u| u.stem == stem)
    }

    /// The exo's mass alone (kg), the same for every user.
    pub fn exo_mass_kg(&self) -> f64 {
        self.file.exo.mass_kg
    }
}
