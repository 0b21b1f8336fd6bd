//! `identify`'s plots: per measured bearing, its window-mean force components against time,
//! measured, predicted before (the model without errors) and after (the model at the
//! estimate), with the plot module's figures (crates/plot: SVG and PNG of one drawing).

use super::Identification;
use super::data::Channel;
use crate::plot::{Chart, Figure, PALETTE, Rgb, Series};
use std::path::Path;

/// A measured bearing's plot: (file stem, title, its channels with their indices).
type BearingPlot = (String, String, Vec<(usize, Channel)>);

/// The bearings of `channels`, in order, each with its channels.
fn bearings(channels: &[Channel]) -> Vec<BearingPlot> {
    let mut out: Vec<BearingPlot> = Vec::new();
    for (k, ch) in channels.iter().enumerate() {
        let (stem, title) = match *ch {
            Channel::Planet(i, _) => (
                format!("fit_planet{}", i + 1),
                format!(
                    "planet {} bearing (radial / tangential along its pin)",
                    i + 1
                ),
            ),
            Channel::Sun(_) => ("fit_sun".into(), "sun bearing (frame gearbox)".into()),
            Channel::Carrier(_) => (
                "fit_carrier".into(),
                "carrier bearing (frame gearbox)".into(),
            ),
        };
        match out.iter_mut().find(|b| b.0 == stem) {
            Some(b) => b.2.push((k, *ch)),
            None => out.push((stem, title, vec![(k, *ch)])),
        }
    }
    out
}

/// The component's name in words.
fn component(ch: Channel) -> &'static str {
    match ch {
        Channel::Planet(_, 0) => "radial force",
        Channel::Planet(..) => "tangential force",
        Channel::Sun(0) | Channel::Carrier(0) => "force x",
        _ => "force y",
    }
}

/// Writes one figure per measured bearing into `dir` (`fit_planet1.svg` / `.png`, …,
/// `fit_sun`, `fit_carrier`); returns the file names, and a note when the PNGs have no text (no
/// font). Nothing when the identification kept no series (the live estimate).
pub fn write(
    id: &Identification,
    namespace: &str,
    dir: &Path,
) -> Result<(Vec<String>, Option<String>), crate::plot::PlotError> {
    let Some(s) = &id.series else {
        return Ok((Vec::new(), None));
    };
    let Some(&t0) = s.stamps.first() else {
        return Ok((Vec::new(), None));
    };
    let t: Vec<f64> = s.stamps.iter().map(|x| (x - t0) as f64 * 1e-9).collect();
    let font = crate::plot::Font::system();
    let mut files = Vec::new();
    let grey = Rgb(150, 150, 150);
    for (stem, title, chans) in bearings(&s.channels) {
        let panels: Vec<Chart> = chans
            .iter()
            .map(|&(k, ch)| {
                Chart::new(
                    format!("{} `{}`", component(ch), ch.field()),
                    "Time from the first analysed window [s]",
                    "Window-mean force [N]",
                )
                .with(Series::line("measured", &t, s.measured[k].as_slice()).colour(grey))
                .with(
                    Series::line("before: model without errors", &t, s.nominal[k].as_slice())
                        .colour(PALETTE[0])
                        .width(2.0)
                        .dashed(),
                )
                .with(
                    Series::line("after: model at the estimate", &t, s.fitted[k].as_slice())
                        .colour(PALETTE[1])
                        .width(2.0),
                )
            })
            .collect();
        let fig = Figure::stacked(
            format!(
                "identify{}: {title}, measured against predicted (χ² {:.0} before, {:.0} after)",
                if namespace == "/" || namespace.is_empty() {
                    String::new()
                } else {
                    format!(" {namespace}")
                },
                id.solution.chi2_nominal,
                id.solution.chi2
            ),
            panels,
        );
        fig.write_with_font(&dir.join(&stem), font.as_ref().ok())?;
        files.push(format!("{stem}.svg"));
        files.push(format!("{stem}.png"));
    }
    let note = font
        .err()
        .map(|e| format!("the PNG plots have no text: {e}"));
    Ok((files, note))
}
