//! The plant's values in a serialized FMU state beyond its variable table: one struct, whose
//! one layout both saving and loading follow.

use super::*;

/// The internal state of a plant, as an FMU state saves it.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Saved {
    pub(super) x: State,
    pub(super) contact: [Contact; 2],
    pub(super) h_next: f64,
    pub(super) bridge: Bridge,
    /// The angle of the trigonometric anchor.
    pub(super) anchor: f64,
    /// The carried derivative, if it holds at `x`: its voltages and the derivative.
    pub(super) carried: Option<(f64, f64, State)>,
}

/// The number of values: x (6), the contacts (2), h_next, the bridge's times over i_max (2),
/// its trips (2) and the last clear_error, the anchor's angle, then the carried derivative's
/// flag, voltages (2) and derivative (6), zeros without one.
pub(super) const SAVED_VALUES: usize = 24;

fn contact_code(c: Contact) -> f64 {
    c as u8 as f64
}

impl Saved {
    /// Appends the values in their layout.
    pub(super) fn write(&self, out: &mut Vec<f64>) {
        out.extend_from_slice(&self.x);
        out.extend(self.contact.map(contact_code));
        out.push(self.h_next);
        out.extend(self.bridge.over);
        out.extend(self.bridge.tripped.map(f64::from));
        out.push(f64::from(self.bridge.clear_seen));
        out.push(self.anchor);
        match &self.carried {
            Some((u_r, u_s, dx)) => {
                out.extend([1.0, *u_r, *u_s]);
                out.extend_from_slice(dx);
            }
            None => out.extend([0.0; 9]),
        }
    }

    /// The values of `data` in their layout, each checked for what it can be on its own
    /// (whether the state fits the stops is the plant's to check).
    pub(super) fn read(data: &[f64]) -> Result<Saved, String> {
        if data.len() != SAVED_VALUES {
            return Err(format!(
                "{} internal values, expected {SAVED_VALUES}",
                data.len()
            ));
        }
        if data.iter().any(|v| !v.is_finite()) {
            return Err("non-finite value".into());
        }
        let contact = |v: f64| match v {
            0.0 => Ok(Contact::Free),
            1.0 => Ok(Contact::AtMin),
            2.0 => Ok(Contact::AtMax),
            _ => Err("unknown contact mode".to_string()),
        };
        let flag = |v: f64| match v {
            0.0 => Ok(false),
            1.0 => Ok(true),
            _ => Err("a bridge flag is neither 0 nor 1".to_string()),
        };
        let six = |at: usize| -> State { data[at..at + 6].try_into().expect("six values") };
        if data[8] <= 0.0 {
            return Err("non-positive step size".into());
        }
        let contacts = [contact(data[6])?, contact(data[7])?];
        if data[9] < 0.0 || data[10] < 0.0 {
            return Err("negative overcurrent time".into());
        }
        let bridge = Bridge {
            over: [data[9], data[10]],
            tripped: [flag(data[11])?, flag(data[12])?],
            clear_seen: flag(data[13])?,
        };
        let carried = match data[15] {
            0.0 => None,
            1.0 => Some((data[16], data[17], six(18))),
            _ => return Err("the carried derivative's flag is neither 0 nor 1".into()),
        };
        Ok(Saved {
            x: six(0),
            contact: contacts,
            h_next: data[8],
            bridge,
            anchor: data[14],
            carried,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_saved_state_reads_back_as_it_was_written_and_each_bad_value_is_named() {
        let saved = Saved {
            x: [1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
            contact: [Contact::AtMin, Contact::AtMax],
            h_next: 1e-3,
            bridge: Bridge {
                over: [0.01, 0.0],
                tripped: [true, false],
                clear_seen: true,
            },
            anchor: 0.25,
            carried: Some((7.0, 4.0, [0.5; 6])),
        };
        let mut data = Vec::new();
        saved.write(&mut data);
        assert_eq!(data.len(), SAVED_VALUES);
        assert_eq!(Saved::read(&data).unwrap(), saved);
        let without = Saved {
            carried: None,
            ..saved.clone()
        };
        let mut zeros = Vec::new();
        without.write(&mut zeros);
        assert_eq!(Saved::read(&zeros).unwrap(), without);
        for (at, value, why) in [
            (6, 3.0, "unknown contact mode"),
            (8, 0.0, "non-positive step size"),
            (10, -1.0, "negative overcurrent time"),
            (12, 0.5, "a bridge flag is neither 0 nor 1"),
            (15, 2.0, "the carried derivative's flag is neither 0 nor 1"),
            (3, f64::NAN, "non-finite value"),
        ] {
            let mut bad = data.clone();
            bad[at] = value;
            assert_eq!(Saved::read(&bad).unwrap_err(), why, "value {at}");
        }
        assert!(Saved::read(&data[1..])
            .unwrap_err()
            .contains("23 internal values"));
    }
}
