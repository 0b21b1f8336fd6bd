//! TEST GOAL: the plot SVG is well-formed XML (parsed by roxmltree, an independent XML 1.0
//! parser), names every series in its legend and carries the axis labels; the axis transform
//! is the closed-form linear map onto the plot frame (tolerance 0.006 px: coordinates are
//! written with 2 decimals); stacked panels share one x map; equal aspect gives equal metres
//! per pixel (relative 1e-9).

use gearbox_twin::plot::{Chart, Figure, Series, paper};

fn parse(svg: &str) -> roxmltree::Document<'_> {
    match roxmltree::Document::parse(svg) {
        Ok(d) => d,
        Err(e) => panic!(
            "SVG is not well-formed XML: {e}\n{}",
            &svg[..svg.len().min(2000)]
        ),
    }
}

fn texts(doc: &roxmltree::Document<'_>) -> Vec<String> {
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or("").to_string())
        .collect()
}

fn polyline_points(doc: &roxmltree::Document<'_>, name: &str) -> Vec<Vec<[f64; 2]>> {
    doc.descendants()
        .filter(|n| {
            n.has_tag_name("polyline")
                && n.attribute("class") == Some("series")
                && n.attribute("data-name") == Some(name)
        })
        .map(|n| {
            n.attribute("points")
                .unwrap_or("")
                .split_whitespace()
                .map(|p| {
                    let (a, b) = p.split_once(',').expect("x,y pair");
                    [a.parse().expect("x"), b.parse().expect("y")]
                })
                .collect()
        })
        .collect()
}

fn wave(n: usize, phase: f64) -> (Vec<f64>, Vec<f64>) {
    let x: Vec<f64> = (0..n).map(|i| i as f64 * 0.05).collect();
    let y = x
        .iter()
        .map(|t| 0.25 + 0.02 * (t * 6.0 + phase).sin())
        .collect();
    (x, y)
}

#[test]
fn stacked_figure_parses_and_names_every_series_and_axis() {
    let (x, ls1) = wave(400, 0.0);
    let (_, ls2) = wave(400, 1.0);
    let (_, ls3) = wave(400, 2.0);
    let (_, ls4) = wave(400, 3.0);
    let sun: Vec<f64> = x.iter().map(|t| 150.0 + 40.0 * (t * 3.0).sin()).collect();
    let carrier: Vec<f64> = x.iter().map(|t| 90.0 + 30.0 * (t * 2.0).cos()).collect();
    // A name that needs escaping must come back verbatim through the XML parser.
    let odd = "p4 <ring & \"pin\">";
    let fig = paper::bearings_and_load_sharing_figure(
        "Sun position error 25 µm, four planets",
        paper::TimeAxis::MeshCycles(&x),
        &sun,
        &carrier,
        &[("p1", &ls1), ("p2", &ls2), ("p3", &ls3), (odd, &ls4)],
    );
    let svg = fig.to_svg().expect("svg");
    let doc = parse(&svg);
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg");
    assert_eq!(
        root.tag_name().namespace(),
        Some("http://www.w3.org/2000/svg")
    );
    assert_eq!(root.attribute("width"), Some("1200"));
    assert_eq!(root.attribute("height"), Some("700"));

    let t = texts(&doc);
    for name in ["sun", "carrier", "p1", "p2", "p3", odd] {
        assert!(t.iter().any(|s| s == name), "legend lacks `{name}`: {t:?}");
        assert_eq!(
            polyline_points(&doc, name).len(),
            1,
            "series `{name}` not drawn once"
        );
    }
    for label in [
        paper::BEARING_FORCE_LABEL,
        paper::LOAD_SHARING_LABEL,
        "Sun position error 25 µm, four planets",
    ] {
        assert!(t.iter().any(|s| s == label), "missing text `{label}`");
    }
    // Shared x: the x label only under the bottom panel.
    assert_eq!(
        t.iter().filter(|s| *s == paper::MESH_CYCLES_LABEL).count(),
        1
    );
    // ... and one x map for all three panels.
    let panels = fig.layout().expect("layout");
    assert_eq!(panels.len(), 3);
    for p in &panels[1..] {
        assert_eq!(p.x, panels[0].x);
        assert!(p.plot.y > panels[0].plot.y);
    }
}

#[test]
fn polyline_lands_on_the_closed_form_axis_transform() {
    let xs = [0.0, 2.5, 5.0, 7.5, 10.0];
    let ys = [-2.0, 1.0, 0.0, 1.5, 2.0];
    let fig = Figure::single(
        Chart::new("transform", "x [s]", "y [N]")
            .x_range(0.0, 10.0)
            .y_range(-2.0, 2.0)
            .with(Series::line("known", &xs, &ys)),
    )
    .with_size(1000, 600);
    let layout = fig.layout().expect("layout");
    let p = &layout[0];
    let (r, xm, ym) = (p.plot, p.x, p.y);
    assert_eq!((xm.lo, xm.hi, ym.lo, ym.hi), (0.0, 10.0, -2.0, 2.0));
    assert!(r.x > 0.0 && r.y > 0.0 && r.x + r.w < 1000.0 && r.y + r.h < 600.0);

    let svg = fig.to_svg().expect("svg");
    let doc = parse(&svg);
    // The frame drawn in the SVG is the plot rectangle the layout reports.
    let frame = doc
        .descendants()
        .find(|n| n.has_tag_name("rect") && n.attribute("fill") == Some("none"))
        .expect("frame rect");
    let attr = |k: &str| -> f64 { frame.attribute(k).expect(k).parse().expect(k) };
    assert!((attr("x") - r.x).abs() < 0.006 && (attr("y") - r.y).abs() < 0.006);
    assert!((attr("width") - r.w).abs() < 0.006 && (attr("height") - r.h).abs() < 0.006);

    let lines = polyline_points(&doc, "known");
    assert_eq!(lines.len(), 1);
    assert_eq!(lines[0].len(), xs.len());
    for ((px, py), (x, y)) in lines[0]
        .iter()
        .map(|p| (p[0], p[1]))
        .zip(xs.iter().zip(&ys))
    {
        // x: left edge at 0, right edge at 10; y: bottom edge at -2, top edge at +2.
        let ex = r.x + (x - 0.0) / 10.0 * r.w;
        let ey = r.y + r.h - (y + 2.0) / 4.0 * r.h;
        assert!((px - ex).abs() < 0.006, "x {x}: {px} vs {ex}");
        assert!((py - ey).abs() < 0.006, "y {y}: {py} vs {ey}");
    }
}

#[test]
fn locus_has_equal_metres_per_pixel_and_covers_the_data() {
    // An ellipse 40 µm wide and 10 µm tall around (3 µm, -1 µm).
    let n = 500;
    let th: Vec<f64> = (0..=n)
        .map(|i| i as f64 / n as f64 * std::f64::consts::TAU)
        .collect();
    let x: Vec<f64> = th.iter().map(|t| 3e-6 + 20e-6 * t.cos()).collect();
    let y: Vec<f64> = th.iter().map(|t| -1e-6 + 5e-6 * t.sin()).collect();
    let fig = paper::locus_figure("Locus of p1", "p1", &x, &y);
    let p = &fig.layout().expect("layout")[0];
    let sx = (p.x.hi - p.x.lo) / p.plot.w;
    let sy = (p.y.hi - p.y.lo) / p.plot.h;
    assert!(((sx - sy) / sx).abs() < 1e-9, "{sx} vs {sy} µm/px");
    // Given in m, drawn in µm: the axes cover the ellipse in micrometres, no common factor.
    assert!(p.x.lo <= -17.0 && p.x.hi >= 23.0, "{:?}", p.x);
    assert!(p.y.lo <= -6.0 && p.y.hi >= 4.0, "{:?}", p.y);
    assert!(p.x.hi - p.x.lo < 100.0, "{:?}", p.x);
    let svg = fig.to_svg().expect("svg");
    let doc = parse(&svg);
    let t = texts(&doc);
    assert!(t.iter().any(|s| s == "x [µm]") && t.iter().any(|s| s == "y [µm]"));
    assert!(t.iter().any(|s| s == "p1"));
    assert!(!t.iter().any(|s| s.starts_with("×1e")), "{t:?}");
}

#[test]
fn a_common_factor_sits_left_of_the_plot_clear_of_the_title() {
    // Values of order 1e-6 get a "×1e-6" factor; it must not overlap the panel title, which
    // stays within the plot's width (estimated text widths, as the layout makes room).
    let x: Vec<f64> = (0..50).map(f64::from).collect();
    let y: Vec<f64> = x.iter().map(|v| 1e-6 * v.sin()).collect();
    let title = "(b) A panel title long enough to reach the left edge of its plot area";
    let fig = Figure::row(
        "Two panels",
        vec![
            Chart::new("(a) left", "x [-]", "y [-]").with(Series::line("a", &x, &x)),
            Chart::new(title, "x [-]", "y [m]").with(Series::line("", &x, &y)),
        ],
    );
    let p = &fig.layout().expect("layout")[1];
    let svg = fig.to_svg().expect("svg");
    let doc = parse(&svg);
    let node = |s: &str| {
        doc.descendants()
            .find(|n| n.has_tag_name("text") && n.text() == Some(s))
            .unwrap_or_else(|| panic!("no text `{s}`"))
    };
    let attr = |n: roxmltree::Node<'_, '_>, a: &str| -> f64 {
        n.attribute(a).and_then(|v| v.parse().ok()).expect(a)
    };
    let factor = node("×1e-6");
    assert_eq!(factor.attribute("text-anchor"), Some("end"));
    // The factor ends left of the plot area, where the title (over the plot) never reaches.
    assert!(
        attr(factor, "x") < p.plot.x,
        "{} vs {}",
        attr(factor, "x"),
        p.plot.x
    );
    let t = node(title);
    let tx = attr(t, "x");
    match t.attribute("text-anchor") {
        Some("start") => assert!(tx >= p.plot.x),
        _ => assert!((tx - (p.plot.x + p.plot.w / 2.0)).abs() < 0.01),
    }
}

#[test]
fn a_row_gives_each_column_its_own_legend_margin() {
    // A long legend name in one panel of a row must not squash the other panel.
    let x: Vec<f64> = (0..50).map(f64::from).collect();
    let short = Chart::new("(a)", "x [-]", "y [-]").with(Series::line("p1", &x, &x));
    let long = Chart::new("(b)", "x [-]", "y [-]").with(Series::line(
        "a legend name of some fifty characters, drawn here",
        &x,
        &x,
    ));
    let fig = Figure::row("", vec![short.clone(), long]);
    let alone = Figure::row("", vec![short.clone(), short]);
    let (a, b) = (
        fig.layout().expect("layout"),
        alone.layout().expect("layout"),
    );
    assert_eq!(a[0].plot, b[0].plot);
    assert!(
        a[1].plot.w < b[1].plot.w - 200.0,
        "{:?} vs {:?}",
        a[1].plot,
        b[1].plot
    );
}

#[test]
fn zoom_column_shares_its_window_and_keeps_every_series() {
    // 40 mesh cycles stacked in two panels; the zoom column shows the last 5, every series
    // named in the legend once and drawn in both columns.
    let x: Vec<f64> = (0..4001).map(|i| i as f64 * 0.01).collect();
    let a: Vec<f64> = x
        .iter()
        .map(|t| (t * std::f64::consts::TAU).sin())
        .collect();
    let b: Vec<f64> = x
        .iter()
        .map(|t| (t * std::f64::consts::TAU).cos())
        .collect();
    let fig = paper::bearings_and_load_sharing_figure(
        "Zoom",
        paper::TimeAxis::MeshCycles(&x),
        &a,
        &b,
        &[("p1", &a), ("p2", &b)],
    );
    let window = paper::zoom_window(&x).expect("40 cycles get a zoom");
    assert!((window.0 - 35.0).abs() < 1e-9 && (window.1 - 40.0).abs() < 1e-9);
    assert_eq!(paper::zoom_window(&x[..900]), None, "9 cycles need none");
    let fig = paper::with_zoom(fig, window);
    let panels = fig.layout().expect("layout");
    assert_eq!(panels.len(), 6);
    for row in panels.chunks(2) {
        assert_eq!(row[0].x, panels[0].x, "whole run shares x");
        assert_eq!(row[1].x, panels[1].x, "zoom shares x");
        assert_eq!((row[1].x.lo, row[1].x.hi), window);
        assert!(row[1].plot.x > row[0].plot.right());
    }
    let svg = fig.to_svg().expect("svg");
    let doc = parse(&svg);
    let t = texts(&doc);
    for name in ["sun", "carrier", "p1", "p2"] {
        assert_eq!(
            t.iter().filter(|s| *s == name).count(),
            1,
            "legend `{name}`"
        );
    }
    // The x label once under each column.
    assert_eq!(
        t.iter().filter(|s| *s == paper::MESH_CYCLES_LABEL).count(),
        2
    );
    // Traces that may coincide get distinct patterns in the zoom: p1 solid, p2 dashed.
    let dashes = |name: &str| -> Vec<Option<String>> {
        doc.descendants()
            .filter(|n| n.has_tag_name("polyline") && n.attribute("data-name") == Some(name))
            .map(|n| n.attribute("stroke-dasharray").map(str::to_string))
            .collect()
    };
    let (p1, p2) = (dashes("p1"), dashes("p2"));
    assert!(p1.iter().all(Option::is_none), "p1 {p1:?}");
    assert!(p2.iter().any(Option::is_some), "p2 {p2:?}");
}

#[test]
fn trend_figure_has_markers_and_lines_for_each_quantity() {
    let e = [0.0, 25e-6, 50e-6];
    let sun = [1.0, 3.2, 5.9];
    let planet = [1.0, 1.1, 1.25];
    let fig = paper::trend_figure(
        "Position error, four planets",
        "Sun position error [m]",
        "Maximum relative to no error [-]",
        &e,
        &[("sun bearing", &sun), ("planet bearing", &planet)],
    );
    let svg = fig.to_svg().expect("svg");
    let doc = parse(&svg);
    for name in ["sun bearing", "planet bearing"] {
        let g = doc
            .descendants()
            .find(|n| {
                n.attribute("class") == Some("markers") && n.attribute("data-name") == Some(name)
            })
            .expect("marker group");
        assert_eq!(g.children().filter(|c| c.has_tag_name("circle")).count(), 3);
        assert_eq!(polyline_points(&doc, name).len(), 1);
    }
    let t = texts(&doc);
    assert!(t.iter().any(|s| s == "Sun position error [m]"));
    assert!(t.iter().any(|s| s == "Maximum relative to no error [-]"));
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let fig = Figure::single(Chart::new("bad", "x [s]", "y [N]").with(Series::line(
        "short",
        &[0.0, 1.0],
        &[1.0],
    )));
    let e = fig.to_svg().expect_err("length mismatch");
    assert_eq!(
        e.to_string(),
        "chart `bad`, series `short`: x has 2 points but y has 1"
    );
    let fig = Figure::single(Chart::new("r", "x [s]", "y [N]").y_range(1.0, 1.0));
    assert!(fig.to_png(None).is_err());
    assert!(
        Figure::single(Chart::new("s", "x", "y"))
            .with_size(10, 10)
            .to_svg()
            .is_err()
    );
    // Non-finite samples break the line instead of failing.
    let fig = Figure::single(Chart::new("nan", "x [s]", "y [N]").with(Series::line(
        "gappy",
        &[0.0, 1.0, 2.0, 3.0, 4.0],
        &[1.0, 2.0, f64::NAN, 2.0, 1.0],
    )));
    let svg = fig.to_svg().expect("svg");
    let doc = parse(&svg);
    assert_eq!(polyline_points(&doc, "gappy").len(), 2);
}

#[test]
fn markers_outside_a_fixed_range_are_dropped() {
    let fig = Figure::single(
        Chart::new("m", "x [m]", "y [-]")
            .x_range(0.0, 1.0)
            .y_range(0.0, 1.0)
            .with(Series::markers(
                "pts",
                &[0.0, 0.5, 1.5, 1.0],
                &[0.0, 0.5, 0.5, 2.0],
            )),
    );
    let svg = fig.to_svg().expect("svg");
    let doc = parse(&svg);
    let g = doc
        .descendants()
        .find(|n| n.attribute("data-name") == Some("pts"))
        .expect("marker group");
    // (0, 0) sits on the frame corner and is kept whole; (1.5, 0.5) and (1, 2) are outside.
    assert_eq!(g.children().filter(|c| c.has_tag_name("circle")).count(), 2);
}

#[test]
fn a_categorical_axis_labels_each_category_at_its_index() {
    // Reference: category k at x = k on an axis from -0.5 to n - 0.5 (closed form), every
    // category name drawn as a tick label, no numeric x tick labels.
    let names = ["sun position", "ring position", "planet radial"];
    let fig = Figure::single(
        Chart::new("categories", "Error", "Relative [-]")
            .x_categories(&names)
            .with(Series::line_markers(
                "q",
                &[0.0, 1.0, 2.0],
                &[1.0, 2.0, 1.5],
            )),
    );
    let layout = fig.layout().expect("layout");
    assert_eq!((layout[0].x.lo, layout[0].x.hi), (-0.5, 2.5));
    let svg = fig.to_svg().expect("svg");
    let t = texts(&parse(&svg));
    for n in names {
        assert!(t.iter().any(|s| s == n), "{n} missing from {t:?}");
    }
    assert!(!t.iter().any(|s| s == "0.5"), "numeric x ticks: {t:?}");
}
