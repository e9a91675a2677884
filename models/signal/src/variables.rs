//! HeliSignal's variable table.

use crate::source::HeliSignal;
use fmi_model::{field, Access, DefaultExperiment, ModelInfo, Variable};

/// Who the signal source is.
pub const INFO: ModelInfo = ModelInfo {
    identifier: "HeliSignal",
    description: "A signal of time (constant, step, ramp, sine or table) on one output: the external inputs of a heli scenario in an SSP package",
    version: env!("CARGO_PKG_VERSION"),
    author: "heli-fmu contributors",
    default_experiment: DefaultExperiment { start_time: Some(0.0), stop_time: Some(10.0), tolerance: None, step_size: Some(1e-3) },
};

type V = Variable<HeliSignal>;

/// Every variable of HeliSignal, one per row.
#[rustfmt::skip]
pub static VARIABLES: &[V] = &[
    V::output("y", 1, Access::real(|m| m.y)).text("The signal at the communication point"),
    V::parameter("kind", 10, field!(int: kind)).range(0.0, 4.0).text("0 constant, 1 step, 2 ramp, 3 sine, 4 table (resources/table.csv)"),
    V::parameter("value", 11, field!(value)).text("constant: the value"),
    V::parameter("step_time", 12, field!(step_time)).unit("s").text("step: from this time on, after"),
    V::parameter("before", 13, field!(before)).text("step: the value before step_time"),
    V::parameter("after", 14, field!(after)).text("step: the value from step_time on"),
    V::parameter("ramp_start", 15, field!(ramp_start)).unit("s").text("ramp: ramp_from until this time"),
    V::parameter("ramp_end", 16, field!(ramp_end)).unit("s").text("ramp: ramp_to from this time on (not before ramp_start)"),
    V::parameter("ramp_from", 17, field!(ramp_from)).text("ramp: the value until ramp_start"),
    V::parameter("ramp_to", 18, field!(ramp_to)).text("ramp: the value from ramp_end on"),
    V::parameter("amplitude", 19, field!(amplitude)).text("sine: offset + amplitude sin(2 pi frequency t + phase)"),
    V::parameter("frequency", 20, field!(frequency)).unit("Hz").text("sine: the frequency"),
    V::parameter("phase", 21, field!(phase)).unit("rad").text("sine: the phase"),
    V::parameter("offset", 22, field!(offset)).text("sine: the offset"),
    V::parameter("table_time_column", 23, field!(int: table_time_column)).at_least(0.0).text("table: the time column of resources/table.csv, counted from 0 (the file has a header row)"),
    V::parameter("table_column", 24, field!(int: table_column)).at_least(0.0).text("table: the value column of resources/table.csv, counted from 0"),
    V::parameter("hold", 25, field!(bool: hold)).text("table: hold each row's value until the next row (false: linear between rows); before the first row the first value, after the last the last"),
];
