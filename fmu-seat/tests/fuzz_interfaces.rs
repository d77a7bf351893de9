//! Random call sequences through the interfaces beside FMI 2.0 Co-Simulation (whose own fuzz
//! test is `fuzz_sequences.rs`): FMI 2.0 Model Exchange, FMI 3.0 Co-Simulation and FMI 3.0
//! Model Exchange, each checked against a shadow of its state machine (FMI 2.0.4 §3.2.3,
//! FMI 3.0.1 §3.2.3 and §4.2, with this FMU's capabilities: no events, no event mode in
//! Co-Simulation).
//!
//! A sequence is 1–30 calls on one instance: initialisation, inputs and parameters (finite,
//! NaN, ±inf, outside the declared range), time (forward, backward, before the start, NaN),
//! continuous states (18 values, a wrong count, a NaN among them), derivatives, event and
//! continuous-time mode, the event iteration, completed steps, fmi3DoStep (right and wrong
//! communication points, bad step sizes), FMU states, terminate and reset. It fails on an
//! fmi…OK where the shadow or the arguments forbid the call, a refusal of a legal call with
//! valid arguments, a fatal status, a non-finite value returned with OK, or a refused call
//! that changed the instance (its serialized FMU state before and after).
//!
//! `FUZZ_CASES` sets the sequences per interface (default 200: a few seconds each).

mod common;
use common::*;
use fmi::fmi2::binding as sys;
use fmi_export::fmi_sys::fmi3::{self as f3, Fmi3Binding};
use proptest::prelude::*;
use std::ffi::{c_void, CString};
use std::ptr::null_mut;
use std::sync::OnceLock;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Api {
    Me2,
    Cs3,
    Me3,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Phase {
    Instantiated,
    Init,
    Event,
    Continuous,
    Step,
    Terminated,
}

#[derive(Clone, Debug)]
enum Op {
    EnterInit,
    ExitInit,
    SetInput(f64),
    SetKse(f64),
    SetTime(f64),
    SetStates(usize, f64),
    GetDerivatives(usize),
    EnterEvent,
    EnterContinuous,
    NewDiscrete,
    Completed,
    DoStep(f64, f64),
    StateRoundTrip,
    Terminate,
    Reset,
}

fn value() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -0.05f64..0.05,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(-1e3),
    ]
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        3 => Just(Op::EnterInit),
        3 => Just(Op::ExitInit),
        4 => value().prop_map(Op::SetInput),
        2 => prop_oneof![Just(30000.0), Just(50.0), Just(f64::NAN)].prop_map(Op::SetKse),
        3 => prop_oneof![0.0f64..2.0, Just(-1.0), Just(f64::NAN)].prop_map(Op::SetTime),
        3 => (prop_oneof![8 => Just(18usize), 1 => Just(15usize)], value()).prop_map(|(n, v)| Op::SetStates(n, v)),
        3 => prop_oneof![4 => Just(18usize), 1 => Just(3usize)].prop_map(Op::GetDerivatives),
        2 => Just(Op::EnterEvent),
        3 => Just(Op::EnterContinuous),
        2 => Just(Op::NewDiscrete),
        2 => Just(Op::Completed),
        4 => (prop_oneof![4 => Just(0.0), 1 => Just(0.5)], prop_oneof![4 => Just(1e-3), 1 => Just(0.0), 1 => Just(0.2)])
            .prop_map(|(dt, h)| Op::DoStep(dt, h)),
        2 => Just(Op::StateRoundTrip),
        1 => Just(Op::Terminate),
        1 => Just(Op::Reset),
    ]
}

fn lib3() -> &'static Fmi3Binding {
    static LIB: OnceLock<Fmi3Binding> = OnceLock::new();
    LIB.get_or_init(|| unsafe { Fmi3Binding::new(fmu2().library_path()) }.unwrap())
}

fn fmu2() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(Fmu::load)
}

unsafe extern "C" fn quiet(
    _: *mut c_void,
    _: f3::fmi3Status,
    _: f3::fmi3String,
    _: f3::fmi3String,
) {
}

/// One instance of one interface; every call returns 0 (OK) or another status.
struct Driver {
    api: Api,
    c: *mut c_void,
    _inst2: Option<Inst<'static>>,
    time: f64,
}

const X_B: u32 = 26;
const K_SE: u32 = 0;
const A1: u32 = 45;

impl Driver {
    fn new(api: Api) -> Driver {
        let name = CString::new("fuzz").unwrap();
        let token = CString::new(fmu2().guid()).unwrap();
        match api {
            Api::Me2 => {
                let inst = Inst::with(
                    fmu2(),
                    "fuzz-me2",
                    sys::fmi2Type_fmi2ModelExchange,
                    &fmu2().guid(),
                    false,
                )
                .unwrap();
                Driver {
                    api,
                    c: inst.c,
                    _inst2: Some(inst),
                    time: 0.0,
                }
            }
            Api::Cs3 => {
                let c = unsafe {
                    lib3().fmi3InstantiateCoSimulation(
                        name.as_ptr(),
                        token.as_ptr(),
                        std::ptr::null(),
                        false,
                        false,
                        false,
                        false,
                        std::ptr::null(),
                        0,
                        null_mut(),
                        Some(quiet),
                        None,
                    )
                };
                Driver {
                    api,
                    c,
                    _inst2: None,
                    time: 0.0,
                }
            }
            Api::Me3 => {
                let c = unsafe {
                    lib3().fmi3InstantiateModelExchange(
                        name.as_ptr(),
                        token.as_ptr(),
                        std::ptr::null(),
                        false,
                        false,
                        null_mut(),
                        Some(quiet),
                    )
                };
                Driver {
                    api,
                    c,
                    _inst2: None,
                    time: 0.0,
                }
            }
        }
    }

    fn v3(&self) -> bool {
        self.api != Api::Me2
    }

    /// The instance's whole state, through an FMU state's serialization.
    fn snapshot(&self) -> Vec<u8> {
        unsafe {
            let mut s = null_mut();
            let mut size = 0;
            let mut bytes;
            if self.v3() {
                assert_eq!(lib3().fmi3GetFMUState(self.c, &mut s), 0);
                assert_eq!(lib3().fmi3SerializedFMUStateSize(self.c, s, &mut size), 0);
                bytes = vec![0u8; size];
                assert_eq!(
                    lib3().fmi3SerializeFMUState(self.c, s, bytes.as_mut_ptr(), size),
                    0
                );
                assert_eq!(lib3().fmi3FreeFMUState(self.c, &mut s), 0);
            } else {
                let l = &fmu2().lib;
                assert_eq!(l.fmi2GetFMUstate(self.c, &mut s), 0);
                assert_eq!(l.fmi2SerializedFMUstateSize(self.c, s, &mut size), 0);
                bytes = vec![0u8; size];
                assert_eq!(
                    l.fmi2SerializeFMUstate(self.c, s, bytes.as_mut_ptr() as *mut i8, size),
                    0
                );
                assert_eq!(l.fmi2FreeFMUstate(self.c, &mut s), 0);
            }
            bytes
        }
    }

    fn set(&self, vr: u32, v: f64) -> u32 {
        unsafe {
            if self.v3() {
                lib3().fmi3SetFloat64(self.c, &vr, 1, &v, 1)
            } else {
                fmu2().lib.fmi2SetReal(self.c, &vr, 1, &v)
            }
        }
    }

    fn call(&mut self, op: &Op) -> u32 {
        let (l2, l3, c) = (&fmu2().lib, lib3(), self.c);
        unsafe {
            match (op, self.v3()) {
                (Op::EnterInit, true) => {
                    l3.fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0)
                }
                (Op::EnterInit, false) => {
                    let s = l2.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0);
                    if s != 0 {
                        s
                    } else {
                        l2.fmi2EnterInitializationMode(c)
                    }
                }
                (Op::ExitInit, true) => l3.fmi3ExitInitializationMode(c),
                (Op::ExitInit, false) => l2.fmi2ExitInitializationMode(c),
                (Op::SetInput(v), _) => self.set(X_B, *v),
                (Op::SetKse(v), _) => self.set(K_SE, *v),
                (Op::SetTime(t), true) => l3.fmi3SetTime(c, *t),
                (Op::SetTime(t), false) => l2.fmi2SetTime(c, *t),
                (Op::SetStates(n, v), v3) => {
                    let mut x = vec![0.001; *n];
                    x[3] = *v;
                    if v3 {
                        l3.fmi3SetContinuousStates(c, x.as_ptr(), *n)
                    } else {
                        l2.fmi2SetContinuousStates(c, x.as_ptr(), *n)
                    }
                }
                (Op::GetDerivatives(n), v3) => {
                    let mut d = vec![f64::NAN; *n];
                    let s = if v3 {
                        l3.fmi3GetContinuousStateDerivatives(c, d.as_mut_ptr(), *n)
                    } else {
                        l2.fmi2GetDerivatives(c, d.as_mut_ptr(), *n)
                    };
                    if s == 0 {
                        assert!(d.iter().all(|v| v.is_finite()), "derivatives {d:?} with OK");
                    }
                    s
                }
                (Op::EnterEvent, true) => l3.fmi3EnterEventMode(c),
                (Op::EnterEvent, false) => l2.fmi2EnterEventMode(c),
                (Op::EnterContinuous, true) => l3.fmi3EnterContinuousTimeMode(c),
                (Op::EnterContinuous, false) => l2.fmi2EnterContinuousTimeMode(c),
                (Op::NewDiscrete, true) => {
                    let mut b = [true; 5];
                    let mut t = 0.0;
                    let [a, bb, cc, d, e] = &mut b;
                    l3.fmi3UpdateDiscreteStates(c, a, bb, cc, d, e, &mut t)
                }
                (Op::NewDiscrete, false) => {
                    let mut info: sys::fmi2EventInfo = std::mem::zeroed();
                    l2.fmi2NewDiscreteStates(c, &mut info)
                }
                (Op::Completed, true) => {
                    let (mut a, mut b) = (true, true);
                    l3.fmi3CompletedIntegratorStep(c, true, &mut a, &mut b)
                }
                (Op::Completed, false) => {
                    let (mut a, mut b) = (1, 1);
                    l2.fmi2CompletedIntegratorStep(c, 1, &mut a, &mut b)
                }
                (Op::DoStep(dt, h), true) => {
                    let (mut e, mut s, mut r, mut last) = (true, true, true, 0.0);
                    let st = l3.fmi3DoStep(
                        c,
                        self.time + dt,
                        *h,
                        false,
                        &mut e,
                        &mut s,
                        &mut r,
                        &mut last,
                    );
                    if st == 0 {
                        assert!(!e && !s && !r, "fmi3DoStep flags");
                        self.time = last;
                    }
                    st
                }
                (Op::DoStep(..), false) => u32::MAX, // not an FMI 2.0 Model Exchange call
                (Op::StateRoundTrip, _) => {
                    let before = self.snapshot();
                    let mut s = null_mut();
                    let st = if self.v3() {
                        l3.fmi3GetFMUState(c, &mut s)
                            | l3.fmi3SetFMUState(c, s)
                            | l3.fmi3FreeFMUState(c, &mut s)
                    } else {
                        l2.fmi2GetFMUstate(c, &mut s)
                            | l2.fmi2SetFMUstate(c, s)
                            | l2.fmi2FreeFMUstate(c, &mut s)
                    };
                    assert_eq!(
                        self.snapshot(),
                        before,
                        "a state round trip changed the instance"
                    );
                    st
                }
                (Op::Terminate, true) => l3.fmi3Terminate(c),
                (Op::Terminate, false) => l2.fmi2Terminate(c),
                (Op::Reset, true) => l3.fmi3Reset(c),
                (Op::Reset, false) => l2.fmi2Reset(c),
            }
        }
    }
}

impl Drop for Driver {
    fn drop(&mut self) {
        if self.v3() {
            unsafe { lib3().fmi3FreeInstance(self.c) }
        }
    }
}

/// What the shadow expects: `Some(next phase)` for OK, `None` for a refusal (state unchanged).
fn shadow(api: Api, p: Phase, op: &Op, time: f64) -> Option<Phase> {
    use Phase::*;
    let me = api != Api::Cs3;
    let finite = |v: f64| v.is_finite();
    match op {
        Op::EnterInit => (p == Instantiated).then_some(Init),
        Op::ExitInit => (p == Init).then_some(if me { Event } else { Step }),
        Op::SetInput(v) => (matches!(p, Instantiated | Init | Event | Continuous | Step)
            && finite(*v))
        .then_some(p),
        Op::SetKse(v) => (matches!(p, Instantiated | Init | Event | Step)
            && (100.0..=1e6).contains(v))
        .then_some(p),
        Op::SetTime(t) => (me && matches!(p, Event | Continuous) && *t >= 0.0).then_some(p),
        Op::SetStates(n, v) => (me && p == Continuous && *n == 18 && finite(*v)).then_some(p),
        Op::GetDerivatives(n) => {
            (me && matches!(p, Init | Event | Continuous | Terminated) && *n == 18).then_some(p)
        }
        Op::EnterEvent => {
            (me && (p == Continuous || (api == Api::Me2 && p == Event))).then_some(Event)
        }
        Op::EnterContinuous => (me && p == Event).then_some(Continuous),
        Op::NewDiscrete => (me && p == Event).then_some(p),
        Op::Completed => (me && p == Continuous).then_some(p),
        Op::DoStep(dt, h) => {
            let _ = time;
            (api == Api::Cs3 && p == Step && *dt == 0.0 && *h > 0.0 && *h <= 0.1).then_some(p)
        }
        Op::StateRoundTrip => Some(p),
        Op::Terminate => (matches!(p, Event | Continuous | Step)).then_some(Terminated),
        Op::Reset => Some(Instantiated),
    }
}

fn run(api: Api, ops: &[Op]) -> Result<(), TestCaseError> {
    let mut d = Driver::new(api);
    prop_assert!(!d.c.is_null());
    let mut phase = Phase::Instantiated;
    for (k, op) in ops.iter().enumerate() {
        if api == Api::Me2 && matches!(op, Op::DoStep(..)) {
            continue;
        }
        let before = d.snapshot();
        let s = d.call(op);
        let want = shadow(api, phase, op, d.time);
        prop_assert!(s != 4, "{api:?}: call {k} {op:?} returned Fatal");
        match want {
            Some(next) => {
                prop_assert_eq!(
                    s,
                    0,
                    "{:?}: call {} {:?} in {:?} refused: {:?}",
                    api,
                    k,
                    op,
                    phase,
                    ops
                );
                phase = next;
                if matches!(op, Op::Reset) {
                    d.time = 0.0;
                }
            }
            None => {
                prop_assert_eq!(
                    s,
                    3,
                    "{:?}: call {} {:?} in {:?} not refused: {:?}",
                    api,
                    k,
                    op,
                    phase,
                    ops
                );
                prop_assert!(
                    d.snapshot() == before,
                    "{api:?}: refused call {k} {op:?} changed the instance"
                );
            }
        }
        // Every output readable and finite wherever values can be read.
        if phase != Phase::Instantiated || api != Api::Me2 {
            let mut y = [f64::NAN];
            let st = unsafe {
                if d.v3() {
                    lib3().fmi3GetFloat64(d.c, &A1, 1, y.as_mut_ptr(), 1)
                } else {
                    fmu2().lib.fmi2GetReal(d.c, &A1, 1, y.as_mut_ptr())
                }
            };
            if st == 0 {
                prop_assert!(y[0].is_finite(), "{api:?}: a1 = {} after {op:?}", y[0]);
            }
        }
    }
    Ok(())
}

fn cases() -> u32 {
    std::env::var("FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(200)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn fmi2_model_exchange_sequences(ops in prop::collection::vec(op(), 1..30)) {
        run(Api::Me2, &ops)?;
    }

    #[test]
    fn fmi3_co_simulation_sequences(ops in prop::collection::vec(op(), 1..30)) {
        run(Api::Cs3, &ops)?;
    }

    #[test]
    fn fmi3_model_exchange_sequences(ops in prop::collection::vec(op(), 1..30)) {
        run(Api::Me3, &ops)?;
    }
}
