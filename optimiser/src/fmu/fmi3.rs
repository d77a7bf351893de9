//! The FMI 3.0 Co-Simulation functions the optimiser calls, looked up once at load through
//! `fmi-sys`'s fmi3 bindings. Their types are spelled here and assigned from the bindings, so
//! a mismatch with the FMI 3.0 headers fails the build.

use super::FmuError;
use fmi_sys::fmi3 as sys;
pub use sys::Fmi3Binding;

#[derive(Clone, Copy)]
pub(crate) struct Api3 {
    #[allow(clippy::type_complexity)]
    pub instantiate: unsafe extern "C" fn(
        sys::fmi3String,
        sys::fmi3String,
        sys::fmi3String,
        sys::fmi3Boolean,
        sys::fmi3Boolean,
        sys::fmi3Boolean,
        sys::fmi3Boolean,
        *const sys::fmi3ValueReference,
        usize,
        sys::fmi3InstanceEnvironment,
        sys::fmi3LogMessageCallback,
        sys::fmi3IntermediateUpdateCallback,
    ) -> sys::fmi3Instance,
    pub free_instance: unsafe extern "C" fn(sys::fmi3Instance),
    pub enter_initialization_mode: unsafe extern "C" fn(
        sys::fmi3Instance,
        sys::fmi3Boolean,
        sys::fmi3Float64,
        sys::fmi3Float64,
        sys::fmi3Boolean,
        sys::fmi3Float64,
    ) -> sys::fmi3Status,
    pub exit_initialization_mode: unsafe extern "C" fn(sys::fmi3Instance) -> sys::fmi3Status,
    pub terminate: unsafe extern "C" fn(sys::fmi3Instance) -> sys::fmi3Status,
    pub reset: unsafe extern "C" fn(sys::fmi3Instance) -> sys::fmi3Status,
    pub set_float64: unsafe extern "C" fn(
        sys::fmi3Instance,
        *const sys::fmi3ValueReference,
        usize,
        *const sys::fmi3Float64,
        usize,
    ) -> sys::fmi3Status,
    pub get_float64: unsafe extern "C" fn(
        sys::fmi3Instance,
        *const sys::fmi3ValueReference,
        usize,
        *mut sys::fmi3Float64,
        usize,
    ) -> sys::fmi3Status,
    #[allow(clippy::type_complexity)]
    pub do_step: unsafe extern "C" fn(
        sys::fmi3Instance,
        sys::fmi3Float64,
        sys::fmi3Float64,
        sys::fmi3Boolean,
        *mut sys::fmi3Boolean,
        *mut sys::fmi3Boolean,
        *mut sys::fmi3Boolean,
        *mut sys::fmi3Float64,
    ) -> sys::fmi3Status,
}

impl Api3 {
    pub fn new(lib: &Fmi3Binding) -> Result<Api3, FmuError> {
        macro_rules! get {
            ($f:ident) => {
                *lib.$f
                    .as_ref()
                    .map_err(|_| FmuError::MissingSymbol(stringify!($f), "FMI 3.0"))?
            };
        }
        Ok(Api3 {
            instantiate: get!(fmi3InstantiateCoSimulation),
            free_instance: get!(fmi3FreeInstance),
            enter_initialization_mode: get!(fmi3EnterInitializationMode),
            exit_initialization_mode: get!(fmi3ExitInitializationMode),
            terminate: get!(fmi3Terminate),
            reset: get!(fmi3Reset),
            set_float64: get!(fmi3SetFloat64),
            get_float64: get!(fmi3GetFloat64),
            do_step: get!(fmi3DoStep),
        })
    }
}

pub fn status_name(s: sys::fmi3Status) -> &'static str {
    match s {
        sys::fmi3Status_fmi3OK => "fmi3OK",
        sys::fmi3Status_fmi3Warning => "fmi3Warning",
        sys::fmi3Status_fmi3Discard => "fmi3Discard",
        sys::fmi3Status_fmi3Error => "fmi3Error",
        sys::fmi3Status_fmi3Fatal => "fmi3Fatal",
        _ => "an unknown status",
    }
}

pub fn ok(s: sys::fmi3Status) -> bool {
    s == sys::fmi3Status_fmi3OK || s == sys::fmi3Status_fmi3Warning
}
