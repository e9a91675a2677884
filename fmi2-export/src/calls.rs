//! What each FMI function does, as safe methods of the instance. The C entry points in
//! [`crate::api`] turn pointers into slices and values, call these, and turn a [`Refusal`]
//! into the status and the log line the standard prescribes.

use crate::instance::Instance;
use crate::logging::EVENTS;
use crate::model::{Access, Causality, Model, StepContext, StepError, Variable};
use crate::snapshot::Snapshot;
use crate::state::State;
use crate::values::FmiType;
use fmi_sys::fmi2::fmi2Status_fmi2OK;

/// Why a call is refused.
#[derive(Debug, Clone, PartialEq)]
pub enum Refusal {
    /// fmi2Error: a bad argument or a model error; the instance goes to state Error.
    Error(String),
    /// fmi2Discard: the call could not be done, the instance is intact.
    Discard(String),
}

/// What a call returns: nothing, or why it was refused.
pub type Outcome = Result<(), Refusal>;

pub(crate) fn error<T>(message: impl Into<String>) -> Result<T, Refusal> {
    Err(Refusal::Error(message.into()))
}

/// The first Real variable among `which` whose value is not finite.
#[inline]
fn first_non_finite<M: Model>(
    m: &M,
    which: impl Fn(&Variable<M>) -> bool,
) -> Option<(&'static str, f64)> {
    M::variables()
        .iter()
        .filter(|v| which(v))
        .find_map(|v| match v.access {
            Access::Real { get, .. } => {
                let x = get(m);
                (!x.is_finite()).then_some((v.name, x))
            }
            _ => None,
        })
}

#[cold]
fn non_finite_after_step<M: Model>(m: &M, t: f64, h: f64) -> String {
    match first_non_finite(m, |v| v.causality == Causality::Output) {
        Some((name, x)) => format!("the step from t = {t} with h = {h} made {name} = {x}"),
        None => format!("the step from t = {t} with h = {h} made an output non-finite"),
    }
}

/// The parameters of `m` that differ from the model's defaults, for a message.
#[cold]
fn changed_parameters<M: Model>(m: &M) -> String {
    let d = M::default();
    let changed: Vec<String> = M::variables()
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
        .filter_map(|v| match v.access {
            Access::Real { get, .. } if get(m).to_bits() != get(&d).to_bits() => {
                Some(format!("{} = {:?}", v.name, get(m)))
            }
            Access::Integer { get, .. } if get(m) != get(&d) => {
                Some(format!("{} = {}", v.name, get(m)))
            }
            Access::Boolean { get, .. } if get(m) != get(&d) => {
                Some(format!("{} = {}", v.name, get(m)))
            }
            _ => None,
        })
        .collect();
    if changed.is_empty() {
        "all parameters have their defaults".into()
    } else {
        format!("the parameters set: {}", changed.join(", "))
    }
}

/// Which FMU state an importer's pointer names: one of the instance's live states, by index.
pub(crate) type StateIndex = usize;

impl<M: Model> Instance<M> {
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Outcome {
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                return error(format!("tolerance = {tol}; it must be a finite number > 0"));
            }
        }
        if !start_time.is_finite() {
            return error(format!("startTime = {start_time}; it must be finite"));
        }
        if let Some(stop) = stop_time {
            if !(stop.is_finite() && stop >= start_time) {
                return error(format!(
                    "stopTime = {stop}; it must be finite and >= startTime = {start_time}"
                ));
            }
        }
        self.tolerance = tolerance;
        self.start_time = start_time;
        self.stop_time = stop_time;
        Ok(())
    }

    /// `update` then (if `restart`) `start` on a copy of the model, committed only if both
    /// succeed.
    fn prepare(&mut self, restart: bool) -> Outcome {
        let mut m = self.model.clone();
        m.update().or_else(|e| error(e.0))?;
        if restart {
            m.start(self.start_time);
        }
        if let Some((name, x)) = first_non_finite(&m, |_| true) {
            return error(format!(
                "with these values {name} = {x}; {}",
                changed_parameters(&m)
            ));
        }
        self.model = m;
        Ok(())
    }

    pub fn enter_initialization_mode(&mut self) -> Outcome {
        self.prepare(true)?;
        self.state = State::InitializationMode;
        self.time = self.start_time;
        self.last_successful_time = self.start_time;
        Ok(())
    }

    pub fn exit_initialization_mode(&mut self) -> Outcome {
        self.prepare(true)?;
        self.state = State::StepComplete;
        Ok(())
    }

    pub fn terminate(&mut self) -> Outcome {
        self.state = State::Terminated;
        Ok(())
    }

    /// Back to state Instantiated with the start values; the FMU states stay valid.
    pub fn reset(&mut self) -> Outcome {
        self.model = M::default();
        if let Some(folder) = &self.resources {
            self.model.resources(folder);
        }
        self.state = State::Instantiated;
        self.time = 0.0;
        self.start_time = 0.0;
        self.stop_time = None;
        self.tolerance = None;
        self.last_successful_time = 0.0;
        self.terminated = false;
        Ok(())
    }

    /// fmi2Get{Real, Integer, Boolean, String}: the values of `vrs` into `out`.
    #[inline]
    pub fn get_values<T: FmiType>(&self, vrs: &[u32], out: &mut [T::C]) -> Outcome {
        for (&r, value) in vrs.iter().zip(out.iter_mut()) {
            match self.lookup(T::TYPE, r) {
                Ok(v) => *value = T::get(&v.access, &self.model),
                Err(e) => return error(e),
            }
        }
        Ok(())
    }

    /// fmi2Set{Real, Integer, Boolean, String}: every value is checked first, then all are
    /// written, so that a refused call changes nothing (and the hot path allocates nothing).
    #[inline]
    pub fn set_values<T: FmiType>(&mut self, vrs: &[u32], values: &[T::C]) -> Outcome {
        let mut parameter_changed = false;
        for (&r, &x) in vrs.iter().zip(values) {
            let v = self.lookup(T::TYPE, r).or_else(error)?;
            if let Some(why) = self.not_settable(v) {
                return error(why);
            }
            T::check(v, x).or_else(error)?;
            parameter_changed |= v.causality == Causality::Parameter;
        }
        let recompute = match self.state {
            // Parameters are checked together when initialization mode is entered.
            State::Instantiated => None,
            // Initial values must be right at once: check and recompute on a copy.
            State::InitializationMode => Some(true),
            _ if parameter_changed => Some(false),
            _ => None,
        };
        let saved = recompute.map(|_| self.model.clone());
        for (&r, &x) in vrs.iter().zip(values) {
            let v = self
                .variable(T::TYPE, r)
                .expect("checked in the first pass");
            T::set(&v.access, &mut self.model, x);
        }
        if let (Some(restart), Some(saved)) = (recompute, saved) {
            if let Err(refusal) = self.prepare(restart) {
                self.model = saved;
                return Err(refusal);
            }
        }
        Ok(())
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> Outcome {
        if !(h.is_finite() && h > 0.0) {
            return error(format!(
                "communicationStepSize = {h}; it must be a finite number > 0"
            ));
        }
        // Rounding between the master's clock and this one: a few ulps of t, and a part in
        // 10^9 of the step.
        let slack = 4.0 * f64::EPSILON * self.time.abs() + 1e-9 * h;
        if !t.is_finite() || (t - self.time).abs() > slack {
            return error(format!(
                "currentCommunicationPoint = {t}, but the FMU is at t = {} (the end of the previous step)",
                self.time
            ));
        }
        if let Some(stop) = self.stop_time {
            if t + h > stop + slack {
                return error(format!(
                    "the step would end at t = {}, after stopTime = {stop} of fmi2SetupExperiment",
                    t + h
                ));
            }
        }
        let sink = &self.sink;
        let events_on = sink.is_on(EVENTS);
        let mut events = |message: &str| {
            if events_on {
                sink.log(EVENTS, fmi2Status_fmi2OK, message)
            }
        };
        let mut ctx = StepContext {
            tolerance: self.tolerance,
            events: &mut events,
        };
        match self.model.do_step(t, h, &mut ctx) {
            Ok(()) => {
                if !self.model.outputs_finite() {
                    return error(non_finite_after_step(&self.model, t, h));
                }
                self.time = t + h;
                self.last_successful_time = self.time;
                Ok(())
            }
            Err(StepError::Discard(why)) => {
                self.state = State::StepFailed;
                self.last_successful_time = t;
                Err(Refusal::Discard(format!(
                    "step from t = {t} with h = {h} discarded: {why}"
                )))
            }
            Err(StepError::Error(why)) => error(why),
            Err(StepError::Terminate { at, why }) => {
                self.state = State::StepFailed;
                self.time = at;
                self.last_successful_time = at;
                self.terminated = true;
                Err(Refusal::Discard(format!(
                    "the simulation ends at t = {at} (fmi2Terminated): {why}"
                )))
            }
        }
    }

    /// The live FMU state at `address`, if this instance handed it out and has not freed it.
    pub(crate) fn state_index(&self, address: *const Snapshot<M>) -> Result<StateIndex, Refusal> {
        self.states
            .iter()
            .position(|s| std::ptr::eq(&**s, address))
            .ok_or_else(|| {
                Refusal::Error(
                    "FMUstate is not a live FMU state of this instance (not made by its \
                     fmi2GetFMUstate or fmi2DeSerializeFMUstate, or freed)"
                        .into(),
                )
            })
    }

    /// Stores `snapshot` in the live state at `existing`, or in a new one; returns its address.
    /// fmi2GetFMUstate and fmi2DeSerializeFMUstate both end here.
    pub(crate) fn store_state(
        &mut self,
        existing: *const Snapshot<M>,
        snapshot: Snapshot<M>,
    ) -> Result<*mut Snapshot<M>, Refusal> {
        if existing.is_null() {
            self.states.push(Box::new(snapshot));
            let last = self.states.last_mut().expect("just pushed");
            return Ok(&mut **last);
        }
        let i = self.state_index(existing)?;
        *self.states[i] = snapshot;
        Ok(&mut *self.states[i])
    }

    pub(crate) fn restore_state(&mut self, i: StateIndex) {
        let s = &self.states[i];
        self.state = s.state;
        self.time = s.time;
        self.last_successful_time = s.last_successful_time;
        self.terminated = false;
        self.model = s.model.clone();
    }

    pub(crate) fn free_state(&mut self, i: StateIndex) {
        self.states.swap_remove(i);
    }
}
