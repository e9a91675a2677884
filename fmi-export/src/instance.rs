//! One FMU instance: the model, the state machine, the importer's logger and the checked
//! access to variables. All state lives here, on the heap, one per fmi2Component.

use crate::logging::{self, CATEGORIES};
use crate::model::{Bounds, Causality, Model, Variability, Variable};
use crate::snapshot::Snapshot;
use crate::state::{Allowed, State};
use crate::status::Status;
use model_description::VariableType;

/// Where an instance's log lines go: the importer's logger through the C API, or a Rust
/// importer's own when the model is linked in-process.
pub trait Logger: Send {
    /// One message of `instance` with its status and category name.
    fn log(&self, instance: &str, status: Status, category: &str, message: &str);
}

/// Where an instance's messages go: its logger, with the categories that are on.
pub struct LogSink {
    name: String,
    logger: Box<dyn Logger>,
    pub(crate) categories_on: [bool; CATEGORIES.len()],
}

impl LogSink {
    /// Whether messages of `category` reach the importer.
    pub fn is_on(&self, category: usize) -> bool {
        self.categories_on[category]
    }

    /// Sends `message` to the importer's logger if `category` is on.
    pub fn log(&self, category: usize, status: Status, message: &str) {
        if self.categories_on[category] {
            self.logger
                .log(&self.name, status, CATEGORIES[category].name, message);
        }
    }
}

/// The FMI standard whose C API an instance serves: the names its messages give to functions
/// and states. The state machine is one: FMI 3.0's Step Mode is FMI 2.0's stepComplete, and
/// after an error both standards allow the same calls (FMI 2.0 names that state Error, FMI 3.0
/// Terminated).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Standard {
    Fmi2,
    Fmi3,
}

impl Standard {
    /// The C name of the function `name` ("FreeInstance" is fmi2FreeInstance or
    /// fmi3FreeInstance).
    pub fn function(self, name: &str) -> String {
        match self {
            Standard::Fmi2 => format!("fmi2{name}"),
            Standard::Fmi3 => format!("fmi3{name}"),
        }
    }

    /// The name the standard gives to `state`.
    pub fn state_name(self, state: State) -> &'static str {
        match (self, state) {
            (Standard::Fmi3, State::StepComplete) => "StepMode",
            (Standard::Fmi3, State::StepFailed) => "StepMode (after a discarded step)",
            (Standard::Fmi3, State::Error) => "Terminated (after an error)",
            (_, State::Instantiated) => "Instantiated",
            (_, State::InitializationMode) => "InitializationMode",
            (_, State::StepComplete) => "StepComplete",
            (_, State::StepFailed) => "StepFailed",
            (_, State::StepCanceled) => "StepCanceled",
            (_, State::Terminated) => "Terminated",
            (_, State::Error) => "Error",
            (_, State::Fatal) => "Fatal",
            (_, State::EventMode) => "EventMode",
            (_, State::ContinuousTimeMode) => "ContinuousTimeMode",
        }
    }
}

/// An FMU instance of model `M`.
pub struct Instance<M: Model> {
    pub(crate) sink: LogSink,
    /// The standard of the C API that made the instance.
    pub(crate) standard: Standard,
    pub(crate) state: State,
    pub(crate) time: f64,
    pub(crate) start_time: f64,
    pub(crate) stop_time: Option<f64>,
    pub(crate) tolerance: Option<f64>,
    pub(crate) last_successful_time: f64,
    /// The model asked to end the simulation (fmi2GetBooleanStatus(fmi2Terminated)).
    pub(crate) terminated: bool,
    pub(crate) model: M,
    /// Instantiated for model exchange (else co-simulation).
    pub(crate) model_exchange: bool,
    /// The FMU's resources folder, if the importer named one the model can read.
    pub(crate) resources: Option<std::path::PathBuf>,
    /// The FMU states this instance handed out and has not freed: an importer's state pointer
    /// is one of these or is refused, without being read.
    #[cfg_attr(not(feature = "c-api"), allow(dead_code))] // FMU states go by address: C only
    pub(crate) states: Vec<Box<Snapshot<M>>>,
    /// The variable of each value reference with the values it admits, one table per type
    /// (value references are per type): the lookup of every fmi2Get and fmi2Set.
    by_reference: [Vec<Option<Slot<M>>>; 3],
    /// FMI 3.0's value reference of `time` (the event indicators' follow it), found once: every
    /// fmi3GetFloat64 and fmi3SetFloat64 asks.
    pub(crate) time_value_reference: u32,
}

/// A variable of the lookup table, with its [`Bounds`] made once.
pub struct Slot<M: 'static> {
    pub variable: &'static Variable<M>,
    pub bounds: Bounds,
}

impl<M> Clone for Slot<M> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<M> Copy for Slot<M> {}

impl<M: Model> Instance<M> {
    /// A new instance in state Instantiated, with the model's start values.
    pub fn new(name: &str, logger: Box<dyn Logger>, logging_on: bool) -> Self {
        let mut by_reference: [Vec<Option<Slot<M>>>; 3] = Default::default();
        for v in M::variables() {
            let t = &mut by_reference[slot(v.kind()).expect("a table type")];
            let vr = v.value_reference as usize;
            if t.len() <= vr {
                t.resize(vr + 1, None);
            }
            t[vr] = Some(Slot {
                variable: v,
                bounds: Bounds::of(v),
            });
        }
        Instance {
            sink: LogSink {
                name: name.to_string(),
                logger,
                categories_on: CATEGORIES.map(|c| logging_on || c.on_by_default),
            },
            standard: Standard::Fmi2,
            state: State::Instantiated,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            tolerance: None,
            last_successful_time: 0.0,
            terminated: false,
            model: M::default(),
            model_exchange: false,
            resources: None,
            states: Vec::new(),
            by_reference,
            time_value_reference: fmi_model::time_value_reference::<M>(),
        }
    }

    /// Gives the model the FMU's resources folder (fmi2Instantiate's fmuResourceLocation), and
    /// sets the start values it carries ([`crate::start_values`]); why they cannot be set.
    pub fn set_resources(&mut self, folder: std::path::PathBuf) -> Result<(), String> {
        self.model.resources(&folder);
        self.resources = Some(folder);
        self.apply_start_values()
            .map_err(crate::calls::Refusal::message)
    }

    /// The instance name given to fmi2Instantiate.
    pub fn instance_name(&self) -> &str {
        &self.sink.name
    }

    /// The standard whose C API made the instance.
    pub fn standard(&self) -> Standard {
        self.standard
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.state
    }

    /// Sends `message` to the importer's logger if `category` is on.
    pub fn log(&self, category: usize, status: Status, message: &str) {
        self.sink.log(category, status, message)
    }

    /// Logs an error of `function`, moves to state Error, and returns fmi2Error.
    pub fn error(&mut self, function: &str, message: &str) -> Status {
        self.log(
            logging::ERROR,
            Status::Error,
            &format!("{function}: {message}"),
        );
        if self.state != State::Fatal {
            self.state = State::Error;
        }
        Status::Error
    }

    /// Checks that `function` may be called in the current state.
    #[inline]
    pub fn check_state(&mut self, function: &str, allowed: Allowed) -> Result<(), Status> {
        if allowed.contains(self.state) {
            Ok(())
        } else {
            Err(self.illegal_call(function, allowed))
        }
    }

    #[cold]
    fn illegal_call(&mut self, function: &str, allowed: Allowed) -> Status {
        let names = |s: State| self.standard.state_name(s);
        let states: Vec<&str> = allowed.states().into_iter().map(names).collect();
        let expected = if states.is_empty() {
            "never, since this FMU does not run steps asynchronously".to_string()
        } else {
            format!("only in {}", states.join(", "))
        };
        self.error(
            function,
            &format!(
                "illegal call sequence: called in state {}; allowed {expected}",
                names(self.state)
            ),
        )
    }

    /// Turns categories on or off (fmi2SetDebugLogging); all of them if `names` is empty.
    pub fn set_debug_logging(&mut self, on: bool, names: &[String]) -> Result<(), String> {
        let mut indices = Vec::new();
        for n in names {
            match CATEGORIES.iter().position(|c| c.name == n) {
                Some(i) => indices.push(i),
                None => {
                    let known: Vec<&str> = CATEGORIES.iter().map(|c| c.name).collect();
                    return Err(format!(
                        "unknown log category \"{n}\"; the categories are {}",
                        known.join(", ")
                    ));
                }
            }
        }
        if indices.is_empty() {
            self.sink.categories_on = [on; CATEGORIES.len()];
        }
        for i in indices {
            self.sink.categories_on[i] = on;
        }
        Ok(())
    }

    /// The table index of the Real variable with value reference `vr`.
    pub fn real_index(&self, vr: u32) -> Option<usize> {
        let v = self.variable(VariableType::Real, vr)?;
        // An element of the table: its index is its offset from the table's start.
        let offset = v as *const Variable<M> as usize - M::variables().as_ptr() as usize;
        Some(offset / std::mem::size_of::<Variable<M>>())
    }

    /// The variable of type `kind` with value reference `vr`.
    #[inline]
    pub fn variable(&self, kind: VariableType, vr: u32) -> Option<&'static Variable<M>> {
        Some(self.slot(kind, vr)?.variable)
    }

    /// The variable of type `kind` with value reference `vr`, with the values it admits.
    #[inline]
    pub fn slot(&self, kind: VariableType, vr: u32) -> Option<Slot<M>> {
        *self.by_reference[slot(kind)?].get(vr as usize)?
    }

    /// The variable for `vr`, or an error message that names the reference and the type.
    #[inline]
    pub fn lookup(&self, kind: VariableType, vr: u32) -> Result<&'static Variable<M>, String> {
        self.variable(kind, vr)
            .ok_or_else(|| self.unknown_reference(kind, vr))
    }

    #[cold]
    fn unknown_reference(&self, kind: VariableType, vr: u32) -> String {
        let element = match self.standard {
            Standard::Fmi2 => kind.element(),
            Standard::Fmi3 => model_description::fmi3_element(kind),
        };
        format!(
            "unknown value reference {vr}: no {element} variable of {} has it",
            M::INFO.identifier
        )
    }

    /// Whether `v` is an input that may be set now: the hot path of every fmi2Set call, an
    /// input between steps (co-simulation) or while the importer integrates (a continuous
    /// one, model exchange).
    #[inline(always)]
    pub fn input_settable_now(&self, v: &Variable<M>) -> bool {
        v.causality == Causality::Input
            && (self.state == State::StepComplete
                || (self.state == State::ContinuousTimeMode
                    && v.variability == Variability::Continuous))
    }

    /// Why `v` cannot be set in the current state, if it cannot.
    #[inline]
    pub fn not_settable(&self, v: &Variable<M>) -> Option<String> {
        if self.input_settable_now(v) {
            return None;
        }
        self.not_settable_slow(v)
    }

    fn not_settable_slow(&self, v: &Variable<M>) -> Option<String> {
        let allowed = match (v.causality, v.variability) {
            // Model exchange: a continuous input also while the importer integrates.
            (Causality::Input, Variability::Continuous) => matches!(
                self.state,
                State::Instantiated
                    | State::InitializationMode
                    | State::StepComplete
                    | State::EventMode
                    | State::ContinuousTimeMode
            ),
            (Causality::Input, _) | (Causality::Parameter, Variability::Tunable) => matches!(
                self.state,
                State::Instantiated
                    | State::InitializationMode
                    | State::StepComplete
                    | State::EventMode
            ),
            (Causality::Parameter, _) => {
                matches!(self.state, State::Instantiated | State::InitializationMode)
            }
            _ => {
                return Some(format!(
                    "\"{}\" is {} {} and cannot be set",
                    v.name,
                    article(v.causality.as_str()),
                    v.causality
                ))
            }
        };
        (!allowed).then(|| {
            let when = if v.causality == Causality::Input || v.variability == Variability::Tunable {
                match self.standard {
                    Standard::Fmi2 => "Instantiated, InitializationMode and StepComplete",
                    Standard::Fmi3 => "Instantiated, InitializationMode and StepMode",
                }
            } else {
                "Instantiated and InitializationMode"
            };
            format!(
                "\"{}\" ({} {}) can be set only in {when}, not in {}",
                v.name,
                v.variability,
                v.causality,
                self.standard.state_name(self.state)
            )
        })
    }
}

fn article(word: &str) -> &'static str {
    if word.starts_with(['a', 'e', 'i', 'o', 'u']) {
        "an"
    } else {
        "a"
    }
}

/// The value-reference table of a type; none for String, which no model of this layer has.
#[inline]
fn slot(kind: VariableType) -> Option<usize> {
    match kind {
        VariableType::Real => Some(0),
        VariableType::Integer => Some(1),
        VariableType::Boolean => Some(2),
        VariableType::String | VariableType::Enumeration => None,
    }
}
