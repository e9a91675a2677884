//! What a model provides to an FMI layer, and nothing of C: its variable table and its physics
//! ([`Model`]), and what is derived from the table alone: modelDescription.xml, the GUID and
//! the documentation's variable table.
//!
//! A model crate depends on this crate only, so that it builds for every target, WebAssembly
//! included; `fmi-export` turns a [`Model`] into the C API of `fmi2Functions.h`.

// Only the AVX dispatch that `avx_multiversion!` writes into a model crate is unsafe; this
// crate's own code has none.
#![forbid(unsafe_code)]

pub mod cpu;
pub mod description;
pub mod docs;
pub mod logging;
pub mod model;
pub mod units;

pub use description::{
    event_indicator, guid, model_description, model_description_fmi3, time_value_reference,
};
pub use model::*;
