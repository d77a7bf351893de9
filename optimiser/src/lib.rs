//! `optimiser`: a genetic-algorithm optimiser that drives FMI 2.0 Co-Simulation FMUs.
//!
//! Modules, each using only those in the rows below it (no module depends on one above it):
//!
//! 1. [`cli`]: flags and study files into a validated configuration; runs the studies and
//!    decides what is written when (results first, then the objective map and the report).
//!    [`limits`]: the caps on its settings and the memory they need, checked up front.
//!    [`signals`]: SIGINT, SIGTERM and SIGHUP remove the temporary folders and end the run.
//! 2. [`design`]: designs scored alone (`--evaluate`), printed and written.
//!    [`report`]: renders, and only renders: tables on stdout, JSON and CSV results, the
//!    report with its figures. Knows no FMU, no pool, no simulation.
//! 3. [`analysis`]: after the GA, with the FMU: time histories, peaks, the weighted signals'
//!    rms against the ISO 2631-1 comfort ranges, the objective map.
//! 4. [`run`]: one study's GA with the evaluation pool plugged in, the passive design and
//!    the study's reference point scored beside the optimum.
//! 5. [`paper`]: the paper's studies and published numbers, its figures' outputs and
//!    captions; the one module that knows the seat. [`results`]: a finished study as plain
//!    data.
//! 6. [`study`]: a study's settings.
//! 7. [`worker`]: the simulations in worker processes (fault isolation) or on threads;
//!    [`checkpoint`]: a study's state after every generation, for `--resume`. (The worker
//!    process's entry point, [`worker::serve`], is like `main.rs`: it parses the command line
//!    it is sent with [`cli`].)
//! 8. [`evaluate`]: one simulation per candidate, on a pool with an instance per worker.
//! 9. [`ga`] (the genetic algorithm, generic, knowing nothing of FMUs), [`fmu`] (loading an
//!    FMU and driving its instances through the FMI C API), [`excitation`] and [`objective`]
//!    (the floor motion fed in, the measure taken out), [`road`] (ISO 8608 random road
//!    profiles), [`drive`] (inputs bound to the floor, parameters held), [`atomic`] (files
//!    written whole), [`expr`] (the expression language of objectives and constraints),
//!    [`comfort`] (ISO 2631-1 weightings, the streaming metrics, the comfort ranges).
//! 9. [`scratch`]: the temporary folders and files, registered for removal on the way out.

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
pub mod evaluate;
pub mod excitation;
pub mod expr;
pub mod fmu;
pub mod ga;
pub mod limits;
pub mod objective;
pub mod paper;
pub mod refine;
pub mod report;
pub mod results;
pub mod road;
pub mod run;
pub mod scratch;
pub mod signals;
pub mod study;
pub mod table;
pub mod worker;
