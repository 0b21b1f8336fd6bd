//! The operating-point track: the accepted operating points the model may still need, held
//! or interpolated between their stamps ([`InputMode`]).

/// One accepted operating point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OperatingSample {
    /// When it was measured: the header stamp, or the receipt time when the stamp is zero
    /// [ns of ROS time].
    pub stamp: i64,
    /// When the twin received it, on its pacing clock [ns].
    pub received: i64,
    /// Sun speed [rad/s].
    pub speed: f64,
    /// Sun torque [N·m].
    pub torque: f64,
}

/// How the operating point in force at a step is found from the messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputMode {
    /// Each message holds from its stamp until the next message's stamp.
    Hold,
    /// Linear in the message stamps between the two messages around the step's time; the
    /// latest one holds after it.
    Interpolate,
}

/// The accepted operating points, newest last: every sample the model may still need (those
/// whose successor is not yet behind model time, [`OperatingTrack::prune_before`]), at most
/// [`MAX_TRACK_LEN`].
#[derive(Debug, Clone)]
pub struct OperatingTrack {
    samples: std::collections::VecDeque<OperatingSample>,
}

/// How many accepted samples the track keeps at most: 16 s of a 1 kHz input (the stamp lead,
/// 2 s, plus the largest `max_lag`, 10 s, is all a model behind its clock can still need), in
/// 512 kB. Kept by model time, not by count, so that a model that lags behind its clock takes
/// the same samples as a replay that does not (it once kept 64, 0.32 s of the demo's 200 Hz,
/// and a node lagging more than that held the oldest kept one instead: a loaded machine made
/// a live run differ from its replay).
pub const MAX_TRACK_LEN: usize = 16_384;

impl Default for OperatingTrack {
    fn default() -> Self {
        OperatingTrack {
            samples: std::collections::VecDeque::with_capacity(256),
        }
    }
}

impl OperatingTrack {
    /// Adds an accepted sample. A sample stamped before the newest one replaces the history
    /// (a publisher restarted or its clock jumped back), so that stamps stay ascending.
    pub fn push(&mut self, sample: OperatingSample) {
        if self.samples.back().is_some_and(|b| sample.stamp < b.stamp) {
            self.samples.clear();
        }
        if self.samples.len() == MAX_TRACK_LEN {
            self.samples.pop_front();
        }
        self.samples.push_back(sample);
    }

    /// Drops the samples that no time at or after `t` [ns] needs: those followed by a sample
    /// stamped at or before `t` (hold and interpolation at any t' ≥ t use the last sample
    /// stamped at or before t' and the next one).
    pub fn prune_before(&mut self, t: i64) {
        while self.samples.len() >= 2 && self.samples[1].stamp <= t {
            self.samples.pop_front();
        }
    }

    /// How many samples are kept.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// Whether no sample is kept.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// The oldest sample kept.
    pub fn first(&self) -> Option<&OperatingSample> {
        self.samples.front()
    }

    /// The newest accepted sample.
    pub fn latest(&self) -> Option<&OperatingSample> {
        self.samples.back()
    }

    /// Speed and torque in force at time `t` [ns], from the samples' stamps (never from
    /// when they arrived, so a sample received ahead of its stamp waits for it): held from the
    /// last sample stamped at or before `t`, or linear between it and the next; before the
    /// first sample the first holds, after the last the last. `None` without samples.
    pub fn at(&self, t: i64, mode: InputMode) -> Option<(f64, f64)> {
        let first = self.samples.front()?;
        // Samples stamped at or before t.
        let k = self.samples.partition_point(|s| s.stamp <= t);
        if k == 0 {
            return Some((first.speed, first.torque));
        }
        let a = &self.samples[k - 1];
        let Some(b) = self
            .samples
            .get(k)
            .filter(|_| mode == InputMode::Interpolate)
        else {
            return Some((a.speed, a.torque));
        };
        let f = (t - a.stamp) as f64 / (b.stamp - a.stamp).max(1) as f64;
        Some((
            a.speed + f * (b.speed - a.speed),
            a.torque + f * (b.torque - a.torque),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(stamp: i64, speed: f64) -> OperatingSample {
        OperatingSample {
            stamp,
            received: stamp,
            speed,
            torque: 2.0 * speed,
        }
    }

    #[test]
    fn track_holds_or_interpolates_between_stamps() {
        let mut t = OperatingTrack::default();
        assert_eq!(t.at(0, InputMode::Hold), None);
        t.push(sample(1_000, 10.0));
        t.push(sample(2_000, 20.0));
        // Zero-order hold on the stamps: the 1000 ns sample until 2000 ns.
        assert_eq!(t.at(1_500, InputMode::Hold), Some((10.0, 20.0)));
        assert_eq!(t.at(2_000, InputMode::Hold), Some((20.0, 40.0)));
        assert_eq!(t.at(500, InputMode::Hold), Some((10.0, 20.0)));
        assert_eq!(t.at(1_500, InputMode::Interpolate), Some((15.0, 30.0)));
        assert_eq!(t.at(1_250, InputMode::Interpolate), Some((12.5, 25.0)));
        assert_eq!(t.at(500, InputMode::Interpolate), Some((10.0, 20.0)));
        assert_eq!(t.at(9_000, InputMode::Interpolate), Some((20.0, 40.0)));
        // A stamp that goes back restarts the history.
        t.push(sample(100, 5.0));
        assert_eq!(t.at(1_500, InputMode::Interpolate), Some((5.0, 10.0)));
    }

    #[test]
    fn the_track_keeps_what_a_lagging_model_still_needs_and_drops_the_rest() {
        let mut t = OperatingTrack::default();
        // 1000 samples 1 ms apart (more than the 64 the track once kept by count).
        for k in 0..1000 {
            t.push(sample(k * 1_000_000, k as f64));
        }
        assert_eq!(t.len(), 1000);
        // A model still at 0.1 s finds the sample of 0.1 s, not the oldest kept one.
        assert_eq!(t.at(100_000_000, InputMode::Hold), Some((100.0, 200.0)));
        t.prune_before(100_500_000);
        assert_eq!(t.len(), 900);
        assert_eq!(t.first().map(|s| s.stamp), Some(100_000_000));
        assert_eq!(t.at(100_500_000, InputMode::Hold), Some((100.0, 200.0)));
        assert_eq!(
            t.at(100_500_000, InputMode::Interpolate),
            Some((100.5, 201.0))
        );
        // The newest is always kept.
        t.prune_before(i64::MAX);
        assert_eq!((t.len(), t.latest().map(|s| s.speed)), (1, Some(999.0)));
        // Memory stays bounded whatever the rate.
        for k in 0..(MAX_TRACK_LEN as i64 + 10) {
            t.push(sample(2_000_000_000 + k, 1.0));
        }
        assert_eq!(t.len(), MAX_TRACK_LEN);
    }
}
