//! Reading SSP 1.0 / 2.0 system structures: a `.ssd` file, or a `.ssp` archive holding
//! `SystemStructure.ssd` and its resources.
//!
//! What is read: the root `System` (nested systems are rejected), its `Connectors` (system-level
//! ports), `Elements/Component` (name, `source`, `Connectors`, `ParameterBindings` with inline
//! `ssv:ParameterSet` or a `source` file), `Connections` (with an optional
//! `LinearTransformation`), system-level `ParameterBindings` (parameter names `component.var`,
//! as FMPy's `simulate_ssp` names them) and `DefaultExperiment`. Namespace prefixes are ignored
//! (elements are matched by local name), so both the SSP 1.0 and 2.0 namespaces are accepted.

use std::path::{Path, PathBuf};

use quick_xml::events::{BytesStart, Event};

use crate::{Error, Result};

/// A parameter value from an `ssv:Parameter`.
#[derive(Debug, Clone, PartialEq)]
pub enum ParameterValue {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

/// `kind` of an `ssd:Connector`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConnectorKind {
    Input,
    Output,
    Inout,
    Parameter,
    CalculatedParameter,
}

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
    /// already stripped of any binding `prefix`.
    pub parameters: Vec<(String, ParameterValue)>,
}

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
    /// The folder component sources are relative to.
    pub base_dir: PathBuf,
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
                self.connections.iter().find_map(|connection| {
                    let ends_here =
                        connection.end.element.is_none() && connection.end.connector == output.name;
                    let from = connection.start.element.as_ref()?;
                    ends_here.then(|| {
                        (
                            output.name.as_str(),
                            format!("{from}.{}", connection.start.connector),
                        )
                    })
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

/// A minimal element tree: enough for the SSD's attribute-only content.
#[derive(Debug)]
struct Node {
    name: String,
    attributes: Vec<(String, String)>,
    children: Vec<Node>,
}

impl Node {
    fn attr(&self, name: &str) -> Option<&str> {
        self.attributes
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }

    fn child(&self, name: &str) -> Option<&Node> {
        self.children.iter().find(|c| c.name == name)
    }

    fn children_named<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Node> + 'a {
        self.children.iter().filter(move |c| c.name == name)
    }
}

fn local(name: &str) -> String {
    match name.rsplit_once(':') {
        Some((_, l)) => l.to_string(),
        None => name.to_string(),
    }
}

fn start_node(e: &BytesStart<'_>) -> std::result::Result<Node, String> {
    let mut attributes = Vec::new();
    for attr in e.attributes() {
        let attr = attr.map_err(|err| err.to_string())?;
        let key = local(attr.key.as_ref());
        let value = attr
            .normalized_value(quick_xml::XmlVersion::Implicit1_0)
            .map_err(|err| err.to_string())?;
        attributes.push((key, value.into_owned()));
    }
    Ok(Node {
        name: local(e.name().as_ref()),
        attributes,
        children: Vec::new(),
    })
}

/// Parses XML text into a tree (text content is ignored: the SSD keeps everything in attributes).
fn parse_tree(text: &str) -> std::result::Result<Node, String> {
    let mut reader = quick_xml::Reader::from_str(text);
    let mut stack: Vec<Node> = Vec::new();
    let mut root: Option<Node> = None;
    loop {
        let position = reader.buffer_position();
        let event = reader
            .read_event()
            .map_err(|e| format!("malformed XML near byte {position}: {e}"))?;
        match event {
            Event::Start(e) => stack.push(start_node(&e)?),
            Event::Empty(e) => {
                let node = start_node(&e)?;
                match stack.last_mut() {
                    Some(parent) => parent.children.push(node),
                    None => root = Some(node),
                }
            }
            Event::End(_) => {
                let node = stack.pop().ok_or("unbalanced closing tag")?;
                match stack.last_mut() {
                    Some(parent) => parent.children.push(node),
                    None => root = Some(node),
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if !stack.is_empty() {
        return Err(format!(
            "unclosed element <{}>",
            stack[stack.len() - 1].name
        ));
    }
    root.ok_or_else(|| "no root element".to_string())
}

fn parse_f64(path: &Path, what: &str, text: &str) -> Result<f64> {
    text.trim()
        .parse::<f64>()
        .map_err(|_| Error::system(path, format!("{what}=\"{text}\" is not a number")))
}

fn parse_kind(path: &Path, connector: &str, kind: &str) -> Result<ConnectorKind> {
    Ok(match kind {
        "input" => ConnectorKind::Input,
        "output" => ConnectorKind::Output,
        "inout" => ConnectorKind::Inout,
        "parameter" => ConnectorKind::Parameter,
        "calculatedParameter" => ConnectorKind::CalculatedParameter,
        other => {
            return Err(Error::system(
                path,
                format!("connector '{connector}' has unknown kind=\"{other}\""),
            ))
        }
    })
}

fn connectors(path: &Path, element: &Node) -> Result<Vec<ConnectorDecl>> {
    let mut out = Vec::new();
    if let Some(list) = element.child("Connectors") {
        for c in list.children_named("Connector") {
            let name = c
                .attr("name")
                .ok_or_else(|| Error::system(path, "a Connector lacks its name"))?;
            let kind = c
                .attr("kind")
                .ok_or_else(|| Error::system(path, format!("connector '{name}' lacks its kind")))?;
            out.push(ConnectorDecl {
                name: name.to_string(),
                kind: parse_kind(path, name, kind)?,
            });
        }
    }
    Ok(out)
}

/// The parameters of an `ssv:ParameterSet` element.
fn parameter_set(path: &Path, set: &Node) -> Result<Vec<(String, ParameterValue)>> {
    let mut out = Vec::new();
    let Some(list) = set.child("Parameters") else {
        return Ok(out);
    };
    for p in list.children_named("Parameter") {
        let name = p
            .attr("name")
            .ok_or_else(|| Error::system(path, "an ssv:Parameter lacks its name"))?;
        let typed = p.children.first().ok_or_else(|| {
            Error::system(path, format!("parameter '{name}' has no value element"))
        })?;
        let raw = typed.attr("value").ok_or_else(|| {
            Error::system(
                path,
                format!("parameter '{name}' lacks the value attribute"),
            )
        })?;
        let bad = |expected: &str| {
            Error::system(
                path,
                format!("parameter '{name}': value=\"{raw}\" is not {expected}"),
            )
        };
        let value = match typed.name.as_str() {
            "Real" => ParameterValue::Real(raw.trim().parse().map_err(|_| bad("a number"))?),
            "Integer" | "Enumeration" => {
                ParameterValue::Integer(raw.trim().parse().map_err(|_| bad("an integer"))?)
            }
            "Boolean" => ParameterValue::Boolean(match raw.trim() {
                "true" | "1" => true,
                "false" | "0" => false,
                _ => return Err(bad("true or false")),
            }),
            "String" => ParameterValue::String(raw.to_string()),
            other => {
                return Err(Error::system(
                    path,
                    format!("parameter '{name}': unsupported type {other}"),
                ))
            }
        };
        out.push((name.to_string(), value));
    }
    Ok(out)
}

/// All parameter values of an element's `ParameterBindings`, with the binding's prefix removed
/// (values whose names lack the prefix do not apply to the element and are dropped).
fn bindings(path: &Path, base_dir: &Path, element: &Node) -> Result<Vec<(String, ParameterValue)>> {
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
            let file = base_dir.join(source);
            let text = std::fs::read_to_string(&file).map_err(|e| Error::io(&file, e))?;
            let root = parse_tree(&text).map_err(|m| Error::system(&file, m))?;
            if root.name != "ParameterSet" {
                return Err(Error::system(
                    &file,
                    format!(
                        "root element is <{}>, expected <ssv:ParameterSet>",
                        root.name
                    ),
                ));
            }
            parameter_set(&file, &root)?
        } else if let Some(inline) = binding.child("ParameterValues") {
            let mut values = Vec::new();
            for set in inline.children_named("ParameterSet") {
                values.extend(parameter_set(path, set)?);
            }
            values
        } else {
            Vec::new()
        };
        for (name, value) in values {
            if let Some(stripped) = name.strip_prefix(prefix) {
                out.push((stripped.to_string(), value));
            }
        }
    }
    Ok(out)
}

/// Parses SSD text. `path` is used in messages, `base_dir` resolves `source` attributes.
pub fn parse_ssd(text: &str, path: &Path, base_dir: &Path) -> Result<SystemStructure> {
    let root = parse_tree(text).map_err(|m| Error::system(path, m))?;
    if root.name != "SystemStructureDescription" {
        return Err(Error::system(
            path,
            format!(
                "root element is <{}>, expected <ssd:SystemStructureDescription>",
                root.name
            ),
        ));
    }
    let version = root.attr("version").unwrap_or("").to_string();
    if !(version.starts_with("1.") || version.starts_with("2.")) {
        return Err(Error::system(
            path,
            format!("unsupported SSD version \"{version}\" (expected 1.x or 2.x)"),
        ));
    }
    let system = root
        .child("System")
        .ok_or_else(|| Error::system(path, "no <ssd:System> element"))?;
    let mut components = Vec::new();
    if let Some(elements) = system.child("Elements") {
        for element in &elements.children {
            match element.name.as_str() {
                "Component" => {
                    let name = element
                        .attr("name")
                        .ok_or_else(|| Error::system(path, "a Component lacks its name"))?;
                    if components.iter().any(|c: &ComponentDecl| c.name == name) {
                        return Err(Error::system(
                            path,
                            format!("two components are named '{name}'"),
                        ));
                    }
                    let source = element.attr("source").ok_or_else(|| {
                        Error::system(path, format!("component '{name}' lacks its source"))
                    })?;
                    if let Some(kind) = element.attr("type") {
                        if kind != "application/x-fmu-sharedlibrary" {
                            return Err(Error::system(
                                path,
                                format!("component '{name}': unsupported type \"{kind}\""),
                            ));
                        }
                    }
                    components.push(ComponentDecl {
                        name: name.to_string(),
                        source: source.to_string(),
                        connectors: connectors(path, element)?,
                        parameters: bindings(path, base_dir, element)?,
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
    for (name, value) in bindings(path, base_dir, system)? {
        let (component, variable) = name.split_once('.').ok_or_else(|| {
            Error::system(
                path,
                format!("system parameter '{name}' is not of the form component.variable"),
            )
        })?;
        let target = components
            .iter_mut()
            .find(|c| c.name == component)
            .ok_or_else(|| {
                Error::system(
                    path,
                    format!("system parameter '{name}': no component '{component}'"),
                )
            })?;
        target.parameters.push((variable.to_string(), value));
    }
    let mut connections = Vec::new();
    if let Some(list) = system.child("Connections") {
        for c in list.children_named("Connection") {
            let endpoint = |element: &str, connector: &str| -> Result<Endpoint> {
                Ok(Endpoint {
                    element: c.attr(element).map(str::to_string),
                    connector: c
                        .attr(connector)
                        .ok_or_else(|| {
                            Error::system(path, format!("a Connection lacks its {connector}"))
                        })?
                        .to_string(),
                })
            };
            let (mut factor, mut offset) = (1.0, 0.0);
            if let Some(t) = c.child("LinearTransformation") {
                if let Some(f) = t.attr("factor") {
                    factor = parse_f64(path, "factor", f)?;
                }
                if let Some(o) = t.attr("offset") {
                    offset = parse_f64(path, "offset", o)?;
                }
            }
            connections.push(Connection {
                start: endpoint("startElement", "startConnector")?,
                end: endpoint("endElement", "endConnector")?,
                factor,
                offset,
            });
        }
    }
    let (mut start_time, mut stop_time) = (None, None);
    if let Some(experiment) = root.child("DefaultExperiment") {
        if let Some(t) = experiment.attr("startTime") {
            start_time = Some(parse_f64(path, "startTime", t)?);
        }
        if let Some(t) = experiment.attr("stopTime") {
            stop_time = Some(parse_f64(path, "stopTime", t)?);
        }
    }
    Ok(SystemStructure {
        name: root.attr("name").unwrap_or("").to_string(),
        version,
        system_connectors: connectors(path, system)?,
        components,
        connections,
        start_time,
        stop_time,
        base_dir: base_dir.to_path_buf(),
    })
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
                ("k".to_string(), ParameterValue::Real(2.5)),
                ("n".to_string(), ParameterValue::Integer(3)),
                ("on".to_string(), ParameterValue::Boolean(true)),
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
