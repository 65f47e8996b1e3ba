//! The paper's values (Tables 2-6, Section VIII) that the report sets beside ours, as the
//! paper prints them: a cell is the violation column and the maximum with its case.
//!
//! Table 2's header names chair-to-stand first, but its first column's domains (standing
//! shift, standing extend) are the crouch's and the text of Section VII-B matches the second
//! column to chair-to-stand (feet and chair violated for User 1): the columns are read as
//! crouch, then chair-to-stand, the order of Tables 3-6.

use super::cases::Test;
use crate::scenario::MotionChoice;

/// A row of Tables 2-6.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Metric {
    /// Joint constraint, deg.
    Joint,
    /// Friction constraint (cone and torsion), N.
    Friction,
    /// Torso pitch acceleration, deg/s^2.
    PitchAcc,
    /// User force norm, N.
    UserForce,
    /// SU tracking error.
    Tracking,
    /// SP steady-state error, positions, m.
    SteadyPos,
    /// SP steady-state error, angles, rad.
    SteadyAngle,
}

impl Metric {
    /// The rows in the paper's order.
    pub const ALL: [Metric; 7] = [
        Metric::Joint,
        Metric::Friction,
        Metric::PitchAcc,
        Metric::UserForce,
        Metric::Tracking,
        Metric::SteadyPos,
        Metric::SteadyAngle,
    ];

    /// The row's name.
    pub fn name(self) -> &'static str {
        match self {
            Metric::Joint => "Joint constraint (deg)",
            Metric::Friction => "Friction constraint (N)",
            Metric::PitchAcc => "Pitch acceleration (deg/s²)",
            Metric::UserForce => "User force (N)",
            Metric::Tracking => "Tracking error SU",
            Metric::SteadyPos => "Steady-state error SP, positions (m)",
            Metric::SteadyAngle => "Steady-state error SP, angles (rad)",
        }
    }
}

/// The paper's cell: what was violated (and where), and the maximum with its case.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cell {
    /// The "Violated" column ("×": nothing).
    pub violated: &'static str,
    /// The "Max value" column with its domain.
    pub max: &'static str,
}

const fn c(violated: &'static str, max: &'static str) -> Cell {
    Cell { violated, max }
}

/// The paper's cell of `test`, `motion`, `metric` (None for Section VIII, which has no table, and
/// for the sensor faults, which the paper does not test).
pub fn cell(test: Test, motion: MotionChoice, metric: Metric) -> Option<Cell> {
    use Metric::*;
    use MotionChoice::{ChairToCrouchToStand as Crouch, ChairToStand as C2s};
    let x = c("×", "×");
    Some(match (test, motion, metric) {
        (Test::Users, Crouch, Joint) | (Test::Users, C2s, Joint) => x,
        (Test::Users, Crouch, Friction) => c("chair (sitting)", "52.5 (User 1)"),
        (Test::Users, C2s, Friction) => c("feet, chair (sitting)", "feet 13.5, chair 14.2 (User 1)"),
        (Test::Users, Crouch, PitchAcc) => c("×", "174.3 (User 2, standing extend); nominal 106.1"),
        (Test::Users, C2s, PitchAcc) => c("×", "-144.6 (User 1, sitting); nominal 58.7"),
        (Test::Users, Crouch, UserForce) => c("×", "62 (User 3, standing shift); nominal 50.7"),
        (Test::Users, C2s, UserForce) => c("×", "35.5 (User 3, standing); nominal 33.1"),
        (Test::Users, _, Tracking) => c("×", "0.01 (User 3)"),
        (Test::Users, _, SteadyPos) => c("×", "~0"),
        (Test::Users, _, SteadyAngle) => c("×", "0.02 (User 3, mean knee)"),

        (Test::ChairHeight, Crouch, Joint) => c("0.68-0.75 m (sitting, standing shift)", "8.6 (0.75 m)"),
        (Test::ChairHeight, C2s, Joint) => c("0.45-0.48 m (sitting, standing)", "4.6 (0.45 m)"),
        (Test::ChairHeight, _, Friction) => x,
        (Test::ChairHeight, Crouch, PitchAcc) => c("×", "147.8 (0.45 m, sitting); nominal 106.1"),
        (Test::ChairHeight, C2s, PitchAcc) => c("×", "-230.9 (0.75 m, sitting); nominal 58.7"),
        (Test::ChairHeight, Crouch, UserForce) => c("×", "56.5 (0.67 m, standing shift); nominal 50.7"),
        (Test::ChairHeight, C2s, UserForce) => c("×", "33.4 (0.75 m, standing); nominal 33.1"),
        (Test::ChairHeight, _, Tracking | SteadyPos | SteadyAngle) => c("×", "~0"),

        (Test::ZeroUserForce, _, Joint | Friction | UserForce) => x,
        (Test::ZeroUserForce, Crouch, PitchAcc) => c("×", "128.4 (standing shift)"),
        (Test::ZeroUserForce, C2s, PitchAcc) => c("×", "60.3 (standing)"),
        (Test::ZeroUserForce, Crouch, Tracking) => c("×", "0.002 (standing extend)"),
        (Test::ZeroUserForce, C2s, Tracking) => c("×", "0.004 (standing)"),
        (Test::ZeroUserForce, _, SteadyPos | SteadyAngle) => c("×", "~0"),

        (Test::Spasticity, _, Joint) => x,
        (Test::Spasticity, Crouch, Friction) => {
            c("chair (sitting)", "chair x 20.7 (right); none (left); chair x 19.7 (both)")
        }
        (Test::Spasticity, C2s, Friction) => c(
            "feet, chair (sitting)",
            "chair x 28.7, left foot x 0.16 (right); left foot x 55.76, right foot x 0.34 (left); \
             left foot 59.8, chair 37.4 (both)",
        ),
        (Test::Spasticity, Crouch, PitchAcc) => c("×", "-204.1 (right), 117.9 (left), -242.7 (both; standing extend)"),
        (Test::Spasticity, C2s, PitchAcc) => c("×", "202 (right), 53.7 (left; standing), 145 (both; stopping)"),
        (Test::Spasticity, Crouch, UserForce) => c("×", "50.8 (all)"),
        (Test::Spasticity, C2s, UserForce) => c("×", "33.2 (all)"),
        (Test::Spasticity, Crouch, Tracking) => c("×", "0.02 (left)"),
        (Test::Spasticity, C2s, Tracking) => c("×", "0.01 (right)"),
        (Test::Spasticity, _, SteadyPos) => c("×", "0.001 (left, CoM x)"),
        (Test::Spasticity, Crouch, SteadyAngle) => c("×", "0.06 (both)"),
        (Test::Spasticity, C2s, SteadyAngle) => c("×", "0.05 (both)"),

        (Test::TorqueDeficiency, _, Joint) => x,
        (Test::TorqueDeficiency, Crouch, Friction) => {
            c("chair (sitting)", "none (knee); none (knee, hip); chair x 16.7, y 42.2 (all right)")
        }
        (Test::TorqueDeficiency, C2s, Friction) => c(
            "right foot, chair (sitting)",
            "right foot x 14.5, chair x 3.47, y 0.15 (knee); none (knee, hip); chair 6.5 (all right)",
        ),
        (Test::TorqueDeficiency, Crouch, PitchAcc) => c("×", "76.5 (knee), -103.34 (knee, hip), 139.7 (all right)"),
        (Test::TorqueDeficiency, C2s, PitchAcc) => c("×", "53.68 (knee), 54.55 (knee, hip), 64.2 (all right)"),
        (Test::TorqueDeficiency, Crouch, UserForce) => c("×", "50.7 (all)"),
        (Test::TorqueDeficiency, C2s, UserForce) => c("×", "33.4 (all right)"),
        (Test::TorqueDeficiency, Crouch, Tracking) => c("×", "0.02 (all right)"),
        (Test::TorqueDeficiency, C2s, Tracking) => c("×", "0.01 (knee, hip)"),
        (Test::TorqueDeficiency, _, SteadyPos) => c("×", "~0"),
        (Test::TorqueDeficiency, Crouch, SteadyAngle) => c("×", "0.02 (knee, hip)"),
        (Test::TorqueDeficiency, C2s, SteadyAngle) => c("×", "0.01 (knee, hip)"),

        (Test::Baseline | Test::SensorFaults | Test::RealContacts, _, _) => return None,
    })
}

/// Section VIII's foot-force violations at a 0.62 m chair, chair-to-stand, N: y_lit1, y_lit2,
/// ours under the baseline controller (ours under SU: none).
pub const BASELINE_FEET_VIOLATION_062_N: [(&str, f64); 3] = [("lit1", 134.0), ("lit2", 174.0), ("ours", 8.0)];
