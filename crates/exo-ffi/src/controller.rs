//! [`State`]: what lives in the caller's buffer: the model, the base estimator and the hybrid
//! controller built from a firmware image, the deadline, and the tag that tells a live buffer.
//! The tick, with its deadline check and safe command.

use core::ptr;

use exo_control::controller::{Controller, ControllerSettings};
use exo_control::image::{Image, Tag};
use exo_control::plan::image as plan_image;
use exo_control::qp::QpBackend;
use exo_control::sensing::BaseEstimator;
use exo_dynamics::{model_image, Model};

use crate::command::{ExoCommand, EXO_FALLBACK_HOLD, EXO_QP_UNSOLVED};
use crate::frame::{ExoRawFrame, EXO_NU};
use crate::status::{
    of_control, of_image, of_model, of_plan, ExoStatus, EXO_DEADLINE_OVERRUN, EXO_ERR_BAD_ARGUMENT,
    EXO_ERR_MODEL_SECTION, EXO_ERR_MOTION_SECTION, EXO_ERR_PANIC, EXO_OK,
};

/// The tag of a live buffer (its first word): "EXOCTRL" and the layout's version.
pub(crate) const LIVE: u64 = u64::from_le_bytes(*b"EXOCTRL1");

/// The settings every controller of the C ABI runs: the defaults, on the embedded QP backend
/// (the one without std and without allocation in a tick; a host build that links Clarabel
/// still runs the embedded solver here).
pub fn controller_settings() -> ControllerSettings {
    let mut s = ControllerSettings::default();
    s.domain.backend = QpBackend::Embedded;
    s
}

/// The buffer's layout: the tag first, so that it is read before anything else.
#[repr(C)]
pub(crate) struct Slot {
    /// [`LIVE`] while the state is initialised.
    pub tag: u64,
    /// The state.
    pub state: State,
}

/// A controller built from an image, and its tick.
pub(crate) struct State {
    model: Model,
    estimator: BaseEstimator,
    controller: Controller,
    torque_max: [f64; EXO_NU],
    deadline_s: f64,
    /// A panic was caught inside a tick: every later tick gives the safe command.
    pub poisoned: bool,
}

impl State {
    /// Builds the controller of the image `bytes` (checked, then read in place) with the tick
    /// deadline `deadline_s` (> 0; infinite: no check) in `dst`. All allocation happens here.
    /// Written field by field, once everything is built: the controller's top-level structure
    /// (tens of kB) is not copied through a `State` and a `Result` on the stack.
    ///
    /// # Safety
    /// `dst` is aligned and valid for writes of a `State`; what it holds is overwritten, not
    /// dropped. On `Err` nothing is written.
    pub unsafe fn build_in(dst: *mut State, bytes: &[u8], deadline_s: f64) -> Result<(), ExoStatus> {
        if deadline_s.is_nan() || deadline_s <= 0.0 {
            return Err(EXO_ERR_BAD_ARGUMENT);
        }
        let image = Image::parse(bytes).map_err(of_image)?;
        let model_bytes = image.section(Tag::Model).map_err(of_image)?;
        let motion_bytes = image.section(Tag::Motion).map_err(of_image)?;
        let (model, used) = model_image::decode(model_bytes).map_err(of_model)?;
        if used != model_bytes.len() {
            return Err(EXO_ERR_MODEL_SECTION);
        }
        let (plan, used) = plan_image::decode(motion_bytes).map_err(of_plan)?;
        if used != motion_bytes.len() {
            return Err(EXO_ERR_MOTION_SECTION);
        }
        let settings = controller_settings();
        // SAFETY: the caller's contract on `dst`; every field is written once, the controller
        // straight from the constructor's result (and dropped again if the estimator fails, so
        // that nothing stays written on `Err`).
        unsafe {
            match Controller::new(&model, &plan, &settings) {
                Ok(c) => ptr::addr_of_mut!((*dst).controller).write(c),
                Err(e) => return Err(of_control(e)),
            }
            // After the controller: its construction's transient allocations are freed by then,
            // so the estimator's workspace takes their room rather than adding to the peak.
            let estimator = match BaseEstimator::from_plan(&model, &plan) {
                Ok(e) => e,
                Err(e) => {
                    ptr::drop_in_place(ptr::addr_of_mut!((*dst).controller));
                    return Err(of_control(e));
                }
            };
            ptr::addr_of_mut!((*dst).model).write(model);
            ptr::addr_of_mut!((*dst).estimator).write(estimator);
            ptr::addr_of_mut!((*dst).torque_max).write(settings.domain.torque_max_nm);
            ptr::addr_of_mut!((*dst).deadline_s).write(deadline_s);
            ptr::addr_of_mut!((*dst).poisoned).write(false);
        }
        Ok(())
    }

    /// One tick at `t` on `frame`, the previous tick having taken `last_tick_s` by the
    /// caller's timer. Allocation-free.
    pub fn step(&mut self, frame: &ExoRawFrame, t: f64, last_tick_s: f64) -> (ExoStatus, ExoCommand) {
        if self.poisoned {
            return self.safe(t, EXO_ERR_PANIC);
        }
        // (An infinite duration is an overrun.)
        if last_tick_s.is_nan() || last_tick_s < 0.0 {
            return self.safe(t, EXO_ERR_BAD_ARGUMENT);
        }
        if last_tick_s > self.deadline_s {
            return self.safe(t, EXO_DEADLINE_OVERRUN);
        }
        let sensors = self.estimator.sensors(&self.model, &frame.raw());
        match self.controller.step(&sensors, t) {
            Ok(c) => (EXO_OK, ExoCommand::new(c, c.fault.map_or(EXO_OK, of_control))),
            // The controller's command is its safe one now; `safe` marks it as every refused
            // tick's (no QP this tick).
            Err(e) => self.safe(t, of_control(e)),
        }
    }

    /// The safe command at `t` for `code`: the last torques held, clamped to the torque bounds
    /// (the controller's own hold fallback, which its command already is after a refused
    /// tick), no QP solved this tick.
    pub fn safe(&self, t: f64, code: ExoStatus) -> (ExoStatus, ExoCommand) {
        let mut c = ExoCommand::new(self.controller.command(), code);
        if t.is_finite() {
            c.t = t;
        }
        for (u, &m) in c.u.iter_mut().zip(&self.torque_max) {
            *u = if u.is_finite() { u.clamp(-m, m) } else { 0.0 };
        }
        c.fallback = EXO_FALLBACK_HOLD;
        c.qp_status = EXO_QP_UNSOLVED;
        c.iterations = 0;
        (code, c)
    }
}
