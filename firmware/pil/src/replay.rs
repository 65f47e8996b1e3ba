//! The controller built from a firmware image and run over a trace, one tick a record.
//!
//! Construction allocates (through `alloc`: the plan's parts the motion section decodes into,
//! its knots read in place from the image; the controller's domain controllers, solvers and
//! workspaces); a tick allocates nothing. The plan is dropped once the controller and the
//! estimator are built: only they and the model stay. The controller is kept on the heap, so a
//! `Replay` is small wherever it is kept and the ticks' stack starts just below its owner's
//! frame.

use alloc::boxed::Box;
use core::fmt;

use exo_control::controller::{ControlError, Controller, ControllerSettings, Fallback, Phase};
use exo_control::image::{Image, ImageError, Tag};
use exo_control::plan::image::PlanImageError;
use exo_control::sensing::BaseEstimator;
use exo_dynamics::model_image::{self, ModelImageError};
use exo_dynamics::Model;

use crate::record::{TickInput, TickOutput};

/// Why the controller could not be built from an image.
#[derive(Debug, Clone, PartialEq)]
pub enum ReplayError {
    /// The image's container.
    Image(ImageError),
    /// Its model section.
    Model(ModelImageError),
    /// Its motion section.
    Plan(PlanImageError),
    /// The estimator or the controller refused the model and plan.
    Control(ControlError),
}

impl fmt::Display for ReplayError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ReplayError::Image(e) => write!(f, "image: {e}"),
            ReplayError::Model(e) => write!(f, "image's model section: {e}"),
            ReplayError::Plan(e) => write!(f, "image's motion section: {e}"),
            ReplayError::Control(e) => write!(f, "controller: {e}"),
        }
    }
}

/// The controller, its base-state estimator and the model they run on.
pub struct Replay {
    model: Model,
    estimator: BaseEstimator,
    controller: Box<Controller>,
}

impl Replay {
    /// Everything built from a firmware image (`exo-sim export-image`), read in place, with the
    /// default settings (on the embedded QP backend, the only one without std).
    pub fn from_image(bytes: &[u8]) -> Result<Replay, ReplayError> {
        let image = Image::parse(bytes).map_err(ReplayError::Image)?;
        let model_bytes = image.section(Tag::Model).map_err(ReplayError::Image)?;
        let (model, _) = model_image::decode(model_bytes).map_err(ReplayError::Model)?;
        let plan_bytes = image.section(Tag::Motion).map_err(ReplayError::Image)?;
        let (plan, _) = exo_control::plan::image::decode(plan_bytes).map_err(ReplayError::Plan)?;
        let controller =
            Controller::new_boxed(&model, &plan, &ControllerSettings::default()).map_err(ReplayError::Control)?;
        // After the controller: its construction's transient allocations are freed by then, so
        // the estimator's workspace takes their room rather than adding to the heap's peak.
        let estimator = BaseEstimator::from_plan(&model, &plan).map_err(ReplayError::Control)?;
        Ok(Replay { model, estimator, controller })
    }

    /// One tick: the controller's input from the raw frame, then its step at the trace's `t`.
    /// The torques are the command's, the safe one's when the step failed. Allocation-free.
    pub fn tick(&mut self, input: &TickInput) -> TickOutput {
        let sensors = self.estimator.sensors(&self.model, &input.raw);
        let step_error = self.controller.step(&sensors, input.t).is_err();
        let c = self.controller.command();
        TickOutput {
            u: c.u,
            step_error,
            phase: phase_code(c.phase),
            fallback: fallback_code(c.fallback),
            domain: u8::try_from(c.domain).unwrap_or(u8::MAX),
            instructions: 0,
        }
    }
}

/// A stage as its record byte.
fn phase_code(p: Phase) -> u8 {
    match p {
        Phase::Sitting => 0,
        Phase::Stand1 => 1,
        Phase::Stand2 => 2,
        Phase::Stopping => 3,
    }
}

/// A line of defence as its record byte.
fn fallback_code(f: Fallback) -> u8 {
    match f {
        Fallback::None => 0,
        Fallback::LastOutput => 1,
        Fallback::SoftEquality => 2,
        Fallback::Hold => 3,
    }
}

/// A stage's name, from its record byte.
pub fn phase_name(code: u8) -> &'static str {
    [Phase::Sitting, Phase::Stand1, Phase::Stand2, Phase::Stopping].get(usize::from(code)).map_or("?", |p| p.name())
}
