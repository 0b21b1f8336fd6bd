//! SVG pictures of a gear mesh and of an element field (e.g. a loaded tooth's stress).

use super::mesher::GearMesh;
use std::fmt::Write;

/// Blue–white–red colour of `v` in [−1, 1].
fn colour(v: f64) -> String {
    let v = v.clamp(-1.0, 1.0);
    let (r, g, b) = if v >= 0.0 {
        (255.0, 255.0 * (1.0 - v), 255.0 * (1.0 - v))
    } else {
        (255.0 * (1.0 + v), 255.0 * (1.0 + v), 255.0)
    };
    format!("rgb({},{},{})", r as u8, g as u8, b as u8)
}

/// Draws the elements of the teeth `−window..=window` around tooth 0. With `field` (one value
/// per element, e.g. the major principal stress [Pa]) the elements are filled by value,
/// symmetric about zero; `title` is printed in the corner.
pub fn draw(gm: &GearMesh, window: i64, field: Option<&[f64]>, title: &str) -> String {
    let mut elements: Vec<usize> = Vec::new();
    for k in -window..=window {
        elements.extend(gm.sector_elements(k));
    }
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &e in &elements {
        for &n in &gm.mesh.elements[e] {
            let p = gm.mesh.nodes[n];
            x0 = x0.min(p[0]);
            x1 = x1.max(p[0]);
            y0 = y0.min(p[1]);
            y1 = y1.max(p[1]);
        }
    }
    let size = 900.0;
    let s = size / (x1 - x0).max(y1 - y0).max(1e-9);
    let tx = |p: [f64; 2]| ((p[0] - x0) * s + 20.0, (y1 - p[1]) * s + 40.0);
    let max = field
        .map(|f| elements.iter().map(|&e| f[e].abs()).fold(0.0, f64::max))
        .unwrap_or(1.0)
        .max(1e-300);
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{:.0}" height="{:.0}" font-family="sans-serif" font-size="14">"#,
        (x1 - x0) * s + 40.0,
        (y1 - y0) * s + 60.0
    );
    let _ = writeln!(out, r#"<text x="10" y="20">{title}</text>"#);
    // Boundary node order of a Q9 (corners and mid-sides, counter-clockwise in local ξ, η).
    const RING: [usize; 8] = [0, 1, 2, 5, 8, 7, 6, 3];
    for &e in &elements {
        let el = &gm.mesh.elements[e];
        let mut d = String::new();
        for (k, &i) in RING.iter().enumerate() {
            let (x, y) = tx(gm.mesh.nodes[el[i]]);
            let _ = write!(d, "{}{x:.2},{y:.2} ", if k == 0 { "M" } else { "L" });
        }
        let fill = field
            .map(|f| colour(f[e] / max))
            .unwrap_or_else(|| "none".into());
        let _ = writeln!(
            out,
            r#"<path d="{d}Z" fill="{fill}" stroke="black" stroke-width="0.3"/>"#
        );
    }
    if field.is_some() {
        let _ = writeln!(
            out,
            r#"<text x="10" y="36">colour scale ±{:.3} MPa (red tension, blue compression)</text>"#,
            max * 1e-6
        );
    }
    out.push_str("</svg>\n");
    out
}
