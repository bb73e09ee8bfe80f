//! The style every back end shares (screen PNG/SVG, paper PDF, pgfplots): colours,
//! subscripts in labels, x ticks, axis ranges and where the legend goes.

use crate::curve::CurvePoint;
use crate::sweep::{Kind, Sweep, XAxis};

/// A label with its subscripts as Unicode subscript letters (P_max → Pₘₐₓ, R_min → Rₘᵢₙ,
/// ΔH_m → ΔHₘ): the plot fonts (DejaVu) have them, and plotters draws text as it is.
#[cfg_attr(not(feature = "plots"), allow(dead_code))] // the PNG/SVG/PDF back ends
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

/// A sweep plotted against its points' tunable impedances ([`XAxis::Impedances`]): the
/// points at x = log₂(impedances) (`log2`, for the PNG, SVG and PDF, whose ticks then
/// read 2^x: [`x_tick_text`]) or at the impedances (pgfplots draws the log axis itself),
/// and the sweep's x the distinct values, so every range and tick rule applies. Points
/// without a surface (0 impedances) have no place on the axis and are left out.
pub(crate) fn on_impedance_axis(
    s: &Sweep,
    points: &[CurvePoint],
    log2: bool,
) -> (Sweep, Vec<CurvePoint>) {
    let at = |p: &CurvePoint| {
        let n = p.impedances as f64;
        if log2 { n.log2() } else { n }
    };
    let pts: Vec<CurvePoint> = points
        .iter()
        .filter(|p| p.impedances > 0)
        .map(|p| CurvePoint {
            x: at(p),
            ..p.clone()
        })
        .collect();
    let mut xs: Vec<f64> = pts.iter().map(|p| p.x).collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    if xs.is_empty() {
        xs.push(0.0);
    }
    (Sweep { x: xs, ..s.clone() }, pts)
}

/// How many x labels to ask plotters for: every point when there are few; on an
/// impedance axis one per power of two.
#[cfg_attr(not(feature = "plots"), allow(dead_code))] // the PNG/SVG/PDF back ends
pub(crate) fn x_label_count(s: &Sweep) -> usize {
    if s.x_axis == XAxis::Impedances {
        let (x0, x1, _) = x_range(s);
        return (x1.floor() - x0.ceil()) as usize + 1;
    }
    if s.x.len() <= 8 { s.x.len() } else { 6 }
}

/// An x tick's text: integers where the sweep's x are integers (no 2.5 antennas: such a
/// tick is left blank), otherwise plain decimals (0.02, never 2·10⁻²); on an impedance
/// axis (x = log₂ of the count) the powers of two, 2^x.
#[cfg_attr(not(feature = "plots"), allow(dead_code))] // the PNG/SVG/PDF back ends
pub(crate) fn x_tick_text(s: &Sweep, v: f64) -> String {
    if s.x_axis == XAxis::Impedances {
        return if (v - v.round()).abs() < 1e-9 {
            format!("{}", 2f64.powi(v.round() as i32))
        } else {
            String::new()
        };
    }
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
pub(crate) fn y_max(s: &Sweep, points: &[CurvePoint], outage_top: f64, headroom: f64) -> f64 {
    if matches!(s.kind, Kind::Outage(_)) {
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

/// The y axis of a panel: its label and range.
#[derive(Clone, Debug)]
pub(crate) struct Frame {
    pub y_label: String,
    pub y0: f64,
    pub y1: f64,
    /// Draw a line at y = 0 (a gain panel: the sign is the point).
    pub zero_line: bool,
}

impl Frame {
    /// A figure's own axis: from 0 to [`y_max`]; against the tunable impedances, the
    /// band of the curves (the architectures differ by a few per cent, invisible from 0),
    /// `headroom` − 1 of it above for the legend.
    pub(crate) fn of(s: &Sweep, points: &[CurvePoint], outage_top: f64, headroom: f64) -> Self {
        if s.x_axis == XAxis::Impedances && !points.is_empty() {
            let lo = points
                .iter()
                .map(|p| p.mean - p.stderr)
                .fold(f64::INFINITY, f64::min);
            let hi = points
                .iter()
                .map(|p| p.mean + p.stderr)
                .fold(f64::NEG_INFINITY, f64::max);
            let span = (hi - lo).max(1e-6 * hi.abs().max(1.0));
            let y0 = (lo - 0.1 * span).max(0.0);
            return Frame {
                y_label: s.kind.y_label().to_string(),
                y0,
                y1: hi + (headroom - 1.0) * 2.0 * (hi - y0),
                zero_line: false,
            };
        }
        Frame {
            y_label: s.kind.y_label().to_string(),
            y0: 0.0,
            y1: y_max(s, points, outage_top, headroom),
            zero_line: false,
        }
    }

    /// A gain panel's axis: 0 and every error bar inside, `headroom` above for the
    /// legend.
    pub(crate) fn gain(y_label: &str, points: &[CurvePoint], headroom: f64) -> Self {
        let lo = points
            .iter()
            .map(|p| p.mean - p.stderr)
            .fold(0.0f64, f64::min);
        let hi = points
            .iter()
            .map(|p| p.mean + p.stderr)
            .fold(0.0f64, f64::max);
        let span = (hi - lo).max(1e-6);
        Frame {
            y_label: y_label.to_string(),
            y0: if lo < 0.0 { lo - 0.05 * span } else { 0.0 },
            y1: hi + (headroom - 1.0) * span,
            zero_line: true,
        }
    }
}

/// An sRGB colour (red, green, blue).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Rgb(pub u8, pub u8, pub u8);

/// Okabe–Ito colours (distinguishable with colour-vision deficiencies).
pub(crate) const COLORS: [Rgb; 6] = [
    Rgb(0, 114, 178),
    Rgb(213, 94, 0),
    Rgb(0, 158, 115),
    Rgb(204, 121, 167),
    Rgb(86, 180, 233),
    Rgb(230, 159, 0),
];

/// Where a legend goes: a corner, or the middle of the left or right side.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Corner {
    UpperLeft,
    UpperRight,
    LowerLeft,
    LowerRight,
    MiddleLeft,
    MiddleRight,
}

#[cfg(feature = "plots")]
impl From<Rgb> for plotters::prelude::RGBColor {
    fn from(c: Rgb) -> Self {
        plotters::prelude::RGBColor(c.0, c.1, c.2)
    }
}

#[cfg(feature = "plots")]
impl From<Corner> for plotters::prelude::SeriesLabelPosition {
    fn from(c: Corner) -> Self {
        use plotters::prelude::SeriesLabelPosition as P;
        match c {
            Corner::UpperLeft => P::UpperLeft,
            Corner::UpperRight => P::UpperRight,
            Corner::LowerLeft => P::LowerLeft,
            Corner::LowerRight => P::LowerRight,
            Corner::MiddleLeft => P::MiddleLeft,
            Corner::MiddleRight => P::MiddleRight,
        }
    }
}

/// The legend position (a corner, or the middle of a side) whose region of the plot holds
/// the fewest data points (error bars included), so the legend hides as little as
/// possible; corners win ties.
pub(crate) fn legend_corner(
    points: &[CurvePoint],
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Corner {
    // (position, left half?, band of the y axis as fractions of its span)
    let candidates = [
        (Corner::UpperLeft, true, (0.55, 1.0)),
        (Corner::LowerRight, false, (0.0, 0.45)),
        (Corner::UpperRight, false, (0.55, 1.0)),
        (Corner::LowerLeft, true, (0.0, 0.45)),
        (Corner::MiddleRight, false, (0.3, 0.7)),
        (Corner::MiddleLeft, true, (0.3, 0.7)),
    ];
    let count = |left: bool, (b0, b1): (f64, f64)| {
        points
            .iter()
            .filter(|p| {
                let fx = (p.x - x0) / (x1 - x0).max(1e-12);
                let in_x = if left { fx <= 0.5 } else { fx >= 0.5 };
                let (lo, hi) = (
                    (p.mean - p.stderr - y0) / (y1 - y0),
                    (p.mean + p.stderr - y0) / (y1 - y0),
                );
                in_x && hi >= b0 && lo <= b1
            })
            .count()
    };
    candidates
        .into_iter()
        .min_by_key(|c| count(c.1, c.2))
        .map(|c| c.0)
        .unwrap_or(Corner::LowerRight)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(series: usize, impedances: usize, mean: f64) -> CurvePoint {
        CurvePoint::sample(series, 1.0, impedances, mean)
    }

    fn sweep() -> Sweep {
        crate::sweep_file::parse(
            "title = \"t\"\nkind = \"sum-rate\"\nx_axis = \"impedances\"\n[x]\nkey = \"group_size\"\nvalues = [1, 2]\n[[series]]\nlabel = \"a\"\nscheme = \"group\"\n",
            "test",
            "t",
        )
        .unwrap()
    }

    /// On the impedance axis the points sit at log₂ of their counts (or at the counts,
    /// for pgfplots), points without a surface are left out, the sweep's x are the
    /// distinct positions, ticks read the powers of two (blank between), one label per
    /// power of two, and the y axis spans the curves, not 0.
    #[test]
    fn the_impedance_axis_places_points_ticks_and_range() {
        let s = sweep();
        let pts = [
            point(0, 32, 9.0),
            point(0, 64, 9.5),
            point(1, 0, 5.0),
            point(1, 1024, 10.0),
        ];
        let (log, at) = on_impedance_axis(&s, &pts, true);
        assert_eq!(
            at.iter().map(|p| p.x).collect::<Vec<_>>(),
            vec![5.0, 6.0, 10.0]
        );
        assert_eq!(log.x, vec![5.0, 6.0, 10.0]);
        let (lin, at) = on_impedance_axis(&s, &pts, false);
        assert_eq!(lin.x, vec![32.0, 64.0, 1024.0]);
        assert!(at.iter().all(|p| p.impedances > 0));
        assert_eq!(x_tick_text(&log, 7.0), "128");
        assert_eq!(x_tick_text(&log, 7.5), "");
        assert_eq!(x_label_count(&log), 6);
        let f = Frame::of(&log, &at, 1.05, 1.3);
        // lo = 8.875, hi = 10.125: 0.1 of the span below, room for the legend above.
        assert!((f.y0 - 8.75).abs() < 1e-9, "{}", f.y0);
        assert!(f.y1 > 10.125 && f.y1 < 11.5, "{}", f.y1);
        let swept = Sweep {
            x_axis: XAxis::Swept,
            ..s
        };
        assert_eq!(Frame::of(&swept, &at, 1.05, 1.3).y0, 0.0);
    }
}
