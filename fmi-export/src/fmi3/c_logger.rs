//! The importer's fmi3LogMessageCallback behind the safe core's [`Logger`].

use crate::c_logger::c_string;
use crate::instance::Logger;
use crate::logging::CATEGORIES;
use crate::status::Status;
use fmi_sys::fmi3::*;
use std::ffi::CString;

/// The callback as the header declares it: `(instanceEnvironment, status, category, message)`.
pub type Callback =
    unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String);

/// fmi3LogMessageCallback with its instance environment, and the category names as C strings.
pub struct Fmi3Logger {
    env: fmi3InstanceEnvironment,
    callback: Option<Callback>,
    category_names: [CString; CATEGORIES.len()],
}

// SAFETY: the environment pointer is the importer's and only handed back to its callback; FMI
// 3.0 lets an instance be called from any thread as long as calls do not overlap, which
// `&mut` access to the instance ensures.
unsafe impl Send for Fmi3Logger {}

impl Fmi3Logger {
    /// A logger of `callback` (none: the importer takes no messages).
    pub fn new(env: fmi3InstanceEnvironment, callback: Option<Callback>) -> Self {
        Fmi3Logger {
            env,
            callback,
            category_names: CATEGORIES.map(|c| c_string(c.name)),
        }
    }
}

impl Logger for Fmi3Logger {
    fn log(&self, _instance: &str, status: Status, category: &str, message: &str) {
        let (Some(callback), Some(i)) = (
            self.callback,
            CATEGORIES.iter().position(|c| c.name == category),
        ) else {
            return;
        };
        // FMI 3.0's message is plain text, not a format.
        let message = c_string(message);
        // SAFETY: the callback is the importer's, given to fmi3Instantiate*; both strings
        // live until it returns.
        unsafe {
            callback(
                self.env,
                status as fmi3Status,
                self.category_names[i].as_ptr(),
                message.as_ptr(),
            )
        }
    }
}
