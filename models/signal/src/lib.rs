//! HeliSignal: the external signals of a scenario, evaluated the same way by the harness and
//! by HeliSignal.fmu, the signal source that makes an exported SSP package self-contained.
//!
//! - [`shape`]: the signals (constant, step, ramp, sine, table) and the reading of tables.
//! - [`source`]: the model of HeliSignal.fmu; [`variables`]: its variable table.

#![forbid(unsafe_code)]

pub mod shape;
pub mod source;
pub mod variables;

pub use shape::{read_table, Column, Shape};
pub use source::{parameters, HeliSignal, Parameter};
