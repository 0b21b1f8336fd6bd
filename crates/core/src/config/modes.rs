//! The optional `modes:` section: overrides of the lumped-parameter model that
//! `gearbox-twin modes` builds (the root package's `modes` driver and docs/modes.md).
//!
//! Every field is optional; what is left out comes from the dynamic model (FE mean mesh
//! stiffness, FE masses and inertias, the `bearings:` and `carrier:` sections, the geometry's
//! pressure angles and planet angles). The dynamic model itself ignores this section.
//!
//! ```yaml
//! modes:
//!   mesh_stiffness: {sun_planet: 5e8 N/m, ring_planet: 5e8 N/m}
//!   pressure_angles: {sun_planet: 24.6 deg, ring_planet: 24.6 deg}
//!   planet_angles: [0 deg, 120 deg, 240 deg]
//!   supports:
//!     sun: {translational: 1e8 N/m, torsional: 0 N*m/rad}
//!     ring: fixed                        # or {translational: ..., torsional: ...}
//!     carrier: {translational: 1e8 N/m, torsional: fixed}
//!     planet: {translational: 1e8 N/m}   # the planet bearings, on the carrier
//!   masses:
//!     sun: {mass: 0.4 kg, polar_moment_of_inertia: 1e-4 kg*m^2}
//! ```

use super::{Checker, ConfigError};
use crate::units::{Angle, Inertia, LinearStiffness, Mass, TorsionalStiffness};
use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::{Deserialize, Serialize, Serializer};
use std::fmt;

/// Overrides of the modal model. Empty (the default) means: the dynamic model as it is.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ModesSettings {
    pub mesh_stiffness: MeshPair<LinearStiffness>,
    pub pressure_angles: MeshPair<Angle>,
    /// Planet angles of the modal model [rad], 1 to 12 distinct angles in [0°, 360°); they
    /// set the planet count of the modal model (the dynamic model keeps `layout`). Unlike
    /// `layout.planet_angles` they need not be assemblable, so that equally spaced sets of any
    /// count can be studied with these gears.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub planet_angles: Option<Vec<Angle>>,
    pub supports: Supports,
    pub masses: Masses,
}

impl ModesSettings {
    /// True when nothing is overridden.
    pub fn is_empty(&self) -> bool {
        self == &ModesSettings::default()
    }
}

/// One value per mesh, each optional.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MeshPair<Q> {
    /// Sun–planet mesh (mean mesh stiffness [N/m], > 0; or pressure angle, in (0°, 45°)).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sun_planet: Option<Q>,
    /// Ring–planet mesh.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ring_planet: Option<Q>,
}

/// The support of each member. The planets' is their bearing on the carrier pin.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Supports {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sun: Option<Support>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ring: Option<Support>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub carrier: Option<Support>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub planet: Option<Support>,
}

/// How a member is held: `fixed` (both), or each of its translation (isotropic, x and y) and
/// its rotation held fixed or on a spring. A part left out keeps the model's default.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Support {
    pub translational: Option<Restraint<LinearStiffness>>,
    pub torsional: Option<Restraint<TorsionalStiffness>>,
}

/// A held coordinate: rigidly, or on a spring of stiffness ≥ 0 (zero: free).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Restraint<Q> {
    Fixed,
    Stiffness(Q),
}

/// Mass properties of each member, each optional.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Masses {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sun: Option<MassProperties>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ring: Option<MassProperties>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub carrier: Option<MassProperties>,
    /// Every planet (the planets are identical, as in Lin & Parker's model).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub planet: Option<MassProperties>,
}

#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MassProperties {
    /// Mass [kg], > 0.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass: Option<Mass>,
    /// Polar moment of inertia about the member's own axis [kg·m²], > 0.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub polar_moment_of_inertia: Option<Inertia>,
}

/// The stiffness quantities a [`Restraint`] can hold.
pub trait RestraintQuantity: Sized + Copy {
    /// What the file calls it, e.g. "translational stiffness".
    const WHAT: &'static str;
    const UNIT: &'static str;
    fn parse_text(text: &str) -> Result<Self, String>;
    fn si_value(self) -> f64;
    fn text(self) -> String;
}

impl RestraintQuantity for LinearStiffness {
    const WHAT: &'static str = "translational stiffness";
    const UNIT: &'static str = "N/m";
    fn parse_text(text: &str) -> Result<Self, String> {
        LinearStiffness::parse(text)
    }
    fn si_value(self) -> f64 {
        self.si()
    }
    fn text(self) -> String {
        self.to_string()
    }
}

impl RestraintQuantity for TorsionalStiffness {
    const WHAT: &'static str = "torsional stiffness";
    const UNIT: &'static str = "N*m/rad";
    fn parse_text(text: &str) -> Result<Self, String> {
        TorsionalStiffness::parse(text)
    }
    fn si_value(self) -> f64 {
        self.si()
    }
    fn text(self) -> String {
        self.to_string()
    }
}

impl<Q: RestraintQuantity> Restraint<Q> {
    /// The stiffness in SI, `None` when fixed.
    pub fn stiffness(self) -> Option<f64> {
        match self {
            Restraint::Fixed => None,
            Restraint::Stiffness(q) => Some(q.si_value()),
        }
    }
}

impl<Q: RestraintQuantity> Serialize for Restraint<Q> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Restraint::Fixed => s.serialize_str("fixed"),
            Restraint::Stiffness(q) => s.serialize_str(&q.text()),
        }
    }
}

impl<'de, Q: RestraintQuantity> Deserialize<'de> for Restraint<Q> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<Q>(std::marker::PhantomData<Q>);
        impl<Q: RestraintQuantity> Visitor<'_> for V<Q> {
            type Value = Restraint<Q>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "`fixed` or a {} with its unit", Q::WHAT)
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
                if v.trim() == "fixed" {
                    return Ok(Restraint::Fixed);
                }
                Q::parse_text(v)
                    .map(Restraint::Stiffness)
                    .map_err(|e| E::custom(format!("expected `fixed` or a {}: {e}", Q::WHAT)))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Self::Value, E> {
                // A bare number: the quantity parser's "has no unit" message.
                self.visit_str(&v.to_string())
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Self::Value, E> {
                self.visit_str(&v.to_string())
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Self::Value, E> {
                self.visit_str(&v.to_string())
            }
        }
        d.deserialize_any(V(std::marker::PhantomData))
    }
}

/// The map form of [`Support`].
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SupportParts {
    #[serde(default)]
    translational: Option<Restraint<LinearStiffness>>,
    #[serde(default)]
    torsional: Option<Restraint<TorsionalStiffness>>,
}

impl Serialize for Support {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(None)?;
        if let Some(t) = &self.translational {
            m.serialize_entry("translational", t)?;
        }
        if let Some(t) = &self.torsional {
            m.serialize_entry("torsional", t)?;
        }
        m.end()
    }
}

impl<'de> Deserialize<'de> for Support {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Support;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(
                    f,
                    "`fixed` or a map with `translational` and/or `torsional` (each `fixed` or a stiffness)"
                )
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Support, E> {
                if v.trim() == "fixed" {
                    Ok(Support {
                        translational: Some(Restraint::Fixed),
                        torsional: Some(Restraint::Fixed),
                    })
                } else {
                    Err(E::custom(format!(
                        "`{v}`: expected `fixed` or a map with `translational` and/or `torsional`"
                    )))
                }
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Support, A::Error> {
                // Through the map's own deserializer, so that field paths and messages of the
                // parts survive (serde_path_to_error tracks the keys).
                let parts = SupportParts::deserialize(de::value::MapAccessDeserializer::new(map))?;
                Ok(Support {
                    translational: parts.translational,
                    torsional: parts.torsional,
                })
            }
        }
        d.deserialize_any(V)
    }
}

impl ModesSettings {
    /// Range checks of every given value (the `modes.` field names).
    pub(super) fn check(&self, c: &mut Checker) {
        for (name, k) in [
            ("sun_planet", self.mesh_stiffness.sun_planet),
            ("ring_planet", self.mesh_stiffness.ring_planet),
        ] {
            if let Some(k) = k {
                c.positive(&format!("modes.mesh_stiffness.{name}"), k.si(), "N/m");
            }
        }
        for (name, a) in [
            ("sun_planet", self.pressure_angles.sun_planet),
            ("ring_planet", self.pressure_angles.ring_planet),
        ] {
            if let Some(a) = a {
                c.angle_within(&format!("modes.pressure_angles.{name}"), a, 0.0, 45.0);
            }
        }
        if let Some(angles) = &self.planet_angles {
            let n = angles.len();
            if !(1..=12).contains(&n) {
                c.push(ConfigError::OutOfRange {
                    field: "modes.planet_angles".into(),
                    value: format!("{n} planets"),
                    range: "1 to 12 planets".into(),
                });
            }
            for (i, a) in angles.iter().enumerate() {
                c.within(
                    &format!("modes.planet_angles[{i}]"),
                    a.si().to_degrees(),
                    0.0,
                    360.0,
                    "[0°, 360°)",
                    true,
                );
                // Two planets on one pin would be one planet with twice the stiffness.
                if let Some(j) = angles[..i]
                    .iter()
                    .position(|b| (a.si() - b.si()).abs() < 1e-9)
                {
                    c.push(ConfigError::Inconsistent {
                        field: format!("modes.planet_angles[{i}]"),
                        message: format!(
                            "{:.4}° repeats `modes.planet_angles[{j}]`; the angles must be distinct",
                            a.si().to_degrees()
                        ),
                    });
                }
            }
        }
        for (name, s) in [
            ("sun", self.supports.sun),
            ("ring", self.supports.ring),
            ("carrier", self.supports.carrier),
            ("planet", self.supports.planet),
        ] {
            let Some(s) = s else { continue };
            if let Some(k) = s.translational.and_then(Restraint::stiffness) {
                c.non_negative(&format!("modes.supports.{name}.translational"), k, "N/m");
            }
            if let Some(k) = s.torsional.and_then(Restraint::stiffness) {
                c.non_negative(&format!("modes.supports.{name}.torsional"), k, "N*m/rad");
            }
        }
        for (name, m) in [
            ("sun", self.masses.sun),
            ("ring", self.masses.ring),
            ("carrier", self.masses.carrier),
            ("planet", self.masses.planet),
        ] {
            let Some(m) = m else { continue };
            if let Some(mass) = m.mass {
                c.positive(&format!("modes.masses.{name}.mass"), mass.si(), "kg");
            }
            if let Some(j) = m.polar_moment_of_inertia {
                c.positive(
                    &format!("modes.masses.{name}.polar_moment_of_inertia"),
                    j.si(),
                    "kg*m^2",
                );
            }
        }
    }
}
