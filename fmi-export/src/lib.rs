//! A generic FMI 2.0 Co-Simulation export layer.
//!
//! A model implements [`Model`] (start values, get and set by value reference, a step with
//! inputs held or ramped, optional output and directional derivatives, its state as a flat
//! list of `f64`) and knows nothing of FMI. The layer owns the rest:
//!
//! - [`lifecycle`]: the calling-sequence state machine as data (one mask per function);
//! - [`logger`]: logging by category, errors always;
//! - [`instance`]: one instance: checks each value against the model description (causality,
//!   variability, finiteness, `[min, max]`), time, steps;
//! - [`states`]: FMU states in a per-instance registry, and their checked serialisation;
//! - [`abi`]: the C functions, all the layer's `unsafe` code, under one convention;
//! - [`export_fmu!`]: exports them as `fmi2…` symbols for one model type, checked against the
//!   FMI headers' `fmi2…TYPE`s;
//! - `build` (feature `build`): generates a model's [`Description`] from its
//!   `modelDescription.xml` at build time.
//!
//! An FMU crate (`crate-type = ["cdylib", "rlib"]`, `fmi-export` as a dependency and, with
//! feature `build`, as a build-dependency) then needs only its model and its XML:
//!
//! ```ignore
//! // build.rs
//! fn main() {
//!     fmi_export::build::generate("modelDescription.xml", "description.rs")
//!         .unwrap_or_else(|e| panic!("{e}"));
//! }
//!
//! // src/lib.rs
//! pub mod description {
//!     include!(concat!(env!("OUT_DIR"), "/description.rs")); // DESCRIPTION, VARIABLES, vr::*
//! }
//! use fmi_export::{Model, Outcome, Stage};
//!
//! #[derive(Clone)]
//! pub struct Vehicle { /* parameters, state, held inputs */ }
//!
//! impl Model for Vehicle {
//!     const DESCRIPTION: &'static fmi_export::Description = description::DESCRIPTION;
//!     const STATE_LEN: usize = 4;
//!     fn new() -> Outcome<Self> { /* start values */ }
//!     fn set_real(&mut self, vrs: &[u32], values: &[f64], stage: Stage) -> Outcome {
//!         /* match vr { description::vr::M_BODY => ..., } */
//!     }
//!     fn get_real(&self, vr: u32, stage: Stage) -> Outcome<f64> { /* match vr { ... } */ }
//!     fn do_step(&mut self, h: f64) -> Outcome { /* */ }
//!     fn save_state(&self, out: &mut [f64]) { /* */ }
//!     fn load_state(&mut self, state: &[f64]) -> Outcome { /* */ }
//! }
//!
//! fmi_export::export_fmu!(Vehicle);
//! ```
//!
//! The model description must declare the log categories `logStatusError`,
//! `logStatusWarning`, `logStatusDiscard` and `logCalls`, Real variables only, with value
//! references 0, 1, 2, ... in document order (the generator checks all of it). `min`/`max` on
//! a parameter or input are enforced by `fmi2SetReal` and by deserialisation.

pub mod abi;
#[cfg(feature = "build")]
pub mod build;
pub mod description;
pub mod instance;
pub mod lifecycle;
pub mod logger;
pub mod model;
pub mod states;

pub use description::{Capabilities, Causality, Description, Num, SetRule, Variability, Variable};
pub use fmi_sys;
pub use model::{Model, Outcome, Stage};
pub use states::live_states;

/// Exports the FMI 2.0 Co-Simulation C API (`fmi2Instantiate`, `fmi2DoStep`, ...) for the
/// model type `$model`, at the place it is invoked (once per FMU crate). Each export forwards
/// to the generic function of the same name in [`abi`], under its unsafe convention, and the
/// build fails if an export's type differs from the header's `fmi2…TYPE`.
#[macro_export]
macro_rules! export_fmu {
    ($model:ty) => {
        #[allow(non_snake_case, clippy::missing_safety_doc)]
        const _: () = {
            use $crate::abi;
            use $crate::fmi_sys::fmi2::*;
            type M = $model;

            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const ::std::ffi::c_char {
                abi::get_types_platform()
            }

            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetVersion() -> *const ::std::ffi::c_char {
                abi::get_version()
            }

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
                // SAFETY: the arguments are the master's, under the FMI contract (abi, top).
                unsafe {
                    abi::instantiate::<M>(instanceName, fmuType, fmuGUID, functions, loggingOn)
                }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
                // SAFETY: as for every export: the FMI contract, invariants at abi's top.
                unsafe { abi::free_instance::<M>(c) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: fmi2Component,
                loggingOn: fmi2Boolean,
                nCategories: usize,
                categories: *const fmi2String,
            ) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::set_debug_logging::<M>(c, loggingOn, nCategories, categories) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: fmi2Component,
                _toleranceDefined: fmi2Boolean,
                _tolerance: fmi2Real,
                startTime: fmi2Real,
                stopTimeDefined: fmi2Boolean,
                stopTime: fmi2Real,
            ) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::setup_experiment::<M>(c, startTime, stopTimeDefined, stopTime) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::enter_initialization_mode::<M>(c) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::exit_initialization_mode::<M>(c) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::terminate::<M>(c) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::reset::<M>(c) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2Real,
            ) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::get_real::<M>(c, vr, nvr, value) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2Real,
            ) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::set_real::<M>(c, vr, nvr, value) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                _value: *mut fmi2Integer,
            ) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::not_real::<M>(c, "fmi2GetInteger", "Integer", abi::GET, vr, nvr) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                _value: *mut fmi2Boolean,
            ) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::not_real::<M>(c, "fmi2GetBoolean", "Boolean", abi::GET, vr, nvr) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                _value: *mut fmi2String,
            ) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::not_real::<M>(c, "fmi2GetString", "String", abi::GET, vr, nvr) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                _value: *const fmi2Integer,
            ) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::not_real::<M>(c, "fmi2SetInteger", "Integer", abi::SET, vr, nvr) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                _value: *const fmi2Boolean,
            ) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::not_real::<M>(c, "fmi2SetBoolean", "Boolean", abi::SET, vr, nvr) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                _value: *const fmi2String,
            ) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::not_real::<M>(c, "fmi2SetString", "String", abi::SET, vr, nvr) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetFMUstate(
                c: fmi2Component,
                state: *mut fmi2FMUstate,
            ) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::get_fmu_state::<M>(c, state) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetFMUstate(
                c: fmi2Component,
                state: fmi2FMUstate,
            ) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::set_fmu_state::<M>(c, state) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeFMUstate(
                c: fmi2Component,
                state: *mut fmi2FMUstate,
            ) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::free_fmu_state::<M>(c, state) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: fmi2Component,
                state: fmi2FMUstate,
                size: *mut usize,
            ) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::serialized_fmu_state_size::<M>(c, state, size) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: fmi2Component,
                state: fmi2FMUstate,
                serializedState: *mut fmi2Byte,
                size: usize,
            ) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::serialize_fmu_state::<M>(c, state, serializedState, size) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: fmi2Component,
                serializedState: *const fmi2Byte,
                size: usize,
                state: *mut fmi2FMUstate,
            ) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::deserialize_fmu_state::<M>(c, serializedState, size, state) }
            }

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
                // SAFETY: the FMI contract (abi, top).
                unsafe {
                    abi::get_directional_derivative::<M>(
                        c,
                        vUnknown_ref,
                        nUnknown,
                        vKnown_ref,
                        nKnown,
                        dvKnown,
                        dvUnknown,
                    )
                }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                order: *const fmi2Integer,
                value: *const fmi2Real,
            ) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::set_real_input_derivatives::<M>(c, vr, nvr, order, value) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                order: *const fmi2Integer,
                value: *mut fmi2Real,
            ) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::get_real_output_derivatives::<M>(c, vr, nvr, order, value) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DoStep(
                c: fmi2Component,
                currentCommunicationPoint: fmi2Real,
                communicationStepSize: fmi2Real,
                _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
            ) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::do_step::<M>(c, currentCommunicationPoint, communicationStepSize) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::cancel_step::<M>(c) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStatus(
                c: fmi2Component,
                s: fmi2StatusKind,
                _value: *mut fmi2Status,
            ) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::get_status::<M>(c, s) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetRealStatus(
                c: fmi2Component,
                s: fmi2StatusKind,
                value: *mut fmi2Real,
            ) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::get_real_status::<M>(c, s, value) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(
                c: fmi2Component,
                s: fmi2StatusKind,
                _value: *mut fmi2Integer,
            ) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::get_integer_status::<M>(c, s) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: fmi2Component,
                s: fmi2StatusKind,
                value: *mut fmi2Boolean,
            ) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::get_boolean_status::<M>(c, s, value) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStringStatus(
                c: fmi2Component,
                s: fmi2StatusKind,
                _value: *mut fmi2String,
            ) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::get_string_status::<M>(c, s) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::enter_event_mode::<M>(c) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2NewDiscreteStates(
                c: fmi2Component,
                fmi2eventInfo: *mut fmi2EventInfo,
            ) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::new_discrete_states::<M>(c, fmi2eventInfo) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::enter_continuous_time_mode::<M>(c) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
                c: fmi2Component,
                _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
                enterEventMode: *mut fmi2Boolean,
                terminateSimulation: *mut fmi2Boolean,
            ) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe {
                    abi::completed_integrator_step::<M>(c, enterEventMode, terminateSimulation)
                }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::set_time::<M>(c, time) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetContinuousStates(
                c: fmi2Component,
                x: *const fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::set_continuous_states::<M>(c, x, nx) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetDerivatives(
                c: fmi2Component,
                derivatives: *mut fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::get_derivatives::<M>(c, derivatives, nx) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetEventIndicators(
                c: fmi2Component,
                eventIndicators: *mut fmi2Real,
                ni: usize,
            ) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::get_event_indicators::<M>(c, eventIndicators, ni) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetContinuousStates(
                c: fmi2Component,
                x: *mut fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::get_continuous_states::<M>(c, x, nx) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
                c: fmi2Component,
                x_nominal: *mut fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                // SAFETY: the FMI contract (abi, top).
                unsafe { abi::get_nominals_of_continuous_states::<M>(c, x_nominal, nx) }
            }

            $crate::same_type_as_header! {
                fmi2EnterEventMode: fmi2EnterEventModeTYPE,
                fmi2NewDiscreteStates: fmi2NewDiscreteStatesTYPE,
                fmi2EnterContinuousTimeMode: fmi2EnterContinuousTimeModeTYPE,
                fmi2CompletedIntegratorStep: fmi2CompletedIntegratorStepTYPE,
                fmi2SetTime: fmi2SetTimeTYPE,
                fmi2SetContinuousStates: fmi2SetContinuousStatesTYPE,
                fmi2GetDerivatives: fmi2GetDerivativesTYPE,
                fmi2GetEventIndicators: fmi2GetEventIndicatorsTYPE,
                fmi2GetContinuousStates: fmi2GetContinuousStatesTYPE,
                fmi2GetNominalsOfContinuousStates: fmi2GetNominalsOfContinuousStatesTYPE,
                fmi2GetTypesPlatform: fmi2GetTypesPlatformTYPE,
                fmi2GetVersion: fmi2GetVersionTYPE,
                fmi2SetDebugLogging: fmi2SetDebugLoggingTYPE,
                fmi2Instantiate: fmi2InstantiateTYPE,
                fmi2FreeInstance: fmi2FreeInstanceTYPE,
                fmi2SetupExperiment: fmi2SetupExperimentTYPE,
                fmi2EnterInitializationMode: fmi2EnterInitializationModeTYPE,
                fmi2ExitInitializationMode: fmi2ExitInitializationModeTYPE,
                fmi2Terminate: fmi2TerminateTYPE,
                fmi2Reset: fmi2ResetTYPE,
                fmi2GetReal: fmi2GetRealTYPE,
                fmi2GetInteger: fmi2GetIntegerTYPE,
                fmi2GetBoolean: fmi2GetBooleanTYPE,
                fmi2GetString: fmi2GetStringTYPE,
                fmi2SetReal: fmi2SetRealTYPE,
                fmi2SetInteger: fmi2SetIntegerTYPE,
                fmi2SetBoolean: fmi2SetBooleanTYPE,
                fmi2SetString: fmi2SetStringTYPE,
                fmi2GetFMUstate: fmi2GetFMUstateTYPE,
                fmi2SetFMUstate: fmi2SetFMUstateTYPE,
                fmi2FreeFMUstate: fmi2FreeFMUstateTYPE,
                fmi2SerializedFMUstateSize: fmi2SerializedFMUstateSizeTYPE,
                fmi2SerializeFMUstate: fmi2SerializeFMUstateTYPE,
                fmi2DeSerializeFMUstate: fmi2DeSerializeFMUstateTYPE,
                fmi2GetDirectionalDerivative: fmi2GetDirectionalDerivativeTYPE,
                fmi2SetRealInputDerivatives: fmi2SetRealInputDerivativesTYPE,
                fmi2GetRealOutputDerivatives: fmi2GetRealOutputDerivativesTYPE,
                fmi2DoStep: fmi2DoStepTYPE,
                fmi2CancelStep: fmi2CancelStepTYPE,
                fmi2GetStatus: fmi2GetStatusTYPE,
                fmi2GetRealStatus: fmi2GetRealStatusTYPE,
                fmi2GetIntegerStatus: fmi2GetIntegerStatusTYPE,
                fmi2GetBooleanStatus: fmi2GetBooleanStatusTYPE,
                fmi2GetStringStatus: fmi2GetStringStatusTYPE,
            }
        };
    };
}

/// The build fails here if an exported function's type differs from the FMI 2.0 header's
/// `fmi2…TYPE` (as bindgen turned it into Rust in `fmi-sys`).
#[doc(hidden)]
#[macro_export]
macro_rules! same_type_as_header {
    ($($f:ident: $t:ident),* $(,)?) => { $(const _: $crate::fmi_sys::fmi2::$t = Some($f);)* };
}
