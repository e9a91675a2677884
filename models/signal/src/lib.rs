//! HeliSignal: the external signals of a scenario, evaluated the same way by the harness and
//! by HeliSignal.fmu, the signal source that makes an exported SSP package self-contained.
//!
//! - [`shape`]: the signals (constant, step, ramp, sine, table) and the reading of tables.
//! - [`source`]: the model of HeliSignal.fmu; [`variables`]: its variable table.
//! - `spec` (feature `serde`): the signal as a scenario file states it, and its shape.

#![forbid(unsafe_code)]

pub mod shape;
pub mod source;
#[cfg(feature = "serde")]
pub mod spec;
pub mod variables;

pub use shape::{read_table, Column, Shape};
pub use source::{parameters, HeliSignal, Parameter};
