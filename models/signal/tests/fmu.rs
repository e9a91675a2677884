//! HeliSignal through the FMI C entry points: each kind of signal on the communication grid,
//! tables from the resources folder, and the errors that name the parameter.

use fmi_export::fmi_sys::fmi2::*;
use fmi_export::testing::{instantiate_at, Instance};
use heli_signal::HeliSignal;

const OK: fmi2Status = fmi2Status_fmi2OK;
const ERROR: fmi2Status = fmi2Status_fmi2Error;
const Y: u32 = 1;
const KIND: u32 = 10;
const STEP_TIME: u32 = 12;
const AFTER: u32 = 14;
const TABLE_COLUMN: u32 = 24;
const HOLD: u32 = 25;

fn run(s: &Instance<HeliSignal>, h: f64, n: usize, accumulate: bool) -> Vec<f64> {
    assert_eq!(s.setup(None, 0.0, None), OK);
    assert_eq!(s.enter_init(), OK);
    assert_eq!(s.exit_init(), OK);
    let mut y = vec![s.real(Y)];
    let mut t = 0.0;
    for k in 0..n {
        let now = if accumulate { t } else { k as f64 * h };
        assert_eq!(s.do_step(now, h), OK);
        t = now + h;
        y.push(s.real(Y));
    }
    y
}

#[test]
fn a_step_comes_at_the_same_point_whether_the_master_adds_or_multiplies_its_steps() {
    for accumulate in [false, true] {
        let s = Instance::<HeliSignal>::new(&format!("step{accumulate}"));
        s.set_integer(&[KIND], &[1]);
        s.set_real(&[STEP_TIME, AFTER], &[0.8, 2.0]);
        let y = run(&s, 0.1, 10, accumulate);
        // Eight steps of 0.1 add up to 0.7999999999999999, short of 0.8 = 8 * 0.1: the point
        // is taken on the grid, and the step comes there.
        let expected: Vec<f64> = (0..=10).map(|k| if k >= 8 { 2.0 } else { 0.0 }).collect();
        assert_eq!(y, expected, "accumulate = {accumulate}");
    }
}

#[test]
fn a_table_is_read_from_the_resources_folder() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("table.csv"), "t,a,b\n0,0,5\n1,10,6\n").unwrap();
    let uri = format!("file://{}", dir.path().display());
    let make = |name: &str| {
        instantiate_at::<HeliSignal>(
            name,
            &fmi_export::guid::<HeliSignal>(),
            fmi2Type_fmi2CoSimulation,
            false,
            Some(&uri),
        )
        .unwrap()
    };
    let linear = make("linear");
    linear.set_integer(&[KIND], &[4]);
    assert_eq!(run(&linear, 0.5, 3, false), [0.0, 5.0, 10.0, 10.0]);
    let held = make("held");
    held.set_integer(&[KIND, TABLE_COLUMN], &[4, 2]);
    held.set_boolean(&[HOLD], &[true]);
    assert_eq!(run(&held, 0.25, 5, false), [5.0, 5.0, 5.0, 5.0, 6.0, 6.0]);
    let missing = make("missing");
    missing.set_integer(&[KIND, TABLE_COLUMN], &[4, 3]);
    assert_eq!(missing.setup(None, 0.0, None), OK);
    assert_eq!(missing.enter_init(), ERROR);
    let line = missing.last_line();
    assert!(
        line.contains("no column 3 (the columns are 0 to 2: t, a, b)"),
        "{line}"
    );
}

#[test]
fn a_table_without_a_resources_folder_or_an_unknown_kind_is_refused_with_the_reason() {
    let s = Instance::<HeliSignal>::new("no-resources");
    s.set_integer(&[KIND], &[4]);
    assert_eq!(s.setup(None, 0.0, None), OK);
    assert_eq!(s.enter_init(), ERROR);
    let line = s.last_line();
    assert!(
        line.contains("reads resources/table.csv, but fmuResourceLocation named no local folder"),
        "{line}"
    );
    let s = Instance::<HeliSignal>::new("kind");
    assert_eq!(s.set_integer(&[KIND], &[7]), ERROR);
    assert!(s.last_line().contains("kind"), "{}", s.last_line());
}

/// Sets `parameters` (by name, from the variable table) on `s`.
fn set_parameters(s: &Instance<HeliSignal>, parameters: &[(&str, heli_signal::Parameter)]) {
    use fmi_export::Model;
    for (name, p) in parameters {
        let vr = HeliSignal::variables()
            .iter()
            .find(|v| v.name == *name)
            .unwrap_or_else(|| panic!("HeliSignal has no parameter {name}"))
            .value_reference;
        let status = match *p {
            heli_signal::Parameter::Real(x) => s.set_real(&[vr], &[x]),
            heli_signal::Parameter::Integer(k) => s.set_integer(&[vr], &[k]),
            heli_signal::Parameter::Boolean(b) => s.set_boolean(&[vr], &[b]),
        };
        assert_eq!(status, OK, "{name}: {}", s.last_line());
    }
}

#[test]
fn the_parameters_of_a_shape_make_the_fmu_produce_that_shape() {
    use heli_signal::Shape;
    let shapes = [
        Shape::Constant { value: -2.5 },
        Shape::Step {
            time: 0.3,
            before: 1.0,
            after: -4.0,
        },
        Shape::Ramp {
            start: 0.2,
            end: 0.7,
            from: 3.0,
            to: 5.0,
        },
        Shape::Sine {
            amplitude: 2.0,
            frequency: 1.5,
            phase: 0.4,
            offset: -1.0,
        },
    ];
    for (k, shape) in shapes.iter().enumerate() {
        let s = Instance::<HeliSignal>::new(&format!("shape{k}"));
        set_parameters(&s, &heli_signal::parameters(shape, (0, 1)));
        let y = run(&s, 0.1, 10, false);
        let want: Vec<f64> = (0..=10).map(|i| shape.at(i as f64 * 0.1)).collect();
        assert_eq!(y, want, "{shape:?}");
    }
    // A table's: its columns, and hold only when true.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("table.csv"), "t,a,b\n0,0,5\n1,10,6\n").unwrap();
    let uri = format!("file://{}", dir.path().display());
    for hold in [false, true] {
        let table = Shape::Table {
            times: vec![],
            values: vec![],
            hold,
        };
        let parameters = heli_signal::parameters(&table, (0, 2));
        assert_eq!(parameters.iter().any(|(n, _)| *n == "hold"), hold);
        let s = instantiate_at::<HeliSignal>(
            &format!("table{hold}"),
            &fmi_export::guid::<HeliSignal>(),
            fmi2Type_fmi2CoSimulation,
            false,
            Some(&uri),
        )
        .unwrap();
        set_parameters(&s, &parameters);
        let want = if hold {
            [5.0, 5.0, 6.0]
        } else {
            [5.0, 5.5, 6.0]
        };
        assert_eq!(run(&s, 0.5, 2, false), want);
    }
}
