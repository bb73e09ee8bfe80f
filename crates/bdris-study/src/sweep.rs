//! What a sweep is (`Sweep`: its series, x axis and kind) and the scenario at each of its
//! points.

use crate::error::StudyError;
use bdris_system::robustness::ErrorModel;
use bdris_system::stage1::Stage1Engine;
use serde::{Deserialize, Serialize};

/// What a figure plots.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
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

/// What a figure's x axis shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum XAxis {
    /// The swept value.
    #[default]
    Swept,
    /// Each point's number of tunable impedances (its scheme's surface at its L,
    /// `Scheme::tunable_impedances`), on a base-2 logarithmic axis: the
    /// performance–complexity trade-off of architectures swept by their size.
    Impedances,
}

impl XAxis {
    fn is_swept(&self) -> bool {
        *self == XAxis::Swept
    }
}

/// CSI-error draws per realization in the outage figures (`--quick`: a quarter).
pub const OUTAGE_DRAWS: usize = 200;

/// One curve: a scheme and scenario overrides (`key=value` as for `--set`).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Scheme name (`bdris_system::schemes::Scheme`).
    pub scheme: String,
    /// Scenario overrides applied before the swept value.
    pub set: Vec<(String, String)>,
    /// The Stage-1 engine of this curve, in place of the run's (`--stage1`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stage1: Option<Stage1Engine>,
    /// The label of the series this one is compared with realization by realization:
    /// the gain panel (`NAME-gain.csv` and its plots) shows this series minus that one,
    /// with a 95 % confidence interval ([`crate::gain`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paired: Option<String>,
}

/// The scenario every series of a user-defined sweep starts from.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Base {
    /// Preset name (`default` or `paper`).
    pub preset: String,
    /// Overrides applied before the series' own (`key=value` as for `--set`).
    pub set: Vec<(String, String)>,
}

/// A figure's sweep.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Sweep {
    /// Figure number in the paper (0 for a user-defined sweep); it also keys the channel
    /// streams of the realizations.
    pub fig: u32,
    /// Output directory name of a user-defined sweep (the paper's figures: `figN`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Base scenario of a user-defined sweep (the paper's figures: the default preset).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<Base>,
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
    /// What the x axis of the plots shows (the CSV has both the swept value and the
    /// impedances).
    #[serde(default, skip_serializing_if = "XAxis::is_swept")]
    pub x_axis: XAxis,
}

impl Sweep {
    /// The directory and file stem of its results: its name, or `figN`.
    pub fn dir_name(&self) -> String {
        self.name
            .clone()
            .unwrap_or_else(|| format!("fig{}", self.fig))
    }

    /// The scenario its series start from, before their overrides.
    pub fn base_config(&self) -> Result<bdris_channel::ScenarioConfig, StudyError> {
        use bdris_channel::{Preset, ScenarioConfig};
        let Some(b) = &self.base else {
            return Ok(ScenarioConfig::preset(Preset::Default));
        };
        let preset: Preset = b
            .preset
            .parse()
            .map_err(|e| StudyError::invalid(format!("base.{e}")))?;
        let mut cfg = ScenarioConfig::preset(preset);
        for (k, v) in &b.set {
            cfg.set(k, v)
                .map_err(|e| StudyError::invalid(format!("base.set: {e}")))?;
        }
        Ok(cfg)
    }

    /// The scenario of series `si` at point `xi`: the base, the series' overrides, then
    /// the swept value (none for a group-size axis, which changes the scheme, and for a
    /// convergence figure, whose x is the AO iteration).
    pub fn config_at(
        &self,
        si: usize,
        xi: usize,
    ) -> Result<bdris_channel::ScenarioConfig, StudyError> {
        let invalid = |e: bdris_channel::ChannelError| StudyError::invalid(e.to_string());
        let mut cfg = self.base_config()?;
        for (k, v) in &self.series[si].set {
            cfg.set(k, v).map_err(invalid)?;
        }
        match self.x_key.as_deref() {
            Some(GROUP_SIZE) | None => {}
            Some(_) if self.kind == Kind::Convergence => {}
            Some(key) => cfg
                .set(key, &format_value(key, self.x[xi]))
                .map_err(invalid)?,
        }
        Ok(cfg)
    }

    /// The scheme of series `si` at point `xi`: the series' scheme, made `FAMILY:G` on a
    /// group-size axis (`group:G`, `group-reciprocal:G`, `forest:G`, `band:G`, `stem:G`).
    pub fn scheme_name_at(&self, si: usize, xi: usize) -> String {
        if self.x_key.as_deref() == Some(GROUP_SIZE) {
            format!("{}:{}", self.series[si].scheme, self.x[xi].round() as usize)
        } else {
            self.series[si].scheme.clone()
        }
    }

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

/// The x key of the group-size sweep: it sets the scheme `FAMILY:G` of each series (one
/// of [`SIZED_FAMILIES`]), not a scenario field.
pub const GROUP_SIZE: &str = "group_size";

/// The scheme families a group-size axis sizes: groups (general or reciprocal blocks of
/// G), forests of paths of G, bands of half-width G, G stems.
pub const SIZED_FAMILIES: [&str; 5] = ["group", "group-reciprocal", "forest", "band", "stem"];

/// The text `--set` gets for value `x` of field `key` (integers for the dimensions).
pub fn format_value(key: &str, x: f64) -> String {
    if ["ris_elements", "users", "bs_antennas"].contains(&key) {
        format!("{}", x.round() as i64)
    } else {
        number_text(x)
    }
}

/// A number as TOML and people read it: as written for ordinary magnitudes, in
/// scientific notation at or beyond 1e15 and below 1e-5 (a plain `{}` writes 1e300 as
/// 301 digits, which TOML reads as an integer that overflows). Exact either way: both
/// print the shortest text that reads back as the same float.
pub fn number_text(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-5..1e15).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// The quick variant: the first, middle and last x (convergence: every other iteration).
pub fn quick(mut s: Sweep) -> Sweep {
    if s.kind != Kind::Convergence && s.x.len() > 3 {
        let n = s.x.len();
        s.x = vec![s.x[0], s.x[n / 2], s.x[n - 1]];
    }
    s
}
