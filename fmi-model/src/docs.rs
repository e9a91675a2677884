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
/// and time given as the second or now; exits 2 on a usage error, 1 if it cannot write.
pub fn describe_main<M: Model>(template: &str) -> std::process::ExitCode {
    let program = std::env::args().next().unwrap_or_else(|| "describe".into());
    let Some(dir) = std::env::args().nth(1) else {
        eprintln!("usage: {program} <folder> [generationDateAndTime]");
        return std::process::ExitCode::from(2);
    };
    let date = std::env::args().nth(2).unwrap_or_else(utc_now);
    match write_fmu_files::<M>(dir.as_ref(), template, &date) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{program}: cannot write the FMU files into {dir}: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
