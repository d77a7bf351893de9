//! The resolved configuration: flags, a study file and the FMU's own default studies merged
//! (flags win, then the study file, then the FMU's; [`super::preset`]), defaulted and checked
//! into a [`Config`] before any work starts. Nothing here opens the FMU's instances or runs a
//! simulation.

use super::flags::{held_in_file, Args, OneOrMany, StudyFile};
use super::preset;
use crate::constraint::Constraint;
use crate::engine::EngineKind;
use crate::excitation::Excitation;
use crate::expr::Window;
use crate::ga::Settings;
use crate::limits::{self, Limits};
use crate::objective::Objective;
use crate::paper;
use crate::run::InputError;
use crate::simulation::Simulation;
use crate::study::{whole_steps, Binding, ParamRange, Reference, Setting, Study};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Duration;

/// Default `--sim-timeout`, s.
pub const SIM_TIMEOUT: f64 = 60.0;

/// Everything a run needs, checked.
#[derive(Debug)]
pub struct Config {
    pub fmu: PathBuf,
    pub studies: Vec<Study>,
    pub threads: usize,
    pub out: PathBuf,
    pub report: Option<PathBuf>,
    pub report_grid: usize,
    pub save_histories: bool,
    /// Designs to score instead of searching (`--evaluate`), in the parameters' order.
    pub evaluate: Vec<Vec<f64>>,
    /// `--frequency-response` and `--resolution`.
    pub frequency_response: Option<Vec<crate::response::Pair>>,
    pub resolution: Option<f64>,
    pub progress: bool,
    pub fmu_log: bool,
    pub limits: Limits,
    /// Longest one simulation may take in a worker process; `None`: no limit.
    pub sim_timeout: Option<Duration>,
    /// Where the simulations run (`--engine`, `--in-process`).
    pub engine: EngineKind,
    /// `--mpi-send-fmu`: the FMU's bytes go to the MPI ranks.
    pub mpi_send_fmu: bool,
}

/// `--reference NAME=VALUE,...`: a value for each optimised parameter, put in their order.
fn given_reference(spec: &str, params: &[ParamRange]) -> Result<Reference, String> {
    let params = crate::design::parse("--reference", spec, params)?;
    Ok(Reference {
        label: "the given reference design".into(),
        params,
    })
}

fn input(msg: impl Into<String>) -> InputError {
    InputError(msg.into())
}

impl Config {
    pub fn from_args(args: Args) -> Result<Config, InputError> {
        let file = match &args.study {
            Some(path) => {
                let text = std::fs::read_to_string(path)
                    .map_err(|e| input(format!("study file {}: {e}", path.display())))?;
                toml::from_str::<StudyFile>(&text).map_err(|e| {
                    input(format!(
                        "study file {}: {}",
                        path.display(),
                        e.to_string().trim_end()
                    ))
                })?
            }
            None => StudyFile::default(),
        };
        let fmu = args.fmu.or(file.fmu.clone()).ok_or_else(|| {
            input("no FMU given: pass --fmu FILE (e.g. --fmu target/fmu/seat.fmu), or fmu = \"FILE\" in the study file")
        })?;
        let archive_limits = args.limits.limits().archive;
        // The FMU's own default studies, beneath the study file and the flags.
        let (mut file, default_inputs) = match preset::load(&fmu, &archive_limits).map_err(input)? {
            Some(p) => preset::beneath(file, p),
            None => (file, vec![]),
        };
        let default_inputs = default_inputs
            .iter()
            .map(|b| Binding::parse(b))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| input(format!("{}: {}: {e}", fmu.display(), preset::ENTRY)))?;
        let params = if !args.params.is_empty() {
            args.params
        } else {
            file.params.unwrap_or_default()
        };
        let objectives = if !args.objective.is_empty() {
            Some(args.objective)
        } else {
            file.objective.map(OneOrMany::into_vec)
        };
        // No study at all: say what the FMU offers one.
        let missing: Vec<&str> = [
            (params.is_empty(), "--param NAME=LO..HI (what to tune)"),
            (objectives.is_none(), "--objective EXPR (what to minimise)"),
        ]
        .into_iter()
        .filter_map(|(m, what)| m.then_some(what))
        .collect();
        if !missing.is_empty() {
            // An FMU that cannot be opened is refused for that, as it would be later.
            let offer = preset::offer(&fmu, &archive_limits)
                .map_err(|e| input(format!("{}: {e}{}", fmu.display(), limits::hint(&e))))?;
            return Err(input(format!(
                "{}: no study: the command line gives no {} and the FMU carries no default \
                 studies ({}); pass {}, or --study FILE.{}",
                fmu.display(),
                if missing.len() == 2 {
                    "--param or --objective"
                } else if params.is_empty() {
                    "--param"
                } else {
                    "--objective"
                },
                preset::ENTRY,
                missing.join(" and "),
                offer
            )));
        }
        let params = params
            .iter()
            .map(|p| ParamRange::parse(p))
            .collect::<Result<Vec<_>, _>>()
            .map_err(input)?;
        for (i, p) in params.iter().enumerate() {
            if params[..i].iter().any(|q| q.name == p.name) {
                return Err(input(format!("--param {} is given twice", p.name)));
            }
        }
        let excitations = if !args.excitation.is_empty() {
            args.excitation
        } else {
            file.excitation
                .map(OneOrMany::into_vec)
                .unwrap_or_else(|| vec!["none".into()])
        };
        let inputs = if !args.inputs.is_empty() {
            args.inputs
        } else {
            file.input.map(OneOrMany::into_vec).unwrap_or_default()
        };
        let inputs = inputs
            .iter()
            .map(|b| Binding::parse(b))
            .collect::<Result<Vec<_>, _>>()
            .map_err(input)?;
        let held = if !args.sets.is_empty() {
            args.sets
        } else {
            match file.set {
                Some(set) => held_in_file(set).map_err(|e| {
                    input(format!(
                        "study file {}: {e}",
                        args.study
                            .as_deref()
                            .unwrap_or(std::path::Path::new(""))
                            .display()
                    ))
                })?,
                None => vec![],
            }
        };
        let held = held
            .iter()
            .map(|s| Setting::parse(s))
            .collect::<Result<Vec<_>, _>>()
            .map_err(input)?;
        let objectives = objectives.unwrap_or_default();
        if objectives.is_empty() {
            return Err(input("objective = []: expected at least one objective"));
        }
        let mut objectives = objectives
            .iter()
            .map(|o| Objective::parse(o).map_err(|e| input(format!("--objective: {e}"))))
            .collect::<Result<Vec<_>, _>>()?;
        let objective = objectives.remove(0);
        let further_objectives = objectives;
        let constraints = if !args.constraints.is_empty() {
            args.constraints
        } else {
            file.constraint.map(OneOrMany::into_vec).unwrap_or_default()
        };
        let constraints = constraints
            .iter()
            .map(|c| Constraint::parse(c).map_err(|e| input(format!("--constraint: {e}"))))
            .collect::<Result<Vec<_>, _>>()?;
        let mut ops = file.nsga2.unwrap_or_default();
        let setf = |slot: &mut f64, v: Option<f64>| {
            if let Some(v) = v {
                *slot = v
            }
        };
        setf(&mut ops.crossover_eta, args.crossover_eta);
        setf(&mut ops.crossover_probability, args.crossover_probability);
        setf(&mut ops.mutation_eta, args.mutation_eta);
        if args.mutation_probability.is_some() {
            ops.mutation_probability = args.mutation_probability;
        }
        ops.validate().map_err(|e| input(format!("--{e}")))?;
        let n_objectives = 1 + further_objectives.len();
        let hv_reference = match args.hv_reference {
            Some(s) => Some(
                s.split(',')
                    .map(|v| v.trim().parse::<f64>().ok().filter(|x| x.is_finite()))
                    .collect::<Option<Vec<f64>>>()
                    .ok_or_else(|| {
                        input(format!(
                            "--hv-reference {s}: expected finite numbers separated by commas, one per objective"
                        ))
                    })?,
            ),
            None => file.hv_reference,
        };
        if let Some(r) = &hv_reference {
            if r.len() != n_objectives {
                return Err(input(format!(
                    "--hv-reference {r:?}: {} values for {n_objectives} objectives: expected one per objective",
                    r.len()
                )));
            }
        }
        if n_objectives > 1 && (ga_population_flag(&args.population, &file.ga) < 4) {
            return Err(input(
                "--population: NSGA-II needs at least 4 members; pass --population 4 or more",
            ));
        }
        let window_spec = args.window.or(file.window);
        let mut ga = file.ga.unwrap_or_default();
        let set = |slot: &mut usize, v: Option<usize>| {
            if let Some(v) = v {
                *slot = v
            }
        };
        set(&mut ga.population, args.population);
        set(&mut ga.generations, args.generations);
        set(&mut ga.elite, args.elite);
        set(&mut ga.stall_generations, args.stall_generations);
        let setf = |slot: &mut f64, v: Option<f64>| {
            if let Some(v) = v {
                *slot = v
            }
        };
        setf(&mut ga.crossover_fraction, args.crossover_fraction);
        setf(&mut ga.crossover_ratio, args.crossover_ratio);
        setf(&mut ga.mutation_rate, args.mutation_rate);
        setf(&mut ga.tolerance, args.tolerance);
        ga.validate().map_err(|e| input(format!("--{e}")))?;
        let stop_time = args.stop_time.or(file.stop_time);
        let step = args.step.or(file.step).unwrap_or(0.001);
        let seed = args.seed.or(file.seed).unwrap_or(1);
        let threads = args.threads.or(file.threads).unwrap_or_else(|| {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
        });
        if threads == 0 {
            return Err(input("--threads 0: expected at least 1"));
        }
        let data_files = if !args.data.is_empty() {
            args.data.clone()
        } else {
            file.data.take().map(|d| d.into_vec()).unwrap_or_default()
        };
        let data = data_files
            .iter()
            .map(|p| crate::data::Data::read(p))
            .collect::<Result<Vec<_>, _>>()
            .map_err(input)?;
        crate::data::check_names(&data).map_err(input)?;
        let case_specs = if !args.cases.is_empty() {
            args.cases
                .iter()
                .map(|c| crate::cases::CaseSpec::parse(c))
                .collect::<Result<Vec<_>, _>>()
                .map_err(input)?
        } else {
            file.case.take().unwrap_or_default()
        };
        let study_name = args.name.clone().or(file.name.take());
        if let Some(n) = &study_name {
            if n.is_empty() || n.contains(['/', '\\']) || n.starts_with('.') {
                return Err(input(format!(
                    "--name \"{n}\": expected a name for the result files, without '/' and not \
                     starting with '.'"
                )));
            }
        }
        let refine = args.refine || file.refine.unwrap_or(false);
        // As the flag gives them, else the study file's (its messages say so).
        let from_file = args.frequency_response.is_none() && file.frequency_response.is_some();
        let frequency_response = args.frequency_response.clone().or_else(|| {
            file.frequency_response
                .take()
                .map(|p| p.into_vec().join(","))
        });
        let resolution = args.resolution.or(file.resolution);
        let mut studies: Vec<Study> = vec![];
        for spec in &excitations {
            let excitation = Excitation::parse(spec).map_err(|e| input(e.to_string()))?;
            // A CSV floor's window is the file's, unless a stop time is given.
            let stop_time = match (stop_time, excitation.last_time()) {
                (Some(s), _) => s,
                (None, Some(last)) => {
                    if last > 0.0 && !whole_steps(last, step) {
                        return Err(input(format!(
                            "{spec}: the file ends at {last} s (its last time), which is not a \
                             whole number of --step {step} s: pass --stop-time (a multiple of \
                             the step, at most {last} s) or a --step that divides {last} s"
                        )));
                    }
                    last
                }
                // A system's default experiment, else 5 s.
                (None, None) => crate::fmu::is_ssp(&fmu)
                    .then(|| crate::fmu::system::default_stop_time(&fmu, &archive_limits))
                    .flatten()
                    .unwrap_or(5.0),
            };
            let base = excitation.study_name();
            let n = studies
                .iter()
                .filter(|s| s.name == base || s.name.starts_with(&format!("{base}-")))
                .count();
            let name = if n == 0 {
                base
            } else {
                format!("{base}-{}", n + 1)
            };
            let name = match &study_name {
                Some(given) if excitations.len() == 1 => given.clone(),
                Some(given) => format!("{given}-{name}"),
                None => name,
            };
            let window = match &window_spec {
                Some(w) => Window::parse(w, stop_time).map_err(input)?,
                None => Window {
                    from: 0.0,
                    to: stop_time,
                },
            };
            // The FMU's default bindings, for the inputs not bound otherwise, when there is
            // a floor to bind them to.
            let mut inputs = inputs.clone();
            if excitation != Excitation::None {
                for b in &default_inputs {
                    if !inputs.iter().any(|i| i.input == b.input) {
                        inputs.push(b.clone());
                    }
                }
            }
            let mut study = Study {
                name,
                simulation: Simulation {
                    excitation,
                    inputs,
                    set: held.clone(),
                    stop_time,
                    window,
                    data: data.clone(),
                },
                objective: objective.clone(),
                further_objectives: further_objectives.clone(),
                constraints: constraints.clone(),
                params: params.clone(),
                step,
                ga: ga.clone(),
                nsga2: (n_objectives > 1).then(|| ops.clone()),
                hv_reference: hv_reference.clone(),
                seed,
                reference: None,
                refine,
                cases: vec![],
            };
            crate::cases::apply(
                &mut study,
                &case_specs,
                window_spec.is_some(),
                &super::flags::held_in_file,
            )
            .map_err(input)?;
            study.reference = match &args.reference {
                Some(r) => Some(given_reference(r, &params).map_err(input)?),
                None => paper::reference(&study),
            };
            study.check_window().map_err(input)?;
            study.check_inputs().map_err(input)?;
            studies.push(study);
        }
        let out: PathBuf = args.out.or(file.out).unwrap_or_else(|| "results".into());
        let evaluate = args
            .evaluate
            .iter()
            .map(|d| crate::design::parse("--evaluate", d, &params))
            .collect::<Result<Vec<_>, _>>()
            .map_err(input)?;
        let report = if args.no_report || !evaluate.is_empty() {
            None
        } else {
            args.report.or_else(|| {
                studies
                    .iter()
                    .all(|s| paper::published(s).is_some())
                    .then(|| out.join("report"))
            })
        };
        let report_grid = args.report_grid.unwrap_or(41);
        if report_grid < 2 {
            return Err(input(format!(
                "--report-grid {report_grid}: expected at least 2 points per axis"
            )));
        }
        limits::check_counts(&studies, threads, report_grid).map_err(input)?;
        let sim_timeout = match args.sim_timeout.unwrap_or(SIM_TIMEOUT) {
            0.0 => None,
            t if t.is_finite() && t > 0.0 && t <= 1e9 => Some(Duration::from_secs_f64(t)),
            t => {
                return Err(input(format!(
                    "--sim-timeout {t}: expected a time in seconds, at most 1e9, or 0 for no limit"
                )))
            }
        };
        Ok(Config {
            sim_timeout,
            engine: if args.in_process {
                EngineKind::Threads
            } else {
                args.engine.unwrap_or(EngineKind::Processes)
            },
            fmu,
            studies,
            threads,
            out,
            report,
            report_grid,
            save_histories: args.save_histories,
            evaluate,
            frequency_response: frequency_response
                .as_deref()
                .map(crate::response::Pair::parse_list)
                .transpose()
                .map_err(|e| {
                    input(if from_file {
                        format!("study file: frequency_response: {e}")
                    } else {
                        e
                    })
                })?,
            resolution,
            progress: !args.no_progress && std::io::stderr().is_terminal(),
            fmu_log: args.fmu_log,
            limits: args.limits.limits(),
            mpi_send_fmu: args.mpi_send_fmu,
        })
    }
}

/// The population a run will use (flag, then study file, then the default).
fn ga_population_flag(flag: &Option<usize>, file: &Option<Settings>) -> usize {
    flag.or(file.as_ref().map(|g| g.population))
        .unwrap_or(Settings::default().population)
}
