//! The importer's logger of the C API, behind the safe core's [`Logger`], and the two string
//! conversions at the C boundary.

use crate::instance::Logger;
use crate::logging::CATEGORIES;
use crate::status::Status;
use fmi_sys::fmi2::*;
use std::ffi::{c_char, CString};

/// The importer's logger: `(env, instanceName, status, category, format, ...)`.
pub type Callback = unsafe extern "C" fn(
    fmi2ComponentEnvironment,
    fmi2String,
    fmi2Status,
    fmi2String,
    fmi2String,
    ...
);

/// fmi2CallbackFunctions' logger with its environment, and the C strings it is given.
pub struct CLogger {
    env: fmi2ComponentEnvironment,
    callback: Callback,
    name: CString,
    category_names: [CString; CATEGORIES.len()],
}

// SAFETY: the environment pointer is the importer's and only handed back to its logger; FMI
// 2.0 lets an instance (and so its logger) be called from any thread as long as calls do not
// overlap, which `&mut` access to the instance ensures.
unsafe impl Send for CLogger {}

impl CLogger {
    pub fn new(name: &str, env: fmi2ComponentEnvironment, callback: Callback) -> Self {
        CLogger {
            env,
            callback,
            name: c_string(name),
            category_names: CATEGORIES.map(|c| c_string(c.name)),
        }
    }
}

impl Logger for CLogger {
    fn log(&self, _instance: &str, status: Status, category: &str, message: &str) {
        let Some(i) = CATEGORIES.iter().position(|c| c.name == category) else {
            return;
        };
        // The message is the format itself, every '%' doubled, with no variadic arguments: a
        // logger that formats (printf) and one that cannot read varargs (ctypes, JNA,
        // P/Invoke callbacks) then show the same text.
        let format = c_string(&message.replace('%', "%%"));
        // SAFETY: the logger was checked non-null at instantiation; the format has no
        // directive that reads an argument.
        unsafe {
            (self.callback)(
                self.env,
                self.name.as_ptr(),
                status as fmi2Status,
                self.category_names[i].as_ptr(),
                format.as_ptr(),
            );
        }
    }
}

/// A C string of `s`, with any NUL byte (which C cannot carry) shown as U+FFFD.
pub(crate) fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', "\u{fffd}")).expect("NUL bytes were replaced")
}

/// A Rust string of a C string from the importer; `None` for NULL.
///
/// # Safety
/// `p` is NULL or points to a NUL-terminated string.
pub(crate) unsafe fn rust_string(p: *const c_char) -> Option<String> {
    if p.is_null() {
        return None;
    }
    // SAFETY: non-null, so a NUL-terminated string (the caller's contract).
    let text = unsafe { std::ffi::CStr::from_ptr(p) };
    Some(text.to_string_lossy().into_owned())
}
