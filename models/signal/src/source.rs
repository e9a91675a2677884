//! HeliSignal.fmu's model: one signal of time on output `y`, from its parameters (and for a
//! table, `resources/table.csv`), evaluated at each communication point.
use crate::shape::{read_table, Column, Shape};
use fmi_model::{ModelError, StepContext, StepError};
use std::path::PathBuf;

/// The kinds of signal, the values of parameter `kind`.
pub const CONSTANT: i32 = 0;
pub const STEP: i32 = 1;
pub const RAMP: i32 = 2;
pub const SINE: i32 = 3;
pub const TABLE: i32 = 4;

/// The table of a table signal, in the FMU's resources folder.
pub const TABLE_FILE: &str = "table.csv";

/// A value of one of HeliSignal's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Parameter {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

/// HeliSignal's parameters, by name, that make it produce `shape`. A table's rows are the
/// resources' file, so for a table its columns in that file are given, and the rows of `shape`
/// are not used. A Boolean is given only where it is true: its default is false, and fmpy.ssp
/// (0.3.32) reads any Boolean parameter's text as true.
pub fn parameters(shape: &Shape, table_columns: (i32, i32)) -> Vec<(&'static str, Parameter)> {
    use Parameter::{Integer, Real};
    match *shape {
        Shape::Constant { value } => vec![("kind", Integer(CONSTANT)), ("value", Real(value))],
        Shape::Step {
            time,
            before,
            after,
        } => vec![
            ("kind", Integer(STEP)),
            ("step_time", Real(time)),
            ("before", Real(before)),
            ("after", Real(after)),
        ],
        Shape::Ramp {
            start,
            end,
            from,
            to,
        } => vec![
            ("kind", Integer(RAMP)),
            ("ramp_start", Real(start)),
            ("ramp_end", Real(end)),
            ("ramp_from", Real(from)),
            ("ramp_to", Real(to)),
        ],
        Shape::Sine {
            amplitude,
            frequency,
            phase,
            offset,
        } => vec![
            ("kind", Integer(SINE)),
            ("amplitude", Real(amplitude)),
            ("frequency", Real(frequency)),
            ("phase", Real(phase)),
            ("offset", Real(offset)),
        ],
        Shape::Table { hold, .. } => {
            let mut p = vec![
                ("kind", Integer(TABLE)),
                ("table_time_column", Integer(table_columns.0)),
                ("table_column", Integer(table_columns.1)),
            ];
            if hold {
                p.push(("hold", Parameter::Boolean(true)));
            }
            p
        }
    }
}

/// A signal source; the parameters of the kinds it is not are unused.
#[derive(Debug, Clone)]
pub struct HeliSignal {
    pub kind: i32,
    pub value: f64,
    pub step_time: f64,
    pub before: f64,
    pub after: f64,
    pub ramp_start: f64,
    pub ramp_end: f64,
    pub ramp_from: f64,
    pub ramp_to: f64,
    pub amplitude: f64,
    pub frequency: f64,
    pub phase: f64,
    pub offset: f64,
    pub table_time_column: i32,
    pub table_column: i32,
    pub hold: bool,
    pub y: f64,
    shape: Shape,
    /// The columns of the table in `shape`, when it is one.
    loaded: Option<(i32, i32)>,
    resources: Option<PathBuf>,
    /// The communication grid start + n * step of the first step: communication points
    /// within 1e-9 steps of it are taken on it (see `on_grid`).
    grid: Option<(f64, f64)>,
    start_time: f64,
    /// The table row the last evaluation found, where the next one looks first (a hint: any
    /// row gives the same value, so it is not part of the FMU state).
    row: usize,
}

impl Default for HeliSignal {
    fn default() -> Self {
        HeliSignal {
            kind: CONSTANT,
            value: 0.0,
            step_time: 0.0,
            before: 0.0,
            after: 1.0,
            ramp_start: 0.0,
            ramp_end: 1.0,
            ramp_from: 0.0,
            ramp_to: 1.0,
            amplitude: 1.0,
            frequency: 1.0,
            phase: 0.0,
            offset: 0.0,
            table_time_column: 0,
            table_column: 1,
            hold: false,
            y: 0.0,
            shape: Shape::Constant { value: 0.0 },
            loaded: None,
            resources: None,
            grid: None,
            start_time: 0.0,
            row: 0,
        }
    }
}

impl HeliSignal {
    fn shape(&self) -> Result<Shape, ModelError> {
        let shape = match self.kind {
            CONSTANT => Shape::Constant { value: self.value },
            STEP => Shape::Step {
                time: self.step_time,
                before: self.before,
                after: self.after,
            },
            RAMP => Shape::Ramp {
                start: self.ramp_start,
                end: self.ramp_end,
                from: self.ramp_from,
                to: self.ramp_to,
            },
            SINE => Shape::Sine {
                amplitude: self.amplitude,
                frequency: self.frequency,
                phase: self.phase,
                offset: self.offset,
            },
            TABLE => {
                let Some(folder) = &self.resources else {
                    return Err(ModelError(format!(
                        "kind = {TABLE} (table) reads resources/{TABLE_FILE}, but \
                         fmuResourceLocation named no local folder"
                    )));
                };
                let column = |name: &str, i: i32| {
                    usize::try_from(i).map(Column::Index).map_err(|_| {
                        ModelError(format!("{name} = {i} is not allowed; columns count from 0"))
                    })
                };
                let (time, value) = (
                    column("table_time_column", self.table_time_column)?,
                    column("table_column", self.table_column)?,
                );
                // The file is read again only when other columns are asked for.
                let (times, values) = match &self.shape {
                    Shape::Table { times, values, .. } if self.loaded == Some(self.columns()) => {
                        (times.clone(), values.clone())
                    }
                    _ => read_table(&folder.join(TABLE_FILE), time, value).map_err(ModelError)?,
                };
                Shape::Table {
                    times,
                    values,
                    hold: self.hold,
                }
            }
            k => {
                return Err(ModelError(format!(
                    "kind = {k} is not allowed; allowed values are {CONSTANT} (constant), \
                     {STEP} (step), {RAMP} (ramp), {SINE} (sine) and {TABLE} (table)"
                )))
            }
        };
        match shape.problem() {
            Some(why) => Err(ModelError(why)),
            None => Ok(shape),
        }
    }

    fn columns(&self) -> (i32, i32) {
        (self.table_time_column, self.table_column)
    }

    /// `t`, or the point of the grid within 1e-9 steps of it: masters that add up their steps
    /// (t + h + h ...) then see a step at the same communication point as those that multiply
    /// (start + n h), and the values at the grid's points are the harness's to the bit.
    fn on_grid(&self, t: f64) -> f64 {
        match self.grid {
            Some((start, step)) => {
                let n = ((t - start) / step).round();
                let g = start + n * step;
                if (g - t).abs() <= 1e-9 * step {
                    g
                } else {
                    t
                }
            }
            None => t,
        }
    }
}

impl fmi_model::Model for HeliSignal {
    const INFO: fmi_model::ModelInfo = crate::variables::INFO;

    fn variables() -> &'static [fmi_model::Variable<Self>] {
        crate::variables::VARIABLES
    }

    fn update(&mut self) -> Result<(), ModelError> {
        self.shape = self.shape()?;
        self.loaded = (self.kind == TABLE).then(|| self.columns());
        Ok(())
    }

    fn start(&mut self, start_time: f64) {
        self.start_time = start_time;
        self.grid = None;
        self.y = self.shape.at_near(start_time, &mut self.row);
    }

    fn resources(&mut self, folder: &std::path::Path) {
        self.resources = Some(folder.to_path_buf());
    }

    fn do_step(&mut self, t: f64, h: f64, _ctx: &mut StepContext) -> Result<(), StepError> {
        if self.grid.is_none() && t == self.start_time {
            self.grid = Some((t, h));
        }
        let t1 = self.on_grid(t + h);
        self.y = self.shape.at_near(t1, &mut self.row);
        Ok(())
    }

    fn save_internal(&self, out: &mut Vec<f64>) {
        let (start, step) = self.grid.unwrap_or((f64::NAN, f64::NAN));
        out.extend([self.y, self.start_time, start, step]);
    }

    fn load_internal(&mut self, data: &[f64]) -> Result<(), ModelError> {
        let &[y, start_time, start, step] = data else {
            return Err(ModelError(format!(
                "serialized signal state: {} values, expected 4",
                data.len()
            )));
        };
        self.y = y;
        self.start_time = start_time;
        self.grid = (start.is_finite() && step > 0.0).then_some((start, step));
        Ok(())
    }
}
