//! The Rust generator writes the committed models of the Table 1 users (assets/urdf/).
//!
//! The rule is generate.py's own for another CPU (its `text_differences`): the text between
//! numbers identical, every number within NUMBER_RTOL = 1e-11 relative (libm's cos, sin and pow
//! and the 12-digit rounding may move a last digit, nothing more). On the machine that wrote
//! the files the text is byte-identical; the test says which it found.

use exo_model::{table_urdf, Parameters};

const URDF_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/urdf");
const PARAMETERS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/model_parameters.json");
/// generate.py's NUMBER_RTOL and NUMBER_ATOL.
const NUMBER_RTOL: f64 = 1e-11;
const NUMBER_ATOL: f64 = 1e-15;

/// The end of generate.py's `_NUMBER` match at `i`, `[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?`.
fn number_at(b: &[u8], i: usize) -> Option<usize> {
    let digits = |mut j: usize| {
        while j < b.len() && b[j].is_ascii_digit() {
            j += 1;
        }
        j
    };
    let mut j = if matches!(b[i], b'+' | b'-') { i + 1 } else { i };
    let after = digits(j);
    if after > j {
        j = if after < b.len() && b[after] == b'.' { digits(after + 1) } else { after };
    } else if j + 1 < b.len() && b[j] == b'.' && b[j + 1].is_ascii_digit() {
        j = digits(j + 1);
    } else {
        return None;
    }
    if j < b.len() && matches!(b[j], b'e' | b'E') {
        let k = if j + 1 < b.len() && matches!(b[j + 1], b'+' | b'-') { j + 2 } else { j + 1 };
        if k < b.len() && b[k].is_ascii_digit() {
            j = digits(k);
        }
    }
    Some(j)
}

/// Splits a line into its text between numbers and its numbers.
fn words_and_numbers(line: &str) -> (Vec<String>, Vec<f64>) {
    let b = line.as_bytes();
    let (mut words, mut numbers, mut word) = (Vec::new(), Vec::new(), String::new());
    let mut i = 0;
    while i < b.len() {
        match number_at(b, i) {
            Some(j) => {
                words.push(std::mem::take(&mut word));
                numbers.push(line[i..j].parse().expect("a number"));
                i = j;
            }
            None => {
                word.push(b[i] as char);
                i += 1;
            }
        }
    }
    words.push(word);
    (words, numbers)
}

/// The lines where `new` differs from `old` beyond the tolerance.
fn text_differences(old: &str, new: &str) -> Vec<(usize, String, String)> {
    let (a, b): (Vec<&str>, Vec<&str>) = (old.lines().collect(), new.lines().collect());
    let mut out = Vec::new();
    for i in 0..a.len().max(b.len()) {
        let (x, y) = (a.get(i).copied().unwrap_or(""), b.get(i).copied().unwrap_or(""));
        if x == y {
            continue;
        }
        let ((wx, nx), (wy, ny)) = (words_and_numbers(x), words_and_numbers(y));
        let same = wx == wy
            && nx.len() == ny.len()
            && nx.iter().zip(&ny).all(|(p, q)| (p - q).abs() <= NUMBER_RTOL * p.abs().max(q.abs()) + NUMBER_ATOL);
        if !same {
            out.push((i + 1, x.to_string(), y.to_string()));
        }
    }
    out
}

#[test]
fn each_table_user_is_the_committed_file() {
    let p = Parameters::load(PARAMETERS).expect("the committed parameters");
    assert_eq!(p.table_users().len(), 4);
    for user in p.table_users() {
        let committed = std::fs::read_to_string(format!("{URDF_DIR}/{}.urdf", user.stem)).expect("committed URDF");
        let generated = table_urdf(&p, user).expect("a Table 1 user");
        let differences = text_differences(&committed, &generated);
        assert!(differences.is_empty(), "{}: {:?}", user.stem, &differences[..differences.len().min(5)]);
        let how = if generated == committed { "byte-identical" } else { "within NUMBER_RTOL" };
        eprintln!("{}.urdf: {how}", user.stem);
    }
}

#[test]
fn the_bundled_parameters_are_the_file() {
    let bundled = Parameters::bundled().expect("bundled");
    let loaded = Parameters::load(PARAMETERS).expect("loaded");
    assert_eq!(bundled.sole(), loaded.sole());
    let nominal = loaded.table_user("exo_nominal").expect("nominal");
    assert_eq!(table_urdf(&bundled, nominal).unwrap(), table_urdf(&loaded, nominal).unwrap());
}

#[test]
fn the_derived_sole_centre_is_limits_json() {
    let p = Parameters::bundled().expect("bundled");
    let limits = std::fs::read_to_string(format!("{URDF_DIR}/limits.json")).expect("limits.json");
    let doc: serde_json::Value = serde_json::from_str(&limits).expect("JSON");
    let sole = &doc["sole"];
    assert_eq!(sole["centre_ahead_of_ankle_m"].as_f64(), Some(p.sole().ahead));
    assert_eq!(sole["length_m"].as_f64(), Some(p.sole().length));
    assert_eq!(sole["width_m"].as_f64(), Some(p.sole().width));
}

#[test]
fn the_tolerance_rule_is_generate_pys() {
    assert!(text_differences("<a x=\"1.5 -2\"/>", "<a x=\"1.50000000000001 -2.0\"/>").is_empty());
    assert!(text_differences("<a x=\"0\"/>", "<a x=\"1e-17\"/>").is_empty());
    assert_eq!(text_differences("<a x=\"1.5\"/>", "<a x=\"1.5000001\"/>").len(), 1);
    assert_eq!(text_differences("<a x=\"1.5\"/>", "<b x=\"1.5\"/>").len(), 1);
    assert_eq!(text_differences("a\nb", "a"), vec![(2, "b".to_string(), String::new())]);
    assert_eq!(text_differences("<a x=\"1e-05\"/>", "<a x=\"1.00000000000001e-05\"/>").len(), 0);
    assert_eq!(text_differences("l_sole_fl 2", "l_sole_fl 3").len(), 1);
}
