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
use std::sync::{Arc, Mutex};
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

/// Everything one simulation needs, resolved to value references once.
pub struct Problem {
    pub fmu: Arc<Fmu>,
    pub params: Vec<u32>,
    /// The FMU's inputs as driven: the study's bindings.
    pub inputs: Vec<Binding>,
    input_vrs: Vec<u32>,
    input_signals: Vec<Signal>,
    /// The order (1) of each input's derivative, for `fmi2SetRealInputDerivatives`.
    input_orders: Vec<i32>,
    /// Parameters held for the study, set before the optimised ones.
    set_vrs: Vec<u32>,
    set_values: Vec<f64>,
    outputs: Vec<u32>,
    output_names: Vec<String>,
    /// The objective's metric calls, resolved, and the objective compiled over them.
    plan: Plan,
    compiled: Compiled,
    /// The further objectives, then the constraints' expressions, compiled on the same plan.
    more: Vec<Compiled>,
    n_objectives: usize,
    pub objective: Objective,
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
        let bound = bindings(md, drive, params, &path)?;
        let params = params
            .iter()
            .map(|p| {
                md.parameter(p)
                    .map(|v| v.vr)
                    .map_err(name(format!("--param {p}")))
            })
            .collect::<Result<_, _>>()?;
        let (set_vrs, set_values) = drive
            .set
            .iter()
            .map(|s| {
                md.parameter(&s.name)
                    .map(|v| (v.vr, s.value))
                    .map_err(name(format!("--set {}={}", s.name, s.value)))
            })
            .collect::<Result<Vec<_>, _>>()?
            .into_iter()
            .unzip();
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
        let (plan, mut more) = Plan::new(&exprs, &observable, &floor, window)?;
        let compiled = more.remove(0);
        let objective = objectives[0].clone();
        let output_names = plan.outputs().to_vec();
        let outputs = output_names
            .iter()
            .map(|o| md.output(o).map(|v| v.vr).map_err(name("objective".into())))
            .collect::<Result<_, _>>()?;
        Ok(Problem {
            fmu,
            params,
            input_vrs: bound.iter().map(|(_, vr)| *vr).collect(),
            input_signals: bound.iter().map(|(b, _)| b.signal).collect(),
            input_orders: vec![1; bound.len()],
            inputs: bound.into_iter().map(|(b, _)| b).collect(),
            set_vrs,
            set_values,
            outputs,
            output_names,
            plan,
            compiled,
            more,
            n_objectives: objectives.len(),
            objective,
            window,
            floor: Arc::new(floor),
            echo_log,
        })
    }

    /// The objective at parameter values `x`, on a fresh or freshly reset instance.
    pub fn simulate(&self, inst: &mut Instance, x: &[f64]) -> Outcome {
        let mut acc = self.plan.start();
        self.drive(inst, x, &self.outputs, &self.output_names, |y| acc.push(y))?;
        let metrics = acc.metrics();
        let objective = self.compiled.eval(&metrics);
        if !objective.is_finite() {
            let m: Vec<String> = self
                .plan
                .labels()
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
        self.plan.labels()
    }

    /// The time histories of `names` (every communication point from t = 0) at parameter
    /// values `x`, one column per name.
    pub fn trace(
        &self,
        inst: &mut Instance,
        x: &[f64],
        names: &[String],
    ) -> Result<Vec<Vec<f64>>, String> {
        let md = &self.fmu.description;
        let vrs = names
            .iter()
            .map(|n| md.output(n).map(|v| v.vr))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| e.to_string())?;
        let mut columns = vec![Vec::with_capacity(self.floor.x.len()); names.len()];
        self.drive(inst, x, &vrs, names, |y| {
            for (c, v) in columns.iter_mut().zip(y) {
                c.push(*v);
            }
        })?;
        Ok(columns)
    }

    /// From 0 to the end of the window at parameter values `x`: inputs set at every
    /// communication point (with their derivatives over the coming step when the FMU can
    /// interpolate), `outputs` read after initialisation and after every step and handed to
    /// `sample`. Fails on an FMI error or a non-finite output.
    fn drive(
        &self,
        inst: &mut Instance,
        x: &[f64],
        outputs: &[u32],
        names: &[String],
        mut sample: impl FnMut(&[f64]),
    ) -> Result<(), String> {
        let fail = |e: crate::fmu::CallError| e.to_string();
        let f = &*self.floor;
        let mut y = vec![0.0; outputs.len()];
        let mut u = vec![0.0; self.input_vrs.len()];
        let mut du = vec![0.0; self.input_vrs.len()];
        let driven = !u.is_empty();
        let interpolate = driven && self.fmu.description.can_interpolate_inputs;
        let stop = f.steps() as f64 * f.h;
        if !self.set_vrs.is_empty() {
            inst.set_real(&self.set_vrs, &self.set_values)
                .map_err(fail)?;
        }
        inst.set_real(&self.params, x).map_err(fail)?;
        inst.setup_experiment(0.0, Some(stop)).map_err(fail)?;
        let values = |u: &mut [f64], k: usize| {
            for (u, s) in u.iter_mut().zip(&self.input_signals) {
                *u = f.value(*s, k);
            }
        };
        if driven {
            values(&mut u, 0);
            inst.set_real(&self.input_vrs, &u).map_err(fail)?;
        }
        inst.enter_initialization_mode().map_err(fail)?;
        inst.exit_initialization_mode().map_err(fail)?;
        for k in 0..=f.steps() {
            if k > 0 {
                let t = (k - 1) as f64 * f.h;
                // First-order hold when the FMU can interpolate inputs: each input's slope
                // from this sample to the next (0 for a constant).
                if interpolate {
                    for (d, s) in du.iter_mut().zip(&self.input_signals) {
                        *d = f.slope(*s, k - 1);
                    }
                    inst.set_input_derivatives(&self.input_vrs, &self.input_orders, &du)
                        .map_err(fail)?;
                }
                inst.do_step(t, f.h).map_err(fail)?;
                if driven {
                    values(&mut u, k);
                    inst.set_real(&self.input_vrs, &u).map_err(fail)?;
                }
            }
            inst.get_real(outputs, &mut y).map_err(fail)?;
            if let Some(j) = y.iter().position(|v| !v.is_finite()) {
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

type Job = (usize, Vec<f64>);

/// Worker threads, each owning one FMU instance.
pub struct Pool {
    jobs: Option<Sender<Job>>,
    results: Receiver<(usize, Outcome)>,
    workers: Vec<JoinHandle<()>>,
}

impl Pool {
    pub fn new(problem: Arc<Problem>, threads: usize) -> Pool {
        let (job_tx, job_rx) = channel::<Job>();
        let (res_tx, results) = channel();
        let job_rx = Arc::new(Mutex::new(job_rx));
        let workers = (0..threads.max(1))
            .map(|w| {
                let (problem, jobs, results) = (problem.clone(), job_rx.clone(), res_tx.clone());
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
        let jobs = self.jobs.as_ref().expect("pool is open");
        for (i, x) in batch.iter().enumerate() {
            jobs.send((i, x.clone())).expect("workers are running");
        }
        let mut out: Vec<Option<Outcome>> = vec![None; batch.len()];
        for _ in 0..batch.len() {
            let (i, r) = self.results.recv().expect("a worker died");
            out[i] = Some(r);
        }
        out.into_iter()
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

fn work(
    w: usize,
    problem: &Problem,
    jobs: &Mutex<Receiver<Job>>,
    results: &Sender<(usize, Outcome)>,
) {
    let fmu = &*problem.fmu;
    let mut inst: Option<Instance> = None;
    let mut used = false;
    loop {
        let job = match jobs.lock() {
            Ok(rx) => rx.recv(),
            Err(_) => return,
        };
        let Ok((i, x)) = job else { return };
        if used {
            if let Some(current) = inst.as_mut() {
                if current.reset().is_err() {
                    inst = None;
                }
            }
        }
        if inst.is_none() {
            match Instance::new(fmu, &format!("worker{w}"), problem.echo_log) {
                Ok(new) => inst = Some(new),
                Err(e) => {
                    let _ = results.send((i, Err(e.to_string())));
                    continue;
                }
            }
        }
        used = true;
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            problem.simulate(inst.as_mut().unwrap(), &x)
        }))
        .unwrap_or_else(|_| Err("internal error during the simulation".into()));
        if results.send((i, outcome)).is_err() {
            return;
        }
    }
}
