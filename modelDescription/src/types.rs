//! The FMI 2.0 modelDescription.xml as plain Rust values.
//!
//! Only what FMI 2.0 defines is here; vendor annotations are skipped by the reader.

use std::fmt;
use std::str::FromStr;

/// The root element `fmiModelDescription`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModelDescription {
    pub fmi_version: String,
    pub model_name: String,
    pub guid: String,
    pub description: Option<String>,
    pub author: Option<String>,
    pub version: Option<String>,
    pub copyright: Option<String>,
    pub license: Option<String>,
    pub generation_tool: Option<String>,
    pub generation_date_and_time: Option<String>,
    pub variable_naming_convention: Option<String>,
    pub number_of_event_indicators: Option<u32>,
    pub model_exchange: Option<ModelExchange>,
    pub co_simulation: Option<CoSimulation>,
    pub unit_definitions: Vec<Unit>,
    pub type_definitions: Vec<SimpleType>,
    pub log_categories: Vec<LogCategory>,
    pub default_experiment: Option<DefaultExperiment>,
    pub model_variables: Vec<ScalarVariable>,
    pub model_structure: ModelStructure,
}

impl ModelDescription {
    /// The variable with this name, if any.
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.model_variables.iter().find(|v| v.name == name)
    }

    /// The 1-based index into ModelVariables of the variable with this name, as ModelStructure uses it.
    pub fn index_of(&self, name: &str) -> Option<u32> {
        self.model_variables
            .iter()
            .position(|v| v.name == name)
            .map(|i| i as u32 + 1)
    }
}

/// The `CoSimulation` element and its capability flags.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CoSimulation {
    pub model_identifier: String,
    pub needs_execution_tool: bool,
    pub can_handle_variable_communication_step_size: bool,
    pub can_interpolate_inputs: bool,
    pub max_output_derivative_order: u32,
    pub can_run_asynchronuously: bool,
    pub can_be_instantiated_only_once_per_process: bool,
    pub can_not_use_memory_management_functions: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivative: bool,
}

/// The `ModelExchange` element and its capability flags.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModelExchange {
    pub model_identifier: String,
    pub needs_execution_tool: bool,
    pub completed_integrator_step_not_needed: bool,
    pub can_be_instantiated_only_once_per_process: bool,
    pub can_not_use_memory_management_functions: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivative: bool,
}

/// A `Unit` of `UnitDefinitions`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Unit {
    pub name: String,
    pub base_unit: Option<BaseUnit>,
    pub display_units: Vec<DisplayUnit>,
}

/// The SI exponents of a unit, with `factor` and `offset` to the SI value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseUnit {
    pub kg: i32,
    pub m: i32,
    pub s: i32,
    pub a: i32,
    pub k: i32,
    pub mol: i32,
    pub cd: i32,
    pub rad: i32,
    pub factor: f64,
    pub offset: f64,
}

impl Default for BaseUnit {
    fn default() -> Self {
        BaseUnit {
            kg: 0,
            m: 0,
            s: 0,
            a: 0,
            k: 0,
            mol: 0,
            cd: 0,
            rad: 0,
            factor: 1.0,
            offset: 0.0,
        }
    }
}

/// A `DisplayUnit` of a unit.
#[derive(Debug, Clone, PartialEq)]
pub struct DisplayUnit {
    pub name: String,
    pub factor: f64,
    pub offset: f64,
}

/// A `SimpleType` of `TypeDefinitions`: defaults for the variables that declare it (FMI 2.0,
/// section 2.2.3; quantity, units, min, max and nominal apply to Real, min and max to Integer
/// and Enumeration).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SimpleType {
    pub name: String,
    pub description: Option<String>,
    pub kind: VariableType,
    pub quantity: Option<String>,
    pub unit: Option<String>,
    pub display_unit: Option<String>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub nominal: Option<f64>,
}

impl SimpleType {
    /// A type of `kind` with no defaults.
    pub fn new(name: &str, kind: VariableType) -> Self {
        SimpleType {
            name: name.into(),
            kind,
            ..Default::default()
        }
    }
}

/// A `Category` of `LogCategories`.
#[derive(Debug, Clone, PartialEq)]
pub struct LogCategory {
    pub name: String,
    pub description: Option<String>,
}

/// The `DefaultExperiment` element.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DefaultExperiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
    pub step_size: Option<f64>,
}

/// The five FMI 2.0 variable types.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum VariableType {
    #[default]
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
}

impl VariableType {
    /// The element name in modelDescription.xml.
    pub fn element(self) -> &'static str {
        match self {
            VariableType::Real => "Real",
            VariableType::Integer => "Integer",
            VariableType::Boolean => "Boolean",
            VariableType::String => "String",
            VariableType::Enumeration => "Enumeration",
        }
    }
}

/// A `ScalarVariable`.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalarVariable {
    pub name: String,
    pub value_reference: u32,
    pub description: Option<String>,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub can_handle_multiple_set_per_time_instant: Option<bool>,
    pub kind: VariableType,
    pub declared_type: Option<String>,
    pub quantity: Option<String>,
    pub unit: Option<String>,
    pub display_unit: Option<String>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub nominal: Option<f64>,
    /// The start value as written in the XML (a number, `true`/`false`, or a string).
    pub start: Option<String>,
    /// For a state derivative: the 1-based index of its state.
    pub derivative: Option<u32>,
    pub reinit: Option<bool>,
}

impl ScalarVariable {
    /// A variable with the attributes every variable has and no optional ones.
    pub fn new(
        name: &str,
        value_reference: u32,
        kind: VariableType,
        causality: Causality,
        variability: Variability,
    ) -> Self {
        ScalarVariable {
            name: name.to_string(),
            value_reference,
            description: None,
            causality,
            variability,
            initial: None,
            can_handle_multiple_set_per_time_instant: None,
            kind,
            declared_type: None,
            quantity: None,
            unit: None,
            display_unit: None,
            min: None,
            max: None,
            nominal: None,
            start: None,
            derivative: None,
            reinit: None,
        }
    }

    /// initial as given, or its default for the causality and variability.
    pub fn effective_initial(&self) -> Option<Initial> {
        self.initial.or_else(|| {
            allowed_initials(self.causality, self.variability).and_then(|(default, _)| default)
        })
    }

    /// Whether fmi2Set may give the variable a value before initialization (FMI 2.0, 3.2.3:
    /// inputs, and the variables that are not constant and have initial exact or approx, such
    /// as parameters and the start values of states).
    pub fn settable_before_initialization(&self) -> bool {
        self.variability != Variability::Constant
            && (self.causality == Causality::Input
                || matches!(
                    self.effective_initial(),
                    Some(Initial::Exact | Initial::Approx)
                ))
    }
}

macro_rules! xml_enum {
    ($(#[$doc:meta])* $name:ident { $($variant:ident = $text:literal),+ $(,)? }) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum $name { $($variant),+ }

        impl $name {
            /// Every value, in the order of the standard.
            pub const ALL: &'static [$name] = &[$($name::$variant),+];

            /// The attribute value in modelDescription.xml.
            pub fn as_str(self) -> &'static str {
                match self { $($name::$variant => $text),+ }
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.as_str())
            }
        }

        impl FromStr for $name {
            type Err = String;
            fn from_str(s: &str) -> Result<Self, String> {
                match s {
                    $($text => Ok($name::$variant),)+
                    _ => Err(format!(
                        "\"{}\" is not one of {}",
                        s,
                        [$($text),+].join(", ")
                    )),
                }
            }
        }
    };
}

xml_enum!(
    /// The `causality` attribute.
    Causality {
        Parameter = "parameter",
        CalculatedParameter = "calculatedParameter",
        Input = "input",
        Output = "output",
        Local = "local",
        Independent = "independent",
    }
);

xml_enum!(
    /// The `variability` attribute.
    Variability {
        Constant = "constant",
        Fixed = "fixed",
        Tunable = "tunable",
        Discrete = "discrete",
        Continuous = "continuous",
    }
);

xml_enum!(
    /// The `initial` attribute.
    Initial {
        Exact = "exact",
        Approx = "approx",
        Calculated = "calculated",
    }
);

xml_enum!(
    /// An entry of `dependenciesKind`.
    DependencyKind {
        Dependent = "dependent",
        Constant = "constant",
        Fixed = "fixed",
        Tunable = "tunable",
        Discrete = "discrete",
    }
);

/// `ModelStructure`: outputs, state derivatives and initial unknowns with their dependencies.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModelStructure {
    pub outputs: Vec<Unknown>,
    pub derivatives: Vec<Unknown>,
    pub initial_unknowns: Vec<Unknown>,
    /// FMI 3.0's `<EventIndicator>`s (FMI 2.0 only counts them, in numberOfEventIndicators).
    pub event_indicators: Vec<Unknown>,
}

/// An `Unknown` of ModelStructure. `dependencies: None` means "depends on everything";
/// `Some(vec![])` means "depends on no input or state-independent variable".
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Unknown {
    /// 1-based index into ModelVariables.
    pub index: u32,
    pub dependencies: Option<Vec<u32>>,
    pub dependencies_kind: Option<Vec<DependencyKind>>,
}

/// The default `initial` of a (causality, variability) pair, and the allowed ones, as in
/// table "Combinations of causality and variability" of FMI 2.0.
/// Returns `None` for a combination the standard forbids.
pub fn allowed_initials(
    causality: Causality,
    variability: Variability,
) -> Option<(Option<Initial>, &'static [Initial])> {
    use Causality as C;
    use Initial::*;
    use Variability as V;
    match (causality, variability) {
        (C::Parameter, V::Fixed | V::Tunable) => Some((Some(Exact), &[Exact])),
        (C::CalculatedParameter, V::Fixed | V::Tunable) => {
            Some((Some(Calculated), &[Approx, Calculated]))
        }
        (C::Input, V::Discrete | V::Continuous) => Some((None, &[])),
        (C::Output, V::Constant) => Some((Some(Exact), &[Exact])),
        (C::Output, V::Discrete | V::Continuous) => {
            Some((Some(Calculated), &[Exact, Approx, Calculated]))
        }
        (C::Local, V::Constant) => Some((Some(Exact), &[Exact])),
        (C::Local, V::Fixed | V::Tunable) => Some((Some(Calculated), &[Approx, Calculated])),
        (C::Local, V::Discrete | V::Continuous) => {
            Some((Some(Calculated), &[Exact, Approx, Calculated]))
        }
        (C::Independent, V::Continuous) => Some((None, &[])),
        _ => None,
    }
}
