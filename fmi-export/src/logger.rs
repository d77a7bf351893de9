//! Messages to the master's logger callback, filtered by log category. Errors are always
//! logged, whatever `fmi2SetDebugLogging` says. The layer logs in four categories, which every
//! model description must declare (the build-time generator checks it): [`Category::NAMES`].

use fmi_sys::fmi2 as sys;
use std::ffi::CString;

/// The categories the layer logs in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Category {
    Error = 0,
    Warning = 1,
    Discard = 2,
    Calls = 3,
}

impl Category {
    /// The names a model description must declare, in [`Category`] order.
    pub const NAMES: [&'static str; 4] = [
        "logStatusError",
        "logStatusWarning",
        "logStatusDiscard",
        "logCalls",
    ];

    pub fn for_status(status: sys::fmi2Status) -> Category {
        match status {
            sys::fmi2Status_fmi2Warning => Category::Warning,
            sys::fmi2Status_fmi2Discard => Category::Discard,
            sys::fmi2Status_fmi2OK => Category::Calls,
            _ => Category::Error,
        }
    }
}

pub type Callback = unsafe extern "C" fn(
    sys::fmi2ComponentEnvironment,
    sys::fmi2String,
    sys::fmi2Status,
    sys::fmi2String,
    sys::fmi2String,
    ...
);

/// The FMI 3.0 logger: `(instanceEnvironment, status, category, message)`.
pub type Callback3 = unsafe extern "C" fn(
    fmi_sys::fmi3::fmi3InstanceEnvironment,
    fmi_sys::fmi3::fmi3Status,
    fmi_sys::fmi3::fmi3String,
    fmi_sys::fmi3::fmi3String,
);

/// Where messages go: FMI 2.0's variadic callback, FMI 3.0's, or nowhere (FMI 3.0 lets a
/// master give no logger).
#[derive(Clone, Copy)]
enum Sink {
    Fmi2(Callback),
    Fmi3(Callback3),
    None,
}

pub struct Logger {
    name: CString,
    env: sys::fmi2ComponentEnvironment,
    sink: Sink,
    /// The model description's categories, and whether each is on.
    declared: &'static [&'static str],
    names: Vec<CString>,
    on: Vec<bool>,
    /// Index in `declared` of each [`Category`].
    index: [usize; 4],
    /// Whether `logCalls` is on: asked at every call, so kept at hand.
    calls: bool,
}

impl Logger {
    /// A logger for the categories `declared` (which hold [`Category::NAMES`]; a category
    /// missing is logged under its own name, off unless an error).
    pub fn new(
        name: CString,
        env: sys::fmi2ComponentEnvironment,
        callback: Callback,
        declared: &'static [&'static str],
        logging_on: bool,
    ) -> Self {
        Logger::with_sink(name, env, Sink::Fmi2(callback), declared, logging_on)
    }

    fn with_sink(
        name: CString,
        env: sys::fmi2ComponentEnvironment,
        sink: Sink,
        declared: &'static [&'static str],
        logging_on: bool,
    ) -> Self {
        let mut names: Vec<CString> = declared
            .iter()
            .map(|c| CString::new(c.replace('\0', " ")).unwrap_or_default())
            .collect();
        let mut on = vec![logging_on; declared.len()];
        let index = Category::NAMES.map(|n| {
            declared.iter().position(|c| *c == n).unwrap_or_else(|| {
                names.push(CString::new(n).unwrap_or_default());
                on.push(false);
                names.len() - 1
            })
        });
        let calls = on[index[Category::Calls as usize]];
        Logger {
            name,
            env,
            sink,
            declared,
            names,
            on,
            index,
            calls,
        }
    }

    /// An FMI 3.0 logger (`logMessage` may be NULL: then nothing is logged).
    pub fn new_fmi3(
        name: CString,
        env: fmi_sys::fmi3::fmi3InstanceEnvironment,
        callback: Option<Callback3>,
        declared: &'static [&'static str],
        logging_on: bool,
    ) -> Self {
        let sink = callback.map_or(Sink::None, Sink::Fmi3);
        Logger::with_sink(name, env, sink, declared, logging_on)
    }

    #[inline]
    pub fn enabled(&self, c: Category) -> bool {
        match c {
            Category::Error => true,
            Category::Calls => self.calls,
            _ => self.on[self.index[c as usize]],
        }
    }

    /// `fmi2SetDebugLogging`: every category when `names` is empty, else the ones named.
    pub fn set(&mut self, on: bool, names: &[&str]) -> Result<(), String> {
        if names.is_empty() {
            self.on[..self.declared.len()].fill(on);
            self.calls = self.on[self.index[Category::Calls as usize]];
            return Ok(());
        }
        let mut positions = Vec::with_capacity(names.len());
        for n in names {
            let i = self.declared.iter().position(|c| c == n).ok_or_else(|| {
                format!(
                    "unknown log category \"{n}\": expected one of {}",
                    self.declared.join(", ")
                )
            })?;
            positions.push(i);
        }
        for i in positions {
            self.on[i] = on;
        }
        self.calls = self.on[self.index[Category::Calls as usize]];
        Ok(())
    }

    pub fn log(&self, status: sys::fmi2Status, category: Category, message: &str) {
        if !self.enabled(category) {
            return;
        }
        let message = CString::new(message.replace('\0', " ")).unwrap_or_default();
        let category = self.names[self.index[category as usize]].as_ptr();
        match self.sink {
            // The master gave the callback and environment at instantiation; they stay valid
            // for the instance's life; every string is NUL-terminated and outlives the call.
            // SAFETY: as above; "%s" keeps '%' in the message from being a format directive.
            Sink::Fmi2(callback) => unsafe {
                callback(
                    self.env,
                    self.name.as_ptr(),
                    status,
                    category,
                    c"%s".as_ptr(),
                    message.as_ptr(),
                )
            },
            // SAFETY: as above (from fmi3Instantiate…); FMI 3.0 has no format string.
            Sink::Fmi3(callback) => unsafe {
                callback(self.env, status, category, message.as_ptr())
            },
            Sink::None => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each status is logged in the category the FMI standard names for it
    /// (`logStatusWarning`, `logStatusDiscard`, `logStatusError` for errors and fatal
    /// errors), and a call's own message (`fmi2OK`) in `logCalls`.
    #[test]
    fn every_status_is_logged_in_its_standard_category() {
        let cases = [
            (sys::fmi2Status_fmi2OK, "logCalls"),
            (sys::fmi2Status_fmi2Warning, "logStatusWarning"),
            (sys::fmi2Status_fmi2Discard, "logStatusDiscard"),
            (sys::fmi2Status_fmi2Error, "logStatusError"),
            (sys::fmi2Status_fmi2Fatal, "logStatusError"),
        ];
        for (status, name) in cases {
            assert_eq!(
                Category::NAMES[Category::for_status(status) as usize],
                name,
                "{status}"
            );
        }
    }
}
