//! The SSP layout that OSP libcosim and FMPy accept (component-to-component connections only,
//! typed connectors with units, `reference` bound as a component parameter, a system-level
//! prefixed binding, the OSP step-size annotation), packed as an `.ssp` with the two FMUs:
//! the master runs it bit-identically to the shipped `.ssd`, and an `.ssp` cannot reach files
//! outside itself.

use crate::fmus;

use std::io::Write;
use std::path::Path;

use cosim::output::CsvWriter;
use cosim::{Assignment, SimulationOptions, System};

const LAYOUT: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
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
                  <ssv:Parameter name="Kp"><ssv:Real value="8.032"/></ssv:Parameter>
                  <ssv:Parameter name="Ki"><ssv:Real value="13.207"/></ssv:Parameter>
                  <ssv:Parameter name="Kd"><ssv:Real value="0.0076"/></ssv:Parameter>
                  <ssv:Parameter name="lambda"><ssv:Real value="0.983"/></ssv:Parameter>
                  <ssv:Parameter name="mu"><ssv:Real value="0.983"/></ssv:Parameter>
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
        <ssd:ParameterBindings>
          <ssd:ParameterBinding>
            <ssd:ParameterValues>
              <ssv:ParameterSet version="1.0" name="eq29">
                <ssv:Parameters>
                  <ssv:Parameter name="K"><ssv:Real value="47979.257"/></ssv:Parameter>
                  <ssv:Parameter name="tau1"><ssv:Real value="127.38"/></ssv:Parameter>
                  <ssv:Parameter name="tau2"><ssv:Real value="9995.678"/></ssv:Parameter>
                </ssv:Parameters>
              </ssv:ParameterSet>
            </ssd:ParameterValues>
          </ssd:ParameterBinding>
        </ssd:ParameterBindings>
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
        <osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="2e-4"/></osp:Algorithm>
      </ssc:Annotation>
    </ssd:Annotations>
  </ssd:DefaultExperiment>
</ssd:SystemStructureDescription>"#;

fn write_ssp(path: &Path, ssd: &str) {
    let root = fmus::workspace_root();
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    let options = zip::write::SimpleFileOptions::default();
    zip.start_file("SystemStructure.ssd", options).unwrap();
    zip.write_all(ssd.as_bytes()).unwrap();
    for fmu in fmus::fmu_crates() {
        let file = fmu.fmu_file_name();
        zip.start_file(format!("resources/{file}"), options)
            .unwrap();
        zip.write_all(&std::fs::read(root.join("target/fmu").join(&file)).unwrap())
            .unwrap();
    }
    zip.finish().unwrap();
}

fn run_to_csv(system: &Path, options: &SimulationOptions, csv: &Path) -> cosim::RunSummary {
    let mut system = System::load(system).unwrap();
    let mut writer = CsvWriter::create(csv).unwrap();
    let summary = cosim::simulate_with(&mut system, options, &mut writer).unwrap();
    writer.finish().unwrap();
    summary
}

#[test]
fn the_ssp_runs_bit_identically_to_the_shipped_ssd_with_the_osp_step() {
    if !fmus::fmus_ready() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let ssp = dir.path().join("pmsm_speed_loop.ssp");
    write_ssp(&ssp, LAYOUT);
    // No step given: the OSP annotation's 2e-4 s, not the FMUs' 1e-4 s.
    let from_ssp = run_to_csv(
        &ssp,
        &SimulationOptions {
            stop: Some(0.2),
            ..Default::default()
        },
        &dir.path().join("ssp.csv"),
    );
    assert_eq!((from_ssp.step, from_ssp.steps), (2e-4, 1000));
    let from_ssd = run_to_csv(
        &fmus::pmsm_ssd(),
        &SimulationOptions {
            stop: Some(0.2),
            step: Some(2e-4),
            parameters: vec![Assignment::real("controller", "reference", 1000.0)],
            ..Default::default()
        },
        &dir.path().join("ssd.csv"),
    );
    assert_eq!(from_ssp.names, from_ssd.names);
    let a = std::fs::read(dir.path().join("ssp.csv")).unwrap();
    let b = std::fs::read(dir.path().join("ssd.csv")).unwrap();
    assert_eq!(a.len(), b.len());
    assert!(a == b, "the .ssp and the .ssd runs differ");
    // And the speed did respond to the bound reference.
    let speed = from_ssp
        .names
        .iter()
        .position(|n| n == "plant.speed")
        .unwrap();
    assert!(
        from_ssp.final_values[speed] > 500.0,
        "{:?}",
        from_ssp.final_values
    );
}

#[test]
fn an_ssp_cannot_reach_files_outside_the_package() {
    if !fmus::fmus_ready() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    // A genuine FMU beside the package, where "../../" from resources/ would find it.
    std::fs::copy(
        fmus::workspace_root().join("target/fmu/FopidController.fmu"),
        dir.path().join("FopidController.fmu"),
    )
    .unwrap();
    for (name, ssd, needle) in [
        (
            "component.ssp",
            LAYOUT.replace(
                r#"source="resources/FopidController.fmu""#,
                &format!(
                    r#"source="../{}/FopidController.fmu""#,
                    dir.path().file_name().unwrap().to_string_lossy()
                ),
            ),
            "FopidController.fmu\" resolves to",
        ),
        (
            "absolute.ssp",
            LAYOUT.replace(
                r#"source="resources/FopidController.fmu""#,
                &format!(
                    r#"source="{}""#,
                    dir.path().join("FopidController.fmu").display()
                ),
            ),
            "is an absolute path",
        ),
        (
            "zero.ssp",
            LAYOUT.replacen(
                "<ssd:ParameterBinding>",
                r#"<ssd:ParameterBinding source="/dev/zero">"#,
                1,
            ),
            "ParameterBinding source \"/dev/zero\" is an absolute path",
        ),
        (
            "passwd.ssp",
            LAYOUT.replacen(
                "<ssd:ParameterBinding>",
                r#"<ssd:ParameterBinding source="../../../../../../../../etc/passwd">"#,
                1,
            ),
            "outside",
        ),
    ] {
        let path = dir.path().join(name);
        write_ssp(&path, &ssd);
        let err = System::load(&path).unwrap_err().to_string();
        assert!(err.contains(needle), "{name}: {err}");
        assert!(err.starts_with(&path.display().to_string()), "{err}");
    }
    // Outside via "..": the FMU one level above the extraction folder's parent is not loaded.
    let path = dir.path().join("dotdot.ssp");
    write_ssp(
        &path,
        &LAYOUT.replace(
            r#"source="resources/FopidController.fmu""#,
            &format!(
                r#"source="../../../../../../../../../..{}""#,
                dir.path().join("FopidController.fmu").display()
            ),
        ),
    );
    let err = System::load(&path).unwrap_err().to_string();
    assert!(err.contains("outside"), "{err}");
}
