//! The virtual lab of the manual's Tasks 10-15: HeliPlant.fmu and HeliController.fmu in real
//! time behind the lab's GUI (Run, Controller, Settings), in a browser.
//!
//! - [`sim`]: the simulation and the lab's controls, without HTTP (tested with a fake clock).
//! - [`panel`]: the mode switch and the joystick, a model of the lab's system.
//! - [`server`]: the web server: the embedded page, server-sent events, commands, downloads.

#![forbid(unsafe_code)]

pub mod http;
pub mod panel;
mod rows;
pub mod server;
pub mod sim;
