//! A shadow of the FMI 2.0 Co-Simulation calling-sequence state machine (FMI 2.0 §4.2.4, the
//! table of which function may be called in which state), written from the standard and
//! independent of the FMU's own table, plus what the master knows of the instance: time,
//! stop time, the values it set.
//!
//! The shadow's state is a *set* of phases: after some calls the master cannot know which
//! of two states the FMU is in (a step with valid arguments that returns fmi2Error went to
//! Error if its result was non-finite, or was refused and left the FMU where it was). A call
//! is forbidden if the table allows it in none of the possible states, must-succeed checks
//! apply only when it is allowed in all of them, and a successful call tells which it was.

use super::master::{Causality, Model};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    Instantiated = 1 << 0,
    InitializationMode = 1 << 1,
    StepComplete = 1 << 2,
    /// Never entered: the FMU has `canRunAsynchronuously="false"`, so no fmi2Pending.
    StepInProgress = 1 << 3,
    StepFailed = 1 << 4,
    StepCanceled = 1 << 5,
    Terminated = 1 << 6,
    Error = 1 << 7,
    Fatal = 1 << 8,
}
use Phase::*;

const ALL: [Phase; 9] = [
    Instantiated,
    InitializationMode,
    StepComplete,
    StepInProgress,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
    Fatal,
];

/// A set of phases.
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct Phases(pub u16);

impl Phases {
    pub const NONE: Phases = Phases(0);
    pub const fn of(ps: &[Phase]) -> Phases {
        let mut b = 0;
        let mut i = 0;
        while i < ps.len() {
            b |= ps[i] as u16;
            i += 1;
        }
        Phases(b)
    }
    pub fn one(p: Phase) -> Phases {
        Phases(p as u16)
    }
    pub fn has(self, p: Phase) -> bool {
        self.0 & p as u16 != 0
    }
    pub fn and(self, o: Phases) -> Phases {
        Phases(self.0 & o.0)
    }
    pub fn or(self, o: Phases) -> Phases {
        Phases(self.0 | o.0)
    }
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }
    /// Every phase of `self` is in `o`.
    pub fn within(self, o: Phases) -> bool {
        self.0 & !o.0 == 0
    }
}

impl std::fmt::Debug for Phases {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        let names: Vec<String> = ALL
            .iter()
            .filter(|p| self.has(**p))
            .map(|p| format!("{p:?}"))
            .collect();
        write!(f, "{}", names.join("|"))
    }
}

/// The functions, grouped as the standard's table groups them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Func {
    SetDebugLogging,
    /// fmi2FreeInstance, fmi2Reset and the FMU-state functions share one row pattern.
    Reset,
    FmuState,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    /// fmi2GetReal/Integer/Boolean/String.
    Get,
    /// fmi2SetReal/Integer/Boolean/String.
    Set,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    /// fmi2GetStatus and fmi2Get{Real,Integer,Boolean,String}Status.
    GetStatus,
}

/// Where the standard allows each function (FMI 2.0, table in §4.2.4; "start, end" omitted).
pub fn allowed(f: Func) -> Phases {
    const NOT_IN_PROGRESS: Phases = Phases::of(&[
        Instantiated,
        InitializationMode,
        StepComplete,
        StepFailed,
        StepCanceled,
        Terminated,
        Error,
    ]);
    const GET: Phases = Phases::of(&[
        InitializationMode,
        StepComplete,
        StepFailed,
        StepCanceled,
        Terminated,
        Error,
    ]);
    match f {
        Func::SetDebugLogging => NOT_IN_PROGRESS.or(Phases::one(StepInProgress)),
        Func::Reset | Func::FmuState => NOT_IN_PROGRESS,
        Func::SetupExperiment | Func::EnterInitializationMode => Phases::one(Instantiated),
        Func::ExitInitializationMode => Phases::one(InitializationMode),
        Func::Terminate => Phases::of(&[StepComplete, StepFailed]),
        Func::Get | Func::GetDirectionalDerivative => GET,
        Func::Set | Func::SetRealInputDerivatives => {
            Phases::of(&[Instantiated, InitializationMode, StepComplete])
        }
        Func::GetRealOutputDerivatives => {
            Phases::of(&[StepComplete, StepFailed, StepCanceled, Terminated, Error])
        }
        Func::DoStep => Phases::one(StepComplete),
        Func::CancelStep => Phases::one(StepInProgress),
        Func::GetStatus => Phases::of(&[StepComplete, StepInProgress, StepFailed, Terminated]),
    }
}

/// Where a successful call leaves an instance that was in `p` (only for `p` where the call
/// is allowed).
pub fn next(f: Func, p: Phase) -> Phase {
    match f {
        Func::EnterInitializationMode => InitializationMode,
        Func::ExitInitializationMode => StepComplete,
        Func::Terminate => Terminated,
        Func::Reset => Instantiated,
        _ => p,
    }
}

/// What the shadow requires of a call's status.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Expect {
    /// fmi2OK (or fmi2Warning).
    Succeed,
    /// Anything but success: the state machine or the arguments forbid the call.
    Refuse,
    /// fmi2OK or fmi2Discard (status queries this FMU may not be able to answer).
    SucceedOrDiscard,
    /// Either; the FMU may accept or refuse (never Fatal).
    Either,
}

impl Expect {
    /// Both requirements: the stricter one wins, and a refusal wins over everything.
    pub fn and(self, o: Expect) -> Expect {
        use Expect::*;
        match (self, o) {
            (Refuse, _) | (_, Refuse) => Refuse,
            (Either, _) | (_, Either) => Either,
            (SucceedOrDiscard, _) | (_, SucceedOrDiscard) => SucceedOrDiscard,
            _ => Succeed,
        }
    }
}

/// A value the master sets is "tame" if no reasonable model can overflow from it.
pub const TAME_INPUT: f64 = 1e3;
/// A tame step is at most the model description's default step size (s), or this without one.
pub const TAME_STEP: f64 = 1e-3;

/// What the master knows of an instance (and of each FMU state it holds).
#[derive(Clone, Debug)]
pub struct Shadow {
    pub phases: Phases,
    /// Current communication point (s); NaN when not known (after a discarded step).
    pub time: f64,
    pub stop: Option<f64>,
    /// fmi2SetupExperiment succeeded since instantiation (the standard asks for it before
    /// fmi2EnterInitializationMode).
    pub setup_done: bool,
    /// Per variable: the value of a parameter or input as last set (start values at first).
    pub values: Vec<f64>,
    /// Per variable: `values` is what fmi2GetReal must return (inputs ramped over a step by
    /// their derivatives are only estimated).
    pub exact: Vec<bool>,
    /// Per variable: the input derivative (order 1) last set, zero otherwise.
    pub du: Vec<f64>,
    /// Every step since initialisation was tame: tame inputs, parameters and step sizes,
    /// so the model's state is far from overflowing.
    pub tame: bool,
}

impl Shadow {
    pub fn fresh(m: &Model) -> Shadow {
        let n = m.vars.len();
        Shadow {
            phases: Phases::one(Instantiated),
            time: 0.0,
            stop: None,
            setup_done: false,
            values: m.vars.iter().map(|v| v.start.unwrap_or(f64::NAN)).collect(),
            exact: m
                .vars
                .iter()
                .map(|v| {
                    v.start.is_some()
                        && matches!(v.causality, Causality::Parameter | Causality::Input)
                })
                .collect(),
            du: vec![0.0; n],
            tame: true,
        }
    }

    /// The phases in which `f` is allowed, among the possible ones.
    pub fn allowing(&self, f: Func) -> Phases {
        self.phases.and(allowed(f))
    }

    /// The state machine's requirement for calling `f` now.
    pub fn expect(&self, f: Func) -> Expect {
        let a = self.allowing(f);
        if a.is_empty() {
            Expect::Refuse
        } else if a == self.phases {
            Expect::Succeed
        } else {
            Expect::Either
        }
    }

    /// After `f` succeeded: the phases it was allowed in, moved on.
    pub fn advance(&mut self, f: Func) {
        let mut out = Phases::NONE;
        for p in ALL {
            if self.allowing(f).has(p) {
                out = out.or(Phases::one(next(f, p)));
            }
        }
        self.phases = out;
    }

    /// Parameters whose values no reasonable discretisation should choke on: within the
    /// declared [min, max] when both are declared, else within a factor 10 of the start value.
    pub fn params_tame(&self, m: &Model) -> bool {
        m.vars.iter().enumerate().all(|(i, v)| {
            if v.causality != Causality::Parameter {
                return true;
            }
            let x = self.values[i];
            match (v.min, v.max, v.start) {
                (Some(lo), Some(hi), _) => lo <= x && x <= hi,
                (_, _, Some(s)) if s > 0.0 => s / 10.0 <= x && x <= s * 10.0,
                _ => x == v.start.unwrap_or(x),
            }
        })
    }

    /// Inputs and their derivatives far from overflowing anything (inputs may have ramped
    /// a little past what the master set).
    pub fn inputs_tame(&self, m: &Model) -> bool {
        m.vars.iter().enumerate().all(|(i, v)| {
            v.causality != Causality::Input
                || (self.values[i].abs() <= TAME_INPUT * 1e3 && self.du[i].abs() <= TAME_INPUT)
        })
    }
}
