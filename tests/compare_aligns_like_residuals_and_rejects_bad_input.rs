//! TEST GOAL: `record::compare` pairs measurements with predicted windows by the same rule as
//! the node's live residuals (`twin::residuals`: the window whose span [stamp, stamp +
//! duration) contains the measured stamp), and rejects input it cannot compare with an error
//! naming the field, the counts or the time ranges; thresholds are validated with the field
//! and its valid range.
//!
//! Reference: `twin::residuals::ResidualAligner` on the same messages; the residual values
//! must be identical (exact, both subtract the same two doubles).

mod compare_common;

use compare_common::*;
use gearbox_twin::monitor::compare::{
    Bearing, CompareError, CompareOptions, CompareThresholds, ThresholdsFile, compare, judge,
    run_compare,
};
use gearbox_twin::msgs::PublishWindow;
use gearbox_twin::twin::residuals::{ResidualAligner, ResidualSettings};

/// Windows whose planet 1 load is 1000 + k (so a pairing is visible in the residual).
fn stepped(n: usize) -> Vec<gearbox_twin::msgs::BearingLoads> {
    (0..n)
        .map(|k| {
            let mut v = nominal(centre(k));
            v.planets[0] = 1000.0 + k as f64;
            message(T0 + k as i64 * WINDOW_NS, &v)
        })
        .collect()
}

#[test]
fn measurements_pair_with_the_window_containing_their_stamp_as_in_residuals() {
    let n = 150;
    let p = stepped(n);
    // Stamps at a window's start, just before its end, exactly at its end (the next window),
    // before the first window and after the last.
    let offsets: Vec<i64> = (0..n as i64 - 1)
        .map(|k| {
            k * WINDOW_NS
                + match k % 3 {
                    0 => 0,
                    1 => WINDOW_NS - 1,
                    _ => WINDOW_NS,
                }
        })
        .chain([-1, n as i64 * WINDOW_NS, n as i64 * WINDOW_NS + 5])
        .collect();
    let m: Vec<_> = offsets
        .iter()
        .map(|&o| {
            let mut v = nominal(0.0);
            v.planets[0] = 5000.0;
            message(T0 + o, &v)
        })
        .collect();
    let c = compare(&p, &m, &CompareOptions::default()).unwrap();
    assert_eq!(c.aligned_samples, n - 1);
    assert_eq!(c.unmatched_samples, 3);

    let settings = ResidualSettings::default();
    let mut aligner = ResidualAligner::default();
    for w in &p {
        aligner.add_predicted(w, &settings);
    }
    let live: Vec<f64> = m
        .iter()
        .filter_map(|x| aligner.add_measured(x.clone(), &settings))
        .map(|r| r.planets[0].mean_magnitude)
        .collect();
    let planet1 = c
        .bearings
        .iter()
        .position(|b| b.bearing == Bearing::Planet(1))
        .unwrap();
    let offline = &c.traces.bearings[planet1].residual;
    assert_eq!(live.len(), offline.len());
    assert_eq!(&live, offline, "same pairs, same residuals");
    // Spot checks of the rule: the stamp at window 2's end belongs to window 3.
    assert_eq!(offline[0], 5000.0 - 1000.0);
    assert_eq!(offline[1], 5000.0 - 1001.0);
    assert_eq!(offline[2], 5000.0 - 1003.0);
}

#[test]
fn windows_flagged_settling_are_left_out_with_their_measurements() {
    let n = 60;
    let mut p = predicted(n, nominal);
    for w in &mut p[..10] {
        w.window.flags = PublishWindow::FLAG_SETTLING;
    }
    let m = measured(n, nominal);
    let c = compare(&p, &m, &CompareOptions::default()).unwrap();
    assert_eq!(c.excluded_windows, 10);
    assert_eq!(c.excluded_samples, 10);
    assert_eq!(c.aligned_samples, 50);
    let all = CompareOptions {
        exclude_flags: 0,
        ..CompareOptions::default()
    };
    assert_eq!(compare(&p, &m, &all).unwrap().aligned_samples, 60);
}

#[test]
fn different_planet_counts_name_the_field_and_the_counts() {
    let p = predicted(50, nominal);
    let three = |t: f64| {
        let v = nominal(t);
        Values::from_planets(v.sun, v.carrier, v.planets[..3].to_vec())
    };
    let e = compare(&p, &measured(50, three), &CompareOptions::default()).unwrap_err();
    assert!(
        matches!(
            e,
            CompareError::PlanetCount {
                field: "planets",
                found: 3,
                expected: 4,
                index: 0,
                ..
            }
        ),
        "{e:?}"
    );
    let text = e.to_string();
    assert!(text.contains("field `planets` has 3 entries"), "{text}");
    assert!(
        text.contains("the predicted windows have 4 planets"),
        "{text}"
    );

    let short_ls = |t: f64| {
        let mut v = nominal(t);
        v.load_sharing = Some(vec![0.5, 0.5]);
        v
    };
    let e = compare(&p, &measured(50, short_ls), &CompareOptions::default()).unwrap_err();
    assert!(
        e.to_string().contains("field `load_sharing` has 2 entries"),
        "{e}"
    );
    // A predicted series that changes its planet count.
    let mut mixed = p.clone();
    mixed[7].planets.pop();
    let e = compare(&mixed, &measured(50, nominal), &CompareOptions::default()).unwrap_err();
    assert!(
        e.to_string().starts_with("predicted message #7")
            && e.to_string().contains("field `planets` has 3 entries"),
        "{e}"
    );
}

#[test]
fn series_without_overlap_report_both_time_ranges() {
    let p = predicted(50, nominal);
    let mut m = measured(50, nominal);
    for x in &mut m {
        let t = x.header.stamp.to_nanos() + 10_000_000_000;
        x.header.stamp = gearbox_twin::msgs::builtin_interfaces::Time::from_nanos(t);
    }
    let e = compare(&p, &m, &CompareOptions::default()).unwrap_err();
    let text = e.to_string();
    assert!(matches!(e, CompareError::NoOverlap { .. }), "{e:?}");
    // Predicted [T0, T0 + 0.5 s), measured from T0 + 10.005 s.
    assert!(
        text.contains("predicted windows cover [1704164645.000000000 s, 1704164645.500000000 s]"),
        "{text}"
    );
    assert!(
        text.contains("measured stamps [1704164655.005000000 s, 1704164655.495000000 s]"),
        "{text}"
    );
}

#[test]
fn too_few_aligned_samples_and_empty_series_are_errors() {
    let p = predicted(50, nominal);
    let m = measured(5, nominal);
    let e = compare(&p, &m, &CompareOptions::default()).unwrap_err();
    assert!(
        matches!(
            e,
            CompareError::TooFewSamples {
                aligned: 5,
                required: 10,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("only 5 measured messages"), "{e}");
    let e = compare(&[], &m, &CompareOptions::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "the predicted series has no message: nothing to compare"
    );
    let e = compare(&p, &[], &CompareOptions::default()).unwrap_err();
    assert!(e.to_string().starts_with("the measured series"), "{e}");
    let mut bad = p.clone();
    bad[3].window.duration = Default::default();
    let e = compare(&bad, &measured(50, nominal), &CompareOptions::default()).unwrap_err();
    assert!(
        e.to_string()
            .contains("field `window.duration` = 0 ns: valid is > 0"),
        "{e}"
    );
}

#[test]
fn settings_out_of_range_name_the_field_and_the_valid_range() {
    let (p, m) = (predicted(50, nominal), measured(50, nominal));
    let bad = CompareOptions {
        min_samples: 2,
        ..CompareOptions::default()
    };
    assert_eq!(
        compare(&p, &m, &bad).unwrap_err().to_string(),
        "`min_samples` = 2: valid range is ≥ 3, ≤ 10000000"
    );
    let bad = CompareOptions {
        max_lag: 0.0,
        ..CompareOptions::default()
    };
    assert_eq!(
        compare(&p, &m, &bad).unwrap_err().to_string(),
        "`max_lag` = 0 s: valid range is finite and > 0 s, ≤ 60 s"
    );
    // Issue 20, item 8: both flags have a stated maximum; the maxima themselves are valid.
    for (min_samples, max_lag, shown) in [
        (
            10_000_001,
            0.1,
            "`min_samples` = 10000001: valid range is ≥ 3, ≤ 10000000",
        ),
        (
            10,
            61.0,
            "`max_lag` = 61 s: valid range is finite and > 0 s, ≤ 60 s",
        ),
    ] {
        let bad = CompareOptions {
            min_samples,
            max_lag,
            ..CompareOptions::default()
        };
        assert_eq!(compare(&p, &m, &bad).unwrap_err().to_string(), shown);
    }
    let edge = CompareOptions {
        max_lag: 60.0,
        ..CompareOptions::default()
    };
    edge.validate().unwrap();
    let edge = CompareOptions {
        min_samples: 10_000_000,
        ..CompareOptions::default()
    };
    edge.validate().unwrap();
    let t = CompareThresholds {
        planet_nrmse: -1.0,
        ..CompareThresholds::default()
    };
    assert_eq!(
        t.validate().unwrap_err().to_string(),
        "`planet_nrmse` = -1: valid range is finite and > 0"
    );
    let t = CompareThresholds {
        min_correlation: Some(1.5),
        ..CompareThresholds::default()
    };
    assert_eq!(
        t.validate().unwrap_err().to_string(),
        "`min_correlation` = 1.5: valid range is -1 ≤ value ≤ 1"
    );
    // run_compare checks the thresholds before comparing.
    let setup = gearbox_twin::monitor::compare::CompareSetup {
        thresholds: t,
        ..Default::default()
    };
    assert!(matches!(
        run_compare(&p, &m, &setup, None),
        Err(CompareError::Setting {
            field: "min_correlation",
            ..
        })
    ));
}

#[test]
fn a_thresholds_file_sets_limits_with_units_and_names_unknown_fields() {
    let file = ThresholdsFile::from_yaml_str("planet_nrmse: 0.1\nmax_abs_lag: 5 ms\n").unwrap();
    let t = file.apply(CompareThresholds::default());
    assert_eq!(t.planet_nrmse, 0.1);
    assert_eq!(t.sun_nrmse, 0.05, "the default stays");
    assert!((t.max_abs_lag.unwrap() - 0.005).abs() < 1e-15);
    let e = ThresholdsFile::from_yaml_str("planet_nrsme: 0.1\n").unwrap_err();
    assert!(
        e.contains("planet_nrsme") && e.contains("planet_nrmse"),
        "{e}"
    );
    let e = ThresholdsFile::from_yaml_str("max_abs_lag: 5\n").unwrap_err();
    assert!(
        e.starts_with("field `max_abs_lag`") && e.contains("no unit"),
        "{e}"
    );
}

#[test]
fn a_breach_names_the_bearing_the_metric_the_value_and_the_limit() {
    let n = 100;
    let p = predicted(n, nominal);
    // Planet 1 measured 10 % high: nRMSE 0.1 / 1.1 against the 0.05 limit.
    let m = measured(n, |t| {
        let mut v = nominal(t);
        v.planets[0] *= 1.1;
        v
    });
    let c = compare(&p, &m, &CompareOptions::default()).unwrap();
    let v = judge(&c, &CompareThresholds::default());
    assert!(!v.passed);
    assert_eq!(v.breaches.len(), 1, "{v:?}");
    let b = &v.breaches[0];
    assert_eq!(
        (b.bearing.as_str(), b.metric, b.threshold),
        ("planet_1", "normalized_rmse", "planet_nrmse")
    );
    assert_eq!(b.limit, 0.05);
    assert!(b.value > 0.09 && b.value < 0.0910, "{}", b.value);
    assert!(
        b.to_string()
            .starts_with("planet 1 bearing: normalized_rmse = 0.09"),
        "{b}"
    );
    assert!(
        b.to_string().ends_with("> max 0.050000 (planet_nrmse)"),
        "{b}"
    );
    // Correlation and lag limits apply to planets and load sharing: everything measured 10 %
    // high (load sharing unchanged) passes them, an inverted planet 1 wave breaches them.
    let strict = CompareThresholds {
        min_correlation: Some(0.99),
        max_abs_lag: Some(0.001),
        planet_nrmse: 0.2,
        ..CompareThresholds::default()
    };
    let scaled = |t: f64| {
        let v = nominal(t);
        let mut s = Values::from_planets(
            v.sun * 1.1,
            v.carrier * 1.1,
            v.planets.iter().map(|p| p * 1.1).collect(),
        );
        s.load_sharing = v.load_sharing;
        s
    };
    let c = compare(&p, &measured(n, scaled), &CompareOptions::default()).unwrap();
    assert!(judge(&c, &strict).passed, "{:?}", judge(&c, &strict));
    let inverted = |t: f64| {
        let mut v = nominal(t);
        v.planets[0] = 6000.0 - v.planets[0];
        v.load_sharing = None;
        v
    };
    let c = compare(&p, &measured(n, inverted), &CompareOptions::default()).unwrap();
    let v = judge(&c, &strict);
    let planet1: Vec<_> = v
        .breaches
        .iter()
        .filter(|b| b.bearing == "planet_1")
        .map(|b| b.metric)
        .collect();
    // nRMSE 212 / 3000 is within 0.2; the correlation is −1, and the best lag is half a
    // period (0.1 s) away.
    assert_eq!(planet1, ["correlation", "abs_lag"], "{v:?}");
}
