//! The paper's Benchmarks 1–4 and our baselines, behind one selector that returns the
//! same [`Outcome`] for every scheme.
//!
//! "Random" (model.md): seeded, and redrawn up to [`RANDOM_DRAWS`] times when the draw
//! breaks a constraint; an instance no draw makes feasible counts as infeasible.
//! - β random: i.i.d. uniform in (0, 1) per user;
//! - precoders random: i.i.d. CN(0, 1) entries, scaled together to P_max;
//! - Θ random: Haar-distributed on the architecture's manifold (U(L) for Benchmark-4).

use crate::ao::{AoSettings, initial_design, solve};
use crate::architecture::Architecture;
use crate::design::Design;
use crate::error::SystemError;
use crate::eval::{effective_channels, evaluate};
use crate::feasibility::{Constraint, Infeasibility};
use crate::outcome::{Outcome, Solved, StartKind, TraceRow};
use crate::{C64, CMat, CVec, Instance};
use bdris_manifold::{Manifold, Unitary, complex_normal};
use rand::{Rng, SeedableRng};
use serde::Serialize;
use std::time::Instant;

/// How many times a random draw is repeated before the instance counts as infeasible.
pub const RANDOM_DRAWS: usize = 100;

/// A design scheme.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scheme {
    /// Algorithm 1 with a fully-connected BD-RIS (the paper's proposal).
    Proposed,
    /// Benchmark-1: Algorithm 1 with a single-connected RIS.
    B1,
    /// Benchmark-2: Stages 1 and 3 with random β.
    B2,
    /// Benchmark-3: Stage 3 only, with random β and random precoders at P_max.
    B3,
    /// Benchmark-4: everything random.
    B4,
    /// Algorithm 1 with a group-connected BD-RIS of group size g.
    Group(usize),
    /// Algorithm 1 with a reciprocal fully-connected BD-RIS (Θ = Θᵀ).
    Reciprocal,
    /// Algorithm 1 with a reciprocal group-connected BD-RIS of group size g.
    GroupReciprocal(usize),
    /// Algorithm 1 with a tree-connected BD-RIS (a path of admittances).
    Tree,
    /// Algorithm 1 with a forest-connected BD-RIS (a path within each group of g).
    Forest(usize),
    /// Algorithm 1 with a band-connected BD-RIS (admittances up to q elements apart).
    Band(usize),
    /// Algorithm 1 with a stem-connected BD-RIS (q stem elements joined to all).
    Stem(usize),
    /// No RIS: direct links only (Stages 1 and 2).
    NoRis,
    /// SDMA: no common stream (v₀ = 0, r^c = 0).
    Sdma,
    /// Designed with ϱ = 0 and evaluated at the true ϱ.
    NonRobust,
}

impl std::str::FromStr for Scheme {
    type Err = SystemError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Ok(match s {
            "proposed" => Scheme::Proposed,
            "b1" => Scheme::B1,
            "b2" => Scheme::B2,
            "b3" => Scheme::B3,
            "b4" => Scheme::B4,
            "no-ris" => Scheme::NoRis,
            "sdma" => Scheme::Sdma,
            "non-robust" => Scheme::NonRobust,
            "reciprocal" => Scheme::Reciprocal,
            "tree" => Scheme::Tree,
            g if g.starts_with("group-reciprocal:") => {
                Scheme::GroupReciprocal(size_of(&g["group-reciprocal:".len()..], "group size")?)
            }
            g if g.starts_with("forest:") => Scheme::Forest(size_of(&g[7..], "group size")?),
            g if g.starts_with("band:") => Scheme::Band(size_of(&g[5..], "band width")?),
            g if g.starts_with("stem:") => Scheme::Stem(size_of(&g[5..], "stem count")?),
            g if g.starts_with("group:") => Scheme::Group(g[6..].parse().map_err(|_| {
                SystemError::invalid(
                    "scheme",
                    format!("group size `{}` is not a positive integer", &g[6..]),
                )
            })?),
            other => {
                return Err(SystemError::invalid(
                    "scheme",
                    format!(
                        "unknown `{other}` (expected proposed, b1, b2, b3, b4, no-ris, sdma, non-robust, reciprocal, group:G, group-reciprocal:G, tree, forest:G, band:Q or stem:Q)"
                    ),
                ));
            }
        })
    }
}

/// A scheme's size parameter (`group-reciprocal:5`, `band:2`): a non-negative integer.
fn size_of(text: &str, what: &str) -> Result<usize, SystemError> {
    text.parse().map_err(|_| {
        SystemError::invalid(
            "scheme",
            format!("{what} `{text}` is not a positive integer"),
        )
    })
}

impl std::fmt::Display for Scheme {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.name())
    }
}

/// As its name ([`Scheme::name`], what `FromStr` reads).
impl Serialize for Scheme {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.name())
    }
}

impl<'de> serde::Deserialize<'de> for Scheme {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

impl Scheme {
    /// The architecture Algorithm 1 designs for this scheme, for the schemes that are
    /// Algorithm 1 on a surface (proposed, Benchmark-1, group-connected); `None` for the
    /// others (random parts, no surface, or another problem).
    pub fn architecture(self) -> Option<Architecture> {
        match self {
            Scheme::Proposed => Some(Architecture::FullyConnected),
            Scheme::B1 => Some(Architecture::SingleConnected),
            Scheme::Group(g) => Some(Architecture::GroupConnected(g)),
            Scheme::Reciprocal => Some(Architecture::Reciprocal),
            Scheme::GroupReciprocal(g) => Some(Architecture::GroupReciprocal(g)),
            Scheme::Tree => Some(Architecture::Tree),
            Scheme::Forest(g) => Some(Architecture::Forest(g)),
            Scheme::Band(q) => Some(Architecture::Band(q)),
            Scheme::Stem(q) => Some(Architecture::Stem(q)),
            _ => None,
        }
    }

    /// The surface the scheme's design has (its Θ's architecture): Algorithm 1's for the
    /// schemes on a surface, the fully-connected BD-RIS for the benchmarks and baselines
    /// that keep the paper's Θ (b2, b3, b4, sdma, non-robust), none without a RIS.
    pub fn surface(self) -> Option<Architecture> {
        match self {
            Scheme::NoRis => None,
            s => Some(s.architecture().unwrap_or(Architecture::FullyConnected)),
        }
    }

    /// The circuit complexity of the scheme's surface on `l` elements
    /// ([`Architecture::tunable_impedances`]; 0 without a RIS).
    pub fn tunable_impedances(self, l: usize) -> usize {
        self.surface().map_or(0, |a| a.tunable_impedances(l))
    }

    /// The instance the scheme designs against: `inst` itself, except for the non-robust
    /// design, which is made for perfect CSI (ϱ = 0) and so also splits its common rate
    /// by that instance's rates. Verifying a design against sampled errors
    /// ([`crate::robustness::verify`]) needs this as its `designed_for`.
    pub fn design_instance(&self, inst: &Instance) -> Result<Instance, SystemError> {
        match self {
            Scheme::NonRobust => {
                let mut p = *inst.params();
                p.csi_error_ratio = 0.0;
                Ok(inst.with_params(p)?)
            }
            _ => self.evaluation_instance(inst),
        }
    }

    /// The instance the scheme's design is evaluated on, and so the one to write beside
    /// it and to verify it against: `inst` itself, except without a RIS (no-RIS), where
    /// the surface is removed (h_r = 0, so Θ has no effect) — with the real h_r a design
    /// made for the direct links alone would be judged on a channel it never saw.
    pub fn evaluation_instance(&self, inst: &Instance) -> Result<Instance, SystemError> {
        match self {
            Scheme::NoRis => {
                let zeros = vec![CVec::zeros(inst.l()); inst.m()];
                Ok(Instance::new(
                    inst.g().clone(),
                    zeros,
                    inst.f().to_vec(),
                    *inst.params(),
                )?)
            }
            _ => Ok(inst.clone()),
        }
    }

    /// The name accepted by `FromStr`.
    pub fn name(&self) -> String {
        match self {
            Scheme::Proposed => "proposed".into(),
            Scheme::B1 => "b1".into(),
            Scheme::B2 => "b2".into(),
            Scheme::B3 => "b3".into(),
            Scheme::B4 => "b4".into(),
            Scheme::Group(g) => format!("group:{g}"),
            Scheme::NoRis => "no-ris".into(),
            Scheme::Sdma => "sdma".into(),
            Scheme::NonRobust => "non-robust".into(),
            Scheme::Reciprocal => "reciprocal".into(),
            Scheme::GroupReciprocal(g) => format!("group-reciprocal:{g}"),
            Scheme::Tree => "tree".into(),
            Scheme::Forest(g) => format!("forest:{g}"),
            Scheme::Band(q) => format!("band:{q}"),
            Scheme::Stem(q) => format!("stem:{q}"),
        }
    }
}

fn random_beta(m: usize, rng: &mut dyn Rng) -> Vec<f64> {
    (0..m).map(|_| open_unit(rng.next_u64())).collect()
}

/// A generator word as a uniform in the open interval (0, 1): its top 53 bits k give
/// (k + 1)/2⁵³ (exact), from 2⁻⁵³ up, and the largest word, which would give 1, gives
/// 1 − 2⁻⁵³ instead: never 0 or 1 (a ratio β of 0 or 1 would harvest nothing or decode
/// nothing).
fn open_unit(word: u64) -> f64 {
    let u = ((word >> 11) + 1) as f64 / (1u64 << 53) as f64;
    u.min(1.0 - f64::EPSILON / 2.0)
}

fn random_precoders(inst: &Instance, rng: &mut dyn Rng) -> (CVec, Vec<CVec>) {
    let k = inst.k();
    let mut all: Vec<CVec> = (0..=inst.m())
        .map(|_| CVec::from_fn(k, |_, _| complex_normal(rng)))
        .collect();
    let tot: f64 = all.iter().map(|v| v.norm_squared()).sum();
    let scale = C64::new((inst.params().p_max_w / tot).sqrt(), 0.0);
    for v in &mut all {
        *v *= scale;
    }
    let v0 = all.remove(0);
    (v0, all)
}

fn no_feasible_draw(what: &str) -> Outcome {
    Outcome::Infeasible(Infeasibility {
        constraint: Constraint::Random,
        user: 0,
        required: 0.0,
        reachable: 0.0,
        proven: false,
        message: format!("no feasible {what} in {RANDOM_DRAWS} random draws"),
    })
}

/// What a scheme designed ([`solve_scheme`]), with the two instances a caller needs
/// beside it: the design is evaluated on `evaluated_on` (write that one beside the
/// design, and re-evaluate on it) and was made for `designed_for` (verify sampled errors
/// against that one, [`crate::robustness::verify`]'s `designed_for`).
#[derive(Clone, Debug)]
pub struct SchemeOutcome {
    /// The design and its evaluation on `evaluated_on`, or why there is none.
    pub outcome: Outcome,
    /// The instance the scheme designed against ([`Scheme::design_instance`]: the input,
    /// or for the non-robust design the same channel at ϱ = 0).
    pub designed_for: Instance,
    /// The instance the design is evaluated on ([`Scheme::evaluation_instance`]: the
    /// input, or for no-RIS the same links without the surface).
    pub evaluated_on: Instance,
}

/// Solves `inst` with `scheme`; `base` supplies the solver settings (its architecture,
/// fixed β and initial design are overridden as the scheme requires). Returns the
/// outcome with the instances it was designed for and evaluated on.
///
/// # Examples
/// The BD-RIS against a conventional RIS on one channel:
/// ```
/// use bdris_channel::{Preset, ScenarioConfig};
/// use bdris_system::schemes::{Scheme, solve_scheme};
/// use bdris_system::{AoSettings, Outcome};
///
/// let inst = ScenarioConfig::preset(Preset::Default).validate().unwrap().realize(3, 0).instance;
/// let rate = |scheme| match solve_scheme(&inst, scheme, &AoSettings::default()).unwrap().outcome {
///     Outcome::Solved(s) => s.evaluation.sum_rate_bps_hz,
///     Outcome::Infeasible(why) => panic!("{}", why.message),
/// };
/// let (bd, single) = (rate(Scheme::Proposed), rate(Scheme::B1));
/// println!("fully-connected {bd:.3}, single-connected {single:.3} bit/s/Hz");
/// assert!(bd > 0.0 && single > 0.0);
/// ```
pub fn solve_scheme(
    inst: &Instance,
    scheme: Scheme,
    base: &AoSettings,
) -> Result<SchemeOutcome, SystemError> {
    Ok(SchemeOutcome {
        outcome: design(inst, scheme, base)?,
        designed_for: scheme.design_instance(inst)?,
        evaluated_on: scheme.evaluation_instance(inst)?,
    })
}

/// The outcome of `scheme` on `inst`, evaluated on its evaluation instance.
fn design(inst: &Instance, scheme: Scheme, base: &AoSettings) -> Result<Outcome, SystemError> {
    let mut st = base.clone();
    let mut rng = rand_chacha::ChaCha20Rng::seed_from_u64(base.seed ^ 0x5343_4845_4d45);
    let cx = &crate::Context::new(inst)?;
    match scheme {
        Scheme::Proposed => {
            st.architecture = Architecture::FullyConnected;
            solve(inst, &st)
        }
        Scheme::B1 => {
            st.architecture = Architecture::SingleConnected;
            solve(inst, &st)
        }
        Scheme::Group(g) => {
            st.architecture = Architecture::GroupConnected(g);
            solve(inst, &st)
        }
        Scheme::Reciprocal => {
            st.architecture = Architecture::Reciprocal;
            solve(inst, &st)
        }
        Scheme::GroupReciprocal(_)
        | Scheme::Tree
        | Scheme::Forest(_)
        | Scheme::Band(_)
        | Scheme::Stem(_) => {
            st.architecture = scheme.architecture().expect("a surface scheme");
            solve(inst, &st)
        }
        Scheme::B2 => {
            // The paper's random benchmarks are one run of their algorithm: no nesting.
            st.nest = false;
            // Random β redrawn until the starting point meets EH.
            let h = effective_channels(inst, &CMat::identity(inst.l(), inst.l()));
            let d0 = initial_design(inst, CMat::identity(inst.l(), inst.l()));
            let streams = d0.stream_refs();
            for _ in 0..RANDOM_DRAWS {
                let beta = random_beta(inst.m(), &mut rng);
                if crate::eval::worst_case_rates(cx, &h, &streams, &beta, false).is_none() {
                    continue;
                }
                st.plan.fixed_beta = Some(beta);
                if let Outcome::Solved(s) = solve(inst, &st)? {
                    return Ok(Outcome::Solved(s));
                }
            }
            Ok(no_feasible_draw("β for Benchmark-2"))
        }
        Scheme::B3 => {
            st.nest = false;
            for _ in 0..RANDOM_DRAWS {
                let beta = random_beta(inst.m(), &mut rng);
                let (v0, v) = random_precoders(inst, &mut rng);
                let d = Design {
                    v0,
                    v,
                    beta: beta.clone(),
                    theta: CMat::identity(inst.l(), inst.l()),
                };
                if !evaluate(inst, &d)?.feasible {
                    continue;
                }
                st.plan.fixed_beta = Some(beta);
                st.initial = Some(d);
                st.plan.run_stage1 = false;
                st.starts = 1;
                if let Outcome::Solved(s) = solve(inst, &st)? {
                    return Ok(Outcome::Solved(s));
                }
            }
            Ok(no_feasible_draw("β and precoders for Benchmark-3"))
        }
        Scheme::B4 => {
            let start = Instant::now();
            let unitary = Unitary::new(inst.l());
            for _ in 0..RANDOM_DRAWS {
                let beta = random_beta(inst.m(), &mut rng);
                let (v0, v) = random_precoders(inst, &mut rng);
                let theta = unitary.random_point(&mut rng);
                let d = Design { v0, v, beta, theta };
                let ev = evaluate(inst, &d)?;
                // As for every returned design: no QoS shortfall hidden in the tolerance.
                if ev.feasible && ev.split_margin_bps_hz >= 0.0 {
                    let trace = vec![TraceRow::single(&ev)];
                    return Ok(Outcome::Solved(Box::new(Solved {
                        design: d,
                        evaluation: ev,
                        trace,
                        sdp_solves: 0,
                        sdp_solves_all_starts: 0,
                        socp_solves: 0,
                        socp_solves_all_starts: 0,
                        start: StartKind::Given,
                        starts: Vec::new(),
                        elapsed: start.elapsed(),
                    })));
                }
            }
            Ok(no_feasible_draw("design for Benchmark-4"))
        }
        Scheme::NoRis => {
            // The surface removed: h_r = 0, so h_m = f_m whatever Θ is.
            let direct = scheme.evaluation_instance(inst)?;
            st.plan.run_stage3 = false;
            st.starts = 1;
            solve(&direct, &st)
        }
        Scheme::Sdma => {
            st.stage1.no_common = true;
            solve(inst, &st)
        }
        Scheme::NonRobust => {
            let nominal = scheme.design_instance(inst)?;
            match solve(&nominal, &st)? {
                Outcome::Solved(mut s) => {
                    // Reported at the true ϱ: it may violate constraints there.
                    s.evaluation = evaluate(inst, &s.design)?;
                    Ok(Outcome::Solved(s))
                }
                o => Ok(o),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::open_unit;

    /// The ends of the map are its closed forms and inside (0, 1); the top 53 bits decide.
    #[test]
    fn a_word_maps_into_the_open_unit_interval() {
        let two53 = 9_007_199_254_740_992.0; // 2⁵³
        assert_eq!(open_unit(0), 1.0 / two53);
        assert_eq!(open_unit(u64::MAX), 1.0 - 1.0 / two53);
        assert_eq!(open_unit(u64::MAX - (1 << 11)), 1.0 - 1.0 / two53);
        assert_eq!(open_unit(1 << 63), 0.5 + 1.0 / two53);
        assert_eq!(open_unit(2047), open_unit(0));
    }
}
