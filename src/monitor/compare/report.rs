//! The outputs of a comparison: the printed table, `report.md`, `report.json` and the overlay
//! plots (predicted vs measured, residual, load sharing), each SVG + PNG from `crate::plot`.

use super::{
    Bearing, BearingComparison, BearingStatus, CompareError, CompareReport, Comparison, Normalizer,
    Trace,
};
use crate::plot::{Chart, Figure, PALETTE, Series, paper};
use std::fmt::Write as _;
use std::path::Path;

/// The plot files' stems, in the order they are written.
pub const PLOTS: [&str; 3] = ["bearing_loads", "residuals", "load_sharing"];

/// What a bearing's row says about the thresholds.
fn check_word(report: &CompareReport, b: &BearingComparison) -> &'static str {
    match b.status {
        BearingStatus::NotMeasured => "not measured",
        BearingStatus::TooFewSamples => "too few samples",
        BearingStatus::Measured => {
            let id = b.bearing.id();
            if report.verdict.breaches.iter().any(|x| x.bearing == id) {
                "BREACH"
            } else {
                "ok"
            }
        }
    }
}

/// A value in its bearing's unit: forces to 0.1 N, load sharing to 1e-4.
fn value(b: Bearing, v: f64) -> String {
    match b {
        Bearing::LoadSharing(_) => format!("{v:.4}"),
        _ => format!("{v:.1}"),
    }
}

fn normalizer_text(n: Normalizer) -> &'static str {
    match n {
        Normalizer::OwnMeanMeasured => "own mean measured",
        Normalizer::MeanMeasuredPlanetLoad => "mean measured planet load",
        Normalizer::MeanPredictedPlanetLoad => "mean predicted planet load",
        Normalizer::ReferenceLoad => "reference load",
    }
}

/// The cells of one bearing's row: name, status, n, mean predicted, mean measured, mean
/// error, RMSE, normalised RMSE, peak error, its time, correlation, lag, check.
fn row(report: &CompareReport, b: &BearingComparison) -> Vec<String> {
    let check = check_word(report, b).to_string();
    let unit = b.unit;
    let Some(m) = &b.metrics else {
        let mut cells = vec![format!("{} [{unit}]", b.name), b.samples.to_string()];
        cells.extend(std::iter::repeat_n("–".to_string(), 10));
        cells.push(check);
        return cells;
    };
    let lag = match m.lag {
        Some(l) => format!(
            "{:+.2}{}",
            l.seconds * 1e3,
            if l.at_search_limit { " (limit)" } else { "" }
        ),
        None => "undefined".into(),
    };
    vec![
        format!("{} [{unit}]", b.name),
        b.samples.to_string(),
        value(b.bearing, m.mean_predicted),
        value(b.bearing, m.mean_measured),
        value(b.bearing, m.mean_error),
        value(b.bearing, m.rmse),
        format!("{:.4}", m.normalized_rmse),
        value(b.bearing, m.peak_error.value),
        format!("{:.4}", m.peak_error.time),
        m.correlation
            .map_or("undefined".into(), |r| format!("{r:.4}")),
        lag,
        format!("{:.4}", m.lag.map_or(f64::NAN, |l| l.correlation)),
        check,
    ]
}

const HEADER: [&str; 13] = [
    "bearing",
    "n",
    "mean pred.",
    "mean meas.",
    "mean err.",
    "RMSE",
    "nRMSE",
    "peak err.",
    "at t [s]",
    "corr.",
    "lag [ms]",
    "lag corr.",
    "check",
];

fn summary_lines(report: &CompareReport) -> Vec<String> {
    let c = &report.comparison;
    vec![
        format!("predicted: {}", report.predicted_source),
        format!("measured:  {}", report.measured_source),
        format!(
            "{} planets; {} predicted windows {} ({} left out for their flags, median window {:.3} ms); {} measured messages {}: {} aligned, {} in left-out windows, {} outside every window",
            c.planets,
            c.predicted_windows,
            c.predicted_range,
            c.excluded_windows,
            c.window * 1e3,
            c.measured_samples,
            c.measured_range,
            c.aligned_samples,
            c.excluded_samples,
            c.unmatched_samples
        ),
        format!(
            "times after {} s; lag > 0: measured lags predicted (searched ±{} s)",
            super::stamp_text(c.start_ns),
            c.options.max_lag
        ),
    ]
}

/// The verdict when no threshold could be checked (exit 4, docs/compare.md).
const NOTHING_JUDGED: &str = "verdict: NOTHING JUDGED, no threshold could be checked (no bearing has enough aligned samples where both series are finite); not a pass";

fn verdict_lines(report: &CompareReport) -> Vec<String> {
    let v = &report.verdict;
    let mut lines = Vec::new();
    if v.passed {
        lines.push(format!(
            "verdict: PASS, every threshold holds ({} checks)",
            v.judged
        ));
    } else if v.judged == 0 {
        lines.push(NOTHING_JUDGED.to_string());
    } else {
        lines.push(format!(
            "verdict: FAIL, {} threshold{} breached:",
            v.breaches.len(),
            if v.breaches.len() == 1 { "" } else { "s" }
        ));
        lines.extend(v.breaches.iter().map(|b| format!("  {b}")));
    }
    lines.extend(v.not_judged.iter().map(|n| format!("  not judged: {n}")));
    lines
}

fn threshold_rows(report: &CompareReport) -> Vec<[String; 3]> {
    let t = &report.thresholds;
    let opt = |v: Option<f64>, unit: &str| v.map_or("not checked".into(), |v| format!("{v}{unit}"));
    vec![
        [
            "planet_nrmse".into(),
            t.planet_nrmse.to_string(),
            "planet bearings: RMSE / own mean measured load, max".into(),
        ],
        [
            "sun_nrmse".into(),
            t.sun_nrmse.to_string(),
            "sun bearing: RMSE / mean planet load, max".into(),
        ],
        [
            "carrier_nrmse".into(),
            t.carrier_nrmse.to_string(),
            "carrier bearing: RMSE / mean planet load, max".into(),
        ],
        [
            "load_sharing_rmse".into(),
            t.load_sharing_rmse.to_string(),
            "planet load sharing: RMSE (absolute), max".into(),
        ],
        [
            "min_correlation".into(),
            opt(t.min_correlation, ""),
            "planet bearings and load sharing: Pearson correlation, min".into(),
        ],
        [
            "max_abs_lag".into(),
            opt(t.max_abs_lag, " s"),
            "planet bearings and load sharing: absolute lag, max".into(),
        ],
    ]
}

/// The table `gearbox-twin compare` prints: summary, one row per bearing, verdict.
pub fn text_table(report: &CompareReport) -> String {
    let rows: Vec<Vec<String>> = report
        .comparison
        .bearings
        .iter()
        .map(|b| row(report, b))
        .collect();
    let mut widths: Vec<usize> = HEADER.iter().map(|h| h.chars().count()).collect();
    for r in &rows {
        for (w, cell) in widths.iter_mut().zip(r) {
            *w = (*w).max(cell.chars().count());
        }
    }
    let line = |cells: &[String]| {
        let mut s = String::new();
        for (k, (cell, w)) in cells.iter().zip(&widths).enumerate() {
            let pad = w - cell.chars().count();
            if k == 0 {
                s.push_str(cell);
                s.push_str(&" ".repeat(pad));
            } else {
                s.push_str("  ");
                s.push_str(&" ".repeat(pad));
                s.push_str(cell);
            }
        }
        s.trim_end().to_string()
    };
    let mut out = String::new();
    for l in summary_lines(report) {
        let _ = writeln!(out, "{l}");
    }
    let header: Vec<String> = HEADER.iter().map(|h| h.to_string()).collect();
    let _ = writeln!(out, "{}", line(&header));
    for r in &rows {
        let _ = writeln!(out, "{}", line(r));
    }
    for l in verdict_lines(report) {
        let _ = writeln!(out, "{l}");
    }
    out
}

/// report.md: summary, verdict, thresholds, the metrics table and the plots.
pub fn markdown(report: &CompareReport) -> String {
    let c = &report.comparison;
    let mut md = String::new();
    let _ = writeln!(md, "# Predicted vs measured bearing loads\n");
    let verdict = if report.verdict.passed {
        format!(
            "**PASS**: every threshold holds ({} checks).",
            report.verdict.judged
        )
    } else if report.verdict.judged == 0 {
        format!("**{NOTHING_JUDGED}**")
    } else {
        format!(
            "**FAIL**: {} threshold(s) breached.",
            report.verdict.breaches.len()
        )
    };
    let _ = writeln!(md, "Verdict: {verdict}\n");
    for b in &report.verdict.breaches {
        let _ = writeln!(md, "- {b}");
    }
    for n in &report.verdict.not_judged {
        let _ = writeln!(md, "- not judged: {n}");
    }
    if !report.verdict.breaches.is_empty() || !report.verdict.not_judged.is_empty() {
        md.push('\n');
    }
    let _ = writeln!(md, "| | |\n|---|---|");
    let _ = writeln!(md, "| predicted | {} |", report.predicted_source);
    let _ = writeln!(md, "| measured | {} |", report.measured_source);
    let _ = writeln!(
        md,
        "| predicted windows | {} over {}, {} left out for their flags (`exclude_flags` = {:#x}), median window {:.3} ms |",
        c.predicted_windows,
        c.predicted_range,
        c.excluded_windows,
        c.options.exclude_flags,
        c.window * 1e3
    );
    let _ = writeln!(
        md,
        "| measured messages | {} over {}: {} aligned, {} in left-out windows, {} outside every window |",
        c.measured_samples,
        c.measured_range,
        c.aligned_samples,
        c.excluded_samples,
        c.unmatched_samples
    );
    let _ = writeln!(
        md,
        "| alignment | a measurement belongs to the predicted window whose span [stamp, stamp + duration) contains its stamp |"
    );
    let _ = writeln!(
        md,
        "| time origin | {} s (start of the first predicted window) |",
        super::stamp_text(c.start_ns)
    );
    let _ = writeln!(
        md,
        "| lag | positive = measured lags predicted; cross-correlation maximum within ±{} s, parabolic interpolation between windows |\n",
        c.options.max_lag
    );

    let _ = writeln!(md, "## Thresholds\n");
    let _ = writeln!(md, "| threshold | limit | checks |\n|---|---|---|");
    for [name, limit, what] in threshold_rows(report) {
        let _ = writeln!(md, "| `{name}` | {limit} | {what} |");
    }
    md.push('\n');

    let _ = writeln!(md, "## Metrics per bearing\n");
    let _ = writeln!(
        md,
        "Errors are measured − predicted, in the bearing's unit (N; load sharing dimensionless). \
         nRMSE divides the RMSE by the normaliser shown; times are after the time origin.\n"
    );
    let header = [
        "bearing",
        "n",
        "mean predicted",
        "mean measured",
        "mean error",
        "RMSE",
        "nRMSE",
        "normalised by",
        "peak error",
        "at t [s]",
        "correlation",
        "lag [ms]",
        "check",
    ];
    let _ = writeln!(md, "| {} |", header.join(" | "));
    let _ = writeln!(md, "|{}", "---|".repeat(header.len()));
    for b in &c.bearings {
        let mut cells = row(report, b);
        // The markdown table names the normaliser (with its value) instead of the lag's
        // correlation at its peak.
        cells.remove(11);
        let by = b.metrics.map_or("–".to_string(), |m| {
            format!(
                "{} ({})",
                normalizer_text(m.normalized_by),
                value(b.bearing, m.normalizer)
            )
        });
        cells.insert(7, by);
        if cells[12] == "BREACH" {
            cells[12] = "**BREACH**".into();
        }
        let _ = writeln!(md, "| {} |", cells.join(" | "));
    }
    md.push('\n');

    let plots: Vec<&str> = PLOTS
        .iter()
        .copied()
        .filter(|p| report.files.iter().any(|f| f == &format!("{p}.png")))
        .collect();
    if !plots.is_empty() {
        let _ = writeln!(md, "## Plots\n");
        for p in plots {
            let caption = match p {
                "bearing_loads" => "Mean bearing load, predicted and measured, against time",
                "residuals" => "Residual (measured − predicted) mean bearing load against time",
                _ => {
                    "Planet load sharing, predicted (solid) and measured (dashed), and its residual"
                }
            };
            let _ = writeln!(md, "![{caption}]({p}.png)\n\n{caption} ([SVG]({p}.svg)).\n");
        }
    }
    for w in &report.warnings {
        let _ = writeln!(md, "Warning: {w}\n");
    }
    md
}

/// The panels' height [px] and the figure's width.
const PANEL_HEIGHT: u32 = 230;
const WIDTH: u32 = 1100;

fn figure_height(panels: usize) -> u32 {
    (60 + PANEL_HEIGHT * panels as u32).clamp(300, 8000)
}

fn title_of(b: &BearingComparison) -> String {
    let mut name = b.name.clone();
    if let Some(first) = name.get_mut(0..1) {
        first.make_ascii_uppercase();
    }
    match b.status {
        BearingStatus::NotMeasured => format!("{name} (not measured)"),
        _ => name,
    }
}

/// Predicted vs measured mean load of the sun, carrier and planet bearings.
fn loads_figure(c: &Comparison) -> Figure {
    let t = &c.traces;
    let panels = c
        .bearings
        .iter()
        .zip(&t.bearings)
        .filter(|(b, _)| b.unit == "N")
        .map(|(b, tr)| {
            Chart::new(title_of(b), paper::TIME_LABEL, "Mean load [N]")
                .with(
                    Series::line("predicted", &t.predicted_time, &tr.predicted).colour(PALETTE[0]),
                )
                .with(
                    Series::line("measured", &t.measured_time, &tr.measured)
                        .colour(PALETTE[1])
                        .width(1.2),
                )
        })
        .collect::<Vec<_>>();
    let n = panels.len();
    Figure::stacked("Bearing loads: predicted vs measured", panels)
        .with_size(WIDTH, figure_height(n))
}

fn measured(b: &BearingComparison) -> bool {
    b.status != BearingStatus::NotMeasured
}

/// measured − predicted of the measured force bearings; `None` if none is measured.
fn residuals_figure(c: &Comparison) -> Option<Figure> {
    let t = &c.traces;
    let panels: Vec<Chart> = c
        .bearings
        .iter()
        .zip(&t.bearings)
        .filter(|(b, _)| b.unit == "N" && measured(b))
        .map(|(b, tr)| {
            Chart::new(title_of(b), paper::TIME_LABEL, "Residual [N]").with(
                Series::line("measured − predicted", &t.measured_time, &tr.residual)
                    .colour(PALETTE[3]),
            )
        })
        .collect();
    if panels.is_empty() {
        return None;
    }
    let n = panels.len();
    Some(
        Figure::stacked("Residual bearing loads (measured − predicted)", panels)
            .with_size(WIDTH, figure_height(n)),
    )
}

/// Load sharing of each planet, predicted solid and measured dashed in the planet's colour,
/// and (when measured) the residual.
fn load_sharing_figure(c: &Comparison) -> Figure {
    let t = &c.traces;
    let sharing: Vec<(&BearingComparison, &Trace)> = c
        .bearings
        .iter()
        .zip(&t.bearings)
        .filter(|(b, _)| matches!(b.bearing, Bearing::LoadSharing(_)))
        .collect();
    let mut overlay = Chart::new(
        "(a) Load sharing, predicted (solid) and measured (dashed)",
        paper::TIME_LABEL,
        paper::LOAD_SHARING_LABEL,
    );
    let mut residual = Chart::new(
        "(b) Load sharing residual (measured − predicted)",
        paper::TIME_LABEL,
        "Residual [-]",
    );
    for (k, (b, tr)) in sharing.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        let Bearing::LoadSharing(n) = b.bearing else {
            continue;
        };
        overlay.push(
            Series::line(
                format!("planet {n} predicted"),
                &t.predicted_time,
                &tr.predicted,
            )
            .colour(colour),
        );
        if measured(b) {
            overlay.push(
                Series::line(
                    format!("planet {n} measured"),
                    &t.measured_time,
                    &tr.measured,
                )
                .colour(colour)
                .dashed(),
            );
            residual.push(
                Series::line(format!("planet {n}"), &t.measured_time, &tr.residual).colour(colour),
            );
        }
    }
    let mut panels = vec![overlay];
    if !residual.series.is_empty() {
        panels.push(residual);
    }
    let n = panels.len();
    Figure::stacked("Planet load sharing: predicted vs measured", panels)
        .with_size(WIDTH, figure_height(n).max(500))
}

/// Writes the plots, `report.md` and `report.json` into `out` (created if missing), listing
/// them in `report.files`.
pub fn write_all(report: &mut CompareReport, out: &Path) -> Result<(), CompareError> {
    std::fs::create_dir_all(out).map_err(|source| CompareError::Write {
        path: out.to_path_buf(),
        source,
    })?;
    let c = &report.comparison;
    let figures = [
        ("bearing_loads", Some(loads_figure(c))),
        ("residuals", residuals_figure(c)),
        ("load_sharing", Some(load_sharing_figure(c))),
    ];
    let mut files = Vec::new();
    let mut warnings = Vec::new();
    for (stem, figure) in figures {
        let Some(figure) = figure else {
            continue;
        };
        let written = figure
            .write(&out.join(stem))
            .map_err(|source| CompareError::Plot {
                figure: stem,
                source,
            })?;
        if let Err(why) = written.png_text {
            let w = format!("PNG plots drawn without text: {why}");
            if !warnings.contains(&w) {
                warnings.push(w);
            }
        }
        files.push(format!("{stem}.svg"));
        files.push(format!("{stem}.png"));
    }
    files.push("report.md".into());
    files.push("report.json".into());
    report.files = files;
    report.warnings.extend(warnings);
    let write = |name: &str, text: &str| {
        let path = out.join(name);
        std::fs::write(&path, text).map_err(|source| CompareError::Write { path, source })
    };
    write("report.md", &markdown(report))?;
    let json = serde_json::to_string_pretty(report).map_err(|e| CompareError::Write {
        path: out.join("report.json"),
        source: std::io::Error::other(e),
    })?;
    write("report.json", &(json + "\n"))
}
