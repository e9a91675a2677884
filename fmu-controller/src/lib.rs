//! HeliController: the decoupled lead controllers of the IfA helicopter lab (Tasks 6, 8, 9) as
//! an FMI 2.0 co-simulation FMU.
//!
//! - [`lead`]: the compensators (2.8), (2.9) and the reference filters as one LTI system, and
//!   its exact zero-order-hold discretization.
//! - [`controller`]: the model; [`variables`]: its variable table; [`defaults`]: the design.

pub mod controller;
pub mod defaults;
pub mod lead;
pub mod variables;

pub use controller::HeliController;

fmi2_export::export_fmi2!(crate::controller::HeliController);
