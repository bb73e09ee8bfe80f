//! Sweep files: a study as TOML (`bdris sweep FILE.toml`), and the paper's figures as the
//! same files (`sweeps/figN.toml`, embedded in the binary). The format:
//!
//! ```toml
//! name = "my-study"              # results directory (default: the file's stem)
//! title = "Sum-rate vs P_max"    # plot title
//! kind = "sum-rate"              # sum-rate | convergence | outage-covariance | outage-vector
//! x_label = "P_max (dBm)"
//! fig = 6                        # the paper's figures only: keys their channel streams
//! x_axis = "impedances"          # optional: plot against each point's tunable impedances
//!
//! [x]                            # not for convergence (x = AO iteration)
//! key = "p_max_dbm"              # any scenario field by its dotted path, or group_size
//!                                # (series schemes group, group-reciprocal, forest, band
//!                                # or stem, sized by x: group:G, band:G, …)
//! values = [20, 25, 30]          # or: range = [20, 40, 5] (start, stop, step)
//!
//! [base]                         # optional
//! preset = "default"
//! set = { r_min_mbps = 0.5, "links.bs_ris.exponent" = 2.2 }
//!
//! [[series]]
//! label = "BD-RIS"
//! scheme = "proposed"            # default proposed
//! set = { "design.error_model" = "vector" }
//! stage1 = "sdr"                 # optional: this curve's Stage-1 engine (socp | sdr)
//! paired = "RIS"                 # optional: a gain panel of this curve minus that one
//! ```

use crate::error::{Msg, StudyError};
use crate::sweep::{
    Base, CONVERGENCE_ITERS, GROUP_SIZE, Kind, SIZED_FAMILIES, Series, Sweep, XAxis,
};
use bdris_system::robustness::ErrorModel;
use serde::Deserialize;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    fig: Option<u32>,
    name: Option<String>,
    title: String,
    kind: String,
    x_label: Option<String>,
    x_axis: Option<String>,
    x: Option<FileX>,
    base: Option<FileBase>,
    series: Vec<FileSeries>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileX {
    key: String,
    values: Option<Vec<f64>>,
    range: Option<Vec<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileBase {
    preset: Option<String>,
    set: Option<toml::Table>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileSeries {
    label: String,
    scheme: Option<String>,
    set: Option<toml::Table>,
    stage1: Option<String>,
    paired: Option<String>,
}

/// The `key=value` pairs of a TOML table, nested tables flattened to dotted keys, values
/// written as `--set` reads them.
/// The first key that a set gives twice (`{ eh = { enabled = false }, "eh.enabled" =
/// true }` is one key, `eh.enabled`, twice).
fn twice(set: &[(String, String)]) -> Option<&str> {
    set.iter()
        .enumerate()
        .find(|(i, (k, _))| set[..*i].iter().any(|(j, _)| j == k))
        .map(|(_, (k, _))| k.as_str())
}

fn pairs(prefix: &str, t: &toml::Table, out: &mut Vec<(String, String)>) {
    for (k, v) in t {
        let key = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            toml::Value::Table(inner) => pairs(&key, inner, out),
            toml::Value::String(s) => out.push((key, s.clone())),
            toml::Value::Integer(i) => out.push((key, i.to_string())),
            toml::Value::Float(f) => out.push((key, f.to_string())),
            other => out.push((key, other.to_string())),
        }
    }
}

/// The x keys whose values are counts (sizes of the system, the group size).
const INTEGER_KEYS: [&str; 4] = ["ris_elements", "users", "bs_antennas", "group_size"];

/// A value of a `range`: start + k·step, rounded to 12 significant digits so that
/// `[0, 0.1, 0.02]` gives 0.06, not 0.060000000000000005.
fn range(start: f64, stop: f64, step: f64) -> Result<Vec<f64>, String> {
    if !(start.is_finite() && stop.is_finite() && step.is_finite() && step > 0.0) {
        return Err(format!(
            "x.range: need finite start and stop and a step > 0, got [{start}, {stop}, {step}]"
        ));
    }
    let n = ((stop - start) / step + 1e-9).floor();
    if !(0.0..=10_000.0).contains(&n) {
        return Err(format!(
            "x.range: [{start}, {stop}, {step}] gives {} points (1 to 10001 allowed)",
            n + 1.0
        ));
    }
    (0..=n as usize)
        .map(|k| {
            format!("{:.11e}", start + k as f64 * step)
                .parse::<f64>()
                .map_err(|e| e.to_string())
        })
        .collect()
}

/// Reads and parses the sweep file at `path`; its stem is the default name.
pub fn load(path: &std::path::Path) -> Result<Sweep, StudyError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| StudyError::invalid(format!("{}: {e}", path.display())))?;
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("sweep");
    parse(&text, &path.display().to_string(), stem)
}

/// Parses a sweep file; `what` names it in errors, `stem` is the default name. Every
/// series' overrides and the x key are tried on the base scenario, so a misspelt field
/// is an error here, not after hours of solving.
pub fn parse(text: &str, what: &str, stem: &str) -> Result<Sweep, StudyError> {
    parse_text(text, what, stem).map_err(StudyError::Invalid)
}

fn parse_text(text: &str, what: &str, stem: &str) -> Msg<Sweep> {
    let f: File = toml::from_str(text).map_err(|e| format!("{what}: {e}"))?;
    let err = |m: String| format!("{what}: {m}");
    let kind = match f.kind.as_str() {
        "sum-rate" => Kind::SumRate,
        "convergence" => Kind::Convergence,
        "outage-covariance" => Kind::Outage(ErrorModel::Covariance),
        "outage-vector" => Kind::Outage(ErrorModel::Vector),
        other => {
            return Err(err(format!(
                "kind: unknown `{other}` (expected sum-rate, convergence, outage-covariance or outage-vector)"
            )));
        }
    };
    let (x_key, x) = match (kind, f.x) {
        (Kind::Convergence, None) => (None, (0..=CONVERGENCE_ITERS).map(|i| i as f64).collect()),
        (Kind::Convergence, Some(_)) => {
            return Err(err(
                "x: a convergence sweep has no x table (x = AO iteration)".into(),
            ));
        }
        (_, None) => return Err(err("x: missing (key and values or range)".into())),
        (_, Some(x)) => {
            let values = match (x.values, x.range) {
                (Some(v), None) => v,
                (None, Some(r)) => match r[..] {
                    [a, b, c] => range(a, b, c).map_err(err)?,
                    _ => {
                        return Err(err(format!(
                            "x.range: three numbers [start, stop, step], got {}",
                            r.len()
                        )));
                    }
                },
                _ => return Err(err("x: give exactly one of values and range".into())),
            };
            if values.is_empty() || values.iter().any(|v| !v.is_finite()) {
                return Err(err("x.values: need at least one finite value".into()));
            }
            // A count is solved as a count: 2.5 users would be rounded, silently.
            if INTEGER_KEYS.contains(&x.key.as_str()) {
                if let Some(v) = values
                    .iter()
                    .find(|v| v.fract() != 0.0 || **v < 0.0 || **v > 1e9)
                {
                    return Err(err(format!(
                        "x.values: `{}` is a count, so every value must be a whole number from 0 to 1e9 (got {v:e})",
                        x.key
                    )));
                }
            }
            (Some(x.key), values)
        }
    };
    if f.series.is_empty() {
        return Err(err("series: at least one [[series]] is needed".into()));
    }
    let x_axis = match f.x_axis.as_deref() {
        None | Some("swept") => XAxis::Swept,
        Some("impedances") if kind == Kind::SumRate => XAxis::Impedances,
        Some("impedances") => {
            return Err(err(format!(
                "x_axis: \"impedances\" needs kind = \"sum-rate\" (this sweep is {})",
                f.kind
            )));
        }
        Some(other) => {
            return Err(err(format!(
                "x_axis: unknown `{other}` (expected swept or impedances)"
            )));
        }
    };
    let base = f
        .base
        .map(|b| {
            let mut set = Vec::new();
            if let Some(t) = &b.set {
                pairs("", t, &mut set);
            }
            if let Some(k) = twice(&set) {
                return Err(err(format!("base.set: `{k}` is given twice")));
            }
            Ok(Base {
                preset: b.preset.unwrap_or_else(|| "default".into()),
                set,
            })
        })
        .transpose()?;
    let series: Vec<Series> = f
        .series
        .into_iter()
        .map(|s| {
            let mut set = Vec::new();
            if let Some(t) = &s.set {
                pairs("", t, &mut set);
            }
            if let Some(k) = twice(&set) {
                return Err(err(format!(
                    "series `{}`: set: `{k}` is given twice",
                    s.label
                )));
            }
            // The x value is set at every point: a series' own value of the x key would be
            // overridden there.
            if let Some((k, _)) = set.iter().find(|(k, _)| Some(k) == x_key.as_ref()) {
                return Err(err(format!(
                    "series `{}`: set: `{k}` is the x key, which the x values set at every point",
                    s.label
                )));
            }
            let stage1 = s.stage1.as_deref().map(str::parse).transpose().map_err(
                |e: bdris_system::SystemError| err(format!("series `{}`: {e}", s.label)),
            )?;
            Ok(Series {
                label: s.label,
                scheme: s.scheme.unwrap_or_else(|| "proposed".into()),
                set,
                stage1,
                paired: s.paired,
            })
        })
        .collect::<Result<_, String>>()?;
    let sweep = Sweep {
        fig: f.fig.unwrap_or(0),
        name: match (f.fig, f.name) {
            (_, Some(n)) => Some(n),
            (Some(_), None) => None,
            (None, None) => Some(stem.to_string()),
        },
        base,
        title: f.title,
        x_label: f
            .x_label
            .unwrap_or_else(|| x_key.clone().unwrap_or_else(|| "AO iteration".into())),
        x_key,
        x,
        series,
        kind,
        x_axis,
    };
    check(&sweep).map_err(err)?;
    check_pairs(&sweep).map_err(err)?;
    Ok(sweep)
}

/// Every `paired` names another series of a sweep whose records are sum-rates.
fn check_pairs(s: &Sweep) -> Msg<()> {
    for (i, series) in s.series.iter().enumerate() {
        let Some(p) = &series.paired else { continue };
        let what = format!("series {} (`{}`): paired", i + 1, series.label);
        if matches!(s.kind, Kind::Outage(_)) {
            return Err(format!(
                "{what}: an outage sweep has no gain panel (its curves are outage fractions of one design each)"
            ));
        }
        if s.series.iter().filter(|o| &o.label == p).count() > 1 {
            return Err(format!("{what}: `{p}` labels several series"));
        }
        match s.series.iter().position(|o| &o.label == p) {
            None => {
                return Err(format!(
                    "{what}: no series is labelled `{p}` (labels: {})",
                    s.series
                        .iter()
                        .map(|o| format!("`{}`", o.label))
                        .collect::<Vec<_>>()
                        .join(", ")
                ));
            }
            Some(j) if j == i => return Err(format!("{what}: a series is not paired with itself")),
            Some(_) => {}
        }
    }
    Ok(())
}

/// Every series' scenario builds at the first and last x.
fn check(s: &Sweep) -> Result<(), String> {
    if let Some(n) = &s.name {
        if n.is_empty() || n.contains(['/', '\\']) || n.starts_with('.') {
            return Err(format!("name: `{n}` is not a directory name"));
        }
    }
    let base = s.base_config()?;
    for (i, series) in s.series.iter().enumerate() {
        let what = format!("series {} (`{}`)", i + 1, series.label);
        // On a group-size axis the scheme is a family (group, group-reciprocal, forest,
        // band, stem), made `FAMILY:G` at each x (`Sweep::scheme_name_at`).
        let sized = s.x_key.as_deref() == Some(GROUP_SIZE);
        if sized && !SIZED_FAMILIES.contains(&series.scheme.as_str()) {
            return Err(format!(
                "{what}: x.key = \"{GROUP_SIZE}\" needs scheme = one of {} (it becomes FAMILY:G at each x, e.g. group:G)",
                SIZED_FAMILIES.map(|f| format!("\"{f}\"")).join(", ")
            ));
        }
        let points: Vec<usize> = if sized {
            (0..s.x.len()).collect()
        } else {
            vec![0]
        };
        // (point, scheme name, scheme) for each scheme the series solves.
        let schemes = points
            .into_iter()
            .map(|xi| {
                let name = s.scheme_name_at(i, xi);
                name.parse::<bdris_system::schemes::Scheme>()
                    .map(|scheme| (xi, name, scheme))
                    .map_err(|e| format!("{what}: {e}"))
            })
            .collect::<Result<Vec<_>, String>>()?;
        let mut cfg = base.clone();
        for (k, v) in &series.set {
            cfg.set(k, v).map_err(|e| format!("{what}: set {e}"))?;
        }
        for x in [s.x[0], s.x[s.x.len() - 1]] {
            let mut c = cfg.clone();
            match s.x_key.as_deref() {
                Some(GROUP_SIZE) | None => {}
                Some(key) => c
                    .set(key, &crate::sweep::format_value(key, x))
                    .map_err(|e| format!("x.key: {e}"))?,
            }
            c.validate()
                .map_err(|e| format!("{what} at x = {}: {e}", crate::sweep::number_text(x)))?;
            // The surface must exist on this L (a group size that does not divide it):
            // on a group-size axis each x's own scheme (L does not move with x there).
            for (xi, name, scheme) in &schemes {
                let at = if sized { s.x[*xi] } else { x };
                if let Some(a) = scheme.surface() {
                    a.manifold(c.ris_elements).map_err(|e| {
                        format!(
                            "{what}: `{name}` at x = {}: {e}",
                            crate::sweep::number_text(at)
                        )
                    })?;
                }
            }
        }
    }
    Ok(())
}

/// The file of a sweep (what `parse` reads back as the same sweep).
pub fn render(s: &Sweep) -> String {
    use std::fmt::Write;
    let q = |t: &str| toml::Value::String(t.to_string()).to_string();
    let num = |x: f64| {
        if x.fract() == 0.0 && x.abs() < 1e15 {
            format!("{x:.1}")
        } else {
            crate::sweep::number_text(x)
        }
    };
    // A number that reads back as the same text is written bare, anything else quoted.
    let value = |v: &str| {
        let bare = v.parse::<i64>().is_ok_and(|i| i.to_string() == v)
            || v.parse::<f64>()
                .is_ok_and(|f| f.is_finite() && f.to_string() == v);
        if bare { v.to_string() } else { q(v) }
    };
    let key = |k: &str| {
        if k.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        {
            k.to_string()
        } else {
            q(k)
        }
    };
    let table = |set: &[(String, String)]| {
        let items: Vec<String> = set
            .iter()
            .map(|(k, v)| format!("{} = {}", key(k), value(v)))
            .collect();
        format!("{{ {} }}", items.join(", "))
    };
    let kind = match s.kind {
        Kind::SumRate => "sum-rate",
        Kind::Convergence => "convergence",
        Kind::Outage(ErrorModel::Covariance) => "outage-covariance",
        Kind::Outage(ErrorModel::Vector) => "outage-vector",
    };
    let mut t = String::new();
    if s.fig != 0 {
        let _ = writeln!(t, "fig = {}", s.fig);
    }
    if let Some(n) = &s.name {
        let _ = writeln!(t, "name = {}", q(n));
    }
    let _ = writeln!(t, "title = {}", q(&s.title));
    let _ = writeln!(t, "kind = \"{kind}\"");
    let _ = writeln!(t, "x_label = {}", q(&s.x_label));
    if s.x_axis == XAxis::Impedances {
        t.push_str("x_axis = \"impedances\"\n");
    }
    if let Some(key) = &s.x_key {
        let values: Vec<String> = s.x.iter().map(|&x| num(x)).collect();
        let _ = writeln!(
            t,
            "\n[x]\nkey = {}\nvalues = [{}]",
            q(key),
            values.join(", ")
        );
    }
    if let Some(b) = &s.base {
        let _ = writeln!(t, "\n[base]\npreset = {}", q(&b.preset));
        if !b.set.is_empty() {
            let _ = writeln!(t, "set = {}", table(&b.set));
        }
    }
    for se in &s.series {
        let _ = writeln!(
            t,
            "\n[[series]]\nlabel = {}\nscheme = {}",
            q(&se.label),
            q(&se.scheme)
        );
        if !se.set.is_empty() {
            let _ = writeln!(t, "set = {}", table(&se.set));
        }
        if let Some(e) = se.stage1 {
            let _ = writeln!(t, "stage1 = {}", q(e.name()));
        }
        if let Some(p) = &se.paired {
            let _ = writeln!(t, "paired = {}", q(p));
        }
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `x_axis = "impedances"` is read, written back, and refused where a figure has no
    /// sum-rate per point (convergence) or with an unknown value.
    #[test]
    fn the_impedance_axis_is_read_and_checked() {
        let file = |kind: &str, axis: &str, x: &str| {
            format!(
                "title = \"t\"\nkind = \"{kind}\"\nx_axis = \"{axis}\"\n{x}[[series]]\nlabel = \"a\"\nscheme = \"band\"\n"
            )
        };
        let x = "[x]\nkey = \"group_size\"\nvalues = [1, 3]\n";
        let s = parse(&file("sum-rate", "impedances", x), "f.toml", "st").unwrap();
        assert_eq!(s.x_axis, XAxis::Impedances);
        assert_eq!(parse(&render(&s), "mem", "st").unwrap(), s);
        let s = parse(&file("sum-rate", "swept", x), "f.toml", "st").unwrap();
        assert_eq!(s.x_axis, XAxis::Swept);
        assert!(!render(&s).contains("x_axis"));
        let e = parse(&file("convergence", "impedances", ""), "f.toml", "st")
            .unwrap_err()
            .to_string();
        assert!(e.contains("x_axis") && e.contains("sum-rate"), "{e}");
        let e = parse(&file("sum-rate", "log", x), "f.toml", "st")
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown `log`"), "{e}");
    }

    #[test]
    fn every_shipped_figure_round_trips_through_render() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../sweeps");
        for s in crate::shipped::all() {
            let text = render(&s);
            assert_eq!(
                parse(&text, "mem", "unused").unwrap(),
                s,
                "fig {}:\n{text}",
                s.fig
            );
            // The files are in the canonical form render writes.
            let file = std::fs::read_to_string(dir.join(format!("fig{}.toml", s.fig))).unwrap();
            assert_eq!(file, text, "fig {}", s.fig);
        }
    }

    /// What a sweep file says is applied or refused, never dropped (issue #30): a range
    /// of four numbers, a key given twice in one set (as a table and as a dotted key),
    /// a series' own value of the x key.
    #[test]
    fn nothing_in_a_sweep_file_is_silently_dropped() {
        let file = |x: &str, series: &str| {
            format!(
                "title = \"t\"\nkind = \"sum-rate\"\n[x]\nkey = \"p_max_dbm\"\n{x}\n[[series]]\nlabel = \"a\"\n{series}"
            )
        };
        for (text, want) in [
            (file("range = [1, 2, 1, 1]", ""), "three numbers"),
            (
                file(
                    "values = [20]",
                    "set = { eh = { enabled = false }, \"eh.enabled\" = true }",
                ),
                "`eh.enabled` is given twice",
            ),
            (
                file("values = [20]", "set = { p_max_dbm = 30 }"),
                "is the x key",
            ),
        ] {
            let e = parse(&text, "f.toml", "st").unwrap_err().to_string();
            assert!(e.contains(want) && e.contains("f.toml"), "{e}");
        }
        assert!(
            parse(
                &file("range = [1, 2, 1]", "set = { users = 3 }"),
                "f.toml",
                "st"
            )
            .is_ok()
        );
    }

    /// Far-from-1 x values reach the scenario as the numbers they are (1e300 was written
    /// as 301 digits, a TOML integer that overflows) and the error names the value as
    /// written; every magnitude round-trips through the text.
    #[test]
    fn extreme_x_values_are_numbers_in_messages_and_overrides() {
        let text = "title = \"t\"\nkind = \"sum-rate\"\n[x]\nkey = \"p_max_dbm\"\nvalues = [20, 1e300]\n[[series]]\nlabel = \"a\"\n";
        let e = parse(text, "f.toml", "st").unwrap_err().to_string();
        assert!(
            e.contains("at x = 1e300: p_max_dbm") && e.len() < 300,
            "{e}"
        );
        for x in [1e300, -2.5e-300, 1e15, 123456.75, 1e-5, 9.99e-6, 0.0, 20.0] {
            let t = crate::sweep::number_text(x);
            assert_eq!(t.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{t}");
            assert!(t.len() < 25, "{t}");
        }
    }

    /// A group-size axis takes the sized families (each made `FAMILY:G` at each x) and
    /// refuses any other scheme, naming them; a G that does not divide L is refused
    /// before anything runs, naming the scheme and x.
    #[test]
    fn a_group_size_axis_takes_every_sized_family() {
        let file = |scheme: &str| {
            format!(
                "title = \"t\"\nkind = \"sum-rate\"\n[x]\nkey = \"group_size\"\nvalues = [1, 2, 5]\n[[series]]\nlabel = \"a\"\nscheme = \"{scheme}\"\n"
            )
        };
        for scheme in SIZED_FAMILIES {
            let s = parse(&file(scheme), "f.toml", "st").unwrap();
            assert_eq!(s.scheme_name_at(0, 2), format!("{scheme}:5"));
        }
        for other in ["proposed", "tree"] {
            let e = parse(&file(other), "f.toml", "st").unwrap_err().to_string();
            assert!(
                e.contains("\"group\", \"group-reciprocal\", \"forest\", \"band\", \"stem\""),
                "{e}"
            );
        }
        let e = parse(
            &file("forest").replace("[1, 2, 5]", "[1, 4]"),
            "f.toml",
            "st",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("`forest:4` at x = 4") && e.contains("does not divide"),
            "{e}"
        );
    }

    /// A count on the x axis takes whole numbers only (issue #30, class 8: `users = [2,
    /// 2.5, 3.4]` solved 2, 3 and 3 users under the labels 2.5 and 3.4).
    #[test]
    fn counts_on_the_x_axis_must_be_whole_numbers() {
        for key in INTEGER_KEYS {
            let scheme = if key == "group_size" {
                "group"
            } else {
                "proposed"
            };
            let series = format!("[[series]]\nlabel = \"a\"\nscheme = \"{scheme}\"\n");
            let text = format!(
                "title = \"t\"\nkind = \"sum-rate\"\n[x]\nkey = \"{key}\"\nvalues = [2, 2.5, 3.4]\n{series}"
            );
            let e = parse(&text, "f.toml", "st").unwrap_err().to_string();
            assert!(
                e.contains(key) && e.contains("2.5") && e.contains("whole"),
                "{e}"
            );
            let ok = text.replace("2.5, 3.4", "3, 5");
            assert_eq!(parse(&ok, "f.toml", "st").unwrap().x, vec![2.0, 3.0, 5.0]);
        }
    }

    /// `paired` names another series of a sum-rate or convergence sweep; it and a
    /// series' `stage1` are written back by `render`.
    #[test]
    fn pairs_are_checked_and_rendered() {
        let file = |kind: &str, a: &str, b: &str| {
            format!(
                "title = \"t\"\nkind = \"{kind}\"\n[x]\nkey = \"csi_error_ratio\"\nvalues = [0, 0.1]\n[[series]]\nlabel = \"A\"\n{a}\n[[series]]\nlabel = \"B\"\nscheme = \"b1\"\n{b}\n"
            )
        };
        let ok = parse(
            &file("sum-rate", "paired = \"B\"\nstage1 = \"sdr\"", ""),
            "f",
            "st",
        )
        .unwrap();
        assert_eq!(ok.series[0].paired.as_deref(), Some("B"));
        assert_eq!(parse(&render(&ok), "f", "st").unwrap(), ok);
        for (text, want) in [
            (
                file("sum-rate", "paired = \"C\"", ""),
                "no series is labelled `C`",
            ),
            (
                file("sum-rate", "paired = \"A\"", ""),
                "not paired with itself",
            ),
            (
                file("outage-covariance", "paired = \"B\"", ""),
                "outage sweep has no gain panel",
            ),
            (
                file("sum-rate", "paired = \"B\"", "").replace("label = \"A\"", "label = \"B\""),
                "labels several series",
            ),
        ] {
            let e = parse(&text, "f.toml", "st").unwrap_err().to_string();
            assert!(e.contains(want) && e.contains("paired"), "{e}");
        }
    }

    #[test]
    fn ranges_and_errors() {
        let text =
            |x: &str, series: &str| format!("title = \"t\"\nkind = \"sum-rate\"\n{x}\n{series}");
        let one = "[[series]]\nlabel = \"a\"\n";
        let s = parse(
            &text(
                "[x]\nkey = \"csi_error_ratio\"\nrange = [0, 0.1, 0.02]",
                one,
            ),
            "f",
            "st",
        )
        .unwrap();
        assert_eq!(s.x, vec![0.0, 0.02, 0.04, 0.06, 0.08, 0.1]);
        assert_eq!(s.name.as_deref(), Some("st"));
        assert_eq!(s.series[0].scheme, "proposed");
        let e = parse(
            &text("[x]\nkey = \"p_max_dbmm\"\nvalues = [20]", one),
            "f",
            "st",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("p_max_dbmm"), "{e}");
        let e = parse(
            &text(
                "[x]\nkey = \"p_max_dbm\"\nvalues = [20]",
                "[[series]]\nlabel = \"a\"\nscheme = \"b9\"\n",
            ),
            "f",
            "st",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("series 1") && e.contains("b9"), "{e}");
        let e = parse(
            &text(
                "[x]\nkey = \"p_max_dbm\"\nvalues = [20]",
                "[[series]]\nlabel = \"a\"\nset = { users = \"many\" }\n",
            ),
            "f",
            "st",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("users"), "{e}");
        let e = parse(
            &text(
                "[x]\nkey = \"p_max_dbm\"\nvalues = [20]\nrange = [1, 2, 1]",
                one,
            ),
            "f",
            "st",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("exactly one"), "{e}");
        let e = parse(
            &text("[x]\nkey = \"p_max_dbm\"\nvalues = [20]", one).replace("sum-rate", "rates"),
            "f",
            "st",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("kind"), "{e}");
        let e = parse(
            &text("[x]\nkey = \"p_max_dbm\"\nvalues = [20]\ncolour = 1", one),
            "f",
            "st",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("colour"), "{e}");
    }
}
