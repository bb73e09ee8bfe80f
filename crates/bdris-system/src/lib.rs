//! # bdris-system
//!
//! The robust BD-RIS assisted RSMA-SWIPT downlink of the paper, on top of
//! `bdris-channel` (instances), `bdris-convex` (Stage 1) and `bdris-manifold` (Stage 3).
//!
//! One module per step of the paper:
//!
//! | module | what it holds | paper |
//! | --- | --- | --- |
//! | [`design`] | the variables (v₀, v_m, β, Θ) and their JSON file | (P1) |
//! | [`architecture`] | fully / single / group-connected surfaces and their manifolds | Sec. II |
//! | [`eh`] | the sigmoid energy-harvesting model and its RF threshold Ψ | eqs. 10–12, 32 |
//! | [`eval`] | worst-case rates, the common-rate split, every constraint slack, acceptance | Lemma 1, eqs. 18–22 |
//! | [`feasibility`] | necessary conditions, phase one (EH, QoS), infeasibility reports | model.md |
//! | [`stage1`] | precoders by SCA: on rank-one precoders by SOCP (default), or on the SDR with rank-one extraction and Gaussian randomization | (P4), eqs. 24–33 |
//! | [`stage2`] | power-splitting ratios in closed form | (P5) |
//! | [`stage3`] | Θ by Riemannian CG on the architecture's manifold, and its driver | (P7) |
//! | [`starts`] | starting points: the channel-aligned Θ on each architecture | |
//! | [`ao`] | Algorithm 1 and its starting points | Alg. 1 |
//! | [`outcome`] | solved design with trace, or the reason there is none | |
//! | [`schemes`] | Benchmarks 1–4 and our baselines behind one selector | Sec. V |
//! | [`robustness`] | true rates under sampled CSI errors, outage verification | model.md |
//!
//! # Examples
//! Draw the default scenario's first channel, solve it and check the design against
//! sampled errors:
//! ```
//! use bdris_channel::{Preset, ScenarioConfig};
//! use bdris_system::robustness::{ErrorModel, verify};
//! use bdris_system::{AoSettings, Outcome, solve};
//!
//! let scenario = ScenarioConfig::preset(Preset::Default).validate().unwrap();
//! let inst = scenario.realize(1, 0).instance;
//! let Outcome::Solved(s) = solve(&inst, &AoSettings::default()).unwrap() else {
//!     panic!("the default instance is feasible")
//! };
//! println!("worst-case sum-rate {:.3} bit/s/Hz", s.evaluation.sum_rate_bps_hz);
//! let report = verify(&inst, &inst, &s.design, ErrorModel::Covariance, 100, 7).unwrap();
//! assert_eq!(report.qos_outage, 0.0, "robust to every error Lemma 1 covers");
//! ```

#![warn(missing_docs)]

pub mod ao;
pub mod architecture;
mod context;
pub mod design;
pub mod eh;
mod error;
pub mod eval;
pub mod feasibility;
mod names;
pub mod outcome;
mod reduction;
pub mod robustness;
pub mod schemes;
pub mod solution_file;
pub mod stage1;
mod stage1_input;
mod stage1_sdr;
mod stage1_socp;
pub mod stage2;
pub mod stage3;
pub mod starts;

pub use ao::{AoSettings, Effort, solve};
pub use architecture::Architecture;
pub use context::Context;
pub use design::Design;
pub use error::SystemError;
pub use eval::{Evaluation, UserEvaluation, evaluate};
pub use feasibility::{Constraint, Infeasibility};
pub use outcome::{Outcome, Solved, StartKind, StartResult, TraceRow};

pub use bdris_channel::{C64, CMat, CVec, Instance};
