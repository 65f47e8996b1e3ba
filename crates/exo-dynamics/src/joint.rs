//! 1-DoF joints: a revolute or prismatic motion about a unit axis of the joint frame.
//! Every joint of an exo-dynamics tree is one of these; a floating base is a chain of six
//! (Px, Py, Pz, Rz, Ry, Rx), so `nq == nv` and `q` is the paper's eq. 3 ordering.

use crate::spatial::{Motion, Se3};
use nalgebra::{Matrix3, Vector3};

/// Revolute (angle, rad) or prismatic (displacement, m).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis.
    Revolute,
    /// Translation along the axis.
    Prismatic,
}

/// The joint axis; the coordinate axes get cheaper transforms.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Axis {
    X,
    Y,
    Z,
    Other,
}

impl Axis {
    /// Which coordinate axis `axis` is, exactly, if any.
    fn of(axis: &Vector3<f64>) -> Axis {
        if *axis == Vector3::x() {
            Axis::X
        } else if *axis == Vector3::y() {
            Axis::Y
        } else if *axis == Vector3::z() {
            Axis::Z
        } else {
            Axis::Other
        }
    }
}

/// A 1-DoF joint: its kind and unit axis in the joint frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Joint {
    kind: JointKind,
    axis: Vector3<f64>,
    which: Axis,
}

impl Joint {
    /// The placeholder stored at index 0 (the universe), never moved.
    pub(crate) const UNIVERSE: Joint =
        Joint { kind: JointKind::Revolute, axis: Vector3::new(0.0, 0.0, 1.0), which: Axis::Z };

    /// A joint about `axis` (normalised here). `None` for a zero or non-finite axis.
    pub fn new(kind: JointKind, axis: Vector3<f64>) -> Option<Self> {
        let n = axis.norm();
        if !n.is_finite() || n < 1e-12 {
            return None;
        }
        Some(Self { kind, axis: axis / n, which: Axis::of(&(axis / n)) })
    }

    /// A joint about `axis` as given, already of unit length to round-off (`None` otherwise):
    /// a decoded model keeps its axes' bits ([`crate::model_image`]).
    pub(crate) fn unit(kind: JointKind, axis: Vector3<f64>) -> Option<Self> {
        let n = axis.norm();
        if (n - 1.0).abs().is_nan() || (n - 1.0).abs() >= 1e-12 {
            return None;
        }
        Some(Self { kind, axis, which: Axis::of(&axis) })
    }

    /// Revolute or prismatic.
    pub fn kind(&self) -> JointKind {
        self.kind
    }

    /// The unit axis in the joint frame.
    pub fn axis(&self) -> &Vector3<f64> {
        &self.axis
    }

    /// The motion subspace `S`: the body twist per unit joint velocity, in the body frame.
    #[inline]
    pub fn subspace(&self) -> Motion {
        match self.kind {
            JointKind::Revolute => Motion::new(self.axis, Vector3::zeros()),
            JointKind::Prismatic => Motion::new(Vector3::zeros(), self.axis),
        }
    }

    /// The motion subspace in world axes about the world origin, for a body at pose `omi`:
    /// `omi.act_motion(subspace())`, with the axis picked as a column of the rotation where it
    /// is a coordinate axis.
    #[inline]
    pub(crate) fn world_subspace(&self, omi: &Se3) -> Motion {
        let r = &omi.rotation;
        let axis = match self.which {
            Axis::X => r.column(0).into_owned(),
            Axis::Y => r.column(1).into_owned(),
            Axis::Z => r.column(2).into_owned(),
            Axis::Other => r * self.axis,
        };
        match self.kind {
            JointKind::Revolute => Motion::new(axis, omi.translation.cross(&axis)),
            JointKind::Prismatic => Motion::new(Vector3::zeros(), axis),
        }
    }

    /// The joint's own displacement for coordinate `q`: the body frame in the joint frame.
    #[inline]
    pub fn transform(&self, q: f64) -> Se3 {
        let d = self.displacement(q);
        match self.kind {
            JointKind::Prismatic => Se3::new(Matrix3::identity(), self.axis * q),
            JointKind::Revolute => Se3::new(self.rotation(&d), Vector3::zeros()),
        }
    }

    /// The joint's displacement for coordinate `q`, computed once (one `sin_cos`) for the
    /// transforms below.
    #[inline]
    pub(crate) fn displacement(&self, q: f64) -> Displacement {
        match self.kind {
            JointKind::Revolute => {
                let (s, c) = sin_cos(q);
                Displacement { q, s, c }
            }
            JointKind::Prismatic => Displacement { q, s: 0.0, c: 1.0 },
        }
    }

    /// The rotation of the joint for displacement `d` (identity for a prismatic joint).
    #[inline]
    fn rotation(&self, d: &Displacement) -> Matrix3<f64> {
        let (s, c) = (d.s, d.c);
        match self.which {
            Axis::X => Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c),
            Axis::Y => Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c),
            Axis::Z => Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
            Axis::Other => {
                // Rodrigues: R = c 1 + s [a]x + (1 - c) a a^T.
                let a = &self.axis;
                let t = 1.0 - c;
                Matrix3::new(
                    c + t * a.x * a.x,
                    t * a.x * a.y - s * a.z,
                    t * a.x * a.z + s * a.y,
                    t * a.x * a.y + s * a.z,
                    c + t * a.y * a.y,
                    t * a.y * a.z - s * a.x,
                    t * a.x * a.z - s * a.y,
                    t * a.y * a.z + s * a.x,
                    c + t * a.z * a.z,
                )
            }
        }
    }

    /// The transform `placement * transform(q)`: the body frame in the parent body frame.
    /// `rot_identity` says that the placement has no rotation (the common URDF case), which
    /// saves the matrix product.
    #[inline]
    pub(crate) fn placed(&self, placement: &Se3, rot_identity: bool, d: &Displacement) -> Se3 {
        match (self.kind, rot_identity) {
            (JointKind::Prismatic, true) => Se3::new(placement.rotation, placement.translation + self.axis * d.q),
            (JointKind::Prismatic, false) => {
                Se3::new(placement.rotation, placement.translation + placement.rotation * (self.axis * d.q))
            }
            (JointKind::Revolute, true) => Se3::new(self.rotation(d), placement.translation),
            (JointKind::Revolute, false) => Se3::new(placement.rotation * self.rotation(d), placement.translation),
        }
    }
}

/// A joint coordinate with its sine and cosine (revolute) precomputed.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Displacement {
    q: f64,
    s: f64,
    c: f64,
}

/// `(sin q, cos q)`: the platform's `sin_cos` with std, libm's without.
#[inline]
fn sin_cos(q: f64) -> (f64, f64) {
    #[cfg(feature = "std")]
    {
        q.sin_cos()
    }
    #[cfg(not(feature = "std"))]
    {
        (libm::sin(q), libm::cos(q))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coordinate_axes_match_rodrigues() {
        for axis in [Vector3::x(), Vector3::y(), Vector3::z()] {
            let fast = Joint::new(JointKind::Revolute, axis).unwrap();
            let mut generic = fast;
            generic.which = Axis::Other;
            let a = fast.transform(0.7).rotation;
            let b = generic.transform(0.7).rotation;
            assert!((a - b).norm() < 1e-15);
            let r = nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), 0.7);
            assert!((a - r.matrix()).norm() < 1e-15);
        }
    }

    #[test]
    fn placed_is_the_matrix_product() {
        let x =
            Se3::new(nalgebra::Rotation3::from_euler_angles(0.4, -1.1, 2.0).into_inner(), Vector3::new(0.3, -0.2, 0.5));
        let axes = [Vector3::x(), Vector3::y(), Vector3::z(), Vector3::new(0.3, -0.5, 0.8)];
        for kind in [JointKind::Revolute, JointKind::Prismatic] {
            for axis in axes {
                let j = Joint::new(kind, axis).unwrap();
                let d = j.displacement(0.83);
                let slow = x.compose(&j.transform(0.83));
                let fast = j.placed(&x, false, &d);
                assert!((fast.rotation - slow.rotation).norm() < 1e-15);
                assert!((fast.translation - slow.translation).norm() < 1e-15);
                let origin = Se3::new(Matrix3::identity(), x.translation);
                let slow = origin.compose(&j.transform(0.83));
                let fast = j.placed(&origin, true, &d);
                assert!((fast.rotation - slow.rotation).norm() < 1e-15);
                assert!((fast.translation - slow.translation).norm() < 1e-15);
            }
        }
    }

    #[test]
    fn world_subspace_is_the_transformed_subspace() {
        let x =
            Se3::new(nalgebra::Rotation3::from_euler_angles(0.4, -1.1, 2.0).into_inner(), Vector3::new(0.3, -0.2, 0.5));
        for kind in [JointKind::Revolute, JointKind::Prismatic] {
            for axis in [Vector3::x(), Vector3::y(), Vector3::z(), Vector3::new(0.3, -0.5, 0.8)] {
                let j = Joint::new(kind, axis).unwrap();
                let (fast, slow) = (j.world_subspace(&x), x.act_motion(&j.subspace()));
                assert!((fast.angular - slow.angular).norm() < 1e-15 && (fast.linear - slow.linear).norm() < 1e-15);
            }
        }
    }

    #[test]
    fn zero_axis_is_rejected() {
        assert!(Joint::new(JointKind::Revolute, Vector3::zeros()).is_none());
        assert!(Joint::new(JointKind::Prismatic, Vector3::new(f64::NAN, 0.0, 1.0)).is_none());
    }
}
