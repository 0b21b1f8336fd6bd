//! The paper's parametric study (§3): every error case at 25 µm and 50 µm with 4 planets and at
//! 25 µm with 3 planets, at the nominal operating point; per case the paper's metrics, the
//! same normalised as the paper does, and the paper's findings checked automatically
//! ([`findings`]). `gearbox-twin study` writes `results.csv` and `report.md`.

pub mod budget;
pub mod figures;
pub mod findings;
pub mod report;
pub mod sensitivity;

use crate::config::GearboxConfig;
use crate::fe::tables::Tables;
use crate::geometry::GearSet;
use crate::manufacturing::{ManufacturingErrors, ToothRunError};
use crate::model::{Model, ModelError, StepInput};
use serde::Serialize;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The error of a case (paper §2): one kind, on planet 1 where it is a planet error.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ErrorKind {
    Normal,
    SunPosition,
    RingPosition,
    PlanetRadial,
    PlanetTangential,
    SunRunout,
    RingRunout,
    PlanetRunout,
    SunThickness,
    RingThickness,
    PlanetThickness,
    /// Every tooth of the sun (paper §2: "almost similar to normal", and why the study's
    /// thickness errors cover a quarter of the teeth).
    SunThicknessWhole,
    RingThicknessWhole,
}

impl ErrorKind {
    /// Every error kind of the paper, in its order.
    pub const ERRORS: [ErrorKind; 10] = [
        ErrorKind::SunPosition,
        ErrorKind::RingPosition,
        ErrorKind::PlanetRadial,
        ErrorKind::PlanetTangential,
        ErrorKind::SunRunout,
        ErrorKind::RingRunout,
        ErrorKind::PlanetRunout,
        ErrorKind::SunThickness,
        ErrorKind::RingThickness,
        ErrorKind::PlanetThickness,
    ];

    pub fn label(self) -> &'static str {
        match self {
            ErrorKind::Normal => "normal",
            ErrorKind::SunPosition => "sun position",
            ErrorKind::RingPosition => "ring position",
            ErrorKind::PlanetRadial => "planet 1 radial position",
            ErrorKind::PlanetTangential => "planet 1 tangential position",
            ErrorKind::SunRunout => "sun runout",
            ErrorKind::RingRunout => "ring runout",
            ErrorKind::PlanetRunout => "planet 1 runout",
            ErrorKind::SunThickness => "sun thickness (quarter of the teeth)",
            ErrorKind::RingThickness => "ring thickness (quarter of the teeth)",
            ErrorKind::PlanetThickness => "planet 1 thickness",
            ErrorKind::SunThicknessWhole => "sun thickness (every tooth)",
            ErrorKind::RingThicknessWhole => "ring thickness (every tooth)",
        }
    }

    /// Position, runout or thickness.
    pub fn family(self) -> &'static str {
        match self {
            ErrorKind::Normal => "none",
            ErrorKind::SunPosition
            | ErrorKind::RingPosition
            | ErrorKind::PlanetRadial
            | ErrorKind::PlanetTangential => "position",
            ErrorKind::SunRunout | ErrorKind::RingRunout | ErrorKind::PlanetRunout => "runout",
            _ => "thickness",
        }
    }

    /// Whether the error is on a planet.
    pub fn on_planet(self) -> bool {
        matches!(
            self,
            ErrorKind::PlanetRadial
                | ErrorKind::PlanetTangential
                | ErrorKind::PlanetRunout
                | ErrorKind::PlanetThickness
        )
    }

    /// The error set of this kind and size [m]; thickness runs start at tooth 0 and cover a
    /// quarter of the teeth (rounded), as in the paper.
    pub fn errors(self, size: f64, sun_teeth: usize, ring_teeth: usize) -> ManufacturingErrors {
        let run = |tooth_count: usize| ToothRunError {
            thickness: size,
            first_tooth: 0,
            tooth_count,
        };
        let quarter = |teeth: usize| run((teeth as f64 / 4.0).round() as usize);
        let mut e = ManufacturingErrors::default();
        match self {
            ErrorKind::Normal => {}
            ErrorKind::SunPosition => e.sun_position_x = size,
            ErrorKind::RingPosition => e.ring_position_x = size,
            ErrorKind::PlanetRadial => e.planet_radial = vec![size],
            ErrorKind::PlanetTangential => e.planet_tangential = vec![size],
            ErrorKind::SunRunout => e.sun_runout = size,
            ErrorKind::RingRunout => e.ring_runout = size,
            ErrorKind::PlanetRunout => e.planet_runout = vec![size],
            ErrorKind::SunThickness => e.sun_thickness = quarter(sun_teeth),
            ErrorKind::RingThickness => e.ring_thickness = quarter(ring_teeth),
            ErrorKind::PlanetThickness => e.planet_thickness = vec![size],
            ErrorKind::SunThicknessWhole => e.sun_thickness = run(sun_teeth),
            ErrorKind::RingThicknessWhole => e.ring_thickness = run(ring_teeth),
        }
        e
    }
}

/// One run of the study.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Case {
    pub planets: usize,
    pub kind: ErrorKind,
    /// Error size [m] (0 for normal).
    pub size: f64,
}

impl Case {
    /// E.g. `4p sun position 25 µm`.
    pub fn name(&self) -> String {
        if self.kind == ErrorKind::Normal {
            format!("{}p normal", self.planets)
        } else {
            format!(
                "{}p {} {:.0} µm",
                self.planets,
                self.kind.label(),
                self.size * 1e6
            )
        }
    }
}

/// The paper's cases for the given planet counts: normal, then every error at 25 and 50 µm
/// (4 planets) or 25 µm (3 planets); with 4 planets also the sun's and the ring's thickness
/// error on every tooth at both sizes (§2).
pub fn paper_cases(planet_counts: &[usize]) -> Vec<Case> {
    let mut cases = Vec::new();
    for &planets in planet_counts {
        cases.push(Case {
            planets,
            kind: ErrorKind::Normal,
            size: 0.0,
        });
        let sizes: &[f64] = if planets == 4 {
            &[25e-6, 50e-6]
        } else {
            &[25e-6]
        };
        for &size in sizes {
            for kind in ErrorKind::ERRORS {
                cases.push(Case {
                    planets,
                    kind,
                    size,
                });
            }
        }
        if planets == 4 {
            for &size in sizes {
                for kind in [ErrorKind::SunThicknessWhole, ErrorKind::RingThicknessWhole] {
                    cases.push(Case {
                        planets,
                        kind,
                        size,
                    });
                }
            }
        }
    }
    cases
}

/// The recorded signals of a case, one entry per step.
#[derive(Debug, Clone, Default)]
pub struct Series {
    pub dt: f64,
    pub mesh_frequency: f64,
    pub carrier_period: f64,
    /// Model time [s] from the start of recording.
    pub time: Vec<f64>,
    /// Sun and carrier bearing force vectors, global frame [N].
    pub sun_vector: Vec<[f64; 2]>,
    pub carrier_vector: Vec<[f64; 2]>,
    /// Bearing force magnitudes [N].
    pub sun: Vec<f64>,
    pub carrier: Vec<f64>,
    pub planets: Vec<Vec<f64>>,
    pub load_sharing: Vec<Vec<f64>>,
    /// Sun fillet: largest tensile and largest compressive (negative) principal stress [Pa].
    pub sun_max_stress: Vec<f64>,
    pub sun_min_stress: Vec<f64>,
    /// Ring and each planet: the largest |principal stress| of its fillets (tensile or
    /// compressive) [Pa], to compare with the sun's (paper §2: the sun's are always larger).
    pub ring_abs_stress: Vec<f64>,
    pub planet_abs_stress: Vec<Vec<f64>>,
    /// Sun rotation relative to the carrier [rad] (nominal angles): sun tooth k's axis faces
    /// planet i when this angle + 2πk/Z_s ≡ `planet_angles[i]` (mod 2π) (the contact module
    /// puts tooth k one pitch counter-clockwise of tooth 0, whose axis is at the sun angle).
    pub sun_relative_angle: Vec<f64>,
    /// Planet positions on the carrier [rad] and the sun's tooth count.
    pub planet_angles: Vec<f64>,
    pub sun_teeth: usize,
    /// Tooth pairs in contact in planet 1's sun and ring meshes together.
    pub planet1_pairs: Vec<usize>,
    /// Planet 1 centre displacement from its nominal pin position in the carrier frame
    /// (radial, tangential) [m], for the locus plot.
    pub planet1_locus: Vec<[f64; 2]>,
}

/// Mean, maximum, minimum and peak-to-peak of a signal.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct Stat {
    pub mean: f64,
    pub max: f64,
    pub min: f64,
    pub peak_to_peak: f64,
}

impl Stat {
    pub fn of(v: &[f64]) -> Stat {
        let (mut s, mut max, mut min) = (0.0, f64::MIN, f64::MAX);
        for &x in v {
            s += x;
            max = max.max(x);
            min = min.min(x);
        }
        Stat {
            mean: s / v.len().max(1) as f64,
            max,
            min,
            peak_to_peak: max - min,
        }
    }
}

/// The paper's metrics of one case.
#[derive(Debug, Clone, Serialize)]
pub struct Metrics {
    pub sun: Stat,
    pub carrier: Stat,
    pub planets: Vec<Stat>,
    pub load_sharing: Vec<Stat>,
    /// Peak LS over 1/N.
    pub overload_sharing: f64,
    /// Maximum over the run of the sun's largest tensile fillet stress, and minimum of its
    /// largest compressive one (the paper's maximum and minimum critical stress) [Pa].
    pub max_critical_stress: f64,
    pub min_critical_stress: f64,
    /// Largest |principal fillet stress| over the run of the sun, the ring and each planet
    /// [Pa].
    pub sun_abs_stress: f64,
    pub ring_abs_stress: f64,
    pub planet_abs_stress: Vec<f64>,
}

impl Metrics {
    pub fn of(s: &Series) -> Metrics {
        let load_sharing: Vec<Stat> = s.load_sharing.iter().map(|v| Stat::of(v)).collect();
        let peak = load_sharing.iter().map(|l| l.max).fold(0.0, f64::max);
        Metrics {
            sun: Stat::of(&s.sun),
            carrier: Stat::of(&s.carrier),
            planets: s.planets.iter().map(|v| Stat::of(v)).collect(),
            overload_sharing: peak * s.planets.len() as f64,
            load_sharing,
            max_critical_stress: Stat::of(&s.sun_max_stress).max,
            min_critical_stress: Stat::of(&s.sun_min_stress).min,
            sun_abs_stress: s
                .sun_max_stress
                .iter()
                .chain(&s.sun_min_stress)
                .fold(0.0, |m, x| m.max(x.abs())),
            ring_abs_stress: s.ring_abs_stress.iter().fold(0.0_f64, |m, x| m.max(*x)),
            planet_abs_stress: s
                .planet_abs_stress
                .iter()
                .map(|v| v.iter().fold(0.0_f64, |m, x| m.max(*x)))
                .collect(),
        }
    }
}

/// A finished case.
#[derive(Debug, Clone)]
pub struct CaseResult {
    pub case: Case,
    pub metrics: Metrics,
    pub series: Series,
    /// Wall time of the run [s].
    pub wall: f64,
}

/// The study's time step [s], with [`STUDY_SCHEME`] (HHT-α) and [`STUDY_BAND`]: the step its
/// accuracy budget was measured at (`scripts/study-sweep`, docs/study/study_sweep.json: the
/// study itself at this step against 2.5e-6 s and 1e-6 s). Against the 5e-5 s of before it
/// shrinks the measured margins of what the findings compare (median / worst over the cases:
/// correlations ±0.098 / 0.354 to ±0.033 / 0.157, sun and carrier means 0.3% / 30% to 0.3% /
/// 4%, planet peak-to-peaks 5.7% / 28% to 4.0% / 15%), at 5× the cost: the study takes about
/// 16 s on 2 threads. The stresses' margin (about 35%) it does not shrink: it is the
/// reference's own (2.5e-6 s against 1e-6 s). `study --time-step` overrides it, and the
/// report says when the budget is not the step's.
pub const STUDY_TIME_STEP: f64 = 1e-5;
/// The study's scheme: HHT-α, the scheme its findings, its accuracy budget
/// (docs/study/accuracy_budget.json) and the study-case sweep (`scripts/dt-sweep
/// study-cases`) were judged with; the presets' SDIRK scheme gets the same loads within the
/// budget at 1e-4 s (docs/model.md, "Time integration").
pub const STUDY_SCHEME: crate::config::Scheme = crate::config::Scheme::Hht;

/// The band the study's forces and stresses are resolved to: the twin's
/// ([`crate::drivers::simulate::RESOLVED_BAND`], 4 kHz). The paper's own step (1e-4 s, 27 steps per
/// mesh cycle) resolves nothing above its 5 kHz Nyquist frequency, and above 4 kHz this model
/// has the ~11 kHz sun modes' resonance with the 19th mesh harmonic and the tooth-impact
/// ringing, lightly damped and converged at no step (docs/model.md): full band, the fillet
/// stress peaks of the cases move by 32–73% and the planet peak-to-peaks by 18–62% from 5e-5 s
/// to 1e-6 s (scripts/study-sweep, worst term of each case, the reference's own included),
/// resolved to 4 kHz by 7–47% and 2–15% at 1e-5 s.
pub const STUDY_BAND: Option<f64> = Some(crate::drivers::simulate::RESOLVED_BAND);

/// How long each case runs, and on which time step.
#[derive(Debug, Clone, Copy)]
pub struct StudyOptions {
    /// Settling time before recording [s] (the start-up transient decays with μ = 479 1/s).
    pub settle: f64,
    /// Recorded carrier revolutions (at least one, paper §3).
    pub revolutions: f64,
    /// Time step [s]; `None`: the configuration's.
    pub time_step: Option<f64>,
    /// Integration scheme; `None`: the configuration's.
    pub scheme: Option<crate::config::Scheme>,
    /// The band [Hz] the recorded forces and stresses are resolved to (a zero-phase low-pass,
    /// [`crate::drivers::simulate::low_pass_zero_phase`], of each force's components and of each
    /// stress); `None`: the full band of the step.
    pub band: Option<f64>,
}

impl Default for StudyOptions {
    /// One revolution after 0.05 s of settling on the configuration's time step.
    fn default() -> Self {
        StudyOptions {
            settle: 0.05,
            revolutions: 1.0,
            time_step: None,
            scheme: None,
            band: None,
        }
    }
}

impl StudyOptions {
    /// The paper's study: the default run length on [`STUDY_TIME_STEP`], resolved to
    /// [`STUDY_BAND`].
    pub fn paper() -> Self {
        StudyOptions {
            time_step: Some(STUDY_TIME_STEP),
            scheme: Some(STUDY_SCHEME),
            band: STUDY_BAND,
            ..StudyOptions::default()
        }
    }
}

/// Runs one case on a model of `cfg` (whose planet count must match the case).
pub fn run_case(
    cfg: &GearboxConfig,
    tables: &Tables,
    case: Case,
    options: StudyOptions,
) -> Result<CaseResult, ModelError> {
    let started = std::time::Instant::now();
    let mut cfg = cfg.clone();
    if let Some(dt) = options.time_step {
        cfg.solver.time_step = crate::units::Time(dt);
    }
    if let Some(scheme) = options.scheme {
        cfg.solver.scheme = scheme;
    }
    let cfg = &cfg;
    let mut model = Model::new(cfg, tables)?;
    let set: GearSet = model.gear_set().clone();
    model.set_errors(&case.kind.errors(case.size, set.sun.teeth, set.ring.teeth))?;
    let input = StepInput {
        sun_speed: cfg.operating_point.input_speed.si(),
        sun_torque: cfg.operating_point.input_torque.si(),
    };
    let dt = model.time_step();
    for _ in 0..(options.settle / dt).round() as usize {
        model.step(&input)?;
    }
    let kin = set.kinematics_at(input.sun_speed);
    let steps = (options.revolutions * kin.carrier_period / dt).ceil() as usize;
    let n = set.planets.len();
    let mut s = Series {
        dt,
        mesh_frequency: kin.mesh_frequency,
        carrier_period: kin.carrier_period,
        planets: vec![Vec::with_capacity(steps); n],
        load_sharing: vec![Vec::with_capacity(steps); n],
        planet_abs_stress: vec![Vec::with_capacity(steps); n],
        planet_angles: set.planets.iter().map(|p| p.angle).collect(),
        sun_teeth: set.sun.teeth,
        ..Default::default()
    };
    let t0 = (options.settle / dt).round() * dt;
    let mut planet_vectors = vec![Vec::with_capacity(steps); n];
    for _ in 0..steps {
        let o = model.step(&input)?;
        s.time.push(o.time - t0);
        s.sun.push(o.sun.magnitude);
        s.sun_vector.push(o.sun.vector);
        s.carrier_vector.push(o.carrier.vector);
        s.carrier.push(o.carrier.magnitude);
        for (i, vectors) in planet_vectors.iter_mut().enumerate() {
            vectors.push(o.planets[i].vector);
            s.planets[i].push(o.planets[i].magnitude);
            s.load_sharing[i].push(o.load_sharing[i]);
        }
        s.sun_max_stress.push(o.sun_stress.max_tensile.value);
        s.sun_min_stress.push(o.sun_stress.max_compressive.value);
        let abs = |g: &crate::model::GearStress| {
            g.max_tensile.value.abs().max(g.max_compressive.value.abs())
        };
        s.ring_abs_stress.push(abs(&o.ring_stress));
        for (v, g) in s.planet_abs_stress.iter_mut().zip(&o.planet_stress) {
            v.push(abs(g));
        }
        s.sun_relative_angle.push(o.sun_angle - o.carrier_angle);
        s.planet1_pairs.push(
            o.sun_mesh_pairs.first().copied().unwrap_or(0)
                + o.ring_mesh_pairs.first().copied().unwrap_or(0),
        );
        // The bearing force is −k × the pin stretch: the planet centre relative to its pin,
        // turned into the carrier frame of planet 1 (radial out, tangential with rotation).
        let phi = o.carrier_angle + set.planets[0].angle;
        let k = cfg.bearings.planet.translational_stiffness.si();
        let [fx, fy] = o.planets[0].vector;
        let (dx, dy) = (-fx / k, -fy / k);
        let (sn, cs) = phi.sin_cos();
        s.planet1_locus
            .push([dx * cs + dy * sn, -dx * sn + dy * cs]);
    }
    if let Some(band) = options.band {
        resolve(&mut s, &planet_vectors, band);
    }
    Ok(CaseResult {
        case,
        metrics: Metrics::of(&s),
        series: s,
        wall: started.elapsed().as_secs_f64(),
    })
}

/// `s`'s forces and stresses resolved to `band` [Hz]: each force vector's components and each
/// stress through [`crate::drivers::simulate::low_pass_zero_phase`], the magnitudes and load sharing
/// from the filtered vectors.
fn resolve(s: &mut Series, planet_vectors: &[Vec<[f64; 2]>], band: f64) {
    use crate::drivers::simulate::low_pass_zero_phase as low_pass;
    let dt = s.dt;
    let vectors = |v: &[[f64; 2]]| -> Vec<[f64; 2]> {
        let x = low_pass(&v.iter().map(|a| a[0]).collect::<Vec<_>>(), dt, band);
        let y = low_pass(&v.iter().map(|a| a[1]).collect::<Vec<_>>(), dt, band);
        x.into_iter().zip(y).map(|(a, b)| [a, b]).collect()
    };
    let magnitudes = |v: &[[f64; 2]]| v.iter().map(|a| a[0].hypot(a[1])).collect::<Vec<_>>();
    s.sun_vector = vectors(&s.sun_vector);
    s.carrier_vector = vectors(&s.carrier_vector);
    s.sun = magnitudes(&s.sun_vector);
    s.carrier = magnitudes(&s.carrier_vector);
    for (p, v) in s.planets.iter_mut().zip(planet_vectors) {
        *p = magnitudes(&vectors(v));
    }
    for k in 0..s.time.len() {
        let total: f64 = s.planets.iter().map(|p| p[k]).sum();
        for (ls, p) in s.load_sharing.iter_mut().zip(&s.planets) {
            ls[k] = if total > 0.0 { p[k] / total } else { 0.0 };
        }
    }
    for v in [
        &mut s.sun_max_stress,
        &mut s.sun_min_stress,
        &mut s.ring_abs_stress,
    ]
    .into_iter()
    .chain(s.planet_abs_stress.iter_mut())
    {
        *v = low_pass(v, dt, band);
    }
}

/// Every case's result, in the order of the cases.
#[derive(Debug, Clone)]
pub struct StudyResults {
    pub results: Vec<CaseResult>,
    /// The contact model and the time step [s] the cases ran on.
    pub tier: crate::config::Tier,
    pub time_step: f64,
    /// The band [Hz] the forces and stresses were resolved to (`None`: the step's full band).
    pub band: Option<f64>,
    /// Wall time of the whole study [s] and the worker threads used.
    pub wall: f64,
    pub threads: usize,
}

impl StudyResults {
    /// The result of a case, if it was run.
    pub fn get(&self, planets: usize, kind: ErrorKind, size: f64) -> Option<&CaseResult> {
        self.results.iter().find(|r| {
            r.case.planets == planets && r.case.kind == kind && (r.case.size - size).abs() < 1e-9
        })
    }

    pub fn normal(&self, planets: usize) -> Option<&CaseResult> {
        self.get(planets, ErrorKind::Normal, 0.0)
    }
}

/// Runs `cases` on `threads` worker threads; `configs` gives the configuration and tables for
/// each planet count. `progress(done, total)` is called after each case.
pub fn run_study(
    cases: &[Case],
    configs: &[(usize, GearboxConfig, Tables)],
    options: StudyOptions,
    threads: usize,
    progress: impl Fn(usize, usize) + Sync,
) -> Result<StudyResults, String> {
    let started = std::time::Instant::now();
    let threads = threads.clamp(1, cases.len().max(1));
    let slots = parallel_map(
        cases,
        threads,
        |&case| match configs.iter().find(|c| c.0 == case.planets) {
            Some((_, cfg, tables)) => {
                run_case(cfg, tables, case, options).map_err(|e| format!("{}: {e}", case.name()))
            }
            None => Err(format!("{}: no configuration", case.name())),
        },
        progress,
    )?;
    let mut results = Vec::with_capacity(cases.len());
    for slot in slots {
        results.push(slot?);
    }
    Ok(StudyResults {
        results,
        tier: configs.first().map(|c| c.1.solver.tier).unwrap_or_default(),
        time_step: options
            .time_step
            .or(configs.first().map(|c| c.1.solver.time_step.si()))
            .unwrap_or(0.0),
        band: options.band,
        wall: started.elapsed().as_secs_f64(),
        threads,
    })
}

/// `f` of every item on `threads` worker threads, in the items' order; `progress(done, total)`
/// after each. An error only if a worker panicked.
pub fn parallel_map<T: Sync, R: Send>(
    items: &[T],
    threads: usize,
    f: impl Fn(&T) -> R + Sync,
    progress: impl Fn(usize, usize) + Sync,
) -> Result<Vec<R>, String> {
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let slots: Mutex<Vec<Option<R>>> = Mutex::new((0..items.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..threads.clamp(1, items.len().max(1)) {
            scope.spawn(|| {
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(item) = items.get(k) else { break };
                    let result = f(item);
                    if let Ok(mut slots) = slots.lock() {
                        slots[k] = Some(result);
                    }
                    progress(done.fetch_add(1, Ordering::Relaxed) + 1, items.len());
                }
            });
        }
    });
    slots
        .into_inner()
        .map_err(|_| "a worker panicked".to_string())?
        .into_iter()
        .map(|r| r.ok_or_else(|| "an item was not computed (a worker panicked)".to_string()))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Resolving to a band keeps what is below it (a constant force, a 573 Hz mesh ripple)
    /// and removes what is above it (an 11 kHz ringing), on the forces' components and on the
    /// stresses; the load sharing follows the filtered forces. Reference: the 4th-order
    /// zero-phase Butterworth response |H|² (simulate::low_pass_zero_phase), 0.97 at 1.7 kHz
    /// and below 1e-3 at 11 kHz.
    #[test]
    fn resolving_keeps_the_band_and_removes_the_ringing() {
        let dt = 1e-5;
        let n = 4000;
        let t: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
        let w = |f: f64| 2.0 * std::f64::consts::PI * f;
        let ripple = |x: f64| 100.0 * (w(573.0) * x).sin();
        let ring = |x: f64| 50.0 * (w(11_000.0) * x).sin();
        let planet = |x: f64| [1000.0 + ripple(x) + ring(x), 0.0];
        let mut s = Series {
            dt,
            time: t.clone(),
            sun_vector: t.iter().map(|&x| [ring(x), 200.0]).collect(),
            carrier_vector: t.iter().map(|&x| [300.0, ring(x)]).collect(),
            planets: vec![vec![0.0; n]; 2],
            load_sharing: vec![vec![0.0; n]; 2],
            sun_max_stress: t.iter().map(|&x| 3e8 + 1e6 * ring(x)).collect(),
            sun_min_stress: vec![-4e8; n],
            ring_abs_stress: vec![2e8; n],
            planet_abs_stress: vec![vec![1e8; n]; 2],
            ..Default::default()
        };
        let pv = vec![t.iter().map(|&x| planet(x)).collect::<Vec<_>>(); 2];
        resolve(&mut s, &pv, crate::drivers::simulate::RESOLVED_BAND);
        // Away from the ends (the filter starts from the first sample at rest).
        for (k, &x) in t.iter().enumerate().take(n - 500).skip(500) {
            assert!((s.sun[k] - 200.0).abs() < 1.0, "{}", s.sun[k]);
            assert!((s.carrier[k] - 300.0).abs() < 1.0, "{}", s.carrier[k]);
            assert!(
                (s.sun_max_stress[k] - 3e8).abs() < 1e6,
                "{}",
                s.sun_max_stress[k]
            );
            // The mesh ripple passes (|H|² ≈ 1 at 573 Hz: within 1%), the ringing does not.
            let want = 1000.0 + ripple(x);
            assert!(
                (s.planets[0][k] - want).abs() < 2.0,
                "{} vs {want}",
                s.planets[0][k]
            );
            assert!((s.load_sharing[0][k] - 0.5).abs() < 1e-12);
        }
    }
}
