//! `run --record DIR`: the node's bag. A write that fails (disk full, directory removed) must
//! not stop the twin or lose what is already on disk: the bag is finished at once (summary and
//! index of everything written so far), recording stops, and the failure is on /diagnostics
//! and rosout from then on.

use crate::bag::BagError;
use crate::msgs::diagnostic_msgs::{self, DiagnosticStatus as D, KeyValue};
use crate::record::recorder::TwinRecorder;
use std::time::{Duration, Instant};

/// How often the open chunk is handed to the OS, so that a SIGKILL loses at most this much.
const FLUSH_PERIOD: Duration = Duration::from_millis(500);

/// The node's recording state.
pub struct Recording {
    recorder: Option<TwinRecorder>,
    dir: String,
    written: u64,
    files: usize,
    failure: Option<String>,
    last_flush: Instant,
}

impl Recording {
    /// Not recording.
    pub fn off() -> Self {
        Recording {
            recorder: None,
            dir: String::new(),
            written: 0,
            files: 0,
            failure: None,
            last_flush: Instant::now(),
        }
    }

    /// Recording into `recorder`'s bag.
    pub fn on(recorder: TwinRecorder) -> Self {
        Recording {
            dir: recorder.dir().display().to_string(),
            recorder: Some(recorder),
            ..Self::off()
        }
    }

    /// True while a bag is open.
    pub fn is_on(&self) -> bool {
        self.recorder.is_some()
    }

    /// Runs `write` on the open bag; on failure finishes the bag, stops recording and returns
    /// the message to log (once).
    pub fn write(
        &mut self,
        write: impl FnOnce(&mut TwinRecorder) -> Result<(), BagError>,
    ) -> Option<String> {
        let r = self.recorder.as_mut()?;
        let mut result = write(r);
        if result.is_ok() && self.last_flush.elapsed() >= FLUSH_PERIOD {
            self.last_flush = Instant::now();
            result = r.flush();
        }
        match result {
            Ok(()) => {
                self.written = r.message_count();
                self.files = r.file_count();
                None
            }
            Err(e) => {
                let mut text = format!("recording to {} stopped: {e}", self.dir);
                if let Some(r) = self.recorder.take()
                    && let Err(f) = r.finish()
                {
                    text.push_str(&format!("; finishing the bag failed too: {f}"));
                }
                self.failure = Some(text.clone());
                Some(text)
            }
        }
    }

    /// Finishes the bag (on shutdown).
    pub fn finish(&mut self) -> Result<(), BagError> {
        match self.recorder.take() {
            Some(r) => r.finish(),
            None => Ok(()),
        }
    }

    /// The `<name>: recording` diagnostic status (`name`: the node's fully qualified name),
    /// when recording was asked for.
    pub fn status(
        &self,
        name: &str,
        hardware_id: &str,
    ) -> Option<diagnostic_msgs::DiagnosticStatus> {
        if self.dir.is_empty() {
            return None;
        }
        let kv = |key: &str, value: String| KeyValue {
            key: key.into(),
            value,
        };
        let (level, message) = match &self.failure {
            Some(f) => (D::ERROR, f.clone()),
            None => (D::OK, format!("recording to {}", self.dir)),
        };
        Some(D {
            level,
            name: format!("{name}: recording"),
            message,
            hardware_id: hardware_id.into(),
            values: vec![
                kv("bag", self.dir.clone()),
                kv("messages_written", self.written.to_string()),
                kv("files", self.files.to_string()),
                kv("recording", self.is_on().to_string()),
            ],
        })
    }
}
