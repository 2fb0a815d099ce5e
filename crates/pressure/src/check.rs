//! Range checks shared by every model: each returns the value or a [`FieldError`] naming it.

use crate::FieldError;

/// `value` if it is finite and `> 0`.
pub fn positive(field: &str, value: f64, unit: &str) -> Result<f64, FieldError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(FieldError::new(
            field,
            value,
            &format!("finite and > 0 ({unit})"),
        ))
    }
}

/// `value` if it is finite and `>= 0`.
pub fn non_negative(field: &str, value: f64, unit: &str) -> Result<f64, FieldError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(FieldError::new(
            field,
            value,
            &format!("finite and >= 0 ({unit})"),
        ))
    }
}

/// `value` if it lies in `[lo, hi]`: the physically meaningful range of a quantity, which also
/// keeps every product of the model within floating point.
pub fn in_range(field: &str, value: f64, lo: f64, hi: f64, unit: &str) -> Result<f64, FieldError> {
    if value >= lo && value <= hi {
        Ok(value)
    } else {
        Err(FieldError::new(
            field,
            format!("{value:?}"),
            &format!("in [{lo:e}, {hi:e}] ({unit})"),
        ))
    }
}

/// `value` if it is finite, `>= 0` and `<= hi`.
pub fn non_negative_at_most(
    field: &str,
    value: f64,
    hi: f64,
    unit: &str,
) -> Result<f64, FieldError> {
    if value >= 0.0 && value <= hi {
        Ok(value)
    } else {
        Err(FieldError::new(
            field,
            format!("{value:?}"),
            &format!("finite, >= 0 and <= {hi:e} ({unit})"),
        ))
    }
}

/// `value` if it is finite, `> 0` and `<= hi`.
pub fn positive_at_most(field: &str, value: f64, hi: f64, unit: &str) -> Result<f64, FieldError> {
    if value > 0.0 && value <= hi {
        Ok(value)
    } else {
        Err(FieldError::new(
            field,
            format!("{value:?}"),
            &format!("finite, > 0 and <= {hi:e} ({unit})"),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_non_finite_and_out_of_range() {
        assert!(positive("a", 0.0, "m").is_err());
        assert!(positive("a", f64::NAN, "m").is_err());
        assert!(positive("a", f64::INFINITY, "m").is_err());
        assert_eq!(positive("a", 1e-300, "m"), Ok(1e-300));
        assert_eq!(non_negative("a", 0.0, "-"), Ok(0.0));
        assert!(non_negative("a", -1e-300, "-").is_err());
        assert!(in_range("r", 0.0, 1e-6, 1.0, "-").is_err());
        assert!(in_range("r", 1.0 + f64::EPSILON, 1e-6, 1.0, "-").is_err());
        assert_eq!(in_range("r", 1.0, 1e-6, 1.0, "-"), Ok(1.0));
        assert!(in_range("r", f64::NAN, 1e-6, 1.0, "-").is_err());
        assert!(positive_at_most("a", 2.0, 1.0, "m").is_err());
        assert_eq!(non_negative_at_most("a", 0.0, 1.0, "m"), Ok(0.0));
        let err = positive("silo.diameter", -2.0, "m").unwrap_err();
        assert_eq!(err.field, "silo.diameter");
        assert_eq!(err.value, "-2");
        assert!(err.to_string().contains("> 0 (m)"));
    }
}
