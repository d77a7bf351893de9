//! The flags as clap parses them ([`Args`]) and a study file as TOML gives them
//! ([`StudyFile`]): raw, unchecked, no defaults applied. [`super::config`] resolves them.

use crate::engine::EngineKind;
use crate::ga::Settings;
use crate::limits::LimitArgs;
use clap::Parser;
use serde::Deserialize;
use std::path::PathBuf;

/// `--help`'s headings.
const STUDY: &str = "Study";
const SEARCH: &str = "Search";
const NSGA2: &str = "NSGA-II";
const OUTPUT: &str = "Output";
const RELIABILITY: &str = "Reliability";
const ENGINE: &str = "Engine";

const AFTER_HELP: &str = "Simulations run in worker processes (copies of this program): a \
worker that crashes, aborts or exits, or takes longer than --sim-timeout over one simulation, \
is killed and replaced, and the candidate it was on scores +inf, its reason in the results' \
failure_examples. After every generation each study's state is written to \
OUT/NAME.checkpoint.json; `optimiser --resume OUT` continues a run that was stopped.

Exit codes: 0 done; 1 results could not be written; 2 bad input (flags, study file, FMU, \
names); 3 every simulation of a study failed (the other studies' results are written).";
const ABOUT: &str = "Finds the parameter values of an FMI 2.0 Co-Simulation FMU that minimise a \
weighted comfort objective, with a genetic algorithm driving many FMU instances in parallel. \
Settings the command line and a study file leave open come from the FMU's own default \
studies (resources/studies.toml), when it carries them: with only --fmu seat.fmu it runs the \
seat's two (a sinusoidal and a step floor). An FMU without them needs --param and \
--objective, and is refused with its parameters and outputs listed.";

#[derive(Parser, Debug, Default)]
#[command(name = "optimiser", version, about = ABOUT, after_help = AFTER_HELP)]
pub struct Args {
    /// The FMI 2.0 Co-Simulation FMU to drive, e.g. seat.fmu.
    #[arg(help_heading = STUDY, long, value_name = "FILE")]
    pub fmu: Option<PathBuf>,
    /// A study file (TOML) holding any of these settings by the same names (with _ for -,
    /// GA settings under [ga]); flags given as well override it.
    #[arg(help_heading = STUDY, long, value_name = "FILE")]
    pub study: Option<PathBuf>,
    /// A parameter to optimise and its bounds; repeat for each.
    /// [default: the FMU's default studies' (resources/studies.toml)]
    #[arg(help_heading = STUDY, long = "param", value_name = "NAME=LO..HI")]
    pub params: Vec<String>,
    /// The floor motion, one study each: sine, hump (keys a, d, v), step (keys height,
    /// rise), e.g. step:rise=0.002; road:class=C,speed=20,seed=1 (an ISO 8608 random road,
    /// classes A-H, or gd=Gd(n0) in m³ instead of class; speed m/s, default 20; seed,
    /// default 1); csv:FILE with columns time, x_b[, v_b, a_b] (the study is named after the
    /// file and its window defaults to the file's length); none, for an FMU that needs no
    /// floor. For frequency work: sine:f=HZ,a=M or sine:f=HZ,acc=M/S2 (a sine at a
    /// frequency, displacement or acceleration amplitude); sweep:f0=HZ,f1=HZ,rate=OCT/MIN,acc=..
    /// (a logarithmic sweep); noise:f0=HZ,f1=HZ,rms=M/S2 (or psd=(M/S2)²/HZ or psd=FILE with
    /// columns frequency,psd; seed=N): band-limited random acceleration; each takes ramp=S to
    /// start at rest. Repeat for several studies. [default: the FMU's default studies', else none]
    #[arg(help_heading = STUDY, long, value_name = "SPEC")]
    pub excitation: Vec<String>,
    /// Binds an FMU input to the floor: NAME=SIGNAL, SIGNAL x (displacement, m), v
    /// (velocity, m/s), a (acceleration, m/s²) or a number (held constant), e.g. z_r=x.
    /// Repeat for each. An input left unbound keeps its start value. With
    /// canInterpolateInputs each bound input also gets its slope over every step.
    /// [default: the FMU's default studies' bindings, for the inputs not bound here, when
    /// there is a floor; else none]
    #[arg(help_heading = STUDY, long = "input", value_name = "NAME=SIGNAL")]
    pub inputs: Vec<String>,
    /// Holds a parameter (tunable or fixed) at a value for the study, set before
    /// initialisation, e.g. m1=80; repeat for each. It cannot also be a --param. The results
    /// record it.
    #[arg(help_heading = STUDY, long = "set", value_name = "NAME=VALUE")]
    pub sets: Vec<String>,
    /// The objective to minimise: an expression of numbers, + - * / ^, parentheses, min(..),
    /// max(..), abs(..) and metrics of signals: peak (max |y|), rms, vdv ((∫y⁴dt)^¼), mtvv
    /// (largest 1 s running rms), crest (peak/rms), seat (SEAT %, 100·rms(wk(y))/rms(wk(exc.a))).
    /// A signal is an FMU output or calculated parameter, exc.x, exc.v, exc.a (the floor's
    /// displacement, velocity, acceleration), or one weighted by ISO 2631-1: wk(y), wd(y),
    /// wf(y). A metric takes its own window with from=T, to=T (s), e.g.
    /// "rms(wk(a1), from=0.5) + 10*peak(ssws)". Frequency metrics (Welch estimates over the
    /// study window; Hz): tf(OUT, IN, f=HZ) (|H1| of OUT over IN, e.g. tf(a1, exc.a, f=4)),
    /// peak_tf(OUT, IN, from=F0, to=F1) (its largest value in the band), resonance(OUT, IN,
    /// from=F0, to=F1) (the frequency of that peak), band_rms(Y, from=F0, to=F1) (the rms of
    /// Y in the band, from its PSD); each takes df=HZ, the resolution.
    /// [default: the FMU's default studies']
    /// Give it several times for several objectives: the study then looks for their Pareto
    /// front with NSGA-II and writes OUT/NAME-pareto.csv.
    #[arg(help_heading = STUDY, long, value_name = "EXPR")]
    pub objective: Vec<String>,
    /// A constraint every design must satisfy: "EXPR <= VALUE" or "EXPR >= VALUE", EXPR as
    /// in --objective, e.g. "peak(ssws) <= 0.04" or "peak(sag) <= 0.05" (sag is a calculated
    /// parameter: its peak is its value). Repeat for each. Designs are ranked by Deb's
    /// feasibility rules: feasible before infeasible, infeasible by their total violation
    /// (each constraint's excess over its limit divided by |VALUE|, or by 1 when VALUE is 0).
    #[arg(help_heading = STUDY, long = "constraint", value_name = "\"EXPR <= VALUE\"")]
    pub constraints: Vec<String>,
    /// A design scored beside the passive one and the optimum (console, JSON, report): a
    /// value for every --param, in any order, e.g. "seat.k_se=5000,seat.c_se=269.3", say a
    /// design found by another study. [default: the paper's GA optimum for the paper's
    /// studies, none otherwise]
    #[arg(help_heading = STUDY, long, value_name = "NAME=VALUE,...")]
    pub reference: Option<String>,
    /// The window of every metric, s: FROM..TO, FROM.. or ..TO (a metric's from=, to= replace
    /// either end), e.g. 0.5.. to leave out the start-up transient. [default: the whole run]
    #[arg(help_heading = STUDY, long, value_name = "FROM..TO", allow_hyphen_values = true)]
    pub window: Option<String>,
    /// End of the simulated window, s (it starts at 0). [default: 5, or a CSV floor's last
    /// time, which must then be a whole number of steps]
    #[arg(help_heading = STUDY, long, value_name = "S")]
    pub stop_time: Option<f64>,
    /// Communication step, s. [default: 0.001]
    #[arg(help_heading = STUDY, long, value_name = "S")]
    pub step: Option<f64>,
    /// Seed of the GA's random numbers; the same seed gives the same result on any number of
    /// workers. [default: 1]
    #[arg(long, help_heading = SEARCH)]
    pub seed: Option<u64>,
    /// Workers, each with its own FMU instance: processes, or threads with --engine
    /// threads. [default: the machine's cores]
    #[arg(long, help_heading = ENGINE)]
    pub threads: Option<usize>,
    /// GA population size. [default: 50]
    #[arg(long, help_heading = SEARCH)]
    pub population: Option<usize>,
    /// GA generation limit. [default: 100]
    #[arg(long, help_heading = SEARCH)]
    pub generations: Option<usize>,
    /// Best individuals kept unchanged each generation. [default: 5]
    #[arg(long, help_heading = SEARCH)]
    pub elite: Option<usize>,
    /// Share of the other children made by heuristic crossover, the rest by uniform
    /// mutation. [default: 0.8]
    #[arg(long, help_heading = SEARCH)]
    pub crossover_fraction: Option<f64>,
    /// Heuristic crossover ratio: how far past the better parent the child lies. [default: 1.2]
    #[arg(long, help_heading = SEARCH)]
    pub crossover_ratio: Option<f64>,
    /// Per-gene probability of a uniform redraw in mutation. [default: 0.01]
    #[arg(long, help_heading = SEARCH)]
    pub mutation_rate: Option<f64>,
    /// Stall window: stop when the best objective improved by no more than --tolerance
    /// (relative) over this many generations. [default: 50]
    #[arg(long, help_heading = SEARCH)]
    pub stall_generations: Option<usize>,
    /// Stall tolerance. [default: 1e-15]
    #[arg(long, help_heading = SEARCH)]
    pub tolerance: Option<f64>,
    /// NSGA-II: distribution index of simulated binary crossover. [default: 15]
    #[arg(help_heading = NSGA2, long, value_name = "ETA")]
    pub crossover_eta: Option<f64>,
    /// NSGA-II: probability that two parents are crossed. [default: 0.9]
    #[arg(help_heading = NSGA2, long, value_name = "P")]
    pub crossover_probability: Option<f64>,
    /// NSGA-II: distribution index of polynomial mutation. [default: 20]
    #[arg(help_heading = NSGA2, long, value_name = "ETA")]
    pub mutation_eta: Option<f64>,
    /// NSGA-II: per-variable probability of polynomial mutation. [default: 1/(number of
    /// parameters)]
    #[arg(help_heading = NSGA2, long, value_name = "P")]
    pub mutation_probability: Option<f64>,
    /// NSGA-II: the hypervolume's reference point, one value per objective, e.g. 1.1,0.1.
    /// [default: the nadir of the first feasible front found, moved out by 10 % of its
    /// magnitude (× 1.1 for positive objectives)]
    #[arg(help_heading = NSGA2, long, value_name = "V1,V2", allow_hyphen_values = true)]
    pub hv_reference: Option<String>,
    /// Folder for each study's NAME.json and NAME-generations.csv. [default: results]
    #[arg(help_heading = OUTPUT, long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Folder for the report (report.md, figures as SVG and PNG). [default: OUT/report when
    /// the studies are the paper's, none otherwise]
    #[arg(help_heading = OUTPUT, long, value_name = "DIR")]
    pub report: Option<PathBuf>,
    /// No report, even for the paper's studies.
    #[arg(help_heading = OUTPUT, long, conflicts_with = "report")]
    pub no_report: bool,
    /// Points per axis of the report's objective map, computed with the FMU. [default: 41]
    #[arg(help_heading = OUTPUT, long, value_name = "N")]
    pub report_grid: Option<usize>,
    /// Also write OUT/NAME-histories.csv: the time histories of the passive design and the
    /// optimum, every traced output at every communication point.
    #[arg(long, help_heading = OUTPUT)]
    pub save_histories: bool,
    /// Score a design instead of searching: a value for each --param, e.g.
    /// k_se=5000,c_se=50; repeat for several. Each study prints every design's objective,
    /// terms, metrics and constraints and writes them to OUT/NAME-evaluation.json.
    /// With --save-histories, every output of each design in every case is written to
    /// OUT/NAME-histories.csv (OUT/NAME-CASE-histories.csv with load cases).
    #[arg(help_heading = SEARCH, long, value_name = "NAME=VALUE,...", conflicts_with = "report")]
    pub evaluate: Vec<String>,
    /// Also write each study's frequency response, OUT/NAME-frequency-response.csv and
    /// .svg/.png: for each OUT/IN pair (an FMU output or exc.x, exc.v, exc.a over another)
    /// Welch's H1 estimate (magnitude, phase, coherence) over the window, and the exact
    /// response of an FMU with Model Exchange directional derivatives, for the passive
    /// design, the --evaluate designs or the optimum, and the reference, e.g.
    /// a1/exc.a,a_se/exc.a,F_b/exc.a. A study whose objective or constraints use a transfer
    /// metric writes it for their pairs without this flag.
    #[arg(help_heading = OUTPUT, long, value_name = "OUT/IN,...")]
    pub frequency_response: Option<String>,
    /// The resolution of --frequency-response, Hz. [default: the finest of 0.1, 0.2, 0.25,
    /// 0.5, 1, ... Hz that gives at least 8 Welch segments in the window]
    #[arg(help_heading = OUTPUT, long, value_name = "HZ")]
    pub resolution: Option<f64>,
    /// No progress bar (it is shown only when stderr is a terminal anyway).
    #[arg(long, help_heading = OUTPUT)]
    pub no_progress: bool,
    /// Echo what the FMU logs to stderr.
    #[arg(long, help_heading = OUTPUT)]
    pub fmu_log: bool,
    #[command(flatten)]
    pub limits: LimitArgs,
    /// Longest one simulation may take, s: a worker that takes longer is killed and its
    /// candidate scores +inf ("no answer within S s"); 0: no limit. The default is
    /// thousands of times what a simulation of a sane window takes (seat.fmu: 0.5 ms for 5 s
    /// at 1 ms), yet a hung FMU stalls the study for a minute at most. [default: 60]
    #[arg(help_heading = RELIABILITY, long, value_name = "S")]
    pub sim_timeout: Option<f64>,
    /// Where the simulations run: processes (worker processes: an FMU that crashes or hangs
    /// costs only its candidate), threads (threads of this process: no protection, so an
    /// FMU that crashes ends the run and one that hangs is not timed out) or mpi (under
    /// mpirun or srun: every rank simulates in --threads worker processes of its own, rank 0
    /// runs the search and writes the files; needs a build with the cargo feature mpi).
    /// With --resume, the engine to go on with. [default: processes]
    #[arg(long, value_enum, value_name = "ENGINE", help_heading = ENGINE)]
    pub engine: Option<EngineKind>,
    /// Simulate on threads of this process instead of worker processes: the same as
    /// --engine threads.
    #[arg(long, conflicts_with = "engine", help_heading = ENGINE)]
    pub in_process: bool,
    /// With --engine mpi: send the FMU's bytes to the other ranks, for nodes that cannot
    /// read its path (no shared file system); they check its SHA-256 as always.
    #[arg(long, help_heading = ENGINE)]
    pub mpi_send_fmu: bool,
    /// Continue the run whose results are in DIR, with the command line it was started
    /// with (DIR/run.json): each unfinished study goes on from its last complete generation
    /// and ends exactly as it would have; finished studies are not run again. Takes no
    /// other flag but --engine, --threads and --mpi-send-fmu, which change where the
    /// simulations run, never the result.
    #[arg(help_heading = RELIABILITY, long, value_name = "DIR", exclusive = true)]
    pub resume: Option<PathBuf>,
    /// Measured data: a CSV with a time column (s) and named signals (units in a second
    /// line or as NAME [UNIT] headers), each read in expressions as data.NAME (FILE.NAME
    /// with several files, FILE the file's stem), linear between the rows, e.g.
    /// --objective "rms(a1 - data.a1)". Repeat for several files.
    #[arg(help_heading = STUDY, long = "data", value_name = "FILE")]
    pub data: Vec<PathBuf>,
    /// A load case: "NAME: KEY VALUE; KEY VALUE...", KEY set, excitation, input, stop_time,
    /// window or data as for the study (a key left out is the study's; set adds to the
    /// study's; a list's items separated by commas), e.g. "heavy: set m1=1.3*m1, m7=1.3*m7;
    /// stop_time 10". Every candidate is simulated in every case; expressions name a case's
    /// metric rms(a1)@heavy or take max_case(..), mean_case(..); a constraint without a case
    /// holds in every case. Repeat for each; they replace the study file's [[case]] tables.
    #[arg(help_heading = STUDY, long = "case", value_name = "\"NAME: KEY VALUE; ...\"")]
    pub cases: Vec<String>,
    /// The study's name, which its result files follow (NAME.json, ...); with several
    /// excitations, NAME-EXCITATION. [default: the excitation's, e.g. sine, road-C, or a CSV
    /// floor's stem]
    #[arg(help_heading = STUDY, long, value_name = "NAME")]
    pub name: Option<String>,
    /// After the GA, refine its optimum by the Nelder-Mead simplex method (within the
    /// bounds, feasible points only), for a smooth objective such as a fit to measured data;
    /// the results give where it started and what it gained. Single-objective studies.
    #[arg(help_heading = SEARCH, long)]
    pub refine: bool,
    /// Serve as a worker process (the protocol on stdin and stdout).
    #[arg(long, hide = true, exclusive = true)]
    pub worker: bool,
    /// The engine flags given beside --resume ([`Args::from_command_line`]).
    #[arg(skip)]
    pub resume_engine: Option<Box<Args>>,
}

/// The flags that may go beside `--resume`: they say where the simulations run, never what
/// they give. Each with whether it takes a value.
const ENGINE_FLAGS: [(&str, bool); 4] = [
    ("--engine", true),
    ("--threads", true),
    ("--mpi-send-fmu", false),
    ("--in-process", false),
];

impl Args {
    /// Parses a command line (`argv[0]` first). Beside `--resume DIR` only the engine flags
    /// are accepted; they are kept in [`Args::resume_engine`] for the resumed run.
    pub fn from_command_line(argv: Vec<std::ffi::OsString>) -> Result<Args, clap::Error> {
        let resuming = argv
            .iter()
            .any(|a| a == "--resume" || a.to_string_lossy().starts_with("--resume="));
        if !resuming {
            return Args::try_parse_from(argv);
        }
        let (mut rest, mut engine) = (vec![], vec![argv[0].clone()]);
        let mut it = argv.into_iter().skip(1);
        while let Some(a) = it.next() {
            let text = a.to_string_lossy().into_owned();
            let flag = ENGINE_FLAGS
                .iter()
                .find(|(f, _)| text == *f || text.starts_with(&format!("{f}=")));
            match flag {
                Some((f, true)) if text == *f => {
                    engine.push(a);
                    engine.extend(it.next());
                }
                Some(_) => engine.push(a),
                None => rest.push(a),
            }
        }
        let mut args = Args::try_parse_from(std::iter::once(engine[0].clone()).chain(rest))?;
        if engine.len() > 1 {
            args.resume_engine = Some(Box::new(Args::try_parse_from(engine)?));
        }
        Ok(args)
    }

    /// This run's engine flags replaced by those of `given` (given beside `--resume`).
    pub fn with_engine_of(mut self, given: &Args) -> Args {
        if given.engine.is_some() || given.in_process {
            self.engine = given.engine;
            self.in_process = given.in_process;
        }
        if given.threads.is_some() {
            self.threads = given.threads;
        }
        self.mpi_send_fmu = given.mpi_send_fmu;
        self
    }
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
    /// `frequency_response = "a1/exc.a,F_b/exc.a"` or a list of pairs, as the flag.
    pub frequency_response: Option<OneOrMany>,
    /// Its resolution (Hz), as `--resolution`.
    pub resolution: Option<f64>,
}

#[derive(Deserialize, Debug)]
#[serde(untagged)]
pub enum OneOrMany {
    One(String),
    Many(Vec<String>),
}

impl OneOrMany {
    pub(super) fn into_vec(self) -> Vec<String> {
        match self {
            OneOrMany::One(s) => vec![s],
            OneOrMany::Many(v) => v,
        }
    }
}

/// Held parameters in a study file, `set = { m1 = 80 }` or `set = ["m1=80"]`, as
/// `NAME=VALUE` strings.
pub(crate) fn held_in_file(set: toml::Value) -> Result<Vec<String>, String> {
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
