//! Scenario configuration: every default of `model.md`, the `default` and `paper`
//! presets, TOML/JSON loading with strict checking, and the validated [`Scenario`] that
//! draws realizations.
//!
//! A scenario file either names a base preset (`preset = "default"`), and then lists only
//! the fields it changes, or gives every field. Unknown fields are rejected everywhere.
//!
//! ```toml
//! preset = "default"
//! p_max_dbm = 40.0
//! ris_elements = 64
//! [links.ris_user]
//! path_loss_ref = 1e-3
//! exponent = 2.2
//! rician_factor = 5.0
//! ```
//!
//! - [`config`]: the file schema and the presets;
//! - [`load`]: TOML/JSON text and files, `--set` overrides;
//! - [`validate`]: checks and conversion to SI units;
//! - [`realize`]: the validated [`Scenario`] and its realizations.

pub mod config;
pub mod load;
pub mod realize;
pub mod validate;

pub use config::{DesignConfig, EhConfig, LinksConfig, Preset, ScenarioConfig};
pub use realize::{Realization, Scenario};
