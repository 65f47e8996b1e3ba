//! URDF loading: one small inline document per defect, each giving its specific `UrdfError`
//! variant with a message that names the offending element; then what a valid document
//! becomes (fixed links merged, frames, depth-first joint order, normalised axes, floating
//! base) and the project's nominal exo URDF.

use exo_dynamics::urdf::{Base, UrdfError};
use exo_dynamics::{center_of_mass, crba, frame_placement, Data, JointKind, Model, FLOATING_BASE_JOINTS};
use nalgebra::{Matrix3, Rotation3, Vector3};

const EXACT: f64 = 1e-12;

/// A link of mass 1 with a valid inertia.
fn link(name: &str) -> String {
    format!(
        r#"<link name="{name}"><inertial><mass value="1"/>
           <inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>"#
    )
}

/// A link with the given mass and diagonal inertia.
fn link_with(name: &str, mass: &str, ixx: &str, iyy: &str, izz: &str) -> String {
    format!(
        r#"<link name="{name}"><inertial><mass value="{mass}"/>
           <inertia ixx="{ixx}" iyy="{iyy}" izz="{izz}" ixy="0" ixz="0" iyz="0"/></inertial></link>"#
    )
}

/// A joint of type `kind` (with a valid <limit> and axis z) from `parent` to `child`.
fn joint(name: &str, kind: &str, parent: &str, child: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>
           <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
           <limit lower="-1" upper="1" effort="10" velocity="5"/></joint>"#
    )
}

fn robot(body: &str) -> String {
    format!(r#"<?xml version="1.0"?><robot name="test">{body}</robot>"#)
}

/// The error of loading `body` (inside <robot>) with a fixed base.
fn error(body: &str) -> UrdfError {
    Model::from_urdf_str(&robot(body), Base::Fixed).expect_err("the URDF must be rejected")
}

/// Asserts that the error's message contains each of `names`.
#[track_caller]
fn assert_names(e: &UrdfError, names: &[&str]) {
    let msg = e.to_string();
    for n in names {
        assert!(msg.contains(n), "message {msg:?} does not name {n:?}");
    }
}

#[test]
fn a_valid_two_link_urdf_loads() {
    // The reference for the error tests below: the same pieces, without the defect.
    let m = Model::from_urdf_str(&robot(&(link("a") + &link("b") + &joint("knee", "revolute", "a", "b"))), Base::Fixed)
        .expect("valid URDF");
    assert_eq!(m.nq(), 1);
    assert_eq!(m.joint_names().collect::<Vec<_>>(), ["knee"]);
}

#[test]
fn unreadable_file() {
    let path = "/nonexistent/exo-dynamics-test/robot.urdf";
    let e = Model::from_urdf_file(path, Base::Fixed).expect_err("no such file");
    assert!(matches!(&e, UrdfError::Io { path: p, .. } if p == path), "{e:?}");
    assert_names(&e, &[path]);
}

#[test]
fn not_xml() {
    let e = Model::from_urdf_str("<robot name=\"x\"><link name=\"a\"></robot>", Base::Fixed).expect_err("not XML");
    assert!(matches!(e, UrdfError::NotXml(_)), "{e:?}");
    // roxmltree's message says where and what: the mismatched tag.
    assert_names(&e, &["link"]);
}

#[test]
fn root_is_not_robot() {
    let e = Model::from_urdf_str("<model name=\"x\"><link name=\"a\"/></model>", Base::Fixed).expect_err("not a robot");
    assert!(matches!(&e, UrdfError::NotRobot(tag) if tag == "model"), "{e:?}");
    assert_names(&e, &["<model>", "<robot>"]);
}

#[test]
fn joint_names_a_missing_link() {
    let e = error(&(link("a") + &joint("knee", "revolute", "a", "ghost")));
    assert!(
        matches!(&e, UrdfError::DanglingLink { joint, role: "child", link } if joint == "knee" && link == "ghost"),
        "{e:?}"
    );
    assert_names(&e, &["knee", "ghost", "child"]);
    let e = error(&(link("b") + &joint("hip", "revolute", "phantom", "b")));
    assert!(
        matches!(&e, UrdfError::DanglingLink { joint, role: "parent", link } if joint == "hip" && link == "phantom"),
        "{e:?}"
    );
    assert_names(&e, &["hip", "phantom", "parent"]);
}

#[test]
fn duplicate_link_names() {
    let e = error(&(link("a") + &link("b") + &link("b") + &joint("knee", "revolute", "a", "b")));
    assert!(matches!(&e, UrdfError::Duplicate { kind: "link", name } if name == "b"), "{e:?}");
    assert_names(&e, &["link", "'b'"]);
}

#[test]
fn duplicate_joint_names() {
    let body = link("a")
        + &link("b")
        + &link("c")
        + &joint("knee", "revolute", "a", "b")
        + &joint("knee", "revolute", "b", "c");
    let e = error(&body);
    assert!(matches!(&e, UrdfError::Duplicate { kind: "joint", name } if name == "knee"), "{e:?}");
    assert_names(&e, &["joint", "'knee'"]);
}

#[test]
fn link_with_two_parents() {
    let body =
        link("a") + &link("b") + &link("c") + &joint("j1", "revolute", "a", "c") + &joint("j2", "revolute", "b", "c");
    let e = error(&body);
    assert!(
        matches!(&e, UrdfError::TwoParents { link, first, second } if link == "c" && first == "j1" && second == "j2"),
        "{e:?}"
    );
    assert_names(&e, &["'c'", "'j1'", "'j2'"]);
}

#[test]
fn loop_without_a_root() {
    let body = link("a") + &link("b") + &joint("j1", "revolute", "a", "b") + &joint("j2", "revolute", "b", "a");
    let e = error(&body);
    assert!(matches!(&e, UrdfError::Loop(l) if l == "a"), "{e:?}");
    assert_names(&e, &["'a'", "loop"]);
}

#[test]
fn loop_beside_the_root() {
    // "a" is the root; "b" and "c" are each other's parent, unreachable from it.
    let body =
        link("a") + &link("b") + &link("c") + &joint("j1", "revolute", "b", "c") + &joint("j2", "revolute", "c", "b");
    let e = error(&body);
    assert!(matches!(&e, UrdfError::Loop(l) if l == "b" || l == "c"), "{e:?}");
    assert_names(&e, &["loop"]);
    let UrdfError::Loop(l) = &e else { unreachable!() };
    assert_names(&e, &[&format!("'{l}'")]);
}

#[test]
fn several_roots() {
    let body = link("a") + &link("b") + &link("c") + &joint("j1", "revolute", "a", "b");
    let e = error(&body);
    assert!(matches!(&e, UrdfError::Roots(r) if r == &["a".to_string(), "c".to_string()]), "{e:?}");
    assert_names(&e, &["\"a\"", "\"c\""]);
}

#[test]
fn zero_length_axis() {
    let body = link("a")
        + &link("b")
        + &joint("knee", "revolute", "a", "b").replace(r#"<axis xyz="0 0 1"/>"#, r#"<axis xyz="0 0 0"/>"#);
    let e = error(&body);
    assert!(matches!(&e, UrdfError::ZeroAxis(j) if j == "knee"), "{e:?}");
    assert_names(&e, &["'knee'", "axis"]);
}

#[test]
fn negative_mass() {
    let body = link("a") + &link_with("shank", "-2.5", "0.1", "0.1", "0.1") + &joint("knee", "revolute", "a", "shank");
    let e = error(&body);
    assert!(matches!(&e, UrdfError::NegativeMass { link, mass } if link == "shank" && *mass == -2.5), "{e:?}");
    assert_names(&e, &["'shank'", "-2.5"]);
}

#[test]
fn inertia_not_positive_definite() {
    let body = link("a") + &link_with("shank", "1", "0.1", "-0.1", "0.1") + &joint("knee", "revolute", "a", "shank");
    let e = error(&body);
    assert!(matches!(&e, UrdfError::Inertia(l) if l == "shank"), "{e:?}");
    assert_names(&e, &["'shank'", "positive definite"]);
    // Singular (a zero principal moment) is not positive definite either.
    let body = link("a") + &link_with("shank", "1", "0.1", "0.1", "0") + &joint("knee", "revolute", "a", "shank");
    assert!(matches!(&error(&body), UrdfError::Inertia(l) if l == "shank"));
}

#[test]
fn inertia_violating_the_triangle_inequality() {
    // Positive definite, but izz > ixx + iyy: no mass distribution has these moments.
    let body = link("a") + &link_with("shank", "1", "0.1", "0.1", "0.3") + &joint("knee", "revolute", "a", "shank");
    let e = error(&body);
    assert!(matches!(&e, UrdfError::Inertia(l) if l == "shank"), "{e:?}");
    assert_names(&e, &["'shank'"]);
    // The flat-body limit izz == ixx + iyy is physical and accepted.
    let body = link("a") + &link_with("plate", "1", "0.1", "0.1", "0.2") + &joint("knee", "revolute", "a", "plate");
    assert!(Model::from_urdf_str(&robot(&body), Base::Fixed).is_ok());
}

#[test]
fn unknown_joint_type() {
    let e = error(&(link("a") + &link("b") + &joint("knee", "hinge", "a", "b")));
    assert!(matches!(&e, UrdfError::JointType { joint, kind } if joint == "knee" && kind == "hinge"), "{e:?}");
    assert_names(&e, &["'knee'", "'hinge'"]);
}

#[test]
fn unsupported_joint_types() {
    for kind in ["floating", "planar"] {
        let e = error(&(link("a") + &link("b") + &joint("free", kind, "a", "b")));
        assert!(matches!(&e, UrdfError::JointType { joint, kind: k } if joint == "free" && k == kind), "{kind}: {e:?}");
        assert_names(&e, &["'free'", kind]);
    }
}

#[test]
fn revolute_without_limit() {
    let j =
        joint("knee", "revolute", "a", "b").replace(r#"<limit lower="-1" upper="1" effort="10" velocity="5"/>"#, "");
    let e = error(&(link("a") + &link("b") + &j));
    assert!(
        matches!(&e, UrdfError::Missing { element, what } if element == "joint 'knee'" && what == "<limit>"),
        "{e:?}"
    );
    assert_names(&e, &["'knee'", "<limit>"]);
    // A continuous joint needs none.
    let j =
        joint("wheel", "continuous", "a", "b").replace(r#"<limit lower="-1" upper="1" effort="10" velocity="5"/>"#, "");
    let m =
        Model::from_urdf_str(&robot(&(link("a") + &link("b") + &j)), Base::Fixed).expect("continuous without limit");
    assert_eq!(m.limits(0).unwrap().lower, f64::NEG_INFINITY);
}

#[test]
fn non_numeric_token_in_origin() {
    let j = joint("knee", "revolute", "a", "b").replace(r#"xyz="0 0 0.1""#, r#"xyz="0 a 0""#);
    let e = error(&(link("a") + &link("b") + &j));
    assert!(
        matches!(&e, UrdfError::BadNumber { element, attribute, value, .. }
            if element == "joint 'knee' <origin>" && attribute == "xyz" && value == "0 a 0"),
        "{e:?}"
    );
    assert_names(&e, &["'knee'", "<origin>", "xyz", "0 a 0"]);
    // Too few components is as bad.
    let j = joint("knee", "revolute", "a", "b").replace(r#"xyz="0 0 0.1""#, r#"xyz="0 0""#);
    assert!(matches!(error(&(link("a") + &link("b") + &j)), UrdfError::BadNumber { .. }));
}

#[test]
fn missing_attributes_and_children() {
    let e = error(r#"<link><inertial><mass value="1"/></inertial></link>"#);
    assert!(
        matches!(&e, UrdfError::Missing { element, what } if element == "<link> element" && what == "attribute name"),
        "{e:?}"
    );
    assert_names(&e, &["<link>", "name"]);
    let j = joint("knee", "revolute", "a", "b").replace(r#" type="revolute""#, "");
    let e = error(&(link("a") + &link("b") + &j));
    assert!(
        matches!(&e, UrdfError::Missing { element, what } if element == "joint 'knee'" && what == "attribute type"),
        "{e:?}"
    );
    assert_names(&e, &["'knee'", "type"]);
    let j = joint("knee", "revolute", "a", "b").replace(r#"<child link="b"/>"#, "");
    let e = error(&(link("a") + &link("b") + &j));
    assert!(
        matches!(&e, UrdfError::Missing { element, what } if element == "joint 'knee'" && what == "<child link=...>"),
        "{e:?}"
    );
    assert_names(&e, &["'knee'", "<child"]);
    let j = joint("knee", "revolute", "a", "b").replace(r#" effort="10""#, "");
    let e = error(&(link("a") + &link("b") + &j));
    assert!(
        matches!(&e, UrdfError::Missing { element, what } if element == "joint 'knee'" && what == "<limit effort=...>"),
        "{e:?}"
    );
    assert_names(&e, &["'knee'", "effort"]);
}

#[test]
fn non_finite_and_negative_limits() {
    let j = joint("knee", "revolute", "a", "b").replace(r#"upper="1""#, r#"upper="inf""#);
    let e = error(&(link("a") + &link("b") + &j));
    assert!(
        matches!(&e, UrdfError::BadNumber { element, attribute, .. } if element == "joint 'knee' <limit>" && attribute == "upper"),
        "{e:?}"
    );
    assert_names(&e, &["'knee'", "<limit>", "upper", "inf"]);
    let j = joint("knee", "revolute", "a", "b").replace(r#"effort="10""#, r#"effort="-10""#);
    let e = error(&(link("a") + &link("b") + &j));
    assert!(matches!(&e, UrdfError::BadLimits(n) if n == "knee"), "{e:?}");
    let body = link("a") + &link_with("shank", "NaN", "0.1", "0.1", "0.1") + &joint("knee", "revolute", "a", "shank");
    let e = error(&body);
    assert!(
        matches!(&e, UrdfError::BadNumber { element, attribute, .. } if element == "link 'shank' <mass>" && attribute == "value"),
        "{e:?}"
    );
    assert_names(&e, &["'shank'", "<mass>"]);
}

#[test]
fn lower_limit_above_upper() {
    let j = joint("knee", "revolute", "a", "b").replace(r#"lower="-1" upper="1""#, r#"lower="0.5" upper="-0.5""#);
    let e = error(&(link("a") + &link("b") + &j));
    assert!(matches!(&e, UrdfError::BadLimits(n) if n == "knee"), "{e:?}");
    assert_names(&e, &["'knee'"]);
}

// ---- What a valid URDF becomes --------------------------------------------------------------

/// A small tree with fixed joints. Movable joints in file order: j_a, j_b, j_a1; depth first
/// from the root "base" they are j_a, j_a1 (under a), j_b. Links are listed out of tree order.
fn small_tree(axis_a: &str) -> String {
    let body = format!(
        r#"
        <link name="a1"><inertial><origin xyz="0 0 -0.1" rpy="1.5707963267948966 0 0"/><mass value="0.7"/>
            <inertia ixx="0.01" iyy="0.02" izz="0.03" ixy="0" ixz="0" iyz="0"/></inertial></link>
        <link name="base"><inertial><origin xyz="0 0 0.1"/><mass value="2"/>
            <inertia ixx="0.01" iyy="0.02" izz="0.03" ixy="0" ixz="0" iyz="0"/></inertial></link>
        <link name="marker"/>
        <link name="a"><inertial><origin xyz="0 0 -0.2"/><mass value="1.5"/>
            <inertia ixx="0.02" iyy="0.02" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
        <link name="cover"><inertial><origin xyz="0.1 0 0"/><mass value="1"/>
            <inertia ixx="0.004" iyy="0.001" izz="0.004" ixy="0" ixz="0" iyz="0"/></inertial></link>
        <link name="b"><inertial><origin xyz="0.05 0 0"/><mass value="0.5"/>
            <inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
        <joint name="j_a" type="revolute"><parent link="base"/><child link="a"/>
            <origin xyz="0 0.1 0"/><axis xyz="{axis_a}"/><limit lower="-1" upper="1.5" effort="20" velocity="3"/></joint>
        <joint name="j_b" type="prismatic"><parent link="base"/><child link="b"/>
            <origin xyz="0 -0.1 0"/><axis xyz="1 0 0"/><limit lower="-0.1" upper="0.2" effort="50" velocity="1"/></joint>
        <joint name="cover_joint" type="fixed"><parent link="base"/><child link="cover"/>
            <origin xyz="0.2 0 0" rpy="0 0 1.5707963267948966"/></joint>
        <joint name="j_a1" type="continuous"><parent link="a"/><child link="a1"/>
            <origin xyz="0 0 -0.4"/><axis xyz="1 0 0"/></joint>
        <joint name="marker_joint" type="fixed"><parent link="a1"/><child link="marker"/>
            <origin xyz="0 0 -0.3"/></joint>
        "#
    );
    robot(&body)
}

const LINKS: [&str; 6] = ["base", "cover", "a", "b", "a1", "marker"];

#[test]
fn joint_order_is_depth_first_in_file_order() {
    let m = Model::from_urdf_str(&small_tree("0 1 0"), Base::Fixed).unwrap();
    assert_eq!(m.joint_names().collect::<Vec<_>>(), ["j_a", "j_a1", "j_b"]);
    assert_eq!((m.parent(1), m.parent(2), m.parent(3)), (Some(0), Some(1), Some(0)));
    let kinds: Vec<JointKind> = (1..=3).map(|i| m.joint(i).unwrap().kind()).collect();
    assert_eq!(kinds, [JointKind::Revolute, JointKind::Revolute, JointKind::Prismatic]);
    let l = m.limits(0).unwrap();
    assert_eq!((l.lower, l.upper, l.effort, l.velocity), (-1.0, 1.5, 20.0, 3.0));
    let l = m.limits(2).unwrap();
    assert_eq!((l.lower, l.upper, l.effort, l.velocity), (-0.1, 0.2, 50.0, 1.0));
    let l = m.limits(1).unwrap();
    assert_eq!((l.lower, l.upper), (f64::NEG_INFINITY, f64::INFINITY), "continuous joint");
}

#[test]
fn every_link_is_a_frame() {
    let m = Model::from_urdf_str(&small_tree("0 1 0"), Base::Fixed).unwrap();
    let mut data = Data::new(&m);
    for name in LINKS {
        assert!(m.frame_id(name).is_some(), "no frame {name}");
    }
    assert_eq!(m.frames().len(), LINKS.len());
    // Frames of merged links sit where their fixed joints put them. At q = 0: base -> a at
    // (0, 0.1, 0), a -> a1 at (0, 0, -0.4), a1 -> marker at (0, 0, -0.3); cover at (0.2, 0, 0)
    // turned 90 degrees about z.
    let q = [0.0; 3];
    let marker = frame_placement(&m, &mut data, &q, m.frame_id("marker").unwrap()).unwrap();
    assert!((marker.translation - Vector3::new(0.0, 0.1, -0.7)).norm() < EXACT);
    assert_eq!(m.frame(m.frame_id("marker").unwrap()).unwrap().parent, 2, "marker rides on a1's body");
    let cover = frame_placement(&m, &mut data, &q, m.frame_id("cover").unwrap()).unwrap();
    let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2);
    assert!((cover.rotation - rz.matrix()).norm() < EXACT);
    assert!((cover.translation - Vector3::new(0.2, 0.0, 0.0)).norm() < EXACT);
    // At q != 0 the marker turns with j_a (about y) and j_a1 (about x).
    let q = [0.3, -0.6, 0.05];
    let marker = frame_placement(&m, &mut data, &q, m.frame_id("marker").unwrap()).unwrap();
    let ry = Rotation3::from_axis_angle(&Vector3::y_axis(), 0.3);
    let rx = Rotation3::from_axis_angle(&Vector3::x_axis(), -0.6);
    let want = Vector3::new(0.0, 0.1, 0.0) + ry * (Vector3::new(0.0, 0.0, -0.4) + rx * Vector3::new(0.0, 0.0, -0.3));
    assert!((marker.translation - want).norm() < EXACT);
    let b = frame_placement(&m, &mut data, &q, m.frame_id("b").unwrap()).unwrap();
    assert!((b.translation - Vector3::new(0.05, -0.1, 0.0)).norm() < EXACT, "prismatic j_b");
}

/// The rotational inertia of point-less bodies `(mass, com, inertia about com)` combined about
/// their common centre of mass (parallel-axis theorem).
fn combine(parts: &[(f64, Vector3<f64>, Matrix3<f64>)]) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let mass: f64 = parts.iter().map(|p| p.0).sum();
    let com = parts.iter().map(|p| p.1 * p.0).sum::<Vector3<f64>>() / mass;
    let inertia = parts
        .iter()
        .map(|(m, c, i)| {
            let d = c - com;
            i + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * *m
        })
        .sum();
    (mass, com, inertia)
}

#[test]
fn fixed_links_are_merged() {
    let m = Model::from_urdf_str(&small_tree("0 1 0"), Base::Fixed).unwrap();
    let mut data = Data::new(&m);
    // Fixed base: base and cover are merged into the universe's body (index 0); the total
    // mass and the CoM are those of the moving bodies a, a1 and b.
    assert!((m.total_mass() - (1.5 + 0.7 + 0.5)).abs() < EXACT, "total mass {}", m.total_mass());
    let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2).into_inner();
    let (mass, com, inertia) = combine(&[
        (2.0, Vector3::new(0.0, 0.0, 0.1), Matrix3::from_diagonal(&Vector3::new(0.01, 0.02, 0.03))),
        (
            1.0,
            Vector3::new(0.2, 0.1, 0.0),
            rz * Matrix3::from_diagonal(&Vector3::new(0.004, 0.001, 0.004)) * rz.transpose(),
        ),
    ]);
    let body = m.inertia(0).unwrap();
    assert!((body.mass - mass).abs() < EXACT);
    assert!((body.com - com).norm() < EXACT, "{} vs {com}", body.com);
    assert!((body.inertia - inertia).norm() < EXACT, "{} vs {inertia}", body.inertia);
    // a1's inertial frame is rolled 90 degrees: its moments about y and z swap; the massless
    // marker adds nothing.
    let a1 = m.inertia(2).unwrap();
    assert!((a1.mass - 0.7).abs() < EXACT);
    assert!((a1.com - Vector3::new(0.0, 0.0, -0.1)).norm() < EXACT);
    assert!((a1.inertia - Matrix3::from_diagonal(&Vector3::new(0.01, 0.03, 0.02))).norm() < EXACT);
    // The CoM at q = 0: the moving links' CoMs in the world weighted by mass.
    let moving = [
        (1.5, Vector3::new(0.0, 0.1, -0.2)),
        (0.5, Vector3::new(0.05, -0.1, 0.0)),
        (0.7, Vector3::new(0.0, 0.1, -0.5)),
    ];
    let want = moving.iter().map(|(mm, c)| c * *mm).sum::<Vector3<f64>>() / 2.7;
    let got = center_of_mass(&m, &mut data, &[0.0; 3]).unwrap();
    assert!((got - want).norm() < EXACT, "{got} vs {want}");
    // With a floating base every link moves: all five masses count.
    let f = Model::from_urdf_str(&small_tree("0 1 0"), Base::Floating).unwrap();
    let all = [(2.0, Vector3::new(0.0, 0.0, 0.1)), (1.0, Vector3::new(0.2, 0.1, 0.0))];
    let want = (moving.iter().chain(all.iter()).map(|(mm, c)| c * *mm).sum::<Vector3<f64>>()) / 5.7;
    let got = center_of_mass(&f, &mut Data::new(&f), &[0.0; 9]).unwrap();
    assert!((f.total_mass() - 5.7).abs() < EXACT, "total mass {}", f.total_mass());
    assert!((got - want).norm() < EXACT, "{got} vs {want}");
}

#[test]
fn axes_are_normalised() {
    let long = Model::from_urdf_str(&small_tree("0 2 0"), Base::Fixed).unwrap();
    let unit = Model::from_urdf_str(&small_tree("0 1 0"), Base::Fixed).unwrap();
    assert_eq!(*long.joint(1).unwrap().axis(), Vector3::y());
    let (mut dl, mut du) = (Data::new(&long), Data::new(&unit));
    let q = [0.7, -0.4, 0.1];
    for name in LINKS {
        let a = frame_placement(&long, &mut dl, &q, long.frame_id(name).unwrap()).unwrap();
        let b = frame_placement(&unit, &mut du, &q, unit.frame_id(name).unwrap()).unwrap();
        assert!((a.rotation - b.rotation).norm() < EXACT && (a.translation - b.translation).norm() < EXACT, "{name}");
    }
    let (a, b) = (crba(&long, &mut dl, &q).unwrap().clone(), crba(&unit, &mut du, &q).unwrap().clone());
    assert!((a - b).amax() < EXACT);
    // An oblique axis is normalised too.
    let oblique = Model::from_urdf_str(&small_tree("3 0 4"), Base::Fixed).unwrap();
    assert!((oblique.joint(1).unwrap().axis() - Vector3::new(0.6, 0.0, 0.8)).norm() < EXACT);
}

#[test]
fn floating_base_adds_six_joints_first() {
    let m = Model::from_urdf_str(&small_tree("0 1 0"), Base::Floating).unwrap();
    assert!(m.has_floating_base());
    assert_eq!(m.nq(), 9);
    assert_eq!(m.nv(), 9);
    let names: Vec<&str> = m.joint_names().collect();
    assert_eq!(names[..6], FLOATING_BASE_JOINTS);
    assert_eq!(names[6..], ["j_a", "j_a1", "j_b"]);
    assert_eq!(m.parent(7), Some(6), "j_a hangs from the floating root body");
    assert_eq!(m.parent(9), Some(6), "j_b hangs from the floating root body");
    assert!((m.total_mass() - 5.7).abs() < EXACT);
    // The root link and its merged fixed link now ride on the base's last joint.
    assert!((m.inertia(6).unwrap().mass - 3.0).abs() < EXACT);
    assert_eq!(m.inertia(0).unwrap().mass, 0.0);
    // The base frame is at (x, y, z) turned by ZYX Euler angles.
    let mut data = Data::new(&m);
    let q = [0.1, -0.2, 0.9, 0.4, -0.3, 0.2, 0.0, 0.0, 0.0];
    let base = frame_placement(&m, &mut data, &q, m.frame_id("base").unwrap()).unwrap();
    let rot = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.4)
        * Rotation3::from_axis_angle(&Vector3::y_axis(), -0.3)
        * Rotation3::from_axis_angle(&Vector3::x_axis(), 0.2);
    assert!((base.rotation - rot.matrix()).norm() < EXACT);
    assert!((base.translation - Vector3::new(0.1, -0.2, 0.9)).norm() < EXACT);
}

// ---- The nominal exo-system ----------------------------------------------------------------

const NOMINAL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/urdf/exo_nominal.urdf");

#[test]
fn nominal_exo_urdf_loads() {
    let m = Model::from_urdf_file(NOMINAL, Base::Floating).expect("assets/urdf/exo_nominal.urdf loads");
    assert_eq!(m.nq(), 18);
    assert_eq!(m.nv(), 18);
    let mut order: Vec<String> = FLOATING_BASE_JOINTS.iter().map(|s| s.to_string()).collect();
    for side in ["l", "r"] {
        for j in ["hip_frontal", "hip_transverse", "hip_sagittal", "knee", "ankle_sagittal", "ankle_henke"] {
            order.push(format!("{side}_{j}"));
        }
    }
    assert_eq!(m.joint_names().collect::<Vec<_>>(), order);
    assert!((m.total_mass() - 147.4).abs() < 1e-9, "total mass {}", m.total_mass());
    for f in ["l_sole", "r_sole", "sitting_point", "torso_top", "imu"] {
        assert!(m.frame_id(f).is_some(), "no frame {f}");
    }
    // Its mass matrix is SPD at the zero pose.
    let mut data = Data::new(&m);
    let d = crba(&m, &mut data, &[0.0; 18]).unwrap().clone();
    assert!(d.cholesky().is_some());
}
