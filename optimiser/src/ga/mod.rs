//! A real-coded genetic algorithm with MATLAB `ga` semantics (docs/optimiser.md), generic: it proposes
//! candidates ([`Ga::ask`]) and is told their scores ([`Ga::tell`]); how they are evaluated is
//! someone else's business. The loop, termination and observers are in [`executor`].
//!
//! One generation: rank scaling → stochastic uniform selection → shuffled parents →
//! heuristic crossover for `crossover_fraction` of the children, uniform mutation for the rest
//! → the `elite` best survive unchanged.

pub mod crossover;
pub mod executor;
pub mod feasibility;
pub mod mutation;
pub mod nsga2;
pub mod pareto;
pub mod rng;
pub mod scaling;
pub mod selection;

pub use executor::{minimise, minimise_constrained, minimise_from, Outcome, Progress, Record};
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
/// after any generation and continued exactly ([`Ga::state`], [`Ga::restore`]).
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

    /// The state between generations. Panics between [`Ga::ask`] and [`Ga::tell`], where a
    /// generation is half done.
    pub fn state(&self) -> GaState {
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

    /// A GA continuing from `state` (taken from one with the same settings and bounds).
    pub fn restore(settings: Settings, bounds: Bounds, state: GaState) -> Result<Ga, SettingError> {
        settings.validate()?;
        let n = if state.history.is_empty() {
            0
        } else {
            settings.population
        };
        check(
            state.population.len() == n
                && state.scores.len() == n
                && state.violations.len() == n
                && state.history_violations.len() == state.history.len()
                && state.population.iter().all(|x| x.len() == bounds.dim()),
            "state",
            format!(
                "{} candidates, {} scores",
                state.population.len(),
                state.scores.len()
            ),
            &format!("{n} of {} variables each", bounds.dim()),
        )?;
        Ok(Ga {
            settings,
            bounds,
            rng: Rng::from_state(&state.rng),
            population: state.population,
            fitness: state
                .scores
                .iter()
                .zip(&state.violations)
                .map(|(&objective, &violation)| Fitness {
                    objective,
                    violation,
                })
                .collect(),
            scores: state.scores,
            pending: None,
            history: state
                .history
                .iter()
                .zip(&state.history_violations)
                .map(|(&objective, &violation)| Fitness {
                    objective,
                    violation,
                })
                .collect(),
        })
    }

    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    pub fn bounds(&self) -> &Bounds {
        &self.bounds
    }

    /// Generations completed after the initial population (0 until the first is told).
    pub fn generation(&self) -> usize {
        self.history.len().saturating_sub(1)
    }

    pub fn population(&self) -> (&[Vec<f64>], &[f64]) {
        (&self.population, &self.scores)
    }

    /// The candidates to evaluate next: the initial population, then each generation's children.
    pub fn ask(&mut self) -> Vec<Vec<f64>> {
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

    /// Scores for the candidates of the last [`Ga::ask`], in order (non-finite: failed).
    pub fn tell(&mut self, scores: Vec<f64>) {
        self.tell_fitness(scores.into_iter().map(Fitness::of).collect())
    }

    /// Scores with constraint violations for the candidates of the last [`Ga::ask`], in
    /// order; ranked by Deb's feasibility rules ([`feasibility`]).
    pub fn tell_fitness(&mut self, fitness: Vec<Fitness>) {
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

    /// Whether to stop, and why.
    pub fn termination(&self) -> Option<Termination> {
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
