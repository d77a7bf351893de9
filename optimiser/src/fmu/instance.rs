//! One FMU instance, FMI 2.0 or FMI 3.0, freed on drop. Every FMI status becomes a `Result`
//! here and only here. Instances are not `Send`: each worker thread makes its own.
//!
//! An FMI 3.0 instance gets the same calls as an FMI 2.0 one: `setup_experiment` is kept and
//! handed to `fmi3EnterInitializationMode`, which takes the experiment; it is instantiated
//! without event mode and early return, so after initialisation it is in Step Mode, and a
//! `fmi3DoStep` that asks for event handling, returns early or asks to terminate is an error
//! naming what it asked at which time. FMI 3.0 Co-Simulation has no input derivatives: it
//! holds its inputs over a step.

use super::fmi3;
use super::logger::{optimiser_fmu_log3, optimiser_fmu_logger, LogSink};
use super::{Api, Apis, Unit};
use fmi_sys::fmi2 as sys;
use fmi_sys::fmi3 as sys3;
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
    /// The `fmi2Component` or `fmi3Instance`.
    c: *mut std::ffi::c_void,
    // The FMU holds pointers to these for the instance's life (FMI 2.0 only).
    _callbacks: Option<Box<sys::fmi2CallbackFunctions>>,
    log: Box<LogSink>,
    /// FMI 3.0: the experiment given by `setup_experiment`, for `fmi3EnterInitializationMode`.
    experiment: (f64, Option<f64>),
}

/// Calls an FMI function of either version through the FMU's [`Apis`] and checks its status:
/// `fmi!(self, "fmi2X", f2(args), "fmi3X", f3(args))`.
macro_rules! fmi {
    ($self:ident, $n2:literal, $f2:ident ( $($a2:expr),* ), $n3:literal, $f3:ident ( $($a3:expr),* )) => {{
        match $self.fmu.api() {
            // SAFETY: the arguments follow the FMI 2.0 signature; `c` is a live instance.
            Apis::Fmi2(api) => {
                let status = unsafe { (api.$f2)($self.c $(, $a2)*) };
                $self.check($n2, status)
            }
            // SAFETY: the arguments follow the FMI 3.0 signature; `c` is a live instance.
            Apis::Fmi3(api) => {
                let status = unsafe { (api.$f3)($self.c $(, $a3)*) };
                $self.check3($n3, status)
            }
        }
    }};
}

impl<'a> UnitInstance<'a> {
    pub fn new(fmu: &'a Unit, name: &str, echo_log: bool) -> Result<UnitInstance<'a>, CallError> {
        UnitInstance::of_type(fmu, name, echo_log, sys::fmi2Type_fmi2CoSimulation)
    }

    /// An instance of the interface `kind` (Co-Simulation, or Model Exchange for
    /// [`super::linear`]; an FMI 3.0 unit is instantiated for Co-Simulation).
    pub(crate) fn of_type(
        fmu: &'a Unit,
        name: &str,
        echo_log: bool,
        kind: sys::fmi2Type,
    ) -> Result<UnitInstance<'a>, CallError> {
        let log = Box::new(LogSink::new(echo_log, name));
        let api = match fmu.api() {
            Apis::Fmi2(api) => api,
            Apis::Fmi3(api) => return UnitInstance::new3(fmu, api, name, echo_log, log),
        };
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
            (api.instantiate)(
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
            _callbacks: Some(callbacks),
            log,
            experiment: (0.0, None),
        })
    }

    /// `fmi3InstantiateCoSimulation`: no event mode, no early return, no intermediate update;
    /// the resources folder as a native path ending in a separator, as FMI 3.0 gives it.
    fn new3(
        fmu: &'a Unit,
        api: &fmi3::Api3,
        name: &str,
        echo_log: bool,
        log: Box<LogSink>,
    ) -> Result<UnitInstance<'a>, CallError> {
        let cname = CString::new(name).unwrap_or_default();
        let token = CString::new(fmu.description.guid.clone()).unwrap_or_default();
        let mut resources = fmu.dir().join("resources").into_os_string();
        resources.push(std::path::MAIN_SEPARATOR_STR);
        let resources = CString::new(resources.to_string_lossy().into_owned()).unwrap_or_default();
        // SAFETY: valid strings; the log sink outlives the instance (freed after it on drop).
        let c = unsafe {
            (api.instantiate)(
                cname.as_ptr(),
                token.as_ptr(),
                resources.as_ptr(),
                false,
                echo_log,
                false,
                false,
                std::ptr::null(),
                0,
                &*log as *const LogSink as *mut _,
                Some(optimiser_fmu_log3),
                None,
            )
        };
        if c.is_null() {
            return Err(CallError {
                call: "fmi3InstantiateCoSimulation",
                status: "NULL",
                message: log.take_problem(),
            });
        }
        Ok(UnitInstance {
            fmu,
            c,
            _callbacks: None,
            log,
            experiment: (0.0, None),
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

    #[inline]
    fn check3(&self, call: &'static str, s: sys3::fmi3Status) -> Result<(), CallError> {
        if fmi3::ok(s) {
            Ok(())
        } else {
            Err(self.failed3(call, s))
        }
    }

    #[cold]
    fn failed3(&self, call: &'static str, s: sys3::fmi3Status) -> CallError {
        CallError {
            call,
            status: fmi3::status_name(s),
            message: self.log.take_problem(),
        }
    }

    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<(), CallError> {
        let Apis::Fmi2(api) = self.fmu.api() else {
            // FMI 3.0 takes the experiment when it enters initialisation.
            self.experiment = (start, stop);
            return Ok(());
        };
        let (defined, stop) = (stop.is_some() as sys::fmi2Boolean, stop.unwrap_or(0.0));
        // SAFETY: the FMI 2.0 signature; `c` is a live instance.
        let status = unsafe { (api.setup_experiment)(self.c, 0, 0.0, start, defined, stop) };
        self.check("fmi2SetupExperiment", status)
    }

    pub fn enter_initialization_mode(&mut self) -> Result<(), CallError> {
        let (start, stop) = self.experiment;
        fmi!(
            self,
            "fmi2EnterInitializationMode",
            enter_initialization_mode(),
            "fmi3EnterInitializationMode",
            enter_initialization_mode(false, 0.0, start, stop.is_some(), stop.unwrap_or(0.0))
        )
    }

    pub fn exit_initialization_mode(&mut self) -> Result<(), CallError> {
        fmi!(
            self,
            "fmi2ExitInitializationMode",
            exit_initialization_mode(),
            "fmi3ExitInitializationMode",
            exit_initialization_mode()
        )
    }

    pub fn terminate(&mut self) -> Result<(), CallError> {
        fmi!(
            self,
            "fmi2Terminate",
            terminate(),
            "fmi3Terminate",
            terminate()
        )
    }

    pub fn reset(&mut self) -> Result<(), CallError> {
        fmi!(self, "fmi2Reset", reset(), "fmi3Reset", reset())
    }

    #[inline]
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), CallError> {
        assert_eq!(vrs.len(), values.len());
        fmi!(
            self,
            "fmi2SetReal",
            set_real(vrs.as_ptr(), vrs.len(), values.as_ptr()),
            "fmi3SetFloat64",
            set_float64(vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len())
        )
    }

    #[inline]
    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), CallError> {
        assert_eq!(vrs.len(), values.len());
        fmi!(
            self,
            "fmi2GetReal",
            get_real(vrs.as_ptr(), vrs.len(), values.as_mut_ptr()),
            "fmi3GetFloat64",
            get_float64(vrs.as_ptr(), vrs.len(), values.as_mut_ptr(), values.len())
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
        let Apis::Fmi2(Api {
            set_real_input_derivatives: Some(f),
            ..
        }) = self.fmu.api()
        else {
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
        match self.fmu.api() {
            Apis::Fmi2(api) => {
                // SAFETY: the FMI 2.0 signature; `c` is a live instance.
                let status = unsafe { (api.do_step)(self.c, t, h, 1) };
                self.check("fmi2DoStep", status)
            }
            Apis::Fmi3(api) => self.do_step3(api, t, h),
        }
    }

    /// `fmi3DoStep`, out of line so that the FMI 2.0 step inlines into a master's loop.
    #[inline(never)]
    fn do_step3(&mut self, api: &fmi3::Api3, t: f64, h: f64) -> Result<(), CallError> {
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, t);
        // SAFETY: the FMI 3.0 signature, four live out-parameters; `c` is a live instance.
        let status = unsafe {
            (api.do_step)(
                self.c,
                t,
                h,
                true,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        self.check3("fmi3DoStep", status)?;
        if event || terminate || early {
            return Err(self.refused_step(t, h, event, terminate, early, last));
        }
        Ok(())
    }

    /// What a `fmi3DoStep` that returned OK asked for and this importer cannot give.
    #[cold]
    fn refused_step(
        &self,
        t: f64,
        h: f64,
        event: bool,
        terminate: bool,
        early: bool,
        last: f64,
    ) -> CallError {
        let mut asked = vec![];
        if terminate {
            asked.push("terminateSimulation = true (the FMU ended the simulation)".to_string());
        }
        if early {
            asked.push(format!(
                "earlyReturn = true at lastSuccessfulTime = {last} s (early return was not allowed at instantiation)"
            ));
        }
        if event {
            asked.push(
                "eventHandlingNeeded = true (it was instantiated without event mode)".to_string(),
            );
        }
        CallError {
            call: "fmi3DoStep",
            status: "fmi3OK",
            message: Some(format!(
                "the step from t = {t} s by {h} s returned {}",
                asked.join(", ")
            )),
        }
    }
}

impl Drop for UnitInstance<'_> {
    fn drop(&mut self) {
        // SAFETY: `c` is live and not used after this.
        match self.fmu.api() {
            Apis::Fmi2(api) => unsafe { (api.free_instance)(self.c) },
            Apis::Fmi3(api) => unsafe { (api.free_instance)(self.c) },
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
