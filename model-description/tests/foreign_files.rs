//! Reading modelDescription files as other tools write them. The fixtures are written for this
//! test in the style of the Modelica Reference FMUs (BouncingBall, Dahlquist): attributes in
//! another order, defaults omitted, single quotes, comments, CRLF line ends, namespace
//! attributes, SourceFiles, Annotations and vendor elements this crate does not model.

use model_description::*;

const BOUNCING_BALL: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<!-- written by hand for the model-description tests -->
<fmiModelDescription
  xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
  fmiVersion="2.0"
  modelName="BouncingBall"
  description="A ball dropped from 1 m that bounces on the floor"
  guid="{1ae5e10d-9521-4de3-80b9-d0eaaa7d5af1}"
  generationTool="Hand &amp; keyboard"
  numberOfEventIndicators="1">

  <ModelExchange modelIdentifier="BouncingBall" canNotUseMemoryManagementFunctions="true"
      canGetAndSetFMUstate="true" canSerializeFMUstate="true">
    <SourceFiles>
      <File name="all.c"/>
    </SourceFiles>
  </ModelExchange>

  <CoSimulation
    modelIdentifier="BouncingBall"
    canHandleVariableCommunicationStepSize="true"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true">
    <SourceFiles>
      <File name="all.c"/>
    </SourceFiles>
  </CoSimulation>

  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
      <DisplayUnit name="g0" factor="0.10197162129779283"/>
    </Unit>
  </UnitDefinitions>

  <TypeDefinitions>
    <SimpleType name="Position"><Real quantity="Position" unit="m"/></SimpleType>
    <SimpleType name="Velocity"><Real quantity="Velocity" unit="m/s"/></SimpleType>
    <SimpleType name="Acceleration"><Real quantity="Acceleration" unit="m/s2"/></SimpleType>
  </TypeDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Log events"/>
    <Category name="logStatusError" description="Log error messages"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="3" stepSize="1e-2"/>

  <VendorAnnotations>
    <Tool name="SomeTool"><Anything at="all"/></Tool>
  </VendorAnnotations>

  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous" description="Simulation time">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="h" valueReference="1" description="Position of the ball" causality="output" variability="continuous" initial="exact">
      <Real declaredType="Position" start="1"/>
      <Annotations><Tool name="SomeTool"><Hint x="1"/></Tool></Annotations>
    </ScalarVariable>
    <ScalarVariable name="der(h)" valueReference="2" description="Derivative of h" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Velocity" derivative="2"/>
    </ScalarVariable>
    <ScalarVariable name="v" valueReference="3" description="Velocity of the ball" causality="output" variability="continuous" initial="exact">
      <Real declaredType="Velocity" start="0" reinit="true"/>
    </ScalarVariable>
    <ScalarVariable name="der(v)" valueReference="4" description="Derivative of v" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Acceleration" derivative="4"/>
    </ScalarVariable>
    <ScalarVariable name="g" valueReference="5" description="Gravity acting on the ball" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Acceleration" start="-9.81" displayUnit="g0"/>
    </ScalarVariable>
    <ScalarVariable name="e" valueReference="6" description="Coefficient of restitution" causality="parameter" variability="tunable" initial="exact">
      <Real start="0.7" min="0.5" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="v_min" valueReference="7" description="Velocity below which the ball stops bouncing" variability="constant" initial="exact">
      <Real declaredType="Velocity" start="0.1"/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="2"/>
      <Unknown index="4"/>
    </Outputs>
    <Derivatives>
      <Unknown index="3"/>
      <Unknown index="5"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="3"/>
      <Unknown index="5"/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
"#;

fn real_of(v: &ScalarVariable) -> &RealVariable {
    match &v.value {
        VariableValue::Real(r) => r,
        other => panic!("{} is not Real: {other:?}", v.name),
    }
}

#[test]
fn bouncing_ball_reads_with_the_values_in_the_file() {
    let md = ModelDescription::from_xml(BOUNCING_BALL).unwrap();
    assert_eq!(md.fmi_version, "2.0");
    assert_eq!(md.model_name, "BouncingBall");
    assert_eq!(md.guid, "{1ae5e10d-9521-4de3-80b9-d0eaaa7d5af1}");
    assert_eq!(md.generation_tool.as_deref(), Some("Hand & keyboard"));
    assert_eq!(md.number_of_event_indicators, Some(1));
    assert_eq!(
        md.variable_naming_convention,
        VariableNamingConvention::Flat
    );

    let cs = md.co_simulation.as_ref().unwrap();
    assert_eq!(md.co_simulation_model_identifier(), Some("BouncingBall"));
    assert!(cs.can_handle_variable_communication_step_size);
    assert!(cs.can_get_and_set_fmu_state && cs.can_serialize_fmu_state);
    assert!(!cs.needs_execution_tool && !cs.can_interpolate_inputs);
    assert_eq!(cs.max_output_derivative_order, 0);
    let me = md.model_exchange.as_ref().unwrap();
    assert!(me.can_not_use_memory_management_functions);
    assert!(!me.completed_integrator_step_not_needed);

    assert_eq!(md.unit_definitions.len(), 3);
    let acc = md.unit("m/s2").unwrap();
    let base = acc.base_unit.as_ref().unwrap();
    assert_eq!(
        (base.m, base.s, base.kg, base.factor, base.offset),
        (1, -2, 0, 1.0, 0.0)
    );
    assert_eq!(acc.display_units[0].name, "g0");
    assert_eq!(acc.display_units[0].factor, 0.10197162129779283);
    assert_eq!(acc.display_units[0].offset, 0.0);

    let position = md.simple_type("Position").unwrap();
    match &position.kind {
        SimpleTypeKind::Real(r) => assert_eq!(r.unit.as_deref(), Some("m")),
        other => panic!("{other:?}"),
    }
    assert_eq!(md.log_categories.len(), 2);
    assert_eq!(md.log_categories[1].name, "logStatusError");
    let de = md.default_experiment.as_ref().unwrap();
    assert_eq!(
        (de.start_time, de.stop_time, de.tolerance, de.step_size),
        (Some(0.0), Some(3.0), None, Some(0.01))
    );

    assert_eq!(md.model_variables.len(), 8);
    let time = md.variable("time").unwrap();
    assert_eq!(time.causality, Causality::Independent);
    let h = md.variable("h").unwrap();
    assert_eq!(
        (h.value_reference, h.causality, h.initial),
        (1, Causality::Output, Some(Initial::Exact))
    );
    assert_eq!(real_of(h).start, Some(1.0));
    assert_eq!(real_of(h).declared_type.as_deref(), Some("Position"));
    assert_eq!(real_of(md.variable("der(v)").unwrap()).derivative, Some(4));
    assert_eq!(real_of(md.variable("v").unwrap()).reinit, Some(true));
    let g = md.variable("g").unwrap();
    assert_eq!(
        (g.causality, g.variability),
        (Causality::Parameter, Variability::Fixed)
    );
    assert_eq!(real_of(g).start, Some(-9.81));
    let e = real_of(md.variable("e").unwrap());
    assert_eq!((e.min, e.max, e.start), (Some(0.5), Some(1.0), Some(0.7)));
    let v_min = md.variable("v_min").unwrap();
    // causality omitted in the file: the standard's default is local.
    assert_eq!(
        (v_min.causality, v_min.variability),
        (Causality::Local, Variability::Constant)
    );
    assert_eq!(md.index_of("v_min"), Some(8));

    let ms = &md.model_structure;
    let indices = |l: &[Unknown]| l.iter().map(|u| u.index).collect::<Vec<_>>();
    assert_eq!(indices(&ms.outputs), [2, 4]);
    assert_eq!(indices(&ms.derivatives), [3, 5]);
    assert_eq!(indices(&ms.initial_unknowns), [3, 5]);
    assert!(ms
        .outputs
        .iter()
        .all(|u| u.dependencies.is_none() && u.dependencies_kind.is_none()));
}

#[test]
fn bouncing_ball_written_again_reads_back_equal() {
    let md = ModelDescription::from_xml(BOUNCING_BALL).unwrap();
    assert_eq!(ModelDescription::from_xml(&md.to_xml()).unwrap(), md);
}

#[test]
fn bouncing_ball_passes_the_static_checks() {
    let md = ModelDescription::from_xml(BOUNCING_BALL).unwrap();
    assert_eq!(md.validate(), Ok(()));
}

/// A Dahlquist-style co-simulation-only file: CRLF line ends, single-quoted attributes,
/// a BOM, no UnitDefinitions/TypeDefinitions, dependencies lists with extra whitespace.
const DAHLQUIST: &str = "\u{feff}<?xml version='1.0' encoding='UTF-8'?>\r\n\
<fmiModelDescription fmiVersion='2.0' modelName='Dahlquist' guid='{221063d2-ef4a-45fe-b954-b5bfd2ce5b7d}' variableNamingConvention='flat'>\r\n\
  <CoSimulation modelIdentifier='Dahlquist' canHandleVariableCommunicationStepSize='1' canGetAndSetFMUstate='0'/>\r\n\
  <DefaultExperiment startTime='0' stopTime='10' stepSize='0.1'/>\r\n\
  <ModelVariables>\r\n\
    <ScalarVariable name='time' valueReference='0' causality='independent'><Real/></ScalarVariable>\r\n\
    <ScalarVariable name='x' valueReference='1' causality='output' initial='exact'><Real start='1'/></ScalarVariable>\r\n\
    <ScalarVariable name='der(x)' valueReference='2' initial='calculated'><Real derivative='2'/></ScalarVariable>\r\n\
    <ScalarVariable name='k' valueReference='3' causality='parameter' variability='fixed' initial='exact'><Real start='1'/></ScalarVariable>\r\n\
  </ModelVariables>\r\n\
  <ModelStructure>\r\n\
    <Outputs><Unknown index='2' dependencies='' /></Outputs>\r\n\
    <Derivatives><Unknown index='3' dependencies='  2\t 1 ' dependenciesKind='dependent  constant'/></Derivatives>\r\n\
    <InitialUnknowns><Unknown index='3'/></InitialUnknowns>\r\n\
  </ModelStructure>\r\n\
</fmiModelDescription>\r\n";

#[test]
fn dahlquist_with_bom_crlf_and_single_quotes_reads() {
    let md = ModelDescription::from_xml_bytes(DAHLQUIST.as_bytes()).unwrap();
    assert_eq!(md.model_name, "Dahlquist");
    let cs = md.co_simulation.as_ref().unwrap();
    // XML Schema booleans also allow 1 and 0.
    assert!(cs.can_handle_variable_communication_step_size);
    assert!(!cs.can_get_and_set_fmu_state);
    assert!(md.model_exchange.is_none());
    let der_x = md.variable("der(x)").unwrap();
    assert_eq!(
        (der_x.causality, der_x.variability),
        (Causality::Local, Variability::Continuous)
    );
    assert_eq!(md.model_structure.outputs[0].dependencies, Some(vec![]));
    let d = &md.model_structure.derivatives[0];
    assert_eq!(d.dependencies, Some(vec![2, 1]));
    assert_eq!(
        d.dependencies_kind,
        Some(vec![DependencyKind::Dependent, DependencyKind::Constant])
    );
    assert_eq!(md.default_experiment.as_ref().unwrap().step_size, Some(0.1));
    assert_eq!(md.validate(), Ok(()));
}
