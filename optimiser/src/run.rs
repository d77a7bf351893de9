//! Running one study: sample the floor, resolve the FMU's variables, run the GA with the
//! evaluation pool plugged in, and score the FMU's start values (the passive design) and the
//! study's reference point beside the optimum found.

use crate::checkpoint::{self, Cache, Search, Snapshot, State};
use crate::constraint::total_violation;
use crate::engine::{Engine, Pool, ThreadEngine};
use crate::evaluate::{Evaluation, Outcome, Problem};
use crate::fmu::Fmu;
use crate::ga::nsga2::{self, Nsga2};
use crate::ga::{Algorithm, Bounds, Executor, Finished, Fitness, Ga, Progress, Record};
use crate::resolved::{FmuIdentity, ResolvedStudy};
use crate::results::{Bound, ConstraintValue, Hypervolume, OnBound, ON_BOUND};
pub use crate::results::{FmuInfo, Named, Point, StudyResult};
use crate::study::Study;
use std::collections::HashSet;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

/// Something in the study's input that cannot work (names the thing and what was expected).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct InputError(pub String);

/// Why a study produced no result.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    #[error(transparent)]
    Input(#[from] InputError),
    /// Every simulation failed: there is no optimum.
    #[error("{0}")]
    AllFailed(String),
}

/// How a study runs besides its settings: where the simulations run, and where its
/// checkpoints go.
pub struct Options {
    pub engine: Arc<dyn Engine>,
    /// The FMU's identity, sent with the study to engines that simulate elsewhere.
    pub identity: FmuIdentity,
    /// Echo what the FMU logs (in-process; worker processes get it from their launch).
    pub echo_log: bool,
    /// Where to write the study's state after every generation ([`checkpoint`]).
    pub checkpoint: Option<PathBuf>,
    /// A state to continue from (read from a checkpoint).
    pub resume: Option<State>,
}

/// Evaluations by candidate (bit pattern), so repeated candidates cost nothing.
struct Evaluator {
    pool: Box<dyn Pool>,
    /// The labels of an evaluation's metrics.
    labels: Vec<String>,
    cache: Cache,
    /// Designs simulated (each in every load case).
    simulations: usize,
    failures: usize,
    failure_examples: Vec<String>,
}

impl Evaluator {
    /// An evaluator on `pool`, with what a checkpoint's state had evaluated.
    fn new(pool: Box<dyn Pool>, labels: Vec<String>, resume: Option<&State>) -> Evaluator {
        Evaluator {
            pool,
            labels,
            cache: resume.map(|s| s.cache.clone()).unwrap_or_default(),
            simulations: resume.map_or(0, |s| s.simulations),
            failures: resume.map_or(0, |s| s.failures),
            failure_examples: resume
                .map(|s| s.failure_examples.clone())
                .unwrap_or_default(),
        }
    }

    /// The study's state for a checkpoint: the algorithm's, the loop's and the evaluations'.
    fn snapshot<'a>(&'a self, search: &'a Search, finished: bool) -> Snapshot<'a> {
        Snapshot {
            search,
            cache: &self.cache,
            simulations: self.simulations,
            failures: self.failures,
            failure_examples: &self.failure_examples,
            finished,
        }
    }

    /// The design at the FMU's start values (the passive design) and the study's reference
    /// point, each scored when it can be.
    fn passive_and_reference(
        &mut self,
        fmu: &Fmu,
        names: &[String],
        study: &Study,
    ) -> (Option<Point>, Option<Point>) {
        let md = &fmu.description;
        let starts: Option<Vec<f64>> = names
            .iter()
            .map(|n| md.variable(n).and_then(|v| v.start))
            .collect();
        let passive = starts.and_then(|x| self.point(names, study, &x));
        let reference = study
            .reference
            .as_ref()
            .filter(|r| r.params.len() == names.len())
            .and_then(|r| self.point(names, study, &r.params));
        (passive, reference)
    }

    fn outcomes(&mut self, batch: &[Vec<f64>]) -> Vec<Outcome> {
        let keys: Vec<Vec<u64>> = batch
            .iter()
            .map(|x| x.iter().map(|v| v.to_bits()).collect())
            .collect();
        let mut seen = HashSet::new();
        let todo: Vec<usize> = (0..batch.len())
            .filter(|&i| !self.cache.contains_key(&keys[i]) && seen.insert(&keys[i]))
            .collect();
        let xs: Vec<Vec<f64>> = todo.iter().map(|&i| batch[i].clone()).collect();
        let results = self.pool.evaluate(&xs);
        self.simulations += todo.len();
        for (&i, r) in todo.iter().zip(results) {
            if let Err(e) = &r {
                self.failures += 1;
                if self.failure_examples.len() < 5 {
                    let at: Vec<String> = batch[i].iter().map(|v| format!("{v}")).collect();
                    self.failure_examples
                        .push(format!("at ({}): {e}", at.join(", ")));
                }
            }
            self.cache.insert(keys[i].clone(), r);
        }
        keys.iter().map(|k| self.cache[k].clone()).collect()
    }

    fn point(&mut self, names: &[String], study: &Study, x: &[f64]) -> Option<Point> {
        let e: Evaluation = self.outcomes(&[x.to_vec()]).pop()?.ok()?;
        Some(point(names, study, &self.labels, x, &e))
    }
}

/// A candidate's fitness for the GA: its objective and total normalised violation.
fn fitness(study: &Study, r: &Outcome) -> Fitness {
    match r {
        Ok(e) => Fitness {
            objective: e.objective,
            violation: total_violation(&study.constraints, &e.constraints),
        },
        Err(_) => Fitness::FAILED,
    }
}

/// The evaluation `e` at `x` as a result's point.
fn point(names: &[String], study: &Study, labels: &[String], x: &[f64], e: &Evaluation) -> Point {
    let constraints: Vec<ConstraintValue> = study
        .constraints
        .iter()
        .zip(&e.constraints)
        .map(|(c, &value)| ConstraintValue {
            constraint: c.to_string(),
            value,
            limit: c.limit,
            margin: c.margin(value),
            satisfied: c.violation(value) == 0.0,
        })
        .collect();
    let violation = total_violation(&study.constraints, &e.constraints);
    Point {
        params: names
            .iter()
            .zip(x)
            .map(|(n, v)| Named {
                name: n.clone(),
                value: *v,
            })
            .collect(),
        objective: e.objective,
        terms: named(study.objective.term_labels(), &e.terms),
        metrics: named(labels.to_vec(), &e.metrics),
        objectives: if study.is_pareto() {
            named(
                study.objectives().iter().map(|o| o.to_string()).collect(),
                &e.objectives,
            )
        } else {
            vec![]
        },
        constraints,
        feasible: violation == 0.0,
        violation,
    }
}

/// The parameters of `x` that lie on their bounds (within [`ON_BOUND`] of the larger bound's
/// magnitude).
pub fn on_bounds(study: &Study, x: &Point) -> Vec<OnBound> {
    study
        .params
        .iter()
        .zip(&x.params)
        .filter_map(|(p, v)| {
            let tol = ON_BOUND * p.lo.abs().max(p.hi.abs());
            let (bound, limit) = if (v.value - p.lo).abs() <= tol {
                (Bound::Lower, p.lo)
            } else if (v.value - p.hi).abs() <= tol {
                (Bound::Upper, p.hi)
            } else {
                return None;
            };
            Some(OnBound {
                name: p.name.clone(),
                value: v.value,
                bound,
                limit,
            })
        })
        .collect()
}

/// The study's simulation on `fmu`: its floor sampled, its variables resolved.
pub fn problem(fmu: &Arc<Fmu>, study: &Study, echo_log: bool) -> Result<Problem, InputError> {
    crate::resolved::problem(study, fmu.clone(), echo_log).map_err(InputError)
}

/// The pool `options` give for `study`, and the study's simulation in this process.
fn pool(
    fmu: &Arc<Fmu>,
    study: &Study,
    options: &Options,
) -> Result<(Box<dyn Pool>, Arc<Problem>), InputError> {
    let problem = Arc::new(problem(fmu, study, options.echo_log)?);
    let resolved = ResolvedStudy::new(study, options.identity.clone());
    Ok((options.engine.pool(problem.clone(), &resolved), problem))
}

fn named(labels: Vec<String>, values: &[f64]) -> Vec<Named> {
    labels
        .into_iter()
        .zip(values)
        .map(|(name, &value)| Named { name, value })
        .collect()
}

/// Scores `designs` (each a value per optimised parameter, in the study's order) as the GA
/// scores its candidates, on the same engine, without a search: `--evaluate`. Each design's
/// point, or why its simulation failed, and the FMU's inputs as driven.
#[allow(clippy::type_complexity)]
pub fn evaluate_designs(
    fmu: Arc<Fmu>,
    study: &Study,
    options: Options,
    designs: &[Vec<f64>],
) -> Result<(Vec<crate::study::Binding>, Vec<Result<Point, String>>), InputError> {
    let (mut pool, problem) = pool(&fmu, study, &options)?;
    let inputs = problem.inputs.clone();
    let names: Vec<String> = study.params.iter().map(|p| p.name.clone()).collect();
    let labels = problem.metric_labels().to_vec();
    let scored = pool
        .evaluate(designs)
        .into_iter()
        .zip(designs)
        .map(|(r, x)| r.map(|e| point(&names, study, &labels, x, &e)))
        .collect();
    Ok((inputs, scored))
}

/// Runs `study` in process on `threads` threads, without checkpoints.
pub fn run_study(
    fmu: Arc<Fmu>,
    study: &Study,
    threads: usize,
    echo_log: bool,
    observe: impl FnMut(&Record),
) -> Result<StudyResult, InputError> {
    let options = Options {
        engine: Arc::new(ThreadEngine { threads }),
        identity: FmuIdentity::of(&fmu.path).map_err(InputError)?,
        echo_log,
        checkpoint: None,
        resume: None,
    };
    run_study_with(fmu, study, options, observe).map_err(|e| match e {
        StudyError::Input(e) => e,
        StudyError::AllFailed(m) => InputError(m),
    })
}

/// What a checkpoint of `study` on the FMU `identity` must match: the study's settings as
/// its results give them, the FMU's hash and a CSV floor's.
pub fn fingerprint(study: &Study, identity: &FmuIdentity) -> checkpoint::Fingerprint {
    checkpoint::Fingerprint {
        settings: serde_json::to_string(study).unwrap_or_default(),
        fmu_sha256: identity.sha256.clone(),
        floor_sha256: crate::resolved::floor_sha256(&study.simulation),
    }
}

/// Writes a study's checkpoints (when it has a path), synced at most every
/// [`checkpoint::SYNC_EVERY`] and at the end; a failure to write is warned of once.
struct Checkpointer<'a> {
    path: Option<&'a std::path::Path>,
    fingerprint: checkpoint::Fingerprint,
    study: &'a str,
    warned: bool,
    synced: Option<Instant>,
    writer: checkpoint::Writer,
}

impl Checkpointer<'_> {
    fn on(&self) -> bool {
        self.path.is_some()
    }

    fn save(&mut self, state: &Snapshot, last: bool) {
        let Some(path) = self.path else { return };
        let sync = last
            || self
                .synced
                .is_none_or(|t| t.elapsed() >= checkpoint::SYNC_EVERY);
        if sync {
            self.synced = Some(Instant::now());
        }
        if let Err(e) = self.writer.save(path, &self.fingerprint, state, sync) {
            if !std::mem::replace(&mut self.warned, true) {
                eprintln!(
                    "optimiser: warning: study {}: cannot write its checkpoint {}: {e}",
                    self.study,
                    path.display()
                );
            }
        }
    }
}

/// Runs `algorithm` (new, or restored with the loop's `progress`) on the one executor: its
/// candidates evaluated by `ev` and scored by `score`, its state checkpointed after every
/// generation (`search` makes the checkpoint's part of it), `observe` told each record.
/// Returns the finished run, its time in seconds (with the time before a resume) and the
/// evaluator.
#[allow(clippy::too_many_arguments)]
fn search<A: Algorithm>(
    study: &Study,
    algorithm: A,
    progress: Progress<A::Record>,
    ev: Evaluator,
    score: impl Fn(&Outcome) -> A::Score,
    ck: &mut Checkpointer,
    search: impl Fn(A::State, Progress<A::Record>) -> Search,
    mut observe: impl FnMut(&A::Record),
) -> Result<(Finished<A>, f64, Evaluator), InputError> {
    let start = Instant::now();
    let before = progress.elapsed;
    // The evaluator is used by the evaluations and read by the checkpoints between them.
    let ev = std::cell::RefCell::new(ev);
    let mut executor = Executor::new(algorithm)
        .resume(progress)
        .map_err(|e| InputError(format!("study {}: {e}", study.name)))?
        .observe(|_, p| observe(p.records.last().expect("a record per generation")));
    if ck.on() {
        executor = executor.checkpoint(|state, p| {
            let ev = ev.borrow();
            ck.save(&ev.snapshot(&search(state, p.clone()), false), false)
        });
    }
    let mut evaluate = |batch: &[Vec<f64>]| -> Vec<A::Score> {
        ev.borrow_mut().outcomes(batch).iter().map(&score).collect()
    };
    let Ok(finished) = executor.run(&mut evaluate) else {
        unreachable!("no stop flag: the command line ends a run by its signals")
    };
    Ok((
        finished,
        before + start.elapsed().as_secs_f64(),
        ev.into_inner(),
    ))
}

/// Runs `study` as `options` say: from
/// the start or from a checkpoint's state, writing its state after every generation.
pub fn run_study_with(
    fmu: Arc<Fmu>,
    study: &Study,
    options: Options,
    observe: impl FnMut(&Record),
) -> Result<StudyResult, StudyError> {
    let input = |e: &dyn std::fmt::Display| InputError(format!("study {}: {e}", study.name));
    let (pool, problem) = pool(&fmu, study, &options)?;
    let names: Vec<String> = study.params.iter().map(|p| p.name.clone()).collect();
    let inputs = problem.inputs.clone();
    let bounds = Bounds::new(
        study.params.iter().map(|p| p.lo).collect(),
        study.params.iter().map(|p| p.hi).collect(),
    )
    .map_err(|e| input(&e))?;
    let threads = options.engine.workers();
    let labels = problem.metric_labels().to_vec();
    let ev = Evaluator::new(pool, labels, options.resume.as_ref());
    let mut ck = Checkpointer {
        path: options.checkpoint.as_deref(),
        fingerprint: fingerprint(study, &options.identity),
        study: &study.name,
        warned: false,
        synced: None,
        writer: checkpoint::Writer::default(),
    };
    if study.is_pareto() {
        return pareto(
            fmu,
            study,
            threads,
            inputs,
            bounds,
            ev,
            options.resume.as_ref(),
            &mut ck,
            observe,
        );
    }
    let mut ga = Ga::new(study.ga.clone(), bounds, study.seed).map_err(|e| input(&e))?;
    let progress = match options.resume.map(|s| s.search) {
        Some(Search::Ga(state, progress)) => {
            ga.restore(state).map_err(|e| input(&e))?;
            progress
        }
        Some(Search::Nsga2(..)) => {
            return Err(input(&"the checkpoint is NSGA-II's, not a single-objective GA's").into())
        }
        None => Progress::default(),
    };
    let (finished, time, mut ev) = search(
        study,
        ga,
        progress,
        ev,
        |r| fitness(study, r),
        &mut ck,
        Search::Ga,
        observe,
    )?;
    let outcome = finished.outcome();
    let mut best = outcome.best.clone();
    let mut refinement = None;
    if study.refine {
        let first = ev.outcomes(std::slice::from_ref(&best)).pop();
        if let Some(Ok(e)) = first {
            let before = ev.simulations;
            let lo: Vec<f64> = study.params.iter().map(|p| p.lo).collect();
            let hi: Vec<f64> = study.params.iter().map(|p| p.hi).collect();
            // Infeasible and failed points count as +inf: the refinement stays feasible.
            let r =
                crate::refine::nelder_mead(&best, e.objective, &lo, &hi, 0.02, 1e-9, 400, |xs| {
                    ev.outcomes(xs)
                        .iter()
                        .map(|r| match r {
                            Ok(e) if total_violation(&study.constraints, &e.constraints) == 0.0 => {
                                e.objective
                            }
                            _ => f64::INFINITY,
                        })
                        .collect()
                });
            if r.value < e.objective {
                best = r.x.clone();
            }
            refinement = Some(crate::results::Refinement {
                from: outcome.best.clone(),
                from_objective: e.objective,
                objective: r.value.min(e.objective),
                iterations: r.iterations,
                simulations: (ev.simulations - before) * study.simulations().len(),
                converged: r.converged,
            });
        }
    }
    let optimum = ev
        .point(&names, study, &best)
        .ok_or_else(|| every_failed(study, &ev))?;
    let (passive, reference) = ev.passive_and_reference(&fmu, &names, study);
    let on_bounds = on_bounds(study, &optimum);
    let progress = Progress {
        elapsed: time,
        ..finished.progress
    };
    ck.save(
        &ev.snapshot(&Search::Ga(finished.algorithm.state(), progress), true),
        true,
    );
    Ok(StudyResult {
        study: study.clone(),
        fmu: FmuInfo::of(&fmu),
        threads,
        inputs,
        optimum,
        passive,
        reference,
        generations: outcome.generations,
        termination: outcome.termination,
        evaluations: outcome.evaluations,
        // A candidate is simulated once in each load case.
        simulations: ev.simulations * study.simulations().len(),
        failures: ev.failures,
        failure_examples: ev.failure_examples,
        time,
        on_bounds,
        peaks: vec![],
        comfort: vec![],
        records: outcome.records,
        front: vec![],
        hypervolume: None,
        pareto_records: vec![],
        refinement,
    })
}

fn every_failed(study: &Study, ev: &Evaluator) -> StudyError {
    StudyError::AllFailed(format!(
        "study {}: every evaluation failed ({} of {}); first: {}",
        study.name,
        ev.failures,
        ev.simulations,
        ev.failure_examples
            .first()
            .map(String::as_str)
            .unwrap_or("-")
    ))
}

/// The design of `front` nearest the ideal point, each objective scaled by its range on
/// the front.
fn compromise(front: &[nsga2::Member]) -> usize {
    let m = front[0].objectives.len();
    let range = |k: usize| {
        let lo = front
            .iter()
            .map(|f| f.objectives[k])
            .fold(f64::INFINITY, f64::min);
        let hi = front
            .iter()
            .map(|f| f.objectives[k])
            .fold(f64::NEG_INFINITY, f64::max);
        (lo, if hi > lo { hi - lo } else { 1.0 })
    };
    let ranges: Vec<(f64, f64)> = (0..m).map(range).collect();
    let distance = |f: &nsga2::Member| -> f64 {
        f.objectives
            .iter()
            .zip(&ranges)
            .map(|(v, (lo, span))| ((v - lo) / span).powi(2))
            .sum()
    };
    (0..front.len())
        .min_by(|&a, &b| {
            distance(&front[a])
                .total_cmp(&distance(&front[b]))
                .then(a.cmp(&b))
        })
        .unwrap_or(0)
}

/// A study of several objectives: NSGA-II's front, its compromise design as the optimum;
/// from the start or from a checkpoint's state, checkpointed after every generation.
#[allow(clippy::too_many_arguments)]
fn pareto(
    fmu: Arc<Fmu>,
    study: &Study,
    threads: usize,
    inputs: Vec<crate::study::Binding>,
    bounds: Bounds,
    ev: Evaluator,
    resume: Option<&State>,
    ck: &mut Checkpointer,
    mut observe: impl FnMut(&Record),
) -> Result<StudyResult, StudyError> {
    let input = |e: &dyn std::fmt::Display| InputError(format!("study {}: {e}", study.name));
    let names: Vec<String> = study.params.iter().map(|p| p.name.clone()).collect();
    let n_obj = study.objectives().len();
    let ops = study.nsga2.clone().unwrap_or_default();
    let reference = match &study.hv_reference {
        Some(r) => nsga2::Reference::Fixed(r.clone()),
        None => nsga2::Reference::FirstNadir,
    };
    let mut ga = Nsga2::new(
        study.ga.population,
        study.ga.generations,
        ops,
        bounds,
        study.seed,
    )
    .map_err(|e| input(&e))?
    .with_reference(reference);
    let progress = match resume.map(|s| s.search.clone()) {
        Some(Search::Nsga2(state, progress)) => {
            ga.restore(state).map_err(|e| input(&e))?;
            progress
        }
        Some(Search::Ga(..)) => {
            return Err(input(&"the checkpoint is a single-objective GA's, not NSGA-II's").into())
        }
        None => Progress::default(),
    };
    let score = |r: &Outcome| match r {
        Ok(e) => (
            e.objectives.clone(),
            total_violation(&study.constraints, &e.constraints),
        ),
        Err(_) => (vec![f64::INFINITY; n_obj], f64::INFINITY),
    };
    // The progress shows the hypervolume where a single objective shows the best.
    let observe = |r: &nsga2::Record| {
        observe(&Record {
            generation: r.generation,
            best: r.hypervolume,
            mean: f64::NAN,
            worst: f64::NAN,
            violation: 0.0,
            feasible: r.feasible,
            evaluations: r.evaluations,
            time: r.time,
        })
    };
    let (finished, time, mut ev) =
        search(study, ga, progress, ev, score, ck, Search::Nsga2, observe)?;
    let outcome = finished.outcome();
    let mut front = vec![];
    for m in &outcome.front {
        if let Some(p) = ev.point(&names, study, &m.x) {
            front.push(p);
        }
    }
    let optimum = match &outcome.least_violating {
        Some(m) => ev.point(&names, study, &m.x),
        None if !outcome.front.is_empty() => front.get(compromise(&outcome.front)).cloned(),
        None => None,
    }
    .ok_or_else(|| every_failed(study, &ev))?;
    let (passive, reference) = ev.passive_and_reference(&fmu, &names, study);
    let hypervolume = outcome.reference.clone().and_then(|r| {
        let members: Vec<&nsga2::Member> = outcome.front.iter().collect();
        let value = nsga2::hypervolume(&members, &r);
        value.is_finite().then_some(Hypervolume {
            reference: r,
            value,
        })
    });
    let on_bounds = on_bounds(study, &optimum);
    let progress = Progress {
        elapsed: time,
        ..finished.progress
    };
    ck.save(
        &ev.snapshot(&Search::Nsga2(finished.algorithm.state(), progress), true),
        true,
    );
    Ok(StudyResult {
        study: study.clone(),
        fmu: FmuInfo::of(&fmu),
        threads,
        inputs,
        optimum,
        passive,
        reference,
        generations: outcome.generations,
        termination: outcome.termination,
        evaluations: outcome.evaluations,
        // A candidate is simulated once in each load case.
        simulations: ev.simulations * study.simulations().len(),
        failures: ev.failures,
        failure_examples: ev.failure_examples,
        time,
        on_bounds,
        peaks: vec![],
        comfort: vec![],
        records: vec![],
        front,
        hypervolume,
        pareto_records: outcome.records,
        refinement: None,
    })
}
