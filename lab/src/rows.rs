//! Rows the lab records (the session's references, Record's heli_record.csv) written to a
//! temporary file as they come, so that an hour of flight costs disk, not memory; the file
//! goes when the lab does.

use std::fs::File;
use std::io::{BufWriter, Read, Write};

/// A CSV table on disk: its header and the rows pushed since it was last cleared.
pub struct Rows {
    header: &'static str,
    file: Option<BufWriter<tempfile::NamedTempFile>>,
    rows: usize,
    /// The first number of the last row (the session's time).
    last_first: Option<f64>,
    /// Why the file could not be written, if it could not.
    pub error: Option<String>,
}

impl Rows {
    pub fn new(header: &'static str) -> Rows {
        Rows {
            header,
            file: None,
            rows: 0,
            last_first: None,
            error: None,
        }
    }

    /// Empties the table (a new file).
    pub fn clear(&mut self) {
        self.file = None;
        self.rows = 0;
        self.last_first = None;
        self.error = None;
    }

    /// Appends one row of numbers, each in its shortest exact form.
    pub fn push(&mut self, row: &[f64]) {
        if self.error.is_some() {
            return;
        }
        if self.file.is_none() {
            match tempfile::Builder::new()
                .prefix("heli-lab-")
                .suffix(".csv")
                .tempfile()
            {
                Ok(f) => {
                    let mut w = BufWriter::new(f);
                    if let Err(e) = w.write_all(self.header.as_bytes()) {
                        self.error = Some(e.to_string());
                        return;
                    }
                    self.file = Some(w);
                }
                Err(e) => {
                    self.error = Some(format!("cannot create a file for the recording: {e}"));
                    return;
                }
            }
        }
        let mut line = String::with_capacity(24 * row.len());
        for (i, x) in row.iter().enumerate() {
            if i > 0 {
                line.push(',');
            }
            line.push_str(&format!("{x:?}"));
        }
        line.push('\n');
        let w = self.file.as_mut().expect("made above");
        match w.write_all(line.as_bytes()) {
            Ok(()) => {
                self.rows += 1;
                self.last_first = row.first().copied();
            }
            Err(e) => self.error = Some(format!("cannot write the recording: {e}")),
        }
    }

    /// The number of rows.
    pub fn len(&self) -> usize {
        self.rows
    }

    /// The first number of the last row.
    pub fn last_first(&self) -> Option<f64> {
        self.last_first
    }

    /// The table as a file to read from its start (the header alone if there are no rows).
    pub fn file(&mut self) -> Result<Option<File>, String> {
        if let Some(e) = &self.error {
            return Err(e.clone());
        }
        let Some(w) = self.file.as_mut() else {
            return Ok(None);
        };
        w.flush().map_err(|e| e.to_string())?;
        w.get_ref().reopen().map(Some).map_err(|e| e.to_string())
    }

    /// The table as text.
    pub fn text(&mut self) -> Result<String, String> {
        let mut out = String::new();
        match self.file()? {
            Some(mut f) => {
                f.read_to_string(&mut out).map_err(|e| e.to_string())?;
            }
            None => out.push_str(self.header),
        }
        Ok(out)
    }
}
