//! [`compare`]: aligns the measured messages with the predicted windows by stamp and computes
//! every bearing's metrics from the aligned samples.

use super::metrics::{
    BearingComparison, BearingStatus, Comparison, Lag, Metrics, Normalizer, PeakError, Raw, Trace,
    Traces, lag_by_cross_correlation, raw_stats,
};
use super::{Bearing, CompareError, CompareOptions, SeriesKind, TimeRange};
use crate::msgs::BearingLoads;
use crate::twin::residuals::{window_contains, window_span};

/// Aligns `measured` with `predicted` (each message by its `header.stamp`; any order) and
/// computes the metrics of every bearing. Pure.
///
/// Errors: an empty series, a predicted window of length ≤ 0, planet counts that differ
/// (naming the field and the counts), no overlap in time (with both ranges), fewer than
/// `min_samples` aligned measurements.
pub fn compare(
    predicted: &[BearingLoads],
    measured: &[BearingLoads],
    options: &CompareOptions,
) -> Result<Comparison, CompareError> {
    options.validate()?;
    let first = predicted.first().ok_or(CompareError::Empty {
        series: SeriesKind::Predicted,
    })?;
    if measured.is_empty() {
        return Err(CompareError::Empty {
            series: SeriesKind::Measured,
        });
    }
    let planets = first.planets.len();
    for (index, p) in predicted.iter().enumerate() {
        let stamp_ns = p.header.stamp.to_nanos();
        let duration_ns = p.window.duration.to_nanos();
        if duration_ns <= 0 {
            return Err(CompareError::WindowDuration {
                index,
                stamp_ns,
                duration_ns,
            });
        }
        for (field, found) in [
            ("planets", p.planets.len()),
            ("load_sharing", p.load_sharing.len()),
        ] {
            if found != planets {
                return Err(CompareError::PredictedPlanets {
                    index,
                    stamp_ns,
                    field,
                    found,
                    expected: planets,
                });
            }
        }
    }
    for (index, m) in measured.iter().enumerate() {
        let stamp_ns = m.header.stamp.to_nanos();
        let planet_count_error = |field, found| CompareError::PlanetCount {
            index,
            stamp_ns,
            field,
            found,
            expected: planets,
        };
        if m.planets.len() != planets {
            return Err(planet_count_error("planets", m.planets.len()));
        }
        if !m.load_sharing.is_empty() && m.load_sharing.len() != planets {
            return Err(planet_count_error("load_sharing", m.load_sharing.len()));
        }
    }

    // Predicted windows in time order.
    let mut order: Vec<usize> = (0..predicted.len()).collect();
    order.sort_by_key(|&w| window_span(&predicted[w]).0);
    let starts: Vec<i64> = order
        .iter()
        .map(|&w| window_span(&predicted[w]).0)
        .collect();
    let start_ns = starts[0];
    let predicted_range = TimeRange {
        start_ns,
        end_ns: predicted
            .iter()
            .map(|p| window_span(p).1)
            .max()
            .unwrap_or(start_ns),
    };
    let stamps: Vec<i64> = measured.iter().map(|m| m.header.stamp.to_nanos()).collect();
    let measured_range = TimeRange {
        start_ns: stamps.iter().copied().min().unwrap_or(0),
        end_ns: stamps.iter().copied().max().unwrap_or(0),
    };
    if measured_range.end_ns < predicted_range.start_ns
        || measured_range.start_ns >= predicted_range.end_ns
    {
        return Err(CompareError::NoOverlap {
            predicted: predicted_range,
            measured: measured_range,
        });
    }
    let kept = |w: usize| predicted[w].window.flags & options.exclude_flags == 0;
    let excluded_windows = (0..predicted.len()).filter(|&w| !kept(w)).count();

    // Alignment: the latest window starting at or before the stamp, if it contains it.
    let mut by_stamp: Vec<usize> = (0..measured.len()).collect();
    by_stamp.sort_by_key(|&i| stamps[i]);
    // (measured index, rank of its window in `order`)
    let mut pairs: Vec<(usize, usize)> = Vec::with_capacity(measured.len());
    let (mut unmatched, mut excluded) = (0usize, 0usize);
    for &i in &by_stamp {
        let t = stamps[i];
        let rank = starts.partition_point(|&s| s <= t);
        match rank.checked_sub(1) {
            Some(r) if window_contains(&predicted[order[r]], t) => {
                if kept(order[r]) {
                    pairs.push((i, r));
                } else {
                    excluded += 1;
                }
            }
            _ => unmatched += 1,
        }
    }
    if pairs.len() < options.min_samples {
        return Err(CompareError::TooFewSamples {
            aligned: pairs.len(),
            required: options.min_samples,
            measured: measured.len(),
            unmatched,
            excluded,
            exclude_flags: options.exclude_flags,
        });
    }

    // The compared span: kept windows from the first to the last aligned one.
    let (lo, hi) = pairs
        .iter()
        .fold((usize::MAX, 0), |(a, b), &(_, r)| (a.min(r), b.max(r)));
    let span: Vec<usize> = (lo..=hi).filter(|&r| kept(order[r])).collect();
    let mut durations: Vec<i64> = span
        .iter()
        .map(|&r| predicted[order[r]].window.duration.to_nanos())
        .collect();
    durations.sort_unstable();
    let step_ns = durations[durations.len() / 2];
    let window = step_ns as f64 * 1e-9;
    let secs = |ns: i64| (ns - start_ns) as f64 * 1e-9;
    // Grid cell of a window on the uniform grid of step `step_ns` from the first aligned one.
    let cell = |r: usize| ((starts[r] - starts[lo]) as f64 / step_ns as f64).round() as usize;
    let cells = cell(hi) + 1;
    let max_shift = (options.max_lag / window + 1e-9).floor() as usize;

    let mut traces = Traces {
        predicted_time: span
            .iter()
            .map(|&r| secs(starts[r]) + 0.5 * predicted[order[r]].window.duration.as_secs_f64())
            .collect(),
        measured_time: pairs.iter().map(|&(i, _)| secs(stamps[i])).collect(),
        bearings: Vec::new(),
    };
    let bearings = Bearing::all(planets);
    let mut raws: Vec<(BearingStatus, usize, Option<Raw>, Option<Lag>)> = Vec::new();
    for &b in &bearings {
        let trace = Trace {
            predicted: span
                .iter()
                .map(|&r| b.value(&predicted[order[r]]))
                .collect(),
            measured: pairs.iter().map(|&(i, _)| b.value(&measured[i])).collect(),
            residual: pairs
                .iter()
                .map(|&(i, r)| b.value(&measured[i]) - b.value(&predicted[order[r]]))
                .collect(),
        };
        let samples: Vec<(i64, f64, f64)> = pairs
            .iter()
            .map(|&(i, r)| {
                (
                    stamps[i],
                    b.value(&predicted[order[r]]),
                    b.value(&measured[i]),
                )
            })
            .filter(|(_, p, m)| p.is_finite() && m.is_finite())
            .collect();
        let any_measured = trace.measured.iter().any(|m| m.is_finite());
        traces.bearings.push(trace);
        if !any_measured {
            raws.push((BearingStatus::NotMeasured, samples.len(), None, None));
            continue;
        }
        if samples.len() < options.min_samples {
            raws.push((BearingStatus::TooFewSamples, samples.len(), None, None));
            continue;
        }
        // The lag: both series on the window grid, a cell's measured value the mean of the
        // measurements in its window.
        let mut grid_p = vec![f64::NAN; cells];
        let mut grid_m = vec![(0.0, 0usize); cells];
        for &r in &span {
            grid_p[cell(r)] = b.value(&predicted[order[r]]);
        }
        for &(i, r) in &pairs {
            let (p, m) = (b.value(&predicted[order[r]]), b.value(&measured[i]));
            if p.is_finite() && m.is_finite() {
                let c = &mut grid_m[cell(r)];
                c.0 += m;
                c.1 += 1;
            }
        }
        let grid_m: Vec<f64> = grid_m
            .iter()
            .map(|&(s, n)| if n > 0 { s / n as f64 } else { f64::NAN })
            .collect();
        let lag = (max_shift > 0)
            .then(|| lag_by_cross_correlation(&grid_p, &grid_m, max_shift, options.min_samples))
            .flatten()
            .map(|(shift, correlation, at_search_limit)| Lag {
                seconds: shift * window,
                windows: shift,
                correlation,
                at_search_limit,
            });
        raws.push((
            BearingStatus::Measured,
            samples.len(),
            Some(raw_stats(&samples)),
            lag,
        ));
    }

    // Normalisers: planets and load sharing by their own mean measured value; sun and carrier
    // by a planet load (see `CompareOptions::reference_load`).
    let planet_means = |f: fn(&Raw) -> f64| {
        let v: Vec<f64> = bearings
            .iter()
            .zip(&raws)
            .filter(|(b, _)| matches!(b, Bearing::Planet(_)))
            .filter_map(|(_, (_, _, raw, _))| raw.as_ref().map(f))
            .collect();
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    };
    let mean_predicted_planet = || {
        let n = (pairs.len() * planets).max(1) as f64;
        pairs
            .iter()
            .flat_map(|&(_, r)| predicted[order[r]].planets.iter())
            .map(|p| p.mean_magnitude)
            .filter(|v| v.is_finite())
            .sum::<f64>()
            / n
    };
    let central = if options.reference_load > 0.0 {
        (options.reference_load, Normalizer::ReferenceLoad)
    } else if let Some(m) = planet_means(|r| r.mean_measured) {
        (m, Normalizer::MeanMeasuredPlanetLoad)
    } else {
        (mean_predicted_planet(), Normalizer::MeanPredictedPlanetLoad)
    };
    let entries = bearings
        .iter()
        .zip(raws)
        .map(|(&b, (status, samples, raw, lag))| {
            let metrics = raw.map(|raw| {
                let (value, normalized_by) = match b {
                    Bearing::Sun | Bearing::Carrier => central,
                    _ => (raw.mean_measured, Normalizer::OwnMeanMeasured),
                };
                // Forces floored at 1 N as in twin::residuals; load sharing at 1e-6.
                let floor = if b.unit() == "N" { 1.0 } else { 1e-6 };
                let normalizer = value.max(floor);
                Metrics {
                    mean_predicted: raw.mean_predicted,
                    mean_measured: raw.mean_measured,
                    mean_error: raw.mean_error,
                    rmse: raw.rmse,
                    normalizer,
                    normalized_by,
                    normalized_rmse: raw.rmse / normalizer,
                    peak_error: PeakError {
                        value: raw.peak.0,
                        time: secs(raw.peak.1),
                        stamp_ns: raw.peak.1,
                    },
                    correlation: raw.correlation,
                    lag,
                }
            });
            BearingComparison {
                bearing: b,
                name: b.name(),
                unit: b.unit(),
                status,
                samples,
                metrics,
            }
        })
        .collect();
    Ok(Comparison {
        start_ns,
        predicted_range,
        measured_range,
        window,
        planets,
        predicted_windows: predicted.len(),
        excluded_windows,
        measured_samples: measured.len(),
        aligned_samples: pairs.len(),
        excluded_samples: excluded,
        unmatched_samples: unmatched,
        options: *options,
        bearings: entries,
        traces,
    })
}
