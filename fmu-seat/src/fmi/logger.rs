//! Messages to the master's logger callback, filtered by the declared log categories.
//! Errors are always logged, whatever `fmi2SetDebugLogging` says.

use crate::description::LOG_CATEGORIES;
use fmi_sys::fmi2 as sys;
use std::ffi::CString;

/// The log categories this FMU uses, as declared in modelDescription.xml (checked below).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Category {
    Error = 0,
    Warning = 1,
    Discard = 2,
    Calls = 3,
}

const fn same(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

const _: () = assert!(
    LOG_CATEGORIES.len() == 4
        && same(LOG_CATEGORIES[Category::Error as usize], "logStatusError")
        && same(
            LOG_CATEGORIES[Category::Warning as usize],
            "logStatusWarning"
        )
        && same(
            LOG_CATEGORIES[Category::Discard as usize],
            "logStatusDiscard"
        )
        && same(LOG_CATEGORIES[Category::Calls as usize], "logCalls"),
    "modelDescription.xml must declare the log categories the FMU uses, in this order"
);

impl Category {
    pub fn for_status(status: sys::fmi2Status) -> Category {
        match status {
            sys::fmi2Status_fmi2Warning => Category::Warning,
            sys::fmi2Status_fmi2Discard => Category::Discard,
            sys::fmi2Status_fmi2OK => Category::Calls,
            _ => Category::Error,
        }
    }
}

pub struct Logger {
    name: CString,
    env: sys::fmi2ComponentEnvironment,
    callback: unsafe extern "C" fn(
        sys::fmi2ComponentEnvironment,
        sys::fmi2String,
        sys::fmi2Status,
        sys::fmi2String,
        sys::fmi2String,
        ...
    ),
    enabled: [bool; LOG_CATEGORIES.len()],
    categories: Vec<CString>,
}

impl Logger {
    pub fn new(
        name: CString,
        env: sys::fmi2ComponentEnvironment,
        callback: unsafe extern "C" fn(
            sys::fmi2ComponentEnvironment,
            sys::fmi2String,
            sys::fmi2Status,
            sys::fmi2String,
            sys::fmi2String,
            ...
        ),
        logging_on: bool,
    ) -> Self {
        Logger {
            name,
            env,
            callback,
            enabled: [logging_on; LOG_CATEGORIES.len()],
            categories: LOG_CATEGORIES
                .iter()
                .map(|c| CString::new(*c).unwrap())
                .collect(),
        }
    }

    pub fn enabled(&self, c: Category) -> bool {
        c == Category::Error || self.enabled[c as usize]
    }

    /// `fmi2SetDebugLogging`: all categories when `names` is empty, else the ones named.
    pub fn set(&mut self, on: bool, names: &[&str]) -> Result<(), String> {
        if names.is_empty() {
            self.enabled = [on; LOG_CATEGORIES.len()];
            return Ok(());
        }
        for n in names {
            let i = LOG_CATEGORIES.iter().position(|c| c == n).ok_or_else(|| {
                format!(
                    "unknown log category \"{n}\": expected one of {}",
                    LOG_CATEGORIES.join(", ")
                )
            })?;
            self.enabled[i] = on;
        }
        Ok(())
    }

    pub fn log(&self, status: sys::fmi2Status, category: Category, message: &str) {
        if !self.enabled(category) {
            return;
        }
        let message = CString::new(message.replace('\0', " ")).unwrap_or_default();
        // SAFETY: the master gave this callback and environment at fmi2Instantiate and they
        // stay valid for the instance's life; every string is NUL-terminated and outlives the
        // call, and "%s" keeps '%' in the message from being read as a format directive.
        unsafe {
            (self.callback)(
                self.env,
                self.name.as_ptr(),
                status,
                self.categories[category as usize].as_ptr(),
                c"%s".as_ptr(),
                message.as_ptr(),
            )
        }
    }
}
