//! Physical quantities as they appear in configuration files: a number followed by its unit,
//! e.g. `"25.4 mm"`, `"207 GPa"`, `"1620 rpm"`. Every quantity is stored in SI (m, rad, Pa,
//! kg/m³, N/m, N·m, rad/s, s); the unit in the file is mandatory so that a bare `25.4` cannot
//! silently mean metres or millimetres.

use serde::de::{self, Deserializer, Visitor};
use serde::{Deserialize, Serialize, Serializer};
use std::fmt;

/// Parses `"<number> <unit>"` against a table of (unit spelling, factor to SI).
fn parse_quantity(text: &str, dimension: &str, units: &[(&str, f64)]) -> Result<f64, String> {
    let text = text.trim();
    let split = text
        .find(|c: char| !(c.is_ascii_digit() || matches!(c, '+' | '-' | '.' | 'e' | 'E')))
        .unwrap_or(text.len());
    // "1e" followed by a unit starting with 'e' cannot occur in our tables, so the greedy split is safe.
    let (number, unit) = text.split_at(split);
    let accepted = || units.iter().map(|(u, _)| *u).collect::<Vec<_>>().join(", ");
    let value: f64 = number.trim().parse().map_err(|_| {
        format!(
            "`{text}` is not a {dimension}: expected a number followed by a unit ({})",
            accepted()
        )
    })?;
    let unit = unit.trim();
    if unit.is_empty() {
        return Err(format!(
            "`{text}` has no unit: a {dimension} needs one of {}",
            accepted()
        ));
    }
    let factor = units
        .iter()
        .find(|(u, _)| *u == unit)
        .map(|(_, f)| *f)
        .ok_or_else(|| {
            format!(
                "unit `{unit}` is not a {dimension} unit: use one of {}",
                accepted()
            )
        })?;
    if !value.is_finite() {
        return Err(format!("`{text}` is not finite"));
    }
    // Submultiples (mm, µm, ms) divide by the integral reciprocal, so that "25 um" is the
    // closest double to 25e-6 rather than 25 × (the double nearest 1e-6).
    let reciprocal = (1.0 / factor).round();
    if factor < 1.0 && (reciprocal * factor - 1.0).abs() < 1e-12 {
        Ok(value / reciprocal)
    } else {
        Ok(value * factor)
    }
}

macro_rules! quantity {
    ($(#[$doc:meta])* $name:ident, $dimension:literal, $si:literal, [$(($unit:literal, $factor:expr)),+ $(,)?]) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, PartialOrd, Default)]
        pub struct $name(pub f64);

        impl $name {
            /// Accepted unit spellings and their factors to SI.
            pub const UNITS: &'static [(&'static str, f64)] = &[$(($unit, $factor)),+];
            /// The SI unit the value is stored in.
            pub const SI_UNIT: &'static str = $si;
            /// Value in SI units.
            pub fn si(self) -> f64 {
                self.0
            }
            /// Parses `"<number> <unit>"`.
            pub fn parse(text: &str) -> Result<Self, String> {
                parse_quantity(text, $dimension, Self::UNITS).map($name)
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "{} {}", self.0, $si)
            }
        }

        impl Serialize for $name {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.serialize_str(&self.to_string())
            }
        }

        impl<'de> Deserialize<'de> for $name {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                struct V;
                impl Visitor<'_> for V {
                    type Value = $name;
                    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                        write!(f, "a {} with its unit, e.g. \"1 {}\"", $dimension, $si)
                    }
                    fn visit_str<E: de::Error>(self, v: &str) -> Result<$name, E> {
                        $name::parse(v).map_err(E::custom)
                    }
                    fn visit_f64<E: de::Error>(self, v: f64) -> Result<$name, E> {
                        Err(E::custom(format!(
                            "`{v}` has no unit: a {} needs one of {}",
                            $dimension,
                            $name::UNITS.iter().map(|(u, _)| *u).collect::<Vec<_>>().join(", ")
                        )))
                    }
                    fn visit_i64<E: de::Error>(self, v: i64) -> Result<$name, E> {
                        self.visit_f64(v as f64)
                    }
                    fn visit_u64<E: de::Error>(self, v: u64) -> Result<$name, E> {
                        self.visit_f64(v as f64)
                    }
                }
                d.deserialize_any(V)
            }
        }
    };
}

const DEG: f64 = std::f64::consts::PI / 180.0;
const RPM: f64 = 2.0 * std::f64::consts::PI / 60.0;

quantity!(
    /// Length [m].
    Length, "length", "m",
    [("m", 1.0), ("mm", 1e-3), ("um", 1e-6), ("µm", 1e-6), ("in", 0.0254)]
);
quantity!(
    /// Plane angle [rad].
    Angle, "angle", "rad",
    [("rad", 1.0), ("deg", DEG), ("°", DEG)]
);
quantity!(
    /// Pressure or elastic modulus [Pa].
    Pressure, "pressure", "Pa",
    [("Pa", 1.0), ("kPa", 1e3), ("MPa", 1e6), ("GPa", 1e9), ("N/m^2", 1.0), ("N/mm^2", 1e6)]
);
quantity!(
    /// Mass density [kg/m³].
    Density, "density", "kg/m^3",
    [("kg/m^3", 1.0), ("kg/m³", 1.0), ("g/cm^3", 1e3)]
);
quantity!(
    /// Mass [kg].
    Mass, "mass", "kg",
    [("kg", 1.0), ("g", 1e-3)]
);
quantity!(
    /// Polar mass moment of inertia [kg·m²].
    Inertia, "moment of inertia", "kg*m^2",
    [("kg*m^2", 1.0), ("kg·m²", 1.0), ("kg m^2", 1.0)]
);
quantity!(
    /// Translational stiffness [N/m].
    LinearStiffness, "translational stiffness", "N/m",
    [("N/m", 1.0), ("N/mm", 1e3), ("N/um", 1e6), ("N/µm", 1e6)]
);
quantity!(
    /// Torsional stiffness [N·m/rad].
    TorsionalStiffness, "torsional stiffness", "N*m/rad",
    [("N*m/rad", 1.0), ("N·m/rad", 1.0), ("N m/rad", 1.0)]
);
quantity!(
    /// Torque [N·m].
    Torque, "torque", "N*m",
    [("N*m", 1.0), ("N·m", 1.0), ("N m", 1.0), ("Nm", 1.0), ("kN*m", 1e3)]
);
quantity!(
    /// Angular velocity [rad/s].
    AngularVelocity, "angular velocity", "rad/s",
    [("rad/s", 1.0), ("rpm", RPM), ("deg/s", DEG)]
);
quantity!(
    /// Time [s].
    Time, "time", "s",
    [("s", 1.0), ("ms", 1e-3), ("us", 1e-6), ("µs", 1e-6)]
);
quantity!(
    /// Rate, e.g. Rayleigh's mass-proportional coefficient [1/s].
    Rate, "rate", "1/s",
    [("1/s", 1.0), ("Hz", 1.0)]
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_numbers_with_units_into_si() {
        assert_eq!(Length::parse("25.4 mm").unwrap().si(), 0.0254);
        assert_eq!(Length::parse("1 in").unwrap().si(), 0.0254);
        assert_eq!(Pressure::parse("207 GPa").unwrap().si(), 207e9);
        assert_eq!(LinearStiffness::parse("87.6e6 N/m").unwrap().si(), 87.6e6);
        assert!(
            (AngularVelocity::parse("60 rpm").unwrap().si() - 2.0 * std::f64::consts::PI).abs()
                < 1e-12
        );
        assert!((Angle::parse("180 deg").unwrap().si() - std::f64::consts::PI).abs() < 1e-15);
        assert_eq!(Time::parse("1e-4 s").unwrap().si(), 1e-4);
        assert_eq!(Length::parse("25 um").unwrap().si(), 25e-6);
        assert_eq!(Time::parse("2.5 ms").unwrap().si(), 2.5e-3);
    }

    #[test]
    fn missing_or_wrong_unit_is_named() {
        assert_eq!(
            Length::parse("25.4").unwrap_err(),
            "`25.4` has no unit: a length needs one of m, mm, um, µm, in"
        );
        assert_eq!(
            Length::parse("25.4 kg").unwrap_err(),
            "unit `kg` is not a length unit: use one of m, mm, um, µm, in"
        );
    }
}
