//! External input signals of a scenario, evaluated at communication points.

use crate::scenario::{Interpolation, Signal};
use std::path::Path;

/// A signal ready to evaluate.
#[derive(Debug, Clone)]
pub enum Source {
    Constant(f64),
    Step {
        time: f64,
        before: f64,
        after: f64,
    },
    Ramp {
        start: f64,
        end: f64,
        from: f64,
        to: f64,
    },
    Sine {
        amplitude: f64,
        frequency: f64,
        phase: f64,
        offset: f64,
    },
    Table {
        times: Vec<f64>,
        values: Vec<f64>,
        interpolation: Interpolation,
    },
}

impl Source {
    /// The signal of a scenario; a table is read from its CSV file (relative to `dir`).
    pub fn new(signal: &Signal, dir: &Path) -> Result<Source, String> {
        Ok(match signal {
            Signal::Constant { value } => Source::Constant(*value),
            Signal::Step {
                time,
                before,
                after,
            } => Source::Step {
                time: *time,
                before: *before,
                after: *after,
            },
            Signal::Ramp {
                start,
                end,
                from,
                to,
            } => {
                if end < start {
                    return Err(format!("ramp end = {end} is before its start = {start}"));
                }
                Source::Ramp {
                    start: *start,
                    end: *end,
                    from: *from,
                    to: *to,
                }
            }
            Signal::Sine {
                amplitude,
                frequency,
                phase,
                offset,
            } => Source::Sine {
                amplitude: *amplitude,
                frequency: *frequency,
                phase: *phase,
                offset: *offset,
            },
            Signal::Table {
                path,
                time,
                column,
                interpolation,
            } => {
                let file = dir.join(path);
                let (times, values) = read_table(&file, time, column)?;
                Source::Table {
                    times,
                    values,
                    interpolation: *interpolation,
                }
            }
        })
    }

    /// The value at `t` (a step is right-continuous: `after` from `time` on).
    pub fn at(&self, t: f64) -> f64 {
        match self {
            Source::Constant(v) => *v,
            Source::Step {
                time,
                before,
                after,
            } => {
                if t >= *time {
                    *after
                } else {
                    *before
                }
            }
            Source::Ramp {
                start,
                end,
                from,
                to,
            } => {
                if t <= *start {
                    *from
                } else if t >= *end {
                    *to
                } else {
                    from + (to - from) * (t - start) / (end - start)
                }
            }
            Source::Sine {
                amplitude,
                frequency,
                phase,
                offset,
            } => offset + amplitude * (2.0 * std::f64::consts::PI * frequency * t + phase).sin(),
            Source::Table {
                times,
                values,
                interpolation,
            } => {
                // The last row at or before t; before the first row, the first value.
                let i = times.partition_point(|&x| x <= t);
                if i == 0 {
                    return values[0];
                }
                if i == times.len() || *interpolation == Interpolation::Hold {
                    return values[i - 1];
                }
                let (t0, t1) = (times[i - 1], times[i]);
                values[i - 1] + (values[i] - values[i - 1]) * (t - t0) / (t1 - t0)
            }
        }
    }
}

/// Reads columns `time` and `column` of a CSV file with a header row.
pub fn read_table(file: &Path, time: &str, column: &str) -> Result<(Vec<f64>, Vec<f64>), String> {
    let where_ = file.display();
    let mut r = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(file)
        .map_err(|e| format!("{where_}: {e}"))?;
    let headers = r.headers().map_err(|e| format!("{where_}: {e}"))?.clone();
    let find = |name: &str| {
        headers.iter().position(|h| h == name).ok_or_else(|| {
            format!(
                "{where_}: no column \"{name}\" (the columns are {})",
                headers.iter().collect::<Vec<_>>().join(", ")
            )
        })
    };
    let (it, iv) = (find(time)?, find(column)?);
    let (mut times, mut values) = (Vec::new(), Vec::new());
    for (n, row) in r.records().enumerate() {
        let row = row.map_err(|e| format!("{where_}: {e}"))?;
        let num = |i: usize, name: &str| -> Result<f64, String> {
            row.get(i)
                .and_then(|s| s.parse::<f64>().ok())
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    format!(
                        "{where_} line {}: column \"{name}\" is not a finite number",
                        n + 2
                    )
                })
        };
        let t = num(it, time)?;
        if let Some(&last) = times.last() {
            if t < last {
                return Err(format!(
                    "{where_} line {}: time {t} goes back from {last}",
                    n + 2
                ));
            }
        }
        times.push(t);
        values.push(num(iv, column)?);
    }
    if times.is_empty() {
        return Err(format!("{where_}: the table has no rows"));
    }
    Ok((times, values))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_of_signal() {
        let step = Source::Step {
            time: 1.0,
            before: 2.0,
            after: 3.0,
        };
        assert_eq!(
            (step.at(0.999), step.at(1.0), step.at(5.0)),
            (2.0, 3.0, 3.0)
        );
        let ramp = Source::Ramp {
            start: 1.0,
            end: 3.0,
            from: 0.0,
            to: 4.0,
        };
        assert_eq!(
            (ramp.at(0.0), ramp.at(2.0), ramp.at(3.0), ramp.at(9.0)),
            (0.0, 2.0, 4.0, 4.0)
        );
        let sine = Source::Sine {
            amplitude: 2.0,
            frequency: 0.25,
            phase: 0.0,
            offset: 1.0,
        };
        assert!((sine.at(1.0) - 3.0).abs() < 1e-15 && (sine.at(2.0) - 1.0).abs() < 1e-15);
        let table = |interpolation| Source::Table {
            times: vec![0.0, 1.0, 1.0, 3.0],
            values: vec![0.0, 10.0, 20.0, 40.0],
            interpolation,
        };
        let lin = table(Interpolation::Linear);
        assert_eq!(
            (
                lin.at(-1.0),
                lin.at(0.5),
                lin.at(1.0),
                lin.at(2.0),
                lin.at(7.0)
            ),
            (0.0, 5.0, 20.0, 30.0, 40.0)
        );
        let hold = table(Interpolation::Hold);
        assert_eq!(
            (hold.at(0.5), hold.at(1.0), hold.at(2.9), hold.at(3.0)),
            (0.0, 20.0, 20.0, 40.0)
        );
        assert_eq!(Source::Constant(7.0).at(123.0), 7.0);
    }

    #[test]
    fn tables_are_read_and_checked() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("t.csv");
        std::fs::write(&f, "time, u\n0, 1\n2, 3\n").unwrap();
        assert_eq!(
            read_table(&f, "time", "u").unwrap(),
            (vec![0.0, 2.0], vec![1.0, 3.0])
        );
        assert!(read_table(&f, "time", "v")
            .unwrap_err()
            .contains("no column \"v\" (the columns are time, u)"));
        std::fs::write(&f, "time,u\n2,1\n1,3\n").unwrap();
        assert!(read_table(&f, "time", "u")
            .unwrap_err()
            .contains("line 3: time 1 goes back from 2"));
        std::fs::write(&f, "time,u\n0,x\n").unwrap();
        assert!(read_table(&f, "time", "u")
            .unwrap_err()
            .contains("line 2: column \"u\" is not a finite number"));
    }
}
