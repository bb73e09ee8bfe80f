//! One sweep definition per figure of the paper's Section IV (ranges from model.md).

use bdris_system::robustness::ErrorModel;
use serde::Serialize;

/// What a figure plots.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Kind {
    /// Mean worst-case sum-rate against a swept scenario field.
    SumRate,
    /// Mean sum-rate per AO iteration (x = iteration).
    Convergence,
    /// QoS and EH outage of each series' design under sampled CSI errors of this model:
    /// two curves per series.
    Outage(ErrorModel),
}

impl Kind {
    /// The y-axis label.
    pub fn y_label(&self) -> &'static str {
        match self {
            Kind::Outage(_) => "outage probability",
            _ => "worst-case sum-rate (Mbit/s)",
        }
    }
}

/// CSI-error draws per realization in the outage figures (`--quick`: a quarter).
pub const OUTAGE_DRAWS: usize = 200;

/// One curve: a scheme and scenario overrides (`key=value` as for `--set`).
#[derive(Clone, Debug, Serialize)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Scheme name (`bdris_system::schemes::Scheme`).
    pub scheme: String,
    /// Scenario overrides applied before the swept value.
    pub set: Vec<(String, String)>,
}

/// A figure's sweep.
#[derive(Clone, Debug, Serialize)]
pub struct Sweep {
    /// Figure number in the paper.
    pub fig: u32,
    /// Title.
    pub title: String,
    /// x-axis label with unit.
    pub x_label: String,
    /// Scenario field swept (`None` for convergence figures).
    pub x_key: Option<String>,
    /// x values.
    pub x: Vec<f64>,
    /// Curves.
    pub series: Vec<Series>,
    /// Kind.
    pub kind: Kind,
}

impl Sweep {
    /// The plotted curves' labels: the series, or for outage figures a QoS and an EH
    /// curve per series (curve 2i is series i's QoS outage, 2i + 1 its EH outage).
    pub fn curves(&self) -> Vec<String> {
        match self.kind {
            Kind::Outage(_) => self
                .series
                .iter()
                .flat_map(|s| {
                    [
                        format!("{}: QoS outage", s.label),
                        format!("{}: EH outage", s.label),
                    ]
                })
                .collect(),
            _ => self.series.iter().map(|s| s.label.clone()).collect(),
        }
    }

    /// The series a curve belongs to.
    pub fn series_of_curve(&self, curve: usize) -> usize {
        match self.kind {
            Kind::Outage(_) => curve / 2,
            _ => curve,
        }
    }
}

/// AO iterations shown by the convergence figures (x = 0 … this).
pub const CONVERGENCE_ITERS: usize = 10;

fn series(label: &str, scheme: &str, set: &[(&str, String)]) -> Series {
    Series {
        label: label.into(),
        scheme: scheme.into(),
        set: set
            .iter()
            .map(|(k, v)| (k.to_string(), v.clone()))
            .collect(),
    }
}

fn p_series(schemes: &[(&str, &str)]) -> Vec<Series> {
    let mut out = Vec::new();
    for p in [20, 30, 40] {
        for (name, scheme) in schemes {
            out.push(series(
                &format!("{name}, P_max = {p} dBm"),
                scheme,
                &[("p_max_dbm", p.to_string())],
            ));
        }
    }
    out
}

const P_RANGE: [f64; 5] = [20.0, 25.0, 30.0, 35.0, 40.0];

/// Every figure's sweep.
pub fn all() -> Vec<Sweep> {
    let conv_x: Vec<f64> = (0..=CONVERGENCE_ITERS).map(|i| i as f64).collect();
    let p_label = "transmit power budget P_max (dBm)".to_string();
    vec![
        Sweep {
            fig: 3,
            title: "Convergence for different numbers of BD-RIS elements".into(),
            x_label: "AO iteration".into(),
            x_key: None,
            x: conv_x.clone(),
            series: [10, 20, 30, 40]
                .iter()
                .map(|l| {
                    series(
                        &format!("L = {l}"),
                        "proposed",
                        &[("ris_elements", l.to_string())],
                    )
                })
                .collect(),
            kind: Kind::Convergence,
        },
        Sweep {
            fig: 4,
            title: "Convergence for different CSI error ratios".into(),
            x_label: "AO iteration".into(),
            x_key: None,
            x: conv_x,
            series: [0.0, 0.01, 0.05, 0.1]
                .iter()
                .map(|r| {
                    series(
                        &format!("ϱ = {r}"),
                        "proposed",
                        &[("csi_error_ratio", r.to_string())],
                    )
                })
                .collect(),
            kind: Kind::Convergence,
        },
        Sweep {
            fig: 5,
            title: "Sum-rate vs number of BD-RIS elements".into(),
            x_label: "number of BD-RIS elements L".into(),
            x_key: Some("ris_elements".into()),
            x: vec![10.0, 20.0, 30.0, 40.0, 50.0, 60.0],
            series: p_series(&[("Opt.-BD-RIS", "proposed")]),
            kind: Kind::SumRate,
        },
        Sweep {
            fig: 6,
            title: "BD-RIS vs single-connected RIS".into(),
            x_label: p_label.clone(),
            x_key: Some("p_max_dbm".into()),
            x: P_RANGE.to_vec(),
            series: vec![
                series("Opt.-BD-RIS", "proposed", &[]),
                series("Benchmark-1 (single-connected)", "b1", &[]),
            ],
            kind: Kind::SumRate,
        },
        Sweep {
            fig: 7,
            title: "Proposed vs Benchmarks 2–4".into(),
            x_label: p_label.clone(),
            x_key: Some("p_max_dbm".into()),
            x: P_RANGE.to_vec(),
            series: vec![
                series("Opt.-BD-RIS", "proposed", &[]),
                series("Benchmark-2", "b2", &[]),
                series("Benchmark-3", "b3", &[]),
                series("Benchmark-4", "b4", &[]),
            ],
            kind: Kind::SumRate,
        },
        Sweep {
            fig: 8,
            title: "Sum-rate vs power for different numbers of users".into(),
            x_label: p_label.clone(),
            x_key: Some("p_max_dbm".into()),
            x: P_RANGE.to_vec(),
            series: [2, 4, 6]
                .iter()
                .map(|m| series(&format!("M = {m}"), "proposed", &[("users", m.to_string())]))
                .collect(),
            kind: Kind::SumRate,
        },
        Sweep {
            fig: 9,
            title: "Sum-rate vs power for different QoS targets".into(),
            x_label: p_label,
            x_key: Some("p_max_dbm".into()),
            x: P_RANGE.to_vec(),
            series: [0.1, 1.0, 2.0]
                .iter()
                .flat_map(|r| {
                    [("Opt.-BD-RIS", "proposed"), ("Benchmark-1", "b1")].map(|(n, s)| {
                        series(
                            &format!("{n}, R_min = {r} Mbit/s"),
                            s,
                            &[("r_min_mbps", r.to_string())],
                        )
                    })
                })
                .collect(),
            kind: Kind::SumRate,
        },
        Sweep {
            fig: 10,
            title: "Sum-rate vs number of BS antennas".into(),
            x_label: "number of BS antennas K".into(),
            x_key: Some("bs_antennas".into()),
            x: vec![2.0, 3.0, 4.0, 5.0, 6.0],
            series: p_series(&[("Opt.-BD-RIS", "proposed")]),
            kind: Kind::SumRate,
        },
        Sweep {
            fig: 11,
            title: "Sum-rate vs CSI error ratio".into(),
            x_label: "CSI error ratio ϱ".into(),
            x_key: Some("csi_error_ratio".into()),
            x: vec![0.0, 0.02, 0.04, 0.06, 0.08, 0.1],
            series: p_series(&[("Opt.-BD-RIS", "proposed"), ("Benchmark-1", "b1")]),
            kind: Kind::SumRate,
        },
        Sweep {
            fig: 12,
            title: "Sum-rate vs BD-RIS group size (beyond the paper)".into(),
            x_label: "group size G (1 = single-connected, 30 = fully connected)".into(),
            x_key: Some(GROUP_SIZE.into()),
            x: vec![1.0, 2.0, 3.0, 5.0, 6.0, 10.0, 15.0, 30.0],
            series: p_series(&[("group-connected BD-RIS", "group")]),
            kind: Kind::SumRate,
        },
        outage_sweep(
            13,
            ErrorModel::Covariance,
            "covariance errors ‖ΔH_m‖₂ ≤ δ_m² (Lemma 1)",
        ),
        outage_sweep(
            14,
            ErrorModel::Vector,
            "vector errors ‖Δh_m‖ ≤ δ_m (the paper's model)",
        ),
        Sweep {
            fig: 15,
            title: "The price of robustness to the stated error (beyond the paper)".into(),
            x_label: "CSI error ratio ϱ".into(),
            x_key: Some("csi_error_ratio".into()),
            x: vec![0.0, 0.02, 0.04, 0.06, 0.08, 0.1],
            series: vec![
                series("covariance-robust (Lemma 1)", "proposed", &[]),
                series("vector-robust (S-procedure)", "proposed", &[vector()]),
            ],
            kind: Kind::SumRate,
        },
    ]
}

/// The override that makes a series' design robust to vector errors.
fn vector() -> (&'static str, String) {
    ("design.error_model", "vector".to_string())
}

/// Outage vs ϱ of the robust design (the paper's, covariance errors), of the non-robust
/// one (designed for ϱ = 0) and of the design robust to vector errors, at the default
/// P_max, under one error model (beyond the paper, model.md).
fn outage_sweep(fig: u32, model: ErrorModel, what: &str) -> Sweep {
    Sweep {
        fig,
        title: format!("Outage vs CSI error ratio, {what}"),
        x_label: "CSI error ratio ϱ".into(),
        x_key: Some("csi_error_ratio".into()),
        x: vec![0.0, 0.02, 0.04, 0.06, 0.08, 0.1],
        series: vec![
            series("covariance-robust (proposed)", "proposed", &[]),
            series("non-robust (designed for ϱ = 0)", "non-robust", &[]),
            series("vector-robust (proposed)", "proposed", &[vector()]),
        ],
        kind: Kind::Outage(model),
    }
}

/// The x key of the group-size sweep: it sets the scheme `group:G`, not a scenario field.
pub const GROUP_SIZE: &str = "group_size";

/// The quick variant: the first, middle and last x (convergence: every other iteration).
pub fn quick(mut s: Sweep) -> Sweep {
    if s.kind != Kind::Convergence && s.x.len() > 3 {
        let n = s.x.len();
        s.x = vec![s.x[0], s.x[n / 2], s.x[n - 1]];
    }
    s
}
