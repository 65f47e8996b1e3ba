//! Spatial algebra (Featherstone, "Rigid Body Dynamics Algorithms", ch. 2) on nalgebra
//! fixed-size types: motions, forces, rigid transforms and rigid-body inertias.
//!
//! Motions and forces are kept as two 3-vectors, expressed in some frame and taken about that
//! frame's origin; which frame is in the name of the variable holding them (`o*` world, `li*`
//! relative to the parent), as in Pinocchio.

use core::ops::{Add, AddAssign, Neg, Sub};
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// The skew-symmetric matrix `[v]x` such that `[v]x w = v x w`.
#[inline]
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// A spatial motion (twist or spatial acceleration): angular part and linear part of the
/// frame origin.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Motion {
    /// Angular velocity (or acceleration), rad/s.
    pub angular: Vector3<f64>,
    /// Linear velocity of the point at the frame origin, m/s.
    pub linear: Vector3<f64>,
}

/// A spatial force (wrench): moment about the frame origin and force.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Force {
    /// Moment about the frame origin, N m.
    pub moment: Vector3<f64>,
    /// Force, N.
    pub force: Vector3<f64>,
}

impl Motion {
    /// The zero motion.
    pub const ZERO: Motion = Motion { angular: Vector3::new(0.0, 0.0, 0.0), linear: Vector3::new(0.0, 0.0, 0.0) };

    /// A motion from its angular and linear parts.
    #[inline]
    pub fn new(angular: Vector3<f64>, linear: Vector3<f64>) -> Self {
        Self { angular, linear }
    }

    /// Motion cross product `self x m` (the derivative of `m` moving with velocity `self`).
    #[inline]
    pub fn cross(&self, m: &Motion) -> Motion {
        Motion {
            angular: self.angular.cross(&m.angular),
            linear: self.angular.cross(&m.linear) + self.linear.cross(&m.angular),
        }
    }

    /// Force cross product `self x* f`.
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            moment: self.angular.cross(&f.moment) + self.linear.cross(&f.force),
            force: self.angular.cross(&f.force),
        }
    }

    /// The power `self . f` of the force `f` on this motion.
    #[inline]
    pub fn dot(&self, f: &Force) -> f64 {
        self.angular.dot(&f.moment) + self.linear.dot(&f.force)
    }

    /// This motion scaled by `s`.
    #[inline]
    pub fn scale(&self, s: f64) -> Motion {
        Motion { angular: self.angular * s, linear: self.linear * s }
    }

    /// Stacked as `[linear; angular]`, the order of 6-vectors in this crate's matrices.
    #[inline]
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(self.linear.x, self.linear.y, self.linear.z, self.angular.x, self.angular.y, self.angular.z)
    }

    /// From a `[linear; angular]` 6-vector.
    #[inline]
    pub fn from_vector(v: &Vector6<f64>) -> Motion {
        Motion { linear: Vector3::new(v[0], v[1], v[2]), angular: Vector3::new(v[3], v[4], v[5]) }
    }
}

impl Force {
    /// The zero force.
    pub const ZERO: Force = Force { moment: Vector3::new(0.0, 0.0, 0.0), force: Vector3::new(0.0, 0.0, 0.0) };

    /// Stacked as `[force; moment]`.
    #[inline]
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(self.force.x, self.force.y, self.force.z, self.moment.x, self.moment.y, self.moment.z)
    }

    /// From a `[force; moment]` 6-vector.
    #[inline]
    pub fn from_vector(v: &Vector6<f64>) -> Force {
        Force { force: Vector3::new(v[0], v[1], v[2]), moment: Vector3::new(v[3], v[4], v[5]) }
    }
}

impl Add for Motion {
    type Output = Motion;
    #[inline]
    fn add(self, o: Motion) -> Motion {
        Motion { angular: self.angular + o.angular, linear: self.linear + o.linear }
    }
}
impl Sub for Motion {
    type Output = Motion;
    #[inline]
    fn sub(self, o: Motion) -> Motion {
        Motion { angular: self.angular - o.angular, linear: self.linear - o.linear }
    }
}
impl AddAssign for Motion {
    #[inline]
    fn add_assign(&mut self, o: Motion) {
        self.angular += o.angular;
        self.linear += o.linear;
    }
}
impl Neg for Motion {
    type Output = Motion;
    #[inline]
    fn neg(self) -> Motion {
        Motion { angular: -self.angular, linear: -self.linear }
    }
}
impl Add for Force {
    type Output = Force;
    #[inline]
    fn add(self, o: Force) -> Force {
        Force { moment: self.moment + o.moment, force: self.force + o.force }
    }
}
impl Sub for Force {
    type Output = Force;
    #[inline]
    fn sub(self, o: Force) -> Force {
        Force { moment: self.moment - o.moment, force: self.force - o.force }
    }
}
impl AddAssign for Force {
    #[inline]
    fn add_assign(&mut self, o: Force) {
        self.moment += o.moment;
        self.force += o.force;
    }
}

/// A rigid transform `aMb`: the pose of frame b in frame a. A point with coordinates `x_b` in
/// b has coordinates `rotation * x_b + translation` in a.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Se3 {
    /// Rotation matrix, columns are b's axes in a.
    pub rotation: Matrix3<f64>,
    /// Position of b's origin in a.
    pub translation: Vector3<f64>,
}

impl Default for Se3 {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Se3 {
    /// The identity transform.
    pub const IDENTITY: Se3 = Se3 {
        rotation: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        translation: Vector3::new(0.0, 0.0, 0.0),
    };

    /// A transform from its rotation and translation.
    #[inline]
    pub fn new(rotation: Matrix3<f64>, translation: Vector3<f64>) -> Self {
        Self { rotation, translation }
    }

    /// Composition `self * other` (`aMb * bMc = aMc`).
    #[inline]
    pub fn compose(&self, other: &Se3) -> Se3 {
        Se3 {
            rotation: self.rotation * other.rotation,
            translation: self.rotation * other.translation + self.translation,
        }
    }

    /// The inverse transform `bMa`.
    #[inline]
    pub fn inverse(&self) -> Se3 {
        let rt = self.rotation.transpose();
        Se3 { rotation: rt, translation: -(rt * self.translation) }
    }

    /// Maps a point from b's coordinates to a's.
    #[inline]
    pub fn act_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * p + self.translation
    }

    /// Expresses in a a motion given in b.
    #[inline]
    pub fn act_motion(&self, m: &Motion) -> Motion {
        let angular = self.rotation * m.angular;
        Motion { angular, linear: self.rotation * m.linear + self.translation.cross(&angular) }
    }

    /// Expresses in b a motion given in a.
    #[inline]
    pub fn act_inv_motion(&self, m: &Motion) -> Motion {
        let rt = self.rotation.transpose();
        Motion { angular: rt * m.angular, linear: rt * (m.linear - self.translation.cross(&m.angular)) }
    }

    /// Expresses in a a force given in b.
    #[inline]
    pub fn act_force(&self, f: &Force) -> Force {
        let force = self.rotation * f.force;
        Force { force, moment: self.rotation * f.moment + self.translation.cross(&force) }
    }

    /// Expresses in b a force given in a.
    #[inline]
    pub fn act_inv_force(&self, f: &Force) -> Force {
        let rt = self.rotation.transpose();
        Force { force: rt * f.force, moment: rt * (f.moment - self.translation.cross(&f.force)) }
    }

    /// Expresses in a a 6x6 articulated-body inertia given in b (ordering `[linear; angular]`
    /// for motions, `[force; moment]` for forces): `X* I X^-1`.
    pub fn act_inertia_matrix(&self, ia: &Matrix6<f64>) -> Matrix6<f64> {
        let r = &self.rotation;
        let rt = r.transpose();
        let a = r * ia.fixed_view::<3, 3>(0, 0) * rt;
        let b = r * ia.fixed_view::<3, 3>(0, 3) * rt;
        let c = r * ia.fixed_view::<3, 3>(3, 3) * rt;
        let p = skew(&self.translation);
        let pa = p * a;
        let b_new = b - a * p;
        let c_new = c - pa * p + p * b - b.transpose() * p;
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&a);
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&b_new);
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&b_new.transpose());
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&c_new);
        out
    }
}

/// The spatial inertia of a rigid body: mass, centre of mass and rotational inertia about the
/// centre of mass, all in the body frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertia {
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass in the body frame, m.
    pub com: Vector3<f64>,
    /// Rotational inertia about the centre of mass, body axes, kg m^2.
    pub inertia: Matrix3<f64>,
}

impl Default for Inertia {
    fn default() -> Self {
        Self::ZERO
    }
}

impl Inertia {
    /// A massless body.
    pub const ZERO: Inertia = Inertia {
        mass: 0.0,
        com: Vector3::new(0.0, 0.0, 0.0),
        inertia: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// An inertia from mass, centre of mass and rotational inertia about the centre of mass.
    pub fn new(mass: f64, com: Vector3<f64>, inertia: Matrix3<f64>) -> Self {
        Self { mass, com, inertia }
    }

    /// The momentum `I v` of a body moving with `v` (both in the body frame).
    #[inline]
    pub fn mul_motion(&self, v: &Motion) -> Force {
        // h = m (v + w x c); n = I_c w + c x h.
        let h = (v.linear + v.angular.cross(&self.com)) * self.mass;
        Force { force: h, moment: self.inertia * v.angular + self.com.cross(&h) }
    }

    /// This inertia expressed in frame a, given `aMb` with the body frame as b.
    pub fn transformed(&self, amb: &Se3) -> Inertia {
        Inertia {
            mass: self.mass,
            com: amb.act_point(&self.com),
            inertia: amb.rotation * self.inertia * amb.rotation.transpose(),
        }
    }

    /// The sum of two inertias given in the same frame (parallel-axis theorem).
    pub fn combined(&self, o: &Inertia) -> Inertia {
        let mass = self.mass + o.mass;
        if mass <= 0.0 {
            return Inertia::ZERO;
        }
        let com = (self.com * self.mass + o.com * o.mass) / mass;
        let shift = |m: f64, c: &Vector3<f64>| {
            let d = c - com;
            (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * m
        };
        Inertia { mass, com, inertia: self.inertia + o.inertia + shift(self.mass, &self.com) + shift(o.mass, &o.com) }
    }

    /// The 6x6 matrix of this inertia (`[force; moment] = I [linear; angular]`).
    pub fn matrix(&self) -> Matrix6<f64> {
        let m = self.mass;
        let c = skew(&self.com);
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&(Matrix3::identity() * m));
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-c * m));
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(c * m));
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&(self.inertia - c * c * m));
        out
    }
}

/// A rigid-body inertia about the origin of the world frame, stored so that sums are plain
/// component sums: mass, first moment `m c` and rotational inertia about the origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OriginInertia {
    /// Mass, kg.
    pub mass: f64,
    /// First moment of mass `m c`, kg m.
    pub first_moment: Vector3<f64>,
    /// Rotational inertia about the frame origin, kg m^2.
    pub inertia: Matrix3<f64>,
}

impl Default for OriginInertia {
    fn default() -> Self {
        Self { mass: 0.0, first_moment: Vector3::zeros(), inertia: Matrix3::zeros() }
    }
}

impl OriginInertia {
    /// The inertia `i` of a body with pose `omb`, taken about the origin of frame o.
    #[inline]
    pub fn from_body(i: &Inertia, omb: &Se3) -> Self {
        let c = omb.act_point(&i.com);
        let r = &omb.rotation;
        // R I R^T, computing the symmetric product's upper triangle only: entry (p, q) is
        // row p of R I dotted with row q of R.
        let a = r * i.inertia;
        let (a0, a1, a2) =
            (Vector3::new(a.m11, a.m12, a.m13), Vector3::new(a.m21, a.m22, a.m23), Vector3::new(a.m31, a.m32, a.m33));
        let (r0, r1, r2) =
            (Vector3::new(r.m11, r.m12, r.m13), Vector3::new(r.m21, r.m22, r.m23), Vector3::new(r.m31, r.m32, r.m33));
        let (xx, xy, xz, yy, yz, zz) = (a0.dot(&r0), a0.dot(&r1), a0.dot(&r2), a1.dot(&r1), a1.dot(&r2), a2.dot(&r2));
        let ic = Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
        let mc = c * i.mass;
        // I_O = I_c + m (|c|^2 1 - c c^T)
        let mut io = ic - mc * c.transpose();
        let s = mc.dot(&c);
        io.m11 += s;
        io.m22 += s;
        io.m33 += s;

        Self { mass: i.mass, first_moment: mc, inertia: io }
    }

    /// The momentum `I v` for a motion `v` taken about the same origin.
    #[inline]
    pub fn mul_motion(&self, v: &Motion) -> Force {
        // h = m v + w x (m c); n = I_O w + (m c) x v.
        Force {
            force: v.linear * self.mass + v.angular.cross(&self.first_moment),
            moment: self.inertia * v.angular + self.first_moment.cross(&v.linear),
        }
    }
}

impl AddAssign for OriginInertia {
    #[inline]
    fn add_assign(&mut self, o: OriginInertia) {
        self.mass += o.mass;
        self.first_moment += o.first_moment;
        self.inertia += o.inertia;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn transform() -> Se3 {
        let rot = nalgebra::Rotation3::from_euler_angles(0.3, -0.7, 1.1).into_inner();
        Se3::new(rot, Vector3::new(0.2, -0.4, 0.9))
    }

    #[test]
    fn motion_transform_round_trip() {
        let x = transform();
        let m = Motion::new(Vector3::new(1.0, 2.0, -3.0), Vector3::new(0.5, -0.1, 0.3));
        let back = x.act_inv_motion(&x.act_motion(&m));
        assert!((back.angular - m.angular).norm() < 1e-12 && (back.linear - m.linear).norm() < 1e-12);
    }

    #[test]
    fn power_is_frame_invariant() {
        let x = transform();
        let m = Motion::new(Vector3::new(1.0, 2.0, -3.0), Vector3::new(0.5, -0.1, 0.3));
        let f = Force { moment: Vector3::new(-0.2, 0.4, 1.0), force: Vector3::new(3.0, 1.0, -2.0) };
        assert!((x.act_motion(&m).dot(&x.act_force(&f)) - m.dot(&f)).abs() < 1e-12);
    }

    #[test]
    fn inertia_forms_agree() {
        let i = Inertia::new(
            2.5,
            Vector3::new(0.1, -0.2, 0.3),
            Matrix3::new(0.3, 0.01, 0.02, 0.01, 0.4, -0.03, 0.02, -0.03, 0.5),
        );
        let x = transform();
        let m = Motion::new(Vector3::new(0.3, -1.0, 0.2), Vector3::new(1.0, 0.5, -0.7));
        // Momentum in the world frame three ways: transform, origin form, 6x6 matrix form.
        let h_body = i.mul_motion(&x.act_inv_motion(&m));
        let h1 = x.act_force(&h_body);
        let h2 = OriginInertia::from_body(&i, &x).mul_motion(&m);
        let h3 = Force::from_vector(&(x.act_inertia_matrix(&i.matrix()) * m.to_vector()));
        for h in [h2, h3] {
            assert!((h.force - h1.force).norm() < 1e-12 && (h.moment - h1.moment).norm() < 1e-12);
        }
        let h4 = i.transformed(&x).mul_motion(&m);
        assert!((h4.force - h1.force).norm() < 1e-12 && (h4.moment - h1.moment).norm() < 1e-12);
    }
}
