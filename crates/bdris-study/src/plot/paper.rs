//! A figure for a paper as vector PDF: plotters draws an SVG at IEEE column width
//! (3.5 in × 2.6 in, 8 pt serif text, thin lines), with a mark and a dash pattern per
//! curve so that it reads in greyscale, a legend with the marks, error bars, and no
//! title (the caption is the paper's); svg2pdf turns it into `NAME.pdf` with the bundled
//! DejaVu Serif embedded. svg2pdf (the typst project's converter: usvg + pdf-writer,
//! text kept as text) was chosen over rasterizing or a LaTeX run: it needs no tools on
//! the machine and writes a small, selectable-text PDF. For LaTeX documents the same
//! figure is also written as pgfplots (`pgf.rs`).

use super::style::{COLORS, Frame, legend_corner, subscripts, x_label_count, x_range, x_tick_text};
use crate::curve::CurvePoint;
use crate::sweep::Sweep;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

static FONT: Once = Once::new();
const SERIF: &[u8] = include_bytes!("../../assets/DejaVuSerif.ttf");

/// 3.5 in × 2.6 in at 72 units per inch (1 SVG unit = 1 pt in the PDF).
const SIZE: (u32, u32) = (252, 187);

/// Dash patterns (on, off) in pt; (0, 0) is solid.
const DASHES: [(u32, u32); 3] = [(0, 0), (4, 2), (1, 2)];

fn register() {
    FONT.call_once(|| {
        let _ = plotters::style::register_font("serif", FontStyle::Normal, SERIF);
    });
}

fn chart(svg: &mut String, s: &Sweep, points: &[CurvePoint], frame: &Frame) -> Result<(), String> {
    let root = SVGBackend::with_string(svg, SIZE).into_drawing_area();
    let e = |x: DrawingAreaErrorKind<std::io::Error>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let (x0, x1, pad) = x_range(s);
    let font = ("serif", 8).into_font();
    let mut c = ChartBuilder::on(&root)
        .margin(4)
        .x_label_area_size(24)
        .y_label_area_size(30)
        .build_cartesian_2d((x0 - pad)..(x1 + pad), frame.y0..frame.y1)
        .map_err(e)?;
    c.configure_mesh()
        .x_desc(subscripts(&s.x_label))
        .y_desc(subscripts(&frame.y_label))
        .label_style(font.clone())
        .axis_desc_style(font.clone())
        .light_line_style(WHITE)
        .bold_line_style(RGBColor(225, 225, 225))
        .x_labels(x_label_count(s))
        .x_label_formatter(&|v| x_tick_text(s, *v))
        .y_labels(6)
        .draw()
        .map_err(e)?;
    if frame.zero_line {
        c.draw_series(LineSeries::new(
            [(x0 - pad, 0.0), (x1 + pad, 0.0)],
            RGBColor(90, 90, 90).stroke_width(1),
        ))
        .map_err(e)?;
    }
    for (ci, label) in s.curves().iter().enumerate() {
        let color = RGBColor::from(COLORS[ci % COLORS.len()]);
        let style = ShapeStyle::from(&color).stroke_width(1);
        let (on, off) = DASHES[ci % DASHES.len()];
        let pts: Vec<&CurvePoint> = points.iter().filter(|p| p.series == ci).collect();
        let line = pts.iter().map(|p| (p.x, p.mean));
        let anno = if on == 0 {
            c.draw_series(LineSeries::new(line, style)).map_err(e)?
        } else {
            c.draw_series(DashedLineSeries::new(line, on, off, style))
                .map_err(e)?
        };
        let anno = anno.label(subscripts(label));
        // Marks: circle, triangle, square, cross by curve, in the legend too.
        let seg = move |x: i32, y: i32| {
            EmptyElement::at((x, y)) + PathElement::new(vec![(0, 0), (14, 0)], style)
        };
        let fill = style.filled();
        match ci % 4 {
            0 => {
                anno.legend(move |(x, y)| seg(x, y) + Circle::new((7, 0), 2, fill));
            }
            1 => {
                anno.legend(move |(x, y)| seg(x, y) + TriangleMarker::new((7, 0), 3, fill));
            }
            2 => {
                anno.legend(move |(x, y)| seg(x, y) + Rectangle::new([(5, -2), (9, 2)], fill));
            }
            _ => {
                anno.legend(move |(x, y)| seg(x, y) + Cross::new((7, 0), 2, style));
            }
        }
        c.draw_series(pts.iter().map(|p| {
            ErrorBar::new_vertical(p.x, p.mean - p.stderr, p.mean, p.mean + p.stderr, style, 3)
        }))
        .map_err(e)?;
        let at = |p: &&CurvePoint| EmptyElement::at((p.x, p.mean));
        match ci % 4 {
            0 => c
                .draw_series(pts.iter().map(|p| at(p) + Circle::new((0, 0), 2, fill)))
                .map_err(e)?,
            1 => c
                .draw_series(
                    pts.iter()
                        .map(|p| at(p) + TriangleMarker::new((0, 0), 3, fill)),
                )
                .map_err(e)?,
            2 => c
                .draw_series(
                    pts.iter()
                        .map(|p| at(p) + Rectangle::new([(-2, -2), (2, 2)], fill)),
                )
                .map_err(e)?,
            _ => c
                .draw_series(pts.iter().map(|p| at(p) + Cross::new((0, 0), 2, style)))
                .map_err(e)?,
        };
    }
    c.configure_series_labels()
        .position(legend_corner(points, (x0, x1), (frame.y0, frame.y1)).into())
        .background_style(WHITE.mix(0.9))
        .border_style(RGBColor(150, 150, 150))
        .label_font(("serif", 7).into_font())
        .margin(3)
        .legend_area_size(18)
        .draw()
        .map_err(e)?;
    root.present().map_err(e)?;
    Ok(())
}

/// Writes `stem.pdf`.
pub(super) fn draw_pdf(
    stem: &Path,
    s: &Sweep,
    points: &[CurvePoint],
    frame: Option<&Frame>,
) -> Result<(), String> {
    register();
    let own = Frame::of(s, points, 1.0, 1.25);
    let frame = frame.unwrap_or(&own);
    let mut svg = String::new();
    chart(&mut svg, s, points, frame)?;
    let pdf = svg_to_pdf(&svg)?;
    let path = stem.with_extension("pdf");
    crate::files::write_atomic(&path, &pdf)
}

/// An SVG (text in the bundled serif font) as PDF bytes.
fn svg_to_pdf(svg: &str) -> Result<Vec<u8>, String> {
    use svg2pdf::usvg;
    let mut db = usvg::fontdb::Database::new();
    db.load_font_data(SERIF.to_vec());
    db.set_serif_family("DejaVu Serif");
    db.set_sans_serif_family("DejaVu Serif");
    let opt = usvg::Options {
        fontdb: std::sync::Arc::new(db),
        font_family: "DejaVu Serif".into(),
        ..usvg::Options::default()
    };
    let tree = usvg::Tree::from_str(svg, &opt).map_err(|e| format!("SVG for the PDF: {e}"))?;
    svg2pdf::to_pdf(
        &tree,
        svg2pdf::ConversionOptions::default(),
        svg2pdf::PageOptions::default(),
    )
    .map_err(|e| format!("PDF: {e}"))
}
