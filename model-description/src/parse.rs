//! Reading a `modelDescription.xml` (FMI 2.0 or 3.0) with roxmltree into the crate's types.

use crate::*;
use roxmltree::Node;

/// What is wrong with a description, naming the element or variable and the value.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("not well-formed XML: {0}")]
    Xml(#[from] roxmltree::Error),
    #[error("the root element is <{0}>, expected <fmiModelDescription>")]
    Root(String),
    #[error("fmiVersion {0:?} is not supported: expected \"2.0\" or \"3.0\"")]
    FmiVersion(String),
    #[error("{context} has no attribute {attribute}")]
    Missing {
        context: String,
        attribute: &'static str,
    },
    #[error("{context}: {attribute}={value:?} is not {expected}")]
    Value {
        context: String,
        attribute: &'static str,
        value: String,
        expected: &'static str,
    },
    #[error("<ModelStructure>: {0}")]
    Structure(String),
}

type Result<T> = std::result::Result<T, Error>;

fn context(n: Node) -> String {
    match n.attribute("name") {
        Some(name) => format!("<{} name=\"{name}\">", n.tag_name().name()),
        None => format!("<{}>", n.tag_name().name()),
    }
}

fn required<'a>(n: Node<'a, '_>, attribute: &'static str) -> Result<&'a str> {
    n.attribute(attribute).ok_or_else(|| Error::Missing {
        context: context(n),
        attribute,
    })
}

fn text(n: Node, attribute: &str) -> Option<String> {
    n.attribute(attribute).map(str::to_string)
}

fn value<T: std::str::FromStr>(
    n: Node,
    attribute: &'static str,
    expected: &'static str,
) -> Result<Option<T>> {
    n.attribute(attribute)
        .map(|s| {
            s.trim().parse::<T>().map_err(|_| Error::Value {
                context: context(n),
                attribute,
                value: s.into(),
                expected,
            })
        })
        .transpose()
}

fn number(n: Node, attribute: &'static str) -> Result<Option<f64>> {
    value(n, attribute, "a number")
}

fn boolean(n: Node, attribute: &'static str) -> Result<Option<bool>> {
    n.attribute(attribute)
        .map(|s| match s.trim() {
            "true" | "1" => Ok(true),
            "false" | "0" => Ok(false),
            _ => Err(Error::Value {
                context: context(n),
                attribute,
                value: s.into(),
                expected: "true or false",
            }),
        })
        .transpose()
}

fn flag(n: Node, attribute: &'static str) -> Result<bool> {
    Ok(boolean(n, attribute)?.unwrap_or(false))
}

fn enumerated<T>(
    n: Node,
    attribute: &'static str,
    parse: impl Fn(&str) -> Option<T>,
    expected: &'static str,
) -> Result<Option<T>> {
    n.attribute(attribute)
        .map(|s| {
            parse(s).ok_or_else(|| Error::Value {
                context: context(n),
                attribute,
                value: s.into(),
                expected,
            })
        })
        .transpose()
}

fn child<'a, 'i>(n: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
    n.children().find(|c| c.has_tag_name(tag))
}

fn elements<'a, 'i>(n: Node<'a, 'i>) -> impl Iterator<Item = Node<'a, 'i>> {
    n.children().filter(|c| c.is_element())
}

impl ModelDescription {
    /// Reads an FMI 2.0 or FMI 3.0 model description.
    pub fn parse(xml: &str) -> Result<ModelDescription> {
        let doc = roxmltree::Document::parse(xml)?;
        let root = doc.root_element();
        if !root.has_tag_name("fmiModelDescription") {
            return Err(Error::Root(root.tag_name().name().into()));
        }
        let fmi_version = match required(root, "fmiVersion")? {
            "2.0" => Version::Fmi2,
            v if v.starts_with("3.") => Version::Fmi3,
            v => return Err(Error::FmiVersion(v.into())),
        };
        let v3 = fmi_version == Version::Fmi3;
        let guid = required(root, if v3 { "instantiationToken" } else { "guid" })?.to_string();
        let interface = |tag: &str| -> Result<Option<Interface>> {
            let Some(n) = child(root, tag) else {
                return Ok(None);
            };
            Ok(Some(Interface {
                model_identifier: required(n, "modelIdentifier")?.into(),
                needs_execution_tool: flag(n, "needsExecutionTool")?,
                can_be_instantiated_only_once_per_process: flag(
                    n,
                    "canBeInstantiatedOnlyOncePerProcess",
                )?,
                can_not_use_memory_management_functions: flag(
                    n,
                    "canNotUseMemoryManagementFunctions",
                )?,
                can_get_and_set_fmu_state: flag(
                    n,
                    if v3 {
                        "canGetAndSetFMUState"
                    } else {
                        "canGetAndSetFMUstate"
                    },
                )?,
                can_serialize_fmu_state: flag(
                    n,
                    if v3 {
                        "canSerializeFMUState"
                    } else {
                        "canSerializeFMUstate"
                    },
                )?,
                provides_directional_derivative: flag(
                    n,
                    if v3 {
                        "providesDirectionalDerivatives"
                    } else {
                        "providesDirectionalDerivative"
                    },
                )?,
                provides_adjoint_derivatives: flag(n, "providesAdjointDerivatives")?,
                completed_integrator_step_not_needed: if v3 {
                    !boolean(n, "needsCompletedIntegratorStep")?.unwrap_or(true)
                } else {
                    flag(n, "completedIntegratorStepNotNeeded")?
                },
                provides_evaluate_discrete_states: flag(n, "providesEvaluateDiscreteStates")?,
                can_handle_variable_communication_step_size: flag(
                    n,
                    "canHandleVariableCommunicationStepSize",
                )?,
                can_interpolate_inputs: flag(n, "canInterpolateInputs")?,
                max_output_derivative_order: value(
                    n,
                    "maxOutputDerivativeOrder",
                    "an unsigned integer",
                )?
                .unwrap_or(0),
                can_run_asynchronuously: flag(n, "canRunAsynchronuously")?,
                provides_intermediate_update: flag(n, "providesIntermediateUpdate")?,
                might_return_early_from_do_step: flag(n, "mightReturnEarlyFromDoStep")?,
                can_return_early_after_intermediate_update: flag(
                    n,
                    "canReturnEarlyAfterIntermediateUpdate",
                )?,
                has_event_mode: flag(n, "hasEventMode")?,
                fixed_internal_step_size: number(n, "fixedInternalStepSize")?,
            }))
        };
        let model_exchange = interface("ModelExchange")?;
        let co_simulation = interface("CoSimulation")?;

        let units = match child(root, "UnitDefinitions") {
            None => vec![],
            Some(defs) => elements(defs)
                .filter(|n| n.has_tag_name("Unit"))
                .map(|u| {
                    Ok(Unit {
                        name: required(u, "name")?.into(),
                        base_unit: child(u, "BaseUnit").map(|b| {
                            b.attributes()
                                .map(|a| (a.name().to_string(), a.value().to_string()))
                                .collect()
                        }),
                    })
                })
                .collect::<Result<_>>()?,
        };
        let log_categories = match child(root, "LogCategories") {
            None => vec![],
            Some(cats) => elements(cats)
                .filter(|n| n.has_tag_name("Category"))
                .map(|c| {
                    Ok(Category {
                        name: required(c, "name")?.into(),
                        description: text(c, "description"),
                    })
                })
                .collect::<Result<_>>()?,
        };
        let default_experiment = child(root, "DefaultExperiment")
            .map(|d| {
                Ok::<_, Error>(DefaultExperiment {
                    start_time: number(d, "startTime")?,
                    stop_time: number(d, "stopTime")?,
                    tolerance: number(d, "tolerance")?,
                    step_size: number(d, "stepSize")?,
                })
            })
            .transpose()?;

        // Variables, with `derivative` as written (2.0: 1-based index; 3.0: a value
        // reference) until every variable is known.
        let mut variables = Vec::new();
        let mut derivative_refs = Vec::new();
        if let Some(mv) = child(root, "ModelVariables") {
            for n in elements(mv) {
                let (v, d) = if v3 {
                    variable3(n)?
                } else if n.has_tag_name("ScalarVariable") {
                    variable2(n)?
                } else {
                    continue;
                };
                variables.push(v);
                derivative_refs.push(d);
            }
        }
        let n_vars = variables.len();
        let vrs: Vec<u32> = variables.iter().map(|v| v.value_reference).collect();
        let by_vr = |vr: u32, what: &str| -> Result<usize> {
            vrs.iter().position(|&v| v == vr).ok_or_else(|| {
                Error::Structure(format!(
                    "{what} {vr} is not the value reference of a variable"
                ))
            })
        };
        let by_index = |i: u64, what: &str| -> Result<usize> {
            if (1..=n_vars as u64).contains(&i) {
                Ok(i as usize - 1)
            } else {
                Err(Error::Structure(format!(
                    "{what} {i} is not the index of a variable (1 to {n_vars})"
                )))
            }
        };
        let position = |r: u64, what: &str| -> Result<usize> {
            if v3 {
                let vr = u32::try_from(r).map_err(|_| {
                    Error::Structure(format!("{what} {r} is not a value reference"))
                })?;
                by_vr(vr, what)
            } else {
                by_index(r, what)
            }
        };
        let mut derivatives = Vec::with_capacity(n_vars);
        for (v, d) in variables.iter().zip(&derivative_refs) {
            derivatives.push(match d {
                None => None,
                Some(r) => Some(position(
                    *r,
                    &format!("variable \"{}\": derivative", v.name),
                )?),
            });
        }
        for (v, d) in variables.iter_mut().zip(derivatives) {
            v.derivative = d;
        }

        let mut model_structure = ModelStructure::default();
        if let Some(ms) = child(root, "ModelStructure") {
            let unknown = |u: Node| -> Result<Unknown> {
                let key = if v3 { "valueReference" } else { "index" };
                let at: u64 =
                    value(u, key, "an unsigned integer")?.ok_or_else(|| Error::Missing {
                        context: format!("<ModelStructure><{}>", u.tag_name().name()),
                        attribute: if v3 { "valueReference" } else { "index" },
                    })?;
                let index = position(at, &format!("<{}> {key}", u.tag_name().name()))?;
                let dependencies = match u.attribute("dependencies") {
                    None => None,
                    Some(list) => Some(
                        list.split_whitespace()
                            .map(|t| {
                                let r =
                                    t.parse::<u64>().map_err(|_| {
                                        Error::Structure(format!(
                                        "dependencies=\"{list}\" of {key} {at}: \"{t}\" is not {}",
                                        if v3 { "a value reference" } else { "a variable index" }
                                    ))
                                    })?;
                                position(r, "a dependency")
                            })
                            .collect::<Result<Vec<_>>>()?,
                    ),
                };
                let dependencies_kind = u
                    .attribute("dependenciesKind")
                    .map(|k| k.split_whitespace().map(str::to_string).collect::<Vec<_>>());
                if let (Some(d), Some(k)) = (&dependencies, &dependencies_kind) {
                    if d.len() != k.len() {
                        return Err(Error::Structure(format!(
                            "{key} {at}: {} dependencies but {} dependenciesKind",
                            d.len(),
                            k.len()
                        )));
                    }
                }
                Ok(Unknown {
                    index,
                    dependencies,
                    dependencies_kind,
                })
            };
            if v3 {
                for n in elements(ms) {
                    let list = match n.tag_name().name() {
                        "Output" => &mut model_structure.outputs,
                        "ContinuousStateDerivative" => &mut model_structure.derivatives,
                        "InitialUnknown" => &mut model_structure.initial_unknowns,
                        _ => continue,
                    };
                    list.push(unknown(n)?);
                }
            } else {
                for (tag, list) in [
                    ("Outputs", &mut model_structure.outputs),
                    ("Derivatives", &mut model_structure.derivatives),
                    ("InitialUnknowns", &mut model_structure.initial_unknowns),
                ] {
                    if let Some(l) = child(ms, tag) {
                        for u in elements(l).filter(|n| n.has_tag_name("Unknown")) {
                            list.push(unknown(u)?);
                        }
                    }
                }
            }
        }
        for d in &model_structure.derivatives {
            if variables[d.index].derivative.is_none() {
                return Err(Error::Structure(format!(
                    "the derivative \"{}\" does not say whose derivative it is (attribute derivative)",
                    variables[d.index].name
                )));
            }
        }

        Ok(ModelDescription {
            fmi_version,
            model_name: required(root, "modelName")?.into(),
            guid,
            description: text(root, "description"),
            author: text(root, "author"),
            version: text(root, "version"),
            copyright: text(root, "copyright"),
            license: text(root, "license"),
            generation_tool: text(root, "generationTool"),
            generation_date_and_time: text(root, "generationDateAndTime"),
            variable_naming_convention: text(root, "variableNamingConvention"),
            number_of_event_indicators: value(
                root,
                "numberOfEventIndicators",
                "an unsigned integer",
            )?,
            model_exchange,
            co_simulation,
            units,
            log_categories,
            default_experiment,
            variables,
            model_structure,
        })
    }
}

/// The attributes both versions give a variable (FMI 2.0 on `<ScalarVariable>`, 3.0 on the
/// type element).
fn common(n: Node, version: Version) -> Result<Variable> {
    Ok(Variable {
        name: required(n, "name")?.into(),
        value_reference: value(n, "valueReference", "an unsigned 32-bit integer")?.ok_or_else(
            || Error::Missing {
                context: context(n),
                attribute: "valueReference",
            },
        )?,
        description: text(n, "description"),
        causality: enumerated(
            n,
            "causality",
            |s| Causality::parse(s, version),
            "a causality of this FMI version",
        )?
        .unwrap_or_default(),
        variability: enumerated(n, "variability", Variability::parse, "a variability")?
            .unwrap_or_default(),
        initial: enumerated(n, "initial", Initial::parse, "exact, approx or calculated")?,
        can_handle_multiple_set_per_time_instant: boolean(n, "canHandleMultipleSetPerTimeInstant")?,
        ..Variable::default()
    })
}

/// The type attributes (on FMI 2.0's `<Real>`..., on FMI 3.0's variable element).
fn typed(mut v: Variable, ty: Type, t: Node) -> Result<Variable> {
    v.declared_type = text(t, "declaredType");
    v.quantity = text(t, "quantity");
    v.unit = text(t, "unit");
    v.display_unit = text(t, "displayUnit");
    if ty.is_float() {
        v.start = number(t, "start")?;
        v.min = number(t, "min")?;
        v.max = number(t, "max")?;
        v.nominal = number(t, "nominal")?;
    } else {
        v.start_text = text(t, "start");
        v.min = number(t, "min")?;
        v.max = number(t, "max")?;
    }
    v.unbounded = boolean(t, "unbounded")?;
    v.reinit = boolean(t, "reinit")?;
    v.ty = ty;
    Ok(v)
}

fn variable2(n: Node) -> Result<(Variable, Option<u64>)> {
    let v = common(n, Version::Fmi2)?;
    let Some(t) = elements(n).next() else {
        return Err(Error::Missing {
            context: context(n),
            attribute: "type element (<Real>, <Integer>, ...)",
        });
    };
    let ty = match t.tag_name().name() {
        "Real" => Type::Float64,
        "Integer" => Type::Int32,
        "Boolean" => Type::Boolean,
        "String" => Type::String,
        "Enumeration" => Type::Enumeration,
        other => Type::Other(other.into()),
    };
    let d = value(t, "derivative", "a variable index")?;
    Ok((typed(v, ty, t)?, d))
}

fn variable3(n: Node) -> Result<(Variable, Option<u64>)> {
    let v = common(n, Version::Fmi3)?;
    let ty = match n.tag_name().name() {
        "Float64" => Type::Float64,
        "Float32" => Type::Float32,
        "Int32" => Type::Int32,
        "Boolean" => Type::Boolean,
        "String" => Type::String,
        "Enumeration" => Type::Enumeration,
        other => Type::Other(other.into()),
    };
    let d = value(n, "derivative", "a value reference")?;
    Ok((typed(v, ty, n)?, d))
}
