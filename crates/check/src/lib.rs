//! Field validation for siloflow's scenes: every check returns the value or a [`FieldError`]
//! that names the field's dotted path, what is wrong with it, and the allowed range with units.
//!
//! ```
//! use siloflow_check::{FieldError, in_range};
//! let error = in_range("silo.diameter", -0.03, 1e-6, 1e4, "m").unwrap_err();
//! assert_eq!(
//!     error.to_string(),
//!     "`silo.diameter` = -0.03 is out of range: it must be in [1e-6, 1e4] (m)"
//! );
//! ```

use std::fmt;

/// What is wrong with a field.
#[derive(Debug, Clone, PartialEq)]
pub enum Problem {
    /// A number outside its allowed range.
    OutOfRange {
        /// The value given.
        value: f64,
    },
    /// The field is not given.
    Missing,
    /// A value that is not allowed, described in words (a count, a combination).
    NotAllowed {
        /// What was given.
        given: String,
    },
}

/// A field that cannot be used: its dotted path, the problem and the allowed range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct FieldError {
    /// Dotted path of the field, e.g. `pressure.tan_delta`.
    pub field: String,
    /// What is wrong.
    pub problem: Problem,
    /// The allowed range, with units, e.g. `> 0 (m)`.
    pub allowed: String,
}

impl FieldError {
    /// A number out of range: `field` = `value`, allowed `allowed`.
    pub fn new(field: &str, value: f64, allowed: &str) -> Self {
        Self {
            field: field.to_owned(),
            problem: Problem::OutOfRange { value },
            allowed: allowed.to_owned(),
        }
    }

    /// A field that is not given.
    pub fn missing(field: &str, allowed: &str) -> Self {
        Self {
            field: field.to_owned(),
            problem: Problem::Missing,
            allowed: allowed.to_owned(),
        }
    }

    /// A value that is not allowed, described by `given`.
    pub fn not_allowed(field: &str, given: impl fmt::Display, allowed: &str) -> Self {
        Self {
            field: field.to_owned(),
            problem: Problem::NotAllowed {
                given: given.to_string(),
            },
            allowed: allowed.to_owned(),
        }
    }

    /// The same error with its path placed under the table `prefix`.
    #[must_use]
    pub fn within(mut self, prefix: &str) -> Self {
        self.field = format!("{prefix}.{}", self.field);
        self
    }
}

impl fmt::Display for FieldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (field, allowed) = (&self.field, &self.allowed);
        match &self.problem {
            Problem::OutOfRange { value } => write!(
                f,
                "`{field}` = {} is out of range: it must be {allowed}",
                number(*value)
            ),
            Problem::Missing => write!(f, "`{field}` is missing: it must be {allowed}"),
            Problem::NotAllowed { given } => {
                write!(
                    f,
                    "`{field}` = {given} is not allowed: it must be {allowed}"
                )
            }
        }
    }
}

/// A number as a reader wants it in a message: the shortest decimal that reads back to the same
/// value, in scientific notation outside [1e-4, 1e6) (so 1e-300 is not printed with 300
/// digits, nor 1e15 with 15 zeros), and 0 for either zero.
pub fn number(value: f64) -> String {
    let mut text = Vec::with_capacity(24);
    write_number(&mut text, value);
    String::from_utf8(text).unwrap_or_default()
}

/// Append [`number`]`(value)` to `out`, without allocating: the shortest digits from ryu. ryu
/// writes decimals for 1e-5 <= |v| < 1e16 (`5.0`, `0.00001`) and `1.234e-7` beyond, so its text
/// is kept where the notations agree (less an integer's `.0`) and rewritten in the two bands
/// where they do not. Table writers call it for every cell.
pub fn write_number(out: &mut Vec<u8>, value: f64) {
    if value == 0.0 {
        out.push(b'0');
        return;
    }
    if !value.is_finite() {
        let name: &[u8] = if value.is_nan() {
            b"NaN"
        } else if value > 0.0 {
            b"inf"
        } else {
            b"-inf"
        };
        out.extend_from_slice(name);
        return;
    }
    let mut buffer = ryu::Buffer::new();
    let text = buffer.format_finite(value).as_bytes();
    let magnitude = value.abs();
    if (1e-4..1e6).contains(&magnitude) {
        out.extend_from_slice(text.strip_suffix(b".0").unwrap_or(text));
    } else if !(1e-5..1e16).contains(&magnitude) {
        out.extend_from_slice(text);
    } else {
        write_scientific(out, text);
    }
}

/// Rewrite ryu's decimal `text` (`-1234567.0`, `0.00001234`) in scientific notation
/// (`-1.234567e6`, `1.234e-5`).
fn write_scientific(out: &mut Vec<u8>, text: &[u8]) {
    let (negative, text) = match text.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, text),
    };
    let point = text.iter().position(|&c| c == b'.').unwrap_or(text.len());
    let first = text
        .iter()
        .position(|&c| c != b'0' && c != b'.')
        .unwrap_or(0);
    // The exponent of the first significant digit.
    let exponent = if first < point {
        (point - first - 1) as i32
    } else {
        -((first - point) as i32)
    };
    let significant = text[first..].iter().filter(|&&c| c != b'.');
    let mut digits = [0u8; 24];
    let mut count = 0;
    for (slot, &digit) in digits.iter_mut().zip(significant) {
        *slot = digit;
        count += 1;
    }
    while count > 1 && digits[count - 1] == b'0' {
        count -= 1;
    }
    if negative {
        out.push(b'-');
    }
    out.push(digits[0]);
    if count > 1 {
        out.push(b'.');
        out.extend_from_slice(&digits[1..count]);
    }
    out.push(b'e');
    out.extend_from_slice(itoa::Buffer::new().format(exponent).as_bytes());
}

/// `value` if it lies in `[lo, hi]` (NaN never does), with -0 made +0: the physically meaningful
/// range of a quantity, which also keeps every product of the model within floating point.
pub fn in_range(field: &str, value: f64, lo: f64, hi: f64, unit: &str) -> Result<f64, FieldError> {
    if value >= lo && value <= hi {
        Ok(value + 0.0)
    } else {
        let bound = |x: f64| {
            if x == 0.0 {
                "0".to_owned()
            } else {
                format!("{x:e}")
            }
        };
        let unit = if unit.is_empty() {
            String::new()
        } else {
            format!(" ({unit})")
        };
        Err(FieldError::new(
            field,
            value,
            &format!("in [{}, {}]{unit}", bound(lo), bound(hi)),
        ))
    }
}

/// `value` if it is `>= 0` and `<= hi`, with -0 made +0.
pub fn non_negative_at_most(
    field: &str,
    value: f64,
    hi: f64,
    unit: &str,
) -> Result<f64, FieldError> {
    if value >= 0.0 && value <= hi {
        Ok(value + 0.0)
    } else {
        Err(FieldError::new(
            field,
            value,
            &format!("finite, >= 0 and <= {hi:e} ({unit})"),
        ))
    }
}

/// `value` if it is `> 0` and `<= hi`.
pub fn positive_at_most(field: &str, value: f64, hi: f64, unit: &str) -> Result<f64, FieldError> {
    if value > 0.0 && value <= hi {
        Ok(value)
    } else {
        Err(FieldError::new(
            field,
            value,
            &format!("finite, > 0 and <= {hi:e} ({unit})"),
        ))
    }
}

/// Numeric fields a sweep or a fit sets by name, on a typed scene (no text round trip).
pub trait NumericFields {
    /// The names of the numeric fields, in the order a scene writes them.
    fn numeric_fields(&self) -> Vec<&'static str>;
    /// The value of field `name`: `None` if there is no such field or it is not given.
    fn numeric_value(&self, name: &str) -> Option<f64>;
    /// Set field `name` to `value`; `false` if there is no such numeric field.
    fn set_numeric(&mut self, name: &str, value: f64) -> bool;
}

/// Implement [`NumericFields`] for a struct from its `f64` fields and its `Option<f64>` ones
/// (set to `Some`).
#[macro_export]
macro_rules! numeric_fields {
    ($type:ty { $($field:ident),* $(,)? } $(optional { $($optional:ident),* $(,)? })?) => {
        impl $crate::NumericFields for $type {
            fn numeric_fields(&self) -> Vec<&'static str> {
                vec![$(stringify!($field),)* $($(stringify!($optional),)*)?]
            }

            fn numeric_value(&self, name: &str) -> Option<f64> {
                match name {
                    $(stringify!($field) => Some(self.$field),)*
                    $($(stringify!($optional) => self.$optional,)*)?
                    _ => None,
                }
            }

            #[allow(unreachable_code)]
            fn set_numeric(&mut self, name: &str, value: f64) -> bool {
                match name {
                    $(stringify!($field) => self.$field = value,)*
                    $($(stringify!($optional) => self.$optional = Some(value),)*)?
                    _ => return false,
                }
                true
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_non_finite_and_out_of_range() {
        assert!(in_range("r", 0.0, 1e-6, 1.0, "-").is_err());
        assert!(in_range("r", 1.0 + f64::EPSILON, 1e-6, 1.0, "-").is_err());
        assert_eq!(in_range("r", 1.0, 1e-6, 1.0, "-"), Ok(1.0));
        assert!(in_range("r", f64::NAN, 1e-6, 1.0, "-").is_err());
        assert!(positive_at_most("a", 2.0, 1.0, "m").is_err());
        assert!(positive_at_most("a", 0.0, 1.0, "m").is_err());
        assert!(positive_at_most("a", f64::INFINITY, f64::INFINITY, "m").is_ok());
        assert_eq!(non_negative_at_most("a", 0.0, 1.0, "m"), Ok(0.0));
        assert!(non_negative_at_most("a", -1e-300, 1.0, "m").is_err());
        assert!(non_negative_at_most("a", f64::NAN, 1.0, "m").is_err());
    }

    /// The notation [`number`] promises, from the standard library's shortest formatting.
    fn standard_notation(value: f64) -> String {
        if value == 0.0 {
            "0".to_owned()
        } else if !value.is_finite() || (1e-4..1e6).contains(&value.abs()) {
            format!("{value}")
        } else {
            format!("{value:e}")
        }
    }

    #[test]
    fn numbers_are_written_as_the_standard_library_writes_them() {
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut values = vec![
            1e-4,
            1e6,
            999_999.999_999_9,
            1e-4 * (1.0 - f64::EPSILON),
            5.0,
            1e300,
            1e-320,
        ];
        for _ in 0..200_000 {
            // xorshift64: every bit pattern, so every exponent and subnormals too.
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            values.push(f64::from_bits(state));
            // And numbers of a physical size, with short and long digit strings.
            let scale = 10f64.powi((state % 24) as i32 - 12);
            values.push((state >> 40) as f64 * scale);
        }
        let mut ties = 0;
        for value in values.into_iter().filter(|v| v.is_finite()) {
            for v in [value, -value] {
                let (ours, standard) = (number(v), standard_notation(v));
                if ours != standard {
                    // Where two shortest decimals are equally near (an exact tie at 17 digits),
                    // ryu rounds half to even and the standard library may not: both read back.
                    assert_eq!(
                        ours.len(),
                        standard.len(),
                        "{v:e}: {ours} against {standard}"
                    );
                    assert_eq!(
                        ours.parse::<f64>().map(f64::to_bits),
                        Ok((v + 0.0).to_bits())
                    );
                    ties += 1;
                }
            }
        }
        // About 1 in 6,000 random doubles is such a tie.
        assert!(ties < 1000, "{ties} differences");
    }

    #[derive(Debug, Default)]
    struct Law {
        mu: f64,
        alpha: f64,
        i0: Option<f64>,
    }
    numeric_fields!(Law { mu, alpha } optional { i0 });

    #[test]
    fn numeric_fields_are_set_by_name() {
        let mut law = Law::default();
        assert_eq!(law.numeric_fields(), ["mu", "alpha", "i0"]);
        assert!(law.set_numeric("alpha", 2.5) && law.set_numeric("i0", 0.3));
        assert!(!law.set_numeric("beta", 1.0));
        assert_eq!((law.mu, law.alpha, law.i0), (0.0, 2.5, Some(0.3)));
        assert_eq!(law.numeric_value("alpha"), Some(2.5));
        assert_eq!(law.numeric_value("beta"), None);
    }

    #[test]
    fn negative_zero_is_made_positive() {
        let zero = non_negative_at_most("a", -0.0, 1.0, "m").unwrap();
        assert!(zero.is_sign_positive());
        assert!(
            in_range("a", -0.0, -1.0, 1.0, "m")
                .unwrap()
                .is_sign_positive()
        );
    }

    #[test]
    fn messages_name_the_field_and_print_numbers_compactly() {
        let error = in_range("silo.diameter", 1e-300, 1e-6, 1e4, "m").unwrap_err();
        assert_eq!(error.field, "silo.diameter");
        assert_eq!(
            error.to_string(),
            "`silo.diameter` = 1e-300 is out of range: it must be in [1e-6, 1e4] (m)"
        );
        assert_eq!(number(0.2), "0.2");
        assert_eq!(number(5.0), "5");
        assert_eq!(number(1e-4), "0.0001");
        assert_eq!(number(999999.5), "999999.5");
        assert_eq!(number(1e6), "1e6");
        assert_eq!(number(-1.25e-7), "-1.25e-7");
        assert_eq!(number(f64::MIN_POSITIVE / 8.0), "2.781342323134e-309");
        assert_eq!(number(f64::INFINITY), "inf");
        assert_eq!(number(-0.0), "0");
        assert_eq!(number(1.5e20), "1.5e20");
        assert_eq!(number(f64::NAN), "NaN");
        let missing = FieldError::missing("silo.fill_height", "given (m)");
        assert_eq!(
            missing.to_string(),
            "`silo.fill_height` is missing: it must be given (m)"
        );
        let within =
            FieldError::not_allowed("table", "1 node", "at least 2 nodes").within("dissipation");
        assert_eq!(within.field, "dissipation.table");
        assert!(within.to_string().contains("= 1 node is not allowed"));
    }
}
