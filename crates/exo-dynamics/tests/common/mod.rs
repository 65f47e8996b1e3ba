//! Shared helpers of the exo-dynamics integration tests: a seeded random-tree generator that
//! builds a [`Model`] through [`ModelBuilder`], random states, an independent reference
//! forward kinematics (nalgebra rotations, no exo-dynamics joint code), finite differences
//! and comparison helpers.
#![allow(dead_code)]

use exo_dynamics::{FrameId, Inertia, Joint, JointKind, JointLimits, Model, ModelBuilder, Se3};
use nalgebra::{DVector, Matrix3, Quaternion, Rotation3, Unit, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::ops::RangeInclusive;

/// A seeded generator.
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// What kind of random tree to build.
#[derive(Debug, Clone)]
pub struct TreeSpec {
    /// Put the six virtual floating-base joints first.
    pub floating: bool,
    /// Number of joints of the tree proper (the floating base's six not counted).
    pub joints: RangeInclusive<usize>,
    /// Gravity; `None` keeps the builder's default (-9.81 z).
    pub gravity: Option<Vector3<f64>>,
    /// Probability that a body with children is left massless.
    pub massless: f64,
}

impl TreeSpec {
    /// The default spec: 3..=20 joints, default gravity, about one inner body in five massless.
    pub fn new(floating: bool) -> Self {
        Self { floating, joints: 3..=20, gravity: None, massless: 0.2 }
    }
}

/// A random tree and the frames the generator put on it.
#[derive(Debug, Clone)]
pub struct Tree {
    /// The model.
    pub model: Model,
    /// A frame at the origin of every body, indexed by joint (0: the universe).
    pub body_frames: Vec<FrameId>,
    /// Frames at random poses on random bodies.
    pub frames: Vec<FrameId>,
    /// The root body of the tree proper (the floating base's last joint, or 0 when fixed).
    pub root: usize,
    /// The inertias given to `ModelBuilder::add_inertia`, per body (index = joint): the
    /// reference for checks that must not rely on the builder's own combination of them.
    pub parts: Vec<Vec<Inertia>>,
}

impl Tree {
    /// Every frame: body frames first, then the random ones.
    pub fn all_frames(&self) -> impl Iterator<Item = FrameId> + '_ {
        self.body_frames.iter().chain(self.frames.iter()).copied()
    }
}

/// A uniform random unit vector (rejection sampling in the unit ball).
pub fn unit_vector(rng: &mut ChaCha8Rng) -> Vector3<f64> {
    loop {
        let v = Vector3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
        let n = v.norm();
        if n > 0.1 && n <= 1.0 {
            return v / n;
        }
    }
}

/// A uniform random rotation (normalised random quaternion from the 4-ball).
pub fn rotation(rng: &mut ChaCha8Rng) -> Matrix3<f64> {
    loop {
        let q = Quaternion::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        let n = q.norm();
        if n > 0.1 && n <= 1.0 {
            return UnitQuaternion::from_quaternion(q).to_rotation_matrix().into_inner();
        }
    }
}

/// A random rigid transform: translation in [-0.5, 0.5]^3 and a random rotation, or (one
/// time in four) exactly the identity rotation, the URDF-typical case that has a fast path.
pub fn placement(rng: &mut ChaCha8Rng) -> Se3 {
    let t = Vector3::new(rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5));
    let r = if rng.random_bool(0.25) { Matrix3::identity() } else { rotation(rng) };
    Se3::new(r, t)
}

/// A random physical inertia: mass in [0.5, 5] kg, CoM in [-0.3, 0.3]^3 m, rotational inertia
/// R diag(Ix, Iy, Iz) R^T with Ix = m (sy + sz), Iy = m (sx + sz), Iz = m (sx + sy) for random
/// second moments s > 0, so it is SPD and satisfies the triangle inequality strictly.
pub fn inertia(rng: &mut ChaCha8Rng) -> Inertia {
    let m = rng.random_range(0.5..5.0);
    let s = Vector3::new(rng.random_range(0.002..0.1), rng.random_range(0.002..0.1), rng.random_range(0.002..0.1));
    let principal = Matrix3::from_diagonal(&Vector3::new(s.y + s.z, s.x + s.z, s.x + s.y)) * m;
    let r = rotation(rng);
    let i = r * principal * r.transpose();
    let com = Vector3::new(rng.random_range(-0.3..0.3), rng.random_range(-0.3..0.3), rng.random_range(-0.3..0.3));
    Inertia::new(m, com, (i + i.transpose()) * 0.5)
}

/// A random joint: revolute or prismatic, about a coordinate axis (x, y or z: the fast path
/// of `Joint::transform`), a negated coordinate axis, or an arbitrary unit axis (Rodrigues).
pub fn joint(rng: &mut ChaCha8Rng) -> Joint {
    let kind = if rng.random_bool(0.7) { JointKind::Revolute } else { JointKind::Prismatic };
    let axis = match rng.random_range(0..4) {
        0 => [Vector3::x(), Vector3::y(), Vector3::z()][rng.random_range(0..3)],
        1 => -[Vector3::x(), Vector3::y(), Vector3::z()][rng.random_range(0..3)],
        // Not unit length: `Joint::new` must normalise it.
        2 => unit_vector(rng) * rng.random_range(0.5..2.0),
        _ => unit_vector(rng),
    };
    Joint::new(kind, axis).expect("nonzero axis")
}

/// A random tree as described by `spec`: each joint hangs from a random earlier joint (so the
/// tree branches), with a random placement, kind and axis; leaves always carry mass (so ABA is
/// defined), inner bodies are massless with probability `spec.massless`. A frame is put at the
/// origin of every body ("body_i") and a few at random poses on random bodies ("frame_k",
/// the universe included).
pub fn random_tree(rng: &mut ChaCha8Rng, spec: &TreeSpec) -> Tree {
    let mut b = ModelBuilder::new();
    if let Some(g) = spec.gravity {
        b.gravity(g);
    }
    let root = if spec.floating { b.floating_base().expect("empty builder") } else { 0 };
    let n = rng.random_range(spec.joints.clone());
    let first = b.njoints();
    let mut parents = Vec::with_capacity(n);
    for k in 0..n {
        // Parents among the root and the tree's earlier joints.
        let choice = rng.random_range(0..=k);
        let parent = if choice == 0 { root } else { first + choice - 1 };
        let limits = JointLimits::default();
        let id = b.add_joint(parent, &format!("j{k}"), joint(rng), placement(rng), limits).expect("valid parent");
        assert_eq!(id, first + k);
        parents.push(parent);
    }
    let njoints = b.njoints();
    let mut has_children = vec![false; njoints];
    for &p in &parents {
        has_children[p] = true;
    }
    let mut parts: Vec<Vec<Inertia>> = vec![Vec::new(); njoints];
    let mut add = |b: &mut ModelBuilder, i: usize, inertia: Inertia| {
        b.add_inertia(i, &inertia).expect("physical inertia");
        parts[i].push(inertia);
    };
    for (i, &inner) in has_children.iter().enumerate().skip(first) {
        if inner && rng.random_bool(spec.massless) {
            continue;
        }
        add(&mut b, i, inertia(rng));
        // Sometimes a second inertia on the same body (exercises `Inertia::combined`).
        if rng.random_bool(0.2) {
            add(&mut b, i, inertia(rng));
        }
    }
    // A floating root always carries mass; a fixed tree sometimes has mass welded to the
    // universe (which the dynamics must ignore).
    if spec.floating {
        add(&mut b, root, inertia(rng));
    } else if rng.random_bool(0.3) {
        add(&mut b, 0, inertia(rng));
    }
    let body_frames =
        (0..njoints).map(|i| b.add_frame(&format!("body_{i}"), i, Se3::IDENTITY).expect("joint")).collect();
    let nframes = rng.random_range(2..=6);
    let frames = (0..nframes)
        .map(|k| {
            let on = rng.random_range(0..njoints);
            b.add_frame(&format!("frame_{k}"), on, placement(rng)).expect("joint")
        })
        .collect();
    Tree { model: b.build(), body_frames, frames, root, parts }
}

/// Random joint positions: revolute in [-pi, pi], prismatic in [-0.5, 0.5]; for a floating base
/// x, y, z in [-1, 1], yaw and roll in [-pi, pi], pitch in [-1.2, 1.2] (away from the ZYX
/// singularity at +-pi/2, where D is singular).
pub fn random_q(rng: &mut ChaCha8Rng, model: &Model) -> Vec<f64> {
    (0..model.nq())
        .map(|k| {
            if model.has_floating_base() && k < 6 {
                return match k {
                    0..=2 => rng.random_range(-1.0..1.0),
                    4 => rng.random_range(-1.2..1.2),
                    _ => rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
                };
            }
            match model.joint(k + 1).expect("joint").kind() {
                JointKind::Revolute => rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
                JointKind::Prismatic => rng.random_range(-0.5..0.5),
            }
        })
        .collect()
}

/// Random joint velocities in [-2, 2].
pub fn random_v(rng: &mut ChaCha8Rng, model: &Model) -> Vec<f64> {
    (0..model.nv()).map(|_| rng.random_range(-2.0..2.0)).collect()
}

/// Random joint accelerations (or torques) in [-3, 3].
pub fn random_a(rng: &mut ChaCha8Rng, model: &Model) -> Vec<f64> {
    (0..model.nv()).map(|_| rng.random_range(-3.0..3.0)).collect()
}

/// `q + t d`.
pub fn shifted(q: &[f64], d: &[f64], t: f64) -> Vec<f64> {
    q.iter().zip(d).map(|(a, b)| a + t * b).collect()
}

/// The unit vector e_k of dimension n.
pub fn unit(n: usize, k: usize) -> Vec<f64> {
    let mut e = vec![0.0; n];
    e[k] = 1.0;
    e
}

/// Fourth-order central difference `f'(0) ~ (f(-2h) - 8 f(-h) + 8 f(h) - f(2h)) / 12h`.
/// Truncation error is h^4 |f^(5)| / 30, round-off about eps |f| / h.
pub fn fd4<F: FnMut(f64) -> DVector<f64>>(h: f64, mut f: F) -> DVector<f64> {
    let (m2, m1, p1, p2) = (f(-2.0 * h), f(-h), f(h), f(2.0 * h));
    (m2 - m1 * 8.0 + p1 * 8.0 - p2) / (12.0 * h)
}

/// Scalar form of [`fd4`].
pub fn fd4_scalar<F: FnMut(f64) -> f64>(h: f64, mut f: F) -> f64 {
    fd4(h, |t| DVector::from_element(1, f(t)))[0]
}

/// The vector of a skew-symmetric matrix's skew part: `vee((W - W^T) / 2)`.
pub fn vee(w: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(w[(2, 1)] - w[(1, 2)], w[(0, 2)] - w[(2, 0)], w[(1, 0)] - w[(0, 1)]) * 0.5
}

/// Reference body poses in the world (index = joint, 0: the universe) computed from the
/// model's public accessors with nalgebra's own axis-angle rotations: an implementation
/// independent of exo-dynamics' joint and kinematics code.
pub fn reference_body_poses(model: &Model, q: &[f64]) -> Vec<Se3> {
    let mut poses = vec![Se3::IDENTITY; model.njoints()];
    for i in 1..model.njoints() {
        let j = model.joint(i).expect("joint");
        let axis = *j.axis();
        let motion = match j.kind() {
            JointKind::Revolute => Se3::new(
                Rotation3::from_axis_angle(&Unit::new_normalize(axis), q[i - 1]).into_inner(),
                Vector3::zeros(),
            ),
            JointKind::Prismatic => Se3::new(Matrix3::identity(), axis * q[i - 1]),
        };
        let local = model.placement(i).expect("placement").compose(&motion);
        let p = model.parent(i).expect("parent");
        poses[i] = poses[p].compose(&local);
    }
    poses
}

/// Max-norm of a slice.
pub fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// The max-norm difference of `got` and `want`, relative to `max(1, |want|_inf)`: the
/// comparison every identity test uses (absolute near zero, relative for large values).
pub fn rel_err(got: &[f64], want: &[f64]) -> f64 {
    assert_eq!(got.len(), want.len(), "length mismatch");
    let diff = got.iter().zip(want).fold(0.0, |m: f64, (a, b)| m.max((a - b).abs()));
    diff / max_abs(want).max(1.0)
}

thread_local! {
    /// The largest error / tolerance ratio seen by this thread's checks.
    static WORST: std::cell::Cell<f64> = const { std::cell::Cell::new(0.0) };
}

/// Records an error / tolerance ratio for [`report`].
pub fn record(ratio: f64) {
    WORST.with(|w| w.set(w.get().max(ratio)));
}

/// With `EXO_TEST_REPORT` set, prints (and resets) the largest error / tolerance ratio of the
/// checks this thread ran: how much margin the tolerances leave.
pub fn report() {
    let worst = WORST.with(|w| w.replace(0.0));
    if std::env::var_os("EXO_TEST_REPORT").is_some() {
        let name = std::thread::current().name().unwrap_or("?").to_string();
        eprintln!("{name}: worst error / tolerance = {worst:.3e}");
    }
}

/// Asserts `rel_err(got, want) <= tol`.
#[track_caller]
pub fn assert_close(got: &[f64], want: &[f64], tol: f64, what: &str) {
    let e = rel_err(got, want);
    record(e / tol);
    assert!(e <= tol, "{what}: relative error {e:e} > {tol:e}\n got  {got:?}\n want {want:?}");
}
