//! The files of an FMU that come from its variable table: modelDescription.xml and the
//! variable reference of documentation/index.html.

use crate::description::{model_description, start_value};
use crate::model::Model;

/// Escapes text for HTML.
pub fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// An HTML table of every variable: name, value reference, causality, variability, type,
/// unit, start, range and description.
pub fn variable_table<M: Model>() -> String {
    let m = M::default();
    let mut out = String::from(
        "<table>\n<thead><tr><th>name</th><th>vr</th><th>causality</th><th>variability</th>\
         <th>type</th><th>unit</th><th>start</th><th>range</th><th>description</th></tr></thead>\n<tbody>\n",
    );
    for v in M::variables() {
        let start = start_value(v, &m).unwrap_or_else(|| "&mdash;".to_string());
        let range = if v.min.is_none() && v.max.is_none() {
            String::new()
        } else {
            v.range_text()
        };
        out.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{:?}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            v.name,
            v.value_reference,
            v.causality,
            v.variability,
            v.kind(),
            html_escape(v.unit),
            start,
            range,
            html_escape(v.description)
        ));
    }
    out.push_str("</tbody>\n</table>\n");
    out
}

/// Writes `modelDescription.xml` and `documentation/index.html` of model `M` into `dir`.
///
/// `template` is the model's own documentation page; `{{variables}}`, `{{guid}}`,
/// `{{identifier}}` and `{{version}}` in it are replaced with what the table says.
pub fn write_fmu_files<M: Model>(
    dir: &std::path::Path,
    template: &str,
    generation_date_and_time: &str,
) -> std::io::Result<()> {
    let md = model_description::<M>(generation_date_and_time).map_err(std::io::Error::other)?;
    let problems = model_description::problems(&md);
    if !problems.is_empty() {
        return Err(std::io::Error::other(format!(
            "the variable table breaks FMI 2.0: {}",
            problems.join("; ")
        )));
    }
    std::fs::create_dir_all(dir.join("documentation"))?;
    std::fs::write(
        dir.join("modelDescription.xml"),
        model_description::to_xml(&md),
    )?;
    let page = template
        .replace("{{variables}}", &variable_table::<M>())
        .replace("{{guid}}", &md.guid)
        .replace("{{identifier}}", M::INFO.identifier)
        .replace("{{version}}", M::INFO.version);
    std::fs::write(dir.join("documentation").join("index.html"), page)
}

/// What the FMI 3.0 build of an FMU says before the model's own page, which speaks of the
/// FMI 2.0 functions: the same behaviour under FMI 3.0's names, and what the build offers.
const FMI3_NOTE: &str =
    "<p><strong>This is the FMI 3.0 build</strong> of {{identifier}}: the same \
shared library as its FMI 2.0 FMU, through the functions of <code>fmi3Functions.h</code>. It \
offers Co-Simulation without event mode (the stops are located within each step) and, where \
the FMI 2.0 FMU does, Model Exchange with the event indicators as variables; the independent \
variable <code>time</code>, FMU states with serialization, and directional and adjoint \
derivatives where the FMI 2.0 FMU has directional ones. The page below names the FMI 2.0 \
functions: <code>fmi2SetupExperiment</code> and \
<code>fmi2EnterInitializationMode</code> are <code>fmi3EnterInitializationMode</code> here, \
<code>fmi2DoStep</code> is <code>fmi3DoStep</code>, <code>fmi2Error</code> is \
<code>fmi3Error</code> (after which the instance is Terminated), and no message is logged with \
<code>loggingOn = false</code>. The GUID is the <code>instantiationToken</code>.</p>";

/// Writes the FMI 3.0 `modelDescription.xml` and `documentation/index.html` of model `M` into
/// `dir`, as [`write_fmu_files`] does for FMI 2.0.
pub fn write_fmu_files_fmi3<M: Model>(
    dir: &std::path::Path,
    template: &str,
    generation_date_and_time: &str,
) -> std::io::Result<()> {
    let xml = crate::description::model_description_fmi3::<M>(generation_date_and_time)
        .map_err(std::io::Error::other)?;
    std::fs::create_dir_all(dir.join("documentation"))?;
    std::fs::write(dir.join("modelDescription.xml"), xml)?;
    let template = match template.find("</h1>") {
        Some(i) => format!("{}</h1>\n{FMI3_NOTE}{}", &template[..i], &template[i + 5..]),
        None => format!("{FMI3_NOTE}{template}"),
    };
    let page = template
        .replace("{{variables}}", &variable_table::<M>())
        .replace("{{guid}}", &crate::guid::<M>())
        .replace("{{identifier}}", M::INFO.identifier)
        .replace("{{version}}", M::INFO.version);
    std::fs::write(dir.join("documentation").join("index.html"), page)
}

/// The current UTC time as an xs:dateTime, e.g. "2026-12-14T04:17:36Z".
pub fn utc_now() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs() as i64)
        .unwrap_or(0);
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // Civil date from days since 1970-01-01 (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// The `main` of a describe binary: writes modelDescription.xml and documentation/index.html
/// (from `template`) into the folder given as the first argument, with the generation date
/// and time given as the second or now, for FMI 2.0, or with `--fmi3` first for FMI 3.0;
/// exits 2 on a usage error, 1 if it cannot write.
pub fn describe_main<M: Model>(template: &str) -> std::process::ExitCode {
    let mut args: Vec<String> = std::env::args().collect();
    let program = if args.is_empty() {
        "describe".to_string()
    } else {
        args.remove(0)
    };
    let fmi3 = args.first().is_some_and(|a| a == "--fmi3");
    if fmi3 {
        args.remove(0);
    }
    let Some(dir) = args.first().cloned() else {
        eprintln!("usage: {program} [--fmi3] <folder> [generationDateAndTime]");
        return std::process::ExitCode::from(2);
    };
    let date = args.get(1).cloned().unwrap_or_else(utc_now);
    let written = if fmi3 {
        write_fmu_files_fmi3::<M>(dir.as_ref(), template, &date)
    } else {
        write_fmu_files::<M>(dir.as_ref(), template, &date)
    };
    match written {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{program}: cannot write the FMU files into {dir}: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
