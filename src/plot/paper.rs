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
//! # fn demo(t: &[f64], f1: &[f64], f2: &[f64]) -> Result<(), gearbox_twin::plot::PlotError> {
//! use gearbox_twin::plot::paper;
//! let x = paper::mesh_cycles(t, 1620.0 / 60.0 * 27.0);
//! paper::bearing_forces_figure("Planet bearing forces", &x, &[("p1", f1), ("p2", f2)])
//!     .write(std::path::Path::new("run/planet_bearings"))?;
//! # Ok(()) }
//! ```

use super::{Chart, Figure, Series};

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

/// The path of a point in the plane (e.g. a planet centre's displacement [m]), equal aspect.
pub fn locus_chart(title: &str, name: &str, x: &[f64], y: &[f64]) -> Chart {
    Chart::new(title, "x [m]", "y [m]")
        .equal_aspect()
        .with(Series::line(name, x, y))
}

/// [`locus_chart`] as a figure, square by default.
pub fn locus_figure(title: &str, name: &str, x: &[f64], y: &[f64]) -> Figure {
    Figure::single(locus_chart(title, name, x, y)).with_size(800, 700)
}

/// The locus of one planet centre; the planet's traces in [`planet_forces_and_locus_figure`].
#[derive(Debug, Clone, Copy)]
pub struct Locus<'a> {
    pub name: &'a str,
    /// Displacement of the centre from its nominal position along global x, y [m].
    pub x: &'a [f64],
    pub y: &'a [f64],
}

/// Fig. 2: planet bearing forces [N] against tooth-mesh cycles beside the locus of one planet
/// centre [m].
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
        locus.name,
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
