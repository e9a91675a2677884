use model_description::*;

fn sample() -> ModelDescription {
    let mut phi = ScalarVariable::new(
        "phi_H",
        7,
        VariableType::Real,
        Causality::Output,
        Variability::Continuous,
    );
    phi.description = Some("pitch angle <horizontal> & \"quoted\"".into());
    phi.unit = Some("rad".into());
    phi.initial = Some(Initial::Calculated);
    let mut u = ScalarVariable::new(
        "U_R",
        1,
        VariableType::Real,
        Causality::Input,
        Variability::Continuous,
    );
    u.start = Some("7.0331".into());
    u.unit = Some("V".into());
    u.min = Some(f64::NEG_INFINITY);
    u.max = Some(16.0);
    u.nominal = Some(1e-5);
    let mut lin = ScalarVariable::new(
        "linear",
        2,
        VariableType::Boolean,
        Causality::Parameter,
        Variability::Fixed,
    );
    lin.start = Some("false".into());
    let mut n = ScalarVariable::new(
        "n",
        3,
        VariableType::Integer,
        Causality::Parameter,
        Variability::Tunable,
    );
    n.start = Some("-4".into());
    n.min = Some(-10.0);
    let mut s = ScalarVariable::new(
        "label",
        4,
        VariableType::String,
        Causality::Parameter,
        Variability::Fixed,
    );
    s.start = Some("a < b".into());
    ModelDescription {
        fmi_version: "2.0".into(),
        model_name: "Test".into(),
        guid: "{1234}".into(),
        description: Some("a test".into()),
        generation_tool: Some("tests".into()),
        generation_date_and_time: Some("2026-12-14T00:00:00Z".into()),
        variable_naming_convention: Some("flat".into()),
        number_of_event_indicators: Some(0),
        co_simulation: Some(CoSimulation {
            model_identifier: "Test".into(),
            can_handle_variable_communication_step_size: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            max_output_derivative_order: 1,
            ..Default::default()
        }),
        unit_definitions: vec![
            Unit {
                name: "rad".into(),
                base_unit: Some(BaseUnit {
                    rad: 1,
                    ..Default::default()
                }),
                display_units: vec![DisplayUnit {
                    name: "deg".into(),
                    factor: 0.017453292519943295,
                    offset: 0.0,
                }],
            },
            Unit {
                name: "V".into(),
                base_unit: Some(BaseUnit {
                    kg: 1,
                    m: 2,
                    s: -3,
                    a: -1,
                    ..Default::default()
                }),
                display_units: vec![],
            },
        ],
        type_definitions: vec![SimpleType {
            quantity: Some("Angle".into()),
            unit: Some("rad".into()),
            display_unit: Some("deg".into()),
            min: Some(-3.5),
            nominal: Some(1.0),
            ..SimpleType::new("Angle", VariableType::Real)
        }],
        log_categories: vec![LogCategory {
            name: "logEvents".into(),
            description: Some("events".into()),
        }],
        default_experiment: Some(DefaultExperiment {
            start_time: Some(0.0),
            stop_time: Some(10.0),
            tolerance: None,
            step_size: Some(1e-3),
        }),
        model_variables: vec![u, lin, n, s, phi],
        model_structure: ModelStructure {
            outputs: vec![Unknown {
                index: 5,
                dependencies: Some(vec![]),
                dependencies_kind: None,
            }],
            derivatives: vec![],
            initial_unknowns: vec![Unknown {
                index: 5,
                dependencies: Some(vec![1]),
                dependencies_kind: Some(vec![DependencyKind::Dependent]),
            }],
            event_indicators: vec![],
        },
        ..Default::default()
    }
}

#[test]
fn written_xml_reads_back_identical() {
    let md = sample();
    let xml = to_xml(&md);
    let back = from_xml(&xml).expect("reads back");
    assert_eq!(back, md);
    // And the second round is byte-identical.
    assert_eq!(to_xml(&back), xml);
    assert!(problems(&md).is_empty(), "{:?}", problems(&md));
}

#[test]
fn doubles_round_trip_bit_exact() {
    for x in [
        0.0298,
        1e-5,
        60.0 * std::f64::consts::PI / 180.0,
        7.033_103_254_2,
        -0.0,
        1e300,
        f64::MIN_POSITIVE,
    ] {
        let t = format_f64(x);
        assert_eq!(t.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{t}");
    }
    assert_eq!(format_f64(f64::INFINITY), "INF");
}

fn err(xml: &str) -> ReadError {
    from_xml(xml).expect_err("must be rejected")
}

#[test]
fn malformed_xml_names_the_line() {
    let e = err("<?xml version=\"1.0\"?>\n<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">\n<ModelVariables>\n</ModelVariable>\n");
    assert_eq!(e.line, 4, "{e}");
    assert!(e.to_string().contains("malformed XML"), "{e}");
}

#[test]
fn a_large_description_reads_and_its_lines_are_counted_right() {
    // Tools export descriptions with tens of thousands of variables; the line of each element
    // is counted on from the previous one (not from the start, which is quadratic).
    let n = 20_000;
    let mut xml = String::from(
        "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">\n<CoSimulation modelIdentifier=\"m\"/>\n<ModelVariables>\n",
    );
    for i in 0..n {
        // Every other one an alias of the one before (the same value reference).
        let vr = i - i % 2;
        xml += &format!(
            "<ScalarVariable name=\"p{i}\" valueReference=\"{vr}\" causality=\"parameter\" variability=\"fixed\">\n  <Real start=\"{vr}\"/>\n</ScalarVariable>\n"
        );
    }
    let good = xml.clone() + "</ModelVariables>\n<ModelStructure/>\n</fmiModelDescription>\n";
    let md = from_xml(&good).unwrap();
    assert_eq!(md.model_variables.len(), n);
    assert_eq!(problems(&md), Vec::<String>::new());
    // A variable without its type element, after all the others: line 4 + 3 n.
    let bad = xml
        + "<ScalarVariable name=\"last\" valueReference=\"99999\"/>\n</ModelVariables>\n<ModelStructure/>\n</fmiModelDescription>\n";
    let e = err(&bad);
    assert_eq!(
        (e.line, e.element.as_str()),
        (4 + 3 * n, "ScalarVariable"),
        "{e}"
    );
}

#[test]
fn a_declared_type_gives_the_defaults_and_the_variable_overrides_them() {
    // The way tools export units: on a SimpleType, which the variables declare.
    let head = "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">\n<UnitDefinitions><Unit name=\"rad\"/><Unit name=\"m\"/></UnitDefinitions>\n<TypeDefinitions>\n<SimpleType name=\"Modelica.SIunits.Angle\"><Real quantity=\"Angle\" unit=\"rad\" displayUnit=\"deg\" min=\"-4\" max=\"4\" nominal=\"0.5\"/></SimpleType>\n<SimpleType name=\"Count\"><Integer min=\"0\"/></SimpleType>\n</TypeDefinitions>\n<ModelVariables>\n";
    let tail = "</ModelVariables><ModelStructure/></fmiModelDescription>";
    let xml = format!(
        "{head}<ScalarVariable name=\"phi\" valueReference=\"1\"><Real declaredType=\"Modelica.SIunits.Angle\"/></ScalarVariable>\n\
         <ScalarVariable name=\"psi\" valueReference=\"2\"><Real declaredType=\"Modelica.SIunits.Angle\" unit=\"m\" max=\"1\"/></ScalarVariable>\n\
         <ScalarVariable name=\"n\" valueReference=\"1\" variability=\"discrete\"><Integer declaredType=\"Count\"/></ScalarVariable>\n{tail}"
    );
    let md = from_xml(&xml).unwrap();
    let phi = md.variable("phi").unwrap();
    assert_eq!(
        (
            phi.quantity.as_deref(),
            phi.unit.as_deref(),
            phi.display_unit.as_deref()
        ),
        (Some("Angle"), Some("rad"), Some("deg"))
    );
    assert_eq!(
        (phi.min, phi.max, phi.nominal),
        (Some(-4.0), Some(4.0), Some(0.5))
    );
    let psi = md.variable("psi").unwrap();
    assert_eq!(
        (psi.unit.as_deref(), psi.min, psi.max),
        (Some("m"), Some(-4.0), Some(1.0))
    );
    assert_eq!(md.variable("n").unwrap().min, Some(0.0));
    assert_eq!(problems(&md), Vec::<String>::new());
    // Written out again, the inherited attributes are explicit and read back the same.
    assert_eq!(from_xml(&to_xml(&md)).unwrap(), md);
    // A type that is not defined, or one of another kind, is an error at the variable.
    let e = err(&format!(
        "{head}<ScalarVariable name=\"x\" valueReference=\"1\"><Real declaredType=\"Length\"/></ScalarVariable>\n{tail}"
    ));
    assert_eq!(
        (e.line, e.attribute.as_deref()),
        (8, Some("declaredType")),
        "{e}"
    );
    assert!(
        e.message
            .contains("\"Length\" (variable \"x\") is not a SimpleType"),
        "{e}"
    );
    let e = err(&format!(
        "{head}<ScalarVariable name=\"x\" valueReference=\"1\"><Real declaredType=\"Count\"/></ScalarVariable>\n{tail}"
    ));
    assert!(
        e.message
            .contains("\"Count\" is a type of Integer variables, but \"x\" is a Real"),
        "{e}"
    );
}

#[test]
fn what_may_be_set_before_initialization() {
    use Causality as C;
    use Variability as V;
    let var = |c, v, i| ScalarVariable {
        initial: i,
        ..ScalarVariable::new("x", 1, VariableType::Real, c, v)
    };
    assert!(var(C::Parameter, V::Fixed, None).settable_before_initialization());
    assert!(var(C::Input, V::Continuous, None).settable_before_initialization());
    // A state's start value, as tools export it.
    assert!(var(C::Local, V::Continuous, Some(Initial::Exact)).settable_before_initialization());
    assert!(var(C::Output, V::Continuous, Some(Initial::Approx)).settable_before_initialization());
    assert!(!var(C::Output, V::Continuous, None).settable_before_initialization());
    assert!(!var(C::CalculatedParameter, V::Fixed, None).settable_before_initialization());
    assert!(!var(C::Local, V::Constant, None).settable_before_initialization());
}

#[test]
fn missing_attribute_names_element_and_attribute() {
    let xml = "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">\n<ModelVariables>\n  <ScalarVariable name=\"x\">\n<Real/></ScalarVariable>\n</ModelVariables><ModelStructure/></fmiModelDescription>";
    let e = err(xml);
    assert_eq!(
        (e.line, e.element.as_str(), e.attribute.as_deref()),
        (3, "ScalarVariable", Some("valueReference")),
        "{e}"
    );
}

#[test]
fn bad_enum_value_lists_the_allowed_ones() {
    let xml = "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\"><ModelVariables>\n<ScalarVariable name=\"x\" valueReference=\"1\" causality=\"inputt\"><Real/></ScalarVariable></ModelVariables><ModelStructure/></fmiModelDescription>";
    let e = err(xml);
    assert_eq!(e.attribute.as_deref(), Some("causality"));
    assert!(
        e.message.contains("parameter, calculatedParameter, input"),
        "{e}"
    );
}

#[test]
fn incomplete_documents_are_rejected() {
    assert!(err("").message.contains("no root"));
    assert!(
        err("<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">")
            .message
            .contains("not closed")
    );
    assert!(
        err("<fmiModelDescription fmiVersion=\"3.0\" modelName=\"m\" guid=\"g\"/>")
            .message
            .contains("FMI 2.0")
    );
    assert!(
        err("<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\"/>")
            .message
            .contains("ModelVariables")
    );
    let bad_start = "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\"><ModelVariables><ScalarVariable name=\"x\" valueReference=\"1\"><Real start=\"abc\"/></ScalarVariable></ModelVariables><ModelStructure/></fmiModelDescription>";
    assert_eq!(err(bad_start).attribute.as_deref(), Some("start"));
    let bad_index = "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\"><ModelVariables/><ModelStructure><Outputs><Unknown index=\"3\"/></Outputs></ModelStructure></fmiModelDescription>";
    assert!(err(bad_index).message.contains("outside ModelVariables"));
}

#[test]
fn consistency_problems_are_found() {
    let mut md = sample();
    md.model_variables[4].start = Some("1".into()); // calculated output with a start
    md.model_variables[0].start = None; // input without start
    md.model_structure.outputs.clear();
    md.model_variables[1].variability = Variability::Continuous; // continuous parameter
    let p = problems(&md).join("\n");
    for needle in [
        "must not have a start",
        "needs a start value",
        "listed 0 times",
        "is not allowed",
    ] {
        assert!(p.contains(needle), "{needle} not in {p}");
    }
}

#[test]
fn a_description_nested_without_bound_is_refused_not_a_stack_overflow() {
    let depth = 130_000;
    let mut xml =
        String::from("<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">\n");
    xml += &"<a>".repeat(depth);
    xml += &"</a>".repeat(depth);
    xml += "</fmiModelDescription>\n";
    let e = err(&xml);
    assert!(e.message.contains("nested deeper than 64 levels"), "{e}");
    assert_eq!((e.line, e.element.as_str()), (2, "a"), "{e}");
}

#[test]
fn a_name_used_twice_is_ambiguous_and_a_continuous_integer_is_a_problem() {
    let xml = "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">\n<ModelVariables>\n\
        <ScalarVariable name=\"x\" valueReference=\"1\" causality=\"parameter\" variability=\"fixed\"><Real start=\"1\"/></ScalarVariable>\n\
        <ScalarVariable name=\"x\" valueReference=\"2\" causality=\"parameter\" variability=\"fixed\"><Real start=\"2\"/></ScalarVariable>\n\
        <ScalarVariable name=\"n\" valueReference=\"1\" causality=\"local\" variability=\"continuous\"><Integer/></ScalarVariable>\n\
        </ModelVariables>\n<ModelStructure/>\n</fmiModelDescription>\n";
    let md = from_xml(xml).unwrap();
    assert_eq!(
        model_description::ambiguities(&md),
        ["variable name \"x\" is not unique"]
    );
    let p = problems(&md);
    assert!(
        p.contains(&"variable name \"x\" is not unique".to_string()),
        "{p:?}"
    );
    assert!(
        p.contains(
            &"\"n\" is Integer and continuous; only Real variables can be continuous".to_string()
        ),
        "{p:?}"
    );
}

#[test]
fn the_fmi3_form_reads_back_as_the_same_description() {
    let mut md = sample();
    let mut time = ScalarVariable::new(
        "time",
        0,
        VariableType::Real,
        Causality::Independent,
        Variability::Continuous,
    );
    time.description = Some("Simulation time".into());
    md.model_variables.push(time);
    let xml = to_fmi3_xml(&md, Fmi3Capabilities::default()).expect("writes");
    assert!(xml.contains("<Start value=\"a &lt; b\"/>"), "{xml}");
    let back = from_fmi3_xml(&xml).expect("reads back");
    // What FMI 3.0 has no word for comes back as its default.
    let mut expected = md.clone();
    expected.fmi_version = "3.0".into();
    expected.number_of_event_indicators = Some(0);
    assert_eq!(back.md, expected);
    assert_eq!(back.co_simulation, Some(Fmi3CoSimulation::default()));
    assert_eq!(
        to_fmi3_xml(&back.md, Fmi3Capabilities::default()).unwrap(),
        xml
    );
}

#[test]
fn fmi3_what_a_scalar_importer_cannot_exchange_is_named() {
    let doc = |variable: &str| {
        format!(
            "<fmiModelDescription fmiVersion=\"3.0\" modelName=\"M\" instantiationToken=\"t\">\
             <CoSimulation modelIdentifier=\"M\"/><ModelVariables>{variable}</ModelVariables>\
             <ModelStructure/></fmiModelDescription>"
        )
    };
    let err = |variable: &str| from_fmi3_xml(&doc(variable)).unwrap_err().to_string();
    let e = err("<Float64 name=\"A\" valueReference=\"1\"><Dimension start=\"2\"/></Float64>");
    assert!(e.contains("\"A\" is an array"), "{e}");
    let e = err("<UInt64 name=\"n\" valueReference=\"1\" causality=\"parameter\" start=\"1\"/>");
    assert!(e.contains("\"n\" is a UInt64"), "{e}");
    let e =
        err("<Float64 name=\"x\" valueReference=\"1\"/><Int32 name=\"y\" valueReference=\"1\"/>");
    assert!(e.contains("also the value reference of \"x\""), "{e}");
    let e = err("<Float64 name=\"x\" valueReference=\"1\" derivative=\"9\"/>");
    assert!(
        e.contains("attribute \"derivative\"") && e.contains("9"),
        "{e}"
    );
    assert!(from_fmi3_xml(&doc("")).is_ok());
    assert!(from_xml(&doc(""))
        .unwrap_err()
        .to_string()
        .contains("not an FMI 2.0"));
}
