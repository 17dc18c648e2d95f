//! The core's error type: every way a model or a run request can be rejected.

use thiserror::Error;

/// Errors of the `maglev` core. The Python binding maps each variant once onto the
/// `MaglevError` exception tree.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum MaglevError {
    /// A numeric parameter is outside its allowed range.
    #[error("{name} = {value}: must be {allowed}")]
    InvalidParameter {
        /// Path of the parameter, e.g. `bodies[car].mass`.
        name: String,
        /// The rejected value, formatted.
        value: String,
        /// The allowed range in words, e.g. `finite and > 0 kg`.
        allowed: String,
    },
    /// The model's structure is inconsistent (unknown reference, cycle, duplicate name).
    #[error("{element}: {reason}")]
    InvalidModel {
        /// Path of the offending element, e.g. `magnets[front_left].body`.
        element: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The model description could not be parsed.
    #[error("cannot read model description: {0}")]
    Spec(String),
}

/// How a rejected value is written in a message: floats as Python writes them (shortest
/// round trip, exponent form when very large or small), everything else as displayed.
pub trait Shown {
    /// The value as text.
    fn shown(&self) -> String;
}

impl Shown for f64 {
    /// As Python's `repr`: `0.001`, `1e-05`, `1e+20`, `inf`, `nan`.
    fn shown(&self) -> String {
        if self.is_nan() {
            return "nan".into();
        }
        if self.is_infinite() {
            return if *self > 0.0 { "inf" } else { "-inf" }.into();
        }
        let text = format!("{self:?}");
        match text.split_once('e') {
            Some((mantissa, exponent)) => {
                let (sign, digits) = match exponent.strip_prefix('-') {
                    Some(d) => ('-', d),
                    None => ('+', exponent),
                };
                format!("{mantissa}e{sign}{digits:0>2}")
            }
            None => text,
        }
    }
}

macro_rules! shown_by_display {
    ($($t:ty),*) => {
        $(impl Shown for $t {
            fn shown(&self) -> String {
                self.to_string()
            }
        })*
    };
}
shown_by_display!(usize, u64, u32, i64, i32, u8, bool, str, String);

impl<T: Shown + ?Sized> Shown for &T {
    fn shown(&self) -> String {
        (**self).shown()
    }
}

/// Result alias of the core.
pub type Result<T> = std::result::Result<T, MaglevError>;

impl MaglevError {
    /// Shorthand for [`MaglevError::InvalidParameter`].
    pub fn parameter(
        name: impl Into<String>,
        value: impl Shown,
        allowed: impl Into<String>,
    ) -> Self {
        Self::InvalidParameter {
            name: name.into(),
            value: value.shown(),
            allowed: allowed.into(),
        }
    }

    /// Shorthand for [`MaglevError::InvalidModel`].
    pub fn model(element: impl Into<String>, reason: impl Into<String>) -> Self {
        Self::InvalidModel {
            element: element.into(),
            reason: reason.into(),
        }
    }
}

/// Checks that `value` is finite and strictly positive.
pub fn check_positive(name: &str, value: f64, unit: &str) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(MaglevError::parameter(
            name,
            value,
            format!("finite and > 0 {unit}"),
        ))
    }
}

/// Checks that `value` is finite and not negative.
pub fn check_non_negative(name: &str, value: f64, unit: &str) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(MaglevError::parameter(
            name,
            value,
            format!("finite and >= 0 {unit}"),
        ))
    }
}

/// Checks that `value` is finite.
pub fn check_finite(name: &str, value: f64, unit: &str) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(MaglevError::parameter(
            name,
            value,
            format!("finite ({unit})"),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::Shown;

    #[test]
    fn floats_are_shown_as_python_writes_them() {
        for (value, python) in [
            (0.001, "0.001"),
            (1e-5, "1e-05"),
            (1e20, "1e+20"),
            (1.5e-300, "1.5e-300"),
            (-2.5, "-2.5"),
            (0.0, "0.0"),
            (1e16, "1e+16"),
            (123456.0, "123456.0"),
            (f64::NAN, "nan"),
            (f64::NEG_INFINITY, "-inf"),
        ] {
            assert_eq!(value.shown(), python, "{value:?}");
        }
    }
}
