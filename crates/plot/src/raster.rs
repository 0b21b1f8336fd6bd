//! Scene → RGB pixels with tiny-skia; text from TrueType glyph outlines (ttf-parser).

use super::PlotError;
use super::layout::{Anchor, Prim, Rect, Scene};
use std::path::{Path, PathBuf};
use tiny_skia::{
    Color, FillRule, LineCap, LineJoin, Mask, Paint, PathBuilder, Pixmap, Stroke, StrokeDash,
    Transform,
};

/// Environment variable naming a `.ttf` / `.otf` file to draw PNG text with.
pub const FONT_ENV: &str = "GEARBOX_TWIN_FONT";

/// Where [`Font::system`] looks, in order, after `$GEARBOX_TWIN_FONT`: DejaVu Sans as Debian's
/// `fonts-dejavu-core` installs it (and as other distributions do), then Liberation Sans.
pub const FONT_CANDIDATES: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu-sans-fonts/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
];

/// Points per stroked piece of a long polyline.
const CHUNK: usize = 32;

/// A TrueType / OpenType font held in memory, checked to parse.
#[derive(Clone)]
pub struct Font {
    data: Vec<u8>,
    source: String,
}

impl std::fmt::Debug for Font {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Font")
            .field("source", &self.source)
            .field("bytes", &self.data.len())
            .finish()
    }
}

impl Font {
    /// A font from bytes (`source` names it in errors).
    pub fn from_bytes(data: Vec<u8>, source: impl Into<String>) -> Result<Self, PlotError> {
        let source = source.into();
        match ttf_parser::Face::parse(&data, 0) {
            Ok(face) if face.units_per_em() > 0 && face.glyph_index('0').is_some() => {
                Ok(Self { data, source })
            }
            Ok(_) => Err(PlotError::FontParse {
                source_name: source,
                reason: "no glyph for '0'".into(),
            }),
            Err(e) => Err(PlotError::FontParse {
                source_name: source,
                reason: e.to_string(),
            }),
        }
    }

    pub fn from_file(path: &Path) -> Result<Self, PlotError> {
        let data = std::fs::read(path).map_err(|source| PlotError::FontRead {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_bytes(data, path.display().to_string())
    }

    /// `$GEARBOX_TWIN_FONT` when set (an error if it does not load: it was asked for), else
    /// the first of [`FONT_CANDIDATES`] that loads.
    pub fn system() -> Result<Self, PlotError> {
        if let Some(p) = std::env::var_os(FONT_ENV).filter(|p| !p.is_empty()) {
            return Self::from_file(&PathBuf::from(p));
        }
        FONT_CANDIDATES
            .iter()
            .find_map(|p| Self::from_file(Path::new(p)).ok())
            .ok_or_else(|| PlotError::NoFont {
                env: FONT_ENV,
                searched: FONT_CANDIDATES.join(", "),
            })
    }

    /// Where the font came from.
    pub fn source(&self) -> &str {
        &self.source
    }
}

struct Outline<'a> {
    pb: &'a mut PathBuilder,
    dx: f32,
}

impl ttf_parser::OutlineBuilder for Outline<'_> {
    fn move_to(&mut self, x: f32, y: f32) {
        self.pb.move_to(x + self.dx, y);
    }
    fn line_to(&mut self, x: f32, y: f32) {
        self.pb.line_to(x + self.dx, y);
    }
    fn quad_to(&mut self, x1: f32, y1: f32, x: f32, y: f32) {
        self.pb.quad_to(x1 + self.dx, y1, x + self.dx, y);
    }
    fn curve_to(&mut self, x1: f32, y1: f32, x2: f32, y2: f32, x: f32, y: f32) {
        self.pb
            .cubic_to(x1 + self.dx, y1, x2 + self.dx, y2, x + self.dx, y);
    }
    fn close(&mut self) {
        self.pb.close();
    }
}

fn paint(c: super::Rgb) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color_rgba8(c.0, c.1, c.2, 255);
    p.anti_alias = true;
    p
}

fn rect_path(r: &Rect) -> Option<tiny_skia::Path> {
    tiny_skia::Rect::from_xywh(r.x as f32, r.y as f32, r.w as f32, r.h as f32)
        .map(PathBuilder::from_rect)
}

/// Draws the scene; returns `width × height × 3` bytes of RGB, rows top to bottom.
pub(crate) fn render(scene: &Scene, font: Option<&Font>) -> Result<Vec<u8>, PlotError> {
    let canvas = PlotError::Canvas {
        width: scene.width,
        height: scene.height,
    };
    let mut pm = Pixmap::new(scene.width, scene.height).ok_or(canvas)?;
    pm.fill(Color::WHITE);
    let masks: Vec<Option<Mask>> = scene
        .clips
        .iter()
        .map(|r| {
            let mut m = Mask::new(scene.width, scene.height)?;
            m.fill_path(
                &rect_path(r)?,
                FillRule::Winding,
                false,
                Transform::identity(),
            );
            Some(m)
        })
        .collect();
    let mask = |clip: &Option<usize>| clip.and_then(|c| masks.get(c).and_then(|m| m.as_ref()));
    let face = font.and_then(|f| ttf_parser::Face::parse(&f.data, 0).ok());
    for p in &scene.prims {
        match p {
            Prim::Rect { r, fill, stroke } => {
                let Some(path) = rect_path(r) else { continue };
                if let Some(c) = fill {
                    pm.fill_path(
                        &path,
                        &paint(*c),
                        FillRule::Winding,
                        Transform::identity(),
                        None,
                    );
                }
                if let Some((c, w)) = stroke {
                    let s = Stroke {
                        width: *w as f32,
                        ..Stroke::default()
                    };
                    pm.stroke_path(&path, &paint(*c), &s, Transform::identity(), None);
                }
            }
            Prim::Line {
                points,
                colour,
                width,
                dash,
                clip,
                ..
            } => {
                let w = *width as f32;
                let dash = dash
                    .pattern(*width)
                    .and_then(|p| StrokeDash::new(p.iter().map(|&v| v as f32).collect(), 0.0));
                // Long polylines are stroked in short overlapping pieces: tiny-skia's
                // anti-aliased fill slows down sharply with the number of edges crossing one
                // row, which a dense trace (thousands of zigzags) maximises. Round caps join
                // the pieces; dashed lines stay whole so that the dash pattern runs on.
                let piece = if dash.is_some() { points.len() } else { CHUNK };
                let s = Stroke {
                    width: w,
                    line_cap: if points.len() > piece {
                        LineCap::Round
                    } else {
                        LineCap::Butt
                    },
                    line_join: LineJoin::Round,
                    dash,
                    ..Stroke::default()
                };
                let mut start = 0;
                while start + 1 < points.len() {
                    let end = (start + piece).min(points.len() - 1);
                    let mut pb = PathBuilder::with_capacity(end - start + 1, end - start + 1);
                    for (i, q) in points[start..=end].iter().enumerate() {
                        if i == 0 {
                            pb.move_to(q[0] as f32, q[1] as f32);
                        } else {
                            pb.line_to(q[0] as f32, q[1] as f32);
                        }
                    }
                    if let Some(path) = pb.finish() {
                        pm.stroke_path(
                            &path,
                            &paint(*colour),
                            &s,
                            Transform::identity(),
                            mask(clip),
                        );
                    }
                    start = end;
                }
            }
            Prim::Markers {
                points,
                colour,
                radius,
                clip,
                ..
            } => {
                let mut pb = PathBuilder::new();
                for q in points {
                    pb.push_circle(q[0] as f32, q[1] as f32, *radius as f32);
                }
                if let Some(path) = pb.finish() {
                    pm.fill_path(
                        &path,
                        &paint(*colour),
                        FillRule::Winding,
                        Transform::identity(),
                        mask(clip),
                    );
                }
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
                let Some(face) = &face else { continue };
                let mut pb = PathBuilder::new();
                let mut pen = 0.0f32;
                for ch in text.chars() {
                    let Some(g) = face.glyph_index(ch).or_else(|| face.glyph_index('?')) else {
                        continue;
                    };
                    let mut o = Outline {
                        pb: &mut pb,
                        dx: pen,
                    };
                    face.outline_glyph(g, &mut o);
                    pen += face.glyph_hor_advance(g).unwrap_or(0) as f32;
                }
                let Some(path) = pb.finish() else { continue };
                let scale = *size as f32 / face.units_per_em() as f32;
                let dx = match anchor {
                    Anchor::Start => 0.0,
                    Anchor::Middle => -0.5 * pen * scale,
                    Anchor::End => -pen * scale,
                };
                let mut t = Transform::from_translate(*x as f32, *y as f32);
                if *rotate {
                    t = t.pre_rotate(-90.0);
                }
                let t = t.pre_translate(dx, 0.0).pre_scale(scale, -scale);
                let pt = paint(*colour);
                pm.fill_path(&path, &pt, FillRule::Winding, t, None);
                if *bold {
                    // Embolden the regular face by stroking its outline (0.6 px wide).
                    let s = Stroke {
                        width: 0.6 / scale,
                        ..Stroke::default()
                    };
                    pm.stroke_path(&path, &pt, &s, t, None);
                }
            }
        }
    }
    // Opaque everywhere (white background), so premultiplied RGBA is plain RGBA.
    let rgba = pm.data();
    let mut rgb = Vec::with_capacity(rgba.len() / 4 * 3);
    for px in rgba.chunks_exact(4) {
        rgb.extend_from_slice(&px[..3]);
    }
    Ok(rgb)
}
