//! The committed nominal motions (`trajectories/*.mcap`), loaded by exo-control and
//! re-evaluated knot by knot with exo-dynamics, no Python: eq. 1, eq. 2, eq. 7-11, the ZMP,
//! Tables 7, 8, 10, 11, 12, the pitch acceleration and the guards (`motion_check`). A
//! missing file fails. The negative tests corrupt one value of the committed chair-to-stand
//! motion in memory and check that the checker reports it where it is, so that a clean
//! report means something.

mod motion_check;

use std::path::PathBuf;

use exo_control::contact::Contact;
use exo_control::motion::Motion;
use exo_control::plan::{Guard, SupportPolygon};
use motion_check::{check, check_measured, check_motion, load, repo_root, Violation, G};

/// The committed motions, relative to the repository root.
const CHAIR_TO_STAND: &str = "trajectories/chair_to_stand.mcap";
const CHAIR_TO_CROUCH_TO_STAND: &str = "trajectories/chair_to_crouch_to_stand.mcap";

fn path(rel: &str) -> PathBuf {
    repo_root().join(rel)
}

fn list(vs: &[Violation]) -> String {
    vs.iter().map(|v| format!("  {v}")).collect::<Vec<_>>().join("\n")
}

/// No violation; what the checks measured is printed (`cargo test -- --nocapture` shows it)
/// and is part of the failure message.
fn assert_clean(rel: &str) {
    let (vs, measures) = check_measured(&path(rel));
    println!("{rel}: measured\n{measures}");
    assert!(vs.is_empty(), "{rel}: {} violation(s):\n{}\nmeasured:\n{measures}", vs.len(), list(&vs));
}

#[test]
fn chair_to_stand_meets_its_constraints() {
    assert_clean(CHAIR_TO_STAND);
}

#[test]
fn chair_to_crouch_to_stand_meets_its_constraints() {
    assert_clean(CHAIR_TO_CROUCH_TO_STAND);
}

/// Any motion file, named by the environment variable `MOTION_FILE` (absolute, or relative
/// to the repository root): `MOTION_FILE=trajectories/x.mcap cargo test -p exo --test
/// motion_files -- --ignored --nocapture any_motion_file`.
#[test]
#[ignore = "needs MOTION_FILE"]
fn any_motion_file() {
    let file = std::env::var("MOTION_FILE").expect("MOTION_FILE names the motion file to check");
    assert_clean(&file);
}

#[test]
fn a_missing_file_is_a_violation() {
    let vs = check(&path("trajectories/no_such_motion.mcap"));
    assert!(matches!(&vs[..], [v] if v.quantity == "load" && v.detail.contains("cannot read")), "{}", list(&vs));
}

// -- the checker is not vacuous ---------------------------------------------------------------

/// An edit of a loaded motion (the total weight given, N).
type Edit = Box<dyn Fn(&mut Motion, f64)>;

/// The violations `edit` adds to the committed chair-to-stand motion (any the unedited file
/// has at the same domain, knot and quantity are left out, so each case is about its edit).
fn added_violations(edit: &Edit) -> Vec<Violation> {
    let (motion, model, limits) = load(&path(CHAIR_TO_STAND)).unwrap_or_else(|v| panic!("{v}"));
    let before = check_motion(&motion, &model, &limits);
    let mut edited = motion.clone();
    edit(&mut edited, model.total_mass() * G);
    let after = check_motion(&edited, &model, &limits);
    let same = |a: &Violation, b: &Violation| a.domain == b.domain && a.knot == b.knot && a.quantity == b.quantity;
    after.into_iter().filter(|a| !before.iter().any(|b| same(a, b))).collect()
}

/// Index of the chair's Fz in the first domain's wrench.
fn chair_fz(m: &Motion) -> usize {
    let mut base = 0;
    for &c in &m.domains[0].contacts {
        if c == Contact::Chair {
            return base + 2;
        }
        base += c.dim();
    }
    panic!("the first domain has no chair contact")
}

/// The chair-rate check takes its bound from the file: a bound below the motion's largest
/// rate is reported at that knot pair, one far above it hides a drop of half the weight.
#[test]
fn the_chair_rate_bound_is_the_files() {
    let (motion, model, limits) = load(&path(CHAIR_TO_STAND)).unwrap_or_else(|v| panic!("{v}"));
    let (_, measures) = check_measured(&path(CHAIR_TO_STAND));
    let (share, di, k) = measures.chair_rate_share;
    assert_eq!(di, 0, "the chair is a contact of the first domain only");
    let mut edited = motion.clone();
    edited.meta.chair_force_rate_n_s = motion.meta.chair_force_rate_n_s * share * 0.99;
    let vs = check_motion(&edited, &model, &limits);
    assert!(
        vs.iter().any(|v| v.quantity == "chair F_z rate" && v.knot == Some(k)),
        "bound 0.99 x the largest rate: expected a violation at sitting[{k}]:\n{}",
        list(&vs)
    );
    let mut edited = motion.clone();
    let iz = chair_fz(&edited);
    edited.domains[0].knots[1].wrench[iz] -= 0.5 * model.total_mass() * G;
    edited.meta.chair_force_rate_n_s = 1e9;
    let vs = check_motion(&edited, &model, &limits);
    assert!(!vs.iter().any(|v| v.quantity == "chair F_z rate"), "{}", list(&vs));
}

#[test]
fn each_corruption_is_reported_where_it_is() {
    // (what, edit, expected domain index, knot (None: the last; Some(None): no knot), quantity)
    type Case = (&'static str, Edit, usize, Option<Option<usize>>, &'static str);
    let cases: Vec<Case> = vec![
        (
            "a knee torque 1 N m beyond Table 8",
            Box::new(|m, _| m.domains[1].knots[2].u[3] = 220.0),
            1,
            Some(Some(2)),
            "torque l_knee",
        ),
        (
            "an ankle torque within torque_max_nm but beyond torque_nominal_nm",
            Box::new(|m, _| m.domains[1].knots[3].u[4] = -188.0),
            1,
            Some(Some(3)),
            "torque l_ankle_sagittal",
        ),
        (
            "a left-foot Fz 1e-3 of the weight off",
            Box::new(|m, w| m.domains[0].knots[2].wrench[8] += 1e-3 * w),
            0,
            Some(Some(2)),
            "eq. 1 residual",
        ),
        (
            "a torque changed by 0.01 N m",
            Box::new(|m, _| m.domains[1].knots[1].u[0] += 0.01),
            1,
            Some(Some(1)),
            "eq. 1 residual",
        ),
        (
            "an acceleration that moves the sole",
            Box::new(|m, _| m.domains[1].knots[4].qddot[10] += 1e-3),
            1,
            Some(Some(4)),
            "eq. 2 contact acceleration",
        ),
        (
            "the chair still carrying 1 % of the weight at the guard",
            Box::new(|m, w| {
                let iz = chair_fz(m);
                m.domains[0].knots.last_mut().expect("knots").wrench[iz] = 0.01 * w;
            }),
            0,
            None,
            "guard chair_fz_zero",
        ),
        ("a stored ZMP 1 um off", Box::new(|m, _| m.domains[1].knots[0].zmp[0] += 1e-6), 1, Some(Some(0)), "zmp"),
        (
            "the ZMP's polygon moved 1 m forward",
            Box::new(|m, _| m.meta.support_polygons.sp_both_opt.iter_mut().for_each(|p| p[0] += 1.0)),
            0,
            Some(Some(0)),
            "ZMP in sp_both_opt (sitting)",
        ),
        (
            "a jump of q across the domain boundary",
            Box::new(|m, _| m.domains[1].knots[0].q[8] += 1e-6),
            1,
            Some(Some(0)),
            "continuity",
        ),
        (
            "the robot moved 1 cm forward at the last knot (soles drift)",
            Box::new(|m, _| m.domains[1].knots.last_mut().expect("knots").q[0] += 0.01),
            1,
            None,
            "contact drift",
        ),
        (
            "a torso-pitch acceleration of -700 deg/s^2",
            Box::new(|m, _| m.domains[1].knots[2].qddot[4] = (-700f64).to_radians()),
            1,
            Some(Some(2)),
            "torso pitch acceleration",
        ),
        (
            "a knee flexing while standing",
            Box::new(|m, _| m.domains[1].knots[1].qdot[9] = 0.1),
            1,
            Some(Some(1)),
            "knee rate l_knee",
        ),
        (
            "a final knee of 16 deg",
            Box::new(|m, _| {
                let k = m.domains[1].knots.last_mut().expect("knots");
                k.q[9] = 16f64.to_radians();
                k.q[15] = k.q[9];
            }),
            1,
            None,
            "final knee l_knee",
        ),
        (
            "the user pushing sideways",
            Box::new(|m, _| m.domains[0].knots[2].zeta_world[1] = 1.0),
            0,
            Some(Some(2)),
            "user force y",
        ),
        (
            "a chair force that drops by half the weight between two knots",
            Box::new(|m, w| {
                let iz = chair_fz(m);
                m.domains[0].knots[1].wrench[iz] -= 0.5 * w;
            }),
            0,
            Some(Some(0)),
            "chair F_z rate",
        ),
        (
            "a foot pulling on the ground",
            Box::new(|m, _| m.domains[1].knots[3].wrench[2] = -1.0),
            1,
            Some(Some(3)),
            "right_foot F_z >= 0",
        ),
        (
            "a foot force outside its friction cone",
            Box::new(|m, _| {
                let k = &mut m.domains[1].knots[3];
                k.wrench[0] = 0.9 * k.wrench[2] / 2f64.sqrt() + 1.0;
            }),
            1,
            Some(Some(3)),
            "right_foot friction F_x",
        ),
        (
            "a left/right torque difference of 2 N m",
            Box::new(|m, _| m.domains[0].knots[3].u[2] += 2.0),
            0,
            Some(Some(3)),
            "torque symmetry (Table 10)",
        ),
        (
            "a left knee 1e-5 rad off the right one",
            Box::new(|m, _| m.domains[1].knots[5].q[9] += 1e-5),
            1,
            Some(Some(5)),
            "knee symmetry (Table 10)",
        ),
        (
            "a first knot in motion",
            Box::new(|m, _| m.domains[0].knots[0].qdot[0] = 1e-3),
            0,
            Some(Some(0)),
            "at rest (Table 11)",
        ),
        (
            "a knee still extending at the final knot",
            Box::new(|m, _| m.domains[1].knots.last_mut().expect("knots").qdot[15] = -1e-5),
            1,
            None,
            "at rest (Table 11)",
        ),
        (
            "the ZMP guard with the optimiser's feet polygon moved 1 m forward",
            Box::new(|m, _| {
                m.domains[0].guard = Guard::ZmpInFeetPolygon;
                m.meta.support_polygons.sp_feet_opt.iter_mut().for_each(|p| p[0] += 1.0);
            }),
            0,
            None,
            "guard zmp_in_feet_polygon",
        ),
        (
            "the final CoM polygon named sp_feet_ss, moved 1 m forward",
            Box::new(|m, _| {
                m.meta.final_com_polygon = SupportPolygon::SpFeetSs;
                m.meta.support_polygons.sp_feet_ss.iter_mut().for_each(|p| p[0] += 1.0);
            }),
            1,
            None,
            "final CoM in sp_feet_ss",
        ),
        (
            "the chair in a standing domain",
            Box::new(|m, _| m.domains[1].contacts.push(Contact::Chair)),
            1,
            Some(None),
            "contacts",
        ),
    ];
    let mut failures = Vec::new();
    for (what, edit, di, knot, quantity) in &cases {
        let vs = added_violations(edit);
        let (motion, _, _) = load(&path(CHAIR_TO_STAND)).unwrap_or_else(|v| panic!("{v}"));
        let domain = &motion.domains[*di];
        let knot = knot.unwrap_or(Some(domain.knots.len() - 1));
        let found =
            vs.iter().any(|v| v.domain.as_deref() == Some(&domain.name) && v.knot == knot && v.quantity == *quantity);
        if !found {
            failures.push(format!(
                "{what}: expected `{quantity}` at domain {}, knot {knot:?}; the edit added:\n{}",
                domain.name,
                list(&vs)
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
