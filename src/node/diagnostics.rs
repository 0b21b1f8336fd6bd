//! The node's own `/diagnostics` statuses (besides the engine's `<name>: engine` and
//! `<name>: inputs`, crates/engine/src/status.rs): `<name>: qos` and `<name>: residuals`. `name` is the
//! node's fully qualified name (`/plant1/twin_a`), so that the twins of many gearboxes are told
//! apart on the one `/diagnostics` topic; `hardware_id` is the `hardware_id` parameter.

use super::QosMismatch;
use crate::msgs::{self, diagnostic_msgs::DiagnosticStatus as D, diagnostic_msgs::KeyValue};

fn kv(key: impl Into<String>, value: impl std::fmt::Display) -> KeyValue {
    KeyValue {
        key: key.into(),
        value: value.to_string(),
    }
}

/// The `/diagnostics` status of the QoS check: WARN naming each incompatible writer, else OK.
pub fn qos_status(name: &str, hardware_id: &str, mismatches: &[QosMismatch]) -> D {
    let mut values = vec![kv("incompatible_writers", mismatches.len())];
    for (i, m) in mismatches.iter().enumerate() {
        values.push(kv(format!("writer[{i}].topic"), m.topic));
        values.push(kv(format!("writer[{i}].guid"), m.writer.clone()));
        values.push(kv(format!("writer[{i}].policy"), m.policy.clone()));
        values.push(kv(format!("writer[{i}].offered"), m.offered.clone()));
        values.push(kv(format!("writer[{i}].requested"), m.requested.clone()));
    }
    let message = if mismatches.is_empty() {
        "every writer on the inputs has a compatible QoS".to_string()
    } else {
        mismatches
            .iter()
            .map(|m| {
                format!(
                    "`{}`: a writer offers incompatible QoS ({}): offered {}, requested {}; \
                     its samples never arrive",
                    m.topic, m.policy, m.offered, m.requested
                )
            })
            .collect::<Vec<_>>()
            .join("; ")
    };
    D {
        level: if mismatches.is_empty() {
            D::OK
        } else {
            D::WARN
        },
        name: format!("{name}: qos"),
        message,
        hardware_id: hardware_id.into(),
        values,
    }
}

/// How far past its alarm threshold a residual must be for ERROR rather than WARN.
pub const RESIDUAL_ERROR_FACTOR: f64 = 2.0;

/// The `/diagnostics` status of the latest residual (measured − predicted, crates/engine/src/residuals.rs):
/// OK when nothing alarms (or nothing was measured yet), WARN when a bearing's normalised
/// mean-magnitude residual exceeds `threshold` or a planet's load-sharing residual exceeds
/// `load_sharing_threshold` (the residual's alarm flags), ERROR beyond
/// [`RESIDUAL_ERROR_FACTOR`] times the threshold. The message names each breach.
pub fn residual_status(name: &str, hardware_id: &str, last: Option<&msgs::LoadResiduals>) -> D {
    let Some(r) = last else {
        return D {
            level: D::OK,
            name: format!("{name}: residuals"),
            message: "no measured bearing loads yet".into(),
            hardware_id: hardware_id.into(),
            values: vec![kv("alarm", false)],
        };
    };
    let mut breaches = Vec::new();
    let mut level = D::OK;
    let mut breach = |what: String, value: f64, threshold: f64, alarm: bool| {
        if alarm {
            let error = value.abs() > RESIDUAL_ERROR_FACTOR * threshold;
            level = level.max(if error { D::ERROR } else { D::WARN });
            breaches.push(format!(
                "{what} {value:+.4} beyond ±{threshold}{}",
                if error {
                    " (ERROR: over twice the threshold)"
                } else {
                    ""
                }
            ));
        }
    };
    for (what, b) in [("sun", &r.sun), ("carrier", &r.carrier)] {
        breach(
            format!("{what} normalised residual"),
            b.normalized_mean_magnitude,
            r.threshold,
            b.alarm,
        );
    }
    for (i, b) in r.planets.iter().enumerate() {
        breach(
            format!("planet {} normalised residual", i + 1),
            b.normalized_mean_magnitude,
            r.threshold,
            b.alarm,
        );
    }
    for (i, &ls) in r.load_sharing.iter().enumerate() {
        breach(
            format!("planet {} load sharing residual", i + 1),
            ls,
            r.load_sharing_threshold,
            ls.abs() > r.load_sharing_threshold,
        );
    }
    let stamp = format!(
        "{:.6}",
        r.measured_stamp.sec as f64 + r.measured_stamp.nanosec as f64 * 1e-9
    );
    let mut values = vec![
        kv("alarm", r.alarm),
        kv("measured_stamp [s]", &stamp),
        kv("threshold", r.threshold),
        kv("load_sharing_threshold", r.load_sharing_threshold),
        kv("reference_load [N]", r.reference_load),
        kv(
            "sun.normalized_mean_magnitude",
            r.sun.normalized_mean_magnitude,
        ),
        kv(
            "carrier.normalized_mean_magnitude",
            r.carrier.normalized_mean_magnitude,
        ),
    ];
    for (i, p) in r.planets.iter().enumerate() {
        values.push(kv(
            format!("planet[{i}].normalized_mean_magnitude"),
            p.normalized_mean_magnitude,
        ));
    }
    for (i, ls) in r.load_sharing.iter().enumerate() {
        values.push(kv(format!("load_sharing[{i}]"), ls));
    }
    D {
        level,
        name: format!("{name}: residuals"),
        message: if breaches.is_empty() {
            format!("measured loads within the alarm thresholds (measured at {stamp} s)")
        } else {
            format!(
                "residual alarm (measured at {stamp} s): {}",
                breaches.join("; ")
            )
        },
        hardware_id: hardware_id.into(),
        values,
    }
}

/// How often, at most, rejected inputs are reported on `/diagnostics` and `/rosout` beyond the
/// regular 1 Hz publication: the first rejection after a quiet interval is reported at once,
/// those that follow it within the interval are counted and reported together when it ends
/// (as diagnostic_updater aggregates a status over its period).
pub const REJECTION_REPORT_INTERVAL: std::time::Duration = std::time::Duration::from_secs(1);

/// Rate limit of the rejection reports (see [`REJECTION_REPORT_INTERVAL`]), so that no input
/// rate is amplified into a flood of `/diagnostics` and `/rosout` messages: at most one report
/// per interval, whatever the rejection rate, and no rejection goes uncounted.
#[derive(Debug, Clone)]
pub struct RejectionLimiter {
    interval: std::time::Duration,
    /// When the last report went out.
    last_report: Option<std::time::Instant>,
    /// Rejections since then, not yet reported, per topic.
    held: Vec<(&'static str, u64)>,
    /// The newest of them.
    last: Option<crate::twin::input::InputError>,
}

/// What a [`RejectionLimiter`] decided about one rejection, or a held batch.
#[derive(Debug, Clone, PartialEq)]
pub enum RejectionReport {
    /// Report this rejection now (the first after a quiet interval).
    Now,
    /// Counted; reported with the others when the interval ends.
    Held,
}

/// The rejections held over one interval.
#[derive(Debug, Clone, PartialEq)]
pub struct HeldRejections {
    /// Per topic, in order of first appearance.
    pub counts: Vec<(&'static str, u64)>,
    /// Over how long [s].
    pub over: f64,
    /// The newest one.
    pub last: crate::twin::input::InputError,
}

impl HeldRejections {
    /// Their total count.
    pub fn total(&self) -> u64 {
        self.counts.iter().map(|(_, n)| n).sum()
    }

    /// One `/rosout` line for all of them.
    pub fn message(&self) -> String {
        let per_topic: Vec<String> = self
            .counts
            .iter()
            .map(|(t, n)| format!("{n} on `{t}`"))
            .collect();
        format!(
            "gearbox_twin: {} more inputs rejected in {:.1} s ({}); reports are limited to one \
             per {} s; the newest: {}",
            self.total(),
            self.over,
            per_topic.join(", "),
            REJECTION_REPORT_INTERVAL.as_secs_f64(),
            self.last
        )
    }
}

/// Turns the engine's `<name>: inputs` status into the report of `held`: WARN, the newest
/// held rejection's message (field, value, valid range) with how many were held, its topic,
/// field, value and range as values, the engine's counts kept.
pub fn show_held(status: &mut D, held: &HeldRejections) {
    let e = &held.last;
    status.level = D::WARN;
    status.message = format!(
        "{e} ({} rejected in the last {:.1} s, reported together)",
        held.total(),
        held.over
    );
    let counts: Vec<KeyValue> = status
        .values
        .drain(..)
        .filter(|kv| {
            kv.key.starts_with("rejected_inputs")
                || kv.key.starts_with("lost_inputs")
                || kv.key == "pending_error_sets"
        })
        .collect();
    status.values = vec![
        kv("topic", e.topic),
        kv("field", &e.field),
        kv("value", &e.value),
        kv("valid_range", &e.range),
        kv("rejected_in_interval", held.total()),
    ];
    status.values.extend(counts);
}

impl Default for RejectionLimiter {
    fn default() -> Self {
        RejectionLimiter::new(REJECTION_REPORT_INTERVAL)
    }
}

impl RejectionLimiter {
    pub fn new(interval: std::time::Duration) -> Self {
        RejectionLimiter {
            interval,
            last_report: None,
            held: Vec::new(),
            last: None,
        }
    }

    /// A rejection `e` at `now`: report it now, or hold it for the end of the interval.
    pub fn rejected(
        &mut self,
        e: &crate::twin::input::InputError,
        now: std::time::Instant,
    ) -> RejectionReport {
        if self
            .last_report
            .is_none_or(|t| now.duration_since(t) >= self.interval)
            && self.held.is_empty()
        {
            self.last_report = Some(now);
            return RejectionReport::Now;
        }
        match self.held.iter_mut().find(|(t, _)| *t == e.topic) {
            Some((_, n)) => *n += 1,
            None => self.held.push((e.topic, 1)),
        }
        self.last = Some(e.clone());
        RejectionReport::Held
    }

    /// The held rejections once the interval since the last report has passed (then that is
    /// the last report), else `None`. Call it often (every loop of the twin).
    pub fn due(&mut self, now: std::time::Instant) -> Option<HeldRejections> {
        let since = now.duration_since(self.last_report?);
        if self.held.is_empty() || since < self.interval {
            return None;
        }
        self.last_report = Some(now);
        Some(HeldRejections {
            counts: std::mem::take(&mut self.held),
            over: since.as_secs_f64(),
            last: self.last.take()?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nan_speed() -> crate::twin::input::InputError {
        crate::twin::input::InputError {
            topic: "operating_point",
            field: "input_speed".into(),
            value: "NaN rad/s".into(),
            range: "a finite value in [0, 1000] rad/s".into(),
        }
    }

    #[test]
    fn rejections_are_reported_at_most_once_per_interval_and_all_counted() {
        use std::time::{Duration, Instant};
        let mut l = RejectionLimiter::new(Duration::from_secs(1));
        let t0 = Instant::now();
        let ms = |k: u64| t0 + Duration::from_millis(k);
        // A flood: one rejection every 0.1 ms for 3.5 s (35 000 rejections).
        let (mut now, mut held, mut reported, mut batches) = (0u64, 0u64, 0u64, Vec::new());
        for k in 0..35_000u64 {
            let t = t0 + Duration::from_micros(100 * k);
            match l.rejected(&nan_speed(), t) {
                RejectionReport::Now => now += 1,
                RejectionReport::Held => held += 1,
            }
            if let Some(b) = l.due(t) {
                reported += b.total();
                batches.push(b);
            }
        }
        // Reports: the first at once, then one batch per second: 1 + 3 in 3.5 s.
        assert_eq!((now, batches.len()), (1, 3), "{batches:?}");
        // The rest of the interval comes out after it ends.
        let b = l.due(ms(4_000)).expect("the last batch");
        reported += b.total();
        assert_eq!(reported, held);
        assert_eq!(now + held, 35_000);
        assert!(
            b.message().contains("on `operating_point`"),
            "{}",
            b.message()
        );
        assert!(b.message().contains("`input_speed`"), "{}", b.message());
        // Quiet for an interval: the next rejection is reported at once again.
        assert_eq!(l.due(ms(6_000)), None);
        assert_eq!(l.rejected(&nan_speed(), ms(6_000)), RejectionReport::Now);
        // One more within the interval waits for its end, not longer.
        assert_eq!(l.rejected(&nan_speed(), ms(6_500)), RejectionReport::Held);
        assert_eq!(l.due(ms(6_999)), None);
        assert_eq!(l.due(ms(7_000)).map(|b| b.total()), Some(1));
    }

    #[test]
    fn a_held_rejection_is_shown_with_its_field_and_range_and_the_counts_stay() {
        let mut s = D {
            level: D::OK,
            name: "/t: inputs".into(),
            message: "the latest inputs are valid (9 rejected since start)".into(),
            hardware_id: "hw".into(),
            values: vec![kv("rejected_inputs", 9), kv("pending_error_sets", 0)],
        };
        let held = HeldRejections {
            counts: vec![("operating_point", 8)],
            over: 1.0,
            last: nan_speed(),
        };
        show_held(&mut s, &held);
        assert_eq!(s.level, D::WARN);
        assert!(
            s.message.contains("`input_speed`")
                && s.message
                    .contains("valid range is a finite value in [0, 1000] rad/s")
                && s.message.contains("8 rejected in the last 1.0 s"),
            "{}",
            s.message
        );
        let v = |k: &str| {
            s.values
                .iter()
                .find(|kv| kv.key == k)
                .map(|kv| kv.value.clone())
        };
        assert_eq!(v("rejected_inputs").as_deref(), Some("9"));
        assert_eq!(v("field").as_deref(), Some("input_speed"));
        assert_eq!(v("rejected_in_interval").as_deref(), Some("8"));
    }

    fn residual(planet1: f64, ls1: f64) -> msgs::LoadResiduals {
        let b = |n: f64| msgs::BearingResidual {
            normalized_mean_magnitude: n,
            alarm: n.abs() > 0.1,
            ..Default::default()
        };
        let p = |n: f64| msgs::PlanetBearingResidual {
            normalized_mean_magnitude: n,
            alarm: n.abs() > 0.1,
            ..Default::default()
        };
        msgs::LoadResiduals {
            threshold: 0.1,
            load_sharing_threshold: 0.02,
            sun: b(f64::NAN),
            carrier: b(0.0),
            planets: vec![p(planet1), p(0.0)],
            load_sharing: vec![ls1, 0.0],
            alarm: planet1.abs() > 0.1 || ls1.abs() > 0.02,
            ..Default::default()
        }
    }

    #[test]
    fn residual_levels_follow_the_alarm_thresholds() {
        let s = residual_status("/p/t", "hw", None);
        assert_eq!((s.level, s.name.as_str()), (D::OK, "/p/t: residuals"));
        assert_eq!(
            residual_status("/p/t", "hw", Some(&residual(0.05, 0.0))).level,
            D::OK
        );
        let warn = residual_status("/p/t", "hw", Some(&residual(0.15, 0.0)));
        assert_eq!(warn.level, D::WARN);
        assert!(
            warn.message
                .contains("planet 1 normalised residual +0.1500"),
            "{}",
            warn.message
        );
        let error = residual_status("/p/t", "hw", Some(&residual(-0.25, 0.0)));
        assert_eq!(error.level, D::ERROR, "{}", error.message);
        // The load-sharing residual alarms on its own threshold; NaN (not measured) never.
        let ls = residual_status("/p/t", "hw", Some(&residual(0.0, 0.03)));
        assert_eq!(ls.level, D::WARN);
        assert!(
            ls.message.contains("planet 1 load sharing residual"),
            "{}",
            ls.message
        );
        assert_eq!(
            residual_status("/p/t", "hw", Some(&residual(f64::NAN, f64::NAN))).level,
            D::OK
        );
    }
}

/// What the `<name>: identify` status says: the live estimator's latest state and estimate.
#[derive(Debug, Default)]
pub struct IdentifyState {
    /// The estimator's latest state (waiting, computing, no estimate because ...).
    pub message: String,
    /// A failure: the estimator could not start, a sensitivity run failed.
    pub error: Option<String>,
    /// The `identify.tolerances` file could not be used (the estimate runs without bands).
    pub tolerance_error: Option<String>,
    pub last: Option<Box<crate::monitor::identify::live::LiveEstimate>>,
    /// Estimates published, measured windows and other inputs dropped by the full queue.
    pub published: u64,
    pub dropped_windows: u64,
    pub dropped_inputs: u64,
    /// The sensitivity in use: speed [rad/s], torque [N·m], model runs, wall time [s].
    pub sensitivity: Option<(f64, f64, usize, f64)>,
}

impl IdentifyState {
    /// Whether the latest estimate is outside a tolerance with confidence.
    pub fn breached(&self) -> bool {
        self.last.as_ref().is_some_and(|e| e.breached())
    }
}

/// The `/diagnostics` status of the live estimator (`identify.enabled`): WARN naming each
/// error outside its tolerance with confidence ("planet 2 tangential position error 31.0 ±
/// 4.0 µm exceeds 20.0 µm"), ERROR when the tolerance file or the estimator failed, else OK
/// with the latest estimate or why there is none.
pub fn identify_status(name: &str, hardware_id: &str, s: &IdentifyState) -> D {
    let mut level = D::OK;
    let mut parts = Vec::new();
    if let Some(e) = &s.tolerance_error {
        level = D::ERROR;
        parts.push(format!("identify.tolerances: {e}"));
    }
    if let Some(e) = &s.error {
        level = D::ERROR;
        parts.push(e.clone());
    }
    let mut values = vec![
        kv("estimates_published", s.published),
        kv("dropped_windows", s.dropped_windows),
        kv("dropped_inputs", s.dropped_inputs),
    ];
    if let Some((w, m, runs, secs)) = s.sensitivity {
        values.push(kv("sensitivity_speed [rad/s]", w));
        values.push(kv("sensitivity_torque [N*m]", m));
        values.push(kv("sensitivity_model_runs", runs));
        values.push(kv("sensitivity_wall_time [s]", format!("{secs:.1}")));
    }
    match &s.last {
        Some(e) => {
            if let Some(v) = &e.verdict {
                let outside: Vec<String> = v
                    .items
                    .iter()
                    .filter(|i| i.outcome == crate::monitor::identify::tolerances::Outcome::Outside)
                    .map(|i| i.line())
                    .collect();
                if !outside.is_empty() {
                    level = level.max(D::WARN);
                    parts.insert(0, outside.join("; "));
                }
            }
            if level == D::OK || !s.breached() {
                parts.push(e.summary());
            }
            let t = |t: &msgs::builtin_interfaces::Time| {
                format!("{:.6}", t.sec as f64 + t.nanosec as f64 * 1e-9)
            };
            values.push(kv("window_start [s]", t(&e.message.window_start)));
            values.push(kv("window_end [s]", t(&e.message.window_end)));
            values.push(kv("chi2", format!("{:.1}", e.message.chi2)));
            for x in e
                .estimates
                .iter()
                .filter(|x| x.status == crate::monitor::identify::solve::Status::Estimated)
            {
                values.push(kv(x.name.clone(), x.verdict.clone()));
            }
            if !s.message.is_empty() && s.message != e.summary() {
                values.push(kv("state", s.message.clone()));
            }
        }
        None => parts.push(if s.message.is_empty() {
            "no estimate yet: waiting for operating points and measured bearing loads".into()
        } else {
            s.message.clone()
        }),
    }
    D {
        level,
        name: format!("{name}: identify"),
        message: parts.join("; "),
        hardware_id: hardware_id.into(),
        values,
    }
}
