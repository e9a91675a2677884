//! HeliPlant: the nonlinear 2-DoF helicopter of the IfA lab (experiment 2.6) as an FMI 2.0
//! co-simulation FMU.
//!
//! - [`physics`]: Helipar.m's parameters, equations (1.1)-(1.10), the equilibrium (2.1) and
//!   the linear model of section 2.1; pure functions, usable from Rust.
//! - [`ode`]: the Dormand-Prince integrator with dense output and event location.
//! - [`trig`]: sin and cos near a known angle, for the integrator's stages.
//! - [`plant`]: the model (state, stops, step) and [`variables`]: its variable table.
//!
//! Built as a cdylib, the crate exports the FMI 2.0 C API through `fmi2-export`.

pub mod ode;
pub mod physics;
pub mod plant;
pub mod trig;
pub mod variables;

pub use plant::HeliPlant;

fmi2_export::export_fmi2!(crate::plant::HeliPlant);
