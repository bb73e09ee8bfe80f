//! `check-trends DIR`: the qualitative claims of the paper's Section IV, checked on the
//! figures' CSV files.

use crate::error::{Msg, StudyError};
use std::collections::BTreeMap;
use std::path::Path;

/// (x, mean sum-rate in Mbit/s or mean outage, feasible fraction) of one point.
type Row = (f64, f64, f64);
/// label → the points of that curve, for one figure.
type Table = BTreeMap<String, Vec<Row>>;

/// A figure's curves from its CSV: `Ok(None)` when the figure was not run; an error (with
/// the file and line) for a malformed line, a non-finite number or a CSV without data,
/// never a silently skipped figure.
fn read_csv(dir: &Path, fig: u32) -> Result<Option<Table>, String> {
    let path = dir.join(format!("fig{fig}/fig{fig}.csv"));
    if !path.exists() {
        return Ok(None);
    }
    let mut t: Table = BTreeMap::new();
    for r in crate::figure_csv::read(&path)? {
        let p = &r.point;
        t.entry(r.label)
            .or_default()
            .push((p.x, p.mean, p.feasible));
    }
    if t.is_empty() {
        return Err(format!("{}: no data rows", path.display()));
    }
    Ok(Some(t))
}

struct Claims {
    held: usize,
    broken: usize,
    /// Claims the data cannot decide (a paired interval that contains zero).
    unshown: usize,
    /// The report, a line per claim, printed by the caller (which handles a failed write).
    out: String,
}

impl Claims {
    fn check(&mut self, what: &str, margin: f64) {
        self.check_in(what, margin, "Mbit/s");
    }

    fn check_in(&mut self, what: &str, margin: f64, unit: &str) {
        let ok = margin >= -ROUNDING;
        if ok {
            self.held += 1;
        } else {
            self.broken += 1;
        }
        self.out.push_str(&format!(
            "{} {what}: margin {margin:+.4} {unit}\n",
            if ok { "held  " } else { "BROKEN" }
        ));
    }
}

/// The most negative margin that still holds: two points of equal rates by construction
/// (a band's exact copy of the reciprocal design, reproduced to its residual of ~1e-13
/// relative) have means that differ by rounding, ~1e-12 Mbit/s; anything a claim can
/// really break by is many orders larger.
const ROUNDING: f64 = 1e-9;

fn series<'a>(t: &'a Table, prefix: &str) -> Vec<(&'a String, &'a Vec<Row>)> {
    t.iter().filter(|(k, _)| k.starts_with(prefix)).collect()
}

fn grows(c: &mut Claims, fig: u32, t: &Table, what: &str) {
    for (label, pts) in t {
        if let (Some(first), Some(last)) = (pts.first(), pts.last()) {
            c.check(
                &format!("fig {fig}: sum-rate grows with {what} ({label})"),
                last.1 - first.1,
            );
        }
    }
}

fn falls(c: &mut Claims, fig: u32, t: &Table, what: &str, prefix: &str) {
    for (label, pts) in series(t, prefix) {
        if let (Some(first), Some(last)) = (pts.first(), pts.last()) {
            c.check(
                &format!("fig {fig}: sum-rate falls with {what} ({label})"),
                first.1 - last.1,
            );
        }
    }
}

/// The points of curve `label` of figure `fig`; a missing curve is an error naming it.
fn curve<'a>(t: &'a Table, fig: u32, label: &str) -> Result<&'a [Row], String> {
    t.get(label)
        .map(Vec::as_slice)
        .ok_or_else(|| format!("fig {fig}: curve `{label}` missing from the CSV"))
}

/// `a ≥ b` at every x; the margin is the smallest difference. Points are matched by x
/// (a curve missing a point of the other breaks the claim, with the x named); a missing
/// curve is an error.
fn dominates(c: &mut Claims, fig: u32, t: &Table, a: &str, b: &str) -> Result<(), String> {
    let (pa, pb) = (curve(t, fig, a)?, curve(t, fig, b)?);
    let xs_a: Vec<f64> = pa.iter().map(|p| p.0).collect();
    let xs_b: Vec<f64> = pb.iter().map(|p| p.0).collect();
    if xs_a != xs_b {
        c.check(
            &format!("fig {fig}: {a} ≥ {b} (points differ: x = {xs_a:?} vs {xs_b:?})"),
            f64::NEG_INFINITY,
        );
        return Ok(());
    }
    let m = pa
        .iter()
        .zip(pb)
        .map(|(x, y)| x.1 - y.1)
        .fold(f64::INFINITY, f64::min);
    c.check(&format!("fig {fig}: {a} ≥ {b}"), m);
    Ok(())
}

/// The claim that a robust design has no outage under the errors it was made for: a
/// realization without a design counts as full outage, so all outage must come from
/// those (mean ≤ 1 − feasible fraction).
fn no_outage(c: &mut Claims, fig: u32, who: &str, what: &str, model: &str, r: &[Row]) {
    let m = r
        .iter()
        // 1e-12: the two fractions are means of 0/1 values, equal up to rounding when
        // every outage is a missing design.
        .map(|p| (1.0 - p.2) - p.1 + 1e-12)
        .fold(f64::INFINITY, f64::min);
    c.check_in(
        &format!("fig {fig}: {who} designs have no {what} outage under {model} errors"),
        m,
        "(outage probability)",
    );
}

/// The paired claims of a figure with a gain panel (`figN/figN-gain.csv`): each paired
/// series is above its reference at every x with 95 % confidence. Held when every
/// interval of the mean gain lies above zero (the margin: the smallest lower end, in
/// Mbit/s); broken when one lies below zero (significantly worse); otherwise open:
/// some interval contains zero, or a point has fewer than two realizations and no
/// interval. An open claim is neither held nor broken: more realizations decide it.
fn paired_gains(c: &mut Claims, dir: &Path, fig: u32) -> Msg<()> {
    let path = dir.join(format!("fig{fig}/fig{fig}-gain.csv"));
    if !path.exists() {
        return Ok(());
    }
    let rows = crate::figure_csv::read_gains(&path)?;
    let mut pairs: Vec<(&str, &str)> = rows
        .iter()
        .map(|r| (r.label.as_str(), r.reference.as_str()))
        .collect();
    pairs.dedup();
    for (a, b) in pairs {
        let what = format!("fig {fig}: {a} > {b} at every x (paired 95 % CI)");
        let cis: Vec<Option<(f64, f64)>> = rows
            .iter()
            .filter(|r| r.label == a && r.reference == b)
            .map(|r| r.gain.ci95)
            .collect();
        let lowest = cis
            .iter()
            .map(|ci| ci.map_or(f64::NEG_INFINITY, |(lo, _)| lo))
            .fold(f64::INFINITY, f64::min);
        let below = cis
            .iter()
            .flatten()
            .map(|(_, hi)| *hi)
            .fold(f64::INFINITY, f64::min);
        if lowest > 0.0 {
            c.check(&what, lowest);
        } else if below < 0.0 {
            c.check(&what, below);
        } else {
            c.unshown += 1;
            c.out.push_str(&format!(
                "open   {what}: {}\n",
                if cis.iter().any(Option::is_none) {
                    "fewer than 2 realizations at some x".to_string()
                } else {
                    format!("an interval contains 0 (lowest lower end {lowest:+.4} Mbit/s)")
                }
            ));
        }
    }
    Ok(())
}

/// Checks every claim whose figure is in the results directory `dir` (`figN/figN.csv`):
/// returns the number broken and the report, a line per claim with its margin. An error
/// for a directory without any figure CSV or with a malformed one.
pub fn check(dir: &Path) -> Result<(usize, String), StudyError> {
    check_msg(dir).map_err(StudyError::Failed)
}

fn check_msg(dir: &Path) -> Msg<(usize, String)> {
    let mut c = Claims {
        held: 0,
        broken: 0,
        unshown: 0,
        out: String::new(),
    };
    // Whether any figure was read: a directory without one is an error.
    let mut found = false;
    if let Some(t) = read_csv(dir, 5)? {
        found = true;
        grows(&mut c, 5, &t, "L");
    }
    if let Some(t) = read_csv(dir, 6)? {
        found = true;
        grows(&mut c, 6, &t, "P_max");
        dominates(
            &mut c,
            6,
            &t,
            "Opt.-BD-RIS",
            "Benchmark-1 (single-connected)",
        )?;
    }
    if let Some(t) = read_csv(dir, 7)? {
        found = true;
        dominates(&mut c, 7, &t, "Opt.-BD-RIS", "Benchmark-2")?;
        dominates(&mut c, 7, &t, "Benchmark-2", "Benchmark-3")?;
        dominates(&mut c, 7, &t, "Benchmark-3", "Benchmark-4")?;
    }
    if let Some(t) = read_csv(dir, 8)? {
        found = true;
        dominates(&mut c, 8, &t, "M = 4", "M = 2")?;
        dominates(&mut c, 8, &t, "M = 6", "M = 4")?;
    }
    if let Some(t) = read_csv(dir, 9)? {
        found = true;
        for s in ["Opt.-BD-RIS", "Benchmark-1"] {
            dominates(
                &mut c,
                9,
                &t,
                &format!("{s}, R_min = 0.1 Mbit/s"),
                &format!("{s}, R_min = 1 Mbit/s"),
            )?;
            dominates(
                &mut c,
                9,
                &t,
                &format!("{s}, R_min = 1 Mbit/s"),
                &format!("{s}, R_min = 2 Mbit/s"),
            )?;
        }
        for r in ["0.1", "1", "2"] {
            dominates(
                &mut c,
                9,
                &t,
                &format!("Opt.-BD-RIS, R_min = {r} Mbit/s"),
                &format!("Benchmark-1, R_min = {r} Mbit/s"),
            )?;
        }
    }
    if let Some(t) = read_csv(dir, 10)? {
        found = true;
        grows(&mut c, 10, &t, "K");
    }
    if let Some(t) = read_csv(dir, 11)? {
        found = true;
        falls(&mut c, 11, &t, "ϱ", "Opt.-BD-RIS");
        for p in [20, 30, 40] {
            dominates(
                &mut c,
                11,
                &t,
                &format!("Opt.-BD-RIS, P_max = {p} dBm"),
                &format!("Benchmark-1, P_max = {p} dBm"),
            )?;
        }
    }
    if let Some(t) = read_csv(dir, 12)? {
        found = true;
        // More connections can only help: G = 30 (fully connected) ≥ G = 1 (single).
        for (label, pts) in &t {
            if let (Some(first), Some(last)) = (pts.first(), pts.last()) {
                c.check(
                    &format!("fig 12: fully ≥ single-connected ({label})"),
                    last.1 - first.1,
                );
            }
        }
    }
    for (fig, model) in [(13, "covariance"), (14, "vector")] {
        let Some(t) = read_csv(dir, fig)? else {
            continue;
        };
        found = true;
        for what in ["QoS", "EH"] {
            // The paper's (covariance-robust) design; results of an older sweep file name
            // it "robust (proposed)".
            let robust = t
                .get(&format!("covariance-robust (proposed): {what} outage"))
                .or_else(|| t.get(&format!("robust (proposed): {what} outage")));
            let naive = t.get(&format!("non-robust (designed for ϱ = 0): {what} outage"));
            if fig == 13 {
                // Lemma 1: a worst-case design holds for every covariance error. A
                // realization without a design counts as full outage, so the claim is
                // that all outage comes from those: mean ≤ 1 − feasible fraction.
                if let Some(r) = robust {
                    no_outage(&mut c, fig, "robust", what, model, r);
                }
            }
            if fig == 14 {
                // The S-procedure design holds for every vector error (as fig 13's robust
                // design for every covariance error), missing designs aside.
                if let Some(r) = t.get(&format!("vector-robust (proposed): {what} outage")) {
                    no_outage(&mut c, fig, "vector-robust", what, model, r);
                }
            }
            if let (Some(r), Some(n)) = (robust, naive) {
                let m = n
                    .iter()
                    .zip(r)
                    .map(|(a, b)| a.1 - b.1)
                    .fold(f64::INFINITY, f64::min);
                c.check_in(
                    &format!("fig {fig}: non-robust {what} outage ≥ robust under {model} errors"),
                    m,
                    "(outage probability)",
                );
            }
        }
    }
    if let Some(t) = read_csv(dir, 15)? {
        found = true;
        // The vector model's worst cases are below the covariance ones term by term
        // (eval.rs), so its feasible set is smaller: robustness to the stated error costs
        // sum-rate, and nothing at ϱ = 0 where the designs coincide.
        dominates(
            &mut c,
            15,
            &t,
            "covariance-robust (Lemma 1)",
            "vector-robust (S-procedure)",
        )?;
    }
    if let Some(t) = read_csv(dir, 16)? {
        found = true;
        // Reciprocal groups are groups: the non-reciprocal curve starts from them.
        dominates(
            &mut c,
            16,
            &t,
            "group-connected BD-RIS",
            "reciprocal group-connected BD-RIS",
        )?;
        // The literature's claim (Nerini et al.; Shen et al.): a reciprocal
        // fully-connected surface is within a fraction of the non-reciprocal one; here
        // within 1 % at G = L.
        let last = |label: &str| {
            curve(&t, 16, label)?
                .last()
                .map(|p| p.1)
                .ok_or_else(|| format!("fig 16: curve `{label}` has no points"))
        };
        let (full, rec) = (
            last("group-connected BD-RIS")?,
            last("reciprocal group-connected BD-RIS")?,
        );
        c.check(
            "fig 16: reciprocal fully connected within 1 % of fully connected",
            rec - 0.99 * full,
        );
    }
    if let Some(t) = read_csv(dir, 17)? {
        found = true;
        // The architectures nest (a chain starts each from the best design below it).
        for (a, b) in [
            ("fully connected (1024)", "reciprocal (528)"),
            ("reciprocal (528)", "band:5 (177)"),
            ("band:5 (177)", "band:2 (93)"),
            ("band:2 (93)", "tree (63)"),
            ("tree (63)", "single-connected (32)"),
        ] {
            dominates(&mut c, 17, &t, a, b)?;
        }
        // arXiv 2502.16509: the band of half-width 2D − 1 (D = min(K, M) = 3) reaches
        // the reciprocal fully-connected optimum; here it copies the reciprocal design
        // exactly, so within 0.1 % of the chain's reciprocal curve at every P_max.
        let (band, rec) = (
            curve(&t, 17, "band:5 (177)")?,
            curve(&t, 17, "reciprocal (528)")?,
        );
        let margin = band
            .iter()
            .zip(rec)
            .map(|(b, r)| b.1 - 0.999 * r.1)
            .fold(f64::INFINITY, f64::min);
        c.check(
            "fig 17: band:5 (177 impedances) within 0.1 % of reciprocal (528)",
            margin,
        );
    }
    for fig in [18, 19] {
        let Some(t) = read_csv(dir, fig)? else {
            continue;
        };
        found = true;
        // Each family nests in itself as G doubles (groups of G in groups of 2G, paths of G
        // in paths of 2G, a band or a stem set in a larger one), and the chain starts each
        // point from the designs below it: never lower at a larger G.
        for label in [
            "group-connected",
            "reciprocal group-connected",
            "band-connected",
            "stem-connected",
            "forest-connected",
        ] {
            let margin = curve(&t, fig, label)?
                .windows(2)
                .map(|w| w[1].1 - w[0].1)
                .fold(f64::INFINITY, f64::min);
            c.check(
                &format!("fig {fig}: {label} never falls as G grows"),
                margin,
            );
        }
        dominates(
            &mut c,
            fig,
            &t,
            "group-connected",
            "reciprocal group-connected",
        )?;
        // arXiv 2502.16509: a band of half-width ≥ 2D − 1 = 5 (D = min(K, M) = 3) reaches
        // the reciprocal fully-connected surface; here G = 8 and above against the last
        // point of the reciprocal groups (G = L), within 1 %.
        let band = curve(&t, fig, "band-connected")?;
        let rec = curve(&t, fig, "reciprocal group-connected")?
            .last()
            .map(|p| p.1)
            .ok_or_else(|| format!("fig {fig}: no reciprocal point"))?;
        let margin = band
            .iter()
            .filter(|p| p.0 >= 8.0)
            .map(|p| p.1 - 0.99 * rec)
            .fold(f64::INFINITY, f64::min);
        c.check(
            &format!("fig {fig}: band-connected, G ≥ 8, within 1 % of reciprocal fully connected"),
            margin,
        );
    }
    for fig in 3..=19 {
        paired_gains(&mut c, dir, fig)?;
    }
    if !found {
        return Err(format!(
            "{}: no figure CSV found (expected figN/figN.csv)",
            dir.display()
        ));
    }
    c.out.push_str(&format!(
        "{} claims held, {} broken{}\n",
        c.held,
        c.broken,
        if c.unshown > 0 {
            format!(", {} open (more realizations decide them)", c.unshown)
        } else {
            String::new()
        }
    ));
    Ok((c.broken, c.out))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A paired claim is held when every interval is above 0, broken when one is below,
    /// open otherwise (an interval around 0, or no interval).
    #[test]
    fn paired_claims_are_held_broken_or_open() {
        let dir = std::env::temp_dir().join(format!("bdris-trends-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("fig6")).unwrap();
        let header = crate::figure_csv::GAIN_HEADER.join(",");
        for (rows, want) in [
            ("20,1,0.5,1.5,3,1\n30,2,0.1,3.9,3,1", "held   fig 6: A > B"),
            ("20,1,0.5,1.5,3,1\n30,-2,-3,-0.1,3,0", "BROKEN fig 6: A > B"),
            (
                "20,1,-0.5,2.5,3,0.67\n30,2,0.1,3.9,3,1",
                "open   fig 6: A > B",
            ),
            ("20,1,,,1,1", "open   fig 6: A > B"),
        ] {
            let body: String = rows.lines().map(|l| format!("0,A,B,{l}\n")).collect();
            std::fs::write(dir.join("fig6/fig6-gain.csv"), format!("{header}\n{body}")).unwrap();
            let mut c = Claims {
                held: 0,
                broken: 0,
                unshown: 0,
                out: String::new(),
            };
            paired_gains(&mut c, &dir, 6).unwrap();
            assert!(c.out.starts_with(want), "{}", c.out);
            assert_eq!(c.held + c.broken + c.unshown, 1);
        }
        std::fs::remove_dir_all(&dir).ok();
    }

    /// A curve: its label and (x, mean) points.
    type Curve<'a> = (&'a str, &'a [(f64, f64)]);

    /// A results directory holding `figN/figN.csv` for each (fig, curves).
    fn results(name: &str, figs: &[(u32, &[Curve<'_>])]) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("bdris-trends-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        for (fig, curves) in figs {
            let d = dir.join(format!("fig{fig}"));
            std::fs::create_dir_all(&d).unwrap();
            let rows: Vec<crate::figure_csv::Row> = curves
                .iter()
                .enumerate()
                .flat_map(|(i, (label, pts))| {
                    pts.iter().map(move |&(x, mean)| crate::figure_csv::Row {
                        label: label.to_string(),
                        scheme: "proposed".into(),
                        point: crate::curve::CurvePoint::sample(i, x, 0, mean),
                    })
                })
                .collect();
            crate::figure_csv::write(
                &d.join(format!("fig{fig}.csv")),
                "mean_sum_rate_mbps",
                "stderr_mbps",
                &rows,
            )
            .unwrap();
        }
        dir
    }

    /// A tie broken by rounding holds (two evaluations of one design's copy); a margin of
    /// 1e-6 Mbit/s below, a thousand times the rounding bound, breaks.
    #[test]
    fn a_tie_within_rounding_holds() {
        let mut c = Claims {
            held: 0,
            broken: 0,
            unshown: 0,
            out: String::new(),
        };
        c.check("tie", -1e-12);
        c.check("drop", -1e-6);
        assert_eq!((c.held, c.broken), (1, 1), "{}", c.out);
        assert!(c.out.contains("BROKEN drop"), "{}", c.out);
    }

    /// The claims read the CSVs and judge them by their margins: Fig. 6 (both curves grow
    /// with P_max, the BD-RIS above the RIS at every x) held with the smallest margin,
    /// broken where one point says otherwise; Fig. 5 grows with L; a figure not run is
    /// skipped; a directory without any figure is an error.
    #[test]
    fn claims_are_judged_by_their_margins() {
        let bd: &[(f64, f64)] = &[(20.0, 5.0), (30.0, 8.0), (40.0, 12.0)];
        let ris: &[(f64, f64)] = &[(20.0, 4.0), (30.0, 7.5), (40.0, 11.0)];
        let dir = results(
            "held",
            &[(
                6,
                &[("Opt.-BD-RIS", bd), ("Benchmark-1 (single-connected)", ris)],
            )],
        );
        let (broken, out) = check(&dir).unwrap();
        assert_eq!(broken, 0, "{out}");
        assert!(
            out.contains("held   fig 6: sum-rate grows with P_max (Opt.-BD-RIS): margin +7.0000"),
            "{out}"
        );
        assert!(
            out.contains(
                "held   fig 6: Opt.-BD-RIS ≥ Benchmark-1 (single-connected): margin +0.5000"
            ),
            "{out}"
        );
        assert!(out.ends_with("3 claims held, 0 broken\n"), "{out}");
        let worse: &[(f64, f64)] = &[(20.0, 4.0), (30.0, 8.25), (40.0, 3.0)];
        let dir2 = results(
            "broken",
            &[
                (
                    6,
                    &[
                        ("Opt.-BD-RIS", bd),
                        ("Benchmark-1 (single-connected)", worse),
                    ],
                ),
                (
                    5,
                    &[("Opt.-BD-RIS, P_max = 30 dBm", &[(10.0, 8.0), (40.0, 9.0)])],
                ),
            ],
        );
        let (broken, out) = check(&dir2).unwrap();
        assert_eq!(broken, 2, "{out}");
        assert!(
            out.contains(
                "BROKEN fig 6: Opt.-BD-RIS ≥ Benchmark-1 (single-connected): margin -0.2500"
            ),
            "{out}"
        );
        assert!(out.contains("BROKEN fig 6: sum-rate grows with P_max (Benchmark-1 (single-connected)): margin -1.0000"), "{out}");
        assert!(
            out.contains(
                "held   fig 5: sum-rate grows with L (Opt.-BD-RIS, P_max = 30 dBm): margin +1.0000"
            ),
            "{out}"
        );
        let empty = std::env::temp_dir().join(format!("bdris-trends-none-{}", std::process::id()));
        std::fs::create_dir_all(&empty).unwrap();
        assert!(check(&empty).is_err());
        for d in [dir, dir2, empty] {
            std::fs::remove_dir_all(d).ok();
        }
    }

    /// Figs. 18–19: a family whose curve falls as G grows breaks its claim, by the drop.
    #[test]
    fn an_impedance_figure_curve_that_falls_is_broken() {
        let up: &[(f64, f64)] = &[(1.0, 9.0), (2.0, 9.5), (4.0, 10.0)];
        let dip: &[(f64, f64)] = &[(1.0, 9.0), (2.0, 9.7), (4.0, 9.6)];
        let dir = results(
            "impedances",
            &[(
                18,
                &[
                    ("group-connected", up),
                    ("reciprocal group-connected", up),
                    ("band-connected", up),
                    ("stem-connected", dip),
                    ("forest-connected", up),
                ],
            )],
        );
        let (broken, out) = check(&dir).unwrap();
        assert!(
            out.contains("BROKEN fig 18: stem-connected never falls as G grows: margin -0.1000"),
            "{out}"
        );
        assert!(
            out.contains("held   fig 18: band-connected never falls as G grows: margin +0.5000"),
            "{out}"
        );
        // band at G ≥ 8: no such point here, so the minimum over none is +∞: held.
        assert_eq!(broken, 1, "{out}");
        std::fs::remove_dir_all(dir).ok();
    }

    fn no_claims() -> Claims {
        Claims {
            held: 0,
            broken: 0,
            unshown: 0,
            out: String::new(),
        }
    }

    /// `falls` judges the curves of its prefix only, each by first − last; `no_outage`
    /// by the smallest (1 − feasible fraction) − outage over the points (an outage equal
    /// to the missing designs holds, one above them breaks the claim).
    #[test]
    fn falling_curves_and_outage_claims_by_their_margins() {
        let mut t: Table = BTreeMap::new();
        let rows = [
            ("Opt.-BD-RIS, P_max = 20 dBm", [9.0, 7.5]),
            ("Opt.-BD-RIS, P_max = 30 dBm", [9.0, 9.25]),
            ("Benchmark-1, P_max = 20 dBm", [1.0, 5.0]),
        ];
        for (label, [a, b]) in rows {
            t.insert(label.into(), vec![(0.0, a, 1.0), (0.1, b, 1.0)]);
        }
        let mut c = no_claims();
        falls(&mut c, 11, &t, "ϱ", "Opt.-BD-RIS");
        assert_eq!((c.held, c.broken), (1, 1), "{}", c.out);
        assert!(
            c.out.contains(
                "held   fig 11: sum-rate falls with ϱ (Opt.-BD-RIS, P_max = 20 dBm): margin +1.5000"
            ),
            "{}",
            c.out
        );
        assert!(
            c.out.contains(
                "BROKEN fig 11: sum-rate falls with ϱ (Opt.-BD-RIS, P_max = 30 dBm): margin -0.2500"
            ),
            "{}",
            c.out
        );
        assert!(!c.out.contains("Benchmark-1"), "{}", c.out);

        let mut c = no_claims();
        // (x, outage, feasible fraction): a quarter of the designs missing, and as much
        // outage.
        no_outage(
            &mut c,
            13,
            "robust",
            "QoS",
            "covariance",
            &[(0.0, 0.0, 1.0), (0.1, 0.25, 0.75)],
        );
        assert_eq!((c.held, c.broken), (1, 0), "{}", c.out);
        no_outage(
            &mut c,
            13,
            "robust",
            "EH",
            "covariance",
            &[(0.0, 0.0, 1.0), (0.1, 0.3, 0.75)],
        );
        assert_eq!((c.held, c.broken), (1, 1), "{}", c.out);
        assert!(c.out.contains(
            "BROKEN fig 13: robust designs have no EH outage under covariance errors: margin -0.0500 (outage probability)"
        ), "{}", c.out);
    }

    /// Figs. 10 and 12 alone are found (not "no figure CSV") and judged by last − first:
    /// the sum-rate grows with K, and the fully-connected end (the last G) is not below
    /// the single-connected one (the first).
    #[test]
    fn figures_10_and_12_alone_are_judged_by_their_ends() {
        let up: &[(f64, f64)] = &[(1.0, 4.0), (2.0, 6.5)];
        let down: &[(f64, f64)] = &[(1.0, 4.0), (30.0, 3.75)];
        for (fig, want) in [
            (
                10,
                "held   fig 10: sum-rate grows with K (a): margin +2.5000",
            ),
            (
                12,
                "BROKEN fig 12: fully ≥ single-connected (b): margin -0.2500",
            ),
        ] {
            let curves: &[Curve<'_>] = &[("a", up), ("b", down)];
            let dir = results(&format!("alone{fig}"), &[(fig, curves)]);
            let (broken, out) = check(&dir).unwrap();
            assert!(out.contains(want), "{out}");
            assert_eq!(broken, 1, "{out}");
            std::fs::remove_dir_all(dir).ok();
        }
    }

    /// One figure alone in a results directory: its curves, report lines that must be in
    /// the report (verdict and margin), lines that must not, and the number broken.
    struct Alone {
        fig: u32,
        curves: Vec<(&'static str, Vec<(f64, f64)>)>,
        want: Vec<&'static str>,
        not_want: Vec<&'static str>,
        broken: usize,
    }

    fn pts(xs: &[f64], ys: &[f64]) -> Vec<(f64, f64)> {
        xs.iter().copied().zip(ys.iter().copied()).collect()
    }

    /// The figures' claims one figure at a time: each figure alone is found (not "no
    /// figure CSV") and every claim is judged by its stated margin (the dominance claims by
    /// the smallest difference, the "within x %" claims by a − (1 − x) b, the outage
    /// claims by their differences); Fig. 13 states the covariance design's no-outage
    /// claim and not the vector design's, Fig. 14 the reverse.
    #[test]
    fn each_figure_alone_is_found_and_judged_by_its_margins() {
        let x2 = [20.0, 30.0];
        let rho = [0.0, 0.1];
        let cases = vec![
            Alone {
                fig: 5,
                curves: vec![("a", pts(&[10.0, 40.0], &[8.0, 9.5]))],
                want: vec!["held   fig 5: sum-rate grows with L (a): margin +1.5000"],
                not_want: vec![],
                broken: 0,
            },
            Alone {
                fig: 7,
                curves: vec![
                    ("Opt.-BD-RIS", pts(&x2, &[10.0, 12.0])),
                    ("Benchmark-2", pts(&x2, &[9.0, 11.0])),
                    ("Benchmark-3", pts(&x2, &[8.0, 10.5])),
                    ("Benchmark-4", pts(&x2, &[8.5, 10.0])),
                ],
                want: vec![
                    "held   fig 7: Opt.-BD-RIS ≥ Benchmark-2: margin +1.0000",
                    "held   fig 7: Benchmark-2 ≥ Benchmark-3: margin +0.5000",
                    "BROKEN fig 7: Benchmark-3 ≥ Benchmark-4: margin -0.5000",
                ],
                not_want: vec![],
                broken: 1,
            },
            Alone {
                fig: 8,
                curves: vec![
                    ("M = 2", pts(&x2, &[5.0, 6.0])),
                    ("M = 4", pts(&x2, &[7.0, 8.0])),
                    ("M = 6", pts(&x2, &[7.5, 9.0])),
                ],
                want: vec![
                    "held   fig 8: M = 4 ≥ M = 2: margin +2.0000",
                    "held   fig 8: M = 6 ≥ M = 4: margin +0.5000",
                ],
                not_want: vec![],
                broken: 0,
            },
            Alone {
                fig: 9,
                curves: vec![
                    ("Opt.-BD-RIS, R_min = 0.1 Mbit/s", pts(&[20.0], &[10.0])),
                    ("Opt.-BD-RIS, R_min = 1 Mbit/s", pts(&[20.0], &[9.0])),
                    ("Opt.-BD-RIS, R_min = 2 Mbit/s", pts(&[20.0], &[7.0])),
                    ("Benchmark-1, R_min = 0.1 Mbit/s", pts(&[20.0], &[6.0])),
                    ("Benchmark-1, R_min = 1 Mbit/s", pts(&[20.0], &[5.5])),
                    ("Benchmark-1, R_min = 2 Mbit/s", pts(&[20.0], &[7.25])),
                ],
                want: vec![
                    "held   fig 9: Opt.-BD-RIS, R_min = 0.1 Mbit/s ≥ Opt.-BD-RIS, R_min = 1 Mbit/s: margin +1.0000",
                    "held   fig 9: Opt.-BD-RIS, R_min = 1 Mbit/s ≥ Opt.-BD-RIS, R_min = 2 Mbit/s: margin +2.0000",
                    "held   fig 9: Benchmark-1, R_min = 0.1 Mbit/s ≥ Benchmark-1, R_min = 1 Mbit/s: margin +0.5000",
                    "BROKEN fig 9: Benchmark-1, R_min = 1 Mbit/s ≥ Benchmark-1, R_min = 2 Mbit/s: margin -1.7500",
                    "held   fig 9: Opt.-BD-RIS, R_min = 0.1 Mbit/s ≥ Benchmark-1, R_min = 0.1 Mbit/s: margin +4.0000",
                    "held   fig 9: Opt.-BD-RIS, R_min = 1 Mbit/s ≥ Benchmark-1, R_min = 1 Mbit/s: margin +3.5000",
                    "BROKEN fig 9: Opt.-BD-RIS, R_min = 2 Mbit/s ≥ Benchmark-1, R_min = 2 Mbit/s: margin -0.2500",
                ],
                not_want: vec![],
                broken: 2,
            },
            Alone {
                fig: 11,
                curves: vec![
                    ("Opt.-BD-RIS, P_max = 20 dBm", pts(&rho, &[9.0, 8.0])),
                    ("Opt.-BD-RIS, P_max = 30 dBm", pts(&rho, &[12.0, 11.5])),
                    ("Opt.-BD-RIS, P_max = 40 dBm", pts(&rho, &[15.0, 14.0])),
                    ("Benchmark-1, P_max = 20 dBm", pts(&rho, &[5.0, 4.0])),
                    ("Benchmark-1, P_max = 30 dBm", pts(&rho, &[6.0, 5.0])),
                    ("Benchmark-1, P_max = 40 dBm", pts(&rho, &[13.0, 14.5])),
                ],
                want: vec![
                    "held   fig 11: sum-rate falls with ϱ (Opt.-BD-RIS, P_max = 30 dBm): margin +0.5000",
                    "held   fig 11: Opt.-BD-RIS, P_max = 20 dBm ≥ Benchmark-1, P_max = 20 dBm: margin +4.0000",
                    "held   fig 11: Opt.-BD-RIS, P_max = 30 dBm ≥ Benchmark-1, P_max = 30 dBm: margin +6.0000",
                    "BROKEN fig 11: Opt.-BD-RIS, P_max = 40 dBm ≥ Benchmark-1, P_max = 40 dBm: margin -0.5000",
                ],
                not_want: vec!["falls with ϱ (Benchmark-1"],
                broken: 1,
            },
            Alone {
                fig: 13,
                curves: vec![
                    (
                        "covariance-robust (proposed): QoS outage",
                        pts(&rho, &[0.0, 0.0625]),
                    ),
                    (
                        "covariance-robust (proposed): EH outage",
                        pts(&rho, &[0.0, 0.0]),
                    ),
                    (
                        "non-robust (designed for ϱ = 0): QoS outage",
                        pts(&rho, &[0.125, 0.125]),
                    ),
                    (
                        "non-robust (designed for ϱ = 0): EH outage",
                        pts(&rho, &[0.5, 0.75]),
                    ),
                    // Under covariance errors the vector design is not claimed outage-free.
                    (
                        "vector-robust (proposed): QoS outage",
                        pts(&rho, &[0.0, 0.5]),
                    ),
                ],
                want: vec![
                    "BROKEN fig 13: robust designs have no QoS outage under covariance errors: margin -0.0625 (outage probability)",
                    "held   fig 13: robust designs have no EH outage under covariance errors: margin +0.0000 (outage probability)",
                    "held   fig 13: non-robust QoS outage ≥ robust under covariance errors: margin +0.0625 (outage probability)",
                    "held   fig 13: non-robust EH outage ≥ robust under covariance errors: margin +0.5000 (outage probability)",
                ],
                not_want: vec!["vector-robust designs"],
                broken: 1,
            },
            Alone {
                fig: 14,
                curves: vec![
                    (
                        "vector-robust (proposed): QoS outage",
                        pts(&rho, &[0.0, 0.0]),
                    ),
                    (
                        "vector-robust (proposed): EH outage",
                        pts(&rho, &[0.0, 0.125]),
                    ),
                    // Under vector errors the covariance design is not claimed outage-free.
                    (
                        "covariance-robust (proposed): QoS outage",
                        pts(&rho, &[0.0, 0.25]),
                    ),
                    (
                        "non-robust (designed for ϱ = 0): QoS outage",
                        pts(&rho, &[0.5, 0.5]),
                    ),
                ],
                want: vec![
                    "held   fig 14: vector-robust designs have no QoS outage under vector errors: margin +0.0000 (outage probability)",
                    "BROKEN fig 14: vector-robust designs have no EH outage under vector errors: margin -0.1250 (outage probability)",
                    "held   fig 14: non-robust QoS outage ≥ robust under vector errors: margin +0.2500 (outage probability)",
                ],
                not_want: vec!["fig 14: robust designs"],
                broken: 1,
            },
            Alone {
                fig: 15,
                curves: vec![
                    ("covariance-robust (Lemma 1)", pts(&rho, &[10.0, 9.0])),
                    ("vector-robust (S-procedure)", pts(&rho, &[9.75, 8.5])),
                ],
                want: vec![
                    "held   fig 15: covariance-robust (Lemma 1) ≥ vector-robust (S-procedure): margin +0.2500",
                ],
                not_want: vec![],
                broken: 0,
            },
            Alone {
                fig: 16,
                curves: vec![
                    ("group-connected BD-RIS", pts(&[1.0, 30.0], &[8.0, 10.0])),
                    (
                        "reciprocal group-connected BD-RIS",
                        pts(&[1.0, 30.0], &[7.75, 9.95]),
                    ),
                ],
                want: vec![
                    "held   fig 16: group-connected BD-RIS ≥ reciprocal group-connected BD-RIS: margin +0.0500",
                    "held   fig 16: reciprocal fully connected within 1 % of fully connected: margin +0.0500",
                ],
                not_want: vec![],
                broken: 0,
            },
            Alone {
                fig: 17,
                curves: vec![
                    ("fully connected (1024)", pts(&x2, &[10.0, 12.0])),
                    ("reciprocal (528)", pts(&x2, &[10.0, 11.5])),
                    ("band:5 (177)", pts(&x2, &[10.0, 11.5])),
                    ("band:2 (93)", pts(&x2, &[9.0, 11.0])),
                    ("tree (63)", pts(&x2, &[8.0, 10.0])),
                    ("single-connected (32)", pts(&x2, &[7.0, 10.25])),
                ],
                want: vec![
                    "held   fig 17: fully connected (1024) ≥ reciprocal (528): margin +0.0000",
                    "held   fig 17: band:5 (177) ≥ band:2 (93): margin +0.5000",
                    "BROKEN fig 17: tree (63) ≥ single-connected (32): margin -0.2500",
                    "held   fig 17: band:5 (177 impedances) within 0.1 % of reciprocal (528): margin +0.0100",
                ],
                not_want: vec![],
                broken: 1,
            },
        ];
        let g = [1.0, 4.0, 8.0, 16.0];
        // The band claim's margin is a − 0.99 b with b the last reciprocal point (10).
        let family = |fig: u32, band_last: f64, band_line: &'static str| Alone {
            fig,
            curves: vec![
                ("group-connected", pts(&g, &[9.0, 10.0, 11.0, 12.0])),
                (
                    "reciprocal group-connected",
                    pts(&g, &[9.0, 10.0, 10.0, 10.0]),
                ),
                ("band-connected", pts(&g, &[9.0, 9.5, 9.95, band_last])),
                ("stem-connected", pts(&g, &[9.0, 9.5, 9.5, 9.5])),
                ("forest-connected", pts(&g, &[9.0, 9.25, 9.5, 9.75])),
            ],
            want: vec![
                "held   fig 1X: group-connected ≥ reciprocal group-connected: margin +0.0000",
                "held   fig 1X: forest-connected never falls as G grows: margin +0.2500",
                "held   fig 1X: stem-connected never falls as G grows: margin +0.0000",
                band_line,
            ],
            not_want: vec![],
            // A last band point below 9.95 breaks two claims: the band falls, and it
            // is more than 1 % below the reciprocal surface.
            broken: if band_last < 9.95 { 2 } else { 0 },
        };
        let mut cases = cases;
        cases.push(family(
            18,
            10.0,
            "held   fig 18: band-connected, G ≥ 8, within 1 % of reciprocal fully connected: margin +0.0500",
        ));
        cases.push(family(
            19,
            9.8,
            "BROKEN fig 19: band-connected, G ≥ 8, within 1 % of reciprocal fully connected: margin -0.1000",
        ));
        for case in &cases {
            let curves: Vec<Curve<'_>> = case
                .curves
                .iter()
                .map(|(l, p)| (*l, p.as_slice()))
                .collect();
            let dir = results(&format!("fig{}", case.fig), &[(case.fig, &curves)]);
            let (broken, out) = check(&dir).unwrap();
            for w in &case.want {
                let w = w.replace("fig 1X", &format!("fig {}", case.fig));
                assert!(out.contains(&w), "fig {}: want `{w}` in\n{out}", case.fig);
            }
            for w in &case.not_want {
                assert!(!out.contains(w), "fig {}: `{w}` in\n{out}", case.fig);
            }
            assert_eq!(broken, case.broken, "{out}");
            std::fs::remove_dir_all(dir).ok();
        }
    }

    /// A paired claim reads its own rows only (a second pair with the same reference does
    /// not enter it), and an interval that touches 0 (lower end 0, or upper end 0) decides
    /// nothing: open, not held or broken.
    #[test]
    fn paired_claims_read_their_own_rows_and_a_touching_interval_is_open() {
        let dir = std::env::temp_dir().join(format!("bdris-trends-pairs-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("fig6")).unwrap();
        let header = crate::figure_csv::GAIN_HEADER.join(",");
        let judge = |body: &str| {
            std::fs::write(dir.join("fig6/fig6-gain.csv"), format!("{header}\n{body}")).unwrap();
            let mut c = no_claims();
            paired_gains(&mut c, &dir, 6).unwrap();
            c
        };
        let c =
            judge("0,A,B,20,1,0.5,1.5,3,1\n0,A,B,30,2,0.25,3.75,3,1\n1,C,B,20,-2,-3,-0.5,3,0\n");
        assert_eq!((c.held, c.broken, c.unshown), (1, 1, 0), "{}", c.out);
        assert!(
            c.out
                .contains("held   fig 6: A > B at every x (paired 95 % CI): margin +0.2500"),
            "{}",
            c.out
        );
        assert!(
            c.out
                .contains("BROKEN fig 6: C > B at every x (paired 95 % CI): margin -0.5000"),
            "{}",
            c.out
        );
        for rows in ["0,A,B,20,1,0,2,3,1\n", "0,A,B,20,-1,-2,0,3,0\n"] {
            let c = judge(rows);
            assert_eq!(
                (c.held, c.broken, c.unshown),
                (0, 0, 1),
                "{rows}: {}",
                c.out
            );
            assert!(c.out.starts_with("open   fig 6: A > B"), "{}", c.out);
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}
