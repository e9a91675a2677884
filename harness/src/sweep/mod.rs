//! Parameter sweeps: many runs of one scenario with varied parameters, on every core, each
//! worker loading the FMUs once and resetting its instances between runs (fmi2Reset), with one
//! table row of summary figures per run.
//!
//! A sweep file:
//! ```toml
//! scenario = "task9_2_nonlinear.toml"   # relative to the sweep file
//! samples = 1000                        # runs per grid point (random entries drawn anew)
//! seed = 7
//! [[vary]]
//! parameter = "plant.theta_R"
//! uniform = { low = 0.8, high = 1.2 }
//! relative = true                       # factors of the base value
//! [[vary]]
//! parameter = "controller.K_phi"
//! values = [10.0, 12.0]                 # or grid = { from = 10.0, to = 14.0, count = 5 }
//! ```
//! Lists and grids make a Cartesian product; each of its points runs `samples` times; a sweep
//! has at most [`runs::MAX_RUNS`] (10^6) runs.

mod collect;
mod draw;
mod file;
mod outcome;
mod plots;
mod pool;
pub mod runs;
pub mod supervised;
mod table;
mod wire;

pub use collect::Collector;
pub use file::{Grid, Normal, Range, SweepFile, Vary};
pub use outcome::Outcome;
pub use plots::{envelope, write_histogram, Envelope};
pub use pool::{run_all, Sweep};
pub use runs::{runs_for, runs_of, scenario_of, Runs};
pub use table::{cells, columns, header, one_line, rows, table, Cell};
