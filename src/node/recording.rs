//! `run --record DIR`: the node's bag, written on its own thread (`recorder`).
//!
//! The twin thread never writes to the disk: it hands each message, owned and stamped, to the
//! recorder thread through a bounded queue ([`QUEUE_MESSAGES`] messages, [`QUEUE_BYTES`]
//! bytes) and never waits for it (`try_send`). A write that waits on a busy disk (the soak saw
//! the block layer's writeback throttling hold a write 0.13 s, docs/reliability.md) then holds
//! up the recorder thread only; when the queue is full the message is dropped and counted
//! (`recording_dropped` on `<node>: recording`, WARN).
//!
//! A write that fails (disk full, directory removed) must not stop the twin or lose what is
//! already on disk: the recorder thread finishes the bag at once (summary and index of
//! everything written so far) and stops, and passes the failure back through a channel that
//! the twin thread polls without waiting; the failure is then logged once and on
//! /diagnostics from then on. The recorder thread hands the open chunk to the OS every
//! [`FLUSH_PERIOD`]; on shutdown ([`Recording::finish`]) it writes everything still queued,
//! finishes the bag and syncs it before the node exits.

use crate::bag::BagError;
use crate::msgs;
use crate::msgs::diagnostic_msgs::{self, DiagnosticStatus as D, KeyValue};
use crate::record::recorder::TwinRecorder;
use crate::twin::WindowOutputs;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, SyncSender, TryRecvError, TrySendError};
use std::time::{Duration, Instant};

/// How often the open chunk is handed to the OS, so that a SIGKILL loses at most this much
/// (plus what is still queued: normally nothing, the recorder keeps up).
pub const FLUSH_PERIOD: Duration = Duration::from_millis(500);

/// Messages the queue holds: a few seconds of the node's message rate. The soak's inputs
/// (operating points at 1 kHz, measured loads at 100 Hz) and outputs (a window, its residual
/// and /diagnostics at 100 + 100 + ~1 Hz) are about 1.3 k messages a second, so 4096 is about
/// 3 s: more than twenty times the longest write stall seen (0.13 s of writeback throttling),
/// so that a stalled disk costs no message unless it stalls for seconds.
pub const QUEUE_MESSAGES: usize = 4096;

/// Bytes the queue holds (estimated, [`Record::approx_bytes`]), besides its count: a window's
/// waveform grows with the window (every internal step: 104 bytes per step with 4 planets,
/// 1.04 MB per second of model time at the default 1e-4 s), so 4096 windows at a low publish
/// rate would be gigabytes. 32 MiB is about 30 s of the default waveform, so at the default
/// rates the count binds first (4096 messages hold about 3 MB). A message larger than this is
/// still taken into an empty queue.
pub const QUEUE_BYTES: usize = 32 << 20;

/// One recorded message, owned and stamped (`now`, the node's clock [ns], the bag's log time).
#[derive(Debug, Clone)]
pub enum Record {
    OperatingPoint(i64, msgs::OperatingPoint),
    Errors(i64, Box<msgs::ManufacturingErrors>),
    Measured(i64, Box<msgs::BearingLoads>),
    Residual(i64, Box<msgs::LoadResiduals>),
    Diagnostics(i64, diagnostic_msgs::DiagnosticArray),
    JointState(i64, Box<msgs::sensor_msgs::JointState>),
    LoadSamples(i64, Box<msgs::MeasuredBearingLoads>),
    EstimatedErrors(i64, Box<msgs::EstimatedErrors>),
    /// A wrench on its topic relative to the namespace (`measured/wrench/<bearing>`).
    Wrench(i64, String, Box<msgs::geometry_msgs::WrenchStamped>),
    /// Everything a finished window publishes.
    Window(i64, Box<WindowOutputs>),
}

impl Record {
    /// The memory the message holds, roughly: the waveform's series of a window counted
    /// exactly, the strings of /diagnostics, 1 kB for anything else (an input or residual:
    /// fixed fields and one entry per planet or tooth).
    pub fn approx_bytes(&self) -> usize {
        const OTHER: usize = 1024;
        match self {
            Record::Window(_, w) => {
                let wf = &w.messages.waveform;
                let series = |s: &msgs::BearingForceSeries| s.x.len() + s.y.len();
                let values = wf.time_offset.len()
                    + series(&wf.sun)
                    + series(&wf.carrier)
                    + wf.planets
                        .iter()
                        .map(|p| p.radial.len() + p.tangential.len())
                        .sum::<usize>();
                4 * OTHER + 8 * values
            }
            Record::Diagnostics(_, d) => {
                OTHER
                    + d.status
                        .iter()
                        .map(|s| {
                            128 + s.name.len()
                                + s.message.len()
                                + s.hardware_id.len()
                                + s.values
                                    .iter()
                                    .map(|kv| 48 + kv.key.len() + kv.value.len())
                                    .sum::<usize>()
                        })
                        .sum::<usize>()
            }
            _ => OTHER,
        }
    }
}

/// Where the recorder thread writes: the bag ([`TwinRecorder`]), or a stand-in in tests.
pub trait Sink: Send + 'static {
    /// Writes one message.
    fn write(&mut self, r: &Record) -> Result<(), BagError>;
    /// Hands what was written to the OS (called every [`FLUSH_PERIOD`]).
    fn flush(&mut self) -> Result<(), BagError>;
    /// Finishes the bag (summary, index, metadata, synced).
    fn finish(self: Box<Self>) -> Result<(), BagError>;
    /// Messages written so far.
    fn message_count(&self) -> u64;
    /// Files written so far.
    fn file_count(&self) -> usize;
}

impl Sink for TwinRecorder {
    fn write(&mut self, r: &Record) -> Result<(), BagError> {
        match r {
            Record::OperatingPoint(t, m) => self.operating_point(*t, m),
            Record::Errors(t, m) => self.errors(*t, m),
            Record::Measured(t, m) => self.measured(*t, m),
            Record::Residual(t, m) => self.residual(*t, m),
            Record::Diagnostics(t, m) => self.diagnostics(*t, m),
            Record::Window(t, w) => self.window(*t, w),
            Record::JointState(t, m) => self.joint_state(*t, m),
            Record::LoadSamples(t, m) => self.load_samples(*t, m),
            Record::EstimatedErrors(t, m) => self.estimated_errors(*t, m),
            Record::Wrench(t, topic, m) => self.wrench(*t, topic, m),
        }
    }
    fn flush(&mut self) -> Result<(), BagError> {
        TwinRecorder::flush(self)
    }
    fn finish(self: Box<Self>) -> Result<(), BagError> {
        TwinRecorder::finish(*self)
    }
    fn message_count(&self) -> u64 {
        TwinRecorder::message_count(self)
    }
    fn file_count(&self) -> usize {
        TwinRecorder::file_count(self)
    }
}

/// What the twin thread and the recorder thread share (atomics: neither waits for the other).
#[derive(Default)]
struct Shared {
    written: AtomicU64,
    files: AtomicUsize,
    /// Messages and estimated bytes in the queue or being written.
    queued: AtomicUsize,
    queued_bytes: AtomicUsize,
}

/// Something the twin thread should log (once).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Notice {
    /// Recording stopped (a write failed; the bag is finished with what was written).
    Failed(String),
    /// The queue was full for the first time: messages are being dropped (and counted).
    Dropping(String),
}

/// The node's recording state, on the twin thread.
pub struct Recording {
    dir: String,
    queue: Option<SyncSender<Record>>,
    failures: Option<Receiver<String>>,
    writer: Option<std::thread::JoinHandle<Result<(), BagError>>>,
    shared: Arc<Shared>,
    max_messages: usize,
    max_bytes: usize,
    dropped: u64,
    queue_peak: usize,
    failure: Option<String>,
}

impl Recording {
    /// Not recording.
    pub fn off() -> Self {
        Recording {
            dir: String::new(),
            queue: None,
            failures: None,
            writer: None,
            shared: Arc::default(),
            max_messages: 0,
            max_bytes: 0,
            dropped: 0,
            queue_peak: 0,
            failure: None,
        }
    }

    /// Recording into `recorder`'s bag, on a thread of its own.
    pub fn on(recorder: TwinRecorder) -> std::io::Result<Self> {
        let dir = recorder.dir().display().to_string();
        Self::with_sink(Box::new(recorder), dir, QUEUE_MESSAGES, QUEUE_BYTES)
    }

    /// Recording into `sink` (named `dir` in messages) behind a queue of `max_messages`
    /// messages and `max_bytes` estimated bytes.
    pub fn with_sink(
        sink: Box<dyn Sink>,
        dir: String,
        max_messages: usize,
        max_bytes: usize,
    ) -> std::io::Result<Self> {
        let (queue, rx) = mpsc::sync_channel(max_messages);
        let (failure_tx, failures) = mpsc::channel();
        let shared = Arc::new(Shared::default());
        let writer = {
            let shared = Arc::clone(&shared);
            let dir = dir.clone();
            std::thread::Builder::new()
                .name("recorder".into())
                .spawn(move || write_loop(sink, rx, &shared, &failure_tx, &dir))?
        };
        Ok(Recording {
            dir,
            queue: Some(queue),
            failures: Some(failures),
            writer: Some(writer),
            shared,
            max_messages,
            max_bytes,
            dropped: 0,
            queue_peak: 0,
            failure: None,
        })
    }

    /// True while the bag is open (recording was asked for and has not stopped).
    pub fn is_on(&self) -> bool {
        self.queue.is_some()
    }

    /// The bag directory (empty when not recording).
    pub fn dir(&self) -> &str {
        &self.dir
    }

    /// Messages dropped because the queue was full.
    pub fn dropped(&self) -> u64 {
        self.dropped
    }

    /// Hands `r` to the recorder thread without waiting. A full queue drops it and counts it:
    /// waiting would stop the model (and its publications) for as long as the disk stalls,
    /// and the model would then skip ahead, losing steps of the twin itself; a dropped
    /// message loses one message of the bag, counted on /diagnostics. Returns what to log, once:
    /// that recording stopped, or that the queue was full for the first time.
    pub fn send(&mut self, r: Record) -> Option<Notice> {
        if let Some(failed) = self.poll() {
            return Some(failed);
        }
        let queue = self.queue.as_ref()?;
        let bytes = r.approx_bytes();
        let queued_bytes = self.shared.queued_bytes.load(Ordering::Acquire);
        if queued_bytes > 0 && queued_bytes + bytes > self.max_bytes {
            return self.drop_one();
        }
        self.shared.queued_bytes.fetch_add(bytes, Ordering::AcqRel);
        let queued = self.shared.queued.fetch_add(1, Ordering::AcqRel) + 1;
        match queue.try_send(r) {
            Ok(()) => {
                self.queue_peak = self.queue_peak.max(queued);
                None
            }
            Err(e) => {
                self.shared.queued_bytes.fetch_sub(bytes, Ordering::AcqRel);
                self.shared.queued.fetch_sub(1, Ordering::AcqRel);
                match e {
                    TrySendError::Full(_) => self.drop_one(),
                    // The recorder thread has stopped: its failure is (or will be) in the
                    // channel.
                    TrySendError::Disconnected(_) => self.stopped(),
                }
            }
        }
    }

    fn drop_one(&mut self) -> Option<Notice> {
        self.dropped += 1;
        (self.dropped == 1).then(|| {
            Notice::Dropping(format!(
                "recording to {}: the recorder's queue is full ({} messages or {} MiB): \
                 messages are dropped and counted (recording_dropped on /diagnostics)",
                self.dir,
                self.max_messages,
                self.max_bytes >> 20
            ))
        })
    }

    /// The recorder thread has gone: recording stops; its failure, if it sent one.
    fn stopped(&mut self) -> Option<Notice> {
        if let Some(f) = self.poll() {
            return Some(f);
        }
        self.queue = None;
        self.failures = None;
        let text = format!(
            "recording to {} stopped: the recorder thread ended",
            self.dir
        );
        self.failure = Some(text.clone());
        Some(Notice::Failed(text))
    }

    /// Takes the recorder thread's failure, if it has sent one (never waits): recording
    /// stops, and the failure is returned once.
    pub fn poll(&mut self) -> Option<Notice> {
        let text = match self.failures.as_ref()?.try_recv() {
            Ok(text) => text,
            Err(TryRecvError::Empty) => return None,
            Err(TryRecvError::Disconnected) => return None,
        };
        self.queue = None;
        self.failures = None;
        self.failure = Some(text.clone());
        Some(Notice::Failed(text))
    }

    /// Finishes the bag (on shutdown): the recorder thread writes what is still queued, then
    /// finishes and syncs the bag; this waits for it. `Ok(Some(text))` when recording stopped
    /// on a failure not yet returned by [`send`](Self::send) (the bag is finished with what
    /// was written); `Err` when finishing the bag failed.
    pub fn finish(&mut self) -> Result<Option<String>, String> {
        self.queue = None; // The recorder thread sees the queue closed once it is empty.
        let Some(writer) = self.writer.take() else {
            return Ok(None);
        };
        let finished = writer
            .join()
            .map_err(|_| format!("{}: the recorder thread panicked", self.dir))?;
        let failed = match self.poll() {
            Some(Notice::Failed(text)) => Some(text),
            _ => None,
        };
        finished.map_err(|e| e.to_string())?;
        Ok(failed)
    }

    /// The `<name>: recording` diagnostic status (`name`: the node's fully qualified name),
    /// when recording was asked for: ERROR once recording stopped on a failure, WARN while
    /// messages have been dropped, else OK.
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
            None if self.dropped > 0 => (
                D::WARN,
                format!(
                    "recording to {}: {} messages dropped (the recorder's queue was full)",
                    self.dir, self.dropped
                ),
            ),
            None => (D::OK, format!("recording to {}", self.dir)),
        };
        Some(D {
            level,
            name: format!("{name}: recording"),
            message,
            hardware_id: hardware_id.into(),
            values: vec![
                kv("bag", self.dir.clone()),
                kv(
                    "messages_written",
                    self.shared.written.load(Ordering::Acquire).to_string(),
                ),
                kv(
                    "files",
                    self.shared.files.load(Ordering::Acquire).to_string(),
                ),
                kv("recording", self.is_on().to_string()),
                kv("recording_dropped", self.dropped.to_string()),
                kv("recording_queue_peak", self.queue_peak.to_string()),
            ],
        })
    }
}

impl Drop for Recording {
    /// A node that returns early (an error in its loop) still finishes its bag.
    fn drop(&mut self) {
        let _ = self.finish();
    }
}

/// The recorder thread: writes what arrives, flushes every [`FLUSH_PERIOD`]; on a failure
/// finishes the bag with what was written, sends the failure and stops; once the twin side
/// closes the queue and it is empty, finishes the bag.
fn write_loop(
    mut sink: Box<dyn Sink>,
    queue: Receiver<Record>,
    shared: &Shared,
    failures: &mpsc::Sender<String>,
    dir: &str,
) -> Result<(), BagError> {
    let mut last_flush = Instant::now();
    loop {
        let wait = FLUSH_PERIOD.saturating_sub(last_flush.elapsed());
        let mut result = match queue.recv_timeout(wait) {
            Ok(r) => {
                let result = sink.write(&r);
                shared
                    .queued_bytes
                    .fetch_sub(r.approx_bytes(), Ordering::AcqRel);
                shared.queued.fetch_sub(1, Ordering::AcqRel);
                result
            }
            Err(RecvTimeoutError::Timeout) => Ok(()),
            Err(RecvTimeoutError::Disconnected) => break,
        };
        if result.is_ok() && last_flush.elapsed() >= FLUSH_PERIOD {
            last_flush = Instant::now();
            result = sink.flush();
        }
        shared
            .written
            .store(sink.message_count(), Ordering::Release);
        shared.files.store(sink.file_count(), Ordering::Release);
        if let Err(e) = result {
            let mut text = format!("recording to {dir} stopped: {e}");
            if let Err(f) = sink.finish() {
                text.push_str(&format!("; finishing the bag failed too: {f}"));
            }
            // Sent before the queue's receiver is dropped (on return), so that the twin side
            // finds it once its sends fail.
            let _ = failures.send(text);
            return Ok(());
        }
    }
    sink.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    /// A sink that counts what it writes, blocks inside `write` while `gate` is closed
    /// (telling `entered` each time it enters), and fails the write numbered `fail_at`.
    struct Gated {
        written: Arc<Mutex<Vec<i64>>>,
        entered: mpsc::Sender<()>,
        gate: Arc<(Mutex<bool>, std::sync::Condvar)>,
        fail_at: Option<usize>,
        finished: Arc<Mutex<bool>>,
    }

    impl Sink for Gated {
        fn write(&mut self, r: &Record) -> Result<(), BagError> {
            let _ = self.entered.send(());
            let (open, cv) = &*self.gate;
            let mut g = open.lock().unwrap();
            while !*g {
                // Bounded, so that a failing test (which never opens the gate) ends.
                let (next, waited) = cv.wait_timeout(g, DEADLINE).unwrap();
                g = next;
                if waited.timed_out() {
                    return Err(BagError::Finished {
                        path: "gate never opened".into(),
                    });
                }
            }
            let mut w = self.written.lock().unwrap();
            if Some(w.len()) == self.fail_at {
                return Err(BagError::Finished {
                    path: "gated.mcap".into(),
                });
            }
            let Record::OperatingPoint(t, _) = r else {
                panic!("the test sends operating points")
            };
            w.push(*t);
            Ok(())
        }
        fn flush(&mut self) -> Result<(), BagError> {
            Ok(())
        }
        fn finish(self: Box<Self>) -> Result<(), BagError> {
            *self.finished.lock().unwrap() = true;
            Ok(())
        }
        fn message_count(&self) -> u64 {
            self.written.lock().unwrap().len() as u64
        }
        fn file_count(&self) -> usize {
            1
        }
    }

    struct Harness {
        recording: Recording,
        written: Arc<Mutex<Vec<i64>>>,
        entered: Receiver<()>,
        gate: Arc<(Mutex<bool>, std::sync::Condvar)>,
        finished: Arc<Mutex<bool>>,
    }

    fn harness(capacity: usize, max_bytes: usize, fail_at: Option<usize>) -> Harness {
        let written = Arc::new(Mutex::new(Vec::new()));
        let (entered_tx, entered) = mpsc::channel();
        let gate = Arc::new((Mutex::new(false), std::sync::Condvar::new()));
        let finished = Arc::new(Mutex::new(false));
        let sink = Gated {
            written: Arc::clone(&written),
            entered: entered_tx,
            gate: Arc::clone(&gate),
            fail_at,
            finished: Arc::clone(&finished),
        };
        let recording =
            Recording::with_sink(Box::new(sink), "gated".into(), capacity, max_bytes).unwrap();
        Harness {
            recording,
            written,
            entered,
            gate,
            finished,
        }
    }

    fn op(t: i64) -> Record {
        Record::OperatingPoint(t, msgs::OperatingPoint::default())
    }

    fn open(gate: &(Mutex<bool>, std::sync::Condvar)) {
        *gate.0.lock().unwrap() = true;
        gate.1.notify_all();
    }

    /// Only bounds a hang (a twin-side call that waited for the blocked writer).
    const DEADLINE: Duration = Duration::from_secs(60);

    fn value(s: &diagnostic_msgs::DiagnosticStatus, key: &str) -> String {
        s.values
            .iter()
            .find(|kv| kv.key == key)
            .map(|kv| kv.value.clone())
            .unwrap_or_else(|| panic!("no {key}"))
    }

    /// TEST GOAL: while the writer is blocked inside a write (a stalled disk), the twin-side
    /// `send` never waits: the queue's `capacity` messages are taken, every further one is
    /// dropped and counted exactly (one `Dropping` notice, the first time), /diagnostics says
    /// WARN with `recording_dropped`; once the writer is free, finishing writes everything
    /// queued, in order, and finishes the bag. A `send` that waited would never return while
    /// the gate is closed: the sends run on another thread and the deadline fails the test.
    #[test]
    fn a_full_queue_drops_and_counts_without_waiting_and_finish_drains_it() {
        let capacity = 8;
        let mut h = harness(capacity, QUEUE_BYTES, None);
        // The first message is taken by the writer, which then blocks inside `write`.
        assert_eq!(h.recording.send(op(0)), None);
        h.entered
            .recv_timeout(DEADLINE)
            .expect("the writer took it");
        let extra = 5;
        let (done_tx, done) = mpsc::channel();
        let mut recording = std::mem::replace(&mut h.recording, Recording::off());
        std::thread::spawn(move || {
            let notices: Vec<Option<Notice>> = (1..=(capacity + extra) as i64)
                .map(|t| recording.send(op(t)))
                .collect();
            done_tx.send((recording, notices)).unwrap();
        });
        let (mut recording, notices) = done
            .recv_timeout(DEADLINE)
            .expect("send waited for the blocked writer");
        // The queue took `capacity`, the rest were dropped; the first drop was noticed once.
        assert!(
            notices[..capacity].iter().all(Option::is_none),
            "{notices:?}"
        );
        assert!(matches!(notices[capacity], Some(Notice::Dropping(_))));
        assert!(notices[capacity + 1..].iter().all(Option::is_none));
        assert_eq!(recording.dropped(), extra as u64);
        let s = recording.status("/twin", "hw").unwrap();
        assert_eq!(s.level, D::WARN);
        assert_eq!(value(&s, "recording_dropped"), extra.to_string());
        // The queue's `capacity` and the one being written.
        assert_eq!(
            value(&s, "recording_queue_peak"),
            (capacity + 1).to_string()
        );
        assert!(recording.is_on());
        // Shutdown: the writer is freed; finish drains the queue and finishes the bag.
        open(&h.gate);
        assert_eq!(recording.finish(), Ok(None));
        let expected: Vec<i64> = (0..=capacity as i64).collect();
        assert_eq!(*h.written.lock().unwrap(), expected);
        assert!(*h.finished.lock().unwrap());
        let s = recording.status("/twin", "hw").unwrap();
        assert_eq!(value(&s, "messages_written"), (capacity + 1).to_string());
    }

    /// TEST GOAL: a failing write stops recording: the writer finishes the bag with what was
    /// written, the twin side gets the failure once (`Failed`, naming the bag and the error),
    /// later sends are neither queued nor counted as dropped, /diagnostics says ERROR from
    /// then on, and shutdown reports nothing more.
    #[test]
    fn a_failing_write_finishes_the_bag_and_is_reported_once() {
        let mut h = harness(8, QUEUE_BYTES, Some(2));
        open(&h.gate);
        for t in 0..3 {
            assert_eq!(h.recording.send(op(t)), None);
        }
        // The third write fails; the twin side learns it at a later send (polled, no wait).
        let mut failed = None;
        let t0 = Instant::now();
        while failed.is_none() {
            assert!(t0.elapsed() < DEADLINE, "the failure never came back");
            match h.recording.send(op(99)) {
                Some(Notice::Failed(text)) => failed = Some(text),
                None => std::thread::sleep(Duration::from_millis(1)),
                Some(n) => panic!("{n:?}"),
            }
        }
        let text = failed.unwrap();
        assert!(text.starts_with("recording to gated stopped: "), "{text}");
        assert!(text.contains("gated.mcap"), "{text}");
        assert!(*h.finished.lock().unwrap(), "the bag is finished at once");
        assert!(!h.recording.is_on());
        assert_eq!(h.recording.send(op(100)), None);
        assert_eq!(h.recording.dropped(), 0);
        let s = h.recording.status("/twin", "hw").unwrap();
        assert_eq!(s.level, D::ERROR);
        assert_eq!(s.message, text);
        assert_eq!(value(&s, "recording"), "false");
        assert_eq!(*h.written.lock().unwrap(), vec![0, 1]);
        assert_eq!(h.recording.finish(), Ok(None));
    }

    /// TEST GOAL: the byte bound: with room for two operating points' estimated bytes
    /// ([`Record::approx_bytes`], 1 kB each), while the writer holds the first, the second
    /// is queued and the third dropped and counted, though the queue has room for 100.
    #[test]
    fn the_queue_is_bounded_in_bytes_too() {
        let one = op(0).approx_bytes();
        let mut h = harness(100, 2 * one, None);
        assert_eq!(h.recording.send(op(0)), None);
        h.entered
            .recv_timeout(DEADLINE)
            .expect("the writer took it");
        assert_eq!(h.recording.send(op(1)), None);
        assert!(matches!(h.recording.send(op(2)), Some(Notice::Dropping(_))));
        assert_eq!(h.recording.dropped(), 1);
        open(&h.gate);
        assert_eq!(h.recording.finish(), Ok(None));
        assert_eq!(*h.written.lock().unwrap(), vec![0, 1]);
    }
}
