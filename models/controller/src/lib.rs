//! HeliController: the decoupled lead controllers of the IfA helicopter lab (Tasks 6, 8, 9), as
//! a model for the FMI layer `fmi-export` (`fmus/HeliController` exports its C API).
//!
//! - [`lead`]: the compensators (2.8), (2.9) and the reference filters as one LTI system, and
//!   its exact zero-order-hold discretization.
//! - [`controller`]: the model; [`variables`]: its variable table; [`defaults`]: the design.

pub mod controller;
pub mod defaults;
pub mod lead;
pub mod variables;

pub use controller::HeliController;
