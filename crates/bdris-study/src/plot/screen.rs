//! Screen plots (SVG and PNG, plotters) of a figure's aggregated points: labelled axes with
//! units, a legend, ±1 standard-error bars, one colour and marker per series; 640×480 px,
//! which reads well at paper column width.

use super::style::{COLORS, Frame, legend_corner, subscripts, x_label_count, x_range, x_tick_text};
use crate::curve::CurvePoint;
use crate::sweep::Sweep;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

static FONT: Once = Once::new();

/// The TTF shipped with the crate (DejaVu Sans, see assets/DejaVuSans-LICENSE.txt):
/// PNG text needs a font and a fresh machine may have none.
fn register_font() {
    FONT.call_once(|| {
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            include_bytes!("../../assets/DejaVuSans.ttf"),
        );
    });
}

fn chart<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    s: &Sweep,
    points: &[CurvePoint],
    frame: &Frame,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let (x0, x1, pad) = x_range(s);
    let caption = subscripts(&if s.fig == 0 {
        s.title.clone()
    } else {
        format!("Fig. {}: {}", s.fig, s.title)
    });
    // A long title (the outage figures') shrinks rather than running off the canvas.
    let caption_size = if caption.chars().count() > 60 { 15 } else { 18 };
    let mut c = ChartBuilder::on(&root)
        .caption(&caption, ("sans-serif", caption_size))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d((x0 - pad)..(x1 + pad), frame.y0..frame.y1)
        .map_err(e)?;
    c.configure_mesh()
        .x_desc(subscripts(&s.x_label))
        .y_desc(subscripts(&frame.y_label))
        .x_labels(x_label_count(s))
        .x_label_formatter(&|v| x_tick_text(s, *v))
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 14))
        .draw()
        .map_err(e)?;
    if frame.zero_line {
        c.draw_series(LineSeries::new(
            [(x0 - pad, 0.0), (x1 + pad, 0.0)],
            BLACK.mix(0.6).stroke_width(1),
        ))
        .map_err(e)?;
    }
    for (si, label) in s.curves().iter().enumerate() {
        let color = RGBColor::from(COLORS[si % COLORS.len()]);
        let pts: Vec<&CurvePoint> = points.iter().filter(|p| p.series == si).collect();
        let style = ShapeStyle::from(&color).stroke_width(2);
        // Dashes distinguish series beyond the palette (and in grey-scale print).
        let line = pts.iter().map(|p| (p.x, p.mean));
        if si / COLORS.len() == 0 {
            c.draw_series(LineSeries::new(line, style)).map_err(e)?
        } else {
            c.draw_series(DashedLineSeries::new(line, 6, 4, style))
                .map_err(e)?
        }
        .label(subscripts(label))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        c.draw_series(pts.iter().map(|p| {
            ErrorBar::new_vertical(p.x, p.mean - p.stderr, p.mean, p.mean + p.stderr, style, 6)
        }))
        .map_err(e)?;
        match si % 3 {
            0 => c
                .draw_series(
                    pts.iter()
                        .map(|p| Circle::new((p.x, p.mean), 4, style.filled())),
                )
                .map_err(e)?,
            1 => c
                .draw_series(
                    pts.iter()
                        .map(|p| TriangleMarker::new((p.x, p.mean), 5, style.filled())),
                )
                .map_err(e)?,
            _ => c
                .draw_series(pts.iter().map(|p| Cross::new((p.x, p.mean), 4, style)))
                .map_err(e)?,
        };
    }
    c.configure_series_labels()
        .position(legend_corner(points, (x0, x1), (frame.y0, frame.y1)).into())
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 12))
        .draw()
        .map_err(e)?;
    root.present().map_err(e)?;
    Ok(())
}

/// Writes `stem.svg` and `stem.png`.
pub(super) fn draw(
    stem: &Path,
    s: &Sweep,
    points: &[CurvePoint],
    frame: Option<&Frame>,
) -> Result<(), String> {
    register_font();
    let own = Frame::of(s, points, 1.05, 1.3);
    let frame = frame.unwrap_or(&own);
    let svg = stem.with_extension("svg");
    let mut text = String::new();
    chart(
        SVGBackend::with_string(&mut text, (640, 480)).into_drawing_area(),
        s,
        points,
        frame,
    )
    .map_err(|e| format!("{}: {e}", svg.display()))?;
    crate::files::write_atomic(&svg, text.as_bytes())?;
    // The bitmap backend encodes and writes the file itself (by its extension, which the
    // temporary name keeps).
    let png = stem.with_extension("png");
    crate::files::write_with(&png, |tmp| {
        chart(
            BitMapBackend::new(tmp, (640, 480)).into_drawing_area(),
            s,
            points,
            frame,
        )
        .map_err(|e| format!("{}: {e}", png.display()))
    })
}
