//! The command line in two stages: raw flags (clap) and an optional study file (TOML) are
//! merged (flags win) into a validated [`Config`] before any work starts; then [`main`] runs it.

use crate::analysis;
use crate::atomic;
use crate::checkpoint;
use crate::constraint::Constraint;
use crate::excitation::Excitation;
use crate::expr::Window;
use crate::fmu::Fmu;
use crate::ga::Settings;
use crate::limits::{self, LimitArgs, Limits};
use crate::objective::{self, Objective};
use crate::paper;
use crate::report;
use crate::results::Analysis;
use crate::run::{self, run_study_with, InputError, StudyError};
use crate::study::{paper_params, whole_steps, Binding, ParamRange, Reference, Setting, Study};
use crate::worker::{self, Engine, Launch};
use clap::Parser;
use serde::Deserialize;
use std::ffi::OsString;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

/// Exit codes.
pub const EXIT_OK: u8 = 0;
/// Results could not be written.
pub const EXIT_FAILED: u8 = 1;
/// Bad input: flags, study file, FMU, names.
pub const EXIT_INPUT: u8 = 2;
/// Every simulation of a study failed (so it has no optimum); the other studies ran.
pub const EXIT_ALL_FAILED: u8 = 3;

/// Default `--sim-timeout`, s.
pub const SIM_TIMEOUT: f64 = 60.0;

const AFTER_HELP: &str = "Simulations run in worker processes (copies of this program): a \
worker that crashes, aborts or exits, or takes longer than --sim-timeout over one simulation, \
is killed and replaced, and the candidate it was on scores +inf, its reason in the results' \
failure_examples. After every generation each study's state is written to \
OUT/NAME.checkpoint.json; `optimiser --resume OUT` continues a run that was stopped.

Exit codes: 0 done; 1 results could not be written; 2 bad input (flags, study file, FMU, \
names); 3 every simulation of a study failed (the other studies' results are written).";
const ABOUT: &str = "Finds the parameter values of an FMI 2.0 Co-Simulation FMU that minimise a \
weighted comfort objective, with a genetic algorithm driving many FMU instances in parallel. \
With only --fmu seat.fmu it runs the paper's two studies (sinusoidal and step floor) on the \
seat's k_se, c_se and prints the optimum beside the passive seat and the paper's results.";

#[derive(Parser, Debug, Default)]
#[command(name = "optimiser", version, about = ABOUT, after_help = AFTER_HELP)]
pub struct Args {
    /// The FMI 2.0 Co-Simulation FMU to drive, e.g. seat.fmu.
    #[arg(long, value_name = "FILE")]
    pub fmu: Option<PathBuf>,
    /// A study file (TOML) holding any of these settings by the same names (with _ for -,
    /// GA settings under [ga]); flags given as well override it.
    #[arg(long, value_name = "FILE")]
    pub study: Option<PathBuf>,
    /// A parameter to optimise and its bounds; repeat for each.
    /// [default: k_se=5000..300000 and c_se=50..1000]
    #[arg(long = "param", value_name = "NAME=LO..HI")]
    pub params: Vec<String>,
    /// The floor motion, one study each: sine, hump (keys a, d, v), step (keys height,
    /// rise), e.g. step:rise=0.002; road:class=C,speed=20,seed=1 (an ISO 8608 random road,
    /// classes A-H, or gd=Gd(n0) in m³ instead of class; speed m/s, default 20; seed,
    /// default 1); csv:FILE with columns time, x_b[, v_b, a_b] (the study is named after the
    /// file and its window defaults to the file's length); none, for an FMU that needs no
    /// floor. Repeat for several studies. [default: the paper's two, sine and step]
    #[arg(long, value_name = "SPEC")]
    pub excitation: Vec<String>,
    /// Binds an FMU input to the floor: NAME=SIGNAL, SIGNAL x (displacement, m), v
    /// (velocity, m/s), a (acceleration, m/s²) or a number (held constant), e.g. z_r=x.
    /// Repeat for each. An input left unbound keeps its start value. With
    /// canInterpolateInputs each bound input also gets its slope over every step.
    /// [default: x_b=x and v_b=v, for each of them the FMU has]
    #[arg(long = "input", value_name = "NAME=SIGNAL")]
    pub inputs: Vec<String>,
    /// Holds a parameter (tunable or fixed) at a value for the study, set before
    /// initialisation, e.g. m1=80; repeat for each. It cannot also be a --param. The results
    /// record it.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub sets: Vec<String>,
    /// The objective to minimise: an expression of numbers, + - * / ^, parentheses, min(..),
    /// max(..), abs(..) and metrics of signals: peak (max |y|), rms, vdv ((∫y⁴dt)^¼), mtvv
    /// (largest 1 s running rms), crest (peak/rms), seat (SEAT %, 100·rms(wk(y))/rms(wk(exc.a))).
    /// A signal is an FMU output or calculated parameter, exc.x, exc.v, exc.a (the floor's
    /// displacement, velocity, acceleration), or one weighted by ISO 2631-1: wk(y), wd(y),
    /// wf(y). A metric takes its own window with from=T, to=T (s), e.g.
    /// "rms(wk(a1), from=0.5) + 10*peak(ssws)".
    /// [default: 1.5*peak(a1) + 1.0*peak(ssws) + 1.1*peak(a_se)]
    /// Give it several times for several objectives: the study then looks for their Pareto
    /// front with NSGA-II and writes OUT/NAME-pareto.csv.
    #[arg(long, value_name = "EXPR")]
    pub objective: Vec<String>,
    /// A constraint every design must satisfy: "EXPR <= VALUE" or "EXPR >= VALUE", EXPR as
    /// in --objective, e.g. "peak(ssws) <= 0.04" or "peak(sag) <= 0.05" (sag is a calculated
    /// parameter: its peak is its value). Repeat for each. Designs are ranked by Deb's
    /// feasibility rules: feasible before infeasible, infeasible by their total violation
    /// (each constraint's excess over its limit divided by |VALUE|, or by 1 when VALUE is 0).
    #[arg(long = "constraint", value_name = "\"EXPR <= VALUE\"")]
    pub constraints: Vec<String>,
    /// A design scored beside the passive one and the optimum (console, JSON, report): a
    /// value for every --param, in any order, e.g. "seat.k_se=5000,seat.c_se=269.3", say a
    /// design found by another study. [default: the paper's GA optimum for the paper's
    /// studies, none otherwise]
    #[arg(long, value_name = "NAME=VALUE,...")]
    pub reference: Option<String>,
    /// NSGA-II: distribution index of simulated binary crossover. [default: 15]
    #[arg(long, value_name = "ETA")]
    pub crossover_eta: Option<f64>,
    /// NSGA-II: probability that two parents are crossed. [default: 0.9]
    #[arg(long, value_name = "P")]
    pub crossover_probability: Option<f64>,
    /// NSGA-II: distribution index of polynomial mutation. [default: 20]
    #[arg(long, value_name = "ETA")]
    pub mutation_eta: Option<f64>,
    /// NSGA-II: per-variable probability of polynomial mutation. [default: 1/(number of
    /// parameters)]
    #[arg(long, value_name = "P")]
    pub mutation_probability: Option<f64>,
    /// NSGA-II: the hypervolume's reference point, one value per objective, e.g. 1.1,0.1.
    /// [default: the nadir of the first feasible front found, moved out by 10 % of its
    /// magnitude (× 1.1 for positive objectives)]
    #[arg(long, value_name = "V1,V2", allow_hyphen_values = true)]
    pub hv_reference: Option<String>,
    /// The window of every metric, s: FROM..TO, FROM.. or ..TO (a metric's from=, to= replace
    /// either end), e.g. 0.5.. to leave out the start-up transient. [default: the whole run]
    #[arg(long, value_name = "FROM..TO", allow_hyphen_values = true)]
    pub window: Option<String>,
    /// End of the simulated window, s (it starts at 0). [default: 5, or a CSV floor's last
    /// time, which must then be a whole number of steps]
    #[arg(long, value_name = "S")]
    pub stop_time: Option<f64>,
    /// Communication step, s. [default: 0.001]
    #[arg(long, value_name = "S")]
    pub step: Option<f64>,
    /// Seed of the GA's random numbers; the same seed gives the same result on any number of
    /// workers. [default: 1]
    #[arg(long)]
    pub seed: Option<u64>,
    /// Workers, each with its own FMU instance: processes (threads with --in-process).
    /// [default: the machine's cores]
    #[arg(long)]
    pub threads: Option<usize>,
    /// GA population size. [default: 50]
    #[arg(long)]
    pub population: Option<usize>,
    /// GA generation limit. [default: 100]
    #[arg(long)]
    pub generations: Option<usize>,
    /// Best individuals kept unchanged each generation. [default: 5]
    #[arg(long)]
    pub elite: Option<usize>,
    /// Share of the other children made by heuristic crossover, the rest by uniform
    /// mutation. [default: 0.8]
    #[arg(long)]
    pub crossover_fraction: Option<f64>,
    /// Heuristic crossover ratio: how far past the better parent the child lies. [default: 1.2]
    #[arg(long)]
    pub crossover_ratio: Option<f64>,
    /// Per-gene probability of a uniform redraw in mutation. [default: 0.01]
    #[arg(long)]
    pub mutation_rate: Option<f64>,
    /// Stall window: stop when the best objective improved by no more than --tolerance
    /// (relative) over this many generations. [default: 50]
    #[arg(long)]
    pub stall_generations: Option<usize>,
    /// Stall tolerance. [default: 1e-15]
    #[arg(long)]
    pub tolerance: Option<f64>,
    /// Folder for each study's NAME.json and NAME-generations.csv. [default: results]
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Folder for the report (report.md, figures as SVG and PNG). [default: OUT/report when
    /// the studies are the paper's, none otherwise]
    #[arg(long, value_name = "DIR")]
    pub report: Option<PathBuf>,
    /// No report, even for the paper's studies.
    #[arg(long, conflicts_with = "report")]
    pub no_report: bool,
    /// Points per axis of the report's objective map, computed with the FMU. [default: 41]
    #[arg(long, value_name = "N")]
    pub report_grid: Option<usize>,
    /// Also write OUT/NAME-histories.csv: the time histories of the passive design and the
    /// optimum, every traced output at every communication point.
    #[arg(long)]
    pub save_histories: bool,
    /// Score a design instead of searching: a value for each --param, e.g.
    /// k_se=5000,c_se=50; repeat for several. Each study prints every design's objective,
    /// terms, metrics and constraints and writes them to OUT/NAME-evaluation.json.
    #[arg(long, value_name = "NAME=VALUE,...", conflicts_with = "report")]
    pub evaluate: Vec<String>,
    /// No progress bar (it is shown only when stderr is a terminal anyway).
    #[arg(long)]
    pub no_progress: bool,
    /// Echo what the FMU logs to stderr.
    #[arg(long)]
    pub fmu_log: bool,
    #[command(flatten)]
    pub limits: LimitArgs,
    /// Longest one simulation may take, s: a worker that takes longer is killed and its
    /// candidate scores +inf ("no answer within S s"); 0: no limit. The default is
    /// thousands of times what a simulation of a sane window takes (seat.fmu: 0.5 ms for 5 s
    /// at 1 ms), yet a hung FMU stalls the study for a minute at most. [default: 60]
    #[arg(long, value_name = "S")]
    pub sim_timeout: Option<f64>,
    /// Simulate on threads of this process instead of worker processes: no protection, so
    /// an FMU that crashes ends the run and one that hangs is not timed out.
    #[arg(long)]
    pub in_process: bool,
    /// Continue the run whose results are in DIR, with the command line it was started
    /// with (DIR/run.json): each unfinished study goes on from its last complete generation
    /// and ends exactly as it would have; finished studies are not run again. Takes no
    /// other flag.
    #[arg(long, value_name = "DIR", exclusive = true)]
    pub resume: Option<PathBuf>,
    /// Measured data: a CSV with a time column (s) and named signals (units in a second
    /// line or as NAME [UNIT] headers), each read in expressions as data.NAME (FILE.NAME
    /// with several files, FILE the file's stem), linear between the rows, e.g.
    /// --objective "rms(a1 - data.a1)". Repeat for several files.
    #[arg(long = "data", value_name = "FILE")]
    pub data: Vec<PathBuf>,
    /// A load case: "NAME: KEY VALUE; KEY VALUE...", KEY set, excitation, input, stop_time,
    /// window or data as for the study (a key left out is the study's; set adds to the
    /// study's), e.g. "heavy: set m1=7.2, m7=36; stop_time 10". Every candidate is
    /// simulated in every case; expressions name a case's metric rms(a1)@heavy or take
    /// max_case(..), mean_case(..); a constraint without a case holds in every case.
    /// Repeat for each; they replace the study file's [[case]] tables.
    #[arg(long = "case", value_name = "\"NAME: KEY VALUE; ...\"")]
    pub cases: Vec<String>,
    /// After the GA, refine its optimum by the Nelder–Mead simplex method (within the
    /// bounds, feasible points only), for a smooth objective such as a fit to measured data;
    /// the results give where it started and what it gained. Single-objective studies.
    #[arg(long)]
    pub refine: bool,
    /// The study's name, which its result files follow (NAME.json...). [default: the
    /// excitation's, e.g. sine, road-C, or a CSV floor's stem]
    #[arg(long, value_name = "NAME")]
    pub name: Option<String>,
    /// Serve as a worker process (the protocol on stdin and stdout).
    #[arg(long, hide = true, exclusive = true)]
    pub worker: bool,
}

/// A study file: the flags' settings, by name.
#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
pub struct StudyFile {
    pub fmu: Option<PathBuf>,
    pub params: Option<Vec<String>>,
    pub excitation: Option<OneOrMany>,
    /// `input = ["z_r=x", "dz_r=v"]`.
    pub input: Option<OneOrMany>,
    /// `set = { m1 = 80 }` or `set = ["m1=80"]`.
    pub set: Option<toml::Value>,
    /// One objective, or a list of several (NSGA-II).
    pub objective: Option<OneOrMany>,
    /// `constraint = ["peak(ssws) <= 0.04", ...]`.
    pub constraint: Option<OneOrMany>,
    /// NSGA-II's operators: crossover_eta, crossover_probability, mutation_eta,
    /// mutation_probability.
    pub nsga2: Option<crate::ga::nsga2::Operators>,
    pub hv_reference: Option<Vec<f64>>,
    pub window: Option<String>,
    pub stop_time: Option<f64>,
    pub step: Option<f64>,
    pub seed: Option<u64>,
    pub threads: Option<usize>,
    pub out: Option<PathBuf>,
    pub ga: Option<Settings>,
    pub name: Option<String>,
    pub refine: Option<bool>,
    /// `data = "meas.csv"` or a list.
    pub data: Option<crate::cases::OneOrMany>,
    /// `[[case]]` tables.
    pub case: Option<Vec<crate::cases::CaseSpec>>,
}

#[derive(Deserialize, Debug)]
#[serde(untagged)]
pub enum OneOrMany {
    One(String),
    Many(Vec<String>),
}

impl OneOrMany {
    fn into_vec(self) -> Vec<String> {
        match self {
            OneOrMany::One(s) => vec![s],
            OneOrMany::Many(v) => v,
        }
    }
}

/// Held parameters in a study file, `set = { m1 = 80 }` or `set = ["m1=80"]`, as
/// `NAME=VALUE` strings.
fn held_in_file(set: toml::Value) -> Result<Vec<String>, String> {
    let bad =
        |what: String| format!("set: {what}; expected set = {{ m1 = 80 }} or set = [\"m1=80\"]");
    match set {
        toml::Value::Table(t) => t
            .into_iter()
            .map(|(k, v)| match v {
                toml::Value::Float(x) => Ok(format!("{k}={x}")),
                toml::Value::Integer(i) => Ok(format!("{k}={i}")),
                toml::Value::String(e) => Ok(format!("{k}={e}")),
                other => Err(bad(format!(
                    "{k} = {other} is neither a number nor an expression of parameters in quotes"
                ))),
            })
            .collect(),
        toml::Value::Array(a) => a
            .into_iter()
            .map(|v| match v {
                toml::Value::String(s) => Ok(s),
                other => Err(bad(format!("{other} is not a \"NAME=VALUE\" string"))),
            })
            .collect(),
        other => Err(bad(format!("{other} is neither a table nor a list"))),
    }
}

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
    pub progress: bool,
    pub fmu_log: bool,
    pub limits: Limits,
    /// Longest one simulation may take in a worker process; `None`: no limit.
    pub sim_timeout: Option<Duration>,
    /// Simulations in worker processes (else on threads of this process).
    pub isolated: bool,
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
        let fmu = args.fmu.or(file.fmu).ok_or_else(|| {
            input("no FMU given: pass --fmu FILE (e.g. --fmu target/fmu/seat.fmu), or fmu = \"FILE\" in the study file")
        })?;
        let params = if !args.params.is_empty() {
            args.params
        } else {
            file.params.unwrap_or_default()
        };
        let params = if params.is_empty() {
            paper_params()
        } else {
            params
                .iter()
                .map(|p| ParamRange::parse(p))
                .collect::<Result<Vec<_>, _>>()
                .map_err(input)?
        };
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
                .unwrap_or_else(|| vec!["sine".into(), "step".into()])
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
        let objectives = if !args.objective.is_empty() {
            args.objective
        } else {
            file.objective
                .map(OneOrMany::into_vec)
                .unwrap_or_else(|| vec![objective::PAPER.into()])
        };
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
        let archive_limits = args.limits.limits().archive;
        let data_files = if !args.data.is_empty() {
            args.data.clone()
        } else {
            file.data.clone().map(|d| d.into_vec()).unwrap_or_default()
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
            file.case.clone().unwrap_or_default()
        };
        let study_name = args.name.clone().or(file.name.clone());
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
            let mut study = Study {
                name,
                excitation,
                objective: objective.clone(),
                further_objectives: further_objectives.clone(),
                constraints: constraints.clone(),
                params: params.clone(),
                inputs: inputs.clone(),
                set: held.clone(),
                stop_time,
                step,
                window,
                ga: ga.clone(),
                nsga2: (n_objectives > 1).then(|| ops.clone()),
                hv_reference: hv_reference.clone(),
                seed,
                reference: None,
                data: data.clone(),
                refine: args.refine || file.refine.unwrap_or(false),
                cases: vec![],
            };
            crate::cases::apply(
                &mut study,
                &case_specs,
                window_spec.is_some(),
                &held_in_file,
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
            isolated: !args.in_process,
            fmu,
            studies,
            threads,
            out,
            report,
            report_grid,
            save_histories: args.save_histories,
            evaluate,
            progress: !args.no_progress && std::io::stderr().is_terminal(),
            fmu_log: args.fmu_log,
            limits: args.limits.limits(),
        })
    }
}

/// The population a run will use (flag, then study file, then the default).
fn ga_population_flag(flag: &Option<usize>, file: &Option<Settings>) -> usize {
    flag.or(file.as_ref().map(|g| g.population))
        .unwrap_or(Settings::default().population)
}

/// The command line, quoted for a POSIX shell, so it can be run again as it is.
fn command_line(args: &[OsString]) -> String {
    let program = std::env::args_os()
        .next()
        .unwrap_or_else(|| "optimiser".into());
    let all: Vec<String> = std::iter::once(&program)
        .chain(args)
        .map(|a| a.to_string_lossy().into_owned())
        .collect();
    shell_words::join(all)
}

/// The run's command line: this process's, or with `--resume DIR` the one DIR's run was
/// started with (then the process moves to that run's folder, so its relative paths hold).
/// Returns the parsed flags, the run, and the folder being resumed.
fn the_run(args: Args) -> Result<(Args, checkpoint::Run, Option<PathBuf>), String> {
    use clap::Parser;
    let Some(dir) = args.resume else {
        let run = checkpoint::Run {
            cwd: std::env::current_dir()
                .map_err(|e| format!("cannot tell the current folder: {e}"))?,
            args: std::env::args_os().skip(1).collect(),
        };
        return Ok((args, run, None));
    };
    let dir = std::path::absolute(&dir).unwrap_or(dir);
    let run = checkpoint::load_run(&dir).map_err(|e| {
        format!(
            "--resume {}: {e}; expected the --out folder of an earlier run",
            dir.display()
        )
    })?;
    std::env::set_current_dir(&run.cwd).map_err(|e| {
        format!(
            "--resume {}: cannot enter the run's folder {}: {e}",
            dir.display(),
            run.cwd.display()
        )
    })?;
    let argv = std::iter::once(OsString::from("optimiser")).chain(run.args.iter().cloned());
    let parsed = Args::try_parse_from(argv).map_err(|e| {
        format!(
            "--resume {}: its command line no longer parses: {}",
            dir.display(),
            e.to_string().trim_end()
        )
    })?;
    Ok((parsed, run, Some(dir)))
}

/// Runs every study. Each study's results (stdout, JSON, CSV) are written as soon as its GA
/// ends; the objective map and the report come after them. Returns the exit code.
pub fn main(args: Args) -> u8 {
    if args.worker {
        return worker::serve();
    }
    if let Err(e) = crate::signals::install() {
        eprintln!("optimiser: warning: a signal will leave temporary folders: {e}");
    }
    let swept = crate::scratch::sweep(crate::fmu::SCRATCH_PREFIX);
    if swept > 0 {
        eprintln!("optimiser: removed {swept} unpacked FMU folder(s) left by killed runs");
    }
    let (args, run, resumed) = match the_run(args) {
        Ok(r) => r,
        Err(e) => return fail(EXIT_INPUT, &e),
    };
    let mut config = match Config::from_args(args) {
        Ok(c) => c,
        Err(e) => return fail(EXIT_INPUT, &e.0),
    };
    if let Some(dir) = &resumed {
        // The folder may have moved since; it is where the run's files are.
        config.out = dir.clone();
    }
    // Before any simulation: a study must not be lost for want of a place to put it.
    for (dir, flag) in [
        (Some(&config.out), "--out"),
        (config.report.as_ref(), "--report"),
    ] {
        if let Some(dir) = dir {
            if let Err(e) = atomic::check_writable(dir) {
                return fail(
                    EXIT_INPUT,
                    &format!(
                        "cannot write in the output folder {}: {e}; pass {flag} DIR naming a writable folder",
                        dir.display()
                    ),
                );
            }
        }
    }
    let fmu = match Fmu::open_with(&config.fmu, &config.limits.archive) {
        Ok(f) => Arc::new(f),
        Err(e) => {
            let hint = limits::hint(&e);
            return fail(EXIT_INPUT, &format!("{}: {e}{hint}", config.fmu.display()));
        }
    };
    for s in &config.studies {
        for w in crate::cases::data_warnings(s, &fmu.description) {
            eprintln!("optimiser: warning: study {}: {w}", s.name);
        }
    }
    if let Err(e) = limits::check_memory(
        &config.studies,
        &fmu.description,
        config.report.as_ref().map(|_| config.report_grid),
        config.limits.max_memory,
    ) {
        return fail(EXIT_INPUT, &e);
    }
    if resumed.is_none() {
        // A new run: its command line for --resume, and no checkpoint of an earlier run.
        if let Err(e) = checkpoint::save_run(&config.out, &run) {
            return fail(
                EXIT_FAILED,
                &format!(
                    "cannot write {}: {e}",
                    checkpoint::run_path(&config.out).display()
                ),
            );
        }
        for s in &config.studies {
            let _ = std::fs::remove_file(checkpoint::path(&config.out, &s.name));
        }
    }
    let engine = if config.isolated {
        match Launch::this_process(run.args.clone(), config.fmu_log, config.sim_timeout) {
            Ok(launch) => Engine::Isolated {
                launch,
                workers: config.threads,
            },
            Err(e) => return fail(EXIT_FAILED, &format!("cannot start worker processes: {e}")),
        }
    } else {
        Engine::InProcess {
            threads: config.threads,
        }
    };
    let command = command_line(&run.args);
    let mut code = EXIT_OK;
    let mut done = vec![];
    for (index, study) in config.studies.iter().enumerate() {
        let ck = checkpoint::path(&config.out, &study.name);
        let state = if resumed.is_some() {
            match checkpoint::load(&ck, &run::settings(study)) {
                Ok(s) => s,
                Err(e) => return fail(EXIT_INPUT, &format!("--resume: {e}")),
            }
        } else {
            None
        };
        let written = |suffix: &str| config.out.join(format!("{}{suffix}", study.name)).is_file();
        let finished = state.as_ref().is_some_and(|s| s.finished)
            && written(".json")
            && written("-generations.csv");
        if finished {
            eprintln!(
                "optimiser: study {}: finished before, not run again",
                study.name
            );
            if config.report.is_none() {
                continue;
            }
        }
        if !config.evaluate.is_empty() {
            let options = run::Options {
                engine: engine.clone(),
                echo_log: config.fmu_log,
                checkpoint: None,
                resume: None,
            };
            match evaluate(&fmu, study, index, options, &config) {
                EXIT_OK => {}
                EXIT_ALL_FAILED => code = EXIT_ALL_FAILED,
                failed => return failed,
            }
            continue;
        }
        let bar = progress_bar(&config, study);
        let options = run::Options {
            engine: engine.clone(),
            echo_log: config.fmu_log,
            checkpoint: Some(ck),
            resume: state,
        };
        let result = run_study_with(fmu.clone(), study, index, options, |rec| {
            bar.set_position(rec.generation as u64);
            // For several objectives the record's `best` is the front's hypervolume.
            let what = if study.is_pareto() {
                "hypervolume"
            } else {
                "best"
            };
            bar.set_message(format!("{what} {:.6}", rec.best));
        });
        bar.finish_and_clear();
        let mut result = match result {
            Ok(r) => r,
            Err(StudyError::Input(e)) => return fail(EXIT_INPUT, &e.0),
            Err(StudyError::AllFailed(e)) => {
                fail(EXIT_ALL_FAILED, &e);
                code = EXIT_ALL_FAILED;
                continue;
            }
        };
        // Two simulations (passive and optimum) give the histories, each output's peak and the
        // weighted signals' rms.
        let histories = match analysis::histories(&fmu, &result) {
            Ok(h) => Some(h),
            Err(e) => {
                eprintln!(
                    "optimiser: warning: study {}: no time histories: {e}",
                    study.name
                );
                None
            }
        };
        if let Some(h) = &histories {
            result.peaks = analysis::peaks(&result, h);
            result.comfort = analysis::comfort(&result, h);
        }
        if !finished {
            let mut stdout = std::io::stdout().lock();
            if let Err(e) = report::print(&result, &mut stdout) {
                return fail(EXIT_FAILED, &format!("writing to stdout: {e}"));
            }
        }
        let cannot = |e: &dyn std::fmt::Display| {
            fail(
                EXIT_FAILED,
                &format!(
                    "cannot write results to {}: {e}; check the folder is writable or pass --out DIR",
                    config.out.display()
                ),
            )
        };
        if !finished {
            match report::write(&config.out, &result) {
                Ok((json, csv)) => {
                    eprintln!("optimiser: wrote {} and {}", json.display(), csv.display());
                    if study.is_pareto() {
                        let front = config.out.join(format!("{}-pareto.csv", study.name));
                        eprintln!("optimiser: wrote {}", front.display());
                    }
                }
                Err(e) => return cannot(&e),
            }
        }
        if config.save_histories && !finished {
            match &histories {
                Some(h) => match report::write_histories(&config.out, &study.name, &h.traces) {
                    Ok(path) => eprintln!("optimiser: wrote {}", path.display()),
                    Err(e) => return cannot(&e),
                },
                None => {
                    return fail(
                        EXIT_FAILED,
                        &format!("study {}: no time histories to save", study.name),
                    )
                }
            }
        }
        if let Some(dir) = &config.report {
            let heat =
                match analysis::objective_map(&fmu, &result, &engine, index, config.report_grid) {
                    Ok(h) => h,
                    Err(e) => {
                        eprintln!(
                            "optimiser: warning: study {}: no objective map: {e}",
                            study.name
                        );
                        None
                    }
                };
            done.push((result, Analysis { histories, heat }));
            match report::write_report(dir, &done, &command) {
                Ok(_) => eprintln!("optimiser: wrote {}", dir.join("report.md").display()),
                Err(e) => return fail(EXIT_FAILED, &format!("cannot write the report: {e}")),
            }
        }
    }
    code
}

/// `--evaluate`: scores the designs on `study`, prints and writes them; the exit code.
fn evaluate(
    fmu: &Arc<Fmu>,
    study: &Study,
    index: usize,
    options: run::Options,
    config: &Config,
) -> u8 {
    let (inputs, scored) =
        match run::evaluate_designs(fmu.clone(), study, index, options, &config.evaluate) {
            Ok(s) => s,
            Err(e) => return fail(EXIT_INPUT, &e.0),
        };
    let e = crate::design::Evaluation::new(
        study,
        crate::results::FmuInfo::of(fmu),
        inputs,
        &config.evaluate,
        scored,
    );
    if let Err(err) = e.print(&mut std::io::stdout().lock()) {
        return fail(EXIT_FAILED, &format!("writing to stdout: {err}"));
    }
    match e.write(&config.out) {
        Ok(path) => eprintln!("optimiser: wrote {}", path.display()),
        Err(err) => {
            return fail(
                EXIT_FAILED,
                &format!("cannot write results to {}: {err}", config.out.display()),
            )
        }
    }
    if config.save_histories {
        match save_design_histories(fmu, study, config) {
            Ok(paths) => paths
                .iter()
                .for_each(|p| eprintln!("optimiser: wrote {}", p.display())),
            Err(err) => return fail(EXIT_FAILED, &format!("study {}: {err}", study.name)),
        }
    }
    if e.all_failed() {
        fail(
            EXIT_ALL_FAILED,
            &format!("study {}: every design failed", study.name),
        )
    } else {
        EXIT_OK
    }
}

/// `--evaluate` with `--save-histories`: the designs' histories in every case.
fn save_design_histories(
    fmu: &Arc<Fmu>,
    study: &Study,
    config: &Config,
) -> Result<Vec<PathBuf>, String> {
    let problem = run::problem(fmu, study, config.fmu_log).map_err(|e| e.0)?;
    let data: Vec<_> = study.simulations().into_iter().map(|c| c.data).collect();
    crate::design::write_histories(
        &config.out,
        &study.name,
        fmu,
        &problem,
        &data,
        &config.evaluate,
    )
}

fn fail(code: u8, msg: &str) -> u8 {
    eprintln!("optimiser: error: {msg}");
    code
}

fn progress_bar(config: &Config, study: &Study) -> indicatif::ProgressBar {
    if !config.progress {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(study.ga.generations as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{prefix:>6} [{bar:30}] generation {pos}/{len} {msg} ({elapsed})",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.set_prefix(study.name.clone());
    bar
}
