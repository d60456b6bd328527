//! The one error shape that crosses the API and the CLI: which input field was wrong, and how.

use serde::Serialize;

/// A user-facing validation error: `field` is the dotted path of the offending input
/// (e.g. `wheel.points_mm[3]`, `y_step_mm`), `message` says what was wrong with it.
#[derive(Debug, Clone, PartialEq, Serialize, thiserror::Error)]
#[error("{field}: {message}")]
pub struct FieldError {
    /// Dotted path of the input field at fault.
    pub field: String,
    /// What was wrong, in words a user can act on.
    pub message: String,
}

impl FieldError {
    /// Build an error for `field` with `message`.
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            message: message.into(),
        }
    }

    /// Prefix the field path with `parent` (e.g. `wheel` + `points_mm[3]` → `wheel.points_mm[3]`).
    pub fn within(mut self, parent: &str) -> Self {
        self.field = if self.field.is_empty() {
            parent.to_string()
        } else if self.field.starts_with('[') {
            format!("{parent}{}", self.field)
        } else {
            format!("{parent}.{}", self.field)
        };
        self
    }
}

/// A serde error at serde_path_to_error's `path` as a [`FieldError`] naming the field: the
/// path itself, or for a missing field (serde names it in the message, at its parent's path)
/// the path of the missing field (`vehicle.params.mass_kg`); the root is the empty field.
pub fn serde_field_error(path: &serde_path_to_error::Path, e: &serde_json::Error) -> FieldError {
    let path = path.to_string();
    let parent = if path == "." { "" } else { path.as_str() };
    let message = e.to_string();
    let missing = message
        .strip_prefix("missing field `")
        .and_then(|rest| rest.split_once('`'))
        .map(|(name, _)| name);
    let field = match missing {
        Some(name) if parent.is_empty() => name.to_string(),
        Some(name) => format!("{parent}.{name}"),
        None => parent.to_string(),
    };
    FieldError::new(field, message)
}

/// A number as a person writes it in a message: the shortest digits that read back as the
/// same `f64`, in plain decimals between 1e-3 and 1e6 (`0.005`, `52`, `1435.5`) and with an
/// exponent outside (`1e9`, `2.5e-7`, `2.2250738585072014e-308`), never hundreds of zeros as
/// `f64`'s `Display` prints them. Every number of a [`FieldError`] message goes through it.
///
/// ```
/// use railwear::error::Num;
/// assert_eq!(Num(1e9).to_string(), "1e9");
/// assert_eq!(Num(0.005).to_string(), "0.005");
/// assert_eq!(Num(f64::MIN_POSITIVE).to_string(), "2.2250738585072014e-308");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v = self.0;
        let a = v.abs();
        if !v.is_finite() || v == 0.0 || (1e-3..1e6).contains(&a) {
            // `Display` of 0.0 is `0` and of -0.0 `-0`: print both as `0`.
            if v == 0.0 {
                f.write_str("0")
            } else {
                write!(f, "{v}")
            }
        } else {
            write!(f, "{v:e}")
        }
    }
}

/// Check that `value` is finite and inside `[min, max]`; the error names `field` and the unit,
/// with the numbers written by [`Num`].
#[inline]
pub fn check_range(field: &str, value: f64, min: f64, max: f64, unit: &str) -> Result<f64, FieldError> {
    if value.is_finite() && !(value < min || value > max) {
        Ok(value)
    } else {
        Err(range_error(field, value, min, max, unit))
    }
}

/// The error of [`check_range`], out of its hot path.
#[cold]
#[inline(never)]
fn range_error(field: &str, value: f64, min: f64, max: f64, unit: &str) -> FieldError {
    if !value.is_finite() {
        return FieldError::new(field, format!("must be a finite number, got {}", Num(value)));
    }
    let unit = if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    };
    FieldError::new(
        field,
        format!(
            "must be between {} and {}{unit}, got {}",
            Num(min),
            Num(max),
            Num(value)
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_as_a_person_writes_them() {
        for (v, s) in [
            (0.0, "0"),
            (-0.0, "0"),
            (52.0, "52"),
            (1435.5, "1435.5"),
            (0.005, "0.005"),
            (0.001, "0.001"),
            (999_999.0, "999999"),
            (1e6, "1e6"),
            (1e9, "1e9"),
            (-2.5e-7, "-2.5e-7"),
            (1e-300, "1e-300"),
            (f64::MIN_POSITIVE, "2.2250738585072014e-308"),
            (f64::INFINITY, "inf"),
        ] {
            assert_eq!(Num(v).to_string(), s, "{v:?}");
            // What it prints reads back as the same number.
            if v.is_finite() {
                assert_eq!(s.parse::<f64>().unwrap(), v, "{s}");
            }
        }
    }

    #[test]
    fn a_missing_field_is_named_by_its_own_path() {
        #[derive(Debug, serde::Deserialize)]
        #[allow(dead_code)]
        struct Inner {
            mass_kg: f64,
        }
        #[derive(Debug, serde::Deserialize)]
        #[allow(dead_code)]
        struct Outer {
            a: Vec<Inner>,
            b: u32,
        }
        let field = |json: &str| {
            let de = &mut serde_json::Deserializer::from_str(json);
            let e = serde_path_to_error::deserialize::<_, Outer>(de).unwrap_err();
            serde_field_error(e.path(), e.inner())
        };
        let e = field(r#"{"a": [{"mass_kg": 1}, {}], "b": 1}"#);
        assert_eq!(e.field, "a[1].mass_kg");
        assert!(e.message.starts_with("missing field `mass_kg`"), "{e}");
        assert_eq!(field(r#"{"a": []}"#).field, "b");
        assert_eq!(field(r#"{"a": [], "b": -1}"#).field, "b");
        assert_eq!(
            field(r#"{"a": [{"mass_kg": "x"}], "b": 1}"#).field,
            "a[0].mass_kg"
        );
    }

    #[test]
    fn range_errors_are_short() {
        let e = check_range("normal_n", 1e-310, 1e-6, 1e9, "N").unwrap_err();
        assert_eq!(e.message, "must be between 1e-6 and 1e9 N, got 1e-310");
        let e = check_range("friction", 5.0, 0.01, 1.0, "").unwrap_err();
        assert_eq!(e.message, "must be between 0.01 and 1, got 5");
        assert!(
            check_range("x", f64::NAN, 0.0, 1.0, "")
                .unwrap_err()
                .message
                .contains("NaN")
        );
    }
}
