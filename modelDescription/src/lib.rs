//! FMI 2.0 `modelDescription.xml`: plain Rust types ([`ModelDescription`] and its parts), a
//! writer ([`to_xml`]) and a reader ([`from_xml`]) built on quick-xml, a writer of the same
//! description in FMI 3.0's form ([`to_fmi3_xml`]) and a reader of FMI 3.0 into it
//! ([`from_fmi3_xml`]), and the consistency
//! rules of the standard that the schema cannot express ([`problems`]).
//!
//! The reader is used by the harness on FMUs we did not write: its errors name the line, the
//! element and the attribute.

#![forbid(unsafe_code)]

mod check;
mod read;
mod read3;
mod types;
mod write;
mod write3;

pub use check::{ambiguities, problems};
pub use read::{from_any_xml, from_xml, AnyDescription, ReadError};
pub use read3::{from_fmi3_xml, Fmi3CoSimulation, Fmi3Description};
pub use types::*;
pub use write::{format_f64, to_xml};
pub use write3::{fmi3_element, to_fmi3_xml, Fmi3Capabilities};
