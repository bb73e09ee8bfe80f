//! The solution file: one serde layout for what `bdris solve --out` writes and `--from`
//! reads back, what `bdris solve --json` prints, and what Python's `Solution.to_json()`
//! writes and `Solution.from_json` reads.
//!
//! A file is a flat JSON object: the design ([`DesignJson`]: `v0`, `v`, `beta`, `theta`,
//! `common_rates`) next to the [`SolveReport`] (status, scheme, sum-rate, evaluation and,
//! for a design that was solved, the [`SolveRun`]: options, counts, trace, stats), and the
//! [`Provenance`] that says what made it, sealed by the [`Integrity`] hashes that `--from`
//! checks. The layout is in docs/model.md, "Solution files".
//!
//! ```
//! use bdris_channel::{Preset, ScenarioConfig};
//! use bdris_system::solution_file::{InstanceSource, SolutionFile, SolveReport};
//! use bdris_system::{AoSettings, Effort, Outcome, schemes::{Scheme, solve_scheme}};
//!
//! let mut cfg = ScenarioConfig::preset(Preset::Default);
//! cfg.set("ris_elements", "4").unwrap();
//! let inst = cfg.validate().unwrap().realize(2, 0).instance;
//! let st = AoSettings::with_effort(Effort::Fast);
//! let Outcome::Solved(s) = solve_scheme(&inst, Scheme::Proposed, &st).unwrap().outcome
//! else { panic!("seed 2 is feasible") };
//! let report = SolveReport::of_solve(&inst, Scheme::Proposed, &st, Effort::Fast, &s, vec![]);
//! let source = InstanceSource::Api { api: "doc example".into() };
//! let file = SolutionFile::sealed(&s.design, report, &inst, source, &st, ("0.1.0", "unknown"));
//! let back = SolutionFile::from_json_str(&file.to_json_string(), "doc").unwrap();
//! assert_eq!(back, file);
//! assert_eq!(back.tampered(&inst, &s.design), None); // its hashes match its contents
//! ```

use crate::design::{Design, DesignJson};
use crate::error::SystemError;
use crate::eval::Evaluation;
use crate::outcome::{SolveStats, Solved, StartKind, TraceRow};
use crate::robustness::RobustnessReport;
use crate::schemes::Scheme;
use crate::stage1::Stage1Engine;
use crate::stage3::BetaMode;
use crate::{AoSettings, Effort, Instance};
use bdris_channel::ErrorModel;
use serde::{Deserialize, Serialize};

/// A solution file (see the [module](self)).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SolutionFile {
    /// The design and its common-rate split.
    #[serde(flatten)]
    pub design: DesignJson,
    /// What the design achieves and how it was solved.
    #[serde(flatten)]
    pub report: SolveReport,
    /// What made it (absent in a file that only holds a design and its evaluation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub provenance: Option<Provenance>,
}

/// What a design achieves (`bdris solve --json`, and a solution file besides its design).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SolveReport {
    /// `solved` (an infeasible instance has a report of its own, with the reason).
    pub status: String,
    /// The scheme that made the design.
    pub scheme: Scheme,
    /// The circuit complexity of its surface ([`Scheme::tunable_impedances`]; filled in
    /// by [`SolutionFile::from_json_str`] for a file of a version that did not write it).
    #[serde(default)]
    pub tunable_impedances: usize,
    /// The CSI error model the design is robust to (files of versions before the vector
    /// model have none: their designs are robust to covariance errors, the default).
    #[serde(default)]
    pub error_model: ErrorModel,
    /// Worst-case sum-rate, bit/s/Hz.
    pub sum_rate_bps_hz: f64,
    /// The same in Mbit/s at the instance's bandwidth.
    pub sum_rate_mbps: f64,
    /// The full evaluation.
    pub evaluation: Evaluation,
    /// How it was solved (absent for a design read without its solve).
    #[serde(flatten)]
    pub run: Option<SolveRun>,
    /// Outage checks against sampled CSI errors (`solve --verify`), one per error model.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub robustness: Vec<RobustnessReport>,
    /// The comparison with an earlier file's design (`solve --from`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reproduces: Option<Reproduces>,
    /// The design itself, nested (`solve --json --with-design`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub design: Option<DesignJson>,
}

/// The options and counts of a solve.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SolveRun {
    /// Search effort.
    pub effort: Effort,
    /// Stage-1 engine.
    pub stage1: Stage1Engine,
    /// How β entered Stage 3.
    pub beta_mode: BetaMode,
    /// Starting points asked for.
    pub starts: usize,
    /// Whether the single-connected (or smaller) design was solved first as a start.
    pub nest: bool,
    /// AO iterations of each start before the best ones are continued (`None`: every
    /// start runs to the end).
    pub screen_iterations: Option<usize>,
    /// The start the design came from.
    #[serde(with = "start_name")]
    pub start: StartKind,
    /// AO iterations of that start.
    pub ao_iterations: usize,
    /// SDP solves of that start.
    pub sdp_solves: usize,
    /// SDP solves of every start and nested solve.
    pub sdp_solves_all_starts: usize,
    /// SOCP solves of that start.
    pub socp_solves: usize,
    /// SOCP solves of every start and nested solve.
    pub socp_solves_all_starts: usize,
    /// Wall-clock time of the whole solve, s.
    pub elapsed_s: f64,
    /// The convergence trace of the start that won.
    pub trace: Vec<TraceRow>,
    /// Where the time went.
    pub stats: SolveStats,
}

/// A [`StartKind`] as its display name.
mod start_name {
    use crate::outcome::StartKind;
    use serde::Deserialize;

    pub fn serialize<S: serde::Serializer>(k: &StartKind, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(k)
    }

    pub fn deserialize<'de, D: serde::Deserializer<'de>>(d: D) -> Result<StartKind, D::Error> {
        String::deserialize(d)?
            .parse()
            .map_err(serde::de::Error::custom)
    }
}

/// Whether a re-solve (`solve --from FILE`) reproduced the file's design.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Reproduces {
    /// The file re-solved.
    pub file: String,
    /// The new design equals the file's, bit for bit.
    pub same_design: bool,
}

/// What made a solution file: the bdris version and commit, the command line, where the
/// instance came from, the scheme, the effort, every solver setting, the instance solved
/// and the solver options that `--from` reads back, and the integrity hashes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// The bdris version that wrote the file.
    #[serde(default)]
    pub bdris_version: String,
    /// Its git commit (`unknown` outside a git checkout).
    #[serde(default)]
    pub git_commit: String,
    /// The process's command line.
    #[serde(default)]
    pub command: Vec<String>,
    /// Where the instance came from.
    pub instance: InstanceSource,
    /// The scheme.
    pub scheme: Scheme,
    /// The effort.
    pub effort: Effort,
    /// Every solver setting ([`AoSettings::to_json`]), for a reader: `--from` rebuilds the
    /// settings from [`Provenance::solver`].
    #[serde(default)]
    pub settings: serde_json::Value,
    /// The instance solved, in the instance file layout.
    pub solved_instance: serde_json::Value,
    /// The options that rebuild the solver settings.
    pub solver: SolverOptions,
    /// Hashes of what `--from` trusts (absent in files of older versions).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub integrity: Option<Integrity>,
}

/// Where a solved instance came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum InstanceSource {
    /// Drawn from a scenario (a preset or a scenario file, with `--set` overrides).
    Scenario {
        /// The preset, if one was used.
        preset: Option<String>,
        /// The scenario file, if one was given.
        config: Option<String>,
        /// `--set` overrides, `key=value`.
        set: Vec<String>,
        /// Channel seed.
        seed: u64,
        /// Realization index.
        index: u64,
    },
    /// Read from an instance file, with `--set` applied to its parameters.
    File {
        /// The file.
        file: String,
        /// FNV-1a of its bytes ([`fnv1a`]).
        fnv1a: String,
        /// `--set` overrides, `key=value`.
        set: Vec<String>,
    },
    /// The instance of an earlier solution file (`solve --from`).
    From {
        /// That file.
        from: String,
    },
    /// Given through a library interface (e.g. a `bdris.Instance` in Python).
    Api {
        /// Which one.
        api: String,
    },
}

/// The solver options a solution file records: enough to rebuild its [`AoSettings`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SolverOptions {
    /// The scheme.
    pub scheme: Scheme,
    /// The effort.
    pub effort: Effort,
    /// The solver's seed.
    pub seed: u64,
    /// The Stage-1 engine (files written before the SOCP engine have none: they were made
    /// by the SDR engine, the only one then).
    #[serde(default = "sdr")]
    pub stage1: Stage1Engine,
    /// How β entered Stage 3.
    pub beta_mode: BetaMode,
    /// Maximum AO iterations.
    pub max_outer: usize,
    /// Starting points.
    pub starts: usize,
}

fn sdr() -> Stage1Engine {
    Stage1Engine::Sdr
}

impl SolverOptions {
    /// The options of settings `st` (of `effort`) for `scheme`.
    pub fn of(scheme: Scheme, effort: Effort, st: &AoSettings) -> Self {
        SolverOptions {
            scheme,
            effort,
            seed: st.seed,
            stage1: st.stage1.engine,
            beta_mode: st.stage3.beta_mode,
            max_outer: st.max_outer,
            starts: st.starts,
        }
    }

    /// The solver settings they rebuild.
    pub fn settings(&self) -> Result<AoSettings, SystemError> {
        AoSettings::from_options(
            self.effort,
            Some(self.stage1),
            Some(self.beta_mode),
            self.max_outer,
            Some(self.starts),
            self.seed,
        )
    }
}

/// FNV-1a hashes (64 bits, hex) of what `--from` trusts in a solution file, each of its
/// canonical JSON (keys sorted): the instance solved, the solver options, the design
/// (without its report fields), and the reported result (status, sum-rate, evaluation).
/// `--from` recomputes them from what it reads, so an edit is named instead of re-solved
/// as if bdris had written it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Integrity {
    /// Of [`Instance::to_json_string`] of the instance solved.
    pub solved_instance_fnv1a: String,
    /// Of the solver options.
    pub solver_fnv1a: String,
    /// Of the design's `{v0, v, beta, theta}`.
    pub design_fnv1a: String,
    /// Of `{status, sum_rate_bps_hz, evaluation}`.
    pub result_fnv1a: String,
}

impl Integrity {
    /// The hashes of these contents.
    pub fn of(
        solved: &Instance,
        solver: &SolverOptions,
        design: &Design,
        report: &SolveReport,
    ) -> Self {
        let h = |s: String| fnv1a(s.as_bytes());
        // Through `serde_json::Value`, whose objects sort their keys: the hashes do not
        // depend on the order fields are declared in.
        let solver = serde_json::to_value(solver).expect("serializable");
        let result = serde_json::json!({
            "status": report.status,
            "sum_rate_bps_hz": report.sum_rate_bps_hz,
            "evaluation": report.evaluation,
        });
        Integrity {
            solved_instance_fnv1a: h(solved.to_json_string()),
            solver_fnv1a: h(solver.to_string()),
            design_fnv1a: h(design.to_json_value(None, None).to_string()),
            result_fnv1a: h(result.to_string()),
        }
    }

    /// The first hash that differs from `other`'s: (its key, what it covers).
    pub fn first_difference(&self, other: &Integrity) -> Option<(&'static str, &'static str)> {
        [
            (
                self.solved_instance_fnv1a == other.solved_instance_fnv1a,
                "solved_instance_fnv1a",
                "provenance.solved_instance",
            ),
            (
                self.solver_fnv1a == other.solver_fnv1a,
                "solver_fnv1a",
                "provenance.solver",
            ),
            (
                self.design_fnv1a == other.design_fnv1a,
                "design_fnv1a",
                "the design (theta, v0, V, beta)",
            ),
            (
                self.result_fnv1a == other.result_fnv1a,
                "result_fnv1a",
                "the reported result (status, sum_rate_bps_hz, evaluation)",
            ),
        ]
        .into_iter()
        .find(|(same, _, _)| !same)
        .map(|(_, key, part)| (key, part))
    }
}

/// FNV-1a (64 bits) of some bytes, as 16 hex digits.
pub fn fnv1a(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

impl SolveReport {
    /// The report of design `ev` evaluates, made by `scheme` for an instance of `l`
    /// elements robust to `error_model`, without a solve (a design read from a file).
    pub fn of_evaluation(
        scheme: Scheme,
        l: usize,
        error_model: ErrorModel,
        ev: &Evaluation,
    ) -> Self {
        SolveReport {
            status: "solved".into(),
            scheme,
            tunable_impedances: scheme.tunable_impedances(l),
            error_model,
            sum_rate_bps_hz: ev.sum_rate_bps_hz,
            sum_rate_mbps: ev.sum_rate_mbps,
            evaluation: ev.clone(),
            run: None,
            robustness: Vec::new(),
            reproduces: None,
            design: None,
        }
    }

    /// The report of solve `s` of `inst` by `scheme` with settings `st` (of `effort`), with
    /// the outage checks in `robustness` (empty: none run).
    pub fn of_solve(
        inst: &Instance,
        scheme: Scheme,
        st: &AoSettings,
        effort: Effort,
        s: &Solved,
        robustness: Vec<RobustnessReport>,
    ) -> Self {
        let mut r =
            SolveReport::of_evaluation(scheme, inst.l(), inst.params().error_model, &s.evaluation);
        r.run = Some(SolveRun {
            effort,
            stage1: st.stage1.engine,
            beta_mode: st.stage3.beta_mode,
            starts: st.starts,
            nest: st.nest,
            screen_iterations: st.screen_iterations,
            start: s.start,
            ao_iterations: s.trace.len() - 1,
            sdp_solves: s.sdp_solves,
            sdp_solves_all_starts: s.sdp_solves_all_starts,
            socp_solves: s.socp_solves,
            socp_solves_all_starts: s.socp_solves_all_starts,
            elapsed_s: s.elapsed.as_secs_f64(),
            trace: s.trace.clone(),
            stats: s.stats(),
        });
        r.robustness = robustness;
        r
    }
}

impl Provenance {
    /// The provenance of a solve of `inst` (from `source`) with settings `st`, written by
    /// bdris `version` at git `commit`; the command line is the process's. Not yet sealed
    /// ([`Provenance::integrity`] is `None`).
    pub fn new(
        source: InstanceSource,
        inst: &Instance,
        solver: SolverOptions,
        st: &AoSettings,
        (version, commit): (&str, &str),
    ) -> Self {
        Provenance {
            bdris_version: version.to_string(),
            git_commit: commit.to_string(),
            command: std::env::args_os()
                .map(|a| a.to_string_lossy().into_owned())
                .collect(),
            instance: source,
            scheme: solver.scheme,
            effort: solver.effort,
            settings: st.to_json(),
            solved_instance: serde_json::from_str(&inst.to_json_string())
                .expect("an instance serializes to JSON"),
            solver,
            integrity: None,
        }
    }

    /// The instance solved, parsed and checked; errors name `what` (the file).
    pub fn instance(&self, what: &str) -> Result<Instance, SystemError> {
        Ok(Instance::from_json_str(
            &self.solved_instance.to_string(),
            &format!("{what}: provenance.solved_instance"),
        )?)
    }
}

impl SolutionFile {
    /// The file of `design` with `report`, its provenance (`source`, settings `st` of the
    /// report's scheme and effort, bdris `version` and `commit`) sealed by its hashes.
    ///
    /// # Panics
    /// If the report has no [`SolveRun`] (a file with provenance is one of a solve).
    pub fn sealed(
        design: &Design,
        report: SolveReport,
        inst: &Instance,
        source: InstanceSource,
        st: &AoSettings,
        version: (&str, &str),
    ) -> Self {
        let effort = report
            .run
            .as_ref()
            .expect("a sealed file is one of a solve")
            .effort;
        let solver = SolverOptions::of(report.scheme, effort, st);
        let mut prov = Provenance::new(source, inst, solver, st, version);
        prov.integrity = Some(Integrity::of(inst, &prov.solver, design, &report));
        let common = report.evaluation.users.iter().map(|u| u.common_rate);
        SolutionFile {
            design: DesignJson::of(design, Some(common.collect())),
            report,
            provenance: Some(prov),
        }
    }

    /// A file's contents; errors name `what` (the file) and the field.
    pub fn from_json_str(text: &str, what: &str) -> Result<Self, SystemError> {
        let mut f: SolutionFile =
            serde_json::from_str(text).map_err(|e| SystemError::invalid(what, e.to_string()))?;
        if f.report.tunable_impedances == 0 {
            f.report.tunable_impedances = f.report.scheme.tunable_impedances(f.design.l());
        }
        Ok(f)
    }

    /// The file as pretty-printed JSON.
    pub fn to_json_string(&self) -> String {
        serde_json::to_string_pretty(self).expect("a solution file serializes")
    }

    /// Which part of the file was changed after bdris wrote it, by its integrity hashes
    /// recomputed on `solved` (the provenance's instance) and `design` (the file's): the
    /// hash's key and what it covers; `None` if every hash matches or the file has none.
    pub fn tampered(
        &self,
        solved: &Instance,
        design: &Design,
    ) -> Option<(&'static str, &'static str)> {
        let prov = self.provenance.as_ref()?;
        let stored = prov.integrity.as_ref()?;
        let now = Integrity::of(solved, &prov.solver, design, &self.report);
        stored.first_difference(&now)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The file written by `bdris solve --out` at commit 8d8beeb, before the file was a
    /// type (tests/data/README.md).
    fn fixture() -> String {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../tests/data/solve-out-8d8beeb.json"
        );
        std::fs::read_to_string(path).unwrap()
    }

    /// The file written by `bdris solve --out` at commit 8d8beeb (before the file was a
    /// type: tests/data/README.md) reads as a solution file, its integrity hashes match
    /// what the types recompute, and written again it holds the same JSON values.
    #[test]
    fn a_file_of_the_untyped_writer_reads_and_verifies() {
        let text = fixture();
        let f = SolutionFile::from_json_str(&text, "fixture").unwrap();
        let prov = f.provenance.as_ref().unwrap();
        let inst = prov.instance("fixture").unwrap();
        let design = f.design.to_design(&inst).unwrap();
        assert!(prov.integrity.is_some());
        assert_eq!(f.tampered(&inst, &design), None);
        let run = f.report.run.as_ref().unwrap();
        assert_eq!(run.effort, Effort::Fast);
        assert_eq!(run.trace.len(), run.ao_iterations + 1);
        assert_eq!(f.report.robustness.len(), 2);
        assert_eq!(
            prov.instance,
            InstanceSource::Scenario {
                preset: Some("default".into()),
                config: None,
                set: vec!["ris_elements=6".into()],
                seed: 2,
                index: 0
            }
        );
        let st = prov.solver.settings().unwrap();
        assert_eq!((st.seed, st.stage1.engine), (2, Stage1Engine::Socp));
        // Same keys and values, in whatever order.
        let old: serde_json::Value = serde_json::from_str(&text).unwrap();
        let new: serde_json::Value = serde_json::from_str(&f.to_json_string()).unwrap();
        assert_eq!(new, old);
    }

    /// An edit to any part the hashes cover is named; a file without hashes is taken as
    /// written.
    #[test]
    fn an_edited_file_is_named() {
        let f = SolutionFile::from_json_str(&fixture(), "x").unwrap();
        let inst = f.provenance.as_ref().unwrap().instance("x").unwrap();
        let design = f.design.to_design(&inst).unwrap();
        let mut edited = f.clone();
        edited.report.evaluation.users[0].beta += 1e-12;
        assert_eq!(edited.tampered(&inst, &design).unwrap().0, "result_fnv1a");
        let mut edited = f.clone();
        edited.provenance.as_mut().unwrap().solver.seed += 1;
        assert_eq!(edited.tampered(&inst, &design).unwrap().0, "solver_fnv1a");
        let mut other = design.clone();
        other.beta[0] *= 0.5;
        assert_eq!(f.tampered(&inst, &other).unwrap().0, "design_fnv1a");
        let mut p = *inst.params();
        p.p_max_w *= 2.0;
        let moved = inst.with_params(p).unwrap();
        assert_eq!(
            f.tampered(&moved, &design).unwrap().0,
            "solved_instance_fnv1a"
        );
        let mut unsealed = f.clone();
        unsealed.provenance.as_mut().unwrap().integrity = None;
        assert_eq!(unsealed.tampered(&inst, &other), None);
    }

    /// A file of an older version without `provenance.solver.stage1` was made by the SDR
    /// engine; a file without its report is an error naming the missing field.
    #[test]
    fn old_and_incomplete_files() {
        let mut v: serde_json::Value = serde_json::from_str(&fixture()).unwrap();
        v["provenance"]["solver"]
            .as_object_mut()
            .unwrap()
            .remove("stage1");
        let f = SolutionFile::from_json_str(&v.to_string(), "old").unwrap();
        assert_eq!(f.provenance.unwrap().solver.stage1, Stage1Engine::Sdr);
        // Older still: no circuit complexity and no error model written (covariance).
        let mut older = v.clone();
        for key in ["tunable_impedances", "error_model"] {
            older.as_object_mut().unwrap().remove(key);
        }
        let g = SolutionFile::from_json_str(&older.to_string(), "older").unwrap();
        assert_eq!(g.report.tunable_impedances, 36);
        assert_eq!(g.report.error_model, ErrorModel::Covariance);
        v.as_object_mut().unwrap().remove("evaluation");
        let e = SolutionFile::from_json_str(&v.to_string(), "cut.json")
            .unwrap_err()
            .to_string();
        assert!(e.contains("cut.json") && e.contains("evaluation"), "{e}");
    }
}
