//! `gearbox-twin identify BAG`: which manufacturing errors, how large and how sure, from a
//! bag's inputs and measured bearing loads (issue 17; method in docs/identify.md).
//!
//! 1. [`data`]: the bag's operating points and measured windows, checked; the measured
//!    channels (each bearing's mean force components, planets in their pin frame).
//! 2. [`predict`]: the twin's own engine and real-time-tier model replays the same operating
//!    points with a trial error set, window for window.
//! 3. [`features`]: each channel's window series projected onto a constant and the harmonics
//!    of the carrier, sun and planet rotations (orthonormal, so white window noise stays white
//!    and the noise floor σ of each channel is measured from the data).
//! 4. [`Sensitivity`]: the features' derivatives by every error (forward differences of the
//!    model, one run per error; a runout's quadrature by shifting its gear's harmonics by 90°).
//! 5. [`solve`]: forward selection of the errors the data demand (each a 5σ improvement),
//!    Gauss–Newton refinement on the model, covariance scaled by the fit's reduced χ², and
//!    for every other error either "consistent with zero" with its σ or "not identifiable"
//!    with its sensitivity against the noise floor.

pub mod cli;
pub mod data;
pub mod features;
pub mod live;
pub mod plots;
pub mod report;
pub mod solve;
pub mod tolerances;

use crate::bag::BagError;
use crate::config::GearboxConfig;
use crate::fe::tables::Tables;
use crate::geometry::GearSet;
use crate::manufacturing::{ManufacturingErrors, ToothRunError};
use crate::msgs::{BearingLoads, OperatingPoint};
use crate::record::inputs::InputTopicsError;
use crate::twin::params::TwinSettings;
use crate::twin::{Engine, Progress, TwinError};
use nalgebra::{DMatrix, DVector};

/// Why identification could not run.
#[derive(Debug, thiserror::Error)]
pub enum IdentifyError {
    #[error(transparent)]
    Bag(#[from] BagError),
    #[error(transparent)]
    Inputs(#[from] InputTopicsError),
    #[error(transparent)]
    Twin(#[from] TwinError),
    /// The bag's data: names the field and the valid range.
    #[error("{0}")]
    Input(String),
    /// Options: names the option and its valid range.
    #[error("{0}")]
    Usage(String),
}

impl IdentifyError {
    /// Exit code: 2 for a usage error, else 1.
    pub fn exit_code(&self) -> u8 {
        match self {
            IdentifyError::Usage(_) => 2,
            _ => 1,
        }
    }
}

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
    fn step(&self) -> f64 {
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

/// `f` of every item, spread over `threads` scoped threads; in the items' order.
fn par_map<T: Sync, R: Send>(threads: usize, items: &[T], f: &(dyn Fn(&T) -> R + Sync)) -> Vec<R> {
    let threads = threads.min(items.len()).max(1);
    let mut out: Vec<(usize, R)> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                s.spawn(move || {
                    items
                        .iter()
                        .enumerate()
                        .skip(t)
                        .step_by(threads)
                        .map(|(k, x)| (k, f(x)))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("a sensitivity thread panicked"))
            .collect()
    });
    out.sort_by_key(|(k, _)| *k);
    out.into_iter().map(|(_, r)| r).collect()
}

/// The error set with the in-phase parameters at `values` (quadratures and the torque scale
/// are not errors of the model's set). Thickness runs: a quarter of the teeth from tooth 0.
pub fn error_set(
    params: &[Param],
    values: &[f64],
    planets: usize,
    sun_teeth: usize,
    ring_teeth: usize,
) -> ManufacturingErrors {
    let mut e = ManufacturingErrors {
        planet_radial: vec![0.0; planets],
        planet_tangential: vec![0.0; planets],
        planet_runout: vec![0.0; planets],
        planet_thickness: vec![0.0; planets],
        ..Default::default()
    };
    let run = |t: f64, teeth: usize| ToothRunError {
        thickness: t,
        first_tooth: 0,
        tooth_count: ((teeth as f64) / 4.0).round() as usize,
    };
    for (p, &v) in params.iter().zip(values) {
        if p.quadrature {
            continue;
        }
        let i = p.planet.unwrap_or(0);
        match p.kind {
            Kind::PlanetRadial => e.planet_radial[i] += v,
            Kind::PlanetTangential => e.planet_tangential[i] += v,
            Kind::PlanetRunout => e.planet_runout[i] += v,
            Kind::PlanetThickness => e.planet_thickness[i] += v,
            Kind::SunPosition => e.sun_position_x += v,
            Kind::RingPosition => e.ring_position_x += v,
            Kind::SunRunout => e.sun_runout += v,
            Kind::RingRunout => e.ring_runout += v,
            Kind::SunThickness => e.sun_thickness = run(e.sun_thickness.thickness + v, sun_teeth),
            Kind::RingThickness => {
                e.ring_thickness = run(e.ring_thickness.thickness + v, ring_teeth)
            }
            // Not errors: the torque scale, the calibration unknowns.
            _ => {}
        }
    }
    e
}

/// The torque scale among `values` (1 + ε).
fn torque_factor(params: &[Param], values: &[f64]) -> f64 {
    1.0 + params
        .iter()
        .zip(values)
        .filter(|(p, _)| p.kind == Kind::TorqueScale)
        .map(|(_, v)| v)
        .sum::<f64>()
}

/// The twin's windows for the operating points `ops` (log time [ns], message) with the error
/// set `errors` and the input torque scaled by `torque_scale`: the same engine and model as
/// the node and `replay`, with the bag's time line as the clock.
pub fn predict(
    cfg: &GearboxConfig,
    tables: &Tables,
    ops: &[(u64, OperatingPoint)],
    errors: &ManufacturingErrors,
    torque_scale: f64,
) -> Result<Vec<BearingLoads>, IdentifyError> {
    let Some(first) = ops.first() else {
        return Ok(Vec::new());
    };
    let settings = TwinSettings {
        max_lag: f64::INFINITY,
        ..TwinSettings::default()
    };
    let mut engine = Engine::new(cfg, tables, settings, "gearbox", first.0 as i64)?;
    engine
        .set_errors(errors)
        .map_err(|e| IdentifyError::Input(format!("trial error set: {e}")))?;
    let mut out = Vec::new();
    let mut drain = |engine: &mut Engine, until: i64| {
        while let Progress::Window(w) = engine.advance(until) {
            out.push(w.messages.bearing_loads);
        }
    };
    for (t, op) in ops {
        let now = *t as i64;
        drain(&mut engine, now - 1);
        let mut op = op.clone();
        op.input_torque *= torque_scale;
        engine.push_operating_point(&op, now).map_err(|e| {
            IdentifyError::Input(format!("operating point at log time {t} ns: {e}"))
        })?;
    }
    if let Some(last) = ops.last() {
        drain(&mut engine, last.0 as i64);
    }
    Ok(out)
}

/// Options of an identification.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IdentifyOptions {
    /// Measured windows that start within this time of the first operating point are left
    /// out (the start-up transient) [s], in [0, 60] (default 0.1).
    pub skip: f64,
    /// An error whose standard deviation (fitted alone, or beside the estimated errors) is
    /// larger than this is reported as not identifiable, and an error smaller than this is
    /// not claimed [m], in (0, 1e-3] (default 1 µm: a 3σ band of ±3 µm).
    pub resolution: f64,
    /// Forward selection: the χ² improvement, in units of the reduced χ², an error must bring
    /// to enter the fit [-] (default 25: 5σ for one parameter), in [1, 1e6].
    pub detection: f64,
    /// The model's own error as a fraction of each feature's nominal value [-], in [0, 0.5]
    /// (default 1e-3: 2.5× the 0.04% by which the real-time tier's planet forces differ from
    /// the reference tier's, docs/verify.md).
    pub model_error: f64,
    /// The model's error in its response to the errors, as a fraction of each feature's
    /// measured change from nominal [-], in [0, 0.5] (default 0.03: the sun and carrier forces
    /// where an error loads them are within 3%, docs/model.md). Both are added in quadrature
    /// to the measured noise floor.
    pub response_error: f64,
    /// Worker threads for the sensitivity runs, in [1, 256].
    pub threads: usize,
    /// Also estimate the calibration unknowns the configuration has ([`Kind::CALIBRATION`]:
    /// bearing stiffnesses, Rayleigh damping, a floating carrier's mass), one model run each
    /// (default true; the live estimator does not).
    pub calibrate: bool,
    /// The resolution of a calibration unknown, relative to its configured value [-], in
    /// (0, 1] (default 0.05: a 3σ band of ±15%, inside the 20%).
    pub relative_resolution: f64,
}

impl Default for IdentifyOptions {
    fn default() -> Self {
        IdentifyOptions {
            skip: 0.1,
            resolution: 1e-6,
            detection: 25.0,
            model_error: 1e-3,
            response_error: 0.03,
            threads: 1,
            calibrate: true,
            relative_resolution: 0.05,
        }
    }
}

impl IdentifyOptions {
    /// Checks every option against its range; the message names it.
    pub fn validate(&self) -> Result<(), IdentifyError> {
        let check = |name: &str, v: f64, ok: bool, range: &str| {
            crate::record::check_option(name, v, ok, range).map_err(IdentifyError::Usage)
        };
        check(
            "skip",
            self.skip,
            (0.0..=60.0).contains(&self.skip),
            "0 <= value <= 60 s",
        )?;
        check(
            "resolution",
            self.resolution,
            self.resolution > 0.0 && self.resolution <= 1e-3,
            "0 < value <= 1e-3 m",
        )?;
        check(
            "detection",
            self.detection,
            (1.0..=1e6).contains(&self.detection),
            "1 <= value <= 1e6",
        )?;
        check(
            "model-error",
            self.model_error,
            (0.0..=0.5).contains(&self.model_error),
            "0 <= value <= 0.5",
        )?;
        check(
            "response-error",
            self.response_error,
            (0.0..=0.5).contains(&self.response_error),
            "0 <= value <= 0.5",
        )?;
        check(
            "relative-resolution",
            self.relative_resolution,
            self.relative_resolution > 0.0 && self.relative_resolution <= 1.0,
            "0 < value <= 1",
        )?;
        if !(1..=256).contains(&self.threads) {
            return Err(IdentifyError::Usage(format!(
                "--threads = {}: valid range is 1 <= value <= 256",
                self.threads
            )));
        }
        Ok(())
    }
}

/// One series per measured channel (window means at the record's stamps) [N].
pub type ChannelSeries = Vec<DVector<f64>>;

/// The measured features and the model's sensitivities of one analysis.
#[derive(Debug, Clone)]
pub struct Sensitivity {
    pub params: Vec<Param>,
    pub basis: features::Basis,
    /// The measured channels the features are of, in order.
    pub channels: Vec<data::Channel>,
    /// Stamps of the analysed windows [ns].
    pub stamps: Vec<i64>,
    /// Operating points the model runs were made with (to check a reuse).
    ops: Vec<(u64, OperatingPoint)>,
    /// Model features at zero errors (unwhitened, channel-major) [N].
    pub nominal: DVector<f64>,
    /// The model's window series at zero errors, per channel, at `stamps` [N].
    pub nominal_series: Vec<DVector<f64>>,
    /// Derivative of the features by each parameter [N/m, or N for the torque scale].
    pub jacobian: DMatrix<f64>,
    /// Model runs made.
    pub runs: usize,
}

/// The gear set's kinematic ratios: ω_c/ω_s and ω_pr/(ω_s − ω_c).
pub(crate) fn ratios(set: &GearSet) -> (f64, f64) {
    let k = &set.kinematics;
    (
        k.carrier_speed / k.sun_speed,
        k.planet_speed_relative / (k.sun_speed - k.carrier_speed),
    )
}

/// Each channel's series at `stamps` from windows (model or measured); an error names the
/// missing window.
fn channel_series(
    windows: &[BearingLoads],
    stamps: &[i64],
    channels: &[data::Channel],
) -> Result<Vec<DVector<f64>>, IdentifyError> {
    let by_stamp: std::collections::HashMap<i64, &BearingLoads> = windows
        .iter()
        .map(|w| (w.header.stamp.to_nanos(), w))
        .collect();
    let ws: Vec<&BearingLoads> = stamps
        .iter()
        .map(|s| {
            by_stamp.get(s).copied().ok_or_else(|| {
                IdentifyError::Input(format!(
                    "the model computed no window at stamp {s} ns, which the measured loads have; the measured windows must lie on the twin's window grid (publish_rate, time step) from the first operating point"
                ))
            })
        })
        .collect::<Result<_, _>>()?;
    Ok(channels
        .iter()
        .map(|ch| DVector::from_iterator(ws.len(), ws.iter().map(|w| ch.of(w))))
        .collect())
}

/// The features (channel-major, `m` per channel) of per-channel series.
fn features_of(series: &[DVector<f64>], m: usize, basis: &features::Basis) -> DVector<f64> {
    let mut z = DVector::zeros(series.len() * m);
    for (c, y) in series.iter().enumerate() {
        z.rows_mut(c * m, m).copy_from(&basis.project(y));
    }
    z
}

/// Features of `channels` at `stamps` from model windows; an error names the missing window.
fn series(
    windows: &[BearingLoads],
    stamps: &[i64],
    channels: &[data::Channel],
    m: usize,
    basis: &features::Basis,
) -> Result<DVector<f64>, IdentifyError> {
    Ok(features_of(
        &channel_series(windows, stamps, channels)?,
        m,
        basis,
    ))
}

/// The stamps (after `skip`) of the measured windows, the basis over them, and the nominal
/// model's features; then one model run per in-phase parameter.
pub fn sensitivity(
    cfg: &GearboxConfig,
    tables: &Tables,
    measured: &data::Measured,
    options: &IdentifyOptions,
) -> Result<Sensitivity, IdentifyError> {
    sensitivity_paced(cfg, tables, measured, options, 1.0)
}

/// [`sensitivity`], each worker using at most `duty` of a core (in (0, 1]: after each model
/// run it sleeps for the run's time × (1/duty − 1)), so that a background computation beside
/// the twin (the live estimator's) stays within a CPU budget.
pub fn sensitivity_paced(
    cfg: &GearboxConfig,
    tables: &Tables,
    measured: &data::Measured,
    options: &IdentifyOptions,
    duty: f64,
) -> Result<Sensitivity, IdentifyError> {
    options.validate()?;
    let duty = duty.clamp(0.01, 1.0);
    let paced = |started: std::time::Instant| {
        if duty < 1.0 {
            std::thread::sleep(started.elapsed().mul_f64(1.0 / duty - 1.0));
        }
    };
    let set = GearSet::new(cfg).map_err(|e| IdentifyError::Input(e.to_string()))?;
    let planets = set.planets.len();
    let params = parameters_of(cfg, planets, options.calibrate);
    let ops = measured.operating_points.clone();
    let started = std::time::Instant::now();
    let nominal_windows = predict(cfg, tables, &ops, &ManufacturingErrors::default(), 1.0)?;
    paced(started);
    let model_stamps: std::collections::HashSet<i64> = nominal_windows
        .iter()
        .map(|w| w.header.stamp.to_nanos())
        .collect();
    let t0 = ops.first().map_or(0, |o| o.1.header.stamp.to_nanos());
    let t0 = if t0 == 0 {
        ops.first().map_or(0, |o| o.0 as i64)
    } else {
        t0
    };
    let skip_until = t0 + (options.skip * 1e9) as i64;
    let used: Vec<&BearingLoads> = measured
        .windows
        .iter()
        .filter(|w| w.header.stamp.to_nanos() >= skip_until)
        .filter(|w| model_stamps.contains(&w.header.stamp.to_nanos()))
        .collect();
    let stamps: Vec<i64> = used.iter().map(|w| w.header.stamp.to_nanos()).collect();
    let duration = used
        .first()
        .map_or(0.01, |w| w.window.duration.to_nanos() as f64 * 1e-9);
    let (cps, ppr) = ratios(&set);
    let speeds: Vec<(i64, f64)> = ops
        .iter()
        .map(|(t, o)| {
            let s = o.header.stamp.to_nanos();
            (if s == 0 { *t as i64 } else { s }, o.input_speed)
        })
        .collect();
    let centres: Vec<i64> = stamps
        .iter()
        .map(|s| s + (duration * 0.5e9) as i64)
        .collect();
    let angles = features::angles(&speeds, &centres, cps, ppr);
    let span = stamps.len() as f64 * duration;
    let mean_speed = speeds.iter().map(|s| s.1).sum::<f64>() / speeds.len().max(1) as f64;
    let rates = [
        mean_speed * cps,
        mean_speed * (1.0 - cps),
        mean_speed * (1.0 - cps) * ppr,
    ];
    let basis = features::Basis::new(&angles, rates, span, 1.0 / duration);
    let m = basis.len();
    if stamps.len() < 2 * m + 10 {
        return Err(IdentifyError::Input(format!(
            "{} measured windows after the first {} s (and on the twin's window grid): identify needs at least {} ({:.2} s of steady measured loads at this window rate) to fit {} features per channel",
            stamps.len(),
            options.skip,
            2 * m + 10,
            (2 * m + 10) as f64 * duration,
            m
        )));
    }
    let channels = measured.channels.clone();
    let nominal_series = channel_series(&nominal_windows, &stamps, &channels)?;
    let nominal = features_of(&nominal_series, m, &basis);
    // One run per in-phase parameter, spread over the threads.
    let runs: Vec<usize> = (0..params.len())
        .filter(|&j| !params[j].quadrature)
        .collect();
    let (zs, zr) = (set.sun.teeth, set.ring.teeth);
    let column = |&j: &usize| -> Result<DVector<f64>, IdentifyError> {
        let started = std::time::Instant::now();
        let p = params[j];
        let mut values = vec![0.0; params.len()];
        values[j] = p.step();
        let e = error_set(&params, &values, planets, zs, zr);
        let c = calibrated(cfg, &params, &values);
        let w = predict(&c, tables, &ops, &e, torque_factor(&params, &values))?;
        let z = series(&w, &stamps, &channels, m, &basis)?;
        paced(started);
        Ok((z - &nominal) / p.step())
    };
    let mut columns: Vec<Option<DVector<f64>>> = vec![None; params.len()];
    for (&j, c) in runs.iter().zip(par_map(options.threads, &runs, &column)) {
        columns[j] = Some(c?);
    }
    // Quadratures: the in-phase column with its gear's harmonics advanced by 90°, channel by
    // channel (sun: the sun's angle relative to the carrier; planets: their own angle).
    for j in 0..params.len() {
        let p = params[j];
        if !p.quadrature {
            continue;
        }
        let base = params
            .iter()
            .position(|q| q.kind == p.kind && q.planet == p.planet && !q.quadrature)
            .expect("every quadrature has its in-phase parameter");
        let which = if p.kind == Kind::SunRunout { 1 } else { 2 };
        let src = columns[base].clone().unwrap_or_else(|| DVector::zeros(0));
        let mut col = DVector::zeros(src.len());
        for c in 0..channels.len() {
            let z = src.rows(c * m, m).into_owned();
            col.rows_mut(c * m, m).copy_from(&basis.shifted(
                &z,
                which,
                std::f64::consts::FRAC_PI_2,
            ));
        }
        columns[j] = Some(col);
    }
    let n = channels.len() * m;
    let mut jacobian = DMatrix::zeros(n, params.len());
    for (j, c) in columns.into_iter().enumerate() {
        if let Some(c) = c {
            jacobian.set_column(j, &c);
        }
    }
    Ok(Sensitivity {
        params,
        basis,
        channels,
        stamps,
        ops,
        nominal,
        nominal_series,
        jacobian,
        runs: runs.len() + 1,
    })
}

impl Sensitivity {
    /// Whether this sensitivity was made from the same inputs, windows and channels as
    /// `measured` needs (so it can be reused for another bag of the same run).
    pub fn fits(&self, measured: &data::Measured, options: &IdentifyOptions) -> bool {
        let t0 = self.ops.first().map_or(0, |o| o.1.header.stamp.to_nanos());
        let skip_until = t0 + (options.skip * 1e9) as i64;
        let stamps: Vec<i64> = measured
            .windows
            .iter()
            .map(|w| w.header.stamp.to_nanos())
            .filter(|&s| s >= skip_until)
            .filter(|s| self.stamps.binary_search(s).is_ok())
            .collect();
        self.ops == measured.operating_points
            && stamps == self.stamps
            && self.channels == measured.channels
    }

    /// This sensitivity for a measurement of the same inputs and windows that has some of its
    /// channels (e.g. the planets' of a bag that measured every bearing): its rows of those
    /// channels, without a model run. None when the inputs, the windows or a channel differ.
    pub fn restricted(&self, measured: &data::Measured, options: &IdentifyOptions) -> Option<Self> {
        let all = data::Measured {
            channels: self.channels.clone(),
            ..measured.clone()
        };
        if !self.fits(&all, options) {
            return None;
        }
        let m = self.basis.len();
        let kept: Vec<usize> = measured
            .channels
            .iter()
            .map(|ch| self.channels.iter().position(|c| c == ch))
            .collect::<Option<Vec<usize>>>()?;
        let rows: Vec<usize> = kept.iter().flat_map(|&c| c * m..(c + 1) * m).collect();
        Some(Sensitivity {
            channels: measured.channels.clone(),
            nominal_series: kept
                .iter()
                .map(|&c| self.nominal_series[c].clone())
                .collect(),
            nominal: self.nominal.select_rows(&rows),
            jacobian: self.jacobian.select_rows(&rows),
            ..self.clone()
        })
    }

    /// The measured features of `measured`, each channel's noise floor σ [N] and its series.
    pub fn measured_features(
        &self,
        measured: &data::Measured,
    ) -> Result<(DVector<f64>, Vec<f64>, ChannelSeries), IdentifyError> {
        let y = channel_series(&measured.windows, &self.stamps, &self.channels)?;
        let z = features_of(&y, self.basis.len(), &self.basis);
        let sigmas = y.iter().map(|y| self.basis.residual_sigma(y)).collect();
        Ok((z, sigmas, y))
    }
}

/// The whitening weights of the features `z_meas` (channel-major, `m` per channel): each
/// feature over its standard deviation: the channel's noise floor `sigmas[c]` and, in
/// quadrature, the model's own error: a fraction of the feature's nominal value and a fraction
/// of its measured change from nominal (never zero: a noise-free series still has round-off
/// and mesh leakage). Shared by `identify` and the live estimator.
pub fn weights(
    z_meas: &DVector<f64>,
    nominal: &DVector<f64>,
    sigmas: &[f64],
    m: usize,
    options: &IdentifyOptions,
) -> Vec<f64> {
    (0..z_meas.len())
        .map(|i| {
            let c = i / m;
            let floor = 1e-9 * z_meas.rows(c * m, m).amax().max(1.0);
            let model = options.model_error * nominal[i].abs()
                + options.response_error * (z_meas[i] - nominal[i]).abs();
            1.0 / sigmas[c].hypot(model).max(floor)
        })
        .collect()
}

/// The result of one identification.
#[derive(Debug, Clone)]
pub struct Identification {
    pub solution: solve::Solution,
    /// Each channel's noise floor: the window-mean scatter the basis leaves over [N].
    pub noise: Vec<(data::Channel, f64)>,
    pub regressors: Vec<features::Regressor>,
    /// Windows analysed, their span [s] and the model runs made.
    pub windows: usize,
    pub span: f64,
    pub runs: usize,
    pub planets: usize,
    /// Measured and model (before: nominal; after: estimated) features, unwhitened.
    pub measured_features: DVector<f64>,
    pub nominal_features: DVector<f64>,
    pub fitted_features: DVector<f64>,
    /// The window series behind them (offline; the live estimate keeps none).
    pub series: Option<Series>,
}

/// Measured and model window series of the analysed windows, per channel (the plots of
/// measured against predicted, before and after).
#[derive(Debug, Clone)]
pub struct Series {
    /// Window stamps [ns].
    pub stamps: Vec<i64>,
    pub channels: Vec<data::Channel>,
    /// Per channel, per window [N].
    pub measured: Vec<DVector<f64>>,
    /// The model without errors (before).
    pub nominal: Vec<DVector<f64>>,
    /// The model at the estimate (after).
    pub fitted: Vec<DVector<f64>>,
}

/// Identifies the errors of `measured` with the model of `cfg`; `reuse` is a sensitivity of
/// the same inputs (see [`Sensitivity::fits`]; or of more channels, see
/// [`Sensitivity::restricted`]), else one is computed (one model run per error). Returns the
/// identification and the sensitivity used.
pub fn identify(
    cfg: &GearboxConfig,
    tables: &Tables,
    measured: &data::Measured,
    options: &IdentifyOptions,
    reuse: Option<Sensitivity>,
) -> Result<(Identification, Sensitivity), IdentifyError> {
    options.validate()?;
    let sens = match reuse.and_then(|s| {
        if s.fits(measured, options) {
            Some(s)
        } else {
            s.restricted(measured, options)
        }
    }) {
        Some(s) => s,
        None => sensitivity(cfg, tables, measured, options)?,
    };
    let set = GearSet::new(cfg).map_err(|e| IdentifyError::Input(e.to_string()))?;
    let planets = set.planets.len();
    let (zs, zr) = (set.sun.teeth, set.ring.teeth);
    let m = sens.basis.len();
    let (z_meas, sigmas, measured_series) = sens.measured_features(measured)?;
    // Whitening: each feature over its standard deviation: the channel's noise floor and,
    // in quadrature, the model's own error: a fraction of the feature's nominal value and a
    // fraction of its measured change from nominal
    // (never zero: a noise-free series still has round-off and mesh leakage).
    let w = weights(&z_meas, &sens.nominal, &sigmas, m, options);
    let whiten =
        |v: &DVector<f64>| DVector::from_iterator(v.len(), (0..v.len()).map(|i| v[i] * w[i]));
    let whiten_matrix = |j: &DMatrix<f64>| {
        let mut jw = j.clone();
        for (i, &wi) in w.iter().enumerate() {
            jw.row_mut(i).scale_mut(wi);
        }
        jw
    };
    let measured_w = whiten(&z_meas);
    let residual = &measured_w - whiten(&sens.nominal);
    let params = &sens.params;
    let quadratures: Vec<usize> = (0..params.len())
        .filter(|&j| params[j].quadrature)
        .collect();
    let runs = std::sync::atomic::AtomicUsize::new(sens.runs);
    // The model at a full parameter vector: its window series per channel and its features
    // (the quadratures' linear terms added, from the Jacobian `jac`).
    // The last few runs, by the values the model saw (the in-phase ones): the estimate's own
    // run is the last accepted trial's, so the report's "after" costs no run of its own.
    let memo: std::sync::Mutex<Vec<(Vec<f64>, ChannelSeries)>> = Default::default();
    let model_at = |values: &[f64], jac: &DMatrix<f64>| -> Option<(DVector<f64>, ChannelSeries)> {
        let key: Vec<f64> = params
            .iter()
            .zip(values)
            .map(|(p, &v)| if p.quadrature { 0.0 } else { v })
            .collect();
        let known = memo
            .lock()
            .ok()
            .and_then(|m| m.iter().find(|(k, _)| *k == key).map(|(_, y)| y.clone()));
        let y = match known {
            Some(y) => y,
            None => {
                let e = error_set(params, values, planets, zs, zr);
                let c = calibrated(cfg, params, values);
                let windows =
                    predict(&c, tables, &sens.ops, &e, torque_factor(params, values)).ok()?;
                runs.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let y = channel_series(&windows, &sens.stamps, &sens.channels).ok()?;
                if let Ok(mut m) = memo.lock() {
                    if m.len() >= 8 {
                        m.remove(0);
                    }
                    m.push((key, y.clone()));
                }
                y
            }
        };
        let mut z = features_of(&y, m, &sens.basis);
        for &q in &quadratures {
            z += jac.column(q) * values[q];
        }
        Some((z, y))
    };
    let estimate = |jac: &DMatrix<f64>, start: Option<(&[usize], &[f64])>| {
        let jw = whiten_matrix(jac);
        let problem = solve::Problem {
            params,
            jacobian: &jw,
            residual: &residual,
            resolution: options.resolution,
            relative_resolution: options.relative_resolution,
            detection: options.detection,
            start,
        };
        let mut evaluate = |values: &[f64]| model_at(values, jac).map(|(z, _)| whiten(&z));
        solve::solve(&problem, Some(&mut evaluate), &measured_w)
    };
    let mut jac = sens.jacobian.clone();
    let mut solution = estimate(&jac, None);
    // The calibration unknowns at the estimate: a bearing's stiffness, the damping or a
    // carrier's mass barely move the loads of a balanced gear set (their columns at zero
    // errors are nearly zero), but they scale and shape the response to an error. With errors
    // estimated, their columns are taken again at the estimate (one model run each, and one
    // at the estimate), and the selection goes on from the estimate with them (a column taken
    // at the estimate holds about the estimate, not from zero errors).
    let calibration: Vec<usize> = (0..params.len())
        .filter(|&j| params[j].kind.is_calibration())
        .collect();
    let any_error = solution
        .results
        .iter()
        .any(|r| r.status == solve::Status::Estimated && !r.param.kind.is_relative());
    if !calibration.is_empty() && any_error {
        let at = solution.values.clone();
        let mut trials: Vec<Vec<f64>> = vec![at.clone()];
        for &j in &calibration {
            let mut v = at.clone();
            v[j] += params[j].step();
            trials.push(v);
        }
        let z = par_map(options.threads, &trials, &|v: &Vec<f64>| {
            model_at(v, &jac).map(|(z, _)| z)
        });
        if let Some(base) = z[0].clone() {
            for (k, &j) in calibration.iter().enumerate() {
                if let Some(zj) = &z[k + 1] {
                    jac.set_column(j, &((zj - &base) / params[j].step()));
                }
            }
            let (sel, at) = (solution.selection.clone(), solution.values.clone());
            solution = estimate(&jac, Some((&sel, &at)));
        }
    }
    // The model at the estimate (for the report's "after"); the linear model where the run
    // fails.
    let x = DVector::from_column_slice(&solution.values);
    let (fitted, fitted_series) = match model_at(&solution.values, &jac) {
        Some(f) => f,
        None => (&sens.nominal + &jac * &x, sens.nominal_series.clone()),
    };
    let duration = measured
        .windows
        .first()
        .map_or(0.01, |w| w.window.duration.to_nanos() as f64 * 1e-9);
    let ident = Identification {
        noise: sens.channels.iter().copied().zip(sigmas).collect(),
        regressors: sens.basis.regressors.clone(),
        windows: sens.stamps.len(),
        span: sens.stamps.len() as f64 * duration,
        runs: runs.load(std::sync::atomic::Ordering::Relaxed),
        planets,
        measured_features: z_meas,
        nominal_features: sens.nominal.clone(),
        fitted_features: fitted,
        series: Some(Series {
            stamps: sens.stamps.clone(),
            channels: sens.channels.clone(),
            measured: measured_series,
            nominal: sens.nominal_series.clone(),
            fitted: fitted_series,
        }),
        solution,
    };
    Ok((ident, sens))
}
