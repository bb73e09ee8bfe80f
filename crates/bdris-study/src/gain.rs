//! Paired gains: a series minus its reference series (`paired = "LABEL"` in a sweep
//! file), realization by realization. Every series of a point sees the same channel
//! (common random numbers), so the differences are paired and their spread is the
//! spread of the gain, not of the channels: a confidence interval on the mean gain says
//! whether it is significant where two curves' overlapping error bars cannot.

use crate::curve::CurvePoint;
use crate::sweep::{Series, Sweep};

/// The mean gain of one series over its reference at one x.
#[derive(Clone, Debug, PartialEq)]
pub struct GainPoint {
    /// The paired series' index.
    pub series: usize,
    /// Its reference series' index.
    pub reference: usize,
    /// x value.
    pub x: f64,
    /// Mean of the per-realization differences (series − reference), in the unit of the
    /// figure's mean (Mbit/s).
    pub mean: f64,
    /// The 95 % confidence interval of the mean (Student t, n − 1 degrees of freedom);
    /// `None` with fewer than two realizations.
    pub ci95: Option<(f64, f64)>,
    /// Realizations with both records.
    pub count: usize,
    /// Fraction of them where the series is strictly above its reference.
    pub wins: f64,
}

/// The 0.975 quantile of Student's t with `dof` degrees of freedom (the 95 % two-sided
/// interval's factor): the table to 30, then the Cornish–Fisher expansion in 1/ν to the
/// third order (error below 2e-6 from ν = 31 on, falling as 1/ν⁴); `dof` = 0 gives
/// infinity.
pub fn t975(dof: usize) -> f64 {
    const TABLE: [f64; 30] = [
        12.706_205, 4.302_653, 3.182_446, 2.776_445, 2.570_582, 2.446_912, 2.364_624, 2.306_004,
        2.262_157, 2.228_139, 2.200_985, 2.178_813, 2.160_369, 2.144_787, 2.131_450, 2.119_905,
        2.109_816, 2.100_922, 2.093_024, 2.085_963, 2.079_614, 2.073_873, 2.068_658, 2.063_899,
        2.059_539, 2.055_529, 2.051_831, 2.048_407, 2.045_230, 2.042_272,
    ];
    match dof {
        0 => f64::INFINITY,
        1..=30 => TABLE[dof - 1],
        _ => {
            let z: f64 = 1.959_963_984_540_054;
            let v = dof as f64;
            let (z3, z5, z7) = (z.powi(3), z.powi(5), z.powi(7));
            z + (z3 + z) / (4.0 * v)
                + (5.0 * z5 + 16.0 * z3 + 3.0 * z) / (96.0 * v * v)
                + (3.0 * z7 + 19.0 * z5 + 17.0 * z3 - 15.0 * z) / (384.0 * v * v * v)
        }
    }
}

/// The gain point of `diffs` (series − reference, one per realization).
pub fn gain_point(series: usize, reference: usize, x: f64, diffs: &[f64]) -> GainPoint {
    let n = diffs.len();
    let mean = diffs.iter().sum::<f64>() / n.max(1) as f64;
    let ci95 = (n >= 2).then(|| {
        let var = diffs.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        let half = t975(n - 1) * (var / n as f64).sqrt();
        (mean - half, mean + half)
    });
    GainPoint {
        series,
        reference,
        x,
        mean,
        ci95,
        count: n,
        wins: diffs.iter().filter(|&&d| d > 0.0).count() as f64 / n.max(1) as f64,
    }
}

/// The gain panel as a sweep of its own (one curve per paired series, labelled
/// "A − B") and its points (the error bar: the half-width of the 95 % interval).
pub(crate) fn panel(s: &Sweep, gains: &[GainPoint]) -> (Sweep, Vec<CurvePoint>) {
    let mut pairs: Vec<(usize, usize)> = gains.iter().map(|g| (g.series, g.reference)).collect();
    pairs.dedup();
    let series = pairs
        .iter()
        .map(|&(a, b)| Series {
            label: format!("{} − {}", s.series[a].label, s.series[b].label),
            scheme: s.series[a].scheme.clone(),
            set: Vec::new(),
            stage1: None,
            paired: None,
        })
        .collect();
    let points = gains
        .iter()
        .map(|g| CurvePoint {
            series: pairs
                .iter()
                .position(|&p| p == (g.series, g.reference))
                .expect("every pair is listed"),
            x: g.x,
            impedances: 0,
            mean: g.mean,
            stderr: g.ci95.map_or(0.0, |(lo, hi)| 0.5 * (hi - lo)),
            feasible: 1.0,
            count: g.count,
            ao_iterations: 0.0,
            time_s: 0.0,
        })
        .collect();
    // A pair's two series have different impedances at one x: the gains are drawn
    // against the swept value.
    let x_label = match s.x_axis {
        crate::sweep::XAxis::Impedances => s.x_key.clone().unwrap_or_else(|| s.x_label.clone()),
        crate::sweep::XAxis::Swept => s.x_label.clone(),
    };
    let panel = Sweep {
        title: format!("{}: paired gains", s.title),
        series,
        x_label,
        x_axis: crate::sweep::XAxis::Swept,
        ..s.clone()
    };
    (panel, points)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Known values of t₀.₉₇₅ (R's `qt(0.975, ν)` to 10 digits): the table's exactly, and
    /// beyond it the expansion's to its truncation error, which the first omitted term
    /// bounds: 1.75e-6 at ν = 31, falling as 1/ν⁴ (the bound 2e-6 (31/ν)⁴ + 1e-9). Any
    /// changed sign or coefficient of a kept term moves the value by more than that.
    #[test]
    fn t_quantiles() {
        for (dof, t) in [(1, 12.706_205), (10, 2.228_139), (30, 2.042_272)] {
            assert_eq!(t975(dof), t, "ν = {dof}");
        }
        for (dof, t) in [
            (31, 2.039_513_446),
            (40, 2.021_075_390),
            (60, 2.000_297_822),
            (120, 1.979_930_405),
            (1000, 1.962_339_081),
        ] {
            let bound = 2e-6 * (31.0 / dof as f64).powi(4) + 1e-9;
            let err = (t975(dof) - t).abs();
            assert!(
                err < bound,
                "ν = {dof}: {} (error {err:e}, bound {bound:e})",
                t975(dof)
            );
        }
        assert!(t975(0).is_infinite());
    }

    /// The panel: one curve per pair, labelled "A − B", its error bar the interval's
    /// half-width (none without an interval), its title the sweep's with "paired gains".
    #[test]
    fn the_panel_draws_the_interval_as_the_error_bar() {
        let s = crate::shipped::figure(6, true).unwrap();
        let gains = [
            GainPoint {
                series: 0,
                reference: 1,
                x: 20.0,
                mean: 2.0,
                ci95: Some((1.0, 3.5)),
                count: 5,
                wins: 1.0,
            },
            GainPoint {
                series: 0,
                reference: 1,
                x: 30.0,
                mean: 0.5,
                ci95: None,
                count: 1,
                wins: 1.0,
            },
        ];
        let (panel, points) = panel(&s, &gains);
        assert_eq!(panel.series.len(), 1);
        assert_eq!(
            panel.series[0].label,
            format!("{} − {}", s.series[0].label, s.series[1].label)
        );
        assert_eq!(panel.title, format!("{}: paired gains", s.title));
        assert_eq!((points[0].mean, points[0].stderr), (2.0, 1.25));
        assert_eq!((points[1].mean, points[1].stderr), (0.5, 0.0));
        assert_eq!(points[0].count, 5);
    }

    /// Differences 1, 2, 3: mean 2, s = 1, half-width t(2)·1/√3.
    #[test]
    fn a_gain_point_by_hand() {
        let g = gain_point(0, 1, 20.0, &[1.0, 2.0, 3.0]);
        let half = 4.302_653 / 3f64.sqrt();
        let (lo, hi) = g.ci95.unwrap();
        assert!((g.mean - 2.0).abs() < 1e-15);
        assert!((lo - (2.0 - half)).abs() < 1e-12 && (hi - (2.0 + half)).abs() < 1e-12);
        assert_eq!((g.count, g.wins), (3, 1.0));
        let one = gain_point(0, 1, 20.0, &[0.5]);
        assert_eq!((one.ci95, one.mean, one.count), (None, 0.5, 1));
        assert_eq!(gain_point(0, 1, 20.0, &[0.0, -1.0, 2.0, 0.0]).wins, 0.25);
    }
}
