//! The lab's design workflow, Tasks 4-8, from the plant's own parameter table: the linear model
//! and its checks, G(s) and its reduction, the lead designs by search, margins, Nyquist, and
//! the checks the manual leaves out (the coupled MIMO loop and the nonlinear loop).

#![forbid(unsafe_code)]

pub mod closed_loop;
pub mod freq;
pub mod lead;
pub mod linear;
pub mod plot;
pub mod report;
pub mod search;
pub mod tf;

pub use report::{design, design_with_progress, Report};
