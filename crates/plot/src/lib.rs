//! Charts in the style of the paper's figures (bearing forces against tooth-mesh cycles, load
//! sharing against time, the locus of a planet centre, trends against error size), written as
//! SVG text and PNG bytes from one drawing.
//!
//! One mechanism: a [`Figure`] holds one or more [`Chart`] panels (stacked and sharing x, or
//! in a grid); a chart has two linear [`Axis`] with "nice" ticks (1, 2, 5 × 10^k) and any number
//! of named [`Series`] (polyline and / or markers) with a legend. The figure is laid out once
//! into a list of primitives (rectangles, polylines, markers, text in pixels); the SVG writer
//! and the rasterizer both draw that same list, so the PNG is the SVG's picture.
//! [`paper`] builds the paper's figures from plain slices.
//!
//! # PNG route
//! The layout is rasterized with `tiny-skia` (pure Rust, anti-aliased fills and strokes, clip
//! masks; built without its `png-format` feature) and encoded by the maintained `png` crate
//! (adaptive filters, zlib by its own deflate). Text is drawn from glyph outlines read with `ttf-parser`
//! (pure Rust, built without its default layout features): the outlines become tiny-skia paths,
//! so rotated axis labels cost nothing extra. The font is a file on disk, DejaVu Sans from
//! Debian's `fonts-dejavu-core` (installed by `scripts/setup`), or `$GEARBOX_TWIN_FONT`; see
//! [`Font::system`]. Without a font [`Figure::write`] still writes the PNG, without text, and
//! says so in [`Written::png_text`]; nothing here panics.
//!
//! Why this route: the three crates are pure Rust and cost about 20 s of CPU in a clean build
//! (`cargo build -j1`, this crate's `opt-level = 2` for dependencies; they compile in parallel
//! with faer and the ROS 2 stack, so the wall-clock cost on 2 cores is less). Rendering the SVG
//! with `resvg` 0.45 (default features: SVG parser, CSS, text shaping with rustybuzz, fontdb,
//! image decoders) costs about 165 s of CPU, 8× more; `plotters` brings its own layout (we would
//! still need our SVG conventions) and a font stack. Our charts need only lines, rectangles,
//! circles and single-line text, which tiny-skia and ttf-parser cover directly. The tests'
//! XML checker (`roxmltree`) is a dev-dependency; the tests decode PNGs with the `png` crate's
//! decoder, whose encoder writes them.
//!
//! Speed: a 1200×700 chart of a few thousand points renders in well under a second; anti-aliased
//! filling costs per edge crossing a scanline, so a dense trace (≈ 4 decimated points per pixel
//! column swinging over the whole plot height) is the slow case, about 0.4 s per such series.
//!
//! # Large inputs
//! A line series with many more points than the plot has pixel columns is decimated before
//! drawing by [`decimate::min_max_per_column`]: per pixel column the first, lowest, highest and
//! last point are kept (M4), so every peak and trough stays visible and exact, and a 100 000
//! point trace costs about 4 points per pixel column in the SVG. Curves whose x is not
//! monotonic (loci) are simplified instead (Douglas–Peucker to 0.25 px,
//! [`decimate::simplify`]).

pub mod decimate;
mod layout;
pub mod paper;
mod png;
mod raster;
mod svg;
pub mod ticks;

pub use layout::{AxisMap, PanelLayout, Rect};
pub use raster::{FONT_CANDIDATES, FONT_ENV, Font};

use std::path::{Path, PathBuf};

/// Why a figure could not be drawn or written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("chart `{chart}`, series `{series}`: x has {x_len} points but y has {y_len}")]
    LengthMismatch {
        chart: String,
        series: String,
        x_len: usize,
        y_len: usize,
    },
    #[error("figure size {width}×{height} px: each side must be in 200..=8000")]
    Size { width: u32, height: u32 },
    #[error("figure has no panels")]
    NoPanels,
    #[error("figure columns = {columns}: must be at least 1")]
    Columns { columns: usize },
    #[error("chart `{chart}`: {axis} range [{lo}, {hi}] must be finite with lo < hi")]
    Range {
        chart: String,
        axis: &'static str,
        lo: f64,
        hi: f64,
    },
    #[error("font {path}: {source}")]
    FontRead {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("font {source_name}: not a TrueType / OpenType font ({reason})")]
    FontParse { source_name: String, reason: String },
    #[error(
        "no font found: set ${env} to a .ttf file or install Debian's fonts-dejavu-core (searched {searched})"
    )]
    NoFont { env: &'static str, searched: String },
    #[error("could not allocate a {width}×{height} px canvas")]
    Canvas { width: u32, height: u32 },
    #[error("PNG of {width}×{height} px: {reason}")]
    Encode {
        width: u32,
        height: u32,
        reason: String,
    },
    #[error("write {path}: {source}")]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
}

/// An sRGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// `#rrggbb`.
    pub fn hex(self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.0, self.1, self.2)
    }
}

/// Series colours in order of appearance (the "tab10" palette: distinct, print-safe).
pub const PALETTE: [Rgb; 10] = [
    Rgb(0x1f, 0x77, 0xb4),
    Rgb(0xff, 0x7f, 0x0e),
    Rgb(0x2c, 0xa0, 0x2c),
    Rgb(0xd6, 0x27, 0x28),
    Rgb(0x94, 0x67, 0xbd),
    Rgb(0x8c, 0x56, 0x4b),
    Rgb(0xe3, 0x77, 0xc2),
    Rgb(0x7f, 0x7f, 0x7f),
    Rgb(0xbc, 0xbd, 0x22),
    Rgb(0x17, 0xbe, 0xcf),
];

/// Background of the figure and of every plot area.
pub const BACKGROUND: Rgb = Rgb(255, 255, 255);

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A polyline through the points (broken at non-finite values).
    Line,
    /// A filled circle at each point.
    Markers,
    /// Both.
    LineMarkers,
}

/// The line pattern of a series (the paper's solid, dashed, dotted and dash-dot lines: traces
/// that coincide still all show, the later ones' gaps letting the earlier ones through).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Dash {
    #[default]
    Solid,
    Dashed,
    Dotted,
    DashDot,
}

impl Dash {
    /// The patterns in order, for series of a chart that may coincide.
    pub const CYCLE: [Dash; 4] = [Dash::Solid, Dash::Dashed, Dash::Dotted, Dash::DashDot];

    /// On / off lengths [px] for a line `width` px wide; `None`: solid.
    pub fn pattern(self, width: f64) -> Option<Vec<f64>> {
        let units: &[f64] = match self {
            Dash::Solid => return None,
            Dash::Dashed => &[4.0, 3.0],
            Dash::Dotted => &[1.5, 2.0],
            Dash::DashDot => &[6.0, 2.5, 1.5, 2.5],
        };
        Some(units.iter().map(|u| u * width).collect())
    }
}

/// A named set of points of one chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend name (empty: not in the legend).
    pub name: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub style: Style,
    /// `None`: the next colour of [`PALETTE`] by position in the chart.
    pub colour: Option<Rgb>,
    /// Line width [px].
    pub width: f64,
    /// Marker radius [px].
    pub marker_radius: f64,
    /// Line pattern (e.g. dashed for a mean or a reference level).
    pub dash: Dash,
}

impl Series {
    fn new(name: impl Into<String>, x: &[f64], y: &[f64], style: Style) -> Self {
        Self {
            name: name.into(),
            x: x.to_vec(),
            y: y.to_vec(),
            style,
            colour: None,
            width: 1.5,
            marker_radius: 3.5,
            dash: Dash::Solid,
        }
    }

    /// A polyline.
    pub fn line(name: impl Into<String>, x: &[f64], y: &[f64]) -> Self {
        Self::new(name, x, y, Style::Line)
    }

    /// Markers only.
    pub fn markers(name: impl Into<String>, x: &[f64], y: &[f64]) -> Self {
        Self::new(name, x, y, Style::Markers)
    }

    /// A polyline with a marker at each point (trend charts).
    pub fn line_markers(name: impl Into<String>, x: &[f64], y: &[f64]) -> Self {
        Self::new(name, x, y, Style::LineMarkers)
    }

    pub fn colour(mut self, colour: Rgb) -> Self {
        self.colour = Some(colour);
        self
    }

    /// Line width [px].
    pub fn width(mut self, px: f64) -> Self {
        self.width = px;
        self
    }

    pub fn dashed(mut self) -> Self {
        self.dash = Dash::Dashed;
        self
    }

    /// Line pattern.
    pub fn dash(mut self, dash: Dash) -> Self {
        self.dash = dash;
        self
    }
}

/// A linear axis: its label (with the SI unit, e.g. `"Bearing force [N]"`) and an optional
/// fixed range (otherwise the data range widened to the enclosing nice ticks); or, with
/// `categories`, a categorical x axis: category k sits at x = k with its name as tick label.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    pub label: String,
    pub range: Option<(f64, f64)>,
    pub categories: Vec<String>,
}

impl Axis {
    pub fn new(label: impl Into<String>) -> Self {
        Self {
            label: label.into(),
            range: None,
            categories: Vec::new(),
        }
    }
}

/// One panel: title, axes and series.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    pub title: String,
    pub x: Axis,
    pub y: Axis,
    pub series: Vec<Series>,
    /// Same metres per pixel on both axes (loci).
    pub equal_aspect: bool,
}

impl Chart {
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x: Axis::new(x_label),
            y: Axis::new(y_label),
            series: Vec::new(),
            equal_aspect: false,
        }
    }

    /// Adds a series (builder form of [`Chart::push`]).
    pub fn with(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    pub fn push(&mut self, series: Series) {
        self.series.push(series);
    }

    pub fn x_range(mut self, lo: f64, hi: f64) -> Self {
        self.x.range = Some((lo, hi));
        self
    }

    pub fn y_range(mut self, lo: f64, hi: f64) -> Self {
        self.y.range = Some((lo, hi));
        self
    }

    pub fn equal_aspect(mut self) -> Self {
        self.equal_aspect = true;
        self
    }

    /// A categorical x axis: series give category k at x = k (0-based).
    pub fn x_categories(mut self, names: &[&str]) -> Self {
        self.x.categories = names.iter().map(|n| n.to_string()).collect();
        self
    }
}

/// Default figure size [px].
pub const DEFAULT_SIZE: (u32, u32) = (1200, 700);

/// A figure: panels in `columns` columns (row-major), an optional overall title and its size.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    pub title: String,
    pub panels: Vec<Chart>,
    pub columns: usize,
    /// One x range for the panels of each column, x tick labels and x label on the column's
    /// bottom panel only (the paper's sun / carrier / planet stacks; with a zoom column, the
    /// whole run on the left and a few mesh cycles on the right).
    pub share_x: bool,
    pub width: u32,
    pub height: u32,
}

impl Figure {
    /// One chart filling the figure (its title is the figure's title).
    pub fn single(chart: Chart) -> Self {
        Self {
            title: String::new(),
            panels: vec![chart],
            columns: 1,
            share_x: false,
            width: DEFAULT_SIZE.0,
            height: DEFAULT_SIZE.1,
        }
    }

    /// Panels stacked top to bottom, sharing the x axis.
    pub fn stacked(title: impl Into<String>, panels: Vec<Chart>) -> Self {
        Self {
            title: title.into(),
            panels,
            columns: 1,
            share_x: true,
            width: DEFAULT_SIZE.0,
            height: DEFAULT_SIZE.1,
        }
    }

    /// Panels side by side, each with its own axes.
    pub fn row(title: impl Into<String>, panels: Vec<Chart>) -> Self {
        let columns = panels.len().max(1);
        Self {
            title: title.into(),
            panels,
            columns,
            share_x: false,
            width: DEFAULT_SIZE.0,
            height: DEFAULT_SIZE.1,
        }
    }

    /// Panels in `columns` columns (row-major), the panels of each column sharing x.
    pub fn grid_sharing_x(title: impl Into<String>, panels: Vec<Chart>, columns: usize) -> Self {
        Self {
            title: title.into(),
            panels,
            columns,
            share_x: true,
            width: DEFAULT_SIZE.0,
            height: DEFAULT_SIZE.1,
        }
    }

    /// Size in pixels (the SVG's user units and the PNG's pixels).
    pub fn with_size(mut self, width: u32, height: u32) -> Self {
        self.width = width;
        self.height = height;
        self
    }

    /// Where each panel's plot area and axes land, in pixels (row-major panel order).
    pub fn layout(&self) -> Result<Vec<PanelLayout>, PlotError> {
        Ok(layout::build(self)?.panels)
    }

    /// The figure as a standalone SVG document.
    pub fn to_svg(&self) -> Result<String, PlotError> {
        Ok(svg::write(&layout::build(self)?))
    }

    /// The figure as PNG bytes of `width × height` px; text is drawn only with a font.
    pub fn to_png(&self, font: Option<&Font>) -> Result<Vec<u8>, PlotError> {
        let scene = layout::build(self)?;
        let rgb = raster::render(&scene, font)?;
        png::encode_rgb(scene.width, scene.height, &rgb)
    }

    /// Writes `<stem>.svg` and `<stem>.png` (font from [`Font::system`]; without one the PNG is
    /// written without text and [`Written::png_text`] says why).
    pub fn write(&self, stem: &Path) -> Result<Written, PlotError> {
        let font = Font::system();
        self.write_with_font(stem, font.as_ref().ok()).map(|mut w| {
            if let Err(e) = &font {
                w.png_text = Err(e.to_string());
            }
            w
        })
    }

    /// [`Figure::write`] with an explicit font (`None`: PNG without text).
    pub fn write_with_font(&self, stem: &Path, font: Option<&Font>) -> Result<Written, PlotError> {
        let svg_path = with_extension(stem, "svg");
        let png_path = with_extension(stem, "png");
        let svg = self.to_svg()?;
        let png = self.to_png(font)?;
        for (path, bytes) in [(&svg_path, svg.as_bytes()), (&png_path, png.as_slice())] {
            std::fs::write(path, bytes).map_err(|source| PlotError::Write {
                path: path.clone(),
                source,
            })?;
        }
        Ok(Written {
            svg: svg_path,
            png: png_path,
            png_text: match font {
                Some(_) => Ok(()),
                None => Err("no font given".into()),
            },
        })
    }
}

fn with_extension(stem: &Path, ext: &str) -> PathBuf {
    let mut s = stem.as_os_str().to_owned();
    s.push(".");
    s.push(ext);
    PathBuf::from(s)
}

/// What [`Figure::write`] wrote.
#[derive(Debug)]
pub struct Written {
    pub svg: PathBuf,
    pub png: PathBuf,
    /// `Ok`: the PNG has its text; `Err(why)`: it was drawn without text (no font).
    pub png_text: Result<(), String>,
}
