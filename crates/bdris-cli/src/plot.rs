//! SVG and PNG plots of a figure's aggregated points (plotters): labelled axes with units,
//! a legend, ±1 standard-error bars, one colour and marker per series; 640×480 px, which
//! reads well at paper column width.

use crate::aggregate::Point;
use crate::sweeps::Sweep;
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
            include_bytes!("../assets/DejaVuSans.ttf"),
        );
    });
}

/// A label with its subscripts as Unicode subscript letters (P_max → Pₘₐₓ, R_min → Rₘᵢₙ,
/// ΔH_m → ΔHₘ): the plot fonts (DejaVu) have them, and plotters draws text as it is.
pub(crate) fn subscripts(label: &str) -> String {
    const SUBS: [(&str, &str); 6] = [
        ("P_max", "Pₘₐₓ"),
        ("R_min", "Rₘᵢₙ"),
        ("ΔH_m", "ΔHₘ"),
        ("Δh_m", "Δhₘ"),
        ("δ_m", "δₘ"),
        ("h_m", "hₘ"),
    ];
    SUBS.iter()
        .fold(label.to_string(), |t, (from, to)| t.replace(from, to))
}

/// How many x labels to ask plotters for: every point when there are few.
pub(crate) fn x_label_count(s: &Sweep) -> usize {
    if s.x.len() <= 8 { s.x.len() } else { 6 }
}

/// An x tick's text: integers where the sweep's x are integers (no 2.5 antennas: such a
/// tick is left blank), otherwise plain decimals (0.02, never 2·10⁻²).
pub(crate) fn x_tick_text(s: &Sweep, v: f64) -> String {
    if s.x.iter().all(|x| x.fract() == 0.0) {
        if (v - v.round()).abs() < 1e-9 {
            format!("{}", v.round() as i64)
        } else {
            String::new()
        }
    } else {
        let t = format!("{v:.3}");
        t.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// The smallest and largest x of a sweep and the 3 % padding of the axis around them.
pub(crate) fn x_range(s: &Sweep) -> (f64, f64, f64) {
    let (x0, x1) =
        s.x.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |a, &x| {
                (a.0.min(x), a.1.max(x))
            });
    (x0, x1, ((x1 - x0) * 0.03).max(1e-9))
}

/// The top of the y axis: `outage_top` for an outage figure (a probability: a fixed axis
/// keeps an all-zero curve readable), else the highest error bar times `headroom` (room
/// for the legend).
pub(crate) fn y_max(s: &Sweep, points: &[Point], outage_top: f64, headroom: f64) -> f64 {
    if matches!(s.kind, crate::sweeps::Kind::Outage(_)) {
        outage_top
    } else {
        points
            .iter()
            .map(|p| p.mean + p.stderr)
            .fold(0.0f64, f64::max)
            .max(1e-6)
            * headroom
    }
}

/// Okabe–Ito colours (distinguishable with colour-vision deficiencies).
pub(crate) const COLORS: [RGBColor; 6] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(230, 159, 0),
];

fn chart<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    s: &Sweep,
    points: &[Point],
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let (x0, x1, pad) = x_range(s);
    let ymax = y_max(s, points, 1.05, 1.3);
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
        .build_cartesian_2d((x0 - pad)..(x1 + pad), 0.0..ymax)
        .map_err(e)?;
    c.configure_mesh()
        .x_desc(subscripts(&s.x_label))
        .y_desc(s.kind.y_label())
        .x_labels(x_label_count(s))
        .x_label_formatter(&|v| x_tick_text(s, *v))
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 14))
        .draw()
        .map_err(e)?;
    for (si, label) in s.curves().iter().enumerate() {
        let color = COLORS[si % COLORS.len()];
        let pts: Vec<&Point> = points.iter().filter(|p| p.series == si).collect();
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
        .position(legend_corner(points, (x0, x1), ymax))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 12))
        .draw()
        .map_err(e)?;
    root.present().map_err(e)?;
    Ok(())
}

/// The legend position (a corner, or the middle of a side) whose region of the plot holds
/// the fewest data points (error bars included), so the legend hides as little as
/// possible; corners win ties.
pub(crate) fn legend_corner(
    points: &[Point],
    (x0, x1): (f64, f64),
    ymax: f64,
) -> SeriesLabelPosition {
    // (position, left half?, band of the y axis as fractions of ymax)
    let candidates = [
        (SeriesLabelPosition::UpperLeft, true, (0.55, 1.0)),
        (SeriesLabelPosition::LowerRight, false, (0.0, 0.45)),
        (SeriesLabelPosition::UpperRight, false, (0.55, 1.0)),
        (SeriesLabelPosition::LowerLeft, true, (0.0, 0.45)),
        (SeriesLabelPosition::MiddleRight, false, (0.3, 0.7)),
        (SeriesLabelPosition::MiddleLeft, true, (0.3, 0.7)),
    ];
    let count = |left: bool, (b0, b1): (f64, f64)| {
        points
            .iter()
            .filter(|p| {
                let fx = (p.x - x0) / (x1 - x0).max(1e-12);
                let in_x = if left { fx <= 0.5 } else { fx >= 0.5 };
                let (lo, hi) = ((p.mean - p.stderr) / ymax, (p.mean + p.stderr) / ymax);
                in_x && hi >= b0 && lo <= b1
            })
            .count()
    };
    candidates
        .into_iter()
        .min_by_key(|c| count(c.1, c.2))
        .map(|c| c.0)
        .unwrap_or(SeriesLabelPosition::LowerRight)
}

/// Writes `stem.svg` and `stem.png` (screen), and for a paper `stem.pdf` (vector, column
/// width) and `stem.tex` (pgfplots).
pub fn draw(stem: &Path, s: &Sweep, points: &[Point]) -> Result<(), String> {
    register_font();
    let tex = stem.with_extension("tex");
    std::fs::write(&tex, crate::pgf::picture(s, points))
        .map_err(|e| format!("{}: {e}", tex.display()))?;
    crate::paper::draw_pdf(stem, s, points)?;
    let svg = stem.with_extension("svg");
    chart(
        SVGBackend::new(&svg, (640, 480)).into_drawing_area(),
        s,
        points,
    )
    .map_err(|e| format!("{}: {e}", svg.display()))?;
    let png = stem.with_extension("png");
    chart(
        BitMapBackend::new(&png, (640, 480)).into_drawing_area(),
        s,
        points,
    )
    .map_err(|e| format!("{}: {e}", png.display()))?;
    Ok(())
}
