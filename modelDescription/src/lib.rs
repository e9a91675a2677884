//! FMI 2.0 `modelDescription.xml`: plain Rust types ([`ModelDescription`] and its parts), a
//! writer ([`to_xml`]) and a reader ([`from_xml`]) built on quick-xml, and the consistency
//! rules of the standard that the schema cannot express ([`problems`]).
//!
//! The reader is used by the harness on FMUs we did not write: its errors name the line, the
//! element and the attribute.

#![forbid(unsafe_code)]

mod check;
mod read;
mod types;
mod write;

pub use check::{ambiguities, problems};
pub use read::{from_xml, ReadError};
pub use types::*;
pub use write::{format_f64, to_xml};
