use super::*;

const XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="M" instantiationToken="{tok}" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="M" canHandleVariableCommunicationStepSize="true"
      canGetAndSetFMUState="true" canSerializeFMUState="false" providesDirectionalDerivatives="true"
      hasEventMode="false"/>
  <UnitDefinitions>
    <Unit name="rad"><BaseUnit rad="1"/><DisplayUnit name="deg" factor="57.29577951308232" inverse="false"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="Angle" quantity="Angle" unit="rad" displayUnit="deg"/>
    <Int32Type name="Count" min="0"/>
    <EnumerationType name="Mode"><Item name="a" value="1"/><Item name="b" value="2"/></EnumerationType>
    <Float32Type name="Small"/>
  </TypeDefinitions>
  <LogCategories><Category name="logAll"/></LogCategories>
  <DefaultExperiment startTime="0" stopTime="2.5" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="x" valueReference="1" causality="output" initial="calculated" declaredType="Angle">
      <Alias name="x_alias" description="same"/>
      <Annotations><Annotation type="t"/></Annotations>
    </Float64>
    <Float64 name="der(x)" valueReference="2" causality="local" derivative="1"/>
    <Int32 name="n" valueReference="3" causality="parameter" variability="fixed" start="4" declaredType="Count"/>
    <Int64 name="big" valueReference="4" causality="input" start="-9000000000000000000"/>
    <Boolean name="flag" valueReference="5" causality="output" start="true"/>
    <String name="soil" valueReference="6" causality="parameter" variability="fixed"><Start value="sand 100%"/></String>
    <Enumeration name="mode" valueReference="7" causality="structuralParameter" variability="fixed" declaredType="Mode" start="2"/>
    <Float32 name="f32" valueReference="8" causality="output"/>
    <Float64 name="vec" valueReference="9" causality="output" start="1 2 3"><Dimension start="3"/></Float64>
    <Binary name="blob" valueReference="10" causality="output"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1" dependencies="4 3" dependenciesKind="dependent constant"/>
    <Output valueReference="5"/>
    <ContinuousStateDerivative valueReference="2" dependencies=""/>
    <InitialUnknown valueReference="1" dependencies=""/>
    <EventIndicator valueReference="9"/>
  </ModelStructure>
</fmiModelDescription>"#;

#[test]
fn converts_every_variable_type_to_the_form_the_master_reads() {
    let md = parse(XML).unwrap();
    assert_eq!(
        (md.fmi_version.as_str(), md.guid.as_str()),
        ("3.0", "{tok}")
    );
    let cs = md.co_simulation.as_ref().unwrap();
    assert!(cs.can_handle_variable_communication_step_size && cs.can_get_and_set_fmu_state);
    assert!(!cs.can_serialize_fmu_state && cs.provides_directional_derivative);
    let names: Vec<&str> = md
        .model_variables
        .variables
        .iter()
        .map(|v| v.name.as_str())
        .collect();
    assert_eq!(
        names,
        [
            "time", "x", "x_alias", "der(x)", "n", "big", "flag", "soil", "mode", "f32", "vec",
            "blob"
        ]
    );
    let var = |name| md.variable(name).unwrap();
    assert_eq!(var("time").causality, Causality::Independent);
    assert_eq!(var("x").unit(&md), Some("rad"));
    assert_eq!(var("x").variability, Variability::Continuous);
    assert_eq!(var("x_alias").value_reference, 1);
    assert_eq!(var("x_alias").description.as_deref(), Some("same"));
    assert_eq!(var("der(x)").real.as_ref().unwrap().derivative, Some(2));
    assert_eq!(var("n").variable_type(), Some(VariableType::Integer));
    assert_eq!(var("n").integer.as_ref().unwrap().start, Some(4));
    assert_eq!(var("big").variable_type(), Some(VariableType::Int64));
    assert_eq!(
        var("big").int64.as_ref().unwrap().start,
        Some(-9_000_000_000_000_000_000)
    );
    // FMI 3.0: variables other than Float default to discrete.
    assert_eq!(var("big").variability, Variability::Discrete);
    assert_eq!(var("flag").boolean.as_ref().unwrap().start, Some(true));
    assert_eq!(var("soil").start_text().as_deref(), Some("sand 100%"));
    assert_eq!(var("mode").variable_type(), Some(VariableType::Enumeration));
    assert_eq!(var("mode").causality, Causality::Parameter);
    assert_eq!(var("mode").start_text().as_deref(), Some("2"));
    for (name, why) in [
        ("f32", "of type Float32"),
        ("vec", "an array of Float64"),
        ("blob", "of type Binary"),
    ] {
        assert_eq!(var(name).variable_type(), None, "{name}");
        let e = var(name).exchange_type().unwrap_err().to_string();
        assert!(e.contains(why), "{name}: {e}");
    }
    let types = &md.type_definitions.as_ref().unwrap().simple_types;
    assert_eq!(types.len(), 3, "Float32Type has no counterpart");
    assert_eq!(types[1].integer.as_ref().unwrap().min, Some(0));
    assert_eq!(types[2].enumeration.as_ref().unwrap().items[1].value, 2);
    assert_eq!(md.unit("rad").unwrap().display_units[0].name, "deg");
    assert_eq!(md.default_experiment.as_ref().unwrap().stop_time, Some(2.5));
    // ModelStructure: value references become 1-based indices (aliases count as variables).
    let outs = &md.model_structure.outputs.as_ref().unwrap().unknowns;
    assert_eq!((outs[0].index, outs[1].index), (2, 7));
    assert_eq!(outs[0].dependency_indices().unwrap(), Some(vec![6, 5]));
    assert_eq!(outs[1].dependency_indices().unwrap(), None);
    let ders = &md.model_structure.derivatives.as_ref().unwrap().unknowns;
    assert_eq!(
        (ders[0].index, ders[0].dependency_indices().unwrap()),
        (4, Some(vec![]))
    );
    assert_eq!(
        md.model_structure
            .initial_unknowns
            .as_ref()
            .unwrap()
            .unknowns
            .len(),
        1
    );
}

#[test]
fn model_exchange_only_and_broken_descriptions_are_refused_with_the_reason() {
    let me = XML.replace(
        "<CoSimulation modelIdentifier",
        "<ModelExchange modelIdentifier",
    );
    let e = parse(&me).unwrap_err();
    assert!(e.contains("only Model Exchange"), "{e}");
    for (bad, says) in [
        (
            XML.replace(r#"start="4""#, r#"start="4.5""#),
            "\"n\", attribute start",
        ),
        (
            XML.replace(r#"dependencies="4 3""#, r#"dependencies="4 99""#),
            "value reference 99",
        ),
        (
            XML.replace(r#"value="2"/></Enum"#, r#"value="3000000000"/></Enum"#),
            "outside the range",
        ),
        (
            XML.replace(
                r#"causality="output" start="true""#,
                r#"causality="output" start="yes""#,
            ),
            "not a boolean",
        ),
        (
            XML.replace(r#"instantiationToken="{tok}""#, ""),
            "instantiationToken",
        ),
    ] {
        let e = parse(&bad).unwrap_err();
        assert!(e.contains(says), "{says}: {e}");
    }
}
