//! Random FMI 2.0 Co-Simulation call sequences through the C API of `seat.fmu` (`SEAT_FMU`,
//! or assembled from the library cargo built for this run), checked against a
//! shadow of the standard's state machine (`fuzz_sequences/shadow.rs`).
//!
//! Each sequence is 1–40 calls on one instance: setup, initialisation, fmi2SetReal and
//! fmi2GetReal with valid and unknown value references and hostile values (NaN, ±inf,
//! ±1e308, 1e100, subnormals, negative masses, values just outside the XML's min/max),
//! input and output derivatives, directional derivatives, steps (good and bad communication
//! points, h ≤ 0, NaN, huge h, past stopTime), FMU states (live, freed, foreign and other
//! instances' pointers), serialization and deserialization of intact and damaged bytes
//! (byte flips, truncation, extension, splices, fields of the layout set to bad values),
//! status queries, fmi2CancelStep, logging categories, fmi2Terminate and fmi2Reset.
//!
//! A sequence fails on:
//! - fmi2OK where the state machine forbids the call, or where the arguments are invalid
//!   (unknown value reference, non-finite value, a parameter outside its declared
//!   [min, max], a damaged serialized state, a state pointer the instance did not hand out);
//! - a refusal of a call that must succeed (a legal call with valid arguments where the
//!   standard and the FMU's documentation fix the outcome, e.g. fmi2GetReal of known
//!   variables, restoring a live state, a tame step: at most the XML's default step size, on
//!   inputs of at most 1e3 and parameters within their declared [min, max], or within a
//!   factor 10 of their start values where no range is declared);
//! - fmi2Fatal (no finite value may brick an instance), fmi2Pending, a crash or a hang;
//! - a non-finite output or output derivative returned with fmi2OK, or a parameter read back
//!   different from what was set;
//! - a refused call that changed the instance (its whole state, read through
//!   fmi2GetFMUstate and serialization, before and after), or a query that changed it;
//! - at the end of every sequence: fmi2Reset not returning the instance to the state of a
//!   fresh one, or a simulation after it not matching a fresh instance's bit for bit.
//!
//! The FMU documents that a bad value or an illegal call returns fmi2Error and leaves the
//! instance as it was, and that a step whose result would be non-finite puts it in the Error
//! state; the shadow follows that.
//!
//! Each sequence runs in-process, in a child process proptest forks for the whole run. A
//! sequence that takes longer than `FUZZ_TIMEOUT_MS` (default 2000) is ended by a watchdog
//! that prints its calls and the one in progress; that, and any crash, fails the sequence, and
//! proptest shrinks it like any other failure (for at most `FUZZ_SHRINK_MS`, default 300 000)
//! to a minimal sequence, printed call by call with the FMU's statuses and last messages.
//! The sequences issue 8 reported run on their own as a second test.
//!
//! `FUZZ_CASES` sets the number of sequences (default 20 000, what CI runs). A longer run:
//!
//! ```text
//! FUZZ_CASES=1000000 cargo test --release -p fmu-seat --test fuzz_sequences
//! ```
//!
//! (`PROPTEST_RNG_SEED=N` repeats a run; `FUZZ_MAX_CALLS` changes the 40 calls per sequence.)

mod master;
mod ops;
mod shadow;

use fmi::fmi2::binding as sys;
use master::*;
use ops::*;
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use shadow::*;
use std::io::Write;
use std::ptr::{null, null_mut};
use std::sync::{Mutex, OnceLock};
use std::time::{Duration, Instant};

fn env_or(name: &str, default: u32) -> u32 {
    std::env::var(name)
        .ok()
        .map(|s| {
            s.parse()
                .unwrap_or_else(|_| panic!("{name}={s:?}: expected a number"))
        })
        .unwrap_or(default)
}

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: env_or("FUZZ_CASES", 20_000),
        // Fork a child for the run, so a crash or a hang fails the sequence and shrinks.
        fork: true,
        // A backstop: the watchdog below ends a hung sequence first, saying where it hung.
        timeout: 2 * budget_ms(),
        failure_persistence: None,
        // ChaCha, the default, is most of the run time in a debug build.
        rng_algorithm: proptest::test_runner::RngAlgorithm::XorShift,
        max_shrink_time: env_or("FUZZ_SHRINK_MS", 300_000),
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn random_call_sequences_follow_the_fmi2_state_machine(
        case in case(env_or("FUZZ_MAX_CALLS", 40) as usize)
    ) {
        run_case(&case).map_err(TestCaseError::fail)?;
    }
}

// ---- the watchdog ---------------------------------------------------------------------------

/// The wall-clock budget of one sequence (ms): `FUZZ_TIMEOUT_MS`, default 2000.
fn budget_ms() -> u32 {
    env_or("FUZZ_TIMEOUT_MS", 2_000)
}

/// The sequence running now, for the watchdog: when it started, the calls made so far and
/// the one in progress.
struct Watch {
    started: Option<Instant>,
    trace: String,
    next: String,
}

static WATCH: Mutex<Watch> = Mutex::new(Watch {
    started: None,
    trace: String::new(),
    next: String::new(),
});

fn watch() -> std::sync::MutexGuard<'static, Watch> {
    WATCH.lock().unwrap_or_else(|e| e.into_inner())
}

/// A thread that aborts the process, printing the sequence, if one sequence runs past its
/// budget: the call in progress hangs. (proptest then shrinks the sequence in a new child.)
fn start_watchdog() {
    static ONCE: OnceLock<()> = OnceLock::new();
    ONCE.get_or_init(|| {
        let budget = Duration::from_millis(budget_ms().into());
        std::thread::spawn(move || loop {
            std::thread::sleep(Duration::from_millis(20));
            let w = watch();
            if w.started.is_some_and(|t| t.elapsed() > budget) {
                // Straight to stderr: the test harness's capture would die with the process.
                let _ = writeln!(
                    std::io::stderr(),
                    "\nfuzz_sequences: a sequence ran for more than {} ms: a call hangs.\n\
                     the calls so far:\n{}the call in progress: {}\n",
                    budget.as_millis(),
                    w.trace,
                    w.next
                );
                std::process::abort();
            }
        });
    });
}

// ---- what every sequence is compared with -------------------------------------------------

const NAME: &str = "fuzz";

struct Baseline {
    /// A fresh instance's whole state, serialized.
    fresh: Vec<u8>,
    /// Every variable after fmi2SetupExperiment(0), initialisation and one step of 1 ms.
    simulated: Vec<f64>,
}

fn baseline() -> &'static Baseline {
    static B: OnceLock<Baseline> = OnceLock::new();
    B.get_or_init(|| {
        let inst = Inst::new(NAME, false);
        let fresh = inst.observe().expect("a fresh instance can be observed");
        let simulated = standard_run(&inst).expect("a fresh instance simulates");
        inst.free();
        Baseline { fresh, simulated }
    })
}

/// The start of a simulation as every master makes it; every variable afterwards.
fn standard_run(inst: &Inst) -> Result<Vec<f64>, String> {
    let lib = &fmu().lib;
    let vrs: Vec<u32> = fmu().model.vars.iter().map(|v| v.value_reference).collect();
    let mut y = vec![f64::NAN; vrs.len()];
    let calls: [(&str, Status); 5] = unsafe {
        [
            (
                "fmi2SetupExperiment(0, no stop)",
                lib.fmi2SetupExperiment(inst.c, 0, 0.0, 0.0, 0, 0.0),
            ),
            (
                "fmi2EnterInitializationMode",
                lib.fmi2EnterInitializationMode(inst.c),
            ),
            (
                "fmi2ExitInitializationMode",
                lib.fmi2ExitInitializationMode(inst.c),
            ),
            ("fmi2DoStep(0, 1e-3)", lib.fmi2DoStep(inst.c, 0.0, 1e-3, 1)),
            (
                "fmi2GetReal(every variable)",
                lib.fmi2GetReal(inst.c, vrs.as_ptr(), vrs.len(), y.as_mut_ptr()),
            ),
        ]
    };
    for (what, st) in calls {
        if st != OK {
            return Err(format!("{what} returned {}", status_name(st)));
        }
    }
    Ok(y)
}

/// A pointer into the master's own memory, zeroed, large and aligned enough to look like
/// anything.
fn foreign() -> State {
    static BUF: OnceLock<usize> = OnceLock::new();
    *BUF.get_or_init(|| Box::leak(vec![0u64; 1 << 14].into_boxed_slice()).as_mut_ptr() as usize)
        as State
}

// ---- one run ------------------------------------------------------------------------------

/// A state the instance handed out and the master still holds.
struct Held {
    ptr: State,
    shadow: Shadow,
}

/// Serialized bytes the master holds, with what they are a state of.
struct Buffer {
    bytes: Vec<u8>,
    shadow: Shadow,
}

/// The shadow's verdict on a call, with the reason.
struct Verdict {
    expect: Expect,
    why: String,
}

impl Verdict {
    fn succeed() -> Verdict {
        Verdict {
            expect: Expect::Succeed,
            why: String::new(),
        }
    }
    fn refuse(why: impl Into<String>) -> Verdict {
        Verdict {
            expect: Expect::Refuse,
            why: why.into(),
        }
    }
    fn either(why: impl Into<String>) -> Verdict {
        Verdict {
            expect: Expect::Either,
            why: why.into(),
        }
    }
    /// Adds a requirement (the first refusal's reason is kept).
    fn and(&mut self, o: Verdict) {
        let e = self.expect.and(o.expect);
        if e != self.expect {
            self.why = o.why;
        }
        self.expect = e;
    }
}

/// A resolved handle.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Handle {
    Live(usize),
    Freed,
    Foreign,
    Other,
    Null,
}

struct Run {
    a: Inst,
    other: Option<(Inst, State)>,
    sh: Shadow,
    live: Vec<Held>,
    freed: Vec<State>,
    bufs: Vec<Buffer>,
    trace: Vec<String>,
    /// The instance's serialized state, when known to be current.
    seen: Option<Vec<u8>>,
}

fn run_case(case: &Case) -> Result<(), String> {
    start_watchdog();
    clear_log();
    let result = run_watched(case);
    watch().started = None;
    result
}

fn run_watched(case: &Case) -> Result<(), String> {
    let m = &fmu().model;
    let base = baseline();
    {
        let mut w = watch();
        w.started = Some(Instant::now());
        w.trace.clear();
        w.next = "fmi2Instantiate".into();
    }
    let mut r = Run {
        a: Inst::new(NAME, case.logging),
        other: None,
        sh: Shadow::fresh(m),
        live: vec![],
        freed: vec![],
        bufs: vec![Buffer {
            bytes: base.fresh.clone(),
            shadow: Shadow::fresh(m),
        }],
        trace: vec![],
        seen: None,
    };
    let mut ops: Vec<Op> = [
        Op::Setup {
            tolerance: None,
            start: 0.0,
            stop: case.stop.map(|s| (s, false)),
        },
        Op::EnterInit,
        Op::ExitInit,
    ][..case.prelude as usize]
        .to_vec();
    ops.extend(case.ops.iter().cloned());
    let logged = |e: String, r: &Run| {
        let mut msg = format!("{e}\n\nthe sequence (loggingOn = {}):\n", case.logging);
        for line in &r.trace {
            msg += &format!("  {line}\n");
        }
        msg += "the FMU's last messages:\n";
        let log = last_log(6);
        if log.is_empty() {
            msg += "  (none)\n";
        }
        for line in log {
            msg += &format!("  {line}\n");
        }
        msg
    };
    for op in &ops {
        watch().next = format!("{op:?}");
        if let Err(e) = r.call(op) {
            // The instance is left as it is: after a crash-like failure it may not be safe
            // to free.
            return Err(logged(e, &r));
        }
    }
    watch().next = "the checks at the end (fmi2Reset, a standard run, fmi2FreeInstance)".into();
    if let Err(e) = r.finish(base) {
        return Err(logged(e, &r));
    }
    Ok(())
}

/// A value as Rust prints it (shortest round-trip form): 0.001, 1e100, NaN, -inf.
fn f(x: f64) -> String {
    format!("{x:?}")
}

impl Run {
    fn m(&self) -> &'static master::Model {
        &fmu().model
    }
    fn lib(&self) -> &'static sys::Fmi2Binding {
        &fmu().lib
    }

    /// The state machine's verdict on calling `func` (named `name`) now.
    fn state(&self, func: Func, name: &str) -> Verdict {
        match self.sh.expect(func) {
            Expect::Refuse => Verdict::refuse(format!(
                "the FMI 2.0 state machine allows {name} only in {:?}, and the instance is in {:?}",
                allowed(func),
                self.sh.phases
            )),
            Expect::Succeed => Verdict::succeed(),
            _ => Verdict::either(format!("the instance may be in {:?}", self.sh.phases)),
        }
    }

    /// Records the call and checks its status against the verdict; true if it succeeded.
    fn check(&mut self, what: String, v: &Verdict, st: Status) -> Result<bool, String> {
        let n = self.trace.len() + 1;
        self.trace.push(format!(
            "{n:>2}. {what} -> {}   [shadow before: {:?}]",
            status_name(st),
            self.sh.phases
        ));
        let line = format!("  {}\n", self.trace.last().unwrap());
        watch().trace.push_str(&line);
        let ok = st == OK || st == WARNING;
        let problem = match st {
            FATAL => Some("fmi2Fatal: no call with finite values may brick an instance".into()),
            PENDING => Some("fmi2Pending from an FMU that cannot run asynchronously".into()),
            OK | WARNING | DISCARD | ERROR => match v.expect {
                Expect::Refuse if ok => Some(format!("it must not succeed: {}", v.why)),
                Expect::Succeed if !ok => Some(
                    "it must succeed: the call is legal in the instance's state and its \
                     arguments are valid"
                        .into(),
                ),
                Expect::SucceedOrDiscard if st == ERROR => Some(
                    "it must return fmi2OK or fmi2Discard: the query is legal in this state".into(),
                ),
                _ => None,
            },
            _ => Some("not an fmi2Status".into()),
        };
        match problem {
            Some(p) => Err(format!(
                "call {n}, {what}, returned {}: {p}",
                status_name(st)
            )),
            None => Ok(ok),
        }
    }

    fn observe(&self) -> Result<Vec<u8>, String> {
        self.a.observe()
    }

    fn unchanged(&mut self, before: &[u8], what: &str) -> Result<(), String> {
        let after = self.observe()?;
        if after == before {
            // Still the state the next call starts from.
            self.seen = Some(after);
            return Ok(());
        }
        let at = before
            .iter()
            .zip(&after)
            .position(|(x, y)| x != y)
            .unwrap_or(before.len().min(after.len()));
        Err(format!(
            "call {}, {what}, changed the instance although {}: its serialized state differs \
             from byte {at} on ({} bytes before, {} after)",
            self.trace.len(),
            if self.trace.last().is_some_and(|l| l.contains("-> fmi2OK")) {
                "it is a query"
            } else {
                "it was refused"
            },
            before.len(),
            after.len()
        ))
    }

    // ---- variables and values ------------------------------------------------------------

    /// The variable index (None: a value reference the FMU does not have) and the vr.
    fn var(&self, p: &VarPick) -> (Option<usize>, u32) {
        let m = self.m();
        let pick = |c: Causality, k: u8| {
            let ids = m.of(c);
            (!ids.is_empty()).then(|| ids[k as usize % ids.len()])
        };
        let i = match p {
            VarPick::Param(k) => pick(Causality::Parameter, *k),
            VarPick::Input(k) => pick(Causality::Input, *k),
            VarPick::Output(k) => pick(Causality::Output, *k),
            VarPick::Any(k) => Some(*k as usize % m.vars.len()),
            VarPick::Named(n) => Some(
                m.vars
                    .iter()
                    .position(|v| v.name == *n)
                    .unwrap_or_else(|| panic!("no variable {n}")),
            ),
            VarPick::Unknown(vr) => {
                let vr = if m.index_of_vr(*vr).is_some() {
                    u32::MAX
                } else {
                    *vr
                };
                return (None, vr);
            }
        };
        match i {
            Some(i) => (Some(i), m.vars[i].value_reference),
            None => (None, u32::MAX),
        }
    }

    fn var_name(&self, i: Option<usize>, vr: u32) -> String {
        match i {
            Some(i) => self.m().vars[i].name.clone(),
            None => format!("vr {vr}"),
        }
    }

    fn value(&self, i: Option<usize>, v: &Val) -> f64 {
        let var = i.map(|i| &self.m().vars[i]);
        let start = var.and_then(|v| v.start).unwrap_or(0.0);
        let (min, max) = (var.and_then(|v| v.min), var.and_then(|v| v.max));
        let nominal = |k: f64| {
            if start == 0.0 {
                k - 1.0
            } else {
                start * k
            }
        };
        match *v {
            Val::Nominal(k) => nominal(k),
            Val::Const(x) | Val::Any(x) => x,
            Val::Min => min.unwrap_or(-1.0),
            Val::Max => max.unwrap_or(1e100),
            Val::BelowMin(r) => min.map_or(-1.0, |lo| lo - lo.abs() * r - r),
            Val::AboveMax(r) => max.map_or(1e100, |hi| hi + hi.abs() * r + r),
            Val::InRange(k) => match (min, max) {
                (Some(lo), Some(hi)) => lo + k * (hi - lo),
                _ => nominal(0.5 + 1.5 * k),
            },
        }
    }

    /// fmi2GetReal results: finite, and parameters and inputs as the master set them.
    fn check_values(&self, what: &str, ids: &[Option<usize>], y: &[f64]) -> Result<(), String> {
        let m = self.m();
        for (&i, &y) in ids.iter().zip(y) {
            let Some(i) = i else { continue };
            let v = &m.vars[i];
            if !y.is_finite() {
                return Err(format!(
                    "{what} returned fmi2OK with {} = {y}: a non-finite value",
                    v.name
                ));
            }
            if self.sh.exact[i] && y != self.sh.values[i] {
                return Err(format!(
                    "{what} returned {} = {y}, but it was set to {}",
                    v.name, self.sh.values[i]
                ));
            }
        }
        Ok(())
    }

    /// Nothing the master set can have made an output overflow, so outputs are finite and
    /// reading them must succeed. Otherwise the FMU may refuse to read them.
    fn calm(&self) -> bool {
        let m = self.m();
        self.sh.tame && self.sh.inputs_tame(m) && self.sh.params_tame(m)
    }

    /// After a call that may have changed the outputs: every variable, where readable.
    fn probe(&mut self, after: &str) -> Result<(), String> {
        if self.sh.expect(Func::Get) != Expect::Succeed {
            return Ok(());
        }
        let m = self.m();
        let vrs: Vec<u32> = m.vars.iter().map(|v| v.value_reference).collect();
        let ids: Vec<Option<usize>> = (0..vrs.len()).map(Some).collect();
        let mut y = vec![f64::NAN; vrs.len()];
        let st = unsafe {
            self.lib()
                .fmi2GetReal(self.a.c, vrs.as_ptr(), vrs.len(), y.as_mut_ptr())
        };
        if st != OK && self.calm() {
            return Err(format!(
                "after call {} ({after}), fmi2GetReal of every variable returned {}",
                self.trace.len(),
                status_name(st)
            ));
        }
        if st != OK {
            // Refused: outputs may be too large to be finite.
            return Ok(());
        }
        self.check_values(
            &format!("after call {} ({after}), fmi2GetReal", self.trace.len()),
            &ids,
            &y,
        )
    }

    // ---- FMU states ----------------------------------------------------------------------

    fn handle(&mut self, p: &HandlePick) -> (Handle, State) {
        match p {
            HandlePick::Live(k) if !self.live.is_empty() => {
                let i = *k as usize % self.live.len();
                (Handle::Live(i), self.live[i].ptr)
            }
            HandlePick::Live(_) | HandlePick::Null => (Handle::Null, null_mut()),
            HandlePick::Freed(k) if !self.freed.is_empty() => {
                (Handle::Freed, self.freed[*k as usize % self.freed.len()])
            }
            HandlePick::Freed(_) | HandlePick::Foreign => (Handle::Foreign, foreign()),
            HandlePick::Other => {
                if self.other.is_none() {
                    let b = Inst::new("fuzz-other", false);
                    let mut s = null_mut();
                    let st = unsafe { self.lib().fmi2GetFMUstate(b.c, &mut s) };
                    assert!(st == OK && !s.is_null(), "a state of a second instance");
                    self.other = Some((b, s));
                }
                (Handle::Other, self.other.as_ref().unwrap().1)
            }
        }
    }

    fn handle_verdict(&self, h: Handle, null_ok: bool) -> Verdict {
        match h {
            Handle::Live(_) => Verdict::succeed(),
            Handle::Null if null_ok => Verdict::succeed(),
            Handle::Null => Verdict::refuse("the FMU state is NULL"),
            Handle::Freed => Verdict::refuse("the FMU state was freed before"),
            Handle::Foreign => {
                Verdict::refuse("the FMU state is a pointer into the master's memory")
            }
            Handle::Other => Verdict::refuse("the FMU state belongs to another instance"),
        }
    }

    /// A state pointer the FMU returned: a new live state (replacing `old` if given).
    fn register(
        &mut self,
        ptr: State,
        old: Option<usize>,
        shadow: Shadow,
        what: &str,
    ) -> Result<(), String> {
        if ptr.is_null() {
            return Err(format!("{what} returned fmi2OK but no FMU state"));
        }
        if let Some(i) = old {
            // A state given back under another pointer: what became of the old one the
            // standard does not say, so it is used no more.
            self.live.remove(i);
        }
        if self.live.iter().any(|h| h.ptr == ptr) {
            return Err(format!(
                "{what} returned the FMU state {ptr:?}, which is another state still held"
            ));
        }
        self.freed.retain(|&p| p != ptr);
        self.live.push(Held { ptr, shadow });
        Ok(())
    }

    /// Damaged copy of buffer `src` (None: a NULL pointer is passed).
    fn damage(&self, src: usize, d: &Damage) -> (Option<Vec<u8>>, String) {
        let b = &self.bufs[src].bytes;
        let n = b.len();
        let mut out = b.clone();
        let desc = match d {
            Damage::None => "intact".to_string(),
            Damage::Flip { pos, mask } => {
                let p = *pos as usize % n;
                out[p] ^= mask;
                format!("byte {p} ^= {mask:#04x}")
            }
            Damage::Truncate(k) => {
                let k = *k as usize % n;
                out.truncate(k);
                format!("truncated to {k} bytes")
            }
            Damage::Extend(extra) => {
                out.extend_from_slice(extra);
                format!("{} bytes appended", extra.len())
            }
            Damage::Empty => {
                out.clear();
                "no bytes".into()
            }
            Damage::NullPointer => return (None, "NULL bytes".into()),
            Damage::Splice { other, at } => {
                let o = &self.bufs[*other as usize % self.bufs.len()].bytes;
                let at = (*at as usize % n).min(o.len());
                out.truncate(at);
                out.extend_from_slice(&o[at..]);
                format!(
                    "first {at} bytes, then buffer {}'s",
                    *other as usize % self.bufs.len()
                )
            }
            Damage::Field(field) => self.set_field(&mut out, field),
        };
        (Some(out), desc)
    }

    /// Sets a field at its `SEATFMU1` offset (see `ops::Field`).
    fn set_field(&self, out: &mut [u8], field: &Field) -> String {
        let n = out.len();
        let head = 8 + self.m().guid.len();
        let f64s = head + 4 + 8 + 1 + 8;
        let n_params = self.m().of(Causality::Parameter).len();
        let n_inputs = self.m().of(Causality::Input).len();
        let slots = n.saturating_sub(f64s) / 8;
        let n_states = slots.saturating_sub(n_params + 2 * n_inputs).max(1);
        let mut put = |at: usize, bytes: &[u8]| {
            let at = at.min(n.saturating_sub(bytes.len()));
            let len = bytes.len().min(n - at);
            out[at..at + len].copy_from_slice(&bytes[..len]);
            at
        };
        match field {
            Field::Phase(p) => {
                let at = put(head, &p.to_le_bytes());
                format!("phase := {p:#x} at byte {at}")
            }
            Field::Time(x) => {
                let at = put(head + 4, &x.to_le_bytes());
                format!("time := {} at byte {at}", f(*x))
            }
            Field::StopFlag(x) => {
                let at = put(head + 12, &[*x]);
                format!("stopTimeDefined := {x} at byte {at}")
            }
            Field::StopTime(x) => {
                let at = put(head + 13, &x.to_le_bytes());
                format!("stopTime := {} at byte {at}", f(*x))
            }
            Field::Param(k, x) => {
                let k = *k as usize % n_params.max(1);
                let at = put(f64s + 8 * k, &x.to_le_bytes());
                let name = &self.m().vars[self.m().of(Causality::Parameter)[k]].name;
                format!("{name} := {} at byte {at}", f(*x))
            }
            Field::State(k, x) => {
                let k = *k as usize % n_states;
                let at = put(f64s + 8 * (n_params + k), &x.to_le_bytes());
                format!("state {k} := {} at byte {at}", f(*x))
            }
            Field::Input(k, x) => {
                let k = *k as usize % (2 * n_inputs).max(1);
                let at = put(f64s + 8 * (n_params + n_states + k), &x.to_le_bytes());
                format!("input slot {k} := {} at byte {at}", f(*x))
            }
        }
    }

    // ---- the calls -------------------------------------------------------------------------

    fn call(&mut self, op: &Op) -> Result<(), String> {
        // The instance's state before the call: as the last check saw it, if nothing has
        // changed it since, else observed now.
        let before = match self.seen.take() {
            Some(b) => b,
            None => self.observe()?,
        };
        let lib = self.lib();
        let c = self.a.c;
        let m = self.m();
        match op {
            Op::Setup {
                tolerance,
                start,
                stop,
            } => {
                let start = *start;
                let stop = stop.map(|(x, abs)| if abs { x } else { start + x });
                let mut v = self.state(Func::SetupExperiment, "fmi2SetupExperiment");
                if !start.is_finite() {
                    v.and(Verdict::refuse("startTime is not finite"));
                }
                match stop {
                    Some(s) if !s.is_finite() => v.and(Verdict::refuse("stopTime is not finite")),
                    Some(s) if s < start => v.and(Verdict::refuse("stopTime < startTime")),
                    _ => {}
                }
                if let Some(t) = tolerance {
                    if !(t.is_finite() && *t > 0.0) {
                        v.and(Verdict::either("the tolerance is not a finite value > 0"));
                    }
                }
                // Undefined tolerance and stop time are passed as NaN: they must be ignored.
                let what = format!(
                    "fmi2SetupExperiment(toleranceDefined = {}, tolerance = {}, startTime = {}, \
                     stopTimeDefined = {}, stopTime = {})",
                    tolerance.is_some() as i32,
                    f(tolerance.unwrap_or(f64::NAN)),
                    f(start),
                    stop.is_some() as i32,
                    f(stop.unwrap_or(f64::NAN))
                );
                let st = unsafe {
                    lib.fmi2SetupExperiment(
                        c,
                        tolerance.is_some() as i32,
                        tolerance.unwrap_or(f64::NAN),
                        start,
                        stop.is_some() as i32,
                        stop.unwrap_or(f64::NAN),
                    )
                };
                if self.check(what.clone(), &v, st)? {
                    self.sh.time = start;
                    self.sh.stop = stop;
                    self.sh.setup_done = true;
                } else {
                    self.unchanged(&before, &what)?;
                }
            }
            Op::EnterInit | Op::ExitInit | Op::Terminate | Op::Reset => {
                let (func, name) = match op {
                    Op::EnterInit => (Func::EnterInitializationMode, "fmi2EnterInitializationMode"),
                    Op::ExitInit => (Func::ExitInitializationMode, "fmi2ExitInitializationMode"),
                    Op::Terminate => (Func::Terminate, "fmi2Terminate"),
                    _ => (Func::Reset, "fmi2Reset"),
                };
                let mut v = self.state(func, name);
                if func == Func::EnterInitializationMode && !self.sh.setup_done {
                    v.and(Verdict::either("fmi2SetupExperiment was not called before"));
                }
                let st = unsafe {
                    match func {
                        Func::EnterInitializationMode => lib.fmi2EnterInitializationMode(c),
                        Func::ExitInitializationMode => lib.fmi2ExitInitializationMode(c),
                        Func::Terminate => lib.fmi2Terminate(c),
                        _ => lib.fmi2Reset(c),
                    }
                };
                if self.check(name.into(), &v, st)? {
                    match func {
                        Func::Reset => {
                            self.sh = Shadow::fresh(m);
                            let now = self.observe()?;
                            if now != baseline().fresh {
                                return Err(format!(
                                    "call {}, fmi2Reset, returned fmi2OK but the instance's \
                                     state differs from a fresh instance's",
                                    self.trace.len()
                                ));
                            }
                        }
                        Func::ExitInitializationMode => {
                            self.sh.advance(func);
                            self.sh.tame = self.sh.inputs_tame(m);
                            self.probe(name)?;
                        }
                        _ => self.sh.advance(func),
                    }
                } else {
                    self.unchanged(&before, name)?;
                }
            }
            Op::SetReal(pairs) => {
                let mut v = self.state(Func::Set, "fmi2SetReal");
                let phases = self.sh.phases;
                let settled = Phases::of(&[Phase::Instantiated, Phase::InitializationMode]);
                let mut ids = vec![];
                let mut vrs = vec![];
                let mut xs = vec![];
                let mut args = vec![];
                for (p, val) in pairs {
                    let (i, vr) = self.var(p);
                    let x = self.value(i, val);
                    let name = self.var_name(i, vr);
                    args.push(format!("{name} = {}", f(x)));
                    ids.push(i);
                    vrs.push(vr);
                    xs.push(x);
                    let Some(i) = i else {
                        v.and(Verdict::refuse(format!(
                            "{name} is not a variable of this FMU"
                        )));
                        continue;
                    };
                    let var = &m.vars[i];
                    if !x.is_finite() {
                        v.and(Verdict::refuse(format!("{name} = {x} is not finite")));
                        continue;
                    }
                    let out_of_range =
                        var.min.is_some_and(|lo| x < lo) || var.max.is_some_and(|hi| x > hi);
                    match var.causality {
                        Causality::Input => {
                            if out_of_range {
                                v.and(Verdict::either(format!(
                                    "{name} = {x} is outside its declared range"
                                )));
                            }
                            // A huge input may be refused: outputs would overflow from it.
                            if x.abs() > TAME_INPUT {
                                v.and(Verdict::either(format!("{name} = {x} is huge")));
                            }
                        }
                        Causality::Parameter => {
                            if var.variability == model_description::Variability::Fixed
                                && phases.and(settled).is_empty()
                            {
                                v.and(Verdict::refuse(format!(
                                    "{name} is a fixed parameter: it can be set only before \
                                     fmi2ExitInitializationMode"
                                )));
                            } else if var.variability == model_description::Variability::Fixed
                                && !phases.within(settled)
                            {
                                v.and(Verdict::either("the instance may be initialised"));
                            }
                            if out_of_range {
                                v.and(Verdict::refuse(format!(
                                    "{name} = {x} is outside its declared range [{:?}, {:?}]",
                                    var.min, var.max
                                )));
                            }
                            // What drives the seat: 1 or 2, nothing between.
                            if name == "input_mode" && x != 1.0 && x != 2.0 {
                                v.and(Verdict::refuse(format!(
                                    "input_mode = {x}: expected 1 or 2"
                                )));
                            }
                            let s = var.start.unwrap_or(0.0);
                            if !(s > 0.0 && s / 2.0 <= x && x <= 2.0 * s) {
                                v.and(Verdict::either(format!(
                                    "{name} = {x} is far from its start value"
                                )));
                            }
                        }
                        _ => v.and(Verdict::refuse(format!(
                            "{name} is a {:?}: it cannot be set",
                            var.causality
                        ))),
                    }
                }
                let what = format!("fmi2SetReal({})", args.join(", "));
                let st = unsafe { lib.fmi2SetReal(c, vrs.as_ptr(), vrs.len(), xs.as_ptr()) };
                if self.check(what.clone(), &v, st)? {
                    for (i, x) in ids.iter().zip(&xs) {
                        let i = i.unwrap();
                        self.sh.values[i] = *x;
                        self.sh.exact[i] = true;
                        self.sh.du[i] = 0.0;
                    }
                    self.probe(&what)?;
                } else {
                    self.unchanged(&before, &what)?;
                }
            }
            Op::GetReal(picks) => {
                let mut v = self.state(Func::Get, "fmi2GetReal");
                let (ids, vrs): (Vec<_>, Vec<_>) = picks.iter().map(|p| self.var(p)).unzip();
                let names: Vec<String> = ids
                    .iter()
                    .zip(&vrs)
                    .map(|(i, vr)| self.var_name(*i, *vr))
                    .collect();
                if let Some(k) = ids.iter().position(|i| i.is_none()) {
                    v.and(Verdict::refuse(format!(
                        "{} is not a variable of this FMU",
                        names[k]
                    )));
                }
                let outputs = ids.iter().any(|i| {
                    i.is_some_and(|i| {
                        !matches!(m.vars[i].causality, Causality::Parameter | Causality::Input)
                    })
                });
                if outputs && !self.calm() {
                    v.and(Verdict::either("outputs may have overflowed"));
                }
                let mut y = vec![f64::NAN; vrs.len()];
                let what = format!("fmi2GetReal({})", names.join(", "));
                let st = unsafe { lib.fmi2GetReal(c, vrs.as_ptr(), vrs.len(), y.as_mut_ptr()) };
                if self.check(what.clone(), &v, st)? {
                    self.check_values(&what, &ids, &y)?;
                }
                self.unchanged(&before, &what)?;
            }
            Op::SetInputDerivatives(triples) => {
                let mut v =
                    self.state(Func::SetRealInputDerivatives, "fmi2SetRealInputDerivatives");
                let (mut ids, mut vrs, mut orders, mut xs, mut args) =
                    (vec![], vec![], vec![], vec![], vec![]);
                for (p, order, val) in triples {
                    let (i, vr) = self.var(p);
                    let x = self.value(i, val);
                    let name = self.var_name(i, vr);
                    args.push(format!("d^{order} {name} = {}", f(x)));
                    ids.push(i);
                    vrs.push(vr);
                    orders.push(*order);
                    xs.push(x);
                    match i.map(|i| m.vars[i].causality) {
                        None => v.and(Verdict::refuse(format!(
                            "{name} is not a variable of this FMU"
                        ))),
                        Some(Causality::Input) => {}
                        Some(_) => v.and(Verdict::refuse(format!("{name} is not an input"))),
                    }
                    if *order < 1 {
                        v.and(Verdict::refuse(format!(
                            "derivative order {order}: orders start at 1"
                        )));
                    } else if *order > 1 {
                        v.and(Verdict::either(format!(
                            "order {order}: the FMU may interpolate to first order only"
                        )));
                    }
                    if !x.is_finite() {
                        v.and(Verdict::refuse(format!("d{name} = {x} is not finite")));
                    }
                }
                let what = format!("fmi2SetRealInputDerivatives({})", args.join(", "));
                let st = unsafe {
                    lib.fmi2SetRealInputDerivatives(
                        c,
                        vrs.as_ptr(),
                        vrs.len(),
                        orders.as_ptr(),
                        xs.as_ptr(),
                    )
                };
                if self.check(what.clone(), &v, st)? {
                    for ((i, o), x) in ids.iter().zip(&orders).zip(&xs) {
                        if *o == 1 {
                            self.sh.du[i.unwrap()] = *x;
                        }
                    }
                    self.probe(&what)?;
                } else {
                    self.unchanged(&before, &what)?;
                }
            }
            Op::GetOutputDerivatives(pairs) => {
                let mut v = self.state(
                    Func::GetRealOutputDerivatives,
                    "fmi2GetRealOutputDerivatives",
                );
                if !self.calm() {
                    v.and(Verdict::either("outputs may have overflowed"));
                }
                let max = m.max_output_derivative_order;
                let (mut vrs, mut orders, mut args) = (vec![], vec![], vec![]);
                for (p, order) in pairs {
                    let (i, vr) = self.var(p);
                    let name = self.var_name(i, vr);
                    args.push(format!("d^{order} {name}"));
                    vrs.push(vr);
                    orders.push(*order);
                    match i.map(|i| m.vars[i].causality) {
                        None => v.and(Verdict::refuse(format!(
                            "{name} is not a variable of this FMU"
                        ))),
                        Some(Causality::Output) => {}
                        Some(_) => v.and(Verdict::refuse(format!("{name} is not an output"))),
                    }
                    if !(1..=max).contains(order) {
                        v.and(Verdict::refuse(format!(
                            "derivative order {order}: expected 1..={max} (maxOutputDerivativeOrder)"
                        )));
                    }
                }
                let mut y = vec![f64::NAN; vrs.len()];
                let what = format!("fmi2GetRealOutputDerivatives({})", args.join(", "));
                let st = unsafe {
                    lib.fmi2GetRealOutputDerivatives(
                        c,
                        vrs.as_ptr(),
                        vrs.len(),
                        orders.as_ptr(),
                        y.as_mut_ptr(),
                    )
                };
                if self.check(what.clone(), &v, st)? {
                    if let Some(k) = y.iter().position(|y| !y.is_finite()) {
                        return Err(format!(
                            "{what} returned fmi2OK with {} = {}: a non-finite value",
                            args[k], y[k]
                        ));
                    }
                }
                self.unchanged(&before, &what)?;
            }
            Op::DirectionalDerivative { unknowns, knowns } => {
                let mut v = self.state(
                    Func::GetDirectionalDerivative,
                    "fmi2GetDirectionalDerivative",
                );
                if !self.sh.params_tame(m) {
                    v.and(Verdict::either("the parameters are extreme"));
                }
                let mut uv = vec![];
                let mut un = vec![];
                for p in unknowns {
                    let (i, vr) = self.var(p);
                    let name = self.var_name(i, vr);
                    match i.map(|i| m.vars[i].causality) {
                        None => v.and(Verdict::refuse(format!(
                            "{name} is not a variable of this FMU"
                        ))),
                        Some(Causality::Output) => {}
                        Some(_) => v.and(Verdict::either(format!("{name} is not an output"))),
                    }
                    uv.push(vr);
                    un.push(name);
                }
                let (mut kv, mut dv, mut kn) = (vec![], vec![], vec![]);
                let mut tame = true;
                for (p, val) in knowns {
                    let (i, vr) = self.var(p);
                    let x = self.value(i, val);
                    let name = self.var_name(i, vr);
                    match i.map(|i| m.vars[i].causality) {
                        None => v.and(Verdict::refuse(format!(
                            "{name} is not a variable of this FMU"
                        ))),
                        Some(Causality::Input) => {}
                        Some(Causality::Output) => {
                            v.and(Verdict::refuse(format!("{name} is an output, not a known")))
                        }
                        Some(_) => v.and(Verdict::either(format!("{name} is not an input"))),
                    }
                    if x.is_nan() || x.abs() > TAME_INPUT {
                        tame = false;
                        v.and(Verdict::either(format!("seed d{name} = {x}")));
                    }
                    kv.push(vr);
                    dv.push(x);
                    kn.push(format!("d{name} = {}", f(x)));
                }
                let mut y = vec![f64::NAN; uv.len()];
                let what = format!(
                    "fmi2GetDirectionalDerivative(unknowns [{}], knowns [{}])",
                    un.join(", "),
                    kn.join(", ")
                );
                let st = unsafe {
                    lib.fmi2GetDirectionalDerivative(
                        c,
                        uv.as_ptr(),
                        uv.len(),
                        kv.as_ptr(),
                        kv.len(),
                        dv.as_ptr(),
                        y.as_mut_ptr(),
                    )
                };
                if self.check(what.clone(), &v, st)? && tame {
                    if let Some(k) = y.iter().position(|y| !y.is_finite()) {
                        return Err(format!(
                            "{what} returned fmi2OK with d{} = {}: a non-finite value",
                            un[k], y[k]
                        ));
                    }
                }
                self.unchanged(&before, &what)?;
            }
            Op::DoStep { t, h, no_set_prior } => self.do_step(t, h, *no_set_prior, &before)?,
            Op::GetState(target) => {
                let mut v = self.state(Func::FmuState, "fmi2GetFMUstate");
                let (h, mut ptr, null_out) = match target {
                    Target::New => (Handle::Null, null_mut(), false),
                    Target::Into(p) => {
                        let (h, ptr) = self.handle(p);
                        (h, ptr, false)
                    }
                    Target::NullOut => (Handle::Null, null_mut(), true),
                };
                v.and(self.handle_verdict(h, true));
                if null_out {
                    v.and(Verdict::refuse("the FMUstate* argument is NULL"));
                }
                let what = format!(
                    "fmi2GetFMUstate({})",
                    if null_out {
                        "NULL".into()
                    } else {
                        format!("&{h:?} {ptr:?}")
                    }
                );
                let st =
                    unsafe { lib.fmi2GetFMUstate(c, if null_out { null_mut() } else { &mut ptr }) };
                if self.check(what.clone(), &v, st)? {
                    let old = match h {
                        Handle::Live(i) => Some(i),
                        _ => None,
                    };
                    let shadow = self.sh.clone();
                    self.register(ptr, old, shadow, &what)?;
                }
                self.unchanged(&before, &what)?;
            }
            Op::SetState(p) => {
                let mut v = self.state(Func::FmuState, "fmi2SetFMUstate");
                let (h, ptr) = self.handle(p);
                v.and(self.handle_verdict(h, false));
                let what = format!("fmi2SetFMUstate({h:?} {ptr:?})");
                let st = unsafe { lib.fmi2SetFMUstate(c, ptr) };
                if self.check(what.clone(), &v, st)? {
                    let Handle::Live(i) = h else { unreachable!() };
                    self.sh = self.live[i].shadow.clone();
                    let want = self.a.serialize(ptr)?;
                    if self.observe()? != want {
                        return Err(format!(
                            "call {}, {what}, returned fmi2OK but the instance's state is not the one restored",
                            self.trace.len()
                        ));
                    }
                    self.probe(&what)?;
                } else {
                    self.unchanged(&before, &what)?;
                }
            }
            Op::FreeState(p) => {
                let mut v = self.state(Func::FmuState, "fmi2FreeFMUstate");
                let (h, mut ptr) = self.handle(p);
                v.and(self.handle_verdict(h, true));
                let what = format!("fmi2FreeFMUstate(&{h:?} {ptr:?})");
                let st = unsafe { lib.fmi2FreeFMUstate(c, &mut ptr) };
                if self.check(what.clone(), &v, st)? {
                    if !ptr.is_null() {
                        return Err(format!(
                            "{what} returned fmi2OK but left the state pointer {ptr:?}"
                        ));
                    }
                    if let Handle::Live(i) = h {
                        let held = self.live.remove(i);
                        self.freed.push(held.ptr);
                    }
                }
                self.unchanged(&before, &what)?;
            }
            Op::StateSize(p) => {
                let mut v = self.state(Func::FmuState, "fmi2SerializedFMUstateSize");
                let (h, ptr) = self.handle(p);
                v.and(self.handle_verdict(h, false));
                let what = format!("fmi2SerializedFMUstateSize({h:?} {ptr:?})");
                let mut size = 0usize;
                let st = unsafe { lib.fmi2SerializedFMUstateSize(c, ptr, &mut size) };
                if self.check(what.clone(), &v, st)? && size == 0 {
                    return Err(format!("{what} returned fmi2OK with size 0"));
                }
                self.unchanged(&before, &what)?;
            }
            Op::Serialize(p, buf) => {
                let mut v = self.state(Func::FmuState, "fmi2SerializeFMUstate");
                let (h, ptr) = self.handle(p);
                v.and(self.handle_verdict(h, false));
                let n = match h {
                    Handle::Live(_) => self.a.serialize(ptr)?.len(),
                    _ => baseline().fresh.len(),
                };
                let (size, null_buf) = match buf {
                    BufSize::Exact => (n, false),
                    BufSize::Smaller(k) => {
                        v.and(Verdict::refuse(
                            "the buffer is smaller than fmi2SerializedFMUstateSize",
                        ));
                        (n.saturating_sub(*k as usize), false)
                    }
                    BufSize::Larger(k) => {
                        v.and(Verdict::either("the buffer is larger than needed"));
                        (n + *k as usize, false)
                    }
                    BufSize::Null => {
                        v.and(Verdict::refuse("the buffer is NULL"));
                        (n, true)
                    }
                };
                let mut bytes = vec![0u8; size];
                let what = format!(
                    "fmi2SerializeFMUstate({h:?} {ptr:?}, {} buffer of {size} bytes)",
                    if null_buf { "NULL" } else { "a" }
                );
                let st = unsafe {
                    lib.fmi2SerializeFMUstate(
                        c,
                        ptr,
                        if null_buf {
                            null_mut()
                        } else {
                            bytes.as_mut_ptr() as *mut sys::fmi2Byte
                        },
                        size,
                    )
                };
                if self.check(what.clone(), &v, st)? {
                    let Handle::Live(i) = h else { unreachable!() };
                    bytes.truncate(n);
                    let shadow = self.live[i].shadow.clone();
                    self.bufs.push(Buffer { bytes, shadow });
                }
                self.unchanged(&before, &what)?;
            }
            Op::Deserialize {
                source,
                damage,
                into,
            } => {
                let src = *source as usize % self.bufs.len();
                let (bytes, desc) = self.damage(src, damage);
                let intact = bytes
                    .as_ref()
                    .and_then(|b| self.bufs.iter().find(|x| &x.bytes == b))
                    .map(|x| x.shadow.clone());
                let mut v = self.state(Func::FmuState, "fmi2DeSerializeFMUstate");
                if intact.is_none() {
                    v.and(Verdict::refuse(format!(
                        "the serialized state is damaged ({desc})"
                    )));
                }
                let (h, mut ptr, null_out) = match into {
                    Target::New => (Handle::Null, null_mut(), false),
                    Target::Into(p) => {
                        let (h, ptr) = self.handle(p);
                        (h, ptr, false)
                    }
                    Target::NullOut => (Handle::Null, null_mut(), true),
                };
                v.and(self.handle_verdict(h, true));
                if null_out {
                    v.and(Verdict::refuse("the FMUstate* argument is NULL"));
                }
                let held_before = match h {
                    Handle::Live(i) => Some(self.a.serialize(self.live[i].ptr)?),
                    _ => None,
                };
                let len = bytes.as_ref().map_or(baseline().fresh.len(), |b| b.len());
                let what = format!(
                    "fmi2DeSerializeFMUstate(buffer {src}, {desc}, {len} bytes, into {})",
                    if null_out {
                        "NULL".into()
                    } else {
                        format!("&{h:?} {ptr:?}")
                    }
                );
                let st = unsafe {
                    lib.fmi2DeSerializeFMUstate(
                        c,
                        bytes
                            .as_ref()
                            .map_or(null(), |b| b.as_ptr() as *const sys::fmi2Byte),
                        len,
                        if null_out { null_mut() } else { &mut ptr },
                    )
                };
                if self.check(what.clone(), &v, st)? {
                    let old = match h {
                        Handle::Live(i) => Some(i),
                        _ => None,
                    };
                    self.register(ptr, old, intact.unwrap(), &what)?;
                    if self.a.serialize(ptr)? != bytes.unwrap() {
                        return Err(format!(
                            "{what} returned fmi2OK but the state serializes to other bytes"
                        ));
                    }
                } else if let (Some(b), Handle::Live(i)) = (held_before, h) {
                    if self.a.serialize(self.live[i].ptr)? != b {
                        return Err(format!(
                            "call {}, {what}, was refused but changed the state it was given",
                            self.trace.len()
                        ));
                    }
                }
                self.unchanged(&before, &what)?;
            }
            Op::Status(func, kind) => self.status(*func, *kind, &before)?,
            Op::CancelStep => {
                let v = self.state(Func::CancelStep, "fmi2CancelStep");
                let st = unsafe { lib.fmi2CancelStep(c) };
                self.check("fmi2CancelStep".into(), &v, st)?;
                self.unchanged(&before, "fmi2CancelStep")?;
            }
            Op::DebugLogging(on, cats) => {
                let mut v = self.state(Func::SetDebugLogging, "fmi2SetDebugLogging");
                let names: Vec<String> = cats
                    .iter()
                    .map(|cat| match cat {
                        Cat::Known(k) if !m.categories.is_empty() => {
                            m.categories[*k as usize % m.categories.len()].clone()
                        }
                        Cat::Known(_) => "logAll".into(),
                        Cat::Unknown(s) => s.to_string(),
                    })
                    .collect();
                for n in &names {
                    if !m.categories.contains(n) {
                        v.and(Verdict::either(format!(
                            "{n:?} is not a declared log category"
                        )));
                    }
                }
                let owned: Vec<std::ffi::CString> = names
                    .iter()
                    .map(|s| std::ffi::CString::new(s.as_str()).unwrap())
                    .collect();
                let ptrs: Vec<sys::fmi2String> = owned.iter().map(|s| s.as_ptr()).collect();
                let what = format!("fmi2SetDebugLogging({}, {names:?})", *on as i32);
                let st =
                    unsafe { lib.fmi2SetDebugLogging(c, *on as i32, ptrs.len(), ptrs.as_ptr()) };
                self.check(what.clone(), &v, st)?;
                self.unchanged(&before, &what)?;
            }
            Op::OtherType(func, picks) => {
                let (ft, name) = match func {
                    OtherType::GetInteger => (Func::Get, "fmi2GetInteger"),
                    OtherType::GetBoolean => (Func::Get, "fmi2GetBoolean"),
                    OtherType::GetString => (Func::Get, "fmi2GetString"),
                    OtherType::SetInteger => (Func::Set, "fmi2SetInteger"),
                    OtherType::SetBoolean => (Func::Set, "fmi2SetBoolean"),
                    OtherType::SetString => (Func::Set, "fmi2SetString"),
                };
                let mut v = self.state(ft, name);
                let vrs: Vec<u32> = picks.iter().map(|p| self.var(p).1).collect();
                if !vrs.is_empty() {
                    v.and(Verdict::refuse(format!(
                        "{name}: this FMU has Real variables only"
                    )));
                }
                let n = vrs.len();
                let mut ints = vec![0i32; n];
                let mut strs: Vec<sys::fmi2String> = vec![c"x".as_ptr(); n];
                let st = unsafe {
                    match func {
                        OtherType::GetInteger => {
                            lib.fmi2GetInteger(c, vrs.as_ptr(), n, ints.as_mut_ptr())
                        }
                        OtherType::GetBoolean => {
                            lib.fmi2GetBoolean(c, vrs.as_ptr(), n, ints.as_mut_ptr())
                        }
                        OtherType::GetString => {
                            lib.fmi2GetString(c, vrs.as_ptr(), n, strs.as_mut_ptr())
                        }
                        OtherType::SetInteger => {
                            lib.fmi2SetInteger(c, vrs.as_ptr(), n, ints.as_ptr())
                        }
                        OtherType::SetBoolean => {
                            lib.fmi2SetBoolean(c, vrs.as_ptr(), n, ints.as_ptr())
                        }
                        OtherType::SetString => {
                            lib.fmi2SetString(c, vrs.as_ptr(), n, strs.as_ptr())
                        }
                    }
                };
                let what = format!("{name}(vr {vrs:?})");
                self.check(what.clone(), &v, st)?;
                self.unchanged(&before, &what)?;
            }
        }
        Ok(())
    }

    fn do_step(
        &mut self,
        t: &TimeSpec,
        h: &StepSpec,
        no_set_prior: bool,
        before: &[u8],
    ) -> Result<(), String> {
        let m = self.m();
        let time = self.sh.time;
        let stop = self.sh.stop;
        let t = match *t {
            TimeSpec::Exact => time,
            TimeSpec::Near => time + 1e-13 * time.abs().max(1e-3),
            TimeSpec::Off(d) => time + d * (1.0 + time.abs()),
            TimeSpec::Abs(x) => x,
        };
        let h = match *h {
            StepSpec::Val(x) => x,
            StepSpec::ToStop => stop.map_or(1e-3, |s| s - t),
            StepSpec::PastStop(r) => stop.map_or(0.01, |s| s - t + r * (1.0 + s.abs())),
        };
        let mut v = self.state(Func::DoStep, "fmi2DoStep");
        let mut args_bad = false;
        let mut refuse = |v: &mut Verdict, why: String| {
            args_bad = true;
            v.and(Verdict::refuse(why));
        };
        if !(h > 0.0 && h.is_finite()) {
            refuse(
                &mut v,
                format!("communicationStepSize = {h}: expected a finite step > 0"),
            );
        }
        let scale = 1.0 + time.abs();
        let exact_t = t == time;
        if time.is_nan() {
            v.and(Verdict::either("the instance's time is not known"));
        } else if !t.is_finite() || (t - time).abs() > 1e-6 * scale {
            refuse(
                &mut v,
                format!("currentCommunicationPoint = {t}, but the instance is at t = {time}"),
            );
        } else if (t - time).abs() > 1e-12 * scale {
            v.and(Verdict::either(
                "currentCommunicationPoint is close to the instance's time",
            ));
        }
        let mut stop_clear = true;
        if let Some(s) = stop {
            let end = t + h;
            if end > s + 1e-6 * (1.0 + s.abs()) {
                refuse(
                    &mut v,
                    format!("the step from {t} by {h} passes stopTime = {s}"),
                );
            } else if end > s {
                stop_clear = false;
                v.and(Verdict::either("the step ends within rounding of stopTime"));
            }
        }
        let tame = h <= m.step_size.unwrap_or(TAME_STEP)
            && self.sh.tame
            && self.sh.inputs_tame(m)
            && self.sh.params_tame(m);
        if !(tame && exact_t && stop_clear) {
            v.and(Verdict::either("the step may overflow or be refused"));
        }
        let what = format!(
            "fmi2DoStep(currentCommunicationPoint = {}, communicationStepSize = {}, noSetFMUStatePriorToCurrentPoint = {})",
            f(t),
            f(h),
            no_set_prior as i32
        );
        let st = unsafe { self.lib().fmi2DoStep(self.a.c, t, h, no_set_prior as i32) };
        let ok = self.check(what.clone(), &v, st)?;
        let may_change = !args_bad && !self.sh.allowing(Func::DoStep).is_empty();
        if ok {
            self.sh.advance(Func::DoStep);
            self.sh.time = t + h;
            for i in 0..m.vars.len() {
                if self.sh.du[i] != 0.0 {
                    self.sh.values[i] += self.sh.du[i] * h;
                    self.sh.exact[i] = false;
                }
            }
            self.sh.tame &= tame;
            self.probe(&what)?;
        } else if may_change {
            if st == DISCARD {
                self.sh.phases = Phases::one(Phase::StepFailed);
                self.sh.time = f64::NAN;
            } else {
                self.sh.phases = self.sh.phases.or(Phases::one(Phase::Error));
            }
        } else {
            self.unchanged(before, &what)?;
        }
        Ok(())
    }

    fn status(&mut self, func: StatusFn, kind: u32, before: &[u8]) -> Result<(), String> {
        let lib = self.lib();
        let c = self.a.c;
        let name = match func {
            StatusFn::Status => "fmi2GetStatus",
            StatusFn::Real => "fmi2GetRealStatus",
            StatusFn::Integer => "fmi2GetIntegerStatus",
            StatusFn::Boolean => "fmi2GetBooleanStatus",
            StatusFn::String => "fmi2GetStringStatus",
        };
        let mut v = self.state(Func::GetStatus, name);
        let matched = match func {
            StatusFn::Status => kind == sys::fmi2StatusKind_fmi2DoStepStatus,
            StatusFn::String => kind == sys::fmi2StatusKind_fmi2PendingStatus,
            StatusFn::Real => kind == sys::fmi2StatusKind_fmi2LastSuccessfulTime,
            StatusFn::Boolean => kind == sys::fmi2StatusKind_fmi2Terminated,
            StatusFn::Integer => false,
        };
        if !matched {
            v.and(Verdict::refuse(format!(
                "status kind {kind} is not one {name} reports"
            )));
        } else if v.expect == Expect::Succeed {
            v.expect = Expect::SucceedOrDiscard;
        }
        let (mut s, mut r, mut i, mut b, mut p): (sys::fmi2Status, f64, i32, i32, sys::fmi2String) =
            (99, f64::NAN, -7, -7, null());
        let st = unsafe {
            match func {
                StatusFn::Status => lib.fmi2GetStatus(c, kind, &mut s),
                StatusFn::Real => lib.fmi2GetRealStatus(c, kind, &mut r),
                StatusFn::Integer => lib.fmi2GetIntegerStatus(c, kind, &mut i),
                StatusFn::Boolean => lib.fmi2GetBooleanStatus(c, kind, &mut b),
                StatusFn::String => lib.fmi2GetStringStatus(c, kind, &mut p),
            }
        };
        let what = format!("{name}(kind {kind})");
        if self.check(what.clone(), &v, st)? {
            let bad = match func {
                StatusFn::Status => (s > PENDING).then(|| format!("status {s}")),
                // Within rounding: a master's t + h and the FMU's own sum may differ by an ulp.
                StatusFn::Real => (!self.sh.time.is_nan()
                    && (r.is_nan()
                        || (r - self.sh.time).abs() > 1e-12 * (1.0 + self.sh.time.abs())))
                .then(|| {
                    format!(
                        "last successful time {r}, but the instance is at {}",
                        self.sh.time
                    )
                }),
                StatusFn::Boolean => (b != 0 && b != 1).then(|| format!("boolean {b}")),
                StatusFn::String => p.is_null().then(|| "a NULL string".to_string()),
                StatusFn::Integer => None,
            };
            if let Some(bad) = bad {
                return Err(format!("{what} returned fmi2OK with {bad}"));
            }
        }
        self.unchanged(before, &what)
    }

    /// The end of every sequence: fmi2Reset recovers the instance whatever happened, a
    /// simulation after it matches a fresh instance's, and the instance is then put back in
    /// its end state and freed there with the states the master still holds.
    fn finish(&mut self, base: &Baseline) -> Result<(), String> {
        let lib = self.lib();
        let c = self.a.c;
        let mut end: State = null_mut();
        let st = unsafe { lib.fmi2GetFMUstate(c, &mut end) };
        self.check("end: fmi2GetFMUstate(new)".into(), &Verdict::succeed(), st)?;
        let st = unsafe { lib.fmi2Reset(c) };
        self.check("end: fmi2Reset".into(), &Verdict::succeed(), st)?;
        if self.observe()? != base.fresh {
            return Err(
                "after fmi2Reset the instance's state differs from a fresh instance's".into(),
            );
        }
        match standard_run(&self.a) {
            Ok(y)
                if y.iter()
                    .zip(&base.simulated)
                    .all(|(a, b)| a.to_bits() == b.to_bits()) => {}
            Ok(y) => {
                let k = y
                    .iter()
                    .zip(&base.simulated)
                    .position(|(a, b)| a.to_bits() != b.to_bits())
                    .unwrap();
                return Err(format!(
                    "after fmi2Reset a simulation gives {} = {} where a fresh instance gives {}",
                    self.m().vars[k].name,
                    y[k],
                    base.simulated[k]
                ));
            }
            Err(e) => return Err(format!("after fmi2Reset the instance cannot simulate: {e}")),
        }
        self.trace.push(
            "end: the standard start and one step after fmi2Reset -> as a fresh instance".into(),
        );
        let st = unsafe { lib.fmi2SetFMUstate(c, end) };
        self.check(
            "end: fmi2SetFMUstate(the end state)".into(),
            &Verdict::succeed(),
            st,
        )?;
        if self.observe()? != self.a.serialize(end)? {
            return Err("after fmi2SetFMUstate(the end state) the instance is not in it".into());
        }
        if let Some((b, _)) = self.other.take() {
            b.free();
        }
        // Freed in its end state, with the states the master still holds.
        unsafe { lib.fmi2FreeInstance(c) };
        Ok(())
    }
}

// ---- the sequences issue 8 reported ---------------------------------------------------------

/// The bugs found by hand before this test existed, each as the sequence that shows it, run
/// through the same shadow. The step that hung is last: the watchdog ends the process there.
#[test]
fn the_reported_sequences_follow_the_fmi2_state_machine() {
    use ops::{Damage::Field as Bad, Field::*, HandlePick::*, StepSpec::Val as H, Target::New};
    let set = |name, x| Op::SetReal(vec![(VarPick::Named(name), Val::Const(x))]);
    let step = |h| Op::DoStep {
        t: TimeSpec::Exact,
        h: H(h),
        no_set_prior: false,
    };
    let deserialize = |field| Op::Deserialize {
        source: 0,
        damage: Bad(field),
        into: New,
    };
    let initialised = |ops: Vec<Op>| Case {
        logging: false,
        prelude: 3,
        stop: None,
        ops,
    };
    let fresh = |ops: Vec<Op>| Case {
        logging: false,
        prelude: 0,
        stop: None,
        ops,
    };
    let cases: Vec<(&str, Case)> = vec![
        (
            "x_b = -1e308, then a step: NaN outputs with fmi2OK",
            initialised(vec![set("x_b", -1e308), step(1e-3), step(1e-3)]),
        ),
        (
            "k5 = 1e73, then a step: a panic, fmi2Fatal",
            fresh(vec![
                set("k5", 1e73),
                Op::Setup {
                    tolerance: None,
                    start: 0.0,
                    stop: None,
                },
                Op::EnterInit,
                Op::ExitInit,
                step(1e-3),
            ]),
        ),
        (
            "a serialized state with phase Fatal",
            fresh(vec![deserialize(Phase(1 << 7))]),
        ),
        (
            "a serialized state with phase StepCanceled",
            fresh(vec![deserialize(Phase(1 << 4))]),
        ),
        (
            "a serialized state with phase StepFailed",
            fresh(vec![deserialize(Phase(1 << 3))]),
        ),
        (
            "a serialized state with stopTime NaN",
            fresh(vec![deserialize(StopTime(f64::NAN))]),
        ),
        (
            "a serialized state with stopTime inf",
            fresh(vec![deserialize(StopTime(f64::INFINITY))]),
        ),
        (
            "a serialized state with a stop flag of 2",
            fresh(vec![deserialize(StopFlag(2))]),
        ),
        (
            "a serialized state with k_se = 1e100",
            fresh(vec![deserialize(Param(0, 1e100))]),
        ),
        (
            "a state of another instance",
            fresh(vec![Op::SetState(Other)]),
        ),
        (
            "k_se = 1e100, then a step: it never returns",
            initialised(vec![set("k_se", 1e100), step(1e-3)]),
        ),
    ];
    let mut failed = vec![];
    for (what, case) in &cases {
        if let Err(e) = run_case(case) {
            let _ = writeln!(std::io::stderr(), "\n{what}:\n{e}");
            failed.push(*what);
        }
    }
    assert!(
        failed.is_empty(),
        "{} of {} sequences fail: {failed:#?}",
        failed.len(),
        cases.len()
    );
}
