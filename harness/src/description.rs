//! An FMU's description: its modelDescription.xml read from the archive and checked (FMI
//! 2.0, co-simulation, unambiguous), all that a system is planned from, before any library
//! is loaded.

use crate::fmu_log;
use anyhow::anyhow;
use model_description::{AnyDescription, Fmi3CoSimulation, ModelDescription, ScalarVariable};
use std::path::{Path, PathBuf};

/// The largest modelDescription.xml read (tools write a few MB for large models).
#[cfg(feature = "import")]
const MAX_DESCRIPTION: u64 = 256 << 20;

/// Whether `s` is a C identifier, as a modelIdentifier must be.
fn is_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// An FMU as its modelDescription.xml describes it, checked (FMI 2.0, CoSimulation, an
/// unambiguous description): all that a system is planned from, before any library is loaded.
#[derive(Debug, Clone)]
pub struct Description {
    pub path: PathBuf,
    pub md: ModelDescription,
    /// An FMI 3.0 FMU: what its `<CoSimulation>` says beyond FMI 2.0's.
    pub fmi3: Option<Fmi3CoSimulation>,
}

impl Description {
    /// Reads and checks the description of the archive `path` (its table of contents checked
    /// as for extraction), without writing anything or loading its binary.
    #[cfg(feature = "import")]
    pub fn read(path: &Path) -> anyhow::Result<Description> {
        let mut checked = crate::archive::check(path, &mut crate::archive::Budget::default())?;
        let xml = checked.read("modelDescription.xml", MAX_DESCRIPTION)?;
        Description::parse(
            path,
            xml.ok_or_else(|| "the archive has no such entry".to_string()),
        )
    }

    /// The description of `path` from the contents of its modelDescription.xml, or why they
    /// could not be read.
    pub fn parse(path: &Path, xml: Result<Vec<u8>, String>) -> anyhow::Result<Description> {
        // The log is where the warnings below go.
        fmu_log::install();
        let xml =
            xml.map_err(|e| anyhow!("{}: no readable modelDescription.xml: {e}", path.display()))?;
        let xml = String::from_utf8(xml).map_err(|_| {
            anyhow!(
                "{}: modelDescription.xml is not UTF-8 text (FMI requires UTF-8)",
                path.display()
            )
        })?;
        let (md, fmi3) = match model_description::from_any_xml(&xml)
            .map_err(|e| anyhow!("{}: {e}", path.display()))?
        {
            AnyDescription::Fmi2(md) => (md, None),
            AnyDescription::Fmi3(d) => {
                let Some(cs) = d.co_simulation else {
                    let offers = match (d.md.model_exchange.is_some(), d.scheduled_execution) {
                        (true, true) => "Model Exchange and Scheduled Execution",
                        (true, false) => "Model Exchange only",
                        (false, true) => "Scheduled Execution only",
                        (false, false) => "no interface",
                    };
                    return Err(anyhow!(
                        "{}: \"{}\" is an FMI 3.0 FMU with {offers}: the harness runs \
                         Co-Simulation FMUs (Model Exchange needs the master's own integrator, \
                         Scheduled Execution its scheduler); export it for Co-Simulation",
                        path.display(),
                        d.md.model_name
                    ));
                };
                (d.md, Some(cs))
            }
        };
        let ambiguous = model_description::ambiguities(&md);
        if !ambiguous.is_empty() {
            return Err(anyhow!(
                "{}: modelDescription.xml is ambiguous: {}",
                path.display(),
                ambiguous.join("; ")
            ));
        }
        // What breaks the standard without making the FMU ambiguous: other tools load such
        // FMUs, so the harness warns and goes on.
        for p in model_description::problems(&md) {
            log::warn!(target: "heli", "{}: modelDescription.xml: {p}", path.display());
        }
        let Some(cs) = &md.co_simulation else {
            return Err(anyhow!(
                "{}: \"{}\" is not a co-simulation FMU (its modelDescription.xml has no <CoSimulation> element)",
                path.display(),
                md.model_name
            ));
        };
        if cs.needs_execution_tool {
            log::warn!(
                target: "heli",
                "{}: needsExecutionTool is true: the FMU runs inside its tool, which must be installed here",
                path.display()
            );
        }
        if !is_identifier(&cs.model_identifier) {
            return Err(anyhow!(
                "{}: modelIdentifier \"{}\" is not a plain identifier (letters, digits and '_', \
                 not starting with a digit): FMI 2.0 makes it the name of the binary, which \
                 must be inside the archive",
                path.display(),
                cs.model_identifier
            ));
        }
        Ok(Description {
            path: path.to_path_buf(),
            md,
            fmi3,
        })
    }

    /// The variable called `name`.
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.md.variable(name)
    }

    /// Whether instances of this FMU may share one loaded library (the standard lets an FMU
    /// say it cannot be instantiated twice in one process; each instance then gets its own
    /// extraction and library).
    pub fn shareable(&self) -> bool {
        shareable(&self.md)
    }
}

/// See [`Description::shareable`].
pub(crate) fn shareable(md: &ModelDescription) -> bool {
    !md.co_simulation
        .as_ref()
        .is_some_and(|cs| cs.can_be_instantiated_only_once_per_process)
}

/// The model identifier: the name of the binary (checked in [`Description::parse`]).
#[cfg(feature = "import")]
pub(crate) fn model_identifier(md: &ModelDescription) -> &str {
    md.co_simulation
        .as_ref()
        .map_or("", |cs| cs.model_identifier.as_str())
}
