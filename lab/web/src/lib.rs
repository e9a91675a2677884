//! The static lab's WebAssembly module (`heli_lab.wasm`): [`heli_lab::sim::Lab::linked`]
//! behind the functions its Web Worker calls. Text crosses as UTF-8 in the module's memory:
//! the worker writes a request into the buffer [`heli_lab_input`] gives it, calls, and reads
//! the answer at [`heli_lab_output_ptr`] / [`heli_lab_output_len`]. The pointer handling is
//! this file's few lines; what they call is safe Rust, [`Web`]'s methods, also what the tests
//! call natively.

use heli_lab::sim::{Command, Event, Lab};

/// One lab, its stream cursor and its buffers (nothing here is global: a worker may make more
/// than one).
pub struct Web {
    lab: Result<Lab, String>,
    /// The newest sample the page was sent (None: the stream starts over).
    seen: Option<u64>,
    input: Vec<u8>,
    output: Vec<u8>,
}

/// What the module answers a call with: 0 done, 1 refused (the output says why).
const DONE: i32 = 0;
const REFUSED: i32 = 1;

/// What [`Web::download`] gives, by number: heli_record.csv, session_references.csv, session.toml.
pub const DOWNLOADS: [&str; 3] = ["heli_record.csv", "session_references.csv", "session.toml"];

impl Default for Web {
    fn default() -> Self {
        Web::new()
    }
}

impl Web {
    pub fn new() -> Web {
        Web {
            lab: Lab::linked().map_err(|e| format!("the lab cannot start: {e:#}")),
            seen: None,
            input: Vec::new(),
            output: Vec::new(),
        }
    }

    fn answer(&mut self, result: Result<String, String>) -> i32 {
        let (code, text) = match result {
            Ok(text) => (DONE, text),
            Err(why) => (REFUSED, serde_json::json!({ "error": why }).to_string()),
        };
        self.output = text.into_bytes();
        code
    }

    fn lab(&mut self) -> Result<&mut Lab, String> {
        self.lab.as_mut().map_err(|e| e.clone())
    }

    fn input_text(&self) -> Result<String, String> {
        String::from_utf8(self.input.clone()).map_err(|_| "the request is not UTF-8".to_string())
    }

    /// Applies the command (the page's JSON, as `heli lab` takes it) at wall-clock `wall` \[s\].
    pub fn command(&mut self, json: &str, wall: f64) -> i32 {
        let result = (|| {
            let command: Command =
                serde_json::from_str(json).map_err(|e| format!("not a command: {e}"))?;
            let lab = self.lab()?;
            let start = command == Command::Start && !lab.running();
            lab.apply(command, wall)?;
            if start {
                self.seen = None;
            }
            Ok("{\"ok\":true}".to_string())
        })();
        self.answer(result)
    }

    /// Advances the simulation to wall-clock `wall` \[s\] in 1 ms steps (at most 0.1 s behind:
    /// a backlog beyond is dropped as an overrun, as in `heli lab`).
    pub fn advance(&mut self, wall: f64) -> i32 {
        let result = self.lab().and_then(|lab| {
            lab.advance_to(wall, 0.1)
                .map(|()| String::new())
                .map_err(|e| format!("{e:#}"))
        });
        self.answer(result)
    }

    /// The live stream's next message: the status and the samples since the last one.
    pub fn event(&mut self) -> i32 {
        let seen = self.seen;
        let result = self.lab().map(|lab| {
            let (samples, newest) = lab.samples_after(seen);
            let status = lab.status();
            let event = Event {
                status: Some(&status),
                samples: samples.iter().collect(),
                reset: seen.is_none(),
            };
            let text = serde_json::to_string(&event).unwrap_or_default();
            (text, newest, samples.is_empty())
        });
        let result = result.map(|(text, newest, empty)| {
            if !empty || self.seen.is_none() {
                self.seen = Some(newest);
            }
            text
        });
        self.answer(result)
    }

    /// One of [`DOWNLOADS`], as text.
    pub fn download(&mut self, what: usize) -> i32 {
        let result = self.lab().and_then(|lab| match DOWNLOADS.get(what) {
            Some(&"heli_record.csv") => lab.record_csv(),
            Some(&"session_references.csv") => lab.session_csv(),
            Some(&"session.toml") => Ok(lab.session_scenario()),
            _ => Err(format!(
                "download {what}: there are {}",
                DOWNLOADS.join(", ")
            )),
        });
        self.answer(result)
    }

    /// Runs a scenario unpaced with the models linked in, as `heli run` does. The request is
    /// JSON: `{"scenario": TOML, "tables": {FILE: CSV, ...}}` (the signal tables by the names
    /// the scenario gives them); the answer `{"csv": ..., "lab_record": [FILE, CSV] | null}`.
    pub fn run(&mut self, request: &str) -> i32 {
        #[derive(serde::Deserialize)]
        struct Request {
            scenario: String,
            #[serde(default)]
            tables: harness::described::Tables,
        }
        let result = serde_json::from_str::<Request>(request)
            .map_err(|e| format!("not a run request: {e}"))
            .and_then(|r| {
                heli_lab::linked::run(&r.scenario, &r.tables).map_err(|e| format!("{e:#}"))
            })
            .map(|outcome| serde_json::to_string(&outcome).unwrap_or_default());
        self.answer(result)
    }

    /// The last answer.
    pub fn output(&self) -> &str {
        std::str::from_utf8(&self.output).unwrap_or("")
    }
}

// The C ABI. Every function takes the pointer `heli_lab_new` returned, until `heli_lab_free`.

/// A new lab (a failed start answers every call with why).
#[no_mangle]
pub extern "C" fn heli_lab_new() -> *mut Web {
    Box::into_raw(Box::new(Web::new()))
}

/// Ends the lab.
///
/// # Safety
/// `web` is from [`heli_lab_new`], not freed before.
#[no_mangle]
pub unsafe extern "C" fn heli_lab_free(web: *mut Web) {
    if !web.is_null() {
        // SAFETY: from Box::into_raw in heli_lab_new, freed once (the caller's promise).
        drop(unsafe { Box::from_raw(web) });
    }
}

/// The lab behind `web`.
///
/// # Safety
/// `web` is from [`heli_lab_new`], not freed, and no other reference to it is alive (the
/// worker calls one function at a time).
unsafe fn web<'a>(web: *mut Web) -> &'a mut Web {
    // SAFETY: the caller's promise above.
    unsafe { &mut *web }
}

/// A buffer of `len` bytes for the next request's text (a command's JSON, a scenario).
///
/// # Safety
/// As for the private `web` above: `w` is from [`heli_lab_new`], not freed, and not in use.
#[no_mangle]
pub unsafe extern "C" fn heli_lab_input(w: *mut Web, len: usize) -> *mut u8 {
    // SAFETY: the caller's promise.
    let w = unsafe { web(w) };
    w.input.clear();
    w.input.resize(len, 0);
    w.input.as_mut_ptr()
}

/// Where the last answer's text begins.
///
/// # Safety
/// As for the private `web` above: `w` is from [`heli_lab_new`], not freed, and not in use.
#[no_mangle]
pub unsafe extern "C" fn heli_lab_output_ptr(w: *mut Web) -> *const u8 {
    // SAFETY: the caller's promise.
    unsafe { web(w) }.output.as_ptr()
}

/// The length of the last answer's text in bytes.
///
/// # Safety
/// As for the private `web` above: `w` is from [`heli_lab_new`], not freed, and not in use.
#[no_mangle]
pub unsafe extern "C" fn heli_lab_output_len(w: *mut Web) -> usize {
    // SAFETY: the caller's promise.
    unsafe { web(w) }.output.len()
}

/// [`Web::command`] of the input's text.
///
/// # Safety
/// As for the private `web` above: `w` is from [`heli_lab_new`], not freed, and not in use.
#[no_mangle]
pub unsafe extern "C" fn heli_lab_command(w: *mut Web, wall: f64) -> i32 {
    // SAFETY: the caller's promise.
    let w = unsafe { web(w) };
    match w.input_text() {
        Ok(json) => w.command(&json, wall),
        Err(e) => w.answer(Err(e)),
    }
}

/// [`Web::advance`].
///
/// # Safety
/// As for the private `web` above: `w` is from [`heli_lab_new`], not freed, and not in use.
#[no_mangle]
pub unsafe extern "C" fn heli_lab_advance(w: *mut Web, wall: f64) -> i32 {
    // SAFETY: the caller's promise.
    unsafe { web(w) }.advance(wall)
}

/// [`Web::event`].
///
/// # Safety
/// As for the private `web` above: `w` is from [`heli_lab_new`], not freed, and not in use.
#[no_mangle]
pub unsafe extern "C" fn heli_lab_event(w: *mut Web) -> i32 {
    // SAFETY: the caller's promise.
    unsafe { web(w) }.event()
}

/// [`Web::download`].
///
/// # Safety
/// As for the private `web` above: `w` is from [`heli_lab_new`], not freed, and not in use.
#[no_mangle]
pub unsafe extern "C" fn heli_lab_download(w: *mut Web, what: usize) -> i32 {
    // SAFETY: the caller's promise.
    unsafe { web(w) }.download(what)
}

/// [`Web::run`] of the input's text.
///
/// # Safety
/// As for the private `web` above: `w` is from [`heli_lab_new`], not freed, and not in use.
#[no_mangle]
pub unsafe extern "C" fn heli_lab_run(w: *mut Web) -> i32 {
    // SAFETY: the caller's promise.
    let w = unsafe { web(w) };
    match w.input_text() {
        Ok(toml) => w.run(&toml),
        Err(e) => w.answer(Err(e)),
    }
}
