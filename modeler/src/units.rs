//! Physical dimensions of model-file quantities, for checking units.
//!
//! A model file gives every parameter a unit string (`"kg"`, `"kg m^2"`, `"N/m"`, `"m/s^2"`,
//! `"N m/rad"`, `"1"`). The modeler turns each into a [`Dimension`] (exponents of mass, length
//! and time) and infers the dimension of every formula, so that a body mass written in metres
//! or a stiffness in the wrong unit is reported at the offending place instead of producing
//! wrong dynamics. Radians are dimensionless (an angle is a ratio of lengths).

use std::fmt;

/// Exponents of mass (kg), length (m) and time (s) of a physical quantity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Dimension {
    pub mass: i32,
    pub length: i32,
    pub time: i32,
}

impl Dimension {
    /// A pure number (also radians).
    pub const NONE: Dimension = Dimension::new(0, 0, 0);
    /// Kilograms.
    pub const MASS: Dimension = Dimension::new(1, 0, 0);
    /// Metres.
    pub const LENGTH: Dimension = Dimension::new(0, 1, 0);
    /// Kilogram square metres (moment of inertia).
    pub const INERTIA: Dimension = Dimension::new(1, 2, 0);
    /// Metres per square second (gravitational acceleration).
    pub const ACCELERATION: Dimension = Dimension::new(0, 1, -2);
    /// Newtons per metre (linear spring stiffness).
    pub const LINEAR_STIFFNESS: Dimension = Dimension::new(1, 0, -2);
    /// Newton metres per radian (torsional spring stiffness).
    pub const TORSIONAL_STIFFNESS: Dimension = Dimension::new(1, 2, -2);

    pub const fn new(mass: i32, length: i32, time: i32) -> Dimension {
        Dimension { mass, length, time }
    }

    /// Dimension of an integer power.
    pub fn powi(self, n: i32) -> Dimension {
        Dimension::new(self.mass * n, self.length * n, self.time * n)
    }

    /// Dimension of a square root, if every exponent is even.
    pub fn sqrt(self) -> Option<Dimension> {
        if self.mass % 2 == 0 && self.length % 2 == 0 && self.time % 2 == 0 {
            Some(Dimension::new(
                self.mass / 2,
                self.length / 2,
                self.time / 2,
            ))
        } else {
            None
        }
    }

    /// Parse a unit string: factors separated by spaces or `*`, each a known unit
    /// (`kg`, `m`, `s`, `N`, `J`, `rad`, `1`) with an optional integer exponent `^n`;
    /// everything after a `/` is in the denominator (`"N m/rad"`, `"m/s^2"`).
    pub fn parse_unit(text: &str) -> Result<Dimension, String> {
        let mut dim = Dimension::NONE;
        let mut parts = text.splitn(2, '/');
        let numerator = parts.next().unwrap_or("");
        let denominator = parts.next();
        if numerator.trim().is_empty() && denominator.is_none() {
            return Err(
                "expected a unit such as \"kg\", \"m/s^2\" or \"1\", found an empty string"
                    .to_string(),
            );
        }
        dim = dim * parse_factors(numerator, text)?;
        if let Some(den) = denominator {
            if den.contains('/') {
                return Err(format!(
                    "expected at most one `/` in unit \"{text}\" (write \"kg/(m s)\" as \"kg/m s\")"
                ));
            }
            if den.trim().is_empty() {
                return Err(format!("expected a unit after `/` in \"{text}\""));
            }
            dim = dim / parse_factors(den, text)?;
        }
        Ok(dim)
    }
}

fn parse_factors(part: &str, whole: &str) -> Result<Dimension, String> {
    let mut dim = Dimension::NONE;
    for factor in part.split(|c: char| c.is_whitespace() || c == '*') {
        if factor.is_empty() {
            continue;
        }
        let (name, exponent) = match factor.split_once('^') {
            Some((name, exp)) => {
                let exp: i32 = exp.parse().map_err(|_| {
                    format!(
                        "expected an integer exponent after `^` in unit \"{whole}\", found `{exp}`"
                    )
                })?;
                (name, exp)
            }
            None => (factor, 1),
        };
        let base = match name {
            "kg" => Dimension::MASS,
            "m" => Dimension::LENGTH,
            "s" => Dimension::new(0, 0, 1),
            "N" => Dimension::new(1, 1, -2),
            "J" => Dimension::new(1, 2, -2),
            "rad" | "1" => Dimension::NONE,
            other => {
                return Err(format!(
                "expected a unit made of kg, m, s, N, J, rad or 1 in \"{whole}\", found `{other}`"
            ))
            }
        };
        dim = dim * base.powi(exponent);
    }
    Ok(dim)
}

impl std::ops::Mul for Dimension {
    type Output = Dimension;
    /// Dimension of a product.
    fn mul(self, other: Dimension) -> Dimension {
        Dimension::new(
            self.mass + other.mass,
            self.length + other.length,
            self.time + other.time,
        )
    }
}

impl std::ops::Div for Dimension {
    type Output = Dimension;
    /// Dimension of a quotient.
    fn div(self, other: Dimension) -> Dimension {
        self * other.powi(-1)
    }
}

impl fmt::Display for Dimension {
    /// Prints the dimension in SI base units, e.g. `kg m^2 s^-2`, or `1` for a pure number.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut parts = Vec::new();
        for (name, exp) in [("kg", self.mass), ("m", self.length), ("s", self.time)] {
            match exp {
                0 => {}
                1 => parts.push(name.to_string()),
                n => parts.push(format!("{name}^{n}")),
            }
        }
        if parts.is_empty() {
            write!(f, "1")
        } else {
            write!(f, "{}", parts.join(" "))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_units_of_table_one() {
        assert_eq!(Dimension::parse_unit("kg"), Ok(Dimension::MASS));
        assert_eq!(Dimension::parse_unit("kg m^2"), Ok(Dimension::INERTIA));
        assert_eq!(Dimension::parse_unit("m/s^2"), Ok(Dimension::ACCELERATION));
        assert_eq!(
            Dimension::parse_unit("N/m"),
            Ok(Dimension::LINEAR_STIFFNESS)
        );
        assert_eq!(
            Dimension::parse_unit("N m/rad"),
            Ok(Dimension::TORSIONAL_STIFFNESS)
        );
        assert_eq!(Dimension::parse_unit("rad"), Ok(Dimension::NONE));
        assert_eq!(Dimension::parse_unit("1"), Ok(Dimension::NONE));
        assert_eq!(Dimension::parse_unit("kg*m^2"), Ok(Dimension::INERTIA));
    }

    #[test]
    fn rejects_unknown_and_malformed_units() {
        assert!(Dimension::parse_unit("furlong")
            .unwrap_err()
            .contains("found `furlong`"));
        assert!(Dimension::parse_unit("m^x")
            .unwrap_err()
            .contains("exponent"));
        assert!(Dimension::parse_unit("").is_err());
        assert!(Dimension::parse_unit("m/").is_err());
        assert!(Dimension::parse_unit("m/s/s").is_err());
    }

    #[test]
    fn arithmetic_and_display() {
        let force = Dimension::MASS * Dimension::ACCELERATION;
        assert_eq!(force.to_string(), "kg m s^-2");
        assert_eq!(Dimension::INERTIA.sqrt(), None);
        assert_eq!(Dimension::LENGTH.powi(2).sqrt(), Some(Dimension::LENGTH));
        assert_eq!(Dimension::NONE.to_string(), "1");
    }
}
