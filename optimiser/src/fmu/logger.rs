//! Where an FMU instance's log messages go: kept per instance, so a failed evaluation can say
//! what the FMU said, and echoed to stderr when asked (`--fmu-log`).

use fmi_sys::fmi2 as sys;
use std::ffi::{c_char, c_void, CStr};
use std::sync::Mutex;

/// One instance's messages. Its address is the instance's `componentEnvironment` (FMI 2.0)
/// or `instanceEnvironment` (FMI 3.0).
pub struct LogSink {
    pub echo: bool,
    /// The instance's name (FMI 3.0's logger is not given it).
    name: String,
    last_problem: Mutex<Option<String>>,
}

impl LogSink {
    pub fn new(echo: bool, name: &str) -> Self {
        LogSink {
            echo,
            name: name.into(),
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
        record(
            sink,
            &text(instance),
            status,
            &text(category),
            &text(message),
        );
    });
}

/// Keeps (and echoes when asked) one message; FMI 2.0 and 3.0 number their statuses alike
/// (OK 0, Warning 1, Discard 2, Error 3, Fatal 4).
fn record(sink: &LogSink, instance: &str, status: u32, category: &str, message: &str) {
    let level = match status {
        0 => "info",
        1 => "warning",
        2 => "discard",
        3 => "error",
        4 => "fatal",
        _ => "?",
    };
    if sink.echo {
        eprintln!("optimiser: fmu {instance} [{level} {category}]: {message}");
    }
    if status != 0 {
        if let Ok(mut last) = sink.last_problem.lock() {
            *last = Some(format!("{level}: {message}"));
        }
    }
}

/// The FMI 3.0 `fmi3LogMessageCallback` (not variadic: the FMU formats the message). Never
/// panics: it runs inside the FMU's call.
pub unsafe extern "C" fn optimiser_fmu_log3(
    env: fmi_sys::fmi3::fmi3InstanceEnvironment,
    status: fmi_sys::fmi3::fmi3Status,
    category: fmi_sys::fmi3::fmi3String,
    message: fmi_sys::fmi3::fmi3String,
) {
    let _ = std::panic::catch_unwind(|| {
        // SAFETY: env is the LogSink this crate gave at instantiation; it outlives the instance.
        let Some(sink) = (unsafe { (env as *const LogSink).as_ref() }) else {
            return;
        };
        record(sink, &sink.name, status, &text(category), &text(message));
    });
}
