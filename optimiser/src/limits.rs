//! Limits on what a run may ask of the machine, checked before any simulation: each count a
//! setting gives (candidates, generations, steps, grid points, threads) has a cap, and the
//! memory the run's settings need, estimated from them, must fit `--max-memory`. A setting
//! past a limit is refused with the limit and the memory it would need, never met later as
//! an abort on allocation, a panic or a run that never ends. The FMU archive's caps are
//! here too, as flags; they are enforced while unpacking ([`crate::fmu::ArchiveLimits`]).

use crate::analysis::TRACED;
use crate::fmu::{human, ArchiveLimits, Cap, Causality, FmuError, ModelDescription};
use crate::study::Study;

/// Candidates per generation at most.
pub const MAX_POPULATION: usize = 1_000_000;
/// Generations at most.
pub const MAX_GENERATIONS: usize = 1_000_000;
/// Communication steps in a window (stop time / step) at most: 10⁸ steps of one simulation
/// take minutes per candidate, and their floor samples alone 3 GiB.
pub const MAX_STEPS: f64 = 1e8;
/// Points per axis of the report's objective map at most (its grid² simulations: 10⁶ at the
/// cap, as many as a population of 10 000 over 100 generations).
pub const MAX_REPORT_GRID: usize = 1000;
/// Threads at most, whatever the machine.
pub const MAX_THREADS: usize = 1024;
/// Threads per core at most: more only wait their turn, each with its FMU instance.
pub const THREADS_PER_CORE: usize = 64;
/// `--max-memory`'s default: far above what a study of any sensible size needs (seat.fmu's
/// default studies need a few MiB), and the same on every machine, so a study file accepted on one is
/// accepted on all.
pub const DEFAULT_MAX_MEMORY: u64 = 4 << 30;

/// The flags that set the limits.
#[derive(clap::Args, Debug, Default, Clone)]
#[command(next_help_heading = "Limits")]
pub struct LimitArgs {
    /// Most bytes an FMU may unpack to. Only what a run needs is unpacked
    /// (modelDescription.xml, binaries/<platform>/, resources/), the bytes counted as they
    /// are written. BYTES may end in K, M, G or T (powers of 1024), e.g. 2G. [default: 1G]
    #[arg(long, value_name = "BYTES", value_parser = bytes)]
    pub max_unpacked_size: Option<u64>,
    /// Most bytes one entry of an FMU may unpack to. [default: 512M]
    #[arg(long, value_name = "BYTES", value_parser = bytes)]
    pub max_entry_size: Option<u64>,
    /// Most entries an FMU archive may hold, unpacked or not. [default: 10000]
    #[arg(long, value_name = "N")]
    pub max_entries: Option<usize>,
    /// Most memory the settings may need, as estimated before the run (the GA's candidates
    /// and cache, the floor and time histories, the objective map). Fixed caps besides: a
    /// population and generations of 1000000 each, 10^8 steps (--stop-time / --step),
    /// --report-grid 1000, --threads 64 per core and 1024 at most. [default: 4G]
    #[arg(long, value_name = "BYTES", value_parser = bytes)]
    pub max_memory: Option<u64>,
}

/// A size in bytes, with an optional K, M, G, T, P or E suffix (powers of 1024; KiB and
/// 1.5G work too).
pub fn bytes(s: &str) -> Result<u64, String> {
    parse_size::Config::new()
        .with_binary()
        .parse_size(s)
        .map_err(|e| format!("{e}: expected a size in bytes, e.g. 2G or 512M (powers of 1024)"))
}

/// The flag that raises the cap an FMU went past, as advice to append to its error.
pub fn hint(e: &FmuError) -> &'static str {
    match e {
        FmuError::TooLarge {
            cap: Cap::Total, ..
        } => "; pass --max-unpacked-size BYTES to allow more",
        FmuError::TooLarge {
            cap: Cap::Entry, ..
        } => "; pass --max-entry-size BYTES to allow more",
        FmuError::TooManyEntries { .. } => "; pass --max-entries N to allow more",
        _ => "",
    }
}

/// The limits in force.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    pub archive: ArchiveLimits,
    pub max_memory: u64,
}

impl LimitArgs {
    pub fn limits(&self) -> Limits {
        let d = ArchiveLimits::default();
        Limits {
            archive: ArchiveLimits {
                total: self.max_unpacked_size.unwrap_or(d.total),
                entry: self.max_entry_size.unwrap_or(d.entry),
                entries: self.max_entries.unwrap_or(d.entries),
            },
            max_memory: self.max_memory.unwrap_or(DEFAULT_MAX_MEMORY),
        }
    }
}

/// Bytes of a `Vec<f64>` of `n` values: its header and its heap block.
fn vec_bytes(n: f64) -> f64 {
    24.0 + 16.0 + 8.0 * n
}

/// The number of communication steps of a study's window.
pub fn steps(study: &Study) -> f64 {
    (study.simulation.stop_time / study.step).round()
}

/// A count as an integer, `5e300` when it is too long for one.
fn count(n: f64) -> String {
    if n < 1e15 {
        format!("{n:.0}")
    } else {
        format!("{n:.1e}")
    }
}

/// A setting as typed: `0.001`, `1e-300`.
fn number(x: f64) -> String {
    if x != 0.0 && (x.abs() < 1e-4 || x.abs() >= 1e15) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

fn mem(bytes: f64) -> String {
    if bytes >= u64::MAX as f64 {
        format!("more than {}", human(u64::MAX))
    } else {
        human(bytes as u64)
    }
}

/// The threads allowed on this machine: [`THREADS_PER_CORE`] per core, at most
/// [`MAX_THREADS`].
pub fn max_threads() -> usize {
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    (THREADS_PER_CORE * cores).min(MAX_THREADS)
}

/// Refuses a count past its cap, naming the cap and what the count would need. `report_grid`
/// is the objective map's points per axis.
pub fn check_counts(studies: &[Study], threads: usize, report_grid: usize) -> Result<(), String> {
    let limit = max_threads();
    if threads > limit {
        return Err(format!(
            "--threads {threads} is above the limit of {limit} ({THREADS_PER_CORE} per core on \
             this machine's {} cores, {MAX_THREADS} at most): each thread holds an FMU instance \
             and reserves a 2 MiB stack, {} of address space for {threads}",
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1),
            mem(threads as f64 * 2.0 * 1048576.0)
        ));
    }
    if report_grid > MAX_REPORT_GRID {
        let points = report_grid as f64 * report_grid as f64;
        return Err(format!(
            "--report-grid {report_grid} is above the limit of {MAX_REPORT_GRID} points per axis: \
             its objective map is {} simulations and its points alone would need {} of memory",
            count(points),
            mem(points * map_point_bytes(1.0))
        ));
    }
    // Every study has the same GA settings and window; only the floor differs.
    let Some(s) = studies.first() else {
        return Ok(());
    };
    let g = &s.ga;
    let p = s.params.len() as f64;
    if g.population > MAX_POPULATION {
        return Err(format!(
            "--population {} is above the limit of {MAX_POPULATION} candidates: one \
             generation's candidates alone would need {} of memory",
            g.population,
            mem(g.population as f64 * generation_bytes(p))
        ));
    }
    if g.generations > MAX_GENERATIONS {
        return Err(format!(
            "--generations {} is above the limit of {MAX_GENERATIONS}: its record of each \
             generation alone would need {} of memory, and its candidate cache up to {}",
            g.generations,
            mem(record_bytes(g.generations as f64)),
            mem(cache_bytes(s, outputs_of(s))),
        ));
    }
    let n = steps(s);
    if n > MAX_STEPS {
        return Err(format!(
            "--stop-time {} / --step {} is {} communication steps, above the limit of {} \
             steps: the floor's samples alone would need {} of memory, the time histories of \
             {TRACED} outputs {}",
            number(s.simulation.stop_time),
            number(s.step),
            count(n),
            count(MAX_STEPS),
            mem(floor_bytes(n)),
            mem(histories_bytes(n, TRACED as f64))
        ));
    }
    Ok(())
}

/// One generation's candidates, held a few times over: the population, the batch asked
/// for, the children, the copies sent to the workers.
fn generation_bytes(params: f64) -> f64 {
    6.0 * vec_bytes(params)
}

/// Each generation's record (6 numbers).
fn record_bytes(generations: f64) -> f64 {
    48.0 * (generations + 1.0)
}

/// The candidate cache at its largest: one entry per candidate evaluated (every one distinct
/// at worst), its key and its outcome with one value per objective output, in a hash map.
fn cache_bytes(s: &Study, outputs: f64) -> f64 {
    let p = s.params.len() as f64;
    let candidates = s.ga.population as f64 * (s.ga.generations as f64 + 1.0) + 2.0;
    candidates * (vec_bytes(p) + 8.0 + vec_bytes(outputs) + 16.0)
}

/// The floor's samples and their slopes: four values per step.
fn floor_bytes(steps: f64) -> f64 {
    4.0 * 8.0 * (steps + 1.0)
}

/// The time histories of `traced` outputs, passive and optimum, and the time column.
fn histories_bytes(steps: f64, traced: f64) -> f64 {
    8.0 * (steps + 1.0) * (1.0 + 2.0 * traced)
}

/// One point of the objective map: its two coordinates (twice, the copy sent to a worker),
/// its outcome and its value.
fn map_point_bytes(outputs: f64) -> f64 {
    2.0 * vec_bytes(2.0) + vec_bytes(outputs) + 16.0 + 8.0
}

fn outputs_of(s: &Study) -> f64 {
    s.objective.outputs().len() as f64
}

/// What a study's settings need, by part.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Needs {
    pub ga: f64,
    pub floor: f64,
    pub histories: f64,
    pub map: f64,
}

/// The memory `study` needs on the FMU described by `md`: the GA's candidates, records and
/// cache, the floor, the time histories of the outputs traced (at most the objective's and
/// the FMU's Real outputs, [`TRACED`] of them or the objective's if more, and the weighted
/// signals as they are and weighted) and, with a report, the objective map of `report_grid`²
/// points.
pub fn needs(study: &Study, md: &ModelDescription, report_grid: Option<usize>) -> Needs {
    let objective = study.objective.outputs();
    let others = md
        .variables
        .iter()
        .filter(|v| v.is_real && v.causality == Causality::Output && !objective.contains(&v.name))
        .count();
    // Each weighted signal adds four columns (as it is and weighted, passive and optimum),
    // two traced outputs' worth, and a copy of the time column.
    let weighted = study.objective.expr.weighted_signals().len() as f64;
    let traced = (objective.len() + others).min(TRACED.max(objective.len())) as f64
        + 2.0 * weighted
        + if weighted > 0.0 { 0.5 } else { 0.0 };
    let n = steps(study);
    let g = &study.ga;
    let outputs = objective.len() as f64;
    let map = match report_grid {
        Some(grid) if study.params.len() == 2 => {
            grid as f64 * grid as f64 * map_point_bytes(outputs)
        }
        _ => 0.0,
    };
    Needs {
        ga: g.population as f64 * generation_bytes(study.params.len() as f64)
            + record_bytes(g.generations as f64)
            + cache_bytes(study, outputs),
        floor: floor_bytes(n),
        histories: histories_bytes(n, traced),
        map,
    }
}

/// Refuses studies whose settings would need more than `max_memory`. Studies run one after
/// another; with a report, each study's histories are kept for it to the end.
pub fn check_memory(
    studies: &[Study],
    md: &ModelDescription,
    report_grid: Option<usize>,
    max_memory: u64,
) -> Result<(), String> {
    let mut kept = 0.0;
    for s in studies {
        let n = needs(s, md, report_grid);
        // Two floors at once at most (the GA's and the analysis' own).
        let total = kept + n.ga.max(n.map) + 2.0 * n.floor + n.histories;
        if total > max_memory as f64 {
            let mut parts = vec![format!(
                "the GA's candidates and cache {} (--population {}, --generations {})",
                mem(n.ga),
                s.ga.population,
                s.ga.generations
            )];
            parts.push(format!(
                "the floor {} and the time histories {} ({} steps)",
                mem(2.0 * n.floor),
                mem(n.histories),
                count(steps(s))
            ));
            if n.map > 0.0 {
                parts.push(format!("the objective map {}", mem(n.map)));
            }
            if kept > 0.0 {
                parts.push(format!("earlier studies' histories {}", mem(kept)));
            }
            return Err(format!(
                "study {} would need about {} of memory, more than the limit of {} \
                 (--max-memory): {}; lower the settings or pass --max-memory BYTES",
                s.name,
                mem(total),
                human(max_memory),
                parts.join(", ")
            ));
        }
        if report_grid.is_some() {
            kept += n.histories;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_take_powers_of_1024() {
        assert_eq!(bytes("2G"), Ok(2 << 30));
        assert_eq!(bytes("512M"), Ok(512 << 20));
        assert_eq!(bytes("1.5K"), Ok(1536));
        assert_eq!(bytes("1GiB"), Ok(1 << 30));
        assert_eq!(bytes("1234"), Ok(1234));
        assert!(bytes("lots")
            .unwrap_err()
            .contains("expected a size in bytes"));
    }

    #[test]
    fn human_sizes() {
        assert_eq!(human(1 << 30), "1 GiB");
        assert_eq!(human(1536), "1.5 KiB");
        assert_eq!(human(12), "12 bytes");
    }
}
