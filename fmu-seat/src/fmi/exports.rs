//! The exported `fmi2*` functions. Each one turns pointers into Rust values, checks the
//! calling sequence in one place ([`call`]), catches any panic (never across the C ABI), and
//! logs every failure through the master's logger with the values involved.
#![allow(non_snake_case)] // the FMI 2.0 function names

use super::instance::{Failure, Instance, Outcome};
use super::lifecycle::{self as allowed, Mask, Phase};
use super::logger::{Category, Logger};
use super::snapshot::{serialized_size, Snapshot};
use crate::description::GUID;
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

/// Runs `body` on the instance behind `c` if the calling sequence allows `func` now.
fn call(
    c: fmi2Component,
    func: &'static str,
    mask: Mask,
    body: impl FnOnce(&mut Instance) -> Outcome,
) -> fmi2Status {
    if c.is_null() {
        return ERROR;
    }
    // SAFETY: a non-null fmi2Component is what fmi2Instantiate returned and fmi2FreeInstance
    // has not yet freed; the standard forbids concurrent calls on one instance.
    let inst = unsafe { &mut *(c as *mut Instance) };
    if inst.log.enabled(Category::Calls) {
        inst.log.log(OK, Category::Calls, func);
    }
    if !mask.allows(inst.phase) {
        let msg = format!(
            "{func}: illegal call sequence: called in state {}, allowed only in {}",
            inst.phase.name(),
            mask.names()
        );
        inst.log.log(ERROR, Category::Error, &msg);
        return ERROR;
    }
    match catch_unwind(AssertUnwindSafe(|| body(&mut *inst))) {
        Ok(Ok(())) => OK,
        Ok(Err(Failure { status, message })) => {
            inst.log.log(
                status,
                Category::for_status(status),
                &format!("{func}: {message}"),
            );
            status
        }
        Err(p) => {
            inst.phase = Phase::Fatal;
            let msg = format!("{func}: internal error: {}", panic_text(p.as_ref()));
            inst.log.log(FATAL, Category::Error, &msg);
            FATAL
        }
    }
}

/// The `n` values at `p` (`what` names the argument in messages).
///
/// # Safety
/// If non-null, `p` points at `n` readable values that outlive the call.
unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Outcome<&'a [T]> {
    if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(Failure::error(format!(
            "{what} is NULL but its length is {n}"
        )))
    } else {
        // SAFETY: as the caller promises.
        Ok(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// # Safety
/// If non-null, `p` points at `n` writable values that outlive the call.
unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Outcome<&'a mut [T]> {
    if n == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err(Failure::error(format!(
            "{what} is NULL but its length is {n}"
        )))
    } else {
        // SAFETY: as the caller promises.
        Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// # Safety
/// If non-null, `p` points at a value writable for the call.
unsafe fn out<'a, T>(p: *mut T, what: &str) -> Outcome<&'a mut T> {
    // SAFETY: as the caller promises.
    unsafe { p.as_mut() }.ok_or_else(|| Failure::error(format!("{what} is NULL")))
}

/// # Safety
/// `s` is NULL or a pointer that fmi2GetFMUstate / fmi2DeSerializeFMUstate returned.
unsafe fn snapshot<'a>(s: fmi2FMUstate) -> Outcome<&'a mut Snapshot> {
    // SAFETY: as the caller promises; the tag check catches most other pointers.
    match unsafe { (s as *mut Snapshot).as_mut() } {
        Some(s) if s.is_valid() => Ok(s),
        Some(_) => Err(Failure::error("the FMU state is not one this FMU made")),
        None => Err(Failure::error("the FMU state is NULL")),
    }
}

/// Stores `snap` at `*state`: over the state already there, or in a new one.
///
/// # Safety
/// `*state` is NULL or a state this FMU made.
unsafe fn store(state: &mut fmi2FMUstate, snap: Snapshot) -> Outcome {
    if state.is_null() {
        *state = Box::into_raw(Box::new(snap)) as fmi2FMUstate;
    } else {
        // SAFETY: as the caller promises.
        *unsafe { snapshot(*state) }? = snap;
    }
    Ok(())
}

fn only_real(kind: &str, vrs: &[fmi2ValueReference]) -> Outcome {
    match vrs.first() {
        None => Ok(()),
        Some(vr) => Err(Failure::error(format!(
            "no {kind} variable has value reference {vr}: this FMU's variables are all Real"
        ))),
    }
}

// ---- Common functions --------------------------------------------------------------------

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    fmi2TypesPlatform.as_ptr() as *const c_char
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    fmi2Version.as_ptr() as *const c_char
}

/// # Safety
/// Arguments as the FMI 2.0 standard defines them.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    _fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    let made = catch_unwind(|| {
        // SAFETY: the master passes NULL or valid callback functions.
        let Some(functions) = (unsafe { functions.as_ref() }) else {
            eprintln!("seat: fmi2Instantiate: functions is NULL: expected the callback functions with a logger");
            return null_mut();
        };
        let Some(callback) = functions.logger else {
            eprintln!(
                "seat: fmi2Instantiate: functions->logger is NULL: expected a logger callback"
            );
            return null_mut();
        };
        // SAFETY: non-null strings from the master are NUL-terminated.
        let name = (!instanceName.is_null()).then(|| unsafe { CStr::from_ptr(instanceName) });
        let log = Logger::new(
            name.map(CStr::to_owned).unwrap_or_default(),
            functions.componentEnvironment,
            callback,
            loggingOn != 0,
        );
        let refuse = |msg: String| {
            log.log(ERROR, Category::Error, &format!("fmi2Instantiate: {msg}"));
            null_mut()
        };
        if name.is_none() {
            return refuse("instanceName is NULL: expected a name for the instance".into());
        }
        if fmuType != fmi2Type_fmi2CoSimulation {
            return refuse(format!(
                "fmuType = {fmuType} (fmi2ModelExchange): this FMU implements Co-Simulation \
                 only, expected fmi2CoSimulation"
            ));
        }
        // SAFETY: as for the name.
        let guid = (!fmuGUID.is_null()).then(|| unsafe { CStr::from_ptr(fmuGUID) });
        let guid = guid.map(|g| g.to_string_lossy().into_owned());
        if guid.as_deref() != Some(GUID) {
            return refuse(format!(
                "fmuGUID = {}: expected {GUID}, this binary's; the modelDescription.xml is \
                 from another FMU or another build",
                guid.as_deref().unwrap_or("NULL")
            ));
        }
        let logging_on = loggingOn != 0;
        Box::into_raw(Box::new(Instance::new(log, logging_on))) as fmi2Component
    });
    made.unwrap_or(null_mut())
}

/// # Safety
/// `c` is NULL or an instance of this FMU not yet freed. Allowed in every state.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    if !c.is_null() {
        // SAFETY: as the caller promises; after this the master must not use `c`.
        let inst = unsafe { Box::from_raw(c as *mut Instance) };
        let _ = catch_unwind(AssertUnwindSafe(move || drop(inst)));
    }
}

/// # Safety
/// Arguments as the FMI 2.0 standard defines them.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    call(
        c,
        "fmi2SetDebugLogging",
        allowed::SET_DEBUG_LOGGING,
        |inst| {
            // SAFETY: the master passes nCategories strings.
            let cats = unsafe { slice(categories, nCategories, "categories") }?;
            let names = cats
                .iter()
                .map(|&s| {
                    // SAFETY: non-null strings from the master are NUL-terminated.
                    (!s.is_null())
                        .then(|| unsafe { CStr::from_ptr(s) }.to_str().ok())
                        .flatten()
                        .ok_or_else(|| Failure::error("a category is NULL or not UTF-8"))
                })
                .collect::<Outcome<Vec<&str>>>()?;
            inst.log.set(loggingOn != 0, &names).map_err(Failure::error)
        },
    )
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    _toleranceDefined: fmi2Boolean,
    _tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    call(
        c,
        "fmi2SetupExperiment",
        allowed::SETUP_EXPERIMENT,
        |inst| inst.setup_experiment(startTime, (stopTimeDefined != 0).then_some(stopTime)),
    )
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    call(
        c,
        "fmi2EnterInitializationMode",
        allowed::ENTER_INITIALIZATION_MODE,
        |inst| inst.enter_initialization_mode(),
    )
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    call(
        c,
        "fmi2ExitInitializationMode",
        allowed::EXIT_INITIALIZATION_MODE,
        |inst| inst.exit_initialization_mode(),
    )
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    call(c, "fmi2Terminate", allowed::TERMINATE, |inst| {
        inst.terminate()
    })
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    call(c, "fmi2Reset", allowed::RESET, |inst| inst.reset())
}

// ---- Getting and setting values ----------------------------------------------------------

/// # Safety
/// `vr` and `value` point at `nvr` values.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    call(c, "fmi2GetReal", allowed::GET, |inst| {
        // SAFETY: as the caller promises.
        let (vrs, values) = unsafe { (slice(vr, nvr, "vr")?, slice_mut(value, nvr, "value")?) };
        inst.get_real(vrs, values)
    })
}

/// # Safety
/// `vr` and `value` point at `nvr` values.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    call(c, "fmi2SetReal", allowed::SET, |inst| {
        // SAFETY: as the caller promises.
        let (vrs, values) = unsafe { (slice(vr, nvr, "vr")?, slice(value, nvr, "value")?) };
        inst.set_real(vrs, values)
    })
}

/// # Safety
/// `vr` points at `nvr` value references.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: as the caller promises.
    call(c, "fmi2GetInteger", allowed::GET, |_| {
        only_real("Integer", unsafe { slice(vr, nvr, "vr") }?)
    })
}

/// # Safety
/// `vr` points at `nvr` value references.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: as the caller promises.
    call(c, "fmi2GetBoolean", allowed::GET, |_| {
        only_real("Boolean", unsafe { slice(vr, nvr, "vr") }?)
    })
}

/// # Safety
/// `vr` points at `nvr` value references.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: as the caller promises.
    call(c, "fmi2GetString", allowed::GET, |_| {
        only_real("String", unsafe { slice(vr, nvr, "vr") }?)
    })
}

/// # Safety
/// `vr` points at `nvr` value references.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *const fmi2Integer,
) -> fmi2Status {
    // SAFETY: as the caller promises.
    call(c, "fmi2SetInteger", allowed::SET, |_| {
        only_real("Integer", unsafe { slice(vr, nvr, "vr") }?)
    })
}

/// # Safety
/// `vr` points at `nvr` value references.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *const fmi2Boolean,
) -> fmi2Status {
    // SAFETY: as the caller promises.
    call(c, "fmi2SetBoolean", allowed::SET, |_| {
        only_real("Boolean", unsafe { slice(vr, nvr, "vr") }?)
    })
}

/// # Safety
/// `vr` points at `nvr` value references.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *const fmi2String,
) -> fmi2Status {
    // SAFETY: as the caller promises.
    call(c, "fmi2SetString", allowed::SET, |_| {
        only_real("String", unsafe { slice(vr, nvr, "vr") }?)
    })
}

// ---- FMU state ---------------------------------------------------------------------------

/// # Safety
/// `state` points at NULL or at a state this FMU made.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    call(c, "fmi2GetFMUstate", allowed::FMU_STATE, |inst| {
        // SAFETY: as the caller promises.
        unsafe { store(out(state, "FMUstate")?, inst.snapshot()) }
    })
}

/// # Safety
/// `state` is a state this FMU made.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    call(c, "fmi2SetFMUstate", allowed::FMU_STATE, |inst| {
        // SAFETY: as the caller promises.
        let snap = unsafe { snapshot(state) }?;
        inst.restore(snap);
        Ok(())
    })
}

/// # Safety
/// `state` points at NULL or at a state this FMU made.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    call(c, "fmi2FreeFMUstate", allowed::FMU_STATE, |_| {
        // SAFETY: as the caller promises.
        let state = unsafe { out(state, "FMUstate")? };
        if !state.is_null() {
            // SAFETY: checked as one of ours; the master no longer uses it after this call.
            unsafe { snapshot(*state)? };
            drop(unsafe { Box::from_raw(*state as *mut Snapshot) });
            *state = null_mut();
        }
        Ok(())
    })
}

/// # Safety
/// `state` is a state this FMU made; `size` is writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    call(c, "fmi2SerializedFMUstateSize", allowed::FMU_STATE, |_| {
        // SAFETY: as the caller promises.
        unsafe { snapshot(state)? };
        *unsafe { out(size, "size")? } = serialized_size();
        Ok(())
    })
}

/// # Safety
/// `state` is a state this FMU made; `serializedState` has `size` writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    state: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    call(c, "fmi2SerializeFMUstate", allowed::FMU_STATE, |_| {
        // SAFETY: as the caller promises.
        let snap = unsafe { snapshot(state)? };
        if size < serialized_size() {
            return Err(Failure::error(format!(
                "size = {size} bytes: expected {} (fmi2SerializedFMUstateSize)",
                serialized_size()
            )));
        }
        let bytes = snap.serialize();
        // SAFETY: as the caller promises.
        let buf = unsafe { slice_mut(serializedState as *mut u8, bytes.len(), "serializedState")? };
        buf.copy_from_slice(&bytes);
        Ok(())
    })
}

/// # Safety
/// `serializedState` has `size` readable bytes; `state` points at NULL or a state of this FMU.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    call(c, "fmi2DeSerializeFMUstate", allowed::FMU_STATE, |_| {
        // SAFETY: as the caller promises.
        let bytes = unsafe { slice(serializedState as *const u8, size, "serializedState")? };
        let snap = Snapshot::deserialize(bytes).map_err(Failure::error)?;
        // SAFETY: as the caller promises.
        unsafe { store(out(state, "FMUstate")?, snap) }
    })
}

/// # Safety
/// The arrays have the lengths given.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    call(
        c,
        "fmi2GetDirectionalDerivative",
        allowed::GET_DIRECTIONAL_DERIVATIVE,
        |inst| {
            // SAFETY: as the caller promises.
            let (unknowns, knowns, dv_known, dv_unknown) = unsafe {
                (
                    slice(vUnknown_ref, nUnknown, "vUnknown_ref")?,
                    slice(vKnown_ref, nKnown, "vKnown_ref")?,
                    slice(dvKnown, nKnown, "dvKnown")?,
                    slice_mut(dvUnknown, nUnknown, "dvUnknown")?,
                )
            };
            inst.directional_derivative(unknowns, knowns, dv_known, dv_unknown)
        },
    )
}

// ---- Co-Simulation -----------------------------------------------------------------------

/// # Safety
/// The arrays have `nvr` entries.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    call(
        c,
        "fmi2SetRealInputDerivatives",
        allowed::SET_REAL_INPUT_DERIVATIVES,
        |inst| {
            // SAFETY: as the caller promises.
            let (vrs, orders, values) = unsafe {
                (
                    slice(vr, nvr, "vr")?,
                    slice(order, nvr, "order")?,
                    slice(value, nvr, "value")?,
                )
            };
            inst.set_input_derivatives(vrs, orders, values)
        },
    )
}

/// # Safety
/// The arrays have `nvr` entries.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    call(
        c,
        "fmi2GetRealOutputDerivatives",
        allowed::GET_REAL_OUTPUT_DERIVATIVES,
        |inst| {
            // SAFETY: as the caller promises.
            let (vrs, orders, values) = unsafe {
                (
                    slice(vr, nvr, "vr")?,
                    slice(order, nvr, "order")?,
                    slice_mut(value, nvr, "value")?,
                )
            };
            inst.get_output_derivatives(vrs, orders, values)
        },
    )
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    call(c, "fmi2DoStep", allowed::DO_STEP, |inst| {
        inst.do_step(currentCommunicationPoint, communicationStepSize)
    })
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    call(c, "fmi2CancelStep", allowed::CANCEL_STEP, |_| Ok(()))
}

const NO_ASYNC: &str = "this FMU completes every fmi2DoStep before returning (never fmi2Pending)";

/// # Safety
/// `value` is writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    _value: *mut fmi2Status,
) -> fmi2Status {
    call(c, "fmi2GetStatus", allowed::GET_STATUS, |_| {
        Err(Failure::discard(format!(
            "status kind {s}: no fmi2Status to report: {NO_ASYNC}"
        )))
    })
}

/// # Safety
/// `value` is writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    call(c, "fmi2GetRealStatus", allowed::GET_STATUS, |inst| {
        if s != fmi2StatusKind_fmi2LastSuccessfulTime {
            return Err(Failure::discard(format!(
                "status kind {s}: the only Real status is fmi2LastSuccessfulTime"
            )));
        }
        // SAFETY: as the caller promises.
        *unsafe { out(value, "value")? } = inst.time();
        Ok(())
    })
}

/// # Safety
/// `value` is writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    call(c, "fmi2GetIntegerStatus", allowed::GET_STATUS, |_| {
        Err(Failure::discard(format!(
            "status kind {s}: FMI 2.0 defines no Integer status"
        )))
    })
}

/// # Safety
/// `value` is writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    call(c, "fmi2GetBooleanStatus", allowed::GET_STATUS, |_| {
        if s != fmi2StatusKind_fmi2Terminated {
            return Err(Failure::discard(format!(
                "status kind {s}: the only Boolean status is fmi2Terminated"
            )));
        }
        // SAFETY: as the caller promises. The model never asks to end the simulation.
        *unsafe { out(value, "value")? } = fmi2False as fmi2Boolean;
        Ok(())
    })
}

/// # Safety
/// `value` is writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    _value: *mut fmi2String,
) -> fmi2Status {
    call(c, "fmi2GetStringStatus", allowed::GET_STATUS, |_| {
        Err(Failure::discard(format!(
            "status kind {s}: no pending step to describe: {NO_ASYNC}"
        )))
    })
}
