//! HeliPlant: the nonlinear 2-DoF helicopter of the IfA lab (experiment 2.6), as a model for
//! the FMI layer `fmi-export`.
//!
//! - [`physics`]: Helipar.m's parameters, equations (1.1)-(1.10), the equilibrium (2.1) and
//!   the linear model of section 2.1; pure functions, usable from Rust.
//! - [`ode`]: Runge-Kutta 4(3) and Dormand-Prince 5(4), with dense output and event location.
//! - [`trig`]: sin and cos near a known angle, for the integrator's stages.
//! - [`plant`]: the model: its state and parameters (`plant/mod.rs`), the stops
//!   (`contact.rs`), the motor bridge (`bridge.rs`), the carried derivative (`carried.rs`),
//!   the integration of a doStep (`flight.rs`), the saved state (`saved.rs`) and the FMI
//!   model (`model.rs`); [`variables`]: its variable table.
//!
//! The crate has no C API: `fmus/HeliPlant` exports it, so that Rust users of the model (the
//! design workflow, tests) do not get the `fmi2*` symbols.

pub mod dual;
pub mod ode;
pub mod physics;
pub mod plant;
pub mod trig;
pub mod variables;

pub use plant::HeliPlant;
