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

/// `value` if it lies in `(0, 1]`.
pub fn unit_fraction(field: &str, value: f64) -> Result<f64, FieldError> {
    if value > 0.0 && value <= 1.0 {
        Ok(value)
    } else {
        Err(FieldError::new(field, value, "in (0, 1] (dimensionless)"))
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
        assert!(unit_fraction("r", 0.0).is_err());
        assert!(unit_fraction("r", 1.0 + f64::EPSILON).is_err());
        assert_eq!(unit_fraction("r", 1.0), Ok(1.0));
        let err = positive("silo.diameter", -2.0, "m").unwrap_err();
        assert_eq!(err.field, "silo.diameter");
        assert_eq!(err.value, "-2");
        assert!(err.to_string().contains("> 0 (m)"));
    }
}
