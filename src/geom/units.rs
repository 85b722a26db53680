//! Quantities with units, as programs and part files write them: `10cm`, `5mm`, `0.1m`,
//! `30deg`, `0.5rad`, `50g`, `20N`. A bare number is in the base unit of its dimension
//! (metres, radians, kilograms, newtons).

use std::fmt;

/// What a number measures; decides which units it may carry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dimension {
    Length,
    Angle,
    Mass,
    Force,
    /// Directions and other pure numbers: no unit allowed.
    Unitless,
}

impl Dimension {
    /// Units accepted for this dimension with their factor to the base unit.
    pub fn units(self) -> &'static [(&'static str, f64)] {
        match self {
            Dimension::Length => &[("m", 1.0), ("cm", 0.01), ("mm", 0.001)],
            Dimension::Angle => &[("rad", 1.0), ("deg", std::f64::consts::PI / 180.0)],
            Dimension::Mass => &[("kg", 1.0), ("g", 0.001)],
            Dimension::Force => &[("N", 1.0)],
            Dimension::Unitless => &[],
        }
    }

    fn name(self) -> &'static str {
        match self {
            Dimension::Length => "length",
            Dimension::Angle => "angle",
            Dimension::Mass => "mass",
            Dimension::Force => "force",
            Dimension::Unitless => "nothing",
        }
    }

    fn noun(self) -> &'static str {
        match self {
            Dimension::Length => "a length",
            Dimension::Angle => "an angle",
            Dimension::Mass => "a mass",
            Dimension::Force => "a force",
            Dimension::Unitless => "a plain number",
        }
    }

    /// The dimension a unit belongs to, if it is a unit at all.
    pub fn of_unit(unit: &str) -> Option<Dimension> {
        [Dimension::Length, Dimension::Angle, Dimension::Mass, Dimension::Force]
            .into_iter()
            .find(|d| d.units().iter().any(|(u, _)| *u == unit))
    }
}

/// Why a quantity could not be read.
#[derive(Clone, Debug, PartialEq)]
pub enum QuantityError {
    NotANumber,
    NotFinite,
    UnknownUnit { unit: String },
    WrongDimension { unit: String, expected: Dimension, found: Dimension },
}

impl fmt::Display for QuantityError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            QuantityError::NotANumber => write!(f, "expected a number"),
            QuantityError::NotFinite => write!(f, "the number is not finite"),
            QuantityError::UnknownUnit { unit } => write!(f, "`{unit}` is not a unit"),
            QuantityError::WrongDimension { unit, expected, found } => {
                write!(f, "`{unit}` is a unit of {}, but {} is expected here", found.name(), expected.noun())
            }
        }
    }
}

impl QuantityError {
    /// A help line that proposes the fix.
    pub fn help(&self, expected: Dimension) -> String {
        let units: Vec<String> = expected.units().iter().map(|(u, _)| format!("`{u}`")).collect();
        match self {
            QuantityError::NotFinite => "write a finite number; NaN and infinity are not allowed".into(),
            _ if units.is_empty() => "write a plain number without a unit".into(),
            _ => format!("write {} like `0.5` or with one of the units {}", expected.noun(), units.join(", ")),
        }
    }
}

/// Reads a number with an optional unit suffix (spaces between number and unit allowed)
/// and converts it to the base unit of `dim`.
pub fn parse_quantity(text: &str, dim: Dimension) -> Result<f64, QuantityError> {
    let text = text.trim();
    let lower = text.to_ascii_lowercase();
    let bare = lower.trim_start_matches(['+', '-']).trim_start_matches('.');
    if bare.starts_with("nan") || bare.starts_with("inf") {
        return Err(QuantityError::NotFinite);
    }
    let split = numeric_prefix_len(text);
    if split == 0 {
        return Err(QuantityError::NotANumber);
    }
    let value: f64 = text[..split].parse().map_err(|_| QuantityError::NotANumber)?;
    if !value.is_finite() {
        return Err(QuantityError::NotFinite);
    }
    let unit = text[split..].trim();
    if unit.is_empty() {
        return Ok(value);
    }
    if let Some((_, factor)) = dim.units().iter().find(|(u, _)| *u == unit) {
        return Ok(value * factor);
    }
    match Dimension::of_unit(unit) {
        Some(found) => Err(QuantityError::WrongDimension { unit: unit.to_string(), expected: dim, found }),
        None if unit.chars().all(|c| c.is_ascii_alphabetic()) => {
            Err(QuantityError::UnknownUnit { unit: unit.to_string() })
        }
        None => Err(QuantityError::NotANumber),
    }
}

/// Length of the longest prefix that is a decimal number: sign, digits, fraction, exponent.
fn numeric_prefix_len(text: &str) -> usize {
    let bytes = text.as_bytes();
    let mut i = 0;
    if i < bytes.len() && (bytes[i] == b'+' || bytes[i] == b'-') {
        i += 1;
    }
    let int_start = i;
    while i < bytes.len() && bytes[i].is_ascii_digit() {
        i += 1;
    }
    let mut digits = i - int_start;
    if i < bytes.len() && bytes[i] == b'.' {
        let frac_start = i + 1;
        let mut j = frac_start;
        while j < bytes.len() && bytes[j].is_ascii_digit() {
            j += 1;
        }
        if digits > 0 || j > frac_start {
            digits += j - frac_start;
            i = j;
        }
    }
    if digits == 0 {
        return 0;
    }
    if i < bytes.len() && (bytes[i] == b'e' || bytes[i] == b'E') {
        let mut j = i + 1;
        if j < bytes.len() && (bytes[j] == b'+' || bytes[j] == b'-') {
            j += 1;
        }
        let exp_start = j;
        while j < bytes.len() && bytes[j].is_ascii_digit() {
            j += 1;
        }
        if j > exp_start {
            i = j;
        }
    }
    i
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn converts_units_to_base() {
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(close(parse_quantity("10cm", Dimension::Length).unwrap(), 0.1));
        assert!(close(parse_quantity("5 mm", Dimension::Length).unwrap(), 0.005));
        assert!(close(parse_quantity("0.1m", Dimension::Length).unwrap(), 0.1));
        assert!(close(parse_quantity("-2.5e-1", Dimension::Length).unwrap(), -0.25));
        assert!(close(parse_quantity("180deg", Dimension::Angle).unwrap(), std::f64::consts::PI));
        assert!(close(parse_quantity("50g", Dimension::Mass).unwrap(), 0.05));
        assert!(close(parse_quantity("20N", Dimension::Force).unwrap(), 20.0));
        assert!(close(parse_quantity("80 N", Dimension::Force).unwrap(), 80.0));
        assert!(close(parse_quantity("35", Dimension::Force).unwrap(), 35.0));
        assert!(close(parse_quantity(".5", Dimension::Unitless).unwrap(), 0.5));
    }

    #[test]
    fn rejects_bad_quantities() {
        assert_eq!(parse_quantity(".nan", Dimension::Length), Err(QuantityError::NotFinite));
        assert_eq!(parse_quantity("-.inf", Dimension::Length), Err(QuantityError::NotFinite));
        assert_eq!(parse_quantity("1e999", Dimension::Length), Err(QuantityError::NotFinite));
        assert_eq!(parse_quantity("abc", Dimension::Length), Err(QuantityError::NotANumber));
        assert_eq!(parse_quantity("3in", Dimension::Length), Err(QuantityError::UnknownUnit { unit: "in".into() }));
        assert!(matches!(parse_quantity("30deg", Dimension::Length), Err(QuantityError::WrongDimension { .. })));
        assert!(matches!(parse_quantity("1cm", Dimension::Unitless), Err(QuantityError::WrongDimension { .. })));
        assert_eq!(
            parse_quantity("20kg", Dimension::Force),
            Err(QuantityError::WrongDimension {
                unit: "kg".into(),
                expected: Dimension::Force,
                found: Dimension::Mass
            })
        );
        assert!(matches!(parse_quantity("2N", Dimension::Mass), Err(QuantityError::WrongDimension { .. })));
    }
}
