//! Scene → SVG 1.1 text. Data series are `<polyline class="series" data-name="…">` and
//! `<g class="markers" data-name="…">`, so that tests and scripts can find them.

use super::layout::{Anchor, Prim, Scene};
use std::fmt::Write;

/// `&`, `<`, `>`, `"` and `'` as entities.
pub(crate) fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

fn clip_attr(clip: Option<usize>) -> String {
    clip.map(|c| format!(" clip-path=\"url(#clip{c})\""))
        .unwrap_or_default()
}

fn series_attr(class: &str, series: &Option<String>) -> String {
    series
        .as_ref()
        .map(|n| format!(" class=\"{class}\" data-name=\"{}\"", escape(n)))
        .unwrap_or_default()
}

pub(crate) fn write(scene: &Scene) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"DejaVu Sans, Verdana, sans-serif\">",
        w = scene.width,
        h = scene.height
    );
    out.push_str("<defs>\n");
    for (i, r) in scene.clips.iter().enumerate() {
        let _ = writeln!(
            out,
            "<clipPath id=\"clip{i}\"><rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\"/></clipPath>",
            r.x, r.y, r.w, r.h
        );
    }
    out.push_str("</defs>\n");
    for p in &scene.prims {
        match p {
            Prim::Rect { r, fill, stroke } => {
                let fill = fill.map(|c| c.hex()).unwrap_or_else(|| "none".into());
                let stroke = stroke
                    .map(|(c, w)| format!(" stroke=\"{}\" stroke-width=\"{w}\"", c.hex()))
                    .unwrap_or_default();
                let _ = writeln!(
                    out,
                    "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"{fill}\"{stroke}/>",
                    r.x, r.y, r.w, r.h
                );
            }
            Prim::Line {
                points,
                colour,
                width,
                dash,
                clip,
                series,
            } => {
                let mut pts = String::with_capacity(points.len() * 14);
                for (i, p) in points.iter().enumerate() {
                    let _ = write!(
                        pts,
                        "{}{:.2},{:.2}",
                        if i == 0 { "" } else { " " },
                        p[0],
                        p[1]
                    );
                }
                let dash = match dash.pattern(*width) {
                    Some(p) => {
                        let p: Vec<String> = p.iter().map(|v| format!("{v:.1}")).collect();
                        format!(" stroke-dasharray=\"{}\"", p.join(","))
                    }
                    None => String::new(),
                };
                let _ = writeln!(
                    out,
                    "<polyline{} points=\"{pts}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{width}\" stroke-linejoin=\"round\" stroke-linecap=\"butt\"{dash}{}/>",
                    series_attr("series", series),
                    colour.hex(),
                    clip_attr(*clip)
                );
            }
            Prim::Markers {
                points,
                colour,
                radius,
                clip,
                series,
            } => {
                let _ = writeln!(
                    out,
                    "<g{} fill=\"{}\"{}>",
                    series_attr("markers", series),
                    colour.hex(),
                    clip_attr(*clip)
                );
                for p in points {
                    let _ = writeln!(
                        out,
                        "<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"{radius}\"/>",
                        p[0], p[1]
                    );
                }
                out.push_str("</g>\n");
            }
            Prim::Text {
                x,
                y,
                text,
                size,
                anchor,
                rotate,
                colour,
                bold,
            } => {
                let anchor = match anchor {
                    Anchor::Start => "start",
                    Anchor::Middle => "middle",
                    Anchor::End => "end",
                };
                let rotate = if *rotate {
                    format!(" transform=\"rotate(-90 {x:.2} {y:.2})\"")
                } else {
                    String::new()
                };
                let weight = if *bold { " font-weight=\"bold\"" } else { "" };
                let _ = writeln!(
                    out,
                    "<text x=\"{x:.2}\" y=\"{y:.2}\" font-size=\"{size}\" text-anchor=\"{anchor}\" fill=\"{}\"{weight}{rotate}>{}</text>",
                    colour.hex(),
                    escape(text)
                );
            }
        }
    }
    out.push_str("</svg>\n");
    out
}
