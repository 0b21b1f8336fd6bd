//! The study's figures in the style of the paper's (Figs 2–8, 11–13, 16–17: bearing forces and
//! load sharing against tooth-mesh cycles, the locus of planet 1's centre; Figs 9, 10, 14, 15,
//! 18, 19: trends of the maximum bearing forces, overload sharing and critical stresses against
//! the error size with 4 planets, normalised by the normal case, and across the error kinds at
//! 25 µm with 3 planets).

use super::{CaseResult, ErrorKind, StudyResults};
use crate::plot::paper::{self, Locus, TimeAxis};
use crate::plot::{Chart, Figure, PlotError, Series};
use std::path::Path;

/// The paper's case figures: (file stem, planets, error kind, caption).
const CASE_FIGURES: [(&str, usize, ErrorKind, &str); 12] = [
    (
        "fig02_normal_4p_planets",
        4,
        ErrorKind::Normal,
        "Fig. 2: planet bearing forces and planet 1's locus, normal, 4 planets",
    ),
    (
        "fig03_normal_4p",
        4,
        ErrorKind::Normal,
        "Fig. 3: sun and carrier bearing forces and load sharing, normal, 4 planets",
    ),
    (
        "fig04_normal_3p_planets",
        3,
        ErrorKind::Normal,
        "Fig. 4: planet bearing forces, normal, 3 planets",
    ),
    (
        "fig05_sun_position_4p",
        4,
        ErrorKind::SunPosition,
        "Fig. 5: sun position error 25 µm, 4 planets",
    ),
    (
        "fig06_sun_position_3p",
        3,
        ErrorKind::SunPosition,
        "Fig. 6: sun position error 25 µm, 3 planets",
    ),
    (
        "fig07_planet_tangential_4p",
        4,
        ErrorKind::PlanetTangential,
        "Fig. 7: planet 1 tangential position error 25 µm, 4 planets",
    ),
    (
        "fig08_planet_tangential_3p",
        3,
        ErrorKind::PlanetTangential,
        "Fig. 8: planet 1 tangential position error 25 µm, 3 planets",
    ),
    (
        "fig11_sun_runout_4p",
        4,
        ErrorKind::SunRunout,
        "Fig. 11: sun runout 25 µm, 4 planets",
    ),
    (
        "fig12_planet_runout_4p",
        4,
        ErrorKind::PlanetRunout,
        "Fig. 12: planet 1 runout 25 µm, 4 planets",
    ),
    (
        "fig13_planet_runout_3p",
        3,
        ErrorKind::PlanetRunout,
        "Fig. 13: planet 1 runout 25 µm, 3 planets",
    ),
    (
        "fig16_sun_thickness_4p",
        4,
        ErrorKind::SunThickness,
        "Fig. 16: sun thickness error 25 µm (a quarter of the teeth), 4 planets",
    ),
    (
        "fig17_planet_thickness_4p",
        4,
        ErrorKind::PlanetThickness,
        "Fig. 17: planet 1 thickness error 25 µm, 4 planets",
    ),
];

/// Figure size: small PNGs for the docs.
const SIZE: (u32, u32) = (1000, 620);

fn case_figure(stem: &str, r: &CaseResult, caption: &str) -> Figure {
    let s = &r.series;
    let x = paper::mesh_cycles(&s.time, s.mesh_frequency);
    let names: Vec<String> = (1..=s.planets.len())
        .map(|i| format!("planet {i}"))
        .collect();
    // A zoom of the last few mesh cycles beside each time panel (a whole run is a solid band).
    let zoom = paper::zoom_window(&x);
    if stem.ends_with("_planets") {
        let forces: Vec<(&str, &[f64])> = names
            .iter()
            .zip(&s.planets)
            .map(|(n, v)| (n.as_str(), v.as_slice()))
            .collect();
        let (lx, ly): (Vec<f64>, Vec<f64>) = s.planet1_locus.iter().map(|p| (p[0], p[1])).unzip();
        let fig = paper::planet_forces_and_locus_figure(
            caption,
            &x,
            &forces,
            Locus {
                name: "planet 1",
                axes: ["Radial (carrier frame)", "Tangential (carrier frame)"],
                x: &lx,
                y: &ly,
            },
        );
        return match zoom {
            Some(w) => paper::with_zoom(fig, w).with_size(1800, 600),
            None => fig,
        };
    }
    let sharing: Vec<(&str, &[f64])> = names
        .iter()
        .zip(&s.load_sharing)
        .map(|(n, v)| (n.as_str(), v.as_slice()))
        .collect();
    let fig = paper::bearings_and_load_sharing_figure(
        caption,
        TimeAxis::MeshCycles(&x),
        &s.sun,
        &s.carrier,
        &sharing,
    );
    match zoom {
        Some(w) => paper::with_zoom(fig, w).with_size(SIZE.0 + 500, SIZE.1 + 280),
        None => fig.with_size(SIZE.0, SIZE.1 + 280),
    }
}

/// Trend figures (4 planets): for each error family, one panel per error kind with the maximum
/// sun, carrier and planet bearing force, the overload sharing and the maximum and minimum
/// critical stress at 0, 25 and 50 µm, each divided by its normal value.
fn trend_figures(s: &StudyResults) -> Vec<(String, Figure, String)> {
    let Some(normal) = s.normal(4) else {
        return vec![];
    };
    let mut out = Vec::new();
    for (family, fig) in [
        ("position", "fig09"),
        ("runout", "fig14"),
        ("thickness", "fig18"),
    ] {
        let mut panels = Vec::new();
        for kind in ErrorKind::ERRORS.iter().filter(|k| k.family() == family) {
            let runs: Vec<&CaseResult> = [25e-6, 50e-6]
                .iter()
                .filter_map(|&e| s.get(4, *kind, e))
                .collect();
            if runs.len() < 2 {
                continue;
            }
            // Error sizes in µm (the cases' 0, 25 and 50 µm).
            let sizes = [0.0, 25.0, 50.0];
            let all = [normal, runs[0], runs[1]];
            let q = |f: &dyn Fn(&CaseResult) -> f64| -> Vec<f64> {
                let base = f(normal);
                all.iter().map(|r| f(r) / base).collect()
            };
            let sun = q(&|r| r.metrics.sun.max);
            let carrier = q(&|r| r.metrics.carrier.max);
            let planet = q(&|r| r.metrics.planets.iter().map(|p| p.max).fold(0.0, f64::max));
            let overload = q(&|r| r.metrics.overload_sharing);
            let smax = q(&|r| r.metrics.max_critical_stress);
            let smin = q(&|r| r.metrics.min_critical_stress);
            let chart = paper::trend_figure(
                kind.label(),
                "Error size [µm]",
                "Relative to normal [-]",
                &sizes,
                &[
                    ("max sun force", &sun),
                    ("max carrier force", &carrier),
                    ("max planet force", &planet),
                    ("overload sharing", &overload),
                    ("max critical stress", &smax),
                    ("min critical stress", &smin),
                ],
            );
            panels.extend(chart.panels);
        }
        if !panels.is_empty() {
            let caption = format!(
                "Trends with the {family} errors, 4 planets (normalised by the normal case)"
            );
            out.push((
                format!("{fig}_{family}_trends_4p"),
                {
                    // Two panels a row: the legends need the width.
                    let rows = panels.len().div_ceil(2) as u32;
                    let mut figure =
                        Figure::row(caption.clone(), panels).with_size(1400, 80 + 460 * rows);
                    figure.columns = 2;
                    figure
                },
                caption,
            ));
        }
    }
    out
}

/// Trend figures with 3 planets (Figs 10, 15, 19: the paper ran them at 25 µm only): for each
/// error family, the maximum bearing forces, overload sharing and critical stresses of each
/// error kind. Normalised as the paper does with 3 planets: sun and carrier forces by the sun
/// position error case (they vanish in the normal case), the rest by the normal case.
fn trend_figures_3p(s: &StudyResults) -> Vec<(String, Figure, String)> {
    let (Some(normal), Some(sun_error)) = (s.normal(3), s.get(3, ErrorKind::SunPosition, 25e-6))
    else {
        return vec![];
    };
    let mut out = Vec::new();
    for (family, fig) in [
        ("position", "fig10"),
        ("runout", "fig15"),
        ("thickness", "fig19"),
    ] {
        let runs: Vec<(ErrorKind, &CaseResult)> = ErrorKind::ERRORS
            .iter()
            .filter(|k| k.family() == family)
            .filter_map(|&k| s.get(3, k, 25e-6).map(|r| (k, r)))
            .collect();
        if runs.is_empty() {
            continue;
        }
        let x: Vec<f64> = (0..runs.len()).map(|k| k as f64).collect();
        let q = |base: &CaseResult, f: &dyn Fn(&CaseResult) -> f64| -> Vec<f64> {
            runs.iter().map(|(_, r)| f(r) / f(base)).collect()
        };
        let sun = q(sun_error, &|r| r.metrics.sun.max);
        let carrier = q(sun_error, &|r| r.metrics.carrier.max);
        let planet = q(normal, &|r| {
            r.metrics.planets.iter().map(|p| p.max).fold(0.0, f64::max)
        });
        let overload = q(normal, &|r| r.metrics.overload_sharing);
        let smax = q(normal, &|r| r.metrics.max_critical_stress);
        let smin = q(normal, &|r| r.metrics.min_critical_stress);
        let names: Vec<&str> = runs.iter().map(|(k, _)| k.label()).collect();
        let mut chart = Chart::new(
            format!("{family} errors of 25 µm, 3 planets"),
            "Error",
            "Relative [-]",
        )
        .x_categories(&names);
        for (name, y) in [
            ("max sun force / sun position case", &sun),
            ("max carrier force / sun position case", &carrier),
            ("max planet force / normal", &planet),
            ("overload sharing / normal", &overload),
            ("max critical stress / normal", &smax),
            ("min critical stress / normal", &smin),
        ] {
            chart.push(Series::line_markers(name, &x, y));
        }
        let caption = format!(
            "Trends with the {family} errors, 3 planets, 25 µm (sun and carrier forces normalised by the sun position error case, the rest by the normal case)"
        );
        out.push((
            format!("{fig}_{family}_trends_3p"),
            Figure::single(chart).with_size(1400, 620),
            caption,
        ));
    }
    out
}

/// (PNG file name, caption) of each figure written, and a warning when the PNGs lack text.
pub type Written = (Vec<(String, String)>, Option<String>);

/// Writes every figure as `DIR/<stem>.svg` and `.png`; returns (PNG file name, caption) for the
/// report and a warning if the PNGs were drawn without a font.
pub fn write_all(s: &StudyResults, dir: &Path) -> Result<Written, PlotError> {
    let mut written = Vec::new();
    let mut warning = None;
    let mut figures: Vec<(String, Figure, String)> = Vec::new();
    for (stem, planets, kind, caption) in CASE_FIGURES {
        let size = if kind == ErrorKind::Normal {
            0.0
        } else {
            25e-6
        };
        if let Some(r) = s.get(planets, kind, size) {
            figures.push((
                stem.to_string(),
                case_figure(stem, r, caption),
                caption.to_string(),
            ));
        }
    }
    figures.extend(trend_figures(s));
    figures.extend(trend_figures_3p(s));
    for (stem, figure, caption) in figures {
        let w = figure.write(&dir.join(&stem))?;
        if let Err(why) = w.png_text {
            warning = Some(format!("PNG figures drawn without text: {why}"));
        }
        written.push((format!("{stem}.png"), caption));
    }
    Ok((written, warning))
}
