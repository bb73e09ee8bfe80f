//! # bdris
//!
//! Design and evaluation of a beyond-diagonal RIS (BD-RIS) assisted RSMA-SWIPT downlink
//! under imperfect CSI: one crate over the workspace's layers, for library users.
//! It has no logic of its own; every item is a re-export.
//!
//! | module | crate | what |
//! | --- | --- | --- |
//! | [`channel`] | `bdris-channel` | scenarios, geometry, Rician channels, instance files |
//! | [`manifold`] | `bdris-manifold` | Riemannian CG on unitary, Stiefel, circle and block manifolds (knows nothing of RSMA) |
//! | [`convex`] | `bdris-convex` | SDP modelling on Clarabel, SCA, rank-one extraction, Gaussian randomization |
//! | [`system`] | `bdris-system` | the robust RSMA-SWIPT problem, its evaluator, Algorithm 1, benchmarks, outage verification |
//! | [`study`] | `bdris-study` | sweeps and their files, the paper's figures, the resumable and shardable runner, merge, CSV, plots, trend checks |
//!
//! [`prelude`] holds what a study needs: scenarios and instances, the solver and its
//! settings, the schemes, the evaluator and the robustness check.
//!
//! # Examples
//! Draw the default scenario's first channel, design it by Algorithm 1, and check the
//! design against sampled CSI errors:
//! ```
//! use bdris::prelude::*;
//!
//! fn main() -> Result<(), Box<dyn std::error::Error>> {
//!     let scenario = ScenarioConfig::preset(Preset::Default).validate()?;
//!     let inst = scenario.realize(1, 0).instance;
//!     let settings = AoSettings::default();
//!     match solve_scheme(&inst, Scheme::Proposed, &settings)?.outcome {
//!         Outcome::Solved(s) => {
//!             let ev = evaluate(&inst, &s.design)?;
//!             assert!(ev.feasible);
//!             println!("worst-case sum-rate {:.3} bit/s/Hz", ev.sum_rate_bps_hz);
//!             let check = verify(&inst, &inst, &s.design, ErrorModel::Covariance, 200, 7)?;
//!             assert_eq!(check.qos_outage, 0.0); // robust to every error Lemma 1 bounds
//!             println!("EH outage under covariance errors: {:.1} %", 100.0 * check.eh_outage);
//!         }
//!         Outcome::Infeasible(why) => println!("infeasible: {}", why.message),
//!     }
//!     Ok(())
//! }
//! ```

#![warn(missing_docs)]

pub use bdris_channel as channel;
pub use bdris_convex as convex;
pub use bdris_manifold as manifold;
pub use bdris_study as study;
pub use bdris_system as system;

/// The types and functions of a typical study, in one import: `use bdris::prelude::*;`.
pub mod prelude {
    pub use bdris_channel::{
        C64, CMat, CVec, EhParams, Instance, Preset, Realization, Scenario, ScenarioConfig,
        SystemParams,
    };
    pub use bdris_system::robustness::{ErrorModel, RobustnessReport, verify};
    pub use bdris_system::schemes::{Scheme, solve_scheme};
    pub use bdris_system::stage3::BetaMode;
    pub use bdris_system::{
        AoSettings, Architecture, Constraint, Design, Evaluation, Infeasibility, Outcome, Solved,
        TraceRow, evaluate, solve,
    };
}

// The README's library example is compiled and run as a doctest too.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
