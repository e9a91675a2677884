//! Writing an FMI 3.0 modelDescription.xml from the same [`ModelDescription`] as FMI 2.0's.
//!
//! What differs between the two is spelling, not content: `instantiationToken` for `guid`,
//! typed elements (`<Float64>`, `<Int32>`, `<Boolean>`) for `<ScalarVariable>`, value
//! references where FMI 2.0 counts variables from 1 (`derivative`, ModelStructure's
//! `dependencies`), and a few renamed capability flags. So one description, derived once from
//! a model's variable table, gives both files.

use crate::types::*;
use crate::write::{
    bool_str, close, empty, header, list, min_max, open, write_log_categories_and_experiment,
    write_unit_definitions, Attrs, R, W,
};
use quick_xml::events::{BytesDecl, Event};
use quick_xml::Writer;

/// What FMI 3.0 says that the FMI 2.0 description has no place for.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Fmi3Capabilities {
    /// `providesAdjointDerivatives` (fmi3GetAdjointDerivative).
    pub provides_adjoint_derivatives: bool,
}

/// The FMI 3.0 element of a variable type.
pub fn fmi3_element(kind: VariableType) -> &'static str {
    match kind {
        VariableType::Real => "Float64",
        VariableType::Integer => "Int32",
        VariableType::Boolean => "Boolean",
        VariableType::String => "String",
        VariableType::Enumeration => "Enumeration",
    }
}

/// FMI 3.0 modelDescription.xml for `md` (whose `fmi_version` is ignored), UTF-8, indented by
/// two spaces; an error if a value reference is given twice (FMI 3.0 counts them across
/// types), if an index of ModelStructure or `derivative` names no variable, or if Model
/// Exchange has event indicators that ModelStructure's `event_indicators` do not name as
/// variables.
pub fn to_fmi3_xml(md: &ModelDescription, extra: Fmi3Capabilities) -> Result<String, String> {
    let mut seen = std::collections::HashMap::new();
    for v in &md.model_variables {
        if let Some(other) = seen.insert(v.value_reference, &v.name) {
            return Err(format!(
                "value reference {} is given to both \"{other}\" and \"{}\"; FMI 3.0 needs \
                 every variable to have its own",
                v.value_reference, v.name
            ));
        }
    }
    let n_indicators = md.number_of_event_indicators.unwrap_or(0) as usize;
    if md.model_exchange.is_some() && n_indicators != md.model_structure.event_indicators.len() {
        return Err(format!(
            "numberOfEventIndicators = {n_indicators}, but ModelStructure lists {} event \
             indicators: FMI 3.0 Model Exchange needs each as a variable",
            md.model_structure.event_indicators.len()
        ));
    }
    let vr_of = |index: u32| -> Result<u32, String> {
        md.model_variables
            .get((index as usize).wrapping_sub(1))
            .map(|v| v.value_reference)
            .ok_or_else(|| format!("index {index} names no variable"))
    };
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    write_document(&mut w, md, extra, &vr_of)
        .map_err(|e| e.to_string())?
        .map_err(|e| e.to_string())?;
    let mut text = String::from_utf8(w.into_inner()).expect("quick-xml writes UTF-8");
    text.push('\n');
    Ok(text)
}

type VrOf<'a> = dyn Fn(u32) -> Result<u32, String> + 'a;

fn write_document(
    w: &mut W,
    md: &ModelDescription,
    extra: Fmi3Capabilities,
    vr_of: &VrOf,
) -> quick_xml::Result<Result<(), String>> {
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    open(
        w,
        "fmiModelDescription",
        &header(md, "3.0", "instantiationToken"),
    )?;
    if let Some(me) = &md.model_exchange {
        let mut a = Attrs::default();
        a.put("modelIdentifier", me.model_identifier.clone())
            .flag("needsExecutionTool", me.needs_execution_tool)
            .flag(
                "canBeInstantiatedOnlyOncePerProcess",
                me.can_be_instantiated_only_once_per_process,
            )
            .flag("canGetAndSetFMUState", me.can_get_and_set_fmu_state)
            .flag("canSerializeFMUState", me.can_serialize_fmu_state)
            .flag(
                "providesDirectionalDerivatives",
                me.provides_directional_derivative,
            )
            .flag(
                "providesAdjointDerivatives",
                extra.provides_adjoint_derivatives,
            )
            .flag(
                "needsCompletedIntegratorStep",
                !me.completed_integrator_step_not_needed,
            );
        empty(w, "ModelExchange", &a)?;
    }
    if let Some(cs) = &md.co_simulation {
        let mut a = Attrs::default();
        a.put("modelIdentifier", cs.model_identifier.clone())
            .flag("needsExecutionTool", cs.needs_execution_tool)
            .flag(
                "canBeInstantiatedOnlyOncePerProcess",
                cs.can_be_instantiated_only_once_per_process,
            )
            .flag("canGetAndSetFMUState", cs.can_get_and_set_fmu_state)
            .flag("canSerializeFMUState", cs.can_serialize_fmu_state)
            .flag(
                "providesDirectionalDerivatives",
                cs.provides_directional_derivative,
            )
            .flag(
                "providesAdjointDerivatives",
                extra.provides_adjoint_derivatives,
            )
            .flag(
                "canHandleVariableCommunicationStepSize",
                cs.can_handle_variable_communication_step_size,
            );
        if cs.max_output_derivative_order > 0 {
            a.put(
                "maxOutputDerivativeOrder",
                cs.max_output_derivative_order.to_string(),
            );
        }
        empty(w, "CoSimulation", &a)?;
    }
    write_unit_definitions(w, md)?;
    if !md.type_definitions.is_empty() {
        open(w, "TypeDefinitions", &Attrs::default())?;
        for t in &md.type_definitions {
            let mut a = Attrs::default();
            a.put("name", t.name.clone())
                .opt("description", &t.description)
                .opt("quantity", &t.quantity)
                .opt("unit", &t.unit)
                .opt("displayUnit", &t.display_unit)
                .opt_f64("nominal", t.nominal);
            min_max(&mut a, t.kind, t.min, t.max);
            empty(w, &format!("{}Type", fmi3_element(t.kind)), &a)?;
        }
        close(w, "TypeDefinitions")?;
    }
    write_log_categories_and_experiment(w, md)?;
    open(w, "ModelVariables", &Attrs::default())?;
    for v in &md.model_variables {
        let derivative = match v.derivative.map(vr_of).transpose() {
            Ok(d) => d,
            Err(e) => return Ok(Err(format!("derivative of \"{}\": {e}", v.name))),
        };
        write_variable(w, v, derivative)?;
    }
    close(w, "ModelVariables")?;
    let ms = &md.model_structure;
    open(w, "ModelStructure", &Attrs::default())?;
    for (element, unknowns) in [
        ("Output", &ms.outputs),
        ("ContinuousStateDerivative", &ms.derivatives),
        ("InitialUnknown", &ms.initial_unknowns),
        ("EventIndicator", &ms.event_indicators),
    ] {
        for u in unknowns {
            if let Err(e) = write_unknown(w, element, u, vr_of)? {
                return Ok(Err(format!("ModelStructure/{element}: {e}")));
            }
        }
    }
    close(w, "ModelStructure")?;
    close(w, "fmiModelDescription")?;
    Ok(Ok(()))
}

fn write_variable(w: &mut W, v: &ScalarVariable, derivative: Option<u32>) -> R {
    let mut a = Attrs::default();
    a.put("name", v.name.clone())
        .put("valueReference", v.value_reference.to_string())
        .opt("description", &v.description)
        .put("causality", v.causality.as_str())
        .put("variability", v.variability.as_str())
        .opt(
            "canHandleMultipleSetPerTimeInstant",
            &v.can_handle_multiple_set_per_time_instant.map(bool_str),
        )
        .opt("declaredType", &v.declared_type)
        .opt("quantity", &v.quantity)
        .opt("unit", &v.unit)
        .opt("displayUnit", &v.display_unit);
    min_max(&mut a, v.kind, v.min, v.max);
    a.opt_f64("nominal", v.nominal).opt("initial", &v.initial);
    // A String's start is a child element in FMI 3.0 (strings may hold any text).
    let string_start = match (&v.start, v.kind) {
        (Some(s), VariableType::String) => Some(s),
        (start, _) => {
            a.opt("start", start);
            None
        }
    };
    a.opt("derivative", &derivative)
        .opt("reinit", &v.reinit.map(bool_str));
    let element = fmi3_element(v.kind);
    match string_start {
        None => empty(w, element, &a),
        Some(text) => {
            open(w, element, &a)?;
            let mut s = Attrs::default();
            s.put("value", text.clone());
            empty(w, "Start", &s)?;
            close(w, element)
        }
    }
}

fn write_unknown(
    w: &mut W,
    element: &str,
    u: &Unknown,
    vr_of: &VrOf,
) -> quick_xml::Result<Result<(), String>> {
    let mut a = Attrs::default();
    match vr_of(u.index) {
        Ok(vr) => a.put("valueReference", vr.to_string()),
        Err(e) => return Ok(Err(e)),
    };
    if let Some(d) = &u.dependencies {
        match d.iter().map(|i| vr_of(*i)).collect::<Result<Vec<_>, _>>() {
            Ok(vrs) => a.put("dependencies", list(&vrs)),
            Err(e) => return Ok(Err(e)),
        };
    }
    if let Some(k) = &u.dependencies_kind {
        a.put("dependenciesKind", list(k));
    }
    empty(w, element, &a)?;
    Ok(Ok(()))
}
