//! Numbers as `assets/generate.py` prints them, so that both generators write the same text.
//!
//! Python's `repr(float)` is the shortest decimal that reads back to the same double (as
//! Rust's `{:e}`), laid out in positional notation unless the decimal exponent is below -4 or
//! above 15 (`1e-05`, `0.0001`, `1e+16`), with `.0` after an integer. The generator's `num`
//! first rounds to 12 significant digits (`float(f"{x:.12g}")`); both Python and Rust round
//! the exact binary value to nearest, ties to even. `general` is Python's `format(x, "g")`.

/// `num` of generate.py: the value rounded to 12 significant digits, in `repr`'s layout, with
/// no negative zero.
pub fn num(x: f64) -> String {
    if !x.is_finite() {
        return repr(x);
    }
    let rounded: f64 = format!("{x:.11e}").parse().unwrap_or(x);
    axis_num(rounded)
}

/// `axis_num` of generate.py: full precision (`repr`), no negative zero.
pub fn axis_num(x: f64) -> String {
    repr(if x == 0.0 { 0.0 } else { x })
}

/// Python's `repr` of a float.
pub fn repr(x: f64) -> String {
    if x.is_nan() {
        return "nan".to_string();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf" } else { "-inf" }.to_string();
    }
    let (negative, digits, exponent) = decimal_digits(&format!("{x:e}"));
    // The decimal point sits `point` digits after the first one (0.d1d2... x 10^point).
    let point = exponent + 1;
    let mut out = String::with_capacity(digits.len() + 8);
    if negative {
        out.push('-');
    }
    if point <= -4 || point > 16 {
        out.push_str(&digits[..1]);
        if digits.len() > 1 {
            out.push('.');
            out.push_str(&digits[1..]);
        }
        out.push_str(&exponent_suffix(exponent));
    } else if point <= 0 {
        out.push_str("0.");
        out.extend(std::iter::repeat_n('0', (-point) as usize));
        out.push_str(&digits);
    } else if point as usize >= digits.len() {
        out.push_str(&digits);
        out.extend(std::iter::repeat_n('0', point as usize - digits.len()));
        out.push_str(".0");
    } else {
        out.push_str(&digits[..point as usize]);
        out.push('.');
        out.push_str(&digits[point as usize..]);
    }
    out
}

/// Python's `format(x, "g")`: 6 significant digits, trailing zeros dropped, exponent notation
/// below 1e-4 and from 1e6 on.
pub fn general(x: f64) -> String {
    const PRECISION: i32 = 6;
    if !x.is_finite() {
        return repr(x);
    }
    let (_, _, exponent) = decimal_digits(&format!("{:.*e}", PRECISION as usize - 1, x));
    if (-4..PRECISION).contains(&exponent) {
        let fixed = format!("{:.*}", (PRECISION - 1 - exponent) as usize, x);
        if fixed.contains('.') {
            fixed.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            fixed
        }
    } else {
        let (negative, digits, exponent) = decimal_digits(&format!("{:.*e}", PRECISION as usize - 1, x));
        let digits = digits.trim_end_matches('0');
        let mut out = String::new();
        if negative {
            out.push('-');
        }
        out.push_str(&digits[..1]);
        if digits.len() > 1 {
            out.push('.');
            out.push_str(&digits[1..]);
        }
        out.push_str(&exponent_suffix(exponent));
        out
    }
}

/// Python's exponent: a sign and at least two digits.
fn exponent_suffix(exponent: i32) -> String {
    format!("e{}{:02}", if exponent < 0 { '-' } else { '+' }, exponent.abs())
}

/// Splits Rust's `{:e}` text (`-1.2345e-5`) into (negative, `12345`, -5).
fn decimal_digits(text: &str) -> (bool, String, i32) {
    let (negative, text) = match text.strip_prefix('-') {
        Some(rest) => (true, rest),
        None => (false, text),
    };
    let (mantissa, exponent) = text.split_once('e').unwrap_or((text, "0"));
    let digits: String = mantissa.chars().filter(|c| *c != '.').collect();
    (negative, digits, exponent.parse().unwrap_or(0))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each pair: a value and Python 3.11's `repr` of it.
    #[test]
    fn repr_is_pythons() {
        for (x, python) in [
            (0.0, "0.0"),
            (-0.0, "-0.0"),
            (1.0, "1.0"),
            (30.0, "30.0"),
            (-0.5, "-0.5"),
            (0.1, "0.1"),
            (0.0001, "0.0001"),
            (0.00012, "0.00012"),
            (1e-5, "1e-05"),
            (-1e-7, "-1e-07"),
            (1.5e-7, "1.5e-07"),
            (1e16, "1e+16"),
            (1.5e16, "1.5e+16"),
            (1234567890123456.0, "1234567890123456.0"),
            (0.7880107536067219, "0.7880107536067219"),
            (6.103515625e-05, "6.103515625e-05"),
            (1e22, "1e+22"),
            (123.456, "123.456"),
        ] {
            assert_eq!(repr(x), python, "{x:e}");
        }
    }

    /// Each pair: a value and generate.py's `num` of it (Python 3.11).
    #[test]
    fn num_rounds_to_12_digits_like_python() {
        for (x, python) in [
            (0.13333333333333333, "0.133333333333"),
            (1.0876666666666668, "1.08766666667"),
            (-0.0, "0.0"),
            (0.42385, "0.42385"),
            (2.0 / 3.0 * 1e-6, "6.66666666667e-07"),
            (0.00006103515625 * 3.0, "0.00018310546875"),
            (1.0000000000005, "1.0"),
            (2.0f64.powi(-14), "6.103515625e-05"),
        ] {
            assert_eq!(num(x), python, "{x:e}");
        }
    }

    /// Python's `format(x, "g")`.
    #[test]
    fn general_is_pythons_g() {
        for (x, python) in [
            (54.0, "54"),
            (1.62, "1.62"),
            (62.34567, "62.3457"),
            (1.8, "1.8"),
            (1e-5, "1e-05"),
            (123456789.0, "1.23457e+08"),
            (100000.0, "100000"),
            (1000000.0, "1e+06"),
            (0.0001, "0.0001"),
            (-2.5, "-2.5"),
        ] {
            assert_eq!(general(x), python, "{x:e}");
        }
    }
}
