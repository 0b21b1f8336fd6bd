//! The twin's topics in a bag: the three inputs as the twin received them and everything it
//! publishes per window. One writer for the node (`run --record`), `simulate --out` and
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
}

impl std::fmt::Debug for TwinRecorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TwinRecorder")
            .field("bag", &self.bag)
            .finish_non_exhaustive()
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
