//! A figure's plots from its aggregated points: for the screen (`NAME.svg`, `NAME.png`),
//! for a paper (`NAME.pdf`, vector at column width) and for LaTeX (`NAME.tex`, pgfplots),
//! all in one style (the `style` module: palette, marks, ticks, legend placement).

#[cfg(feature = "plots")]
mod paper;
mod pgf;
#[cfg(feature = "plots")]
mod screen;
mod style;

/// Whether this build draws PNG, SVG and PDF (the `plots` feature); without it [`draw`]
/// and [`draw_gains`] write the pgfplots picture and return an error naming what they
/// could not draw.
pub const DRAWS: bool = cfg!(feature = "plots");

use crate::curve::CurvePoint;
use crate::error::StudyError;
use crate::gain::GainPoint;
use crate::sweep::Sweep;
use std::path::Path;

/// Writes `stem.svg` and `stem.png` (screen), `stem.pdf` (paper) and `stem.tex`
/// (pgfplots). Errors name the file.
pub fn draw(stem: &Path, s: &Sweep, points: &[CurvePoint]) -> Result<(), StudyError> {
    draw_framed(stem, s, points, None)
}

/// The gain panel of a sweep (`NAME-gain.png`, `.svg`, `.pdf`, `.tex`): one curve per
/// paired series, its mean gain over its reference against x with the 95 % confidence
/// interval as the error bar, and a line at zero.
pub fn draw_gains(stem: &Path, s: &Sweep, gains: &[GainPoint]) -> Result<(), StudyError> {
    let (panel, points) = crate::gain::panel(s, gains);
    let unit = match s.kind {
        crate::sweep::Kind::Outage(_) => "",
        _ => " (Mbit/s)",
    };
    let frame = style::Frame::gain(&format!("paired gain, 95 % CI{unit}"), &points, 1.3);
    draw_framed(stem, &panel, &points, Some(&frame))
}

fn draw_framed(
    stem: &Path,
    s: &Sweep,
    points: &[CurvePoint],
    frame: Option<&style::Frame>,
) -> Result<(), StudyError> {
    if s.x_axis == crate::sweep::XAxis::Impedances {
        let (at, pts) = style::on_impedance_axis(s, points, false);
        let (log, log_pts) = style::on_impedance_axis(s, points, true);
        return draw_each(stem, (&at, &pts), (&log, &log_pts), frame);
    }
    draw_each(stem, (s, points), (s, points), frame)
}

/// The pgfplots picture of `tex` (its own axis: the impedances, drawn on a log axis by
/// pgfplots) and the PDF and screen plots of `drawn`.
fn draw_each(
    stem: &Path,
    tex: (&Sweep, &[CurvePoint]),
    drawn: (&Sweep, &[CurvePoint]),
    frame: Option<&style::Frame>,
) -> Result<(), StudyError> {
    let path = stem.with_extension("tex");
    crate::files::write_atomic(&path, pgf::picture(tex.0, tex.1, frame).as_bytes())
        .map_err(StudyError::Failed)?;
    #[cfg(feature = "plots")]
    {
        paper::draw_pdf(stem, drawn.0, drawn.1, frame).map_err(StudyError::Failed)?;
        screen::draw(stem, drawn.0, drawn.1, frame).map_err(StudyError::Failed)
    }
    #[cfg(not(feature = "plots"))]
    {
        let _ = drawn;
        Err(StudyError::Failed(format!(
            "{}: PNG, SVG and PDF not drawn: bdris-study was built without its `plots` feature (the .tex picture is written)",
            stem.display()
        )))
    }
}
