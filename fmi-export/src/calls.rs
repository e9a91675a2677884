//! What each FMI function does, as safe methods of the instance. The C entry points in
//! [`crate::api`] turn pointers into slices and values, call these, and turn a [`Refusal`]
//! into the status and the log line the standard prescribes.

use crate::instance::{Instance, Standard};
use crate::logging::EVENTS;
use crate::model::{Access, Causality, Model, StepContext, StepError, Variable};
use crate::snapshot::Snapshot;
use crate::state::State;
use crate::status::Status;
use crate::values::FmiType;

/// Why a call is refused.
#[derive(Debug, Clone, PartialEq)]
pub enum Refusal {
    /// fmi2Error: a bad argument or a model error; the instance goes to state Error.
    Error(String),
    /// fmi2Discard: the call could not be done, the instance is intact.
    Discard(String),
}

impl Refusal {
    /// Why, whatever the status.
    pub fn message(self) -> String {
        match self {
            Refusal::Error(m) | Refusal::Discard(m) => m,
        }
    }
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
#[cfg_attr(not(feature = "c-api"), allow(dead_code))] // FMU states go by address: C only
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
        self.state = if self.model_exchange {
            State::EventMode
        } else {
            State::StepComplete
        };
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
        self.apply_start_values()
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
        // A master's call between steps: inputs only, nothing to recompute. Anything else (and
        // any refusal, for its message) takes the general path.
        let fast = vrs.iter().zip(values).all(|(&r, &x)| {
            self.slot(T::TYPE, r)
                .is_some_and(|s| self.input_settable_now(s.variable) && T::admits(&s.bounds, x))
        });
        if !fast {
            return self.set_values_checked::<T>(vrs, values);
        }
        self.write_values::<T>(vrs, values);
        Ok(())
    }

    /// Writes values that every check of their call accepted.
    #[inline(always)]
    fn write_values<T: FmiType>(&mut self, vrs: &[u32], values: &[T::C]) {
        for (&r, &x) in vrs.iter().zip(values) {
            let v = self.variable(T::TYPE, r).expect("looked up by the checks");
            T::set(&v.access, &mut self.model, x);
        }
    }

    /// [`Instance::set_values`] in every state and for every variable, with the messages of
    /// what it refuses.
    #[cold]
    #[inline(never)]
    fn set_values_checked<T: FmiType>(&mut self, vrs: &[u32], values: &[T::C]) -> Outcome {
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
        self.write_values::<T>(vrs, values);
        if let (Some(restart), Some(saved)) = (recompute, saved) {
            if let Err(refusal) = self.prepare(restart) {
                self.model = saved;
                return Err(refusal);
            }
        }
        Ok(())
    }

    /// Runs `f` on the model with a [`StepContext`]: the tolerance, and the events category of
    /// the log for what the model reports (stop contacts).
    fn in_context<R>(&mut self, f: impl FnOnce(&mut M, &mut StepContext) -> R) -> R {
        let sink = &self.sink;
        let events_on = sink.is_on(EVENTS);
        let mut events = |message: &str| {
            if events_on {
                sink.log(EVENTS, Status::Ok, message)
            }
        };
        let mut ctx = StepContext {
            tolerance: self.tolerance,
            events: &mut events,
        };
        f(&mut self.model, &mut ctx)
    }

    #[inline]
    pub fn do_step(&mut self, t: f64, h: f64) -> Outcome {
        // Two comparisons, which NaN fails. Against MAX, not INFINITY: LLVM turns `h > 0 &&
        // h < inf` into a class test of h's bits, two dozen integer instructions.
        if !(h > 0.0 && h <= f64::MAX) {
            return error(format!(
                "communicationStepSize = {h}; it must be a finite number > 0"
            ));
        }
        // Rounding between the master's clock and this one: a few ulps of t, and a part in
        // 10^9 of the step.
        let slack = 4.0 * f64::EPSILON * self.time.abs() + 1e-9 * h;
        // The slack is finite, so a NaN or infinite t fails the comparison.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !((t - self.time).abs() <= slack) {
            return error(format!(
                "currentCommunicationPoint = {t}, but the FMU is at t = {} (the end of the previous step)",
                self.time
            ));
        }
        if let Some(stop) = self.stop_time {
            if t + h > stop + slack {
                return error(format!(
                    "the step would end at t = {}, after stopTime = {stop} of {}",
                    t + h,
                    match self.standard {
                        Standard::Fmi2 => "fmi2SetupExperiment",
                        Standard::Fmi3 => "fmi3EnterInitializationMode",
                    }
                ));
            }
        }
        match self.in_context(|model, ctx| model.do_step(t, h, ctx)) {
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
                let flag = match self.standard {
                    Standard::Fmi2 => "fmi2Terminated",
                    Standard::Fmi3 => "terminateSimulation",
                };
                Err(Refusal::Discard(format!(
                    "the simulation ends at t = {at} ({flag}): {why}"
                )))
            }
        }
    }

    /// The live FMU state at `address`, if this instance handed it out and has not freed it.
    #[cfg_attr(not(feature = "c-api"), allow(dead_code))] // FMU states go by address: C only
    pub(crate) fn state_index(&self, address: *const Snapshot<M>) -> Result<StateIndex, Refusal> {
        self.states
            .iter()
            .position(|s| std::ptr::eq(&**s, address))
            .ok_or_else(|| {
                let (get, deserialize) = match self.standard {
                    Standard::Fmi2 => ("fmi2GetFMUstate", "fmi2DeSerializeFMUstate"),
                    Standard::Fmi3 => ("fmi3GetFMUState", "fmi3DeserializeFMUState"),
                };
                Refusal::Error(format!(
                    "FMUstate is not a live FMU state of this instance (not made by its {get} \
                     or {deserialize}, or freed)"
                ))
            })
    }

    /// Stores `snapshot` in the live state at `existing`, or in a new one; returns its address.
    /// fmi2GetFMUstate and fmi2DeSerializeFMUstate both end here.
    #[cfg_attr(not(feature = "c-api"), allow(dead_code))] // FMU states go by address: C only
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

    /// Restores live state `i`; refused if it is in a state of the other interface (a
    /// deserialized state of a model-exchange instance in a co-simulation one, or back).
    #[cfg_attr(not(feature = "c-api"), allow(dead_code))] // FMU states go by address: C only
    pub(crate) fn restore_state(&mut self, i: StateIndex) -> Outcome {
        let s = &self.states[i];
        let model_exchange_state = matches!(s.state, State::EventMode | State::ContinuousTimeMode);
        let co_simulation_state = matches!(s.state, State::StepComplete | State::StepFailed);
        if (model_exchange_state && !self.model_exchange)
            || (co_simulation_state && self.model_exchange)
        {
            return error(format!(
                "FMUstate is in state {:?}, which this {} instance cannot have",
                s.state,
                if self.model_exchange {
                    "model-exchange"
                } else {
                    "co-simulation"
                }
            ));
        }
        let s = &self.states[i];
        self.state = s.state;
        self.time = s.time;
        self.last_successful_time = s.last_successful_time;
        self.terminated = false;
        self.model = s.model.clone();
        Ok(())
    }

    #[cfg_attr(not(feature = "c-api"), allow(dead_code))] // FMU states go by address: C only
    pub(crate) fn free_state(&mut self, i: StateIndex) {
        self.states.swap_remove(i);
    }
}

/// What fmi2GetDerivatives, fmi2GetEventIndicators, fmi2GetContinuousStates and
/// fmi2GetNominalsOfContinuousStates return.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Continuous {
    Derivatives,
    EventIndicators,
    States,
    Nominals,
}

impl Continuous {
    /// The FMI 3.0 function.
    pub fn function3(self) -> &'static str {
        match self {
            Continuous::Derivatives => "fmi3GetContinuousStateDerivatives",
            Continuous::EventIndicators => "fmi3GetEventIndicators",
            Continuous::States => "fmi3GetContinuousStates",
            Continuous::Nominals => "fmi3GetNominalsOfContinuousStates",
        }
    }

    /// The FMI 2.0 function.
    pub fn function(self) -> &'static str {
        match self {
            Continuous::Derivatives => "fmi2GetDerivatives",
            Continuous::EventIndicators => "fmi2GetEventIndicators",
            Continuous::States => "fmi2GetContinuousStates",
            Continuous::Nominals => "fmi2GetNominalsOfContinuousStates",
        }
    }

    /// The name of the array argument and of its length in the header.
    pub fn argument(self) -> &'static str {
        match self {
            Continuous::Derivatives => "derivatives",
            Continuous::EventIndicators => "eventIndicators",
            Continuous::States => "x",
            Continuous::Nominals => "x_nominal",
        }
    }

    fn length(self, standard: Standard) -> &'static str {
        match (self, standard) {
            (Continuous::EventIndicators, Standard::Fmi2) => "ni",
            (_, Standard::Fmi2) => "nx",
            (Continuous::EventIndicators, Standard::Fmi3) => "nEventIndicators",
            (_, Standard::Fmi3) => "nContinuousStates",
        }
    }
}

/// Model exchange and directional derivatives. The model-exchange methods are called through
/// `api::with_me`, which has refused a co-simulation instance (with [`Instance::model_exchange`])
/// before the state machine is asked.
impl<M: Model> Instance<M> {
    /// Refuses a model exchange function in a co-simulation instance.
    pub fn model_exchange(&self, function: &str) -> Outcome {
        if self.model_exchange {
            Ok(())
        } else if crate::model::has_model_exchange::<M>() {
            let how = match self.standard {
                Standard::Fmi2 => "fmuType = fmi2CoSimulation",
                Standard::Fmi3 => "by fmi3InstantiateCoSimulation",
            };
            error(format!(
                "{function} is a Model Exchange function, and this instance was instantiated \
                 for Co-Simulation ({how})"
            ))
        } else {
            error(format!(
                "{} offers Co-Simulation only; {function} is a Model Exchange function",
                M::INFO.identifier
            ))
        }
    }

    pub fn enter_event_mode(&mut self) -> Outcome {
        self.state = State::EventMode;
        Ok(())
    }

    /// Handles the event at the current time; whether the continuous states changed.
    pub fn new_discrete_states(&mut self) -> bool {
        let t = self.time;
        self.in_context(|model, ctx| model.event_update(t, ctx))
    }

    pub fn enter_continuous_time_mode(&mut self) -> Outcome {
        self.state = State::ContinuousTimeMode;
        Ok(())
    }

    pub fn set_time(&mut self, t: f64) -> Outcome {
        if !t.is_finite() {
            return error(format!("time = {t}; it must be a finite number"));
        }
        self.time = t;
        Ok(())
    }

    pub fn set_continuous_states(&mut self, x: &[f64]) -> Outcome {
        let n = crate::model::state_count::<M>();
        if x.len() != n {
            return error(format!(
                "{} = {}, but {} has {n} continuous states",
                Continuous::States.length(self.standard),
                x.len(),
                M::INFO.identifier
            ));
        }
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return error(format!(
                "x[{i}] ({}) = {}; continuous states must be finite",
                self.state_name(i),
                x[i]
            ));
        }
        self.model.set_continuous_states(x);
        Ok(())
    }

    /// The name of continuous state `i`.
    fn state_name(&self, i: usize) -> &'static str {
        M::variables()
            .iter()
            .filter_map(|v| v.derivative_of)
            .nth(i)
            .unwrap_or("?")
    }

    pub fn get_continuous(&mut self, what: Continuous, out: &mut [f64]) -> Outcome {
        let n = match what {
            Continuous::EventIndicators => M::EVENT_INDICATORS,
            _ => crate::model::state_count::<M>(),
        };
        if out.len() != n {
            return error(format!(
                "{} = {}, but {} has {n} {}",
                what.length(self.standard),
                out.len(),
                M::INFO.identifier,
                if what == Continuous::EventIndicators {
                    "event indicators"
                } else {
                    "continuous states"
                }
            ));
        }
        match what {
            Continuous::Derivatives => self.model.derivatives(out),
            Continuous::EventIndicators => self.model.event_indicators(out),
            Continuous::States => self.model.continuous_states(out),
            Continuous::Nominals => {
                let states = M::variables().iter().filter_map(|v| v.derivative_of);
                for (o, name) in out.iter_mut().zip(states) {
                    *o = M::variables()
                        .iter()
                        .find(|v| v.name == name)
                        .and_then(|v| v.nominal)
                        .unwrap_or(1.0);
                }
            }
        }
        if let Some(i) = out.iter().position(|v| !v.is_finite()) {
            return error(format!(
                "{}: value {i} is {} at t = {} ({})",
                match self.standard {
                    Standard::Fmi2 => what.function(),
                    Standard::Fmi3 => what.function3(),
                },
                out[i],
                self.time,
                changed_parameters(&self.model)
            ));
        }
        Ok(())
    }

    pub fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Outcome {
        if !M::DIRECTIONAL_DERIVATIVE {
            return error(
                "directional derivatives are not provided (providesDirectionalDerivative = false)"
                    .to_string(),
            );
        }
        let index = |vr: u32, what: &str| -> Result<usize, Refusal> {
            self.real_index(vr).ok_or_else(|| {
                Refusal::Error(format!(
                    "{what} {vr}: no Real variable of {} has this value reference",
                    M::INFO.identifier
                ))
            })
        };
        let u = unknowns
            .iter()
            .map(|&vr| index(vr, "vUnknown_ref"))
            .collect::<Result<Vec<_>, _>>()?;
        let k = knowns
            .iter()
            .map(|&vr| index(vr, "vKnown_ref"))
            .collect::<Result<Vec<_>, _>>()?;
        if let Some(i) = seed.iter().position(|v| !v.is_finite()) {
            return error(format!("dvKnown[{i}] = {}; it must be finite", seed[i]));
        }
        self.model
            .directional_derivative(&u, &k, seed, out)
            .or_else(|e| error(e.0))
    }
}
