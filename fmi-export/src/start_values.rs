//! `resources/start_values.txt`: start values that a copy of an FMU carries for itself (a
//! component of an exported SSP package), so that a master that sets none (fmpy.ssp, or ecospy
//! without the package's parameter set) runs the component as the package's scenario has it.
//! One `name = value` per line, values as modelDescription.xml writes start values (`#` begins
//! a comment line); applied at fmi2Instantiate and fmi2Reset, as if the importer had set them
//! then, with the checks and messages of fmi2SetReal, fmi2SetInteger and fmi2SetBoolean.

use crate::calls::{error, Outcome};
use crate::instance::Instance;
use crate::model::{Access, Model};
use crate::values::{Boolean, Integer, Real, FMI2_FALSE, FMI2_TRUE};

/// The file's name in the FMU's resources folder.
pub const FILE: &str = "start_values.txt";

/// The largest file read (a few hundred parameters take a few kB).
const MAX_BYTES: u64 = 1 << 20;

impl<M: Model> Instance<M> {
    /// Sets the start values of the resources folder's [`FILE`], if it has one.
    pub(crate) fn apply_start_values(&mut self) -> Outcome {
        let Some(path) = self.resources.as_ref().map(|f| f.join(FILE)) else {
            return Ok(());
        };
        let shown = path.display().to_string();
        let text = match std::fs::metadata(&path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
            Err(e) => return error(format!("{shown}: {e}")),
            Ok(m) if !m.is_file() || m.len() > MAX_BYTES => {
                return error(format!(
                    "{shown} must be a file of at most {MAX_BYTES} bytes"
                ))
            }
            Ok(_) => std::fs::read_to_string(&path)
                .map_err(|e| crate::calls::Refusal::Error(format!("{shown}: {e}")))?,
        };
        for (n, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let at = |why: String| error(format!("{shown} line {}: {why}", n + 1));
            let Some((name, value)) = line.split_once('=') else {
                return at(format!("\"{line}\" is not name = value"));
            };
            let (name, value) = (name.trim(), value.trim());
            let Some(v) = M::variables().iter().find(|v| v.name == name) else {
                return at(format!("there is no variable \"{name}\""));
            };
            let vr = [v.value_reference];
            let set = match v.access {
                Access::Real { .. } => match value.parse::<f64>() {
                    Ok(x) => self.set_values::<Real>(&vr, &[x]),
                    Err(_) => return at(format!("{name} = {value} is not a number")),
                },
                Access::Integer { .. } => match value.parse::<i32>() {
                    Ok(k) => self.set_values::<Integer>(&vr, &[k]),
                    Err(_) => return at(format!("{name} = {value} is not an integer")),
                },
                Access::Boolean { .. } => match value {
                    "true" | "1" => self.set_values::<Boolean>(&vr, &[FMI2_TRUE]),
                    "false" | "0" => self.set_values::<Boolean>(&vr, &[FMI2_FALSE]),
                    _ => return at(format!("{name} = {value} is not true or false")),
                },
            };
            if let Err(refusal) = set {
                return at(refusal.message());
            }
        }
        Ok(())
    }
}
