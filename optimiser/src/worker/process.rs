//! The optimiser's side of the worker processes: starting them, handing out candidates,
//! collecting outcomes, and killing and replacing a worker that dies or hangs.
//!
//! Candidates are handed out in chunks that shrink as the batch empties (a share of what is
//! left), and a worker gets its next chunk while it still has one candidate to go, so it never
//! waits on the parent and the batch ends evenly. Each worker's chunks are in order, so the
//! candidate it is on is the first it has not answered: when it dies, that one scores +inf
//! with the reason (the signal, the exit code) and the rest go back to be handed out again;
//! when it has not answered within the time limit since its previous answer (or since it was
//! given work while idle), it is killed and the same happens.

use super::protocol::{self, Batch, Reply, Request, Spec};
use super::Launch;
use crate::evaluate::Outcome;
use crate::resolved::ResolvedStudy;
use std::collections::VecDeque;
use std::io::{self, BufWriter, Read};
use std::os::fd::AsRawFd;
use std::path::PathBuf;
use std::process::{Child, ChildStdin, ChildStdout, Command, ExitStatus, Stdio};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Largest batch frame sent (bytes): with at most two unread frames per worker, far below a
/// pipe's buffer, so sending never blocks on a worker that is busy or hung.
const FRAME_BYTES: usize = 16 << 10;

/// Workers in a row that die or refuse before they are ready before the pool gives up.
const START_ATTEMPTS: usize = 3;

struct Worker {
    child: Child,
    stdin: Option<BufWriter<ChildStdin>>,
    /// Read without blocking, after `poll` says there is something.
    stdout: ChildStdout,
    /// Bytes read and not yet a whole frame.
    unread: Vec<u8>,
    /// Where it unpacked the FMU (known once it is ready).
    folder: Option<PathBuf>,
    ready: bool,
    /// Candidates sent and not yet answered, in the order it works through them.
    queue: VecDeque<usize>,
    /// When it started on the first of `queue`.
    since: Instant,
}

/// Worker processes simulating one study.
pub struct Processes {
    launch: Launch,
    /// The resolved study as JSON, sent to every worker.
    study: Arc<str>,
    slots: Vec<Option<Worker>>,
    /// Workers that failed to start since one last answered.
    start_failures: usize,
    /// Why no worker can run this study (then every candidate fails with it).
    broken: Option<String>,
}

impl Processes {
    /// A pool of `workers` processes simulating `study`; they start at the first evaluation.
    pub fn new(launch: Launch, study: &ResolvedStudy, workers: usize) -> Processes {
        Processes {
            launch,
            study: study.to_json().into(),
            slots: (0..workers.max(1)).map(|_| None).collect(),
            start_failures: 0,
            broken: None,
        }
    }

    fn spawn(&mut self) -> Result<Worker, String> {
        let l = &self.launch;
        let mut command = Command::new(&l.program);
        command
            .arg("--worker")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit());
        #[cfg(unix)]
        {
            // A group of its own: Ctrl-C in the terminal reaches the optimiser only, which
            // ends its workers (they die with it), rather than killing them under it, which
            // would count as failures of their candidates.
            use std::os::unix::process::CommandExt;
            command.process_group(0);
        }
        let mut child = command
            .spawn()
            .map_err(|e| format!("cannot start a worker ({}): {e}", l.program.display()))?;
        let stdout = child.stdout.take().expect("piped");
        let mut stdin = BufWriter::new(child.stdin.take().expect("piped"));
        let spec = Request::Spec(Spec {
            study: self.study.to_string(),
            echo_log: l.echo_log,
        });
        // A worker that cannot take its spec shows it by closing its stdout.
        let _ = protocol::write_frame(&mut stdin, &spec.encode());
        // SAFETY: fcntl on the pipe's descriptor, which `stdout` owns.
        unsafe {
            let fd = stdout.as_raw_fd();
            let flags = libc::fcntl(fd, libc::F_GETFL);
            if flags < 0 || libc::fcntl(fd, libc::F_SETFL, flags | libc::O_NONBLOCK) < 0 {
                let e = io::Error::last_os_error();
                let _ = child.kill();
                let _ = child.wait();
                return Err(format!("cannot set up a worker's pipe: {e}"));
            }
        }
        Ok(Worker {
            child,
            stdin: Some(stdin),
            stdout,
            unread: vec![],
            folder: None,
            ready: false,
            queue: VecDeque::new(),
            since: Instant::now(),
        })
    }

    /// Waits until a worker has something to say or `deadline`; then reads what every
    /// worker has said: its whole frames, and whether its stdout ended (with the reason when
    /// the stream is broken).
    fn wait(
        &mut self,
        deadline: Option<Instant>,
    ) -> Vec<(usize, Vec<Reply>, Option<Option<String>>)> {
        let live: Vec<usize> = (0..self.slots.len())
            .filter(|&s| self.slots[s].is_some())
            .collect();
        let mut fds: Vec<libc::pollfd> = live
            .iter()
            .map(|&s| libc::pollfd {
                fd: self.slots[s].as_ref().expect("live").stdout.as_raw_fd(),
                events: libc::POLLIN,
                revents: 0,
            })
            .collect();
        let timeout = match deadline {
            // Rounded up, so a deadline is never met early.
            Some(d) => d
                .saturating_duration_since(Instant::now())
                .as_micros()
                .div_ceil(1000)
                .min(i32::MAX as u128) as i32,
            None => -1,
        };
        // SAFETY: `fds` is a valid array of pollfd of its length.
        let n = unsafe { libc::poll(fds.as_mut_ptr(), fds.len() as libc::nfds_t, timeout) };
        if n <= 0 {
            return vec![]; // the deadline, or a signal (EINTR): the caller looks again
        }
        let mut news = vec![];
        for (k, &s) in live.iter().enumerate() {
            if fds[k].revents == 0 {
                continue;
            }
            let w = self.slots[s].as_mut().expect("live");
            let mut closed = None;
            let mut chunk = [0u8; 8192];
            loop {
                match w.stdout.read(&mut chunk) {
                    Ok(0) => {
                        closed = Some(None);
                        break;
                    }
                    Ok(k) => w.unread.extend_from_slice(&chunk[..k]),
                    Err(e) if e.kind() == io::ErrorKind::WouldBlock => break,
                    Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
                    Err(e) => {
                        closed = Some(Some(e.to_string()));
                        break;
                    }
                }
            }
            let mut replies = vec![];
            let mut at = 0;
            while w.unread.len() - at >= 4 {
                let len = u32::from_le_bytes(w.unread[at..at + 4].try_into().expect("4 bytes"));
                if len > protocol::MAX_FRAME {
                    closed = Some(Some(format!("a frame of {len} bytes")));
                    break;
                }
                let end = at + 4 + len as usize;
                if w.unread.len() < end {
                    break;
                }
                match Reply::decode(&w.unread[at + 4..end]) {
                    Ok(r) => replies.push(r),
                    Err(e) => {
                        closed = Some(Some(e.to_string()));
                        break;
                    }
                }
                at = end;
            }
            w.unread.drain(..at);
            if closed == Some(None) && !w.unread.is_empty() {
                closed = Some(Some("the stream ended inside a frame".into()));
            }
            news.push((s, replies, closed));
        }
        news
    }

    /// Evaluates every candidate; outcomes in candidate order. A candidate whose worker died
    /// or hung on it fails with the reason; nothing else depends on the workers' fate.
    pub fn evaluate(&mut self, batch: &[Vec<f64>]) -> Vec<Outcome> {
        let n = batch.len();
        let mut out: Vec<Option<Outcome>> = vec![None; n];
        let mut todo: VecDeque<usize> = (0..n).collect();
        let mut left = n;
        let per_frame = (FRAME_BYTES / (8 + 8 * batch.first().map_or(0, Vec::len))).max(1);
        while left > 0 {
            if let Some(why) = &self.broken {
                for o in out.iter_mut().filter(|o| o.is_none()) {
                    *o = Some(Err(why.clone()));
                }
                break;
            }
            for s in 0..self.slots.len() {
                if self.slots[s].is_none() && self.broken.is_none() {
                    match self.spawn() {
                        Ok(w) => self.slots[s] = Some(w),
                        Err(e) => self.broken = Some(e),
                    }
                }
            }
            self.feed(batch, &mut todo, per_frame);
            let deadline = self.launch.timeout.and_then(|t| {
                self.slots
                    .iter()
                    .flatten()
                    .filter(|w| !w.queue.is_empty())
                    .map(|w| w.since + t)
                    .min()
            });
            for (s, replies, closed) in self.wait(deadline) {
                for reply in replies {
                    let Some(w) = self.slots[s].as_mut() else {
                        break; // stopped over an earlier reply
                    };
                    match reply {
                        Reply::Ready { folder } => {
                            w.folder = Some(folder);
                            w.ready = true;
                        }
                        Reply::Done { id, outcome } => {
                            if w.queue.front() == Some(&(id as usize)) {
                                w.queue.pop_front();
                                w.since = Instant::now();
                                out[id as usize] = Some(outcome);
                                left -= 1;
                                self.start_failures = 0;
                            } else {
                                let why = format!(
                                    "worker answered for candidate {id}, expected {:?}",
                                    w.queue.front()
                                );
                                self.stop(s, why, &mut out, &mut todo, &mut left);
                            }
                        }
                        Reply::Refused(why) => {
                            self.broken = Some(format!("a worker cannot run the study: {why}"));
                            self.stop(s, why, &mut out, &mut todo, &mut left);
                        }
                    }
                }
                if let (Some(broken_stream), Some(w)) = (closed, self.slots[s].as_mut()) {
                    let why = match broken_stream {
                        Some(e) => {
                            let _ = w.child.kill();
                            let _ = w.child.wait();
                            format!("worker broke the protocol: {e}")
                        }
                        None => reap(&mut w.child),
                    };
                    self.retire(s, why, &mut out, &mut todo, &mut left);
                }
            }
            if let Some(t) = self.launch.timeout {
                let now = Instant::now();
                for s in 0..self.slots.len() {
                    let late = self.slots[s]
                        .as_ref()
                        .is_some_and(|w| !w.queue.is_empty() && w.since + t <= now);
                    if late {
                        let why = format!("no answer within {} s", t.as_secs_f64());
                        self.stop(s, why, &mut out, &mut todo, &mut left);
                    }
                }
            }
        }
        out.into_iter()
            .map(|o| o.expect("one outcome per candidate"))
            .collect()
    }

    /// Gives every worker with at most one candidate to go its next chunk: a share of what is
    /// left, so chunks shrink towards the end of the batch.
    fn feed(&mut self, batch: &[Vec<f64>], todo: &mut VecDeque<usize>, per_frame: usize) {
        let live = self.slots.iter().flatten().count().max(1);
        for w in self.slots.iter_mut().flatten() {
            if todo.is_empty() {
                return;
            }
            if w.queue.len() > 1 || w.stdin.is_none() {
                continue;
            }
            let k = todo.len().div_ceil(2 * live).clamp(1, per_frame);
            let ids: Vec<usize> = todo.drain(..k).collect();
            let frame = Request::Batch(Batch {
                candidates: ids.iter().map(|&i| (i as u64, batch[i].clone())).collect(),
            })
            .encode();
            let stdin = w.stdin.as_mut().expect("checked");
            if protocol::write_frame(stdin, &frame).is_ok() {
                if w.queue.is_empty() {
                    w.since = Instant::now();
                }
                w.queue.extend(ids);
            } else {
                // It is dying: its stdout will close, and it is handled then.
                w.stdin = None;
                for i in ids.into_iter().rev() {
                    todo.push_front(i);
                }
            }
        }
    }

    /// Kills worker `s` and retires it.
    fn stop(
        &mut self,
        s: usize,
        why: String,
        out: &mut [Option<Outcome>],
        todo: &mut VecDeque<usize>,
        left: &mut usize,
    ) {
        if let Some(w) = self.slots[s].as_mut() {
            let _ = w.child.kill();
            let _ = w.child.wait();
        }
        self.retire(s, why, out, todo, left);
    }

    /// Removes dead worker `s`: the candidate it was on fails with `why` (when it had got as
    /// far as simulating), the others go back to be handed out.
    fn retire(
        &mut self,
        s: usize,
        why: String,
        out: &mut [Option<Outcome>],
        todo: &mut VecDeque<usize>,
        left: &mut usize,
    ) {
        let Some(mut w) = self.slots[s].take() else {
            return;
        };
        if w.ready {
            if let Some(i) = w.queue.pop_front() {
                out[i] = Some(Err(why));
                *left -= 1;
            }
        } else {
            self.start_failures += 1;
            if self.start_failures >= START_ATTEMPTS && self.broken.is_none() {
                self.broken = Some(format!(
                    "{START_ATTEMPTS} workers in a row ended before they were ready, the last: {why}"
                ));
            }
        }
        for i in w.queue.drain(..).rev() {
            todo.push_front(i);
        }
        // A killed worker leaves its copy of the FMU behind.
        if let Some(f) = &w.folder {
            let _ = std::fs::remove_dir_all(f);
        }
    }
}

impl Drop for Processes {
    fn drop(&mut self) {
        // Closing their stdin ends idle workers; one that does not end soon is killed.
        for w in self.slots.iter_mut().flatten() {
            w.stdin.take();
        }
        let until = Instant::now() + Duration::from_secs(2);
        for mut w in self.slots.drain(..).flatten() {
            loop {
                match w.child.try_wait() {
                    Ok(Some(_)) => break,
                    Ok(None) if Instant::now() < until => {
                        std::thread::sleep(Duration::from_millis(2))
                    }
                    _ => {
                        let _ = w.child.kill();
                        let _ = w.child.wait();
                        if let Some(f) = &w.folder {
                            let _ = std::fs::remove_dir_all(f);
                        }
                        break;
                    }
                }
            }
        }
    }
}

/// How a worker whose stdout has ended ended; one that lingers a second after closing it
/// is killed.
fn reap(child: &mut Child) -> String {
    let until = Instant::now() + Duration::from_secs(1);
    loop {
        match child.try_wait() {
            Ok(Some(status)) => return describe(status),
            Ok(None) if Instant::now() < until => std::thread::sleep(Duration::from_millis(1)),
            Ok(None) => {
                let _ = child.kill();
                let _ = child.wait();
                return "worker closed its output".into();
            }
            Err(e) => return format!("worker lost: {e}"),
        }
    }
}

/// How a worker ended, for `failure_examples`: "worker killed by SIGSEGV", "worker aborted
/// (SIGABRT)", "worker exited with code 3".
pub fn describe(status: ExitStatus) -> String {
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        if let Some(sig) = status.signal() {
            return if sig == libc::SIGABRT {
                "worker aborted (SIGABRT)".into()
            } else {
                format!("worker killed by {}", signal_name(sig))
            };
        }
    }
    match status.code() {
        Some(c) => format!("worker exited with code {c}"),
        None => format!("worker ended: {status}"),
    }
}

#[cfg(unix)]
fn signal_name(sig: i32) -> String {
    let known = [
        (libc::SIGSEGV, "SIGSEGV"),
        (libc::SIGBUS, "SIGBUS"),
        (libc::SIGFPE, "SIGFPE"),
        (libc::SIGILL, "SIGILL"),
        (libc::SIGKILL, "SIGKILL"),
        (libc::SIGTERM, "SIGTERM"),
        (libc::SIGINT, "SIGINT"),
        (libc::SIGHUP, "SIGHUP"),
        (libc::SIGPIPE, "SIGPIPE"),
        (libc::SIGTRAP, "SIGTRAP"),
        (libc::SIGSYS, "SIGSYS"),
        (libc::SIGXCPU, "SIGXCPU"),
    ];
    known
        .iter()
        .find(|(n, _)| *n == sig)
        .map(|(_, name)| name.to_string())
        .unwrap_or_else(|| format!("signal {sig}"))
}
