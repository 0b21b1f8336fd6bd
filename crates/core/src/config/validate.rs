//! [`GearboxConfig::validate`]: every field checked against its valid range, each violation
//! naming the field; the [`Checker`] that words the messages (also for `modes`).

use super::{
    CarrierSupport, ConfigError, DENSITY_RANGE, GearboxConfig, HHT_ALPHA_RANGE,
    MASS_COEFFICIENT_RANGE, MAX_BEARING_STIFFNESS, MAX_CARRIER_INERTIA, MAX_FACE_WIDTH,
    MAX_GEAR_DIAMETER, MAX_INPUT_SPEED, MAX_MODULE, STIFFNESS_COEFFICIENT_RANGE, TIME_STEP_RANGE,
    YOUNGS_MODULUS_RANGE, input_torque_is_valid, input_torque_range,
};
use crate::units::Angle;

impl GearboxConfig {
    /// Checks every field against its valid range; returns all violations.
    pub fn validate(&self) -> Result<(), Vec<ConfigError>> {
        let mut c = Checker::default();
        let g = &self.gears;
        c.bounded(
            "gears.face_width",
            g.face_width.si(),
            (0.0, MAX_FACE_WIDTH),
            true,
            "m",
        );
        for (name, gear) in [("sun", &g.sun), ("planet", &g.planet)] {
            c.int_at_least(&format!("gears.{name}.teeth"), gear.teeth, 6);
            c.bounded(
                &format!("gears.{name}.outer_diameter"),
                gear.outer_diameter.si(),
                (0.0, MAX_GEAR_DIAMETER),
                true,
                "m",
            );
            c.bounded(
                &format!("gears.{name}.root_diameter"),
                gear.root_diameter.si(),
                (0.0, MAX_GEAR_DIAMETER),
                true,
                "m",
            );
            c.bounded(
                &format!("gears.{name}.bore_diameter"),
                gear.bore_diameter.si(),
                (0.0, MAX_GEAR_DIAMETER),
                true,
                "m",
            );
            c.less(
                &format!("gears.{name}.root_diameter"),
                gear.root_diameter.si(),
                gear.outer_diameter.si(),
                &format!("gears.{name}.outer_diameter"),
            );
            c.less(
                &format!("gears.{name}.bore_diameter"),
                gear.bore_diameter.si(),
                gear.root_diameter.si(),
                &format!("gears.{name}.root_diameter"),
            );
        }
        c.int_at_least("gears.ring.teeth", g.ring.teeth, g.planet.teeth.max(6) + 10);
        c.bounded(
            "gears.ring.minor_diameter",
            g.ring.minor_diameter.si(),
            (0.0, MAX_GEAR_DIAMETER),
            true,
            "m",
        );
        c.less(
            "gears.ring.minor_diameter",
            g.ring.minor_diameter.si(),
            g.ring.root_diameter.si(),
            "gears.ring.root_diameter",
        );
        c.less(
            "gears.ring.root_diameter",
            g.ring.root_diameter.si(),
            g.ring.outer_diameter.si(),
            "gears.ring.outer_diameter",
        );

        let m = &self.material;
        c.bounded(
            "material.youngs_modulus",
            m.youngs_modulus.si(),
            YOUNGS_MODULUS_RANGE,
            false,
            "Pa",
        );
        c.within(
            "material.poissons_ratio",
            m.poissons_ratio,
            0.0,
            0.5,
            "[0, 0.5)",
            true,
        );
        c.bounded(
            "material.density",
            m.density.si(),
            DENSITY_RANGE,
            false,
            "kg/m^3",
        );

        for (name, mesh) in [
            ("sun_planet", &self.meshes.sun_planet),
            ("ring_planet", &self.meshes.ring_planet),
        ] {
            c.bounded(
                &format!("meshes.{name}.operating_module"),
                mesh.operating_module.si(),
                (0.0, MAX_MODULE),
                true,
                "m",
            );
            c.angle_within(
                &format!("meshes.{name}.operating_pressure_angle"),
                mesh.operating_pressure_angle,
                0.0,
                45.0,
            );
            // At most one module: a backlash that large leaves teeth of half their thickness;
            // no real mesh has a tenth of it.
            c.bounded(
                &format!("meshes.{name}.backlash"),
                mesh.backlash.si(),
                (0.0, MAX_MODULE),
                false,
                "m",
            );
            if mesh.backlash.si() > mesh.operating_module.si() {
                c.push(ConfigError::Inconsistent {
                    field: format!("meshes.{name}.backlash"),
                    message: format!(
                        "{:.4} mm must be at most `meshes.{name}.operating_module` = {:.4} mm",
                        mesh.backlash.si() * 1e3,
                        mesh.operating_module.si() * 1e3
                    ),
                });
            }
        }

        let rack = &self.cutters.rack;
        c.angle_within(
            "cutters.rack.pressure_angle",
            rack.pressure_angle,
            10.0,
            35.0,
        );
        c.within(
            "cutters.rack.addendum_coefficient",
            rack.addendum_coefficient,
            1.0,
            2.0,
            "(1, 2)",
            true,
        );
        c.within(
            "cutters.rack.tip_radius_coefficient",
            rack.tip_radius_coefficient,
            0.0,
            0.5,
            "[0, 0.5]",
            false,
        );
        let shaper = &self.cutters.ring_shaper;
        c.int_at_least("cutters.ring_shaper.teeth", shaper.teeth, 10);
        if shaper.teeth > g.ring.teeth - 10 {
            c.push(ConfigError::OutOfRange {
                field: "cutters.ring_shaper.teeth".into(),
                value: shaper.teeth.to_string(),
                range: format!("10 ≤ teeth ≤ gears.ring.teeth − 10 = {}", g.ring.teeth - 10),
            });
        }
        c.within(
            "cutters.ring_shaper.profile_shift",
            shaper.profile_shift,
            -1.0,
            1.0,
            "[-1, 1]",
            false,
        );
        c.within(
            "cutters.ring_shaper.addendum_coefficient",
            shaper.addendum_coefficient,
            1.0,
            2.0,
            "(1, 2)",
            true,
        );
        c.within(
            "cutters.ring_shaper.tip_radius_coefficient",
            shaper.tip_radius_coefficient,
            0.0,
            0.5,
            "[0, 0.5]",
            false,
        );

        let n = self.layout.planet_angles.len();
        if !(1..=12).contains(&n) {
            c.push(ConfigError::OutOfRange {
                field: "layout.planet_angles".into(),
                value: format!("{n} planets"),
                range: "1 to 12 planets".into(),
            });
        }
        for (i, a) in self.layout.planet_angles.iter().enumerate() {
            c.within(
                &format!("layout.planet_angles[{i}]"),
                a.si().to_degrees(),
                0.0,
                360.0,
                "[0°, 360°)",
                true,
            );
        }

        let bearings = [
            ("sun", Some(&self.bearings.sun)),
            ("carrier", self.bearings.carrier.bearing()),
            ("planet", Some(&self.bearings.planet)),
        ];
        for (name, b) in bearings
            .into_iter()
            .filter_map(|(name, b)| b.map(|b| (name, b)))
        {
            c.bounded(
                &format!("bearings.{name}.translational_stiffness"),
                b.translational_stiffness.si(),
                (0.0, MAX_BEARING_STIFFNESS),
                true,
                "N/m",
            );
            c.bounded(
                &format!("bearings.{name}.rotational_stiffness"),
                b.rotational_stiffness.si(),
                (0.0, MAX_BEARING_STIFFNESS),
                false,
                "N*m/rad",
            );
        }
        match (&self.bearings.carrier, &self.carrier) {
            (CarrierSupport::Bearing(_), Some(carrier)) => {
                c.bounded(
                    "carrier.mass",
                    carrier.mass.si(),
                    (0.0, MAX_CARRIER_INERTIA),
                    true,
                    "kg",
                );
                c.bounded(
                    "carrier.polar_moment_of_inertia",
                    carrier.polar_moment_of_inertia.si(),
                    (0.0, MAX_CARRIER_INERTIA),
                    true,
                    "kg*m^2",
                );
            }
            (CarrierSupport::Bearing(_), None) => c.push(ConfigError::Inconsistent {
                field: "carrier".into(),
                message: "required when the carrier sits on a bearing (`bearings.carrier` is a bearing): give `mass` (> 0 kg) and `polar_moment_of_inertia` (> 0 kg*m^2)".into(),
            }),
            (CarrierSupport::Fixed, Some(_)) => c.push(ConfigError::Inconsistent {
                field: "carrier".into(),
                message: "the carrier is held (`bearings.carrier: fixed`), so its mass plays no part: remove this section, or put the carrier on a bearing".into(),
            }),
            (CarrierSupport::Fixed, None) => {}
        }
        c.bounded(
            "damping.mass_coefficient",
            self.damping.mass_coefficient.si(),
            MASS_COEFFICIENT_RANGE,
            false,
            "1/s",
        );
        c.bounded(
            "damping.stiffness_coefficient",
            self.damping.stiffness_coefficient.si(),
            STIFFNESS_COEFFICIENT_RANGE,
            false,
            "s",
        );
        c.bounded(
            "operating_point.input_speed",
            self.operating_point.input_speed.si(),
            (0.0, MAX_INPUT_SPEED),
            false,
            "rad/s",
        );
        let torque = self.operating_point.input_torque.si();
        if !input_torque_is_valid(torque) {
            c.push(ConfigError::OutOfRange {
                field: "operating_point.input_torque".into(),
                value: format!("{} N*m", num(torque)),
                range: input_torque_range(),
            });
        }
        c.within(
            "solver.hht_alpha",
            self.solver.hht_alpha,
            HHT_ALPHA_RANGE.0,
            HHT_ALPHA_RANGE.1,
            "[-1/3, 0]",
            false,
        );
        let points = self.solver.reference.contact_points;
        if !((3..=41).contains(&points) && points % 2 == 1) {
            c.push(ConfigError::OutOfRange {
                field: "solver.reference.contact_points".into(),
                value: points.to_string(),
                range: "an odd integer in [3, 41]".into(),
            });
        }
        c.within(
            "solver.reference.band",
            self.solver.reference.band,
            1.0,
            6.0,
            "[1, 6] Hertz half-widths",
            false,
        );
        c.bounded(
            "solver.time_step",
            self.solver.time_step.si(),
            TIME_STEP_RANGE,
            false,
            "s",
        );
        let fe = &self.fe;
        for (field, value, lo, hi) in [
            ("fe.elements_across_tooth", fe.elements_across_tooth, 2, 64),
            ("fe.elements_along_flank", fe.elements_along_flank, 2, 128),
            ("fe.elements_along_fillet", fe.elements_along_fillet, 1, 64),
            ("fe.elements_on_root_land", fe.elements_on_root_land, 1, 32),
            ("fe.elements_in_rim", fe.elements_in_rim, 1, 64),
            ("fe.refined_teeth", fe.refined_teeth, 2, 10),
            ("fe.roll_samples", fe.roll_samples, 3, 200),
            ("fe.fillet_samples", fe.fillet_samples, 3, 200),
        ] {
            if !(lo..=hi).contains(&value) {
                c.push(ConfigError::OutOfRange {
                    field: field.into(),
                    value: value.to_string(),
                    range: format!("an integer in [{lo}, {hi}]"),
                });
            }
        }
        let h = fe.contact_depth.si();
        if !(h > 0.0 && h <= 3e-3) {
            c.push(ConfigError::OutOfRange {
                field: "fe.contact_depth".into(),
                value: format!("{h} m"),
                range: "0 m < contact_depth ≤ 0.003 m".into(),
            });
        }
        self.modes.check(&mut c);
        c.finish()
    }
}

/// A bound as messages print it: `1e-6`, `0.001`, `20`, `1.2e12`.
fn num(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e5 || v.abs() < 1e-3) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Collects range violations with uniform messages.
#[derive(Default)]
pub(super) struct Checker {
    errors: Vec<ConfigError>,
}

// `!(value > bound)` on purpose: a NaN must fail every check.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
impl Checker {
    pub(super) fn push(&mut self, e: ConfigError) {
        self.errors.push(e);
    }
    pub(super) fn finish(self) -> Result<(), Vec<ConfigError>> {
        if self.errors.is_empty() {
            Ok(())
        } else {
            Err(self.errors)
        }
    }
    /// `> 0` and finite (an inf after unit conversion is refused too).
    pub(super) fn positive(&mut self, field: &str, value: f64, unit: &str) {
        if !(value > 0.0 && value.is_finite()) {
            self.push(ConfigError::OutOfRange {
                field: field.into(),
                value: format!("{value} {unit}"),
                range: format!("> 0 {unit}"),
            });
        }
    }
    /// `≥ 0` and finite.
    pub(super) fn non_negative(&mut self, field: &str, value: f64, unit: &str) {
        if !(value >= 0.0 && value.is_finite()) {
            self.push(ConfigError::OutOfRange {
                field: field.into(),
                value: format!("{value} {unit}"),
                range: format!("≥ 0 {unit}"),
            });
        }
    }
    /// A finite `value` in `[lo, hi]` (`(lo, hi]` when `open_low`), stated as
    /// "a finite value in (lo, hi] unit". Finite after unit conversion: `1e306 GPa` is inf Pa.
    pub(super) fn bounded(
        &mut self,
        field: &str,
        value: f64,
        (lo, hi): (f64, f64),
        open_low: bool,
        unit: &str,
    ) {
        let low_ok = if open_low { value > lo } else { value >= lo };
        if !(value.is_finite() && low_ok && value <= hi) {
            let open = if open_low { '(' } else { '[' };
            self.push(ConfigError::OutOfRange {
                field: field.into(),
                value: format!("{} {unit}", num(value)),
                range: format!("a finite value in {open}{}, {}] {unit}", num(lo), num(hi)),
            });
        }
    }
    pub(super) fn int_at_least(&mut self, field: &str, value: i64, min: i64) {
        if value < min {
            self.push(ConfigError::OutOfRange {
                field: field.into(),
                value: value.to_string(),
                range: format!("an integer ≥ {min}"),
            });
        }
    }
    /// `open_high`: the upper bound is excluded.
    pub(super) fn within(
        &mut self,
        field: &str,
        value: f64,
        lo: f64,
        hi: f64,
        range: &str,
        open_high: bool,
    ) {
        let ok = value >= lo && if open_high { value < hi } else { value <= hi };
        if !ok {
            self.push(ConfigError::OutOfRange {
                field: field.into(),
                value: value.to_string(),
                range: range.into(),
            });
        }
    }
    pub(super) fn angle_within(&mut self, field: &str, angle: Angle, lo_deg: f64, hi_deg: f64) {
        let deg = angle.si().to_degrees();
        if !(deg > lo_deg && deg < hi_deg) {
            self.push(ConfigError::OutOfRange {
                field: field.into(),
                value: format!("{deg:.4}°"),
                range: format!("({lo_deg}°, {hi_deg}°)"),
            });
        }
    }
    pub(super) fn less(&mut self, field: &str, value: f64, bound: f64, bound_field: &str) {
        if !(value < bound) {
            self.push(ConfigError::Inconsistent {
                field: field.into(),
                message: format!(
                    "{:.4} mm must be less than `{bound_field}` = {:.4} mm",
                    value * 1e3,
                    bound * 1e3
                ),
            });
        }
    }
}
