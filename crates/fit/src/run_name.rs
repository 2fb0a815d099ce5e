//! The numbers a LIGGGHTS run's file name carries (`liggghts_mu0.5_Do6mm.txt`): the particle
//! friction after `mu` and the orifice in millimetres between `Do` and `mm`. The deck writer
//! writes them and `fit` and `validate` read them, so a name read back gives the very number
//! written: the millimetres are the shortest decimal digits of the size in metres with the
//! decimal point moved, never a product by 1e3 that rounds (1e-7 m * 1e3 = 9.999999999999999e-5).

/// A decimal number as digits and a power of ten: digits x 10^exponent.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Decimal {
    digits: String,
    exponent: i32,
}

impl Decimal {
    /// The shortest decimal digits that read back as `value` (finite, >= 0).
    fn of(value: f64) -> Self {
        let text = format!("{value:e}");
        let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, "0"));
        let (whole, fraction) = mantissa.split_once('.').unwrap_or((mantissa, ""));
        let exponent: i32 = exponent.parse().unwrap_or(0);
        Self {
            digits: format!("{whole}{fraction}"),
            exponent: exponent - fraction.len() as i32,
        }
    }

    /// A number token of a name: digits with at most one decimal point (at least one digit),
    /// then optionally `e` and a signed integer.
    fn parse(token: &str) -> Option<Self> {
        let (mantissa, exponent) = match token.find(['e', 'E']) {
            Some(at) => (&token[..at], Some(&token[at + 1..])),
            None => (token, None),
        };
        let (whole, fraction) = mantissa.split_once('.').unwrap_or((mantissa, ""));
        let digits = format!("{whole}{fraction}");
        if digits.is_empty() || !digits.chars().all(|c| c.is_ascii_digit()) {
            return None;
        }
        let exponent = match exponent {
            Some(e) => {
                let unsigned = e.strip_prefix(['-', '+']).unwrap_or(e);
                if unsigned.is_empty()
                    || unsigned.len() > 4
                    || !unsigned.chars().all(|c| c.is_ascii_digit())
                {
                    return None;
                }
                e.parse::<i32>().ok()?
            }
            None => 0,
        };
        Some(Self {
            digits,
            exponent: exponent - fraction.len() as i32,
        })
    }

    /// The value, correctly rounded from the decimal digits.
    fn value(&self) -> f64 {
        format!("{}e{}", self.digits, self.exponent)
            .parse()
            .unwrap_or(f64::NAN)
    }

    /// The number as a name writes it: plain decimals while they stay short, else `1.5e-9`.
    fn text(&self) -> String {
        let digits = self.digits.trim_start_matches('0');
        if digits.is_empty() {
            return "0".to_owned();
        }
        let (digits, exponent) = trim_zeros(digits, self.exponent);
        let length = digits.len() as i32;
        if (0..=6).contains(&exponent) {
            format!("{digits}{}", "0".repeat(exponent as usize))
        } else if exponent < 0 && -exponent < length {
            let point = (length + exponent) as usize;
            format!("{}.{}", &digits[..point], &digits[point..])
        } else if exponent < 0 && -exponent - length <= 4 {
            format!("0.{}{digits}", "0".repeat((-exponent - length) as usize))
        } else if length == 1 {
            format!("{digits}e{exponent}")
        } else {
            format!(
                "{}.{}e{}",
                &digits[..1],
                &digits[1..],
                exponent + length - 1
            )
        }
    }
}

/// `digits` x 10^`exponent` without the trailing zeros of `digits`.
fn trim_zeros(digits: &str, exponent: i32) -> (&str, i32) {
    let trimmed = digits.trim_end_matches('0');
    (trimmed, exponent + (digits.len() - trimmed.len()) as i32)
}

/// The particle friction as a name writes it after `mu` (`0.5`, `1e-5`).
pub fn friction_text(friction: f64) -> String {
    Decimal::of(friction).text()
}

/// An orifice size (m) as a name writes it in millimetres between `Do` and `mm` (`6`, `0.0001`).
pub fn millimetres_text(metres: f64) -> String {
    let mut decimal = Decimal::of(metres);
    decimal.exponent += 3;
    decimal.text()
}

/// The size (m) of a millimetre token written by [`millimetres_text`] or by hand (`6`, `4.5`,
/// `1e-4`), or `None` if it is not a plain unsigned number.
pub fn metres_of_millimetres(token: &str) -> Option<f64> {
    let mut decimal = Decimal::parse(token)?;
    decimal.exponent -= 3;
    Some(decimal.value()).filter(|v| v.is_finite())
}

/// The number of a friction token (`0.5`, `1e-5`), or `None` if it is not a plain unsigned
/// number.
pub fn friction_of(token: &str) -> Option<f64> {
    Decimal::parse(token)
        .map(|d| d.value())
        .filter(|v| v.is_finite())
}

/// The tokens of `name` between `open` and `close` (`Do` ... `mm`), where `open` starts a tag:
/// at the start of the name or after a character that is not a letter, and followed by a
/// digit, a point or a sign (so that `Downloads` holds no tag, and `Do-6mm` one to refuse).
pub fn tagged<'a>(name: &'a str, open: &str, close: &str) -> Vec<&'a str> {
    name.match_indices(open)
        .filter(|(at, _)| {
            let before = name[..*at].chars().next_back();
            let after = name[at + open.len()..].chars().next();
            before.is_none_or(|c| !c.is_ascii_alphabetic())
                && after.is_some_and(|c| c.is_ascii_digit() || matches!(c, '.' | '-' | '+'))
        })
        .filter_map(|(at, _)| {
            let rest = &name[at + open.len()..];
            rest.find(close).map(|end| &rest[..end])
        })
        .collect()
}

/// The friction token after a `mu` tag of `name`: the longest run of number characters.
pub fn friction_tokens(name: &str) -> Vec<&str> {
    name.match_indices("mu")
        .filter(|(at, _)| {
            name[..*at]
                .chars()
                .next_back()
                .is_none_or(|c| !c.is_ascii_alphabetic())
        })
        .map(|(at, _)| {
            let rest = &name[at + 2..];
            let bytes = rest.as_bytes();
            let mut end = 0;
            while end < bytes.len() {
                let c = bytes[end];
                let exponent_sign =
                    (c == b'-' || c == b'+') && end > 0 && matches!(bytes[end - 1], b'e' | b'E');
                let exponent_mark = (c == b'e' || c == b'E')
                    && end > 0
                    && bytes.get(end + 1).is_some_and(|n| {
                        n.is_ascii_digit() || ((*n == b'-' || *n == b'+') && end + 2 < bytes.len())
                    });
                if c.is_ascii_digit() || c == b'.' || exponent_sign || exponent_mark {
                    end += 1;
                } else {
                    break;
                }
            }
            rest[..end].trim_end_matches('.')
        })
        .filter(|t| !t.is_empty())
        .collect()
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;

    #[test]
    fn the_shipped_names_read_as_written() {
        assert_eq!(metres_of_millimetres("6"), Some(0.006));
        assert_eq!(metres_of_millimetres("4.5"), Some(0.0045));
        assert_eq!(millimetres_text(0.006), "6");
        assert_eq!(millimetres_text(0.0045), "4.5");
        assert_eq!(millimetres_text(1e-7), "0.0001");
        assert_eq!(metres_of_millimetres("0.0001"), Some(1e-7));
        assert_eq!(friction_text(0.5), "0.5");
        assert_eq!(friction_text(1e-5), "0.00001");
        assert_eq!(friction_text(1e-6), "1e-6");
        assert_eq!(friction_text(2.5e-7), "2.5e-7");
        assert_eq!(millimetres_text(1.0), "1000");
        assert_eq!(friction_text(0.0), "0");
        assert_eq!(friction_tokens("liggghts_mu1e-5_Do6mm.txt"), ["1e-5"]);
        assert_eq!(friction_tokens("liggghts_mu0.5_Do6mm.txt"), ["0.5"]);
        assert_eq!(friction_tokens("liggghts_mu3e-1_Do6mm.txt"), ["3e-1"]);
        assert_eq!(friction_of("3e-1"), Some(0.3));
        // `mu` inside a word is no tag; neither is a `Do` inside one.
        assert!(friction_tokens("emu0.5_Do6mm").is_empty());
        assert_eq!(tagged("Downloads_Do6mm.txt", "Do", "mm"), ["6"]);
        assert_eq!(tagged("a_Do6mm_Do8mm.txt", "Do", "mm"), ["6", "8"]);
    }

    #[test]
    fn signs_and_stray_characters_are_no_numbers() {
        for token in [
            "-6", "+6", "6.0.1", "", ".", "e5", "6e", "6e+", "1e99999", "6x",
        ] {
            assert_eq!(metres_of_millimetres(token), None, "{token}");
        }
    }

    proptest! {
        /// Every orifice size and friction a deck may be written for reads back bit for bit.
        #[test]
        fn names_round_trip(exponent in -12.0f64..1.0, mantissa in 1.0f64..10.0) {
            let metres = mantissa * 10f64.powf(exponent);
            prop_assert_eq!(metres_of_millimetres(&millimetres_text(metres)), Some(metres));
            let friction = metres.min(10.0);
            prop_assert_eq!(friction_of(&friction_text(friction)), Some(friction));
        }
    }
}
