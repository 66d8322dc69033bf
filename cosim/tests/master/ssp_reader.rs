//! The SSD reader on the layout other SSP readers need (typed connectors with units, `ssd:Units`,
//! the OSP step-size annotation, bindings on inputs, system-level prefixed bindings) and on
//! hostile references and documents.

use std::path::Path;

use cosim::ssp::{parse_ssd, parse_ssd_within};
use cosim::Value;

const OSP_LAYOUT: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"
    xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations" version="1.0" name="loop">
  <ssd:System name="loop">
    <ssd:Elements>
      <ssd:Component name="controller" source="resources/FopidController.fmu">
        <ssd:Connectors>
          <ssd:Connector name="measurement" kind="input"><ssc:Real unit="rpm"/></ssd:Connector>
          <ssd:Connector name="u" kind="output"><ssc:Real unit="A"/></ssd:Connector>
        </ssd:Connectors>
        <ssd:ParameterBindings>
          <ssd:ParameterBinding>
            <ssd:ParameterValues>
              <ssv:ParameterSet version="1.0" name="c">
                <ssv:Parameters>
                  <ssv:Parameter name="reference"><ssv:Real value="1000"/></ssv:Parameter>
                </ssv:Parameters>
              </ssv:ParameterSet>
            </ssd:ParameterValues>
          </ssd:ParameterBinding>
        </ssd:ParameterBindings>
      </ssd:Component>
      <ssd:Component name="plant" source="resources/PmsmPlant.fmu">
        <ssd:Connectors>
          <ssd:Connector name="iq_ref" kind="input"><ssc:Real unit="A"/></ssd:Connector>
          <ssd:Connector name="speed" kind="output"><ssc:Real unit="rpm"/></ssd:Connector>
        </ssd:Connectors>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="plant" startConnector="speed" endElement="controller" endConnector="measurement"/>
      <ssd:Connection startElement="controller" startConnector="u" endElement="plant" endConnector="iq_ref"/>
    </ssd:Connections>
    <ssd:ParameterBindings>
      <ssd:ParameterBinding>
        <ssd:ParameterValues>
          <ssv:ParameterSet version="1.0" name="system">
            <ssv:Parameters>
              <ssv:Parameter name="controller.reference"><ssv:Real value="1000"/></ssv:Parameter>
            </ssv:Parameters>
          </ssv:ParameterSet>
        </ssd:ParameterValues>
      </ssd:ParameterBinding>
    </ssd:ParameterBindings>
  </ssd:System>
  <ssd:Units>
    <ssc:Unit name="rpm"><ssc:BaseUnit rad="1" s="-1" factor="0.10471975511965977"/></ssc:Unit>
    <ssc:Unit name="A"><ssc:BaseUnit A="1"/></ssc:Unit>
  </ssd:Units>
  <ssd:DefaultExperiment startTime="0" stopTime="1">
    <ssd:Annotations>
      <ssc:Annotation type="com.opensimulationplatform">
        <osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="1e-4"/></osp:Algorithm>
      </ssc:Annotation>
    </ssd:Annotations>
  </ssd:DefaultExperiment>
</ssd:SystemStructureDescription>"#;

#[test]
fn the_osp_libcosim_fmpy_layout_is_read_whole() {
    let s = parse_ssd(OSP_LAYOUT, Path::new("SystemStructure.ssd"), Path::new(".")).unwrap();
    assert_eq!(s.step_size, Some(1e-4));
    assert_eq!((s.start_time, s.stop_time), (Some(0.0), Some(1.0)));
    assert!(s.system_connectors.is_empty());
    assert_eq!(s.connections.len(), 2);
    // The component binding and the system-level prefixed one, in that order.
    assert_eq!(
        s.components[0].parameters,
        vec![
            ("reference".to_string(), Value::Real(1000.0), None),
            ("reference".to_string(), Value::Real(1000.0), None),
        ]
    );
    // Without the osp:Algorithm level too; another vendor's annotation is ignored.
    let flat = OSP_LAYOUT
        .replace("<osp:Algorithm>", "")
        .replace("</osp:Algorithm>", "")
        .replace("baseStepSize=\"1e-4\"", "baseStepSize=\"2.5e-4\"");
    let s = parse_ssd(&flat, Path::new("x.ssd"), Path::new(".")).unwrap();
    assert_eq!(s.step_size, Some(2.5e-4));
    let other = OSP_LAYOUT.replace("com.opensimulationplatform", "org.example");
    assert_eq!(
        parse_ssd(&other, Path::new("x.ssd"), Path::new("."))
            .unwrap()
            .step_size,
        None
    );
    let bad = OSP_LAYOUT.replace("baseStepSize=\"1e-4\"", "baseStepSize=\"-1\"");
    let err = parse_ssd(&bad, Path::new("x.ssd"), Path::new("."))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("baseStepSize=\"-1\" must be a finite number > 0"),
        "{err}"
    );
}

fn with_binding_source(source: &str) -> String {
    OSP_LAYOUT.replace(
        r#"<ssd:ParameterBinding>
            <ssd:ParameterValues>"#,
        &format!(r#"<ssd:ParameterBinding source="{source}"><ssd:ParameterValues>"#),
    )
}

#[test]
fn parameter_files_resolve_inside_the_package_and_are_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let package = dir.path().join("package");
    std::fs::create_dir_all(package.join("resources")).unwrap();
    std::fs::write(dir.path().join("outside.ssv"), "<ParameterSet/>").unwrap();
    std::fs::write(
        package.join("resources/p.ssv"),
        r#"<ssv:ParameterSet xmlns:ssv="x" version="1.0" name="p"><ssv:Parameters>
           <ssv:Parameter name="Kp"><ssv:Real value="3"/></ssv:Parameter></ssv:Parameters></ssv:ParameterSet>"#,
    )
    .unwrap();
    let read = |source: &str| {
        parse_ssd_within(
            &with_binding_source(source),
            Path::new("s.ssd"),
            &package,
            &package,
        )
    };
    let ok = read("resources/p.ssv").unwrap();
    assert_eq!(
        ok.components[0].parameters[0],
        ("Kp".to_string(), Value::Real(3.0), None)
    );
    for (source, needle) in [
        ("/etc/passwd", "is an absolute path"),
        ("/dev/zero", "is an absolute path"),
        ("file:///etc/passwd", "is not a relative reference"),
        (
            "https://example.org/p.ssv",
            "URI scheme \"https\" is not supported",
        ),
        ("../outside.ssv", "outside"),
        ("resources/../../outside.ssv", "outside"),
        ("resources/none.ssv", "no such file"),
        ("resources", "is not a regular file"),
    ] {
        let err = read(source).unwrap_err().to_string();
        assert!(err.contains(needle), "{source}: {err}");
        assert!(err.starts_with("s.ssd: "), "{err}");
    }
    // A link inside the package to a device is not followed out.
    std::os::unix::fs::symlink("/dev/zero", package.join("resources/zero.ssv")).unwrap();
    let err = read("resources/zero.ssv").unwrap_err().to_string();
    assert!(err.contains("outside"), "{err}");
}

#[test]
fn a_deeply_nested_ssd_is_an_error_not_a_stack_overflow() {
    let deep = format!(
        r#"<ssd:SystemStructureDescription xmlns:ssd="x" version="1.0" name="n">{}{}</ssd:SystemStructureDescription>"#,
        "<a>".repeat(150_000),
        "</a>".repeat(150_000)
    );
    let err = parse_ssd(&deep, Path::new("deep.ssd"), Path::new("."))
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with("deep.ssd: malformed XML: elements nest deeper than the limit of 256"),
        "{err}"
    );
}
