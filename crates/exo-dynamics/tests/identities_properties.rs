//! Property tests (proptest) of the dynamics identities on generated trees and states (issue 8).
//!
//! `identities.rs` checks the same algebra on trees drawn by one seeded generator; here
//! proptest generates the tree itself, so that a failure shrinks to a small tree and state:
//! - the tree: fixed or floating base, 1 to 20 joints, each hanging from a random earlier joint,
//!   from the previous one (a chain) or from the root (a star); revolute or prismatic, about a
//!   coordinate axis, a negated one or any axis (not normalised); a placement with a random
//!   translation and a random rotation or (one time in four) none; a random physical inertia on
//!   each body, a second one on the same body one time in five, none one time in five on an
//!   inner body whose children carry mass and are not redundant with it (so that D stays
//!   positive definite, see `build`); mass on the floating root, or welded to the universe (a
//!   fixed base) three times in ten; gravity -9.81 z or (three times in ten) any vector up to
//!   about 10 m/s^2;
//! - the states (4 a tree): q (revolute within +-pi, prismatic within +-0.5 m; a floating base's
//!   x, y, z within +-1 m, yaw and roll within +-pi, pitch within +-1.2 rad, away from the Euler
//!   singularity), v within +-2, a within +-3.
//!
//! For each state it checks:
//! - RNEA is `D a + h` (`rnea(q, v, a) == crba(q) a + nonlinear_effects(q, v)`), and ABA inverts
//!   it: `aba(q, v, rnea(q, v, a)) == a` to `EXACT cond(D)` (the forward error of a solve), and
//!   in the backward form, free of the conditioning, `D aba(tau) + h == tau` to `EXACT`;
//! - the CRBA matrix is symmetric and positive definite (Cholesky succeeds) and its columns are
//!   `rnea(q, 0, e_i) - rnea(q, 0, 0)`;
//! - the kinetic energy is `0.5 v^T D v`;
//! - at rest without gravity RNEA gives exactly zero (the same tree built with zero gravity), and
//!   with gravity at rest it gives `G(q)`;
//! - directional finite differences along v: the centre of mass moves with `Jcom v`, a frame on
//!   a random body with `J v` (position and rotation), the potential energy with `v^T G`.
//!
//! The tolerances are those of `identities.rs` (see there): 1e-12 relative for exact
//! identities, 1e-8 for fourth-order finite differences, errors relative to
//! `max(1, |reference|_inf)`.
//!
//! The seeds are fixed, so every run is reproducible. The default run is `DEFAULT_TREES` trees
//! (`EXO_PROPTEST_CASES` overrides it); the `--ignored` test runs more than 10^6 states and
//! prints the worst error per identity (figures in docs/reliability.md):
//! `cargo test --release -p exo-dynamics --test identities_properties -- --ignored --nocapture`.

mod common;

use common::{fd4, fd4_scalar, max_abs, rel_err};
use exo_dynamics::{
    aba, center_of_mass, com_jacobian, crba, frame_jacobian, frame_placement, gravity_torques, kinetic_energy,
    nonlinear_effects, potential_energy, rnea, Data, FrameId, Inertia, Joint, JointKind, JointLimits, Model,
    ModelBuilder, Se3,
};
use nalgebra::{DMatrix, DVector, Matrix3, Rotation3, Vector3};
use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestError, TestRng, TestRunner};
use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::time::Instant;

/// Tolerance of exact identities (round-off only), as in `identities.rs`.
const EXACT: f64 = 1e-12;
/// Tolerance of finite-difference checks, as in `identities.rs`.
const FD: f64 = 1e-8;
/// Step of the finite differences (q of order 1), as in `identities.rs`.
const H: f64 = 1e-3;
/// The most joints of a tree proper (the floating base's six not counted).
const MAX_JOINTS: usize = 20;
/// States per generated tree.
const STATES: usize = 4;
/// Default trees per run (16,000 states, about 2 s in the test profile).
const DEFAULT_TREES: u32 = 4000;

// ---------------------------------------------------------------------------------------------
// What proptest generates: a description of the tree and of its states, shrinkable.

/// A rigid-body inertia, physical by construction: principal moments m (sy + sz), m (sx + sz),
/// m (sx + sy) from second moments s > 0 (so SPD, triangle inequality strict), rotated.
#[derive(Debug, Clone)]
struct InertiaDesc {
    mass: f64,
    second_moments: [f64; 3],
    /// Roll, pitch, yaw of the principal axes.
    axes: [f64; 3],
    com: [f64; 3],
}

#[derive(Debug, Clone)]
enum AxisDesc {
    /// +-x, +-y or +-z (the fast paths of `Joint`).
    Coordinate { which: usize, negated: bool },
    /// Any direction, of length 0.5 to 2 (`Joint::new` normalises it).
    Free { direction: [f64; 3], length: f64 },
}

#[derive(Debug, Clone)]
struct JointDesc {
    /// Among the root and the earlier joints (see [`Shape`]).
    parent: Index,
    revolute: bool,
    axis: AxisDesc,
    translation: [f64; 3],
    /// Roll, pitch, yaw of the placement; `None`: exactly the identity rotation.
    rotation: Option<[f64; 3]>,
    /// Two inertias, of which the body gets the first `count` (0: massless, which only an inner
    /// body keeps; a leaf gets at least one).
    inertias: Vec<InertiaDesc>,
    count: usize,
}

#[derive(Debug, Clone, Copy)]
enum Shape {
    /// Each joint hangs from a random earlier joint or the root.
    Random,
    /// Each joint hangs from the previous one.
    Chain,
    /// Every joint hangs from the root.
    Star,
}

#[derive(Debug, Clone)]
struct TreeDesc {
    floating: bool,
    shape: Shape,
    /// `None`: the builder's -9.81 z.
    gravity: Option<[f64; 3]>,
    /// On the floating root; for a fixed base, mass welded to the universe (which the dynamics
    /// ignore) when `welded`.
    root: InertiaDesc,
    welded: bool,
    joints: Vec<JointDesc>,
    /// The body and the pose of an extra frame.
    frame_body: Index,
    frame_translation: [f64; 3],
    frame_rotation: [f64; 3],
}

/// One state, every entry in [-1, 1]; [`realise_q`] scales q to its joint's range.
#[derive(Debug, Clone)]
struct StateDesc {
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
}

#[derive(Debug, Clone)]
struct Case {
    tree: TreeDesc,
    states: Vec<StateDesc>,
}

fn vec3(r: std::ops::Range<f64>) -> impl Strategy<Value = [f64; 3]> {
    [r.clone(), r.clone(), r]
}

fn inertia_desc() -> impl Strategy<Value = InertiaDesc> {
    (0.5..5.0, [0.002..0.1, 0.002..0.1, 0.002..0.1], vec3(-PI..PI), vec3(-0.3..0.3))
        .prop_map(|(mass, second_moments, axes, com)| InertiaDesc { mass, second_moments, axes, com })
}

fn axis_desc() -> impl Strategy<Value = AxisDesc> {
    prop_oneof![
        (0..3usize, any::<bool>()).prop_map(|(which, negated)| AxisDesc::Coordinate { which, negated }),
        // Directions are kept away from zero so that the axis is well defined.
        (vec3(-1.0..1.0), 0.5..2.0)
            .prop_filter("a direction of length > 0.1", |(d, _)| d.iter().map(|x| x * x).sum::<f64>() > 0.01)
            .prop_map(|(direction, length)| AxisDesc::Free { direction, length }),
    ]
}

fn joint_desc() -> impl Strategy<Value = JointDesc> {
    (
        any::<Index>(),
        prop::bool::weighted(0.7),
        axis_desc(),
        vec3(-0.5..0.5),
        prop::option::weighted(0.75, vec3(-PI..PI)),
        // None one time in five, a second inertia one time in five.
        prop_oneof![1 => Just(0usize), 3 => Just(1usize), 1 => Just(2usize)],
        prop::collection::vec(inertia_desc(), 2),
    )
        .prop_map(|(parent, revolute, axis, translation, rotation, count, inertias)| JointDesc {
            parent,
            revolute,
            axis,
            translation,
            rotation,
            inertias,
            count,
        })
}

fn tree_desc() -> impl Strategy<Value = TreeDesc> {
    (
        any::<bool>(),
        prop_oneof![3 => Just(Shape::Random), 1 => Just(Shape::Chain), 1 => Just(Shape::Star)],
        prop::option::weighted(0.3, vec3(-5.7..5.7)),
        (inertia_desc(), prop::bool::weighted(0.3)),
        prop::collection::vec(joint_desc(), 1..=MAX_JOINTS),
        (any::<Index>(), vec3(-0.5..0.5), vec3(-PI..PI)),
    )
        .prop_map(
            |(floating, shape, gravity, (root, welded), joints, (frame_body, frame_translation, frame_rotation))| {
                TreeDesc {
                    floating,
                    shape,
                    gravity,
                    root,
                    welded,
                    joints,
                    frame_body,
                    frame_translation,
                    frame_rotation,
                }
            },
        )
}

fn state_desc(nv: usize) -> impl Strategy<Value = StateDesc> {
    let unit = || prop::collection::vec(-1.0..=1.0, nv);
    (unit(), unit(), unit()).prop_map(|(q, v, a)| StateDesc { q, v, a })
}

fn case() -> impl Strategy<Value = Case> {
    tree_desc().prop_flat_map(|tree| {
        let nv = tree.joints.len() + if tree.floating { 6 } else { 0 };
        (Just(tree), prop::collection::vec(state_desc(nv), STATES)).prop_map(|(tree, states)| Case { tree, states })
    })
}

// ---------------------------------------------------------------------------------------------
// From the descriptions to models and states.

fn rotation(rpy: &[f64; 3]) -> Matrix3<f64> {
    Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]).into_inner()
}

fn inertia(d: &InertiaDesc) -> Inertia {
    let [sx, sy, sz] = d.second_moments;
    let principal = Matrix3::from_diagonal(&Vector3::new(sy + sz, sx + sz, sx + sy)) * d.mass;
    let r = rotation(&d.axes);
    let i = r * principal * r.transpose();
    Inertia::new(d.mass, Vector3::from(d.com), (i + i.transpose()) * 0.5)
}

fn joint(d: &JointDesc) -> Joint {
    let axis = match d.axis {
        AxisDesc::Coordinate { which, negated } => {
            let e = [Vector3::x(), Vector3::y(), Vector3::z()][which];
            if negated {
                -e
            } else {
                e
            }
        }
        AxisDesc::Free { direction, length } => Vector3::from(direction).normalize() * length,
    };
    let kind = if d.revolute { JointKind::Revolute } else { JointKind::Prismatic };
    Joint::new(kind, axis).expect("a nonzero axis")
}

/// A built tree: the model and the frame the finite differences follow.
struct Built {
    model: Model,
    frame: FrameId,
}

/// Builds the model of `t`, with its own gravity or with `gravity`.
fn build(t: &TreeDesc, gravity: Option<Vector3<f64>>) -> Built {
    let mut b = ModelBuilder::new();
    if let Some(g) = gravity.or(t.gravity.map(Vector3::from)) {
        b.gravity(g);
    }
    let root = if t.floating { b.floating_base().expect("an empty builder") } else { 0 };
    let first = b.njoints();
    let n = first + t.joints.len();
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut joints = Vec::with_capacity(n);
    for (k, j) in t.joints.iter().enumerate() {
        let parent = match t.shape {
            Shape::Chain if k > 0 => first + k - 1,
            Shape::Chain | Shape::Star => root,
            Shape::Random => match j.parent.index(k + 1) {
                0 => root,
                c => first + c - 1,
            },
        };
        let placement =
            Se3::new(j.rotation.as_ref().map_or(Matrix3::identity(), rotation), Vector3::from(j.translation));
        let id = b.add_joint(parent, &format!("j{k}"), joint(j), placement, JointLimits::default()).expect("a parent");
        assert_eq!(id, first + k);
        children[parent].push(id);
        joints.push((joint(j), placement));
    }
    // Which bodies stay massless, children first: only an inner body whose children all carry
    // mass and move independently of it (see `redundant`). Then D is positive definite: the
    // first joint (from the root) that moves, moves its body or, if that body is massless, a
    // child's body with mass.
    let mut massless = vec![false; n];
    for k in (0..t.joints.len()).rev() {
        let i = first + k;
        let (ji, _) = &joints[k];
        massless[i] = t.joints[k].count == 0
            && !children[i].is_empty()
            && children[i].iter().all(|&c| !massless[c] && !redundant(ji, &joints[c - first]));
    }
    for (k, j) in t.joints.iter().enumerate() {
        let i = first + k;
        let count = if massless[i] { 0 } else { j.count.max(1) };
        for p in j.inertias.iter().take(count) {
            b.add_inertia(i, &inertia(p)).expect("a physical inertia");
        }
    }
    // A floating root always carries mass.
    if t.floating || t.welded {
        b.add_inertia(root, &inertia(&t.root)).expect("a physical inertia");
    }
    let on = t.frame_body.index(b.njoints());
    let placement = Se3::new(rotation(&t.frame_rotation), Vector3::from(t.frame_translation));
    let frame = b.add_frame("probe", on, placement).expect("a body");
    Built { model: b.build(), frame }
}

/// Whether the joint `child` (with its placement in the body of `parent`) moves its body as
/// `parent` does, so that with a massless body between them the two are one degree of freedom:
/// prismatic joints along parallel axes, or revolute joints about one line (to 1e-3).
fn redundant(parent: &Joint, child: &(Joint, Se3)) -> bool {
    let (joint, placement) = child;
    let (a, b) = (parent.axis(), placement.rotation * joint.axis());
    let parallel = a.cross(&b).norm() < 1e-3;
    match (parent.kind(), joint.kind()) {
        (JointKind::Prismatic, JointKind::Prismatic) => parallel,
        // The parent's axis passes through its body's origin, the child's through its placement.
        (JointKind::Revolute, JointKind::Revolute) => parallel && placement.translation.cross(a).norm() < 1e-3,
        _ => false,
    }
}

/// q from its unit description: revolute within +-pi, prismatic within +-0.5 m; a floating
/// base's x, y, z within +-1 m, yaw and roll +-pi, pitch +-1.2 rad.
fn realise_q(model: &Model, unit: &[f64]) -> Vec<f64> {
    unit.iter()
        .enumerate()
        .map(|(k, &u)| {
            if model.has_floating_base() && k < 6 {
                return match k {
                    0..=2 => u,
                    4 => 1.2 * u,
                    _ => PI * u,
                };
            }
            match model.joint(k + 1).expect("a joint").kind() {
                JointKind::Revolute => PI * u,
                JointKind::Prismatic => 0.5 * u,
            }
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// The checks.

/// The worst error seen per identity: the error and its ratio to the tolerance.
#[derive(Debug, Default, Clone)]
struct Stats {
    trees: u64,
    states: u64,
    /// Trees with a floating base.
    floating: u64,
    /// Massless bodies (the floating base's five virtual ones not counted).
    massless: u64,
    /// The largest nv and condition number of D met.
    max_nv: usize,
    max_cond: f64,
    worst: BTreeMap<&'static str, (f64, f64)>,
}

impl Stats {
    fn merge(&mut self, o: &Stats) {
        self.trees += o.trees;
        self.states += o.states;
        self.floating += o.floating;
        self.massless += o.massless;
        self.max_nv = self.max_nv.max(o.max_nv);
        self.max_cond = self.max_cond.max(o.max_cond);
        for (k, &(e, r)) in &o.worst {
            let w = self.worst.entry(k).or_default();
            *w = (w.0.max(e), w.1.max(r));
        }
    }

    /// Records `err` against `tol` for `what`; a failure past the tolerance (or a NaN).
    fn check(&mut self, what: &'static str, err: f64, tol: f64) -> Result<(), TestCaseError> {
        let ratio = if tol > 0.0 {
            err / tol
        } else if err == 0.0 {
            0.0
        } else {
            f64::INFINITY
        };
        let w = self.worst.entry(what).or_default();
        *w = (w.0.max(err), w.1.max(ratio));
        if err <= tol {
            Ok(())
        } else {
            Err(TestCaseError::fail(format!("{what}: error {err:e} > {tol:e}")))
        }
    }
}

fn dvec(x: &[f64]) -> DVector<f64> {
    DVector::from_column_slice(x)
}

fn ok<T>(r: Result<T, exo_dynamics::DynError>, what: &str) -> Result<T, TestCaseError> {
    r.map_err(|e| TestCaseError::fail(format!("{what}: {e}")))
}

/// Every identity at one state.
fn check_state(
    tree: &Built,
    zero_g: &Built,
    data: &mut Data,
    data0: &mut Data,
    s: &StateDesc,
    stats: &mut Stats,
) -> Result<(), TestCaseError> {
    let m = &tree.model;
    let nv = m.nv();
    let q = realise_q(m, &s.q);
    let v: Vec<f64> = s.v.iter().map(|x| 2.0 * x).collect();
    let a: Vec<f64> = s.a.iter().map(|x| 3.0 * x).collect();
    let zero = vec![0.0; nv];

    let d = ok(crba(m, data, &q), "crba")?.clone();
    let h = ok(nonlinear_effects(m, data, &q, &v), "nonlinear_effects")?.clone();
    let tau = ok(rnea(m, data, &q, &v, &a), "rnea")?.clone();

    // RNEA is D a + h.
    let want = &d * dvec(&a) + &h;
    stats.check("rnea = D a + h", rel_err(tau.as_slice(), want.as_slice()), EXACT)?;

    // CRBA: symmetric, positive definite.
    let asym = (&d - d.transpose()).amax() / d.amax().max(1.0);
    stats.check("crba symmetric", asym, EXACT)?;
    let eig = d.clone().symmetric_eigenvalues();
    let (lo, hi) = (eig.min(), eig.max());
    if lo.is_nan() || lo <= 0.0 || d.clone().cholesky().is_none() {
        return Err(TestCaseError::fail(format!("crba not positive definite: eigenvalues {eig}")));
    }
    let cond = hi / lo;
    stats.max_cond = stats.max_cond.max(cond);

    // ABA inverts RNEA: the forward error of a solve is bounded by cond(D) times the backward one.
    let got = ok(aba(m, data, &q, &v, tau.as_slice()), "aba")?.clone();
    let err = rel_err(got.as_slice(), &a);
    stats.check("aba(rnea(a)) = a, / cond(D)", err / cond.max(1.0), EXACT)?;
    let back = &d * &got + &h;
    stats.check("D aba(tau) + h = tau", rel_err(back.as_slice(), tau.as_slice()), EXACT)?;

    // CRBA columns are RNEA differences; the subtraction cancels the gravity torques, so the
    // error is relative to max(1, |G|, |D_i|) as in identities.rs.
    let g = ok(rnea(m, data, &q, &zero, &zero), "rnea at rest")?.clone();
    let mut worst: f64 = 0.0;
    for i in 0..nv {
        let col = ok(rnea(m, data, &q, &zero, &common::unit(nv, i)), "rnea(e_i)")? - &g;
        let want = d.column(i).into_owned();
        let scale = g.amax().max(want.amax()).max(1.0);
        worst = worst.max((&col - &want).amax() / scale);
    }
    stats.check("crba column i = rnea(e_i) - rnea(0)", worst, EXACT)?;

    // At rest: G with gravity, exactly zero without.
    let gt = ok(gravity_torques(m, data, &q), "gravity_torques")?.clone();
    stats.check("rnea(q, 0, 0) = G(q)", rel_err(g.as_slice(), gt.as_slice()), EXACT)?;
    let rest = ok(rnea(&zero_g.model, data0, &q, &zero, &zero), "rnea without gravity")?;
    stats.check("rnea at rest, no gravity = 0", max_abs(rest.as_slice()), 0.0)?;

    // Kinetic energy.
    let vv = dvec(&v);
    let ke = ok(kinetic_energy(m, data, &q, &v), "kinetic_energy")?;
    let quad = 0.5 * vv.dot(&(&d * &vv));
    stats.check("KE = v^T D v / 2", rel_err(&[ke], &[quad]), EXACT)?;

    // Directional finite differences along v.
    let step = H / vv.norm().max(1.0);
    let along = |t: f64| -> Vec<f64> { q.iter().zip(&v).map(|(x, y)| x + t * y).collect() };
    let mut jc = DMatrix::zeros(3, nv);
    ok(com_jacobian(m, data, &q, &mut jc.view_mut((0, 0), (3, nv))), "com_jacobian")?;
    let want = fd4(step, |t| dvec(center_of_mass(m, data, &along(t)).expect("com").as_slice()));
    stats.check("Jcom v = d/dt com", rel_err((&jc * &vv).as_slice(), want.as_slice()), FD)?;
    let mut jf = DMatrix::zeros(6, nv);
    ok(frame_jacobian(m, data, &q, tree.frame, &mut jf.view_mut((0, 0), (6, nv))), "frame_jacobian")?;
    let lin =
        fd4(step, |t| dvec(frame_placement(m, data, &along(t), tree.frame).expect("frame").translation.as_slice()));
    let dr = fd4(step, |t| dvec(frame_placement(m, data, &along(t), tree.frame).expect("frame").rotation.as_slice()));
    let dr = Matrix3::from_column_slice(dr.as_slice());
    let w = common::vee(&(dr * ok(frame_placement(m, data, &q, tree.frame), "frame")?.rotation.transpose()));
    let want = [lin[0], lin[1], lin[2], w[0], w[1], w[2]];
    stats.check("J v = d/dt frame pose", rel_err((&jf * &vv).as_slice(), &want), FD)?;
    let dpe = fd4_scalar(step, |t| potential_energy(m, data, &along(t)).expect("potential energy"));
    stats.check("v^T G = d/dt PE", rel_err(&[vv.dot(&gt)], &[dpe]), FD)?;
    Ok(())
}

fn check_case(c: &Case, stats: &mut Stats) -> Result<(), TestCaseError> {
    let tree = build(&c.tree, None);
    let zero_g = build(&c.tree, Some(Vector3::zeros()));
    let (mut data, mut data0) = (Data::new(&tree.model), Data::new(&zero_g.model));
    stats.trees += 1;
    stats.floating += u64::from(c.tree.floating);
    stats.max_nv = stats.max_nv.max(tree.model.nv());
    let first = if c.tree.floating { 6 } else { 0 };
    stats.massless += (first + 1..tree.model.njoints())
        .filter(|&i| tree.model.inertia(i).is_some_and(|inertia| inertia.mass == 0.0))
        .count() as u64;
    for (k, s) in c.states.iter().enumerate() {
        stats.states += 1;
        check_state(&tree, &zero_g, &mut data, &mut data0, s, stats)
            .map_err(|e| TestCaseError::fail(format!("state {k}: {e}")))?;
    }
    Ok(())
}

/// Runs `trees` cases seeded by `seed`; panics with the shrunk case on a failure.
fn run(trees: u32, seed: u8) -> Stats {
    let config = Config { cases: trees, failure_persistence: None, max_shrink_iters: 1024, ..Config::default() };
    let mut seed_bytes = [7u8; 32];
    seed_bytes[0] = seed;
    let mut runner = TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &seed_bytes));
    let stats = std::cell::RefCell::new(Stats::default());
    let outcome = runner.run(&case(), |c| check_case(&c, &mut stats.borrow_mut()));
    match outcome {
        Ok(()) => {}
        Err(TestError::Fail(why, case)) => panic!("{why}\nminimal failing case: {case:#?}"),
        Err(TestError::Abort(why)) => panic!("aborted: {why}"),
    }
    let mut stats = stats.into_inner();
    // Shrinking re-runs cases: without a failure there is none, so this is a no-op kept for
    // the count's meaning.
    stats.trees = stats.trees.min(u64::from(trees));
    stats
}

fn report(stats: &Stats, secs: f64) {
    println!(
        "{} trees ({} floating, nv up to {}, {} massless bodies), {} states, cond(D) up to {:.2e}, {secs:.1} s",
        stats.trees, stats.floating, stats.max_nv, stats.massless, stats.states, stats.max_cond
    );
    println!("{:<40} {:>12} {:>14}", "identity", "worst error", "error / tol");
    for (what, (e, r)) in &stats.worst {
        println!("{what:<40} {e:>12.3e} {r:>14.3e}");
    }
}

#[test]
fn identities_hold_on_generated_trees() {
    let trees = std::env::var("EXO_PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(DEFAULT_TREES);
    let start = Instant::now();
    let stats = run(trees, 1);
    report(&stats, start.elapsed().as_secs_f64());
    assert_eq!(stats.states, u64::from(trees) * STATES as u64);
}

/// More than 10^6 states (250,000 trees of 4 states), sharded over the machine's threads.
#[test]
#[ignore = "10^6 states: run in release with --ignored --nocapture (figures in docs/reliability.md)"]
fn a_million_states() {
    const TREES: u32 = 250_000;
    let threads = std::thread::available_parallelism().map_or(2, |n| n.get()).max(1);
    let shards = (4 * threads) as u32;
    let start = Instant::now();
    let queue = std::sync::Mutex::new((0..shards).collect::<Vec<u32>>());
    let total = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads)
            .map(|_| {
                scope.spawn(|| {
                    let mut out = Stats::default();
                    loop {
                        let job = queue.lock().expect("queue").pop();
                        let Some(shard) = job else { break };
                        let n = TREES / shards + u32::from(shard < TREES % shards);
                        out.merge(&run(n, 100 + shard as u8));
                    }
                    out
                })
            })
            .collect();
        let mut total = Stats::default();
        for w in workers {
            total.merge(&w.join().expect("worker"));
        }
        total
    });
    let secs = start.elapsed().as_secs_f64();
    report(&total, secs);
    println!("{threads} threads, {shards} shards");
    assert!(total.states >= 1_000_000, "only {} states", total.states);
}
