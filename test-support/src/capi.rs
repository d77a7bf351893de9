//! A small FMI 2.0 master for the tests: loads `seat.fmu` (`fmu_file.rs`: `SEAT_FMU`, or
//! assembled from the library cargo built for this run) with the `fmi` crate
//! (unzip, model description, bindgen bindings), drives instances through the raw C API and
//! captures what the FMU logs.

// The master hands the FMU its own handles (instances, states, strings) back: checking them
// is the FMU's job, which the tests test.
#![allow(clippy::not_unsafe_ptr_arg_deref)]

use fmi::fmi2::binding::{self as sys, Fmi2Binding};
use fmi::fmi2::import::Fmi2Import;
use fmi::traits::FmiImport;
use std::ffi::{CStr, CString};
use std::path::PathBuf;
use std::sync::{Mutex, OnceLock};

pub use sys::{
    fmi2Status_fmi2Discard as DISCARD, fmi2Status_fmi2Error as ERROR, fmi2Status_fmi2OK as OK,
};
pub type Status = sys::fmi2Status;

pub use crate::fmu_file::{fmu_path, sweep};

pub struct Fmu {
    pub import: Fmi2Import,
    pub lib: Fmi2Binding,
}

impl Fmu {
    pub fn load() -> Fmu {
        let import: Fmi2Import = fmi::import::from_path(fmu_path()).expect("load seat.fmu");
        let lib = import
            .binding("seat")
            .expect("load binaries/linux64/seat.so");
        capture_logs();
        Fmu { import, lib }
    }

    /// Value reference by name, from the model description as the `fmi` crate parsed it.
    pub fn vr(&self, name: &str) -> u32 {
        self.import
            .model_description()
            .model_variable_by_name(name)
            .unwrap_or_else(|_| panic!("no variable {name}"))
            .value_reference
    }

    /// The loaded binary's path (FMI 3.0 tests load its fmi3* functions from the same file).
    pub fn library_path(&self) -> PathBuf {
        let relative = self
            .import
            .shared_lib_path("seat")
            .expect("the binary's path");
        self.import.archive_path().join(relative)
    }

    pub fn guid(&self) -> String {
        self.import.model_description().guid.clone()
    }
}

// ---- captured log ------------------------------------------------------------------------

struct Capture;
static LOGS: Mutex<Vec<(String, log::Level, String)>> = Mutex::new(Vec::new());

impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, r: &log::Record) {
        if r.module_path() == Some("logger") {
            LOGS.lock()
                .unwrap()
                .push((r.target().to_string(), r.level(), r.args().to_string()));
        }
    }
    fn flush(&self) {}
}

fn capture_logs() {
    static ONCE: OnceLock<()> = OnceLock::new();
    ONCE.get_or_init(|| {
        log::set_logger(&Capture).unwrap();
        log::set_max_level(log::LevelFilter::Trace);
    });
}

/// Everything instance `name` logged so far.
pub fn logs(name: &str) -> Vec<(log::Level, String)> {
    LOGS.lock()
        .unwrap()
        .iter()
        .filter(|(n, _, _)| n == name)
        .map(|(_, l, m)| (*l, m.clone()))
        .collect()
}

// ---- an instance -------------------------------------------------------------------------

pub fn callbacks() -> Box<sys::fmi2CallbackFunctions> {
    Box::new(sys::fmi2CallbackFunctions {
        logger: Some(sys::logger::callback_logger_handler),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    })
}

pub struct Inst<'a> {
    pub fmu: &'a Fmu,
    pub c: sys::fmi2Component,
    pub name: String,
    _callbacks: Box<sys::fmi2CallbackFunctions>,
}

impl<'a> Inst<'a> {
    /// A Co-Simulation instance, logging off.
    pub fn new(fmu: &'a Fmu, name: &str) -> Inst<'a> {
        Self::with(
            fmu,
            name,
            sys::fmi2Type_fmi2CoSimulation,
            &fmu.guid(),
            false,
        )
        .expect("fmi2Instantiate returned NULL")
    }

    pub fn with(
        fmu: &'a Fmu,
        name: &str,
        ty: sys::fmi2Type,
        guid: &str,
        logging: bool,
    ) -> Option<Inst<'a>> {
        let cb = callbacks();
        let (cname, cguid) = (CString::new(name).unwrap(), CString::new(guid).unwrap());
        let c = unsafe {
            fmu.lib.fmi2Instantiate(
                cname.as_ptr(),
                ty,
                cguid.as_ptr(),
                std::ptr::null(),
                &*cb,
                0,
                logging as i32,
            )
        };
        (!c.is_null()).then(|| Inst {
            fmu,
            c,
            name: name.to_string(),
            _callbacks: cb,
        })
    }

    pub fn logs(&self) -> Vec<(log::Level, String)> {
        logs(&self.name)
    }

    /// The last message logged, which must mention each of `words`.
    pub fn assert_logged(&self, words: &[&str]) {
        let logs = self.logs();
        let (_, last) = logs
            .last()
            .unwrap_or_else(|| panic!("{} logged nothing", self.name));
        for w in words {
            assert!(last.contains(w), "{:?} does not mention {w:?}", last);
        }
    }

    #[must_use = "assert the status: a test that ignores it can pass on failed calls"]
    pub fn setup(&self, start: f64, stop: Option<f64>) -> Status {
        unsafe {
            self.fmu.lib.fmi2SetupExperiment(
                self.c,
                0,
                0.0,
                start,
                stop.is_some() as i32,
                stop.unwrap_or(0.0),
            )
        }
    }
    #[must_use = "assert the status: a test that ignores it can pass on failed calls"]
    pub fn enter_init(&self) -> Status {
        unsafe { self.fmu.lib.fmi2EnterInitializationMode(self.c) }
    }
    #[must_use = "assert the status: a test that ignores it can pass on failed calls"]
    pub fn exit_init(&self) -> Status {
        unsafe { self.fmu.lib.fmi2ExitInitializationMode(self.c) }
    }
    #[must_use = "assert the status: a test that ignores it can pass on failed calls"]
    pub fn terminate(&self) -> Status {
        unsafe { self.fmu.lib.fmi2Terminate(self.c) }
    }
    #[must_use = "assert the status: a test that ignores it can pass on failed calls"]
    pub fn reset(&self) -> Status {
        unsafe { self.fmu.lib.fmi2Reset(self.c) }
    }

    /// setupExperiment(0), enter and exit initialisation mode.
    pub fn init(&self) {
        assert_eq!(self.setup(0.0, None), OK);
        assert_eq!(self.enter_init(), OK);
        assert_eq!(self.exit_init(), OK);
    }

    pub fn vrs(&self, names: &[&str]) -> Vec<u32> {
        names.iter().map(|n| self.fmu.vr(n)).collect()
    }

    #[must_use = "assert the status: a test that ignores it can pass on failed calls"]
    pub fn set(&self, names: &[&str], values: &[f64]) -> Status {
        self.set_vr(&self.vrs(names), values)
    }
    #[must_use = "assert the status: a test that ignores it can pass on failed calls"]
    pub fn set_vr(&self, vrs: &[u32], values: &[f64]) -> Status {
        unsafe {
            self.fmu
                .lib
                .fmi2SetReal(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr())
        }
    }
    #[must_use = "assert the status: a test that ignores it can pass on failed calls"]
    pub fn get(&self, names: &[&str]) -> (Status, Vec<f64>) {
        self.get_vr(&self.vrs(names))
    }
    #[must_use = "assert the status: a test that ignores it can pass on failed calls"]
    pub fn get_vr(&self, vrs: &[u32]) -> (Status, Vec<f64>) {
        let mut v = vec![f64::NAN; vrs.len()];
        let s = unsafe {
            self.fmu
                .lib
                .fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr())
        };
        (s, v)
    }
    pub fn get1(&self, name: &str) -> f64 {
        let (s, v) = self.get(&[name]);
        assert_eq!(s, OK, "get {name}");
        v[0]
    }
    #[must_use = "assert the status: a test that ignores it can pass on failed calls"]
    pub fn step(&self, t: f64, h: f64) -> Status {
        unsafe { self.fmu.lib.fmi2DoStep(self.c, t, h, 1) }
    }
    #[must_use = "assert the status: a test that ignores it can pass on failed calls"]
    pub fn set_input_derivatives(&self, names: &[&str], orders: &[i32], values: &[f64]) -> Status {
        let vrs = self.vrs(names);
        unsafe {
            self.fmu.lib.fmi2SetRealInputDerivatives(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                values.as_ptr(),
            )
        }
    }
    #[must_use = "assert the status: a test that ignores it can pass on failed calls"]
    pub fn output_derivatives(&self, names: &[&str], orders: &[i32]) -> (Status, Vec<f64>) {
        let vrs = self.vrs(names);
        let mut v = vec![f64::NAN; vrs.len()];
        let s = unsafe {
            self.fmu.lib.fmi2GetRealOutputDerivatives(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                v.as_mut_ptr(),
            )
        };
        (s, v)
    }
    #[must_use = "assert the status: a test that ignores it can pass on failed calls"]
    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> Status {
        let owned: Vec<CString> = categories
            .iter()
            .map(|c| CString::new(*c).unwrap())
            .collect();
        let ptrs: Vec<*const i8> = owned.iter().map(|c| c.as_ptr()).collect();
        unsafe {
            self.fmu
                .lib
                .fmi2SetDebugLogging(self.c, on as i32, ptrs.len(), ptrs.as_ptr())
        }
    }

    // FMU state
    #[must_use = "assert the status: a test that ignores it can pass on failed calls"]
    pub fn get_state(&self) -> (Status, sys::fmi2FMUstate) {
        let mut s = std::ptr::null_mut();
        let st = unsafe { self.fmu.lib.fmi2GetFMUstate(self.c, &mut s) };
        (st, s)
    }
    #[must_use = "assert the status: a test that ignores it can pass on failed calls"]
    pub fn set_state(&self, s: sys::fmi2FMUstate) -> Status {
        unsafe { self.fmu.lib.fmi2SetFMUstate(self.c, s) }
    }
    #[must_use = "assert the status: a test that ignores it can pass on failed calls"]
    pub fn free_state(&self, mut s: sys::fmi2FMUstate) -> Status {
        let st = unsafe { self.fmu.lib.fmi2FreeFMUstate(self.c, &mut s) };
        assert!(s.is_null());
        st
    }
    pub fn serialize(&self, s: sys::fmi2FMUstate) -> Vec<u8> {
        let mut size = 0;
        assert_eq!(
            unsafe {
                self.fmu
                    .lib
                    .fmi2SerializedFMUstateSize(self.c, s, &mut size)
            },
            OK
        );
        let mut buf = vec![0u8; size];
        assert_eq!(
            unsafe {
                self.fmu
                    .lib
                    .fmi2SerializeFMUstate(self.c, s, buf.as_mut_ptr() as _, size)
            },
            OK
        );
        buf
    }
    #[must_use = "assert the status: a test that ignores it can pass on failed calls"]
    pub fn deserialize(&self, bytes: &[u8]) -> (Status, sys::fmi2FMUstate) {
        let mut s = std::ptr::null_mut();
        let st = unsafe {
            self.fmu
                .lib
                .fmi2DeSerializeFMUstate(self.c, bytes.as_ptr() as _, bytes.len(), &mut s)
        };
        (st, s)
    }
}

impl Drop for Inst<'_> {
    fn drop(&mut self) {
        unsafe { self.fmu.lib.fmi2FreeInstance(self.c) }
    }
}

/// The paper's sinusoidal floor (docs/optimiser.md): `x_b = A sin ωt`, `ω = πV/D`.
pub fn sine(t: f64) -> (f64, f64) {
    let (a, d, v) = (0.025, 0.8, 6.38);
    let w = std::f64::consts::PI * v / d;
    (a * (w * t).sin(), a * w * (w * t).cos())
}

/// Runs an initialised instance over `n` steps of `h` on the floor `floor(t)`, returning
/// `names` after every step.
pub fn run(
    inst: &Inst,
    n: usize,
    h: f64,
    floor: impl Fn(f64) -> (f64, f64),
    names: &[&str],
) -> Vec<Vec<f64>> {
    let inputs = inst.vrs(&["x_b", "v_b"]);
    let outputs = inst.vrs(names);
    let mut rows = Vec::with_capacity(n);
    for k in 0..n {
        let t = k as f64 * h;
        let (x, v) = floor(t);
        assert_eq!(inst.set_vr(&inputs, &[x, v]), OK);
        assert_eq!(inst.step(t, h), OK, "step at t = {t}");
        let (s, y) = inst.get_vr(&outputs);
        assert_eq!(s, OK);
        rows.push(y);
    }
    rows
}

pub fn cstr(p: *const i8) -> String {
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}
