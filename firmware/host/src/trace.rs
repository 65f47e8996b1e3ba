//! The trace from the raw sensor frames run.mcap records (`/sensors/raw`, one JSON message a
//! tick, in tick order), given as JSON lines: one message's JSON a line, as scripts/pil
//! extracts them. JSON has no NaN: a `null` in a reading is a NaN (serde_json writes a NaN as
//! `null`), and a `null` seat force is no seat sensor.

use exo_pil::exo_control::sensing::RawFrame;
use exo_pil::record::TickInput;
use serde_json::Value;

/// What is wrong with a line.
#[derive(Debug)]
pub struct TraceError {
    /// The line, from 1.
    pub line: usize,
    /// The field.
    pub field: &'static str,
    /// What is wrong.
    pub what: String,
}

impl std::fmt::Display for TraceError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "line {}: {}: {}", self.line, self.field, self.what)
    }
}

/// One number (a `null` is a NaN).
fn number(v: &Value) -> Option<f64> {
    match v {
        Value::Null => Some(f64::NAN),
        v => v.as_f64(),
    }
}

/// A field's array of exactly N numbers.
fn numbers<const N: usize>(v: &Value) -> Option<[f64; N]> {
    let a = v.as_array().filter(|a| a.len() == N)?;
    let mut out = [0.0; N];
    for (o, x) in out.iter_mut().zip(a) {
        *o = number(x)?;
    }
    Some(out)
}

/// The tick of one message.
fn tick(m: &Value, line: usize) -> Result<TickInput, TraceError> {
    let bad = |field: &'static str, what: &str| TraceError { line, field, what: what.to_string() };
    let get = |field: &'static str| m.get(field).ok_or_else(|| bad(field, "missing"));
    let scalar = |field: &'static str| number(get(field)?).ok_or_else(|| bad(field, "not a number"));
    let t = scalar("t")?;
    let stamp = scalar("stamp")?;
    let arr12 = |field: &'static str| numbers::<12>(get(field)?).ok_or_else(|| bad(field, "not 12 numbers"));
    let arr3 = |field: &'static str| numbers::<3>(get(field)?).ok_or_else(|| bad(field, "not 3 numbers"));
    let joints = arr12("joints")?;
    let joint_rates = arr12("joint_rates")?;
    let imu_angles = arr3("imu_angles")?;
    let imu_rates = arr3("imu_rates")?;
    let feet =
        get("foot_forces")?.as_array().filter(|a| a.len() == 2).ok_or_else(|| bad("foot_forces", "not 2 feet"))?;
    let foot = |f: &Value| numbers::<4>(f).ok_or_else(|| bad("foot_forces", "a foot not of 4 numbers"));
    let foot_forces = [foot(&feet[0])?, foot(&feet[1])?];
    let seat_force = match get("seat_force")? {
        Value::Null => None,
        v => Some(v.as_f64().ok_or_else(|| bad("seat_force", "not a number or null"))?),
    };
    Ok(TickInput { t, raw: RawFrame { joints, joint_rates, imu_angles, imu_rates, foot_forces, seat_force, stamp } })
}

/// Every line's tick, in order.
pub fn from_json_lines(text: &str) -> Result<Vec<TickInput>, TraceError> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let m: Value = serde_json::from_str(line).map_err(|e| TraceError {
            line: i + 1,
            field: "message",
            what: e.to_string(),
        })?;
        out.push(tick(&m, i + 1)?);
    }
    Ok(out)
}

/// The simulator's commanded torques, one `/joint_states` message a line (its `effort`).
pub fn efforts_from_json_lines(text: &str) -> Result<Vec<[f64; 12]>, TraceError> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let bad = |what: String| TraceError { line: i + 1, field: "effort", what };
        let m: Value = serde_json::from_str(line).map_err(|e| bad(e.to_string()))?;
        out.push(m.get("effort").and_then(numbers::<12>).ok_or_else(|| bad("not 12 numbers".to_string()))?);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const LINE: &str = r#"{"t":0.001,"stamp":0.001,"joints":[0.1,0.2,0.3,0.4,0.5,0.6,0.7,0.8,0.9,1.0,1.1,1.2],"joint_rates":[0,0,0,0,0,0,0,0,0,0,0,-1e-300],"imu_angles":[0.0,0.10000000000000002,0.0],"imu_rates":[0,0,0],"foot_forces":[[1,2,3,4],[5,6,null,8]],"seat_force":null}"#;

    #[test]
    fn a_message_reads_exactly() {
        let ticks = from_json_lines(&format!("{LINE}\n\n{LINE}\n")).expect("trace");
        assert_eq!(ticks.len(), 2);
        let r = ticks[0].raw;
        assert_eq!(r.imu_angles[1].to_bits(), 0.10000000000000002f64.to_bits());
        assert_eq!(r.joint_rates[11], -1e-300);
        assert!(r.foot_forces[1][2].is_nan());
        assert_eq!(r.seat_force, None);
    }

    #[test]
    fn a_short_field_is_named() {
        let e = from_json_lines(&LINE.replace("[0,0,0],\"foot", "[0,0],\"foot")).expect_err("short");
        assert_eq!((e.line, e.field), (1, "imu_rates"));
        let e = from_json_lines(&format!("{LINE}\n{{\"t\":1}}")).expect_err("missing");
        assert_eq!((e.line, e.field), (2, "stamp"));
    }
}
