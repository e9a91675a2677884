//! A co-simulation master for FMI 2.0 and FMI 3.0 co-simulation FMUs, side by side in one
//! system (the `heli` command's library). It knows nothing of the helicopter: any FMU of any
//! tool runs in it.
//!
//! - [`unit`](mod@unit): what the master calls on a member; [`archive`]: safe extraction of `.fmu`
//!   files; [`fmu`]: loading, instantiation and status-checked calls of FMUs ([`fmu3`]: FMI
//!   3.0's);
//!   [`in_process`]: a model linked into the process as a member; [`fmu_log`]: where the
//!   members' log lines go.
//! - [`scenario`]: the TOML scenario format; [`signal`]: external inputs.
//! - [`plan`]: names resolved, connections validated, the exchange ordered by direct
//!   feedthrough, from the descriptions alone; [`described`]: a scenario's system from its
//!   FMUs' descriptions, nothing loaded; [`master`]: the loaded system and its run.
//! - [`results`], [`summary`], [`plot`], [`check`]: what comes out of a run.
//! - [`ssp`]: the system as an SSP 1.0 package, written and read.
//! - [`sweep`]: many runs of one scenario with varied parameters, on every core.

#[cfg(feature = "import")]
pub mod archive;
pub mod check;
#[cfg(feature = "import")]
pub mod child;
#[cfg(all(any(unix, windows), feature = "import"))]
pub mod crash;
pub mod described;
pub mod description;
#[cfg(feature = "import")]
pub mod fmu;
#[cfg(feature = "import")]
pub mod fmu3;
pub mod fmu_log;
pub mod in_process;
pub mod input;
#[cfg(feature = "import")]
pub mod isolated;
pub mod master;
pub mod names;
pub mod number;
pub mod plan;
#[cfg(feature = "plot")]
pub mod plot;
pub mod results;
pub mod scenario;
pub mod signal;
#[cfg(feature = "import")]
pub mod ssp;
pub mod summary;
#[cfg(feature = "import")]
pub mod sweep;
pub mod unit;
