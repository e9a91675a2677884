//! Reading an FMI 3.0 modelDescription.xml into the same [`ModelDescription`] as FMI 2.0's,
//! for an importer that exchanges scalars: Float64 is read as Real, Int32 as Integer, Boolean
//! and String as themselves; ModelStructure's value references become FMI 2.0's 1-based
//! indices. What such an importer cannot exchange is an error that names the variable:
//! arrays (`<Dimension>`), the other numeric types, Binary, Clock, and structural parameters.
//! What FMI 3.0 adds to Co-Simulation is kept in [`Fmi3CoSimulation`].

use crate::read::{
    bounds, header, inherit, parse_double, read_log_categories_and_experiment,
    read_unit_definitions, Element, ReadError,
};
use crate::types::*;
use std::collections::HashMap;

/// The attributes of FMI 3.0's `<CoSimulation>` that FMI 2.0's has no place for.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Fmi3CoSimulation {
    pub has_event_mode: bool,
    pub provides_intermediate_update: bool,
    pub might_return_early_from_do_step: bool,
    pub fixed_internal_step_size: Option<f64>,
}

/// An FMI 3.0 description as the FMI 2.0 types hold it, and what they cannot.
#[derive(Debug, Clone, PartialEq)]
pub struct Fmi3Description {
    pub md: ModelDescription,
    pub co_simulation: Option<Fmi3CoSimulation>,
    /// The FMU has `<ScheduledExecution>`.
    pub scheduled_execution: bool,
}

fn kind_of(element: &str) -> Option<VariableType> {
    Some(match element {
        "Float64" => VariableType::Real,
        "Int32" => VariableType::Integer,
        "Boolean" => VariableType::Boolean,
        "String" => VariableType::String,
        _ => return None,
    })
}

/// The variable elements of FMI 3.0 a scalar importer of these types cannot exchange.
const OTHER_TYPES: &[&str] = &[
    "Float32",
    "Int8",
    "UInt8",
    "Int16",
    "UInt16",
    "UInt32",
    "Int64",
    "UInt64",
    "Binary",
    "Clock",
    "Enumeration",
];

/// Reads FMI 3.0 modelDescription.xml text (fmiVersion 3.x).
pub fn from_fmi3_xml(text: &str) -> Result<Fmi3Description, ReadError> {
    from_fmi3_tree(&crate::read::parse_tree(text)?)
}

pub(crate) fn from_fmi3_tree(root: &Element) -> Result<Fmi3Description, ReadError> {
    if root.name != "fmiModelDescription" {
        return Err(root.error(None, "the root element must be <fmiModelDescription>"));
    }
    let fmi_version = root.required("fmiVersion")?.to_string();
    if !fmi_version.starts_with("3.") {
        return Err(root.error(
            Some("fmiVersion"),
            format!("\"{fmi_version}\" is not an FMI 3.0 version (3.0, 3.0.x)"),
        ));
    }
    let mut md = header(root, fmi_version, "instantiationToken")?;
    if let Some(me) = root.child("ModelExchange") {
        md.model_exchange = Some(ModelExchange {
            model_identifier: me.required("modelIdentifier")?.to_string(),
            needs_execution_tool: me.flag("needsExecutionTool")?,
            completed_integrator_step_not_needed: !me.flag("needsCompletedIntegratorStep")?,
            can_be_instantiated_only_once_per_process: me
                .flag("canBeInstantiatedOnlyOncePerProcess")?,
            can_not_use_memory_management_functions: false,
            can_get_and_set_fmu_state: me.flag("canGetAndSetFMUState")?,
            can_serialize_fmu_state: me.flag("canSerializeFMUState")?,
            provides_directional_derivative: me.flag("providesDirectionalDerivatives")?,
        });
    }
    let mut fmi3_cs = None;
    if let Some(cs) = root.child("CoSimulation") {
        md.co_simulation = Some(CoSimulation {
            model_identifier: cs.required("modelIdentifier")?.to_string(),
            needs_execution_tool: cs.flag("needsExecutionTool")?,
            can_handle_variable_communication_step_size: cs
                .flag("canHandleVariableCommunicationStepSize")?,
            can_interpolate_inputs: false,
            max_output_derivative_order: cs.parsed("maxOutputDerivativeOrder")?.unwrap_or(0),
            can_run_asynchronuously: false,
            can_be_instantiated_only_once_per_process: cs
                .flag("canBeInstantiatedOnlyOncePerProcess")?,
            can_not_use_memory_management_functions: false,
            can_get_and_set_fmu_state: cs.flag("canGetAndSetFMUState")?,
            can_serialize_fmu_state: cs.flag("canSerializeFMUState")?,
            provides_directional_derivative: cs.flag("providesDirectionalDerivatives")?,
        });
        fmi3_cs = Some(Fmi3CoSimulation {
            has_event_mode: cs.flag("hasEventMode")?,
            provides_intermediate_update: cs.flag("providesIntermediateUpdate")?,
            might_return_early_from_do_step: cs.flag("mightReturnEarlyFromDoStep")?,
            fixed_internal_step_size: cs.double("fixedInternalStepSize")?,
        });
    }
    read_unit_definitions(root, &mut md)?;
    if let Some(types) = root.child("TypeDefinitions") {
        for t in &types.children {
            let Some(kind) = t.name.strip_suffix("Type").and_then(kind_of) else {
                continue; // a type of a kind no variable here can have
            };
            let (min, max, nominal) = bounds(t, kind)?;
            md.type_definitions.push(SimpleType {
                name: t.required("name")?.to_string(),
                description: t.attr("description").map(str::to_string),
                kind,
                quantity: t.attr("quantity").map(str::to_string),
                unit: t.attr("unit").map(str::to_string),
                display_unit: t.attr("displayUnit").map(str::to_string),
                min,
                max,
                nominal,
            });
        }
    }
    read_log_categories_and_experiment(root, &mut md)?;
    let vars = root
        .child("ModelVariables")
        .ok_or_else(|| root.error(None, "the required element <ModelVariables> is missing"))?;
    let types: HashMap<&str, &SimpleType> = md
        .type_definitions
        .iter()
        .map(|t| (t.name.as_str(), t))
        .collect();
    // FMI 2.0's `derivative` is an index, FMI 3.0's a value reference: resolved after all
    // variables are read.
    let mut derivatives = Vec::new();
    for v in &vars.children {
        let mut var = read_variable(v)?;
        inherit(&mut var, &types, v)?;
        derivatives.push((v, var.derivative.take()));
        md.model_variables.push(var);
    }
    let index: HashMap<u32, u32> = md
        .model_variables
        .iter()
        .enumerate()
        .map(|(i, v)| (v.value_reference, i as u32 + 1))
        .collect();
    if index.len() != md.model_variables.len() {
        let mut seen = HashMap::new();
        for (v, e) in md.model_variables.iter().zip(&vars.children) {
            if let Some(first) = seen.insert(v.value_reference, &v.name) {
                return Err(e.error(
                    Some("valueReference"),
                    format!(
                        "{} is also the value reference of \"{first}\"; FMI 3.0 gives each \
                         variable its own",
                        v.value_reference
                    ),
                ));
            }
        }
    }
    let index_of = |e: &Element, key: &str, vr: u32| {
        index.get(&vr).copied().ok_or_else(|| {
            e.error(
                Some(key),
                format!("value reference {vr} is not a variable of ModelVariables"),
            )
        })
    };
    for (i, (e, derivative)) in derivatives.into_iter().enumerate() {
        if let Some(vr) = derivative {
            md.model_variables[i].derivative = Some(index_of(e, "derivative", vr)?);
        }
    }
    let ms = root
        .child("ModelStructure")
        .ok_or_else(|| root.error(None, "the required element <ModelStructure> is missing"))?;
    let unknowns = |name: &str| -> Result<Vec<Unknown>, ReadError> {
        ms.children_named(name)
            .map(|u| {
                let vr: u32 = u.parsed("valueReference")?.ok_or_else(|| {
                    u.error(Some("valueReference"), "required attribute is missing")
                })?;
                let dependencies = match u.list::<u32>("dependencies")? {
                    None => None,
                    Some(vrs) => Some(
                        vrs.into_iter()
                            .map(|d| index_of(u, "dependencies", d))
                            .collect::<Result<Vec<_>, _>>()?,
                    ),
                };
                let dependencies_kind: Option<Vec<DependencyKind>> = u.list("dependenciesKind")?;
                if let (Some(d), Some(k)) = (&dependencies, &dependencies_kind) {
                    if d.len() != k.len() {
                        return Err(u.error(
                            Some("dependenciesKind"),
                            format!("has {} entries but dependencies has {}", k.len(), d.len()),
                        ));
                    }
                }
                Ok(Unknown {
                    index: index_of(u, "valueReference", vr)?,
                    dependencies,
                    dependencies_kind,
                })
            })
            .collect()
    };
    md.model_structure = ModelStructure {
        outputs: unknowns("Output")?,
        derivatives: unknowns("ContinuousStateDerivative")?,
        initial_unknowns: unknowns("InitialUnknown")?,
        event_indicators: unknowns("EventIndicator")?,
    };
    md.number_of_event_indicators = Some(md.model_structure.event_indicators.len() as u32);
    Ok(Fmi3Description {
        md,
        co_simulation: fmi3_cs,
        scheduled_execution: root.child("ScheduledExecution").is_some(),
    })
}

/// One variable element (`<Float64>`, `<Int32>`, ...) as a [`ScalarVariable`], its
/// `derivative` still a value reference.
fn read_variable(v: &Element) -> Result<ScalarVariable, ReadError> {
    let name = v.required("name")?.to_string();
    let Some(kind) = kind_of(&v.name) else {
        let what = if OTHER_TYPES.contains(&v.name.as_str()) {
            format!(
                "variable \"{name}\" is a {}; this importer exchanges Float64, Int32, Boolean \
                 and String variables",
                v.name
            )
        } else {
            format!(
                "variable \"{name}\": <{}> is not a variable element",
                v.name
            )
        };
        return Err(v.error(None, what));
    };
    if v.child("Dimension").is_some() {
        return Err(v.error(
            None,
            format!(
                "variable \"{name}\" is an array (<Dimension>); this importer exchanges scalars"
            ),
        ));
    }
    let causality = match v.attr("causality") {
        Some("structuralParameter") => {
            return Err(v.error(
                Some("causality"),
                format!(
                    "variable \"{name}\" is a structural parameter, which needs configuration \
                     mode; this importer does not use it"
                ),
            ))
        }
        _ => v.parsed("causality")?.unwrap_or(Causality::Local),
    };
    let value_reference: u32 = v
        .parsed("valueReference")?
        .ok_or_else(|| v.error(Some("valueReference"), "required attribute is missing"))?;
    let variability = v.parsed("variability")?.unwrap_or(match kind {
        VariableType::Real => Variability::Continuous,
        _ => Variability::Discrete,
    });
    let (min, max, nominal) = bounds(v, kind)?;
    if let Some(start) = v.attr("start") {
        let ok = match kind {
            VariableType::Real => parse_double(start).is_some(),
            VariableType::Integer => start.trim().parse::<i32>().is_ok(),
            VariableType::Boolean => matches!(start.trim(), "true" | "false" | "1" | "0"),
            _ => true,
        };
        if !ok {
            return Err(v.error(
                Some("start"),
                format!(
                    "\"{start}\" is not a valid {} value (variable \"{name}\")",
                    v.name
                ),
            ));
        }
    }
    // A String's start is a child element in FMI 3.0.
    let start = match kind {
        VariableType::String => v
            .child("Start")
            .and_then(|s| s.attr("value"))
            .map(str::to_string),
        _ => v.attr("start").map(str::to_string),
    };
    Ok(ScalarVariable {
        value_reference,
        description: v.attr("description").map(str::to_string),
        causality,
        variability,
        initial: v.parsed("initial")?,
        can_handle_multiple_set_per_time_instant: v
            .boolean("canHandleMultipleSetPerTimeInstant")?,
        kind,
        declared_type: v.attr("declaredType").map(str::to_string),
        quantity: v.attr("quantity").map(str::to_string),
        unit: v.attr("unit").map(str::to_string),
        display_unit: v.attr("displayUnit").map(str::to_string),
        min,
        max,
        nominal,
        start,
        derivative: v.parsed("derivative")?,
        reinit: v.boolean("reinit")?,
        name,
    })
}
