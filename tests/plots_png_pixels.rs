//! TEST GOAL: the PNG is a valid PNG of the requested size (decoded by the `png` crate, an
//! independent decoder that checks CRCs and zlib), pixels where a series is drawn have the
//! series colour exactly (centre of a 4 px line, centre of a 7 px marker: full coverage, no
//! anti-aliasing blend) and empty plot area is the background exactly; text is drawn with the
//! system font (DejaVu Sans from fonts-dejavu-core, installed by scripts/setup) and the PNG is
//! still written, without text, when there is no font.

use gearbox_twin::plot::{BACKGROUND, Chart, Figure, Font, PanelLayout, Rgb, Series, paper};

struct Image {
    width: u32,
    height: u32,
    rgb: Vec<u8>,
}

impl Image {
    fn at(&self, x: f64, y: f64) -> Rgb {
        let (x, y) = (x.floor() as usize, y.floor() as usize);
        let i = (y * self.width as usize + x) * 3;
        Rgb(self.rgb[i], self.rgb[i + 1], self.rgb[i + 2])
    }
}

fn decode(bytes: &[u8]) -> Image {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    let mut reader = png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .expect("PNG header");
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    let info = reader.next_frame(&mut buf).expect("PNG data");
    assert_eq!(info.color_type, png::ColorType::Rgb);
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    buf.truncate(info.buffer_size());
    Image {
        width: info.width,
        height: info.height,
        rgb: buf,
    }
}

const LINE: Rgb = Rgb(200, 30, 40);
const DOT: Rgb = Rgb(20, 150, 60);

fn figure() -> Figure {
    Figure::single(
        Chart::new("Pixels", "Time [s]", "Bearing force [N]")
            .x_range(0.0, 10.0)
            .y_range(0.0, 10.0)
            .with(
                Series::line("line", &[0.0, 10.0], &[5.0, 5.0])
                    .colour(LINE)
                    .width(4.0),
            )
            .with(Series::markers("dot", &[8.0], &[2.0]).colour(DOT)),
    )
    .with_size(1000, 600)
}

fn check_pixels(img: &Image, p: &PanelLayout) {
    // On the line (y = 5) at x = 3, and at the marker centre.
    assert_eq!(img.at(p.x.px(3.0), p.y.px(5.0)), LINE);
    assert_eq!(img.at(p.x.px(8.0), p.y.px(2.0)), DOT);
    // Empty: midway between grid lines, far from the line and the marker.
    let mid = |t: &[f64], k: usize| 0.5 * (t[k] + t[k + 1]);
    let (ex, ey) = (mid(&p.x_ticks, 0), mid(&p.y_ticks, p.y_ticks.len() - 2));
    assert!((ey - 5.0).abs() > 1.0 && (ex - 8.0).abs() > 1.0);
    assert_eq!(img.at(p.x.px(ex), p.y.px(ey)), BACKGROUND);
    // The figure's corner is background too.
    assert_eq!(img.at(2.0, 2.0), BACKGROUND);
}

#[test]
fn png_has_size_series_colours_and_background() {
    let fig = figure();
    let layout = fig.layout().expect("layout");
    for font in [None, Font::system().ok()] {
        let img = decode(&fig.to_png(font.as_ref()).expect("png"));
        assert_eq!((img.width, img.height), (1000, 600));
        check_pixels(&img, &layout[0]);
    }
    // Default paper figure size.
    let x = [0.0, 1.0, 2.0];
    let f = [1.0, 2.0, 1.5];
    let img = decode(
        &paper::bearing_forces_figure("p", &x, &[("p1", &f)])
            .to_png(None)
            .expect("png"),
    );
    assert_eq!((img.width, img.height), (1200, 700));
}

#[test]
fn text_is_drawn_with_the_system_font() {
    let font = Font::system().expect("scripts/setup installs fonts-dejavu-core");
    let fig = figure();
    let p = &fig.layout().expect("layout")[0];
    let with = decode(&fig.to_png(Some(&font)).expect("png"));
    let without = decode(&fig.to_png(None).expect("png"));
    // The panel title sits centred above the plot area: ink there only with the font.
    let inked = |img: &Image| {
        let (cx, y) = (p.plot.x + p.plot.w / 2.0, p.plot.y - 14.0);
        (-30..30)
            .flat_map(|dx| (-6..6).map(move |dy| (dx, dy)))
            .filter(|&(dx, dy)| img.at(cx + dx as f64, y + dy as f64) != BACKGROUND)
            .count()
    };
    assert!(inked(&with) > 20, "no title pixels with the font");
    assert_eq!(inked(&without), 0);
}

#[test]
fn missing_or_bad_font_is_an_error_and_the_png_is_still_written() {
    let e = Font::from_file(std::path::Path::new("/nonexistent/font.ttf")).expect_err("missing");
    assert!(e.to_string().contains("/nonexistent/font.ttf"), "{e}");
    let e = Font::from_bytes(b"not a font".to_vec(), "junk").expect_err("junk");
    assert!(
        e.to_string().starts_with("font junk: not a TrueType"),
        "{e}"
    );

    let dir = tempfile::tempdir().expect("tempdir");
    let stem = dir.path().join("fig");
    let w = figure().write_with_font(&stem, None).expect("write");
    assert!(w.png_text.is_err());
    assert_eq!(w.svg, dir.path().join("fig.svg"));
    let img = decode(&std::fs::read(&w.png).expect("png file"));
    assert_eq!((img.width, img.height), (1000, 600));
    assert!(
        std::fs::read_to_string(&w.svg)
            .expect("svg")
            .contains("Bearing force [N]")
    );
}

#[test]
fn write_uses_the_system_font() {
    let dir = tempfile::tempdir().expect("tempdir");
    let w = figure().write(&dir.path().join("fig")).expect("write");
    assert_eq!(w.png_text, Ok(()));
    let bytes = std::fs::read(&w.png).expect("png");
    // A chart is mostly flat colour: the file stays small.
    assert!(bytes.len() < 100_000, "{} bytes", bytes.len());
}
