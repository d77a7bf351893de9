//! `optimiser`: a genetic-algorithm optimiser that drives FMI 2.0 Co-Simulation FMUs.
//!
//! The modules in layers: each uses only modules of the layers below it (a higher number),
//! never one of its own layer or above, so there is no import cycle. The test
//! `layers::modules_import_only_from_the_layers_below` reads every module's `crate::` paths
//! and holds this table to them.
//!
//! | layer | modules | what they hold |
//! |---|---|---|
//! | 1 | [`cli`] | flags and study files ([`cli::flags`]) into a resolved configuration ([`cli::config`]), the application that runs it ([`cli::app`]), the exit codes ([`cli::error`]) |
//! | 2 | [`limits`], [`design`], [`report`], [`signals`], [`cases`] | the caps on the settings and the memory they need; designs scored alone (`--evaluate`); load cases as written (`[[case]]`, `--case`) resolved against the study, and the measured data's warnings; rendering only (tables, JSON and CSV results, the report and its figures: no FMU, no pool); SIGINT/SIGTERM/SIGHUP cleaning up |
//! | 3 | [`run`], [`analysis`], [`frequency`] | one study's search with its engine, checkpoints and the passive and reference designs; after the search, with the FMU: time histories, peaks, comfort, the objective map; the frequency response (Welch's H1 and the exact response) |
//! | 4 | [`engine`], [`results`], [`checkpoint`] | where simulations run (one interface: threads, worker processes); a finished study as plain data; a study's state after every generation |
//! | 5 | [`worker`] | the worker processes (fault isolation): the protocol, the pool that runs them, the worker's side |
//! | 6 | [`resolved`], [`response`] | the study as data: what a worker needs to build its simulation, with the FMU's SHA-256; a frequency response as data |
//! | 7 | [`study`] | a study's settings |
//! | 8 | [`simulation`], [`evaluate`] | one simulation's settings (floor, inputs, held values, stop time, window); one simulation per candidate, on a pool of threads with an instance each |
//! | 9 | [`drive`], [`constraint`] | inputs bound to the floor and parameters held; constraints on a design |
//! | 10 | [`objective`] | the measure minimised |
//! | 11 | [`expr`] | the expression language of objectives and constraints |
//! | 12 | [`excitation`], [`fmu`], [`atomic`], [`data`] | the floor motion fed in; measured data (`--data`) as signals; loading an FMU (or SSP) and driving its instances through the FMI C API; files written whole |
//! | 13 | [`road`], [`ga`], [`comfort`], [`scratch`], [`shaker`], [`spectral`], [`table`], [`refine`], [`published`] | ISO 8608 random roads; the genetic algorithms, generic, knowing nothing of FMUs; ISO 2631-1 weightings and metrics; temporary folders removed on the way out; the frequency floors (sine at a frequency, sweep, noise); Welch's spectral estimates (PSD, H1, coherence), knowing no FMU; CSV tables of signals against time; Nelder-Mead refinement, generic; published results to compare with, as a study file or preset gives them |

pub mod analysis;
pub mod atomic;
pub mod cases;
pub mod checkpoint;
pub mod cli;
pub mod comfort;
pub mod constraint;
pub mod data;
pub mod design;
pub mod drive;
pub mod engine;
pub mod evaluate;
pub mod excitation;
pub mod expr;
pub mod fmu;
pub mod frequency;
pub mod ga;
pub mod limits;
pub mod objective;
pub mod published;
pub mod refine;
pub mod report;
pub mod resolved;
pub mod response;
pub mod results;
pub mod road;
pub mod run;
pub mod scratch;
pub mod shaker;
pub mod signals;
pub mod simulation;
pub mod spectral;
pub mod study;
pub mod table;
pub mod worker;

#[cfg(test)]
mod layers;
