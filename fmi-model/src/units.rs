//! The units models may use, with their SI base-unit exponents for `<UnitDefinitions>`.
//!
//! A unit a model names must be here; the description builder refuses any other, so that the
//! XML never declares a unit without its exponents.

use model_description::{BaseUnit, DisplayUnit, Unit};

/// `(name, kg, m, s, A, rad)` of every known unit.
const KNOWN: &[(&str, i32, i32, i32, i32, i32)] = &[
    ("1", 0, 0, 0, 0, 0),
    ("s", 0, 0, 1, 0, 0),
    ("1/s", 0, 0, -1, 0, 0),
    ("Hz", 0, 0, -1, 0, 0),
    ("m", 0, 1, 0, 0, 0),
    ("kg", 1, 0, 0, 0, 0),
    ("m/s2", 0, 1, -2, 0, 0),
    ("rad", 0, 0, 0, 0, 1),
    ("rad/s", 0, 0, -1, 0, 1),
    ("rad/s2", 0, 0, -2, 0, 1),
    ("V", 1, 2, -3, -1, 0),
    ("A", 0, 0, 0, 1, 0),
    ("Ohm", 1, 2, -3, -2, 0),
    ("V/rad", 1, 2, -3, -1, -1),
    ("V.s", 1, 2, -2, -1, 0),
    ("N.m/A", 1, 2, -2, -1, 0),
    ("kg.m2", 1, 2, 0, 0, 0),
    ("N.m.s", 1, 2, -1, 0, 0),
    ("N.m.s2", 1, 2, 0, 0, 0),
    ("N.s2", 1, 1, 0, 0, 0),
];

/// The `<Unit>` element for `name`, or `None` if the layer does not know the unit.
pub fn unit(name: &str) -> Option<Unit> {
    let &(_, kg, m, s, a, rad) = KNOWN.iter().find(|u| u.0 == name)?;
    let display_units = match name {
        "rad" => vec![DisplayUnit {
            name: "deg".into(),
            factor: 180.0 / std::f64::consts::PI,
            offset: 0.0,
        }],
        _ => vec![],
    };
    Some(Unit {
        name: name.to_string(),
        base_unit: Some(BaseUnit {
            kg,
            m,
            s,
            a,
            rad,
            ..BaseUnit::default()
        }),
        display_units,
    })
}
