//! The twin's topics in a bag: the inputs as the twin received them and everything it
//! publishes per window. The inputs a node may take instead of or beside the three of
//! DESIGN.md §4 (`joint_states`, `measured/load_samples`, `measured/wrench/<bearing>`) get
//! their topic when their first message is recorded; what the twin derived from them is
//! recorded on the three (the operating point it took from a JointState on `operating_point`,
//! the measured windows it assembled from load samples on `measured/bearing_loads`), so that
//! `replay` and `compare` read such a bag as any other. One writer for the node (`run --record`), `simulate --out` and
//! `replay`, so that their bags have the same topics, types and QoS and any of them can be
//! replayed or compared.

use crate::bag::{BagError, BagOptions, BagWriter, QosProfile, Topic};
use crate::msgs::{self, diagnostic_msgs};
use crate::twin::WindowOutputs;
use std::path::Path;

/// Topic names relative to the twin's namespace (DESIGN.md §4).
pub mod topics {
    pub const OPERATING_POINT: &str = "operating_point";
    pub const MANUFACTURING_ERRORS: &str = "manufacturing_errors";
    pub const MEASURED: &str = "measured/bearing_loads";
    pub const JOINT_STATES: &str = crate::twin::input::JOINT_STATES;
    pub const LOAD_SAMPLES: &str = crate::twin::measured::LOAD_SAMPLES_TOPIC;
    pub const ESTIMATED_ERRORS: &str = "estimated_errors";
    pub const BEARING_LOADS: &str = "bearing_loads";
    pub const CRITICAL_STRESS: &str = "critical_stress";
    pub const WAVEFORM: &str = "bearing_load_waveform";
    pub const RESIDUALS: &str = "residuals";
    pub const STATUS: &str = "status";
    /// Absolute.
    pub const DIAGNOSTICS: &str = "/diagnostics";
}

/// The absolute name of `topic` under `namespace` (`/` or `/plant1`); an absolute `topic`
/// stays as it is.
pub fn qualified(namespace: &str, topic: &str) -> String {
    if topic.starts_with('/') {
        topic.to_string()
    } else {
        format!("{}/{topic}", namespace.trim_end_matches('/'))
    }
}

/// What to record besides the window outputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RecordSet {
    /// The twin's status per window (it holds wall-clock step timings, so a bag with it is
    /// not byte-for-byte reproducible).
    pub status: bool,
    /// `/diagnostics`.
    pub diagnostics: bool,
}

/// A bag of the twin's topics.
pub struct TwinRecorder {
    bag: BagWriter,
    operating_point: Topic<msgs::OperatingPoint>,
    errors: Topic<msgs::ManufacturingErrors>,
    measured: Topic<msgs::BearingLoads>,
    bearing_loads: Topic<msgs::BearingLoads>,
    critical_stress: Topic<msgs::CriticalStress>,
    waveform: Topic<msgs::BearingLoadWaveform>,
    residuals: Topic<msgs::LoadResiduals>,
    status: Option<Topic<msgs::TwinStatus>>,
    diagnostics: Option<Topic<diagnostic_msgs::DiagnosticArray>>,
    /// The namespace of the topics (for those added on first use).
    namespace: String,
    joint_states: Option<Topic<msgs::sensor_msgs::JointState>>,
    load_samples: Option<Topic<msgs::MeasuredBearingLoads>>,
    estimated_errors: Option<Topic<msgs::EstimatedErrors>>,
    /// Per relative topic name.
    wrenches: Vec<(String, Topic<msgs::geometry_msgs::WrenchStamped>)>,
}

impl std::fmt::Debug for TwinRecorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TwinRecorder")
            .field("bag", &self.bag)
            .finish_non_exhaustive()
    }
}

/// The topic in `slot` (`name`, offered as the node offers it), added to `bag` on first use.
fn on_first_use<T: msgs::RosMessage>(
    bag: &mut BagWriter,
    slot: &mut Option<Topic<T>>,
    name: &str,
) -> Result<Topic<T>, BagError> {
    match slot {
        Some(t) => Ok(*t),
        None => Ok(*slot.insert(bag.add_topic(name, &QosProfile::reliable(10))?)),
    }
}

/// ns as the bag's u64 time (times before 1970 are clamped to 0).
fn log_time(ns: i64) -> u64 {
    ns.max(0) as u64
}

impl TwinRecorder {
    /// Creates bag directory `dir` with the twin's topics under `namespace`, offered with the
    /// node's QoS (reliable, keep-last 10, volatile).
    pub fn create(dir: &Path, namespace: &str, set: RecordSet) -> Result<Self, BagError> {
        Self::create_with(dir, namespace, set, BagOptions::default())
    }

    /// [`create`](Self::create) with the bag's chunk and split options.
    pub fn create_with(
        dir: &Path,
        namespace: &str,
        set: RecordSet,
        options: BagOptions,
    ) -> Result<Self, BagError> {
        let mut bag = BagWriter::create_with(dir, options)?;
        let qos = QosProfile::reliable(10);
        let name = |t| qualified(namespace, t);
        use topics::*;
        Ok(TwinRecorder {
            operating_point: bag.add_topic(&name(OPERATING_POINT), &qos)?,
            errors: bag.add_topic(&name(MANUFACTURING_ERRORS), &qos)?,
            measured: bag.add_topic(&name(MEASURED), &qos)?,
            bearing_loads: bag.add_topic(&name(BEARING_LOADS), &qos)?,
            critical_stress: bag.add_topic(&name(CRITICAL_STRESS), &qos)?,
            waveform: bag.add_topic(&name(WAVEFORM), &qos)?,
            residuals: bag.add_topic(&name(RESIDUALS), &qos)?,
            status: match set.status {
                true => Some(bag.add_topic(&name(STATUS), &qos)?),
                false => None,
            },
            diagnostics: match set.diagnostics {
                true => Some(bag.add_topic(DIAGNOSTICS, &qos)?),
                false => None,
            },
            namespace: namespace.to_string(),
            joint_states: None,
            load_samples: None,
            estimated_errors: None,
            wrenches: Vec::new(),
            bag,
        })
    }

    /// The bag directory.
    pub fn dir(&self) -> &Path {
        self.bag.dir()
    }

    /// Messages written so far.
    pub fn message_count(&self) -> u64 {
        self.bag.message_count()
    }

    /// MCAP files of the bag so far (more than one once split).
    pub fn file_count(&self) -> usize {
        self.bag.file_count()
    }

    /// An operating point received at `now` [ns].
    pub fn operating_point(&mut self, now: i64, m: &msgs::OperatingPoint) -> Result<(), BagError> {
        self.bag.write(&self.operating_point, log_time(now), m)
    }

    /// An error set received at `now` [ns].
    pub fn errors(&mut self, now: i64, m: &msgs::ManufacturingErrors) -> Result<(), BagError> {
        self.bag.write(&self.errors, log_time(now), m)
    }

    /// Measured bearing loads received at `now` [ns].
    pub fn measured(&mut self, now: i64, m: &msgs::BearingLoads) -> Result<(), BagError> {
        self.bag.write(&self.measured, log_time(now), m)
    }

    /// A `sensor_msgs/JointState` received at `now` [ns] (topic `joint_states`, added on first
    /// use).
    pub fn joint_state(
        &mut self,
        now: i64,
        m: &msgs::sensor_msgs::JointState,
    ) -> Result<(), BagError> {
        let name = qualified(&self.namespace, topics::JOINT_STATES);
        let topic = on_first_use(&mut self.bag, &mut self.joint_states, &name)?;
        self.bag.write(&topic, log_time(now), m)
    }

    /// A `MeasuredBearingLoads` received at `now` [ns] (topic `measured/load_samples`, added on
    /// first use).
    pub fn load_samples(
        &mut self,
        now: i64,
        m: &msgs::MeasuredBearingLoads,
    ) -> Result<(), BagError> {
        let name = qualified(&self.namespace, topics::LOAD_SAMPLES);
        let topic = on_first_use(&mut self.bag, &mut self.load_samples, &name)?;
        self.bag.write(&topic, log_time(now), m)
    }

    /// The live estimator's estimate published at `now` [ns] (topic `estimated_errors`, added
    /// on first use: only a node with `identify.enabled` has it).
    pub fn estimated_errors(
        &mut self,
        now: i64,
        m: &msgs::EstimatedErrors,
    ) -> Result<(), BagError> {
        let name = qualified(&self.namespace, topics::ESTIMATED_ERRORS);
        let topic = on_first_use(&mut self.bag, &mut self.estimated_errors, &name)?;
        self.bag.write(&topic, log_time(now), m)
    }

    /// A `geometry_msgs/WrenchStamped` received at `now` [ns] on relative topic `topic`
    /// (`measured/wrench/<bearing>`, added on first use).
    pub fn wrench(
        &mut self,
        now: i64,
        topic: &str,
        m: &msgs::geometry_msgs::WrenchStamped,
    ) -> Result<(), BagError> {
        let t = match self.wrenches.iter().find(|(n, _)| n == topic) {
            Some((_, t)) => *t,
            None => {
                let name = qualified(&self.namespace, topic);
                let t = self.bag.add_topic(&name, &QosProfile::reliable(10))?;
                self.wrenches.push((topic.to_string(), t));
                t
            }
        };
        self.bag.write(&t, log_time(now), m)
    }

    /// A residual published at `now` [ns].
    pub fn residual(&mut self, now: i64, m: &msgs::LoadResiduals) -> Result<(), BagError> {
        self.bag.write(&self.residuals, log_time(now), m)
    }

    /// `/diagnostics` published at `now` [ns] (when recorded).
    pub fn diagnostics(
        &mut self,
        now: i64,
        m: &diagnostic_msgs::DiagnosticArray,
    ) -> Result<(), BagError> {
        match &self.diagnostics {
            Some(t) => self.bag.write(t, log_time(now), m),
            None => Ok(()),
        }
    }

    /// Everything a finished window publishes, at `now` [ns].
    pub fn window(&mut self, now: i64, w: &WindowOutputs) -> Result<(), BagError> {
        let t = log_time(now);
        let m = &w.messages;
        self.bag.write(&self.bearing_loads, t, &m.bearing_loads)?;
        self.bag
            .write(&self.critical_stress, t, &m.critical_stress)?;
        self.bag.write(&self.waveform, t, &m.waveform)?;
        if let Some(s) = &self.status {
            self.bag.write(s, t, &w.status)?;
        }
        for r in &w.residuals {
            self.bag.write(&self.residuals, t, r)?;
        }
        Ok(())
    }

    /// Hands the chunk in progress to the OS (a recorder may call it on a timer).
    pub fn flush(&mut self) -> Result<(), BagError> {
        self.bag.flush()
    }

    /// Writes the summary, the index and `metadata.yaml`.
    pub fn finish(self) -> Result<(), BagError> {
        self.bag.finish().map(|_| ())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bag::BagReader;
    use crate::msgs::RosMessage;

    /// The inputs a node may take besides the three get their topics, with their types' schemas,
    /// when first recorded, under the namespace; a bag without them has no such topic.
    #[test]
    fn standard_inputs_get_their_topics_on_first_use() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bag");
        let mut r = TwinRecorder::create(
            &path,
            "/plant1",
            RecordSet {
                status: false,
                diagnostics: false,
            },
        )
        .unwrap();
        let js = msgs::sensor_msgs::JointState::sample(1);
        let w1 = msgs::geometry_msgs::WrenchStamped::sample(2);
        let w2 = msgs::geometry_msgs::WrenchStamped::sample(3);
        let ls = msgs::MeasuredBearingLoads::sample(4);
        r.joint_state(10, &js).unwrap();
        r.joint_state(11, &js).unwrap();
        r.wrench(12, "measured/wrench/sun", &w1).unwrap();
        r.wrench(13, "measured/wrench/planet_2", &w2).unwrap();
        r.wrench(14, "measured/wrench/sun", &w2).unwrap();
        r.load_samples(15, &ls).unwrap();
        r.finish().unwrap();
        let bag = BagReader::open(&path).unwrap();
        let mut names: Vec<(String, String)> = bag
            .topics()
            .iter()
            .map(|t| (t.info.name.clone(), t.info.type_name.clone()))
            .collect();
        names.sort();
        for (name, ty) in [
            (
                "/plant1/joint_states",
                msgs::sensor_msgs::JointState::INFO.ros_name,
            ),
            (
                "/plant1/measured/load_samples",
                msgs::MeasuredBearingLoads::INFO.ros_name,
            ),
            (
                "/plant1/measured/wrench/planet_2",
                msgs::geometry_msgs::WrenchStamped::INFO.ros_name,
            ),
            (
                "/plant1/measured/wrench/sun",
                msgs::geometry_msgs::WrenchStamped::INFO.ros_name,
            ),
        ] {
            assert!(
                names.contains(&(name.to_string(), ty.to_string())),
                "{name}: {names:?}"
            );
        }
        let got = bag
            .decode_topic::<msgs::sensor_msgs::JointState>("/plant1/joint_states")
            .unwrap();
        assert_eq!(got, vec![(10, js.clone()), (11, js)]);
        let got = bag
            .decode_topic::<msgs::geometry_msgs::WrenchStamped>("/plant1/measured/wrench/sun")
            .unwrap();
        assert_eq!(got, vec![(12, w1), (14, w2)]);
        let got = bag
            .decode_topic::<msgs::MeasuredBearingLoads>("/plant1/measured/load_samples")
            .unwrap();
        assert_eq!(got, vec![(15, ls)]);
    }
}
