//! Figures for a paper: a pgfplots picture (`NAME.tex`, `\input` it in LaTeX) at IEEE
//! column width (3.5 in) with the document's own 8 pt serif text (`\footnotesize`),
//! distinct marks and line styles per curve (readable in greyscale), error bars, a legend
//! with the marks, no title inside the plot (the caption is the paper's), subscripts
//! and Greek letters in LaTeX, integer ticks where x takes integer values; outage figures
//! carry a commented `ymode=log` line to switch on. The data are inline, so the file
//! compiles alone with `\usepackage{pgfplots}`.

use super::style::{COLORS, Frame, legend_corner, x_range};
use crate::curve::CurvePoint;
use crate::sweep::{Kind, Sweep};
use std::fmt::Write;

/// pgfplots marks and dash patterns, cycled independently of the colours.
const MARKS: [&str; 7] = ["o", "square", "triangle", "diamond", "x", "+", "pentagon"];
const DASHES: [&str; 4] = ["solid", "dashed", "dotted", "dashdotted"];

/// A colour of the shared palette as xcolor's `{rgb,255:…}`.
fn xcolor(c: super::style::Rgb) -> String {
    format!("{{rgb,255:red,{};green,{};blue,{}}}", c.0, c.1, c.2)
}

/// Plain text of a label as LaTeX: the symbols of our labels in math mode, the rest
/// escaped.
pub(super) fn latex(text: &str) -> String {
    // Longest first, so that P_max is not read as P followed by _max.
    const SYMBOLS: [(&str, &str); 17] = [
        ("P_max", "$P_{\\max}$"),
        ("R_min", "$R_{\\min}$"),
        ("ΔH_m", "$\\Delta H_m$"),
        ("Δh_m", "$\\Delta h_m$"),
        ("δ_m²", "$\\delta_m^2$"),
        ("δ_m", "$\\delta_m$"),
        ("h_m", "$h_m$"),
        ("‖₂", "$\\|_2$"),
        ("‖", "$\\|$"),
        ("≤", "$\\le$"),
        ("≥", "$\\ge$"),
        ("ϱ", "$\\varrho$"),
        ("–", "--"),
        ("−", "$-$"),
        ("Mbit/s", "Mbit/s"),
        ("×", "$\\times$"),
        ("→", "$\\to$"),
    ];
    let mut out = String::new();
    let mut rest = text;
    'outer: while let Some(c) = rest.chars().next() {
        for (from, to) in SYMBOLS {
            if let Some(r) = rest.strip_prefix(from) {
                out.push_str(to);
                rest = r;
                continue 'outer;
            }
        }
        match c {
            '%' | '&' | '#' | '_' | '$' | '{' | '}' => {
                out.push('\\');
                out.push(c);
            }
            '\\' => out.push_str("\\textbackslash{}"),
            '~' => out.push_str("\\textasciitilde{}"),
            '^' => out.push_str("\\textasciicircum{}"),
            _ => out.push(c),
        }
        rest = &rest[c.len_utf8()..];
    }
    // Adjacent math runs ($a$$b$) merge.
    out.replace("$$", "")
}

/// The pgfplots picture of a sweep's aggregated points.
pub(super) fn picture(s: &Sweep, points: &[CurvePoint], frame: Option<&Frame>) -> String {
    let own = Frame::of(s, points, 1.0, 1.1);
    let frame = frame.unwrap_or(&own);
    let mut t = String::new();
    let integer_x = s.x.iter().all(|x| x.fract() == 0.0) && s.x.len() <= 12;
    let outage = matches!(s.kind, Kind::Outage(_));
    let _ = writeln!(
        t,
        "% {} — bdris {} (`bdris sweep`/`figures`); \\input this file in LaTeX with\n\
         % \\usepackage{{pgfplots}} \\pgfplotsset{{compat=1.16}}. The data are the figure's CSV.",
        s.title,
        env!("CARGO_PKG_VERSION")
    );
    t.push_str("\\begin{tikzpicture}\n\\begin{axis}[\n");
    t.push_str("  width=3.5in, height=2.6in, font=\\footnotesize,\n");
    let _ = writeln!(t, "  xlabel={{{}}},", latex(&s.x_label));
    let _ = writeln!(t, "  ylabel={{{}}},", latex(&frame.y_label));
    if s.x_axis == crate::sweep::XAxis::Impedances {
        // Against the tunable impedances: a base-2 log axis, ticks at the powers of two.
        t.push_str("  xmode=log, log basis x=2, log ticks with fixed point,\n");
    } else if integer_x || s.x.len() <= 8 {
        // Few points: tick each one (the sweep's own values); plain decimals, never 2·10⁻².
        t.push_str("  xtick=data,\n");
    }
    t.push_str(
        "  scaled ticks=false, xticklabel style={/pgf/number format/fixed}, yticklabel style={/pgf/number format/fixed},\n",
    );
    if frame.zero_line {
        // A gain panel: its own range, and the line at zero drawn as a grid line.
        let _ = writeln!(
            t,
            "  ymin={}, ymax={},\n  extra y ticks={{0}}, extra y tick style={{grid=major, grid style={{black!60}}}},",
            frame.y0, frame.y1
        );
    } else if outage {
        t.push_str(
            "  ymin=0, ymax=1,\n  % ymode=log, ymin=1e-3,   % a log axis for small outage\n",
        );
    } else if s.x_axis == crate::sweep::XAxis::Impedances {
        // The band of the curves (Frame::of), as in the PNG and PDF.
        let _ = writeln!(t, "  ymin={}, ymax={},", frame.y0, frame.y1);
    } else {
        t.push_str("  ymin=0,\n");
    }
    // The legend where it hides the fewest points (as in the PNG and PDF).
    // (On an impedance axis, where the points sit on its log scale.)
    let log = (s.x_axis == crate::sweep::XAxis::Impedances)
        .then(|| super::style::on_impedance_axis(s, points, true));
    let (s_at, pts_at) = log.as_ref().map_or((s, points), |(ls, lp)| (ls, &lp[..]));
    let (x0, x1, _) = x_range(s_at);
    use super::style::Corner as P;
    let pos = match legend_corner(pts_at, (x0, x1), (frame.y0, frame.y1)) {
        P::UpperLeft => "legend pos=north west",
        P::UpperRight => "legend pos=north east",
        P::LowerLeft => "legend pos=south west",
        P::MiddleRight => "legend style={at={(0.97,0.5)}, anchor=east}",
        P::MiddleLeft => "legend style={at={(0.03,0.5)}, anchor=west}",
        P::LowerRight => "legend pos=south east",
    };
    let _ = writeln!(t, "  {pos},");
    t.push_str(
        "  grid=major, grid style={gray!25},\n  legend cell align=left, legend style={font=\\scriptsize, fill=white, fill opacity=0.85, text opacity=1},\n  error bars/y dir=both, error bars/y explicit,\n]\n",
    );
    for (ci, label) in s.curves().iter().enumerate() {
        let color = xcolor(COLORS[ci % COLORS.len()]);
        let mark = MARKS[ci % MARKS.len()];
        let dash = DASHES[(ci / 2 + ci) % DASHES.len()];
        let _ = writeln!(
            t,
            "\\addplot+[color={color}, mark={mark}, {dash}, thick, mark options={{solid, scale=0.9}}] table[x=x, y=y, y error=e] {{\nx y e"
        );
        for p in points.iter().filter(|p| p.series == ci) {
            let _ = writeln!(t, "{} {} {}", p.x, p.mean, p.stderr);
        }
        let _ = writeln!(t, "}};\n\\addlegendentry{{{}}}", latex(label));
    }
    t.push_str("\\end{axis}\n\\end{tikzpicture}\n");
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_become_latex() {
        assert_eq!(
            latex("transmit power budget P_max (dBm)"),
            "transmit power budget $P_{\\max}$ (dBm)"
        );
        assert_eq!(latex("CSI error ratio ϱ"), "CSI error ratio $\\varrho$");
        assert_eq!(
            latex("vector errors ‖Δh_m‖ ≤ δ_m"),
            "vector errors $\\|\\Delta h_m\\|$ $\\le$ $\\delta_m$"
        );
        assert_eq!(latex("50% & a_b #1"), "50\\% \\& a\\_b \\#1");
        assert_eq!(latex("R_min = 1 Mbit/s"), "$R_{\\min}$ = 1 Mbit/s");
        assert_eq!(latex("A − B"), "A $-$ B");
    }
}
