//! What the master calls on each member of a system, as a trait: the FMI 2.0 co-simulation
//! calls, by value reference. A loaded FMU's instance ([`crate::fmu::Instance`]) is one
//! implementation and a model linked into the process ([`crate::in_process::InProcess`])
//! another, so that one master runs both, also where no library can be loaded.

use crate::fmu_log;
use model_description::{ScalarVariable, VariableType};
use std::fmt;

/// How an FMI call went wrong.
#[derive(Debug, Clone, PartialEq)]
pub enum CallError {
    /// fmi2Discard: the run ends here, cleanly.
    Discard(String),
    /// fmi2Error or fmi2Fatal, with the FMU's last log lines.
    Failed(String),
}

impl fmt::Display for CallError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CallError::Discard(m) | CallError::Failed(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for CallError {}

impl From<CallError> for String {
    fn from(e: CallError) -> String {
        e.to_string()
    }
}

/// The names of fmi2Status's values, by number.
const STATUS: [&str; 6] = [
    "fmi2OK",
    "fmi2Warning",
    "fmi2Discard",
    "fmi2Error",
    "fmi2Fatal",
    "fmi2Pending",
];

/// The outcome of `function` of instance `name` that returned fmi2Status `status`: fmi2OK and
/// fmi2Warning (logged) go on; fmi2Discard and worse are errors with the instance's last log
/// lines.
#[inline]
pub fn check_status(name: &str, function: &str, status: u32) -> Result<(), CallError> {
    if status == 0 {
        Ok(())
    } else {
        not_ok(name, function, status)
    }
}

#[cold]
fn not_ok(name: &str, function: &str, status: u32) -> Result<(), CallError> {
    // The status names of the function's standard: fmi3Discard for fmi3DoStep.
    let fmi3 = function.starts_with("fmi3");
    let label = match STATUS.get(status as usize) {
        Some(l) if fmi3 => l.replacen("fmi2", "fmi3", 1),
        Some(l) => l.to_string(),
        None => "an unknown status".into(),
    };
    match status {
        0 => Ok(()),
        1 => {
            log::warn!(target: "heli", "{name}: {function} returned {label}");
            Ok(())
        }
        2 => Err(CallError::Discard(format!(
            "{name}: {function} returned {label}{}",
            fmu_log::last_lines(name)
        ))),
        _ => Err(CallError::Failed(format!(
            "{name}: {function} returned {label}{}",
            fmu_log::last_lines(name)
        ))),
    }
}

/// One member of a system as the master drives it.
pub trait Unit: Send {
    /// The instance name.
    fn name(&self) -> &str;
    fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), CallError>;
    fn enter_initialization_mode(&mut self) -> Result<(), CallError>;
    fn exit_initialization_mode(&mut self) -> Result<(), CallError>;
    fn terminate(&mut self) -> Result<(), CallError>;
    /// Back to the state after instantiation, with the start values (fmi2Reset).
    fn reset(&mut self) -> Result<(), CallError>;
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), CallError>;
    /// After a discarded step: whether the unit asks to end the simulation, and where it got
    /// to (fmi2GetBooleanStatus(fmi2Terminated), fmi2GetRealStatus(fmi2LastSuccessfulTime)).
    /// None if it does not say.
    fn termination(&mut self) -> Option<f64>;
    fn get_real(&mut self, vr: &[u32], out: &mut [f64]) -> Result<(), CallError>;
    fn set_real(&mut self, vr: &[u32], values: &[f64]) -> Result<(), CallError>;
    fn get_integer(&mut self, vr: &[u32], out: &mut [i32]) -> Result<(), CallError>;
    fn set_integer(&mut self, vr: &[u32], values: &[i32]) -> Result<(), CallError>;
    fn get_boolean(&mut self, vr: &[u32], out: &mut [i32]) -> Result<(), CallError>;
    fn set_boolean(&mut self, vr: &[u32], values: &[i32]) -> Result<(), CallError>;
    /// Reads a String variable.
    fn get_string(&mut self, v: &ScalarVariable) -> Result<String, CallError>;
    /// Writes a String variable.
    fn set_string(&mut self, v: &ScalarVariable, text: &str) -> Result<(), CallError>;

    /// Reads one variable of any numeric type as f64 (Booleans as 0 or 1).
    fn get(&mut self, v: &ScalarVariable) -> Result<f64, CallError> {
        let vr = [v.value_reference];
        match v.kind {
            VariableType::Real => {
                let mut x = [0.0];
                self.get_real(&vr, &mut x)?;
                Ok(x[0])
            }
            VariableType::Integer | VariableType::Enumeration => {
                let mut x = [0];
                self.get_integer(&vr, &mut x)?;
                Ok(x[0] as f64)
            }
            VariableType::Boolean => {
                let mut x = [0];
                self.get_boolean(&vr, &mut x)?;
                Ok((x[0] != 0) as i32 as f64)
            }
            VariableType::String => Err(CallError::Failed(format!(
                "{}: String variable \"{}\" cannot be read as a number",
                self.name(),
                v.name
            ))),
        }
    }

    /// Writes one variable of any numeric type from f64.
    fn set(&mut self, v: &ScalarVariable, x: f64) -> Result<(), CallError> {
        let vr = [v.value_reference];
        match v.kind {
            VariableType::Real => self.set_real(&vr, &[x]),
            VariableType::Integer | VariableType::Enumeration => {
                self.set_integer(&vr, &[x.round() as i32])
            }
            VariableType::Boolean => self.set_boolean(&vr, &[(x != 0.0) as i32]),
            VariableType::String => Err(CallError::Failed(format!(
                "{}: String variable \"{}\" cannot be set from a number",
                self.name(),
                v.name
            ))),
        }
    }
}
