//! Writing modelDescription.xml with quick-xml.

use crate::types::*;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
use quick_xml::Writer;

/// An `f64` as an `xs:double`: shortest text that reads back to the same bits.
pub fn format_f64(x: f64) -> String {
    if x.is_nan() {
        "NaN".into()
    } else if x == f64::INFINITY {
        "INF".into()
    } else if x == f64::NEG_INFINITY {
        "-INF".into()
    } else {
        // `{:?}` is the shortest round-trip form ("1e-5", "0.0298", "16.0").
        format!("{x:?}")
    }
}

pub(crate) fn bool_str(b: bool) -> &'static str {
    if b {
        "true"
    } else {
        "false"
    }
}

pub(crate) fn list<T: ToString>(items: &[T]) -> String {
    items
        .iter()
        .map(|i| i.to_string())
        .collect::<Vec<_>>()
        .join(" ")
}

/// The attributes of one element, in order; `None` values are left out.
#[derive(Default)]
pub(crate) struct Attrs(Vec<(&'static str, String)>);

impl Attrs {
    pub(crate) fn put(&mut self, key: &'static str, value: impl Into<String>) -> &mut Self {
        self.0.push((key, value.into()));
        self
    }
    pub(crate) fn opt<T: ToString>(&mut self, key: &'static str, value: &Option<T>) -> &mut Self {
        if let Some(v) = value {
            self.0.push((key, v.to_string()));
        }
        self
    }
    pub(crate) fn opt_f64(&mut self, key: &'static str, value: Option<f64>) -> &mut Self {
        if let Some(v) = value {
            self.0.push((key, format_f64(v)));
        }
        self
    }
    pub(crate) fn flag(&mut self, key: &'static str, value: bool) -> &mut Self {
        // Flags are written only when they differ from the default "false".
        if value {
            self.0.push((key, "true".into()));
        }
        self
    }
    fn start(&self, name: &str) -> BytesStart<'static> {
        let mut e = BytesStart::new(name.to_string());
        for (k, v) in &self.0 {
            e.push_attribute((*k, v.as_str()));
        }
        e
    }
}

pub(crate) type W = Writer<Vec<u8>>;
pub(crate) type R = quick_xml::Result<()>;

pub(crate) fn empty(w: &mut W, name: &str, attrs: &Attrs) -> R {
    w.write_event(Event::Empty(attrs.start(name)))?;
    Ok(())
}

pub(crate) fn open(w: &mut W, name: &str, attrs: &Attrs) -> R {
    w.write_event(Event::Start(attrs.start(name)))?;
    Ok(())
}

pub(crate) fn close(w: &mut W, name: &str) -> R {
    w.write_event(Event::End(BytesEnd::new(name.to_string())))?;
    Ok(())
}

/// modelDescription.xml for `md`, UTF-8, indented by two spaces.
pub fn to_xml(md: &ModelDescription) -> String {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    write_document(&mut w, md).expect("writing to a Vec cannot fail");
    let mut text = String::from_utf8(w.into_inner()).expect("quick-xml writes UTF-8");
    text.push('\n');
    text
}

fn write_document(w: &mut W, md: &ModelDescription) -> R {
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    let mut a = header(md, &md.fmi_version, "guid");
    a.opt("numberOfEventIndicators", &md.number_of_event_indicators);
    open(w, "fmiModelDescription", &a)?;

    if let Some(me) = &md.model_exchange {
        let mut a = Attrs::default();
        a.put("modelIdentifier", me.model_identifier.clone())
            .flag("needsExecutionTool", me.needs_execution_tool)
            .flag(
                "completedIntegratorStepNotNeeded",
                me.completed_integrator_step_not_needed,
            )
            .flag(
                "canBeInstantiatedOnlyOncePerProcess",
                me.can_be_instantiated_only_once_per_process,
            )
            .flag(
                "canNotUseMemoryManagementFunctions",
                me.can_not_use_memory_management_functions,
            )
            .flag("canGetAndSetFMUstate", me.can_get_and_set_fmu_state)
            .flag("canSerializeFMUstate", me.can_serialize_fmu_state)
            .flag(
                "providesDirectionalDerivative",
                me.provides_directional_derivative,
            );
        empty(w, "ModelExchange", &a)?;
    }
    if let Some(cs) = &md.co_simulation {
        write_co_simulation(w, cs)?;
    }
    write_unit_definitions(w, md)?;
    if !md.type_definitions.is_empty() {
        open(w, "TypeDefinitions", &Attrs::default())?;
        for t in &md.type_definitions {
            let mut a = Attrs::default();
            a.put("name", t.name.clone())
                .opt("description", &t.description);
            open(w, "SimpleType", &a)?;
            let mut a = Attrs::default();
            a.opt("quantity", &t.quantity)
                .opt("unit", &t.unit)
                .opt("displayUnit", &t.display_unit);
            a.opt_f64("nominal", t.nominal);
            min_max(&mut a, t.kind, t.min, t.max);
            empty(w, t.kind.element(), &a)?;
            close(w, "SimpleType")?;
        }
        close(w, "TypeDefinitions")?;
    }
    write_log_categories_and_experiment(w, md)?;
    open(w, "ModelVariables", &Attrs::default())?;
    for v in &md.model_variables {
        write_variable(w, v)?;
    }
    close(w, "ModelVariables")?;
    write_model_structure(w, &md.model_structure)?;
    close(w, "fmiModelDescription")
}

fn write_co_simulation(w: &mut W, cs: &CoSimulation) -> R {
    let mut a = Attrs::default();
    a.put("modelIdentifier", cs.model_identifier.clone())
        .flag("needsExecutionTool", cs.needs_execution_tool)
        .flag(
            "canHandleVariableCommunicationStepSize",
            cs.can_handle_variable_communication_step_size,
        )
        .flag("canInterpolateInputs", cs.can_interpolate_inputs);
    if cs.max_output_derivative_order > 0 {
        a.put(
            "maxOutputDerivativeOrder",
            cs.max_output_derivative_order.to_string(),
        );
    }
    a.flag("canRunAsynchronuously", cs.can_run_asynchronuously)
        .flag(
            "canBeInstantiatedOnlyOncePerProcess",
            cs.can_be_instantiated_only_once_per_process,
        )
        .flag(
            "canNotUseMemoryManagementFunctions",
            cs.can_not_use_memory_management_functions,
        )
        .flag("canGetAndSetFMUstate", cs.can_get_and_set_fmu_state)
        .flag("canSerializeFMUstate", cs.can_serialize_fmu_state)
        .flag(
            "providesDirectionalDerivative",
            cs.provides_directional_derivative,
        );
    empty(w, "CoSimulation", &a)
}

/// The root element's attributes of the model in both FMI 2.0 and 3.0, the GUID under `token`
/// (FMI 3.0's instantiationToken).
pub(crate) fn header(md: &ModelDescription, fmi_version: &str, token: &'static str) -> Attrs {
    let mut a = Attrs::default();
    a.put("fmiVersion", fmi_version)
        .put("modelName", md.model_name.clone())
        .put(token, md.guid.clone())
        .opt("description", &md.description)
        .opt("author", &md.author)
        .opt("version", &md.version)
        .opt("copyright", &md.copyright)
        .opt("license", &md.license)
        .opt("generationTool", &md.generation_tool)
        .opt("generationDateAndTime", &md.generation_date_and_time)
        .opt("variableNamingConvention", &md.variable_naming_convention);
    a
}

/// `<UnitDefinitions>`, the same in FMI 2.0 and 3.0.
pub(crate) fn write_unit_definitions(w: &mut W, md: &ModelDescription) -> R {
    if !md.unit_definitions.is_empty() {
        open(w, "UnitDefinitions", &Attrs::default())?;
        for u in &md.unit_definitions {
            write_unit(w, u)?;
        }
        close(w, "UnitDefinitions")?;
    }
    Ok(())
}

/// `<LogCategories>` and `<DefaultExperiment>`, the same in FMI 2.0 and 3.0.
pub(crate) fn write_log_categories_and_experiment(w: &mut W, md: &ModelDescription) -> R {
    if !md.log_categories.is_empty() {
        open(w, "LogCategories", &Attrs::default())?;
        for c in &md.log_categories {
            let mut a = Attrs::default();
            a.put("name", c.name.clone())
                .opt("description", &c.description);
            empty(w, "Category", &a)?;
        }
        close(w, "LogCategories")?;
    }
    if let Some(de) = &md.default_experiment {
        let mut a = Attrs::default();
        a.opt_f64("startTime", de.start_time)
            .opt_f64("stopTime", de.stop_time)
            .opt_f64("tolerance", de.tolerance)
            .opt_f64("stepSize", de.step_size);
        empty(w, "DefaultExperiment", &a)?;
    }
    Ok(())
}

fn write_unit(w: &mut W, u: &Unit) -> R {
    let mut a = Attrs::default();
    a.put("name", u.name.clone());
    if u.base_unit.is_none() && u.display_units.is_empty() {
        return empty(w, "Unit", &a);
    }
    open(w, "Unit", &a)?;
    if let Some(b) = &u.base_unit {
        let mut a = Attrs::default();
        for (key, exp) in [
            ("kg", b.kg),
            ("m", b.m),
            ("s", b.s),
            ("A", b.a),
            ("K", b.k),
            ("mol", b.mol),
            ("cd", b.cd),
            ("rad", b.rad),
        ] {
            if exp != 0 {
                a.put(key, exp.to_string());
            }
        }
        if b.factor != 1.0 {
            a.put("factor", format_f64(b.factor));
        }
        if b.offset != 0.0 {
            a.put("offset", format_f64(b.offset));
        }
        empty(w, "BaseUnit", &a)?;
    }
    for d in &u.display_units {
        let mut a = Attrs::default();
        a.put("name", d.name.clone());
        if d.factor != 1.0 {
            a.put("factor", format_f64(d.factor));
        }
        if d.offset != 0.0 {
            a.put("offset", format_f64(d.offset));
        }
        empty(w, "DisplayUnit", &a)?;
    }
    close(w, "Unit")
}

fn write_variable(w: &mut W, v: &ScalarVariable) -> R {
    let mut a = Attrs::default();
    a.put("name", v.name.clone())
        .put("valueReference", v.value_reference.to_string())
        .opt("description", &v.description)
        .put("causality", v.causality.as_str())
        .put("variability", v.variability.as_str())
        .opt("initial", &v.initial)
        .opt(
            "canHandleMultipleSetPerTimeInstant",
            &v.can_handle_multiple_set_per_time_instant.map(bool_str),
        );
    open(w, "ScalarVariable", &a)?;
    let mut t = Attrs::default();
    t.opt("declaredType", &v.declared_type)
        .opt("quantity", &v.quantity)
        .opt("unit", &v.unit)
        .opt("displayUnit", &v.display_unit)
        .opt("start", &v.start)
        .opt("derivative", &v.derivative)
        .opt("reinit", &v.reinit.map(bool_str))
        .opt_f64("nominal", v.nominal);
    min_max(&mut t, v.kind, v.min, v.max);
    empty(w, v.kind.element(), &t)?;
    close(w, "ScalarVariable")
}

pub(crate) fn min_max(a: &mut Attrs, kind: VariableType, min: Option<f64>, max: Option<f64>) {
    if matches!(kind, VariableType::Integer | VariableType::Enumeration) {
        // Integer bounds are xs:int: no fraction, no exponent.
        a.opt("min", &min.map(|x| x as i64))
            .opt("max", &max.map(|x| x as i64));
    } else {
        a.opt_f64("min", min).opt_f64("max", max);
    }
}

fn write_unknowns(w: &mut W, name: &str, unknowns: &[Unknown]) -> R {
    if unknowns.is_empty() {
        return Ok(());
    }
    open(w, name, &Attrs::default())?;
    for u in unknowns {
        let mut a = Attrs::default();
        a.put("index", u.index.to_string());
        if let Some(d) = &u.dependencies {
            a.put("dependencies", list(d));
        }
        if let Some(k) = &u.dependencies_kind {
            a.put("dependenciesKind", list(k));
        }
        empty(w, "Unknown", &a)?;
    }
    close(w, name)
}

fn write_model_structure(w: &mut W, ms: &ModelStructure) -> R {
    if ms.outputs.is_empty() && ms.derivatives.is_empty() && ms.initial_unknowns.is_empty() {
        return empty(w, "ModelStructure", &Attrs::default());
    }
    open(w, "ModelStructure", &Attrs::default())?;
    write_unknowns(w, "Outputs", &ms.outputs)?;
    write_unknowns(w, "Derivatives", &ms.derivatives)?;
    write_unknowns(w, "InitialUnknowns", &ms.initial_unknowns)?;
    close(w, "ModelStructure")
}
