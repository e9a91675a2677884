//! A signal of time and the tables behind table signals.
use std::path::Path;

/// A signal ready to evaluate.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    Constant {
        value: f64,
    },
    /// `before` until `time`, then `after` (right-continuous).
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
        phase: f64,
        offset: f64,
    },
    /// Rows (time, value) with times that do not decrease; before the first row the first
    /// value, after the last the last; between rows linear, or with `hold` the earlier row's.
    Table {
        times: Vec<f64>,
        values: Vec<f64>,
        hold: bool,
    },
}

impl Shape {
    /// The value at `t`.
    pub fn at(&self, t: f64) -> f64 {
        self.at_near(t, &mut 0)
    }

    /// [`Shape::at`], for a table starting its search at `row`, the row the last call found
    /// (updated): a run that moves forward in time finds its row there or next to it instead
    /// of in a binary search over the whole table. Any `row` gives the same value.
    #[inline]
    pub fn at_near(&self, t: f64, row: &mut usize) -> f64 {
        match self {
            Shape::Constant { value } => *value,
            Shape::Step {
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
            Shape::Ramp {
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
            Shape::Sine {
                amplitude,
                frequency,
                phase,
                offset,
            } => offset + amplitude * (2.0 * std::f64::consts::PI * frequency * t + phase).sin(),
            Shape::Table {
                times,
                values,
                hold,
            } => {
                // The last row at or before t; before the first row, the first value.
                let i = rows_at_or_before(times, t, *row);
                *row = i;
                if i == 0 {
                    return values[0];
                }
                if i == times.len() || *hold {
                    return values[i - 1];
                }
                let (t0, t1) = (times[i - 1], times[i]);
                values[i - 1] + (values[i] - values[i - 1]) * (t - t0) / (t1 - t0)
            }
        }
    }

    /// The least and the greatest value the signal takes from `t0` to `t1`: exact for
    /// constants, steps, ramps and tables, and for a sine over a period or more; a shorter
    /// sine's is found from its ends and the crests between them.
    pub fn extent(&self, t0: f64, t1: f64) -> (f64, f64) {
        let ends = [self.at(t0), self.at(t1)];
        let both = |xs: &mut dyn Iterator<Item = f64>| {
            xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                (lo.min(x), hi.max(x))
            })
        };
        match self {
            Shape::Constant { .. } | Shape::Step { .. } | Shape::Ramp { .. } => {
                both(&mut ends.into_iter())
            }
            Shape::Sine {
                amplitude,
                frequency,
                phase,
                offset,
            } => {
                if *frequency * (t1 - t0) >= 1.0 {
                    return (offset - amplitude.abs(), offset + amplitude.abs());
                }
                // Crests where 2 pi f t + phase = pi/2 + k pi.
                let w = 2.0 * std::f64::consts::PI * frequency;
                let crests = if *frequency > 0.0 {
                    let first = ((w * t0 + phase - std::f64::consts::FRAC_PI_2)
                        / std::f64::consts::PI)
                        .ceil();
                    (0..3)
                        .map(|k| {
                            ((first + k as f64) * std::f64::consts::PI
                                + std::f64::consts::FRAC_PI_2
                                - phase)
                                / w
                        })
                        .filter(|t| (t0..=t1).contains(t))
                        .collect()
                } else {
                    Vec::new()
                };
                both(
                    &mut ends
                        .into_iter()
                        .chain(crests.into_iter().map(|t| self.at(t))),
                )
            }
            Shape::Table { times, values, .. } => both(
                &mut ends.into_iter().chain(
                    times
                        .iter()
                        .zip(values)
                        .filter(|(t, _)| (t0..=t1).contains(*t))
                        .map(|(_, v)| *v),
                ),
            ),
        }
    }

    /// Why the signal cannot be evaluated (a ramp that ends before it starts), if it cannot.
    pub fn problem(&self) -> Option<String> {
        match self {
            Shape::Ramp { start, end, .. } if end < start => {
                Some(format!("ramp end = {end} is before its start = {start}"))
            }
            _ => None,
        }
    }
}

/// How many of `times` (which do not decrease) are at or before `t`, looked for at `guess`
/// and the row after it first.
#[inline]
fn rows_at_or_before(times: &[f64], t: f64, guess: usize) -> usize {
    // i is the count if the rows before it are at or before t and the row at it is not (as
    // partition_point's predicate, which a NaN t fails).
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    let fits =
        |i: usize| (i == 0 || times[i - 1] <= t) && times.get(i).is_none_or(|&next| !(next <= t));
    if guess <= times.len() && fits(guess) {
        guess
    } else if guess < times.len() && fits(guess + 1) {
        guess + 1
    } else {
        times.partition_point(|&x| x <= t)
    }
}

/// A column of a table: by its header, or by its position counted from 0.
#[derive(Debug, Clone, PartialEq)]
pub enum Column<'a> {
    Name(&'a str),
    Index(usize),
}

impl std::fmt::Display for Column<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Column::Name(n) => write!(f, "column \"{n}\""),
            Column::Index(i) => write!(f, "column {i}"),
        }
    }
}

/// The largest table file a signal reads.
pub const MAX_TABLE_FILE: u64 = 1 << 30;

/// Reads columns `time` and `value` of a CSV file with a header row; `true`/`false` are 1/0.
/// The error names the file, the line and the column.
pub fn read_table(
    file: &Path,
    time: Column,
    value: Column,
) -> Result<(Vec<f64>, Vec<f64>), String> {
    let where_ = file.display();
    // A regular file of a bounded size: a device or a pipe would be read forever.
    match std::fs::metadata(file) {
        Ok(m) if !m.is_file() => {
            return Err(format!(
                "{where_}: not a regular file (a folder, a device or a pipe)"
            ))
        }
        Ok(m) if m.len() > MAX_TABLE_FILE => {
            return Err(format!(
                "{where_}: {} bytes, more than the {MAX_TABLE_FILE} a signal table may have",
                m.len()
            ))
        }
        _ => {}
    }
    let f = std::fs::File::open(file).map_err(|e| format!("{where_}: {e}"))?;
    read_table_from(f, &where_.to_string(), time, value)
}

/// [`read_table`] of a CSV text from `reader` (its errors name the table `where_`).
pub fn read_table_from(
    reader: impl std::io::Read,
    where_: &str,
    time: Column,
    value: Column,
) -> Result<(Vec<f64>, Vec<f64>), String> {
    let mut r = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(reader);
    let headers = r.headers().map_err(|e| format!("{where_}: {e}"))?.clone();
    let find = |c: &Column| match c {
        Column::Name(name) => headers.iter().position(|h| h == *name).ok_or_else(|| {
            format!(
                "{where_}: no column \"{name}\" (the columns are {})",
                headers.iter().collect::<Vec<_>>().join(", ")
            )
        }),
        Column::Index(i) if *i < headers.len() => Ok(*i),
        Column::Index(i) => Err(format!(
            "{where_}: no column {i} (the columns are 0 to {}: {})",
            headers.len().saturating_sub(1),
            headers.iter().collect::<Vec<_>>().join(", ")
        )),
    };
    let (it, iv) = (find(&time)?, find(&value)?);
    let (mut times, mut values) = (Vec::new(), Vec::new());
    for (n, row) in r.records().enumerate() {
        let row = row.map_err(|e| format!("{where_}: {e}"))?;
        let num = |i: usize, c: &Column| -> Result<f64, String> {
            row.get(i)
                .and_then(|s| match s {
                    "true" => Some(1.0),
                    "false" => Some(0.0),
                    s => s.parse::<f64>().ok(),
                })
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("{where_} line {}: {c} is not a finite number", n + 2))
        };
        let t = num(it, &time)?;
        if let Some(&last) = times.last() {
            if t < last {
                return Err(format!(
                    "{where_} line {}: time {t} goes back from {last}",
                    n + 2
                ));
            }
        }
        times.push(t);
        values.push(num(iv, &value)?);
    }
    if times.is_empty() {
        return Err(format!("{where_}: the table has no rows"));
    }
    Ok((times, values))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The extent by sampling every microsecond, as a run at a 1 us step would see it.
    fn sampled(shape: &Shape, t0: f64, t1: f64) -> (f64, f64) {
        let n = ((t1 - t0) * 1e6).round() as usize;
        (0..=n)
            .map(|k| shape.at(t0 + (t1 - t0) * k as f64 / n as f64))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                (lo.min(x), hi.max(x))
            })
    }

    #[test]
    fn the_extent_of_each_shape_is_what_its_samples_reach_within_the_span() {
        let shapes = [
            Shape::Constant { value: 0.3 },
            Shape::Step {
                time: 1.0,
                before: 0.0,
                after: 5.0,
            },
            Shape::Step {
                time: 3.0,
                before: 0.0,
                after: 5.0,
            },
            Shape::Ramp {
                start: 0.5,
                end: 4.0,
                from: -1.0,
                to: 2.0,
            },
            Shape::Sine {
                amplitude: 2.0,
                frequency: 0.1,
                phase: 0.3,
                offset: 1.0,
            },
            Shape::Sine {
                amplitude: -0.5,
                frequency: 0.3,
                phase: -2.0,
                offset: 0.0,
            },
            Shape::Sine {
                amplitude: 1.0,
                frequency: 5.0,
                phase: 0.0,
                offset: 0.0,
            },
            Shape::Table {
                times: vec![0.0, 0.5, 1.5, 2.5],
                values: vec![0.0, 9.0, -3.0, 1.0],
                hold: false,
            },
        ];
        for shape in &shapes {
            let (lo, hi) = shape.extent(0.2, 2.0);
            let (slo, shi) = sampled(shape, 0.2, 2.0);
            assert!(
                (lo - slo).abs() < 1e-9 && (hi - shi).abs() < 1e-9,
                "{shape:?}: {lo}..{hi} against sampled {slo}..{shi}"
            );
        }
    }

    #[test]
    fn a_table_gives_the_same_value_from_any_row_it_starts_looking_at() {
        // Times that repeat (a step inside the table) and a span of one row.
        let times = vec![0.0, 0.5, 0.5, 1.0, 2.0, 2.0, 2.0, 3.5, 4.0];
        let values = vec![1.0, 2.0, -1.0, 4.0, 0.5, 7.0, 3.0, -2.0, 6.0];
        let mut ts: Vec<f64> = (0..=500).map(|k| -0.5 + k as f64 * 0.01).collect();
        ts.extend((0..=500).rev().map(|k| -0.5 + k as f64 * 0.0123));
        ts.extend([
            0.5,
            2.0,
            2.0,
            0.0,
            4.0,
            9.0,
            -1.0,
            f64::NAN,
            3.5,
            f64::INFINITY,
            1.0,
        ]);
        // By counting the rows at or before t.
        let reference = |hold: bool, t: f64| {
            let i = times.iter().filter(|&&x| x <= t).count();
            if i == 0 {
                values[0]
            } else if i == times.len() || hold {
                values[i - 1]
            } else {
                let (t0, t1) = (times[i - 1], times[i]);
                values[i - 1] + (values[i] - values[i - 1]) * (t - t0) / (t1 - t0)
            }
        };
        for hold in [false, true] {
            let shape = Shape::Table {
                times: times.clone(),
                values: values.clone(),
                hold,
            };
            for start in 0..=times.len() + 2 {
                let mut row = start;
                for &t in &ts {
                    let (near, exact) = (shape.at_near(t, &mut row), reference(hold, t));
                    assert!(
                        near.to_bits() == exact.to_bits(),
                        "hold {hold}, t = {t}: {near} against {exact} (from row {start})"
                    );
                    assert!(row <= times.len());
                }
            }
        }
    }

    #[test]
    fn every_kind_of_signal() {
        let step = Shape::Step {
            time: 1.0,
            before: 2.0,
            after: 3.0,
        };
        assert_eq!(
            (step.at(0.999), step.at(1.0), step.at(5.0)),
            (2.0, 3.0, 3.0)
        );
        let ramp = Shape::Ramp {
            start: 1.0,
            end: 3.0,
            from: 0.0,
            to: 4.0,
        };
        assert_eq!(
            (ramp.at(0.0), ramp.at(2.0), ramp.at(3.0), ramp.at(9.0)),
            (0.0, 2.0, 4.0, 4.0)
        );
        let sine = Shape::Sine {
            amplitude: 2.0,
            frequency: 0.25,
            phase: 0.0,
            offset: 1.0,
        };
        assert!((sine.at(1.0) - 3.0).abs() < 1e-15 && (sine.at(2.0) - 1.0).abs() < 1e-15);
        let (times, values) = (vec![0.0, 1.0, 1.0, 3.0], vec![0.0, 10.0, 20.0, 40.0]);
        let lin = Shape::Table {
            times: times.clone(),
            values: values.clone(),
            hold: false,
        };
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
        let hold = Shape::Table {
            times,
            values,
            hold: true,
        };
        assert_eq!(
            (hold.at(0.5), hold.at(1.0), hold.at(2.9), hold.at(3.0)),
            (0.0, 20.0, 20.0, 40.0)
        );
        assert_eq!(Shape::Constant { value: 7.0 }.at(123.0), 7.0);
        assert_eq!(
            Shape::Ramp {
                start: 2.0,
                end: 1.0,
                from: 0.0,
                to: 1.0
            }
            .problem()
            .unwrap(),
            "ramp end = 1 is before its start = 2"
        );
    }

    #[test]
    fn tables_are_read_by_name_or_position_and_checked() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("t.csv");
        std::fs::write(&f, "time, u, on\n0, 1, false\n2, 3, true\n").unwrap();
        let both = (vec![0.0, 2.0], vec![1.0, 3.0]);
        assert_eq!(
            read_table(&f, Column::Name("time"), Column::Name("u")).unwrap(),
            both
        );
        assert_eq!(
            read_table(&f, Column::Index(0), Column::Index(1)).unwrap(),
            both
        );
        assert_eq!(
            read_table(&f, Column::Index(0), Column::Index(2))
                .unwrap()
                .1,
            vec![0.0, 1.0]
        );
        let err = |t, v| read_table(&f, t, v).unwrap_err();
        assert!(err(Column::Index(0), Column::Name("v"))
            .contains("no column \"v\" (the columns are time, u, on)"));
        assert!(err(Column::Index(0), Column::Index(3))
            .contains("no column 3 (the columns are 0 to 2: time, u, on)"));
        std::fs::write(&f, "time,u\n2,1\n1,3\n").unwrap();
        assert!(err(Column::Index(0), Column::Index(1)).contains("line 3: time 1 goes back from 2"));
        std::fs::write(&f, "time,u\n0,x\n").unwrap();
        assert!(err(Column::Index(0), Column::Name("u"))
            .contains("line 2: column \"u\" is not a finite number"));
        std::fs::write(&f, "time,u\n").unwrap();
        assert!(err(Column::Index(0), Column::Index(1)).contains("the table has no rows"));
    }
}
