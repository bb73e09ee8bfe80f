//! The figure CSV (`figN.csv`, a sweep's `NAME.csv`), written and read in this one place
//! with the csv crate, so that a label with commas, quotes or a newline reads back as it
//! was written.

use crate::curve::CurvePoint;
use crate::error::{Msg, StudyError};
use crate::gain::GainPoint;
use crate::sweep::Sweep;
use std::path::Path;

/// The columns after the mean's and standard error's.
const TAIL: [&str; 4] = [
    "feasible_fraction",
    "count",
    "mean_ao_iterations",
    "mean_solve_time_s",
];

/// The (mean, standard error) column names: sum-rate figures, then outage figures.
const MEANS: [(&str, &str); 2] = [
    ("mean_sum_rate_mbps", "stderr_mbps"),
    ("mean_outage", "stderr_outage"),
];

/// One row: a point with the label and scheme of its curve.
#[derive(Clone, Debug)]
pub struct Row {
    /// The curve's legend label.
    pub label: String,
    /// The scheme of the curve's series.
    pub scheme: String,
    /// The point.
    pub point: CurvePoint,
}

/// The header: series, label, scheme, x, the tunable impedances, the mean and standard
/// error columns, the rest.
fn header(mean: &str, stderr: &str) -> Vec<String> {
    ["series", "label", "scheme", "x", "impedances", mean, stderr]
        .into_iter()
        .chain(TAIL)
        .map(str::to_string)
        .collect()
}

/// The header of a CSV written before the impedances column (read as 0 impedances).
fn header_without_impedances(mean: &str, stderr: &str) -> Vec<String> {
    let mut h = header(mean, stderr);
    h.remove(4);
    h
}

/// Writes `rows` to `path` with the mean and standard error columns named `mean` and
/// `stderr` (one of [`MEANS`]).
pub(crate) fn write(path: &Path, mean: &str, stderr: &str, rows: &[Row]) -> Msg<()> {
    write_table(
        path,
        &header(mean, stderr),
        rows.iter().map(|r| {
            let p = &r.point;
            vec![
                p.series.to_string(),
                r.label.clone(),
                r.scheme.clone(),
                p.x.to_string(),
                p.impedances.to_string(),
                p.mean.to_string(),
                p.stderr.to_string(),
                p.feasible.to_string(),
                p.count.to_string(),
                p.ao_iterations.to_string(),
                p.time_s.to_string(),
            ]
        }),
    )
}

/// Writes a header and rows to `path` with the csv crate (fields quoted where they need
/// it); errors name the file.
fn write_table<H: AsRef<[u8]>>(
    path: &Path,
    header: &[H],
    rows: impl IntoIterator<Item = Vec<String>>,
) -> Msg<()> {
    let fail = |e: csv::Error| format!("{}: {e}", path.display());
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header).map_err(fail)?;
    for r in rows {
        w.write_record(&r).map_err(fail)?;
    }
    let bytes = w
        .into_inner()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    crate::files::write_atomic(path, &bytes)
}

/// A CSV read back: its header and its data rows with their line numbers.
struct Table<'a> {
    path: &'a Path,
    head: csv::StringRecord,
    rows: Vec<(u64, csv::StringRecord)>,
}

impl Table<'_> {
    fn at(&self, line: u64, why: &str) -> String {
        format!("{}: line {line}: {why}", self.path.display())
    }

    /// Field `k` of a row as a finite number.
    fn num(&self, (line, rec): &(u64, csv::StringRecord), k: usize) -> Msg<f64> {
        rec[k]
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| {
                self.at(
                    *line,
                    &format!("{} `{}` is not a finite number", &self.head[k], &rec[k]),
                )
            })
    }

    /// Field `k` of a row as a count.
    fn whole(&self, (line, rec): &(u64, csv::StringRecord), k: usize) -> Msg<usize> {
        rec[k].parse::<usize>().map_err(|_| {
            self.at(
                *line,
                &format!("{} `{}` is not a count", &self.head[k], &rec[k]),
            )
        })
    }
}

/// Reads `path`: a header `known` accepts (else the error says `expected`), then at least
/// one data row. Errors name the file and line: an empty or binary file, a foreign header
/// (a CSV without one would lose its first row), a row of the wrong width.
fn read_table<'a>(
    path: &'a Path,
    known: impl Fn(&csv::StringRecord) -> bool,
    expected: &str,
) -> Msg<Table<'a>> {
    let mut r = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_path(path)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let mut records = r.records();
    let at = |line: u64, why: &str| format!("{}: line {line}: {why}", path.display());
    let head = match records.next() {
        None => return Err(at(1, "empty file")),
        Some(h) => h.map_err(|e| at(1, &e.to_string()))?,
    };
    if !known(&head) {
        return Err(at(1, expected));
    }
    let mut rows = Vec::new();
    for rec in records {
        let rec = rec.map_err(|e| at(e.position().map_or(0, |p| p.line()), &e.to_string()))?;
        rows.push((rec.position().map_or(0, |p| p.line()), rec));
    }
    if rows.is_empty() {
        return Err(format!("{}: no data rows", path.display()));
    }
    Ok(Table { path, head, rows })
}

/// Reads a figure CSV: its rows, in file order. An error names the file and line: a
/// missing or foreign header (a CSV without one would lose its first row), a row of the
/// wrong width, a field that is not a finite number, no data rows, bytes that are not
/// text.
pub fn read(path: &Path) -> Result<Vec<Row>, StudyError> {
    read_msg(path).map_err(StudyError::Failed)
}

fn read_msg(path: &Path) -> Msg<Vec<Row>> {
    let expected = format!(
        "not a figure CSV header (expected `{}` or its outage form)",
        header(MEANS[0].0, MEANS[0].1).join(",")
    );
    let is =
        |head: &csv::StringRecord, h: Vec<String>| head.iter().eq(h.iter().map(String::as_str));
    let table = read_table(
        path,
        |head| {
            MEANS
                .iter()
                .any(|(m, s)| is(head, header(m, s)) || is(head, header_without_impedances(m, s)))
        },
        &expected,
    )?;
    // Columns after x move by one where the impedances column is there.
    let shift = usize::from(&table.head[4] == "impedances");
    table
        .rows
        .iter()
        .map(|row| {
            Ok(Row {
                label: row.1[1].to_string(),
                scheme: row.1[2].to_string(),
                point: CurvePoint {
                    series: table.whole(row, 0)?,
                    x: table.num(row, 3)?,
                    impedances: if shift == 1 { table.whole(row, 4)? } else { 0 },
                    mean: table.num(row, 4 + shift)?,
                    stderr: table.num(row, 5 + shift)?,
                    feasible: table.num(row, 6 + shift)?,
                    count: table.whole(row, 7 + shift)?,
                    ao_iterations: table.num(row, 8 + shift)?,
                    time_s: table.num(row, 9 + shift)?,
                },
            })
        })
        .collect()
}

/// The header of a gain CSV (`NAME-gain.csv`, [`crate::gain`]).
pub const GAIN_HEADER: [&str; 9] = [
    "series",
    "label",
    "reference",
    "x",
    "mean_gain_mbps",
    "ci95_low_mbps",
    "ci95_high_mbps",
    "count",
    "wins_fraction",
];

/// One row of a gain CSV: a gain point with its series' and reference's labels.
#[derive(Clone, Debug)]
pub struct GainRow {
    /// The paired series' label.
    pub label: String,
    /// Its reference's label.
    pub reference: String,
    /// The point.
    pub gain: GainPoint,
}

/// Writes the gain points of sweep `s` to `path` (an interval of fewer than two
/// realizations is left empty).
pub(crate) fn write_gains(path: &Path, s: &Sweep, gains: &[GainPoint]) -> Msg<()> {
    write_table(
        path,
        &GAIN_HEADER,
        gains.iter().map(|g| {
            let (lo, hi) = g.ci95.map_or((String::new(), String::new()), |(a, b)| {
                (a.to_string(), b.to_string())
            });
            vec![
                g.series.to_string(),
                s.series[g.series].label.clone(),
                s.series[g.reference].label.clone(),
                g.x.to_string(),
                g.mean.to_string(),
                lo,
                hi,
                g.count.to_string(),
                g.wins.to_string(),
            ]
        }),
    )
}

/// Reads a gain CSV, rows in file order; errors name the file and line. The reference's
/// index is not in the file: `GainRow::gain.reference` is `usize::MAX`.
pub fn read_gains(path: &Path) -> Result<Vec<GainRow>, StudyError> {
    read_gains_msg(path).map_err(StudyError::Failed)
}

fn read_gains_msg(path: &Path) -> Msg<Vec<GainRow>> {
    let expected = format!(
        "not a gain CSV header (expected `{}`)",
        GAIN_HEADER.join(",")
    );
    let table = read_table(path, |head| head.iter().eq(GAIN_HEADER), &expected)?;
    table
        .rows
        .iter()
        .map(|row| {
            let ci95 = match (row.1[5].is_empty(), row.1[6].is_empty()) {
                (true, true) => None,
                _ => Some((table.num(row, 5)?, table.num(row, 6)?)),
            };
            Ok(GainRow {
                label: row.1[1].to_string(),
                reference: row.1[2].to_string(),
                gain: GainPoint {
                    series: table.whole(row, 0)?,
                    reference: usize::MAX,
                    x: table.num(row, 3)?,
                    mean: table.num(row, 4)?,
                    ci95,
                    count: table.whole(row, 7)?,
                    wins: table.num(row, 8)?,
                },
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(series: usize) -> CurvePoint {
        CurvePoint::sample(series, 20.0, 900 + series, 6.5)
    }

    /// Labels with a comma, quotes and a newline read back as written (issue #30,
    /// class 3: they shifted the columns and `plot` could not read bdris's own CSV).
    #[test]
    fn awkward_labels_round_trip() {
        let dir = std::env::temp_dir().join(format!("bdris-csv-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("f.csv");
        let rows: Vec<Row> = ["A\",\"B, \"C", "line\nbreak", "plain"]
            .iter()
            .enumerate()
            .map(|(i, l)| Row {
                label: l.to_string(),
                scheme: "proposed".into(),
                point: point(i),
            })
            .collect();
        write(&path, "mean_sum_rate_mbps", "stderr_mbps", &rows).unwrap();
        let back = read(&path).unwrap();
        assert_eq!(back.len(), 3);
        for (a, b) in rows.iter().zip(&back) {
            assert_eq!(a.label, b.label);
            assert_eq!(a.point.series, b.point.series);
            assert_eq!(a.point.impedances, b.point.impedances);
            assert_eq!(a.point.stderr.to_bits(), b.point.stderr.to_bits());
        }
        // Without its header the first data row would be taken for one: refused.
        let text = std::fs::read_to_string(&path).unwrap();
        let body: String = text.lines().skip(1).collect::<Vec<_>>().join("\n");
        std::fs::write(&path, body).unwrap();
        assert!(
            read(&path)
                .unwrap_err()
                .to_string()
                .contains("line 1: not a figure CSV header")
        );
        // Binary garbage and a non-number name the line.
        std::fs::write(&path, [0xff, 0xfe, 0x00, 0x41]).unwrap();
        assert!(read(&path).is_err());
        std::fs::write(
            &path,
            format!(
                "{}\n0,a,proposed,20,900,NaN,0,1,3,4,0.1\n",
                header(MEANS[0].0, MEANS[0].1).join(",")
            ),
        )
        .unwrap();
        let e = read(&path).unwrap_err().to_string();
        assert!(
            e.contains("line 2") && e.contains("mean_sum_rate_mbps"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).ok();
    }

    /// A CSV written before the impedances column reads with 0 impedances and every
    /// other column where it was; the sum-rate header with the column reads too.
    #[test]
    fn a_csv_without_the_impedances_column_still_reads() {
        let dir = std::env::temp_dir().join(format!("bdris-csv-old-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("old.csv");
        std::fs::write(
            &path,
            format!(
                "{}\n1,b,b1,30,9.5,0.25,0.5,4,2.5,0.125\n",
                header_without_impedances(MEANS[1].0, MEANS[1].1).join(",")
            ),
        )
        .unwrap();
        let rows = read(&path).unwrap();
        let p = &rows[0].point;
        assert_eq!((p.series, p.impedances, p.count), (1, 0, 4));
        assert_eq!((p.x, p.mean, p.stderr, p.feasible), (30.0, 9.5, 0.25, 0.5));
        assert_eq!((p.ao_iterations, p.time_s), (2.5, 0.125));
        std::fs::write(
            &path,
            format!(
                "{}\n1,b,b1,30,30,9.5,0.25,0.5,4,2.5,0.125\n",
                header(MEANS[0].0, MEANS[0].1).join(",")
            ),
        )
        .unwrap();
        let p = read(&path).unwrap()[0].point.clone();
        assert_eq!((p.impedances, p.mean, p.time_s), (30, 9.5, 0.125));
        std::fs::remove_dir_all(&dir).ok();
    }
}
