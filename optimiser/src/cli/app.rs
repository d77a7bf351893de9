//! The application: from a [`Config`] to results on disk. Opens the FMU, picks the engine,
//! runs each study (or scores `--evaluate`'s designs), and writes each study's results as soon
//! as its search ends, then its objective map and the report.

use super::config::Config;
use super::error::{Error, EXIT_OK};
use super::flags::Args;
use crate::analysis;
use crate::atomic;
use crate::checkpoint;
use crate::engine::{Engine, EngineKind, ProcessEngine, ThreadEngine};
use crate::fmu::Fmu;
use crate::limits;
use crate::report;
use crate::resolved::FmuIdentity;
use crate::results::Analysis;
use crate::run::{self, run_study_with};
use crate::study::Study;
use crate::worker::{self, Launch};
use std::ffi::OsString;
use std::path::PathBuf;
use std::sync::Arc;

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
fn the_run(args: Args) -> Result<(Args, checkpoint::Run, Option<PathBuf>), Error> {
    use clap::Parser;
    let Some(dir) = args.resume else {
        let run = checkpoint::Run {
            cwd: std::env::current_dir()
                .map_err(|e| Error::input(format!("cannot tell the current folder: {e}")))?,
            args: std::env::args_os().skip(1).collect(),
        };
        return Ok((args, run, None));
    };
    let dir = std::path::absolute(&dir).unwrap_or(dir);
    let run = checkpoint::load_run(&dir).map_err(|e| {
        Error::input(format!(
            "--resume {}: {e}; expected the --out folder of an earlier run",
            dir.display()
        ))
    })?;
    std::env::set_current_dir(&run.cwd).map_err(|e| {
        Error::input(format!(
            "--resume {}: cannot enter the run's folder {}: {e}",
            dir.display(),
            run.cwd.display()
        ))
    })?;
    let argv = std::iter::once(OsString::from("optimiser")).chain(run.args.iter().cloned());
    let mut parsed = Args::try_parse_from(argv).map_err(|e| {
        Error::input(format!(
            "--resume {}: its command line no longer parses: {}",
            dir.display(),
            e.to_string().trim_end()
        ))
    })?;
    if let Some(given) = &args.resume_engine {
        parsed = parsed.with_engine_of(given);
    }
    Ok((parsed, run, Some(dir)))
}

/// The engine a command line asks for; with `--resume`, the one given beside it, else the
/// resumed run's own (when its run.json can be read here).
fn engine_of(args: &Args) -> Option<EngineKind> {
    use clap::Parser;
    let of = |a: &Args| {
        if a.in_process {
            Some(EngineKind::Threads)
        } else {
            a.engine
        }
    };
    let Some(dir) = &args.resume else {
        return of(args);
    };
    if let Some(given) = args.resume_engine.as_deref().and_then(of) {
        return Some(given);
    }
    let run = checkpoint::load_run(dir).ok()?;
    let argv = std::iter::once(OsString::from("optimiser")).chain(run.args);
    of(&Args::try_parse_from(argv).ok()?)
}

/// Ranks in the MPI job this process was started in by mpirun or srun (from the variables
/// they set), when more than one. `srun --mpi=pmix` (or no MPI plugin) sets neither MPI
/// variable, only its step's task count, which a batch script's own shell does not have.
fn launched_as_ranks() -> Option<usize> {
    ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "SLURM_STEP_NUM_TASKS"]
        .iter()
        .find_map(|v| std::env::var(v).ok()?.parse::<usize>().ok())
        .filter(|&n| n > 1)
}

/// Runs every study, or serves as a worker process (`--worker`). Returns the exit code.
pub fn main(args: Args) -> u8 {
    if args.worker {
        return worker::serve();
    }
    let engine = engine_of(&args);
    if engine == Some(EngineKind::Mpi) {
        return mpi_main(args);
    }
    if let Some(n) = launched_as_ranks() {
        // N copies of a whole run would write the same files over each other.
        return Error::input(format!(
            "started as one of {n} MPI tasks without --engine mpi: pass --engine mpi to share \
             the study out, or start one process"
        ))
        .report();
    }
    match run(args, None) {
        Ok(code) => code,
        Err(e) => e.report(),
    }
}

/// `--engine mpi`: rank 0 runs the studies, every other rank simulates what it is sent.
#[cfg(feature = "mpi")]
fn mpi_main(args: Args) -> u8 {
    use mpi::traits::Communicator;
    let Some((universe, _)) = mpi::initialize_with_threading(mpi::Threading::Funneled) else {
        return Error::failed("MPI is already initialised").report();
    };
    let world = universe.world();
    if world.rank() > 0 {
        if let Err(e) = crate::signals::install() {
            eprintln!("optimiser: warning: a signal will leave temporary folders: {e}");
        }
        return worker::mpi::serve(&world);
    }
    let ranks = world.size() as usize;
    // Every other rank waits for rank 0's word, whatever ends this run.
    struct Stop(mpi::topology::SimpleCommunicator);
    impl Drop for Stop {
        fn drop(&mut self) {
            worker::mpi::stop(&self.0);
        }
    }
    let stop = Stop(world);
    let code = match run(args, Some(ranks)) {
        Ok(code) => code,
        Err(e) => e.report(),
    };
    drop(stop);
    drop(universe);
    code
}

#[cfg(not(feature = "mpi"))]
fn mpi_main(_args: Args) -> u8 {
    Error::input(
        "--engine mpi: this optimiser was built without MPI; build it with \
         `cargo build --release -p optimiser --features mpi` (needs OpenMPI's libopenmpi-dev)",
    )
    .report()
}

/// Runs every study. Each study's results (stdout, JSON, CSV) are written as soon as its
/// search ends; the objective map and the report come after them. A study whose every
/// simulation failed is reported and the others go on: then the exit code is 3.
/// `ranks`: the MPI job's size when this is its rank 0.
fn run(args: Args, ranks: Option<usize>) -> Result<u8, Error> {
    if let Err(e) = crate::signals::install() {
        eprintln!("optimiser: warning: a signal will leave temporary folders: {e}");
    }
    let swept = crate::scratch::sweep(crate::fmu::SCRATCH_PREFIX);
    if swept > 0 {
        eprintln!("optimiser: removed {swept} unpacked FMU folder(s) left by killed runs");
    }
    let (args, run, resumed) = the_run(args)?;
    let mut config = Config::from_args(args)?;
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
            atomic::check_writable(dir).map_err(|e| {
                Error::input(format!(
                    "cannot write in the output folder {}: {e}; pass {flag} DIR naming a writable folder",
                    dir.display()
                ))
            })?;
        }
    }
    let fmu = Fmu::open_with(&config.fmu, &config.limits.archive).map_err(|e| {
        let hint = limits::hint(&e);
        Error::input(format!("{}: {e}{hint}", config.fmu.display()))
    })?;
    let fmu = Arc::new(fmu);
    let identity = FmuIdentity::of(&config.fmu).map_err(Error::input)?;
    limits::check_memory(
        &config.studies,
        &fmu.description,
        config.report.as_ref().map(|_| config.report_grid),
        config.limits.max_memory,
    )
    .map_err(Error::input)?;
    // Every name resolved against the FMU before anything is written: a run refused for its
    // input leaves no run.json for --resume to try again.
    for study in &config.studies {
        run::problem(&fmu, study, false)?;
        for w in crate::cases::data_warnings(study, &fmu.description) {
            eprintln!("optimiser: warning: study {}: {w}", study.name);
        }
    }
    if resumed.is_none() {
        // A new run: its command line for --resume, and no checkpoint of an earlier run.
        checkpoint::save_run(&config.out, &run).map_err(|e| {
            Error::failed(format!(
                "cannot write {}: {e}",
                checkpoint::run_path(&config.out).display()
            ))
        })?;
        for s in &config.studies {
            let _ = std::fs::remove_file(checkpoint::path(&config.out, &s.name));
        }
    }
    let engine: Arc<dyn Engine> = match config.engine {
        EngineKind::Processes => {
            let launch = Launch::this_process(config.fmu_log, config.sim_timeout)
                .map_err(|e| Error::failed(format!("cannot start worker processes: {e}")))?;
            Arc::new(ProcessEngine {
                launch,
                workers: config.threads,
            })
        }
        EngineKind::Threads => Arc::new(ThreadEngine {
            threads: config.threads,
        }),
        EngineKind::Mpi => mpi_engine(&config, ranks)?,
    };
    let command = command_line(&run.args);
    let mut code = EXIT_OK;
    let mut done = vec![];
    for study in &config.studies {
        let ck = checkpoint::path(&config.out, &study.name);
        let state = if resumed.is_some() {
            checkpoint::load(&ck, &run::fingerprint(study, &identity))
                .map_err(|e| Error::input(format!("--resume: {e}")))?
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
        if let Some(s) = state.as_ref().filter(|s| !s.finished) {
            let generation = s.search.generation();
            eprintln!(
                "optimiser: study {}: resumed after generation {generation} of {}",
                study.name, study.ga.generations
            );
        }
        let options = run::Options {
            engine: engine.clone(),
            identity: identity.clone(),
            echo_log: config.fmu_log,
            checkpoint: None,
            resume: None,
        };
        if !config.evaluate.is_empty() {
            match evaluate(&fmu, study, options, &config) {
                Ok(()) => {}
                Err(e @ Error::AllFailed(_)) => code = e.report(),
                Err(e) => return Err(e),
            }
            let designs: Vec<(String, Vec<f64>)> = config
                .evaluate
                .iter()
                .map(|x| (crate::response::label(study, x), x.clone()))
                .collect();
            frequency_response(&fmu, study, &config, &designs)?;
            continue;
        }
        let bar = progress_bar(&config, study);
        let options = run::Options {
            checkpoint: Some(ck),
            resume: state,
            ..options
        };
        let result = run_study_with(fmu.clone(), study, options, |rec| {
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
        let mut result = match result.map_err(Error::from) {
            Ok(r) => r,
            Err(e @ Error::AllFailed(_)) => {
                code = e.report();
                continue;
            }
            Err(e) => return Err(e),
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
        // With load cases, every case's comfort (two simulations a case).
        match analysis::case_comfort(&fmu, &result) {
            Ok(c) if !c.is_empty() => result.comfort = c,
            Ok(_) => {}
            Err(e) => eprintln!(
                "optimiser: warning: study {}: no comfort per load case: {e}",
                study.name
            ),
        }
        if !finished {
            let mut stdout = std::io::stdout().lock();
            report::print(&result, &mut stdout)
                .map_err(|e| Error::failed(format!("writing to stdout: {e}")))?;
        }
        let cannot = |e: &dyn std::fmt::Display| {
            Error::failed(format!(
                "cannot write results to {}: {e}; check the folder is writable or pass --out DIR",
                config.out.display()
            ))
        };
        if !finished {
            let (json, csv) = report::write(&config.out, &result).map_err(|e| cannot(&e))?;
            eprintln!("optimiser: wrote {} and {}", json.display(), csv.display());
            if study.is_pareto() {
                let front = config.out.join(format!("{}-pareto.csv", study.name));
                eprintln!("optimiser: wrote {}", front.display());
            }
        }
        if config.save_histories && !finished {
            let h = histories.as_ref().ok_or_else(|| {
                Error::failed(format!("study {}: no time histories to save", study.name))
            })?;
            let path = report::write_histories(&config.out, &study.name, &h.traces)
                .map_err(|e| cannot(&e))?;
            eprintln!("optimiser: wrote {}", path.display());
        }
        let optimum: Vec<f64> = result.optimum.params.iter().map(|p| p.value).collect();
        let frequency = frequency_response(&fmu, study, &config, &[("optimum".into(), optimum)])?;
        if let Some(dir) = &config.report {
            let heat = match analysis::objective_map(
                &fmu,
                &result,
                engine.as_ref(),
                &identity,
                config.report_grid,
            ) {
                Ok(h) => h,
                Err(e) => {
                    eprintln!(
                        "optimiser: warning: study {}: no objective map: {e}",
                        study.name
                    );
                    None
                }
            };
            let fits = histories
                .as_ref()
                .map(|h| analysis::fits(&result, h))
                .unwrap_or_default();
            done.push((
                result,
                Analysis {
                    fits,
                    histories,
                    heat,
                    frequency,
                },
            ));
            report::write_report(dir, &done, &command)
                .map_err(|e| Error::failed(format!("cannot write the report: {e}")))?;
            eprintln!(
                "optimiser: wrote {} and {}",
                dir.join("report.md").display(),
                dir.join("report.html").display()
            );
        }
    }
    Ok(code)
}

#[cfg(feature = "mpi")]
fn mpi_engine(config: &Config, ranks: Option<usize>) -> Result<Arc<dyn Engine>, Error> {
    let launch = Launch::this_process(config.fmu_log, config.sim_timeout)
        .map_err(|e| Error::failed(format!("cannot start worker processes: {e}")))?;
    Ok(Arc::new(crate::engine::MpiEngine {
        launch,
        workers: config.threads,
        ranks: ranks.ok_or_else(|| Error::input("--engine mpi: MPI was not started"))?,
        send_fmu: config.mpi_send_fmu,
    }))
}

#[cfg(not(feature = "mpi"))]
fn mpi_engine(_config: &Config, _ranks: Option<usize>) -> Result<Arc<dyn Engine>, Error> {
    Err(Error::input(
        "--engine mpi: this optimiser was built without MPI",
    ))
}

/// `--evaluate`: scores the designs on `study`, prints and writes them.
fn evaluate(
    fmu: &Arc<Fmu>,
    study: &Study,
    options: run::Options,
    config: &Config,
) -> Result<(), Error> {
    let (inputs, scored) = run::evaluate_designs(fmu.clone(), study, options, &config.evaluate)?;
    let e = crate::design::Evaluation::new(
        study,
        crate::results::FmuInfo::of(fmu),
        inputs,
        &config.evaluate,
        scored,
    );
    e.print(&mut std::io::stdout().lock())
        .map_err(|err| Error::failed(format!("writing to stdout: {err}")))?;
    let path = e.write(&config.out).map_err(|err| {
        Error::failed(format!(
            "cannot write results to {}: {err}",
            config.out.display()
        ))
    })?;
    eprintln!("optimiser: wrote {}", path.display());
    if config.save_histories {
        // Simulated here, one instance: the designs' histories in every case.
        let problem = run::problem(fmu, study, config.fmu_log)?;
        let data: Vec<_> = study
            .simulations()
            .into_iter()
            .map(|c| c.simulation.data)
            .collect();
        let paths = crate::design::write_histories(
            &config.out,
            &study.name,
            fmu,
            &problem,
            &data,
            &config.evaluate,
        )
        .map_err(|err| Error::failed(format!("study {}: {err}", study.name)))?;
        for p in paths {
            eprintln!("optimiser: wrote {}", p.display());
        }
    }
    if e.all_failed() {
        return Err(Error::AllFailed(format!(
            "study {}: every design failed",
            study.name
        )));
    }
    Ok(())
}

/// The study's frequency response (`--frequency-response`, or the pairs of its transfer
/// metrics) for the passive design, `designs` and the reference: its CSV and figure in OUT.
/// `None` when there is nothing to do.
fn frequency_response(
    fmu: &Arc<Fmu>,
    study: &Study,
    config: &Config,
    designs: &[(String, Vec<f64>)],
) -> Result<Option<crate::response::FrequencyResponse>, Error> {
    let pairs = match &config.frequency_response {
        Some(p) => p.clone(),
        None => {
            let (pairs, left_out) = crate::response::pairs_of(study);
            if !left_out.is_empty() {
                eprintln!(
                    "optimiser: study {}: no frequency response of {}: only outputs and the \
                     floor's signals, weighted or not, have one to estimate",
                    study.name,
                    left_out.join(", ")
                );
            }
            pairs
        }
    };
    if pairs.is_empty() {
        return Ok(None);
    }
    let designs = crate::frequency::designs(fmu, study, designs);
    let fr = crate::frequency::compute(fmu, study, &designs, &pairs, config.resolution)
        .map_err(|e| Error::input(format!("study {}: {e}", study.name)))?;
    let cannot = |e: &dyn std::fmt::Display| {
        Error::failed(format!(
            "cannot write the frequency response to {}: {e}",
            config.out.display()
        ))
    };
    let csv = report::write_frequency_response(&config.out, &fr).map_err(|e| cannot(&e))?;
    eprintln!("optimiser: wrote {}", csv.display());
    let stem = config
        .out
        .join(format!("{}-frequency-response", study.name));
    for p in report::frequency_response(&stem, &fr).map_err(|e| cannot(&e))? {
        eprintln!("optimiser: wrote {}", p.display());
    }
    Ok(Some(fr))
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
