//! The initial seated pose of a run on a chair of a given height (Section VII-B).
//!
//! The motion's first knot is seated at rest on its own chair height. For another height (and on
//! the rapier plant, whose ground is real, for another user's model) the pose is re-solved: the
//! soles stay flat where the motion puts them (both 6-D poses; with [`Soles::OnGround`], flat on
//! the ground below), the sitting point is at the new height, the torso pitch is the motion's;
//! among the poses that meet these 14 conditions, the one closest to the first knot (Euclidean in q). Solved by
//! Gauss-Newton steps on the conditions, each followed by the projection of (q0 - q) onto their
//! null space (the minimum-norm correction); once that projection no longer moves q (or after
//! half the iterations), plain Gauss-Newton steps take the conditions to 1e-12. (With the legs
//! near full extension, on the highest chairs, the combined steps alone stall near 1e-9: their
//! null-space part re-adds a second-order residual every step.)

use exo_dynamics::{frame_jacobian, frame_placement, Data, Model};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

const PITCH: usize = 4;
const MAX_ITERATIONS: usize = 50;
const TOLERANCE: f64 = 1e-12;

/// Why the pose could not be found.
#[derive(Debug, thiserror::Error)]
pub enum InitialError {
    /// The model lacks a frame.
    #[error("model has no frame '{0}'")]
    MissingFrame(&'static str),
    /// A dynamics call failed.
    #[error("dynamics: {0}")]
    Dynamics(#[from] exo_dynamics::DynError),
    /// No pose meets the conditions (the chair is out of the legs' reach).
    #[error("no seated pose at chair height {height} m: residual {residual:.2e} after {MAX_ITERATIONS} iterations")]
    NoPose {
        /// The chair height asked for, m.
        height: f64,
        /// The remaining residual.
        residual: f64,
    },
}

/// Where the soles of a re-solved seated pose go.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Soles {
    /// Where they are in `q0` (on `model`).
    AsInKnot,
    /// Flat on the ground (z = 0) below where they are in `q0`, their heading kept: another
    /// user's model at the motion's knot may hold its feet above or in the ground.
    OnGround,
}

/// The seated pose at `height` (m) closest to `q0` (the motion's first knot, seated at its own
/// height) with the soles as `soles` says and the torso pitch of `q0`.
pub fn seated_pose(model: &Model, q0: &[f64], height: f64, soles: Soles) -> Result<Vec<f64>, InitialError> {
    let id = |name: &'static str| model.frame_id(name).ok_or(InitialError::MissingFrame(name));
    let (r, l, seat) = (id("r_sole")?, id("l_sole")?, id("sitting_point")?);
    let mut data = Data::new(model);
    let mut feet = [frame_placement(model, &mut data, q0, r)?, frame_placement(model, &mut data, q0, l)?];
    if soles == Soles::OnGround {
        for f in &mut feet {
            let heading = f.rotation[(1, 0)].atan2(f.rotation[(0, 0)]);
            f.translation.z = 0.0;
            f.rotation = *nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), heading).matrix();
        }
    }
    let nv = q0.len();
    let mut q = DVector::from_column_slice(q0);
    let target = DVector::from_column_slice(q0);
    let mut residual = f64::INFINITY;
    let mut polish = false;
    for it in 0..MAX_ITERATIONS {
        let mut c = DVector::zeros(14);
        let mut j = DMatrix::zeros(14, nv);
        for (k, (frame, anchor)) in [(r, &feet[0]), (l, &feet[1])].into_iter().enumerate() {
            let x = frame_placement(model, &mut data, q.as_slice(), frame)?;
            let dp = x.translation - anchor.translation;
            let dr = vee(&(x.rotation * anchor.rotation.transpose()));
            for i in 0..3 {
                c[6 * k + i] = dp[i];
                c[6 * k + 3 + i] = dr[i];
            }
            frame_jacobian(model, &mut data, q.as_slice(), frame, &mut j.view_mut((6 * k, 0), (6, nv)))?;
        }
        let mut js = DMatrix::zeros(6, nv);
        frame_jacobian(model, &mut data, q.as_slice(), seat, &mut js.view_mut((0, 0), (6, nv)))?;
        c[12] = frame_placement(model, &mut data, q.as_slice(), seat)?.translation.z - height;
        j.row_mut(12).copy_from(&js.row(2));
        c[13] = q[PITCH] - q0[PITCH];
        j[(13, PITCH)] = 1.0;
        residual = c.amax();
        if residual < TOLERANCE {
            return Ok(q.as_slice().to_vec());
        }
        let pinv = j.clone().pseudo_inverse(1e-10).map_err(|_| InitialError::NoPose { height, residual })?;
        q -= &pinv * &c;
        if !polish {
            let toward = (DMatrix::identity(nv, nv) - &pinv * &j) * (&target - &q);
            polish = toward.amax() < 1e-10 || it >= MAX_ITERATIONS / 2;
            q += toward;
        }
    }
    Err(InitialError::NoPose { height, residual })
}

/// The rotation vector of a near-identity rotation, to first order (the skew part).
fn vee(r: &Matrix3<f64>) -> Vector3<f64> {
    0.5 * Vector3::new(r[(2, 1)] - r[(1, 2)], r[(0, 2)] - r[(2, 0)], r[(1, 0)] - r[(0, 1)])
}
