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
pub mod abi3;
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
        $crate::export_fmi3!($model);
    };
}

/// The build fails here if an exported function's type differs from the FMI 2.0 header's
/// `fmi2…TYPE` (as bindgen turned it into Rust in `fmi-sys`).
#[doc(hidden)]
#[macro_export]
macro_rules! same_type_as_header {
    ($($f:ident: $t:ident),* $(,)?) => { $(const _: $crate::fmi_sys::fmi2::$t = Some($f);)* };
}

/// The FMI 3.0 exports for `$model` (Co-Simulation and Model Exchange), invoked by
/// [`export_fmu!`]: each forwards to [`abi3`] and is type-checked against the FMI 3.0
/// header's `fmi3…TYPE`.
#[doc(hidden)]
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        #[allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
        const _: () = {
            use $crate::abi3;
            use $crate::fmi_sys::fmi3::*;
            use $crate::lifecycle as allowed;
            type M = $model;
            type I = $crate::instance::Instance<M>;

            #[unsafe(no_mangle)]
            pub extern "C" fn fmi3GetVersion() -> *const ::std::ffi::c_char {
                abi3::get_version()
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetDebugLogging(
                instance: fmi3Instance,
                loggingOn: fmi3Boolean,
                nCategories: usize,
                categories: *const fmi3String,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::set_debug_logging::<M>(instance, loggingOn, nCategories, categories) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3InstantiateModelExchange(
                instanceName: fmi3String,
                instantiationToken: fmi3String,
                _resourcePath: fmi3String,
                _visible: fmi3Boolean,
                loggingOn: fmi3Boolean,
                instanceEnvironment: fmi3InstanceEnvironment,
                logMessage: fmi3LogMessageCallback,
            ) -> fmi3Instance {
                // SAFETY: the FMI contract (abi3, top).
                unsafe {
                    abi3::instantiate_model_exchange::<M>(
                        instanceName,
                        instantiationToken,
                        loggingOn,
                        instanceEnvironment,
                        logMessage,
                    )
                }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
                instanceName: fmi3String,
                instantiationToken: fmi3String,
                _resourcePath: fmi3String,
                _visible: fmi3Boolean,
                loggingOn: fmi3Boolean,
                eventModeUsed: fmi3Boolean,
                _earlyReturnAllowed: fmi3Boolean,
                _requiredIntermediateVariables: *const fmi3ValueReference,
                nRequiredIntermediateVariables: usize,
                instanceEnvironment: fmi3InstanceEnvironment,
                logMessage: fmi3LogMessageCallback,
                _intermediateUpdate: fmi3IntermediateUpdateCallback,
            ) -> fmi3Instance {
                // SAFETY: the FMI contract (abi3, top).
                unsafe {
                    abi3::instantiate_co_simulation::<M>(
                        instanceName,
                        instantiationToken,
                        loggingOn,
                        eventModeUsed,
                        nRequiredIntermediateVariables,
                        instanceEnvironment,
                        logMessage,
                    )
                }
            }

            #[unsafe(no_mangle)]
            pub extern "C" fn fmi3InstantiateScheduledExecution(
                _instanceName: fmi3String,
                _instantiationToken: fmi3String,
                _resourcePath: fmi3String,
                _visible: fmi3Boolean,
                _loggingOn: fmi3Boolean,
                _instanceEnvironment: fmi3InstanceEnvironment,
                _logMessage: fmi3LogMessageCallback,
                _clockUpdate: fmi3ClockUpdateCallback,
                _lockPreemption: fmi3LockPreemptionCallback,
                _unlockPreemption: fmi3UnlockPreemptionCallback,
            ) -> fmi3Instance {
                abi3::instantiate_scheduled_execution::<M>()
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3FreeInstance(instance: fmi3Instance) {
                // SAFETY: the FMI contract (abi, top): the same instances as FMI 2.0's.
                unsafe { $crate::abi::free_instance::<M>(instance) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EnterInitializationMode(
                instance: fmi3Instance,
                _toleranceDefined: fmi3Boolean,
                _tolerance: fmi3Float64,
                startTime: fmi3Float64,
                stopTimeDefined: fmi3Boolean,
                stopTime: fmi3Float64,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::enter_initialization_mode::<M>(instance, startTime, stopTimeDefined, stopTime) }
            }

            $crate::fmi3_simple! {
                fmi3ExitInitializationMode: allowed::EXIT_INITIALIZATION_MODE, I::exit_initialization_mode;
                fmi3EnterEventMode: allowed::ENTER_EVENT_MODE3, I::enter_event_mode;
                fmi3Terminate: allowed::TERMINATE, I::terminate;
                fmi3Reset: allowed::RESET, I::reset;
                fmi3EnterConfigurationMode: allowed::ANY, abi3::no_configuration::<M>;
                fmi3ExitConfigurationMode: allowed::ANY, abi3::no_configuration::<M>;
                fmi3EvaluateDiscreteStates: allowed::ANY, abi3::no_discrete_states::<M>;
                fmi3EnterContinuousTimeMode: allowed::ENTER_CONTINUOUS_TIME_MODE, I::enter_continuous_time_mode;
                fmi3EnterStepMode: allowed::ANY, abi3::no_event_mode::<M>;
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetFloat64(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                values: *mut fmi3Float64,
                nValues: usize,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::get_float64::<M>(instance, valueReferences, nValueReferences, values, nValues) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetFloat64(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                values: *const fmi3Float64,
                nValues: usize,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::set_float64::<M>(instance, valueReferences, nValueReferences, values, nValues) }
            }

            $crate::fmi3_not_float64! {
                get allowed::GET3 => fmi3GetFloat32: fmi3Float32 => "Float32", fmi3GetInt8: fmi3Int8 => "Int8",
                    fmi3GetUInt8: fmi3UInt8 => "UInt8", fmi3GetInt16: fmi3Int16 => "Int16",
                    fmi3GetUInt16: fmi3UInt16 => "UInt16", fmi3GetInt32: fmi3Int32 => "Int32",
                    fmi3GetUInt32: fmi3UInt32 => "UInt32", fmi3GetInt64: fmi3Int64 => "Int64",
                    fmi3GetUInt64: fmi3UInt64 => "UInt64", fmi3GetBoolean: fmi3Boolean => "Boolean",
                    fmi3GetString: fmi3String => "String";
                set allowed::SET => fmi3SetFloat32: fmi3Float32 => "Float32", fmi3SetInt8: fmi3Int8 => "Int8",
                    fmi3SetUInt8: fmi3UInt8 => "UInt8", fmi3SetInt16: fmi3Int16 => "Int16",
                    fmi3SetUInt16: fmi3UInt16 => "UInt16", fmi3SetInt32: fmi3Int32 => "Int32",
                    fmi3SetUInt32: fmi3UInt32 => "UInt32", fmi3SetInt64: fmi3Int64 => "Int64",
                    fmi3SetUInt64: fmi3UInt64 => "UInt64", fmi3SetBoolean: fmi3Boolean => "Boolean",
                    fmi3SetString: fmi3String => "String";
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetBinary(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _valueSizes: *mut usize,
                _values: *mut fmi3Binary,
                _nValues: usize,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::not_float64::<M>(instance, "fmi3GetBinary", "Binary", allowed::GET3, valueReferences, nValueReferences) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetBinary(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _valueSizes: *const usize,
                _values: *const fmi3Binary,
                _nValues: usize,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::not_float64::<M>(instance, "fmi3SetBinary", "Binary", allowed::SET, valueReferences, nValueReferences) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetClock(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _values: *mut fmi3Clock,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::no_clocks::<M>(instance, "fmi3GetClock", valueReferences, nValueReferences) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetClock(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _values: *const fmi3Clock,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::no_clocks::<M>(instance, "fmi3SetClock", valueReferences, nValueReferences) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetIntervalDecimal(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _intervals: *mut fmi3Float64,
                _qualifiers: *mut fmi3IntervalQualifier,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::no_clocks::<M>(instance, "fmi3GetIntervalDecimal", valueReferences, nValueReferences) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetIntervalFraction(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _counters: *mut fmi3UInt64,
                _resolutions: *mut fmi3UInt64,
                _qualifiers: *mut fmi3IntervalQualifier,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::no_clocks::<M>(instance, "fmi3GetIntervalFraction", valueReferences, nValueReferences) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetShiftDecimal(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _shifts: *mut fmi3Float64,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::no_clocks::<M>(instance, "fmi3GetShiftDecimal", valueReferences, nValueReferences) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetShiftFraction(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _counters: *mut fmi3UInt64,
                _resolutions: *mut fmi3UInt64,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::no_clocks::<M>(instance, "fmi3GetShiftFraction", valueReferences, nValueReferences) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetIntervalDecimal(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _intervals: *const fmi3Float64,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::no_clocks::<M>(instance, "fmi3SetIntervalDecimal", valueReferences, nValueReferences) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetIntervalFraction(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _counters: *const fmi3UInt64,
                _resolutions: *const fmi3UInt64,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::no_clocks::<M>(instance, "fmi3SetIntervalFraction", valueReferences, nValueReferences) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetShiftDecimal(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _shifts: *const fmi3Float64,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::no_clocks::<M>(instance, "fmi3SetShiftDecimal", valueReferences, nValueReferences) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetShiftFraction(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _counters: *const fmi3UInt64,
                _resolutions: *const fmi3UInt64,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::no_clocks::<M>(instance, "fmi3SetShiftFraction", valueReferences, nValueReferences) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
                instance: fmi3Instance,
                _valueReference: fmi3ValueReference,
                _nDependencies: *mut usize,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::variable_dependencies::<M>(instance, "fmi3GetNumberOfVariableDependencies") }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetVariableDependencies(
                instance: fmi3Instance,
                _dependent: fmi3ValueReference,
                _elementIndicesOfDependent: *mut usize,
                _independents: *mut fmi3ValueReference,
                _elementIndicesOfIndependents: *mut usize,
                _dependencyKinds: *mut fmi3DependencyKind,
                _nDependencies: usize,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::variable_dependencies::<M>(instance, "fmi3GetVariableDependencies") }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetFMUState(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::get_fmu_state::<M>(instance, FMUState) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetFMUState(instance: fmi3Instance, FMUState: fmi3FMUState) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::set_fmu_state::<M>(instance, FMUState) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3FreeFMUState(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::free_fmu_state::<M>(instance, FMUState) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
                instance: fmi3Instance,
                FMUState: fmi3FMUState,
                size: *mut usize,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::serialized_fmu_state_size::<M>(instance, FMUState, size) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SerializeFMUState(
                instance: fmi3Instance,
                FMUState: fmi3FMUState,
                serializedState: *mut fmi3Byte,
                size: usize,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::serialize_fmu_state::<M>(instance, FMUState, serializedState, size) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3DeserializeFMUState(
                instance: fmi3Instance,
                serializedState: *const fmi3Byte,
                size: usize,
                FMUState: *mut fmi3FMUState,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::deserialize_fmu_state::<M>(instance, serializedState, size, FMUState) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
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
                // SAFETY: the FMI contract (abi3, top).
                unsafe {
                    abi3::get_directional_derivative::<M>(
                        instance, unknowns, nUnknowns, knowns, nKnowns, seed, nSeed, sensitivity, nSensitivity,
                    )
                }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetAdjointDerivative(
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
                // SAFETY: the FMI contract (abi3, top).
                unsafe {
                    abi3::get_adjoint_derivative::<M>(
                        instance, unknowns, nUnknowns, knowns, nKnowns, seed, nSeed, sensitivity, nSensitivity,
                    )
                }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
                instance: fmi3Instance,
                discreteStatesNeedUpdate: *mut fmi3Boolean,
                terminateSimulation: *mut fmi3Boolean,
                nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
                valuesOfContinuousStatesChanged: *mut fmi3Boolean,
                nextEventTimeDefined: *mut fmi3Boolean,
                nextEventTime: *mut fmi3Float64,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe {
                    abi3::update_discrete_states::<M>(
                        instance,
                        discreteStatesNeedUpdate,
                        terminateSimulation,
                        nominalsOfContinuousStatesChanged,
                        valuesOfContinuousStatesChanged,
                        nextEventTimeDefined,
                        nextEventTime,
                    )
                }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
                instance: fmi3Instance,
                _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
                enterEventMode: *mut fmi3Boolean,
                terminateSimulation: *mut fmi3Boolean,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::completed_integrator_step::<M>(instance, enterEventMode, terminateSimulation) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetTime(instance: fmi3Instance, time: fmi3Float64) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::set_time::<M>(instance, time) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetContinuousStates(
                instance: fmi3Instance,
                continuousStates: *const fmi3Float64,
                nContinuousStates: usize,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::set_continuous_states::<M>(instance, continuousStates, nContinuousStates) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
                instance: fmi3Instance,
                derivatives: *mut fmi3Float64,
                nContinuousStates: usize,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe {
                    abi3::states_out::<M>(instance, "fmi3GetContinuousStateDerivatives", allowed::GET_DERIVATIVES,
                        derivatives, nContinuousStates, I::get_derivatives)
                }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetEventIndicators(
                instance: fmi3Instance,
                eventIndicators: *mut fmi3Float64,
                nEventIndicators: usize,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::get_event_indicators::<M>(instance, eventIndicators, nEventIndicators) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetContinuousStates(
                instance: fmi3Instance,
                continuousStates: *mut fmi3Float64,
                nContinuousStates: usize,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe {
                    abi3::states_out::<M>(instance, "fmi3GetContinuousStates", allowed::GET_CONTINUOUS_STATES,
                        continuousStates, nContinuousStates, I::get_continuous_states)
                }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
                instance: fmi3Instance,
                nominals: *mut fmi3Float64,
                nContinuousStates: usize,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe {
                    abi3::states_out::<M>(instance, "fmi3GetNominalsOfContinuousStates",
                        allowed::GET_NOMINALS_OF_CONTINUOUS_STATES, nominals, nContinuousStates, I::get_nominals)
                }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
                instance: fmi3Instance,
                nEventIndicators: *mut usize,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::number_of::<M>(instance, "fmi3GetNumberOfEventIndicators", nEventIndicators, false) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
                instance: fmi3Instance,
                nContinuousStates: *mut usize,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::number_of::<M>(instance, "fmi3GetNumberOfContinuousStates", nContinuousStates, true) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetOutputDerivatives(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                orders: *const fmi3Int32,
                values: *mut fmi3Float64,
                nValues: usize,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe {
                    abi3::get_output_derivatives::<M>(instance, valueReferences, nValueReferences, orders, values, nValues)
                }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3DoStep(
                instance: fmi3Instance,
                currentCommunicationPoint: fmi3Float64,
                communicationStepSize: fmi3Float64,
                _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
                eventHandlingNeeded: *mut fmi3Boolean,
                terminateSimulation: *mut fmi3Boolean,
                earlyReturn: *mut fmi3Boolean,
                lastSuccessfulTime: *mut fmi3Float64,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe {
                    abi3::do_step::<M>(
                        instance,
                        currentCommunicationPoint,
                        communicationStepSize,
                        eventHandlingNeeded,
                        terminateSimulation,
                        earlyReturn,
                        lastSuccessfulTime,
                    )
                }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3ActivateModelPartition(
                instance: fmi3Instance,
                _clockReference: fmi3ValueReference,
                _activationTime: fmi3Float64,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::no_clocks::<M>(instance, "fmi3ActivateModelPartition", ::std::ptr::null(), 0) }
            }

            $crate::same_type_as_header3! {
                fmi3GetVersion: fmi3GetVersionTYPE,
                fmi3SetDebugLogging: fmi3SetDebugLoggingTYPE,
                fmi3InstantiateModelExchange: fmi3InstantiateModelExchangeTYPE,
                fmi3InstantiateCoSimulation: fmi3InstantiateCoSimulationTYPE,
                fmi3InstantiateScheduledExecution: fmi3InstantiateScheduledExecutionTYPE,
                fmi3FreeInstance: fmi3FreeInstanceTYPE,
                fmi3EnterInitializationMode: fmi3EnterInitializationModeTYPE,
                fmi3ExitInitializationMode: fmi3ExitInitializationModeTYPE,
                fmi3EnterEventMode: fmi3EnterEventModeTYPE,
                fmi3Terminate: fmi3TerminateTYPE,
                fmi3Reset: fmi3ResetTYPE,
                fmi3GetFloat32: fmi3GetFloat32TYPE,
                fmi3GetFloat64: fmi3GetFloat64TYPE,
                fmi3GetInt8: fmi3GetInt8TYPE,
                fmi3GetUInt8: fmi3GetUInt8TYPE,
                fmi3GetInt16: fmi3GetInt16TYPE,
                fmi3GetUInt16: fmi3GetUInt16TYPE,
                fmi3GetInt32: fmi3GetInt32TYPE,
                fmi3GetUInt32: fmi3GetUInt32TYPE,
                fmi3GetInt64: fmi3GetInt64TYPE,
                fmi3GetUInt64: fmi3GetUInt64TYPE,
                fmi3GetBoolean: fmi3GetBooleanTYPE,
                fmi3GetString: fmi3GetStringTYPE,
                fmi3GetBinary: fmi3GetBinaryTYPE,
                fmi3GetClock: fmi3GetClockTYPE,
                fmi3SetFloat32: fmi3SetFloat32TYPE,
                fmi3SetFloat64: fmi3SetFloat64TYPE,
                fmi3SetInt8: fmi3SetInt8TYPE,
                fmi3SetUInt8: fmi3SetUInt8TYPE,
                fmi3SetInt16: fmi3SetInt16TYPE,
                fmi3SetUInt16: fmi3SetUInt16TYPE,
                fmi3SetInt32: fmi3SetInt32TYPE,
                fmi3SetUInt32: fmi3SetUInt32TYPE,
                fmi3SetInt64: fmi3SetInt64TYPE,
                fmi3SetUInt64: fmi3SetUInt64TYPE,
                fmi3SetBoolean: fmi3SetBooleanTYPE,
                fmi3SetString: fmi3SetStringTYPE,
                fmi3SetBinary: fmi3SetBinaryTYPE,
                fmi3SetClock: fmi3SetClockTYPE,
                fmi3GetNumberOfVariableDependencies: fmi3GetNumberOfVariableDependenciesTYPE,
                fmi3GetVariableDependencies: fmi3GetVariableDependenciesTYPE,
                fmi3GetFMUState: fmi3GetFMUStateTYPE,
                fmi3SetFMUState: fmi3SetFMUStateTYPE,
                fmi3FreeFMUState: fmi3FreeFMUStateTYPE,
                fmi3SerializedFMUStateSize: fmi3SerializedFMUStateSizeTYPE,
                fmi3SerializeFMUState: fmi3SerializeFMUStateTYPE,
                fmi3DeserializeFMUState: fmi3DeserializeFMUStateTYPE,
                fmi3GetDirectionalDerivative: fmi3GetDirectionalDerivativeTYPE,
                fmi3GetAdjointDerivative: fmi3GetAdjointDerivativeTYPE,
                fmi3EnterConfigurationMode: fmi3EnterConfigurationModeTYPE,
                fmi3ExitConfigurationMode: fmi3ExitConfigurationModeTYPE,
                fmi3GetIntervalDecimal: fmi3GetIntervalDecimalTYPE,
                fmi3GetIntervalFraction: fmi3GetIntervalFractionTYPE,
                fmi3GetShiftDecimal: fmi3GetShiftDecimalTYPE,
                fmi3GetShiftFraction: fmi3GetShiftFractionTYPE,
                fmi3SetIntervalDecimal: fmi3SetIntervalDecimalTYPE,
                fmi3SetIntervalFraction: fmi3SetIntervalFractionTYPE,
                fmi3SetShiftDecimal: fmi3SetShiftDecimalTYPE,
                fmi3SetShiftFraction: fmi3SetShiftFractionTYPE,
                fmi3EvaluateDiscreteStates: fmi3EvaluateDiscreteStatesTYPE,
                fmi3UpdateDiscreteStates: fmi3UpdateDiscreteStatesTYPE,
                fmi3EnterContinuousTimeMode: fmi3EnterContinuousTimeModeTYPE,
                fmi3CompletedIntegratorStep: fmi3CompletedIntegratorStepTYPE,
                fmi3SetTime: fmi3SetTimeTYPE,
                fmi3SetContinuousStates: fmi3SetContinuousStatesTYPE,
                fmi3GetContinuousStateDerivatives: fmi3GetContinuousStateDerivativesTYPE,
                fmi3GetEventIndicators: fmi3GetEventIndicatorsTYPE,
                fmi3GetContinuousStates: fmi3GetContinuousStatesTYPE,
                fmi3GetNominalsOfContinuousStates: fmi3GetNominalsOfContinuousStatesTYPE,
                fmi3GetNumberOfEventIndicators: fmi3GetNumberOfEventIndicatorsTYPE,
                fmi3GetNumberOfContinuousStates: fmi3GetNumberOfContinuousStatesTYPE,
                fmi3EnterStepMode: fmi3EnterStepModeTYPE,
                fmi3GetOutputDerivatives: fmi3GetOutputDerivativesTYPE,
                fmi3DoStep: fmi3DoStepTYPE,
                fmi3ActivateModelPartition: fmi3ActivateModelPartitionTYPE,
            }
        };
    };
}

/// Functions of the instance alone, each `fmi3…(instance) -> fmi3Status` forwarding to
/// `abi3::simple` with its mask and body.
#[doc(hidden)]
#[macro_export]
macro_rules! fmi3_simple {
    ($($f:ident: $mask:expr, $body:expr;)*) => {$(
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $f(instance: fmi3Instance) -> fmi3Status {
            // SAFETY: the FMI contract (abi3, top).
            unsafe { abi3::simple::<M>(instance, stringify!($f), $mask, $body) }
        }
    )*};
}

/// The getters and setters of the types this FMU has no variables of.
#[doc(hidden)]
#[macro_export]
macro_rules! fmi3_not_float64 {
    (get $gmask:expr => $($g:ident: $gt:ty => $gk:literal),*; set $smask:expr => $($s:ident: $st:ty => $sk:literal),*;) => {
        $(
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn $g(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _values: *mut $gt,
                _nValues: usize,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::not_float64::<M>(instance, stringify!($g), $gk, $gmask, valueReferences, nValueReferences) }
            }
        )*
        $(
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn $s(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _values: *const $st,
                _nValues: usize,
            ) -> fmi3Status {
                // SAFETY: the FMI contract (abi3, top).
                unsafe { abi3::not_float64::<M>(instance, stringify!($s), $sk, $smask, valueReferences, nValueReferences) }
            }
        )*
    };
}

/// The build fails here if an FMI 3.0 export's type differs from the header's `fmi3…TYPE`.
#[doc(hidden)]
#[macro_export]
macro_rules! same_type_as_header3 {
    ($($f:ident: $t:ident),* $(,)?) => { $(const _: $crate::fmi_sys::fmi3::$t = Some($f);)* };
}
