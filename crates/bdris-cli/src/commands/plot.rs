//! `bdris plot FILE.csv`: the plots (PNG, SVG, PDF, pgfplots) of a figure CSV again,
//! without its records — for CSVs kept apart from their results directory (docs/figures)
//! or written by an older bdris.

use crate::aggregate::Point;
use crate::error::CliError;
use crate::sweeps::{Kind, Series};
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
            crate::sweep_file::parse(&text, &p.display().to_string(), &stem_name)
                .map_err(CliError::Usage)?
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
            crate::figures::sweep_of(n, false).map_err(CliError::Usage)?
        }
    };
    let text = std::fs::read_to_string(&a.csv)
        .map_err(|e| CliError::usage(format!("{}: {e}", a.csv.display())))?;
    let bad = |i: usize, why: &str| {
        CliError::Failed(format!("{}: line {}: {why}", a.csv.display(), i + 1))
    };
    let mut points = Vec::new();
    let mut labels: Vec<(usize, String, String)> = Vec::new();
    for (i, line) in text.lines().enumerate().skip(1) {
        // series,"label",scheme,x,mean,stderr,feasible,count,ao_iterations,time
        let (series, rest) = line
            .split_once(",\"")
            .ok_or_else(|| bad(i, "no quoted label"))?;
        let (label, rest) = rest
            .split_once("\",")
            .ok_or_else(|| bad(i, "no quoted label"))?;
        let f: Vec<&str> = rest.split(',').collect();
        let num = |k: usize| -> Result<f64, CliError> {
            f.get(k)
                .and_then(|v| v.parse::<f64>().ok())
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(i, &format!("column {} is not a number", k + 4)))
        };
        let curve: usize = series
            .parse()
            .map_err(|_| bad(i, "series is not an index"))?;
        if !labels.iter().any(|l| l.0 == curve) {
            labels.push((
                curve,
                label.to_string(),
                f.first().unwrap_or(&"").to_string(),
            ));
        }
        points.push(Point {
            series: curve,
            x: num(1)?,
            mean: num(2)?,
            stderr: num(3)?,
            feasible: num(4)?,
            count: num(5)? as usize,
            ao_iterations: num(6)?,
            time_s: num(7)?,
        });
    }
    if points.is_empty() {
        return Err(bad(0, "no data rows"));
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
            })
            .collect(),
        _ => labels
            .iter()
            .map(|l| Series {
                label: l.1.clone(),
                scheme: l.2.clone(),
                set: Vec::new(),
                stage1: None,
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
    crate::plot::draw(&stem, &s, &points).map_err(CliError::Failed)?;
    eprintln!(
        "wrote {0}.png, {0}.svg, {0}.pdf and {0}.tex",
        stem.display()
    );
    Ok(())
}
