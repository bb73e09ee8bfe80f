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

/// Refuses `bdris COMMAND` (one that draws PNG, SVG and PDF) in a binary built without
/// the `plots` feature, before any work, saying how to build one with it.
pub(crate) fn require_plots(command: &str) -> Result<(), crate::error::CliError> {
    if bdris_study::plot::DRAWS {
        return Ok(());
    }
    Err(crate::error::CliError::usage(format!(
        "`bdris {command}` draws PNG, SVG and PDF, and this binary was built without them (`cargo xtask solve` builds it so: the main job needs no plots); `cargo xtask {command} …` or `cargo build --release -p bdris-cli` builds it with them"
    )))
}
