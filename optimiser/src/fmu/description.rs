//! The parts of an FMI 2.0 or FMI 3.0 `modelDescription.xml` the optimiser needs: FMI 2.0 read
//! with serde and quick-xml, FMI 3.0 with roxmltree (its variables are elements named by their
//! type). Attributes and elements it does not need are ignored, so any valid description loads
//! (`<Annotations>`, `canHandleMultipleSetPerTimeInstant`, terminals, vendor tags...).

use super::FmuError;
use serde::Deserialize;

/// The FMI version of a model description, which decides the C API its binary offers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Version {
    Fmi2,
    Fmi3,
}

#[derive(Deserialize)]
struct Raw {
    #[serde(rename = "@fmiVersion")]
    fmi_version: String,
    #[serde(rename = "@guid")]
    guid: String,
    #[serde(rename = "@modelName")]
    model_name: String,
    #[serde(rename = "CoSimulation")]
    co_simulation: Option<RawCoSimulation>,
    #[serde(rename = "ModelExchange")]
    model_exchange: Option<RawCoSimulation>,
    #[serde(rename = "ModelVariables", default)]
    model_variables: RawVariables,
    #[serde(rename = "ModelStructure", default)]
    model_structure: RawStructure,
}

#[derive(Deserialize, Default)]
struct RawStructure {
    #[serde(rename = "Outputs", default)]
    outputs: RawUnknowns,
}

#[derive(Deserialize, Default)]
struct RawUnknowns {
    #[serde(rename = "Unknown", default)]
    unknowns: Vec<RawUnknown>,
}

#[derive(Deserialize)]
struct RawUnknown {
    #[serde(rename = "@index")]
    index: usize,
    #[serde(rename = "@dependencies", default)]
    dependencies: Option<String>,
}

#[derive(Deserialize)]
struct RawCoSimulation {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: String,
    #[serde(rename = "@canInterpolateInputs", default)]
    can_interpolate_inputs: Option<String>,
    #[serde(rename = "@canHandleVariableCommunicationStepSize", default)]
    can_handle_variable_step: Option<String>,
}

#[derive(Deserialize, Default)]
struct RawVariables {
    #[serde(rename = "ScalarVariable", default)]
    variables: Vec<RawVariable>,
}

#[derive(Deserialize)]
struct RawVariable {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@causality", default)]
    causality: Option<String>,
    #[serde(rename = "@variability", default)]
    variability: Option<String>,
    #[serde(rename = "@description", default)]
    description: Option<String>,
    #[serde(rename = "Real")]
    real: Option<RawReal>,
}

#[derive(Deserialize)]
struct RawReal {
    #[serde(rename = "@start", default)]
    start: Option<f64>,
    #[serde(rename = "@unit", default)]
    unit: Option<String>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

#[derive(Clone, Debug)]
pub struct Variable {
    pub name: String,
    pub vr: u32,
    pub causality: Causality,
    pub variability: String,
    /// Only Real variables can be optimised or observed.
    pub is_real: bool,
    pub start: Option<f64>,
    pub unit: Option<String>,
    /// What the variable is, in the FMU's words.
    pub description: Option<String>,
}

#[derive(Clone, Debug)]
pub struct ModelDescription {
    pub guid: String,
    pub model_name: String,
    pub model_identifier: String,
    pub can_interpolate_inputs: bool,
    pub can_handle_variable_step: bool,
    pub variables: Vec<Variable>,
    /// `<ModelStructure><Outputs>`: for each output listed (its index in `variables`), the
    /// indices of the variables it depends on, `None` when the description gives no
    /// `dependencies` (then, as FMI 2.0 says, it may depend on all of them).
    pub output_dependencies: Vec<(usize, Option<Vec<usize>>)>,
    /// For a system, its components' names (its variables are `component.variable`); empty
    /// for one FMU.
    pub components: Vec<String>,
}

/// Whether `id` names a file in its own folder and nothing else: the binary loaded is
/// `binaries/<platform>/<modelIdentifier>.so`, so a `/`, `\\`, `..`, NUL or a drive or root
/// would load a library from elsewhere. (FMI 2.0 asks for a C identifier; only what could
/// leave the folder is refused.)
pub fn plain_file_name(id: &str) -> bool {
    use std::path::{Component, Path};
    let mut parts = Path::new(id).components();
    !id.is_empty()
        && !id.contains(['/', '\\', '\0'])
        && !id.contains("..")
        && matches!(parts.next(), Some(Component::Normal(_)))
        && parts.next().is_none()
}

pub(super) fn flag(s: &Option<String>) -> bool {
    matches!(s.as_deref(), Some("true") | Some("1"))
}

/// `<ModelExchange modelIdentifier="…">` without `<CoSimulation>`: refused, saying so.
fn only_model_exchange(me: Option<&str>) -> FmuError {
    FmuError::NotCoSimulation(match me {
        Some(id) => {
            format!("it offers only Model Exchange (<ModelExchange modelIdentifier=\"{id}\">)")
        }
        None => "it offers neither Co-Simulation nor Model Exchange".into(),
    })
}

impl ModelDescription {
    /// Reads an FMI 2.0 or FMI 3.0 description; also returns which it is.
    pub fn parse_any(xml: &str) -> Result<(Version, Self), FmuError> {
        let doc = roxmltree::Document::parse(xml)
            .map_err(|e| FmuError::ModelDescription(format!("it is not well-formed XML: {e}")))?;
        match doc.root_element().attribute("fmiVersion") {
            Some("2.0") => Ok((Version::Fmi2, ModelDescription::parse(xml)?)),
            Some(v) if v.starts_with("3.") => {
                Ok((Version::Fmi3, super::description3::parse(&doc)?))
            }
            v => Err(FmuError::FmiVersion(v.unwrap_or("(none)").into())),
        }
    }

    /// Reads an FMI 2.0 description.
    pub fn parse(xml: &str) -> Result<Self, FmuError> {
        let raw: Raw =
            quick_xml::de::from_str(xml).map_err(|e| FmuError::ModelDescription(e.to_string()))?;
        if raw.fmi_version != "2.0" {
            return Err(FmuError::FmiVersion(raw.fmi_version));
        }
        let cs = raw.co_simulation.ok_or_else(|| {
            only_model_exchange(
                raw.model_exchange
                    .as_ref()
                    .map(|m| m.model_identifier.as_str()),
            )
        })?;
        if !plain_file_name(&cs.model_identifier) {
            return Err(FmuError::ModelIdentifier(cs.model_identifier));
        }
        let n = raw.model_variables.variables.len();
        let index = |i: usize, what: &str| {
            if (1..=n).contains(&i) {
                Ok(i - 1)
            } else {
                Err(FmuError::ModelDescription(format!(
                    "<ModelStructure>: {what} {i} is not the index of a variable (1 to {n})"
                )))
            }
        };
        let mut output_dependencies = vec![];
        for u in &raw.model_structure.outputs.unknowns {
            let output = index(u.index, "the output index")?;
            let on = match &u.dependencies {
                None => None,
                Some(d) => Some(
                    d.split_whitespace()
                        .map(|t| {
                            let i = t.parse::<usize>().map_err(|_| {
                                FmuError::ModelDescription(format!(
                                    "<ModelStructure>: dependencies=\"{d}\" of output {}: \"{t}\" is not a variable index",
                                    u.index
                                ))
                            })?;
                            index(i, "a dependency")
                        })
                        .collect::<Result<Vec<_>, _>>()?,
                ),
            };
            output_dependencies.push((output, on));
        }
        let variables = raw
            .model_variables
            .variables
            .into_iter()
            .map(|v| {
                let causality = match v.causality.as_deref().unwrap_or("local") {
                    "parameter" => Causality::Parameter,
                    "calculatedParameter" => Causality::CalculatedParameter,
                    "input" => Causality::Input,
                    "output" => Causality::Output,
                    "independent" => Causality::Independent,
                    _ => Causality::Local,
                };
                Variable {
                    name: v.name,
                    vr: v.value_reference,
                    causality,
                    variability: v.variability.unwrap_or_else(|| "continuous".into()),
                    is_real: v.real.is_some(),
                    start: v.real.as_ref().and_then(|r| r.start),
                    unit: v.real.and_then(|r| r.unit),
                    description: v.description,
                }
            })
            .collect();
        Ok(ModelDescription {
            guid: raw.guid,
            model_name: raw.model_name,
            model_identifier: cs.model_identifier,
            can_interpolate_inputs: flag(&cs.can_interpolate_inputs),
            can_handle_variable_step: flag(&cs.can_handle_variable_step),
            variables,
            output_dependencies,
            components: vec![],
        })
    }

    /// The inputs (indices in `variables`) that the variable at `output` depends on directly:
    /// those its `<ModelStructure>` entry lists, all of them when it lists no dependencies or
    /// the output is not listed (what FMI 2.0 lets a master assume), none for a variable that
    /// is not an output.
    pub fn direct_inputs(&self, output: usize) -> Vec<usize> {
        if self.variables.get(output).map(|v| v.causality) != Some(Causality::Output) {
            return vec![];
        }
        let is_input = |i: &usize| {
            self.variables
                .get(*i)
                .is_some_and(|v| v.causality == Causality::Input)
        };
        match self.output_dependencies.iter().find(|(o, _)| *o == output) {
            Some((_, Some(on))) => on.iter().copied().filter(is_input).collect(),
            _ => (0..self.variables.len()).filter(is_input).collect(),
        }
    }

    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    fn names(&self, causality: Causality) -> String {
        let names: Vec<&str> = self
            .variables
            .iter()
            .filter(|v| v.causality == causality && v.is_real)
            .map(|v| v.name.as_str())
            .collect();
        if names.is_empty() {
            "none".into()
        } else {
            names.join(", ")
        }
    }

    /// The error for a name that is not a `kind`; for a system, with what is wrong with a
    /// `component.variable` name: an unknown component, or a plain name.
    fn no_such(&self, kind: &'static str, name: &str, causality: Causality) -> FmuError {
        let mut available = self.names(causality);
        if !self.components.is_empty() {
            match name.split_once('.') {
                Some((c, _)) if !self.components.iter().any(|k| k == c) => {
                    available += &format!(
                        "; there is no component \"{c}\", the components are {}",
                        self.components.join(", ")
                    )
                }
                None => {
                    let like: Vec<&str> = self
                        .variables
                        .iter()
                        .filter(|v| v.name.split_once('.').is_some_and(|(_, n)| n == name))
                        .map(|v| v.name.as_str())
                        .collect();
                    available += "; a system's variables are named component.variable";
                    if !like.is_empty() {
                        available += &format!(", e.g. {}", like.join(" or "));
                    }
                }
                _ => {}
            }
        }
        FmuError::NoSuchVariable {
            kind,
            name: name.into(),
            model: self.model_name.clone(),
            available,
        }
    }

    /// A Real parameter that can be set before initialisation.
    pub fn parameter(&self, name: &str) -> Result<&Variable, FmuError> {
        match self.variable(name) {
            Some(v) if v.is_real && v.causality == Causality::Parameter => Ok(v),
            _ => Err(self.no_such("Real parameter", name, Causality::Parameter)),
        }
    }

    /// A Real output (or any Real variable the FMU computes) to observe.
    pub fn output(&self, name: &str) -> Result<&Variable, FmuError> {
        match self.variable(name) {
            Some(v) if v.is_real && v.causality != Causality::Input => Ok(v),
            _ => Err(self.no_such("Real output", name, Causality::Output)),
        }
    }

    /// A Real input.
    pub fn input(&self, name: &str) -> Result<&Variable, FmuError> {
        match self.variable(name) {
            Some(v) if v.is_real && v.causality == Causality::Input => Ok(v),
            _ => Err(self.no_such("Real input", name, Causality::Input)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{plain_file_name, ModelDescription};

    #[test]
    fn direct_feedthrough_is_read_from_the_model_structure() {
        let var = |name: &str, causality: &str| {
            format!("<ScalarVariable name=\"{name}\" valueReference=\"0\" causality=\"{causality}\"><Real/></ScalarVariable>")
        };
        let xml = format!(
            "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">\
             <CoSimulation modelIdentifier=\"m\"/><ModelVariables>{}{}{}{}{}</ModelVariables>\
             <ModelStructure><Outputs><Unknown index=\"3\" dependencies=\"2\"/>\
             <Unknown index=\"4\" dependencies=\"\"/><Unknown index=\"5\"/></Outputs></ModelStructure>\
             </fmiModelDescription>",
            var("u", "input"),
            var("w", "input"),
            var("y", "output"),
            var("z", "output"),
            var("q", "output"),
        );
        let md = ModelDescription::parse(&xml).unwrap();
        assert_eq!(md.direct_inputs(2), vec![1], "y on w only");
        assert_eq!(md.direct_inputs(3), Vec::<usize>::new(), "z on no input");
        assert_eq!(
            md.direct_inputs(4),
            vec![0, 1],
            "q lists none: on every input"
        );
        assert_eq!(
            md.direct_inputs(0),
            Vec::<usize>::new(),
            "an input is no output"
        );
        let bad = xml.replace("dependencies=\"2\"", "dependencies=\"9\"");
        let e = ModelDescription::parse(&bad).unwrap_err().to_string();
        assert!(
            e.contains("a dependency 9 is not the index of a variable (1 to 5)"),
            "{e}"
        );
    }

    #[test]
    fn only_a_plain_file_name_is_a_model_identifier() {
        for ok in ["seat", "Seat_2", "a.b", "my-model"] {
            assert!(plain_file_name(ok), "{ok}");
        }
        for bad in [
            "",
            ".",
            "..",
            "../evil",
            "../../../tmp/x/evil",
            "a/b",
            "/abs",
            "a\\b",
            "C:\\x",
            "a..b",
            "nul\0byte",
            "./seat",
        ] {
            assert!(!plain_file_name(bad), "{bad:?}");
        }
    }
}
