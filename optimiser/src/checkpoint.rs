//! Checkpoints, so a killed run can be resumed (`optimiser --resume OUT`) and end exactly as
//! if it had not been stopped.
//!
//! - `OUT/run.json`: the run's command line and working folder, written before the first
//!   simulation; `--resume` parses that command line again.
//! - `OUT/NAME.checkpoint.json`: study NAME's state after its last complete generation: the
//!   GA's population, scores, random-number position and best-score history (for NSGA-II,
//!   under `nsga2`, its members with their fronts and crowding distances, its archive, its
//!   per-generation records and the hypervolume's reference point), the loop's
//!   records and counts, and the evaluations made so far (every candidate simulated, with its
//!   outcome) with the failure counts and examples. Written atomically after every
//!   generation, and once more when the study is finished (then with the points scored after
//!   the GA, and `finished`). A kill loses at most the generation in progress; the file is
//!   synced to disk at most once a second ([`SYNC_EVERY`]) and at the end, so a power cut
//!   loses at most about a second more. Every `f64` is stored as its bit pattern (a JSON integer), so
//!   NaN, ±inf and every last bit come back as they were.

use crate::atomic;
use crate::evaluate::{Evaluation, Outcome};
use crate::ga::nsga2::{self, Member, Nsga2State};
use crate::ga::rng::RngState;
use crate::ga::{GaState, Progress, Record};
use serde::{Deserialize, Serialize};
use serde_json::value::RawValue;
use std::collections::BTreeMap;
use std::ffi::OsString;
use std::io;
use std::path::{Path, PathBuf};

/// Bumped on any change to the files' layout.
pub const FORMAT: u32 = 1;

/// Least time between two checkpoints synced to disk (waiting for the disk after every
/// generation would slow a quick study many times over).
pub const SYNC_EVERY: std::time::Duration = std::time::Duration::from_secs(1);

/// Every candidate simulated and its outcome, by the bit patterns of its values, in the
/// order they were simulated. Entries are added, never changed: [`Writer`] serialises each
/// once.
pub type Cache = indexmap::IndexMap<Vec<u64>, Outcome>;

/// A study's state between generations, as the run uses it.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    /// The algorithm's state and the loop's progress.
    pub search: Search,
    /// Outcome of every candidate simulated, by the bit patterns of its values.
    pub cache: Cache,
    pub simulations: usize,
    pub failures: usize,
    pub failure_examples: Vec<String>,
    /// The algorithm has ended and the points after it (optimum, passive, reference) are
    /// scored.
    pub finished: bool,
}

/// A study's state as a checkpoint writes it, the evaluations borrowed from the run.
#[derive(Debug)]
pub struct Snapshot<'a> {
    pub search: &'a Search,
    pub cache: &'a Cache,
    pub simulations: usize,
    pub failures: usize,
    pub failure_examples: &'a [String],
    pub finished: bool,
}

impl State {
    /// This state as [`Writer::save`] takes it.
    pub fn snapshot(&self) -> Snapshot<'_> {
        Snapshot {
            search: &self.search,
            cache: &self.cache,
            simulations: self.simulations,
            failures: self.failures,
            failure_examples: &self.failure_examples,
            finished: self.finished,
        }
    }
}

/// The algorithm's state with the executor's progress, for either algorithm.
#[derive(Clone, Debug, PartialEq)]
pub enum Search {
    /// One objective: the GA.
    Ga(GaState, Progress<Record>),
    /// Several objectives: NSGA-II.
    Nsga2(Nsga2State, Progress<nsga2::Record>),
}

impl Search {
    /// Generations completed after the initial population.
    pub fn generation(&self) -> usize {
        match self {
            Search::Ga(g, _) => g.history.len().saturating_sub(1),
            Search::Nsga2(n, _) => n.told.saturating_sub(1),
        }
    }
}

/// `OUT/NAME.checkpoint.json`.
pub fn path(out: &Path, study: &str) -> PathBuf {
    out.join(format!("{study}.checkpoint.json"))
}

/// `OUT/run.json`.
pub fn run_path(out: &Path) -> PathBuf {
    out.join("run.json")
}

/// What a checkpoint's scores were computed from: the study's settings and the bytes it
/// read. A checkpoint is resumed only against the same.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Fingerprint {
    /// The study's settings as its results give them.
    pub settings: String,
    /// SHA-256 of the FMU (or SSP) archive.
    pub fmu_sha256: String,
    /// SHA-256 of a CSV floor's samples, for a study that has one.
    pub floor_sha256: Option<String>,
}

#[derive(Serialize, Deserialize)]
struct StudyFile<E = Entry> {
    format: u32,
    /// The study's settings as its results give them, to refuse a checkpoint of another study.
    study: String,
    /// The FMU's SHA-256 (absent in checkpoints of earlier versions).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    fmu_sha256: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    floor_sha256: Option<String>,
    finished: bool,
    generation: usize,
    population: Vec<Vec<u64>>,
    scores: Vec<u64>,
    /// Each candidate's constraint violation beside its score.
    #[serde(default)]
    violations: Vec<u64>,
    history: Vec<u64>,
    #[serde(default)]
    history_violations: Vec<u64>,
    rng_seed: String,
    rng_stream: u64,
    /// ChaCha8's position in 32-bit words, in decimal (a 128-bit number).
    rng_word_pos: String,
    evaluations: usize,
    elapsed: u64,
    records: Vec<RecordBits>,
    simulations: usize,
    failures: usize,
    failure_examples: Vec<String>,
    /// Sorted by `x`, so the same state gives the same file ([`Entry`]s; written from their
    /// JSON text, kept by [`Writer`]).
    evaluated: Vec<E>,
    /// NSGA-II's own state (a study of several objectives).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    nsga2: Option<Nsga2File>,
}

#[derive(Serialize, Deserialize)]
struct Nsga2File {
    members: Vec<MemberBits>,
    front: Vec<usize>,
    crowding: Vec<u64>,
    told: usize,
    archive: Vec<MemberBits>,
    records: Vec<ParetoRecordBits>,
    reference: Option<Vec<u64>>,
}

#[derive(Serialize, Deserialize)]
struct MemberBits {
    x: Vec<u64>,
    objectives: Vec<u64>,
    violation: u64,
}

impl MemberBits {
    fn of(m: &Member) -> MemberBits {
        MemberBits {
            x: bits(&m.x),
            objectives: bits(&m.objectives),
            violation: m.violation.to_bits(),
        }
    }

    fn member(&self) -> Member {
        Member {
            x: floats(&self.x),
            objectives: floats(&self.objectives),
            violation: f64::from_bits(self.violation),
        }
    }
}

#[derive(Serialize, Deserialize)]
struct ParetoRecordBits {
    generation: usize,
    front: usize,
    feasible: usize,
    hypervolume: u64,
    evaluations: usize,
    time: u64,
}

impl Nsga2File {
    fn of(n: &Nsga2State, records: &[nsga2::Record]) -> Nsga2File {
        Nsga2File {
            members: n.members.iter().map(MemberBits::of).collect(),
            front: n.front.clone(),
            crowding: bits(&n.crowding),
            told: n.told,
            archive: n.archive.iter().map(MemberBits::of).collect(),
            records: records
                .iter()
                .map(|r| ParetoRecordBits {
                    generation: r.generation,
                    front: r.front,
                    feasible: r.feasible,
                    hypervolume: r.hypervolume.to_bits(),
                    evaluations: r.evaluations,
                    time: r.time.to_bits(),
                })
                .collect(),
            reference: n.reference.as_deref().map(bits),
        }
    }

    /// NSGA-II's state (with the random-number position kept in the shared fields) and its
    /// records.
    fn state(&self, rng: RngState) -> (Nsga2State, Vec<nsga2::Record>) {
        let state = Nsga2State {
            members: self.members.iter().map(MemberBits::member).collect(),
            front: self.front.clone(),
            crowding: floats(&self.crowding),
            rng,
            told: self.told,
            archive: self.archive.iter().map(MemberBits::member).collect(),
            reference: self.reference.as_deref().map(floats),
        };
        let records = self
            .records
            .iter()
            .map(|r| nsga2::Record {
                generation: r.generation,
                front: r.front,
                feasible: r.feasible,
                hypervolume: f64::from_bits(r.hypervolume),
                evaluations: r.evaluations,
                time: f64::from_bits(r.time),
            })
            .collect();
        (state, records)
    }
}

fn record_bits(r: &Record) -> RecordBits {
    RecordBits {
        generation: r.generation,
        best: r.best.to_bits(),
        mean: r.mean.to_bits(),
        worst: r.worst.to_bits(),
        violation: r.violation.to_bits(),
        feasible: r.feasible,
        evaluations: r.evaluations,
        time: r.time.to_bits(),
    }
}

#[derive(Serialize, Deserialize)]
struct RecordBits {
    generation: usize,
    best: u64,
    mean: u64,
    worst: u64,
    #[serde(default)]
    violation: u64,
    #[serde(default)]
    feasible: usize,
    evaluations: usize,
    time: u64,
}

#[derive(Serialize, Deserialize)]
struct Entry {
    x: Vec<u64>,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    objective: Option<u64>,
    #[serde(skip_serializing_if = "Vec::is_empty", default)]
    terms: Vec<u64>,
    #[serde(skip_serializing_if = "Vec::is_empty", default)]
    metrics: Vec<u64>,
    #[serde(skip_serializing_if = "Vec::is_empty", default)]
    objectives: Vec<u64>,
    #[serde(skip_serializing_if = "Vec::is_empty", default)]
    constraints: Vec<u64>,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    error: Option<String>,
}

fn entry(x: &[u64], o: &Outcome) -> Entry {
    match o {
        Ok(e) => Entry {
            x: x.to_vec(),
            objective: Some(e.objective.to_bits()),
            terms: bits(&e.terms),
            metrics: bits(&e.metrics),
            objectives: bits(&e.objectives),
            constraints: bits(&e.constraints),
            error: None,
        },
        Err(why) => Entry {
            x: x.to_vec(),
            objective: None,
            terms: vec![],
            metrics: vec![],
            objectives: vec![],
            constraints: vec![],
            error: Some(why.clone()),
        },
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn floats(v: &[u64]) -> Vec<f64> {
    v.iter().map(|&b| f64::from_bits(b)).collect()
}

fn invalid(path: &Path, what: impl std::fmt::Display) -> io::Error {
    io::Error::new(
        io::ErrorKind::InvalidData,
        format!("{}: {what}", path.display()),
    )
}

/// Writes one study's checkpoints (a writer for each study: it keeps what it wrote of that
/// study's cache). A study rewrites its whole state after every generation, and most of it
/// is the evaluations, which only grow (2.3 MB after 100 generations of 100): each is
/// serialised once, the first time it is saved, and kept as its JSON text, in the file's
/// order (by `x`).
#[derive(Debug, Default)]
pub struct Writer {
    evaluated: BTreeMap<Vec<u64>, Box<RawValue>>,
    /// How many of the cache's first entries `evaluated` holds.
    taken: usize,
    /// The size of the last file written (bytes).
    written: usize,
}

impl Writer {
    /// Writes the state `s` of the study fingerprinted `settings` to `path`, atomically;
    /// synced to disk when `sync`.
    pub fn save(
        &mut self,
        path: &Path,
        settings: &Fingerprint,
        s: &Snapshot,
        sync: bool,
    ) -> io::Result<()> {
        for (x, o) in s.cache.get_range(self.taken..).into_iter().flatten() {
            let text = serde_json::value::to_raw_value(&entry(x, o)).map_err(io::Error::other)?;
            self.evaluated.insert(x.clone(), text);
        }
        self.taken = s.cache.len();
        // Room for the file with a generation's growth (a capacity only: any will do).
        self.written = write(
            path,
            settings,
            s,
            self.evaluated.values().map(|v| &**v).collect(),
            self.written + self.written / 8,
            sync,
        )?;
        Ok(())
    }
}

/// The state `s` with its evaluations `evaluated` (as [`Entry`]s, sorted by `x`) written to
/// `path`, in a buffer of `size_hint` bytes to start with; returns the file's size.
fn write(
    path: &Path,
    settings: &Fingerprint,
    s: &Snapshot,
    evaluated: Vec<&RawValue>,
    size_hint: usize,
    sync: bool,
) -> io::Result<usize> {
    // NSGA-II keeps its random-number position, count of evaluations and time in the
    // shared fields, its own state under `nsga2`, the GA's fields empty.
    let none = GaState {
        population: vec![],
        scores: vec![],
        violations: vec![],
        rng: match s.search {
            Search::Ga(g, _) => g.rng.clone(),
            Search::Nsga2(n, _) => n.rng.clone(),
        },
        history: vec![],
        history_violations: vec![],
    };
    let (ga, evaluations, elapsed, records, nsga2) = match s.search {
        Search::Ga(g, p) => (
            g,
            p.evaluations,
            p.elapsed,
            p.records.iter().map(record_bits).collect(),
            None,
        ),
        Search::Nsga2(n, p) => (
            &none,
            p.evaluations,
            p.elapsed,
            vec![],
            Some(Nsga2File::of(n, &p.records)),
        ),
    };
    let file = StudyFile {
        format: FORMAT,
        study: settings.settings.clone(),
        fmu_sha256: Some(settings.fmu_sha256.clone()),
        floor_sha256: settings.floor_sha256.clone(),
        finished: s.finished,
        generation: s.search.generation(),
        population: ga.population.iter().map(|x| bits(x)).collect(),
        scores: bits(&ga.scores),
        violations: bits(&ga.violations),
        history: bits(&ga.history),
        history_violations: bits(&ga.history_violations),
        rng_seed: ga.rng.seed.iter().map(|b| format!("{b:02x}")).collect(),
        rng_stream: ga.rng.stream,
        rng_word_pos: ga.rng.word_pos.to_string(),
        evaluations,
        elapsed: elapsed.to_bits(),
        records,
        simulations: s.simulations,
        failures: s.failures,
        failure_examples: s.failure_examples.to_vec(),
        evaluated,
        nsga2,
    };
    // Room for the whole file at once: grown by doubling, a file of megabytes would be
    // copied about twice over.
    let mut text = Vec::with_capacity(size_hint);
    serde_json::to_writer(&mut text, &file).map_err(io::Error::other)?;
    text.push(b'\n');
    atomic::write_bytes_synced(path, &text, sync)?;
    Ok(text.len())
}

/// Reads the state at `path`; `Ok(None)` when there is no such file. Fails when the file
/// cannot be read or is of another format, or of a study with settings other than
/// `settings`, or of another FMU or CSV floor.
pub fn load(path: &Path, settings: &Fingerprint) -> io::Result<Option<State>> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(invalid(path, e)),
    };
    let f: StudyFile = serde_json::from_str(&text).map_err(|e| invalid(path, e))?;
    if f.format != FORMAT {
        return Err(invalid(
            path,
            format!("checkpoint format {}: expected {FORMAT}", f.format),
        ));
    }
    if f.study != settings.settings {
        return Err(invalid(
            path,
            "the checkpoint is of a study with other settings than this run's",
        ));
    }
    if let Some(then) = f.fmu_sha256.as_ref().filter(|h| **h != settings.fmu_sha256) {
        return Err(invalid(
            path,
            format!(
                "the FMU changed since the checkpoint (SHA-256 {then} then, {} now): its \
                 cached scores are of another model; run the study again without --resume",
                settings.fmu_sha256
            ),
        ));
    }
    if f.fmu_sha256.is_some() && f.floor_sha256 != settings.floor_sha256 {
        return Err(invalid(
            path,
            "the CSV floor's data changed since the checkpoint: its cached scores are of \
             another floor; run the study again without --resume",
        ));
    }
    let seed_bytes: Option<Vec<u8>> = (0..f.rng_seed.len())
        .step_by(2)
        .map(|i| {
            f.rng_seed
                .get(i..i + 2)
                .and_then(|h| u8::from_str_radix(h, 16).ok())
        })
        .collect();
    let seed: [u8; 32] = seed_bytes
        .and_then(|v| v.try_into().ok())
        .ok_or_else(|| invalid(path, "rng_seed: expected 64 hexadecimal digits"))?;
    let word_pos: u128 = f
        .rng_word_pos
        .parse()
        .map_err(|_| invalid(path, "rng_word_pos: expected a whole number"))?;
    let cache = f
        .evaluated
        .into_iter()
        .map(|e| {
            let o = match (e.objective, e.error) {
                (Some(obj), None) => Ok(Evaluation {
                    objective: f64::from_bits(obj),
                    terms: floats(&e.terms),
                    metrics: floats(&e.metrics),
                    objectives: floats(&e.objectives),
                    constraints: floats(&e.constraints),
                }),
                (None, Some(why)) => Err(why),
                _ => {
                    return Err(invalid(
                        path,
                        "an evaluation has both or neither of objective and error",
                    ))
                }
            };
            Ok((e.x, o))
        })
        .collect::<io::Result<Cache>>()?;
    let rng = RngState {
        seed,
        stream: f.rng_stream,
        word_pos,
    };
    let search = match &f.nsga2 {
        Some(n) => {
            let (state, records) = n.state(rng);
            Search::Nsga2(
                state,
                Progress {
                    evaluations: f.evaluations,
                    records,
                    elapsed: f64::from_bits(f.elapsed),
                },
            )
        }
        None => Search::Ga(
            GaState {
                population: f.population.iter().map(|x| floats(x)).collect(),
                violations: if f.violations.is_empty() {
                    vec![0.0; f.scores.len()]
                } else {
                    floats(&f.violations)
                },
                scores: floats(&f.scores),
                rng,
                history_violations: if f.history_violations.is_empty() {
                    vec![0.0; f.history.len()]
                } else {
                    floats(&f.history_violations)
                },
                history: floats(&f.history),
            },
            Progress {
                evaluations: f.evaluations,
                records: f
                    .records
                    .iter()
                    .map(|r| Record {
                        generation: r.generation,
                        best: f64::from_bits(r.best),
                        mean: f64::from_bits(r.mean),
                        worst: f64::from_bits(r.worst),
                        violation: f64::from_bits(r.violation),
                        feasible: r.feasible,
                        evaluations: r.evaluations,
                        time: f64::from_bits(r.time),
                    })
                    .collect(),
                elapsed: f64::from_bits(f.elapsed),
            },
        ),
    };
    Ok(Some(State {
        search,
        cache,
        simulations: f.simulations,
        failures: f.failures,
        failure_examples: f.failure_examples,
        finished: f.finished,
    }))
}

/// One command-line argument or path, as text when it is UTF-8 and as bytes otherwise.
#[derive(Serialize, Deserialize, Debug, Clone, PartialEq)]
#[serde(untagged)]
enum Arg {
    Text(String),
    Bytes(Vec<u8>),
}

impl From<&std::ffi::OsStr> for Arg {
    fn from(s: &std::ffi::OsStr) -> Arg {
        match s.to_str() {
            Some(t) => Arg::Text(t.into()),
            None => {
                #[cfg(unix)]
                {
                    use std::os::unix::ffi::OsStrExt;
                    Arg::Bytes(s.as_bytes().to_vec())
                }
                #[cfg(not(unix))]
                Arg::Text(s.to_string_lossy().into_owned())
            }
        }
    }
}

impl From<Arg> for OsString {
    fn from(a: Arg) -> OsString {
        match a {
            Arg::Text(t) => t.into(),
            #[cfg(unix)]
            Arg::Bytes(b) => {
                use std::os::unix::ffi::OsStringExt;
                OsString::from_vec(b)
            }
            #[cfg(not(unix))]
            Arg::Bytes(b) => String::from_utf8_lossy(&b).into_owned().into(),
        }
    }
}

#[derive(Serialize, Deserialize)]
struct RunFile {
    format: u32,
    cwd: Arg,
    args: Vec<Arg>,
}

/// The run's command line (without the program name) and the folder it was given in.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    pub cwd: PathBuf,
    pub args: Vec<OsString>,
}

pub fn save_run(out: &Path, run: &Run) -> io::Result<()> {
    let file = RunFile {
        format: FORMAT,
        cwd: Arg::from(run.cwd.as_os_str()),
        args: run.args.iter().map(|a| Arg::from(a.as_os_str())).collect(),
    };
    let text = serde_json::to_string_pretty(&file).map_err(io::Error::other)?;
    atomic::write_bytes(&run_path(out), (text + "\n").as_bytes())
}

pub fn load_run(out: &Path) -> io::Result<Run> {
    let path = run_path(out);
    let text = std::fs::read_to_string(&path).map_err(|e| invalid(&path, e))?;
    let f: RunFile = serde_json::from_str(&text).map_err(|e| invalid(&path, e))?;
    if f.format != FORMAT {
        return Err(invalid(
            &path,
            format!("format {}: expected {FORMAT}", f.format),
        ));
    }
    Ok(Run {
        cwd: OsString::from(f.cwd).into(),
        args: f.args.into_iter().map(OsString::from).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_state_comes_back_bit_for_bit() {
        let odd = [
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            -0.0,
            5e-324,
            0.1 + 0.2,
            1.0 / 3.0,
        ];
        let mut cache = Cache::new();
        cache.insert(
            bits(&[0.1, 2.0]),
            Ok(Evaluation {
                objective: odd[5],
                terms: odd.to_vec(),
                metrics: odd[2..].to_vec(),
                objectives: vec![odd[5], odd[0]],
                constraints: odd[3..5].to_vec(),
            }),
        );
        cache.insert(
            bits(&[f64::NAN, -0.0]),
            Err("fmi2DoStep returned fmi2Error".into()),
        );
        let ga = GaState {
            population: vec![odd[..3].to_vec(), odd[3..6].to_vec()],
            scores: vec![odd[1], odd[6]],
            violations: vec![0.0, odd[4]],
            rng: RngState {
                seed: std::array::from_fn(|i| (i * 37 % 256) as u8),
                stream: u64::MAX - 3,
                word_pos: (1u128 << 100) + 12345,
            },
            history: vec![odd[6], odd[4]],
            history_violations: vec![odd[2], 0.0],
        };
        let s = State {
            search: Search::Ga(
                ga.clone(),
                Progress {
                    evaluations: 77,
                    records: vec![Record {
                        generation: 1,
                        best: odd[6],
                        mean: odd[1],
                        worst: odd[0],
                        violation: odd[3],
                        feasible: 1,
                        evaluations: 77,
                        time: 0.123456789,
                    }],
                    elapsed: 2.5e-7,
                },
            ),
            cache,
            simulations: 60,
            failures: 1,
            failure_examples: vec!["at (NaN, -0): worker killed by SIGSEGV".into()],
            finished: true,
        };
        let dir = tempfile::tempdir().unwrap();
        let p = path(dir.path(), "sine");
        let fp = |settings: &str, fmu: &str, floor: Option<&str>| Fingerprint {
            settings: settings.into(),
            fmu_sha256: fmu.into(),
            floor_sha256: floor.map(String::from),
        };
        let this = fp("{\"seed\":1}", "a1", Some("f1"));
        Writer::default()
            .save(&p, &this, &s.snapshot(), true)
            .unwrap();
        let back = load(&p, &this).unwrap().unwrap();
        // NaN != NaN: compare bit patterns through a second save.
        Writer::default()
            .save(
                &dir.path().join("again.json"),
                &this,
                &back.snapshot(),
                false,
            )
            .unwrap();
        assert_eq!(
            std::fs::read(&p).unwrap(),
            std::fs::read(dir.path().join("again.json")).unwrap()
        );
        let Search::Ga(back_ga, back_progress) = &back.search else {
            panic!("a GA's checkpoint came back as NSGA-II's")
        };
        assert_eq!(bits(&back_ga.population[0]), bits(&ga.population[0]));
        assert_eq!(back_ga.rng, ga.rng);
        assert_eq!(back_progress.records[0].worst.to_bits(), f64::NAN.to_bits());
        assert_eq!(back_progress.elapsed, 2.5e-7);
        assert_eq!(back.cache.len(), 2);
        assert_eq!(back.failure_examples, s.failure_examples);
        // Another study's checkpoint, a missing one, a broken one.
        let e = load(&p, &fp("{\"seed\":2}", "a1", Some("f1")))
            .unwrap_err()
            .to_string();
        assert!(e.contains("other settings"), "{e}");
        // Another FMU, another CSV floor: refused, saying which.
        let e = load(&p, &fp("{\"seed\":1}", "b2", Some("f1")))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("the FMU changed") && e.contains("a1 then, b2 now"),
            "{e}"
        );
        let e = load(&p, &fp("{\"seed\":1}", "a1", Some("f2")))
            .unwrap_err()
            .to_string();
        assert!(e.contains("CSV floor's data changed"), "{e}");
        assert!(load(&dir.path().join("none.json"), &this)
            .unwrap()
            .is_none());
        std::fs::write(&p, "{\"format\": 1").unwrap();
        assert!(load(&p, &this).is_err());

        // NSGA-II's state: members with +inf objectives (failed) and NaN crowding come back
        // bit for bit, beside the random-number position and counts in the shared fields.
        let member = |k: usize| Member {
            x: vec![odd[k], odd[(k + 1) % 7]],
            objectives: vec![odd[(k + 2) % 7], odd[(k + 3) % 7]],
            violation: odd[(k + 4) % 7].abs(),
        };
        let nsga = Nsga2State {
            members: (0..4).map(member).collect(),
            front: vec![0, 0, 1, 3],
            crowding: vec![f64::INFINITY, odd[5], f64::NAN, 0.0],
            rng: ga.rng.clone(),
            told: 6,
            archive: vec![member(5), member(6)],
            reference: Some(vec![odd[5], 1.1]),
        };
        let progress = Progress {
            evaluations: 31,
            records: vec![nsga2::Record {
                generation: 5,
                front: 2,
                feasible: 3,
                hypervolume: f64::NAN,
                evaluations: 31,
                time: odd[6],
            }],
            elapsed: 1.75,
        };
        let n = State {
            search: Search::Nsga2(nsga.clone(), progress.clone()),
            finished: false,
            ..s.clone()
        };
        let q = path(dir.path(), "pareto");
        Writer::default()
            .save(&q, &this, &n.snapshot(), false)
            .unwrap();
        let Search::Nsga2(back_state, back_progress) = load(&q, &this).unwrap().unwrap().search
        else {
            panic!("NSGA-II's checkpoint came back as a GA's")
        };
        let key = |m: &[Member]| -> Vec<Vec<u64>> {
            m.iter()
                .map(|m| {
                    bits(&m.x)
                        .into_iter()
                        .chain(bits(&m.objectives))
                        .chain([m.violation.to_bits()])
                        .collect()
                })
                .collect()
        };
        assert_eq!(key(&back_state.members), key(&nsga.members));
        assert_eq!(key(&back_state.archive), key(&nsga.archive));
        assert_eq!(bits(&back_state.crowding), bits(&nsga.crowding));
        assert_eq!(
            (back_state.front, back_state.rng, back_state.told),
            (nsga.front, nsga.rng, nsga.told)
        );
        assert_eq!(
            back_progress.records[0].hypervolume.to_bits(),
            f64::NAN.to_bits()
        );
        assert_eq!(back_progress.records[0].time.to_bits(), odd[6].to_bits());
        assert_eq!(
            (
                back_progress.evaluations,
                back_progress.elapsed,
                back_state.reference
            ),
            (31, 1.75, nsga.reference)
        );
        let text = std::fs::read_to_string(&q).unwrap();
        assert!(text.contains("\"generation\":5"), "{text}");
        // A GA's checkpoint has no NSGA-II part.
        assert!(!std::fs::read_to_string(dir.path().join("again.json"))
            .unwrap()
            .contains("nsga2"));
    }

    #[test]
    fn a_writer_that_saved_part_of_the_evaluations_writes_what_a_new_one_writes() {
        let evaluation = |v: f64| {
            Ok(Evaluation {
                objective: v,
                terms: vec![v],
                metrics: vec![v, -v / 3.0],
                objectives: vec![v],
                constraints: vec![],
            })
        };
        let mut s = State {
            search: Search::Ga(
                GaState {
                    population: vec![vec![0.25, 7.0]],
                    scores: vec![0.5],
                    violations: vec![0.0],
                    rng: RngState {
                        seed: [7; 32],
                        stream: 3,
                        word_pos: 99,
                    },
                    history: vec![0.5],
                    history_violations: vec![0.0],
                },
                Progress::default(),
            ),
            cache: Cache::new(),
            simulations: 0,
            failures: 0,
            failure_examples: vec![],
            finished: false,
        };
        let dir = tempfile::tempdir().unwrap();
        let (old, new) = (dir.path().join("old.json"), dir.path().join("new.json"));
        let fp = Fingerprint {
            settings: "{}".into(),
            fmu_sha256: "ab".into(),
            floor_sha256: None,
        };
        let mut writer = Writer::default();
        // Three generations' evaluations, each sorting among the earlier ones, one failed.
        let generations: [&[(f64, f64)]; 3] = [
            &[(5.0, 1.5), (2.0, 0.75)],
            &[(9.0, 3.0), (0.5, 0.125), (3.0, f64::NAN)],
            &[(4.0, 2.5)],
        ];
        for (g, entries) in generations.iter().enumerate() {
            for &(x, v) in *entries {
                let outcome = if v.is_nan() {
                    Err(format!("failed at {x}"))
                } else {
                    evaluation(v)
                };
                s.cache.insert(bits(&[x, -x]), outcome);
            }
            s.simulations = s.cache.len();
            writer.save(&old, &fp, &s.snapshot(), false).unwrap();
            Writer::default()
                .save(&new, &fp, &s.snapshot(), false)
                .unwrap();
            let text = std::fs::read_to_string(&old).unwrap();
            assert_eq!(
                text,
                std::fs::read_to_string(&new).unwrap(),
                "generation {g}"
            );
            let back = load(&old, &fp).unwrap().unwrap();
            assert_eq!(back.cache.len(), s.cache.len());
            for (x, o) in &s.cache {
                assert_eq!(back.cache.get(x), Some(o), "{x:?} in generation {g}");
            }
            // In the file, sorted by the values' bits.
            let xs: Vec<&Vec<u64>> = back.cache.keys().collect();
            assert!(xs.windows(2).all(|w| w[0] < w[1]), "{xs:?}");
        }
    }

    #[test]
    fn the_command_line_comes_back_even_when_not_utf8() {
        let dir = tempfile::tempdir().unwrap();
        #[cfg(unix)]
        let odd: OsString = {
            use std::os::unix::ffi::OsStringExt;
            OsString::from_vec(vec![b'a', 0xff, b'b'])
        };
        #[cfg(not(unix))]
        let odd: OsString = "ab".into();
        let run = Run {
            cwd: PathBuf::from(odd.clone()),
            args: vec!["--fmu".into(), odd, "x y".into(), "".into()],
        };
        save_run(dir.path(), &run).unwrap();
        assert_eq!(load_run(dir.path()).unwrap(), run);
    }
}
