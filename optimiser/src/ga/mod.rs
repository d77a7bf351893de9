//! A real-coded genetic algorithm with MATLAB `ga` semantics (docs/optimiser.md), generic: it
//! proposes candidates and is told their scores through the one [`Algorithm`] interface that
//! NSGA-II ([`nsga2`]) shares; how they are evaluated is someone else's business. The loop,
//! progress, checkpoints and stopping are [`executor`]'s.
//!
//! One generation: rank scaling → stochastic uniform selection → shuffled parents →
//! heuristic crossover for `crossover_fraction` of the children, uniform mutation for the rest
//! → the `elite` best survive unchanged.

pub mod algorithm;
pub mod crossover;
pub mod executor;
pub mod feasibility;
pub mod mutation;
pub mod nsga2;
pub mod pareto;
pub mod rng;
pub mod scaling;
pub mod selection;

pub use algorithm::Algorithm;
pub use executor::{Evaluate, Executor, Finished, Progress, Stopped};
pub use feasibility::Fitness;
use rng::{Rng, RngState};
use serde::{Deserialize, Serialize};
use std::fmt;

/// GA settings; the defaults are MATLAB `ga`'s settings of the seat's reference study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Settings {
    pub population: usize,
    pub generations: usize,
    /// Survivors per generation; a generation gap of 0.9 of 50 leaves 5.
    pub elite: usize,
    /// Share of the non-elite children made by crossover (the rest by mutation).
    pub crossover_fraction: f64,
    /// Heuristic crossover ratio: how far past the better parent the child lies.
    pub crossover_ratio: f64,
    /// Per-gene probability that uniform mutation redraws the gene.
    pub mutation_rate: f64,
    /// Stop when the best score improved by no more than `tolerance` (relative) over this
    /// many generations.
    pub stall_generations: usize,
    pub tolerance: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            population: 50,
            generations: 100,
            elite: 5,
            crossover_fraction: 0.8,
            crossover_ratio: 1.2,
            mutation_rate: 0.01,
            stall_generations: 50,
            tolerance: 1e-15,
        }
    }
}

/// A setting out of its range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{name} = {value}: expected {expected}")]
pub struct SettingError {
    pub name: &'static str,
    pub value: String,
    pub expected: String,
}

fn check(
    ok: bool,
    name: &'static str,
    value: impl fmt::Display,
    expected: &str,
) -> Result<(), SettingError> {
    if ok {
        Ok(())
    } else {
        Err(SettingError {
            name,
            value: value.to_string(),
            expected: expected.into(),
        })
    }
}

impl Settings {
    pub fn validate(&self) -> Result<(), SettingError> {
        check(
            self.population >= 2,
            "population",
            self.population,
            "at least 2",
        )?;
        check(
            self.elite < self.population,
            "elite",
            self.elite,
            &format!("fewer than the population ({})", self.population),
        )?;
        let f = self.crossover_fraction;
        check(
            (0.0..=1.0).contains(&f),
            "crossover-fraction",
            f,
            "a fraction in [0, 1]",
        )?;
        let r = self.crossover_ratio;
        check(
            r.is_finite() && r > 0.0,
            "crossover-ratio",
            r,
            "a finite ratio > 0",
        )?;
        let m = self.mutation_rate;
        check(
            (0.0..=1.0).contains(&m),
            "mutation-rate",
            m,
            "a probability in [0, 1]",
        )?;
        check(
            self.stall_generations >= 1,
            "stall-generations",
            self.stall_generations,
            "at least 1",
        )?;
        let t = self.tolerance;
        check(
            t.is_finite() && t >= 0.0,
            "tolerance",
            t,
            "a finite value >= 0",
        )?;
        Ok(())
    }

    /// Children made each generation: by crossover, by mutation.
    pub fn children(&self) -> (usize, usize) {
        let n = self.population - self.elite;
        let xover = (self.crossover_fraction * n as f64).round() as usize;
        (xover, n - xover)
    }
}

/// Box bounds of the search space.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Bounds {
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
}

impl Bounds {
    pub fn new(lo: Vec<f64>, hi: Vec<f64>) -> Result<Bounds, SettingError> {
        check(
            !lo.is_empty() && lo.len() == hi.len(),
            "bounds",
            format!("{lo:?}..{hi:?}"),
            "as many lower as upper bounds, at least one",
        )?;
        for (k, (l, h)) in lo.iter().zip(&hi).enumerate() {
            check(
                l.is_finite() && h.is_finite() && l < h,
                "bounds",
                format!("{l}..{h} (variable {k})"),
                "finite LO < HI",
            )?;
        }
        Ok(Bounds { lo, hi })
    }

    pub fn dim(&self) -> usize {
        self.lo.len()
    }

    pub fn clamp(&self, mut x: Vec<f64>) -> Vec<f64> {
        for (k, g) in x.iter_mut().enumerate() {
            *g = g.clamp(self.lo[k], self.hi[k]);
        }
        x
    }

    pub fn contains(&self, x: &[f64]) -> bool {
        x.iter()
            .enumerate()
            .all(|(k, g)| (self.lo[k]..=self.hi[k]).contains(g))
    }
}

/// Why the GA stopped.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum Termination {
    Generations { limit: usize },
    Stalled { generations: usize, tolerance: f64 },
}

impl fmt::Display for Termination {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self {
            Termination::Generations { limit } => write!(f, "reached the generation limit ({limit})"),
            Termination::Stalled { generations, tolerance } => write!(
                f,
                "stalled: the best objective improved by no more than {tolerance:e} (relative) over {generations} generations"
            ),
        }
    }
}

/// Indices of `scores` from lowest to highest, non-finite last, ties by index.
pub fn sorted_indices(scores: &[f64]) -> Vec<usize> {
    let key = |s: f64| if s.is_nan() { f64::INFINITY } else { s };
    let mut idx: Vec<usize> = (0..scores.len()).collect();
    idx.sort_by(|&a, &b| key(scores[a]).total_cmp(&key(scores[b])).then(a.cmp(&b)));
    idx
}

enum Pending {
    Initial(Vec<Vec<f64>>),
    Children {
        elites: Vec<(Vec<f64>, Fitness)>,
        children: Vec<Vec<f64>>,
    },
}

/// Everything a [`Ga`] holds between generations, as plain data, so a run can be stopped
/// after any generation and continued exactly ([`Algorithm::state`], [`Algorithm::restore`]).
#[derive(Clone, Debug, PartialEq)]
pub struct GaState {
    pub population: Vec<Vec<f64>>,
    pub scores: Vec<f64>,
    /// Each candidate's total constraint violation, beside its score (0: feasible).
    pub violations: Vec<f64>,
    pub rng: RngState,
    /// Best score after each generation (index 0: the initial population).
    pub history: Vec<f64>,
    /// The best's violation after each generation, beside `history`.
    pub history_violations: Vec<f64>,
}

pub struct Ga {
    settings: Settings,
    bounds: Bounds,
    rng: Rng,
    population: Vec<Vec<f64>>,
    scores: Vec<f64>,
    /// The scores with their constraint violations, ranked by Deb's feasibility rules.
    fitness: Vec<Fitness>,
    pending: Option<Pending>,
    /// Best fitness after each generation (index 0: the initial population).
    history: Vec<Fitness>,
}

impl Ga {
    pub fn new(settings: Settings, bounds: Bounds, seed: u64) -> Result<Ga, SettingError> {
        settings.validate()?;
        Ok(Ga {
            settings,
            bounds,
            rng: Rng::seeded(seed),
            population: vec![],
            scores: vec![],
            fitness: vec![],
            pending: None,
            history: vec![],
        })
    }

    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    pub fn bounds(&self) -> &Bounds {
        &self.bounds
    }

    pub fn population(&self) -> (&[Vec<f64>], &[f64]) {
        (&self.population, &self.scores)
    }

    fn next_batch(&mut self) -> Vec<Vec<f64>> {
        let pending = if self.history.is_empty() {
            let pop: Vec<Vec<f64>> = (0..self.settings.population)
                .map(|_| {
                    (0..self.bounds.dim())
                        .map(|k| self.rng.uniform(self.bounds.lo[k], self.bounds.hi[k]))
                        .collect()
                })
                .collect();
            Pending::Initial(pop)
        } else {
            self.breed()
        };
        let out = match &pending {
            Pending::Initial(c) | Pending::Children { children: c, .. } => c.clone(),
        };
        self.pending = Some(pending);
        out
    }

    fn breed(&mut self) -> Pending {
        let s = &self.settings;
        let (n_xover, n_mut) = s.children();
        let n_parents = 2 * n_xover + n_mut;
        let order = feasibility::order(&self.fitness);
        let elites = order[..s.elite]
            .iter()
            .map(|&i| (self.population[i].clone(), self.fitness[i]))
            .collect();
        // Each candidate's place in the ranking, for the crossover to tell the better parent
        // of a pair that is not both feasible.
        let mut place = vec![0.0; order.len()];
        for (r, &i) in order.iter().enumerate() {
            place[i] = r as f64;
        }
        let mut children = Vec::with_capacity(n_xover + n_mut);
        if n_parents > 0 {
            let expectation = scaling::rank_order(&order, n_parents);
            let mut parents = selection::stochastic_uniform(&expectation, n_parents, &mut self.rng);
            self.rng.shuffle(&mut parents);
            for pair in parents[..2 * n_xover].chunks_exact(2) {
                let (a, b) = (pair[0], pair[1]);
                // Two feasible parents compare by objective (as without constraints), any
                // other pair by its ranking.
                let (fa, fb) = (&self.fitness[a], &self.fitness[b]);
                let (sa, sb) = if fa.feasible() && fb.feasible() {
                    (self.scores[a], self.scores[b])
                } else {
                    (place[a], place[b])
                };
                children.push(crossover::heuristic(
                    &self.population[a],
                    sa,
                    &self.population[b],
                    sb,
                    s.crossover_ratio,
                    &self.bounds,
                ));
            }
            for &p in &parents[2 * n_xover..] {
                children.push(mutation::uniform(
                    &self.population[p],
                    s.mutation_rate,
                    &self.bounds,
                    &mut self.rng,
                ));
            }
        }
        Pending::Children { elites, children }
    }

    fn told_fitness(&mut self, fitness: Vec<Fitness>) {
        let fitness: Vec<Fitness> = fitness.into_iter().map(Fitness::sanitised).collect();
        match self.pending.take().expect("tell() without ask()") {
            Pending::Initial(pop) => {
                assert_eq!(pop.len(), fitness.len(), "one score per candidate");
                self.population = pop;
                self.fitness = fitness;
            }
            Pending::Children { elites, children } => {
                assert_eq!(children.len(), fitness.len(), "one score per candidate");
                let (mut pop, mut fit): (Vec<_>, Vec<_>) = elites.into_iter().unzip();
                pop.extend(children);
                fit.extend(fitness);
                self.population = pop;
                self.fitness = fit;
            }
        }
        self.scores = self.fitness.iter().map(|f| f.objective).collect();
        self.history.push(self.best_fitness());
    }

    /// The best candidate so far and its score.
    pub fn best(&self) -> (&[f64], f64) {
        let i = feasibility::order(&self.fitness)[0];
        (&self.population[i], self.scores[i])
    }

    /// The best candidate's fitness (by the feasibility rules).
    pub fn best_fitness(&self) -> Fitness {
        self.fitness[feasibility::order(&self.fitness)[0]]
    }

    /// Each candidate's fitness, in the order of [`Ga::population`].
    pub fn fitness(&self) -> &[Fitness] {
        &self.fitness
    }

    /// Whether to stop, and why: never before the initial population is told.
    fn termination(&self) -> Option<Termination> {
        if self.history.is_empty() {
            return None;
        }
        let g = self.generation();
        let s = &self.settings;
        if g >= s.generations {
            return Some(Termination::Generations {
                limit: s.generations,
            });
        }
        if g >= s.stall_generations {
            let (then, now) = (self.history[g - s.stall_generations], self.history[g]);
            // Feasible then and now: by the objective; infeasible both: by the violation;
            // feasible only now: it improved.
            let (then, now) = match (then.feasible(), now.feasible()) {
                (true, true) => (then.objective, now.objective),
                (false, false) => (then.violation, now.violation),
                _ => (f64::INFINITY, 0.0),
            };
            if now.is_finite() && then - now <= s.tolerance * now.abs().max(1.0) {
                return Some(Termination::Stalled {
                    generations: s.stall_generations,
                    tolerance: s.tolerance,
                });
            }
        }
        None
    }
}

/// One generation of the GA, for progress and the per-generation CSV.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Record {
    /// 0 is the initial population.
    pub generation: usize,
    pub best: f64,
    /// Over the finite scores (failed candidates are left out).
    pub mean: f64,
    pub worst: f64,
    /// The best candidate's total normalised constraint violation (0: feasible).
    pub violation: f64,
    /// Feasible candidates in the population.
    pub feasible: usize,
    /// Candidates evaluated so far.
    pub evaluations: usize,
    /// Seconds since the start.
    pub time: f64,
}

/// What a GA run found.
#[derive(Clone, Debug, Serialize)]
pub struct Outcome {
    pub best: Vec<f64>,
    pub score: f64,
    pub generations: usize,
    pub termination: Termination,
    pub evaluations: usize,
    pub records: Vec<Record>,
}

impl Algorithm for Ga {
    /// The objective with the total constraint violation, ranked by Deb's feasibility rules
    /// ([`feasibility`]); a non-finite objective is a failed candidate.
    type Score = Fitness;
    type Record = Record;
    type State = GaState;
    type Outcome = Outcome;

    fn ask(&mut self) -> Vec<Vec<f64>> {
        self.next_batch()
    }

    fn tell(&mut self, scores: Vec<Fitness>) {
        self.told_fitness(scores)
    }

    fn told(&self) -> usize {
        self.history.len()
    }

    fn done(&self) -> Option<Termination> {
        self.termination()
    }

    fn record(&self, evaluations: usize, time: f64) -> Record {
        let finite: Vec<f64> = self
            .scores
            .iter()
            .copied()
            .filter(|s| s.is_finite())
            .collect();
        let (mean, worst) = if finite.is_empty() {
            (f64::INFINITY, f64::INFINITY)
        } else {
            (
                finite.iter().sum::<f64>() / finite.len() as f64,
                finite.iter().copied().fold(f64::MIN, f64::max),
            )
        };
        Record {
            generation: self.generation(),
            best: self.best().1,
            mean,
            worst,
            violation: self.best_fitness().violation,
            feasible: self.fitness.iter().filter(|f| f.feasible()).count(),
            evaluations,
            time,
        }
    }

    /// Panics between [`Algorithm::ask`] and [`Algorithm::tell`], where a generation is
    /// half done.
    fn state(&self) -> GaState {
        assert!(self.pending.is_none(), "state() between ask() and tell()");
        GaState {
            population: self.population.clone(),
            scores: self.fitness.iter().map(|f| f.objective).collect(),
            violations: self.fitness.iter().map(|f| f.violation).collect(),
            rng: self.rng.state(),
            history: self.history.iter().map(|f| f.objective).collect(),
            history_violations: self.history.iter().map(|f| f.violation).collect(),
        }
    }

    fn restore(&mut self, state: GaState) -> Result<(), SettingError> {
        let n = if state.history.is_empty() {
            0
        } else {
            self.settings.population
        };
        check(
            state.population.len() == n
                && state.scores.len() == n
                && state.violations.len() == n
                && state.history_violations.len() == state.history.len()
                && state
                    .population
                    .iter()
                    .all(|x| x.len() == self.bounds.dim()),
            "state",
            format!(
                "{} candidates, {} scores",
                state.population.len(),
                state.scores.len()
            ),
            &format!("{n} of {} variables each", self.bounds.dim()),
        )?;
        let fitness = |o: &[f64], v: &[f64]| -> Vec<Fitness> {
            o.iter()
                .zip(v)
                .map(|(&objective, &violation)| Fitness {
                    objective,
                    violation,
                })
                .collect()
        };
        self.rng = Rng::from_state(&state.rng);
        self.fitness = fitness(&state.scores, &state.violations);
        self.history = fitness(&state.history, &state.history_violations);
        self.population = state.population;
        self.scores = state.scores;
        self.pending = None;
        Ok(())
    }

    fn outcome(
        &self,
        termination: Termination,
        evaluations: usize,
        records: Vec<Record>,
    ) -> Outcome {
        let (best, score) = self.best();
        Outcome {
            best: best.to_vec(),
            score,
            generations: self.generation(),
            termination,
            evaluations,
            records,
        }
    }
}

/// Runs the GA to the end. `evaluate` scores a batch in order; `observe` sees each generation.
pub fn minimise(
    ga: Ga,
    mut evaluate: impl FnMut(&[Vec<f64>]) -> Vec<f64>,
    observe: impl FnMut(&Record),
) -> Outcome {
    minimise_constrained(
        ga,
        |batch| evaluate(batch).into_iter().map(Fitness::of).collect(),
        observe,
    )
}

/// As [`minimise`], with each candidate's constraint violation beside its score: the GA ranks
/// by Deb's feasibility rules ([`feasibility`]).
pub fn minimise_constrained(
    ga: Ga,
    mut evaluate: impl FnMut(&[Vec<f64>]) -> Vec<Fitness>,
    mut observe: impl FnMut(&Record),
) -> Outcome {
    match Executor::new(ga)
        .observe(|_, p| observe(p.records.last().expect("a record per generation")))
        .run(&mut evaluate)
    {
        Ok(done) => done.outcome(),
        Err(_) => unreachable!("no stop flag"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sphere(batch: &[Vec<f64>]) -> Vec<Fitness> {
        batch
            .iter()
            .map(|x| Fitness::of(x.iter().map(|g| (g - 0.3) * (g - 0.3)).sum()))
            .collect()
    }

    fn settings(generations: usize) -> Settings {
        Settings {
            population: 12,
            generations,
            elite: 2,
            ..Settings::default()
        }
    }

    fn bounds() -> Bounds {
        Bounds::new(vec![-1.0, -2.0, 0.0], vec![1.0, 2.0, 5.0]).unwrap()
    }

    fn new_ga() -> Ga {
        Ga::new(settings(15), bounds(), 7).unwrap()
    }

    fn run(
        ga: Ga,
        progress: Progress<Record>,
        evaluate: &mut impl Evaluate<Fitness>,
    ) -> Finished<Ga> {
        Executor::new(ga)
            .resume(progress)
            .unwrap()
            .run(evaluate)
            .ok()
            .unwrap()
    }

    /// The records but for their times.
    fn strip(r: &[Record]) -> Vec<(usize, u64, u64, u64, u64, usize, usize)> {
        r.iter()
            .map(|r| {
                let b = |v: f64| v.to_bits();
                (
                    r.generation,
                    b(r.best),
                    b(r.mean),
                    b(r.worst),
                    b(r.violation),
                    r.feasible,
                    r.evaluations,
                )
            })
            .collect()
    }

    #[test]
    fn a_run_stopped_after_any_generation_and_restored_ends_the_same() {
        let mut saved = vec![];
        let whole = Executor::new(new_ga())
            .checkpoint(|s, p| saved.push((s, p.clone())))
            .run(&mut sphere)
            .ok()
            .unwrap();
        let whole_outcome = whole.outcome();
        assert_eq!(saved.len(), 16);
        for stop in [0, 1, 6, 14, 15] {
            // The state as plain data after generation `stop`, into a new GA.
            let (state, progress) = saved[stop].clone();
            assert_eq!(progress.records.len(), stop + 1);
            let mut ga = new_ga();
            ga.restore(state).unwrap();
            let rest = if stop == 15 {
                // Restored after its last generation it stops at once, evaluating nothing.
                run(ga, progress, &mut |_: &[Vec<f64>]| -> Vec<Fitness> {
                    panic!("nothing to evaluate")
                })
            } else {
                run(ga, progress, &mut sphere)
            };
            let rest = rest.outcome();
            assert_eq!(
                rest.best, whole_outcome.best,
                "stopped after generation {stop}"
            );
            assert_eq!(rest.score.to_bits(), whole_outcome.score.to_bits());
            assert_eq!(rest.evaluations, whole_outcome.evaluations);
            assert_eq!(rest.generations, whole_outcome.generations);
            assert_eq!(rest.termination, whole_outcome.termination);
            assert_eq!(strip(&rest.records), strip(&whole_outcome.records));
        }
    }

    #[test]
    fn zero_generations_score_the_initial_population_and_report_its_best() {
        let ga = Ga::new(settings(0), bounds(), 7).unwrap();
        assert_eq!(ga.done(), None, "a fresh GA is not done");
        let mut batches = vec![];
        let done = Executor::new(ga)
            .run(&mut |b: &[Vec<f64>]| {
                batches.push(b.to_vec());
                sphere(b)
            })
            .ok()
            .unwrap();
        assert_eq!(batches.len(), 1);
        let o = done.outcome();
        assert_eq!(o.termination, Termination::Generations { limit: 0 });
        assert_eq!((o.generations, o.evaluations, o.records.len()), (0, 12, 1));
        // The best is the initial population's least sphere value, found independently.
        let scores: Vec<f64> = sphere(&batches[0]).iter().map(|f| f.objective).collect();
        let i = (0..12)
            .min_by(|&a, &b| scores[a].total_cmp(&scores[b]))
            .unwrap();
        assert_eq!(o.best, batches[0][i]);
        assert_eq!(o.score, scores[i]);
        assert_eq!(o.records[0].best, scores[i]);
    }

    #[test]
    fn a_state_that_does_not_fit_the_settings_and_bounds_is_refused() {
        let mut ga = new_ga();
        for _ in 0..2 {
            let batch = ga.ask();
            ga.tell(sphere(&batch));
        }
        let good = ga.state();
        let restore = |state: GaState| new_ga().restore(state);
        assert!(restore(good.clone()).is_ok());
        let mut bad: Vec<(&str, GaState)> = vec![];
        let mut s = good.clone();
        s.scores.pop();
        bad.push(("a score short", s));
        let mut s = good.clone();
        s.violations.pop();
        bad.push(("a violation short", s));
        let mut s = good.clone();
        s.history_violations.pop();
        bad.push(("a history violation short", s));
        let mut s = good.clone();
        s.population[3].pop();
        bad.push(("a candidate of 2 variables", s));
        let mut s = good.clone();
        s.population.pop();
        s.scores.pop();
        s.violations.pop();
        bad.push(("a candidate short", s));
        let mut s = good.clone();
        s.history.clear();
        s.history_violations.clear();
        bad.push(("a population before any generation", s));
        for (what, state) in bad {
            let err = restore(state)
                .err()
                .unwrap_or_else(|| panic!("{what}: accepted"));
            assert_eq!(err.name, "state", "{what}: {err}");
        }
    }
}
