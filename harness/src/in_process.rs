//! A model linked into the process as a member of a system: the export layer's safe core
//! (`fmi_export::functions`, the very methods behind its C API, with the same call-sequence
//! checks, refusals and log lines) driven through [`Unit`], without a library or an archive.

use crate::description::Description;
use crate::unit::{check_status, CallError, Unit};
use fmi_export::functions::{LAST_SUCCESSFUL_TIME, TERMINATED};
use fmi_export::instance::{Instance, Logger};
use fmi_export::status::Status;
use fmi_export::values::{Boolean, FmiString, Integer, Real};
use fmi_export::Model;
use model_description::ScalarVariable;
use std::path::PathBuf;

/// The model's description, as its FMU's modelDescription.xml says it (made from the same
/// variable table); `path` names it in messages.
pub fn description<M: Model>() -> anyhow::Result<Description> {
    let md = fmi_export::model_description::<M>("")
        .map_err(|e| anyhow::anyhow!("{}: {e}", M::INFO.identifier))?;
    Ok(Description {
        path: PathBuf::from(format!("{} (in-process)", M::INFO.identifier)),
        md,
        fmi3: None,
    })
}

/// The model's log lines go where an FMU's go (the harness's log, by instance name).
struct ToLog;

impl Logger for ToLog {
    fn log(&self, instance: &str, status: Status, _category: &str, message: &str) {
        let level = match status {
            Status::Ok | Status::Pending => log::Level::Info,
            Status::Warning => log::Level::Warn,
            Status::Discard => log::Level::Trace,
            Status::Error | Status::Fatal => log::Level::Error,
        };
        log::logger().log(
            &log::Record::builder()
                .args(format_args!("{message}"))
                .level(level)
                .target(instance)
                .build(),
        );
    }
}

/// An instance of model `M` in this process.
pub struct InProcess<M: Model> {
    name: String,
    instance: Box<Instance<M>>,
}

impl<M: Model> InProcess<M> {
    /// A new instance called `name` (fmi2Instantiate for co-simulation).
    pub fn instantiate(name: &str, logging_on: bool) -> Self {
        crate::fmu_log::install();
        crate::fmu_log::forget(name);
        InProcess {
            name: name.to_string(),
            instance: Box::new(Instance::new(name, Box::new(ToLog), logging_on)),
        }
    }

    #[inline]
    fn check(&self, function: &str, status: Status) -> Result<(), CallError> {
        check_status(&self.name, function, status as u32)
    }
}

impl<M: Model> Unit for InProcess<M> {
    fn name(&self) -> &str {
        &self.name
    }
    fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), CallError> {
        let s = self.instance.fmi2_setup_experiment(
            tolerance.is_some(),
            tolerance.unwrap_or(0.0),
            start,
            stop.is_some(),
            stop.unwrap_or(0.0),
        );
        self.check("fmi2SetupExperiment", s)
    }
    fn enter_initialization_mode(&mut self) -> Result<(), CallError> {
        let s = self.instance.fmi2_enter_initialization_mode();
        self.check("fmi2EnterInitializationMode", s)
    }
    fn exit_initialization_mode(&mut self) -> Result<(), CallError> {
        let s = self.instance.fmi2_exit_initialization_mode();
        self.check("fmi2ExitInitializationMode", s)
    }
    fn terminate(&mut self) -> Result<(), CallError> {
        let s = self.instance.fmi2_terminate();
        self.check("fmi2Terminate", s)
    }
    fn reset(&mut self) -> Result<(), CallError> {
        crate::fmu_log::forget(&self.name);
        let s = self.instance.fmi2_reset();
        self.check("fmi2Reset", s)
    }
    #[inline]
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), CallError> {
        let s = self.instance.fmi2_do_step(t, h, true);
        self.check("fmi2DoStep", s)
    }
    fn termination(&mut self) -> Option<f64> {
        let (mut terminated, mut at) = (0, f64::NAN);
        let ok = self
            .instance
            .fmi2_get_boolean_status(TERMINATED, Some(&mut terminated))
            == Status::Ok
            && terminated != 0
            && self
                .instance
                .fmi2_get_real_status(LAST_SUCCESSFUL_TIME, Some(&mut at))
                == Status::Ok;
        (ok && at.is_finite()).then_some(at)
    }
    #[inline]
    fn get_real(&mut self, vr: &[u32], out: &mut [f64]) -> Result<(), CallError> {
        let s = self.instance.fmi2_get::<Real>(Some(vr), Some(out));
        self.check("fmi2GetReal", s)
    }
    #[inline]
    fn set_real(&mut self, vr: &[u32], values: &[f64]) -> Result<(), CallError> {
        let s = self.instance.fmi2_set::<Real>(Some(vr), Some(values));
        self.check("fmi2SetReal", s)
    }
    fn get_integer(&mut self, vr: &[u32], out: &mut [i32]) -> Result<(), CallError> {
        let s = self.instance.fmi2_get::<Integer>(Some(vr), Some(out));
        self.check("fmi2GetInteger", s)
    }
    fn set_integer(&mut self, vr: &[u32], values: &[i32]) -> Result<(), CallError> {
        let s = self.instance.fmi2_set::<Integer>(Some(vr), Some(values));
        self.check("fmi2SetInteger", s)
    }
    fn get_boolean(&mut self, vr: &[u32], out: &mut [i32]) -> Result<(), CallError> {
        let s = self.instance.fmi2_get::<Boolean>(Some(vr), Some(out));
        self.check("fmi2GetBoolean", s)
    }
    fn set_boolean(&mut self, vr: &[u32], values: &[i32]) -> Result<(), CallError> {
        let s = self.instance.fmi2_set::<Boolean>(Some(vr), Some(values));
        self.check("fmi2SetBoolean", s)
    }
    /// The export layer's models have no String variables: the core refuses the value
    /// reference, with its message.
    fn get_string(&mut self, v: &ScalarVariable) -> Result<String, CallError> {
        let mut p = [std::ptr::null()];
        let s = self
            .instance
            .fmi2_get::<FmiString>(Some(&[v.value_reference]), Some(&mut p));
        self.check("fmi2GetString", s)?;
        Err(CallError::Failed(format!(
            "{}: fmi2GetString: \"{}\" has no String value in-process",
            self.name, v.name
        )))
    }
    fn set_string(&mut self, v: &ScalarVariable, _text: &str) -> Result<(), CallError> {
        let s = self
            .instance
            .fmi2_set::<FmiString>(Some(&[v.value_reference]), Some(&[std::ptr::null()]));
        self.check("fmi2SetString", s)?;
        Err(CallError::Failed(format!(
            "{}: fmi2SetString: \"{}\" takes no String value in-process",
            self.name, v.name
        )))
    }
}
