//! Figure → a list of drawing primitives in pixels (y down), shared by the SVG writer and the
//! rasterizer.
//!
//! Here: the panel geometry types and [`build`], the layout of a whole figure; the primitives
//! are in `scene`, the data ranges, ticks and pixel runs in `data`.

use super::decimate;
use super::ticks::{self, Ticks};
use super::{BACKGROUND, Figure, PALETTE, PlotError, Rgb, Style};

mod data;
mod scene;

use data::{
    axis_ticks, category_ticks, data_range, finite_runs, has_markers, inside, line_points, union,
    validate,
};
pub(crate) use scene::{Anchor, Prim, Scene};
use scene::{grid_line, ink_line, snap, text};

/// A rectangle in pixels, y down.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    pub x: f64,
    pub y: f64,
    pub w: f64,
    pub h: f64,
}

impl Rect {
    pub fn right(&self) -> f64 {
        self.x + self.w
    }
    pub fn bottom(&self) -> f64 {
        self.y + self.h
    }
}

/// The linear map of one axis: value `lo` lands on pixel `px_lo`, `hi` on `px_hi`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisMap {
    pub lo: f64,
    pub hi: f64,
    pub px_lo: f64,
    pub px_hi: f64,
}

impl AxisMap {
    /// Pixel coordinate of value `v`.
    pub fn px(&self, v: f64) -> f64 {
        self.px_lo + (v - self.lo) / (self.hi - self.lo) * (self.px_hi - self.px_lo)
    }
}

/// Where a panel landed.
#[derive(Debug, Clone, PartialEq)]
pub struct PanelLayout {
    /// The plot area (inside the frame).
    pub plot: Rect,
    /// x: left edge → right edge.
    pub x: AxisMap,
    /// y: bottom edge → top edge.
    pub y: AxisMap,
    pub x_ticks: Vec<f64>,
    pub y_ticks: Vec<f64>,
}

const INK: Rgb = Rgb(0x22, 0x22, 0x22);
const GRID: Rgb = Rgb(0xe2, 0xe2, 0xe2);
const TITLE_SIZE: f64 = 20.0;
const PANEL_TITLE_SIZE: f64 = 15.0;
const LABEL_SIZE: f64 = 15.0;
const TICK_SIZE: f64 = 13.0;
const LEGEND_SIZE: f64 = 13.0;
const TICK_LEN: f64 = 5.0;
const LEGEND_SAMPLE: f64 = 26.0;
const LEGEND_ROW: f64 = 20.0;

/// Approximate advance width of `s` at `size` px in DejaVu Sans (the rasterizer's font; SVG
/// viewers substitute a similar sans-serif): used only to make room for text.
pub(crate) fn text_width(s: &str, size: f64) -> f64 {
    s.chars()
        .map(|c| match c {
            '0'..='9' => 0.636,
            'i' | 'j' | 'l' | '.' | ',' | ':' | ';' | '\'' | '|' | '!' => 0.3,
            ' ' | '(' | ')' | '[' | ']' | '-' | 'f' | 't' | 'r' => 0.38,
            'm' | 'w' | 'M' | 'W' => 0.9,
            'A'..='Z' => 0.7,
            _ => 0.6,
        })
        .sum::<f64>()
        * size
}

pub(crate) fn build(fig: &Figure) -> Result<Scene, PlotError> {
    validate(fig)?;
    let (w, h) = (fig.width as f64, fig.height as f64);
    let n = fig.panels.len();
    let cols = fig.columns.min(n);
    let rows = n.div_ceil(cols);
    let share_x = fig.share_x;
    let col_of = |k: usize| k % cols;
    let top = if fig.title.is_empty() { 8.0 } else { 44.0 };
    let cell_w = w / cols as f64;
    let cell_h = (h - top) / rows as f64;
    let x_intervals = (((cell_w - 200.0) / 90.0).floor() as usize).clamp(2, 10);
    let y_intervals = (((cell_h - 60.0) / 32.0).floor() as usize).clamp(3, 8);

    // Shared x (per column): the first fixed range of any panel of the column, else the union
    // of the column's data.
    let column_panels = |col: usize| fig.panels.iter().skip(col).step_by(cols);
    let shared_fixed: Vec<Option<(f64, f64)>> = (0..cols)
        .map(|col| column_panels(col).find_map(|c| c.x.range))
        .collect();
    let shared_data: Vec<Option<(f64, f64)>> = (0..cols)
        .map(|col| column_panels(col).fold(None, |a, c| union(a, data_range(c, true))))
        .collect();
    let mut xt: Vec<Ticks> = fig
        .panels
        .iter()
        .enumerate()
        .map(|(k, c)| {
            if !c.x.categories.is_empty() {
                category_ticks(c.x.categories.len())
            } else if share_x {
                let col = col_of(k);
                axis_ticks(shared_fixed[col], shared_data[col], x_intervals, false)
            } else {
                let pad = c.equal_aspect && !has_markers(c);
                axis_ticks(c.x.range, data_range(c, true), x_intervals, pad)
            }
        })
        .collect();
    let mut yt: Vec<Ticks> = fig
        .panels
        .iter()
        .map(|c| {
            axis_ticks(
                c.y.range,
                data_range(c, false),
                y_intervals,
                !has_markers(c),
            )
        })
        .collect();

    // Margins common to the panels of one column, so that stacked x axes line up; each column
    // makes room for its own tick labels and legends only.
    let mut tick_label_w = vec![0.0f64; cols];
    let mut legend_w: Vec<Option<f64>> = vec![None; cols];
    for (k, (c, t)) in fig.panels.iter().zip(&yt).enumerate() {
        let col = col_of(k);
        for l in ticks::labels(t).0 {
            tick_label_w[col] = tick_label_w[col].max(text_width(&l, TICK_SIZE));
        }
        for s in c.series.iter().filter(|s| !s.name.is_empty()) {
            let tw = text_width(&s.name, LEGEND_SIZE);
            legend_w[col] = Some(legend_w[col].map_or(tw, |a| a.max(tw)));
        }
    }
    let left: Vec<f64> = tick_label_w
        .iter()
        .map(|tw| 14.0 + LABEL_SIZE + 10.0 + tw + TICK_LEN + 6.0)
        .collect();
    let right: Vec<f64> = legend_w
        .iter()
        .map(|lw| match lw {
            Some(tw) => 14.0 + LEGEND_SAMPLE + 8.0 + tw + 14.0,
            None => 24.0,
        })
        .collect();

    let mut prims = vec![Prim::Rect {
        r: Rect {
            x: 0.0,
            y: 0.0,
            w,
            h,
        },
        fill: Some(BACKGROUND),
        stroke: None,
    }];
    if !fig.title.is_empty() {
        prims.push(Prim::Text {
            x: w / 2.0,
            y: 28.0,
            text: fig.title.clone(),
            size: TITLE_SIZE,
            anchor: Anchor::Middle,
            rotate: false,
            colour: INK,
            bold: true,
        });
    }
    let mut clips = Vec::new();
    let mut panels = Vec::new();
    for (k, chart) in fig.panels.iter().enumerate() {
        let (row, col) = (k / cols, k % cols);
        // The bottom panel of its column (the last row may be short).
        let shows_x = !share_x || k + cols >= n;
        let cx = col as f64 * cell_w;
        let cy = top + row as f64 * cell_h;
        let (yl, ye) = ticks::labels(&yt[k]);
        // The y multiplier (×1e-6) sits above the tick labels, left of the plot: room for it
        // too when the panel has no title.
        let title_band = if chart.title.is_empty() && ye.is_none() {
            10.0
        } else {
            28.0
        };
        let bottom_band = if shows_x {
            TICK_LEN + 4.0 + TICK_SIZE + 8.0 + LABEL_SIZE + 8.0
        } else {
            12.0
        };
        let x0 = snap(cx + left[col]);
        let x1 = snap(cx + cell_w - right[col]);
        let y0 = snap(cy + title_band);
        let y1 = snap(cy + cell_h - bottom_band);
        let plot = Rect {
            x: x0,
            y: y0,
            w: (x1 - x0).max(10.0),
            h: (y1 - y0).max(10.0),
        };
        if chart.equal_aspect {
            // Widen the axis with fewer units per pixel about its centre.
            let (sx, sy) = (
                (xt[k].hi - xt[k].lo) / plot.w,
                (yt[k].hi - yt[k].lo) / plot.h,
            );
            let s = sx.max(sy);
            let widen = |t: &Ticks, len: f64, n: usize| {
                let c = 0.5 * (t.lo + t.hi);
                ticks::within(c - 0.5 * s * len, c + 0.5 * s * len, n)
            };
            if sx < s {
                xt[k] = widen(&xt[k], plot.w, x_intervals);
            }
            if sy < s {
                yt[k] = widen(&yt[k], plot.h, y_intervals);
            }
        }
        let xm = AxisMap {
            lo: xt[k].lo,
            hi: xt[k].hi,
            px_lo: plot.x,
            px_hi: plot.right(),
        };
        let ym = AxisMap {
            lo: yt[k].lo,
            hi: yt[k].hi,
            px_lo: plot.bottom(),
            px_hi: plot.y,
        };
        prims.push(Prim::Rect {
            r: plot,
            fill: Some(BACKGROUND),
            stroke: None,
        });
        // Grid and ticks.
        let (xl, xe) = match &fig.panels[k].x.categories {
            names if !names.is_empty() => (names.clone(), None),
            _ => ticks::labels(&xt[k]),
        };
        for (v, label) in xt[k].values.iter().zip(&xl) {
            let px = snap(xm.px(*v) - 0.5);
            prims.push(grid_line([px, plot.y], [px, plot.bottom()]));
            prims.push(ink_line(
                [px, plot.bottom()],
                [px, plot.bottom() + TICK_LEN],
            ));
            if shows_x {
                prims.push(text(
                    px,
                    plot.bottom() + TICK_LEN + 4.0 + TICK_SIZE,
                    label,
                    TICK_SIZE,
                    Anchor::Middle,
                ));
            }
        }
        for (v, label) in yt[k].values.iter().zip(&yl) {
            let py = snap(ym.px(*v) - 0.5);
            prims.push(grid_line([plot.x, py], [plot.right(), py]));
            prims.push(ink_line([plot.x - TICK_LEN, py], [plot.x, py]));
            prims.push(text(
                plot.x - TICK_LEN - 4.0,
                py + 0.35 * TICK_SIZE,
                label,
                TICK_SIZE,
                Anchor::End,
            ));
        }
        if let Some(e) = ye {
            // Right-aligned with the tick labels, above the top one: never under the title,
            // which stays within the plot's width.
            prims.push(text(
                plot.x - TICK_LEN - 4.0,
                plot.y - 10.0,
                &format!("×1e{e}"),
                TICK_SIZE,
                Anchor::End,
            ));
        }
        if shows_x {
            if let Some(e) = xe {
                prims.push(text(
                    plot.right(),
                    plot.bottom() + TICK_LEN + 4.0 + 2.0 * TICK_SIZE + 4.0,
                    &format!("×1e{e}"),
                    TICK_SIZE,
                    Anchor::End,
                ));
            }
            prims.push(text(
                plot.x + plot.w / 2.0,
                plot.bottom() + bottom_band - 8.0,
                &chart.x.label,
                LABEL_SIZE,
                Anchor::Middle,
            ));
        }
        prims.push(Prim::Text {
            x: cx + 14.0 + LABEL_SIZE,
            y: plot.y + plot.h / 2.0,
            text: chart.y.label.clone(),
            size: LABEL_SIZE,
            anchor: Anchor::Middle,
            rotate: true,
            colour: INK,
            bold: false,
        });
        if !chart.title.is_empty() {
            // Centred over the plot; one wider than the plot starts at its left edge.
            let (tx, anchor) = if text_width(&chart.title, PANEL_TITLE_SIZE) > plot.w {
                (plot.x, Anchor::Start)
            } else {
                (plot.x + plot.w / 2.0, Anchor::Middle)
            };
            prims.push(Prim::Text {
                x: tx,
                y: plot.y - 9.0,
                text: chart.title.clone(),
                size: PANEL_TITLE_SIZE,
                anchor,
                rotate: false,
                colour: INK,
                bold: true,
            });
        }
        // Series, clipped to the plot area.
        let clip = clips.len();
        clips.push(plot);
        let columns = plot.w.ceil() as usize;
        let mut legend_row = 0usize;
        for (i, s) in chart.series.iter().enumerate() {
            let colour = s.colour.unwrap_or(PALETTE[i % PALETTE.len()]);
            let series = Some(s.name.clone());
            if matches!(s.style, Style::Line | Style::LineMarkers) {
                for run in finite_runs(&s.x, &s.y) {
                    let (rx, ry) = (&s.x[run.clone()], &s.y[run.clone()]);
                    let pts = line_points(rx, ry, &xm, &ym, columns);
                    if pts.len() >= 2 {
                        prims.push(Prim::Line {
                            points: pts,
                            colour,
                            width: s.width,
                            dash: s.dash,
                            clip: Some(clip),
                            series: series.clone(),
                        });
                    }
                }
            }
            if matches!(s.style, Style::Markers | Style::LineMarkers) {
                let all: Vec<[f64; 2]> =
                    s.x.iter()
                        .zip(&s.y)
                        .filter(|(x, y)| x.is_finite() && y.is_finite())
                        .map(|(&x, &y)| [xm.px(x), ym.px(y)])
                        .filter(|p| inside(&plot, p))
                        .collect();
                let keep = decimate::by_distance(&all, 0.5 * s.marker_radius);
                prims.push(Prim::Markers {
                    points: keep.into_iter().map(|k| all[k]).collect(),
                    colour,
                    radius: s.marker_radius,
                    // Whole markers at the frame (x = 0 of a trend); those outside are dropped.
                    clip: None,
                    series: series.clone(),
                });
            }
            if !s.name.is_empty() {
                let lx = plot.right() + 14.0;
                let ly = plot.y + 12.0 + legend_row as f64 * LEGEND_ROW;
                legend_row += 1;
                if matches!(s.style, Style::Line | Style::LineMarkers) {
                    prims.push(Prim::Line {
                        points: vec![[lx, ly], [lx + LEGEND_SAMPLE, ly]],
                        colour,
                        width: s.width.max(2.0),
                        dash: s.dash,
                        clip: None,
                        series: None,
                    });
                }
                if matches!(s.style, Style::Markers | Style::LineMarkers) {
                    prims.push(Prim::Markers {
                        points: vec![[lx + LEGEND_SAMPLE / 2.0, ly]],
                        colour,
                        radius: s.marker_radius,
                        clip: None,
                        series: None,
                    });
                }
                prims.push(text(
                    lx + LEGEND_SAMPLE + 8.0,
                    ly + 0.35 * LEGEND_SIZE,
                    &s.name,
                    LEGEND_SIZE,
                    Anchor::Start,
                ));
            }
        }
        prims.push(Prim::Rect {
            r: plot,
            fill: None,
            stroke: Some((INK, 1.0)),
        });
        panels.push(PanelLayout {
            plot,
            x: xm,
            y: ym,
            x_ticks: xt[k].values.clone(),
            y_ticks: yt[k].values.clone(),
        });
    }
    Ok(Scene {
        width: fig.width,
        height: fig.height,
        clips,
        prims,
        panels,
    })
}
