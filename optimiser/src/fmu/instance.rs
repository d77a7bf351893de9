//! One FMU instance, freed on drop. Every FMI status becomes a `Result` here and only here.
//! Instances are not `Send`: each worker thread makes its own.

use super::logger::{optimiser_fmu_logger, LogSink};
use super::Fmu;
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

pub struct Instance<'a> {
    fmu: &'a Fmu,
    c: sys::fmi2Component,
    // The FMU holds pointers to these for the instance's life.
    _callbacks: Box<sys::fmi2CallbackFunctions>,
    log: Box<LogSink>,
}

/// Calls `fmi2…` through the loaded library (presence checked in `Fmu::open`).
macro_rules! fmi {
    ($self:ident . $f:ident ( $($arg:expr),* )) => {
        match &$self.fmu.lib.$f {
            // SAFETY: the arguments follow the FMI 2.0 signature the binding was generated
            // from; `c` is a live instance of this library.
            Ok(f) => $self.check(stringify!($f), unsafe { f($self.c $(, $arg)*) }),
            Err(_) => Err($self.missing(stringify!($f))),
        }
    };
}

impl<'a> Instance<'a> {
    pub fn new(fmu: &'a Fmu, name: &str, echo_log: bool) -> Result<Instance<'a>, CallError> {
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
            CString::new(format!("file://{}/resources", fmu.dir().display())).unwrap_or_default();
        let instantiate = fmu.lib.fmi2Instantiate.as_ref().map_err(|_| CallError {
            call: "fmi2Instantiate",
            status: "missing",
            message: None,
        })?;
        // SAFETY: valid strings and callbacks that outlive the instance.
        let c = unsafe {
            instantiate(
                name.as_ptr(),
                sys::fmi2Type_fmi2CoSimulation,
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
        Ok(Instance {
            fmu,
            c,
            _callbacks: callbacks,
            log,
        })
    }

    fn check(&self, call: &'static str, s: sys::fmi2Status) -> Result<(), CallError> {
        if s == sys::fmi2Status_fmi2OK || s == sys::fmi2Status_fmi2Warning {
            Ok(())
        } else {
            Err(CallError {
                call,
                status: status_name(s),
                message: self.log.take_problem(),
            })
        }
    }

    fn missing(&self, call: &'static str) -> CallError {
        CallError {
            call,
            status: "missing",
            message: None,
        }
    }

    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<(), CallError> {
        let (defined, stop) = (stop.is_some() as sys::fmi2Boolean, stop.unwrap_or(0.0));
        fmi!(self.fmi2SetupExperiment(0, 0.0, start, defined, stop))
    }

    pub fn enter_initialization_mode(&mut self) -> Result<(), CallError> {
        fmi!(self.fmi2EnterInitializationMode())
    }

    pub fn exit_initialization_mode(&mut self) -> Result<(), CallError> {
        fmi!(self.fmi2ExitInitializationMode())
    }

    pub fn terminate(&mut self) -> Result<(), CallError> {
        fmi!(self.fmi2Terminate())
    }

    pub fn reset(&mut self) -> Result<(), CallError> {
        fmi!(self.fmi2Reset())
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), CallError> {
        assert_eq!(vrs.len(), values.len());
        fmi!(self.fmi2SetReal(vrs.as_ptr(), vrs.len(), values.as_ptr()))
    }

    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), CallError> {
        assert_eq!(vrs.len(), values.len());
        fmi!(self.fmi2GetReal(vrs.as_ptr(), vrs.len(), values.as_mut_ptr()))
    }

    /// First-order input derivatives (only for FMUs with `canInterpolateInputs`).
    pub fn set_input_derivatives(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), CallError> {
        assert_eq!(vrs.len(), values.len());
        let orders = [1; 8];
        assert!(vrs.len() <= orders.len());
        fmi!(self.fmi2SetRealInputDerivatives(
            vrs.as_ptr(),
            vrs.len(),
            orders.as_ptr(),
            values.as_ptr()
        ))
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), CallError> {
        fmi!(self.fmi2DoStep(t, h, 1))
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        if let Ok(free) = &self.fmu.lib.fmi2FreeInstance {
            // SAFETY: `c` is live and not used after this.
            unsafe { free(self.c) }
        }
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
