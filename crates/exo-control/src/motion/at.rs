//! [`At`]: where a message is in a file; builds the errors naming it, and reads its numbers.

use std::path::Path;

use serde::de::DeserializeOwned;

use super::error::MotionError;
use super::format::TIME_TOL;
use super::json::{quote_nonfinite, Num};

// -- checks -----------------------------------------------------------------------------

/// Where a message is; builds the errors that name it.
pub(super) struct At<'a> {
    pub(super) file: &'a Path,
    pub(super) channel: &'a str,
    pub(super) index: usize,
}

impl At<'_> {
    pub(super) fn invalid(&self, field: impl Into<String>, reason: impl Into<String>) -> MotionError {
        MotionError::Invalid {
            file: self.file.to_path_buf(),
            channel: self.channel.to_string(),
            index: self.index,
            field: field.into(),
            reason: reason.into(),
        }
    }

    pub(super) fn length(&self, field: impl Into<String>, expected: usize, found: usize) -> MotionError {
        MotionError::Length {
            file: self.file.to_path_buf(),
            channel: self.channel.to_string(),
            index: self.index,
            field: field.into(),
            expected,
            found,
        }
    }

    pub(super) fn parse<T: DeserializeOwned>(&self, data: &[u8]) -> Result<T, MotionError> {
        let json = |field: String, reason: String| MotionError::Json {
            file: self.file.to_path_buf(),
            channel: self.channel.to_string(),
            index: self.index,
            field,
            reason,
        };
        let text = std::str::from_utf8(data).map_err(|e| json(String::new(), format!("not UTF-8: {e}")))?;
        let text = quote_nonfinite(text);
        let mut de = serde_json::Deserializer::from_str(&text);
        let value: T = serde_path_to_error::deserialize(&mut de).map_err(|e| {
            let path = e.path().to_string();
            let mut path = if path == "." { String::new() } else { path };
            let reason = e.into_inner().to_string();
            // serde names a missing field in its message, at the path of the object holding it.
            if let Some(name) = reason.strip_prefix("missing field `").and_then(|r| r.split('`').next()) {
                path = if path.is_empty() { name.to_string() } else { format!("{path}.{name}") };
            }
            json(path, reason)
        })?;
        de.end().map_err(|e| json(String::new(), e.to_string()))?;
        Ok(value)
    }

    pub(super) fn number(&self, x: Num, field: &str) -> Result<f64, MotionError> {
        if !x.0.is_finite() {
            return Err(MotionError::NonFinite {
                file: self.file.to_path_buf(),
                channel: self.channel.to_string(),
                index: self.index,
                field: field.to_string(),
                value: x.0,
            });
        }
        Ok(x.0)
    }

    pub(super) fn positive(&self, x: Num, field: &str) -> Result<f64, MotionError> {
        let v = self.number(x, field)?;
        if v <= 0.0 {
            return Err(self.invalid(field, format!("must be > 0, found {v}")));
        }
        Ok(v)
    }

    pub(super) fn nonnegative(&self, x: Num, field: &str) -> Result<f64, MotionError> {
        let v = self.number(x, field)?;
        if v < 0.0 {
            return Err(self.invalid(field, format!("must be >= 0, found {v}")));
        }
        Ok(v)
    }

    pub(super) fn vector(&self, xs: &[Num], field: &str) -> Result<Vec<f64>, MotionError> {
        xs.iter().enumerate().map(|(i, &x)| self.number(x, &format!("{field}[{i}]"))).collect()
    }

    pub(super) fn array<const N: usize>(&self, xs: &[Num], field: &str) -> Result<[f64; N], MotionError> {
        if xs.len() != N {
            return Err(self.length(field, N, xs.len()));
        }
        let mut out = [0.0; N];
        for (i, (o, &x)) in out.iter_mut().zip(xs).enumerate() {
            *o = self.number(x, &format!("{field}[{i}]"))?;
        }
        Ok(out)
    }

    pub(super) fn names(&self, names: &[String], field: &str) -> Result<(), MotionError> {
        if names.is_empty() {
            return Err(self.invalid(field, "empty"));
        }
        for (i, n) in names.iter().enumerate() {
            if n.is_empty() {
                return Err(self.invalid(format!("{field}[{i}]"), "empty"));
            }
            if names.iter().take(i).any(|m| m == n) {
                return Err(self.invalid(format!("{field}[{i}]"), format!("duplicate name `{n}`")));
            }
        }
        Ok(())
    }

    pub(super) fn close(&self, a: f64, b: f64, field: &str, what: &str) -> Result<(), MotionError> {
        if (a - b).abs() > TIME_TOL * 1f64.max(a.abs()).max(b.abs()) {
            return Err(self.invalid(field, format!("{a} does not match {what} {b}")));
        }
        Ok(())
    }

    pub(super) fn nonempty(&self, s: &str, field: &str) -> Result<(), MotionError> {
        if s.is_empty() {
            return Err(self.invalid(field, "empty"));
        }
        Ok(())
    }
}

pub(super) fn to_usize(x: u64) -> usize {
    usize::try_from(x).unwrap_or(usize::MAX)
}

pub(super) fn domain_name_ok(name: &str) -> bool {
    let mut chars = name.chars();
    matches!(chars.next(), Some('a'..='z')) && chars.all(|c| matches!(c, 'a'..='z' | '0'..='9' | '_'))
}
