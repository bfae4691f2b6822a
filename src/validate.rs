//! Range checks for parameters: one rule per documented range, shared by every params struct of
//! the workspace (vision, control, conditioning, supervisor, simulator), so a rejected value
//! reads the same everywhere: the field, the value and the rule it breaks.
//!
//! Each module's error wraps [`InvalidParameter`] in its own `InvalidParameter` variant
//! (`From` impls), so callers still match on the module's error.

/// A parameter outside its documented range.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("`{field}` = {value}: {reason}")]
pub struct InvalidParameter {
    /// The field, as named in its params struct (e.g. `weights.green`).
    pub field: &'static str,
    /// The rejected value.
    pub value: f64,
    /// The rule it breaks.
    pub reason: &'static str,
}

impl InvalidParameter {
    /// `field` = `value` breaks `reason`.
    pub const fn new(field: &'static str, value: f64, reason: &'static str) -> Self {
        Self {
            field,
            value,
            reason,
        }
    }
}

/// `value` if it is finite.
///
/// ```
/// use oxycut::validate::finite;
/// assert_eq!(finite("gain", 2.0), Ok(2.0));
/// assert!(finite("gain", f64::NAN).is_err());
/// ```
///
/// # Errors
/// [`InvalidParameter`] with the reason `must be finite`.
pub fn finite(field: &'static str, value: f64) -> Result<f64, InvalidParameter> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(InvalidParameter::new(field, value, "must be finite"))
    }
}

/// `value` if it is finite and > 0.
///
/// ```
/// use oxycut::validate::positive;
/// assert_eq!(positive("sigma_x", 30.0), Ok(30.0));
/// assert!(positive("sigma_x", 0.0).is_err());
/// ```
///
/// # Errors
/// [`InvalidParameter`]: `must be finite`, or `must be > 0`.
pub fn positive(field: &'static str, value: f64) -> Result<f64, InvalidParameter> {
    if finite(field, value)? > 0.0 {
        Ok(value)
    } else {
        Err(InvalidParameter::new(field, value, "must be > 0"))
    }
}

/// `value` if it is finite and ≥ 0.
///
/// ```
/// use oxycut::validate::non_negative;
/// assert_eq!(non_negative("hold", 0.0), Ok(0.0));
/// assert!(non_negative("hold", -1.0).is_err());
/// ```
///
/// # Errors
/// [`InvalidParameter`]: `must be finite`, or `must be >= 0`.
pub fn non_negative(field: &'static str, value: f64) -> Result<f64, InvalidParameter> {
    if finite(field, value)? >= 0.0 {
        Ok(value)
    } else {
        Err(InvalidParameter::new(field, value, "must be >= 0"))
    }
}

/// `value` if it lies in [0, 1].
///
/// ```
/// use oxycut::validate::unit_interval;
/// assert_eq!(unit_interval("lambda", 0.5), Ok(0.5));
/// assert!(unit_interval("lambda", f64::NAN).is_err());
/// ```
///
/// # Errors
/// [`InvalidParameter`] with the reason `must be in [0, 1]` (also for NaN).
pub fn unit_interval(field: &'static str, value: f64) -> Result<f64, InvalidParameter> {
    if (0.0..=1.0).contains(&value) {
        Ok(value)
    } else {
        Err(InvalidParameter::new(field, value, "must be in [0, 1]"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_rule_names_the_field_and_the_reason() {
        let e = positive("a_max", -1.0).err();
        assert_eq!(e, Some(InvalidParameter::new("a_max", -1.0, "must be > 0")));
        assert_eq!(
            finite("x", f64::INFINITY).map_err(|e| e.reason),
            Err("must be finite")
        );
        assert_eq!(non_negative("x", -0.0), Ok(-0.0));
        assert_eq!(
            non_negative("x", f64::NEG_INFINITY).map_err(|e| e.reason),
            Err("must be finite")
        );
        assert!(unit_interval("x", 1.0 + f64::EPSILON).is_err());
        assert_eq!(unit_interval("x", 0.0), Ok(0.0));
        assert_eq!(
            e.map(|e| e.to_string()),
            Some("`a_max` = -1: must be > 0".into())
        );
    }
}
