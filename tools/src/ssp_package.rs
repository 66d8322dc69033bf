//! `pmsm_speed_loop.ssp`: the speed loop as one self-contained SSP archive
//! (`SystemStructure.ssd`, `resources/FopidController.fmu`, `resources/PmsmPlant.fmu`) in the
//! layout that every reader we know accepts as it is:
//!
//! * OSP libcosim (`CosimExecution.from_ssp_file`): literal `ssd:`/`ssc:`/`ssv:` prefixes, all four
//!   of startElement/startConnector/endElement/endConnector on every connection (so no system
//!   connectors), a type child on every connector, parameters as component ParameterBindings with
//!   plain names (the input `reference` included), and the step size from the
//!   `com.opensimulationplatform` annotation `osp:FixedStepAlgorithm baseStepSize`.
//! * FMPy's `simulate_ssp`: it validates against the SSP 1.0 schema (element order matters), sets
//!   every listed component input from its connector each step (so unconnected inputs such as
//!   `reference` and `load_torque` are not listed: they keep their bound or start value), and
//!   applies only a `parameter_set=` it is handed: the system-level ParameterBinding names the
//!   same values `component.variable` for that.
//! * `fopid sim`: reads both bindings (the system-level ones last, with identical values).
//!
//! Connector units and the `ssd:Units` definitions are taken from the FMUs' own
//! modelDescription.xml, so the archive cannot disagree with the FMUs it carries.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::{Read as _, Write as _};
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use model_description::{Causality, ModelDescription, Unit, VariableValue};

/// File name of the archive in the FMU folder.
pub const SSP_FILE_NAME: &str = "pmsm_speed_loop.ssp";
/// Communication step (s): the FMUs' DefaultExperiment stepSize and the controller's sample period.
pub const STEP_SIZE: f64 = 1e-4;
pub const START_TIME: f64 = 0.0;
pub const STOP_TIME: f64 = 1.0;
/// The speed step the bound `reference` gives (rpm), the demo's.
pub const REFERENCE_RPM: f64 = 1000.0;

const OSP_NAMESPACE: &str = "http://opensimulationplatform.com/SSP/OSPAnnotations";

#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Input,
    Output,
}

impl Kind {
    fn as_str(self) -> &'static str {
        match self {
            Kind::Input => "input",
            Kind::Output => "output",
        }
    }
}

/// One FMU in the loop: its connectors (only the connected variables) and the values bound to it.
struct ComponentSpec {
    name: &'static str,
    model: &'static str,
    connectors: &'static [(&'static str, Kind)],
    parameters: &'static [(&'static str, f64)],
}

/// Component order is the order FMPy steps them in (it is a Jacobi master, so it does not
/// matter there); `fopid sim`'s Gauss–Seidel order comes from the connection order below.
const COMPONENTS: [ComponentSpec; 2] = [
    ComponentSpec {
        name: "controller",
        model: "FopidController",
        connectors: &[("measurement", Kind::Input), ("u", Kind::Output)],
        // The paper's C1 (eq. 30) as printed, the same values systems/pmsm_speed_loop.ssd binds.
        parameters: &[
            ("reference", REFERENCE_RPM),
            ("Kp", 8.032),
            ("Ki", 13.207),
            ("Kd", 0.0076),
            ("lambda", 0.983),
            ("mu", 0.983),
        ],
    },
    ComponentSpec {
        name: "plant",
        model: "PmsmPlant",
        connectors: &[("iq_ref", Kind::Input), ("speed", Kind::Output)],
        // Eq. 29.
        parameters: &[("K", 47979.257), ("tau1", 127.38), ("tau2", 9995.678)],
    },
];

/// (startElement, startConnector, endElement, endConnector). The plant's speed comes first so
/// that `fopid sim` steps the plant (no direct feedthrough) before the controller samples it.
const CONNECTIONS: [(&str, &str, &str, &str); 2] = [
    ("plant", "speed", "controller", "measurement"),
    ("controller", "u", "plant", "iq_ref"),
];

/// Escapes text for a double-quoted XML attribute value (the FMUs' descriptions use the same).
fn attr(text: &str) -> String {
    model_description::escape_attribute(text)
}

/// The unit of a Real variable, checked to exist with the causality the layout needs.
fn real_unit<'a>(
    md: &'a ModelDescription,
    component: &str,
    variable: &str,
    allowed: &[Causality],
) -> anyhow::Result<Option<&'a str>> {
    let v = md.variable(variable).with_context(|| {
        format!(
            "{component}: the FMU {} has no variable '{variable}'",
            md.model_name
        )
    })?;
    if !allowed.contains(&v.causality) {
        bail!(
            "{component}.{variable}: causality {:?} in {}, expected one of {allowed:?}",
            v.causality,
            md.model_name
        );
    }
    match &v.value {
        VariableValue::Real(real) => Ok(real.unit.as_deref()),
        _ => bail!(
            "{component}.{variable}: not a Real variable in {}",
            md.model_name
        ),
    }
}

fn unit_xml(unit: &Unit) -> String {
    let mut text = format!(
        "    <ssc:Unit name=\"{}\">\n      <ssc:BaseUnit",
        attr(&unit.name)
    );
    if let Some(base) = &unit.base_unit {
        let exponents = [
            ("kg", base.kg),
            ("m", base.m),
            ("s", base.s),
            ("A", base.a),
            ("K", base.k),
            ("mol", base.mol),
            ("cd", base.cd),
            ("rad", base.rad),
        ];
        for (name, exponent) in exponents {
            if exponent != 0 {
                let _ = write!(text, " {name}=\"{exponent}\"");
            }
        }
        if base.factor != 1.0 {
            let _ = write!(text, " factor=\"{}\"", base.factor);
        }
        if base.offset != 0.0 {
            let _ = write!(text, " offset=\"{}\"", base.offset);
        }
    }
    text.push_str("/>\n    </ssc:Unit>\n");
    text
}

fn real_value_xml(value: f64, unit: Option<&str>) -> String {
    match unit {
        Some(unit) => format!("<ssv:Real value=\"{value}\" unit=\"{}\"/>", attr(unit)),
        None => format!("<ssv:Real value=\"{value}\"/>"),
    }
}

/// `SystemStructure.ssd` for the loop, given each model's description (by model name).
pub fn system_structure(
    descriptions: &BTreeMap<String, ModelDescription>,
) -> anyhow::Result<String> {
    let mut used_units: Vec<String> = Vec::new();
    fn use_unit(unit: Option<&str>, used: &mut Vec<String>) {
        if let Some(u) = unit {
            if !used.iter().any(|x| x == u) {
                used.push(u.to_string());
            }
        }
    }
    let parameter_causalities = [Causality::Parameter, Causality::Input];
    let mut elements = String::new();
    let mut system_parameters = String::new();
    for spec in &COMPONENTS {
        let md = descriptions
            .get(spec.model)
            .with_context(|| format!("no description of the FMU {}", spec.model))?;
        let _ = writeln!(
            elements,
            "      <ssd:Component name=\"{}\" type=\"application/x-fmu-sharedlibrary\" source=\"resources/{}.fmu\">",
            spec.name, spec.model
        );
        elements.push_str("        <ssd:Connectors>\n");
        for &(name, kind) in spec.connectors {
            let causality = match kind {
                Kind::Input => Causality::Input,
                Kind::Output => Causality::Output,
            };
            let unit = real_unit(md, spec.name, name, &[causality])?;
            use_unit(unit, &mut used_units);
            let real = match unit {
                Some(u) => format!("<ssc:Real unit=\"{}\"/>", attr(u)),
                None => "<ssc:Real/>".to_string(),
            };
            let _ = writeln!(
                elements,
                "          <ssd:Connector name=\"{name}\" kind=\"{}\">{real}</ssd:Connector>",
                kind.as_str()
            );
        }
        elements.push_str("        </ssd:Connectors>\n");
        elements.push_str("        <ssd:ParameterBindings>\n          <ssd:ParameterBinding>\n            <ssd:ParameterValues>\n");
        let _ = writeln!(
            elements,
            "              <ssv:ParameterSet version=\"1.0\" name=\"{}\">\n                <ssv:Parameters>",
            spec.name
        );
        for &(name, value) in spec.parameters {
            if !value.is_finite() {
                bail!("{}.{name}: bound value {value} is not finite", spec.name);
            }
            let unit = real_unit(md, spec.name, name, &parameter_causalities)?;
            use_unit(unit, &mut used_units);
            let value_xml = real_value_xml(value, unit);
            let _ = writeln!(
                elements,
                "                  <ssv:Parameter name=\"{name}\">{value_xml}</ssv:Parameter>"
            );
            let _ = writeln!(
                system_parameters,
                "              <ssv:Parameter name=\"{}.{name}\">{value_xml}</ssv:Parameter>",
                spec.name
            );
        }
        elements.push_str("                </ssv:Parameters>\n              </ssv:ParameterSet>\n            </ssd:ParameterValues>\n          </ssd:ParameterBinding>\n        </ssd:ParameterBindings>\n      </ssd:Component>\n");
    }
    let mut connections = String::new();
    for (start_element, start_connector, end_element, end_connector) in CONNECTIONS {
        let _ = writeln!(
            connections,
            "      <ssd:Connection startElement=\"{start_element}\" startConnector=\"{start_connector}\" endElement=\"{end_element}\" endConnector=\"{end_connector}\"/>"
        );
    }
    let mut units = String::new();
    for name in &used_units {
        let unit = descriptions
            .values()
            .find_map(|md| md.unit(name))
            .with_context(|| format!("unit '{name}' is used but defined in no FMU"))?;
        units.push_str(&unit_xml(unit));
    }

    let mut ssd = String::new();
    ssd.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    ssd.push_str(
        "<!-- PMSM speed loop of Zheng et al. (Entropy 2021), Figure 1, written by `fopid pack`: \
         the FOPID controller (C1) drives the plant's q-axis current reference; the plant's speed \
         is fed back as the measurement. The bound controller input `reference` is the speed \
         step; the plant's load torque keeps its start value 0. -->\n",
    );
    let _ = writeln!(
        ssd,
        "<ssd:SystemStructureDescription xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\" \
         xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\" \
         xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" \
         xmlns:osp=\"{OSP_NAMESPACE}\" version=\"1.0\" name=\"pmsm_speed_loop\">"
    );
    ssd.push_str("  <ssd:System name=\"pmsm_speed_loop\">\n");
    // FMPy's simulate_ssp applies bindings only when handed one set, with prefixed names.
    ssd.push_str("    <ssd:ParameterBindings>\n      <ssd:ParameterBinding>\n        <ssd:ParameterValues>\n");
    ssd.push_str("          <ssv:ParameterSet version=\"1.0\" name=\"pmsm_speed_loop\">\n            <ssv:Parameters>\n");
    ssd.push_str(&system_parameters);
    ssd.push_str("            </ssv:Parameters>\n          </ssv:ParameterSet>\n        </ssd:ParameterValues>\n      </ssd:ParameterBinding>\n    </ssd:ParameterBindings>\n");
    ssd.push_str("    <ssd:Elements>\n");
    ssd.push_str(&elements);
    ssd.push_str("    </ssd:Elements>\n    <ssd:Connections>\n");
    ssd.push_str(&connections);
    ssd.push_str("    </ssd:Connections>\n  </ssd:System>\n");
    if !units.is_empty() {
        ssd.push_str("  <ssd:Units>\n");
        ssd.push_str(&units);
        ssd.push_str("  </ssd:Units>\n");
    }
    let _ = writeln!(
        ssd,
        "  <ssd:DefaultExperiment startTime=\"{START_TIME}\" stopTime=\"{STOP_TIME}\">\n    <ssd:Annotations>\n      \
         <ssc:Annotation type=\"com.opensimulationplatform\">\n        <osp:Algorithm>\n          \
         <osp:FixedStepAlgorithm baseStepSize=\"{STEP_SIZE}\"/>\n        </osp:Algorithm>\n      \
         </ssc:Annotation>\n    </ssd:Annotations>\n  </ssd:DefaultExperiment>"
    );
    ssd.push_str("</ssd:SystemStructureDescription>\n");
    Ok(ssd)
}

/// Largest modelDescription.xml read from an FMU (ours are a few kB).
const MAX_DESCRIPTION_BYTES: u64 = 16 << 20;

/// Reads and parses `modelDescription.xml` of an `.fmu`.
pub fn read_model_description(fmu: &Path) -> anyhow::Result<ModelDescription> {
    let file =
        std::fs::File::open(fmu).with_context(|| format!("cannot open {}", fmu.display()))?;
    let mut archive = zip::ZipArchive::new(file)
        .with_context(|| format!("{} is not a zip archive", fmu.display()))?;
    let entry = archive
        .by_name("modelDescription.xml")
        .with_context(|| format!("{} has no modelDescription.xml", fmu.display()))?;
    let mut bytes = Vec::new();
    entry
        .take(MAX_DESCRIPTION_BYTES + 1)
        .read_to_end(&mut bytes)
        .with_context(|| format!("reading modelDescription.xml of {}", fmu.display()))?;
    if bytes.len() as u64 > MAX_DESCRIPTION_BYTES {
        bail!(
            "{}: modelDescription.xml is larger than {MAX_DESCRIPTION_BYTES} bytes",
            fmu.display()
        );
    }
    ModelDescription::from_xml_bytes(&bytes)
        .with_context(|| format!("modelDescription.xml of {}", fmu.display()))
}

/// Removes a temporary file unless disarmed (on success it has been renamed away).
struct TempFile(Option<PathBuf>);

impl Drop for TempFile {
    fn drop(&mut self) {
        if let Some(path) = self.0.take() {
            let _ = std::fs::remove_file(path);
        }
    }
}

/// Writes `<fmu_dir>/pmsm_speed_loop.ssp` from the packed FMUs in `fmu_dir`, atomically
/// (temporary file in the same folder, then rename). Returns the path written.
pub fn write_ssp(fmu_dir: &Path) -> anyhow::Result<PathBuf> {
    let mut descriptions = BTreeMap::new();
    let mut fmus = Vec::new();
    for spec in &COMPONENTS {
        let path = fmu_dir.join(format!("{}.fmu", spec.model));
        descriptions.insert(spec.model.to_string(), read_model_description(&path)?);
        fmus.push((spec.model, path));
    }
    let ssd = system_structure(&descriptions)?;

    let target = fmu_dir.join(SSP_FILE_NAME);
    let temporary = fmu_dir.join(format!(".{SSP_FILE_NAME}.tmp-{}", std::process::id()));
    let mut guard = TempFile(Some(temporary.clone()));
    let file = std::fs::File::create(&temporary)
        .with_context(|| format!("cannot create {}", temporary.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let deflated = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    // An .fmu is already compressed.
    let stored =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    zip.start_file("SystemStructure.ssd", deflated)?;
    zip.write_all(ssd.as_bytes())?;
    for (model, path) in &fmus {
        let bytes =
            std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
        zip.start_file(format!("resources/{model}.fmu"), stored)?;
        zip.write_all(&bytes)?;
    }
    zip.finish()?
        .sync_all()
        .with_context(|| format!("writing {}", temporary.display()))?;
    std::fs::rename(&temporary, &target).with_context(|| {
        format!(
            "cannot rename {} to {}",
            temporary.display(),
            target.display()
        )
    })?;
    guard.0 = None;
    Ok(target)
}

#[cfg(test)]
mod tests {
    use super::*;
    use model_description::{BaseUnit, RealVariable, ScalarVariable};

    fn real(name: &str, vr: u32, causality: Causality, unit: Option<&str>) -> ScalarVariable {
        let mut v = ScalarVariable::new(
            name,
            vr,
            VariableValue::Real(RealVariable {
                unit: unit.map(str::to_string),
                ..Default::default()
            }),
        );
        v.causality = causality;
        v
    }

    fn unit(name: &str, base: BaseUnit) -> Unit {
        Unit {
            name: name.to_string(),
            base_unit: Some(base),
            display_units: Vec::new(),
        }
    }

    /// Descriptions shaped like the two FMUs', with the units given here.
    fn descriptions(speed_unit: &str) -> BTreeMap<String, ModelDescription> {
        let rpm = BaseUnit {
            s: -1,
            rad: 1,
            factor: std::f64::consts::PI / 30.0,
            ..Default::default()
        };
        let ampere = BaseUnit {
            a: 1,
            ..Default::default()
        };
        let mut controller = ModelDescription::new("FopidController", "{c}");
        controller.model_variables = vec![
            real("reference", 0, Causality::Input, Some(speed_unit)),
            real("measurement", 1, Causality::Input, Some(speed_unit)),
            real("u", 2, Causality::Output, Some("A")),
        ];
        for (i, name) in ["Kp", "Ki", "Kd", "lambda", "mu"].iter().enumerate() {
            controller
                .model_variables
                .push(real(name, 3 + i as u32, Causality::Parameter, None));
        }
        controller.unit_definitions =
            vec![unit(speed_unit, rpm.clone()), unit("A", ampere.clone())];
        let mut plant = ModelDescription::new("PmsmPlant", "{p}");
        plant.model_variables = vec![
            real("iq_ref", 0, Causality::Input, Some("A")),
            real("speed", 1, Causality::Output, Some(speed_unit)),
            real("K", 2, Causality::Parameter, None),
            real("tau1", 3, Causality::Parameter, Some("1/s")),
            real("tau2", 4, Causality::Parameter, None),
        ];
        plant.unit_definitions = vec![
            unit(speed_unit, rpm),
            unit("A", ampere),
            unit(
                "1/s",
                BaseUnit {
                    s: -1,
                    ..Default::default()
                },
            ),
        ];
        [controller, plant]
            .into_iter()
            .map(|md| (md.model_name.clone(), md))
            .collect()
    }

    #[test]
    fn connector_units_and_unit_definitions_come_from_the_fmus() {
        let ssd = system_structure(&descriptions("rev/min")).unwrap();
        assert!(ssd.contains(
            "<ssd:Connector name=\"speed\" kind=\"output\"><ssc:Real unit=\"rev/min\"/></ssd:Connector>"
        ));
        assert!(ssd.contains("<ssc:Unit name=\"rev/min\">"));
        assert!(ssd.contains("<ssc:BaseUnit s=\"-1\" rad=\"1\" factor=\"0.10471975511965977\"/>"));
        assert!(ssd.contains("<ssc:Unit name=\"1/s\">"));
        // Every unit defined once, in the SSD's schema order: System, Units, DefaultExperiment.
        assert_eq!(ssd.matches("<ssc:Unit name=\"A\">").count(), 1);
        let (system, units, experiment) = (
            ssd.find("</ssd:System>").unwrap(),
            ssd.find("<ssd:Units>").unwrap(),
            ssd.find("<ssd:DefaultExperiment").unwrap(),
        );
        assert!(system < units && units < experiment);
    }

    #[test]
    fn bindings_are_written_per_component_and_prefixed_at_system_level() {
        let ssd = system_structure(&descriptions("rpm")).unwrap();
        assert!(ssd.contains(
            "<ssv:Parameter name=\"reference\"><ssv:Real value=\"1000\" unit=\"rpm\"/></ssv:Parameter>"
        ));
        assert!(ssd.contains(
            "<ssv:Parameter name=\"controller.reference\"><ssv:Real value=\"1000\" unit=\"rpm\"/></ssv:Parameter>"
        ));
        assert!(ssd.contains("<ssv:Parameter name=\"plant.K\"><ssv:Real value=\"47979.257\"/>"));
        assert!(ssd.contains("<osp:FixedStepAlgorithm baseStepSize=\"0.0001\"/>"));
        // No system connectors, and every connection names both elements.
        assert!(!ssd.contains("<ssd:System name=\"pmsm_speed_loop\">\n    <ssd:Connectors>"));
        for line in ssd.lines().filter(|l| l.contains("<ssd:Connection ")) {
            assert!(
                line.contains("startElement=") && line.contains("endElement="),
                "{line}"
            );
        }
    }

    #[test]
    fn a_missing_or_mistyped_variable_is_named() {
        let mut md = descriptions("rpm");
        md.get_mut("PmsmPlant")
            .unwrap()
            .model_variables
            .retain(|v| v.name != "tau2");
        let error = system_structure(&md).unwrap_err().to_string();
        assert!(error.contains("plant") && error.contains("tau2"), "{error}");

        let mut md = descriptions("rpm");
        let u = md
            .get_mut("FopidController")
            .unwrap()
            .model_variables
            .iter_mut()
            .find(|v| v.name == "u")
            .unwrap();
        u.causality = Causality::Input;
        let error = system_structure(&md).unwrap_err().to_string();
        assert!(
            error.contains("controller.u") && error.contains("causality"),
            "{error}"
        );
    }

    #[test]
    fn attribute_text_is_escaped() {
        assert_eq!(attr("a<b&\"c\""), "a&lt;b&amp;&quot;c&quot;");
    }
}
