//! The paper's figures from plain slices, one call each (no dependency on the model types).
//!
//! - Fig. 2: planet bearing forces against tooth-mesh cycles beside the locus of a planet
//!   centre ([`planet_forces_and_locus_figure`]; the parts alone: [`bearing_forces_figure`],
//!   [`locus_figure`]).
//! - Figs. 3, 5–8, 11–13, 16, 17: sun and carrier bearing forces and planet load sharing,
//!   stacked over a shared time axis ([`bearings_and_load_sharing_figure`]).
//! - Fig. 4: planet bearing forces ([`bearing_forces_figure`]); load sharing alone:
//!   [`load_sharing_figure`].
//! - Figs. 9, 10, 14, 15, 18, 19: trends of normalised maxima against error size
//!   ([`trend_figure`]).
//!
//! A named trace is `(&str, &[f64])`: legend name and values, one per x.
//!
//! ```no_run
//! # fn demo(t: &[f64], f1: &[f64], f2: &[f64]) -> Result<(), gearbox_plot::PlotError> {
//! use gearbox_plot::paper;
//! let x = paper::mesh_cycles(t, 1620.0 / 60.0 * 27.0);
//! paper::bearing_forces_figure("Planet bearing forces", &x, &[("p1", f1), ("p2", f2)])
//!     .write(std::path::Path::new("run/planet_bearings"))?;
//! # Ok(()) }
//! ```

use super::{Chart, Dash, Figure, Series};

/// x label of time in tooth-mesh cycles (the paper's TMC).
pub const MESH_CYCLES_LABEL: &str = "Time [tooth-mesh cycles, -]";
/// x label of time in seconds.
pub const TIME_LABEL: &str = "Time [s]";
pub const BEARING_FORCE_LABEL: &str = "Bearing force [N]";
pub const LOAD_SHARING_LABEL: &str = "Load sharing [-]";

/// Time [s] → tooth-mesh cycles at `mesh_frequency` [Hz] (teeth × relative speed).
pub fn mesh_cycles(t: &[f64], mesh_frequency: f64) -> Vec<f64> {
    t.iter().map(|&v| v * mesh_frequency).collect()
}

/// The time axis of a chart.
#[derive(Debug, Clone, Copy)]
pub enum TimeAxis<'a> {
    Seconds(&'a [f64]),
    MeshCycles(&'a [f64]),
}

impl<'a> TimeAxis<'a> {
    fn values(self) -> &'a [f64] {
        match self {
            TimeAxis::Seconds(x) | TimeAxis::MeshCycles(x) => x,
        }
    }
    fn label(self) -> &'static str {
        match self {
            TimeAxis::Seconds(_) => TIME_LABEL,
            TimeAxis::MeshCycles(_) => MESH_CYCLES_LABEL,
        }
    }
}

/// A chart of traces against a common x.
pub fn traces_chart(
    title: &str,
    x_label: &str,
    y_label: &str,
    x: &[f64],
    traces: &[(&str, &[f64])],
) -> Chart {
    let mut c = Chart::new(title, x_label, y_label);
    for (name, y) in traces {
        c.push(Series::line(*name, x, y));
    }
    c
}

/// Bearing forces [N] against tooth-mesh cycles (Figs. 2 left, 4).
pub fn bearing_forces_figure(
    title: &str,
    x_mesh_cycles: &[f64],
    forces: &[(&str, &[f64])],
) -> Figure {
    Figure::single(traces_chart(
        title,
        MESH_CYCLES_LABEL,
        BEARING_FORCE_LABEL,
        x_mesh_cycles,
        forces,
    ))
}

/// Planet load sharing LS_i = F_i / Σ F_j [-] against time (seconds or mesh cycles).
pub fn load_sharing_figure(title: &str, x: TimeAxis<'_>, sharing: &[(&str, &[f64])]) -> Figure {
    Figure::single(traces_chart(
        title,
        x.label(),
        LOAD_SHARING_LABEL,
        x.values(),
        sharing,
    ))
}

/// Sun bearing force, carrier bearing force [N] and planet load sharing [-] stacked over one
/// shared time axis (the paper's three-panel figures).
pub fn bearings_and_load_sharing_figure(
    title: &str,
    x: TimeAxis<'_>,
    sun: &[f64],
    carrier: &[f64],
    sharing: &[(&str, &[f64])],
) -> Figure {
    let (xl, xv) = (x.label(), x.values());
    Figure::stacked(
        title,
        vec![
            traces_chart(
                "(a) Sun bearing",
                xl,
                BEARING_FORCE_LABEL,
                xv,
                &[("sun", sun)],
            ),
            traces_chart(
                "(b) Carrier bearing",
                xl,
                BEARING_FORCE_LABEL,
                xv,
                &[("carrier", carrier)],
            ),
            traces_chart(
                "(c) Planet load sharing",
                xl,
                LOAD_SHARING_LABEL,
                xv,
                sharing,
            ),
        ],
    )
}

/// Micrometres per metre: loci are drawn in µm (displacements of tens of µm read directly).
const UM_PER_M: f64 = 1e6;

/// The path of a point in the plane, equal aspect: displacements `x`, `y` given in metres,
/// drawn in µm along the directions named by `axes` (e.g. `["x", "y"]`, labelled `x [µm]`).
/// An empty `name` draws no legend.
pub fn locus_chart(title: &str, name: &str, axes: [&str; 2], x: &[f64], y: &[f64]) -> Chart {
    let um = |v: &[f64]| v.iter().map(|m| m * UM_PER_M).collect::<Vec<f64>>();
    Chart::new(
        title,
        format!("{} [µm]", axes[0]),
        format!("{} [µm]", axes[1]),
    )
    .equal_aspect()
    .with(Series::line(name, &um(x), &um(y)))
}

/// [`locus_chart`] along x, y as a figure, square by default.
pub fn locus_figure(title: &str, name: &str, x: &[f64], y: &[f64]) -> Figure {
    Figure::single(locus_chart(title, name, ["x", "y"], x, y)).with_size(800, 700)
}

/// The locus of one planet centre; the planet's traces in [`planet_forces_and_locus_figure`].
#[derive(Debug, Clone, Copy)]
pub struct Locus<'a> {
    /// Which centre, in the panel title (e.g. `"planet 1"`).
    pub name: &'a str,
    /// The directions of `x` and `y` (axis labels, e.g. `["radial", "tangential"]`).
    pub axes: [&'a str; 2],
    /// Displacement of the centre from its nominal position along the two directions [m].
    pub x: &'a [f64],
    pub y: &'a [f64],
}

/// Tooth-mesh cycles shown by a zoom panel beside a whole run (the paper's figures show a few).
pub const ZOOM_MESH_CYCLES: f64 = 5.0;

/// The last [`ZOOM_MESH_CYCLES`] of a run whose x is in tooth-mesh cycles, or `None` when the
/// run is shorter than twice that (the whole run already shows its cycles) or has no finite x.
pub fn zoom_window(x_mesh_cycles: &[f64]) -> Option<(f64, f64)> {
    let mut finite = x_mesh_cycles.iter().copied().filter(|v| v.is_finite());
    let first = finite.next()?;
    let (lo, hi) = finite.fold((first, first), |(a, b), v| (a.min(v), b.max(v)));
    (hi - lo >= 2.0 * ZOOM_MESH_CYCLES).then_some((hi - ZOOM_MESH_CYCLES, hi))
}

/// `chart` over x in `window` only: its series cut to the points inside (and one either side,
/// so the lines run to the frame), the x range fixed to the window, y fitted to what is shown.
pub fn zoom_chart(chart: &Chart, window: (f64, f64), title: String) -> Chart {
    let (lo, hi) = window;
    let mut zoom = chart.clone();
    zoom.title = title;
    zoom.x.range = Some(window);
    for s in &mut zoom.series {
        let inside = |v: &f64| *v >= lo && *v <= hi;
        let (Some(a), Some(b)) = (s.x.iter().position(inside), s.x.iter().rposition(inside)) else {
            s.x.clear();
            s.y.clear();
            continue;
        };
        let keep = a.saturating_sub(1)..(b + 2).min(s.x.len());
        s.x = s.x[keep.clone()].to_vec();
        s.y = s.y[keep].to_vec();
    }
    zoom
}

/// `fig` with a zoom panel of x in `window` (see [`zoom_window`]) beside each time panel (one
/// whose x is neither categorical nor equal-aspect): a stack becomes two columns, the whole run
/// left and the zoom right, each column sharing x; a row gets each zoom right of its panel.
/// The legend is drawn beside the zoom only (same series, same colours); the zoom's solid lines
/// take the patterns of [`Dash::CYCLE`] in turn; the whole run's lines are at most 1 px wide.
pub fn with_zoom(fig: Figure, window: (f64, f64)) -> Figure {
    let stacked = fig.columns == 1;
    let is_time = |c: &Chart| c.x.categories.is_empty() && !c.equal_aspect;
    let mut panels = Vec::with_capacity(2 * fig.panels.len());
    for c in fig.panels {
        if !is_time(&c) {
            panels.push(c);
            continue;
        }
        let title = format!(
            "{}, last {} mesh cycles",
            if c.title.is_empty() { "Zoom" } else { &c.title },
            ZOOM_MESH_CYCLES
        );
        // Solid, dashed, dotted, dash-dot in turn: traces that coincide (planets meshing in
        // phase) all show in the zoom.
        let mut zoom = zoom_chart(&c, window, title);
        for (k, s) in zoom.series.iter_mut().enumerate() {
            if s.dash == Dash::Solid {
                s.dash = Dash::CYCLE[k % Dash::CYCLE.len()];
            }
        }
        // Thinner lines in the dense whole run, so that later series hide less of earlier ones.
        let mut whole = c;
        for s in &mut whole.series {
            s.name.clear();
            s.width = s.width.min(1.0);
        }
        panels.push(whole);
        panels.push(zoom);
    }
    let columns = if stacked { 2 } else { panels.len() };
    Figure {
        panels,
        columns,
        share_x: stacked,
        ..fig
    }
}

/// Fig. 2: planet bearing forces [N] against tooth-mesh cycles beside the locus of one planet
/// centre (given in m, drawn in µm).
pub fn planet_forces_and_locus_figure(
    title: &str,
    x_mesh_cycles: &[f64],
    forces: &[(&str, &[f64])],
    locus: Locus<'_>,
) -> Figure {
    let forces = traces_chart(
        "(a) Planet bearing forces",
        MESH_CYCLES_LABEL,
        BEARING_FORCE_LABEL,
        x_mesh_cycles,
        forces,
    );
    let locus = locus_chart(
        &format!("(b) Locus of the {} centre", locus.name),
        "",
        locus.axes,
        locus.x,
        locus.y,
    );
    Figure::row(title, vec![forces, locus]).with_size(1400, 600)
}

/// A trend chart: quantities (e.g. maximum bearing forces and critical stresses normalised by
/// their values without errors [-]) against error size (x label with its unit, e.g.
/// `"Sun position error [m]"`), lines with markers.
pub fn trend_figure(
    title: &str,
    x_label: &str,
    y_label: &str,
    x: &[f64],
    quantities: &[(&str, &[f64])],
) -> Figure {
    let mut c = Chart::new(title, x_label, y_label);
    for (name, y) in quantities {
        c.push(Series::line_markers(*name, x, y));
    }
    Figure::single(c)
}
