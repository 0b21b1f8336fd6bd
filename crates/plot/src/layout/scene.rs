//! The drawing primitives a layout produces ([`Scene`], [`Prim`]) and the helpers that make the
//! common ones (text, grid and ink lines, pixel-snapped coordinates).

use super::{GRID, INK, PanelLayout, Rect};
use crate::{Dash, Rgb};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Anchor {
    Start,
    Middle,
    End,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Prim {
    Rect {
        r: Rect,
        fill: Option<Rgb>,
        stroke: Option<(Rgb, f64)>,
    },
    Line {
        points: Vec<[f64; 2]>,
        colour: Rgb,
        width: f64,
        dash: Dash,
        clip: Option<usize>,
        /// Legend name when this is a data series.
        series: Option<String>,
    },
    Markers {
        points: Vec<[f64; 2]>,
        colour: Rgb,
        radius: f64,
        clip: Option<usize>,
        series: Option<String>,
    },
    /// `y` is the baseline; `rotate`: turned 90° anticlockwise about (x, y).
    Text {
        x: f64,
        y: f64,
        text: String,
        size: f64,
        anchor: Anchor,
        rotate: bool,
        colour: Rgb,
        bold: bool,
    },
}

pub(crate) struct Scene {
    pub width: u32,
    pub height: u32,
    /// Clip rectangles referenced by index.
    pub clips: Vec<Rect>,
    pub prims: Vec<Prim>,
    pub panels: Vec<PanelLayout>,
}

pub(super) fn text(x: f64, y: f64, s: &str, size: f64, anchor: Anchor) -> Prim {
    Prim::Text {
        x,
        y,
        text: s.to_string(),
        size,
        anchor,
        rotate: false,
        colour: INK,
        bold: false,
    }
}

pub(super) fn snap(v: f64) -> f64 {
    v.round() + 0.5
}

pub(super) fn grid_line(a: [f64; 2], b: [f64; 2]) -> Prim {
    Prim::Line {
        points: vec![a, b],
        colour: GRID,
        width: 1.0,
        dash: Dash::Solid,
        clip: None,
        series: None,
    }
}

pub(super) fn ink_line(a: [f64; 2], b: [f64; 2]) -> Prim {
    Prim::Line {
        points: vec![a, b],
        colour: INK,
        width: 1.0,
        dash: Dash::Solid,
        clip: None,
        series: None,
    }
}
