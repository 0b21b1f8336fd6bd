//! TEST GOAL: the LIVE estimator (src/monitor/identify/live.rs: sensitivities computed in the
//! background at a steady operating point, a linear refit of a rolling 2 s window of measured
//! windows each second), fed the operating points and measured windows of a committed
//! SYNTHETIC measurement in arrival order, names the same error as the offline `identify` and
//! sizes it within the offline acceptance; a measurement without errors gives nothing.
//!
//! Independent reference: the truth of the synthetic bags of bags/identify/ (made once by
//! scripts/make-identify-data with the REFERENCE tier, 15 contact strips per tooth pair, one
//! error of 25 µm, 2% noise; the estimators use the real-time tier), and the offline
//! `identify` run in this test on the same bag.
//! Tolerances (issue 17's acceptance, the offline test's): planet 1's tangential error is the
//! one estimated error, within ±3 µm of 25 µm AND within ±3 µm of the offline estimate; with a
//! 20 µm tolerance it is outside with confidence (the /diagnostics WARN's condition) and its
//! line reads "planet 1 tangential position error … exceeds 20.0 µm". The error-free bag:
//! nothing estimated, every resolvable error within 3σ of zero (or under the 1 µm resolution),
//! nothing outside its tolerance.

use gearbox_twin::bag::BagReader;
use gearbox_twin::config::{GearboxConfig, OH58_4PLANET_YAML};
use gearbox_twin::monitor::identify::live::{
    LiveEstimate, LiveEstimator, LiveInput, LiveReport, LiveSettings,
};
use gearbox_twin::monitor::identify::report::{ErrorEstimate, estimates};
use gearbox_twin::monitor::identify::solve::Status;
use gearbox_twin::monitor::identify::tolerances::{Tolerances, TolerancesFile};
use gearbox_twin::monitor::identify::{IdentifyOptions, data, identify};
use std::sync::Arc;
use std::time::Duration;

/// The bag's inputs in the order a live node receives them: an operating point at its stamp,
/// a measured window at its end.
fn feed(live: &LiveEstimator, m: &data::Measured) {
    let mut events: Vec<(i64, LiveInput)> = Vec::new();
    for (t, op) in &m.operating_points {
        events.push((
            op.header.stamp.to_nanos(),
            LiveInput::operating_point(op, *t as i64),
        ));
    }
    for w in &m.windows {
        let end = w.header.stamp.to_nanos() + w.window.duration.to_nanos();
        events.push((end, LiveInput::Measured(Box::new(w.clone()))));
    }
    events.sort_by_key(|e| e.0);
    for (_, e) in events {
        live.feed_waiting(e);
    }
}

/// The next estimate (sensitivities first: up to 15 minutes on a loaded 2-core machine).
fn next_estimate(live: &LiveEstimator) -> LiveEstimate {
    let deadline = std::time::Instant::now() + Duration::from_secs(900);
    while std::time::Instant::now() < deadline {
        match live.report_within(Duration::from_secs(5)) {
            Some(LiveReport::Estimate(e)) => return *e,
            Some(LiveReport::State { message, error }) => {
                assert!(!error, "live estimator failed: {message}");
                eprintln!("live: {message}");
            }
            Some(LiveReport::Sensitivity {
                speed,
                torque,
                runs,
                seconds,
            }) => eprintln!(
                "live: sensitivities at {speed:.2} rad/s, {torque:.1} N·m: {runs} model runs in {seconds:.1} s"
            ),
            None => {}
        }
    }
    panic!("no live estimate within 15 minutes");
}

fn read(bag: &str) -> data::Measured {
    let bag = BagReader::open(format!("bags/identify/{bag}")).unwrap();
    data::read(&bag, None, 4).unwrap()
}

fn find<'a>(est: &'a [ErrorEstimate], name: &str) -> &'a ErrorEstimate {
    est.iter()
        .find(|e| e.name == name)
        .expect("every error is reported")
}

#[test]
fn live_estimate_names_and_sizes_the_error_like_identify() {
    let cfg = GearboxConfig::from_yaml_str(OH58_4PLANET_YAML).unwrap();
    let tables = Arc::new(
        gearbox_twin::node::tables(&cfg, &gearbox_twin::fe::cache::default_dir()).unwrap(),
    );
    let tol_file: TolerancesFile = serde_yaml_ng::from_str("planet_tangential: 20 um\n").unwrap();
    let settings = LiveSettings {
        tolerances: Some(Tolerances::from_parts(&tol_file).unwrap()),
        // The sensitivities at full speed (the CPU budget beside a twin is the benchmark's
        // subject, benches/identify.rs, not this test's).
        cpu_fraction: 1.0,
        ..LiveSettings::default()
    };
    let resolution = settings.options.resolution;
    let live = LiveEstimator::spawn(cfg.clone(), Arc::clone(&tables), settings, "gearbox").unwrap();

    // Planet 1 tangential 25 µm.
    let faulty = read("planet1_tangential_25um");
    feed(&live, &faulty);
    let e = next_estimate(&live);
    let estimated: Vec<&ErrorEstimate> = e
        .estimates
        .iter()
        .filter(|x| x.status == Status::Estimated)
        .collect();
    let lines: Vec<String> = estimated
        .iter()
        .map(|x| format!("{}: {}", x.name, x.verdict))
        .collect();
    eprintln!(
        "live (planet 1 tangential 25 µm): {lines:?}; χ² {:.0} → {:.0}, {} windows",
        e.message.chi2_nominal, e.message.chi2, e.message.windows
    );
    assert_eq!(estimated.len(), 1, "one error estimated: {lines:?}");
    let live_v = estimated[0];
    assert_eq!(live_v.name, "planet_tangential[0]", "{lines:?}");
    let v = live_v.value.unwrap();
    assert!(
        (v - 25e-6).abs() <= 3e-6,
        "live {} µm not within ±3 µm of 25 µm",
        v * 1e6
    );
    // The message carries the same, and the window used (2 s after the 0.1 s settling).
    let msg = e
        .message
        .errors
        .iter()
        .find(|x| x.name == "planet_tangential[0]")
        .unwrap();
    assert_eq!(
        msg.verdict,
        gearbox_twin::msgs::ErrorEstimate::VERDICT_ESTIMATED
    );
    assert_eq!((msg.kind.as_str(), msg.planet), ("planet_tangential", 0));
    assert!((msg.value - v).abs() < 1e-12 && msg.sigma > 0.0);
    let span = (e.message.window_end.to_nanos() - e.message.window_start.to_nanos()) as f64 * 1e-9;
    assert!((span - 2.0).abs() <= 0.02, "window span {span} s");
    // The tolerance verdict: outside with confidence, worded as the WARN.
    let verdict = e.verdict.as_ref().unwrap();
    assert!(e.breached() && msg.outside_tolerance);
    let line = verdict
        .items
        .iter()
        .find(|i| i.name == "planet_tangential[0]")
        .unwrap()
        .line();
    eprintln!("live verdict: {line}");
    assert!(
        line.starts_with("planet 1 tangential position error ")
            && line.ends_with("exceeds 20.0 µm"),
        "{line}"
    );

    // The offline identify on the same bag (Gauss–Newton on the model, sensitivities of the
    // bag's own inputs).
    let options = IdentifyOptions {
        threads: 2,
        ..IdentifyOptions::default()
    };
    let (id, _) = identify(&cfg, &tables, &faulty, &options, None).unwrap();
    let off = estimates(&id, options.resolution);
    let off_v = find(&off, "planet_tangential[0]");
    assert_eq!(off_v.status, Status::Estimated);
    let ov = off_v.value.unwrap();
    eprintln!(
        "offline: planet_tangential[0] {}; live {}",
        off_v.verdict, live_v.verdict
    );
    assert!(
        (v - ov).abs() <= 3e-6,
        "live {} µm vs offline {} µm: more than ±3 µm apart",
        v * 1e6,
        ov * 1e6
    );

    // The error-free gearbox (the same estimator: its time line restarts, the sensitivities
    // are kept).
    feed(&live, &read("nominal"));
    let e = next_estimate(&live);
    let lines: Vec<String> = e
        .estimates
        .iter()
        .filter(|x| x.status == Status::Estimated)
        .map(|x| format!("{}: {}", x.name, x.verdict))
        .collect();
    eprintln!("live (nominal): {}", e.summary());
    assert!(
        lines.is_empty(),
        "error-free gearbox, but estimated {lines:?}"
    );
    let mut zero = 0;
    for x in e
        .estimates
        .iter()
        .filter(|x| x.status == Status::ConsistentWithZero)
    {
        let (v, s) = (x.value.unwrap(), x.sigma.unwrap());
        assert!(
            v.abs() <= (3.0 * s).max(resolution),
            "{} not consistent with zero: {}",
            x.name,
            x.verdict
        );
        zero += 1;
    }
    assert!(zero >= 10, "only {zero} errors resolvable");
    assert!(!e.breached(), "nothing outside its tolerance");
    assert_eq!(live.dropped_windows(), 0);
}
