//! `bdris plot FILE.csv`: the plots (PNG, SVG, PDF, pgfplots) of a figure CSV again,
//! without its records — for CSVs kept apart from their results directory (docs/figures)
//! or written by an older bdris.

use crate::error::CliError;
use bdris_study::CurvePoint;
use bdris_study::sweep::{Kind, Series};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `bdris plot`.
#[derive(Args)]
pub struct PlotArgs {
    /// A figure CSV (`figN.csv` of `figures`, or `NAME.csv` of `sweep`).
    #[arg(value_name = "CSV")]
    pub csv: PathBuf,
    /// The sweep file whose labels and kind to use (default: the shipped figure the CSV's
    /// name `figN.csv` names).
    #[arg(long, value_name = "FILE")]
    pub sweep: Option<PathBuf>,
}

/// Runs `bdris plot`.
pub fn run(a: &PlotArgs) -> Result<(), CliError> {
    super::require_plots("plot")?;
    let stem_name = a
        .csv
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or_default()
        .to_string();
    let mut s = match &a.sweep {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| CliError::usage(format!("{}: {e}", p.display())))?;
            bdris_study::sweep_file::parse(&text, &p.display().to_string(), &stem_name)?
        }
        None => {
            let n: u32 = stem_name
                .strip_prefix("fig")
                .and_then(|n| n.parse().ok())
                .ok_or_else(|| {
                    CliError::usage(format!(
                        "{}: not named figN.csv; give the sweep file with --sweep",
                        a.csv.display()
                    ))
                })?;
            bdris_study::shipped::figure(n, false)?
        }
    };
    let rows =
        bdris_study::figure_csv::read(&a.csv).map_err(|e| CliError::Failed(e.to_string()))?;
    // The curves as the CSV has them, numbered 0…n−1 in the order of their indices (a
    // CSV may hold a subset of a figure's curves).
    let mut indices: Vec<usize> = rows.iter().map(|r| r.point.series).collect();
    indices.sort_unstable();
    indices.dedup();
    let mut labels: Vec<(usize, String, String)> = Vec::new();
    let mut points = Vec::new();
    for r in rows {
        let curve = indices
            .binary_search(&r.point.series)
            .expect("every index is in the list");
        if !labels.iter().any(|l| l.0 == curve) {
            labels.push((curve, r.label.clone(), r.scheme.clone()));
        }
        points.push(CurvePoint {
            series: curve,
            ..r.point
        });
    }

    // The curves as the CSV has them (an older run may have fewer series or other
    // labels than today's sweep).
    labels.sort_by_key(|l| l.0);
    s.series = match s.kind {
        Kind::Outage(_) => labels
            .chunks(2)
            .map(|c| Series {
                label: c[0].1.trim_end_matches(": QoS outage").to_string(),
                scheme: c[0].2.clone(),
                set: Vec::new(),
                stage1: None,
                paired: None,
            })
            .collect(),
        _ => labels
            .iter()
            .map(|l| Series {
                label: l.1.clone(),
                scheme: l.2.clone(),
                set: Vec::new(),
                stage1: None,
                paired: None,
            })
            .collect(),
    };
    let mut xs: Vec<f64> = points.iter().map(|p| p.x).collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    s.x = xs;
    let stem = a.csv.with_extension("");
    // The plots are written beside the CSV under its stem: a CSV named like one of them
    // would be overwritten by its own plot.
    for ext in ["png", "svg", "pdf", "tex"] {
        let target = stem.with_extension(ext);
        if crate::output::same_file(&target, &a.csv) {
            return Err(CliError::usage(format!(
                "{}: the plot would be written over its input (plot writes STEM.png, .svg, .pdf and .tex); name the CSV .csv",
                a.csv.display()
            )));
        }
    }
    bdris_study::plot::draw(&stem, &s, &points).map_err(|e| CliError::Failed(e.to_string()))?;
    crate::output::note!(
        "wrote {0}.png, {0}.svg, {0}.pdf and {0}.tex",
        stem.display()
    );
    Ok(())
}
