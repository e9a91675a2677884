//! Rows the lab records (the session's references, Record's heli_record.csv). `heli lab`
//! writes them to a temporary file as they come, so that an hour of flight costs disk, not
//! memory (the file goes when the lab does); the static lab, which has no files, keeps them in
//! memory (the page downloads them).

use std::io::Write;

#[cfg(feature = "server")]
type Store = std::io::BufWriter<tempfile::NamedTempFile>;
#[cfg(not(feature = "server"))]
type Store = Vec<u8>;

/// A CSV table: its header and the rows pushed since it was last cleared.
pub struct Rows {
    header: &'static str,
    store: Option<Store>,
    rows: usize,
    /// The first number of the last row (the session's time).
    last_first: Option<f64>,
    /// Why the rows could not be written, if they could not.
    pub error: Option<String>,
}

/// A new store with `header` written.
#[cfg(feature = "server")]
fn new_store(header: &str) -> Result<Store, String> {
    let f = tempfile::Builder::new()
        .prefix("heli-lab-")
        .suffix(".csv")
        .tempfile()
        .map_err(|e| format!("cannot create a file for the recording: {e}"))?;
    let mut w = std::io::BufWriter::new(f);
    w.write_all(header.as_bytes())
        .map_err(|e| format!("cannot write the recording: {e}"))?;
    Ok(w)
}

#[cfg(not(feature = "server"))]
fn new_store(header: &str) -> Result<Store, String> {
    Ok(header.as_bytes().to_vec())
}

impl Rows {
    pub fn new(header: &'static str) -> Rows {
        Rows {
            header,
            store: None,
            rows: 0,
            last_first: None,
            error: None,
        }
    }

    /// Empties the table.
    pub fn clear(&mut self) {
        self.store = None;
        self.rows = 0;
        self.last_first = None;
        self.error = None;
    }

    /// Appends one row of numbers, each in its shortest exact form.
    pub fn push(&mut self, row: &[f64]) {
        if self.error.is_some() {
            return;
        }
        if self.store.is_none() {
            match new_store(self.header) {
                Ok(s) => self.store = Some(s),
                Err(e) => {
                    self.error = Some(e);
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
        let w = self.store.as_mut().expect("made above");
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
    #[cfg(feature = "server")]
    pub fn file(&mut self) -> Result<Option<std::fs::File>, String> {
        if let Some(e) = &self.error {
            return Err(e.clone());
        }
        let Some(w) = self.store.as_mut() else {
            return Ok(None);
        };
        w.flush().map_err(|e| e.to_string())?;
        w.get_ref().reopen().map(Some).map_err(|e| e.to_string())
    }

    /// The table as text.
    #[cfg(feature = "server")]
    pub fn text(&mut self) -> Result<String, String> {
        use std::io::Read;
        let mut out = String::new();
        match self.file()? {
            Some(mut f) => {
                f.read_to_string(&mut out).map_err(|e| e.to_string())?;
            }
            None => out.push_str(self.header),
        }
        Ok(out)
    }

    /// The table as text.
    #[cfg(not(feature = "server"))]
    pub fn text(&mut self) -> Result<String, String> {
        if let Some(e) = &self.error {
            return Err(e.clone());
        }
        let bytes = self.store.as_deref().unwrap_or(self.header.as_bytes());
        String::from_utf8(bytes.to_vec()).map_err(|e| e.to_string())
    }
}
