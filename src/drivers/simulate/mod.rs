//! Offline driver: runs the model at the configuration's operating point and writes every step
//! as CSV plus a summary (`gearbox-twin simulate`). The same `Model` as the node's.

use crate::config::GearboxConfig;
use crate::fe::tables::Tables;
use crate::manufacturing::ManufacturingErrors;
use crate::model::{Model, ModelError, StepInput, StepOutput};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

mod bag;
mod profile;
mod summary;

use bag::SimulateBag;
pub use profile::{OperatingProfile, PROFILE_HEADER, parse_start_time};
use summary::resolved_magnitudes;
pub use summary::{RESOLVED_BAND, Stats, Summary, low_pass_zero_phase, table, whirl_amplitude};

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
