//! Offline driver: runs the model at the configuration's operating point and writes every step
//! as CSV plus a summary (`gearbox-twin simulate`). The same `Model` as the node's.

use crate::config::GearboxConfig;
use crate::fe::tables::Tables;
use crate::manufacturing::ManufacturingErrors;
use crate::model::{Model, ModelError, StepInput, StepOutput};
use serde::Serialize;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

/// What to run.
#[derive(Debug, Clone)]
pub struct SimulateOptions {
    /// Time run before recording, so that the start-up transient has decayed [s].
    pub settle: f64,
    /// Recorded duration [s].
    pub duration: f64,
    /// Scripted operating point (ramps, steps); `None`: the configuration's, constant.
    pub profile: Option<OperatingProfile>,
    /// Also write `bag/`: the inputs and the twin's window outputs as a rosbag2 MCAP bag.
    pub bag: bool,
    /// ROS time of model time 0 in the bag [ns since the Unix epoch] (0: the bag starts in
    /// 1970; `simulate --start-time`).
    pub start_time_ns: i64,
}

/// `simulate`'s bag (`DIR/bag`): what the node would have received and published, on a time
/// line on which model time 0 is ROS time `start` ([`SimulateOptions::start_time_ns`]). The operating point goes in at every step
/// (stamped at the step's end, where the model takes it, plus one at 0), the error set at 0,
/// and the steps are aggregated into the node's 100 Hz windows; so `replay DIR/bag` computes
/// the same windows (tests/replay_reproduces_simulate_and_is_deterministic.rs).
struct SimulateBag {
    recorder: crate::record::recorder::TwinRecorder,
    window: crate::twin::window::WindowAccumulator,
    steps_per_window: usize,
    dt_ns: i64,
    dt: f64,
    settle_ns: i64,
    first_step: u64,
    /// ROS time of model time 0 [ns].
    start: i64,
}

impl SimulateBag {
    fn create(
        dir: &Path,
        model: &Model,
        errors: &ManufacturingErrors,
        first: &StepInput,
        settle: f64,
        start: i64,
    ) -> Result<Self, SimulateError> {
        use crate::record::recorder::{RecordSet, TwinRecorder};
        let bag_err = |e: crate::bag::BagError| SimulateError::Io(e.to_string());
        replace_bag_dir(dir)?;
        let mut recorder = TwinRecorder::create(
            dir,
            "/",
            RecordSet {
                status: false,
                diagnostics: false,
            },
        )
        .map_err(bag_err)?;
        let mut errors_msg = crate::twin::input::errors_to_msg(errors);
        errors_msg.header.frame_id = FRAME_ID.into();
        errors_msg.header.stamp = crate::msgs::builtin_interfaces::Time::from_nanos(start);
        recorder.errors(start, &errors_msg).map_err(bag_err)?;
        let dt = model.time_step();
        // The node's default windows.
        let rate = crate::twin::params::TwinSettings::default().publish_rate;
        let steps_per_window = crate::twin::steps_per_window(rate, dt);
        let mut bag = SimulateBag {
            recorder,
            window: crate::twin::window::WindowAccumulator::new(
                model.gear_set().planets.iter().map(|p| p.angle).collect(),
                steps_per_window,
            ),
            steps_per_window,
            dt_ns: (dt * 1e9).round() as i64,
            dt,
            settle_ns: (settle * 1e9).round() as i64,
            first_step: 0,
            start,
        };
        bag.operating_point(0, first)?;
        Ok(bag)
    }

    /// The operating point at model time `stamp` [ns].
    fn operating_point(&mut self, stamp: i64, input: &StepInput) -> Result<(), SimulateError> {
        let stamp = self.start + stamp;
        let op = crate::msgs::OperatingPoint {
            header: crate::msgs::std_msgs::Header {
                stamp: crate::msgs::builtin_interfaces::Time::from_nanos(stamp),
                frame_id: FRAME_ID.into(),
            },
            input_speed: input.sun_speed,
            input_torque: input.sun_torque,
        };
        self.recorder
            .operating_point(stamp, &op)
            .map_err(|e| SimulateError::Io(e.to_string()))
    }

    /// Step `k` (from 0) took `input` (at its end) and gave `out`.
    fn step(&mut self, k: u64, input: &StepInput, out: &StepOutput) -> Result<(), SimulateError> {
        self.operating_point((k as i64 + 1) * self.dt_ns, input)?;
        if self.window.is_empty() {
            self.first_step = k;
        }
        // As the engine computes it (whole ns), so that both give the same offsets.
        let offset = ((k - self.first_step) as i64 * self.dt_ns) as f64 / 1e9;
        self.window.add(out, offset);
        if self.window.len() == self.steps_per_window {
            let start = self.first_step as i64 * self.dt_ns;
            let end = (k as i64 + 1) * self.dt_ns;
            let meta = crate::twin::window::WindowMeta {
                stamp: self.start + start,
                first_step: self.first_step,
                step_size: self.dt,
                duration: (end - start) as f64 * 1e-9,
                flags: if end <= self.settle_ns {
                    crate::msgs::PublishWindow::FLAG_SETTLING
                } else {
                    0
                },
                frame_id: FRAME_ID.into(),
            };
            let messages = self.window.messages(&meta);
            let w = crate::twin::WindowOutputs {
                messages,
                status: Default::default(),
                residuals: Vec::new(),
                measured: Vec::new(),
            };
            self.recorder
                .window(self.start + end, &w)
                .map_err(|e| SimulateError::Io(e.to_string()))?;
            self.window.clear();
        }
        Ok(())
    }

    fn finish(self) -> Result<(), SimulateError> {
        self.recorder
            .finish()
            .map_err(|e| SimulateError::Io(e.to_string()))
    }
}

/// The global frame's name in the bag (the node's default `frame_id`).
const FRAME_ID: &str = "gearbox";

/// Makes room for a new bag at `dir`: an earlier run's bag (only `metadata.yaml` and `.mcap`
/// files) is replaced; anything else there is an error rather than deleted.
fn replace_bag_dir(dir: &Path) -> Result<(), SimulateError> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(());
    };
    let ours = entries.flatten().all(|e| {
        let name = e.file_name().to_string_lossy().to_string();
        name == "metadata.yaml" || name.ends_with(".mcap")
    });
    if !ours {
        return Err(SimulateError::Io(format!(
            "{}: exists and holds more than a bag; remove it or choose another --out",
            dir.display()
        )));
    }
    std::fs::remove_dir_all(dir).map_err(|e| SimulateError::Io(format!("{}: {e}", dir.display())))
}

/// A scripted operating point: (time [s], sun speed [rad/s], sun torque [N·m]) points from
/// model time 0, linearly interpolated, the first held before and the last after. A step is
/// two points at the same time.
#[derive(Debug, Clone, PartialEq)]
pub struct OperatingProfile {
    points: Vec<[f64; 3]>,
}

/// Columns of a profile CSV file.
pub const PROFILE_HEADER: &str = "time_s,sun_speed_rad_s,sun_torque_N_m";

impl OperatingProfile {
    /// Checks the points: at least one; finite; times ≥ 0 and non-decreasing; speed and torque
    /// within the node's input limits ([`crate::twin::input::InputLimits::default`]: speed in
    /// [0, 1000] rad/s, torque of either sign within ±[`crate::config::MAX_INPUT_TORQUE`],
    /// negative: braking, on the coast flanks), checked by the node's own function.
    pub fn new(points: Vec<[f64; 3]>) -> Result<OperatingProfile, String> {
        if points.is_empty() {
            return Err("the profile has no points; valid is at least one row".into());
        }
        let names = ["time_s", "sun_speed_rad_s", "sun_torque_N_m"];
        for (k, p) in points.iter().enumerate() {
            for (v, name) in p.iter().zip(names) {
                if !v.is_finite() {
                    return Err(format!(
                        "point {}: `{name}` = {v}: valid is a finite value",
                        k + 1
                    ));
                }
            }
            if p[0] < 0.0 || (k > 0 && p[0] < points[k - 1][0]) {
                return Err(format!(
                    "point {}: `time_s` = {}: valid is ≥ 0 and ≥ the previous point's time",
                    k + 1,
                    p[0]
                ));
            }
            // The node's own input limits (the defaults of its `limits.*` parameters), checked
            // by the node's own function: a profile reaches the model only with what a live
            // operating_point could (issue 20, item 7).
            let op = crate::msgs::OperatingPoint {
                input_speed: p[1],
                input_torque: p[2],
                ..Default::default()
            };
            let limits = crate::twin::input::InputLimits::default();
            if let Err(e) = crate::twin::input::validate_operating_point(&op, &limits) {
                let (column, value) = if e.field == "input_speed" {
                    ("sun_speed_rad_s", p[1])
                } else {
                    ("sun_torque_N_m", p[2])
                };
                return Err(format!(
                    "point {}: `{column}` = {value}: valid range is {}",
                    k + 1,
                    e.range
                ));
            }
        }
        Ok(OperatingProfile { points })
    }

    /// Reads a CSV file with the header [`PROFILE_HEADER`] (`#` starts a comment line).
    pub fn from_csv(path: &Path) -> Result<OperatingProfile, String> {
        let text = crate::files::read_text(path, crate::files::MAX_PROFILE_FILE_BYTES)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        let at = |line: usize, what: String| format!("{}:{line}: {what}", path.display());
        let mut rows = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        match rows.next() {
            Some((_, h)) if h.replace(' ', "") == PROFILE_HEADER => {}
            Some((line, h)) => {
                return Err(at(
                    line,
                    format!("header `{h}`: expected `{PROFILE_HEADER}`"),
                ));
            }
            None => return Err(at(1, "empty file: expected a header and rows".into())),
        }
        let mut points = Vec::new();
        for (line, l) in rows {
            let values: Vec<&str> = l.split(',').map(str::trim).collect();
            if values.len() != 3 {
                return Err(at(line, format!("{} columns: expected 3", values.len())));
            }
            let mut p = [0.0; 3];
            for (k, v) in values.iter().enumerate() {
                p[k] = v
                    .parse()
                    .map_err(|_| at(line, format!("`{v}` is not a number")))?;
            }
            points.push(p);
        }
        OperatingProfile::new(points).map_err(|e| format!("{}: {e}", path.display()))
    }

    /// The operating point at model time `t`.
    pub fn at(&self, t: f64) -> StepInput {
        let p = &self.points;
        let k = p.partition_point(|q| q[0] <= t);
        let [speed, torque] = if k == 0 {
            [p[0][1], p[0][2]]
        } else if k == p.len() {
            [p[k - 1][1], p[k - 1][2]]
        } else {
            let (a, b) = (p[k - 1], p[k]);
            let w = (t - a[0]) / (b[0] - a[0]);
            [a[1] + w * (b[1] - a[1]), a[2] + w * (b[2] - a[2])]
        };
        StepInput {
            sun_speed: speed,
            sun_torque: torque,
        }
    }

    /// Time of the last point [s].
    pub fn end(&self) -> f64 {
        self.points[self.points.len() - 1][0]
    }
}

/// Mean, extremes and peak-to-peak of one recorded quantity.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Stats {
    pub mean: f64,
    pub min: f64,
    pub max: f64,
    pub peak_to_peak: f64,
}

impl Stats {
    fn of(values: impl Iterator<Item = f64>) -> Stats {
        let (mut sum, mut n, mut min, mut max) = (0.0, 0usize, f64::INFINITY, f64::NEG_INFINITY);
        for v in values {
            sum += v;
            n += 1;
            min = min.min(v);
            max = max.max(v);
        }
        Stats {
            mean: sum / n.max(1) as f64,
            min,
            max,
            peak_to_peak: max - min,
        }
    }
}

/// The summary of a run (`summary.json`). Forces [N], stresses [Pa], LS dimensionless.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub planets: usize,
    /// The contact model the run used.
    pub tier: crate::config::Tier,
    pub time_step: f64,
    pub settle: f64,
    pub duration: f64,
    pub steps: usize,
    pub sun_bearing: Stats,
    /// Semi-major axis [N] of the ellipse the sun bearing force vector traces at three times
    /// the mesh frequency, seen from the carrier (its forward plus backward whirl amplitude at
    /// 3 f_m over the recorded window; the meshes excite it at multiples of f_m in the carrier
    /// frame, at 3 f_m ± the carrier speed in the fixed one): the harmonic next to the sun's
    /// translational modes (docs/model.md).
    pub sun_bearing_third_mesh_harmonic: f64,
    pub carrier_bearing: Stats,
    /// The sun and carrier bearing forces resolved to [`RESOLVED_BAND`] Hz: magnitude of the
    /// force vector through a zero-phase low-pass ([`low_pass_zero_phase`]). In a balanced set
    /// the full-band mean |F| is set by the ~11 kHz sun translational modes resonating with a
    /// high mesh harmonic (19 f_m for the OH-58), lightly damped (ζ ≈ 0.35%) and converged at
    /// no real-time step; this band is what the twin resolves (docs/model.md).
    pub sun_bearing_resolved: Stats,
    pub carrier_bearing_resolved: Stats,
    pub planet_bearing: Vec<Stats>,
    pub load_sharing: Vec<Stats>,
    /// Peak LS over 1/N (paper §2).
    pub overload_sharing: f64,
    /// Sun fillet: largest tensile and largest compressive principal stress (the paper's
    /// maximum and minimum critical stress).
    pub sun_max_tensile_stress: Stats,
    pub sun_max_compressive_stress: Stats,
    /// The same for the ring and each planet.
    pub ring_max_tensile_stress: Stats,
    pub ring_max_compressive_stress: Stats,
    pub planet_max_tensile_stress: Vec<Stats>,
    pub planet_max_compressive_stress: Vec<Stats>,
    /// Steps whose LCP did not report `Solved`.
    pub unsolved_steps: usize,
    /// Steps that left a contact candidate out (`StepOutput::contact_incomplete`).
    pub contact_incomplete_steps: usize,
    /// Simulated seconds per wall-clock second.
    pub real_time_factor: f64,
}

/// The band [Hz] of [`Summary::sun_bearing_resolved`]: below the OH-58's planet modes
/// (6.8–8.2 kHz) and sun translational modes (11 kHz), above 5 f_m (2.9 kHz), and below the
/// Nyquist frequency of the coarsest step that gets it right (1e-4 s: 5 kHz).
pub const RESOLVED_BAND: f64 = 4000.0;

/// Zero-phase low-pass of a signal sampled every `dt` [s]: a second-order Butterworth biquad
/// (bilinear transform, pre-warped to `cutoff` [Hz]) run forward and then backward, so that
/// the response is |H|² (−6 dB at the cutoff, 4th-order roll-off) with no delay. Starts from
/// the first (last) sample as a steady state, so a constant passes unchanged. A cutoff at or
/// above the Nyquist frequency returns the signal.
pub fn low_pass_zero_phase(signal: &[f64], dt: f64, cutoff: f64) -> Vec<f64> {
    let nyquist = 0.5 / dt;
    if signal.is_empty() || cutoff >= nyquist {
        return signal.to_vec();
    }
    let k = (std::f64::consts::PI * cutoff * dt).tan();
    let q = std::f64::consts::FRAC_1_SQRT_2;
    let norm = 1.0 / (1.0 + k / q + k * k);
    let b0 = k * k * norm;
    let (b1, b2) = (2.0 * b0, b0);
    let a1 = 2.0 * (k * k - 1.0) * norm;
    let a2 = (1.0 - k / q + k * k) * norm;
    let pass = |x: &mut Vec<f64>| {
        // Direct form II transposed, its state at rest for the first sample's constant.
        let x0 = x[0];
        let (mut z1, mut z2) = (x0 * (1.0 - b0), x0 * (b2 - a2));
        for v in x.iter_mut() {
            let input = *v;
            let y = b0 * input + z1;
            z1 = b1 * input - a1 * y + z2;
            z2 = b2 * input - a2 * y;
            *v = y;
        }
    };
    let mut y = signal.to_vec();
    pass(&mut y);
    y.reverse();
    pass(&mut y);
    y.reverse();
    y
}

/// Magnitudes of force vectors after [`low_pass_zero_phase`] of each component.
fn resolved_magnitudes(vectors: impl Iterator<Item = [f64; 2]> + Clone, dt: f64) -> Vec<f64> {
    let x: Vec<f64> = vectors.clone().map(|v| v[0]).collect();
    let y: Vec<f64> = vectors.map(|v| v[1]).collect();
    let (x, y) = (
        low_pass_zero_phase(&x, dt, RESOLVED_BAND),
        low_pass_zero_phase(&y, dt, RESOLVED_BAND),
    );
    x.iter().zip(&y).map(|(a, b)| a.hypot(*b)).collect()
}

/// The semi-major axis of the ellipse a force vector sampled every `dt` traces at
/// `frequency` [Hz]: |c₊| + |c₋|, the amplitudes of its forward and backward whirl,
/// c± = mean of (F_x + i F_y) e^{∓iωt}. Exact for a whole number of periods in the samples;
/// with N samples the leakage of the other harmonics is of order 1/N. 0 for no samples.
pub fn whirl_amplitude(vectors: &[[f64; 2]], dt: f64, frequency: f64) -> f64 {
    let n = vectors.len();
    if n == 0 {
        return 0.0;
    }
    let w = 2.0 * std::f64::consts::PI * frequency;
    let (mut fwd, mut bwd) = ([0.0; 2], [0.0; 2]);
    for (k, v) in vectors.iter().enumerate() {
        let (s, c) = (w * k as f64 * dt).sin_cos();
        // (x + iy)(c ∓ is)
        fwd[0] += v[0] * c + v[1] * s;
        fwd[1] += v[1] * c - v[0] * s;
        bwd[0] += v[0] * c - v[1] * s;
        bwd[1] += v[1] * c + v[0] * s;
    }
    (fwd[0].hypot(fwd[1]) + bwd[0].hypot(bwd[1])) / n as f64
}

/// Runs the model and writes `steps.csv` and `summary.json` into `out`.
pub fn run(
    cfg: &GearboxConfig,
    tables: &Tables,
    errors: &ManufacturingErrors,
    options: SimulateOptions,
    out: &Path,
    mut progress: impl FnMut(f64),
) -> Result<Summary, SimulateError> {
    let mut model = Model::new(cfg, tables)?;
    model.set_errors(errors)?;
    let dt = model.time_step();
    let constant = StepInput {
        sun_speed: cfg.operating_point.input_speed.si(),
        sun_torque: cfg.operating_point.input_torque.si(),
    };
    // The measured input at the end of step k (model time (k + 1)·dt).
    let input = |k: usize| match &options.profile {
        Some(profile) => profile.at((k + 1) as f64 * dt),
        None => constant,
    };
    let settle_steps = (options.settle / dt).round() as usize;
    let steps = ((options.duration / dt).round() as usize).max(1);
    std::fs::create_dir_all(out)
        .map_err(|e| SimulateError::Io(format!("{}: {e}", out.display())))?;
    let mut bag = match options.bag {
        true => {
            let first = match &options.profile {
                Some(profile) => profile.at(0.0),
                None => constant,
            };
            Some(SimulateBag::create(
                &out.join("bag"),
                &model,
                errors,
                &first,
                options.settle,
                options.start_time_ns,
            )?)
        }
        false => None,
    };
    let started = std::time::Instant::now();
    for k in 0..settle_steps {
        let step_input = input(k);
        let o = model.step(&step_input)?;
        if let Some(bag) = &mut bag {
            bag.step(k as u64, &step_input, o)?;
        }
        if k % 200 == 0 {
            progress(k as f64 / (settle_steps + steps) as f64);
        }
    }
    let csv_path = out.join("steps.csv");
    let file = std::fs::File::create(&csv_path)
        .map_err(|e| SimulateError::Io(format!("{}: {e}", csv_path.display())))?;
    let mut csv = std::io::BufWriter::new(file);
    let planets = model.gear_set().planets.len();
    let io = |e: std::io::Error| SimulateError::Io(format!("{}: {e}", csv_path.display()));
    writeln!(csv, "{}", header(planets)).map_err(io)?;
    let mut recorded: Vec<StepOutput> = Vec::with_capacity(steps);
    let mut line = String::new();
    for k in 0..steps {
        let step_input = input(settle_steps + k);
        let o = model.step(&step_input)?;
        if let Some(bag) = &mut bag {
            bag.step((settle_steps + k) as u64, &step_input, o)?;
        }
        line.clear();
        row(o, &step_input, &mut line);
        writeln!(csv, "{line}").map_err(io)?;
        recorded.push(o.clone());
        if k % 200 == 0 {
            progress((settle_steps + k) as f64 / (settle_steps + steps) as f64);
        }
    }
    csv.flush().map_err(io)?;
    if let Some(bag) = bag {
        bag.finish()?;
    }
    progress(1.0);
    let wall = started.elapsed().as_secs_f64();
    let peak_ls = recorded
        .iter()
        .flat_map(|o| o.load_sharing.iter().copied())
        .fold(0.0, f64::max);
    let third_mesh_harmonic = 3.0
        * model
            .gear_set()
            .kinematics_at(cfg.operating_point.input_speed.si())
            .mesh_frequency;
    let sun_in_carrier_frame: Vec<[f64; 2]> = recorded
        .iter()
        .map(|o| {
            let (s, c) = o.carrier_angle.sin_cos();
            let [x, y] = o.sun.vector;
            [c * x + s * y, c * y - s * x]
        })
        .collect();
    let summary = Summary {
        sun_bearing_third_mesh_harmonic: whirl_amplitude(
            &sun_in_carrier_frame,
            dt,
            third_mesh_harmonic,
        ),
        planets,
        tier: cfg.solver.tier,
        time_step: dt,
        settle: settle_steps as f64 * dt,
        duration: steps as f64 * dt,
        steps,
        sun_bearing: Stats::of(recorded.iter().map(|o| o.sun.magnitude)),
        carrier_bearing: Stats::of(recorded.iter().map(|o| o.carrier.magnitude)),
        sun_bearing_resolved: Stats::of(
            resolved_magnitudes(recorded.iter().map(|o| o.sun.vector), dt).into_iter(),
        ),
        carrier_bearing_resolved: Stats::of(
            resolved_magnitudes(recorded.iter().map(|o| o.carrier.vector), dt).into_iter(),
        ),
        planet_bearing: (0..planets)
            .map(|i| Stats::of(recorded.iter().map(|o| o.planets[i].magnitude)))
            .collect(),
        load_sharing: (0..planets)
            .map(|i| Stats::of(recorded.iter().map(|o| o.load_sharing[i])))
            .collect(),
        overload_sharing: peak_ls * planets as f64,
        sun_max_tensile_stress: Stats::of(recorded.iter().map(|o| o.sun_stress.max_tensile.value)),
        sun_max_compressive_stress: Stats::of(
            recorded.iter().map(|o| o.sun_stress.max_compressive.value),
        ),
        ring_max_tensile_stress: Stats::of(
            recorded.iter().map(|o| o.ring_stress.max_tensile.value),
        ),
        ring_max_compressive_stress: Stats::of(
            recorded.iter().map(|o| o.ring_stress.max_compressive.value),
        ),
        planet_max_tensile_stress: (0..planets)
            .map(|i| {
                Stats::of(
                    recorded
                        .iter()
                        .map(|o| o.planet_stress[i].max_tensile.value),
                )
            })
            .collect(),
        planet_max_compressive_stress: (0..planets)
            .map(|i| {
                Stats::of(
                    recorded
                        .iter()
                        .map(|o| o.planet_stress[i].max_compressive.value),
                )
            })
            .collect(),
        unsolved_steps: recorded
            .iter()
            .filter(|o| o.lcp.status != crate::contact::LcpStatus::Solved)
            .count(),
        contact_incomplete_steps: recorded.iter().filter(|o| o.contact_incomplete).count(),
        real_time_factor: (settle_steps + steps) as f64 * dt / wall,
    };
    let plot_warning = write_plots(
        out,
        &recorded,
        model.gear_set().ring.teeth,
        cfg.bearings.planet.translational_stiffness.si(),
    )?;
    let json =
        serde_json::to_string_pretty(&summary).map_err(|e| SimulateError::Io(e.to_string()))?;
    let summary_path = out.join("summary.json");
    std::fs::write(&summary_path, json)
        .map_err(|e| SimulateError::Io(format!("{}: {e}", summary_path.display())))?;
    if let Some(w) = plot_warning {
        eprintln!("warning: {w}");
    }
    Ok(summary)
}

/// Pairs each name with its trace, as the plot helpers take them.
fn named<'a>(names: &'a [String], traces: &'a [Vec<f64>]) -> Vec<(&'a str, &'a [f64])> {
    names
        .iter()
        .map(String::as_str)
        .zip(traces.iter().map(Vec::as_slice))
        .collect()
}

/// The run's figures in the paper's style: `bearing_forces` (sun and carrier bearing forces and
/// the planets' load sharing against tooth-mesh cycles) and `planet_forces` (planet bearing
/// forces and the locus of planet 1's centre relative to its pin, in µm), each as SVG and PNG,
/// with a zoom panel of the last few mesh cycles beside each time panel.
/// Returns a warning when the PNGs had to be drawn without a font.
fn write_plots(
    out: &Path,
    recorded: &[StepOutput],
    ring_teeth: usize,
    planet_bearing_stiffness: f64,
) -> Result<Option<String>, SimulateError> {
    use crate::plot::paper::{self, Locus, TimeAxis};
    let Some(first) = recorded.first() else {
        return Ok(None);
    };
    // Tooth-mesh cycles from the carrier angle (exact also for a scripted speed).
    let cycles: Vec<f64> = recorded
        .iter()
        .map(|o| {
            (o.carrier_angle - first.carrier_angle) * ring_teeth as f64
                / (2.0 * std::f64::consts::PI)
        })
        .collect();
    let column = |f: &dyn Fn(&StepOutput) -> f64| recorded.iter().map(f).collect::<Vec<f64>>();
    let planets = first.planets.len();
    let names: Vec<String> = (1..=planets).map(|i| format!("planet {i}")).collect();
    let sharing: Vec<Vec<f64>> = (0..planets)
        .map(|i| column(&|o| o.load_sharing[i]))
        .collect();
    let forces: Vec<Vec<f64>> = (0..planets)
        .map(|i| column(&|o| o.planets[i].magnitude))
        .collect();
    let (sharing_refs, force_refs) = (named(&names, &sharing), named(&names, &forces));
    let sun = column(&|o| o.sun.magnitude);
    let carrier = column(&|o| o.carrier.magnitude);
    // Planet 1's centre relative to its pin: the bearing force is −k × the stretch.
    let lx = column(&|o| -o.planets[0].vector[0] / planet_bearing_stiffness);
    let ly = column(&|o| -o.planets[0].vector[1] / planet_bearing_stiffness);
    let bearings = paper::bearings_and_load_sharing_figure(
        "Sun and carrier bearing forces and planet load sharing",
        TimeAxis::MeshCycles(&cycles),
        &sun,
        &carrier,
        &sharing_refs,
    );
    let planet = paper::planet_forces_and_locus_figure(
        "Planet bearing forces and the locus of planet 1's centre",
        &cycles,
        &force_refs,
        Locus {
            name: "planet 1",
            axes: ["Global x from the pin", "Global y from the pin"],
            x: &lx,
            y: &ly,
        },
    );
    // A zoom of the last few mesh cycles beside each time panel (the paper's figures show a
    // few cycles: a whole run of ~100 is a solid band).
    let figures = match paper::zoom_window(&cycles) {
        Some(window) => [
            (
                "bearing_forces",
                paper::with_zoom(bearings, window).with_size(1500, 900),
            ),
            (
                "planet_forces",
                paper::with_zoom(planet, window).with_size(1800, 600),
            ),
        ],
        None => [
            ("bearing_forces", bearings.with_size(1000, 900)),
            ("planet_forces", planet.with_size(1400, 600)),
        ],
    };
    let mut warning = None;
    for (stem, figure) in figures {
        let written = figure
            .write(&out.join(stem))
            .map_err(|e| SimulateError::Io(e.to_string()))?;
        if let Err(why) = written.png_text {
            warning = Some(format!("PNG figures drawn without text: {why}"));
        }
    }
    Ok(warning)
}

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum SimulateError {
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error("cannot write output: {0}")]
    Io(String),
}

fn header(planets: usize) -> String {
    let mut h = String::from(
        "time_s,sun_speed_rad_s,sun_torque_N_m,sun_fx_N,sun_fy_N,sun_f_N,carrier_fx_N,carrier_fy_N,carrier_f_N",
    );
    for i in 1..=planets {
        let _ = write!(
            h,
            ",planet{i}_fx_N,planet{i}_fy_N,planet{i}_f_N,planet{i}_ls,sun_mesh{i}_N,ring_mesh{i}_N"
        );
    }
    h.push_str(",pairs_in_contact,coast_pairs,sun_max_tensile_Pa,sun_max_compressive_Pa,sun_twist_rad,lcp_solved");
    h.push_str(",ring_max_tensile_Pa,ring_max_compressive_Pa");
    for i in 1..=planets {
        let _ = write!(h, ",planet{i}_max_tensile_Pa,planet{i}_max_compressive_Pa");
    }
    h
}

fn row(o: &StepOutput, input: &StepInput, s: &mut String) {
    let _ = write!(
        s,
        "{:.7},{:.6},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3}",
        o.time,
        input.sun_speed,
        input.sun_torque,
        o.sun.vector[0],
        o.sun.vector[1],
        o.sun.magnitude,
        o.carrier.vector[0],
        o.carrier.vector[1],
        o.carrier.magnitude
    );
    for i in 0..o.planets.len() {
        let p = o.planets[i];
        let _ = write!(
            s,
            ",{:.3},{:.3},{:.3},{:.6},{:.3},{:.3}",
            p.vector[0],
            p.vector[1],
            p.magnitude,
            o.load_sharing[i],
            o.sun_mesh_load[i],
            o.ring_mesh_load[i]
        );
    }
    let _ = write!(
        s,
        ",{},{},{:.1},{:.1},{:.9e},{}",
        o.pairs_in_contact,
        o.coast_pairs_in_contact,
        o.sun_stress.max_tensile.value,
        o.sun_stress.max_compressive.value,
        o.sun_twist,
        u8::from(o.lcp.status == crate::contact::LcpStatus::Solved)
    );
    for g in std::iter::once(&o.ring_stress).chain(&o.planet_stress) {
        let _ = write!(
            s,
            ",{:.1},{:.1}",
            g.max_tensile.value, g.max_compressive.value
        );
    }
}

/// The summary as the table `simulate` prints.
pub fn table(s: &Summary) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "{} planets, {} tier, dt = {} s, {} steps recorded over {:.4} s after {:.4} s settling",
        s.planets,
        s.tier.name(),
        s.time_step,
        s.steps,
        s.duration,
        s.settle
    );
    let _ = writeln!(
        t,
        "{:<24} {:>11} {:>11} {:>11} {:>11}",
        "", "mean", "min", "max", "peak-peak"
    );
    let mut line = |name: &str, st: &Stats, scale: f64| {
        let _ = writeln!(
            t,
            "{name:<24} {:>11.2} {:>11.2} {:>11.2} {:>11.2}",
            st.mean * scale,
            st.min * scale,
            st.max * scale,
            st.peak_to_peak * scale
        );
    };
    line("sun bearing [N]", &s.sun_bearing, 1.0);
    line("carrier bearing [N]", &s.carrier_bearing, 1.0);
    for (i, p) in s.planet_bearing.iter().enumerate() {
        line(&format!("planet {} bearing [N]", i + 1), p, 1.0);
    }
    for (i, p) in s.load_sharing.iter().enumerate() {
        line(&format!("planet {} LS [%]", i + 1), p, 100.0);
    }
    line("sun max tensile [MPa]", &s.sun_max_tensile_stress, 1e-6);
    line("sun max compr. [MPa]", &s.sun_max_compressive_stress, 1e-6);
    line("ring max tensile [MPa]", &s.ring_max_tensile_stress, 1e-6);
    line(
        "ring max compr. [MPa]",
        &s.ring_max_compressive_stress,
        1e-6,
    );
    for (i, (t, c)) in s
        .planet_max_tensile_stress
        .iter()
        .zip(&s.planet_max_compressive_stress)
        .enumerate()
    {
        line(&format!("planet {} max tens. [MPa]", i + 1), t, 1e-6);
        line(&format!("planet {} max compr. [MPa]", i + 1), c, 1e-6);
    }
    let _ = writeln!(
        t,
        "overload sharing {:.4}; unsolved LCP steps {}; steps with a contact candidate left out {}; real-time factor {:.3}",
        s.overload_sharing, s.unsolved_steps, s.contact_incomplete_steps, s.real_time_factor
    );
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// A profile's torque may take either sign (a reversal from drive to coast), within the
    /// one bound ±config::MAX_INPUT_TORQUE; beyond it the error names the column and range.
    #[test]
    fn profile_torque_of_either_sign_within_the_one_bound() {
        let p = OperatingProfile::new(vec![
            [0.0, 169.65, 1412.0],
            [0.02, 169.65, 1412.0],
            [0.02, 169.65, -1412.0],
        ])
        .unwrap();
        assert_eq!(p.at(0.01).sun_torque, 1412.0);
        assert_eq!(p.at(0.03).sun_torque, -1412.0);
        let max = crate::config::MAX_INPUT_TORQUE;
        assert!(OperatingProfile::new(vec![[0.0, 0.0, -max]]).is_ok());
        let e = OperatingProfile::new(vec![[0.0, 0.0, 0.0], [0.1, 0.0, -1.5e4]]).unwrap_err();
        assert_eq!(
            e,
            "point 2: `sun_torque_N_m` = -15000: valid range is a finite value in \
             [-10000, 10000] N*m"
        );
        let e = OperatingProfile::new(vec![[0.0, 0.0, f64::NAN]]).unwrap_err();
        assert!(e.contains("`sun_torque_N_m` = NaN"), "{e}");
    }

    /// Issue 20, item 7: a profile's speed is held to the node's input limit too (the default
    /// `limits.max_input_speed`, 1000 rad/s): 1e6 rad/s gave 71 MN planet loads. The edge is
    /// accepted, a step past it and a negative speed are refused naming the column and range.
    #[test]
    fn profile_speed_within_the_nodes_input_limit() {
        let max = crate::twin::input::InputLimits::default().max_input_speed;
        assert!(OperatingProfile::new(vec![[0.0, max, 1412.0]]).is_ok());
        for bad in [max * 1.001, 1e6, -5.0] {
            let e =
                OperatingProfile::new(vec![[0.0, 169.65, 1412.0], [0.1, bad, 1412.0]]).unwrap_err();
            assert_eq!(
                e,
                format!(
                    "point 2: `sun_speed_rad_s` = {bad}: valid range is a finite value in \
                     [0, {max}] rad/s"
                )
            );
        }
        let e = OperatingProfile::new(vec![[0.0, 169.65, 1e12]]).unwrap_err();
        assert!(e.contains("`sun_torque_N_m` = 1000000000000"), "{e}");
    }

    /// TEST GOAL: `whirl_amplitude` recovers the semi-major axis of a force ellipse. Reference:
    /// the closed form of a synthetic vector, a mean offset + an ellipse (semi-axes 3 and 1 N,
    /// tilted 0.4 rad) at 2 kHz + a circle of 5 N at 500 Hz, over whole periods of both;
    /// tolerance 1e-9 N (round-off).
    /// TEST GOAL: the zero-phase low-pass passes a constant unchanged and scales a sine by the
    /// closed form of a bilinear second-order Butterworth run twice,
    /// |H|² = 1 / (1 + (tan(π f dt) / tan(π f_c dt))⁴), with no phase shift. Reference: that
    /// formula; tolerance 2e-3 of the amplitude away from the ends (the start-up transient of
    /// the steady-state initial condition decays within a few periods of the cutoff).
    #[test]
    fn low_pass_matches_the_butterworth_closed_form() {
        let dt = 1e-5;
        let n = 20_000;
        let constant = low_pass_zero_phase(&vec![3.5; n], dt, RESOLVED_BAND);
        assert!(constant.iter().all(|v| (v - 3.5).abs() < 1e-9));
        for f in [500.0, 1718.0, 4000.0, 11_000.0] {
            let x: Vec<f64> = (0..n)
                .map(|k| (2.0 * std::f64::consts::PI * f * k as f64 * dt).sin())
                .collect();
            let y = low_pass_zero_phase(&x, dt, RESOLVED_BAND);
            let ratio = ((std::f64::consts::PI * f * dt).tan()
                / (std::f64::consts::PI * RESOLVED_BAND * dt).tan())
            .powi(4);
            let gain = 1.0 / (1.0 + ratio);
            let worst = (n / 4..3 * n / 4)
                .map(|k| (y[k] - gain * x[k]).abs())
                .fold(0.0, f64::max);
            assert!(worst < 2e-3, "{f} Hz: gain {gain}, worst deviation {worst}");
        }
        // At or above the Nyquist frequency there is nothing to remove.
        assert_eq!(
            low_pass_zero_phase(&[1.0, -1.0], 1e-4, 6000.0),
            vec![1.0, -1.0]
        );
    }

    #[test]
    fn whirl_amplitude_is_the_ellipses_semi_major_axis() {
        let (f, g, dt) = (2000.0, 500.0, 1e-6);
        let n = 20_000;
        let (a, b, tilt) = (3.0, 1.0, 0.4f64);
        let v: Vec<[f64; 2]> = (0..n)
            .map(|k| {
                let t = k as f64 * dt;
                let (e, p) = (
                    [a * (2.0 * PI * f * t).cos(), b * (2.0 * PI * f * t).sin()],
                    2.0 * PI * g * t,
                );
                let (s, c) = tilt.sin_cos();
                [
                    40.0 + c * e[0] - s * e[1] + 5.0 * p.cos(),
                    -7.0 + s * e[0] + c * e[1] + 5.0 * p.sin(),
                ]
            })
            .collect();
        let got = whirl_amplitude(&v, dt, f);
        assert!((got - a).abs() < 1e-9, "{got}");
        assert_eq!(whirl_amplitude(&[], dt, f), 0.0);
    }
}

/// `simulate --start-time`: a UTC time as RFC 3339 with `Z` (`2026-12-18T00:00:00Z`,
/// fractional seconds to the ns allowed) or seconds since the Unix epoch (`1797552000.5`), as
/// ns since the epoch, from 1970 to 2262 (what a ROS stamp of signed 64-bit ns holds).
pub fn parse_start_time(text: &str) -> Result<i64, String> {
    let range = "valid: a UTC time as RFC 3339 (e.g. 2026-12-18T00:00:00Z) or seconds since \
                 the Unix epoch, from 1970-01-01T00:00:00Z to 2262-04-11T23:47:16Z";
    let bad = || format!("--start-time `{text}`: {range}");
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    // Whole seconds and the digits of the fraction, in integers: f64 would round the ns.
    let (whole, frac) = if let Some(t) = text.strip_suffix('Z') {
        let (date, time) = t.split_once('T').ok_or_else(bad)?;
        let num = |s: &str, n: usize| -> Result<i64, String> {
            if s.len() != n || !digits(s) {
                return Err(bad());
            }
            s.parse::<i64>().map_err(|_| bad())
        };
        let d: Vec<&str> = date.split('-').collect();
        let [y, mo, da] = d[..] else {
            return Err(bad());
        };
        let (y, mo, da) = (num(y, 4)?, num(mo, 2)?, num(da, 2)?);
        let (hms, frac) = time.split_once('.').unwrap_or((time, ""));
        let h: Vec<&str> = hms.split(':').collect();
        let [hh, mi, ss] = h[..] else {
            return Err(bad());
        };
        let (hh, mi, ss) = (num(hh, 2)?, num(mi, 2)?, num(ss, 2)?);
        let leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
        let days_in = [
            31,
            if leap { 29 } else { 28 },
            31,
            30,
            31,
            30,
            31,
            31,
            30,
            31,
            30,
            31,
        ];
        if !(1..=12).contains(&mo)
            || da < 1
            || da > days_in[(mo - 1) as usize]
            || hh > 23
            || mi > 59
            || ss > 59
        {
            return Err(bad());
        }
        // Days from 1970-01-01 of the proleptic Gregorian date (H. Hinnant's days_from_civil).
        let (yy, mm) = if mo <= 2 {
            (y - 1, mo + 9)
        } else {
            (y, mo - 3)
        };
        let era = yy.div_euclid(400);
        let yoe = yy - era * 400;
        let doy = (153 * mm + 2) / 5 + da - 1;
        let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
        let days = era * 146_097 + doe - 719_468;
        (days * 86_400 + hh * 3600 + mi * 60 + ss, frac)
    } else {
        let (whole, frac) = text.split_once('.').unwrap_or((text, ""));
        if !digits(whole) {
            return Err(bad());
        }
        (whole.parse::<i64>().map_err(|_| bad())?, frac)
    };
    if !(frac.is_empty() || digits(frac)) || frac.len() > 9 {
        return Err(bad());
    }
    let frac_ns = format!("{frac:0<9}").parse::<i64>().map_err(|_| bad())?;
    whole
        .checked_mul(1_000_000_000)
        .and_then(|ns| ns.checked_add(frac_ns))
        .filter(|&ns| ns >= 0)
        .ok_or_else(bad)
}

#[cfg(test)]
mod start_time_tests {
    use super::parse_start_time;

    /// Reference: `date -u -d 2026-12-18T00:00:00Z +%s` = 1797552000 (GNU date), and the
    /// epoch itself; a leap day, fractional seconds, and what is refused.
    #[test]
    fn parses_rfc3339_utc_and_epoch_seconds() {
        assert_eq!(parse_start_time("1970-01-01T00:00:00Z"), Ok(0));
        assert_eq!(
            parse_start_time("2026-12-18T00:00:00Z"),
            Ok(1_797_552_000_000_000_000)
        );
        assert_eq!(
            parse_start_time("1797552000"),
            Ok(1_797_552_000_000_000_000)
        );
        // 2024-02-29T12:30:15.25Z: `date -u -d 2024-02-29T12:30:15Z +%s` = 1709209815.
        assert_eq!(
            parse_start_time("2024-02-29T12:30:15.25Z"),
            Ok(1_709_209_815_250_000_000)
        );
        for bad in [
            "2025-02-29T00:00:00Z",
            "2026-12-18T00:00:00",
            "2026-12-18 00:00:00Z",
            "2026-13-01T00:00:00Z",
            "2026-12-18T24:00:00Z",
            "-1",
            "1e300",
            "9223372037",
            "1.0000000001",
            "NaN",
            "yesterday",
        ] {
            let e = parse_start_time(bad).unwrap_err();
            assert!(
                e.contains("--start-time") && e.contains("RFC 3339"),
                "{bad}: {e}"
            );
        }
    }
}
