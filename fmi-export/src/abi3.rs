//! The FMI 3.0 C functions (Co-Simulation and Model Exchange), generic over the model, on the
//! same [`Instance`] as FMI 2.0: the same checks, calling-sequence masks, FMU states and
//! model calls, so FMI 3.0 Co-Simulation gives the same bits as FMI 2.0. [`crate::export_fmu!`]
//! exports each as `fmi3…`.
//!
//! The unsafe convention is [`crate::abi`]'s, with FMI 3.0's names: `instance` for `c`
//! (invariant 1), arrays with their lengths (2), strings (3), out pointers (4), FMU states as
//! handles (5). The differences FMI 3.0 makes: Float64 variables (FMI 2.0's Real), the
//! independent variable `time` (value reference: one past the last variable; read-only),
//! `fmi3EnterInitializationMode` taking the experiment, `fmi3DoStep`'s flags (no event
//! handling, no early return: this FMU never returns early, and declares it), adjoint
//! derivatives, and no input derivatives (FMI 3.0 has none: inputs are held over a step).
#![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]

use crate::abi::{call, capability, out, slice, slice_mut, string};
use crate::instance::{Failure, Instance, Outcome};
use crate::lifecycle::{self as allowed, Mask};
use crate::logger::{Category, Logger};
use crate::model::Model;
use fmi_sys::fmi3::*;
use std::ffi::{c_char, CStr};
use std::panic::catch_unwind;
use std::ptr::null_mut;

pub fn get_version() -> *const c_char {
    fmi3Version.as_ptr() as *const c_char
}

/// The value reference of `time` (FMI 3.0's independent variable): one past the variables.
fn time_vr<M: Model>() -> u32 {
    M::DESCRIPTION.variables.len() as u32
}

#[cold]
fn time_is_read_only() -> Failure {
    Failure::error(
        "time is the independent variable: it cannot be set (Model Exchange: fmi3SetTime; \
         Co-Simulation: fmi3DoStep advances it)",
    )
}

fn same_length(what: &str, n: usize, values: &str, m: usize) -> Outcome {
    if n == m {
        Ok(())
    } else {
        Err(Failure::error(format!(
            "{values} = {m}, {what} = {n}: this FMU's variables are scalars, so expected the same"
        )))
    }
}

#[allow(clippy::too_many_arguments)]
unsafe fn instantiate<M: Model>(
    func: &str,
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    model_exchange: bool,
    refusal: Option<String>,
) -> fmi3Instance {
    let made = catch_unwind(|| {
        // SAFETY: invariant 3.
        let name = unsafe { string(instanceName) };
        let log = Logger::new_fmi3(
            name.map(CStr::to_owned).unwrap_or_default(),
            instanceEnvironment,
            logMessage,
            M::DESCRIPTION.log_categories,
            loggingOn,
        );
        let refuse = |msg: String| {
            log.log(ERROR, Category::Error, &format!("{func}: {msg}"));
            null_mut()
        };
        if name.is_none() {
            return refuse("instanceName is NULL: expected a name for the instance".into());
        }
        if model_exchange && !M::DESCRIPTION.capabilities.model_exchange {
            return refuse("this FMU implements Co-Simulation only".into());
        }
        if let Some(msg) = refusal {
            return refuse(msg);
        }
        let token = M::DESCRIPTION.guid;
        // SAFETY: invariant 3.
        let given = unsafe { string(instantiationToken) }.map(|g| g.to_string_lossy().into_owned());
        if given.as_deref() != Some(token) {
            return refuse(format!(
                "instantiationToken = {}: expected {token}, this binary's; the \
                 modelDescription.xml is from another FMU or another build",
                given.as_deref().unwrap_or("NULL")
            ));
        }
        match Instance::<M>::new(log, loggingOn, model_exchange) {
            Ok(mut inst) => {
                inst.fmi3 = true;
                Box::into_raw(Box::new(inst)) as fmi3Instance
            }
            Err(e) => {
                eprintln!("{func}: {}", e.message());
                null_mut()
            }
        }
    });
    made.unwrap_or(null_mut())
}

const ERROR: fmi3Status = fmi3Status_fmi3Error;

pub unsafe fn instantiate_model_exchange<M: Model>(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    // SAFETY: the arguments are the master's, under the FMI contract.
    unsafe {
        instantiate::<M>(
            "fmi3InstantiateModelExchange",
            instanceName,
            instantiationToken,
            loggingOn,
            instanceEnvironment,
            logMessage,
            true,
            None,
        )
    }
}

pub unsafe fn instantiate_co_simulation<M: Model>(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    loggingOn: fmi3Boolean,
    eventModeUsed: fmi3Boolean,
    nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    let refusal = if eventModeUsed {
        Some(
            "eventModeUsed = true: this FMU has no event mode in Co-Simulation \
             (hasEventMode=\"false\"); expected false"
                .to_string(),
        )
    } else if nRequiredIntermediateVariables > 0 {
        Some(format!(
            "nRequiredIntermediateVariables = {nRequiredIntermediateVariables}: this FMU \
             provides no intermediate update (providesIntermediateUpdate=\"false\"); expected 0"
        ))
    } else {
        None
    };
    // SAFETY: the arguments are the master's, under the FMI contract.
    unsafe {
        instantiate::<M>(
            "fmi3InstantiateCoSimulation",
            instanceName,
            instantiationToken,
            loggingOn,
            instanceEnvironment,
            logMessage,
            false,
            refusal,
        )
    }
}

/// Logs to stderr (there is no instance to log to): this FMU offers no Scheduled Execution.
pub fn instantiate_scheduled_execution<M: Model>() -> fmi3Instance {
    eprintln!(
        "{}: fmi3InstantiateScheduledExecution: this FMU offers Co-Simulation and Model \
         Exchange, not Scheduled Execution",
        M::DESCRIPTION.model_identifier
    );
    null_mut()
}

pub unsafe fn set_debug_logging<M: Model>(
    instance: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    // SAFETY: invariant 1 for `instance`.
    unsafe {
        call::<M>(
            instance,
            "fmi3SetDebugLogging",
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
                inst.log.set(loggingOn, &names).map_err(Failure::error)
            },
        )
    }
}

pub unsafe fn enter_initialization_mode<M: Model>(
    instance: fmi3Instance,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    // SAFETY: invariant 1 for `instance`.
    unsafe {
        call::<M>(
            instance,
            "fmi3EnterInitializationMode",
            allowed::ENTER_INITIALIZATION_MODE,
            |inst| {
                inst.setup_experiment(startTime, stopTimeDefined.then_some(stopTime))?;
                inst.enter_initialization_mode()
            },
        )
    }
}

/// One call with no arguments but the instance (exit initialisation, terminate, ...).
pub unsafe fn simple<M: Model>(
    instance: fmi3Instance,
    func: &'static str,
    mask: Mask,
    body: fn(&mut Instance<M>) -> Outcome,
) -> fmi3Status {
    // SAFETY: invariant 1 for `instance`.
    unsafe { call::<M>(instance, func, mask, body) }
}

pub fn no_event_mode<M: Model>(_: &mut Instance<M>) -> Outcome {
    Err(Failure::error(
        "this FMU has no event mode in Co-Simulation (hasEventMode=\"false\"): \
         fmi3ExitInitializationMode enters Step Mode, and Model Exchange has no Step Mode",
    ))
}

pub fn no_configuration<M: Model>(_: &mut Instance<M>) -> Outcome {
    Err(Failure::error(
        "this FMU has no structural parameters, so no configuration mode",
    ))
}

pub fn no_discrete_states<M: Model>(_: &mut Instance<M>) -> Outcome {
    Err(Failure::error(
        "this FMU has no discrete states to evaluate (providesEvaluateDiscreteStates=\"false\")",
    ))
}

/// Nothing to get or set: this FMU has no variable of `kind` (all are Float64).
pub unsafe fn not_float64<M: Model>(
    instance: fmi3Instance,
    func: &'static str,
    kind: &'static str,
    mask: Mask,
    vr: *const fmi3ValueReference,
    nvr: usize,
) -> fmi3Status {
    // SAFETY: invariant 1 for `instance`.
    unsafe {
        call::<M>(instance, func, mask, |_| {
            // SAFETY: invariant 2.
            match slice(vr, nvr, "valueReferences")?.first() {
                None => Ok(()),
                Some(vr) => Err(Failure::error(format!(
                    "no {kind} variable has value reference {vr}: this FMU's variables are all \
                     Float64"
                ))),
            }
        })
    }
}

/// Clocks, intervals, shifts: this FMU has none.
pub unsafe fn no_clocks<M: Model>(
    instance: fmi3Instance,
    func: &'static str,
    vr: *const fmi3ValueReference,
    nvr: usize,
) -> fmi3Status {
    // SAFETY: invariant 1 for `instance`.
    unsafe {
        call::<M>(instance, func, allowed::ANY, |_| {
            // SAFETY: invariant 2.
            match slice(vr, nvr, "valueReferences")?.first() {
                None => Ok(()),
                Some(vr) => Err(Failure::error(format!(
                    "value reference {vr} is no clock: this FMU has no clocks"
                ))),
            }
        })
    }
}

#[inline]
pub unsafe fn get_float64<M: Model>(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: invariant 1 for `instance`.
    unsafe {
        call::<M>(instance, "fmi3GetFloat64", allowed::GET3, |inst| {
            same_length("nValueReferences", nvr, "nValues", nValues)?;
            // SAFETY: invariant 2.
            let (vrs, out) = (
                slice(vr, nvr, "valueReferences")?,
                slice_mut(values, nvr, "values")?,
            );
            // `time` is one past the variables, so the layer's one pass refuses it as unknown:
            // only then is it looked for (the hot path makes no second pass).
            let time = time_vr::<M>();
            let err = match inst.get_real(vrs, out) {
                Ok(()) => return Ok(()),
                Err(e) => e,
            };
            if !vrs.contains(&time) {
                return Err(err);
            }
            for (&r, o) in vrs.iter().zip(out.iter_mut()) {
                *o = if r == time {
                    inst.time()
                } else {
                    inst.value(r)?
                };
            }
            Ok(())
        })
    }
}

#[inline]
pub unsafe fn set_float64<M: Model>(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: invariant 1 for `instance`.
    unsafe {
        call::<M>(instance, "fmi3SetFloat64", allowed::SET, |inst| {
            same_length("nValueReferences", nvr, "nValues", nValues)?;
            // SAFETY: invariant 2.
            let (vrs, vals) = (
                slice(vr, nvr, "valueReferences")?,
                slice(values, nvr, "values")?,
            );
            // All or none: refused as unknown by the layer's one pass, `time` gets its own
            // message (looked for only then).
            inst.set_real(vrs, vals).map_err(|e| {
                if vrs.contains(&time_vr::<M>()) {
                    time_is_read_only()
                } else {
                    e
                }
            })
        })
    }
}

// ---- FMU state ---------------------------------------------------------------------------

fn can_get_set<M: Model>() -> Outcome {
    capability(
        M::DESCRIPTION.capabilities.can_get_and_set_fmu_state,
        "canGetAndSetFMUState",
    )
}

fn can_serialize<M: Model>() -> Outcome {
    capability(
        M::DESCRIPTION.capabilities.can_serialize_fmu_state,
        "canSerializeFMUState",
    )
}

pub unsafe fn get_fmu_state<M: Model>(
    instance: fmi3Instance,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: invariant 1 for `instance`.
    unsafe {
        call::<M>(instance, "fmi3GetFMUState", allowed::FMU_STATE, |inst| {
            can_get_set::<M>()?;
            // SAFETY: invariant 4; the handle in it is only compared (invariant 5).
            inst.get_state(out(state, "FMUState")?)
        })
    }
}

pub unsafe fn set_fmu_state<M: Model>(instance: fmi3Instance, state: fmi3FMUState) -> fmi3Status {
    // SAFETY: invariant 1 for `instance`.
    unsafe {
        call::<M>(instance, "fmi3SetFMUState", allowed::FMU_STATE, |inst| {
            can_get_set::<M>()?;
            inst.set_state(state)
        })
    }
}

pub unsafe fn free_fmu_state<M: Model>(
    instance: fmi3Instance,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: invariant 1 for `instance`.
    unsafe {
        call::<M>(instance, "fmi3FreeFMUState", allowed::FMU_STATE, |inst| {
            can_get_set::<M>()?;
            // SAFETY: invariant 4.
            inst.free_state(out(state, "FMUState")?)
        })
    }
}

pub unsafe fn serialized_fmu_state_size<M: Model>(
    instance: fmi3Instance,
    state: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    // SAFETY: invariant 1 for `instance`.
    unsafe {
        call::<M>(
            instance,
            "fmi3SerializedFMUStateSize",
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
    instance: fmi3Instance,
    state: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    // SAFETY: invariant 1 for `instance`.
    unsafe {
        call::<M>(
            instance,
            "fmi3SerializeFMUState",
            allowed::FMU_STATE,
            |inst| {
                can_serialize::<M>()?;
                // SAFETY: invariant 2 (writable, `size` bytes).
                let buf = slice_mut(serializedState, size, "serializedState")?;
                inst.serialize(state, buf)
            },
        )
    }
}

pub unsafe fn deserialize_fmu_state<M: Model>(
    instance: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: invariant 1 for `instance`.
    unsafe {
        call::<M>(
            instance,
            "fmi3DeserializeFMUState",
            allowed::FMU_STATE,
            |inst| {
                can_serialize::<M>()?;
                // SAFETY: invariant 2 (`size` readable bytes).
                let bytes = slice(serializedState, size, "serializedState")?;
                // SAFETY: invariant 4.
                inst.deserialize(bytes, out(state, "FMUState")?)
            },
        )
    }
}

// ---- Partial derivatives -----------------------------------------------------------------

pub unsafe fn get_directional_derivative<M: Model>(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    // SAFETY: invariant 1 for `instance`.
    unsafe {
        call::<M>(
            instance,
            "fmi3GetDirectionalDerivative",
            allowed::DERIVATIVES3,
            |inst| {
                same_length("nKnowns", nKnowns, "nSeed", nSeed)?;
                same_length("nUnknowns", nUnknowns, "nSensitivity", nSensitivity)?;
                // SAFETY: invariant 2.
                let (u, k, s, out) = (
                    slice(unknowns, nUnknowns, "unknowns")?,
                    slice(knowns, nKnowns, "knowns")?,
                    slice(seed, nSeed, "seed")?,
                    slice_mut(sensitivity, nSensitivity, "sensitivity")?,
                );
                inst.directional_derivative(u, k, s, out)
            },
        )
    }
}

pub unsafe fn get_adjoint_derivative<M: Model>(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    // SAFETY: invariant 1 for `instance`.
    unsafe {
        call::<M>(
            instance,
            "fmi3GetAdjointDerivative",
            allowed::DERIVATIVES3,
            |inst| {
                same_length("nUnknowns", nUnknowns, "nSeed", nSeed)?;
                same_length("nKnowns", nKnowns, "nSensitivity", nSensitivity)?;
                // SAFETY: invariant 2.
                let (u, k, s, out) = (
                    slice(unknowns, nUnknowns, "unknowns")?,
                    slice(knowns, nKnowns, "knowns")?,
                    slice(seed, nSeed, "seed")?,
                    slice_mut(sensitivity, nSensitivity, "sensitivity")?,
                );
                inst.adjoint_derivative(u, k, s, out)
            },
        )
    }
}

/// Dependencies are in the model description's `<ModelStructure>`, not per element.
pub unsafe fn variable_dependencies<M: Model>(
    instance: fmi3Instance,
    func: &'static str,
) -> fmi3Status {
    // SAFETY: invariant 1 for `instance`.
    unsafe {
        call::<M>(instance, func, allowed::ANY, |_| {
            Err(Failure::error(
                "this FMU states its dependencies in <ModelStructure> \
                 (providesPerElementDependencies=\"false\")",
            ))
        })
    }
}

// ---- Co-Simulation -----------------------------------------------------------------------

pub unsafe fn get_output_derivatives<M: Model>(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    orders: *const fmi3Int32,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: invariant 1 for `instance`.
    unsafe {
        call::<M>(
            instance,
            "fmi3GetOutputDerivatives",
            allowed::GET_REAL_OUTPUT_DERIVATIVES,
            |inst| {
                same_length("nValueReferences", nvr, "nValues", nValues)?;
                // SAFETY: invariant 2.
                let (vrs, ords, vals) = (
                    slice(vr, nvr, "valueReferences")?,
                    slice(orders, nvr, "orders")?,
                    slice_mut(values, nvr, "values")?,
                );
                inst.get_output_derivatives(vrs, ords, vals)
            },
        )
    }
}

/// The step, as FMI 2.0's; never returns early, never asks for event handling or the end.
#[inline]
pub unsafe fn do_step<M: Model>(
    instance: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    // SAFETY: invariant 1 for `instance`.
    unsafe {
        call::<M>(instance, "fmi3DoStep", allowed::DO_STEP, |inst| {
            // SAFETY: invariant 4, each checked before the step.
            let (event, stop, early, last) = (
                out(eventHandlingNeeded, "eventHandlingNeeded")?,
                out(terminateSimulation, "terminateSimulation")?,
                out(earlyReturn, "earlyReturn")?,
                out(lastSuccessfulTime, "lastSuccessfulTime")?,
            );
            (*event, *stop, *early) = (false, false, false);
            let result = inst.do_step(currentCommunicationPoint, communicationStepSize);
            *last = inst.time();
            result
        })
    }
}

// ---- Model Exchange ----------------------------------------------------------------------

pub unsafe fn update_discrete_states<M: Model>(
    instance: fmi3Instance,
    discreteStatesNeedUpdate: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
    valuesOfContinuousStatesChanged: *mut fmi3Boolean,
    nextEventTimeDefined: *mut fmi3Boolean,
    nextEventTime: *mut fmi3Float64,
) -> fmi3Status {
    // SAFETY: invariant 1 for `instance`.
    unsafe {
        call::<M>(
            instance,
            "fmi3UpdateDiscreteStates",
            allowed::UPDATE_DISCRETE_STATES3,
            |_| {
                // SAFETY: invariant 4.
                *out(discreteStatesNeedUpdate, "discreteStatesNeedUpdate")? = false;
                *out(terminateSimulation, "terminateSimulation")? = false;
                *out(
                    nominalsOfContinuousStatesChanged,
                    "nominalsOfContinuousStatesChanged",
                )? = false;
                *out(
                    valuesOfContinuousStatesChanged,
                    "valuesOfContinuousStatesChanged",
                )? = false;
                *out(nextEventTimeDefined, "nextEventTimeDefined")? = false;
                *out(nextEventTime, "nextEventTime")? = 0.0;
                Ok(())
            },
        )
    }
}

pub unsafe fn completed_integrator_step<M: Model>(
    instance: fmi3Instance,
    enterEventMode: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
) -> fmi3Status {
    // SAFETY: invariant 1 for `instance`.
    unsafe {
        call::<M>(
            instance,
            "fmi3CompletedIntegratorStep",
            allowed::COMPLETED_INTEGRATOR_STEP,
            |_| {
                // SAFETY: invariant 4.
                *out(enterEventMode, "enterEventMode")? = false;
                *out(terminateSimulation, "terminateSimulation")? = false;
                Ok(())
            },
        )
    }
}

pub unsafe fn set_time<M: Model>(instance: fmi3Instance, time: fmi3Float64) -> fmi3Status {
    // SAFETY: invariant 1 for `instance`.
    unsafe {
        call::<M>(instance, "fmi3SetTime", allowed::SET_TIME, |inst| {
            inst.set_time(time)
        })
    }
}

pub unsafe fn set_continuous_states<M: Model>(
    instance: fmi3Instance,
    x: *const fmi3Float64,
    nx: usize,
) -> fmi3Status {
    // SAFETY: invariant 1 for `instance`.
    unsafe {
        call::<M>(
            instance,
            "fmi3SetContinuousStates",
            allowed::SET_CONTINUOUS_STATES,
            |inst| {
                // SAFETY: invariant 2.
                inst.set_continuous_states(slice(x, nx, "continuousStates")?)
            },
        )
    }
}

/// `fmi3GetContinuousStates`, `fmi3GetContinuousStateDerivatives`,
/// `fmi3GetNominalsOfContinuousStates`: `nx` values into `x`.
pub unsafe fn states_out<M: Model>(
    instance: fmi3Instance,
    func: &'static str,
    mask: Mask,
    x: *mut fmi3Float64,
    nx: usize,
    body: fn(&Instance<M>, &mut [f64]) -> Outcome,
) -> fmi3Status {
    // SAFETY: invariant 1 for `instance`.
    unsafe {
        call::<M>(instance, func, mask, |inst| {
            // SAFETY: invariant 2.
            body(inst, slice_mut(x, nx, "values")?)
        })
    }
}

pub unsafe fn get_event_indicators<M: Model>(
    instance: fmi3Instance,
    _eventIndicators: *mut fmi3Float64,
    n: usize,
) -> fmi3Status {
    // SAFETY: invariant 1 for `instance`.
    unsafe {
        call::<M>(
            instance,
            "fmi3GetEventIndicators",
            allowed::GET_EVENT_INDICATORS,
            |inst| inst.get_event_indicators(n),
        )
    }
}

/// `fmi3GetNumberOfContinuousStates` (`states`) or `fmi3GetNumberOfEventIndicators`.
pub unsafe fn number_of<M: Model>(
    instance: fmi3Instance,
    func: &'static str,
    n: *mut usize,
    states: bool,
) -> fmi3Status {
    // SAFETY: invariant 1 for `instance`.
    unsafe {
        call::<M>(instance, func, allowed::ANY, |_| {
            // SAFETY: invariant 4.
            *out(n, "the count")? = if states {
                M::DESCRIPTION.states.len()
            } else {
                0
            };
            Ok(())
        })
    }
}
