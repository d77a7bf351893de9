//! The FMI 2.0 calling-sequence state machines, Co-Simulation (FMI 2.0.4 §4.2.4) and Model
//! Exchange (§3.2.3), as data: a bit per state and, per function, the mask of states in which
//! the standard allows it. One set of states serves both: a Co-Simulation instance never
//! enters EventMode or ContinuousTimeMode, a Model Exchange one never StepComplete, so a
//! function of the other interface is refused by its mask.
#![forbid(unsafe_code)]

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    Instantiated = 1 << 0,
    InitializationMode = 1 << 1,
    StepComplete = 1 << 2,
    StepFailed = 1 << 3,
    StepCanceled = 1 << 4,
    Terminated = 1 << 5,
    Error = 1 << 6,
    Fatal = 1 << 7,
    /// Model Exchange: after fmi2ExitInitializationMode and fmi2EnterEventMode.
    EventMode = 1 << 8,
    /// Model Exchange: after fmi2EnterContinuousTimeMode, while a solver integrates.
    ContinuousTimeMode = 1 << 9,
}

const ALL: [Phase; 10] = [
    Phase::Instantiated,
    Phase::InitializationMode,
    Phase::StepComplete,
    Phase::StepFailed,
    Phase::StepCanceled,
    Phase::Terminated,
    Phase::Error,
    Phase::Fatal,
    Phase::EventMode,
    Phase::ContinuousTimeMode,
];

impl Phase {
    pub fn name(self) -> &'static str {
        match self {
            Phase::Instantiated => "Instantiated",
            Phase::InitializationMode => "InitializationMode",
            Phase::StepComplete => "StepComplete",
            Phase::StepFailed => "StepFailed",
            Phase::StepCanceled => "StepCanceled",
            Phase::Terminated => "Terminated",
            Phase::Error => "Error",
            Phase::Fatal => "Fatal",
            Phase::EventMode => "EventMode",
            Phase::ContinuousTimeMode => "ContinuousTimeMode",
        }
    }

    /// The state's name in FMI 3.0's terms (Co-Simulation's StepComplete is its StepMode,
    /// StepFailed its StepDiscarded).
    pub fn name3(self) -> &'static str {
        match self {
            Phase::StepComplete => "StepMode",
            Phase::StepFailed => "StepDiscarded",
            p => p.name(),
        }
    }

    pub fn from_bits(bits: u32) -> Option<Phase> {
        ALL.into_iter().find(|p| *p as u32 == bits)
    }
}

/// A set of phases.
#[derive(Clone, Copy, Debug)]
pub struct Mask(u32);

impl Mask {
    pub fn allows(self, p: Phase) -> bool {
        self.0 & p as u32 != 0
    }

    /// "InitializationMode, StepComplete", for messages.
    pub fn names(self) -> String {
        self.names_in(false)
    }

    /// [`Mask::names`] in FMI 3.0's terms when `fmi3`.
    pub fn names_in(self, fmi3: bool) -> String {
        if self.0 == 0 {
            return if fmi3 {
                "no state: this FMU never returns early from fmi3DoStep, so no step is in progress"
            } else {
                "no state: this FMU never returns fmi2Pending, so no step is in progress"
            }
            .into();
        }
        let names: Vec<&str> = ALL
            .iter()
            .filter(|p| self.allows(**p))
            .map(|p| if fmi3 { p.name3() } else { p.name() })
            .collect();
        names.join(", ")
    }
}

use Phase::*;

const fn mask(phases: &[Phase]) -> Mask {
    let mut bits = 0;
    let mut i = 0;
    while i < phases.len() {
        bits |= phases[i] as u32;
        i += 1;
    }
    Mask(bits)
}

/// Every state but Fatal.
pub const ANY_BUT_FATAL: Mask = mask(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
    EventMode,
    ContinuousTimeMode,
]);
pub const SET_DEBUG_LOGGING: Mask = ANY_BUT_FATAL;
pub const RESET: Mask = ANY_BUT_FATAL;
pub const FMU_STATE: Mask = ANY_BUT_FATAL;
pub const SETUP_EXPERIMENT: Mask = mask(&[Instantiated]);
pub const ENTER_INITIALIZATION_MODE: Mask = mask(&[Instantiated]);
pub const EXIT_INITIALIZATION_MODE: Mask = mask(&[InitializationMode]);
pub const TERMINATE: Mask = mask(&[StepComplete, StepFailed, EventMode, ContinuousTimeMode]);
pub const GET: Mask = mask(&[
    InitializationMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
    EventMode,
    ContinuousTimeMode,
]);
/// In ContinuousTimeMode only continuous inputs may be set (the layer's set rules check it).
pub const SET: Mask = mask(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    EventMode,
    ContinuousTimeMode,
]);
pub const GET_DIRECTIONAL_DERIVATIVE: Mask = GET;
pub const SET_REAL_INPUT_DERIVATIVES: Mask =
    mask(&[Instantiated, InitializationMode, StepComplete]);
pub const GET_REAL_OUTPUT_DERIVATIVES: Mask =
    mask(&[StepComplete, StepFailed, StepCanceled, Terminated, Error]);
pub const DO_STEP: Mask = mask(&[StepComplete]);
/// This FMU never returns fmi2Pending, so no step is ever in progress to cancel.
pub const CANCEL_STEP: Mask = mask(&[]);
/// The phases an FMU state can hold: those this layer can be in when fmi2GetFMUstate is
/// called (it never returns fmi2Discard or fmi2Pending from fmi2DoStep, so never StepFailed
/// or StepCanceled; no call is possible in Fatal). Deserialisation refuses any other.
pub const STATE_PHASES: Mask = mask(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    Terminated,
    Error,
    EventMode,
    ContinuousTimeMode,
]);
/// The phases a Co-Simulation instance can be in, and so take up from an FMU state.
pub const CO_SIMULATION_PHASES: Mask = mask(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
    Fatal,
]);
/// The phases a Model Exchange instance can be in.
pub const MODEL_EXCHANGE_PHASES: Mask = mask(&[
    Instantiated,
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
    Fatal,
]);

// ---- Model Exchange (FMI 2.0.4 §3.2.3) ----------------------------------------------------
pub const ENTER_EVENT_MODE: Mask = mask(&[EventMode, ContinuousTimeMode]);
pub const NEW_DISCRETE_STATES: Mask = mask(&[EventMode]);
pub const ENTER_CONTINUOUS_TIME_MODE: Mask = mask(&[EventMode]);
pub const COMPLETED_INTEGRATOR_STEP: Mask = mask(&[ContinuousTimeMode]);
pub const SET_TIME: Mask = mask(&[EventMode, ContinuousTimeMode]);
pub const SET_CONTINUOUS_STATES: Mask = mask(&[ContinuousTimeMode]);
pub const GET_EVENT_INDICATORS: Mask = mask(&[
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
]);
pub const GET_CONTINUOUS_STATES: Mask = GET_EVENT_INDICATORS;
pub const GET_DERIVATIVES: Mask = GET_EVENT_INDICATORS;
pub const GET_NOMINALS_OF_CONTINUOUS_STATES: Mask = mask(&[
    Instantiated,
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
]);
pub const GET_STATUS: Mask = mask(&[StepComplete, StepFailed, StepCanceled, Terminated]);

// ---- FMI 3.0 (FMI 3.0.1 §3.2.3, §3.3, §4.2): StepComplete stands for Step Mode, StepFailed
// for StepDiscarded; this FMU has no event mode in Co-Simulation, no clocks and no
// configuration mode. Functions whose FMI 2.0 mask is the same reuse it.
pub const GET3: Mask = mask(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
    EventMode,
    ContinuousTimeMode,
]);
pub const DERIVATIVES3: Mask = mask(&[
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
    EventMode,
    ContinuousTimeMode,
]);
pub const ENTER_EVENT_MODE3: Mask = mask(&[ContinuousTimeMode]);
pub const UPDATE_DISCRETE_STATES3: Mask = mask(&[EventMode]);
/// Functions this FMU refuses in every state with a message saying why (no clocks, no
/// structural parameters, no event mode in Co-Simulation, ...).
pub const ANY: Mask = ANY_BUT_FATAL;
