//! The parts of an SSP 1.0 `SystemStructure.ssd` the optimiser needs, read with roxmltree:
//! one system of FMU components, the connections between their connectors, the parameter
//! values bound to each component (inline or from an `.ssv` file in the archive) and the
//! default experiment. What it cannot run as the SSD means it (nested systems, the system's
//! own connectors, transformations on connections, non-Real parameters) is refused, naming
//! the element, rather than ignored.

use super::SystemError;
use roxmltree::{Document, Node};

pub const SSD_NS: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
pub const SSC_NS: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
pub const SSV_NS: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";

/// The FMU component type (SSP 1.0, `ssd:Component/@type`, its default).
const FMU_TYPE: &str = "application/x-fmu-sharedlibrary";

#[derive(Clone, Debug, PartialEq)]
pub struct Component {
    pub name: String,
    /// The FMU's URI relative to the SSD (e.g. `resources/seat.fmu`).
    pub source: String,
    /// Parameter values bound to it: (variable name, value).
    pub bindings: Vec<(String, f64)>,
    /// `.ssv` files its bindings name, read by the caller: (prefix, archive path).
    pub binding_files: Vec<(String, String)>,
}

/// `startElement.startConnector` to `endElement.endConnector`.
#[derive(Clone, Debug, PartialEq)]
pub struct Connection {
    pub start_element: String,
    pub start_connector: String,
    pub end_element: String,
    pub end_connector: String,
}

impl std::fmt::Display for Connection {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(
            f,
            "{}.{} → {}.{}",
            self.start_element, self.start_connector, self.end_element, self.end_connector
        )
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Ssd {
    pub name: String,
    pub components: Vec<Component>,
    pub connections: Vec<Connection>,
    /// `<DefaultExperiment stopTime>` (s), when given.
    pub stop_time: Option<f64>,
}

fn bad(msg: String) -> SystemError {
    SystemError::Ssd(msg)
}

fn is(n: &Node, ns: &str, name: &str) -> bool {
    n.is_element() && n.tag_name().name() == name && n.tag_name().namespace() == Some(ns)
}

fn children<'a, 'i>(
    n: Node<'a, 'i>,
    ns: &'a str,
    name: &'a str,
) -> impl Iterator<Item = Node<'a, 'i>> {
    n.children().filter(move |c| is(c, ns, name))
}

fn attr<'a>(n: &Node<'a, '_>, name: &str, what: &str) -> Result<&'a str, SystemError> {
    n.attribute(name).ok_or_else(|| {
        bad(format!(
            "<{}> {what} has no {name} attribute",
            n.tag_name().name()
        ))
    })
}

fn number(s: &str, what: &str) -> Result<f64, SystemError> {
    s.trim()
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| bad(format!("{what}=\"{s}\" is not a finite number")))
}

/// Reads an SSD document.
pub fn parse(text: &str) -> Result<Ssd, SystemError> {
    let doc = Document::parse(text).map_err(|e| bad(format!("it is not well-formed XML: {e}")))?;
    let root = doc.root_element();
    if !is(&root, SSD_NS, "SystemStructureDescription") {
        return Err(SystemError::Version(format!(
            "its root element is <{}>{}: expected <ssd:SystemStructureDescription> in the SSP 1.0 \
             namespace {SSD_NS}",
            root.tag_name().name(),
            root.tag_name()
                .namespace()
                .map(|n| format!(" in the namespace {n}"))
                .unwrap_or_else(|| " in no namespace".into())
        )));
    }
    match root.attribute("version") {
        Some("1.0") => {}
        v => {
            return Err(SystemError::Version(format!(
                "version={}: expected \"1.0\" (this optimiser reads SSP 1.0 system structures)",
                v.map(|v| format!("\"{v}\""))
                    .unwrap_or_else(|| "(none)".into())
            )))
        }
    }
    let systems: Vec<Node> = children(root, SSD_NS, "System").collect();
    let [system] = systems[..] else {
        return Err(bad(format!(
            "it has {} <ssd:System> elements: expected one",
            systems.len()
        )));
    };
    let name = system
        .attribute("name")
        .or(root.attribute("name"))
        .unwrap_or("system")
        .to_string();
    if children(system, SSD_NS, "ParameterBindings")
        .next()
        .is_some()
    {
        return Err(SystemError::Unsupported(format!(
            "system \"{name}\" binds parameters to its own connectors: bind them to a component \
             (<ssd:ParameterBindings> inside its <ssd:Component>)"
        )));
    }
    if let Some(c) = children(system, SSD_NS, "Connectors")
        .flat_map(|c| children(c, SSD_NS, "Connector"))
        .next()
    {
        return Err(SystemError::Unsupported(format!(
            "system \"{name}\" has connectors of its own (\"{}\"): the optimiser drives \
             the components' unconnected inputs directly (--input component.NAME=SIGNAL); \
             remove the system's connectors and connect component to component",
            c.attribute("name").unwrap_or("")
        )));
    }
    let mut components = vec![];
    for el in
        children(system, SSD_NS, "Elements").flat_map(|e| e.children().filter(|c| c.is_element()))
    {
        if !is(&el, SSD_NS, "Component") {
            return Err(SystemError::Unsupported(format!(
                "<{}> \"{}\" in system \"{name}\": only FMU components (<ssd:Component>) are \
                 supported, not nested systems or signal dictionaries",
                el.tag_name().name(),
                el.attribute("name").unwrap_or("")
            )));
        }
        components.push(component(&el)?);
    }
    if components.is_empty() {
        return Err(bad(format!("system \"{name}\" has no components")));
    }
    let mut connections = vec![];
    for c in children(system, SSD_NS, "Connections").flat_map(|c| children(c, SSD_NS, "Connection"))
    {
        let (Some(start), Some(end)) = (c.attribute("startElement"), c.attribute("endElement"))
        else {
            return Err(SystemError::Unsupported(format!(
                "the connection from \"{}\" to \"{}\" has no {}: connections to the system's own \
                 connectors are not supported; connect component to component",
                c.attribute("startConnector").unwrap_or(""),
                c.attribute("endConnector").unwrap_or(""),
                if c.attribute("startElement").is_none() {
                    "startElement"
                } else {
                    "endElement"
                }
            )));
        };
        let connection = Connection {
            start_element: start.into(),
            start_connector: attr(&c, "startConnector", "connection")?.into(),
            end_element: end.into(),
            end_connector: attr(&c, "endConnector", "connection")?.into(),
        };
        if let Some(t) = c.children().find(|n| n.is_element()) {
            return Err(SystemError::Unsupported(format!(
                "connection {connection} has a <{}>: transformations on connections are not \
                 supported; the value is passed as it is or not at all",
                t.tag_name().name()
            )));
        }
        connections.push(connection);
    }
    let mut stop_time = None;
    if let Some(e) = children(root, SSD_NS, "DefaultExperiment").next() {
        if let Some(s) = e.attribute("startTime") {
            let s = number(s, "DefaultExperiment startTime")?;
            if s != 0.0 {
                return Err(SystemError::Unsupported(format!(
                    "<DefaultExperiment startTime=\"{s}\">: the optimiser simulates from 0 s"
                )));
            }
        }
        if let Some(s) = e.attribute("stopTime") {
            stop_time = Some(number(s, "DefaultExperiment stopTime")?);
        }
    }
    Ok(Ssd {
        name,
        components,
        connections,
        stop_time,
    })
}

fn component(el: &Node) -> Result<Component, SystemError> {
    let name = attr(el, "name", "component")?.to_string();
    let kind = el.attribute("type").unwrap_or(FMU_TYPE);
    if kind != FMU_TYPE {
        return Err(SystemError::Unsupported(format!(
            "component \"{name}\" has type=\"{kind}\": expected an FMU ({FMU_TYPE})"
        )));
    }
    if let Some(i) = el.attribute("implementation") {
        if !matches!(i, "CoSimulation" | "any") {
            return Err(SystemError::Unsupported(format!(
                "component \"{name}\" has implementation=\"{i}\": the optimiser runs FMUs as \
                 Co-Simulation"
            )));
        }
    }
    let source = attr(el, "source", &format!("component \"{name}\""))?.to_string();
    let mut bindings = vec![];
    let mut binding_files = vec![];
    for b in children(*el, SSD_NS, "ParameterBindings")
        .flat_map(|b| children(b, SSD_NS, "ParameterBinding"))
    {
        let prefix = b.attribute("prefix").unwrap_or("").to_string();
        if let Some(file) = b.attribute("source") {
            binding_files.push((prefix, file.to_string()));
            continue;
        }
        let Some(values) = children(b, SSD_NS, "ParameterValues").next() else {
            return Err(bad(format!(
                "a parameter binding of component \"{name}\" has neither a source nor \
                 <ssd:ParameterValues>"
            )));
        };
        let Some(set) = children(values, SSV_NS, "ParameterSet").next() else {
            return Err(bad(format!(
                "the parameter values of component \"{name}\" have no <ssv:ParameterSet>"
            )));
        };
        bindings.extend(parameter_set(
            set,
            &prefix,
            &format!("component \"{name}\""),
        )?);
    }
    Ok(Component {
        name,
        source,
        bindings,
        binding_files,
    })
}

/// The Real parameters of an `<ssv:ParameterSet>`, their names less `prefix`.
fn parameter_set(set: Node, prefix: &str, whose: &str) -> Result<Vec<(String, f64)>, SystemError> {
    let mut out = vec![];
    for p in children(set, SSV_NS, "Parameters").flat_map(|p| children(p, SSV_NS, "Parameter")) {
        let full = attr(&p, "name", "parameter")?;
        let name = full.strip_prefix(prefix).unwrap_or(full);
        let Some(v) = p.children().find(|c| c.is_element()) else {
            return Err(bad(format!("parameter \"{full}\" of {whose} has no value")));
        };
        if !is(&v, SSV_NS, "Real") {
            return Err(SystemError::Unsupported(format!(
                "parameter \"{full}\" of {whose} is a <ssv:{}>: only Real parameters can be bound",
                v.tag_name().name()
            )));
        }
        let value = number(
            attr(&v, "value", &format!("of parameter \"{full}\""))?,
            &format!("parameter \"{full}\" value"),
        )?;
        out.push((name.to_string(), value));
    }
    Ok(out)
}

/// The Real parameters of an SSV file (`<ssv:ParameterSet>`), their names less `prefix`.
pub fn parse_ssv(text: &str, prefix: &str, whose: &str) -> Result<Vec<(String, f64)>, SystemError> {
    let doc = Document::parse(text).map_err(|e| bad(format!("it is not well-formed XML: {e}")))?;
    let root = doc.root_element();
    if !is(&root, SSV_NS, "ParameterSet") {
        return Err(bad(format!(
            "its root element is <{}>: expected <ssv:ParameterSet> ({SSV_NS})",
            root.tag_name().name()
        )));
    }
    parameter_set(root, prefix, whose)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ssd(system: &str, version: &str) -> String {
        format!(
            r#"<?xml version="1.0"?>
<ssd:SystemStructureDescription xmlns:ssd="{SSD_NS}" xmlns:ssc="{SSC_NS}" xmlns:ssv="{SSV_NS}" version="{version}" name="s">
  {system}
  <ssd:DefaultExperiment startTime="0" stopTime="7.5"/>
</ssd:SystemStructureDescription>"#
        )
    }

    #[test]
    fn components_connections_bindings_and_the_default_experiment_are_read() {
        let s = parse(&ssd(
            r#"<ssd:System name="sys"><ssd:Elements>
  <ssd:Component name="a" source="resources/a.fmu">
    <ssd:ParameterBindings><ssd:ParameterBinding prefix="a."><ssd:ParameterValues>
      <ssv:ParameterSet version="1.0" name="p"><ssv:Parameters>
        <ssv:Parameter name="a.k"><ssv:Real value="12.5"/></ssv:Parameter>
        <ssv:Parameter name="m"><ssv:Real value="-3e2"/></ssv:Parameter>
      </ssv:Parameters></ssv:ParameterSet>
    </ssd:ParameterValues></ssd:ParameterBinding>
    <ssd:ParameterBinding source="resources/b.ssv"/></ssd:ParameterBindings>
  </ssd:Component>
  <ssd:Component name="b" type="application/x-fmu-sharedlibrary" source="resources/b.fmu"/>
</ssd:Elements><ssd:Connections>
  <ssd:Connection startElement="a" startConnector="y" endElement="b" endConnector="u"/>
</ssd:Connections></ssd:System>"#,
            "1.0",
        ))
        .unwrap();
        assert_eq!(s.name, "sys");
        assert_eq!(s.stop_time, Some(7.5));
        assert_eq!(s.components.len(), 2);
        assert_eq!(
            s.components[0].bindings,
            vec![("k".into(), 12.5), ("m".into(), -300.0)]
        );
        assert_eq!(
            s.components[0].binding_files,
            vec![("".into(), "resources/b.ssv".into())]
        );
        assert_eq!(s.connections[0].to_string(), "a.y → b.u");
    }

    #[test]
    fn what_it_cannot_run_is_refused_by_name() {
        let one = r#"<ssd:System name="sys"><ssd:Elements><ssd:Component name="a" source="a.fmu"/></ssd:Elements>"#;
        let cases = [
            (
                ssd(&format!("{one}</ssd:System>"), "2.0"),
                "version=\"2.0\": expected \"1.0\"",
            ),
            (
                ssd(
                    r#"<ssd:System name="sys"><ssd:Elements><ssd:System name="inner"/></ssd:Elements></ssd:System>"#,
                    "1.0",
                ),
                "<System> \"inner\"",
            ),
            (
                ssd(
                    &format!(
                        r#"{one}<ssd:Connections><ssd:Connection startConnector="x" endElement="a" endConnector="u"/></ssd:Connections></ssd:System>"#
                    ),
                    "1.0",
                ),
                "has no startElement",
            ),
            (
                ssd(
                    &format!(
                        r#"{one}<ssd:Connections><ssd:Connection startElement="a" startConnector="y" endElement="a" endConnector="u"><ssc:LinearTransformation factor="2"/></ssd:Connection></ssd:Connections></ssd:System>"#
                    ),
                    "1.0",
                ),
                "a.y → a.u has a <LinearTransformation>",
            ),
            (
                ssd(
                    r#"<ssd:System name="sys"><ssd:Elements><ssd:Component name="a" type="application/x-ssp-package" source="a.ssp"/></ssd:Elements></ssd:System>"#,
                    "1.0",
                ),
                "component \"a\" has type=\"application/x-ssp-package\"",
            ),
            (
                ssd(
                    r#"<ssd:System name="sys"><ssd:Elements><ssd:Component name="a" source="a.fmu"><ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues><ssv:ParameterSet><ssv:Parameters><ssv:Parameter name="n"><ssv:Integer value="2"/></ssv:Parameter></ssv:Parameters></ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings></ssd:Component></ssd:Elements></ssd:System>"#,
                    "1.0",
                ),
                "parameter \"n\" of component \"a\" is a <ssv:Integer>",
            ),
            (
                "<SystemStructureDescription version=\"1.0\"/>".into(),
                "expected <ssd:SystemStructureDescription>",
            ),
            ("<ssd:oops".into(), "not well-formed XML"),
        ];
        for (text, want) in cases {
            let e = parse(&text).unwrap_err().to_string();
            assert!(e.contains(want), "{e}\n  wanted: {want}");
        }
    }
}
