//! # bdris-study
//!
//! Studies of bdris designs: what a sweep is and its file format, the paper's figures as
//! shipped sweep files, the resumable and shardable runner, its records, the merge of
//! shards, the aggregation into a CSV, the check of the paper's qualitative claims, and
//! the plots (PNG and SVG for the screen, PDF and pgfplots for a paper).
//!
//! | module | what |
//! | --- | --- |
//! | [`sweep`], [`sweep_file`], [`shipped`] | a sweep, its TOML file, the paper's figures |
//! | [`task`] | tasks (series, point, realization) and shards |
//! | [`run`], [`RunOptions`], [`report`] | the runner and what it tells its caller |
//! | [`records`], [`merge()`] | the results files and merging shards |
//! | [`aggregate`], [`figure_csv`], [`plot`] | means and standard errors, the CSV, the plots |
//! | [`gain`] | paired gains of a series over its reference, with 95 % confidence intervals |
//! | [`trends`] | the paper's claims checked on a results directory |
//!
//! Results depend on a task's identity only (its channel and solver seed come from the
//! run's seed and the task), never on threads, order or shards.
//!
//! # Example
//! A sweep file run at two realizations (the file format: [`sweep_file`]):
//! ```no_run
//! let text = std::fs::read_to_string("my-study.toml")?;
//! let sweep = bdris_study::sweep_file::parse(&text, "my-study.toml", "my-study")?;
//! let opts = bdris_study::RunOptions { realizations: 2, ..Default::default() };
//! bdris_study::run(&[sweep], &opts)?; // results/my-study/: records, CSV, plots
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]

pub mod aggregate;
mod chain;
pub mod curve;
mod error;
pub mod figure_csv;
pub mod files;
pub mod gain;
mod merge;
pub mod plot;
mod point;
pub mod records;
pub mod report;
mod runner;
pub mod shipped;
mod solve;
pub mod sweep;
pub mod sweep_file;
pub mod task;
pub mod trends;

pub use curve::CurvePoint;
pub use error::StudyError;
pub use gain::GainPoint;
pub use merge::merge;
pub use runner::{RunOptions, run};
pub use sweep::Sweep;
pub use task::{Shard, TaskId};
