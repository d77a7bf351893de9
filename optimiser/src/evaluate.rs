//! Evaluating candidates: one co-simulation per candidate ([`Problem::simulate`]) on a pool
//! of worker threads, each with its own FMU instance, reused across evaluations with
//! `fmi2Reset` (or made anew when reset fails). Results come back in candidate order, so
//! nothing depends on which worker ran what.

use crate::constraint::Constraint;
use crate::drive::{Binding, Drive};
use crate::excitation::{Floor, Signal};
use crate::expr::{Compiled, ExprError, Plan, Window};
use crate::fmu::{Causality, Fmu, FmuError, Instance, ModelDescription};
use crate::objective::Objective;
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;

/// One candidate's result.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    pub objective: f64,
    /// The signed, weighted contributions of the objective's top-level additive terms
    /// ([`Objective::term_labels`]); they add up to `objective`.
    pub terms: Vec<f64>,
    /// Each distinct metric call's raw value, the objective's first ([`Objective::metric_labels`]),
    /// then those only the further objectives and the constraints use ([`Problem::metric_labels`]).
    pub metrics: Vec<f64>,
    /// Every objective's value, the first one (`objective`) first.
    pub objectives: Vec<f64>,
    /// Each constraint's constrained value, in the study's order.
    pub constraints: Vec<f64>,
}

/// Why an evaluation failed (an FMI error status, a non-finite output...).
pub type Outcome = Result<Evaluation, String>;

/// Why a study cannot be simulated with an FMU.
#[derive(Debug, thiserror::Error)]
pub enum ProblemError {
    /// A name the FMU does not have as the kind of variable needed.
    #[error("{fmu}: {what}: {source}")]
    Name {
        fmu: String,
        what: String,
        #[source]
        source: Box<FmuError>,
    },
    /// The inputs do not fit the excitation.
    #[error("{0}")]
    Inputs(String),
    /// The objective cannot be resolved for this FMU, floor and window.
    #[error("objective: {0}")]
    Objective(#[from] ExprError),
}

/// The FMU's inputs as a study drives them, with their value references: its bindings, and
/// no other (an input left unbound keeps its start value). Checks that each is a Real input of the FMU and that a moving floor
/// drives at least one of them.
pub fn bindings(
    md: &ModelDescription,
    drive: &Drive,
    params: &[String],
    fmu: &str,
) -> Result<Vec<(Binding, u32)>, ProblemError> {
    drive.check(params).map_err(ProblemError::Inputs)?;
    let resolved = drive
        .inputs
        .iter()
        .cloned()
        .map(|b| match md.input(&b.input) {
            Ok(v) => Ok((b, v.vr)),
            Err(source) => Err(ProblemError::Name {
                fmu: fmu.into(),
                what: format!("--input {b}"),
                source: Box::new(source),
            }),
        })
        .collect::<Result<Vec<_>, _>>()?;
    if drive.floor && !resolved.iter().any(|(b, _)| b.signal.is_floor()) {
        let inputs: Vec<&str> = md
            .variables
            .iter()
            .filter(|v| v.is_real && v.causality == crate::fmu::Causality::Input)
            .map(|v| v.name.as_str())
            .collect();
        return Err(ProblemError::Inputs(format!(
            "{fmu}: the floor drives no input: no input of {} follows x, v or a (its Real \
             inputs: {}; an input is bound only by --input, a study file or the FMU's default \
             studies); bind one with --input NAME=x, or pass --excitation none",
            md.model_name,
            if inputs.is_empty() {
                "none".into()
            } else {
                inputs.join(", ")
            }
        )));
    }
    Ok(resolved)
}

/// One load case as a study gives it to [`Problem::with_cases`]: its floor, how it drives
/// the FMU, its window and its measured data.
pub struct CaseSetup {
    /// Empty for a study without cases.
    pub name: String,
    pub floor: Floor,
    pub drive: Drive,
    pub window: Window,
    pub data: Vec<crate::data::Data>,
}

/// One load case's simulation, resolved to value references.
struct CaseSim {
    name: String,
    inputs: Vec<Binding>,
    input_vrs: Vec<u32>,
    /// The order (1) of each input's derivative, for `fmi2SetRealInputDerivatives`.
    input_orders: Vec<i32>,
    /// The inputs' values at every communication point, one row of `input_vrs.len()` a
    /// point, and their slopes over every step likewise ([`Rows`]): the same for every
    /// candidate, so sampled once and handed to the FMU as slices.
    rows: Rows,
    /// Parameters held for the case, set before the optimised ones.
    set_vrs: Vec<u32>,
    set_values: Vec<f64>,
    outputs: Vec<u32>,
    output_names: Vec<String>,
    /// The metric calls the expressions take in this case, resolved.
    plan: Plan,
    floor: Arc<Floor>,
}

/// Everything the simulations of one candidate need (one per load case), resolved to value
/// references once.
pub struct Problem {
    pub fmu: Arc<Fmu>,
    pub params: Vec<u32>,
    /// The FMU's inputs as driven (in the first case): the study's bindings.
    pub inputs: Vec<Binding>,
    cases: Vec<CaseSim>,
    /// Every case's metric labels, case after case (`peak(a1)@heavy` when the cases are
    /// named).
    labels: Vec<String>,
    /// The objective compiled over every case's metrics.
    compiled: Compiled,
    /// The further objectives, then the constraints' expressions, compiled on the same plan.
    more: Vec<Compiled>,
    n_objectives: usize,
    pub objective: Objective,
    /// The first case's window and floor.
    pub window: Window,
    pub floor: Arc<Floor>,
    echo_log: bool,
}

impl Problem {
    /// Every name a study uses (its optimised parameters `params`, the inputs and held
    /// parameters of `drive`, the objectives' and constraints' outputs) resolved against the
    /// FMU, once; `objectives[0]` is the one a single-objective study minimises.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        fmu: Arc<Fmu>,
        params: &[String],
        objectives: &[Objective],
        constraints: &[Constraint],
        floor: Floor,
        drive: &Drive,
        window: Window,
        echo_log: bool,
    ) -> Result<Problem, ProblemError> {
        let case = CaseSetup {
            name: String::new(),
            floor,
            drive: drive.clone(),
            window,
            data: vec![],
        };
        Problem::with_cases(fmu, params, objectives, constraints, vec![case], echo_log)
    }

    /// As [`Problem::new`], for the load cases `cases` (one unnamed case: a study without
    /// cases), each simulated for every candidate.
    pub fn with_cases(
        fmu: Arc<Fmu>,
        params: &[String],
        objectives: &[Objective],
        constraints: &[Constraint],
        cases: Vec<CaseSetup>,
        echo_log: bool,
    ) -> Result<Problem, ProblemError> {
        let md = &fmu.description;
        let path = fmu.path.display().to_string();
        let name = |what: String| {
            let path = path.clone();
            move |source| ProblemError::Name {
                fmu: path,
                what,
                source: Box::new(source),
            }
        };
        let named = cases.iter().any(|c| !c.name.is_empty());
        let in_case = |c: &CaseSetup, e: ProblemError| match (named, e) {
            (false, e) => e,
            (true, ProblemError::Inputs(m)) => {
                ProblemError::Inputs(format!("case {}: {m}", c.name))
            }
            (true, ProblemError::Name { fmu, what, source }) => ProblemError::Name {
                fmu,
                what: format!("case {}: {what}", c.name),
                source,
            },
            (true, e) => e,
        };
        let params_vr = params
            .iter()
            .map(|p| {
                md.parameter(p)
                    .map(|v| v.vr)
                    .map_err(name(format!("--param {p}")))
            })
            .collect::<Result<_, _>>()?;
        // Outputs first, then calculated parameters, then the rest: the order in which an
        // unknown name's message lists them.
        let rank = |c: Causality| match c {
            Causality::Output => 0,
            Causality::CalculatedParameter => 1,
            _ => 2,
        };
        let mut observable: Vec<&crate::fmu::Variable> = md
            .variables
            .iter()
            .filter(|v| v.is_real && v.causality != Causality::Input)
            .collect();
        observable.sort_by_key(|v| rank(v.causality));
        let observable: Vec<String> = observable.iter().map(|v| v.name.clone()).collect();
        let exprs: Vec<&crate::expr::Expr> = objectives
            .iter()
            .map(|o| &o.expr)
            .chain(constraints.iter().map(|c| &c.expr))
            .collect();
        let inputs: Vec<crate::expr::plan::CaseInput> = cases
            .iter()
            .map(|c| crate::expr::plan::CaseInput {
                name: &c.name,
                observable: &observable,
                floor: &c.floor,
                window: c.window,
                data: &c.data,
            })
            .collect();
        let (plans, mut more) = crate::expr::plan::compile_cases(&exprs, &inputs, named)?;
        let compiled = more.remove(0);
        let window = inputs[0].window;
        drop(inputs);
        let mut labels = vec![];
        let mut sims = vec![];
        for (c, plan) in cases.into_iter().zip(plans) {
            let bound = bindings(md, &c.drive, params, &path).map_err(|e| in_case(&c, e))?;
            let set_values =
                crate::drive::resolve(&c.drive.set, &|n| md.variable(n).and_then(|v| v.start))
                    .map_err(|e| in_case(&c, ProblemError::Inputs(e)))?;
            let set_vrs = c
                .drive
                .set
                .iter()
                .zip(&set_values)
                .map(|(s, v)| {
                    md.parameter(&s.name)
                        .map(|p| p.vr)
                        .map_err(name(format!("--set {}={v}", s.name)))
                })
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| in_case(&c, e))?;
            let output_names = plan.outputs().to_vec();
            let outputs = output_names
                .iter()
                .map(|o| md.output(o).map(|v| v.vr).map_err(name("objective".into())))
                .collect::<Result<_, _>>()?;
            labels.extend(plan.labels().iter().map(|l| {
                if named {
                    format!("{l}@{}", c.name)
                } else {
                    l.clone()
                }
            }));
            let signals: Vec<Signal> = bound.iter().map(|(b, _)| b.signal).collect();
            sims.push(CaseSim {
                rows: Rows::new(&c.floor, &signals, md.can_interpolate_inputs),
                name: c.name,
                input_vrs: bound.iter().map(|(_, vr)| *vr).collect(),
                input_orders: vec![1; bound.len()],
                inputs: bound.into_iter().map(|(b, _)| b).collect(),
                set_vrs,
                set_values,
                outputs,
                output_names,
                plan,
                floor: Arc::new(c.floor),
            });
        }
        let first = &sims[0];
        Ok(Problem {
            fmu,
            params: params_vr,
            inputs: first.inputs.clone(),
            window,
            floor: first.floor.clone(),
            labels,
            compiled,
            more,
            n_objectives: objectives.len(),
            objective: objectives[0].clone(),
            cases: sims,
            echo_log,
        })
    }

    /// The objective at parameter values `x`: every case simulated in turn on `inst` (fresh
    /// or freshly reset; reset again between cases).
    pub fn simulate(&self, inst: &mut Instance, x: &[f64]) -> Outcome {
        let mut metrics = Vec::with_capacity(self.labels.len());
        for (i, case) in self.cases.iter().enumerate() {
            let named = |e: String| {
                if case.name.is_empty() {
                    e
                } else {
                    format!("case {}: {e}", case.name)
                }
            };
            if i > 0 {
                inst.reset().map_err(|e| named(e.to_string()))?;
            }
            let mut acc = case.plan.start();
            self.drive(case, inst, x, &case.outputs, &case.output_names, |y| {
                acc.push(y)
            })
            .map_err(named)?;
            metrics.extend(acc.metrics());
        }
        let objective = self.compiled.eval(&metrics);
        if !objective.is_finite() {
            let m: Vec<String> = self
                .labels
                .iter()
                .zip(&metrics)
                .map(|(l, v)| format!("{l} = {v}"))
                .collect();
            return Err(format!("the objective is {objective} ({})", m.join(", ")));
        }
        let mut objectives = vec![objective];
        let mut constraints = vec![];
        for (i, c) in self.more.iter().enumerate() {
            let v = c.eval(&metrics);
            let what = if i + 1 < self.n_objectives {
                objectives.push(v);
                "objective"
            } else {
                constraints.push(v);
                "constrained value"
            };
            if !v.is_finite() {
                return Err(format!("a {what} is {v}"));
            }
        }
        Ok(Evaluation {
            objective,
            terms: self.compiled.terms(&metrics),
            metrics,
            objectives,
            constraints,
        })
    }

    /// The labels of [`Evaluation::metrics`].
    pub fn metric_labels(&self) -> &[String] {
        &self.labels
    }

    /// Case `case`'s floor (from 0).
    pub fn case_floor(&self, case: usize) -> &Floor {
        &self.cases[case].floor
    }

    /// The load cases' names, in their order (one empty name without cases).
    pub fn case_names(&self) -> Vec<&str> {
        self.cases.iter().map(|c| c.name.as_str()).collect()
    }

    /// The time histories of `names` (every communication point from t = 0) at parameter
    /// values `x`, one column per name, in the first case.
    pub fn trace(
        &self,
        inst: &mut Instance,
        x: &[f64],
        names: &[String],
    ) -> Result<Vec<Vec<f64>>, String> {
        self.trace_case(0, inst, x, names)
    }

    /// As [`Problem::trace`], in case `case` (from 0).
    pub fn trace_case(
        &self,
        case: usize,
        inst: &mut Instance,
        x: &[f64],
        names: &[String],
    ) -> Result<Vec<Vec<f64>>, String> {
        let md = &self.fmu.description;
        let c = &self.cases[case];
        let vrs = names
            .iter()
            .map(|n| md.output(n).map(|v| v.vr))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| e.to_string())?;
        let mut columns = vec![Vec::with_capacity(c.floor.x.len()); names.len()];
        self.drive(c, inst, x, &vrs, names, |y| {
            for (col, v) in columns.iter_mut().zip(y) {
                col.push(*v);
            }
        })?;
        Ok(columns)
    }

    /// From 0 to the end of case `c`'s window at parameter values `x`: inputs set at every
    /// communication point (with their derivatives over the coming step when the FMU can
    /// interpolate), `outputs` read after initialisation and after every step and handed to
    /// `sample`. Fails on an FMI error or a non-finite output.
    fn drive(
        &self,
        c: &CaseSim,
        inst: &mut Instance,
        x: &[f64],
        outputs: &[u32],
        names: &[String],
        mut sample: impl FnMut(&[f64]),
    ) -> Result<(), String> {
        // A candidate comes from outside this process too (a worker's or a rank's message):
        // one of the wrong length is refused here, not by the importer's length assertion.
        if x.len() != self.params.len() {
            return Err(format!(
                "a candidate of {} values for {} parameters",
                x.len(),
                self.params.len()
            ));
        }
        let fail = |e: crate::fmu::CallError| e.to_string();
        let f = &*c.floor;
        let mut y = vec![0.0; outputs.len()];
        let driven = !c.input_vrs.is_empty();
        let interpolate = driven && self.fmu.description.can_interpolate_inputs;
        let stop = f.steps() as f64 * f.h;
        if !c.set_vrs.is_empty() {
            inst.set_real(&c.set_vrs, &c.set_values).map_err(fail)?;
        }
        inst.set_real(&self.params, x).map_err(fail)?;
        inst.setup_experiment(0.0, Some(stop)).map_err(fail)?;
        if driven {
            inst.set_real(&c.input_vrs, c.rows.values(0))
                .map_err(fail)?;
        }
        inst.enter_initialization_mode().map_err(fail)?;
        inst.exit_initialization_mode().map_err(fail)?;
        for k in 0..=f.steps() {
            if k > 0 {
                let t = (k - 1) as f64 * f.h;
                // First-order hold when the FMU can interpolate inputs: each input's slope
                // from this sample to the next (0 for a constant).
                if interpolate {
                    inst.set_input_derivatives(&c.input_vrs, &c.input_orders, c.rows.slopes(k - 1))
                        .map_err(fail)?;
                }
                inst.do_step(t, f.h).map_err(fail)?;
                if driven {
                    inst.set_real(&c.input_vrs, c.rows.values(k))
                        .map_err(fail)?;
                }
            }
            inst.get_real(outputs, &mut y).map_err(fail)?;
            // One test for all outputs, without a branch per value (`|v| <= f64::MAX` is
            // false for NaN and ±inf); the message only when one is not finite.
            if !y.iter().fold(true, |ok, v| ok & (v.abs() <= f64::MAX)) {
                let j = y.iter().position(|v| !v.is_finite()).unwrap_or(0);
                return Err(format!(
                    "{} = {} at t = {} s",
                    names[j],
                    y[j],
                    k as f64 * f.h
                ));
            }
            sample(&y);
        }
        inst.terminate().map_err(fail)
    }
}

/// A case's inputs as the FMU takes them: `values` holds row `k` (the inputs at
/// communication point `k`, in the order of the bindings) at `k n..(k + 1) n`, `slopes` the
/// slopes over step `k` likewise; the floor's own samples, copied, so the bits are the same.
#[derive(Debug)]
struct Rows {
    n: usize,
    values: Vec<f64>,
    slopes: Vec<f64>,
}

impl Rows {
    /// The slopes only for an FMU that takes input derivatives (`interpolate`).
    fn new(f: &Floor, signals: &[Signal], interpolate: bool) -> Rows {
        let n = signals.len();
        let rows = |points: usize, at: &dyn Fn(Signal, usize) -> f64| -> Vec<f64> {
            (0..points)
                .flat_map(|k| signals.iter().map(move |&s| at(s, k)))
                .collect()
        };
        Rows {
            n,
            values: rows(f.steps() + 1, &|s, k| f.value(s, k)),
            slopes: if interpolate {
                rows(f.steps(), &|s, k| f.slope(s, k))
            } else {
                vec![]
            },
        }
    }

    /// The inputs at communication point `k`.
    #[inline]
    fn values(&self, k: usize) -> &[f64] {
        &self.values[k * self.n..(k + 1) * self.n]
    }

    /// The inputs' slopes over step `k` (from `t_k` to `t_k+1`).
    #[inline]
    fn slopes(&self, k: usize) -> &[f64] {
        &self.slopes[k * self.n..(k + 1) * self.n]
    }
}

type Job = (usize, Vec<f64>);

/// Worker threads, each owning one FMU instance.
pub struct Pool {
    jobs: Option<Sender<Job>>,
    results: Arc<Results>,
    workers: Vec<JoinHandle<()>>,
}

/// The outcomes of the batch in progress, with how many are still to come. The workers
/// fill it and wake the caller once, when the last one is in: a wake for every outcome
/// (a channel's) costs a system call and a switch of thread, a few per cent of a
/// candidate's simulation.
#[derive(Default)]
struct Results {
    batch: Mutex<Batch>,
    done: Condvar,
}

#[derive(Default)]
struct Batch {
    outcomes: Vec<Option<Outcome>>,
    left: usize,
}

impl Results {
    fn lock(&self) -> std::sync::MutexGuard<'_, Batch> {
        // A worker's panic is caught around the whole job, so the lock is never poisoned
        // with a half-written batch.
        self.batch.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn post(&self, i: usize, outcome: Outcome) {
        let mut b = self.lock();
        if let Some(slot) = b.outcomes.get_mut(i) {
            *slot = Some(outcome);
            b.left -= 1;
            if b.left == 0 {
                self.done.notify_one();
            }
        }
    }
}

impl Pool {
    pub fn new(problem: Arc<Problem>, threads: usize) -> Pool {
        let (job_tx, job_rx) = channel::<Job>();
        let results = Arc::new(Results::default());
        let job_rx = Arc::new(Mutex::new(job_rx));
        let workers = (0..threads.max(1))
            .map(|w| {
                let (problem, jobs, results) = (problem.clone(), job_rx.clone(), results.clone());
                std::thread::Builder::new()
                    .name(format!("fmu-worker-{w}"))
                    .spawn(move || work(w, &problem, &jobs, &results))
                    .expect("spawn worker thread")
            })
            .collect();
        Pool {
            jobs: Some(job_tx),
            results,
            workers,
        }
    }

    /// Evaluates every candidate; outcomes in candidate order.
    pub fn evaluate(&mut self, batch: &[Vec<f64>]) -> Vec<Outcome> {
        if batch.is_empty() {
            return vec![];
        }
        *self.results.lock() = Batch {
            outcomes: vec![None; batch.len()],
            left: batch.len(),
        };
        let jobs = self.jobs.as_ref().expect("pool is open");
        for (i, x) in batch.iter().enumerate() {
            jobs.send((i, x.clone())).expect("workers are running");
        }
        let mut b = self.results.lock();
        while b.left > 0 {
            b = self.results.done.wait(b).unwrap_or_else(|e| e.into_inner());
        }
        std::mem::take(&mut b.outcomes)
            .into_iter()
            .map(|r| r.expect("one result per candidate"))
            .collect()
    }
}

impl Drop for Pool {
    fn drop(&mut self) {
        self.jobs.take();
        for w in self.workers.drain(..) {
            let _ = w.join();
        }
    }
}

fn work(w: usize, problem: &Problem, jobs: &Mutex<Receiver<Job>>, results: &Results) {
    let mut slot = Slot::default();
    let name = format!("worker{w}");
    loop {
        let job = match jobs.lock() {
            Ok(rx) => rx.recv(),
            Err(_) => return,
        };
        let Ok((i, x)) = job else { return };
        results.post(i, slot.simulate(&problem.fmu, problem, &x, &name));
    }
}

/// A worker's FMU instance, reused with `fmi2Reset` (made anew when that fails).
#[derive(Default)]
pub struct Slot<'a> {
    inst: Option<Instance<'a>>,
    used: bool,
}

impl<'a> Slot<'a> {
    /// `problem` simulated at `x` on this slot's instance (`name` is the instance's, if it
    /// has to be made). Never panics: a panic inside is the candidate's error.
    pub fn simulate(&mut self, fmu: &'a Fmu, problem: &Problem, x: &[f64], name: &str) -> Outcome {
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            if std::mem::replace(&mut self.used, true) {
                if let Some(i) = self.inst.as_mut() {
                    if i.reset().is_err() {
                        self.inst = None;
                    }
                }
            }
            let inst = match &mut self.inst {
                Some(inst) => inst,
                empty => empty
                    .insert(Instance::new(fmu, name, problem.echo_log).map_err(|e| e.to_string())?),
            };
            problem.simulate(inst, x)
        }))
        .unwrap_or_else(|_| Err("internal error during the simulation".into()))
    }
}
