//! SVG drawing of the gear set in its assembled position: sun, every planet and the ring, with
//! base and operating pitch circles, plus an enlarged view of planet 1's two meshes.

use super::{Gear, GearSet};
use std::fmt::Write;

fn polyline(points: impl Iterator<Item = [f64; 2]>, style: &str) -> String {
    let mut d = String::new();
    for (i, p) in points.enumerate() {
        // SVG's y axis points down; mirror so the drawing reads like the paper's Fig. 1 frame.
        let _ = write!(
            d,
            "{}{:.3},{:.3} ",
            if i == 0 { "M" } else { "L" },
            p[0] * 1e3,
            -p[1] * 1e3
        );
    }
    format!("<path d=\"{d}Z\" {style}/>\n")
}

fn circle(c: [f64; 2], r: f64, style: &str) -> String {
    format!(
        "<circle cx=\"{:.4}\" cy=\"{:.4}\" r=\"{:.4}\" {style}/>\n",
        c[0] * 1e3,
        -c[1] * 1e3,
        r * 1e3
    )
}

/// The gear outline placed with its tooth 0 axis at `rotation` about `centre`.
fn placed(gear: &Gear, centre: [f64; 2], rotation: f64) -> impl Iterator<Item = [f64; 2]> {
    let (s, c) = rotation.sin_cos();
    gear.outline(24).into_iter().map(move |p| {
        [
            centre[0] + c * p[0] - s * p[1],
            centre[1] + s * p[0] + c * p[1],
        ]
    })
}

fn scene(set: &GearSet) -> String {
    let mut body = String::new();
    let stroke = "stroke=\"#223\" stroke-width=\"0.03\"";
    let sun_style = format!("fill=\"#e3b66f\" {stroke}");
    let planet_style = format!("fill=\"#9cc3e6\" {stroke}");
    let steel = format!("fill=\"#c9d3de\" {stroke}");
    let thin = "fill=\"none\" stroke=\"#a33\" stroke-width=\"0.05\" stroke-dasharray=\"0.6,0.4\"";
    // Ring: annulus between the rim and the tooth outline (even-odd fill).
    let ring_teeth: String = polyline(
        placed(
            &set.ring,
            [0.0, 0.0],
            set.ring_space_axis_angle + set.ring.angular_pitch() / 2.0,
        ),
        "",
    );
    let rim = set.ring.body_radius * 1e3;
    let ring_d = ring_teeth
        .trim_start_matches("<path d=\"")
        .split('"')
        .next()
        .unwrap_or("")
        .to_string();
    let _ = writeln!(
        body,
        "<path fill-rule=\"evenodd\" d=\"M{rim:.4},0 A{rim:.4},{rim:.4} 0 1 0 {:.4},0 A{rim:.4},{rim:.4} 0 1 0 {rim:.4},0 Z {ring_d}\" {steel}/>",
        -rim
    );
    body += &polyline(placed(&set.sun, [0.0, 0.0], 0.0), &sun_style);
    body += &circle(
        [0.0, 0.0],
        set.sun.body_radius,
        "fill=\"white\" stroke=\"#223\" stroke-width=\"0.08\"",
    );
    body += &circle([0.0, 0.0], set.sun.base_radius, thin);
    for p in &set.planets {
        let c = [
            set.centre_distance * p.angle.cos(),
            set.centre_distance * p.angle.sin(),
        ];
        body += &polyline(placed(&set.planet, c, p.tooth_axis_angle), &planet_style);
        body += &circle(
            c,
            set.planet.body_radius,
            "fill=\"white\" stroke=\"#223\" stroke-width=\"0.08\"",
        );
        body += &circle(c, set.planet.base_radius, thin);
        body += &circle(
            c,
            set.sun_planet.planet_pitch_radius,
            "fill=\"none\" stroke=\"#36a\" stroke-width=\"0.05\"",
        );
        let _ = writeln!(
            body,
            "<text x=\"{:.3}\" y=\"{:.3}\" font-size=\"6\" text-anchor=\"middle\" font-family=\"sans-serif\">p{}</text>",
            c[0] * 1e3,
            -c[1] * 1e3 + 2.0,
            p.index
        );
    }
    body += &circle([0.0, 0.0], set.ring.base_radius, thin);
    body
}

/// A standalone SVG document: the whole set (left) and planet 1's two meshes enlarged around
/// their pitch points (right: sun–planet above, ring–planet below).
pub fn draw(set: &GearSet) -> String {
    let body = scene(set);
    let rim = set.ring.body_radius * 1e3 * 1.02;
    let sun_pitch = set.sun.base_radius / set.sun_planet.pressure_angle.cos() * 1e3;
    let ring_pitch = set.ring.base_radius / set.ring_planet.pressure_angle.cos() * 1e3;
    let half = 14.0; // half-width of a detail view [mm]
    let detail = |y: f64, centre: f64, label: &str| {
        format!(
            "<text x=\"700\" y=\"{:.0}\" font-size=\"16\" font-family=\"sans-serif\">{label}</text>\n\
<svg x=\"700\" y=\"{:.0}\" width=\"640\" height=\"300\" viewBox=\"{:.3} {:.3} {:.3} {:.3}\"><use href=\"#scene\"/></svg>\n",
            y + 16.0,
            y + 24.0,
            centre - half,
            -half * 300.0 / 640.0,
            2.0 * half,
            2.0 * half * 300.0 / 640.0
        )
    };
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"1360\" height=\"720\" viewBox=\"0 0 1360 720\">\n\
<defs><g id=\"scene\">\n{body}</g></defs>\n\
<rect width=\"1360\" height=\"720\" fill=\"white\"/>\n\
<text x=\"20\" y=\"30\" font-size=\"18\" font-family=\"sans-serif\">{n} planets, operating centre distance {a:.3} mm, assembled position (dashed: base circles; blue: planet pitch circle)</text>\n\
<svg x=\"0\" y=\"50\" width=\"660\" height=\"660\" viewBox=\"{x0:.3} {x0:.3} {w:.3} {w:.3}\"><use href=\"#scene\"/></svg>\n\
{d1}{d2}</svg>\n",
        n = set.planets.len(),
        a = set.centre_distance * 1e3,
        x0 = -rim,
        w = 2.0 * rim,
        d1 = detail(
            50.0,
            sun_pitch,
            "planet 1 – sun mesh at the pitch point (28 mm wide)"
        ),
        d2 = detail(
            390.0,
            ring_pitch,
            "planet 1 – ring mesh at the pitch point (28 mm wide)"
        ),
    )
}
