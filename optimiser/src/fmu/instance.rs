//! One FMU instance, freed on drop. Every FMI status becomes a `Result` here and only here.
//! Instances are not `Send`: each worker thread makes its own.

use super::logger::{optimiser_fmu_logger, LogSink};
use super::Unit;
use fmi_sys::fmi2 as sys;
use std::ffi::CString;

/// An FMI call that did not return fmi2OK or fmi2Warning.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{call} returned {status}{}", .message.as_ref().map(|m| format!(" ({m})")).unwrap_or_default())]
pub struct CallError {
    pub call: &'static str,
    pub status: &'static str,
    /// What the FMU logged about it, if anything.
    pub message: Option<String>,
}

fn status_name(s: sys::fmi2Status) -> &'static str {
    match s {
        sys::fmi2Status_fmi2OK => "fmi2OK",
        sys::fmi2Status_fmi2Warning => "fmi2Warning",
        sys::fmi2Status_fmi2Discard => "fmi2Discard",
        sys::fmi2Status_fmi2Error => "fmi2Error",
        sys::fmi2Status_fmi2Fatal => "fmi2Fatal",
        sys::fmi2Status_fmi2Pending => "fmi2Pending",
        _ => "an unknown status",
    }
}

/// An instance of one FMU (a [`Unit`]); [`super::Instance`] is what the optimiser drives.
pub struct UnitInstance<'a> {
    fmu: &'a Unit,
    c: sys::fmi2Component,
    // The FMU holds pointers to these for the instance's life.
    _callbacks: Box<sys::fmi2CallbackFunctions>,
    log: Box<LogSink>,
}

/// Calls an FMI function through the FMU's [`super::Api`] and checks its status.
macro_rules! fmi {
    ($self:ident, $name:literal, $f:ident ( $($arg:expr),* )) => {{
        // SAFETY: the arguments follow the FMI 2.0 signature; `c` is a live instance.
        let status = unsafe { ($self.fmu.api().$f)($self.c $(, $arg)*) };
        $self.check($name, status)
    }};
}

impl<'a> UnitInstance<'a> {
    pub fn new(fmu: &'a Unit, name: &str, echo_log: bool) -> Result<UnitInstance<'a>, CallError> {
        UnitInstance::of_type(fmu, name, echo_log, sys::fmi2Type_fmi2CoSimulation)
    }

    /// An instance of the interface `kind` (Co-Simulation, or Model Exchange for
    /// [`super::linear`]).
    pub(crate) fn of_type(
        fmu: &'a Unit,
        name: &str,
        echo_log: bool,
        kind: sys::fmi2Type,
    ) -> Result<UnitInstance<'a>, CallError> {
        let log = Box::new(LogSink::new(echo_log));
        let callbacks = Box::new(sys::fmi2CallbackFunctions {
            logger: Some(optimiser_fmu_logger),
            allocateMemory: Some(calloc),
            freeMemory: Some(free),
            stepFinished: None,
            componentEnvironment: &*log as *const LogSink as *mut _,
        });
        let name = CString::new(name).unwrap_or_default();
        let guid = CString::new(fmu.description.guid.clone()).unwrap_or_default();
        let resources =
            CString::new(super::file_uri(&fmu.dir().join("resources"))).unwrap_or_default();
        // SAFETY: valid strings and callbacks that outlive the instance.
        let c = unsafe {
            (fmu.api().instantiate)(
                name.as_ptr(),
                kind,
                guid.as_ptr(),
                resources.as_ptr(),
                &*callbacks,
                0,
                echo_log as sys::fmi2Boolean,
            )
        };
        if c.is_null() {
            return Err(CallError {
                call: "fmi2Instantiate",
                status: "NULL",
                message: log.take_problem(),
            });
        }
        Ok(UnitInstance {
            fmu,
            c,
            _callbacks: callbacks,
            log,
        })
    }

    /// The component, for calls made outside this file ([`super::linear`]).
    pub(crate) fn component(&self) -> sys::fmi2Component {
        self.c
    }

    #[inline]
    pub(crate) fn check(&self, call: &'static str, s: sys::fmi2Status) -> Result<(), CallError> {
        if s == sys::fmi2Status_fmi2OK || s == sys::fmi2Status_fmi2Warning {
            Ok(())
        } else {
            Err(self.failed(call, s))
        }
    }

    #[cold]
    fn failed(&self, call: &'static str, s: sys::fmi2Status) -> CallError {
        CallError {
            call,
            status: status_name(s),
            message: self.log.take_problem(),
        }
    }

    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<(), CallError> {
        let (defined, stop) = (stop.is_some() as sys::fmi2Boolean, stop.unwrap_or(0.0));
        fmi!(
            self,
            "fmi2SetupExperiment",
            setup_experiment(0, 0.0, start, defined, stop)
        )
    }

    pub fn enter_initialization_mode(&mut self) -> Result<(), CallError> {
        fmi!(
            self,
            "fmi2EnterInitializationMode",
            enter_initialization_mode()
        )
    }

    pub fn exit_initialization_mode(&mut self) -> Result<(), CallError> {
        fmi!(
            self,
            "fmi2ExitInitializationMode",
            exit_initialization_mode()
        )
    }

    pub fn terminate(&mut self) -> Result<(), CallError> {
        fmi!(self, "fmi2Terminate", terminate())
    }

    pub fn reset(&mut self) -> Result<(), CallError> {
        fmi!(self, "fmi2Reset", reset())
    }

    #[inline]
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), CallError> {
        assert_eq!(vrs.len(), values.len());
        fmi!(
            self,
            "fmi2SetReal",
            set_real(vrs.as_ptr(), vrs.len(), values.as_ptr())
        )
    }

    #[inline]
    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), CallError> {
        assert_eq!(vrs.len(), values.len());
        fmi!(
            self,
            "fmi2GetReal",
            get_real(vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        )
    }

    /// Derivatives of inputs (only for FMUs with `canInterpolateInputs`): `orders[i]` is the
    /// order of `values[i]`, the derivative of input `vrs[i]`.
    #[inline]
    pub fn set_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Result<(), CallError> {
        assert!(vrs.len() == orders.len() && vrs.len() == values.len());
        let Some(f) = self.fmu.api().set_real_input_derivatives else {
            return Err(CallError {
                call: "fmi2SetRealInputDerivatives",
                status: "missing",
                message: None,
            });
        };
        // SAFETY: as many value references, orders and values as the count says.
        let status = unsafe {
            f(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                values.as_ptr(),
            )
        };
        self.check("fmi2SetRealInputDerivatives", status)
    }

    #[inline]
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), CallError> {
        fmi!(self, "fmi2DoStep", do_step(t, h, 1))
    }
}

impl Drop for UnitInstance<'_> {
    fn drop(&mut self) {
        // SAFETY: `c` is live and not used after this.
        unsafe { (self.fmu.api().free_instance)(self.c) }
    }
}

/// Memory callbacks for FMUs that use them (FMI 2.0 says they are calloc/free-like).
unsafe extern "C" fn calloc(n: usize, size: usize) -> *mut std::ffi::c_void {
    unsafe extern "C" {
        fn calloc(n: usize, size: usize) -> *mut std::ffi::c_void;
    }
    // SAFETY: the C library's calloc.
    unsafe { calloc(n, size) }
}

unsafe extern "C" fn free(p: *mut std::ffi::c_void) {
    unsafe extern "C" {
        fn free(p: *mut std::ffi::c_void);
    }
    // SAFETY: `p` came from calloc above (or is NULL).
    unsafe { free(p) }
}
