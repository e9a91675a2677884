//! The system of a scenario as an SSP 1.0 package: `SystemStructure.ssd` with the components,
//! their connectors, their parameter sets and the connections, and the FMUs under `resources/`.
//!
//! The scenario's external signals become components too: instances of HeliSignal.fmu (the
//! signal source of this repository, a table signal's CSV in its own copy's `resources/`),
//! connected to the inputs they drive, so that every SSP tool runs the whole scenario.
//! SSP 1.0 has no place for the harness's timing, records and summary; they travel in an
//! annotation (`org.heli-fmu.scenario`, the scenario's TOML without its FMUs, connections and
//! signals), which other tools ignore and `heli run` reads back.
use anyhow::anyhow;

use crate::archive::{self, Budget, Extracted};
use crate::described::Described;
use crate::scenario::{Given, Scenario, Value};
use model_description::{format_f64, VariableType};
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
use quick_xml::Writer;
use std::collections::BTreeMap;
use std::io::Write as _;
use std::path::{Path, PathBuf};

const SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
const SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
const SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
const ANNOTATION: &str = "org.heli-fmu.scenario";
/// The name of each component's parameter set (ecospy selects parameter sets by name).
pub const PARAMETER_SET: &str = "initialValues";

type W = Writer<Vec<u8>>;

fn start(w: &mut W, name: &str, attrs: &[(&str, &str)], empty: bool) {
    let mut e = BytesStart::new(name);
    for (k, v) in attrs {
        e.push_attribute((*k, *v));
    }
    w.write_event(if empty {
        Event::Empty(e)
    } else {
        Event::Start(e)
    })
    .expect("writes to memory");
}

fn end(w: &mut W, name: &str) {
    w.write_event(Event::End(BytesEnd::new(name)))
        .expect("writes to memory");
}

fn type_element(kind: VariableType) -> &'static str {
    match kind {
        VariableType::Real => "ssc:Real",
        VariableType::Integer => "ssc:Integer",
        VariableType::Boolean => "ssc:Boolean",
        VariableType::String => "ssc:String",
        VariableType::Enumeration => "ssc:Integer",
    }
}

/// The scenario's TOML without what the SSD itself says (FMUs, connections, signals); without
/// a record list, the one the scenario records (every output of its own FMUs, not those of
/// the signal sources).
fn annotation_toml(text: &str, system: &Described) -> anyhow::Result<String> {
    let mut table: toml::Table = toml::from_str(text).map_err(anyhow::Error::from)?;
    table.remove("fmu");
    table.remove("connection");
    table.remove("input");
    let record = table
        .get("record")
        .and_then(|r| r.as_array())
        .is_some_and(|r| !r.is_empty());
    if !record {
        let names = system
            .recorded
            .iter()
            .map(|v| {
                toml::Value::String(format!("{}.{}", system.members[v.member].name, v.var.name))
            })
            .collect();
        table.insert("record".into(), toml::Value::Array(names));
    }
    toml::to_string(&table).map_err(anyhow::Error::from)
}

/// The model identifier of the signal source FMU.
pub const SIGNAL_FMU: &str = "HeliSignal";

/// A signal source of the package: its component name, its FMU in the package, its
/// parameters, and the input it drives.
struct SignalComponent {
    name: String,
    source: String,
    parameters: Vec<(&'static str, Given)>,
    to: (String, String),
    /// A table signal's CSV file, which its copy of the FMU carries as resources/table.csv.
    table: Option<PathBuf>,
}

impl SignalComponent {
    /// Its parameters as (name, value as text, SSV element).
    fn values(&self) -> Vec<(String, String, String)> {
        self.parameters
            .iter()
            .map(|(name, value)| {
                let kind = match value {
                    Given::Integer(_) => VariableType::Integer,
                    Given::Boolean(_) => VariableType::Boolean,
                    _ => VariableType::Real,
                };
                let (text, element) = parameter_value(value, kind);
                (name.to_string(), text, element)
            })
            .collect()
    }
}

/// The position of column `name` in the header of CSV `file`.
fn column_index(file: &Path, name: &str) -> anyhow::Result<i64> {
    let mut r = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(file)
        .map_err(|e| anyhow!("{}: {e}", file.display()))?;
    let headers = r
        .headers()
        .map_err(|e| anyhow!("{}: {e}", file.display()))?;
    headers
        .iter()
        .position(|h| h == name)
        .map(|i| i as i64)
        .ok_or_else(|| anyhow!("{}: no column \"{name}\"", file.display()))
}

/// An FMU file as the package carries it: the file, and for a component's own copy the table
/// and the start values it carries (resources/table.csv, resources/start_values.txt and the
/// start attributes of its modelDescription.xml).
#[derive(Debug, Clone)]
struct Packed {
    from: PathBuf,
    table: Option<PathBuf>,
    starts: Vec<(String, String)>,
}

/// The signal sources of scenario `s`, each with its own copy of HeliSignal.fmu.
fn signal_components(s: &Scenario, system: &Described) -> anyhow::Result<Vec<SignalComponent>> {
    use crate::scenario::Signal;
    let mut taken: std::collections::BTreeSet<String> =
        system.members.iter().map(|m| m.name.clone()).collect();
    let mut components = Vec::new();
    for (i, (inp, to)) in s
        .inputs
        .iter()
        .zip(system.inputs.iter().map(|(to, _)| to))
        .enumerate()
    {
        let member = &system.members[to.member].name;
        if to.var.kind != VariableType::Real {
            return Err(anyhow!(
                "input {} (-> {}): {SIGNAL_FMU} drives Real inputs, and {} is {:?}; \
                 the package cannot carry this signal",
                i + 1,
                inp.to,
                inp.to,
                to.var.kind
            ));
        }
        let mut name = format!("signal_{member}_{}", to.var.name).replace('.', "_");
        while !taken.insert(name.clone()) {
            name.push('_');
        }
        // Each signal its own copy, which carries its shape (and table) itself.
        let source = format!("resources/{name}/{SIGNAL_FMU}.fmu");
        let mut columns = (0, 0);
        let mut table = None;
        if let Signal::Table {
            path, time, column, ..
        } = &inp.signal
        {
            let file = s.resolve(path);
            table = Some(file.clone());
            let index = |c: &str| {
                column_index(&file, c).map_err(|e| anyhow!("input {} (-> {}): {e}", i + 1, inp.to))
            };
            columns = (index(time)? as i32, index(column)? as i32);
        }
        let shape = inp.signal.shape(&s.dir, false).map_err(|e| anyhow!(e))?;
        let parameters = heli_signal::parameters(&shape, columns)
            .into_iter()
            .map(|(name, p)| {
                let given = match p {
                    heli_signal::Parameter::Real(x) => Given::Real(x),
                    heli_signal::Parameter::Integer(k) => Given::Integer(k),
                    heli_signal::Parameter::Boolean(b) => Given::Boolean(b),
                };
                (name, given)
            })
            .collect();
        components.push(SignalComponent {
            name,
            source,
            parameters,
            to: (member.clone(), to.var.name.clone()),
            table,
        });
    }
    Ok(components)
}

/// A parameter's value as SSV writes it, and its element.
fn parameter_value(value: &Given, kind: VariableType) -> (String, String) {
    let text = match value {
        Given::Real(x) => format_f64(*x),
        Given::Integer(i) => i.to_string(),
        Given::Boolean(b) => b.to_string(),
        Given::Text(t) => t.clone(),
    };
    (text, type_element(kind).replace("ssc:", "ssv:"))
}

/// A component's parameter set, with the FMU's variable names.
fn parameter_set(w: &mut W, parameters: &[(String, String, String)]) {
    start(w, "ssd:ParameterBindings", &[], false);
    start(w, "ssd:ParameterBinding", &[], false);
    start(w, "ssd:ParameterValues", &[], false);
    start(
        w,
        "ssv:ParameterSet",
        &[("version", "1.0"), ("name", PARAMETER_SET)],
        false,
    );
    start(w, "ssv:Parameters", &[], false);
    for (name, text, element) in parameters {
        start(w, "ssv:Parameter", &[("name", name)], false);
        start(w, element, &[("value", text)], true);
        end(w, "ssv:Parameter");
    }
    end(w, "ssv:Parameters");
    end(w, "ssv:ParameterSet");
    end(w, "ssd:ParameterValues");
    end(w, "ssd:ParameterBinding");
    end(w, "ssd:ParameterBindings");
}

/// Writes the described system (its scenario read from `scenario_file`) as an SSP package
/// `to`; its signals are instances of `signal_fmu` (HeliSignal.fmu; needed only if there are
/// signals). No FMU is loaded.
pub fn export(
    system: &Described,
    scenario_file: &Path,
    signal_fmu: &Path,
    to: &Path,
) -> anyhow::Result<()> {
    // SSP 1.0's components are FMUs of FMI 1.0 and 2.0 (its connectors have their types:
    // Real, Integer, Boolean, String); FMI 3.0 components come with SSP 2.0.
    if let Some(m) = system.members.iter().find(|m| m.description.fmi3.is_some()) {
        let twin = m
            .description
            .path
            .to_string_lossy()
            .replace("-fmi3.fmu", ".fmu");
        let hint = if twin.ends_with(".fmu")
            && Path::new(&twin).is_file()
            && twin != m.description.path.to_string_lossy()
        {
            format!(": give the package its FMI 2.0 twin {twin}")
        } else {
            ": give the package an FMI 2.0 export of the model".into()
        };
        return Err(anyhow!(
            "[[fmu]] \"{}\" is an FMI 3.0 FMU ({}), and SSP 1.0, the version heli ssp writes, \
             takes FMUs of FMI 1.0 and 2.0 (FMI 3.0 components come with SSP 2.0){hint}",
            m.name,
            m.description.path.display()
        ));
    }
    let signals = signal_components(&system.scenario, system)?;
    if !signals.is_empty() && !signal_fmu.is_file() {
        return Err(anyhow!(
            "the scenario's signals become instances of {SIGNAL_FMU}.fmu, and {} is not a file \
             (heli dist builds it; heli ssp --signal-fmu names another)",
            signal_fmu.display()
        ));
    }
    let (ssd, mut sources) = system_structure(system, scenario_file, &signals)?;
    for g in &signals {
        let starts = g
            .values()
            .into_iter()
            .map(|(name, text, _)| (name, text))
            .collect();
        sources.insert(
            g.source.clone(),
            Packed {
                from: signal_fmu.to_path_buf(),
                table: g.table.clone(),
                starts,
            },
        );
    }
    write_package(to, &ssd, &sources)
}

/// SystemStructure.ssd of the system, and the FMU files its members' components name (by
/// their paths in the package).
fn system_structure(
    system: &Described,
    scenario_file: &Path,
    signals: &[SignalComponent],
) -> anyhow::Result<(Vec<u8>, BTreeMap<String, Packed>)> {
    let s = &*system.scenario;
    let name = scenario_file
        .file_stem()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "system".into());
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))
        .expect("memory");
    start(
        &mut w,
        "ssd:SystemStructureDescription",
        &[
            ("xmlns:ssd", SSD),
            ("xmlns:ssc", SSC),
            ("xmlns:ssv", SSV),
            ("version", "1.0"),
            ("name", &name),
        ],
        false,
    );
    start(&mut w, "ssd:System", &[("name", &name)], false);
    start(&mut w, "ssd:Elements", &[], false);
    let mut sources: BTreeMap<String, Packed> = BTreeMap::new();
    for (spec, m) in s.fmus.iter().zip(&system.members) {
        let (source, packed) = fmu_component(&mut w, spec, m, system, signals)?;
        sources.insert(source, packed);
    }
    for g in signals {
        signal_component(&mut w, g);
    }
    end(&mut w, "ssd:Elements");
    connections(&mut w, system, signals);
    end(&mut w, "ssd:System");
    start(
        &mut w,
        "ssd:DefaultExperiment",
        &[
            ("startTime", &format_f64(s.start)),
            ("stopTime", &format_f64(s.stop)),
        ],
        true,
    );
    let text = crate::input::read_text(scenario_file, crate::input::MAX_TEXT)?;
    start(&mut w, "ssd:Annotations", &[], false);
    start(&mut w, "ssc:Annotation", &[("type", ANNOTATION)], false);
    start(
        &mut w,
        "heli:Scenario",
        &[
            ("xmlns:heli", "urn:heli-fmu:scenario"),
            ("toml", &annotation_toml(&text, system)?),
        ],
        true,
    );
    end(&mut w, "ssc:Annotation");
    end(&mut w, "ssd:Annotations");
    end(&mut w, "ssd:SystemStructureDescription");
    Ok((w.into_inner(), sources))
}

/// The component of member `m` (its FMU's path in the package, and what goes there): its
/// connectors and its parameter set. A member with parameters whose FMU reads
/// resources/start_values.txt (made by fmi-export) gets its own copy that carries them.
fn fmu_component(
    w: &mut W,
    spec: &crate::scenario::FmuSpec,
    m: &crate::described::Member,
    system: &Described,
    signals: &[SignalComponent],
) -> anyhow::Result<(String, Packed)> {
    let file = m
        .description
        .path
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    // The parameters as (name, text, SSV element), for the parameter set and the copy alike.
    let mut values = Vec::new();
    for (pname, value) in &spec.parameters {
        let v = m
            .description
            .variable(pname)
            .expect("checked when the system was described");
        let (text, element) = parameter_value(&value.for_type(v.kind)?, v.kind);
        values.push((pname.clone(), text, element));
    }
    let carries = !values.is_empty() && reads_start_values(&m.description.md);
    let source = if carries {
        format!("resources/{}/{file}", m.name)
    } else {
        format!("resources/{file}")
    };
    start(
        w,
        "ssd:Component",
        &[
            ("name", &m.name),
            ("type", "application/x-fmu-sharedlibrary"),
            ("source", &source),
        ],
        false,
    );
    start(w, "ssd:Connectors", &[], false);
    // Every output, but only the inputs that a connection drives: SSP needs no more, and
    // fmpy.ssp (0.3.32) wires an unconnected input connector to the previous connection's
    // source.
    let connected = |name: &str| {
        system
            .links
            .iter()
            .any(|l| system.members[l.to.member].name == m.name && l.to.var.name == name)
            || signals.iter().any(|g| g.to.0 == m.name && g.to.1 == name)
    };
    for v in m.description.md.model_variables.iter().filter(|v| {
        v.causality == model_description::Causality::Output
            || (v.causality == model_description::Causality::Input && connected(&v.name))
    }) {
        let kind = if v.causality == model_description::Causality::Input {
            "input"
        } else {
            "output"
        };
        start(
            w,
            "ssd:Connector",
            &[("name", &v.name), ("kind", kind)],
            false,
        );
        start(w, type_element(v.kind), &[], true);
        end(w, "ssd:Connector");
    }
    end(w, "ssd:Connectors");
    if !values.is_empty() {
        parameter_set(w, &values);
    }
    end(w, "ssd:Component");
    let packed = Packed {
        from: m.description.path.clone(),
        table: None,
        starts: if carries {
            values
                .into_iter()
                .map(|(name, text, _)| (name, text))
                .collect()
        } else {
            Vec::new()
        },
    };
    Ok((source, packed))
}

/// Whether an FMU sets the start values of its resources/start_values.txt itself: those that
/// fmi-export made.
fn reads_start_values(md: &model_description::ModelDescription) -> bool {
    md.generation_tool
        .as_deref()
        .is_some_and(|t| t.starts_with("fmi-export "))
}

/// The component of signal `g`: an instance of HeliSignal.fmu with the signal's parameters.
fn signal_component(w: &mut W, g: &SignalComponent) {
    start(
        w,
        "ssd:Component",
        &[
            ("name", &g.name),
            ("type", "application/x-fmu-sharedlibrary"),
            ("source", &g.source),
        ],
        false,
    );
    start(w, "ssd:Connectors", &[], false);
    start(
        w,
        "ssd:Connector",
        &[("name", "y"), ("kind", "output")],
        false,
    );
    start(w, "ssc:Real", &[], true);
    end(w, "ssd:Connector");
    end(w, "ssd:Connectors");
    parameter_set(w, &g.values());
    end(w, "ssd:Component");
}

/// The connections: each signal to the input it drives, then the scenario's.
fn connections(w: &mut W, system: &Described, signals: &[SignalComponent]) {
    if system.links.is_empty() && signals.is_empty() {
        return;
    }
    start(w, "ssd:Connections", &[], false);
    for g in signals {
        start(
            w,
            "ssd:Connection",
            &[
                ("startElement", &g.name),
                ("startConnector", "y"),
                ("endElement", &g.to.0),
                ("endConnector", &g.to.1),
            ],
            true,
        );
    }
    for l in &system.links {
        let (a, b) = (
            &system.members[l.from.member].name,
            &system.members[l.to.member].name,
        );
        start(
            w,
            "ssd:Connection",
            &[
                ("startElement", a),
                ("startConnector", &l.from.var.name),
                ("endElement", b),
                ("endConnector", &l.to.var.name),
            ],
            true,
        );
    }
    end(w, "ssd:Connections");
}

/// Writes the package: the SSD and the FMUs, each component's own copy with what it carries.
fn write_package(to: &Path, ssd: &[u8], sources: &BTreeMap<String, Packed>) -> anyhow::Result<()> {
    // Written next to `to` and renamed when complete: a failed export leaves no partial
    // package and keeps an older one.
    // As `heli run --out`: the package's folder is made if it is missing.
    let file = crate::results::temporary_beside(to)?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    let mut put = |name: &str, bytes: &[u8]| -> anyhow::Result<()> {
        zip.start_file(name, opts).map_err(anyhow::Error::from)?;
        zip.write_all(bytes).map_err(anyhow::Error::from)
    };
    put("SystemStructure.ssd", ssd)?;
    for (name, packed) in sources {
        let bytes =
            std::fs::read(&packed.from).map_err(|e| anyhow!("{}: {e}", packed.from.display()))?;
        if packed.table.is_none() && packed.starts.is_empty() {
            put(name, &bytes)?;
        } else {
            put(
                name,
                &carrying(&bytes, packed).map_err(|e| anyhow!("{name}: {e}"))?,
            )?;
        }
    }
    let file = zip.finish().map_err(anyhow::Error::from)?;
    file.persist(to)
        .map_err(|e| anyhow!("cannot write {}: {}", to.display(), e.error))?;
    Ok(())
}

/// The FMU archive `fmu` carrying `packed`'s table as resources/table.csv and its start values
/// as resources/start_values.txt and as the start attributes of its modelDescription.xml (so
/// that the description says what the copy starts with).
fn carrying(fmu: &[u8], packed: &Packed) -> anyhow::Result<Vec<u8>> {
    let table = match &packed.table {
        Some(t) => Some(std::fs::read(t).map_err(|e| anyhow!("{}: {e}", t.display()))?),
        None => None,
    };
    let mut archive =
        zip::ZipArchive::new(std::io::Cursor::new(fmu)).map_err(anyhow::Error::from)?;
    let mut out = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    let start_values = format!("resources/{}", fmi_export::start_values::FILE);
    for i in 0..archive.len() {
        let mut entry = archive.by_index(i).map_err(anyhow::Error::from)?;
        let name = entry.name().to_string();
        if name == "modelDescription.xml" && !packed.starts.is_empty() {
            let mut text = String::new();
            std::io::Read::read_to_string(&mut entry, &mut text)
                .map_err(|e| anyhow!("modelDescription.xml: {e}"))?;
            let mut md = model_description::from_xml(&text)
                .map_err(|e| anyhow!("modelDescription.xml: {e}"))?;
            for (vname, value) in &packed.starts {
                if let Some(v) = md.model_variables.iter_mut().find(|v| v.name == *vname) {
                    if v.initial != Some(model_description::Initial::Calculated) {
                        v.start = Some(value.clone());
                    }
                }
            }
            out.start_file("modelDescription.xml", opts)
                .map_err(anyhow::Error::from)?;
            out.write_all(model_description::to_xml(&md).as_bytes())
                .map_err(anyhow::Error::from)?;
        } else if (name == "resources/table.csv" && table.is_some())
            || (name == start_values && !packed.starts.is_empty())
        {
            // Replaced below.
        } else {
            out.raw_copy_file(entry).map_err(anyhow::Error::from)?;
        }
    }
    if let Some(csv) = &table {
        out.start_file("resources/table.csv", opts)
            .map_err(anyhow::Error::from)?;
        out.write_all(csv).map_err(anyhow::Error::from)?;
    }
    if !packed.starts.is_empty() {
        let mut text = String::from(
            "# Start values of this component of the package, set by the FMU at fmi2Instantiate\n",
        );
        for (name, value) in &packed.starts {
            text.push_str(&format!("{name} = {value}\n"));
        }
        out.start_file(start_values, opts)
            .map_err(anyhow::Error::from)?;
        out.write_all(text.as_bytes())
            .map_err(anyhow::Error::from)?;
    }
    Ok(out.finish().map_err(anyhow::Error::from)?.into_inner())
}

/// An SSP read back: the scenario and the folder it was extracted to (removed on drop).
pub struct Loaded {
    pub scenario: Scenario,
    pub extracted: Extracted,
}

fn local(name: &[u8]) -> String {
    let n = String::from_utf8_lossy(name);
    n.rsplit(':').next().unwrap_or(&n).to_string()
}

/// Reads an SSP package: its components, connections and parameter set, and the harness's
/// annotation for timing, signals, records and summary (without it: DefaultExperiment's
/// start and stop, 1000 steps, every output recorded).
pub fn load(path: &Path) -> anyhow::Result<Loaded> {
    let extracted = archive::extract(path, &mut Budget::default())?;
    let ssd_path = extracted.path().join("SystemStructure.ssd");
    let text = crate::input::read_text(&ssd_path, crate::input::MAX_TEXT)
        .map_err(|e| anyhow!("{}: no readable SystemStructure.ssd: {e}", path.display()))?;
    let mut r = quick_xml::Reader::from_str(&text);
    r.config_mut().trim_text(true);
    let (mut components, mut connections, mut parameters) = (Vec::new(), Vec::new(), Vec::new());
    let (mut start_time, mut stop_time, mut toml_text) = (0.0, None, None);
    let mut parameter: Option<String> = None;
    // Parameters inside a component are named as its variables; at the system level, as
    // instance.variable.
    let mut in_component = false;
    loop {
        let ev = r
            .read_event()
            .map_err(|e| anyhow!("{}: SystemStructure.ssd: {e}", path.display()))?;
        let (e, is_start) = match &ev {
            Event::Start(e) => (e.clone(), true),
            Event::Empty(e) => (e.clone(), false),
            Event::End(e) => {
                if local(e.name().as_ref()) == "Parameter" {
                    parameter = None;
                }
                if local(e.name().as_ref()) == "Component" {
                    in_component = false;
                }
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        let attr = |k: &str| -> Option<String> {
            e.attributes()
                .filter_map(|a| a.ok())
                .find(|a| local(a.key.as_ref()) == k)
                .and_then(|a| a.unescape_value().ok().map(|v| v.into_owned()))
        };
        match local(e.name().as_ref()).as_str() {
            "Component" => {
                components.push((
                    attr("name").unwrap_or_default(),
                    attr("source").unwrap_or_default(),
                ));
                in_component = is_start;
            }
            "Connection" => connections.push((
                attr("startElement"),
                attr("startConnector"),
                attr("endElement"),
                attr("endConnector"),
            )),
            "Parameter" => {
                parameter = attr("name").map(|n| match (in_component, components.last()) {
                    (true, Some((c, _))) => format!("{c}.{n}"),
                    _ => n,
                })
            }
            kind @ ("Real" | "Integer" | "Boolean" | "String") if parameter.is_some() => {
                let v = attr("value").ok_or_else(|| {
                    anyhow!("{}: parameter {:?} has no value", path.display(), parameter)
                })?;
                let bad = || {
                    anyhow!(
                        "{}: parameter {:?} = \"{v}\" is not a {kind} value",
                        path.display(),
                        parameter
                    )
                };
                let value = match kind {
                    "Real" => Value::Float(v.parse().map_err(|_| bad())?),
                    "Integer" => Value::Integer(v.parse().map_err(|_| bad())?),
                    "Boolean" => match v.as_str() {
                        "true" | "1" => Value::Bool(true),
                        "false" | "0" => Value::Bool(false),
                        _ => return Err(bad()),
                    },
                    _ => Value::Text(v.clone()),
                };
                parameters.push((parameter.clone().expect("checked"), value));
            }
            "DefaultExperiment" => {
                start_time = attr("startTime")
                    .and_then(|v| v.parse().ok())
                    .unwrap_or(0.0);
                stop_time = attr("stopTime").and_then(|v| v.parse().ok());
            }
            "Scenario" => toml_text = attr("toml"),
            _ => {}
        }
    }
    let mut scenario: toml::Table = match toml_text {
        Some(text) => toml::from_str(&text)
            .map_err(|e| anyhow!("{}: the scenario annotation: {e}", path.display()))?,
        None => {
            let stop = stop_time.unwrap_or(1.0);
            toml::Table::from_iter([
                ("start".to_string(), toml::Value::Float(start_time)),
                ("stop".to_string(), toml::Value::Float(stop)),
                (
                    "step".to_string(),
                    toml::Value::Float((stop - start_time) / 1000.0),
                ),
            ])
        }
    };
    // The FMUs, their parameters and the connections, from the SSD.
    let mut fmus = Vec::new();
    for (name, source) in &components {
        let prefix = format!("{name}.");
        let values: toml::Table = parameters
            .iter()
            .filter_map(|(p, v)| p.strip_prefix(&prefix).map(|rest| (rest, v)))
            .map(|(p, v)| {
                let value = match v {
                    Value::Bool(b) => toml::Value::Boolean(*b),
                    Value::Integer(i) => toml::Value::Integer(*i),
                    Value::Float(x) => toml::Value::Float(*x),
                    Value::Text(t) => toml::Value::String(t.clone()),
                };
                (p.to_string(), value)
            })
            .collect();
        fmus.push(toml::Value::Table(toml::Table::from_iter([
            ("name".to_string(), toml::Value::String(name.clone())),
            ("path".to_string(), toml::Value::String(source.clone())),
            ("parameters".to_string(), toml::Value::Table(values)),
        ])));
    }
    let mut links = Vec::new();
    for (a, ac, b, bc) in &connections {
        let (Some(a), Some(ac), Some(b), Some(bc)) = (a, ac, b, bc) else {
            return Err(anyhow!(
                "{}: connections to the system's own connectors are not supported",
                path.display()
            ));
        };
        links.push(toml::Value::Table(toml::Table::from_iter([
            ("from".to_string(), toml::Value::String(format!("{a}.{ac}"))),
            ("to".to_string(), toml::Value::String(format!("{b}.{bc}"))),
        ])));
    }
    scenario.insert("fmu".into(), toml::Value::Array(fmus));
    if !links.is_empty() {
        scenario.insert("connection".into(), toml::Value::Array(links));
    }
    let toml_body = toml::to_string(&scenario).map_err(anyhow::Error::from)?;
    let scenario_path = extracted.path().join("scenario.toml");
    std::fs::write(&scenario_path, toml_body).map_err(anyhow::Error::from)?;
    let scenario = Scenario::load(&scenario_path)
        .map_err(|e| anyhow!("{} (as read from the SSP): {e}", path.display()))?;
    // Everything the package names is inside it.
    let inside = |what: &str, p: &Path| -> anyhow::Result<()> {
        match archive::safe_relative(&p.to_string_lossy()) {
            Some(_) => Ok(()),
            None => Err(anyhow!(
                "{}: {what} \"{}\" is outside the package (an absolute path or \"..\")",
                path.display(),
                p.display()
            )),
        }
    };
    for f in &scenario.fmus {
        inside(&format!("component \"{}\" source", f.name), &f.path)?;
    }
    for inp in &scenario.inputs {
        if let crate::scenario::Signal::Table { path: table, .. } = &inp.signal {
            inside(&format!("the table of the input to {}", inp.to), table)?;
        }
    }
    Ok(Loaded {
        scenario,
        extracted,
    })
}
