//! Where a study's simulations run, behind one interface: an [`Engine`] makes a [`Pool`] for
//! a study, and a pool scores batches of candidates, outcomes in candidate order. The GA and
//! NSGA-II see only the pool. Implementations: [`ThreadEngine`] (threads of this process,
//! `--engine threads`) and [`ProcessEngine`] (local worker processes, `--engine processes`,
//! the default). Another engine (MPI ranks, say) implements [`Engine`] and is chosen in
//! [`EngineKind`]; nothing above this module changes.

use crate::evaluate::{self, Outcome, Problem};
use crate::resolved::ResolvedStudy;
use crate::worker::{process::Processes, Launch};
use std::sync::Arc;

/// Simulates batches of candidates for one study.
pub trait Pool {
    /// Evaluates every candidate; outcomes in candidate order, whichever worker ran which.
    fn evaluate(&mut self, batch: &[Vec<f64>]) -> Vec<Outcome>;
}

/// Makes the pools of a run's studies.
pub trait Engine: std::fmt::Debug {
    /// How many simulations run at once.
    fn workers(&self) -> usize;
    /// A pool for `study`, whose simulation in this process is `problem` (built from
    /// `study`; engines that simulate elsewhere send `study` instead).
    fn pool(&self, problem: Arc<Problem>, study: &ResolvedStudy) -> Box<dyn Pool>;
}

/// `--engine`: which [`Engine`] a run uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum EngineKind {
    /// Threads of this process: no protection from the FMU (a crash ends the run, a hang is
    /// not timed out).
    Threads,
    /// Worker processes: an FMU that crashes or hangs costs only its candidate.
    Processes,
}

/// Threads of this process, each with its own FMU instance.
#[derive(Clone, Debug)]
pub struct ThreadEngine {
    pub threads: usize,
}

impl Engine for ThreadEngine {
    fn workers(&self) -> usize {
        self.threads
    }

    fn pool(&self, problem: Arc<Problem>, _study: &ResolvedStudy) -> Box<dyn Pool> {
        Box::new(evaluate::Pool::new(problem, self.threads))
    }
}

impl Pool for evaluate::Pool {
    fn evaluate(&mut self, batch: &[Vec<f64>]) -> Vec<Outcome> {
        evaluate::Pool::evaluate(self, batch)
    }
}

/// Local worker processes, each with its own FMU instance, sent the study as data.
#[derive(Clone, Debug)]
pub struct ProcessEngine {
    pub launch: Launch,
    pub workers: usize,
}

impl Engine for ProcessEngine {
    fn workers(&self) -> usize {
        self.workers
    }

    fn pool(&self, _problem: Arc<Problem>, study: &ResolvedStudy) -> Box<dyn Pool> {
        Box::new(Processes::new(self.launch.clone(), study, self.workers))
    }
}

impl Pool for Processes {
    fn evaluate(&mut self, batch: &[Vec<f64>]) -> Vec<Outcome> {
        Processes::evaluate(self, batch)
    }
}
