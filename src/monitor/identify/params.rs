//! The identifiable parameters: each error or calibration [`Kind`], a [`Param`] (a kind on
//! one planet or quadrature), the parameter sets and the configuration they calibrate.

use crate::config::GearboxConfig;

/// What an identification parameter is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    PlanetRadial,
    PlanetTangential,
    PlanetRunout,
    PlanetThickness,
    SunPosition,
    RingPosition,
    SunRunout,
    RingRunout,
    SunThickness,
    RingThickness,
    /// Nuisance: the measured input torque's scale error (relative, dimensionless).
    TorqueScale,
    /// Calibration unknowns (the paper does not give them), each relative to its configured
    /// value: the carrier's mass (a carrier on a bearing only),
    CarrierMass,
    /// the sun bearing's translational stiffness,
    SunBearingStiffness,
    /// the planet bearings' translational stiffness (one for all planets, as configured),
    PlanetBearingStiffness,
    /// the carrier bearing's translational stiffness (a carrier on a bearing only),
    CarrierBearingStiffness,
    /// Rayleigh damping's mass coefficient μ,
    DampingMass,
    /// and its stiffness coefficient η.
    DampingStiffness,
}

impl Kind {
    /// The errors-file field (and tolerance-file key) of this kind.
    pub fn key(&self) -> &'static str {
        match self {
            Kind::PlanetRadial => "planet_radial",
            Kind::PlanetTangential => "planet_tangential",
            Kind::PlanetRunout => "planet_runout",
            Kind::PlanetThickness => "planet_thickness",
            Kind::SunPosition => "sun_position_x",
            Kind::RingPosition => "ring_position_x",
            Kind::SunRunout => "sun_runout",
            Kind::RingRunout => "ring_runout",
            Kind::SunThickness => "sun_thickness",
            Kind::RingThickness => "ring_thickness",
            Kind::TorqueScale => "torque_scale",
            Kind::CarrierMass => "carrier_mass",
            Kind::SunBearingStiffness => "sun_bearing_stiffness",
            Kind::PlanetBearingStiffness => "planet_bearing_stiffness",
            Kind::CarrierBearingStiffness => "carrier_bearing_stiffness",
            Kind::DampingMass => "damping_mass_coefficient",
            Kind::DampingStiffness => "damping_stiffness_coefficient",
        }
    }

    /// The calibration unknowns, in report order.
    pub const CALIBRATION: [Kind; 6] = [
        Kind::CarrierMass,
        Kind::CarrierBearingStiffness,
        Kind::SunBearingStiffness,
        Kind::PlanetBearingStiffness,
        Kind::DampingMass,
        Kind::DampingStiffness,
    ];

    /// Whether this is a calibration unknown (relative to its configured value).
    pub fn is_calibration(&self) -> bool {
        Kind::CALIBRATION.contains(self)
    }

    /// Whether the value is relative (the torque scale and the calibration unknowns), not a
    /// length.
    pub fn is_relative(&self) -> bool {
        *self == Kind::TorqueScale || self.is_calibration()
    }

    /// The configured value of a calibration unknown in `cfg` and its unit; None when `cfg`
    /// has no such parameter (a held carrier has no carrier bearing and no mass in the model)
    /// or it is zero (a damping term that is not there cannot be scaled).
    pub fn configured(&self, cfg: &GearboxConfig) -> Option<(f64, &'static str)> {
        let carrier = cfg.bearings.carrier.bearing();
        let v = match self {
            Kind::CarrierMass => (carrier.and(cfg.carrier)?.mass.si(), "kg"),
            Kind::CarrierBearingStiffness => (carrier?.translational_stiffness.si(), "N/m"),
            Kind::SunBearingStiffness => (cfg.bearings.sun.translational_stiffness.si(), "N/m"),
            Kind::PlanetBearingStiffness => {
                (cfg.bearings.planet.translational_stiffness.si(), "N/m")
            }
            Kind::DampingMass => (cfg.damping.mass_coefficient.si(), "1/s"),
            Kind::DampingStiffness => (cfg.damping.stiffness_coefficient.si(), "s"),
            _ => return None,
        };
        (v.0 > 0.0).then_some(v)
    }

    /// Every error kind (not the nuisance).
    pub const ERRORS: [Kind; 10] = [
        Kind::PlanetRadial,
        Kind::PlanetTangential,
        Kind::PlanetRunout,
        Kind::PlanetThickness,
        Kind::SunPosition,
        Kind::RingPosition,
        Kind::SunRunout,
        Kind::RingRunout,
        Kind::SunThickness,
        Kind::RingThickness,
    ];

    fn per_planet(&self) -> bool {
        matches!(
            self,
            Kind::PlanetRadial
                | Kind::PlanetTangential
                | Kind::PlanetRunout
                | Kind::PlanetThickness
        )
    }
}

/// One estimated quantity. A runout is two: its component along the gear's tooth-0 axis
/// (`quadrature` false, what the model represents) and the one 90° ahead of it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Param {
    pub kind: Kind,
    pub planet: Option<usize>,
    pub quadrature: bool,
}

impl Param {
    /// e.g. `planet_tangential[0]`, `sun_runout.quadrature`.
    pub fn name(&self) -> String {
        let mut s = self.kind.key().to_string();
        if let Some(i) = self.planet {
            s.push_str(&format!("[{i}]"));
        }
        if self.quadrature {
            s.push_str(".quadrature");
        }
        s
    }

    /// Plain words, e.g. "planet 2 tangential position error".
    pub fn describe(&self) -> String {
        let p = self.planet.map(|i| format!("planet {}", i + 1));
        let base = match self.kind {
            Kind::PlanetRadial => format!("{} radial position error", p.unwrap_or_default()),
            Kind::PlanetTangential => {
                format!("{} tangential position error", p.unwrap_or_default())
            }
            Kind::PlanetRunout => format!("{} runout", p.unwrap_or_default()),
            Kind::PlanetThickness => format!("{} tooth thickness error", p.unwrap_or_default()),
            Kind::SunPosition => "sun position error (x)".into(),
            Kind::RingPosition => "ring position error (x)".into(),
            Kind::SunRunout => "sun runout".into(),
            Kind::RingRunout => "ring runout".into(),
            Kind::SunThickness => "sun tooth thickness error (quarter from tooth 0)".into(),
            Kind::RingThickness => "ring tooth thickness error (quarter from tooth 0)".into(),
            Kind::TorqueScale => "input torque scale (nuisance)".into(),
            Kind::CarrierMass => "carrier mass".into(),
            Kind::SunBearingStiffness => "sun bearing stiffness".into(),
            Kind::PlanetBearingStiffness => "planet bearing stiffness".into(),
            Kind::CarrierBearingStiffness => "carrier bearing stiffness".into(),
            Kind::DampingMass => "Rayleigh damping mass coefficient μ".into(),
            Kind::DampingStiffness => "Rayleigh damping stiffness coefficient η".into(),
        };
        if self.quadrature {
            format!("{base}, 90° component")
        } else {
            base
        }
    }

    /// Finite-difference step: 10 µm for errors, 1% for the torque, 5% for a calibration
    /// unknown (whose effect on the loads is small: a larger step keeps round-off out).
    pub(super) fn step(&self) -> f64 {
        match self.kind {
            Kind::TorqueScale => 0.01,
            k if k.is_calibration() => 0.05,
            _ => 10e-6,
        }
    }

    /// The prior standard deviation (a weak regularisation): the largest error accepted
    /// (errors::MAX_ERROR) for errors, 10% for the torque scale, 50% of the configured value
    /// for a calibration unknown.
    pub fn prior_sigma(&self) -> f64 {
        match self.kind {
            Kind::TorqueScale => 0.1,
            k if k.is_calibration() => 0.5,
            _ => crate::manufacturing::MAX_ERROR,
        }
    }

    /// The unit the sensitivity is given per: 1 µm for an error, 1% for a relative one.
    pub fn unit(&self) -> f64 {
        if self.kind.is_relative() { 0.01 } else { 1e-6 }
    }
}

/// Every parameter of a gear set with `planets` planets; runouts of the sun and the planets
/// as in-phase and quadrature pairs (the ring is fixed: its runout is one fixed offset).
pub fn parameters(planets: usize) -> Vec<Param> {
    let mut v = Vec::new();
    let p = |kind, planet, quadrature| Param {
        kind,
        planet,
        quadrature,
    };
    for kind in Kind::ERRORS {
        if kind.per_planet() {
            for i in 0..planets {
                v.push(p(kind, Some(i), false));
                if kind == Kind::PlanetRunout {
                    v.push(p(kind, Some(i), true));
                }
            }
        } else {
            v.push(p(kind, None, false));
            if kind == Kind::SunRunout {
                v.push(p(kind, None, true));
            }
        }
    }
    v.push(p(Kind::TorqueScale, None, false));
    v
}

/// [`parameters`] and, with `calibrate`, the calibration unknowns `cfg` has (see
/// [`Kind::configured`]).
pub fn parameters_of(cfg: &GearboxConfig, planets: usize, calibrate: bool) -> Vec<Param> {
    let mut v = parameters(planets);
    if calibrate {
        v.extend(
            Kind::CALIBRATION
                .into_iter()
                .filter(|k| k.configured(cfg).is_some())
                .map(|kind| Param {
                    kind,
                    planet: None,
                    quadrature: false,
                }),
        );
    }
    v
}

/// `cfg` with its calibration unknowns among `params` at `values` (each relative: the
/// configured value times 1 + v, kept above 5% of it).
pub fn calibrated(cfg: &GearboxConfig, params: &[Param], values: &[f64]) -> GearboxConfig {
    use crate::config::CarrierSupport;
    let mut c = cfg.clone();
    for (p, &v) in params.iter().zip(values) {
        if !p.kind.is_calibration() || v == 0.0 {
            continue;
        }
        let f = (1.0 + v).max(0.05);
        match p.kind {
            Kind::CarrierMass => {
                if let Some(m) = &mut c.carrier {
                    m.mass.0 *= f;
                }
            }
            Kind::CarrierBearingStiffness => {
                if let CarrierSupport::Bearing(b) = &mut c.bearings.carrier {
                    b.translational_stiffness.0 *= f;
                }
            }
            Kind::SunBearingStiffness => c.bearings.sun.translational_stiffness.0 *= f,
            Kind::PlanetBearingStiffness => c.bearings.planet.translational_stiffness.0 *= f,
            Kind::DampingMass => c.damping.mass_coefficient.0 *= f,
            Kind::DampingStiffness => c.damping.stiffness_coefficient.0 *= f,
            _ => {}
        }
    }
    c
}
