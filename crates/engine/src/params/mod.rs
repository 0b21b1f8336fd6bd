//! The node's settings as ROS parameters: one registry ([`SPECS`]) from which everything about
//! a parameter comes (the node's declarations, the descriptors `describe_parameters` answers,
//! get, set and check, the params YAML file), each entry holding the parameter's name, what it
//! does and its unit, its range (the configuration's own constants where the configuration has
//! the quantity), the part of the engine a change affects (read-only: read at start), and typed
//! accessors of its field in [`ParamSet`]. Validation names the parameter and its range; an
//! unknown name is an error naming it. The params file is ROS 2's (`/**: ros__parameters:` or
//! `<node name>: ros__parameters:`).
//!
//! Nothing here touches DDS: `node` declares the table with ros2-client, runs [`ParamSet::check`]
//! as the parameter validator and [`ParamSet::apply`] when a value is set.
//!
//! Here: [`ParamSet`], the typed values and their get/check/apply (260 lines of code; its
//! unit tests take the file just past 600). The settings types are in `settings`, the value and
//! descriptor types in `value`, the table in `registry`, the params file in `file`.

mod file;
mod registry;
mod settings;
mod value;

pub use file::{Sections, fully_qualified, node_key_matches, read_params_file, yaml_use_sim_time};
use file::{flatten, parse_sections, read_file_text, yaml_value};
pub use registry::{Access, Gear, ParamSpec, Range, SPECS, spec_of, use_sim_time};
pub use settings::{IdentifyParams, InputParams, InputSource, ModelSettings, TwinSettings};
pub use value::{Descriptor, NumericRange, ParamChange, ParamError, ParamKind, ParamValue};

use gearbox_core::config::GearboxConfig;
use gearbox_core::manufacturing::ManufacturingErrors;

/// Every parameter's current value, typed.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamSet {
    pub settings: TwinSettings,
    pub model: ModelSettings,
    pub errors: ManufacturingErrors,
    pub frame_id: String,
    /// `hardware_id` of the `/diagnostics` statuses.
    pub hardware_id: String,
    /// The live estimator (`identify.*`).
    pub identify: IdentifyParams,
    /// The input topics (`input_source`, `joint_state.*`, `measured.*`).
    pub inputs: InputParams,
    planets: usize,
    sun_teeth: usize,
    ring_teeth: usize,
}

impl ParamSet {
    /// Defaults for a gear set of `cfg` (model settings from the configuration).
    pub fn new(cfg: &GearboxConfig, planets: usize, sun_teeth: usize, ring_teeth: usize) -> Self {
        ParamSet {
            settings: TwinSettings::default(),
            model: ModelSettings::of(cfg),
            errors: ManufacturingErrors::default(),
            frame_id: "gearbox".into(),
            hardware_id: cfg.name.clone(),
            identify: IdentifyParams::default(),
            inputs: InputParams::default(),
            planets,
            sun_teeth,
            ring_teeth,
        }
    }

    /// The current value of every parameter, in [`SPECS`] order.
    pub fn values(&self) -> Vec<(&'static str, ParamValue)> {
        SPECS.iter().map(|s| (s.name, s.get(self))).collect()
    }

    /// The value of `name`.
    pub fn get(&self, name: &str) -> Option<ParamValue> {
        spec_of(name).map(|s| s.get(self))
    }

    /// The number of teeth of `gear`.
    fn teeth(&self, gear: Gear) -> usize {
        match gear {
            Gear::Sun => self.sun_teeth,
            Gear::Ring => self.ring_teeth,
        }
    }

    /// The descriptor of `name` (also `use_sim_time`): description, constraints, read-only flag
    /// and numeric range, with the tooth ranges of this gear set (first_tooth < teeth,
    /// tooth_count <= teeth) and its planet count.
    pub fn descriptor(&self, name: &str) -> Option<Descriptor> {
        if name == use_sim_time::NAME {
            return Some(Descriptor {
                name: use_sim_time::NAME,
                kind: ParamKind::Bool,
                description: use_sim_time::DESCRIPTION,
                constraints: use_sim_time::CONSTRAINTS.into(),
                read_only: false,
                range: NumericRange::None,
            });
        }
        let s = spec_of(name)?;
        let (range, constraints) = match (s.range, s.kind()) {
            (Range::Tooth(gear), _) => {
                let last = self.teeth(gear) as i64 - 1;
                (
                    NumericRange::Integer { from: 0, to: last },
                    format!("0 <= value <= {last} (a tooth of the gear)"),
                )
            }
            (Range::TeethCount(gear), _) => {
                let teeth = self.teeth(gear) as i64;
                (
                    NumericRange::Integer { from: 0, to: teeth },
                    format!("0 <= value <= {teeth} teeth"),
                )
            }
            (Range::Closed(from, to), ParamKind::Integer) => (
                NumericRange::Integer {
                    from: from as i64,
                    to: to as i64,
                },
                s.constraints.to_string(),
            ),
            (Range::Closed(from, to), ParamKind::DoubleArray) => (
                NumericRange::FloatingPoint { from, to },
                format!("{} ({} planets)", s.constraints, self.planets),
            ),
            (Range::Closed(from, to), ParamKind::Double) => (
                NumericRange::FloatingPoint { from, to },
                s.constraints.to_string(),
            ),
            (Range::Closed(..), ParamKind::String | ParamKind::Bool) | (Range::None, _) => {
                (NumericRange::None, s.constraints.to_string())
            }
        };
        Some(Descriptor {
            name: s.name,
            kind: s.kind(),
            description: s.description,
            constraints,
            read_only: s.read_only(),
            range,
        })
    }

    /// Whether `value` would be accepted for `name` (nothing changes).
    pub fn check(&self, name: &str, value: &ParamValue) -> Result<ParamChange, ParamError> {
        self.clone().apply(name, value)
    }

    /// Sets `name` to `value` after checking its type and range; on error nothing changes.
    pub fn apply(&mut self, name: &str, value: &ParamValue) -> Result<ParamChange, ParamError> {
        let spec = spec_of(name).ok_or_else(|| ParamError::Unknown { name: name.into() })?;
        self.apply_spec(spec, value)
    }

    /// [`Self::apply`] of the parameter of `spec`: its own range, then (for a manufacturing
    /// error) the error set as a whole against this gear set.
    fn apply_spec(
        &mut self,
        spec: &ParamSpec,
        value: &ParamValue,
    ) -> Result<ParamChange, ParamError> {
        let mut next = self.clone();
        spec.set(&mut next, value)?;
        if spec.change == ParamChange::Errors {
            next.errors
                .validate(self.planets, self.sun_teeth, self.ring_teeth)
                .map_err(|e| ParamError::OutOfRange {
                    name: format!("errors.{}", e.field),
                    value: e.value,
                    range: e.range,
                })?;
        }
        *self = next;
        Ok(spec.change)
    }

    /// Reads and applies the params YAML file at `path` ([`Self::apply_yaml`]); returns its
    /// `use_sim_time`, if given.
    pub fn apply_file(
        &mut self,
        path: &std::path::Path,
        node_name: &str,
        namespace: &str,
    ) -> Result<Option<bool>, ParamError> {
        let shown = path.display().to_string();
        let text = read_file_text(path, &shown)?;
        let (_, use_sim_time) = self.apply_sections(&text, &shown, node_name, namespace)?;
        Ok(use_sim_time)
    }

    /// Applies a params YAML file: the `ros__parameters` of every section whose node-name key
    /// matches the node as rcl matches it ([`node_key_matches`]: `/**`, `/**/<name>`,
    /// `/<ns>/*`, `/<ns>/<name>`, a bare `<name>` only in the root namespace; nested namespace
    /// keys joined with `/`), in file order, nested parameter mappings joined with `.`.
    /// Unknown parameters and bad values are errors naming the parameter.
    pub fn apply_yaml(
        &mut self,
        text: &str,
        path: &str,
        node_name: &str,
        namespace: &str,
    ) -> Result<Vec<&'static str>, ParamError> {
        Ok(self.apply_sections(text, path, node_name, namespace)?.0)
    }

    /// [`Self::apply_yaml`], also returning the `use_sim_time` of this node's sections: a
    /// boolean, or refused like every other wrongly typed parameter (`1` and `"yes please"`
    /// were taken as false, issue 20 item 5).
    fn apply_sections(
        &mut self,
        text: &str,
        path: &str,
        node_name: &str,
        namespace: &str,
    ) -> Result<(Vec<&'static str>, Option<bool>), ParamError> {
        let mut set = Vec::new();
        let mut use_sim_time = None;
        for section in parse_sections(text, path, node_name, namespace)? {
            if section.ours {
                let (names, sim) = self.apply_values(&section.params, &[])?;
                set.extend(names);
                use_sim_time = sim.or(use_sim_time);
            }
        }
        Ok((set, use_sim_time))
    }

    /// Applies the parameter mapping `params` (a section's `ros__parameters`, or the YAML value
    /// of a `-p` override, whose name is `prefix`); returns the names set and `use_sim_time`.
    pub fn apply_values(
        &mut self,
        params: &serde_yaml_ng::Value,
        prefix: &[&str],
    ) -> Result<(Vec<&'static str>, Option<bool>), ParamError> {
        let mut flat = Vec::new();
        flatten(&prefix.join("."), params, &mut flat);
        let mut set = Vec::new();
        let mut sim_time = None;
        for (name, value) in flat {
            if name == use_sim_time::NAME {
                // ros2-client's own parameter: the node applies it; its type is ours to
                // check (a YAML boolean: true / false).
                sim_time = Some(value.as_bool().ok_or_else(|| ParamError::Type {
                    name: name.clone(),
                    expected: ParamKind::Bool,
                    got: format!("{value:?} (valid: {})", use_sim_time::CONSTRAINTS),
                })?);
                continue;
            }
            let spec = spec_of(&name).ok_or_else(|| ParamError::Unknown { name: name.clone() })?;
            let value = yaml_value(&value).ok_or_else(|| ParamError::Type {
                name: name.clone(),
                expected: spec.kind(),
                got: format!("{value:?}"),
            })?;
            self.apply_spec(spec, &value)?;
            set.push(spec.name);
        }
        Ok((set, sim_time))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set() -> ParamSet {
        ParamSet::new(&GearboxConfig::default_preset(), 4, 27, 99)
    }

    #[test]
    fn every_spec_has_a_value_and_a_description() {
        let p = set();
        for s in SPECS {
            assert!(p.get(s.name).is_some(), "{}", s.name);
            assert!(!s.description.is_empty() && !s.constraints.is_empty());
        }
        assert_eq!(p.values().len(), SPECS.len());
        assert_eq!(p.get("solver.time_step"), Some(ParamValue::Double(1e-4)));
    }

    /// An unknown name is an error naming it, whatever its value (a params file's `null` too).
    #[test]
    fn an_unknown_name_is_an_error_naming_it() {
        let mut p = set();
        for v in [ParamValue::Double(1.0), ParamValue::Bool(true)] {
            assert_eq!(
                p.apply("publish_rat", &v).unwrap_err().to_string(),
                "unknown parameter `publish_rat`"
            );
        }
        for value in ["1.0", "~", "{a: 1}", "[x, 2]"] {
            let text =
                format!("/**:\n  ros__parameters:\n    residuals:\n      treshold: {value}\n");
            let e = p
                .apply_yaml(&text, "p.yaml", "gearbox_twin", "/")
                .unwrap_err()
                .to_string();
            let name = if value.starts_with('{') {
                "residuals.treshold.a"
            } else {
                "residuals.treshold"
            };
            assert_eq!(e, format!("unknown parameter `{name}`"), "{value}");
        }
        assert_eq!(p, set(), "nothing changed");
    }

    #[test]
    fn identify_parameters_are_read_only_checked_and_read_from_a_params_file() {
        let mut p = set();
        assert_eq!(p.identify, IdentifyParams::default());
        assert!(!p.identify.enabled);
        for name in [
            "identify.enabled",
            "identify.window",
            "identify.period",
            "identify.retune_fraction",
            "identify.tolerances",
        ] {
            assert!(p.descriptor(name).unwrap().read_only, "{name}");
        }
        assert_eq!(
            p.descriptor("identify.enabled").unwrap().kind,
            ParamKind::Bool
        );
        let text = "/**:\n  ros__parameters:\n    identify:\n      enabled: true\n      window: 3.0\n      tolerances: /tmp/t.yaml\n";
        p.apply_yaml(text, "p.yaml", "gearbox_twin", "/").unwrap();
        assert!(p.identify.enabled);
        assert_eq!(p.identify.window, 3.0);
        assert_eq!(p.identify.tolerances, "/tmp/t.yaml");
        let e = p
            .apply("identify.window", &ParamValue::Double(0.1))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("identify.window") && e.contains("0.5 <= value <= 30 s"),
            "{e}"
        );
        let e = p
            .apply("identify.period", &ParamValue::Double(2.0))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("identify.period") && e.contains("0.1 <= value <= 1 s"),
            "{e}"
        );
        let e = p
            .apply("identify.enabled", &ParamValue::Double(1.0))
            .unwrap_err()
            .to_string();
        assert!(e.contains("identify.enabled"), "{e}");
        assert_eq!(p.identify.window, 3.0, "a refused value changes nothing");
    }

    #[test]
    fn input_parameters_are_read_only_checked_and_read_from_a_params_file() {
        let mut p = set();
        assert_eq!(p.inputs, InputParams::default());
        assert_eq!(p.inputs.source, InputSource::OperatingPoint);
        for name in [
            "input_source",
            "joint_state.joint_name",
            "measured.wrench_topics",
        ] {
            assert!(p.descriptor(name).unwrap().read_only, "{name}");
        }
        assert_eq!(
            p.get("joint_state.joint_name"),
            Some(ParamValue::String("input_shaft".into()))
        );
        let text = "/**:\n  ros__parameters:\n    input_source: joint_states\n    joint_state:\n      joint_name: sun_shaft\n    measured:\n      wrench_topics: true\n";
        p.apply_yaml(text, "p.yaml", "gearbox_twin", "/").unwrap();
        assert_eq!(
            p.inputs,
            InputParams {
                source: InputSource::JointStates,
                joint_name: "sun_shaft".into(),
                wrench_topics: true,
            }
        );
        assert!(!p.identify.enabled, "another boolean is untouched");
        assert_eq!(
            p.apply("input_source", &ParamValue::String("joint_state".into()))
                .unwrap_err()
                .to_string(),
            "parameter `input_source` = \"joint_state\": valid range is operating_point or joint_states"
        );
        assert_eq!(
            p.apply(
                "joint_state.joint_name",
                &ParamValue::String("sun shaft".into())
            )
            .unwrap_err()
            .to_string(),
            "parameter `joint_state.joint_name` = \"sun shaft\": valid range is a joint name: non-empty, no whitespace"
        );
        assert!(
            p.apply("measured.wrench_topics", &ParamValue::Double(1.0))
                .is_err()
        );
        assert_eq!(
            p.inputs.joint_name, "sun_shaft",
            "a refused value changes nothing"
        );
    }

    /// The parameters that set a configuration quantity take the config's one range (issue 20,
    /// item 6): a value `config check` refuses is refused here, and the reverse; the text a ROS
    /// user reads states the same bounds. Each range's ends are accepted, a step past them not.
    #[test]
    fn model_parameters_use_the_configs_ranges() {
        use gearbox_core::config as c;
        for (name, range, text) in [
            (
                "solver.time_step",
                c::TIME_STEP_RANGE,
                "1e-6 <= value <= 1e-3 s",
            ),
            ("solver.hht_alpha", c::HHT_ALPHA_RANGE, "-1/3 <= value <= 0"),
            (
                "damping.mass_coefficient",
                c::MASS_COEFFICIENT_RANGE,
                "0 <= value <= 1e5 1/s",
            ),
            (
                "damping.stiffness_coefficient",
                c::STIFFNESS_COEFFICIENT_RANGE,
                "0 <= value <= 1e-3 s",
            ),
            (
                "limits.max_input_speed",
                (1.0, c::MAX_INPUT_SPEED),
                "1 <= value <= 10000 rad/s",
            ),
        ] {
            let s = spec_of(name).unwrap();
            assert_eq!(s.range, Range::Closed(range.0, range.1), "{name}");
            assert_eq!(s.constraints, text, "{name}");
            let mut p = set();
            for ok in [range.0, range.1] {
                p.apply(name, &ParamValue::Double(ok))
                    .unwrap_or_else(|e| panic!("{name} = {ok}: {e}"));
            }
            for bad in [
                range.0 - range.0.abs().max(1e-9) * 1e-3,
                range.1 + range.1.abs().max(1e-9) * 1e-3,
                f64::NAN,
                f64::INFINITY,
            ] {
                let e = p.apply(name, &ParamValue::Double(bad)).unwrap_err();
                assert!(e.to_string().contains(text), "{name} = {bad}: {e}");
            }
        }
        // The config refuses what the parameter refuses: 1.5e-10 s (issue 20's example).
        let mut cfg = GearboxConfig::default_preset();
        cfg.solver.time_step = gearbox_core::units::Time(1.5e-10);
        let e = gearbox_core::config::format_errors(&cfg.validate().unwrap_err());
        assert!(
            e.contains("solver.time_step") && e.contains("[1e-6, 0.001] s"),
            "{e}"
        );
        let mut p = set();
        assert!(
            p.apply("solver.time_step", &ParamValue::Double(1.5e-10))
                .is_err()
        );
    }

    /// The torque limit's range is the one bound on |torque| (config::MAX_INPUT_TORQUE), and
    /// the text a ROS user reads states it.
    #[test]
    fn the_torque_limit_is_bounded_by_the_one_torque_bound() {
        let max = gearbox_core::config::MAX_INPUT_TORQUE;
        let s = spec_of("limits.max_input_torque").unwrap();
        assert_eq!(s.range, Range::Closed(1.0, max));
        assert_eq!(s.constraints, format!("1 <= value <= {max} N*m"));
        assert!(s.description.contains(&format!("{max} N*m")));
        let mut p = set();
        assert_eq!(
            p.get("limits.max_input_torque"),
            Some(ParamValue::Double(max))
        );
        assert!(
            p.apply("limits.max_input_torque", &ParamValue::Double(2000.0))
                .is_ok()
        );
        assert!(
            p.apply("limits.max_input_torque", &ParamValue::Double(max + 1.0))
                .is_err()
        );
    }

    #[test]
    fn descriptors_carry_description_range_and_read_only() {
        let p = set();
        let d = p.descriptor("publish_rate").unwrap();
        assert_eq!(d.kind, ParamKind::Double);
        assert!(d.description.starts_with("Publish windows per second [Hz]"));
        assert_eq!(
            d.range,
            NumericRange::FloatingPoint {
                from: 1.0,
                to: 1000.0
            }
        );
        assert_eq!(d.constraints, "1 <= value <= 1000 Hz");
        assert!(!d.read_only);
        assert!(p.descriptor("frame_id").unwrap().read_only);
        assert_eq!(p.descriptor("frame_id").unwrap().range, NumericRange::None);
        // Tooth ranges follow this gear set (27 sun teeth, 99 ring teeth).
        assert_eq!(
            p.descriptor("errors.sun_thickness.first_tooth")
                .unwrap()
                .range,
            NumericRange::Integer { from: 0, to: 26 }
        );
        assert_eq!(
            p.descriptor("errors.ring_thickness.tooth_count")
                .unwrap()
                .range,
            NumericRange::Integer { from: 0, to: 99 }
        );
        let u = p.descriptor("use_sim_time").unwrap();
        assert_eq!(u.kind, ParamKind::Bool);
        assert!(u.description.contains("/clock"));
        assert!(p.descriptor("nope").is_none());
        for s in SPECS {
            let d = p.descriptor(s.name).unwrap();
            assert_eq!(
                matches!(d.range, NumericRange::None),
                s.range == Range::None,
                "{}",
                s.name
            );
        }
    }

    #[test]
    fn values_are_checked_against_their_ranges() {
        let mut p = set();
        assert_eq!(
            p.apply("publish_rate", &ParamValue::Double(50.0)),
            Ok(ParamChange::Settings)
        );
        assert_eq!(p.settings.publish_rate, 50.0);
        let e = p
            .apply("publish_rate", &ParamValue::Double(0.0))
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "parameter `publish_rate` = 0: valid range is 1 <= value <= 1000 Hz"
        );
        assert_eq!(p.settings.publish_rate, 50.0);
        assert!(
            p.apply("publish_rate", &ParamValue::Double(f64::NAN))
                .is_err()
        );
        assert!(matches!(
            p.apply("publish_rate", &ParamValue::String("x".into())),
            Err(ParamError::Type { .. })
        ));
        assert_eq!(
            p.apply("solver.time_step", &ParamValue::Double(2.5e-5)),
            Ok(ParamChange::Model)
        );
        let e = p
            .apply(
                "errors.planet_tangential",
                &ParamValue::DoubleArray(vec![0.0; 5]),
            )
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "parameter `errors.planet_tangential` = 5 entries: valid range is at most one entry per planet (4)"
        );
        let e = p
            .apply(
                "errors.planet_tangential",
                &ParamValue::DoubleArray(vec![0.0, 2e-3]),
            )
            .unwrap_err();
        assert!(
            e.to_string()
                .starts_with("parameter `errors.planet_tangential[1]` = 0.002")
        );
        assert_eq!(
            p.apply(
                "errors.planet_tangential",
                &ParamValue::DoubleArray(vec![25e-6])
            ),
            Ok(ParamChange::Errors)
        );
        assert_eq!(p.errors.planet_tangential, vec![25e-6]);
        let e = p
            .apply("errors.sun_thickness.first_tooth", &ParamValue::Integer(27))
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "parameter `errors.sun_thickness` = first_tooth 27 tooth_count 0: valid range is first_tooth < 27 and tooth_count ≤ 27"
        );
        assert!(
            p.apply("input_mode", &ParamValue::String("spline".into()))
                .is_err()
        );
        assert!(p.apply("nope", &ParamValue::Double(1.0)).is_err());
    }
}
