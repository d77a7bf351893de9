//! The master side of the call-sequence fuzz test: `seat.fmu` loaded once per process, its
//! model description read from the FMU's own `modelDescription.xml` (with `min`/`max`, which
//! the `fmi` crate does not parse) by the project's `model-description` crate, instances with their callbacks, the FMU's log, and the
//! observation of an instance's whole state through `fmi2GetFMUstate` + serialization.

use fmi::fmi2::binding::{self as sys, Fmi2Binding};
use fmi::fmi2::import::Fmi2Import;
use fmi::traits::FmiImport;
use std::cell::RefCell;
use std::ffi::CString;
use std::ptr::null_mut;
use std::sync::OnceLock;

pub use sys::{fmi2Component as Component, fmi2FMUstate as State, fmi2Status as Status};

pub const OK: Status = sys::fmi2Status_fmi2OK;
pub const WARNING: Status = sys::fmi2Status_fmi2Warning;
pub const DISCARD: Status = sys::fmi2Status_fmi2Discard;
pub const ERROR: Status = sys::fmi2Status_fmi2Error;
pub const FATAL: Status = sys::fmi2Status_fmi2Fatal;
pub const PENDING: Status = sys::fmi2Status_fmi2Pending;

pub fn status_name(s: Status) -> String {
    match s {
        OK => "fmi2OK".into(),
        WARNING => "fmi2Warning".into(),
        DISCARD => "fmi2Discard".into(),
        ERROR => "fmi2Error".into(),
        FATAL => "fmi2Fatal".into(),
        PENDING => "fmi2Pending".into(),
        other => format!("status {other} (not an fmi2Status)"),
    }
}

/// One `ScalarVariable` of the model description (all of this FMU's are Real), as the
/// project's `model-description` crate reads it.
pub use model_description::{Causality, Variable as Var};

pub struct Model {
    pub guid: String,
    pub vars: Vec<Var>,
    pub categories: Vec<String>,
    pub max_output_derivative_order: i32,
    /// `DefaultExperiment/@stepSize` (s): a step the FMU itself proposes.
    pub step_size: Option<f64>,
}

impl Model {
    /// The master's view of the FMU's own description, read with the project's one
    /// model-description parser.
    fn parse(xml: &str) -> Model {
        let md =
            model_description::ModelDescription::parse(xml).expect("modelDescription.xml parses");
        for v in &md.variables {
            assert!(v.ty.is_float(), "{} is not Real", v.name);
        }
        let cs = md.co_simulation.as_ref().expect("a Co-Simulation FMU");
        Model {
            step_size: md.default_experiment.as_ref().and_then(|d| d.step_size),
            guid: md.guid.clone(),
            vars: md.variables.clone(),
            categories: md.log_categories.iter().map(|c| c.name.clone()).collect(),
            max_output_derivative_order: cs.max_output_derivative_order as i32,
        }
    }

    pub fn of(&self, c: Causality) -> Vec<usize> {
        (0..self.vars.len())
            .filter(|&i| self.vars[i].causality == c)
            .collect()
    }

    pub fn index_of_vr(&self, vr: u32) -> Option<usize> {
        self.vars.iter().position(|v| v.value_reference == vr)
    }
}

pub struct Fmu {
    /// Keeps the unzipped FMU (and so the loaded binary's file) alive.
    _import: Fmi2Import,
    pub lib: Fmi2Binding,
    pub model: Model,
}

// SAFETY: the binding is a table of function pointers and the library handle; the FMU is
// documented as callable from several threads on distinct instances.
unsafe impl Sync for Fmu {}
unsafe impl Send for Fmu {}

pub use test_support::fmu_file::fmu_path;

/// The FMU, loaded once per process.
pub fn fmu() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| {
        let import: Fmi2Import = fmi::import::from_path(fmu_path()).expect("load seat.fmu");
        let xml = std::fs::read_to_string(import.archive_path().join("modelDescription.xml"))
            .expect("the FMU has a modelDescription.xml");
        let model = Model::parse(&xml);
        let id = import
            .model_description()
            .co_simulation
            .as_ref()
            .expect("Co-Simulation")
            .model_identifier
            .clone();
        let lib = import.binding(&id).expect("load the FMU's binary");
        log::set_logger(&CAPTURE).ok();
        log::set_max_level(log::LevelFilter::Trace);
        Fmu {
            _import: import,
            lib,
            model,
        }
    })
}

// ---- the FMU's log ---------------------------------------------------------------------

/// What the FMU logged on this thread during the current sequence (the last few messages).
struct Capture;
static CAPTURE: Capture = Capture;
thread_local! {
    static LOG: RefCell<Vec<String>> = const { RefCell::new(Vec::new()) };
}

impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, r: &log::Record) {
        if r.module_path() == Some("logger") {
            LOG.with(|l| {
                let mut l = l.borrow_mut();
                if l.len() >= 64 {
                    l.remove(0);
                }
                l.push(format!("[{}] {}", r.level(), r.args()));
            });
        }
    }
    fn flush(&self) {}
}

pub fn clear_log() {
    LOG.with(|l| l.borrow_mut().clear());
}

pub fn last_log(n: usize) -> Vec<String> {
    LOG.with(|l| {
        let l = l.borrow();
        l[l.len().saturating_sub(n)..].to_vec()
    })
}

// ---- an instance ---------------------------------------------------------------------------

pub struct Inst {
    pub c: Component,
    _callbacks: Box<sys::fmi2CallbackFunctions>,
    _name: CString,
}

impl Inst {
    pub fn new(name: &str, logging: bool) -> Inst {
        let f = fmu();
        let cb = Box::new(sys::fmi2CallbackFunctions {
            logger: Some(sys::logger::callback_logger_handler),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: null_mut(),
        });
        let name = CString::new(name).unwrap();
        let guid = CString::new(f.model.guid.clone()).unwrap();
        let c = unsafe {
            f.lib.fmi2Instantiate(
                name.as_ptr(),
                sys::fmi2Type_fmi2CoSimulation,
                guid.as_ptr(),
                std::ptr::null(),
                &*cb,
                0,
                logging as i32,
            )
        };
        assert!(!c.is_null(), "fmi2Instantiate returned NULL");
        Inst {
            c,
            _callbacks: cb,
            _name: name,
        }
    }

    /// `fmi2FreeInstance`; the instance is not used after this.
    pub fn free(self) {
        unsafe { fmu().lib.fmi2FreeInstance(self.c) }
    }

    /// The instance's whole state as bytes: `fmi2GetFMUstate` into a new state, serialized,
    /// and freed. Each of these calls is allowed in every state but Fatal and must succeed.
    pub fn observe(&self) -> Result<Vec<u8>, String> {
        let lib = &fmu().lib;
        let mut s: State = null_mut();
        let st = unsafe { lib.fmi2GetFMUstate(self.c, &mut s) };
        if st != OK || s.is_null() {
            return Err(format!(
                "observing the instance: fmi2GetFMUstate(new) returned {} (state {s:?})",
                status_name(st)
            ));
        }
        let bytes = self.serialize(s);
        let st = unsafe { lib.fmi2FreeFMUstate(self.c, &mut s) };
        if st != OK || !s.is_null() {
            return Err(format!(
                "observing the instance: fmi2FreeFMUstate returned {} and left the state {s:?}",
                status_name(st)
            ));
        }
        bytes
    }

    /// The serialized form of state `s` (which must be one this instance handed out).
    pub fn serialize(&self, s: State) -> Result<Vec<u8>, String> {
        let lib = &fmu().lib;
        let mut size = usize::MAX;
        let st = unsafe { lib.fmi2SerializedFMUstateSize(self.c, s, &mut size) };
        if st != OK || size == 0 || size > 1 << 24 {
            return Err(format!(
                "fmi2SerializedFMUstateSize of a live state returned {} (size {size})",
                status_name(st)
            ));
        }
        let mut buf = vec![0u8; size];
        let st = unsafe {
            lib.fmi2SerializeFMUstate(self.c, s, buf.as_mut_ptr() as *mut sys::fmi2Byte, size)
        };
        if st != OK {
            return Err(format!(
                "fmi2SerializeFMUstate of a live state into {size} bytes returned {}",
                status_name(st)
            ));
        }
        Ok(buf)
    }
}
