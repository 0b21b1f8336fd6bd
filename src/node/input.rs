//! The reader of a measurement input (`operating_point`, `measured/bearing_loads`): two DDS
//! readers on one topic, so that reliable writers keep reliable delivery and best-effort
//! (sensor-data) writers match too.
//!
//! One best-effort reader alone matches both kinds of writer, but it takes a reliable writer's
//! samples best-effort: one lost on the wire (or sent in the moment between the writer's and
//! the reader's side of discovery) is gone, where a reliable reader would have it resent. That
//! lost inputs of `gearbox-twin play` and broke the bit-identical replay over DDS
//! (tests/replay_over_dds_matches_offline_replay.rs). So a reliable reader serves the reliable
//! writers (in order, nothing lost) and a best-effort reader the best-effort ones: a
//! best-effort reader also matches the reliable writers, and what it takes from them is
//! dropped here, since the reliable reader delivers the same samples. rustdds keeps one cache
//! per topic in a participant, deduplicated by writer and sequence number; its reliable reader
//! delivers the samples of the writers it has matched, reliably, its best-effort reader every
//! sample in the cache.

use ros2_client::{Context, Gid, MessageInfo, QosProfile, Subscription};
use std::collections::BTreeSet;

/// How many samples of one input topic the twin takes between two polls of its model: a
/// window's worth at a 1 kHz input takes 10, the readers' keep-last depth is 100 each; a flood
/// beyond this is left to the readers' depth (their oldest samples are dropped), never allowed
/// to hold the model back.
pub const MAX_TAKES_PER_POLL: usize = 256;

/// A measurement input's pair of readers (see the module docs).
pub struct InputReader<T> {
    reliable: Subscription<T>,
    best_effort: Subscription<T>,
    /// `rt/...` name of the topic.
    dds_name: String,
    reliable_writers: BTreeSet<Gid>,
    best_effort_writers: BTreeSet<Gid>,
}

impl<T: 'static + serde::de::DeserializeOwned> InputReader<T> {
    pub fn new(reliable: Subscription<T>, best_effort: Subscription<T>, dds_name: String) -> Self {
        InputReader {
            reliable,
            best_effort,
            dds_name,
            reliable_writers: BTreeSet::new(),
            best_effort_writers: BTreeSet::new(),
        }
    }

    /// The next sample: a reliable writer's first, then a best-effort writer's.
    pub fn take(
        &mut self,
        context: &Context,
    ) -> Result<Option<(T, MessageInfo)>, ros2_client::ReadError> {
        if let Some(x) = self.reliable.take()? {
            return Ok(Some(x));
        }
        while let Some((m, info)) = self.best_effort.take()? {
            if !self.is_reliable(info.publisher_gid(), context) {
                return Ok(Some((m, info)));
            }
        }
        Ok(None)
    }

    /// Whether `writer` offers reliable delivery (from discovery; a writer that discovery does
    /// not know yet counts as best-effort, so that its sample is not lost).
    fn is_reliable(&mut self, writer: Gid, context: &Context) -> bool {
        if self.reliable_writers.contains(&writer) {
            return true;
        }
        if self.best_effort_writers.contains(&writer) {
            return false;
        }
        for w in context.domain_participant().discovered_writers() {
            if w.publication_topic_data.topic_name != self.dds_name {
                continue;
            }
            let gid = Gid::from(w.writer_proxy.remote_writer_guid);
            let offered = QosProfile::from(&w.publication_topic_data.qos());
            if matches!(
                offered.reliability,
                ros2_client::qos::Reliability::Reliable { .. }
            ) {
                self.reliable_writers.insert(gid);
            } else {
                self.best_effort_writers.insert(gid);
            }
        }
        self.reliable_writers.contains(&writer)
    }
}
