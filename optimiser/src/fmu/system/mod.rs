//! An SSP 1.0 system of FMUs (`--fmu system.ssp`): the archive unpacked under the same caps
//! as an FMU, its `SystemStructure.ssd` read ([`ssd`]), every component's FMU loaded, the
//! connections resolved to value references and checked (output to input, Real, each input
//! fed once, no direct-feedthrough loop), and the whole presented as one model description
//! whose variables are `component.variable`. The [`master`] steps it.
//!
//! Inputs fed by a connection are not inputs of the system (they show as locals, observable:
//! `seat.u`); a component's unconnected inputs are, and a study may bind them to the floor
//! (`--input seat.u=x`) or leave them at their start values.

pub mod master;
pub mod ssd;

pub use master::SystemInstance;

use super::{ArchiveLimits, Causality, FmuError, ModelDescription, Unit, Variable};
use crate::scratch::ScratchDir;
use std::path::{Component as PathPart, Path, PathBuf};

/// What is wrong with a system file. Each message names the element and what was expected.
#[derive(Debug, thiserror::Error)]
pub enum SystemError {
    #[error("it has no SystemStructure.ssd at the top of the archive (an SSP 1.0 file must)")]
    NoSsd,
    #[error("SystemStructure.ssd is not an SSP 1.0 system structure description: {0}")]
    Version(String),
    #[error("SystemStructure.ssd: {0}")]
    Ssd(String),
    #[error("SystemStructure.ssd: {0}")]
    Unsupported(String),
    #[error("SystemStructure.ssd: connection {connection}: {problem}")]
    Connection { connection: String, problem: String },
    #[error("SystemStructure.ssd: component \"{component}\": parameter binding {name}={value}: {problem}")]
    Binding {
        component: String,
        name: String,
        value: f64,
        problem: String,
    },
    #[error(
        "SystemStructure.ssd: the connections close a loop of direct feedthrough, {0}: each \
         output in it depends directly on the input before it (the FMUs' ModelStructure), so \
         the loop is an algebraic equation that the fixed-step master (every component stepped \
         from the values exchanged at the start of the step) would not solve but only delay \
         by a step; refused. Break the loop, or use an FMU whose output does not depend \
         directly on its input"
    )]
    FeedthroughLoop(String),
}

/// One component: its name in the SSD and its loaded FMU.
pub struct Component {
    pub name: String,
    pub source: String,
    pub unit: Unit,
    /// The SSD's parameter values for it: (value reference, value), set on every new or
    /// reset instance, before the study's own values.
    pub bindings: Vec<(u32, f64)>,
}

/// A connection resolved: from component `from.0`'s output `from.1` (a value reference) to
/// component `to.0`'s input `to.1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Link {
    pub from: (usize, u32),
    pub to: (usize, u32),
}

/// A loaded system. Its components' FMUs are unpacked inside its folder (removed on drop).
pub struct System {
    pub name: String,
    pub components: Vec<Component>,
    pub links: Vec<Link>,
    /// The SSD's default stop time (s).
    pub stop_time: Option<f64>,
    /// The system as one model description: variables `component.variable`, value
    /// reference `k` standing for `refs[k]`.
    pub description: ModelDescription,
    /// Each system value reference's (component, value reference).
    pub refs: Vec<(usize, u32)>,
    // Dropped last: the components' libraries are unloaded before their folder goes.
    dir: ScratchDir,
}

/// The SSD's default stop time of the SSP at `path`, read without unpacking anything else;
/// `None` when it gives none or cannot be read (opening it reports why).
pub fn default_stop_time(path: &Path, limits: &ArchiveLimits) -> Option<f64> {
    use std::io::Read;
    let file = std::fs::File::open(path).ok()?;
    let mut zip = zip::ZipArchive::new(std::io::BufReader::new(file)).ok()?;
    let entry = zip.by_name("SystemStructure.ssd").ok()?;
    let mut text = String::new();
    entry.take(limits.entry).read_to_string(&mut text).ok()?;
    ssd::parse(&text).ok()?.stop_time
}

/// `source` (a relative URI in the SSD) as a path inside the unpacked archive, when it is a
/// plain relative path that stays inside it.
fn inside(dir: &Path, source: &str) -> Option<PathBuf> {
    if source.contains(':') || source.contains('%') || source.contains('\\') {
        return None;
    }
    let rel = Path::new(source.trim_start_matches("./"));
    rel.components()
        .all(|c| matches!(c, PathPart::Normal(_) | PathPart::CurDir))
        .then(|| dir.join(rel))
}

impl System {
    /// Opens the SSP at `path`: unpacks its `SystemStructure.ssd` and `resources/` within
    /// `limits`, then each component's FMU into the same folder within what the caps leave.
    pub fn open_with(path: &Path, limits: &ArchiveLimits) -> Result<System, FmuError> {
        let (dir, done) = super::archive::unpack_ssp(path, limits)?;
        let text = std::fs::read_to_string(dir.path().join("SystemStructure.ssd"))
            .map_err(|_| SystemError::NoSsd)?;
        let ssd = ssd::parse(&text)?;
        let mut used = done.bytes;
        let mut components: Vec<Component> = vec![];
        for (i, c) in ssd.components.iter().enumerate() {
            if c.name.is_empty() || c.name.contains('.') {
                return Err(SystemError::Unsupported(format!(
                    "component name \"{}\": expected a name without '.' (variables are \
                     addressed as component.variable)",
                    c.name
                ))
                .into());
            }
            if components.iter().any(|d| d.name == c.name) {
                return Err(
                    SystemError::Ssd(format!("two components are named \"{}\"", c.name)).into(),
                );
            }
            let wrap = |e: FmuError| FmuError::Component {
                component: c.name.clone(),
                source_file: c.source.clone(),
                error: Box::new(e),
            };
            let file = inside(dir.path(), &c.source)
                .filter(|p| p.is_file())
                .ok_or_else(|| {
                    wrap(FmuError::System(SystemError::Ssd(format!(
                        "source=\"{}\" is not a file of the archive (expected a relative path \
                         such as resources/{}.fmu, inside the SSP)",
                        c.source, c.name
                    ))))
                })?;
            let left = ArchiveLimits {
                total: limits.total.saturating_sub(used),
                ..*limits
            };
            let (unit, bytes) = Unit::open_within(
                &file,
                dir.path().join("components").join(i.to_string()),
                &left,
            )
            .map_err(wrap)?;
            used += bytes;
            let mut values = c.bindings.clone();
            for (prefix, ssv) in &c.binding_files {
                let whose = format!("component \"{}\"", c.name);
                let text = inside(dir.path(), ssv)
                    .and_then(|p| std::fs::read_to_string(p).ok())
                    .ok_or_else(|| {
                        SystemError::Ssd(format!(
                            "{whose}: its parameter binding source=\"{ssv}\" is not a file under \
                             resources/ of the archive"
                        ))
                    })?;
                values.extend(
                    ssd::parse_ssv(&text, prefix, &whose)
                        .map_err(|e| SystemError::Ssd(format!("{ssv}: {e}")))?,
                );
            }
            let bindings = values
                .into_iter()
                .map(|(name, value)| {
                    let problem = |p: String| SystemError::Binding {
                        component: c.name.clone(),
                        name: name.clone(),
                        value,
                        problem: p,
                    };
                    match unit.description.variable(&name) {
                        Some(v) if v.is_real && v.causality == Causality::Parameter => {
                            Ok((v.vr, value))
                        }
                        Some(_) => Err(problem(format!(
                            "{name} is not a Real parameter of {}",
                            unit.description.model_name
                        ))),
                        None => Err(problem(
                            unit.description
                                .parameter(&name)
                                .err()
                                .map(|e| e.to_string())
                                .unwrap_or_default(),
                        )),
                    }
                })
                .collect::<Result<Vec<_>, _>>()?;
            components.push(Component {
                name: c.name.clone(),
                source: c.source.clone(),
                unit,
                bindings,
            });
        }
        let links = resolve(&ssd.connections, &components)?;
        if let Some(lp) = feedthrough_loop(&components, &links) {
            return Err(SystemError::FeedthroughLoop(lp).into());
        }
        let (description, refs) = flatten(&ssd.name, &components, &links);
        Ok(System {
            name: ssd.name,
            components,
            links,
            stop_time: ssd.stop_time,
            description,
            refs,
            dir,
        })
    }

    pub fn dir(&self) -> &Path {
        self.dir.path()
    }
}

/// Each connection to value references: from a Real output (or calculated parameter) to a
/// Real input, each input fed once.
fn resolve(
    connections: &[ssd::Connection],
    components: &[Component],
) -> Result<Vec<Link>, SystemError> {
    let mut links: Vec<Link> = vec![];
    for c in connections {
        let problem = |p: String| SystemError::Connection {
            connection: c.to_string(),
            problem: p,
        };
        let find = |element: &str, connector: &str, want_input: bool| {
            let (i, comp) = components
                .iter()
                .enumerate()
                .find(|(_, k)| k.name == element)
                .ok_or_else(|| {
                    let names: Vec<&str> = components.iter().map(|k| k.name.as_str()).collect();
                    problem(format!(
                        "there is no component \"{element}\" (the components are: {})",
                        names.join(", ")
                    ))
                })?;
            let md = &comp.unit.description;
            let v = if want_input {
                md.input(connector)
            } else {
                md.output(connector)
            }
            .map_err(|e| problem(format!("component \"{element}\" ({}): {e}", comp.source)))?;
            if !want_input
                && !matches!(
                    v.causality,
                    Causality::Output | Causality::CalculatedParameter
                )
            {
                return Err(problem(format!(
                    "{element}.{connector} is a {:?} variable of {}, not an output: a connection \
                     starts at an output",
                    v.causality, md.model_name
                )));
            }
            Ok::<_, SystemError>((i, v.vr))
        };
        let from = find(&c.start_element, &c.start_connector, false)?;
        let to = find(&c.end_element, &c.end_connector, true)?;
        if let Some(other) = links.iter().position(|l| l.to == to) {
            return Err(problem(format!(
                "{}.{} is already fed by connection {}; an input takes one value",
                c.end_element, c.end_connector, connections[other]
            )));
        }
        links.push(Link { from, to });
    }
    Ok(links)
}

/// A loop of connections and direct feedthrough (an output depending directly on an input
/// of its FMU, by its ModelStructure), written `a.y → b.u → b.y → a.u → a.y`; `None` when
/// there is none.
fn feedthrough_loop(components: &[Component], links: &[Link]) -> Option<String> {
    // Nodes: every connected variable, (component, variable index). Edges: each connection,
    // and from a connected input to each connected output of the same FMU depending on it.
    let index = |c: usize, vr: u32, input: bool| {
        components[c]
            .unit
            .description
            .variables
            .iter()
            .position(|v| v.vr == vr && v.is_real && (v.causality == Causality::Input) == input)
    };
    let mut nodes: Vec<(usize, usize)> = vec![];
    let mut node = |n: (usize, usize)| match nodes.iter().position(|m| *m == n) {
        Some(i) => i,
        None => {
            nodes.push(n);
            nodes.len() - 1
        }
    };
    let mut edges: Vec<(usize, usize)> = vec![];
    let mut outs = vec![];
    let mut ins = vec![];
    for l in links {
        let (Some(o), Some(i)) = (
            index(l.from.0, l.from.1, false),
            index(l.to.0, l.to.1, true),
        ) else {
            continue;
        };
        let (a, b) = (node((l.from.0, o)), node((l.to.0, i)));
        edges.push((a, b));
        outs.push((l.from.0, o, a));
        ins.push((l.to.0, i, b));
    }
    for &(c, i, b) in &ins {
        for &(d, o, a) in &outs {
            if c == d
                && components[c].unit.description.direct_inputs(o).contains(&i)
                && !edges.contains(&(b, a))
            {
                edges.push((b, a));
            }
        }
    }
    // Depth-first search for a back edge.
    let n = nodes.len();
    let mut state = vec![0u8; n]; // 0 new, 1 on the path, 2 done
    let mut path = vec![];
    fn visit(
        v: usize,
        edges: &[(usize, usize)],
        state: &mut [u8],
        path: &mut Vec<usize>,
    ) -> Option<Vec<usize>> {
        state[v] = 1;
        path.push(v);
        for &(a, b) in edges.iter().filter(|(a, _)| *a == v) {
            let _ = a;
            if state[b] == 1 {
                let start = path.iter().position(|&p| p == b).unwrap_or(0);
                let mut cycle = path[start..].to_vec();
                cycle.push(b);
                return Some(cycle);
            }
            if state[b] == 0 {
                if let Some(c) = visit(b, edges, state, path) {
                    return Some(c);
                }
            }
        }
        state[v] = 2;
        path.pop();
        None
    }
    for v in 0..n {
        if state[v] == 0 {
            if let Some(cycle) = visit(v, &edges, &mut state, &mut path) {
                let names: Vec<String> = cycle
                    .iter()
                    .map(|&k| {
                        let (c, i) = nodes[k];
                        format!(
                            "{}.{}",
                            components[c].name, components[c].unit.description.variables[i].name
                        )
                    })
                    .collect();
                return Some(names.join(" → "));
            }
        }
    }
    None
}

/// The system as one model description, and what each of its value references stands for.
fn flatten(
    name: &str,
    components: &[Component],
    links: &[Link],
) -> (ModelDescription, Vec<(usize, u32)>) {
    let mut variables = vec![];
    let mut refs = vec![];
    for (c, comp) in components.iter().enumerate() {
        for v in &comp.unit.description.variables {
            let fed = v.causality == Causality::Input && links.iter().any(|l| l.to == (c, v.vr));
            variables.push(Variable {
                name: format!("{}.{}", comp.name, v.name),
                vr: refs.len() as u32,
                // An input fed by a connection is the master's to set: observable, not
                // bindable.
                causality: if fed { Causality::Local } else { v.causality },
                variability: v.variability.clone(),
                is_real: v.is_real,
                // A value the SSD binds is the system's start value (the passive design's).
                start: comp
                    .bindings
                    .iter()
                    .rev()
                    .find(|(vr, _)| *vr == v.vr && v.causality == Causality::Parameter)
                    .map(|(_, x)| *x)
                    .or(v.start),
                unit: v.unit.clone(),
                description: v.description.clone(),
            });
            refs.push((c, v.vr));
        }
    }
    let all = |f: fn(&ModelDescription) -> bool| components.iter().all(|c| f(&c.unit.description));
    let description = ModelDescription {
        guid: components
            .iter()
            .map(|c| format!("{}={}", c.name, c.unit.description.guid))
            .collect::<Vec<_>>()
            .join(" "),
        model_name: name.into(),
        model_identifier: name.into(),
        can_interpolate_inputs: components
            .iter()
            .any(|c| c.unit.description.can_interpolate_inputs),
        can_handle_variable_step: all(|d| d.can_handle_variable_step),
        variables,
        output_dependencies: vec![],
        components: components.iter().map(|c| c.name.clone()).collect(),
    };
    (description, refs)
}
