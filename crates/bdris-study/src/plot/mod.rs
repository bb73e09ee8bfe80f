//! A figure's plots from its aggregated points: for the screen (`NAME.svg`, `NAME.png`),
//! for a paper (`NAME.pdf`, vector at column width) and for LaTeX (`NAME.tex`, pgfplots),
//! all in one style (the `style` module: palette, marks, ticks, legend placement).

mod paper;
mod pgf;
mod screen;
mod style;

use crate::curve::CurvePoint;
use crate::error::StudyError;
use crate::sweep::Sweep;
use std::path::Path;

/// Writes `stem.svg` and `stem.png` (screen), `stem.pdf` (paper) and `stem.tex`
/// (pgfplots). Errors name the file.
pub fn draw(stem: &Path, s: &Sweep, points: &[CurvePoint]) -> Result<(), StudyError> {
    let tex = stem.with_extension("tex");
    std::fs::write(&tex, pgf::picture(s, points))
        .map_err(|e| StudyError::failed(format!("{}: {e}", tex.display())))?;
    paper::draw_pdf(stem, s, points).map_err(StudyError::Failed)?;
    screen::draw(stem, s, points).map_err(StudyError::Failed)
}
