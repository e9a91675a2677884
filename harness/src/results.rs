//! Writing results: CSV with a quoted header, "time" first and columns `instance.variable`
//! (the format of the FMI cross-check, read by fmpy.util.read_csv), and the lab's heli_record.csv.

use crate::scenario::LabRecord;
use std::io::Write;
use std::path::Path;

/// The recorded result of a run: `rows` holds, per recorded point, the time and then one value
/// per column.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    pub columns: Vec<String>,
    pub rows: Vec<f64>,
    /// Why the run ended before the stop time (an FMU discarded a step), if it did.
    pub ended_early: Option<String>,
}

impl Run {
    /// The number of values per row (time included).
    pub fn width(&self) -> usize {
        self.columns.len() + 1
    }

    /// The times of the rows.
    pub fn times(&self) -> Vec<f64> {
        self.rows.chunks(self.width()).map(|r| r[0]).collect()
    }

    /// The values of column `name`.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.columns.iter().position(|c| c == name)? + 1;
        Some(self.rows.chunks(self.width()).map(|r| r[i]).collect())
    }
}

fn create(path: &Path) -> Result<std::io::BufWriter<std::fs::File>, String> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    std::fs::File::create(path)
        .map(std::io::BufWriter::new)
        .map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// Writes `run` as CSV; numbers in their shortest exact form.
pub fn write_csv(run: &Run, path: &Path) -> Result<(), String> {
    let mut w = create(path)?;
    let err = |e: std::io::Error| format!("{}: {e}", path.display());
    let header: Vec<String> = std::iter::once("time")
        .chain(run.columns.iter().map(String::as_str))
        .map(|c| format!("\"{}\"", c.replace('"', "\"\"")))
        .collect();
    writeln!(w, "{}", header.join(",")).map_err(err)?;
    for row in run.rows.chunks(run.width()) {
        let line: Vec<String> = row.iter().map(|x| format!("{x:?}")).collect();
        writeln!(w, "{}", line.join(",")).map_err(err)?;
    }
    w.flush().map_err(err)
}

/// Writes the lab's heli_record.csv: a header line, then PHI_desired, PHI_actual, PSI_desired,
/// PSI_actual per recorded point, as Heli_data_log.m reads it (csvread(file, 1, 0)).
pub fn write_lab_record(run: &Run, spec: &LabRecord, path: &Path) -> Result<(), String> {
    let col = |name: &str| {
        run.column(name)
            .ok_or_else(|| format!("lab_record: \"{name}\" is not recorded (add it to record)"))
    };
    let cols = [
        col(&spec.phi_desired)?,
        col(&spec.phi_actual)?,
        col(&spec.psi_desired)?,
        col(&spec.psi_actual)?,
    ];
    let mut w = create(path)?;
    let err = |e: std::io::Error| format!("{}: {e}", path.display());
    writeln!(w, "PHI_desired,PHI_actual,PSI_desired,PSI_actual").map_err(err)?;
    let [a, b, c, d] = &cols;
    for (((a, b), c), d) in a.iter().zip(b).zip(c).zip(d) {
        writeln!(w, "{a:?},{b:?},{c:?},{d:?}").map_err(err)?;
    }
    w.flush().map_err(err)
}

/// A result table read back from CSV.
#[derive(Debug, Clone)]
pub struct Table {
    pub columns: Vec<String>,
    pub time: Vec<f64>,
    pub values: Vec<Vec<f64>>,
}

impl Table {
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns
            .iter()
            .position(|c| c == name)
            .map(|i| self.values[i].as_slice())
    }
}

/// Reads a result CSV whose first column is time.
pub fn read_csv(path: &Path) -> Result<Table, String> {
    let p = path.display();
    let mut r = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| format!("{p}: {e}"))?;
    let headers: Vec<String> = r
        .headers()
        .map_err(|e| format!("{p}: {e}"))?
        .iter()
        .map(str::to_string)
        .collect();
    if headers.first().map(String::as_str) != Some("time") {
        return Err(format!(
            "{p}: the first column must be \"time\", not {:?}",
            headers.first()
        ));
    }
    let mut t = Table {
        columns: headers[1..].to_vec(),
        time: Vec::new(),
        values: vec![Vec::new(); headers.len() - 1],
    };
    for (n, row) in r.records().enumerate() {
        let row = row.map_err(|e| format!("{p}: {e}"))?;
        for (i, field) in row.iter().enumerate() {
            let x: f64 = match field {
                "true" => 1.0,
                "false" => 0.0,
                f => f.parse().map_err(|_| {
                    format!(
                        "{p} line {}: \"{f}\" in column \"{}\" is not a number",
                        n + 2,
                        headers[i]
                    )
                })?,
            };
            if i == 0 {
                t.time.push(x);
            } else {
                t.values[i - 1].push(x);
            }
        }
    }
    Ok(t)
}
