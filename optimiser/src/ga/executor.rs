//! The one loop around any [`Algorithm`] (argmin's `Executor`): ask, evaluate through what the
//! caller plugs in ([`Evaluate`]), tell, record, observe, checkpoint, until the algorithm is
//! done or the caller asks it to stop. A run resumed from a checkpoint's state and progress
//! goes on exactly as if it had not been stopped. Signals belong to the caller: it passes a
//! flag ([`Executor::stop_when`]) that the loop reads between generations.

use super::algorithm::Algorithm;
use super::{SettingError, Termination};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Scores a batch of candidates, in order. Closures `FnMut(&[Vec<f64>]) -> Vec<S>` are one.
pub trait Evaluate<S> {
    fn evaluate(&mut self, batch: &[Vec<f64>]) -> Vec<S>;
}

impl<S, F: FnMut(&[Vec<f64>]) -> Vec<S>> Evaluate<S> for F {
    fn evaluate(&mut self, batch: &[Vec<f64>]) -> Vec<S> {
        self(batch)
    }
}

/// What the loop has done so far besides the algorithm's own state: with
/// [`Algorithm::state`] it is all a stopped run needs to go on.
#[derive(Clone, Debug, PartialEq)]
pub struct Progress<R> {
    /// Candidates evaluated so far.
    pub evaluations: usize,
    /// One per population told so far.
    pub records: Vec<R>,
    /// Seconds spent so far (before a resumed run: added to its records' times).
    pub elapsed: f64,
}

impl<R> Default for Progress<R> {
    fn default() -> Self {
        Progress {
            evaluations: 0,
            records: vec![],
            elapsed: 0.0,
        }
    }
}

/// A run that ended because its algorithm was done.
pub struct Finished<A: Algorithm> {
    pub algorithm: A,
    pub progress: Progress<A::Record>,
    pub termination: Termination,
}

impl<A: Algorithm> Finished<A> {
    /// What the run found.
    pub fn outcome(&self) -> A::Outcome {
        self.algorithm.outcome(
            self.termination.clone(),
            self.progress.evaluations,
            self.progress.records.clone(),
        )
    }
}

/// A run stopped by its caller between two generations (its last state was checkpointed).
pub struct Stopped<A: Algorithm> {
    pub algorithm: A,
    pub progress: Progress<A::Record>,
}

type Hook<'a, A> = Box<dyn FnMut(&A, &Progress<<A as Algorithm>::Record>) + 'a>;
type Saver<'a, A> =
    Box<dyn FnMut(<A as Algorithm>::State, &Progress<<A as Algorithm>::Record>) + 'a>;

/// Runs an algorithm to its end: new, or resumed from a checkpoint.
pub struct Executor<'a, A: Algorithm> {
    algorithm: A,
    progress: Progress<A::Record>,
    observers: Vec<Hook<'a, A>>,
    checkpoint: Option<Saver<'a, A>>,
    stop: Option<&'a AtomicBool>,
}

impl<'a, A: Algorithm> Executor<'a, A> {
    /// A run of `algorithm` from where it stands (new: from the start).
    pub fn new(algorithm: A) -> Self {
        Executor {
            algorithm,
            progress: Progress::default(),
            observers: vec![],
            checkpoint: None,
            stop: None,
        }
    }

    /// Goes on from a checkpoint: `algorithm` restored from its state, `progress` the loop's
    /// at the same generation (refused when their generations differ).
    pub fn resume(mut self, progress: Progress<A::Record>) -> Result<Self, SettingError> {
        let told = self.algorithm.told();
        if progress.records.len() != told {
            return Err(SettingError {
                name: "state",
                value: format!("{} records", progress.records.len()),
                expected: format!("one per population told ({told})"),
            });
        }
        self.progress = progress;
        Ok(self)
    }

    /// `f` sees the algorithm and the progress after every generation (including its
    /// record), between generations.
    pub fn observe(mut self, f: impl FnMut(&A, &Progress<A::Record>) + 'a) -> Self {
        self.observers.push(Box::new(f));
        self
    }

    /// `save` gets the algorithm's state and the progress after every generation, before
    /// the observers and before the loop decides whether to go on.
    pub fn checkpoint(mut self, save: impl FnMut(A::State, &Progress<A::Record>) + 'a) -> Self {
        self.checkpoint = Some(Box::new(save));
        self
    }

    /// Stops between generations, after the checkpoint, once `flag` is set.
    pub fn stop_when(mut self, flag: &'a AtomicBool) -> Self {
        self.stop = Some(flag);
        self
    }

    /// Runs to the end (an algorithm already done returns at once, evaluating nothing), or
    /// until the stop flag is seen.
    pub fn run(self, evaluate: &mut impl Evaluate<A::Score>) -> Result<Finished<A>, Stopped<A>> {
        let Executor {
            mut algorithm,
            mut progress,
            mut observers,
            mut checkpoint,
            stop,
        } = self;
        let start = Instant::now();
        let before = progress.elapsed;
        loop {
            if let Some(termination) = algorithm.done() {
                return Ok(Finished {
                    algorithm,
                    progress,
                    termination,
                });
            }
            if stop.is_some_and(|f| f.load(Ordering::SeqCst)) {
                return Err(Stopped {
                    algorithm,
                    progress,
                });
            }
            let batch = algorithm.ask();
            let scores = evaluate.evaluate(&batch);
            assert_eq!(scores.len(), batch.len(), "one score per candidate");
            progress.evaluations += batch.len();
            algorithm.tell(scores);
            let time = before + start.elapsed().as_secs_f64();
            progress
                .records
                .push(algorithm.record(progress.evaluations, time));
            progress.elapsed = time;
            if let Some(save) = checkpoint.as_mut() {
                save(algorithm.state(), &progress);
            }
            for observe in observers.iter_mut() {
                observe(&algorithm, &progress);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A toy algorithm: coordinate search on one variable with a step halved on every
    /// generation without improvement; `limit` generations. Its minimum is known.
    #[derive(Clone)]
    struct Halving {
        limit: usize,
        x: f64,
        fx: f64,
        step: f64,
        told: usize,
        asked: Option<Vec<Vec<f64>>>,
    }

    fn halving(limit: usize) -> Halving {
        Halving {
            limit,
            x: 3.0,
            fx: f64::INFINITY,
            step: 1.0,
            told: 0,
            asked: None,
        }
    }

    impl Algorithm for Halving {
        type Score = f64;
        type Record = (usize, u64, usize);
        type State = (u64, u64, u64, usize);
        type Outcome = (f64, Termination, usize, usize);

        fn ask(&mut self) -> Vec<Vec<f64>> {
            let b = if self.told == 0 {
                vec![vec![self.x]]
            } else {
                vec![vec![self.x - self.step], vec![self.x + self.step]]
            };
            self.asked = Some(b.clone());
            b
        }
        fn tell(&mut self, scores: Vec<f64>) {
            let batch = self.asked.take().expect("tell after ask");
            let mut improved = false;
            for (x, s) in batch.iter().zip(scores) {
                if s < self.fx {
                    (self.x, self.fx, improved) = (x[0], s, true);
                }
            }
            if !improved || self.told == 0 {
                self.step /= 2.0;
            }
            self.told += 1;
        }
        fn told(&self) -> usize {
            self.told
        }
        fn done(&self) -> Option<Termination> {
            (self.told > 0 && self.generation() >= self.limit)
                .then_some(Termination::Generations { limit: self.limit })
        }
        fn record(&self, evaluations: usize, _time: f64) -> Self::Record {
            (self.generation(), self.fx.to_bits(), evaluations)
        }
        fn state(&self) -> Self::State {
            assert!(self.asked.is_none());
            (
                self.x.to_bits(),
                self.fx.to_bits(),
                self.step.to_bits(),
                self.told,
            )
        }
        fn restore(&mut self, s: Self::State) -> Result<(), SettingError> {
            (self.x, self.fx, self.step, self.told) = (
                f64::from_bits(s.0),
                f64::from_bits(s.1),
                f64::from_bits(s.2),
                s.3,
            );
            Ok(())
        }
        fn outcome(
            &self,
            termination: Termination,
            evaluations: usize,
            records: Vec<Self::Record>,
        ) -> Self::Outcome {
            (self.x, termination, evaluations, records.len())
        }
    }

    /// (x - 0.7)², minimum 0 at 0.7.
    fn parabola(calls: &mut usize) -> impl FnMut(&[Vec<f64>]) -> Vec<f64> + '_ {
        move |b| {
            *calls += b.len();
            b.iter().map(|x| (x[0] - 0.7).powi(2)).collect()
        }
    }

    #[test]
    fn the_loop_finds_a_known_minimum_counting_every_evaluation() {
        let mut calls = 0;
        let mut seen = vec![];
        let done = Executor::new(halving(60))
            .observe(|a, p| seen.push((a.generation(), p.records.len(), p.evaluations)))
            .run(&mut parabola(&mut calls))
            .ok()
            .unwrap();
        let (x, termination, evaluations, records) = done.outcome();
        assert!((x - 0.7).abs() < 1e-9, "{x}");
        assert_eq!(termination, Termination::Generations { limit: 60 });
        // 1 for the initial population, 2 for each of the 60 generations.
        assert_eq!((evaluations, calls, records), (121, 121, 61));
        let want: Vec<(usize, usize, usize)> = (0..=60).map(|g| (g, g + 1, 1 + 2 * g)).collect();
        assert_eq!(seen, want);
    }

    #[test]
    fn zero_generations_evaluate_the_initial_population_only() {
        let mut calls = 0;
        let a = halving(0);
        assert_eq!(a.done(), None, "a fresh algorithm is not done");
        let done = Executor::new(a)
            .run(&mut parabola(&mut calls))
            .ok()
            .unwrap();
        assert_eq!(calls, 1);
        let (x, termination, evaluations, records) = done.outcome();
        assert_eq!((x, evaluations, records), (3.0, 1, 1));
        assert_eq!(termination, Termination::Generations { limit: 0 });
    }

    #[test]
    fn a_checkpoint_taken_after_any_generation_resumes_to_the_same_end() {
        let mut calls = 0;
        let mut saved = vec![];
        let whole = Executor::new(halving(9))
            .checkpoint(|s, p| saved.push((s, p.clone())))
            .run(&mut parabola(&mut calls))
            .ok()
            .unwrap();
        assert_eq!(saved.len(), 10, "one checkpoint per population told");
        for (g, (state, progress)) in saved.into_iter().enumerate() {
            let mut a = halving(9);
            a.restore(state).unwrap();
            let mut rest = 0;
            let end = Executor::new(a)
                .resume(progress)
                .unwrap()
                .run(&mut parabola(&mut rest))
                .ok()
                .unwrap();
            assert_eq!(rest, 2 * (9 - g), "after generation {g}");
            assert_eq!(end.progress.records, whole.progress.records);
            assert_eq!(end.progress.evaluations, whole.progress.evaluations);
            assert_eq!(end.outcome().0.to_bits(), whole.outcome().0.to_bits());
        }
        // Progress of another generation than the state's is refused.
        let mut a = halving(9);
        a.restore((0, 0, 0, 3)).unwrap();
        let err = Executor::new(a).resume(Progress::default()).err().unwrap();
        assert_eq!(err.name, "state");
    }

    #[test]
    fn a_stop_flag_ends_the_run_after_the_generation_checkpointed() {
        let flag = AtomicBool::new(false);
        let mut calls = 0;
        let mut last = None;
        let stopped = Executor::new(halving(20))
            .checkpoint(|s, p| last = Some((s, p.clone())))
            .observe(|a, _| {
                if a.generation() == 4 {
                    flag.store(true, Ordering::SeqCst)
                }
            })
            .stop_when(&flag)
            .run(&mut parabola(&mut calls))
            .err()
            .expect("stopped");
        assert_eq!(stopped.algorithm.generation(), 4);
        assert_eq!(calls, 9);
        let (state, progress) = last.unwrap();
        assert_eq!(state, stopped.algorithm.state());
        assert_eq!(progress, stopped.progress);
    }
}
