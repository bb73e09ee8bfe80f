//! An aggregated point of a figure's curve: what the CSV holds and the plots draw.

/// One aggregated point of a curve.
#[derive(Clone, Debug)]
pub struct CurvePoint {
    /// Curve index ([`crate::Sweep::curves`]: the series, or two curves a series in outage
    /// figures).
    pub series: usize,
    /// x value.
    pub x: f64,
    /// Tunable impedances of the curve's surface at this point (0 without a RIS).
    pub impedances: usize,
    /// Mean sum-rate, Mbit/s (infeasible counts as 0), or mean outage fraction (no design
    /// counts as 1).
    pub mean: f64,
    /// Standard error of the mean, in the unit of `mean`.
    pub stderr: f64,
    /// Feasible fraction.
    pub feasible: f64,
    /// Realizations.
    pub count: usize,
    /// Mean AO iterations.
    pub ao_iterations: f64,
    /// Mean solve time, s.
    pub time_s: f64,
}

#[cfg(test)]
impl CurvePoint {
    /// A point for the tests of what reads points (CSV, plots, trends): curve `series` at
    /// `x` with `impedances` and mean `mean`, standard error 0.125 (exact in binary), 3
    /// realizations, all feasible.
    pub(crate) fn sample(series: usize, x: f64, impedances: usize, mean: f64) -> Self {
        CurvePoint {
            series,
            x,
            impedances,
            mean,
            stderr: 0.125,
            feasible: 1.0,
            count: 3,
            ao_iterations: 4.5,
            time_s: 0.08,
        }
    }
}
