//! Configuration of a planetary gearbox: serde structs, embedded presets and `validate()`.
//!
//! Every dimensional value carries its unit in the file (see [`crate::units`]); in memory it is
//! SI. Unknown fields are rejected. `validate()` checks each field against its valid range and
//! names the field; consistency between fields that needs geometry (base pitch, assembly,
//! planet clearance) is checked by [`crate::geometry::GearSet::new`].
//!
//! Frame and sign conventions (also in README.md): the global frame has its origin on the
//! carrier axis; angles and rotations are positive in the direction of the input (sun) rotation,
//! which is clockwise in the paper's Fig. 1 as seen from the front. Planet angles are measured
//! from the global x axis in that direction; planet 1 is the first in the list.
//!
//! Here: the whole configuration, the presets, loading and error formatting; the sections'
//! structs are in `sections` and `solver`, the valid ranges in `ranges`, the checks in
//! `validate`.

use serde::{Deserialize, Serialize};
use std::path::Path;

pub mod modes;
mod ranges;
mod sections;
mod solver;
mod validate;

pub use modes::ModesSettings;
pub use ranges::{
    DENSITY_RANGE, HHT_ALPHA_RANGE, MASS_COEFFICIENT_RANGE, MAX_BEARING_STIFFNESS,
    MAX_CARRIER_INERTIA, MAX_FACE_WIDTH, MAX_GEAR_DIAMETER, MAX_INPUT_SPEED, MAX_INPUT_TORQUE,
    MAX_MODULE, STIFFNESS_COEFFICIENT_RANGE, TIME_STEP_RANGE, YOUNGS_MODULUS_RANGE, in_range,
    input_torque_is_valid, input_torque_range,
};
pub use sections::{
    Bearing, Bearings, Carrier, CarrierSupport, Cutters, Damping, ExternalGear, Gears, Layout,
    Material, MeshData, Meshes, OperatingPoint, RackCutter, RingGear, ShaperCutter,
};
pub use solver::{FeSettings, PlaneModel, ReferenceTier, Scheme, Solver, Tier};
use validate::Checker;

/// The default preset: the OH-58 Kiowa planetary with four planets (paper Table 1).
pub const OH58_4PLANET_YAML: &str = include_str!("../../../../config/oh58-4planet.yaml");
/// The OH-58 planetary with three equally spaced planets.
pub const OH58_3PLANET_YAML: &str = include_str!("../../../../config/oh58-3planet.yaml");

/// Why a configuration was rejected. Every variant names the field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigError {
    #[error("config file {path}: {message}")]
    Io { path: String, message: String },
    #[error("config field `{field}`: {message}")]
    Parse { field: String, message: String },
    #[error("config field `{field}` = {value} is out of range: valid range is {range}")]
    OutOfRange {
        field: String,
        value: String,
        range: String,
    },
    #[error("config field `{field}`: {message}")]
    Inconsistent { field: String, message: String },
}

/// A whole gearbox: gears, material, meshes, cutters, layout, supports, damping and the
/// nominal operating point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GearboxConfig {
    /// Human-readable name of the gearbox.
    pub name: String,
    pub gears: Gears,
    pub material: Material,
    pub meshes: Meshes,
    pub cutters: Cutters,
    pub layout: Layout,
    pub bearings: Bearings,
    /// The carrier's mass properties: required when the carrier sits on a bearing, absent when
    /// it is held (`bearings.carrier: fixed`), where they play no part.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub carrier: Option<Carrier>,
    pub damping: Damping,
    pub operating_point: OperatingPoint,
    pub solver: Solver,
    /// Finite-element settings of the gear bodies (optional; defaults below).
    #[serde(default)]
    pub fe: FeSettings,
    /// Overrides of the lumped modal model of `gearbox-twin modes` (optional; see
    /// [`modes`]). The dynamic model ignores it.
    #[serde(default, skip_serializing_if = "ModesSettings::is_empty")]
    pub modes: ModesSettings,
}

impl GearboxConfig {
    /// The embedded default (OH-58, four planets).
    pub fn default_preset() -> GearboxConfig {
        // The embedded preset is tested to parse and validate; failing here is a build defect.
        Self::from_yaml_str(OH58_4PLANET_YAML)
            .expect("embedded preset config/oh58-4planet.yaml is valid")
    }

    /// Parses YAML and validates every field.
    pub fn from_yaml_str(text: &str) -> Result<GearboxConfig, Vec<ConfigError>> {
        // Screened before parsing: the parser's time grows with the nesting depth.
        crate::files::check_yaml_nesting(text).map_err(|message| {
            vec![ConfigError::Parse {
                field: "(document)".into(),
                message,
            }]
        })?;
        let deserializer = serde_yaml_ng::Deserializer::from_str(text);
        let config: GearboxConfig =
            serde_path_to_error::deserialize(deserializer).map_err(|e| {
                let (field, message) = describe_path_error(&e);
                vec![ConfigError::Parse { field, message }]
            })?;
        config.validate()?;
        Ok(config)
    }

    /// Reads, parses and validates a file.
    pub fn from_file(path: &Path) -> Result<GearboxConfig, Vec<ConfigError>> {
        let text = crate::files::read_text(path, crate::files::MAX_YAML_FILE_BYTES).map_err(
            |message| {
                vec![ConfigError::Io {
                    path: path.display().to_string(),
                    message,
                }]
            },
        )?;
        Self::from_yaml_str(&text)
    }
}

/// The field path and message of a YAML deserialisation error. serde_yaml_ng prefixes the path
/// itself and appends " at line L column C": keep the position (it helps find the spot), drop
/// the repeated path.
pub fn describe_path_error(
    e: &serde_path_to_error::Error<serde_yaml_ng::Error>,
) -> (String, String) {
    let field = e.path().to_string();
    let inner = e.inner().to_string();
    let message = match inner.split_once(": ") {
        Some((head, rest)) if field.starts_with(head) => rest.to_string(),
        _ => inner.clone(),
    };
    (field, message)
}

/// Formats a list of errors one per line, for the CLI.
pub fn format_errors(errors: &[ConfigError]) -> String {
    errors
        .iter()
        .map(|e| format!("error: {e}"))
        .collect::<Vec<_>>()
        .join("\n")
}
