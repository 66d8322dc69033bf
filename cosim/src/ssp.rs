//! Reading SSP 1.0 / 2.0 system structures: a `.ssd` file, or a `.ssp` archive holding
//! `SystemStructure.ssd` and its resources.
//!
//! What is read: the root `System` (nested systems are rejected), its `Connectors` (system-level
//! ports; their type children such as `<ssc:Real unit="rpm"/>` are accepted and not needed),
//! `Elements/Component` (name, `source`, `Connectors`, `ParameterBindings` with inline
//! `ssv:ParameterSet` or a `source` file; an `ssv:Real`'s `unit`, with the definition the
//! parameter set's `ssv:Units` or the document's `ssd:Units` give it, see
//! [`ComponentDecl::parameters`]), `Connections` (with an
//! optional `LinearTransformation`), system-level `ParameterBindings` (parameter names
//! `component.var`, as FMPy's `simulate_ssp` names them) and `DefaultExperiment` with its
//! start and stop time and the OSP annotation's step size
//! (`ssd:Annotations/ssc:Annotation type="com.opensimulationplatform"`, then
//! `osp:Algorithm/osp:FixedStepAlgorithm baseStepSize`, as libcosim reads it; the
//! `osp:Algorithm` level may be left out). Namespace prefixes are ignored (elements are matched by
//! local name), so both the SSP 1.0 and 2.0 namespaces are accepted.
//!
//! References (component and ParameterBinding `source`) are relative paths (an optional
//! `file:` scheme is dropped) and must resolve, after following links, inside the reference
//! root: the extracted package for an `.ssp`, and for a bare `.ssd` the folder that holds the
//! `.ssd`'s folder (a project's `systems/` beside its `target/`), unless the caller gives
//! another. Absolute paths, other URI schemes and anything that is not a regular file are
//! rejected; a parameter file is read only up to [`MAX_PARAMETER_FILE_BYTES`].

use std::path::{Component as PathComponent, Path, PathBuf};

use model_description::xml::{Document, Element as Node};

use crate::error::error;
use crate::model::BaseUnit;
use crate::{Error, Result, Value};

/// Largest `ssv:ParameterSet` file a binding may reference.
pub const MAX_PARAMETER_FILE_BYTES: u64 = 16 * 1024 * 1024;

/// Largest `.ssd` read.
pub const MAX_SSD_BYTES: u64 = model_description::xml::DEFAULT_LIMITS.max_bytes as u64;

/// `kind` of an `ssd:Connector`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConnectorKind {
    Input,
    Output,
    Inout,
    Parameter,
    CalculatedParameter,
}

/// Each `kind` attribute of an `ssd:Connector` with its [`ConnectorKind`].
const KINDS: [(&str, ConnectorKind); 5] = [
    ("input", ConnectorKind::Input),
    ("output", ConnectorKind::Output),
    ("inout", ConnectorKind::Inout),
    ("parameter", ConnectorKind::Parameter),
    ("calculatedParameter", ConnectorKind::CalculatedParameter),
];

/// An `ssd:Connector`.
#[derive(Debug, Clone, PartialEq)]
pub struct ConnectorDecl {
    pub name: String,
    pub kind: ConnectorKind,
}

/// An `ssd:Component`: an FMU and what the SSD says about it.
#[derive(Debug, Clone, PartialEq)]
pub struct ComponentDecl {
    pub name: String,
    /// The `source` attribute as written (relative to the SSD's folder, or to the archive root).
    pub source: String,
    pub connectors: Vec<ConnectorDecl>,
    /// Parameter values bound to this component, in document order (later ones win), names
    /// already stripped of any binding `prefix`, each with the unit it is given in: `Some` for
    /// an `ssv:Real` with a `unit` attribute. [`crate::System`] converts such a value to its
    /// variable's unit, or refuses it.
    pub parameters: Vec<BoundValue>,
}

/// The `unit` of an `ssv:Real` parameter value, with the definition the SSP gives it (an
/// `ssc:Unit` in the parameter set's `ssv:Units`, else in the document's `ssd:Units`), if any.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterUnit {
    pub name: String,
    pub definition: Option<BaseUnit>,
}

/// A parameter as read: name, value (the master's typed [`Value`]) and the unit of an
/// `ssv:Real`.
pub type BoundValue = (String, Value, Option<ParameterUnit>);

/// Unit definitions of an `ssd:Units` or `ssv:Units` element, by name.
type UnitTable = Vec<(String, BaseUnit)>;

/// One end of a connection: a component's connector, or (element `None`) a system connector.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Endpoint {
    pub element: Option<String>,
    pub connector: String,
}

/// An `ssd:Connection`: `end = factor · start + offset`.
#[derive(Debug, Clone, PartialEq)]
pub struct Connection {
    pub start: Endpoint,
    pub end: Endpoint,
    pub factor: f64,
    pub offset: f64,
}

/// The parsed system structure.
#[derive(Debug, Clone, PartialEq)]
pub struct SystemStructure {
    /// `name` of the `SystemStructureDescription`.
    pub name: String,
    /// `version` of the SSD format (e.g. "1.0", "2.0").
    pub version: String,
    /// The system's own connectors (external ports).
    pub system_connectors: Vec<ConnectorDecl>,
    pub components: Vec<ComponentDecl>,
    /// In document order; the master's Gauss–Seidel order is derived from it.
    pub connections: Vec<Connection>,
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    /// The OSP FixedStepAlgorithm's `baseStepSize`, if the DefaultExperiment has one.
    pub step_size: Option<f64>,
    /// The folder component sources are relative to.
    pub base_dir: PathBuf,
    /// The folder every reference must resolve inside.
    pub root: PathBuf,
}

impl SystemStructure {
    /// The system's output connectors in declaration order, each with the component variable
    /// (`component.variable`) that drives it. An output driven by nothing, or straight from a
    /// system input, has no component source and is left out.
    pub fn output_sources(&self) -> Vec<(&str, String)> {
        self.system_connectors
            .iter()
            .filter(|c| c.kind == ConnectorKind::Output)
            .filter_map(|output| {
                self.connections.iter().find_map(|c| {
                    let ends_here = c.end.element.is_none() && c.end.connector == output.name;
                    let from = c.start.element.as_ref().filter(|_| ends_here)?;
                    Some((
                        output.name.as_str(),
                        format!("{from}.{}", c.start.connector),
                    ))
                })
            })
            .collect()
    }

    /// The component inputs (`component.variable`) that the system input connector `name`
    /// feeds, in connection order; empty if there is no such connector or it feeds nothing.
    pub fn input_targets(&self, name: &str) -> Vec<String> {
        let is_input = self.system_connectors.iter().any(|c| {
            c.name == name && matches!(c.kind, ConnectorKind::Input | ConnectorKind::Inout)
        });
        if !is_input {
            return Vec::new();
        }
        self.connections
            .iter()
            .filter(|c| c.start.element.is_none() && c.start.connector == name)
            .filter_map(|c| {
                let to = c.end.element.as_ref()?;
                Some(format!("{to}.{}", c.end.connector))
            })
            .collect()
    }
}

/// Resolves a `source` reference: relative to `base_dir`, and inside `root` once links are
/// followed. The error says why, without the caller's path.
pub fn resolve_reference(
    base_dir: &Path,
    root: &Path,
    reference: &str,
) -> std::result::Result<PathBuf, String> {
    let relative = reference.strip_prefix("file:").unwrap_or(reference);
    if relative.starts_with("//") {
        return Err(format!("\"{reference}\" is not a relative reference"));
    }
    let is_scheme = |s: &str| {
        s.len() > 1
            && s.chars()
                .all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c))
    };
    if let Some((scheme, _)) = relative.split_once(':').filter(|(s, _)| is_scheme(s)) {
        return Err(format!(
            "\"{reference}\": URI scheme \"{scheme}\" is not supported (only relative paths)"
        ));
    }
    let path = Path::new(relative);
    // Every absolute path has a root or a prefix (a drive, a UNC share).
    if path
        .components()
        .any(|c| matches!(c, PathComponent::RootDir | PathComponent::Prefix(_)))
    {
        return Err(format!(
            "\"{reference}\" is an absolute path; references must be relative"
        ));
    }
    let joined = base_dir.join(path);
    if !joined.exists() {
        return Err(format!("{}: no such file", joined.display()));
    }
    let resolved = joined
        .canonicalize()
        .map_err(|e| format!("\"{reference}\" ({}): {e}", joined.display()))?;
    let root = root
        .canonicalize()
        .map_err(|e| format!("reference root {}: {e}", root.display()))?;
    if !resolved.starts_with(&root) {
        return Err(format!(
            "\"{reference}\" resolves to {}, outside {}",
            resolved.display(),
            root.display()
        ));
    }
    if !resolved.is_file() {
        return Err(format!("\"{reference}\" is not a regular file"));
    }
    Ok(resolved)
}

/// Parses XML text into the shared element tree (bounded in size and depth), whose root
/// element must be `root` (by its local name; the error names it `prefix:root`).
fn parse_tree(path: &Path, text: &str, prefix: &str, root: &str) -> Result<Document> {
    let document = Document::parse(text).map_err(|e| error!(system(path), "malformed XML: {e}"))?;
    let name = document.root().name();
    if name != root {
        let message = format!("root element is <{name}>, expected <{prefix}:{root}>");
        return Err(Error::system(path, message));
    }
    Ok(document)
}

fn parse_f64(path: &Path, what: &str, text: &str) -> Result<f64> {
    text.trim()
        .parse::<f64>()
        .map_err(|_| error!(system(path), "{what}=\"{text}\" is not a number"))
}

/// The attribute `name` of `node` as a number, if both are present.
fn optional_f64(path: &Path, node: Option<Node<'_>>, name: &str) -> Result<Option<f64>> {
    let text = node.and_then(|node| node.attr(name));
    text.map(|text| parse_f64(path, name, text)).transpose()
}

/// The attribute `name` of `node`; the error for its absence says `missing`.
fn required<'a>(path: &Path, node: Node<'a>, name: &str, missing: &str) -> Result<&'a str> {
    node.attr(name)
        .ok_or_else(|| Error::system(path, missing.to_string()))
}

fn connectors(path: &Path, element: Node<'_>) -> Result<Vec<ConnectorDecl>> {
    let list = element.child("Connectors");
    (list.iter().flat_map(|l| l.children_named("Connector")))
        .map(|c| {
            let name = required(path, c, "name", "a Connector lacks its name")?;
            let lacks_kind = format!("connector '{name}' lacks its kind");
            let kind = required(path, c, "kind", &lacks_kind)?;
            let (_, kind) = (KINDS.iter().find(|(k, _)| *k == kind)).ok_or_else(|| {
                error!(
                    system(path),
                    "connector '{name}' has unknown kind=\"{kind}\""
                )
            })?;
            let name = name.to_string();
            Ok(ConnectorDecl { name, kind: *kind })
        })
        .collect()
}

/// The `ssc:Unit` definitions of a `Units` element (an `ssc:Unit` without its `ssc:BaseUnit`
/// defines nothing).
fn unit_table(path: &Path, units: Option<Node<'_>>) -> Result<UnitTable> {
    let mut out = Vec::new();
    for unit in units.iter().flat_map(|u| u.children_named("Unit")) {
        let name = required(path, unit, "name", "an ssc:Unit lacks its name")?;
        let Some(base) = unit.child("BaseUnit") else {
            continue;
        };
        let exponent = |attr: &str| -> Result<i32> {
            base.attr(attr).map_or(Ok(0), |text| {
                text.trim().parse().map_err(|_| {
                    error!(
                        system(path),
                        "unit '{name}': {attr}=\"{text}\" is not an integer exponent"
                    )
                })
            })
        };
        let number = |attr: &str, default: f64| -> Result<f64> {
            base.attr(attr).map_or(Ok(default), |text| {
                parse_f64(path, &format!("unit '{name}': {attr}"), text)
            })
        };
        out.push((
            name.to_string(),
            BaseUnit {
                kg: exponent("kg")?,
                m: exponent("m")?,
                s: exponent("s")?,
                a: exponent("A")?,
                k: exponent("K")?,
                mol: exponent("mol")?,
                cd: exponent("cd")?,
                rad: exponent("rad")?,
                factor: number("factor", 1.0)?,
                offset: number("offset", 0.0)?,
            },
        ));
    }
    Ok(out)
}

/// The parameters of an `ssv:ParameterSet` element; `document_units` are the SSD's.
fn parameter_set(
    path: &Path,
    set: Node<'_>,
    document_units: &UnitTable,
) -> Result<Vec<BoundValue>> {
    let mut out = Vec::new();
    let Some(list) = set.child("Parameters") else {
        return Ok(out);
    };
    let set_units = unit_table(path, set.child("Units"))?;
    for p in list.children_named("Parameter") {
        let name = required(path, p, "name", "an ssv:Parameter lacks its name")?;
        let typed = p
            .children()
            .next()
            .ok_or_else(|| error!(system(path), "parameter '{name}' has no value element"))?;
        let lacks_value = format!("parameter '{name}' lacks the value attribute");
        let raw = required(path, typed, "value", &lacks_value)?;
        let bad = |expected: &str| {
            error!(
                system(path),
                "parameter '{name}': value=\"{raw}\" is not {expected}"
            )
        };
        let mut unit = None;
        let value = match typed.name() {
            "Real" => {
                unit = typed.attr("unit").map(|name| ParameterUnit {
                    name: name.to_string(),
                    definition: set_units
                        .iter()
                        .chain(document_units)
                        .find(|(n, _)| n == name)
                        .map(|(_, base)| base.clone()),
                });
                Value::Real(raw.trim().parse().map_err(|_| bad("a number"))?)
            }
            "Integer" | "Enumeration" => {
                Value::Integer(raw.trim().parse().map_err(|_| bad("an integer"))?)
            }
            "Boolean" => Value::Boolean(match raw.trim() {
                "true" | "1" => true,
                "false" | "0" => false,
                _ => return Err(bad("true or false")),
            }),
            "String" => Value::String(raw.to_string()),
            other => {
                return Err(error!(
                    system(path),
                    "parameter '{name}': unsupported type {other}"
                ))
            }
        };
        out.push((name.to_string(), value, unit));
    }
    Ok(out)
}

/// All parameter values of an element's `ParameterBindings`, with the binding's prefix removed
/// (values whose names lack the prefix do not apply to the element and are dropped).
fn bindings(
    path: &Path,
    base_dir: &Path,
    root_dir: &Path,
    element: Node<'_>,
    document_units: &UnitTable,
) -> Result<Vec<BoundValue>> {
    let mut out = Vec::new();
    let Some(list) = element.child("ParameterBindings") else {
        return Ok(out);
    };
    for binding in list.children_named("ParameterBinding") {
        if binding.child("ParameterMapping").is_some() {
            return Err(Error::system(path, "ParameterMapping is not supported"));
        }
        let prefix = binding.attr("prefix").unwrap_or("");
        let values = if let Some(source) = binding.attr("source") {
            let file = resolve_reference(base_dir, root_dir, source)
                .map_err(|m| error!(system(path), "ParameterBinding source {m}"))?;
            let text = crate::fsutil::read_text_bounded(&file, MAX_PARAMETER_FILE_BYTES)
                .map_err(|m| Error::system(&file, m))?;
            let document = parse_tree(&file, &text, "ssv", "ParameterSet")?;
            parameter_set(&file, document.root(), document_units)?
        } else {
            let inline = binding.child("ParameterValues");
            (inline.iter().flat_map(|v| v.children_named("ParameterSet")))
                .map(|set| parameter_set(path, set, document_units))
                .collect::<Result<Vec<_>>>()?
                .concat()
        };
        for (name, value, unit) in values {
            if let Some(stripped) = name.strip_prefix(prefix) {
                out.push((stripped.to_string(), value, unit));
            }
        }
    }
    Ok(out)
}

/// Parses SSD text. `path` is used in messages, `base_dir` resolves `source` attributes, and
/// every reference must stay inside `base_dir` (see [`parse_ssd_within`] for another root).
pub fn parse_ssd(text: &str, path: &Path, base_dir: &Path) -> Result<SystemStructure> {
    parse_ssd_within(text, path, base_dir, base_dir)
}

/// [`parse_ssd`] with references allowed anywhere inside `root` (which holds `base_dir`).
pub fn parse_ssd_within(
    text: &str,
    path: &Path,
    base_dir: &Path,
    root_dir: &Path,
) -> Result<SystemStructure> {
    let document = parse_tree(path, text, "ssd", "SystemStructureDescription")?;
    let root = document.root();
    let version = root.attr("version").unwrap_or("").to_string();
    if !(version.starts_with("1.") || version.starts_with("2.")) {
        return Err(error!(
            system(path),
            "unsupported SSD version \"{version}\" (expected 1.x or 2.x)"
        ));
    }
    let system = root
        .child("System")
        .ok_or_else(|| Error::system(path, "no <ssd:System> element"))?;
    let document_units = unit_table(path, root.child("Units"))?;
    let mut components = Vec::new();
    if let Some(elements) = system.child("Elements") {
        for element in elements.children() {
            match element.name() {
                "Component" => {
                    let name = required(path, element, "name", "a Component lacks its name")?;
                    if components.iter().any(|c: &ComponentDecl| c.name == name) {
                        return Err(error!(system(path), "two components are named '{name}'"));
                    }
                    let lacks_source = format!("component '{name}' lacks its source");
                    let source = required(path, element, "source", &lacks_source)?;
                    let fmu = "application/x-fmu-sharedlibrary";
                    if let Some(kind) = element.attr("type").filter(|&kind| kind != fmu) {
                        return Err(error!(
                            system(path),
                            "component '{name}': unsupported type \"{kind}\""
                        ));
                    }
                    components.push(ComponentDecl {
                        name: name.to_string(),
                        source: source.to_string(),
                        connectors: connectors(path, element)?,
                        parameters: bindings(path, base_dir, root_dir, element, &document_units)?,
                    });
                }
                "System" => {
                    return Err(Error::system(path, "nested systems are not supported"));
                }
                // Signal dictionaries carry no behaviour the master needs.
                _ => {}
            }
        }
    }
    // System-level bindings name parameters `component.variable`.
    for (name, value, unit) in bindings(path, base_dir, root_dir, system, &document_units)? {
        let (component, variable) = name.split_once('.').ok_or_else(|| {
            error!(
                system(path),
                "system parameter '{name}' is not of the form component.variable"
            )
        })?;
        let target = components
            .iter_mut()
            .find(|c| c.name == component)
            .ok_or_else(|| {
                error!(
                    system(path),
                    "system parameter '{name}': no component '{component}'"
                )
            })?;
        target.parameters.push((variable.to_string(), value, unit));
    }
    let mut connections = Vec::new();
    if let Some(list) = system.child("Connections") {
        for c in list.children_named("Connection") {
            let endpoint = |element: &str, connector: &str| -> Result<Endpoint> {
                let missing = format!("a Connection lacks its {connector}");
                Ok(Endpoint {
                    element: c.attr(element).map(str::to_string),
                    connector: required(path, c, connector, &missing)?.to_string(),
                })
            };
            let transformation = c.child("LinearTransformation");
            let factor = optional_f64(path, transformation, "factor")?.unwrap_or(1.0);
            let offset = optional_f64(path, transformation, "offset")?.unwrap_or(0.0);
            connections.push(Connection {
                start: endpoint("startElement", "startConnector")?,
                end: endpoint("endElement", "endConnector")?,
                factor,
                offset,
            });
        }
    }
    let experiment = root.child("DefaultExperiment");
    let start_time = optional_f64(path, experiment, "startTime")?;
    let stop_time = optional_f64(path, experiment, "stopTime")?;
    let step_size = (experiment.map(|e| osp_base_step(path, e)))
        .transpose()?
        .flatten();
    Ok(SystemStructure {
        name: root.attr("name").unwrap_or("").to_string(),
        version,
        system_connectors: connectors(path, system)?,
        components,
        connections,
        start_time,
        stop_time,
        step_size,
        base_dir: base_dir.to_path_buf(),
        root: root_dir.to_path_buf(),
    })
}

/// The `baseStepSize` of the OSP fixed-step algorithm annotation of a DefaultExperiment.
fn osp_base_step(path: &Path, experiment: Node<'_>) -> Result<Option<f64>> {
    let Some(annotations) = experiment.child("Annotations") else {
        return Ok(None);
    };
    for annotation in annotations.children_named("Annotation") {
        if annotation.attr("type") != Some("com.opensimulationplatform") {
            continue;
        }
        let algorithms = annotation
            .child("Algorithm")
            .into_iter()
            .flat_map(|a| a.children())
            .chain(annotation.children());
        for algorithm in algorithms {
            if algorithm.name() != "FixedStepAlgorithm" {
                continue;
            }
            let missing = "osp:FixedStepAlgorithm lacks its baseStepSize";
            let text = required(path, algorithm, "baseStepSize", missing)?;
            let step = parse_f64(path, "baseStepSize", text)?;
            if !(step.is_finite() && step > 0.0) {
                return Err(error!(
                    system(path),
                    "baseStepSize=\"{text}\" must be a finite number > 0"
                ));
            }
            return Ok(Some(step));
        }
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::*;

    const SSD: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="loop">
  <ssd:System name="root">
    <ssd:Connectors><ssd:Connector name="r" kind="input"><ssc:Real/></ssd:Connector></ssd:Connectors>
    <ssd:Elements>
      <ssd:Component name="a" source="A.fmu">
        <ssd:Connectors>
          <ssd:Connector name="y" kind="output"/>
          <ssd:Connector name="u" kind="input"/>
        </ssd:Connectors>
        <ssd:ParameterBindings>
          <ssd:ParameterBinding>
            <ssd:ParameterValues>
              <ssv:ParameterSet version="1.0" name="p">
                <ssv:Parameters>
                  <ssv:Parameter name="k"><ssv:Real value="2.5"/></ssv:Parameter>
                  <ssv:Parameter name="n"><ssv:Integer value="3"/></ssv:Parameter>
                  <ssv:Parameter name="on"><ssv:Boolean value="true"/></ssv:Parameter>
                </ssv:Parameters>
              </ssv:ParameterSet>
            </ssd:ParameterValues>
          </ssd:ParameterBinding>
        </ssd:ParameterBindings>
      </ssd:Component>
      <ssd:Component name="b" source="sub/B.fmu"/>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="a" startConnector="y" endElement="b" endConnector="x">
        <ssc:LinearTransformation factor="2" offset="-1"/>
      </ssd:Connection>
      <ssd:Connection startConnector="r" endElement="a" endConnector="u"/>
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0.5" stopTime="2"/>
</ssd:SystemStructureDescription>"#;

    #[test]
    fn reads_components_connections_parameters_and_experiment() {
        let s = parse_ssd(SSD, Path::new("x.ssd"), Path::new("/base")).unwrap();
        assert_eq!(s.name, "loop");
        assert_eq!(s.components.len(), 2);
        assert_eq!(s.components[0].source, "A.fmu");
        assert_eq!(
            s.components[0].parameters,
            vec![
                ("k".to_string(), Value::Real(2.5), None),
                ("n".to_string(), Value::Integer(3), None),
                ("on".to_string(), Value::Boolean(true), None),
            ]
        );
        assert_eq!(s.components[0].connectors[1].kind, ConnectorKind::Input);
        assert_eq!(s.system_connectors[0].name, "r");
        assert_eq!(s.connections.len(), 2);
        assert_eq!(s.connections[0].factor, 2.0);
        assert_eq!(s.connections[0].offset, -1.0);
        assert_eq!(s.connections[1].start.element, None);
        assert_eq!(s.start_time, Some(0.5));
        assert_eq!(s.stop_time, Some(2.0));
    }

    #[test]
    fn output_sources_and_input_targets_follow_the_connections() {
        // Outputs: `unwired` (no connection), `echo` (straight from the system input, no
        // component source), `y2` and `y1` declared in that order but connected in the other.
        let text = r#"<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" version="1.0" name="n">
  <ssd:System name="root">
    <ssd:Connectors>
      <ssd:Connector name="unwired" kind="output"/>
      <ssd:Connector name="echo" kind="output"/>
      <ssd:Connector name="r" kind="input"/>
      <ssd:Connector name="y2" kind="output"/>
      <ssd:Connector name="y1" kind="output"/>
    </ssd:Connectors>
    <ssd:Elements>
      <ssd:Component name="a" source="A.fmu"/>
      <ssd:Component name="b" source="B.fmu"/>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="a" startConnector="out" endConnector="y1"/>
      <ssd:Connection startConnector="r" endConnector="echo"/>
      <ssd:Connection startConnector="r" endElement="b" endConnector="in2"/>
      <ssd:Connection startElement="b" startConnector="z" endConnector="y2"/>
      <ssd:Connection startConnector="r" endElement="a" endConnector="in1"/>
    </ssd:Connections>
  </ssd:System>
</ssd:SystemStructureDescription>"#;
        let s = parse_ssd(text, Path::new("n.ssd"), Path::new(".")).unwrap();
        assert_eq!(
            s.output_sources(),
            vec![("y2", "b.z".to_string()), ("y1", "a.out".to_string())]
        );
        assert_eq!(s.input_targets("r"), vec!["b.in2", "a.in1"]);
        assert!(
            s.input_targets("y1").is_empty(),
            "an output is not an input"
        );
        assert!(s.input_targets("missing").is_empty());
    }

    #[test]
    fn broken_documents_name_the_file() {
        for (text, needle) in [
            ("<a><b></a>", "malformed XML"),
            ("<x/>", "expected <ssd:SystemStructureDescription>"),
            (
                r#"<SystemStructureDescription version="1.0" name="n"/>"#,
                "no <ssd:System>",
            ),
            (
                r#"<SystemStructureDescription version="3.0" name="n"><System name="s"/></SystemStructureDescription>"#,
                "unsupported SSD version",
            ),
        ] {
            let err = parse_ssd(text, Path::new("bad.ssd"), Path::new("."))
                .unwrap_err()
                .to_string();
            assert!(err.starts_with("bad.ssd: "), "{err}");
            assert!(err.contains(needle), "{err}");
        }
    }
}
