//! # bdris-system
//!
//! The robust BD-RIS assisted RSMA-SWIPT downlink of the paper, on top of
//! `bdris-channel` (instances), `bdris-convex` (Stage 1) and `bdris-manifold` (Stage 3).
//!
//! - [`eh`]: the sigmoid energy-harvesting model and its RF threshold Ψ (eq. 32);
//! - [`eval`]: worst-case rates (Lemma 1, eqs. 18–20), the optimal common-rate split,
//!   every constraint slack, and true rates under a given channel error;
//! - [`design::Design`]: precoders, power-splitting ratios and the scattering matrix.

pub mod ao;
pub mod design;
pub mod eh;
mod error;
pub mod eval;
pub mod robustness;
pub mod schemes;
pub mod stage1;
pub mod stage2;
pub mod stage3;

pub use design::Design;
pub use error::SystemError;
pub use eval::{Evaluation, UserEvaluation, evaluate};

pub use bdris_channel::{C64, CMat, CVec, Instance};
