//! The FMI 2.0 C functions (Co-Simulation, and Model Exchange for a model whose description
//! declares it), generic over the model. [`crate::export_fmu!`]
//! exports each as `fmi2…` for one model type; each export only forwards here. This module
//! holds all of the layer's `unsafe` code (every other module is `#![forbid(unsafe_code)]`).
//!
//! # Unsafe convention
//!
//! Every function here is an `unsafe fn` whose contract is the FMI 2.0 standard's for the
//! function of the same name; it relies on exactly these invariants, and checks what it can:
//!
//! 1. **Instance**: `c` is NULL (checked: fmi2Error) or a pointer `fmi2Instantiate` of this
//!    model returned and `fmi2FreeInstance` has not yet freed. The standard forbids calling
//!    one instance from two threads at once, so the `&mut Instance` made from it is unique.
//! 2. **Arrays**: an array argument with length `n > 0` is NULL (checked: fmi2Error) or
//!    points at `n` initialised values, readable (or writable, for outputs) for the call.
//!    Length 0 never reads the pointer.
//! 3. **Strings**: NULL (checked) or NUL-terminated and readable for the call.
//! 4. **Out pointers** (`fmi2FMUstate*`, `size_t*`, ...): NULL (checked) or writable for the
//!    call.
//! 5. **FMU states** are never dereferenced: they are handles looked up in the instance's
//!    registry ([`crate::states`]), so a foreign or freed one is refused, whatever it is.
//!
//! Each `unsafe` block carries a `// SAFETY:` line naming the invariant it uses. Every body
//! runs inside [`std::panic::catch_unwind`]: a panic becomes fmi2Fatal with a logged message,
//! never an unwind across the C ABI. The calling sequence is checked in one place, `call`,
//! against the masks of [`crate::lifecycle`].
#![allow(non_snake_case, clippy::missing_safety_doc)] // the FMI names; contracts: module top

use crate::instance::{Failure, Instance, Outcome};
use crate::lifecycle::{self as allowed, Mask, Phase};
use crate::logger::{Category, Logger};
use crate::model::Model;
use fmi_sys::fmi2::*;
use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr::null_mut;

const OK: fmi2Status = fmi2Status_fmi2OK;
const ERROR: fmi2Status = fmi2Status_fmi2Error;
const FATAL: fmi2Status = fmi2Status_fmi2Fatal;

fn panic_text(p: &(dyn std::any::Any + Send)) -> &str {
    p.downcast_ref::<&str>()
        .copied()
        .or_else(|| p.downcast_ref::<String>().map(|s| s.as_str()))
        .unwrap_or("panic")
}

#[cold]
#[inline(never)]
fn refuse_sequence<M: Model>(inst: &Instance<M>, func: &str, mask: Mask) -> fmi2Status {
    let msg = format!(
        "{func}: illegal call sequence: called in state {}, allowed only in {}",
        inst.phase_name(),
        mask.names_in(inst.fmi3)
    );
    inst.log.log(ERROR, Category::Error, &msg);
    ERROR
}

#[cold]
#[inline(never)]
fn report<M: Model>(inst: &mut Instance<M>, func: &str, f: Failure) -> fmi2Status {
    let status = f.status();
    let message = if inst.fmi3 {
        fmi3_terms(f.message())
    } else {
        f.message().to_string()
    };
    inst.log.log(
        status,
        Category::for_status(status),
        &format!("{func}: {message}"),
    );
    status
}

/// FMI 2.0 functions and statuses a message may name, with their FMI 3.0 names, longest
/// first where one name begins another.
const FMI3_NAMES: [(&str, &str); 14] = [
    ("fmi2SerializedFMUstateSize", "fmi3SerializedFMUStateSize"),
    ("fmi2SerializeFMUstate", "fmi3SerializeFMUState"),
    ("fmi2DeSerializeFMUstate", "fmi3DeserializeFMUState"),
    ("fmi2GetFMUstate", "fmi3GetFMUState"),
    ("fmi2SetFMUstate", "fmi3SetFMUState"),
    ("fmi2FreeFMUstate", "fmi3FreeFMUState"),
    ("fmi2ExitInitializationMode", "fmi3ExitInitializationMode"),
    ("fmi2EnterInitializationMode", "fmi3EnterInitializationMode"),
    ("fmi2EnterEventMode", "fmi3EnterEventMode"),
    ("fmi2Reset", "fmi3Reset"),
    ("fmi2SetReal", "fmi3SetFloat64"),
    ("fmi2GetReal", "fmi3GetFloat64"),
    ("fmi2DoStep", "fmi3DoStep"),
    ("fmi2Error", "fmi3Error"),
];

/// A message of the shared layer in the terms of the FMI 3.0 API the master called: the
/// layer's checks are written once, naming FMI 2.0's functions.
pub(crate) fn fmi3_terms(message: &str) -> String {
    let mut out = message.to_string();
    for (two, three) in FMI3_NAMES {
        if out.contains(two) {
            out = out.replace(two, three);
        }
    }
    out
}

#[cold]
#[inline(never)]
fn report_panic<M: Model>(
    inst: &mut Instance<M>,
    func: &str,
    p: Box<dyn std::any::Any + Send>,
) -> fmi2Status {
    inst.phase = Phase::Fatal;
    let msg = format!("{func}: internal error: {}", panic_text(p.as_ref()));
    inst.log.log(FATAL, Category::Error, &msg);
    FATAL
}

/// Runs `body` on the instance behind `c` if the calling sequence allows `func` now.
///
/// # Safety
/// Invariant 1 for `c`.
#[inline(always)]
pub(crate) unsafe fn call<M: Model>(
    c: fmi2Component,
    func: &'static str,
    mask: Mask,
    body: impl FnOnce(&mut Instance<M>) -> Outcome,
) -> fmi2Status {
    if c.is_null() {
        return ERROR;
    }
    // SAFETY: invariant 1: a live instance of this model, used by this thread alone.
    let inst = unsafe { &mut *(c as *mut Instance<M>) };
    if inst.log.enabled(Category::Calls) {
        inst.log.log(OK, Category::Calls, func);
    }
    if !mask.allows(inst.phase) {
        return refuse_sequence(inst, func, mask);
    }
    match catch_unwind(AssertUnwindSafe(|| body(&mut *inst))) {
        Ok(Ok(())) => OK,
        Ok(Err(f)) => report(inst, func, f),
        Err(p) => report_panic(inst, func, p),
    }
}

/// The `n` values at `p` (`what` names the argument in messages).
///
/// # Safety
/// Invariant 2 for `p`, `n`.
#[inline(always)]
pub(crate) unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Outcome<&'a [T]> {
    if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(null_array(what, n))
    } else {
        // SAFETY: invariant 2: `p` points at `n` initialised values for the call.
        Ok(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// # Safety
/// Invariant 2 for `p`, `n` (writable).
#[inline(always)]
pub(crate) unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Outcome<&'a mut [T]> {
    if n == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err(null_array(what, n))
    } else {
        // SAFETY: invariant 2: `p` points at `n` writable values for the call.
        Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

#[cold]
fn null_array(what: &str, n: usize) -> Failure {
    Failure::error(format!("{what} is NULL but its length is {n}"))
}

/// # Safety
/// Invariant 4 for `p`.
pub(crate) unsafe fn out<'a, T>(p: *mut T, what: &str) -> Outcome<&'a mut T> {
    // SAFETY: invariant 4: NULL or writable for the call.
    unsafe { p.as_mut() }.ok_or_else(|| Failure::error(format!("{what} is NULL")))
}

/// # Safety
/// Invariant 3 for `s`.
pub(crate) unsafe fn string<'a>(s: fmi2String) -> Option<&'a CStr> {
    // SAFETY: invariant 3: NULL or NUL-terminated, readable for the call.
    (!s.is_null()).then(|| unsafe { CStr::from_ptr(s) })
}

fn only_real(kind: &str, vrs: &[fmi2ValueReference]) -> Outcome {
    match vrs.first() {
        None => Ok(()),
        Some(vr) => Err(Failure::error(format!(
            "no {kind} variable has value reference {vr}: this FMU's variables are all Real"
        ))),
    }
}

pub(crate) fn capability(declared: bool, what: &str) -> Outcome {
    if declared {
        Ok(())
    } else {
        Err(Failure::error(format!(
            "this FMU does not declare {what}=\"true\" in its model description"
        )))
    }
}

// ---- Common functions --------------------------------------------------------------------

pub fn get_types_platform() -> *const c_char {
    fmi2TypesPlatform.as_ptr() as *const c_char
}

pub fn get_version() -> *const c_char {
    fmi2Version.as_ptr() as *const c_char
}

pub unsafe fn instantiate<M: Model>(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    functions: *const fmi2CallbackFunctions,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    let id = M::DESCRIPTION.model_identifier;
    let made = catch_unwind(|| {
        // SAFETY: invariant 4 (read-only): NULL or the master's callback functions.
        let Some(functions) = (unsafe { functions.as_ref() }) else {
            eprintln!("{id}: fmi2Instantiate: functions is NULL: expected the callback functions with a logger");
            return null_mut();
        };
        let Some(callback) = functions.logger else {
            eprintln!(
                "{id}: fmi2Instantiate: functions->logger is NULL: expected a logger callback"
            );
            return null_mut();
        };
        // SAFETY: invariant 3.
        let name = unsafe { string(instanceName) };
        let log = Logger::new(
            name.map(CStr::to_owned).unwrap_or_default(),
            functions.componentEnvironment,
            callback,
            M::DESCRIPTION.log_categories,
            loggingOn != 0,
        );
        let refuse = |msg: String| {
            log.log(ERROR, Category::Error, &format!("fmi2Instantiate: {msg}"));
            null_mut()
        };
        if name.is_none() {
            return refuse("instanceName is NULL: expected a name for the instance".into());
        }
        let me_offered = M::DESCRIPTION.capabilities.model_exchange;
        let model_exchange = match fmuType {
            t if t == fmi2Type_fmi2CoSimulation => false,
            t if t == fmi2Type_fmi2ModelExchange && me_offered => true,
            t if t == fmi2Type_fmi2ModelExchange => {
                return refuse(format!(
                    "fmuType = {fmuType} (fmi2ModelExchange): this FMU implements \
                     Co-Simulation only, expected fmi2CoSimulation"
                ))
            }
            t => {
                return refuse(format!(
                    "fmuType = {t}: expected fmi2ModelExchange (0) or fmi2CoSimulation (1)"
                ))
            }
        };
        let guid = M::DESCRIPTION.guid;
        // SAFETY: invariant 3.
        let given = unsafe { string(fmuGUID) }.map(|g| g.to_string_lossy().into_owned());
        if given.as_deref() != Some(guid) {
            return refuse(format!(
                "fmuGUID = {}: expected {guid}, this binary's; the modelDescription.xml is \
                 from another FMU or another build",
                given.as_deref().unwrap_or("NULL")
            ));
        }
        match Instance::<M>::new(log, loggingOn != 0, model_exchange) {
            Ok(inst) => Box::into_raw(Box::new(inst)) as fmi2Component,
            Err(e) => {
                inst_log_error(e.message());
                null_mut()
            }
        }
    });
    made.unwrap_or(null_mut())
}

#[cold]
fn inst_log_error(msg: &str) {
    eprintln!("fmi2Instantiate: {msg}");
}

/// Frees the instance and every FMU state it holds.
pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    if !c.is_null() {
        // SAFETY: invariant 1; after this call the master no longer uses `c`.
        let inst = unsafe { Box::from_raw(c as *mut Instance<M>) };
        let _ = catch_unwind(AssertUnwindSafe(move || drop(inst)));
    }
}

pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(
            c,
            "fmi2SetDebugLogging",
            allowed::SET_DEBUG_LOGGING,
            |inst| {
                // SAFETY: invariant 2.
                let cats = slice(categories, nCategories, "categories")?;
                let names = cats
                    .iter()
                    .map(|&s| {
                        // SAFETY: invariant 3.
                        string(s)
                            .and_then(|s| s.to_str().ok())
                            .ok_or_else(|| Failure::error("a category is NULL or not UTF-8"))
                    })
                    .collect::<Outcome<Vec<&str>>>()?;
                inst.log.set(loggingOn != 0, &names).map_err(Failure::error)
            },
        )
    }
}

pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(
            c,
            "fmi2SetupExperiment",
            allowed::SETUP_EXPERIMENT,
            |inst| inst.setup_experiment(startTime, (stopTimeDefined != 0).then_some(stopTime)),
        )
    }
}

pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(
            c,
            "fmi2EnterInitializationMode",
            allowed::ENTER_INITIALIZATION_MODE,
            |inst| inst.enter_initialization_mode(),
        )
    }
}

pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(
            c,
            "fmi2ExitInitializationMode",
            allowed::EXIT_INITIALIZATION_MODE,
            |inst| inst.exit_initialization_mode(),
        )
    }
}

pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(c, "fmi2Terminate", allowed::TERMINATE, |inst| {
            inst.terminate()
        })
    }
}

pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe { call::<M>(c, "fmi2Reset", allowed::RESET, |inst| inst.reset()) }
}

// ---- Getting and setting values ----------------------------------------------------------

#[inline]
pub unsafe fn get_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(c, "fmi2GetReal", allowed::GET, |inst| {
            // SAFETY: invariant 2.
            let (vrs, values) = (slice(vr, nvr, "vr")?, slice_mut(value, nvr, "value")?);
            inst.get_real(vrs, values)
        })
    }
}

#[inline]
pub unsafe fn set_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(c, "fmi2SetReal", allowed::SET, |inst| {
            // SAFETY: invariant 2.
            let (vrs, values) = (slice(vr, nvr, "vr")?, slice(value, nvr, "value")?);
            inst.set_real(vrs, values)
        })
    }
}

/// fmi2Get/SetInteger, Boolean, String: the layer supports Real variables only.
pub unsafe fn not_real<M: Model>(
    c: fmi2Component,
    func: &'static str,
    kind: &'static str,
    mask: Mask,
    vr: *const fmi2ValueReference,
    nvr: usize,
) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(c, func, mask, |_| {
            // SAFETY: invariant 2.
            only_real(kind, slice(vr, nvr, "vr")?)
        })
    }
}

pub const GET: Mask = allowed::GET;
pub const SET: Mask = allowed::SET;

// ---- FMU state ---------------------------------------------------------------------------

fn can_get_set<M: Model>() -> Outcome {
    capability(
        M::DESCRIPTION.capabilities.can_get_and_set_fmu_state,
        "canGetAndSetFMUstate",
    )
}

fn can_serialize<M: Model>() -> Outcome {
    capability(
        M::DESCRIPTION.capabilities.can_serialize_fmu_state,
        "canSerializeFMUstate",
    )
}

pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(c, "fmi2GetFMUstate", allowed::FMU_STATE, |inst| {
            can_get_set::<M>()?;
            // SAFETY: invariant 4; the handle in it is only compared (invariant 5).
            inst.get_state(out(state, "FMUstate")?)
        })
    }
}

pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(c, "fmi2SetFMUstate", allowed::FMU_STATE, |inst| {
            can_get_set::<M>()?;
            inst.set_state(state)
        })
    }
}

pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(c, "fmi2FreeFMUstate", allowed::FMU_STATE, |inst| {
            can_get_set::<M>()?;
            // SAFETY: invariant 4.
            inst.free_state(out(state, "FMUstate")?)
        })
    }
}

pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(
            c,
            "fmi2SerializedFMUstateSize",
            allowed::FMU_STATE,
            |inst| {
                can_serialize::<M>()?;
                let n = inst.serialized_size(state)?;
                // SAFETY: invariant 4.
                *out(size, "size")? = n;
                Ok(())
            },
        )
    }
}

pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(c, "fmi2SerializeFMUstate", allowed::FMU_STATE, |inst| {
            can_serialize::<M>()?;
            // SAFETY: invariant 2 (writable, `size` bytes).
            let buf = slice_mut(serializedState as *mut u8, size, "serializedState")?;
            inst.serialize(state, buf)
        })
    }
}

pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(c, "fmi2DeSerializeFMUstate", allowed::FMU_STATE, |inst| {
            can_serialize::<M>()?;
            // SAFETY: invariant 2 (`size` readable bytes).
            let bytes = slice(serializedState as *const u8, size, "serializedState")?;
            // SAFETY: invariant 4.
            inst.deserialize(bytes, out(state, "FMUstate")?)
        })
    }
}

pub unsafe fn get_directional_derivative<M: Model>(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(
            c,
            "fmi2GetDirectionalDerivative",
            allowed::GET_DIRECTIONAL_DERIVATIVE,
            |inst| {
                // SAFETY: invariant 2.
                let (unknowns, knowns, dv_known, dv_unknown) = (
                    slice(vUnknown_ref, nUnknown, "vUnknown_ref")?,
                    slice(vKnown_ref, nKnown, "vKnown_ref")?,
                    slice(dvKnown, nKnown, "dvKnown")?,
                    slice_mut(dvUnknown, nUnknown, "dvUnknown")?,
                );
                inst.directional_derivative(unknowns, knowns, dv_known, dv_unknown)
            },
        )
    }
}

// ---- Co-Simulation -----------------------------------------------------------------------

pub unsafe fn set_real_input_derivatives<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(
            c,
            "fmi2SetRealInputDerivatives",
            allowed::SET_REAL_INPUT_DERIVATIVES,
            |inst| {
                // SAFETY: invariant 2.
                let (vrs, orders, values) = (
                    slice(vr, nvr, "vr")?,
                    slice(order, nvr, "order")?,
                    slice(value, nvr, "value")?,
                );
                inst.set_input_derivatives(vrs, orders, values)
            },
        )
    }
}

pub unsafe fn get_real_output_derivatives<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(
            c,
            "fmi2GetRealOutputDerivatives",
            allowed::GET_REAL_OUTPUT_DERIVATIVES,
            |inst| {
                // SAFETY: invariant 2.
                let (vrs, orders, values) = (
                    slice(vr, nvr, "vr")?,
                    slice(order, nvr, "order")?,
                    slice_mut(value, nvr, "value")?,
                );
                inst.get_output_derivatives(vrs, orders, values)
            },
        )
    }
}

#[inline]
pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(c, "fmi2DoStep", allowed::DO_STEP, |inst| {
            inst.do_step(currentCommunicationPoint, communicationStepSize)
        })
    }
}

pub unsafe fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe { call::<M>(c, "fmi2CancelStep", allowed::CANCEL_STEP, |_| Ok(())) }
}

const NO_ASYNC: &str = "this FMU completes every fmi2DoStep before returning (never fmi2Pending)";

pub unsafe fn get_status<M: Model>(c: fmi2Component, s: fmi2StatusKind) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(c, "fmi2GetStatus", allowed::GET_STATUS, |_| {
            Err(Failure::discard(format!(
                "status kind {s}: no fmi2Status to report: {NO_ASYNC}"
            )))
        })
    }
}

pub unsafe fn get_real_status<M: Model>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(c, "fmi2GetRealStatus", allowed::GET_STATUS, |inst| {
            if s != fmi2StatusKind_fmi2LastSuccessfulTime {
                return Err(Failure::discard(format!(
                    "status kind {s}: the only Real status is fmi2LastSuccessfulTime"
                )));
            }
            // SAFETY: invariant 4.
            *out(value, "value")? = inst.time();
            Ok(())
        })
    }
}

pub unsafe fn get_integer_status<M: Model>(c: fmi2Component, s: fmi2StatusKind) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(c, "fmi2GetIntegerStatus", allowed::GET_STATUS, |_| {
            Err(Failure::discard(format!(
                "status kind {s}: FMI 2.0 defines no Integer status"
            )))
        })
    }
}

pub unsafe fn get_boolean_status<M: Model>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(c, "fmi2GetBooleanStatus", allowed::GET_STATUS, |_| {
            if s != fmi2StatusKind_fmi2Terminated {
                return Err(Failure::discard(format!(
                    "status kind {s}: the only Boolean status is fmi2Terminated"
                )));
            }
            // SAFETY: invariant 4. The layer never asks the master to end the simulation.
            *out(value, "value")? = fmi2False as fmi2Boolean;
            Ok(())
        })
    }
}

pub unsafe fn get_string_status<M: Model>(c: fmi2Component, s: fmi2StatusKind) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(c, "fmi2GetStringStatus", allowed::GET_STATUS, |_| {
            Err(Failure::discard(format!(
                "status kind {s}: no pending step to describe: {NO_ASYNC}"
            )))
        })
    }
}

// ---- Model Exchange ----------------------------------------------------------------------

pub unsafe fn enter_event_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(c, "fmi2EnterEventMode", allowed::ENTER_EVENT_MODE, |inst| {
            inst.enter_event_mode()
        })
    }
}

/// No discrete states and no events: the event iteration ends at once.
pub unsafe fn new_discrete_states<M: Model>(
    c: fmi2Component,
    eventInfo: *mut fmi2EventInfo,
) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(
            c,
            "fmi2NewDiscreteStates",
            allowed::NEW_DISCRETE_STATES,
            |_| {
                // SAFETY: invariant 4.
                let info = out(eventInfo, "eventInfo")?;
                *info = fmi2EventInfo {
                    newDiscreteStatesNeeded: fmi2False as fmi2Boolean,
                    terminateSimulation: fmi2False as fmi2Boolean,
                    nominalsOfContinuousStatesChanged: fmi2False as fmi2Boolean,
                    valuesOfContinuousStatesChanged: fmi2False as fmi2Boolean,
                    nextEventTimeDefined: fmi2False as fmi2Boolean,
                    nextEventTime: 0.0,
                };
                Ok(())
            },
        )
    }
}

pub unsafe fn enter_continuous_time_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(
            c,
            "fmi2EnterContinuousTimeMode",
            allowed::ENTER_CONTINUOUS_TIME_MODE,
            |inst| inst.enter_continuous_time_mode(),
        )
    }
}

/// No step events: neither an event nor the end of the simulation is ever asked for.
pub unsafe fn completed_integrator_step<M: Model>(
    c: fmi2Component,
    enterEventMode: *mut fmi2Boolean,
    terminateSimulation: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(
            c,
            "fmi2CompletedIntegratorStep",
            allowed::COMPLETED_INTEGRATOR_STEP,
            |_| {
                // SAFETY: invariant 4.
                let (enter, stop) = (
                    out(enterEventMode, "enterEventMode")?,
                    out(terminateSimulation, "terminateSimulation")?,
                );
                *enter = fmi2False as fmi2Boolean;
                *stop = fmi2False as fmi2Boolean;
                Ok(())
            },
        )
    }
}

pub unsafe fn set_time<M: Model>(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(c, "fmi2SetTime", allowed::SET_TIME, |inst| {
            inst.set_time(time)
        })
    }
}

pub unsafe fn set_continuous_states<M: Model>(
    c: fmi2Component,
    x: *const fmi2Real,
    nx: usize,
) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(
            c,
            "fmi2SetContinuousStates",
            allowed::SET_CONTINUOUS_STATES,
            |inst| {
                // SAFETY: invariant 2.
                inst.set_continuous_states(slice(x, nx, "x")?)
            },
        )
    }
}

pub unsafe fn get_derivatives<M: Model>(
    c: fmi2Component,
    derivatives: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(c, "fmi2GetDerivatives", allowed::GET_DERIVATIVES, |inst| {
            // SAFETY: invariant 2.
            inst.get_derivatives(slice_mut(derivatives, nx, "derivatives")?)
        })
    }
}

pub unsafe fn get_event_indicators<M: Model>(
    c: fmi2Component,
    _eventIndicators: *mut fmi2Real,
    ni: usize,
) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(
            c,
            "fmi2GetEventIndicators",
            allowed::GET_EVENT_INDICATORS,
            |inst| inst.get_event_indicators(ni),
        )
    }
}

pub unsafe fn get_continuous_states<M: Model>(
    c: fmi2Component,
    x: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(
            c,
            "fmi2GetContinuousStates",
            allowed::GET_CONTINUOUS_STATES,
            |inst| {
                // SAFETY: invariant 2.
                inst.get_continuous_states(slice_mut(x, nx, "x")?)
            },
        )
    }
}

pub unsafe fn get_nominals_of_continuous_states<M: Model>(
    c: fmi2Component,
    x_nominal: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    // SAFETY: invariant 1 for `c`.
    unsafe {
        call::<M>(
            c,
            "fmi2GetNominalsOfContinuousStates",
            allowed::GET_NOMINALS_OF_CONTINUOUS_STATES,
            |inst| {
                // SAFETY: invariant 2.
                inst.get_nominals(slice_mut(x_nominal, nx, "x_nominal")?)
            },
        )
    }
}

/// FMU states instance `c` holds (for tests that states are freed with the instance).
///
/// # Safety
/// Invariant 1 for `c`.
pub unsafe fn states_held<M: Model>(c: fmi2Component) -> Option<usize> {
    // SAFETY: invariant 1: NULL or a live instance.
    unsafe { (c as *const Instance<M>).as_ref() }.map(|i| i.states_held())
}

#[cfg(test)]
mod fmi3_terms_tests {
    use super::fmi3_terms;

    #[test]
    fn messages_name_the_fmi3_functions() {
        assert_eq!(
            fmi3_terms("set only before fmi2ExitInitializationMode; fmi2Reset or fmi2SetFMUstate"),
            "set only before fmi3ExitInitializationMode; fmi3Reset or fmi3SetFMUState"
        );
        assert_eq!(
            fmi3_terms("expected 12 (fmi2SerializedFMUstateSize), from fmi2SerializeFMUstate"),
            "expected 12 (fmi3SerializedFMUStateSize), from fmi3SerializeFMUState"
        );
        assert_eq!(fmi3_terms("no FMI name here"), "no FMI name here");
    }
}
