//! A [`System`]: the SSD's wiring plus one instantiated [`Slave`] per component, checked
//! against each other once, when the system is assembled.

use std::path::{Path, PathBuf};

use crate::archive::extract_safely;
use crate::error::error;
use crate::importer::{load_fmu, LoadOptions};
use crate::model::{Causality, ValueKind, VariableInfo};
use crate::ssp::{
    parse_ssd_within, resolve_reference, ConnectorKind, SystemStructure, MAX_SSD_BYTES,
};
use crate::temp::TempFolder;
use crate::{Error, Result, Slave, Value, VariableName};

/// One component: its SSD name, its slave and the parameter values the SSD binds to it.
pub struct Component {
    pub name: String,
    pub slave: Box<dyn Slave>,
    pub parameters: Vec<(String, Value)>,
}

/// A resolved connection between two components' Real variables: `end = factor·start + offset`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Link {
    pub from_component: usize,
    pub from_vr: u32,
    pub to_component: usize,
    pub to_vr: u32,
    pub factor: f64,
    pub offset: f64,
}

/// A system-level input connector and the component inputs it feeds.
#[derive(Debug, Clone, PartialEq)]
pub struct Port {
    pub name: String,
    /// (component index, value reference, factor, offset)
    pub targets: Vec<(usize, u32, f64, f64)>,
}

/// An assembled system, ready to simulate.
pub struct System {
    pub(crate) path: PathBuf,
    pub(crate) structure: SystemStructure,
    pub(crate) components: Vec<Component>,
    pub(crate) links: Vec<Link>,
    pub(crate) ports: Vec<Port>,
    /// Component indices in Gauss–Seidel order (see [`System::step_order`]).
    pub(crate) order: Vec<usize>,
    /// Whether a simulation has run (the slaves then need a reset first).
    pub(crate) used: bool,
    /// The extracted `.ssp` archive, if the system came from one (deleted on drop, after the
    /// components, which field order guarantees).
    pub(crate) _archive: Option<TempFolder>,
}

impl std::fmt::Debug for System {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("System")
            .field("path", &self.path)
            .field("components", &self.component_names())
            .field("links", &self.links)
            .finish()
    }
}

/// Looks up a variable of a slave by name.
pub(crate) fn variable<'a>(
    slave: &'a dyn Slave,
    component: &str,
    name: &str,
) -> Result<&'a VariableInfo> {
    slave
        .model()
        .variable(name)
        .ok_or_else(|| Error::variable(component, name, "no such variable in the modelDescription"))
}

impl System {
    /// Assembles a system from its structure and one slave per SSD component (same order).
    ///
    /// Checks: every component has a slave of the same name; every connection joins an output
    /// of one component to an input of another (or a system input connector to a component
    /// input), both Real; no input is driven twice; bound parameter names exist.
    pub fn new(
        path: &Path,
        structure: SystemStructure,
        slaves: Vec<Box<dyn Slave>>,
    ) -> Result<Self> {
        if slaves.len() != structure.components.len() {
            return Err(error!(
                system(path),
                "{} components but {} slaves",
                structure.components.len(),
                slaves.len()
            ));
        }
        let mut components = Vec::with_capacity(slaves.len());
        for (decl, slave) in structure.components.iter().zip(slaves) {
            if slave.instance_name() != decl.name {
                return Err(error!(
                    system(path),
                    "slave '{}' given for component '{}'",
                    slave.instance_name(),
                    decl.name
                ));
            }
            let mut parameters = Vec::with_capacity(decl.parameters.len());
            for (name, value, unit) in &decl.parameters {
                let var = variable(slave.as_ref(), &decl.name, name)
                    .map_err(|e| error!(system(path), "parameter binding: {e}"))?;
                let mut value = value.clone();
                // A Real value given in a unit: in the variable's unit from here on.
                if let (Value::Real(v), Some(unit), ValueKind::Real) = (&mut value, unit, var.kind)
                {
                    *v = crate::units::convert(*v, unit, slave.model(), var).map_err(|m| {
                        error!(system(path), "parameter binding {}.{name}: {m}", decl.name)
                    })?;
                }
                parameters.push((name.clone(), value));
            }
            components.push(Component {
                name: decl.name.clone(),
                slave,
                parameters,
            });
        }
        let index_of = |name: &str| components.iter().position(|c| c.name == name);
        let mut links = Vec::new();
        let mut ports: Vec<Port> = structure
            .system_connectors
            .iter()
            .filter(|c| c.kind == ConnectorKind::Input)
            .map(|c| Port {
                name: c.name.clone(),
                targets: Vec::new(),
            })
            .collect();
        let mut driven: Vec<(usize, u32, String)> = Vec::new();
        // A connected variable's value reference: it must exist, be Real and have `causality`.
        let connected = |c: usize, name: &str, connector: &str, causality, role| {
            let var = variable(components[c].slave.as_ref(), name, connector)
                .map_err(|e| e.to_string())?;
            if var.causality != causality {
                return Err(format!(
                    "{name}.{connector} is not an {role} (causality {})",
                    var.causality.as_str()
                ));
            }
            if var.kind != ValueKind::Real {
                return Err("only Real variables can be connected".to_string());
            }
            Ok(var.value_reference)
        };
        for connection in &structure.connections {
            let describe = format!(
                "connection {}.{} -> {}.{}",
                connection.start.element.as_deref().unwrap_or(""),
                connection.start.connector,
                connection.end.element.as_deref().unwrap_or(""),
                connection.end.connector
            );
            let bad = |m: String| error!(system(path), "{describe}: {m}");
            let Some(end_name) = connection.end.element.as_deref() else {
                // Ends at a system output connector: nothing for the master to do.
                continue;
            };
            let to = index_of(end_name).ok_or_else(|| bad(format!("no component '{end_name}'")))?;
            let end = &connection.end.connector;
            let to_vr = connected(to, end_name, end, Causality::Input, "input").map_err(bad)?;
            if let Some((_, _, by)) = driven.iter().find(|(c, vr, _)| *c == to && *vr == to_vr) {
                return Err(bad(format!("input already driven by {by}")));
            }
            let start = &connection.start.connector;
            match connection.start.element.as_deref() {
                None => {
                    let port = (ports.iter_mut().find(|p| &p.name == start))
                        .ok_or_else(|| bad(format!("no system input connector '{start}'")))?;
                    port.targets
                        .push((to, to_vr, connection.factor, connection.offset));
                }
                Some(start_name) => {
                    let from = index_of(start_name)
                        .ok_or_else(|| bad(format!("no component '{start_name}'")))?;
                    let from_vr = connected(from, start_name, start, Causality::Output, "output")
                        .map_err(bad)?;
                    links.push(Link {
                        from_component: from,
                        from_vr,
                        to_component: to,
                        to_vr,
                        factor: connection.factor,
                        offset: connection.offset,
                    });
                    driven.push((to, to_vr, format!("{start_name}.{start}")));
                }
            }
        }
        // Gauss–Seidel order: components in the order in which they first appear as the
        // source of a component-to-component connection in the SSD's <Connections> list, then
        // the others in <Elements> order.
        let mut order = Vec::with_capacity(components.len());
        for c in (links.iter().map(|l| l.from_component)).chain(0..components.len()) {
            if !order.contains(&c) {
                order.push(c);
            }
        }
        Ok(System {
            path: path.to_path_buf(),
            structure,
            components,
            links,
            ports,
            order,
            used: false,
            _archive: None,
        })
    }

    /// Reads a `.ssd` file or `.ssp` archive and loads every component's FMU, with the FMUs'
    /// log messages shown from [`crate::LogLevel::Warning`] up.
    pub fn load(path: &Path) -> Result<Self> {
        Self::load_with(path, &LoadOptions::default())
    }

    /// Reads a `.ssd` file or `.ssp` archive and loads every component's FMU. References
    /// resolve inside the package for an `.ssp`; for a bare `.ssd` relative to its folder and
    /// inside that folder's parent (see [`crate::ssp`]).
    pub fn load_with(path: &Path, options: &LoadOptions) -> Result<Self> {
        let is_archive = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("ssp"));
        // The error names `path` once; inside an archive also the entry.
        let read_ssd = |file: &Path| crate::fsutil::read_text_bounded(file, MAX_SSD_BYTES);
        let (text, base_dir, root, archive) = if is_archive {
            if !path.is_file() {
                return Err(Error::system(path, "no such SSP archive"));
            }
            let folder = TempFolder::new("cosim-ssp-").map_err(|e| Error::io(path, e))?;
            extract_safely(path, folder.path(), options.max_extracted_bytes)
                .map_err(|e| Error::system(path, e))?;
            let ssd = folder.path().join("SystemStructure.ssd");
            if !ssd.is_file() {
                return Err(Error::system(
                    path,
                    "the archive has no SystemStructure.ssd",
                ));
            }
            let text =
                read_ssd(&ssd).map_err(|e| error!(system(path), "SystemStructure.ssd: {e}"))?;
            let base = folder.path().to_path_buf();
            (text, base.clone(), base, Some(folder))
        } else {
            if !path.is_file() {
                return Err(Error::system(path, "no such system structure file"));
            }
            let text = read_ssd(path).map_err(|e| Error::system(path, e))?;
            let base = path
                .parent()
                .filter(|p| !p.as_os_str().is_empty())
                .map(Path::to_path_buf)
                .unwrap_or_else(|| PathBuf::from("."));
            let root = base
                .canonicalize()
                .ok()
                .and_then(|b| b.parent().map(Path::to_path_buf))
                .unwrap_or_else(|| base.clone());
            (text, base, root, None)
        };
        let structure = parse_ssd_within(&text, path, &base_dir, &root)?;
        let mut slaves: Vec<Box<dyn Slave>> = Vec::with_capacity(structure.components.len());
        for decl in &structure.components {
            let fmu = resolve_reference(&base_dir, &root, &decl.source)
                .map_err(|m| error!(system(path), "component '{}': source {m}", decl.name))?;
            slaves.push(load_fmu(&fmu, &decl.name, options)?);
        }
        let mut system = System::new(path, structure, slaves)?;
        system._archive = archive;
        Ok(system)
    }

    /// The parsed SSD.
    pub fn structure(&self) -> &SystemStructure {
        &self.structure
    }

    /// Component names in SSD order.
    pub fn component_names(&self) -> Vec<&str> {
        self.components.iter().map(|c| c.name.as_str()).collect()
    }

    /// The components' slaves, e.g. to read a value after a run.
    pub fn components(&self) -> &[Component] {
        &self.components
    }

    /// Component names in the Gauss–Seidel stepping order: the order in which components first
    /// appear as the *source* (`startElement`) of a component-to-component connection in the
    /// SSD's `<Connections>` list, followed by the remaining components in `<Elements>` order.
    /// A system that lists the connection out of the component without direct feedthrough (the
    /// plant) first therefore steps that component first, and the component stepped next sees
    /// its outputs at the end of the step.
    pub fn step_order(&self) -> Vec<&str> {
        self.order
            .iter()
            .map(|&c| self.components[c].name.as_str())
            .collect()
    }

    /// The component of the variable `name` and the variable, as its model declares it;
    /// `context` names the use in the error for an unknown component.
    pub(crate) fn resolve(
        &self,
        name: &VariableName,
        context: &str,
    ) -> Result<(usize, &VariableInfo)> {
        let c = (self.components.iter())
            .position(|c| c.name == name.component)
            .ok_or_else(|| Error::UnknownComponent {
                component: name.component.clone(),
                context: context.to_string(),
                known: self.component_names().join(", "),
            })?;
        let slave = self.components[c].slave.as_ref();
        Ok((c, variable(slave, &name.component, &name.variable)?))
    }

    /// The variable `name`, as its component's model declares it.
    pub fn variable(&self, name: &VariableName) -> Result<&VariableInfo> {
        Ok(self.resolve(name, &name.to_string())?.1)
    }

    /// Reads a Real variable now (e.g. after a run, in the terminated state).
    pub fn get_real(&mut self, name: &VariableName) -> Result<f64> {
        let (c, var) = self.resolve(name, &name.to_string())?;
        if var.kind != ValueKind::Real {
            return Err(Error::variable(
                &name.component,
                &name.variable,
                "is not a Real variable",
            ));
        }
        let vr = var.value_reference;
        let mut value = [0.0];
        self.components[c].slave.get_real(&[vr], &mut value)?;
        Ok(value[0])
    }
}
