//! Writing results: CSV with a quoted header, "time" first and columns `instance.variable`
//! (the format of the FMI cross-check, read by fmpy.util.read_csv), and the lab's heli_record.csv.
use anyhow::anyhow;

use crate::scenario::LabRecord;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::Path;

/// The recorded result of a run: `rows` holds, per recorded point, the time and then one value
/// per column.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Run {
    pub columns: Vec<String>,
    /// The unit of each column as its FMU declares it ("" for none, or where unknown).
    pub units: Vec<String>,
    pub rows: Vec<f64>,
    /// The columns that are String variables (their numbers in `rows` are 0), and their values:
    /// per row, one per such column.
    pub text_columns: Vec<usize>,
    pub texts: Vec<String>,
    pub end: End,
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum End {
    /// At the stop time.
    Complete,
    /// An FMU ended the simulation (fmi2Terminated), as its model defines: the run is
    /// complete, and its last row is where the FMU ended.
    Terminated(String),
    /// An FMU discarded a step: the rows up to there.
    Discarded(String),
    /// An FMU failed or a value was not finite: the rows up to there.
    Failed(String),
}

impl End {
    /// Whether the rows are the whole run (at the stop time, or where an FMU ended it).
    pub fn is_complete(&self) -> bool {
        matches!(self, End::Complete | End::Terminated(_))
    }

    /// What a person is told of the end, if anything.
    pub fn message(&self) -> Option<&str> {
        match self {
            End::Complete => None,
            End::Terminated(m) | End::Discarded(m) | End::Failed(m) => Some(m),
        }
    }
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

    /// The unit of column `name` ("" for none).
    pub fn unit_of(&self, name: &str) -> &str {
        let i = self.columns.iter().position(|c| c == name);
        i.and_then(|i| self.units.get(i)).map_or("", String::as_str)
    }

    /// The values of column `name`.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.columns.iter().position(|c| c == name)? + 1;
        Some(self.rows.chunks(self.width()).map(|r| r[i]).collect())
    }
}

/// A new temporary file in the folder of `path` (made if need be), to replace `path` when
/// complete (`persist`); removed if dropped before.
pub fn temporary_beside(path: &Path) -> anyhow::Result<tempfile::NamedTempFile> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    std::fs::create_dir_all(dir).map_err(|e| anyhow!("cannot create {}: {e}", dir.display()))?;
    let mut temp = tempfile::Builder::new();
    // The process id in the name lets a supervisor remove what its child left, and only that.
    let prefix = format!(".heli-{}-", std::process::id());
    temp.prefix(&prefix).suffix(".part");
    #[cfg(unix)]
    temp.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666)); // less the umask
    temp.tempfile_in(dir)
        .map_err(|e| anyhow!("cannot write in {}: {e}", dir.display()))
}

/// Writes `path` whole or not at all: `write` fills a temporary file in the same folder, which
/// replaces `path` only when it is complete. An error (a full disk, a failed plot) leaves an
/// older `path` as it was and no temporary file behind.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut std::io::BufWriter<&mut std::fs::File>) -> std::io::Result<()>,
) -> anyhow::Result<()> {
    let mut file = temporary_beside(path)?;
    let err = |e: std::io::Error| anyhow!("cannot write {}: {e}", path.display());
    {
        let mut w = std::io::BufWriter::new(file.as_file_mut());
        write(&mut w).map_err(err)?;
        w.flush().map_err(err)?;
    }
    file.persist(path).map_err(|e| err(e.error))?;
    Ok(())
}

/// Writes `run` as CSV; numbers in their shortest exact form.
pub fn write_csv(run: &Run, path: &Path) -> anyhow::Result<()> {
    write_atomically(path, |w| csv_to(run, w))
}

/// [`write_csv`]'s text, to `w`.
pub fn csv_to(run: &Run, w: &mut impl Write) -> std::io::Result<()> {
    let header: Vec<String> = std::iter::once("time")
        .chain(run.columns.iter().map(String::as_str))
        .map(|c| format!("\"{}\"", c.replace('"', "\"\"")))
        .collect();
    writeln!(w, "{}", header.join(","))?;
    // Written value by value into the buffered writer: no string per value or per row.
    let mut numbers = crate::number::Numbers::default();
    let per_row = run.text_columns.len();
    for (r, row) in run.rows.chunks(run.width()).enumerate() {
        let mut texts = run
            .text_columns
            .iter()
            .zip(&run.texts[r * per_row..])
            .peekable();
        for (i, x) in row.iter().enumerate() {
            if i > 0 {
                w.write_all(b",")?;
            }
            match texts.peek() {
                Some((&c, text)) if c + 1 == i => {
                    write!(w, "\"{}\"", text.replace('"', "\"\""))?;
                    texts.next();
                }
                _ => numbers.write(w, *x)?,
            }
        }
        w.write_all(b"\n")?;
    }
    Ok(())
}

/// The header of the lab's heli_record.csv: Heli_data_log.m's four columns (it reads them as
/// csvread(file, 1, 0) and takes columns 1-4), then the time \[s\] of each sample.
pub const LAB_RECORD_HEADER: &str = "PHI_desired,PHI_actual,PSI_desired,PSI_actual,time\n";

/// Writes the lab's heli_record.csv: [`LAB_RECORD_HEADER`], then PHI_desired, PHI_actual,
/// PSI_desired, PSI_actual and the time per recorded point.
pub fn write_lab_record(run: &Run, spec: &LabRecord, path: &Path) -> anyhow::Result<()> {
    let cols = lab_record_columns(run, spec)?;
    write_atomically(path, |w| lab_record_of(run, &cols, w))
}

/// [`write_lab_record`]'s text into `w`.
pub fn lab_record_to(run: &Run, spec: &LabRecord, w: &mut impl Write) -> anyhow::Result<()> {
    let cols = lab_record_columns(run, spec)?;
    Ok(lab_record_of(run, &cols, w)?)
}

fn lab_record_columns(run: &Run, spec: &LabRecord) -> anyhow::Result<[Vec<f64>; 4]> {
    let col = |name: &str| {
        run.column(name)
            .ok_or_else(|| anyhow!("lab_record: \"{name}\" is not recorded (add it to record)"))
    };
    Ok([
        col(&spec.phi_desired)?,
        col(&spec.phi_actual)?,
        col(&spec.psi_desired)?,
        col(&spec.psi_actual)?,
    ])
}

fn lab_record_of(run: &Run, cols: &[Vec<f64>; 4], w: &mut impl Write) -> std::io::Result<()> {
    w.write_all(LAB_RECORD_HEADER.as_bytes())?;
    let mut numbers = crate::number::Numbers::default();
    let [a, b, c, d] = cols;
    for ((((a, b), c), d), t) in a.iter().zip(b).zip(c).zip(d).zip(&run.times()) {
        for (i, x) in [a, b, c, d, t].into_iter().enumerate() {
            if i > 0 {
                w.write_all(b",")?;
            }
            numbers.write(w, *x)?;
        }
        w.write_all(b"\n")?;
    }
    Ok(())
}

/// A result table read back from CSV.
#[derive(Debug, Clone)]
pub struct Table {
    pub columns: Vec<String>,
    pub time: Vec<f64>,
    pub values: Vec<Vec<f64>>,
    /// The columns of text (String variables), which are not compared.
    pub text_columns: Vec<String>,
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
pub fn read_csv(path: &Path) -> anyhow::Result<Table> {
    crate::input::check(path, crate::input::MAX_TABLE)?;
    let p = path.display();
    let mut r = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| anyhow!("{p}: {e}"))?;
    let headers: Vec<String> = r
        .headers()
        .map_err(|e| anyhow!("{p}: {e}"))?
        .iter()
        .map(str::to_string)
        .collect();
    if headers.first().map(String::as_str) != Some("time") {
        return Err(anyhow!(
            "{p}: the first column must be \"time\", not {:?}",
            headers.first()
        ));
    }
    let number = |f: &str| match f {
        "true" => Some(1.0),
        "false" => Some(0.0),
        f => f.parse::<f64>().ok(),
    };
    let rows: Vec<csv::StringRecord> = r
        .records()
        .collect::<Result<_, _>>()
        .map_err(|e| anyhow!("{p}: {e}"))?;
    // A column with a number in it is numeric, and then every cell must be one; a column of
    // text alone (a String variable) is left out.
    let numeric: Vec<bool> = (0..headers.len())
        .map(|i| {
            i == 0
                || rows
                    .iter()
                    .any(|r| r.get(i).is_some_and(|f| number(f).is_some()))
        })
        .collect();
    for (i, h) in headers.iter().enumerate().skip(1) {
        let empty = rows.iter().all(|r| r.get(i).is_none_or(str::is_empty));
        if !rows.is_empty() && empty {
            return Err(anyhow!("{p}: column \"{h}\" has no values"));
        }
    }
    let kept: Vec<usize> = (1..headers.len()).filter(|&i| numeric[i]).collect();
    let mut t = Table {
        columns: kept.iter().map(|&i| headers[i].clone()).collect(),
        time: Vec::new(),
        values: vec![Vec::new(); kept.len()],
        text_columns: (1..headers.len())
            .filter(|&i| !numeric[i])
            .map(|i| headers[i].clone())
            .collect(),
    };
    for (n, row) in rows.iter().enumerate() {
        for (i, field) in row.iter().enumerate().filter(|(i, _)| numeric[*i]) {
            let x = number(field).ok_or_else(|| {
                let what = if field.is_empty() {
                    "an empty cell".to_string()
                } else {
                    format!("\"{field}\"")
                };
                anyhow!(
                    "{p} line {}: {what} in column \"{}\" is not a number",
                    n + 2,
                    headers[i]
                )
            })?;
            match kept.iter().position(|&k| k == i) {
                None => {
                    if let Some(&before) = t.time.last() {
                        if x.partial_cmp(&before) != Some(std::cmp::Ordering::Greater) {
                            return Err(anyhow!(
                                "{p} line {}: time {x} does not come after the row before's {before}: \
                                 the times of a result must increase (a duplicated or reordered row?)",
                                n + 2
                            ));
                        }
                    }
                    t.time.push(x)
                }
                Some(k) => t.values[k].push(x),
            }
        }
    }
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str) -> anyhow::Result<Table> {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("r.csv");
        std::fs::write(&path, text).unwrap();
        read_csv(&path)
    }

    #[test]
    fn a_result_whose_times_repeat_or_go_back_is_refused_naming_the_line() {
        let e = read("time,y\n0,1\n0.5,2\n0.5,999\n1,3\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("line 4: time 0.5 does not come after") && e.contains("duplicated"),
            "{e}"
        );
        let e = read("time,y\n0,1\n1,2\n0.5,3\n").unwrap_err().to_string();
        assert!(
            e.contains("line 4: time 0.5 does not come after the row before's 1"),
            "{e}"
        );
        let e = read("time,y\n0,1\nnan,2\n").unwrap_err().to_string();
        assert!(e.contains("line 3: time NaN does not come after"), "{e}");
    }

    #[test]
    fn an_empty_or_non_numeric_cell_of_a_numeric_column_is_an_error_naming_row_and_column() {
        let e = read("time,y,z\n0,,1\n1,2,3\n").unwrap_err().to_string();
        assert!(
            e.contains("line 2: an empty cell in column \"y\" is not a number"),
            "{e}"
        );
        let e = read("time,y\n0,n/a\n1,2\n").unwrap_err().to_string();
        assert!(
            e.contains("line 2: \"n/a\" in column \"y\" is not a number"),
            "{e}"
        );
        let e = read("time,y\n0,\n1,\n").unwrap_err().to_string();
        assert!(e.contains("column \"y\" has no values"), "{e}");
        // A column of text alone is a String variable's: left out, and said.
        let t = read("time,y,s\n0,1,\"a\"\n1,2,\"b\"\n").unwrap();
        assert_eq!(
            (t.columns, t.text_columns),
            (vec!["y".into()], vec!["s".to_string()])
        );
    }

    #[test]
    fn a_failed_write_keeps_the_old_file_and_leaves_nothing_behind() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("r.csv");
        std::fs::write(&path, "complete").unwrap();
        let e = write_atomically(&path, |w| {
            w.write_all(b"half of a")?;
            Err(std::io::Error::other("the disk is full"))
        })
        .unwrap_err()
        .to_string();
        assert!(e.contains("r.csv") && e.contains("the disk is full"), "{e}");
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "complete");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        write_atomically(&path, |w| w.write_all(b"new")).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
