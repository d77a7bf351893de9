//! The command line in three stages, each in its own module: [`flags`] (what clap and a study
//! file give, raw), [`config`] (merged, flags winning, defaulted and checked into a
//! [`Config`] before any work starts), and [`app`] (the application: runs the studies and
//! decides what is written when). [`error`] maps every way a run can end to its exit code.
//!
//! A new flag goes into [`flags::Args`] (under its `--help` heading) and, if a study file may
//! give it too, [`flags::StudyFile`]; [`config`] resolves it into [`Config`] or into the
//! study's settings ([`crate::study::Study`], or [`crate::simulation::Simulation`] for what
//! one simulation of a candidate needs); the application reads only [`Config`].

pub mod app;
pub mod config;
pub mod error;
pub mod flags;
pub mod preset;

pub use app::main;
pub use config::{Config, SIM_TIMEOUT};
pub use error::{Error, EXIT_ALL_FAILED, EXIT_FAILED, EXIT_INPUT, EXIT_OK};
pub use flags::{Args, OneOrMany, StudyFile};
