//! The FMI 3.0 functions as safe methods of the instance, over the same work as FMI 2.0's
//! ([`crate::calls`]): the call-sequence check, the log line, the refusal and the panic guard
//! of [`Instance::call`], with FMI 3.0's names and its differences: the experiment comes with
//! fmi3EnterInitializationMode, value functions take `nValues`, the independent variable
//! `time` and the event indicators have value references, and there is an adjoint derivative.
//! Model Exchange is FMI 2.0's state machine under FMI 3.0's names (fmi3UpdateDiscreteStates
//! for fmi2NewDiscreteStates).

use crate::calls::{error, Continuous, Outcome, Refusal};
use crate::functions::null;
use crate::instance::Instance;
use crate::model::Model;
use crate::state::{self, Allowed, State};
use crate::status::Status;
use crate::values::{Float64, FmiType};

/// The FMI 3.0 call sequence where it differs from FMI 2.0's (section 2.3 of the standard):
/// the start values may be read in state Instantiated.
pub const GET_VALUES: Allowed = Allowed::of(&[
    State::Instantiated,
    State::InitializationMode,
    State::StepComplete,
    State::StepFailed,
    State::StepCanceled,
    State::Terminated,
    State::Error,
    State::EventMode,
    State::ContinuousTimeMode,
]);

/// What fmi3DoStep reports besides its status.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepReport {
    pub event_handling_needed: bool,
    pub terminate_simulation: bool,
    pub early_return: bool,
    pub last_successful_time: f64,
}

impl<M: Model> Instance<M> {
    /// The value reference of the independent variable `time` (FMI 3.0 only).
    pub fn time_value_reference(&self) -> u32 {
        self.time_value_reference
    }

    /// fmi3EnterInitializationMode: fmi2SetupExperiment's arguments, then the mode.
    pub fn fmi3_enter_initialization_mode(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Status {
        let args = || {
            format!(
                "toleranceDefined = {}, tolerance = {}, startTime = {start_time}, \
                 stopTimeDefined = {}, stopTime = {}",
                tolerance.is_some(),
                tolerance.unwrap_or(0.0),
                stop_time.is_some(),
                stop_time.unwrap_or(0.0)
            )
        };
        self.call(
            "fmi3EnterInitializationMode",
            state::ENTER_INITIALIZATION_MODE,
            args,
            |i| {
                i.setup_experiment(tolerance, start_time, stop_time)?;
                i.enter_initialization_mode()
            },
        )
    }

    pub fn fmi3_exit_initialization_mode(&mut self) -> Status {
        self.call_plain(
            "fmi3ExitInitializationMode",
            state::EXIT_INITIALIZATION_MODE,
            Instance::exit_initialization_mode,
        )
    }

    pub fn fmi3_terminate(&mut self) -> Status {
        self.call_plain("fmi3Terminate", state::TERMINATE, Instance::terminate)
    }

    pub fn fmi3_reset(&mut self) -> Status {
        self.call_plain("fmi3Reset", state::RESET, Instance::reset)
    }

    /// fmi3DoStep. The instance has no event mode (hasEventMode = false): the plant's stops
    /// are located by its own integrator within the step, so eventHandlingNeeded and
    /// earlyReturn are always false; terminateSimulation is true once the model has asked to
    /// end the simulation.
    #[inline]
    pub fn fmi3_do_step(&mut self, t: f64, h: f64, report: Option<&mut StepReport>) -> Status {
        let args = || format!("currentCommunicationPoint = {t}, communicationStepSize = {h}");
        let mut done = StepReport::default();
        let status = self.call("fmi3DoStep", state::DO_STEP, args, |i| {
            if report.is_none() {
                return Err(null(
                    "eventHandlingNeeded, terminateSimulation, earlyReturn or lastSuccessfulTime",
                ));
            }
            let outcome = i.do_step(t, h);
            done.terminate_simulation = i.terminated;
            done.last_successful_time = i.last_successful_time;
            outcome
        });
        if let Some(r) = report {
            *r = done;
        }
        status
    }

    /// fmi3Get{Int32, Boolean}: `nValues` must equal `nValueReferences` (the variables are
    /// scalars).
    #[inline]
    pub fn fmi3_get<T: FmiType>(
        &mut self,
        vrs: Option<&[u32]>,
        out: Option<&mut [T::C]>,
    ) -> Status {
        self.fmi3_get_with::<T>(vrs, out, |_, _| None)
    }

    /// fmi3GetFloat64, which may also name `time` and the event indicators.
    #[inline]
    pub fn fmi3_get_float64(&mut self, vrs: Option<&[u32]>, out: Option<&mut [f64]>) -> Status {
        let time = self.time_value_reference();
        // The event indicators, computed once per call when one is asked for.
        let mut z: Option<Vec<f64>> = None;
        self.fmi3_get_with::<Float64>(vrs, out, move |i, vr| {
            if vr == time {
                return Some(i.time);
            }
            let k = indicator::<M>(time, vr)?;
            let z = z.get_or_insert_with(|| {
                let mut z = vec![0.0; M::EVENT_INDICATORS];
                i.model.event_indicators(&mut z);
                z
            });
            Some(z[k])
        })
    }

    /// A value function whose `special` value references are answered by the layer.
    #[inline]
    fn fmi3_get_with<T: FmiType>(
        &mut self,
        vrs: Option<&[u32]>,
        out: Option<&mut [T::C]>,
        mut special: impl FnMut(&Instance<M>, u32) -> Option<T::C>,
    ) -> Status {
        let args = || format!("valueReferences = {:?}", vrs.unwrap_or(&[]));
        self.call(T::GET, GET_VALUES, args, |i| {
            let vrs = vrs.ok_or_else(|| null("valueReferences[]"))?;
            let out = out.ok_or_else(|| null("values[]"))?;
            same_length(vrs, out.len())?;
            let layer = T::TYPE == Float64::TYPE && vrs.iter().any(|&vr| i.is_layers(vr));
            if !layer {
                return i.get_values::<T>(vrs, out);
            }
            for (&vr, value) in vrs.iter().zip(out.iter_mut()) {
                match special(i, vr) {
                    Some(x) => *value = x,
                    None => i.get_values::<T>(&[vr], std::slice::from_mut(value))?,
                }
            }
            Ok(())
        })
    }

    /// fmi3Set{Float64, Int32, Boolean}: as fmi2Set, with `nValues`; `time` cannot be set.
    #[inline]
    pub fn fmi3_set<T: FmiType>(&mut self, vrs: Option<&[u32]>, values: Option<&[T::C]>) -> Status {
        let args = || {
            format!(
                "valueReferences = {:?}, values = {:?}",
                vrs.unwrap_or(&[]),
                values.unwrap_or(&[])
            )
        };
        self.call(T::SET, state::SET_VALUES, args, |i| {
            let vrs = vrs.ok_or_else(|| null("valueReferences[]"))?;
            let values = values.ok_or_else(|| null("values[]"))?;
            same_length(vrs, values.len())?;
            let time = i.time_value_reference();
            if T::TYPE == Float64::TYPE && vrs.contains(&time) {
                return error(format!(
                    "value reference {time} is time, the independent variable, which cannot \
                     be set (fmi3DoStep advances it)"
                ));
            }
            if let Some(vr) = vrs.iter().find(|&&vr| indicator::<M>(time, vr).is_some()) {
                return error(format!(
                    "value reference {vr} is {}, an event indicator, computed from the states \
                     and inputs, which cannot be set",
                    fmi_model::event_indicator::<M>((vr - time - 1) as usize).1
                ));
            }
            i.set_values::<T>(vrs, values)
        })
    }

    /// fmi3GetDirectionalDerivative: sensitivity = J seed, for J = d unknowns / d knowns.
    pub fn fmi3_directional_derivative(
        &mut self,
        unknowns: Option<&[u32]>,
        knowns: Option<&[u32]>,
        seed: Option<&[f64]>,
        sensitivity: Option<&mut [f64]>,
    ) -> Status {
        self.call_plain(
            "fmi3GetDirectionalDerivative",
            state::DIRECTIONAL_DERIVATIVE,
            |i| {
                let (u, k) = references(unknowns, knowns)?;
                let seed = seed.ok_or_else(|| null("seed[]"))?;
                let out = sensitivity.ok_or_else(|| null("sensitivity[]"))?;
                lengths("nSeed", seed.len(), "nKnowns", k.len())?;
                lengths("nSensitivity", out.len(), "nUnknowns", u.len())?;
                i.directional_derivative(u, k, seed, out)
            },
        )
    }

    /// fmi3GetAdjointDerivative: sensitivity = J^T seed, column by column of J^T from
    /// directional derivatives with unit seeds, so exactly as exact as those.
    pub fn fmi3_adjoint_derivative(
        &mut self,
        unknowns: Option<&[u32]>,
        knowns: Option<&[u32]>,
        seed: Option<&[f64]>,
        sensitivity: Option<&mut [f64]>,
    ) -> Status {
        self.call_plain(
            "fmi3GetAdjointDerivative",
            state::DIRECTIONAL_DERIVATIVE,
            |i| {
                let (u, k) = references(unknowns, knowns)?;
                let seed = seed.ok_or_else(|| null("seed[]"))?;
                let out = sensitivity.ok_or_else(|| null("sensitivity[]"))?;
                lengths("nSeed", seed.len(), "nUnknowns", u.len())?;
                lengths("nSensitivity", out.len(), "nKnowns", k.len())?;
                if let Some(j) = seed.iter().position(|v| !v.is_finite()) {
                    return error(format!("seed[{j}] = {}; it must be finite", seed[j]));
                }
                let mut column = vec![0.0; u.len()];
                for (known, sens) in k.iter().zip(out.iter_mut()) {
                    i.directional_derivative(u, std::slice::from_ref(known), &[1.0], &mut column)?;
                    *sens = column.iter().zip(seed).map(|(d, s)| d * s).sum();
                }
                Ok(())
            },
        )
    }

    /// A function this FMU does not offer in FMI 3.0 (Model Exchange, Scheduled Execution,
    /// event mode, clocks, configuration mode, ...): fmi3Error with why, in any state but
    /// Fatal.
    pub fn fmi3_not_offered(&mut self, function: &str, why: &str) -> Status {
        let why = why.to_string();
        self.call_plain(function, state::ANY_BUT_FATAL, |_| Err(Refusal::Error(why)))
    }
}

/// The event indicator that value reference `vr` names (they follow `time`'s).
fn indicator<M: Model>(time: u32, vr: u32) -> Option<usize> {
    let k = vr.checked_sub(time)?.checked_sub(1)? as usize;
    (k < M::EVENT_INDICATORS && crate::model::has_model_exchange::<M>()).then_some(k)
}

/// What fmi3UpdateDiscreteStates reports.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DiscreteStates {
    pub discrete_states_need_update: bool,
    pub terminate_simulation: bool,
    pub nominals_of_continuous_states_changed: bool,
    pub values_of_continuous_states_changed: bool,
    pub next_event_time_defined: bool,
    pub next_event_time: f64,
}

/// Model Exchange: FMI 2.0's work and state machine under FMI 3.0's names. A Co-Simulation
/// instance (or a model without states) is told that first, then the state machine is asked.
impl<M: Model> Instance<M> {
    /// Whether the layer answers for `vr` (time, an event indicator) rather than the table.
    fn is_layers(&self, vr: u32) -> bool {
        let time = self.time_value_reference();
        vr == time || indicator::<M>(time, vr).is_some()
    }

    fn fmi3_me(
        &mut self,
        function: &'static str,
        allowed: Allowed,
        args: impl FnOnce() -> String,
        body: impl FnOnce(&mut Instance<M>) -> Outcome,
    ) -> Status {
        let mut state_status = None;
        let status = self.call(function, state::ANY_BUT_FATAL, args, |i| {
            i.model_exchange(function)?;
            if let Err(s) = i.check_state(function, allowed) {
                state_status = Some(s);
                return Ok(());
            }
            body(i)
        });
        state_status.unwrap_or(status)
    }

    /// fmi3EnterEventMode: Model Exchange's; a Co-Simulation instance has no event mode.
    pub fn fmi3_enter_event_mode(&mut self) -> Status {
        if !self.model_exchange {
            let why = format!(
                "{} has no event mode in Co-Simulation (hasEventMode = false): its stops are \
                 located within each step",
                M::INFO.identifier
            );
            return self.fmi3_not_offered("fmi3EnterEventMode", &why);
        }
        self.fmi3_me(
            "fmi3EnterEventMode",
            state::ENTER_EVENT_MODE,
            String::new,
            Instance::enter_event_mode,
        )
    }

    /// fmi3UpdateDiscreteStates: the event at the current time handled; whether it moved the
    /// continuous states. Nothing else is ever asked for (no time events, no discrete states
    /// that need another pass).
    pub fn fmi3_update_discrete_states(&mut self, report: Option<&mut DiscreteStates>) -> Status {
        if !self.model_exchange {
            let why = format!(
                "{} has no event mode in Co-Simulation (hasEventMode = false)",
                M::INFO.identifier
            );
            return self.fmi3_not_offered("fmi3UpdateDiscreteStates", &why);
        }
        self.fmi3_me(
            "fmi3UpdateDiscreteStates",
            state::NEW_DISCRETE_STATES,
            String::new,
            |i| {
                let report = report.ok_or_else(|| null("an output argument"))?;
                *report = DiscreteStates {
                    values_of_continuous_states_changed: i.new_discrete_states(),
                    ..DiscreteStates::default()
                };
                Ok(())
            },
        )
    }

    pub fn fmi3_enter_continuous_time_mode(&mut self) -> Status {
        self.fmi3_me(
            "fmi3EnterContinuousTimeMode",
            state::ENTER_CONTINUOUS_TIME_MODE,
            String::new,
            Instance::enter_continuous_time_mode,
        )
    }

    /// fmi3CompletedIntegratorStep: never asks for an event or the end (the event indicators
    /// say where events are).
    pub fn fmi3_completed_integrator_step(
        &mut self,
        flags: Option<(&mut bool, &mut bool)>,
    ) -> Status {
        self.fmi3_me(
            "fmi3CompletedIntegratorStep",
            state::COMPLETED_INTEGRATOR_STEP,
            String::new,
            |_| {
                let (enter_event_mode, terminate) =
                    flags.ok_or_else(|| null("enterEventMode or terminateSimulation"))?;
                *enter_event_mode = false;
                *terminate = false;
                Ok(())
            },
        )
    }

    pub fn fmi3_set_time(&mut self, t: f64) -> Status {
        self.fmi3_me(
            "fmi3SetTime",
            state::SET_TIME,
            || format!("time = {t}"),
            |i| i.set_time(t),
        )
    }

    pub fn fmi3_set_continuous_states(&mut self, x: Option<&[f64]>) -> Status {
        self.fmi3_me(
            "fmi3SetContinuousStates",
            state::SET_CONTINUOUS_STATES,
            String::new,
            |i| i.set_continuous_states(x.ok_or_else(|| null("continuousStates[]"))?),
        )
    }

    /// fmi3GetContinuousStateDerivatives, fmi3GetEventIndicators, fmi3GetContinuousStates and
    /// fmi3GetNominalsOfContinuousStates.
    pub fn fmi3_get_continuous(&mut self, what: Continuous, out: Option<&mut [f64]>) -> Status {
        let allowed = if what == Continuous::Nominals {
            state::GET_NOMINALS
        } else {
            state::GET_CONTINUOUS
        };
        self.fmi3_me(what.function3(), allowed, String::new, |i| {
            i.get_continuous(what, out.ok_or_else(|| null(what.argument()))?)
        })
    }

    /// fmi3GetNumberOfContinuousStates (`states`) and fmi3GetNumberOfEventIndicators.
    pub fn fmi3_get_number_of(&mut self, states: bool, n: Option<&mut usize>) -> Status {
        let function = if states {
            "fmi3GetNumberOfContinuousStates"
        } else {
            "fmi3GetNumberOfEventIndicators"
        };
        self.fmi3_me(function, state::ANY_BUT_FATAL, String::new, |_| {
            *n.ok_or_else(|| null("the count"))? = if states {
                crate::model::state_count::<M>()
            } else {
                M::EVENT_INDICATORS
            };
            Ok(())
        })
    }
}

fn references<'a>(
    unknowns: Option<&'a [u32]>,
    knowns: Option<&'a [u32]>,
) -> Result<(&'a [u32], &'a [u32]), Refusal> {
    Ok((
        unknowns.ok_or_else(|| null("unknowns[]"))?,
        knowns.ok_or_else(|| null("knowns[]"))?,
    ))
}

fn lengths(what: &str, n: usize, of: &str, m: usize) -> Outcome {
    if n == m {
        Ok(())
    } else {
        error(format!("{what} = {n}; it must equal {of} = {m}"))
    }
}

/// FMI 3.0 value functions give `nValues` beside `nValueReferences`; scalars need them equal.
fn same_length(vrs: &[u32], n_values: usize) -> Outcome {
    lengths(
        "nValues",
        n_values,
        "nValueReferences (every variable is a scalar)",
        vrs.len(),
    )
}
