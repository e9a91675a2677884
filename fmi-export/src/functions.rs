//! The FMI functions as safe methods of the instance, the whole of each call but its pointers:
//! the call-sequence check, the call's log line (logCalls), the work ([`crate::calls`]), and a
//! refusal turned into the status and the log line the standard prescribes; a panic becomes
//! fmi2Fatal. The C entry points ([`crate::api`]) and a master that links the model into its
//! own process go through these same methods, so both see one behaviour.

use crate::calls::{Outcome, Refusal};
use crate::instance::Instance;
use crate::logging::{CALLS, DISCARD, FATAL};
use crate::model::Model;
use crate::state::{self, Allowed, State};
use crate::status::Status;
use crate::values::FmiType;
use std::any::Any;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// fmi2StatusKind (the header's numbers, checked against it in `api`).
pub type StatusKind = u32;
pub const DO_STEP_STATUS: StatusKind = 0;
pub const PENDING_STATUS: StatusKind = 1;
pub const LAST_SUCCESSFUL_TIME: StatusKind = 2;
pub const TERMINATED: StatusKind = 3;

fn panic_text(p: &(dyn Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

#[cold]
pub(crate) fn null(argument: &str) -> Refusal {
    Refusal::Error(format!("{argument} must not be NULL"))
}

impl<M: Model> Instance<M> {
    /// Runs `body` if `function` is allowed in the instance's state, logging the call with
    /// `args()` (evaluated only when logCalls is on); its outcome becomes the status.
    #[inline]
    pub fn call(
        &mut self,
        function: &str,
        allowed: Allowed,
        args: impl FnOnce() -> String,
        body: impl FnOnce(&mut Instance<M>) -> Outcome,
    ) -> Status {
        let result = catch_unwind(AssertUnwindSafe(|| {
            if !allowed.contains(self.state) {
                return self.not_allowed_now(function, allowed);
            }
            if self.sink.is_on(CALLS) {
                self.log(CALLS, Status::Ok, &format!("{function}({})", args()));
            }
            match body(self) {
                Ok(()) => Status::Ok,
                Err(refusal) => self.refused(function, refusal),
            }
        }));
        result.unwrap_or_else(|p| {
            self.state = State::Fatal;
            self.log(
                FATAL,
                Status::Fatal,
                &format!("{function}: internal error (panic: {})", panic_text(&*p)),
            );
            Status::Fatal
        })
    }

    /// [`Instance::call`] without arguments to log.
    #[inline]
    pub fn call_plain(
        &mut self,
        function: &str,
        allowed: Allowed,
        body: impl FnOnce(&mut Instance<M>) -> Outcome,
    ) -> Status {
        self.call(function, allowed, String::new, body)
    }

    /// The status of a refusal, with its log line: fmi2Error moves the instance to state Error.
    #[cold]
    fn refused(&mut self, function: &str, refusal: Refusal) -> Status {
        match refusal {
            Refusal::Error(why) => self.error(function, &why),
            Refusal::Discard(why) => {
                self.log(DISCARD, Status::Discard, &format!("{function}: {why}"));
                Status::Discard
            }
        }
    }

    /// The status of a call that `allowed` does not allow in the instance's state, with its
    /// log line: after a fatal error only fmi2FreeInstance is.
    #[cold]
    fn not_allowed_now(&mut self, function: &str, allowed: Allowed) -> Status {
        if self.state == State::Fatal {
            self.log(
                FATAL,
                Status::Fatal,
                &format!(
                    "{function}: the instance had a fatal error; only {} is allowed",
                    self.standard.function("FreeInstance")
                ),
            );
            return Status::Fatal;
        }
        self.check_state(function, allowed)
            .err()
            .unwrap_or(Status::Error)
    }

    pub fn fmi2_setup_experiment(
        &mut self,
        tolerance_defined: bool,
        tolerance: f64,
        start_time: f64,
        stop_time_defined: bool,
        stop_time: f64,
    ) -> Status {
        let args = || {
            format!(
                "toleranceDefined = {}, tolerance = {tolerance}, startTime = {start_time}, \
                 stopTimeDefined = {}, stopTime = {stop_time}",
                tolerance_defined as i32, stop_time_defined as i32
            )
        };
        self.call("fmi2SetupExperiment", state::SETUP_EXPERIMENT, args, |i| {
            i.setup_experiment(
                tolerance_defined.then_some(tolerance),
                start_time,
                stop_time_defined.then_some(stop_time),
            )
        })
    }

    pub fn fmi2_enter_initialization_mode(&mut self) -> Status {
        self.call_plain(
            "fmi2EnterInitializationMode",
            state::ENTER_INITIALIZATION_MODE,
            Instance::enter_initialization_mode,
        )
    }

    pub fn fmi2_exit_initialization_mode(&mut self) -> Status {
        self.call_plain(
            "fmi2ExitInitializationMode",
            state::EXIT_INITIALIZATION_MODE,
            Instance::exit_initialization_mode,
        )
    }

    pub fn fmi2_terminate(&mut self) -> Status {
        self.call_plain("fmi2Terminate", state::TERMINATE, Instance::terminate)
    }

    pub fn fmi2_reset(&mut self) -> Status {
        self.call_plain("fmi2Reset", state::RESET, Instance::reset)
    }

    /// fmi2DoStep (noSetFMUStatePriorToCurrentPoint changes nothing here: every step can be
    /// gone back on with an FMU state).
    #[inline]
    pub fn fmi2_do_step(&mut self, t: f64, h: f64, _no_set_fmu_state_prior: bool) -> Status {
        let args = || format!("currentCommunicationPoint = {t}, communicationStepSize = {h}");
        self.call("fmi2DoStep", state::DO_STEP, args, |i| i.do_step(t, h))
    }

    /// fmi2Get{Real, Integer, Boolean, String}; `None` for a NULL array.
    #[inline]
    pub fn fmi2_get<T: FmiType>(
        &mut self,
        vrs: Option<&[u32]>,
        out: Option<&mut [T::C]>,
    ) -> Status {
        let args = || format!("vr = {:?}", vrs.unwrap_or(&[]));
        self.call(T::GET, state::GET_VALUES, args, |i| {
            let vrs = vrs.ok_or_else(|| null("vr[]"))?;
            let out = out.ok_or_else(|| null("value[]"))?;
            i.get_values::<T>(vrs, out)
        })
    }

    /// fmi2Set{Real, Integer, Boolean, String}; `None` for a NULL array.
    #[inline]
    pub fn fmi2_set<T: FmiType>(&mut self, vrs: Option<&[u32]>, values: Option<&[T::C]>) -> Status {
        let args = || {
            format!(
                "vr = {:?}, value = {:?}",
                vrs.unwrap_or(&[]),
                values.unwrap_or(&[])
            )
        };
        self.call(T::SET, state::SET_VALUES, args, |i| {
            let vrs = vrs.ok_or_else(|| null("vr[]"))?;
            let values = values.ok_or_else(|| null("value[]"))?;
            i.set_values::<T>(vrs, values)
        })
    }

    /// A status function (fmi2Get{,Real,Integer,Boolean,String}Status): checks the state and
    /// the value (`None`: NULL), then writes the answer to `kind`; `answer` gives `None` where
    /// the kind is not defined for the function here (fmi2Discard, since fmi2DoStep never
    /// returns fmi2Pending).
    pub fn fmi2_status<T>(
        &mut self,
        function: &str,
        kind: StatusKind,
        value: Option<&mut T>,
        answer: impl FnOnce(&Instance<M>, StatusKind) -> Option<T>,
    ) -> Status {
        self.call_plain(function, state::GET_STATUS, |i| {
            let value = value.ok_or_else(|| null("value"))?;
            *value = answer(i, kind).ok_or_else(|| {
                Refusal::Discard(format!(
                    "status kind {kind} is not defined for this function here \
                     (fmi2DoStep never returns fmi2Pending)"
                ))
            })?;
            Ok(())
        })
    }

    /// fmi2GetRealStatus: fmi2LastSuccessfulTime.
    pub fn fmi2_get_real_status(&mut self, kind: StatusKind, value: Option<&mut f64>) -> Status {
        self.fmi2_status("fmi2GetRealStatus", kind, value, |i, k| {
            (k == LAST_SUCCESSFUL_TIME).then_some(i.last_successful_time)
        })
    }

    /// fmi2GetBooleanStatus: fmi2Terminated, true once the model has asked to end the
    /// simulation (StepError::Terminate); after any other discard the master may retry with a
    /// smaller step.
    pub fn fmi2_get_boolean_status(&mut self, kind: StatusKind, value: Option<&mut i32>) -> Status {
        self.fmi2_status("fmi2GetBooleanStatus", kind, value, |i, k| {
            (k == TERMINATED).then_some(i.terminated as i32)
        })
    }
}
