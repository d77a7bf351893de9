//! Fault isolation: simulations in worker processes, so an FMU that crashes, aborts or hangs
//! costs the candidate it was simulating and nothing else.
//!
//! The optimiser starts copies of itself with the hidden flag `--worker` ([`serve`]); each
//! gets the resolved study over its stdin ([`protocol`], [`crate::resolved::ResolvedStudy`]),
//! checks the FMU's SHA-256, builds the study's simulation from that message alone, and
//! simulates the candidates it is sent, each on its own FMU instance, one at a time. [`process::Processes`] runs them: it kills a worker that takes
//! longer than the time limit over one simulation, replaces a worker that dies, scores the
//! candidate it was on +inf with the reason, and gives the worker's other candidates to the
//! new one. Outcomes do not depend on which worker ran what, so a seed gives the same result
//! on any number of workers, with or without restarts.
//!
//! [`crate::engine`] puts these processes and the in-process threads behind one interface.

#[cfg(feature = "mpi")]
pub mod mpi;
pub mod process;
pub mod protocol;

use crate::evaluate::{Problem, Slot};
use crate::fmu::Fmu;
use crate::resolved::ResolvedStudy;
use protocol::{Batch, Reply, Request, Spec};
use std::io::{self, BufReader, BufWriter};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

/// How the workers are started: which program, with which options.
#[derive(Clone, Debug)]
pub struct Launch {
    /// The optimiser's executable (started with `--worker`).
    pub program: PathBuf,
    pub echo_log: bool,
    /// Longest one simulation may take; `None`: no limit.
    pub timeout: Option<Duration>,
}

impl Launch {
    /// This process's own executable.
    pub fn this_process(echo_log: bool, timeout: Option<Duration>) -> io::Result<Launch> {
        Ok(Launch {
            program: std::env::current_exe()?,
            echo_log,
            timeout,
        })
    }
}

/// Runs this process as a worker (`optimiser --worker`): reads the spec and then batches on
/// stdin, answers on stdout. Returns the exit code: 0 when stdin closes.
pub fn serve() -> u8 {
    let parent = parent_id();
    // The frames go to a private copy of stdout; fd 1 becomes stderr, so whatever the FMU
    // prints cannot corrupt them.
    let out = match private_stdout() {
        Ok(f) => f,
        Err(e) => {
            eprintln!("optimiser: worker: cannot set up its output: {e}");
            return 1;
        }
    };
    let mut out = BufWriter::new(out);
    let mut input = BufReader::new(io::stdin().lock());
    let mut send = |r: &Reply| protocol::write_frame(&mut out, &r.encode());
    let spec = match protocol::read_frame(&mut input).and_then(|f| {
        f.ok_or_else(|| io::Error::new(io::ErrorKind::UnexpectedEof, "no spec"))
            .and_then(|p| Request::decode(&p))
    }) {
        Ok(Request::Spec(s)) => s,
        Ok(Request::Batch(_)) => {
            let _ = send(&Reply::Refused("a batch before the spec".into()));
            return 1;
        }
        Err(e) => {
            let _ = send(&Reply::Refused(format!("cannot read the spec: {e}")));
            return 1;
        }
    };
    let (fmu, problem) = match build(&spec) {
        Ok(p) => p,
        Err(e) => {
            let _ = send(&Reply::Refused(e));
            return 1;
        }
    };
    die_with_parent(parent, fmu.dir().to_path_buf());
    if send(&Reply::Ready {
        folder: fmu.dir().to_path_buf(),
    })
    .is_err()
    {
        return 1;
    }
    let mut slot = Slot::default();
    loop {
        let batch = match protocol::read_frame(&mut input) {
            Ok(None) => return 0,
            Ok(Some(p)) => match Request::decode(&p) {
                Ok(Request::Batch(b)) => b,
                Ok(Request::Spec(_)) => {
                    eprintln!("optimiser: worker: a second spec");
                    return 1;
                }
                Err(e) => {
                    eprintln!("optimiser: worker: {e}");
                    return 1;
                }
            },
            Err(e) => {
                eprintln!("optimiser: worker: {e}");
                return 1;
            }
        };
        let Batch { candidates } = batch;
        for (id, x) in candidates {
            let outcome = slot.simulate(&fmu, &problem, &x, "worker");
            if send(&Reply::Done { id, outcome }).is_err() {
                return 1;
            }
        }
    }
}

/// The study's simulation from the spec alone: the FMU it names, if its hash matches.
fn build(spec: &Spec) -> Result<(Arc<Fmu>, Problem), String> {
    let study = ResolvedStudy::from_json(&spec.study)?;
    study.fmu.check()?;
    let path = &study.fmu.path;
    let fmu = Arc::new(Fmu::open(path).map_err(|e| format!("{}: {e}", path.display()))?);
    let problem = study.problem(fmu.clone(), spec.echo_log)?;
    Ok((fmu, problem))
}

/// Stdout's file duplicated for the frames, and fd 1 pointed at stderr.
#[cfg(unix)]
fn private_stdout() -> io::Result<std::fs::File> {
    use std::os::fd::{AsFd, AsRawFd};
    let copy = io::stdout().as_fd().try_clone_to_owned()?;
    // SAFETY: dup2 on two open descriptors of this process.
    if unsafe { libc::dup2(io::stderr().as_raw_fd(), io::stdout().as_raw_fd()) } < 0 {
        return Err(io::Error::last_os_error());
    }
    Ok(std::fs::File::from(copy))
}

#[cfg(not(unix))]
fn private_stdout() -> io::Result<std::fs::File> {
    Err(io::Error::other(
        "worker processes need a Unix system; pass --in-process",
    ))
}

#[cfg(unix)]
fn parent_id() -> i32 {
    // SAFETY: getppid always succeeds.
    unsafe { libc::getppid() }
}

#[cfg(not(unix))]
fn parent_id() -> i32 {
    0
}

/// A worker whose optimiser is gone (killed with -9, say) has nobody to answer: a watcher
/// thread sees the parent change, removes the worker's copy of the FMU and ends the process,
/// even while its main thread is stuck in the FMU.
fn die_with_parent(parent: i32, folder: PathBuf) {
    #[cfg(unix)]
    {
        let _ = std::thread::Builder::new()
            .name("parent-watch".into())
            .spawn(move || loop {
                if parent_id() != parent {
                    let _ = std::fs::remove_dir_all(&folder);
                    // SAFETY: ends the process at once, without running anything else.
                    unsafe { libc::_exit(1) }
                }
                std::thread::sleep(Duration::from_millis(50));
            });
    }
    #[cfg(not(unix))]
    let _ = (parent, folder);
}
