//! TEST GOAL: the comparison metrics of `record::compare` equal their closed forms on
//! synthetic series with known answers.
//!
//! References and tolerances:
//! - constant offset d: RMSE = |mean error| = |peak error| = d (1e-9 N, round-off of sums of
//!   3000 N values); with a varying prediction the Pearson correlation is 1 (1e-12) and the lag
//!   0 (0.01 window); with a constant prediction the correlation is undefined (`None`).
//! - measured = predicted × (1 + ε): normalised RMSE (by the mean measured load) =
//!   ε·rms(p) / ((1 + ε)·mean(p)), which is ε/(1 + ε) for a constant p (relative 1e-12).
//! - a sine delayed by τ (not a multiple of the 10 ms window): lag = τ within 0.1 window
//!   (1 ms); sign: positive = measured lags predicted.
//! - Gaussian noise of σ on n samples: RMSE = σ within 4 standard errors of a sample RMS,
//!   4σ/√(2n); correlation with a sine of amplitude A = √(S/(S + σ²)), S = A²/2, within
//!   4(1 − ρ²)/√n; mean error 0 within 4σ/√n.
//! - NaN measurements: the bearing is `not_measured` (no metrics, no breach).
//! - measured planet magnitudes without load sharing: the load sharing compared is paper
//!   eq. 5 on the window means, |F_i| / sum_j |F_j|, computed by hand below (1e-12).

mod compare_common;

use compare_common::*;
use gearbox_twin::monitor::compare::{
    Bearing, BearingStatus, CompareOptions, CompareThresholds, Comparison, Metrics, Normalizer,
    compare, judge, lag_by_cross_correlation,
};
use std::f64::consts::PI;

fn metrics(c: &Comparison, b: Bearing) -> Metrics {
    let entry = c.bearing(b).expect("bearing present");
    assert_eq!(entry.status, BearingStatus::Measured, "{b:?}");
    entry.metrics.expect("metrics of a measured bearing")
}

fn close(a: f64, b: f64, tol: f64, what: &str) {
    assert!((a - b).abs() <= tol, "{what}: {a} vs {b} (tolerance {tol})");
}

#[test]
fn a_constant_offset_gives_rmse_equal_to_the_offset() {
    let n = 300;
    let p = predicted(n, nominal);
    let m = measured(n, |t| {
        let mut v = nominal(t);
        v.planets[0] += 50.0;
        v
    });
    let c = compare(&p, &m, &CompareOptions::default()).unwrap();
    assert_eq!(c.aligned_samples, n);
    let p1 = metrics(&c, Bearing::Planet(1));
    close(p1.rmse, 50.0, 1e-9, "planet 1 RMSE");
    close(p1.mean_error, 50.0, 1e-9, "planet 1 mean error");
    close(p1.peak_error.value, 50.0, 1e-9, "planet 1 peak error");
    close(p1.correlation.unwrap(), 1.0, 1e-12, "planet 1 correlation");
    let lag = p1.lag.expect("lag of a varying series");
    close(lag.windows, 0.0, 0.01, "planet 1 lag [windows]");
    assert!(!lag.at_search_limit);
    close(p1.mean_measured - p1.mean_predicted, 50.0, 1e-9, "means");
    let p2 = metrics(&c, Bearing::Planet(2));
    assert!(p2.rmse < 1e-9, "planet 2 is exact: {}", p2.rmse);

    // A constant prediction: the correlation (and so the lag) is undefined, the RMSE is not.
    let flat = |t: f64| {
        let mut v = nominal(t);
        v.planets = vec![3000.0; PLANETS];
        v
    };
    let p = predicted(n, flat);
    let m = measured(n, |t| {
        let mut v = flat(t);
        v.planets[0] += 50.0;
        v
    });
    let c = compare(&p, &m, &CompareOptions::default()).unwrap();
    let p1 = metrics(&c, Bearing::Planet(1));
    close(p1.rmse, 50.0, 1e-9, "constant planet 1 RMSE");
    assert_eq!(p1.correlation, None);
    assert_eq!(p1.lag, None);
    // A constant threshold judgement still works: 50 / 3050 = 1.6 % < 5 %.
    close(p1.normalized_rmse, 50.0 / 3050.0, 1e-12, "planet 1 nRMSE");
    assert!(judge(&c, &CompareThresholds::default()).passed);
}

#[test]
fn a_proportional_error_gives_normalised_rmse_epsilon_over_one_plus_epsilon() {
    let (n, eps) = (200, 0.03);
    let constant = |_t: f64| Values::from_planets(20.0, 35.0, vec![3000.0, 3100.0, 2900.0, 3000.0]);
    let scaled = |v: Values| Values {
        sun: v.sun * (1.0 + eps),
        carrier: v.carrier * (1.0 + eps),
        planets: v.planets.iter().map(|p| p * (1.0 + eps)).collect(),
        load_sharing: v.load_sharing,
    };
    let c = compare(
        &predicted(n, constant),
        &measured(n, |t| scaled(constant(t))),
        &CompareOptions::default(),
    )
    .unwrap();
    for i in 1..=PLANETS {
        let m = metrics(&c, Bearing::Planet(i));
        close(
            m.normalized_rmse,
            eps / (1.0 + eps),
            1e-12,
            &format!("planet {i}"),
        );
        assert_eq!(m.normalized_by, Normalizer::OwnMeanMeasured);
        assert_eq!(m.correlation, None, "a constant series");
    }
    // The sun is normalised by the mean measured planet load, 3000 (1 + ε).
    let sun = metrics(&c, Bearing::Sun);
    assert_eq!(sun.normalized_by, Normalizer::MeanMeasuredPlanetLoad);
    close(sun.rmse, 20.0 * eps, 1e-12, "sun RMSE");
    close(
        sun.normalized_rmse,
        20.0 * eps / (3000.0 * (1.0 + eps)),
        1e-12,
        "sun nRMSE",
    );
    // Load sharing is a ratio: unchanged by a common factor.
    assert!(metrics(&c, Bearing::LoadSharing(1)).rmse < 1e-12);

    // A varying prediction: ε·rms(p) / ((1 + ε)·mean(p)) of the predicted series.
    let c = compare(
        &predicted(n, nominal),
        &measured(n, |t| scaled(nominal(t))),
        &CompareOptions::default(),
    )
    .unwrap();
    for i in 0..PLANETS {
        let p: Vec<f64> = (0..n).map(|k| nominal(centre(k)).planets[i]).collect();
        let mean = p.iter().sum::<f64>() / n as f64;
        let rms = (p.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
        let expected = eps * rms / ((1.0 + eps) * mean);
        let got = metrics(&c, Bearing::Planet(i + 1)).normalized_rmse;
        close(
            got / expected,
            1.0,
            1e-12,
            &format!("planet {} nRMSE", i + 1),
        );
    }
}

/// Planet loads 3000 + 300 sin(2π f t + phase) with planet 1 evaluated at `t - delay`.
fn sine_with_planet1_delayed(delay: f64) -> impl Fn(f64) -> Values {
    move |t| {
        let f = 5.0; // Hz: a period of 20 windows
        let planets = (0..PLANETS)
            .map(|i| {
                let ti = if i == 0 { t - delay } else { t };
                3000.0 + 300.0 * (2.0 * PI * f * ti + i as f64).sin()
            })
            .collect();
        Values::from_planets(20.0, 35.0, planets)
    }
}

#[test]
fn a_delayed_sine_gives_its_lag_within_a_tenth_of_a_window() {
    let n = 300;
    let p = predicted(n, sine_with_planet1_delayed(0.0));
    for tau in [0.023, -0.017, 0.0045] {
        let m = measured(n, sine_with_planet1_delayed(tau));
        let c = compare(&p, &m, &CompareOptions::default()).unwrap();
        let lag = metrics(&c, Bearing::Planet(1)).lag.unwrap();
        close(
            lag.seconds,
            tau,
            0.1 * WINDOW,
            &format!("lag of τ = {tau} s"),
        );
        close(
            lag.windows * WINDOW,
            lag.seconds,
            1e-15,
            "windows vs seconds",
        );
        assert!(!lag.at_search_limit);
        assert!(lag.correlation > 0.9, "{}", lag.correlation);
        let other = metrics(&c, Bearing::Planet(2)).lag.unwrap();
        close(other.seconds, 0.0, 0.01 * WINDOW, "planet 2 is not delayed");
    }
}

#[test]
fn a_lag_beyond_the_search_range_is_flagged_at_the_limit() {
    // A broad bump (no periodicity to alias the lag), measured 0.25 s late.
    let bump = |delay: f64| {
        move |t: f64| {
            let planets = (0..PLANETS)
                .map(|_| 3000.0 + 500.0 * (-((t - delay - 1.5) / 0.3).powi(2)).exp())
                .collect();
            Values::from_planets(20.0, 35.0, planets)
        }
    };
    let (p, m) = (predicted(300, bump(0.0)), measured(300, bump(0.25)));
    let narrow = compare(&p, &m, &CompareOptions::default()).unwrap();
    let lag = metrics(&narrow, Bearing::Planet(1)).lag.unwrap();
    assert!(lag.at_search_limit, "{lag:?}");
    close(lag.seconds, 0.1, 1e-12, "the limit of ±0.1 s");
    let wide = CompareOptions {
        max_lag: 0.5,
        ..CompareOptions::default()
    };
    let lag = metrics(&compare(&p, &m, &wide).unwrap(), Bearing::Planet(1))
        .lag
        .unwrap();
    assert!(!lag.at_search_limit);
    close(lag.seconds, 0.25, 0.1 * WINDOW, "the bump's delay");
}

#[test]
fn cross_correlation_of_a_sampled_cosine_interpolates_the_sub_sample_shift() {
    // Reference: for x[k] = cos(φk), y[k] = x delayed by d samples, the correlation at shift s
    // is ≈ cos(φ(s − d)); the parabola through three samples of a cosine peaks within 0.01
    // sample of d for φ = 2π/20 (the bias of parabolic interpolation is O(φ²)).
    let phi = 2.0 * PI / 20.0;
    let d = 3.3;
    let x: Vec<f64> = (0..400).map(|k| (phi * k as f64).cos()).collect();
    let y: Vec<f64> = (0..400).map(|k| (phi * (k as f64 - d)).cos()).collect();
    let (shift, r, at_limit) = lag_by_cross_correlation(&x, &y, 8, 10).unwrap();
    close(shift, d, 0.01, "sub-sample shift");
    assert!(r > 0.9 && !at_limit);
    // Missing samples (NaN) are skipped, not propagated.
    let mut y_gaps = y.clone();
    for k in (0..400).step_by(7) {
        y_gaps[k] = f64::NAN;
    }
    let (shift, _, _) = lag_by_cross_correlation(&x, &y_gaps, 8, 10).unwrap();
    close(shift, d, 0.02, "with gaps");
    // A constant series has no lag.
    assert_eq!(
        lag_by_cross_correlation(&vec![1.0; 100], &y[..100], 8, 10),
        None
    );
}

#[test]
fn gaussian_noise_of_sigma_gives_rmse_sigma_within_its_standard_error() {
    let (n, sigma, amplitude) = (4000, 20.0, 30.0);
    let wave = |t: f64| {
        let planets = (0..PLANETS)
            .map(|i| 3000.0 + amplitude * (2.0 * PI * 5.0 * t + i as f64).sin())
            .collect();
        Values::from_planets(20.0, 35.0, planets)
    };
    let mut noise = Normal::new(0x5eed);
    let noisy: Vec<Values> = (0..n)
        .map(|k| {
            let mut v = wave(centre(k));
            for p in &mut v.planets {
                *p += sigma * noise.sample();
            }
            v
        })
        .collect();
    let m = measured(n, |t| noisy[(t / WINDOW).floor() as usize].clone());
    let c = compare(&predicted(n, wave), &m, &CompareOptions::default()).unwrap();
    let s = amplitude * amplitude / 2.0;
    let rho = (s / (s + sigma * sigma)).sqrt();
    for i in 1..=PLANETS {
        let mm = metrics(&c, Bearing::Planet(i));
        close(
            mm.rmse / sigma,
            1.0,
            4.0 / (2.0 * n as f64).sqrt(),
            &format!("planet {i} RMSE / σ"),
        );
        close(
            mm.mean_error,
            0.0,
            4.0 * sigma / (n as f64).sqrt(),
            &format!("planet {i} mean error"),
        );
        close(
            mm.correlation.unwrap(),
            rho,
            4.0 * (1.0 - rho * rho) / (n as f64).sqrt(),
            &format!("planet {i} correlation"),
        );
        // Noise moves the interpolated peak a little, not off its integer shift.
        let lag = mm.lag.unwrap();
        assert!(lag.windows.abs() < 0.5, "planet {i} lag {lag:?}");
        assert!(mm.peak_error.value.abs() > 3.0 * sigma && mm.peak_error.value.abs() < 6.0 * sigma);
    }
}

#[test]
fn nan_measurements_are_reported_not_measured() {
    let n = 100;
    let p = predicted(n, nominal);
    // A sensor of planet bearing loads only: sun and carrier NaN, no load sharing; planet 4
    // gives values in 5 windows only.
    let m = measured(n, |t| {
        let mut v = nominal(t);
        v.sun = f64::NAN;
        v.carrier = f64::NAN;
        v.load_sharing = None;
        if t > 0.05 {
            v.planets[3] = f64::NAN;
        }
        v
    });
    let c = compare(&p, &m, &CompareOptions::default()).unwrap();
    for b in [Bearing::Sun, Bearing::Carrier] {
        let e = c.bearing(b).unwrap();
        assert_eq!(e.status, BearingStatus::NotMeasured, "{b:?}");
        assert_eq!(e.metrics, None);
        assert_eq!(e.samples, 0);
    }
    let p4 = c.bearing(Bearing::Planet(4)).unwrap();
    assert_eq!(p4.status, BearingStatus::TooFewSamples);
    assert_eq!(p4.samples, 5);
    // Load sharing comes from the planet magnitudes, only where all four are measured.
    for i in 1..=PLANETS {
        let e = c.bearing(Bearing::LoadSharing(i)).unwrap();
        assert_eq!(
            (e.status, e.samples),
            (BearingStatus::TooFewSamples, 5),
            "load sharing {i}"
        );
    }
    assert!(metrics(&c, Bearing::Planet(1)).rmse < 1e-9);
    // Not measured is not a breach; too few samples is said, not judged.
    let tight = CompareThresholds {
        sun_nrmse: 1e-9,
        carrier_nrmse: 1e-9,
        load_sharing_rmse: 1e-9,
        ..CompareThresholds::default()
    };
    let v = judge(&c, &tight);
    assert!(v.passed, "{v:?}");
    assert_eq!(v.not_judged.len(), 1 + PLANETS, "{v:?}");
    assert!(v.not_judged[0].contains("planet 4 bearing"), "{v:?}");
    // In JSON: status by name, metrics null.
    let json = serde_json::to_value(&c).unwrap();
    let sun = &json["bearings"][0];
    assert_eq!(sun["id"], "sun");
    assert_eq!(sun["status"], "not_measured");
    assert!(sun["metrics"].is_null());
    assert_eq!(json["bearings"][2]["id"], "planet_1");
    assert_eq!(json["bearings"][2]["status"], "measured");
}

/// Reference: paper eq. 5, LS_i = |F_i| / sum_j |F_j|, by hand. Measured planet magnitudes
/// 3100, 3000, 2900, 3000 N (sum 12 000 N) give LS = 0.258333…, 0.25, 0.241666…, 0.25; the
/// prediction shares equally (3000 N each, LS 0.25). So the load-sharing residuals are
/// +1/120, 0, -1/120, 0 in every window: RMSE = |mean error| = 1/120 for planets 1 and 3, 0
/// for 2 and 4 (1e-12), where the measurement carries no load_sharing at all (a bearing load
/// sensor) and, before this, the comparison said "not measured".
#[test]
fn load_sharing_is_derived_from_measured_planet_magnitudes() {
    use gearbox_twin::monitor::compare::load_sharing_from_magnitudes;
    let n = 50;
    let equal = |_t: f64| Values::from_planets(20.0, 35.0, vec![3000.0; PLANETS]);
    let unequal = |_t: f64| Values {
        load_sharing: None,
        ..Values::from_planets(20.0, 35.0, vec![3100.0, 3000.0, 2900.0, 3000.0])
    };
    let m = measured(n, unequal);
    assert!(m[0].load_sharing.is_empty());
    let by_hand = [3100.0 / 12000.0, 0.25, 2900.0 / 12000.0, 0.25];
    for (i, want) in by_hand.iter().enumerate() {
        close(
            load_sharing_from_magnitudes(&m[0], i + 1),
            *want,
            1e-15,
            "LS by eq. 5",
        );
        close(
            Bearing::LoadSharing(i + 1).value(&m[0]),
            *want,
            1e-15,
            "value",
        );
    }
    let c = compare(&predicted(n, equal), &m, &CompareOptions::default()).unwrap();
    for (i, d) in [1.0 / 120.0, 0.0, -1.0 / 120.0, 0.0f64]
        .into_iter()
        .enumerate()
    {
        let ls = metrics(&c, Bearing::LoadSharing(i + 1));
        close(ls.rmse, d.abs(), 1e-12, "load sharing RMSE");
        close(ls.mean_error, d, 1e-12, "load sharing mean error");
        close(
            ls.mean_measured,
            by_hand[i],
            1e-12,
            "mean measured load sharing",
        );
    }
    // A planet not measured (NaN) leaves every share unknown; NaN entries of a measured
    // load_sharing are derived too.
    let mut one_missing = m[0].clone();
    one_missing.planets[2].mean_magnitude = f64::NAN;
    assert!(load_sharing_from_magnitudes(&one_missing, 1).is_nan());
    let mut nan_entries = m[0].clone();
    nan_entries.load_sharing = vec![f64::NAN; PLANETS];
    close(
        Bearing::LoadSharing(1).value(&nan_entries),
        by_hand[0],
        1e-15,
        "NaN entry",
    );
    // A measured load_sharing is taken as given.
    nan_entries.load_sharing[0] = 0.3;
    assert_eq!(Bearing::LoadSharing(1).value(&nan_entries), 0.3);
}
