//! JSON numbers as the format writes them, non-finite tokens included.

use std::borrow::Cow;
use std::fmt;

use serde::de::{self, Deserializer, Unexpected, Visitor};
use serde::Deserialize;

// -- JSON -------------------------------------------------------------------------------

/// A JSON number, or one of the non-standard tokens `NaN`, `Infinity`, `-Infinity` (which a
/// careless JSON writer emits; [`quote_nonfinite`] turns them into strings first), so that a
/// non-finite value is reported as [`MotionError::NonFinite`] at its field.
#[derive(Debug, Clone, Copy)]
pub(super) struct Num(pub(super) f64);

impl<'de> Deserialize<'de> for Num {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Num;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a number")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Num, E> {
                Ok(Num(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Num, E> {
                Ok(Num(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Num, E> {
                Ok(Num(v as f64))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Num, E> {
                match v {
                    "NaN" => Ok(Num(f64::NAN)),
                    "Infinity" => Ok(Num(f64::INFINITY)),
                    "-Infinity" => Ok(Num(f64::NEG_INFINITY)),
                    _ => Err(E::invalid_value(Unexpected::Str(v), &self)),
                }
            }
        }
        d.deserialize_any(V)
    }
}

/// Quote the bare tokens `NaN`, `Infinity` and `-Infinity` outside JSON strings (no other
/// bare word of JSON starts with these letters), so the JSON parser accepts them as strings.
pub(super) fn quote_nonfinite(text: &str) -> Cow<'_, str> {
    if !text.contains("NaN") && !text.contains("Infinity") {
        return Cow::Borrowed(text);
    }
    let b = text.as_bytes();
    let mut out = String::with_capacity(text.len() + 16);
    let (mut i, mut start, mut in_string, mut escaped) = (0, 0, false, false);
    while let Some(&c) = b.get(i) {
        if in_string {
            if escaped {
                escaped = false;
            } else if c == b'\\' {
                escaped = true;
            } else if c == b'"' {
                in_string = false;
            }
            i += 1;
            continue;
        }
        if c == b'"' {
            in_string = true;
            i += 1;
            continue;
        }
        let rest = b.get(i..).unwrap_or_default();
        let token = ["NaN", "Infinity", "-Infinity"].into_iter().find(|t| rest.starts_with(t.as_bytes()));
        if let Some(t) = token {
            out.push_str(&text[start..i]);
            out.push('"');
            out.push_str(t);
            out.push('"');
            i += t.len();
            start = i;
            continue;
        }
        i += 1;
    }
    out.push_str(&text[start..]);
    Cow::Owned(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nonfinite_tokens_are_quoted_outside_strings_only() {
        let s = r#"{"a":[NaN,-Infinity,Infinity,1.5],"b":"NaN \" Infinity"}"#;
        assert_eq!(quote_nonfinite(s), r#"{"a":["NaN","-Infinity","Infinity",1.5],"b":"NaN \" Infinity"}"#);
        assert!(matches!(quote_nonfinite("[1,2]"), Cow::Borrowed(_)));
    }
}
