//! One module per subcommand, each with its clap arguments and its `run`.

pub mod channel;
pub mod check_trends;
pub mod config;
pub mod figures;
pub mod merge;
pub mod plot;
pub mod scenario;
pub mod solve;
pub mod sweep;
