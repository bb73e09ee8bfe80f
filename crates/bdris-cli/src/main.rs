//! The `bdris` command line: `solve` designs one instance by Algorithm 1 and reports it;
//! `channel` draws and summarizes one realization (and can write it as an instance file).
//!
//! `figures` runs the paper's figure sweeps, `merge` combines shards, `check-trends`
//! checks the paper's qualitative claims on the results.
//!
//! Exit status: 0 solved, 2 infeasible (a line `infeasible: …`: on stdout with the text
//! report, on stderr with `--json`, whose stdout is the JSON document alone), 1 any other
//! error, usage errors included.

mod commands;
mod error;
mod export;
mod output;
mod progress;

use clap::{Parser, Subcommand};
use error::CliError;
use std::io::Write;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "bdris",
    version,
    about = "BD-RIS assisted RSMA-SWIPT designs under imperfect CSI"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Solve one instance (default: the `default` preset, seed 1) and print a report.
    Solve(Box<commands::solve::SolveArgs>),
    /// Draw one channel realization of a scenario and print a summary.
    Channel(commands::channel::ChannelArgs),
    /// Run the figure sweeps: the paper's Section IV (Figs. 3–11) and ours (12: group size,
    /// 13–14: outage vs ϱ, 15: sum-rate of the covariance- and vector-robust designs vs ϱ,
    /// 16: reciprocal vs non-reciprocal groups, 17: every architecture, 18–19: sum-rate
    /// against tunable impedances at L = 32 and 64).
    Figures(commands::figures::FiguresArgs),
    /// Run your own sweep from a file (base scenario, x axis, series, labels) with the
    /// figure runner: resume, shards, merge, common channels, CSV and plots.
    Sweep(commands::sweep::SweepArgs),
    /// Draw a figure CSV again (PNG, SVG, PDF for a paper, pgfplots), without its records.
    Plot(commands::plot::PlotArgs),
    /// Merge shard results (`figures --shard i/n`) of several directories.
    Merge(commands::merge::MergeArgs),
    /// Check the paper's qualitative claims on a results directory.
    CheckTrends(commands::check_trends::CheckArgs),
    /// Print a complete, commented scenario file (every field with its unit) to edit and
    /// pass to `--config`; fields left out of a file keep the preset's values.
    Config(commands::config::ConfigArgs),
}

fn main() -> ExitCode {
    output::fail_oversized_writes();
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        // --help and --version are successes; every usage error exits 1, not clap's 2,
        // which is the code for "infeasible".
        // --help and --version that cannot be written (a full stdout) are failures, as
        // any other output's.
        // A usage error echoes what was typed: a runaway argument is clipped.
        Err(e) if e.use_stderr() => {
            let message = bdris_channel::clip_long_words(&e.render().to_string());
            let _ = std::io::stderr().write_all(message.as_bytes());
            return ExitCode::from(1);
        }
        Err(e) => {
            let printed = e.print().and_then(|()| std::io::stdout().flush());
            return ExitCode::from(if printed.is_err() { 1 } else { 0 });
        }
    };
    let result = match &cli.command {
        Command::Solve(a) => commands::solve::run(a),
        Command::Channel(a) => commands::channel::run(a),
        Command::Figures(a) => commands::figures::run(a),
        Command::Sweep(a) => commands::sweep::run(a),
        Command::Plot(a) => commands::plot::run(a),
        Command::Merge(a) => commands::merge::run(a),
        Command::CheckTrends(a) => commands::check_trends::run(a),
        Command::Config(a) => commands::config::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // The message is written if it can be: a full or closed stdout or stderr must not
        // turn the command's own exit code into a panic's.
        // Messages echo what the user gave; a runaway key or value is clipped.
        Err(e @ CliError::Infeasible { json, .. }) => {
            let line = format!("infeasible: {e}\n");
            if json {
                let _ = std::io::stderr().write_all(line.as_bytes());
            } else {
                let _ = output::print(&line);
            }
            ExitCode::from(e.exit_code())
        }
        Err(e) => {
            let message = bdris_channel::clip_long_words(&e.to_string());
            let _ = std::io::stderr().write_all(format!("error: {message}\n").as_bytes());
            ExitCode::from(e.exit_code())
        }
    }
}
