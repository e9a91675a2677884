//! Reading modelDescription.xml with quick-xml.
//!
//! The text is first read into a small element tree that remembers the line of each element,
//! then turned into [`ModelDescription`], so that every error names a line, an element and,
//! where it applies, an attribute.

use crate::types::*;
use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;
use std::collections::HashMap;
use std::fmt;
use std::str::FromStr;

/// What is wrong with a modelDescription.xml, and where.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadError {
    /// 1-based line of the element concerned (0 if the document has none).
    pub line: usize,
    /// The element concerned, e.g. `ScalarVariable`.
    pub element: String,
    /// The attribute concerned, if any.
    pub attribute: Option<String>,
    pub message: String,
}

impl fmt::Display for ReadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "modelDescription.xml line {}: <{}>",
            self.line, self.element
        )?;
        if let Some(a) = &self.attribute {
            write!(f, " attribute \"{a}\"")?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for ReadError {}

pub(crate) struct Element {
    pub(crate) name: String,
    pub(crate) line: usize,
    attrs: Vec<(String, String)>,
    pub(crate) children: Vec<Element>,
}

impl Element {
    pub(crate) fn error(&self, attribute: Option<&str>, message: impl Into<String>) -> ReadError {
        ReadError {
            line: self.line,
            element: self.name.clone(),
            attribute: attribute.map(str::to_string),
            message: message.into(),
        }
    }

    pub(crate) fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    pub(crate) fn required(&self, key: &str) -> Result<&str, ReadError> {
        self.attr(key)
            .ok_or_else(|| self.error(Some(key), "required attribute is missing"))
    }

    pub(crate) fn parsed<T: FromStr>(&self, key: &str) -> Result<Option<T>, ReadError>
    where
        T::Err: fmt::Display,
    {
        match self.attr(key) {
            None => Ok(None),
            Some(text) => text
                .trim()
                .parse::<T>()
                .map(Some)
                .map_err(|e| self.error(Some(key), format!("cannot read \"{text}\": {e}"))),
        }
    }

    pub(crate) fn double(&self, key: &str) -> Result<Option<f64>, ReadError> {
        match self.attr(key) {
            None => Ok(None),
            Some(text) => parse_double(text)
                .map(Some)
                .ok_or_else(|| self.error(Some(key), format!("\"{text}\" is not an xs:double"))),
        }
    }

    pub(crate) fn boolean(&self, key: &str) -> Result<Option<bool>, ReadError> {
        match self.attr(key).map(str::trim) {
            None => Ok(None),
            Some("true" | "1") => Ok(Some(true)),
            Some("false" | "0") => Ok(Some(false)),
            Some(text) => Err(self.error(
                Some(key),
                format!("\"{text}\" is not a boolean (true, false, 1, 0)"),
            )),
        }
    }

    pub(crate) fn flag(&self, key: &str) -> Result<bool, ReadError> {
        Ok(self.boolean(key)?.unwrap_or(false))
    }

    pub(crate) fn child(&self, name: &str) -> Option<&Element> {
        self.children.iter().find(|c| c.name == name)
    }

    pub(crate) fn children_named<'a>(
        &'a self,
        name: &'a str,
    ) -> impl Iterator<Item = &'a Element> + 'a {
        self.children.iter().filter(move |c| c.name == name)
    }

    pub(crate) fn list<T: FromStr>(&self, key: &str) -> Result<Option<Vec<T>>, ReadError>
    where
        T::Err: fmt::Display,
    {
        match self.attr(key) {
            None => Ok(None),
            Some(text) => text
                .split_whitespace()
                .map(|item| {
                    item.parse::<T>()
                        .map_err(|e| self.error(Some(key), format!("cannot read \"{item}\": {e}")))
                })
                .collect::<Result<Vec<T>, _>>()
                .map(Some),
        }
    }
}

/// xs:double, including INF, -INF and NaN.
pub(crate) fn parse_double(text: &str) -> Option<f64> {
    match text.trim() {
        "INF" | "+INF" => Some(f64::INFINITY),
        "-INF" => Some(f64::NEG_INFINITY),
        "NaN" => Some(f64::NAN),
        t if t.contains("inf") || t.contains("nan") || t.contains("Inf") => None,
        t => t.parse().ok(),
    }
}

fn line_of(text: &str, byte: usize) -> usize {
    newlines(&text.as_bytes()[..byte.min(text.len())]) + 1
}

fn newlines(bytes: &[u8]) -> usize {
    bytes.iter().filter(|&&b| b == b'\n').count()
}

/// Line numbers of positions met in increasing order, counted on from the last one: the
/// parser asks for every element's line, and counting from the start each time would be
/// quadratic in the size of the file.
struct Lines<'a> {
    text: &'a str,
    pos: usize,
    line: usize,
}

impl<'a> Lines<'a> {
    fn new(text: &'a str) -> Self {
        Lines {
            text,
            pos: 0,
            line: 1,
        }
    }

    fn at(&mut self, byte: usize) -> usize {
        let byte = byte.min(self.text.len());
        if byte < self.pos {
            return line_of(self.text, byte);
        }
        self.line += newlines(&self.text.as_bytes()[self.pos..byte]);
        self.pos = byte;
        self.line
    }
}

fn element_from(e: &BytesStart, line: usize) -> Result<Element, ReadError> {
    let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
    let mut attrs = Vec::new();
    for attr in e.attributes() {
        let attr = attr.map_err(|err| ReadError {
            line,
            element: name.clone(),
            attribute: None,
            message: format!("malformed attribute: {err}"),
        })?;
        let key = String::from_utf8_lossy(attr.key.as_ref()).into_owned();
        let value = attr
            .unescape_value()
            .map_err(|err| ReadError {
                line,
                element: name.clone(),
                attribute: Some(key.clone()),
                message: format!("malformed value: {err}"),
            })?
            .into_owned();
        attrs.push((key, value));
    }
    Ok(Element {
        name,
        line,
        attrs,
        children: Vec::new(),
    })
}

/// The deepest nesting a description may have: FMI 2.0's own elements go five levels deep,
/// tools' annotations a few more. The bound keeps a hostile file from exhausting the stack
/// (a tree is dropped recursively).
pub const MAX_DEPTH: usize = 64;

pub(crate) fn parse_tree(text: &str) -> Result<Element, ReadError> {
    let mut reader = Reader::from_str(text);
    reader.config_mut().trim_text(true);
    let mut stack: Vec<Element> = Vec::new();
    let mut root: Option<Element> = None;
    let mut lines = Lines::new(text);
    loop {
        let before = reader.buffer_position() as usize;
        let event = reader.read_event().map_err(|err| {
            let at = reader.error_position() as usize;
            ReadError {
                line: line_of(text, at),
                element: stack.last().map(|e| e.name.clone()).unwrap_or_default(),
                attribute: None,
                message: format!("malformed XML: {err}"),
            }
        })?;
        // The event starts at the first '<' after the previous one ended.
        let start = text[before..]
            .find('<')
            .map(|i| before + i)
            .unwrap_or(before);
        match event {
            Event::Start(e) => {
                let el = element_from(&e, lines.at(start))?;
                if stack.len() >= MAX_DEPTH {
                    return Err(el.error(
                        None,
                        format!("elements are nested deeper than {MAX_DEPTH} levels"),
                    ));
                }
                stack.push(el)
            }
            Event::Empty(e) => {
                let el = element_from(&e, lines.at(start))?;
                match stack.last_mut() {
                    Some(parent) => parent.children.push(el),
                    None => root = Some(el),
                }
            }
            Event::End(_) => {
                let el = stack.pop().expect("quick-xml checks that end tags match");
                match stack.last_mut() {
                    Some(parent) => parent.children.push(el),
                    None => root = Some(el),
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if let Some(open) = stack.last() {
        return Err(open.error(None, "element is not closed before the end of the document"));
    }
    root.ok_or_else(|| ReadError {
        line: 0,
        element: String::new(),
        attribute: None,
        message: "the document has no root element".into(),
    })
}

/// Reads modelDescription.xml text. FMI 2.0 only: another fmiVersion is an error. Attributes
/// a variable leaves out (quantity, unit, displayUnit, min, max, nominal) are those of its
/// declaredType, as the standard has it, so that every variable carries its own unit.
pub fn from_xml(text: &str) -> Result<ModelDescription, ReadError> {
    from_tree(&parse_tree(text)?)
}

/// An FMI 2.0 or an FMI 3.0 description, as its fmiVersion says.
#[derive(Debug, Clone, PartialEq)]
pub enum AnyDescription {
    Fmi2(ModelDescription),
    Fmi3(crate::read3::Fmi3Description),
}

/// Reads modelDescription.xml text of FMI 2.0 or FMI 3.0 (the text is parsed once).
pub fn from_any_xml(text: &str) -> Result<AnyDescription, ReadError> {
    let root = parse_tree(text)?;
    if root.attr("fmiVersion").is_some_and(|v| v.starts_with("3.")) {
        crate::read3::from_fmi3_tree(&root).map(AnyDescription::Fmi3)
    } else {
        from_tree(&root).map(AnyDescription::Fmi2)
    }
}

fn from_tree(root: &Element) -> Result<ModelDescription, ReadError> {
    if root.name != "fmiModelDescription" {
        return Err(root.error(None, "the root element must be <fmiModelDescription>"));
    }
    let fmi_version = root.required("fmiVersion")?.to_string();
    if !fmi_version.starts_with("2.") {
        return Err(root.error(
            Some("fmiVersion"),
            format!("\"{fmi_version}\" is not an FMI 2.0 version (2.0, 2.0.x)"),
        ));
    }
    let mut md = header(root, fmi_version, "guid")?;
    md.number_of_event_indicators = root.parsed("numberOfEventIndicators")?;
    if let Some(me) = root.child("ModelExchange") {
        md.model_exchange = Some(ModelExchange {
            model_identifier: me.required("modelIdentifier")?.to_string(),
            needs_execution_tool: me.flag("needsExecutionTool")?,
            completed_integrator_step_not_needed: me.flag("completedIntegratorStepNotNeeded")?,
            can_be_instantiated_only_once_per_process: me
                .flag("canBeInstantiatedOnlyOncePerProcess")?,
            can_not_use_memory_management_functions: me
                .flag("canNotUseMemoryManagementFunctions")?,
            can_get_and_set_fmu_state: me.flag("canGetAndSetFMUstate")?,
            can_serialize_fmu_state: me.flag("canSerializeFMUstate")?,
            provides_directional_derivative: me.flag("providesDirectionalDerivative")?,
        });
    }
    if let Some(cs) = root.child("CoSimulation") {
        md.co_simulation = Some(read_co_simulation(cs)?);
    }
    read_unit_definitions(root, &mut md)?;
    if let Some(types) = root.child("TypeDefinitions") {
        for t in types.children_named("SimpleType") {
            md.type_definitions.push(read_simple_type(t)?);
        }
    }
    read_log_categories_and_experiment(root, &mut md)?;
    let vars = root
        .child("ModelVariables")
        .ok_or_else(|| root.error(None, "the required element <ModelVariables> is missing"))?;
    // By name, once: tools declare hundreds of types for tens of thousands of variables.
    let types: HashMap<&str, &SimpleType> = md
        .type_definitions
        .iter()
        .map(|t| (t.name.as_str(), t))
        .collect();
    for v in vars.children_named("ScalarVariable") {
        let mut var = read_variable(v)?;
        inherit(&mut var, &types, v)?;
        md.model_variables.push(var);
    }
    let ms = root
        .child("ModelStructure")
        .ok_or_else(|| root.error(None, "the required element <ModelStructure> is missing"))?;
    md.model_structure = read_model_structure(ms, md.model_variables.len())?;
    Ok(md)
}

fn read_co_simulation(cs: &Element) -> Result<CoSimulation, ReadError> {
    Ok(CoSimulation {
        model_identifier: cs.required("modelIdentifier")?.to_string(),
        needs_execution_tool: cs.flag("needsExecutionTool")?,
        can_handle_variable_communication_step_size: cs
            .flag("canHandleVariableCommunicationStepSize")?,
        can_interpolate_inputs: cs.flag("canInterpolateInputs")?,
        max_output_derivative_order: cs.parsed("maxOutputDerivativeOrder")?.unwrap_or(0),
        can_run_asynchronuously: cs.flag("canRunAsynchronuously")?,
        can_be_instantiated_only_once_per_process: cs
            .flag("canBeInstantiatedOnlyOncePerProcess")?,
        can_not_use_memory_management_functions: cs.flag("canNotUseMemoryManagementFunctions")?,
        can_get_and_set_fmu_state: cs.flag("canGetAndSetFMUstate")?,
        can_serialize_fmu_state: cs.flag("canSerializeFMUstate")?,
        provides_directional_derivative: cs.flag("providesDirectionalDerivative")?,
    })
}

/// What the root element says of the model in both FMI 2.0 and 3.0, the GUID under `token`
/// (FMI 3.0's instantiationToken).
pub(crate) fn header(
    root: &Element,
    fmi_version: String,
    token: &str,
) -> Result<ModelDescription, ReadError> {
    let text_attr = |k: &str| root.attr(k).map(str::to_string);
    Ok(ModelDescription {
        fmi_version,
        model_name: root.required("modelName")?.to_string(),
        guid: root.required(token)?.to_string(),
        description: text_attr("description"),
        author: text_attr("author"),
        version: text_attr("version"),
        copyright: text_attr("copyright"),
        license: text_attr("license"),
        generation_tool: text_attr("generationTool"),
        generation_date_and_time: text_attr("generationDateAndTime"),
        variable_naming_convention: text_attr("variableNamingConvention"),
        ..ModelDescription::default()
    })
}

/// `<UnitDefinitions>` of `root`, the same in FMI 2.0 and 3.0.
pub(crate) fn read_unit_definitions(
    root: &Element,
    md: &mut ModelDescription,
) -> Result<(), ReadError> {
    if let Some(units) = root.child("UnitDefinitions") {
        for u in units.children_named("Unit") {
            md.unit_definitions.push(read_unit(u)?);
        }
    }
    Ok(())
}

/// `<LogCategories>` and `<DefaultExperiment>` of `root`, the same in FMI 2.0 and 3.0.
pub(crate) fn read_log_categories_and_experiment(
    root: &Element,
    md: &mut ModelDescription,
) -> Result<(), ReadError> {
    if let Some(cats) = root.child("LogCategories") {
        for c in cats.children_named("Category") {
            md.log_categories.push(LogCategory {
                name: c.required("name")?.to_string(),
                description: c.attr("description").map(str::to_string),
            });
        }
    }
    if let Some(de) = root.child("DefaultExperiment") {
        md.default_experiment = Some(DefaultExperiment {
            start_time: de.double("startTime")?,
            stop_time: de.double("stopTime")?,
            tolerance: de.double("tolerance")?,
            step_size: de.double("stepSize")?,
        });
    }
    Ok(())
}

fn read_unit(u: &Element) -> Result<Unit, ReadError> {
    let base_unit = match u.child("BaseUnit") {
        None => None,
        Some(b) => {
            let exp = |k: &str| -> Result<i32, ReadError> { Ok(b.parsed(k)?.unwrap_or(0)) };
            Some(BaseUnit {
                kg: exp("kg")?,
                m: exp("m")?,
                s: exp("s")?,
                a: exp("A")?,
                k: exp("K")?,
                mol: exp("mol")?,
                cd: exp("cd")?,
                rad: exp("rad")?,
                factor: b.double("factor")?.unwrap_or(1.0),
                offset: b.double("offset")?.unwrap_or(0.0),
            })
        }
    };
    let mut display_units = Vec::new();
    for d in u.children_named("DisplayUnit") {
        display_units.push(DisplayUnit {
            name: d.required("name")?.to_string(),
            factor: d.double("factor")?.unwrap_or(1.0),
            offset: d.double("offset")?.unwrap_or(0.0),
        });
    }
    Ok(Unit {
        name: u.required("name")?.to_string(),
        base_unit,
        display_units,
    })
}

fn type_element(parent: &Element) -> Result<(&Element, VariableType), ReadError> {
    for c in &parent.children {
        let kind = match c.name.as_str() {
            "Real" => VariableType::Real,
            "Integer" => VariableType::Integer,
            "Boolean" => VariableType::Boolean,
            "String" => VariableType::String,
            "Enumeration" => VariableType::Enumeration,
            _ => continue,
        };
        return Ok((c, kind));
    }
    Err(parent.error(
        None,
        "has no type element (Real, Integer, Boolean, String or Enumeration)",
    ))
}

fn read_simple_type(t: &Element) -> Result<SimpleType, ReadError> {
    let (e, kind) = type_element(t)?;
    let (min, max, nominal) = bounds(e, kind)?;
    Ok(SimpleType {
        name: t.required("name")?.to_string(),
        description: t.attr("description").map(str::to_string),
        kind,
        quantity: e.attr("quantity").map(str::to_string),
        unit: e.attr("unit").map(str::to_string),
        display_unit: e.attr("displayUnit").map(str::to_string),
        min,
        max,
        nominal,
    })
}

/// min, max and nominal.
pub(crate) type Bounds = (Option<f64>, Option<f64>, Option<f64>);

/// min, max and nominal of a type element, as the type allows them.
pub(crate) fn bounds(e: &Element, kind: VariableType) -> Result<Bounds, ReadError> {
    Ok(match kind {
        VariableType::Real => (e.double("min")?, e.double("max")?, e.double("nominal")?),
        VariableType::Integer | VariableType::Enumeration => (
            e.parsed::<i64>("min")?.map(|x| x as f64),
            e.parsed::<i64>("max")?.map(|x| x as f64),
            None,
        ),
        _ => (None, None, None),
    })
}

/// Fills what a variable leaves out from its declaredType: the type's attributes are the
/// defaults (FMI 2.0, section 2.2.7). Tools export most units this way.
pub(crate) fn inherit(
    v: &mut ScalarVariable,
    types: &HashMap<&str, &SimpleType>,
    at: &Element,
) -> Result<(), ReadError> {
    let Some(name) = &v.declared_type else {
        return Ok(());
    };
    let Some(t) = types.get(name.as_str()) else {
        return Err(at.error(
            Some("declaredType"),
            format!(
                "\"{name}\" (variable \"{}\") is not a SimpleType of TypeDefinitions",
                v.name
            ),
        ));
    };
    if t.kind != v.kind {
        return Err(at.error(
            Some("declaredType"),
            format!(
                "\"{name}\" is a type of {} variables, but \"{}\" is a {}",
                t.kind.element(),
                v.name,
                v.kind.element()
            ),
        ));
    }
    let or = |own: &mut Option<String>, default: &Option<String>| {
        if own.is_none() {
            own.clone_from(default);
        }
    };
    or(&mut v.quantity, &t.quantity);
    or(&mut v.unit, &t.unit);
    or(&mut v.display_unit, &t.display_unit);
    v.min = v.min.or(t.min);
    v.max = v.max.or(t.max);
    v.nominal = v.nominal.or(t.nominal);
    Ok(())
}

fn read_variable(v: &Element) -> Result<ScalarVariable, ReadError> {
    let name = v.required("name")?.to_string();
    let value_reference: u32 = v
        .parsed("valueReference")?
        .ok_or_else(|| v.error(Some("valueReference"), "required attribute is missing"))?;
    let causality = v.parsed("causality")?.unwrap_or(Causality::Local);
    let variability = v.parsed("variability")?.unwrap_or(Variability::Continuous);
    let initial = v.parsed("initial")?;
    let (e, kind) = type_element(v)?;
    let (min, max, nominal) = bounds(e, kind)?;
    if let Some(start) = e.attr("start") {
        let ok = match kind {
            VariableType::Real => parse_double(start).is_some(),
            VariableType::Integer | VariableType::Enumeration => {
                start.trim().parse::<i64>().is_ok()
            }
            VariableType::Boolean => matches!(start.trim(), "true" | "false" | "1" | "0"),
            VariableType::String => true,
        };
        if !ok {
            return Err(e.error(
                Some("start"),
                format!(
                    "\"{start}\" is not a valid {} value (variable \"{name}\")",
                    kind.element()
                ),
            ));
        }
    }
    Ok(ScalarVariable {
        value_reference,
        description: v.attr("description").map(str::to_string),
        causality,
        variability,
        initial,
        can_handle_multiple_set_per_time_instant: v
            .boolean("canHandleMultipleSetPerTimeInstant")?,
        kind,
        declared_type: e.attr("declaredType").map(str::to_string),
        quantity: e.attr("quantity").map(str::to_string),
        unit: e.attr("unit").map(str::to_string),
        display_unit: e.attr("displayUnit").map(str::to_string),
        min,
        max,
        nominal,
        start: e.attr("start").map(str::to_string),
        derivative: e.parsed("derivative")?,
        reinit: e.boolean("reinit")?,
        name,
    })
}

fn read_unknowns(parent: Option<&Element>, n_variables: usize) -> Result<Vec<Unknown>, ReadError> {
    let Some(parent) = parent else {
        return Ok(Vec::new());
    };
    let in_range = |u: &Element, key: &str, i: u32| {
        if i == 0 || i as usize > n_variables {
            Err(u.error(
                Some(key),
                format!("index {i} is outside ModelVariables (1 to {n_variables})"),
            ))
        } else {
            Ok(())
        }
    };
    let mut out = Vec::new();
    for u in parent.children_named("Unknown") {
        let index: u32 = u
            .parsed("index")?
            .ok_or_else(|| u.error(Some("index"), "required attribute is missing"))?;
        in_range(u, "index", index)?;
        let dependencies: Option<Vec<u32>> = u.list("dependencies")?;
        for &d in dependencies.iter().flatten() {
            in_range(u, "dependencies", d)?;
        }
        let dependencies_kind: Option<Vec<DependencyKind>> = u.list("dependenciesKind")?;
        if let (Some(d), Some(k)) = (&dependencies, &dependencies_kind) {
            if d.len() != k.len() {
                return Err(u.error(
                    Some("dependenciesKind"),
                    format!("has {} entries but dependencies has {}", k.len(), d.len()),
                ));
            }
        }
        out.push(Unknown {
            index,
            dependencies,
            dependencies_kind,
        });
    }
    Ok(out)
}

fn read_model_structure(ms: &Element, n: usize) -> Result<ModelStructure, ReadError> {
    Ok(ModelStructure {
        outputs: read_unknowns(ms.child("Outputs"), n)?,
        derivatives: read_unknowns(ms.child("Derivatives"), n)?,
        initial_unknowns: read_unknowns(ms.child("InitialUnknowns"), n)?,
        event_indicators: Vec::new(),
    })
}
