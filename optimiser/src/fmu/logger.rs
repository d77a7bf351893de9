//! Where an FMU instance's log messages go: kept per instance, so a failed evaluation can say
//! what the FMU said, and echoed to stderr when asked (`--fmu-log`).

use fmi_sys::fmi2 as sys;
use std::ffi::{c_char, c_void, CStr};
use std::sync::Mutex;

/// One instance's messages. Its address is the instance's `componentEnvironment`.
pub struct LogSink {
    pub echo: bool,
    last_problem: Mutex<Option<String>>,
}

impl LogSink {
    pub fn new(echo: bool) -> Self {
        LogSink {
            echo,
            last_problem: Mutex::new(None),
        }
    }

    /// The last warning or error the FMU logged, taken.
    pub fn take_problem(&self) -> Option<String> {
        self.last_problem.lock().ok()?.take()
    }
}

unsafe extern "C" {
    /// In logger.c: formats the message and calls [`optimiser_fmu_log`].
    pub fn optimiser_fmu_logger(
        env: sys::fmi2ComponentEnvironment,
        instance: sys::fmi2String,
        status: sys::fmi2Status,
        category: sys::fmi2String,
        message: sys::fmi2String,
        ...
    );
}

fn text<'a>(p: *const c_char) -> std::borrow::Cow<'a, str> {
    if p.is_null() {
        "".into()
    } else {
        // SAFETY: the FMU passes NUL-terminated strings (and logger.c always does).
        unsafe { CStr::from_ptr(p) }.to_string_lossy()
    }
}

/// Called from logger.c with the formatted message. Never panics: it runs inside the FMU's call.
#[unsafe(no_mangle)]
extern "C" fn optimiser_fmu_log(
    env: *mut c_void,
    instance: *const c_char,
    status: sys::fmi2Status,
    category: *const c_char,
    message: *const c_char,
) {
    let _ = std::panic::catch_unwind(|| {
        // SAFETY: env is the LogSink this crate gave at fmi2Instantiate; it outlives the instance.
        let Some(sink) = (unsafe { (env as *const LogSink).as_ref() }) else {
            return;
        };
        let (instance, category, message) = (text(instance), text(category), text(message));
        let level = match status {
            sys::fmi2Status_fmi2OK => "info",
            sys::fmi2Status_fmi2Warning => "warning",
            sys::fmi2Status_fmi2Discard => "discard",
            sys::fmi2Status_fmi2Error => "error",
            sys::fmi2Status_fmi2Fatal => "fatal",
            _ => "?",
        };
        if sink.echo {
            eprintln!("optimiser: fmu {instance} [{level} {category}]: {message}");
        }
        if status != sys::fmi2Status_fmi2OK {
            if let Ok(mut last) = sink.last_problem.lock() {
                *last = Some(format!("{level}: {message}"));
            }
        }
    });
}
