//! The loop around the GA: ask, evaluate (through whatever the caller plugs in), tell,
//! record, until a termination reason holds.

use super::{Fitness, Ga, Termination};
use serde::Serialize;
use std::time::Instant;

/// One generation, for progress and the per-generation CSV.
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

#[derive(Clone, Debug, Serialize)]
pub struct Outcome {
    pub best: Vec<f64>,
    pub score: f64,
    pub generations: usize,
    pub termination: Termination,
    pub evaluations: usize,
    pub records: Vec<Record>,
}

/// What the loop has done so far besides the GA's own state: with [`super::GaState`] it is
/// all a stopped run needs to go on.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Progress {
    /// Candidates evaluated so far.
    pub evaluations: usize,
    /// One per generation told so far.
    pub records: Vec<Record>,
    /// Seconds spent so far (given to [`minimise_from`]: before this run of the loop, added
    /// to the records' times).
    pub elapsed: f64,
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
/// by Deb's feasibility rules ([`super::feasibility`]).
pub fn minimise_constrained(
    ga: Ga,
    evaluate: impl FnMut(&[Vec<f64>]) -> Vec<Fitness>,
    mut observe: impl FnMut(&Record),
) -> Outcome {
    minimise_from(ga, Progress::default(), evaluate, |_, p| {
        observe(p.records.last().expect("a record per generation"))
    })
}

/// Runs the GA to the end from where `ga` and `progress` stand (a new GA and
/// `Progress::default()` for a new run). After each generation `observe` sees the GA, between
/// generations (so [`Ga::state`] may be taken), and the progress including that generation's
/// record. A GA that had already met its termination condition returns at once.
pub fn minimise_from(
    mut ga: Ga,
    progress: Progress,
    mut evaluate: impl FnMut(&[Vec<f64>]) -> Vec<Fitness>,
    mut observe: impl FnMut(&Ga, &Progress),
) -> Outcome {
    let start = Instant::now();
    let Progress {
        mut evaluations,
        mut records,
        elapsed,
    } = progress;
    let started = !records.is_empty();
    if started {
        if let Some(termination) = ga.termination() {
            return finish(&ga, termination, evaluations, records);
        }
    }
    loop {
        let batch = ga.ask();
        let scores = evaluate(&batch);
        evaluations += batch.len();
        ga.tell_fitness(scores);
        let (_, scores) = ga.population();
        let finite: Vec<f64> = scores.iter().copied().filter(|s| s.is_finite()).collect();
        let (mean, worst) = if finite.is_empty() {
            (f64::INFINITY, f64::INFINITY)
        } else {
            (
                finite.iter().sum::<f64>() / finite.len() as f64,
                finite.iter().copied().fold(f64::MIN, f64::max),
            )
        };
        let record = Record {
            generation: ga.generation(),
            best: ga.best().1,
            mean,
            worst,
            violation: ga.best_fitness().violation,
            feasible: ga.fitness().iter().filter(|f| f.feasible()).count(),
            evaluations,
            time: elapsed + start.elapsed().as_secs_f64(),
        };
        let now = record.time;
        records.push(record);
        let progress = Progress {
            evaluations,
            records,
            elapsed: now,
        };
        observe(&ga, &progress);
        records = progress.records;
        if let Some(termination) = ga.termination() {
            return finish(&ga, termination, evaluations, records);
        }
    }
}

fn finish(ga: &Ga, termination: Termination, evaluations: usize, records: Vec<Record>) -> Outcome {
    let (best, score) = ga.best();
    Outcome {
        best: best.to_vec(),
        score,
        generations: ga.generation(),
        termination,
        evaluations,
        records,
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Bounds, Ga, GaState, Settings};
    use super::*;

    fn sphere(batch: &[Vec<f64>]) -> Vec<f64> {
        batch
            .iter()
            .map(|x| x.iter().map(|g| (g - 0.3) * (g - 0.3)).sum())
            .collect()
    }

    fn sphere_fit(batch: &[Vec<f64>]) -> Vec<Fitness> {
        sphere(batch).into_iter().map(Fitness::of).collect()
    }

    fn new_ga() -> Ga {
        let settings = Settings {
            population: 12,
            generations: 15,
            elite: 2,
            ..Settings::default()
        };
        let bounds = Bounds::new(vec![-1.0, -2.0, 0.0], vec![1.0, 2.0, 5.0]).unwrap();
        Ga::new(settings, bounds, 7).unwrap()
    }

    #[test]
    fn a_run_stopped_after_any_generation_and_restored_ends_the_same() {
        let whole = minimise(new_ga(), sphere, |_| {});
        let strip = |r: &[Record]| -> Vec<(usize, u64, u64, u64, usize)> {
            r.iter()
                .map(|r| {
                    let b = |v: f64| v.to_bits();
                    (
                        r.generation,
                        b(r.best),
                        b(r.mean),
                        b(r.worst),
                        r.evaluations,
                    )
                })
                .collect()
        };
        for stop in [0, 1, 6, 14] {
            // Run to generation `stop`, keep the state as plain data, drop the GA.
            let mut kept = None;
            minimise_from(new_ga(), Progress::default(), sphere_fit, |ga, p| {
                if ga.generation() == stop {
                    kept = Some((ga.state(), p.clone()));
                }
            });
            let (state, progress) = kept.unwrap();
            assert_eq!(progress.records.len(), stop + 1);
            let ga = Ga::restore(
                new_ga().settings().clone(),
                new_ga().bounds().clone(),
                state,
            )
            .unwrap();
            let rest = minimise_from(ga, progress, sphere_fit, |_, _| {});
            assert_eq!(rest.best, whole.best, "stopped after generation {stop}");
            assert_eq!(rest.score.to_bits(), whole.score.to_bits());
            assert_eq!(rest.evaluations, whole.evaluations);
            assert_eq!(rest.generations, whole.generations);
            assert_eq!(strip(&rest.records), strip(&whole.records));
        }
        // Restored after its last generation it stops at once, evaluating nothing.
        let mut last = None;
        minimise_from(new_ga(), Progress::default(), sphere_fit, |ga, p| {
            last = Some((ga.state(), p.clone()))
        });
        let (state, progress) = last.unwrap();
        let ga = Ga::restore(
            new_ga().settings().clone(),
            new_ga().bounds().clone(),
            state,
        )
        .unwrap();
        let again = minimise_from(ga, progress, |_| panic!("nothing to evaluate"), |_, _| {});
        assert_eq!(again.best, whole.best);
    }

    #[test]
    fn a_state_that_does_not_fit_the_settings_and_bounds_is_refused() {
        let mut ga = new_ga();
        for _ in 0..2 {
            let batch = ga.ask();
            ga.tell(sphere(&batch));
        }
        let good = ga.state();
        let restore = |state: GaState| {
            Ga::restore(
                new_ga().settings().clone(),
                new_ga().bounds().clone(),
                state,
            )
        };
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
