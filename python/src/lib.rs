//! `heli._native`: the harness as a Python extension. Only conversion lives here; the Python
//! package (`heli/__init__.py`) makes numpy arrays and pandas DataFrames of what it returns.
//! Every error is a `heli.HeliError` with the message `heli` would print; the runs release the
//! GIL.

#![forbid(unsafe_code)]
use harness::child::{self, Process};
use harness::isolated;
use harness::master::End;
use harness::scenario::{Scenario, Value};
use harness::sweep::{self, Cell};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};
use std::path::PathBuf;
use std::sync::Mutex;

// Named by the package users import it from, so that tracebacks show heli.HeliError.
create_exception!(
    heli,
    HeliError,
    PyException,
    "What heli reports as an error."
);

/// A child process's Python: this extension (argv[1]) loaded alone, as `m` (no numpy, no
/// pandas: the package's __init__ is not run), then `$call`.
macro_rules! child_code {
    ($call:literal) => {
        concat!(
            "import importlib.util as u, sys\n",
            "s = u.spec_from_file_location('heli._native', sys.argv[1])\n",
            "m = u.module_from_spec(s)\n",
            "s.loader.exec_module(m)\n",
            $call,
            "\n"
        )
    };
}

fn error(e: anyhow::Error) -> PyErr {
    HeliError::new_err(format!("{e:#}"))
}

/// A parameter value from Python: bool, int, float or str, as a scenario file would type it.
fn value(name: &str, v: &Bound<'_, PyAny>) -> PyResult<Value> {
    if let Ok(b) = v.extract::<bool>() {
        Ok(Value::Bool(b))
    } else if let Ok(i) = v.extract::<i64>() {
        Ok(Value::Integer(i))
    } else if let Ok(x) = v.extract::<f64>() {
        Ok(Value::Float(x))
    } else if let Ok(t) = v.extract::<String>() {
        Ok(Value::Text(t))
    } else {
        Err(HeliError::new_err(format!(
            "parameter \"{name}\": {} is not a bool, int, float or str",
            v.repr()?
        )))
    }
}

/// The parameters ("instance.parameter" to a value) as the scenario file would type them.
fn given(parameters: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<(String, Value)>> {
    let mut out = Vec::new();
    for (k, v) in parameters.into_iter().flat_map(|d| d.iter()) {
        let name: String = k.extract().map_err(|_| {
            let shown = k.repr().map(|r| r.to_string()).unwrap_or_default();
            HeliError::new_err(format!("parameter name {shown}: not a str"))
        })?;
        let value = value(&name, &v)?;
        out.push((name, value));
    }
    Ok(out)
}

/// `scenario` with `parameters` given to its instances.
fn with_parameters(mut s: Scenario, parameters: &[(String, Value)]) -> PyResult<Scenario> {
    for (name, value) in parameters {
        s.set_parameter(name, value.clone())
            .map_err(|e| HeliError::new_err(format!("parameter {e:#}")))?;
    }
    Ok(s)
}

fn end_name(end: &End) -> &'static str {
    match end {
        End::Complete => "complete",
        End::Terminated(_) => "terminated",
        End::Discarded(_) => "discarded",
        End::Failed(_) => "failed",
    }
}

/// Runs the scenario file `scenario` with `parameters`, in a supervised child process (this
/// interpreter with the extension alone) unless `supervised` is false. Returns the recorded
/// columns' names, the rows as native-endian f64 (time first), the String columns' values, how
/// the run ended, the end's message and the summary as JSON (`heli run --json`'s), or None
/// without one. A child that crashes is a HeliError naming the call; a signal (Ctrl-C) stops
/// it within 20 ms and is raised.
#[pyfunction]
#[pyo3(signature = (scenario, parameters=None, supervised=true, timeout=None))]
#[allow(clippy::type_complexity)]
fn run<'py>(
    py: Python<'py>,
    scenario: PathBuf,
    parameters: Option<&Bound<'py, PyDict>>,
    supervised: bool,
    timeout: Option<f64>,
) -> PyResult<(
    Vec<String>,
    Bound<'py, PyBytes>,
    Bound<'py, PyDict>,
    &'static str,
    String,
    Option<String>,
)> {
    if let Some(t) = timeout.filter(|t| !(t.is_finite() && *t > 0.0)) {
        return Err(HeliError::new_err(format!(
            "timeout = {t}: it must be a number of seconds > 0"
        )));
    }
    let parameters = given(parameters)?;
    let s = with_parameters(Scenario::load(&scenario).map_err(error)?, &parameters)?;
    let (run, summary) = if supervised {
        let scenario = std::path::absolute(&scenario).unwrap_or(scenario);
        let request = isolated::Request::new(scenario, parameters, harness::fmu_log::verbose());
        run_in_child(py, request, timeout)?
    } else {
        py.detach(|| isolated::run_scenario(&s, harness::fmu_log::verbose()))
            .map_err(error)?
    };
    let mut run = run;
    // The rows straight into the bytes object, then freed: twice the recording at the most.
    let bytes = PyBytes::new_with(py, run.rows.len() * 8, |buf| {
        for (chunk, x) in buf.chunks_exact_mut(8).zip(&run.rows) {
            chunk.copy_from_slice(&x.to_ne_bytes());
        }
        Ok(())
    })?;
    run.rows = Vec::new();
    let texts = PyDict::new(py);
    let per_row = run.text_columns.len();
    for (j, &c) in run.text_columns.iter().enumerate() {
        let column: Vec<&str> = run
            .texts
            .iter()
            .skip(j)
            .step_by(per_row.max(1))
            .map(String::as_str)
            .collect();
        texts.set_item(&run.columns[c], column)?;
    }
    Ok((
        run.columns.clone(),
        bytes,
        texts,
        end_name(&run.end),
        run.end.message().unwrap_or_default().to_string(),
        summary,
    ))
}

/// The child of a supervised run: this extension alone, answering one request on stdin.
const RUN_CHILD: &str = child_code!("m._run_child()");

/// Serves one run to the parent on stdin and stdout, with the crash reports.
#[pyfunction]
fn _run_child(py: Python<'_>) -> PyResult<()> {
    py.detach(|| -> anyhow::Result<()> {
        harness::crash::install_crash_reports();
        harness::crash::ignore_interrupts();
        let input = std::io::stdin().lock();
        let output = std::io::BufWriter::new(std::io::stdout().lock());
        isolated::serve(input, output)
    })
    .map_err(error)
}

/// Runs `request` in a child process; its answer, or the child's death or the signal that
/// stopped it as the error.
fn run_in_child(
    py: Python<'_>,
    request: isolated::Request,
    timeout: Option<f64>,
) -> PyResult<(harness::master::Run, Option<String>)> {
    let python: PathBuf = py.import("sys")?.getattr("executable")?.extract()?;
    let module: PathBuf = py.import("heli._native")?.getattr("__file__")?.extract()?;
    let command = |tmp: &std::path::Path| {
        let mut c = std::process::Command::new(&python);
        c.args(["-c", RUN_CHILD]).arg(&module).env("TMPDIR", tmp);
        c
    };
    let mut child = Process::start(&command).map_err(error)?;
    child::send(&mut child.stdin, &request).map_err(error)?;
    let mut stdout = child
        .take_stdout()
        .ok_or_else(|| HeliError::new_err("the run's process has no output"))?;
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(child::receive::<isolated::Answer>(&mut stdout));
    });
    let rx = Mutex::new(rx);
    let started = std::time::Instant::now();
    loop {
        let got = py.detach(|| {
            rx.lock()
                .unwrap_or_else(|e| e.into_inner())
                .recv_timeout(std::time::Duration::from_millis(20))
        });
        if let Ok(answer) = got {
            let (status, tail) = child.reap();
            return match answer {
                Ok(Some(Ok(done))) => Ok(done),
                Ok(Some(Err(why))) => Err(HeliError::new_err(why)),
                _ => Err(HeliError::new_err(format!(
                    "the run's process {}{}; the interpreter goes on",
                    child::ended(status),
                    child::report(&tail)
                ))),
            };
        }
        let late = timeout.filter(|t| started.elapsed().as_secs_f64() > *t);
        if let Err(signal) = py.check_signals() {
            let _ = child.child.kill();
            child.reap();
            return Err(signal);
        }
        if let Some(t) = late {
            child.terminate();
            let (_, tail) = child.reap();
            return Err(HeliError::new_err(format!(
                "the run did not end within timeout = {t} s and was stopped{}",
                child::report(&tail)
            )));
        }
    }
}

/// A sweep file ready to run: on supervised worker processes (each its FMUs loaded once,
/// kept from one call of `run` to the next), or on threads of this process.
#[pyclass(module = "heli._native")]
struct Sweep {
    inner: Mutex<sweep::Sweep>,
    columns: Vec<String>,
    header: String,
    runs: usize,
    names: Vec<String>,
    /// The worker processes' command (this interpreter, this extension, the sweep file) and
    /// their pool, kept from one call to the next; None for threads.
    supervised: Option<(Vec<std::ffi::OsString>, Mutex<sweep::supervised::Pool>)>,
    timeout: Option<f64>,
}

/// A worker process: this extension, loaded without the package (no numpy, no pandas), serving
/// the sweep file argv[2] (see harness::sweep::supervised).
const WORKER: &str = child_code!("m._sweep_worker(sys.argv[2])");

/// Serves the runs of the sweep file `path` to a parent on stdin and stdout, as a worker of a
/// supervised sweep: with the crash reports, leaving Ctrl-C to the parent.
#[pyfunction]
fn _sweep_worker(py: Python<'_>, path: PathBuf) -> PyResult<()> {
    py.detach(|| -> anyhow::Result<()> {
        harness::crash::install_crash_reports();
        harness::crash::ignore_interrupts();
        let mut sweep = sweep::Sweep::load(&sweep::SweepFile::load(&path)?, 1)?;
        let input = std::io::stdin().lock();
        let output = std::io::BufWriter::new(std::io::stdout().lock());
        sweep::supervised::serve(&mut sweep, None, input, output)
    })
    .map_err(error)
}

#[pymethods]
impl Sweep {
    #[new]
    #[pyo3(signature = (path, workers=None, supervised=true, timeout=None))]
    fn new(
        py: Python<'_>,
        path: PathBuf,
        workers: Option<usize>,
        supervised: bool,
        timeout: Option<f64>,
    ) -> PyResult<Sweep> {
        let workers =
            workers.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
        if let Some(t) = timeout.filter(|t| !(t.is_finite() && *t > 0.0)) {
            return Err(HeliError::new_err(format!(
                "timeout = {t}: it must be a number of seconds > 0"
            )));
        }
        let path = std::path::absolute(&path).unwrap_or(path);
        let inner = py
            .detach(|| {
                let file = sweep::SweepFile::load(&path)?;
                sweep::Sweep::load(&file, if supervised { 1 } else { workers })
            })
            .map_err(error)?;
        let supervised = if supervised {
            let python: PathBuf = py.import("sys")?.getattr("executable")?.extract()?;
            let module: PathBuf = py.import("heli._native")?.getattr("__file__")?.extract()?;
            let argv = vec![
                python.into_os_string(),
                "-c".into(),
                WORKER.into(),
                module.into_os_string(),
                path.into_os_string(),
            ];
            Some((argv, Mutex::new(sweep::supervised::Pool::new(workers))))
        } else {
            None
        };
        Ok(Sweep {
            supervised,
            timeout,
            columns: sweep::columns(&inner.runs, &inner.base),
            header: sweep::header(&inner.runs, &inner.base),
            runs: inner.runs.values.len(),
            names: inner.runs.names.clone(),
            inner: Mutex::new(inner),
        })
    }

    /// The number of runs of the sweep.
    #[getter]
    fn runs(&self) -> usize {
        self.runs
    }

    /// The varied parameters, "instance.parameter".
    #[getter]
    fn names(&self) -> Vec<String> {
        self.names.clone()
    }

    /// The table's column names.
    #[getter]
    fn columns(&self) -> Vec<String> {
        self.columns.clone()
    }

    /// The table's header line, as `heli sweep` writes it.
    #[getter]
    fn header(&self) -> String {
        self.header.clone()
    }

    /// How many times this sweep has loaded its FMUs: worker processes started (one per
    /// worker that ran, and one more after each crash or timeout), or, on threads, systems
    /// built (one per worker that ran, unless a run broke its instances).
    #[getter]
    fn builds(&self) -> usize {
        match &self.supervised {
            Some((_, pool)) => pool.lock().unwrap_or_else(|e| e.into_inner()).started(),
            None => self
                .inner
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .builds(),
        }
    }

    /// Runs the runs `which` (indices of the sweep's runs). Returns their table rows as `heli sweep`
    /// writes them, and the table's columns as lists (None for an empty number).
    fn run<'py>(
        &self,
        py: Python<'py>,
        which: Vec<usize>,
    ) -> PyResult<(String, Vec<Bound<'py, PyList>>)> {
        // A signal (Ctrl-C) that arrives while the workers run stops them; it is raised here.
        let interrupted: Mutex<Option<PyErr>> = Mutex::new(None);
        let (rows, cells) = py
            .detach(|| -> anyhow::Result<_> {
                let mut inner = self.inner.lock().unwrap_or_else(|e| e.into_inner());
                let outcomes = match &self.supervised {
                    None => inner.run(&which, None, &|_| {})?,
                    Some((argv, pool)) => {
                        let stop = || match Python::attach(|py| py.check_signals()) {
                            Ok(()) => false,
                            Err(e) => {
                                *interrupted.lock().unwrap_or_else(|e| e.into_inner()) = Some(e);
                                true
                            }
                        };
                        let command = |tmp: &std::path::Path| {
                            let mut c = std::process::Command::new(&argv[0]);
                            c.args(&argv[1..]).env("TMPDIR", tmp);
                            c
                        };
                        let s = sweep::supervised::Supervision {
                            worker: &command,
                            timeout: self.timeout,
                            stop: &stop,
                        };
                        let mut pool = pool.lock().unwrap_or_else(|e| e.into_inner());
                        // The rows only: the traces are for an envelope this table has not.
                        let outcomes = Mutex::new(vec![None; which.len()]);
                        let take = |k: usize, mut o: sweep::Outcome| {
                            (o.times, o.traces) = (Vec::new(), Vec::new());
                            outcomes.lock().unwrap_or_else(|e| e.into_inner())[k] = Some(o);
                        };
                        let done = pool.run(&inner.runs, &which, &s, &take)?;
                        if done.stopped {
                            return Err(anyhow::anyhow!("interrupted"));
                        }
                        let outcomes = outcomes.into_inner().unwrap_or_else(|e| e.into_inner());
                        outcomes.into_iter().flatten().collect()
                    }
                };
                let rows = sweep::rows(&outcomes, &inner.base);
                let cells: Vec<Vec<Cell>> = outcomes
                    .iter()
                    .map(|o| sweep::cells(o, &inner.base))
                    .collect();
                Ok((rows, cells))
            })
            .map_err(|e| {
                let signal = interrupted.lock().unwrap_or_else(|e| e.into_inner()).take();
                signal.unwrap_or_else(|| error(e))
            })?;
        let mut columns = Vec::with_capacity(self.columns.len());
        for c in 0..self.columns.len() {
            let list = PyList::empty(py);
            for row in &cells {
                match &row[c] {
                    Cell::Run(i) => list.append(*i)?,
                    Cell::Number(x) => list.append(*x)?,
                    Cell::Status(s) => list.append(*s)?,
                    Cell::Bool(b) => list.append(*b)?,
                    Cell::Message(m) => list.append(sweep::one_line(m))?,
                }
            }
            columns.push(list);
        }
        Ok((rows, columns))
    }
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("HeliError", m.py().get_type::<HeliError>())?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_class::<Sweep>()?;
    m.add_function(wrap_pyfunction!(_sweep_worker, m)?)?;
    m.add_function(wrap_pyfunction!(_run_child, m)?)?;
    Ok(())
}
