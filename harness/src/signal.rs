//! External input signals of a scenario, evaluated at communication points.
use anyhow::anyhow;

use crate::scenario::Signal;
use heli_signal::Shape;
use std::path::Path;

/// A scenario's signal ready to evaluate, by the code HeliSignal.fmu evaluates it with.
#[derive(Debug, Clone)]
pub struct Source {
    shape: Shape,
    /// The table row the last evaluation found, where the next one looks first.
    row: std::cell::Cell<usize>,
}

impl Source {
    /// The signal of a scenario; a table is read from its CSV file (relative to `dir`).
    pub fn new(signal: &Signal, dir: &Path) -> anyhow::Result<Source> {
        Source::of(signal.shape(dir, true).map_err(|e| anyhow!(e))?)
    }

    /// The signal of a scenario, a table's rows from `text` (its file's contents).
    pub fn from_text(signal: &Signal, text: &str) -> anyhow::Result<Source> {
        Source::of(signal.shape_from_text(text).map_err(|e| anyhow!(e))?)
    }

    fn of(shape: Shape) -> anyhow::Result<Source> {
        if let Some(why) = shape.problem() {
            return Err(anyhow!(why));
        }
        Ok(Source {
            shape,
            row: std::cell::Cell::new(0),
        })
    }

    /// The least and the greatest value from `t0` to `t1`.
    pub fn extent(&self, t0: f64, t1: f64) -> (f64, f64) {
        self.shape.extent(t0, t1)
    }

    /// The value at `t` (a step is right-continuous: `after` from `time` on).
    pub fn at(&self, t: f64) -> f64 {
        let mut row = self.row.get();
        let x = self.shape.at_near(t, &mut row);
        self.row.set(row);
        x
    }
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
}
