//! # bdris-channel
//!
//! The lowest layer of bdris: where the users are, what the antenna arrays look like and
//! what the channels of one random realization are. Everything above (the convex and
//! manifold solvers, the RSMA-SWIPT problem) consumes an [`Instance`]: the channel matrices
//! `G` (L×K, BS→RIS), `h_r[m]` (L, RIS→user m), `f[m]` (K, BS→user m) and the system
//! parameters in SI units.
//!
//! - [`Scenario`] is a validated configuration (geometry, arrays, links, powers); build it
//!   from a preset ([`ScenarioConfig::preset`]), a TOML or JSON file, or by hand.
//! - [`Scenario::realize`] draws one realization as a pure function of
//!   `(seed, realization index)` through ChaCha20, so a sweep split across machines gives
//!   the same bits.
//! - [`Instance`] reads and writes the interchange JSON of the project's `model.md`, with
//!   every error naming the offending field.
//! - [`csi`] holds the CSI-error helpers (δ_m and bounded error draws).
//!
//! ```
//! use bdris_channel::{ScenarioConfig, Preset};
//!
//! let scenario = ScenarioConfig::preset(Preset::Default).validate().unwrap();
//! let r = scenario.realize(1, 0);
//! assert_eq!(r.instance.g().shape(), (30, 3));
//! assert_eq!(r.instance.h_r().len(), 4);
//! // Same (seed, index): same bits.
//! assert_eq!(scenario.realize(1, 0).instance, r.instance);
//! ```

#![warn(missing_docs)]

pub mod array;
pub mod csi;
mod error;
pub mod geometry;
pub mod instance;
pub mod json;
pub mod link;
pub mod params;
pub mod rng;
pub mod scenario;
pub mod units;

pub use error::{CLIP_WORD, ChannelError, clip_long_words};
pub use instance::Instance;
pub use params::{EhParams, ErrorModel, SystemParams};
pub use scenario::{Preset, Realization, Scenario, ScenarioConfig};

/// Complex scalar used throughout bdris.
pub type C64 = num_complex::Complex<f64>;
/// Dense complex matrix.
pub type CMat = nalgebra::DMatrix<C64>;
/// Dense complex column vector.
pub type CVec = nalgebra::DVector<C64>;
