//! MPI ranks as workers (`--engine mpi`, cargo feature `mpi`), under `mpirun` or `srun`.
//!
//! Rank 0 runs the algorithm and is the only one that writes files. For each study it sends
//! every other rank the resolved study ([`crate::resolved::ResolvedStudy`]) and, with
//! `--mpi-send-fmu`, the FMU's bytes (for nodes that do not share rank 0's file system);
//! then it hands out chunks of candidates as ranks become free ([`Ranks::evaluate`]), each
//! rank at most two chunks ahead, chunks shrinking as the batch empties, so a slow node gets
//! less work rather than holding the batch up. Every rank, rank 0 included, simulates its
//! chunks in its own local worker processes ([`Processes`]): an FMU that crashes or hangs on
//! any node costs its candidate only, as on one machine.
//!
//! Messages (tags): [`STUDY`] (rank 0 to all: a JSON header, then the FMU's bytes or
//! nothing), [`BATCH`] (rank 0 to a rank: a [`protocol`] batch frame), [`DONE`] (a rank to
//! rank 0: one [`protocol`] `Done` frame per candidate, in the chunk's order), [`STOP`]
//! (rank 0 to all: the run is over). Values cross as IEEE bit patterns, so outcomes are
//! bit-identical to those of threads or local processes.
//!
//! A rank that dies (SIGKILL, a lost node) ends the job: `mpirun` (or `srun`) notices the
//! process gone, names its rank and kills the others; the last checkpoint, written whole
//! by rank 0 after every generation, is intact, and `--resume` finishes the study.

use super::process::Processes;
use super::protocol::{self, Batch, Reply, Request};
use super::Launch;
use crate::evaluate::Outcome;
use crate::resolved::ResolvedStudy;
use crate::scratch::ScratchDir;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::path::PathBuf;
use std::sync::mpsc;
use std::time::Duration;

/// Rank 0 to every rank: a study to simulate.
pub const STUDY: i32 = 1;
/// Rank 0 to a rank: candidates.
pub const BATCH: i32 = 2;
/// A rank to rank 0: the outcomes of its oldest chunk.
pub const DONE: i32 = 3;
/// Rank 0 to every rank: the run is over.
pub const STOP: i32 = 4;

/// Chunks a rank may hold at once: the one it simulates and the next, so it never waits
/// for rank 0 between chunks.
const AHEAD: usize = 2;

/// What a rank needs besides the study to simulate it.
#[derive(Serialize, Deserialize)]
struct Header {
    /// [`ResolvedStudy`] as JSON.
    study: String,
    echo_log: bool,
    /// Longest one simulation may take, s.
    timeout: Option<f64>,
    /// Local worker processes per rank.
    workers: usize,
    /// Length of the FMU's bytes after the header (0: open the study's path).
    fmu_bytes: u64,
}

/// Waits for the next message from rank 0 without spinning a core: OpenMPI's blocking
/// probe busy-polls, which on an oversubscribed node takes the CPU from the simulations.
fn next_message(
    world: &SimpleCommunicator,
    root: i32,
) -> (mpi::point_to_point::Message, mpi::point_to_point::Status) {
    let mut pause = Duration::from_micros(5);
    loop {
        if let Some(m) = world.process_at_rank(root).immediate_matched_probe() {
            return m;
        }
        std::thread::sleep(pause);
        pause = (pause * 2).min(Duration::from_millis(1));
    }
}

/// Runs this process as MPI rank `world.rank() > 0`: simulates what rank 0 sends until it
/// says stop. Returns the exit code.
pub fn serve(world: &SimpleCommunicator) -> u8 {
    let me = world.rank();
    eprintln!(
        "optimiser: MPI rank {me} of {} (pid {}) serving rank 0",
        world.size(),
        std::process::id()
    );
    // The study's local workers, or why there are none; the FMU's copy when it was sent.
    let mut pool: Result<Processes, String> = Err("no study received".into());
    let mut _copy: Option<ScratchDir> = None;
    loop {
        let probed = next_message(world, 0);
        let tag = probed.1.tag();
        let (payload, _) = probed.matched_receive_vec::<u8>();
        match tag {
            STUDY => {
                drop(std::mem::replace(&mut pool, Err(String::new())));
                let (p, c) = match study(&payload) {
                    Ok((p, c)) => (Ok(p), c),
                    Err(e) => (Err(format!("MPI rank {me}: {e}")), None),
                };
                pool = p;
                _copy = c;
            }
            BATCH => {
                let batch = match Request::decode(&payload) {
                    Ok(Request::Batch(b)) => b,
                    _ => {
                        eprintln!("optimiser: MPI rank {me}: a message that is no batch");
                        world.abort(1);
                    }
                };
                let xs: Vec<Vec<f64>> = batch.candidates.iter().map(|c| c.1.clone()).collect();
                let outcomes = match &mut pool {
                    Ok(p) => p.evaluate(&xs),
                    Err(why) => vec![Err(why.clone()); xs.len()],
                };
                let mut answer = vec![];
                for ((id, _), outcome) in batch.candidates.into_iter().zip(outcomes) {
                    let r = Reply::Done { id, outcome };
                    protocol::write_frame(&mut answer, &r.encode()).expect("to memory");
                }
                world.process_at_rank(0).send_with_tag(&answer[..], DONE);
            }
            STOP => return 0,
            _ => {
                eprintln!("optimiser: MPI rank {me}: a message of unknown tag {tag}");
                world.abort(1);
            }
        }
    }
}

/// A rank's local workers for the study in `payload`, and the copy of its FMU when the
/// bytes came with it.
fn study(payload: &[u8]) -> Result<(Processes, Option<ScratchDir>), String> {
    let n = payload
        .get(..4)
        .map(|b| u32::from_le_bytes(b.try_into().expect("4 bytes")) as usize)
        .ok_or("a study message without its header")?;
    let header: Header = payload
        .get(4..4 + n)
        .ok_or("a study message shorter than its header")
        .and_then(|h| {
            serde_json::from_slice(h).map_err(|_| "a study header that does not parse")
        })?;
    let mut resolved = ResolvedStudy::from_json(&header.study)?;
    let bytes = &payload[4 + n..];
    if bytes.len() as u64 != header.fmu_bytes {
        return Err(format!(
            "the FMU's bytes: {} received, {} announced",
            bytes.len(),
            header.fmu_bytes
        ));
    }
    let copy = if bytes.is_empty() {
        None
    } else {
        // The same file name, so that the FMU (or SSP) is recognised as it was.
        let dir = ScratchDir::new("optimiser-mpi-fmu-").map_err(|e| e.to_string())?;
        let name = resolved
            .fmu
            .path
            .file_name()
            .map(PathBuf::from)
            .unwrap_or_else(|| "model.fmu".into());
        let path = dir.path().join(name);
        std::fs::write(&path, bytes).map_err(|e| format!("{}: {e}", path.display()))?;
        resolved.fmu.path = path;
        Some(dir)
    };
    // The workers check the hash before they simulate; checking here too names the cause
    // once rather than per candidate.
    resolved.fmu.check()?;
    let launch = Launch::this_process(header.echo_log, header.timeout.map(Duration::from_secs_f64))
        .map_err(|e| format!("cannot find its own executable: {e}"))?;
    Ok((Processes::new(launch, &resolved, header.workers), copy))
}

/// Rank 0's side for one study: its own local workers (on a thread of their own) and every
/// other rank.
pub struct Ranks {
    world: SimpleCommunicator,
    size: usize,
    /// Local workers per rank.
    workers: usize,
    to_local: Option<mpsc::Sender<Vec<Vec<f64>>>>,
    from_local: mpsc::Receiver<Vec<Outcome>>,
    local: Option<std::thread::JoinHandle<()>>,
}

impl Ranks {
    /// Sends `study` to every rank (with the FMU's bytes when `send_fmu`) and starts rank 0's
    /// own workers.
    pub fn new(
        launch: Launch,
        study: &ResolvedStudy,
        workers: usize,
        send_fmu: bool,
    ) -> Result<Ranks, String> {
        let world = SimpleCommunicator::world();
        let size = world.size() as usize;
        if size > 1 {
            let fmu = if send_fmu {
                std::fs::read(&study.fmu.path)
                    .map_err(|e| format!("{}: {e}", study.fmu.path.display()))?
            } else {
                vec![]
            };
            let header = serde_json::to_vec(&Header {
                study: study.to_json(),
                echo_log: launch.echo_log,
                timeout: launch.timeout.map(|t| t.as_secs_f64()),
                workers,
                fmu_bytes: fmu.len() as u64,
            })
            .expect("a header serialises");
            let mut message = (header.len() as u32).to_le_bytes().to_vec();
            message.extend_from_slice(&header);
            message.extend_from_slice(&fmu);
            for r in 1..size {
                world
                    .process_at_rank(r as i32)
                    .send_with_tag(&message[..], STUDY);
            }
        }
        let (to_local, rx) = mpsc::channel::<Vec<Vec<f64>>>();
        let (tx, from_local) = mpsc::channel();
        let mut pool = Processes::new(launch, study, workers);
        let local = std::thread::Builder::new()
            .name("rank-0-workers".into())
            .spawn(move || {
                for chunk in rx {
                    if tx.send(pool.evaluate(&chunk)).is_err() {
                        return;
                    }
                }
            })
            .map_err(|e| format!("cannot start rank 0's workers: {e}"))?;
        Ok(Ranks {
            world,
            size,
            workers: workers.max(1),
            to_local: Some(to_local),
            from_local,
            local: Some(local),
        })
    }

    /// Ranks (rank 0 included) times local workers.
    pub fn simulations_at_once(&self) -> usize {
        self.size * self.workers
    }

    /// Evaluates every candidate; outcomes in candidate order, whichever rank ran which.
    pub fn evaluate(&mut self, batch: &[Vec<f64>]) -> Vec<Outcome> {
        let n = batch.len();
        let mut out: Vec<Option<Outcome>> = vec![None; n];
        let mut todo: VecDeque<usize> = (0..n).collect();
        // Each rank's chunks sent and not yet answered, oldest first.
        let mut held: Vec<VecDeque<Vec<usize>>> = vec![VecDeque::new(); self.size];
        let mut left = n;
        let mut pause = Duration::from_micros(5);
        while left > 0 {
            for (r, chunks) in held.iter_mut().enumerate() {
                if todo.is_empty() {
                    break;
                }
                if chunks.len() >= AHEAD {
                    continue;
                }
                let k = todo
                    .len()
                    .div_ceil(AHEAD * self.size)
                    .max(self.workers)
                    .min(todo.len());
                let ids: Vec<usize> = todo.drain(..k).collect();
                if r == 0 {
                    let xs = ids.iter().map(|&i| batch[i].clone()).collect();
                    self.to_local
                        .as_ref()
                        .expect("until dropped")
                        .send(xs)
                        .expect("rank 0's workers run until the pool is dropped");
                } else {
                    let frame = Request::Batch(Batch {
                        candidates: ids.iter().map(|&i| (i as u64, batch[i].clone())).collect(),
                    })
                    .encode();
                    self.world
                        .process_at_rank(r as i32)
                        .send_with_tag(&frame[..], BATCH);
                }
                chunks.push_back(ids);
            }
            let mut heard = false;
            while let Ok(outcomes) = self.from_local.try_recv() {
                let ids = held[0].pop_front().expect("a chunk answered was sent");
                for (i, o) in ids.into_iter().zip(outcomes) {
                    out[i] = Some(o);
                    left -= 1;
                }
                heard = true;
            }
            while let Some(probed) = self
                .world
                .any_process()
                .immediate_matched_probe_with_tag(DONE)
            {
                let r = probed.1.source_rank() as usize;
                let (payload, _) = probed.matched_receive_vec::<u8>();
                let ids = held[r].pop_front().expect("a chunk answered was sent");
                let mut at = &payload[..];
                for i in ids {
                    let outcome = match protocol::read_frame(&mut at)
                        .ok()
                        .flatten()
                        .and_then(|f| Reply::decode(&f).ok())
                    {
                        Some(Reply::Done { id, outcome }) if id as usize == i => outcome,
                        _ => Err(format!("MPI rank {r} answered out of turn")),
                    };
                    out[i] = Some(outcome);
                    left -= 1;
                }
                heard = true;
            }
            if heard {
                pause = Duration::from_micros(5);
            } else {
                std::thread::sleep(pause);
                pause = (pause * 2).min(Duration::from_micros(500));
            }
        }
        out.into_iter()
            .map(|o| o.expect("one outcome per candidate"))
            .collect()
    }
}

impl Drop for Ranks {
    fn drop(&mut self) {
        self.to_local.take();
        if let Some(t) = self.local.take() {
            let _ = t.join();
        }
    }
}

/// Tells every other rank the run is over (rank 0, once, on its way out).
pub fn stop(world: &SimpleCommunicator) {
    for r in 1..world.size() {
        world.process_at_rank(r).send_with_tag(&[0u8][..], STOP);
    }
}
