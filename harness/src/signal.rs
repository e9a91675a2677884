//! External input signals of a scenario, evaluated at communication points.
use anyhow::anyhow;

use crate::scenario::{Interpolation, Signal};
use std::path::Path;

/// A scenario's signal ready to evaluate: the signal itself, and for a table its rows.
#[derive(Debug, Clone)]
pub struct Source {
    signal: Signal,
    /// The rows (times, values) of a table signal.
    rows: Option<(Vec<f64>, Vec<f64>)>,
}

impl Source {
    /// The signal of a scenario; a table is read from its CSV file (relative to `dir`).
    pub fn new(signal: &Signal, dir: &Path) -> anyhow::Result<Source> {
        let rows = match signal {
            Signal::Ramp { start, end, .. } if end < start => {
                return Err(anyhow!("ramp end = {end} is before its start = {start}"))
            }
            Signal::Table {
                path, time, column, ..
            } => Some(read_table(&dir.join(path), time, column)?),
            _ => None,
        };
        Ok(Source {
            signal: signal.clone(),
            rows,
        })
    }

    /// The value at `t` (a step is right-continuous: `after` from `time` on).
    pub fn at(&self, t: f64) -> f64 {
        match &self.signal {
            Signal::Constant { value } => *value,
            Signal::Step {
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
            Signal::Ramp {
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
            Signal::Sine {
                amplitude,
                frequency,
                phase,
                offset,
            } => offset + amplitude * (2.0 * std::f64::consts::PI * frequency * t + phase).sin(),
            Signal::Table { interpolation, .. } => {
                let (times, values) = self.rows.as_ref().expect("read in Source::new");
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
pub fn read_table(file: &Path, time: &str, column: &str) -> anyhow::Result<(Vec<f64>, Vec<f64>)> {
    let where_ = file.display();
    let mut r = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(file)
        .map_err(|e| anyhow!("{where_}: {e}"))?;
    let headers = r.headers().map_err(|e| anyhow!("{where_}: {e}"))?.clone();
    let find = |name: &str| {
        headers.iter().position(|h| h == name).ok_or_else(|| {
            anyhow!(
                "{where_}: no column \"{name}\" (the columns are {})",
                headers.iter().collect::<Vec<_>>().join(", ")
            )
        })
    };
    let (it, iv) = (find(time)?, find(column)?);
    let (mut times, mut values) = (Vec::new(), Vec::new());
    for (n, row) in r.records().enumerate() {
        let row = row.map_err(|e| anyhow!("{where_}: {e}"))?;
        let num = |i: usize, name: &str| -> anyhow::Result<f64> {
            row.get(i)
                .and_then(|s| match s {
                    "true" => Some(1.0),
                    "false" => Some(0.0),
                    s => s.parse::<f64>().ok(),
                })
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    anyhow!(
                        "{where_} line {}: column \"{name}\" is not a finite number",
                        n + 2
                    )
                })
        };
        let t = num(it, time)?;
        if let Some(&last) = times.last() {
            if t < last {
                return Err(anyhow!(
                    "{where_} line {}: time {t} goes back from {last}",
                    n + 2
                ));
            }
        }
        times.push(t);
        values.push(num(iv, column)?);
    }
    if times.is_empty() {
        return Err(anyhow!("{where_}: the table has no rows"));
    }
    Ok((times, values))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The source of a signal given as TOML, e.g. `{ kind = "constant", value = 1.0 }`.
    fn source(toml_text: &str, dir: &Path) -> Source {
        #[derive(serde::Deserialize)]
        struct One {
            signal: Signal,
        }
        let one: One = toml::from_str(&format!("signal = {toml_text}")).unwrap();
        Source::new(&one.signal, dir).unwrap()
    }

    #[test]
    fn every_kind_of_signal() {
        let here = Path::new(".");
        let step = source(
            r#"{ kind = "step", time = 1.0, before = 2.0, after = 3.0 }"#,
            here,
        );
        assert_eq!(
            (step.at(0.999), step.at(1.0), step.at(5.0)),
            (2.0, 3.0, 3.0)
        );
        let ramp = source(
            r#"{ kind = "ramp", start = 1.0, end = 3.0, from = 0.0, to = 4.0 }"#,
            here,
        );
        assert_eq!(
            (ramp.at(0.0), ramp.at(2.0), ramp.at(3.0), ramp.at(9.0)),
            (0.0, 2.0, 4.0, 4.0)
        );
        let sine = source(
            r#"{ kind = "sine", amplitude = 2.0, frequency = 0.25, offset = 1.0 }"#,
            here,
        );
        assert!((sine.at(1.0) - 3.0).abs() < 1e-15 && (sine.at(2.0) - 1.0).abs() < 1e-15);
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("t.csv"), "time,u\n0,0\n1,10\n1,20\n3,40\n").unwrap();
        let table = |interpolation: &str| {
            source(
                &format!(
                    r#"{{ kind = "table", path = "t.csv", column = "u", interpolation = "{interpolation}" }}"#
                ),
                dir.path(),
            )
        };
        let lin = table("linear");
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
        let hold = table("hold");
        assert_eq!(
            (hold.at(0.5), hold.at(1.0), hold.at(2.9), hold.at(3.0)),
            (0.0, 20.0, 20.0, 40.0)
        );
        assert_eq!(
            source(r#"{ kind = "constant", value = 7.0 }"#, here).at(123.0),
            7.0
        );
        let backwards: Signal = toml::from_str::<toml::Table>(
            r#"s = { kind = "ramp", start = 2.0, end = 1.0, from = 0.0, to = 1.0 }"#,
        )
        .unwrap()["s"]
            .clone()
            .try_into()
            .unwrap();
        assert!(Source::new(&backwards, here)
            .unwrap_err()
            .to_string()
            .contains("ramp end = 1 is before its start = 2"));
    }

    #[test]
    fn tables_are_read_and_checked() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("t.csv");
        std::fs::write(&f, "time,on\n0,false\n1,true\n").unwrap();
        assert_eq!(
            read_table(&f, "time", "on").unwrap(),
            (vec![0.0, 1.0], vec![0.0, 1.0])
        );
        std::fs::write(&f, "time, u\n0, 1\n2, 3\n").unwrap();
        assert_eq!(
            read_table(&f, "time", "u").unwrap(),
            (vec![0.0, 2.0], vec![1.0, 3.0])
        );
        assert!(read_table(&f, "time", "v")
            .unwrap_err()
            .to_string()
            .contains("no column \"v\" (the columns are time, u)"));
        std::fs::write(&f, "time,u\n2,1\n1,3\n").unwrap();
        assert!(read_table(&f, "time", "u")
            .unwrap_err()
            .to_string()
            .contains("line 3: time 1 goes back from 2"));
        std::fs::write(&f, "time,u\n0,x\n").unwrap();
        assert!(read_table(&f, "time", "u")
            .unwrap_err()
            .to_string()
            .contains("line 2: column \"u\" is not a finite number"));
    }
}
