//! The co-simulation state machine of FMI 2.0 (section 4.2.4) and which function each state
//! allows. Steps are synchronous, so "step in progress" never occurs.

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
}

impl State {
    /// All states, for tests and for decoding serialized FMU states.
    pub const ALL: [State; 8] = [
        State::Instantiated,
        State::InitializationMode,
        State::StepComplete,
        State::StepFailed,
        State::StepCanceled,
        State::Terminated,
        State::Error,
        State::Fatal,
    ];

    /// The state with this bit, if any.
    pub fn from_bits(bits: u8) -> Option<State> {
        State::ALL.into_iter().find(|s| *s as u8 == bits)
    }
}

const INST: u8 = State::Instantiated as u8;
const INIT: u8 = State::InitializationMode as u8;
const DONE: u8 = State::StepComplete as u8;
const FAILED: u8 = State::StepFailed as u8;
const CANCELED: u8 = State::StepCanceled as u8;
const TERM: u8 = State::Terminated as u8;
const ERR: u8 = State::Error as u8;
const FATAL: u8 = State::Fatal as u8;

/// Where a function may be called: a set of states.
#[derive(Debug, Clone, Copy)]
pub struct Allowed(u8);

impl Allowed {
    /// Whether `state` is in the set.
    pub fn contains(self, state: State) -> bool {
        self.0 & state as u8 != 0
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
pub const ANY_BUT_FATAL: Allowed = Allowed(INST | INIT | DONE | FAILED | CANCELED | TERM | ERR);
pub const SET_DEBUG_LOGGING: Allowed = ANY_BUT_FATAL;
pub const SETUP_EXPERIMENT: Allowed = Allowed(INST);
pub const ENTER_INITIALIZATION_MODE: Allowed = Allowed(INST);
pub const EXIT_INITIALIZATION_MODE: Allowed = Allowed(INIT);
pub const TERMINATE: Allowed = Allowed(DONE | FAILED);
pub const RESET: Allowed = ANY_BUT_FATAL;
pub const GET_VALUES: Allowed = Allowed(INIT | DONE | FAILED | CANCELED | TERM | ERR);
pub const SET_VALUES: Allowed = Allowed(INST | INIT | DONE);
pub const FMU_STATE: Allowed = ANY_BUT_FATAL;
/// Freeing an FMU state frees memory only, so it is allowed wherever a state can exist.
pub const FREE_FMU_STATE: Allowed = Allowed(ANY_BUT_FATAL.0 | FATAL);
pub const DIRECTIONAL_DERIVATIVE: Allowed = Allowed(INIT | DONE | FAILED | CANCELED | TERM | ERR);
pub const SET_INPUT_DERIVATIVES: Allowed = Allowed(INST | INIT | DONE);
pub const GET_OUTPUT_DERIVATIVES: Allowed = Allowed(DONE | FAILED | CANCELED | TERM | ERR);
pub const DO_STEP: Allowed = Allowed(DONE);
/// Only while an asynchronous step runs, which never happens here.
pub const CANCEL_STEP: Allowed = Allowed(0);
pub const GET_STATUS: Allowed = Allowed(DONE | FAILED | TERM);
