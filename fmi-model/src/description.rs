//! modelDescription.xml and the GUID, both derived from a model's variable table.

use crate::logging::CATEGORIES;
use crate::model::{has_model_exchange, Access, Dependencies, Model, Variable};
use model_description::*;
use std::collections::BTreeSet;

/// The start value of `v` as the XML writes it, read from the model's `Default`.
fn start_text<M: Model>(v: &Variable<M>, m: &M) -> String {
    match v.access {
        Access::Real { get, .. } => format_f64(get(m)),
        Access::Integer { get, .. } => get(m).to_string(),
        Access::Boolean { get, .. } => get(m).to_string(),
    }
}

/// What the XML says of `v`, but its start value.
fn scalar_variable<M>(v: &Variable<M>) -> ScalarVariable {
    let mut sv = ScalarVariable::new(
        v.name,
        v.value_reference,
        v.kind(),
        v.causality,
        v.variability,
    );
    sv.description = (!v.description.is_empty()).then(|| v.description.to_string());
    sv.initial = v.initial;
    sv.unit = (!v.unit.is_empty()).then(|| v.unit.to_string());
    sv.min = v.min;
    sv.max = v.max;
    sv.nominal = v.nominal;
    sv
}

/// Whether the XML carries a start value for `sv` (inputs and initial exact/approx).
fn has_start(sv: &ScalarVariable) -> bool {
    sv.causality == Causality::Input
        || matches!(
            sv.effective_initial(),
            Some(Initial::Exact | Initial::Approx)
        )
}

/// The start value of `v` as the XML and the documentation write it, if it has one.
pub(crate) fn start_value<M: Model>(v: &Variable<M>, m: &M) -> Option<String> {
    has_start(&scalar_variable(v)).then(|| start_text(v, m))
}

/// The GUID of the model: a name-based UUID (v5) of everything the XML says of its variables,
/// so that the binary and modelDescription.xml agree by construction and any change to the
/// table gives a new GUID.
pub fn guid<M: Model>() -> String {
    let m = M::default();
    let mut text = format!("{}|{}", M::INFO.identifier, M::INFO.version);
    for v in M::variables() {
        text.push_str(&format!(
            "|{};{};{:?};{};{};{:?};{};{:?};{:?};{};{:?};{:?};{:?}",
            v.name,
            v.value_reference,
            v.kind(),
            v.causality,
            v.variability,
            v.initial,
            v.unit,
            v.min,
            v.max,
            v.min_exclusive,
            start_value(v, &m),
            v.derivative_of,
            v.nominal
        ));
    }
    format!(
        "{{{}}}",
        uuid::Uuid::new_v5(&uuid::Uuid::NAMESPACE_OID, text.as_bytes())
    )
}

/// The 1-based index of each variable by name.
fn index_of<M>(vars: &[Variable<M>], name: &str) -> Result<u32, String> {
    vars.iter()
        .position(|v| v.name == name)
        .map(|i| i as u32 + 1)
        .ok_or_else(|| {
            format!("ModelStructure names \"{name}\", which is not in the variable table")
        })
}

/// modelDescription for the model. An error if the table names an unknown unit or dependency.
pub fn model_description<M: Model>(
    generation_date_and_time: &str,
) -> Result<ModelDescription, String> {
    let info = &M::INFO;
    let m = M::default();
    let vars = M::variables();
    let mut units = BTreeSet::new();
    let mut model_variables = Vec::new();
    let mut outputs = Vec::new();
    let mut derivatives = Vec::new();
    let mut initial_unknowns = Vec::new();
    let dependencies_of = |v: &Variable<M>| -> Result<Option<Vec<u32>>, String> {
        Ok(match v.dependencies {
            Dependencies::None => None,
            Dependencies::StatesOnly => Some(vec![]),
            Dependencies::Inputs(names) => Some(
                names
                    .iter()
                    .map(|n| index_of(vars, n))
                    .collect::<Result<Vec<_>, _>>()?,
            ),
        })
    };
    for (i, v) in vars.iter().enumerate() {
        let mut sv = scalar_variable(v);
        if let Some(state) = v.derivative_of {
            sv.derivative = Some(index_of(vars, state)?);
        }
        if !v.unit.is_empty() {
            units.insert(v.unit);
        }
        sv.start = start_value(v, &m);
        let initial = sv.effective_initial();
        model_variables.push(sv);
        let index = i as u32 + 1;
        if v.causality == Causality::Output {
            outputs.push(Unknown {
                index,
                dependencies: dependencies_of(v)?,
                dependencies_kind: None,
            });
        }
        if v.derivative_of.is_some() {
            derivatives.push(Unknown {
                index,
                dependencies: dependencies_of(v)?,
                dependencies_kind: None,
            });
        }
        let is_state = vars.iter().any(|d| d.derivative_of == Some(v.name));
        if v.causality == Causality::CalculatedParameter
            || v.derivative_of.is_some()
            || ((v.causality == Causality::Output || is_state) && initial != Some(Initial::Exact))
        {
            // No dependencies attribute: the unknown may depend on every known at initialization.
            initial_unknowns.push(Unknown {
                index,
                dependencies: None,
                dependencies_kind: None,
            });
        }
    }
    let unit_definitions = units
        .iter()
        .map(|u| {
            crate::units::unit(u)
                .ok_or_else(|| format!("unit \"{u}\" is not known to fmi-export's unit table"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(ModelDescription {
        fmi_version: "2.0".into(),
        model_name: info.identifier.into(),
        guid: guid::<M>(),
        description: Some(info.description.into()),
        author: Some(info.author.into()),
        version: Some(info.version.into()),
        generation_tool: Some(format!("fmi-export {}", env!("CARGO_PKG_VERSION"))),
        generation_date_and_time: Some(generation_date_and_time.into()),
        variable_naming_convention: Some("flat".into()),
        number_of_event_indicators: Some(M::EVENT_INDICATORS as u32),
        model_exchange: has_model_exchange::<M>().then(|| ModelExchange {
            model_identifier: info.identifier.into(),
            completed_integrator_step_not_needed: true,
            can_not_use_memory_management_functions: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            provides_directional_derivative: M::DIRECTIONAL_DERIVATIVE,
            ..ModelExchange::default()
        }),
        co_simulation: Some(CoSimulation {
            model_identifier: info.identifier.into(),
            can_handle_variable_communication_step_size: true,
            can_not_use_memory_management_functions: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            provides_directional_derivative: M::DIRECTIONAL_DERIVATIVE,
            ..CoSimulation::default()
        }),
        unit_definitions,
        log_categories: CATEGORIES
            .iter()
            .map(|c| LogCategory {
                name: c.name.into(),
                description: Some(c.description.into()),
            })
            .collect(),
        default_experiment: Some(info.default_experiment),
        model_variables,
        model_structure: ModelStructure {
            outputs,
            derivatives,
            initial_unknowns,
            event_indicators: vec![],
        },
        ..ModelDescription::default()
    })
}

/// The value reference of the FMI 3.0 description's independent variable `time`, which FMI 3.0
/// requires and the variable table does not hold: the one after the table's largest.
pub fn time_value_reference<M: Model>() -> u32 {
    M::variables()
        .iter()
        .map(|v| v.value_reference + 1)
        .max()
        .unwrap_or(0)
}

/// The FMI 3.0 variable of event indicator `i`: its value reference (after `time`'s) and name.
pub fn event_indicator<M: Model>(i: usize) -> (u32, String) {
    let name = match M::EVENT_INDICATOR_NAMES.get(i) {
        Some(n) if M::EVENT_INDICATOR_NAMES.len() == M::EVENT_INDICATORS => n.to_string(),
        _ => format!("event_indicator_{}", i + 1),
    };
    (time_value_reference::<M>() + 1 + i as u32, name)
}

/// FMI 3.0 modelDescription.xml for the model: the FMI 2.0 description in FMI 3.0's spelling,
/// Co-Simulation and (for a model with states) Model Exchange, with the independent variable
/// `time` that FMI 3.0 requires, the event indicators as variables after it, and
/// fmi3GetAdjointDerivative wherever there is fmi3GetDirectionalDerivative.
pub fn model_description_fmi3<M: Model>(generation_date_and_time: &str) -> Result<String, String> {
    let mut md = model_description::<M>(generation_date_and_time)?;
    md.fmi_version = "3.0".into();
    if md.model_exchange.is_none() {
        md.number_of_event_indicators = None;
    }
    if let Some(v) = M::variables().iter().find(|v| v.name == "time") {
        return Err(format!(
            "\"time\" (value reference {}) is the name FMI 3.0's independent variable takes",
            v.value_reference
        ));
    }
    let mut time = ScalarVariable::new(
        "time",
        time_value_reference::<M>(),
        VariableType::Real,
        Causality::Independent,
        Variability::Continuous,
    );
    time.description = Some("Simulation time".into());
    time.unit = Some("s".into());
    if !md.unit_definitions.iter().any(|u| u.name == "s") {
        md.unit_definitions
            .push(crate::units::unit("s").ok_or("unit \"s\" is not known")?);
        md.unit_definitions.sort_by(|a, b| a.name.cmp(&b.name));
    }
    // Appended, so that ModelStructure's indices still name the same variables.
    md.model_variables.push(time);
    if md.model_exchange.is_some() {
        for i in 0..M::EVENT_INDICATORS {
            let (vr, name) = event_indicator::<M>(i);
            if M::variables().iter().any(|v| v.name == name) {
                return Err(format!(
                    "event indicator {} is named \"{name}\", which a variable of the table has",
                    i + 1
                ));
            }
            let mut z = ScalarVariable::new(
                &name,
                vr,
                VariableType::Real,
                Causality::Local,
                Variability::Continuous,
            );
            z.description = Some(format!(
                "Event indicator {} of {}: an event where it changes sign",
                i + 1,
                M::EVENT_INDICATORS
            ));
            z.initial = Some(Initial::Calculated);
            md.model_variables.push(z);
            md.model_structure.event_indicators.push(Unknown {
                index: md.model_variables.len() as u32,
                dependencies: None,
                dependencies_kind: None,
            });
        }
    }
    to_fmi3_xml(
        &md,
        Fmi3Capabilities {
            provides_adjoint_derivatives: M::DIRECTIONAL_DERIVATIVE,
        },
    )
}
