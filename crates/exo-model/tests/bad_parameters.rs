//! Bad parameter files are refused with an error naming the file and the field.

use exo_model::{Parameters, ParametersError};
use serde_json::{json, Value};

const PARAMETERS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/model_parameters.json");

fn good() -> Value {
    serde_json::from_str(&std::fs::read_to_string(PARAMETERS).unwrap()).unwrap()
}

/// The committed file with the value at JSON pointer `pointer` replaced by `value` (or
/// removed when `value` is `None`), parsed as file `bad.json`.
fn with(pointer: &str, value: Option<Value>) -> Result<Parameters, ParametersError> {
    let mut doc = good();
    let (parent, key) = pointer.rsplit_once('/').unwrap();
    match (doc.pointer_mut(parent).unwrap(), value) {
        (Value::Object(map), Some(v)) => drop(map.insert(key.to_string(), v)),
        (Value::Object(map), None) => drop(map.remove(key).expect("the field exists")),
        (Value::Array(items), Some(v)) => items[key.parse::<usize>().unwrap()] = v,
        _ => panic!("{pointer}"),
    }
    Parameters::from_json(&doc.to_string(), "bad.json")
}

fn refused_value(pointer: &str, value: Value, field: &str) {
    match with(pointer, Some(value.clone())) {
        Err(ParametersError::Value { path, field: named, .. }) => {
            assert_eq!((path.as_str(), named.as_str()), ("bad.json", field), "{pointer} = {value}");
        }
        other => panic!("{pointer} = {value}: {other:?}"),
    }
}

fn refused_layout(pointer: &str, value: Option<Value>, field: &str, says: &str) {
    match with(pointer, value) {
        Err(e @ ParametersError::Layout { .. }) => {
            let text = e.to_string();
            assert!(text.contains("bad.json") && text.contains(&format!("`{field}`")) && text.contains(says), "{text}");
        }
        other => panic!("{pointer}: {other:?}"),
    }
}

#[test]
fn the_committed_file_is_good() {
    let p = Parameters::load(PARAMETERS).unwrap();
    assert_eq!(p.sole().ahead, -0.028);
}

#[test]
fn out_of_range_values_name_their_field() {
    refused_value("/exo/thigh/motor/mass_kg", json!(-3.5), "exo.thigh.motor.mass_kg");
    refused_value("/users/table/2/height_m", json!(5.0), "users.table[2].height_m");
    refused_value(
        "/users/table/0",
        json!({"stem": "exo_user1", "title": "User 1", "mass_kg": -54.0, "height_m": 1.62}),
        "users.table[0].mass_kg",
    );
    refused_value("/geometry/thigh_ratio", json!(1.5), "geometry.thigh_ratio");
    refused_value("/geometry/hip_half_width_m", json!(0.0), "geometry.hip_half_width_m");
    refused_value("/de_leva/segments/hand/r_sagittal", json!(-0.6), "de_leva.segments.hand.r_sagittal");
    refused_value("/joints/leg/3/opt_upper_deg", json!(1.0), "joints.leg[3].opt_upper_deg");
    refused_value("/joints/leg/0/axis_left", json!({"xyz": [1.0, 1.0, 0.0]}), "joints.leg[0].axis_left.xyz");
    refused_value("/sole/centre_under_user", json!("exo_user9"), "sole.centre_under_user");
    refused_value("/exo/torso/back_unit/material", json!("gold"), "exo.torso.back_unit.material");
    refused_value("/users/plausible_height_m", json!([2.0, 1.0]), "users.plausible_height_m");
}

#[test]
fn sums_that_must_hold_name_their_field() {
    // The exo's solids sum to 74.4 kg, de Leva's fractions to 1.
    refused_value("/exo/mass_kg", json!(75.0), "exo.mass_kg");
    refused_value("/de_leva/segments/head/mass_fraction", json!(0.07), "de_leva.segments");
    // The generator places the knee at the thigh's length: the leg's order is fixed.
    refused_value("/joints/leg/3/name", json!("elbow"), "joints.leg[3].name");
}

#[test]
fn layout_errors_name_their_field() {
    refused_layout("/de_leva/segments/hand/r_sagittal", None, "de_leva.segments.hand", "missing field `r_sagittal`");
    refused_layout("/exo/torso/battery", Some(json!(1.0)), "exo.torso.battery", "unknown field `battery`");
    refused_layout("/geometry/thigh_ratio", Some(json!("0.245")), "geometry.thigh_ratio", "expected f64");
    refused_layout("/exo/thigh/motor/axis", Some(json!("w")), "exo.thigh.motor.axis", "unknown variant `w`");
    refused_layout("/sole/centre_iterations", Some(json!(-1)), "sole.centre_iterations", "");
}

#[test]
fn a_number_too_large_for_a_double_is_refused() {
    let text = std::fs::read_to_string(PARAMETERS).unwrap().replace("\"thigh_ratio\": 0.245", "\"thigh_ratio\": 1e999");
    let err = Parameters::from_json(&text, "bad.json").unwrap_err().to_string();
    assert!(err.contains("bad.json") && err.contains("geometry.thigh_ratio"), "{err}");
}

#[test]
fn other_versions_and_missing_files_are_refused() {
    assert!(matches!(with("/format_version", Some(json!(2))), Err(ParametersError::FormatVersion { found: 2, .. })));
    let err = Parameters::load("no/such/model_parameters.json").unwrap_err().to_string();
    assert!(err.contains("no/such/model_parameters.json"), "{err}");
    let err = Parameters::from_json("{\"format_version\": 1} trailing", "bad.json").unwrap_err().to_string();
    assert!(err.contains("bad.json"), "{err}");
}
