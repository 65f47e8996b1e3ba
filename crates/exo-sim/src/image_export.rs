//! The firmware image of a motion (`exo-sim export-image`, `exo.export_image`): the motion's own
//! model (the URDF its meta names, checked against the motion's SHA-256) and its plan, in the
//! controller core's image format (`exo_control::image`, `exo_dynamics::model_image`,
//! `exo_control::plan::image`), which firmware reads in place from flash.

use std::path::{Path, PathBuf};

use exo_control::image::{ImageWriter, Tag};
use exo_control::outputs::OutputError;
use exo_control::{Motion, MotionError};
use exo_dynamics::urdf::{Base, UrdfError};
use exo_dynamics::{model_image, Model};
use serde::Serialize;

/// Why a motion could not be made into an image.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// The motion file could not be read, or its model is not the one it names.
    #[error("motion: {0}")]
    Motion(#[from] MotionError),
    /// The motion's URDF could not be loaded.
    #[error("{path}: {source}")]
    Urdf {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        source: UrdfError,
    },
    /// The motion's outputs are not a plan the controller takes.
    #[error("motion {path}: {source}")]
    Plan {
        /// The motion file.
        path: PathBuf,
        /// What is wrong.
        source: OutputError,
    },
    /// The image would exceed the format's sizes.
    #[error("the image of {0} exceeds the format's sizes")]
    TooLarge(PathBuf),
    /// The image could not be written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
}

/// What an image holds, as `export-image` prints it.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ImageSummary {
    /// The image's bytes in all.
    pub bytes: usize,
    /// The model section's bytes.
    pub model_bytes: usize,
    /// The motion section's bytes.
    pub motion_bytes: usize,
    /// The motion's domains.
    pub domains: usize,
    /// Its knots, over all domains.
    pub knots: usize,
}

/// The image of `motion_file` (its model resolved under `root`) and its summary.
pub fn image_of(root: &Path, motion_file: &Path) -> Result<(Vec<u8>, ImageSummary), ExportError> {
    let motion = Motion::load(motion_file)?;
    let urdf = root.join(&motion.meta.urdf.file);
    motion.check_urdf(&urdf)?;
    let model =
        Model::from_urdf_file(&urdf, Base::Floating).map_err(|source| ExportError::Urdf { path: urdf, source })?;
    let plan = motion.plan().map_err(|source| ExportError::Plan { path: motion_file.to_path_buf(), source })?;
    let (model_bytes, motion_bytes) = (model_image::encode(&model), exo_control::plan::image::encode(&plan));
    let summary = ImageSummary {
        bytes: 0,
        model_bytes: model_bytes.len(),
        motion_bytes: motion_bytes.len(),
        domains: plan.domains.len(),
        knots: plan.domains.iter().map(|d| d.knots.len()).sum(),
    };
    let bytes = ImageWriter::new()
        .section(Tag::Model, model_bytes)
        .section(Tag::Motion, motion_bytes)
        .finish()
        .ok_or_else(|| ExportError::TooLarge(motion_file.to_path_buf()))?;
    let summary = ImageSummary { bytes: bytes.len(), ..summary };
    Ok((bytes, summary))
}

/// Writes the image of `motion_file` to `out`.
pub fn export(root: &Path, motion_file: &Path, out: &Path) -> Result<ImageSummary, ExportError> {
    let (bytes, summary) = image_of(root, motion_file)?;
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|source| ExportError::Io { path: dir.to_path_buf(), source })?;
    }
    std::fs::write(out, &bytes).map_err(|source| ExportError::Io { path: out.to_path_buf(), source })?;
    Ok(summary)
}
