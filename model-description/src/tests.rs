use super::*;

/// A small FMI 2.0 description with both interfaces, two states and every kind of attribute.
const FMI2: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="osc" guid="{g-1}" description="a &quot;damped&quot; oscillator &amp; more"
  generationTool="t" variableNamingConvention="flat" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="osc" completedIntegratorStepNotNeeded="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="osc" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="1"
    maxOutputDerivativeOrder="2" canGetAndSetFMUstate="true" canSerializeFMUstate="true"/>
  <UnitDefinitions><Unit name="m"><BaseUnit m="1"/></Unit><Unit name="pure"/></UnitDefinitions>
  <VendorAnnotations><Tool name="x"/></VendorAnnotations>
  <LogCategories><Category name="logCalls" description="calls"/><Category name="logStatusError"/></LogCategories>
  <DefaultExperiment startTime="0" stopTime="5" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="k" valueReference="0" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N/m" start="19600" min="100" max="1e6"/>
    </ScalarVariable>
    <ScalarVariable name="u" valueReference="1" causality="input" canHandleMultipleSetPerTimeInstant="false">
      <Real start="0" nominal="0.025"/>
    </ScalarVariable>
    <ScalarVariable name="x" valueReference="2" causality="output">
      <Real unit="m" nominal="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="v" valueReference="3" causality="output">
      <Real derivative="3"/>
    </ScalarVariable>
    <ScalarVariable name="a" valueReference="4" causality="output">
      <Real derivative="4"/>
    </ScalarVariable>
    <ScalarVariable name="n" valueReference="5" causality="parameter" variability="fixed">
      <Integer start="3" min="1"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4"/>
      <Unknown index="5" dependencies="2 3 4" dependenciesKind="constant dependent dependent"/>
    </Outputs>
    <Derivatives>
      <Unknown index="4" dependencies="4"/>
      <Unknown index="5" dependencies="2 3 4"/>
    </Derivatives>
    <InitialUnknowns><Unknown index="5" dependencies="1"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>"#;

#[test]
fn an_fmi2_description_is_read_with_every_attribute() {
    let md = ModelDescription::parse(FMI2).unwrap();
    assert_eq!(md.fmi_version, Version::Fmi2);
    assert_eq!(md.guid, "{g-1}");
    assert_eq!(
        md.description.as_deref(),
        Some("a \"damped\" oscillator & more")
    );
    assert_eq!(md.number_of_event_indicators, Some(0));
    let me = md.model_exchange.as_ref().unwrap();
    assert!(me.completed_integrator_step_not_needed && me.provides_directional_derivative);
    assert!(!me.can_get_and_set_fmu_state);
    let cs = md.co_simulation.as_ref().unwrap();
    assert!(cs.can_interpolate_inputs && cs.can_handle_variable_communication_step_size);
    assert_eq!(cs.max_output_derivative_order, 2);
    assert_eq!(md.units.len(), 2);
    assert_eq!(md.units[1].base_unit, None);
    assert_eq!(md.log_categories[0].name, "logCalls");
    assert_eq!(
        md.default_experiment.as_ref().unwrap().step_size,
        Some(0.001)
    );
    let k = &md.variables[0];
    assert_eq!(
        (k.causality, k.variability, k.initial),
        (
            Causality::Parameter,
            Variability::Tunable,
            Some(Initial::Exact)
        )
    );
    assert_eq!(
        (k.start, k.min, k.max),
        (Some(19600.0), Some(100.0), Some(1e6))
    );
    assert_eq!(k.unit.as_deref(), Some("N/m"));
    let u = &md.variables[1];
    assert_eq!(u.nominal, Some(0.025));
    assert_eq!(u.variability, Variability::Continuous, "the default");
    assert_eq!(u.can_handle_multiple_set_per_time_instant, Some(false));
    assert_eq!(
        md.variables[3].derivative,
        Some(2),
        "v = der(x): index 3 is x"
    );
    assert_eq!(md.variables[4].derivative, Some(3));
    assert_eq!(md.variables[5].ty, Type::Int32);
    assert_eq!(md.variables[5].start_text.as_deref(), Some("3"));
    assert_eq!(md.states(), vec![2, 3]);
    let out = &md.model_structure.outputs;
    assert_eq!(out[0].dependencies, Some(vec![]), "empty: on no known");
    assert_eq!(out[1].dependencies, None, "absent: on every known");
    assert_eq!(out[2].dependencies, Some(vec![1, 2, 3]));
    assert_eq!(
        out[2].dependencies_kind.as_deref().unwrap(),
        ["constant", "dependent", "dependent"]
    );
    assert_eq!(
        md.model_structure.initial_unknowns[0].dependencies,
        Some(vec![0])
    );
}

#[test]
fn the_writer_and_the_parser_agree_in_both_versions() {
    let md = ModelDescription::parse(FMI2).unwrap();
    let again = ModelDescription::parse(&md.to_xml()).unwrap();
    assert_eq!(again, md);
    let v3 = md.converted(Version::Fmi3);
    let xml = v3.to_xml();
    let back = ModelDescription::parse(&xml).unwrap();
    assert_eq!(back, v3, "{xml}");
    // and back to 2.0: the original, less what FMI 3.0 cannot say, plus the time it requires
    let two = back.converted(Version::Fmi2);
    assert_eq!(two.variables[..md.variables.len()], md.variables[..]);
    assert_eq!(two.model_structure, md.model_structure);
}

#[test]
fn fmi3_refers_by_value_reference_and_states_each_capability() {
    let md = ModelDescription::parse(FMI2)
        .unwrap()
        .converted(Version::Fmi3);
    let xml = md.to_xml();
    for want in [
        r#"fmiVersion="3.0""#,
        r#"instantiationToken="{g-1}""#,
        r#"<Float64 name="v" valueReference="3" causality="output" variability="continuous" derivative="2"/>"#,
        r#"<Int32 name="n" valueReference="5""#,
        r#"<Float64 name="time" valueReference="6" description="simulation time" causality="independent""#,
        r#"<Output valueReference="4" dependencies="1 2 3" dependenciesKind="constant dependent dependent"/>"#,
        r#"<ContinuousStateDerivative valueReference="3" dependencies="3"/>"#,
        r#"<InitialUnknown valueReference="4" dependencies="0"/>"#,
        r#"needsCompletedIntegratorStep="false""#,
        r#"providesIntermediateUpdate="false""#,
        r#"canGetAndSetFMUState="true""#,
        r#"providesDirectionalDerivatives="true""#,
        "description=\"a &quot;damped&quot; oscillator &amp; more\"",
    ] {
        assert!(xml.contains(want), "{want}\nin\n{xml}");
    }
    for absent in ["canInterpolateInputs", "numberOfEventIndicators", "guid="] {
        assert!(!xml.contains(absent), "{absent} in\n{xml}");
    }
}

#[test]
fn numbers_are_written_exactly_and_briefly() {
    for x in [19600.0, 0.4629, 1e6, 1e-300, -2.5e-7, 0.1 + 0.2, f64::MAX] {
        let s = write_num(x);
        assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{s}");
        assert!(s.len() <= 24, "{s}");
    }
    assert_eq!(write_num(19600.0), "19600");
}

fn write_num(x: f64) -> String {
    let mut md = ModelDescription::parse(FMI2).unwrap();
    md.variables[0].start = Some(x);
    let xml = md.to_xml();
    let at = xml.find("name=\"k\"").unwrap();
    let s = &xml[at..];
    let s = &s[s.find("start=\"").unwrap() + 7..];
    s[..s.find('"').unwrap()].to_string()
}

#[test]
fn bad_descriptions_are_refused_naming_what_is_wrong() {
    for (from, to, want) in [
        (
            "fmiVersion=\"2.0\"",
            "fmiVersion=\"1.0\"",
            "fmiVersion \"1.0\" is not supported",
        ),
        (" guid=\"{g-1}\"", "", "has no attribute guid"),
        (
            "start=\"19600\"",
            "start=\"lots\"",
            "<Real>: start=\"lots\" is not a number",
        ),
        (
            "causality=\"parameter\" variability=\"tunable\"",
            "causality=\"knob\" variability=\"tunable\"",
            "causality=\"knob\"",
        ),
        (
            "dependencies=\"2 3 4\" dependenciesKind",
            "dependencies=\"2 3 9\" dependenciesKind",
            "a dependency 9 is not the index of a variable (1 to 6)",
        ),
        (
            "dependencies=\"2 3 4\" dependenciesKind",
            "dependencies=\"2 x 4\" dependenciesKind",
            "\"x\" is not a variable index",
        ),
        (
            "<Real derivative=\"3\"/>",
            "<Real derivative=\"30\"/>",
            "variable \"v\": derivative 30 is not the index",
        ),
        (
            "<Real derivative=\"4\"/>",
            "<Real/>",
            "the derivative \"a\" does not say whose derivative it is",
        ),
        (
            "canInterpolateInputs=\"1\"",
            "canInterpolateInputs=\"yes\"",
            "canInterpolateInputs=\"yes\" is not true or false",
        ),
        (
            "constant dependent dependent",
            "constant dependent",
            "3 dependencies but 2 dependenciesKind",
        ),
        ("<ModelVariables>", "<ModelVariables", "not well-formed XML"),
    ] {
        assert!(FMI2.contains(from), "{from}");
        let e = ModelDescription::parse(&FMI2.replacen(from, to, 1))
            .unwrap_err()
            .to_string();
        assert!(e.contains(want), "{from} -> {to}: {e}");
    }
}

#[test]
fn an_fmi3_description_is_read_by_value_reference() {
    let xml = r#"<fmiModelDescription fmiVersion="3.0" modelName="m" instantiationToken="t">
      <CoSimulation modelIdentifier="m" canGetAndSetFMUState="true" providesDirectionalDerivatives="true"
        providesAdjointDerivatives="true" mightReturnEarlyFromDoStep="false" fixedInternalStepSize="0.01"/>
      <ModelVariables>
        <Float64 name="time" valueReference="10" causality="independent"/>
        <Float64 name="x" valueReference="20" causality="output" start="2" nominal="3"/>
        <Float64 name="der(x)" valueReference="30" derivative="20"/>
        <UInt8 name="b" valueReference="40" causality="parameter" variability="fixed" start="7"/>
        <Float64 name="p" valueReference="50" causality="structuralParameter" variability="fixed" start="1"/>
      </ModelVariables>
      <ModelStructure>
        <Output valueReference="20"/>
        <ContinuousStateDerivative valueReference="30" dependencies="20 50"/>
        <InitialUnknown valueReference="30"/>
      </ModelStructure></fmiModelDescription>"#;
    let md = ModelDescription::parse(xml).unwrap();
    assert_eq!(md.fmi_version, Version::Fmi3);
    assert_eq!(md.guid, "t");
    let cs = md.co_simulation.as_ref().unwrap();
    assert!(cs.can_get_and_set_fmu_state && cs.provides_adjoint_derivatives);
    assert_eq!(cs.fixed_internal_step_size, Some(0.01));
    assert_eq!(md.variables[2].derivative, Some(1));
    assert_eq!(md.variables[3].ty, Type::Other("UInt8".into()));
    assert_eq!(md.variables[4].causality, Causality::StructuralParameter);
    assert_eq!(md.states(), vec![1]);
    assert_eq!(
        md.model_structure.derivatives[0].dependencies,
        Some(vec![1, 4])
    );
    assert_eq!(md.index_of_vr(40), Some(3));
    let e =
        ModelDescription::parse(&xml.replace("dependencies=\"20 50\"", "dependencies=\"20 60\""))
            .unwrap_err()
            .to_string();
    assert!(
        e.contains("a dependency 60 is not the value reference of a variable"),
        "{e}"
    );
}

/// The project's own descriptions (both FMUs) read, written and read again to the same
/// description, in FMI 2.0 and converted to FMI 3.0.
#[test]
fn the_projects_descriptions_survive_a_round_trip_in_both_versions() {
    for file in [
        "../modelDescription/modelDescription.xml",
        "../modelDescription/vehicle/modelDescription.xml",
    ] {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(file);
        let md = ModelDescription::parse(&std::fs::read_to_string(path).unwrap()).unwrap();
        assert!(md.variables.len() > 20, "{file}");
        assert_eq!(ModelDescription::parse(&md.to_xml()).unwrap(), md, "{file}");
        let v3 = md.converted(Version::Fmi3);
        assert_eq!(ModelDescription::parse(&v3.to_xml()).unwrap(), v3, "{file}");
        let time = v3.variables.last().unwrap();
        assert_eq!(
            (
                time.name.as_str(),
                time.causality,
                time.value_reference as usize
            ),
            ("time", Causality::Independent, md.variables.len())
        );
    }
}
