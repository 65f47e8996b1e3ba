//! [`OutputSet`]: the outputs a QP I/O controller regulates, one type for the motion's virtual
//! constraints (eq. 29), the set point of the SP controller (eq. 35) and the literature
//! baselines (eq. 36).

use exo_dynamics::{center_of_mass, com_jacobian, com_jdot_qdot, Data, Model, EXO_JOINT_ORDER};
use nalgebra::{DMatrixViewMut, SMatrix};

use super::{check_state, coordinate, OutputError, OutputTerms, VirtualConstraints, MAX_OUTPUTS, NQ};

const YAW: usize = coordinate("base_yaw");
const PITCH: usize = coordinate("base_pitch");
const ROLL: usize = coordinate("base_roll");
const L_KNEE: usize = coordinate("l_knee");
const R_KNEE: usize = coordinate("r_knee");
const L_ANKLE: usize = coordinate("l_ankle_sagittal");
const R_ANKLE: usize = coordinate("r_ankle_sagittal");

/// One output of the fixed sets.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Row {
    /// A world component (0 x, 1 y, 2 z) of the centre of mass, m.
    Com(usize),
    /// One coordinate, q[k].
    Coordinate(usize),
    /// (q[a] + q[b]) / 2.
    Mean(usize, usize),
    /// (q[a] - q[b]) / 2.
    HalfDifference(usize, usize),
}

impl Row {
    fn uses_com(self) -> bool {
        matches!(self, Row::Com(_))
    }
}

/// Eq. 35: CoM x, CoM y, mean knee, half knee difference, torso pitch, torso yaw.
const SET_POINT: [Row; 6] = [
    Row::Com(0),
    Row::Com(1),
    Row::Mean(L_KNEE, R_KNEE),
    Row::HalfDifference(L_KNEE, R_KNEE),
    Row::Coordinate(PITCH),
    Row::Coordinate(YAW),
];
const SET_POINT_NAMES: [&str; 6] = ["com_x", "com_y", "knee_mean", "knee_half_difference", "torso_pitch", "torso_yaw"];

/// Eq. 36, y_lit1: CoM x, CoM y, yaw, CoM z, half knee difference, mean sagittal ankle.
const LITERATURE_1: [Row; 6] = [
    Row::Com(0),
    Row::Com(1),
    Row::Coordinate(YAW),
    Row::Com(2),
    Row::HalfDifference(L_KNEE, R_KNEE),
    Row::Mean(L_ANKLE, R_ANKLE),
];
const LITERATURE_1_NAMES: [&str; 6] =
    ["com_x", "com_y", "torso_yaw", "com_z", "knee_half_difference", "ankle_sagittal_mean"];

/// Eq. 36, y_lit2: pitch, roll, yaw, mean knee, half knee difference, mean sagittal ankle.
const LITERATURE_2: [Row; 6] = [
    Row::Coordinate(PITCH),
    Row::Coordinate(ROLL),
    Row::Coordinate(YAW),
    Row::Mean(L_KNEE, R_KNEE),
    Row::HalfDifference(L_KNEE, R_KNEE),
    Row::Mean(L_ANKLE, R_ANKLE),
];
const LITERATURE_2_NAMES: [&str; 6] =
    ["torso_pitch", "torso_roll", "torso_yaw", "knee_mean", "knee_half_difference", "ankle_sagittal_mean"];

/// The outputs a QP I/O controller regulates. Whichever the variant,
/// [`OutputSet::evaluate`] fills the same [`OutputTerms`] (h, J_h, Jdot_h qdot, J_h qdot), so
/// the QP assembly (eq. 33, 44) takes any of them.
///
/// The fixed sets are 6 outputs each, in the order of the paper's vectors; "mean knee" is
/// (q_knee^left + q_knee^right) / 2, "half knee difference" (q_knee^left - q_knee^right) / 2, the
/// "mean sagittal ankle" (q_ankle^left + q_ankle^right) / 2, the torso angles the base's yaw,
/// pitch and roll (ZYX Euler). Their CoM rows come from exo-dynamics ([`center_of_mass`],
/// [`com_jacobian`], [`com_jdot_qdot`]; world axes); the others are constant selections of q, so
/// their `Jdot qdot` is zero. They need the model in [`EXO_JOINT_ORDER`]
/// ([`OutputSet::check_model`], once, at construction).
// NOTE: the virtual constraints' fixed-capacity storage (~16 KB) makes that variant large;
// boxing it would need the heap, which the real-time core does without.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum OutputSet {
    /// The domain's virtual constraints of the motion file (eq. 29); tracked by the SU
    /// controller against the Bezier h_d(t).
    VirtualConstraints(VirtualConstraints),
    /// Eq. 35, the SP controller's set-point outputs: [CoM x, CoM y, mean knee, half knee
    /// difference, torso pitch, torso yaw].
    SetPoint,
    /// Eq. 36, the first literature baseline y_lit1: [CoM x, CoM y, torso yaw, CoM z, half knee
    /// difference, mean sagittal ankle].
    Literature1,
    /// Eq. 36, the second literature baseline y_lit2: [torso pitch, torso roll, torso yaw, mean
    /// knee, half knee difference, mean sagittal ankle].
    Literature2,
}

impl From<VirtualConstraints> for OutputSet {
    fn from(vc: VirtualConstraints) -> Self {
        OutputSet::VirtualConstraints(vc)
    }
}

impl OutputSet {
    /// Number of outputs ny.
    pub fn ny(&self) -> usize {
        match self {
            OutputSet::VirtualConstraints(vc) => vc.ny(),
            _ => MAX_OUTPUTS,
        }
    }

    /// The outputs' names for the fixed sets (those above); `None` for virtual constraints,
    /// whose names are in the motion file (`motion::VirtualConstraints::outputs`).
    pub fn names(&self) -> Option<&'static [&'static str; 6]> {
        match self {
            OutputSet::VirtualConstraints(_) => None,
            OutputSet::SetPoint => Some(&SET_POINT_NAMES),
            OutputSet::Literature1 => Some(&LITERATURE_1_NAMES),
            OutputSet::Literature2 => Some(&LITERATURE_2_NAMES),
        }
    }

    /// Whether the set needs the dynamics model (a CoM row): y_sp and y_lit1 do; virtual
    /// constraints and y_lit2 leave `model` and `data` untouched.
    pub fn uses_model(&self) -> bool {
        self.rows().is_some_and(|rows| rows.iter().any(|r| r.uses_com()))
    }

    /// Checks, once at construction, that `model` has the exo's 18 coordinates in
    /// [`EXO_JOINT_ORDER`] (the fixed sets' rows and the CoM Jacobian's columns rely on it).
    pub fn check_model(&self, model: &Model) -> Result<(), OutputError> {
        model.check_joint_order(&EXO_JOINT_ORDER)?;
        Ok(())
    }

    /// Evaluates h0(q), J_h(q) (ny x 18), Jdot_h(q, qdot) qdot and J_h qdot into `out`.
    /// `q` and `qdot`: 18 finite entries; `data` built for `model`. Allocation-free; on error
    /// `out` is untouched.
    pub fn evaluate(
        &self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
        qdot: &[f64],
        out: &mut OutputTerms,
    ) -> Result<(), OutputError> {
        let rows = match self {
            OutputSet::VirtualConstraints(vc) => return vc.evaluate(q, qdot, out),
            OutputSet::SetPoint => &SET_POINT,
            OutputSet::Literature1 => &LITERATURE_1,
            OutputSet::Literature2 => &LITERATURE_2,
        };
        check_state("q", q)?;
        check_state("qdot", qdot)?;
        let mut com = [0.0; 3];
        let mut com_jac = SMatrix::<f64, 3, NQ>::zeros();
        let mut com_acc = [0.0; 3];
        if rows.iter().any(|r| r.uses_com()) {
            com.copy_from_slice(center_of_mass(model, data, q)?.as_slice());
            com_jacobian(model, data, q, &mut DMatrixViewMut::from_slice(com_jac.as_mut_slice(), 3, NQ))?;
            com_acc.copy_from_slice(com_jdot_qdot(model, data, q, qdot)?.as_slice());
        }
        out.reset(rows.len());
        for (r, row) in rows.iter().enumerate() {
            match *row {
                Row::Com(axis) => {
                    out.h[r] = com[axis];
                    for c in 0..NQ {
                        out.jacobian[(r, c)] = com_jac[(axis, c)];
                    }
                    out.jdot_qdot[r] = com_acc[axis];
                }
                Row::Coordinate(k) => {
                    out.h[r] = q[k];
                    out.jacobian[(r, k)] = 1.0;
                }
                Row::Mean(a, b) => {
                    out.h[r] = 0.5 * (q[a] + q[b]);
                    out.jacobian[(r, a)] = 0.5;
                    out.jacobian[(r, b)] += 0.5;
                }
                Row::HalfDifference(a, b) => {
                    out.h[r] = 0.5 * (q[a] - q[b]);
                    out.jacobian[(r, a)] = 0.5;
                    out.jacobian[(r, b)] -= 0.5;
                }
            }
        }
        out.finish_rate(qdot);
        Ok(())
    }

    fn rows(&self) -> Option<&'static [Row; 6]> {
        match self {
            OutputSet::VirtualConstraints(_) => None,
            OutputSet::SetPoint => Some(&SET_POINT),
            OutputSet::Literature1 => Some(&LITERATURE_1),
            OutputSet::Literature2 => Some(&LITERATURE_2),
        }
    }
}
