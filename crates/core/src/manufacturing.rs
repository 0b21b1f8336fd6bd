//! Manufacturing errors (paper §2) and how each enters the geometry.
//!
//! Sign conventions (README "Units and sign conventions"): positions are in the global frame,
//! angles positive in the direction of input rotation.
//! - sun / ring position error: the gear's axis displaced along global +x (fixed in space);
//! - planet pin radial error: pin moved away from the carrier axis; tangential error: pin moved
//!   against the direction of carrier rotation, so that the planet meets the sun's driving
//!   flanks before the others: the paper's "pushed ahead of the other planets", which then
//!   carries the highest load (a pin moved with the rotation unloads its planet);
//! - runout: the centre of the teeth offset from the gear's axis of rotation along the gear's
//!   own x axis (its tooth 0 axis), so the offset rotates with the gear;
//! - tooth thickness error: circular thickness at the reference circle larger than nominal,
//!   applied by rotating both flanks of a tooth outward about the gear centre by Δs/(2r).

use crate::units::Length;
use serde::{Deserialize, Serialize};

/// Largest magnitude of any single error accepted: the tight-mesh geometry stays assemblable
/// (flanks stay on their involutes, no tip-to-root interference) well beyond the 50 µm the paper
/// studies; 0.2 mm is under a third of the smallest tip clearance (0.65 mm, planet tip to ring
/// root).
pub const MAX_ERROR: f64 = 0.2e-3;

/// A thickness error on a contiguous run of teeth.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ToothRunError {
    /// Thickness increase at the reference circle [m].
    pub thickness: f64,
    /// Index of the first affected tooth.
    pub first_tooth: usize,
    /// Number of affected teeth (the paper: a contiguous quarter).
    pub tooth_count: usize,
}

/// The complete error set of a gearbox, in SI units.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ManufacturingErrors {
    /// Sun axis displacement along global x [m].
    pub sun_position_x: f64,
    /// Ring axis displacement along global x [m].
    pub ring_position_x: f64,
    /// Per planet: pin radial error [m] (missing planets: zero).
    pub planet_radial: Vec<f64>,
    /// Per planet: pin tangential error [m].
    pub planet_tangential: Vec<f64>,
    /// Sun runout (eccentricity along the sun's own x axis) [m].
    pub sun_runout: f64,
    /// Ring runout [m].
    pub ring_runout: f64,
    /// Per planet runout [m].
    pub planet_runout: Vec<f64>,
    /// Per planet: thickness error of all its teeth [m].
    pub planet_thickness: Vec<f64>,
    /// Thickness error on a run of sun teeth.
    pub sun_thickness: ToothRunError,
    /// Thickness error on a run of ring teeth.
    pub ring_thickness: ToothRunError,
}

/// Why an error set was rejected; names the field, its value and its valid range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("manufacturing error `{field}` = {value}: valid range is {range}")]
pub struct ErrorSetError {
    pub field: String,
    pub value: String,
    /// The valid range in words (e.g. "a finite value with |value| ≤ 200 µm").
    pub range: String,
}

impl ManufacturingErrors {
    /// Error of planet `i` (0-based) in a per-planet list, zero where not given.
    pub fn of(list: &[f64], i: usize) -> f64 {
        list.get(i).copied().unwrap_or(0.0)
    }

    /// Whether both sets put the same errors into the geometry: missing per-planet entries
    /// are zero, and a tooth run of zero thickness is no error wherever it lies.
    pub fn equivalent(&self, other: &Self) -> bool {
        let lists = |a: &[f64], b: &[f64]| {
            (0..a.len().max(b.len())).all(|i| Self::of(a, i) == Self::of(b, i))
        };
        let runs = |a: &ToothRunError, b: &ToothRunError| {
            a == b || (a.thickness == 0.0 && b.thickness == 0.0)
        };
        self.sun_position_x == other.sun_position_x
            && self.ring_position_x == other.ring_position_x
            && self.sun_runout == other.sun_runout
            && self.ring_runout == other.ring_runout
            && lists(&self.planet_radial, &other.planet_radial)
            && lists(&self.planet_tangential, &other.planet_tangential)
            && lists(&self.planet_runout, &other.planet_runout)
            && lists(&self.planet_thickness, &other.planet_thickness)
            && runs(&self.sun_thickness, &other.sun_thickness)
            && runs(&self.ring_thickness, &other.ring_thickness)
    }

    /// Checks sizes, finiteness and tooth ranges against a gear set with `planets` planets.
    pub fn validate(
        &self,
        planets: usize,
        sun_teeth: usize,
        ring_teeth: usize,
    ) -> Result<(), ErrorSetError> {
        let range = format!("a finite value with |value| ≤ {} µm", MAX_ERROR * 1e6);
        let check = |field: &str, v: f64| -> Result<(), ErrorSetError> {
            if v.is_finite() && v.abs() <= MAX_ERROR {
                Ok(())
            } else {
                Err(ErrorSetError {
                    field: field.into(),
                    value: format!("{v} m"),
                    range: range.clone(),
                })
            }
        };
        check("sun_position_x", self.sun_position_x)?;
        check("ring_position_x", self.ring_position_x)?;
        check("sun_runout", self.sun_runout)?;
        check("ring_runout", self.ring_runout)?;
        check("sun_thickness.thickness", self.sun_thickness.thickness)?;
        check("ring_thickness.thickness", self.ring_thickness.thickness)?;
        for (name, list) in [
            ("planet_radial", &self.planet_radial),
            ("planet_tangential", &self.planet_tangential),
            ("planet_runout", &self.planet_runout),
            ("planet_thickness", &self.planet_thickness),
        ] {
            if list.len() > planets {
                return Err(ErrorSetError {
                    field: name.into(),
                    value: format!("{} entries", list.len()),
                    range: format!("at most one entry per planet ({planets})"),
                });
            }
            for (i, &v) in list.iter().enumerate() {
                check(&format!("{name}[{i}]"), v)?;
            }
        }
        for (name, run, teeth) in [
            ("sun_thickness", &self.sun_thickness, sun_teeth),
            ("ring_thickness", &self.ring_thickness, ring_teeth),
        ] {
            if run.first_tooth >= teeth || run.tooth_count > teeth {
                return Err(ErrorSetError {
                    field: name.into(),
                    value: format!(
                        "first_tooth {} tooth_count {}",
                        run.first_tooth, run.tooth_count
                    ),
                    range: format!("first_tooth < {teeth} and tooth_count ≤ {teeth}"),
                });
            }
        }
        Ok(())
    }

    /// Thickness error of tooth `k` of a gear with `teeth` teeth under a run error.
    pub fn run_thickness(run: &ToothRunError, teeth: usize, k: usize) -> f64 {
        let offset = (k + teeth - run.first_tooth % teeth) % teeth;
        if offset < run.tooth_count {
            run.thickness
        } else {
            0.0
        }
    }
}

/// The file form of an error set (`simulate --errors F`, YAML with units), e.g.
/// `planet_tangential: [25 um]` or `sun_thickness: {thickness: 25 um, first_tooth: 0}`.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ErrorsFile {
    pub sun_position_x: Option<Length>,
    pub ring_position_x: Option<Length>,
    pub planet_radial: Vec<Length>,
    pub planet_tangential: Vec<Length>,
    pub sun_runout: Option<Length>,
    pub ring_runout: Option<Length>,
    pub planet_runout: Vec<Length>,
    pub planet_thickness: Vec<Length>,
    pub sun_thickness: Option<RunFile>,
    pub ring_thickness: Option<RunFile>,
}

/// A thickness error on a run of teeth, file form. `tooth_count` defaults to a quarter of the teeth.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunFile {
    pub thickness: Length,
    #[serde(default)]
    pub first_tooth: usize,
    pub tooth_count: Option<usize>,
}

impl ErrorsFile {
    /// Reads an errors file; a bad field is named with its path.
    pub fn from_file(path: &std::path::Path) -> Result<ErrorsFile, String> {
        let text = crate::files::read_text(path, crate::files::MAX_YAML_FILE_BYTES)
            .map_err(|e| format!("errors file {}: {e}", path.display()))?;
        crate::files::check_yaml_nesting(&text)
            .map_err(|e| format!("errors file {}: {e}", path.display()))?;
        let de = serde_yaml_ng::Deserializer::from_str(&text);
        serde_path_to_error::deserialize(de).map_err(|e| {
            let (field, message) = crate::config::describe_path_error(&e);
            format!("errors file {}: field `{field}`: {message}", path.display())
        })
    }

    /// Converts to SI, filling the quarter-of-the-teeth default of the paper.
    pub fn to_errors(&self, sun_teeth: usize, ring_teeth: usize) -> ManufacturingErrors {
        let si = |v: &Option<Length>| v.map(|l| l.si()).unwrap_or(0.0);
        let list = |v: &Vec<Length>| v.iter().map(|l| l.si()).collect::<Vec<_>>();
        let run = |r: &Option<RunFile>, teeth: usize| {
            r.as_ref()
                .map(|r| ToothRunError {
                    thickness: r.thickness.si(),
                    first_tooth: r.first_tooth,
                    tooth_count: r
                        .tooth_count
                        .unwrap_or((teeth as f64 / 4.0).round() as usize),
                })
                .unwrap_or_default()
        };
        ManufacturingErrors {
            sun_position_x: si(&self.sun_position_x),
            ring_position_x: si(&self.ring_position_x),
            planet_radial: list(&self.planet_radial),
            planet_tangential: list(&self.planet_tangential),
            sun_runout: si(&self.sun_runout),
            ring_runout: si(&self.ring_runout),
            planet_runout: list(&self.planet_runout),
            planet_thickness: list(&self.planet_thickness),
            sun_thickness: run(&self.sun_thickness, sun_teeth),
            ring_thickness: run(&self.ring_thickness, ring_teeth),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_form_converts_with_the_quarter_default() {
        let file: ErrorsFile = serde_yaml_ng::from_str(
            "planet_tangential: [25 um]\nsun_thickness: {thickness: 50 um, first_tooth: 3}\n",
        )
        .unwrap();
        let e = file.to_errors(27, 99);
        assert_eq!(e.planet_tangential, vec![25e-6]);
        assert_eq!(
            e.sun_thickness,
            ToothRunError {
                thickness: 50e-6,
                first_tooth: 3,
                tooth_count: 7
            }
        );
        assert_eq!(
            ManufacturingErrors::run_thickness(&e.sun_thickness, 27, 9),
            50e-6
        );
        assert_eq!(
            ManufacturingErrors::run_thickness(&e.sun_thickness, 27, 10),
            0.0
        );
        assert_eq!(
            ManufacturingErrors::run_thickness(&e.sun_thickness, 27, 2),
            0.0
        );
        e.validate(4, 27, 99).unwrap();
    }

    #[test]
    fn out_of_range_errors_name_the_field() {
        let e = ManufacturingErrors {
            planet_runout: vec![0.0, f64::NAN],
            ..Default::default()
        };
        assert_eq!(
            e.validate(4, 27, 99).unwrap_err().to_string(),
            "manufacturing error `planet_runout[1]` = NaN m: valid range is a finite value with |value| ≤ 200 µm"
        );
        let e = ManufacturingErrors {
            planet_radial: vec![0.0; 5],
            ..Default::default()
        };
        assert_eq!(
            e.validate(4, 27, 99).unwrap_err().to_string(),
            "manufacturing error `planet_radial` = 5 entries: valid range is at most one entry per planet (4)"
        );
        // The range is a field of its own: no caller parses it back out of the message.
        let e = e.validate(4, 27, 99).unwrap_err();
        assert_eq!(
            (e.field.as_str(), e.value.as_str(), e.range.as_str()),
            (
                "planet_radial",
                "5 entries",
                "at most one entry per planet (4)"
            )
        );
    }
}
