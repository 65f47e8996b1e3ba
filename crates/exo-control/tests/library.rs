//! The motion library's reader and the blend of neighbouring cells: the blend's arithmetic on
//! the example motion, the committed library's selections, and bad indices' typed errors.

use std::fs;
use std::path::{Path, PathBuf};

use exo_control::blend::{blend, check_blendable};
use exo_control::library::{Library, LibraryError, EDGE_M};
use exo_control::Motion;
use serde_json::Value;

fn example() -> Motion {
    Motion::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/example_motion.mcap")).expect("example motion")
}

fn committed() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../trajectories/library")
}

fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("library").join(name);
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).expect("temporary directory");
    dir
}

/// `a` moved: every knot's q by `dq`, durations by `scale`, the chair by `dh`, the Bezier
/// coefficients by `dc`.
fn moved(a: &Motion, dq: f64, scale: f64, dh: f64, dc: f64) -> Motion {
    let mut b = a.clone();
    b.meta.chair_height_m += dh;
    b.meta.chair_point_m[2] += dh;
    let mut t = 0.0;
    for d in &mut b.domains {
        d.duration *= scale;
        d.t_start = t;
        t += d.duration;
        for k in &mut d.knots {
            k.q.iter_mut().for_each(|x| *x += dq);
            k.u.iter_mut().for_each(|x| *x += 10.0 * dq);
        }
        d.bezier.coefficients.iter_mut().flatten().for_each(|c| *c += dc);
        d.bezier.fit_error.iter_mut().for_each(|e| *e *= 2.0);
    }
    b
}

#[test]
fn a_blend_is_linear_in_every_tracked_number_and_keeps_the_structure() {
    let a = example();
    let b = moved(&a, 0.1, 1.2, 0.05, 1.0);
    for w in [0.0, 0.25, 1.0] {
        let m = blend(&a, &b, w).expect("blendable");
        assert!((m.meta.chair_height_m - (a.meta.chair_height_m + 0.05 * w)).abs() < 1e-15);
        assert!((m.meta.chair_point_m[2] - (a.meta.chair_point_m[2] + 0.05 * w)).abs() < 1e-15);
        let mut t_start = 0.0;
        for ((d, da), db) in m.domains.iter().zip(&a.domains).zip(&b.domains) {
            assert_eq!(d.name, da.name);
            assert!((d.duration - da.duration * (1.0 + 0.2 * w)).abs() < 1e-12);
            assert!((d.t_start - t_start).abs() < 1e-12 && (d.bezier.t_start - t_start).abs() < 1e-12);
            let n = d.knots.len();
            for (k, (kn, ka)) in d.knots.iter().zip(&da.knots).enumerate() {
                assert!((kn.t - (t_start + d.duration * k as f64 / (n - 1) as f64)).abs() < 1e-12);
                assert!((kn.q[7] - (ka.q[7] + 0.1 * w)).abs() < 1e-12);
                assert!((kn.u[3] - (ka.u[3] + w)).abs() < 1e-12);
                assert_eq!(kn.wrench.len(), ka.wrench.len());
            }
            let (c, ca) = (&d.bezier.coefficients[0][2], &da.bezier.coefficients[0][2]);
            assert!((c - (ca + w)).abs() < 1e-12);
            assert_eq!(d.bezier.fit_error, db.bezier.fit_error, "the larger fit error");
            assert_eq!(d.virtual_constraints, da.virtual_constraints);
            t_start += d.duration;
        }
    }
}

#[test]
fn motions_with_other_outputs_or_knots_do_not_blend() {
    let a = example();
    let mut b = a.clone();
    b.domains[1].virtual_constraints.h0[0][7] += 1e-9;
    let err = check_blendable(&a, &b).expect_err("another H0");
    assert!(err.to_string().contains("domain standing's H0"), "{err}");
    let mut c = a.clone();
    c.domains[0].knots.pop();
    assert!(blend(&a, &c, 0.5).expect_err("fewer knots").to_string().contains("knot count"));
    let mut d = a.clone();
    d.meta.urdf.sha256 = "0".repeat(64);
    assert!(blend(&a, &d, 0.5).expect_err("another model").to_string().contains("model file"));
}

#[test]
fn the_committed_library_has_every_grid_cell_and_serves_the_heights_between() {
    let lib = Library::load(committed()).expect("the committed library");
    assert_eq!(lib.heights(), &[0.45, 0.50, 0.55, 0.60, 0.65, 0.70, 0.75]);
    let on = lib.select("chair-to-stand", "nominal", 0.60).expect("a grid cell");
    assert_eq!(on.cells.len(), 1);
    assert_eq!(on.cells[0].weight, 1.0);
    assert_eq!(on.motion.meta.chair_height_m, 0.60);
    let mid = lib.select("chair-to-stand", "nominal", 0.625).expect("between two cells");
    assert_eq!(mid.cells.iter().map(|c| c.chair_height_m).collect::<Vec<_>>(), vec![0.60, 0.65]);
    assert!(mid.cells.iter().all(|c| (c.weight - 0.5).abs() < 1e-12));
    assert!((mid.motion.meta.chair_height_m - 0.625).abs() < 1e-12);
    let hi = lib.select("chair-to-stand", "nominal", 0.65).expect("a grid cell");
    let (c, c0, c1) = (
        mid.motion.domains[1].bezier.coefficients[0][3],
        on.motion.domains[1].bezier.coefficients[0][3],
        hi.motion.domains[1].bezier.coefficients[0][3],
    );
    assert!((c - 0.5 * (c0 + c1)).abs() < 1e-12);
    let (lo_end, hi_end) = lib.range("chair-to-stand", "nominal").expect("solved cells");
    let edge = lib.select("chair-to-stand", "nominal", hi_end + 0.5 * EDGE_M).expect("within the edge");
    assert_eq!(edge.cells[0].chair_height_m, hi_end);
    for h in [lo_end - 2.0 * EDGE_M, hi_end + 2.0 * EDGE_M, f64::NAN] {
        let err = lib.select("chair-to-stand", "nominal", h).expect_err("outside");
        assert!(matches!(err, LibraryError::OutsideRange { .. }), "{err}");
    }
    assert!(matches!(lib.select("chair-to-stand", "user9", 0.6), Err(LibraryError::NoCells { .. })));
}

/// A copy of the committed index and the nominal chair-to-stand cells, edited by `edit`.
fn edited(name: &str, edit: impl FnOnce(&mut Value)) -> PathBuf {
    let dir = tmp(name);
    let mut index: Value =
        serde_json::from_str(&fs::read_to_string(committed().join("index.json")).expect("index")).expect("json");
    if let Some(cells) = index["cells"].as_array_mut() {
        cells.retain(|c| c["motion"] == "chair-to-stand" && c["user"] == "nominal");
        for c in cells.iter() {
            let file = c["file"].as_str().expect("file");
            fs::create_dir_all(dir.join(file).parent().expect("parent")).expect("dir");
            fs::copy(committed().join(file), dir.join(file)).expect("copy");
        }
    }
    edit(&mut index);
    fs::write(dir.join("index.json"), serde_json::to_string(&index).expect("json")).expect("write");
    dir
}

fn cell_at(index: &mut Value, h: f64) -> &mut Value {
    index["cells"].as_array_mut().expect("cells").iter_mut().find(|c| c["chair_height_m"] == h).expect("cell")
}

#[test]
fn a_failed_cell_leaves_a_hole_the_nearest_cell_covers_only_nearby() {
    let dir = edited("hole", |index| {
        cell_at(index, 0.65)["status"] = "failed".into();
    });
    let lib = Library::load(&dir).expect("library");
    let near = lib.select("chair-to-stand", "nominal", 0.62).expect("nearest");
    assert_eq!(near.cells.len(), 1);
    assert_eq!(near.cells[0].chair_height_m, 0.60);
    let err = lib.select("chair-to-stand", "nominal", 0.645).expect_err("too far from both");
    assert!(matches!(err, LibraryError::Gap { .. }), "{err}");
    assert!(err.to_string().contains("failed cell"), "{err}");
}

#[test]
fn bad_indices_and_changed_cells_give_typed_errors_naming_the_field_or_file() {
    let dir = edited("height", |index| cell_at(index, 0.6)["chair_height_m"] = (-1.0).into());
    let err = Library::load(&dir).expect_err("a negative height").to_string();
    assert!(err.contains("cells[") && err.contains("chair_height_m"), "{err}");

    let dir = edited("status", |index| cell_at(index, 0.6)["status"] = "maybe".into());
    assert!(Library::load(&dir).expect_err("unknown status").to_string().contains("status"));

    let dir = edited("escape", |index| cell_at(index, 0.6)["file"] = "../../x.mcap".into());
    assert!(Library::load(&dir).expect_err("outside the library").to_string().contains("not inside the library"));

    let dir = edited("version", |index| index["format_version"] = 99.into());
    assert!(Library::load(&dir).expect_err("another format").to_string().contains("format_version"));

    let dir = edited("type", |index| index["cells"][0]["chair_height_m"] = "high".into());
    let err = Library::load(&dir).expect_err("a string height").to_string();
    assert!(err.contains("cells[0].chair_height_m"), "{err}");

    let dir = edited("hash", |index| cell_at(index, 0.6)["sha256"] = "0".repeat(64).into());
    let lib = Library::load(&dir).expect("the index itself is fine");
    let err = lib.select("chair-to-stand", "nominal", 0.6).expect_err("changed file");
    assert!(matches!(err, LibraryError::Changed { .. }), "{err}");

    let dir = edited("moved", |index| {
        let a = cell_at(index, 0.6)["file"].clone();
        cell_at(index, 0.65)["file"] = a.clone();
        cell_at(index, 0.65)["sha256"] = cell_at(index, 0.6)["sha256"].clone();
    });
    let err = Library::load(&dir).expect("index").select("chair-to-stand", "nominal", 0.65).expect_err("wrong cell");
    assert!(matches!(err, LibraryError::Inconsistent { .. }), "{err}");

    let err = Library::load(tmp("empty")).expect_err("no index");
    assert!(matches!(err, LibraryError::Io { .. }), "{err}");
}
