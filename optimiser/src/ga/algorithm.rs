//! One interface for the population algorithms (the GA, NSGA-II), as pymoo's `Algorithm` and
//! argmin's `Solver` have it: the algorithm proposes candidates ([`Algorithm::ask`]), is told
//! their scores ([`Algorithm::tell`]) and says when it is done; its whole state between
//! generations is plain data ([`Algorithm::state`], [`Algorithm::restore`]). The loop,
//! evaluation, progress, checkpoints and stopping live once, in [`super::executor`].

use super::{SettingError, Termination};

pub trait Algorithm {
    /// What evaluating one candidate gives the algorithm.
    type Score;
    /// One generation's record, for progress and the per-generation CSV.
    type Record: Clone;
    /// Everything held between generations, so a run can stop after any generation and go
    /// on exactly.
    type State: Clone;
    /// What a finished run found.
    type Outcome;

    /// The candidates to evaluate next: the initial population, then each generation's
    /// children.
    fn ask(&mut self) -> Vec<Vec<f64>>;

    /// The scores of the candidates of the last [`Algorithm::ask`], in order.
    fn tell(&mut self, scores: Vec<Self::Score>);

    /// Populations told so far (1: the initial one).
    fn told(&self) -> usize;

    /// Generations completed after the initial population.
    fn generation(&self) -> usize {
        self.told().saturating_sub(1)
    }

    /// Why to stop, once the algorithm should not go on; never before the initial
    /// population is told (a run of 0 generations evaluates that population).
    fn done(&self) -> Option<Termination>;

    /// The record of the generation just told.
    fn record(&self, evaluations: usize, time: f64) -> Self::Record;

    /// The state between generations (never between [`Algorithm::ask`] and
    /// [`Algorithm::tell`]).
    fn state(&self) -> Self::State;

    /// Continues from `state`, taken from an algorithm of the same settings; refused when it
    /// does not fit them.
    fn restore(&mut self, state: Self::State) -> Result<(), SettingError>;

    /// What the run found, with why it ended, the evaluations made and every record.
    fn outcome(
        &self,
        termination: Termination,
        evaluations: usize,
        records: Vec<Self::Record>,
    ) -> Self::Outcome;
}
