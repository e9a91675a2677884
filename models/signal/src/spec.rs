//! A signal as a file states it (a scenario's `[[input]]`'s `signal = { kind = ... }`), the
//! one definition the harness's scenario format, its evaluation ([`Spec::shape`]) and the SSP
//! export (through [`crate::parameters`] of the shape) share.

use crate::shape::{read_table, read_table_from, Column, Shape};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// How a table is interpolated between its rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Interpolation {
    #[default]
    Linear,
    Hold,
}

/// An external input signal.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum Spec {
    Constant {
        value: f64,
    },
    /// `before` until `time`, then `after`.
    Step {
        time: f64,
        before: f64,
        after: f64,
    },
    /// `from` until `start`, linearly to `to` at `end`, then `to`.
    Ramp {
        start: f64,
        end: f64,
        from: f64,
        to: f64,
    },
    /// offset + amplitude sin(2 pi frequency t + phase), frequency in Hz, phase in rad.
    Sine {
        amplitude: f64,
        frequency: f64,
        #[serde(default)]
        phase: f64,
        #[serde(default)]
        offset: f64,
    },
    /// A CSV table (relative to the file that names it) with a time column and a value column.
    Table {
        path: PathBuf,
        #[serde(default = "time_column")]
        time: String,
        column: String,
        #[serde(default)]
        interpolation: Interpolation,
    },
}

fn time_column() -> String {
    "time".into()
}

impl Spec {
    /// As [`Spec::shape`], a table's rows read from `text`, its file's contents (where there
    /// are no files: the static lab in a browser).
    pub fn shape_from_text(&self, text: &str) -> Result<Shape, String> {
        self.shape_with(|path, time, value| {
            read_table_from(text.as_bytes(), &path.display().to_string(), time, value)
        })
    }

    /// The shape of the signal; a table's rows are read from its CSV file (relative to `dir`)
    /// when `read_rows`, else left empty (for the SSP export, which copies the file).
    pub fn shape(&self, dir: &Path, read_rows: bool) -> Result<Shape, String> {
        self.shape_with(|path, time, value| {
            if read_rows {
                read_table(&dir.join(path), time, value)
            } else {
                Ok((vec![], vec![]))
            }
        })
    }

    /// The shape, a table's rows from `rows` (of its path, time and value columns).
    fn shape_with(
        &self,
        rows: impl FnOnce(&Path, Column, Column) -> Result<(Vec<f64>, Vec<f64>), String>,
    ) -> Result<Shape, String> {
        Ok(match self.clone() {
            Spec::Constant { value } => Shape::Constant { value },
            Spec::Step {
                time,
                before,
                after,
            } => Shape::Step {
                time,
                before,
                after,
            },
            Spec::Ramp {
                start,
                end,
                from,
                to,
            } => Shape::Ramp {
                start,
                end,
                from,
                to,
            },
            Spec::Sine {
                amplitude,
                frequency,
                phase,
                offset,
            } => Shape::Sine {
                amplitude,
                frequency,
                phase,
                offset,
            },
            Spec::Table {
                path,
                time,
                column,
                interpolation,
            } => {
                let (times, values) = rows(&path, Column::Name(&time), Column::Name(&column))?;
                Shape::Table {
                    times,
                    values,
                    hold: interpolation == Interpolation::Hold,
                }
            }
        })
    }
}
