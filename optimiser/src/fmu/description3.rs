//! An FMI 3.0 `modelDescription.xml` read into the same [`ModelDescription`] as FMI 2.0's:
//! `instantiationToken` for the GUID, scalar `Float64` variables as the Real ones (arrays and
//! other types kept, by name, but not Real), `<ModelStructure><Output>` dependencies from
//! value references to positions. FMI 3.0 has no input derivatives for Co-Simulation, so
//! such an FMU holds its inputs over a step.

use super::description::{flag, plain_file_name, Causality, ModelDescription, Variable};
use super::FmuError;
use roxmltree::{Document, Node};

fn bad(msg: String) -> FmuError {
    FmuError::ModelDescription(msg)
}

fn child<'a, 'i>(n: Node<'a, 'i>, name: &str) -> Option<Node<'a, 'i>> {
    n.children()
        .find(|c| c.is_element() && c.has_tag_name(name))
}

fn need<'a>(n: Node<'a, '_>, a: &str) -> Result<&'a str, FmuError> {
    n.attribute(a).ok_or_else(|| {
        bad(format!(
            "<{}> has no {a} attribute, which FMI 3.0 requires",
            n.tag_name().name()
        ))
    })
}

pub fn parse(doc: &Document) -> Result<ModelDescription, FmuError> {
    let root = doc.root_element();
    if !root.has_tag_name("fmiModelDescription") {
        return Err(bad(format!(
            "its root element is <{}>: expected <fmiModelDescription>",
            root.tag_name().name()
        )));
    }
    let Some(cs) = child(root, "CoSimulation") else {
        return Err(FmuError::NotCoSimulation(
            match child(root, "ModelExchange").and_then(|m| m.attribute("modelIdentifier")) {
                Some(id) => {
                    format!(
                        "it offers only Model Exchange (<ModelExchange modelIdentifier=\"{id}\">)"
                    )
                }
                None if child(root, "ScheduledExecution").is_some() => {
                    "it offers only Scheduled Execution".into()
                }
                None => "it offers no interface".into(),
            },
        ));
    };
    let model_identifier = need(cs, "modelIdentifier")?.to_string();
    if !plain_file_name(&model_identifier) {
        return Err(FmuError::ModelIdentifier(model_identifier));
    }
    let mut variables = vec![];
    if let Some(mv) = child(root, "ModelVariables") {
        for v in mv.children().filter(|c| c.is_element()) {
            let name = need(v, "name")?.to_string();
            let vr_text = need(v, "valueReference")?;
            let vr = vr_text.trim().parse::<u32>().map_err(|_| {
                bad(format!(
                    "variable \"{name}\": valueReference=\"{vr_text}\" is not a whole number"
                ))
            })?;
            let ty = v.tag_name().name();
            let causality = match v.attribute("causality").unwrap_or("local") {
                "parameter" => Causality::Parameter,
                "calculatedParameter" => Causality::CalculatedParameter,
                "input" => Causality::Input,
                "output" => Causality::Output,
                "independent" => Causality::Independent,
                // structuralParameter and local: neither settable as a study parameter nor an input.
                _ => Causality::Local,
            };
            let scalar = child(v, "Dimension").is_none();
            let is_real = ty == "Float64" && scalar;
            let start = match v.attribute("start") {
                Some(s) if is_real => Some(s.trim().parse::<f64>().map_err(|_| {
                    bad(format!(
                        "variable \"{name}\": start=\"{s}\" is not a number"
                    ))
                })?),
                _ => None,
            };
            let default_variability = if ty.starts_with("Float") {
                "continuous"
            } else {
                "discrete"
            };
            variables.push(Variable {
                name,
                vr,
                causality,
                variability: v
                    .attribute("variability")
                    .unwrap_or(default_variability)
                    .to_string(),
                is_real,
                start,
                unit: v.attribute("unit").map(str::to_string),
                description: v.attribute("description").map(str::to_string),
            });
        }
    }
    let position = |vr: u32, what: &str| {
        variables.iter().position(|v| v.vr == vr).ok_or_else(|| {
            bad(format!(
                "<ModelStructure>: {what} {vr} is not the value reference of a variable"
            ))
        })
    };
    let mut output_dependencies = vec![];
    if let Some(ms) = child(root, "ModelStructure") {
        for o in ms
            .children()
            .filter(|c| c.is_element() && c.has_tag_name("Output"))
        {
            let text = need(o, "valueReference")?;
            let vr = text.trim().parse::<u32>().map_err(|_| {
                bad(format!(
                    "<ModelStructure><Output valueReference=\"{text}\">: not a whole number"
                ))
            })?;
            let output = position(vr, "the output's valueReference")?;
            let on = match o.attribute("dependencies") {
                None => None,
                Some(d) => Some(
                    d.split_whitespace()
                        .map(|t| {
                            let r = t.parse::<u32>().map_err(|_| {
                                bad(format!(
                                    "<ModelStructure>: dependencies=\"{d}\" of output {vr}: \"{t}\" is not a value reference"
                                ))
                            })?;
                            position(r, "a dependency")
                        })
                        .collect::<Result<Vec<_>, _>>()?,
                ),
            };
            output_dependencies.push((output, on));
        }
    }
    Ok(ModelDescription {
        guid: need(root, "instantiationToken")?.to_string(),
        model_name: need(root, "modelName")?.to_string(),
        model_identifier,
        can_interpolate_inputs: false,
        can_handle_variable_step: flag(
            &cs.attribute("canHandleVariableCommunicationStepSize")
                .map(str::to_string),
        ),
        variables,
        output_dependencies,
        components: vec![],
    })
}

#[cfg(test)]
mod tests {
    use super::super::description::Version;
    use super::*;

    const XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="m3" instantiationToken="{tok}">
  <CoSimulation modelIdentifier="m3" canHandleVariableCommunicationStepSize="true"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="k" valueReference="7" causality="parameter" variability="tunable" start="2.5" unit="N/m"/>
    <Float64 name="u" valueReference="3" causality="input" start="0"/>
    <Int32 name="n" valueReference="4" causality="parameter" variability="fixed" start="2"/>
    <Float64 name="arr" valueReference="5" causality="output"><Dimension start="2"/></Float64>
    <Float64 name="y" valueReference="9" causality="output" description="the output"/>
  </ModelVariables>
  <ModelStructure><Output valueReference="9" dependencies="3"/><Output valueReference="5"/></ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn float64_scalars_are_the_real_variables_and_dependencies_are_value_references() {
        let (v, md) = ModelDescription::parse_any(XML).unwrap();
        assert_eq!(v, Version::Fmi3);
        assert_eq!(md.guid, "{tok}");
        assert_eq!(md.model_identifier, "m3");
        assert!(md.can_handle_variable_step && !md.can_interpolate_inputs);
        let k = md.parameter("k").unwrap();
        assert_eq!(
            (k.vr, k.start, k.unit.as_deref()),
            (7, Some(2.5), Some("N/m"))
        );
        assert!(md.parameter("n").is_err(), "an Int32 is not Real");
        assert!(md.output("arr").is_err(), "an array is not a scalar");
        assert_eq!(md.input("u").unwrap().vr, 3);
        assert_eq!(md.direct_inputs(5), vec![2], "y depends on u");
        assert_eq!(
            md.variable("y").unwrap().description.as_deref(),
            Some("the output")
        );
    }

    #[test]
    fn model_exchange_only_and_bad_structure_are_refused_by_name() {
        let me = XML.replace(
            r#"<CoSimulation modelIdentifier="m3" canHandleVariableCommunicationStepSize="true"/>"#,
            r#"<ModelExchange modelIdentifier="m3"/>"#,
        );
        let e = ModelDescription::parse_any(&me).unwrap_err().to_string();
        assert!(e.contains("only Model Exchange"), "{e}");
        let bad = XML.replace(r#"dependencies="3""#, r#"dependencies="42""#);
        let e = ModelDescription::parse_any(&bad).unwrap_err().to_string();
        assert!(
            e.contains("a dependency 42 is not the value reference"),
            "{e}"
        );
        let v4 = XML.replace(r#"fmiVersion="3.0""#, r#"fmiVersion="4.0""#);
        let e = ModelDescription::parse_any(&v4).unwrap_err().to_string();
        assert!(e.contains("fmiVersion=\"4.0\""), "{e}");
    }
}
