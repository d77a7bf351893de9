//! Where a study's simulations run, behind one interface: an [`Engine`] makes a [`Pool`] for
//! a study, and a pool scores batches of candidates, outcomes in candidate order. The GA and
//! NSGA-II see only the pool. Implementations: [`ThreadEngine`] (threads of this process,
//! `--engine threads`), [`ProcessEngine`] (local worker processes, `--engine processes`,
//! the default) and, with the cargo feature `mpi`, `MpiEngine` (MPI ranks, each with its
//! own local worker processes, `--engine mpi`). Another engine implements [`Engine`] and is
//! chosen in [`EngineKind`]; nothing above this module changes.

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
    /// MPI ranks under mpirun or srun, each simulating in its own worker processes (built
    /// with the cargo feature `mpi`).
    Mpi,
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

/// MPI ranks (rank 0 included), each simulating in `workers` local worker processes.
#[cfg(feature = "mpi")]
#[derive(Clone, Debug)]
pub struct MpiEngine {
    pub launch: Launch,
    /// Local worker processes per rank.
    pub workers: usize,
    /// Ranks in the job.
    pub ranks: usize,
    /// Send the FMU's bytes to the ranks rather than have them open its path.
    pub send_fmu: bool,
}

#[cfg(feature = "mpi")]
impl Engine for MpiEngine {
    fn workers(&self) -> usize {
        self.ranks * self.workers
    }

    fn pool(&self, _problem: Arc<Problem>, study: &ResolvedStudy) -> Box<dyn Pool> {
        match crate::worker::mpi::Ranks::new(
            self.launch.clone(),
            study,
            self.workers,
            self.send_fmu,
        ) {
            Ok(r) => Box::new(r),
            Err(why) => Box::new(Refusing(why)),
        }
    }
}

#[cfg(feature = "mpi")]
impl Pool for crate::worker::mpi::Ranks {
    fn evaluate(&mut self, batch: &[Vec<f64>]) -> Vec<Outcome> {
        crate::worker::mpi::Ranks::evaluate(self, batch)
    }
}

/// A pool that cannot simulate: every candidate fails with why.
#[cfg(feature = "mpi")]
struct Refusing(String);

#[cfg(feature = "mpi")]
impl Pool for Refusing {
    fn evaluate(&mut self, batch: &[Vec<f64>]) -> Vec<Outcome> {
        vec![Err(self.0.clone()); batch.len()]
    }
}
