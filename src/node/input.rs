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
use std::collections::{BTreeMap, BTreeSet};

/// How many samples of one input topic the twin takes between two polls of its model: a
/// window's worth at a 1 kHz input takes 10, the readers' keep-last depth is 100 each; a flood
/// beyond this is left to the readers' depth (their oldest samples are dropped), never allowed
/// to hold the model back.
pub const MAX_TAKES_PER_POLL: usize = 256;

/// Samples lost below the twin, from the gaps in each writer's sequence numbers (RTPS numbers
/// a writer's samples 1, 2, 3, …): lost on the wire by a best-effort writer, or dropped by a
/// reader's keep-last depth under a flood. This is DDS's SAMPLE_LOST status, which rustdds
/// does not implement. A writer's first sample seen is its baseline (a volatile reader owes
/// nothing sent before it matched); samples lost after a writer's last one taken show no gap.
#[derive(Debug, Default)]
pub struct SequenceGaps {
    last: BTreeMap<Gid, i64>,
    lost: u64,
}

/// Writers remembered per input; beyond it the table starts again (a gap across the reset is
/// not counted), so that writers coming and going never grow it.
const MAX_WRITERS: usize = 256;

impl SequenceGaps {
    /// Notes a sample taken; the samples of its writer skipped since the previous one.
    pub fn note(&mut self, info: &MessageInfo) -> u64 {
        let seq = info.sequence_number();
        if self.last.len() >= MAX_WRITERS && !self.last.contains_key(&info.publisher_gid()) {
            self.last.clear();
        }
        let skipped = match self.last.insert(info.publisher_gid(), seq) {
            Some(prev) if seq > prev => (seq - prev - 1) as u64,
            _ => 0,
        };
        self.lost += skipped;
        skipped
    }

    /// Samples lost since start.
    pub fn lost(&self) -> u64 {
        self.lost
    }
}

/// A measurement input's pair of readers (see the module docs).
pub struct InputReader<T> {
    reliable: Subscription<T>,
    best_effort: Subscription<T>,
    /// `rt/...` name of the topic.
    dds_name: String,
    reliable_writers: BTreeSet<Gid>,
    best_effort_writers: BTreeSet<Gid>,
    gaps: SequenceGaps,
}

impl<T: 'static + serde::de::DeserializeOwned> InputReader<T> {
    pub fn new(reliable: Subscription<T>, best_effort: Subscription<T>, dds_name: String) -> Self {
        InputReader {
            reliable,
            best_effort,
            dds_name,
            reliable_writers: BTreeSet::new(),
            best_effort_writers: BTreeSet::new(),
            gaps: SequenceGaps::default(),
        }
    }

    /// Samples its writers sent that never reached it (see [`SequenceGaps`]).
    pub fn lost(&self) -> u64 {
        self.gaps.lost()
    }

    /// The next sample: a reliable writer's first, then a best-effort writer's.
    pub fn take(
        &mut self,
        context: &Context,
    ) -> Result<Option<(T, MessageInfo)>, ros2_client::ReadError> {
        if let Some((m, info)) = self.reliable.take()? {
            self.gaps.note(&info);
            return Ok(Some((m, info)));
        }
        while let Some((m, info)) = self.best_effort.take()? {
            if !self.is_reliable(info.publisher_gid(), context) {
                self.gaps.note(&info);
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

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(writer: u8, seq: i64) -> MessageInfo {
        MessageInfo::new(None, None, seq, Gid::from([writer; 16]), None)
    }

    /// Reference: RTPS numbers each writer's samples 1, 2, 3, … (DDS-RTPS 2.5 §8.3.5.4), so
    /// a skipped number is a sample sent and never taken.
    #[test]
    fn gaps_count_skipped_numbers_per_writer_from_its_first_sample() {
        let mut g = SequenceGaps::default();
        // Writer 1 seen from 5 on (a volatile reader owes nothing before): no loss yet.
        assert_eq!(g.note(&sample(1, 5)), 0);
        assert_eq!(g.note(&sample(1, 6)), 0);
        assert_eq!(g.note(&sample(1, 10)), 3);
        // Another writer has its own numbering.
        assert_eq!(g.note(&sample(2, 1)), 0);
        assert_eq!(g.note(&sample(2, 3)), 1);
        // A repeat or an older sample is no loss.
        assert_eq!(g.note(&sample(1, 10)), 0);
        assert_eq!(g.note(&sample(1, 8)), 0);
        assert_eq!(g.lost(), 4);
    }

    #[test]
    fn the_writer_table_stays_bounded() {
        let mut g = SequenceGaps::default();
        for w in 0..=255u8 {
            g.note(&sample(w, 1));
        }
        g.note(&sample(7, 1));
        assert_eq!(g.last.len(), MAX_WRITERS);
        // One writer more: the table starts again.
        let newcomer: [u8; 16] = std::array::from_fn(|i| i as u8);
        g.note(&MessageInfo::new(None, None, 1, Gid::from(newcomer), None));
        assert!(g.last.len() <= MAX_WRITERS);
        assert_eq!(g.last.len(), 1);
        assert_eq!(g.lost(), 0);
    }
}
