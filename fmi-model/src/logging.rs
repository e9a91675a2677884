//! The log categories every FMU of this layer declares, and which are on by default.

/// A log category: its name under `<LogCategories>` and what it carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Category {
    pub name: &'static str,
    pub description: &'static str,
    /// On when the importer instantiates with loggingOn = false: problems are reported even
    /// then, as the Reference FMUs do; fmi2SetDebugLogging can still turn them off.
    pub on_by_default: bool,
}

/// Events inside a step: stop contacts, zero crossings.
pub const EVENTS: usize = 0;
/// Warnings.
pub const WARNING: usize = 1;
/// Why a function returned fmi2Discard.
pub const DISCARD: usize = 2;
/// Why a function returned fmi2Error: bad arguments, illegal call sequence.
pub const ERROR: usize = 3;
/// Why a function returned fmi2Fatal.
pub const FATAL: usize = 4;
/// Every call of the FMI API, with its arguments.
pub const CALLS: usize = 5;

/// All categories, indexed by the constants above.
pub const CATEGORIES: [Category; 6] = [
    Category {
        name: "logEvents",
        description: "Events inside a step: stop contacts, zero crossings",
        on_by_default: false,
    },
    Category {
        name: "logStatusWarning",
        description: "Why a function returned fmi2Warning",
        on_by_default: true,
    },
    Category {
        name: "logStatusDiscard",
        description: "Why a function returned fmi2Discard",
        on_by_default: true,
    },
    Category {
        name: "logStatusError",
        description: "Why a function returned fmi2Error (bad argument, illegal call sequence)",
        on_by_default: true,
    },
    Category {
        name: "logStatusFatal",
        description: "Why a function returned fmi2Fatal",
        on_by_default: true,
    },
    Category {
        name: "logCalls",
        description: "Every call of the FMI API: its name, and for fmi2SetupExperiment, fmi2DoStep and fmi2Set*/fmi2Get* its arguments",
        on_by_default: false,
    },
];
