//! `simulate --bag`: writes what the node would have received and published (operating
//! points, the error set, the 100 Hz windows) as a ROS 2 bag beside the CSV.

use super::SimulateError;
use crate::manufacturing::ManufacturingErrors;
use crate::model::{Model, StepInput, StepOutput};
use std::path::Path;

/// `simulate`'s bag (`DIR/bag`): what the node would have received and published, on a time
/// line on which model time 0 is ROS time `start` ([`SimulateOptions::start_time_ns`]). The operating point goes in at every step
/// (stamped at the step's end, where the model takes it, plus one at 0), the error set at 0,
/// and the steps are aggregated into the node's 100 Hz windows; so `replay DIR/bag` computes
/// the same windows (tests/replay_reproduces_simulate_and_is_deterministic.rs).
pub(super) struct SimulateBag {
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
    pub(super) fn create(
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
    pub(super) fn operating_point(
        &mut self,
        stamp: i64,
        input: &StepInput,
    ) -> Result<(), SimulateError> {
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
    pub(super) fn step(
        &mut self,
        k: u64,
        input: &StepInput,
        out: &StepOutput,
    ) -> Result<(), SimulateError> {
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

    pub(super) fn finish(self) -> Result<(), SimulateError> {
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
