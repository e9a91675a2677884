//! The virtual lab of the manual's Tasks 10-15: HeliPlant.fmu and HeliController.fmu in real
//! time behind the lab's GUI (Run, Controller, Settings), in a browser.
//!
//! - [`sim`]: the simulation and the lab's controls, without HTTP (tested with a fake clock).
//! - [`linked`]: scenarios run with the lab's models linked in (no FMU files).
//! - [`panel`]: the mode switch and the joystick, a model of the lab's system.
//! - `server` (feature `server`): the web server: the embedded page, server-sent events,
//!   commands, downloads. Without it the crate builds for WebAssembly: the static lab.
//! - [`page`]: the page both serve.

#![forbid(unsafe_code)]

#[cfg(feature = "server")]
pub mod http;
pub mod linked;
pub mod page;
pub mod panel;
mod rows;
#[cfg(feature = "server")]
pub mod server;
pub mod sim;
