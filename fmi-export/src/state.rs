//! The state machines of FMI 2.0, co-simulation (section 4.2.4) and model exchange (section
//! 3.2.3), and which function each state allows. An instance is of one interface and only
//! reaches that interface's states, so one table serves both. Steps are synchronous, so "step
//! in progress" never occurs.

/// The state of an instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    Instantiated = 1,
    InitializationMode = 2,
    StepComplete = 4,
    StepFailed = 8,
    StepCanceled = 16,
    Terminated = 32,
    Error = 64,
    Fatal = 128,
    /// Model exchange: between fmi2ExitInitializationMode or fmi2EnterEventMode and
    /// fmi2EnterContinuousTimeMode.
    EventMode = 256,
    /// Model exchange: while the importer integrates.
    ContinuousTimeMode = 512,
}

impl State {
    /// All states, for tests and for decoding serialized FMU states.
    pub const ALL: [State; 10] = [
        State::Instantiated,
        State::InitializationMode,
        State::StepComplete,
        State::StepFailed,
        State::StepCanceled,
        State::Terminated,
        State::Error,
        State::Fatal,
        State::EventMode,
        State::ContinuousTimeMode,
    ];

    /// The position of the state in [`State::ALL`] (its byte in serialized FMU states).
    pub fn index(self) -> u8 {
        State::ALL.iter().position(|s| *s == self).expect("in ALL") as u8
    }

    /// The state at this position of [`State::ALL`], if any.
    pub fn from_index(i: u8) -> Option<State> {
        State::ALL.get(i as usize).copied()
    }
}

const INST: u16 = State::Instantiated as u16;
const INIT: u16 = State::InitializationMode as u16;
const DONE: u16 = State::StepComplete as u16;
const FAILED: u16 = State::StepFailed as u16;
const CANCELED: u16 = State::StepCanceled as u16;
const TERM: u16 = State::Terminated as u16;
const ERR: u16 = State::Error as u16;
const FATAL: u16 = State::Fatal as u16;
const EVENT: u16 = State::EventMode as u16;
const CONT: u16 = State::ContinuousTimeMode as u16;

/// Where a function may be called: a set of states.
#[derive(Debug, Clone, Copy)]
pub struct Allowed(u16);

impl Allowed {
    /// The set of `states`.
    pub const fn of(states: &[State]) -> Allowed {
        let mut bits = 0;
        let mut i = 0;
        while i < states.len() {
            bits |= states[i] as u16;
            i += 1;
        }
        Allowed(bits)
    }

    /// Whether `state` is in the set.
    pub fn contains(self, state: State) -> bool {
        self.0 & state as u16 != 0
    }

    /// The states of the set, for messages.
    pub fn states(self) -> Vec<State> {
        State::ALL
            .into_iter()
            .filter(|s| self.contains(*s))
            .collect()
    }
}

/// Every state but Fatal and the synchronous-only "in progress": what FreeInstance, Reset and
/// the FMU-state functions accept.
pub const ANY_BUT_FATAL: Allowed =
    Allowed(INST | INIT | DONE | FAILED | CANCELED | TERM | ERR | EVENT | CONT);
pub const SET_DEBUG_LOGGING: Allowed = ANY_BUT_FATAL;
pub const SETUP_EXPERIMENT: Allowed = Allowed(INST);
pub const ENTER_INITIALIZATION_MODE: Allowed = Allowed(INST);
pub const EXIT_INITIALIZATION_MODE: Allowed = Allowed(INIT);
pub const TERMINATE: Allowed = Allowed(DONE | FAILED | EVENT | CONT);
pub const RESET: Allowed = ANY_BUT_FATAL;
pub const GET_VALUES: Allowed =
    Allowed(INIT | DONE | FAILED | CANCELED | TERM | ERR | EVENT | CONT);
/// The variables' own rules narrow this (instance.rs): in continuous-time mode only
/// continuous Real inputs.
pub const SET_VALUES: Allowed = Allowed(INST | INIT | DONE | EVENT | CONT);
pub const FMU_STATE: Allowed = ANY_BUT_FATAL;
/// Freeing an FMU state frees memory only, so it is allowed wherever a state can exist.
pub const FREE_FMU_STATE: Allowed = Allowed(ANY_BUT_FATAL.0 | FATAL);
pub const DIRECTIONAL_DERIVATIVE: Allowed =
    Allowed(INIT | DONE | FAILED | CANCELED | TERM | ERR | EVENT | CONT);
pub const SET_INPUT_DERIVATIVES: Allowed = Allowed(INST | INIT | DONE);
pub const GET_OUTPUT_DERIVATIVES: Allowed = Allowed(DONE | FAILED | CANCELED | TERM | ERR);
pub const DO_STEP: Allowed = Allowed(DONE);
/// Only while an asynchronous step runs, which never happens here.
pub const CANCEL_STEP: Allowed = Allowed(0);
pub const GET_STATUS: Allowed = Allowed(DONE | FAILED | TERM);
// Model exchange.
pub const ENTER_EVENT_MODE: Allowed = Allowed(EVENT | CONT);
pub const NEW_DISCRETE_STATES: Allowed = Allowed(EVENT);
pub const ENTER_CONTINUOUS_TIME_MODE: Allowed = Allowed(EVENT);
pub const COMPLETED_INTEGRATOR_STEP: Allowed = Allowed(CONT);
pub const SET_TIME: Allowed = Allowed(EVENT | CONT);
pub const SET_CONTINUOUS_STATES: Allowed = Allowed(CONT);
/// fmi2GetDerivatives, fmi2GetEventIndicators, fmi2GetContinuousStates.
pub const GET_CONTINUOUS: Allowed = Allowed(INIT | EVENT | CONT | TERM | ERR);
pub const GET_NOMINALS: Allowed = Allowed(INST | INIT | EVENT | CONT | TERM | ERR);
